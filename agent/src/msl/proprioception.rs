//! Stage 1, proprioception (thesis §3.3.3.1): the body's own senses.
//! On the wheeled MSL robot this is the odometry, the heading sensor and the
//! barrier of the grabber; the heading is turned into the field frame, whose
//! direction depends on which goal the team defends.

use crate::frames::{Twist2, wrap_angle};
use crate::messages::SensorFrame;
use crate::worldstate::GoalColour;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proprioception {
    /// Displacement since the previous cycle, robot frame.
    pub odometry: Twist2,
    /// Heading sensor in the field frame, rad.
    pub heading: f64,
    pub battery: f32,
    pub ball_in_gap: bool,
    pub fallen: bool,
}

/// Reads the body part of a sensor frame for a team defending `goal`.
pub fn proprioception(frame: &SensorFrame, goal: GoalColour) -> Proprioception {
    // The sensor reads from the blue goal's direction; the field frame's x
    // points at the goal the team attacks.
    let heading = match goal {
        GoalColour::Yellow => frame.heading,
        GoalColour::Blue => wrap_angle(frame.heading + std::f64::consts::PI),
    };
    let odometry = if frame.odometry.is_finite() { frame.odometry } else { Twist2::ZERO };
    Proprioception {
        odometry,
        heading: if heading.is_finite() { heading } else { 0.0 },
        battery: frame.battery,
        ball_in_gap: frame.ball_in_gap,
        fallen: frame.fallen,
    }
}

/// A field-frame heading in the heading sensor's reference (the inverse of
/// the turn [`proprioception`] applies), for feedback to the IMU.
pub fn heading_to_sensor(field_heading: f64, goal: GoalColour) -> f64 {
    match goal {
        GoalColour::Yellow => wrap_angle(field_heading),
        GoalColour::Blue => wrap_angle(field_heading + std::f64::consts::PI),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defending_blue_turns_the_heading_around() {
        let frame = SensorFrame { heading: 0.25, ..Default::default() };
        assert_eq!(proprioception(&frame, GoalColour::Yellow).heading, 0.25);
        let blue = proprioception(&frame, GoalColour::Blue).heading;
        assert!((blue - wrap_angle(0.25 + std::f64::consts::PI)).abs() < 1e-12);
        for goal in [GoalColour::Yellow, GoalColour::Blue] {
            let field = proprioception(&frame, goal).heading;
            assert!((heading_to_sensor(field, goal) - 0.25).abs() < 1e-12);
        }
    }
}
