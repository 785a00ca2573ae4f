//! The deterministic, seeded simulator that stands in for the robots.

pub mod truth;

pub use truth::{GroundTruth, TruthRobot};
