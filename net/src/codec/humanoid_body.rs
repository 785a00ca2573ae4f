//! A humanoid's body and agent on the local RTDB (issue 21, [`humanoid_io`]):
//! the body's [`HumanoidSensorFrame`] (kind 13), each camera frame it
//! carries as its own [`VisionFrame`] datagram (kind 14, sent just before
//! the frame), and the agent's [`HumanoidCommand`] (kind 15).
//!
//! ```text
//! Sensors  robot u8 · team u8 · time f64 · flags u8 (fallen, penalised, cursor applied) ·
//!          joints u8 · per joint: position, stiffness, current, temperature f32 ·
//!          accelerometer 3×f32 · gyroscope 3×f32 · roll, pitch f32 · fsr 8×f32 ·
//!          battery f32 · sonar 2×f32 · touch u16 · odometry vx, vy, ω f32 ·
//!          [cursor stamp u64 · applied at u64]
//! Vision   robot u8 · camera u8 · capture time f64 · flags u8 (ball) · [ball u, v f32] ·
//!          lines u8 · posts u8 · per pixel: u, v f32
//! Command  robot u8 · flags u8 (joints, soft, camera) · walk x, y, θ, Hz f32 · head yaw, pitch f32 ·
//!          cursor stamp u64 · [camera u8 · request u32] · [joints u8 · per joint: target, stiffness f32]
//! ```
//!
//! [`humanoid_io`]: touchline_agent::humanoid::humanoid_io

use super::camera_frame::{camera_code, camera_from_code};
use super::frame::{DecodeError, HEADER_LEN, Kind, MAX_DATAGRAM};
use super::humanoid::MAX_JOINTS;
use super::wire::{F32, F64, Reader, U8, U16, U64, Writer, bit, evenly_spaced, team_code, team_from_code};
use touchline_agent::frames::Twist2;
use touchline_agent::humanoid::camera_pose::ImuAngles;
use touchline_agent::humanoid::humanoid_io::{
    CameraShot, FOOT_SENSORS, HumanoidCommand, HumanoidSensorFrame, JointReading, TOUCH_SENSORS,
};
use touchline_agent::humanoid::joint_control::JointDrive;
use touchline_agent::humanoid::projection::Pixel;
use touchline_agent::humanoid::vision_frame::VisionFrame;
use touchline_agent::messages::CursorApplied;
use touchline_agent::motion::walk_primitives::WalkCommand;
use touchline_agent::worldstate::RobotId;

/// At most this many line pixels travel in one camera frame (more are thinned evenly).
pub const MAX_VISION_LINE_PIXELS: usize = 150;
/// At most this many goal-post feet travel in one camera frame.
pub const MAX_VISION_POSTS: usize = 4;

const SENSOR_FALLEN: u8 = 1 << 0;
const SENSOR_PENALISED: u8 = 1 << 1;
const SENSOR_CURSOR_APPLIED: u8 = 1 << 2;
const SENSOR_FLAGS_KNOWN: u8 = 0x07;
const VISION_BALL: u8 = 1 << 0;
const COMMAND_JOINTS: u8 = 1 << 0;
const COMMAND_SOFT: u8 = 1 << 1;
const COMMAND_CAMERA: u8 = 1 << 2;
const COMMAND_FLAGS_KNOWN: u8 = 0x07;
const TOUCH_KNOWN: u16 = (1 << TOUCH_SENSORS) - 1;

const JOINT_READING_LEN: usize = 4 * F32;
const SENSOR_FIXED_LEN: usize = 3 * U8 + F64 + U8 + (3 + 3 + 2 + FOOT_SENSORS + 1 + 2 + 3) * F32 + U16 + 2 * U64;
const VISION_FIXED_LEN: usize = 2 * U8 + F64 + U8 + 2 * F32 + 2 * U8;
const COMMAND_FIXED_LEN: usize = 2 * U8 + 6 * F32 + U64 + U8 + U8 + super::wire::U32;
const _: () = assert!(HEADER_LEN + SENSOR_FIXED_LEN + MAX_JOINTS * JOINT_READING_LEN <= MAX_DATAGRAM);
const _: () =
    assert!(HEADER_LEN + VISION_FIXED_LEN + (MAX_VISION_LINE_PIXELS + MAX_VISION_POSTS) * 2 * F32 <= MAX_DATAGRAM);
const _: () = assert!(HEADER_LEN + COMMAND_FIXED_LEN + MAX_JOINTS * 2 * F32 <= MAX_DATAGRAM);
const _: () = assert!(MAX_VISION_LINE_PIXELS <= u8::MAX as usize);

/// Encodes a sensor frame without its camera frames (see [`encode_vision_frame`]).
/// Joints beyond [`MAX_JOINTS`] are not sent.
pub fn encode_humanoid_sensors(f: &HumanoidSensorFrame, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::HumanoidSensors, sent_unix_us);
    w.u8(f.robot);
    w.u8(team_code(f.team));
    w.f64(f.time);
    w.u8(bit(f.fallen, SENSOR_FALLEN)
        | bit(f.penalised, SENSOR_PENALISED)
        | bit(f.cursor_applied.is_some(), SENSOR_CURSOR_APPLIED));
    w.count(f.joints.len().min(MAX_JOINTS));
    for j in f.joints.iter().take(MAX_JOINTS) {
        w.f32(j.position);
        w.f32_raw(j.stiffness);
        w.f32_raw(j.current);
        w.f32_raw(j.temperature);
    }
    for v in f.accelerometer.iter().chain(&f.gyroscope) {
        w.f32_raw(*v);
    }
    w.f32(f.imu.roll);
    w.f32(f.imu.pitch);
    for v in &f.fsr {
        w.f32_raw(*v);
    }
    w.f32_raw(f.battery);
    w.f32_raw(f.sonar[0]);
    w.f32_raw(f.sonar[1]);
    w.u16(f.touch & TOUCH_KNOWN);
    w.f32(f.odometry.vx);
    w.f32(f.odometry.vy);
    w.f32(f.odometry.omega);
    if let Some(a) = f.cursor_applied {
        w.u64(a.stamp_unix_us);
        w.u64(a.at_unix_us);
    }
    w.finish()
}

fn unit(r: &mut Reader<'_>, field: &'static str) -> Result<f32, DecodeError> {
    let v = r.f32_raw(field)?;
    if (0.0..=1.0).contains(&v) { Ok(v) } else { Err(DecodeError::InvalidField(field)) }
}

pub(super) fn read_humanoid_sensors(r: &mut Reader<'_>) -> Result<HumanoidSensorFrame, DecodeError> {
    let robot = r.u8("robot")?;
    let team = team_from_code(r.u8("team")?).ok_or(DecodeError::InvalidField("team"))?;
    let time = r.f64("time")?;
    let flags = r.flags("flags", SENSOR_FLAGS_KNOWN)?;
    let n = r.count("joints", MAX_JOINTS)?;
    if r.rest.len() < n * JOINT_READING_LEN {
        return Err(DecodeError::PayloadTooShort("joints"));
    }
    let mut joints = Vec::with_capacity(n);
    for _ in 0..n {
        let position = r.f32("joint position")?;
        let stiffness = unit(r, "joint stiffness")?;
        joints.push(JointReading {
            position,
            stiffness,
            current: r.f32_raw("joint current")?,
            temperature: r.f32_raw("joint temperature")?,
        });
    }
    let mut three =
        |field| -> Result<[f32; 3], DecodeError> { Ok([r.f32_raw(field)?, r.f32_raw(field)?, r.f32_raw(field)?]) };
    let accelerometer = three("accelerometer")?;
    let gyroscope = three("gyroscope")?;
    let imu = ImuAngles { roll: r.f32("roll")?, pitch: r.f32("pitch")? };
    let mut fsr = [0.0; FOOT_SENSORS];
    for v in &mut fsr {
        *v = r.f32_raw("fsr")?;
    }
    let battery = unit(r, "battery")?;
    let sonar = [r.f32_raw("sonar")?, r.f32_raw("sonar")?];
    let touch = r.u16("touch")?;
    if touch & !TOUCH_KNOWN != 0 {
        return Err(DecodeError::InvalidField("touch"));
    }
    let odometry = Twist2 { vx: r.f32("odometry")?, vy: r.f32("odometry")?, omega: r.f32("odometry")? };
    let cursor_applied = if flags & SENSOR_CURSOR_APPLIED != 0 {
        Some(CursorApplied { stamp_unix_us: r.u64("cursor stamp")?, at_unix_us: r.u64("cursor applied")? })
    } else {
        None
    };
    Ok(HumanoidSensorFrame {
        robot,
        team,
        time,
        joints,
        accelerometer,
        gyroscope,
        imu,
        fsr,
        battery,
        sonar,
        touch,
        fallen: flags & SENSOR_FALLEN != 0,
        penalised: flags & SENSOR_PENALISED != 0,
        odometry,
        cursor_applied,
        vision: Vec::new(),
    })
}

/// Robot `robot`'s camera frame. Line pixels beyond [`MAX_VISION_LINE_PIXELS`]
/// are thinned evenly, so the frame keeps its whole extent.
pub fn encode_vision_frame(robot: RobotId, f: &VisionFrame, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::HumanoidVision, sent_unix_us);
    w.u8(robot);
    w.u8(camera_code(f.camera));
    w.f64(f.capture_time);
    w.u8(bit(f.ball.is_some(), VISION_BALL));
    if let Some(b) = f.ball {
        w.point(b.u, b.v);
    }
    w.count(f.line_pixels.len().min(MAX_VISION_LINE_PIXELS));
    w.count(f.posts.len().min(MAX_VISION_POSTS));
    for p in evenly_spaced(&f.line_pixels, MAX_VISION_LINE_PIXELS).chain(f.posts.iter().take(MAX_VISION_POSTS)) {
        w.point(p.u, p.v);
    }
    w.finish()
}

fn pixels(r: &mut Reader<'_>, field: &'static str, n: usize) -> Result<Vec<Pixel>, DecodeError> {
    if r.rest.len() < n * 2 * F32 {
        return Err(DecodeError::PayloadTooShort(field));
    }
    (0..n).map(|_| r.point(field).map(|(u, v)| Pixel { u, v })).collect()
}

pub(super) fn read_vision_frame(r: &mut Reader<'_>) -> Result<(RobotId, VisionFrame), DecodeError> {
    let robot = r.u8("robot")?;
    let camera = camera_from_code(r.u8("camera")?).ok_or(DecodeError::InvalidField("camera"))?;
    let capture_time = r.f64("capture time")?;
    let flags = r.flags("flags", VISION_BALL)?;
    let ball = if flags & VISION_BALL != 0 {
        let (u, v) = r.point("ball")?;
        Some(Pixel { u, v })
    } else {
        None
    };
    let lines = r.count("line pixels", MAX_VISION_LINE_PIXELS)?;
    let posts = r.count("posts", MAX_VISION_POSTS)?;
    let line_pixels = pixels(r, "line pixels", lines)?;
    let posts = pixels(r, "posts", posts)?;
    Ok((robot, VisionFrame { camera, capture_time, line_pixels, ball, posts }))
}

pub fn encode_humanoid_command(c: &HumanoidCommand, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::HumanoidCommand, sent_unix_us);
    w.u8(c.robot);
    w.u8(bit(c.joints.is_some(), COMMAND_JOINTS)
        | bit(c.soft, COMMAND_SOFT)
        | bit(c.camera_request.is_some(), COMMAND_CAMERA));
    for v in [c.walk.x, c.walk.y, c.walk.theta, c.walk.step_frequency, c.head[0], c.head[1]] {
        w.f32(v);
    }
    w.u64(c.cursor_stamp_unix_us);
    if let Some(shot) = c.camera_request {
        w.u8(camera_code(shot.camera));
        w.u32(shot.request);
    }
    if let Some(joints) = &c.joints {
        w.count(joints.len().min(MAX_JOINTS));
        for d in joints.iter().take(MAX_JOINTS) {
            w.f32(d.target);
            w.f32(d.stiffness);
        }
    }
    w.finish()
}

pub(super) fn read_humanoid_command(r: &mut Reader<'_>) -> Result<HumanoidCommand, DecodeError> {
    let robot = r.u8("robot")?;
    let flags = r.flags("flags", COMMAND_FLAGS_KNOWN)?;
    let walk =
        WalkCommand { x: r.f32("walk")?, y: r.f32("walk")?, theta: r.f32("walk")?, step_frequency: r.f32("walk")? };
    let head = [r.f32("head")?, r.f32("head")?];
    let cursor_stamp_unix_us = r.u64("cursor stamp")?;
    let camera_request = if flags & COMMAND_CAMERA != 0 {
        let camera = camera_from_code(r.u8("camera")?).ok_or(DecodeError::InvalidField("camera"))?;
        Some(CameraShot { camera, request: r.u32("camera request")? })
    } else {
        None
    };
    let joints = if flags & COMMAND_JOINTS != 0 {
        let n = r.count("joints", MAX_JOINTS)?;
        if r.rest.len() < n * 2 * F32 {
            return Err(DecodeError::PayloadTooShort("joints"));
        }
        let mut drives = Vec::with_capacity(n);
        for _ in 0..n {
            let target = r.f32("joint target")?;
            let stiffness = f64::from(unit(r, "joint stiffness")?);
            drives.push(JointDrive { target, stiffness });
        }
        Some(drives)
    } else {
        None
    };
    Ok(HumanoidCommand {
        robot,
        walk,
        head,
        joints,
        cursor_stamp_unix_us,
        soft: flags & COMMAND_SOFT != 0,
        camera_request,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::{Body, decode};
    use touchline_agent::humanoid::body_model::CameraId;
    use touchline_agent::worldstate::TeamColour;

    fn frame() -> HumanoidSensorFrame {
        HumanoidSensorFrame {
            robot: 4,
            team: TeamColour::Magenta,
            time: 12.25,
            joints: (0..26)
                .map(|i| JointReading {
                    position: 0.01 * f64::from(i),
                    stiffness: 0.5,
                    current: 0.2,
                    temperature: 31.0,
                })
                .collect(),
            accelerometer: [0.1, -0.2, -9.81],
            gyroscope: [0.01, 0.02, 0.03],
            imu: ImuAngles { roll: 0.03125, pitch: -0.0625 },
            fsr: [0.5; FOOT_SENSORS],
            battery: 0.75,
            sonar: [1.5, 2.5],
            touch: 0b1001,
            fallen: true,
            penalised: false,
            odometry: Twist2 { vx: 0.015625, vy: -0.00390625, omega: 0.0078125 },
            cursor_applied: Some(CursorApplied { stamp_unix_us: 5, at_unix_us: 9 }),
            vision: Vec::new(),
        }
    }

    #[test]
    fn a_sensor_frame_round_trips_and_its_size_is_fixed_per_joint() {
        let f = frame();
        let bytes = encode_humanoid_sensors(&f, 7);
        assert!(bytes.len() <= MAX_DATAGRAM, "{}", bytes.len());
        let d = decode(&bytes).unwrap();
        let Body::HumanoidSensors(got) = d.body else { panic!("wrong kind") };
        assert_eq!(got.joints.len(), 26);
        assert!((got.joints[5].position - 0.05).abs() < 1e-6);
        assert_eq!((got.fsr, got.battery, got.sonar, got.touch), (f.fsr, f.battery, f.sonar, f.touch));
        assert_eq!(
            (got.imu, got.odometry, got.cursor_applied, got.fallen),
            (f.imu, f.odometry, f.cursor_applied, true)
        );
        assert_eq!((got.robot, got.team, got.time, d.sent_unix_us), (4, TeamColour::Magenta, 12.25, 7));
    }

    #[test]
    fn a_bad_stiffness_battery_or_touch_bit_is_refused() {
        let mut f = frame();
        f.joints[3].stiffness = 1.5;
        assert!(decode(&encode_humanoid_sensors(&f, 0)).is_err());
        let mut f = frame();
        f.battery = -0.1;
        assert!(decode(&encode_humanoid_sensors(&f, 0)).is_err());
        let mut bytes = encode_humanoid_sensors(&frame(), 0);
        // touch is the u16 before the odometry and the cursor stamps.
        let at = bytes.len() - 2 * U64 - 3 * F32 - U16;
        bytes[at + 1] = 0x80;
        assert_eq!(decode(&bytes).unwrap_err(), DecodeError::InvalidField("touch"));
        for len in 0..bytes.len() {
            assert!(decode(&bytes[..len]).is_err(), "truncated to {len}");
        }
    }

    #[test]
    fn a_vision_frame_round_trips_and_many_line_pixels_are_thinned_over_the_whole_frame() {
        let line_pixels: Vec<Pixel> = (0..400).map(|i| Pixel { u: f64::from(i), v: 240.0 }).collect();
        let f = VisionFrame {
            camera: CameraId::Bottom,
            capture_time: 3.5,
            line_pixels,
            ball: Some(Pixel { u: 10.5, v: 20.25 }),
            posts: vec![Pixel { u: 1.0, v: 2.0 }],
        };
        let bytes = encode_vision_frame(2, &f, 0);
        assert!(bytes.len() <= MAX_DATAGRAM);
        let Body::HumanoidVision(robot, got) = decode(&bytes).unwrap().body else { panic!("wrong kind") };
        assert_eq!(
            (robot, got.camera, got.capture_time, got.ball, got.posts.clone()),
            (2, f.camera, 3.5, f.ball, f.posts)
        );
        assert_eq!(got.line_pixels.len(), MAX_VISION_LINE_PIXELS);
        assert!(got.line_pixels.first().unwrap().u < 5.0 && got.line_pixels.last().unwrap().u > 390.0);
    }

    #[test]
    fn a_command_round_trips_with_and_without_joints() {
        let walk = WalkCommand { x: 0.5, y: -0.25, theta: 0.125, step_frequency: 2.0 };
        let mut c = HumanoidCommand {
            robot: 3,
            walk,
            head: [0.25, -0.5],
            joints: None,
            cursor_stamp_unix_us: 99,
            soft: false,
            camera_request: Some(CameraShot { camera: CameraId::Bottom, request: 7 }),
        };
        let got = |c: &HumanoidCommand| match decode(&encode_humanoid_command(c, 0)).unwrap().body {
            Body::HumanoidCommand(g) => g,
            other => panic!("{other:?}"),
        };
        assert_eq!(got(&c), c);
        c.joints = Some(vec![JointDrive { target: 0.5, stiffness: 0.25 }; 26]);
        assert_eq!(got(&c), c);
        let safe = HumanoidCommand::safe(5);
        assert_eq!(got(&safe), safe);
        c.joints = Some(vec![JointDrive { target: 0.5, stiffness: 2.0 }]);
        assert!(decode(&encode_humanoid_command(&c, 0)).is_err());
    }
}
