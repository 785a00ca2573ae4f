//! `touchline drive`: the cursor without its window (the work is in
//! [`crate::remote::drive`], and for a humanoid in [`crate::remote::walk_drive`]).

use super::{Failure, LeagueArg, print_json};
use crate::setup::Setup;
use crate::station::Station;

#[derive(clap::Args, Debug)]
pub(super) struct DriveArgs {
    /// The team set-up (TOML): where the robot listens and the key to sign
    /// with; the built-in demo team otherwise.
    #[arg(long, value_name = "FILE")]
    pub(super) config: Option<std::path::PathBuf>,
    /// The robot to drive: one of the team's robots.
    #[arg(long)]
    robot: u8,
    /// Forward speed, m/s; for a humanoid, a fraction of its walk's full step (-1..1).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    vx: f64,
    /// Leftward speed, m/s; for a humanoid, a fraction of its full step (-1..1).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    vy: f64,
    /// Counter-clockwise rate, rad/s; for a humanoid, a fraction of its full turn (-1..1).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    omega: f64,
    /// A humanoid's step frequency, Hz (within assets/agent/cursor.toml's limits).
    #[arg(long, value_name = "HZ", default_value_t = 2.0)]
    step_hz: f64,
    /// The robot is wheeled (msl) or a NAO humanoid (spl); the team file's league otherwise.
    #[arg(long, value_enum, value_name = "LEAGUE")]
    league: Option<LeagueArg>,
    /// How long to send commands, s; then none, so the dead-man stop halts it.
    #[arg(long, default_value_t = 1.0)]
    seconds: f64,
    /// Sign with this key (hex) instead of the team config's. A robot answers
    /// only commands signed with its team's key.
    #[arg(long)]
    key: Option<String>,
    /// How long to wait for the robot to answer before driving, s (default:
    /// assets/station/drive.toml's wait_s).
    #[arg(long, value_name = "SECONDS")]
    wait: Option<f64>,
    /// Print the figures as one JSON object.
    #[arg(long)]
    json: bool,
}

pub(super) fn run(args: DriveArgs, setup: &Setup) -> Result<(), Failure> {
    let DriveArgs { robot, vx, vy, omega, step_hz, seconds, key, wait, json, league, .. } = args;
    let league = LeagueArg::or_team(league, setup);
    let signer = match key {
        None => setup.team.command_signer(),
        Some(k) => touchline_net::command_auth::CommandSigner::following_clock(
            setup.team.team_number,
            touchline_net::command_auth::TeamKey::from_hex(&k).map_err(|e| Failure::Usage(format!("--key: {e}")))?,
        ),
    };
    if league == LeagueArg::Msl && setup.profile.league.is_humanoid() {
        return Err(Failure::Usage(format!(
            "--league msl drives wheeled robots, and this team's league is {}: drive its humanoids with \
             --league spl (walk fractions --vx/--vy/--omega within -1..1, --step-hz)",
            setup.profile.league.name().to_uppercase()
        )));
    }
    if league == LeagueArg::Spl && [vx, vy, omega].iter().any(|v| !(v.is_finite() && v.abs() <= 1.0)) {
        return Err(Failure::Usage(format!(
            "a humanoid walks by fractions of its full step: --vx {vx}, --vy {vy} and --omega {omega} must be within -1..1"
        )));
    }
    if !setup.team.robots.contains(&robot) {
        return Err(Failure::Usage(format!("--robot {robot} is not in the team's robots {:?}", setup.team.robots)));
    }
    // Its own socket on the station's host, so it works beside a running station.
    let addr = std::net::SocketAddr::new(setup.team.network.station.ip(), 0);
    let profile = match league {
        LeagueArg::Spl => super::humanoid_profile(setup)?,
        LeagueArg::Msl => setup.profile.clone(),
    };
    let mut station = Station::bind(addr, profile).map_err(|e| anyhow::anyhow!("cannot listen on {addr}: {e}"))?;
    station.set_signer(signer);
    let robot_addr = setup.team.robot_addr(robot);
    station.expect_robot(robot, robot_addr);
    let mut params = crate::remote::drive::DriveParams::builtin();
    if let Some(w) = wait {
        if !(w.is_finite() && w > 0.0) {
            return Err(Failure::Usage(format!("--wait {w}: a positive number of seconds")));
        }
        params.wait_s = w;
    }
    eprintln!(
        "drive: robot {robot} at {robot_addr}, from {}; waiting up to {} s for it to answer",
        station.local_addr().map_or_else(|_| addr.to_string(), |a| a.to_string()),
        params.wait_s
    );
    let figures = match league {
        LeagueArg::Msl => {
            let d = crate::remote::drive::Drive { robot, vx, vy, omega, seconds };
            crate::remote::drive::drive(&mut station, d, &params)
        }
        LeagueArg::Spl => {
            let d = crate::remote::walk_drive::WalkDrive { robot, x: vx, y: vy, theta: omega, step_hz, seconds };
            crate::remote::walk_drive::walk_drive(&mut station, d, &params)
        }
    };
    let figures = figures.map_err(|e| match e {
        crate::remote::drive::DriveError::Bad(m) => Failure::Usage(m),
        other => Failure::Runtime(other.into()),
    })?;
    if json {
        print_json(&figures)?;
    } else {
        let stopped = figures
            .stop_latency_ms
            .map_or_else(|| "never seen to stop".to_string(), |ms| format!("stopped {ms:.1} ms after the last"));
        println!(
            "{} commands sent, {} accepted; latency p99 {:.1} ms; moved {:.3} m; {stopped}",
            figures.commands_sent, figures.commands_accepted, figures.latency_ms_p99, figures.moved_m,
        );
    }
    Ok(())
}
