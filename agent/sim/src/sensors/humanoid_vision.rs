//! The simulated NAO vision process (thesis §5.1, §5.2): each frame it
//! reports points on the white field lines, the ball and the goal posts in
//! *pixel* coordinates, projected through the robot's TRUE camera (hidden
//! calibration included) with pixel noise, at 7–15 frames a second with
//! per-frame jitter. Each frame is stamped with its capture time and handed
//! to the agent only after a processing delay, so that the agent must find
//! the capture-time pose in its history (Algorithm 10).
//!
//! [`render_view`] renders the synthetic image of what a camera sees (field
//! lines or a chessboard on the ground) for the calibration panel.
//! Parameters: `assets/sim/humanoid_vision.toml`.

use crate::scenarios::camera_calibration_scenario::Chessboard;
use crate::sensors::camera_render::{CameraImage, GroundScene, RenderColours, render};
use crate::sensors::camera_scene::OtherRobot;
use crate::sensors::image_vision::ImageVision;
use crate::world::humanoid_sim::HumanoidSim;
use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::frames::{Field, Point2, Pose2};
use touchline_agent::humanoid::body_model::CameraId;
use touchline_agent::humanoid::camera_pose::CameraPose;
use touchline_agent::humanoid::projection::{Pixel, Projector};
use touchline_agent::humanoid::vision_frame::VisionFrame;
use touchline_agent::league::LeagueProfile;
use touchline_agent::math::rng::SimRng;

/// `assets/sim/humanoid_vision.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanoidVisionParams {
    pub min_fps: f64,
    pub max_fps: f64,
    pub min_delay: f64,
    pub max_delay: f64,
    pub pixel_noise: f64,
    pub line_spacing: f64,
    pub max_line_range: f64,
    pub max_object_range: f64,
}

impl HumanoidVisionParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !(pos(p.min_fps) && p.max_fps.is_finite() && p.max_fps >= p.min_fps) {
            return Err(invalid(source_name, "need 0 < min_fps <= max_fps"));
        }
        if !(pos(p.min_delay) && p.max_delay.is_finite() && p.max_delay >= p.min_delay) {
            return Err(invalid(source_name, "need 0 < min_delay <= max_delay"));
        }
        if !(p.pixel_noise.is_finite() && p.pixel_noise >= 0.0) {
            return Err(invalid(source_name, "pixel_noise must be >= 0"));
        }
        if !(pos(p.line_spacing) && pos(p.max_line_range) && pos(p.max_object_range)) {
            return Err(invalid(source_name, "line_spacing and the ranges must be positive"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../../assets/sim/humanoid_vision.toml"), "assets/sim/humanoid_vision.toml")
            .expect("the built-in vision parameters are valid")
    }
}
pub use touchline_agent::league::{goal_posts, line_samples};

/// Where a field point shows in the image, with noise; None if unseen.
fn see(
    projector: &Projector,
    pose: &CameraPose,
    robot: Pose2,
    p: Point2<Field>,
    range: f64,
    noise: f64,
    rng: &mut SimRng,
) -> Option<Pixel> {
    let local = robot.to_robot(p);
    if (local - pose.position).norm() > range {
        return None;
    }
    let exact = projector.ground_to_pixel(local, pose).ok()?;
    if !projector.contains(exact) {
        return None;
    }
    let noisy = Pixel::new(exact.u + rng.gaussian(noise), exact.v + rng.gaussian(noise));
    projector.contains(noisy).then_some(noisy)
}

/// One camera's detections from its true pose.
pub fn capture(
    params: &HumanoidVisionParams,
    scene: &VisionScene,
    body: &HumanoidSim,
    camera: CameraId,
    time: f64,
    rng: &mut SimRng,
) -> Option<VisionFrame> {
    let pose = body.true_camera_pose(camera)?;
    let projector = body.projector(camera);
    let robot = body.pose();
    let noise = params.pixel_noise;
    let line_pixels = scene
        .lines
        .iter()
        .filter_map(|&p| see(projector, &pose, robot, p, params.max_line_range, noise, rng))
        .collect();
    let ball = scene.ball.and_then(|b| see(projector, &pose, robot, b, params.max_object_range, noise, rng));
    let posts = scene
        .posts
        .iter()
        .filter_map(|&p| see(projector, &pose, robot, p, params.max_object_range, noise, rng))
        .collect();
    Some(VisionFrame { camera, capture_time: time, line_pixels, ball, posts })
}

/// What there is to see on the field.
#[derive(Clone, Debug)]
pub struct VisionScene {
    pub lines: Vec<Point2<Field>>,
    pub posts: [Point2<Field>; 4],
    pub ball: Option<Point2<Field>>,
    /// Every robot on the field (the cameras' images show them).
    pub robots: Vec<OtherRobot>,
}

impl VisionScene {
    pub fn new(profile: &LeagueProfile, params: &HumanoidVisionParams) -> Self {
        Self {
            lines: line_samples(profile, params.line_spacing),
            posts: goal_posts(profile),
            ball: None,
            robots: Vec::new(),
        }
    }
}

/// Robots closer than this to the observer are the observer itself (bodies
/// collide long before), m.
const SELF_RADIUS: f64 = 0.01;

/// One robot's vision process: when it grabs the next frame and the frames
/// still being processed.
#[derive(Debug)]
pub struct HumanoidVision {
    params: HumanoidVisionParams,
    next_capture: f64,
    /// Frames in processing, with their delivery times.
    pending: Vec<(f64, VisionFrame)>,
    captures: Vec<f64>,
    delays: Vec<f64>,
    /// The vision process on rendered images, when the robot sees through it.
    images: Option<Box<ImageVision>>,
}

impl HumanoidVision {
    pub fn new(params: HumanoidVisionParams, start: f64) -> Self {
        Self {
            params,
            next_capture: start,
            pending: Vec::new(),
            captures: Vec::new(),
            delays: Vec::new(),
            images: None,
        }
    }

    /// The same timing, but each frame rendered and processed by `images`.
    pub fn with_images(params: HumanoidVisionParams, start: f64, images: ImageVision) -> Self {
        Self { images: Some(Box::new(images)), ..Self::new(params, start) }
    }

    /// The image vision, when this robot sees through it.
    pub fn images(&self) -> Option<&ImageVision> {
        self.images.as_deref()
    }

    pub fn params(&self) -> &HumanoidVisionParams {
        &self.params
    }

    /// Grabs a frame of both cameras if one is due at `time`, and returns
    /// the frames whose processing has finished by `time`, oldest first.
    pub fn step(&mut self, time: f64, scene: &VisionScene, body: &HumanoidSim, rng: &mut SimRng) -> Vec<VisionFrame> {
        if let Some(images) = self.images.as_mut() {
            images.track_head(body, time);
        }
        if time >= self.next_capture {
            let p = &self.params;
            self.captures.push(time);
            let me = body.pose().position;
            let others: Vec<OtherRobot> =
                scene.robots.iter().filter(|r| r.pose.position.distance(me) > SELF_RADIUS).copied().collect();
            for camera in CameraId::ALL {
                let frame = match self.images.as_mut() {
                    Some(images) => images.capture(body, camera, scene.ball, &others, time, rng),
                    None => capture(p, scene, body, camera, time, rng),
                };
                if let Some(frame) = frame {
                    let delay = rng.range(p.min_delay, p.max_delay);
                    self.delays.push(delay);
                    self.pending.push((time + delay, frame));
                }
            }
            self.next_capture = time + rng.range(1.0 / p.max_fps, 1.0 / p.min_fps);
        }
        let mut ready: Vec<(f64, VisionFrame)> = Vec::new();
        let mut i = 0;
        while i < self.pending.len() {
            if self.pending[i].0 <= time + 1e-12 {
                ready.push(self.pending.swap_remove(i));
            } else {
                i += 1;
            }
        }
        ready.sort_by(|a, b| a.1.capture_time.total_cmp(&b.1.capture_time));
        ready.into_iter().map(|(_, f)| f).collect()
    }

    /// Capture times so far.
    pub fn capture_times(&self) -> &[f64] {
        &self.captures
    }
    /// Each delivered or pending frame's processing delay, s.
    pub fn delays(&self) -> &[f64] {
        &self.delays
    }
}

/// For the GUI's calibration panel: what `camera` of `body` sees right now,
/// rendered from its true pose (None while the robot is fallen).
pub fn render_view(
    profile: &LeagueProfile,
    body: &HumanoidSim,
    camera: CameraId,
    chessboard: Option<&Chessboard>,
    colours: &RenderColours,
) -> Option<CameraImage> {
    let pose = body.true_camera_pose(camera)?;
    let scene = match chessboard {
        Some(board) => GroundScene::Chessboard(board),
        None => GroundScene::Field { profile, robot: body.pose() },
    };
    Some(render(body.projector(camera), &pose, scene, colours))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenarios::camera_calibration_scenario::{CalibrationScenario, hidden_calibration};
    use crate::world::humanoid_sim::{HumanoidSim, HumanoidSimParams};
    use touchline_agent::humanoid::body_model::BodyModel;
    use touchline_agent::humanoid::projection::CameraParams;

    fn spl() -> LeagueProfile {
        LeagueProfile::from_toml(include_str!("../../../../assets/leagues/spl.toml"), "spl.toml").unwrap()
    }

    fn offset_robot(pose: Pose2, seed: u64) -> HumanoidSim {
        let hidden = hidden_calibration(&CalibrationScenario::builtin(), seed);
        let mut rng = SimRng::seeded(seed);
        let mut h = HumanoidSim::new(
            HumanoidSimParams::builtin(),
            BodyModel::builtin_nao(),
            &CameraParams::builtin(),
            hidden,
            pose,
            &mut rng,
        )
        .unwrap();
        h.set_head(0.0, 0.3, 1.0).unwrap();
        for _ in 0..50 {
            h.step(0.01, &mut rng);
        }
        h
    }

    #[test]
    fn frames_come_at_7_to_15_fps_after_a_delay() {
        let profile = spl();
        let body = offset_robot(Pose2::new(-0.45, 0.3, 0.0), 1);
        let scene = VisionScene::new(&profile, &HumanoidVisionParams::builtin());
        let mut vision = HumanoidVision::new(HumanoidVisionParams::builtin(), 0.0);
        let mut rng = SimRng::seeded(2);
        let mut delivered = Vec::new();
        for k in 0..2000 {
            let t = f64::from(k) * 0.01;
            for f in vision.step(t, &scene, &body, &mut rng) {
                assert!(t - f.capture_time >= 0.03 - 1e-9, "delivered {} s after capture", t - f.capture_time);
                delivered.push(f);
            }
        }
        let c = vision.capture_times();
        for w in c.windows(2) {
            let fps = 1.0 / (w[1] - w[0]);
            // Captures fall on 10 ms cycles, so an interval rounds up by at most one cycle.
            assert!((1.0 / (1.0 / 7.0 + 0.01)..=15.0 + 1e-9).contains(&fps), "{fps} fps");
        }
        let rate = (c.len() - 1) as f64 / (c[c.len() - 1] - c[0]);
        assert!((7.0..=15.0).contains(&rate), "{rate}");
        let distinct: std::collections::BTreeSet<u64> =
            c.windows(2).map(|w| ((w[1] - w[0]) * 1000.0).round() as u64).collect();
        assert!(distinct.len() > 3, "the interval jitters: {distinct:?}");
        assert!(delivered.iter().all(|f| f.line_pixels.len() > 10), "lines are in view of both cameras");
        assert!(delivered.iter().any(|f| f.camera == CameraId::Bottom));
        assert!(vision.delays().iter().all(|&d| d > 0.0));
    }

    #[test]
    fn pixels_project_back_with_the_true_calibration() {
        let profile = spl();
        let pose = Pose2::new(-0.45, 0.3, 0.0);
        let body = offset_robot(pose, 7);
        let mut params = HumanoidVisionParams::builtin();
        params.pixel_noise = 0.0;
        let scene = VisionScene::new(&profile, &params);
        let mut rng = SimRng::seeded(3);
        let lines = profile.line_features();
        for camera in CameraId::ALL {
            let frame = capture(&params, &scene, &body, camera, 0.0, &mut rng).unwrap();
            let cam_pose = body.true_camera_pose(camera).unwrap();
            assert!(frame.line_pixels.len() > 5, "{camera:?}");
            for px in &frame.line_pixels {
                let ground = body.projector(camera).pixel_to_ground(*px, &cam_pose).unwrap();
                let d = profile.distance_to_lines(&lines, pose.to_field(ground));
                assert!(d < 1e-6, "{camera:?}: {d} m off the lines");
            }
            // The nominal (uncalibrated) camera puts them elsewhere: the offsets matter.
            let nominal = Projector::new(&CameraParams::builtin().camera(camera).clone());
            let far = frame
                .line_pixels
                .iter()
                .map(|px| {
                    let g = nominal.pixel_to_ground(*px, &cam_pose).unwrap();
                    profile.distance_to_lines(&lines, pose.to_field(g))
                })
                .fold(0.0, f64::max);
            assert!(far > 1e-3, "{camera:?}: {far}");
        }
    }

    #[test]
    fn render_view_shows_lines_of_the_true_camera() {
        let profile = spl();
        let body = offset_robot(Pose2::new(0.0, -0.6, 1.57), 1);
        let colours = RenderColours::builtin();
        let img = render_view(&profile, &body, CameraId::Bottom, None, &colours).unwrap();
        assert_eq!((img.width, img.height), (640, 480));
        let lines = img.rgb.chunks(3).filter(|c| *c == colours.line).count();
        assert!(lines > 100, "{lines} line pixels");
        let board = CalibrationScenario::builtin().board;
        let img = render_view(&profile, &body, CameraId::Bottom, Some(&board), &colours).unwrap();
        assert!(img.rgb.chunks(3).any(|c| c == colours.board_dark));
    }
}
