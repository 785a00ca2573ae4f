//! The Cursor role (thesis §6.1.2 for CAMBADA, §6.2.4 for the NAO): the
//! robot does what the operator's cursor says — velocities for the wheels,
//! walk fractions and a step frequency for a humanoid, kicks and passes with
//! a power, the grabber's mode, a slot behaviour — and nothing else.
//!
//! It is the most dangerous thing Touchline does, so the role owns two
//! safeties: a dead-man stop (no command for `deadman_s` and the robot
//! stops, whatever the last command said), and a kick or pass only while the
//! barrier is active (a ball in the gap: on CAMBADA the kicker's own
//! microcontroller insists on it, §6.1.2.1). Velocities are clamped to the
//! role's limits; a kick is taken once, not repeated by every cycle.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::Twist2;
use serde::{Deserialize, Serialize};

/// The role's limits, from `assets/agent/cursor.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CursorParams {
    /// With no command for this long the robot stops, s.
    pub deadman_s: f64,
    /// Wheeled: largest linear speed, m/s, and angular speed, rad/s.
    pub max_speed: f64,
    pub max_omega: f64,
    /// Humanoid: the step frequency range, Hz.
    pub min_step_hz: f64,
    pub max_step_hz: f64,
    /// A kick asked for this long without a ball in the gap is dropped, s.
    pub kick_wait_s: f64,
    /// Wheeled: the ball's speed of a full-power kick and pass, m/s.
    pub kick_speed: f64,
    pub pass_speed: f64,
    /// With no command for this long the cursor lets the robot go back to
    /// its own play; until then the dead-man stop holds it, s.
    pub release_s: f64,
    /// The robot's telemetry to the station: this often while the cursor
    /// is engaged, and this often otherwise, s.
    pub telemetry_period_s: f64,
    pub idle_telemetry_period_s: f64,
}

/// The longest slot-behaviour name a cursor command carries, bytes.
pub const MAX_SLOT_NAME: usize = 32;

pub const BUILTIN_CURSOR: &str = include_str!("../../../assets/agent/cursor.toml");

impl CursorParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(p.deadman_s) || !positive(p.max_speed) || !positive(p.max_omega) || !positive(p.kick_wait_s) {
            return Err(invalid(source_name, "deadman_s, max_speed, max_omega and kick_wait_s must be positive"));
        }
        if !(positive(p.kick_speed) && positive(p.pass_speed) && p.release_s.is_finite() && p.release_s >= p.deadman_s)
        {
            return Err(invalid(
                source_name,
                "kick_speed and pass_speed must be positive, release_s at least deadman_s",
            ));
        }
        if !positive(p.telemetry_period_s) || !positive(p.idle_telemetry_period_s) {
            return Err(invalid(source_name, "the telemetry periods must be positive"));
        }
        if !(positive(p.min_step_hz) && p.max_step_hz >= p.min_step_hz) {
            return Err(invalid(source_name, "the step frequency range must be positive and ordered"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN_CURSOR, "assets/agent/cursor.toml").expect("the built-in cursor.toml is valid")
    }
}

/// How the operator wants the robot to move.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum CursorMotion {
    /// Robot frame: vx forward, vy left, m/s; omega counter-clockwise, rad/s.
    Wheels { vx: f64, vy: f64, omega: f64 },
    /// Omnidirectional walk: fractions of the largest step in x, y and θ
    /// (−1…1), and the step frequency, Hz (the Aldebaran walk's parameters).
    Walk { x: f64, y: f64, theta: f64, step_hz: f64 },
}

impl CursorMotion {
    pub const STOP: CursorMotion = CursorMotion::Wheels { vx: 0.0, vy: 0.0, omega: 0.0 };

    /// The same motion within the role's limits (NaN counts as zero).
    pub fn clamped(self, p: &CursorParams) -> CursorMotion {
        let c = |v: f64, lim: f64| if v.is_finite() { v.clamp(-lim, lim) } else { 0.0 };
        match self {
            CursorMotion::Wheels { vx, vy, omega } => {
                let (mut vx, mut vy) = (c(vx, p.max_speed), c(vy, p.max_speed));
                let speed = vx.hypot(vy);
                if speed > p.max_speed {
                    vx *= p.max_speed / speed;
                    vy *= p.max_speed / speed;
                }
                CursorMotion::Wheels { vx, vy, omega: c(omega, p.max_omega) }
            }
            CursorMotion::Walk { x, y, theta, step_hz } => CursorMotion::Walk {
                x: c(x, 1.0),
                y: c(y, 1.0),
                theta: c(theta, 1.0),
                step_hz: if step_hz.is_finite() { step_hz.clamp(p.min_step_hz, p.max_step_hz) } else { p.min_step_hz },
            },
        }
    }

    pub fn is_still(&self) -> bool {
        match *self {
            CursorMotion::Wheels { vx, vy, omega } => vx == 0.0 && vy == 0.0 && omega == 0.0,
            CursorMotion::Walk { x, y, theta, .. } => x == 0.0 && y == 0.0 && theta == 0.0,
        }
    }

    /// The wheeled velocity, robot frame (a walk has none: its agent maps the fractions).
    pub fn twist(&self) -> Option<Twist2> {
        match *self {
            CursorMotion::Wheels { vx, vy, omega } => Some(Twist2 { vx, vy, omega }),
            CursorMotion::Walk { .. } => None,
        }
    }
}

/// Kick or pass, with a power from 0 to 1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Strike {
    Kick { power: f64 },
    Pass { power: f64 },
}

/// One command from the cursor. `strike` and `slot` are one-shot: each
/// command that carries one asks for it once (`request` tells repeats apart).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CursorCommand {
    pub motion: CursorMotion,
    pub strike: Option<Strike>,
    /// A slot behaviour to play, by name (humanoid).
    pub slot: Option<String>,
    /// Rises with each new strike or slot the operator asks for.
    pub request: u32,
}

/// What the role asks of the robot this cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct CursorOutput {
    pub motion: CursorMotion,
    /// Fire now (only with the barrier active).
    pub strike: Option<Strike>,
    /// Start this slot behaviour now.
    pub slot: Option<String>,
    /// The dead-man stop holds the robot.
    pub deadman: bool,
}

/// The role's state between cycles.
#[derive(Clone, Debug)]
pub struct Cursor {
    params: CursorParams,
    last: Option<(f64, CursorCommand)>,
    /// The newest request already acted on (or dropped).
    done_request: Option<u32>,
    /// A strike waiting for the barrier: when asked, what, and its request.
    pending_strike: Option<(f64, Strike, u32)>,
    deadman_stops: u64,
    was_deadman: bool,
}

impl Cursor {
    pub fn new(params: CursorParams) -> Self {
        Self { params, last: None, done_request: None, pending_strike: None, deadman_stops: 0, was_deadman: false }
    }

    /// Takes a command that arrived at agent time `now`.
    pub fn command(&mut self, now: f64, command: CursorCommand) {
        let waiting = self.pending_strike.is_some_and(|(_, _, r)| r == command.request);
        if self.done_request != Some(command.request)
            && !waiting
            && let Some(strike) = command.strike
        {
            self.pending_strike = Some((now, strike, command.request));
        }
        self.last = Some((now, command));
    }

    /// This cycle's motion and actions at agent time `now`; `barrier`: a
    /// ball is held in the gap.
    pub fn cycle(&mut self, now: f64, barrier: bool) -> CursorOutput {
        let fresh = self.last.as_ref().filter(|(at, _)| now - at <= self.params.deadman_s);
        let Some((_, command)) = fresh else {
            if !self.was_deadman && self.last.is_some() {
                self.deadman_stops += 1;
            }
            self.was_deadman = self.last.is_some();
            self.pending_strike = None;
            return CursorOutput { motion: CursorMotion::STOP, strike: None, slot: None, deadman: self.last.is_some() };
        };
        self.was_deadman = false;
        let motion = command.motion.clamped(&self.params);
        let request = command.request;
        let slot = command.slot.clone().filter(|_| self.done_request != Some(request));
        let mut strike = None;
        if let Some((asked, s, r)) = self.pending_strike {
            if barrier {
                strike = Some(s);
                self.pending_strike = None;
                self.done_request = Some(r);
            } else if now - asked > self.params.kick_wait_s {
                self.pending_strike = None;
                self.done_request = Some(r);
            }
        }
        if slot.is_some() || (command.strike.is_none() && self.pending_strike.is_none()) {
            self.done_request = Some(request);
        }
        CursorOutput { motion, strike, slot, deadman: false }
    }

    /// The cursor steers the robot at agent time `now`: it has had a command
    /// within `release_s` (the dead-man stop holds it after `deadman_s`).
    pub fn engaged(&self, now: f64) -> bool {
        self.last.as_ref().is_some_and(|(at, _)| now - at <= self.params.release_s)
    }

    /// The newest command taken, and when.
    pub fn last(&self) -> Option<&(f64, CursorCommand)> {
        self.last.as_ref()
    }

    pub fn params(&self) -> &CursorParams {
        &self.params
    }

    /// Times the dead-man stop has caught a robot left moving.
    pub fn deadman_stops(&self) -> u64 {
        self.deadman_stops
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn drive(vx: f64, request: u32, strike: Option<Strike>) -> CursorCommand {
        CursorCommand { motion: CursorMotion::Wheels { vx, vy: 0.0, omega: 0.0 }, strike, slot: None, request }
    }

    #[test]
    fn with_no_command_for_the_deadman_time_the_robot_stops() {
        let p = CursorParams::builtin();
        let mut c = Cursor::new(p.clone());
        c.command(0.0, drive(1.0, 0, None));
        assert_eq!(c.cycle(p.deadman_s * 0.9, false).motion.twist().unwrap().vx, 1.0);
        let late = c.cycle(p.deadman_s * 1.1, false);
        assert!(late.deadman && late.motion.is_still());
        assert_eq!(c.deadman_stops(), 1);
        // Still stopped next cycle, counted once; a new command moves it again.
        assert!(c.cycle(p.deadman_s * 1.5, false).motion.is_still());
        assert_eq!(c.deadman_stops(), 1);
        c.command(1.0, drive(0.5, 0, None));
        assert!(!c.cycle(1.01, false).deadman);
    }

    #[test]
    fn the_cursor_lets_the_robot_go_only_after_release_s() {
        let p = CursorParams::builtin();
        let mut c = Cursor::new(p.clone());
        assert!(!c.engaged(0.0));
        c.command(1.0, drive(1.0, 0, None));
        assert!(c.engaged(1.0 + p.deadman_s * 2.0) && c.engaged(1.0 + p.release_s));
        assert!(!c.engaged(1.0 + p.release_s * 1.01));
        let bad = BUILTIN_CURSOR.replace("release_s = ", "release_s = 0.01 #");
        assert!(CursorParams::from_toml(&bad, "x.toml").is_err());
    }

    #[test]
    fn a_robot_never_commanded_stands_still_without_a_deadman_alarm() {
        let mut c = Cursor::new(CursorParams::builtin());
        let out = c.cycle(5.0, false);
        assert!(out.motion.is_still() && !out.deadman);
        assert_eq!(c.deadman_stops(), 0);
    }

    #[test]
    fn a_kick_waits_for_the_barrier_fires_once_and_is_dropped_if_no_ball_comes() {
        let p = CursorParams::builtin();
        let mut c = Cursor::new(p.clone());
        let kick = Some(Strike::Kick { power: 0.8 });
        c.command(0.0, drive(0.0, 1, kick));
        assert_eq!(c.cycle(0.01, false).strike, None);
        assert_eq!(c.cycle(0.02, true).strike, kick);
        // The same command repeated by the cursor does not kick again.
        c.command(0.05, drive(0.0, 1, kick));
        assert_eq!(c.cycle(0.06, true).strike, None);
        // A new request with no ball for longer than kick_wait_s is dropped.
        c.command(0.1, drive(0.0, 2, kick));
        for k in 1..=10 {
            let t = 0.1 + k as f64 * p.kick_wait_s / 5.0;
            c.command(t, drive(0.0, 2, kick));
            c.cycle(t, false);
        }
        let t = 0.1 + 2.1 * p.kick_wait_s;
        c.command(t, drive(0.0, 2, kick));
        assert_eq!(c.cycle(t, true).strike, None);
    }

    #[test]
    fn speeds_are_clamped_to_the_roles_limits() {
        let p = CursorParams::builtin();
        let fast = CursorMotion::Wheels { vx: 10.0, vy: 10.0, omega: -99.0 }.clamped(&p);
        let t = fast.twist().unwrap();
        assert!((t.vx.hypot(t.vy) - p.max_speed).abs() < 1e-9 && t.omega == -p.max_omega);
        let walk = CursorMotion::Walk { x: 2.0, y: f64::NAN, theta: -3.0, step_hz: 100.0 }.clamped(&p);
        assert_eq!(walk, CursorMotion::Walk { x: 1.0, y: 0.0, theta: -1.0, step_hz: p.max_step_hz });
    }

    #[test]
    fn a_slot_behaviour_starts_once_per_request() {
        let mut c = Cursor::new(CursorParams::builtin());
        let walk = CursorMotion::Walk { x: 0.0, y: 0.0, theta: 0.0, step_hz: 2.0 };
        let cmd = |request| CursorCommand { motion: walk, strike: None, slot: Some("kick_left".into()), request };
        c.command(0.0, cmd(1));
        assert_eq!(c.cycle(0.01, false).slot.as_deref(), Some("kick_left"));
        c.command(0.02, cmd(1));
        assert_eq!(c.cycle(0.03, false).slot, None);
        c.command(0.04, cmd(2));
        assert_eq!(c.cycle(0.05, false).slot.as_deref(), Some("kick_left"));
    }
}
