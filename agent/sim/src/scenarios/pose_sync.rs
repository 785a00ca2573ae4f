//! The pose synchronization figure of issue 6 (thesis §5.2.2.2, Algorithm
//! 10): the ground error of points seen while the head turns, projected with
//! the camera pose of the cycle their frame's points arrive in (without
//! Algorithm 10) and with the pose of the frame's capture time, nearest or
//! interpolated (with it).
//!
//! Truth is the same body model's pose at the exact capture time, so the
//! error is the synchronization's alone: calibration and noise are left out.

use crate::matches::statistics::{median, quantile};
use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::humanoid::body_model::{BodyModel, CameraId};
use touchline_agent::humanoid::camera_pose::{
    CameraPose, CameraPoseError, CameraPoseInput, ImuAngles, extract_camera_pose,
};
use touchline_agent::humanoid::kinematics::{JointAngles, KinematicsError, forward_kinematics};
use touchline_agent::humanoid::pose_history::{PoseHistory, PoseHistoryError, PoseHistoryParams, SyncMode};
use touchline_agent::humanoid::projection::{CameraConfig, Pixel, Projector};

/// `assets/sim/pose_sync.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSyncScenario {
    pub head_yaw_rate: f64,
    pub head_yaw_amplitude: f64,
    pub head_pitch: f64,
    pub frame_period: f64,
    pub processing_delay: f64,
    pub capture_phase: f64,
    pub duration: f64,
    pub pixel_step: f64,
    pub max_range: f64,
}

impl PoseSyncScenario {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let s: Self = parse_toml(text, source_name)?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        for (name, v) in [
            ("head_yaw_rate", s.head_yaw_rate),
            ("head_yaw_amplitude", s.head_yaw_amplitude),
            ("frame_period", s.frame_period),
            ("duration", s.duration),
            ("pixel_step", s.pixel_step),
            ("max_range", s.max_range),
        ] {
            if !positive(v) {
                return Err(invalid(source_name, format!("{name} must be positive")));
            }
        }
        for (name, v) in [("head_pitch", s.head_pitch), ("processing_delay", s.processing_delay)] {
            if !v.is_finite() {
                return Err(invalid(source_name, format!("{name} must be finite")));
            }
        }
        if !(s.capture_phase.is_finite() && s.capture_phase >= 0.0 && s.processing_delay >= 0.0) {
            return Err(invalid(source_name, "capture_phase and processing_delay must be >= 0"));
        }
        Ok(s)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../../assets/sim/pose_sync.toml"), "assets/sim/pose_sync.toml")
            .expect("the built-in pose sync scenario is valid")
    }

    /// Head yaw at time `t`: a triangle wave between ±amplitude at the rate.
    pub fn head_yaw(&self, t: f64) -> f64 {
        let a = self.head_yaw_amplitude;
        let phase = (t * self.head_yaw_rate).rem_euclid(4.0 * a);
        if phase < 2.0 * a { -a + phase } else { 3.0 * a - phase }
    }
}

/// Ground error of the projected points, m.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ErrorStats {
    pub median_m: f64,
    pub p95_m: f64,
    pub max_m: f64,
}

/// The figure, printable as JSON.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PoseSyncFigure {
    pub head_yaw_rate: f64,
    pub processing_delay: f64,
    pub frames: usize,
    pub points: usize,
    /// The pose of the cycle the points arrive in.
    pub without_sync: ErrorStats,
    /// Algorithm 10: the pose nearest the capture time.
    pub nearest: ErrorStats,
    /// Interpolated between the poses around the capture time.
    pub interpolated: ErrorStats,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PoseSyncError {
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    #[error(transparent)]
    CameraPose(#[from] CameraPoseError),
    #[error(transparent)]
    History(#[from] PoseHistoryError),
    #[error("no frame of the scenario gave a ground point")]
    NoPoints,
}

fn stats(errors: &[f64]) -> ErrorStats {
    ErrorStats {
        median_m: median(errors).unwrap_or(f64::NAN),
        p95_m: quantile(errors, 0.95).unwrap_or(f64::NAN),
        max_m: errors.iter().copied().fold(0.0, f64::max),
    }
}

/// Runs the scenario with the top camera of `model`, configured by `camera`.
pub fn pose_sync_figure(
    scenario: &PoseSyncScenario,
    model: &BodyModel,
    camera: &CameraConfig,
    history: &PoseHistoryParams,
) -> Result<PoseSyncFigure, PoseSyncError> {
    let cam = CameraId::Top;
    let pose_at = |t: f64| -> Result<CameraPose, PoseSyncError> {
        let joints = [("HeadYaw", scenario.head_yaw(t)), ("HeadPitch", scenario.head_pitch)];
        let body = forward_kinematics(model, &JointAngles::from_named(model, &joints)?)?;
        let input = CameraPoseInput {
            model,
            body: &body,
            camera: cam,
            calibration: &camera.calibration,
            imu: ImuAngles::default(),
        };
        Ok(extract_camera_pose(input)?)
    };
    let projector = Projector::new(camera);
    let mut nearest = PoseHistory::new(PoseHistoryParams { mode: SyncMode::Nearest, ..history.clone() })?;
    let mut interpolated = PoseHistory::new(PoseHistoryParams { mode: SyncMode::Interpolated, ..history.clone() })?;

    let [w, h] = camera.intrinsics.image_size;
    let step = scenario.pixel_step;
    let grid: Vec<Pixel> = (0..=(f64::from(w) / step) as u32)
        .flat_map(|i| {
            (0..=(f64::from(h) / step) as u32).map(move |j| Pixel::new(f64::from(i) * step, f64::from(j) * step))
        })
        .collect();

    let (mut e_without, mut e_nearest, mut e_interp) = (Vec::new(), Vec::new(), Vec::new());
    let mut frames = 0;
    let mut next_capture = scenario.capture_phase;
    let cycles = (scenario.duration / history.cycle_period).round() as usize;
    for k in 0..=cycles {
        let now = k as f64 * history.cycle_period;
        let current = pose_at(now)?;
        nearest.push(now, current)?;
        interpolated.push(now, current)?;
        // Every frame whose points have arrived by this cycle.
        while next_capture + scenario.processing_delay <= now {
            let capture = next_capture;
            next_capture += scenario.frame_period;
            let truth = pose_at(capture)?;
            let synced = nearest.pose_at(capture)?.pose;
            let blended = interpolated.pose_at(capture)?.pose;
            frames += 1;
            for &px in &grid {
                let Ok(seen) = projector.pixel_to_ground(px, &truth) else { continue };
                if seen.coords().norm() > scenario.max_range {
                    continue;
                }
                for (pose, errors) in [(&current, &mut e_without), (&synced, &mut e_nearest), (&blended, &mut e_interp)]
                {
                    // A pose that puts the pixel above the horizon loses the point: count it as far off.
                    let err = projector.pixel_to_ground(px, pose).map_or(scenario.max_range, |p| p.distance(seen));
                    errors.push(err);
                }
            }
        }
    }
    if e_without.is_empty() {
        return Err(PoseSyncError::NoPoints);
    }
    Ok(PoseSyncFigure {
        head_yaw_rate: scenario.head_yaw_rate,
        processing_delay: scenario.processing_delay,
        frames,
        points: e_without.len(),
        without_sync: stats(&e_without),
        nearest: stats(&e_nearest),
        interpolated: stats(&e_interp),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::humanoid::projection::CameraParams;

    fn run(scenario: &PoseSyncScenario) -> PoseSyncFigure {
        let model = BodyModel::builtin_nao();
        pose_sync_figure(scenario, &model, &CameraParams::builtin().top, &PoseHistoryParams::builtin()).unwrap()
    }

    #[test]
    fn head_yaw_is_a_triangle_wave() {
        let s = PoseSyncScenario::builtin();
        assert!((s.head_yaw(0.0) + 1.0).abs() < 1e-12);
        assert!((s.head_yaw(2.0) - 0.0).abs() < 1e-12);
        assert!((s.head_yaw(4.0) - 1.0).abs() < 1e-12);
        assert!((s.head_yaw(6.0) - 0.0).abs() < 1e-12);
        assert!((s.head_yaw(8.0) + 1.0).abs() < 1e-12);
    }

    #[test]
    fn algorithm_10_removes_most_of_the_turning_error() {
        let f = run(&PoseSyncScenario::builtin());
        assert!(f.frames > 100 && f.points > 1000, "{f:?}");
        // 0.5 rad/s over 138 ms is 4° of yaw: centimetres on the ground.
        assert!(f.without_sync.median_m > 0.05, "{f:?}");
        // The nearest pose is at most half a cycle (5 ms, 2.5 mrad) off.
        assert!(f.nearest.median_m < f.without_sync.median_m / 10.0, "{f:?}");
        assert!(f.nearest.max_m < 0.02, "{f:?}");
        // Between turnarounds the head turns linearly: interpolation is near exact.
        assert!(f.interpolated.median_m < f.nearest.median_m / 10.0, "{f:?}");
    }

    #[test]
    fn a_still_head_needs_no_synchronization() {
        let s = PoseSyncScenario { head_yaw_rate: 1e-12, ..PoseSyncScenario::builtin() };
        let f = run(&s);
        assert!(f.without_sync.max_m < 1e-6, "{f:?}");
    }

    #[test]
    fn bad_scenarios_are_rejected() {
        let text = include_str!("../../../../assets/sim/pose_sync.toml");
        let e = PoseSyncScenario::from_toml(&text.replace("frame_period = 0.0666667", "frame_period = 0.0"), "p.toml")
            .unwrap_err();
        assert!(e.message.contains("frame_period"), "{e}");
        let e = PoseSyncScenario::from_toml(&format!("{text}\nbogus = 1\n"), "p.toml").unwrap_err();
        assert!(e.message.contains("bogus"), "{e}");
    }
}
