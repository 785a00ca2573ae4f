//! The Touchline application: the CLI, the eframe basestation, and the
//! real-time loops of the headless station, agent and simulator.

pub mod cli;
pub mod embedded;
pub mod gui;
pub mod kick_cli;
pub mod match_run;
pub mod referee;
pub mod runtime;
pub mod setup;
pub mod sonar_cli;
pub mod station;
pub mod station_view;
pub mod tools;
