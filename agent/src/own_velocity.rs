//! Stage 4, own velocity: ego-motion from the pose history (thesis §4.2,
//! after Lauer), by a least-squares line through the recent poses.

use crate::frames::{Pose2, Vec2, wrap_angle};
use crate::params::OwnVelocityParams;
use crate::regression::slope;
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

    #[test]
    fn constant_motion_gives_its_velocity() {
        let mut v = OwnVelocity::new(OwnVelocityParams { window: 5 });
        let mut out = FieldVelocity::default();
        for k in 0..10 {
            let t = k as f64 * 0.04;
            out = v.cycle(t, Pose2::new(1.0 * t, -0.5 * t, 3.0 + 0.5 * t));
        }
        assert!((out.linear.x - 1.0).abs() < 1e-9 && (out.linear.y + 0.5).abs() < 1e-9);
        assert!((out.angular - 0.5).abs() < 1e-9, "{}", out.angular);
    }
}
