//! The protobuf form of each logged message (thesis §6.1.1;
//! docs/LOG_FORMAT.md; the schema is [`crate::log_schema`] and
//! `assets/log/touchline.proto`): fixed-point integers with the unit in
//! the field name, points flattened to `x`/`y` fields or packed
//! `x0, y0, x1, y1, …` lists.
//!
//! Precision: the points a robot's vision measured (line points, ball
//! measurements, obstacle borders) 1 cm — they are pixels projected on the
//! ground through the distance map (§4.1, figure 4.2), and a pixel covers
//! more than a centimetre across most of what a robot sees; every other
//! position, radius and trajectory sample 1 mm; headings 1 mrad; speeds
//! 1 mm/s and 1 mrad/s; battery and localization quality 1/1000; agent
//! time 1 µs. Every measured quantity crossed the team network as an `f32`,
//! so nothing a sensor resolves is lost.
//!
//! The conversions match every field of the agent types exhaustively, so a
//! field added to one of them fails to compile here until its log form
//! (and the schema table) is decided.

use crate::codec::{CoachMessage, CursorRequest, RefereeRelay, RobotSetup};
use touchline_agent::coach::CoverAssignment;
use touchline_agent::cursor::{CursorCommand, CursorMotion, MAX_SLOT_NAME, Strike};
use touchline_agent::detail::{ObstacleOutline, WorldModelDetail};
use touchline_agent::formation::FormationName;
use touchline_agent::frames::Twist2;
use touchline_agent::frames::{Field, Frame, Point2, Point3, Pose2, Robot, Vec2};
use touchline_agent::grabber::{ArmReading, GrabberCalibration, GrabberMode, GrabberReading};
use touchline_agent::messages::{BatteryReading, CursorApplied, KickerReading};
use touchline_agent::messages::{RefereePhase, RefereeSignal, SetPiece};
use touchline_agent::msl_telemetry::{CursorState, MslTelemetry};
use touchline_agent::odometry_pose::OdometryPose;
use touchline_agent::worldstate::{
    BallRecord, Behaviour, Coordination, FieldVelocity, GoalColour, ObstacleRecord, PassLine, RobotFlags, RobotRecord,
    Role, SharedState, TeamColour,
};

mod humanoid;
pub use humanoid::{
    HumanoidTelemetryPb, JointSetpointPb, JointTelemetryPb, JointsRequestPb, SlotKeyframePb, SlotLogError,
    SlotPlayRequestPb,
};

/// Fixed-point scales: units per metre (or radian, second, whole).
const MM: f64 = 1e3;
const CM: f64 = 1e2;
const MRAD: f64 = 1e3;
const PERMILLE: f64 = 1e3;
const US: f64 = 1e6;

/// A value that does not fit the agent type it stands for.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("{field} = {value} is out of range")]
pub struct OutOfRange {
    pub field: &'static str,
    pub value: i64,
}

fn fixed(v: f64, scale: f64) -> i32 {
    // `as` saturates, and a NaN becomes 0: no panic on any input.
    (v * scale).round() as i32
}

fn unfixed(v: i32, scale: f64) -> f64 {
    f64::from(v) / scale
}

fn permille(v: f32) -> u32 {
    (f64::from(v) * PERMILLE).round() as u32
}

fn unpermille(v: u32) -> f32 {
    (f64::from(v) / PERMILLE) as f32
}

fn micros(t: f64) -> i64 {
    (t * US).round() as i64
}

fn unmicros(t: i64) -> f64 {
    t as f64 / US
}

fn narrow<T: TryFrom<u32>>(field: &'static str, v: u32) -> Result<T, OutOfRange> {
    T::try_from(v).map_err(|_| OutOfRange { field, value: i64::from(v) })
}

fn code<T: TryFrom<i32>>(field: &'static str, v: i32) -> Result<T, OutOfRange> {
    T::try_from(v).map_err(|_| OutOfRange { field, value: i64::from(v) })
}

fn bad(field: &'static str, v: i32) -> OutOfRange {
    OutOfRange { field, value: i64::from(v) }
}

fn role(v: i32) -> Result<Role, OutOfRange> {
    Role::from_code(code("role", v)?).ok_or(bad("role", v))
}

fn behaviour(v: i32) -> Result<Behaviour, OutOfRange> {
    Behaviour::from_code(code("behaviour", v)?).ok_or(bad("behaviour", v))
}

fn team_code(t: TeamColour) -> i32 {
    match t {
        TeamColour::Cyan => 0,
        TeamColour::Magenta => 1,
    }
}

fn team(v: i32) -> Result<TeamColour, OutOfRange> {
    match v {
        0 => Ok(TeamColour::Cyan),
        1 => Ok(TeamColour::Magenta),
        _ => Err(bad("team", v)),
    }
}

fn goal_code(g: GoalColour) -> i32 {
    match g {
        GoalColour::Yellow => 0,
        GoalColour::Blue => 1,
    }
}

fn goal(v: i32) -> Result<GoalColour, OutOfRange> {
    match v {
        0 => Ok(GoalColour::Yellow),
        1 => Ok(GoalColour::Blue),
        _ => Err(bad("goal", v)),
    }
}

fn phase_code(p: RefereePhase) -> i32 {
    match p {
        RefereePhase::Stop => 0,
        RefereePhase::Prepare => 1,
        RefereePhase::Play => 2,
    }
}

fn phase(v: i32) -> Result<RefereePhase, OutOfRange> {
    match v {
        0 => Ok(RefereePhase::Stop),
        1 => Ok(RefereePhase::Prepare),
        2 => Ok(RefereePhase::Play),
        _ => Err(bad("phase", v)),
    }
}

fn set_piece_code(s: SetPiece) -> i32 {
    match s {
        SetPiece::KickOff => 0,
        SetPiece::ThrowIn => 1,
        SetPiece::GoalKick => 2,
        SetPiece::FreeKick => 3,
        SetPiece::CornerKick => 4,
        SetPiece::Penalty => 5,
        SetPiece::DropBall => 6,
    }
}

fn set_piece(v: i32) -> Result<SetPiece, OutOfRange> {
    let i = usize::try_from(v).map_err(|_| bad("set_piece", v))?;
    SetPiece::ALL.get(i).copied().filter(|s| set_piece_code(*s) == v).ok_or(bad("set_piece", v))
}

fn pass_line(v: i32) -> Result<PassLine, OutOfRange> {
    PassLine::from_code(code("pass_line", v)?).ok_or(bad("pass_line", v))
}

/// Points as a packed `x0, y0, x1, y1, …` list at `scale`.
fn flat<F: Frame>(points: &[Point2<F>], scale: f64) -> Vec<i32> {
    points.iter().flat_map(|p| [fixed(p.x, scale), fixed(p.y, scale)]).collect()
}

fn unflat<F: Frame>(field: &'static str, v: &[i32], scale: f64) -> Result<Vec<Point2<F>>, OutOfRange> {
    if !v.len().is_multiple_of(2) {
        return Err(OutOfRange { field, value: v.len() as i64 });
    }
    Ok(v.chunks_exact(2).map(|c| Point2::new(unfixed(c[0], scale), unfixed(c[1], scale))).collect())
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct SharedStatePb {
    #[prost(message, optional, tag = "1")]
    pub robot: Option<RobotRecordPb>,
    #[prost(message, optional, tag = "2")]
    pub ball: Option<BallRecordPb>,
    #[prost(message, repeated, tag = "3")]
    pub obstacles: Vec<ObstacleRecordPb>,
    #[prost(sint64, tag = "4")]
    pub agent_time_us: i64,
    #[prost(uint32, tag = "5")]
    pub cycle: u32,
    #[prost(message, optional, tag = "6")]
    pub coordination: Option<CoordinationPb>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct RobotRecordPb {
    #[prost(uint32, tag = "1")]
    pub id: u32,
    /// `Role`, by its code.
    #[prost(int32, tag = "2")]
    pub role: i32,
    #[prost(int32, tag = "3")]
    pub behaviour: i32,
    #[prost(int32, tag = "4")]
    pub team: i32,
    #[prost(int32, tag = "5")]
    pub goal: i32,
    #[prost(sint32, tag = "6")]
    pub x_mm: i32,
    #[prost(sint32, tag = "7")]
    pub y_mm: i32,
    #[prost(sint32, tag = "8")]
    pub heading_mrad: i32,
    #[prost(sint32, tag = "9")]
    pub vx_mm_s: i32,
    #[prost(sint32, tag = "10")]
    pub vy_mm_s: i32,
    #[prost(sint32, tag = "11")]
    pub angular_mrad_s: i32,
    #[prost(message, optional, tag = "12")]
    pub flags: Option<RobotFlagsPb>,
    #[prost(uint32, tag = "13")]
    pub battery_permille: u32,
    #[prost(uint32, tag = "14")]
    pub localization_quality_permille: u32,
    #[prost(uint32, tag = "15")]
    pub formation: u32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct RobotFlagsPb {
    #[prost(bool, tag = "1")]
    pub running: bool,
    #[prost(bool, tag = "2")]
    pub role_forced: bool,
    #[prost(bool, tag = "3")]
    pub coached: bool,
    #[prost(bool, tag = "4")]
    pub fallen: bool,
    #[prost(bool, tag = "5")]
    pub lost: bool,
    #[prost(bool, tag = "6")]
    pub heading_mismatch: bool,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct BallRecordPb {
    #[prost(sint32, tag = "1")]
    pub x_mm: i32,
    #[prost(sint32, tag = "2")]
    pub y_mm: i32,
    #[prost(sint32, tag = "3")]
    pub relative_x_mm: i32,
    #[prost(sint32, tag = "4")]
    pub relative_y_mm: i32,
    #[prost(sint32, tag = "5")]
    pub vx_mm_s: i32,
    #[prost(sint32, tag = "6")]
    pub vy_mm_s: i32,
    #[prost(bool, tag = "7")]
    pub visible: bool,
    #[prost(bool, tag = "8")]
    pub engaged: bool,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct ObstacleRecordPb {
    #[prost(sint32, tag = "1")]
    pub x_mm: i32,
    #[prost(sint32, tag = "2")]
    pub y_mm: i32,
    #[prost(uint32, tag = "3")]
    pub id: u32,
    #[prost(uint32, tag = "4")]
    pub radius_mm: u32,
    #[prost(bool, tag = "5")]
    pub seen: bool,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct CoordinationPb {
    #[prost(int32, tag = "1")]
    pub pass_line: i32,
    #[prost(uint32, optional, tag = "2")]
    pub pass_to: Option<u32>,
    #[prost(uint32, optional, tag = "3")]
    pub covering: Option<u32>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct WorldModelDetailPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    #[prost(sint64, tag = "2")]
    pub agent_time_us: i64,
    #[prost(sint32, repeated, tag = "3")]
    pub line_points_cm: Vec<i32>,
    #[prost(sint32, repeated, tag = "4")]
    pub ball_measurements_cm: Vec<i32>,
    #[prost(message, repeated, tag = "5")]
    pub obstacles: Vec<ObstacleOutlinePb>,
    #[prost(sint32, repeated, tag = "6")]
    pub trajectory_mm: Vec<i32>,
    #[prost(message, optional, tag = "7")]
    pub crossing: Option<PointMmPb>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct ObstacleOutlinePb {
    #[prost(sint32, tag = "1")]
    pub left_x_cm: i32,
    #[prost(sint32, tag = "2")]
    pub left_y_cm: i32,
    #[prost(sint32, tag = "3")]
    pub right_x_cm: i32,
    #[prost(sint32, tag = "4")]
    pub right_y_cm: i32,
    #[prost(uint32, tag = "5")]
    pub id: u32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct PointMmPb {
    #[prost(sint32, tag = "1")]
    pub x_mm: i32,
    #[prost(sint32, tag = "2")]
    pub y_mm: i32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct RefereeRelayPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    #[prost(message, optional, tag = "2")]
    pub signal: Option<RefereeSignalPb>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct RefereeSignalPb {
    #[prost(int32, tag = "1")]
    pub phase: i32,
    #[prost(int32, tag = "2")]
    pub set_piece: i32,
    #[prost(int32, optional, tag = "3")]
    pub kicker: Option<i32>,
    #[prost(uint32, tag = "4")]
    pub score_cyan: u32,
    #[prost(uint32, tag = "5")]
    pub score_magenta: u32,
    #[prost(bool, tag = "6")]
    pub penalized: bool,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct CoachMessagePb {
    #[prost(message, repeated, tag = "1")]
    pub assignments: Vec<CoverAssignmentPb>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct CoverAssignmentPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    #[prost(uint32, tag = "2")]
    pub track: u32,
    #[prost(sint32, tag = "3")]
    pub opponent_x_mm: i32,
    #[prost(sint32, tag = "4")]
    pub opponent_y_mm: i32,
    #[prost(sint32, tag = "5")]
    pub cover_at_x_mm: i32,
    #[prost(sint32, tag = "6")]
    pub cover_at_y_mm: i32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct RobotSetupPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    #[prost(uint32, tag = "2")]
    pub sequence: u32,
    #[prost(int32, tag = "3")]
    pub team: i32,
    #[prost(int32, tag = "4")]
    pub goal: i32,
    #[prost(bool, tag = "5")]
    pub running: bool,
    #[prost(int32, optional, tag = "6")]
    pub forced_role: Option<i32>,
    #[prost(string, optional, tag = "7")]
    pub formation: Option<String>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct CursorRequestPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    #[prost(message, optional, tag = "2")]
    pub wheels: Option<CursorWheelsPb>,
    #[prost(message, optional, tag = "3")]
    pub walk: Option<CursorWalkPb>,
    #[prost(message, optional, tag = "4")]
    pub strike: Option<CursorStrikePb>,
    #[prost(string, optional, tag = "5")]
    pub slot: Option<String>,
    #[prost(uint32, tag = "6")]
    pub request: u32,
    #[prost(int32, tag = "7")]
    pub grabber: i32,
    #[prost(int32, optional, tag = "8")]
    pub calibrate: Option<i32>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct CursorWheelsPb {
    #[prost(sint32, tag = "1")]
    pub vx_mm_s: i32,
    #[prost(sint32, tag = "2")]
    pub vy_mm_s: i32,
    #[prost(sint32, tag = "3")]
    pub omega_mrad_s: i32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct CursorWalkPb {
    #[prost(sint32, tag = "1")]
    pub x_permille: i32,
    #[prost(sint32, tag = "2")]
    pub y_permille: i32,
    #[prost(sint32, tag = "3")]
    pub theta_permille: i32,
    #[prost(uint32, tag = "4")]
    pub step_mhz: u32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct CursorStrikePb {
    #[prost(bool, tag = "1")]
    pub pass: bool,
    #[prost(uint32, tag = "2")]
    pub power_permille: u32,
}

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

fn grabber_code(m: GrabberMode) -> i32 {
    match m {
        GrabberMode::Off => 0,
        GrabberMode::Grab => 1,
        GrabberMode::Hold => 2,
        GrabberMode::Release => 3,
    }
}

fn grabber(v: i32) -> Result<GrabberMode, OutOfRange> {
    let i = code::<usize>("grabber", v)?;
    GrabberMode::ALL.get(i).copied().ok_or(bad("grabber", v))
}

fn calibration_code(c: GrabberCalibration) -> i32 {
    match c {
        GrabberCalibration::Low => 0,
        GrabberCalibration::High => 1,
    }
}

fn calibration(v: i32) -> Result<GrabberCalibration, OutOfRange> {
    match v {
        0 => Ok(GrabberCalibration::Low),
        1 => Ok(GrabberCalibration::High),
        _ => Err(bad("calibrate", v)),
    }
}

impl From<&CursorRequest> for CursorRequestPb {
    fn from(c: &CursorRequest) -> Self {
        let CursorRequest { robot, command: CursorCommand { motion, strike, slot, request }, grabber, calibrate } = c;
        let (wheels, walk) = match *motion {
            CursorMotion::Wheels { vx, vy, omega } => (
                Some(CursorWheelsPb {
                    vx_mm_s: fixed(vx, MM),
                    vy_mm_s: fixed(vy, MM),
                    omega_mrad_s: fixed(omega, MRAD),
                }),
                None,
            ),
            CursorMotion::Walk { x, y, theta, step_hz } => (
                None,
                Some(CursorWalkPb {
                    x_permille: fixed(x, PERMILLE),
                    y_permille: fixed(y, PERMILLE),
                    theta_permille: fixed(theta, PERMILLE),
                    step_mhz: fixed(step_hz, PERMILLE).max(0) as u32,
                }),
            ),
        };
        let strike = strike.map(|s| match s {
            Strike::Kick { power } => {
                CursorStrikePb { pass: false, power_permille: fixed(power, PERMILLE).max(0) as u32 }
            }
            Strike::Pass { power } => {
                CursorStrikePb { pass: true, power_permille: fixed(power, PERMILLE).max(0) as u32 }
            }
        });
        CursorRequestPb {
            robot: u32::from(*robot),
            wheels,
            walk,
            strike,
            slot: slot.clone(),
            request: *request,
            grabber: grabber_code(*grabber),
            calibrate: calibrate.map(calibration_code),
        }
    }
}

impl TryFrom<CursorRequestPb> for CursorRequest {
    type Error = OutOfRange;
    fn try_from(pb: CursorRequestPb) -> Result<Self, OutOfRange> {
        let motion = match (pb.wheels, pb.walk) {
            (Some(_), Some(_)) => return Err(OutOfRange { field: "wheels and walk both", value: 2 }),
            (_, Some(w)) => CursorMotion::Walk {
                x: unfixed(w.x_permille, PERMILLE),
                y: unfixed(w.y_permille, PERMILLE),
                theta: unfixed(w.theta_permille, PERMILLE),
                step_hz: f64::from(w.step_mhz) / PERMILLE,
            },
            // Absent: proto3's default, standing still.
            (w, None) => {
                let w = w.unwrap_or_default();
                CursorMotion::Wheels {
                    vx: unfixed(w.vx_mm_s, MM),
                    vy: unfixed(w.vy_mm_s, MM),
                    omega: unfixed(w.omega_mrad_s, MRAD),
                }
            }
        };
        let strike = match pb.strike {
            None => None,
            Some(s) if s.power_permille > PERMILLE as u32 => {
                return Err(OutOfRange { field: "strike.power_permille", value: i64::from(s.power_permille) });
            }
            Some(s) => {
                let power = f64::from(s.power_permille) / PERMILLE;
                Some(if s.pass { Strike::Pass { power } } else { Strike::Kick { power } })
            }
        };
        if let Some(slot) = &pb.slot
            && (slot.is_empty() || slot.len() > MAX_SLOT_NAME)
        {
            return Err(OutOfRange { field: "slot (length)", value: slot.len() as i64 });
        }
        Ok(CursorRequest {
            robot: narrow("robot", pb.robot)?,
            command: CursorCommand { motion, strike, slot: pb.slot, request: pb.request },
            grabber: grabber(pb.grabber)?,
            calibrate: pb.calibrate.map(calibration).transpose()?,
        })
    }
}

impl From<&SharedState> for SharedStatePb {
    fn from(s: &SharedState) -> Self {
        let SharedState { robot, ball, obstacles, agent_time, cycle, coordination } = s;
        let RobotRecord {
            id,
            role,
            behaviour,
            team,
            goal,
            pose: Pose2 { position, heading },
            velocity: FieldVelocity { linear, angular },
            flags: RobotFlags { running, role_forced, coached, fallen, lost, heading_mismatch },
            battery,
            localization_quality,
            formation,
        } = robot;
        let BallRecord { position: ball_at, relative, velocity, visible, engaged } = ball;
        let Coordination { pass_line, pass_to, covering } = coordination;
        SharedStatePb {
            robot: Some(RobotRecordPb {
                id: u32::from(*id),
                role: i32::from(role.code()),
                behaviour: i32::from(behaviour.code()),
                team: team_code(*team),
                goal: goal_code(*goal),
                x_mm: fixed(position.x, MM),
                y_mm: fixed(position.y, MM),
                heading_mrad: fixed(*heading, MRAD),
                vx_mm_s: fixed(linear.x, MM),
                vy_mm_s: fixed(linear.y, MM),
                angular_mrad_s: fixed(*angular, MRAD),
                flags: Some(RobotFlagsPb {
                    running: *running,
                    role_forced: *role_forced,
                    coached: *coached,
                    fallen: *fallen,
                    lost: *lost,
                    heading_mismatch: *heading_mismatch,
                }),
                battery_permille: permille(*battery),
                localization_quality_permille: permille(*localization_quality),
                formation: u32::from(*formation),
            }),
            ball: Some(BallRecordPb {
                x_mm: fixed(ball_at.x, MM),
                y_mm: fixed(ball_at.y, MM),
                relative_x_mm: fixed(relative.x, MM),
                relative_y_mm: fixed(relative.y, MM),
                vx_mm_s: fixed(velocity.x, MM),
                vy_mm_s: fixed(velocity.y, MM),
                visible: *visible,
                engaged: *engaged,
            }),
            obstacles: obstacles
                .iter()
                .map(|&ObstacleRecord { position, id, radius, seen }| ObstacleRecordPb {
                    x_mm: fixed(position.x, MM),
                    y_mm: fixed(position.y, MM),
                    id: u32::from(id),
                    radius_mm: fixed(radius, MM).max(0) as u32,
                    seen,
                })
                .collect(),
            agent_time_us: micros(*agent_time),
            cycle: *cycle,
            coordination: Some(CoordinationPb {
                pass_line: i32::from(pass_line.code()),
                pass_to: pass_to.map(u32::from),
                covering: covering.map(u32::from),
            }),
        }
    }
}

impl TryFrom<SharedStatePb> for SharedState {
    type Error = OutOfRange;
    fn try_from(pb: SharedStatePb) -> Result<Self, OutOfRange> {
        let r = pb.robot.unwrap_or_default();
        let flags = r.flags.unwrap_or_default();
        let b = pb.ball.unwrap_or_default();
        let c = pb.coordination.unwrap_or_default();
        let robot = RobotRecord {
            id: narrow("robot.id", r.id)?,
            role: role(r.role)?,
            behaviour: behaviour(r.behaviour)?,
            team: team(r.team)?,
            goal: goal(r.goal)?,
            pose: Pose2 {
                position: Point2::new(unfixed(r.x_mm, MM), unfixed(r.y_mm, MM)),
                heading: unfixed(r.heading_mrad, MRAD),
            },
            velocity: FieldVelocity {
                linear: Vec2::new(unfixed(r.vx_mm_s, MM), unfixed(r.vy_mm_s, MM)),
                angular: unfixed(r.angular_mrad_s, MRAD),
            },
            flags: RobotFlags {
                running: flags.running,
                role_forced: flags.role_forced,
                coached: flags.coached,
                fallen: flags.fallen,
                lost: flags.lost,
                heading_mismatch: flags.heading_mismatch,
            },
            battery: unpermille(r.battery_permille),
            localization_quality: unpermille(r.localization_quality_permille),
            formation: narrow("robot.formation", r.formation)?,
        };
        let ball = BallRecord {
            position: Point2::new(unfixed(b.x_mm, MM), unfixed(b.y_mm, MM)),
            relative: Point2::<Robot>::new(unfixed(b.relative_x_mm, MM), unfixed(b.relative_y_mm, MM)),
            velocity: Vec2::new(unfixed(b.vx_mm_s, MM), unfixed(b.vy_mm_s, MM)),
            visible: b.visible,
            engaged: b.engaged,
        };
        let obstacles = pb
            .obstacles
            .into_iter()
            .map(|o| {
                Ok(ObstacleRecord {
                    position: Point2::new(unfixed(o.x_mm, MM), unfixed(o.y_mm, MM)),
                    id: narrow("obstacles.id", o.id)?,
                    radius: f64::from(o.radius_mm) / MM,
                    seen: o.seen,
                })
            })
            .collect::<Result<_, OutOfRange>>()?;
        let coordination = Coordination {
            pass_line: pass_line(c.pass_line)?,
            pass_to: c.pass_to.map(|v| narrow("coordination.pass_to", v)).transpose()?,
            covering: c.covering.map(|v| narrow("coordination.covering", v)).transpose()?,
        };
        Ok(SharedState {
            robot,
            ball,
            obstacles,
            agent_time: unmicros(pb.agent_time_us),
            cycle: pb.cycle,
            coordination,
        })
    }
}

impl From<&WorldModelDetail> for WorldModelDetailPb {
    fn from(d: &WorldModelDetail) -> Self {
        let WorldModelDetail { robot, agent_time, line_points, ball_measurements, obstacles, trajectory, crossing } = d;
        WorldModelDetailPb {
            robot: u32::from(*robot),
            agent_time_us: micros(*agent_time),
            line_points_cm: flat(line_points, CM),
            ball_measurements_cm: flat(ball_measurements, CM),
            obstacles: obstacles
                .iter()
                .map(|&ObstacleOutline { left, right, id }| ObstacleOutlinePb {
                    left_x_cm: fixed(left.x, CM),
                    left_y_cm: fixed(left.y, CM),
                    right_x_cm: fixed(right.x, CM),
                    right_y_cm: fixed(right.y, CM),
                    id: u32::from(id),
                })
                .collect(),
            trajectory_mm: trajectory.iter().flat_map(|p| [fixed(p.x, MM), fixed(p.y, MM), fixed(p.z, MM)]).collect(),
            crossing: crossing.map(|p| PointMmPb { x_mm: fixed(p.x, MM), y_mm: fixed(p.y, MM) }),
        }
    }
}

impl TryFrom<WorldModelDetailPb> for WorldModelDetail {
    type Error = OutOfRange;
    fn try_from(pb: WorldModelDetailPb) -> Result<Self, OutOfRange> {
        if !pb.trajectory_mm.len().is_multiple_of(3) {
            return Err(OutOfRange { field: "trajectory_mm (length)", value: pb.trajectory_mm.len() as i64 });
        }
        Ok(WorldModelDetail {
            robot: narrow("robot", pb.robot)?,
            agent_time: unmicros(pb.agent_time_us),
            line_points: unflat::<Robot>("line_points_cm (length)", &pb.line_points_cm, CM)?,
            ball_measurements: unflat::<Robot>("ball_measurements_cm (length)", &pb.ball_measurements_cm, CM)?,
            obstacles: pb
                .obstacles
                .into_iter()
                .map(|o| {
                    Ok(ObstacleOutline {
                        left: Point2::new(unfixed(o.left_x_cm, CM), unfixed(o.left_y_cm, CM)),
                        right: Point2::new(unfixed(o.right_x_cm, CM), unfixed(o.right_y_cm, CM)),
                        id: narrow("obstacles.id", o.id)?,
                    })
                })
                .collect::<Result<_, OutOfRange>>()?,
            trajectory: pb
                .trajectory_mm
                .chunks_exact(3)
                .map(|c| Point3::<Field>::new(unfixed(c[0], MM), unfixed(c[1], MM), unfixed(c[2], MM)))
                .collect(),
            crossing: pb.crossing.map(|p| Point2::new(unfixed(p.x_mm, MM), unfixed(p.y_mm, MM))),
        })
    }
}

impl From<&RefereeRelay> for RefereeRelayPb {
    fn from(r: &RefereeRelay) -> Self {
        let RefereeRelay { robot, signal } = r;
        let RefereeSignal { phase, set_piece, kicker, score_cyan, score_magenta, penalized } = signal;
        RefereeRelayPb {
            robot: u32::from(*robot),
            signal: Some(RefereeSignalPb {
                phase: phase_code(*phase),
                set_piece: set_piece_code(*set_piece),
                kicker: kicker.map(team_code),
                score_cyan: u32::from(*score_cyan),
                score_magenta: u32::from(*score_magenta),
                penalized: *penalized,
            }),
        }
    }
}

impl TryFrom<RefereeRelayPb> for RefereeRelay {
    type Error = OutOfRange;
    fn try_from(pb: RefereeRelayPb) -> Result<Self, OutOfRange> {
        let s = pb.signal.unwrap_or_default();
        Ok(RefereeRelay {
            robot: narrow("robot", pb.robot)?,
            signal: RefereeSignal {
                phase: phase(s.phase)?,
                set_piece: set_piece(s.set_piece)?,
                kicker: s.kicker.map(team).transpose()?,
                score_cyan: narrow("signal.score_cyan", s.score_cyan)?,
                score_magenta: narrow("signal.score_magenta", s.score_magenta)?,
                penalized: s.penalized,
            },
        })
    }
}

impl From<&CoachMessage> for CoachMessagePb {
    fn from(c: &CoachMessage) -> Self {
        let CoachMessage { assignments } = c;
        CoachMessagePb {
            assignments: assignments
                .iter()
                .map(|&CoverAssignment { robot, track, opponent, cover_at }| CoverAssignmentPb {
                    robot: u32::from(robot),
                    track: u32::from(track),
                    opponent_x_mm: fixed(opponent.x, MM),
                    opponent_y_mm: fixed(opponent.y, MM),
                    cover_at_x_mm: fixed(cover_at.x, MM),
                    cover_at_y_mm: fixed(cover_at.y, MM),
                })
                .collect(),
        }
    }
}

impl TryFrom<CoachMessagePb> for CoachMessage {
    type Error = OutOfRange;
    fn try_from(pb: CoachMessagePb) -> Result<Self, OutOfRange> {
        let assignments = pb
            .assignments
            .into_iter()
            .map(|a| {
                Ok(CoverAssignment {
                    robot: narrow("assignments.robot", a.robot)?,
                    track: narrow("assignments.track", a.track)?,
                    opponent: Point2::new(unfixed(a.opponent_x_mm, MM), unfixed(a.opponent_y_mm, MM)),
                    cover_at: Point2::new(unfixed(a.cover_at_x_mm, MM), unfixed(a.cover_at_y_mm, MM)),
                })
            })
            .collect::<Result<_, OutOfRange>>()?;
        Ok(CoachMessage { assignments })
    }
}

impl From<&RobotSetup> for RobotSetupPb {
    fn from(s: &RobotSetup) -> Self {
        let RobotSetup { robot, sequence, team, goal, running, forced_role, formation } = s;
        RobotSetupPb {
            robot: u32::from(*robot),
            sequence: *sequence,
            team: team_code(*team),
            goal: goal_code(*goal),
            running: *running,
            forced_role: forced_role.map(|r| i32::from(r.code())),
            formation: formation.map(|f| f.as_str().to_string()),
        }
    }
}

/// A [`RobotSetup`] that cannot be rebuilt.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum SetupError {
    #[error(transparent)]
    Range(#[from] OutOfRange),
    #[error("formation: {0}")]
    Formation(String),
}

impl TryFrom<RobotSetupPb> for RobotSetup {
    type Error = SetupError;
    fn try_from(pb: RobotSetupPb) -> Result<Self, SetupError> {
        Ok(RobotSetup {
            robot: narrow("robot", pb.robot)?,
            sequence: pb.sequence,
            team: team(pb.team)?,
            goal: goal(pb.goal)?,
            running: pb.running,
            forced_role: pb.forced_role.map(role).transpose()?,
            formation: pb
                .formation
                .map(|f| FormationName::new(&f).map_err(|e| SetupError::Formation(e.to_string())))
                .transpose()?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log_schema::ENUMS;
    use touchline_agent::humanoid_remote::RemoteMode;

    fn enum_values(name: &str) -> &'static [&'static str] {
        crate::log_schema::enum_def(name).unwrap().values
    }

    /// `StrikerDummy` → `STRIKER_DUMMY`.
    fn screaming(name: &str) -> String {
        let mut out = String::new();
        for (i, c) in name.chars().enumerate() {
            if c.is_uppercase() && i > 0 {
                out.push('_');
            }
            out.extend(c.to_uppercase());
        }
        out
    }

    #[test]
    fn enum_codes_are_the_schema_values() {
        for r in Role::ALL {
            assert_eq!(enum_values("Role")[usize::from(r.code())], format!("ROLE_{}", screaming(r.name())));
            assert_eq!(role(i32::from(r.code())), Ok(r));
        }
        assert_eq!(enum_values("Role").len(), Role::ALL.len());
        for b in Behaviour::ALL {
            assert_eq!(enum_values("Behaviour")[usize::from(b.code())], format!("BEHAVIOUR_{}", screaming(b.name())));
            assert_eq!(behaviour(i32::from(b.code())), Ok(b));
        }
        assert_eq!(enum_values("Behaviour").len(), Behaviour::ALL.len());
        for (t, name) in [(TeamColour::Cyan, "CYAN"), (TeamColour::Magenta, "MAGENTA")] {
            assert_eq!(enum_values("TeamColour")[team_code(t) as usize], format!("TEAM_COLOUR_{name}"));
            assert_eq!(team(team_code(t)), Ok(t));
        }
        for (g, name) in [(GoalColour::Yellow, "YELLOW"), (GoalColour::Blue, "BLUE")] {
            assert_eq!(enum_values("GoalColour")[goal_code(g) as usize], format!("GOAL_COLOUR_{name}"));
            assert_eq!(goal(goal_code(g)), Ok(g));
        }
        for p in PassLine::ALL {
            assert_eq!(
                enum_values("PassLine")[usize::from(p.code())],
                format!("PASS_LINE_{}", screaming(&format!("{p:?}")))
            );
            assert_eq!(pass_line(i32::from(p.code())), Ok(p));
        }
        for p in [RefereePhase::Stop, RefereePhase::Prepare, RefereePhase::Play] {
            let name = format!("REFEREE_PHASE_{}", screaming(&format!("{p:?}")));
            assert_eq!(enum_values("RefereePhase")[phase_code(p) as usize], name);
            assert_eq!(phase(phase_code(p)), Ok(p));
        }
        assert_eq!(enum_values("RefereePhase").len(), 3);
        for s in SetPiece::ALL {
            let name = format!("SET_PIECE_{}", screaming(&format!("{s:?}")));
            assert_eq!(enum_values("SetPiece")[set_piece_code(s) as usize], name);
            assert_eq!(set_piece(set_piece_code(s)), Ok(s));
        }
        assert_eq!(enum_values("SetPiece").len(), SetPiece::ALL.len());
        // One past the last value of each enum is refused.
        assert!(role(Role::ALL.len() as i32).is_err() && role(-1).is_err());
        assert!(behaviour(Behaviour::ALL.len() as i32).is_err());
        assert!(team(2).is_err() && goal(2).is_err() && phase(3).is_err() && pass_line(3).is_err());
        assert!(set_piece(SetPiece::ALL.len() as i32).is_err() && set_piece(-1).is_err());
        for m in [RemoteMode::Autonomous, RemoteMode::Puppeteer, RemoteMode::Cursor] {
            let name = format!("REMOTE_MODE_{}", screaming(&format!("{m:?}")));
            assert_eq!(enum_values("RemoteMode")[humanoid::remote_mode_code(m) as usize], name);
            assert_eq!(humanoid::remote_mode(humanoid::remote_mode_code(m)), Ok(m));
        }
        assert!(humanoid::remote_mode(3).is_err());
        for m in GrabberMode::ALL {
            let name = format!("GRABBER_MODE_{}", screaming(&format!("{m:?}")));
            assert_eq!(enum_values("GrabberMode")[grabber_code(m) as usize], name);
            assert_eq!(grabber(grabber_code(m)), Ok(m));
        }
        assert_eq!(enum_values("GrabberMode").len(), GrabberMode::ALL.len());
        for c in [GrabberCalibration::Low, GrabberCalibration::High] {
            let name = format!("GRABBER_CALIBRATION_{}", screaming(&format!("{c:?}")));
            assert_eq!(enum_values("GrabberCalibration")[calibration_code(c) as usize], name);
            assert_eq!(calibration(calibration_code(c)), Ok(c));
        }
        assert!(grabber(4).is_err() && grabber(-1).is_err() && calibration(2).is_err());
        assert_eq!(ENUMS.len(), 10);
    }

    #[test]
    fn fixed_point_rounds_to_the_unit_and_never_panics() {
        assert_eq!(fixed(1.2345, MM), 1235);
        assert_eq!(fixed(-0.0004, MM), 0);
        assert_eq!(fixed(-1.234_567, CM), -123);
        assert_eq!(fixed(f64::NAN, MM), 0);
        assert_eq!(fixed(1e12, MM), i32::MAX);
        assert_eq!(fixed(-1e12, MM), i32::MIN);
        assert_eq!(permille(0.8), 800);
        assert_eq!(permille(-0.5), 0);
        assert_eq!(unpermille(800), 0.8);
        assert_eq!(micros(12_345.678_901), 12_345_678_901);
        assert_eq!(unmicros(12_345_678_901), 12_345.678_901);
        // A read value written again gives the same integer.
        for k in [-9_999, -1, 0, 1, 1235, 4_000_000] {
            assert_eq!(fixed(unfixed(k, MM), MM), k);
            assert_eq!(fixed(unfixed(k, CM), CM), k);
        }
    }

    #[test]
    fn malformed_lists_and_values_are_errors() {
        let pb = WorldModelDetailPb { line_points_cm: vec![1, 2, 3], ..Default::default() };
        assert!(WorldModelDetail::try_from(pb).is_err());
        let pb = WorldModelDetailPb { trajectory_mm: vec![1, 2], ..Default::default() };
        assert!(WorldModelDetail::try_from(pb).is_err());
        let pb = WorldModelDetailPb { robot: 256, ..Default::default() };
        assert_eq!(WorldModelDetail::try_from(pb), Err(OutOfRange { field: "robot", value: 256 }));
        let pb = RobotSetupPb { formation: Some(String::new()), ..Default::default() };
        assert!(matches!(RobotSetup::try_from(pb), Err(SetupError::Formation(_))));
        let pb = RobotSetupPb { formation: Some("x".repeat(200)), ..Default::default() };
        assert!(matches!(RobotSetup::try_from(pb), Err(SetupError::Formation(_))));
        let pb = CoachMessagePb { assignments: vec![CoverAssignmentPb { track: 70_000, ..Default::default() }] };
        assert!(CoachMessage::try_from(pb).is_err());
        let pb = RefereeRelayPb { robot: 1, signal: Some(RefereeSignalPb { score_cyan: 300, ..Default::default() }) };
        assert!(RefereeRelay::try_from(pb).is_err());
        let both = CursorRequestPb {
            wheels: Some(CursorWheelsPb::default()),
            walk: Some(CursorWalkPb::default()),
            ..Default::default()
        };
        assert!(CursorRequest::try_from(both).is_err());
        let strong = CursorRequestPb {
            strike: Some(CursorStrikePb { pass: false, power_permille: 1001 }),
            ..Default::default()
        };
        assert!(CursorRequest::try_from(strong).is_err());
        let long = CursorRequestPb { slot: Some("s".repeat(MAX_SLOT_NAME + 1)), ..Default::default() };
        assert!(CursorRequest::try_from(long).is_err());
        // Absent sub-messages are their defaults, as proto3 reads them.
        let empty = SharedState::try_from(SharedStatePb::default()).unwrap();
        assert_eq!(empty, SharedState::default());
    }
}
