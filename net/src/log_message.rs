//! What a Touchline match log holds (thesis §6.1.1; DESIGN.md "Files and
//! formats" → Logs): every team message the station receives or sends, as
//! JSON with a JSON Schema per channel, so that any MCAP reader can decode it
//! (docs/LOG_FORMAT.md).
//!
//! Channels: `/robot/<N>/shared`, `/robot/<N>/detail`, `/station/referee`,
//! `/station/coach` and `/station/setup`. Log time is the station's wall clock, ns since the
//! UNIX epoch; publish time is the sender's stamp; the agent's own time stays
//! inside the payload.

use crate::codec::{CoachMessage, RefereeRelay, RobotSetup};
use crate::log_json::{AsLogged, FromLogged};
use crate::team::TeamMessage;
use serde::Serialize;
use std::io;
use touchline_agent::detail::WorldModelDetail;
use touchline_agent::worldstate::{RobotId, SharedState};

/// The MCAP schema encoding of every channel.
pub const SCHEMA_ENCODING: &str = "jsonschema";
/// The MCAP message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "json";
/// The MCAP profile Touchline writes.
pub const PROFILE: &str = "touchline";

/// One channel's schema: its MCAP name and its JSON Schema text.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LogSchema {
    pub name: &'static str,
    pub text: &'static str,
}

pub const SHARED_SCHEMA: LogSchema =
    LogSchema { name: "touchline.SharedState", text: include_str!("../../assets/log/shared_state.schema.json") };
pub const DETAIL_SCHEMA: LogSchema = LogSchema {
    name: "touchline.WorldModelDetail",
    text: include_str!("../../assets/log/world_model_detail.schema.json"),
};
pub const REFEREE_SCHEMA: LogSchema =
    LogSchema { name: "touchline.RefereeRelay", text: include_str!("../../assets/log/referee_relay.schema.json") };
pub const COACH_SCHEMA: LogSchema =
    LogSchema { name: "touchline.CoachMessage", text: include_str!("../../assets/log/coach_message.schema.json") };
pub const SETUP_SCHEMA: LogSchema =
    LogSchema { name: "touchline.RobotSetup", text: include_str!("../../assets/log/robot_setup.schema.json") };

/// A log channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum Topic {
    /// A robot's shared state, as received.
    Shared(RobotId),
    /// A robot's world-model detail, as received.
    Detail(RobotId),
    /// A referee call the station relayed (to the robot named inside).
    Referee,
    /// The coach's cover duties the station sent.
    Coach,
    /// Team control the station sent (to the robot named inside).
    Setup,
}

impl Topic {
    pub fn name(self) -> String {
        match self {
            Topic::Shared(n) => format!("/robot/{n}/shared"),
            Topic::Detail(n) => format!("/robot/{n}/detail"),
            Topic::Referee => "/station/referee".into(),
            Topic::Coach => "/station/coach".into(),
            Topic::Setup => "/station/setup".into(),
        }
    }

    /// The topic of a channel name; `None` for a channel Touchline does not write.
    pub fn parse(name: &str) -> Option<Topic> {
        match name {
            "/station/referee" => return Some(Topic::Referee),
            "/station/coach" => return Some(Topic::Coach),
            "/station/setup" => return Some(Topic::Setup),
            _ => {}
        }
        let rest = name.strip_prefix("/robot/")?;
        let (n, kind) = rest.split_once('/')?;
        // Only the canonical spelling, so that name() and parse() agree.
        let id: RobotId = n.parse().ok().filter(|id: &RobotId| id.to_string() == n)?;
        match kind {
            "shared" => Some(Topic::Shared(id)),
            "detail" => Some(Topic::Detail(id)),
            _ => None,
        }
    }

    pub fn schema(self) -> LogSchema {
        match self {
            Topic::Shared(_) => SHARED_SCHEMA,
            Topic::Detail(_) => DETAIL_SCHEMA,
            Topic::Referee => REFEREE_SCHEMA,
            Topic::Coach => COACH_SCHEMA,
            Topic::Setup => SETUP_SCHEMA,
        }
    }

    /// The robot whose channel this is.
    pub fn robot(self) -> Option<RobotId> {
        match self {
            Topic::Shared(n) | Topic::Detail(n) => Some(n),
            Topic::Referee | Topic::Coach | Topic::Setup => None,
        }
    }

    pub fn of(message: &TeamMessage) -> Topic {
        match message {
            TeamMessage::Shared(s) => Topic::Shared(s.robot.id),
            TeamMessage::Detail(d) => Topic::Detail(d.robot),
            TeamMessage::Referee(_) => Topic::Referee,
            TeamMessage::Coach(_) => Topic::Coach,
            TeamMessage::Setup(_) => Topic::Setup,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum LogMessageError {
    #[error("{topic}: the payload is not a valid message: {source}")]
    Json { topic: String, source: serde_json::Error },
    #[error("{0}: the payload names another robot than its channel")]
    WrongRobot(String),
}

/// One logged message: its channel, times and JSON payload.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogRecord {
    pub topic: Topic,
    /// Station wall clock when received or sent, ns since the UNIX epoch.
    pub log_time_ns: u64,
    /// The sender's wall clock stamp, ns since the UNIX epoch.
    pub publish_time_ns: u64,
    /// The message as JSON (see [`to_json`] and [`crate::log_json`]).
    pub payload: Vec<u8>,
}

impl LogRecord {
    /// The record of a team message received or sent at `log_time_ns`.
    pub fn new(message: &TeamMessage, log_time_ns: u64, publish_time_ns: u64) -> LogRecord {
        let payload = match message {
            TeamMessage::Shared(s) => to_json(&AsLogged(s)),
            TeamMessage::Detail(d) => to_json(&AsLogged(d)),
            TeamMessage::Referee(r) => to_json(r),
            TeamMessage::Coach(c) => to_json(&AsLogged(c)),
            TeamMessage::Setup(s) => to_json(s),
        };
        LogRecord { topic: Topic::of(message), log_time_ns, publish_time_ns, payload }
    }

    /// The team message back; an error for a payload that does not fit its channel.
    pub fn decode(&self) -> Result<TeamMessage, LogMessageError> {
        let json = |source| LogMessageError::Json { topic: self.topic.name(), source };
        let message = match self.topic {
            Topic::Shared(_) => {
                TeamMessage::Shared(serde_json::from_slice::<FromLogged<SharedState>>(&self.payload).map_err(json)?.0)
            }
            Topic::Detail(_) => TeamMessage::Detail(
                serde_json::from_slice::<FromLogged<WorldModelDetail>>(&self.payload).map_err(json)?.0,
            ),
            Topic::Referee => {
                TeamMessage::Referee(serde_json::from_slice::<RefereeRelay>(&self.payload).map_err(json)?)
            }
            Topic::Coach => {
                TeamMessage::Coach(serde_json::from_slice::<FromLogged<CoachMessage>>(&self.payload).map_err(json)?.0)
            }
            Topic::Setup => TeamMessage::Setup(serde_json::from_slice::<RobotSetup>(&self.payload).map_err(json)?),
        };
        if Topic::of(&message) != self.topic {
            return Err(LogMessageError::WrongRobot(self.topic.name()));
        }
        Ok(message)
    }
}

/// Decimals kept of a number that crossed the wire as an `f32` (positions m,
/// velocities m/s, angles rad, battery and quality): 1 mm, below what any of
/// the robots' sensors resolve; the noise digits below it would otherwise
/// make up most of the log (docs/LOG_FORMAT.md).
pub const WIRE_DECIMALS: i32 = 3;

/// JSON of a message. A number that is exactly an `f32` (the codec carries
/// every measured quantity as one) is written with [`WIRE_DECIMALS`]
/// decimals; any other number (times) keeps every digit of its `f64`.
pub fn to_json<T: Serialize>(value: &T) -> Vec<u8> {
    let mut out = Vec::with_capacity(512);
    let mut ser = serde_json::Serializer::with_formatter(&mut out, WireFormatter);
    // Our message types have string keys and no fallible Serialize impls,
    // and writing to a Vec cannot fail.
    if value.serialize(&mut ser).is_err() {
        out.clear();
        out.extend_from_slice(b"null");
    }
    out
}

struct WireFormatter;

/// Beyond this magnitude rounding to decimals would lose the integer part's precision.
const ROUNDABLE: f64 = 1e9;

fn round_wire(value: f64) -> f64 {
    let scale = 10f64.powi(WIRE_DECIMALS);
    if f64::from(value as f32) == value && value.abs() < ROUNDABLE {
        let r = (value * scale).round() / scale;
        // No "-0.0" for a value that rounds to nothing.
        if r == 0.0 { 0.0 } else { r }
    } else {
        value
    }
}

impl serde_json::ser::Formatter for WireFormatter {
    fn write_f64<W: ?Sized + io::Write>(&mut self, writer: &mut W, value: f64) -> io::Result<()> {
        // serde_json only hands finite values to the formatter. Debug prints
        // the shortest round-trip digits, with an exponent where it is shorter.
        write!(writer, "{:?}", round_wire(value))
    }

    fn write_f32<W: ?Sized + io::Write>(&mut self, writer: &mut W, value: f32) -> io::Result<()> {
        write!(writer, "{:?}", round_wire(f64::from(value)))
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::codec::tests::{sample_detail, sample_shared_state};
    use serde_json::Value;

    /// A small JSON Schema checker for the subset the log schemas use, so a
    /// test fails when a type and its schema drift apart.
    pub(crate) fn check_schema(schema: &Value, value: &Value, root: &Value, path: &str) -> Result<(), String> {
        if let Some(r) = schema.get("$ref").and_then(Value::as_str) {
            let name = r.strip_prefix("#/$defs/").ok_or(format!("{path}: unsupported $ref {r}"))?;
            return check_schema(&root["$defs"][name], value, root, path);
        }
        if let Some(options) = schema.get("oneOf").and_then(Value::as_array) {
            let fits = options.iter().filter(|o| check_schema(o, value, root, path).is_ok()).count();
            return if fits == 1 { Ok(()) } else { Err(format!("{path}: {fits} of oneOf fit {value}")) };
        }
        if let Some(options) = schema.get("enum").and_then(Value::as_array) {
            return if options.contains(value) { Ok(()) } else { Err(format!("{path}: {value} not in {options:?}")) };
        }
        let types: Vec<&str> = match &schema["type"] {
            Value::String(t) => vec![t.as_str()],
            Value::Array(ts) => ts.iter().filter_map(Value::as_str).collect(),
            _ => return Err(format!("{path}: schema without a type")),
        };
        let kind = match value {
            Value::Null => "null",
            Value::Bool(_) => "boolean",
            Value::Number(n) if n.is_u64() || n.is_i64() => "integer",
            Value::Number(_) => "number",
            Value::String(_) => "string",
            Value::Array(_) => "array",
            Value::Object(_) => "object",
        };
        if !(types.contains(&kind) || (kind == "integer" && types.contains(&"number"))) {
            return Err(format!("{path}: {kind} where {types:?} expected"));
        }
        if let Some(n) = value.as_f64()
            && (schema.get("minimum").and_then(Value::as_f64).is_some_and(|m| n < m)
                || schema.get("maximum").and_then(Value::as_f64).is_some_and(|m| n > m))
        {
            return Err(format!("{path}: {n} out of range"));
        }
        if let Value::Array(items) = value {
            let n = items.len() as u64;
            if schema.get("minItems").and_then(Value::as_u64).is_some_and(|m| n < m)
                || schema.get("maxItems").and_then(Value::as_u64).is_some_and(|m| n > m)
            {
                return Err(format!("{path}: {n} items"));
            }
            for (i, item) in items.iter().enumerate() {
                check_schema(&schema["items"], item, root, &format!("{path}[{i}]"))?;
            }
        }
        if let Value::Object(fields) = value {
            let props = schema["properties"].as_object().ok_or(format!("{path}: object without properties"))?;
            for req in schema["required"].as_array().into_iter().flatten().filter_map(Value::as_str) {
                if !fields.contains_key(req) {
                    return Err(format!("{path}: missing {req}"));
                }
            }
            for (k, v) in fields {
                let sub = props.get(k).ok_or(format!("{path}: {k} is not in the schema"))?;
                check_schema(sub, v, root, &format!("{path}.{k}"))?;
            }
        }
        Ok(())
    }

    pub(crate) fn conforms(record: &LogRecord) -> Result<(), String> {
        let schema: Value = serde_json::from_str(record.topic.schema().text).map_err(|e| e.to_string())?;
        let value: Value = serde_json::from_slice(&record.payload).map_err(|e| e.to_string())?;
        check_schema(&schema, &value, &schema, "$")
    }

    fn samples() -> Vec<TeamMessage> {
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
            assignments: vec![touchline_agent::coach::CoverAssignment {
                robot: 3,
                track: 104,
                opponent: touchline_agent::frames::Point2::new(1.5, -2.0),
                cover_at: touchline_agent::frames::Point2::new(0.5, -1.0),
            }],
        };
        vec![
            TeamMessage::Shared(sample_shared_state()),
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
                formation: Some(touchline_agent::formation::FormationName::new("defensive 3-back").unwrap()),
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
        ]
    }

    #[test]
    fn every_kind_round_trips_and_fits_its_schema() {
        for m in samples() {
            let r = LogRecord::new(&m, 5, 4);
            conforms(&r).unwrap_or_else(|e| panic!("{}: {e}", r.topic.name()));
            let back = r.decode().unwrap();
            // f32-exact numbers come back at f32 precision: the same JSON.
            assert_eq!(LogRecord::new(&back, 5, 4), r);
        }
    }

    #[test]
    fn wire_values_keep_their_decimals_and_times_every_digit() {
        let v: f64 = f64::from(1.234_567_8_f32);
        assert_eq!(String::from_utf8(to_json(&v)).unwrap(), "1.235");
        assert_eq!(String::from_utf8(to_json(&f64::from(-0.000_1_f32))).unwrap(), "0.0");
        assert_eq!(String::from_utf8(to_json(&0.8_f32)).unwrap(), "0.8");
        // A time keeps every digit of its f64.
        let t = 1_234.000_001_f64;
        assert_eq!(serde_json::from_slice::<f64>(&to_json(&t)).unwrap(), t);
        assert_eq!(String::from_utf8(to_json(&3.0_f64)).unwrap(), "3.0");
        // Within half a decimal of what was received.
        for x in [-8.765_432_f32, 0.000_6, 5.5, 123.456_79] {
            let back: f64 = serde_json::from_slice(&to_json(&f64::from(x))).unwrap();
            assert!((back - f64::from(x)).abs() <= 0.5e-3 + 1e-9, "{x} -> {back}");
        }
    }

    #[test]
    fn topics_name_and_parse_each_other() {
        for t in [Topic::Shared(1), Topic::Detail(12), Topic::Referee, Topic::Coach, Topic::Setup] {
            assert_eq!(Topic::parse(&t.name()), Some(t));
        }
        for bad in ["/robot/01/shared", "/robot/1/other", "/robot/300/shared", "/robot/1", "", "/station/x"] {
            assert_eq!(Topic::parse(bad), None, "{bad}");
        }
    }

    #[test]
    fn a_payload_that_does_not_fit_its_channel_is_an_error() {
        let shared = LogRecord::new(&TeamMessage::Shared(sample_shared_state()), 1, 1);
        let wrong_kind = LogRecord { topic: Topic::Coach, ..shared.clone() };
        assert!(matches!(wrong_kind.decode(), Err(LogMessageError::Json { .. })));
        let wrong_robot = LogRecord { topic: Topic::Shared(shared_id() + 1), ..shared.clone() };
        assert!(matches!(wrong_robot.decode(), Err(LogMessageError::WrongRobot(_))));
        let garbage = LogRecord { payload: b"{\"robot\":".to_vec(), ..shared };
        assert!(garbage.decode().is_err());
    }

    fn shared_id() -> RobotId {
        sample_shared_state().robot.id
    }
}
