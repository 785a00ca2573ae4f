//! Stage 5, the ball (thesis §4.3.1): candidates outside the field are
//! discarded, and a Kalman filter per axis with a constant-velocity model
//! smooths the chosen one. Measurement noise follows σ(d) of eq. 4.3 and the
//! process noise grows with it, as the thesis makes it depend on distance.
//! (Hard-deviation detection, regression velocity and the team's shared ball
//! come with the world-model work.)

use crate::frames::{Field, Point2, Pose2, Robot, Vec2};
use crate::league::LeagueProfile;
use crate::params::BallFilterParams;
use crate::worldstate::BallRecord;

pub struct BallFilterInput<'a> {
    pub time: f64,
    pub pose: Pose2,
    /// Nearest first.
    pub candidates: &'a [Point2<Robot>],
    pub in_gap: bool,
}

/// One axis of the constant-velocity Kalman filter.
#[derive(Clone, Copy, Debug, Default)]
struct Axis {
    pos: f64,
    vel: f64,
    /// Covariance [[pp, pv], [pv, vv]].
    p: [[f64; 2]; 2],
}

impl Axis {
    fn start(pos: f64, var: f64) -> Self {
        Axis { pos, vel: 0.0, p: [[var, 0.0], [0.0, 1.0]] }
    }

    fn predict(&mut self, dt: f64, q_pos: f64, q_vel: f64) {
        self.pos += self.vel * dt;
        let [[a, b], [_, d]] = self.p;
        let pp = a + 2.0 * dt * b + dt * dt * d + q_pos * dt;
        let pv = b + dt * d;
        let vv = d + q_vel * dt;
        self.p = [[pp, pv], [pv, vv]];
    }

    fn update(&mut self, z: f64, r: f64) {
        let [[a, b], [_, d]] = self.p;
        let s = a + r;
        let (k0, k1) = (a / s, b / s);
        let innovation = z - self.pos;
        self.pos += k0 * innovation;
        self.vel += k1 * innovation;
        self.p = [[(1.0 - k0) * a, (1.0 - k0) * b], [(1.0 - k0) * b, d - k1 * b]];
    }
}

pub struct BallFilter {
    params: BallFilterParams,
    half: (f64, f64),
    x: Axis,
    y: Axis,
    last_time: Option<f64>,
    last_seen: f64,
    tracking: bool,
}

impl BallFilter {
    pub fn new(params: BallFilterParams, profile: &LeagueProfile) -> Self {
        Self {
            params,
            half: (profile.half_length(), profile.half_width()),
            x: Axis::default(),
            y: Axis::default(),
            last_time: None,
            last_seen: f64::NEG_INFINITY,
            tracking: false,
        }
    }

    fn sigma(&self, d: f64) -> f64 {
        let [a, b, c] = self.params.noise_poly;
        (a * d * d + b * d + c).max(1e-3)
    }

    fn inside(&self, p: Point2<Field>) -> bool {
        let m = self.params.field_margin;
        p.x.abs() <= self.half.0 + m && p.y.abs() <= self.half.1 + m
    }

    pub fn cycle(&mut self, input: BallFilterInput<'_>) -> BallRecord {
        let dt = self.last_time.map_or(0.0, |t| (input.time - t).max(0.0));
        self.last_time = Some(input.time);
        let prediction = Point2::<Field>::new(self.x.pos + self.x.vel * dt, self.y.pos + self.y.vel * dt);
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
        if self.tracking {
            let sigma = self.sigma(input.pose.to_robot(prediction).coords().norm());
            let scale = sigma / self.sigma(0.0);
            self.x.predict(dt, self.params.process_noise_position * scale, self.params.process_noise_velocity * scale);
            self.y.predict(dt, self.params.process_noise_position * scale, self.params.process_noise_velocity * scale);
        }
        let visible = chosen.is_some();
        if let Some((distance, z)) = chosen {
            let r = self.sigma(distance).powi(2);
            if self.tracking {
                self.x.update(z.x, r);
                self.y.update(z.y, r);
            } else {
                self.x = Axis::start(z.x, r);
                self.y = Axis::start(z.y, r);
                self.tracking = true;
            }
            self.last_seen = input.time;
        } else if input.time - self.last_seen > self.params.lost_after {
            // Gone long enough that the next sighting starts afresh.
            self.tracking = false;
        }
        let position = Point2::new(self.x.pos, self.y.pos);
        BallRecord {
            position,
            relative: input.pose.to_robot(position),
            velocity: if self.tracking { Vec2::new(self.x.vel, self.y.vel) } else { Vec2::zero() },
            visible: visible || (self.tracking && input.time - self.last_seen <= self.params.lost_after),
            engaged: input.in_gap,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::league::tests::msl;
    use crate::params::tests::agent_params;
    use crate::sim::rng::SimRng;

    #[test]
    fn filter_reduces_noise_of_a_moving_ball() {
        let profile = msl();
        let mut f = BallFilter::new(agent_params().ball, &profile);
        let mut rng = SimRng::seeded(4);
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let (mut raw_err, mut filt_err, mut n) = (0.0, 0.0, 0);
        for k in 0..200 {
            let t = k as f64 * 0.04;
            let truth = Point2::<Robot>::new(3.0 + 0.5 * t.min(4.0), -1.0);
            let sigma = f.sigma(truth.coords().norm());
            let z = Point2::new(truth.x + rng.gaussian(sigma), truth.y + rng.gaussian(sigma));
            let out = f.cycle(BallFilterInput { time: t, pose, candidates: &[z], in_gap: false });
            if k > 20 {
                raw_err += z.distance(truth);
                filt_err += out.relative.distance(truth);
                n += 1;
            }
        }
        assert!(filt_err / (n as f64) < 0.8 * raw_err / (n as f64), "filtered {filt_err} raw {raw_err}");
    }

    #[test]
    fn candidates_outside_the_field_are_discarded() {
        let profile = msl();
        let mut f = BallFilter::new(agent_params().ball, &profile);
        let pose = Pose2::new(8.0, 0.0, 0.0);
        let out = f.cycle(BallFilterInput { time: 0.0, pose, candidates: &[Point2::new(3.0, 0.0)], in_gap: false });
        assert!(!out.visible);
        let out = f.cycle(BallFilterInput {
            time: 0.04,
            pose,
            candidates: &[Point2::new(3.0, 0.0), Point2::new(-2.0, 1.0)],
            in_gap: false,
        });
        assert!(out.visible);
        assert!((out.position.x - 6.0).abs() < 1e-6);
    }

    #[test]
    fn velocity_converges_for_constant_motion() {
        let profile = msl();
        let mut f = BallFilter::new(agent_params().ball, &profile);
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let mut out = BallRecord::default();
        for k in 0..100 {
            let t = k as f64 * 0.04;
            out = f.cycle(BallFilterInput {
                time: t,
                pose,
                candidates: &[Point2::new(1.0 + 2.0 * t, 0.5)],
                in_gap: false,
            });
        }
        assert!((out.velocity.x - 2.0).abs() < 0.05, "{:?}", out.velocity);
    }
}
