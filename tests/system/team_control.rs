//! Team control end to end: the station's set-up crosses the team network to
//! the agents of an embedded match, and their own records show they took it.

use std::time::{Duration, Instant};
use touchline_agent::play::formation::FormationName;
use touchline_agent::worldstate::{GoalColour, Role};
use touchline_app::gui::ViewSource;
use touchline_app::remote::team_control::ControlCommand;
use touchline_app::runtime::embedded::EmbeddedMatch;
use touchline_app::station::view::StationView;

/// Snapshots until `done` holds, for up to 20 s (only that long when broken).
fn wait_for(source: &mut EmbeddedMatch, what: &str, done: impl Fn(&StationView) -> bool) -> StationView {
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let view = source.snapshot();
        if done(&view) {
            return view;
        }
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn robots_take_the_switch_the_fixed_role_and_the_goal_side() {
    let setup = touchline_app::setup::Setup::load(None).unwrap();
    let mut source = EmbeddedMatch::start(&setup, 7).unwrap();
    wait_for(&mut source, "five robots", |v| v.robots.len() == 5);
    source.command(ControlCommand::Running { robot: Some(2), on: false });
    source.command(ControlCommand::ForcedRole { robot: 4, role: Some(Role::Goalie) });
    let view = wait_for(&mut source, "robots 2 and 4 to take their set-up", |v| {
        v.robots.values().all(|e| v.control.taken(&e.shared.robot))
    });
    let record = |id| view.robots[&id].shared.robot;
    assert!(!record(2).flags.running && record(3).flags.running);
    assert!(record(4).flags.role_forced && record(4).role == Role::Goalie);
    // The whole team back on, and defending the other goal.
    source.command(ControlCommand::Running { robot: None, on: true });
    source.command(ControlCommand::Goal(GoalColour::Blue));
    let view = wait_for(&mut source, "the team to turn round", |v| {
        v.robots.values().all(|e| v.control.taken(&e.shared.robot))
    });
    assert!(view.robots.values().all(|e| e.shared.robot.flags.running && e.shared.robot.goal == GoalColour::Blue));
    // The whole team into the defensive shape: every record names it.
    assert!(view.robots.values().all(|e| view.control.formation_of(&e.shared.robot) == Some("2-1 diamond")));
    source.command(ControlCommand::Formation(FormationName::new("defensive 3-back").unwrap()));
    let view = wait_for(&mut source, "the team to take the defensive formation", |v| {
        v.robots.values().all(|e| v.control.taken(&e.shared.robot))
    });
    for e in view.robots.values() {
        assert_eq!(view.control.formation_of(&e.shared.robot), Some("defensive 3-back"));
        assert_eq!(e.shared.robot.formation, 1);
    }
}

#[test]
fn the_referee_buttons_call_the_hosted_game_and_the_robots_obey() {
    use touchline_agent::messages::{RefereePhase, SetPiece};
    use touchline_agent::worldstate::TeamColour;
    use touchline_app::referee::manual::RefereeCall;
    use touchline_net::referee::refbox::Command;
    let setup = touchline_app::setup::Setup::load(None).unwrap();
    let mut source = EmbeddedMatch::start(&setup, 8).unwrap();
    wait_for(&mut source, "five robots", |v| v.robots.len() == 5);
    source.referee(RefereeCall::team(Command::FREEKICK, TeamColour::Magenta)).unwrap();
    source.referee(RefereeCall::robot(Command::YELLOW_CARD, TeamColour::Cyan, 3)).unwrap();
    // The simulated world itself (its referee is what the view shows) takes the call.
    let view = wait_for(&mut source, "the free kick", |v| {
        v.referee.is_some_and(|r| r.phase == RefereePhase::Prepare && r.set_piece == SetPiece::FreeKick)
    });
    assert_eq!(view.referee.unwrap().kicker, Some(TeamColour::Magenta));
    wait_for(&mut source, "robot 3 to sit out", |v| v.robots[&3].shared.robot.role == Role::Penalized);
    source.referee(RefereeCall::both(Command::START)).unwrap();
    wait_for(&mut source, "play", |v| v.referee.is_some_and(|r| r.phase == RefereePhase::Play));
    // A card needs a robot: refused, with the reason.
    let e = source.referee(RefereeCall::team(Command::RED_CARD, TeamColour::Cyan)).unwrap_err();
    assert!(e.contains("robotID"), "{e}");
}
