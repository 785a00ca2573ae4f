//! The parameters of the rendered NAO camera images (issue 23,
//! `assets/sim/camera_image.toml`): the scene's colours, the carpet's
//! texture, the hall, the look of ball, goals and robots, the lighting and
//! its change over time, shadows, optics (vignetting, distortion, exposure
//! for motion blur), sensor noise and the output's size. See
//! [`super::camera_image`] for what each does.

use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};

/// sRGB colours of the scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColourParams {
    pub grass: [u8; 3],
    pub line: [u8; 3],
    pub floor: [u8; 3],
    pub wall: [u8; 3],
    pub ceiling: [u8; 3],
    pub ball: [u8; 3],
    pub goal: [u8; 3],
    pub net: [u8; 3],
    pub robot_light: [u8; 3],
    pub robot_dark: [u8; 3],
    pub team_cyan: [u8; 3],
    pub team_magenta: [u8; 3],
    pub boards: Vec<[u8; 3]>,
    pub people: Vec<[u8; 3]>,
}

/// The carpet's texture and the line raster, m.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarpetParams {
    pub fine_cell: f64,
    pub fine_amplitude: f64,
    pub fine_fade_distance: f64,
    pub coarse_cell: f64,
    pub mottle_size: f64,
    pub mottle_amplitude: f64,
    pub stripe_width: f64,
    pub stripe_amplitude: f64,
    pub line_cell: f64,
    pub line_search: f64,
    pub seed: u64,
}

/// The hall around the carpet, m.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HallParams {
    pub floor_margin: f64,
    pub wall_height: f64,
    pub wall_cell: f64,
    pub board_height: f64,
    pub board_length: f64,
    pub people: usize,
    pub person_height: [f64; 2],
    pub person_width: [f64; 2],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallLook {
    pub top_brightness: f64,
    pub bottom_brightness: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalLook {
    pub post_diameter: f64,
    pub net_depth_pole: f64,
    pub net_opacity: f64,
}

/// A NAO-like robot's shape, m (heights from the ground).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotShape {
    pub height: f64,
    pub leg_radius: f64,
    pub leg_spacing: f64,
    pub leg_height: f64,
    pub pelvis_height: f64,
    pub torso_depth: f64,
    pub torso_width: f64,
    pub jersey: [f64; 2],
    pub arm_width: f64,
    pub head_radius: f64,
    pub eye_band: [f64; 2],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightingParams {
    pub direction: [f64; 3],
    pub ambient: f64,
    pub diffuse: f64,
    pub field_amplitude: f64,
    pub field_size: f64,
    pub cloud_amplitude: f64,
    pub cloud_size: f64,
    /// m/s.
    pub cloud_velocity: [f64; 2],
    pub gain: f64,
    pub time_amplitude: f64,
    /// s.
    pub time_periods: [f64; 2],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShadowParams {
    pub robot_radius: f64,
    /// The height whose shadow centres a robot's patch, m.
    pub robot_offset_height: f64,
    pub robot_darkness: f64,
    pub ball_radius_factor: f64,
    pub ball_darkness: f64,
    pub band_normal: [f64; 2],
    pub band_offset: f64,
    pub band_width: f64,
    pub band_brightness: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpticsParams {
    pub vignetting: f64,
    pub k1: f64,
    /// s.
    pub exposure_time: f64,
    /// px.
    pub max_blur: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseParams {
    pub y_sigma: f64,
    pub chroma_sigma: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputParams {
    /// Render the bottom camera at 320 × 240 through [`half_size_projector`].
    pub bottom_half_size: bool,
    /// Threads that share the floor pass's rows (1: the caller's only).
    pub threads: usize,
    /// JPEG quality of the images a robot sends the station (1–100).
    pub jpeg_quality: u8,
}

/// `assets/sim/camera_image.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraImageParams {
    pub colours: ColourParams,
    pub carpet: CarpetParams,
    pub hall: HallParams,
    pub ball: BallLook,
    pub goal: GoalLook,
    pub robot: RobotShape,
    pub lighting: LightingParams,
    pub shadows: ShadowParams,
    pub optics: OpticsParams,
    pub noise: NoiseParams,
    pub output: OutputParams,
}

const SOURCE: &str = "assets/sim/camera_image.toml";

impl CameraImageParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        p.validate().map_err(|m| invalid(source_name, m))?;
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../../assets/sim/camera_image.toml"), SOURCE)
            .expect("the built-in camera image parameters are valid")
    }

    /// The checks of [`CameraImageParams::from_toml`].
    pub fn validate(&self) -> Result<(), String> {
        let c = &self.carpet;
        let h = &self.hall;
        let positive = [
            ("carpet.fine_cell", c.fine_cell),
            ("carpet.coarse_cell", c.coarse_cell),
            ("carpet.mottle_size", c.mottle_size),
            ("carpet.line_cell", c.line_cell),
            ("carpet.line_search", c.line_search),
            ("hall.wall_height", h.wall_height),
            ("hall.wall_cell", h.wall_cell),
            ("lighting.field_size", self.lighting.field_size),
            ("lighting.cloud_size", self.lighting.cloud_size),
            ("lighting.gain", self.lighting.gain),
            ("goal.post_diameter", self.goal.post_diameter),
            ("robot.height", self.robot.height),
            ("robot.head_radius", self.robot.head_radius),
            ("shadows.robot_radius", self.shadows.robot_radius),
            ("shadows.ball_radius_factor", self.shadows.ball_radius_factor),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be positive, got {v}"));
            }
        }
        let non_negative = [
            ("carpet.fine_amplitude", c.fine_amplitude),
            ("carpet.fine_fade_distance", c.fine_fade_distance),
            ("carpet.mottle_amplitude", c.mottle_amplitude),
            ("carpet.stripe_width", c.stripe_width),
            ("carpet.stripe_amplitude", c.stripe_amplitude),
            ("hall.floor_margin", h.floor_margin),
            ("hall.board_height", h.board_height),
            ("hall.board_length", h.board_length),
            ("lighting.ambient", self.lighting.ambient),
            ("lighting.diffuse", self.lighting.diffuse),
            ("lighting.field_amplitude", self.lighting.field_amplitude),
            ("lighting.cloud_amplitude", self.lighting.cloud_amplitude),
            ("lighting.time_amplitude", self.lighting.time_amplitude),
            ("ball.top_brightness", self.ball.top_brightness),
            ("ball.bottom_brightness", self.ball.bottom_brightness),
            ("goal.net_depth_pole", self.goal.net_depth_pole),
            ("shadows.band_width", self.shadows.band_width),
            ("shadows.robot_offset_height", self.shadows.robot_offset_height),
            ("shadows.band_brightness", self.shadows.band_brightness),
            ("optics.vignetting", self.optics.vignetting),
            ("optics.exposure_time", self.optics.exposure_time),
            ("optics.max_blur", self.optics.max_blur),
            ("noise.y_sigma", self.noise.y_sigma),
            ("noise.chroma_sigma", self.noise.chroma_sigma),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} must be zero or positive, got {v}"));
            }
        }
        let unit = [
            ("goal.net_opacity", self.goal.net_opacity),
            ("shadows.robot_darkness", self.shadows.robot_darkness),
            ("shadows.ball_darkness", self.shadows.ball_darkness),
            ("optics.vignetting", self.optics.vignetting),
            ("carpet.fine_amplitude", c.fine_amplitude),
        ];
        for (name, v) in unit {
            if !(0.0..=1.0).contains(&v) {
                return Err(format!("{name} must lie in [0, 1], got {v}"));
            }
        }
        if c.line_cell > 0.02 {
            return Err("carpet.line_cell must be at most 0.02 m to keep the lines' edges".into());
        }
        let d = self.lighting.direction;
        if !(d.iter().all(|v| v.is_finite()) && d[2] > 0.0) {
            return Err("lighting.direction must point up (z > 0)".into());
        }
        if self.lighting.time_periods.iter().any(|p| !(p.is_finite() && *p > 0.0)) {
            return Err("lighting.time_periods must be positive".into());
        }
        let n = self.shadows.band_normal;
        let unit_error = (n[0].hypot(n[1]) - 1.0).abs();
        if unit_error.is_nan() || unit_error >= 1e-6 {
            return Err("shadows.band_normal must be a unit vector".into());
        }
        if !(1..=100).contains(&self.output.jpeg_quality) {
            return Err("output.jpeg_quality must be 1 to 100".into());
        }
        if self.output.threads == 0 || self.output.threads > 16 {
            return Err("output.threads must be 1 to 16".into());
        }
        if !self.optics.k1.is_finite() {
            return Err("optics.k1 must be finite".into());
        }
        let r = &self.robot;
        if r.leg_height + r.pelvis_height + 2.0 * r.head_radius >= r.height {
            return Err("robot: legs, pelvis and head must fit in its height".into());
        }
        if h.person_height[0] > h.person_height[1] || h.person_width[0] > h.person_width[1] {
            return Err("hall.person_height and person_width are [min, max]".into());
        }
        Ok(())
    }
}
