//! The log form of the operator's cursor (channel `/station/cursor`).

use super::{MM, MRAD, OutOfRange, calibration, calibration_code, fixed, grabber, grabber_code, narrow};
use super::{PERMILLE, unfixed};
use crate::codec::CursorRequest;
use touchline_agent::remote::cursor::{CursorCommand, CursorMotion, MAX_SLOT_NAME, Strike};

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
