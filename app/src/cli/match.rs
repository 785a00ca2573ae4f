//! `touchline match`: the simulator and the home team in one process, as
//! fast as it runs: a plain match or a scripted scenario (the work is in
//! [`crate::runtime::match_run`]).

use super::{Failure, LeagueArg, print_json, seconds};
use crate::runtime::match_run::{run_kidnap_match, run_lob, run_match, run_spl_match};
use crate::runtime::progress::Progress;
use crate::setup::Setup;
use clap::ValueEnum;
use touchline_sim::sensors::image_vision::VisionMode;

#[derive(clap::Args, Debug)]
pub(super) struct MatchArgs {
    /// The team set-up (TOML): the home robots, league, agent and simulator
    /// parameters; the built-in demo team otherwise.
    #[arg(long, value_name = "FILE")]
    pub(super) config: Option<std::path::PathBuf>,
    /// The league: MSL (wheeled robots) or SPL (NAO humanoids).
    #[arg(long, value_enum, default_value_t = LeagueArg::Msl)]
    league: LeagueArg,
    /// Simulated match time, s (positive).
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    /// Seed of the simulated world's noise: the same seed plays the same match.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// A scripted test of one world-model capability instead of a plain match.
    #[arg(long, value_enum, default_value_t = ScenarioArg::Match)]
    scenario: ScenarioArg,
    /// How the SPL humanoids see: detections from the sensor model, or the
    /// vision process on rendered camera images (slower; scored against the
    /// renderer's truth). The MSL omni camera always gives detections.
    #[arg(long, value_enum, default_value_t = VisionArg::Detections)]
    vision: VisionArg,
    /// Print the figures as one JSON object.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum VisionArg {
    Detections,
    Images,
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

pub(super) fn run(args: MatchArgs, setup: &Setup) -> Result<(), Failure> {
    // A match of no time has no figures: every one would be null.
    if args.scenario != ScenarioArg::Lob && !(args.seconds.is_finite() && args.seconds > 0.0) {
        return Err(Failure::Usage(format!("--seconds {}: a match needs a positive duration", args.seconds)));
    }
    if args.vision == VisionArg::Images && args.league != LeagueArg::Spl {
        return Err(Failure::Usage("--vision images is for --league spl: the MSL omni camera gives detections".into()));
    }
    let vision = match args.vision {
        VisionArg::Detections => VisionMode::Detections,
        VisionArg::Images => VisionMode::Images,
    };
    match args {
        MatchArgs { league: LeagueArg::Msl, seed, scenario: ScenarioArg::Lob, json, .. } => {
            let summary = run_lob(setup, seed);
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
        MatchArgs { league: LeagueArg::Msl, seconds: s, seed, scenario: ScenarioArg::Kidnap, json, .. } => {
            let limit = seconds(Some(s))?.map_or(0.0, |d| d.as_secs_f64());
            let summary = run_kidnap_match(setup, limit, seed);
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
        MatchArgs { league: LeagueArg::Spl, seconds: s, seed, scenario: ScenarioArg::Match, json, .. } => {
            let limit = seconds(Some(s))?.map_or(0.0, |d| d.as_secs_f64());
            let summary = run_spl_match(limit, seed, vision, &mut Progress::new("SPL match", limit, "s simulated"))
                .map_err(|e| anyhow::anyhow!("SPL match: {e}"))?;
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
                if let (Some(v), Some(ms)) = (&f.image_vision, summary.vision_ms_p50) {
                    println!(
                        "vision on {} images: {:.2} ms a frame (p50); line points {:.3} right; ball found in {:.0} % of frames it was visible, {:.3} false a frame",
                        v.score.frames,
                        ms,
                        v.line_precision.unwrap_or(f64::NAN),
                        100.0 * v.ball_detection_rate.unwrap_or(f64::NAN),
                        v.ball_false_positives_per_frame.unwrap_or(f64::NAN)
                    );
                }
            }
        }
        MatchArgs { league: LeagueArg::Spl, scenario, .. } => {
            return Err(Failure::Usage(format!("--scenario {scenario:?} is for --league msl only")));
        }
        MatchArgs { league: LeagueArg::Msl, seconds: s, seed, scenario: ScenarioArg::Match, json, .. } => {
            let limit = seconds(Some(s))?.map_or(0.0, |d| d.as_secs_f64());
            let summary = run_match(setup, limit, seed, &mut Progress::new("match", limit, "s simulated"));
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
    }
    Ok(())
}
