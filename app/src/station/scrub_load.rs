//! `touchline load --scrub MINUTES` (issue 22's replay figure): the "Replay"
//! layout's frame time while the operator drags the log player's cursor
//! back and forth over a long log, the plots following it. The log is a
//! synthetic team's (the logging figures' [`SyntheticMatch`]), written in
//! memory, so the figure needs no recorded match. The frames run as the
//! window runs them ([`FrameDriver`]).

use crate::gui::{Basestation, FrameDriver, Preset, ViewSource};
use crate::runtime::cpu_clock::thread_cpu_s;
use crate::runtime::match_run::quantile;
use crate::setup::Setup;
use crate::station::view::StationView;
use serde::Serialize;
use std::time::{Duration, Instant};
use touchline_net::log::message::LogRecord;
use touchline_net::log::recorder::RecorderParams;
use touchline_net::log::synth::{SynthParams, SyntheticMatch};
use touchline_net::log::writer::LogWriter;

/// The window the layout is drawn at, points.
const WINDOW: (u32, u32) = (1280, 800);
/// The synthetic team: ten robots, so that every series has ten lines.
const ROBOTS: u8 = 10;
/// Before this the log's robots are still being heard for the first time, s.
const FIRST_SECOND_S: f64 = 1.0;
/// The display's rate the frames are run at.
const FRAME_RATE_HZ: f64 = 60.0;
/// Frames for one sweep of the cursor from the start to the end.
const SWEEP_FRAMES: usize = 240;
/// How long the plots may take to sample the log before the frames are timed.
const SAMPLING_LIMIT: Duration = Duration::from_secs(600);
/// The wall-clock time of the log's first record (any instant will do).
const LOG_START_NS: u64 = 1_765_000_000_000_000_000;
/// Each robot's share follows the previous one by this much, ns.
const ROBOT_STAGGER_NS: u64 = 7_000_000;
/// Send to receipt of each synthetic datagram, ns.
const LATENCY_NS: u64 = 2_000_000;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScrubReport {
    pub log_minutes: f64,
    pub log_bytes: usize,
    pub log_messages: usize,
    pub robots: u8,
    /// How long the plots took to sample the whole log, on their own thread, s.
    pub plot_sampling_s: f64,
    pub frames: usize,
    /// Each frame: a seek, the basestation's egui pass and its tessellation.
    pub frame_ms_p50: f64,
    pub frame_ms_p99: f64,
    pub frame_ms_max: f64,
    pub frame_cpu_ms_p50: f64,
    pub frame_cpu_ms_p99: f64,
    /// The fewest robots a scrubbed frame showed (all ten, past the log's first second).
    pub robots_shown_min: usize,
}

/// A source with nothing live: the replay is all there is to see.
struct Idle(StationView);

impl ViewSource for Idle {
    fn snapshot(&mut self) -> StationView {
        self.0.clone()
    }
}

/// `minutes` of the synthetic team as one merged MCAP, and its message count.
pub fn synthetic_log(minutes: f64, seed: u64) -> Result<(Vec<u8>, usize), String> {
    let synth = SynthParams { robots: ROBOTS, ..SynthParams::MSL_FIVE };
    let mut team = SyntheticMatch::new(synth, seed);
    let period_ns = (synth.period_s * 1e9) as u64;
    let steps = (minutes * 60.0 / synth.period_s).round() as u64;
    let mut writer = LogWriter::new(std::io::Cursor::new(Vec::new()), RecorderParams::builtin().merged_options())
        .map_err(|e| e.to_string())?;
    let mut messages = 0;
    for step in 0..steps {
        let records: Vec<LogRecord> = (team.step().iter().enumerate())
            .map(|(k, m)| {
                let t = LOG_START_NS + step * period_ns + k as u64 * ROBOT_STAGGER_NS;
                LogRecord::new(m, t, t - LATENCY_NS)
            })
            .collect();
        messages += records.len();
        writer.write_grouped(&records).map_err(|e| e.to_string())?;
    }
    Ok((writer.finish().map_err(|e| e.to_string())?.into_inner(), messages))
}

/// The cursor of frame `k`: a drag from the start to the end and back.
fn sweep(k: usize, duration_s: f64) -> f64 {
    let phase = (k % (2 * SWEEP_FRAMES)) as f64 / SWEEP_FRAMES as f64;
    duration_s * if phase <= 1.0 { phase } else { 2.0 - phase }
}

/// Times `frames` frames of the "Replay" layout scrubbing `minutes` of log.
pub fn run_scrub(setup: &Setup, minutes: f64, frames: usize, seed: u64) -> Result<ScrubReport, String> {
    let (bytes, log_messages) = synthetic_log(minutes, seed)?;
    let log_bytes = bytes.len();
    let mut source = Idle(StationView::empty(setup.profile.clone()));
    let mut station = Basestation::with_preset(Preset::Replay);
    station.player.open_bytes(bytes, "synthetic log", setup.profile.clone());
    station.team.selected = Some(0);
    let mut driver = FrameDriver::new(WINDOW, FRAME_RATE_HZ);
    let sampling = Instant::now();
    driver.frame(&mut station, &mut source);
    while station.plots.values().any(|p| p.sampling()) {
        if sampling.elapsed() > SAMPLING_LIMIT {
            return Err(format!("the plots did not sample the log within {} s", SAMPLING_LIMIT.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(50));
        driver.frame(&mut station, &mut source);
    }
    let plot_sampling_s = sampling.elapsed().as_secs_f64();
    let duration_s = station.player.clock().map_or(0.0, |c| c.duration_s());
    let (mut wall, mut cpu) = (Vec::with_capacity(frames), Vec::with_capacity(frames));
    let mut robots_shown_min = usize::MAX;
    for k in 0..frames {
        let (t0, c0) = (Instant::now(), thread_cpu_s());
        station.player.seek_s(sweep(k, duration_s));
        std::hint::black_box(driver.frame(&mut station, &mut source));
        wall.push(t0.elapsed().as_secs_f64() * 1e3);
        cpu.push((thread_cpu_s() - c0) * 1e3);
        if sweep(k, duration_s) >= FIRST_SECOND_S {
            robots_shown_min = robots_shown_min.min(station.last_view().map_or(0, |v| v.robots.len()));
        }
    }
    Ok(ScrubReport {
        log_minutes: minutes,
        log_bytes,
        log_messages,
        robots: ROBOTS,
        plot_sampling_s,
        frames,
        frame_ms_p50: quantile(&wall, 0.5),
        frame_ms_p99: quantile(&wall, 0.99),
        frame_ms_max: wall.iter().copied().fold(0.0, f64::max),
        frame_cpu_ms_p50: quantile(&cpu, 0.5),
        frame_cpu_ms_p99: quantile(&cpu, 0.99),
        robots_shown_min: if robots_shown_min == usize::MAX { 0 } else { robots_shown_min },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cursor_sweeps_to_the_end_and_back() {
        assert_eq!(sweep(0, 100.0), 0.0);
        assert_eq!(sweep(SWEEP_FRAMES, 100.0), 100.0);
        assert_eq!(sweep(SWEEP_FRAMES + SWEEP_FRAMES / 2, 100.0), 50.0);
        assert_eq!(sweep(2 * SWEEP_FRAMES, 100.0), 0.0);
    }

    #[test]
    fn a_short_scrub_replays_the_synthetic_log_with_its_plots_sampled() {
        let r = run_scrub(&Setup::load(None).unwrap(), 0.5, 40, 1).unwrap();
        assert_eq!(r.frames, 40);
        assert!(r.log_messages > 0 && r.log_bytes > 0);
        assert!(r.frame_ms_max > 0.0);
        assert_eq!(r.robots_shown_min, usize::from(ROBOTS), "every scrubbed frame shows the team");
    }
}
