//! Trajectory generator *mov2d*, thesis §4.7: Algorithm 7 (the iterative
//! heuristic for the plateau velocity of a 2D movement), Algorithm 8 (the
//! degenerate movement: the plateau speed is reduced when the two ramps do
//! not fit between the end points) and Algorithm 9 (*motion comp*: the
//! trajectory points every period Ta).
//!
//! A movement from (p_i, v_i) to (p_f, v_f) has three phases: a ramp at
//! a₁* from v_i to the plateau velocity v_p, a straight run at v_p from p_α
//! to p_ω, and a ramp at a₃* from v_p to v_f. The plan is one 2D vector
//! profile, so both axes start and arrive together by construction.
//!
//! Adaptations, each where the thesis is silent or has a typo:
//! - Alg. 9 lines 4 and 8 read `a = Δv·a*`; the acceleration is `Δv̂·a*`.
//! - Alg. 9 rounds the ramps up to whole periods and restarts each phase at
//!   p_α / p_ω, which overshoots the ramp's velocity and makes the points
//!   jump. Here the points sample one continuous velocity profile at
//!   t = k·Ta, so the speed and acceleration limits hold at every sample;
//!   the plateau (n₂, undefined there) lasts (s_π·v_p)/|v_p|², so the profile
//!   ends within φ's ε of p_f ([`Mov2dPlan::end_miss`]).
//! - The update weight k of h is capped at 1: past that h would extrapolate
//!   beyond v_π and the plateau could exceed v_p*.
//! - The velocity command for the next period is the profile's velocity at
//!   t = Ta: Alg. 9's first step (v_i + a₁·Ta) when phase 1 lasts a period.
//! - A final speed above the maximum is an error (the thesis does not say);
//!   a current speed above it is accepted and only ramps down.
//! - Already at the target (within `arrival_distance`) with a velocity one
//!   period of acceleration from v_f: the plan is empty and the command v_f.
//! - The thesis has no solution when the target is too near to stop or
//!   turn on (it would need an overshoot); Alg. 8 then fails, and so does
//!   this ([`Mov2dError::NoViablePlateau`]). A target behind a moving robot
//!   is fine: v_p points back and phase 1 brakes through zero.
//! - Replanning every period ([`mov2d_command`]) falls back on the plain
//!   phase-3 ramp near the end of a movement to v_f ≠ 0, where Alg. 8's
//!   plateau speeds v_p*·λⁿ cannot match the speed the robot has.
//!
//! The thesis found the approach good only for movements from and to rest;
//! replanned every period towards a v_f ≠ 0 it still fails most runs near
//! the end ([`touchline_sim::scenarios::mov2d_sweep`]). Planned once and followed with
//! [`Mov2dPlan::command_at`] it reaches every converged end state.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::{Field, Point2, Vec2};
use serde::{Deserialize, Serialize};

/// Parameters of the generator, the `[mov2d]` section of
/// `assets/agent/mov2d.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mov2dParams {
    /// Ta: the control period the points are spaced by, s.
    pub period: f64,
    /// ε of the convergence criterion φ: the change of the plateau
    /// displacement between iterations, m.
    pub epsilon: f64,
    /// Iterations of Alg. 7 (Alg. 8's restarts included) before giving up.
    pub max_iterations: usize,
    /// λ of Alg. 8: the plateau speed is multiplied by this on each
    /// degenerate restart, in (0, 1).
    pub lambda: f64,
    /// v*_p,min of Alg. 8: below this plateau speed the movement fails, m/s.
    pub min_plateau_speed: f64,
    /// Nearer the target than this, with a matching velocity, the movement
    /// is over, m.
    pub arrival_distance: f64,
    /// Replanning's fallback: a lone ramp to v_f that ends this near p_f
    /// finishes the movement, m.
    pub final_ramp_tolerance: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Mov2dFile {
    mov2d: Mov2dParams,
}

impl Mov2dParams {
    /// Reads a file with a `[mov2d]` section.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let f: Mov2dFile = parse_toml(text, source_name)?;
        f.mov2d.validate().map_err(|e| invalid(source_name, e.to_string()))?;
        Ok(f.mov2d)
    }

    /// The shipped `assets/agent/mov2d.toml`.
    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../assets/agent/mov2d.toml"), "assets/agent/mov2d.toml")
            .expect("the built-in mov2d file is valid")
    }

    /// The checks of [`Mov2dParams::from_toml`], for params embedded elsewhere.
    pub fn validate(&self) -> Result<(), Mov2dError> {
        let bad = |what: &str| Err(Mov2dError::InvalidParams(what.to_string()));
        if !(self.period.is_finite() && self.period > 0.0) {
            return bad("mov2d.period must be positive");
        }
        if !(self.epsilon.is_finite() && self.epsilon > 0.0) {
            return bad("mov2d.epsilon must be positive");
        }
        if self.max_iterations == 0 {
            return bad("mov2d.max_iterations must be at least 1");
        }
        if !(self.lambda > 0.0 && self.lambda < 1.0) {
            return bad("mov2d.lambda must lie in (0, 1)");
        }
        if !(self.min_plateau_speed.is_finite() && self.min_plateau_speed > 0.0) {
            return bad("mov2d.min_plateau_speed must be positive");
        }
        if !(self.arrival_distance.is_finite() && self.arrival_distance >= 0.0) {
            return bad("mov2d.arrival_distance must be zero or positive");
        }
        if !(self.final_ramp_tolerance.is_finite() && self.final_ramp_tolerance >= 0.0) {
            return bad("mov2d.final_ramp_tolerance must be zero or positive");
        }
        Ok(())
    }
}

/// v_p* and the ramp accelerations a₁*, a₃* (which the thesis lets differ).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mov2dLimits {
    /// m/s.
    pub max_speed: f64,
    /// a₁*, m/s².
    pub phase1_acceleration: f64,
    /// a₃*, m/s².
    pub phase3_acceleration: f64,
}

impl Mov2dLimits {
    /// One acceleration for both ramps.
    pub fn new(max_speed: f64, max_acceleration: f64) -> Self {
        Mov2dLimits { max_speed, phase1_acceleration: max_acceleration, phase3_acceleration: max_acceleration }
    }
}

/// The movement to plan, in the field frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mov2dInput {
    /// p_i.
    pub position: Point2<Field>,
    /// v_i.
    pub velocity: Vec2<Field>,
    /// p_f.
    pub target: Point2<Field>,
    /// v_f.
    pub final_velocity: Vec2<Field>,
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Mov2dError {
    #[error("mov2d: {0} is not finite")]
    NonFinite(&'static str),
    #[error("mov2d: max speed {0} m/s must be positive")]
    NonPositiveSpeed(f64),
    #[error("mov2d: acceleration {0} m/s² must be positive")]
    NonPositiveAcceleration(f64),
    #[error("mov2d: final speed {final_speed} m/s is above the max speed {max_speed} m/s")]
    FinalSpeedAboveMax { final_speed: f64, max_speed: f64 },
    #[error("mov2d: {0}")]
    InvalidParams(String),
    #[error("mov2d: start and target coincide but the velocity must change by more than one period allows")]
    NoDirection,
    #[error(
        "mov2d: no viable plateau speed (Alg. 8 fell below {min_plateau_speed} m/s after {iterations} iterations): the target needs an overshoot or reversal"
    )]
    NoViablePlateau { min_plateau_speed: f64, iterations: usize },
    #[error("mov2d: no viable estimate in {iterations} iterations")]
    NotConverged { iterations: usize },
}

/// Alg. 7's output, with the phase durations that Alg. 9 derives from it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Mov2dPlan {
    pub input: Mov2dInput,
    /// v_p.
    pub plateau_velocity: Vec2<Field>,
    /// p_α: phase 1 ends here.
    pub p_alpha: Point2<Field>,
    /// p_ω: phase 3 starts here.
    pub p_omega: Point2<Field>,
    /// t₁, t₂, t₃, s.
    pub phase1_time: f64,
    pub plateau_time: f64,
    pub phase3_time: f64,
    /// v_p* after Alg. 8's reductions, m/s.
    pub plateau_speed_limit: f64,
    /// Alg. 8 restarts among the iterations.
    pub reductions: usize,
    /// Loop passes of Alg. 7, restarts included.
    pub iterations: usize,
    /// φ held; false: the cap was reached and this is the last viable estimate.
    pub converged: bool,
    /// Already at the target: the plan is empty.
    pub arrived: bool,
    /// Not Alg. 7's plan but the replanning fallback of [`mov2d_command`]:
    /// only the phase-3 ramp from the current velocity is left.
    pub final_ramp: bool,
}

/// One point of the trajectory (Alg. 9's list, with its velocity).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrajectoryPoint {
    pub time: f64,
    pub position: Point2<Field>,
    pub velocity: Vec2<Field>,
}

/// What to command for the next period, and the plan it comes from.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Mov2dCommand {
    pub velocity: Vec2<Field>,
    /// The plan ends within this period: after it the robot is at the target.
    pub final_period: bool,
    pub plan: Mov2dPlan,
}

impl Mov2dPlan {
    pub fn total_time(&self) -> f64 {
        self.phase1_time + self.plateau_time + self.phase3_time
    }

    /// The planned velocity at `t` seconds from the start; v_f after the end.
    pub fn velocity_at(&self, t: f64) -> Vec2<Field> {
        let (vi, vp, vf) = (self.input.velocity, self.plateau_velocity, self.input.final_velocity);
        let (t1, t2) = (self.phase1_time, self.plateau_time);
        if t <= 0.0 {
            vi
        } else if t < t1 {
            vi + (vp - vi) * (t / t1)
        } else if t < t1 + t2 {
            vp
        } else if t < self.total_time() {
            vp + (vf - vp) * ((t - t1 - t2) / self.phase3_time)
        } else {
            vf
        }
    }

    /// The planned position at `t`: the integral of [`Mov2dPlan::velocity_at`]
    /// from p_i, moving on at v_f after the end.
    pub fn position_at(&self, t: f64) -> Point2<Field> {
        let (vi, vp, vf) = (self.input.velocity, self.plateau_velocity, self.input.final_velocity);
        let (t1, t2, t3) = (self.phase1_time, self.plateau_time, self.phase3_time);
        let ramp = |v0: Vec2<Field>, v1: Vec2<Field>, dur: f64, t: f64| {
            if dur > 0.0 { v0 * t + (v1 - v0) * (t * t / (2.0 * dur)) } else { Vec2::zero() }
        };
        let t = t.max(0.0);
        let mut p = self.input.position + ramp(vi, vp, t1, t.min(t1));
        if t > t1 {
            p += vp * (t - t1).min(t2);
        }
        if t > t1 + t2 {
            p += ramp(vp, vf, t3, (t - t1 - t2).min(t3));
        }
        if t > self.total_time() {
            p += vf * (t - self.total_time());
        }
        p
    }

    /// The velocity to hold for the period from `t` (s since the plan's
    /// start) to follow it: from the position at t to the one at t + period
    /// (the thesis' p_{k+1} − p_k = v·Ta). A behaviour that keeps the plan
    /// and its start time calls this every period.
    pub fn command_at(&self, t: f64, period: f64) -> Vec2<Field> {
        if period.is_nan() || period <= 0.0 {
            return self.velocity_at(t);
        }
        (self.position_at(t + period) - self.position_at(t)) * (1.0 / period)
    }

    /// Where the profile ends. It runs at v_p for the projection of s_π on
    /// v_p, so it misses p_f by the part of s_π across v_p, which φ bounds
    /// by ε.
    pub fn end_position(&self) -> Point2<Field> {
        self.position_at(self.total_time())
    }

    /// |end − p_f|, m.
    pub fn end_miss(&self) -> f64 {
        self.end_position().distance(self.input.target)
    }
}

fn check_inputs(params: &Mov2dParams, input: &Mov2dInput, limits: &Mov2dLimits) -> Result<(), Mov2dError> {
    params.validate()?;
    let finite = [
        ("position", input.position.is_finite()),
        ("velocity", input.velocity.x.is_finite() && input.velocity.y.is_finite()),
        ("target", input.target.is_finite()),
        ("final velocity", input.final_velocity.x.is_finite() && input.final_velocity.y.is_finite()),
        ("max speed", limits.max_speed.is_finite()),
        ("phase 1 acceleration", limits.phase1_acceleration.is_finite()),
        ("phase 3 acceleration", limits.phase3_acceleration.is_finite()),
    ];
    if let Some((what, _)) = finite.iter().find(|(_, ok)| !ok) {
        return Err(Mov2dError::NonFinite(what));
    }
    if limits.max_speed <= 0.0 {
        return Err(Mov2dError::NonPositiveSpeed(limits.max_speed));
    }
    for a in [limits.phase1_acceleration, limits.phase3_acceleration] {
        if a <= 0.0 {
            return Err(Mov2dError::NonPositiveAcceleration(a));
        }
    }
    let final_speed = input.final_velocity.norm();
    // Relative slack so that a v_f built as max_speed·û still passes.
    if final_speed > limits.max_speed * (1.0 + 1e-12) {
        return Err(Mov2dError::FinalSpeedAboveMax { final_speed, max_speed: limits.max_speed });
    }
    Ok(())
}

/// p_α, p_ω and the ramp times for one estimate of v_p (Alg. 7 lines 5–12).
struct Estimate {
    p_alpha: Point2<Field>,
    p_omega: Point2<Field>,
    t1: f64,
    t3: f64,
}

fn estimate(input: &Mov2dInput, limits: &Mov2dLimits, vp: Vec2<Field>) -> Estimate {
    // Δv/a of parallel vectors is the ramp time |Δv|/a*.
    let t1 = (vp - input.velocity).norm() / limits.phase1_acceleration;
    let s1 = (input.velocity + vp) * (t1 / 2.0);
    let t3 = (input.final_velocity - vp).norm() / limits.phase3_acceleration;
    let s3 = (vp + input.final_velocity) * (t3 / 2.0);
    Estimate { p_alpha: input.position + s1, p_omega: input.target - s3, t1, t3 }
}

fn plan_from(
    input: &Mov2dInput,
    vp: Vec2<Field>,
    e: &Estimate,
    plateau_speed_limit: f64,
    reductions: usize,
    iterations: usize,
    converged: bool,
) -> Mov2dPlan {
    let s_pi = e.p_omega - e.p_alpha;
    let speed = vp.norm();
    // The velocity stays continuous; the part of s_π across v_p is the miss.
    let plateau_time = if speed > 0.0 { s_pi.dot(vp).max(0.0) / (speed * speed) } else { 0.0 };
    Mov2dPlan {
        input: *input,
        plateau_velocity: vp,
        p_alpha: e.p_alpha,
        p_omega: e.p_omega,
        phase1_time: e.t1,
        plateau_time,
        phase3_time: e.t3,
        plateau_speed_limit,
        reductions,
        iterations,
        converged,
        arrived: false,
        final_ramp: false,
    }
}

/// Algorithm 7 with Algorithm 8 inserted after v_π: the plateau velocity
/// and transition points of the movement.
pub fn mov2d(params: &Mov2dParams, input: &Mov2dInput, limits: &Mov2dLimits) -> Result<Mov2dPlan, Mov2dError> {
    check_inputs(params, input, limits)?;
    let s = input.target - input.position;
    let dv_end = (input.final_velocity - input.velocity).norm();
    if s.norm() <= params.arrival_distance && dv_end <= limits.phase3_acceleration * params.period {
        let e = Estimate { p_alpha: input.target, p_omega: input.target, t1: 0.0, t3: 0.0 };
        let mut plan = plan_from(input, input.final_velocity, &e, limits.max_speed, 0, 0, true);
        plan.arrived = true;
        return Ok(plan);
    }
    if s.norm() == 0.0 {
        return Err(Mov2dError::NoDirection);
    }
    let s_hat = s.normalized();
    let mut vstar = limits.max_speed;
    let mut vp = s_hat * vstar;
    let mut reductions = 0;
    // The last estimate that passed Alg. 8, for a plan when the cap is hit.
    let mut last_viable: Option<(Vec2<Field>, Estimate, f64)> = None;
    for i in 1..=params.max_iterations {
        let e = estimate(input, limits, vp);
        let s_pi = e.p_omega - e.p_alpha;
        // v_π ∥ s_π; with no plateau left the direction is the estimate's own.
        let v_pi = if s_pi.norm() > 0.0 { s_pi.normalized() * vstar } else { vp };
        // Alg. 8: the ramps overlap backwards; retry slower.
        if s.dot(s_pi) < 0.0 {
            vstar *= params.lambda;
            reductions += 1;
            if vstar < params.min_plateau_speed {
                return Err(Mov2dError::NoViablePlateau { min_plateau_speed: params.min_plateau_speed, iterations: i });
            }
            vp = s_hat * vstar;
            continue;
        }
        // φ: the plateau displacement would change by less than ε.
        if (vp - v_pi).norm() * s_pi.norm() / vstar < params.epsilon {
            return Ok(plan_from(input, vp, &e, vstar, reductions, i, true));
        }
        // h, its weight capped at 1 so that |v_p| stays within v_p*.
        let k = (s.dot(s_pi) / s.norm_squared()).min(1.0);
        let next = v_pi * k + vp * (1.0 - k);
        last_viable = Some((vp, e, vstar));
        vp = next;
    }
    match last_viable {
        Some((vp, e, vstar)) => Ok(plan_from(input, vp, &e, vstar, reductions, params.max_iterations, false)),
        None => Err(Mov2dError::NotConverged { iterations: params.max_iterations }),
    }
}

/// Algorithm 9 (*motion comp*): the trajectory every Ta from p_i, ending at
/// the plan's end (within ε of p_f; a shorter last interval when the total
/// time is not a whole number of periods).
pub fn motion_comp(params: &Mov2dParams, plan: &Mov2dPlan) -> Vec<TrajectoryPoint> {
    let total = plan.total_time();
    let point = |t: f64| TrajectoryPoint { time: t, position: plan.position_at(t), velocity: plan.velocity_at(t) };
    let mut pp = vec![point(0.0)];
    if params.period.is_nan() || params.period <= 0.0 || !total.is_finite() {
        return pp;
    }
    let mut k = 1.0;
    while k * params.period < total {
        pp.push(point(k * params.period));
        k += 1.0;
    }
    if total > 0.0 {
        pp.push(point(total));
    }
    pp
}

/// The velocity to hold in each period to follow the plan's points: period k
/// takes the robot from the profile's position at k·Ta to the one at
/// (k+1)·Ta (the thesis' p_{k+1} − p_k = v·Ta); the last period ends past the
/// plan's end, moving on at v_f. Every average of the profile lies within
/// the speed limit, and two consecutive ones differ by at most a*·Ta.
pub fn trajectory_commands(params: &Mov2dParams, plan: &Mov2dPlan) -> Vec<Vec2<Field>> {
    let ta = params.period;
    let total = plan.total_time();
    if ta.is_nan() || ta <= 0.0 || !total.is_finite() {
        return Vec::new();
    }
    let periods = (total / ta).ceil() as usize;
    (0..periods).map(|k| plan.command_at(k as f64 * ta, ta)).collect()
}

/// The rest of a movement that is already in its phase 3: the ramp from the
/// current velocity straight to v_f, at a₃* or gentler (longer) where that
/// lands nearer p_f, when it ends within `final_ramp_tolerance` of p_f.
fn final_ramp(params: &Mov2dParams, input: &Mov2dInput, limits: &Mov2dLimits) -> Option<Mov2dPlan> {
    let s = input.target - input.position;
    // A ramp of duration T moves T·(v_i + v_f)/2.
    let mean = (input.velocity + input.final_velocity) * 0.5;
    let shortest = (input.final_velocity - input.velocity).norm() / limits.phase3_acceleration;
    let duration = if mean.norm_squared() > 0.0 { shortest.max(s.dot(mean) / mean.norm_squared()) } else { shortest };
    if (s - mean * duration).norm() > params.final_ramp_tolerance {
        return None;
    }
    let e = Estimate { p_alpha: input.position, p_omega: input.position, t1: 0.0, t3: duration };
    let mut plan = plan_from(input, input.velocity, &e, input.velocity.norm(), 0, 0, true);
    plan.final_ramp = true;
    Some(plan)
}

/// Plans the movement from the current state and gives the velocity for the
/// next period Ta: the profile's velocity at Ta, Alg. 9's first step. Meant
/// for replanning every period; see [`trajectory_commands`] to plan once.
///
/// Replanning re-enters the movement in its phase 3 with a speed between
/// v_p and v_f, which Alg. 8's plateau speeds v_p*·λⁿ almost never match
/// for a v_f ≠ 0: Alg. 7/8 fail or do not converge there. Then, if a ramp
/// from the current velocity to v_f ends within `final_ramp_tolerance` of
/// p_f, that ramp is the plan (`final_ramp`).
pub fn mov2d_command(
    params: &Mov2dParams,
    input: &Mov2dInput,
    limits: &Mov2dLimits,
) -> Result<Mov2dCommand, Mov2dError> {
    let plan = match mov2d(params, input, limits) {
        Ok(plan) if plan.converged => plan,
        Ok(plan) => final_ramp(params, input, limits).unwrap_or(plan),
        Err(e @ Mov2dError::NoViablePlateau { .. }) => final_ramp(params, input, limits).ok_or(e)?,
        Err(e) => return Err(e),
    };
    Ok(Mov2dCommand {
        velocity: plan.velocity_at(params.period),
        final_period: plan.arrived || plan.total_time() <= params.period,
        plan,
    })
}

/// The velocity to command for the next Ta on the way to `target`, arriving
/// with `final_velocity`; one acceleration for both ramps. An estimate that
/// did not converge within the iteration cap is an error here
/// ([`mov2d_command`] gives it with `converged: false`).
pub fn mov2d_velocity(
    params: &Mov2dParams,
    pose_position: Point2<Field>,
    current_velocity: Vec2<Field>,
    target: Point2<Field>,
    final_velocity: Vec2<Field>,
    max_speed: f64,
    max_accel: f64,
) -> Result<Vec2<Field>, Mov2dError> {
    let input = Mov2dInput { position: pose_position, velocity: current_velocity, target, final_velocity };
    let cmd = mov2d_command(params, &input, &Mov2dLimits::new(max_speed, max_accel))?;
    if !cmd.plan.converged {
        return Err(Mov2dError::NotConverged { iterations: cmd.plan.iterations });
    }
    Ok(cmd.velocity)
}

// The tests follow each plan with the simulator's command executor, so they
// live beside it, in touchline-sim's `scenarios::mov2d_sweep`.
