//! The "Robot's eye" panel: NaoViewer of thesis §3.2.2.3 (Fig. 3.15 a–b),
//! the debugging client that shows what the robot "sees". Each frame (live
//! from a robot or the simulated one, replayed from a log's camera channel,
//! or from files) goes through the pure vision process ([`Vision::process`])
//! here, with the colour calibration panel's table or the automatic one,
//! and is drawn with the classified image, the scanlines, the detections,
//! the field lines where the robot believes it stands, and a top-down inset
//! of the detections projected to the ground (§5.2, eq. 5.1–5.8).

use crate::gui::Panel;
use crate::gui::tools::camera_images::{
    FeedFrame, ImageFeed, VisionPanelParams, automatic_table, classify_image, field_line_pixels, field_segments,
    rgb_texture, show_image, yuv_texture,
};
use crate::station::RemoteCommand;
use crate::station::view::StationView;
use egui::{Color32, DragValue, Pos2, Sense, Shape, Stroke, TextureHandle, Ui, pos2, vec2};
use std::sync::Arc;
use touchline_agent::humanoid::body_model::CameraId;
use touchline_agent::humanoid::ground_overlay::GroundGrid;
use touchline_agent::humanoid::projection::{Pixel, Projector};
use touchline_agent::vision::colour_table::{ColourClass, ColourTable};
use touchline_agent::vision::vision_pipeline::{CameraView, Vision, VisionInput, VisionResult};
use touchline_agent::worldstate::RobotId;

/// Accessible labels, for tests.
pub const ROBOT_EYE_IMAGE_LABEL: &str = "Robot's eye image";
pub const ROBOT_EYE_GROUND_LABEL: &str = "Detections on the ground";
/// The detection counts' label starts with this.
pub const DETECTIONS_PREFIX: &str = "Detections:";

/// Overlay colours: distinct from the class colours the points are drawn in.
const BOUNDARY: Color32 = Color32::from_rgb(255, 235, 0);
const HORIZON: Color32 = Color32::from_rgb(150, 170, 255);
const BELIEVED_LINES: Color32 = Color32::from_rgb(60, 140, 255);
const OUTLINE: Color32 = Color32::from_rgb(20, 20, 20);

/// Which table the vision classifies with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TableChoice {
    /// The colour calibration panel's.
    Calibration,
    /// Made from each frame itself.
    Automatic,
}

/// What is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EyeLayers {
    pub classified: bool,
    pub scanlines: bool,
    pub detections: bool,
    pub field_lines: bool,
    pub horizon: bool,
}

/// The operator's request to log a robot's camera images (the station's
/// logger asks for one image of `camera` every `period_s` seconds).
pub use crate::station::image_log::ImageLogRequest;

/// How many of each detection a frame gave.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DetectionCounts {
    pub line_points: usize,
    pub obstacle_points: usize,
    pub ball: bool,
    pub posts: usize,
    pub boundary_points: usize,
    pub scanlines: usize,
}

impl DetectionCounts {
    pub fn of(r: &VisionResult) -> Self {
        Self {
            line_points: r.frame.line_pixels.len(),
            obstacle_points: r.obstacle_pixels.len(),
            ball: r.ball.is_some(),
            posts: r.frame.posts.len(),
            boundary_points: r.field_boundary.len(),
            scanlines: r.scanlines.len(),
        }
    }

    /// The label: "Detections: 12 line points · 3 obstacle points · …".
    pub fn label(&self) -> String {
        format!(
            "{DETECTIONS_PREFIX} {} line points · {} obstacle points · {} · {} post feet · boundary of {} points · {} scanlines",
            self.line_points,
            self.obstacle_points,
            if self.ball { "ball" } else { "no ball" },
            self.posts,
            self.boundary_points,
            self.scanlines
        )
    }
}

/// One frame's vision, and what it was made from: (frame id, table key).
struct Processed {
    key: (u64, u64),
    result: VisionResult,
    classified: Option<TextureHandle>,
}

pub struct RobotEyePanel {
    pub params: VisionPanelParams,
    pub feed: ImageFeed,
    vision: Vision,
    table: Arc<ColourTable>,
    /// Whether the calibration table knows the field at all (counted once a table).
    table_calibrated: bool,
    table_version: u64,
    /// The automatic table of the frame it was made from.
    auto: Option<(u64, Arc<ColourTable>)>,
    pub table_choice: TableChoice,
    pub layers: EyeLayers,
    shown: Option<(u64, TextureHandle)>,
    processed: Option<Processed>,
    min_depth: f64,
    /// The image-logging control.
    pub log_images: bool,
    pub log_period_s: f64,
    pub log_camera: CameraId,
    /// The robot whose images are logged when the source names none.
    pub log_robot: RobotId,
}

impl Default for RobotEyePanel {
    fn default() -> Self {
        Self::new(VisionPanelParams::builtin())
    }
}

impl RobotEyePanel {
    pub fn new(params: VisionPanelParams) -> Self {
        Self {
            feed: ImageFeed::new(params.source.clone()),
            vision: Vision::new(),
            table: Arc::new(ColourTable::empty()),
            table_calibrated: false,
            table_version: 0,
            auto: None,
            table_choice: TableChoice::Calibration,
            layers: EyeLayers {
                classified: false,
                scanlines: true,
                detections: true,
                field_lines: true,
                horizon: true,
            },
            shown: None,
            processed: None,
            min_depth: GroundGrid::builtin().min_depth,
            log_images: false,
            log_period_s: params.robot_eye.image_log_period,
            log_camera: CameraId::Top,
            log_robot: params.calibration.default_robot,
            params,
        }
    }

    /// The colour calibration panel's table, handed on every frame.
    pub fn set_table(&mut self, table: Arc<ColourTable>, version: u64) {
        if version != self.table_version || !Arc::ptr_eq(&table, &self.table) {
            self.table_calibrated = table.cells_of(ColourClass::Field) > 0;
            self.table = table;
            self.table_version = version;
        }
    }

    /// The version of the calibration table last handed over.
    pub fn table_version(&self) -> u64 {
        self.table_version
    }

    /// What the operator asked to log, while "Log images" is on.
    pub fn image_log_request(&self) -> Option<ImageLogRequest> {
        self.log_images.then(|| ImageLogRequest {
            robot: self.feed.robot.robot.unwrap_or(self.log_robot),
            camera: self.log_camera,
            period_s: self.log_period_s,
        })
    }

    pub fn take_commands(&mut self) -> Vec<RemoteCommand> {
        self.feed.take_commands()
    }

    /// The table the current frame is classified with, and its key.
    fn table_for(&mut self, frame: &FeedFrame) -> (Arc<ColourTable>, u64) {
        // An empty calibration table (nothing calibrated yet) would see nothing: the automatic one stands in.
        match self.table_choice {
            TableChoice::Calibration if self.table_calibrated => (self.table.clone(), self.table_version << 1),
            TableChoice::Calibration | TableChoice::Automatic => {
                if self.auto.as_ref().is_none_or(|(id, _)| *id != frame.id) {
                    self.auto = Some((frame.id, Arc::new(automatic_table(&frame.image).0)));
                }
                let t = self.auto.as_ref().map(|(_, t)| t.clone()).unwrap_or_default();
                (t, (frame.id << 1) | 1)
            }
        }
    }

    /// Runs the vision on the current frame when the frame or the table changed.
    pub fn process(&mut self, ctx: Option<&egui::Context>) -> Option<&VisionResult> {
        let frame = self.feed.current().ok()?.clone();
        let (table, table_key) = self.table_for(&frame);
        let key = (frame.id, table_key);
        let stale = self.processed.as_ref().is_none_or(|p| p.key != key);
        if stale {
            let projector = Projector::new(self.feed.params.camera(frame.camera));
            let view = frame.camera_pose.as_ref().map(|pose| CameraView { projector: &projector, pose });
            let input = VisionInput {
                image: &frame.image,
                table: &table,
                camera: frame.camera,
                view,
                capture_time: frame.capture_time,
            };
            let result = self.vision.process(input);
            self.processed = Some(Processed { key, result, classified: None });
        }
        if let (Some(ctx), Some(p)) = (ctx, self.processed.as_mut())
            && p.classified.is_none()
            && self.layers.classified
        {
            let (rgb, _) = classify_image(&frame.image, &table, &self.params.class_colours);
            let size = [frame.image.width(), frame.image.height()];
            p.classified = Some(rgb_texture(ctx, "robot-eye-classified", size, &rgb));
        }
        if let Some(ctx) = ctx
            && self.shown.as_ref().is_none_or(|(id, _)| *id != frame.id)
        {
            self.shown = Some((frame.id, yuv_texture(ctx, "robot-eye-frame", &frame.image)));
        }
        self.processed.as_ref().map(|p| &p.result)
    }

    /// The current frame's detection counts.
    pub fn detection_counts(&mut self) -> Option<DetectionCounts> {
        self.process(None).map(DetectionCounts::of)
    }

    fn controls(&mut self, ui: &mut Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.strong("Table:");
            ui.selectable_value(&mut self.table_choice, TableChoice::Calibration, "Colour calibration's")
                .on_hover_text("The table of the Colour calibration panel, as it is painted");
            ui.selectable_value(&mut self.table_choice, TableChoice::Automatic, "Automatic");
            if self.table_choice == TableChoice::Calibration && !self.table_calibrated {
                ui.weak("(nothing calibrated yet: automatic)");
            }
            ui.separator();
            ui.checkbox(&mut self.layers.classified, "Classified");
            ui.checkbox(&mut self.layers.scanlines, "Scanlines");
            ui.checkbox(&mut self.layers.detections, "Detections");
            ui.checkbox(&mut self.layers.field_lines, "Field lines");
            ui.checkbox(&mut self.layers.horizon, "Horizon");
        });
    }

    /// The image-logging control, for the station's logger.
    fn image_log_ui(&mut self, ui: &mut Ui) {
        ui.horizontal_wrapped(|ui| {
            ui.checkbox(&mut self.log_images, "Log images")
                .on_hover_text("Record this robot's camera images in the station's log");
            let l = ui.label("every");
            ui.add(DragValue::new(&mut self.log_period_s).range(0.1..=60.0).speed(0.1).suffix(" s")).labelled_by(l.id);
            ui.label("camera");
            ui.selectable_value(&mut self.log_camera, CameraId::Top, "top");
            ui.selectable_value(&mut self.log_camera, CameraId::Bottom, "bottom");
            if self.feed.robot.robot.is_none() {
                let l = ui.label("robot");
                ui.add(DragValue::new(&mut self.log_robot).range(1..=20)).labelled_by(l.id);
            }
        });
    }

    /// The image with the overlays.
    fn draw_image(&mut self, ui: &mut Ui, frame: Option<&FeedFrame>, size: egui::Vec2) {
        let image_size = frame.map_or([640, 480], |f| [f.image.width(), f.image.height()]);
        let texture = if self.layers.classified {
            self.processed.as_ref().and_then(|p| p.classified.as_ref()).map(TextureHandle::id)
        } else {
            self.shown.as_ref().map(|(_, t)| t.id())
        };
        let (_, t) = show_image(ui, ROBOT_EYE_IMAGE_LABEL, texture, image_size, size, Sense::hover());
        let painter = ui.painter_at(t.rect);
        let s = |p: &Pixel| t.to_screen(*p);
        let r = self.params.robot_eye.point_radius;
        let colours = &self.params.class_colours;
        let camera_pose = frame.and_then(|f| f.camera_pose);
        let projector = frame.map(|f| Projector::new(self.feed.params.camera(f.camera)));
        if self.layers.field_lines
            && let (Some(f), Some(pose), Some(projector)) = (frame, camera_pose.as_ref(), projector.as_ref())
            && let Some(robot) = f.robot_pose
        {
            let lines = field_line_pixels(
                projector,
                pose,
                self.feed.field_league(),
                robot,
                self.params.source.arc_segments,
                self.min_depth,
            );
            for [a, b] in lines {
                painter.line_segment([s(&a), s(&b)], Stroke::new(1.5, BELIEVED_LINES));
            }
        }
        let Some(result) = self.processed.as_ref().map(|p| &p.result) else { return };
        if self.layers.scanlines {
            let faint = Color32::from_white_alpha(self.params.robot_eye.scanline_alpha);
            for seg in &result.scanlines {
                painter.line_segment([s(&seg.start), s(&seg.end)], Stroke::new(1.0, faint));
            }
        }
        if self.layers.horizon {
            let horizon = result.horizon.or_else(|| camera_pose.zip(projector.as_ref()).map(|(p, j)| j.horizon(&p)));
            if let Some([a, b]) = horizon {
                painter.line_segment([s(&a), s(&b)], Stroke::new(1.0, HORIZON));
            }
        }
        if !self.layers.detections {
            return;
        }
        if result.field_boundary.len() > 1 {
            let points: Vec<Pos2> = result.field_boundary.iter().map(s).collect();
            painter.add(Shape::line(points, Stroke::new(2.0, BOUNDARY)));
        }
        let dot = |p: &Pixel, c: Color32| {
            painter.circle(s(p), r, c, Stroke::new(1.0, OUTLINE));
        };
        for p in &result.frame.line_pixels {
            dot(p, colours.colour32(ColourClass::Line));
        }
        for p in &result.obstacle_pixels {
            dot(p, colours.colour32(ColourClass::Robot));
        }
        for p in &result.frame.posts {
            let at = s(p);
            let c = colours.colour32(ColourClass::Goal);
            painter.line_segment([at - vec2(0.0, 4.0 * r), at], Stroke::new(2.0, c));
            painter.circle_filled(at, r + 1.0, c);
        }
        if let Some(b) = result.ball {
            let centre = s(&Pixel::new(b.u, b.v));
            let c = colours.colour32(ColourClass::Ball);
            painter.circle_stroke(centre, (b.radius as f32 * t.scale).max(r), Stroke::new(2.0, c));
            if let Some(contact) = result.frame.ball {
                painter.circle_filled(s(&contact), r, c);
            }
        }
    }

    /// The top-down inset: the detections on the ground around the robot.
    fn draw_ground(&self, ui: &mut Ui, frame: Option<&FeedFrame>) {
        let side = self.params.robot_eye.inset_size;
        let (rect, response) = ui.allocate_exact_size(vec2(side, side), Sense::hover());
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Image, true, ROBOT_EYE_GROUND_LABEL));
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 4.0, Color32::from_rgb(18, 40, 22));
        let range = self.params.robot_eye.inset_range;
        let scale = f64::from(side) / range;
        // x forward is up, y left is left; the robot at the bottom's middle.
        let origin = pos2(rect.center().x, rect.bottom() - side * 0.1);
        let to_screen = |x: f64, y: f64| origin + vec2((-y * scale) as f32, (-x * scale) as f32);
        let ring = Stroke::new(1.0, Color32::from_white_alpha(30));
        for k in 1..=(range.floor() as u32) {
            painter.circle_stroke(origin, (f64::from(k) * scale) as f32, ring);
        }
        painter.circle_filled(origin, 4.0, Color32::LIGHT_GRAY);
        painter.line_segment([origin, to_screen(0.3, 0.0)], Stroke::new(2.0, Color32::LIGHT_GRAY));
        let Some(frame) = frame else { return };
        if let Some(robot) = frame.robot_pose.filter(|_| self.layers.field_lines) {
            for [a, b] in field_segments(self.feed.field_league(), self.params.source.arc_segments) {
                let (a, b) = (robot.to_robot(a), robot.to_robot(b));
                painter.line_segment([to_screen(a.x, a.y), to_screen(b.x, b.y)], Stroke::new(1.0, BELIEVED_LINES));
            }
        }
        let (Some(pose), Some(result)) = (frame.camera_pose, self.processed.as_ref().map(|p| &p.result)) else {
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "no camera pose:\nnothing to project",
                egui::FontId::proportional(12.0),
                Color32::GRAY,
            );
            return;
        };
        let projector = Projector::new(self.feed.params.camera(frame.camera));
        let colours = &self.params.class_colours;
        let r = self.params.robot_eye.point_radius;
        let put = |p: &Pixel, c: Color32| {
            if let Ok(g) = projector.pixel_to_ground(*p, &pose) {
                painter.circle_filled(to_screen(g.x, g.y), r, c);
            }
        };
        for p in &result.frame.line_pixels {
            put(p, colours.colour32(ColourClass::Line));
        }
        for p in &result.obstacle_pixels {
            put(p, colours.colour32(ColourClass::Robot));
        }
        for p in &result.frame.posts {
            put(p, colours.colour32(ColourClass::Goal));
        }
        if let Some(b) = &result.frame.ball {
            put(b, colours.colour32(ColourClass::Ball));
        }
        // The camera's view on the ground: its image's bottom corners and the horizon's ends.
        let [w, h] = projector.image_size();
        let corners = [Pixel::new(0.0, f64::from(h)), Pixel::new(f64::from(w), f64::from(h))];
        let pts: Vec<Pos2> = corners
            .iter()
            .filter_map(|p| projector.pixel_to_ground(*p, &pose).ok())
            .map(|g| to_screen(g.x, g.y))
            .collect();
        if let [a, b] = pts[..] {
            let edge = Stroke::new(1.0, Color32::from_white_alpha(60));
            painter.line_segment([origin, a], edge);
            painter.line_segment([origin, b], edge);
            painter.line_segment([a, b], edge);
        }
    }

    pub fn show(&mut self, ui: &mut Ui) {
        self.feed.ui(ui);
        self.controls(ui);
        self.process(Some(ui.ctx()));
        let frame = self.feed.current().ok().cloned();
        let counts = self.processed.as_ref().map(|p| DetectionCounts::of(&p.result));
        let size = ui.available_size();
        let side = self.params.robot_eye.inset_size;
        ui.horizontal_top(|ui| {
            let image_w = (size.x - side - 24.0).max(200.0);
            let height = (size.y - 8.0).max(150.0);
            ui.vertical(|ui| {
                self.draw_image(ui, frame.as_ref(), vec2(image_w, height - 30.0));
                if let Err(e) = self.feed.current() {
                    let e = e.to_string();
                    ui.colored_label(ui.visuals().warn_fg_color, e);
                } else if let Some(f) = &frame {
                    let pose = if f.camera_pose.is_some() { "camera pose known" } else { "no camera pose" };
                    ui.weak(format!("{} · {} · t = {:.2} s", f.what, pose, f.capture_time));
                }
            });
            ui.vertical(|ui| {
                ui.set_width(side);
                self.draw_ground(ui, frame.as_ref());
                ui.label(counts.map_or_else(|| format!("{DETECTIONS_PREFIX} no frame"), |c| c.label()));
                ui.separator();
                self.image_log_ui(ui);
            });
        });
    }
}

impl Panel for RobotEyePanel {
    fn title(&self) -> &str {
        "Robot's eye"
    }

    fn ui(&mut self, ui: &mut Ui, view: &StationView) {
        self.feed.follow(view);
        self.show(ui);
    }
}

/// A harness showing `panel` alone at `size` points (dark theme): tests and `touchline render`.
pub fn harness(panel: RobotEyePanel, size: (u32, u32)) -> egui_kittest::Harness<'static, RobotEyePanel> {
    super::camera_images::panel_harness(panel, size, RobotEyePanel::show)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_simulated_frame_is_processed_once_per_frame_and_table() {
        let mut p = RobotEyePanel::default();
        let counts = p.detection_counts().expect("the simulated robot gives a frame");
        assert!(counts.label().starts_with(DETECTIONS_PREFIX));
        let key = p.processed.as_ref().unwrap().key;
        p.process(None);
        assert_eq!(p.processed.as_ref().unwrap().key, key, "nothing changed: not processed again");
        let mut table = ColourTable::empty();
        table.paint([120, 100, 100], ColourClass::Field, 2, true);
        p.set_table(Arc::new(table), 1);
        p.process(None);
        assert_ne!(p.processed.as_ref().unwrap().key, key, "a new table is a new classification");
        p.table_choice = TableChoice::Automatic;
        p.process(None);
        assert_eq!(p.processed.as_ref().unwrap().key.1 & 1, 1);
    }

    #[test]
    fn the_image_log_request_is_there_while_it_is_on() {
        let mut p = RobotEyePanel::default();
        assert_eq!(p.image_log_request(), None);
        p.log_images = true;
        p.log_camera = CameraId::Bottom;
        p.log_period_s = 2.0;
        let r = p.image_log_request().unwrap();
        assert_eq!((r.robot, r.camera, r.period_s), (p.params.calibration.default_robot, CameraId::Bottom, 2.0));
    }
}
