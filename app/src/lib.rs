//! The Touchline application: the CLI, the eframe basestation, and the
//! real-time loops of the headless station, agent and simulator.
//!
//! - [`cli`]: the command line, one file per subcommand.
//! - [`gui`]: the eframe basestation and its panels and tools.
//! - [`station`]: the station on the team network, its view, log and load test.
//! - [`remote`]: team control and the headless cursor.
//! - [`referee`]: the MSL RefBox and SPL GameController, both sides.
//! - [`runtime`]: the agent, simulator, monitor and embedded-match loops.
//! - [`log`]: the log player.
//! - [`setup`], [`tools`], [`fuzzing`]: the configuration, the tools' shared
//!   assets, and the fuzz entry points.

pub mod cli;
pub mod fuzzing;
pub mod gui;
pub mod log;
pub mod referee;
pub mod remote;
pub mod runtime;
pub mod setup;
pub mod station;
pub mod tools;

/// When the process started, as near as the application can tell: the
/// start-up figures (the window's first frame) count from here.
pub fn started() -> std::time::Instant {
    static STARTED: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    *STARTED.get_or_init(std::time::Instant::now)
}
