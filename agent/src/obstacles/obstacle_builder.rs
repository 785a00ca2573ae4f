//! Building obstacles from the vision's border points (thesis §4.5.2,
//! Algorithm 3).
//!
//! The points come angularly ordered, one per radial scanline that met a
//! black blob, in the robot frame. Starting from the first, each point joins
//! the obstacle under construction when it lies within a neighbourhood of the
//! previous one, and becomes its left limit; otherwise the obstacle is closed
//! and a new one starts. The neighbourhood adapts to the obstacle being
//! built: it is a multiple of the mean distance between its consecutive
//! points, so far obstacles (sparse points) and near ones (dense points) are
//! judged alike. A fresh obstacle uses the default neighbourhood. After the
//! scan, the first and last obstacles are merged when they are closer than the
//! default neighbourhood: one obstacle split by the scan's start.
//!
//! Field context: a point farther outside the field than a margin (through the
//! believed pose) is not an obstacle, and it is in no obstacle's
//! neighbourhood, so it ends the obstacle being built.
//!
//! Adapted from the pseudo-code: the neighbourhood is a multiple of the mean
//! spacing (the mean alone would reject half the points of a noisy obstacle),
//! and it starts again at the default with each new obstacle, as the text
//! describes.

use crate::frames::{Point2, Pose2, Robot};
use crate::league::LeagueProfile;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleBuilderParams {
    /// Neighbourhood of an obstacle with one point so far, and of the
    /// wrap-around merge (the thesis' defaultMaxSeparationOffset), m.
    pub default_separation: f64,
    /// The neighbourhood of a growing obstacle is this times the mean distance
    /// between its consecutive points.
    pub neighbourhood_factor: f64,
    /// ... but never less than this, m: the points of a robot right beside
    /// this one are dense in the middle and sparse at its grazing edges.
    pub min_separation: f64,
    /// Points farther outside the field than this are ignored, m.
    pub field_margin: f64,
}

/// One obstacle as vision sees it: its border points in scan order, from
/// its right limit (the first) to its left limit (the last).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VisualObstacle {
    pub points: Vec<Point2<Robot>>,
}

impl VisualObstacle {
    pub fn right_limit(&self) -> Point2<Robot> {
        self.points.first().copied().unwrap_or_default()
    }
    pub fn left_limit(&self) -> Point2<Robot> {
        self.points.last().copied().unwrap_or_default()
    }
}

pub struct ObstacleBuilderInput<'a> {
    pub pose: Pose2,
    /// Border points in scanline order (increasing angle from the robot's front).
    pub points: &'a [Point2<Robot>],
    pub profile: &'a LeagueProfile,
}

/// The obstacle under construction and its running spacing.
struct Growing {
    points: Vec<Point2<Robot>>,
    spacing_sum: f64,
}

impl Growing {
    fn neighbourhood(&self, params: &ObstacleBuilderParams) -> f64 {
        let gaps = self.points.len().saturating_sub(1);
        if gaps == 0 {
            params.default_separation
        } else {
            (params.neighbourhood_factor * self.spacing_sum / gaps as f64).max(params.min_separation)
        }
    }
}

/// Algorithm 3 with the field context; obstacles in scan order.
pub fn build_obstacles(input: ObstacleBuilderInput<'_>, params: &ObstacleBuilderParams) -> Vec<VisualObstacle> {
    let mut obstacles = Vec::new();
    let mut current: Option<Growing> = None;
    let close = |current: &mut Option<Growing>, obstacles: &mut Vec<VisualObstacle>| {
        if let Some(g) = current.take() {
            obstacles.push(VisualObstacle { points: g.points });
        }
    };
    for &p in input.points {
        if !input.profile.inside_field(input.pose.to_field(p), params.field_margin) {
            close(&mut current, &mut obstacles);
            continue;
        }
        match current.as_mut() {
            Some(g) => {
                let previous = g.points[g.points.len() - 1];
                let d = previous.distance(p);
                if d < g.neighbourhood(params) {
                    g.points.push(p);
                    g.spacing_sum += d;
                } else {
                    close(&mut current, &mut obstacles);
                    current = Some(Growing { points: vec![p], spacing_sum: 0.0 });
                }
            }
            None => current = Some(Growing { points: vec![p], spacing_sum: 0.0 }),
        }
    }
    close(&mut current, &mut obstacles);
    // The scan is circular: the last obstacle may continue into the first.
    if obstacles.len() > 1 {
        let last = obstacles.len() - 1;
        if obstacles[0].right_limit().distance(obstacles[last].left_limit()) < params.default_separation {
            let tail = obstacles.pop().unwrap_or_default();
            obstacles[0].points.splice(0..0, tail.points);
        }
    }
    obstacles
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::frames::Vec2;
    use crate::league::tests::msl;

    pub(crate) fn params() -> ObstacleBuilderParams {
        ObstacleBuilderParams {
            default_separation: 0.5,
            neighbourhood_factor: 1.6,
            min_separation: 0.15,
            field_margin: 0.5,
        }
    }

    /// The 5° scanline directions that enter a robot of radius `r` at `centre`,
    /// with the entry points, in scan order (as the simulator's camera sees it).
    pub(crate) fn border_points(centre: Point2<Robot>, r: f64, step: f64) -> Vec<(usize, Point2<Robot>)> {
        let n = (std::f64::consts::TAU / step).round() as usize;
        (0..n)
            .filter_map(|k| {
                let dir = Vec2::<Robot>::from_angle(k as f64 * step);
                let along = centre.coords().dot(dir);
                let off2 = centre.coords().norm_squared() - along * along;
                (along > 0.0 && off2 <= r * r).then(|| (k, Point2::origin() + dir * (along - (r * r - off2).sqrt())))
            })
            .collect()
    }

    /// The points of several robots, ordered by scanline, nearest per scanline.
    pub(crate) fn scan(centres: &[Point2<Robot>], r: f64) -> Vec<Point2<Robot>> {
        let step = 5f64.to_radians();
        let mut hits: Vec<(usize, Point2<Robot>)> = centres.iter().flat_map(|c| border_points(*c, r, step)).collect();
        hits.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.coords().norm().total_cmp(&b.1.coords().norm())));
        hits.dedup_by_key(|h| h.0);
        hits.into_iter().map(|h| h.1).collect()
    }

    fn build(points: &[Point2<Robot>], pose: Pose2) -> Vec<VisualObstacle> {
        let profile = msl();
        build_obstacles(ObstacleBuilderInput { pose, points, profile: &profile }, &params())
    }

    #[test]
    fn separate_robots_make_separate_obstacles() {
        let points = scan(&[Point2::new(2.0, 0.5), Point2::new(-1.0, 3.0), Point2::new(-2.0, -2.0)], 0.26);
        let obs = build(&points, Pose2::default());
        assert_eq!(obs.len(), 3, "{obs:?}");
        assert_eq!(obs.iter().map(|o| o.points.len()).sum::<usize>(), points.len());
    }

    #[test]
    fn an_obstacle_across_the_scan_start_is_merged() {
        // Straight ahead: its points are the first and the last of the scan.
        let points = scan(&[Point2::new(1.5, 0.0), Point2::new(0.0, 2.5)], 0.26);
        assert!(points[0].y >= 0.0 && points[points.len() - 1].y < 0.0, "the robot must straddle the scan start");
        let obs = build(&points, Pose2::default());
        assert_eq!(obs.len(), 2, "{obs:?}");
        let ahead = &obs[0];
        assert!(ahead.right_limit().y < 0.0 && ahead.left_limit().y > 0.0, "{ahead:?}");
    }

    #[test]
    fn the_neighbourhood_adapts_to_the_obstacle_being_built() {
        // Dense points 0.1 apart, then a gap of 0.3: under the default (0.5)
        // but far beyond the obstacle's own spacing.
        let mut points: Vec<Point2<Robot>> = (0..4).map(|k| Point2::new(2.0, -0.15 + 0.1 * k as f64)).collect();
        points.extend((0..3).map(|k| Point2::new(2.0, 0.45 + 0.1 * k as f64)));
        let obs = build(&points, Pose2::default());
        assert_eq!(obs.len(), 2, "{obs:?}");
        assert_eq!(obs[0].points.len(), 4);
        // Sparse points 0.4 apart (a far obstacle) stay one.
        let sparse: Vec<Point2<Robot>> = (0..3).map(|k| Point2::new(4.5, -0.4 + 0.4 * k as f64)).collect();
        assert_eq!(build(&sparse, Pose2::default()).len(), 1);
    }

    #[test]
    fn points_outside_the_field_are_dropped_and_split_obstacles() {
        let points: Vec<Point2<Robot>> = (0..5).map(|k| Point2::new(2.0, -0.2 + 0.1 * k as f64)).collect();
        // At x = 8 facing the goal line, x = 10 is 1 m beyond the line.
        let near_line = Pose2::new(8.0, 0.0, 0.0);
        assert!(build(&points, near_line).is_empty());
        let inside = Pose2::new(6.0, 0.0, 0.0);
        assert_eq!(build(&points, inside).len(), 1);
        // A robot near the side line, its middle point outside the field.
        let pose = Pose2::new(0.0, 5.0, std::f64::consts::FRAC_PI_2);
        let mut pts: Vec<Point2<Robot>> = (0..11).map(|k| Point2::new(0.4, 0.5 - 0.1 * k as f64)).collect();
        pts[5] = Point2::new(2.0, 0.0);
        assert_eq!(build(&pts, pose).len(), 2);
    }
}
