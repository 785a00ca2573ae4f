//! The automatic calibration scenario of issue 6 (`touchline calibrate
//! --sim --seed K --json`): a simulated robot with hidden camera offsets of
//! up to 3° looks at a chessboard on the ground from several head poses (the
//! thesis' manual setup, Fig. 5.8), its corners are detected with pixel
//! noise, and [`touchline_agent::humanoid::camera_calibration`] fits each camera's calibration
//! from the uncalibrated defaults. The figure compares truth and estimate.

use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::frames::Point2;
use touchline_agent::humanoid::body_model::{BodyModel, CameraId};
use touchline_agent::humanoid::camera_calibration::{
    AutoCalibrationParams, CalibrationError, CalibrationView, Correspondence, calibrate_camera,
};
use touchline_agent::humanoid::camera_pose::{CameraPoseInput, ImuAngles, extract_camera_pose};
use touchline_agent::humanoid::kinematics::{JointAngles, forward_kinematics};
use touchline_agent::humanoid::projection::{CameraCalibration, CameraConfig, CameraParams, Pixel, Projector};
use touchline_agent::math::rng::SimRng;

/// `assets/sim/camera_calibration.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationScenario {
    pub max_offset: f64,
    pub max_focal_length_error: f64,
    pub pixel_noise: f64,
    pub board: Chessboard,
    pub head_poses: HeadPoses,
}

/// Corners of a chessboard lying on the ground ahead of the robot, m.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Chessboard {
    pub first_row: f64,
    pub square: f64,
    pub rows: u32,
    pub columns: u32,
}

impl Chessboard {
    pub fn corners(&self) -> Vec<Point2<touchline_agent::frames::Robot>> {
        let half = f64::from(self.columns.saturating_sub(1)) / 2.0;
        (0..self.rows)
            .flat_map(|i| {
                (0..self.columns).map(move |j| {
                    Point2::new(self.first_row + self.square * f64::from(i), self.square * (f64::from(j) - half))
                })
            })
            .collect()
    }
}

/// [HeadYaw, HeadPitch] per view, rad.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadPoses {
    pub top: Vec<[f64; 2]>,
    pub bottom: Vec<[f64; 2]>,
}

impl CalibrationScenario {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let s: Self = parse_toml(text, source_name)?;
        let ok = |v: f64| v.is_finite() && v >= 0.0;
        if !(ok(s.max_offset) && ok(s.max_focal_length_error) && ok(s.pixel_noise)) {
            return Err(invalid(source_name, "max_offset, max_focal_length_error and pixel_noise must be >= 0"));
        }
        if s.max_focal_length_error >= 1.0 {
            return Err(invalid(source_name, "max_focal_length_error must be below 1"));
        }
        let b = &s.board;
        if !(b.first_row.is_finite() && b.square.is_finite() && b.square > 0.0 && b.rows > 0 && b.columns > 0) {
            return Err(invalid(source_name, "board: square must be positive, rows and columns at least 1"));
        }
        if s.head_poses.top.is_empty() || s.head_poses.bottom.is_empty() {
            return Err(invalid(source_name, "head_poses: each camera needs at least one"));
        }
        if s.head_poses.top.iter().chain(&s.head_poses.bottom).flatten().any(|v| !v.is_finite()) {
            return Err(invalid(source_name, "head_poses must be finite"));
        }
        Ok(s)
    }

    pub fn builtin() -> Self {
        Self::from_toml(
            include_str!("../../../../assets/sim/camera_calibration.toml"),
            "assets/sim/camera_calibration.toml",
        )
        .expect("the built-in calibration scenario is valid")
    }

    fn head_poses(&self, camera: CameraId) -> &[[f64; 2]] {
        match camera {
            CameraId::Top => &self.head_poses.top,
            CameraId::Bottom => &self.head_poses.bottom,
        }
    }
}

/// One camera's outcome. Offsets are [roll, pitch, yaw], degrees for people.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CameraCalibrationFigure {
    pub camera: CameraId,
    pub true_offsets_deg: [f64; 3],
    pub estimated_offsets_deg: [f64; 3],
    pub true_focal_length_error: f64,
    pub estimated_focal_length_error: f64,
    pub max_abs_error_deg: f64,
    pub initial_reprojection_px_rms: f64,
    pub reprojection_px_rms: f64,
    pub points: usize,
    pub iterations: usize,
}

/// The figure for one seed, printable as JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CalibrationFigure {
    pub seed: u64,
    pub cameras: Vec<CameraCalibrationFigure>,
    /// Over both cameras' angles.
    pub max_abs_error_deg: f64,
    /// Over both cameras' points.
    pub reprojection_px_rms: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationScenarioError {
    #[error("{camera:?} camera: the true pose cannot be extracted: {message}")]
    Truth { camera: CameraId, message: String },
    #[error("{camera:?} camera: {source}")]
    Fit { camera: CameraId, source: CalibrationError },
}

fn degrees(c: &CameraCalibration) -> [f64; 3] {
    [c.roll.to_degrees(), c.pitch.to_degrees(), c.yaw.to_degrees()]
}

/// The hidden calibration of each camera of the robot drawn by `seed`.
pub fn hidden_calibration(scenario: &CalibrationScenario, seed: u64) -> [CameraCalibration; 2] {
    let mut rng = SimRng::seeded(seed);
    let mut draw = || {
        let a = scenario.max_offset;
        let f = scenario.max_focal_length_error;
        CameraCalibration {
            roll: rng.range(-a, a),
            pitch: rng.range(-a, a),
            yaw: rng.range(-a, a),
            focal_length_error: rng.range(-f, f),
        }
    };
    [draw(), draw()]
}

/// The chessboard views of `camera` with its true calibration and noisy corners.
pub fn chessboard_views(
    scenario: &CalibrationScenario,
    model: &BodyModel,
    camera: CameraId,
    truth: &CameraConfig,
    rng: &mut SimRng,
) -> Result<Vec<CalibrationView>, CalibrationScenarioError> {
    let projector = Projector::new(truth);
    let corners = scenario.board.corners();
    let mut views = Vec::new();
    for &[yaw, pitch] in scenario.head_poses(camera) {
        let truth_error = |message: String| CalibrationScenarioError::Truth { camera, message };
        let joints = JointAngles::from_named(model, &[("HeadYaw", yaw), ("HeadPitch", pitch)])
            .map_err(|e| truth_error(e.to_string()))?;
        let body = forward_kinematics(model, &joints).map_err(|e| truth_error(e.to_string()))?;
        let imu = ImuAngles::default();
        let input = CameraPoseInput { model, body: &body, camera, calibration: &truth.calibration, imu };
        let pose = extract_camera_pose(input).map_err(|e| truth_error(e.to_string()))?;
        let mut points = Vec::new();
        for &ground in &corners {
            let Ok(exact) = projector.ground_to_pixel(ground, &pose) else { continue };
            let pixel =
                Pixel::new(exact.u + rng.gaussian(scenario.pixel_noise), exact.v + rng.gaussian(scenario.pixel_noise));
            if projector.contains(pixel) {
                points.push(Correspondence { pixel, ground });
            }
        }
        views.push(CalibrationView { joints, imu, points });
    }
    Ok(views)
}

/// Runs the scenario for `seed`: hidden offsets, detection, fit, comparison.
pub fn calibration_figure(
    scenario: &CalibrationScenario,
    model: &BodyModel,
    nominal: &CameraParams,
    params: &AutoCalibrationParams,
    seed: u64,
) -> Result<CalibrationFigure, CalibrationScenarioError> {
    let hidden = hidden_calibration(scenario, seed);
    let mut rng = SimRng::seeded(seed).fork(1);
    let mut cameras = Vec::new();
    let (mut squared, mut points) = (0.0, 0);
    for (camera, hidden) in CameraId::ALL.into_iter().zip(hidden) {
        let start = nominal.camera(camera);
        let truth = CameraConfig { calibration: hidden, ..start.clone() };
        let views = chessboard_views(scenario, model, camera, &truth, &mut rng)?;
        let fit = calibrate_camera(model, camera, start, &views, params)
            .map_err(|source| CalibrationScenarioError::Fit { camera, source })?;
        let t = degrees(&hidden);
        let e = degrees(&fit.calibration);
        let max_abs_error_deg = t.iter().zip(&e).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        squared += fit.reprojection_px_rms.powi(2) * fit.points as f64;
        points += fit.points;
        cameras.push(CameraCalibrationFigure {
            camera,
            true_offsets_deg: t,
            estimated_offsets_deg: e,
            true_focal_length_error: hidden.focal_length_error,
            estimated_focal_length_error: fit.calibration.focal_length_error,
            max_abs_error_deg,
            initial_reprojection_px_rms: fit.initial_reprojection_px_rms,
            reprojection_px_rms: fit.reprojection_px_rms,
            points: fit.points,
            iterations: fit.iterations,
        });
    }
    Ok(CalibrationFigure {
        seed,
        max_abs_error_deg: cameras.iter().map(|c| c.max_abs_error_deg).fold(0.0, f64::max),
        reprojection_px_rms: (squared / points.max(1) as f64).sqrt(),
        cameras,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(seed: u64) -> CalibrationFigure {
        calibration_figure(
            &CalibrationScenario::builtin(),
            &BodyModel::builtin_nao(),
            &CameraParams::builtin(),
            &AutoCalibrationParams::builtin(),
            seed,
        )
        .unwrap()
    }

    #[test]
    fn ten_seeds_calibrate_within_0_2_degrees() {
        for seed in 0..10 {
            let f = run(seed);
            assert!(f.max_abs_error_deg <= 0.2, "seed {seed}: {f:?}");
            for c in &f.cameras {
                assert!(c.true_offsets_deg.iter().all(|d| d.abs() <= 3.0), "{c:?}");
                assert!(c.points > 100, "{c:?}");
                // Noise of 0.3 px per coordinate is about 0.42 px per point.
                assert!(c.reprojection_px_rms < 0.6 && c.initial_reprojection_px_rms > 5.0, "{c:?}");
            }
        }
    }

    #[test]
    fn seeds_draw_different_hidden_offsets_reproducibly() {
        let s = CalibrationScenario::builtin();
        assert_eq!(hidden_calibration(&s, 3), hidden_calibration(&s, 3));
        assert_ne!(hidden_calibration(&s, 3), hidden_calibration(&s, 4));
        assert_eq!(run(5), run(5));
    }

    #[test]
    fn bad_scenarios_are_rejected() {
        let text = include_str!("../../../../assets/sim/camera_calibration.toml");
        let e = CalibrationScenario::from_toml(&text.replace("square = 0.036", "square = 0.0"), "c.toml").unwrap_err();
        assert!(e.message.contains("square"), "{e}");
        let e = CalibrationScenario::from_toml(&text.replace("top = [[", "top = []\nx = [["), "c.toml").unwrap_err();
        assert!(e.to_string().starts_with("c.toml:"), "{e}");
    }
}
