//! Ballistic trajectory of a flying ball (thesis §4.3.3.5, Algorithm 2).
//!
//! Air resistance is neglected, so the ball's centre follows x(t), y(t)
//! linear in time and z(t) a parabola under gravity. The last detections
//! are kept in a circular history, each flagged as supporting the current
//! trajectory or not: a detection supports it when it lies within the
//! support distance (one ball) of where the trajectory puts the ball at
//! that instant. When neither the current nor the previous detection
//! supports it, the trajectory is reset and initialised from the last
//! points; otherwise it is refined by a least-squares fit of the supporting
//! points. From the trajectory follow the touchdown point and where and when
//! the ball crosses a line, such as the goal line.

use crate::frames::{Field, Point2, Point3, Vec2};
use crate::math::polynomial_fit::fit_polynomial;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Standard gravity, m/s².
pub const GRAVITY: f64 = 9.81;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectoryParams {
    /// Detections kept (the thesis keeps 10, about one kick's worth).
    pub history: usize,
    /// A detection this close to the trajectory supports it, m.
    pub support_distance: f64,
    /// A reset trajectory is initialised from this many last detections.
    pub init_points: usize,
    /// With no detection for this long the trajectory is forgotten, s.
    pub forget_after: f64,
}

/// A ballistic path of the ball's centre: position `origin` at time `t0`,
/// ground velocity and upward speed then.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Ballistic {
    pub t0: f64,
    pub origin: Point3<Field>,
    pub velocity: Vec2<Field>,
    pub vertical_speed: f64,
}

/// Where and when a path crosses a line.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Crossing {
    pub time: f64,
    /// The centre there; its height is clamped to `ground` after a touchdown.
    pub point: Point3<Field>,
    /// The ball has come down before reaching the line.
    pub after_touchdown: bool,
}

impl Ballistic {
    pub fn at(&self, t: f64) -> Point3<Field> {
        let dt = t - self.t0;
        Point3::new(
            self.origin.x + self.velocity.x * dt,
            self.origin.y + self.velocity.y * dt,
            self.origin.z + self.vertical_speed * dt - 0.5 * GRAVITY * dt * dt,
        )
    }

    /// The least-squares path through timed centres; `None` with fewer than
    /// two distinct instants.
    pub fn fit(samples: &[(f64, Point3<Field>)]) -> Option<Ballistic> {
        let t0 = samples.last()?.0;
        let ts: Vec<f64> = samples.iter().map(|(t, _)| t - t0).collect();
        let line = |values: Vec<f64>| fit_polynomial(&ts, &values, 1);
        let x = line(samples.iter().map(|(_, p)| p.x).collect())?;
        let y = line(samples.iter().map(|(_, p)| p.y).collect())?;
        // With gravity known, z + g·τ²/2 is linear in τ.
        let z = line(samples.iter().zip(&ts).map(|((_, p), t)| p.z + 0.5 * GRAVITY * t * t).collect())?;
        Some(Ballistic {
            t0,
            origin: Point3::new(x[0], y[0], z[0]),
            velocity: Vec2::new(x[1], y[1]),
            vertical_speed: z[1],
        })
    }

    /// First instant at or after `from` when the centre comes down to
    /// `height` (a ball radius for touchdown).
    pub fn descends_to(&self, height: f64, from: f64) -> Option<f64> {
        // origin.z + v·τ − g·τ²/2 = height, the later root.
        let (a, b, c) = (-0.5 * GRAVITY, self.vertical_speed, self.origin.z - height);
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return None;
        }
        let tau = (-b - disc.sqrt()) / (2.0 * a);
        let t = self.t0 + tau;
        (t >= from).then_some(t)
    }

    /// Where the ball comes down to `ball_radius` (its centre on the ground
    /// plane), if it does after `from`.
    pub fn touchdown(&self, ball_radius: f64, from: f64) -> Option<(f64, Point2<Field>)> {
        let t = self.descends_to(ball_radius, from)?;
        Some((t, self.at(t).ground()))
    }

    /// When and where the path crosses the line x = `line_x`, at or after
    /// `from`. The ground track is straight even through a bounce, so the
    /// side position holds after touchdown; the height then is unknown and
    /// set to the ground (`ball_radius`).
    pub fn crossing_x(&self, line_x: f64, from: f64, ball_radius: f64) -> Option<Crossing> {
        if self.velocity.x.abs() < 1e-9 {
            return None;
        }
        let t = self.t0 + (line_x - self.origin.x) / self.velocity.x;
        if t < from {
            return None;
        }
        let p = self.at(t);
        let after_touchdown = p.z < ball_radius;
        let z = if after_touchdown { ball_radius } else { p.z };
        Some(Crossing { time: t, point: Point3::new(p.x, p.y, z), after_touchdown })
    }

    /// `n` points along the path from `from` to `to`, for drawing.
    pub fn sampled(&self, from: f64, to: f64, n: usize) -> Vec<Point3<Field>> {
        let steps = n.max(2) - 1;
        (0..=steps).map(|k| self.at(from + (to - from) * k as f64 / steps as f64)).collect()
    }
}

#[derive(Clone, Copy, Debug)]
struct Detection {
    time: f64,
    position: Point3<Field>,
    supports: bool,
}

/// What the last detection did to the trajectory (Algorithm 2's branches).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TrajectoryUpdate {
    /// No detection this cycle.
    None,
    /// Neither the current nor the last detection supported it: started afresh.
    Reset,
    /// Refitted through the supporting detections.
    Refined,
}

pub struct BallTrajectory {
    params: TrajectoryParams,
    history: VecDeque<Detection>,
    trajectory: Option<Ballistic>,
    last_detection: f64,
    last_update: TrajectoryUpdate,
}

impl BallTrajectory {
    pub fn new(params: TrajectoryParams) -> Self {
        BallTrajectory {
            history: VecDeque::with_capacity(params.history + 1),
            params,
            trajectory: None,
            last_detection: f64::NEG_INFINITY,
            last_update: TrajectoryUpdate::None,
        }
    }

    pub fn trajectory(&self) -> Option<Ballistic> {
        self.trajectory
    }
    pub fn last_update(&self) -> TrajectoryUpdate {
        self.last_update
    }

    /// Forgets every detection and the trajectory.
    pub fn clear(&mut self) {
        self.history.clear();
        self.trajectory = None;
        self.last_update = TrajectoryUpdate::None;
    }

    /// Algorithm 2 for one cycle, with this cycle's detection if any.
    pub fn cycle(&mut self, time: f64, detection: Option<Point3<Field>>) -> Option<Ballistic> {
        self.last_update = TrajectoryUpdate::None;
        let Some(position) = detection else {
            if time - self.last_detection > self.params.forget_after {
                self.clear();
            }
            return self.trajectory;
        };
        self.last_detection = time;
        let supports = self.trajectory.is_some_and(|t| t.at(time).distance(position) < self.params.support_distance);
        let last_supported = self.history.back().is_some_and(|d| d.supports);
        self.history.push_back(Detection { time, position, supports });
        while self.history.len() > self.params.history.max(2) {
            self.history.pop_front();
        }
        if !supports && !last_supported {
            self.initialize_from_last_points();
            self.last_update = TrajectoryUpdate::Reset;
        } else if self.trajectory.is_some() {
            self.refine();
            self.last_update = TrajectoryUpdate::Refined;
        }
        self.trajectory
    }

    fn initialize_from_last_points(&mut self) {
        let n = self.history.len();
        let first = n.saturating_sub(self.params.init_points.max(2));
        for d in self.history.iter_mut() {
            d.supports = false;
        }
        let points: Vec<(f64, Point3<Field>)> = self.history.range(first..).map(|d| (d.time, d.position)).collect();
        self.trajectory = Ballistic::fit(&points);
        // The points it was built from support it as far as they fit.
        if let Some(t) = self.trajectory {
            for d in self.history.range_mut(first..) {
                d.supports = t.at(d.time).distance(d.position) < self.params.support_distance;
            }
        }
    }

    fn refine(&mut self) {
        let points: Vec<(f64, Point3<Field>)> =
            self.history.iter().filter(|d| d.supports).map(|d| (d.time, d.position)).collect();
        if let Some(t) = Ballistic::fit(&points) {
            self.trajectory = Some(t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::rng::SimRng;
    use crate::params::tests::agent_params;

    fn lob() -> Ballistic {
        Ballistic {
            t0: 0.0,
            origin: Point3::new(-3.0, 1.0, 0.11),
            velocity: Vec2::new(-5.0, -0.8),
            vertical_speed: 4.0,
        }
    }

    fn params() -> TrajectoryParams {
        agent_params().airborne.trajectory
    }

    #[test]
    fn fits_a_ballistic_path_from_noisy_samples() {
        let truth = lob();
        let mut rng = SimRng::seeded(3);
        let samples: Vec<(f64, Point3<Field>)> = (0..10)
            .map(|k| {
                let t = 0.1 + k as f64 * 0.033;
                let p = truth.at(t);
                (t, Point3::new(p.x + rng.gaussian(0.02), p.y + rng.gaussian(0.02), p.z + rng.gaussian(0.02)))
            })
            .collect();
        let fit = Ballistic::fit(&samples).unwrap();
        let (t_true, at_true) = truth.touchdown(0.11, 0.0).unwrap();
        let (t_fit, at_fit) = fit.touchdown(0.11, 0.0).unwrap();
        assert!((t_fit - t_true).abs() < 0.05, "touchdown at {t_fit} s, truly {t_true}");
        assert!(at_fit.distance(at_true) < 0.25, "touchdown at {at_fit:?}, truly {at_true:?}");
        let goal = fit.crossing_x(-9.0, 0.0, 0.11).unwrap();
        let goal_true = truth.crossing_x(-9.0, 0.0, 0.11).unwrap();
        assert!((goal.point.y - goal_true.point.y).abs() < 0.15, "{goal:?} vs {goal_true:?}");
        assert!(goal_true.after_touchdown, "this lob lands before the line");
    }

    #[test]
    fn crossing_of_a_line_and_touchdown_of_an_exact_path() {
        let b = lob();
        let c = b.crossing_x(-5.0, 0.0, 0.11).unwrap();
        assert!((c.time - 0.4).abs() < 1e-12 && (c.point.y - 0.68).abs() < 1e-12);
        assert!(!c.after_touchdown && (c.point.z - b.at(0.4).z).abs() < 1e-12);
        // Behind the ball it does not cross again.
        assert_eq!(b.crossing_x(0.0, 0.0, 0.11), None);
        let (t, _) = b.touchdown(0.11, 0.0).unwrap();
        assert!((t - 8.0 / GRAVITY).abs() < 1e-9);
    }

    #[test]
    fn a_stray_detection_is_ignored_and_two_reset_the_trajectory() {
        let truth = lob();
        let mut traj = BallTrajectory::new(params());
        let dt = 0.033;
        let mut t = 0.0;
        for _ in 0..5 {
            t += dt;
            traj.cycle(t, Some(truth.at(t)));
        }
        assert_eq!(traj.last_update(), TrajectoryUpdate::Refined);
        let fitted = traj.trajectory().unwrap();
        assert!(fitted.at(1.0).distance(truth.at(1.0)) < 1e-6);
        // One detection far off (a false positive): refined, still the lob.
        t += dt;
        let stray = Point3::new(2.0, 2.0, 1.5);
        traj.cycle(t, Some(stray));
        assert_eq!(traj.last_update(), TrajectoryUpdate::Refined);
        assert!(traj.trajectory().unwrap().at(1.0).distance(truth.at(1.0)) < 1e-6);
        // A good one again, then a new path twice in a row: reset onto it.
        t += dt;
        traj.cycle(t, Some(truth.at(t)));
        assert_eq!(traj.last_update(), TrajectoryUpdate::Refined);
        let other = Ballistic { origin: Point3::new(4.0, -3.0, 1.0), t0: t, ..lob() };
        t += dt;
        traj.cycle(t, Some(other.at(t)));
        assert_eq!(traj.last_update(), TrajectoryUpdate::Refined);
        t += dt;
        traj.cycle(t, Some(other.at(t)));
        assert_eq!(traj.last_update(), TrajectoryUpdate::Reset);
        // Within a few detections it follows the new path.
        for _ in 0..params().init_points + 1 {
            t += dt;
            traj.cycle(t, Some(other.at(t)));
        }
        assert_eq!(traj.last_update(), TrajectoryUpdate::Refined);
        assert!(traj.trajectory().unwrap().at(t + 0.3).distance(other.at(t + 0.3)) < 0.05);
    }

    #[test]
    fn history_is_bounded_and_silence_forgets() {
        let p = params();
        let truth = lob();
        let mut traj = BallTrajectory::new(p.clone());
        let mut t = 0.0;
        for _ in 0..3 * p.history {
            t += 0.02;
            traj.cycle(t, Some(truth.at(t)));
        }
        assert_eq!(traj.history.len(), p.history);
        assert!(traj.cycle(t + 0.5 * p.forget_after, None).is_some());
        assert!(traj.cycle(t + 1.5 * p.forget_after, None).is_none());
    }
}
