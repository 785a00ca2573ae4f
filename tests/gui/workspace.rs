//! The workspace (issue 22): a tool beside the field in one window, a plot
//! that follows the replay, a layout that survives a restart, and files
//! dropped onto the window.

use egui_kittest::kittest::Queryable;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};
use touchline_app::gui::{
    Basestation, FIELD_VIEW_LABEL, FieldLayers, PLOT_LABEL, PlotPanel, Preset, Tab, Tool, ViewSource,
    basestation_harness, settings,
};
use touchline_app::runtime::embedded::EmbeddedMatch;
use touchline_app::setup::Setup;
use touchline_app::station::numeric_fields::{Channel, SeriesKey};
use touchline_app::station::view::StationView;

const SIZE: (u32, u32) = (1280, 800);
type BaseHarness<'a> = egui_kittest::Harness<'a, Basestation>;

/// Runs frames until `done`, or fails saying `what` never happened.
fn wait_until(harness: &mut BaseHarness<'_>, what: &str, limit: Duration, done: impl Fn(&Basestation) -> bool) {
    let end = Instant::now() + limit;
    while !done(harness.state()) {
        assert!(Instant::now() < end, "{what} never happened");
        harness.run_steps(1);
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Ticks `label` in the Panels menu and closes the menu.
fn tick_panel(harness: &mut BaseHarness<'_>, label: &str) {
    harness.get_by_label("Panels").click();
    harness.run_steps(2);
    harness.get_by_role_and_label(egui::accesskit::Role::CheckBox, label).click();
    harness.run_steps(2);
    harness.key_press(egui::Key::Escape);
    harness.run_steps(2);
}

/// The cursor opens beside the field: driving robot 3 moves it in the very
/// field view that stays on screen, its shared pose and its drawn disc.
#[test]
fn the_cursor_beside_the_field_drives_a_robot_the_field_shows_moving() {
    let setup = Setup::load(None).unwrap();
    let mut source = EmbeddedMatch::start(&setup, 11).unwrap();
    let mut harness = basestation_harness(&mut source, SIZE);
    tick_panel(&mut harness, "Cursor (MSL)");
    assert_eq!(harness.state().tool, Some(Tool::Cursor));
    harness.get_by_label(FIELD_VIEW_LABEL);
    let end = Instant::now() + Duration::from_secs(20);
    while harness.state().cursor.robot != Some(3) {
        assert!(Instant::now() < end, "robot 3 never reported its body");
        // The robot buttons appear once the robots report their bodies.
        if let Some(button) = harness.query_by_role_and_label(egui::accesskit::Role::Button, "3") {
            button.click();
        }
        harness.run_steps(1);
        std::thread::sleep(Duration::from_millis(20));
    }
    let pose = |h: &BaseHarness<'_>| h.state().last_view().and_then(|v| v.robots.get(&3)).map(|e| e.shared.robot.pose);
    wait_until(&mut harness, "robot 3's shared state", Duration::from_secs(20), |s| {
        s.last_view().is_some_and(|v| v.robots.contains_key(&3))
    });
    let before = pose(&harness).unwrap();
    harness.get_by_role_and_label(egui::accesskit::Role::Slider, "vx m/s").set_value_accesskit(0.8);
    harness.run_steps(2);
    let moved = |s: &Basestation| {
        let now = s.last_view().and_then(|v| v.robots.get(&3)).map(|e| e.shared.robot.pose).unwrap();
        (now.position.x - before.position.x).hypot(now.position.y - before.position.y)
    };
    wait_until(&mut harness, "robot 3 moving half a metre", Duration::from_secs(15), |s| moved(s) >= 0.5);
    // Both stay on screen together: the field and the cursor's controls.
    harness.get_by_label(FIELD_VIEW_LABEL);
    harness.get_by_label("Stop");
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cursor_beside_field.png");
    harness.render().unwrap().save(&out).unwrap();
}

/// A source with nothing live: only the replay has robots.
struct Idle(StationView);

impl ViewSource for Idle {
    fn snapshot(&mut self) -> StationView {
        self.0.clone()
    }
}

/// A plot shows the whole log with the player's cursor across it, follows
/// the cursor as it moves, and a click on the plot moves the cursor.
#[test]
fn a_plot_follows_the_replay_cursor_and_a_click_seeks() {
    let setup = Setup::load(None).unwrap();
    let (bytes, _) = touchline_app::station::scrub_load::synthetic_log(0.5, 3).unwrap();
    let mut source = Idle(StationView::empty(setup.profile.clone()));
    let mut harness = basestation_harness(&mut source, SIZE);
    harness.state_mut().apply_preset(Preset::Replay);
    let key = SeriesKey { robot: Some(1), channel: Channel::Shared, path: "/robot/localization_quality".into() };
    harness.state_mut().plots.insert(0, PlotPanel::default());
    harness.state_mut().plots.get_mut(&0).unwrap().add(key);
    harness.state_mut().player.open_bytes(bytes, "synthetic", setup.profile.clone());
    wait_until(&mut harness, "the log sampled", Duration::from_secs(60), |s| {
        s.plots[&0].replay_points(0).is_some_and(|p| p.len() > 100)
    });
    let points = harness.state().plots[&0].replay_points(0).unwrap().to_vec();
    let duration = harness.state().player.clock().unwrap().duration_s();
    assert!(points.first().unwrap().x < 1.0 && points.last().unwrap().x > duration - 1.0, "the whole log");
    harness.get_by_label(PLOT_LABEL);
    for at in [5.0, 20.0] {
        harness.state_mut().player.seek_s(at);
        harness.run_steps(2);
        let cursor = harness.state().plots[&0].cursor_s().unwrap();
        assert!((cursor - at).abs() < 0.2, "the plot's cursor {cursor} s follows the player's {at} s");
    }
    let rect = harness.state().plots[&0].plot_rect().unwrap();
    // A click a quarter of the way across: the cursor jumps there, away from 20 s.
    let at = egui::pos2(rect.left() + rect.width() * 0.25, rect.center().y);
    harness.hover_at(at);
    harness.drag_at(at);
    harness.step();
    harness.drop_at(at);
    harness.run_steps(3);
    let after = harness.state().player.clock().unwrap().elapsed_s();
    assert!(after < 15.0, "the click moved the cursor to {after} s");
    let plot_cursor = harness.state().plots[&0].cursor_s().unwrap();
    assert!((plot_cursor - after).abs() < 0.2, "and the plot follows it");
}

/// What the operator arranged is what the next start shows: the dock, the
/// extra field view's layers, the plots' series, the own layout, the theme.
#[test]
fn a_layout_survives_a_restart() {
    let dir = std::env::temp_dir().join(format!("touchline-gui-workspace-{}", std::process::id()));
    let path = dir.join("gui.toml");
    let mut station = Basestation::with_preset(Preset::Drive);
    station.open(Tab::Tool(Tool::Puppeteer));
    station.open(Tab::Field(1));
    station.fields.get_mut(&1).unwrap().layers = FieldLayers::all();
    station.workspace.close(Tab::TeamTable);
    let key = SeriesKey { robot: Some(4), channel: Channel::Telemetry, path: "/kicker/voltage".into() };
    station.plots.get_mut(&0).unwrap().add(key.clone());
    station.my_layout = Some(Preset::Calibrate.workspace());
    station.theme = touchline_app::gui::Theme::Light;
    station.recent_files.add("logs", Path::new("/tmp/match-1.mcap"));
    settings::save(&path, &station.settings()).unwrap();
    let restarted = Basestation::from_settings(&settings::load(&path).unwrap());
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(restarted.workspace.tabs(), station.workspace.tabs());
    assert_eq!(restarted.workspace, station.workspace);
    assert_eq!(restarted.fields[&1].layers, FieldLayers::all());
    assert!(restarted.plots[&0].series.contains(&key));
    assert_eq!(restarted.my_layout, station.my_layout);
    assert_eq!(restarted.recent_files.paths("logs"), [PathBuf::from("/tmp/match-1.mcap")]);
    assert_eq!(restarted.settings(), station.settings());
}

/// Stands in for the window system's dropped file.
#[derive(Debug)]
struct Dropped(PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &Path {
        &self.0
    }

    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

/// A log dropped onto the window replays; anything else says what it takes.
#[test]
fn a_log_dropped_onto_the_window_replays() {
    let setup = Setup::load(None).unwrap();
    let dir = std::env::temp_dir().join(format!("touchline-gui-drop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let log = dir.join("dropped.mcap");
    std::fs::write(&log, touchline_app::station::scrub_load::synthetic_log(0.2, 1).unwrap().0).unwrap();
    let notes = dir.join("notes.txt");
    std::fs::write(&notes, "not a log").unwrap();
    let mut source = Idle(StationView::empty(setup.profile.clone()));
    let mut harness = basestation_harness(&mut source, SIZE);
    harness.input_mut().dropped_files.push(Arc::new(Dropped(notes)));
    harness.run_steps(2);
    assert!(harness.state().drop_error.as_deref().is_some_and(|e| e.contains("drop a log")));
    assert!(!harness.state().player.is_replaying());
    harness.input_mut().dropped_files.push(Arc::new(Dropped(log)));
    harness.run_steps(3);
    assert!(harness.state().player.is_replaying(), "{:?}", harness.state().player.message);
    assert!(harness.state().workspace.is_open(Tab::LogPlayer));
    assert!(harness.state().drop_error.is_none());
    std::fs::remove_dir_all(&dir).unwrap();
}
