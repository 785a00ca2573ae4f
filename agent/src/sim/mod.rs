//! The deterministic, seeded simulator that stands in for the robots: the
//! world and its physics, the referee, the sensor models and a simple
//! opposing team, with ground truth beside every belief.

pub mod ball_flight;
pub mod camera_calibration_scenario;
pub mod camera_render;
pub mod frontal_camera_fit;
pub mod geometry;
pub mod goalkeeper_sensors;
pub mod heading_sensor;
pub mod hidden_offsets;
pub mod humanoid_sim;
pub mod humanoid_vision;
pub mod kick_calibration;
pub mod kicker;
pub mod kidnap;
pub mod laser_scanner;
pub mod lob_scenario;
pub mod localization_comparison;
pub mod match_events;
pub mod mov2d_sweep;
pub mod msl_body;
pub mod opponents;
pub mod params;
pub mod perception_figures;
pub mod pose_sync;
pub mod projection_error;
pub mod referee;
pub mod rng;
pub mod sensors;
pub mod slot_accuracy;
pub mod sonar_lab;
pub mod spl_match;
pub mod statistics;
pub mod truth;
pub mod world;

pub use params::SimParams;
pub use truth::{GroundTruth, TruthRobot};
pub use world::{AWAY_TEAM, HOME_TEAM, Simulator};
pub mod team_match;
pub mod velocity_step;
