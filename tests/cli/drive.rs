//! The headless cursor end to end: `touchline sim` and `touchline agent` as
//! processes, `touchline drive` sending signed cursor commands over the team
//! network; with a wrong key the robot takes none of them.

use serde_json::Value;
use std::time::Duration;

#[path = "../common/mod.rs"]
mod common;
use common::{Scratch, finish};

/// A team whose robots stand still on their own (switched off), so that
/// any motion is the cursor's.
fn still_team(scratch: &Scratch) {
    let agent = include_str!("../../assets/agent/msl.toml").replace("start_running = true", "start_running = false");
    std::fs::write(scratch.dir.join("agent.toml"), agent).unwrap();
    let path = scratch.dir.join("team.toml");
    let team =
        std::fs::read_to_string(&path).unwrap().replacen("\n\n[network]", "\nagent = \"agent.toml\"\n\n[network]", 1);
    assert!(team.contains("agent = "));
    std::fs::write(path, team).unwrap();
}

fn drive(scratch: &Scratch, extra: &[&str]) -> Value {
    let mut args = vec!["drive", "--robot", "1", "--vx", "0.5", "--json"];
    args.extend_from_slice(extra);
    finish(scratch.spawn(&args), "drive")
}

#[test]
fn a_signed_cursor_drives_the_robot_and_a_forged_one_does_not() {
    let scratch = Scratch::new("drive", 41000);
    still_team(&scratch);
    let sim = scratch.spawn(&["sim", "--seconds", "25", "--json"]);
    let agent = scratch.spawn(&["agent", "--robot", "1", "--seconds", "24", "--json"]);
    std::thread::sleep(Duration::from_millis(1500));

    let forged = drive(&scratch, &["--seconds", "1.5", "--key", &"77".repeat(32)]);
    assert!(forged["commands_sent"].as_u64().unwrap() > 20, "{forged}");
    assert_eq!(forged["commands_accepted"], 0, "{forged}");
    assert!(forged["moved_m"].as_f64().unwrap() < 0.02, "{forged}");
    assert_eq!(forged["latency_samples"], 0, "{forged}");
    assert!(forged["stop_latency_ms"].is_null(), "a robot that took nothing has nothing to stop: {forged}");

    let signed = drive(&scratch, &["--seconds", "2"]);
    let sent = signed["commands_sent"].as_u64().unwrap();
    let accepted = signed["commands_accepted"].as_u64().unwrap();
    // Loopback loses nothing, but allow a datagram or two.
    assert!(sent > 50 && accepted + 3 >= sent && accepted <= sent, "{signed}");
    // 0.5 m/s for 2 s, less the start from rest, plus the coasting.
    let moved = signed["moved_m"].as_f64().unwrap();
    assert!((0.7..1.3).contains(&moved), "{signed}");
    assert!(signed["latency_samples"].as_u64().unwrap() > 10, "{signed}");
    // Timing on a shared machine: sanity bounds here, the figures in the report.
    let p99 = signed["latency_ms_p99"].as_f64().unwrap();
    assert!(p99 > 0.0 && p99 < 200.0, "{signed}");
    // The dead-man stop holds it no sooner than its time, and it stops.
    let deadman = signed["deadman_latency_ms"].as_f64().unwrap();
    let deadman_ms = touchline_agent::remote::cursor::CursorParams::builtin().deadman_s * 1000.0;
    assert!((deadman_ms..deadman_ms + 1200.0).contains(&deadman), "{signed}");
    assert!(signed["stop_latency_ms"].as_f64().unwrap() < 2000.0, "{signed}");

    eprintln!("forged: {forged}\nsigned: {signed}");
    let report = finish(agent, "agent");
    assert!(report["commands"]["rejected"].as_u64().unwrap() >= forged["commands_sent"].as_u64().unwrap(), "{report}");
    assert_eq!(report["cursor_taken"].as_u64().unwrap(), accepted, "{report}");
    finish(sim, "sim");
}
