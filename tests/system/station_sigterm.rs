//! A headless station told to stop by SIGTERM (as `kill`, a service manager
//! or the monitor would) ends as on a normal exit: it prints its report and
//! merges its log into one match file.

use std::time::{Duration, Instant};
use touchline_agent::worldstate::SharedState;
use touchline_net::team::TeamSocket;

#[path = "../common/mod.rs"]
mod common;
use common::{Scratch, finish};

#[test]
fn sigterm_ends_a_headless_station_with_its_report_and_a_merged_log() {
    let scratch = Scratch::new("sigterm", 29000);
    let logs = scratch.dir.join("logs");
    let station = scratch.spawn(&["station", "--headless", "--json", "--log-dir", logs.to_str().unwrap()]);
    // Robot 1 talks until the station has gone.
    let to = scratch.station;
    let talking = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
    let robot = {
        let talking = talking.clone();
        std::thread::spawn(move || {
            let mut socket = TeamSocket::bind("127.0.0.1:0".parse().unwrap()).unwrap();
            let mut state = SharedState::default();
            state.robot.id = 1;
            while talking.load(std::sync::atomic::Ordering::Relaxed) {
                // Refused before the station listens and after it ends: fine.
                let _ = socket.send_shared(&state, &[to]);
                state.cycle += 1;
                std::thread::sleep(Duration::from_millis(50));
            }
        })
    };
    // The first segment appears with the first record.
    let end = Instant::now() + Duration::from_secs(20);
    while !logs.join("segment-0.mcap").exists() {
        assert!(Instant::now() < end, "the station never started recording");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    // SIGTERM to this test's own child only.
    let sent = std::process::Command::new("kill").arg("-TERM").arg(station.id().to_string()).status().unwrap();
    assert!(sent.success());
    let report = finish(station, "the station");
    talking.store(false, std::sync::atomic::Ordering::Relaxed);
    robot.join().unwrap();
    assert_eq!(report["robots_heard"], serde_json::json!([1]), "{report}");
    let merged = report["log"]["merged"].as_str().unwrap_or_else(|| panic!("no merged log: {report}"));
    assert!(std::path::Path::new(merged).exists(), "{merged}");
    assert_eq!(report["log"]["errors"], 0, "{report}");
}
