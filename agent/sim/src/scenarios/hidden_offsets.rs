//! The hidden-offsets figure (thesis §5.2.3, Fig. 5.15: localization with
//! points projected without and with the camera-angle corrections): a
//! standing robot at a random pose, whose cameras are mounted 3° off in
//! roll, pitch and yaw, looks around once and localizes, three times over:
//! with the offsets left uncorrected (nominal calibration), after a manual
//! calibration (each angle within ±0.3° of the truth, as a person gets with
//! the grid overlay) and after the automatic calibration
//! ([`touchline_agent::humanoid::camera_calibration`] on the simulated chessboard). Parameters:
//! `assets/sim/hidden_offsets.toml`.

use crate::matches::spl_match::{
    CalibrationMode, SplKit, SplMatchError, SplMatchParams, SplRobot, Untimed, agent_cameras,
};
use crate::matches::statistics::quantile;
use crate::scenarios::camera_calibration_scenario::hidden_calibration;
use crate::sensors::humanoid_vision::VisionScene;
use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::frames::{Pose2, Vec2, wrap_angle};
use touchline_agent::humanoid::projection::CameraCalibration;
use touchline_agent::math::rng::SimRng;

/// `assets/sim/hidden_offsets.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HiddenOffsetsParams {
    pub trials: usize,
    pub offset: f64,
    pub field_margin: f64,
    pub prior_offset: f64,
    pub prior_turn: f64,
    pub max_seconds: f64,
    pub failure_error: f64,
}

impl HiddenOffsetsParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        let nn = [p.offset, p.field_margin, p.prior_offset, p.prior_turn];
        if p.trials == 0 || nn.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
            return Err(invalid(source_name, "trials must be >= 1, offsets and margins >= 0"));
        }
        if !(p.max_seconds > 0.0 && p.failure_error > 0.0) {
            return Err(invalid(source_name, "max_seconds and failure_error must be positive"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../../assets/sim/hidden_offsets.toml"), "assets/sim/hidden_offsets.toml")
            .expect("the built-in hidden-offsets scenario is valid")
    }
}

/// One calibration's outcome over all trials.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CalibrationOutcome {
    pub calibration: CalibrationMode,
    pub loc_err_m_median: Option<f64>,
    pub loc_err_m_p90: Option<f64>,
    pub loc_err_m_max: Option<f64>,
    pub loc_err_deg_median: Option<f64>,
    /// Trials with no result or an error beyond `failure_error`.
    pub failures: usize,
    /// The largest error left in the robot's camera angles, degrees.
    pub residual_offset_deg_max: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HiddenOffsetsFigure {
    pub seed: u64,
    pub trials: usize,
    pub offset_deg: f64,
    pub uncorrected: CalibrationOutcome,
    pub manual: CalibrationOutcome,
    pub automatic: CalibrationOutcome,
}

/// One look-around's error (m, degrees), None without a result in time.
fn one_look(
    kit: &SplKit,
    truth: Pose2,
    prior: Pose2,
    hidden: [CameraCalibration; 2],
    cameras: touchline_agent::humanoid::projection::CameraParams,
    max_seconds: f64,
    rng: SimRng,
) -> Result<Option<(f64, f64)>, SplMatchError> {
    let mut kit = kit.clone();
    kit.body.fall.random_push_rate = 0.0;
    let mut robot = SplRobot::new(&kit, 1, truth, prior, hidden, cameras, rng)?;
    let scene = VisionScene::new(&kit.profile, &kit.vision);
    let mut t = 0.0;
    while t < max_seconds {
        let updates = robot.step(t, 0.01, &scene, false, &[], &mut Untimed);
        if let Some(u) = updates.first() {
            let now = robot.body.pose();
            return Ok(Some((
                u.pose.position.distance(now.position),
                wrap_angle(u.pose.heading - now.heading).abs().to_degrees(),
            )));
        }
        t += 0.01;
    }
    Ok(None)
}

/// The figure for `seed`; `matchp` gives the manual calibration's errors.
pub fn hidden_offsets_figure(
    kit: &SplKit,
    params: &HiddenOffsetsParams,
    matchp: &SplMatchParams,
    seed: u64,
) -> Result<HiddenOffsetsFigure, SplMatchError> {
    let modes = [CalibrationMode::None, CalibrationMode::Manual, CalibrationMode::Auto];
    let mut errors: [Vec<f64>; 3] = Default::default();
    let mut errors_deg: [Vec<f64>; 3] = Default::default();
    let mut failures = [0usize; 3];
    let mut residual = [0.0f64; 3];
    let mut rng = SimRng::seeded(seed);
    let (hl, hw) = (kit.profile.half_length() - params.field_margin, kit.profile.half_width() - params.field_margin);
    for trial in 0..params.trials {
        let mut r = rng.fork(trial as u64);
        let truth =
            Pose2::new(r.range(-hl, hl), r.range(-hw, hw), r.range(-std::f64::consts::PI, std::f64::consts::PI));
        let prior = Pose2 {
            position: truth.position
                + Vec2::from_angle(r.range(-std::f64::consts::PI, std::f64::consts::PI)) * params.prior_offset,
            heading: wrap_angle(truth.heading + r.range(-params.prior_turn, params.prior_turn)),
        };
        // Every angle off by the full offset, signs at random; the focal
        // length error as the calibration scenario draws it.
        let drawn = hidden_calibration(&kit.calibration, r.next_u64());
        let mut sign = || if r.chance(0.5) { params.offset } else { -params.offset };
        let hidden = drawn.map(|c| CameraCalibration { roll: sign(), pitch: sign(), yaw: sign(), ..c });
        for (k, mode) in modes.into_iter().enumerate() {
            let mut cr = r.fork(10 + k as u64);
            let cameras = agent_cameras(kit, mode, &hidden, matchp.manual_error, matchp.manual_focal_error, &mut cr);
            for (c, h) in [&cameras.top.calibration, &cameras.bottom.calibration].into_iter().zip(&hidden) {
                for d in [c.roll - h.roll, c.pitch - h.pitch, c.yaw - h.yaw] {
                    residual[k] = residual[k].max(d.abs().to_degrees());
                }
            }
            // The same robot, vision noise and walk for every calibration.
            match one_look(kit, truth, prior, hidden, cameras, params.max_seconds, r.fork(99))? {
                Some((e, deg)) => {
                    errors[k].push(e);
                    errors_deg[k].push(deg);
                    if e > params.failure_error {
                        failures[k] += 1;
                    }
                }
                None => failures[k] += 1,
            }
        }
    }
    let outcome = |k: usize| CalibrationOutcome {
        calibration: modes[k],
        loc_err_m_median: quantile(&errors[k], 0.5),
        loc_err_m_p90: quantile(&errors[k], 0.9),
        loc_err_m_max: errors[k].iter().copied().reduce(f64::max),
        loc_err_deg_median: quantile(&errors_deg[k], 0.5),
        failures: failures[k],
        residual_offset_deg_max: residual[k],
    };
    Ok(HiddenOffsetsFigure {
        seed,
        trials: params.trials,
        offset_deg: params.offset.to_degrees(),
        uncorrected: outcome(0),
        manual: outcome(1),
        automatic: outcome(2),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn corrected_offsets_localize_better_than_uncorrected_ones() {
        let kit = SplKit::builtin(Arc::new(crate::fixtures::spl()));
        let params = HiddenOffsetsParams { trials: 4, ..HiddenOffsetsParams::builtin() };
        let f = hidden_offsets_figure(&kit, &params, &SplMatchParams::builtin(), 2).unwrap();
        let (u, m, a) = (&f.uncorrected, &f.manual, &f.automatic);
        assert!((u.residual_offset_deg_max - 3.0).abs() < 1e-9, "{u:?}");
        assert!(m.residual_offset_deg_max <= 0.3 + 1e-9 && a.residual_offset_deg_max < 0.3, "{m:?} {a:?}");
        let (ue, me, ae) = (u.loc_err_m_median.unwrap(), m.loc_err_m_median.unwrap(), a.loc_err_m_median.unwrap());
        assert!(me < ue && ae < ue, "{f:?}");
        assert!(ae < 0.1, "{f:?}");
    }
}
