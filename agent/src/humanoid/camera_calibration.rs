//! Automatic camera calibration (issue 6, beyond the thesis): the thesis
//! finds each camera's roll, pitch and yaw on the head by hand, moving them
//! until a projected ground grid lies on a chessboard (§5.2.1.2, Fig. 5.8).
//! Here Levenberg–Marquardt finds them, and optionally the focal length
//! error, by minimising the reprojection error: the distance in the image
//! between where the known ground points should appear through the camera
//! pose (§5.2.2.1) and the projection model (eq. 5.1–5.8, solved for the
//! pixel) and where they were detected, over several head poses.
//!
//! The Jacobian is by central differences; parameters are few (3 or 4) and
//! the model is smooth, so that is accurate and simple.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::{Point2, Robot};
use crate::humanoid::body_model::{BodyModel, CameraId};
use crate::humanoid::camera_pose::{CameraPoseInput, ImuAngles, extract_camera_pose};
use crate::humanoid::kinematics::{BodyPose, JointAngles, KinematicsError, forward_kinematics};
use crate::humanoid::projection::{CameraCalibration, CameraConfig, Pixel, Projector};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// `assets/robot/auto_calibration.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutoCalibrationParams {
    /// Also fit the focal length error, not only the three angles.
    pub fit_focal_length: bool,
    pub max_iterations: usize,
    /// Stop when a step changes every parameter by less than this (rad, or
    /// relative focal length).
    pub step_tolerance: f64,
    /// Levenberg–Marquardt damping at the start; ×10 on a rejected step, ÷10 on an accepted one.
    pub initial_damping: f64,
    /// Central-difference step of the Jacobian.
    pub difference_step: f64,
    /// Residual of a point the model cannot project (behind the camera), px.
    pub unprojectable_residual: f64,
}

impl AutoCalibrationParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        p.validate().map_err(|m| invalid(source_name, m))?;
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(
            include_str!("../../../assets/robot/auto_calibration.toml"),
            "assets/robot/auto_calibration.toml",
        )
        .expect("the built-in auto calibration file is valid")
    }

    pub fn validate(&self) -> Result<(), String> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if self.max_iterations == 0 {
            return Err("max_iterations must be at least 1".into());
        }
        for (name, v) in [
            ("step_tolerance", self.step_tolerance),
            ("initial_damping", self.initial_damping),
            ("difference_step", self.difference_step),
            ("unprojectable_residual", self.unprojectable_residual),
        ] {
            if !positive(v) {
                return Err(format!("{name} must be positive"));
            }
        }
        Ok(())
    }
}

/// A detected point and the ground point it is known to be, m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Correspondence {
    pub pixel: Pixel,
    pub ground: Point2<Robot>,
}

/// One head pose and what the camera saw in it.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibrationView {
    pub joints: JointAngles,
    pub imu: ImuAngles,
    pub points: Vec<Correspondence>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CalibrationResult {
    /// The fitted calibration (the focal length error kept from the start
    /// unless it was fitted).
    pub calibration: CameraCalibration,
    pub iterations: usize,
    pub points: usize,
    pub initial_reprojection_px_rms: f64,
    pub reprojection_px_rms: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrationError {
    #[error("calibration parameters: {0}")]
    Params(String),
    #[error("{points} point(s) for {unknowns} unknowns: at least as many residuals as unknowns are needed")]
    TooFewPoints { points: usize, unknowns: usize },
    #[error("view {view}: {source}")]
    Kinematics { view: usize, source: KinematicsError },
    #[error("view {view}: the camera pose cannot be extracted: {message}")]
    CameraPose { view: usize, message: String },
    #[error("the fit diverged (non-finite parameters)")]
    Diverged,
}

struct Problem<'a> {
    model: &'a BodyModel,
    camera: CameraId,
    config: &'a CameraConfig,
    bodies: Vec<BodyPose>,
    views: &'a [CalibrationView],
    fit_focal: bool,
    unprojectable: f64,
}

impl Problem<'_> {
    fn calibration(&self, x: &DVector<f64>) -> CameraCalibration {
        CameraCalibration {
            roll: x[0],
            pitch: x[1],
            yaw: x[2],
            focal_length_error: if self.fit_focal { x[3] } else { self.config.calibration.focal_length_error },
        }
    }

    fn residuals(&self, x: &DVector<f64>) -> Result<DVector<f64>, CalibrationError> {
        let calibration = self.calibration(x);
        let projector = Projector::new(&CameraConfig { intrinsics: self.config.intrinsics.clone(), calibration });
        let mut r = Vec::new();
        for (i, (view, body)) in self.views.iter().zip(&self.bodies).enumerate() {
            let input = CameraPoseInput {
                model: self.model,
                body,
                camera: self.camera,
                calibration: &calibration,
                imu: view.imu,
            };
            let pose = extract_camera_pose(input)
                .map_err(|e| CalibrationError::CameraPose { view: i, message: e.to_string() })?;
            for c in &view.points {
                match projector.ground_to_pixel(c.ground, &pose) {
                    Ok(p) => r.extend([p.u - c.pixel.u, p.v - c.pixel.v]),
                    Err(_) => r.extend([self.unprojectable, self.unprojectable]),
                }
            }
        }
        Ok(DVector::from_vec(r))
    }
}

fn rms(r: &DVector<f64>) -> f64 {
    // Per point: a point's error is the length of its two components.
    (r.norm_squared() / (r.len() / 2).max(1) as f64).sqrt()
}

/// Fits the calibration of `camera`, starting from `config.calibration`.
pub fn calibrate_camera(
    model: &BodyModel,
    camera: CameraId,
    config: &CameraConfig,
    views: &[CalibrationView],
    params: &AutoCalibrationParams,
) -> Result<CalibrationResult, CalibrationError> {
    params.validate().map_err(CalibrationError::Params)?;
    let unknowns = if params.fit_focal_length { 4 } else { 3 };
    let points: usize = views.iter().map(|v| v.points.len()).sum();
    if 2 * points < unknowns {
        return Err(CalibrationError::TooFewPoints { points, unknowns });
    }
    let bodies = views
        .iter()
        .enumerate()
        .map(|(i, v)| {
            forward_kinematics(model, &v.joints).map_err(|source| CalibrationError::Kinematics { view: i, source })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let problem = Problem {
        model,
        camera,
        config,
        bodies,
        views,
        fit_focal: params.fit_focal_length,
        unprojectable: params.unprojectable_residual,
    };
    let c = &config.calibration;
    let mut x = DVector::from_vec(vec![c.roll, c.pitch, c.yaw, c.focal_length_error][..unknowns].to_vec());
    let mut r = problem.residuals(&x)?;
    let initial = rms(&r);
    let mut cost = r.norm_squared();
    let mut damping = params.initial_damping;
    let mut iterations = 0;
    while iterations < params.max_iterations {
        iterations += 1;
        let mut jacobian = DMatrix::zeros(r.len(), unknowns);
        for k in 0..unknowns {
            let mut plus = x.clone();
            plus[k] += params.difference_step;
            let mut minus = x.clone();
            minus[k] -= params.difference_step;
            let column = (problem.residuals(&plus)? - problem.residuals(&minus)?) / (2.0 * params.difference_step);
            jacobian.set_column(k, &column);
        }
        let jtj = jacobian.transpose() * &jacobian;
        let jtr = jacobian.transpose() * &r;
        let mut accepted = false;
        let mut step_small = false;
        // Raise the damping until a step lowers the cost (or the step vanishes).
        for _ in 0..params.max_iterations {
            let mut a = jtj.clone();
            for k in 0..unknowns {
                a[(k, k)] += damping * jtj[(k, k)].max(f64::EPSILON);
            }
            let Some(step) = a.lu().solve(&(-&jtr)) else {
                damping *= 10.0;
                continue;
            };
            step_small = step.amax() < params.step_tolerance;
            let candidate = &x + &step;
            let candidate_r = problem.residuals(&candidate)?;
            let candidate_cost = candidate_r.norm_squared();
            if candidate_cost < cost {
                x = candidate;
                r = candidate_r;
                cost = candidate_cost;
                damping /= 10.0;
                accepted = true;
                break;
            }
            if step_small {
                break;
            }
            damping *= 10.0;
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(CalibrationError::Diverged);
        }
        if step_small || !accepted {
            break;
        }
    }
    Ok(CalibrationResult {
        calibration: problem.calibration(&x),
        iterations,
        points,
        initial_reprojection_px_rms: initial,
        reprojection_px_rms: rms(&r),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::projection::CameraParams;

    /// Chessboard corners seen through the true calibration, no noise.
    fn views(model: &BodyModel, camera: CameraId, truth: &CameraConfig, head: &[(f64, f64)]) -> Vec<CalibrationView> {
        let projector = Projector::new(truth);
        head.iter()
            .map(|&(yaw, pitch)| {
                let joints = JointAngles::from_named(model, &[("HeadYaw", yaw), ("HeadPitch", pitch)]).unwrap();
                let body = forward_kinematics(model, &joints).unwrap();
                let imu = ImuAngles::default();
                let input = CameraPoseInput { model, body: &body, camera, calibration: &truth.calibration, imu };
                let pose = extract_camera_pose(input).unwrap();
                let mut points = Vec::new();
                for i in 0..16 {
                    for j in -8..=8 {
                        let ground = Point2::new(0.311 + 0.036 * f64::from(i), 0.036 * f64::from(j));
                        if let Ok(pixel) = projector.ground_to_pixel(ground, &pose)
                            && projector.contains(pixel)
                        {
                            points.push(Correspondence { pixel, ground });
                        }
                    }
                }
                CalibrationView { joints, imu, points }
            })
            .collect()
    }

    #[test]
    fn recovers_hidden_offsets_from_a_chessboard() {
        let model = BodyModel::builtin_nao();
        let hidden = CameraCalibration {
            roll: 2.5f64.to_radians(),
            pitch: -3.0f64.to_radians(),
            yaw: 1.7f64.to_radians(),
            focal_length_error: 0.015,
        };
        let head = [(-0.4, 0.0), (0.0, 0.0), (0.4, 0.0), (0.0, 0.2), (-0.2, -0.1)];
        let nominal = CameraParams::builtin().bottom;
        let truth = CameraConfig { calibration: hidden, ..nominal.clone() };
        let seen = views(&model, CameraId::Bottom, &truth, &head);
        assert!(seen.iter().all(|v| v.points.len() > 20), "every view sees the board");
        let params = AutoCalibrationParams::builtin();
        let fit = calibrate_camera(&model, CameraId::Bottom, &nominal, &seen, &params).unwrap();
        let c = fit.calibration;
        for (got, want) in [(c.roll, hidden.roll), (c.pitch, hidden.pitch), (c.yaw, hidden.yaw)] {
            assert!((got - want).abs() < 1e-6, "{fit:?}");
        }
        assert!((c.focal_length_error - hidden.focal_length_error).abs() < 1e-6, "{fit:?}");
        assert!(fit.initial_reprojection_px_rms > 10.0 && fit.reprojection_px_rms < 1e-3, "{fit:?}");
        // Without fitting the focal length, the angles absorb what they can.
        let angles_only = AutoCalibrationParams { fit_focal_length: false, ..params };
        let fit = calibrate_camera(&model, CameraId::Bottom, &nominal, &seen, &angles_only).unwrap();
        assert_eq!(fit.calibration.focal_length_error, 0.0);
        assert!(fit.reprojection_px_rms > 0.1, "{fit:?}");
    }

    #[test]
    fn bad_input_gets_clear_errors() {
        let model = BodyModel::builtin_nao();
        let config = CameraParams::builtin().top;
        let params = AutoCalibrationParams::builtin();
        let e = calibrate_camera(&model, CameraId::Top, &config, &[], &params).unwrap_err();
        assert_eq!(e, CalibrationError::TooFewPoints { points: 0, unknowns: 4 });
        let bad = AutoCalibrationParams { max_iterations: 0, ..params };
        assert!(matches!(
            calibrate_camera(&model, CameraId::Top, &config, &[], &bad),
            Err(CalibrationError::Params(_))
        ));
        let text = include_str!("../../../assets/robot/auto_calibration.toml");
        let e = AutoCalibrationParams::from_toml(&format!("{text}\nlambda = 1\n"), "a.toml").unwrap_err();
        assert!(e.message.contains("lambda"), "{e}");
    }
}
