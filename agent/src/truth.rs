//! Ground truth of the simulated world, kept beside the agents' beliefs so
//! that accuracy is measured rather than guessed.

use crate::frames::{Field, Point2, Pose2, Vec2};
use crate::worldstate::{RobotId, TeamColour};
use serde::{Deserialize, Serialize};

/// One simulated robot as it really is.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TruthRobot {
    pub team: TeamColour,
    pub id: RobotId,
    /// In the world frame, which is the field frame of the team that defends
    /// the yellow goal (x towards the blue goal).
    pub pose: Pose2,
    pub velocity: Vec2<Field>,
}

/// The whole simulated world at one instant.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// Simulator time, s.
    pub time: f64,
    pub robots: Vec<TruthRobot>,
    /// World frame.
    pub ball: Point2<Field>,
    pub ball_velocity: Vec2<Field>,
    /// Height of the ball's bottom above the ground, m.
    pub ball_height: f64,
}

impl GroundTruth {
    pub fn robot(&self, team: TeamColour, id: RobotId) -> Option<&TruthRobot> {
        self.robots.iter().find(|r| r.team == team && r.id == id)
    }
}
