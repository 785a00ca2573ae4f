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

use crate::matches::statistics::{median, quantile};
use serde::Serialize;
use touchline_agent::frames::{Field, Point2, Vec2};
use touchline_agent::league::LeagueProfile;
use touchline_agent::math::rng::SimRng;
use touchline_agent::motion::mov2d::{
    Mov2dError, Mov2dInput, Mov2dLimits, Mov2dParams, Mov2dPlan, mov2d, mov2d_command, trajectory_commands,
};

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
        Mov2dParams::from_toml(include_str!("../../../../assets/agent/mov2d.toml"), "mov2d.toml").unwrap()
    }

    fn profile() -> LeagueProfile {
        LeagueProfile::from_toml(include_str!("../../../../assets/leagues/msl.toml"), "msl.toml").unwrap()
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

/// The planner's own tests (thesis §4.7, Algorithms 7–9), each plan followed
/// by the command executor above.
#[cfg(test)]
mod mov2d_tests {
    use super::{RunEnd, execute_commands, execute_mov2d};
    use touchline_agent::frames::{Field, Point2, Vec2};
    use touchline_agent::math::rng::SimRng;
    use touchline_agent::motion::mov2d::*;

    fn params() -> Mov2dParams {
        Mov2dParams::from_toml(include_str!("../../../../assets/agent/mov2d.toml"), "mov2d.toml").unwrap()
    }

    const LIMITS: Mov2dLimits = Mov2dLimits { max_speed: 2.5, phase1_acceleration: 3.0, phase3_acceleration: 3.0 };

    fn input(p: (f64, f64), v: (f64, f64), t: (f64, f64), vf: (f64, f64)) -> Mov2dInput {
        Mov2dInput {
            position: Point2::new(p.0, p.1),
            velocity: Vec2::new(v.0, v.1),
            target: Point2::new(t.0, t.1),
            final_velocity: Vec2::new(vf.0, vf.1),
        }
    }

    /// Follows the plan's points and checks the limits and the end state.
    fn follow_and_check(inp: &Mov2dInput, limits: &Mov2dLimits) -> Mov2dPlan {
        let p = params();
        let plan = mov2d(&p, inp, limits).unwrap();
        assert!(plan.converged, "{plan:?}");
        let run = execute_commands(inp, limits, p.period, &trajectory_commands(&p, &plan));
        assert_eq!(run.end, RunEnd::Arrived);
        assert!(run.speed_violation <= 1e-9, "speed {}", run.speed_violation);
        assert!(run.acceleration_violation <= 1e-9, "accel {}", run.acceleration_violation);
        let a = limits.phase1_acceleration.max(limits.phase3_acceleration);
        // The chord of the last period misses the curve by at most a·Ta²/8.
        assert!(plan.end_miss() < p.epsilon, "miss {}", plan.end_miss());
        assert!(
            run.position_error <= a * p.period * p.period / 8.0 + plan.end_miss() + 1e-9,
            "position {}",
            run.position_error
        );
        // The last period's average lies within half a period's ramp of v_f.
        assert!(run.velocity_error <= a * p.period / 2.0 + 1e-9, "velocity {}", run.velocity_error);
        plan
    }

    #[test]
    fn shipped_params_load_and_bad_ones_are_named() {
        let p = params();
        assert_eq!(p.period, 0.02);
        let text = include_str!("../../../../assets/agent/mov2d.toml");
        let err = Mov2dParams::from_toml(&text.replace("lambda = 0.9", "lambda = 1.0"), "m.toml").unwrap_err();
        assert!(err.to_string().contains("lambda"), "{err}");
        let err = Mov2dParams::from_toml(&text.replace("period = 0.02", "period = 0.0"), "m.toml").unwrap_err();
        assert!(err.to_string().contains("period"), "{err}");
        let err = Mov2dParams::from_toml(&format!("{text}\nlamda = 0.5\n"), "m.toml").unwrap_err();
        assert!(err.message.contains("lamda"), "{err}");
    }

    #[test]
    fn rest_to_rest_is_straight_so_both_axes_arrive_together() {
        let inp = input((-2.0, 1.0), (0.0, 0.0), (4.0, -0.5), (0.0, 0.0));
        let plan = follow_and_check(&inp, &LIMITS);
        // Aligned with s from the first guess: φ holds at once.
        assert_eq!(plan.iterations, 1);
        assert_eq!(plan.reductions, 0);
        assert!((plan.plateau_velocity.norm() - 2.5).abs() < 1e-12);
        let p = params();
        let run = execute_commands(&inp, &LIMITS, p.period, &trajectory_commands(&p, &plan));
        let s = inp.target - inp.position;
        for q in &run.positions {
            // Same fraction of each axis' distance covered at every step.
            let (fx, fy) = ((q.x - inp.position.x) / s.x, (q.y - inp.position.y) / s.y);
            assert!((fx - fy).abs() < 1e-9, "{fx} vs {fy}");
        }
        // Past the end the plan moves on at v_f; before it, the first period
        // averages a ramp from rest.
        assert_eq!(plan.command_at(plan.total_time() + 1.0, p.period), Vec2::zero());
        let first = plan.command_at(0.0, p.period);
        assert!((first.norm() - 3.0 * p.period / 2.0).abs() < 1e-12, "{first:?}");
        // Trapezoid: 2.5/3 s ramps and (6.18 − 2.5²/3)/2.5 s plateau.
        let expected = 2.0 * 2.5 / 3.0 + (s.norm() - 2.5 * 2.5 / 3.0) / 2.5;
        assert!((plan.total_time() - expected).abs() < 1e-9);
    }

    #[test]
    fn moving_start_curves_onto_the_target_with_the_final_velocity() {
        let inp = input((0.0, 0.0), (1.5, -1.5), (3.0, 2.0), (1.0, 1.0));
        let plan = follow_and_check(&inp, &LIMITS);
        assert!(plan.iterations > 1, "the direction must be iterated");
        // At convergence v_p is parallel to s_π = p_ω − p_α.
        let s_pi = plan.p_omega - plan.p_alpha;
        assert!(plan.plateau_velocity.cross(s_pi).abs() / (plan.plateau_velocity.norm() * s_pi.norm()) < 1e-3);
        assert!((plan.position_at(plan.phase1_time) - plan.p_alpha).norm() < 1e-9);
        let omega = plan.position_at(plan.phase1_time + plan.plateau_time);
        assert!((omega - plan.p_omega).norm() < params().epsilon);
    }

    #[test]
    fn different_ramp_accelerations_are_each_respected() {
        let limits = Mov2dLimits { max_speed: 2.0, phase1_acceleration: 1.5, phase3_acceleration: 4.0 };
        let inp = input((0.0, 0.0), (0.0, 1.0), (5.0, 0.0), (0.5, 0.0));
        let plan = follow_and_check(&inp, &limits);
        assert!((plan.phase1_time - (plan.plateau_velocity - inp.velocity).norm() / 1.5).abs() < 1e-12);
        assert!((plan.phase3_time - (inp.final_velocity - plan.plateau_velocity).norm() / 4.0).abs() < 1e-12);
    }

    #[test]
    fn random_movements_keep_the_limits_and_reach_the_end_state() {
        let mut rng = SimRng::seeded(11);
        let mut checked = 0;
        for _ in 0..300 {
            let mut v = || Vec2::<Field>::from_angle(rng.range(-3.2, 3.2)) * rng.range(0.0, 2.5);
            let (vi, vf) = (v(), v());
            let inp = Mov2dInput {
                position: Point2::new(rng.range(-9.0, 9.0), rng.range(-6.0, 6.0)),
                velocity: vi,
                target: Point2::new(rng.range(-9.0, 9.0), rng.range(-6.0, 6.0)),
                final_velocity: vf,
            };
            if mov2d(&params(), &inp, &LIMITS).is_ok_and(|p| p.converged) {
                follow_and_check(&inp, &LIMITS);
                checked += 1;
            }
        }
        assert!(checked > 250, "only {checked} converged");
    }

    #[test]
    fn replanning_every_period_brings_the_robot_to_rest_on_the_target() {
        let p = params();
        let inp = input((1.0, -3.0), (-1.0, 2.0), (-4.0, 2.0), (0.0, 0.0));
        let run = execute_mov2d(&p, &inp, &LIMITS, 2000);
        assert_eq!(run.end, RunEnd::Arrived);
        assert_eq!(run.violating_periods, 0);
        assert!(run.position_error <= p.arrival_distance, "{}", run.position_error);
        assert!(run.velocity_error <= LIMITS.phase3_acceleration * p.period + 1e-9);
    }

    #[test]
    fn replanning_towards_a_final_velocity_ends_on_the_final_ramp() {
        let p = params();
        let inp = input((0.0, 0.0), (1.0, -1.0), (3.0, 1.0), (1.0, 0.5));
        let run = execute_mov2d(&p, &inp, &LIMITS, 2000);
        assert_eq!(run.end, RunEnd::Arrived);
        assert!(run.final_ramp_cycles > 0, "Alg. 8 alone fails in phase 3");
        assert_eq!(run.violating_periods, 0);
        assert!(run.position_error <= p.final_ramp_tolerance, "{}", run.position_error);
        assert!(run.velocity_error <= LIMITS.phase3_acceleration * p.period, "{}", run.velocity_error);
    }

    #[test]
    fn first_command_from_rest_accelerates_at_the_limit_towards_the_target() {
        let p = params();
        let v = mov2d_velocity(&p, Point2::new(0.0, 0.0), Vec2::zero(), Point2::new(3.0, 4.0), Vec2::zero(), 2.5, 3.0)
            .unwrap();
        let expected = Vec2::<Field>::new(0.6, 0.8) * (3.0 * p.period);
        assert!((v - expected).norm() < 1e-12, "{v:?}");
    }

    #[test]
    fn at_the_target_with_the_final_velocity_the_movement_is_over() {
        let p = params();
        for vf in [(0.0, 0.0), (1.0, -0.5)] {
            let inp = input((2.0, 1.0), vf, (2.0, 1.0), vf);
            let cmd = mov2d_command(&p, &inp, &LIMITS).unwrap();
            assert!(cmd.plan.arrived && cmd.final_period);
            assert_eq!(cmd.velocity, inp.final_velocity);
            assert_eq!(cmd.plan.total_time(), 0.0);
            assert_eq!(motion_comp(&p, &cmd.plan).len(), 1);
        }
    }

    #[test]
    fn zero_distance_with_a_velocity_to_change_has_no_direction() {
        let inp = input((2.0, 1.0), (1.0, 0.0), (2.0, 1.0), (0.0, 0.0));
        assert_eq!(mov2d(&params(), &inp, &LIMITS), Err(Mov2dError::NoDirection));
    }

    #[test]
    fn already_at_final_velocity_away_from_the_target_still_moves() {
        let inp = input((0.0, 0.0), (1.0, 0.0), (4.0, 0.0), (1.0, 0.0));
        let plan = follow_and_check(&inp, &LIMITS);
        assert!((plan.plateau_velocity - Vec2::new(2.5, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn short_movement_lowers_the_plateau_speed_by_lambda() {
        // Rest to rest over 0.5 m at 3 m/s² peaks at √(a·s) = 1.22 m/s.
        let p = params();
        let inp = input((0.0, 0.0), (0.0, 0.0), (0.5, 0.0), (0.0, 0.0));
        let plan = follow_and_check(&inp, &LIMITS);
        let peak = (3.0f64 * 0.5).sqrt();
        assert!(plan.reductions > 0);
        assert!((plan.plateau_speed_limit - 2.5 * p.lambda.powi(plan.reductions as i32)).abs() < 1e-12);
        assert!(plan.plateau_speed_limit <= peak && plan.plateau_speed_limit > p.lambda * peak);
        assert!(plan.plateau_time > 0.0);
    }

    #[test]
    fn target_needing_an_overshoot_fails_as_alg_8_does() {
        // 2.5 m/s needs 1.04 m to stop at 3 m/s²; the target is 0.3 m ahead.
        let inp = input((0.0, 0.0), (2.5, 0.0), (0.3, 0.0), (0.0, 0.0));
        assert!(matches!(mov2d(&params(), &inp, &LIMITS), Err(Mov2dError::NoViablePlateau { .. })));
        // The same with a final velocity along the movement.
        let inp = input((0.0, 0.0), (2.5, 0.0), (0.3, 0.0), (0.5, 0.0));
        assert!(matches!(mov2d(&params(), &inp, &LIMITS), Err(Mov2dError::NoViablePlateau { .. })));
    }

    #[test]
    fn target_behind_a_moving_robot_is_reached_by_reversing() {
        // v_p against v_i: phase 1 brakes through zero, past p_i, and back.
        let inp = input((0.0, 0.0), (2.0, 0.0), (-1.0, 0.0), (0.0, 0.0));
        let plan = follow_and_check(&inp, &LIMITS);
        assert!(plan.plateau_velocity.x < 0.0);
        // p_α = p_i + t₁·(v_i + v_p)/2: (4 − w²)/6 for |v_p| = w. A full
        // 2.5 m/s would need the ramps to cover more than s backwards, so Alg. 8
        // lowers it below √5.
        let w = plan.plateau_velocity.norm();
        assert!((plan.p_alpha.x - (4.0 - w * w) / 6.0).abs() < 1e-9, "{:?}", plan.p_alpha);
        assert!(plan.reductions > 0 && w < 5f64.sqrt());
        let p = params();
        let furthest = motion_comp(&p, &plan).iter().map(|q| q.position.x).fold(f64::MIN, f64::max);
        // 2 m/s brakes to zero in 2²/(2·3) m.
        assert!((furthest - 4.0 / 6.0).abs() < 0.01, "{furthest}");
    }

    #[test]
    fn the_iteration_cap_gives_an_unconverged_estimate() {
        let p = Mov2dParams { max_iterations: 1, ..params() };
        let inp = input((0.0, 0.0), (1.5, -1.5), (3.0, 2.0), (1.0, 1.0));
        let plan = mov2d(&p, &inp, &LIMITS).unwrap();
        assert!(!plan.converged);
        assert_eq!(plan.iterations, 1);
        let got = mov2d_velocity(&p, inp.position, inp.velocity, inp.target, inp.final_velocity, 2.5, 3.0);
        assert_eq!(got, Err(Mov2dError::NotConverged { iterations: 1 }));
    }

    #[test]
    fn bad_limits_and_inputs_are_errors() {
        let p = params();
        let ok = input((0.0, 0.0), (0.0, 0.0), (1.0, 0.0), (0.0, 0.0));
        let zero_accel = Mov2dLimits::new(2.5, 0.0);
        assert_eq!(mov2d(&p, &ok, &zero_accel), Err(Mov2dError::NonPositiveAcceleration(0.0)));
        assert_eq!(mov2d(&p, &ok, &Mov2dLimits::new(0.0, 3.0)), Err(Mov2dError::NonPositiveSpeed(0.0)));
        assert_eq!(
            mov2d(&p, &ok, &Mov2dLimits::new(2.5, f64::NAN)),
            Err(Mov2dError::NonFinite("phase 1 acceleration"))
        );
        let nan = f64::NAN;
        for (bad, what) in [
            (Mov2dInput { position: Point2::new(nan, 0.0), ..ok }, "position"),
            (Mov2dInput { velocity: Vec2::new(0.0, nan), ..ok }, "velocity"),
            (Mov2dInput { target: Point2::new(f64::INFINITY, 0.0), ..ok }, "target"),
            (Mov2dInput { final_velocity: Vec2::new(nan, nan), ..ok }, "final velocity"),
        ] {
            assert_eq!(mov2d(&p, &bad, &LIMITS), Err(Mov2dError::NonFinite(what)));
        }
        let fast = Mov2dInput { final_velocity: Vec2::new(2.0, 2.0), ..ok };
        assert!(matches!(mov2d(&p, &fast, &LIMITS), Err(Mov2dError::FinalSpeedAboveMax { .. })));
        let bad_params = Mov2dParams { lambda: 1.5, ..params() };
        assert!(matches!(mov2d(&bad_params, &ok, &LIMITS), Err(Mov2dError::InvalidParams(_))));
    }

    #[test]
    fn motion_comp_points_are_ta_apart_from_start_to_target() {
        let p = params();
        let inp = input((0.0, 0.0), (1.0, 1.0), (4.0, -2.0), (0.0, -1.0));
        let plan = mov2d(&p, &inp, &LIMITS).unwrap();
        let pp = motion_comp(&p, &plan);
        assert_eq!(pp[0].position, inp.position);
        assert_eq!(pp[0].velocity, inp.velocity);
        let last = pp.last().unwrap();
        assert_eq!((last.velocity, last.time), (inp.final_velocity, plan.total_time()));
        assert!(last.position.distance(inp.target) < p.epsilon);
        assert_eq!(pp.len(), (plan.total_time() / p.period).ceil() as usize + 1);
        for w in pp.windows(2) {
            assert!(w[1].time - w[0].time <= p.period + 1e-12);
            assert!(w[1].velocity.norm() <= LIMITS.max_speed + 1e-9);
            let dv = (w[1].velocity - w[0].velocity).norm();
            assert!(dv <= LIMITS.phase1_acceleration * (w[1].time - w[0].time) + 1e-9);
            // Each step moves at most max speed for its interval.
            assert!(w[0].position.distance(w[1].position) <= LIMITS.max_speed * (w[1].time - w[0].time) + 1e-9);
        }
    }
}
