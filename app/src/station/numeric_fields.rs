//! Every number the station hears, addressable by robot, channel and field,
//! so that a plot can follow any of them over time (localization quality,
//! ball speed, a battery, the kicker's voltage, a joint's angle…). The fields
//! are found from the messages' own serde form, so a field added to a
//! message is plottable without a line here.

use crate::station::view::StationView;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use touchline_agent::worldstate::RobotId;

/// Arrays longer than this (point clouds, scan lines) are not offered: one
/// series per element would bury the fields a person wants.
const MAX_ARRAY_FIELDS: usize = 32;
/// The derived magnitude added beside every x and y of a velocity.
const SPEED_FIELD: &str = "speed";

/// Where a number comes from: one message type of one robot, or the game.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Channel {
    /// The shared state the robot broadcasts (pose, ball, battery, localization quality).
    Shared,
    /// How the station hears it: messages, staleness, latency.
    Link,
    /// An MSL body's telemetry (batteries, kicker, odometry, cursor).
    Telemetry,
    /// A humanoid's telemetry (joints, IMU, walk).
    Humanoid,
    /// The team as a whole: score, message counters, decode errors.
    Game,
}

impl Channel {
    pub const ALL: [Channel; 5] =
        [Channel::Shared, Channel::Link, Channel::Telemetry, Channel::Humanoid, Channel::Game];

    pub fn label(self) -> &'static str {
        match self {
            Channel::Shared => "shared state",
            Channel::Link => "link",
            Channel::Telemetry => "telemetry",
            Channel::Humanoid => "humanoid",
            Channel::Game => "game",
        }
    }

    /// Whether the channel belongs to one robot (the game's does not).
    pub fn per_robot(self) -> bool {
        self != Channel::Game
    }
}

/// One plotted number: `robot` is `None` for the game channel; `path` is a
/// JSON pointer into the channel's message (`/robot/localization_quality`).
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct SeriesKey {
    pub robot: Option<RobotId>,
    pub channel: Channel,
    pub path: String,
}

impl SeriesKey {
    /// "robot 2 · shared state · robot.localization_quality".
    pub fn label(&self) -> String {
        let field = self.path.trim_start_matches('/').replace('/', ".");
        match self.robot {
            Some(r) => format!("robot {r} · {} · {field}", self.channel.label()),
            None => format!("{} · {field}", self.channel.label()),
        }
    }
}

/// One number found in a message, with the name a person reads.
#[derive(Clone, Debug, PartialEq)]
pub struct NumericField {
    pub path: String,
    /// The path with array elements named where they carry a `name`
    /// (`joints.LShoulderPitch.angle`).
    pub label: String,
    pub value: f64,
}

/// The channel's message of `robot` (or the game's) as JSON; `None` when
/// the station has not heard it.
pub fn channel_value(view: &StationView, robot: Option<RobotId>, channel: Channel) -> Option<Value> {
    let value = match (channel, robot) {
        (Channel::Game, _) => serde_json::json!({
            "messages": view.messages,
            "details": view.details,
            "decode_errors": view.decode_errors,
            "robots_heard": view.robots.len(),
            "score_cyan": view.referee.map(|r| r.score_cyan),
            "score_magenta": view.referee.map(|r| r.score_magenta),
        }),
        (Channel::Shared, Some(r)) => serde_json::to_value(&view.robots.get(&r)?.shared).ok()?,
        (Channel::Link, Some(r)) => {
            let e = view.robots.get(&r)?;
            serde_json::json!({"messages": e.messages, "staleness_ms": e.staleness_ms, "latency_ms": e.latency_ms})
        }
        (Channel::Telemetry, Some(r)) => serde_json::to_value(view.telemetry.get(&r)?).ok()?,
        (Channel::Humanoid, Some(r)) => serde_json::to_value(view.humanoid.get(&r)?).ok()?,
        (_, None) => return None,
    };
    Some(value)
}

/// Every number in `value`, in the message's order, velocities with their speed.
pub fn numeric_fields(value: &Value) -> Vec<NumericField> {
    let mut out = Vec::new();
    walk(value, &mut String::new(), &mut String::new(), &mut out);
    out
}

fn walk(value: &Value, path: &mut String, label: &mut String, out: &mut Vec<NumericField>) {
    match value {
        Value::Number(n) => {
            if let Some(v) = n.as_f64() {
                out.push(NumericField {
                    path: path.clone(),
                    label: label.trim_start_matches('.').to_string(),
                    value: v,
                });
            }
        }
        Value::Bool(b) => out.push(NumericField {
            path: path.clone(),
            label: label.trim_start_matches('.').to_string(),
            value: f64::from(u8::from(*b)),
        }),
        Value::Array(items) if items.len() <= MAX_ARRAY_FIELDS => {
            for (i, item) in items.iter().enumerate() {
                let name = item.get("name").and_then(Value::as_str).map_or_else(|| i.to_string(), str::to_string);
                descend(item, path, &i.to_string(), label, &name, out);
            }
        }
        Value::Object(map) => {
            for (key, item) in map {
                descend(item, path, &escape(key), label, key, out);
            }
            if path.contains("velocity")
                && let (Some(x), Some(y)) = (number(map.get("x")), number(map.get("y")))
            {
                out.push(NumericField {
                    path: format!("{path}/{SPEED_FIELD}"),
                    label: format!("{}.{SPEED_FIELD}", label.trim_start_matches('.')),
                    value: x.hypot(y),
                });
            }
        }
        _ => {}
    }
}

fn descend(item: &Value, path: &mut String, key: &str, label: &mut String, name: &str, out: &mut Vec<NumericField>) {
    let (path_len, label_len) = (path.len(), label.len());
    path.push('/');
    path.push_str(key);
    label.push('.');
    label.push_str(name);
    walk(item, path, label, out);
    path.truncate(path_len);
    label.truncate(label_len);
}

fn number(v: Option<&Value>) -> Option<f64> {
    v.and_then(Value::as_f64)
}

/// A key as a JSON pointer segment (RFC 6901).
fn escape(key: &str) -> String {
    key.replace('~', "~0").replace('/', "~1")
}

/// The value of `path` in `value`, the derived speed included.
pub fn lookup(value: &Value, path: &str) -> Option<f64> {
    if let Some(parent) = path.strip_suffix(&format!("/{SPEED_FIELD}"))
        && value.pointer(path).is_none()
    {
        let v = value.pointer(parent)?;
        return Some(number(v.get("x"))?.hypot(number(v.get("y"))?));
    }
    match value.pointer(path)? {
        Value::Bool(b) => Some(f64::from(u8::from(*b))),
        v => v.as_f64(),
    }
}

/// One view's messages as JSON, each serialised the first time a field of
/// it is asked for, so that several plots of one frame share the work.
pub struct ViewSampler<'a> {
    view: &'a StationView,
    messages: BTreeMap<(Option<RobotId>, Channel), Option<Value>>,
}

impl<'a> ViewSampler<'a> {
    pub fn new(view: &'a StationView) -> Self {
        ViewSampler { view, messages: BTreeMap::new() }
    }

    pub fn view(&self) -> &'a StationView {
        self.view
    }

    /// Each key's value; `None` where its robot or field is not heard.
    pub fn sample(&mut self, keys: &[SeriesKey]) -> Vec<Option<f64>> {
        let view = self.view;
        keys.iter()
            .map(|k| {
                let message = self
                    .messages
                    .entry((k.robot, k.channel))
                    .or_insert_with(|| channel_value(view, k.robot, k.channel));
                message.as_ref().and_then(|m| lookup(m, &k.path))
            })
            .collect()
    }
}

/// Each key's value in `view`, serialising each robot's channel once
/// however many of its fields are asked for.
pub fn sample(view: &StationView, keys: &[SeriesKey]) -> Vec<Option<f64>> {
    ViewSampler::new(view).sample(keys)
}

/// The tree a plot's picker shows: robot, then channel, then its fields.
pub fn field_tree(view: &StationView) -> Vec<(Option<RobotId>, Channel, Vec<NumericField>)> {
    let mut tree = Vec::new();
    let game = Channel::Game;
    if let Some(v) = channel_value(view, None, game) {
        tree.push((None, game, numeric_fields(&v)));
    }
    let robots: std::collections::BTreeSet<RobotId> =
        view.robots.keys().chain(view.telemetry.keys()).chain(view.humanoid.keys()).copied().collect();
    for robot in &robots {
        for channel in Channel::ALL.into_iter().filter(|c| c.per_robot()) {
            if let Some(v) = channel_value(view, Some(*robot), channel) {
                tree.push((Some(*robot), channel, numeric_fields(&v)));
            }
        }
    }
    tree
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::station::view::RobotEntry;

    fn view_with_robot() -> StationView {
        let mut view = StationView::empty(crate::setup::Setup::load(None).unwrap().profile);
        let mut entry = RobotEntry { latency_ms: 4.5, ..RobotEntry::default() };
        entry.shared.robot.id = 2;
        entry.shared.robot.localization_quality = 0.75;
        entry.shared.ball.velocity.x = 3.0;
        entry.shared.ball.velocity.y = 4.0;
        view.robots.insert(2, entry);
        view
    }

    #[test]
    fn any_number_of_a_robot_is_found_by_its_path_and_velocities_have_a_speed() {
        let view = view_with_robot();
        let shared = channel_value(&view, Some(2), Channel::Shared).unwrap();
        let fields = numeric_fields(&shared);
        let quality = fields.iter().find(|f| f.label == "robot.localization_quality").unwrap();
        assert_eq!(quality.path, "/robot/localization_quality");
        assert!((quality.value - 0.75).abs() < 1e-6);
        let speed = fields.iter().find(|f| f.label == "ball.velocity.speed").unwrap();
        assert_eq!(speed.value, 5.0);
        assert_eq!(lookup(&shared, &speed.path), Some(5.0));
    }

    #[test]
    fn sampling_reads_each_key_and_unheard_robots_give_nothing() {
        let view = view_with_robot();
        let keys = [
            SeriesKey { robot: Some(2), channel: Channel::Link, path: "/latency_ms".into() },
            SeriesKey { robot: Some(2), channel: Channel::Shared, path: "/ball/velocity/speed".into() },
            SeriesKey { robot: Some(7), channel: Channel::Shared, path: "/robot/battery".into() },
            SeriesKey { robot: None, channel: Channel::Game, path: "/robots_heard".into() },
        ];
        assert_eq!(sample(&view, &keys), vec![Some(4.5), Some(5.0), None, Some(1.0)]);
        assert_eq!(keys[1].label(), "robot 2 · shared state · ball.velocity.speed");
    }

    #[test]
    fn array_elements_are_named_by_their_name_and_long_arrays_are_left_out() {
        let v = serde_json::json!({
            "joints": [{"name": "HeadYaw", "angle": 0.5}, {"name": "HeadPitch", "angle": -0.1}],
            "points": (0..100).map(|i| serde_json::json!({"x": i})).collect::<Vec<_>>(),
            "fallen": true,
        });
        let fields = numeric_fields(&v);
        let labels: Vec<&str> = fields.iter().map(|f| f.label.as_str()).collect();
        assert_eq!(labels, ["fallen", "joints.HeadYaw.angle", "joints.HeadPitch.angle"]);
        assert_eq!(fields[2].path, "/joints/1/angle");
        assert_eq!(lookup(&v, "/fallen"), Some(1.0));
    }

    #[test]
    fn the_tree_lists_the_game_then_each_robot_heard() {
        let tree = field_tree(&view_with_robot());
        let heads: Vec<(Option<RobotId>, Channel)> = tree.iter().map(|(r, c, _)| (*r, *c)).collect();
        assert_eq!(heads, [(None, Channel::Game), (Some(2), Channel::Shared), (Some(2), Channel::Link)]);
    }
}
