//! The humanoid agent as a robot's own process runs it (issue 21): the SPL
//! agent's 10 ms cycle ([`SplAgent`], thesis §5.1.1.1, with look-around
//! localization, §5.2.3) on each [`HumanoidSensorFrame`] its body sends,
//! the station's remote operation ([`HumanoidRemote`]: the puppeteer,
//! §6.2.1, the cursor and slot behaviours, §6.2.4) over it, and what it
//! tells its team and the station: its shared state, and its telemetry while
//! driven. Team control's ON/OFF stops it where it stands.
//!
//! Pure: time is the body's, and nothing here does I/O.

use crate::humanoid::body_model::BodyModel;
use crate::humanoid::humanoid_io::{CameraShot, HumanoidCommand, HumanoidSensorFrame};
use crate::humanoid::humanoid_remote::{
    HumanoidRemote, HumanoidTelemetry, JointTelemetry, JointsCommand, RemoteError, RemoteMode,
};
use crate::humanoid::kinematics::{JointAngles, KinematicsError};
use crate::humanoid::slot_executor::SlotSequence;
use crate::humanoid::spl_agent::{SplAgent, SplAgentError, SplAgentInput, SplMode, SplShared};
use crate::humanoid::spl_localizer::{LocalizationRequest, LocalizationResult, SplLocalizer};
use crate::motion::walk_primitives::WalkCommand;
use crate::remote::cursor::CursorCommand;
use crate::worldstate::{
    BallRecord, Behaviour, GoalColour, RobotFlags, RobotRecord, Role, SharedState, TeamColour, TeamMate,
};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HumanoidCycleError {
    #[error("the body sent {got} joints; the body model has {want}")]
    JointCount { got: usize, want: usize },
    #[error(transparent)]
    Joints(#[from] KinematicsError),
    #[error(transparent)]
    Agent(#[from] SplAgentError),
}

/// What the team's station set for this robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HumanoidSetup {
    pub team: TeamColour,
    pub goal: GoalColour,
    /// The station's ON switch: OFF stands still, looking ahead.
    pub running: bool,
}

impl Default for HumanoidSetup {
    fn default() -> Self {
        Self { team: TeamColour::Cyan, goal: GoalColour::Yellow, running: true }
    }
}

pub struct HumanoidController {
    model: BodyModel,
    agent: SplAgent,
    remote: HumanoidRemote,
    setup: HumanoidSetup,
    /// The body's joints as of the newest frame (the remote starts from them).
    joints: JointAngles,
    last: HumanoidCommand,
    errors: u64,
    camera_request: Option<CameraShot>,
}

impl HumanoidController {
    pub fn new(agent: SplAgent, remote: HumanoidRemote, model: BodyModel, setup: HumanoidSetup) -> Self {
        let joints = JointAngles::zeros(&model);
        let last = HumanoidCommand::safe(agent.id());
        Self { model, agent, remote, setup, joints, last, errors: 0, camera_request: None }
    }

    pub fn id(&self) -> u8 {
        self.agent.id()
    }
    pub fn agent(&self) -> &SplAgent {
        &self.agent
    }
    pub fn remote(&self) -> &HumanoidRemote {
        &self.remote
    }
    pub fn setup(&self) -> HumanoidSetup {
        self.setup
    }
    pub fn configure(&mut self, setup: HumanoidSetup) {
        self.setup = setup;
    }
    /// Cycles whose agent step failed (the robot then stood).
    pub fn errors(&self) -> u64 {
        self.errors
    }

    /// One cycle on `frame`: the agent, then the remote over it. A
    /// GameController's penalty, when one is heard, comes as `penalised`;
    /// otherwise the body's referee is taken. A frame that does not fit the
    /// body model is refused; the agent's own failure stands the robot.
    pub fn cycle(
        &mut self,
        frame: &HumanoidSensorFrame,
        teammates: &[SplShared],
        penalised: Option<bool>,
    ) -> Result<HumanoidCommand, HumanoidCycleError> {
        let want = self.model.joints().len();
        if frame.joints.len() != want {
            return Err(HumanoidCycleError::JointCount { got: frame.joints.len(), want });
        }
        self.joints = JointAngles::from_vec(&self.model, frame.positions())?;
        let penalised = penalised.unwrap_or(frame.penalised);
        let input = SplAgentInput {
            time: frame.time,
            joints: &self.joints,
            imu: frame.imu,
            fallen: frame.fallen,
            penalised,
            odometry: frame.odometry,
            frames: &frame.vision,
            teammates,
        };
        let out = self.agent.cycle(input);
        if out.is_err() {
            self.errors += 1;
        }
        let remote = self.remote.cycle(frame.time, &self.joints);
        let mut command = HumanoidCommand::decide(self.id(), out.as_ref().ok(), penalised, remote);
        if !self.setup.running && command.joints.is_none() && self.remote.mode() == RemoteMode::Autonomous {
            command.walk = WalkCommand::STAND;
        }
        command.camera_request = self.camera_request;
        self.last = command.clone();
        Ok(command)
    }

    /// The localizer's flags for one cycle, computed on another thread:
    /// the request to compute, if one was read (see [`SplAgent::poll_localizer`]).
    pub fn poll_localizer(&mut self) -> Option<LocalizationRequest> {
        self.agent.poll_localizer()
    }

    pub fn deliver_localization(&mut self, result: LocalizationResult) {
        self.agent.deliver_localization(result);
    }

    pub fn localizer_worker(&self) -> SplLocalizer {
        self.agent.localizer_worker()
    }

    /// The puppeteer's command, at agent time `now`.
    pub fn joints_command(&mut self, now: f64, command: &JointsCommand) {
        self.remote.joints_command(now, command, &self.joints);
    }

    /// The cursor's command, at agent time `now` (between frames), and the
    /// body's orders with it at once: the last cycle's, with the remote's
    /// walk and joints over them, stamped with the cursor command's
    /// `stamp_unix_us` so that the body's echo times the latency.
    pub fn cursor_command(&mut self, now: f64, command: CursorCommand, stamp_unix_us: u64) -> HumanoidCommand {
        self.remote.cursor_command(now, command, &self.joints);
        let remote = self.remote.cycle(now, &self.joints);
        let mut c = self.last.clone();
        c.soft = false;
        if let Some(walk) = remote.walk {
            c.walk = walk;
        }
        c.joints = remote.joints;
        c.cursor_stamp_unix_us = stamp_unix_us;
        self.last = c.clone();
        c
    }

    /// The station asks for one image of `camera`, request `request`: the
    /// body is told with every command from now on, and grabs one per request.
    pub fn request_camera(&mut self, camera: crate::humanoid::body_model::CameraId, request: u32) {
        self.camera_request = Some(CameraShot { camera, request });
    }

    /// A slot behaviour to play (a refusal is counted by the remote).
    pub fn slot_play(&mut self, now: f64, request: u32, sequence: &SlotSequence) -> Result<(), RemoteError> {
        let current = self.joints.clone();
        self.remote.slot_play(now, request, sequence, &current)
    }

    /// True once every telemetry period while the station drives it.
    pub fn telemetry_due(&mut self, now: f64) -> bool {
        self.remote.telemetry_due(now)
    }

    /// The station's report: each joint as measured, with the target and
    /// stiffness it was last driven to.
    pub fn telemetry(&self, frame: &HumanoidSensorFrame) -> HumanoidTelemetry {
        let head = [self.model.joint_id("HeadYaw"), self.model.joint_id("HeadPitch")];
        let joints = frame
            .joints
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let (target, stiffness) =
                    match (&self.last.joints, head.iter().position(|h| h.map(|h| h.index()) == Some(i))) {
                        (Some(d), _) if i < d.len() => (d[i].target, d[i].stiffness),
                        (None, Some(k)) if !self.last.soft => (self.last.head[k], 1.0),
                        _ => (r.position, f64::from(r.stiffness)),
                    };
                JointTelemetry { angle: r.position, target, stiffness }
            })
            .collect();
        let mut t = self.remote.telemetry(self.id(), frame.time, joints, frame.imu, frame.fallen);
        t.cursor_applied = frame.cursor_applied;
        t.odometry = self.agent.odometry_pose();
        t
    }

    /// What it shares at `time` (its `cycle`-th cycle) with a body that is
    /// `fallen` and charged to `battery`.
    pub fn shared_state(&self, time: f64, cycle: u32, fallen: bool, battery: f32) -> SharedState {
        let s = self.setup;
        let mut state = spl_shared_state(&self.agent, time, cycle, fallen, battery, s.team, s.goal);
        state.robot.flags.running = s.running;
        state
    }
}

/// What an SPL agent shares of itself: its mode as a role, its pose and
/// localization quality, and the ball while it is fresh enough to act on.
pub fn spl_shared_state(
    agent: &SplAgent,
    time: f64,
    cycle: u32,
    fallen: bool,
    battery: f32,
    team: TeamColour,
    goal: GoalColour,
) -> SharedState {
    let mode = agent.mode();
    let pose = agent.pose();
    let ball = agent.ball().filter(|_| agent.shared(time).ball_distance.is_some());
    SharedState {
        robot: RobotRecord {
            id: agent.id(),
            role: match mode {
                SplMode::Striker => Role::Striker,
                SplMode::Supporter => Role::Midfielder,
                SplMode::Penalised => Role::Penalized,
                SplMode::Fallen | SplMode::LookingAround | SplMode::WaitingForLocalizer => Role::None,
            },
            behaviour: match mode {
                SplMode::Striker => Behaviour::MoveToBall,
                _ => Behaviour::Stop,
            },
            team,
            goal,
            pose,
            flags: RobotFlags {
                running: true,
                fallen,
                lost: matches!(mode, SplMode::LookingAround | SplMode::WaitingForLocalizer),
                ..RobotFlags::default()
            },
            battery,
            localization_quality: agent.quality() as f32,
            ..RobotRecord::default()
        },
        ball: BallRecord {
            position: ball.unwrap_or_default(),
            relative: ball.map(|b| pose.to_robot(b)).unwrap_or_default(),
            visible: ball.is_some(),
            ..BallRecord::default()
        },
        obstacles: Vec::new(),
        agent_time: time,
        cycle,
        coordination: Default::default(),
    }
}

/// A team mate as the SPL agent weighs it: its distance to the ball, while
/// it plays and sees one (what [`SplAgent::shared`] gives in-process).
pub fn spl_team_mate(mate: &TeamMate) -> SplShared {
    let s = &mate.shared;
    let playing = matches!(s.robot.role, Role::Striker | Role::Midfielder);
    let ball_distance = (playing && s.ball.visible).then(|| s.ball.position.distance(s.robot.pose.position));
    SplShared { id: s.robot.id, ball_distance }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::Pose2;
    use crate::humanoid::humanoid_io::JointReading;
    use crate::humanoid::joint_control::JointSetpoint;
    use crate::humanoid::pose_history::PoseHistoryParams;
    use crate::humanoid::projection::CameraParams;
    use crate::humanoid::spl_agent::SplAgentParams;
    use crate::league::LeagueProfile;
    use crate::localization::distance_map::DistanceMap;
    use crate::remote::cursor::CursorMotion;
    use std::sync::Arc;

    fn controller() -> HumanoidController {
        let profile =
            Arc::new(LeagueProfile::from_toml(include_str!("../../../assets/leagues/spl.toml"), "spl.toml").unwrap());
        let params = SplAgentParams::builtin();
        let map = Arc::new(DistanceMap::new(&profile, &params.map));
        let model = BodyModel::builtin_nao();
        let agent = SplAgent::new(
            3,
            params,
            profile,
            map,
            model.clone(),
            CameraParams::builtin(),
            PoseHistoryParams::builtin(),
            Pose2::new(-1.0, -2.9, 1.57),
        )
        .unwrap();
        let remote = HumanoidRemote::builtin(model.clone()).unwrap();
        HumanoidController::new(agent, remote, model, HumanoidSetup::default())
    }

    fn frame(c: &HumanoidController, time: f64) -> HumanoidSensorFrame {
        HumanoidSensorFrame {
            robot: 3,
            time,
            joints: vec![JointReading { stiffness: 1.0, ..JointReading::default() }; c.model.joints().len()],
            battery: 0.8,
            ..HumanoidSensorFrame::default()
        }
    }

    #[test]
    fn a_frame_of_another_body_is_refused_and_off_stands() {
        let mut c = controller();
        let mut wrong = frame(&c, 0.01);
        wrong.joints.pop();
        assert!(matches!(c.cycle(&wrong, &[], None), Err(HumanoidCycleError::JointCount { .. })));
        let mut t = 0.0;
        c.configure(HumanoidSetup { running: false, ..HumanoidSetup::default() });
        for _ in 0..50 {
            t += 0.01;
            let cmd = c.cycle(&frame(&c, t), &[], None).unwrap();
            assert_eq!(cmd.walk, WalkCommand::STAND, "OFF stands");
            assert!(!cmd.soft && cmd.joints.is_none());
        }
        let shared = c.shared_state(t, 50, false, 0.8);
        assert!(!shared.robot.flags.running && shared.robot.id == 3 && shared.robot.battery == 0.8);
    }

    #[test]
    fn the_cursor_walks_at_once_stamped_and_the_puppeteer_shows_in_the_telemetry() {
        let mut c = controller();
        let f = frame(&c, 0.01);
        c.cycle(&f, &[], None).unwrap();
        let walk = CursorCommand {
            motion: CursorMotion::Walk { x: 0.5, y: 0.0, theta: 0.0, step_hz: 2.0 },
            strike: None,
            slot: None,
            request: 0,
        };
        let now = c.cursor_command(0.015, walk, 1234);
        assert_eq!((now.walk.x, now.cursor_stamp_unix_us), (0.5, 1234), "{now:?}");
        assert!(c.telemetry_due(0.02));
        let t = c.telemetry(&f);
        assert!(t.cursor_active && t.cursor_commands == 1, "{t:?}");
        // The puppeteer holds one arm: its target shows, the rest read as measured.
        let arm = c.model.joint_id("LShoulderPitch").unwrap().index();
        let mut joints = vec![JointSetpoint::default(); c.model.joints().len()];
        joints[arm] = JointSetpoint { target: Some(0.7), stiffness: Some(0.6) };
        c.joints_command(0.03, &JointsCommand { connected: true, motors: true, joints });
        let cmd = c.cycle(&frame(&c, 0.04), &[], None).unwrap();
        let drive = cmd.joints.expect("the puppeteer drives every joint");
        assert!((drive[arm].target - 0.7).abs() < 1e-9 && (drive[arm].stiffness - 0.6).abs() < 1e-9);
        let t = c.telemetry(&frame(&c, 0.04));
        assert!((t.joints[arm].target - 0.7).abs() < 1e-9, "{:?}", t.joints[arm]);
    }
}
