//! The running mean of a heading (thesis §6.1.2.1): to find the field's
//! magnetic reference, the operator drives the robot round the field, always
//! facing the chosen goal, and reads the compass's mean; that it stays
//! coherent over the field tells whether the compass can be used at all.
//! Angles are averaged as unit vectors, so that readings either side of ±π
//! do not cancel, and the spread is the circular standard deviation.

/// The running circular mean of the headings added since the last reset.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeadingMean {
    sum_cos: f64,
    sum_sin: f64,
    count: u64,
}

impl HeadingMean {
    pub fn add(&mut self, heading: f64) {
        if heading.is_finite() {
            self.sum_cos += heading.cos();
            self.sum_sin += heading.sin();
            self.count += 1;
        }
    }

    pub fn reset(&mut self) {
        *self = Self::default();
    }

    pub fn count(&self) -> u64 {
        self.count
    }

    /// The mean heading, rad in (−π, π]; `None` before any reading or when
    /// the readings cancel out.
    pub fn mean(&self) -> Option<f64> {
        let r = self.resultant()?;
        (r > 1e-9).then(|| self.sum_sin.atan2(self.sum_cos))
    }

    /// The circular standard deviation, rad: √(−2 ln R̄), 0 for identical readings.
    pub fn spread(&self) -> Option<f64> {
        let r = self.resultant()?;
        (r > 1e-9).then(|| (-2.0 * r.min(1.0).ln()).sqrt())
    }

    /// R̄, the mean resultant length, 0..1.
    fn resultant(&self) -> Option<f64> {
        (self.count > 0).then(|| self.sum_cos.hypot(self.sum_sin) / self.count as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn headings_either_side_of_pi_average_to_pi_not_zero() {
        let mut m = HeadingMean::default();
        for h in [PI - 0.1, -PI + 0.1, PI - 0.05, -PI + 0.05] {
            m.add(h);
        }
        let mean = m.mean().unwrap();
        assert!((mean.abs() - PI).abs() < 1e-9, "{mean}");
        assert!(m.spread().unwrap() > 0.05 && m.spread().unwrap() < 0.1);
        assert_eq!(m.count(), 4);
    }

    #[test]
    fn reset_forgets_and_identical_readings_have_no_spread() {
        let mut m = HeadingMean::default();
        assert_eq!(m.mean(), None);
        m.add(0.3);
        m.add(0.3);
        assert!((m.mean().unwrap() - 0.3).abs() < 1e-12);
        assert!(m.spread().unwrap() < 1e-6);
        m.reset();
        assert_eq!((m.mean(), m.count()), (None, 0));
        // Opposite readings cancel: no mean.
        m.add(0.0);
        m.add(PI);
        assert_eq!(m.mean(), None);
        m.add(f64::NAN);
        assert_eq!(m.count(), 2);
    }
}
