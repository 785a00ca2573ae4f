//! The "Camera calibration" panel: the camera parameters tool of thesis
//! §6.2.2 (Fig. 6.10) and §5.2.1.2 (Fig. 5.8). A frame from image files, a
//! log's camera channel or the simulated robot's live camera is shown with
//! a virtual ground grid, the field lines and the detected points drawn
//! over it through the projection model with the panel's parameters, in the
//! thesis' three groups: (a) head height, CCD offsets and neck angles,
//! editable for files and live from the agent for the robot; (b) the
//! camera's roll, pitch and yaw on the head (degrees here, radians inside);
//! (c) the intrinsics. "Auto calibrate" fits group (b) and the focal length
//! error over the robot's views ([`calibrate_camera`]); "Save" writes the
//! robot's camera config in the format of `assets/robot/camera.toml`.

mod frame_source;
mod head_geometry;
mod robot_feed;

pub use frame_source::{
    CAMERA_TOPIC_PREFIX, IMAGE_FILE_EXTENSIONS, LogFrames, SimScene, SimulatedRobot, decode_image, decode_png,
    is_yuv_file, png_files, read_image_file,
};
pub use head_geometry::{HeadGeometry, HeadGeometryError};
pub use robot_feed::RobotFeed;

use crate::gui::Panel;
use crate::station::view::StationView;
use egui::{DragValue, RichText, TextureHandle, Ui};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::frames::{Point2, Pose2};
use touchline_agent::humanoid::body_model::{BodyModel, CameraId};
use touchline_agent::humanoid::camera_calibration::{AutoCalibrationParams, CalibrationResult, calibrate_camera};
use touchline_agent::humanoid::camera_pose::CameraPose;
use touchline_agent::humanoid::ground_overlay::{GroundGrid, project_segment};
use touchline_agent::humanoid::projection::{CameraParams, Pixel, Projector};
use touchline_agent::league::{LeagueProfile, LineFeature};
use touchline_sim::sensors::camera_render::CameraImage;
use touchline_widgets::camera_view::{CameraOverlay, CameraViewStyle, show_camera_view};
use touchline_widgets::file_dialog::{DialogMode, FileDialog, FileFilter, PathField, RecentFiles};

pub use touchline_widgets::camera_view::CAMERA_VIEW_LABEL;

/// Width of the parameters column, points.
const SETTINGS_WIDTH: f32 = 400.0;
/// Width of the source row's path fields, points.
const SOURCE_FIELD_WIDTH: f32 = 420.0;
/// Width of the camera config's path field, points.
const CONFIG_FIELD_WIDTH: f32 = 300.0;
/// The recent-files lists of the panel's sources and configs.
pub const RECENT_CAMERA_IMAGES: &str = "camera-images";
pub const RECENT_CAMERA_IMAGE_FOLDERS: &str = "camera-image-folders";
pub const RECENT_CAMERA_LOGS: &str = "camera-logs";
pub const RECENT_CAMERA_CONFIGS: &str = "camera-configs";
/// The button that browses for a folder of images (the field's "…" takes one image).
pub const IMAGE_FOLDER_BUTTON: &str = "Folder…";
/// The button that browses for a camera config to load.
pub const LOAD_BROWSE_BUTTON: &str = "Load…";
/// Header written above a saved camera config.
const SAVED_HEADER: &str = "# A robot's camera config (thesis §5.2.1.2), written by the camera calibration panel.\n\
# The format of assets/robot/camera.toml: metres and radians.\n\n";

/// `assets/robot/calibration_panel.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationPanelParams {
    pub sim_seed: u64,
    /// [x, y, heading]: m, m, rad.
    pub field_pose: [f64; 3],
    pub arc_segments: u32,
    /// s.
    pub frame_period: f64,
    pub save_path: String,
}

impl CalibrationPanelParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        if p.arc_segments == 0 {
            return Err(invalid(source_name, "arc_segments must be at least 1"));
        }
        if !(p.frame_period.is_finite() && p.frame_period > 0.0) {
            return Err(invalid(source_name, "frame_period must be positive"));
        }
        if p.field_pose.iter().any(|v| !v.is_finite()) {
            return Err(invalid(source_name, "field_pose must be finite"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(
            include_str!("../../../../assets/robot/calibration_panel.toml"),
            "assets/robot/calibration_panel.toml",
        )
        .expect("the built-in calibration panel file is valid")
    }
}

/// Where the frames come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameSourceKind {
    ImageFiles,
    Log,
    /// The simulated robot's live camera: group (a) comes from its agent.
    Simulator,
    /// A humanoid robot process over the team network: images on request,
    /// group (a) from the head's joints at capture.
    Robot,
}

/// Which overlays are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OverlayLayers {
    pub grid: bool,
    pub field_lines: bool,
    pub points: bool,
}

/// The overlays of the current frame, in image pixels.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overlay {
    pub grid: Vec<[Pixel; 2]>,
    pub field_lines: Vec<[Pixel; 2]>,
    pub points: Vec<Pixel>,
}

/// The frame on the screen, and what it was made from.
struct ShownFrame {
    key: (u64, CameraId, usize, SimScene),
    texture: Option<TextureHandle>,
    size: [u32; 2],
}

pub struct CalibrationPanel {
    pub settings: CalibrationPanelParams,
    model: BodyModel,
    league: LeagueProfile,
    auto: AutoCalibrationParams,
    pub source: FrameSourceKind,
    pub camera: CameraId,
    /// Groups (b) and (c) of both cameras, as saved.
    pub params: CameraParams,
    /// Group (a) of each camera [top, bottom] in file mode.
    pub geometry: [HeadGeometry; 2],
    /// The body model's group (a) of each camera, the neck at zero: live mode's.
    model_geometry: [HeadGeometry; 2],
    pub grid: GroundGrid,
    pub layers: OverlayLayers,
    /// Where the field-line overlay puts the robot on the field.
    pub field_pose: Pose2,
    pub frame: usize,
    pub playing: bool,
    play_clock: f64,
    pub files_path: String,
    files: Vec<PathBuf>,
    pub log_path: String,
    log: Option<LogFrames>,
    pub sim_seed: u64,
    pub sim_scene: SimScene,
    sim: Result<SimulatedRobot, String>,
    /// Bumped whenever the frames of a source change, so the shown one is reloaded.
    generation: u64,
    shown: Option<ShownFrame>,
    /// Why the current frame or source shows nothing.
    pub frame_error: Option<String>,
    pub save_path: String,
    /// The robot process's images, in `Robot` mode.
    pub feed: RobotFeed,
    /// The station's league, for a robot's field lines.
    robot_league: Option<LeagueProfile>,
    /// The last save, load or fit: ok, and what to say.
    pub status: Option<(bool, String)>,
    pub last_fit: Option<(CameraId, CalibrationResult)>,
    /// The dialog picking a source (images or a log), and the one for the camera config.
    source_dialog: Option<FileDialog>,
    config_dialog: Option<FileDialog>,
    /// Paths opened or saved since the last frame, for the recent files: kind, path.
    to_remember: Vec<(&'static str, PathBuf)>,
}

impl Default for CalibrationPanel {
    fn default() -> Self {
        Self::new(CalibrationPanelParams::builtin())
    }
}

fn index(camera: CameraId) -> usize {
    match camera {
        CameraId::Top => 0,
        CameraId::Bottom => 1,
    }
}

fn camera_name(camera: CameraId) -> &'static str {
    match camera {
        CameraId::Top => "Top camera",
        CameraId::Bottom => "Bottom camera",
    }
}

impl CalibrationPanel {
    /// Starts on the simulated robot's live camera (bottom, looking at the board).
    pub fn new(settings: CalibrationPanelParams) -> Self {
        let model = BodyModel::builtin_nao();
        let params = CameraParams::builtin();
        let league = LeagueProfile::from_toml(crate::setup::BUILTIN_LEAGUE, "built-in assets/leagues/msl.toml")
            .expect("the built-in league is valid");
        let geometry = CameraId::ALL.map(|c| {
            HeadGeometry::from_model(&model, c, 0.0, 0.0).expect("the built-in NAO has a head and two cameras")
        });
        let sim = SimulatedRobot::new(&model, &params, settings.sim_seed);
        let [x, y, heading] = settings.field_pose;
        Self {
            model,
            league,
            auto: AutoCalibrationParams::builtin(),
            source: FrameSourceKind::Simulator,
            camera: CameraId::Bottom,
            params,
            geometry,
            model_geometry: geometry,
            grid: GroundGrid::builtin(),
            layers: OverlayLayers { grid: true, field_lines: true, points: true },
            field_pose: Pose2::new(x, y, heading),
            frame: 0,
            playing: false,
            play_clock: 0.0,
            files_path: String::new(),
            files: Vec::new(),
            log_path: String::new(),
            log: None,
            sim_seed: settings.sim_seed,
            sim_scene: SimScene::Chessboard,
            sim,
            generation: 0,
            shown: None,
            frame_error: None,
            save_path: settings.save_path.clone(),
            feed: RobotFeed::default(),
            robot_league: None,
            status: None,
            last_fit: None,
            source_dialog: None,
            config_dialog: None,
            to_remember: Vec::new(),
            settings,
        }
    }

    /// The simulated robot, when it could be made.
    pub fn simulated_robot(&self) -> Option<&SimulatedRobot> {
        self.sim.as_ref().ok()
    }

    /// Group (a) comes from the robot (the simulated one's agent, or a robot process's image).
    pub fn live(&self) -> bool {
        matches!(self.source, FrameSourceKind::Simulator | FrameSourceKind::Robot)
    }

    /// The requests for a robot's images, for the window to send.
    pub fn take_commands(&mut self) -> Vec<crate::station::RemoteCommand> {
        self.feed.take_commands()
    }

    /// Frames in the current source for the current camera.
    pub fn frame_count(&self) -> usize {
        match self.source {
            FrameSourceKind::ImageFiles => self.files.len(),
            FrameSourceKind::Log => self.log.as_ref().map_or(0, |l| l.count),
            FrameSourceKind::Simulator => self.simulated_robot().map_or(0, |r| r.views(self.camera).len()),
            FrameSourceKind::Robot => usize::from(self.feed.latest.is_some()),
        }
    }

    pub fn select_source(&mut self, source: FrameSourceKind) {
        if source != self.source {
            self.source = source;
            self.frame = 0;
            self.generation += 1;
        }
    }

    pub fn select_camera(&mut self, camera: CameraId) {
        if camera != self.camera {
            self.camera = camera;
            self.feed.clear();
            self.frame = self.frame.min(self.frame_count().saturating_sub(1));
        }
    }

    /// Opens `files_path` (a PNG file or a folder of them) as the source.
    pub fn open_files(&mut self) {
        self.select_source(FrameSourceKind::ImageFiles);
        self.generation += 1;
        self.frame = 0;
        let path = Path::new(self.files_path.trim());
        match png_files(path) {
            Ok(files) => {
                let kind = if path.is_dir() { RECENT_CAMERA_IMAGE_FOLDERS } else { RECENT_CAMERA_IMAGES };
                self.to_remember.push((kind, path.to_path_buf()));
                self.files = files;
                self.frame_error = None;
            }
            Err(e) => {
                self.files.clear();
                self.frame_error = Some(e);
            }
        }
    }

    /// Opens `log_path` and its camera-frame channel as the source.
    pub fn open_log(&mut self) {
        self.select_source(FrameSourceKind::Log);
        self.generation += 1;
        self.frame = 0;
        match LogFrames::open(Path::new(self.log_path.trim())) {
            Ok(log) => {
                self.to_remember.push((RECENT_CAMERA_LOGS, PathBuf::from(self.log_path.trim())));
                self.log = Some(log);
                self.frame_error = None;
            }
            Err(e) => {
                self.log = None;
                self.frame_error = Some(e);
            }
        }
    }

    /// Opens a file or folder dropped on the window as the source: an MCAP
    /// file as a log, anything else (a PNG image, a folder of them) as image files.
    pub fn open_path(&mut self, path: &Path) {
        let is_log = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mcap"));
        if is_log && !path.is_dir() {
            self.log_path = path.display().to_string();
            self.open_log();
        } else {
            self.files_path = path.display().to_string();
            self.open_files();
        }
    }

    /// A new simulated robot, its hidden offsets drawn by `sim_seed`.
    pub fn reseed(&mut self) {
        self.sim = SimulatedRobot::new(&self.model, &CameraParams::builtin(), self.sim_seed);
        self.generation += 1;
        self.last_fit = None;
    }

    /// Group (a) for the current frame: the agent's in live mode, the edited values otherwise.
    pub fn head_geometry(&self) -> HeadGeometry {
        let c = index(self.camera);
        if !self.live() {
            return self.geometry[c];
        }
        let neck = match self.source {
            FrameSourceKind::Robot => self.feed.neck(),
            _ => self.simulated_robot().and_then(|r| r.neck(self.camera, self.frame)),
        }
        .unwrap_or([0.0, 0.0]);
        HeadGeometry { neck_yaw: neck[0], neck_pitch: neck[1], ..self.model_geometry[c] }
    }

    /// The current camera's pose through the panel's parameters.
    pub fn camera_pose(&self) -> Result<CameraPose, HeadGeometryError> {
        self.head_geometry().camera_pose(&self.params.camera(self.camera).calibration)
    }

    /// Detected points of the current frame: the simulated robot's corners.
    fn detected(&self) -> Vec<Pixel> {
        if self.source != FrameSourceKind::Simulator || self.sim_scene != SimScene::Chessboard {
            return Vec::new();
        }
        self.simulated_robot()
            .and_then(|r| r.views(self.camera).get(self.frame))
            .map(|v| v.points.iter().map(|c| c.pixel).collect())
            .unwrap_or_default()
    }

    /// The field's lines seen from `field_pose`, in pixels.
    fn field_line_pixels(&self, projector: &Projector, pose: &CameraPose) -> Vec<[Pixel; 2]> {
        // A robot process stands where it believes it is, on its station's field.
        let (robot, league) = match (self.source, &self.robot_league) {
            (FrameSourceKind::Robot, Some(league)) => (self.feed.pose.unwrap_or(self.field_pose), league),
            _ => (self.field_pose, &self.league),
        };
        let mut out = Vec::new();
        let mut add = |a: Point2<_>, b: Point2<_>| {
            if let Some(s) = project_segment(projector, pose, robot.to_robot(a), robot.to_robot(b), self.grid.min_depth)
            {
                out.push(s);
            }
        };
        for f in league.line_features() {
            match f {
                LineFeature::Segment { a, b } => add(a, b),
                LineFeature::Arc { centre, radius, start, sweep } => {
                    let n = self.settings.arc_segments;
                    let at = |k: u32| {
                        let t = start + sweep * f64::from(k) / f64::from(n);
                        Point2::new(centre.x + radius * t.cos(), centre.y + radius * t.sin())
                    };
                    for k in 0..n {
                        add(at(k), at(k + 1));
                    }
                }
            }
        }
        out
    }

    /// The overlays of the current frame with the current parameters; the
    /// reason when the parameters give no camera pose.
    pub fn overlay(&self) -> Result<Overlay, String> {
        let pose = self.camera_pose().map_err(|e| e.to_string())?;
        self.params.validate()?;
        self.grid.validate()?;
        let projector = Projector::new(self.params.camera(self.camera));
        Ok(Overlay {
            grid: if self.layers.grid { self.grid.project(&projector, &pose) } else { Vec::new() },
            field_lines: if self.layers.field_lines && self.shows_field() {
                self.field_line_pixels(&projector, &pose)
            } else {
                Vec::new()
            },
            points: if self.layers.points { self.detected() } else { Vec::new() },
        })
    }

    /// Whether the robot stands on the field: not before the simulated chessboard.
    pub fn shows_field(&self) -> bool {
        !(self.source == FrameSourceKind::Simulator && self.sim_scene == SimScene::Chessboard)
    }

    /// Whether "Auto calibrate" has views with detected points to fit.
    pub fn can_auto_calibrate(&self) -> Result<(), &'static str> {
        if self.source != FrameSourceKind::Simulator {
            return Err("no detected points in this source: auto calibration needs the simulated robot's chessboard");
        }
        if self.sim_scene != SimScene::Chessboard {
            return Err("the robot detects chessboard corners: show the chessboard");
        }
        if self.simulated_robot().is_none() {
            return Err("the simulated robot could not be made");
        }
        Ok(())
    }

    /// Fits the current camera's angles on the head (and focal length error)
    /// over every view of the simulated robot, from the current values.
    pub fn auto_calibrate(&mut self) {
        if let Err(why) = self.can_auto_calibrate() {
            self.status = Some((false, why.into()));
            return;
        }
        let Some(robot) = self.sim.as_ref().ok() else { return };
        let camera = self.camera;
        match calibrate_camera(&self.model, camera, self.params.camera(camera), robot.views(camera), &self.auto) {
            Ok(fit) => {
                self.params.camera_mut(camera).calibration = fit.calibration;
                self.status = Some((
                    true,
                    format!(
                        "{}: fitted over {} views, {} points: {:.2} px rms down to {:.2} px rms in {} iterations",
                        camera_name(camera),
                        robot.views(camera).len(),
                        fit.points,
                        fit.initial_reprojection_px_rms,
                        fit.reprojection_px_rms,
                        fit.iterations
                    ),
                ));
                self.last_fit = Some((camera, fit));
            }
            Err(e) => self.status = Some((false, format!("auto calibration failed: {e}"))),
        }
    }

    /// Writes both cameras' parameters to `save_path`, whole or not at all.
    pub fn save(&mut self) {
        let outcome = save_camera_params(Path::new(self.save_path.trim()), &self.params);
        if outcome.is_ok() {
            self.to_remember.push((RECENT_CAMERA_CONFIGS, PathBuf::from(self.save_path.trim())));
        }
        self.status = Some(match outcome {
            Ok(()) => (true, format!("saved {}", self.save_path.trim())),
            Err(e) => (false, e),
        });
    }

    /// Reads `save_path` into groups (b) and (c).
    pub fn load(&mut self) {
        let path = PathBuf::from(self.save_path.trim());
        let outcome = std::fs::read_to_string(&path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))
            .and_then(|t| CameraParams::from_toml(&t, &path.display().to_string()).map_err(|e| e.to_string()));
        self.status = Some(match outcome {
            Ok(p) => {
                self.params = p;
                self.to_remember.push((RECENT_CAMERA_CONFIGS, path.clone()));
                (true, format!("loaded {}", path.display()))
            }
            Err(e) => (false, e),
        });
    }

    /// One play step of `dt` seconds: the next frame each frame period, round and round.
    pub fn advance(&mut self, dt: f64) {
        if !self.playing {
            return;
        }
        self.play_clock += dt;
        let n = self.frame_count();
        while self.play_clock >= self.settings.frame_period {
            self.play_clock -= self.settings.frame_period;
            if n > 0 {
                self.frame = (self.frame + 1) % n;
            }
        }
    }

    /// The current frame's image.
    fn load_frame(&mut self) -> Result<CameraImage, String> {
        match self.source {
            FrameSourceKind::ImageFiles => {
                let path = self.files.get(self.frame).ok_or("no image files open: give an image file or a folder")?;
                read_image_file(path, self.params.camera(self.camera).intrinsics.image_size)
            }
            FrameSourceKind::Log => {
                let frame = self.frame;
                self.log.as_mut().ok_or("no log open: give an MCAP log with a camera channel")?.frame(frame)
            }
            FrameSourceKind::Simulator => {
                let robot = self.sim.as_ref().map_err(Clone::clone)?;
                robot.frame(&self.model, self.camera, self.frame, self.sim_scene, &self.league, self.field_pose)
            }
            FrameSourceKind::Robot => self.feed.image(),
        }
    }

    /// Robot mode, once a UI frame: asks for the next image when due, and
    /// shows a new one when it came.
    pub fn follow_robot(&mut self, view: &StationView) {
        if self.source != FrameSourceKind::Robot {
            return;
        }
        let period = std::time::Duration::from_secs_f64(self.settings.frame_period);
        if self.feed.update(view, self.camera, period, std::time::Instant::now()) {
            self.generation += 1;
        }
        if self.robot_league.as_ref().is_none_or(|l| l != &*view.league) {
            self.robot_league = Some((*view.league).clone());
        }
    }

    /// Makes sure the shown texture is the current frame's.
    fn refresh_texture(&mut self, ctx: &egui::Context) {
        let key = (self.generation, self.camera, self.frame, self.sim_scene);
        if self.shown.as_ref().is_some_and(|s| s.key == key) {
            return;
        }
        let intrinsic = self.params.camera(self.camera).intrinsics.image_size;
        let shown = match self.load_frame() {
            Ok(img) => {
                let size = [img.width as usize, img.height as usize];
                let colour = egui::ColorImage::from_rgb(size, &img.rgb);
                let texture = ctx.load_texture("calibration-frame", colour, egui::TextureOptions::LINEAR);
                // The files' own errors stay; a frame that shows clears them.
                self.frame_error = ([img.width, img.height] != intrinsic).then(|| {
                    format!(
                        "the image is {} × {} px but the intrinsics say {} × {}: the overlay is scaled to it",
                        img.width, img.height, intrinsic[0], intrinsic[1]
                    )
                });
                ShownFrame { key, texture: Some(texture), size: [img.width, img.height] }
            }
            Err(e) => {
                if self.frame_count() > 0 || self.frame_error.is_none() {
                    self.frame_error = Some(e);
                }
                ShownFrame { key, texture: None, size: intrinsic }
            }
        };
        self.shown = Some(shown);
    }

    fn source_row(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            ui.strong("Source:");
            let mut pick = self.source;
            ui.selectable_value(&mut pick, FrameSourceKind::ImageFiles, "Image files");
            ui.selectable_value(&mut pick, FrameSourceKind::Log, "Recorded log");
            ui.selectable_value(&mut pick, FrameSourceKind::Simulator, "Simulated robot (live)");
            ui.selectable_value(&mut pick, FrameSourceKind::Robot, "Robot (network)");
            self.select_source(pick);
            ui.separator();
            let mut camera = self.camera;
            for c in CameraId::ALL {
                ui.selectable_value(&mut camera, c, camera_name(c));
            }
            self.select_camera(camera);
        });
        ui.horizontal(|ui| match self.source {
            FrameSourceKind::ImageFiles => {
                let field = PathField::new("PNG file or folder", &mut self.files_path).width(SOURCE_FIELD_WIDTH).show(
                    ui,
                    &mut self.source_dialog,
                    || {
                        FileDialog::open_file(
                            RECENT_CAMERA_IMAGES,
                            "Open a camera image",
                            vec![FileFilter::png_images(), FileFilter::all()],
                        )
                    },
                );
                if ui.button(IMAGE_FOLDER_BUTTON).on_hover_text("Browse for a folder of PNG images").clicked() {
                    let dialog = FileDialog::open_folder(RECENT_CAMERA_IMAGE_FOLDERS, "Open a folder of camera images");
                    self.source_dialog = Some(dialog.start_in(self.files_path.trim()));
                }
                if ui.button("Open images").clicked() || field.submitted || field.picked.is_some() {
                    self.open_files();
                }
            }
            FrameSourceKind::Log => {
                let field = PathField::new("MCAP log", &mut self.log_path).width(SOURCE_FIELD_WIDTH).show(
                    ui,
                    &mut self.source_dialog,
                    || {
                        FileDialog::open_file(
                            RECENT_CAMERA_LOGS,
                            "Open a log with camera frames",
                            vec![FileFilter::mcap_logs(), FileFilter::all()],
                        )
                    },
                );
                if ui.button("Open log").clicked() || field.submitted || field.picked.is_some() {
                    self.open_log();
                }
                if let Some(log) = &self.log {
                    ui.label(format!("channel {}", log.topic));
                }
            }
            FrameSourceKind::Simulator => {
                let l = ui.label("Robot seed");
                let r = ui.add(DragValue::new(&mut self.sim_seed).range(0..=u64::MAX)).labelled_by(l.id);
                if r.changed() {
                    self.reseed();
                }
                ui.separator();
                ui.selectable_value(&mut self.sim_scene, SimScene::Chessboard, "Chessboard");
                ui.selectable_value(&mut self.sim_scene, SimScene::Field, "Field scene");
                ui.separator();
                ui.weak("hidden camera offsets of up to 3°, frames rendered from the true pose");
            }
            FrameSourceKind::Robot => {
                let mut chosen = self.feed.robot;
                for &r in &self.feed.heard.clone() {
                    ui.selectable_value(&mut chosen, Some(r), format!("Robot {r}"));
                }
                if chosen != self.feed.robot {
                    self.feed.robot = chosen;
                    self.feed.clear();
                }
                ui.separator();
                match (&self.feed.latest, &self.feed.error) {
                    (_, Some(e)) => ui.colored_label(ui.visuals().error_fg_color, e),
                    (Some(img), None) => ui.weak(format!(
                        "image {} at {:.1} s, {} KB, asked every {:.1} s",
                        img.request,
                        img.capture_time,
                        img.png.len().div_ceil(1024),
                        self.settings.frame_period
                    )),
                    (None, None) if self.feed.heard.is_empty() => ui.weak("no humanoid heard yet"),
                    (None, None) => ui.weak("asking for an image…"),
                };
            }
        });
        ui.horizontal(|ui| {
            let n = self.frame_count();
            let play = if self.playing { "Pause" } else { "Play" };
            if ui.add_enabled(n > 1, egui::Button::new(play)).clicked() {
                self.playing = !self.playing;
            }
            let mut shown = self.frame + 1;
            let slider = egui::Slider::new(&mut shown, 1..=n.max(1)).text(format!("frame of {n}"));
            if ui.add_enabled(n > 1, slider).changed() {
                self.frame = shown - 1;
            }
        });
    }

    fn group_a(&mut self, ui: &mut Ui) {
        let live = self.live();
        let title = if live { "(a) Head and neck — live from the agent" } else { "(a) Head and neck — editable" };
        ui.strong(title);
        let mut g = self.head_geometry();
        egui::Grid::new("calibration_head").num_columns(2).show(ui, |ui| {
            scaled(ui, "Head height", &mut g.head_height, 1e3, "mm", 1, !live);
            scaled(ui, "CCD offset forward", &mut g.ccd_offset[0], 1e3, "mm", 2, !live);
            scaled(ui, "CCD offset up", &mut g.ccd_offset[2], 1e3, "mm", 2, !live);
            degrees(ui, "Neck yaw", &mut g.neck_yaw, !live);
            degrees(ui, "Neck pitch", &mut g.neck_pitch, !live);
        });
        if !live {
            self.geometry[index(self.camera)] = g;
        }
        let processed = match self.camera_pose() {
            Ok(p) => format!(
                "camera {:.1} mm up · CCD roll {:.2}°, pitch {:.2}°, yaw {:.2}° to the ground",
                p.height * 1e3,
                p.roll.to_degrees(),
                p.pitch.to_degrees(),
                p.yaw.to_degrees()
            ),
            Err(e) => e.to_string(),
        };
        ui.label(RichText::new(processed).weak());
    }

    fn group_b(&mut self, ui: &mut Ui) {
        ui.strong(format!("(b) {} angles on the head", camera_name(self.camera)));
        let c = &mut self.params.camera_mut(self.camera).calibration;
        egui::Grid::new("calibration_angles").num_columns(2).show(ui, |ui| {
            degrees(ui, "Roll", &mut c.roll, true);
            degrees(ui, "Pitch", &mut c.pitch, true);
            degrees(ui, "Yaw", &mut c.yaw, true);
        });
        ui.horizontal(|ui| {
            let can = self.can_auto_calibrate();
            let button = ui.add_enabled(can.is_ok(), egui::Button::new("Auto calibrate"));
            let button = match can {
                Err(why) => button.on_disabled_hover_text(why),
                Ok(()) => button.on_hover_text("Levenberg-Marquardt over the robot's views of the chessboard"),
            };
            if button.clicked() {
                self.auto_calibrate();
            }
            if ui.button("Uncalibrated").clicked() {
                *self.params.camera_mut(self.camera) = CameraParams::builtin().camera(self.camera).clone();
            }
        });
        if let Some(r) = self.simulated_robot().filter(|_| self.source == FrameSourceKind::Simulator) {
            let h = r.hidden(self.camera);
            ui.label(
                RichText::new(format!(
                    "robot's hidden offsets: roll {:.2}°, pitch {:.2}°, yaw {:.2}°",
                    h.roll.to_degrees(),
                    h.pitch.to_degrees(),
                    h.yaw.to_degrees()
                ))
                .weak(),
            );
        }
    }

    fn group_c(&mut self, ui: &mut Ui) {
        ui.strong("(c) Intrinsics");
        let config = self.params.camera_mut(self.camera);
        let i = &mut config.intrinsics;
        egui::Grid::new("calibration_intrinsics").num_columns(2).show(ui, |ui| {
            scaled(ui, "Focal length", &mut i.focal_length, 1e3, "mm", 4, true);
            scaled(ui, "Pixel size", &mut i.pixel_size, 1e6, "µm", 3, true);
            scaled(ui, "CCD centre u", &mut i.ccd_centre[0], 1.0, "px", 1, true);
            scaled(ui, "CCD centre v", &mut i.ccd_centre[1], 1.0, "px", 1, true);
            scaled(ui, "Focal length error", &mut config.calibration.focal_length_error, 1e2, "%", 2, true);
        });
    }

    fn overlays_group(&mut self, ui: &mut Ui) {
        ui.strong("Overlays");
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.layers.grid, "Grid");
            ui.checkbox(&mut self.layers.field_lines, "Field lines");
            ui.checkbox(&mut self.layers.points, "Detected points");
        });
        egui::Grid::new("calibration_grid").num_columns(2).show(ui, |ui| {
            scaled(ui, "Grid cell", &mut self.grid.cell, 1e3, "mm", 1, true);
            scaled(ui, "First row ahead", &mut self.grid.first_row, 1e3, "mm", 1, true);
            for (label, cells) in [("Grid rows", &mut self.grid.rows), ("Grid columns", &mut self.grid.columns)] {
                let l = ui.label(label);
                ui.add(DragValue::new(cells).range(1..=200)).labelled_by(l.id);
                ui.end_row();
            }
        });
        let robot_belief = self.feed.pose.filter(|_| self.source == FrameSourceKind::Robot);
        let place = if self.shows_field() {
            let p = robot_belief.unwrap_or(self.field_pose);
            format!(
                "field lines: the robot at ({:.2} m, {:.2} m, {:.0}°){}",
                p.position.x,
                p.position.y,
                p.heading.to_degrees(),
                if robot_belief.is_some() { ", where it believes it stands" } else { "" }
            )
        } else {
            "field lines: none before the chessboard".to_string()
        };
        ui.label(RichText::new(place).weak());
    }

    fn save_group(&mut self, ui: &mut Ui) {
        ui.strong("Robot camera config");
        // The field's "…" picks where to save, "Load…" what to load; either acts at once.
        let mode = self.config_dialog.as_ref().map(FileDialog::mode);
        ui.horizontal(|ui| {
            let field = PathField::new("File", &mut self.save_path).width(CONFIG_FIELD_WIDTH).show(
                ui,
                &mut self.config_dialog,
                || FileDialog::save_file(RECENT_CAMERA_CONFIGS, "Save the camera config", vec![FileFilter::toml()], ""),
            );
            match (field.picked, mode) {
                (Some(_), Some(DialogMode::SaveFile)) => self.save(),
                (Some(_), _) => self.load(),
                (None, _) => {}
            }
        });
        ui.horizontal(|ui| {
            if ui.button("Save").clicked() {
                self.save();
            }
            if ui.button("Load").clicked() {
                self.load();
            }
            if ui.button(LOAD_BROWSE_BUTTON).on_hover_text("Browse for a camera config to load").clicked() {
                let dialog = FileDialog::open_file(
                    RECENT_CAMERA_CONFIGS,
                    "Load a camera config",
                    vec![FileFilter::toml(), FileFilter::all()],
                );
                self.config_dialog = Some(dialog.start_in(self.save_path.trim()));
            }
        });
        ui.label(RichText::new("Both cameras, in the format of assets/robot/camera.toml.").weak().small());
    }

    /// The source controls, the image with its overlays, the parameter groups.
    pub fn show(&mut self, ui: &mut Ui) {
        self.advance(f64::from(ui.input(|i| i.stable_dt)));
        for (kind, path) in self.to_remember.drain(..) {
            RecentFiles::remember(ui.ctx(), kind, &path);
        }
        if self.playing {
            ui.ctx().request_repaint();
        }
        self.source_row(ui);
        self.refresh_texture(ui.ctx());
        let overlay = self.overlay();
        let size = ui.available_size();
        ui.horizontal_top(|ui| {
            let image_w = (size.x - SETTINGS_WIDTH - 16.0).max(200.0);
            ui.vertical(|ui| {
                let shown = self.shown.as_ref();
                let texture = shown.and_then(|s| s.texture.as_ref()).map(TextureHandle::id);
                let image_size = shown.map_or([640, 480], |s| s.size);
                let intrinsic = self.params.camera(self.camera).intrinsics.image_size;
                // The overlay is in the intrinsics' pixels: scale it to the image.
                let sx = f64::from(image_size[0]) / f64::from(intrinsic[0].max(1));
                let sy = f64::from(image_size[1]) / f64::from(intrinsic[1].max(1));
                let scale = |p: Pixel| Pixel::new(p.u * sx, p.v * sy);
                let o = overlay.as_ref().ok();
                let grid: Vec<_> = o.map(|o| o.grid.iter().map(|s| s.map(scale)).collect()).unwrap_or_default();
                let lines: Vec<_> = o.map(|o| o.field_lines.iter().map(|s| s.map(scale)).collect()).unwrap_or_default();
                let points: Vec<_> = o.map(|o| o.points.iter().map(|&p| scale(p)).collect()).unwrap_or_default();
                let note = format!(
                    "{} · frame {} of {} · {} grid lines, {} field-line pieces, {} points",
                    camera_name(self.camera),
                    (self.frame + 1).min(self.frame_count()),
                    self.frame_count(),
                    grid.len(),
                    lines.len(),
                    points.len()
                );
                let drawn = CameraOverlay { grid: &grid, field_lines: &lines, points: &points, note: &note };
                let height = (size.y - 110.0).max(150.0);
                show_camera_view(
                    ui,
                    texture,
                    image_size,
                    &drawn,
                    &CameraViewStyle::default(),
                    egui::vec2(image_w, height),
                );
                if let Err(e) = &overlay {
                    ui.colored_label(ui.visuals().error_fg_color, format!("no overlay: {e}"));
                }
                if let Some(e) = &self.frame_error {
                    ui.colored_label(ui.visuals().warn_fg_color, e);
                }
                if let Some((ok, m)) = &self.status {
                    let colour = if *ok { ui.visuals().text_color() } else { ui.visuals().error_fg_color };
                    ui.colored_label(colour, m);
                }
            });
            ui.separator();
            ui.vertical(|ui| {
                ui.set_width(SETTINGS_WIDTH);
                egui::ScrollArea::vertical().id_salt("calibration_settings").show(ui, |ui| {
                    self.group_a(ui);
                    ui.separator();
                    self.group_b(ui);
                    ui.separator();
                    self.group_c(ui);
                    ui.separator();
                    self.overlays_group(ui);
                    ui.separator();
                    self.save_group(ui);
                });
            });
        });
    }
}

/// One grid row: a label and a value shown as `value · scale` in `unit`.
fn scaled(ui: &mut Ui, label: &str, value: &mut f64, scale: f64, unit: &str, decimals: usize, enabled: bool) {
    let l = ui.label(label);
    let mut shown = *value * scale;
    let speed = 10f64.powi(-(decimals as i32));
    let r = ui
        .add_enabled(
            enabled,
            DragValue::new(&mut shown).speed(speed).fixed_decimals(decimals).suffix(format!(" {unit}")),
        )
        .labelled_by(l.id);
    if r.changed() && shown.is_finite() {
        *value = shown / scale;
    }
    ui.end_row();
}

/// One grid row of an angle: radians inside, degrees shown.
fn degrees(ui: &mut Ui, label: &str, rad: &mut f64, enabled: bool) {
    let l = ui.label(label);
    let mut shown = rad.to_degrees();
    let r =
        ui.add_enabled(enabled, DragValue::new(&mut shown).speed(0.02).fixed_decimals(2).suffix("°")).labelled_by(l.id);
    if r.changed() && shown.is_finite() {
        *rad = shown.to_radians();
    }
    ui.end_row();
}

/// Writes `params` to `path` in the `assets/robot/camera.toml` format,
/// through a temporary file beside it, so a failed write leaves the old one.
pub fn save_camera_params(path: &Path, params: &CameraParams) -> Result<(), String> {
    if path.as_os_str().is_empty() {
        return Err("give a file name".into());
    }
    params.validate().map_err(|e| format!("not saved: {e}"))?;
    let body = toml::to_string(params).map_err(|e| format!("cannot write the config: {e}"))?;
    let text = format!("{SAVED_HEADER}{body}");
    write_through_temporary(path, &text)
}

/// Writes `text` to `path` through a temporary file beside it, so that a
/// failed write leaves the old file as it was.
pub fn write_through_temporary(path: &Path, text: &str) -> Result<(), String> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, text).map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("cannot write {}: {e}", path.display())
    })
}

impl Panel for CalibrationPanel {
    fn title(&self) -> &str {
        "Camera calibration"
    }

    fn ui(&mut self, ui: &mut Ui, view: &StationView) {
        self.follow_robot(view);
        self.show(ui);
    }
}

#[cfg(test)]
mod tests;
