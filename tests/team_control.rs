//! Team control end to end: the station's set-up crosses the team network to
//! the agents of an embedded match, and their own records show they took it.

use std::time::{Duration, Instant};
use touchline_agent::worldstate::{GoalColour, Role};
use touchline_app::embedded::EmbeddedMatch;
use touchline_app::gui::ViewSource;
use touchline_app::station_view::StationView;
use touchline_app::team_control::ControlCommand;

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
}
