//! An independent reader: the Python `mcap` and `mcap-protobuf-support`
//! packages decode every message of a Touchline log (merged, and recovered
//! from a torn segment) with the schema the file embeds, count the same
//! messages per channel as Touchline's own reader, and read the same
//! values from them.

#[path = "../common/mod.rs"]
mod common;

use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::path::Path;
use touchline_agent::frames::Point2;
use touchline_agent::messages::RefereeSignal;
use touchline_agent::play::coach::CoverAssignment;
use touchline_agent::worldstate::TeamColour;
use touchline_net::codec::{CoachMessage, RefereeRelay};
use touchline_net::log::message::LogRecord;
use touchline_net::log::reader::LogReader;
use touchline_net::log::recorder::{LogRecorder, RecorderParams};
use touchline_net::log::recover::recover;
use touchline_net::log::synth::{SynthParams, SyntheticMatch};
use touchline_net::team::TeamMessage;

/// Decodes every message with `mcap-protobuf-support` (the schema each
/// file embeds), checks the time order across channels, and prints the
/// counts per channel and some fields of each channel's first and last message.
const DECODE_ALL: &str = r#"
import sys, json
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

def fields(topic, d):
    if topic.endswith("/shared"):
        r, b = d.robot, d.ball
        return [r.id, r.role, r.x_mm, r.y_mm, r.heading_mrad, r.vx_mm_s, r.battery_permille,
                b.x_mm, b.relative_y_mm, b.visible, len(d.obstacles),
                [o.x_mm for o in d.obstacles], d.agent_time_us, d.cycle]
    if topic.endswith("/detail"):
        return [d.robot, d.agent_time_us, len(d.line_points_cm), list(d.line_points_cm[:6]),
                list(d.ball_measurements_cm), [o.left_y_cm for o in d.obstacles], d.HasField("crossing")]
    if topic == "/station/referee":
        s = d.signal
        return [d.robot, s.phase, s.HasField("kicker") and s.kicker, s.score_cyan]
    if topic == "/station/coach":
        return [[a.robot, a.track, a.opponent_x_mm, a.cover_at_y_mm] for a in d.assignments]
    raise AssertionError(topic)

counts, first, last = {}, {}, {}
previous = -1
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f, decoder_factories=[DecoderFactory()])
    for schema, channel, message, decoded in reader.iter_decoded_messages(log_time_order=True):
        assert schema.encoding == "protobuf", schema.encoding
        assert channel.message_encoding == "protobuf", channel.message_encoding
        assert schema.name == decoded.DESCRIPTOR.full_name, (schema.name, decoded.DESCRIPTOR.full_name)
        assert message.log_time >= previous, (channel.topic, message.log_time, previous)
        previous = message.log_time
        topic = channel.topic
        counts[topic] = counts.get(topic, 0) + 1
        first.setdefault(topic, fields(topic, decoded))
        last[topic] = fields(topic, decoded)
print(json.dumps({"counts": counts, "first": first, "last": last}))
"#;

fn python(file: &Path) -> Value {
    common::python_json(DECODE_ALL, file)
}

fn python_counts(py: &Value) -> BTreeMap<String, u64> {
    serde_json::from_value(py["counts"].clone()).unwrap()
}

fn own_counts(file: &Path) -> BTreeMap<String, u64> {
    LogReader::open(file).unwrap().info().channels.into_iter().map(|c| (c.topic, c.messages)).collect()
}

fn mm(v: f64) -> i64 {
    (v * 1e3).round() as i64
}

fn cm(v: f64) -> i64 {
    (v * 1e2).round() as i64
}

/// The fields the script prints, from Touchline's own reader.
fn own_fields(m: &TeamMessage) -> Value {
    match m {
        TeamMessage::Shared(s) => {
            let (r, b) = (&s.robot, &s.ball);
            json!([
                r.id,
                r.role.code(),
                mm(r.pose.position.x),
                mm(r.pose.position.y),
                mm(r.pose.heading),
                mm(r.velocity.linear.x),
                mm(f64::from(r.battery)),
                mm(b.position.x),
                mm(b.relative.y),
                b.visible,
                s.obstacles.len(),
                s.obstacles.iter().map(|o| mm(o.position.x)).collect::<Vec<_>>(),
                (s.agent_time * 1e6).round() as i64,
                s.cycle
            ])
        }
        TeamMessage::Detail(d) => {
            let flat: Vec<i64> = d.line_points.iter().flat_map(|p| [cm(p.x), cm(p.y)]).collect();
            json!([
                d.robot,
                (d.agent_time * 1e6).round() as i64,
                flat.len(),
                flat.iter().take(6).collect::<Vec<_>>(),
                d.ball_measurements.iter().flat_map(|p| [cm(p.x), cm(p.y)]).collect::<Vec<_>>(),
                d.obstacles.iter().map(|o| cm(o.left.y)).collect::<Vec<_>>(),
                d.crossing.is_some()
            ])
        }
        TeamMessage::Referee(r) => {
            let kicker = match r.signal.kicker {
                None => json!(false),
                Some(TeamColour::Cyan) => json!(0),
                Some(TeamColour::Magenta) => json!(1),
            };
            json!([r.robot, r.signal.phase as u8, kicker, r.signal.score_cyan])
        }
        TeamMessage::Coach(c) => json!(
            c.assignments
                .iter()
                .map(|a| json!([a.robot, a.track, mm(a.opponent.x), mm(a.cover_at.y)]))
                .collect::<Vec<_>>()
        ),
        TeamMessage::Setup(_)
        | TeamMessage::Joints(_)
        | TeamMessage::SlotPlay(_)
        | TeamMessage::HumanoidTelemetry(_)
        | TeamMessage::MslTelemetry(_)
        | TeamMessage::Cursor(_)
        | TeamMessage::CameraRequest(_) => unreachable!("the test logs no setup, cursor, camera or telemetry"),
    }
}

/// Each channel's first and last message, as Touchline reads them.
fn own_ends(file: &Path) -> (Value, Value) {
    let mut reader = LogReader::open(file).unwrap();
    let (mut first, mut last) = (serde_json::Map::new(), serde_json::Map::new());
    for topic in reader.topics() {
        let n = reader.times(topic).len();
        let at = |reader: &mut LogReader, i| own_fields(&reader.message(topic, i).unwrap().unwrap().decode().unwrap());
        first.insert(topic.name(), at(&mut reader, 0));
        last.insert(topic.name(), at(&mut reader, n - 1));
    }
    (Value::Object(first), Value::Object(last))
}

#[test]
fn python_mcap_decodes_every_message() {
    let dir = std::env::temp_dir().join(format!("touchline-logpy-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let params = RecorderParams { segment_s: 4.0, ..RecorderParams::builtin() };
    let mut rec = LogRecorder::open(&dir, params.clone()).unwrap();
    let mut team = SyntheticMatch::new(SynthParams::MSL_FIVE, 7);
    let t0 = 1_765_000_000_000_000_000u64;
    for step in 0..100u64 {
        let t = t0 + step * 100_000_000;
        for m in team.step() {
            rec.record(LogRecord::new(&m, t, t)).unwrap();
        }
        let signal = RefereeSignal {
            kicker: (step % 3 != 0).then_some(TeamColour::Magenta),
            score_cyan: (step / 40) as u8,
            ..Default::default()
        };
        let relay = TeamMessage::Referee(RefereeRelay { robot: 1 + (step % 5) as u8, signal });
        rec.record(LogRecord::new(&relay, t + 1, t + 1)).unwrap();
        let duty = CoverAssignment {
            robot: 2,
            track: 100 + step as u16,
            opponent: Point2::new(-1.25 - step as f64 * 0.01, 2.0),
            cover_at: Point2::new(-2.0, -0.5 - step as f64 * 0.003),
        };
        let coach = CoachMessage { assignments: if step % 2 == 0 { vec![duty] } else { Vec::new() } };
        rec.record(LogRecord::new(&TeamMessage::Coach(coach), t + 2, t + 2)).unwrap();
    }
    // A torn copy of the first segment, as a crash leaves it.
    let torn_dir = dir.join("torn");
    std::fs::create_dir_all(&torn_dir).unwrap();
    let first = std::fs::read(&rec.segments()[0]).unwrap();
    let merged = dir.join("merged.mcap");
    rec.finish(Some(&merged)).unwrap();
    std::fs::write(torn_dir.join("segment-0.mcap"), &first[..first.len() * 2 / 3]).unwrap();
    let recovered = dir.join("recovered.mcap");
    recover(&torn_dir, &recovered, params.merged_options()).unwrap();

    for file in [&merged, &recovered] {
        let py = python(file);
        let counts = python_counts(&py);
        assert_eq!(counts, own_counts(file), "{}", file.display());
        assert!(counts.contains_key("/station/referee") && counts.contains_key("/station/coach"), "{counts:?}");
        let (first, last) = own_ends(file);
        assert_eq!(py["first"], first, "{}", file.display());
        assert_eq!(py["last"], last, "{}", file.display());
    }
    let counts = python_counts(&python(&merged));
    assert_eq!(counts.len(), 12, "{counts:?}");
    assert_eq!(counts.values().sum::<u64>(), 100 * 12);
    std::fs::remove_dir_all(&dir).unwrap();
}
