//! The heading-sensor check of thesis §4.4 (Fig. 4.31) and §4.4.1: the
//! localization's heading against the heading sensor's. An error near ±180°
//! means the pose is the field's mirror image; an error outside the
//! acceptance area for a number of consecutive cycles means the robot is
//! lost. While both agree, the localization's heading goes back to the IMU
//! so it can recalibrate; a discrepancy sends none.

use crate::frames::wrap_angle;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadingCheckParams {
    /// Half the acceptance area: errors up to this agree, rad (thesis: 90° area).
    pub acceptance_half_angle: f64,
    /// Errors within this of ±180° mean the mirrored pose, rad.
    pub mirror_band: f64,
    /// Consecutive cycles outside the acceptance area that mean lost (thesis: 10).
    pub lost_after_cycles: usize,
}

/// What one comparison concluded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HeadingVerdict {
    /// Within the acceptance area.
    Agree,
    /// Near ±180°: the pose should be mirrored.
    Mirror,
    /// Outside the acceptance area; `lost` once it has been for long enough.
    Disagree { lost: bool },
}

impl HeadingVerdict {
    /// The heading fed back to the IMU: only when localization and sensor agree.
    pub fn feedback(self, localization_heading: f64) -> Option<f64> {
        (self == HeadingVerdict::Agree).then_some(localization_heading)
    }
}

#[derive(Clone, Debug)]
pub struct HeadingCheck {
    params: HeadingCheckParams,
    /// Consecutive cycles outside the acceptance area.
    disagreeing: usize,
}

impl HeadingCheck {
    pub fn new(params: HeadingCheckParams) -> Self {
        Self { params, disagreeing: 0 }
    }

    pub fn params(&self) -> &HeadingCheckParams {
        &self.params
    }

    /// Whether `estimate` lies within the acceptance area around `sensor`.
    pub fn agrees(&self, estimate: f64, sensor: f64) -> bool {
        wrap_angle(sensor - estimate).abs() <= self.params.acceptance_half_angle
    }

    /// Compares this cycle's estimate with the sensor and counts disagreement.
    pub fn check(&mut self, estimate: f64, sensor: f64) -> HeadingVerdict {
        let error = wrap_angle(sensor - estimate).abs();
        if error <= self.params.acceptance_half_angle {
            self.disagreeing = 0;
            HeadingVerdict::Agree
        } else if error >= PI - self.params.mirror_band {
            self.disagreeing = 0;
            HeadingVerdict::Mirror
        } else {
            self.disagreeing += 1;
            let lost = self.disagreeing >= self.params.lost_after_cycles;
            if lost {
                self.disagreeing = 0;
            }
            HeadingVerdict::Disagree { lost }
        }
    }

    pub fn reset(&mut self) {
        self.disagreeing = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::tests::agent_params;

    #[test]
    fn error_intervals_of_fig_4_31() {
        let params = agent_params().localization.heading;
        assert!((params.acceptance_half_angle * 2.0 - PI / 2.0).abs() < 1e-4, "a 90° acceptance area");
        assert_eq!(params.lost_after_cycles, 10);
        let mut check = HeadingCheck::new(params.clone());
        assert_eq!(check.check(0.1, 0.2), HeadingVerdict::Agree);
        assert_eq!(check.check(0.0, PI - 0.05), HeadingVerdict::Mirror);
        assert_eq!(check.check(3.1, -3.1), HeadingVerdict::Agree, "the error wraps");
        for k in 1..params.lost_after_cycles {
            assert_eq!(check.check(0.0, 1.5), HeadingVerdict::Disagree { lost: false }, "cycle {k}");
        }
        assert_eq!(check.check(0.0, 1.5), HeadingVerdict::Disagree { lost: true });
        // One agreeing cycle restarts the count.
        check.check(0.0, 1.5);
        check.check(0.0, 0.0);
        for _ in 1..params.lost_after_cycles {
            assert_eq!(check.check(0.0, -1.5), HeadingVerdict::Disagree { lost: false });
        }
    }

    #[test]
    fn feedback_only_on_agreement() {
        assert_eq!(HeadingVerdict::Agree.feedback(0.7), Some(0.7));
        assert_eq!(HeadingVerdict::Mirror.feedback(0.7), None);
        assert_eq!(HeadingVerdict::Disagree { lost: false }.feedback(0.7), None);
    }
}
