//! The grabber of CAMBADA's newer platform (thesis §6.1.2.1): two motors
//! with Swedish wheels on rotation axes pull the ball into the front gap,
//! and their raw positions are the grabber's feedback — they rise as the
//! ball goes deeper. Each arm is calibrated with a low (rest) and a high
//! (ball fully inside) raw position; the *barrier* is active when both
//! arms are above a share of their calibrated travel (75 % in the thesis).

use serde::{Deserialize, Serialize};

/// How the grabber motors run, as the cursor asks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum GrabberMode {
    /// Motors stopped.
    #[default]
    Off,
    /// Pull the ball in hard (catching it).
    Grab,
    /// Keep a held ball gently while the robot moves (dribbling).
    Hold,
    /// Push the ball out.
    Release,
}

impl GrabberMode {
    pub const ALL: [GrabberMode; 4] = [GrabberMode::Off, GrabberMode::Grab, GrabberMode::Hold, GrabberMode::Release];
}

/// "Take the arms' present raw positions as their low (or high) position."
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum GrabberCalibration {
    /// The arms are at rest: no ball in the gap.
    Low,
    /// The ball is completely inside the mouth.
    High,
}

/// One arm's raw position (the microcontroller's counts) and its calibration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ArmReading {
    pub raw: f32,
    /// Calibrated raw position at rest.
    pub low: f32,
    /// Calibrated raw position with the ball fully inside.
    pub high: f32,
}

impl ArmReading {
    /// How far along its calibrated travel the arm is, 0 at `low` and 1 at
    /// `high` (not clamped: an arm beyond its calibration shows it);
    /// `None` while the calibration has no travel.
    pub fn fraction(&self) -> Option<f64> {
        let travel = f64::from(self.high) - f64::from(self.low);
        (travel.is_finite() && travel > 0.0).then(|| (f64::from(self.raw) - f64::from(self.low)) / travel)
    }

    /// [`Self::fraction`] in percent, clamped to 0..100 for display.
    pub fn percent(&self) -> Option<f64> {
        self.fraction().map(|f| (f * 100.0).clamp(0.0, 100.0))
    }
}

/// The grabber as the body reports it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GrabberReading {
    pub mode: GrabberMode,
    /// Left and right arm.
    pub arms: [ArmReading; 2],
    /// Both arms beyond the barrier share of their travel: a ball is held.
    pub barrier: bool,
}

/// The barrier (§6.1.2.1): active when both arms are above `threshold`
/// (a share of their calibrated travel, 0..1) — an uncalibrated arm never is.
pub fn barrier(arms: &[ArmReading; 2], threshold: f64) -> bool {
    arms.iter().all(|a| a.fraction().is_some_and(|f| f > threshold))
}

/// An arm calibration taken from the arms' present raw positions: `Low`
/// sets each arm's low, `High` its high.
pub fn calibrate(arms: &mut [ArmReading; 2], which: GrabberCalibration) {
    for a in arms {
        match which {
            GrabberCalibration::Low => a.low = a.raw,
            GrabberCalibration::High => a.high = a.raw,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arm(raw: f32) -> ArmReading {
        ArmReading { raw, low: 100.0, high: 500.0 }
    }

    #[test]
    fn the_barrier_needs_both_arms_beyond_the_threshold() {
        assert!(barrier(&[arm(420.0), arm(410.0)], 0.75));
        // One arm at 74 %: a ball pressing one side only.
        assert!(!barrier(&[arm(420.0), arm(396.0)], 0.75));
        assert!(!barrier(&[arm(100.0), arm(100.0)], 0.75));
        assert_eq!(arm(300.0).percent(), Some(50.0));
        assert_eq!(arm(600.0).percent(), Some(100.0));
        assert_eq!(arm(600.0).fraction(), Some(1.25));
    }

    #[test]
    fn an_uncalibrated_arm_never_reports_a_ball() {
        let flat = ArmReading { raw: 900.0, low: 300.0, high: 300.0 };
        assert_eq!(flat.fraction(), None);
        assert!(!barrier(&[flat, arm(480.0)], 0.75));
    }

    #[test]
    fn calibrating_takes_the_present_raw_positions() {
        let mut arms = [ArmReading { raw: 130.0, low: 0.0, high: 0.0 }, ArmReading { raw: 90.0, low: 0.0, high: 0.0 }];
        calibrate(&mut arms, GrabberCalibration::Low);
        arms[0].raw = 610.0;
        arms[1].raw = 570.0;
        calibrate(&mut arms, GrabberCalibration::High);
        assert_eq!((arms[0].low, arms[0].high, arms[1].low, arms[1].high), (130.0, 610.0, 90.0, 570.0));
        assert!(barrier(&arms, 0.75));
    }
}
