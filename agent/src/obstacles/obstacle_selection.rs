//! Size selection and splitting of the built obstacles (thesis §4.5.2):
//! obstacles narrower than 10 cm are ignored (MSL robots are big; nothing that
//! small plays), and an obstacle wider than the league's largest robot is
//! robots clashing together, lined up in one black blob: its size tells how
//! many robots it holds, and it is divided into that many equal angular
//! sectors, each a robot candidate with its own limits and centre. The
//! largest robot is the league's robot diameter; the count compares angles
//! (the blob's extent against what one robot covers at its distance), so that
//! a far robot met by two sparse scanlines is not taken for two.
//!
//! The visible width is the chord between the limit points plus one scanline
//! spacing at the obstacle's distance, since each border point stands for
//! the sector of its scanline (a robot met by a single scanline is not zero
//! wide). The centre is where a robot of the league's radius would stand
//! behind the seen border: along the middle of the angular extent, at the
//! mean of the distances each border point implies on that circle.

use crate::frames::{Point2, Robot, Vec2};
use crate::obstacles::obstacle_builder::VisualObstacle;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSelectionParams {
    /// Narrower obstacles are ignored, m (10 cm in the thesis).
    pub min_width: f64,
    /// Angle between neighbouring radial scanlines of the vision, rad.
    pub scanline_spacing: f64,
    /// An obstacle holds one robot more once its extent passes a whole
    /// number of robots by this fraction of one.
    pub split_tolerance: f64,
}

/// A robot-sized obstacle as seen this cycle, in the robot frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObstacleCandidate {
    pub centre: Point2<Robot>,
    /// Visible width, m.
    pub width: f64,
    pub right: Point2<Robot>,
    pub left: Point2<Robot>,
}

/// Angles of `points` unwrapped to increase continuously from the first.
fn unwrapped_angles(points: &[Point2<Robot>]) -> Vec<f64> {
    let mut out = Vec::with_capacity(points.len());
    let mut previous: Option<f64> = None;
    for p in points {
        let a = p.coords().angle();
        let a = match previous {
            Some(q) => q + crate::frames::wrap_angle(a - q),
            None => a,
        };
        out.push(a);
        previous = Some(a);
    }
    out
}

fn visible_width(points: &[Point2<Robot>], spacing: f64) -> f64 {
    let (Some(first), Some(last)) = (points.first(), points.last()) else { return 0.0 };
    let mean_distance = points.iter().map(|p| p.coords().norm()).sum::<f64>() / points.len() as f64;
    first.distance(*last) + mean_distance * spacing
}

/// The candidate of one robot whose border points (with unwrapped angles) these are.
fn candidate(points: &[Point2<Robot>], angles: &[f64], robot_radius: f64, spacing: f64) -> ObstacleCandidate {
    let middle = (angles[0] + angles[angles.len() - 1]) / 2.0;
    let r2 = robot_radius * robot_radius;
    let depth = points
        .iter()
        .zip(angles)
        .map(|(p, a)| {
            // The point lies on the robot's circle: solve for its centre's distance.
            let (t, off) = (p.coords().norm(), a - middle);
            let across = t * off.sin();
            t * off.cos() + (r2 - across * across).max(0.0).sqrt()
        })
        .sum::<f64>()
        / points.len() as f64;
    ObstacleCandidate {
        centre: Point2::origin() + Vec2::from_angle(middle) * depth,
        width: visible_width(points, spacing),
        right: points[0],
        left: points[points.len() - 1],
    }
}

/// How many robots an obstacle holds: its angular extent between the limit
/// points over the angle one robot covers at the obstacle's distance. The
/// limits lie inside the true edges, so one robot never measures more than
/// one robot's angle, while several measure more (less up to a scanline at
/// each edge); the count is rounded up past a tolerance.
fn robots_in(points: &[Point2<Robot>], angles: &[f64], robot_radius: f64, tolerance: f64) -> usize {
    let extent = angles[angles.len() - 1] - angles[0];
    // The nearest point is the nearest face: a robot's centre lies a radius behind it.
    let nearest = points.iter().map(|p| p.coords().norm()).fold(f64::INFINITY, f64::min);
    let one_robot = 2.0 * (robot_radius / (nearest + robot_radius)).min(1.0).asin();
    ((extent / one_robot - tolerance).ceil().max(1.0) as usize).min(points.len())
}

/// Drops the small obstacles and divides the large ones into robots.
pub fn select_obstacles(
    obstacles: &[VisualObstacle],
    robot_radius: f64,
    params: &ObstacleSelectionParams,
) -> Vec<ObstacleCandidate> {
    let mut out = Vec::new();
    for o in obstacles.iter().filter(|o| !o.points.is_empty()) {
        let width = visible_width(&o.points, params.scanline_spacing);
        if width < params.min_width {
            continue;
        }
        let angles = unwrapped_angles(&o.points);
        let robots = robots_in(&o.points, &angles, robot_radius, params.split_tolerance);
        if robots == 1 {
            out.push(candidate(&o.points, &angles, robot_radius, params.scanline_spacing));
            continue;
        }
        // Equal angular sectors over the extent, each scanline's sector included.
        let start = angles[0] - params.scanline_spacing / 2.0;
        let sector = (angles[angles.len() - 1] - angles[0] + params.scanline_spacing) / robots as f64;
        let mut from = 0;
        for k in 1..=robots {
            let end = if k == robots {
                o.points.len()
            } else {
                from + angles[from..].partition_point(|a| *a < start + sector * k as f64)
            };
            if end > from {
                out.push(candidate(&o.points[from..end], &angles[from..end], robot_radius, params.scanline_spacing));
            }
            from = end;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obstacles::obstacle_builder::tests::scan;

    const RADIUS: f64 = 0.26;

    fn params() -> ObstacleSelectionParams {
        ObstacleSelectionParams { min_width: 0.1, scanline_spacing: 5f64.to_radians(), split_tolerance: 0.15 }
    }

    fn one(points: Vec<Point2<Robot>>) -> Vec<ObstacleCandidate> {
        select_obstacles(&[VisualObstacle { points }], RADIUS, &params())
    }

    #[test]
    fn a_robot_is_one_candidate_centred_behind_its_border() {
        for centre in [Point2::new(1.2, 0.3), Point2::new(2.5, -1.0), Point2::new(-3.0, 2.0), Point2::new(0.2, 4.5)] {
            let c = one(scan(&[centre], RADIUS));
            assert_eq!(c.len(), 1, "{centre:?}: {c:?}");
            assert!(c[0].centre.distance(centre) < 0.12, "{centre:?}: {:?}", c[0]);
            assert!(c[0].width > 0.2 && c[0].width < 2.0 * RADIUS * 1.6, "{centre:?}: {:?}", c[0]);
        }
    }

    #[test]
    fn small_obstacles_are_ignored() {
        // One point at 1 m: 8.7 cm of view, no robot is that small so near.
        assert!(one(vec![Point2::new(1.0, 0.0)]).is_empty());
        // Two points 1 cm apart near the robot: a pole, a leg.
        assert!(one(vec![Point2::new(0.8, 0.0), Point2::new(0.8, 0.01)]).is_empty());
        // One point far away is a robot met by a single scanline.
        assert_eq!(one(vec![Point2::new(4.5, 0.0)]).len(), 1);
    }

    #[test]
    fn a_blob_of_robots_side_by_side_is_split_into_each_of_them() {
        for (n, distance) in [(2usize, 2.0), (3, 2.0), (2, 3.5), (3, 1.5)] {
            // Touching robots on an arc around the observer.
            let step = 2.0 * (RADIUS / distance).asin();
            let centres: Vec<Point2<Robot>> =
                (0..n).map(|k| Point2::origin() + Vec2::from_angle(0.4 + k as f64 * step * 1.01) * distance).collect();
            let c = one(scan(&centres, RADIUS));
            assert_eq!(c.len(), n, "{n} robots at {distance} m: {c:?}");
            for (got, want) in c.iter().zip(&centres) {
                assert!(got.centre.distance(*want) < 0.2, "{n} robots at {distance} m: {got:?} vs {want:?}");
            }
        }
    }
}
