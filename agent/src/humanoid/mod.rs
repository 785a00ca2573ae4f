//! The humanoid, the Portuguese Team's NAO (thesis ch. 5): the body model and
//! its kinematics (§5.1.1.1), camera pose and pose synchronization (§5.2.2,
//! Algorithm 10), the pixel↔ground projection (§5.2.1), camera calibration,
//! the SPL localizer with look-around (§5.2.3), the SPL agent's cycle
//! ([`spl_agent`]), team-message rationing, and remote control of the joints
//! and slot behaviours (§6.2.1), and the agent as its own process against a
//! body over the RTDB ([`humanoid_io`], [`humanoid_controller`]).

pub mod body_model;
pub mod camera_calibration;
pub mod camera_pose;
pub mod ground_overlay;
pub mod humanoid_body;
pub mod humanoid_controller;
pub mod humanoid_io;
pub mod humanoid_remote;
pub mod joint_control;
pub mod kinematics;
pub mod look_around;
pub mod message_budget;
pub mod pose_history;
pub mod projection;
pub mod slot_behaviour;
pub mod slot_executor;
pub mod spl_agent;
pub mod spl_localizer;
pub mod vision_frame;
