//! What an MSL robot tells the cursor about its body (thesis §6.1.2: the
//! batteries, the orientation sensors, the odometry, the kicker's power and
//! readiness, the barrier; §6.1.2.1: the grabber arms' raw positions), and
//! the state of its Cursor role, so that the operator can see a command
//! arrive and measure how long it took.

use crate::frames::Twist2;
use crate::messages::{BatteryReading, CursorApplied, KickerReading};
use crate::msl::odometry_pose::OdometryPose;
use crate::remote::grabber::GrabberReading;
use crate::worldstate::RobotId;
use serde::{Deserialize, Serialize};

/// At most this many batteries travel in a telemetry message or a sensor frame.
pub const MAX_BATTERIES: usize = 3;

/// The Cursor role as the robot runs it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CursorState {
    /// Fresh cursor commands steer the robot (its own roles are set aside).
    pub active: bool,
    /// The dead-man stop holds the robot: the commands stopped coming.
    pub deadman: bool,
    /// The newest strike or slot request taken.
    pub request: u32,
    /// Cursor commands the robot has taken (signed, from its station).
    pub commands: u32,
    /// The velocity the robot asks of its body, robot frame.
    pub commanded: Twist2,
    /// The newest cursor command its body applied.
    pub applied: Option<CursorApplied>,
}

/// One telemetry message, robot to station.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MslTelemetry {
    pub robot: RobotId,
    /// Body clock of the frame it describes, s.
    pub time: f64,
    pub batteries: Vec<BatteryReading>,
    /// The raw electronic compass, rad.
    pub compass: f64,
    /// The IMU's yaw, rad.
    pub imu_yaw: f64,
    /// Wheel odometry summed since the agent started, in the frame it started in.
    pub odometry: OdometryPose,
    /// The velocity the wheels measured over the last frame, robot frame.
    pub velocity: Twist2,
    pub kicker: KickerReading,
    pub grabber: GrabberReading,
    pub cursor: CursorState,
}
