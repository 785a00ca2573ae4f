//! The command line: the GUI by default, and the headless station, agent,
//! simulator, match and render commands (DESIGN.md "CLI contract").

use crate::embedded::{EmbeddedMatch, LiveStation};
use crate::gamecontroller_agent::{GameControllerAgent, SplIdentity, default_listen};
use crate::gui::{
    FieldLayers, ScreenshotRequest, ViewSource, render_basestation_png, run_gui, run_gui_with_screenshot,
};
use crate::match_run::{run_kidnap_match, run_lob, run_match, run_spl_match};
use crate::refbox_sim::SimRefBox;
use crate::refbox_station::{RefBoxStation, run_headless_with_refbox};
use crate::referee::decode_packet;
use crate::referee_serve::{BUILTIN_MSL_SCRIPT, MslServe, fast_gamecontroller, parse_msl_script, serve_msl, serve_spl};
use crate::runtime::{SimReferee, StopWhen, TeamLinks, run_agent_with, run_sim_with};
use crate::setup::{Setup, SetupError};
use crate::spl_embedded::SplEmbedded;
use crate::station::{Station, run_headless};
use crate::station_log::StationLog;
use clap::{Parser, Subcommand, ValueEnum};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;
use touchline_agent::agent::Agent;
use touchline_agent::sim::Simulator;
use touchline_net::gamecontroller_link::GameControllerParams;
use touchline_net::log_recorder::RecorderParams;
use touchline_net::netem::NetemParams;
use touchline_net::refbox_link::RefBoxParams;
use touchline_net::team::TeamSocket;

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
    Station {
        #[arg(long)]
        headless: bool,
        /// Listen this long, then exit (headless).
        #[arg(long)]
        seconds: Option<f64>,
        /// Print one JSON object when done (headless).
        #[arg(long)]
        json: bool,
        /// Be the MSL RefBox's client: relay its calls to the robots and
        /// send it the team's world state, with the GUI or headless
        /// (default port from assets/referee/refbox.toml).
        #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "")]
        refbox: Option<String>,
        /// Record everything received and sent into DIR (segment files; merged
        /// into match-<start>.mcap there on a normal exit).
        #[arg(long, value_name = "DIR")]
        log_dir: Option<PathBuf>,
        /// Inject network faults into this process's team-network sends,
        /// e.g. `loss=30%,delay=50,jitter=20,reorder=10%,duplicate=5%`.
        #[arg(long, value_name = "FAULTS")]
        netem: Option<NetemParams>,
    },
    /// A headless robot agent between its body and the team network.
    Agent {
        #[arg(long)]
        robot: u8,
        #[arg(long)]
        seconds: Option<f64>,
        #[arg(long)]
        json: bool,
        /// Read the SPL GameController's control packets here (default: the
        /// listener port of gamecontroller.toml plus the robot number).
        #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "")]
        gamecontroller: Option<String>,
        /// Inject network faults into this process's team-network sends,
        /// e.g. `loss=30%,delay=50,jitter=20,reorder=10%,duplicate=5%`.
        #[arg(long, value_name = "FAULTS")]
        netem: Option<NetemParams>,
        /// Resume localization from this pose (field frame, m, m, rad): the
        /// monitor hands a restarted agent its last shared pose.
        #[arg(long, value_name = "X,Y,HEADING", hide = true, allow_hyphen_values = true)]
        resume_pose: Option<String>,
    },
    /// The monitor (thesis §3.2.1.2): starts the robots' agents, restarts a
    /// dead or hung one, and prints its events as JSON lines.
    Monitor {
        /// The robots whose agents to run, e.g. `1,2,3`.
        #[arg(long, value_name = "LIST")]
        robots: String,
        /// Monitor parameters (TOML); the built-in assets/monitor/monitor.toml otherwise.
        #[arg(long, value_name = "FILE")]
        params: Option<PathBuf>,
        /// Supervise this long, then stop the agents and exit.
        #[arg(long)]
        seconds: Option<f64>,
        /// Events and the closing report as JSON lines.
        #[arg(long)]
        json: bool,
        /// Handed to every agent: network faults to inject into its sends.
        #[arg(long, value_name = "FAULTS")]
        netem: Option<String>,
    },
    /// The simulator, serving the configured robots' bodies in real time.
    Sim {
        #[arg(long)]
        seconds: Option<f64>,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long)]
        json: bool,
        /// Let the MSL RefBox at ADDR call the simulated game.
        #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "")]
        refbox: Option<String>,
        /// Inject network faults into the RefBox link, the simulator's only
        /// network connection (needs --refbox); TCP turns loss into
        /// retransmission waits, e.g. `loss=30%,delay=50,jitter=20`.
        #[arg(long, value_name = "FAULTS", requires = "refbox")]
        netem: Option<NetemParams>,
    },
    /// Simulator and team in one process, as fast as it runs.
    Match {
        #[arg(long, value_enum, default_value_t = LeagueArg::Msl)]
        league: LeagueArg,
        #[arg(long, default_value_t = 60.0)]
        seconds: f64,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// A scripted test of one world-model capability instead of a plain match.
        #[arg(long, value_enum, default_value_t = ScenarioArg::Match)]
        scenario: ScenarioArg,
        #[arg(long)]
        json: bool,
    },
    /// Load test (issue 8): robots sending to one station over loopback
    /// while its UI draws; messages, CPU and frame time (assets/station/load_test.toml).
    Load {
        #[arg(long)]
        robots: Option<u8>,
        /// Shared states (each followed by a detail) per robot per second.
        #[arg(long)]
        rate: Option<f64>,
        #[arg(long)]
        seconds: Option<f64>,
        /// Ingest without drawing the UI.
        #[arg(long)]
        no_ui: bool,
        /// Faults on the robots' sends, as for `station --netem`.
        #[arg(long, value_name = "FAULTS")]
        netem: Option<NetemParams>,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long)]
        json: bool,
    },
    /// Referee protocol tools.
    Referee {
        #[command(subcommand)]
        action: RefereeAction,
    },
    /// The sonar analysis tool (thesis §4.6.2.1): a scenario or the table.
    Sonar(crate::sonar_cli::SonarArgs),
    /// The cursor without its window (thesis §6.1.2): drive one robot with
    /// signed cursor commands for a while, then stop sending (the robot's
    /// dead-man stop halts it), and measure from its telemetry.
    Drive {
        #[arg(long)]
        robot: u8,
        /// Forward speed, m/s.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        vx: f64,
        /// Leftward speed, m/s.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        vy: f64,
        /// Counter-clockwise rate, rad/s.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        omega: f64,
        #[arg(long, default_value_t = 1.0)]
        seconds: f64,
        /// Sign with this key (hex) instead of the team config's.
        #[arg(long)]
        key: Option<String>,
        /// Print the figures as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Kicker tools (thesis §6.1.4–6.1.5).
    Kick {
        #[command(subcommand)]
        action: crate::kick_cli::KickAction,
    },
    /// Automatic camera calibration of a simulated NAO (thesis §5.2.1.2).
    Calibrate(crate::calibrate_cli::CalibrateArgs),
    /// Match-log tools: info, recover, figures.
    Log {
        #[command(subcommand)]
        action: crate::log_cli::LogAction,
    },
    /// Offscreen render of a panel of a running embedded match, or of a tool.
    Render {
        #[arg(long, value_enum)]
        panel: PanelArg,
        #[arg(long)]
        out: PathBuf,
        /// Let the embedded match play this long first, s.
        #[arg(long, default_value_t = 4.0)]
        warmup: f64,
        #[arg(long, default_value_t = 1280)]
        width: u32,
        #[arg(long, default_value_t = 800)]
        height: u32,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The basestation on a hosted SPL match instead of the MSL one.
        #[arg(long)]
        spl: bool,
    },
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum LeagueArg {
    Msl,
    Spl,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum RefereeLeague {
    Msl,
    Spl,
}

#[derive(Subcommand, Debug)]
enum RefereeAction {
    /// Decode a captured SPL GameController packet (version 18 control, or a
    /// version 4 return packet).
    Decode {
        file: PathBuf,
        #[arg(long)]
        json: bool,
    },
    /// Be the league's referee on 127.0.0.1: an MSL RefBox playing a
    /// command script, or an SPL GameController playing a whole game.
    Serve {
        #[arg(long, value_enum)]
        league: RefereeLeague,
        /// MSL: the RefBox port (0 picks a free one; default from refbox.toml).
        #[arg(long)]
        port: Option<u16>,
        /// MSL: the command script (TOML); the built-in sequence otherwise.
        #[arg(long)]
        script: Option<PathBuf>,
        /// MSL: start the script once this many clients are connected.
        #[arg(long, default_value_t = 1)]
        wait_clients: usize,
        /// SPL: the robots' control ports, comma-separated (default from gamecontroller.toml).
        #[arg(long, value_delimiter = ',')]
        to: Vec<std::net::SocketAddr>,
        /// SPL: where return packets arrive (default from gamecontroller.toml; port 0 picks one).
        #[arg(long)]
        bind: Option<std::net::SocketAddr>,
        /// SPL: the compressed game of assets/referee/gamecontroller_fast.toml.
        #[arg(long)]
        fast: bool,
        /// SPL: GameController parameters (TOML) instead of the built-in ones.
        #[arg(long)]
        params: Option<PathBuf>,
        #[arg(long, default_value_t = 60.0)]
        seconds: f64,
        #[arg(long)]
        json: bool,
    },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum ScenarioArg {
    /// A plain match with the world-model accuracy figures.
    Match,
    /// Home robots teleported mid-game, unknown to them, 50 times.
    Kidnap,
    /// Repeated lob shots at the home goal, with and without airborne detection.
    Lob,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum PanelArg {
    /// The basestation with its default layers.
    Basestation,
    /// The basestation with every world-model layer on.
    WorldModel,
    /// The sonar lab, after running its default scenario.
    SonarLab,
    /// The lob analyzer, after the calibration capture.
    LobAnalyzer,
    /// The camera calibration panel on the simulated robot, auto-calibrated.
    CameraCalibration,
    /// The MSL cursor on robot 1 of an embedded match.
    Cursor,
    /// The joint puppeteer on robot 1 of a hosted SPL match, two poses captured.
    Puppeteer,
    /// The SPL cursor driving robot 1 of a hosted SPL match.
    CursorSpl,
}

/// The built-in SPL field (`assets/leagues/spl.toml`).
fn spl_profile() -> anyhow::Result<std::sync::Arc<touchline_agent::league::LeagueProfile>> {
    let p = touchline_agent::league::LeagueProfile::from_toml(
        crate::match_run::BUILTIN_SPL_LEAGUE,
        "assets/leagues/spl.toml",
    )?;
    Ok(std::sync::Arc::new(p))
}

/// How long the GUI listens for real robots before it hosts a match itself.
const PROBE_FOR_ROBOTS: Duration = Duration::from_millis(1500);

/// How often `render` takes in the team's datagrams while it waits.
const RENDER_WARMUP_POLL: Duration = Duration::from_millis(50);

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

/// The GUI's always-on log: in `dir`, or the default directory; none when
/// told so. A default directory that cannot be made is reported, not fatal.
fn gui_log(dir: Option<&std::path::Path>, off: bool) -> Result<Option<StationLog>, Failure> {
    if off {
        return Ok(None);
    }
    let (dir, explicit) = match dir {
        Some(d) => (d.to_path_buf(), true),
        None => match crate::station_log::default_log_dir() {
            Some(d) => (d, false),
            None => {
                eprintln!("no log directory (set TOUCHLINE_LOG_DIR or --log-dir): recording nothing");
                return Ok(None);
            }
        },
    };
    match StationLog::open(&dir, RecorderParams::builtin()) {
        Ok(log) => {
            eprintln!("recording into {}", dir.display());
            Ok(Some(log))
        }
        Err(e) if explicit => Err(Failure::Usage(format!("--log-dir {}: {e}", dir.display()))),
        Err(e) => {
            eprintln!("not recording: {}: {e}", dir.display());
            Ok(None)
        }
    }
}

/// The station of this team: it signs its commands with the team key, and
/// in the SPL its referee buttons drive a GameController that knows our
/// team's number and colour.
fn for_team(mut station: Station, setup: &Setup) -> Station {
    station.serve_team(&setup.team);
    if setup.profile.league == touchline_agent::league::League::Spl {
        station.with_gamecontroller(GameControllerParams::builtin(), Some((setup.team.team_number, setup.team.team)))
    } else {
        station
    }
}

fn with_log(station: Station, log: Option<StationLog>) -> Station {
    match log {
        Some(log) => station.with_log(log),
        None => station,
    }
}

/// The basestation window; with a screenshot request it photographs itself and closes.
fn open_gui(source: Box<dyn ViewSource>, shot: Option<ScreenshotRequest>) -> Result<(), Failure> {
    match shot {
        None => Ok(run_gui(source)?),
        Some(request) => run_gui_with_screenshot(source, request).map_err(|e| Failure::Runtime(e.into())),
    }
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
    if shot.is_some() && !matches!(cli.command, None | Some(Command::Station { headless: false, .. })) {
        return Err(Failure::Usage(
            "--screenshot is for the GUI: touchline, or touchline station without --headless".into(),
        ));
    }
    // The sonar lab takes `--config` for its lab file, not a team set-up.
    if let Some(Command::Sonar(args)) = &cli.command {
        println!("{}", crate::sonar_cli::run(args, cli.config.as_deref())?);
        return Ok(());
    }
    // The log tools need no team set-up.
    if let Some(Command::Log { action }) = &cli.command {
        println!("{}", crate::log_cli::run(action)?);
        return Ok(());
    }
    // Nor does the camera calibration.
    if let Some(Command::Calibrate(args)) = &cli.command {
        println!("{}", crate::calibrate_cli::run(args)?);
        return Ok(());
    }
    let setup = Setup::load(cli.config.as_deref())?;
    let open_gui_log = || gui_log(cli.log_dir.as_deref(), cli.no_log);
    match cli.command {
        None => {
            // Robots already talking on the team port: be their station.
            let live = Station::listen_for_team(setup.team.network.station, setup.profile.clone(), PROBE_FOR_ROBOTS);
            let source: Box<dyn ViewSource> = match live {
                Some(station) => {
                    let station = for_team(with_log(station, open_gui_log()?), &setup);
                    Box::new(LiveStation { station, refbox: None })
                }
                None if cli.spl => Box::new(SplEmbedded::start(spl_profile()?, 1, open_gui_log()?, &setup.team)?),
                None => {
                    setup.check_simulated_team()?;
                    Box::new(EmbeddedMatch::start_with_log(&setup, 1, open_gui_log()?)?)
                }
            };
            open_gui(source, shot)?;
        }
        Some(Command::Station { headless, seconds: s, json, refbox, log_dir, netem }) => {
            let station = Station::bind(setup.team.network.station, setup.profile.clone())
                .map_err(|e| anyhow::anyhow!("cannot listen on {}: {e}", setup.team.network.station))?;
            let mut station = for_team(station, &setup);
            if let Some(faults) = netem {
                station.set_netem(faults);
            }
            if let Some(dir) = &log_dir {
                let log = StationLog::open(dir, RecorderParams::builtin())
                    .map_err(|e| Failure::Usage(format!("--log-dir {}: {e}", dir.display())))?;
                station = station.with_log(log);
            } else if !headless {
                // The GUI station always records.
                station = with_log(station, open_gui_log()?);
            }
            if let Some(addr) = refbox.as_deref().filter(|_| !headless) {
                let link = RefBoxStation::new(&refbox_params(addr)?, setup.team.team);
                open_gui(Box::new(LiveStation { station, refbox: Some(link) }), shot)?;
            } else if let Some(addr) = refbox {
                crate::station::stop_on_termination()?;
                let params = refbox_params(&addr)?;
                let mut link = RefBoxStation::new(&params, setup.team.team);
                let limit = seconds(s)?.map_or(f64::INFINITY, |d| d.as_secs_f64());
                let mut report = run_headless_with_refbox(&mut station, &mut link, limit);
                report.station.log = station.finish_log(None);
                if json {
                    print_json(&report)?;
                } else {
                    println!(
                        "heard robots {:?}; RefBox: {} commands, {} relayed, {} world states sent",
                        report.station.robots_heard,
                        report.refbox.commands_received,
                        report.refbox.commands_relayed,
                        report.refbox.worldstates_sent
                    );
                }
            } else if headless {
                crate::station::stop_on_termination()?;
                let limit = seconds(s)?.map_or(f64::INFINITY, |d| d.as_secs_f64());
                let mut report = run_headless(&mut station, limit);
                report.log = station.finish_log(None);
                if json {
                    print_json(&report)?;
                } else {
                    println!(
                        "heard robots {:?}: {} messages, {} decode errors",
                        report.robots_heard, report.messages, report.decode_errors
                    );
                }
            } else {
                open_gui(Box::new(LiveStation { station, refbox: None }), shot)?;
            }
        }
        Some(Command::Monitor { robots, params, seconds: s, json, netem }) => {
            let robots = crate::monitor::parse_robots(&robots).map_err(Failure::Usage)?;
            if let Some(r) = robots.iter().find(|r| !setup.team.robots.contains(r)) {
                return Err(Failure::Usage(format!("robot {r} is not in the team's robots {:?}", setup.team.robots)));
            }
            let params = crate::monitor_params::MonitorParams::load(params.as_deref())
                .map_err(|e| Failure::Usage(e.to_string()))?;
            if let Some(faults) = &netem {
                faults.parse::<NetemParams>().map_err(|e| Failure::Usage(e.to_string()))?;
            }
            let plan = crate::monitor::MonitorPlan {
                exe: std::env::current_exe().map_err(anyhow::Error::from)?,
                config: cli.config.clone(),
                robots,
                domain: setup.team.domain.clone(),
                team: setup.team.team,
                agent_args: netem.map(|n| vec!["--netem".to_string(), n]).unwrap_or_default(),
            };
            let mut print = |e: &crate::monitor::MonitorEvent| {
                if json {
                    if let Ok(line) = serde_json::to_string(e) {
                        println!("{line}");
                    }
                } else {
                    println!("{e:?}");
                }
            };
            let monitor = crate::monitor::Monitor::start(plan, params.supervisor, &mut print)
                .map_err(|e| anyhow::anyhow!("monitor: {e}"))?;
            let report = monitor
                .run(StopWhen { after: seconds(s)?, flag: None }, &mut print)
                .map_err(|e| anyhow::anyhow!("monitor: {e}"))?;
            if json {
                print_json(&report)?;
            } else {
                println!(
                    "monitored robots {:?}: {} restarts ({} exits, {} hangs)",
                    report.robots, report.restarts, report.exits, report.hangs
                );
            }
        }
        Some(Command::Agent { robot, seconds: s, json, gamecontroller, netem, resume_pose }) => {
            if !setup.team.robots.contains(&robot) {
                return Err(Failure::Usage(format!(
                    "robot {robot} is not in the team's robots {:?}",
                    setup.team.robots
                )));
            }
            let mut socket = TeamSocket::bind(setup.team.robot_addr(robot))
                .map_err(|e| anyhow::anyhow!("cannot listen on {}: {e}", setup.team.robot_addr(robot)))?;
            if let Some(faults) = netem {
                // Each robot draws its own faults.
                socket.set_netem(faults, u64::from(robot));
            }
            socket.set_verifier(setup.team.command_verifier());
            let mut peers = vec![setup.team.network.station];
            peers.extend(setup.team.robots.iter().filter(|&&r| r != robot).map(|&r| setup.team.robot_addr(r)));
            let gc = match gamecontroller {
                None => None,
                Some(addr) => {
                    let params = GameControllerParams::builtin();
                    let listen = if addr.is_empty() {
                        default_listen(&params.listener, robot)
                    } else {
                        addr.parse().map_err(|e| Failure::Usage(format!("--gamecontroller {addr:?}: {e}")))?
                    };
                    let me =
                        SplIdentity { team_number: setup.team.team_number, colour: setup.team.team, player: robot };
                    Some(
                        GameControllerAgent::bind(&params, listen, me)
                            .map_err(|e| anyhow::anyhow!("cannot listen on {listen}: {e}"))?,
                    )
                }
            };
            let mut agent = Agent::new(robot, setup.profile.clone(), setup.agent.clone(), setup.robot_config());
            if let Some(text) = resume_pose {
                agent.resume_from(crate::monitor::parse_resume_pose(&text).map_err(Failure::Usage)?);
            }
            let report = run_agent_with(
                agent,
                &setup.team.domain,
                TeamLinks { socket, peers, station: setup.team.network.station },
                StopWhen { after: seconds(s)?, flag: None },
                gc,
            )?;
            if json {
                print_json(&report)?;
            }
        }
        Some(Command::Sim { seconds: s, seed, json, refbox, netem }) => {
            setup.check_simulated_team()?;
            let referee = match refbox {
                Some(a) => {
                    let mut link = SimRefBox::new(&refbox_params(&a)?);
                    if let Some(faults) = netem {
                        link.set_netem(faults, seed);
                    }
                    SimReferee::RefBox(Box::new(link))
                }
                None => SimReferee::Own,
            };
            let sim = Simulator::new(setup.profile.clone(), setup.sim.clone(), seed);
            let report = run_sim_with(
                sim,
                &setup.team.domain,
                &setup.team.robots,
                StopWhen { after: seconds(s)?, flag: None },
                None,
                referee,
            )?;
            if json {
                print_json(&report)?;
            }
        }
        Some(Command::Load { robots, rate, seconds: s, no_ui, netem, seed, json }) => {
            let base = crate::load_test::LoadParams::builtin();
            let params = crate::load_test::LoadParams {
                robots: robots.unwrap_or(base.robots),
                rate_hz: rate.unwrap_or(base.rate_hz),
                seconds: s.unwrap_or(base.seconds),
                ..base
            };
            params.validate().map_err(Failure::Usage)?;
            let r = crate::load_test::run_load(&setup, &params, netem, !no_ui, seed).map_err(|e| anyhow::anyhow!(e))?;
            if json {
                print_json(&r)?;
            } else {
                println!(
                    "{} of {} datagrams received ({} lost), {} decode errors; station CPU {:.1} %; UI frame p50 {:.2} ms, p99 {:.2} ms",
                    r.shared_received + r.details_received,
                    r.datagrams_expected,
                    r.datagrams_lost,
                    r.decode_errors,
                    100.0 * r.station_cpu_fraction,
                    r.ui_frame_ms_p50,
                    r.ui_frame_ms_p99
                );
            }
        }
        Some(Command::Match { league: LeagueArg::Msl, seed, scenario: ScenarioArg::Lob, json, .. }) => {
            let summary = run_lob(&setup, seed);
            if json {
                print_json(&summary)?;
            } else {
                let f = &summary.figures;
                println!(
                    "{} lobs: crossing error median {:.3} m; saves {:.0} % with airborne detection, {:.0} % without",
                    f.lobs,
                    f.crossing_err_m_median.unwrap_or(f64::NAN),
                    100.0 * f.save_rate_with_airborne,
                    100.0 * f.save_rate_without_airborne
                );
            }
        }
        Some(Command::Match { league: LeagueArg::Msl, seconds: s, seed, scenario: ScenarioArg::Kidnap, json }) => {
            let limit = seconds(Some(s))?.map_or(0.0, |d| d.as_secs_f64());
            let summary = run_kidnap_match(&setup, limit, seed);
            if json {
                print_json(&summary)?;
            } else {
                let f = &summary.figures;
                println!(
                    "{} kidnaps in {} s: {:.0} % recovered, p95 {:.2} s",
                    f.kidnaps,
                    summary.sim_seconds,
                    100.0 * f.kidnap_recovered_fraction,
                    f.kidnap_recovery_s_p95.unwrap_or(f64::NAN)
                );
            }
        }
        Some(Command::Match { league: LeagueArg::Spl, seconds: s, seed, scenario: ScenarioArg::Match, json }) => {
            let limit = seconds(Some(s))?.map_or(0.0, |d| d.as_secs_f64());
            let summary = run_spl_match(limit, seed).map_err(|e| anyhow::anyhow!("SPL match: {e}"))?;
            if json {
                print_json(&summary)?;
            } else {
                let f = &summary.figures;
                println!(
                    "{} s simulated in {:.2} s: {} - {}; localization error after look-arounds median {:.3} m ({} look-arounds, {} falls); agent cycle p50 {:.1} µs, p99 {:.1} µs",
                    summary.sim_seconds,
                    summary.wall_seconds,
                    summary.score.cyan,
                    summary.score.magenta,
                    f.loc_err_m_median.unwrap_or(f64::NAN),
                    f.look_arounds,
                    f.falls,
                    summary.agent_cycle_us_p50,
                    summary.agent_cycle_us_p99
                );
            }
        }
        Some(Command::Match { league: LeagueArg::Spl, scenario, .. }) => {
            return Err(Failure::Usage(format!("--scenario {scenario:?} is for --league msl only")));
        }
        Some(Command::Match { league: LeagueArg::Msl, seconds: s, seed, scenario: ScenarioArg::Match, json }) => {
            let limit = seconds(Some(s))?.map_or(0.0, |d| d.as_secs_f64());
            let summary = run_match(&setup, limit, seed);
            if json {
                print_json(&summary)?;
            } else {
                println!(
                    "{} s simulated in {:.2} s: cyan {} - {} magenta; agent cycle p50 {:.1} µs, p99 {:.1} µs (CPU time p50 {:.1} µs, p99 {:.1} µs)",
                    summary.sim_seconds,
                    summary.wall_seconds,
                    summary.score.cyan,
                    summary.score.magenta,
                    summary.agent_cycle_us_p50,
                    summary.agent_cycle_us_p99,
                    summary.agent_cycle_cpu_us_p50,
                    summary.agent_cycle_cpu_us_p99
                );
            }
        }
        Some(Command::Referee { action: RefereeAction::Decode { file, json } }) => {
            let bytes = std::fs::read(&file).map_err(|e| Failure::Usage(format!("{}: {e}", file.display())))?;
            let packet = decode_packet(&bytes).map_err(|e| Failure::Usage(format!("{}: {e}", file.display())))?;
            if json {
                print_json(&packet)?;
            } else {
                println!("{}", packet.summary());
            }
        }
        Some(Command::Referee {
            action:
                RefereeAction::Serve { league, port, script, wait_clients, to, bind, fast, params, seconds: s, json },
        }) => {
            let limit = seconds(Some(s))?.map_or(0.0, |d| d.as_secs_f64());
            match league {
                RefereeLeague::Msl => {
                    let mut server = RefBoxParams::builtin().server;
                    if let Some(p) = port {
                        server.bind.set_port(p);
                    }
                    let script = match &script {
                        Some(path) => {
                            let text = std::fs::read_to_string(path)
                                .map_err(|e| Failure::Usage(format!("{}: {e}", path.display())))?;
                            parse_msl_script(&text, &path.display().to_string())
                        }
                        None => parse_msl_script(BUILTIN_MSL_SCRIPT, "built-in assets/referee/msl_script.toml"),
                    }
                    .map_err(|e| Failure::Usage(e.to_string()))?;
                    let job = MslServe { server, script, wait_clients, seconds: limit };
                    let report = serve_msl(&job).map_err(|e| anyhow::anyhow!("RefBox on {}: {e}", job.server.bind))?;
                    if json {
                        print_json(&report)?;
                    } else {
                        println!(
                            "{} commands sent; {} world states at {:.1} Hz from robots {:?}",
                            report.commands_sent.len(),
                            report.worldstates,
                            report.worldstate_rate_hz,
                            report.robots_seen
                        );
                    }
                }
                RefereeLeague::Spl => {
                    let gc = match (&params, fast) {
                        (Some(path), _) => {
                            let text = std::fs::read_to_string(path)
                                .map_err(|e| Failure::Usage(format!("{}: {e}", path.display())))?;
                            GameControllerParams::from_toml(&text, &path.display().to_string())
                                .map_err(|e| Failure::Usage(e.to_string()))?
                        }
                        (None, true) => fast_gamecontroller(),
                        (None, false) => GameControllerParams::builtin(),
                    };
                    let mut link = gc.simulator.clone();
                    if !to.is_empty() {
                        if let Some(bad) = to.iter().find(|a| !a.ip().is_loopback() || a.port() == 0) {
                            return Err(Failure::Usage(format!("--to {bad}: only loopback robots, with a port")));
                        }
                        link.to = to;
                    }
                    if let Some(b) = bind {
                        link.bind = b;
                    }
                    let report = serve_spl(&gc, &link, limit).map_err(|e| anyhow::anyhow!("GameController: {e}"))?;
                    if json {
                        print_json(&report)?;
                    } else {
                        println!(
                            "{} packets, states {:?}; {} return packets from {} robots",
                            report.packets_sent,
                            report.states_sent,
                            report.returns_received,
                            report.robots.len()
                        );
                    }
                }
            }
        }
        // Handled above, before the set-up is loaded.
        Some(Command::Sonar(args)) => println!("{}", crate::sonar_cli::run(&args, cli.config.as_deref())?),
        Some(Command::Log { action }) => println!("{}", crate::log_cli::run(&action)?),
        Some(Command::Calibrate(args)) => println!("{}", crate::calibrate_cli::run(&args)?),
        Some(Command::Drive { robot, vx, vy, omega, seconds, key, json }) => {
            let signer = match key {
                None => setup.team.command_signer(),
                Some(k) => touchline_net::command_auth::CommandSigner::new(
                    setup.team.team_number,
                    touchline_net::command_auth::TeamKey::from_hex(&k)
                        .map_err(|e| Failure::Usage(format!("--key: {e}")))?,
                    touchline_net::team::unix_now_us(),
                ),
            };
            let addr = setup.team.network.station;
            let mut station = Station::bind(addr, setup.profile.clone())
                .map_err(|e| anyhow::anyhow!("cannot listen on {addr}: {e}"))?;
            station.set_signer(signer);
            let d = crate::drive::Drive { robot, vx, vy, omega, seconds };
            let figures =
                crate::drive::drive(&mut station, d, &crate::drive::DriveParams::builtin()).map_err(|e| match e {
                    crate::drive::DriveError::Bad(m) => Failure::Usage(m),
                    other => Failure::Runtime(other.into()),
                })?;
            if json {
                print_json(&figures)?;
            } else {
                println!(
                    "{} commands sent, {} accepted; latency p99 {:.1} ms; moved {:.3} m; stopped {:?} ms after the last",
                    figures.commands_sent,
                    figures.commands_accepted,
                    figures.latency_ms_p99,
                    figures.moved_m,
                    figures.stop_latency_ms
                );
            }
        }
        Some(Command::Kick { action }) => {
            let lab = crate::tools::KickLab::new(&setup.profile, &setup.sim)?;
            println!("{}", crate::kick_cli::run(&action, lab)?);
        }
        Some(Command::Render {
            panel: panel @ (PanelArg::SonarLab | PanelArg::LobAnalyzer | PanelArg::CameraCalibration | PanelArg::Cursor),
            out,
            width,
            height,
            ..
        }) => {
            let tool = match panel {
                PanelArg::SonarLab => crate::gui::Tool::SonarLab,
                PanelArg::CameraCalibration => crate::gui::Tool::CameraCalibration,
                PanelArg::Cursor => crate::gui::Tool::Cursor,
                _ => crate::gui::Tool::LobAnalyzer,
            };
            crate::gui::render_tool_png(tool, &setup, (width, height), &out)?;
            eprintln!("rendered {}", out.display());
        }
        Some(Command::Render {
            panel: panel @ (PanelArg::Puppeteer | PanelArg::CursorSpl),
            out,
            warmup,
            width,
            height,
            seed,
            ..
        }) => {
            let wait = seconds(Some(warmup))?.unwrap_or_default();
            let mut source = SplEmbedded::start(spl_profile()?, seed, None, &setup.team)?;
            let end = std::time::Instant::now() + wait;
            while std::time::Instant::now() < end {
                source.snapshot();
                std::thread::sleep(RENDER_WARMUP_POLL);
            }
            if matches!(panel, PanelArg::Puppeteer) {
                crate::gui::render_puppeteer_png(&mut source, (width, height), &out)?;
            } else {
                crate::gui::render_spl_cursor_png(&mut source, (width, height), &out)?;
            }
            eprintln!("rendered {}", out.display());
        }
        Some(Command::Render { panel, out, warmup, width, height, seed, spl }) => {
            let wait = seconds(Some(warmup))?.unwrap_or_default();
            let mut source: Box<dyn ViewSource> = if spl {
                Box::new(SplEmbedded::start(spl_profile()?, seed, None, &setup.team)?)
            } else {
                setup.check_simulated_team()?;
                Box::new(EmbeddedMatch::start(&setup, seed)?)
            };
            // Keep taking the team's datagrams while the match warms up, as the
            // GUI does every frame; a full socket buffer would keep only old ones.
            let end = std::time::Instant::now() + wait;
            while std::time::Instant::now() < end {
                source.snapshot();
                std::thread::sleep(RENDER_WARMUP_POLL);
            }
            let layers = if matches!(panel, PanelArg::WorldModel) {
                FieldLayers::all()
            } else if spl {
                // The SPL basestation's point: each robot's line points.
                FieldLayers { line_points: true, ..FieldLayers::default() }
            } else {
                FieldLayers::default()
            };
            render_basestation_png(source.as_mut(), (width, height), layers, &out)?;
            eprintln!("rendered {}", out.display());
        }
    }
    Ok(())
}
