//! The MSL cursor panel driven by egui_kittest: its vx slider drives a robot
//! of an embedded match over the signed team network, its kick button
//! stays disabled without a ball in the gap, and its picture is a snapshot
//! under tests/snapshots/. A gamepad (a hub fed by hand) drives it only
//! while its dead-man is held, and an unplug stops the robot.

use egui_kittest::SnapshotOptions;
use egui_kittest::kittest::NodeT;
use egui_kittest::kittest::Queryable;
use std::sync::Arc;
use std::time::{Duration, Instant};
use touchline_agent::frames::Twist2;
use touchline_agent::league::LeagueProfile;
use touchline_agent::messages::{BatteryReading, KickerReading};
use touchline_agent::msl::odometry_pose::OdometryPose;
use touchline_agent::remote::grabber::{ArmReading, GrabberMode, GrabberReading};
use touchline_agent::remote::msl_telemetry::{CursorState, MslTelemetry};
use touchline_app::gui::cursor_panel::CursorPanel;
use touchline_app::gui::{Tool, basestation_harness, cursor_panel_harness};
use touchline_app::remote::gamepad_device::{GamepadHub, PadReading};
use touchline_app::remote::gamepad_mapping::{GamepadMapping, PadState, Trigger, load_mapping};
use touchline_app::runtime::embedded::EmbeddedMatch;
use touchline_app::station::view::StationView;

const SIZE: (u32, u32) = (520, 560);

/// A robot with no ball in its gap and a charging kicker.
fn view() -> StationView {
    let league = LeagueProfile::from_toml(include_str!("../../assets/leagues/msl.toml"), "msl.toml").unwrap();
    let mut view = StationView::empty(Arc::new(league));
    let arm = |raw, low, high| ArmReading { raw, low, high };
    view.telemetry.insert(
        2,
        MslTelemetry {
            robot: 2,
            time: 12.0,
            batteries: vec![BatteryReading { volts: 24.6, charge: 0.86 }, BatteryReading { volts: 12.4, charge: 0.9 }],
            compass: 0.35,
            imu_yaw: 0.31,
            odometry: OdometryPose { x: 1.25, y: -0.5, theta: 0.8 },
            velocity: Twist2::ZERO,
            kicker: KickerReading { volts: 212.0, ready: false },
            grabber: GrabberReading {
                mode: GrabberMode::Off,
                arms: [arm(215.0, 210.0, 742.0), arm(250.0, 245.0, 701.0)],
                barrier: false,
            },
            cursor: CursorState::default(),
        },
    );
    view
}

#[test]
fn without_a_ball_in_the_gap_kick_and_pass_do_nothing_and_the_panel_matches_its_snapshot() {
    let mut panel = CursorPanel::default();
    panel.robot = Some(2);
    let mut harness = cursor_panel_harness(panel, view(), SIZE);
    // With no ball in the gap both buttons are greyed out, and clicking them sends nothing.
    for label in ["Kick", "Pass"] {
        assert!(harness.get_by_label(label).accesskit_node().is_disabled(), "{label} should be disabled");
    }
    harness.get_by_label("Kick").click();
    harness.get_by_label("Pass").click();
    harness.run_steps(2);
    let sent = harness.state_mut().take_requests();
    assert!(!sent.is_empty(), "the panel drives the chosen robot");
    assert!(sent.iter().all(|r| r.command.strike.is_none() && r.robot == 2), "{sent:?}");
    // The same buttons fire once the barrier is on.
    let mut held = view();
    held.telemetry.get_mut(&2).unwrap().grabber.barrier = true;
    let mut panel = CursorPanel::default();
    panel.robot = Some(2);
    let mut armed = cursor_panel_harness(panel, held, SIZE);
    assert!(!armed.get_by_label("Kick").accesskit_node().is_disabled(), "the barrier enables Kick");
    armed.get_by_label("Kick").click();
    armed.run_steps(2);
    assert!(armed.state_mut().take_requests().iter().any(|r| r.command.strike.is_some()));
    let mut panel = CursorPanel::default();
    panel.robot = Some(2);
    let mut harness = cursor_panel_harness(panel, view(), SIZE);
    harness.snapshot_options("cursor_msl", &SnapshotOptions::new().threshold(2.0).max_failed_pixels(50));
}

#[test]
fn the_vx_slider_drives_a_robot_of_the_embedded_match() {
    let setup = touchline_app::setup::Setup::load(None).unwrap();
    let mut source = EmbeddedMatch::start(&setup, 11).unwrap();
    let mut harness = basestation_harness(&mut source, (1280, 800));
    harness.state_mut().tool = Some(Tool::Cursor);
    let deadline = Instant::now() + Duration::from_secs(20);
    let heard = |h: &mut egui_kittest::Harness<'_, touchline_app::gui::Basestation>| {
        h.run();
        h.state().cursor.robot.is_some()
    };
    while !heard(&mut harness) {
        // The robot buttons appear once robot 3 reports its body.
        if harness.query_by_label("3").is_some() {
            harness.get_by_label("3").click();
        }
        assert!(Instant::now() < deadline, "robot 3 never reported");
        std::thread::sleep(Duration::from_millis(20));
    }
    harness.run();
    let at = harness.state().cursor.shown.clone().expect("robot 3's telemetry").odometry;
    // Move the slider as an assistive tool would: the same path as a drag.
    harness.get_by_role_and_label(egui::accesskit::Role::Slider, "vx m/s").set_value_accesskit(0.6);
    harness.run();
    assert!((harness.state().cursor.vx - 0.6).abs() < 1e-6, "the slider set vx");
    let start = Instant::now();
    let (mut moved, mut taken) = (0.0, 0);
    while start.elapsed() < Duration::from_secs(10) && moved < 0.5 {
        harness.run();
        std::thread::sleep(Duration::from_millis(10));
        let error = harness.state().cursor_error.clone();
        assert!(error.is_none(), "{error:?}");
        if let Some(t) = &harness.state().cursor.shown {
            moved = (t.odometry.x - at.x).hypot(t.odometry.y - at.y);
            taken = t.cursor.commands;
        }
    }
    assert!(taken > 10 && moved >= 0.5, "moved {moved} m with {taken} commands taken");
}

#[test]
fn a_gamepad_drives_only_with_its_dead_man_an_unplug_stops_and_set_learns_a_button() {
    let map = GamepadMapping::builtin();
    let Trigger::Button(deadman) = map.deadman else { panic!("the default dead-man is a button") };
    let dir = std::env::temp_dir().join(format!("touchline-gui-gamepad-{}", std::process::id()));
    let path = dir.join("gamepad.toml");
    let hub = GamepadHub::manual(map.clone(), Some(path.clone()));
    let mut held = view();
    held.telemetry.get_mut(&2).unwrap().grabber.barrier = true;
    let mut panel = CursorPanel::default();
    panel.robot = Some(2);
    panel.attach_gamepad(hub.clone());
    let mut harness = cursor_panel_harness(panel, held, SIZE);
    let pad = |session, axes: &[(u16, f64)], buttons: &[u16]| PadReading {
        state: PadState {
            connected: true,
            session,
            axes: axes.iter().copied().collect(),
            buttons: buttons.iter().copied().collect(),
        },
        name: Some("Test pad".into()),
        status: "Test pad (/dev/input/event99)".into(),
    };
    let sent = |h: &mut egui_kittest::Harness<'_, CursorPanel>, r: PadReading| {
        hub.publish(r);
        h.run_steps(4);
        h.state_mut().take_requests()
    };
    let still =
        |s: &[touchline_net::codec::CursorRequest]| !s.is_empty() && s.iter().all(|r| r.command.motion.is_still());
    let up = [(map.msl.vx.code, if map.msl.vx.invert { -1.0 } else { 1.0 })];
    assert!(still(&sent(&mut harness, pad(1, &up, &[]))), "the stick alone does not move it");
    let driving = sent(&mut harness, pad(1, &up, &[deadman]));
    let last = driving.last().expect("commands while driving").command.motion;
    assert!(
        matches!(last, touchline_agent::remote::cursor::CursorMotion::Wheels { vx, vy: 0.0, omega: 0.0 } if vx > 0.0),
        "{last:?}"
    );
    harness.get_by_label("Gamepad: Test pad");
    let kicks = |s: &[touchline_net::codec::CursorRequest]| s.iter().filter(|r| r.command.strike.is_some()).count();
    assert_eq!(kicks(&sent(&mut harness, pad(1, &up, &[deadman, map.msl.kick]))), 1, "a held kick button kicks once");
    assert_eq!(kicks(&sent(&mut harness, pad(1, &up, &[deadman, map.msl.kick]))), 0);
    assert!(still(&sent(&mut harness, PadReading::default())), "unplugged: it stops");
    assert_eq!(harness.state().vx, 0.0);
    assert!(still(&sent(&mut harness, pad(2, &up, &[deadman]))), "back with the trigger held: still");
    assert!(still(&sent(&mut harness, pad(2, &up, &[]))));
    // Learn the kick on BTN_WEST (308), save, then go back to the default.
    harness.get_by_label("Gamepad: Test pad").click();
    harness.run_steps(2);
    let sets = harness.get_all_by_label("Set").count();
    assert_eq!(sets, 6, "one per role");
    harness.get_all_by_label("Set").nth(4).expect("the kick's Set").click();
    harness.run_steps(2);
    sent(&mut harness, pad(2, &[], &[308]));
    assert_eq!(hub.mapping().msl.kick, 308);
    harness.get_by_label("Save mapping").click();
    harness.run_steps(2);
    assert_eq!(load_mapping(&path).unwrap().msl.kick, 308);
    harness.get_by_label("Reset to default").click();
    harness.run_steps(2);
    assert_eq!(hub.mapping(), map);
    std::fs::remove_dir_all(&dir).unwrap();
}
