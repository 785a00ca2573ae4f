//! The command line (DESIGN.md "CLI contract"): the GUI by default, and the
//! headless station, agent, simulator, match and render commands, and the
//! tools. Here: the top-level [`Cli`] and its commands, the exit statuses
//! (`Failure`: 2 for bad usage, 1 for a runtime failure) and the helpers the
//! commands share; each subcommand's arguments and run are in its own file.

mod agent;
pub mod calibrate;
mod drive;
mod examples;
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
pub mod vision;

use crate::gui::{ScreenshotRequest, WindowRequest};
use crate::setup::{Setup, SetupError};
use clap::{Parser, Subcommand};
use gui::gui_log;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;
use touchline_net::referee::refbox_link::RefBoxParams;

#[derive(Parser, Debug)]
#[command(
    name = "touchline",
    version,
    about = "Robot-soccer basestation, robot agent and simulator in one binary",
    long_about = "Robot-soccer basestation, robot agent and simulator in one binary.\n\n\
        With no command it opens the basestation window: on the team's robots when they are on the \
        network, or on a simulated match it hosts itself.",
    after_help = "`touchline help COMMAND` shows a command's options and examples.",
    disable_help_subcommand = false
)]
pub struct Cli {
    /// The window's team set-up file (TOML); the built-in demo team otherwise.
    /// Given before a command, it is that command's set-up too.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Where the window records (segment files, merged into match-<start>.mcap
    /// on exit): $TOUCHLINE_LOG_DIR, or touchline/logs in the XDG data directory.
    #[arg(long, value_name = "DIR")]
    log_dir: Option<PathBuf>,
    /// Record nothing (the log player then has no last hour).
    #[arg(long)]
    no_log: bool,
    /// With no robots on the network, host a simulated SPL match (five
    /// NAOs localizing by look-around) on the SPL field instead of the MSL one.
    #[arg(long)]
    spl: bool,
    #[command(flatten)]
    window: WindowShot,
    #[command(subcommand)]
    command: Option<Command>,
}

/// How the real window starts, and its smoke test: the GUI and the windowed station only.
#[derive(clap::Args, Debug, Clone)]
struct WindowShot {
    /// Photograph the window after --screenshot-after seconds, write it to
    /// this PNG file and close.
    #[arg(long, value_name = "FILE")]
    screenshot: Option<PathBuf>,
    /// Seconds the window shows its source before the --screenshot.
    #[arg(long, value_name = "SECONDS", default_value_t = 3.0, requires = "screenshot")]
    screenshot_after: f64,
    /// Start laid out as this preset, not as the window was last left.
    #[arg(long, value_enum)]
    layout: Option<crate::gui::Preset>,
    /// Replay this log (MCAP) from the start.
    #[arg(long, value_name = "FILE")]
    open: Option<PathBuf>,
}

impl WindowShot {
    fn request(&self) -> Result<WindowRequest, Failure> {
        let shot = self
            .screenshot
            .as_ref()
            .map(|out| {
                ScreenshotRequest::new(out.clone(), self.screenshot_after).map_err(|e| Failure::Usage(e.to_string()))
            })
            .transpose()?;
        Ok(WindowRequest { shot, layout: self.layout, open: self.open.clone() })
    }

    fn asked_for(&self) -> bool {
        self.screenshot.is_some() || self.layout.is_some() || self.open.is_some()
    }
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The basestation: the window on the team network, or headless figures.
    ///
    /// Listens on the team's station port for its robots' shared states,
    /// details and telemetry, and sends them team control, the coach's
    /// duties, the referee's calls and the operator's commands, signed with
    /// the team key.
    #[command(after_help = examples::STATION)]
    Station(station::StationArgs),
    /// A headless robot agent between its body and the team network.
    ///
    /// It reads its body's sensor frames from the local RTDB (shared memory,
    /// served by `touchline sim` or a robot's body process), runs the agent's
    /// cycle, and talks to its team mates and the station on the team network.
    #[command(after_help = examples::AGENT)]
    Agent(agent::AgentArgs),
    /// Starts the robots' agents and restarts a dead or hung one.
    ///
    /// The monitor of thesis §3.2.1.2: it runs one agent process per robot,
    /// watches their heartbeats, restarts an agent that died or hung, and
    /// prints its events as JSON lines.
    #[command(after_help = examples::MONITOR)]
    Monitor(monitor::MonitorArgs),
    /// The simulator, serving the team's robot bodies in real time.
    ///
    /// It serves each configured robot's sensor frames on the local RTDB and
    /// takes its actuator commands, as a real body would.
    #[command(after_help = examples::SIM)]
    Sim(sim::SimArgs),
    /// A whole match in one process, as fast as it runs, with figures.
    ///
    /// The simulator and the home team in one process: a plain match with
    /// the world-model accuracy figures, or a scripted scenario.
    #[command(after_help = examples::MATCH)]
    Match(r#match::MatchArgs),
    /// Load test: many robots sending to one station while its UI draws.
    ///
    /// Issue 8's load test, over loopback: messages, CPU and frame time
    /// (assets/station/load_test.toml).
    #[command(after_help = examples::LOAD)]
    Load(load::LoadArgs),
    /// Referee protocol tools: decode, capture, serve.
    Referee {
        #[command(subcommand)]
        action: referee::RefereeAction,
    },
    /// The sonar lab (thesis §4.6.2.1): a scenario or the table.
    #[command(after_help = examples::SONAR)]
    Sonar(sonar::SonarArgs),
    /// Drive one robot with the cursor from the command line.
    ///
    /// The cursor without its window (thesis §6.1.2): signed cursor commands
    /// to one robot for a while, then none, so that the robot's dead-man stop
    /// halts it; measured from its telemetry. It uses its own socket, so it
    /// works beside a running station.
    #[command(after_help = examples::DRIVE)]
    Drive(drive::DriveArgs),
    /// Kicker tools (thesis §6.1.4–6.1.5).
    Kick {
        #[command(subcommand)]
        action: kick::KickAction,
    },
    /// Camera calibration of a simulated NAO (thesis §5.2.1.2).
    #[command(after_help = examples::CALIBRATE)]
    Calibrate(calibrate::CalibrateArgs),
    /// Match-log tools: info, recover, clip, export, figures.
    Log {
        #[command(subcommand)]
        action: log::LogAction,
    },
    /// Offscreen render of a panel to a PNG file.
    ///
    /// A panel of a running embedded match, or of a tool, drawn offscreen.
    #[command(after_help = examples::RENDER)]
    Render(render::RenderArgs),
    /// The NAO vision process on image files.
    ///
    /// Line, obstacle, ball and goal-post pixels of each image, one line an
    /// image, through a colour table or the automatic first table made from
    /// the image itself. With --mask, one more last line: the pooled score.
    #[command(after_help = examples::VISION)]
    Vision(vision::VisionArgs),
}

impl Command {
    /// The team set-up file the command was given, if it takes one.
    fn team_file(&self) -> Option<Option<&Path>> {
        match self {
            Command::Station(a) => Some(a.config.as_deref()),
            Command::Agent(a) => Some(a.config.as_deref()),
            Command::Monitor(a) => Some(a.config.as_deref()),
            Command::Sim(a) => Some(a.config.as_deref()),
            Command::Match(a) => Some(a.config.as_deref()),
            Command::Load(a) => Some(a.config.as_deref()),
            Command::Drive(a) => Some(a.config.as_deref()),
            Command::Kick { action } => Some(action.team_file()),
            Command::Render(a) => Some(a.config.as_deref()),
            Command::Referee { .. }
            | Command::Sonar(_)
            | Command::Calibrate(_)
            | Command::Log { .. }
            | Command::Vision(_) => None,
        }
    }

    fn name(&self) -> &'static str {
        match self {
            Command::Station(_) => "station",
            Command::Agent(_) => "agent",
            Command::Monitor(_) => "monitor",
            Command::Sim(_) => "sim",
            Command::Match(_) => "match",
            Command::Load(_) => "load",
            Command::Referee { .. } => "referee",
            Command::Sonar(_) => "sonar",
            Command::Drive(_) => "drive",
            Command::Kick { .. } => "kick",
            Command::Calibrate(_) => "calibrate",
            Command::Log { .. } => "log",
            Command::Render(_) => "render",
            Command::Vision(_) => "vision",
        }
    }
}

/// The built-in SPL field (`assets/leagues/spl.toml`).
fn spl_profile() -> anyhow::Result<std::sync::Arc<touchline_agent::league::LeagueProfile>> {
    let p = touchline_agent::league::LeagueProfile::from_toml(
        crate::runtime::match_run::BUILTIN_SPL_LEAGUE,
        "assets/leagues/spl.toml",
    )?;
    Ok(std::sync::Arc::new(p))
}

/// `--league` of the robot-side commands: which robots the process is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum LeagueArg {
    /// Wheeled robots (CAMBADA's).
    Msl,
    /// NAO humanoids; the team file's league when it is a humanoid league
    /// (SPL or HSL), the built-in SPL otherwise.
    Spl,
}

impl LeagueArg {
    /// The league asked for, or the team file's when none is.
    fn or_team(arg: Option<LeagueArg>, setup: &Setup) -> LeagueArg {
        arg.unwrap_or(if setup.profile.league.is_humanoid() { LeagueArg::Spl } else { LeagueArg::Msl })
    }
}

/// The humanoid league of a `--league spl` process: the team file's when
/// it is one, the built-in SPL otherwise.
fn humanoid_profile(setup: &Setup) -> anyhow::Result<std::sync::Arc<touchline_agent::league::LeagueProfile>> {
    if setup.profile.league.is_humanoid() { Ok(setup.profile.clone()) } else { spl_profile() }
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
    if cli.window.asked_for() && cli.command.is_some() {
        let what = if cli.window.screenshot.is_some() {
            "--screenshot is for the GUI: touchline --screenshot F, or touchline station --screenshot F"
        } else {
            "--layout and --open are for the GUI: touchline --layout drive, or touchline station --open F"
        };
        return Err(Failure::Usage(what.into()));
    }
    let shot = cli.window.request()?;
    let Some(command) = cli.command else {
        let setup = Setup::load(cli.config.as_deref())?;
        let open_gui_log = || gui_log(cli.log_dir.as_deref(), cli.no_log);
        return gui::run(&setup, cli.spl, open_gui_log, shot);
    };
    if cli.log_dir.is_some() || cli.no_log || cli.spl {
        return Err(Failure::Usage(format!(
            "--log-dir, --no-log and --spl before a command are the window's; `{}` takes its own options \
             (touchline help {})",
            command.name(),
            command.name()
        )));
    }
    // The team set-up: the command's own --config, or one given before it.
    let team_file = match command.team_file() {
        Some(Some(_)) if cli.config.is_some() => {
            return Err(Failure::Usage("--config given twice, before and after the command".into()));
        }
        Some(own) => own.map(Path::to_path_buf).or(cli.config.clone()),
        None if command_takes_own_config(&command) => None,
        // Scripts give every command the team's set-up; say it is unused.
        None if cli.config.is_some() => {
            eprintln!("touchline: note: `{}` takes no team set-up; --config is ignored", command.name());
            None
        }
        None => None,
    };
    match command {
        Command::Sonar(args) => {
            let lab = args.config.as_deref().or(cli.config.as_deref());
            println!("{}", sonar::run(&args, lab)?)
        }
        Command::Log { action } => println!("{}", log::run(&action)?),
        Command::Calibrate(args) => println!("{}", calibrate::run(&args)?),
        Command::Vision(args) => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            for line in vision::run(&args)? {
                // A reader that stopped reading (`| head -1`) ends the listing, not in a panic.
                if writeln!(out, "{line}").is_err() {
                    break;
                }
            }
        }
        Command::Referee { action } => referee::run(action)?,
        command => {
            let setup = Setup::load(team_file.as_deref())?;
            match command {
                Command::Station(args) => {
                    let shot = args.window.request()?;
                    let no_log = args.no_log;
                    station::run(args, &setup, || gui_log(None, no_log), shot)?
                }
                Command::Monitor(args) => monitor::run(args, &setup, team_file.clone())?,
                Command::Agent(args) => agent::run(args, &setup)?,
                Command::Sim(args) => sim::run(args, &setup)?,
                Command::Load(args) => load::run(args, &setup)?,
                Command::Match(args) => r#match::run(args, &setup)?,
                Command::Drive(args) => drive::run(args, &setup)?,
                Command::Kick { action } => {
                    let lab = crate::tools::KickLab::new(&setup.profile, &setup.sim)?;
                    println!("{}", kick::run(&action, lab)?);
                }
                Command::Render(args) => render::run(args, &setup)?,
                Command::Sonar(_)
                | Command::Log { .. }
                | Command::Calibrate(_)
                | Command::Referee { .. }
                | Command::Vision(_) => {
                    unreachable!("handled above")
                }
            }
        }
    }
    Ok(())
}

/// `sonar` has its own `--config`: the sonar lab file.
fn command_takes_own_config(command: &Command) -> bool {
    matches!(command, Command::Sonar(_))
}
