//! Stage 5, the ground ball (thesis §4.3.1).
//!
//! - Candidates outside the field plus a margin are discarded (§4.3); of the
//!   rest, the one nearest the prediction (or, with no track, the nearest to
//!   the robot) is measured.
//! - A Kalman filter per axis with the constant-velocity model ([`crate::math::kalman`])
//!   smooths the position. The measurement noise is σ(d) of eq. 4.3
//!   ([`crate::msl::vision_noise`]); the process noise is proportional to σ(d)²,
//!   as the thesis makes its empirical values depend on the measurement noise
//!   so that a far ball is not over-smoothed, plus a small floor for the
//!   velocity, since a near ball accelerates too.
//! - The a-priori estimate is compared with the measurement to detect hard
//!   deviations ([`crate::ball::hard_deviation`]).
//! - The ball velocity is the linear regression over the last filtered
//!   positions, reset on a hard deviation ([`crate::ball::velocity_regression`]);
//!   the filter's internal velocity is kept beside it for comparison
//!   (Fig. 4.12, [`touchline_sim::scenarios::velocity_step`]).
//!
//! Beyond the thesis, a hard deviation also reopens the filter's position
//! variance (the estimate catches up with the new path), and a kick, a hard
//! deviation with a large residual, its velocity variance: the thesis' slow
//! filter would otherwise trail a kicked ball by metres. Milder deviations,
//! such as Fig. 4.12's 2 → 1 m/s, leave the velocity to the slow filter.
//!
//! The process noise also follows the ball's state: below a rest speed (the
//! filter's own velocity) it shrinks, since a ball lying still or rolling
//! out moves otherwise only when kicked or pushed, which the hard deviation
//! detects; such a deviation of a resting ball then reopens the velocity too,
//! so the filter learns the new motion at once. Otherwise the constant-velocity
//! filter would smooth a resting ball, a large share of a match, no more than
//! a moving one.

use crate::ball::hard_deviation::HardDeviationDetector;
use crate::ball::velocity_regression::VelocityRegression;
use crate::frames::{Field, Point2, Pose2, Robot, Vec2};
use crate::league::LeagueProfile;
use crate::math::kalman::Kalman2;
use crate::params::BallFilterParams;
use crate::worldstate::BallRecord;

pub struct BallFilterInput<'a> {
    pub time: f64,
    pub pose: Pose2,
    /// Nearest first.
    pub candidates: &'a [Point2<Robot>],
    /// The barrier sees the ball in the grabber gap.
    pub in_gap: bool,
}

/// What the ball stage knows this cycle: the belief, and the intermediate
/// values the GUI layers and the figures show.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BallEstimate {
    /// The belief; its velocity is the regression velocity.
    pub record: BallRecord,
    /// The Kalman filter's internal velocity.
    pub kalman_velocity: Vec2<Field>,
    /// The measurement used this cycle, through the believed pose; `None`
    /// when the robot did not see the ball itself.
    pub measurement: Option<Point2<Field>>,
    /// A hard deviation was detected this cycle.
    pub hard_deviation: bool,
}

pub struct BallFilter {
    params: BallFilterParams,
    half: (f64, f64),
    kalman: Kalman2,
    deviation: HardDeviationDetector,
    regression: VelocityRegression,
    last_time: Option<f64>,
    last_seen: f64,
    tracking: bool,
}

impl BallFilter {
    pub fn new(params: BallFilterParams, profile: &LeagueProfile) -> Self {
        Self {
            deviation: HardDeviationDetector::new(params.hard_deviation.clone()),
            regression: VelocityRegression::new(params.regression.clone()),
            params,
            half: (profile.half_length(), profile.half_width()),
            kalman: Kalman2::default(),
            last_time: None,
            last_seen: f64::NEG_INFINITY,
            tracking: false,
        }
    }

    fn inside(&self, p: Point2<Field>) -> bool {
        let m = self.params.field_margin;
        p.x.abs() <= self.half.0 + m && p.y.abs() <= self.half.1 + m
    }

    /// Process noise over `dt` for a ball whose measurements have σ = `sigma`.
    fn process_noise(&self, sigma: f64, dt: f64) -> (f64, f64) {
        let r = sigma * sigma;
        let p = &self.params;
        let scale = if self.kalman.velocity().norm() < p.rest_speed { p.rest_process_noise_scale } else { 1.0 };
        let q_position = p.process_noise_position * r * dt;
        let q_velocity = (p.process_noise_velocity * r + p.process_noise_velocity_floor) * dt;
        (scale * q_position, scale * q_velocity)
    }

    pub fn cycle(&mut self, input: BallFilterInput<'_>) -> BallEstimate {
        let dt = self.last_time.map_or(0.0, |t| (input.time - t).max(0.0));
        self.last_time = Some(input.time);
        let noise = self.params.noise_poly;
        if self.tracking {
            let predicted = self.kalman.position();
            let sigma = noise.sigma(input.pose.to_robot(predicted + self.kalman.velocity() * dt).coords().norm());
            let (q_position, q_velocity) = self.process_noise(sigma, dt);
            self.kalman.predict(dt, q_position, q_velocity);
        }
        let prediction = self.kalman.position();
        let chosen = input
            .candidates
            .iter()
            .map(|c| (c.coords().norm(), input.pose.to_field(*c)))
            .filter(|(_, f)| self.inside(*f))
            .filter(|(_, f)| !self.tracking || f.distance(prediction) <= self.params.gate)
            .min_by(|a, b| {
                let key = |f: &Point2<Field>| if self.tracking { f.distance(prediction) } else { 0.0 };
                key(&a.1).total_cmp(&key(&b.1)).then(a.0.total_cmp(&b.0))
            });
        let mut hard_deviation = false;
        if let Some((distance, z)) = chosen {
            let sigma = noise.sigma(distance);
            if self.tracking {
                // The residual's spread: the prediction's uncertainty and the measurement's.
                let innovation_std = (self.kalman.x.position_variance() + sigma * sigma).sqrt();
                let residual = z.distance(prediction);
                hard_deviation = self.deviation.observe(residual, innovation_std);
                if hard_deviation {
                    // The old path is over: the position catches up with the new
                    // one at once, and after a kick the velocity is learnt anew.
                    let p = &self.params;
                    // A resting ball set moving must learn its velocity too, as its process noise is small.
                    let at_rest = self.kalman.velocity().norm() < p.rest_speed;
                    let kicked = p.deviation_velocity_std > 0.0 && (residual >= p.deviation_reopen_residual || at_rest);
                    let velocity_variance = if kicked { p.deviation_velocity_std.powi(2) } else { 0.0 };
                    self.kalman.reopen(p.deviation_position_variance * sigma * sigma, velocity_variance);
                    self.regression.reset();
                }
                self.kalman.update(z, sigma * sigma);
            } else {
                let v0 = self.params.initial_velocity_std;
                self.kalman = Kalman2::start(z, sigma * sigma, v0 * v0);
                self.deviation.reset();
                self.regression.clear();
                self.tracking = true;
            }
            self.regression.push(input.time, self.kalman.position());
            self.last_seen = input.time;
        } else if input.time - self.last_seen > self.params.lost_after {
            // Gone long enough that the next sighting starts afresh.
            self.tracking = false;
        }
        let position = self.kalman.position();
        let kalman_velocity = if self.tracking { self.kalman.velocity() } else { Vec2::zero() };
        let velocity = if self.tracking { self.regression.velocity().unwrap_or(kalman_velocity) } else { Vec2::zero() };
        BallEstimate {
            record: BallRecord {
                position,
                relative: input.pose.to_robot(position),
                velocity,
                visible: chosen.is_some() || (self.tracking && input.time - self.last_seen <= self.params.lost_after),
                engaged: input.in_gap,
            },
            kalman_velocity,
            measurement: chosen.map(|(_, z)| z),
            hard_deviation,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::league::tests::msl;
    use crate::math::rng::SimRng;
    use crate::params::tests::agent_params;

    fn cycle(f: &mut BallFilter, time: f64, pose: Pose2, candidates: &[Point2<Robot>]) -> BallEstimate {
        f.cycle(BallFilterInput { time, pose, candidates, in_gap: false })
    }

    #[test]
    fn filter_reduces_noise_of_a_moving_ball() {
        let profile = msl();
        let params = agent_params().ball;
        let noise = params.noise_poly;
        let mut f = BallFilter::new(params, &profile);
        let mut rng = SimRng::seeded(4);
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let (mut raw_err, mut filt_err) = (0.0, 0.0);
        for k in 0..200 {
            let t = k as f64 * 0.04;
            let truth = Point2::<Robot>::new(3.0 + 0.5 * t.min(4.0), -1.0);
            let sigma = noise.sigma(truth.coords().norm());
            let z = Point2::new(truth.x + rng.gaussian(sigma), truth.y + rng.gaussian(sigma));
            let out = cycle(&mut f, t, pose, &[z]);
            if k > 20 {
                raw_err += z.distance(truth);
                filt_err += out.record.relative.distance(truth);
                assert_eq!(out.measurement, Some(pose.to_field(z)));
            }
        }
        assert!(filt_err < 0.7 * raw_err, "filtered {filt_err} raw {raw_err}");
    }

    #[test]
    fn candidates_outside_the_field_are_discarded() {
        let profile = msl();
        let mut f = BallFilter::new(agent_params().ball, &profile);
        let pose = Pose2::new(8.0, 0.0, 0.0);
        let out = cycle(&mut f, 0.0, pose, &[Point2::new(3.0, 0.0)]);
        assert!(!out.record.visible);
        assert_eq!(out.measurement, None);
        let out = cycle(&mut f, 0.04, pose, &[Point2::new(3.0, 0.0), Point2::new(-2.0, 1.0)]);
        assert!(out.record.visible);
        assert!((out.record.position.x - 6.0).abs() < 1e-6);
    }

    #[test]
    fn velocity_converges_for_constant_motion() {
        let profile = msl();
        let mut f = BallFilter::new(agent_params().ball, &profile);
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let mut out = BallEstimate::default();
        for k in 0..100 {
            let t = k as f64 * 0.04;
            out = cycle(&mut f, t, pose, &[Point2::new(1.0 + 2.0 * t, 0.5)]);
        }
        assert!((out.record.velocity.x - 2.0).abs() < 0.05, "{:?}", out.record.velocity);
        assert!((out.kalman_velocity.x - 2.0).abs() < 0.05, "{:?}", out.kalman_velocity);
    }

    #[test]
    fn a_deflection_is_a_hard_deviation_after_the_configured_cycles() {
        let profile = msl();
        let params = agent_params().ball;
        let cycles = params.hard_deviation.cycles;
        let mut f = BallFilter::new(params, &profile);
        let pose = Pose2::new(0.0, 0.0, 0.0);
        // Passing 1 m beside the robot.
        let mut x = -2.0;
        for k in 0..50 {
            x += 2.0 * 0.04;
            let out = cycle(&mut f, k as f64 * 0.04, pose, &[Point2::new(x, 1.0)]);
            assert!(!out.hard_deviation, "steady motion at cycle {k}");
        }
        // Bounced straight back: every residual is large.
        let mut detected_at = None;
        for k in 50..60 {
            x -= 2.0 * 0.04;
            let out = cycle(&mut f, k as f64 * 0.04, pose, &[Point2::new(x, 1.0)]);
            if out.hard_deviation && detected_at.is_none() {
                detected_at = Some(k - 49);
            }
        }
        assert_eq!(detected_at, Some(cycles));
    }

    #[test]
    fn a_kick_reopens_the_filter_so_the_position_does_not_lag() {
        let profile = msl();
        let mut params = agent_params().ball;
        let run = |params: &BallFilterParams| {
            let mut f = BallFilter::new(params.clone(), &profile);
            let pose = Pose2::new(0.0, 0.0, 0.0);
            for k in 0..30 {
                cycle(&mut f, k as f64 * 0.04, pose, &[Point2::new(1.5, 1.0)]);
            }
            // Kicked at 5 m/s; 15 frames later, how far behind is the estimate?
            let mut out = BallEstimate::default();
            for k in 1..=15 {
                out = cycle(&mut f, (29 + k) as f64 * 0.04, pose, &[Point2::new(1.5 + 5.0 * 0.04 * k as f64, 1.0)]);
            }
            (1.5 + 5.0 * 0.04 * 15.0 - out.record.position.x, out.kalman_velocity.x)
        };
        let (lag, kalman_velocity) = run(&params);
        params.deviation_velocity_std = 0.0;
        let (thesis_lag, _) = run(&params);
        assert!(lag < 0.5 * thesis_lag, "lag {lag} m against {thesis_lag} m without reopening");
        assert!((kalman_velocity - 5.0).abs() < 1.0, "{kalman_velocity}");
    }

    /// Median filtered error of a ball at rest 3 m away, over noisy frames.
    fn resting_ball_error(params: BallFilterParams) -> f64 {
        let noise = params.noise_poly;
        let mut f = BallFilter::new(params, &msl());
        let mut rng = SimRng::seeded(7);
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let truth = Point2::<Robot>::new(2.5, 1.5);
        let sigma = noise.sigma(truth.coords().norm());
        let mut errors = Vec::new();
        for k in 0..500 {
            let z = Point2::new(truth.x + rng.gaussian(sigma), truth.y + rng.gaussian(sigma));
            let out = cycle(&mut f, k as f64 * 0.04, pose, &[z]);
            if k > 50 {
                errors.push(out.record.relative.distance(truth));
            }
        }
        errors.sort_by(f64::total_cmp);
        errors[errors.len() / 2]
    }

    #[test]
    fn a_ball_at_rest_is_smoothed_more() {
        let params = agent_params().ball;
        assert!(params.rest_process_noise_scale < 1.0);
        let mut moving_noise = params.clone();
        moving_noise.rest_process_noise_scale = 1.0;
        let (rest, as_if_moving) = (resting_ball_error(params), resting_ball_error(moving_noise));
        assert!(rest < 0.8 * as_if_moving, "at rest {rest} m, with the rolling noise {as_if_moving} m");
    }

    #[test]
    fn unseen_ball_fades_and_the_engaged_flag_follows_the_gap() {
        let profile = msl();
        let params = agent_params().ball;
        let lost_after = params.lost_after;
        let mut f = BallFilter::new(params, &profile);
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let out = f.cycle(BallFilterInput { time: 0.0, pose, candidates: &[Point2::new(0.37, 0.0)], in_gap: true });
        assert!(out.record.visible && out.record.engaged);
        let out = cycle(&mut f, 0.04, pose, &[]);
        assert!(out.record.visible && !out.record.engaged && out.measurement.is_none());
        let out = cycle(&mut f, lost_after + 0.1, pose, &[]);
        assert!(!out.record.visible);
    }
}
