//! Touchline's robot software, free of I/O: the worldstate, the agent cycle
//! and the simulator that stands in for the robots. Time is always an input,
//! so every run is reproducible.
//!
//! The cycle's stages, in thesis order (§4.2): [`proprioception`],
//! [`perception`], [`localization`], [`own_velocity`], [`ball_filter`] and
//! [`airborne_ball`], [`obstacles`], [`game_state`], [`strategy`], [`roles`],
//! [`behaviours`], [`head`], [`actuation`]; [`agent`] runs them.
//!
//! The humanoid's body and cameras (thesis §5.1.1.1, §5.2): [`body_model`],
//! [`kinematics`], [`camera_pose`], [`pose_history`] and [`projection`],
//! run together each cycle by [`humanoid_body`]; calibrating the cameras:
//! [`camera_calibration`] and [`ground_overlay`].

pub mod actions;
pub mod actuation;
pub mod agent;
pub mod airborne_ball;
pub mod ball_filter;
pub mod ball_trajectory;
pub mod behaviours;
pub mod body_model;
pub mod camera_calibration;
pub mod camera_pose;
pub mod charge_limit;
pub mod coach;
pub mod config;
pub mod cursor;
pub mod cursor_actuation;
pub mod detail;
pub mod distance_map;
pub mod formation;
pub mod frames;
pub mod frontal_ball_distance;
pub mod fuzzing;
pub mod game_state;
pub mod grabber;
pub mod ground_overlay;
pub mod hard_deviation;
pub mod head;
pub mod heading_check;
pub mod heading_mean;
pub mod humanoid_body;
pub mod humanoid_remote;
pub mod joint_control;
pub mod kalman;
pub mod kick_power;
pub mod kinematics;
pub mod league;
pub mod lob_analyzer;
pub mod localization;
pub mod look_around;
pub mod message_budget;
pub mod messages;
pub mod mov2d;
pub mod msl_telemetry;
pub mod obstacle_builder;
pub mod obstacle_selection;
pub mod obstacle_tracker;
pub mod obstacles;
pub mod odometry_pose;
pub mod own_velocity;
pub mod params;
pub mod particle_filter;
pub mod pass_coordination;
pub mod perception;
pub mod polynomial_fit;
pub mod pose_history;
pub mod projection;
pub mod proprioception;
pub mod regression;
pub mod roles;
pub mod shared_obstacles;
pub mod sim;
pub mod slot_behaviour;
pub mod slot_executor;
pub mod sonar;
pub mod spl_agent;
pub mod spl_localizer;
pub mod strategy;
pub mod teammate_identification;
pub mod tribots_localization;
pub mod velocity_regression;
pub mod vision_frame;
pub mod vision_noise;
pub mod walk_primitives;
pub mod worldstate;
