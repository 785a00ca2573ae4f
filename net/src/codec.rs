//! The one wire format of Touchline: a compact, little-endian binary codec
//! inside a versioned, length-checked envelope.
//!
//! Every datagram, whether it crosses the team network (UDP) or the local
//! RTDB (iceoryx2), is
//!
//! ```text
//! offset  size  field
//!      0     4  magic "TLNT"
//!      4     1  version (= VERSION)
//!      5     1  kind (Kind code)
//!      6     2  payload length in bytes, u16
//!      8     8  sender wall clock, µs since the UNIX epoch, u64
//!     16     n  payload
//! ```
//!
//! Positions, velocities and angles travel as `f32` (sub-millimetre at field
//! scale, and half the bytes); times stay `f64` so that long runs keep their
//! microseconds. The decoder trusts nothing: it checks the envelope, that
//! the payload is consumed exactly, every enum code, every float's
//! finiteness and every list's count, and it never panics.

use touchline_agent::coach::CoverAssignment;
use touchline_agent::cursor::{CursorCommand, CursorMotion, MAX_SLOT_NAME, Strike};
use touchline_agent::detail::{ObstacleOutline, WorldModelDetail};
use touchline_agent::formation::{FormationName, MAX_FORMATION_NAME};
use touchline_agent::frames::{Point2, Point3, Pose2, Robot, Twist2, Vec2};
use touchline_agent::grabber::{ArmReading, GrabberCalibration, GrabberMode, GrabberReading};
use touchline_agent::messages::{
    ActuatorCommand, BatteryReading, CursorApplied, FrontalBlob, KickerReading, RefereePhase, RefereeSignal,
    SensorFrame, SetPiece,
};
use touchline_agent::msl_telemetry::{CursorState, MAX_BATTERIES, MslTelemetry};
use touchline_agent::odometry_pose::OdometryPose;
use touchline_agent::worldstate::{
    BallRecord, Behaviour, Coordination, FieldVelocity, GoalColour, ObstacleRecord, PassLine, RobotFlags, RobotId,
    RobotRecord, Role, SharedState, TeamColour,
};

mod humanoid;
pub use humanoid::{
    JointsRequest, MAX_COMMAND_DATAGRAM, MAX_JOINTS, SlotPlayError, SlotPlayRequest, encode_humanoid_telemetry,
    encode_joints, encode_slot_play,
};

/// One sample of each humanoid kind, for tests across the crate.
#[cfg(test)]
pub(crate) fn humanoid_samples() -> (JointsRequest, SlotPlayRequest, touchline_agent::humanoid_remote::HumanoidTelemetry)
{
    (humanoid::tests::sample_joints(), humanoid::tests::kick_request(), humanoid::tests::sample_telemetry())
}

/// First four bytes of every datagram.
pub const MAGIC: [u8; 4] = *b"TLNT";
/// The format version this build writes and reads.
pub const VERSION: u8 = 6;
/// Bytes before the payload.
pub const HEADER_LEN: usize = 16;
/// The largest datagram either side accepts: below a 1500-byte Ethernet MTU
/// after IP and UDP headers, so a datagram is never fragmented.
pub const MAX_DATAGRAM: usize = 1400;

/// At most this many obstacles travel in a shared state.
pub const MAX_SHARED_OBSTACLES: usize = 16;
/// At most this many line points travel in a sensor frame.
pub const MAX_LINE_POINTS: usize = 104;
/// At most this many obstacle border points travel in a sensor frame.
pub const MAX_OBSTACLE_POINTS: usize = 32;
/// At most this many ball candidates travel in a sensor frame.
pub const MAX_BALL_CANDIDATES: usize = 12;
/// At most this many line points travel in a world-model detail.
pub const MAX_DETAIL_LINE_POINTS: usize = 64;
/// At most this many raw ball measurements travel in a world-model detail.
pub const MAX_DETAIL_BALLS: usize = 8;
/// At most this many obstacle outlines travel in a world-model detail.
pub const MAX_DETAIL_OBSTACLES: usize = 16;
/// At most this many trajectory samples travel in a world-model detail.
pub const MAX_DETAIL_TRAJECTORY: usize = 16;
/// At most this many frontal-camera ball blobs travel in a sensor frame.
pub const MAX_FRONTAL_BLOBS: usize = 4;
/// At most this many depth-sensor balls travel in a sensor frame.
pub const MAX_DEPTH_BALLS: usize = 4;

const MAGIC_RANGE: std::ops::Range<usize> = 0..4;
const VERSION_OFFSET: usize = 4;
const KIND_OFFSET: usize = 5;
const LENGTH_RANGE: std::ops::Range<usize> = 6..8;
const TIMESTAMP_RANGE: std::ops::Range<usize> = 8..16;

const F32: usize = 4;
const F64: usize = 8;
const U64: usize = 8;
const U8: usize = 1;
const U16: usize = 2;
const U32: usize = 4;
const POINT_F32: usize = 2 * F32;

/// id, role, behaviour, team, goal, flags; pose (3), velocity (3), battery, quality.
const ROBOT_RECORD_LEN: usize = 7 * U8 + 8 * F32;
/// flags; position, relative, velocity.
const BALL_RECORD_LEN: usize = U8 + 3 * POINT_F32;
/// id (u16), flags, position, radius.
const OBSTACLE_LEN: usize = 2 * U8 + U8 + POINT_F32 + F32;
/// At most this many cover duties in one coach message (a team's field players).
pub const MAX_COVER_ASSIGNMENTS: usize = 8;
/// robot, track, opponent, cover point.
const COVER_LEN: usize = U8 + 2 * U8 + 2 * POINT_F32;
const _: () = assert!(HEADER_LEN + U8 + MAX_COVER_ASSIGNMENTS * COVER_LEN <= MAX_DATAGRAM);
/// pass line, pass target, covered track.
const COORDINATION_LEN: usize = 2 * U8 + 2 * U8;
/// robot, ball, agent time, cycle, coordination, obstacle count, obstacles.
const MAX_SHARED_STATE_PAYLOAD: usize =
    ROBOT_RECORD_LEN + BALL_RECORD_LEN + F64 + U32 + COORDINATION_LEN + U8 + MAX_SHARED_OBSTACLES * OBSTACLE_LEN;
/// phase, set piece, kicker, two scores.
const REFEREE_LEN: usize = 5 * U8;
/// robot, flags, referee.
const REFEREE_RELAY_PAYLOAD: usize = 2 * U8 + REFEREE_LEN;
/// robot, team, time, heading, compass, odometry (3), battery, flags, referee, five counts.
const SENSOR_FIXED_LEN: usize = 2 * U8 + F64 + 2 * F32 + 3 * F32 + F32 + U8 + REFEREE_LEN + 5 * U8;
/// The body's hardware: battery count and batteries, kicker volts, flags,
/// grabber mode, two arms (raw, low, high), an applied cursor stamp pair.
const MAX_BODY_BLOCK_LEN: usize = U8 + MAX_BATTERIES * 2 * F32 + F32 + U8 + U8 + 2 * 3 * U16 + 2 * U64;
const MAX_SENSOR_FRAME_PAYLOAD: usize = SENSOR_FIXED_LEN
    + (MAX_LINE_POINTS + MAX_OBSTACLE_POINTS + MAX_BALL_CANDIDATES) * POINT_F32
    + (MAX_FRONTAL_BLOBS + MAX_DEPTH_BALLS) * 3 * F32
    + MAX_BODY_BLOCK_LEN;
/// robot, frame time, velocity (3), kick speed, elevation and power, flags,
/// localization heading, grabber mode, calibration, cursor stamp.
const ACTUATOR_COMMAND_PAYLOAD: usize = U8 + F64 + 3 * F32 + 3 * F32 + U8 + F32 + 2 * U8 + U64;
/// robot, time, the body block, compass, yaw, odometry (3), velocity (3),
/// cursor flags, request, commands, commanded velocity (3).
const MAX_TELEMETRY_PAYLOAD: usize = U8 + F64 + MAX_BODY_BLOCK_LEN + 2 * F32 + 6 * F32 + U8 + 2 * U32 + 3 * F32;
const _: () = assert!(HEADER_LEN + MAX_TELEMETRY_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(MAX_BATTERIES <= MAX_COUNT);

/// robot, motion tag and four values, strike tag and power, slot length
/// and bytes, request, grabber mode, calibration.
const MAX_CURSOR_PAYLOAD: usize = U8 + U8 + 4 * F32 + U8 + F32 + U8 + MAX_SLOT_NAME + U32 + U8 + U8;
const _: () = assert!(HEADER_LEN + MAX_CURSOR_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(MAX_SLOT_NAME <= MAX_COUNT);

/// left, right, id.
const OUTLINE_LEN: usize = 2 * POINT_F32 + 2 * U8;
/// robot, agent time, four counts, crossing flag, lists, crossing point.
const MAX_DETAIL_PAYLOAD: usize = U8
    + F64
    + 5 * U8
    + (MAX_DETAIL_LINE_POINTS + MAX_DETAIL_BALLS) * POINT_F32
    + MAX_DETAIL_OBSTACLES * OUTLINE_LEN
    + MAX_DETAIL_TRAJECTORY * 3 * F32
    + POINT_F32;

// The caps are chosen so that the largest message of each kind fits one
// datagram; these fail to compile if a field or cap change breaks that, and
// they also guarantee that list counts fit their u8 count fields.
const _: () = assert!(HEADER_LEN + MAX_SHARED_STATE_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(HEADER_LEN + MAX_SENSOR_FRAME_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(HEADER_LEN + ACTUATOR_COMMAND_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(HEADER_LEN + MAX_DETAIL_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(HEADER_LEN + REFEREE_RELAY_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(MAX_DATAGRAM <= u16::MAX as usize);
const MAX_COUNT: usize = u8::MAX as usize;
const _: () = assert!(MAX_LINE_POINTS <= MAX_COUNT);
const _: () = assert!(MAX_OBSTACLE_POINTS <= MAX_COUNT);
const _: () = assert!(MAX_BALL_CANDIDATES <= MAX_COUNT);
const _: () = assert!(MAX_FRONTAL_BLOBS <= MAX_COUNT);
const _: () = assert!(MAX_DEPTH_BALLS <= MAX_COUNT);
const _: () = assert!(MAX_SHARED_OBSTACLES <= MAX_COUNT);

const ROBOT_FLAG_RUNNING: u8 = 1 << 0;
const ROBOT_FLAG_ROLE_FORCED: u8 = 1 << 1;
const ROBOT_FLAG_COACHED: u8 = 1 << 2;
const ROBOT_FLAG_FALLEN: u8 = 1 << 3;
const ROBOT_FLAG_LOST: u8 = 1 << 4;
const ROBOT_FLAG_HEADING_MISMATCH: u8 = 1 << 5;
const ROBOT_FLAGS_KNOWN: u8 = ROBOT_FLAG_RUNNING
    | ROBOT_FLAG_ROLE_FORCED
    | ROBOT_FLAG_COACHED
    | ROBOT_FLAG_FALLEN
    | ROBOT_FLAG_LOST
    | ROBOT_FLAG_HEADING_MISMATCH;
const BALL_FLAG_VISIBLE: u8 = 1 << 0;
const BALL_FLAG_ENGAGED: u8 = 1 << 1;
const BALL_FLAGS_KNOWN: u8 = BALL_FLAG_VISIBLE | BALL_FLAG_ENGAGED;
/// The robot saw the obstacle itself (not only a team mate).
const OBSTACLE_FLAG_SEEN: u8 = 1 << 0;
const OBSTACLE_FLAGS_KNOWN: u8 = OBSTACLE_FLAG_SEEN;
/// "No robot" and "no track" in the coordination fields.
const NO_ROBOT: u8 = 0;
const SETUP_FLAG_RUNNING: u8 = 1 << 0;
/// No fixed role: the robot chooses its own.
const SETUP_NO_ROLE: u8 = 0xFF;
const NO_TRACK: u16 = u16::MAX;
const SENSOR_FLAG_BALL_IN_GAP: u8 = 1 << 0;
const SENSOR_FLAG_PENALIZED: u8 = 1 << 1;
const SENSOR_FLAG_FALLEN: u8 = 1 << 2;
const SENSOR_FLAGS_KNOWN: u8 = SENSOR_FLAG_BALL_IN_GAP | SENSOR_FLAG_PENALIZED | SENSOR_FLAG_FALLEN;
const COMMAND_FLAG_DRIBBLER: u8 = 1 << 0;
/// The command carries the localization heading for the IMU.
const COMMAND_FLAG_LOCALIZATION_HEADING: u8 = 1 << 1;
/// The command is the dead-man stop: the body cuts its motors.
const COMMAND_FLAG_HALT: u8 = 1 << 2;
const COMMAND_FLAGS_KNOWN: u8 = COMMAND_FLAG_DRIBBLER | COMMAND_FLAG_LOCALIZATION_HEADING | COMMAND_FLAG_HALT;
const BODY_FLAG_KICKER_READY: u8 = 1 << 0;
const BODY_FLAG_BARRIER: u8 = 1 << 1;
const BODY_FLAG_CURSOR_APPLIED: u8 = 1 << 2;
const BODY_FLAG_CURSOR_ACTIVE: u8 = 1 << 3;
const BODY_FLAG_DEADMAN: u8 = 1 << 4;
const SENSOR_BODY_FLAGS_KNOWN: u8 = BODY_FLAG_KICKER_READY | BODY_FLAG_BARRIER | BODY_FLAG_CURSOR_APPLIED;
const TELEMETRY_FLAGS_KNOWN: u8 = SENSOR_BODY_FLAGS_KNOWN | BODY_FLAG_CURSOR_ACTIVE | BODY_FLAG_DEADMAN;
/// "No grabber mode" in an actuator command: the dribbler flag decides.
const NO_GRABBER: u8 = 0xFF;
const RELAY_FLAG_PENALIZED: u8 = 1 << 0;
const RELAY_FLAGS_KNOWN: u8 = RELAY_FLAG_PENALIZED;
/// Kicker code for "no team" (a dropped ball).
const KICKER_NONE: u8 = 0;

/// What a datagram carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Kind {
    /// A robot's [`SharedState`], on the team network. Code 0 is left unused
    /// so that a zeroed buffer is never a valid kind.
    SharedState = 1,
    /// Body to agent, on the local RTDB.
    SensorFrame = 2,
    /// Agent to body, on the local RTDB.
    ActuatorCommand = 3,
    /// A robot's [`WorldModelDetail`], to the basestation.
    Detail = 4,
    /// The coach's cover duties, basestation to robots.
    Coach = 5,
    /// The referee's call relayed by the basestation to one robot.
    Referee = 6,
    /// The basestation's set-up of one robot or all: colours, ON/OFF, a fixed role.
    Setup = 7,
    /// The joint puppeteer's targets and stiffness for one humanoid (signed).
    Joints = 10,
    /// A slot behaviour for one humanoid to play (signed).
    SlotPlay = 11,
    /// A remote-controlled humanoid's joints, IMU, walk and slot, to the basestation.
    HumanoidTelemetry = 12,
    /// The operator's cursor, basestation to one robot (§6.1.2).
    Cursor = 8,
    /// An MSL robot's body and cursor state, robot to basestation (§6.1.2).
    MslTelemetry = 9,
}

impl Kind {
    pub fn code(self) -> u8 {
        self as u8
    }
    pub fn from_code(code: u8) -> Option<Kind> {
        match code {
            1 => Some(Kind::SharedState),
            2 => Some(Kind::SensorFrame),
            3 => Some(Kind::ActuatorCommand),
            4 => Some(Kind::Detail),
            5 => Some(Kind::Coach),
            6 => Some(Kind::Referee),
            7 => Some(Kind::Setup),
            10 => Some(Kind::Joints),
            11 => Some(Kind::SlotPlay),
            12 => Some(Kind::HumanoidTelemetry),
            8 => Some(Kind::Cursor),
            9 => Some(Kind::MslTelemetry),
            _ => None,
        }
    }
}

/// Why a datagram was rejected.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    #[error("datagram of {len} bytes exceeds the maximum of {MAX_DATAGRAM}")]
    Oversized { len: usize },
    #[error("datagram of {len} bytes is shorter than the {HEADER_LEN}-byte header")]
    TooShort { len: usize },
    #[error("bad magic: not a Touchline datagram")]
    BadMagic,
    #[error("unsupported format version {got} (this build reads {VERSION})")]
    UnsupportedVersion { got: u8 },
    #[error("unknown datagram kind {got}")]
    UnknownKind { got: u8 },
    #[error("header declares a {declared}-byte payload but {actual} bytes follow")]
    LengthMismatch { declared: usize, actual: usize },
    #[error("payload ends inside field {0}")]
    PayloadTooShort(&'static str),
    #[error("{extra} unread bytes after the payload")]
    TrailingBytes { extra: usize },
    #[error("{field}: {count} entries exceed the maximum of {max}")]
    TooMany { field: &'static str, count: usize, max: usize },
    #[error("invalid value in field {0}")]
    InvalidField(&'static str),
}

/// The message a datagram carries.
#[derive(Clone, Debug, PartialEq)]
pub enum Body {
    SharedState(SharedState),
    SensorFrame(SensorFrame),
    ActuatorCommand(ActuatorCommand),
    Detail(WorldModelDetail),
    Coach(CoachMessage),
    Referee(RefereeRelay),
    Setup(RobotSetup),
    Joints(JointsRequest),
    SlotPlay(SlotPlayRequest),
    HumanoidTelemetry(touchline_agent::humanoid_remote::HumanoidTelemetry),
    Cursor(CursorRequest),
    MslTelemetry(MslTelemetry),
}

/// The referee's call as the basestation relays it to one robot (§3.2.1.5):
/// the team-wide call with that robot's own `penalized`.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RefereeRelay {
    /// The robot it is meant for; a robot ignores a relay for another.
    pub robot: RobotId,
    pub signal: RefereeSignal,
}

/// The basestation's set-up of a robot (thesis §6.1.1, team control): the
/// team colour, the goal it defends, the virtual ON/OFF switch and a role
/// fixed for tests. The station repeats it, so `sequence` lets a robot
/// keep only the newest.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobotSetup {
    /// The robot it is meant for; [`ALL_ROBOTS`] for every robot.
    pub robot: RobotId,
    /// Rises with each change the station makes.
    pub sequence: u32,
    pub team: TeamColour,
    pub goal: GoalColour,
    pub running: bool,
    pub forced_role: Option<Role>,
    /// The formation to play, by name; `None` keeps the robot's own.
    pub formation: Option<FormationName>,
}

/// The operator's cursor as the basestation sends it to one robot (thesis
/// §6.1.2): the motion, strike and slot of the Cursor role, and the
/// grabber's mode and calibration, which go to the body as they are. The
/// station repeats it at a steady rate while the operator drives; the
/// robot's dead-man stop takes over when it stops coming.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CursorRequest {
    /// The robot it is meant for (never [`ALL_ROBOTS`]: a cursor drives one robot).
    pub robot: RobotId,
    pub command: CursorCommand,
    pub grabber: GrabberMode,
    /// Take the arms' present raw positions as their low or high position.
    pub calibrate: Option<GrabberCalibration>,
}

/// Why a message cannot be encoded.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EncodeError {
    #[error("slot behaviour name of {len} bytes: it must be 1 to {MAX_SLOT_NAME} bytes")]
    SlotName { len: usize },
}

/// [`RobotSetup::robot`] for a set-up meant for the whole team.
pub const ALL_ROBOTS: RobotId = 0;

/// The coach's cover duties as the basestation sends them (§4.5.4).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CoachMessage {
    pub assignments: Vec<CoverAssignment>,
}

impl Body {
    pub fn kind(&self) -> Kind {
        match self {
            Body::SharedState(_) => Kind::SharedState,
            Body::SensorFrame(_) => Kind::SensorFrame,
            Body::ActuatorCommand(_) => Kind::ActuatorCommand,
            Body::Detail(_) => Kind::Detail,
            Body::Coach(_) => Kind::Coach,
            Body::Referee(_) => Kind::Referee,
            Body::Setup(_) => Kind::Setup,
            Body::Joints(_) => Kind::Joints,
            Body::SlotPlay(_) => Kind::SlotPlay,
            Body::HumanoidTelemetry(_) => Kind::HumanoidTelemetry,
            Body::Cursor(_) => Kind::Cursor,
            Body::MslTelemetry(_) => Kind::MslTelemetry,
        }
    }
}

/// A decoded datagram.
#[derive(Clone, Debug, PartialEq)]
pub struct Datagram {
    /// The sender's wall clock when it encoded the datagram, µs since the UNIX epoch.
    pub sent_unix_us: u64,
    pub body: Body,
}

/// Encodes a shared state; obstacles beyond [`MAX_SHARED_OBSTACLES`] are
/// dropped (the first ones are kept: the agent lists the nearest first).
/// Non-finite values are written as they are and the receiver rejects them.
pub fn encode_shared_state(s: &SharedState, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::SharedState, sent_unix_us);
    let r = &s.robot;
    w.u8(r.id);
    w.u8(r.role.code());
    w.u8(r.behaviour.code());
    w.u8(team_code(r.team));
    w.u8(goal_code(r.goal));
    w.u8(robot_flags_code(r.flags));
    w.f32(r.pose.position.x);
    w.f32(r.pose.position.y);
    w.f32(r.pose.heading);
    w.f32(r.velocity.linear.x);
    w.f32(r.velocity.linear.y);
    w.f32(r.velocity.angular);
    w.f32_raw(r.battery);
    w.f32_raw(r.localization_quality);
    w.u8(r.formation);

    let b = &s.ball;
    w.u8(bit(b.visible, BALL_FLAG_VISIBLE) | bit(b.engaged, BALL_FLAG_ENGAGED));
    w.point(b.position.x, b.position.y);
    w.point(b.relative.x, b.relative.y);
    w.point(b.velocity.x, b.velocity.y);

    w.f64(s.agent_time);
    w.u32(s.cycle);
    let c = &s.coordination;
    w.u8(c.pass_line.code());
    w.u8(c.pass_to.unwrap_or(NO_ROBOT));
    w.u16(c.covering.unwrap_or(NO_TRACK));
    let obstacles = &s.obstacles[..s.obstacles.len().min(MAX_SHARED_OBSTACLES)];
    w.count(obstacles.len());
    for o in obstacles {
        w.u16(o.id);
        w.u8(bit(o.seen, OBSTACLE_FLAG_SEEN));
        w.point(o.position.x, o.position.y);
        w.f32(o.radius);
    }
    w.finish()
}

/// A shared state that cannot fit a league's team-message limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("a shared state needs {needed} bytes without obstacles; the limit is {limit}")]
pub struct TooLarge {
    pub needed: usize,
    pub limit: usize,
}

/// Encodes a shared state within `max_bytes` (the SPL's 128-byte team
/// message, DESIGN.md "Team network"): when the whole state is larger, the
/// obstacles farthest from the robot stay home, since team mates mostly
/// need the ones near the sender.
pub fn encode_shared_state_within(s: &SharedState, sent_unix_us: u64, max_bytes: usize) -> Result<Vec<u8>, TooLarge> {
    let whole = encode_shared_state(s, sent_unix_us);
    if whole.len() <= max_bytes {
        return Ok(whole);
    }
    let mut nearest = s.clone();
    let at = s.robot.pose.position;
    nearest.obstacles.sort_by(|a, b| a.position.distance(at).total_cmp(&b.position.distance(at)));
    while !nearest.obstacles.is_empty() {
        nearest.obstacles.pop();
        let bytes = encode_shared_state(&nearest, sent_unix_us);
        if bytes.len() <= max_bytes {
            return Ok(bytes);
        }
    }
    Err(TooLarge { needed: encode_shared_state(&nearest, sent_unix_us).len(), limit: max_bytes })
}

/// Encodes a sensor frame. Point lists longer than their cap are thinned by
/// taking evenly spaced points, so that a radial scan keeps its whole angular
/// coverage rather than losing one sector.
pub fn encode_sensor_frame(f: &SensorFrame, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::SensorFrame, sent_unix_us);
    w.u8(f.robot);
    w.u8(team_code(f.team));
    w.f64(f.time);
    w.f32(f.heading);
    w.f32(f.compass);
    w.f32(f.odometry.vx);
    w.f32(f.odometry.vy);
    w.f32(f.odometry.omega);
    w.f32_raw(f.battery);
    w.u8(bit(f.ball_in_gap, SENSOR_FLAG_BALL_IN_GAP)
        | bit(f.referee.penalized, SENSOR_FLAG_PENALIZED)
        | bit(f.fallen, SENSOR_FLAG_FALLEN));
    write_referee(&mut w, &f.referee);

    let lists: [(&[Point2<Robot>], usize); 3] = [
        (&f.line_points, MAX_LINE_POINTS),
        (&f.obstacle_points, MAX_OBSTACLE_POINTS),
        (&f.ball_candidates, MAX_BALL_CANDIDATES),
    ];
    // All counts first, then all points, so a reader can bound the whole
    // frame before touching any point.
    for (points, cap) in lists {
        w.count(points.len().min(cap));
    }
    w.count(f.frontal_blobs.len().min(MAX_FRONTAL_BLOBS));
    w.count(f.depth_balls.len().min(MAX_DEPTH_BALLS));
    for (points, cap) in lists {
        for p in evenly_spaced(points, cap) {
            w.point(p.x, p.y);
        }
    }
    for b in f.frontal_blobs.iter().take(MAX_FRONTAL_BLOBS) {
        w.f32_raw(b.u);
        w.f32_raw(b.v);
        w.f32_raw(b.width);
    }
    for p in f.depth_balls.iter().take(MAX_DEPTH_BALLS) {
        w.f32(p.x);
        w.f32(p.y);
        w.f32(p.z);
    }
    write_body_block(&mut w, &f.batteries, f.kicker, &f.grabber, f.cursor_applied, 0);
    w.finish()
}

/// The body's hardware, as a sensor frame and a telemetry message carry
/// it; batteries beyond [`MAX_BATTERIES`] stay home. `extra_flags` are the
/// telemetry's own.
fn write_body_block(
    w: &mut Writer,
    batteries: &[BatteryReading],
    kicker: KickerReading,
    grabber: &GrabberReading,
    applied: Option<CursorApplied>,
    extra_flags: u8,
) {
    let batteries = &batteries[..batteries.len().min(MAX_BATTERIES)];
    w.count(batteries.len());
    for b in batteries {
        w.f32_raw(b.volts);
        w.f32_raw(b.charge);
    }
    w.f32_raw(kicker.volts);
    w.u8(bit(kicker.ready, BODY_FLAG_KICKER_READY)
        | bit(grabber.barrier, BODY_FLAG_BARRIER)
        | bit(applied.is_some(), BODY_FLAG_CURSOR_APPLIED)
        | extra_flags);
    w.u8(grabber_code(grabber.mode));
    // Raw counts, as the grabber's microcontroller reads them.
    for a in &grabber.arms {
        w.u16(counts(a.raw));
        w.u16(counts(a.low));
        w.u16(counts(a.high));
    }
    if let Some(a) = applied {
        w.u64(a.stamp_unix_us);
        w.u64(a.at_unix_us);
    }
}

/// A raw arm position as a whole count (saturating; NaN is 0).
fn counts(v: f32) -> u16 {
    v.round() as u16
}

/// What [`write_body_block`] wrote, and its flags.
struct BodyBlock {
    batteries: Vec<BatteryReading>,
    kicker: KickerReading,
    grabber: GrabberReading,
    applied: Option<CursorApplied>,
    flags: u8,
}

fn read_body_block(r: &mut Reader<'_>, known_flags: u8) -> Result<BodyBlock, DecodeError> {
    let count = r.count("batteries", MAX_BATTERIES)?;
    let mut batteries = Vec::with_capacity(count);
    for _ in 0..count {
        let (volts, charge) = (r.f32_raw("batteries")?, r.f32_raw("batteries")?);
        if volts < 0.0 || !(0.0..=1.0).contains(&charge) {
            return Err(DecodeError::InvalidField("batteries"));
        }
        batteries.push(BatteryReading { volts, charge });
    }
    let volts = r.f32_raw("kicker")?;
    let flags = r.flags("body.flags", known_flags)?;
    let mode = grabber_from_code(r.u8("grabber.mode")?).ok_or(DecodeError::InvalidField("grabber.mode"))?;
    let mut arms = [ArmReading::default(); 2];
    for a in &mut arms {
        let mut read = || r.u16("grabber.arms").map(f32::from);
        *a = ArmReading { raw: read()?, low: read()?, high: read()? };
    }
    let applied = if flags & BODY_FLAG_CURSOR_APPLIED != 0 {
        Some(CursorApplied { stamp_unix_us: r.u64("cursor_applied")?, at_unix_us: r.u64("cursor_applied")? })
    } else {
        None
    };
    Ok(BodyBlock {
        batteries,
        kicker: KickerReading { volts, ready: flags & BODY_FLAG_KICKER_READY != 0 },
        grabber: GrabberReading { mode, arms, barrier: flags & BODY_FLAG_BARRIER != 0 },
        applied,
        flags,
    })
}

/// Encodes an MSL robot's telemetry.
pub fn encode_msl_telemetry(t: &MslTelemetry, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::MslTelemetry, sent_unix_us);
    w.u8(t.robot);
    w.f64(t.time);
    let c = &t.cursor;
    let extra = bit(c.active, BODY_FLAG_CURSOR_ACTIVE) | bit(c.deadman, BODY_FLAG_DEADMAN);
    write_body_block(&mut w, &t.batteries, t.kicker, &t.grabber, c.applied, extra);
    w.f32(t.compass);
    w.f32(t.imu_yaw);
    w.f32(t.odometry.x);
    w.f32(t.odometry.y);
    w.f32(t.odometry.theta);
    w.f32(t.velocity.vx);
    w.f32(t.velocity.vy);
    w.f32(t.velocity.omega);
    w.u32(c.request);
    w.u32(c.commands);
    w.f32(c.commanded.vx);
    w.f32(c.commanded.vy);
    w.f32(c.commanded.omega);
    w.finish()
}

fn read_msl_telemetry(r: &mut Reader<'_>) -> Result<MslTelemetry, DecodeError> {
    let robot = r.u8("robot")?;
    let time = r.f64("time")?;
    let body = read_body_block(r, TELEMETRY_FLAGS_KNOWN)?;
    let compass = r.f32("compass")?;
    let imu_yaw = r.f32("imu_yaw")?;
    let odometry = OdometryPose { x: r.f32("odometry")?, y: r.f32("odometry")?, theta: r.f32("odometry")? };
    let velocity = Twist2 { vx: r.f32("velocity")?, vy: r.f32("velocity")?, omega: r.f32("velocity")? };
    let request = r.u32("cursor.request")?;
    let commands = r.u32("cursor.commands")?;
    let commanded =
        Twist2 { vx: r.f32("cursor.commanded")?, vy: r.f32("cursor.commanded")?, omega: r.f32("cursor.commanded")? };
    Ok(MslTelemetry {
        robot,
        time,
        batteries: body.batteries,
        compass,
        imu_yaw,
        odometry,
        velocity,
        kicker: body.kicker,
        grabber: body.grabber,
        cursor: CursorState {
            active: body.flags & BODY_FLAG_CURSOR_ACTIVE != 0,
            deadman: body.flags & BODY_FLAG_DEADMAN != 0,
            request,
            commands,
            commanded,
            applied: body.applied,
        },
    })
}

/// Encodes an actuator command.
pub fn encode_actuator_command(c: &ActuatorCommand, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::ActuatorCommand, sent_unix_us);
    w.u8(c.robot);
    w.f64(c.frame_time);
    w.f32(c.velocity.vx);
    w.f32(c.velocity.vy);
    w.f32(c.velocity.omega);
    w.f32_raw(c.kick_speed);
    w.f32_raw(c.kick_elevation);
    w.f32_raw(c.kick_power);
    w.u8(bit(c.dribbler, COMMAND_FLAG_DRIBBLER)
        | bit(c.localization_heading.is_some(), COMMAND_FLAG_LOCALIZATION_HEADING)
        | bit(c.halt, COMMAND_FLAG_HALT));
    w.f32(c.localization_heading.unwrap_or(0.0));
    w.u8(c.grabber.map_or(NO_GRABBER, grabber_code));
    w.u8(c.grabber_calibrate.map_or(CALIBRATE_NONE, calibration_code));
    w.u64(c.cursor_stamp_unix_us);
    w.finish()
}

/// Encodes a world-model detail; lists beyond their caps are thinned evenly.
pub fn encode_detail(d: &WorldModelDetail, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::Detail, sent_unix_us);
    w.u8(d.robot);
    w.f64(d.agent_time);
    w.count(d.line_points.len().min(MAX_DETAIL_LINE_POINTS));
    w.count(d.ball_measurements.len().min(MAX_DETAIL_BALLS));
    w.count(d.obstacles.len().min(MAX_DETAIL_OBSTACLES));
    w.count(d.trajectory.len().min(MAX_DETAIL_TRAJECTORY));
    w.u8(u8::from(d.crossing.is_some()));
    for p in evenly_spaced(&d.line_points, MAX_DETAIL_LINE_POINTS) {
        w.point(p.x, p.y);
    }
    for p in evenly_spaced(&d.ball_measurements, MAX_DETAIL_BALLS) {
        w.point(p.x, p.y);
    }
    for o in d.obstacles.iter().take(MAX_DETAIL_OBSTACLES) {
        w.point(o.left.x, o.left.y);
        w.point(o.right.x, o.right.y);
        w.u16(o.id);
    }
    for p in evenly_spaced(&d.trajectory, MAX_DETAIL_TRAJECTORY) {
        w.f32(p.x);
        w.f32(p.y);
        w.f32(p.z);
    }
    if let Some(c) = d.crossing {
        w.point(c.x, c.y);
    }
    w.finish()
}

/// Encodes the coach's duties; those beyond [`MAX_COVER_ASSIGNMENTS`] are dropped.
pub fn encode_coach(c: &CoachMessage, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::Coach, sent_unix_us);
    let list = &c.assignments[..c.assignments.len().min(MAX_COVER_ASSIGNMENTS)];
    w.count(list.len());
    for a in list {
        w.u8(a.robot);
        w.u16(a.track);
        w.point(a.opponent.x, a.opponent.y);
        w.point(a.cover_at.x, a.cover_at.y);
    }
    w.finish()
}

fn read_coach(r: &mut Reader<'_>) -> Result<CoachMessage, DecodeError> {
    let count = r.count("assignments", MAX_COVER_ASSIGNMENTS)?;
    let mut assignments = Vec::with_capacity(count);
    for _ in 0..count {
        let robot = r.u8("assignments.robot")?;
        let track = r.u16("assignments.track")?;
        let (ox, oy) = r.point("assignments.opponent")?;
        let (cx, cy) = r.point("assignments.cover_at")?;
        assignments.push(CoverAssignment {
            robot,
            track,
            opponent: Point2::new(ox, oy),
            cover_at: Point2::new(cx, cy),
        });
    }
    Ok(CoachMessage { assignments })
}

/// Encodes a relayed referee call.
pub fn encode_referee(relay: &RefereeRelay, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::Referee, sent_unix_us);
    w.u8(relay.robot);
    w.u8(bit(relay.signal.penalized, RELAY_FLAG_PENALIZED));
    write_referee(&mut w, &relay.signal);
    w.finish()
}

fn read_referee(r: &mut Reader<'_>) -> Result<RefereeRelay, DecodeError> {
    let robot = r.u8("relay.robot")?;
    let flags = r.flags("relay.flags", RELAY_FLAGS_KNOWN)?;
    let signal = read_referee_signal(r, flags & RELAY_FLAG_PENALIZED != 0)?;
    Ok(RefereeRelay { robot, signal })
}

/// Encodes a robot set-up.
pub fn encode_setup(setup: &RobotSetup, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::Setup, sent_unix_us);
    w.u8(setup.robot);
    w.u32(setup.sequence);
    w.u8(team_code(setup.team));
    w.u8(goal_code(setup.goal));
    w.u8(bit(setup.running, SETUP_FLAG_RUNNING));
    w.u8(setup.forced_role.map_or(SETUP_NO_ROLE, Role::code));
    // Length-prefixed UTF-8; length 0 is "keep your own".
    let name = setup.formation.as_ref().map_or("", FormationName::as_str);
    w.u8(name.len() as u8);
    for &b in name.as_bytes() {
        w.u8(b);
    }
    w.finish()
}

fn read_setup(r: &mut Reader<'_>) -> Result<RobotSetup, DecodeError> {
    let robot = r.u8("setup.robot")?;
    let sequence = r.u32("setup.sequence")?;
    let team = team_from_code(r.u8("setup.team")?).ok_or(DecodeError::InvalidField("setup.team"))?;
    let goal = goal_from_code(r.u8("setup.goal")?).ok_or(DecodeError::InvalidField("setup.goal"))?;
    let flags = r.flags("setup.flags", SETUP_FLAG_RUNNING)?;
    let forced_role = match r.u8("setup.forced_role")? {
        SETUP_NO_ROLE => None,
        code => Some(Role::from_code(code).ok_or(DecodeError::InvalidField("setup.forced_role"))?),
    };
    let len = usize::from(r.u8("setup.formation")?);
    if len > MAX_FORMATION_NAME {
        return Err(DecodeError::InvalidField("setup.formation"));
    }
    let mut name = Vec::with_capacity(len);
    for _ in 0..len {
        name.push(r.u8("setup.formation")?);
    }
    let formation = match len {
        0 => None,
        _ => {
            let text = std::str::from_utf8(&name).map_err(|_| DecodeError::InvalidField("setup.formation"))?;
            Some(FormationName::new(text).map_err(|_| DecodeError::InvalidField("setup.formation"))?)
        }
    };
    Ok(RobotSetup { robot, sequence, team, goal, running: flags & SETUP_FLAG_RUNNING != 0, forced_role, formation })
}

const MOTION_WHEELS: u8 = 0;
const MOTION_WALK: u8 = 1;
const STRIKE_NONE: u8 = 0;
const STRIKE_KICK: u8 = 1;
const STRIKE_PASS: u8 = 2;
const CALIBRATE_NONE: u8 = 0;

/// Encodes a cursor request; a slot name that is empty or longer than
/// [`MAX_SLOT_NAME`] bytes is refused rather than cut.
pub fn encode_cursor(c: &CursorRequest, sent_unix_us: u64) -> Result<Vec<u8>, EncodeError> {
    let slot = c.command.slot.as_deref().unwrap_or("");
    if c.command.slot.is_some() && (slot.is_empty() || slot.len() > MAX_SLOT_NAME) {
        return Err(EncodeError::SlotName { len: slot.len() });
    }
    let mut w = Writer::new(Kind::Cursor, sent_unix_us);
    w.u8(c.robot);
    match c.command.motion {
        CursorMotion::Wheels { vx, vy, omega } => {
            w.u8(MOTION_WHEELS);
            w.f32(vx);
            w.f32(vy);
            w.f32(omega);
        }
        CursorMotion::Walk { x, y, theta, step_hz } => {
            w.u8(MOTION_WALK);
            w.f32(x);
            w.f32(y);
            w.f32(theta);
            w.f32(step_hz);
        }
    }
    match c.command.strike {
        None => w.u8(STRIKE_NONE),
        Some(Strike::Kick { power }) => {
            w.u8(STRIKE_KICK);
            w.f32(power);
        }
        Some(Strike::Pass { power }) => {
            w.u8(STRIKE_PASS);
            w.f32(power);
        }
    }
    // Length-prefixed UTF-8; length 0 is "no slot".
    w.count(slot.len());
    for &b in slot.as_bytes() {
        w.u8(b);
    }
    w.u32(c.command.request);
    w.u8(grabber_code(c.grabber));
    w.u8(c.calibrate.map_or(CALIBRATE_NONE, calibration_code));
    Ok(w.finish())
}

fn read_cursor(r: &mut Reader<'_>) -> Result<CursorRequest, DecodeError> {
    let robot = r.u8("cursor.robot")?;
    let motion = match r.u8("cursor.motion")? {
        MOTION_WHEELS => CursorMotion::Wheels {
            vx: r.f32("cursor.motion")?,
            vy: r.f32("cursor.motion")?,
            omega: r.f32("cursor.motion")?,
        },
        MOTION_WALK => CursorMotion::Walk {
            x: r.f32("cursor.motion")?,
            y: r.f32("cursor.motion")?,
            theta: r.f32("cursor.motion")?,
            step_hz: r.f32("cursor.motion")?,
        },
        _ => return Err(DecodeError::InvalidField("cursor.motion")),
    };
    let power = |r: &mut Reader<'_>| {
        let p = r.f32("cursor.strike")?;
        if (0.0..=1.0).contains(&p) { Ok(p) } else { Err(DecodeError::InvalidField("cursor.strike")) }
    };
    let strike = match r.u8("cursor.strike")? {
        STRIKE_NONE => None,
        STRIKE_KICK => Some(Strike::Kick { power: power(r)? }),
        STRIKE_PASS => Some(Strike::Pass { power: power(r)? }),
        _ => return Err(DecodeError::InvalidField("cursor.strike")),
    };
    let len = r.count("cursor.slot", MAX_SLOT_NAME)?;
    let mut name = Vec::with_capacity(len);
    for _ in 0..len {
        name.push(r.u8("cursor.slot")?);
    }
    let slot = match len {
        0 => None,
        _ => Some(String::from_utf8(name).map_err(|_| DecodeError::InvalidField("cursor.slot"))?),
    };
    let request = r.u32("cursor.request")?;
    let grabber = grabber_from_code(r.u8("cursor.grabber")?).ok_or(DecodeError::InvalidField("cursor.grabber"))?;
    let calibrate = match r.u8("cursor.calibrate")? {
        CALIBRATE_NONE => None,
        code => Some(calibration_from_code(code).ok_or(DecodeError::InvalidField("cursor.calibrate"))?),
    };
    Ok(CursorRequest { robot, command: CursorCommand { motion, strike, slot, request }, grabber, calibrate })
}

/// The team-wide part of a referee signal; `penalized` travels in the flags.
fn write_referee(w: &mut Writer, r: &RefereeSignal) {
    w.u8(phase_code(r.phase));
    w.u8(set_piece_code(r.set_piece));
    w.u8(r.kicker.map_or(KICKER_NONE, kicker_code));
    w.u8(r.score_cyan);
    w.u8(r.score_magenta);
}

fn read_referee_signal(r: &mut Reader<'_>, penalized: bool) -> Result<RefereeSignal, DecodeError> {
    let phase = phase_from_code(r.u8("referee.phase")?).ok_or(DecodeError::InvalidField("referee.phase"))?;
    let set_piece =
        set_piece_from_code(r.u8("referee.set_piece")?).ok_or(DecodeError::InvalidField("referee.set_piece"))?;
    let kicker = match r.u8("referee.kicker")? {
        KICKER_NONE => None,
        code => Some(kicker_from_code(code).ok_or(DecodeError::InvalidField("referee.kicker"))?),
    };
    Ok(RefereeSignal {
        phase,
        set_piece,
        kicker,
        score_cyan: r.u8("referee.score")?,
        score_magenta: r.u8("referee.score")?,
        penalized,
    })
}

/// Encodes any body (only a cursor request can be refused).
pub fn encode(body: &Body, sent_unix_us: u64) -> Result<Vec<u8>, EncodeError> {
    Ok(match body {
        Body::SharedState(s) => encode_shared_state(s, sent_unix_us),
        Body::SensorFrame(f) => encode_sensor_frame(f, sent_unix_us),
        Body::ActuatorCommand(c) => encode_actuator_command(c, sent_unix_us),
        Body::Detail(d) => encode_detail(d, sent_unix_us),
        Body::Coach(c) => encode_coach(c, sent_unix_us),
        Body::Referee(r) => encode_referee(r, sent_unix_us),
        Body::Setup(r) => encode_setup(r, sent_unix_us),
        Body::Joints(j) => encode_joints(j, sent_unix_us),
        Body::SlotPlay(p) => encode_slot_play(p, sent_unix_us),
        Body::HumanoidTelemetry(t) => encode_humanoid_telemetry(t, sent_unix_us),
        Body::Cursor(c) => encode_cursor(c, sent_unix_us)?,
        Body::MslTelemetry(t) => encode_msl_telemetry(t, sent_unix_us),
    })
}

/// Decodes one datagram, checking everything; never panics.
pub fn decode(bytes: &[u8]) -> Result<Datagram, DecodeError> {
    let len = bytes.len();
    if len > MAX_DATAGRAM {
        return Err(DecodeError::Oversized { len });
    }
    let Some((header, payload)) = bytes.split_first_chunk::<HEADER_LEN>() else {
        return Err(DecodeError::TooShort { len });
    };
    if header[MAGIC_RANGE] != MAGIC {
        return Err(DecodeError::BadMagic);
    }
    let version = header[VERSION_OFFSET];
    if version != VERSION {
        return Err(DecodeError::UnsupportedVersion { got: version });
    }
    let kind_code = header[KIND_OFFSET];
    let kind = Kind::from_code(kind_code).ok_or(DecodeError::UnknownKind { got: kind_code })?;
    // The ranges are constants within the fixed-size header array.
    let declared = usize::from(u16::from_le_bytes([header[LENGTH_RANGE.start], header[LENGTH_RANGE.start + 1]]));
    if declared != payload.len() {
        return Err(DecodeError::LengthMismatch { declared, actual: payload.len() });
    }
    let mut stamp = [0u8; F64];
    stamp.copy_from_slice(&header[TIMESTAMP_RANGE]);
    let sent_unix_us = u64::from_le_bytes(stamp);

    let mut r = Reader { rest: payload };
    let body = match kind {
        Kind::SharedState => Body::SharedState(read_shared_state(&mut r)?),
        Kind::SensorFrame => Body::SensorFrame(read_sensor_frame(&mut r)?),
        Kind::ActuatorCommand => Body::ActuatorCommand(read_actuator_command(&mut r)?),
        Kind::Detail => Body::Detail(read_detail(&mut r)?),
        Kind::Coach => Body::Coach(read_coach(&mut r)?),
        Kind::Referee => Body::Referee(read_referee(&mut r)?),
        Kind::Setup => Body::Setup(read_setup(&mut r)?),
        Kind::Joints => Body::Joints(humanoid::read_joints(&mut r)?),
        Kind::SlotPlay => Body::SlotPlay(humanoid::read_slot_play(&mut r)?),
        Kind::HumanoidTelemetry => Body::HumanoidTelemetry(humanoid::read_humanoid_telemetry(&mut r)?),
        Kind::Cursor => Body::Cursor(read_cursor(&mut r)?),
        Kind::MslTelemetry => Body::MslTelemetry(read_msl_telemetry(&mut r)?),
    };
    if !r.rest.is_empty() {
        return Err(DecodeError::TrailingBytes { extra: r.rest.len() });
    }
    Ok(Datagram { sent_unix_us, body })
}

fn read_shared_state(r: &mut Reader<'_>) -> Result<SharedState, DecodeError> {
    let id = r.u8("robot.id")?;
    let role = Role::from_code(r.u8("robot.role")?).ok_or(DecodeError::InvalidField("robot.role"))?;
    let behaviour =
        Behaviour::from_code(r.u8("robot.behaviour")?).ok_or(DecodeError::InvalidField("robot.behaviour"))?;
    let team = team_from_code(r.u8("robot.team")?).ok_or(DecodeError::InvalidField("robot.team"))?;
    let goal = goal_from_code(r.u8("robot.goal")?).ok_or(DecodeError::InvalidField("robot.goal"))?;
    let flags = r.flags("robot.flags", ROBOT_FLAGS_KNOWN)?;
    let x = r.f32("robot.pose")?;
    let y = r.f32("robot.pose")?;
    let heading = r.f32("robot.pose")?;
    let vx = r.f32("robot.velocity")?;
    let vy = r.f32("robot.velocity")?;
    let angular = r.f32("robot.velocity")?;
    let battery = r.f32_raw("robot.battery")?;
    let localization_quality = r.f32_raw("robot.localization_quality")?;
    let formation = r.u8("robot.formation")?;
    let robot = RobotRecord {
        id,
        role,
        behaviour,
        team,
        goal,
        // Not Pose2::new: the sender already wrapped the heading, and
        // re-wrapping could move a value at exactly ±π.
        pose: Pose2 { position: Point2::new(x, y), heading },
        velocity: FieldVelocity { linear: Vec2::new(vx, vy), angular },
        flags: RobotFlags {
            running: flags & ROBOT_FLAG_RUNNING != 0,
            role_forced: flags & ROBOT_FLAG_ROLE_FORCED != 0,
            coached: flags & ROBOT_FLAG_COACHED != 0,
            fallen: flags & ROBOT_FLAG_FALLEN != 0,
            lost: flags & ROBOT_FLAG_LOST != 0,
            heading_mismatch: flags & ROBOT_FLAG_HEADING_MISMATCH != 0,
        },
        battery,
        localization_quality,
        formation,
    };

    let ball_flags = r.flags("ball.flags", BALL_FLAGS_KNOWN)?;
    let (px, py) = r.point("ball.position")?;
    let (rx, ry) = r.point("ball.relative")?;
    let (vx, vy) = r.point("ball.velocity")?;
    let ball = BallRecord {
        position: Point2::new(px, py),
        relative: Point2::new(rx, ry),
        velocity: Vec2::new(vx, vy),
        visible: ball_flags & BALL_FLAG_VISIBLE != 0,
        engaged: ball_flags & BALL_FLAG_ENGAGED != 0,
    };

    let agent_time = r.f64("agent_time")?;
    let cycle = r.u32("cycle")?;
    let pass_line = PassLine::from_code(r.u8("coordination.pass_line")?)
        .ok_or(DecodeError::InvalidField("coordination.pass_line"))?;
    let coordination = Coordination {
        pass_line,
        pass_to: Some(r.u8("coordination.pass_to")?).filter(|&id| id != NO_ROBOT),
        covering: Some(r.u16("coordination.covering")?).filter(|&id| id != NO_TRACK),
    };
    let count = r.count("obstacles", MAX_SHARED_OBSTACLES)?;
    let mut obstacles = Vec::with_capacity(count);
    for _ in 0..count {
        let id = r.u16("obstacles")?;
        let flags = r.flags("obstacles", OBSTACLE_FLAGS_KNOWN)?;
        let (x, y) = r.point("obstacles")?;
        let radius = r.f32("obstacles")?;
        if radius < 0.0 {
            return Err(DecodeError::InvalidField("obstacles"));
        }
        obstacles.push(ObstacleRecord {
            position: Point2::new(x, y),
            id,
            radius,
            seen: flags & OBSTACLE_FLAG_SEEN != 0,
        });
    }
    Ok(SharedState { robot, ball, obstacles, agent_time, cycle, coordination })
}

fn read_sensor_frame(r: &mut Reader<'_>) -> Result<SensorFrame, DecodeError> {
    let robot = r.u8("robot")?;
    let team = team_from_code(r.u8("team")?).ok_or(DecodeError::InvalidField("team"))?;
    let time = r.f64("time")?;
    let heading = r.f32("heading")?;
    let compass = r.f32("compass")?;
    let odometry = Twist2 { vx: r.f32("odometry")?, vy: r.f32("odometry")?, omega: r.f32("odometry")? };
    let battery = r.f32_raw("battery")?;
    let flags = r.flags("flags", SENSOR_FLAGS_KNOWN)?;
    let referee = read_referee_signal(r, flags & SENSOR_FLAG_PENALIZED != 0)?;

    let lines = r.count("line_points", MAX_LINE_POINTS)?;
    let obstacles = r.count("obstacle_points", MAX_OBSTACLE_POINTS)?;
    let balls = r.count("ball_candidates", MAX_BALL_CANDIDATES)?;
    let blobs = r.count("frontal_blobs", MAX_FRONTAL_BLOBS)?;
    let depths = r.count("depth_balls", MAX_DEPTH_BALLS)?;
    let line_points = r.points("line_points", lines)?;
    let obstacle_points = r.points("obstacle_points", obstacles)?;
    let ball_candidates = r.points("ball_candidates", balls)?;
    let mut frontal_blobs = Vec::with_capacity(blobs);
    for _ in 0..blobs {
        let (u, v, width) = (r.f32_raw("frontal_blobs")?, r.f32_raw("frontal_blobs")?, r.f32_raw("frontal_blobs")?);
        if !(u.is_finite() && v.is_finite() && width.is_finite() && width > 0.0) {
            return Err(DecodeError::InvalidField("frontal_blobs"));
        }
        frontal_blobs.push(FrontalBlob { u, v, width });
    }
    let mut depth_balls = Vec::with_capacity(depths);
    for _ in 0..depths {
        let (x, y, z) = (r.f32("depth_balls")?, r.f32("depth_balls")?, r.f32("depth_balls")?);
        depth_balls.push(Point3::new(x, y, z));
    }
    let body = read_body_block(r, SENSOR_BODY_FLAGS_KNOWN)?;
    Ok(SensorFrame {
        batteries: body.batteries,
        kicker: body.kicker,
        grabber: body.grabber,
        cursor_applied: body.applied,
        robot,
        team,
        time,
        line_points,
        obstacle_points,
        ball_candidates,
        heading,
        compass,
        odometry,
        battery,
        ball_in_gap: flags & SENSOR_FLAG_BALL_IN_GAP != 0,
        fallen: flags & SENSOR_FLAG_FALLEN != 0,
        referee,
        frontal_blobs,
        depth_balls,
    })
}

fn read_actuator_command(r: &mut Reader<'_>) -> Result<ActuatorCommand, DecodeError> {
    let robot = r.u8("robot")?;
    let frame_time = r.f64("frame_time")?;
    let velocity = Twist2 { vx: r.f32("velocity")?, vy: r.f32("velocity")?, omega: r.f32("velocity")? };
    let kick_speed = r.f32_raw("kick_speed")?;
    let kick_elevation = r.f32_raw("kick_elevation")?;
    let kick_power = r.f32_raw("kick_power")?;
    let flags = r.flags("flags", COMMAND_FLAGS_KNOWN)?;
    let heading = r.f32("localization_heading")?;
    let grabber = match r.u8("grabber")? {
        NO_GRABBER => None,
        code => Some(grabber_from_code(code).ok_or(DecodeError::InvalidField("grabber"))?),
    };
    let grabber_calibrate = match r.u8("grabber_calibrate")? {
        CALIBRATE_NONE => None,
        code => Some(calibration_from_code(code).ok_or(DecodeError::InvalidField("grabber_calibrate"))?),
    };
    let cursor_stamp_unix_us = r.u64("cursor_stamp")?;
    Ok(ActuatorCommand {
        grabber,
        grabber_calibrate,
        cursor_stamp_unix_us,
        robot,
        frame_time,
        velocity,
        kick_speed,
        dribbler: flags & COMMAND_FLAG_DRIBBLER != 0,
        kick_elevation,
        kick_power,
        localization_heading: (flags & COMMAND_FLAG_LOCALIZATION_HEADING != 0).then_some(heading),
        halt: flags & COMMAND_FLAG_HALT != 0,
    })
}

fn read_detail(r: &mut Reader<'_>) -> Result<WorldModelDetail, DecodeError> {
    let robot = r.u8("robot")?;
    let agent_time = r.f64("agent_time")?;
    let lines = r.count("line_points", MAX_DETAIL_LINE_POINTS)?;
    let balls = r.count("ball_measurements", MAX_DETAIL_BALLS)?;
    let obstacles = r.count("obstacles", MAX_DETAIL_OBSTACLES)?;
    let samples = r.count("trajectory", MAX_DETAIL_TRAJECTORY)?;
    let has_crossing = match r.u8("crossing")? {
        0 => false,
        1 => true,
        _ => return Err(DecodeError::InvalidField("crossing")),
    };
    let line_points = r.points("line_points", lines)?;
    let ball_measurements = r.points("ball_measurements", balls)?;
    let mut outlines = Vec::with_capacity(obstacles);
    for _ in 0..obstacles {
        let (lx, ly) = r.point("obstacles")?;
        let (rx, ry) = r.point("obstacles")?;
        let id = r.u16("obstacles")?;
        outlines.push(ObstacleOutline { left: Point2::new(lx, ly), right: Point2::new(rx, ry), id });
    }
    let mut trajectory = Vec::with_capacity(samples);
    for _ in 0..samples {
        trajectory.push(Point3::new(r.f32("trajectory")?, r.f32("trajectory")?, r.f32("trajectory")?));
    }
    let crossing = if has_crossing {
        let (x, y) = r.point("crossing")?;
        Some(Point2::new(x, y))
    } else {
        None
    };
    Ok(WorldModelDetail {
        robot,
        agent_time,
        line_points,
        ball_measurements,
        obstacles: outlines,
        trajectory,
        crossing,
    })
}

/// `cap` evenly spaced elements of `items` (all of them when there are few enough).
fn evenly_spaced<T>(items: &[T], cap: usize) -> impl Iterator<Item = &T> {
    let len = items.len();
    let n = len.min(cap);
    // k·len/n is strictly increasing in k and below len, so no element repeats.
    (0..n).filter_map(move |k| items.get(k * len / n))
}

fn bit(on: bool, mask: u8) -> u8 {
    if on { mask } else { 0 }
}

fn robot_flags_code(f: RobotFlags) -> u8 {
    bit(f.running, ROBOT_FLAG_RUNNING)
        | bit(f.role_forced, ROBOT_FLAG_ROLE_FORCED)
        | bit(f.coached, ROBOT_FLAG_COACHED)
        | bit(f.fallen, ROBOT_FLAG_FALLEN)
        | bit(f.lost, ROBOT_FLAG_LOST)
        | bit(f.heading_mismatch, ROBOT_FLAG_HEADING_MISMATCH)
}

// Enum codes are spelled out rather than taken from declaration order, so
// that reordering an agent enum cannot silently change the wire format. One
// table per enum gives both directions.
macro_rules! wire_codes {
    ($ty:ident, $to:ident, $from:ident, { $($variant:ident = $code:literal),+ $(,)? }) => {
        fn $to(v: $ty) -> u8 {
            match v {
                $($ty::$variant => $code,)+
            }
        }
        fn $from(c: u8) -> Option<$ty> {
            match c {
                $($code => Some($ty::$variant),)+
                _ => None,
            }
        }
    };
}
wire_codes!(TeamColour, team_code, team_from_code, { Cyan = 0, Magenta = 1 });
wire_codes!(GrabberMode, grabber_code, grabber_from_code, { Off = 0, Grab = 1, Hold = 2, Release = 3 });
wire_codes!(GrabberCalibration, calibration_code, calibration_from_code, { Low = 1, High = 2 });
wire_codes!(GoalColour, goal_code, goal_from_code, { Yellow = 0, Blue = 1 });
wire_codes!(RefereePhase, phase_code, phase_from_code, { Stop = 0, Prepare = 1, Play = 2 });
wire_codes!(SetPiece, set_piece_code, set_piece_from_code, {
    KickOff = 0, ThrowIn = 1, DropBall = 2, GoalKick = 3, FreeKick = 4, CornerKick = 5, Penalty = 6
});

/// Kicker codes are the team codes shifted by one, leaving 0 for "none".
fn kicker_code(t: TeamColour) -> u8 {
    team_code(t) + 1
}
fn kicker_from_code(c: u8) -> Option<TeamColour> {
    c.checked_sub(1).and_then(team_from_code)
}

struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    fn new(kind: Kind, sent_unix_us: u64) -> Self {
        let mut buf = Vec::with_capacity(MAX_DATAGRAM);
        buf.extend_from_slice(&MAGIC);
        buf.push(VERSION);
        buf.push(kind.code());
        buf.extend_from_slice(&[0, 0]); // payload length, patched by finish()
        buf.extend_from_slice(&sent_unix_us.to_le_bytes());
        Self { buf }
    }
    fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    fn u16(&mut self, v: u16) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// A metric value narrowed to f32 for compactness.
    fn f32(&mut self, v: f64) {
        self.f32_raw(v as f32);
    }
    fn f32_raw(&mut self, v: f32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn point(&mut self, x: f64, y: f64) {
        self.f32(x);
        self.f32(y);
    }
    /// A list count; callers have already capped it below 256 (asserted at compile time).
    fn count(&mut self, n: usize) {
        self.u8(u8::try_from(n).unwrap_or(u8::MAX));
    }
    fn finish(mut self) -> Vec<u8> {
        // The compile-time size assertions keep every payload within u16.
        let payload = u16::try_from(self.buf.len() - HEADER_LEN).unwrap_or(u16::MAX);
        self.buf[LENGTH_RANGE].copy_from_slice(&payload.to_le_bytes());
        self.buf
    }
}

/// A cursor over untrusted payload bytes; every read is checked.
struct Reader<'a> {
    rest: &'a [u8],
}

impl<'a> Reader<'a> {
    fn take<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], DecodeError> {
        let (head, tail) = self.rest.split_first_chunk::<N>().ok_or(DecodeError::PayloadTooShort(field))?;
        self.rest = tail;
        Ok(*head)
    }
    fn u8(&mut self, field: &'static str) -> Result<u8, DecodeError> {
        Ok(self.take::<1>(field)?[0])
    }
    fn u16(&mut self, field: &'static str) -> Result<u16, DecodeError> {
        Ok(u16::from_le_bytes(self.take(field)?))
    }
    fn u32(&mut self, field: &'static str) -> Result<u32, DecodeError> {
        Ok(u32::from_le_bytes(self.take(field)?))
    }
    fn u64(&mut self, field: &'static str) -> Result<u64, DecodeError> {
        Ok(u64::from_le_bytes(self.take(field)?))
    }
    fn f32_raw(&mut self, field: &'static str) -> Result<f32, DecodeError> {
        let v = f32::from_le_bytes(self.take(field)?);
        if v.is_finite() { Ok(v) } else { Err(DecodeError::InvalidField(field)) }
    }
    fn f32(&mut self, field: &'static str) -> Result<f64, DecodeError> {
        self.f32_raw(field).map(f64::from)
    }
    fn f64(&mut self, field: &'static str) -> Result<f64, DecodeError> {
        let v = f64::from_le_bytes(self.take(field)?);
        if v.is_finite() { Ok(v) } else { Err(DecodeError::InvalidField(field)) }
    }
    fn point(&mut self, field: &'static str) -> Result<(f64, f64), DecodeError> {
        Ok((self.f32(field)?, self.f32(field)?))
    }
    fn points(&mut self, field: &'static str, n: usize) -> Result<Vec<Point2<Robot>>, DecodeError> {
        // Check the bytes are there before allocating for them.
        if self.rest.len() < n * POINT_F32 {
            return Err(DecodeError::PayloadTooShort(field));
        }
        (0..n).map(|_| self.point(field).map(|(x, y)| Point2::new(x, y))).collect()
    }
    fn count(&mut self, field: &'static str, max: usize) -> Result<usize, DecodeError> {
        let count = usize::from(self.u8(field)?);
        if count > max { Err(DecodeError::TooMany { field, count, max }) } else { Ok(count) }
    }
    /// A bit set in which unknown bits are an error, so that a newer sender's
    /// meaning is never silently dropped.
    fn flags(&mut self, field: &'static str, known: u8) -> Result<u8, DecodeError> {
        let v = self.u8(field)?;
        if v & !known != 0 { Err(DecodeError::InvalidField(field)) } else { Ok(v) }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use proptest::prelude::*;

    const STAMP: u64 = 1_700_000_000_123_456;

    /// A shared state with every field away from its default.
    pub(crate) fn sample_shared_state() -> SharedState {
        SharedState {
            robot: RobotRecord {
                id: 3,
                role: Role::Striker,
                behaviour: Behaviour::Dribble,
                team: TeamColour::Magenta,
                goal: GoalColour::Blue,
                pose: Pose2::new(1.25, -2.5, 0.75),
                velocity: FieldVelocity { linear: Vec2::new(0.5, -0.25), angular: 1.5 },
                flags: RobotFlags { running: true, coached: true, lost: true, ..Default::default() },
                battery: 0.8,
                localization_quality: 0.95,
                formation: 2,
            },
            ball: BallRecord {
                position: Point2::new(3.1, 0.4),
                relative: Point2::new(1.9, 2.9),
                velocity: Vec2::new(-1.0, 0.1),
                visible: true,
                engaged: false,
            },
            obstacles: (0..5)
                .map(|i| ObstacleRecord {
                    position: Point2::new(f64::from(i) * 0.7, -1.3),
                    id: 1000 + i as u16,
                    radius: 0.2 + f64::from(i) * 0.01,
                    seen: i % 3 != 0,
                })
                .collect(),
            agent_time: 12_345.678_901,
            cycle: 424_242,
            coordination: Coordination { pass_line: PassLine::Occupied, pass_to: Some(4), covering: Some(1003) },
        }
    }

    pub(crate) fn sample_sensor_frame() -> SensorFrame {
        SensorFrame {
            robot: 2,
            team: TeamColour::Cyan,
            time: 98_765.432_1,
            line_points: (0..40).map(|i| Point2::new(f64::from(i) * 0.1, -f64::from(i) * 0.05)).collect(),
            obstacle_points: vec![Point2::new(1.0, 1.0), Point2::new(1.1, 0.9)],
            ball_candidates: vec![Point2::new(2.5, -0.3), Point2::new(-7.0, 9.0)],
            heading: -2.1,
            compass: -1.9,
            odometry: Twist2 { vx: 0.02, vy: -0.01, omega: 0.003 },
            battery: 0.66,
            ball_in_gap: true,
            fallen: true,
            referee: RefereeSignal {
                phase: RefereePhase::Prepare,
                set_piece: SetPiece::CornerKick,
                kicker: Some(TeamColour::Magenta),
                score_cyan: 2,
                score_magenta: 1,
                penalized: true,
            },
            frontal_blobs: vec![FrontalBlob { u: 320.5, v: 200.0, width: 42.0 }],
            depth_balls: vec![Point3::new(3.0, 0.5, 1.2), Point3::new(2.5, 0.4, 1.0)],
            batteries: sample_batteries(),
            kicker: KickerReading { volts: 361.5, ready: true },
            grabber: sample_grabber(),
            cursor_applied: Some(CursorApplied { stamp_unix_us: STAMP - 9_000, at_unix_us: STAMP - 2_500 }),
        }
    }

    fn sample_batteries() -> Vec<BatteryReading> {
        vec![BatteryReading { volts: 24.5, charge: 0.875 }, BatteryReading { volts: 12.25, charge: 0.5 }]
    }

    fn sample_grabber() -> GrabberReading {
        GrabberReading {
            mode: GrabberMode::Hold,
            arms: [
                ArmReading { raw: 700.0, low: 210.0, high: 742.0 },
                ArmReading { raw: 3.0, low: 245.0, high: 701.0 },
            ],
            barrier: true,
        }
    }

    pub(crate) fn sample_telemetry() -> MslTelemetry {
        MslTelemetry {
            robot: 2,
            time: 123.456,
            batteries: sample_batteries(),
            compass: -1.5,
            imu_yaw: 2.25,
            odometry: OdometryPose { x: 1.5, y: -0.25, theta: 7.0 },
            velocity: Twist2 { vx: 0.5, vy: -0.125, omega: 0.25 },
            kicker: KickerReading { volts: 120.0, ready: true },
            grabber: sample_grabber(),
            cursor: CursorState {
                active: true,
                deadman: true,
                request: 9,
                commands: 1234,
                commanded: Twist2 { vx: 0.75, vy: 0.25, omega: -1.0 },
                applied: Some(CursorApplied { stamp_unix_us: STAMP, at_unix_us: STAMP + 1_234 }),
            },
        }
    }

    #[test]
    fn telemetry_round_trips_and_refuses_bad_batteries() {
        let t = sample_telemetry();
        let bytes = encode_msl_telemetry(&t, STAMP);
        assert!(bytes.len() <= HEADER_LEN + MAX_TELEMETRY_PAYLOAD);
        // Every sample value is exact in f32.
        assert_eq!(decode(&bytes).unwrap().body, Body::MslTelemetry(t.clone()));
        let quiet =
            MslTelemetry { cursor: CursorState { applied: None, ..t.cursor }, batteries: Vec::new(), ..t.clone() };
        assert_eq!(decode(&encode_msl_telemetry(&quiet, 0)).unwrap().body, Body::MslTelemetry(quiet));
        let mut bad = t.clone();
        bad.batteries[0].charge = 1.5;
        assert_eq!(decode(&encode_msl_telemetry(&bad, 0)), Err(DecodeError::InvalidField("batteries")));
        let mut many = t;
        many.batteries = vec![BatteryReading { volts: 1.0, charge: 1.0 }; MAX_BATTERIES + 3];
        let Body::MslTelemetry(got) = decode(&encode_msl_telemetry(&many, 0)).unwrap().body else { panic!() };
        assert_eq!(got.batteries.len(), MAX_BATTERIES);
    }

    pub(crate) fn sample_actuator_command() -> ActuatorCommand {
        ActuatorCommand {
            robot: 2,
            frame_time: 98_765.432_1,
            velocity: Twist2 { vx: 1.5, vy: -0.5, omega: 2.0 },
            kick_speed: 6.5,
            dribbler: true,
            kick_elevation: 0.4,
            kick_power: 35.0,
            localization_heading: Some(1.25),
            grabber: Some(GrabberMode::Release),
            grabber_calibrate: Some(GrabberCalibration::Low),
            cursor_stamp_unix_us: STAMP,
            halt: true,
        }
    }

    /// Equal within the f32 the value travelled as.
    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= f64::from(f32::EPSILON) * a.abs().max(1.0)
    }
    fn close_pt<F: touchline_agent::frames::Frame>(a: Point2<F>, b: Point2<F>) -> bool {
        close(a.x, b.x) && close(a.y, b.y)
    }
    fn close_twist(a: Twist2, b: Twist2) -> bool {
        close(a.vx, b.vx) && close(a.vy, b.vy) && close(a.omega, b.omega)
    }

    fn assert_shared_close(got: &SharedState, want: &SharedState) {
        let (g, w) = (&got.robot, &want.robot);
        assert_eq!(
            (g.id, g.role, g.behaviour, g.team, g.goal, g.flags),
            (w.id, w.role, w.behaviour, w.team, w.goal, w.flags)
        );
        assert!(close_pt(g.pose.position, w.pose.position) && close(g.pose.heading, w.pose.heading), "{g:?} vs {w:?}");
        assert!(close(g.velocity.linear.x, w.velocity.linear.x) && close(g.velocity.linear.y, w.velocity.linear.y));
        assert!(close(g.velocity.angular, w.velocity.angular));
        assert_eq!((g.battery, g.localization_quality), (w.battery, w.localization_quality));
        assert_eq!(g.formation, w.formation);
        let (gb, wb) = (&got.ball, &want.ball);
        assert!(close_pt(gb.position, wb.position) && close_pt(gb.relative, wb.relative));
        assert!(close(gb.velocity.x, wb.velocity.x) && close(gb.velocity.y, wb.velocity.y));
        assert_eq!((gb.visible, gb.engaged), (wb.visible, wb.engaged));
        // Times are f64 on the wire, so they come back exactly.
        assert_eq!((got.agent_time, got.cycle), (want.agent_time, want.cycle));
        assert_eq!(got.obstacles.len(), want.obstacles.len());
        for (g, w) in got.obstacles.iter().zip(&want.obstacles) {
            assert_eq!((g.id, g.seen), (w.id, w.seen));
            assert!(close_pt(g.position, w.position) && close(g.radius, w.radius));
        }
    }

    fn assert_points_close(got: &[Point2<Robot>], want: &[Point2<Robot>]) {
        assert_eq!(got.len(), want.len());
        assert!(got.iter().zip(want).all(|(g, w)| close_pt(*g, *w)), "{got:?} vs {want:?}");
    }

    fn assert_sensor_close(got: &SensorFrame, want: &SensorFrame) {
        assert_eq!((got.robot, got.team, got.time), (want.robot, want.team, want.time));
        assert_points_close(&got.line_points, &want.line_points);
        assert_points_close(&got.obstacle_points, &want.obstacle_points);
        assert_points_close(&got.ball_candidates, &want.ball_candidates);
        assert!(close(got.heading, want.heading) && close_twist(got.odometry, want.odometry));
        assert!(close(got.compass, want.compass));
        assert_eq!(got.frontal_blobs, want.frontal_blobs);
        assert_eq!(got.depth_balls.len(), want.depth_balls.len());
        for (g, w) in got.depth_balls.iter().zip(&want.depth_balls) {
            assert!(close(g.x, w.x) && close(g.y, w.y) && close(g.z, w.z));
        }
        assert_eq!((got.battery, got.ball_in_gap, got.referee), (want.battery, want.ball_in_gap, want.referee));
        assert_eq!(got.batteries, want.batteries.iter().copied().take(MAX_BATTERIES).collect::<Vec<_>>());
        assert_eq!((got.kicker, got.grabber, got.cursor_applied), (want.kicker, want.grabber, want.cursor_applied));
    }

    #[test]
    fn shared_state_round_trips() {
        let s = sample_shared_state();
        let bytes = encode_shared_state(&s, STAMP);
        let d = decode(&bytes).unwrap();
        assert_eq!(d.sent_unix_us, STAMP);
        let Body::SharedState(got) = d.body else { panic!("wrong kind {:?}", d.body.kind()) };
        assert_shared_close(&got, &s);
    }

    #[test]
    fn a_shared_state_keeps_within_the_spl_limit_by_leaving_far_obstacles_home() {
        let s = sample_shared_state();
        let whole = encode_shared_state(&s, STAMP);
        assert!(whole.len() > 128, "the sample must be too large for the test to mean anything");
        let bytes = encode_shared_state_within(&s, STAMP, 128).unwrap();
        assert!(bytes.len() <= 128, "{} bytes", bytes.len());
        let Body::SharedState(got) = decode(&bytes).unwrap().body else { panic!("wrong kind") };
        assert!(!got.obstacles.is_empty() && got.obstacles.len() < s.obstacles.len());
        // The nearest to the robot at (1.25, -2.5) are the ones kept.
        let far = |o: &ObstacleRecord| o.position.distance(s.robot.pose.position);
        let kept_worst = got.obstacles.iter().map(far).fold(0.0, f64::max);
        let dropped_best = s
            .obstacles
            .iter()
            .filter(|o| !got.obstacles.iter().any(|g| g.id == o.id))
            .map(far)
            .fold(f64::INFINITY, f64::min);
        assert!(kept_worst <= dropped_best + 1e-6);
        // One that fits goes whole; a limit below the fixed part is refused.
        assert_eq!(encode_shared_state_within(&s, STAMP, whole.len()).unwrap(), whole);
        assert!(matches!(encode_shared_state_within(&s, STAMP, 40), Err(TooLarge { limit: 40, .. })));
    }

    #[test]
    fn sensor_frame_round_trips() {
        let f = sample_sensor_frame();
        let d = decode(&encode_sensor_frame(&f, STAMP)).unwrap();
        assert_eq!(d.sent_unix_us, STAMP);
        let Body::SensorFrame(got) = d.body else { panic!("wrong kind") };
        assert_sensor_close(&got, &f);
    }

    pub(crate) fn sample_detail() -> WorldModelDetail {
        WorldModelDetail {
            robot: 4,
            agent_time: 321.5,
            line_points: (0..100).map(|i| Point2::new(f64::from(i) * 0.05, 1.0)).collect(),
            ball_measurements: vec![Point2::new(2.0, 0.5)],
            obstacles: vec![ObstacleOutline { left: Point2::new(1.0, 1.2), right: Point2::new(1.1, 0.8), id: 4321 }],
            trajectory: (0..40).map(|i| Point3::new(f64::from(i) * 0.1, 0.0, 0.5)).collect(),
            crossing: Some(Point2::new(-9.0, 0.4)),
        }
    }

    #[test]
    fn detail_round_trips_with_lists_thinned_to_their_caps() {
        let d = sample_detail();
        let bytes = encode_detail(&d, STAMP);
        assert!(bytes.len() <= MAX_DATAGRAM);
        let Body::Detail(got) = decode(&bytes).unwrap().body else { panic!("wrong kind") };
        assert_eq!((got.robot, got.agent_time), (d.robot, d.agent_time));
        assert_eq!(got.line_points.len(), MAX_DETAIL_LINE_POINTS);
        assert_eq!(got.trajectory.len(), MAX_DETAIL_TRAJECTORY);
        assert!(close(got.trajectory[1].x, 0.2) && close(got.trajectory[1].z, 0.5));
        assert_eq!(got.obstacles[0].id, 4321);
        assert!(close_pt(got.obstacles[0].right, d.obstacles[0].right));
        assert!(close_pt(got.ball_measurements[0], d.ball_measurements[0]));
        assert!(close_pt(got.crossing.unwrap(), d.crossing.unwrap()));
        let none = WorldModelDetail { crossing: None, ..d };
        let Body::Detail(got) = decode(&encode_detail(&none, 0)).unwrap().body else { panic!() };
        assert_eq!(got.crossing, None);
        // The crossing flag is a bool: anything else is refused.
        let mut bad = encode_detail(&none, 0);
        bad[HEADER_LEN + U8 + F64 + 4 * U8] = 2;
        assert_eq!(decode(&bad), Err(DecodeError::InvalidField("crossing")));
    }

    #[test]
    fn actuator_command_round_trips() {
        let c = sample_actuator_command();
        let d = decode(&encode_actuator_command(&c, STAMP)).unwrap();
        assert_eq!(d.sent_unix_us, STAMP);
        let Body::ActuatorCommand(got) = d.body else { panic!("wrong kind") };
        assert_eq!(
            (got.robot, got.frame_time, got.kick_speed, got.dribbler),
            (c.robot, c.frame_time, c.kick_speed, c.dribbler)
        );
        assert!(close_twist(got.velocity, c.velocity));
        assert_eq!(got.kick_elevation, c.kick_elevation);
        assert_eq!(got.kick_power, c.kick_power);
        assert!(close(got.localization_heading.unwrap(), c.localization_heading.unwrap()));
        assert_eq!(
            (got.grabber, got.grabber_calibrate, got.cursor_stamp_unix_us, got.halt),
            (c.grabber, c.grabber_calibrate, c.cursor_stamp_unix_us, true)
        );
        let none =
            ActuatorCommand { localization_heading: None, grabber: None, grabber_calibrate: None, halt: false, ..c };
        let Body::ActuatorCommand(got) = decode(&encode_actuator_command(&none, STAMP)).unwrap().body else { panic!() };
        assert_eq!((got.localization_heading, got.grabber, got.grabber_calibrate, got.halt), (None, None, None, false));
    }

    #[test]
    fn defaults_round_trip_exactly() {
        let bodies = [
            Body::SharedState(SharedState::default()),
            Body::SensorFrame(SensorFrame::default()),
            Body::ActuatorCommand(ActuatorCommand::default()),
            Body::Detail(WorldModelDetail::default()),
        ];
        for body in bodies {
            assert_eq!(decode(&encode(&body, 0).unwrap()).unwrap().body, body);
        }
    }

    #[test]
    fn every_enum_value_round_trips() {
        let round_trips = |s: SharedState| {
            assert_eq!(decode(&encode_shared_state(&s, 0)).unwrap().body, Body::SharedState(s));
        };
        for role in Role::ALL {
            for behaviour in Behaviour::ALL {
                let mut s = SharedState::default();
                s.robot.role = role;
                s.robot.behaviour = behaviour;
                round_trips(s);
            }
        }
        for team in [TeamColour::Cyan, TeamColour::Magenta] {
            for goal in [GoalColour::Yellow, GoalColour::Blue] {
                let mut s = SharedState::default();
                s.robot.team = team;
                s.robot.goal = goal;
                round_trips(s);
            }
        }
        for phase in [RefereePhase::Stop, RefereePhase::Prepare, RefereePhase::Play] {
            for set_piece in SetPiece::ALL {
                for kicker in [None, Some(TeamColour::Cyan), Some(TeamColour::Magenta)] {
                    let f = SensorFrame {
                        referee: RefereeSignal { phase, set_piece, kicker, ..Default::default() },
                        ..Default::default()
                    };
                    assert_eq!(decode(&encode_sensor_frame(&f, 0)).unwrap().body, Body::SensorFrame(f));
                }
            }
        }
    }

    #[test]
    fn largest_messages_fit_one_datagram() {
        let mut s = sample_shared_state();
        s.obstacles = vec![ObstacleRecord::default(); MAX_SHARED_OBSTACLES + 10];
        let bytes = encode_shared_state(&s, 0);
        assert!(bytes.len() <= MAX_DATAGRAM);
        let Body::SharedState(got) = decode(&bytes).unwrap().body else { panic!() };
        assert_eq!(got.obstacles.len(), MAX_SHARED_OBSTACLES);

        let mut f = sample_sensor_frame();
        f.line_points = vec![Point2::new(1.0, 2.0); 1000];
        f.obstacle_points = vec![Point2::new(1.0, 2.0); 1000];
        f.ball_candidates = vec![Point2::new(1.0, 2.0); 1000];
        let bytes = encode_sensor_frame(&f, 0);
        assert!(bytes.len() <= MAX_DATAGRAM, "{}", bytes.len());
        let Body::SensorFrame(got) = decode(&bytes).unwrap().body else { panic!() };
        assert_eq!(
            (got.line_points.len(), got.obstacle_points.len(), got.ball_candidates.len()),
            (MAX_LINE_POINTS, MAX_OBSTACLE_POINTS, MAX_BALL_CANDIDATES)
        );
    }

    #[test]
    fn thinning_keeps_the_whole_scan_evenly() {
        let n = 3 * MAX_LINE_POINTS;
        let f = SensorFrame { line_points: (0..n).map(|i| Point2::new(i as f64, 0.0)).collect(), ..Default::default() };
        let Body::SensorFrame(got) = decode(&encode_sensor_frame(&f, 0)).unwrap().body else { panic!() };
        let xs: Vec<f64> = got.line_points.iter().map(|p| p.x).collect();
        let want: Vec<f64> = (0..MAX_LINE_POINTS).map(|k| (3 * k) as f64).collect();
        assert_eq!(xs, want);
    }

    /// Rewrites the payload-length field to match the current length.
    fn fix_length(bytes: &mut [u8]) {
        let len = u16::try_from(bytes.len() - HEADER_LEN).unwrap();
        bytes[LENGTH_RANGE].copy_from_slice(&len.to_le_bytes());
    }

    pub(crate) fn sample_cursor() -> CursorRequest {
        CursorRequest {
            robot: 3,
            command: CursorCommand {
                motion: CursorMotion::Wheels { vx: 1.25, vy: -0.5, omega: 2.0 },
                strike: Some(Strike::Pass { power: 0.75 }),
                slot: None,
                request: 77,
            },
            grabber: GrabberMode::Hold,
            calibrate: Some(GrabberCalibration::High),
        }
    }

    #[test]
    fn cursor_requests_round_trip_in_every_form() {
        let walk = CursorMotion::Walk { x: 0.5, y: -0.25, theta: 1.0, step_hz: 2.0 };
        let mut forms = vec![sample_cursor()];
        for (motion, strike, slot, grabber, calibrate) in [
            (CursorMotion::STOP, None, None, GrabberMode::Off, None),
            (walk, Some(Strike::Kick { power: 1.0 }), Some("kick_left".to_string()), GrabberMode::Grab, None),
            (walk, None, Some("é".repeat(MAX_SLOT_NAME / 2)), GrabberMode::Release, Some(GrabberCalibration::Low)),
        ] {
            forms.push(CursorRequest {
                robot: 1,
                command: CursorCommand { motion, strike, slot, request: 0 },
                grabber,
                calibrate,
            });
        }
        for c in forms {
            let bytes = encode_cursor(&c, STAMP).unwrap();
            assert!(bytes.len() <= HEADER_LEN + MAX_CURSOR_PAYLOAD);
            let d = decode(&bytes).unwrap();
            assert_eq!(d.sent_unix_us, STAMP);
            // Every sample value is exact in f32.
            assert_eq!(d.body, Body::Cursor(c));
        }
    }

    #[test]
    fn a_cursor_request_with_a_bad_slot_power_or_code_is_refused() {
        let mut c = sample_cursor();
        c.command.slot = Some("s".repeat(MAX_SLOT_NAME + 1));
        assert_eq!(encode_cursor(&c, 0), Err(EncodeError::SlotName { len: MAX_SLOT_NAME + 1 }));
        c.command.slot = Some(String::new());
        assert_eq!(encode_cursor(&c, 0), Err(EncodeError::SlotName { len: 0 }));
        // Offsets in the sample's payload: robot, motion tag, three f32, strike tag, power.
        const MOTION: usize = HEADER_LEN + U8;
        const STRIKE: usize = MOTION + U8 + 3 * F32;
        const POWER: usize = STRIKE + U8;
        const GRABBER: usize = POWER + F32 + U8 + U32;
        let good = encode_cursor(&sample_cursor(), 0).unwrap();
        let mut b = good.clone();
        b[MOTION] = 2;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("cursor.motion")));
        let mut b = good.clone();
        b[STRIKE] = 3;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("cursor.strike")));
        for bad in [1.5f32, -0.1, f32::NAN] {
            let mut b = good.clone();
            b[POWER..POWER + F32].copy_from_slice(&bad.to_le_bytes());
            assert_eq!(decode(&b), Err(DecodeError::InvalidField("cursor.strike")));
        }
        let mut b = good.clone();
        b[GRABBER] = 4;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("cursor.grabber")));
        let mut b = good.clone();
        b[GRABBER + 1] = 3;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("cursor.calibrate")));
        // A slot name that is not UTF-8, or longer than the cap.
        let mut c = sample_cursor();
        c.command.slot = Some("ab".into());
        let mut b = encode_cursor(&c, 0).unwrap();
        let slot = POWER + F32;
        b[slot + 1] = 0xFF;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("cursor.slot")));
        b[slot] = (MAX_SLOT_NAME + 1) as u8;
        assert!(matches!(decode(&b), Err(DecodeError::TooMany { field: "cursor.slot", .. })));
    }

    #[test]
    fn a_setup_carries_its_formation_by_name_and_refuses_a_bad_one() {
        let name = FormationName::new(&"f".repeat(MAX_FORMATION_NAME)).unwrap();
        let setup = RobotSetup {
            robot: 2,
            sequence: 9,
            team: TeamColour::Cyan,
            goal: GoalColour::Yellow,
            running: true,
            forced_role: None,
            formation: Some(name),
        };
        let good = encode_setup(&setup, STAMP);
        assert_eq!(decode(&good).unwrap().body, Body::Setup(setup));
        // The name's length byte follows the 9 bytes before it.
        let at = HEADER_LEN + 9;
        let mut b = good.clone();
        b[at] = (MAX_FORMATION_NAME + 1) as u8;
        b.push(b'f');
        fix_length(&mut b);
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("setup.formation")));
        let mut b = good.clone();
        b[at + 1] = 0xFF;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("setup.formation")));
        // A set-up of the version before formations is refused, not misread.
        let mut b = good;
        b[VERSION_OFFSET] = 4;
        assert_eq!(decode(&b), Err(DecodeError::UnsupportedVersion { got: 4 }));
    }

    #[test]
    fn header_checks_name_the_fault() {
        let good = encode_actuator_command(&sample_actuator_command(), STAMP);
        assert_eq!(decode(&good[..HEADER_LEN - 1]), Err(DecodeError::TooShort { len: HEADER_LEN - 1 }));
        assert_eq!(decode(&[]), Err(DecodeError::TooShort { len: 0 }));

        let mut b = good.clone();
        b[0] = b'X';
        assert_eq!(decode(&b), Err(DecodeError::BadMagic));

        let mut b = good.clone();
        b[VERSION_OFFSET] = VERSION + 1;
        assert_eq!(decode(&b), Err(DecodeError::UnsupportedVersion { got: VERSION + 1 }));

        for bad_kind in [0u8, 13, 255] {
            let mut b = good.clone();
            b[KIND_OFFSET] = bad_kind;
            assert_eq!(decode(&b), Err(DecodeError::UnknownKind { got: bad_kind }));
        }

        let mut b = good.clone();
        b.push(0);
        let actual = good.len() - HEADER_LEN + 1;
        assert_eq!(decode(&b), Err(DecodeError::LengthMismatch { declared: actual - 1, actual }));

        let mut b = good.clone();
        b.resize(MAX_DATAGRAM + 1, 0);
        assert_eq!(decode(&b), Err(DecodeError::Oversized { len: MAX_DATAGRAM + 1 }));
    }

    #[test]
    fn relays_with_bad_codes_are_refused_by_field() {
        let relay = RefereeRelay {
            robot: 2,
            signal: RefereeSignal {
                phase: RefereePhase::Prepare,
                set_piece: SetPiece::CornerKick,
                kicker: Some(TeamColour::Magenta),
                score_cyan: 1,
                score_magenta: 3,
                penalized: true,
            },
        };
        let good = encode_referee(&relay, 7);
        assert_eq!(good.len(), HEADER_LEN + REFEREE_RELAY_PAYLOAD);
        assert_eq!(decode(&good).unwrap().body, Body::Referee(relay));
        // Payload: robot, flags, phase, set piece, kicker, scores.
        for (offset, value, field) in
            [(1, 0x02, "relay.flags"), (2, 3, "referee.phase"), (3, 7, "referee.set_piece"), (4, 3, "referee.kicker")]
        {
            let mut b = good.clone();
            b[HEADER_LEN + offset] = value;
            assert_eq!(decode(&b), Err(DecodeError::InvalidField(field)));
        }
    }

    #[test]
    fn wrong_kind_for_payload_is_rejected() {
        // A command's bytes relabelled as a shared state do not parse as one.
        let mut b = encode_actuator_command(&sample_actuator_command(), 0);
        b[KIND_OFFSET] = Kind::SharedState.code();
        assert!(decode(&b).is_err());
        // And a shared state relabelled as a command has bytes left over.
        let mut b = encode_shared_state(&SharedState::default(), 0);
        b[KIND_OFFSET] = Kind::ActuatorCommand.code();
        assert!(decode(&b).is_err());
    }

    #[test]
    fn trailing_bytes_are_rejected() {
        let mut b = encode_actuator_command(&sample_actuator_command(), 0);
        b.extend_from_slice(&[0, 0, 0]);
        fix_length(&mut b);
        assert_eq!(decode(&b), Err(DecodeError::TrailingBytes { extra: 3 }));
    }

    #[test]
    fn payload_field_checks_name_the_fault() {
        // Byte offsets of fields in a shared-state payload.
        const ROLE: usize = HEADER_LEN + 1;
        const FLAGS: usize = HEADER_LEN + 5;
        const POSE_X: usize = HEADER_LEN + 6;
        const OBSTACLE_COUNT: usize = HEADER_LEN + ROBOT_RECORD_LEN + BALL_RECORD_LEN + F64 + U32 + COORDINATION_LEN;
        let good = encode_shared_state(&sample_shared_state(), 0);

        let mut b = good.clone();
        b[ROLE] = 200;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("robot.role")));

        let mut b = good.clone();
        b[FLAGS] = 0x80;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("robot.flags")));

        for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            let mut b = good.clone();
            b[POSE_X..POSE_X + F32].copy_from_slice(&bad.to_le_bytes());
            assert_eq!(decode(&b), Err(DecodeError::InvalidField("robot.pose")));
        }

        let mut b = good.clone();
        b[OBSTACLE_COUNT] = (MAX_SHARED_OBSTACLES + 1) as u8;
        assert_eq!(
            decode(&b),
            Err(DecodeError::TooMany {
                field: "obstacles",
                count: MAX_SHARED_OBSTACLES + 1,
                max: MAX_SHARED_OBSTACLES
            })
        );

        // An f64 time that is not finite.
        let mut s = sample_shared_state();
        s.agent_time = f64::NAN;
        assert_eq!(decode(&encode_shared_state(&s, 0)), Err(DecodeError::InvalidField("agent_time")));
        // A value too large for f32 becomes infinite and is rejected, not wrapped.
        let mut f = sample_sensor_frame();
        f.line_points[0].x = 1e300;
        assert_eq!(decode(&encode_sensor_frame(&f, 0)), Err(DecodeError::InvalidField("line_points")));
        let mut f = sample_sensor_frame();
        f.referee.kicker = None;
        let mut b = encode_sensor_frame(&f, 0);
        const KICKER: usize = HEADER_LEN + 2 * U8 + F64 + 6 * F32 + U8 + 2 * U8;
        b[KICKER] = 3;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("referee.kicker")));
    }

    #[test]
    fn over_limit_point_counts_are_rejected() {
        const LINE_COUNT: usize = HEADER_LEN + SENSOR_FIXED_LEN - 5 * U8;
        let mut b = encode_sensor_frame(&sample_sensor_frame(), 0);
        b[LINE_COUNT] = (MAX_LINE_POINTS + 1) as u8;
        assert!(matches!(decode(&b), Err(DecodeError::TooMany { field: "line_points", .. })));
        b[LINE_COUNT] = u8::MAX;
        assert!(matches!(decode(&b), Err(DecodeError::TooMany { field: "line_points", .. })));
    }

    fn arb_f64() -> impl Strategy<Value = f64> {
        -1000.0f64..1000.0
    }
    fn arb_point<F: touchline_agent::frames::Frame>() -> impl Strategy<Value = Point2<F>> {
        (arb_f64(), arb_f64()).prop_map(|(x, y)| Point2::new(x, y))
    }
    fn arb_team() -> impl Strategy<Value = TeamColour> {
        prop_oneof![Just(TeamColour::Cyan), Just(TeamColour::Magenta)]
    }

    fn arb_shared_state() -> impl Strategy<Value = SharedState> {
        (
            any::<u8>(),
            0..Role::ALL.len(),
            0..Behaviour::ALL.len(),
            arb_team(),
            (arb_f64(), arb_f64(), -3.0f64..3.0),
            any::<[bool; 8]>(),
            (arb_point(), arb_point()),
            proptest::collection::vec((arb_point(), any::<u16>()), 0..MAX_SHARED_OBSTACLES),
            (0.0f64..1e7, any::<u32>()),
        )
            .prop_map(|(id, role, behaviour, team, (x, y, h), flags, (ball, rel), obstacles, (t, cycle))| {
                let mut s = SharedState::default();
                s.robot.id = id;
                s.robot.formation = cycle as u8;
                s.robot.role = Role::ALL[role];
                s.robot.behaviour = Behaviour::ALL[behaviour];
                s.robot.team = team;
                s.robot.goal = if flags[4] { GoalColour::Blue } else { GoalColour::Yellow };
                s.robot.pose = Pose2::new(x, y, h);
                s.robot.flags = RobotFlags {
                    running: flags[0],
                    role_forced: flags[1],
                    coached: flags[2],
                    fallen: flags[5],
                    lost: flags[6],
                    heading_mismatch: flags[7],
                };
                s.ball.position = ball;
                s.ball.relative = rel;
                s.ball.visible = flags[3];
                s.obstacles = obstacles
                    .into_iter()
                    .map(|(position, id)| ObstacleRecord { position, id, radius: 0.25, seen: id % 2 == 0 })
                    .collect();
                s.agent_time = t;
                s.cycle = cycle;
                s
            })
    }

    fn arb_sensor_frame() -> impl Strategy<Value = SensorFrame> {
        (
            any::<u8>(),
            arb_team(),
            0.0f64..1e7,
            proptest::collection::vec(arb_point(), 0..MAX_LINE_POINTS),
            proptest::collection::vec(arb_point(), 0..MAX_OBSTACLE_POINTS),
            proptest::collection::vec(arb_point(), 0..MAX_BALL_CANDIDATES),
            any::<bool>(),
        )
            .prop_map(|(robot, team, time, line_points, obstacle_points, ball_candidates, ball_in_gap)| {
                SensorFrame {
                    robot,
                    team,
                    time,
                    line_points,
                    obstacle_points,
                    ball_candidates,
                    ball_in_gap,
                    ..Default::default()
                }
            })
    }

    /// A valid datagram of any kind.
    fn arb_datagram() -> impl Strategy<Value = Vec<u8>> {
        prop_oneof![
            arb_shared_state().prop_map(|s| encode_shared_state(&s, STAMP)),
            arb_sensor_frame().prop_map(|f| encode_sensor_frame(&f, STAMP)),
            (arb_f64(), any::<bool>()).prop_map(|(v, dribbler)| encode_actuator_command(
                &ActuatorCommand { velocity: Twist2 { vx: v, vy: -v, omega: v }, dribbler, ..Default::default() },
                STAMP
            )),
            arb_detail().prop_map(|d| encode_detail(&d, STAMP)),
            arb_relay().prop_map(|r| encode_referee(&r, STAMP)),
            (arb_f64(), any::<u32>()).prop_map(|(v, commands)| {
                let mut t = sample_telemetry();
                t.odometry.x = v;
                t.cursor.commands = commands;
                encode_msl_telemetry(&t, STAMP)
            }),
            Just(encode_joints(&humanoid::tests::sample_joints(), STAMP)),
            Just(encode_slot_play(&humanoid::tests::kick_request(), STAMP)),
            Just(encode_humanoid_telemetry(&humanoid::tests::sample_telemetry(), STAMP)),
            (arb_f64(), any::<u32>(), any::<bool>()).prop_map(|(v, request, walk)| {
                let mut c = sample_cursor();
                c.command.request = request;
                c.command.motion = if walk {
                    CursorMotion::Walk { x: v, y: -v, theta: v, step_hz: 1.0 }
                } else {
                    CursorMotion::Wheels { vx: v, vy: -v, omega: v }
                };
                encode_cursor(&c, STAMP).unwrap()
            }),
        ]
    }

    fn arb_relay() -> impl Strategy<Value = RefereeRelay> {
        (
            any::<u8>(),
            prop::sample::select(vec![RefereePhase::Stop, RefereePhase::Prepare, RefereePhase::Play]),
            prop::sample::select(SetPiece::ALL.to_vec()),
            proptest::option::of(prop::sample::select(vec![TeamColour::Cyan, TeamColour::Magenta])),
            any::<u8>(),
            any::<u8>(),
            any::<bool>(),
        )
            .prop_map(|(robot, phase, set_piece, kicker, score_cyan, score_magenta, penalized)| RefereeRelay {
                robot,
                signal: RefereeSignal { phase, set_piece, kicker, score_cyan, score_magenta, penalized },
            })
    }

    fn arb_setup() -> impl Strategy<Value = RobotSetup> {
        (
            any::<u8>(),
            any::<u32>(),
            any::<bool>(),
            any::<bool>(),
            any::<bool>(),
            proptest::option::of(prop::sample::select(Role::ALL.to_vec())),
            proptest::option::of("[a-z0-9 é-]{1,16}"),
        )
            .prop_map(|(robot, sequence, magenta, blue, running, forced_role, formation)| RobotSetup {
                robot,
                sequence,
                team: if magenta { TeamColour::Magenta } else { TeamColour::Cyan },
                goal: if blue { GoalColour::Blue } else { GoalColour::Yellow },
                running,
                forced_role,
                formation: formation.map(|n| FormationName::new(&n).unwrap()),
            })
    }

    fn arb_detail() -> impl Strategy<Value = WorldModelDetail> {
        (
            proptest::collection::vec(arb_point(), 0..2 * MAX_DETAIL_LINE_POINTS),
            proptest::collection::vec((arb_point(), arb_point(), any::<u16>()), 0..MAX_DETAIL_OBSTACLES),
            proptest::collection::vec((arb_f64(), arb_f64(), arb_f64()), 0..MAX_DETAIL_TRAJECTORY),
            proptest::option::of(arb_point()),
        )
            .prop_map(|(line_points, outlines, samples, crossing)| WorldModelDetail {
                robot: 3,
                agent_time: 42.0,
                line_points,
                ball_measurements: Vec::new(),
                obstacles: outlines.into_iter().map(|(left, right, id)| ObstacleOutline { left, right, id }).collect(),
                trajectory: samples.into_iter().map(|(x, y, z)| Point3::new(x, y, z)).collect(),
                crossing,
            })
    }

    proptest! {
        #[test]
        fn random_shared_states_round_trip(s in arb_shared_state()) {
            let Body::SharedState(got) = decode(&encode_shared_state(&s, STAMP)).unwrap().body else {
                panic!("wrong kind")
            };
            assert_shared_close(&got, &s);
        }

        #[test]
        fn random_sensor_frames_round_trip(f in arb_sensor_frame()) {
            let Body::SensorFrame(got) = decode(&encode_sensor_frame(&f, STAMP)).unwrap().body else {
                panic!("wrong kind")
            };
            assert_sensor_close(&got, &f);
        }

        #[test]
        fn random_referee_relays_round_trip(relay in arb_relay()) {
            let d = decode(&encode_referee(&relay, STAMP)).unwrap();
            prop_assert_eq!(d.body, Body::Referee(relay));
            prop_assert_eq!(d.sent_unix_us, STAMP);
        }

        #[test]
        fn random_setups_round_trip(setup in arb_setup()) {
            let d = decode(&encode_setup(&setup, STAMP)).unwrap();
            prop_assert_eq!(d.body, Body::Setup(setup));
        }

        #[test]
        fn random_setup_payloads_are_refused_or_valid(payload in proptest::collection::vec(any::<u8>(), 0..48)) {
            let setup = RobotSetup {
                robot: 0,
                sequence: 0,
                team: TeamColour::Cyan,
                goal: GoalColour::Yellow,
                running: false,
                forced_role: None,
                formation: None,
            };
            let mut b = encode_setup(&setup, 0);
            b.truncate(HEADER_LEN);
            b.extend_from_slice(&payload);
            fix_length(&mut b);
            match decode(&b) {
                Ok(Datagram { body: Body::Setup(s), .. }) => prop_assert_eq!(encode_setup(&s, 0), b),
                Ok(other) => prop_assert!(false, "decoded as {:?}", other.body.kind()),
                Err(_) => {}
            }
        }

        #[test]
        fn random_relay_payloads_are_refused_or_valid(payload in proptest::collection::vec(any::<u8>(), 0..16)) {
            let mut b = encode_referee(&RefereeRelay::default(), 0);
            b.truncate(HEADER_LEN);
            b.extend_from_slice(&payload);
            fix_length(&mut b);
            match decode(&b) {
                // Anything accepted re-encodes to the same bytes: nothing was guessed.
                Ok(Datagram { body: Body::Referee(r), .. }) => prop_assert_eq!(encode_referee(&r, 0), b),
                Ok(other) => prop_assert!(false, "decoded as {:?}", other.body.kind()),
                Err(_) => {}
            }
        }

        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..2 * MAX_DATAGRAM)) {
            let result = decode(&bytes);
            if !bytes.starts_with(&MAGIC) {
                prop_assert!(result.is_err());
            }
        }

        #[test]
        fn random_payload_behind_a_valid_header_never_panics(
            kind in 0u8..16,
            payload in proptest::collection::vec(any::<u8>(), 0..MAX_DATAGRAM - HEADER_LEN),
        ) {
            let mut b = encode_actuator_command(&ActuatorCommand::default(), 0);
            b.truncate(HEADER_LEN);
            b[KIND_OFFSET] = kind;
            b.extend_from_slice(&payload);
            fix_length(&mut b);
            let _ = decode(&b);
        }

        #[test]
        fn every_strict_prefix_is_rejected(b in arb_datagram()) {
            prop_assert!(decode(&b).is_ok());
            for len in 0..b.len() {
                prop_assert!(decode(&b[..len]).is_err(), "prefix of {} bytes accepted", len);
            }
        }

        #[test]
        fn wrong_version_is_rejected(b in arb_datagram(), version in any::<u8>()) {
            prop_assume!(version != VERSION);
            let mut b = b;
            b[VERSION_OFFSET] = version;
            prop_assert_eq!(decode(&b), Err(DecodeError::UnsupportedVersion { got: version }));
        }

        #[test]
        fn flipped_magic_is_rejected(b in arb_datagram(), bit in 0usize..32) {
            let mut b = b;
            b[bit / 8] ^= 1 << (bit % 8);
            prop_assert_eq!(decode(&b), Err(DecodeError::BadMagic));
        }

        #[test]
        fn oversized_is_rejected(b in arb_datagram(), extra in 1usize..1000) {
            let mut b = b;
            b.resize(MAX_DATAGRAM + extra, 0);
            prop_assert_eq!(decode(&b), Err(DecodeError::Oversized { len: MAX_DATAGRAM + extra }));
        }

        #[test]
        fn length_field_mismatch_is_rejected(b in arb_datagram(), declared in any::<u16>()) {
            let actual = b.len() - HEADER_LEN;
            prop_assume!(usize::from(declared) != actual);
            let mut b = b;
            b[LENGTH_RANGE].copy_from_slice(&declared.to_le_bytes());
            prop_assert_eq!(decode(&b), Err(DecodeError::LengthMismatch { declared: usize::from(declared), actual }));
        }

        #[test]
        fn appended_bytes_are_rejected(b in arb_datagram(), extra in proptest::collection::vec(any::<u8>(), 1..64)) {
            let mut b = b;
            b.extend_from_slice(&extra);
            prop_assert!(decode(&b).is_err());
        }

        #[test]
        fn any_single_byte_corruption_never_panics(b in arb_datagram(), at in any::<prop::sample::Index>(), v in any::<u8>()) {
            let mut b = b;
            let i = at.index(b.len());
            b[i] = v;
            let _ = decode(&b);
        }
    }
}
