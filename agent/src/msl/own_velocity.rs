//! Stage 4, own velocity: ego-motion from the pose history (thesis §4.2,
//! after Lauer), by a least-squares line through the recent poses against
//! time, per axis (§4.3.1.2's regression). A jump of the pose that no robot
//! could drive (a relocalization, a mirrored pose) restarts the history, so
//! it does not show up as a burst of speed.

use crate::frames::{Pose2, Vec2, wrap_angle};
use crate::math::regression::slope;
use crate::params::OwnVelocityParams;
use crate::worldstate::FieldVelocity;
use std::collections::VecDeque;

pub struct OwnVelocity {
    params: OwnVelocityParams,
    history: VecDeque<(f64, Pose2)>,
}

impl OwnVelocity {
    pub fn new(params: OwnVelocityParams) -> Self {
        Self { history: VecDeque::with_capacity(params.window + 1), params }
    }

    pub fn cycle(&mut self, time: f64, pose: Pose2) -> FieldVelocity {
        if let Some(&(t, last)) = self.history.back() {
            let dt = time - t;
            let jumped = pose.position.distance(last.position) > self.params.restart_above_speed * dt.max(0.0);
            if dt <= 0.0 || jumped {
                self.history.clear();
            }
        }
        self.history.push_back((time, pose));
        while self.history.len() > self.params.window.max(2) {
            self.history.pop_front();
        }
        if self.history.len() < 2 {
            return FieldVelocity::default();
        }
        let t0 = self.history[0].0;
        let ts: Vec<f64> = self.history.iter().map(|(t, _)| t - t0).collect();
        let xs: Vec<f64> = self.history.iter().map(|(_, p)| p.position.x).collect();
        let ys: Vec<f64> = self.history.iter().map(|(_, p)| p.position.y).collect();
        // Unwrap the heading so the slope does not jump at ±π.
        let mut unwrapped = Vec::with_capacity(self.history.len());
        let mut acc = self.history[0].1.heading;
        for (k, (_, p)) in self.history.iter().enumerate() {
            if k > 0 {
                acc += wrap_angle(p.heading - self.history[k - 1].1.heading);
            }
            unwrapped.push(acc);
        }
        FieldVelocity {
            linear: Vec2::new(slope(&ts, &xs).unwrap_or(0.0), slope(&ts, &ys).unwrap_or(0.0)),
            angular: slope(&ts, &unwrapped).unwrap_or(0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::rng::SimRng;
    use crate::params::tests::agent_params;

    const DT: f64 = 0.04;

    fn estimator() -> OwnVelocity {
        OwnVelocity::new(agent_params().own_velocity)
    }

    #[test]
    fn constant_motion_gives_its_velocity() {
        let mut v = estimator();
        let mut out = FieldVelocity::default();
        for k in 0..10 {
            let t = k as f64 * DT;
            out = v.cycle(t, Pose2::new(1.0 * t, -0.5 * t, 3.0 + 0.5 * t));
        }
        assert!((out.linear.x - 1.0).abs() < 1e-9 && (out.linear.y + 0.5).abs() < 1e-9);
        // The heading crosses ±π on the way: the unwrapped slope stays.
        assert!((out.angular - 0.5).abs() < 1e-9, "{}", out.angular);
    }

    #[test]
    fn regression_beats_the_last_difference_on_noisy_poses() {
        let mut v = estimator();
        let mut rng = SimRng::seeded(3);
        let (mut regression_err, mut difference_err) = (0.0, 0.0);
        let mut last: Option<Pose2> = None;
        for k in 0..500 {
            let t = k as f64 * DT;
            let noisy = Pose2::new(1.5 * t + rng.gaussian(0.02), 2.0 + rng.gaussian(0.02), 0.0);
            let out = v.cycle(t, noisy);
            if let Some(prev) = last.filter(|_| k > 10) {
                regression_err += (out.linear.x - 1.5).abs();
                difference_err += ((noisy.position.x - prev.position.x) / DT - 1.5).abs();
            }
            last = Some(noisy);
        }
        assert!(regression_err < 0.3 * difference_err, "{regression_err} vs {difference_err}");
    }

    #[test]
    fn a_relocalization_jump_is_not_speed() {
        let mut v = estimator();
        for k in 0..10 {
            v.cycle(k as f64 * DT, Pose2::new(0.5 * k as f64 * DT, 0.0, 0.0));
        }
        // Global localization moves the belief 4 m in one cycle.
        let out = v.cycle(10.0 * DT, Pose2::new(4.0, 0.0, 0.0));
        assert_eq!(out, FieldVelocity::default());
        let out = v.cycle(11.0 * DT, Pose2::new(4.0 + 0.5 * DT, 0.0, 0.0));
        assert!((out.linear.x - 0.5).abs() < 1e-9, "{out:?}");
    }
}
