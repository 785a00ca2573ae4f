//! Stage 6, obstacles (thesis §4.5, Algorithm 3 in its simple form): border
//! points of consecutive scanlines are clustered into obstacles, each placed
//! one robot radius behind its visible border, and identified as a team mate
//! when a team mate's shared position is close. Splitting large clusters and
//! tracking come with the world-model work.

use crate::frames::{Point2, Pose2, Robot};
use crate::params::ObstacleParams;
use crate::worldstate::{FIRST_NON_TEAMMATE_ID, ObstacleRecord, RobotId};

pub struct ObstacleInput<'a> {
    pub pose: Pose2,
    /// Border points in scanline order (increasing angle).
    pub points: &'a [Point2<Robot>],
    /// Team mates' shared positions (field frame).
    pub team_mates: &'a [(RobotId, Point2<crate::frames::Field>)],
    pub robot_radius: f64,
}

pub fn build_obstacles(input: ObstacleInput<'_>, params: &ObstacleParams) -> Vec<ObstacleRecord> {
    let mut clusters: Vec<Vec<Point2<Robot>>> = Vec::new();
    for &p in input.points {
        match clusters.last_mut() {
            Some(c) if c.last().is_some_and(|q| q.distance(p) <= params.cluster_gap) => c.push(p),
            _ => clusters.push(vec![p]),
        }
    }
    // The scan is circular: the last cluster may continue into the first.
    if clusters.len() > 1 {
        let joins = {
            let first = clusters[0][0];
            let last = *clusters.last().and_then(|c| c.last()).unwrap_or(&first);
            first.distance(last) <= params.cluster_gap
        };
        if joins {
            let tail = clusters.pop().unwrap_or_default();
            clusters[0].splice(0..0, tail);
        }
    }
    let mut next_other = FIRST_NON_TEAMMATE_ID;
    let mut out = Vec::new();
    for c in clusters.into_iter().filter(|c| c.len() >= params.min_points) {
        let n = c.len() as f64;
        let mean = Point2::<Robot>::new(c.iter().map(|p| p.x).sum::<f64>() / n, c.iter().map(|p| p.y).sum::<f64>() / n);
        let centre = mean + mean.coords().normalized() * input.robot_radius;
        let field = input.pose.to_field(centre);
        let mate = input
            .team_mates
            .iter()
            .map(|(id, p)| (*id, p.distance(field)))
            .filter(|(_, d)| *d <= params.teammate_match_distance)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let id = match mate {
            Some((id, _)) => id,
            None => {
                let id = next_other;
                next_other = next_other.saturating_add(1);
                id
            }
        };
        out.push(ObstacleRecord { position: field, id });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::Field;

    fn params() -> ObstacleParams {
        ObstacleParams { cluster_gap: 0.3, min_points: 2, teammate_match_distance: 0.7 }
    }

    /// Border points of a round robot at `c` as seen from the origin.
    fn arc_points(c: Point2<Robot>, r: f64) -> Vec<Point2<Robot>> {
        let d = c.coords().norm();
        let a = c.coords().angle();
        (-2..=2)
            .map(|k| {
                let t = a + k as f64 * 0.03;
                Point2::origin() + crate::frames::Vec2::from_angle(t) * (d - r)
            })
            .collect()
    }

    #[test]
    fn two_robots_make_two_obstacles_one_a_team_mate() {
        let mut points = arc_points(Point2::new(2.0, 0.0), 0.25);
        points.extend(arc_points(Point2::new(0.0, 3.0), 0.25));
        let mates = [(4u8, Point2::<Field>::new(2.05, 0.0))];
        let obs = build_obstacles(
            ObstacleInput { pose: Pose2::default(), points: &points, team_mates: &mates, robot_radius: 0.25 },
            &params(),
        );
        assert_eq!(obs.len(), 2);
        assert_eq!(obs[0].id, 4);
        assert!(obs[0].position.distance(Point2::new(2.0, 0.0)) < 0.05);
        assert!(obs[1].id >= FIRST_NON_TEAMMATE_ID);
    }

    #[test]
    fn lonely_points_are_noise() {
        let points = [Point2::new(1.0, 0.0), Point2::new(0.0, 2.0)];
        let obs = build_obstacles(
            ObstacleInput { pose: Pose2::default(), points: &points, team_mates: &[], robot_radius: 0.25 },
            &params(),
        );
        assert!(obs.is_empty());
    }
}
