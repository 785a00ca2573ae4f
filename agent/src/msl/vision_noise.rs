//! The omni camera's measurement noise as a function of distance (thesis
//! §4.3.2): σ(d) = a·d² + b·d + c, fitted to the spread of a static ball seen
//! from rotating robots; eq. 4.3 gives (0.0038, −0.0026, 0.0109). The ball
//! filter, the obstacle identification margin and the obstacle tracks use it.

use serde::{Deserialize, Serialize};

/// A measurement is never trusted more than this, m: a guard against a
/// configured polynomial that dips to zero.
const MIN_SIGMA: f64 = 1e-3;

/// Coefficients (a, b, c) of σ(d), m.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct NoiseModel(pub [f64; 3]);

impl NoiseModel {
    /// Standard deviation of a measurement `d` metres away, m.
    pub fn sigma(&self, d: f64) -> f64 {
        let [a, b, c] = self.0;
        (a * d * d + b * d + c).max(MIN_SIGMA)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_4_3_grows_with_distance_and_stays_positive() {
        let m = NoiseModel([0.0038, -0.0026, 0.0109]);
        assert!((m.sigma(2.0) - 0.0209).abs() < 1e-12);
        assert!(m.sigma(4.0) > m.sigma(2.0) && m.sigma(2.0) > m.sigma(1.0));
        assert!(NoiseModel([0.0, -1.0, 0.0]).sigma(3.0) > 0.0);
    }
}
