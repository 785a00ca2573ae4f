use super::codec::control_version;
use super::monitor::*;
use super::*;
use proptest::prelude::*;
use std::net::Ipv4Addr;

/// Team 5 (blue) against team 12 (red), 7 players, playing; robot 3 of team
/// 12 is out for pushing with 45 s to go; the unused slots are substitutes.
/// In the HSL versions robot 2 of team 5 holds one caution (and, in v19, a
/// warning), and play is stopped for a throw-in.
fn playing(version: GcVersion) -> ControlPacket {
    let team = |number, colour, keeper_colour, score| {
        let mut players = [RobotInfo::new(Penalty::SUBSTITUTE, 0, version); MAX_PLAYERS];
        for p in players.iter_mut().take(7) {
            *p = RobotInfo::new(Penalty::NONE, 0, version);
        }
        TeamInfo {
            team_number: number,
            field_player_colour: colour,
            goalkeeper_colour: keeper_colour,
            goalkeeper: 1,
            score,
            penalty_shot: 0,
            single_shots: 0,
            message_budget: if version.is_hsl() { 12000 } else { 1200 },
            players,
        }
    };
    let mut home = team(5, Colour::BLUE, Colour::YELLOW, 1);
    let mut away = team(12, Colour::RED, Colour::BLACK, 0);
    let pushing = if version.is_hsl() { Penalty::PUSHING } else { Penalty::PLAYER_PUSHING };
    away.players[2] = RobotInfo { penalty: pushing, secs_till_unpenalised: 45, ..away.players[2] };
    if version.is_hsl() {
        home.players[1].cautions = Some(1);
    }
    if version == GcVersion::V19 {
        home.players[1].warnings = Some(2);
    }
    ControlPacket {
        version,
        packet_number: 4,
        players_per_team: 7,
        competition_phase: (!version.is_hsl()).then_some(0),
        competition_type: 0,
        stopped: version.is_hsl().then_some(true),
        game_phase: GamePhase::NORMAL,
        state: State::PLAYING,
        set_play: if version.is_hsl() { SetPlay::THROW_IN } else { SetPlay::NONE },
        first_half: true,
        kicking_team: version.is_hsl().then_some(12),
        secs_remaining: 580,
        secondary_time: 0,
        teams: [home, away],
    }
}

fn encoded(version: GcVersion) -> Vec<u8> {
    encode_control(&playing(version)).unwrap()
}

#[test]
fn control_packet_layout_is_the_v18_one() {
    let bytes = encoded(GcVersion::V18);
    assert_eq!(bytes.len(), 118);
    assert_eq!(&bytes[..5], b"RGme\x12");
    // State PLAYING at offset 10, kickingTeam 255 at 13, secsRemaining at 14.
    assert_eq!((bytes[10], bytes[13]), (3, 255));
    assert_eq!(i16::from_le_bytes([bytes[14], bytes[15]]), 580);
    // The second team starts after the 18-byte header and one 50-byte team.
    assert_eq!(bytes[68], 12);
    // Its robot 3: penalty 2, 45 s, at 68 + 10 + 2 * 2.
    assert_eq!((bytes[82], bytes[83]), (2, 45));
    assert_eq!(decode_control(&bytes).unwrap(), playing(GcVersion::V18));
}

#[test]
fn control_packet_layouts_of_the_hsl() {
    for (version, len, slot) in [(GcVersion::V19, 198, 4), (GcVersion::V20, 158, 3)] {
        let bytes = encoded(version);
        assert_eq!(bytes.len(), len, "{version}");
        assert_eq!(&bytes[..5], [b'R', b'G', b'm', b'e', version.number()]);
        // competitionType at 7, stopped at 8, gamePhase 9, state 10, setPlay 11 (THROW_IN 4), kickingTeam 13.
        assert_eq!((bytes[7], bytes[8], bytes[9], bytes[10], bytes[11], bytes[13]), (0, 1, 0, 3, 4, 12));
        let team = 10 + MAX_PLAYERS * slot;
        // Team 5's robot 2: penalty, secs, [warnings,] cautions.
        let robot2 = 18 + 10 + slot;
        assert_eq!(bytes[robot2 + slot - 1], 1, "{version}: the caution is the slot's last byte");
        if version == GcVersion::V19 {
            assert_eq!(bytes[robot2 + 2], 2, "the warning");
        }
        // The second team, and its robot 3 out for PUSHING (v19 9, v20 10).
        assert_eq!(bytes[18 + team], 12);
        let robot3 = 18 + team + 10 + 2 * slot;
        let pushing = if version == GcVersion::V19 { 9 } else { 10 };
        assert_eq!((bytes[robot3], bytes[robot3 + 1]), (pushing, 45), "{version}");
        assert_eq!(decode_control(&bytes).unwrap(), playing(version), "{version}");
    }
}

#[test]
fn names_serialise_as_the_gamecontroller_spells_them() {
    let json = serde_json::to_value(playing(GcVersion::V18)).unwrap();
    assert_eq!(json["version"], 18);
    assert_eq!(json["state"], "PLAYING");
    assert_eq!(json["set_play"], "NONE");
    assert_eq!(json["teams"][1]["players"][2]["penalty"], "PLAYER_PUSHING");
    assert_eq!(json["teams"][0]["field_player_colour"], "BLUE");
    // 255 is printed as sent, with its meaning.
    assert_eq!(json["kicking_team"]["wire"], 255);
    assert!(json["kicking_team"]["meaning"].as_str().unwrap().starts_with("none"));
    // v18 has neither `stopped` nor cautions, and says so by leaving them out.
    assert!(json.get("stopped").is_none() && json["teams"][0]["players"][0].get("cautions").is_none());
    let json = serde_json::to_value(playing(GcVersion::V20)).unwrap();
    assert_eq!((json["version"].as_u64(), json["stopped"].as_bool()), (Some(20), Some(true)));
    assert_eq!(json["kicking_team"]["wire"], 12);
    assert_eq!(json["kicking_team"]["meaning"], "team 12");
    assert_eq!(json["teams"][0]["players"][1]["cautions"], 1);
    assert!(json.get("competition_phase").is_none());
}

#[test]
fn each_version_has_its_own_codes() {
    use GcVersion::*;
    assert_eq!(Penalty::PUSHING.code_in(V19), Some(9));
    assert_eq!(Penalty::PUSHING.code_in(V20), Some(10));
    assert_eq!(Penalty::SENT_OFF.code_in(V19), Some(10));
    assert_eq!(Penalty::SENT_OFF.code_in(V20), Some(12));
    assert_eq!(Penalty::SUBSTITUTE.code_in(V18), Some(14));
    assert_eq!(Penalty::SUBSTITUTE.code_in(V19), Some(11));
    assert_eq!(Penalty::SUBSTITUTE.code_in(V20), Some(13));
    assert_eq!(Penalty::MOTION_IN_STOP.code_in(V19), None);
    assert_eq!(Penalty::CAUTIONED.code_in(V20), Some(11));
    assert_eq!(State::STANDBY.code_in(V20), None);
    assert_eq!(SetPlay::THROW_IN.code_in(V20), Some(4));
    assert_eq!(SetPlay::KICK_IN.code_in(V18), Some(4));
    assert_eq!(SetPlay::GOAL_KICK.code_in(V19), Some(5));
    assert_eq!(GamePhase::PENALTY_SHOOT_OUT.code_in(V20), Some(1));
    // Every code of a version names one value: 0..=n with no gaps but the SPL's 12 and 13.
    for v in GcVersion::ALL {
        let mut codes: Vec<u8> = Penalty::of(v).filter_map(|p| p.code_in(v)).collect();
        codes.sort_unstable();
        let before = codes.len();
        codes.dedup();
        assert_eq!(codes.len(), before, "{v}: duplicate penalty codes");
    }
    assert_eq!(Penalty::of(V19).count(), 12);
    assert_eq!(Penalty::of(V20).count(), 14);
    assert_eq!(Penalty::of(V18).count(), 14);
    assert_eq!(SetPlay::of(V20).count(), 7);
    assert_eq!(State::of(V19).count(), 5);
}

#[test]
fn bad_packets_get_a_clear_error() {
    let good = encoded(GcVersion::V18);
    assert_eq!(
        decode_control(&good[..117]),
        Err(GameControllerError::ControlLength { len: 117, version: 18, expected: 118 })
    );
    let mut b = good.clone();
    b[0] = b'X';
    assert!(matches!(decode_control(&b), Err(GameControllerError::BadHeader { .. })));
    let mut b = good.clone();
    b[4] = 17;
    assert!(matches!(decode_control(&b), Err(GameControllerError::UnsupportedVersion { got: 17, .. })));
    let mut b = good.clone();
    b[10] = 6;
    assert_eq!(decode_control(&b), Err(GameControllerError::InvalidValue { field: "state", value: 6 }));
    let mut b = good.clone();
    b[82] = 12;
    assert_eq!(decode_control(&b), Err(GameControllerError::InvalidValue { field: "penalty", value: 12 }));
    let mut b = good.clone();
    b[13] = 7;
    assert_eq!(decode_control(&b), Err(GameControllerError::InvalidValue { field: "kickingTeam", value: 7 }));
    let e = decode_control(&good[..3]).unwrap_err().to_string();
    assert!(e.contains("3 bytes") && e.contains("too short"), "{e}");
}

#[test]
fn a_length_error_names_the_version_found() {
    // A v19 packet cut to v18's length, and a v20 one grown to v19's.
    let mut b = encoded(GcVersion::V19);
    b.truncate(118);
    let e = decode_control(&b).unwrap_err().to_string();
    assert_eq!(e, "version-19 control packet of 118 bytes; version 19 has 198");
    let mut b = encoded(GcVersion::V20);
    b.resize(198, 0);
    assert!(decode_control(&b).unwrap_err().to_string().contains("version 20 has 158"));
    // A league that takes only v18 says so, naming the version it got.
    let e = decode_control_accepting(&encoded(GcVersion::V20), &[GcVersion::V18]).unwrap_err().to_string();
    assert_eq!(e, "version-20 control packet, but this league takes version 18");
    assert!(decode_control_accepting(&encoded(GcVersion::V20), &[GcVersion::V19, GcVersion::V20]).is_ok());
    assert_eq!(control_version(&encoded(GcVersion::V19)), Ok(GcVersion::V19));
}

#[test]
fn the_hsl_versions_are_strict_about_their_own_values() {
    for version in [GcVersion::V19, GcVersion::V20] {
        let good = encoded(version);
        let with = |at: usize, v: u8| {
            let mut b = good.clone();
            b[at] = v;
            decode_control(&b)
        };
        assert_eq!(with(8, 2), Err(GameControllerError::InvalidValue { field: "stopped", value: 2 }));
        assert_eq!(with(7, 3), Err(GameControllerError::InvalidValue { field: "competitionType", value: 3 }));
        // No STANDBY (5) in the HSL; set plays end at 6.
        assert_eq!(with(10, 5), Err(GameControllerError::InvalidValue { field: "state", value: 5 }));
        assert_eq!(with(11, 7), Err(GameControllerError::InvalidValue { field: "setPlay", value: 7 }));
        let last_penalty = Penalty::of(version).filter_map(|p| p.code_in(version)).max().unwrap();
        assert_eq!(
            with(18 + 10, last_penalty + 1),
            Err(GameControllerError::InvalidValue { field: "penalty", value: last_penalty + 1 })
        );
        assert!(with(18 + 10, last_penalty).is_ok());
    }
}

#[test]
fn encoding_refuses_what_the_version_lacks() {
    let mut p = playing(GcVersion::V20);
    p.state = State::STANDBY;
    assert!(matches!(encode_control(&p), Err(GameControllerError::NotInVersion { field: "state", .. })));
    let mut p = playing(GcVersion::V18);
    p.stopped = Some(false);
    assert!(matches!(encode_control(&p), Err(GameControllerError::NotInVersion { field: "stopped", .. })));
    let mut p = playing(GcVersion::V20);
    p.teams[0].players[0].warnings = Some(1);
    assert!(matches!(encode_control(&p), Err(GameControllerError::NotInVersion { field: "warnings", .. })));
    let mut p = playing(GcVersion::V19);
    p.teams[1].players[2].penalty = Penalty::CAUTIONED;
    let e = encode_control(&p).unwrap_err().to_string();
    assert_eq!(e, "penalty CAUTIONED does not exist in version 19");
}

#[test]
fn return_packet_round_trips_and_refuses_garbage() {
    let p = ReturnPacket {
        player_number: 3,
        team_number: 5,
        fallen: true,
        pose: [1200.0, -300.0, 0.5],
        ball_age: 1.25,
        ball: [800.0, 40.0],
    };
    let bytes = encode_return(&p);
    assert_eq!(&bytes[..5], b"RGrt\x04");
    assert_eq!(decode_return(&bytes).unwrap(), p);
    let mut b = bytes;
    b[7] = 2;
    assert_eq!(decode_return(&b), Err(GameControllerError::InvalidValue { field: "fallen", value: 2 }));
    let mut b = bytes;
    b[8..12].copy_from_slice(&f32::NAN.to_le_bytes());
    assert_eq!(decode_return(&b), Err(GameControllerError::NotFinite { field: "pose" }));
    assert_eq!(decode_return(&bytes[..31]), Err(GameControllerError::ReturnLength { len: 31 }));
}

#[test]
fn monitor_messages_round_trip_and_are_checked() {
    let r = MonitorRequest { version: MONITOR_REQUEST_VERSION };
    let bytes = encode_monitor_request(&r);
    assert_eq!(&bytes[..4], b"RGTr");
    assert_eq!(decode_monitor_request(&bytes), Ok(r));
    assert!(decode_monitor_request(b"RGTx\x00").is_err());
    assert!(decode_monitor_request(b"RGTr").is_err());
    let status = ReturnPacket {
        player_number: 4,
        team_number: 12,
        fallen: false,
        pose: [-1500.0, 200.0, 3.0],
        ball_age: -1.0,
        ball: [0.0, 0.0],
    };
    let f = ForwardedStatus { robot_address: Ipv4Addr::new(127, 0, 0, 9), status };
    let bytes = encode_forwarded_status(&f);
    assert_eq!(bytes[..4], [127, 0, 0, 9]);
    assert_eq!(decode_forwarded_status(&bytes), Ok(f));
    assert!(decode_forwarded_status(&bytes[4..]).is_err());
    let mut bad = bytes;
    bad[4] = b'X';
    assert!(matches!(decode_forwarded_status(&bad), Err(GameControllerError::BadHeader { .. })));
}

/// Any packet of any version that the generator can make, with any field
/// value its version allows.
fn any_packet() -> impl Strategy<Value = ControlPacket> {
    prop::sample::select(GcVersion::ALL.to_vec()).prop_flat_map(|v| {
        let pick = |all: Vec<Penalty>| prop::sample::select(all);
        let robot = (pick(Penalty::of(v).collect()), any::<u8>(), any::<u8>(), any::<u8>()).prop_map(
            move |(penalty, secs, w, c)| RobotInfo {
                penalty,
                secs_till_unpenalised: secs,
                warnings: (v == GcVersion::V19).then_some(w),
                cautions: v.is_hsl().then_some(c),
            },
        );
        let colours = || prop::sample::select(Colour::of(v).collect::<Vec<_>>());
        let team = (
            any::<u8>().prop_filter("255 means no team", |n| *n != NO_KICKING_TEAM),
            colours(),
            colours(),
            any::<(u8, u8, u8, u16, u16)>(),
            prop::collection::vec(robot, MAX_PLAYERS),
        )
            .prop_map(|(number, fc, gc, (keeper, score, shot, shots, budget), players)| TeamInfo {
                team_number: number,
                field_player_colour: fc,
                goalkeeper_colour: gc,
                goalkeeper: keeper,
                score,
                penalty_shot: shot,
                single_shots: shots,
                message_budget: budget,
                players: players.try_into().unwrap(),
            });
        (
            (any::<u8>(), 0..=MAX_PLAYERS as u8, any::<u8>(), 0u8..3, any::<bool>()),
            prop::sample::select(GamePhase::of(v).collect::<Vec<_>>()),
            prop::sample::select(State::of(v).collect::<Vec<_>>()),
            prop::sample::select(SetPlay::of(v).collect::<Vec<_>>()),
            (any::<bool>(), 0usize..3, any::<i16>(), any::<i16>()),
            (team.clone(), team),
        )
            .prop_map(
                move |((number, players, phase, ctype, stopped), gp, state, sp, (half, kick, sr, st), (a, b))| {
                    let kicking_team = [Some(a.team_number), Some(b.team_number), None][kick];
                    ControlPacket {
                        version: v,
                        packet_number: number,
                        players_per_team: players,
                        competition_phase: (!v.is_hsl()).then_some(phase),
                        competition_type: if v.is_hsl() { ctype } else { phase },
                        stopped: v.is_hsl().then_some(stopped),
                        game_phase: gp,
                        state,
                        set_play: sp,
                        first_half: half,
                        kicking_team,
                        secs_remaining: sr,
                        secondary_time: st,
                        teams: [a, b],
                    }
                },
            )
    })
}

proptest! {
    #[test]
    fn every_packet_of_every_version_round_trips(p in any_packet()) {
        let bytes = encode_control(&p).unwrap();
        prop_assert_eq!(bytes.len(), p.version.control_len());
        prop_assert_eq!(decode_control(&bytes), Ok(p));
    }

    #[test]
    fn any_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..260)) {
        let _ = decode_control(&bytes);
        let _ = decode_return(&bytes);
        let _ = decode_monitor_request(&bytes);
        let _ = decode_forwarded_status(&bytes);
    }

    #[test]
    fn any_corruption_of_a_good_packet_never_panics(
        version in prop::sample::select(GcVersion::ALL.to_vec()),
        at in 0usize..198,
        value in any::<u8>(),
    ) {
        let mut b = encoded(version);
        let at = at % b.len();
        b[at] = value;
        if let Ok(p) = decode_control(&b) {
            prop_assert_eq!(encode_control(&p).unwrap(), b);
        }
    }
}
