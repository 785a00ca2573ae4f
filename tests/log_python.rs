//! An independent reader: the Python `mcap` package decodes every message
//! of a Touchline log (merged, and recovered from a torn segment), and
//! counts the same messages per channel as Touchline's own reader.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use touchline_net::codec::{CoachMessage, RefereeRelay};
use touchline_net::log_message::LogRecord;
use touchline_net::log_reader::LogReader;
use touchline_net::log_recorder::{LogRecorder, RecorderParams};
use touchline_net::log_recover::recover;
use touchline_net::log_synth::{SynthParams, SyntheticMatch};
use touchline_net::team::TeamMessage;

const DECODE_ALL: &str = r#"
import sys, json
from mcap.reader import make_reader
counts = {}
with open(sys.argv[1], "rb") as f:
    for schema, channel, message in make_reader(f).iter_messages():
        assert schema.encoding == "jsonschema", schema.encoding
        assert channel.message_encoding == "json", channel.message_encoding
        required = json.loads(schema.data)["required"]
        value = json.loads(message.data)
        missing = [k for k in required if k not in value]
        assert not missing, (channel.topic, missing)
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
print(json.dumps(counts))
"#;

fn python_counts(file: &Path) -> BTreeMap<String, u64> {
    let out = Command::new("python3").arg("-c").arg(DECODE_ALL).arg(file).output().expect("python3 runs");
    assert!(
        out.status.success(),
        "python3 mcap failed (is `python3 -m pip install mcap` done?): {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn own_counts(file: &Path) -> BTreeMap<String, u64> {
    LogReader::open(file).unwrap().info().channels.into_iter().map(|c| (c.topic, c.messages)).collect()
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
        let relay = TeamMessage::Referee(RefereeRelay { robot: 1, ..Default::default() });
        rec.record(LogRecord::new(&relay, t + 1, t + 1)).unwrap();
        rec.record(LogRecord::new(&TeamMessage::Coach(CoachMessage::default()), t + 2, t + 2)).unwrap();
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
        let py = python_counts(file);
        assert_eq!(py, own_counts(file), "{}", file.display());
        assert!(py.contains_key("/station/referee") && py.contains_key("/station/coach"), "{py:?}");
    }
    let py = python_counts(&merged);
    assert_eq!(py.len(), 12, "{py:?}");
    assert_eq!(py.values().sum::<u64>(), 100 * 12);
    std::fs::remove_dir_all(&dir).unwrap();
}
