//! End to end: `touchline sim`, two `touchline agent`s and a headless
//! `touchline station` as separate processes on loopback.

use serde_json::Value;
use std::process::{Child, Command};
use std::time::Duration;

#[path = "../common/mod.rs"]
mod common;
use common::{BIN, Scratch, finish};

#[test]
fn sim_agents_and_station_as_processes() {
    let scratch = Scratch::new("e2e", 21000);
    let listen = 5.0;
    let sim = scratch.spawn(&["sim", "--seconds", "10", "--json"]);
    let agents: Vec<Child> =
        ["1", "2"].iter().map(|r| scratch.spawn(&["agent", "--robot", r, "--seconds", "9.5", "--json"])).collect();
    // The station listens while everyone is up and running.
    std::thread::sleep(Duration::from_millis(2000));
    let station = scratch.spawn(&["station", "--headless", "--seconds", &listen.to_string(), "--json"]);

    let report = finish(station, "station");
    let agent_reports: Vec<Value> =
        agents.into_iter().enumerate().map(|(i, a)| finish(a, &format!("agent {}", i + 1))).collect();
    let sim_report = finish(sim, "sim");

    assert_eq!(report["robots_heard"], serde_json::json!([1, 2]), "{report}");
    assert_eq!(report["decode_errors"], 0, "{report}");
    // Each robot also sends its world-model detail with every share.
    assert!(report["details"].as_f64().unwrap() >= 0.9 * report["messages"].as_f64().unwrap(), "{report}");
    let share_rate = 10.0;
    let expected = listen * share_rate;
    let mut most_moved: f64 = 0.0;
    for id in ["1", "2"] {
        let robot = &report["per_robot"][id];
        let heard = robot["messages"].as_f64().unwrap();
        assert!(heard >= 0.9 * expected, "robot {id}: {heard} of {expected} expected messages: {report}");
        assert!(robot["last_cycle"].as_u64().unwrap() > 100, "robot {id} is not cycling: {report}");
        let first = robot["first_pose"].as_array().unwrap();
        let last = robot["last_pose"].as_array().unwrap();
        let moved = (0..2).map(|k| (first[k].as_f64().unwrap() - last[k].as_f64().unwrap()).abs()).fold(0.0, f64::max);
        most_moved = most_moved.max(moved);
    }
    // The goalkeeper may rightly stand on its line; the field player plays.
    assert!(most_moved > 0.3, "no robot moved: {report}");
    for a in &agent_reports {
        assert!(a["cycles"].as_u64().unwrap() > 100, "{a}");
        assert_eq!(a["team_decode_errors"], 0, "{a}");
        // The robots check the station's signatures; nothing of theirs was refused.
        assert_eq!(a["commands"]["rejected"], 0, "{a}");
    }
    assert!(sim_report["commands_received"].as_u64().unwrap() > 100, "{sim_report}");
    let leftovers = touchline_net::rtdb::leftover_service_files(&scratch.domain);
    assert!(leftovers.is_empty(), "iceoryx2 files left behind: {leftovers:?}");
}

#[test]
fn bad_config_exits_with_status_2_and_names_the_file() {
    let scratch = Scratch::new("badcfg", 23000);
    let path = scratch.dir.join("team.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace("robots = [1, 2]", "robots = \"all\"");
    std::fs::write(&path, text).unwrap();
    let out = scratch.spawn(&["sim", "--seconds", "1"]).wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("team.toml:4:"), "{stderr}");
}

#[test]
fn unknown_subcommand_is_a_usage_error() {
    let out = Command::new(BIN).arg("frobnicate").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// A robot's processes run until they are told to stop: SIGTERM (what
/// `kill` and process supervisors send) ends them cleanly, with their
/// shared-memory services removed.
#[test]
fn sigterm_stops_sim_and_agent_cleanly() {
    let scratch = Scratch::new("sigterm", 25000);
    let sim = scratch.spawn(&["sim", "--json"]);
    let agent = scratch.spawn(&["agent", "--robot", "1", "--json"]);
    std::thread::sleep(Duration::from_millis(1500));
    for child in [&sim, &agent] {
        let status = Command::new("kill").arg("-TERM").arg(child.id().to_string()).status().unwrap();
        assert!(status.success());
    }
    let agent_report = finish(agent, "agent");
    let sim_report = finish(sim, "sim");
    assert_eq!(agent_report["interrupted"], true, "{agent_report}");
    assert_eq!(sim_report["interrupted"], true, "{sim_report}");
    assert!(agent_report["cycles"].as_u64().unwrap() > 0, "{agent_report}");
    let leftovers = touchline_net::rtdb::leftover_service_files(&scratch.domain);
    assert!(leftovers.is_empty(), "iceoryx2 files left behind: {leftovers:?}");
}

/// A long-running command says on stderr what it serves or joins, and an
/// agent that never heard its body says so (issue 20).
#[test]
fn sim_and_agent_say_what_they_serve_and_a_lonely_agent_warns() {
    let scratch = Scratch::new("startline", 39000);
    let agent = scratch.spawn(&["agent", "--robot", "1", "--seconds", "1", "--json"]).wait_with_output().unwrap();
    assert!(agent.status.success());
    let stderr = String::from_utf8_lossy(&agent.stderr);
    assert!(stderr.contains("agent: robot 1 of team 1") && stderr.contains(&scratch.domain), "{stderr}");
    assert!(stderr.contains("warning: no sensor frame arrived"), "{stderr}");
    let sim = scratch.spawn(&["sim", "--seconds", "1", "--json"]).wait_with_output().unwrap();
    assert!(sim.status.success());
    let stderr = String::from_utf8_lossy(&sim.stderr);
    assert!(stderr.contains("sim: msl world") && stderr.contains("[1, 2]"), "{stderr}");
    let leftovers = touchline_net::rtdb::leftover_service_files(&scratch.domain);
    assert!(leftovers.is_empty(), "iceoryx2 files left behind: {leftovers:?}");
}
