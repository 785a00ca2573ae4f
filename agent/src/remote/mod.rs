//! Remote operation of the MSL robot, the robot's side of the cursor (thesis
//! §6.1.2): the Cursor role, actuation under it, the telemetry the robot
//! sends back, the grabber and the heading's running mean.

pub mod cursor;
pub mod cursor_actuation;
pub mod grabber;
pub mod heading_mean;
pub mod msl_telemetry;
