//! What a Touchline match log holds (thesis §6.1.1; DESIGN.md "Files and
//! formats" → Logs): every team message the station receives or sends, as
//! protobuf, each channel's schema a `google.protobuf.FileDescriptorSet`,
//! so that any MCAP reader can decode it (docs/LOG_FORMAT.md; the schema is
//! [`crate::log::schema`], the message forms [`crate::log::proto`]).
//!
//! Channels: `/robot/<N>/shared`, `/robot/<N>/detail`, `/robot/<N>/telemetry`, `/station/referee`,
//! `/station/coach`, `/station/setup`, `/station/cursor` and `/station/monitor` (the league
//! monitor's raw datagrams, no team message: [`LogRecord::monitor`], [`LogRecord::decode_monitor`]),
//! and `/robot/<N>/camera/<top|bottom>`: camera images logged on the operator's
//! request, as `foxglove.CompressedImage` with Foxglove's own schema, so that
//! Foxglove, rerun and other MCAP tools show them ([`LogRecord::image`]). Log time is the station's wall clock, ns since the
//! UNIX epoch; publish time is the sender's stamp; the agent's own time stays
//! inside the payload.
//!
//! Logs written before protobuf hold JSON payloads (`crate::log::json`):
//! they still decode, told apart by their first byte, `{`, which no
//! payload of this schema starts with (it would be field 15 of the
//! group wire type, which proto3 has not).

use crate::codec::{CoachMessage, CursorRequest, RefereeRelay, RobotSetup};
use crate::log::json::FromLogged;
use crate::log::proto::{
    CameraRequestPb, CoachMessagePb, CursorRequestPb, HumanoidTelemetryPb, JointsRequestPb, MonitorDatagramPb,
    MslTelemetryPb, OutOfRange, RefereeRelayPb, RobotSetupPb, SetupError, SharedStatePb, SlotLogError,
    SlotPlayRequestPb, WorldModelDetailPb,
};
use crate::referee::league_monitor::MonitorChannel;
use crate::team::TeamMessage;
use prost::Message as _;
use serde::Serialize;
use touchline_agent::detail::WorldModelDetail;
use touchline_agent::humanoid::body_model::CameraId;
use touchline_agent::remote::msl_telemetry::MslTelemetry;
use touchline_agent::worldstate::{RobotId, SharedState};

/// The MCAP schema encoding of every channel.
pub const SCHEMA_ENCODING: &str = "protobuf";
/// The MCAP message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "protobuf";
/// The MCAP profile Touchline writes.
pub const PROFILE: &str = "touchline";

/// One channel's schema: its MCAP name, the fully-qualified protobuf
/// message name; its data is [`crate::log::schema::descriptor_set_bytes`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogSchema {
    pub name: &'static str,
}

impl LogSchema {
    /// The schema record's data: the serialized FileDescriptorSet
    /// (Touchline's, or Foxglove's for the camera images).
    pub fn data(self) -> &'static [u8] {
        if self == IMAGE_SCHEMA {
            static FOXGLOVE: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
            return FOXGLOVE.get_or_init(|| {
                crate::log::foxglove::descriptor::descriptor_set_bytes(IMAGE_SCHEMA.name)
                    .expect("Foxglove's CompressedImage schema is in the table")
            });
        }
        crate::log::schema::descriptor_set_bytes()
    }

    /// The message's short name in [`crate::log::schema::MESSAGES`].
    pub fn message(self) -> &'static str {
        self.name.rsplit('.').next().unwrap_or(self.name)
    }
}

pub const SHARED_SCHEMA: LogSchema = LogSchema { name: "touchline.log.SharedState" };
pub const DETAIL_SCHEMA: LogSchema = LogSchema { name: "touchline.log.WorldModelDetail" };
pub const REFEREE_SCHEMA: LogSchema = LogSchema { name: "touchline.log.RefereeRelay" };
pub const COACH_SCHEMA: LogSchema = LogSchema { name: "touchline.log.CoachMessage" };
pub const SETUP_SCHEMA: LogSchema = LogSchema { name: "touchline.log.RobotSetup" };
pub const HUMANOID_SCHEMA: LogSchema = LogSchema { name: "touchline.log.HumanoidTelemetry" };
pub const JOINTS_SCHEMA: LogSchema = LogSchema { name: "touchline.log.JointsRequest" };
pub const SLOT_SCHEMA: LogSchema = LogSchema { name: "touchline.log.SlotPlayRequest" };
pub const CURSOR_SCHEMA: LogSchema = LogSchema { name: "touchline.log.CursorRequest" };
pub const TELEMETRY_SCHEMA: LogSchema = LogSchema { name: "touchline.log.MslTelemetry" };
pub const CAMERA_SCHEMA: LogSchema = LogSchema { name: "touchline.log.CameraRequest" };
pub const MONITOR_SCHEMA: LogSchema = LogSchema { name: "touchline.log.MonitorDatagram" };
pub const IMAGE_SCHEMA: LogSchema = LogSchema { name: crate::log::foxglove::COMPRESSED_IMAGE };

/// A log channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Topic {
    /// A robot's shared state, as received.
    Shared(RobotId),
    /// A robot's world-model detail, as received.
    Detail(RobotId),
    /// An MSL robot's body and cursor state, as received.
    Telemetry(RobotId),
    /// A referee call the station relayed (to the robot named inside).
    Referee,
    /// The coach's cover duties the station sent.
    Coach,
    /// Team control the station sent (to the robot named inside).
    Setup,
    /// A remote-controlled humanoid's telemetry, as received.
    Humanoid(RobotId),
    /// The joint puppeteer's commands the station sent (to the robot named inside).
    Joints,
    /// Slot behaviours the station sent to play (to the robot named inside).
    Slot,
    /// The operator's cursor the station sent (to the robot named inside).
    Cursor,
    /// Camera images the station asked for (of the robot named inside).
    Camera,
    /// A datagram the league monitor received: GameController packets of
    /// both teams, or a team message.
    Monitor,
    /// A humanoid's camera image, logged on the operator's request.
    Image(RobotId, CameraId),
}

impl Topic {
    pub fn name(self) -> String {
        match self {
            Topic::Shared(n) => format!("/robot/{n}/shared"),
            Topic::Detail(n) => format!("/robot/{n}/detail"),
            Topic::Telemetry(n) => format!("/robot/{n}/telemetry"),
            Topic::Referee => "/station/referee".into(),
            Topic::Coach => "/station/coach".into(),
            Topic::Setup => "/station/setup".into(),
            Topic::Humanoid(n) => format!("/robot/{n}/humanoid"),
            Topic::Joints => "/station/joints".into(),
            Topic::Slot => "/station/slot".into(),
            Topic::Cursor => "/station/cursor".into(),
            Topic::Camera => "/station/camera".into(),
            Topic::Monitor => "/station/monitor".into(),
            Topic::Image(n, camera) => format!("/robot/{n}/camera/{}", camera_name(camera)),
        }
    }

    /// The topic of a channel name; `None` for a channel Touchline does not write.
    pub fn parse(name: &str) -> Option<Topic> {
        match name {
            "/station/referee" => return Some(Topic::Referee),
            "/station/coach" => return Some(Topic::Coach),
            "/station/setup" => return Some(Topic::Setup),
            "/station/joints" => return Some(Topic::Joints),
            "/station/slot" => return Some(Topic::Slot),
            "/station/cursor" => return Some(Topic::Cursor),
            "/station/camera" => return Some(Topic::Camera),
            "/station/monitor" => return Some(Topic::Monitor),
            _ => {}
        }
        let rest = name.strip_prefix("/robot/")?;
        let (n, kind) = rest.split_once('/')?;
        // Only the canonical spelling, so that name() and parse() agree.
        let id: RobotId = n.parse().ok().filter(|id: &RobotId| id.to_string() == n)?;
        match kind {
            "shared" => Some(Topic::Shared(id)),
            "detail" => Some(Topic::Detail(id)),
            "telemetry" => Some(Topic::Telemetry(id)),
            "humanoid" => Some(Topic::Humanoid(id)),
            "camera/top" => Some(Topic::Image(id, CameraId::Top)),
            "camera/bottom" => Some(Topic::Image(id, CameraId::Bottom)),
            _ => None,
        }
    }

    pub fn schema(self) -> LogSchema {
        match self {
            Topic::Shared(_) => SHARED_SCHEMA,
            Topic::Detail(_) => DETAIL_SCHEMA,
            Topic::Telemetry(_) => TELEMETRY_SCHEMA,
            Topic::Referee => REFEREE_SCHEMA,
            Topic::Coach => COACH_SCHEMA,
            Topic::Setup => SETUP_SCHEMA,
            Topic::Humanoid(_) => HUMANOID_SCHEMA,
            Topic::Joints => JOINTS_SCHEMA,
            Topic::Slot => SLOT_SCHEMA,
            Topic::Cursor => CURSOR_SCHEMA,
            Topic::Camera => CAMERA_SCHEMA,
            Topic::Monitor => MONITOR_SCHEMA,
            Topic::Image(..) => IMAGE_SCHEMA,
        }
    }

    /// The robot whose channel this is.
    pub fn robot(self) -> Option<RobotId> {
        match self {
            Topic::Shared(n) | Topic::Detail(n) | Topic::Telemetry(n) | Topic::Humanoid(n) | Topic::Image(n, _) => {
                Some(n)
            }
            Topic::Referee
            | Topic::Coach
            | Topic::Setup
            | Topic::Joints
            | Topic::Slot
            | Topic::Cursor
            | Topic::Camera
            | Topic::Monitor => None,
        }
    }

    pub fn of(message: &TeamMessage) -> Topic {
        match message {
            TeamMessage::Shared(s) => Topic::Shared(s.robot.id),
            TeamMessage::Detail(d) => Topic::Detail(d.robot),
            TeamMessage::MslTelemetry(t) => Topic::Telemetry(t.robot),
            TeamMessage::Referee(_) => Topic::Referee,
            TeamMessage::Coach(_) => Topic::Coach,
            TeamMessage::Setup(_) => Topic::Setup,
            TeamMessage::HumanoidTelemetry(t) => Topic::Humanoid(t.robot),
            TeamMessage::Joints(_) => Topic::Joints,
            TeamMessage::SlotPlay(_) => Topic::Slot,
            TeamMessage::Cursor(_) => Topic::Cursor,
            TeamMessage::CameraRequest(_) => Topic::Camera,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum LogMessageError {
    #[error("{topic}: the payload is not a valid message: {source}")]
    Protobuf { topic: String, source: prost::DecodeError },
    #[error("{topic}: {source}")]
    Value { topic: String, source: OutOfRange },
    #[error("{topic}: {source}")]
    Setup { topic: String, source: SetupError },
    #[error("{topic}: the payload is not a valid message (JSON of an older log): {source}")]
    Json { topic: String, source: serde_json::Error },
    #[error("{topic}: {source}")]
    Slot { topic: String, source: SlotLogError },
    #[error("{0}: the payload names another robot than its channel")]
    WrongRobot(String),
    #[error("{0}: not a team message (a league-monitor datagram)")]
    NotTeamMessage(String),
    #[error("{0}: not a league-monitor datagram")]
    NotMonitor(String),
    #[error("{0}: not a camera image channel")]
    NotImage(String),
}

fn camera_name(camera: CameraId) -> &'static str {
    match camera {
        CameraId::Top => "top",
        CameraId::Bottom => "bottom",
    }
}

/// A logged camera image: the file's bytes (PNG or JPEG) and when it was grabbed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LoggedImage {
    pub robot: RobotId,
    pub camera: CameraId,
    /// `png` or `jpeg`.
    pub format: String,
    pub data: Vec<u8>,
    /// The robot's capture stamp, ns since the UNIX epoch.
    pub capture_time_ns: u64,
}

/// One logged message: its channel, times and protobuf payload.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogRecord {
    pub topic: Topic,
    /// Station wall clock when received or sent, ns since the UNIX epoch.
    pub log_time_ns: u64,
    /// The sender's wall clock stamp, ns since the UNIX epoch.
    pub publish_time_ns: u64,
    /// The message as protobuf (see [`crate::log::proto`]); JSON in logs of
    /// older versions.
    pub payload: Vec<u8>,
}

impl LogRecord {
    /// The record of a team message received or sent at `log_time_ns`.
    pub fn new(message: &TeamMessage, log_time_ns: u64, publish_time_ns: u64) -> LogRecord {
        let payload = match message {
            TeamMessage::Shared(s) => SharedStatePb::from(s).encode_to_vec(),
            TeamMessage::Detail(d) => WorldModelDetailPb::from(d).encode_to_vec(),
            TeamMessage::Referee(r) => RefereeRelayPb::from(r).encode_to_vec(),
            TeamMessage::Coach(c) => CoachMessagePb::from(c).encode_to_vec(),
            TeamMessage::Setup(s) => RobotSetupPb::from(s).encode_to_vec(),
            TeamMessage::HumanoidTelemetry(t) => HumanoidTelemetryPb::from(t).encode_to_vec(),
            TeamMessage::Joints(j) => JointsRequestPb::from(j).encode_to_vec(),
            TeamMessage::SlotPlay(p) => SlotPlayRequestPb::from(p).encode_to_vec(),
            TeamMessage::Cursor(c) => CursorRequestPb::from(c).encode_to_vec(),
            TeamMessage::MslTelemetry(t) => MslTelemetryPb::from(t).encode_to_vec(),
            TeamMessage::CameraRequest(r) => CameraRequestPb::from(r).encode_to_vec(),
        };
        LogRecord { topic: Topic::of(message), log_time_ns, publish_time_ns, payload }
    }

    /// The record of a datagram the league monitor received at `log_time_ns`.
    pub fn monitor(channel: MonitorChannel, bytes: &[u8], log_time_ns: u64) -> LogRecord {
        let payload = MonitorDatagramPb::new(channel, bytes).encode_to_vec();
        LogRecord { topic: Topic::Monitor, log_time_ns, publish_time_ns: log_time_ns, payload }
    }

    /// A league-monitor datagram back: its channel and bytes.
    pub fn decode_monitor(&self) -> Result<(MonitorChannel, Vec<u8>), LogMessageError> {
        let topic = || self.topic.name();
        if self.topic != Topic::Monitor {
            return Err(LogMessageError::NotMonitor(topic()));
        }
        let pb = MonitorDatagramPb::decode(&self.payload[..])
            .map_err(|source| LogMessageError::Protobuf { topic: topic(), source })?;
        let channel = pb.channel().map_err(|source| LogMessageError::Value { topic: topic(), source })?;
        Ok((channel, pb.data))
    }

    /// The record of a camera image file (PNG or JPEG) grabbed at
    /// `capture_time_ns` and received at `log_time_ns`; `None` for bytes
    /// that are no image file.
    pub fn image(
        robot: RobotId,
        camera: CameraId,
        file: &[u8],
        capture_time_ns: u64,
        log_time_ns: u64,
    ) -> Option<LogRecord> {
        let topic = Topic::Image(robot, camera);
        let image = crate::log::foxglove::image::compressed_image(&topic.name(), file, capture_time_ns)?;
        Some(LogRecord { topic, log_time_ns, publish_time_ns: capture_time_ns, payload: image.encode_to_vec() })
    }

    /// A camera image back.
    pub fn decode_image(&self) -> Result<LoggedImage, LogMessageError> {
        let Topic::Image(robot, camera) = self.topic else {
            return Err(LogMessageError::NotImage(self.topic.name()));
        };
        let pb = crate::log::foxglove::messages::CompressedImage::decode(&self.payload[..])
            .map_err(|source| LogMessageError::Protobuf { topic: self.topic.name(), source })?;
        let capture_time_ns = pb
            .timestamp
            .map_or(self.publish_time_ns, |t| t.seconds.max(0) as u64 * 1_000_000_000 + t.nanos.max(0) as u64);
        Ok(LoggedImage { robot, camera, format: pb.format, data: pb.data, capture_time_ns })
    }

    /// Whether the payload reads as its channel's message: a team message,
    /// on `/station/monitor` a datagram, on a camera channel an image.
    pub fn is_readable(&self) -> bool {
        match self.topic {
            Topic::Monitor => self.decode_monitor().is_ok(),
            Topic::Image(..) => self.decode_image().is_ok(),
            _ => self.decode().is_ok(),
        }
    }

    /// The payload is the JSON of a log written before protobuf.
    pub fn is_legacy_json(&self) -> bool {
        self.payload.first() == Some(&b'{')
    }

    /// The team message back; an error for a payload that does not fit its channel.
    pub fn decode(&self) -> Result<TeamMessage, LogMessageError> {
        let message = if self.is_legacy_json() { self.decode_json()? } else { self.decode_protobuf()? };
        if Topic::of(&message) != self.topic {
            return Err(LogMessageError::WrongRobot(self.topic.name()));
        }
        Ok(message)
    }

    fn decode_protobuf(&self) -> Result<TeamMessage, LogMessageError> {
        let topic = || self.topic.name();
        let wire = |source| LogMessageError::Protobuf { topic: topic(), source };
        let value = |source| LogMessageError::Value { topic: topic(), source };
        let bytes = &self.payload[..];
        Ok(match self.topic {
            Topic::Shared(_) => {
                TeamMessage::Shared(SharedStatePb::decode(bytes).map_err(wire)?.try_into().map_err(value)?)
            }
            Topic::Detail(_) => {
                TeamMessage::Detail(WorldModelDetailPb::decode(bytes).map_err(wire)?.try_into().map_err(value)?)
            }
            Topic::Referee => {
                TeamMessage::Referee(RefereeRelayPb::decode(bytes).map_err(wire)?.try_into().map_err(value)?)
            }
            Topic::Coach => TeamMessage::Coach(CoachMessagePb::decode(bytes).map_err(wire)?.try_into().map_err(value)?),
            Topic::Setup => TeamMessage::Setup(
                RobotSetupPb::decode(bytes)
                    .map_err(wire)?
                    .try_into()
                    .map_err(|source| LogMessageError::Setup { topic: topic(), source })?,
            ),
            Topic::Humanoid(_) => TeamMessage::HumanoidTelemetry(
                HumanoidTelemetryPb::decode(bytes).map_err(wire)?.try_into().map_err(value)?,
            ),
            Topic::Joints => {
                TeamMessage::Joints(JointsRequestPb::decode(bytes).map_err(wire)?.try_into().map_err(value)?)
            }
            Topic::Slot => TeamMessage::SlotPlay(
                SlotPlayRequestPb::decode(bytes)
                    .map_err(wire)?
                    .try_into()
                    .map_err(|source| LogMessageError::Slot { topic: topic(), source })?,
            ),
            Topic::Cursor => {
                TeamMessage::Cursor(CursorRequestPb::decode(bytes).map_err(wire)?.try_into().map_err(value)?)
            }
            Topic::Telemetry(_) => {
                TeamMessage::MslTelemetry(MslTelemetryPb::decode(bytes).map_err(wire)?.try_into().map_err(value)?)
            }
            Topic::Camera => {
                TeamMessage::CameraRequest(CameraRequestPb::decode(bytes).map_err(wire)?.try_into().map_err(value)?)
            }
            Topic::Monitor | Topic::Image(..) => return Err(LogMessageError::NotTeamMessage(topic())),
        })
    }

    fn decode_json(&self) -> Result<TeamMessage, LogMessageError> {
        let json = |source| LogMessageError::Json { topic: self.topic.name(), source };
        let p = &self.payload[..];
        Ok(match self.topic {
            Topic::Shared(_) => {
                TeamMessage::Shared(serde_json::from_slice::<FromLogged<SharedState>>(p).map_err(json)?.0)
            }
            Topic::Detail(_) => {
                TeamMessage::Detail(serde_json::from_slice::<FromLogged<WorldModelDetail>>(p).map_err(json)?.0)
            }
            Topic::Referee => TeamMessage::Referee(serde_json::from_slice::<RefereeRelay>(p).map_err(json)?),
            Topic::Coach => TeamMessage::Coach(serde_json::from_slice::<FromLogged<CoachMessage>>(p).map_err(json)?.0),
            Topic::Setup => TeamMessage::Setup(serde_json::from_slice::<RobotSetup>(p).map_err(json)?),
            // Logs before protobuf had no humanoid channels.
            Topic::Humanoid(_) | Topic::Joints | Topic::Slot | Topic::Monitor | Topic::Camera | Topic::Image(..) => {
                return Err(LogMessageError::Json { topic: self.topic.name(), source: no_legacy() });
            }
            Topic::Cursor => TeamMessage::Cursor(serde_json::from_slice::<CursorRequest>(p).map_err(json)?),
            Topic::Telemetry(_) => TeamMessage::MslTelemetry(serde_json::from_slice::<MslTelemetry>(p).map_err(json)?),
        })
    }

    /// This record in the current encoding: a JSON one of an older log
    /// decoded and written as protobuf, a protobuf one as it is.
    pub fn to_current(&self) -> Result<LogRecord, LogMessageError> {
        if !self.is_legacy_json() {
            return Ok(self.clone());
        }
        Ok(LogRecord::new(&self.decode()?, self.log_time_ns, self.publish_time_ns))
    }
}

/// The error of a JSON payload on a channel that only ever held protobuf.
fn no_legacy() -> serde_json::Error {
    serde::de::Error::custom("this channel was never written as JSON")
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::codec::tests::{sample_detail, sample_shared_state};
    use crate::log::json::legacy_payload;
    use crate::log::schema::{MESSAGES, walk};
    use std::collections::BTreeSet;
    use touchline_agent::frames::{Point2, Point3};

    pub(crate) fn samples() -> Vec<TeamMessage> {
        let mut detail = sample_detail();
        detail.crossing = Some(touchline_agent::frames::Point2::new(-9.0, 0.25));
        let relay = RefereeRelay {
            robot: 2,
            signal: touchline_agent::messages::RefereeSignal {
                kicker: Some(touchline_agent::worldstate::TeamColour::Magenta),
                score_cyan: 2,
                ..Default::default()
            },
        };
        let coach = CoachMessage {
            assignments: vec![touchline_agent::play::coach::CoverAssignment {
                robot: 3,
                track: 104,
                opponent: touchline_agent::frames::Point2::new(1.5, -2.0),
                cover_at: touchline_agent::frames::Point2::new(0.5, -1.0),
            }],
        };
        // The flags and values the first sample leaves at their defaults.
        let mut other = sample_shared_state();
        other.robot.flags = touchline_agent::worldstate::RobotFlags {
            role_forced: true,
            fallen: true,
            heading_mismatch: true,
            ..Default::default()
        };
        other.ball.engaged = true;
        let called = RefereeRelay {
            robot: 5,
            signal: touchline_agent::messages::RefereeSignal {
                phase: touchline_agent::messages::RefereePhase::Prepare,
                set_piece: touchline_agent::messages::SetPiece::CornerKick,
                kicker: Some(touchline_agent::worldstate::TeamColour::Cyan),
                score_cyan: 0,
                score_magenta: 3,
                penalized: true,
            },
        };
        let (joints, play, telemetry) = crate::codec::humanoid_samples();
        let mut limp = telemetry.clone();
        limp.slot = None;
        limp.mode = touchline_agent::humanoid::humanoid_remote::RemoteMode::Puppeteer;
        vec![
            TeamMessage::Shared(sample_shared_state()),
            TeamMessage::Shared(other),
            TeamMessage::Referee(called),
            TeamMessage::Detail(detail),
            TeamMessage::Detail(sample_detail()),
            TeamMessage::Referee(relay),
            TeamMessage::Referee(RefereeRelay::default()),
            TeamMessage::Coach(coach),
            TeamMessage::Setup(RobotSetup {
                robot: 2,
                sequence: 7,
                team: touchline_agent::worldstate::TeamColour::Magenta,
                goal: touchline_agent::worldstate::GoalColour::Blue,
                running: true,
                forced_role: Some(touchline_agent::worldstate::Role::Goalie),
                formation: Some(touchline_agent::play::formation::FormationName::new("defensive 3-back").unwrap()),
            }),
            TeamMessage::Setup(RobotSetup {
                robot: 0,
                sequence: 0,
                team: touchline_agent::worldstate::TeamColour::Cyan,
                goal: touchline_agent::worldstate::GoalColour::Yellow,
                running: false,
                forced_role: None,
                formation: None,
            }),
            TeamMessage::HumanoidTelemetry(telemetry),
            TeamMessage::HumanoidTelemetry(limp),
            TeamMessage::Joints(joints),
            TeamMessage::SlotPlay(play),
            TeamMessage::Cursor(CursorRequest {
                robot: 3,
                command: touchline_agent::remote::cursor::CursorCommand {
                    motion: touchline_agent::remote::cursor::CursorMotion::Wheels { vx: 0.5, vy: -0.25, omega: 1.5 },
                    strike: Some(touchline_agent::remote::cursor::Strike::Pass { power: 0.6 }),
                    slot: None,
                    request: 4,
                },
                grabber: touchline_agent::remote::grabber::GrabberMode::Hold,
                calibrate: Some(touchline_agent::remote::grabber::GrabberCalibration::High),
            }),
            TeamMessage::Cursor(CursorRequest {
                robot: 4,
                command: touchline_agent::remote::cursor::CursorCommand {
                    motion: touchline_agent::remote::cursor::CursorMotion::Walk {
                        x: 0.5,
                        y: -0.2,
                        theta: 0.1,
                        step_hz: 2.0,
                    },
                    strike: Some(touchline_agent::remote::cursor::Strike::Kick { power: 1.0 }),
                    slot: Some("kick_left".into()),
                    request: 0,
                },
                grabber: touchline_agent::remote::grabber::GrabberMode::Off,
                calibrate: None,
            }),
            TeamMessage::MslTelemetry(crate::codec::tests::sample_telemetry()),
            TeamMessage::CameraRequest(crate::codec::CameraRequest {
                robot: 2,
                camera: touchline_agent::humanoid::body_model::CameraId::Bottom,
                request: 17,
                reply_port: 40_123,
            }),
        ]
    }

    #[test]
    fn every_kind_round_trips() {
        for m in samples() {
            let r = LogRecord::new(&m, 5, 4);
            let back = r.decode().unwrap();
            // Read back at the log's precision and written again: the same bytes.
            assert_eq!(LogRecord::new(&back, 5, 4), r, "{}", r.topic.name());
            assert!(!r.is_legacy_json());
        }
    }

    /// The encoding of every kind fits the schema table, and the samples
    /// write every field of the table: the descriptor each file embeds
    /// (and assets/log/touchline.proto) describes exactly these bytes.
    #[test]
    fn every_field_written_is_in_the_schema_and_every_schema_field_is_written() {
        let mut seen = BTreeSet::new();
        for r in samples().iter().map(|m| LogRecord::new(m, 5, 4)).chain(monitor_samples()) {
            walk(r.topic.schema().message(), &r.payload, &mut seen).unwrap_or_else(|e| panic!("{e}"));
        }
        let all: BTreeSet<String> =
            MESSAGES.iter().flat_map(|m| m.fields.iter().map(move |f| format!("{}.{}", m.name, f.name))).collect();
        let unwritten: Vec<_> = all.difference(&seen).collect();
        assert!(unwritten.is_empty(), "no sample writes {unwritten:?}");
        // Every channel's schema names a message of the table.
        for t in [
            Topic::Shared(1),
            Topic::Detail(1),
            Topic::Referee,
            Topic::Coach,
            Topic::Setup,
            Topic::Cursor,
            Topic::Telemetry(2),
            Topic::Humanoid(1),
            Topic::Joints,
            Topic::Slot,
            Topic::Camera,
            Topic::Monitor,
        ] {
            assert!(crate::log::schema::message_def(t.schema().message()).is_some());
            assert!(t.schema().name.starts_with("touchline.log."));
        }
    }

    #[test]
    fn vision_points_keep_a_centimetre_and_the_rest_a_millimetre() {
        let mut d = sample_detail();
        let p = Point2::new(f64::from(1.234_567_f32), f64::from(-0.004_9_f32));
        d.line_points = vec![p];
        d.ball_measurements = vec![p];
        d.obstacles[0].left = Point2::new(p.x, p.y);
        d.crossing = Some(Point2::new(p.x, p.y));
        d.trajectory = vec![Point3::new(p.x, p.y, p.x)];
        d.agent_time = 12.345_678_9;
        let TeamMessage::Detail(back) = LogRecord::new(&TeamMessage::Detail(d), 1, 1).decode().unwrap() else {
            panic!("not a detail")
        };
        assert_eq!(back.line_points, vec![Point2::new(1.23, 0.0)]);
        assert_eq!(back.ball_measurements, vec![Point2::new(1.23, 0.0)]);
        assert_eq!(back.obstacles[0].left, Point2::new(1.23, 0.0));
        assert_eq!(back.crossing, Some(Point2::new(1.235, -0.005)));
        assert_eq!(back.trajectory, vec![Point3::new(1.235, -0.005, 1.235)]);
        assert_eq!(back.agent_time, 12.345_679);
        let mut s = sample_shared_state();
        s.robot.pose.heading = f64::from(-2.345_678_9_f32);
        s.robot.battery = 0.123_456;
        s.robot.velocity.angular = 0.000_4;
        s.ball.velocity.x = -2.000_6;
        let TeamMessage::Shared(back) = LogRecord::new(&TeamMessage::Shared(s.clone()), 1, 1).decode().unwrap() else {
            panic!("not a share")
        };
        assert_eq!(back.robot.pose.heading, -2.346);
        assert_eq!(back.robot.battery, 0.123);
        assert_eq!(back.robot.velocity.angular, 0.0);
        assert_eq!(back.ball.velocity.x, -2.001);
        assert_eq!(back.robot.pose.position, s.robot.pose.position);
        assert_eq!(back.agent_time, s.agent_time);
    }

    /// Every number within half its coarsest unit (1 cm), everything else
    /// exactly, walking the plain serde form of the agent types.
    fn close(a: &serde_json::Value, b: &serde_json::Value, path: &str) -> Result<(), String> {
        use serde_json::Value;
        match (a, b) {
            (Value::Number(x), Value::Number(y)) => {
                let (x, y) = (x.as_f64().unwrap_or(f64::NAN), y.as_f64().unwrap_or(f64::NAN));
                if (x - y).abs() <= 0.005 + 1e-9 { Ok(()) } else { Err(format!("{path}: {x} vs {y}")) }
            }
            (Value::Array(x), Value::Array(y)) if x.len() == y.len() => {
                x.iter().zip(y).enumerate().try_for_each(|(i, (x, y))| close(x, y, &format!("{path}[{i}]")))
            }
            (Value::Object(x), Value::Object(y)) if x.len() == y.len() => {
                x.iter().try_for_each(|(k, v)| close(v, y.get(k).unwrap_or(&Value::Null), &format!("{path}.{k}")))
            }
            _ if a == b => Ok(()),
            _ => Err(format!("{path}: {a} vs {b}")),
        }
    }

    /// The plain serde form of a message, every field by name.
    fn plain(m: &TeamMessage) -> serde_json::Value {
        match m {
            TeamMessage::Shared(s) => serde_json::to_value(s),
            TeamMessage::Detail(d) => serde_json::to_value(d),
            TeamMessage::Referee(r) => serde_json::to_value(r),
            TeamMessage::Coach(c) => serde_json::to_value(c),
            TeamMessage::Setup(s) => serde_json::to_value(s),
            TeamMessage::HumanoidTelemetry(t) => serde_json::to_value(t),
            TeamMessage::Joints(j) => serde_json::to_value(j),
            TeamMessage::SlotPlay(p) => serde_json::to_value(p),
            TeamMessage::Cursor(c) => serde_json::to_value(c),
            TeamMessage::MslTelemetry(t) => serde_json::to_value(t),
            TeamMessage::CameraRequest(r) => serde_json::to_value(r),
        }
        .unwrap()
    }

    #[test]
    fn every_field_a_replay_needs_survives() {
        for m in samples() {
            let back = LogRecord::new(&m, 1, 1).decode().unwrap();
            close(&plain(&m), &plain(&back), "$").unwrap();
        }
        // The check itself tells a changed field.
        let mut s = sample_shared_state();
        let a = serde_json::to_value(&s).unwrap();
        s.robot.flags.fallen = !s.robot.flags.fallen;
        s.ball.position.x += 0.01;
        assert!(close(&a, &serde_json::to_value(&s).unwrap(), "$").is_err());
    }

    #[test]
    fn the_json_of_older_logs_still_reads_and_is_rewritten_as_protobuf() {
        // Only the channels older logs had.
        let old_kinds = samples().into_iter().filter(|m| {
            !matches!(
                m,
                TeamMessage::HumanoidTelemetry(_)
                    | TeamMessage::Joints(_)
                    | TeamMessage::SlotPlay(_)
                    | TeamMessage::CameraRequest(_)
            )
        });
        for m in old_kinds {
            let payload = legacy_payload(&m);
            let old = LogRecord { topic: Topic::of(&m), log_time_ns: 9, publish_time_ns: 8, payload };
            assert!(old.is_legacy_json());
            close(&plain(&old.decode().unwrap()), &plain(&m), "$").unwrap();
            assert_eq!(old.to_current().unwrap(), LogRecord::new(&m, 9, 8));
        }
        let torn = LogRecord { payload: b"{\"robot\":".to_vec(), ..LogRecord::new(&samples()[0], 1, 1) };
        assert!(matches!(torn.decode(), Err(LogMessageError::Json { .. })));
        assert!(torn.to_current().is_err());
        let play = samples().into_iter().find(|m| matches!(m, TeamMessage::SlotPlay(_))).unwrap();
        let humanoid = LogRecord::new(&play, 1, 1);
        let json = LogRecord { payload: b"{}".to_vec(), ..humanoid };
        assert!(matches!(json.decode(), Err(LogMessageError::Json { .. })));
    }

    #[test]
    fn topics_name_and_parse_each_other() {
        for t in [
            Topic::Shared(1),
            Topic::Detail(12),
            Topic::Telemetry(3),
            Topic::Referee,
            Topic::Coach,
            Topic::Setup,
            Topic::Humanoid(3),
            Topic::Joints,
            Topic::Slot,
            Topic::Cursor,
            Topic::Monitor,
        ] {
            assert_eq!(Topic::parse(&t.name()), Some(t));
        }
        for bad in ["/robot/01/shared", "/robot/1/other", "/robot/300/shared", "/robot/1", "", "/station/x"] {
            assert_eq!(Topic::parse(bad), None, "{bad}");
        }
    }

    #[test]
    fn a_payload_that_does_not_fit_its_channel_is_an_error() {
        let shared = LogRecord::new(&TeamMessage::Shared(sample_shared_state()), 1, 1);
        let wrong_robot = LogRecord { topic: Topic::Shared(shared_id() + 1), ..shared.clone() };
        assert!(matches!(wrong_robot.decode(), Err(LogMessageError::WrongRobot(_))));
        // Protobuf does not name the message type: the channel's schema does.
        // A payload cut short is an error, wherever it is cut.
        for cut in 1..shared.payload.len() {
            let torn = LogRecord { payload: shared.payload[..cut].to_vec(), ..shared.clone() };
            if let Ok(TeamMessage::Shared(s)) = torn.decode() {
                // Only a cut between two top-level fields reads, as less.
                assert_ne!(s, sample_shared_state(), "cut at {cut}");
            }
        }
        let torn = LogRecord { payload: shared.payload[..shared.payload.len() - 1].to_vec(), ..shared.clone() };
        assert!(matches!(torn.decode(), Err(LogMessageError::Protobuf { .. })));
        // A value out of its range: role 200.
        let mut pb = SharedStatePb::from(&sample_shared_state());
        pb.robot.as_mut().unwrap().role = 200;
        let bad = LogRecord { payload: pb.encode_to_vec(), ..shared.clone() };
        assert!(matches!(bad.decode(), Err(LogMessageError::Value { .. })), "{:?}", bad.decode());
        let setup = RobotSetupPb { formation: Some(String::new()), ..Default::default() };
        let bad = LogRecord { topic: Topic::Setup, payload: setup.encode_to_vec(), ..shared };
        assert!(matches!(bad.decode(), Err(LogMessageError::Setup { .. })));
    }

    /// One datagram of each monitor channel, a status among them.
    pub(crate) fn monitor_samples() -> Vec<LogRecord> {
        vec![
            LogRecord::monitor(MonitorChannel::Control, b"RGme\x12", 7),
            LogRecord::monitor(MonitorChannel::Status, &[127, 0, 0, 1, b'R', b'G'], 8),
            LogRecord::monitor(MonitorChannel::TeamMessage(12), &[0xAB; 200], 9),
        ]
    }

    #[test]
    fn monitor_datagrams_keep_their_channel_and_bytes_and_are_no_team_message() {
        for r in monitor_samples() {
            let (channel, bytes) = r.decode_monitor().unwrap();
            assert_eq!(LogRecord::monitor(channel, &bytes, r.log_time_ns), r);
            assert!(r.is_readable());
            assert!(matches!(r.decode(), Err(LogMessageError::NotTeamMessage(_))));
        }
        let bad = MonitorDatagramPb { channel: 3, team: 0, data: Vec::new() };
        let r = LogRecord { payload: bad.encode_to_vec(), ..monitor_samples()[0].clone() };
        assert!(matches!(r.decode_monitor(), Err(LogMessageError::Value { .. })) && !r.is_readable());
        let big_team = MonitorDatagramPb { channel: 2, team: 256, data: Vec::new() };
        let r = LogRecord { payload: big_team.encode_to_vec(), ..r };
        assert!(r.decode_monitor().is_err());
        assert!(LogRecord::new(&samples()[0], 1, 1).decode_monitor().is_err());
    }

    #[test]
    fn camera_images_are_foxglove_compressed_images_on_their_robot_s_channel() {
        let png = [b"\x89PNG\r\n\x1a\n".as_slice(), &[1, 2, 3]].concat();
        let r = LogRecord::image(3, CameraId::Bottom, &png, 1_500_000_000, 2_000_000_000).unwrap();
        assert_eq!(r.topic.name(), "/robot/3/camera/bottom");
        assert_eq!(Topic::parse("/robot/3/camera/bottom"), Some(r.topic));
        assert_eq!(Topic::parse("/robot/3/camera/side"), None);
        assert_eq!(r.topic.schema().name, "foxglove.CompressedImage");
        assert_eq!(r.topic.robot(), Some(3));
        let back = r.decode_image().unwrap();
        assert_eq!(
            (back.format.as_str(), back.data.as_slice(), back.capture_time_ns),
            ("png", png.as_slice(), 1_500_000_000)
        );
        assert!(r.is_readable());
        assert!(matches!(r.decode(), Err(LogMessageError::NotTeamMessage(_))));
        assert!(LogRecord::image(3, CameraId::Top, b"not an image", 0, 0).is_none());
        assert!(matches!(monitor_samples()[0].decode_image(), Err(LogMessageError::NotImage(_))));
        // The schema is Foxglove's own descriptor set, not Touchline's.
        let set = prost_types::FileDescriptorSet::decode(r.topic.schema().data()).unwrap();
        assert!(set.file.iter().any(|f| f.message_type.iter().any(|m| m.name() == "CompressedImage")));
    }

    fn shared_id() -> RobotId {
        sample_shared_state().robot.id
    }
}
