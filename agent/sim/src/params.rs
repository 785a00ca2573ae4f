//! Simulator parameters, loaded from `assets/sim/*.toml`.

use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimParams {
    /// Physics integration step, s.
    pub physics_dt: f64,
    /// Period of sensor frames (the omni camera's frame rate), s.
    pub frame_period: f64,
    pub vision: VisionParams,
    pub heading: crate::sensors::heading_sensor::HeadingSensorParams,
    pub odometry: OdometryParams,
    pub body: BodyParams,
    pub referee: RefereeParams,
    pub opponents: OpponentParams,
    pub ball_flight: crate::world::ball_flight::BallFlightParams,
    /// The home robots' lob kicker, unknown to the agents (they use their kick tables).
    pub kicker: crate::world::kicker::KickerParams,
    /// Robots whose kicker differs from `kicker`: no two kickers are alike.
    #[serde(default, rename = "robot_kicker")]
    pub robot_kickers: Vec<RobotKicker>,
    pub goalkeeper_sensors: crate::sensors::goalkeeper_sensors::GoalkeeperSensorParams,
    pub lob_scenario: crate::scenarios::lob_scenario::LobScenarioParams,
    pub kidnap: crate::scenarios::kidnap::KidnapParams,
    /// Batteries, kicker capacitors and grabber arms (what the cursor shows).
    pub msl_body: crate::world::msl_body::MslBodyParams,
}

/// One home robot's own kicker: the exit speed it tends to and its exit angle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotKicker {
    pub robot: u8,
    pub max_speed: f64,
    pub elevation: f64,
}

impl SimParams {
    /// Home robot `robot`'s true kicker.
    pub fn kicker_of(&self, robot: u8) -> crate::world::kicker::KickerParams {
        let mut k = self.kicker.clone();
        if let Some(own) = self.robot_kickers.iter().find(|r| r.robot == robot) {
            k.max_speed = own.max_speed;
            k.elevation = own.elevation;
        }
        k
    }
}

/// The omni camera as seen by the agent: metric points on radial scanlines.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VisionParams {
    pub scanlines: usize,
    /// Points nearer than this are the robot's own body (masked out).
    pub min_range: f64,
    pub line_max_range: f64,
    pub obstacle_max_range: f64,
    pub ball_max_range: f64,
    /// Coefficients (a, b, c) of the distance noise σ(d) = a·d² + b·d + c, m
    /// (thesis eq. 4.3).
    pub noise_poly: [f64; 3],
    pub line_detection_probability: f64,
    /// Angular error of a line point's ray, rad.
    pub line_angle_noise_std: f64,
    /// Chance per scanline of a white point that lies on no line.
    pub line_false_positive_probability: f64,
    pub ball_detection_probability: f64,
    /// Chance per frame of a ball-coloured blob outside the field.
    pub ball_false_positive_probability: f64,
    /// Height of the mirror's viewpoint: an elevated ball projects onto the
    /// ground beyond where it is (thesis §4.3.3.4), m.
    pub camera_height: f64,
    /// The mirror does not see a ball whose bottom is higher than this, m.
    pub ball_max_height: f64,
}

impl VisionParams {
    /// Standard deviation of a vision measurement at distance `d`, m.
    pub fn sigma(&self, d: f64) -> f64 {
        let [a, b, c] = self.noise_poly;
        (a * d * d + b * d + c).max(0.0)
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OdometryParams {
    /// Relative standard deviation of wheel slip on each displacement.
    pub slip_std: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyParams {
    /// With no actuator command for this long the body stops, s.
    pub command_timeout: f64,
    /// Half-angle of the grabber mouth, rad.
    pub grabber_half_angle: f64,
    /// The ball is captured when its speed relative to the robot is below this, m/s.
    pub capture_speed: f64,
    pub max_kick_speed: f64,
    /// Battery drained per second of driving at full speed, fraction.
    pub battery_drain_per_s: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefereeParams {
    /// Time to take positions before a set piece, s.
    pub prepare_time: f64,
    /// Stop after a goal or out, s.
    pub stop_time: f64,
    /// A ball that nobody touches for this long in play is dropped, s.
    pub stuck_time: f64,
    /// Distance inside the line where an out ball is replaced, m.
    pub replace_inset: f64,
    /// A goal kick is taken this far in front of the goal line, m, and this far from the centre line of the field.
    pub goal_kick_spot: [f64; 2],
    /// Robots of both teams that close in on each other faster than this push, m/s: a foul by the faster one.
    pub foul_speed: f64,
    /// How long a robot that pushed is taken off the field, s.
    pub penalty_time: f64,
}

/// The simple opposing team built into the simulator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpponentParams {
    /// Fraction of the league speed limit they use.
    pub speed_fraction: f64,
    pub kick_speed: f64,
    /// They shoot when this close to the goal, m.
    pub shoot_distance: f64,
    /// Fraction of their shots that are lobs.
    pub lob_fraction: f64,
    /// Elevation of a lob, rad.
    pub lob_elevation: f64,
    /// A lob is aimed to cross the goal line with its bottom between these heights, m.
    pub lob_height: [f64; 2],
    /// At their set pieces the replacer passes so the ball arrives at the receiver at this speed, m/s.
    pub pass_arrival_speed: f64,
}

impl SimParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: SimParams = parse_toml(text, source_name)?;
        if !(p.physics_dt > 0.0 && p.frame_period >= p.physics_dt) {
            return Err(invalid(source_name, "need 0 < physics_dt <= frame_period"));
        }
        if p.vision.scanlines == 0 {
            return Err(invalid(source_name, "vision.scanlines must be at least 1"));
        }
        if p.body.command_timeout <= 0.0 {
            return Err(invalid(source_name, "body.command_timeout must be positive"));
        }
        if p.vision.ball_max_height >= p.vision.camera_height {
            return Err(invalid(source_name, "vision.ball_max_height must be below vision.camera_height"));
        }
        let bad_kicker = p
            .robot_kickers
            .iter()
            .find(|k| !(k.max_speed > 0.0 && k.elevation > 0.0 && k.elevation < std::f64::consts::FRAC_PI_2));
        if let Some(k) = bad_kicker {
            return Err(invalid(
                source_name,
                format!("robot_kicker of robot {} needs max_speed > 0 and 0 < elevation < π/2", k.robot),
            ));
        }
        let gk = &p.goalkeeper_sensors;
        if gk.frontal_camera.frame_period <= 0.0 || gk.depth_sensor.frame_period <= 0.0 {
            return Err(invalid(source_name, "goalkeeper_sensors frame periods must be positive"));
        }
        p.msl_body.validate(source_name)?;
        Ok(p)
    }
}
