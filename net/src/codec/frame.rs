//! The envelope every datagram travels in: the header's magic, version,
//! kind, length and stamp; the [`Kind`] and [`Body`] of all messages; and
//! [`encode`] and [`decode`], which dispatch to each kind's file.

use touchline_agent::detail::WorldModelDetail;
use touchline_agent::humanoid::humanoid_io::{HumanoidCommand, HumanoidSensorFrame};
use touchline_agent::humanoid::vision_frame::VisionFrame;
use touchline_agent::messages::{ActuatorCommand, SensorFrame};
use touchline_agent::remote::cursor::MAX_SLOT_NAME;
use touchline_agent::remote::msl_telemetry::MslTelemetry;
use touchline_agent::worldstate::RobotId;
use touchline_agent::worldstate::SharedState;

use super::actuator_command::{ACTUATOR_COMMAND_PAYLOAD, encode_actuator_command, read_actuator_command};
use super::camera_frame::{
    CameraChunk, CameraRequest, encode_camera_chunk, encode_camera_request, read_camera_chunk, read_camera_request,
};
use super::coach::{CoachMessage, encode_coach, read_coach};
use super::cursor::{CursorRequest, encode_cursor, read_cursor};
use super::detail::{MAX_DETAIL_PAYLOAD, encode_detail, read_detail};
use super::humanoid::{
    self, JointsRequest, SlotPlayRequest, encode_humanoid_telemetry, encode_joints, encode_slot_play,
};
use super::humanoid_body::{
    encode_humanoid_command, encode_humanoid_sensors, encode_vision_frame, read_humanoid_command,
    read_humanoid_sensors, read_vision_frame,
};
use super::referee::{REFEREE_RELAY_PAYLOAD, RefereeRelay, encode_referee, read_referee};
use super::sensor_frame::{MAX_BALL_CANDIDATES, MAX_DEPTH_BALLS, MAX_FRONTAL_BLOBS, MAX_LINE_POINTS};
use super::sensor_frame::{MAX_OBSTACLE_POINTS, MAX_SENSOR_FRAME_PAYLOAD, encode_sensor_frame, read_sensor_frame};
use super::setup::{RobotSetup, encode_setup, read_setup};
use super::shared_state::{MAX_SHARED_OBSTACLES, MAX_SHARED_STATE_PAYLOAD, encode_shared_state, read_shared_state};
use super::telemetry::{encode_msl_telemetry, read_msl_telemetry};
use super::wire::{F64, Reader};

/// First four bytes of every datagram.
pub const MAGIC: [u8; 4] = *b"TLNT";
/// The format version this build writes and reads.
pub const VERSION: u8 = 6;
/// Bytes before the payload.
pub const HEADER_LEN: usize = 16;
/// The largest datagram either side accepts: below a 1500-byte Ethernet MTU
/// after IP and UDP headers, so a datagram is never fragmented.
pub const MAX_DATAGRAM: usize = 1400;

const MAGIC_RANGE: std::ops::Range<usize> = 0..4;
pub(super) const VERSION_OFFSET: usize = 4;
pub(super) const KIND_OFFSET: usize = 5;
pub(super) const LENGTH_RANGE: std::ops::Range<usize> = 6..8;
const TIMESTAMP_RANGE: std::ops::Range<usize> = 8..16;

// The caps are chosen so that the largest message of each kind fits one
// datagram; these fail to compile if a field or cap change breaks that, and
// they also guarantee that list counts fit their u8 count fields.
const _: () = assert!(HEADER_LEN + MAX_SHARED_STATE_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(HEADER_LEN + MAX_SENSOR_FRAME_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(HEADER_LEN + ACTUATOR_COMMAND_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(HEADER_LEN + MAX_DETAIL_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(HEADER_LEN + REFEREE_RELAY_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(MAX_DATAGRAM <= u16::MAX as usize);
pub(super) const MAX_COUNT: usize = u8::MAX as usize;
const _: () = assert!(MAX_LINE_POINTS <= MAX_COUNT);
const _: () = assert!(MAX_OBSTACLE_POINTS <= MAX_COUNT);
const _: () = assert!(MAX_BALL_CANDIDATES <= MAX_COUNT);
const _: () = assert!(MAX_FRONTAL_BLOBS <= MAX_COUNT);
const _: () = assert!(MAX_DEPTH_BALLS <= MAX_COUNT);
const _: () = assert!(MAX_SHARED_OBSTACLES <= MAX_COUNT);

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
    /// A humanoid body's cycle, body to agent, on the local RTDB.
    HumanoidSensors = 13,
    /// One camera frame's detections, humanoid body to agent, on the local RTDB.
    HumanoidVision = 14,
    /// A humanoid agent's orders, agent to body, on the local RTDB.
    HumanoidCommand = 15,
    /// The station asks a humanoid for one camera image (signed).
    CameraRequest = 16,
    /// A piece of a camera image's PNG, body to agent to the asker's port.
    CameraChunk = 17,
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
            13 => Some(Kind::HumanoidSensors),
            14 => Some(Kind::HumanoidVision),
            15 => Some(Kind::HumanoidCommand),
            16 => Some(Kind::CameraRequest),
            17 => Some(Kind::CameraChunk),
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
    HumanoidTelemetry(touchline_agent::humanoid::humanoid_remote::HumanoidTelemetry),
    HumanoidSensors(HumanoidSensorFrame),
    /// The robot it is of, and the frame.
    HumanoidVision(RobotId, VisionFrame),
    HumanoidCommand(HumanoidCommand),
    CameraRequest(CameraRequest),
    CameraChunk(CameraChunk),
    Cursor(CursorRequest),
    MslTelemetry(MslTelemetry),
}

/// Why a message cannot be encoded.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EncodeError {
    #[error("slot behaviour name of {len} bytes: it must be 1 to {MAX_SLOT_NAME} bytes")]
    SlotName { len: usize },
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
            Body::HumanoidSensors(_) => Kind::HumanoidSensors,
            Body::HumanoidVision(..) => Kind::HumanoidVision,
            Body::HumanoidCommand(_) => Kind::HumanoidCommand,
            Body::CameraRequest(_) => Kind::CameraRequest,
            Body::CameraChunk(_) => Kind::CameraChunk,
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
        Body::HumanoidSensors(f) => encode_humanoid_sensors(f, sent_unix_us),
        Body::HumanoidVision(robot, f) => encode_vision_frame(*robot, f, sent_unix_us),
        Body::HumanoidCommand(c) => encode_humanoid_command(c, sent_unix_us),
        Body::CameraRequest(r) => encode_camera_request(r, sent_unix_us),
        Body::CameraChunk(c) => encode_camera_chunk(c, sent_unix_us),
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
        Kind::HumanoidSensors => Body::HumanoidSensors(read_humanoid_sensors(&mut r)?),
        Kind::HumanoidVision => {
            let (robot, frame) = read_vision_frame(&mut r)?;
            Body::HumanoidVision(robot, frame)
        }
        Kind::HumanoidCommand => Body::HumanoidCommand(read_humanoid_command(&mut r)?),
        Kind::CameraRequest => Body::CameraRequest(read_camera_request(&mut r)?),
        Kind::CameraChunk => Body::CameraChunk(read_camera_chunk(&mut r)?),
        Kind::Cursor => Body::Cursor(read_cursor(&mut r)?),
        Kind::MslTelemetry => Body::MslTelemetry(read_msl_telemetry(&mut r)?),
    };
    if !r.rest.is_empty() {
        return Err(DecodeError::TrailingBytes { extra: r.rest.len() });
    }
    Ok(Datagram { sent_unix_us, body })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::shared_state::{BALL_RECORD_LEN, COORDINATION_LEN, ROBOT_RECORD_LEN};
    use crate::codec::tests::*;
    use crate::codec::wire::{F32, U8, U32};
    use proptest::prelude::*;
    use touchline_agent::frames::Point2;
    use touchline_agent::messages::{RefereePhase, RefereeSignal, SetPiece};
    use touchline_agent::worldstate::{Behaviour, GoalColour, ObstacleRecord, Role, TeamColour};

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

        for bad_kind in [0u8, 18, 255] {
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

    proptest! {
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
