//! Team-mate identification of the seen obstacles (thesis §4.5.2, Fig. 4.38).
//!
//! Only obstacles nearer than a limit (6 m in the thesis) are candidates,
//! vision being imprecise farther away. Around each team mate's shared
//! position lies a circle of the robot radius (22 cm in the thesis) plus a
//! margin of the visual noise σ(d) of eq. 4.3 at the team mate's distance;
//! around each obstacle's centre a circle over its visible area (the caller
//! gives half the distance between its limit points). An
//! obstacle is the team mate when the two circles intercept, or when the
//! obstacle's centre lies inside the team mate's circle (a small obstacle
//! circle can lie wholly inside, without interception points).
//!
//! Each team mate is one robot, so the matches are assigned one to one,
//! nearest centres first.

use crate::frames::{Field, Point2};
use crate::msl::vision_noise::NoiseModel;
use crate::worldstate::RobotId;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeammateIdentificationParams {
    /// Obstacles farther than this are not identified, m (6 m in the thesis).
    pub max_distance: f64,
    /// Radius of a team mate's acceptance circle before the noise margin, m.
    pub teammate_radius: f64,
}

/// A seen obstacle as a circle on the field.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleCircle {
    pub centre: Point2<Field>,
    pub radius: f64,
}

/// Whether the obstacle matches a team mate's acceptance circle.
pub fn matches(obstacle: ObstacleCircle, mate: ObstacleCircle) -> bool {
    let d = obstacle.centre.distance(mate.centre);
    let intercept = d <= obstacle.radius + mate.radius && d >= (obstacle.radius - mate.radius).abs();
    let centre_inside = d <= mate.radius;
    intercept || centre_inside
}

/// The team mate each obstacle is, if any. `me` is the observer's position;
/// `mates` their shared positions, brought to now.
pub fn identify_teammates(
    obstacles: &[ObstacleCircle],
    me: Point2<Field>,
    mates: &[(RobotId, Point2<Field>)],
    noise: &NoiseModel,
    params: &TeammateIdentificationParams,
) -> Vec<Option<RobotId>> {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (i, o) in obstacles.iter().enumerate() {
        if o.centre.distance(me) > params.max_distance {
            continue;
        }
        for (j, (_, p)) in mates.iter().enumerate() {
            let mate = ObstacleCircle { centre: *p, radius: params.teammate_radius + noise.sigma(p.distance(me)) };
            if matches(*o, mate) {
                pairs.push((o.centre.distance(*p), i, j));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = vec![None; obstacles.len()];
    let mut taken = vec![false; mates.len()];
    for (_, i, j) in pairs {
        if out[i].is_none() && !taken[j] {
            out[i] = Some(mates[j].0);
            taken[j] = true;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const NOISE: NoiseModel = NoiseModel([0.0038, -0.0026, 0.0109]);

    fn params() -> TeammateIdentificationParams {
        TeammateIdentificationParams { max_distance: 6.0, teammate_radius: 0.22 }
    }

    fn circle(x: f64, y: f64, radius: f64) -> ObstacleCircle {
        ObstacleCircle { centre: Point2::new(x, y), radius }
    }

    #[test]
    fn interception_and_centre_inside_both_match() {
        let mate = circle(0.0, 0.0, 0.25);
        // Circles crossing: centres 0.4 apart, radii 0.25 + 0.2.
        assert!(matches(circle(0.4, 0.0, 0.2), mate));
        // A small obstacle wholly inside the team mate's circle: no interception points.
        assert!(matches(circle(0.05, 0.0, 0.05), mate));
        // Apart.
        assert!(!matches(circle(0.6, 0.0, 0.2), mate));
        // A big obstacle enclosing the circle, centre outside it: neither rule holds.
        assert!(!matches(circle(0.3, 0.0, 0.8), mate));
    }

    #[test]
    fn each_mate_is_matched_once_nearest_first_and_only_within_range() {
        let me = Point2::new(0.0, 0.0);
        let mates = [(2u8, Point2::new(2.0, 0.0)), (3u8, Point2::new(0.0, 6.5))];
        let obstacles = [
            circle(2.3, 0.1, 0.25), // also touches mate 2, but farther
            circle(2.05, 0.0, 0.25),
            circle(0.0, 6.45, 0.25), // beyond 6 m
            circle(-3.0, 0.0, 0.25),
        ];
        let ids = identify_teammates(&obstacles, me, &mates, &NOISE, &params());
        assert_eq!(ids, vec![None, Some(2), None, None]);
    }

    #[test]
    fn the_noise_margin_widens_the_circle_with_distance() {
        let me = Point2::new(0.0, 0.0);
        // Centre 0.26 m from the shared position, with a 1 cm obstacle circle:
        // only the σ(d) margin of a far team mate reaches it.
        let near = identify_teammates(&[circle(1.26, 0.0, 0.01)], me, &[(4, Point2::new(1.0, 0.0))], &NOISE, &params());
        let far = identify_teammates(&[circle(5.26, 0.0, 0.01)], me, &[(4, Point2::new(5.0, 0.0))], &NOISE, &params());
        assert_eq!((near[0], far[0]), (None, Some(4)));
    }
}
