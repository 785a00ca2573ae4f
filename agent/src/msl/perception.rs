//! Stage 2, perception (thesis §4.1): vision's detections as metric points
//! relative to the robot. The MSL omni camera's distance map already gives
//! metres; this stage keeps only what is trustworthy: finite points within
//! the useful range, outside the robot's own body.

use crate::frames::{Point2, Robot};
use crate::messages::SensorFrame;
use crate::params::PerceptionParams;

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Percepts {
    pub line_points: Vec<Point2<Robot>>,
    pub obstacle_points: Vec<Point2<Robot>>,
    /// Nearest first.
    pub ball_candidates: Vec<Point2<Robot>>,
}

pub fn perceive(frame: &SensorFrame, params: &PerceptionParams) -> Percepts {
    let usable = |p: &&Point2<Robot>| {
        let d = p.coords().norm();
        p.is_finite() && d >= params.min_range && d <= params.max_range
    };
    let line_points = frame.line_points.iter().filter(usable).copied().collect();
    let obstacle_points = frame.obstacle_points.iter().filter(usable).copied().collect();
    // The ball may sit in the grabber, inside min_range, and may be far.
    let mut ball_candidates: Vec<Point2<Robot>> =
        frame.ball_candidates.iter().filter(|p| p.is_finite()).copied().collect();
    ball_candidates.sort_by(|a, b| a.coords().norm().total_cmp(&b.coords().norm()));
    Percepts { line_points, obstacle_points, ball_candidates }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drops_own_body_far_and_non_finite_points() {
        let params = PerceptionParams { max_range: 5.0, min_range: 0.3 };
        let frame = SensorFrame {
            line_points: vec![
                Point2::new(0.1, 0.0),
                Point2::new(2.0, 0.0),
                Point2::new(9.0, 0.0),
                Point2::new(f64::NAN, 1.0),
            ],
            ball_candidates: vec![Point2::new(4.0, 0.0), Point2::new(1.0, 0.0)],
            ..Default::default()
        };
        let p = perceive(&frame, &params);
        assert_eq!(p.line_points, vec![Point2::new(2.0, 0.0)]);
        assert_eq!(p.ball_candidates[0], Point2::new(1.0, 0.0));
    }
}
