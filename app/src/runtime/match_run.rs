//! `touchline match`: the simulator and the home team in one process, as
//! fast as it runs, summarised as one JSON object.

use crate::runtime::cpu_clock::cpu_timed;
use crate::runtime::progress::Progress;
use crate::setup::Setup;
use serde::Serialize;
use std::sync::Arc;
use std::time::Instant;
use touchline_agent::league::LeagueProfile;
use touchline_agent::localization::LocalizationMethod;
use touchline_sim::matches::match_events::MatchFigures;
use touchline_sim::matches::spl_match::{SplKit, SplMatch, SplMatchFigures, SplMatchParams, SplTimer};
use touchline_sim::matches::statistics;
use touchline_sim::matches::team_match::{CycleTimer, TeamMatch, Untimed};
use touchline_sim::scenarios::hidden_offsets::{HiddenOffsetsFigure, HiddenOffsetsParams, hidden_offsets_figure};
use touchline_sim::scenarios::kidnap::{KidnapFigures, run_kidnap};
use touchline_sim::scenarios::lob_scenario::{LobFigures, run_lob_scenario};
use touchline_sim::scenarios::localization_comparison::{LocalizationComparison, LocalizationFigures, TwinSample};
use touchline_sim::scenarios::perception_figures::PerceptionFigures;
use touchline_sim::sensors::image_vision::VisionMode;

/// Measures each agent cycle by the wall clock and by its thread's CPU
/// time, and each localizer step of the comparison by CPU time: the twins
/// share the cores with the match, so their wall time would be mostly waiting.
#[derive(Default)]
pub struct MatchTimer {
    pub cycle_us: Vec<f64>,
    pub cycle_cpu_us: Vec<f64>,
    pub tribots_us: Vec<f64>,
    pub particle_filter_us: Vec<f64>,
}

impl CycleTimer for MatchTimer {
    fn time_cycle<R>(&mut self, cycle: impl FnOnce() -> R) -> R {
        let start = Instant::now();
        let (out, cpu_us) = cpu_timed(cycle);
        self.cycle_us.push(start.elapsed().as_secs_f64() * 1e6);
        self.cycle_cpu_us.push(cpu_us);
        out
    }
    fn time_localizer<R>(&mut self, method: LocalizationMethod, step: impl FnOnce() -> R) -> R {
        let (out, cpu_us) = cpu_timed(step);
        match method {
            LocalizationMethod::Tribots => self.tribots_us.push(cpu_us),
            LocalizationMethod::ParticleFilter => self.particle_filter_us.push(cpu_us),
        }
        out
    }
}

/// CPU time of one localization step of each method, fed identical inputs
/// in the same match, µs.
#[derive(Debug, Serialize)]
pub struct LocalizerCpu {
    pub tribots_cpu_us_p50: f64,
    pub tribots_cpu_us_p99: f64,
    pub particle_filter_cpu_us_p50: f64,
    pub particle_filter_cpu_us_p99: f64,
}

impl LocalizerCpu {
    fn from(timer: &MatchTimer) -> Self {
        LocalizerCpu {
            tribots_cpu_us_p50: quantile(&timer.tribots_us, 0.5),
            tribots_cpu_us_p99: quantile(&timer.tribots_us, 0.99),
            particle_filter_cpu_us_p50: quantile(&timer.particle_filter_us, 0.5),
            particle_filter_cpu_us_p99: quantile(&timer.particle_filter_us, 0.99),
        }
    }
}

#[derive(Debug, Serialize, PartialEq)]
pub struct Score {
    pub cyan: u8,
    pub magenta: u8,
}

#[derive(Debug, Serialize, PartialEq)]
pub struct RobotSummary {
    pub id: u8,
    pub role: String,
    pub behaviour: String,
    pub x: f64,
    pub y: f64,
    pub localization_quality: f32,
}

/// The summary `match --json` prints.
#[derive(Debug, Serialize)]
pub struct MatchSummary {
    pub league: String,
    pub seed: u64,
    pub sim_seconds: f64,
    pub wall_seconds: f64,
    pub score: Score,
    pub agent_cycles: usize,
    pub agent_cycle_us_p50: f64,
    pub agent_cycle_us_p99: f64,
    /// The same cycles by their thread's CPU time, without the waits for a
    /// core that the wall clock counts.
    pub agent_cycle_cpu_us_p50: f64,
    pub agent_cycle_cpu_us_p99: f64,
    /// The driving method's errors, then each method's in the same run.
    #[serde(flatten)]
    pub localization: LocalizationFigures,
    #[serde(flatten)]
    pub localizer_cpu: LocalizerCpu,
    /// Ball and obstacle perception against the truth.
    #[serde(flatten)]
    pub perception: PerceptionFigures,
    /// Set-piece passes, shots, collisions and goals (issue "match play").
    #[serde(flatten)]
    pub events: MatchFigures,
    pub robots: Vec<RobotSummary>,
}

/// The value at quantile `q` (0..1) of `xs`, by nearest rank; 0 when empty.
pub fn quantile(xs: &[f64], q: f64) -> f64 {
    statistics::quantile(xs, q).unwrap_or(0.0)
}

/// How many frames' twin inputs may wait for a twin thread before the match
/// waits for it; bounds the memory a slow twin can hold.
const TWIN_BACKLOG_FRAMES: usize = 256;

/// The twins' threads run this much nicer than the match, so that on a
/// machine with fewer cores than busy threads the agents' cycles, which
/// the match times by the wall clock too, rarely wait for a core.
const TWIN_THREAD_NICENESS: i32 = 10;

/// Plays the match on this thread while each localization method's twins run
/// on their own, fed the same inputs in the same order, so the figures are
/// those of running them inline (a test pins it). `wall_seconds` runs until
/// the twins are done too.
pub fn run_match(setup: &Setup, seconds: f64, seed: u64, progress: &mut Progress) -> MatchSummary {
    let mut m = TeamMatch::new(setup.profile.clone(), setup.sim.clone(), setup.agent.clone(), seed);
    let shares = m.defer_comparison();
    let mut timer = MatchTimer::default();
    let start = Instant::now();
    let twins = std::thread::scope(|scope| {
        let mut queues = Vec::new();
        let mut workers = Vec::new();
        for mut share in shares {
            let (queue, inbox) = std::sync::mpsc::sync_channel::<Arc<Vec<TwinSample>>>(TWIN_BACKLOG_FRAMES);
            queues.push(queue);
            workers.push(scope.spawn(move || {
                // Best effort: refused, only the wall-clock cycle times suffer.
                crate::runtime::cpu_clock::lower_thread_priority(TWIN_THREAD_NICENESS);
                let mut timer = MatchTimer::default();
                for batch in inbox {
                    batch.iter().for_each(|sample| share.feed(sample, &mut timer));
                }
                (share, timer)
            }));
        }
        while m.sim.time() < seconds - 1e-9 {
            m.step(&mut timer);
            progress.update(m.sim.time());
            let batch = m.take_twin_samples();
            if !batch.is_empty() {
                let batch = Arc::new(batch);
                // A twin thread that died has panicked; join reports it.
                queues.iter().for_each(|q| drop(q.send(batch.clone())));
            }
        }
        drop(queues);
        workers.into_iter().map(|w| w.join().expect("a localization twin thread panicked")).collect::<Vec<_>>()
    });
    let mut merged: Option<LocalizationComparison> = None;
    for (share, share_timer) in twins {
        timer.tribots_us.extend(share_timer.tribots_us);
        timer.particle_filter_us.extend(share_timer.particle_filter_us);
        match merged.as_mut() {
            Some(all) => all.absorb(share),
            None => merged = Some(share),
        }
    }
    if let Some(all) = merged {
        m.localization = all;
    }
    let wall = start.elapsed().as_secs_f64();
    let signal = m.sim.referee_signal();
    let robots = m
        .agents()
        .iter()
        .map(|a| {
            let me = a.world().me;
            RobotSummary {
                id: me.id,
                role: me.role.name().to_string(),
                behaviour: me.behaviour.name().to_string(),
                x: me.pose.position.x,
                y: me.pose.position.y,
                localization_quality: me.localization_quality,
            }
        })
        .collect();
    MatchSummary {
        league: setup.profile.league.name().to_string(),
        seed,
        sim_seconds: m.sim.time(),
        wall_seconds: wall,
        score: Score { cyan: signal.score_cyan, magenta: signal.score_magenta },
        agent_cycles: timer.cycle_us.len(),
        agent_cycle_us_p50: quantile(&timer.cycle_us, 0.5),
        agent_cycle_us_p99: quantile(&timer.cycle_us, 0.99),
        agent_cycle_cpu_us_p50: quantile(&timer.cycle_cpu_us, 0.5),
        agent_cycle_cpu_us_p99: quantile(&timer.cycle_cpu_us, 0.99),
        localization: m.localization_figures(),
        localizer_cpu: LocalizerCpu::from(&timer),
        perception: m.perception_figures(),
        events: m.match_figures(),
        robots,
    }
}

fn timed<R>(samples: &mut Vec<f64>, f: impl FnOnce() -> R) -> R {
    let start = Instant::now();
    let out = f();
    samples.push(start.elapsed().as_secs_f64() * 1e6);
    out
}

/// Times the SPL agent cycles and the localizer process's runs, wall clock.
#[derive(Default)]
pub struct SplWallTimer {
    pub cycle_us: Vec<f64>,
    pub localizer_us: Vec<f64>,
}

impl SplTimer for SplWallTimer {
    fn time_cycle<R>(&mut self, cycle: impl FnOnce() -> R) -> R {
        timed(&mut self.cycle_us, cycle)
    }
    fn time_localizer(&mut self, step: impl FnOnce() -> bool) -> bool {
        let start = Instant::now();
        let ran = step();
        if ran {
            self.localizer_us.push(start.elapsed().as_secs_f64() * 1e6);
        }
        ran
    }
}

/// One home robot at the end of an SPL match.
#[derive(Debug, Serialize, PartialEq)]
pub struct SplRobotSummary {
    pub id: u8,
    pub mode: String,
    pub x: f64,
    pub y: f64,
    pub true_x: f64,
    pub true_y: f64,
    pub look_arounds: usize,
    pub falls: usize,
}

/// The summary `match --league spl --json` prints.
#[derive(Debug, Serialize)]
pub struct SplMatchSummary {
    pub league: String,
    pub seed: u64,
    pub sim_seconds: f64,
    pub wall_seconds: f64,
    pub score: Score,
    pub agent_cycles: usize,
    /// The SPL agent cycle (10 ms period), without the localizer process.
    pub agent_cycle_us_p50: f64,
    pub agent_cycle_us_p99: f64,
    /// One run of the localizer process (the separate process of §5.2.3).
    pub localizer_us_p50: f64,
    pub localizer_us_max: f64,
    /// With `--vision images`: the vision's wall time a frame (both cameras'
    /// frames; the bottom one may be smaller), and the renderer's.
    pub vision_ms_p50: Option<f64>,
    pub vision_ms_p99: Option<f64>,
    pub render_ms_p50: Option<f64>,
    #[serde(flatten)]
    pub figures: SplMatchFigures,
    /// Localization with the cameras' hidden offsets uncorrected, after a
    /// manual and after the automatic calibration.
    pub hidden_offsets: HiddenOffsetsFigure,
    pub robots: Vec<SplRobotSummary>,
}

/// The SPL league profile built in.
pub const BUILTIN_SPL_LEAGUE: &str = include_str!("../../../assets/leagues/spl.toml");

/// Five SPL humanoids against five scripted opponents, then the hidden-offsets figure.
pub fn run_spl_match(
    seconds: f64,
    seed: u64,
    vision: VisionMode,
    progress: &mut Progress,
) -> anyhow::Result<SplMatchSummary> {
    let profile = Arc::new(LeagueProfile::from_toml(BUILTIN_SPL_LEAGUE, "assets/leagues/spl.toml")?);
    let kit = SplKit { vision_mode: vision, ..SplKit::builtin(profile.clone()) };
    let params = SplMatchParams::builtin();
    let mut m = SplMatch::new(kit.clone(), params.clone(), seed)?;
    let mut timer = SplWallTimer::default();
    let start = Instant::now();
    while m.time() < seconds - 1e-9 {
        m.step(&mut timer);
        progress.update(m.time());
    }
    let wall = start.elapsed().as_secs_f64();
    let timings = m.vision_timings();
    let vision_ms: Vec<f64> = timings.iter().map(|t| t.vision_us / 1e3).collect();
    let render_ms: Vec<f64> = timings.iter().map(|t| t.render_us / 1e3).collect();
    // The calibration figure stands on detections in either mode: it measures the offsets, not the vision.
    let detections = SplKit { vision_mode: VisionMode::Detections, ..kit.clone() };
    let hidden_offsets = hidden_offsets_figure(&detections, &HiddenOffsetsParams::builtin(), &params, seed)?;
    let [home, away] = m.score();
    let robots = m
        .home()
        .iter()
        .map(|r| {
            let (b, t) = (r.agent.pose(), r.body.pose());
            SplRobotSummary {
                id: r.agent.id(),
                mode: format!("{:?}", r.agent.mode()),
                x: b.position.x,
                y: b.position.y,
                true_x: t.position.x,
                true_y: t.position.y,
                look_arounds: r.agent.look_arounds(),
                falls: r.body.falls(),
            }
        })
        .collect();
    Ok(SplMatchSummary {
        league: profile.league.name().to_string(),
        seed,
        sim_seconds: m.time(),
        wall_seconds: wall,
        score: Score { cyan: u8::try_from(home).unwrap_or(u8::MAX), magenta: u8::try_from(away).unwrap_or(u8::MAX) },
        agent_cycles: timer.cycle_us.len(),
        agent_cycle_us_p50: quantile(&timer.cycle_us, 0.5),
        agent_cycle_us_p99: quantile(&timer.cycle_us, 0.99),
        localizer_us_p50: quantile(&timer.localizer_us, 0.5),
        localizer_us_max: timer.localizer_us.iter().copied().fold(0.0, f64::max),
        vision_ms_p50: touchline_sim::matches::statistics::quantile(&vision_ms, 0.5),
        vision_ms_p99: touchline_sim::matches::statistics::quantile(&vision_ms, 0.99),
        render_ms_p50: touchline_sim::matches::statistics::quantile(&render_ms, 0.5),
        figures: m.figures(),
        hidden_offsets,
        robots,
    })
}

/// The summary `match --scenario kidnap --json` prints.
#[derive(Debug, Serialize)]
pub struct KidnapSummary {
    pub league: String,
    pub scenario: &'static str,
    pub seed: u64,
    pub sim_seconds: f64,
    pub wall_seconds: f64,
    #[serde(flatten)]
    pub figures: KidnapFigures,
}

/// A match in which home robots are teleported, unknown to them, again and again.
pub fn run_kidnap_match(setup: &Setup, seconds: f64, seed: u64) -> KidnapSummary {
    let start = Instant::now();
    let figures =
        run_kidnap(setup.profile.clone(), setup.sim.clone(), setup.agent.clone(), seed, seconds, &mut Untimed);
    KidnapSummary {
        league: setup.profile.league.name().to_string(),
        scenario: "kidnap",
        seed,
        sim_seconds: seconds,
        wall_seconds: start.elapsed().as_secs_f64(),
        figures,
    }
}

/// The summary `match --scenario lob --json` prints.
#[derive(Debug, Serialize)]
pub struct LobSummary {
    pub league: String,
    pub scenario: &'static str,
    pub seed: u64,
    pub wall_seconds: f64,
    #[serde(flatten)]
    pub figures: LobFigures,
}

/// Lobs at the home goal, each played with and without airborne detection.
pub fn run_lob(setup: &Setup, seed: u64) -> LobSummary {
    let start = Instant::now();
    let figures = run_lob_scenario(setup.profile.clone(), &setup.sim, &setup.agent, seed);
    LobSummary {
        league: setup.profile.league.name().to_string(),
        scenario: "lob",
        seed,
        wall_seconds: start.elapsed().as_secs_f64(),
        figures,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_by_nearest_rank() {
        let xs: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(quantile(&xs, 0.5), 50.0);
        assert_eq!(quantile(&xs, 0.99), 99.0);
        assert_eq!(quantile(&[], 0.5), 0.0);
    }

    #[test]
    fn short_match_reports_accuracy() {
        let setup = Setup::load(None).unwrap();
        let s = run_match(&setup, 5.0, 1, &mut Progress::quiet());
        assert_eq!(s.league, "msl");
        assert!(s.agent_cycles >= 5 * 120);
        assert!(s.localization.loc_err_m_median.unwrap() < 0.3);
        assert!(s.localizer_cpu.tribots_cpu_us_p50 > 0.0 && s.localizer_cpu.particle_filter_cpu_us_p50 > 0.0);
        assert_eq!(s.robots.len(), 5);
    }

    #[test]
    fn twins_on_their_own_threads_give_the_figures_of_twins_inline() {
        let setup = Setup::load(None).unwrap();
        let threaded = run_match(&setup, 4.0, 3, &mut Progress::quiet());
        let mut inline = TeamMatch::new(setup.profile.clone(), setup.sim.clone(), setup.agent.clone(), 3);
        let mut timer = MatchTimer::default();
        while inline.sim.time() < 4.0 - 1e-9 {
            inline.step(&mut timer);
        }
        assert_eq!(threaded.localization, inline.localization_figures());
        assert_eq!(threaded.localization.particle_filter.cycles, timer.particle_filter_us.len());
        assert_eq!(threaded.localizer_cpu.tribots_cpu_us_p50 > 0.0, !timer.tribots_us.is_empty());
    }
}
