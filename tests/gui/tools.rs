//! The sonar lab and lob analyzer panels driven by egui_kittest: found by
//! label, edited by clicks, reached from the top bar, and rendered
//! snapshots kept under tests/snapshots/.

use egui_kittest::SnapshotOptions;
use egui_kittest::kittest::Queryable;
use std::sync::Arc;
use touchline_agent::league::LeagueProfile;
use touchline_app::gui::{
    FIELD_VIEW_LABEL, LOB_PARABOLAS_LABEL, LOB_SCAN_LABEL, LobAnalyzerPanel, SONAR_VIEW_LABEL, SonarLabPanel, Tab,
    Tool, ViewSource, basestation_harness, lob_analyzer_harness, sonar_lab_harness,
};
use touchline_app::station::view::StationView;

const SIZE: (u32, u32) = (1280, 800);
/// As tests/gui/basestation.rs: software and GPU rasterisers differ a little on edges.
const SNAPSHOT_THRESHOLD: f32 = 2.0;
const SNAPSHOT_MAX_FAILED_PIXELS: usize = 50;

fn options() -> SnapshotOptions {
    SnapshotOptions::new().threshold(SNAPSHOT_THRESHOLD).max_failed_pixels(SNAPSHOT_MAX_FAILED_PIXELS)
}

#[test]
fn sonar_lab_after_the_default_scenario_matches_snapshot() {
    let mut panel = SonarLabPanel::default();
    panel.show_sections = true;
    panel.run();
    assert_eq!(panel.result().unwrap().figures.hits, 0);
    let mut harness = sonar_lab_harness(panel, SIZE);
    harness.get_by_label(SONAR_VIEW_LABEL);
    harness.get_by_label("Run");
    harness.get_by_label("run 1");
    harness.snapshot_options("sonar_lab", &options());
}

#[test]
fn clicking_the_canvas_adds_an_obstacle_and_run_plays_it() {
    let mut harness = sonar_lab_harness(SonarLabPanel::default(), SIZE);
    assert!(harness.state().result().is_none());
    let before = harness.state().scenario.obstacles.len();
    harness.get_by_label(SONAR_VIEW_LABEL).click();
    harness.run_steps(2);
    assert_eq!(harness.state().scenario.obstacles.len(), before + 1);
    assert_eq!(harness.state().scenario.id, 0, "an edited scenario is a drawn one");
    harness.get_by_label("Run").click();
    harness.run_steps(2);
    let result = harness.state().result().expect("the drawn scenario was played");
    assert_eq!(result.scenario.obstacles.len(), before + 1);
}

#[test]
fn lob_analyzer_after_capture_matches_snapshot() {
    let mut panel = LobAnalyzerPanel::default();
    panel.capture();
    panel.select_kick(4);
    let mut harness = lob_analyzer_harness(panel, SIZE);
    harness.get_by_label(LOB_SCAN_LABEL);
    harness.get_by_label(LOB_PARABOLAS_LABEL);
    harness.get_by_label("Save table");
    harness.snapshot_options("lob_analyzer", &options());
}

struct Empty(StationView);

impl ViewSource for Empty {
    fn snapshot(&mut self) -> StationView {
        self.0.clone()
    }
}

/// A tool opens as a tab beside the field, which stays in view; tools share
/// a leaf, the newest in front.
#[test]
fn the_panels_menu_opens_each_tool_beside_the_field() {
    let league = LeagueProfile::from_toml(include_str!("../../assets/leagues/msl.toml"), "msl.toml").unwrap();
    let mut source = Empty(StationView::empty(Arc::new(league)));
    let mut harness = basestation_harness(&mut source, SIZE);
    assert_eq!(harness.state().tool, None);
    let open = |harness: &mut egui_kittest::Harness<'_, touchline_app::gui::Basestation>, label: &str| {
        harness.get_by_label("Panels").click();
        harness.run_steps(2);
        // The menu's switch, not the tab of the same name.
        harness.get_by_role_and_label(egui::accesskit::Role::CheckBox, label).click();
        harness.run_steps(2);
        harness.key_press(egui::Key::Escape);
        harness.run_steps(3);
    };
    open(&mut harness, "Sonar lab");
    assert_eq!(harness.state().tool, Some(Tool::SonarLab));
    harness.get_by_label(SONAR_VIEW_LABEL);
    harness.get_by_label(FIELD_VIEW_LABEL);
    open(&mut harness, "Lob analyzer");
    assert_eq!(harness.state().tool, Some(Tool::LobAnalyzer));
    harness.get_by_label(LOB_SCAN_LABEL);
    assert!(harness.query_by_label(SONAR_VIEW_LABEL).is_none(), "the sonar lab's tab is behind");
    harness.get_by_label(FIELD_VIEW_LABEL);
    // Unticked, the lob analyzer's tab closes and the sonar lab is in front again.
    open(&mut harness, "Lob analyzer");
    assert!(!harness.state().workspace.is_open(Tab::Tool(Tool::LobAnalyzer)));
    harness.get_by_label(SONAR_VIEW_LABEL);
}
