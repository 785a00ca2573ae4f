//! The Touchline application: the CLI and the eframe basestation.

pub mod gui;
pub mod station_view;
