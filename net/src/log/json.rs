//! The JSON form of each logged message in logs written before protobuf
//! (thesis §6.1.1; docs/LOG_FORMAT.md): Touchline still reads them
//! ([`crate::log::message::LogRecord::decode`]) and writes them only for
//! tests and the figures' size comparison. The form:
//! the agent types' own fields and names, except that a point or vector is
//! an array — `[x, y]`, or `[x, y, z]` for a trajectory sample — instead of
//! an `{"x": …, "y": …}` object.
//!
//! The robot's own vision measurements in a detail message (line points,
//! ball measurements, obstacle borders) keep [`VISION_DECIMALS`]; every
//! other wire number keeps [`WIRE_DECIMALS`].
//!
//! The shapes are serde "remote" definitions of the agent types, so a field
//! added to one of them fails to compile here until its reading is
//! decided. Reading also takes the object form of points, which the very
//! first logs use.

use crate::codec::CoachMessage;
use serde::de::{self, SeqAccess, Visitor};
use serde::ser::SerializeTuple;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::io;
use touchline_agent::detail::{ObstacleOutline, WorldModelDetail};
use touchline_agent::frames::{Field, Frame, Point2, Point3, Pose2, Robot, Vec2};
use touchline_agent::play::coach::CoverAssignment;
use touchline_agent::worldstate::{
    BallRecord, Behaviour, Coordination, FieldVelocity, GoalColour, ObstacleRecord, RobotFlags, RobotId, RobotRecord,
    Role, SharedState, TeamColour,
};

/// Decimals kept of a point the robot's vision measured, m: 1 cm. Line
/// points, ball measurements and obstacle borders are pixels projected on
/// the ground through the distance map (§4.1, figure 4.2), and a pixel
/// covers ever more ground with distance — well over a centimetre across
/// most of what the robot sees — so the millimetre digit is noise. Line
/// points are most of a log, and that digit was a sixth of it.
pub const VISION_DECIMALS: i32 = 2;

/// `v` to `decimals` decimals (no "-0.0"); huge values stay as they are.
fn rounded(v: f64, decimals: i32) -> f64 {
    let scale = 10f64.powi(decimals);
    if v.abs() >= 1e9 {
        return v;
    }
    let r = (v * scale).round() / scale;
    if r == 0.0 { 0.0 } else { r }
}

/// A 2D point or vector of any frame.
pub trait Xy: Sized {
    fn xy(&self) -> [f64; 2];
    fn from_xy(xy: [f64; 2]) -> Self;
}

impl<F: Frame> Xy for Point2<F> {
    fn xy(&self) -> [f64; 2] {
        [self.x, self.y]
    }
    fn from_xy([x, y]: [f64; 2]) -> Self {
        Point2::new(x, y)
    }
}

impl<F: Frame> Xy for Vec2<F> {
    fn xy(&self) -> [f64; 2] {
        [self.x, self.y]
    }
    fn from_xy([x, y]: [f64; 2]) -> Self {
        Vec2::new(x, y)
    }
}

/// `[x, y]` (or `[x, y, z]`): a point as it is logged; reads the object form too.
struct Coords<const N: usize>([f64; N]);

impl<const N: usize> Serialize for Coords<N> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(N)?;
        for v in &self.0 {
            t.serialize_element(v)?;
        }
        t.end()
    }
}

const AXES: [&str; 3] = ["x", "y", "z"];

impl<'de, const N: usize> Deserialize<'de> for Coords<N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<const N: usize>;
        impl<'de, const N: usize> Visitor<'de> for V<N> {
            type Value = Coords<N>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(f, "an array of {N} numbers")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Coords<N>, A::Error> {
                let mut out = [0.0; N];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq.next_element()?.ok_or_else(|| de::Error::invalid_length(i, &self))?;
                }
                if seq.next_element::<de::IgnoredAny>()?.is_some() {
                    return Err(de::Error::invalid_length(N + 1, &self));
                }
                Ok(Coords(out))
            }
            // The object form of the first logs: {"x": …, "y": …}.
            fn visit_map<A: de::MapAccess<'de>>(self, mut map: A) -> Result<Coords<N>, A::Error> {
                let mut out = [None; N];
                while let Some(key) = map.next_key::<String>()? {
                    let i = AXES[..N]
                        .iter()
                        .position(|a| *a == key)
                        .ok_or_else(|| de::Error::unknown_field(&key, &AXES[..N]))?;
                    out[i] = Some(map.next_value::<f64>()?);
                }
                let mut coords = [0.0; N];
                for (i, v) in out.into_iter().enumerate() {
                    coords[i] = v.ok_or_else(|| de::Error::missing_field(AXES[i]))?;
                }
                Ok(Coords(coords))
            }
        }
        d.deserialize_any(V::<N>)
    }
}

/// A point field as `[x, y]`.
pub mod xy {
    use super::*;
    pub fn serialize<P: Xy, S: Serializer>(p: &P, s: S) -> Result<S::Ok, S::Error> {
        Coords(p.xy()).serialize(s)
    }
    pub fn deserialize<'de, P: Xy, D: Deserializer<'de>>(d: D) -> Result<P, D::Error> {
        Coords::<2>::deserialize(d).map(|c| P::from_xy(c.0))
    }
}

/// A vision measurement as `[x, y]`, to [`VISION_DECIMALS`].
pub mod vision {
    use super::*;
    pub fn serialize<P: Xy, S: Serializer>(p: &P, s: S) -> Result<S::Ok, S::Error> {
        Coords(p.xy().map(|v| rounded(v, VISION_DECIMALS))).serialize(s)
    }
    pub use super::xy::deserialize;
}

/// A list of vision measurements as `[[x, y], …]`, to [`VISION_DECIMALS`].
pub mod vision_list {
    use super::*;
    pub fn serialize<P: Xy, S: Serializer>(v: &[P], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|p| Coords(p.xy().map(|v| rounded(v, VISION_DECIMALS)))))
    }
    pub use super::xy_list::deserialize;
}

/// A list of points as `[[x, y], …]`.
pub mod xy_list {
    use super::*;
    pub fn serialize<P: Xy, S: Serializer>(v: &[P], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|p| Coords(p.xy())))
    }
    pub fn deserialize<'de, P: Xy, D: Deserializer<'de>>(d: D) -> Result<Vec<P>, D::Error> {
        Vec::<Coords<2>>::deserialize(d).map(|v| v.into_iter().map(|c| P::from_xy(c.0)).collect())
    }
}

/// An optional point as `[x, y]` or `null`.
pub mod xy_option {
    use super::*;
    pub fn serialize<P: Xy, S: Serializer>(p: &Option<P>, s: S) -> Result<S::Ok, S::Error> {
        p.as_ref().map(|p| Coords(p.xy())).serialize(s)
    }
    pub fn deserialize<'de, P: Xy, D: Deserializer<'de>>(d: D) -> Result<Option<P>, D::Error> {
        Option::<Coords<2>>::deserialize(d).map(|o| o.map(|c| P::from_xy(c.0)))
    }
}

/// A list of 3D points as `[[x, y, z], …]`.
pub mod xyz_list {
    use super::*;
    pub fn serialize<S: Serializer>(v: &[Point3<Field>], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|p| Coords([p.x, p.y, p.z])))
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Point3<Field>>, D::Error> {
        Vec::<Coords<3>>::deserialize(d).map(|v| v.into_iter().map(|Coords([x, y, z])| Point3::new(x, y, z)).collect())
    }
}

/// A `with` module for a list of a remote-derived type.
macro_rules! remote_list {
    ($module:ident, $ty:ty, $def:ident) => {
        pub mod $module {
            use super::*;
            struct Out<'a>(&'a $ty);
            impl Serialize for Out<'_> {
                fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                    $def::serialize(self.0, s)
                }
            }
            struct In($ty);
            impl<'de> Deserialize<'de> for In {
                fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                    $def::deserialize(d).map(In)
                }
            }
            pub fn serialize<S: Serializer>(v: &[$ty], s: S) -> Result<S::Ok, S::Error> {
                s.collect_seq(v.iter().map(Out))
            }
            pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<$ty>, D::Error> {
                Vec::<In>::deserialize(d).map(|v| v.into_iter().map(|i| i.0).collect())
            }
        }
    };
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "Pose2", deny_unknown_fields)]
pub struct Pose2Json {
    #[serde(with = "xy")]
    position: Point2<Field>,
    heading: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "FieldVelocity", deny_unknown_fields)]
pub struct FieldVelocityJson {
    #[serde(with = "xy")]
    linear: Vec2<Field>,
    angular: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "RobotRecord", deny_unknown_fields)]
pub struct RobotRecordJson {
    id: RobotId,
    role: Role,
    behaviour: Behaviour,
    team: TeamColour,
    goal: GoalColour,
    #[serde(with = "Pose2Json")]
    pose: Pose2,
    #[serde(with = "FieldVelocityJson")]
    velocity: FieldVelocity,
    flags: RobotFlags,
    battery: f32,
    localization_quality: f32,
    /// Logs from before the formation command lack it: the first formation.
    #[serde(default)]
    formation: u8,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "BallRecord", deny_unknown_fields)]
pub struct BallRecordJson {
    #[serde(with = "xy")]
    position: Point2<Field>,
    #[serde(with = "xy")]
    relative: Point2<Robot>,
    #[serde(with = "xy")]
    velocity: Vec2<Field>,
    visible: bool,
    engaged: bool,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "ObstacleRecord", deny_unknown_fields)]
pub struct ObstacleRecordJson {
    #[serde(with = "xy")]
    position: Point2<Field>,
    id: u16,
    radius: f64,
    seen: bool,
}

remote_list!(obstacle_records, ObstacleRecord, ObstacleRecordJson);

#[derive(Serialize, Deserialize)]
#[serde(remote = "SharedState", deny_unknown_fields)]
pub struct SharedStateJson {
    #[serde(with = "RobotRecordJson")]
    robot: RobotRecord,
    #[serde(with = "BallRecordJson")]
    ball: BallRecord,
    #[serde(with = "obstacle_records")]
    obstacles: Vec<ObstacleRecord>,
    agent_time: f64,
    cycle: u32,
    coordination: Coordination,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "ObstacleOutline", deny_unknown_fields)]
pub struct ObstacleOutlineJson {
    #[serde(with = "vision")]
    left: Point2<Field>,
    #[serde(with = "vision")]
    right: Point2<Field>,
    id: u16,
}

remote_list!(obstacle_outlines, ObstacleOutline, ObstacleOutlineJson);

#[derive(Serialize, Deserialize)]
#[serde(remote = "WorldModelDetail", deny_unknown_fields)]
pub struct WorldModelDetailJson {
    robot: RobotId,
    agent_time: f64,
    #[serde(with = "vision_list")]
    line_points: Vec<Point2<Robot>>,
    #[serde(with = "vision_list")]
    ball_measurements: Vec<Point2<Robot>>,
    #[serde(with = "obstacle_outlines")]
    obstacles: Vec<ObstacleOutline>,
    #[serde(with = "xyz_list")]
    trajectory: Vec<Point3<Field>>,
    #[serde(with = "xy_option")]
    crossing: Option<Point2<Field>>,
}

#[derive(Serialize, Deserialize)]
#[serde(remote = "CoverAssignment", deny_unknown_fields)]
pub struct CoverAssignmentJson {
    robot: RobotId,
    track: u16,
    #[serde(with = "xy")]
    opponent: Point2<Field>,
    #[serde(with = "xy")]
    cover_at: Point2<Field>,
}

remote_list!(cover_assignments, CoverAssignment, CoverAssignmentJson);

#[derive(Serialize, Deserialize)]
#[serde(remote = "CoachMessage", deny_unknown_fields)]
pub struct CoachMessageJson {
    #[serde(with = "cover_assignments")]
    assignments: Vec<CoverAssignment>,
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

/// A team message as the JSON payload of the logs before protobuf (for
/// tests, and the figures' comparison).
pub fn legacy_payload(message: &crate::team::TeamMessage) -> Vec<u8> {
    use crate::team::TeamMessage;
    match message {
        TeamMessage::Shared(s) => to_json(&AsLogged(s)),
        TeamMessage::Detail(d) => to_json(&AsLogged(d)),
        TeamMessage::Referee(r) => to_json(r),
        TeamMessage::Coach(c) => to_json(&AsLogged(c)),
        TeamMessage::Setup(s) => to_json(s),
        // Never written as JSON: these channels came with protobuf.
        TeamMessage::HumanoidTelemetry(t) => to_json(t),
        TeamMessage::Joints(j) => to_json(j),
        TeamMessage::SlotPlay(p) => to_json(p),
        TeamMessage::Cursor(c) => to_json(c),
        TeamMessage::MslTelemetry(t) => to_json(t),
        TeamMessage::CameraRequest(r) => to_json(r),
    }
}

/// A message in its log form, for serializing.
pub struct AsLogged<'a, T>(pub &'a T);

/// A message read back from its log form.
pub struct FromLogged<T>(pub T);

macro_rules! logged {
    ($ty:ty, $def:ident) => {
        impl Serialize for AsLogged<'_, $ty> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                $def::serialize(self.0, s)
            }
        }
        impl<'de> Deserialize<'de> for FromLogged<$ty> {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                $def::deserialize(d).map(FromLogged)
            }
        }
    };
}

logged!(SharedState, SharedStateJson);
logged!(WorldModelDetail, WorldModelDetailJson);
logged!(CoachMessage, CoachMessageJson);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::tests::{sample_detail, sample_shared_state};
    use serde_json::Value;

    fn logged<T>(v: &T) -> Value
    where
        for<'a> AsLogged<'a, T>: Serialize,
    {
        serde_json::to_value(AsLogged(v)).unwrap()
    }

    #[test]
    fn points_are_arrays_and_everything_else_keeps_its_name() {
        let s = sample_shared_state();
        let v = logged(&s);
        let p = s.robot.pose.position;
        assert_eq!(v["robot"]["pose"]["position"], serde_json::json!([p.x, p.y]));
        assert_eq!(v["ball"]["velocity"], serde_json::json!([s.ball.velocity.x, s.ball.velocity.y]));
        // The plain serde form, with every point an object, has the same keys otherwise.
        let plain = serde_json::to_value(&s).unwrap();
        assert_eq!(plain["robot"]["flags"], v["robot"]["flags"]);
        assert_eq!(plain["coordination"], v["coordination"]);
        let keys = |v: &Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
        assert_eq!(keys(&plain), keys(&v));
        assert_eq!(keys(&plain["robot"]), keys(&v["robot"]));
        let mut d = sample_detail();
        // On the centimetre grid of vision points, so that they read back exactly.
        d.line_points = (0..50).map(|i| Point2::new(f64::from(i) / 100.0, -1.5)).collect();
        let v = logged(&d);
        assert_eq!(v["trajectory"][1], serde_json::json!([0.1, 0.0, 0.5]));
        assert_eq!(v["crossing"], serde_json::json!([-9.0, 0.4]));
        assert_eq!(v["line_points"].as_array().unwrap().len(), d.line_points.len());
        let back: FromLogged<WorldModelDetail> = serde_json::from_value(v).unwrap();
        assert_eq!(back.0, d);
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
        let json = String::from_utf8(to_json(&AsLogged(&d))).unwrap();
        assert!(json.contains(r#""line_points":[[1.23,0.0]]"#), "{json}");
        assert!(json.contains(r#""ball_measurements":[[1.23,0.0]]"#), "{json}");
        assert!(json.contains(r#""left":[1.23,0.0]"#), "{json}");
        assert!(json.contains(r#""crossing":[1.235,-0.005]"#), "{json}");
        assert!(json.contains(r#""trajectory":[[1.235,-0.005,1.235]]"#), "{json}");
        // Read back and written again: the same text.
        let back: FromLogged<WorldModelDetail> = serde_json::from_str(&json).unwrap();
        assert_eq!(to_json(&AsLogged(&back.0)), json.as_bytes());
    }

    #[test]
    fn the_object_form_of_the_first_logs_still_reads() {
        let d = sample_detail();
        let old = serde_json::to_vec(&d).unwrap();
        assert_eq!(serde_json::from_slice::<FromLogged<WorldModelDetail>>(&old).unwrap().0, d);
        let s = sample_shared_state();
        let old = serde_json::to_vec(&s).unwrap();
        assert_eq!(serde_json::from_slice::<FromLogged<SharedState>>(&old).unwrap().0, s);
    }

    #[test]
    fn malformed_points_are_errors() {
        let mut v = logged(&sample_detail());
        for bad in [
            serde_json::json!([1.0]),
            serde_json::json!([1.0, 2.0, 3.0]),
            serde_json::json!({"x": 1.0}),
            serde_json::json!({"x": 1.0, "y": 2.0, "w": 3.0}),
            serde_json::json!("1,2"),
        ] {
            v["crossing"] = bad.clone();
            assert!(serde_json::from_value::<FromLogged<WorldModelDetail>>(v.clone()).is_err(), "{bad}");
        }
        v["crossing"] = Value::Null;
        assert_eq!(serde_json::from_value::<FromLogged<WorldModelDetail>>(v.clone()).unwrap().0.crossing, None);
        // A field the type does not have.
        v["extra"] = serde_json::json!(1);
        assert!(serde_json::from_value::<FromLogged<WorldModelDetail>>(v).is_err());
    }
}
