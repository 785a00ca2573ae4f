//! A simulated laser range finder for the lob analyzer's set-up (thesis
//! §6.1.4, Fig. 6.5): it stands in line with the kicking robot, its scan
//! plane the vertical plane of the kick, and sweeps its beams at a fixed
//! rate. Each beam returns the range to the nearest of the static scene's
//! segments (floor, the robot's body, walls) or of the flying ball (a circle
//! of the ball's radius), with Gaussian range noise; a beam that hits nothing
//! within range returns nothing. A sweep is taken as instantaneous: the ball
//! crosses its few beams in well under a millisecond.
//!
//! Scene coordinates: the kick plane, x along the kick from the kicking
//! robot's centre, y up from the ground.

use serde::{Deserialize, Serialize};
use touchline_agent::kick::lob_analyzer::{LaserRecording, LaserScan};
use touchline_agent::math::rng::SimRng;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LaserScannerParams {
    /// The laser's centre in the kick plane, m.
    pub position: [f64; 2],
    /// Beams from `angle_min` to `angle_max`, `angle_step` apart, rad.
    pub angle_min: f64,
    pub angle_max: f64,
    pub angle_step: f64,
    /// Returns nearer than `min_range` or beyond `max_range` are dropped, m.
    pub min_range: f64,
    pub max_range: f64,
    pub range_noise_std: f64,
    /// Time between sweeps, s.
    pub scan_period: f64,
}

impl LaserScannerParams {
    pub fn beams(&self) -> usize {
        if !(self.angle_step > 0.0 && self.angle_max >= self.angle_min) {
            return 0;
        }
        ((self.angle_max - self.angle_min) / self.angle_step + 1e-9).floor() as usize + 1
    }
}

/// One line segment of the static scene, kick-plane coordinates, m.
pub type Segment = [[f64; 2]; 2];

/// The laser: its parameters, its scene, and its noise.
pub struct LaserScanner {
    params: LaserScannerParams,
    scene: Vec<Segment>,
    rng: SimRng,
}

impl LaserScanner {
    pub fn new(params: LaserScannerParams, scene: Vec<Segment>, rng: SimRng) -> Self {
        Self { params, scene, rng }
    }

    pub fn params(&self) -> &LaserScannerParams {
        &self.params
    }

    /// One sweep at `time` with the ball's centre at `ball` (kick plane), if anywhere.
    pub fn scan(&mut self, time: f64, ball: Option<([f64; 2], f64)>) -> LaserScan {
        let p = &self.params;
        let [ox, oy] = p.position;
        let ranges = (0..p.beams())
            .map(|b| {
                let (dy, dx) = (p.angle_min + b as f64 * p.angle_step).sin_cos();
                let mut nearest = f64::INFINITY;
                for seg in &self.scene {
                    if let Some(t) = ray_segment(ox, oy, dx, dy, seg) {
                        nearest = nearest.min(t);
                    }
                }
                if let Some(([cx, cy], r)) = ball
                    && let Some(t) = ray_circle(ox, oy, dx, dy, cx, cy, r)
                {
                    nearest = nearest.min(t);
                }
                if !nearest.is_finite() {
                    return None;
                }
                let measured = nearest + self.rng.gaussian(p.range_noise_std);
                (measured >= p.min_range && measured <= p.max_range).then_some(measured)
            })
            .collect();
        LaserScan { time, ranges }
    }

    /// Sweeps from time 0 to `duration`, the ball's centre at each sweep given by `ball_at`.
    pub fn record(&mut self, duration: f64, mut ball_at: impl FnMut(f64) -> Option<([f64; 2], f64)>) -> LaserRecording {
        let period = self.params.scan_period;
        let sweeps = if period > 0.0 { (duration / period).floor() as usize + 1 } else { 0 };
        let scans = (0..sweeps)
            .map(|k| {
                let t = k as f64 * period;
                self.scan(t, ball_at(t))
            })
            .collect();
        LaserRecording {
            angle_min: self.params.angle_min,
            angle_step: self.params.angle_step,
            mount_height: self.params.position[1],
            scans,
        }
    }
}

/// Distance along the unit ray from (ox, oy) in (dx, dy) to the segment.
fn ray_segment(ox: f64, oy: f64, dx: f64, dy: f64, seg: &Segment) -> Option<f64> {
    let [[ax, ay], [bx, by]] = *seg;
    let (ex, ey) = (bx - ax, by - ay);
    let denom = dx * ey - dy * ex;
    if denom.abs() < 1e-12 {
        return None;
    }
    let (wx, wy) = (ax - ox, ay - oy);
    let t = (wx * ey - wy * ex) / denom;
    let u = (wx * dy - wy * dx) / denom;
    (t > 0.0 && (0.0..=1.0).contains(&u)).then_some(t)
}

/// Distance along the unit ray to the near side of the circle.
fn ray_circle(ox: f64, oy: f64, dx: f64, dy: f64, cx: f64, cy: f64, r: f64) -> Option<f64> {
    let (wx, wy) = (cx - ox, cy - oy);
    let along = wx * dx + wy * dy;
    let off2 = wx * wx + wy * wy - along * along;
    if along <= 0.0 || off2 >= r * r {
        return None;
    }
    Some(along - (r * r - off2).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> LaserScannerParams {
        LaserScannerParams {
            position: [0.0, 1.0],
            angle_min: -1.5,
            angle_max: 1.5,
            angle_step: 0.01,
            min_range: 0.05,
            max_range: 20.0,
            range_noise_std: 0.0,
            scan_period: 0.025,
        }
    }

    #[test]
    fn beams_hit_the_floor_the_ball_and_nothing() {
        let floor: Segment = [[-50.0, 0.0], [50.0, 0.0]];
        let p = params();
        assert_eq!(p.beams(), 301);
        let mut laser = LaserScanner::new(p.clone(), vec![floor], SimRng::seeded(1));
        let scan = laser.scan(0.0, Some(([3.0, 1.0], 0.11)));
        // Straight ahead (beam 150, angle 0) meets the ball's near side.
        assert!((scan.ranges[150].unwrap() - 2.89).abs() < 1e-9);
        // 45° down meets the floor √2 away.
        let down = ((-std::f64::consts::FRAC_PI_4 - p.angle_min) / p.angle_step).round() as usize;
        let angle = p.angle_min + down as f64 * p.angle_step;
        assert!((scan.ranges[down].unwrap() - 1.0 / -angle.sin()).abs() < 1e-9);
        // Up sees nothing; a floor beyond the range returns nothing either.
        assert_eq!(scan.ranges[300], None);
        assert_eq!(scan.ranges[170], None);
        let rec = laser.record(0.1, |_| None);
        assert_eq!(rec.scans.len(), 5);
        assert_eq!(rec.mount_height, 1.0);
    }

    #[test]
    fn the_noise_is_seeded() {
        let mut p = params();
        p.range_noise_std = 0.01;
        let floor: Segment = [[-50.0, 0.0], [50.0, 0.0]];
        let a = LaserScanner::new(p.clone(), vec![floor], SimRng::seeded(3)).scan(0.0, None);
        let b = LaserScanner::new(p.clone(), vec![floor], SimRng::seeded(3)).scan(0.0, None);
        let c = LaserScanner::new(p, vec![floor], SimRng::seeded(4)).scan(0.0, None);
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
