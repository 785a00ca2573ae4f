//! `touchline referee decode`: a captured GameController packet, decoded.

use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use touchline_net::referee::gamecontroller::{
    Colour, ControlPacket, GamePhase, MAX_PLAYERS, Penalty, RobotInfo, SetPlay, State, TeamInfo, encode_control,
};

/// A packet written from the specification: team 5 against team 12, a
/// corner kick for team 5, robot 2 of team 12 out for leaving the field.
fn corner_kick() -> ControlPacket {
    let team = |number, colour| TeamInfo {
        team_number: number,
        field_player_colour: colour,
        goalkeeper_colour: Colour::BLACK,
        goalkeeper: 1,
        score: 2,
        penalty_shot: 0,
        single_shots: 0,
        message_budget: 1100,
        players: [RobotInfo { penalty: Penalty::NONE, secs_till_unpenalised: 0 }; MAX_PLAYERS],
    };
    let mut away = team(12, Colour::RED);
    away.players[1] = RobotInfo { penalty: Penalty::LEAVING_THE_FIELD, secs_till_unpenalised: 30 };
    ControlPacket {
        packet_number: 9,
        players_per_team: 5,
        competition_phase: 0,
        competition_type: 0,
        game_phase: GamePhase::NORMAL,
        state: State::PLAYING,
        set_play: SetPlay::CORNER_KICK,
        first_half: false,
        kicking_team: Some(5),
        secs_remaining: 312,
        secondary_time: 28,
        teams: [team(5, Colour::BLUE), away],
    }
}

/// Writes `bytes` to a file of its own and runs `referee decode` on it.
fn decode(bytes: &[u8], json: bool) -> std::process::Output {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let path = std::env::temp_dir().join(format!("touchline-referee-{}-{n}.bin", std::process::id()));
    std::fs::write(&path, bytes).unwrap();
    let mut args = vec!["referee".to_string(), "decode".to_string(), path.display().to_string()];
    if json {
        args.push("--json".to_string());
    }
    let out = Command::new(env!("CARGO_BIN_EXE_touchline")).args(&args).output().unwrap();
    std::fs::remove_file(&path).ok();
    out
}

#[test]
fn a_control_packet_is_printed_with_its_names() {
    let out = decode(&encode_control(&corner_kick()), true);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["packet"], "control");
    assert_eq!(v["state"], "PLAYING");
    assert_eq!(v["set_play"], "CORNER_KICK");
    assert_eq!(v["kicking_team"], 5);
    assert_eq!((v["secs_remaining"].as_i64(), v["secondary_time"].as_i64()), (Some(312), Some(28)));
    assert_eq!(v["teams"][1]["score"], 2);
    assert_eq!(v["teams"][1]["players"][1]["penalty"], "LEAVING_THE_FIELD");
    assert_eq!(v["teams"][1]["players"][1]["secs_till_unpenalised"], 30);

    let text = decode(&encode_control(&corner_kick()), false);
    let line = String::from_utf8(text.stdout).unwrap();
    assert!(line.contains("PLAYING") && line.contains("12#2 LEAVING_THE_FIELD 30 s"), "{line}");
}

#[test]
fn a_bad_packet_is_a_clear_error_with_status_2() {
    let mut bytes = encode_control(&corner_kick()).to_vec();
    bytes[4] = 17;
    let out = decode(&bytes, true);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("unsupported version 17"), "{err}");
    let out = decode(&bytes[..60], true);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("60 bytes"));
}
