//! The colour calibration panel (NaoCalib) and the robot's-eye viewer
//! (NaoViewer) of thesis §3.2.2.3 driven by egui_kittest: both open from the
//! Panels menu, an image file is opened, a click and a lasso give colours a
//! class that the classified image then shows, a right click and "Undo" take
//! them back, a table is saved for a robot and loaded again, and the viewer
//! shares the table and says what it detected.

use egui_kittest::kittest::Queryable;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use touchline_agent::league::LeagueProfile;
use touchline_agent::vision::colour_table::{ColourClass, ColourTable};
use touchline_app::gui::colour_calibration_panel::{
    self, CLASSIFIED_IMAGE_LABEL, COLOUR_IMAGE_LABEL, ImageLayout, TableTarget,
};
use touchline_app::gui::robot_eye_panel::{self, DETECTIONS_PREFIX, ROBOT_EYE_GROUND_LABEL, ROBOT_EYE_IMAGE_LABEL};
use touchline_app::gui::{Basestation, ColourCalibrationPanel, RobotEyePanel, Tool, ViewSource, basestation_harness};
use touchline_app::station::view::StationView;

const SIZE: (u32, u32) = (1280, 800);
/// The synthetic frame: green, a white band across, an orange disc.
const W: u32 = 640;
const H: u32 = 480;
const GREEN: [u8; 3] = [40, 150, 50];
const WHITE: [u8; 3] = [245, 245, 245];
const ORANGE: [u8; 3] = [250, 120, 10];
const BAND: std::ops::Range<u32> = 300..330;
const DISC: (f32, f32, f32) = (480.0, 140.0, 40.0);

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("gui-vision-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes the synthetic frame as a PNG in `dir`.
fn synthetic_png(dir: &Path) -> PathBuf {
    let img = image::RgbImage::from_fn(W, H, |u, v| {
        let (du, dv) = (u as f32 + 0.5 - DISC.0, v as f32 + 0.5 - DISC.1);
        let c = if du.hypot(dv) <= DISC.2 {
            ORANGE
        } else if BAND.contains(&v) {
            WHITE
        } else {
            GREEN
        };
        image::Rgb(c)
    });
    let path = dir.join("frame.png");
    img.save(&path).unwrap();
    path
}

struct Empty(StationView);

impl ViewSource for Empty {
    fn snapshot(&mut self) -> StationView {
        self.0.clone()
    }
}

fn empty_source() -> Empty {
    let league = LeagueProfile::from_toml(include_str!("../../assets/leagues/spl.toml"), "spl.toml").unwrap();
    Empty(StationView::empty(Arc::new(league)))
}

/// Ticks `label` in the Panels menu and closes the menu.
fn tick_panel(harness: &mut egui_kittest::Harness<'_, Basestation>, label: &str) {
    harness.get_by_label("Panels").click();
    harness.run_steps(2);
    harness.get_by_role_and_label(egui::accesskit::Role::CheckBox, label).click();
    harness.run_steps(2);
    harness.key_press(egui::Key::Escape);
    harness.run_steps(3);
}

#[test]
fn both_tools_open_from_the_panels_menu_and_the_viewer_classifies_with_the_painted_table() {
    let mut source = empty_source();
    let mut harness = basestation_harness(&mut source, SIZE);
    assert!(harness.query_by_label(COLOUR_IMAGE_LABEL).is_none());
    tick_panel(&mut harness, "Colour calibration");
    assert_eq!(harness.state().tool, Some(Tool::ColourCalibration));
    harness.get_by_label(COLOUR_IMAGE_LABEL);
    harness.get_by_label("Automatic table");
    // A stroke in the calibration panel reaches the viewer's table.
    harness.state_mut().colour_calibration.click_pixel([320, 400], false);
    let version = harness.state().colour_calibration.table_version();
    assert!(harness.state().colour_calibration.table().cells().iter().any(|c| *c != 0));
    tick_panel(&mut harness, "Robot's eye");
    assert_eq!(harness.state().tool, Some(Tool::RobotEye));
    harness.get_by_label(ROBOT_EYE_IMAGE_LABEL);
    harness.get_by_label(ROBOT_EYE_GROUND_LABEL);
    let counts = harness.state_mut().robot_eye.detection_counts().unwrap();
    assert!(counts.label().starts_with(DETECTIONS_PREFIX));
    harness.get_by_label(&counts.label());
    assert_eq!(harness.state().robot_eye.table_version(), version);
    // The field stays in view beside the tools.
    harness.get_by_label(touchline_app::gui::FIELD_VIEW_LABEL);
}

/// The screen point of image pixel (u, v) in the drawn image `node_rect`
/// (the image is fitted into it, its aspect kept, centred).
fn screen_of(node_rect: egui::Rect, u: f32, v: f32) -> egui::Pos2 {
    let scale = (node_rect.width() / W as f32).min(node_rect.height() / H as f32);
    let size = egui::vec2(W as f32 * scale, H as f32 * scale);
    let min = node_rect.center() - size / 2.0;
    min + egui::vec2(u * scale, v * scale)
}

#[test]
fn a_click_and_a_lasso_paint_classes_the_classified_image_shows_and_a_table_round_trips() {
    let dir = scratch("paint");
    let png = synthetic_png(&dir);
    let mut panel = ColourCalibrationPanel::default();
    panel.tables_dir = dir.join("tables");
    panel.layout = ImageLayout::Image;
    let mut harness = colour_calibration_panel::harness(panel, SIZE);
    harness.get_by_label("Image files").click();
    harness.run_steps(2);
    harness.state_mut().feed.files_path = png.display().to_string();
    harness.get_by_label("Open images").click();
    harness.run_steps(3);
    assert_eq!(harness.state().feed.frame_count(), 1);
    // A new venue starts from the automatic table of its first image: the green is the field.
    assert!(harness.state_mut().shares().unwrap().share(ColourClass::Field) > 0.5);
    harness.get_by_label("Clear field").click();
    harness.run_steps(2);
    assert_eq!(harness.state_mut().shares().unwrap().share(ColourClass::Field), 0.0);

    // A click on green (the image's centre) gives the field its colour.
    harness.get_by_label(COLOUR_IMAGE_LABEL).click();
    harness.run_steps(2);
    let field = harness.state_mut().cell_counts()[ColourClass::Field as usize];
    assert!(field > 0, "the click painted cells");
    let share = harness.state_mut().shares().unwrap().share(ColourClass::Field);
    let green_share = 1.0 - (BAND.len() as f64 * f64::from(W) + std::f64::consts::PI * 40.0 * 40.0) / f64::from(W * H);
    assert!((share - green_share).abs() < 0.01, "{share} vs {green_share}");

    // A right click takes it away; "Undo" brings it back.
    harness.get_by_label(COLOUR_IMAGE_LABEL).click_secondary();
    harness.run_steps(2);
    assert_eq!(harness.state_mut().cell_counts()[ColourClass::Field as usize], 0);
    harness.get_by_label("Undo").click();
    harness.run_steps(2);
    assert_eq!(harness.state_mut().cell_counts()[ColourClass::Field as usize], field);

    // A lasso inside the disc gives the ball its colour: the whole disc is that colour.
    // The class selector comes before the counts' row of the same name.
    harness.get_all_by_label("ball").next().unwrap().click();
    harness.get_by_label("Lasso").click();
    harness.run_steps(2);
    let rect = harness.get_by_label(COLOUR_IMAGE_LABEL).rect();
    let r = DISC.2 * 0.6;
    let corners = [(-r, -r), (r, -r), (r, r), (-r, r), (-r, -r + 1.0)];
    let at = |(du, dv): (f32, f32)| screen_of(rect, DISC.0 + du, DISC.1 + dv);
    let button = |pos, pressed| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: Default::default(),
    };
    harness.event(egui::Event::PointerMoved(at(corners[0])));
    harness.event(button(at(corners[0]), true));
    harness.run_steps(1);
    for &c in &corners[1..] {
        for k in 1..=4 {
            let prev = corners[corners.iter().position(|x| *x == c).unwrap() - 1];
            let f = k as f32 / 4.0;
            harness.event(egui::Event::PointerMoved(at((prev.0 + f * (c.0 - prev.0), prev.1 + f * (c.1 - prev.1)))));
            harness.run_steps(1);
        }
    }
    harness.event(button(at(*corners.last().unwrap()), false));
    harness.run_steps(2);
    assert_eq!(harness.state().class, ColourClass::Ball);
    let ball_share = harness.state_mut().shares().unwrap().share(ColourClass::Ball);
    let disc_share = std::f64::consts::PI * 40.0 * 40.0 / f64::from(W * H);
    assert!((ball_share - disc_share).abs() < 0.002, "{ball_share} vs {disc_share}");
    // The white band stays the automatic table's line, neither ball nor more.
    let line_share = harness.state_mut().shares().unwrap().share(ColourClass::Line);
    assert!(
        (line_share - BAND.len() as f64 / f64::from(H)).abs() < 0.002,
        "{line_share}: the band is outside the lasso"
    );

    // The classified image is there to see, and the table saves for robot 4 and loads back.
    harness.get_by_label("Classified").click();
    harness.run_steps(2);
    harness.get_by_label(CLASSIFIED_IMAGE_LABEL);
    harness.state_mut().robot_number = 4;
    harness.get_by_label("Save table").click();
    harness.run_steps(2);
    let saved = dir.join("tables").join("robot4.toml");
    let (table, note) = ColourTable::from_toml(&std::fs::read_to_string(&saved).unwrap(), "saved").unwrap();
    assert_eq!(note, "robot 4");
    assert_eq!(&table, harness.state().table());
    assert_eq!(harness.state().target, TableTarget::Robot(4));
    harness.get_by_label("Clear ball").click();
    harness.run_steps(2);
    assert_eq!(harness.state_mut().cell_counts()[ColourClass::Ball as usize], 0);
    harness.get_by_label("Load table").click();
    harness.run_steps(2);
    assert_eq!(harness.state().table(), &table);
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gui_vision_colour_calibration.png");
    harness.render().unwrap().save(&out).unwrap();
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_viewer_runs_the_vision_on_a_file_and_says_what_it_found() {
    let dir = scratch("viewer");
    let png = synthetic_png(&dir);
    let mut panel = RobotEyePanel::default();
    panel.feed.files_path = png.display().to_string();
    panel.feed.open_files();
    let mut harness = robot_eye_panel::harness(panel, SIZE);
    harness.get_by_label(ROBOT_EYE_IMAGE_LABEL);
    let counts = harness.state_mut().detection_counts().expect("the file gives a frame");
    harness.get_by_label(&counts.label());
    // The log control records the operator's request.
    assert!(harness.state().image_log_request().is_none());
    harness.get_by_label("Log images").click();
    harness.run_steps(2);
    assert!(harness.state().image_log_request().is_some());
    harness.get_by_label("Classified").click();
    harness.run_steps(2);
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("gui_vision_robot_eye.png");
    harness.render().unwrap().save(&out).unwrap();
    std::fs::remove_dir_all(&dir).ok();
}

/// By hand only: `VISION_FIXTURE=image.png VISION_OUT=/tmp/gui_vision cargo test --test
/// gui_vision_panels -- --ignored` renders both panels on a real image.
#[test]
#[ignore = "renders a real image given by hand"]
fn render_both_panels_on_an_image_given_by_hand() {
    let (Some(image), Some(out)) = (std::env::var_os("VISION_FIXTURE"), std::env::var_os("VISION_OUT")) else {
        panic!("give VISION_FIXTURE and VISION_OUT");
    };
    let out = PathBuf::from(out);
    let mut colour = ColourCalibrationPanel::default();
    colour.feed.files_path = PathBuf::from(&image).display().to_string();
    colour.feed.open_files();
    colour.automatic_table();
    let table = colour.shared_table();
    let version = colour.table_version();
    let mut h = colour_calibration_panel::harness(colour, SIZE);
    h.run_steps(2);
    h.render().unwrap().save(format!("{}_colour_calibration.png", out.display())).unwrap();
    let mut eye = RobotEyePanel::default();
    eye.feed.files_path = PathBuf::from(&image).display().to_string();
    eye.feed.open_files();
    eye.feed.assume_standing = true;
    eye.set_table(table, version);
    let mut h = robot_eye_panel::harness(eye, SIZE);
    h.run_steps(2);
    h.render().unwrap().save(format!("{}_robot_eye.png", out.display())).unwrap();
    let mut sim = robot_eye_panel::harness(RobotEyePanel::default(), SIZE);
    sim.run_steps(2);
    sim.render().unwrap().save(format!("{}_robot_eye_sim.png", out.display())).unwrap();
}
