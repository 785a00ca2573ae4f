//! The camera calibration panel (thesis §6.2.2) driven by egui_kittest:
//! an angle moves the drawn overlay, "Auto calibrate" finds the simulated
//! robot's hidden offsets, "Save" writes a config that loads back, image
//! files are opened, the View menu opens the tool, and a rendered snapshot
//! of the calibrated panel (grid on the chessboard) under tests/snapshots/.

use egui_kittest::SnapshotOptions;
use egui_kittest::kittest::Queryable;
use std::path::PathBuf;
use std::sync::Arc;
use touchline_agent::humanoid::body_model::CameraId;
use touchline_agent::humanoid::projection::CameraParams;
use touchline_agent::league::LeagueProfile;
use touchline_app::gui::calibration_panel::FrameSourceKind;
use touchline_app::gui::{
    CAMERA_VIEW_LABEL, CalibrationPanel, Tool, ViewSource, basestation_harness, calibration_panel_harness,
};
use touchline_app::station::view::StationView;

const SIZE: (u32, u32) = (1280, 800);
/// As tests/gui/basestation.rs: software and GPU rasterisers differ a little on edges.
const SNAPSHOT_THRESHOLD: f32 = 2.0;
const SNAPSHOT_MAX_FAILED_PIXELS: usize = 50;

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("gui-calibration-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn differing_pixels(a: &image::RgbaImage, b: &image::RgbaImage) -> usize {
    assert_eq!(a.dimensions(), b.dimensions());
    a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count()
}

#[test]
fn changing_an_angle_moves_the_drawn_overlay() {
    let mut panel = CalibrationPanel::default();
    // The overlay alone: the image would not change with the angle anyway.
    panel.layers.points = false;
    let mut harness = calibration_panel_harness(panel, SIZE);
    harness.get_by_label(CAMERA_VIEW_LABEL);
    let before = harness.render().unwrap();
    harness.run_steps(2);
    assert_eq!(differing_pixels(&before, &harness.render().unwrap()), 0, "a still panel draws the same");
    harness.state_mut().params.bottom.calibration.yaw += 2f64.to_radians();
    harness.run_steps(2);
    let after = harness.render().unwrap();
    // The yaw field's text and the grid lines over the image changed.
    assert!(differing_pixels(&before, &after) > 2000, "{}", differing_pixels(&before, &after));
}

#[test]
fn auto_calibrate_finds_the_hidden_offsets_and_save_writes_a_loadable_config() {
    let dir = scratch("save");
    let path = dir.join("camera_robot1.toml");
    let mut panel = CalibrationPanel::default();
    panel.save_path = path.display().to_string();
    let mut harness = calibration_panel_harness(panel, SIZE);
    harness.get_by_label("Auto calibrate").click();
    harness.run_steps(2);
    let p = harness.state();
    let hidden = p.simulated_robot().unwrap().hidden(CameraId::Bottom);
    let got = p.params.bottom.calibration;
    for (name, a, b) in
        [("roll", got.roll, hidden.roll), ("pitch", got.pitch, hidden.pitch), ("yaw", got.yaw, hidden.yaw)]
    {
        assert!((a - b).abs().to_degrees() < 0.2, "{name}: {got:?} vs hidden {hidden:?}");
    }
    assert_eq!(p.params.top, CameraParams::builtin().top, "only the shown camera is fitted");
    harness.get_by_label("Save").click();
    harness.run_steps(2);
    let text = std::fs::read_to_string(&path).unwrap();
    let back = CameraParams::from_toml(&text, &path.display().to_string()).unwrap();
    assert_eq!(back, harness.state().params);
    assert!(matches!(&harness.state().status, Some((true, m)) if m.contains("saved")));
}

#[test]
fn image_files_are_shown_and_auto_calibrate_needs_detections() {
    let dir = scratch("files");
    for (i, shade) in [30u8, 200].into_iter().enumerate() {
        let img = image::RgbImage::from_pixel(640, 480, image::Rgb([shade, shade, shade]));
        img.save(dir.join(format!("frame{i}.png"))).unwrap();
    }
    let mut harness = calibration_panel_harness(CalibrationPanel::default(), SIZE);
    harness.get_by_label("Image files").click();
    harness.run_steps(2);
    assert_eq!(harness.state().source, FrameSourceKind::ImageFiles);
    harness.state_mut().files_path = dir.display().to_string();
    harness.get_by_label("Open images").click();
    harness.run_steps(3);
    let p = harness.state();
    assert_eq!(p.frame_count(), 2);
    assert_eq!(p.frame_error, None);
    // Group (a) is editable for files; there is nothing detected to fit.
    assert!(p.can_auto_calibrate().is_err());
    assert!(!p.overlay().unwrap().grid.is_empty());
    harness.get_by_label(CAMERA_VIEW_LABEL);
    // An image of another size than the intrinsics' is shown, and the panel says so.
    image::RgbImage::from_pixel(320, 240, image::Rgb([90, 90, 90])).save(dir.join("frame2.png")).unwrap();
    harness.get_by_label("Open images").click();
    harness.run_steps(2);
    harness.state_mut().frame = 2;
    harness.run_steps(2);
    let e = harness.state().frame_error.clone().unwrap_or_default();
    assert!(e.contains("320 × 240") && e.contains("640 × 480"), "{e}");
}

struct Empty(StationView);

impl ViewSource for Empty {
    fn snapshot(&mut self) -> StationView {
        self.0.clone()
    }
}

#[test]
fn the_panels_menu_opens_the_tool_beside_the_field() {
    let league = LeagueProfile::from_toml(include_str!("../../assets/leagues/msl.toml"), "msl.toml").unwrap();
    let mut source = Empty(StationView::empty(Arc::new(league)));
    let mut harness = basestation_harness(&mut source, SIZE);
    assert!(harness.query_by_label(CAMERA_VIEW_LABEL).is_none());
    harness.get_by_label("Panels").click();
    harness.run_steps(2);
    harness.get_by_label("Camera calibration").click();
    harness.run_steps(2);
    harness.key_press(egui::Key::Escape);
    harness.run_steps(3);
    assert_eq!(harness.state().tool, Some(Tool::CameraCalibration));
    harness.get_by_label(CAMERA_VIEW_LABEL);
    harness.get_by_label("Auto calibrate");
    // The team stays in view beside the tool.
    harness.get_by_label(touchline_app::gui::FIELD_VIEW_LABEL);
}

#[test]
fn the_field_scene_shows_the_field_lines_overlay() {
    let mut panel = CalibrationPanel::default();
    panel.select_camera(CameraId::Top);
    let mut harness = calibration_panel_harness(panel, SIZE);
    harness.get_by_label("Field scene").click();
    harness.run_steps(3);
    assert!(!harness.state().overlay().unwrap().field_lines.is_empty());
    assert!(harness.state().overlay().unwrap().points.is_empty(), "corners are the chessboard's");
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("camera_calibration_field.png");
    harness.render().unwrap().save(&out).unwrap();
}

#[test]
fn calibrated_panel_matches_snapshot() {
    let mut panel = CalibrationPanel::default();
    panel.auto_calibrate();
    panel.save_path = "camera_robot1.toml".into();
    let mut harness = calibration_panel_harness(panel, SIZE);
    harness.get_by_label(CAMERA_VIEW_LABEL);
    let options = SnapshotOptions::new().threshold(SNAPSHOT_THRESHOLD).max_failed_pixels(SNAPSHOT_MAX_FAILED_PIXELS);
    harness.snapshot_options("camera_calibration", &options);
}

#[path = "../common/mod.rs"]
mod common;

/// The panel and the station it talks through, as the window has them.
struct LivePanel {
    panel: CalibrationPanel,
    station: touchline_app::station::Station,
}

#[test]
fn the_robot_source_shows_a_humanoid_processs_camera_with_its_overlay() {
    let s = common::Scratch::new("gui-calrobot", 54_000);
    let setup = touchline_app::setup::Setup::load(Some(&s.dir.join("team.toml"))).unwrap();
    let spl = LeagueProfile::from_toml(touchline_app::runtime::match_run::BUILTIN_SPL_LEAGUE, "spl.toml").unwrap();
    let mut station = touchline_app::station::Station::bind(s.station, Arc::new(spl)).unwrap();
    station.set_signer(setup.team.command_signer());
    let mut sim = s.spawn(&["sim", "--league", "spl", "--seconds", "40"]);
    let mut agent = s.spawn(&["agent", "--league", "spl", "--robot", "1", "--seconds", "38"]);
    let mut panel = CalibrationPanel::default();
    panel.select_source(FrameSourceKind::Robot);
    panel.select_camera(CameraId::Top);
    let state = LivePanel { panel, station };
    let mut harness =
        egui_kittest::Harness::builder().with_size(egui::vec2(SIZE.0 as f32, SIZE.1 as f32)).wgpu().build_ui_state(
            |ui, live: &mut LivePanel| {
                use touchline_app::gui::Panel;
                live.station.drain();
                let view = live.station.view().clone();
                egui::CentralPanel::default_margins().show(ui, |ui| live.panel.ui(ui, &view));
                for c in live.panel.take_commands() {
                    live.panel.feed.error = live.station.remote(c).err().map(|e| e.to_string());
                }
            },
            state,
        );
    harness.ctx.set_theme(egui::Theme::Dark);
    let end = std::time::Instant::now() + std::time::Duration::from_secs(30);
    while harness.state().panel.feed.latest.is_none() {
        assert!(std::time::Instant::now() < end, "no image from robot 1: {:?}", harness.state().panel.feed.error);
        harness.run_steps(1);
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    harness.run_steps(3);
    let live = harness.state();
    assert_eq!(live.panel.feed.robot, Some(1));
    assert!(live.panel.frame_error.is_none(), "{:?}", live.panel.frame_error);
    let overlay = live.panel.overlay().unwrap();
    assert!(!overlay.grid.is_empty(), "the grid through the robot's head pose");
    harness.get_by_label(CAMERA_VIEW_LABEL);
    let shot = harness.render().unwrap();
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gui-calibration-robot.png");
    shot.save(&out).unwrap();
    eprintln!("rendered {}", out.display());
    for child in [&mut agent, &mut sim] {
        common::sigterm(child);
        assert!(child.wait().unwrap().success());
    }
}
