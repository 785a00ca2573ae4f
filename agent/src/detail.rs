//! What a robot shows the basestation about how it built this cycle's world
//! model: the inputs and intermediate results behind its shared beliefs, so
//! the station can draw one layer per integration stage (§4.2–§4.5) and a
//! log can replay them. Sent to the station only, at the share rate.

use crate::frames::{Field, Point2, Point3, Robot};
use crate::worldstate::RobotId;
use serde::{Deserialize, Serialize};

/// One obstacle as the robot built it: its visible limits and identity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ObstacleOutline {
    /// Left and right limits of the visible border, field frame.
    pub left: Point2<Field>,
    pub right: Point2<Field>,
    /// Team-mate number, or track id (see [`crate::worldstate::ObstacleRecord`]).
    pub id: u16,
}

/// The world-model layers of one robot for one cycle.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WorldModelDetail {
    pub robot: RobotId,
    /// Agent time of the cycle, s.
    pub agent_time: f64,
    /// Line points the localization used, robot frame: the station projects
    /// them through the robot's shared pose.
    pub line_points: Vec<Point2<Robot>>,
    /// This cycle's raw ball measurements, robot frame.
    pub ball_measurements: Vec<Point2<Robot>>,
    pub obstacles: Vec<ObstacleOutline>,
    /// The airborne ball's predicted trajectory, sampled, field frame; empty
    /// when no ball is flying.
    pub trajectory: Vec<Point3<Field>>,
    /// Where the flying ball is predicted to cross the own goal line.
    pub crossing: Option<Point2<Field>>,
}
