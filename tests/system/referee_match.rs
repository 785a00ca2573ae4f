//! End to end under a referee, as separate processes on loopback: the MSL
//! RefBox calling the simulated game and relayed by the station to the
//! agents, and the SPL GameController talking to each agent directly.

use serde_json::Value;
use std::process::Child;
use std::time::Duration;

#[path = "../common/mod.rs"]
mod common;
use common::{Scratch, finish, free_udp_port, sigterm};

/// A loopback port nobody uses right now.
fn free_tcp_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn msl_refbox_calls_the_game_through_sim_and_station() {
    let scratch = Scratch::new("refbox", 27000);
    let port = free_tcp_port().to_string();
    let refbox = format!("127.0.0.1:{port}");
    // The built-in script (13.5 s) starts when both the simulator and the station are connected.
    let referee = scratch.spawn(&[
        "referee",
        "serve",
        "--league",
        "msl",
        "--port",
        &port,
        "--wait-clients",
        "2",
        "--seconds",
        "21",
        "--json",
    ]);
    std::thread::sleep(Duration::from_millis(300));
    let sim = scratch.spawn(&["sim", "--refbox", &refbox, "--seconds", "20", "--json"]);
    let agents: Vec<Child> =
        ["1", "2"].iter().map(|r| scratch.spawn(&["agent", "--robot", r, "--seconds", "19.5", "--json"])).collect();
    std::thread::sleep(Duration::from_millis(1000));
    let station = scratch.spawn(&["station", "--headless", "--refbox", &refbox, "--seconds", "17.5", "--json"]);

    let station = finish(station, "station");
    let agents: Vec<Value> =
        agents.into_iter().enumerate().map(|(i, a)| finish(a, &format!("agent {}", i + 1))).collect();
    let sim = finish(sim, "sim");
    let referee = finish(referee, "referee");

    eprintln!("referee: {referee}\nstation refbox: {}\nsim refbox: {}", station["refbox"], sim["refbox"]);
    for a in &agents {
        eprintln!("agent {}: {}", a["robot"], a["referee"]);
    }
    // Every command went out to both clients and the station relayed each.
    let sent = referee["commands_sent"].as_array().unwrap();
    assert_eq!(sent.len(), 17, "{referee}");
    assert!(sent.iter().all(|c| c["clients"] == 2), "{referee}");
    let rb = &station["refbox"];
    assert_eq!(rb["commands_received"], 17, "{station}");
    assert_eq!(rb["commands_relayed"], 17, "{station}");
    assert_eq!(rb["errors"], 0, "{station}");
    assert_eq!(sim["refbox"]["commands_applied"], 17, "{sim}");
    // The game ended stopped, as the RefBox said.
    assert!(f(&referee["worldstate_rate_hz"]) >= 9.0, "{referee}");
    assert_eq!(referee["robots_seen"], serde_json::json!([1, 2]), "{referee}");
    assert!(f(&rb["worldstates_sent"]) >= 9.0 * 15.0, "{station}");

    let mut fastest_in_play: f64 = 0.0;
    for (i, a) in agents.iter().enumerate() {
        let r = &a["referee"];
        assert!(f(&r["cycles_from_relay"]) > 100.0, "agent {}: {a}", i + 1);
        assert_eq!(r["relays_ignored"], 0, "{a}");
        // Stopped robots stand still.
        assert!(f(&r["phases"]["Stop"]["speed_p50"]) < 0.05, "agent {} moved while stopped: {a}", i + 1);
        fastest_in_play = fastest_in_play.max(f(&r["phases"]["Play"]["speed_max"]));
    }
    assert!(fastest_in_play > 0.3, "nobody moved in play: {agents:?}");
    // The yellow card was for robot 2 only.
    let roles = |i: usize| agents[i]["referee"]["roles_seen"].as_array().unwrap().clone();
    assert!(roles(1).contains(&Value::from("Penalized")), "{}", agents[1]);
    assert!(!roles(0).contains(&Value::from("Penalized")), "{}", agents[0]);
    assert!(f(&agents[1]["referee"]["penalized_cycles"]) > 0.0, "{}", agents[1]);

    let leftovers = touchline_net::rtdb::leftover_service_files(&scratch.domain);
    assert!(leftovers.is_empty(), "iceoryx2 files left behind: {leftovers:?}");
}

/// p-quantile of `v` (nearest rank), ms.
fn quantile_ms(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(((v.len() as f64 * q).ceil() as usize).saturating_sub(1)).copied().unwrap_or(f64::NAN)
}

/// Runs a compressed game of `league` (and `version`) with two agents: the
/// referee simulator sends from a free port on a loopback host of this
/// test's own and reads return packets on that host's port 3939, as a real
/// GameController does; the agents learn its host from the control packets.
/// Returns the referee's and the agents' reports.
fn gamecontroller_game(name: &str, base: u16, league: &str, version: &str, host: &str) -> (Value, Vec<Value>) {
    let scratch = Scratch::new(name, base);
    let ports = [free_udp_port(), free_udp_port()];
    // Bounded, in case the test fails before it stops them.
    let sim = scratch.spawn(&["sim", "--seconds", "120", "--json"]);
    let agents: Vec<Child> = [1, 2]
        .iter()
        .zip(ports)
        .map(|(r, p)| {
            let listen = format!("127.0.0.1:{p}");
            scratch.spawn(&[
                "agent",
                "--robot",
                &r.to_string(),
                "--gamecontroller",
                &listen,
                "--gc-league",
                league,
                "--seconds",
                "120",
                "--json",
            ])
        })
        .collect();
    std::thread::sleep(Duration::from_millis(1000));
    let to = format!("127.0.0.1:{},127.0.0.1:{}", ports[0], ports[1]);
    let bind = format!("{host}:3939");
    let gc = scratch.spawn(&[
        "referee",
        "serve",
        "--league",
        league,
        "--gc-version",
        version,
        "--fast",
        "--to",
        &to,
        "--bind",
        &bind,
        "--seconds",
        "90",
        "--json",
    ]);
    let gc = finish(gc, "referee");
    for c in agents.iter().chain([&sim]) {
        sigterm(c);
    }
    let agents: Vec<Value> =
        agents.into_iter().enumerate().map(|(i, a)| finish(a, &format!("agent {}", i + 1))).collect();
    let _ = finish(sim, "sim");
    eprintln!("gamecontroller: {gc}");
    for a in &agents {
        eprintln!("agent {}: {} {}", a["robot"], a["gamecontroller"], a["referee"]);
    }
    let leftovers = touchline_net::rtdb::leftover_service_files(&scratch.domain);
    assert!(leftovers.is_empty(), "iceoryx2 files left behind: {leftovers:?}");

    assert_eq!(gc["game_over"], true, "{gc}");
    assert_eq!(gc["returns_rejected"], 0, "{gc}");
    // Every return packet reached port 3939, at 1 Hz from each robot.
    let robots = gc["robots"].as_array().unwrap();
    assert_eq!(robots.len(), 2, "{gc}");
    for (r, a) in robots.iter().zip(&agents) {
        assert_eq!(r["team_number"], 1, "{gc}");
        let rate = f(&r["rate_hz"]);
        assert!((0.8..=1.2).contains(&rate), "return packets at {rate} Hz: {gc}");
        assert_eq!(a["gamecontroller"]["returns_to"], Value::from(bind.clone()), "{a}");
        let sent = f(&a["gamecontroller"]["returns_sent"]);
        // Those sent while the referee listened all arrived; the last ones went after it stopped.
        assert!(f(&r["count"]) >= sent - 3.0 && f(&r["count"]) <= sent, "{r} {a}");
        eprintln!(
            "{league} v{version} robot {}: {} return packets received on 3939 in {:.1} s, {:.0} expected at 1 Hz",
            r["player_number"],
            r["count"],
            f(&gc["seconds"]),
            f(&gc["seconds"]).floor()
        );
    }
    // From the packet that changed the game to the agent's change of state.
    let sent: Vec<(u64, f64)> = gc["changes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c["packet_number"].as_u64().unwrap(), f(&c["sent_unix_us"])))
        .collect();
    let (mut heard_ms, mut acted_ms) = (Vec::new(), Vec::new());
    for a in &agents {
        for c in a["gamecontroller"]["changes"].as_array().unwrap() {
            let (n, heard) = (c["packet_number"].as_u64().unwrap(), f(&c["heard_unix_us"]));
            // The latest send of that packet number before the robot heard it.
            let Some(t) =
                sent.iter().filter(|(m, t)| *m == n && *t <= heard + 1000.0).map(|(_, t)| *t).reduce(f64::max)
            else {
                continue;
            };
            heard_ms.push((heard - t) / 1000.0);
            if let Some(acted) = c["acted_unix_us"].as_f64() {
                acted_ms.push((acted - t) / 1000.0);
            }
        }
    }
    assert!(heard_ms.len() >= 10, "{heard_ms:?}");
    eprintln!(
        "{league} v{version}: GameController packet to the agent's new call, {} changes: p50 {:.2} ms, p99 {:.2} ms; \
         to the end of the first agent cycle under it: p50 {:.1} ms, p99 {:.1} ms",
        heard_ms.len(),
        quantile_ms(&mut heard_ms, 0.5),
        quantile_ms(&mut heard_ms, 0.99),
        quantile_ms(&mut acted_ms, 0.5),
        quantile_ms(&mut acted_ms, 0.99)
    );
    (gc, agents)
}

#[test]
fn spl_gamecontroller_reaches_each_agent_and_hears_its_returns() {
    let (gc, agents) = gamecontroller_game("gamectl", 29000, "spl", "18", "127.0.0.91");
    let states = ["INITIAL", "STANDBY", "READY", "SET", "PLAYING", "FINISHED"];
    for (i, a) in agents.iter().enumerate() {
        let g = &a["gamecontroller"];
        let seen = g["states_seen"].as_array().unwrap();
        for s in states {
            assert!(seen.contains(&Value::from(s)), "agent {} never saw {s}: {a}", i + 1);
        }
        assert_eq!((g["rejected"].as_u64(), g["foreign_packets"].as_u64()), (Some(0), Some(0)), "{a}");
        assert_eq!(g["versions_heard"], serde_json::json!([18]), "{a}");
        assert!(f(&g["penalized_cycles"]) > 0.0, "agent {} was never penalised: {a}", i + 1);
        assert!(f(&a["referee"]["cycles_from_gamecontroller"]) > 100.0, "{a}");
        assert!(f(&g["returns_sent"]) >= 0.8 * f(&gc["seconds"]) - 2.0, "{a} {gc}");
        // An SPL robot shares within the league's 128-byte team message.
        let m = &a["team_messages"];
        assert_eq!(m["limit_bytes"], 128, "{a}");
        assert!(f(&m["largest_bytes"]) > 0.0 && f(&m["largest_bytes"]) <= 128.0, "{a}");
    }
}

#[test]
fn hsl_gamecontroller_plays_a_whole_game_with_its_agents() {
    let (gc, agents) = gamecontroller_game("hslgame", 33000, "hsl", "20", "127.0.0.92");
    assert_eq!(gc["version"], 20, "{gc}");
    assert!(f(&gc["stopped_packets"]) > 0.0, "{gc}");
    assert!(gc["game_phases_sent"].as_array().unwrap().contains(&Value::from("PENALTY_SHOOT_OUT")), "{gc}");
    assert!(!gc["sent_off"].as_array().unwrap().is_empty(), "{gc}");
    for a in &agents {
        let g = &a["gamecontroller"];
        let seen = g["states_seen"].as_array().unwrap();
        for s in ["INITIAL", "READY", "SET", "PLAYING", "FINISHED"] {
            assert!(seen.contains(&Value::from(s)), "never saw {s}: {a}");
        }
        assert!(!seen.contains(&Value::from("STANDBY")), "{a}");
        assert_eq!(g["versions_heard"], serde_json::json!([20]), "{a}");
        assert_eq!(g["rejected"], 0, "{a}");
        // The HSL's team message: 512 bytes at most.
        assert_eq!(a["team_messages"]["limit_bytes"], 512, "{a}");
    }
}

#[test]
fn bad_referee_arguments_are_usage_errors_naming_the_fault() {
    let scratch = Scratch::new("refbad", 31000);
    let script = scratch.dir.join("script.toml");
    std::fs::write(&script, "[[command]]\nat = 1.0\ncommand = \"OFFSIDE\"\n").unwrap();
    let script = script.display().to_string();
    let out = scratch.spawn(&["referee", "serve", "--league", "msl", "--script", &script]).wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("script.toml") && stderr.contains("OFFSIDE"), "{stderr}");
    for args in [
        &["sim", "--refbox", "not-an-address", "--seconds", "1"][..],
        // The simulator's only network link is the RefBox's.
        &["sim", "--netem", "loss=30%", "--seconds", "1"][..],
        &["sim", "--refbox", "", "--netem", "loss=lots", "--seconds", "1"][..],
        &["agent", "--robot", "1", "--gamecontroller", "300.0.0.1:1", "--seconds", "1"][..],
        &["referee", "serve", "--league", "spl", "--to", "10.1.2.3:3838", "--seconds", "1"][..],
        // Each league's GameController speaks its own versions.
        &["referee", "serve", "--league", "spl", "--gc-version", "20", "--seconds", "1"][..],
        &["referee", "serve", "--league", "hsl", "--gc-version", "18", "--seconds", "1"][..],
    ] {
        let out = scratch.spawn(args).wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    }
}
