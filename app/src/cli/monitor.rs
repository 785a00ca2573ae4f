//! `touchline monitor`: the monitor (thesis §3.2.1.2) on the command line.

use super::{Failure, LeagueArg, print_json, seconds};
use crate::runtime::StopWhen;
use crate::setup::Setup;
use std::path::PathBuf;
use touchline_net::team::netem::NetemParams;

#[derive(clap::Args, Debug)]
pub(super) struct MonitorArgs {
    /// The team set-up (TOML), handed to every agent it starts; the
    /// built-in demo team otherwise.
    #[arg(long, value_name = "FILE")]
    pub(super) config: Option<std::path::PathBuf>,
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
    /// Handed to every agent: the robots are wheeled (msl) or NAO
    /// humanoids (spl); the team file's league otherwise.
    #[arg(long, value_enum, value_name = "LEAGUE")]
    league: Option<LeagueArg>,
    /// Handed to every humanoid agent: its body, `rtdb` or `lola[:PATH]`;
    /// `{robot}` in PATH is the robot's number, e.g.
    /// `lola:/tmp/nao/robocup-{robot}` beside `touchline sim --league spl --lola /tmp/nao`.
    #[arg(long, value_name = "BODY")]
    body: Option<String>,
}

pub(super) fn run(args: MonitorArgs, setup: &Setup, config: Option<PathBuf>) -> Result<(), Failure> {
    let MonitorArgs { robots, params, seconds: s, json, netem, league, body, .. } = args;
    let league = LeagueArg::or_team(league, setup);
    if body.is_some() && league == LeagueArg::Msl {
        return Err(Failure::Usage("--body is a humanoid's: add --league spl".into()));
    }
    if let Some(b) = &body {
        super::agent::parse_body(&b.replace("{robot}", "1"))?;
    }
    let robots = crate::runtime::monitor::parse_robots(&robots).map_err(Failure::Usage)?;
    if let Some(r) = robots.iter().find(|r| !setup.team.robots.contains(r)) {
        return Err(Failure::Usage(format!("robot {r} is not in the team's robots {:?}", setup.team.robots)));
    }
    let params = crate::runtime::monitor_params::MonitorParams::load(params.as_deref())
        .map_err(|e| Failure::Usage(e.to_string()))?;
    if let Some(faults) = &netem {
        faults.parse::<NetemParams>().map_err(|e| Failure::Usage(e.to_string()))?;
    }
    let plan = crate::runtime::monitor::MonitorPlan {
        exe: std::env::current_exe().map_err(anyhow::Error::from)?,
        config,
        robots,
        domain: setup.team.domain.clone(),
        team: setup.team.team,
        agent_args: {
            let mut a = netem.map(|n| vec!["--netem".to_string(), n]).unwrap_or_default();
            if league == LeagueArg::Spl {
                a.extend(["--league".to_string(), "spl".to_string()]);
            }
            if let Some(b) = body {
                a.extend(["--body".to_string(), b]);
            }
            a
        },
    };
    let mut print = |e: &crate::runtime::monitor::MonitorEvent| {
        if json {
            if let Ok(line) = serde_json::to_string(e) {
                println!("{line}");
            }
        } else {
            println!("{e}");
        }
    };
    eprintln!(
        "monitor: supervising the {} agents of robots {:?} on RTDB domain {:?}{}",
        if plan.agent_args.iter().any(|a| a == "spl") { "humanoid" } else { "wheeled" },
        plan.robots,
        plan.domain,
        s.map_or_else(|| " until SIGTERM or SIGINT".to_string(), |s| format!(" for {s} s"))
    );
    let monitor = crate::runtime::monitor::Monitor::start(plan, params.supervisor, &mut print)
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
    Ok(())
}
