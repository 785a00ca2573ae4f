//! What a simulated NAO reports of its own body besides its joint angles and
//! IMU angles (thesis §5.1.1.1, the proprioception the agent reads every
//! cycle; the fields a NAO V6 gives through LoLA, docs/ROBOTS.md): the
//! accelerometer and gyroscope, each motor's current and temperature, the
//! foot pressure sensors, the battery and the two sonars. Simple physical
//! models, enough for the tools and the safe state to be seen working; the
//! agent's play uses none of them. Parameters: `assets/sim/humanoid_senses.toml`.

use crate::world::humanoid_sim::HumanoidSim;
use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::frames::{Pose2, wrap_angle};
use touchline_agent::humanoid::humanoid_io::{FOOT_SENSORS, JointReading};
use touchline_agent::math::rng::SimRng;

/// `assets/sim/humanoid_senses.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanoidSensesParams {
    pub mass_kg: f64,
    pub load_shift_per_rad: f64,
    pub gravity: f64,
    pub accelerometer_noise: f64,
    pub gyroscope_noise: f64,
    pub idle_current: f64,
    pub current_per_rad: f64,
    pub ambient_c: f64,
    pub heating_c_per_a_s: f64,
    pub cooling_per_s: f64,
    pub battery_drain_per_s: f64,
    pub sonar_min_m: f64,
    pub sonar_max_m: f64,
    pub sonar_half_cone: f64,
    pub sonar_axis_offset: f64,
}

impl HumanoidSensesParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        let values = [
            p.mass_kg,
            p.load_shift_per_rad,
            p.gravity,
            p.accelerometer_noise,
            p.gyroscope_noise,
            p.idle_current,
            p.current_per_rad,
            p.heating_c_per_a_s,
            p.cooling_per_s,
            p.battery_drain_per_s,
            p.sonar_min_m,
            p.sonar_half_cone,
        ];
        if values.iter().any(|v| !(v.is_finite() && *v >= 0.0)) || !p.ambient_c.is_finite() {
            return Err(invalid(source_name, "every value must be finite and >= 0 (ambient_c finite)"));
        }
        if !(p.sonar_max_m > p.sonar_min_m && p.mass_kg > 0.0) {
            return Err(invalid(source_name, "need sonar_max_m > sonar_min_m and mass_kg > 0"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../../assets/sim/humanoid_senses.toml"), "assets/sim/humanoid_senses.toml")
            .expect("the built-in humanoid sense parameters are valid")
    }
}

/// One cycle of what the body senses of itself.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BodySenses {
    pub joints: Vec<JointReading>,
    pub accelerometer: [f32; 3],
    pub gyroscope: [f32; 3],
    pub fsr: [f32; FOOT_SENSORS],
    pub battery: f32,
    pub sonar: [f32; 2],
}

/// A robot's proprioception, with the state its models carry between cycles.
#[derive(Clone, Debug)]
pub struct HumanoidProprioception {
    params: HumanoidSensesParams,
    temperatures: Vec<f64>,
    last: Option<(f64, f64, f64)>,
}

impl HumanoidProprioception {
    pub fn new(params: HumanoidSensesParams, joints: usize) -> Self {
        let temperatures = vec![params.ambient_c; joints];
        Self { params, temperatures, last: None }
    }

    /// The senses of `body` at `time` after `dt`, the other robots standing at `others`.
    pub fn sense(&mut self, body: &HumanoidSim, time: f64, dt: f64, others: &[Pose2], rng: &mut SimRng) -> BodySenses {
        let p = &self.params;
        let torso = body.torso();
        let (roll, pitch) = (torso.roll, torso.pitch);
        let joints = body
            .joints()
            .as_slice()
            .iter()
            .zip(body.targets())
            .zip(body.stiffness())
            .zip(&mut self.temperatures)
            .map(|(((&angle, &target), &stiffness), temperature)| {
                let current = if stiffness > 0.0 {
                    stiffness * (p.idle_current + p.current_per_rad * (target - angle).abs())
                } else {
                    0.0
                };
                *temperature += (p.heating_c_per_a_s * current - p.cooling_per_s * (*temperature - p.ambient_c)) * dt;
                JointReading {
                    position: angle,
                    stiffness: stiffness as f32,
                    current: current as f32,
                    temperature: *temperature as f32,
                }
            })
            .collect();
        let g = p.gravity;
        let noise = |rng: &mut SimRng, s: f64| rng.gaussian(s) as f32;
        // The specific force in the torso frame, as LoLA reports it: +g in z when upright.
        let accelerometer = [
            (-g * pitch.sin()) as f32 + noise(rng, p.accelerometer_noise),
            (g * roll.sin() * pitch.cos()) as f32 + noise(rng, p.accelerometer_noise),
            (g * roll.cos() * pitch.cos()) as f32 + noise(rng, p.accelerometer_noise),
        ];
        let (droll, dpitch) = match self.last {
            Some((t, r0, p0)) if time > t => ((roll - r0) / (time - t), (pitch - p0) / (time - t)),
            _ => (0.0, 0.0),
        };
        self.last = Some((time, roll, pitch));
        let gyroscope = [
            droll as f32 + noise(rng, p.gyroscope_noise),
            dpitch as f32 + noise(rng, p.gyroscope_noise),
            body.velocity().omega as f32 + noise(rng, p.gyroscope_noise),
        ];
        let mut fsr = [0.0f32; FOOT_SENSORS];
        if !body.fallen() {
            // A roll to the left (positive) puts the weight on the left foot.
            let left = (0.5 + p.load_shift_per_rad * roll / 2.0).clamp(0.0, 1.0);
            let per_sensor = |share: f64| (p.mass_kg * share / 4.0) as f32;
            fsr[..4].fill(per_sensor(left));
            fsr[4..].fill(per_sensor(1.0 - left));
        }
        let battery = (1.0 - p.battery_drain_per_s * time).clamp(0.0, 1.0) as f32;
        let pose = body.pose();
        let sonar = [1.0, -1.0].map(|side: f64| {
            let axis = wrap_angle(pose.heading + side * p.sonar_axis_offset);
            others
                .iter()
                .map(|o| o.position - pose.position)
                .filter(|d| wrap_angle(d.y.atan2(d.x) - axis).abs() <= p.sonar_half_cone)
                .map(|d| d.norm())
                .filter(|d| *d <= p.sonar_max_m)
                .fold(p.sonar_max_m, f64::min)
                .max(p.sonar_min_m) as f32
        });
        BodySenses { joints, accelerometer, gyroscope, fsr, battery, sonar }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::humanoid_sim::tests::robot;

    #[test]
    fn a_standing_robot_feels_gravity_its_weight_and_the_robot_ahead() {
        let body = robot(Pose2::new(0.0, 0.0, 0.0), 1);
        let params = HumanoidSensesParams::builtin();
        let mut senses = HumanoidProprioception::new(params.clone(), body.joints().as_slice().len());
        let mut rng = SimRng::seeded(1);
        let ahead_left = [Pose2::new(1.0, 0.3, 0.0)];
        let s = senses.sense(&body, 0.01, 0.01, &ahead_left, &mut rng);
        assert!((s.accelerometer[2] - 9.81).abs() < 0.3, "{:?}", s.accelerometer);
        let load: f32 = s.fsr.iter().sum();
        assert!((f64::from(load) - params.mass_kg).abs() < 1e-3, "{:?}", s.fsr);
        assert!((f64::from(s.sonar[0]) - 1.044).abs() < 0.01, "left sonar sees it: {:?}", s.sonar);
        assert!((f64::from(s.sonar[1]) - params.sonar_max_m).abs() < 1e-6, "the right one does not: {:?}", s.sonar);
        assert!(s.joints.iter().all(|j| j.stiffness == 1.0 && j.current > 0.0 && j.temperature >= 27.0));
        assert!(s.battery <= 1.0 && s.battery > 0.99);
    }

    #[test]
    fn bad_parameters_are_refused() {
        let text = include_str!("../../../../assets/sim/humanoid_senses.toml");
        assert!(HumanoidSensesParams::from_toml(&text.replace("mass_kg = 5.48", "mass_kg = -1"), "t").is_err());
        assert!(
            HumanoidSensesParams::from_toml(&text.replace("sonar_max_m = 2.55", "sonar_max_m = 0.1"), "t").is_err()
        );
    }
}
