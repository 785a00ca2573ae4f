//! Kick power estimation (thesis §6.1.5, Table 6.1).
//!
//! A lob kicked from the ground with exit speed V0 at elevation θ lands at
//! D = V0²·sin 2θ / g and peaks at H = V0²·sin²θ / 2g, so H/D = tan θ / 4:
//! a measured parabola gives θ = atan(4H/D) and V0 = √(D·g / sin 2θ). The
//! elevation belongs to the kicker's shape, so one θ (the mean over the
//! measured parabolas) serves a robot, and its kick table relates kicker
//! power setpoints to exit speeds. To kick a lob of distance D the robot
//! asks for V0 = √(D·g / sin 2θ), takes away the share k of its own speed
//! along the kick that the ball inherits, V_kick = V0 − k·V_robot·cos θ,
//! and interpolates the power linearly between the setpoints just below and
//! just above V_kick. k depends on the floor (1 on a floor with no friction).
//!
//! Heights are the ball's bottom above the ground, as in the simulator.

use crate::ball::ball_trajectory::GRAVITY;
use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::{Robot, Vec2};
use serde::{Deserialize, Serialize};

/// Parameters of the estimation, `assets/kick/kick_power.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KickPowerParams {
    /// Share k of the robot's speed along the kick that the ball inherits
    /// (the floor's: 1 with no friction, thesis §6.1.5).
    pub velocity_transfer: f64,
}

impl KickPowerParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: KickPowerParams = parse_toml(text, source_name)?;
        if !(p.velocity_transfer.is_finite() && (0.0..=1.0).contains(&p.velocity_transfer)) {
            return Err(invalid(source_name, "velocity_transfer must lie in [0, 1]"));
        }
        Ok(p)
    }
}

/// Exit elevation and speed of a lob.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LobShape {
    /// θ, rad.
    pub elevation: f64,
    /// V0, m/s.
    pub speed: f64,
}

/// A request the lob model cannot answer.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum KickPowerError {
    #[error("lob distance must be a positive finite number of metres, got {0}")]
    BadDistance(f64),
    #[error("lob height must be a positive finite number of metres, got {0}")]
    BadHeight(f64),
    #[error("elevation must lie strictly between 0 and 90°, got {0} rad")]
    BadElevation(f64),
    #[error("robot velocity must be finite")]
    BadRobotVelocity,
    #[error("a lob at {elevation} rad cannot pass {height} m high at {distance} m")]
    NoLobThrough { distance: f64, height: f64, elevation: f64 },
}

fn check_elevation(elevation: f64) -> Result<(), KickPowerError> {
    if elevation.is_finite() && elevation > 0.0 && elevation < std::f64::consts::FRAC_PI_2 {
        Ok(())
    } else {
        Err(KickPowerError::BadElevation(elevation))
    }
}

fn check_distance(distance: f64) -> Result<(), KickPowerError> {
    if distance.is_finite() && distance > 0.0 { Ok(()) } else { Err(KickPowerError::BadDistance(distance)) }
}

/// θ = atan(4H/D), V0 = √(D·g / sin 2θ) of the parabola of distance D and apex height H.
pub fn lob_shape(distance: f64, height: f64) -> Result<LobShape, KickPowerError> {
    check_distance(distance)?;
    if !(height.is_finite() && height > 0.0) {
        return Err(KickPowerError::BadHeight(height));
    }
    let elevation = (4.0 * height / distance).atan();
    Ok(LobShape { elevation, speed: lob_speed(distance, elevation)? })
}

/// V0 = √(D·g / sin 2θ): the exit speed that lands a lob at `distance`.
pub fn lob_speed(distance: f64, elevation: f64) -> Result<f64, KickPowerError> {
    check_distance(distance)?;
    check_elevation(elevation)?;
    Ok((distance * GRAVITY / (2.0 * elevation).sin()).sqrt())
}

/// D = V0²·sin 2θ / g.
pub fn lob_distance(speed: f64, elevation: f64) -> f64 {
    speed * speed * (2.0 * elevation).sin() / GRAVITY
}

/// H = V0²·sin²θ / 2g.
pub fn lob_height(speed: f64, elevation: f64) -> f64 {
    let s = elevation.sin();
    speed * speed * s * s / (2.0 * GRAVITY)
}

/// The lob distance D whose arc, kicked at `elevation`, is `height` high at
/// horizontal distance `x`: the arc is y = x·tan θ·(1 − x/D), so
/// D = x / (1 − h / (x·tan θ)). This turns "cross the goal line `x` away at
/// `height`" into the lob distance the table is asked for.
pub fn lob_distance_through(x: f64, height: f64, elevation: f64) -> Result<f64, KickPowerError> {
    check_distance(x)?;
    check_elevation(elevation)?;
    if !(height.is_finite() && height >= 0.0) {
        return Err(KickPowerError::BadHeight(height));
    }
    let rest = 1.0 - height / (x * elevation.tan());
    if rest <= 0.0 {
        return Err(KickPowerError::NoLobThrough { distance: x, height, elevation });
    }
    Ok(x / rest)
}

/// V_kick = V0 − k·V_robot·cos θ: the kicker speed once the share `transfer`
/// (k) of the robot's speed along the kick, `robot_speed`, is left to the
/// robot. Moving towards the target (positive) asks for less from the kicker.
pub fn compensated_kick_speed(lob_speed: f64, robot_speed: f64, elevation: f64, transfer: f64) -> f64 {
    lob_speed - transfer * robot_speed * elevation.cos()
}

/// The kicker speed V for a lob, kicked at `elevation` from a robot moving at
/// `robot_speed` along the kick, that passes `height` high at horizontal
/// distance `x`, when the ball inherits the share `transfer` of the robot's
/// speed. Unlike [`compensated_kick_speed`], which also takes the robot's
/// share out of the vertical speed and so flattens the arc, this keeps the
/// aimed point: with vx = V·cos θ + k·v and vz = V·sin θ, the height
/// h = vz·x/vx − g·x²/(2·vx²) is a quadratic in V whose positive root is
/// taken. At rest it is the speed of the lob through (x, h) of distance
/// [`lob_distance_through`].
pub fn kick_speed_through(
    x: f64,
    height: f64,
    elevation: f64,
    robot_speed: f64,
    transfer: f64,
) -> Result<f64, KickPowerError> {
    check_distance(x)?;
    check_elevation(elevation)?;
    if !(height.is_finite() && height >= 0.0) {
        return Err(KickPowerError::BadHeight(height));
    }
    if !robot_speed.is_finite() {
        return Err(KickPowerError::BadRobotVelocity);
    }
    let (s, c) = elevation.sin_cos();
    let b = transfer * robot_speed;
    let a2 = c * (height * c - s * x);
    let a1 = b * (2.0 * height * c - s * x);
    let a0 = height * b * b + GRAVITY * x * x / 2.0;
    let disc = a1 * a1 - 4.0 * a2 * a0;
    if a2 >= 0.0 || disc < 0.0 {
        return Err(KickPowerError::NoLobThrough { distance: x, height, elevation });
    }
    // a2 < 0 < a0: one root of each sign.
    Ok((-a1 - disc.sqrt()) / (2.0 * a2))
}

/// One setpoint of a kick table: a kicker power and the lob it gives from a
/// robot at rest (the mean of the trials measured at that power).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KickSetpoint {
    /// Kicker power command, in the kicker's own units.
    pub power: f64,
    /// Lob distance D, m.
    pub distance: f64,
    /// Apex height H of the ball's bottom, m.
    pub height: f64,
}

/// What a kick table file holds, `assets/kick/robot<N>.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct KickTableFile {
    robot: u8,
    elevation: f64,
    setpoint: Vec<KickSetpoint>,
}

/// Why a kick table is unusable.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum KickTableError {
    #[error("a kick table needs at least 2 setpoints to interpolate, got {0}")]
    TooFewSetpoints(usize),
    #[error("setpoint {index}: {field} is not a finite number")]
    NotFinite { index: usize, field: &'static str },
    #[error("setpoint {index}: {field} must be positive, got {value}")]
    NotPositive { index: usize, field: &'static str, value: f64 },
    #[error("setpoint {index}: power {power} does not rise above the previous setpoint's")]
    PowerNotIncreasing { index: usize, power: f64 },
    #[error(
        "setpoint {index}: distance {distance} m does not rise above the previous setpoint's: \
         power and exit speed must rise together"
    )]
    DistanceNotIncreasing { index: usize, distance: f64 },
    #[error("elevation must lie strictly between 0 and 90°, got {0} rad")]
    BadElevation(f64),
    #[error("no lob measurements")]
    NoMeasurements,
}

/// One robot's kick table: its exit elevation θ and the exit speed V0 of
/// each power setpoint, sorted by power.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KickTable {
    pub robot: u8,
    /// θ, rad: the mean over the measured parabolas.
    pub elevation: f64,
    pub setpoints: Vec<KickSetpoint>,
    /// V0 = √(D·g / sin 2θ) of each setpoint, with the table's θ, so that a
    /// setpoint's own distance maps back onto its power, m/s.
    pub speeds: Vec<f64>,
}

/// Where a requested kicker speed lies against the table's setpoints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Reach {
    /// Between the weakest and strongest setpoints: interpolated.
    Within,
    /// Weaker than the weakest setpoint: its power is used, the lob flies long.
    BelowTable,
    /// Stronger than the strongest setpoint: its power is used, the lob falls short.
    AboveTable,
}

/// The kick order for one lob.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct KickCommand {
    /// Kicker power, clamped to the table's range.
    pub power: f64,
    /// θ of the table, rad.
    pub elevation: f64,
    /// V0 for the wanted distance, m/s.
    pub lob_speed: f64,
    /// V_kick after the robot-speed compensation, m/s.
    pub kick_speed: f64,
    pub reach: Reach,
}

impl KickTable {
    /// A table from setpoints sorted by rising power, whose distances rise too.
    pub fn new(robot: u8, elevation: f64, setpoints: Vec<KickSetpoint>) -> Result<Self, KickTableError> {
        if !(elevation.is_finite() && elevation > 0.0 && elevation < std::f64::consts::FRAC_PI_2) {
            return Err(KickTableError::BadElevation(elevation));
        }
        if setpoints.len() < 2 {
            return Err(KickTableError::TooFewSetpoints(setpoints.len()));
        }
        for (index, s) in setpoints.iter().enumerate() {
            for (field, value) in [("power", s.power), ("distance", s.distance), ("height", s.height)] {
                if !value.is_finite() {
                    return Err(KickTableError::NotFinite { index, field });
                }
                if field != "power" && value <= 0.0 {
                    return Err(KickTableError::NotPositive { index, field, value });
                }
            }
            if index > 0 {
                let before = &setpoints[index - 1];
                if s.power <= before.power {
                    return Err(KickTableError::PowerNotIncreasing { index, power: s.power });
                }
                if s.distance <= before.distance {
                    return Err(KickTableError::DistanceNotIncreasing { index, distance: s.distance });
                }
            }
        }
        let sin2 = (2.0 * elevation).sin();
        let speeds = setpoints.iter().map(|s| (s.distance * GRAVITY / sin2).sqrt()).collect();
        Ok(Self { robot, elevation, setpoints, speeds })
    }

    /// Reads a table file; every problem names the file.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let f: KickTableFile = parse_toml(text, source_name)?;
        Self::new(f.robot, f.elevation, f.setpoint).map_err(|e| invalid(source_name, e.to_string()))
    }

    /// The table as a file that [`KickTable::from_toml`] reads back.
    pub fn to_toml(&self) -> String {
        let file = KickTableFile { robot: self.robot, elevation: self.elevation, setpoint: self.setpoints.clone() };
        let body = toml::to_string(&file).unwrap_or_default();
        format!(
            "# Kick table of robot {} (thesis §6.1.5): power setpoints and the mean lob each\n\
             # gave, measured by the laser lob analyzer; elevation is the mean exit angle, rad.\n{body}",
            self.robot
        )
    }

    /// Exit speed at `power`, linear between setpoints and clamped at the ends, m/s.
    pub fn speed_at(&self, power: f64) -> f64 {
        let p: Vec<f64> = self.setpoints.iter().map(|s| s.power).collect();
        interpolate(&p, &self.speeds, power).0
    }

    /// The power for kicker speed `kick_speed`: linear between the setpoints
    /// just below and just above it, clamped (and flagged) outside them.
    pub fn power_for_speed(&self, kick_speed: f64) -> (f64, Reach) {
        let p: Vec<f64> = self.setpoints.iter().map(|s| s.power).collect();
        interpolate(&self.speeds, &p, kick_speed)
    }

    /// The kick order for a lob of `distance` from a robot moving at
    /// `robot_velocity`: its forward component is the speed along the kick.
    pub fn command(
        &self,
        distance: f64,
        robot_velocity: Vec2<Robot>,
        params: &KickPowerParams,
    ) -> Result<KickCommand, KickPowerError> {
        if !(robot_velocity.x.is_finite() && robot_velocity.y.is_finite()) {
            return Err(KickPowerError::BadRobotVelocity);
        }
        let v0 = lob_speed(distance, self.elevation)?;
        let kick_speed = compensated_kick_speed(v0, robot_velocity.x, self.elevation, params.velocity_transfer);
        let (power, reach) = self.power_for_speed(kick_speed);
        Ok(KickCommand { power, elevation: self.elevation, lob_speed: v0, kick_speed, reach })
    }

    /// The kick order for a lob through `height` at horizontal distance `x`
    /// from a robot moving at `robot_velocity`, by [`kick_speed_through`].
    /// `lob_speed` is that of the same lob from a robot at rest.
    pub fn command_through(
        &self,
        x: f64,
        height: f64,
        robot_velocity: Vec2<Robot>,
        params: &KickPowerParams,
    ) -> Result<KickCommand, KickPowerError> {
        if !(robot_velocity.x.is_finite() && robot_velocity.y.is_finite()) {
            return Err(KickPowerError::BadRobotVelocity);
        }
        let v0 = kick_speed_through(x, height, self.elevation, 0.0, 0.0)?;
        let kick_speed = kick_speed_through(x, height, self.elevation, robot_velocity.x, params.velocity_transfer)?;
        let (power, reach) = self.power_for_speed(kick_speed);
        Ok(KickCommand { power, elevation: self.elevation, lob_speed: v0, kick_speed, reach })
    }
}

/// y at `x` on the polyline through (xs, ys), xs strictly rising; clamped
/// to the end values outside.
fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> (f64, Reach) {
    let last = xs.len() - 1;
    if x.is_nan() || x < xs[0] {
        return (ys[0], Reach::BelowTable);
    }
    if x > xs[last] {
        return (ys[last], Reach::AboveTable);
    }
    let i = xs.partition_point(|&v| v <= x).clamp(1, last);
    let t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
    (ys[i - 1] + t * (ys[i] - ys[i - 1]), Reach::Within)
}

/// What a robot knows of its kicker: its kick table and how the floor
/// passes its speed on, from `assets/kick/`.
#[derive(Clone, Debug, PartialEq)]
pub struct KickModel {
    pub table: KickTable,
    pub power: KickPowerParams,
}

pub const BUILTIN_KICK_POWER: &str = include_str!("../../../assets/kick/kick_power.toml");
/// The shipped kick tables, one per MSL robot, measured in the simulator.
pub const BUILTIN_KICK_TABLES: [(&str, &str); 5] = [
    ("assets/kick/robot1.toml", include_str!("../../../assets/kick/robot1.toml")),
    ("assets/kick/robot2.toml", include_str!("../../../assets/kick/robot2.toml")),
    ("assets/kick/robot3.toml", include_str!("../../../assets/kick/robot3.toml")),
    ("assets/kick/robot4.toml", include_str!("../../../assets/kick/robot4.toml")),
    ("assets/kick/robot5.toml", include_str!("../../../assets/kick/robot5.toml")),
];

/// Every robot's kick table and the floor they share: each robot kicks
/// through its own table (§6.1.5, "a kick table per robot").
#[derive(Clone, Debug, PartialEq)]
pub struct KickModels {
    pub tables: Vec<KickTable>,
    pub power: KickPowerParams,
}

impl KickModels {
    /// The shipped tables and floor.
    pub fn builtin() -> Self {
        KickModels {
            tables: BUILTIN_KICK_TABLES
                .iter()
                .map(|(name, text)| KickTable::from_toml(text, name).expect("the built-in kick tables are valid"))
                .collect(),
            power: KickPowerParams::from_toml(BUILTIN_KICK_POWER, "assets/kick/kick_power.toml")
                .expect("the built-in kick power file is valid"),
        }
    }

    /// Robot `robot`'s model; a robot without a table of its own borrows the
    /// first one (better a neighbour's table than no lob at all).
    pub fn for_robot(&self, robot: crate::worldstate::RobotId) -> Option<KickModel> {
        let table = self.tables.iter().find(|t| t.robot == robot).or(self.tables.first())?;
        Some(KickModel { table: table.clone(), power: self.power.clone() })
    }
}

impl KickModel {
    /// Robot 2's shipped table and the floor.
    pub fn builtin() -> Self {
        KickModels::builtin().for_robot(2).expect("robot 2 has a built-in table")
    }

    /// The thesis' shot: the lob distance whose parabola passes `height` at
    /// `x` (the goal line), then V_kick = V0 − k·V_robot·cos θ and the
    /// table's power for it.
    pub fn shot(&self, x: f64, height: f64, robot_velocity: Vec2<Robot>) -> Result<KickCommand, KickPowerError> {
        let distance = lob_distance_through(x, height, self.table.elevation)?;
        self.table.command(distance, robot_velocity, &self.power)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn kick_power_params() -> KickPowerParams {
        KickPowerParams::from_toml(include_str!("../../../assets/kick/kick_power.toml"), "kick_power.toml").unwrap()
    }

    fn table() -> KickTable {
        // θ = 45°: sin 2θ = 1, so V0² = D·g.
        let s = |power, distance| KickSetpoint { power, distance, height: distance / 4.0 };
        KickTable::new(2, std::f64::consts::FRAC_PI_4, vec![s(20.0, 2.0), s(40.0, 5.0), s(60.0, 9.0)]).unwrap()
    }

    #[test]
    fn the_builtin_model_shoots_farther_for_a_farther_goal() {
        let m = KickModel::builtin();
        let near = m.shot(3.0, 0.45, Vec2::zero()).unwrap();
        let far = m.shot(6.0, 0.45, Vec2::zero()).unwrap();
        assert!(far.power > near.power, "{near:?} {far:?}");
        // Running at the goal, the ball inherits speed: less power.
        let running = m.shot(6.0, 0.45, Vec2::new(2.0, 0.0)).unwrap();
        assert!(running.power < far.power);
    }

    #[test]
    fn each_robot_shoots_through_its_own_table() {
        let models = KickModels::builtin();
        let robots: Vec<u8> = models.tables.iter().map(|t| t.robot).collect();
        assert_eq!(robots, [1, 2, 3, 4, 5]);
        let (weak, strong) = (models.for_robot(5).unwrap(), models.for_robot(4).unwrap());
        assert_eq!((weak.table.robot, strong.table.robot), (5, 4));
        // Robot 5's kicker is the weakest: the same shot needs more power.
        let power = |m: &KickModel| m.shot(6.0, 0.45, Vec2::zero()).unwrap().power;
        assert!(power(&weak) > power(&strong), "{} vs {}", power(&weak), power(&strong));
        // A robot without a table of its own borrows the first.
        assert_eq!(models.for_robot(9).unwrap().table.robot, 1);
        assert!(KickModels { tables: Vec::new(), ..models }.for_robot(1).is_none());
    }

    #[test]
    fn the_lob_model_pins_known_values() {
        // A 45° lob: H/D = tan(45°)/4, V0 = √(D·g).
        let shape = lob_shape(8.0, 2.0).unwrap();
        assert!((shape.elevation - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
        assert!((shape.speed - (8.0 * GRAVITY).sqrt()).abs() < 1e-12);
        // θ = atan(2/3) = 33.69°; sin 2θ = 2·tan θ / (1 + tan² θ) = 12/13, so
        // V0 = √(6·9.81·13/12) = 7.98530 m/s.
        let shape = lob_shape(6.0, 1.0).unwrap();
        assert!((shape.elevation.to_degrees() - 33.690_067_5).abs() < 1e-6, "{shape:?}");
        assert!((shape.speed - (6.0 * GRAVITY * 13.0 / 12.0).sqrt()).abs() < 1e-12, "{shape:?}");
        assert!((shape.speed - 7.985_30).abs() < 1e-5, "{shape:?}");
        // The forward formulas invert it.
        assert!((lob_distance(shape.speed, shape.elevation) - 6.0).abs() < 1e-12);
        assert!((lob_height(shape.speed, shape.elevation) - 1.0).abs() < 1e-12);
        assert!(matches!(lob_shape(-1.0, 1.0), Err(KickPowerError::BadDistance(_))));
        assert!(matches!(lob_shape(5.0, f64::NAN), Err(KickPowerError::BadHeight(_))));
        assert!(matches!(lob_speed(5.0, 0.0), Err(KickPowerError::BadElevation(_))));
    }

    #[test]
    fn the_lob_through_a_point_passes_it() {
        let (x, h, theta) = (6.0, 0.5, 0.6);
        let d = lob_distance_through(x, h, theta).unwrap();
        let height_at_x = x * theta.tan() * (1.0 - x / d);
        assert!((height_at_x - h).abs() < 1e-12);
        assert!(d > x);
        assert!(matches!(lob_distance_through(1.0, 2.0, 0.6), Err(KickPowerError::NoLobThrough { .. })));
    }

    #[test]
    fn the_kick_through_a_point_passes_it_from_a_moving_robot() {
        let (x, h, theta, k) = (6.0, 0.45, 0.6, 0.7);
        let at_rest = kick_speed_through(x, h, theta, 0.0, k).unwrap();
        let d = lob_distance_through(x, h, theta).unwrap();
        assert!((at_rest - lob_speed(d, theta).unwrap()).abs() < 1e-9);
        for robot in [-1.0, 0.5, 2.0] {
            let v = kick_speed_through(x, h, theta, robot, k).unwrap();
            let (vx, vz) = (v * theta.cos() + k * robot, v * theta.sin());
            let t = x / vx;
            assert!((vz * t - 0.5 * GRAVITY * t * t - h).abs() < 1e-9, "{robot}");
            assert_eq!(v < at_rest, robot > 0.0);
        }
        assert!(kick_speed_through(1.0, 2.0, 0.6, 0.0, k).is_err());
        let t = table();
        let params = KickPowerParams { velocity_transfer: k };
        let cmd = t.command_through(x, h, Vec2::new(1.0, 0.0), &params).unwrap();
        assert_eq!(cmd.kick_speed, kick_speed_through(x, h, t.elevation, 1.0, k).unwrap());
        assert!(cmd.power < t.command_through(x, h, Vec2::zero(), &params).unwrap().power);
    }

    #[test]
    fn interpolates_between_setpoints_and_clamps_outside() {
        let t = table();
        let g = GRAVITY;
        assert!((t.speeds[1] - (5.0 * g).sqrt()).abs() < 1e-12);
        // Half-way in speed between the 2nd and 3rd setpoints is half-way in power.
        let v = (t.speeds[1] + t.speeds[2]) / 2.0;
        assert_eq!(t.power_for_speed(v), (50.0, Reach::Within));
        assert_eq!(t.power_for_speed(t.speeds[0]), (20.0, Reach::Within));
        assert_eq!(t.power_for_speed(t.speeds[2]), (60.0, Reach::Within));
        assert_eq!(t.power_for_speed(0.5), (20.0, Reach::BelowTable));
        assert_eq!(t.power_for_speed(100.0), (60.0, Reach::AboveTable));
        assert_eq!(t.power_for_speed(f64::NAN).1, Reach::BelowTable);
        // A setpoint's own distance, asked at rest, gives its own power.
        let cmd = t.command(5.0, Vec2::zero(), &KickPowerParams { velocity_transfer: 0.7 }).unwrap();
        assert!((cmd.power - 40.0).abs() < 1e-9 && cmd.reach == Reach::Within, "{cmd:?}");
        assert!((t.speed_at(50.0) - v).abs() < 1e-12);
    }

    #[test]
    fn moving_forward_asks_for_less_power_and_backwards_for_more() {
        let t = table();
        let params = KickPowerParams { velocity_transfer: 0.5 };
        let at_rest = t.command(5.0, Vec2::zero(), &params).unwrap();
        let forward = t.command(5.0, Vec2::new(1.0, 0.0), &params).unwrap();
        let backward = t.command(5.0, Vec2::new(-1.0, 0.0), &params).unwrap();
        let sideways = t.command(5.0, Vec2::new(0.0, 2.0), &params).unwrap();
        assert!(forward.power < at_rest.power && backward.power > at_rest.power);
        assert_eq!(sideways.power, at_rest.power);
        let expected = at_rest.lob_speed - 0.5 * 1.0 * std::f64::consts::FRAC_PI_4.cos();
        assert!((forward.kick_speed - expected).abs() < 1e-12);
        // No transfer, no compensation.
        let none = t.command(5.0, Vec2::new(1.0, 0.0), &KickPowerParams { velocity_transfer: 0.0 }).unwrap();
        assert_eq!(none.power, at_rest.power);
        assert!(t.command(5.0, Vec2::new(f64::NAN, 0.0), &params).is_err());
    }

    #[test]
    fn bad_tables_get_clear_errors() {
        let s = |power, distance| KickSetpoint { power, distance, height: 1.0 };
        let e = |v| KickTable::new(1, 0.6, v).unwrap_err();
        assert_eq!(e(vec![s(10.0, 2.0)]), KickTableError::TooFewSetpoints(1));
        assert_eq!(e(vec![]), KickTableError::TooFewSetpoints(0));
        assert_eq!(e(vec![s(20.0, 2.0), s(10.0, 3.0)]), KickTableError::PowerNotIncreasing { index: 1, power: 10.0 });
        assert_eq!(
            e(vec![s(10.0, 3.0), s(20.0, 2.0)]),
            KickTableError::DistanceNotIncreasing { index: 1, distance: 2.0 }
        );
        assert_eq!(e(vec![s(10.0, f64::NAN), s(20.0, 2.0)]), KickTableError::NotFinite { index: 0, field: "distance" });
        assert!(matches!(e(vec![s(10.0, -1.0), s(20.0, 2.0)]), KickTableError::NotPositive { index: 0, .. }));
        assert_eq!(KickTable::new(1, 2.0, vec![s(1.0, 1.0), s(2.0, 2.0)]), Err(KickTableError::BadElevation(2.0)));
    }

    #[test]
    fn a_table_round_trips_through_toml_and_file_errors_name_the_file() {
        let t = table();
        let text = t.to_toml();
        assert_eq!(KickTable::from_toml(&text, "robot2.toml").unwrap(), t);
        let bad = text.replace("power = 40.0", "power = 10.0");
        let err = KickTable::from_toml(&bad, "robot2.toml").unwrap_err();
        assert!(err.to_string().starts_with("robot2.toml") && err.message.contains("power"), "{err}");
        let unknown = format!("{text}\nspeed = 3.0\n");
        assert!(KickTable::from_toml(&unknown, "robot2.toml").is_err());
        let shipped = KickTable::from_toml(include_str!("../../../assets/kick/robot2.toml"), "robot2.toml").unwrap();
        assert!(shipped.setpoints.len() >= 2);
        assert!(kick_power_params().velocity_transfer > 0.0);
    }
}
