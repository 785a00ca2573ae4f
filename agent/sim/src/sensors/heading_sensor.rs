//! The simulated heading sensor of thesis §4.4.1: an electronic compass and
//! an IMU yaw.
//!
//! - **Compass:** the true heading bent by a smooth, position-dependent
//!   magnetic disturbance (a few Gaussian "sources" of tens of degrees
//!   around the field, like the lab of Fig. 4.34a), plus noise.
//! - **IMU yaw:** steady but drifting: its error is integrated from a gyro
//!   bias that walks randomly. It is calibrated from the compass when it is
//!   first read (start-up), and recalibrates to the compass once the
//!   heading the localization sends back (`ActuatorCommand.
//!   localization_heading`) has agreed with the compass for long enough
//!   (10 s in the thesis); `None` (a discrepancy) restarts that wait.
//!
//! A robot picked up and put down elsewhere keeps its IMU error: the gyro
//! feels the turn that the wheels do not.

use serde::{Deserialize, Serialize};
use touchline_agent::frames::{Field, Point2, Pose2, wrap_angle};
use touchline_agent::league::LeagueProfile;
use touchline_agent::math::rng::SimRng;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadingSensorParams {
    /// σ of each compass reading, rad.
    pub compass_noise_std: f64,
    /// Sources of magnetic disturbance placed over the field and its border ...
    pub magnetic_sources: usize,
    /// ... each bending the compass by up to this at its centre, rad ...
    pub magnetic_amplitude: f64,
    /// ... fading as a Gaussian of this radius, m.
    pub magnetic_radius: f64,
    /// σ of each IMU yaw reading, rad.
    pub imu_noise_std: f64,
    /// σ of the gyro bias at start-up, rad/s.
    pub imu_initial_bias_std: f64,
    /// Random walk of the gyro bias, rad/s per √s.
    pub imu_bias_walk_std: f64,
    /// The IMU takes the compass's value once localization and compass have
    /// agreed this long, s ...
    pub recalibration_time: f64,
    /// ... within this, rad.
    pub recalibration_agreement: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct MagneticSource {
    centre: Point2<Field>,
    /// Signed bend at the centre, rad.
    amplitude: f64,
}

/// The disturbance of the compass over the field, fixed for a match.
#[derive(Clone, Debug, PartialEq)]
pub struct MagneticField {
    sources: Vec<MagneticSource>,
    radius: f64,
}

impl MagneticField {
    pub fn new(params: &HeadingSensorParams, profile: &LeagueProfile, rng: &mut SimRng) -> Self {
        let reach_x = profile.half_length() + profile.field.border;
        let reach_y = profile.half_width() + profile.field.border;
        let sources = (0..params.magnetic_sources)
            .map(|_| {
                let centre = Point2::new(rng.range(-reach_x, reach_x), rng.range(-reach_y, reach_y));
                let sign = if rng.chance(0.5) { 1.0 } else { -1.0 };
                MagneticSource { centre, amplitude: sign * params.magnetic_amplitude * rng.range(0.5, 1.0) }
            })
            .collect();
        MagneticField { sources, radius: params.magnetic_radius }
    }

    /// How far the compass is bent at `p`, rad.
    pub fn disturbance(&self, p: Point2<Field>) -> f64 {
        let k = -0.5 / (self.radius * self.radius).max(1e-12);
        self.sources.iter().map(|s| s.amplitude * ((p - s.centre).norm_squared() * k).exp()).sum()
    }
}

/// One robot's IMU.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImuState {
    calibrated: bool,
    /// IMU yaw minus the true heading, rad.
    offset: f64,
    /// Gyro bias, rad/s.
    bias: f64,
    last_time: f64,
    /// Since when the localization's heading has agreed with the compass.
    agreeing_since: Option<f64>,
    recalibrations: u32,
}

/// What the heading sensor reports, both in the sensor's reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadingReading {
    pub imu: f64,
    pub compass: f64,
}

impl ImuState {
    /// IMU yaw minus the true heading, rad.
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// Times the IMU took the compass's value after agreement.
    pub fn recalibrations(&self) -> u32 {
        self.recalibrations
    }

    /// Reads both sensors at `time` for a robot at true `pose`, with the
    /// localization's latest heading feedback.
    pub fn read(
        &mut self,
        params: &HeadingSensorParams,
        field: &MagneticField,
        pose: Pose2,
        time: f64,
        feedback: Option<f64>,
        rng: &mut SimRng,
    ) -> HeadingReading {
        let compass =
            wrap_angle(pose.heading + field.disturbance(pose.position) + rng.gaussian(params.compass_noise_std));
        if !self.calibrated {
            self.calibrated = true;
            self.offset = wrap_angle(compass - pose.heading);
            self.bias = rng.gaussian(params.imu_initial_bias_std);
            self.last_time = time;
        }
        let dt = (time - self.last_time).max(0.0);
        self.last_time = time;
        self.bias += rng.gaussian(params.imu_bias_walk_std * dt.sqrt());
        self.offset = wrap_angle(self.offset + self.bias * dt);
        match feedback {
            Some(h) if wrap_angle(h - compass).abs() <= params.recalibration_agreement => {
                let since = *self.agreeing_since.get_or_insert(time);
                if time - since >= params.recalibration_time - 1e-9 {
                    self.offset = wrap_angle(compass - pose.heading);
                    self.agreeing_since = Some(time);
                    self.recalibrations += 1;
                }
            }
            _ => self.agreeing_since = None,
        }
        let imu = wrap_angle(pose.heading + self.offset + rng.gaussian(params.imu_noise_std));
        HeadingReading { imu, compass }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::msl;
    use crate::world::simulator::tests::sim_params;

    fn quiet(params: &HeadingSensorParams) -> HeadingSensorParams {
        HeadingSensorParams { compass_noise_std: 0.0, imu_noise_std: 0.0, magnetic_sources: 0, ..params.clone() }
    }

    #[test]
    fn compass_is_disturbed_by_tens_of_degrees_somewhere_and_smoothly() {
        let params = sim_params().heading;
        let profile = msl();
        let field = MagneticField::new(&params, &profile, &mut SimRng::seeded(1));
        let mut worst = 0.0f64;
        let mut steepest = 0.0f64;
        for i in -18..=18 {
            for j in -12..=12 {
                let p = Point2::new(i as f64 * 0.5, j as f64 * 0.5);
                let d = field.disturbance(p);
                worst = worst.max(d.abs());
                steepest = steepest.max((field.disturbance(Point2::new(p.x + 0.05, p.y)) - d).abs() / 0.05);
            }
        }
        assert!(worst.to_degrees() > 15.0, "at most {:.1}°", worst.to_degrees());
        assert!(worst <= params.magnetic_amplitude * params.magnetic_sources as f64);
        assert!(steepest.to_degrees() < 40.0, "{:.1}° per m", steepest.to_degrees());
    }

    #[test]
    fn imu_starts_at_the_compass_then_drifts() {
        let params = HeadingSensorParams { imu_initial_bias_std: 0.01, ..quiet(&sim_params().heading) };
        let field = MagneticField { sources: vec![], radius: 1.0 };
        let mut rng = SimRng::seeded(2);
        let mut imu = ImuState::default();
        let pose = Pose2::new(0.0, 0.0, 0.3);
        let first = imu.read(&params, &field, pose, 0.0, None, &mut rng);
        assert_eq!(first.imu, first.compass);
        let mut later = first;
        for k in 1..=1500 {
            later = imu.read(&params, &field, pose, k as f64 * 0.04, None, &mut rng);
        }
        assert!((later.compass - 0.3).abs() < 1e-12);
        assert!(wrap_angle(later.imu - 0.3).abs() > 0.01, "60 s without recalibration: drift {}", later.imu - 0.3);
    }

    #[test]
    fn imu_recalibrates_after_the_agreement_time_and_not_before() {
        let base = sim_params().heading;
        let params = HeadingSensorParams { imu_initial_bias_std: 0.1, imu_bias_walk_std: 0.0, ..quiet(&base) };
        assert_eq!(params.recalibration_time, 10.0);
        let field = MagneticField { sources: vec![], radius: 1.0 };
        let mut rng = SimRng::seeded(3);
        let pose = Pose2::new(1.0, 1.0, -2.0);
        let dt = 0.04;
        let run = |feedback: Option<f64>, seconds: f64, rng: &mut SimRng| {
            let mut imu = ImuState::default();
            let mut reading = None;
            let cycles = (seconds / dt).round() as usize;
            for k in 0..=cycles {
                reading = Some(imu.read(&params, &field, pose, k as f64 * dt, feedback, rng));
            }
            (imu, reading.unwrap())
        };
        // The localization agrees with the compass all along.
        let (imu, reading) = run(Some(-2.0), params.recalibration_time - dt, &mut rng);
        assert_eq!(imu.recalibrations(), 0);
        assert!(wrap_angle(reading.imu - reading.compass).abs() > 0.05, "drifted by now: {reading:?}");
        let (imu, reading) = run(Some(-2.0), params.recalibration_time, &mut rng);
        assert_eq!(imu.recalibrations(), 1);
        assert!(wrap_angle(reading.imu - reading.compass).abs() < 1e-9, "{reading:?}");
        // A discrepancy (or a localization that disagrees) never recalibrates.
        let (imu, _) = run(None, 30.0, &mut rng);
        assert_eq!(imu.recalibrations(), 0);
        let (imu, _) = run(Some(-2.0 + 3.0 * params.recalibration_agreement), 30.0, &mut rng);
        assert_eq!(imu.recalibrations(), 0);
    }
}
