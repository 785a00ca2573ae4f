//! `touchline agent`: one headless robot agent between its body and the
//! team network, optionally on the SPL GameController: a wheeled robot's,
//! or a humanoid's (`--league spl`), on the RTDB or a NAO's LoLA.

use super::{Failure, LeagueArg, humanoid_profile, print_json, seconds};
use crate::referee::gamecontroller_agent::{GameControllerAgent, SplIdentity, default_listen, gamecontroller_league};
use crate::runtime::humanoid_agent::{HumanoidAgentRun, HumanoidBody, LolaHold, run_humanoid_agent};
use crate::runtime::{StopWhen, TeamLinks, run_agent_with};
use crate::setup::Setup;
use std::sync::Arc;
use touchline_agent::frames::Pose2;
use touchline_agent::humanoid::humanoid_controller::{HumanoidController, HumanoidSetup};
use touchline_agent::humanoid::humanoid_remote::HumanoidRemote;
use touchline_agent::humanoid::message_budget::MessageBudgetParams;
use touchline_agent::humanoid::spl_agent::SplAgent;
use touchline_agent::league::LeagueProfile;
use touchline_agent::msl::agent::Agent;
use touchline_net::lola::{DEFAULT_SOCKET_PATH, LolaLinkParams};
use touchline_net::referee::gamecontroller_link::GameControllerParams;
use touchline_net::team::TeamSocket;
use touchline_net::team::netem::NetemParams;
use touchline_sim::matches::spl_match::{SplKit, SplMatchParams};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(super) enum GcLeague {
    Spl,
    Hsl,
}

#[derive(clap::Args, Debug)]
pub(super) struct AgentArgs {
    /// The team set-up (TOML): this robot's team, ports, key, league and
    /// agent parameters; the built-in demo team otherwise.
    #[arg(long, value_name = "FILE")]
    pub(super) config: Option<std::path::PathBuf>,
    /// The robot (shirt number) this agent is: one of the team's robots.
    #[arg(long)]
    robot: u8,
    /// Run this long, then report (until SIGTERM or SIGINT otherwise).
    #[arg(long)]
    seconds: Option<f64>,
    /// Print the closing report as one JSON object.
    #[arg(long)]
    json: bool,
    /// Read the GameController's control packets here (default: the
    /// listener port of gamecontroller.toml plus the robot number), in the
    /// versions of the league (`--league`; SPL v18 for an MSL league).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "")]
    gamecontroller: Option<String>,
    /// The GameController's league when the team's league has none (an MSL
    /// team in a lab): spl (version 18) or hsl (versions 19 and 20).
    #[arg(long, value_enum, value_name = "LEAGUE", default_value = "spl")]
    gc_league: GcLeague,
    /// Inject network faults into this process's team-network sends,
    /// e.g. `loss=30%,delay=50,jitter=20,reorder=10%,duplicate=5%`.
    #[arg(long, value_name = "FAULTS")]
    netem: Option<NetemParams>,
    /// Resume localization from this pose (field frame, m, m, rad): the
    /// monitor hands a restarted agent its last shared pose.
    #[arg(long, value_name = "X,Y,HEADING", hide = true, allow_hyphen_values = true)]
    resume_pose: Option<String>,
    /// The robot this agent runs: a wheeled robot (msl) or a NAO humanoid
    /// (spl); the team file's league otherwise.
    #[arg(long, value_enum, value_name = "LEAGUE")]
    league: Option<LeagueArg>,
    /// A humanoid's body: `rtdb` (the simulator's, or a body process's, on
    /// the local RTDB) or `lola[:PATH]` (a NAO V6's LoLA socket, by default
    /// /tmp/robocup).
    #[arg(long, value_name = "BODY", default_value = "rtdb")]
    body: String,
    /// A humanoid's camera calibration (the format of assets/robot/camera.toml,
    /// as the calibration panel saves it); the nominal one otherwise.
    #[arg(long, value_name = "FILE")]
    camera: Option<std::path::PathBuf>,
}

/// `--body`'s value.
pub(super) fn parse_body(text: &str) -> Result<HumanoidBody, Failure> {
    match text.split_once(':') {
        None if text == "rtdb" => Ok(HumanoidBody::Rtdb),
        None if text == "lola" => {
            Ok(HumanoidBody::Lola { path: DEFAULT_SOCKET_PATH.into(), params: LolaLinkParams::builtin() })
        }
        Some(("lola", path)) if !path.is_empty() => {
            Ok(HumanoidBody::Lola { path: path.into(), params: LolaLinkParams::builtin() })
        }
        _ => Err(Failure::Usage(format!("--body {text:?}: rtdb, lola or lola:PATH"))),
    }
}

pub(super) fn run(args: AgentArgs, setup: &Setup) -> Result<(), Failure> {
    let league = LeagueArg::or_team(args.league, setup);
    let body = parse_body(&args.body)?;
    if league == LeagueArg::Msl && body != HumanoidBody::Rtdb {
        return Err(Failure::Usage("--body lola is a NAO's: add --league spl".into()));
    }
    if league == LeagueArg::Msl && args.camera.is_some() {
        return Err(Failure::Usage("--camera is a humanoid's calibration: add --league spl".into()));
    }
    let AgentArgs { robot, seconds: s, json, gamecontroller, gc_league, netem, resume_pose, camera, .. } = args;
    let cameras = match camera {
        None => None,
        Some(path) => {
            let text = std::fs::read_to_string(&path)
                .map_err(|e| Failure::Usage(format!("--camera {}: {e}", path.display())))?;
            Some(
                touchline_agent::humanoid::projection::CameraParams::from_toml(&text, &path.display().to_string())
                    .map_err(|e| Failure::Usage(e.to_string()))?,
            )
        }
    };
    if !setup.team.robots.contains(&robot) {
        return Err(Failure::Usage(format!("robot {robot} is not in the team's robots {:?}", setup.team.robots)));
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
    let profile = match league {
        LeagueArg::Spl => humanoid_profile(setup)?,
        LeagueArg::Msl => setup.profile.clone(),
    };
    let gc = match gamecontroller {
        None => None,
        Some(addr) => {
            let params = GameControllerParams::builtin();
            let listen = if addr.is_empty() {
                default_listen(&params.listener, robot)
            } else {
                addr.parse().map_err(|e| Failure::Usage(format!("--gamecontroller {addr:?}: {e}")))?
            };
            let me = SplIdentity { team_number: setup.team.team_number, colour: setup.team.team, player: robot };
            Some(
                GameControllerAgent::bind(
                    &params,
                    listen,
                    me,
                    &gamecontroller_league(&profile, gc_league == GcLeague::Hsl),
                )
                .map_err(|e| anyhow::anyhow!("cannot listen on {listen}: {e}"))?,
            )
        }
    };
    let links = TeamLinks { socket, peers, station: setup.team.network.station };
    let stop = StopWhen { after: seconds(s)?, flag: None };
    if league == LeagueArg::Spl {
        let resume =
            resume_pose.map(|t| crate::runtime::monitor::parse_resume_pose(&t).map_err(Failure::Usage)).transpose()?;
        return run_humanoid(setup, profile, robot, (body, cameras), resume, (links, stop, gc), json);
    }
    let mut agent = Agent::new(robot, setup.profile.clone(), setup.agent.clone(), setup.robot_config());
    if let Some(text) = resume_pose {
        agent.resume_from(crate::runtime::monitor::parse_resume_pose(&text).map_err(Failure::Usage)?);
    }
    eprintln!(
        "agent: robot {robot} of team {} on the local RTDB, domain {:?}; team network on {}{}",
        setup.team.team_number,
        setup.team.domain,
        setup.team.robot_addr(robot),
        gc.as_ref().and_then(|g| g.local_addr().ok()).map_or_else(String::new, |a| format!("; GameController on {a}"))
    );
    let report = run_agent_with(agent, &setup.team.domain, links, stop, gc)?;
    if report.cycles == 0 {
        eprintln!(
            "agent: warning: no sensor frame arrived; is `touchline sim` (or a robot body) running on domain {:?}?",
            setup.team.domain
        );
    }
    if json {
        print_json(&report)?;
    }
    Ok(())
}

/// `agent --league spl`: robot `robot`'s humanoid agent, set down where the
/// simulated match sets it (or at `resume`, the monitor's last shared pose).
fn run_humanoid(
    setup: &Setup,
    profile: Arc<LeagueProfile>,
    robot: u8,
    (body, cameras): (HumanoidBody, Option<touchline_agent::humanoid::projection::CameraParams>),
    resume: Option<Pose2>,
    (links, stop, gc): (TeamLinks, StopWhen, Option<GameControllerAgent>),
    json: bool,
) -> Result<(), Failure> {
    let kit = SplKit::builtin(profile.clone());
    let starts = SplMatchParams::builtin().home_starts;
    let prior = resume.unwrap_or_else(|| {
        let s = starts[usize::from(robot.saturating_sub(1)) % starts.len()];
        Pose2::new(s[0], s[1], s[2])
    });
    let agent = SplAgent::new(
        robot,
        kit.agent.clone(),
        profile.clone(),
        kit.map.clone(),
        kit.model.clone(),
        cameras.unwrap_or_else(|| kit.nominal.clone()),
        kit.history.clone(),
        prior,
    )
    .map_err(|e| anyhow::anyhow!("humanoid agent: {e}"))?;
    let remote = HumanoidRemote::new(kit.remote.clone(), kit.cursor.clone(), kit.model.clone(), kit.slots.clone());
    let team_setup = HumanoidSetup { team: setup.team.team, goal: setup.team.goal, running: true };
    let controller = HumanoidController::new(agent, remote, kit.model.clone(), team_setup);
    let hold = LolaHold { hold_stiffness: 0.8, fallen_angle: 0.8 };
    let where_body = match &body {
        HumanoidBody::Rtdb => format!("its body on the local RTDB, domain {:?}", setup.team.domain),
        HumanoidBody::Lola { path, .. } => format!("its body through LoLA at {}", path.display()),
    };
    eprintln!(
        "agent: humanoid robot {robot} of team {} ({}), {where_body}; team network on {}{}",
        setup.team.team_number,
        profile.league.name(),
        setup.team.robot_addr(robot),
        gc.as_ref().and_then(|g| g.local_addr().ok()).map_or_else(String::new, |a| format!("; GameController on {a}"))
    );
    let run = HumanoidAgentRun {
        domain: setup.team.domain.clone(),
        team: setup.team.team,
        model: kit.model.clone(),
        body,
        hold,
        budget: MessageBudgetParams::for_league(&profile),
        league: profile.league.name().to_string(),
    };
    let report = run_humanoid_agent(controller, run, links, stop, gc)?;
    if report.cycles == 0 {
        eprintln!(
            "agent: warning: no body frame arrived; is `touchline sim --league spl` (or the robot's LoLA) running?"
        );
    }
    if json {
        print_json(&report)?;
    }
    Ok(())
}
