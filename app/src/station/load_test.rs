//! `touchline load` (issue 8 "Load"): robots sending shared states and
//! world-model details at a fixed rate to one station over loopback, while
//! the station's UI draws at a display's pace, the way the GUI takes its
//! datagrams: each frame drains the socket, then draws (thesis §6.1: the
//! basestation shows every robot live).
//!
//! It reports messages received against sent (against what the fault
//! injector let through, with `--netem`), decode errors, the station
//! thread's CPU time, and each UI frame's wall and CPU time. The robots run
//! on another thread of the same process, so the station's CPU is its own
//! thread's (`/proc/thread-self/schedstat`), and the process total is given
//! beside it.

use crate::gui::{Basestation, FrameDriver, PlotPanel, Preset, Tab, ViewSource};
use crate::runtime::embedded::LiveStation;
use crate::runtime::match_run::quantile;
use crate::setup::Setup;
use crate::station::Station;
use crate::station::numeric_fields::Channel;
use crate::station::view::StationView;
use serde::{Deserialize, Serialize};
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};
use touchline_agent::config::{ConfigError, invalid, parse_toml};

use touchline_net::log::synth::{SynthParams, SyntheticMatch};
use touchline_net::team::netem::{NetemParams, NetemStats};
use touchline_net::team::{TeamMessage, TeamSocket};

pub const BUILTIN: &str = include_str!("../../../assets/station/load_test.toml");

/// `assets/station/load_test.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadParams {
    pub robots: u8,
    pub rate_hz: f64,
    pub seconds: f64,
    pub details: bool,
    pub frame_rate_hz: f64,
    pub window: [f32; 2],
    pub quiet_ms: f64,
    pub half_length: f64,
    pub half_width: f64,
    pub view_m: f64,
    pub line_points: usize,
    pub opponents: u8,
    pub noise_m: f64,
    pub max_speed: f64,
}

impl LoadParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        p.validate().map_err(|m| invalid(source_name, m))?;
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN, "assets/station/load_test.toml").expect("the built-in load_test.toml is valid")
    }

    /// Every value usable; the CLI's overrides are checked here too.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if self.robots == 0 || self.robots > 100 {
            return Err(format!("robots = {}: must be 1..=100", self.robots));
        }
        if !positive(self.rate_hz) || self.rate_hz > 1000.0 {
            return Err(format!("rate_hz = {}: must be above 0 and at most 1000", self.rate_hz));
        }
        if !positive(self.seconds) {
            return Err(format!("seconds = {}: must be positive", self.seconds));
        }
        if !positive(self.frame_rate_hz) || !positive(self.quiet_ms) {
            return Err("frame_rate_hz and quiet_ms must be positive".into());
        }
        if !self.window.iter().all(|&w| w.is_finite() && w >= 100.0) {
            return Err("window must be at least 100 x 100 points".into());
        }
        let sizes_ok = [self.half_length, self.half_width, self.view_m, self.max_speed].into_iter().all(positive);
        if !(sizes_ok && self.noise_m.is_finite() && self.noise_m >= 0.0) {
            return Err("the synthetic field, view, speed and noise must be positive".into());
        }
        Ok(())
    }

    fn synth(&self) -> SynthParams {
        SynthParams {
            robots: self.robots,
            opponents: self.opponents,
            period_s: 1.0 / self.rate_hz,
            half_length: self.half_length,
            half_width: self.half_width,
            view_m: self.view_m,
            line_points: self.line_points,
            noise_m: self.noise_m,
            max_speed: self.max_speed,
        }
    }
}

/// What the robots sent.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Sent {
    pub shared: u64,
    pub details: u64,
    /// What the fault injector did to them, summed over the robots.
    pub netem: Option<NetemStats>,
    /// Periods the sender started late by more than one period.
    pub late_periods: u64,
}

/// The figures of one load run (`touchline load --json`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoadReport {
    pub robots: u8,
    pub rate_hz: f64,
    pub seconds: f64,
    pub netem: Option<NetemParams>,
    pub shared_sent: u64,
    pub details_sent: u64,
    /// Datagrams the network should deliver: all sent, or what `--netem` let through.
    pub datagrams_expected: u64,
    pub shared_received: u64,
    pub details_received: u64,
    /// Expected minus received datagrams (negative: more arrived).
    pub datagrams_lost: i64,
    pub decode_errors: u64,
    pub robots_heard: usize,
    pub max_staleness_ms: f64,
    /// The station thread (socket, decoding and UI): CPU s, and per s of the run.
    pub station_cpu_s: f64,
    pub station_cpu_fraction: f64,
    /// The whole process, robots' sending thread included, CPU s.
    pub process_cpu_s: f64,
    pub wall_s: f64,
    pub ui_frames: usize,
    /// How the basestation was laid out; `None` without the UI.
    pub ui: Option<UiLoad>,
    /// Each frame: the socket drained, the basestation's egui pass and its
    /// tessellation, ms.
    pub ui_frame_ms_p50: f64,
    pub ui_frame_ms_p99: f64,
    pub ui_frame_ms_max: f64,
    /// The same frames' CPU time on the station thread, ms.
    pub ui_frame_cpu_ms_p50: f64,
    pub ui_frame_cpu_ms_p99: f64,
    pub sender_late_periods: u64,
    /// The station socket's receive queue as granted, bytes (`None`: the
    /// kernel's default; see `station_receive_buffer` in the team config).
    pub station_receive_buffer: Option<usize>,
}

#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("load test: {0}")]
    Socket(#[from] std::io::Error),
    #[error("load test: {0}")]
    Params(String),
    #[error("load test: the robots' thread failed")]
    Sender,
}

use crate::runtime::cpu_clock::thread_cpu_s;

/// User plus system CPU time of the whole process so far, s (Linux; 0 elsewhere).
pub fn process_cpu_s() -> f64 {
    // Fields 14 and 15 of /proc/self/stat, after the parenthesised name, in
    // clock ticks; USER_HZ is 100 on every Linux architecture Rust targets.
    const USER_HZ: f64 = 100.0;
    std::fs::read_to_string("/proc/self/stat")
        .ok()
        .and_then(|s| {
            let rest = s.rsplit_once(')')?.1;
            let f: Vec<&str> = rest.split_whitespace().collect();
            Some((f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?) / USER_HZ)
        })
        .unwrap_or(0.0)
}

/// The live station as the UI sees it, counting what it has taken in so
/// that the run knows when the robots have gone quiet.
struct Counted {
    live: LiveStation,
    heard: Arc<AtomicU64>,
}

impl ViewSource for Counted {
    fn snapshot(&mut self) -> StationView {
        let view = self.live.snapshot();
        self.heard.store(view.messages + view.details, Ordering::Relaxed);
        view
    }
}

/// The robots: each its own socket, all stepped by one thread on a fixed
/// schedule, until `seconds` have passed.
fn send(params: &LoadParams, station: SocketAddr, netem: Option<NetemParams>, seed: u64) -> Result<Sent, LoadError> {
    let mut sockets = Vec::new();
    for id in 0..params.robots {
        let mut s = TeamSocket::bind(SocketAddr::from(([127, 0, 0, 1], 0)))?;
        if let Some(n) = netem {
            s.set_netem(n, seed.wrapping_add(u64::from(id)));
        }
        sockets.push(s);
    }
    let mut synth = SyntheticMatch::new(params.synth(), seed);
    let period = Duration::from_secs_f64(1.0 / params.rate_hz);
    let periods = (params.seconds * params.rate_hz).round() as u64;
    let mut sent = Sent::default();
    let start = Instant::now();
    for k in 0..periods {
        let due = start + period.mul_f64(k as f64);
        let now = Instant::now();
        if now < due {
            std::thread::sleep(due - now);
        } else if now - due > period {
            sent.late_periods += 1;
        }
        // Shared state and detail, robot by robot, each from its own socket.
        for (i, m) in synth.step().into_iter().enumerate() {
            let socket = &mut sockets[i / 2];
            match m {
                TeamMessage::Shared(s) => {
                    socket.send_shared(&s, &[station])?;
                    sent.shared += 1;
                }
                TeamMessage::Detail(d) if params.details => {
                    socket.send_detail(&d, &[station])?;
                    sent.details += 1;
                }
                _ => {}
            }
        }
        for s in &mut sockets {
            s.pump();
        }
    }
    // What the fault injector still holds leaves within its delay.
    if let Some(n) = netem {
        let end = Instant::now() + Duration::from_secs_f64((n.delay_ms + n.jitter_ms) / 1000.0 + 0.05);
        while Instant::now() < end {
            for s in &mut sockets {
                s.pump();
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        let mut total = NetemStats::default();
        for s in &sockets {
            let st = s.netem_stats().unwrap_or_default();
            total.offered += st.offered;
            total.lost += st.lost;
            total.duplicated += st.duplicated;
            total.reordered += st.reordered;
            total.delivered += st.delivered;
        }
        sent.netem = Some(total);
    }
    Ok(sent)
}

/// How the basestation under load is laid out (`touchline load --layout`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UiLoad {
    pub preset: Preset,
    /// Plots drawn side by side, each following one field for every robot.
    pub plots: usize,
    /// Every field layer on (the world-model layers drawn for every robot).
    pub all_layers: bool,
}

impl Default for UiLoad {
    /// The basestation as it starts.
    fn default() -> Self {
        UiLoad { preset: Preset::Match, plots: 1, all_layers: false }
    }
}

/// The fields the load's plots follow, in order.
const LOAD_PLOTTED: [&str; 4] =
    ["/robot/localization_quality", "/robot/battery", "/robot/velocity/linear/speed", "/ball/velocity/speed"];

impl UiLoad {
    /// The basestation laid out for the load, a robot inspected.
    fn basestation(&self) -> Basestation {
        let mut b = Basestation::with_preset(self.preset);
        if self.all_layers {
            b.field_mut().layers = touchline_widgets::FieldLayers::all();
        }
        // The preset's own plot first, where the preset puts it; the others
        // split under it, one above the other.
        b.plots.clear();
        if self.plots == 0 {
            for n in b.workspace.plots() {
                b.workspace.close(Tab::Plot(n));
            }
        }
        for (k, path) in LOAD_PLOTTED.iter().cycle().take(self.plots).enumerate() {
            let n = k as u32;
            b.plots.insert(n, PlotPanel::following((Channel::Shared, path)));
            // Equal heights: the k-th split leaves the one above 1/(plots - k + 1).
            b.workspace.open_split(Tab::Plot(n), 1.0 / (self.plots - k + 1) as f32);
        }
        b.team.selected = Some(0);
        b
    }
}

/// Runs the load: robots on another thread, the station and (with `ui`) its
/// basestation UI on this one.
pub fn run_load(
    setup: &Setup,
    params: &LoadParams,
    netem: Option<NetemParams>,
    ui: Option<&UiLoad>,
    seed: u64,
) -> Result<LoadReport, LoadError> {
    params.validate().map_err(LoadError::Params)?;
    let mut station = Station::bind(SocketAddr::from(([127, 0, 0, 1], 0)), setup.profile.clone())?;
    // The station as the team runs it, with the receive queue it configures.
    let receive_buffer = station.serve_team(&setup.team);
    let addr = station.local_addr()?;
    let done = Arc::new(AtomicBool::new(false));
    let sender = {
        let (params, done) = (params.clone(), done.clone());
        std::thread::spawn(move || {
            let r = send(&params, addr, netem, seed);
            done.store(true, Ordering::Release);
            r
        })
    };
    let heard = Arc::new(AtomicU64::new(0));
    let mut source = Counted { live: LiveStation { station, refbox: None }, heard: heard.clone() };
    let (cpu0, process0, wall0) = (thread_cpu_s(), process_cpu_s(), Instant::now());
    let mut frame_ms = Vec::new();
    let mut frame_cpu_ms = Vec::new();
    let quiet = Duration::from_secs_f64(params.quiet_ms / 1000.0);
    let frame_period = Duration::from_secs_f64(1.0 / params.frame_rate_hz);
    let mut last_count = 0;
    let mut last_change = Instant::now();
    if let Some(layout) = ui {
        let size = (params.window[0] as u32, params.window[1] as u32);
        let mut driver = FrameDriver::new(size, params.frame_rate_hz);
        let mut station = layout.basestation();
        let mut next = Instant::now();
        loop {
            let (t0, c0) = (Instant::now(), thread_cpu_s());
            std::hint::black_box(driver.frame(&mut station, &mut source));
            frame_ms.push(t0.elapsed().as_secs_f64() * 1e3);
            frame_cpu_ms.push((thread_cpu_s() - c0) * 1e3);
            let n = heard.load(Ordering::Relaxed);
            if n != last_count {
                (last_count, last_change) = (n, Instant::now());
            }
            if done.load(Ordering::Acquire) && last_change.elapsed() >= quiet {
                break;
            }
            next += frame_period;
            match next.checked_duration_since(Instant::now()) {
                Some(wait) => std::thread::sleep(wait),
                None => next = Instant::now(),
            }
        }
    } else {
        loop {
            source.live.station.poll(frame_period);
            let v = source.live.station.view();
            let n = v.messages + v.details;
            if n != last_count {
                (last_count, last_change) = (n, Instant::now());
            }
            if done.load(Ordering::Acquire) && last_change.elapsed() >= quiet {
                break;
            }
        }
    }
    let station = &mut source.live.station;
    station.drain();
    let (cpu, process, wall) = (thread_cpu_s() - cpu0, process_cpu_s() - process0, wall0.elapsed().as_secs_f64());
    let sent = sender.join().map_err(|_| LoadError::Sender)??;
    let report = station.report();
    let expected = sent.netem.map_or(sent.shared + sent.details, |n| n.delivered);
    let received = report.messages + report.details;
    Ok(LoadReport {
        robots: params.robots,
        rate_hz: params.rate_hz,
        seconds: params.seconds,
        netem,
        shared_sent: sent.shared,
        details_sent: sent.details,
        datagrams_expected: expected,
        shared_received: report.messages,
        details_received: report.details,
        datagrams_lost: expected as i64 - received as i64,
        decode_errors: report.decode_errors,
        robots_heard: report.robots_heard.len(),
        max_staleness_ms: report.max_staleness_ms,
        station_cpu_s: cpu,
        station_cpu_fraction: cpu / wall.max(1e-9),
        process_cpu_s: process,
        wall_s: wall,
        ui: ui.cloned(),
        ui_frames: frame_ms.len(),
        ui_frame_ms_p50: quantile(&frame_ms, 0.5),
        ui_frame_ms_p99: quantile(&frame_ms, 0.99),
        ui_frame_ms_max: frame_ms.iter().copied().fold(0.0, f64::max),
        ui_frame_cpu_ms_p50: quantile(&frame_cpu_ms, 0.5),
        ui_frame_cpu_ms_p99: quantile(&frame_cpu_ms, 0.99),
        sender_late_periods: sent.late_periods,
        station_receive_buffer: receive_buffer,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn short(seconds: f64) -> LoadParams {
        LoadParams { seconds, ..LoadParams::builtin() }
    }

    fn setup() -> Setup {
        Setup::load(None).unwrap()
    }

    #[test]
    fn ten_robots_at_100_hz_lose_nothing_on_loopback() {
        let r = run_load(&setup(), &short(2.0), None, None, 1).unwrap();
        assert_eq!(r.shared_sent, 10 * 200);
        assert_eq!(r.details_sent, 10 * 200);
        assert_eq!(r.shared_received, r.shared_sent, "{r:?}");
        assert_eq!(r.details_received, r.details_sent, "{r:?}");
        assert_eq!(r.datagrams_lost, 0);
        assert_eq!(r.decode_errors, 0);
        assert_eq!(r.robots_heard, 10);
        assert!(r.station_cpu_s > 0.0, "the station thread's CPU is measured: {r:?}");
        assert!(r.station_receive_buffer.is_some(), "the demo team's receive queue is applied: {r:?}");
    }

    #[test]
    fn under_netem_only_what_it_drops_is_missing() {
        let netem: NetemParams = "loss=30%,delay=50,jitter=20,reorder=10%,duplicate=5%".parse().unwrap();
        let r = run_load(&setup(), &LoadParams { robots: 3, ..short(1.0) }, Some(netem), None, 2).unwrap();
        assert_eq!(r.netem, Some(netem));
        let n = r.datagrams_expected;
        assert!(n < r.shared_sent + r.details_sent, "netem dropped some: {r:?}");
        assert_eq!(r.shared_received + r.details_received, n, "{r:?}");
        assert_eq!(r.decode_errors, 0);
        assert_eq!(r.robots_heard, 3);
    }

    #[test]
    fn the_ui_draws_frames_while_the_station_ingests() {
        let r = run_load(
            &setup(),
            &LoadParams { robots: 2, rate_hz: 50.0, ..short(0.5) },
            None,
            Some(&UiLoad::default()),
            3,
        )
        .unwrap();
        assert!(r.ui_frames >= 10, "{r:?}");
        assert!(r.ui_frame_ms_p50 > 0.0);
        assert_eq!(r.datagrams_lost, 0, "{r:?}");
    }

    #[test]
    fn bad_parameters_are_refused() {
        for bad in [
            LoadParams { robots: 0, ..LoadParams::builtin() },
            LoadParams { rate_hz: f64::NAN, ..LoadParams::builtin() },
            LoadParams { seconds: -1.0, ..LoadParams::builtin() },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
            assert!(matches!(run_load(&setup(), &bad, None, None, 0), Err(LoadError::Params(_))));
        }
        let text = BUILTIN.replace("robots = 10", "robots = 10\nextra = 1");
        assert!(LoadParams::from_toml(&text, "x.toml").is_err());
    }

    #[test]
    fn cpu_clocks_read_and_advance() {
        let (t, p) = (thread_cpu_s(), process_cpu_s());
        let mut x = 0u64;
        for i in 0..20_000_000u64 {
            x = x.wrapping_mul(31).wrapping_add(i);
        }
        std::hint::black_box(x);
        assert!(thread_cpu_s() > t);
        assert!(process_cpu_s() >= p);
    }
}
