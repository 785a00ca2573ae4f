//! The CAMBADA (MSL) agent (thesis ch. 4, cycle of §4.2): [`agent`] runs one
//! cycle through every stage in thesis order; the stages that are the MSL
//! robot's own live here: proprioception, the omni camera's perception and
//! noise model (§4.1, eq. 4.3), dead reckoning and own velocity. The other
//! stages are in their subsystems' folders.

pub mod agent;
pub mod odometry_pose;
pub mod own_velocity;
pub mod perception;
pub mod proprioception;
pub mod vision_noise;
