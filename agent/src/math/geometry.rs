//! Ray casting against field markings and round robots, for the sensor models.

use crate::frames::{Field, Point2, Vec2};
use crate::league::LineFeature;

/// Distances `t` along the ray `origin + t·dir` (|dir| = 1) where it crosses
/// `feature`, appended to `hits`.
pub fn ray_feature_hits(origin: Point2<Field>, dir: Vec2<Field>, feature: &LineFeature, hits: &mut Vec<f64>) {
    match *feature {
        LineFeature::Segment { a, b } => {
            let ab = b - a;
            let denom = dir.cross(ab);
            if denom.abs() < 1e-12 {
                return; // parallel: a grazing ray sees no crossing
            }
            let ao = a - origin;
            let t = ao.cross(ab) / denom;
            let s = ao.cross(dir) / denom;
            if t > 0.0 && (0.0..=1.0).contains(&s) {
                hits.push(t);
            }
        }
        LineFeature::Arc { centre, radius, start, sweep } => {
            for t in ray_circle(origin, dir, centre, radius).into_iter().flatten() {
                if t <= 0.0 {
                    continue;
                }
                let p = origin + dir * t;
                let angle = (p - centre).angle();
                let rel = crate::frames::wrap_angle(angle - start).rem_euclid(std::f64::consts::TAU);
                if sweep >= std::f64::consts::TAU || rel <= sweep {
                    hits.push(t);
                }
            }
        }
    }
}

/// Both crossings of the ray with a circle, nearer first.
pub fn ray_circle(origin: Point2<Field>, dir: Vec2<Field>, centre: Point2<Field>, radius: f64) -> [Option<f64>; 2] {
    let oc = origin - centre;
    let b = oc.dot(dir);
    let c = oc.norm_squared() - radius * radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return [None, None];
    }
    let sq = disc.sqrt();
    [Some(-b - sq), Some(-b + sq)]
}

/// Nearest positive distance at which the ray enters a circle.
pub fn ray_enters_circle(origin: Point2<Field>, dir: Vec2<Field>, centre: Point2<Field>, radius: f64) -> Option<f64> {
    match ray_circle(origin, dir, centre, radius) {
        [Some(t0), _] if t0 > 0.0 => Some(t0),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_crosses_segment_once() {
        let seg = LineFeature::Segment { a: Point2::new(2.0, -1.0), b: Point2::new(2.0, 1.0) };
        let mut hits = vec![];
        ray_feature_hits(Point2::origin(), Vec2::new(1.0, 0.0), &seg, &mut hits);
        assert_eq!(hits.len(), 1);
        assert!((hits[0] - 2.0).abs() < 1e-12);
        hits.clear();
        ray_feature_hits(Point2::origin(), Vec2::new(-1.0, 0.0), &seg, &mut hits);
        assert!(hits.is_empty());
    }

    #[test]
    fn ray_from_centre_crosses_circle_once_ahead() {
        let circle =
            LineFeature::Arc { centre: Point2::origin(), radius: 2.0, start: 0.0, sweep: std::f64::consts::TAU };
        let mut hits = vec![];
        ray_feature_hits(Point2::origin(), Vec2::from_angle(1.0), &circle, &mut hits);
        assert_eq!(hits.len(), 1);
        assert!((hits[0] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn quarter_arc_only_hit_within_sweep() {
        let arc =
            LineFeature::Arc { centre: Point2::origin(), radius: 1.0, start: 0.0, sweep: std::f64::consts::FRAC_PI_2 };
        let mut hits = vec![];
        ray_feature_hits(Point2::origin(), Vec2::from_angle(2.0), &arc, &mut hits);
        assert!(hits.is_empty());
        ray_feature_hits(Point2::origin(), Vec2::from_angle(0.5), &arc, &mut hits);
        assert_eq!(hits.len(), 1);
    }
}
