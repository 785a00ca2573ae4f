//! The league monitor end to end (DESIGN.md "GameController monitor side",
//! issue 19): `touchline station --headless --monitor` as a process, and a
//! scripted GameController stand-in (the referee simulator's
//! `MonitorService` plus raw sockets) that takes its request, sends it the
//! control packets, forwards the status packets of two teams' robots and
//! sends team messages to one team's port. The station shows every robot of
//! both teams, counts what is bad, and its log replays the same picture.
//!
//! The figure, each robot's latency from its first status packet forwarded
//! to the station's first picture holding it (the target: within 1 s), is
//! printed to stderr (`--nocapture`), measured on the wall clock of this
//! machine, which both processes share.

use serde_json::Value;
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::net::{Ipv4Addr, SocketAddr, UdpSocket};
use std::sync::mpsc::channel;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};
use touchline_net::referee::gamecontroller::{
    Colour, ControlPacket, GamePhase, GcVersion, MAX_PLAYERS, Penalty, ReturnPacket, RobotInfo, SetPlay, State,
    TeamInfo, encode_control, encode_return,
};
use touchline_net::referee::league_monitor::LeagueMonitorParams;
use touchline_net::referee::monitor_service::{MonitorService, MonitorServiceParams};

#[path = "../common/mod.rs"]
mod common;
use common::{Scratch, finish};

/// Longest any wait here lasts; only that long when something is broken.
const PATIENCE: Duration = Duration::from_secs(30);
const LISTEN_S: f64 = 5.0;
const TEAMS: [u8; 2] = [5, 12];
const PLAYERS: u8 = 5;
/// Status packets of each robot every this long (the league allows 0.5–2 Hz; faster keeps the test short).
const STATUS_PERIOD: Duration = Duration::from_millis(200);
const CONTROL_PERIOD: Duration = Duration::from_millis(500);
const TEAM_MESSAGE_SIZES: [usize; 3] = [100, 480, 300];

fn unix_s() -> f64 {
    SystemTime::now().duration_since(UNIX_EPOCH).unwrap().as_secs_f64()
}

/// Team 5 against team 12, playing; robot 3 of team 12 out for pushing.
fn control(packet_number: u8) -> ControlPacket {
    let v = GcVersion::V20;
    let team = |team_number, colour| TeamInfo {
        team_number,
        field_player_colour: colour,
        goalkeeper_colour: Colour::YELLOW,
        goalkeeper: 1,
        score: 0,
        penalty_shot: 0,
        single_shots: 0,
        message_budget: 11_000 + u16::from(team_number),
        players: [RobotInfo::new(Penalty::NONE, 0, v); MAX_PLAYERS],
    };
    let mut away = team(12, Colour::RED);
    away.players[2] = RobotInfo::new(Penalty::PUSHING, 30, v);
    ControlPacket {
        version: v,
        packet_number,
        players_per_team: PLAYERS,
        competition_phase: None,
        competition_type: 0,
        stopped: Some(false),
        game_phase: GamePhase::NORMAL,
        state: State::PLAYING,
        set_play: SetPlay::NONE,
        first_half: true,
        kicking_team: Some(5),
        secs_remaining: 600,
        secondary_time: 0,
        teams: [team(5, Colour::BLUE), away],
    }
}

/// A return packet written byte by byte from the league's layout (DESIGN.md
/// "SPL GameController"), not through Touchline's encoder: "RGrt", version
/// 4, player, team, fallen, pose[3], ball age, ball[2], little-endian f32s.
fn raw_return(team: u8, player: u8) -> Vec<u8> {
    let mut b = b"RGrt".to_vec();
    b.extend_from_slice(&[4, player, team, 0]);
    for v in [-1000.0f32 * f32::from(player), 250.0, 3.0, 0.5, 400.0, -50.0] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b
}

fn encoded_return(team: u8, player: u8) -> Vec<u8> {
    let p = ReturnPacket {
        player_number: player,
        team_number: team,
        fallen: player == 2,
        pose: [500.0 * f32::from(player), -300.0, -0.5],
        ball_age: -1.0,
        ball: [0.0; 2],
    };
    encode_return(&p).to_vec()
}

/// The address after `label` in the station's line "… control packets on A, status packets on B, team 5 messages on C".
fn addr_after(line: &str, label: &str) -> SocketAddr {
    let rest = &line[line.find(label).unwrap_or_else(|| panic!("no {label:?} in {line:?}")) + label.len()..];
    let end = rest.find([',', ' ']).unwrap_or(rest.len());
    rest[..end].parse().unwrap_or_else(|e| panic!("{label} {rest:?}: {e}"))
}

#[test]
fn the_station_shows_every_robot_of_both_teams_from_the_gamecontroller() {
    let scratch = Scratch::new("leaguemon", 35000);
    let mut service = MonitorService::bind(&MonitorServiceParams {
        bind: "127.0.0.1:0".parse().unwrap(),
        ..LeagueMonitorParams::builtin().service
    })
    .unwrap();
    let gc = service.local_addr().unwrap();
    // Free ports on loopback, and requests often, so the stand-in is found at once.
    let config = touchline_net::referee::league_monitor::BUILTIN_PARAMS
        .replace("control_bind = \"127.0.0.1:3838\"", "control_bind = \"127.0.0.1:0\"")
        .replace("status_bind = \"127.0.0.1:3940\"", "status_bind = \"127.0.0.1:0\"")
        .replace("request_period = 2.0", "request_period = 0.2")
        .replace("team_messages = []", "team_messages = [{ team = 5, bind = \"127.0.0.1:0\" }]");
    let config_path = scratch.dir.join("league_monitor.toml");
    std::fs::write(&config_path, config).unwrap();
    let log_dir = scratch.dir.join("logs");
    let mut station = scratch.spawn(&[
        "station",
        "--headless",
        "--seconds",
        &LISTEN_S.to_string(),
        "--json",
        "--monitor",
        &gc.to_string(),
        "--monitor-config",
        config_path.to_str().unwrap(),
        "--log-dir",
        log_dir.to_str().unwrap(),
    ]);
    let stderr = BufReader::new(station.stderr.take().unwrap());
    let (tx, lines) = channel();
    std::thread::spawn(move || {
        for line in stderr.lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let line = loop {
        let line = lines.recv_timeout(PATIENCE).expect("the station never said where it listens");
        if line.starts_with("league monitor:") {
            break line;
        }
    };
    let (control_at, status_at) = (addr_after(&line, "control packets on "), addr_after(&line, "status packets on "));
    let team_port = addr_after(&line, "team 5 messages on ");
    service.set_monitor_ports(control_at.port(), status_at.port());

    let team_socket = UdpSocket::bind("127.0.0.1:0").unwrap();
    let mut first_sent: BTreeMap<(u8, u8), f64> = BTreeMap::new();
    let (mut next_control, mut next_status) = (Instant::now(), Instant::now());
    let (mut packet_number, mut sent_garbage, mut team_messages) = (0u8, false, 0usize);
    let deadline = Instant::now() + PATIENCE;
    while station.try_wait().unwrap().is_none() {
        assert!(Instant::now() < deadline, "the station did not end");
        service.poll();
        if service.monitors().next().is_none() {
            std::thread::sleep(Duration::from_millis(5));
            continue;
        }
        let now = Instant::now();
        if now >= next_control {
            next_control = now + CONTROL_PERIOD;
            packet_number = packet_number.wrapping_add(1);
            // A station that has just ended refuses the datagram: fine.
            let _ = service.send_control(&encode_control(&control(packet_number)).unwrap());
        }
        if now >= next_status {
            next_status = now + STATUS_PERIOD;
            for team in TEAMS {
                for player in 1..=PLAYERS {
                    let bytes = if team == 5 { encoded_return(team, player) } else { raw_return(team, player) };
                    let sent_at = unix_s();
                    if service.forward_status(Ipv4Addr::new(127, 0, team, player), &bytes).is_ok_and(|n| n > 0) {
                        first_sent.entry((team, player)).or_insert(sent_at);
                    }
                }
            }
            if !sent_garbage {
                sent_garbage = service.forward_status(Ipv4Addr::LOCALHOST, b"not a return packet").is_ok();
            }
            if let Some(&len) = TEAM_MESSAGE_SIZES.get(team_messages) {
                team_socket.send_to(&vec![0x5A; len], team_port).unwrap();
                team_messages += 1;
            }
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let report = finish(station, "station");
    let m = &report["monitor"];
    let all: Vec<Value> = (1..=PLAYERS).map(Value::from).collect();
    assert_eq!(m["robots_heard"]["5"].as_array(), Some(&all), "{m}");
    assert_eq!(m["robots_heard"]["12"].as_array(), Some(&all), "{m}");
    assert_eq!(m["game"]["state"], "PLAYING");
    assert_eq!(m["game"]["kicking_team"], 5);
    assert!(m["control_packets"].as_u64().unwrap() >= 1 && m["requests_sent"].as_u64().unwrap() >= 1, "{m}");
    assert!(m["status_packets"].as_u64().unwrap() >= 10, "{m}");
    assert_eq!(m["decode_errors"], 1, "the one garbage datagram: {m}");
    assert_eq!(m["decode_errors_by_kind"]["status"]["wrong_length"], 1);
    assert_eq!(m["teams"]["12"]["message_budget"], 11_012);
    assert_eq!(m["teams"]["5"]["team_messages"], TEAM_MESSAGE_SIZES.len());
    assert_eq!(m["teams"]["5"]["largest_message_bytes"], *TEAM_MESSAGE_SIZES.iter().max().unwrap());
    // The station's own report is still there: no team robot spoke.
    assert_eq!(report["robots_heard"], Value::Array(Vec::new()));
    assert_eq!(report["messages"], 0);

    let robots = m["robots"].as_array().unwrap();
    assert_eq!(robots.len(), 2 * usize::from(PLAYERS));
    let mut worst: f64 = 0.0;
    for r in robots {
        let key = (r["team"].as_u64().unwrap() as u8, r["player"].as_u64().unwrap() as u8);
        let shown = r["first_shown_s"].as_f64().unwrap_or_else(|| panic!("robot {key:?} never shown: {r}"));
        let station_ms = r["first_shown_latency_ms"].as_f64().unwrap();
        let latency_ms = (shown - first_sent[&key]) * 1000.0;
        assert!(latency_ms.is_finite() && station_ms >= 0.0, "{r}");
        eprintln!(
            "league monitor: team {} robot {}: first shown {latency_ms:.1} ms after its first status packet was \
             forwarded ({station_ms:.1} ms after the station read it)",
            key.0, key.1
        );
        worst = worst.max(latency_ms);
    }
    eprintln!("league monitor: every robot of both teams shown within {worst:.1} ms (target 1000 ms)");
    // Team 12's robot 3 carries its penalty from the control packet; team 5's robot 2 is fallen.
    let r = |team: u64, player: u64| robots.iter().find(|r| r["team"] == team && r["player"] == player).unwrap();
    assert_eq!((&r(12, 3)["penalty"], &r(12, 3)["secs_till_unpenalised"]), (&Value::from("PUSHING"), &Value::from(30)));
    assert_eq!(r(5, 2)["fallen"], true);
    assert_eq!(r(12, 4)["pose"][0], -4.0);
    assert_eq!(r(12, 4)["ip"], "127.0.12.4");

    // The log holds every datagram; its replay shows both teams too.
    let merged = report["log"]["merged"].as_str().expect("no merged log");
    let league = touchline_app::setup::Setup::load(None).unwrap().profile;
    let mut replay = touchline_app::log::replay::LogReplay::open(std::path::Path::new(merged), league).unwrap();
    let end = replay.end_ns();
    let replayed = replay.view_at(end).unwrap().league_monitor.expect("no monitor channel in the log");
    assert_eq!(replayed.robots.len(), 2 * usize::from(PLAYERS));
    assert_eq!(replayed.status_packets, m["status_packets"].as_u64().unwrap());
    assert_eq!(replayed.control_packets, m["control_packets"].as_u64().unwrap());
    assert_eq!(replayed.decode_errors(), 1);
    assert_eq!(replayed.team_messages[&5].largest_bytes, *TEAM_MESSAGE_SIZES.iter().max().unwrap());
}
