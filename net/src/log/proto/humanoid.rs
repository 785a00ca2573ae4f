//! The log form of a humanoid's remote operation (thesis §6.2.1, §6.2.4):
//! its telemetry (channel `/robot/<N>/humanoid`), the puppeteer's joint
//! commands (`/station/joints`) and the slot behaviours sent to play
//! (`/station/slot`). Angles 1 mrad (slot poses 0.1 mrad, as they travel),
//! stiffness and walk fractions 1/1000, step frequency 1 mHz, time 1 µs.

use super::{MM, MRAD, OutOfRange, PERMILLE, bad, fixed, micros, narrow, unfixed, unmicros};
use crate::codec::{CameraRequest, JointsRequest, SlotPlayError, SlotPlayRequest, camera_code, camera_from_code};
use touchline_agent::humanoid::camera_pose::ImuAngles;
use touchline_agent::humanoid::humanoid_remote::{HumanoidTelemetry, JointTelemetry, JointsCommand, RemoteMode};
use touchline_agent::humanoid::joint_control::JointSetpoint;
use touchline_agent::humanoid::slot_executor::{IndexedKeyframe, SlotSequence};
use touchline_agent::motion::walk_primitives::WalkCommand;

/// Millihertz per hertz.
const MHZ: f64 = 1e3;

#[derive(Clone, PartialEq, prost::Message)]
pub struct HumanoidTelemetryPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    #[prost(sint64, tag = "2")]
    pub time_us: i64,
    #[prost(int32, tag = "3")]
    pub mode: i32,
    #[prost(bool, tag = "4")]
    pub motors: bool,
    #[prost(message, repeated, tag = "5")]
    pub joints: Vec<JointTelemetryPb>,
    #[prost(sint32, tag = "6")]
    pub roll_mrad: i32,
    #[prost(sint32, tag = "7")]
    pub pitch_mrad: i32,
    #[prost(bool, tag = "8")]
    pub fallen: bool,
    #[prost(sint32, tag = "9")]
    pub walk_x_permille: i32,
    #[prost(sint32, tag = "10")]
    pub walk_y_permille: i32,
    #[prost(sint32, tag = "11")]
    pub walk_theta_permille: i32,
    #[prost(sint32, tag = "12")]
    pub step_frequency_mhz: i32,
    #[prost(string, optional, tag = "13")]
    pub slot: Option<String>,
    #[prost(uint32, tag = "14")]
    pub keyframe: u32,
    #[prost(bool, tag = "15")]
    pub slot_playing: bool,
    #[prost(bool, tag = "16")]
    pub cursor_active: bool,
    #[prost(bool, tag = "17")]
    pub deadman: bool,
    #[prost(uint32, tag = "18")]
    pub cursor_commands: u32,
    #[prost(sint64, optional, tag = "19")]
    pub cursor_stamp_us: Option<i64>,
    #[prost(sint64, optional, tag = "20")]
    pub cursor_applied_us: Option<i64>,
    #[prost(sint32, tag = "21")]
    pub odometry_x_mm: i32,
    #[prost(sint32, tag = "22")]
    pub odometry_y_mm: i32,
    #[prost(sint32, tag = "23")]
    pub odometry_theta_mrad: i32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct JointTelemetryPb {
    #[prost(sint32, tag = "1")]
    pub angle_mrad: i32,
    #[prost(sint32, tag = "2")]
    pub target_mrad: i32,
    #[prost(uint32, tag = "3")]
    pub stiffness_permille: u32,
}

/// A stiffness of 0..1 from its permille.
fn permille_at_most_one(field: &'static str, v: u32) -> Result<f64, OutOfRange> {
    if v > 1000 {
        return Err(OutOfRange { field, value: i64::from(v) });
    }
    Ok(f64::from(v) / PERMILLE)
}

pub(super) fn remote_mode_code(m: RemoteMode) -> i32 {
    match m {
        RemoteMode::Autonomous => 0,
        RemoteMode::Puppeteer => 1,
        RemoteMode::Cursor => 2,
    }
}

pub(super) fn remote_mode(v: i32) -> Result<RemoteMode, OutOfRange> {
    match v {
        0 => Ok(RemoteMode::Autonomous),
        1 => Ok(RemoteMode::Puppeteer),
        2 => Ok(RemoteMode::Cursor),
        _ => Err(bad("mode", v)),
    }
}

impl From<&HumanoidTelemetry> for HumanoidTelemetryPb {
    fn from(t: &HumanoidTelemetry) -> Self {
        let HumanoidTelemetry {
            robot,
            time,
            mode,
            motors,
            joints,
            imu: ImuAngles { roll, pitch },
            fallen,
            walk: WalkCommand { x, y, theta, step_frequency },
            slot,
            slot_playing,
            cursor_active,
            deadman,
            cursor_commands,
            cursor_applied,
            odometry,
        } = t;
        HumanoidTelemetryPb {
            robot: u32::from(*robot),
            time_us: micros(*time),
            mode: remote_mode_code(*mode),
            motors: *motors,
            joints: joints
                .iter()
                .map(|j| JointTelemetryPb {
                    angle_mrad: fixed(j.angle, MRAD),
                    target_mrad: fixed(j.target, MRAD),
                    stiffness_permille: fixed(j.stiffness, PERMILLE).max(0) as u32,
                })
                .collect(),
            roll_mrad: fixed(*roll, MRAD),
            pitch_mrad: fixed(*pitch, MRAD),
            fallen: *fallen,
            walk_x_permille: fixed(*x, PERMILLE),
            walk_y_permille: fixed(*y, PERMILLE),
            walk_theta_permille: fixed(*theta, PERMILLE),
            step_frequency_mhz: fixed(*step_frequency, MHZ),
            slot: slot.as_ref().map(|s| s.0.clone()),
            keyframe: slot.as_ref().map_or(0, |s| u32::from(s.1)),
            slot_playing: *slot_playing,
            cursor_active: *cursor_active,
            deadman: *deadman,
            cursor_commands: *cursor_commands,
            cursor_stamp_us: cursor_applied.map(|a| i64::try_from(a.stamp_unix_us).unwrap_or(i64::MAX)),
            cursor_applied_us: cursor_applied.map(|a| i64::try_from(a.at_unix_us).unwrap_or(i64::MAX)),
            odometry_x_mm: fixed(odometry.position.x, MM),
            odometry_y_mm: fixed(odometry.position.y, MM),
            odometry_theta_mrad: fixed(odometry.heading, MRAD),
        }
    }
}

impl TryFrom<HumanoidTelemetryPb> for HumanoidTelemetry {
    type Error = OutOfRange;
    fn try_from(pb: HumanoidTelemetryPb) -> Result<Self, OutOfRange> {
        let joints = pb
            .joints
            .iter()
            .map(|j| {
                Ok(JointTelemetry {
                    angle: unfixed(j.angle_mrad, MRAD),
                    target: unfixed(j.target_mrad, MRAD),
                    stiffness: permille_at_most_one("joints.stiffness_permille", j.stiffness_permille)?,
                })
            })
            .collect::<Result<_, OutOfRange>>()?;
        let keyframe = narrow::<u8>("keyframe", pb.keyframe)?;
        Ok(HumanoidTelemetry {
            robot: narrow("robot", pb.robot)?,
            time: unmicros(pb.time_us),
            mode: remote_mode(pb.mode)?,
            motors: pb.motors,
            joints,
            imu: ImuAngles { roll: unfixed(pb.roll_mrad, MRAD), pitch: unfixed(pb.pitch_mrad, MRAD) },
            fallen: pb.fallen,
            walk: WalkCommand {
                x: unfixed(pb.walk_x_permille, PERMILLE),
                y: unfixed(pb.walk_y_permille, PERMILLE),
                theta: unfixed(pb.walk_theta_permille, PERMILLE),
                step_frequency: unfixed(pb.step_frequency_mhz, MHZ),
            },
            slot: pb.slot.map(|s| (s, keyframe)),
            slot_playing: pb.slot_playing,
            cursor_active: pb.cursor_active,
            deadman: pb.deadman,
            cursor_commands: pb.cursor_commands,
            cursor_applied: match (pb.cursor_stamp_us, pb.cursor_applied_us) {
                (Some(stamp), Some(at)) if stamp >= 0 && at >= 0 => Some(touchline_agent::messages::CursorApplied {
                    stamp_unix_us: stamp.unsigned_abs(),
                    at_unix_us: at.unsigned_abs(),
                }),
                (None, None) => None,
                _ => return Err(bad("cursor_applied_us", 0)),
            },
            odometry: touchline_agent::frames::Pose2::new(
                unfixed(pb.odometry_x_mm, MM),
                unfixed(pb.odometry_y_mm, MM),
                unfixed(pb.odometry_theta_mrad, MRAD),
            ),
        })
    }
}

/// A camera-image request the station sent (§6.2.2's live feed).
#[derive(Clone, PartialEq, prost::Message)]
pub struct CameraRequestPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    /// 0 top, 1 bottom.
    #[prost(uint32, tag = "2")]
    pub camera: u32,
    #[prost(uint32, tag = "3")]
    pub request: u32,
    #[prost(uint32, tag = "4")]
    pub reply_port: u32,
}

impl From<&CameraRequest> for CameraRequestPb {
    fn from(r: &CameraRequest) -> Self {
        CameraRequestPb {
            robot: u32::from(r.robot),
            camera: u32::from(camera_code(r.camera)),
            request: r.request,
            reply_port: u32::from(r.reply_port),
        }
    }
}

impl TryFrom<CameraRequestPb> for CameraRequest {
    type Error = OutOfRange;
    fn try_from(pb: CameraRequestPb) -> Result<Self, OutOfRange> {
        let bad = OutOfRange { field: "camera", value: i64::from(pb.camera) };
        let camera = u8::try_from(pb.camera).ok().and_then(camera_from_code).ok_or(bad)?;
        Ok(CameraRequest {
            robot: narrow("robot", pb.robot)?,
            camera,
            request: pb.request,
            reply_port: narrow("reply_port", pb.reply_port)?,
        })
    }
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct JointsRequestPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    #[prost(bool, tag = "2")]
    pub connected: bool,
    #[prost(bool, tag = "3")]
    pub motors: bool,
    #[prost(message, repeated, tag = "4")]
    pub joints: Vec<JointSetpointPb>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct JointSetpointPb {
    #[prost(sint32, optional, tag = "1")]
    pub target_mrad: Option<i32>,
    #[prost(uint32, optional, tag = "2")]
    pub stiffness_permille: Option<u32>,
}

impl From<&JointsRequest> for JointsRequestPb {
    fn from(j: &JointsRequest) -> Self {
        let JointsRequest { robot, command: JointsCommand { connected, motors, joints } } = j;
        JointsRequestPb {
            robot: u32::from(*robot),
            connected: *connected,
            motors: *motors,
            joints: joints
                .iter()
                .map(|sp| JointSetpointPb {
                    target_mrad: sp.target.map(|t| fixed(t, MRAD)),
                    // Stiffness as sent, even out of range: the robot clamps it.
                    stiffness_permille: sp.stiffness.map(|s| fixed(s, PERMILLE).max(0) as u32),
                })
                .collect(),
        }
    }
}

impl TryFrom<JointsRequestPb> for JointsRequest {
    type Error = OutOfRange;
    fn try_from(pb: JointsRequestPb) -> Result<Self, OutOfRange> {
        let joints = pb
            .joints
            .iter()
            .map(|sp| {
                let stiffness = sp
                    .stiffness_permille
                    .map(|s| {
                        i32::try_from(s)
                            .map(|s| unfixed(s, PERMILLE))
                            .map_err(|_| OutOfRange { field: "joints.stiffness_permille", value: i64::from(s) })
                    })
                    .transpose()?;
                Ok(JointSetpoint { target: sp.target_mrad.map(|t| unfixed(t, MRAD)), stiffness })
            })
            .collect::<Result<_, OutOfRange>>()?;
        Ok(JointsRequest {
            robot: narrow("robot", pb.robot)?,
            command: JointsCommand { connected: pb.connected, motors: pb.motors, joints },
        })
    }
}

/// Slot angles in the log as on the wire: 0.1 mrad.
const TENTH_MRAD: f64 = 1e4;

#[derive(Clone, PartialEq, prost::Message)]
pub struct SlotPlayRequestPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    #[prost(uint32, tag = "2")]
    pub request: u32,
    #[prost(string, tag = "3")]
    pub name: String,
    #[prost(message, repeated, tag = "4")]
    pub keyframes: Vec<SlotKeyframePb>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct SlotKeyframePb {
    #[prost(uint32, tag = "1")]
    pub duration_ms: u32,
    #[prost(uint32, repeated, tag = "2")]
    pub joints: Vec<u32>,
    #[prost(sint32, repeated, tag = "3")]
    pub angles_tenth_mrad: Vec<i32>,
}

impl From<&SlotPlayRequest> for SlotPlayRequestPb {
    fn from(p: &SlotPlayRequest) -> Self {
        let s = p.sequence();
        SlotPlayRequestPb {
            robot: u32::from(p.robot()),
            request: p.request(),
            name: s.name.clone(),
            keyframes: s
                .keyframes
                .iter()
                .map(|k| SlotKeyframePb {
                    duration_ms: fixed(k.duration_s, 1e3).max(0) as u32,
                    joints: k.joints.iter().map(|j| u32::from(j.0)).collect(),
                    angles_tenth_mrad: k.joints.iter().map(|j| fixed(j.1, TENTH_MRAD)).collect(),
                })
                .collect(),
        }
    }
}

/// A logged slot request that cannot be rebuilt.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SlotLogError {
    #[error(transparent)]
    Range(#[from] OutOfRange),
    #[error("keyframe {0}: as many joints as angles are needed")]
    Lengths(usize),
    #[error(transparent)]
    Slot(#[from] SlotPlayError),
}

impl TryFrom<SlotPlayRequestPb> for SlotPlayRequest {
    type Error = SlotLogError;
    fn try_from(pb: SlotPlayRequestPb) -> Result<Self, SlotLogError> {
        let keyframes = pb
            .keyframes
            .iter()
            .enumerate()
            .map(|(k, f)| {
                if f.joints.len() != f.angles_tenth_mrad.len() {
                    return Err(SlotLogError::Lengths(k + 1));
                }
                let joints = f
                    .joints
                    .iter()
                    .zip(&f.angles_tenth_mrad)
                    .map(|(&j, &a)| Ok((narrow::<u8>("keyframes.joints", j)?, unfixed(a, TENTH_MRAD))))
                    .collect::<Result<_, OutOfRange>>()?;
                Ok(IndexedKeyframe { duration_s: f64::from(f.duration_ms) / 1e3, joints })
            })
            .collect::<Result<_, SlotLogError>>()?;
        Ok(SlotPlayRequest::new(narrow("robot", pb.robot)?, pb.request, SlotSequence { name: pb.name, keyframes })?)
    }
}
