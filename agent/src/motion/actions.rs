//! The actions of the role↔behaviour abstraction layer, thesis §5.1.1.2
//! (Fig. 5.6): `moveToBall`, `moveToPoint`, `rotate`, `moveToBallRel`,
//! `moveToPointRel` and `rotateRel`.
//!
//! The actions are the same for every robot; they reach the platform only
//! through [`Locomotion`], the primitives below the dashed line of Fig. 5.6:
//! walk forward, turn (a forward curve), rotate (on the spot or around a
//! point) and stop. [`OmniDrive`] implements them for a holonomic MSL base
//! and may also [`translate`](Locomotion::translate) in any direction while
//! turning; [`HumanoidWalk`](crate::motion::walk_primitives::HumanoidWalk) implements
//! them through the thesis' five basic walk actions.
//!
//! As in the thesis, `moveToPointRel` and `rotateRel` are the lower level:
//! every other action ends in one of them, re-evaluated every cycle.
//! Parameters come from `assets/agent/actions.toml`, one [`ActionParams`]
//! per kind of platform.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::{Field, Point2, Pose2, Robot, Twist2, Vec2, wrap_angle};
use crate::league::RobotLimits;
use crate::motion::walk_primitives::WalkCommand;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// Which way to turn: left is counter-clockwise.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Side {
    Left,
    Right,
}

impl Side {
    /// The shorter way to turn by `angle` (rad, counter-clockwise positive).
    pub fn towards(angle: f64) -> Side {
        if angle >= 0.0 { Side::Left } else { Side::Right }
    }
    pub fn sign(self) -> f64 {
        match self {
            Side::Left => 1.0,
            Side::Right => -1.0,
        }
    }
}

/// What an action asks of the platform this cycle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum MotionIntent {
    /// A robot-frame velocity for a wheeled base.
    Twist(Twist2),
    /// A request to an omnidirectional walk engine.
    Walk(WalkCommand),
}

impl MotionIntent {
    /// Whether this asks the robot to stand still.
    pub fn is_stop(&self) -> bool {
        match self {
            MotionIntent::Twist(t) => *t == Twist2::ZERO,
            MotionIntent::Walk(w) => *w == WalkCommand::STAND,
        }
    }
    pub fn twist(&self) -> Option<Twist2> {
        match self {
            MotionIntent::Twist(t) => Some(*t),
            MotionIntent::Walk(_) => None,
        }
    }
    pub fn walk(&self) -> Option<WalkCommand> {
        match self {
            MotionIntent::Walk(w) => Some(*w),
            MotionIntent::Twist(_) => None,
        }
    }
}

/// The platform primitives the actions are built on. `speed` is a fraction
/// in [0, 1] of the primitive's own speed, set by the action each cycle
/// (the thesis' "dynamically defined by the agent"); values outside are
/// clamped, non-finite ones stand still.
pub trait Locomotion {
    /// Straight ahead.
    fn walk_forward(&self, speed: f64) -> MotionIntent;
    /// Forward while curving to `side`; `speed` keeps the curve's radius.
    fn turn(&self, side: Side, speed: f64) -> MotionIntent;
    /// Rotate to `side` on the spot (`radius` 0) or around a point `radius`
    /// m ahead of the robot (negative: behind), keeping that point where it
    /// is in the robot frame.
    fn rotate(&self, side: Side, radius: f64, speed: f64) -> MotionIntent;
    fn stop(&self) -> MotionIntent;
    /// Radius of [`Self::turn`]'s curve, m: targets inside it are not
    /// reachable by curving and call for a rotation first.
    fn turn_radius(&self) -> f64;
    /// Holonomic platforms only: move with `velocity` (robot frame, norm ≤ 1
    /// as a fraction of full speed) while turning at `turn` ∈ [−1, 1] of full
    /// turn rate. `None` where the platform cannot.
    fn translate(&self, velocity: Vec2<Robot>, turn: f64) -> Option<MotionIntent> {
        let _ = (velocity, turn);
        None
    }
}

/// Limits of a holonomic (omni-wheeled) base, section `[omni_drive]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OmniParams {
    /// m/s.
    pub max_speed: f64,
    /// rad/s.
    pub max_omega: f64,
    /// Radius of the `turn` primitive's curve, m.
    pub curve_radius: f64,
}

/// An MSL omni-wheeled base: every primitive is a robot-frame twist.
#[derive(Clone, Debug, PartialEq)]
pub struct OmniDrive {
    params: OmniParams,
}

impl OmniDrive {
    pub fn new(params: &OmniParams) -> Self {
        Self { params: params.clone() }
    }
    /// `params` capped by a league's robot limits.
    pub fn for_robot(limits: &RobotLimits, params: &OmniParams) -> Self {
        Self {
            params: OmniParams {
                max_speed: params.max_speed.min(limits.max_speed),
                max_omega: params.max_omega.min(limits.max_angular_speed),
                curve_radius: params.curve_radius,
            },
        }
    }
}

impl Locomotion for OmniDrive {
    fn walk_forward(&self, speed: f64) -> MotionIntent {
        MotionIntent::Twist(Twist2 { vx: unit(speed) * self.params.max_speed, vy: 0.0, omega: 0.0 })
    }
    fn turn(&self, side: Side, speed: f64) -> MotionIntent {
        let p = &self.params;
        // Full turn rate bounds the curve's speed so its radius holds.
        let v = p.max_speed.min(p.max_omega * p.curve_radius) * unit(speed);
        MotionIntent::Twist(Twist2 { vx: v, vy: 0.0, omega: side.sign() * v / p.curve_radius })
    }
    fn rotate(&self, side: Side, radius: f64, speed: f64) -> MotionIntent {
        if !radius.is_finite() {
            return self.stop();
        }
        let p = &self.params;
        let mut omega = side.sign() * p.max_omega * unit(speed);
        // The lateral speed that keeps the centre in place, within the limit.
        let lateral = (omega * radius).abs();
        if lateral > p.max_speed {
            omega *= p.max_speed / lateral;
        }
        MotionIntent::Twist(Twist2 { vx: 0.0, vy: -omega * radius, omega })
    }
    fn stop(&self) -> MotionIntent {
        MotionIntent::Twist(Twist2::ZERO)
    }
    fn turn_radius(&self) -> f64 {
        self.params.curve_radius
    }
    fn translate(&self, velocity: Vec2<Robot>, turn: f64) -> Option<MotionIntent> {
        if !(velocity.x.is_finite() && velocity.y.is_finite() && turn.is_finite()) {
            return Some(self.stop());
        }
        let v = velocity.clamped(1.0) * self.params.max_speed;
        Some(MotionIntent::Twist(Twist2 { vx: v.x, vy: v.y, omega: turn.clamp(-1.0, 1.0) * self.params.max_omega }))
    }
}

/// How the actions decide, per kind of platform.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionParams {
    /// moveToPointRel walks straight when the target lies within this of
    /// the robot's front, rad.
    pub straight_threshold: f64,
    /// Beyond this misalignment it rotates in place before proceeding, rad;
    /// in between it curves.
    pub rotate_threshold: f64,
    /// A target this near is reached, m.
    pub arrival_tolerance: f64,
    /// A heading this near is reached, rad.
    pub heading_tolerance: f64,
    /// moveToPoint's checkpoint lies this far behind the target along the
    /// final heading, m; 0 goes straight to the target.
    pub checkpoint_distance: f64,
    /// A robot within this angle of the line behind a target (seen from the
    /// target) is lined up and goes straight for it, rad.
    pub corridor_angle: f64,
    /// The ball is reached this far from the robot's centre, m.
    pub ball_arrival_distance: f64,
    /// moveToBall with a heading first goes to a point this far behind the ball, m.
    pub ball_approach_distance: f64,
    /// Full speed from this far from a target, slower nearer, m.
    pub slow_distance: f64,
    /// Full turn rate from this heading error, slower nearer, rad.
    pub slow_angle: f64,
    /// Speed fraction never goes below this while moving.
    pub min_speed: f64,
}

impl ActionParams {
    pub fn validate(&self, source_name: &str) -> Result<(), ConfigError> {
        let positive = [
            ("straight_threshold", self.straight_threshold),
            ("rotate_threshold", self.rotate_threshold),
            ("arrival_tolerance", self.arrival_tolerance),
            ("heading_tolerance", self.heading_tolerance),
            ("corridor_angle", self.corridor_angle),
            ("ball_arrival_distance", self.ball_arrival_distance),
            ("ball_approach_distance", self.ball_approach_distance),
            ("slow_distance", self.slow_distance),
            ("slow_angle", self.slow_angle),
            ("min_speed", self.min_speed),
        ];
        for (name, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                return Err(invalid(source_name, format!("{name} must be positive, got {v}")));
            }
        }
        let cp = self.checkpoint_distance;
        let checks = [
            (cp.is_finite() && cp >= 0.0, "checkpoint_distance must be 0 or more"),
            (self.straight_threshold < self.rotate_threshold, "straight_threshold must be below rotate_threshold"),
            (self.rotate_threshold <= FRAC_PI_2, "rotate_threshold must be at most π/2"),
            (self.min_speed <= 1.0, "min_speed must be at most 1"),
            // A robot that reaches a checkpoint must find itself lined up.
            (
                cp == 0.0 || self.arrival_tolerance < cp * self.corridor_angle.tan(),
                "checkpoint too near for the corridor",
            ),
            (
                self.arrival_tolerance < self.ball_approach_distance * self.corridor_angle.tan(),
                "ball_approach_distance too near for the corridor",
            ),
            (self.corridor_angle < FRAC_PI_2, "corridor_angle must be below π/2"),
        ];
        match checks.iter().find(|(ok, _)| !ok) {
            Some((_, message)) => Err(invalid(source_name, *message)),
            None => Ok(()),
        }
    }
}

/// The file `assets/agent/actions.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionsConfig {
    /// For a holonomic base ([`OmniDrive`]).
    pub omni: ActionParams,
    /// For a walking humanoid ([`HumanoidWalk`](crate::motion::walk_primitives::HumanoidWalk)).
    pub humanoid: ActionParams,
    pub omni_drive: OmniParams,
}

impl ActionsConfig {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let c: ActionsConfig = parse_toml(text, source_name)?;
        c.omni.validate(&format!("{source_name} [omni]"))?;
        c.humanoid.validate(&format!("{source_name} [humanoid]"))?;
        let o = &c.omni_drive;
        let limits = [o.max_speed, o.max_omega, o.curve_radius];
        if !limits.iter().all(|v| *v > 0.0 && v.is_finite()) {
            return Err(invalid(source_name, "omni_drive limits must be positive"));
        }
        Ok(c)
    }
}

/// moveToPoint: to a field point, arriving with field `heading`. Plans the
/// checkpoint behind the target along the heading while the robot is not
/// lined up, goes for it with moveToPointRel, and turns to the heading on
/// arrival. Call every cycle.
pub fn move_to_point<L: Locomotion + ?Sized>(
    loco: &L,
    pose: Pose2,
    target: Point2<Field>,
    heading: f64,
    p: &ActionParams,
) -> MotionIntent {
    if !(pose_finite(pose) && target.is_finite() && heading.is_finite()) {
        return loco.stop();
    }
    if pose.position.distance(target) <= p.arrival_tolerance {
        return rotate(loco, pose, heading, None, p);
    }
    let goal = if p.checkpoint_distance > 0.0 && !lined_up(pose.position, target, heading, p.corridor_angle) {
        target - Vec2::from_angle(heading) * p.checkpoint_distance
    } else {
        target
    };
    drive(loco, pose.to_robot(goal), wrap_angle(heading - pose.heading), p.arrival_tolerance, p)
}

/// rotate: turn to field `heading` the shorter way, on the spot or around a
/// point `radius` m ahead (like the ball), slowing near the heading.
pub fn rotate<L: Locomotion + ?Sized>(
    loco: &L,
    pose: Pose2,
    heading: f64,
    radius: Option<f64>,
    p: &ActionParams,
) -> MotionIntent {
    let radius = radius.unwrap_or(0.0);
    if !(pose_finite(pose) && heading.is_finite() && radius.is_finite()) {
        return loco.stop();
    }
    let error = wrap_angle(heading - pose.heading);
    if error.abs() <= p.heading_tolerance {
        return loco.stop();
    }
    loco.rotate(Side::towards(error), radius, angle_speed(error.abs(), p))
}

/// moveToBall: to the ball at `ball` (robot frame, from the world model).
/// Without a heading it is moveToBallRel; with a field `heading` a robot
/// not yet lined up behind the ball first goes to the point
/// `ball_approach_distance` behind it, facing the heading.
pub fn move_to_ball<L: Locomotion + ?Sized>(
    loco: &L,
    pose: Pose2,
    ball: Point2<Robot>,
    heading: Option<f64>,
    p: &ActionParams,
) -> MotionIntent {
    let Some(heading) = heading else {
        return move_to_ball_rel(loco, ball, p);
    };
    if !(pose_finite(pose) && ball.is_finite() && heading.is_finite()) {
        return loco.stop();
    }
    let ball_field = pose.to_field(ball);
    if lined_up(pose.position, ball_field, heading, p.corridor_angle) {
        return move_to_ball_rel(loco, ball, p);
    }
    let approach = ball_field - Vec2::from_angle(heading) * p.ball_approach_distance;
    drive(loco, pose.to_robot(approach), wrap_angle(heading - pose.heading), p.arrival_tolerance, p)
}

/// moveToBallRel: straight for the ball at `ball` (robot frame), stopping
/// facing it at `ball_arrival_distance`.
pub fn move_to_ball_rel<L: Locomotion + ?Sized>(loco: &L, ball: Point2<Robot>, p: &ActionParams) -> MotionIntent {
    if !ball.is_finite() {
        return loco.stop();
    }
    let bearing = ball.coords().angle();
    if ball.coords().norm() <= p.ball_arrival_distance {
        if bearing.abs() <= p.straight_threshold {
            return loco.stop();
        }
        return loco.rotate(Side::towards(bearing), 0.0, angle_speed(bearing.abs(), p));
    }
    drive(loco, ball, bearing, p.ball_arrival_distance, p)
}

/// moveToPointRel: towards `target` (robot frame), facing it. Each cycle:
/// forward when aligned, a curve for a small misalignment, rotation in
/// place for a large one; a holonomic base translates straight at it.
pub fn move_to_point_rel<L: Locomotion + ?Sized>(loco: &L, target: Point2<Robot>, p: &ActionParams) -> MotionIntent {
    if !target.is_finite() {
        return loco.stop();
    }
    drive(loco, target, target.coords().angle(), p.arrival_tolerance, p)
}

/// rotateRel: keep rotating to `direction`, on the spot or around a point
/// `radius` m ahead, at full turn rate.
pub fn rotate_rel<L: Locomotion + ?Sized>(loco: &L, direction: Side, radius: Option<f64>) -> MotionIntent {
    let radius = radius.unwrap_or(0.0);
    if !radius.is_finite() {
        return loco.stop();
    }
    loco.rotate(direction, radius, 1.0)
}

/// The body of moveToPointRel: to `target` (robot frame), stopping within
/// `arrival`; a holonomic base turns towards the robot-relative heading
/// `face` meanwhile, a non-holonomic one faces its path.
fn drive<L: Locomotion + ?Sized>(
    loco: &L,
    target: Point2<Robot>,
    face: f64,
    arrival: f64,
    p: &ActionParams,
) -> MotionIntent {
    let offset = target.coords();
    let distance = offset.norm();
    if !(distance.is_finite() && face.is_finite()) || distance <= arrival {
        return loco.stop();
    }
    let speed = (distance - arrival) / p.slow_distance;
    let speed = speed.clamp(p.min_speed, 1.0);
    if let Some(m) = loco.translate(offset.normalized() * speed, (face / p.slow_angle).clamp(-1.0, 1.0)) {
        return m;
    }
    let bearing = offset.angle();
    let side = Side::towards(bearing);
    let misalignment = bearing.abs();
    // The curve through the robot, tangent to its heading and through the
    // target has radius d / (2 sin α); a tighter curve than ours cannot get there.
    let reachable = 2.0 * loco.turn_radius() * misalignment.sin() <= distance;
    if misalignment > p.rotate_threshold || !reachable {
        loco.rotate(side, 0.0, angle_speed(misalignment, p))
    } else if misalignment > p.straight_threshold {
        loco.turn(side, speed)
    } else {
        loco.walk_forward(speed)
    }
}

/// Whether `position` lies behind `target` within the corridor angle of the
/// line through it along `heading`.
fn lined_up(position: Point2<Field>, target: Point2<Field>, heading: f64, corridor_angle: f64) -> bool {
    let d = position - target;
    let u = Vec2::from_angle(heading);
    let behind = -d.dot(u);
    behind > 0.0 && d.cross(u).abs() <= behind * corridor_angle.tan()
}

fn angle_speed(error: f64, p: &ActionParams) -> f64 {
    (error / p.slow_angle).clamp(p.min_speed, 1.0)
}

fn pose_finite(pose: Pose2) -> bool {
    pose.position.is_finite() && pose.heading.is_finite()
}

fn unit(speed: f64) -> f64 {
    if speed.is_finite() { speed.clamp(0.0, 1.0) } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::walk_primitives::HumanoidWalk;
    use crate::motion::walk_primitives::tests::walk_config;
    use std::f64::consts::PI;

    fn config() -> ActionsConfig {
        ActionsConfig::from_toml(include_str!("../../../assets/agent/actions.toml"), "actions.toml").unwrap()
    }
    fn humanoid() -> (HumanoidWalk, ActionParams) {
        (HumanoidWalk::new(&walk_config()), config().humanoid)
    }
    fn omni() -> (OmniDrive, ActionParams) {
        let c = config();
        (OmniDrive::new(&c.omni_drive), c.omni)
    }

    /// One cycle of a perfect kinematic platform.
    fn step(pose: Pose2, intent: MotionIntent, dt: f64) -> Pose2 {
        let twist = match intent {
            MotionIntent::Twist(t) => t,
            MotionIntent::Walk(w) => walk_config().engine.expected_twist(&w),
        };
        pose.moved_by(twist.scaled(dt))
    }

    /// Runs `action` for `seconds`; returns the final pose, the last intent
    /// and every pose on the way.
    fn simulate(
        mut pose: Pose2,
        seconds: f64,
        dt: f64,
        mut action: impl FnMut(Pose2) -> MotionIntent,
    ) -> (Pose2, MotionIntent, Vec<Pose2>) {
        let mut path = vec![pose];
        let mut last = action(pose);
        for _ in 0..(seconds / dt) as usize {
            last = action(pose);
            pose = step(pose, last, dt);
            path.push(pose);
        }
        (pose, last, path)
    }

    #[test]
    fn shipped_actions_config_loads_and_checks() {
        let c = config();
        assert!(c.humanoid.checkpoint_distance > 0.0);
        let text = include_str!("../../../assets/agent/actions.toml");
        let err = ActionsConfig::from_toml(&text.replace("[omni_drive]", "[omni_drive]\nwheels = 3"), "a.toml");
        assert!(err.unwrap_err().message.contains("wheels"));
        let mut bad = c.humanoid.clone();
        bad.straight_threshold = bad.rotate_threshold + 0.1;
        assert!(bad.validate("x").is_err());
        let mut bad = c.humanoid.clone();
        bad.min_speed = f64::NAN;
        assert!(bad.validate("x").is_err());
    }

    #[test]
    fn humanoid_walks_forward_at_an_aligned_target() {
        let (w, p) = humanoid();
        let m = move_to_point_rel(&w, Point2::new(3.0, 0.05), &p);
        assert_eq!(m, MotionIntent::Walk(w.set_walk_forward(1.0)));
    }

    #[test]
    fn humanoid_curves_towards_a_small_misalignment() {
        let (w, p) = humanoid();
        let a = (p.straight_threshold + p.rotate_threshold) / 2.0;
        let left = Point2::new(3.0 * a.cos(), 3.0 * a.sin());
        let right = Point2::new(3.0 * a.cos(), -3.0 * a.sin());
        assert_eq!(move_to_point_rel(&w, left, &p), MotionIntent::Walk(w.set_turn_left(1.0)));
        assert_eq!(move_to_point_rel(&w, right, &p), MotionIntent::Walk(w.set_turn_right(1.0)));
        assert!(move_to_point_rel(&w, left, &p).walk().unwrap().theta > 0.0);
    }

    #[test]
    fn humanoid_rotates_in_place_at_a_large_misalignment() {
        let (w, p) = humanoid();
        for (target, positive) in [(Point2::new(-1.0, 2.0), true), (Point2::new(0.2, -2.0), false)] {
            let c = move_to_point_rel(&w, target, &p).walk().unwrap();
            assert!(c.x == 0.0 && c.y == 0.0, "{c:?}");
            assert_eq!(c.theta > 0.0, positive, "{c:?}");
        }
        // A small misalignment inside the curve's reach rotates too.
        let a = (p.straight_threshold + p.rotate_threshold) / 2.0;
        let near = w.turn_radius() * a.sin();
        let c = move_to_point_rel(&w, Point2::new(near * a.cos(), near * a.sin()), &p).walk().unwrap();
        assert!(c.x == 0.0 && c.theta > 0.0, "{c:?}");
    }

    #[test]
    fn humanoid_stops_on_arrival() {
        let (w, p) = humanoid();
        let m = move_to_point_rel(&w, Point2::new(p.arrival_tolerance * 0.5, 0.0), &p);
        assert!(m.is_stop(), "{m:?}");
        assert!(!move_to_point_rel(&w, Point2::new(p.arrival_tolerance * 2.0, 0.0), &p).is_stop());
    }

    #[test]
    fn omni_translates_sideways_while_turning() {
        let (o, p) = omni();
        let t = move_to_point_rel(&o, Point2::new(0.0, 2.0), &p).twist().unwrap();
        assert!(t.vy > 0.0 && t.vx.abs() < 1e-9 && t.omega > 0.0, "{t:?}");
        // move_to_point turns to the final heading, not to the path.
        let t = move_to_point(&o, Pose2::new(0.0, 0.0, 0.0), Point2::new(0.0, 2.0), -1.0, &p).twist().unwrap();
        assert!(t.vy > 0.0 && t.omega < 0.0, "{t:?}");
    }

    fn assert_arrives(
        loco: &dyn Locomotion,
        p: &ActionParams,
        start: Pose2,
        target: Point2<Field>,
        heading: f64,
        dt: f64,
    ) {
        let (end, last, _) = simulate(start, 60.0, dt, |pose| move_to_point(loco, pose, target, heading, p));
        assert!(last.is_stop(), "still moving from {start:?}: {last:?} at {end:?}");
        assert!(end.position.distance(target) <= p.arrival_tolerance + 1e-9, "{start:?} ended at {end:?}");
        assert!(wrap_angle(end.heading - heading).abs() <= p.heading_tolerance + 1e-9, "{start:?} ended at {end:?}");
    }

    #[test]
    fn move_to_point_arrives_with_the_heading() {
        // The last start is on the target: only the final rotation is left.
        let starts = [
            Pose2::new(0.0, 0.0, 0.0),
            Pose2::new(2.0, 2.0, PI),
            Pose2::new(1.5, -0.5, -2.0),
            Pose2::new(1.5, 1.0, 0.3),
        ];
        let target = Point2::new(1.5, 1.0);
        let (w, hp) = humanoid();
        let (o, op) = omni();
        for start in starts {
            for heading in [FRAC_PI_2, PI, -0.4] {
                assert_arrives(&w, &hp, start, target, heading, 1.0 / 30.0);
                assert_arrives(&o, &op, start, target, heading, 1.0 / 25.0);
            }
        }
    }

    #[test]
    fn humanoid_comes_in_along_the_final_heading() {
        // The checkpoint makes the last stretch run along the heading, so the
        // final rotation is small.
        let (w, p) = humanoid();
        let target = Point2::new(1.0, 1.0);
        let (_, _, path) =
            simulate(Pose2::new(0.0, 0.0, 0.0), 60.0, 1.0 / 30.0, |pose| move_to_point(&w, pose, target, PI, &p));
        let arrival = path.iter().find(|q| q.position.distance(target) <= p.arrival_tolerance).unwrap();
        assert!(
            wrap_angle(arrival.heading - PI).abs() < 2.0 * (p.corridor_angle + p.straight_threshold),
            "{arrival:?}"
        );
    }

    #[test]
    fn rotate_around_a_point_keeps_the_radius() {
        let (w, hp) = humanoid();
        let (o, op) = omni();
        let cases: [(&dyn Locomotion, &ActionParams, f64); 2] = [(&w, &hp, 1.0 / 30.0), (&o, &op, 1.0 / 25.0)];
        for (loco, p, dt) in cases {
            let r = 0.3;
            let start = Pose2::new(1.0, -1.0, 0.5);
            let centre = start.to_field(Point2::new(r, 0.0));
            let goal = start.heading + 2.5;
            let (end, last, path) = simulate(start, 30.0, dt, |pose| rotate(loco, pose, goal, Some(r), p));
            for q in &path {
                assert!((q.position.distance(centre) - r).abs() < 5e-3, "{q:?}");
            }
            assert!(last.is_stop());
            assert!(wrap_angle(end.heading - goal).abs() <= p.heading_tolerance + 1e-9);
            // The centre is still straight ahead.
            let ahead = end.to_robot(centre);
            assert!(ahead.y.abs() < 0.03 && (ahead.x - r).abs() < 5e-3, "{ahead:?}");
        }
    }

    #[test]
    fn rotate_takes_the_shorter_way() {
        let (w, p) = humanoid();
        let pose = Pose2::new(0.0, 0.0, 3.0);
        assert!(rotate(&w, pose, -3.0, None, &p).walk().unwrap().theta > 0.0);
        assert!(rotate(&w, pose, 2.0, None, &p).walk().unwrap().theta < 0.0);
        assert!(rotate(&w, pose, 3.0, None, &p).is_stop());
        assert!(rotate_rel(&w, Side::Right, None).walk().unwrap().theta < 0.0);
    }

    fn assert_reaches_ball(loco: &dyn Locomotion, p: &ActionParams, heading: Option<f64>, dt: f64) {
        let ball = Point2::<Field>::new(2.0, -1.0);
        let start = Pose2::new(-0.5, 0.5, 2.5);
        let (end, last, _) =
            simulate(start, 60.0, dt, |pose| move_to_ball(loco, pose, pose.to_robot(ball), heading, p));
        let rel = end.to_robot(ball);
        assert!(last.is_stop(), "{last:?} at {end:?}");
        assert!(rel.coords().norm() <= p.ball_arrival_distance + 1e-9, "{end:?}");
        assert!(rel.coords().angle().abs() <= p.straight_threshold + 1e-9, "not facing the ball: {rel:?}");
        if let Some(h) = heading {
            let behind = ball - end.position;
            let off = wrap_angle(behind.angle() - h).abs();
            assert!(off <= p.corridor_angle + 0.05, "came in {off} rad off the heading");
        }
    }

    #[test]
    fn move_to_ball_reaches_the_ball() {
        let (w, hp) = humanoid();
        let (o, op) = omni();
        for heading in [None, Some(0.0), Some(-2.0)] {
            assert_reaches_ball(&w, &hp, heading, 1.0 / 30.0);
            assert_reaches_ball(&o, &op, heading, 1.0 / 25.0);
        }
    }

    fn intent_finite(m: &MotionIntent) -> bool {
        match m {
            MotionIntent::Twist(t) => t.is_finite(),
            MotionIntent::Walk(w) => [w.x, w.y, w.theta, w.step_frequency].iter().all(|v| v.is_finite()),
        }
    }

    #[test]
    fn degenerate_inputs_stop_without_panicking() {
        let (w, hp) = humanoid();
        let (o, op) = omni();
        let cases: [(&dyn Locomotion, &ActionParams); 2] = [(&w, &hp), (&o, &op)];
        let nan = f64::NAN;
        for (loco, p) in cases {
            let pose = Pose2::new(1.0, 1.0, 0.0);
            // Target at the robot, heading reached: nothing to do.
            assert!(move_to_point(loco, pose, pose.position, 0.0, p).is_stop());
            assert!(move_to_point_rel(loco, Point2::origin(), p).is_stop());
            assert!(move_to_ball_rel(loco, Point2::origin(), p).is_stop());
            // A ball at the robot's centre with a heading: back off to the approach point.
            let m = move_to_ball(loco, pose, Point2::origin(), Some(1.0), p);
            assert!(!m.is_stop() && intent_finite(&m), "{m:?}");
            let bad_pose = Pose2 { position: Point2::new(nan, 0.0), heading: 0.0 };
            assert!(move_to_point(loco, bad_pose, Point2::new(1.0, 0.0), 0.0, p).is_stop());
            assert!(move_to_point(loco, pose, Point2::new(nan, 0.0), 0.0, p).is_stop());
            assert!(move_to_point(loco, pose, Point2::new(3.0, 0.0), nan, p).is_stop());
            assert!(move_to_point_rel(loco, Point2::new(f64::INFINITY, 0.0), p).is_stop());
            assert!(move_to_ball(loco, pose, Point2::new(nan, nan), None, p).is_stop());
            assert!(move_to_ball(loco, pose, Point2::new(1.0, 0.0), Some(nan), p).is_stop());
            assert!(rotate(loco, pose, nan, None, p).is_stop());
            assert!(rotate(loco, pose, 1.0, Some(nan), p).is_stop());
            assert!(rotate_rel(loco, Side::Left, Some(f64::INFINITY)).is_stop());
        }
    }
}
