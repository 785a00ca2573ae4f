//! The deterministic, seeded simulator that stands in for the robots: the
//! world and its physics, the referee, the sensor models and a simple
//! opposing team, with ground truth beside every belief.

pub mod geometry;
pub mod opponents;
pub mod params;
pub mod perception_figures;
pub mod referee;
pub mod rng;
pub mod sensors;
pub mod truth;
pub mod world;

pub use params::SimParams;
pub use truth::{GroundTruth, TruthRobot};
pub use world::{AWAY_TEAM, HOME_TEAM, Simulator};
pub mod team_match;
pub mod velocity_step;
