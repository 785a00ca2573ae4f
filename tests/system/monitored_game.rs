//! A monitored game between two teams (issue 19): the referee simulator
//! plays a compressed HSL game on a loopback host of its own, two
//! Touchline agents of team 1 answer it, a scripted stand-in for team 2
//! (another team's robots: nothing but return packets) answers it too, and
//! the station, as the league's monitor, shows every robot of both teams
//! from the status packets the GameController forwards.
//!
//! The referee binds 127.0.0.93 (returns on 3939, monitor requests on
//! 3636) and the station's monitor 127.0.0.94 (3838 and 3940): the league's
//! own ports, on addresses no other test uses.

use serde_json::Value;
use std::net::UdpSocket;
use std::process::Child;
use std::time::{Duration, Instant};
use touchline_net::referee::gamecontroller::{ReturnPacket, encode_return};

#[path = "../common/mod.rs"]
mod common;
use common::{Scratch, finish, free_udp_port, sigterm};

const GAMECONTROLLER_HOST: &str = "127.0.0.93";
const MONITOR_HOST: &str = "127.0.0.94";
/// The stand-in's team and robots.
const OTHER_TEAM: u8 = 2;
const OTHER_PLAYERS: u8 = 4;

#[test]
fn the_monitor_shows_both_teams_of_a_game_touchline_agents_and_another_teams_robots() {
    let scratch = Scratch::new("monitored", 37000);
    let ports = [free_udp_port(), free_udp_port()];
    let sim = scratch.spawn(&["sim", "--seconds", "120", "--json"]);
    let agents: Vec<Child> = [1, 2]
        .iter()
        .zip(ports)
        .map(|(r, p)| {
            let listen = format!("127.0.0.1:{p}");
            let robot = r.to_string();
            let args = ["agent", "--robot", &robot, "--gamecontroller", &listen, "--gc-league", "hsl"];
            scratch.spawn(&[&args[..], &["--seconds", "120", "--json"]].concat())
        })
        .collect();
    let config = touchline_net::referee::league_monitor::BUILTIN_PARAMS
        .replace("control_bind = \"127.0.0.1:3838\"", &format!("control_bind = \"{MONITOR_HOST}:3838\""))
        .replace("status_bind = \"127.0.0.1:3940\"", &format!("status_bind = \"{MONITOR_HOST}:3940\""))
        .replace("request_period = 2.0", "request_period = 0.5");
    let config_path = scratch.dir.join("league_monitor.toml");
    std::fs::write(&config_path, config).unwrap();
    let station = scratch.spawn(&[
        "station",
        "--headless",
        "--seconds",
        "30",
        "--json",
        "--monitor",
        GAMECONTROLLER_HOST,
        "--monitor-config",
        config_path.to_str().unwrap(),
    ]);
    std::thread::sleep(Duration::from_millis(1000));
    let to = format!("127.0.0.1:{},127.0.0.1:{}", ports[0], ports[1]);
    let bind = format!("{GAMECONTROLLER_HOST}:3939");
    let args = ["referee", "serve", "--league", "hsl", "--fast", "--to", &to, "--bind", &bind];
    let gc = scratch.spawn(&[&args[..], &["--seconds", "25", "--json"]].concat());

    // The other team: four robots, each a return packet a second to port
    // 3939 of the GameController's host, from a socket of its own.
    let robots: Vec<UdpSocket> = (0..OTHER_PLAYERS).map(|_| UdpSocket::bind("127.0.0.1:0").unwrap()).collect();
    let end = Instant::now() + Duration::from_secs(20);
    let mut sent = 0;
    while Instant::now() < end {
        for (i, s) in robots.iter().enumerate() {
            let player = i as u8 + 1;
            let p = ReturnPacket {
                player_number: player,
                team_number: OTHER_TEAM,
                fallen: player == 4,
                pose: [1000.0 * f32::from(player), -500.0, 3.1],
                ball_age: 1.5,
                ball: [700.0, 0.0],
            };
            // Nobody listens before the referee starts: that is the other team's business.
            if s.send_to(&encode_return(&p), &bind).is_ok() {
                sent += 1;
            }
        }
        std::thread::sleep(Duration::from_secs(1));
    }
    let gc = finish(gc, "referee");
    let report = finish(station, "station");
    for c in agents.iter().chain([&sim]) {
        sigterm(c);
    }
    for (i, a) in agents.into_iter().enumerate() {
        let _ = finish(a, &format!("agent {}", i + 1));
    }
    let _ = finish(sim, "sim");
    eprintln!("referee: {gc}");
    let m = &report["monitor"];
    eprintln!("monitor: {m}");

    // The referee registered the station and forwarded both teams' returns.
    assert_eq!(gc["monitors"], serde_json::json!([MONITOR_HOST]), "{gc}");
    assert!(gc["monitor_status_forwarded"].as_u64().unwrap() >= 20, "{gc}");
    assert!(gc["monitor_control_sent"].as_u64().unwrap() >= 20, "{gc}");
    let teams: Vec<u64> = gc["robots"].as_array().unwrap().iter().map(|r| r["team_number"].as_u64().unwrap()).collect();
    assert_eq!(teams, vec![1, 1, 2, 2, 2, 2], "{gc}");
    assert!(sent > 40);

    // The station shows every robot of both teams, and the game.
    assert_eq!(m["robots_heard"]["1"], serde_json::json!([1, 2]), "{m}");
    assert_eq!(m["robots_heard"]["2"], serde_json::json!([1, 2, 3, 4]), "{m}");
    assert_eq!(m["game"]["version"], 20, "{m}");
    assert_eq!(m["decode_errors"], 0, "{m}");
    assert!(m["control_packets"].as_u64().unwrap() > 20, "{m}");
    let robots = m["robots"].as_array().unwrap();
    // From a robot's first return packet reaching the GameController to the
    // station's first picture holding it, on the clock both processes share.
    let first_return: Vec<(u64, u64, f64)> = gc["robots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["team_number"].as_u64().unwrap(),
                r["player_number"].as_u64().unwrap(),
                r["first_unix_us"].as_f64().unwrap() / 1e6,
            )
        })
        .collect();
    let mut worst: f64 = 0.0;
    for r in robots {
        let key = (r["team"].as_u64().unwrap(), r["player"].as_u64().unwrap());
        let (_, _, first) =
            first_return.iter().find(|(t, p, _)| (*t, *p) == key).expect("a robot the referee never heard");
        let latency_ms = (r["first_shown_s"].as_f64().unwrap() - first) * 1000.0;
        eprintln!(
            "monitored game: team {} robot {}: shown {latency_ms:.1} ms after its first return packet reached the GameController",
            key.0, key.1
        );
        assert!(latency_ms.is_finite(), "{r}");
        worst = worst.max(latency_ms);
    }
    let fallen: Vec<&Value> = robots.iter().filter(|r| r["fallen"] == true).collect();
    assert_eq!(fallen.len(), 1, "{m}");
    assert_eq!((fallen[0]["team"].as_u64(), fallen[0]["player"].as_u64()), (Some(2), Some(4)));
    eprintln!(
        "monitored game: {} robots of 2 teams shown, each within {worst:.1} ms of its first return packet (target 1000 ms)",
        robots.len()
    );
    let leftovers = touchline_net::rtdb::leftover_service_files(&scratch.domain);
    assert!(leftovers.is_empty(), "iceoryx2 files left behind: {leftovers:?}");
}
