//! `touchline drive`: the cursor without its window (thesis §6.1.2), for
//! scripts and tests. It sends one robot signed cursor commands at a steady
//! rate for a while, then stops sending — so the robot's dead-man stop is
//! what halts it — and measures from the robot's telemetry what happened.
//! It drives from its own socket, beside a running station: a robot sends
//! its telemetry to whoever drives its cursor, as long as the cursor holds.
//!
//! Figures (one machine, so one wall clock for station, agent and body):
//! - `latency_ms_*`: for each cursor command the simulated body applied,
//!   the body's wall clock when it took the command off the local RTDB
//!   minus the station's stamp in the command's header (set when it was
//!   encoded, just before sending). The body echoes the newest stamp it
//!   applied and when in its sensor frames, the agent passes them on in
//!   its telemetry; each stamp counts once.
//! - `stop_latency_ms`: the last command sent to the first telemetry the
//!   station receives with the measured speed below `stop_speed`; it holds
//!   the dead-man time, the halt, one sensor frame to measure zero speed
//!   and the telemetry's way back. `null` when the robot took no command.
//! - `deadman_latency_ms`: the last command sent to the first telemetry
//!   that shows the dead-man stop holding the robot.
//! - `moved_m`: the distance between the odometry of the first and the
//!   last telemetry heard.

use crate::runtime::match_run::quantile;
use crate::station::Station;
use crate::station::view::StationView;
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;
use std::time::{Duration, Instant};
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::messages::CursorApplied;
use touchline_agent::remote::cursor::{CursorCommand, CursorMotion};
use touchline_agent::remote::grabber::GrabberMode;
use touchline_agent::remote::msl_telemetry::MslTelemetry;
use touchline_agent::worldstate::RobotId;
use touchline_net::codec::CursorRequest;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveParams {
    pub rate_hz: f64,
    pub wait_s: f64,
    pub settle_s: f64,
    pub stop_speed: f64,
    pub hold_settle_s: f64,
}

pub const BUILTIN_DRIVE: &str = include_str!("../../../assets/station/drive.toml");

impl DriveParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !(positive(p.rate_hz)
            && positive(p.wait_s)
            && positive(p.settle_s)
            && positive(p.stop_speed)
            && positive(p.hold_settle_s))
        {
            return Err(invalid(
                source_name,
                "rate_hz, wait_s, settle_s, stop_speed and hold_settle_s must be positive",
            ));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN_DRIVE, "assets/station/drive.toml").expect("the built-in drive.toml is valid")
    }
}

/// What to drive: robot frame, m/s and rad/s, for `seconds`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    pub robot: RobotId,
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
    pub seconds: f64,
}

/// What `touchline drive --json` prints.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct DriveFigures {
    pub robot: RobotId,
    pub commands_sent: u64,
    /// Cursor commands the robot says it took while we drove.
    pub commands_accepted: u64,
    /// Applied commands the latency was measured on.
    pub latency_samples: usize,
    pub latency_ms_p50: f64,
    pub latency_ms_p99: f64,
    pub latency_ms_max: f64,
    pub moved_m: f64,
    pub stop_latency_ms: Option<f64>,
    pub deadman_latency_ms: Option<f64>,
    pub telemetry_received: u64,
}

#[derive(Debug, thiserror::Error)]
pub enum DriveError {
    #[error(
        "robot {robot} did not answer within {wait_s} s: is its agent running, with a body \
         (`touchline sim &` and `touchline agent --robot {robot} &`, with the same --config, and \
         --league spl for a humanoid), and does it share this key? A robot answers only commands \
         signed with its team's key"
    )]
    NotHeard { robot: RobotId, wait_s: f64 },
    #[error("bad drive: {0}")]
    Bad(String),
}

/// Drives with `station` (which must sign its commands) and measures.
pub fn drive(station: &mut Station, d: Drive, p: &DriveParams) -> Result<DriveFigures, DriveError> {
    if !(d.seconds.is_finite() && d.seconds >= 0.0 && [d.vx, d.vy, d.omega].iter().all(|v| v.is_finite())) {
        return Err(DriveError::Bad("velocities and seconds must be finite, seconds not negative".into()));
    }
    let request = |vx, vy, omega| CursorRequest {
        robot: d.robot,
        command: CursorCommand { motion: CursorMotion::Wheels { vx, vy, omega }, strike: None, slot: None, request: 0 },
        grabber: GrabberMode::Off,
        calibrate: None,
    };
    let orders = Orders { hold: request(0.0, 0.0, 0.0), drive: request(d.vx, d.vy, d.omega), seconds: d.seconds };
    run_drive::<MslTelemetry>(station, d.robot, orders, p)
}

/// What a robot's telemetry tells a driver, whatever the robot.
pub(crate) trait DrivenTelemetry: Clone {
    /// The robot's newest telemetry in `view`.
    fn of(view: &StationView, robot: RobotId) -> Option<Self>;
    /// The cursor has the robot: the drive can start.
    fn taken(&self) -> bool;
    fn time(&self) -> f64;
    /// Cursor commands the robot took so far.
    fn commands(&self) -> u32;
    fn applied(&self) -> Option<CursorApplied>;
    fn deadman(&self) -> bool;
    /// At rest: measured below `stop_speed` (wheels), or the walk asked to stand (legs).
    fn stopped(&self, stop_speed: f64) -> bool;
    /// Where its odometry puts it, m.
    fn position(&self) -> (f64, f64);
}

impl DrivenTelemetry for MslTelemetry {
    fn of(view: &StationView, robot: RobotId) -> Option<Self> {
        view.telemetry.get(&robot).cloned()
    }
    fn taken(&self) -> bool {
        true
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn commands(&self) -> u32 {
        self.cursor.commands
    }
    fn applied(&self) -> Option<CursorApplied> {
        self.cursor.applied
    }
    fn deadman(&self) -> bool {
        self.cursor.deadman
    }
    fn stopped(&self, stop_speed: f64) -> bool {
        self.velocity.vx.hypot(self.velocity.vy) < stop_speed
    }
    fn position(&self) -> (f64, f64) {
        (self.odometry.x, self.odometry.y)
    }
}

/// The hold that takes the robot, the order to drive it, and for how long.
pub(crate) struct Orders {
    pub hold: CursorRequest,
    pub drive: CursorRequest,
    pub seconds: f64,
}

/// The drive itself, for any robot whose telemetry is `T`.
pub(crate) fn run_drive<T: DrivenTelemetry>(
    station: &mut Station,
    robot: RobotId,
    orders: Orders,
    p: &DriveParams,
) -> Result<DriveFigures, DriveError> {
    let mut f = DriveFigures { robot, ..Default::default() };
    let period = Duration::from_secs_f64(1.0 / p.rate_hz);
    // A robot sends its telemetry to whoever drives it, so the drive takes
    // it first: held still until its telemetry answers, which gives the
    // odometry a start.
    let heard_by = Instant::now() + Duration::from_secs_f64(p.wait_s);
    let mut next_hold = Instant::now();
    while !T::of(station.view(), robot).is_some_and(|t| t.taken()) {
        if Instant::now() > heard_by {
            return Err(DriveError::NotHeard { robot, wait_s: p.wait_s });
        }
        if Instant::now() >= next_hold {
            // Not sent means not known or not reachable: the wait says so in the end.
            let _ = station.remote(crate::station::RemoteCommand::Cursor(orders.hold.clone()));
            next_hold += period;
        }
        station.poll(period.min(Duration::from_millis(5)));
    }
    // Holds still in flight when the first answer came are taken after it:
    // the count starts from a telemetry that follows them.
    let settled = Instant::now() + Duration::from_secs_f64(p.hold_settle_s);
    while Instant::now() < settled {
        station.poll(settled.saturating_duration_since(Instant::now()));
    }
    let first = T::of(station.view(), robot).expect("heard above");
    let taken_before = first.commands();
    let mut last_time = first.time();
    let mut stamps = BTreeSet::new();
    let mut latencies = Vec::new();
    let start = Instant::now();
    let end = start + Duration::from_secs_f64(orders.seconds);
    let mut next = start;
    let mut last_sent = None;
    let mut latest = first.clone();
    // Takes in what arrived; returns the telemetry that is new.
    let mut heard = |station: &mut Station, wait: Duration, f: &mut DriveFigures| {
        station.poll(wait);
        while station.poll(Duration::ZERO) {}
        let t = T::of(station.view(), robot)?;
        if t.time() <= last_time {
            return None;
        }
        last_time = t.time();
        f.telemetry_received += 1;
        if let Some(a) = t.applied()
            && stamps.insert(a.stamp_unix_us)
        {
            latencies.push(a.at_unix_us.saturating_sub(a.stamp_unix_us) as f64 / 1000.0);
        }
        Some(t)
    };
    while Instant::now() < end {
        if Instant::now() >= next {
            if station.remote(crate::station::RemoteCommand::Cursor(orders.drive.clone())).is_ok() {
                f.commands_sent += 1;
                last_sent = Some(Instant::now());
            }
            next += period;
        }
        if let Some(t) = heard(station, next.saturating_duration_since(Instant::now()).min(period), &mut f) {
            latest = t;
        }
    }
    let stopped_by = Instant::now() + Duration::from_secs_f64(p.settle_s);
    while Instant::now() < stopped_by && (f.stop_latency_ms.is_none() || f.deadman_latency_ms.is_none()) {
        let Some(t) = heard(station, Duration::from_millis(5), &mut f) else { continue };
        let since = last_sent.map_or(0.0, |s| s.elapsed().as_secs_f64() * 1000.0);
        // A robot that took no command never moved for us: nothing to stop.
        if t.commands() == taken_before {
            latest = t;
            continue;
        }
        if f.deadman_latency_ms.is_none() && t.deadman() {
            f.deadman_latency_ms = Some(since);
        }
        if f.stop_latency_ms.is_none() && t.stopped(p.stop_speed) {
            f.stop_latency_ms = Some(since);
        }
        latest = t;
    }
    f.commands_accepted = u64::from(latest.commands().wrapping_sub(taken_before));
    let ((x0, y0), (x1, y1)) = (first.position(), latest.position());
    f.moved_m = (x1 - x0).hypot(y1 - y0);
    f.latency_samples = latencies.len();
    f.latency_ms_p50 = quantile(&latencies, 0.5);
    f.latency_ms_p99 = quantile(&latencies, 0.99);
    f.latency_ms_max = latencies.iter().copied().fold(0.0, f64::max);
    Ok(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_parameters_load_and_nonsense_is_refused() {
        let p = DriveParams::builtin();
        assert!(p.rate_hz > 1.0 / 0.3, "the rate must beat the dead-man time");
        let bad = BUILTIN_DRIVE.replace("rate_hz = 50.0", "rate_hz = -1.0");
        assert!(DriveParams::from_toml(&bad, "x.toml").is_err());
    }
}
