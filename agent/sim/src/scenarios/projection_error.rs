//! The projection error figure of issue 6: how far from the truth a ground
//! point lands when a detected pixel is projected (eq. 5.1–5.8 through the
//! camera pose of §5.2.2.1), at set distances, with the true calibration,
//! with hidden offsets of up to 3° left uncorrected, and after the automatic
//! calibration of [`crate::scenarios::camera_calibration_scenario`] (the thesis' Fig.
//! 5.15 shows what the uncorrected case does to the centre circle).

use crate::matches::statistics::{median, quantile};
use crate::scenarios::camera_calibration_scenario::{
    CalibrationScenario, CalibrationScenarioError, hidden_calibration,
};
use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::frames::Point2;
use touchline_agent::humanoid::body_model::{BodyModel, CameraId};
use touchline_agent::humanoid::camera_calibration::{AutoCalibrationParams, calibrate_camera};
use touchline_agent::humanoid::camera_pose::{CameraPoseInput, ImuAngles, extract_camera_pose};
use touchline_agent::humanoid::kinematics::{JointAngles, forward_kinematics};
use touchline_agent::humanoid::projection::{CameraCalibration, CameraConfig, CameraParams, Pixel, Projector};
use touchline_agent::math::rng::SimRng;

/// `assets/sim/projection_error.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProjectionErrorScenario {
    pub pixel_noise: f64,
    pub distances: Vec<f64>,
    pub bearing_step: f64,
    pub max_bearing: f64,
    pub head_poses: Vec<[f64; 2]>,
    pub repeats: u32,
}

impl ProjectionErrorScenario {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let s: Self = parse_toml(text, source_name)?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !(s.pixel_noise.is_finite() && s.pixel_noise >= 0.0) {
            return Err(invalid(source_name, "pixel_noise must be >= 0"));
        }
        if s.distances.is_empty() || !s.distances.iter().all(|&d| positive(d)) {
            return Err(invalid(source_name, "distances must be positive, at least one"));
        }
        if !(positive(s.bearing_step) && s.max_bearing.is_finite() && s.max_bearing >= 0.0) {
            return Err(invalid(source_name, "bearing_step must be positive and max_bearing >= 0"));
        }
        if s.head_poses.is_empty() || s.head_poses.iter().flatten().any(|v| !v.is_finite()) {
            return Err(invalid(source_name, "head_poses must be finite, at least one"));
        }
        if s.repeats == 0 {
            return Err(invalid(source_name, "repeats must be at least 1"));
        }
        Ok(s)
    }

    pub fn builtin() -> Self {
        Self::from_toml(
            include_str!("../../../../assets/sim/projection_error.toml"),
            "assets/sim/projection_error.toml",
        )
        .expect("the built-in projection error scenario is valid")
    }
}

/// Ground error at one distance, m.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DistanceError {
    pub distance_m: f64,
    pub points: usize,
    pub median_m: f64,
    pub p95_m: f64,
}

/// The figure for one seed, printable as JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProjectionErrorFigure {
    pub seed: u64,
    pub pixel_noise_px: f64,
    pub hidden_offsets_deg: [f64; 3],
    pub true_calibration: Vec<DistanceError>,
    pub uncorrected: Vec<DistanceError>,
    pub auto_calibrated: Vec<DistanceError>,
}

fn errors_by_distance(
    scenario: &ProjectionErrorScenario,
    model: &BodyModel,
    truth: &CameraConfig,
    belief: &CameraConfig,
    rng: &mut SimRng,
) -> Result<Vec<DistanceError>, CalibrationScenarioError> {
    let camera = CameraId::Top;
    let (seen_by, projected_by) = (Projector::new(truth), Projector::new(belief));
    let truth_error = |message: String| CalibrationScenarioError::Truth { camera, message };
    let mut by_distance: Vec<Vec<f64>> = vec![Vec::new(); scenario.distances.len()];
    for &[yaw, pitch] in &scenario.head_poses {
        let joints = JointAngles::from_named(model, &[("HeadYaw", yaw), ("HeadPitch", pitch)])
            .map_err(|e| truth_error(e.to_string()))?;
        let body = forward_kinematics(model, &joints).map_err(|e| truth_error(e.to_string()))?;
        let imu = ImuAngles::default();
        let pose = |calibration: &CameraCalibration| {
            extract_camera_pose(CameraPoseInput { model, body: &body, camera, calibration, imu })
                .map_err(|e| truth_error(e.to_string()))
        };
        let (true_pose, believed_pose) = (pose(&truth.calibration)?, pose(&belief.calibration)?);
        let steps = (scenario.max_bearing / scenario.bearing_step).floor() as i32;
        for (k, &d) in scenario.distances.iter().enumerate() {
            for b in -steps..=steps {
                let bearing = yaw + f64::from(b) * scenario.bearing_step;
                let ground = Point2::new(d * bearing.cos(), d * bearing.sin());
                let Ok(exact) = seen_by.ground_to_pixel(ground, &true_pose) else { continue };
                if !seen_by.contains(exact) {
                    continue;
                }
                for _ in 0..scenario.repeats {
                    let px = Pixel::new(
                        exact.u + rng.gaussian(scenario.pixel_noise),
                        exact.v + rng.gaussian(scenario.pixel_noise),
                    );
                    // A pixel the belief puts above the horizon is lost: count it at the distance itself.
                    let err = projected_by.pixel_to_ground(px, &believed_pose).map_or(d, |p| p.distance(ground));
                    by_distance[k].push(err);
                }
            }
        }
    }
    Ok(scenario
        .distances
        .iter()
        .zip(by_distance)
        .map(|(&d, e)| DistanceError {
            distance_m: d,
            points: e.len(),
            median_m: median(&e).unwrap_or(f64::NAN),
            p95_m: quantile(&e, 0.95).unwrap_or(f64::NAN),
        })
        .collect())
}

/// Runs the figure for `seed`: the same hidden offsets as the calibration scenario's robot.
pub fn projection_error_figure(
    scenario: &ProjectionErrorScenario,
    calibration: &CalibrationScenario,
    model: &BodyModel,
    nominal: &CameraParams,
    params: &AutoCalibrationParams,
    seed: u64,
) -> Result<ProjectionErrorFigure, CalibrationScenarioError> {
    let camera = CameraId::Top;
    let hidden = hidden_calibration(calibration, seed)[0];
    let start = nominal.camera(camera);
    let truth = CameraConfig { calibration: hidden, ..start.clone() };
    let mut rng = SimRng::seeded(seed).fork(2);
    let views =
        crate::scenarios::camera_calibration_scenario::chessboard_views(calibration, model, camera, &truth, &mut rng)?;
    let fit = calibrate_camera(model, camera, start, &views, params)
        .map_err(|source| CalibrationScenarioError::Fit { camera, source })?;
    let fitted = CameraConfig { calibration: fit.calibration, ..start.clone() };
    Ok(ProjectionErrorFigure {
        seed,
        pixel_noise_px: scenario.pixel_noise,
        hidden_offsets_deg: [hidden.roll, hidden.pitch, hidden.yaw].map(f64::to_degrees),
        true_calibration: errors_by_distance(scenario, model, &truth, &truth, &mut rng)?,
        uncorrected: errors_by_distance(scenario, model, &truth, start, &mut rng)?,
        auto_calibrated: errors_by_distance(scenario, model, &truth, &fitted, &mut rng)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(seed: u64) -> ProjectionErrorFigure {
        projection_error_figure(
            &ProjectionErrorScenario::builtin(),
            &CalibrationScenario::builtin(),
            &BodyModel::builtin_nao(),
            &CameraParams::builtin(),
            &AutoCalibrationParams::builtin(),
            seed,
        )
        .unwrap()
    }

    #[test]
    fn calibration_brings_the_error_to_that_of_the_true_calibration() {
        let f = run(1);
        for rows in [&f.true_calibration, &f.uncorrected, &f.auto_calibrated] {
            assert!(rows.iter().all(|r| r.points > 50), "{f:?}");
        }
        let (t, u, a) = (&f.true_calibration, &f.uncorrected, &f.auto_calibrated);
        // Issue 6's targets with the true calibration: ≤ 1 cm at 1 m, ≤ 3 cm at 3 m.
        assert!(t[0].median_m <= 0.01 && t[1].median_m <= 0.03, "{f:?}");
        for k in 0..2 {
            assert!(u[k].median_m > 3.0 * t[k].median_m, "uncorrected offsets must show: {f:?}");
            assert!(a[k].median_m < 1.2 * t[k].median_m + 1e-3, "{f:?}");
        }
        // Errors grow with distance.
        assert!(t[1].median_m > t[0].median_m, "{f:?}");
    }

    #[test]
    fn bad_scenarios_are_rejected() {
        let text = include_str!("../../../../assets/sim/projection_error.toml");
        let e = ProjectionErrorScenario::from_toml(&text.replace("repeats = 5", "repeats = 0"), "p.toml").unwrap_err();
        assert!(e.message.contains("repeats"), "{e}");
        let e = ProjectionErrorScenario::from_toml(&text.replace("[1.0, 3.0]", "[]"), "p.toml").unwrap_err();
        assert!(e.message.contains("distances"), "{e}");
    }
}
