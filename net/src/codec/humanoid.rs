//! The humanoid's remote-operation datagrams (thesis §6.2.1 direct joint
//! control, §6.2.4 the NAO cursor): the station's [`JointsRequest`] and
//! [`SlotPlayRequest`], both signed like every command, and the robot's
//! [`HumanoidTelemetry`] back.
//!
//! ```text
//! Joints      robot u8 · flags u8 (connected, motors) · count u8 · per joint:
//!             parts u8 (target, stiffness) · [target f32] · [stiffness f32]
//! SlotPlay    robot u8 · request u32 · name (u8 length, UTF-8) · keyframes u8 ·
//!             per keyframe: duration ms u16 · joints u8 · per joint: index u8 · angle i16 (0.1 mrad)
//! Telemetry   robot u8 · time f64 · mode u8 · flags u8 · roll, pitch f32 · walk x, y, θ, Hz f32 ·
//!             keyframe u8 · slot name (u8 length; with the has-slot flag) · count u8 ·
//!             per joint: angle, target, stiffness f32 · cursor commands u32 · odometry x, y, θ f32 ·
//!             [cursor stamp u64 · applied at u64 (with the cursor-applied flag)]
//! ```
//!
//! A pose sequence travels compactly (3 bytes a joint, and a keyframe need
//! only name the joints that move) but must fit one signed datagram:
//! [`SlotPlayRequest::new`] refuses one that does not, saying by how much.

use super::frame::{DecodeError, Kind, MAX_DATAGRAM};
use super::wire::{Reader, Writer, bit};
use touchline_agent::humanoid::camera_pose::ImuAngles;
use touchline_agent::humanoid::humanoid_remote::{HumanoidTelemetry, JointTelemetry, JointsCommand, RemoteMode};
use touchline_agent::humanoid::joint_control::JointSetpoint;
use touchline_agent::humanoid::slot_executor::{IndexedKeyframe, SlotSequence};
use touchline_agent::messages::CursorApplied;
use touchline_agent::motion::walk_primitives::WalkCommand;
/// At most this many bytes of a slot behaviour's name, as in the cursor's.
pub use touchline_agent::remote::cursor::MAX_SLOT_NAME;
use touchline_agent::worldstate::RobotId;

/// At most this many joints in a body model on the wire.
pub const MAX_JOINTS: usize = 32;
/// The largest command datagram that still fits a datagram once signed.
pub const MAX_COMMAND_DATAGRAM: usize = MAX_DATAGRAM - crate::command_auth::OVERHEAD;
/// Slot angles travel in units of 0.1 mrad (0.006°).
const ANGLE_UNITS_PER_RAD: f64 = 1e4;
const MS_PER_S: f64 = 1e3;

const JOINTS_FLAG_CONNECTED: u8 = 1 << 0;
const JOINTS_FLAG_MOTORS: u8 = 1 << 1;
const SETPOINT_TARGET: u8 = 1 << 0;
const SETPOINT_STIFFNESS: u8 = 1 << 1;
const TELEMETRY_MOTORS: u8 = 1 << 0;
const TELEMETRY_FALLEN: u8 = 1 << 1;
const TELEMETRY_SLOT_PLAYING: u8 = 1 << 2;
const TELEMETRY_CURSOR: u8 = 1 << 3;
const TELEMETRY_DEADMAN: u8 = 1 << 4;
const TELEMETRY_HAS_SLOT: u8 = 1 << 5;
const TELEMETRY_CURSOR_APPLIED: u8 = 1 << 6;
const TELEMETRY_FLAGS_KNOWN: u8 = 0x7F;

/// The puppeteer's joint command to one robot.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointsRequest {
    pub robot: RobotId,
    pub command: JointsCommand,
}

/// Why a pose sequence cannot be sent.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SlotPlayError {
    #[error("the slot behaviour's name has {len} bytes; at most {MAX_SLOT_NAME} travel")]
    NameTooLong { len: usize },
    #[error("{count} keyframes; at most 255 travel in one command")]
    TooManyKeyframes { count: usize },
    #[error("keyframe {keyframe}: {count} joints; at most {MAX_JOINTS} travel")]
    TooManyJoints { keyframe: usize, count: usize },
    #[error("keyframe {keyframe}: duration {value} s must be between 1 ms and 65.5 s")]
    Duration { keyframe: usize, value: f64 },
    #[error("keyframe {keyframe}: joint {joint} angle {value} rad cannot travel (±3.27 rad)")]
    Angle { keyframe: usize, joint: u8, value: f64 },
    #[error(
        "the sequence needs a {needed}-byte datagram; a signed command holds {MAX_COMMAND_DATAGRAM}: send fewer keyframes, or fewer joints in each"
    )]
    TooLarge { needed: usize },
}

/// A slot behaviour for one robot to play now: checked to fit one signed
/// datagram when made, so it always encodes.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SlotPlayRequest {
    robot: RobotId,
    request: u32,
    sequence: SlotSequence,
}

fn ms(duration_s: f64) -> Option<u16> {
    let v = (duration_s * MS_PER_S).round();
    (duration_s.is_finite() && (1.0..=f64::from(u16::MAX)).contains(&v)).then_some(v as u16)
}

fn angle_units(a: f64) -> Option<i16> {
    let v = (a * ANGLE_UNITS_PER_RAD).round();
    (a.is_finite() && (f64::from(i16::MIN)..=f64::from(i16::MAX)).contains(&v)).then_some(v as i16)
}

impl SlotPlayRequest {
    /// `sequence` for `robot`, request number `request` (the robot plays a
    /// request once however often it arrives). Its angles and durations are
    /// rounded to what travels (0.1 mrad, 1 ms).
    pub fn new(robot: RobotId, request: u32, sequence: SlotSequence) -> Result<Self, SlotPlayError> {
        if sequence.name.len() > MAX_SLOT_NAME {
            return Err(SlotPlayError::NameTooLong { len: sequence.name.len() });
        }
        if sequence.keyframes.len() > usize::from(u8::MAX) {
            return Err(SlotPlayError::TooManyKeyframes { count: sequence.keyframes.len() });
        }
        let mut needed = super::HEADER_LEN + 1 + 4 + 1 + sequence.name.len() + 1;
        let mut rounded = SlotSequence { name: sequence.name, keyframes: Vec::new() };
        for (k, frame) in sequence.keyframes.iter().enumerate() {
            let keyframe = k + 1;
            if frame.joints.len() > MAX_JOINTS {
                return Err(SlotPlayError::TooManyJoints { keyframe, count: frame.joints.len() });
            }
            let d = ms(frame.duration_s).ok_or(SlotPlayError::Duration { keyframe, value: frame.duration_s })?;
            let joints = frame
                .joints
                .iter()
                .map(|&(joint, value)| {
                    let u = angle_units(value).ok_or(SlotPlayError::Angle { keyframe, joint, value })?;
                    Ok((joint, f64::from(u) / ANGLE_UNITS_PER_RAD))
                })
                .collect::<Result<Vec<_>, SlotPlayError>>()?;
            needed += 2 + 1 + 3 * joints.len();
            rounded.keyframes.push(IndexedKeyframe { duration_s: f64::from(d) / MS_PER_S, joints });
        }
        if needed > MAX_COMMAND_DATAGRAM {
            return Err(SlotPlayError::TooLarge { needed });
        }
        Ok(Self { robot, request, sequence: rounded })
    }

    pub fn robot(&self) -> RobotId {
        self.robot
    }
    pub fn request(&self) -> u32 {
        self.request
    }
    pub fn sequence(&self) -> &SlotSequence {
        &self.sequence
    }
}

fn write_name(w: &mut Writer, name: &str) {
    // Lengths were checked where the message was made.
    let bytes = &name.as_bytes()[..name.len().min(MAX_SLOT_NAME)];
    w.u8(bytes.len() as u8);
    for &b in bytes {
        w.u8(b);
    }
}

fn read_name(r: &mut Reader<'_>, field: &'static str) -> Result<String, DecodeError> {
    let len = usize::from(r.u8(field)?);
    if len > MAX_SLOT_NAME {
        return Err(DecodeError::TooMany { field, count: len, max: MAX_SLOT_NAME });
    }
    let bytes = (0..len).map(|_| r.u8(field)).collect::<Result<Vec<u8>, _>>()?;
    String::from_utf8(bytes).map_err(|_| DecodeError::InvalidField(field))
}

/// Encodes the puppeteer's joint command; joints beyond [`MAX_JOINTS`] stay home.
pub fn encode_joints(j: &JointsRequest, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::Joints, sent_unix_us);
    let c = &j.command;
    w.u8(j.robot);
    w.u8(bit(c.connected, JOINTS_FLAG_CONNECTED) | bit(c.motors, JOINTS_FLAG_MOTORS));
    let joints = &c.joints[..c.joints.len().min(MAX_JOINTS)];
    w.count(joints.len());
    for sp in joints {
        w.u8(bit(sp.target.is_some(), SETPOINT_TARGET) | bit(sp.stiffness.is_some(), SETPOINT_STIFFNESS));
        if let Some(t) = sp.target {
            w.f32(t);
        }
        if let Some(s) = sp.stiffness {
            w.f32(s);
        }
    }
    w.finish()
}

pub(super) fn read_joints(r: &mut Reader<'_>) -> Result<JointsRequest, DecodeError> {
    let robot = r.u8("joints.robot")?;
    let flags = r.flags("joints.flags", JOINTS_FLAG_CONNECTED | JOINTS_FLAG_MOTORS)?;
    let count = r.count("joints.setpoints", MAX_JOINTS)?;
    let mut joints = Vec::with_capacity(count);
    for _ in 0..count {
        let parts = r.flags("joints.parts", SETPOINT_TARGET | SETPOINT_STIFFNESS)?;
        let target = if parts & SETPOINT_TARGET != 0 { Some(r.f32("joints.target")?) } else { None };
        let stiffness = if parts & SETPOINT_STIFFNESS != 0 { Some(r.f32("joints.stiffness")?) } else { None };
        joints.push(JointSetpoint { target, stiffness });
    }
    let command = JointsCommand {
        connected: flags & JOINTS_FLAG_CONNECTED != 0,
        motors: flags & JOINTS_FLAG_MOTORS != 0,
        joints,
    };
    Ok(JointsRequest { robot, command })
}

/// Encodes a slot behaviour to play.
pub fn encode_slot_play(p: &SlotPlayRequest, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::SlotPlay, sent_unix_us);
    w.u8(p.robot);
    w.u32(p.request);
    write_name(&mut w, &p.sequence.name);
    w.count(p.sequence.keyframes.len());
    for k in &p.sequence.keyframes {
        // Checked by SlotPlayRequest::new.
        w.u16(ms(k.duration_s).unwrap_or(1));
        w.count(k.joints.len());
        for &(joint, angle) in &k.joints {
            w.u8(joint);
            w.u16(angle_units(angle).unwrap_or(0) as u16);
        }
    }
    w.finish()
}

pub(super) fn read_slot_play(r: &mut Reader<'_>) -> Result<SlotPlayRequest, DecodeError> {
    let robot = r.u8("slot.robot")?;
    let request = r.u32("slot.request")?;
    let name = read_name(r, "slot.name")?;
    let count = r.count("slot.keyframes", usize::from(u8::MAX))?;
    let mut keyframes = Vec::with_capacity(count);
    for _ in 0..count {
        let d = r.u16("slot.duration")?;
        if d == 0 {
            return Err(DecodeError::InvalidField("slot.duration"));
        }
        let n = r.count("slot.joints", MAX_JOINTS)?;
        let mut joints = Vec::with_capacity(n);
        for _ in 0..n {
            let joint = r.u8("slot.joint")?;
            let units = r.u16("slot.angle")? as i16;
            joints.push((joint, f64::from(units) / ANGLE_UNITS_PER_RAD));
        }
        keyframes.push(IndexedKeyframe { duration_s: f64::from(d) / MS_PER_S, joints });
    }
    Ok(SlotPlayRequest { robot, request, sequence: SlotSequence { name, keyframes } })
}

fn mode_code(m: RemoteMode) -> u8 {
    match m {
        RemoteMode::Autonomous => 0,
        RemoteMode::Puppeteer => 1,
        RemoteMode::Cursor => 2,
    }
}

fn mode_from_code(c: u8) -> Option<RemoteMode> {
    match c {
        0 => Some(RemoteMode::Autonomous),
        1 => Some(RemoteMode::Puppeteer),
        2 => Some(RemoteMode::Cursor),
        _ => None,
    }
}

/// Encodes a humanoid's telemetry; joints beyond [`MAX_JOINTS`] stay home.
pub fn encode_humanoid_telemetry(t: &HumanoidTelemetry, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::HumanoidTelemetry, sent_unix_us);
    w.u8(t.robot);
    w.f64(t.time);
    w.u8(mode_code(t.mode));
    w.u8(bit(t.motors, TELEMETRY_MOTORS)
        | bit(t.fallen, TELEMETRY_FALLEN)
        | bit(t.slot_playing, TELEMETRY_SLOT_PLAYING)
        | bit(t.cursor_active, TELEMETRY_CURSOR)
        | bit(t.deadman, TELEMETRY_DEADMAN)
        | bit(t.slot.is_some(), TELEMETRY_HAS_SLOT)
        | bit(t.cursor_applied.is_some(), TELEMETRY_CURSOR_APPLIED));
    w.f32(t.imu.roll);
    w.f32(t.imu.pitch);
    for v in [t.walk.x, t.walk.y, t.walk.theta, t.walk.step_frequency] {
        w.f32(v);
    }
    w.u8(t.slot.as_ref().map_or(0, |s| s.1));
    if let Some((name, _)) = &t.slot {
        write_name(&mut w, name);
    }
    let joints = &t.joints[..t.joints.len().min(MAX_JOINTS)];
    w.count(joints.len());
    for j in joints {
        w.f32(j.angle);
        w.f32(j.target);
        w.f32(j.stiffness);
    }
    w.u32(t.cursor_commands);
    w.f32(t.odometry.position.x);
    w.f32(t.odometry.position.y);
    w.f32(t.odometry.heading);
    if let Some(a) = t.cursor_applied {
        w.u64(a.stamp_unix_us);
        w.u64(a.at_unix_us);
    }
    w.finish()
}

pub(super) fn read_humanoid_telemetry(r: &mut Reader<'_>) -> Result<HumanoidTelemetry, DecodeError> {
    let robot = r.u8("telemetry.robot")?;
    let time = r.f64("telemetry.time")?;
    let mode = mode_from_code(r.u8("telemetry.mode")?).ok_or(DecodeError::InvalidField("telemetry.mode"))?;
    let flags = r.flags("telemetry.flags", TELEMETRY_FLAGS_KNOWN)?;
    let imu = ImuAngles { roll: r.f32("telemetry.imu")?, pitch: r.f32("telemetry.imu")? };
    let walk = WalkCommand {
        x: r.f32("telemetry.walk")?,
        y: r.f32("telemetry.walk")?,
        theta: r.f32("telemetry.walk")?,
        step_frequency: r.f32("telemetry.walk")?,
    };
    let keyframe = r.u8("telemetry.keyframe")?;
    let slot = if flags & TELEMETRY_HAS_SLOT != 0 { Some((read_name(r, "telemetry.slot")?, keyframe)) } else { None };
    let count = r.count("telemetry.joints", MAX_JOINTS)?;
    let mut joints = Vec::with_capacity(count);
    for _ in 0..count {
        let angle = r.f32("telemetry.joints")?;
        let target = r.f32("telemetry.joints")?;
        let stiffness = r.f32("telemetry.joints")?;
        if !(0.0..=1.0).contains(&stiffness) {
            return Err(DecodeError::InvalidField("telemetry.joints"));
        }
        joints.push(JointTelemetry { angle, target, stiffness });
    }
    let cursor_commands = r.u32("telemetry.cursor_commands")?;
    let odometry = touchline_agent::frames::Pose2::new(
        r.f32("telemetry.odometry")?,
        r.f32("telemetry.odometry")?,
        r.f32("telemetry.odometry")?,
    );
    let cursor_applied = if flags & TELEMETRY_CURSOR_APPLIED != 0 {
        Some(CursorApplied {
            stamp_unix_us: r.u64("telemetry.cursor_applied")?,
            at_unix_us: r.u64("telemetry.cursor_applied")?,
        })
    } else {
        None
    };
    Ok(HumanoidTelemetry {
        robot,
        time,
        mode,
        motors: flags & TELEMETRY_MOTORS != 0,
        joints,
        imu,
        fallen: flags & TELEMETRY_FALLEN != 0,
        walk,
        slot,
        slot_playing: flags & TELEMETRY_SLOT_PLAYING != 0,
        cursor_active: flags & TELEMETRY_CURSOR != 0,
        deadman: flags & TELEMETRY_DEADMAN != 0,
        cursor_commands,
        cursor_applied,
        odometry,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::super::{Body, HEADER_LEN, decode};
    use super::*;
    use touchline_agent::humanoid::body_model::BodyModel;
    use touchline_agent::humanoid::slot_executor::SlotLibrary;

    pub(crate) fn sample_joints() -> JointsRequest {
        let mut joints = vec![JointSetpoint::default(); 24];
        joints[0] = JointSetpoint { target: Some(0.5), stiffness: Some(0.25) };
        joints[3] = JointSetpoint { target: Some(-1.5), stiffness: None };
        joints[7] = JointSetpoint { target: None, stiffness: Some(1.0) };
        JointsRequest { robot: 3, command: JointsCommand { connected: true, motors: true, joints } }
    }

    pub(crate) fn sample_telemetry() -> HumanoidTelemetry {
        HumanoidTelemetry {
            robot: 2,
            time: 123.456_789,
            mode: RemoteMode::Cursor,
            motors: true,
            joints: (0..24)
                .map(|i| JointTelemetry { angle: i as f64 * 0.05, target: -(i as f64) * 0.05, stiffness: 0.5 })
                .collect(),
            imu: ImuAngles { roll: 0.03, pitch: -0.02 },
            fallen: true,
            walk: WalkCommand { x: 0.5, y: -0.25, theta: 0.125, step_frequency: 2.0 },
            slot: Some(("kick_left".into(), 3)),
            slot_playing: true,
            cursor_active: true,
            deadman: true,
            cursor_commands: 77,
            cursor_applied: Some(CursorApplied { stamp_unix_us: 1_000, at_unix_us: 3_500 }),
            odometry: touchline_agent::frames::Pose2::new(1.25, -0.5, 0.75),
        }
    }

    pub(crate) fn kick_request() -> SlotPlayRequest {
        let m = BodyModel::builtin_nao();
        let kick = SlotLibrary::builtin(&m).unwrap().get("kick_left").unwrap().clone();
        SlotPlayRequest::new(4, 17, SlotSequence::from_behaviour(&kick, &m).unwrap()).unwrap()
    }

    #[test]
    fn joints_round_trip_with_each_part_optional() {
        let j = sample_joints();
        let Body::Joints(got) = decode(&encode_joints(&j, 5)).unwrap().body else { panic!("wrong kind") };
        assert_eq!(got, j, "these values are exact in f32");
        let off = JointsRequest { robot: 1, command: JointsCommand::default() };
        assert_eq!(decode(&encode_joints(&off, 5)).unwrap().body, Body::Joints(off));
    }

    #[test]
    fn telemetry_round_trips() {
        let t = sample_telemetry();
        let Body::HumanoidTelemetry(got) = decode(&encode_humanoid_telemetry(&t, 5)).unwrap().body else {
            panic!("wrong kind")
        };
        assert_eq!((got.robot, got.time, got.mode, got.slot.clone()), (t.robot, t.time, t.mode, t.slot.clone()));
        assert_eq!(
            (got.motors, got.fallen, got.slot_playing, got.cursor_active, got.deadman),
            (true, true, true, true, true)
        );
        for (g, w) in got.joints.iter().zip(&t.joints) {
            assert!((g.angle - w.angle).abs() < 1e-6 && (g.target - w.target).abs() < 1e-6 && g.stiffness == 0.5);
        }
        assert!((got.walk.y + 0.25).abs() < 1e-9 && (got.imu.roll - 0.03).abs() < 1e-6);
        let quiet = HumanoidTelemetry { slot: None, ..HumanoidTelemetry::default() };
        assert_eq!(decode(&encode_humanoid_telemetry(&quiet, 5)).unwrap().body, Body::HumanoidTelemetry(quiet));
        // A stiffness outside 0..1 is refused.
        let mut bad = sample_telemetry();
        bad.joints[0].stiffness = 2.0;
        assert_eq!(decode(&encode_humanoid_telemetry(&bad, 5)), Err(DecodeError::InvalidField("telemetry.joints")));
    }

    #[test]
    fn a_slot_play_round_trips_to_a_tenth_of_a_milliradian() {
        let p = kick_request();
        let bytes = encode_slot_play(&p, 5);
        let Body::SlotPlay(got) = decode(&bytes).unwrap().body else { panic!("wrong kind") };
        assert_eq!(got, p, "the request holds the rounded values, so it comes back exactly");
        let m = BodyModel::builtin_nao();
        let kick = SlotLibrary::builtin(&m).unwrap().get("kick_left").unwrap().clone();
        let back = got.sequence().to_behaviour(&m).unwrap();
        for (a, b) in back.keyframes.iter().zip(&kick.keyframes) {
            assert_eq!(a.duration_s, b.duration_s);
            for (x, y) in a.joints.values().zip(b.joints.values()) {
                assert!((x - y).abs() <= 0.5 / ANGLE_UNITS_PER_RAD + 1e-12);
            }
        }
        // Compact: 3 bytes a joint.
        let joints: usize = kick.keyframes.iter().map(|k| k.joints.len()).sum();
        assert_eq!(bytes.len(), HEADER_LEN + 1 + 4 + 1 + 9 + 1 + kick.keyframes.len() * 3 + joints * 3);
    }

    #[test]
    fn a_sequence_that_does_not_fit_one_signed_datagram_is_refused_clearly() {
        let full: Vec<(u8, f64)> = (0..24).map(|i| (i, 0.1)).collect();
        let frame = IndexedKeyframe { duration_s: 0.5, joints: full };
        let fits = (MAX_COMMAND_DATAGRAM - (HEADER_LEN + 7 + 4)) / (3 + 3 * 24);
        let seq = |n: usize| SlotSequence { name: "long".into(), keyframes: vec![frame.clone(); n] };
        assert!(SlotPlayRequest::new(1, 1, seq(fits)).is_ok());
        let e = SlotPlayRequest::new(1, 1, seq(fits + 1)).unwrap_err();
        assert!(matches!(e, SlotPlayError::TooLarge { needed } if needed > MAX_COMMAND_DATAGRAM));
        assert!(e.to_string().contains("fewer keyframes"), "{e}");
        let long_name = SlotSequence { name: "n".repeat(MAX_SLOT_NAME + 1), keyframes: vec![] };
        assert!(matches!(SlotPlayRequest::new(1, 1, long_name), Err(SlotPlayError::NameTooLong { .. })));
        let slow =
            SlotSequence { name: "x".into(), keyframes: vec![IndexedKeyframe { duration_s: 99.0, joints: vec![] }] };
        assert!(matches!(SlotPlayRequest::new(1, 1, slow), Err(SlotPlayError::Duration { keyframe: 1, .. })));
        let far = SlotSequence {
            name: "x".into(),
            keyframes: vec![IndexedKeyframe { duration_s: 1.0, joints: vec![(2, 4.0)] }],
        };
        assert!(matches!(SlotPlayRequest::new(1, 1, far), Err(SlotPlayError::Angle { joint: 2, .. })));
    }

    #[test]
    fn bad_fields_are_rejected_by_name() {
        let mut b = encode_joints(&sample_joints(), 0);
        b[HEADER_LEN + 1] = 0x80;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("joints.flags")));
        let mut b = encode_joints(&sample_joints(), 0);
        b[HEADER_LEN + 2] = (MAX_JOINTS + 1) as u8;
        assert!(matches!(decode(&b), Err(DecodeError::TooMany { field: "joints.setpoints", .. })));
        let mut b = encode_joints(&sample_joints(), 0);
        b[HEADER_LEN + 3] = 0x04;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("joints.parts")));
        let mut b = encode_joints(&sample_joints(), 0);
        b[HEADER_LEN + 4..HEADER_LEN + 8].copy_from_slice(&f32::NAN.to_le_bytes());
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("joints.target")));
        let mut b = encode_slot_play(&kick_request(), 0);
        // The first keyframe's duration: after robot, request, name (1 + 9) and the count.
        let at = HEADER_LEN + 1 + 4 + 10 + 1;
        b[at..at + 2].copy_from_slice(&0u16.to_le_bytes());
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("slot.duration")));
        let mut b = encode_slot_play(&kick_request(), 0);
        b[HEADER_LEN + 5] = 0xFF;
        assert!(decode(&b).is_err(), "a name longer than its bytes");
        let mut b = encode_humanoid_telemetry(&sample_telemetry(), 0);
        b[HEADER_LEN + 9] = 7;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("telemetry.mode")));
        for (len, what) in
            [(encode_joints(&sample_joints(), 0), "joints"), (encode_slot_play(&kick_request(), 0), "slot")]
        {
            for cut in HEADER_LEN..len.len() {
                let mut short = len[..cut].to_vec();
                let n = u16::try_from(short.len() - HEADER_LEN).unwrap();
                short[6..8].copy_from_slice(&n.to_le_bytes());
                assert!(decode(&short).is_err(), "{what} cut at {cut}");
            }
        }
    }
}
