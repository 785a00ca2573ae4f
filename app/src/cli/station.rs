//! `touchline station`: the basestation on the team network, with the GUI
//! or headless, optionally as the MSL RefBox's client or as the league
//! monitor of a GameController.

use super::gui::{for_team, open_gui, with_log};
use super::{Failure, print_json, refbox_params, seconds};
use crate::gui::WindowRequest;
use crate::referee::refbox_station::{RefBoxStation, run_headless_with_refbox};
use crate::runtime::embedded::LiveStation;
use crate::setup::Setup;
use crate::station::log::StationLog;
use crate::station::monitor_link::run_headless_with_monitor;
use crate::station::{Station, run_headless};
use std::path::{Path, PathBuf};
use touchline_net::log::recorder::RecorderParams;
use touchline_net::referee::league_monitor::{LeagueMonitor, LeagueMonitorParams, gamecontroller_addr};
use touchline_net::team::netem::NetemParams;

#[derive(clap::Args, Debug)]
pub(super) struct StationArgs {
    /// The team set-up (TOML): the station's port, the robots and the key
    /// it signs with; the built-in demo team otherwise.
    #[arg(long, value_name = "FILE")]
    pub(super) config: Option<PathBuf>,
    /// No window: listen, record and report.
    #[arg(long)]
    pub(super) headless: bool,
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
    /// Be the league monitor of the GameController at GC_ADDR (host, or
    /// host:port; default port from assets/referee/league_monitor.toml):
    /// both teams' robots from their status packets, with the GUI or headless.
    #[arg(long, value_name = "GC_ADDR")]
    monitor: Option<String>,
    /// The league monitor's parameters instead of the built-in ones.
    #[arg(long, value_name = "FILE", requires = "monitor")]
    monitor_config: Option<PathBuf>,
    /// Record everything received and sent into DIR (segment files; merged
    /// into match-<start>.mcap there on a normal exit).
    #[arg(long, value_name = "DIR")]
    log_dir: Option<PathBuf>,
    /// Inject network faults into this process's team-network sends,
    /// e.g. `loss=30%,delay=50,jitter=20,reorder=10%,duplicate=5%`.
    #[arg(long, value_name = "FAULTS")]
    netem: Option<NetemParams>,
    /// With the window, record nothing (it records into the default log
    /// directory otherwise).
    #[arg(long, conflicts_with_all = ["headless", "log_dir"])]
    pub(super) no_log: bool,
    #[command(flatten)]
    pub(super) window: super::WindowShot,
}

pub(super) fn run(
    args: StationArgs,
    setup: &Setup,
    open_gui_log: impl Fn() -> Result<Option<StationLog>, Failure>,
    shot: WindowRequest,
) -> Result<(), Failure> {
    let StationArgs { headless, seconds: s, json, refbox, monitor, monitor_config, log_dir, netem, .. } = args;
    if headless && shot.shot.is_some() {
        return Err(Failure::Usage("--screenshot photographs the window: not with --headless".into()));
    }
    if refbox.is_some() && monitor.is_some() {
        return Err(Failure::Usage(
            "--refbox (the MSL's referee) and --monitor (a GameController's) are two leagues': give one".into(),
        ));
    }
    let monitor = monitor.map(|addr| league_monitor(&addr, monitor_config.as_deref())).transpose()?;
    let station = Station::bind(setup.team.network.station, setup.profile.clone())
        .map_err(|e| station_port_error(setup.team.network.station, &e))?;
    let mut station = for_team(station, setup);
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
    if headless {
        eprintln!(
            "station: listening on {} for team {}'s robots {:?}{}{}",
            setup.team.network.station,
            setup.team.team_number,
            setup.team.robots,
            log_dir.as_ref().map_or_else(String::new, |d| format!(", recording into {}", d.display())),
            seconds(s)?
                .map_or_else(|| ", until SIGTERM or SIGINT".to_string(), |d| format!(", for {} s", d.as_secs_f64()))
        );
    }
    let monitoring = monitor.is_some();
    if let Some(m) = monitor {
        station = station.with_league_monitor(m);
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
    } else if headless && monitoring {
        crate::station::stop_on_termination()?;
        let limit = seconds(s)?.map_or(f64::INFINITY, |d| d.as_secs_f64());
        let mut report = run_headless_with_monitor(&mut station, limit);
        report.station.log = station.finish_log(None);
        if json {
            print_json(&report)?;
        } else if let Some(m) = &report.monitor {
            println!(
                "league monitor: robots heard {:?}; {} control and {} status packets, {} decode errors",
                m.robots_heard, m.control_packets, m.status_packets, m.decode_errors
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
    Ok(())
}

/// The league monitor's sockets, asking the GameController at `addr`.
fn league_monitor(addr: &str, config: Option<&Path>) -> Result<LeagueMonitor, Failure> {
    let params = match config {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| Failure::Usage(format!("--monitor-config {}: {e}", path.display())))?;
            LeagueMonitorParams::from_toml(&text, &path.display().to_string())
                .map_err(|e| Failure::Usage(e.to_string()))?
        }
        None => LeagueMonitorParams::builtin(),
    };
    let gc = gamecontroller_addr(addr, params.monitor.request_port)
        .map_err(|e| Failure::Usage(format!("--monitor {addr:?}: {e}")))?;
    let m = &params.monitor;
    let monitor = LeagueMonitor::bind(m, gc).map_err(|e| {
        anyhow::anyhow!("the league monitor cannot listen on {} and {}: {e}", m.control_bind, m.status_bind)
    })?;
    // Where it listens, so that an operator (or a test whose monitor took
    // free ports) can point the GameController at it.
    let at = |a: std::io::Result<std::net::SocketAddr>| a.map_or_else(|e| e.to_string(), |a| a.to_string());
    let teams: String = monitor
        .team_addrs()
        .unwrap_or_default()
        .iter()
        .map(|(team, addr)| format!(", team {team} messages on {addr}"))
        .collect();
    eprintln!(
        "league monitor: asking {gc}; control packets on {}, status packets on {}{teams}",
        at(monitor.control_addr()),
        at(monitor.status_addr())
    );
    Ok(monitor)
}

/// Why the station cannot have its port, and what to do: most often another
/// station of the same team set-up is running.
pub(super) fn station_port_error(addr: std::net::SocketAddr, e: &std::io::Error) -> Failure {
    if e.kind() == std::io::ErrorKind::AddrInUse {
        Failure::Usage(format!(
            "cannot listen on {addr}, the team's station port: another program has it, most likely a station \
             of this team already running. Stop it, or give this one a set-up with another [network] station \
             (--config FILE). To drive a robot beside a running station, use `touchline drive`."
        ))
    } else {
        Failure::Runtime(anyhow::anyhow!("cannot listen on {addr}: {e}"))
    }
}
