//! The log form of an MSL robot's telemetry (channel `/robot/<N>/telemetry`).

use super::{MM, MRAD, OutOfRange, fixed, grabber, grabber_code, micros, narrow, permille, unfixed};
use super::{PERMILLE, unmicros, unpermille};
use touchline_agent::frames::Twist2;
use touchline_agent::messages::{BatteryReading, CursorApplied, KickerReading};
use touchline_agent::msl::odometry_pose::OdometryPose;
use touchline_agent::remote::grabber::{ArmReading, GrabberReading};
use touchline_agent::remote::msl_telemetry::{CursorState, MslTelemetry};

#[derive(Clone, PartialEq, prost::Message)]
pub struct MslTelemetryPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    #[prost(sint64, tag = "2")]
    pub time_us: i64,
    #[prost(message, repeated, tag = "3")]
    pub batteries: Vec<BatteryPb>,
    #[prost(sint32, tag = "4")]
    pub compass_mrad: i32,
    #[prost(sint32, tag = "5")]
    pub imu_yaw_mrad: i32,
    #[prost(sint32, tag = "6")]
    pub odometry_x_mm: i32,
    #[prost(sint32, tag = "7")]
    pub odometry_y_mm: i32,
    #[prost(sint32, tag = "8")]
    pub odometry_theta_mrad: i32,
    #[prost(sint32, tag = "9")]
    pub vx_mm_s: i32,
    #[prost(sint32, tag = "10")]
    pub vy_mm_s: i32,
    #[prost(sint32, tag = "11")]
    pub omega_mrad_s: i32,
    #[prost(sint32, tag = "12")]
    pub kicker_mv: i32,
    #[prost(bool, tag = "13")]
    pub kicker_ready: bool,
    #[prost(int32, tag = "14")]
    pub grabber: i32,
    #[prost(message, repeated, tag = "15")]
    pub arms: Vec<GrabberArmPb>,
    #[prost(bool, tag = "16")]
    pub barrier: bool,
    #[prost(message, optional, tag = "17")]
    pub cursor: Option<CursorStatePb>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct BatteryPb {
    #[prost(sint32, tag = "1")]
    pub mv: i32,
    #[prost(uint32, tag = "2")]
    pub charge_permille: u32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct GrabberArmPb {
    #[prost(sint32, tag = "1")]
    pub raw_centi: i32,
    #[prost(sint32, tag = "2")]
    pub low_centi: i32,
    #[prost(sint32, tag = "3")]
    pub high_centi: i32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct CursorStatePb {
    #[prost(bool, tag = "1")]
    pub active: bool,
    #[prost(bool, tag = "2")]
    pub deadman: bool,
    #[prost(uint32, tag = "3")]
    pub request: u32,
    #[prost(uint32, tag = "4")]
    pub commands: u32,
    #[prost(sint32, tag = "5")]
    pub commanded_vx_mm_s: i32,
    #[prost(sint32, tag = "6")]
    pub commanded_vy_mm_s: i32,
    #[prost(sint32, tag = "7")]
    pub commanded_omega_mrad_s: i32,
    #[prost(sint64, optional, tag = "8")]
    pub applied_stamp_us: Option<i64>,
    #[prost(sint64, optional, tag = "9")]
    pub applied_at_us: Option<i64>,
}

/// Raw grabber counts keep a hundredth; volts a millivolt.
const CENTI: f64 = 1e2;
const MV: f64 = 1e3;

impl From<&MslTelemetry> for MslTelemetryPb {
    fn from(t: &MslTelemetry) -> Self {
        let MslTelemetry { robot, time, batteries, compass, imu_yaw, odometry, velocity, kicker, grabber, cursor } = t;
        let OdometryPose { x, y, theta } = *odometry;
        let KickerReading { volts, ready } = *kicker;
        let GrabberReading { mode, arms, barrier } = *grabber;
        let CursorState { active, deadman, request, commands, commanded, applied } = *cursor;
        MslTelemetryPb {
            robot: u32::from(*robot),
            time_us: micros(*time),
            batteries: batteries
                .iter()
                .map(|&BatteryReading { volts, charge }| BatteryPb {
                    mv: fixed(f64::from(volts), MV),
                    charge_permille: permille(charge),
                })
                .collect(),
            compass_mrad: fixed(*compass, MRAD),
            imu_yaw_mrad: fixed(*imu_yaw, MRAD),
            odometry_x_mm: fixed(x, MM),
            odometry_y_mm: fixed(y, MM),
            odometry_theta_mrad: fixed(theta, MRAD),
            vx_mm_s: fixed(velocity.vx, MM),
            vy_mm_s: fixed(velocity.vy, MM),
            omega_mrad_s: fixed(velocity.omega, MRAD),
            kicker_mv: fixed(f64::from(volts), MV),
            kicker_ready: ready,
            grabber: grabber_code(mode),
            arms: arms
                .iter()
                .map(|&ArmReading { raw, low, high }| GrabberArmPb {
                    raw_centi: fixed(f64::from(raw), CENTI),
                    low_centi: fixed(f64::from(low), CENTI),
                    high_centi: fixed(f64::from(high), CENTI),
                })
                .collect(),
            barrier,
            cursor: Some(CursorStatePb {
                active,
                deadman,
                request,
                commands,
                commanded_vx_mm_s: fixed(commanded.vx, MM),
                commanded_vy_mm_s: fixed(commanded.vy, MM),
                commanded_omega_mrad_s: fixed(commanded.omega, MRAD),
                applied_stamp_us: applied.map(|a| a.stamp_unix_us as i64),
                applied_at_us: applied.map(|a| a.at_unix_us as i64),
            }),
        }
    }
}

impl TryFrom<MslTelemetryPb> for MslTelemetry {
    type Error = OutOfRange;
    fn try_from(pb: MslTelemetryPb) -> Result<Self, OutOfRange> {
        if pb.arms.len() != 2 {
            return Err(OutOfRange { field: "arms (length)", value: pb.arms.len() as i64 });
        }
        let mut arms = [ArmReading::default(); 2];
        for (a, p) in arms.iter_mut().zip(&pb.arms) {
            *a = ArmReading {
                raw: unfixed(p.raw_centi, CENTI) as f32,
                low: unfixed(p.low_centi, CENTI) as f32,
                high: unfixed(p.high_centi, CENTI) as f32,
            };
        }
        let batteries = pb
            .batteries
            .iter()
            .map(|b| {
                if b.charge_permille > PERMILLE as u32 {
                    return Err(OutOfRange { field: "batteries.charge_permille", value: i64::from(b.charge_permille) });
                }
                Ok(BatteryReading { volts: unfixed(b.mv, MV) as f32, charge: unpermille(b.charge_permille) })
            })
            .collect::<Result<_, OutOfRange>>()?;
        let c = pb.cursor.unwrap_or_default();
        let stamp =
            |field, v: Option<i64>| v.map(|v| u64::try_from(v).map_err(|_| OutOfRange { field, value: v })).transpose();
        let applied = match (
            stamp("cursor.applied_stamp_us", c.applied_stamp_us)?,
            stamp("cursor.applied_at_us", c.applied_at_us)?,
        ) {
            (Some(stamp_unix_us), Some(at_unix_us)) => Some(CursorApplied { stamp_unix_us, at_unix_us }),
            (None, None) => None,
            _ => return Err(OutOfRange { field: "cursor.applied (half of it)", value: 1 }),
        };
        Ok(MslTelemetry {
            robot: narrow("robot", pb.robot)?,
            time: unmicros(pb.time_us),
            batteries,
            compass: unfixed(pb.compass_mrad, MRAD),
            imu_yaw: unfixed(pb.imu_yaw_mrad, MRAD),
            odometry: OdometryPose {
                x: unfixed(pb.odometry_x_mm, MM),
                y: unfixed(pb.odometry_y_mm, MM),
                theta: unfixed(pb.odometry_theta_mrad, MRAD),
            },
            velocity: Twist2 {
                vx: unfixed(pb.vx_mm_s, MM),
                vy: unfixed(pb.vy_mm_s, MM),
                omega: unfixed(pb.omega_mrad_s, MRAD),
            },
            kicker: KickerReading { volts: unfixed(pb.kicker_mv, MV) as f32, ready: pb.kicker_ready },
            grabber: GrabberReading { mode: grabber(pb.grabber)?, arms, barrier: pb.barrier },
            cursor: CursorState {
                active: c.active,
                deadman: c.deadman,
                request: c.request,
                commands: c.commands,
                commanded: Twist2 {
                    vx: unfixed(c.commanded_vx_mm_s, MM),
                    vy: unfixed(c.commanded_vy_mm_s, MM),
                    omega: unfixed(c.commanded_omega_mrad_s, MRAD),
                },
                applied,
            },
        })
    }
}
