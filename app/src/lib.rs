//! The Touchline application: the CLI and the eframe basestation.

pub mod station_view;
