use super::*;
use crate::referee::gamecontroller_link::GameControllerParams;

fn game() -> GameSimParams {
    GameControllerParams::builtin().game
}

fn manual() -> GameControllerSimulator {
    GameControllerSimulator::new(&GameSimParams { auto: false, script: Vec::new(), ..game() }).unwrap()
}

#[test]
fn the_operator_names_the_kicking_team_and_picks_the_half() {
    let mut sim = manual();
    sim.advance(0.0);
    sim.command(&SimCommand::KickingTeam { team: 1 }).unwrap();
    assert_eq!(sim.packet().kicking_team, Some(game().teams[1].number));
    assert_eq!(sim.command(&SimCommand::KickingTeam { team: 2 }), Err(SimError::NoSuchTeam(2)));
    sim.command(&SimCommand::SetState(State::PLAYING)).unwrap();
    sim.advance(30.0);
    sim.command(&SimCommand::Half { first: false }).unwrap();
    let p = sim.packet();
    assert_eq!((p.state, p.first_half), (State::INITIAL, false));
    assert_eq!(i64::from(p.secs_remaining), game().half_duration as i64);
    // The second half is kicked off by the other team.
    assert_eq!(p.kicking_team, Some(game().teams[1 - game().first_kickoff].number));
    sim.command(&SimCommand::SetState(State::FINISHED)).unwrap();
    assert!(sim.game_over());
    // Even a finished game can be played again from its first half.
    sim.command(&SimCommand::Half { first: true }).unwrap();
    assert_eq!((sim.state(), sim.packet().first_half), (State::INITIAL, true));
}

#[test]
fn each_team_message_heard_comes_off_that_teams_budget_only() {
    let mut sim = manual();
    let full = game().message_budget;
    sim.hear_messages(0, 7);
    sim.hear_messages(0, 3);
    sim.hear_messages(5, 1000);
    let p = sim.packet();
    assert_eq!(p.teams[0].message_budget, full - 10);
    assert_eq!(p.teams[1].message_budget, full);
    // A budget spent stays at zero.
    sim.hear_messages(1, u64::from(full) + 50);
    assert_eq!(sim.packet().teams[1].message_budget, 0);
}

/// (state, set play, first half) each time one of them changes.
fn walk(sim: &mut GameControllerSimulator, step: f64, until: f64) -> Vec<(State, SetPlay, bool)> {
    let mut seen: Vec<(State, SetPlay, bool)> = Vec::new();
    let n = (until / step).round() as i64;
    for i in 0..=n {
        sim.advance(i as f64 * step);
        let p = sim.packet();
        let now = (p.state, p.set_play, p.first_half);
        if seen.last() != Some(&now) {
            seen.push(now);
        }
    }
    seen
}

#[test]
fn the_builtin_script_walks_a_whole_game() {
    use SetPlay as P;
    use State as S;
    let mut sim = GameControllerSimulator::new(&game()).unwrap();
    let seen = walk(&mut sim, 0.1, 1600.0);
    let first = [
        (S::INITIAL, P::NONE),
        (S::STANDBY, P::NONE),
        (S::READY, P::NONE),
        (S::SET, P::NONE),
        (S::PLAYING, P::NONE),
        (S::PLAYING, P::KICK_IN),
        (S::PLAYING, P::NONE),
        // The goal at 200 s.
        (S::READY, P::NONE),
        (S::SET, P::NONE),
        (S::PLAYING, P::NONE),
        (S::PLAYING, P::GOAL_KICK),
        (S::PLAYING, P::NONE),
        (S::PLAYING, P::CORNER_KICK),
        (S::PLAYING, P::NONE),
        (S::FINISHED, P::NONE),
    ];
    let second = [
        (S::INITIAL, P::NONE),
        (S::STANDBY, P::NONE),
        (S::READY, P::NONE),
        (S::SET, P::NONE),
        (S::PLAYING, P::NONE),
        (S::PLAYING, P::PUSHING_FREE_KICK),
        (S::PLAYING, P::NONE),
        (S::READY, P::PENALTY_KICK),
        (S::SET, P::PENALTY_KICK),
        (S::PLAYING, P::PENALTY_KICK),
        (S::PLAYING, P::NONE),
        (S::READY, P::NONE),
        (S::SET, P::NONE),
        (S::PLAYING, P::NONE),
        (S::FINISHED, P::NONE),
    ];
    let expected: Vec<_> =
        first.iter().map(|&(s, p)| (s, p, true)).chain(second.iter().map(|&(s, p)| (s, p, false))).collect();
    assert_eq!(seen, expected);
    assert!(sim.game_over());
    assert_eq!(sim.score(), [1, 1]);
    let p = sim.packet();
    assert_eq!((p.teams[0].score, p.teams[1].score, p.secs_remaining), (1, 1, 0));
}

#[test]
fn the_game_ends_exactly_when_its_durations_add_up() {
    // Each half: initial 5 + standby 5 + ready 45 + set 5, then the 600-s
    // clock, which runs on through READY and SET after goals and penalty
    // kicks; 60 s of half-time.
    let end = 660.0 + 60.0 + 660.0;
    let mut sim = GameControllerSimulator::new(&game()).unwrap();
    sim.advance(0.0);
    sim.advance(end - 0.001);
    assert!(!sim.game_over());
    assert_eq!(sim.packet().secs_remaining, 1);
    sim.advance(end);
    assert!(sim.game_over());
}

#[test]
fn coarse_and_fine_time_steps_give_the_same_game() {
    let mut fine = GameControllerSimulator::new(&game()).unwrap();
    let mut coarse = GameControllerSimulator::new(&game()).unwrap();
    fine.advance(0.0);
    coarse.advance(0.0);
    for k in 1..=22 {
        let t = f64::from(k) * 73.0;
        for i in 1..=7300 {
            fine.advance(t - 73.0 + f64::from(i) * 0.01);
        }
        coarse.advance(t);
        assert_eq!(fine.packet(), coarse.packet(), "at {t} s");
    }
}

#[test]
fn kickoff_goes_to_the_team_that_conceded_and_swaps_at_half_time() {
    let mut sim = GameControllerSimulator::new(&game()).unwrap();
    let teams = game().teams;
    sim.advance(0.0);
    assert_eq!(sim.packet().kicking_team, Some(teams[0].number));
    // Kick-off at 60 s: announced for 10 s of PLAYING, then free play.
    sim.advance(60.0);
    let p = sim.packet();
    assert_eq!((p.state, p.kicking_team, p.secondary_time), (State::PLAYING, Some(teams[0].number), 10));
    sim.advance(70.0);
    assert_eq!((sim.packet().kicking_team, sim.packet().secondary_time), (None, 0));
    // The script's goal for team 0 at 200 s of play (60 s before play).
    sim.advance(60.0 + 200.0);
    let p = sim.packet();
    assert_eq!((p.state, p.kicking_team, p.teams[0].score), (State::READY, Some(teams[1].number), 1));
    assert_eq!(p.secondary_time, 45);
    // The clock runs on in READY after a goal.
    sim.advance(270.0);
    assert_eq!(sim.packet().secs_remaining, 600 - 210);
    sim.advance(660.0);
    let p = sim.packet();
    assert_eq!((p.state, p.kicking_team, p.secondary_time), (State::FINISHED, None, 60));
    sim.advance(720.0);
    let p = sim.packet();
    assert_eq!((p.state, p.first_half, p.kicking_team), (State::INITIAL, false, Some(teams[1].number)));
    assert_eq!(p.secs_remaining, 600);
}

#[test]
fn penalties_count_down_and_lift() {
    let mut sim = GameControllerSimulator::new(&game()).unwrap();
    sim.advance(0.0);
    // Scripted at 60 s of play: robot 3 of team 1, pushing.
    sim.advance(60.0 + 60.0);
    let robot = |sim: &GameControllerSimulator| sim.packet().teams[1].players[2];
    assert_eq!(robot(&sim), RobotInfo::new(Penalty::PLAYER_PUSHING, 45, GcVersion::V18));
    sim.advance(120.0 + 10.5);
    assert_eq!(robot(&sim).secs_till_unpenalised, 35);
    sim.advance(120.0 + 45.0);
    assert_eq!(robot(&sim), RobotInfo::new(Penalty::NONE, 0, GcVersion::V18));
    // Unused slots are substitutes.
    assert_eq!(sim.packet().teams[0].players[7].penalty, Penalty::SUBSTITUTE);
}

#[test]
fn manual_commands_drive_the_game() {
    let mut sim = manual();
    sim.advance(0.0);
    sim.advance(100.0);
    // Without auto, the operator's steps wait.
    assert_eq!(sim.state(), State::INITIAL);
    sim.command(&SimCommand::SetState(State::READY)).unwrap();
    // READY's countdown is the GameController's own.
    sim.advance(145.0);
    assert_eq!(sim.state(), State::SET);
    sim.advance(500.0);
    assert_eq!(sim.state(), State::SET);
    assert_eq!(sim.packet().secs_remaining, 600);
    assert_eq!(
        sim.command(&SimCommand::Goal { team: 0 }),
        Err(SimError::NotPlaying { what: "a goal", state: State::SET })
    );
    sim.command(&SimCommand::SetState(State::PLAYING)).unwrap();
    sim.advance(510.0);
    assert_eq!(sim.packet().secs_remaining, 590);
    sim.command(&SimCommand::Penalise { team: 0, player: 5, penalty: Penalty::REQUEST_FOR_PICKUP }).unwrap();
    assert_eq!(sim.packet().teams[0].players[4].penalty, Penalty::REQUEST_FOR_PICKUP);
    sim.command(&SimCommand::Unpenalise { team: 0, player: 5 }).unwrap();
    assert_eq!(sim.packet().teams[0].players[4].penalty, Penalty::NONE);
    sim.command(&SimCommand::SetPlay { team: 1, set_play: SetPlay::CORNER_KICK }).unwrap();
    let p = sim.packet();
    assert_eq!((p.set_play, p.kicking_team, p.secondary_time), (SetPlay::CORNER_KICK, Some(2), 30));
    sim.command(&SimCommand::SetPlay { team: 1, set_play: SetPlay::NONE }).unwrap();
    assert_eq!(sim.packet().set_play, SetPlay::NONE);
    sim.command(&SimCommand::SetState(State::FINISHED)).unwrap();
    // Half-time waits for the operator too; INITIAL starts the second half.
    sim.advance(2000.0);
    assert!(sim.packet().first_half);
    sim.command(&SimCommand::SetState(State::INITIAL)).unwrap();
    assert!(!sim.packet().first_half);
    sim.command(&SimCommand::SetState(State::FINISHED)).unwrap();
    assert!(sim.game_over());
    assert_eq!(sim.command(&SimCommand::SetState(State::READY)), Err(SimError::GameOver));
    sim.command(&SimCommand::SetAuto(true)).unwrap();
    assert!(sim.auto());
}

#[test]
fn bad_commands_are_refused() {
    let mut sim = manual();
    assert_eq!(sim.command(&SimCommand::Goal { team: 2 }), Err(SimError::NoSuchTeam(2)));
    assert_eq!(
        sim.command(&SimCommand::Penalise { team: 0, player: 0, penalty: Penalty::MANUAL }),
        Err(SimError::NoSuchPlayer { player: 0, players: 7 })
    );
    assert_eq!(
        sim.command(&SimCommand::Unpenalise { team: 1, player: 8 }),
        Err(SimError::NoSuchPlayer { player: 8, players: 7 })
    );
    assert_eq!(
        sim.command(&SimCommand::Penalise { team: 0, player: 1, penalty: Penalty::NONE }),
        Err(SimError::NotAPenalty(Penalty::NONE))
    );
    assert_eq!(sim.packet(), manual().packet());
}

#[test]
fn bad_parameters_name_the_value() {
    let mut p = game();
    p.teams[1].number = p.teams[0].number;
    assert!(matches!(GameControllerSimulator::new(&p), Err(SimError::Params(m)) if m.contains("team numbers")));
    let mut p = game();
    p.script[0].command = SimCommand::Penalise { team: 0, player: 9, penalty: Penalty::MANUAL };
    let e = GameControllerSimulator::new(&p).unwrap_err().to_string();
    assert!(e.contains("script event 0") && e.contains("player 9"), "{e}");
    let mut p = game();
    p.ready_duration = f64::NAN;
    assert!(GameControllerSimulator::new(&p).unwrap_err().to_string().contains("ready_duration"));
    let mut p = game();
    p.script[1].at = 600.0;
    assert!(GameControllerSimulator::new(&p).is_err());
}

/// The half GameController3 played for the real packets DESIGN.md
/// points to (team 5 against 12, home kicks off), driven by hand: the
/// simulator's packets carry the same header, clocks and penalties.
/// One deliberate difference: during a set play the simulator names the
/// kicking team, where those packets say none.
#[test]
fn a_hand_driven_half_matches_gamecontroller3() {
    let mut p = GameSimParams { auto: false, script: Vec::new(), ..game() };
    p.teams = [
        SimTeamParams {
            number: 5,
            field_player_colour: Colour::BLUE,
            goalkeeper_colour: Colour::YELLOW,
            goalkeeper: 1,
        },
        SimTeamParams { number: 12, field_player_colour: Colour::RED, goalkeeper_colour: Colour::BLACK, goalkeeper: 1 },
    ];
    let mut sim = GameControllerSimulator::new(&p).unwrap();
    // packetNumber, state, setPlay, kickingTeam, secsRemaining, secondaryTime, and away robot 3.
    type Row = (u8, u8, u8, u8, i16, i16, (u8, u8));
    let row = |sim: &mut GameControllerSimulator| -> Row {
        let bytes = crate::referee::gamecontroller::encode_control(&sim.next_packet()).unwrap();
        let i16_at = |at: usize| i16::from_le_bytes([bytes[at], bytes[at + 1]]);
        (bytes[5], bytes[10], bytes[11], bytes[13], i16_at(14), i16_at(16), (bytes[82], bytes[83]))
    };
    let mut rows = Vec::new();
    sim.advance(0.0);
    rows.push(row(&mut sim));
    sim.command(&SimCommand::SetState(State::READY)).unwrap();
    rows.push(row(&mut sim));
    sim.advance(45.0);
    rows.push(row(&mut sim));
    sim.command(&SimCommand::SetState(State::PLAYING)).unwrap();
    rows.push(row(&mut sim));
    sim.advance(65.0);
    sim.command(&SimCommand::Penalise { team: 1, player: 3, penalty: Penalty::PLAYER_PUSHING }).unwrap();
    rows.push(row(&mut sim));
    sim.advance(75.0);
    sim.command(&SimCommand::SetPlay { team: 0, set_play: SetPlay::CORNER_KICK }).unwrap();
    rows.push(row(&mut sim));
    sim.advance(80.0);
    sim.command(&SimCommand::Goal { team: 0 }).unwrap();
    rows.push(row(&mut sim));
    assert_eq!(
        rows,
        vec![
            (0, 0, 0, 5, 600, 0, (0, 0)),
            (1, 1, 0, 5, 600, 45, (0, 0)),
            (2, 2, 0, 5, 600, 0, (0, 0)),
            (3, 3, 0, 5, 600, 10, (0, 0)),
            (4, 3, 0, 255, 580, 0, (2, 45)),
            (5, 3, 3, 5, 570, 30, (2, 35)),
            (6, 1, 0, 12, 565, 45, (2, 30)),
        ]
    );
    let last = sim.packet();
    assert_eq!((last.teams[0].score, last.teams[0].players[7].penalty), (1, Penalty::SUBSTITUTE));
}

#[test]
fn packet_numbers_advance_per_packet_and_wrap() {
    let mut sim = manual();
    assert_eq!(sim.packet().packet_number, 0);
    let numbers: Vec<u8> = (0..300).map(|_| sim.next_packet().packet_number).collect();
    assert_eq!(numbers[0], 0);
    assert_eq!(numbers[255], 255);
    assert_eq!(numbers[256], 0);
    assert_eq!(sim.packet().packet_number, 44);
    // Time going backwards or NaN changes nothing.
    sim.advance(10.0);
    let before = sim.packet();
    sim.advance(5.0);
    sim.advance(f64::NAN);
    assert_eq!(sim.packet(), before);
}

fn hsl_game(fast: bool) -> GameSimParams {
    let text = if fast {
        include_str!("../../../../assets/referee/gamecontroller_hsl_fast.toml")
    } else {
        include_str!("../../../../assets/referee/gamecontroller_hsl.toml")
    };
    GameControllerParams::from_toml(text, "gamecontroller_hsl.toml").unwrap().game
}

/// The whole HSL game of the built-in parameters, at 10 ms steps: every
/// packet encodes in its version, and the game walks INITIAL to FINISHED
/// with set plays under a stop, cautions, a robot sent off, and the
/// shoot-out that the 1-1 draw calls for.
#[test]
fn an_hsl_game_runs_from_initial_to_finished_with_cautions_a_sending_off_and_a_shoot_out() {
    for version in [GcVersion::V19, GcVersion::V20] {
        let mut sim = GameControllerSimulator::new(&GameSimParams { version, ..hsl_game(false) }).unwrap();
        let (mut states, mut plays) = (Vec::new(), Vec::new());
        let (mut stopped_with_play, mut cautioned, mut sent_off, mut shoot_out_shots) = (0, false, false, 0);
        let mut was_shooting = false;
        let mut t = 0.0;
        while !sim.game_over() && t < 4000.0 {
            sim.advance(t);
            let p = sim.next_packet();
            let bytes = crate::referee::gamecontroller::encode_control(&p).expect("every packet fits its version");
            assert_eq!(crate::referee::gamecontroller::decode_control(&bytes).as_ref(), Ok(&p));
            assert_eq!(p.version, version);
            if !states.contains(&p.state) {
                states.push(p.state);
            }
            if !plays.contains(&p.set_play) {
                plays.push(p.set_play);
            }
            if p.is_stopped() && p.set_play != SetPlay::NONE {
                stopped_with_play += 1;
            }
            let away = &p.teams[1];
            cautioned |= away.players[1].cautions == Some(1);
            sent_off |= away.players[1].penalty == Penalty::SENT_OFF;
            let shooting = p.game_phase == GamePhase::PENALTY_SHOOT_OUT && p.state == State::PLAYING;
            if shooting && !was_shooting {
                shoot_out_shots += 1;
                // One shooter against one goalkeeper; everybody else waits.
                let on: usize = p
                    .teams
                    .iter()
                    .map(|t| t.players.iter().take(4).filter(|r| r.penalty == Penalty::NONE).count())
                    .sum();
                assert!(on <= 2, "{on} robots on the field in a shoot-out");
            }
            was_shooting = shooting;
            t += 0.01;
        }
        assert!(sim.game_over(), "{version}: the game never ended");
        assert_eq!(
            states,
            vec![State::INITIAL, State::READY, State::SET, State::PLAYING, State::FINISHED],
            "{version}"
        );
        for play in [
            SetPlay::THROW_IN,
            SetPlay::DIRECT_FREE_KICK,
            SetPlay::INDIRECT_FREE_KICK,
            SetPlay::GOAL_KICK,
            SetPlay::CORNER_KICK,
            SetPlay::PENALTY_KICK,
        ] {
            assert!(plays.contains(&play), "{version}: {play:?} never sent ({plays:?})");
        }
        assert!(stopped_with_play > 0, "{version}: no set play was placed under a stop");
        assert!(cautioned && sent_off, "{version}: cautioned {cautioned}, sent off {sent_off}");
        assert_eq!(shoot_out_shots, 6, "{version}");
        let p = sim.packet();
        assert_eq!(p.game_phase, GamePhase::PENALTY_SHOOT_OUT);
        // 1-1 after the halves; the shoot-out goes 2-1 (goals = [[y, n, y], [y, n, n]]).
        assert_eq!(sim.score(), [3, 2], "{version}");
        assert_eq!((p.teams[0].penalty_shot, p.teams[0].single_shots), (3, 0b101));
        assert_eq!((p.teams[1].penalty_shot, p.teams[1].single_shots), (3, 0b001));
        // The robot sent off stays off, into the second half and beyond.
        assert_eq!(p.teams[1].players[1].penalty, Penalty::SENT_OFF);
    }
}

#[test]
fn a_stop_holds_the_set_play_and_penalty_clocks_but_not_the_game_clock() {
    let mut sim =
        GameControllerSimulator::new(&GameSimParams { auto: false, script: Vec::new(), ..hsl_game(false) }).unwrap();
    sim.advance(0.0);
    sim.command(&SimCommand::SetState(State::PLAYING)).unwrap();
    sim.advance(20.0);
    sim.command(&SimCommand::Penalise { team: 0, player: 2, penalty: Penalty::PUSHING }).unwrap();
    sim.command(&SimCommand::SetPlay { team: 1, set_play: SetPlay::THROW_IN }).unwrap();
    let p = sim.packet();
    assert_eq!((p.stopped, p.set_play, p.kicking_team), (Some(true), SetPlay::THROW_IN, Some(2)));
    let clock = p.secs_remaining;
    // Manual mode: the stop lasts until the operator ends it.
    sim.advance(40.0);
    let p = sim.packet();
    assert_eq!(p.secs_remaining, clock - 20);
    assert_eq!((p.secondary_time, p.teams[0].players[1].secs_till_unpenalised), (45, 30));
    sim.command(&SimCommand::Stop(false)).unwrap();
    sim.advance(50.0);
    let p = sim.packet();
    assert_eq!((p.stopped, p.secondary_time, p.teams[0].players[1].secs_till_unpenalised), (Some(false), 35, 20));
    // The SPL has no stop, no cautions and no STANDBY in the HSL.
    let mut spl = manual();
    assert!(matches!(spl.command(&SimCommand::Stop(true)), Err(SimError::NotInVersion { .. })));
    assert!(matches!(spl.command(&SimCommand::Caution { team: 0, player: 1 }), Err(SimError::NotInVersion { .. })));
    assert!(matches!(sim.command(&SimCommand::SetState(State::STANDBY)), Err(SimError::NotInVersion { .. })));
    assert!(matches!(
        sim.command(&SimCommand::SetPlay { team: 0, set_play: SetPlay::KICK_IN }),
        Err(SimError::NotInVersion { .. })
    ));
}

#[test]
fn a_second_caution_sends_off_and_v20_penalises_the_first() {
    for version in [GcVersion::V19, GcVersion::V20] {
        let p = GameSimParams { version, auto: false, script: Vec::new(), ..hsl_game(false) };
        let mut sim = GameControllerSimulator::new(&p).unwrap();
        sim.advance(0.0);
        sim.command(&SimCommand::Caution { team: 0, player: 3 }).unwrap();
        let r = sim.packet().teams[0].players[2];
        assert_eq!(r.cautions, Some(1));
        let first = if version == GcVersion::V20 { Penalty::CAUTIONED } else { Penalty::NONE };
        assert_eq!(r.penalty, first, "{version}");
        sim.command(&SimCommand::Caution { team: 0, player: 3 }).unwrap();
        let r = sim.packet().teams[0].players[2];
        assert_eq!((r.penalty, r.cautions, r.secs_till_unpenalised), (Penalty::SENT_OFF, Some(0), 0));
        let warned = sim.command(&SimCommand::Warn { team: 1, player: 1 });
        assert_eq!(warned.is_ok(), version == GcVersion::V19);
        if version == GcVersion::V19 {
            assert_eq!(sim.packet().teams[1].players[0].warnings, Some(1));
        }
    }
}

#[test]
fn the_fast_hsl_game_ends_too() {
    let mut sim = GameControllerSimulator::new(&hsl_game(true)).unwrap();
    let mut t = 0.0;
    while !sim.game_over() && t < 200.0 {
        sim.advance(t);
        t += 0.01;
    }
    assert!(sim.game_over() && sim.game_phase() == GamePhase::PENALTY_SHOOT_OUT, "{t} s");
}
