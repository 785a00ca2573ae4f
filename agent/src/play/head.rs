//! Stage 11, head control (thesis §5.1.1.1): where the robot's directed
//! camera should look. The MSL robot's omni camera sees all round, so the
//! only directed sensor is the frontal camera; it follows the ball, or looks
//! ahead when the ball is unknown.

use crate::frames::{Point2, Robot};
use crate::worldstate::BallRecord;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeadCommand {
    /// Gaze target relative to the robot.
    pub look_at: Point2<Robot>,
    pub tracking_ball: bool,
}

/// Distance of the default gaze point straight ahead, m.
const LOOK_AHEAD: f64 = 2.0;

pub fn head_control(ball: &BallRecord) -> HeadCommand {
    if ball.visible {
        HeadCommand { look_at: ball.relative, tracking_ball: true }
    } else {
        HeadCommand { look_at: Point2::new(LOOK_AHEAD, 0.0), tracking_ball: false }
    }
}
