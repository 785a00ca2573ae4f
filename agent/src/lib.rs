//! Touchline's robot software, free of I/O: the worldstate, the agent cycle
//! and the simulator that stands in for the robots. Time is always an input,
//! so every run is reproducible.

pub mod config;
pub mod frames;
pub mod league;
pub mod messages;
pub mod worldstate;
pub mod sim;
