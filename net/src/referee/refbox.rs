//! The MSL RefBox protocol (DESIGN.md "MSL RefBox"; thesis §3.1.1 and
//! §3.2.1.5: the referee box talks only to each team's basestation, which
//! relays its signals to the robots): the commands
//! the RefBox sends, the world state the basestation sends back, both as
//! null-terminated JSON over TCP, and the framing that splits the stream.
//!
//! Everything is strict: an unknown command, an unknown field, a missing
//! field or a frame over the size limit is an error value, never a panic.
//! The world state is in the Touchline field frame (centre origin, x towards
//! the opponent goal), in metres, radians, m/s and rad/s.

use serde::{Deserialize, Serialize};
use touchline_agent::worldstate::{BallRecord, ObstacleRecord, SharedState};

/// Why a frame or message was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RefBoxError {
    #[error("frame longer than {max} bytes without a NUL terminator; skipped to the next NUL")]
    FrameTooLong { max: usize },
    #[error("frame is not UTF-8 (valid up to byte {valid_up_to})")]
    NotUtf8 { valid_up_to: usize },
    #[error("invalid JSON message: {0}")]
    Json(String),
    #[error("unknown RefBox command {0:?}")]
    UnknownCommand(String),
    #[error("world state field {0} is not a finite number")]
    NotFinite(&'static str),
}

/// Defines the command enum with the RefBox's spelling of each command.
macro_rules! commands {
    ($($name:ident),+ $(,)?) => {
        /// A RefBox command, named as on the wire.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
        #[allow(non_camel_case_types, clippy::upper_case_acronyms)]
        pub enum Command {
            $($name),+
        }

        impl Command {
            pub const ALL: &'static [Command] = &[$(Command::$name),+];

            pub fn name(self) -> &'static str {
                match self {
                    $(Command::$name => stringify!($name)),+
                }
            }

            pub fn from_name(name: &str) -> Option<Self> {
                match name {
                    $(stringify!($name) => Some(Command::$name),)+
                    _ => None,
                }
            }
        }
    };
}

commands!(
    STOP,
    START,
    WELCOME,
    RESET,
    TESTMODE_ON,
    TESTMODE_OFF,
    YELLOW_CARD,
    RED_CARD,
    DOUBLE_YELLOW,
    FIRST_HALF,
    SECOND_HALF,
    FIRST_HALF_OVERTIME,
    SECOND_HALF_OVERTIME,
    HALF_TIME,
    END_GAME,
    END_PART,
    GAMEOVER,
    PARK,
    GOAL,
    SUBGOAL,
    KICKOFF,
    FREEKICK,
    GOALKICK,
    THROWIN,
    CORNER,
    PENALTY,
    DROP_BALL,
    REPAIR,
    REPAIR_END,
    SUBSTITUTION,
    IS_ALIVE,
);

/// Which team a command is for.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize)]
pub enum TeamTarget {
    /// The wire's empty `targetTeam`: both teams (STOP, START, DROP_BALL...).
    Both,
    /// A team, named by its address as the RefBox knows it (the team's
    /// multicast address in the league; any string here).
    Team(String),
}

impl TeamTarget {
    fn from_wire(s: String) -> Self {
        if s.is_empty() { TeamTarget::Both } else { TeamTarget::Team(s) }
    }

    fn wire(&self) -> &str {
        match self {
            TeamTarget::Both => "",
            TeamTarget::Team(t) => t,
        }
    }

    /// Whether a team known to the RefBox as `team` must obey.
    pub fn includes(&self, team: &str) -> bool {
        match self {
            TeamTarget::Both => true,
            TeamTarget::Team(t) => t == team,
        }
    }
}

/// One RefBox message.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize)]
pub struct RefBoxCommand {
    pub command: Command,
    pub target: TeamTarget,
    /// The robot a card, repair or substitution is for.
    pub robot_id: Option<u8>,
}

impl RefBoxCommand {
    /// A command for both teams.
    pub fn both(command: Command) -> Self {
        Self { command, target: TeamTarget::Both, robot_id: None }
    }

    /// A command for one team.
    pub fn team(command: Command, team: &str) -> Self {
        Self { command, target: TeamTarget::from_wire(team.to_string()), robot_id: None }
    }

    pub fn with_robot(self, robot_id: u8) -> Self {
        Self { robot_id: Some(robot_id), ..self }
    }

    /// Whether the team known to the RefBox as `team` must obey.
    pub fn applies_to(&self, team: &str) -> bool {
        self.target.includes(team)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WireCommandIn {
    command: String,
    #[serde(rename = "targetTeam")]
    target_team: String,
    #[serde(rename = "robotID", default)]
    robot_id: Option<u8>,
}

#[derive(Serialize)]
struct WireCommandOut<'a> {
    command: &'a str,
    #[serde(rename = "targetTeam")]
    target_team: &'a str,
    #[serde(rename = "robotID", skip_serializing_if = "Option::is_none")]
    robot_id: Option<u8>,
}

/// Parses one command frame (the JSON text, without its NUL).
pub fn parse_command(text: &str) -> Result<RefBoxCommand, RefBoxError> {
    let wire: WireCommandIn = serde_json::from_str(text).map_err(|e| RefBoxError::Json(e.to_string()))?;
    let command = Command::from_name(&wire.command).ok_or(RefBoxError::UnknownCommand(wire.command))?;
    Ok(RefBoxCommand { command, target: TeamTarget::from_wire(wire.target_team), robot_id: wire.robot_id })
}

/// Encodes a command as the RefBox sends it, NUL included.
pub fn encode_command(c: &RefBoxCommand) -> Vec<u8> {
    let wire = WireCommandOut { command: c.command.name(), target_team: c.target.wire(), robot_id: c.robot_id };
    // Strings and small integers always serialise.
    let mut out = serde_json::to_vec(&wire).unwrap_or_default();
    out.push(0);
    out
}

/// Splits a byte stream into NUL-terminated frames.
#[derive(Clone, Debug)]
pub struct FrameDecoder {
    buf: Vec<u8>,
    max_frame: usize,
    /// Inside a frame that was already refused as too long.
    skipping: bool,
}

impl FrameDecoder {
    /// Frames longer than `max_frame` bytes are refused.
    pub fn new(max_frame: usize) -> Self {
        Self { buf: Vec::new(), max_frame, skipping: false }
    }

    /// Forgets a partial frame, e.g. after a reconnection.
    pub fn reset(&mut self) {
        self.buf.clear();
        self.skipping = false;
    }

    /// Bytes held of an unfinished frame.
    pub fn buffered(&self) -> usize {
        self.buf.len()
    }

    /// Takes the next bytes of the stream and returns each frame they
    /// complete, in order. A frame that grows past the limit is one error,
    /// and decoding resumes after its NUL; frames of only whitespace (e.g.
    /// keep-alive NULs) are skipped.
    pub fn feed(&mut self, mut bytes: &[u8]) -> Vec<Result<String, RefBoxError>> {
        let mut out = Vec::new();
        loop {
            let end = bytes.iter().position(|&b| b == 0);
            let part = &bytes[..end.unwrap_or(bytes.len())];
            if !self.skipping {
                if self.buf.len() + part.len() > self.max_frame {
                    out.push(Err(RefBoxError::FrameTooLong { max: self.max_frame }));
                    self.buf.clear();
                    self.skipping = true;
                } else {
                    self.buf.extend_from_slice(part);
                }
            }
            let Some(end) = end else { return out };
            if !std::mem::replace(&mut self.skipping, false) {
                let frame = std::mem::take(&mut self.buf);
                if !frame.iter().all(u8::is_ascii_whitespace) {
                    out.push(
                        String::from_utf8(frame)
                            .map_err(|e| RefBoxError::NotUtf8 { valid_up_to: e.utf8_error().valid_up_to() }),
                    );
                }
            }
            bytes = &bytes[end + 1..];
        }
    }
}

/// The `"type"` of a world state message.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MessageType {
    #[serde(rename = "worldstate")]
    WorldState,
}

/// One robot in the world state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct RobotState {
    pub id: u8,
    /// x m, y m, heading rad.
    pub pose: [f64; 3],
    /// Where it is going, like `pose`.
    pub target_pose: [f64; 3],
    /// vx m/s, vy m/s, ω rad/s.
    pub velocity: [f64; 3],
    pub intention: String,
    /// Charge, percent (0..100), as the RefBox's world-state schema defines it.
    pub battery_level: f64,
    /// Holds the ball; the schema's number 0 or 1 on the wire.
    #[serde(with = "zero_or_one")]
    pub ball_engaged: bool,
}

/// A flag the RefBox's schema writes as the number 0 or 1.
mod zero_or_one {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &bool, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u8(u8::from(*v))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<bool, D::Error> {
        match u8::deserialize(d)? {
            0 => Ok(false),
            1 => Ok(true),
            n => Err(serde::de::Error::custom(format!("ballEngaged {n} is not 0 or 1"))),
        }
    }
}

/// Percent per unit of charge: the agents keep it as 0..1.
const PERCENT: f64 = 100.0;

/// One ball.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct BallState {
    /// x, y, z m.
    pub position: [f64; 3],
    /// m/s.
    pub velocity: [f64; 3],
    /// 0..1.
    pub confidence: f64,
}

/// One obstacle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct ObstacleState {
    /// x, y m.
    pub position: [f64; 2],
    /// m/s.
    pub velocity: [f64; 2],
    /// m.
    pub radius: f64,
    /// 0..1.
    pub confidence: f64,
}

/// What the basestation tells the RefBox, 10 times a second or more.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
pub struct WorldState {
    #[serde(rename = "type")]
    pub kind: MessageType,
    pub team_name: String,
    pub intention: String,
    /// Age of the information, ms.
    pub age_ms: u64,
    pub robots: Vec<RobotState>,
    pub balls: Vec<BallState>,
    pub obstacles: Vec<ObstacleState>,
}

impl RobotState {
    /// A robot as it shared itself; it does not share a target, so its
    /// target is where it is, and its intention is its behaviour.
    pub fn from_shared(s: &SharedState) -> Self {
        let r = &s.robot;
        let pose = [r.pose.position.x, r.pose.position.y, r.pose.heading];
        Self {
            id: r.id,
            pose,
            target_pose: pose,
            velocity: [r.velocity.linear.x, r.velocity.linear.y, r.velocity.angular],
            intention: r.behaviour.name().to_string(),
            battery_level: f64::from(r.battery) * PERCENT,
            ball_engaged: s.ball.engaged,
        }
    }
}

impl BallState {
    /// A ball on the ground, as a robot believes it is.
    pub fn from_record(b: &BallRecord, confidence: f64) -> Self {
        Self { position: [b.position.x, b.position.y, 0.0], velocity: [b.velocity.x, b.velocity.y, 0.0], confidence }
    }
}

impl ObstacleState {
    /// An obstacle; the shared records carry no velocity.
    pub fn from_record(o: &ObstacleRecord, confidence: f64) -> Self {
        Self { position: [o.position.x, o.position.y], velocity: [0.0; 2], radius: o.radius, confidence }
    }
}

impl WorldState {
    pub fn new(team_name: &str, intention: &str, age_ms: u64) -> Self {
        Self {
            kind: MessageType::WorldState,
            team_name: team_name.to_string(),
            intention: intention.to_string(),
            age_ms,
            robots: Vec::new(),
            balls: Vec::new(),
            obstacles: Vec::new(),
        }
    }

    /// Refuses NaN and infinities, which JSON cannot carry.
    pub fn check_finite(&self) -> Result<(), RefBoxError> {
        fn all<'a>(field: &'static str, v: impl IntoIterator<Item = &'a f64>) -> Result<(), RefBoxError> {
            if v.into_iter().all(|x| x.is_finite()) { Ok(()) } else { Err(RefBoxError::NotFinite(field)) }
        }
        for r in &self.robots {
            all("robots.pose", &r.pose)?;
            all("robots.targetPose", &r.target_pose)?;
            all("robots.velocity", &r.velocity)?;
            all("robots.batteryLevel", [&r.battery_level])?;
        }
        for b in &self.balls {
            all("balls", b.position.iter().chain(&b.velocity).chain([&b.confidence]))?;
        }
        for o in &self.obstacles {
            all("obstacles", o.position.iter().chain(&o.velocity).chain([&o.radius, &o.confidence]))?;
        }
        Ok(())
    }
}

/// Encodes a world state, NUL included.
pub fn encode_worldstate(w: &WorldState) -> Result<Vec<u8>, RefBoxError> {
    w.check_finite()?;
    let mut out = serde_json::to_vec(w).map_err(|e| RefBoxError::Json(e.to_string()))?;
    out.push(0);
    Ok(out)
}

/// Parses one world state frame (the JSON text, without its NUL).
pub fn parse_worldstate(text: &str) -> Result<WorldState, RefBoxError> {
    let w: WorldState = serde_json::from_str(text).map_err(|e| RefBoxError::Json(e.to_string()))?;
    w.check_finite()?;
    Ok(w)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use proptest::prelude::*;

    pub(crate) fn sample_worldstate() -> WorldState {
        let mut w = WorldState::new("Touchline", "attack", 40);
        w.robots.push(RobotState {
            id: 2,
            pose: [1.5, -2.0, 0.5],
            target_pose: [3.0, -1.0, 0.0],
            velocity: [0.8, 0.1, -0.2],
            intention: "Dribble".into(),
            battery_level: 75.0,
            ball_engaged: true,
        });
        w.balls.push(BallState { position: [1.8, -2.0, 0.11], velocity: [0.8, 0.1, 0.0], confidence: 0.9 });
        w.obstacles.push(ObstacleState { position: [4.0, 1.0], velocity: [0.0, -0.5], radius: 0.25, confidence: 0.6 });
        w
    }

    #[test]
    fn every_design_command_parses_and_round_trips() {
        assert_eq!(Command::ALL.len(), 31);
        for &c in Command::ALL {
            let text = format!(r#"{{"command": "{}", "targetTeam": ""}}"#, c.name());
            let parsed = parse_command(&text).unwrap();
            assert_eq!(parsed, RefBoxCommand::both(c));
            let bytes = encode_command(&parsed);
            assert_eq!(bytes.last(), Some(&0));
            assert_eq!(parse_command(std::str::from_utf8(&bytes[..bytes.len() - 1]).unwrap()).unwrap(), parsed);
        }
    }

    #[test]
    fn target_team_and_robot_id() {
        let c = parse_command(r#"{"command":"YELLOW_CARD","targetTeam":"224.16.32.201","robotID":3}"#).unwrap();
        assert_eq!(c, RefBoxCommand::team(Command::YELLOW_CARD, "224.16.32.201").with_robot(3));
        assert!(c.applies_to("224.16.32.201"));
        assert!(!c.applies_to("224.16.32.202"));
        let both = parse_command(r#"{"command":"STOP","targetTeam":""}"#).unwrap();
        assert!(both.applies_to("224.16.32.201") && both.applies_to("anyone"));
        assert_eq!(parse_command(r#"{"command":"STOP","targetTeam":"","robotID":null}"#).unwrap().robot_id, None);
        let wire: serde_json::Value =
            serde_json::from_slice(&encode_command(&c)[..encode_command(&c).len() - 1]).unwrap();
        assert_eq!(wire, serde_json::json!({"command": "YELLOW_CARD", "targetTeam": "224.16.32.201", "robotID": 3}));
    }

    #[test]
    fn bad_commands_get_clear_errors() {
        assert_eq!(
            parse_command(r#"{"command":"DANCE","targetTeam":""}"#),
            Err(RefBoxError::UnknownCommand("DANCE".into()))
        );
        let e = |t: &str| parse_command(t).unwrap_err().to_string();
        assert!(e(r#"{"command":"STOP"}"#).contains("targetTeam"));
        assert!(e(r#"{"command":"STOP","targetTeam":"","extra":1}"#).contains("extra"));
        assert!(e(r#"{"command":"STOP","targetTeam":"","robotID":300}"#).contains("invalid JSON"));
        assert!(e(r#"{"command":"STOP","targetTeam":"","robotID":-1}"#).contains("invalid JSON"));
        assert!(e(r#"{"command":7,"targetTeam":""}"#).contains("invalid JSON"));
        assert!(e("[1,2]").contains("invalid JSON"));
        assert!(e("").contains("invalid JSON"));
        // The command name is case-sensitive, as on the wire.
        assert!(matches!(parse_command(r#"{"command":"stop","targetTeam":""}"#), Err(RefBoxError::UnknownCommand(_))));
    }

    #[test]
    fn frames_split_on_nul_across_any_chunking() {
        let mut stream = Vec::new();
        let commands = [Command::WELCOME, Command::KICKOFF, Command::START, Command::STOP];
        for &c in &commands {
            stream.extend(encode_command(&RefBoxCommand::team(c, "team-a")));
        }
        for chunk in [1, 2, 7, 64, stream.len()] {
            let mut d = FrameDecoder::new(1024);
            let frames: Vec<_> = stream.chunks(chunk).flat_map(|c| d.feed(c)).collect();
            let got: Vec<Command> = frames.into_iter().map(|f| parse_command(&f.unwrap()).unwrap().command).collect();
            assert_eq!(got, commands, "chunks of {chunk}");
            assert_eq!(d.buffered(), 0);
        }
    }

    #[test]
    fn an_oversized_frame_is_one_error_then_decoding_resyncs() {
        let mut d = FrameDecoder::new(64);
        let good = encode_command(&RefBoxCommand::both(Command::START));
        let mut out = d.feed(&[b'x'; 50]);
        out.extend(d.feed(&[b'y'; 50]));
        out.extend(d.feed(&[b'z'; 5000]));
        assert_eq!(d.buffered(), 0);
        out.extend(d.feed(b"tail of the huge one\0"));
        out.extend(d.feed(&good));
        assert_eq!(out.len(), 2, "{out:?}");
        assert_eq!(out[0], Err(RefBoxError::FrameTooLong { max: 64 }));
        assert_eq!(parse_command(out[1].as_ref().unwrap()).unwrap().command, Command::START);
        // A frame of exactly the limit passes; one byte more does not.
        let mut d = FrameDecoder::new(4);
        assert_eq!(d.feed(b"abcd\0abcde\0"), vec![Ok("abcd".into()), Err(RefBoxError::FrameTooLong { max: 4 })]);
    }

    #[test]
    fn bad_utf8_and_empty_frames() {
        let mut d = FrameDecoder::new(64);
        let out = d.feed(b"\0\0 \n\0ab\xff\xfe\0{}\0");
        assert_eq!(out, vec![Err(RefBoxError::NotUtf8 { valid_up_to: 2 }), Ok("{}".into())]);
        d.feed(b"partial");
        d.reset();
        assert_eq!(d.feed(b"x\0"), vec![Ok("x".into())]);
    }

    #[test]
    fn worldstate_has_the_refbox_field_names() {
        let bytes = encode_worldstate(&sample_worldstate()).unwrap();
        assert_eq!(bytes.last(), Some(&0));
        let text = std::str::from_utf8(&bytes[..bytes.len() - 1]).unwrap();
        let v: serde_json::Value = serde_json::from_str(text).unwrap();
        assert_eq!(v["type"], "worldstate");
        assert_eq!(v["teamName"], "Touchline");
        assert_eq!(v["ageMs"], 40);
        let r = &v["robots"][0];
        assert_eq!(r["pose"], serde_json::json!([1.5, -2.0, 0.5]));
        assert_eq!(r["targetPose"][0], 3.0);
        assert_eq!((r["batteryLevel"].as_f64(), r["ballEngaged"].as_u64()), (Some(75.0), Some(1)));
        assert_eq!(v["balls"][0]["position"][2], 0.11);
        assert_eq!(v["obstacles"][0]["radius"], 0.25);
        assert_eq!(parse_worldstate(text).unwrap(), sample_worldstate());
    }

    #[test]
    fn bad_worldstates_are_refused() {
        let mut w = sample_worldstate();
        w.robots[0].pose[2] = f64::NAN;
        assert_eq!(encode_worldstate(&w), Err(RefBoxError::NotFinite("robots.pose")));
        let mut w = sample_worldstate();
        w.obstacles[0].radius = f64::INFINITY;
        assert_eq!(encode_worldstate(&w), Err(RefBoxError::NotFinite("obstacles")));
        let good = serde_json::to_string(&sample_worldstate()).unwrap();
        let bad_type = good.replace(r#""type":"worldstate""#, r#""type":"command""#);
        assert!(parse_worldstate(&bad_type).unwrap_err().to_string().contains("invalid JSON"));
        let missing = good.replace(r#""ageMs":40,"#, "");
        assert!(parse_worldstate(&missing).unwrap_err().to_string().contains("ageMs"));
    }

    /// The MSL RefBox's world-state schema (`MSLWMD`), its constraints
    /// written here field by field: what the encoder sends must meet each.
    #[test]
    fn the_worldstate_meets_the_refbox_schema() {
        use serde_json::Value;
        let mut w = sample_worldstate();
        w.robots.push(RobotState { ball_engaged: false, battery_level: 0.0, ..w.robots[0].clone() });
        let bytes = encode_worldstate(&w).unwrap();
        let v: Value = serde_json::from_slice(&bytes[..bytes.len() - 1]).unwrap();
        let numbers =
            |v: &Value, n: usize| v.as_array().is_some_and(|a| a.len() == n && a.iter().all(Value::is_number));
        let within = |v: &Value, lo: f64, hi: f64| v.as_f64().is_some_and(|x| (lo..=hi).contains(&x));
        assert_eq!(v["type"], "worldstate");
        assert!(v["teamName"].is_string() && v["intention"].is_string());
        assert!(v["ageMs"].is_u64());
        for r in v["robots"].as_array().unwrap() {
            assert!(r["id"].is_u64() && r["intention"].is_string(), "{r}");
            assert!(numbers(&r["pose"], 3) && numbers(&r["targetPose"], 3) && numbers(&r["velocity"], 3), "{r}");
            assert!(within(&r["batteryLevel"], 0.0, 100.0), "batteryLevel is a percentage: {r}");
            assert!(matches!(r["ballEngaged"].as_u64(), Some(0 | 1)) && !r["ballEngaged"].is_boolean(), "{r}");
        }
        for b in v["balls"].as_array().unwrap() {
            assert!(numbers(&b["position"], 3) && numbers(&b["velocity"], 3) && within(&b["confidence"], 0.0, 1.0));
        }
        for o in v["obstacles"].as_array().unwrap() {
            assert!(numbers(&o["position"], 2) && numbers(&o["velocity"], 2) && o["radius"].is_number());
            assert!(within(&o["confidence"], 0.0, 1.0));
        }
        // And a flag that is not 0 or 1 is refused on the way in.
        let text = std::str::from_utf8(&bytes[..bytes.len() - 1]).unwrap().replacen(
            r#""ballEngaged":1"#,
            r#""ballEngaged":2"#,
            1,
        );
        assert!(parse_worldstate(&text).is_err());
        let text = std::str::from_utf8(&bytes[..bytes.len() - 1]).unwrap().replacen(
            r#""ballEngaged":1"#,
            r#""ballEngaged":true"#,
            1,
        );
        assert!(parse_worldstate(&text).is_err());
    }

    #[test]
    fn robot_state_from_a_shared_state() {
        let mut s = SharedState::default();
        s.robot.id = 4;
        s.robot.pose = touchline_agent::frames::Pose2::new(1.0, 2.0, 0.5);
        s.robot.velocity.angular = 0.3;
        s.robot.battery = 0.5;
        s.ball.engaged = true;
        let r = RobotState::from_shared(&s);
        assert_eq!(
            (r.id, r.pose, r.velocity[2], r.battery_level, r.ball_engaged),
            (4, [1.0, 2.0, 0.5], 0.3, 50.0, true)
        );
        assert_eq!(r.target_pose, r.pose);
        assert_eq!(r.intention, s.robot.behaviour.name());
    }

    proptest! {
        #[test]
        fn arbitrary_bytes_never_panic(chunks in proptest::collection::vec(proptest::collection::vec(any::<u8>(), 0..300), 0..8), max in 0usize..200) {
            let mut d = FrameDecoder::new(max);
            for c in &chunks {
                for frame in d.feed(c).into_iter().flatten() {
                    prop_assert!(frame.len() <= max);
                    let _ = parse_command(&frame);
                    let _ = parse_worldstate(&frame);
                }
                prop_assert!(d.buffered() <= max);
            }
        }

        #[test]
        fn arbitrary_text_never_panics_the_parsers(text in ".{0,200}") {
            let _ = parse_command(&text);
            let _ = parse_worldstate(&text);
        }

        #[test]
        fn json_shaped_input_never_panics(command in "[A-Z_]{0,20}", team in ".{0,20}", id in any::<i64>()) {
            let text = serde_json::json!({"command": command, "targetTeam": team, "robotID": id}).to_string();
            match parse_command(&text) {
                Ok(c) => {
                    prop_assert_eq!(c.command.name(), command.as_str());
                    prop_assert_eq!(c.robot_id.map(i64::from), Some(id));
                }
                Err(e) => prop_assert!(!e.to_string().is_empty()),
            }
        }
    }
}
