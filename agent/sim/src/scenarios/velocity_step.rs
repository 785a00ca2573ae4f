//! The velocity-step scenario of thesis Fig. 4.12: a ball rolling at 2 m/s
//! suddenly drops to 1 m/s. The ball filter sees it from a standing robot at
//! 25 frames per second, with the noise σ(d) of eq. 4.3, and the scenario
//! counts how many cycles after the step each velocity estimate needs to
//! come within a tolerance of the new velocity and stay there: the
//! regression velocity (reset on the hard deviation) and the Kalman filter's
//! internal one.

use serde::Serialize;
use touchline_agent::ball::ball_filter::{BallFilter, BallFilterInput};
use touchline_agent::frames::{Field, Point2, Pose2, Vec2};
use touchline_agent::league::LeagueProfile;
use touchline_agent::math::rng::SimRng;
use touchline_agent::params::BallFilterParams;

/// The scenario of Fig. 4.12, with the camera's frame period.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VelocityStepScenario {
    pub frame_period: f64,
    pub speed_before: f64,
    pub speed_after: f64,
    /// Time at the first speed before the step, s.
    pub before: f64,
    /// Time watched after the step, s.
    pub after: f64,
    /// The ball rolls along a line this far from the robot, m.
    pub passing_distance: f64,
    /// Converged: the velocity error within this from then on, m/s.
    pub tolerance: f64,
}

impl Default for VelocityStepScenario {
    /// 2 → 1 m/s at 25 Hz, passing 2 m from the robot, within 0.1 m/s.
    fn default() -> Self {
        VelocityStepScenario {
            frame_period: 0.04,
            speed_before: 2.0,
            speed_after: 1.0,
            before: 1.0,
            after: 1.6,
            passing_distance: 2.0,
            tolerance: 0.1,
        }
    }
}

/// Each estimate over the cycles after the step (index 0 is the first frame
/// after it), and when the filter reported the hard deviation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VelocityStepTrace {
    pub regression: Vec<Vec2<Field>>,
    pub kalman: Vec<Vec2<Field>>,
    pub hard_deviation_cycle: Option<usize>,
}

/// Runs the scenario once with the noise drawn from `seed`.
pub fn velocity_step_trace(
    scenario: &VelocityStepScenario,
    params: &BallFilterParams,
    profile: &LeagueProfile,
    seed: u64,
) -> VelocityStepTrace {
    let mut rng = SimRng::seeded(seed);
    let mut filter = BallFilter::new(params.clone(), profile);
    let pose = Pose2::default();
    let s = scenario;
    let before = (s.before / s.frame_period).round() as usize;
    let after = (s.after / s.frame_period).round() as usize;
    // The ball passes in front of the robot at the step.
    let start_x = -s.speed_before * s.before;
    let mut trace = VelocityStepTrace::default();
    for k in 0..=before + after {
        let t = k as f64 * s.frame_period;
        let x = if k <= before {
            start_x + s.speed_before * t
        } else {
            start_x + s.speed_before * s.before + s.speed_after * (t - s.before)
        };
        let truth = Point2::<Field>::new(x, s.passing_distance);
        let sigma = params.noise_poly.sigma(truth.coords().norm());
        let seen = pose.to_robot(Point2::new(x + rng.gaussian(sigma), truth.y + rng.gaussian(sigma)));
        let out = filter.cycle(BallFilterInput { time: t, pose, candidates: &[seen], in_gap: false });
        if k > before {
            trace.regression.push(out.record.velocity);
            trace.kalman.push(out.kalman_velocity);
            if out.hard_deviation && trace.hard_deviation_cycle.is_none() {
                trace.hard_deviation_cycle = Some(k - before);
            }
        }
    }
    trace
}

/// Cycles after the step until each estimate converged (`None`: not within
/// the watched time), on the mean over the seeds' runs (the noise-free curve
/// of Fig. 4.12, as the noise averages out), and the median cycle of the
/// hard-deviation detection.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct VelocityStepReport {
    pub regression_cycles: Option<usize>,
    pub kalman_cycles: Option<usize>,
    pub hard_deviation_cycle: Option<usize>,
    pub runs: usize,
}

/// The first cycle (1 = the first frame after the step) from which the
/// error stays within `tolerance` to the end.
fn converged(errors: &[f64], tolerance: f64) -> Option<usize> {
    match errors.iter().rposition(|e| *e > tolerance) {
        None => Some(1),
        Some(i) if i + 1 < errors.len() => Some(i + 2),
        Some(_) => None,
    }
}

/// The scenario over `seeds`.
pub fn velocity_step(
    scenario: &VelocityStepScenario,
    params: &BallFilterParams,
    profile: &LeagueProfile,
    seeds: impl IntoIterator<Item = u64>,
) -> VelocityStepReport {
    let traces: Vec<VelocityStepTrace> =
        seeds.into_iter().map(|seed| velocity_step_trace(scenario, params, profile, seed)).collect();
    let Some(first) = traces.first() else { return VelocityStepReport::default() };
    let n = traces.len() as f64;
    let new_velocity = Vec2::<Field>::new(scenario.speed_after, 0.0);
    let mean_error = |pick: fn(&VelocityStepTrace) -> &Vec<Vec2<Field>>| -> Vec<f64> {
        (0..pick(first).len())
            .map(|k| {
                let sum = traces.iter().fold(Vec2::<Field>::zero(), |acc, t| acc + pick(t)[k]);
                (sum * (1.0 / n) - new_velocity).norm()
            })
            .collect()
    };
    let mut detections: Vec<f64> = traces.iter().filter_map(|t| t.hard_deviation_cycle).map(|c| c as f64).collect();
    detections.sort_by(f64::total_cmp);
    VelocityStepReport {
        regression_cycles: converged(&mean_error(|t| &t.regression), scenario.tolerance),
        kalman_cycles: converged(&mean_error(|t| &t.kalman), scenario.tolerance),
        hard_deviation_cycle: crate::matches::team_match::median(&detections).map(|c| c.round() as usize),
        runs: traces.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::agent_params;
    use crate::fixtures::msl;

    /// Fig. 4.12: the regression converges within 9 cycles, and before the Kalman filter.
    #[test]
    fn regression_velocity_converges_within_9_cycles_and_before_the_kalman_filter() {
        let r = velocity_step(&VelocityStepScenario::default(), &agent_params().ball, &msl(), 1..=20);
        let regression = r.regression_cycles.expect("the regression converges");
        assert!(regression <= 9, "{r:?}");
        assert!(r.kalman_cycles.is_none_or(|k| k > regression), "{r:?}");
        assert!(r.hard_deviation_cycle.is_some_and(|c| c <= regression), "{r:?}");
    }

    #[test]
    fn without_noise_the_estimates_settle_on_the_new_velocity() {
        let mut params = agent_params().ball;
        params.noise_poly = touchline_agent::msl::vision_noise::NoiseModel([0.0, 0.0, 1e-3]);
        let trace = velocity_step_trace(&VelocityStepScenario::default(), &params, &msl(), 1);
        let last = trace.regression.last().unwrap();
        assert!((last.x - 1.0).abs() < 0.01 && last.y.abs() < 0.01, "{last:?}");
    }

    /// Prints the convergence cycle counts to quote:
    /// `cargo test -p touchline-agent --release -- --ignored --nocapture velocity_step_report`
    #[test]
    #[ignore]
    fn velocity_step_report() {
        let scenario = VelocityStepScenario::default();
        let r = velocity_step(&scenario, &agent_params().ball, &msl(), 1..=100);
        println!("velocity step {scenario:?}: {r:?}");
    }
}
