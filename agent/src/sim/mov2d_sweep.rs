//! Convergence and tracking figures of the trajectory generator *mov2d*
//! (thesis §4.7, Algorithms 7–9) over seeded random movements: start and
//! target anywhere on the field, initial and final velocities anywhere
//! within the league's speed limit.
//!
//! Each case is planned once from its start (the convergence of Alg. 7/8)
//! and executed two ways, the robot holding each command for Ta:
//! - planned once, following Alg. 9's points ([`trajectory_commands`]), as
//!   CAMBADA fed its points to the robot;
//! - replanned every period from the robot's state ([`mov2d_command`]), as
//!   a stateless behaviour would; the run ends with the period that the
//!   plan says reaches the target. Also with v_f = 0, where it works best.

use super::rng::SimRng;
use super::statistics::{median, quantile};
use crate::frames::{Field, Point2, Vec2};
use crate::league::LeagueProfile;
use crate::mov2d::{
    Mov2dError, Mov2dInput, Mov2dLimits, Mov2dParams, Mov2dPlan, mov2d, mov2d_command, trajectory_commands,
};
use serde::Serialize;

/// How long one closed-loop run may take.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mov2dSweepScenario {
    /// A run still moving after this is counted as timed out, s.
    pub max_duration: f64,
}

impl Default for Mov2dSweepScenario {
    /// 30 s: ten times the longest diagonal of an MSL field at full speed.
    fn default() -> Self {
        Mov2dSweepScenario { max_duration: 30.0 }
    }
}

/// How a closed-loop run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum RunEnd {
    /// The last period reached the target.
    Arrived,
    /// A replanning failed mid-way.
    Failed(Mov2dError),
    TimedOut,
}

/// One closed-loop execution at Ta.
#[derive(Clone, Debug, PartialEq)]
pub struct Mov2dRun {
    pub end: RunEnd,
    /// Commanded velocities, one per period; the robot's positions before each.
    pub commands: Vec<Vec2<Field>>,
    pub positions: Vec<Point2<Field>>,
    /// Alg. 7 iterations of every replanning.
    pub iterations: Vec<usize>,
    /// Replannings whose estimate hit the iteration cap.
    pub unconverged_cycles: usize,
    /// Replannings that took [`mov2d_command`]'s final ramp.
    pub final_ramp_cycles: usize,
    /// Distance from the target to the last period's path, m.
    pub position_error: f64,
    /// |last command − v_f|, m/s.
    pub velocity_error: f64,
    /// Largest |command| beyond max(max speed, |v_i|), m/s.
    pub speed_violation: f64,
    /// Largest |Δcommand|/Ta beyond the larger ramp acceleration, m/s².
    pub acceleration_violation: f64,
    /// Periods beyond either limit by more than rounding (1e-9).
    pub violating_periods: usize,
}

/// Rounding, not a violation.
const ROUNDING: f64 = 1e-9;

impl Mov2dRun {
    fn check(&mut self, speed_excess: f64, accel_excess: f64) {
        self.speed_violation = self.speed_violation.max(speed_excess);
        self.acceleration_violation = self.acceleration_violation.max(accel_excess);
        if speed_excess > ROUNDING || accel_excess > ROUNDING {
            self.violating_periods += 1;
        }
    }
}

fn segment_distance(p: Point2<Field>, a: Point2<Field>, b: Point2<Field>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 { ((p - a).dot(ab) / len2).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + ab * t)
}

/// Holds each of `commands` for Ta from the input's state; the last period
/// is taken to reach the target.
pub fn execute_commands(input: &Mov2dInput, limits: &Mov2dLimits, period: f64, commands: &[Vec2<Field>]) -> Mov2dRun {
    let speed_bound = limits.max_speed.max(input.velocity.norm());
    let accel_bound = limits.phase1_acceleration.max(limits.phase3_acceleration);
    let mut run = Mov2dRun {
        end: RunEnd::TimedOut,
        commands: commands.to_vec(),
        positions: Vec::with_capacity(commands.len()),
        iterations: Vec::new(),
        unconverged_cycles: 0,
        final_ramp_cycles: 0,
        position_error: f64::NAN,
        velocity_error: f64::NAN,
        speed_violation: 0.0,
        acceleration_violation: 0.0,
        violating_periods: 0,
    };
    let (mut p, mut v) = (input.position, input.velocity);
    for &c in commands {
        run.check(c.norm() - speed_bound, (c - v).norm() / period - accel_bound);
        run.positions.push(p);
        run.position_error = segment_distance(input.target, p, p + c * period);
        run.velocity_error = (c - input.final_velocity).norm();
        p += c * period;
        v = c;
    }
    if !commands.is_empty() {
        run.end = RunEnd::Arrived;
    }
    run
}

/// Executes the movement: replans every Ta from the robot's state and holds
/// each command for Ta, for at most `max_steps` periods.
pub fn execute_mov2d(params: &Mov2dParams, input: &Mov2dInput, limits: &Mov2dLimits, max_steps: usize) -> Mov2dRun {
    let ta = params.period;
    let speed_bound = limits.max_speed.max(input.velocity.norm());
    let accel_bound = limits.phase1_acceleration.max(limits.phase3_acceleration);
    let mut run = Mov2dRun {
        end: RunEnd::TimedOut,
        commands: Vec::new(),
        positions: Vec::new(),
        iterations: Vec::new(),
        unconverged_cycles: 0,
        final_ramp_cycles: 0,
        position_error: f64::NAN,
        velocity_error: f64::NAN,
        speed_violation: 0.0,
        acceleration_violation: 0.0,
        violating_periods: 0,
    };
    let (mut p, mut v) = (input.position, input.velocity);
    for _ in 0..max_steps {
        let state = Mov2dInput { position: p, velocity: v, ..*input };
        let cmd = match mov2d_command(params, &state, limits) {
            Ok(c) => c,
            Err(e) => {
                run.end = RunEnd::Failed(e);
                return run;
            }
        };
        run.iterations.push(cmd.plan.iterations);
        if !cmd.plan.converged {
            run.unconverged_cycles += 1;
        }
        if cmd.plan.final_ramp {
            run.final_ramp_cycles += 1;
        }
        run.check(cmd.velocity.norm() - speed_bound, (cmd.velocity - v).norm() / ta - accel_bound);
        run.positions.push(p);
        run.commands.push(cmd.velocity);
        let next = p + cmd.velocity * ta;
        if cmd.final_period {
            run.end = RunEnd::Arrived;
            run.position_error = segment_distance(input.target, p, next);
            run.velocity_error = (cmd.velocity - input.final_velocity).norm();
            return run;
        }
        p = next;
        v = cmd.velocity;
    }
    run
}

/// Median, 95th percentile and maximum; zeros when empty.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Spread {
    pub median: f64,
    pub p95: f64,
    pub max: f64,
}

impl Spread {
    fn of(xs: &[f64]) -> Spread {
        Spread {
            median: median(xs).unwrap_or(0.0),
            p95: quantile(xs, 0.95).unwrap_or(0.0),
            max: xs.iter().copied().fold(0.0, f64::max),
        }
    }
}

/// Alg. 7/8 planned once from each case's start.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PlanFigures {
    pub cases: usize,
    /// φ held within the iteration cap.
    pub converged_fraction: f64,
    /// The cap was hit first.
    pub unconverged_fraction: f64,
    /// Alg. 8 failed: the target needs an overshoot or reversal.
    pub no_viable_plateau_fraction: f64,
    /// Iterations of the converged plans.
    pub iterations: Spread,
    /// Alg. 8 restarts of the converged plans.
    pub reductions: Spread,
}

/// The converged cases planned once and followed at Ta.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct FollowFigures {
    pub runs: usize,
    /// Distance from the target to the last period's path, m.
    pub position_error: Spread,
    /// |last command − v_f|, m/s.
    pub velocity_error: Spread,
    pub periods: Spread,
    /// Largest excess over the limits (rounding only when ≤ 1e-9), m/s and m/s².
    pub max_speed_violation: f64,
    pub max_acceleration_violation: f64,
    /// Periods over a limit by more than rounding, over all runs.
    pub violating_periods: usize,
}

fn follow_figures(runs: &[Mov2dRun]) -> FollowFigures {
    let field = |f: fn(&Mov2dRun) -> f64| -> Vec<f64> { runs.iter().map(f).collect() };
    FollowFigures {
        runs: runs.len(),
        position_error: Spread::of(&field(|r| r.position_error)),
        velocity_error: Spread::of(&field(|r| r.velocity_error)),
        periods: Spread::of(&field(|r| r.commands.len() as f64)),
        max_speed_violation: runs.iter().map(|r| r.speed_violation).fold(0.0, f64::max),
        max_acceleration_violation: runs.iter().map(|r| r.acceleration_violation).fold(0.0, f64::max),
        violating_periods: runs.iter().map(|r| r.violating_periods).sum(),
    }
}

/// The converged cases replanned every period at Ta.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ClosedLoopFigures {
    pub runs: usize,
    pub arrived_fraction: f64,
    /// A replanning on the way failed (Alg. 8 or the cap).
    pub failed_fraction: f64,
    pub timed_out_fraction: f64,
    /// Alg. 7 iterations of every replanning of every run.
    pub cycle_iterations: Spread,
    /// Replannings that hit the cap, of all replannings.
    pub unconverged_cycle_fraction: f64,
    /// Of the arrived runs, m and m/s.
    pub position_error: Spread,
    pub velocity_error: Spread,
    /// Periods per arrived run.
    pub periods: Spread,
    /// Over all runs: largest excess (rounding only when ≤ 1e-9), m/s and m/s².
    pub max_speed_violation: f64,
    pub max_acceleration_violation: f64,
    /// Periods over a limit by more than rounding, over all runs.
    pub violating_periods: usize,
    /// Replannings that fell back on the final ramp, of all replannings.
    pub final_ramp_cycle_fraction: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mov2dFigures {
    pub seed: u64,
    pub period: f64,
    pub max_speed: f64,
    pub max_acceleration: f64,
    pub all: PlanFigures,
    /// The thesis' convergence condition s·v_f ≥ 0 (v_f not against the movement).
    pub thesis_condition: PlanFigures,
    /// Planned once, following Alg. 9's points.
    pub planned_once: FollowFigures,
    /// Replanned every period.
    pub replanned: ClosedLoopFigures,
    /// Replanned every period, the same cases ending at rest.
    pub replanned_to_rest: ClosedLoopFigures,
}

fn random_disc(rng: &mut SimRng, radius: f64) -> Vec2<Field> {
    // sqrt: uniform over the disc's area.
    Vec2::from_angle(rng.range(-std::f64::consts::PI, std::f64::consts::PI)) * (radius * rng.uniform().sqrt())
}

fn plan_figures(results: &[Result<Mov2dPlan, Mov2dError>]) -> PlanFigures {
    let n = results.len();
    let frac = |k: usize| if n > 0 { k as f64 / n as f64 } else { 0.0 };
    let converged: Vec<_> = results.iter().filter_map(|r| r.as_ref().ok()).filter(|p| p.converged).collect();
    let unconverged = results.iter().filter(|r| matches!(r, Ok(p) if !p.converged)).count();
    let no_viable = results.iter().filter(|r| matches!(r, Err(Mov2dError::NoViablePlateau { .. }))).count();
    let iterations: Vec<f64> = converged.iter().map(|p| p.iterations as f64).collect();
    let reductions: Vec<f64> = converged.iter().map(|p| p.reductions as f64).collect();
    PlanFigures {
        cases: n,
        converged_fraction: frac(converged.len()),
        unconverged_fraction: frac(unconverged),
        no_viable_plateau_fraction: frac(no_viable),
        iterations: Spread::of(&iterations),
        reductions: Spread::of(&reductions),
    }
}

/// Sweeps `cases` seeded random movements on the league's field with its
/// robot limits (one acceleration for both ramps).
pub fn mov2d_convergence(
    params: &Mov2dParams,
    profile: &LeagueProfile,
    scenario: &Mov2dSweepScenario,
    cases: usize,
    seed: u64,
) -> Mov2dFigures {
    let limits = Mov2dLimits::new(profile.robot.max_speed, profile.robot.max_acceleration);
    let (hx, hy) = (profile.field.length / 2.0, profile.field.width / 2.0);
    let mut rng = SimRng::seeded(seed);
    let max_steps = (scenario.max_duration / params.period).ceil().max(1.0) as usize;
    let (mut all, mut thesis) = (Vec::new(), Vec::new());
    let (mut followed, mut replanned, mut to_rest) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..cases {
        let input = Mov2dInput {
            position: Point2::new(rng.range(-hx, hx), rng.range(-hy, hy)),
            velocity: random_disc(&mut rng, limits.max_speed),
            target: Point2::new(rng.range(-hx, hx), rng.range(-hy, hy)),
            final_velocity: random_disc(&mut rng, limits.max_speed),
        };
        let plan = mov2d(params, &input, &limits);
        if let Some(p) = plan.as_ref().ok().filter(|p| p.converged) {
            followed.push(execute_commands(&input, &limits, params.period, &trajectory_commands(params, p)));
            replanned.push(execute_mov2d(params, &input, &limits, max_steps));
            let rest = Mov2dInput { final_velocity: Vec2::zero(), ..input };
            if mov2d(params, &rest, &limits).is_ok_and(|p| p.converged) {
                to_rest.push(execute_mov2d(params, &rest, &limits, max_steps));
            }
        }
        if (input.target - input.position).dot(input.final_velocity) >= 0.0 {
            thesis.push(plan.clone());
        }
        all.push(plan);
    }
    Mov2dFigures {
        seed,
        period: params.period,
        max_speed: limits.max_speed,
        max_acceleration: profile.robot.max_acceleration,
        all: plan_figures(&all),
        thesis_condition: plan_figures(&thesis),
        planned_once: follow_figures(&followed),
        replanned: closed_loop_figures(&replanned),
        replanned_to_rest: closed_loop_figures(&to_rest),
    }
}

fn closed_loop_figures(runs: &[Mov2dRun]) -> ClosedLoopFigures {
    let n = runs.len();
    let frac = |k: usize| if n > 0 { k as f64 / n as f64 } else { 0.0 };
    let arrived: Vec<&Mov2dRun> = runs.iter().filter(|r| r.end == RunEnd::Arrived).collect();
    let failed = runs.iter().filter(|r| matches!(r.end, RunEnd::Failed(_))).count();
    let timed_out = runs.iter().filter(|r| r.end == RunEnd::TimedOut).count();
    let iterations: Vec<f64> = runs.iter().flat_map(|r| r.iterations.iter().map(|&i| i as f64)).collect();
    let unconverged: usize = runs.iter().map(|r| r.unconverged_cycles).sum();
    let field = |f: fn(&Mov2dRun) -> f64| -> Vec<f64> { arrived.iter().map(|r| f(r)).collect() };
    ClosedLoopFigures {
        runs: n,
        arrived_fraction: frac(arrived.len()),
        failed_fraction: frac(failed),
        timed_out_fraction: frac(timed_out),
        unconverged_cycle_fraction: if iterations.is_empty() {
            0.0
        } else {
            unconverged as f64 / iterations.len() as f64
        },
        cycle_iterations: Spread::of(&iterations),
        position_error: Spread::of(&field(|r| r.position_error)),
        velocity_error: Spread::of(&field(|r| r.velocity_error)),
        periods: Spread::of(&field(|r| r.commands.len() as f64)),
        max_speed_violation: runs.iter().map(|r| r.speed_violation).fold(0.0, f64::max),
        max_acceleration_violation: runs.iter().map(|r| r.acceleration_violation).fold(0.0, f64::max),
        violating_periods: runs.iter().map(|r| r.violating_periods).sum(),
        final_ramp_cycle_fraction: if iterations.is_empty() {
            0.0
        } else {
            runs.iter().map(|r| r.final_ramp_cycles).sum::<usize>() as f64 / iterations.len() as f64
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> Mov2dParams {
        Mov2dParams::from_toml(include_str!("../../../assets/agent/mov2d.toml"), "mov2d.toml").unwrap()
    }

    fn profile() -> LeagueProfile {
        LeagueProfile::from_toml(include_str!("../../../assets/leagues/msl.toml"), "msl.toml").unwrap()
    }

    #[test]
    #[ignore = "figure run: cargo test -p touchline-agent --release mov2d -- --ignored --nocapture"]
    fn mov2d_convergence_figures() {
        let f = mov2d_convergence(&params(), &profile(), &Mov2dSweepScenario::default(), 10_000, 1);
        println!("{}", serde_json::to_string_pretty(&f).unwrap());
        assert_eq!(f.planned_once.violating_periods, 0);
        assert_eq!(f.replanned.violating_periods, 0);
    }
}
