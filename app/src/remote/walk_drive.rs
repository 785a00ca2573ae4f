//! `touchline drive --league spl`: the NAO cursor without its window
//! (thesis §6.2.4), as [`crate::remote::drive`] is the wheeled one's. It
//! sends one humanoid signed walk commands (fractions of the walk's full
//! step in x, y and θ, and a step frequency) at a steady rate, then none, so
//! that the robot's dead-man stop halts it, and measures from the robot's
//! telemetry what happened. The figures are the wheeled drive's:
//!
//! - `latency_ms_*`: for each cursor command the body applied, the body's
//!   wall clock when it took the command off the RTDB (or out of LoLA's
//!   reply) minus the station's stamp in the command's header, echoed by the
//!   body in its frames and by the agent in its telemetry; each stamp once.
//! - `deadman_latency_ms`: the last command sent to the first telemetry
//!   showing the dead-man stop holding the robot.
//! - `stop_latency_ms`: the last command sent to the first telemetry whose
//!   walk request stands; the walk engine then brings the body to rest
//!   within its own deceleration.
//! - `moved_m`: how far the walk's odometry in the first and the last
//!   telemetry heard are apart.

use crate::remote::drive::{DriveError, DriveFigures, DriveParams};
use crate::runtime::match_run::quantile;
use crate::station::{RemoteCommand, Station};
use std::collections::BTreeSet;
use std::time::{Duration, Instant};
use touchline_agent::remote::cursor::{CursorCommand, CursorMotion};
use touchline_agent::remote::grabber::GrabberMode;
use touchline_agent::worldstate::RobotId;
use touchline_net::codec::CursorRequest;

/// What to walk: fractions of the full step (−1…1) at `step_hz`, for `seconds`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkDrive {
    pub robot: RobotId,
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub step_hz: f64,
    pub seconds: f64,
}

/// Walks robot `d.robot` with `station` (which must sign its commands) and measures.
pub fn walk_drive(station: &mut Station, d: WalkDrive, p: &DriveParams) -> Result<DriveFigures, DriveError> {
    let fractions = [d.x, d.y, d.theta];
    if !(d.seconds.is_finite() && d.seconds >= 0.0 && fractions.iter().all(|v| v.is_finite() && v.abs() <= 1.0)) {
        return Err(DriveError::Bad("walk fractions must be within -1..1, seconds finite and not negative".into()));
    }
    if !(d.step_hz.is_finite() && d.step_hz > 0.0) {
        return Err(DriveError::Bad("the step frequency must be positive".into()));
    }
    let mut f = DriveFigures { robot: d.robot, ..Default::default() };
    let request = |x, y, theta| CursorRequest {
        robot: d.robot,
        command: CursorCommand {
            motion: CursorMotion::Walk { x, y, theta, step_hz: d.step_hz },
            strike: None,
            slot: None,
            request: 0,
        },
        grabber: GrabberMode::Off,
        calibrate: None,
    };
    let period = Duration::from_secs_f64(1.0 / p.rate_hz);
    // Held still until its telemetry answers: the cursor has it then.
    let hold = request(0.0, 0.0, 0.0);
    let heard_by = Instant::now() + Duration::from_secs_f64(p.wait_s);
    let mut next_hold = Instant::now();
    while !station.view().humanoid.get(&d.robot).is_some_and(|t| t.cursor_active) {
        if Instant::now() > heard_by {
            return Err(DriveError::NotHeard { robot: d.robot, wait_s: p.wait_s });
        }
        if Instant::now() >= next_hold {
            let _ = station.remote(RemoteCommand::Cursor(hold.clone()));
            next_hold += period;
        }
        station.poll(period.min(Duration::from_millis(5)));
    }
    let settled = Instant::now() + Duration::from_secs_f64(p.hold_settle_s);
    while Instant::now() < settled {
        station.poll(settled.saturating_duration_since(Instant::now()));
    }
    let first = station.view().humanoid[&d.robot].clone();
    let taken_before = first.cursor_commands;
    let mut last_time = first.time;
    let mut stamps = BTreeSet::new();
    let mut latencies = Vec::new();
    let walk = request(d.x, d.y, d.theta);
    let start = Instant::now();
    let end = start + Duration::from_secs_f64(d.seconds);
    let mut next = start;
    let mut last_sent = None;
    let mut latest = first.clone();
    let mut heard = |station: &mut Station, wait: Duration, f: &mut DriveFigures| {
        station.poll(wait);
        while station.poll(Duration::ZERO) {}
        let t = station.view().humanoid.get(&d.robot).cloned()?;
        if t.time <= last_time {
            return None;
        }
        last_time = t.time;
        f.telemetry_received += 1;
        if let Some(a) = t.cursor_applied
            && stamps.insert(a.stamp_unix_us)
        {
            latencies.push(a.at_unix_us.saturating_sub(a.stamp_unix_us) as f64 / 1000.0);
        }
        Some(t)
    };
    while Instant::now() < end {
        if Instant::now() >= next {
            if station.remote(RemoteCommand::Cursor(walk.clone())).is_ok() {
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
        if t.cursor_commands == taken_before {
            latest = t;
            continue;
        }
        if f.deadman_latency_ms.is_none() && t.deadman {
            f.deadman_latency_ms = Some(since);
        }
        if f.stop_latency_ms.is_none() && t.walk.step_frequency == 0.0 {
            f.stop_latency_ms = Some(since);
        }
        latest = t;
    }
    f.commands_accepted = u64::from(latest.cursor_commands.wrapping_sub(taken_before));
    f.moved_m = first.odometry.position.distance(latest.odometry.position);
    f.latency_samples = latencies.len();
    f.latency_ms_p50 = quantile(&latencies, 0.5);
    f.latency_ms_p99 = quantile(&latencies, 0.99);
    f.latency_ms_max = latencies.iter().copied().fold(0.0, f64::max);
    Ok(f)
}
