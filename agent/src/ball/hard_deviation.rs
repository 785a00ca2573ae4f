//! Hard-deviation detection of the ball path (thesis §4.3.1.1, Fig. 4.9):
//! the a-priori estimate of the Kalman filter is compared with the measured
//! position, and when they differ by more than a threshold for a few cycles
//! in a row (3 in the thesis) the ball has been deflected. The regression
//! velocity uses it to forget the old path (§4.3.1.2). The threshold scales
//! with the residual's expected spread, so that a far (noisier) ball or a
//! fresh track raises no false alarm.

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HardDeviationParams {
    /// A residual counts as large beyond this many of its standard
    /// deviations (the prediction's uncertainty with σ(d) of eq. 4.3) ...
    pub threshold_sigmas: f64,
    /// ... and never below this, m.
    pub threshold_min: f64,
    /// Large residuals in a row that make a hard deviation.
    pub cycles: usize,
}

impl HardDeviationParams {
    /// The residual threshold for a measurement of standard deviation `sigma`, m.
    pub fn threshold(&self, sigma: f64) -> f64 {
        (self.threshold_sigmas * sigma).max(self.threshold_min)
    }
}

#[derive(Clone, Debug)]
pub struct HardDeviationDetector {
    params: HardDeviationParams,
    large_in_a_row: usize,
}

impl HardDeviationDetector {
    pub fn new(params: HardDeviationParams) -> Self {
        HardDeviationDetector { params, large_in_a_row: 0 }
    }

    /// One measured cycle: `residual` between prediction and measurement, m,
    /// and its expected standard deviation `sigma`. True on the cycle the deviation is detected;
    /// the count then starts again, so a lasting deviation is reported once
    /// per `cycles` cycles.
    pub fn observe(&mut self, residual: f64, sigma: f64) -> bool {
        if residual <= self.params.threshold(sigma) {
            self.large_in_a_row = 0;
            return false;
        }
        self.large_in_a_row += 1;
        if self.large_in_a_row >= self.params.cycles.max(1) {
            self.large_in_a_row = 0;
            return true;
        }
        false
    }

    pub fn reset(&mut self) {
        self.large_in_a_row = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::tests::agent_params;

    #[test]
    fn detected_after_exactly_the_configured_cycles() {
        let params = agent_params().ball.hard_deviation;
        assert_eq!(params.cycles, 3, "the thesis uses 3 cycles");
        let sigma = 0.02;
        let large = 2.0 * params.threshold(sigma);
        let mut d = HardDeviationDetector::new(params);
        assert!(!d.observe(large, sigma));
        assert!(!d.observe(large, sigma));
        assert!(d.observe(large, sigma), "third large residual in a row");
    }

    #[test]
    fn a_small_residual_breaks_the_run() {
        let params = agent_params().ball.hard_deviation;
        let sigma = 0.02;
        let (large, small) = (2.0 * params.threshold(sigma), 0.5 * params.threshold(sigma));
        let mut d = HardDeviationDetector::new(params);
        assert!(!d.observe(large, sigma));
        assert!(!d.observe(large, sigma));
        assert!(!d.observe(small, sigma));
        assert!(!d.observe(large, sigma));
        assert!(!d.observe(large, sigma));
        assert!(d.observe(large, sigma));
    }

    #[test]
    fn the_threshold_grows_with_the_noise() {
        let params = agent_params().ball.hard_deviation;
        assert!(params.threshold(0.1) > params.threshold(0.02));
        assert!(params.threshold(0.0) >= params.threshold_min);
    }
}
