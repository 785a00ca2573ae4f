//! Remote operation of a humanoid (thesis §6.2.1 direct joint control,
//! §6.2.4 the NAO cursor, §5.1.1.2 the Cursor role): which of the station's
//! tools drives the robot, and what it reports back.
//!
//! - **Puppeteer** ([`JointControl`]): every joint's target and stiffness
//!   from the station, motors on or off; "play" runs a pose sequence.
//! - **Cursor** ([`Cursor`]): the walk's x, y and θ fractions and step
//!   frequency (the Aldebaran walk's parameters), with the role's dead-man
//!   stop, and buttons bound to slot behaviours.
//! - **Autonomous**: the agent's own play; the station has let go, or has
//!   said nothing for `release_after_s`.
//!
//! While remote-controlled the robot sends [`HumanoidTelemetry`] every
//! `telemetry_period_s`: every joint's angle, target and stiffness, the IMU,
//! the walk and the slot behaviour being executed, the cursor's state.
//! Parameters: `assets/agent/humanoid_remote.toml`.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::humanoid::body_model::BodyModel;
use crate::humanoid::camera_pose::ImuAngles;
use crate::humanoid::joint_control::{JointControl, JointDrive, JointSetpoint};
use crate::humanoid::kinematics::JointAngles;
use crate::humanoid::slot_executor::{SlotError, SlotExecutor, SlotLibrary, SlotSequence, SlotStatus};
use crate::motion::walk_primitives::WalkCommand;
use crate::remote::cursor::{Cursor, CursorCommand, CursorMotion, CursorParams};
use serde::{Deserialize, Serialize};

/// `assets/agent/humanoid_remote.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HumanoidRemoteParams {
    /// With no command from the station for this long the robot returns to its own play, s.
    pub release_after_s: f64,
    /// Telemetry period while remote-controlled, s.
    pub telemetry_period_s: f64,
    /// Stiffness of every joint while a slot behaviour plays, 0..1.
    pub slot_stiffness: f64,
}

pub const BUILTIN_HUMANOID_REMOTE: &str = include_str!("../../../assets/agent/humanoid_remote.toml");

impl HumanoidRemoteParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(p.release_after_s) || !positive(p.telemetry_period_s) {
            return Err(invalid(source_name, "release_after_s and telemetry_period_s must be positive"));
        }
        if !(p.slot_stiffness > 0.0 && p.slot_stiffness <= 1.0) {
            return Err(invalid(source_name, "slot_stiffness must be in (0, 1]"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN_HUMANOID_REMOTE, "assets/agent/humanoid_remote.toml")
            .expect("the built-in humanoid_remote.toml is valid")
    }
}

/// Who drives the robot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum RemoteMode {
    #[default]
    Autonomous,
    Puppeteer,
    Cursor,
}

/// The puppeteer's command: connect or let go, the motors' switch, and
/// setpoints in body-model order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointsCommand {
    /// False: the station lets the robot go back to its own play.
    pub connected: bool,
    pub motors: bool,
    pub joints: Vec<JointSetpoint>,
}

/// One joint as the robot reports it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointTelemetry {
    /// Measured angle, rad.
    pub angle: f64,
    /// The target it is driven to, rad.
    pub target: f64,
    /// 0..1; 0 is passive.
    pub stiffness: f64,
}

/// What a remote-controlled humanoid tells the station.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HumanoidTelemetry {
    pub robot: u8,
    /// Agent time, s.
    pub time: f64,
    pub mode: RemoteMode,
    pub motors: bool,
    /// Every joint, body-model order.
    pub joints: Vec<JointTelemetry>,
    pub imu: ImuAngles,
    pub fallen: bool,
    /// The walk being executed.
    pub walk: WalkCommand,
    /// The slot behaviour playing (or played last), by name, and its keyframe.
    pub slot: Option<(String, u8)>,
    pub slot_playing: bool,
    pub cursor_active: bool,
    pub deadman: bool,
    /// Cursor commands taken so far (wraps).
    #[serde(default)]
    pub cursor_commands: u32,
    /// The newest cursor command its body applied, and when: the cursor's latency.
    #[serde(default)]
    pub cursor_applied: Option<crate::messages::CursorApplied>,
    /// The walk's dead reckoning since the agent started (never corrected),
    /// so that a driver sees how far the robot walked.
    #[serde(default)]
    pub odometry: crate::frames::Pose2,
}

/// This cycle's orders in place of the agent's; `None` leaves the agent's.
#[derive(Clone, Debug, PartialEq)]
pub struct RemoteOutput {
    pub mode: RemoteMode,
    pub walk: Option<WalkCommand>,
    /// Every joint's drive (head included).
    pub joints: Option<Vec<JointDrive>>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RemoteError {
    #[error(transparent)]
    Slot(#[from] SlotError),
    #[error("the motors are disabled: enable them to play a slot behaviour")]
    MotorsDisabled,
}

/// The robot's remote-operation state.
#[derive(Clone, Debug)]
pub struct HumanoidRemote {
    params: HumanoidRemoteParams,
    cursor_params: CursorParams,
    model: BodyModel,
    mode: RemoteMode,
    joints: JointControl,
    cursor: Cursor,
    slots: SlotExecutor,
    last_command: f64,
    /// The newest slot request taken: the station repeats its commands.
    slot_request: Option<u32>,
    walk: WalkCommand,
    deadman: bool,
    next_telemetry: f64,
    refused: u64,
    cursor_commands: u32,
}

impl HumanoidRemote {
    pub fn new(params: HumanoidRemoteParams, cursor: CursorParams, model: BodyModel, library: SlotLibrary) -> Self {
        Self {
            joints: JointControl::new(&model, &JointAngles::zeros(&model)),
            cursor: Cursor::new(cursor.clone()),
            slots: SlotExecutor::new(model.clone(), library),
            params,
            cursor_params: cursor,
            model,
            mode: RemoteMode::Autonomous,
            last_command: f64::NEG_INFINITY,
            slot_request: None,
            walk: WalkCommand::STAND,
            deadman: false,
            next_telemetry: f64::NEG_INFINITY,
            refused: 0,
            cursor_commands: 0,
        }
    }

    /// The built-in parameters and kicks on `model`.
    pub fn builtin(model: BodyModel) -> Result<Self, ConfigError> {
        let library = SlotLibrary::builtin(&model)?;
        Ok(Self::new(HumanoidRemoteParams::builtin(), CursorParams::builtin(), model, library))
    }

    pub fn mode(&self) -> RemoteMode {
        self.mode
    }
    pub fn params(&self) -> &HumanoidRemoteParams {
        &self.params
    }
    /// Commands refused (a slot that could not start).
    pub fn refused(&self) -> u64 {
        self.refused
    }
    pub fn slots(&self) -> &SlotExecutor {
        &self.slots
    }

    fn enter(&mut self, mode: RemoteMode, current: &JointAngles) {
        if self.mode == mode {
            return;
        }
        self.slots.stop();
        self.joints = JointControl::new(&self.model, current);
        self.cursor = Cursor::new(self.cursor_params.clone());
        self.mode = mode;
    }

    /// Back to the agent's own play.
    pub fn release(&mut self) {
        self.slots.stop();
        self.mode = RemoteMode::Autonomous;
        self.walk = WalkCommand::STAND;
        self.deadman = false;
    }

    /// The puppeteer's command, arrived at agent time `now`.
    pub fn joints_command(&mut self, now: f64, command: &JointsCommand, current: &JointAngles) {
        if !command.connected {
            if self.mode == RemoteMode::Puppeteer {
                self.release();
            }
            return;
        }
        self.enter(RemoteMode::Puppeteer, current);
        self.joints.apply(command.motors, &command.joints);
        if !command.motors {
            // Limp: nothing may drive the joints any more.
            self.slots.stop();
        }
        self.last_command = now;
    }

    /// A slot behaviour to play, request `request` (a repeat is ignored).
    /// From the robot's own play it enters the puppeteer, holding the end pose.
    pub fn slot_play(
        &mut self,
        now: f64,
        request: u32,
        sequence: &SlotSequence,
        current: &JointAngles,
    ) -> Result<(), RemoteError> {
        if self.slot_request == Some(request) {
            self.last_command = now;
            return Ok(());
        }
        self.slot_request = Some(request);
        if self.mode == RemoteMode::Puppeteer && !self.joints.motors() {
            self.refused += 1;
            return Err(RemoteError::MotorsDisabled);
        }
        if self.mode == RemoteMode::Autonomous {
            self.enter(RemoteMode::Puppeteer, current);
        }
        self.last_command = now;
        self.slots.start(sequence, current, now).inspect_err(|_| self.refused += 1)?;
        Ok(())
    }

    /// The cursor's command, arrived at agent time `now`.
    pub fn cursor_command(&mut self, now: f64, command: CursorCommand, current: &JointAngles) {
        self.enter(RemoteMode::Cursor, current);
        self.cursor_commands = self.cursor_commands.wrapping_add(1);
        self.cursor.command(now, command);
        self.last_command = now;
    }

    /// This cycle at agent time `now`, the body at `current`.
    pub fn cycle(&mut self, now: f64, current: &JointAngles) -> RemoteOutput {
        if self.mode != RemoteMode::Autonomous && now - self.last_command > self.params.release_after_s {
            self.release();
        }
        let mode = self.mode;
        match mode {
            RemoteMode::Autonomous => {
                self.deadman = false;
                RemoteOutput { mode, walk: None, joints: None }
            }
            RemoteMode::Puppeteer => {
                self.walk = WalkCommand::STAND;
                let joints = match self.play_slot(now) {
                    Some(drive) => drive,
                    None => self.joints.cycle(current),
                };
                RemoteOutput { mode, walk: Some(WalkCommand::STAND), joints: Some(joints) }
            }
            RemoteMode::Cursor => {
                let out = self.cursor.cycle(now, false);
                self.deadman = out.deadman;
                if let Some(name) = out.slot {
                    let named = SlotSequence { name, keyframes: Vec::new() };
                    if self.slots.start(&named, current, now).is_err() {
                        self.refused += 1;
                    }
                }
                let slot = self.play_slot(now);
                self.walk = match (out.motion, &slot) {
                    (CursorMotion::Walk { x, y, theta, step_hz }, None) if !out.motion.is_still() => {
                        WalkCommand { x, y, theta, step_frequency: step_hz }
                    }
                    // A kick stands; a wheeled motion means nothing to legs.
                    _ => WalkCommand::STAND,
                };
                RemoteOutput { mode, walk: Some(self.walk), joints: slot }
            }
        }
    }

    fn play_slot(&mut self, now: f64) -> Option<Vec<JointDrive>> {
        let t = self.slots.cycle(now)?;
        if t.finished {
            self.joints.hold(&t.joints);
        }
        let stiffness = self.params.slot_stiffness;
        Some(t.joints.as_slice().iter().map(|&target| JointDrive { target, stiffness }).collect())
    }

    /// True once every telemetry period while remote-controlled: the
    /// cursor's shorter period while it drives, so that the operator sees
    /// the walk and the dead-man stop as soon as they change.
    pub fn telemetry_due(&mut self, now: f64) -> bool {
        if self.mode == RemoteMode::Autonomous || now < self.next_telemetry {
            return false;
        }
        let period = match self.mode {
            RemoteMode::Cursor => self.cursor_params.telemetry_period_s,
            _ => self.params.telemetry_period_s,
        };
        self.next_telemetry = now + period;
        true
    }

    /// The report of robot `robot` at `time`, with the body's joints as
    /// its sensors and actuators give them.
    pub fn telemetry(
        &self,
        robot: u8,
        time: f64,
        joints: Vec<JointTelemetry>,
        imu: ImuAngles,
        fallen: bool,
    ) -> HumanoidTelemetry {
        let slot =
            self.slots.status().map(|s: &SlotStatus| (s.name.clone(), u8::try_from(s.keyframe).unwrap_or(u8::MAX)));
        HumanoidTelemetry {
            robot,
            time,
            mode: self.mode,
            motors: self.mode != RemoteMode::Puppeteer || self.joints.motors(),
            joints,
            imu,
            fallen,
            walk: self.walk,
            slot,
            slot_playing: self.slots.is_playing(),
            cursor_active: self.mode == RemoteMode::Cursor,
            deadman: self.deadman,
            cursor_commands: self.cursor_commands,
            cursor_applied: None,
            odometry: Default::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn remote() -> (BodyModel, HumanoidRemote) {
        let m = BodyModel::builtin_nao();
        (m.clone(), HumanoidRemote::builtin(m).unwrap())
    }

    fn walk(x: f64, request: u32, slot: Option<&str>) -> CursorCommand {
        CursorCommand {
            motion: CursorMotion::Walk { x, y: -0.5, theta: 0.25, step_hz: 2.0 },
            strike: None,
            slot: slot.map(str::to_string),
            request,
        }
    }

    #[test]
    fn the_cursor_walks_stops_on_the_deadman_and_plays_a_bound_slot() {
        let (m, mut r) = remote();
        let zero = JointAngles::zeros(&m);
        assert_eq!(r.cycle(0.0, &zero), RemoteOutput { mode: RemoteMode::Autonomous, walk: None, joints: None });
        r.cursor_command(0.0, walk(0.8, 0, None), &zero);
        let out = r.cycle(0.01, &zero);
        assert_eq!(out.walk, Some(WalkCommand { x: 0.8, y: -0.5, theta: 0.25, step_frequency: 2.0 }));
        assert!(out.joints.is_none());
        // Silent past the dead-man time: it stands, and says so.
        let deadman = CursorParams::builtin().deadman_s;
        let out = r.cycle(deadman + 0.05, &zero);
        assert_eq!(out.walk, Some(WalkCommand::STAND));
        assert!(r.telemetry(1, 0.0, vec![], ImuAngles::default(), false).deadman);
        // A button: the kick plays, standing, once per request.
        r.cursor_command(1.0, walk(0.8, 1, Some("kick_left")), &zero);
        let out = r.cycle(1.01, &zero);
        assert_eq!(out.walk, Some(WalkCommand::STAND));
        assert_eq!(out.joints.as_ref().unwrap().len(), m.joints().len());
        let t = r.telemetry(1, 1.01, vec![], ImuAngles::default(), false);
        assert_eq!((t.slot, t.slot_playing, t.cursor_active), (Some(("kick_left".into(), 0)), true, true));
        // Silent past release_after_s: back to the agent's own play.
        let later = 1.0 + r.params().release_after_s + 0.1;
        assert_eq!(r.cycle(later, &zero).mode, RemoteMode::Autonomous);
    }

    #[test]
    fn the_puppeteer_holds_then_plays_a_sequence_and_holds_its_end() {
        let (m, mut r) = remote();
        let mut pose = JointAngles::zeros(&m);
        pose.set(&m, "LShoulderPitch", 0.7).unwrap();
        pose.set(&m, "RKneePitch", 0.5).unwrap();
        let connect = JointsCommand { connected: true, motors: true, joints: vec![] };
        r.joints_command(0.0, &connect, &pose);
        let drive = r.cycle(0.01, &pose).joints.unwrap();
        let sp = m.joint_id("LShoulderPitch").unwrap().index();
        assert_eq!((drive[sp].target, drive[sp].stiffness), (0.7, 1.0), "connecting holds the current pose");
        let kick = SlotSequence { name: "kick_right".into(), keyframes: vec![] };
        // Motors off: no slot plays.
        r.joints_command(0.1, &JointsCommand { motors: false, ..connect.clone() }, &pose);
        assert_eq!(r.slot_play(0.1, 1, &kick, &pose), Err(RemoteError::MotorsDisabled));
        r.joints_command(0.2, &connect, &pose);
        r.slot_play(0.2, 2, &kick, &pose).unwrap();
        let end = 0.2 + r.slots().library().get("kick_right").unwrap().duration_s();
        let mut t = 0.2;
        while t < end + 0.05 {
            r.joints_command(t, &connect, &pose);
            r.cycle(t, &pose);
            t += 0.01;
        }
        let drive = r.cycle(t, &pose).joints.unwrap();
        // The kick ends standing straight, keeping the arm it never moved: that pose is held now.
        let knee = m.joint_id("RKneePitch").unwrap().index();
        assert_eq!((drive[knee].target, drive[sp].target, drive[knee].stiffness), (0.0, 0.7, 1.0));
        // The same request again does not replay it.
        r.slot_play(t, 2, &kick, &pose).unwrap();
        assert!(!r.slots().is_playing());
        r.joints_command(t, &JointsCommand { connected: false, ..connect }, &pose);
        assert_eq!(r.mode(), RemoteMode::Autonomous);
    }

    #[test]
    fn telemetry_is_due_every_period_only_while_remote_controlled() {
        let (m, mut r) = remote();
        let zero = JointAngles::zeros(&m);
        assert!(!r.telemetry_due(0.0));
        r.joints_command(0.0, &JointsCommand { connected: true, motors: false, joints: vec![] }, &zero);
        let p = r.params().telemetry_period_s;
        assert!(r.telemetry_due(0.0));
        assert!(!r.telemetry_due(p * 0.5));
        assert!(r.telemetry_due(p * 1.01));
        assert!(!r.telemetry(1, 0.0, vec![], ImuAngles::default(), false).motors);
    }

    #[test]
    fn bad_parameters_are_refused() {
        let bad = BUILTIN_HUMANOID_REMOTE.replace("slot_stiffness = 1.0", "slot_stiffness = 1.5");
        assert!(HumanoidRemoteParams::from_toml(&bad, "r.toml").unwrap_err().message.contains("slot_stiffness"));
    }
}
