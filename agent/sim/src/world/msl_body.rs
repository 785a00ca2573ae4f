//! The simulated MSL body's own hardware beyond the wheels (thesis §6.1.2,
//! what the cursor shows): batteries that drain as the robot drives, the
//! kicker's capacitors that charge over time and drop on a kick, and the
//! two grabber arms of §6.1.2.1 whose raw positions rise as the ball goes
//! into the gap, with the arm calibration the grabber's microcontroller
//! stores and the barrier it derives from it.

use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid};
use touchline_agent::math::rng::SimRng;
use touchline_agent::messages::{BatteryReading, KickerReading};
use touchline_agent::remote::grabber::{self, ArmReading, GrabberCalibration, GrabberMode, GrabberReading};
use touchline_agent::remote::msl_telemetry::MAX_BATTERIES;

/// One battery: linear between empty and full volts, sagging under load.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BatteryParams {
    pub full_volts: f64,
    pub empty_volts: f64,
    /// Charge used per second standing still, 0..1 per s.
    pub idle_drain_per_s: f64,
    /// Charge used per second more at full speed.
    pub motion_drain_per_s: f64,
    /// Volts lost under full-speed load.
    pub sag_volts: f64,
}

/// The kicker's capacitor bank.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CapacitorParams {
    pub max_volts: f64,
    /// The charger's time constant, s.
    pub charge_time_constant_s: f64,
    /// Charged enough to kick at this, volts.
    pub ready_volts: f64,
    /// Share of its volts a full-power kick takes.
    pub kick_drop: f64,
}

/// The two grabber arms; index 0 left, 1 right.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmParams {
    /// True raw position at rest.
    pub rest_raw: [f32; 2],
    /// True raw position with the ball fully inside.
    pub full_raw: [f32; 2],
    /// Raw-count noise of each reading.
    pub noise_std: f64,
    /// The ball starts lifting the arms this far before it touches, m.
    pub entry_depth: f64,
    /// The calibration stored in the microcontroller at start (an old one).
    pub stored_low: [f32; 2],
    pub stored_high: [f32; 2],
    /// Both arms beyond this share of their calibrated travel: the barrier (75 %, §6.1.2.1).
    pub barrier_fraction: f64,
    /// A held ball leaves at this speed when the grabber releases it, m/s.
    pub release_speed: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MslBodyParams {
    #[serde(rename = "battery")]
    pub batteries: Vec<BatteryParams>,
    pub kicker: CapacitorParams,
    pub arms: ArmParams,
}

impl MslBodyParams {
    pub fn validate(&self, source_name: &str) -> Result<(), ConfigError> {
        if self.batteries.len() > MAX_BATTERIES {
            return Err(invalid(source_name, format!("msl_body: at most {MAX_BATTERIES} batteries")));
        }
        for b in &self.batteries {
            let ok = b.full_volts > b.empty_volts
                && b.empty_volts >= 0.0
                && b.idle_drain_per_s >= 0.0
                && b.motion_drain_per_s >= 0.0
                && b.sag_volts >= 0.0;
            if !ok {
                return Err(invalid(source_name, "msl_body.battery: full > empty >= 0 volts, drains and sag >= 0"));
            }
        }
        let k = &self.kicker;
        if !(k.max_volts > 0.0
            && k.charge_time_constant_s > 0.0
            && (0.0..=k.max_volts).contains(&k.ready_volts)
            && (0.0..=1.0).contains(&k.kick_drop))
        {
            return Err(invalid(
                source_name,
                "msl_body.kicker: max_volts, charge_time_constant_s > 0, ready_volts within max, kick_drop 0..1",
            ));
        }
        let a = &self.arms;
        let rising = (0..2).all(|i| a.full_raw[i] > a.rest_raw[i]);
        if !(rising
            && a.noise_std >= 0.0
            && a.entry_depth > 0.0
            && (0.0..1.0).contains(&a.barrier_fraction)
            && a.release_speed >= 0.0)
        {
            return Err(invalid(
                source_name,
                "msl_body.arms: full_raw above rest_raw, entry_depth > 0, barrier_fraction 0..1",
            ));
        }
        Ok(())
    }
}

/// One body's hardware state.
#[derive(Clone, Debug)]
pub struct MslBody {
    charges: Vec<f64>,
    /// Load of the last step, 0..1 of full speed, for the voltage sag.
    load: f64,
    capacitor_volts: f64,
    mode: GrabberMode,
    /// The stored calibration and the latest raw positions.
    arms: [ArmReading; 2],
    rng: SimRng,
}

impl MslBody {
    /// A body with full batteries and an empty kicker, its stored calibration
    /// from the parameters and the arms at rest.
    pub fn new(p: &MslBodyParams, rng: SimRng) -> Self {
        let arms = std::array::from_fn(|i| ArmReading {
            raw: p.arms.rest_raw[i],
            low: p.arms.stored_low[i],
            high: p.arms.stored_high[i],
        });
        Self {
            charges: vec![1.0; p.batteries.len()],
            load: 0.0,
            capacitor_volts: 0.0,
            mode: GrabberMode::Off,
            arms,
            rng,
        }
    }

    /// One physics step of `dt` s at `speed_fraction` (0..1) of full speed.
    pub fn step(&mut self, p: &MslBodyParams, dt: f64, speed_fraction: f64) {
        self.load = speed_fraction.clamp(0.0, 1.0);
        for (charge, b) in self.charges.iter_mut().zip(&p.batteries) {
            let drain = b.idle_drain_per_s + b.motion_drain_per_s * self.load;
            *charge = (*charge - drain * dt).max(0.0);
        }
        let k = &p.kicker;
        let gain = 1.0 - (-dt / k.charge_time_constant_s).exp();
        self.capacitor_volts += (k.max_volts - self.capacitor_volts) * gain;
    }

    /// A kick or pass of `power_share` (0..1 of the kicker's range) left.
    pub fn kicked(&mut self, p: &MslBodyParams, power_share: f64) {
        self.capacitor_volts *= 1.0 - p.kicker.kick_drop * power_share.clamp(0.0, 1.0);
    }

    pub fn set_mode(&mut self, mode: GrabberMode) {
        self.mode = mode;
    }

    pub fn mode(&self) -> GrabberMode {
        self.mode
    }

    /// Stores the arms' present raw positions as their low or high.
    pub fn calibrate(&mut self, which: GrabberCalibration) {
        grabber::calibrate(&mut self.arms, which);
    }

    /// Reads the arms with the ball `depth` (0 out, 1 fully inside) in the gap.
    pub fn sense_arms(&mut self, p: &MslBodyParams, depth: f64) -> GrabberReading {
        let depth = depth.clamp(0.0, 1.0);
        for (i, arm) in self.arms.iter_mut().enumerate() {
            let (rest, full) = (f64::from(p.arms.rest_raw[i]), f64::from(p.arms.full_raw[i]));
            arm.raw = (rest + (full - rest) * depth + self.rng.gaussian(p.arms.noise_std)) as f32;
        }
        GrabberReading {
            mode: self.mode,
            arms: self.arms,
            barrier: grabber::barrier(&self.arms, p.arms.barrier_fraction),
        }
    }

    pub fn batteries(&self, p: &MslBodyParams) -> Vec<BatteryReading> {
        self.charges
            .iter()
            .zip(&p.batteries)
            .map(|(&charge, b)| BatteryReading {
                volts: (b.empty_volts + (b.full_volts - b.empty_volts) * charge - b.sag_volts * self.load) as f32,
                charge: charge as f32,
            })
            .collect()
    }

    pub fn kicker(&self, p: &MslBodyParams) -> KickerReading {
        KickerReading { volts: self.capacitor_volts as f32, ready: self.capacitor_volts >= p.kicker.ready_volts }
    }
}

/// How deep a ball at `rel` (robot frame, m) is in the gap: 0 outside the
/// mouth's angle or beyond `contact + entry_depth`, 1 touching.
pub fn gap_depth(rel_x: f64, rel_y: f64, contact: f64, half_angle: f64, entry_depth: f64) -> f64 {
    let dist = rel_x.hypot(rel_y);
    if rel_y.atan2(rel_x).abs() > half_angle {
        return 0.0;
    }
    ((contact + entry_depth - dist) / entry_depth).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::SimParams;

    fn params() -> MslBodyParams {
        SimParams::from_toml(include_str!("../../../../assets/sim/msl.toml"), "msl.toml").unwrap().msl_body
    }

    #[test]
    fn batteries_drain_faster_driving_and_sag_under_load() {
        let p = params();
        let (mut still, mut driving) = (MslBody::new(&p, SimRng::seeded(1)), MslBody::new(&p, SimRng::seeded(1)));
        for _ in 0..1000 {
            still.step(&p, 0.01, 0.0);
            driving.step(&p, 0.01, 1.0);
        }
        let (s, d) = (still.batteries(&p), driving.batteries(&p));
        assert_eq!(s.len(), p.batteries.len());
        // The motors' battery drains faster and sags while driving; none drains slower.
        assert!(d[0].charge < s[0].charge && d[0].volts < s[0].volts, "{s:?} {d:?}");
        assert!(s.iter().zip(&d).all(|(s, d)| d.charge <= s.charge), "{s:?} {d:?}");
        assert!(s.iter().all(|b| b.charge < 1.0));
    }

    #[test]
    fn the_kicker_charges_to_ready_and_a_kick_takes_its_share() {
        let p = params();
        let mut b = MslBody::new(&p, SimRng::seeded(1));
        assert!(!b.kicker(&p).ready);
        let mut t = 0.0;
        while !b.kicker(&p).ready {
            b.step(&p, 0.01, 0.0);
            t += 0.01;
            assert!(t < 20.0 * p.kicker.charge_time_constant_s, "never ready");
        }
        let before = b.kicker(&p).volts;
        b.kicked(&p, 1.0);
        let after = b.kicker(&p).volts;
        assert!((f64::from(after) - f64::from(before) * (1.0 - p.kicker.kick_drop)).abs() < 1e-3);
        assert!(!b.kicker(&p).ready);
    }

    #[test]
    fn the_arms_rise_with_the_ball_and_make_the_barrier_once_calibrated() {
        let p = params();
        let mut b = MslBody::new(&p, SimRng::seeded(7));
        let out = b.sense_arms(&p, 0.0);
        assert!(!out.barrier);
        b.calibrate(GrabberCalibration::Low);
        let inside = b.sense_arms(&p, 1.0);
        assert!(inside.arms.iter().zip(&out.arms).all(|(i, o)| i.raw > o.raw + 100.0));
        b.calibrate(GrabberCalibration::High);
        assert!(b.sense_arms(&p, 1.0).barrier);
        assert!(!b.sense_arms(&p, 0.5).barrier);
        assert!(!b.sense_arms(&p, 0.0).barrier);
    }

    #[test]
    fn the_gap_is_deep_only_in_front_and_close() {
        let (contact, half, entry) = (0.36, 0.45, 0.05);
        assert!((gap_depth(contact, 0.0, contact, half, entry) - 1.0).abs() < 1e-9);
        assert_eq!(gap_depth(contact - 0.01, 0.0, contact, half, entry), 1.0);
        assert!((gap_depth(contact + entry / 2.0, 0.0, contact, half, entry) - 0.5).abs() < 1e-9);
        assert_eq!(gap_depth(contact + entry, 0.0, contact, half, entry), 0.0);
        assert_eq!(gap_depth(0.0, contact, contact, half, entry), 0.0);
    }
}
