//! Stage 3, localization: odometry prediction followed by a robust fit of
//! the seen line points to the known field markings (after thesis §4.4 and
//! the tribots idea of §2.2.1.4: pose estimation as error minimisation over
//! line points). This is the foundation's simple version: Gauss–Newton with
//! Huber weights from the predicted pose, the heading sensor blended in, and
//! a coarse grid search for the first pose. The world-model work replaces it
//! with the distance look-up table, RPROP and lost detection.

use crate::frames::{Field, Point2, Pose2, Robot, Twist2, Vec2, wrap_angle};
use crate::league::{LeagueProfile, LineFeature};
use crate::params::LocalizationParams;

pub struct LocalizationInput<'a> {
    pub odometry: Twist2,
    /// Heading sensor, field frame.
    pub heading: f64,
    pub line_points: &'a [Point2<Robot>],
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PoseEstimate {
    pub pose: Pose2,
    /// Fraction of line points that fit a marking well: 0 (lost) .. 1.
    pub quality: f64,
    pub inliers: usize,
}

pub struct Localization {
    params: LocalizationParams,
    features: Vec<LineFeature>,
    field_half: (f64, f64),
    estimate: Option<PoseEstimate>,
    /// Consecutive cycles with a poor fit.
    poor_cycles: usize,
}

impl Localization {
    pub fn new(params: LocalizationParams, profile: &LeagueProfile) -> Self {
        Self {
            params,
            features: profile.line_features(),
            field_half: (profile.half_length(), profile.half_width()),
            estimate: None,
            poor_cycles: 0,
        }
    }

    pub fn estimate(&self) -> Option<PoseEstimate> {
        self.estimate
    }

    pub fn cycle(&mut self, input: LocalizationInput<'_>) -> PoseEstimate {
        let points = subsample(input.line_points, self.params.max_points);
        let predicted = match self.estimate {
            Some(e) => e.pose.moved_by(input.odometry),
            None if points.len() >= self.params.min_points => self.grid_search(&points, input.heading),
            None => Pose2::new(0.0, 0.0, input.heading),
        };
        let mut pose = predicted;
        let mut fit = Fit::default();
        if points.len() >= self.params.min_points {
            for _ in 0..self.params.iterations {
                fit = self.fit_step(&points, pose);
                pose = fit.pose;
            }
        }
        let blend = self.params.heading_weight;
        pose.heading = wrap_angle(pose.heading + blend * wrap_angle(input.heading - pose.heading));
        let quality = if points.is_empty() { 0.0 } else { fit.close as f64 / points.len() as f64 };
        let estimate = PoseEstimate { pose, quality, inliers: fit.inliers };
        let enough_points = points.len() >= self.params.min_points;
        self.poor_cycles =
            if enough_points && quality < self.params.relocalize_below_quality { self.poor_cycles + 1 } else { 0 };
        // A fit that stays poor has lost the pose: search the whole field again.
        self.estimate = if self.poor_cycles >= self.params.relocalize_after_cycles { None } else { Some(estimate) };
        estimate
    }

    /// Nearest point on any marking, with a cheap lower bound to skip arcs.
    fn nearest_on_lines(&self, p: Point2<Field>) -> Point2<Field> {
        let mut best = Point2::new(f64::INFINITY, f64::INFINITY);
        let mut best_d = f64::INFINITY;
        for f in &self.features {
            if let LineFeature::Arc { centre, radius, .. } = *f
                && (p.distance(centre) - radius).abs() >= best_d
            {
                continue;
            }
            let c = f.closest_point(p);
            let d = c.distance(p);
            if d < best_d {
                best_d = d;
                best = c;
            }
        }
        best
    }

    /// One weighted Gauss–Newton step of point-to-line matching.
    fn fit_step(&self, points: &[Point2<Robot>], pose: Pose2) -> Fit {
        let mut h = [[0.0f64; 3]; 3];
        let mut g = [0.0f64; 3];
        let mut inliers = 0;
        let mut close = 0;
        for &p in points {
            let q = pose.to_field(p);
            let c = self.nearest_on_lines(q);
            let r = c - q;
            let d = r.norm();
            if d > self.params.outlier_distance {
                continue;
            }
            inliers += 1;
            if d <= self.params.good_fit_distance {
                close += 1;
            }
            let w = if d <= self.params.huber { 1.0 } else { self.params.huber / d };
            let arm = (q - pose.position).perp();
            let jx = [1.0, 0.0, arm.x];
            let jy = [0.0, 1.0, arm.y];
            for a in 0..3 {
                g[a] += w * (jx[a] * r.x + jy[a] * r.y);
                for b in 0..3 {
                    h[a][b] += w * (jx[a] * jx[b] + jy[a] * jy[b]);
                }
            }
        }
        let mut pose_out = pose;
        if inliers >= 3 {
            // A little damping keeps the step sane along a single line.
            for (a, row) in h.iter_mut().enumerate() {
                row[a] += 1e-3 * (inliers as f64);
            }
            if let Some([dx, dy, dt]) = solve3(h, g) {
                pose_out =
                    Pose2 { position: pose.position + Vec2::new(dx, dy), heading: wrap_angle(pose.heading + dt) };
            }
        }
        Fit { pose: pose_out, inliers, close }
    }

    /// Mean robust error of a pose: 1 − c²/(c² + d²) per point.
    fn error(&self, points: &[Point2<Robot>], pose: Pose2) -> f64 {
        let c2 = self.params.huber * self.params.huber * 4.0;
        let sum: f64 = points
            .iter()
            .map(|&p| {
                let q = pose.to_field(p);
                let d2 = (self.nearest_on_lines(q) - q).norm_squared();
                1.0 - c2 / (c2 + d2)
            })
            .sum();
        sum / points.len().max(1) as f64
    }

    /// Best pose of a coarse grid over the field at the sensor's heading:
    /// the grid is scored on a few points, and its best candidates are
    /// refined by the fit and judged on all of them.
    fn grid_search(&self, points: &[Point2<Robot>], heading: f64) -> Pose2 {
        let step = self.params.init_grid_step;
        let (hl, hw) = self.field_half;
        let sparse = subsample(points, GRID_SCORE_POINTS);
        let mut scored = Vec::new();
        let mut x = -hl;
        while x <= hl {
            let mut y = -hw;
            while y <= hw {
                let pose = Pose2::new(x, y, heading);
                scored.push((self.error(&sparse, pose), pose));
                y += step;
            }
            x += step;
        }
        scored.sort_by(|a, b| a.0.total_cmp(&b.0));
        scored
            .iter()
            .take(GRID_REFINED_CANDIDATES)
            .map(|&(_, start)| {
                let mut pose = start;
                for _ in 0..self.params.iterations * 2 {
                    pose = self.fit_step(points, pose).pose;
                }
                (self.error(points, pose), pose)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map_or(Pose2::new(0.0, 0.0, heading), |(_, pose)| pose)
    }
}

/// Line points that score each grid pose, and grid poses refined further.
const GRID_SCORE_POINTS: usize = 24;
const GRID_REFINED_CANDIDATES: usize = 8;

#[derive(Default)]
struct Fit {
    pose: Pose2,
    inliers: usize,
    /// Points within the good-fit distance of a line.
    close: usize,
}

/// Every k-th point so that at most `max` remain, spread over the whole scan.
fn subsample(points: &[Point2<Robot>], max: usize) -> Vec<Point2<Robot>> {
    if points.len() <= max || max == 0 {
        return points.to_vec();
    }
    (0..max).map(|k| points[k * points.len() / max]).collect()
}

/// Solves the 3×3 system `h·x = g` by Cramer's rule.
fn solve3(h: [[f64; 3]; 3], g: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(h);
    if d.abs() < 1e-12 {
        return None;
    }
    let mut out = [0.0; 3];
    for (k, slot) in out.iter_mut().enumerate() {
        let mut m = h;
        for row in 0..3 {
            m[row][k] = g[row];
        }
        *slot = det(m) / d;
    }
    out.iter().all(|v| v.is_finite()).then_some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::league::tests::msl;
    use crate::params::tests::agent_params;

    /// Exact line points seen from `pose`: every marking crossing 72 rays.
    fn seen_from(profile: &LeagueProfile, pose: Pose2) -> Vec<Point2<Robot>> {
        let features = profile.line_features();
        let mut out = vec![];
        let mut hits = vec![];
        for k in 0..72 {
            let a = k as f64 * std::f64::consts::TAU / 72.0;
            let dir = Vec2::<Field>::from_angle(pose.heading + a);
            hits.clear();
            for f in &features {
                crate::sim::geometry::ray_feature_hits(pose.position, dir, f, &mut hits);
            }
            for &t in hits.iter().filter(|t| **t > 0.3 && **t < 6.0) {
                out.push(Point2::new(t * a.cos(), t * a.sin()));
            }
        }
        out
    }

    #[test]
    fn fit_pulls_a_wrong_prediction_onto_the_truth() {
        let profile = msl();
        let truth = Pose2::new(-3.0, 1.5, 0.4);
        let points = seen_from(&profile, truth);
        let mut loc = Localization::new(agent_params().localization, &profile);
        loc.estimate = Some(PoseEstimate { pose: Pose2::new(-2.8, 1.35, 0.45), quality: 1.0, inliers: 0 });
        let mut e = PoseEstimate::default();
        for _ in 0..5 {
            e = loc.cycle(LocalizationInput { odometry: Twist2::ZERO, heading: truth.heading, line_points: &points });
        }
        assert!(e.pose.position.distance(truth.position) < 0.03, "{:?}", e.pose);
        assert!(wrap_angle(e.pose.heading - truth.heading).abs() < 0.01);
        assert!(e.quality > 0.9);
    }

    #[test]
    fn first_pose_comes_from_the_grid_search() {
        let profile = msl();
        let truth = Pose2::new(4.2, -2.1, -1.0);
        let points = seen_from(&profile, truth);
        let mut loc = Localization::new(agent_params().localization, &profile);
        let e = loc.cycle(LocalizationInput { odometry: Twist2::ZERO, heading: truth.heading, line_points: &points });
        assert!(e.pose.position.distance(truth.position) < 0.1, "{:?}", e.pose);
    }

    #[test]
    fn a_persistently_poor_fit_starts_a_new_search() {
        let profile = msl();
        let truth = Pose2::new(-4.2, 1.2, 0.0);
        let points = seen_from(&profile, truth);
        let mut loc = Localization::new(agent_params().localization, &profile);
        // Tracking from a pose far off, where the seen lines do not fit.
        loc.estimate = Some(PoseEstimate { pose: Pose2::new(2.5, -3.0, 0.0), quality: 1.0, inliers: 0 });
        let mut e = PoseEstimate::default();
        for _ in 0..agent_params().localization.relocalize_after_cycles + 2 {
            e = loc.cycle(LocalizationInput { odometry: Twist2::ZERO, heading: truth.heading, line_points: &points });
        }
        assert!(e.pose.position.distance(truth.position) < 0.1, "{:?}", e.pose);
    }

    #[test]
    fn without_lines_odometry_carries_the_pose() {
        let profile = msl();
        let mut loc = Localization::new(agent_params().localization, &profile);
        loc.estimate = Some(PoseEstimate { pose: Pose2::new(0.0, 0.0, 0.0), quality: 1.0, inliers: 0 });
        let e = loc.cycle(LocalizationInput {
            odometry: Twist2 { vx: 0.5, vy: 0.0, omega: 0.0 },
            heading: 0.0,
            line_points: &[],
        });
        assert!((e.pose.position.x - 0.5).abs() < 1e-9);
        assert_eq!(e.quality, 0.0);
    }
}
