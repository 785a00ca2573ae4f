//! The joint puppeteer (thesis §6.2.1) driven by egui_kittest: the View
//! menu opens it; a stiffness set in the panel reaches the hosted SPL
//! robot's simulated body; captured poses export to a slot-behaviour file
//! and import back the same; a click on a limb of the robot's figure
//! selects its joint in the table; and a rendered snapshot of the panel.

use egui_kittest::Harness;
use egui_kittest::SnapshotOptions;
use egui_kittest::kittest::{NodeT, Queryable};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use touchline_agent::humanoid::camera_pose::ImuAngles;
use touchline_agent::humanoid::humanoid_remote::{HumanoidTelemetry, JointTelemetry, RemoteMode};
use touchline_agent::humanoid::slot_behaviour::SlotBehaviour;
use touchline_agent::league::LeagueProfile;
use touchline_app::gui::puppeteer_panel::{ROBOT_FIGURE_LABEL, ViewKind};
use touchline_app::gui::{Basestation, RemoteCommand, Tool, ViewSource, basestation_harness};
use touchline_app::runtime::spl_embedded::SplEmbedded;
use touchline_app::setup::Setup;
use touchline_app::station::view::StationView;

const SIZE: (u32, u32) = (1280, 800);
/// As tests/gui/basestation.rs: software and GPU rasterisers differ a little on edges.
const SNAPSHOT_THRESHOLD: f32 = 2.0;
const SNAPSHOT_MAX_FAILED_PIXELS: usize = 50;

fn spl() -> Arc<LeagueProfile> {
    Arc::new(LeagueProfile::from_toml(include_str!("../../assets/leagues/spl.toml"), "spl.toml").unwrap())
}

/// A fixed view, and the commands the panel sent.
struct Fixed {
    view: Arc<Mutex<StationView>>,
    sent: Arc<Mutex<Vec<RemoteCommand>>>,
}

impl ViewSource for Fixed {
    fn snapshot(&mut self) -> StationView {
        self.view.lock().unwrap().clone()
    }
    fn remote(&mut self, command: RemoteCommand) -> Result<(), String> {
        self.sent.lock().unwrap().push(command);
        Ok(())
    }
}

/// A standing NAO with its arms a little out, puppeteered with the motors off.
fn telemetry(arm: f64) -> HumanoidTelemetry {
    let model = touchline_agent::humanoid::body_model::BodyModel::builtin_nao();
    let joints = model
        .joints()
        .iter()
        .map(|j| {
            let angle = match j.name.as_str() {
                "LShoulderPitch" => arm,
                "RShoulderPitch" => 1.4,
                "LShoulderRoll" => 0.25,
                "RShoulderRoll" => -0.25,
                "HeadPitch" => 0.1,
                _ => 0.0,
            }
            .clamp(j.min, j.max);
            JointTelemetry { angle, target: angle, stiffness: 0.0 }
        })
        .collect();
    HumanoidTelemetry {
        robot: 1,
        time: 12.0,
        mode: RemoteMode::Puppeteer,
        motors: false,
        joints,
        imu: ImuAngles { roll: 0.021, pitch: -0.014 },
        ..HumanoidTelemetry::default()
    }
}

fn fixed(arm: f64) -> (Fixed, Arc<Mutex<StationView>>) {
    let mut view = StationView::empty(spl());
    view.source = "test".into();
    view.humanoid.insert(1, telemetry(arm));
    let view = Arc::new(Mutex::new(view));
    (Fixed { view: view.clone(), sent: Arc::new(Mutex::new(Vec::new())) }, view)
}

#[test]
fn the_panels_menu_opens_the_puppeteer() {
    let (mut source, _) = fixed(0.5);
    let mut harness = basestation_harness(&mut source, SIZE);
    harness.get_by_label("Panels").click();
    harness.run_steps(2);
    harness.get_by_role_and_label(egui::accesskit::Role::CheckBox, "Joint puppeteer").click();
    harness.run_steps(2);
    harness.key_press(egui::Key::Escape);
    harness.run_steps(3);
    assert_eq!(harness.state().tool, Some(Tool::Puppeteer));
    harness.get_by_label("Capture pose");
    harness.get_by_label("Motors enabled");
}

/// On a wheeled team the humanoid tools say they need a humanoid, and how to
/// start one, instead of listing robots they cannot drive.
#[test]
fn on_an_msl_team_the_humanoid_tools_say_how_to_start_a_humanoid() {
    let msl = Setup::load(None).unwrap().profile;
    let view = Arc::new(Mutex::new(StationView::empty(msl)));
    let mut source = Fixed { view, sent: Arc::new(Mutex::new(Vec::new())) };
    let mut harness = basestation_harness(&mut source, SIZE);
    for tool in [Tool::Puppeteer, Tool::SplCursor] {
        harness.state_mut().tool = Some(tool);
        harness.run_steps(2);
        harness.get_by_label_contains("wheeled robots, no joints to drive");
        harness.get_by_label("touchline --spl");
        harness.get_by_label("touchline agent --league spl --robot 1 &");
        assert!(harness.query_by_label("Connected").is_none() && harness.query_by_label("Drive").is_none());
    }
    // For looking at: the notice as the user sees it.
    let out = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gui-needs-a-humanoid.png");
    harness.render().unwrap().save(&out).unwrap();
}

/// Runs frames until `done` holds; fails after a long while (a loaded machine runs the match slowly).
fn wait_until(harness: &mut Harness<'_, Basestation>, what: &str, done: impl Fn(&Basestation) -> bool) {
    let end = Instant::now() + Duration::from_secs(60);
    while !done(harness.state()) {
        assert!(Instant::now() < end, "{what}: never happened");
        harness.run_steps(1);
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_stiffness_change_in_the_panel_reaches_the_simulated_body() {
    let team = Setup::load(None).unwrap().team;
    let mut source = SplEmbedded::start(spl(), 3, None, &team).unwrap();
    let watch = source.body_watch();
    let mut harness = basestation_harness(&mut source, SIZE);
    harness.state_mut().tool = Some(Tool::Puppeteer);
    harness.run_steps(2);
    harness.get_by_label("Connected").click();
    wait_until(&mut harness, "robot 1 reports", |s| s.puppeteer.telemetry().is_some());
    let arm = harness.state().puppeteer.model().joint_id("LShoulderPitch").unwrap().index();
    harness.state_mut().puppeteer.stiffness[arm] = Some(0.3);
    wait_until(&mut harness, "stiffness 0.3 on the body", |_| {
        watch.body(1).is_some_and(|b| (b.stiffness[arm] - 0.3).abs() < 1e-6)
    });
    // The robot reports it back, and the panel shows it.
    wait_until(&mut harness, "the telemetry shows it", |s| {
        s.puppeteer.telemetry().is_some_and(|t| (t.joints[arm].stiffness - 0.3).abs() < 1e-6)
    });
    // Motors off: every joint passive.
    harness.get_by_label("Motors enabled").click();
    wait_until(&mut harness, "limp", |_| watch.body(1).is_some_and(|b| b.stiffness.iter().all(|s| *s == 0.0)));
}

#[test]
fn captured_poses_export_and_import_back_the_same() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gui-puppeteer-export");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("wave.toml");
    let (mut source, view) = fixed(0.5);
    let mut harness = basestation_harness(&mut source, SIZE);
    harness.state_mut().tool = Some(Tool::Puppeteer);
    harness.run_steps(2);
    for arm in [0.5, -0.8, 1.2] {
        view.lock().unwrap().humanoid.insert(1, telemetry(arm));
        harness.run_steps(2);
        // By accessibility: the button may sit below the tab's fold, in its scroll area.
        harness.get_by_label("Capture pose").click_accesskit();
        harness.run_steps(2);
    }
    harness.state_mut().puppeteer.poses[1].duration_s = 0.6;
    harness.state_mut().puppeteer.name = "wave".into();
    harness.state_mut().puppeteer.file = file.display().to_string();
    harness.get_by_label("Export").click_accesskit();
    harness.run_steps(2);
    assert!(matches!(&harness.state().puppeteer.status, Some((true, _))), "{:?}", harness.state().puppeteer.status);
    let captured = harness.state().puppeteer.poses.clone();
    // The file is a slot behaviour as the assets hold them.
    let model = harness.state().puppeteer.model().clone();
    let b = SlotBehaviour::from_toml(&std::fs::read_to_string(&file).unwrap(), "wave.toml", &model).unwrap();
    assert_eq!((b.name.as_str(), b.keyframes.len()), ("wave", 3));
    harness.state_mut().puppeteer.poses.clear();
    harness.run_steps(1);
    harness.get_by_label("Import").click_accesskit();
    harness.run_steps(2);
    assert!(
        matches!(&harness.state().puppeteer.status, Some((true, m)) if m.contains("imported")),
        "{:?}",
        harness.state().puppeteer.status
    );
    assert_eq!(harness.state().puppeteer.poses, captured);
}

/// Presses and releases the primary button at `at`: a click.
fn click_at(harness: &mut Harness<'_, Basestation>, at: egui::Pos2) {
    harness.hover_at(at);
    harness.drag_at(at);
    harness.step();
    harness.drop_at(at);
    harness.run_steps(2);
}

/// Whether a row of the joint table (a selectable label named `joint`) is selected.
fn row_selected(harness: &Harness<'_, Basestation>, joint: &str) -> bool {
    harness.query_all_by_label(joint).any(|n| n.accesskit_node().toggled() == Some(egui::accesskit::Toggled::True))
}

#[test]
fn a_click_on_a_limb_of_the_figure_selects_its_joint_in_the_table() {
    let (mut source, _) = fixed(0.5);
    let mut harness = basestation_harness(&mut source, SIZE);
    {
        let s = harness.state_mut();
        s.tool = Some(Tool::Puppeteer);
        s.puppeteer.connected = true;
        s.puppeteer.set_motors(false);
    }
    harness.run_steps(3);
    let figure = harness.get_by_label(ROBOT_FIGURE_LABEL).rect();
    assert!(figure.width() > 300.0 && figure.height() > 200.0, "{figure:?}");
    assert!(row_selected(&harness, "HeadYaw") && !row_selected(&harness, "LKneePitch"));
    // The left shin, in the front view: the knee turns it.
    let shin = harness.state().puppeteer.figure().unwrap().bone_on_screen(ViewKind::Front, "LKneePitch").unwrap();
    assert!(figure.contains(shin), "{shin:?} outside {figure:?}");
    click_at(&mut harness, shin);
    let knee = harness.state().puppeteer.model().joint_id("LKneePitch").unwrap().index();
    assert_eq!(harness.state().puppeteer.joint, knee);
    assert!(row_selected(&harness, "LKneePitch") && !row_selected(&harness, "HeadYaw"));
    // The right forearm in the side view: the elbow roll.
    let forearm = harness.state().puppeteer.figure().unwrap().bone_on_screen(ViewKind::Side, "RElbowRoll").unwrap();
    click_at(&mut harness, forearm);
    assert!(row_selected(&harness, "RElbowRoll") && !row_selected(&harness, "LKneePitch"));
    // For looking at: the panel with the figure, the forearm selected.
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gui-puppeteer-figure.png");
    harness.render().unwrap().save(&out).unwrap();
}

#[test]
fn the_puppeteer_matches_snapshot() {
    let (mut source, view) = fixed(0.5);
    let mut harness = basestation_harness(&mut source, SIZE);
    harness.ctx.set_theme(egui::Theme::Dark);
    {
        let s = harness.state_mut();
        s.tool = Some(Tool::Puppeteer);
        s.puppeteer.connected = true;
        s.puppeteer.set_motors(false);
    }
    harness.run_steps(2);
    for arm in [0.5, -0.8] {
        view.lock().unwrap().humanoid.insert(1, telemetry(arm));
        harness.run_steps(2);
        harness.state_mut().puppeteer.capture();
    }
    {
        // A target apart from the measured pose, for the ghost to show, and a selected joint.
        let p = &mut harness.state_mut().puppeteer;
        p.file = "wave.toml".into();
        for (joint, deg) in [("RHipPitch", -40.0f64), ("RKneePitch", 70.0), ("RAnklePitch", -30.0)] {
            let i = p.model().joint_id(joint).unwrap().index();
            p.targets[i] = Some(deg.to_radians());
        }
        assert!(p.select_joint("LElbowYaw"));
    }
    harness.run_steps(4);
    let options = SnapshotOptions::new().threshold(SNAPSHOT_THRESHOLD).max_failed_pixels(SNAPSHOT_MAX_FAILED_PIXELS);
    harness.snapshot_options("puppeteer", &options);
}

#[test]
fn the_spl_cursor_walk_slider_makes_the_simulated_humanoid_walk() {
    let team = Setup::load(None).unwrap().team;
    let mut source = SplEmbedded::start(spl(), 4, None, &team).unwrap();
    let watch = source.body_watch();
    let mut harness = basestation_harness(&mut source, SIZE);
    harness.get_by_label("Panels").click();
    harness.run_steps(2);
    harness.get_by_role_and_label(egui::accesskit::Role::CheckBox, "Cursor (SPL)").click();
    harness.run_steps(2);
    harness.key_press(egui::Key::Escape);
    harness.run_steps(3);
    assert_eq!(harness.state().tool, Some(Tool::SplCursor));
    wait_until(&mut harness, "robot 1 heard", |s| s.spl_cursor.robot == 1 && !s.spl_cursor.driving);
    harness.get_by_label("Drive").click();
    harness.state_mut().spl_cursor.x_percent = 80.0;
    wait_until(&mut harness, "robot 1 walks forward", |_| watch.body(1).is_some_and(|b| b.velocity.vx > 0.1));
    wait_until(&mut harness, "the telemetry shows the walk", |s| {
        s.spl_cursor.status.is_none() && harness_view_walk(s).is_some_and(|x| (x - 0.8).abs() < 1e-3)
    });
    // Stop: it stands again.
    harness.get_by_role_and_label(egui::accesskit::Role::Button, "Stop").click();
    wait_until(&mut harness, "robot 1 stands", |_| watch.body(1).is_some_and(|b| b.velocity.vx.abs() < 1e-6));
}

/// The forward walk fraction robot 1 reports, as the cursor panel last saw it.
fn harness_view_walk(s: &Basestation) -> Option<f64> {
    s.spl_cursor.last_telemetry().map(|t| t.walk.x)
}

#[test]
fn the_spl_cursor_matches_snapshot() {
    let (mut source, view) = fixed(0.0);
    {
        let mut v = view.lock().unwrap();
        let t = v.humanoid.get_mut(&1).unwrap();
        t.mode = RemoteMode::Cursor;
        t.cursor_active = true;
        t.motors = true;
        t.walk =
            touchline_agent::motion::walk_primitives::WalkCommand { x: 0.6, y: 0.0, theta: -0.2, step_frequency: 2.0 };
    }
    let mut harness = basestation_harness(&mut source, SIZE);
    harness.ctx.set_theme(egui::Theme::Dark);
    {
        let s = harness.state_mut();
        s.tool = Some(Tool::SplCursor);
        s.spl_cursor.driving = true;
        s.spl_cursor.x_percent = 60.0;
        s.spl_cursor.theta_percent = -20.0;
        s.spl_cursor.editing = true;
    }
    harness.run_steps(4);
    let options = SnapshotOptions::new().threshold(SNAPSHOT_THRESHOLD).max_failed_pixels(SNAPSHOT_MAX_FAILED_PIXELS);
    harness.snapshot_options("cursor_spl", &options);
}
