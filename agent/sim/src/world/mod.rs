//! The simulated world (DESIGN.md "The simulator"): a deterministic 2D world
//! with a 3D ball that flies, friction and collisions; wheeled MSL bodies
//! with batteries, kicker and grabber; NAO-like humanoid bodies; a simple
//! opposing team; and the referee that runs the game.

pub mod ball_flight;
pub mod humanoid_sim;
pub mod kicker;
pub mod msl_body;
pub mod opponents;
pub mod referee;
pub mod simulator;
