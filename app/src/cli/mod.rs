//! The command line (DESIGN.md "CLI contract"): the GUI by default, and the
//! headless station, agent, simulator, match and render commands, and the
//! tools. Here: the top-level [`Cli`] and its commands, the exit statuses
//! (`Failure`: 2 for bad usage, 1 for a runtime failure) and the helpers the
//! commands share; each subcommand's arguments and run are in its own file.

mod agent;
pub mod calibrate;
mod drive;
mod gui;
pub mod kick;
mod load;
pub mod log;
mod r#match;
mod monitor;
mod referee;
mod render;
mod sim;
pub mod sonar;
mod station;

use crate::gui::ScreenshotRequest;
use crate::setup::{Setup, SetupError};
use clap::{Parser, Subcommand};
use gui::gui_log;
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;
use touchline_net::referee::refbox_link::RefBoxParams;

#[derive(Parser, Debug)]
#[command(name = "touchline", version, about = "Robot-soccer basestation, robot agent and simulator in one binary")]
pub struct Cli {
    /// Team set-up file (TOML); the built-in demo team otherwise. For
    /// `sonar`, the sonar lab file (the built-in assets/sonar/lab.toml otherwise).
    #[arg(long, global = true)]
    config: Option<PathBuf>,
    /// Where the GUI records (segment files, merged into match-<start>.mcap
    /// on exit): $TOUCHLINE_LOG_DIR, or touchline/logs in the XDG data directory.
    #[arg(long, value_name = "DIR")]
    log_dir: Option<PathBuf>,
    /// Record nothing (the GUI's log player then has no last hour).
    #[arg(long)]
    no_log: bool,
    /// With no robots on the network, host a simulated SPL match (five
    /// NAOs localizing by look-around) on the SPL field instead of the MSL one.
    #[arg(long)]
    spl: bool,
    /// Where the GUI opens: photograph the window after --screenshot-after
    /// seconds, write it to this PNG file and close (a smoke test of the real window).
    #[arg(long, global = true, value_name = "FILE")]
    screenshot: Option<PathBuf>,
    /// Seconds the window shows its source before the --screenshot.
    #[arg(long, global = true, value_name = "SECONDS", default_value_t = 3.0)]
    screenshot_after: f64,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The basestation: the GUI on the team network, or headless figures.
    Station(station::StationArgs),
    /// A headless robot agent between its body and the team network.
    Agent(agent::AgentArgs),
    /// The monitor (thesis §3.2.1.2): starts the robots' agents, restarts a
    /// dead or hung one, and prints its events as JSON lines.
    Monitor(monitor::MonitorArgs),
    /// The simulator, serving the configured robots' bodies in real time.
    Sim(sim::SimArgs),
    /// Simulator and team in one process, as fast as it runs.
    Match(r#match::MatchArgs),
    /// Load test (issue 8): robots sending to one station over loopback
    /// while its UI draws; messages, CPU and frame time (assets/station/load_test.toml).
    Load(load::LoadArgs),
    /// Referee protocol tools.
    Referee {
        #[command(subcommand)]
        action: referee::RefereeAction,
    },
    /// The sonar analysis tool (thesis §4.6.2.1): a scenario or the table.
    Sonar(sonar::SonarArgs),
    /// The cursor without its window (thesis §6.1.2): drive one robot with
    /// signed cursor commands for a while, then stop sending (the robot's
    /// dead-man stop halts it), and measure from its telemetry.
    Drive(drive::DriveArgs),
    /// Kicker tools (thesis §6.1.4–6.1.5).
    Kick {
        #[command(subcommand)]
        action: kick::KickAction,
    },
    /// Automatic camera calibration of a simulated NAO (thesis §5.2.1.2).
    Calibrate(calibrate::CalibrateArgs),
    /// Match-log tools: info, recover, figures.
    Log {
        #[command(subcommand)]
        action: log::LogAction,
    },
    /// Offscreen render of a panel of a running embedded match, or of a tool.
    Render(render::RenderArgs),
}

/// The built-in SPL field (`assets/leagues/spl.toml`).
fn spl_profile() -> anyhow::Result<std::sync::Arc<touchline_agent::league::LeagueProfile>> {
    let p = touchline_agent::league::LeagueProfile::from_toml(
        crate::runtime::match_run::BUILTIN_SPL_LEAGUE,
        "assets/leagues/spl.toml",
    )?;
    Ok(std::sync::Arc::new(p))
}

/// Exit statuses of DESIGN.md: 2 for bad usage or configuration, 1 for a runtime failure.
enum Failure {
    Usage(String),
    Runtime(anyhow::Error),
}

impl From<SetupError> for Failure {
    fn from(e: SetupError) -> Self {
        Failure::Usage(e.to_string())
    }
}
impl From<crate::tools::ToolError> for Failure {
    fn from(e: crate::tools::ToolError) -> Self {
        match e {
            crate::tools::ToolError::Usage(m) => Failure::Usage(m),
            crate::tools::ToolError::Runtime(e) => Failure::Runtime(e),
        }
    }
}
impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::Runtime(e)
    }
}
impl From<touchline_net::rtdb::RtdbError> for Failure {
    fn from(e: touchline_net::rtdb::RtdbError) -> Self {
        Failure::Runtime(e.into())
    }
}
impl From<std::io::Error> for Failure {
    fn from(e: std::io::Error) -> Self {
        Failure::Runtime(e.into())
    }
}

pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { ExitCode::from(2) } else { ExitCode::SUCCESS };
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(msg)) => {
            eprintln!("touchline: {msg}");
            ExitCode::from(2)
        }
        Err(Failure::Runtime(e)) => {
            eprintln!("touchline: {e:#}");
            ExitCode::from(1)
        }
    }
}

fn seconds(s: Option<f64>) -> Result<Option<Duration>, Failure> {
    match s {
        None => Ok(None),
        Some(v) if v.is_finite() && v >= 0.0 => Ok(Some(Duration::from_secs_f64(v))),
        Some(v) => Err(Failure::Usage(format!("--seconds must be a non-negative number, got {v}"))),
    }
}

/// The RefBox parameters, with the server `addr` when one is given
/// ("" keeps refbox.toml's).
fn refbox_params(addr: &str) -> Result<RefBoxParams, Failure> {
    let mut params = RefBoxParams::builtin();
    if !addr.is_empty() {
        params.client.server = addr.parse().map_err(|e| Failure::Usage(format!("--refbox {addr:?}: {e}")))?;
    }
    Ok(params)
}

fn print_json<T: Serialize>(value: &T) -> Result<(), Failure> {
    println!("{}", serde_json::to_string(value).map_err(anyhow::Error::from)?);
    Ok(())
}

fn run(cli: Cli) -> Result<(), Failure> {
    let shot = match &cli.screenshot {
        Some(out) => {
            Some(ScreenshotRequest::new(out.clone(), cli.screenshot_after).map_err(|e| Failure::Usage(e.to_string()))?)
        }
        None => None,
    };
    if shot.is_some()
        && !matches!(cli.command, None | Some(Command::Station(station::StationArgs { headless: false, .. })))
    {
        return Err(Failure::Usage(
            "--screenshot is for the GUI: touchline, or touchline station without --headless".into(),
        ));
    }
    // The sonar lab takes `--config` for its lab file, not a team set-up.
    if let Some(Command::Sonar(args)) = &cli.command {
        println!("{}", sonar::run(args, cli.config.as_deref())?);
        return Ok(());
    }
    // The log tools need no team set-up.
    if let Some(Command::Log { action }) = &cli.command {
        println!("{}", log::run(action)?);
        return Ok(());
    }
    // Nor does the camera calibration.
    if let Some(Command::Calibrate(args)) = &cli.command {
        println!("{}", calibrate::run(args)?);
        return Ok(());
    }
    let setup = Setup::load(cli.config.as_deref())?;
    let open_gui_log = || gui_log(cli.log_dir.as_deref(), cli.no_log);
    match cli.command {
        None => gui::run(&setup, cli.spl, open_gui_log, shot)?,
        Some(Command::Station(args)) => station::run(args, &setup, open_gui_log, shot)?,
        Some(Command::Monitor(args)) => monitor::run(args, &setup, cli.config.clone())?,
        Some(Command::Agent(args)) => agent::run(args, &setup)?,
        Some(Command::Sim(args)) => sim::run(args, &setup)?,
        Some(Command::Load(args)) => load::run(args, &setup)?,
        Some(Command::Match(args)) => r#match::run(args, &setup)?,
        Some(Command::Referee { action }) => referee::run(action)?,
        // Handled above, before the set-up is loaded.
        Some(Command::Sonar(args)) => println!("{}", sonar::run(&args, cli.config.as_deref())?),
        Some(Command::Log { action }) => println!("{}", log::run(&action)?),
        Some(Command::Calibrate(args)) => println!("{}", calibrate::run(&args)?),
        Some(Command::Drive(args)) => drive::run(args, &setup)?,
        Some(Command::Kick { action }) => {
            let lab = crate::tools::KickLab::new(&setup.profile, &setup.sim)?;
            println!("{}", kick::run(&action, lab)?);
        }
        Some(Command::Render(args)) => render::run(args, &setup)?,
    }
    Ok(())
}
