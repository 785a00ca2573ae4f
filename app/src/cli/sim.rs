//! `touchline sim`: the simulator serving the configured robots' bodies in
//! real time: wheeled ones, optionally under the MSL RefBox, or humanoids
//! (`--league spl`) over the local RTDB or as LoLA.

use super::{Failure, LeagueArg, humanoid_profile, print_json, refbox_params, seconds};
use crate::referee::refbox_sim::SimRefBox;
use crate::runtime::humanoid_sim::{HumanoidBodies, lola_socket, run_spl_sim};
use crate::runtime::{SimReferee, StopWhen, run_sim_with};
use crate::setup::Setup;
use touchline_net::team::netem::NetemParams;
use touchline_sim::Simulator;
use touchline_sim::matches::spl_match::{SplKit, SplMatch, SplMatchParams};

#[derive(clap::Args, Debug)]
pub(super) struct SimArgs {
    /// The team set-up (TOML): the robots to serve, the RTDB domain and the
    /// simulator parameters; the built-in demo team otherwise.
    #[arg(long, value_name = "FILE")]
    pub(super) config: Option<std::path::PathBuf>,
    /// Serve this long, then report (until SIGTERM or SIGINT otherwise).
    #[arg(long)]
    seconds: Option<f64>,
    /// Seed of the simulated world's noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Print the closing report as one JSON object.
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
    /// The bodies to serve: wheeled robots (msl) or NAO humanoids (spl);
    /// the team file's league otherwise.
    #[arg(long, value_enum, value_name = "LEAGUE")]
    league: Option<LeagueArg>,
    /// Serve the humanoids as a NAO V6's LoLA does instead of on the RTDB:
    /// robot N's socket is DIR/robocup-N (`touchline agent --league spl
    /// --body lola:DIR/robocup-N`).
    #[arg(long, value_name = "DIR")]
    lola: Option<std::path::PathBuf>,
}

pub(super) fn run(args: SimArgs, setup: &Setup) -> Result<(), Failure> {
    if LeagueArg::or_team(args.league, setup) == LeagueArg::Spl {
        return run_humanoids(args, setup);
    }
    if args.lola.is_some() {
        return Err(Failure::Usage("--lola serves humanoids: add --league spl".into()));
    }
    let SimArgs { seconds: s, seed, json, refbox, netem, .. } = args;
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
    // One line on start, so that a newcomer sees what it serves (stdout keeps the JSON).
    eprintln!(
        "sim: {} world, bodies of robots {:?} (team {}) served on the local RTDB, domain {:?}, seed {seed}{}",
        setup.profile.league.name(),
        setup.team.robots,
        setup.team.team_number,
        setup.team.domain,
        s.map_or_else(String::new, |s| format!(", for {s} s"))
    );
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
    Ok(())
}

/// `sim --league spl`: the SPL match's home bodies, to agents elsewhere.
fn run_humanoids(args: SimArgs, setup: &Setup) -> Result<(), Failure> {
    let SimArgs { seconds: s, seed, json, refbox, lola, .. } = args;
    if refbox.is_some() {
        return Err(Failure::Usage(
            "--refbox is the MSL referee; humanoid agents hear a GameController (`touchline referee serve --league spl`)"
                .into(),
        ));
    }
    let profile = humanoid_profile(setup)?;
    let game = SplMatch::new(SplKit::builtin(profile.clone()), SplMatchParams::builtin(), seed)
        .map_err(|e| anyhow::anyhow!("SPL match: {e}"))?;
    let ids: Vec<u8> = game.home().iter().map(|r| r.agent.id()).collect();
    if let Some(r) = setup.team.robots.iter().find(|r| !ids.contains(r)) {
        return Err(Failure::Usage(format!("robot {r} is not one of the simulated humanoids {ids:?}")));
    }
    let bodies = match lola {
        Some(dir) => {
            if !dir.is_dir() {
                return Err(Failure::Usage(format!("--lola {}: not a folder", dir.display())));
            }
            HumanoidBodies::Lola { dir }
        }
        None => HumanoidBodies::Rtdb { domain: setup.team.domain.clone() },
    };
    let served = match &bodies {
        HumanoidBodies::Rtdb { domain } => format!("on the local RTDB, domain {domain:?}"),
        HumanoidBodies::Lola { dir } => format!(
            "as LoLA at {} … {}",
            lola_socket(dir, setup.team.robots[0]).display(),
            lola_socket(dir, *setup.team.robots.last().unwrap_or(&1)).display()
        ),
    };
    eprintln!(
        "sim: {} world, humanoid bodies of robots {:?} (team {}) served {served}, seed {seed}{}",
        profile.league.name(),
        setup.team.robots,
        setup.team.team_number,
        s.map_or_else(String::new, |s| format!(", for {s} s"))
    );
    let report =
        run_spl_sim(game, setup.team.team, &setup.team.robots, &bodies, StopWhen { after: seconds(s)?, flag: None })?;
    if json {
        print_json(&report)?;
    }
    Ok(())
}
