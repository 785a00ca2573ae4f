//! Ball velocity by linear regression over the last filtered positions
//! (thesis §4.3.1.2, Fig. 4.11): a least-squares line per axis through a
//! buffer of the last m positions and their times (9 in the thesis). On a
//! hard deviation the buffer is reset to its n most recent samples, so the
//! old path stops pulling the estimate and it converges faster (Fig. 4.12).

use crate::frames::{Field, Point2, Vec2};
use crate::math::regression::slope;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VelocityRegressionParams {
    /// Filtered positions in the regression buffer (m).
    pub window: usize,
    /// Samples kept on a hard deviation (n).
    pub keep_on_reset: usize,
}

#[derive(Clone, Debug)]
pub struct VelocityRegression {
    params: VelocityRegressionParams,
    times: Vec<f64>,
    xs: Vec<f64>,
    ys: Vec<f64>,
}

impl VelocityRegression {
    pub fn new(params: VelocityRegressionParams) -> Self {
        let n = params.window.max(2);
        VelocityRegression {
            params,
            times: Vec::with_capacity(n),
            xs: Vec::with_capacity(n),
            ys: Vec::with_capacity(n),
        }
    }

    pub fn push(&mut self, time: f64, p: Point2<Field>) {
        if self.times.len() >= self.params.window.max(2) {
            self.times.remove(0);
            self.xs.remove(0);
            self.ys.remove(0);
        }
        self.times.push(time);
        self.xs.push(p.x);
        self.ys.push(p.y);
    }

    /// Keeps only the n most recent samples (the reset of §4.3.1.2).
    pub fn reset(&mut self) {
        let drop = self.times.len().saturating_sub(self.params.keep_on_reset);
        self.times.drain(..drop);
        self.xs.drain(..drop);
        self.ys.drain(..drop);
    }

    pub fn clear(&mut self) {
        self.times.clear();
        self.xs.clear();
        self.ys.clear();
    }

    pub fn len(&self) -> usize {
        self.times.len()
    }
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The slope of the regression lines; `None` with fewer than two samples.
    pub fn velocity(&self) -> Option<Vec2<Field>> {
        Some(Vec2::new(slope(&self.times, &self.xs)?, slope(&self.times, &self.ys)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> VelocityRegressionParams {
        VelocityRegressionParams { window: 9, keep_on_reset: 3 }
    }

    #[test]
    fn exact_for_uniform_motion_and_bounded_by_the_window() {
        let mut r = VelocityRegression::new(params());
        assert_eq!(r.velocity(), None);
        for k in 0..20 {
            let t = k as f64 * 0.04;
            r.push(t, Point2::new(1.0 + 2.0 * t, -t));
        }
        assert_eq!(r.len(), 9);
        let v = r.velocity().unwrap();
        assert!((v.x - 2.0).abs() < 1e-9 && (v.y + 1.0).abs() < 1e-9, "{v:?}");
    }

    #[test]
    fn reset_keeps_the_most_recent_samples_and_forgets_the_old_path() {
        let mut r = VelocityRegression::new(params());
        let mut x = 0.0;
        for k in 0..9 {
            x += 2.0 * 0.04;
            r.push(k as f64 * 0.04, Point2::new(x, 0.0));
        }
        // The path changes to 1 m/s: three samples on the new path.
        for k in 9..12 {
            x += 0.04;
            r.push(k as f64 * 0.04, Point2::new(x, 0.0));
        }
        let mixed = r.velocity().unwrap().x;
        assert!(mixed > 1.3, "without a reset the old path still pulls: {mixed}");
        r.reset();
        assert_eq!(r.len(), 3);
        let fresh = r.velocity().unwrap().x;
        assert!((fresh - 1.0).abs() < 1e-9, "{fresh}");
        // The buffer grows back to the full window afterwards.
        for k in 12..30 {
            x += 0.04;
            r.push(k as f64 * 0.04, Point2::new(x, 0.0));
        }
        assert_eq!(r.len(), 9);
    }
}
