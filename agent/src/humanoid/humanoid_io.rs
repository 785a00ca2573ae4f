//! The humanoid's body and agent as two processes (issue 21; thesis §3.2.1:
//! the RTDB between the low-level process and the agent, §5.1.1.1: the
//! NAO's proprioception). Every cycle the body publishes one
//! [`HumanoidSensorFrame`]: what a NAO V6 reports through LoLA (joints with
//! stiffness, current and temperature, the IMU, the foot pressure sensors,
//! battery, sonar, touch) and what its walk engine and vision add (odometry,
//! the fall detector, the camera frames captured since the last cycle). The
//! agent answers with one [`HumanoidCommand`]: a walk request and a gaze,
//! or every joint's drive while the puppeteer or a slot behaviour has them.
//!
//! A body that hears no command goes to [`HumanoidCommand::safe`]: no
//! motion, every joint soft, as a real NAO does when its controller stops.

use crate::frames::Twist2;
use crate::humanoid::body_model::CameraId;
use crate::humanoid::camera_pose::ImuAngles;
use crate::humanoid::humanoid_remote::RemoteOutput;
use crate::humanoid::joint_control::JointDrive;
use crate::humanoid::spl_agent::SplAgentOutput;
use crate::humanoid::vision_frame::VisionFrame;
use crate::messages::CursorApplied;
use crate::motion::walk_primitives::WalkCommand;
use crate::worldstate::{RobotId, TeamColour};

/// One joint as the body measures it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointReading {
    /// Measured angle, rad.
    pub position: f64,
    /// The stiffness it is driven at, 0 (soft) to 1.
    pub stiffness: f32,
    /// Motor current, A.
    pub current: f32,
    /// Motor temperature, °C.
    pub temperature: f32,
}

/// The foot pressure sensors, kg, in LoLA's order: left foot front-left,
/// front-right, rear-left, rear-right, then the right foot's four.
pub const FOOT_SENSORS: usize = 8;
/// The touch sensors, in LoLA's order (docs/ROBOTS.md): chest button, the
/// head's three, the feet bumpers, the hands' six.
pub const TOUCH_SENSORS: usize = 14;
/// Bit of the chest button in [`HumanoidSensorFrame::touch`].
pub const CHEST_BUTTON: u16 = 1 << 0;

/// One cycle of a humanoid body, body to agent.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HumanoidSensorFrame {
    pub robot: RobotId,
    pub team: TeamColour,
    /// Body time, s: the agent's clock.
    pub time: f64,
    /// Every joint, body-model order.
    pub joints: Vec<JointReading>,
    /// Torso frame, m/s², the specific force as LoLA gives it (+9.8 in z upright).
    pub accelerometer: [f32; 3],
    /// Torso frame, rad/s.
    pub gyroscope: [f32; 3],
    pub imu: ImuAngles,
    pub fsr: [f32; FOOT_SENSORS],
    /// State of charge, 0…1.
    pub battery: f32,
    /// Left and right sonar distance, m.
    pub sonar: [f32; 2],
    /// One bit per touch sensor pressed, [`TOUCH_SENSORS`] of them.
    pub touch: u16,
    /// The fall detector: the robot lies or is getting up.
    pub fallen: bool,
    /// The body's referee (the simulator's) has the robot penalised; a
    /// GameController heard by the agent overrides it.
    pub penalised: bool,
    /// The walk engine's odometry since the previous frame, robot frame.
    pub odometry: Twist2,
    /// The newest cursor command the body applied, for the latency figure.
    pub cursor_applied: Option<CursorApplied>,
    /// Camera frames captured since the previous frame, with their
    /// detections and capture times. On the RTDB each travels as its own
    /// datagram just before the frame.
    pub vision: Vec<VisionFrame>,
}

impl HumanoidSensorFrame {
    /// The measured angles, body-model order.
    pub fn positions(&self) -> Vec<f64> {
        self.joints.iter().map(|j| j.position).collect()
    }
}

/// One cycle's orders, agent to body.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HumanoidCommand {
    pub robot: RobotId,
    /// What the walk engine is to do; [`WalkCommand::STAND`] stands.
    pub walk: WalkCommand,
    /// Head [yaw, pitch] targets, rad, at full stiffness, unless `joints` is given.
    pub head: [f64; 2],
    /// Every joint's drive, body-model order, in place of the walk's legs
    /// and the gaze: the puppeteer's setpoints or a slot behaviour.
    pub joints: Option<Vec<JointDrive>>,
    /// The cursor command this carries out (its stamp, µs since the Unix
    /// epoch; 0 for none), echoed by the body for the latency figure.
    pub cursor_stamp_unix_us: u64,
    /// The body is to go soft: what it does on its own when commands stop.
    pub soft: bool,
    /// The newest camera image the station asked for: the body grabs one
    /// for each new request (the calibration panel's live feed).
    pub camera_request: Option<CameraShot>,
}

/// One camera image asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CameraShot {
    pub camera: CameraId,
    /// The station's request number, echoed in the image.
    pub request: u32,
}

impl HumanoidCommand {
    /// The safe state: stand, every joint soft.
    pub fn safe(robot: RobotId) -> Self {
        Self { robot, walk: WalkCommand::STAND, soft: true, ..Self::default() }
    }

    /// This cycle's orders from the agent's cycle (`None` when it failed:
    /// the robot stands and looks ahead), the referee's penalty, and the
    /// remote, which overrides the agent while the station drives.
    pub fn decide(robot: RobotId, agent: Option<&SplAgentOutput>, penalised: bool, remote: RemoteOutput) -> Self {
        let (walk, head) = match agent {
            Some(o) if !penalised => (o.walk, o.head),
            Some(o) => (WalkCommand::STAND, o.head),
            None => (WalkCommand::STAND, [0.0, 0.0]),
        };
        Self {
            robot,
            walk: remote.walk.unwrap_or(walk),
            head,
            joints: remote.joints,
            cursor_stamp_unix_us: 0,
            soft: false,
            camera_request: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::humanoid_remote::RemoteMode;
    use crate::humanoid::spl_agent::SplMode;

    fn agent_out() -> SplAgentOutput {
        SplAgentOutput {
            walk: WalkCommand { x: 0.5, y: 0.0, theta: 0.1, step_frequency: 2.0 },
            head: [0.3, 0.2],
            mode: SplMode::Striker,
        }
    }

    #[test]
    fn the_remote_overrides_the_agent_and_a_penalty_stands() {
        let none = RemoteOutput { mode: RemoteMode::Autonomous, walk: None, joints: None };
        let own = HumanoidCommand::decide(3, Some(&agent_out()), false, none.clone());
        assert_eq!((own.walk, own.head, own.soft), (agent_out().walk, [0.3, 0.2], false));
        let penalised = HumanoidCommand::decide(3, Some(&agent_out()), true, none.clone());
        assert_eq!((penalised.walk, penalised.head), (WalkCommand::STAND, [0.3, 0.2]));
        let failed = HumanoidCommand::decide(3, None, false, none);
        assert_eq!((failed.walk, failed.head), (WalkCommand::STAND, [0.0, 0.0]));
        let drive = vec![JointDrive { target: 0.1, stiffness: 0.5 }; 3];
        let puppet = RemoteOutput { mode: RemoteMode::Puppeteer, walk: Some(WalkCommand::STAND), joints: Some(drive) };
        let p = HumanoidCommand::decide(3, Some(&agent_out()), false, puppet);
        assert_eq!(p.walk, WalkCommand::STAND);
        assert_eq!(p.joints.as_ref().map(Vec::len), Some(3));
        let safe = HumanoidCommand::safe(4);
        assert!(safe.soft && safe.joints.is_none() && safe.walk == WalkCommand::STAND && safe.robot == 4);
    }
}
