//! The vision panels' frames (thesis §3.2.2.3: NaoCalib and NaoViewer are
//! clients of the robot's vision server): the camera calibration panel's
//! sources, reused — image files (PNG, JPEG, raw YUYV), a log's camera
//! channel, the simulated robot's live render of the field, a humanoid
//! robot's camera over the team network — each frame as a [`YuvImage`]
//! with, where known, the camera pose the robot believes it had and where
//! it believes it stands.

use crate::gui::calibration_panel::{HeadGeometry, LogFrames, RobotFeed, SimulatedRobot, png_files, read_image_file};
use crate::station::RemoteCommand;
use crate::station::view::StationView;
use egui::{DragValue, Ui};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use touchline_agent::frames::{Point2, Pose2, Robot};
use touchline_agent::humanoid::body_model::{BodyModel, CameraId};
use touchline_agent::humanoid::camera_pose::CameraPose;
use touchline_agent::humanoid::projection::{CameraParams, Projector};
use touchline_agent::league::LeagueProfile;
use touchline_agent::math::rng::SimRng;
use touchline_agent::vision::yuv_image::YuvImage;
use touchline_agent::worldstate::TeamColour;
use touchline_sim::sensors::camera_image::{CameraImageParams, CameraRenderer, FrameRequest};
use touchline_sim::sensors::camera_render::CameraImage;
use touchline_sim::sensors::camera_scene::OtherRobot;
use touchline_widgets::file_dialog::{FileDialog, FileFilter, PathField, RecentFiles};

use super::{SourceSettings, yuv_from_camera_image};

/// The recent-files lists of the vision panels' sources.
pub const RECENT_VISION_IMAGES: &str = "vision-images";
pub const RECENT_VISION_LOGS: &str = "vision-logs";
/// Width of the source row's path fields, points.
const SOURCE_FIELD_WIDTH: f32 = 360.0;

/// A frame as its source gives it.
enum Frame {
    Rgb(CameraImage),
    Yuv(YuvImage),
}

/// Where the frames come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FeedKind {
    ImageFiles,
    Log,
    /// The simulated robot before the field, rendered from its true pose.
    Simulator,
    /// A humanoid robot process over the team network.
    Robot,
}

/// One frame and what is known of where it was taken.
#[derive(Clone, Debug)]
pub struct FeedFrame {
    pub image: Arc<YuvImage>,
    pub camera: CameraId,
    /// s: the robot's capture time, the log's time, or 0 for a file.
    pub capture_time: f64,
    /// The camera pose the robot believes (its nominal calibration), when known.
    pub camera_pose: Option<CameraPose>,
    /// Where the robot believes it stands on the field, when known.
    pub robot_pose: Option<Pose2>,
    /// Changes whenever the frame does.
    pub id: u64,
    /// "file.png", "camera/robot1/top frame 3", …
    pub what: String,
}

/// The frame loaded for (generation, camera, frame), or why none.
type LoadedFrame = ((u64, CameraId, usize), Result<FeedFrame, String>);

pub struct ImageFeed {
    settings: SourceSettings,
    model: BodyModel,
    /// The robot's nominal camera model: what it believes of itself.
    pub params: CameraParams,
    /// The simulated robot's field.
    pub league: LeagueProfile,
    pub kind: FeedKind,
    pub camera: CameraId,
    pub frame: usize,
    pub playing: bool,
    play_clock: f64,
    pub files_path: String,
    files: Vec<PathBuf>,
    pub log_path: String,
    log: Option<LogFrames>,
    sim: Result<SimulatedRobot, String>,
    /// The simulated robot's camera renderer, made on first use.
    renderer: Option<CameraRenderer>,
    pub field_pose: Pose2,
    /// A robot's camera over the network.
    pub robot: RobotFeed,
    /// The station's league, for a network robot.
    robot_league: Option<LeagueProfile>,
    /// Files and logs: take the camera pose of a robot standing, neck straight.
    pub assume_standing: bool,
    generation: u64,
    current: Option<LoadedFrame>,
    next_id: u64,
    /// Why the source shows nothing.
    pub error: Option<String>,
    dialog: Option<FileDialog>,
    to_remember: Vec<(&'static str, PathBuf)>,
}

impl ImageFeed {
    /// Starts on the simulated robot's live camera (top, looking over the field).
    pub fn new(settings: SourceSettings) -> Self {
        let model = BodyModel::builtin_nao();
        let params = CameraParams::builtin();
        let league = LeagueProfile::from_toml(crate::runtime::match_run::BUILTIN_SPL_LEAGUE, "assets/leagues/spl.toml")
            .expect("the built-in SPL league is valid");
        let sim = SimulatedRobot::new(&model, &params, settings.sim_seed);
        let [x, y, heading] = settings.field_pose;
        Self {
            model,
            params,
            league,
            kind: FeedKind::Simulator,
            camera: CameraId::Top,
            frame: 0,
            playing: false,
            play_clock: 0.0,
            files_path: String::new(),
            files: Vec::new(),
            log_path: String::new(),
            log: None,
            sim,
            renderer: None,
            field_pose: Pose2::new(x, y, heading),
            robot: RobotFeed::default(),
            robot_league: None,
            assume_standing: false,
            generation: 0,
            current: None,
            next_id: 0,
            error: None,
            dialog: None,
            to_remember: Vec::new(),
            settings,
        }
    }

    pub fn frame_count(&self) -> usize {
        match self.kind {
            FeedKind::ImageFiles => self.files.len(),
            FeedKind::Log => self.log.as_ref().map_or(0, |l| l.count),
            FeedKind::Simulator => self.sim.as_ref().map_or(0, |r| r.views(self.camera).len()),
            FeedKind::Robot => usize::from(self.robot.latest.is_some()),
        }
    }

    pub fn select(&mut self, kind: FeedKind) {
        if kind != self.kind {
            self.kind = kind;
            self.frame = 0;
            self.generation += 1;
        }
    }

    pub fn select_camera(&mut self, camera: CameraId) {
        if camera != self.camera {
            self.camera = camera;
            self.robot.clear();
            self.generation += 1;
            self.frame = self.frame.min(self.frame_count().saturating_sub(1));
        }
    }

    /// Opens `files_path` (an image or a folder of them).
    pub fn open_files(&mut self) {
        self.select(FeedKind::ImageFiles);
        self.generation += 1;
        self.frame = 0;
        let path = PathBuf::from(self.files_path.trim());
        match png_files(&path) {
            Ok(files) => {
                self.to_remember.push((RECENT_VISION_IMAGES, path));
                self.files = files;
                self.error = None;
            }
            Err(e) => {
                self.files.clear();
                self.error = Some(e);
            }
        }
    }

    /// Opens `log_path`'s camera channel, the chosen camera's when it has several.
    pub fn open_log(&mut self) {
        self.select(FeedKind::Log);
        self.generation += 1;
        self.frame = 0;
        let path = PathBuf::from(self.log_path.trim());
        let preferred = match self.camera {
            CameraId::Top => "top",
            CameraId::Bottom => "bottom",
        };
        match LogFrames::open_preferring(&path, preferred) {
            Ok(log) => {
                self.to_remember.push((RECENT_VISION_LOGS, path));
                self.log = Some(log);
                self.error = None;
            }
            Err(e) => {
                self.log = None;
                self.error = Some(e);
            }
        }
    }

    /// A dropped path: an MCAP log, else images.
    pub fn open_path(&mut self, path: &Path) {
        if !path.is_dir() && path.extension().is_some_and(|e| e.eq_ignore_ascii_case("mcap")) {
            self.log_path = path.display().to_string();
            self.open_log();
        } else {
            self.files_path = path.display().to_string();
            self.open_files();
        }
    }

    /// Once a UI frame: a network robot's next image when due.
    pub fn follow(&mut self, view: &StationView) {
        if self.kind != FeedKind::Robot {
            return;
        }
        let period = std::time::Duration::from_secs_f64(self.settings.frame_period);
        if self.robot.update(view, self.camera, period, std::time::Instant::now()) {
            self.generation += 1;
        }
        if self.robot_league.as_ref().is_none_or(|l| l != &*view.league) {
            self.robot_league = Some((*view.league).clone());
        }
    }

    /// The field a frame's robot stands on.
    pub fn field_league(&self) -> &LeagueProfile {
        match (self.kind, &self.robot_league) {
            (FeedKind::Robot, Some(l)) => l,
            _ => &self.league,
        }
    }

    pub fn take_commands(&mut self) -> Vec<RemoteCommand> {
        self.robot.take_commands()
    }

    /// One play step of `dt` seconds.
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

    /// The camera pose a head of the body model gives with its neck at `neck`.
    fn pose_from_neck(&self, neck: [f64; 2]) -> Option<CameraPose> {
        let g = HeadGeometry::from_model(&self.model, self.camera, neck[0], neck[1]).ok()?;
        g.camera_pose(&self.params.camera(self.camera).calibration).ok()
    }

    /// What the simulated robot's true camera grabs: the realistic render
    /// (carpet, light, noise, the ball and the other team), as the match's
    /// image vision sees it.
    fn render_simulated(&mut self, projector: &Projector, pose: &CameraPose) -> YuvImage {
        let league = &self.league;
        let renderer = self.renderer.get_or_insert_with(|| CameraRenderer::new(league, &CameraImageParams::builtin()));
        let s = &self.settings;
        let others: Vec<OtherRobot> = s
            .sim_opponents
            .iter()
            .map(|&[x, y, heading]| OtherRobot { pose: Pose2::new(x, y, heading), team: TeamColour::Magenta })
            .collect();
        let ball = renderer.ball_at(self.field_pose.to_field(Point2::<Robot>::new(s.sim_ball[0], s.sim_ball[1])));
        let request = FrameRequest {
            robot: self.field_pose,
            projector,
            pose,
            ball: Some(ball),
            others: &others,
            head_rate: [0.0; 2],
            time: self.frame as f64 * s.frame_period,
        };
        let mut rng = SimRng::seeded(s.sim_seed).fork(self.frame as u64);
        renderer.render(&request, &mut rng).image
    }

    fn load(&mut self) -> Result<FeedFrame, String> {
        let yuv_size = self.params.camera(self.camera).intrinsics.image_size;
        let standing = self.assume_standing.then(|| self.pose_from_neck([0.0, 0.0])).flatten();
        let (img, capture_time, camera_pose, robot_pose, what) = match self.kind {
            FeedKind::ImageFiles => {
                let path = self.files.get(self.frame).ok_or("no image files open: give an image or a folder")?;
                let img = read_image_file(path, yuv_size)?;
                let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into());
                (Frame::Rgb(img), 0.0, standing, None, name)
            }
            FeedKind::Log => {
                let frame = self.frame;
                let log = self.log.as_mut().ok_or("no log open: give an MCAP log with a camera channel")?;
                let (img, t_ns) = log.frame_at(frame)?;
                let what = format!("{} frame {}", log.topic, frame + 1);
                (Frame::Rgb(img), t_ns as f64 * 1e-9, standing, None, what)
            }
            FeedKind::Simulator => {
                let robot = self.sim.as_ref().map_err(Clone::clone)?;
                let neck = robot.neck(self.camera, self.frame).unwrap_or([0.0, 0.0]);
                let (projector, pose) = robot.true_view(&self.model, self.camera, self.frame)?;
                let what = format!("simulated robot, head pose {}", self.frame + 1);
                let image = self.render_simulated(&projector, &pose);
                (Frame::Yuv(image), 0.0, self.pose_from_neck(neck), Some(self.field_pose), what)
            }
            FeedKind::Robot => {
                let img = self.robot.image()?;
                let latest = self.robot.latest.as_ref().ok_or("no image yet")?;
                let what = format!("robot {} image {}", latest.robot, latest.request);
                let t = latest.capture_time;
                let neck = latest.neck;
                (Frame::Rgb(img), t, self.pose_from_neck(neck), self.robot.pose, what)
            }
        };
        let image = match img {
            Frame::Rgb(img) => yuv_from_camera_image(&img)?,
            Frame::Yuv(image) => image,
        };
        // The projection is in the intrinsics' pixels: another size has no usable pose.
        let fits = [image.width(), image.height()] == yuv_size;
        self.next_id += 1;
        Ok(FeedFrame {
            image: Arc::new(image),
            camera: self.camera,
            capture_time,
            camera_pose: camera_pose.filter(|_| fits),
            robot_pose,
            id: self.next_id,
            what,
        })
    }

    /// The current frame, loaded once.
    pub fn current(&mut self) -> Result<&FeedFrame, &str> {
        let key = (self.generation, self.camera, self.frame);
        if self.current.as_ref().is_none_or(|(k, _)| *k != key) {
            let loaded = self.load();
            self.current = Some((key, loaded));
        }
        match &self.current {
            Some((_, Ok(f))) => Ok(f),
            Some((_, Err(e))) => Err(e.as_str()),
            None => Err("no frame"),
        }
    }

    /// Forgets the loaded frame (the assumed pose changed).
    pub fn reload(&mut self) {
        self.generation += 1;
    }

    /// The source rows: kind and camera, the kind's own controls, the frames.
    pub fn ui(&mut self, ui: &mut Ui) {
        for (kind, path) in self.to_remember.drain(..) {
            RecentFiles::remember(ui.ctx(), kind, &path);
        }
        self.advance(f64::from(ui.input(|i| i.stable_dt)));
        if self.playing {
            ui.ctx().request_repaint();
        }
        ui.horizontal(|ui| {
            ui.strong("Source:");
            let mut kind = self.kind;
            ui.selectable_value(&mut kind, FeedKind::ImageFiles, "Image files");
            ui.selectable_value(&mut kind, FeedKind::Log, "Recorded log");
            ui.selectable_value(&mut kind, FeedKind::Simulator, "Simulated robot (live)");
            ui.selectable_value(&mut kind, FeedKind::Robot, "Robot (network)");
            self.select(kind);
            ui.separator();
            let mut camera = self.camera;
            ui.selectable_value(&mut camera, CameraId::Top, "Top camera");
            ui.selectable_value(&mut camera, CameraId::Bottom, "Bottom camera");
            self.select_camera(camera);
        });
        ui.horizontal(|ui| match self.kind {
            FeedKind::ImageFiles => {
                let field = PathField::new("Image file or folder", &mut self.files_path)
                    .width(SOURCE_FIELD_WIDTH)
                    .show(ui, &mut self.dialog, || {
                        FileDialog::open_file(
                            RECENT_VISION_IMAGES,
                            "Open a camera image (PNG, JPEG, YUYV)",
                            vec![FileFilter::images(), FileFilter::all()],
                        )
                    });
                if ui.button("Open images").clicked() || field.submitted || field.picked.is_some() {
                    self.open_files();
                }
                self.standing_box(ui);
            }
            FeedKind::Log => {
                let field = PathField::new("MCAP log", &mut self.log_path).width(SOURCE_FIELD_WIDTH).show(
                    ui,
                    &mut self.dialog,
                    || {
                        FileDialog::open_file(
                            RECENT_VISION_LOGS,
                            "Open a log with camera images",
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
                self.standing_box(ui);
            }
            FeedKind::Simulator => {
                let l = ui.label("Robot seed");
                let r = ui.add(DragValue::new(&mut self.settings.sim_seed)).labelled_by(l.id);
                if r.changed() {
                    self.sim = SimulatedRobot::new(&self.model, &self.params, self.settings.sim_seed);
                    self.generation += 1;
                }
                ui.weak("the field rendered from the robot's true pose; its head looks around");
            }
            FeedKind::Robot => {
                let mut chosen = self.robot.robot;
                for &r in &self.robot.heard.clone() {
                    ui.selectable_value(&mut chosen, Some(r), format!("Robot {r}"));
                }
                if chosen != self.robot.robot {
                    self.robot.robot = chosen;
                    self.robot.clear();
                }
                match (&self.robot.latest, &self.robot.error) {
                    (_, Some(e)) => ui.colored_label(ui.visuals().error_fg_color, e),
                    (Some(img), None) => ui.weak(format!("image {} at {:.1} s", img.request, img.capture_time)),
                    (None, None) if self.robot.heard.is_empty() => ui.weak("no humanoid heard yet"),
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

    fn standing_box(&mut self, ui: &mut Ui) {
        let r = ui
            .checkbox(&mut self.assume_standing, "Robot standing, neck straight")
            .on_hover_text("Take the camera pose of a standing robot looking straight ahead for the ground projection");
        if r.changed() {
            self.reload();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> SourceSettings {
        super::super::VisionPanelParams::builtin().source
    }

    #[test]
    fn the_simulated_robot_sees_the_field_and_knows_its_pose() {
        let mut feed = ImageFeed::new(settings());
        assert!(feed.frame_count() > 1);
        let f = feed.current().unwrap().clone();
        assert_eq!((f.image.width(), f.image.height()), (640, 480));
        assert!(f.camera_pose.is_some() && f.robot_pose.is_some());
        // The same frame is not loaded again; the next one is new.
        assert_eq!(feed.current().unwrap().id, f.id);
        feed.frame = 1;
        assert_ne!(feed.current().unwrap().id, f.id);
    }

    #[test]
    fn files_of_every_kind_open_and_a_yuv_file_keeps_its_colours() {
        let dir = std::env::temp_dir().join(format!("touchline-imagefeed-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let yuv = YuvImage::filled(640, 480, [120, 100, 90]).unwrap();
        std::fs::write(dir.join("a.yuv"), yuv.yuyv()).unwrap();
        image::RgbImage::from_pixel(6, 4, image::Rgb([200, 30, 30])).save(dir.join("b.png")).unwrap();
        image::RgbImage::from_pixel(6, 4, image::Rgb([30, 30, 200])).save(dir.join("c.jpg")).unwrap();
        let mut feed = ImageFeed::new(settings());
        feed.files_path = dir.display().to_string();
        feed.open_files();
        assert_eq!(feed.frame_count(), 3);
        let f = feed.current().unwrap();
        assert!(f.camera_pose.is_none(), "a file's pose is unknown");
        let [y, u, v] = f.image.yuv(10, 10);
        assert!(y.abs_diff(120) <= 1 && u.abs_diff(100) <= 1 && v.abs_diff(90) <= 1, "{y} {u} {v}");
        feed.frame = 2;
        let [r, _, b] = touchline_agent::vision::yuv_image::yuv_to_rgb(feed.current().unwrap().image.yuv(2, 2));
        assert!(b > 150 && r < 80, "the JPEG decodes: {r} {b}");
        feed.assume_standing = true;
        feed.frame = 0;
        feed.reload();
        assert!(feed.current().unwrap().camera_pose.is_some(), "640 × 480 with the standing pose");
        std::fs::remove_dir_all(&dir).ok();
    }
}
