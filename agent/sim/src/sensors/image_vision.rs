//! The NAO's vision process on camera images in the simulator (issue 23;
//! thesis §3.2.2.3, §4.1, §4.3.3): each frame is rendered from the camera's
//! true pose ([`CameraRenderer`]), then the agent crate's pure vision
//! ([`Vision`]) finds the line points, the ball and the posts in it, with
//! an automatic colour table the robot made itself, as at a new venue.
//! The camera pose the vision uses is the robot's belief (its kinematics
//! with the nominal calibration), never the truth.
//!
//! Every frame is also scored against the renderer's truth: line-point
//! precision, and ball detections against the visible ball. The wall time
//! of the render and of the vision is kept apart from the figures, which
//! stay deterministic.

use crate::sensors::camera_image::{
    CameraImageParams, CameraRenderer, FrameRequest, RenderedFrame, half_size_projector,
};
use crate::sensors::camera_scene::OtherRobot;
use crate::sensors::camera_truth::PixelClass;
use crate::world::humanoid_sim::HumanoidSim;
use serde::{Deserialize, Serialize};
use std::time::Instant;
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::frames::{Field, Point2};
use touchline_agent::humanoid::body_model::CameraId;
use touchline_agent::humanoid::camera_pose::{CameraPose, CameraPoseInput, extract_camera_pose};
use touchline_agent::humanoid::kinematics::forward_kinematics;
use touchline_agent::humanoid::projection::{CameraParams, Pixel, Projector};
use touchline_agent::humanoid::vision_frame::VisionFrame;
use touchline_agent::league::LeagueProfile;
use touchline_agent::math::rng::SimRng;
use touchline_agent::vision::auto_colour_table::{AutoColourParams, auto_colour_table};
use touchline_agent::vision::colour_table::ColourTable;
use touchline_agent::vision::vision_pipeline::{CameraView, Vision, VisionInput, VisionResult};

/// How the simulated humanoids see: detections handed over by the sensor
/// model, or the vision process on rendered images.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VisionMode {
    #[default]
    Detections,
    Images,
}

/// `assets/sim/image_vision.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageVisionParams {
    pub table_refresh_s: f64,
    pub line_tolerance_px: f64,
    pub min_ball_visible_share: f64,
    pub min_ball_diameter_px: f64,
    pub ball_match_radii: f64,
}

impl ImageVisionParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        let nonneg = [p.table_refresh_s, p.line_tolerance_px, p.min_ball_diameter_px, p.ball_match_radii];
        if nonneg.iter().any(|v| !(v.is_finite() && *v >= 0.0)) || !(0.0..=1.0).contains(&p.min_ball_visible_share) {
            return Err(invalid(source_name, "tolerances and periods must be >= 0, min_ball_visible_share in [0, 1]"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../../assets/sim/image_vision.toml"), "assets/sim/image_vision.toml")
            .expect("the built-in image-vision parameters are valid")
    }
}

/// The vision's record against the renderer's truth, over many frames.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct VisionScore {
    pub frames: u64,
    pub line_points: u64,
    /// Line points within the tolerance of a true line pixel.
    pub line_points_right: u64,
    /// Frames in which the ball was visible and large enough.
    pub ball_visible_frames: u64,
    /// ... and the vision found it there.
    pub ball_found_frames: u64,
    /// Balls reported where there was none.
    pub ball_false_positives: u64,
    pub posts_found: u64,
}

impl VisionScore {
    pub fn add(&mut self, other: &VisionScore) {
        self.frames += other.frames;
        self.line_points += other.line_points;
        self.line_points_right += other.line_points_right;
        self.ball_visible_frames += other.ball_visible_frames;
        self.ball_found_frames += other.ball_found_frames;
        self.ball_false_positives += other.ball_false_positives;
        self.posts_found += other.posts_found;
    }

    pub fn line_precision(&self) -> Option<f64> {
        (self.line_points > 0).then(|| self.line_points_right as f64 / self.line_points as f64)
    }

    pub fn ball_detection_rate(&self) -> Option<f64> {
        (self.ball_visible_frames > 0).then(|| self.ball_found_frames as f64 / self.ball_visible_frames as f64)
    }

    pub fn ball_false_positives_per_frame(&self) -> Option<f64> {
        (self.frames > 0).then(|| self.ball_false_positives as f64 / self.frames as f64)
    }

    /// Scores one frame's result against its truth (pixels at the image's own scale).
    pub fn score(&mut self, result: &VisionResult, frame: &RenderedFrame, params: &ImageVisionParams) {
        let truth = &frame.truth;
        self.frames += 1;
        let tol = params.line_tolerance_px;
        for p in &result.frame.line_pixels {
            self.line_points += 1;
            if truth.distance_to_nearest(PixelClass::Line, p.u, p.v, tol).is_finite() {
                self.line_points_right += 1;
            }
        }
        let visible = truth.ball.filter(|b| {
            b.visible_share >= params.min_ball_visible_share && 2.0 * b.radius > params.min_ball_diameter_px
        });
        let near_truth = |u: f64, v: f64| {
            truth.ball.is_some_and(|b| {
                b.visible_share > 0.0
                    && (u - b.centre.u).hypot(v - b.centre.v) <= (params.ball_match_radii * b.radius).max(3.0)
            })
        };
        if visible.is_some() {
            self.ball_visible_frames += 1;
        }
        if let Some(seen) = result.ball {
            if near_truth(seen.u, seen.v) {
                if visible.is_some() {
                    self.ball_found_frames += 1;
                }
            } else {
                self.ball_false_positives += 1;
            }
        }
        self.posts_found += result.frame.posts.len() as u64;
    }
}

/// Wall time of one frame's stages, µs (not part of any figure that must repeat).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameTiming {
    pub render_us: f64,
    pub vision_us: f64,
    pub pixels: u32,
}

/// One robot's cameras and vision process on images.
pub struct ImageVision {
    params: ImageVisionParams,
    renderer: CameraRenderer,
    vision: Vision,
    auto: AutoColourParams,
    /// Each camera's automatic table and when it was made.
    tables: [Option<(f64, ColourTable)>; 2],
    frames: [Option<RenderedFrame>; 2],
    bottom_half: Option<Projector>,
    nominal: CameraParams,
    /// The head's [yaw, pitch] at the last cycle, for the motion blur.
    last_head: Option<(f64, [f64; 2])>,
    head_rate: [f64; 2],
    pub score: VisionScore,
    pub timings: Vec<FrameTiming>,
}

impl ImageVision {
    /// The vision of a robot whose believed cameras are `nominal`.
    pub fn new(
        profile: &LeagueProfile,
        params: ImageVisionParams,
        render: &CameraImageParams,
        nominal: CameraParams,
    ) -> Self {
        Self {
            renderer: CameraRenderer::new(profile, render),
            vision: Vision::new(),
            auto: AutoColourParams::builtin(),
            tables: [None, None],
            frames: [None, None],
            bottom_half: None,
            nominal,
            last_head: None,
            head_rate: [0.0; 2],
            score: VisionScore::default(),
            timings: Vec::new(),
            params,
        }
    }

    /// Every cycle: follows the head, whose speed blurs the images.
    pub fn track_head(&mut self, body: &HumanoidSim, time: f64) {
        let head = head_angles(body);
        if let Some((t, last)) = self.last_head
            && time > t
        {
            let dt = time - t;
            self.head_rate = [(head[0] - last[0]) / dt, (head[1] - last[1]) / dt];
        }
        self.last_head = Some((time, head));
    }

    /// The camera pose the robot believes: its joints and IMU through its nominal calibration.
    fn believed_pose(nominal: &CameraParams, body: &HumanoidSim, camera: CameraId) -> Option<CameraPose> {
        let kinematics = forward_kinematics(body.model(), body.joints()).ok()?;
        extract_camera_pose(CameraPoseInput {
            model: body.model(),
            body: &kinematics,
            camera,
            calibration: &nominal.camera(camera).calibration,
            imu: body.torso(),
        })
        .ok()
    }

    /// Grabs and processes one frame of `camera`; None while the robot lies.
    pub fn capture(
        &mut self,
        body: &HumanoidSim,
        camera: CameraId,
        ball: Option<Point2<Field>>,
        others: &[OtherRobot],
        time: f64,
        rng: &mut SimRng,
    ) -> Option<VisionFrame> {
        let true_pose = body.true_camera_pose(camera)?;
        let half = camera == CameraId::Bottom && self.renderer.params().output.bottom_half_size;
        if half && self.bottom_half.is_none() {
            self.bottom_half = Some(half_size_projector(body.true_camera(camera)));
        }
        let true_projector = if half { self.bottom_half.as_ref().expect("made above") } else { body.projector(camera) };
        let request = FrameRequest {
            robot: body.pose(),
            projector: true_projector,
            pose: &true_pose,
            ball: ball.map(|b| self.renderer.ball_at(b)),
            others,
            head_rate: self.head_rate,
            time,
        };
        let slot = camera as usize;
        let started = Instant::now();
        let frame = match self.frames[slot].as_mut() {
            Some(f) => {
                self.renderer.render_into(&request, rng, f);
                f
            }
            None => self.frames[slot].insert(self.renderer.render(&request, rng)),
        };
        let render_us = started.elapsed().as_secs_f64() * 1e6;
        let refresh = self.params.table_refresh_s;
        if self.tables[slot].as_ref().is_none_or(|(t, _)| refresh > 0.0 && time - t >= refresh) {
            self.tables[slot] = Some((time, auto_colour_table(&frame.image, &self.auto).table));
        }
        let table = &self.tables[slot].as_ref().expect("made above").1;
        // The robot's belief of its camera, at the image's scale.
        let believed_projector = if half {
            half_size_projector(self.nominal.camera(camera))
        } else {
            Projector::new(self.nominal.camera(camera))
        };
        let believed = Self::believed_pose(&self.nominal, body, camera);
        let view = believed.as_ref().map(|pose| CameraView { projector: &believed_projector, pose });
        let started = Instant::now();
        let result = self.vision.process(VisionInput { image: &frame.image, table, camera, view, capture_time: time });
        let vision_us = started.elapsed().as_secs_f64() * 1e6;
        self.score.score(&result, frame, &self.params);
        self.timings.push(FrameTiming { render_us, vision_us, pixels: frame.image.width() * frame.image.height() });
        let mut out = result.frame;
        if half {
            // Half-size pixels are twice the full size's: the same rays at twice the coordinates.
            let full = |p: Pixel| Pixel::new(p.u * 2.0, p.v * 2.0);
            out.line_pixels.iter_mut().for_each(|p| *p = full(*p));
            out.posts.iter_mut().for_each(|p| *p = full(*p));
            out.ball = out.ball.map(full);
        }
        Some(out)
    }
}

impl std::fmt::Debug for ImageVision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ImageVision").field("score", &self.score).field("frames", &self.timings.len()).finish()
    }
}

fn head_angles(body: &HumanoidSim) -> [f64; 2] {
    let angle = |name: &str| body.model().joint_id(name).map_or(0.0, |j| body.joints().as_slice()[j.index()]);
    [angle("HeadYaw"), angle("HeadPitch")]
}
