//! The simulated ball's vertical motion (thesis §4.3.3): a lob flies a
//! ballistic arc under gravity (air resistance neglected, as the thesis
//! assumes), bounces on the carpet losing speed, and rolls once it has
//! settled. Heights are the ball's bottom above the ground.

use serde::{Deserialize, Serialize};

/// Standard gravity, m/s².
pub const GRAVITY: f64 = 9.81;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallFlightParams {
    /// Fraction of the vertical speed kept by a bounce on the carpet.
    pub ground_restitution: f64,
    /// Fraction of the horizontal speed kept by a bounce (carpet friction).
    pub bounce_horizontal_keep: f64,
    /// A bounce slower than this upwards ends the flight: the ball rolls, m/s.
    pub settle_speed: f64,
    /// Steepest kick the kicker can give, rad.
    pub max_kick_elevation: f64,
    /// The grabber only catches a ball this low, m.
    pub capture_max_height: f64,
}

/// Vertical state of the ball.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vertical {
    /// Bottom of the ball above the ground, m.
    pub height: f64,
    /// Upwards, m/s.
    pub speed: f64,
}

impl Vertical {
    /// On the ground and not rising: the ball rolls.
    pub fn grounded(&self) -> bool {
        self.height <= 0.0 && self.speed <= 0.0
    }
}

/// What one step of flight did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FlightStep {
    /// On the ground all step: rolling friction applies.
    Rolling,
    Flying,
    /// Hit the ground this step: the caller applies the horizontal loss.
    Bounced,
}

/// Advances the vertical state by `dt`. The arc is integrated exactly
/// (constant gravity), so a simulated lob follows the ballistic formula.
pub fn step(v: &mut Vertical, dt: f64, params: &BallFlightParams) -> FlightStep {
    if v.grounded() {
        *v = Vertical::default();
        return FlightStep::Rolling;
    }
    let height = v.height + v.speed * dt - 0.5 * GRAVITY * dt * dt;
    let speed = v.speed - GRAVITY * dt;
    if height > 0.0 {
        *v = Vertical { height, speed };
        return FlightStep::Flying;
    }
    // Touched down within the step: reflect what is left of it.
    let up = -speed * params.ground_restitution;
    *v = if up < params.settle_speed {
        Vertical::default()
    } else {
        Vertical { height: -height * params.ground_restitution, speed: up }
    };
    FlightStep::Bounced
}

/// The ball at one instant of a flight in its vertical plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneSample {
    /// s.
    pub time: f64,
    /// Horizontal distance from the kick spot, m.
    pub along: f64,
    /// Bottom of the ball above the ground, m.
    pub height: f64,
    /// The ball has touched the ground since the kick.
    pub bounced: bool,
}

/// A kick from the ground with `horizontal` and `vertical` exit speeds,
/// stepped by `dt` for `duration` exactly as the world moves its ball
/// (vertical step, bounce loss, rolling friction `rolling_deceleration`).
pub fn fly_in_plane(
    horizontal: f64,
    vertical: f64,
    duration: f64,
    dt: f64,
    rolling_deceleration: f64,
    params: &BallFlightParams,
) -> Vec<PlaneSample> {
    let mut v = Vertical { height: 0.0, speed: vertical.max(0.0) };
    let (mut along, mut speed, mut bounced) = (0.0, horizontal, false);
    let steps = if dt > 0.0 && duration > 0.0 { (duration / dt).ceil() as usize } else { 0 };
    let mut out = Vec::with_capacity(steps + 1);
    out.push(PlaneSample { time: 0.0, along, height: 0.0, bounced });
    for k in 1..=steps {
        match step(&mut v, dt, params) {
            FlightStep::Rolling => speed = speed.signum() * (speed.abs() - rolling_deceleration * dt).max(0.0),
            FlightStep::Flying => {}
            FlightStep::Bounced => {
                speed *= params.bounce_horizontal_keep;
                bounced = true;
            }
        }
        along += speed * dt;
        out.push(PlaneSample { time: k as f64 * dt, along, height: v.height, bounced });
    }
    out
}

/// Kick speed that sends a ball kicked at `elevation` from the ground over a
/// horizontal distance `distance` to arrive there at `height` (bottom, m);
/// `None` when the arc cannot reach that height there.
pub fn lob_speed(distance: f64, elevation: f64, height: f64) -> Option<f64> {
    lob_speed_on_the_move(distance, elevation, height, 0.0)
}

/// [`lob_speed`] for a kicker moving at `forward_speed` (m/s) along the kick:
/// the ball keeps the robot's speed on top of the kick's (thesis §6.1.5), so
/// it gets there sooner and higher than from a robot at rest.
pub fn lob_speed_on_the_move(distance: f64, elevation: f64, height: f64, forward_speed: f64) -> Option<f64> {
    let (s, c) = elevation.sin_cos();
    let tan = s / c;
    let rise = distance * tan - height;
    if distance <= 0.0 || c <= 0.0 || rise <= 0.0 || !forward_speed.is_finite() {
        return None;
    }
    // Ground speed w: rise·w² − u·D·tanθ·w − g·D²/2 = 0, the positive root.
    let b = forward_speed * distance * tan;
    let ground = (b + (b * b + 2.0 * rise * GRAVITY * distance * distance).sqrt()) / (2.0 * rise);
    let speed = (ground - forward_speed) / c;
    (speed > 0.0).then_some(speed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::simulator::tests::sim_params;

    #[test]
    fn a_moving_kicker_kicks_softer_for_the_same_arrival_height() {
        let (d, elevation, height) = (4.6, 0.7, 0.3);
        let at_rest = lob_speed(d, elevation, height).unwrap();
        let moving = lob_speed_on_the_move(d, elevation, height, 1.2).unwrap();
        assert!(moving < at_rest);
        // Flown out: the ball keeps the robot's 1.2 m/s along the ground.
        let ground = moving * elevation.cos() + 1.2;
        let t = d / ground;
        let h = moving * elevation.sin() * t - 0.5 * GRAVITY * t * t;
        assert!((h - height).abs() < 1e-9, "{h}");
        assert_eq!(lob_speed_on_the_move(d, elevation, height, 0.0), Some(at_rest));
        assert_eq!(lob_speed_on_the_move(d, 0.0, height, 1.0), None);
    }

    #[test]
    fn a_lob_follows_the_ballistic_arc_and_settles() {
        let params = sim_params().ball_flight;
        let mut v = Vertical { height: 0.0, speed: 4.0 };
        let dt = 0.01;
        let mut t = 0.0;
        let mut apex: f64 = 0.0;
        while step(&mut v, dt, &params) == FlightStep::Flying {
            t += dt;
            apex = apex.max(v.height);
            let exact = 4.0 * t - 0.5 * GRAVITY * t * t;
            assert!((v.height - exact).abs() < 1e-9, "{} vs {exact}", v.height);
        }
        assert!((apex - 16.0 / (2.0 * GRAVITY)).abs() < 0.01, "apex {apex}");
        assert!((t - 8.0 / GRAVITY).abs() < 0.02, "flight {t}");
        // The bounce keeps a fraction of the speed, and the ball comes to roll.
        assert!(v.speed > 0.0 && v.speed < 4.0 * params.ground_restitution + 0.1);
        let mut bounces = 1;
        for _ in 0..1000 {
            if step(&mut v, dt, &params) == FlightStep::Bounced {
                bounces += 1;
            }
        }
        assert!(v.grounded() && bounces >= 2, "{v:?} after {bounces} bounces");
    }

    #[test]
    fn a_flight_in_the_plane_lands_where_the_ballistic_formula_says() {
        let params = sim_params().ball_flight;
        let (vx, vz) = (5.0, 4.0);
        let path = fly_in_plane(vx, vz, 3.0, 0.001, 0.4, &params);
        let landing = path.iter().position(|s| s.bounced).unwrap();
        let d = 2.0 * vx * vz / GRAVITY;
        assert!((path[landing].along - d).abs() < 0.01, "{:?} vs {d}", path[landing]);
        let apex = path.iter().map(|s| s.height).fold(0.0, f64::max);
        assert!((apex - vz * vz / (2.0 * GRAVITY)).abs() < 1e-3);
        // It bounces, loses speed and comes to rest rolling.
        let last = path.last().unwrap();
        assert!(last.along > d && last.height == 0.0);
        assert!(path[path.len() - 1].along - path[path.len() - 2].along < vx * 0.001);
    }

    #[test]
    fn lob_speed_reaches_the_asked_height() {
        let (d, e, h) = (5.0, 0.7, 0.4);
        let s = lob_speed(d, e, h).unwrap();
        let (vx, vz) = (s * e.cos(), s * e.sin());
        let t = d / vx;
        assert!((vz * t - 0.5 * GRAVITY * t * t - h).abs() < 1e-9);
        assert_eq!(lob_speed(5.0, 0.01, 1.0), None);
    }
}
