//! The Touchline application: the CLI, the eframe basestation, and the
//! real-time loops of the headless station, agent and simulator.

pub mod agent_heartbeat;
pub mod body_stop;
pub mod calibrate_cli;
pub mod cli;
pub mod cpu_clock;
pub mod drive;
pub mod embedded;
pub mod fuzzing;
pub mod gamecontroller_agent;
pub mod gui;
pub mod kick_cli;
pub mod load_test;
pub mod log_cli;
pub mod log_player;
pub mod log_replay;
pub mod manual_referee;
pub mod match_run;
pub mod monitor;
pub mod monitor_params;
pub mod refbox_sim;
pub mod refbox_station;
pub mod referee;
pub mod referee_figures;
pub mod referee_serve;
pub mod runtime;
pub mod setup;
pub mod sonar_cli;
pub mod spl_embedded;
pub mod spl_referee;
pub mod station;
pub mod station_log;
pub mod station_view;
pub mod team_control;
pub mod team_message_meter;
pub mod tools;
