//! The simulated NAO humanoid (thesis §5.1, DESIGN.md "NAO-like humanoids"):
//! the joints of the body model with target angles and a stiffness in [0, 1]
//! (at 0 a joint is passive and only an external push moves it), an
//! omnidirectional walk commanded by x, y, θ fractions and a step frequency,
//! with the torso swaying with the gait and an IMU that reports it with
//! noise; a moving head with speed limits; falls from pushes and collisions
//! and a get-up of a few seconds; and two cameras whose true calibration (the
//! hidden offsets of [`crate::scenarios::camera_calibration_scenario::hidden_calibration`])
//! the agent does not know. Parameters: `assets/sim/humanoid.toml`.

use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::frames::{Pose2, Twist2, Vec2};
use touchline_agent::humanoid::body_model::{BodyModel, CameraId, JointId};
use touchline_agent::humanoid::camera_pose::{CameraPose, CameraPoseInput, ImuAngles, extract_camera_pose};
use touchline_agent::humanoid::kinematics::{JointAngles, forward_kinematics};
use touchline_agent::humanoid::projection::{CameraCalibration, CameraConfig, CameraParams, Projector};
use touchline_agent::math::rng::SimRng;
use touchline_agent::motion::walk_primitives::WalkCommand;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanoidWalkParams {
    pub max_forward: f64,
    pub max_lateral: f64,
    pub max_turn: f64,
    pub min_step_frequency: f64,
    pub max_step_frequency: f64,
    pub acceleration: f64,
    pub angular_acceleration: f64,
    pub sway_roll: f64,
    pub sway_pitch: f64,
    pub forward_lean: f64,
    pub odometry_bias: f64,
    pub odometry_noise: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanoidJointParams {
    pub max_speed: f64,
    pub max_head_yaw_speed: f64,
    pub max_head_pitch_speed: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanoidImuParams {
    pub noise: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanoidFallParams {
    pub push_threshold: f64,
    pub random_push_rate: f64,
    pub max_push: f64,
    pub collision_speed: f64,
    pub collision_fall_probability: f64,
    pub lie_time: f64,
    pub get_up_time: f64,
    pub fall_displacement: f64,
    pub fall_turn: f64,
}

/// `assets/sim/humanoid.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanoidSimParams {
    pub walk: HumanoidWalkParams,
    pub joints: HumanoidJointParams,
    pub imu: HumanoidImuParams,
    pub fall: HumanoidFallParams,
}

impl HumanoidSimParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        let w = &p.walk;
        let f = &p.fall;
        let positive = [
            ("walk.max_forward", w.max_forward),
            ("walk.max_lateral", w.max_lateral),
            ("walk.max_turn", w.max_turn),
            ("walk.min_step_frequency", w.min_step_frequency),
            ("walk.acceleration", w.acceleration),
            ("walk.angular_acceleration", w.angular_acceleration),
            ("joints.max_speed", p.joints.max_speed),
            ("joints.max_head_yaw_speed", p.joints.max_head_yaw_speed),
            ("joints.max_head_pitch_speed", p.joints.max_head_pitch_speed),
            ("fall.push_threshold", f.push_threshold),
            ("fall.get_up_time", f.get_up_time),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(source_name, format!("{name} must be positive, got {v}")));
            }
        }
        let non_negative = [
            ("walk.sway_roll", w.sway_roll),
            ("walk.sway_pitch", w.sway_pitch),
            ("walk.forward_lean", w.forward_lean),
            ("walk.odometry_bias", w.odometry_bias),
            ("walk.odometry_noise", w.odometry_noise),
            ("imu.noise", p.imu.noise),
            ("fall.random_push_rate", f.random_push_rate),
            ("fall.max_push", f.max_push),
            ("fall.collision_speed", f.collision_speed),
            ("fall.lie_time", f.lie_time),
            ("fall.fall_displacement", f.fall_displacement),
            ("fall.fall_turn", f.fall_turn),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(source_name, format!("{name} must be >= 0, got {v}")));
            }
        }
        if w.max_step_frequency < w.min_step_frequency {
            return Err(invalid(source_name, "walk.max_step_frequency must be >= walk.min_step_frequency"));
        }
        if !(0.0..=1.0).contains(&f.collision_fall_probability) {
            return Err(invalid(source_name, "fall.collision_fall_probability must be in [0, 1]"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../../assets/sim/humanoid.toml"), "assets/sim/humanoid.toml")
            .expect("the built-in humanoid parameters are valid")
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HumanoidSimError {
    #[error("no joint named {0:?} in the body model")]
    UnknownJoint(String),
    #[error("joint {joint}: target {angle} rad is outside its limits [{min}, {max}]")]
    OutOfLimits { joint: String, angle: f64, min: f64, max: f64 },
    #[error("stiffness must be in [0, 1], got {0}")]
    Stiffness(f64),
    #[error("walk command must be finite: {0:?}")]
    Walk(WalkCommand),
    #[error("the body model has no {0} joint")]
    MissingHead(&'static str),
    #[error("the true camera parameters are invalid: {0}")]
    Cameras(String),
}

/// Standing (and walking), lying after a fall, or getting up.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum BodyState {
    Standing,
    Lying { until: f64 },
    GettingUp { until: f64 },
}

/// One simulated NAO: its true body, pose on the field and cameras.
#[derive(Clone, Debug)]
pub struct HumanoidSim {
    params: HumanoidSimParams,
    model: BodyModel,
    joints: JointAngles,
    targets: Vec<f64>,
    stiffness: Vec<f64>,
    head_yaw: JointId,
    head_pitch: JointId,
    pose: Pose2,
    /// Actual velocity, robot frame.
    velocity: Twist2,
    command: WalkCommand,
    /// Gait phase, rad: 2π per step.
    phase: f64,
    roll: f64,
    pitch: f64,
    state: BodyState,
    time: f64,
    falls: usize,
    odometry_bias: f64,
    odometry: Twist2,
    cameras: CameraParams,
    projectors: [Projector; 2],
}

impl HumanoidSim {
    /// A standing robot at `pose` whose cameras have the nominal intrinsics
    /// and the `hidden` calibration; `rng` draws its odometry slip.
    pub fn new(
        params: HumanoidSimParams,
        model: BodyModel,
        nominal: &CameraParams,
        hidden: [CameraCalibration; 2],
        pose: Pose2,
        rng: &mut SimRng,
    ) -> Result<Self, HumanoidSimError> {
        let head_yaw = model.joint_id("HeadYaw").ok_or(HumanoidSimError::MissingHead("HeadYaw"))?;
        let head_pitch = model.joint_id("HeadPitch").ok_or(HumanoidSimError::MissingHead("HeadPitch"))?;
        let mut cameras = nominal.clone();
        for (camera, calibration) in CameraId::ALL.into_iter().zip(hidden) {
            cameras.camera_mut(camera).calibration = calibration;
        }
        cameras.validate().map_err(HumanoidSimError::Cameras)?;
        let projectors = CameraId::ALL.map(|c| Projector::new(cameras.camera(c)));
        let n = model.joints().len();
        let odometry_bias = rng.range(-params.walk.odometry_bias, params.walk.odometry_bias);
        Ok(Self {
            joints: JointAngles::zeros(&model),
            targets: vec![0.0; n],
            stiffness: vec![1.0; n],
            head_yaw,
            head_pitch,
            model,
            params,
            pose,
            velocity: Twist2::ZERO,
            command: WalkCommand::STAND,
            phase: 0.0,
            roll: 0.0,
            pitch: 0.0,
            state: BodyState::Standing,
            time: 0.0,
            falls: 0,
            odometry_bias,
            odometry: Twist2::ZERO,
            cameras,
            projectors,
        })
    }

    pub fn params(&self) -> &HumanoidSimParams {
        &self.params
    }
    pub fn model(&self) -> &BodyModel {
        &self.model
    }
    /// True pose on the field.
    pub fn pose(&self) -> Pose2 {
        self.pose
    }
    /// Teleports the robot (a referee's penalty, a kidnap); it keeps standing.
    pub fn set_pose(&mut self, pose: Pose2) {
        self.pose = pose;
        self.velocity = Twist2::ZERO;
    }
    /// Moves the robot without stopping it (pushed aside in a collision).
    pub fn set_pose_keep_motion(&mut self, pose: Pose2) {
        self.pose = pose;
    }
    /// Actual velocity, robot frame.
    pub fn velocity(&self) -> Twist2 {
        self.velocity
    }
    pub fn joints(&self) -> &JointAngles {
        &self.joints
    }
    /// Each joint's target, rad, body-model order (what the actuators report).
    pub fn targets(&self) -> &[f64] {
        &self.targets
    }
    /// Each joint's stiffness, 0..1, body-model order.
    pub fn stiffness(&self) -> &[f64] {
        &self.stiffness
    }
    pub fn state(&self) -> BodyState {
        self.state
    }
    /// Lying or getting up: what the robot's fall detector reports.
    pub fn fallen(&self) -> bool {
        self.state != BodyState::Standing
    }
    pub fn falls(&self) -> usize {
        self.falls
    }
    /// The true torso roll and pitch.
    pub fn torso(&self) -> ImuAngles {
        ImuAngles { roll: self.roll, pitch: self.pitch }
    }
    /// The true camera parameters, hidden calibration included.
    pub fn true_cameras(&self) -> &CameraParams {
        &self.cameras
    }
    pub fn projector(&self, camera: CameraId) -> &Projector {
        &self.projectors[match camera {
            CameraId::Top => 0,
            CameraId::Bottom => 1,
        }]
    }
    pub fn true_camera(&self, camera: CameraId) -> &CameraConfig {
        self.cameras.camera(camera)
    }

    fn joint(&self, name: &str) -> Result<JointId, HumanoidSimError> {
        self.model.joint_id(name).ok_or_else(|| HumanoidSimError::UnknownJoint(name.to_string()))
    }

    /// Drives joint `name` towards `target` with `stiffness` (0 leaves it passive).
    pub fn set_joint(&mut self, name: &str, target: f64, stiffness: f64) -> Result<(), HumanoidSimError> {
        let id = self.joint(name)?;
        let j = &self.model.joints()[id.index()];
        if !(target.is_finite() && (j.min..=j.max).contains(&target)) {
            return Err(HumanoidSimError::OutOfLimits { joint: j.name.clone(), angle: target, min: j.min, max: j.max });
        }
        if !(0.0..=1.0).contains(&stiffness) {
            return Err(HumanoidSimError::Stiffness(stiffness));
        }
        self.targets[id.index()] = target;
        self.stiffness[id.index()] = stiffness;
        Ok(())
    }

    /// Every joint driven at once, model order: targets clamped to their
    /// limits, stiffness to 0…1; a non-finite target leaves its joint as it was.
    pub fn drive_all(&mut self, drives: &[touchline_agent::humanoid::joint_control::JointDrive]) {
        for ((j, d), (target, stiffness)) in
            self.model.joints().iter().zip(drives).zip(self.targets.iter_mut().zip(self.stiffness.iter_mut()))
        {
            if d.target.is_finite() && d.stiffness.is_finite() {
                *target = d.target.clamp(j.min, j.max);
                *stiffness = d.stiffness.clamp(0.0, 1.0);
            }
        }
    }

    /// Every joint held where it is now, at `stiffness` (0: soft).
    pub fn hold_all(&mut self, stiffness: f64) {
        let s = if stiffness.is_finite() { stiffness.clamp(0.0, 1.0) } else { 0.0 };
        for ((j, &angle), (target, stiffness)) in self
            .model
            .joints()
            .iter()
            .zip(self.joints.as_slice())
            .zip(self.targets.iter_mut().zip(self.stiffness.iter_mut()))
        {
            *target = angle.clamp(j.min, j.max);
            *stiffness = s;
        }
    }

    /// Both head joints' targets, clamped to their limits, at `stiffness`.
    pub fn set_head(&mut self, yaw: f64, pitch: f64, stiffness: f64) -> Result<(), HumanoidSimError> {
        let clamp = |id: JointId, v: f64| {
            let j = &self.model.joints()[id.index()];
            if v.is_finite() { v.clamp(j.min, j.max) } else { 0.0 }
        };
        let (yaw, pitch) = (clamp(self.head_yaw, yaw), clamp(self.head_pitch, pitch));
        self.set_joint("HeadYaw", yaw, stiffness)?;
        self.set_joint("HeadPitch", pitch, stiffness)
    }

    /// An external hand moves joint `name` to `angle` (within its limits). A
    /// stiff joint then returns to its target; a passive one stays there.
    pub fn push_joint(&mut self, name: &str, angle: f64) -> Result<(), HumanoidSimError> {
        let id = self.joint(name)?;
        let j = &self.model.joints()[id.index()];
        if !angle.is_finite() {
            return Err(HumanoidSimError::OutOfLimits { joint: j.name.clone(), angle, min: j.min, max: j.max });
        }
        let (min, max) = (j.min, j.max);
        let mut angles = self.joints.as_slice().to_vec();
        angles[id.index()] = angle.clamp(min, max);
        self.joints = JointAngles::from_vec(&self.model, angles).expect("same joint count");
        Ok(())
    }

    /// The walk request of this cycle.
    pub fn command_walk(&mut self, command: WalkCommand) -> Result<(), HumanoidSimError> {
        let finite = [command.x, command.y, command.theta, command.step_frequency].iter().all(|v| v.is_finite());
        if !finite {
            return Err(HumanoidSimError::Walk(command));
        }
        self.command = command;
        Ok(())
    }

    /// A push giving the torso `speed` m/s: above the threshold the robot falls.
    pub fn push(&mut self, speed: f64, rng: &mut SimRng) -> bool {
        if self.state == BodyState::Standing && speed > self.params.fall.push_threshold {
            self.fall(rng);
            true
        } else {
            false
        }
    }

    /// A collision at `closing_speed` with another robot: it may fall.
    pub fn collide(&mut self, closing_speed: f64, rng: &mut SimRng) -> bool {
        let f = &self.params.fall;
        if self.state == BodyState::Standing
            && closing_speed > f.collision_speed
            && rng.chance(f.collision_fall_probability)
        {
            self.fall(rng);
            true
        } else {
            false
        }
    }

    fn fall(&mut self, rng: &mut SimRng) {
        let f = &self.params.fall;
        let throw = Vec2::from_angle(rng.range(-std::f64::consts::PI, std::f64::consts::PI))
            * rng.range(0.0, f.fall_displacement);
        let turn = rng.range(-f.fall_turn, f.fall_turn);
        self.pose = Pose2 { position: self.pose.position + throw, heading: self.pose.heading }.moved_by(Twist2 {
            vx: 0.0,
            vy: 0.0,
            omega: turn,
        });
        self.velocity = Twist2::ZERO;
        self.phase = 0.0;
        self.state = BodyState::Lying { until: self.time + f.lie_time };
        self.falls += 1;
    }

    /// The walk engine's odometry since the last call, robot frame (with slip).
    pub fn take_odometry(&mut self) -> Twist2 {
        std::mem::take(&mut self.odometry)
    }

    /// What the inertial unit reports this cycle.
    pub fn imu(&self, rng: &mut SimRng) -> ImuAngles {
        let s = self.params.imu.noise;
        ImuAngles { roll: self.roll + rng.gaussian(s), pitch: self.pitch + rng.gaussian(s) }
    }

    /// The camera's true pose relative to the ground; None while fallen.
    pub fn true_camera_pose(&self, camera: CameraId) -> Option<CameraPose> {
        if self.fallen() {
            return None;
        }
        let body = forward_kinematics(&self.model, &self.joints).ok()?;
        let calibration = self.cameras.camera(camera).calibration;
        extract_camera_pose(CameraPoseInput {
            model: &self.model,
            body: &body,
            camera,
            calibration: &calibration,
            imu: self.torso(),
        })
        .ok()
    }

    /// Advances the body by `dt` seconds.
    pub fn step(&mut self, dt: f64, rng: &mut SimRng) {
        self.time += dt;
        match self.state {
            BodyState::Lying { until } if self.time >= until => {
                self.state = BodyState::GettingUp { until: self.time + self.params.fall.get_up_time };
            }
            BodyState::GettingUp { until } if self.time >= until => self.state = BodyState::Standing,
            _ => {}
        }
        let f = &self.params.fall;
        if self.state == BodyState::Standing && rng.chance(f.random_push_rate * dt) {
            let size = rng.range(0.0, f.max_push);
            self.push(size, rng);
        }
        self.step_joints(dt);
        self.step_walk(dt, rng);
    }

    fn step_joints(&mut self, dt: f64) {
        let jp = &self.params.joints;
        let mut angles = self.joints.as_slice().to_vec();
        for (i, a) in angles.iter_mut().enumerate() {
            let s = self.stiffness[i];
            if s <= 0.0 {
                continue; // passive: only an external push moves it
            }
            let limit = if i == self.head_yaw.index() {
                jp.max_head_yaw_speed
            } else if i == self.head_pitch.index() {
                jp.max_head_pitch_speed
            } else {
                jp.max_speed
            };
            let step = s * limit * dt;
            *a += (self.targets[i] - *a).clamp(-step, step);
        }
        self.joints = JointAngles::from_vec(&self.model, angles).expect("same joint count");
    }

    fn step_walk(&mut self, dt: f64, rng: &mut SimRng) {
        let w = &self.params.walk;
        let walking = self.state == BodyState::Standing && self.command.step_frequency > 0.0;
        let target = if walking {
            Twist2 {
                vx: self.command.x.clamp(-1.0, 1.0) * w.max_forward,
                vy: self.command.y.clamp(-1.0, 1.0) * w.max_lateral,
                omega: self.command.theta.clamp(-1.0, 1.0) * w.max_turn,
            }
        } else {
            Twist2::ZERO
        };
        if self.state != BodyState::Standing {
            self.velocity = Twist2::ZERO;
        }
        let approach = |v: f64, t: f64, a: f64| v + (t - v).clamp(-a * dt, a * dt);
        self.velocity = Twist2 {
            vx: approach(self.velocity.vx, target.vx, w.acceleration),
            vy: approach(self.velocity.vy, target.vy, w.acceleration),
            omega: approach(self.velocity.omega, target.omega, w.angular_acceleration),
        };
        let moved = self.velocity.scaled(dt);
        self.pose = self.pose.moved_by(moved);
        let slip = 1.0 + self.odometry_bias + rng.gaussian(w.odometry_noise);
        let reported = moved.scaled(slip);
        self.odometry = Twist2 {
            vx: self.odometry.vx + reported.vx,
            vy: self.odometry.vy + reported.vy,
            omega: self.odometry.omega + reported.omega,
        };
        // Gait: the torso sways with the steps, more the faster it walks.
        let effort = (self.velocity.vx.abs() / w.max_forward)
            .max(self.velocity.vy.abs() / w.max_lateral)
            .max(self.velocity.omega.abs() / w.max_turn)
            .min(1.0);
        if walking && effort > 0.0 {
            let f = self.command.step_frequency.clamp(w.min_step_frequency, w.max_step_frequency);
            self.phase = (self.phase + std::f64::consts::TAU * f * dt) % (2.0 * std::f64::consts::TAU);
        }
        if self.fallen() {
            // Lying on its side: the IMU sees it, the agent trusts no camera.
            self.roll = std::f64::consts::FRAC_PI_2;
            self.pitch = 0.0;
        } else {
            self.roll = w.sway_roll * effort * (self.phase / 2.0).sin();
            self.pitch = w.sway_pitch * effort * self.phase.sin() + w.forward_lean * self.velocity.vx / w.max_forward;
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn robot(pose: Pose2, seed: u64) -> HumanoidSim {
        let mut rng = SimRng::seeded(seed);
        let mut params = HumanoidSimParams::builtin();
        params.fall.random_push_rate = 0.0;
        HumanoidSim::new(
            params,
            BodyModel::builtin_nao(),
            &CameraParams::builtin(),
            [CameraCalibration::default(); 2],
            pose,
            &mut rng,
        )
        .unwrap()
    }

    fn run(h: &mut HumanoidSim, seconds: f64, rng: &mut SimRng) {
        for _ in 0..(seconds / 0.01).round() as usize {
            h.step(0.01, rng);
        }
    }

    #[test]
    fn the_walk_moves_the_body_in_the_commanded_direction() {
        let mut rng = SimRng::seeded(1);
        for (x, y, theta) in [(1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (-0.5, 0.5, 0.0), (0.0, 0.0, 1.0)] {
            let mut h = robot(Pose2::new(0.0, 0.0, 0.5), 2);
            h.command_walk(WalkCommand { x, y, theta, step_frequency: 2.0 }).unwrap();
            run(&mut h, 5.0, &mut rng);
            let p = h.pose();
            let moved = Pose2::new(0.0, 0.0, 0.5).to_robot(p.position);
            if theta == 0.0 {
                let w = &h.params().walk;
                let dir =
                    Vec2::<touchline_agent::frames::Robot>::new(x * w.max_forward, y * w.max_lateral).normalized();
                let along = moved.coords().dot(dir);
                let across = moved.coords().cross(dir).abs();
                assert!(along > 0.4 && across < 0.05 * along, "{x} {y}: moved {moved:?}");
                assert!((p.heading - 0.5).abs() < 1e-9);
            }
            // Odometry reports the same motion within its slip.
            let odo = h.take_odometry();
            if theta != 0.0 {
                assert!(moved.coords().norm() < 1e-9 && odo.omega > 4.0, "{p:?} {odo:?}");
            }
            let truth = moved.coords().norm();
            assert!((odo.vx.hypot(odo.vy) - truth).abs() <= 0.15 * truth + 1e-9, "{odo:?} vs {truth}");
        }
        // Standing still (step frequency 0) does not move.
        let mut h = robot(Pose2::default(), 2);
        h.command_walk(WalkCommand { x: 1.0, y: 0.0, theta: 0.0, step_frequency: 0.0 }).unwrap();
        run(&mut h, 2.0, &mut rng);
        assert_eq!(h.pose(), Pose2::default());
    }

    #[test]
    fn the_torso_sways_with_the_gait_and_the_imu_reports_it() {
        let mut rng = SimRng::seeded(3);
        let mut h = robot(Pose2::default(), 3);
        h.command_walk(WalkCommand { x: 1.0, y: 0.0, theta: 0.0, step_frequency: 2.0 }).unwrap();
        run(&mut h, 1.0, &mut rng);
        let (mut lo, mut hi, mut err) = (f64::MAX, f64::MIN, 0.0_f64);
        for _ in 0..200 {
            h.step(0.01, &mut rng);
            let (truth, imu) = (h.torso(), h.imu(&mut rng));
            lo = lo.min(truth.roll);
            hi = hi.max(truth.roll);
            err = err.max((imu.roll - truth.roll).abs());
        }
        let a = h.params().walk.sway_roll;
        assert!(hi > 0.8 * a && lo < -0.8 * a, "roll swings {lo}..{hi}");
        assert!(err > 0.0 && err < 6.0 * h.params().imu.noise, "imu error {err}");
        // The camera's true pose moves with the sway.
        assert!(h.true_camera_pose(CameraId::Top).is_some());
    }

    #[test]
    fn stiffness_zero_leaves_a_joint_passive() {
        let mut rng = SimRng::seeded(4);
        let mut h = robot(Pose2::default(), 4);
        h.set_joint("LShoulderPitch", 1.0, 1.0).unwrap();
        run(&mut h, 1.0, &mut rng);
        let id = h.model().joint_id("LShoulderPitch").unwrap();
        assert!((h.joints().get(id).unwrap() - 1.0).abs() < 1e-9);
        // Stiff: a push is undone.
        h.push_joint("LShoulderPitch", 0.2).unwrap();
        run(&mut h, 1.0, &mut rng);
        assert!((h.joints().get(id).unwrap() - 1.0).abs() < 1e-9);
        // Passive: it keeps the pushed angle and ignores its target.
        h.set_joint("LShoulderPitch", -1.0, 0.0).unwrap();
        h.push_joint("LShoulderPitch", 0.3).unwrap();
        run(&mut h, 1.0, &mut rng);
        assert_eq!(h.joints().get(id).unwrap(), 0.3);
        // Half stiffness moves at half the speed.
        h.set_joint("LShoulderPitch", 1.3, 0.5).unwrap();
        h.step(0.1, &mut rng);
        let moved = h.joints().get(id).unwrap() - 0.3;
        assert!((moved - 0.5 * h.params().joints.max_speed * 0.1).abs() < 1e-9, "{moved}");
        assert!(h.set_joint("LShoulderPitch", 0.0, 1.5).is_err());
        assert!(h.set_joint("HeadYaw", 3.0, 1.0).is_err());
        assert!(h.set_joint("Tail", 0.0, 1.0).is_err());
    }

    #[test]
    fn the_head_turns_within_its_speed_limit() {
        let mut rng = SimRng::seeded(5);
        let mut h = robot(Pose2::default(), 5);
        h.set_head(2.0, 0.0, 1.0).unwrap();
        h.step(0.1, &mut rng);
        let yaw = h.joints().get(h.model().joint_id("HeadYaw").unwrap()).unwrap();
        assert!((yaw - h.params().joints.max_head_yaw_speed * 0.1).abs() < 1e-9, "{yaw}");
    }

    #[test]
    fn a_push_fells_the_robot_and_the_get_up_ends_it() {
        let mut rng = SimRng::seeded(6);
        let mut h = robot(Pose2::default(), 6);
        assert!(!h.push(0.1, &mut rng), "a light push is absorbed");
        assert!(h.push(1.0, &mut rng));
        assert!(h.fallen() && h.falls() == 1 && h.true_camera_pose(CameraId::Top).is_none());
        h.command_walk(WalkCommand { x: 1.0, y: 0.0, theta: 0.0, step_frequency: 2.0 }).unwrap();
        let at_fall = h.pose();
        let f = h.params().fall.clone();
        run(&mut h, f.lie_time + f.get_up_time - 0.1, &mut rng);
        assert!(h.fallen() && h.pose() == at_fall, "still getting up, not walking");
        run(&mut h, 0.2, &mut rng);
        assert!(!h.fallen(), "{:?}", h.state());
        assert!(h.true_camera_pose(CameraId::Top).is_some());
    }

    #[test]
    fn bad_parameters_are_rejected() {
        let text = include_str!("../../../../assets/sim/humanoid.toml");
        let e = HumanoidSimParams::from_toml(&text.replace("get_up_time = 4.0", "get_up_time = 0.0"), "h.toml");
        assert!(e.unwrap_err().message.contains("get_up_time"));
        let e = HumanoidSimParams::from_toml(&text.replace("[imu]", "[imu]\nbogus = 1"), "h.toml");
        assert!(e.unwrap_err().to_string().starts_with("h.toml:"));
    }
}
