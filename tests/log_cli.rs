//! End to end: a headless station with `--log-dir` records what fake robots
//! send on loopback; `log info` reads the merged file; after a `kill -9`,
//! `log recover` rebuilds a valid file that lost at most the last second.

use serde_json::Value;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use touchline_agent::detail::WorldModelDetail;
use touchline_agent::worldstate::SharedState;
use touchline_net::team::TeamSocket;

mod common;
use common::{BIN, Scratch, finish};

/// Robots 1 and 2 sending a share and a detail every 100 ms to `station`
/// until `stop`; returns how many shares each sent.
fn fake_robots(station: SocketAddr, stop: Arc<AtomicBool>) -> std::thread::JoinHandle<u64> {
    std::thread::spawn(move || {
        let mut socket = TeamSocket::bind("127.0.0.1:0".parse().unwrap()).unwrap();
        let mut sent = 0u64;
        let mut cycle = 0u32;
        while !stop.load(Ordering::Relaxed) {
            for id in [1u8, 2] {
                let mut s = SharedState::default();
                s.robot.id = id;
                s.cycle = cycle;
                s.agent_time = f64::from(cycle) * 0.1;
                s.robot.pose.position.x = f64::from(cycle % 90) * 0.1 - 4.5;
                let d = WorldModelDetail { robot: id, agent_time: s.agent_time, ..Default::default() };
                // Nobody listens before the station binds: a refused send is fine.
                let _ = socket.send_shared(&s, &[station]);
                let _ = socket.send_detail(&d, &[station]);
            }
            cycle += 1;
            sent += 1;
            std::thread::sleep(Duration::from_millis(100));
        }
        sent
    })
}

fn touchline(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("run touchline")
}

fn json_of(out: &Output) -> Value {
    assert!(out.status.success(), "{:?}: {}", out.status, String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(text.lines().last().unwrap_or("")).unwrap_or_else(|e| panic!("{e}: {text}"))
}

fn count(info: &Value, topic: &str) -> u64 {
    info["channels"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["topic"] == topic)
        .map_or(0, |c| c["messages"].as_u64().unwrap())
}

fn unix_ns() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).unwrap().as_nanos() as u64
}

fn wait_for(path: &Path, limit: Duration) -> bool {
    let end = Instant::now() + limit;
    while Instant::now() < end {
        if path.exists() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}

#[test]
fn headless_station_logs_everything_it_receives() {
    let scratch = Scratch::new("logcli", 27000);
    let logs = scratch.dir.join("logs");
    let stop = Arc::new(AtomicBool::new(false));
    let robots = fake_robots(scratch.station, stop.clone());
    let station =
        scratch.spawn(&["station", "--headless", "--seconds", "3", "--json", "--log-dir", logs.to_str().unwrap()]);
    let report = finish(station, "station");
    stop.store(true, Ordering::Relaxed);
    robots.join().unwrap();

    let log = &report["log"];
    assert_eq!(log["errors"], 0, "{report}");
    let merged = PathBuf::from(log["merged"].as_str().unwrap_or_else(|| panic!("no merged file: {report}")));
    assert!(merged.file_name().unwrap().to_str().unwrap().starts_with("match-"), "{report}");
    // Merged, the segments are gone.
    let left: Vec<_> = std::fs::read_dir(&logs).unwrap().filter_map(|e| e.ok()).map(|e| e.file_name()).collect();
    assert_eq!(left.len(), 1, "{left:?}");

    let info = json_of(&touchline(&["log", "info", merged.to_str().unwrap(), "--json"]));
    assert_eq!(info["robots"], serde_json::json!([1, 2]), "{info}");
    // Every share and detail the station took is in the log, on its robot's channel.
    for id in ["1", "2"] {
        let heard = report["per_robot"][id]["messages"].as_u64().unwrap();
        assert!(heard >= 10, "{report}");
        assert_eq!(count(&info, &format!("/robot/{id}/shared")), heard, "{info} {report}");
    }
    let details = count(&info, "/robot/1/detail") + count(&info, "/robot/2/detail");
    assert_eq!(details, report["details"].as_u64().unwrap(), "{info} {report}");
    assert_eq!(info["messages"], log["merged_messages"], "{info} {report}");
    assert!(info["duration_s"].as_f64().unwrap() > 1.0, "{info}");

    // Bad usage: status 2.
    assert_eq!(touchline(&["log", "info", scratch.dir.join("nothing.mcap").to_str().unwrap()]).status.code(), Some(2));
    let junk = scratch.dir.join("junk.mcap");
    std::fs::write(&junk, b"not a log").unwrap();
    assert_eq!(touchline(&["log", "info", junk.to_str().unwrap(), "--json"]).status.code(), Some(2));
    assert_eq!(
        touchline(&["log", "recover", scratch.dir.join("none").to_str().unwrap(), "-o", "x.mcap"]).status.code(),
        Some(2)
    );
}

#[test]
fn kill_9_loses_at_most_the_last_second() {
    let scratch = Scratch::new("logkill", 28000);
    let logs = scratch.dir.join("logs");
    let stop = Arc::new(AtomicBool::new(false));
    let robots = fake_robots(scratch.station, stop.clone());
    // No --seconds: it records until it is killed.
    let mut station = scratch.spawn(&["station", "--headless", "--log-dir", logs.to_str().unwrap()]);
    assert!(wait_for(&logs.join("segment-0.mcap"), Duration::from_secs(20)), "the station never recorded");
    std::thread::sleep(Duration::from_millis(2500));
    // SIGKILL to this test's own child only.
    let killed_at = unix_ns();
    station.kill().unwrap();
    let status = station.wait().unwrap();
    assert!(!status.success());
    stop.store(true, Ordering::Relaxed);
    robots.join().unwrap();

    let out = scratch.dir.join("recovered.mcap");
    let report =
        json_of(&touchline(&["log", "recover", logs.to_str().unwrap(), "-o", out.to_str().unwrap(), "--json"]));
    assert_eq!(report["torn_segments"], 1, "{report}");
    let info = json_of(&touchline(&["log", "info", out.to_str().unwrap(), "--json"]));
    assert_eq!(info["messages"], report["messages"], "{info} {report}");
    let last = info["end_ns"].as_u64().unwrap();
    let lost_s = killed_at.saturating_sub(last) as f64 / 1e9;
    assert!(lost_s <= 1.0, "the recovered log ends {lost_s} s before the kill: {info}");
    // Some 2.5 s of both robots at 10 Hz are there, less at most that second.
    assert!(count(&info, "/robot/1/shared") >= 15, "{info}");
}
