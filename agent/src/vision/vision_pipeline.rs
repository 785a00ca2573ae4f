//! The vision process, stage by stage (thesis §4.1's order): classify,
//! bound the field, scan, find transitions, find the ball, find the posts.
//! Its output is the [`VisionFrame`] the SPL agent reads, plus what the
//! robot's-eye viewer draws.
//!
//! Pixel coordinates are continuous: pixel (column `i`, row `j`) covers
//! `[i, i + 1) × [j, j + 1)` and its centre is `(i + 0.5, j + 0.5)`.
//! Parameters: `assets/vision/vision.toml`.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::Point2;
use crate::humanoid::body_model::CameraId;
use crate::humanoid::camera_pose::CameraPose;
use crate::humanoid::projection::{Pixel, Projector};
use crate::humanoid::vision_frame::VisionFrame;
use crate::vision::ball_blobs::{BallParams, BallScratch, ball_candidates};
use crate::vision::body_mask::{BodyMask, BodyMaskParams};
use crate::vision::classified_image::Classifier;
use crate::vision::colour_table::ColourTable;
use crate::vision::field_boundary::{FieldBoundaryParams, find_field_boundary};
use crate::vision::goal_posts::{PostParams, goal_posts};
use crate::vision::line_transitions::{LineParams, LineScratch, line_points, supported};
use crate::vision::obstacle_transitions::{ObstacleParams, obstacle_points, on_obstacle};
use crate::vision::scanlines::{ScanArea, ScanlineParams, make_scanlines};
use crate::vision::yuv_image::YuvImage;
use serde::{Deserialize, Serialize};

/// Where the camera looked from, when it is known (on a robot it always is;
/// an image file from a stranger has none).
#[derive(Clone, Copy, Debug)]
pub struct CameraView<'a> {
    pub projector: &'a Projector,
    pub pose: &'a CameraPose,
}

/// One frame to process.
#[derive(Clone, Copy, Debug)]
pub struct VisionInput<'a> {
    pub image: &'a YuvImage,
    pub table: &'a ColourTable,
    pub camera: CameraId,
    pub view: Option<CameraView<'a>>,
    /// When the image was grabbed, agent time, s.
    pub capture_time: f64,
}

/// The ball as seen: its centre and radius in the image, px.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BallPixel {
    pub u: f64,
    pub v: f64,
    pub radius: f64,
}

/// One scanline as scanned: from `start` to `end`, px.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ScanSegment {
    pub start: Pixel,
    pub end: Pixel,
}

/// Everything one frame gave: the percepts and what led to them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VisionResult {
    /// The percepts, as the agent reads them.
    pub frame: VisionFrame,
    /// The ball's centre and radius (the frame's `ball` is its ground contact).
    pub ball: Option<BallPixel>,
    /// Points where green meets an obstacle, px.
    pub obstacle_pixels: Vec<Pixel>,
    /// The field's upper border across the image, left to right, px.
    pub field_boundary: Vec<Pixel>,
    /// Two points on the horizon from the camera pose, when it is known.
    pub horizon: Option<[Pixel; 2]>,
    /// The scanlines that were read.
    pub scanlines: Vec<ScanSegment>,
}

/// Every stage's parameters (`assets/vision/vision.toml`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VisionParams {
    pub field_boundary: FieldBoundaryParams,
    pub scanlines: ScanlineParams,
    pub lines: LineParams,
    pub obstacles: ObstacleParams,
    pub ball: BallParams,
    pub posts: PostParams,
    pub body_mask: BodyMaskParams,
}

impl VisionParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        p.validate().map_err(|m| invalid(source_name, m))?;
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../assets/vision/vision.toml"), "assets/vision/vision.toml")
            .expect("the built-in vision file is valid")
    }

    pub fn validate(&self) -> Result<(), String> {
        self.field_boundary.validate()?;
        self.scanlines.validate()?;
        self.lines.validate()?;
        self.obstacles.validate()?;
        self.ball.validate()?;
        self.posts.validate()?;
        self.body_mask.validate()
    }
}

impl Default for VisionParams {
    fn default() -> Self {
        Self::builtin()
    }
}

/// The width in px, at `pixel`, of something `width_m` wide lying on the
/// ground across the line of sight there (the widest it can look).
pub fn ground_width_px(view: &CameraView<'_>, pixel: Pixel, width_m: f64) -> Option<f64> {
    let p = view.projector.pixel_to_ground(pixel, view.pose).ok()?;
    let from = view.pose.position;
    let (sx, sy) = (p.x - from.x, p.y - from.y);
    let n = sx.hypot(sy);
    if n <= 0.0 {
        return None;
    }
    let q = Point2::new(p.x - sy / n * width_m, p.y + sx / n * width_m);
    let qp = view.projector.ground_to_pixel(q, view.pose).ok()?;
    Some((qp.u - pixel.u).hypot(qp.v - pixel.v))
}

/// The vision process with its parameters and scratch buffers.
#[derive(Clone, Debug, Default)]
pub struct Vision {
    pub params: VisionParams,
    lines: LineScratch,
    ball: BallScratch,
}

impl Vision {
    /// With the built-in parameters.
    pub fn new() -> Self {
        Self::with_params(VisionParams::builtin())
    }

    pub fn with_params(params: VisionParams) -> Self {
        Self { params, lines: LineScratch::default(), ball: BallScratch::default() }
    }

    /// Runs every stage on one frame.
    pub fn process(&mut self, input: VisionInput<'_>) -> VisionResult {
        let p = &self.params;
        let image = input.image;
        let (w, h) = (image.width(), image.height());
        let cls = Classifier::new(image, input.table);
        let mask = BodyMask::new(&p.body_mask, input.camera, w, h);
        let horizon = input.view.map(|v| v.projector.horizon(v.pose));
        let boundary = find_field_boundary(&cls, &mask, horizon.as_ref(), &p.field_boundary);
        let area = ScanArea::new(&boundary, &mask, w, &p.scanlines);
        let lines = make_scanlines(&area, h, &p.scanlines);
        let view = input.view;
        let width_at = |m: f64| move |px: Pixel| view.as_ref().and_then(|v| ground_width_px(v, px, m));
        let line_width = width_at(p.lines.line_width_m);
        let mut found = Vec::new();
        let mut tagged = Vec::new();
        let mut obstacles = Vec::new();
        for (i, line) in lines.iter().enumerate() {
            found.clear();
            line_points(&cls, line, &line_width, &p.lines, &mut self.lines, &mut found);
            tagged.extend(found.iter().map(|&px| (px, i as u32)));
            obstacle_points(&cls, line, &p.obstacles, &mut obstacles);
        }
        // Vertical scanlines come left to right: the runs are sorted by u.
        let reach = f64::from(p.scanlines.vertical_spacing_px) / 2.0;
        tagged.retain(|(px, _)| !on_obstacle(&obstacles, *px, reach));
        let line_pixels = supported(&tagged, p.lines.neighbour_radius_px, p.lines.min_neighbours);
        // A run around a line point of its own scanline is that line, no obstacle.
        let obstacle_pixels = obstacles
            .iter()
            .filter(|o| {
                !line_pixels.iter().any(|l| (l.u - o.foot.u).abs() < 0.5 && (o.top_v..=o.foot.v).contains(&l.v))
            })
            .map(|o| o.foot)
            .collect();
        // Algorithm 1 from a little above the field (a ball in the air) down.
        let first_row = area.top.iter().copied().min().unwrap_or(h);
        let first_row = (f64::from(first_row) - p.ball.above_boundary_px).max(0.0) as u32;
        let last_row = area.bottom.iter().copied().max().unwrap_or(h);
        let ball_radius = width_at(p.ball.ball_radius_m);
        let ball =
            ball_candidates(&cls, first_row, last_row, &ball_radius, &p.ball, &mut self.ball).first().map(|(_, b)| *b);
        let posts = goal_posts(&cls, &mask, &boundary, &width_at(p.posts.post_diameter_m), &p.posts);
        let scanlines = lines
            .iter()
            .map(|l| {
                let (a, b) = (l.pixel(0), l.pixel(l.len() - 1));
                let centre = |(u, v): (u32, u32)| Pixel::new(f64::from(u) + 0.5, f64::from(v) + 0.5);
                ScanSegment { start: centre(a), end: centre(b) }
            })
            .collect();
        VisionResult {
            frame: VisionFrame {
                camera: input.camera,
                capture_time: input.capture_time,
                line_pixels,
                ball: ball.map(|b| Pixel::new(b.u, b.v + b.radius)),
                posts,
            },
            ball,
            obstacle_pixels,
            field_boundary: boundary.points,
            horizon,
            scanlines,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::projection::CameraParams;
    use crate::vision::auto_colour_table::{AutoColourParams, auto_colour_table};

    const BALL: (f64, f64, f64) = (450.0, 400.0, 20.0);

    /// A hall above row 100, then a noisy green carpet with a shadow band
    /// (rows 180..240), a white line (rows 300..306) and an orange ball.
    fn scene() -> YuvImage {
        let (w, h) = (640u32, 480u32);
        let mut rgb = Vec::with_capacity((w * h * 3) as usize);
        let mut seed: u32 = 7;
        for v in 0..h {
            for u in 0..w {
                seed = seed.wrapping_mul(1_103_515_245).wrapping_add(12345);
                let noise = ((seed >> 16) % 17) as i32 - 8;
                let (du, dv) = (f64::from(u) + 0.5 - BALL.0, f64::from(v) + 0.5 - BALL.1);
                let px: [i32; 3] = if v < 100 {
                    [120, 110, 130]
                } else if du.hypot(dv) <= BALL.2 {
                    let shade = (-dv * 1.5) as i32;
                    [235 + shade / 2, 110 + shade, 20]
                } else if (300..306).contains(&v) {
                    [225, 230, 225]
                } else if (180..240).contains(&v) {
                    [15, 70, 25]
                } else {
                    [45, 150, 55]
                };
                rgb.extend(px.map(|c| (c + noise).clamp(0, 255) as u8));
            }
        }
        YuvImage::from_rgb(w, h, &rgb).unwrap()
    }

    fn check(result: &VisionResult) {
        let lines = &result.frame.line_pixels;
        assert!(lines.len() >= 60, "{} line points", lines.len());
        assert!(lines.iter().all(|p| (299.0..307.0).contains(&p.v)), "{lines:?}");
        let spread = lines.iter().map(|p| p.u).fold(f64::MAX, f64::min)..lines.iter().map(|p| p.u).fold(0.0, f64::max);
        assert!(spread.start < 40.0 && spread.end > 600.0, "the line is covered across the image: {spread:?}");
        let ball = result.ball.expect("the ball is seen");
        assert!((ball.u - BALL.0).abs() < 3.0 && (ball.v - BALL.1).abs() < 3.0 && (ball.radius - BALL.2).abs() < 3.0);
        assert_eq!(result.frame.ball, Some(Pixel::new(ball.u, ball.v + ball.radius)), "the ground contact");
        for u in [50.0, 320.0, 600.0] {
            let b = crate::vision::field_boundary::FieldBoundary {
                points: result.field_boundary.clone(),
                reach_px: 8.0,
                image_height: 480.0,
            };
            assert!((b.v_at(u) - 100.0).abs() <= 3.0, "boundary at {u}: {}", b.v_at(u));
        }
        assert!(!result.scanlines.is_empty());
        assert!(result.scanlines.iter().all(|s| s.start.v >= 100.0), "nothing scanned above the field");
    }

    #[test]
    fn a_scene_gives_its_line_ball_and_boundary_with_the_automatic_table() {
        let img = scene();
        let auto = auto_colour_table(&img, &AutoColourParams::builtin());
        let mut vision = Vision::default();
        let input =
            VisionInput { image: &img, table: &auto.table, camera: CameraId::Top, view: None, capture_time: 4.5 };
        let result = vision.process(input);
        assert_eq!((result.frame.capture_time, result.frame.camera), (4.5, CameraId::Top));
        assert!(result.horizon.is_none());
        check(&result);
        assert_eq!(vision.process(input), result, "the same frame, the same result");
    }

    #[test]
    fn with_the_camera_pose_the_horizon_and_expected_sizes_are_used() {
        let img = scene();
        let auto = auto_colour_table(&img, &AutoColourParams::builtin());
        let projector = Projector::new(&CameraParams::builtin().top);
        let pose = CameraPose { height: 0.5, position: Point2::new(0.0, 0.0), roll: 0.0, pitch: 0.35, yaw: 0.0 };
        let view = CameraView { projector: &projector, pose: &pose };
        let input =
            VisionInput { image: &img, table: &auto.table, camera: CameraId::Top, view: Some(view), capture_time: 0.0 };
        let result = Vision::new().process(input);
        let [a, b] = result.horizon.expect("the horizon is known");
        assert!((a.v - b.v).abs() < 1e-9 && a.v < 100.0, "level and above the field: {a:?}");
        check(&result);
        // A line is wider near the camera (the bottom of the image) than far away.
        let near = ground_width_px(&view, Pixel::new(320.0, 460.0), 0.05).unwrap();
        let far = ground_width_px(&view, Pixel::new(320.0, 120.0), 0.05).unwrap();
        assert!(near > 2.0 * far && far > 0.5, "near {near} px, far {far} px");
        assert!(ground_width_px(&view, Pixel::new(320.0, 10.0), 0.05).is_none(), "above the horizon");
    }

    /// The frame time by hand, in release:
    /// `cargo test --release -p touchline-agent --lib frame_time -- --ignored --nocapture`.
    #[test]
    #[ignore = "a timing, run by hand in release"]
    fn frame_time() {
        let img = scene();
        let auto = auto_colour_table(&img, &AutoColourParams::builtin());
        let mut vision = Vision::new();
        let input =
            VisionInput { image: &img, table: &auto.table, camera: CameraId::Top, view: None, capture_time: 0.0 };
        let mut times: Vec<f64> = (0..200)
            .map(|_| {
                let t = std::time::Instant::now();
                std::hint::black_box(vision.process(input));
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        times.sort_by(f64::total_cmp);
        println!("640 × 480 frame: best {:.3} ms, median {:.3} ms", times[0], times[100]);
        if !cfg!(debug_assertions) {
            assert!(times[100] < 2.0, "median {:.3} ms", times[100]);
        }
    }

    #[test]
    fn bad_parameters_are_named() {
        let text = include_str!("../../../assets/vision/vision.toml").replace("row_step = 2", "row_step = 0");
        assert!(VisionParams::from_toml(&text, "v.toml").unwrap_err().to_string().contains("row_step"));
    }
}
