//! A fixed-rate send schedule with time as an input: due at the first call,
//! then once per period. A caller that falls more than a period behind
//! restarts the schedule from now instead of sending a burst to catch up.

/// Times within this of being due are due: sums of periods in floating
/// point miss the caller's own sums of cycle times by far less, s.
const SLACK: f64 = 1e-9;

/// When a periodic message is next due.
#[derive(Clone, Debug, PartialEq)]
pub struct Schedule {
    period: f64,
    next: Option<f64>,
}

impl Schedule {
    /// `period` in seconds; a non-positive or non-finite period is due at
    /// every call.
    pub fn new(period: f64) -> Self {
        Self { period, next: None }
    }

    /// Whether a message is due at `now_s`; if so, the next one is booked.
    /// Time that does not move forward is never due twice.
    pub fn due(&mut self, now_s: f64) -> bool {
        if !now_s.is_finite() {
            return false;
        }
        let period = if self.period.is_finite() && self.period > 0.0 { self.period } else { 0.0 };
        match self.next {
            Some(next) if now_s + SLACK < next => false,
            Some(next) if now_s - next < period => {
                self.next = Some(next + period);
                true
            }
            _ => {
                self.next = Some(now_s + period);
                true
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(s: &mut Schedule, from: f64, to: f64, step: f64) -> usize {
        let n = ((to - from) / step).round() as usize;
        (0..n).filter(|i| s.due(from + *i as f64 * step)).count()
    }

    #[test]
    fn one_per_period_without_drift() {
        let mut s = Schedule::new(0.5);
        // 0.03-s calls over 60 s: due at 0, 0.5, 1.0 ... 59.5, never drifting.
        assert_eq!(count(&mut s, 0.0, 60.0, 0.03), 120);
    }

    #[test]
    fn rounding_does_not_skip_a_cycle() {
        let mut s = Schedule::new(0.1);
        // 0.1 + 0.1 + 0.1 is a hair above 60 × 0.005: still due at cycle 60.
        let due: Vec<usize> = (0..100).filter(|i| s.due(*i as f64 * 0.005)).collect();
        assert_eq!(due, vec![0, 20, 40, 60, 80]);
    }

    #[test]
    fn a_stall_restarts_instead_of_bursting() {
        let mut s = Schedule::new(1.0);
        assert!(s.due(0.0));
        assert!(!s.due(0.9));
        assert!(s.due(10.0));
        assert!(!s.due(10.5));
        assert!(s.due(11.0));
        // Time going backwards is not due.
        assert!(!s.due(3.0));
        assert!(!s.due(f64::NAN));
    }
}
