//! Dead reckoning from the wheel odometry (thesis §4.4: the odometry each
//! frame is a displacement in the robot frame): the displacements summed
//! into a pose in the frame the robot started in, as the cursor shows it
//! (§6.1.2, "the values of the odometry in each component XX, YY and
//! angular"). The angle is summed unwrapped, so that turns can be counted.

use crate::frames::Twist2;
use serde::{Deserialize, Serialize};

/// The odometry's pose: metres and radians in the starting frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct OdometryPose {
    pub x: f64,
    pub y: f64,
    /// Summed turn, rad, not wrapped.
    pub theta: f64,
}

impl OdometryPose {
    /// Adds one frame's displacement, robot frame: the translation is taken
    /// along the mid-step heading, which is exact for a constant turn rate
    /// to second order.
    pub fn add(&mut self, step: Twist2) {
        if !step.is_finite() {
            return;
        }
        let mid = self.theta + step.omega / 2.0;
        let (s, c) = mid.sin_cos();
        self.x += c * step.vx - s * step.vy;
        self.y += s * step.vx + c * step.vy;
        self.theta += step.omega;
    }

    /// Distance from the start, m.
    pub fn distance(&self) -> f64 {
        self.x.hypot(self.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn straight_steps_add_up_and_a_turn_bends_them() {
        let mut p = OdometryPose::default();
        for _ in 0..10 {
            p.add(Twist2 { vx: 0.1, vy: 0.0, omega: 0.0 });
        }
        assert!((p.x - 1.0).abs() < 1e-12 && p.y.abs() < 1e-12);
        // A quarter turn on the spot, then "forward" is +y.
        p.add(Twist2 { vx: 0.0, vy: 0.0, omega: PI / 2.0 });
        p.add(Twist2 { vx: 0.5, vy: 0.0, omega: 0.0 });
        assert!((p.x - 1.0).abs() < 1e-9 && (p.y - 0.5).abs() < 1e-9);
        // Sideways (robot y) is now −x.
        p.add(Twist2 { vx: 0.0, vy: 0.25, omega: 0.0 });
        assert!((p.x - 0.75).abs() < 1e-9);
        assert!((p.distance() - 0.75f64.hypot(0.5)).abs() < 1e-9);
    }

    #[test]
    fn a_circle_driven_in_small_steps_closes_and_its_turn_is_counted() {
        let mut p = OdometryPose::default();
        let n = 200;
        let turn = 2.0 * PI / f64::from(n);
        for _ in 0..n {
            p.add(Twist2 { vx: 0.05, vy: 0.0, omega: turn });
        }
        assert!(p.distance() < 1e-6, "{p:?}");
        assert!((p.theta - 2.0 * PI).abs() < 1e-9);
        p.add(Twist2 { vx: f64::NAN, vy: 0.0, omega: 0.0 });
        assert!(p.x.is_finite());
    }
}
