//! Keeps a robot from charging into opponents. The MSL rules call a push on
//! the robot that drives into another, and the referee sends it off (thesis
//! §5.1.1.2, the Penalized role), so every behaviour's velocity passes here
//! last: towards each opponent nearby, the robot closes no faster than it
//! can brake to a gentle contact speed before the bodies touch.

use crate::frames::{Field, Point2, Vec2};
use crate::league::RobotLimits;
use crate::worldstate::{FIRST_NON_TEAMMATE_ID, ObstacleRecord};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChargeLimitParams {
    /// Opponents nearer than this (centre to centre) are watched, m.
    pub watch_distance: f64,
    /// Closing speed allowed at contact, m/s: well under the referee's push.
    pub contact_speed: f64,
    /// Fraction of the robot's braking acceleration the limit counts on.
    pub braking_fraction: f64,
}

/// `velocity` (field frame) of a robot at `position`, with its component
/// towards each watched opponent capped at the speed from which it can
/// still brake to `contact_speed` over the gap between the bodies.
pub fn limit_charge(
    params: &ChargeLimitParams,
    robot: &RobotLimits,
    position: Point2<Field>,
    velocity: Vec2<Field>,
    obstacles: &[ObstacleRecord],
) -> Vec2<Field> {
    let braking = robot.max_acceleration * params.braking_fraction;
    let mut v = velocity;
    for o in obstacles.iter().filter(|o| o.id >= FIRST_NON_TEAMMATE_ID) {
        let offset = o.position - position;
        let distance = offset.norm();
        if distance >= params.watch_distance || distance < 1e-6 {
            continue;
        }
        let towards = offset * (1.0 / distance);
        let gap = (distance - robot.radius - o.radius).max(0.0);
        let allowed = (params.contact_speed * params.contact_speed + 2.0 * braking * gap).sqrt();
        let closing = v.dot(towards);
        if closing > allowed {
            v = v - towards * (closing - allowed);
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> ChargeLimitParams {
        ChargeLimitParams { watch_distance: 2.0, contact_speed: 0.5, braking_fraction: 0.5 }
    }

    fn robot() -> RobotLimits {
        RobotLimits {
            radius: 0.25,
            height: 0.8,
            max_speed: 2.5,
            max_acceleration: 3.0,
            max_angular_speed: 6.0,
            max_angular_acceleration: 15.0,
        }
    }

    fn opponent(x: f64, y: f64) -> ObstacleRecord {
        ObstacleRecord { position: Point2::new(x, y), id: 120, radius: 0.25, seen: true }
    }

    #[test]
    fn the_robot_closes_on_an_opponent_no_faster_than_it_can_brake() {
        let here = Point2::new(0.0, 0.0);
        let full = Vec2::new(2.5, 0.0);
        // Touching: only the contact speed is left towards it.
        let v = limit_charge(&params(), &robot(), here, full, &[opponent(0.5, 0.0)]);
        assert!((v.x - 0.5).abs() < 1e-9 && v.y.abs() < 1e-9, "{v:?}");
        // 0.5 m of gap: √(0.25 + 2·1.5·0.5) = 1.32 m/s.
        let v = limit_charge(&params(), &robot(), here, full, &[opponent(1.0, 0.0)]);
        assert!((v.x - (0.25f64 + 1.5).sqrt()).abs() < 1e-9, "{v:?}");
        // Beyond the watch distance, or moving past it, nothing changes.
        assert_eq!(limit_charge(&params(), &robot(), here, full, &[opponent(2.5, 0.0)]), full);
        let across = Vec2::new(0.0, 2.5);
        assert_eq!(limit_charge(&params(), &robot(), here, across, &[opponent(0.6, 0.0)]), across);
    }

    #[test]
    fn only_the_closing_part_is_cut_and_team_mates_are_not_watched() {
        let here = Point2::new(0.0, 0.0);
        let diagonal = Vec2::new(2.0, 2.0);
        let v = limit_charge(&params(), &robot(), here, diagonal, &[opponent(0.5, 0.0)]);
        assert!((v.x - 0.5).abs() < 1e-9 && (v.y - 2.0).abs() < 1e-9, "{v:?}");
        let mate = ObstacleRecord { id: 3, ..opponent(0.5, 0.0) };
        assert_eq!(limit_charge(&params(), &robot(), here, diagonal, &[mate]), diagonal);
    }
}
