//! `touchline log export --foxglove` end to end: a short log recorded as
//! the station records (and one with a camera channel of PNG frames) is
//! exported by the binary, and the Python `mcap` reader with
//! `mcap-protobuf-support` decodes every message of the copy with the
//! schemas it embeds: Foxglove's schema names are there, the field has its
//! lines, every robot its scene, pose and line points, and the camera its
//! images.

#[path = "../common/mod.rs"]
mod common;

use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use touchline_net::log::message::{LogRecord, Topic};
use touchline_net::log::reader::LogReader;
use touchline_net::log::recorder::{LogRecorder, RecorderParams};
use touchline_net::log::synth::{SynthParams, SyntheticMatch};
use touchline_net::log::writer::{LogWriter, WriterOptions};
use touchline_net::team::TeamMessage;

const BIN: &str = env!("CARGO_BIN_EXE_touchline");
const T0: u64 = 1_765_000_000_000_000_000;

/// Decodes every message, checks each schema is the decoded type, and
/// prints per topic: the schema, the count, and what the checks need.
const DECODE_ALL: &str = r#"
import sys, json
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

topics, robots, labels = {}, set(), {}
field = None
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f, decoder_factories=[DecoderFactory()])
    total = reader.get_summary().statistics.message_count
    decoded = 0
    for schema, channel, message, m in reader.iter_decoded_messages(log_time_order=True):
        assert schema.encoding == "protobuf" and channel.message_encoding == "protobuf", channel.topic
        assert schema.name == m.DESCRIPTOR.full_name, (schema.name, m.DESCRIPTOR.full_name)
        decoded += 1
        t = topics.setdefault(channel.topic, {"schema": schema.name, "messages": 0, "points": 0})
        t["messages"] += 1
        name = schema.name
        if name == "foxglove.SceneUpdate" and channel.topic == "/foxglove/field":
            lines = m.entities[0].lines
            field = {"segments": len(lines[0].points) // 2, "line_type": lines[0].type,
                     "arcs": len(lines) - 1, "frame": m.entities[0].frame_id,
                     "goals": len(m.entities[1].lines), "log_time": message.log_time}
        elif name == "foxglove.SceneUpdate":
            body = m.entities[0]
            robots.add(body.id)
            labels[body.id] = body.texts[0].text
            t["obstacles"] = len(m.entities[2].cylinders)
            assert body.timestamp.seconds * 10**9 + body.timestamp.nanos == message.log_time
        elif name == "foxglove.FrameTransform":
            t["child"] = m.child_frame_id
            assert m.parent_frame_id == "field"
            assert abs(m.rotation.x ** 2 + m.rotation.y ** 2 + m.rotation.z ** 2 + m.rotation.w ** 2 - 1) < 1e-9
        elif name == "foxglove.PointCloud":
            assert m.point_stride == 12 and [f.name for f in m.fields] == ["x", "y", "z"]
            assert all(f.type == 7 for f in m.fields)
            t["points"] += len(m.data) // m.point_stride
            t["frame"] = m.frame_id
        elif name == "foxglove.CompressedImage":
            assert m.format == "png" and m.data.startswith(b"\x89PNG"), m.format
            t["frame"] = m.frame_id
print(json.dumps({"total": total, "decoded": decoded, "topics": topics, "field": field,
                  "robots": sorted(robots), "labels": labels}))
"#;

fn python(file: &Path) -> Value {
    common::python_json(DECODE_ALL, file)
}

fn touchline(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("run touchline")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("touchline-foxglove-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// 8 s of the synthetic five-robot team through the recorder, merged.
fn recorded(dir: &Path) -> PathBuf {
    let params = RecorderParams { segment_s: 3.0, ..RecorderParams::builtin() };
    let mut rec = LogRecorder::open(&dir.join("logs"), params).unwrap();
    let mut team = SyntheticMatch::new(SynthParams::MSL_FIVE, 21);
    for step in 0..80u64 {
        let t = T0 + step * 100_000_000;
        for (k, m) in team.step().iter().enumerate() {
            rec.record(LogRecord::new(m, t + k as u64 * 3_000_000, t)).unwrap();
        }
        rec.tick(t + 99_000_000).unwrap();
    }
    let merged = dir.join("match.mcap");
    rec.finish(Some(&merged)).unwrap();
    merged
}

/// 2 s of the team and a camera channel of 10 PNG frames.
fn with_camera(dir: &Path) -> PathBuf {
    let path = dir.join("camera.mcap");
    let file = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    let mut w = LogWriter::new(file, WriterOptions { zstd_level: 3, chunk_bytes: 64 << 10 }).unwrap();
    let camera = mcap::Channel {
        id: 0,
        topic: "camera/robot1".into(),
        schema: None,
        message_encoding: "png".into(),
        metadata: Default::default(),
    };
    let cam = w.add_foreign_channel(&camera).unwrap();
    let mut team = SyntheticMatch::new(SynthParams::MSL_FIVE, 22);
    for step in 0..20u64 {
        let t = T0 + step * 100_000_000;
        for m in team.step() {
            w.write(&LogRecord::new(&m, t, t)).unwrap();
        }
        if step % 2 == 0 {
            let img = image::RgbImage::from_fn(8, 6, |x, y| image::Rgb([x as u8 * 30, y as u8 * 40, step as u8]));
            let mut png = std::io::Cursor::new(Vec::new());
            img.write_to(&mut png, image::ImageFormat::Png).unwrap();
            w.write_foreign(cam, t + 5, t + 5, png.get_ref()).unwrap();
            // And the station's own: robot 1's top camera, logged on request.
            let camera = touchline_agent::humanoid::body_model::CameraId::Top;
            w.write(&LogRecord::image(1, camera, png.get_ref(), t + 6, t + 6).unwrap()).unwrap();
        }
    }
    w.finish().unwrap();
    path
}

fn export(input: &Path, out: &Path, extra: &[&str]) -> Value {
    let mut args = vec!["log", "export", "--foxglove", input.to_str().unwrap(), "-o", out.to_str().unwrap(), "--json"];
    args.extend_from_slice(extra);
    let run = touchline(&args);
    assert!(run.status.success(), "{:?}: {}", run.status, String::from_utf8_lossy(&run.stderr));
    serde_json::from_slice(&run.stdout).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&run.stdout)))
}

/// Each robot's shares and the line points of its details, as Touchline reads them.
fn source_counts(input: &Path) -> BTreeMap<u8, (u64, u64)> {
    let mut reader = LogReader::open(input).unwrap();
    let mut out = BTreeMap::new();
    for topic in reader.topics() {
        for i in 0..reader.times(topic).len() {
            let m = reader.message(topic, i).unwrap().unwrap().decode().unwrap();
            match (topic, m) {
                (Topic::Shared(n), TeamMessage::Shared(_)) => out.entry(n).or_insert((0, 0)).0 += 1,
                (Topic::Detail(n), TeamMessage::Detail(d)) => {
                    out.entry(n).or_insert((0, 0)).1 += d.line_points.len() as u64
                }
                _ => {}
            }
        }
    }
    out
}

#[test]
fn python_decodes_every_message_of_the_foxglove_copy() {
    let dir = scratch("e2e");
    let input = recorded(&dir);
    let out = dir.join("foxglove.mcap");
    let report = export(&input, &out, &[]);
    let py = python(&out);
    assert_eq!(py["decoded"], py["total"], "{py}");
    assert_eq!(py["total"], report["messages_out"], "{py} {report}");
    assert_eq!(report["kept_original"], true);

    let topics = py["topics"].as_object().unwrap();
    let schemas: std::collections::BTreeSet<&str> = topics.values().map(|t| t["schema"].as_str().unwrap()).collect();
    for name in ["foxglove.SceneUpdate", "foxglove.FrameTransform", "foxglove.PointCloud", "touchline.log.SharedState"]
    {
        assert!(schemas.contains(name), "{schemas:?}");
    }
    // The MSL field: 17 straight lines, the centre circle and four corner arcs, two goals.
    let field = &py["field"];
    assert_eq!((field["segments"].as_u64(), field["arcs"].as_u64()), (Some(17), Some(5)), "{field}");
    assert_eq!((field["line_type"].as_u64(), field["goals"].as_u64()), (Some(2), Some(4)), "{field}");
    assert_eq!(field["log_time"], T0, "{field}");
    assert!(topics["/foxglove/field_points"]["points"].as_u64().unwrap() > 1000);

    // Five robots, each with a scene and a pose per share and its line points.
    let counts = source_counts(&input);
    assert_eq!(counts.len(), 5);
    assert_eq!(py["robots"], serde_json::json!(["robot/1", "robot/2", "robot/3", "robot/4", "robot/5"]));
    for (robot, (shares, points)) in counts {
        let topic = |what: &str| &topics[&format!("/foxglove/robot/{robot}/{what}")];
        assert_eq!(topic("scene")["messages"], shares, "robot {robot}");
        assert_eq!(topic("pose")["messages"], shares, "robot {robot}");
        assert_eq!(topic("pose")["child"], format!("robot_{robot}"));
        assert_eq!(topic("line_points")["points"], points, "robot {robot}");
        assert_eq!(topic("line_points")["frame"], format!("robot_{robot}"));
        assert_eq!(topics[&format!("/robot/{robot}/shared")]["messages"], shares);
        let label = py["labels"][format!("robot/{robot}")].as_str().unwrap();
        assert!(label.starts_with(&format!("{robot} ")), "{label}");
    }

    // Only the Foxglove topics: smaller, and still every message decodes.
    let only = dir.join("only.mcap");
    let report = export(&input, &only, &["--drop-original"]);
    let py = python(&only);
    assert_eq!(py["decoded"], py["total"], "{py}");
    assert!(py["topics"].as_object().unwrap().keys().all(|t| t.starts_with("/foxglove/")), "{py}");
    assert_eq!(report["kept_original"], false);

    // Camera frames become compressed images. (The camera's own channel has
    // no protobuf schema, which the decoder refuses: left out here.)
    let camera = with_camera(&dir);
    let out = dir.join("camera-foxglove.mcap");
    export(&camera, &out, &["--drop-original"]);
    let py = python(&out);
    assert_eq!(py["decoded"], py["total"], "{py}");
    let images = &py["topics"]["/foxglove/camera/robot1"];
    assert_eq!(images["schema"], "foxglove.CompressedImage", "{py}");
    assert_eq!((images["messages"].as_u64(), images["frame"].as_str()), (Some(10), Some("camera_robot1")), "{py}");
    let own = &py["topics"]["/foxglove/robot/1/camera/top"];
    assert_eq!(own["schema"], "foxglove.CompressedImage", "{py}");
    assert_eq!((own["messages"].as_u64(), own["frame"].as_str()), (Some(10), Some("robot_1_camera_top")), "{py}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn export_refuses_to_overwrite_without_force() {
    let dir = scratch("force");
    let input = with_camera(&dir);
    let out = dir.join("out.mcap");
    std::fs::write(&out, b"precious").unwrap();
    let args = ["log", "export", "--foxglove", input.to_str().unwrap(), "-o", out.to_str().unwrap()];
    let refused = touchline(&args);
    assert_eq!(refused.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&refused.stderr).contains("--force"),
        "{}",
        String::from_utf8_lossy(&refused.stderr)
    );
    assert_eq!(std::fs::read(&out).unwrap(), b"precious");
    let forced = touchline(&[&args[..], &["--force"]].concat());
    assert!(forced.status.success(), "{}", String::from_utf8_lossy(&forced.stderr));
    let text = String::from_utf8_lossy(&forced.stdout);
    assert!(text.contains(out.to_str().unwrap()) && text.lines().count() == 1, "{text}");
    // Without --foxglove there is no format: usage.
    let plain = touchline(&["log", "export", input.to_str().unwrap(), "-o", out.to_str().unwrap(), "--force"]);
    assert_eq!(plain.status.code(), Some(2));
    // Onto its own source: usage, and the source is untouched.
    let before = std::fs::read(&input).unwrap();
    let onto =
        touchline(&["log", "export", "--foxglove", input.to_str().unwrap(), "-o", input.to_str().unwrap(), "--force"]);
    assert_eq!(onto.status.code(), Some(2));
    assert_eq!(std::fs::read(&input).unwrap(), before);
    std::fs::remove_dir_all(&dir).unwrap();
}
