//! The five basic walk actions of the role↔behaviour abstraction layer,
//! thesis §5.1.1.2 (right of the dashed line in Fig. 5.6): `setWalkForward`,
//! `setTurnLeft/Right` and `setRotateLeft/Right`.
//!
//! [`HumanoidWalk::set_walk_forward`], [`HumanoidWalk::set_turn_left`],
//! [`HumanoidWalk::set_turn_right`], [`HumanoidWalk::set_rotate_left`] and
//! [`HumanoidWalk::set_rotate_right`] are the **only** code that reads the
//! walk parameters ([`WalkParams`], the `[walk]` section of
//! `assets/agent/walk.toml`). Changing the walking method or its tuning means
//! changing these five functions and that file, nothing above them: the
//! actions in [`crate::motion::actions`] reach the walk only through
//! [`Locomotion`].
//!
//! The output is the omnidirectional walk request that the thesis' SPL
//! cursor parameterises (§5.1.1.2, "Cursor"): forward, left and turn speed as
//! fractions of the engine's full scale, and a step frequency. The engine's
//! full scale ([`WalkEngine`], section `[engine]`) says what a fraction of 1
//! means in m/s and rad/s; it is a property of the engine, not a choice of the
//! primitives, and is used to turn a command back into a velocity (odometry,
//! simulation) and for the lateral speed of a rotation around a point.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::Twist2;
use crate::motion::actions::{Locomotion, MotionIntent, Side};
use serde::{Deserialize, Serialize};

/// One cycle's request to an omnidirectional walk engine.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WalkCommand {
    /// Forward speed, fraction of the engine's full scale, in [−1, 1].
    pub x: f64,
    /// Left speed, fraction of full scale, in [−1, 1].
    pub y: f64,
    /// Counter-clockwise turn rate, fraction of full scale, in [−1, 1].
    pub theta: f64,
    /// Steps per second, Hz; 0 stands still.
    pub step_frequency: f64,
}

impl WalkCommand {
    /// Standing still: no step, no parameter of the walk involved.
    pub const STAND: WalkCommand = WalkCommand { x: 0.0, y: 0.0, theta: 0.0, step_frequency: 0.0 };
}

/// How the five primitives drive the walk, section `[walk]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkParams {
    /// Steps per second while walking, Hz.
    pub step_frequency: f64,
    /// setWalkForward: forward fraction at full speed.
    pub forward_x: f64,
    /// setTurnLeft/Right: forward fraction of the curve at full speed.
    pub turn_x: f64,
    /// setTurnLeft/Right: turn fraction of the curve at full speed.
    pub turn_theta: f64,
    /// setRotateLeft/Right: turn fraction at full speed.
    pub rotate_theta: f64,
}

/// What a fraction of 1 means for the walk engine, section `[engine]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkEngine {
    /// m/s at x = 1.
    pub max_forward: f64,
    /// m/s at y = 1.
    pub max_lateral: f64,
    /// rad/s at theta = 1.
    pub max_turn: f64,
}

impl WalkEngine {
    /// The robot-frame velocity the engine makes of `cmd` (fractions
    /// clamped to [−1, 1] as the engine would).
    pub fn expected_twist(&self, cmd: &WalkCommand) -> Twist2 {
        Twist2 {
            vx: fraction(cmd.x) * self.max_forward,
            vy: fraction(cmd.y) * self.max_lateral,
            omega: fraction(cmd.theta) * self.max_turn,
        }
    }
}

/// The file `assets/agent/walk.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkConfig {
    pub walk: WalkParams,
    pub engine: WalkEngine,
}

impl WalkConfig {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let c: WalkConfig = parse_toml(text, source_name)?;
        let w = &c.walk;
        let unit = [("forward_x", w.forward_x), ("turn_x", w.turn_x), ("turn_theta", w.turn_theta)];
        for (name, v) in unit.into_iter().chain([("rotate_theta", w.rotate_theta)]) {
            if !(v > 0.0 && v <= 1.0) {
                return Err(invalid(source_name, format!("walk.{name} must be in (0, 1], got {v}")));
            }
        }
        if !(w.step_frequency > 0.0 && w.step_frequency.is_finite()) {
            return Err(invalid(source_name, "walk.step_frequency must be positive"));
        }
        let e = &c.engine;
        for (name, v) in [("max_forward", e.max_forward), ("max_lateral", e.max_lateral), ("max_turn", e.max_turn)] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(invalid(source_name, format!("engine.{name} must be positive, got {v}")));
            }
        }
        Ok(c)
    }
}

/// A humanoid driven through the five basic walk actions.
#[derive(Clone, Debug, PartialEq)]
pub struct HumanoidWalk {
    walk: WalkParams,
    engine: WalkEngine,
}

impl HumanoidWalk {
    pub fn new(config: &WalkConfig) -> Self {
        Self { walk: config.walk.clone(), engine: config.engine.clone() }
    }

    pub fn engine(&self) -> &WalkEngine {
        &self.engine
    }

    /// setWalkForward: straight ahead at `speed` ∈ [0, 1] of the stable speed.
    pub fn set_walk_forward(&self, speed: f64) -> WalkCommand {
        let s = fraction(speed).max(0.0);
        WalkCommand { x: self.walk.forward_x * s, y: 0.0, theta: 0.0, step_frequency: self.walk.step_frequency }
    }

    /// setTurnLeft: a forward curve to the left; `speed` scales the whole
    /// curve, so its radius stays the same.
    pub fn set_turn_left(&self, speed: f64) -> WalkCommand {
        self.curve(1.0, speed)
    }

    /// setTurnRight: as [`Self::set_turn_left`], mirrored.
    pub fn set_turn_right(&self, speed: f64) -> WalkCommand {
        self.curve(-1.0, speed)
    }

    /// setRotateLeft: counter-clockwise on the spot (`radius` 0) or around a
    /// point `radius` m ahead (negative: behind), which needs a lateral speed
    /// of −ω·radius. Where that exceeds the engine's lateral full scale the
    /// turn slows so that the robot stays on the circle.
    pub fn set_rotate_left(&self, radius: f64, speed: f64) -> WalkCommand {
        self.rotation(1.0, radius, speed)
    }

    /// setRotateRight: as [`Self::set_rotate_left`], clockwise.
    pub fn set_rotate_right(&self, radius: f64, speed: f64) -> WalkCommand {
        self.rotation(-1.0, radius, speed)
    }

    // Shared bodies of the mirrored pairs; part of the five functions.
    fn curve(&self, sign: f64, speed: f64) -> WalkCommand {
        let s = fraction(speed).max(0.0);
        WalkCommand {
            x: self.walk.turn_x * s,
            y: 0.0,
            theta: sign * self.walk.turn_theta * s,
            step_frequency: self.walk.step_frequency,
        }
    }

    fn rotation(&self, sign: f64, radius: f64, speed: f64) -> WalkCommand {
        if !radius.is_finite() {
            return WalkCommand::STAND;
        }
        let mut theta = sign * self.walk.rotate_theta * fraction(speed).max(0.0);
        let mut y = -theta * self.engine.max_turn * radius / self.engine.max_lateral;
        if y.abs() > 1.0 {
            theta /= y.abs();
            y = y.signum();
        }
        WalkCommand { x: 0.0, y, theta, step_frequency: self.walk.step_frequency }
    }
}

impl Locomotion for HumanoidWalk {
    fn walk_forward(&self, speed: f64) -> MotionIntent {
        MotionIntent::Walk(self.set_walk_forward(speed))
    }
    fn turn(&self, side: Side, speed: f64) -> MotionIntent {
        MotionIntent::Walk(match side {
            Side::Left => self.set_turn_left(speed),
            Side::Right => self.set_turn_right(speed),
        })
    }
    fn rotate(&self, side: Side, radius: f64, speed: f64) -> MotionIntent {
        MotionIntent::Walk(match side {
            Side::Left => self.set_rotate_left(radius, speed),
            Side::Right => self.set_rotate_right(radius, speed),
        })
    }
    fn stop(&self) -> MotionIntent {
        MotionIntent::Walk(WalkCommand::STAND)
    }
    fn turn_radius(&self) -> f64 {
        // Read off setTurnLeft's command rather than the parameters.
        let t = self.engine.expected_twist(&self.set_turn_left(1.0));
        if t.omega > 0.0 { t.vx / t.omega } else { f64::INFINITY }
    }
}

/// A finite value clamped to [−1, 1]; anything else is 0.
fn fraction(v: f64) -> f64 {
    if v.is_finite() { v.clamp(-1.0, 1.0) } else { 0.0 }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn walk_config() -> WalkConfig {
        WalkConfig::from_toml(include_str!("../../../assets/agent/walk.toml"), "walk.toml").unwrap()
    }

    #[test]
    fn shipped_walk_config_loads() {
        let c = walk_config();
        assert!(c.walk.step_frequency > 0.0 && c.engine.max_forward > 0.0);
    }

    #[test]
    fn bad_walk_config_is_an_error() {
        let text = include_str!("../../../assets/agent/walk.toml");
        let err = WalkConfig::from_toml(&text.replace("[walk]", "[walk]\nstride = 1.0"), "w.toml").unwrap_err();
        assert!(err.message.contains("stride"), "{err}");
        let err = WalkConfig::from_toml(&text.replace("rotate_theta =", "rotate_theta = 1.5 #"), "w.toml");
        assert!(err.unwrap_err().message.contains("rotate_theta"));
    }

    #[test]
    fn the_five_primitives_have_the_right_signs() {
        let w = HumanoidWalk::new(&walk_config());
        let f = w.set_walk_forward(1.0);
        assert!(f.x > 0.0 && f.y == 0.0 && f.theta == 0.0 && f.step_frequency > 0.0);
        let (l, r) = (w.set_turn_left(1.0), w.set_turn_right(1.0));
        assert!(l.x > 0.0 && l.theta > 0.0 && r.x > 0.0 && r.theta < 0.0);
        assert_eq!(l.theta, -r.theta);
        let (l, r) = (w.set_rotate_left(0.0, 1.0), w.set_rotate_right(0.0, 1.0));
        assert!(l.x == 0.0 && l.y == 0.0 && l.theta > 0.0 && r.theta < 0.0);
    }

    #[test]
    fn rotation_around_a_point_ahead_moves_sideways_on_the_circle() {
        let w = HumanoidWalk::new(&walk_config());
        let r = 0.2;
        let cmd = w.set_rotate_left(r, 1.0);
        let t = w.engine().expected_twist(&cmd);
        // Counter-clockwise about a point ahead: the robot side-steps right.
        assert!(t.omega > 0.0 && t.vy < 0.0);
        assert!((t.vy + t.omega * r).abs() < 1e-12);
        // A radius too large for the lateral full scale slows the turn.
        let big = w.set_rotate_right(10.0, 1.0);
        let t = w.engine().expected_twist(&big);
        assert!((big.y - 1.0).abs() < 1e-12 && t.omega < 0.0);
        assert!((t.vy + t.omega * 10.0).abs() < 1e-9);
    }

    #[test]
    fn speed_scales_and_bad_speed_stands() {
        let w = HumanoidWalk::new(&walk_config());
        assert!((w.set_walk_forward(0.5).x - 0.5 * w.set_walk_forward(1.0).x).abs() < 1e-12);
        assert_eq!(w.set_walk_forward(7.0), w.set_walk_forward(1.0));
        assert_eq!(w.set_walk_forward(f64::NAN).x, 0.0);
        assert_eq!(w.set_rotate_left(f64::NAN, 1.0), WalkCommand::STAND);
        let c = w.set_turn_left(0.5);
        let full = w.set_turn_left(1.0);
        assert!((c.x / c.theta - full.x / full.theta).abs() < 1e-12, "the curve keeps its radius");
    }

    #[test]
    fn turn_radius_matches_the_curve() {
        let c = walk_config();
        let w = HumanoidWalk::new(&c);
        let expect = c.walk.turn_x * c.engine.max_forward / (c.walk.turn_theta * c.engine.max_turn);
        assert!((w.turn_radius() - expect).abs() < 1e-12);
    }
}
