//! The Kalman filter of thesis §2.1.2 with the constant-velocity model of
//! §4.3.1.1: per axis the state is (position, velocity), the transition is
//! `[[1, Δt], [0, 1]]`, only the position is measured, and the process noise
//! of position and velocity is uncorrelated (diagonal Q), as the thesis
//! assumes. The ball filter (§4.3.1) and the obstacle tracks (§4.5.4,
//! Algorithm 4) run one per axis.

use crate::frames::{Field, Point2, Vec2};

/// One axis of the constant-velocity filter.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KalmanAxis {
    pub position: f64,
    pub velocity: f64,
    /// Error covariance [[pp, pv], [pv, vv]].
    covariance: [[f64; 2]; 2],
}

impl KalmanAxis {
    /// A filter at `position` with these variances, at rest.
    pub fn start(position: f64, position_variance: f64, velocity_variance: f64) -> Self {
        KalmanAxis { position, velocity: 0.0, covariance: [[position_variance, 0.0], [0.0, velocity_variance]] }
    }

    /// Forecast: X ← F X, P ← F P Fᵀ + Q, with Q = diag(`q_position`, `q_velocity`).
    pub fn predict(&mut self, dt: f64, q_position: f64, q_velocity: f64) {
        self.position += self.velocity * dt;
        let [[a, b], [_, d]] = self.covariance;
        let pp = a + 2.0 * dt * b + dt * dt * d + q_position;
        let pv = b + dt * d;
        let vv = d + q_velocity;
        self.covariance = [[pp, pv], [pv, vv]];
    }

    /// Update with a position measurement `z` of variance `r`.
    pub fn update(&mut self, z: f64, r: f64) {
        let [[a, b], [_, d]] = self.covariance;
        let s = a + r;
        let (k_position, k_velocity) = (a / s, b / s);
        let residual = z - self.position;
        self.position += k_position * residual;
        self.velocity += k_velocity * residual;
        self.covariance =
            [[(1.0 - k_position) * a, (1.0 - k_position) * b], [(1.0 - k_position) * b, d - k_velocity * b]];
    }

    /// Forgets what the filter knew: the variances grow to at least these
    /// (a zero leaves one as it is), and the correlation between position
    /// and velocity is dropped.
    pub fn reopen(&mut self, position_variance: f64, velocity_variance: f64) {
        let [[pp, _], [_, vv]] = self.covariance;
        self.covariance = [[pp.max(position_variance), 0.0], [0.0, vv.max(velocity_variance)]];
    }

    pub fn position_variance(&self) -> f64 {
        self.covariance[0][0]
    }
}

/// Two independent axes: a point moving on the field.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kalman2 {
    pub x: KalmanAxis,
    pub y: KalmanAxis,
}

impl Kalman2 {
    pub fn start(p: Point2<Field>, position_variance: f64, velocity_variance: f64) -> Self {
        Kalman2 {
            x: KalmanAxis::start(p.x, position_variance, velocity_variance),
            y: KalmanAxis::start(p.y, position_variance, velocity_variance),
        }
    }
    pub fn predict(&mut self, dt: f64, q_position: f64, q_velocity: f64) {
        self.x.predict(dt, q_position, q_velocity);
        self.y.predict(dt, q_position, q_velocity);
    }
    pub fn update(&mut self, z: Point2<Field>, r: f64) {
        self.x.update(z.x, r);
        self.y.update(z.y, r);
    }
    pub fn reopen(&mut self, position_variance: f64, velocity_variance: f64) {
        self.x.reopen(position_variance, velocity_variance);
        self.y.reopen(position_variance, velocity_variance);
    }
    pub fn position(&self) -> Point2<Field> {
        Point2::new(self.x.position, self.y.position)
    }
    pub fn velocity(&self) -> Vec2<Field> {
        Vec2::new(self.x.velocity, self.y.velocity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_steady_measurement_pulls_the_estimate_and_shrinks_the_covariance() {
        let mut k = KalmanAxis::start(0.0, 1.0, 1.0);
        for _ in 0..50 {
            k.predict(0.04, 1e-4, 1e-3);
            k.update(2.0, 0.01);
        }
        assert!((k.position - 2.0).abs() < 0.01, "{k:?}");
        assert!(k.velocity.abs() < 0.1, "{k:?}");
        assert!(k.position_variance() < 0.01);
    }

    #[test]
    fn a_reopened_filter_learns_a_new_velocity_faster() {
        let run = |reopen: bool| {
            let mut k = KalmanAxis::start(0.0, 1e-4, 1e-4);
            let mut x = 0.0;
            for n in 0..10 {
                k.predict(0.04, 0.0, 1e-4);
                x += 0.2;
                if n == 0 && reopen {
                    k.reopen(1e-4, 25.0);
                }
                k.update(x, 1e-4);
            }
            k.velocity
        };
        // A ball kicked from rest to 5 m/s.
        let (slow, fast) = (run(false), run(true));
        assert!((fast - 5.0).abs() < 0.5 && (slow - 5.0).abs() > 1.0, "reopened {fast}, not {slow}");
    }

    #[test]
    fn the_velocity_is_learnt_from_positions_alone() {
        let mut k = Kalman2::start(Point2::new(0.0, 0.0), 0.01, 1.0);
        for n in 1..200 {
            let t = n as f64 * 0.04;
            k.predict(0.04, 1e-4, 1e-2);
            k.update(Point2::new(1.5 * t, -0.5 * t), 1e-3);
        }
        assert!((k.velocity().x - 1.5).abs() < 0.02 && (k.velocity().y + 0.5).abs() < 0.02, "{:?}", k.velocity());
    }
}
