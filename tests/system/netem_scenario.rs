//! Issue 8's network scenario: a lossy, late, reordering and duplicating
//! field network (`--netem loss=30%,delay=50,jitter=20,reorder=10%,
//! duplicate=5%` on the agents and the station). The station still shows
//! every robot, marks how stale each got, and decodes everything it gets.

use serde_json::Value;
use std::process::Child;
use std::time::Duration;

#[path = "../common/mod.rs"]
mod common;
use common::{Scratch, finish};

const FAULTS: &str = "loss=30%,delay=50,jitter=20,reorder=10%,duplicate=5%";

#[test]
fn the_station_keeps_every_robot_through_a_bad_network() {
    let scratch = Scratch::new("netem", 45000);
    let listen = 6.0;
    let sim = scratch.spawn(&["sim", "--seconds", "11", "--json"]);
    let agents: Vec<Child> = ["1", "2"]
        .iter()
        .map(|r| scratch.spawn(&["agent", "--robot", r, "--seconds", "10.5", "--json", "--netem", FAULTS]))
        .collect();
    std::thread::sleep(Duration::from_millis(2500));
    let station =
        scratch.spawn(&["station", "--headless", "--seconds", &listen.to_string(), "--json", "--netem", FAULTS]);

    let report = finish(station, "station");
    let agent_reports: Vec<Value> =
        agents.into_iter().enumerate().map(|(i, a)| finish(a, &format!("agent {}", i + 1))).collect();
    finish(sim, "sim");

    assert_eq!(report["robots_heard"], serde_json::json!([1, 2]), "{report}");
    assert_eq!(report["decode_errors"], 0, "{report}");
    // Shares at 10 Hz; 30 % lost and 5 % doubled leaves about 73 %.
    let expected = listen * 10.0;
    let share_period_ms = 100.0;
    for id in ["1", "2"] {
        let robot = &report["per_robot"][id];
        let heard = robot["messages"].as_f64().unwrap();
        assert!(heard >= 0.45 * expected && heard <= expected * 1.2, "robot {id}: {heard} of {expected}: {report}");
        // Lost shares show as staleness beyond the share period, but the robot is never lost for long.
        let stale = robot["max_staleness_ms"].as_f64().unwrap();
        assert!(stale > 1.5 * share_period_ms && stale < 2000.0, "robot {id}: staleness {stale} ms: {report}");
        eprintln!("robot {id}: {heard} of {expected} shares heard, stalest {stale:.0} ms");
    }
    for a in &agent_reports {
        assert_eq!(a["team_decode_errors"], 0, "{a}");
        // The team mate's shares got through too, for all the faults.
        assert!(a["team_messages_received"].as_u64().unwrap() > 0, "{a}");
        assert!(a["cycles"].as_u64().unwrap() > 100, "{a}");
    }
    let leftovers = touchline_net::rtdb::leftover_service_files(&scratch.domain);
    assert!(leftovers.is_empty(), "iceoryx2 files left behind: {leftovers:?}");
}
