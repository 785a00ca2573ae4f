//! `touchline match --league spl`: five simulated NAOs, each run by an
//! [`SplAgent`] (its look-around localization of thesis §5.2.3 included),
//! against five scripted opponents that walk at the ball, every 10 ms. The
//! ball rolls; a robot walking forward into it kicks it; robots that bump
//! may fall and get up; the referee now and then penalises a home robot and
//! sets it down at the sideline. Ground truth is kept beside every belief,
//! and the figures ([`SplMatchFigures`]) compare them: above all the
//! localization error after each look-around. Parameters:
//! `assets/sim/spl_match.toml`.

use crate::matches::statistics::quantile;
use crate::scenarios::camera_calibration_scenario::{CalibrationScenario, chessboard_views};
use crate::sensors::camera_image::CameraImageParams;
use crate::sensors::camera_scene::OtherRobot;
use crate::sensors::humanoid_proprioception::{HumanoidProprioception, HumanoidSensesParams};
use crate::sensors::humanoid_vision::{HumanoidVision, HumanoidVisionParams, VisionScene};
use crate::sensors::image_vision::{FrameTiming, ImageVision, ImageVisionParams, VisionMode, VisionScore};
use crate::world::humanoid_sim::{HumanoidSim, HumanoidSimError, HumanoidSimParams};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::frames::{Field, Point2, Pose2, Twist2, Vec2, wrap_angle};
use touchline_agent::humanoid::body_model::{BodyModel, CameraId};
use touchline_agent::humanoid::camera_calibration::{AutoCalibrationParams, calibrate_camera};
use touchline_agent::humanoid::camera_pose::ImuAngles;
use touchline_agent::humanoid::humanoid_io::{HumanoidCommand, HumanoidSensorFrame};
use touchline_agent::humanoid::humanoid_remote::{
    HumanoidRemote, HumanoidRemoteParams, HumanoidTelemetry, JointTelemetry,
};
use touchline_agent::humanoid::pose_history::PoseHistoryParams;
use touchline_agent::humanoid::projection::{CameraCalibration, CameraConfig, CameraParams};
use touchline_agent::humanoid::slot_executor::SlotLibrary;
use touchline_agent::humanoid::spl_agent::{
    LocalizationUpdate, SplAgent, SplAgentError, SplAgentInput, SplAgentParams, SplMode, SplShared,
};
use touchline_agent::humanoid::vision_frame::VisionFrame;
use touchline_agent::league::LeagueProfile;
use touchline_agent::localization::distance_map::DistanceMap;
use touchline_agent::math::rng::SimRng;
use touchline_agent::motion::walk_primitives::WalkCommand;
use touchline_agent::remote::cursor::CursorParams;

/// How a robot's own camera calibration was made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CalibrationMode {
    None,
    Manual,
    Auto,
}

/// `assets/sim/spl_match.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SplMatchParams {
    pub dt: f64,
    pub kick_speed: f64,
    pub penalty_rate: f64,
    pub penalty_time: f64,
    pub agent_calibration: CalibrationMode,
    pub manual_error: f64,
    pub manual_focal_error: f64,
    pub home_starts: Vec<[f64; 3]>,
    pub away_starts: Vec<[f64; 3]>,
    pub start_offset: f64,
    pub start_turn: f64,
    pub opponent_speed: f64,
    pub sample_period: f64,
    /// A served body (`touchline sim --league spl`) that hears no command
    /// for this long goes soft and stands, s.
    pub command_timeout: f64,
}

impl SplMatchParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        if !(p.dt > 0.0 && p.dt <= 0.05 && p.sample_period > 0.0 && p.penalty_time >= 0.0 && p.command_timeout > 0.0) {
            return Err(invalid(
                source_name,
                "need 0 < dt <= 0.05, sample_period > 0, penalty_time >= 0, command_timeout > 0",
            ));
        }
        let nn = [p.kick_speed, p.penalty_rate, p.manual_error, p.manual_focal_error, p.start_offset, p.start_turn];
        if nn.iter().any(|v| !(v.is_finite() && *v >= 0.0)) || !(0.0..=1.0).contains(&p.opponent_speed) {
            return Err(invalid(source_name, "speeds, rates, errors and offsets must be >= 0, opponent_speed <= 1"));
        }
        if p.home_starts.is_empty() || p.home_starts.iter().chain(&p.away_starts).flatten().any(|v| !v.is_finite()) {
            return Err(invalid(source_name, "home_starts needs at least one finite pose"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../../assets/sim/spl_match.toml"), "assets/sim/spl_match.toml")
            .expect("the built-in SPL match parameters are valid")
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplMatchError {
    #[error(transparent)]
    Body(#[from] HumanoidSimError),
    #[error(transparent)]
    Agent(#[from] SplAgentError),
    #[error("{0} robots a side, the league allows {1}")]
    TeamSize(usize, u8),
}

/// Everything a simulated SPL robot is made of, shared by all robots.
#[derive(Clone, Debug)]
pub struct SplKit {
    pub profile: Arc<LeagueProfile>,
    pub model: BodyModel,
    pub nominal: CameraParams,
    pub history: PoseHistoryParams,
    pub body: HumanoidSimParams,
    pub vision: HumanoidVisionParams,
    pub senses: HumanoidSensesParams,
    pub agent: SplAgentParams,
    pub calibration: CalibrationScenario,
    pub auto_calibration: AutoCalibrationParams,
    pub map: Arc<DistanceMap>,
    /// Remote operation: the puppeteer's and cursor's limits, the known slot behaviours.
    pub remote: HumanoidRemoteParams,
    pub cursor: CursorParams,
    pub slots: SlotLibrary,
    /// Detections from the sensor model, or the vision process on rendered images.
    pub vision_mode: VisionMode,
    pub image_vision: ImageVisionParams,
    pub camera_image: CameraImageParams,
}

impl SplKit {
    /// The built-in files, on `profile`.
    pub fn builtin(profile: Arc<LeagueProfile>) -> Self {
        let agent = SplAgentParams::builtin();
        let map = Arc::new(DistanceMap::new(&profile, &agent.map));
        let model = BodyModel::builtin_nao();
        let slots = SlotLibrary::builtin(&model).expect("the built-in slot behaviours are valid");
        Self {
            profile,
            model,
            nominal: CameraParams::builtin(),
            history: PoseHistoryParams::builtin(),
            body: HumanoidSimParams::builtin(),
            vision: HumanoidVisionParams::builtin(),
            senses: HumanoidSensesParams::builtin(),
            agent,
            calibration: CalibrationScenario::builtin(),
            auto_calibration: AutoCalibrationParams::builtin(),
            map,
            remote: HumanoidRemoteParams::builtin(),
            cursor: CursorParams::builtin(),
            slots,
            vision_mode: VisionMode::Detections,
            image_vision: ImageVisionParams::builtin(),
            camera_image: CameraImageParams::builtin(),
        }
    }
}

/// The camera parameters a robot's config holds after calibration `mode`,
/// for cameras whose truth is `hidden`. An automatic calibration that fails
/// leaves the nominal calibration.
pub fn agent_cameras(
    kit: &SplKit,
    mode: CalibrationMode,
    hidden: &[CameraCalibration; 2],
    manual_error: f64,
    manual_focal_error: f64,
    rng: &mut SimRng,
) -> CameraParams {
    let mut cameras = kit.nominal.clone();
    for (camera, truth) in CameraId::ALL.into_iter().zip(hidden) {
        let c = match mode {
            CalibrationMode::None => CameraCalibration::default(),
            CalibrationMode::Manual => CameraCalibration {
                roll: truth.roll + rng.range(-manual_error, manual_error),
                pitch: truth.pitch + rng.range(-manual_error, manual_error),
                yaw: truth.yaw + rng.range(-manual_error, manual_error),
                focal_length_error: truth.focal_length_error + rng.range(-manual_focal_error, manual_focal_error),
            },
            CalibrationMode::Auto => {
                let start = kit.nominal.camera(camera);
                let true_config = CameraConfig { calibration: *truth, ..start.clone() };
                chessboard_views(&kit.calibration, &kit.model, camera, &true_config, rng)
                    .ok()
                    .and_then(|views| calibrate_camera(&kit.model, camera, start, &views, &kit.auto_calibration).ok())
                    .map_or(CameraCalibration::default(), |fit| fit.calibration)
            }
        };
        cameras.camera_mut(camera).calibration = c;
    }
    cameras
}

/// Times the agent cycle and the localizer runs (the app uses the wall clock).
pub trait SplTimer {
    fn time_cycle<R>(&mut self, cycle: impl FnOnce() -> R) -> R;
    /// `step` returns whether the localizer estimated a pose.
    fn time_localizer(&mut self, step: impl FnOnce() -> bool) -> bool;
}

/// No timing.
pub struct Untimed;

impl SplTimer for Untimed {
    fn time_cycle<R>(&mut self, cycle: impl FnOnce() -> R) -> R {
        cycle()
    }
    fn time_localizer(&mut self, step: impl FnOnce() -> bool) -> bool {
        step()
    }
}

/// One simulated home robot: its body, vision process and agent.
pub struct SplRobot {
    pub body: HumanoidSim,
    pub vision: HumanoidVision,
    pub agent: SplAgent,
    /// The station's puppeteer and cursor, when they drive it.
    pub remote: HumanoidRemote,
    pub hidden: [CameraCalibration; 2],
    rng: SimRng,
    /// What the IMU said this cycle.
    imu: ImuAngles,
    /// Errors the agent cycle returned (the body then stands).
    pub agent_errors: usize,
    /// The body's own senses (served bodies report them).
    proprioception: HumanoidProprioception,
    /// Soft since this body time (the safe state), while it is.
    soft_since: Option<f64>,
}

impl SplRobot {
    /// Robot `id` set down at `truth`, believing it stands at `prior`, with
    /// hidden calibration `hidden` and its own `cameras`.
    pub fn new(
        kit: &SplKit,
        id: u8,
        truth: Pose2,
        prior: Pose2,
        hidden: [CameraCalibration; 2],
        cameras: CameraParams,
        mut rng: SimRng,
    ) -> Result<Self, SplMatchError> {
        let body = HumanoidSim::new(kit.body.clone(), kit.model.clone(), &kit.nominal, hidden, truth, &mut rng)?;
        let agent = SplAgent::new(
            id,
            kit.agent.clone(),
            kit.profile.clone(),
            kit.map.clone(),
            kit.model.clone(),
            cameras,
            kit.history.clone(),
            prior,
        )?;
        let remote = HumanoidRemote::new(kit.remote.clone(), kit.cursor.clone(), kit.model.clone(), kit.slots.clone());
        let vision = match kit.vision_mode {
            VisionMode::Detections => HumanoidVision::new(kit.vision.clone(), 0.0),
            VisionMode::Images => HumanoidVision::with_images(
                kit.vision.clone(),
                0.0,
                ImageVision::new(&kit.profile, kit.image_vision.clone(), &kit.camera_image, kit.nominal.clone()),
            ),
        };
        Ok(Self {
            body,
            vision,
            agent,
            remote,
            hidden,
            rng,
            imu: ImuAngles::default(),
            agent_errors: 0,
            proprioception: HumanoidProprioception::new(kit.senses.clone(), kit.model.joints().len()),
            soft_since: None,
        })
    }

    /// What the robot reports to the station at `time` while remote-controlled.
    pub fn telemetry(&self, time: f64) -> HumanoidTelemetry {
        let b = &self.body;
        let joints = b
            .joints()
            .as_slice()
            .iter()
            .zip(b.targets())
            .zip(b.stiffness())
            .map(|((&angle, &target), &stiffness)| JointTelemetry { angle, target, stiffness })
            .collect();
        self.remote.telemetry(self.agent.id(), time, joints, self.imu, b.fallen())
    }

    /// This cycle's camera frames, IMU angles and odometry.
    fn perceive(&mut self, time: f64, scene: &VisionScene) -> (Vec<VisionFrame>, ImuAngles, Twist2) {
        let frames = self.vision.step(time, scene, &self.body, &mut self.rng);
        let imu = self.body.imu(&mut self.rng);
        self.imu = imu;
        (frames, imu, self.body.take_odometry())
    }

    /// One 10 ms cycle at `time`: vision, the agent, its localizer, the body.
    pub fn step(
        &mut self,
        time: f64,
        dt: f64,
        scene: &VisionScene,
        penalised: bool,
        teammates: &[SplShared],
        timer: &mut impl SplTimer,
    ) -> Vec<LocalizationUpdate> {
        let (frames, imu, odometry) = self.perceive(time, scene);
        let input = SplAgentInput {
            time,
            joints: self.body.joints(),
            imu,
            fallen: self.body.fallen(),
            penalised,
            odometry,
            frames: &frames,
            teammates,
        };
        let agent = &mut self.agent;
        let out = timer.time_cycle(|| agent.cycle(input));
        if out.is_err() {
            self.agent_errors += 1;
        }
        // The station's puppeteer or cursor, when it drives, overrides the agent.
        let remote = self.remote.cycle(time, self.body.joints());
        let command = HumanoidCommand::decide(self.agent.id(), out.as_ref().ok(), penalised, remote);
        self.actuate(time, &command);
        let agent = &mut self.agent;
        timer.time_localizer(|| agent.run_localizer());
        self.body.step(dt, &mut self.rng);
        self.agent.take_updates()
    }

    /// One 10 ms cycle of a body served to an agent elsewhere: what it
    /// senses at `time` (its camera frames included), then `command`
    /// carried out (the latest its agent sent, or the safe state).
    #[allow(clippy::too_many_arguments)] // the world's state at this instant, as `step` takes it
    pub fn serve(
        &mut self,
        time: f64,
        dt: f64,
        scene: &VisionScene,
        penalised: bool,
        others: &[Pose2],
        command: &HumanoidCommand,
        team: touchline_agent::worldstate::TeamColour,
    ) -> HumanoidSensorFrame {
        let (vision, imu, odometry) = self.perceive(time, scene);
        let senses = self.proprioception.sense(&self.body, time, dt, others, &mut self.rng);
        let frame = HumanoidSensorFrame {
            robot: self.agent.id(),
            team,
            time,
            joints: senses.joints,
            accelerometer: senses.accelerometer,
            gyroscope: senses.gyroscope,
            imu,
            fsr: senses.fsr,
            battery: senses.battery,
            sonar: senses.sonar,
            touch: 0,
            fallen: self.body.fallen(),
            penalised,
            odometry,
            cursor_applied: None,
            vision,
        };
        self.actuate(time, command);
        self.body.step(dt, &mut self.rng);
        frame
    }

    /// Since when the body is soft (the safe state), if it is.
    pub fn soft_since(&self) -> Option<f64> {
        self.soft_since
    }

    /// Carries out one cycle's orders at body time `time`. Out-of-range
    /// targets and stiffness are clamped; a non-finite walk stands.
    fn actuate(&mut self, time: f64, command: &HumanoidCommand) {
        if command.soft {
            let _ = self.body.command_walk(WalkCommand::STAND);
            self.body.hold_all(0.0);
            self.soft_since.get_or_insert(time);
            return;
        }
        if self.soft_since.take().is_some() {
            // Back from the safe state: stiff again where it stands.
            self.body.hold_all(1.0);
        }
        if self.body.command_walk(command.walk).is_err() {
            let _ = self.body.command_walk(WalkCommand::STAND);
        }
        match &command.joints {
            Some(drive) => self.body.drive_all(drive),
            None => {
                let _ = self.body.set_head(command.head[0], command.head[1], 1.0);
            }
        }
    }
}

/// The figures of one SPL match.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SplMatchFigures {
    pub agent_calibration: CalibrationMode,
    /// Error of the pose each look-around gave (at the moment it was
    /// applied) against the truth, m and degrees.
    pub loc_err_m_median: Option<f64>,
    pub loc_err_m_p90: Option<f64>,
    pub loc_err_deg_median: Option<f64>,
    pub localizations: usize,
    /// The same, sampled every `sample_period` while playing (odometry drift included).
    pub loc_err_m_median_playing: Option<f64>,
    pub look_arounds: usize,
    pub look_around_coverage_deg_min: Option<f64>,
    pub falls: usize,
    pub penalties: usize,
    pub collisions: usize,
    pub goals_home: u32,
    pub goals_away: u32,
    pub kicks: usize,
    /// Frames per second over all home robots, and the processing delay.
    pub vision_fps: f64,
    pub vision_delay_ms_median: Option<f64>,
    /// The believed ball against the truth, sampled with the line errors, m.
    pub ball_err_m_median: Option<f64>,
    pub agent_errors: usize,
    pub vision_mode: VisionMode,
    /// With images: the vision against the renderer's truth, over every home robot's frames.
    pub image_vision: Option<ImageVisionFigures>,
}

/// The vision on images against the renderer's truth (issue 23's figures).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ImageVisionFigures {
    #[serde(flatten)]
    pub score: VisionScore,
    pub line_precision: Option<f64>,
    pub ball_detection_rate: Option<f64>,
    pub ball_false_positives_per_frame: Option<f64>,
    pub line_points_per_frame: f64,
}

struct Opponent {
    body: HumanoidSim,
    rng: SimRng,
}

/// The match.
pub struct SplMatch {
    pub kit: SplKit,
    params: SplMatchParams,
    home: Vec<SplRobot>,
    penalised_until: Vec<Option<f64>>,
    away: Vec<Opponent>,
    scene: VisionScene,
    ball: Point2<Field>,
    ball_velocity: Vec2<Field>,
    time: f64,
    rng: SimRng,
    next_sample: f64,
    loc_errors: Vec<f64>,
    loc_errors_deg: Vec<f64>,
    coverage: Vec<f64>,
    playing_errors: Vec<f64>,
    ball_errors: Vec<f64>,
    penalties: usize,
    collisions: usize,
    kicks: usize,
    goals: [u32; 2],
    /// Pairs already in contact (a collision counts once).
    touching: Vec<(usize, usize)>,
    /// Robots touching the ball (a kick counts once per touch).
    ball_contacts: Vec<usize>,
}

fn pose_of(a: &[f64; 3]) -> Pose2 {
    Pose2::new(a[0], a[1], a[2])
}

impl SplMatch {
    pub fn new(kit: SplKit, params: SplMatchParams, seed: u64) -> Result<Self, SplMatchError> {
        let n = params.home_starts.len().max(params.away_starts.len());
        if n > usize::from(kit.profile.team_size) {
            return Err(SplMatchError::TeamSize(n, kit.profile.team_size));
        }
        let mut rng = SimRng::seeded(seed);
        let mut home = Vec::new();
        for (i, start) in params.home_starts.iter().enumerate() {
            let mut r = rng.fork(100 + i as u64);
            let prior = pose_of(start);
            let off = Vec2::from_angle(r.range(-std::f64::consts::PI, std::f64::consts::PI))
                * r.range(0.0, params.start_offset);
            let truth = Pose2 {
                position: prior.position + off,
                heading: wrap_angle(prior.heading + r.range(-params.start_turn, params.start_turn)),
            };
            let hidden =
                crate::scenarios::camera_calibration_scenario::hidden_calibration(&kit.calibration, r.next_u64());
            let cameras = agent_cameras(
                &kit,
                params.agent_calibration,
                &hidden,
                params.manual_error,
                params.manual_focal_error,
                &mut r,
            );
            let id = u8::try_from(i + 1).unwrap_or(u8::MAX);
            home.push(SplRobot::new(&kit, id, truth, prior, hidden, cameras, r.fork(1))?);
        }
        let mut away = Vec::new();
        for (i, start) in params.away_starts.iter().enumerate() {
            let mut r = rng.fork(200 + i as u64);
            let hidden = [CameraCalibration::default(); 2];
            let body =
                HumanoidSim::new(kit.body.clone(), kit.model.clone(), &kit.nominal, hidden, pose_of(start), &mut r)?;
            away.push(Opponent { body, rng: r });
        }
        let scene = VisionScene::new(&kit.profile, &kit.vision);
        Ok(Self {
            penalised_until: vec![None; home.len()],
            home,
            away,
            scene,
            ball: Point2::origin(),
            ball_velocity: Vec2::new(0.0, 0.0),
            time: 0.0,
            rng,
            next_sample: 0.0,
            loc_errors: Vec::new(),
            loc_errors_deg: Vec::new(),
            coverage: Vec::new(),
            playing_errors: Vec::new(),
            ball_errors: Vec::new(),
            penalties: 0,
            collisions: 0,
            kicks: 0,
            goals: [0, 0],
            touching: Vec::new(),
            ball_contacts: Vec::new(),
            params,
            kit,
        })
    }

    pub fn time(&self) -> f64 {
        self.time
    }
    /// The step, s.
    pub fn dt(&self) -> f64 {
        self.params.dt
    }
    pub fn home(&self) -> &[SplRobot] {
        &self.home
    }
    /// The home robots, for the station's remote commands and hands.
    pub fn home_mut(&mut self) -> &mut [SplRobot] {
        &mut self.home
    }
    pub fn ball(&self) -> Point2<Field> {
        self.ball
    }
    pub fn score(&self) -> [u32; 2] {
        self.goals
    }
    /// The true poses of the opponents.
    pub fn away_poses(&self) -> Vec<Pose2> {
        self.away.iter().map(|o| o.body.pose()).collect()
    }

    /// One 10 ms step of the world and every robot, each run by its own agent.
    pub fn step(&mut self, timer: &mut impl SplTimer) {
        let shared: Vec<SplShared> = self.home.iter().map(|r| r.agent.shared(self.time)).collect();
        self.advance(|_, r, t, dt, scene, penalised, _| r.step(t, dt, scene, penalised, &shared, timer));
    }

    /// One 10 ms step with the home robots' bodies served to agents
    /// elsewhere: `commands[i]` is the newest command robot `i`'s agent sent
    /// and when (match time); a body whose command is older than
    /// `command_timeout`, or that has none, goes to the safe state. Returns
    /// each robot's sensor frame of this step, as `team`.
    pub fn step_served(
        &mut self,
        commands: &[Option<(HumanoidCommand, f64)>],
        team: touchline_agent::worldstate::TeamColour,
    ) -> Vec<HumanoidSensorFrame> {
        let timeout = self.params.command_timeout;
        let mut frames = Vec::with_capacity(self.home.len());
        self.advance(|i, r, t, dt, scene, penalised, others| {
            let command = match commands.get(i).cloned().flatten() {
                Some((c, at)) if t - at <= timeout => c,
                _ => HumanoidCommand::safe(r.agent.id()),
            };
            frames.push(r.serve(t, dt, scene, penalised, others, &command, team));
            Vec::new()
        });
        frames
    }

    /// Every pose but robot `i`'s (home robots first, then the opponents).
    fn poses_but(&self, i: usize) -> Vec<Pose2> {
        let n = self.home.len() + self.away.len();
        (0..n).filter(|&j| j != i).map(|j| self.body(j).pose()).collect()
    }

    /// One step: each home robot through `robot` (index, robot, time, dt,
    /// scene, penalised, the other robots' poses; returning its
    /// localization updates), the referee, the opponents, contacts, the
    /// ball and the sampled figures.
    #[allow(clippy::type_complexity)]
    fn advance(
        &mut self,
        mut robot: impl FnMut(usize, &mut SplRobot, f64, f64, &VisionScene, bool, &[Pose2]) -> Vec<LocalizationUpdate>,
    ) {
        let t = self.time;
        let dt = self.params.dt;
        self.scene.ball = Some(self.ball);
        if self.kit.vision_mode == VisionMode::Images {
            let home = self
                .home
                .iter()
                .map(|r| OtherRobot { pose: r.body.pose(), team: touchline_agent::worldstate::TeamColour::Cyan });
            let away = self
                .away
                .iter()
                .map(|o| OtherRobot { pose: o.body.pose(), team: touchline_agent::worldstate::TeamColour::Magenta });
            self.scene.robots = home.chain(away).collect();
        }
        for i in 0..self.home.len() {
            if let Some(until) = self.penalised_until[i]
                && t >= until
            {
                self.penalised_until[i] = None;
            }
            let penalised = self.penalised_until[i].is_some();
            let others = self.poses_but(i);
            let r = &mut self.home[i];
            for u in robot(i, r, t, dt, &self.scene, penalised, &others) {
                let truth = r.body.pose();
                self.loc_errors.push(u.pose.position.distance(truth.position));
                self.loc_errors_deg.push(wrap_angle(u.pose.heading - truth.heading).abs().to_degrees());
                self.coverage.push(u.coverage_deg);
            }
            // The referee: now and then a penalty, served at the sideline.
            if !penalised && !r.body.fallen() && self.rng.chance(self.params.penalty_rate * dt) {
                self.penalties += 1;
                self.penalised_until[i] = Some(t + self.params.penalty_time);
                let side = if self.rng.chance(0.5) { 1.0 } else { -1.0 };
                let hw = self.kit.profile.half_width();
                let x = self.rng.range(-self.kit.profile.half_length() + 1.0, -0.5);
                r.body.set_pose(Pose2::new(x, side * hw, -side * std::f64::consts::FRAC_PI_2));
            }
        }
        for o in &mut self.away {
            let local = o.body.pose().to_robot(self.ball);
            let s = self.params.opponent_speed;
            let bearing = local.y.atan2(local.x);
            let cmd = WalkCommand {
                x: if bearing.abs() < 0.5 { s } else { 0.0 },
                y: 0.0,
                theta: (bearing * 1.5).clamp(-1.0, 1.0),
                step_frequency: 2.0,
            };
            let _ = o.body.command_walk(cmd);
            o.body.step(dt, &mut o.rng);
        }
        self.collide();
        self.move_ball(dt);
        self.time += dt;
        if self.time >= self.next_sample {
            self.next_sample += self.params.sample_period;
            for r in &self.home {
                if matches!(r.agent.mode(), SplMode::Striker | SplMode::Supporter) {
                    let truth = r.body.pose();
                    self.playing_errors.push(r.agent.pose().position.distance(truth.position));
                    if let Some(b) = r.agent.ball()
                        && r.agent.shared(self.time).ball_distance.is_some()
                    {
                        self.ball_errors.push(b.distance(self.ball));
                    }
                }
            }
        }
    }

    fn collide(&mut self) {
        let radius = self.kit.profile.robot.radius;
        let n = self.home.len() + self.away.len();
        let mut touching = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let (a, b) = (self.body(i).pose(), self.body(j).pose());
                let d = b.position - a.position;
                let dist = d.norm();
                if dist >= 2.0 * radius || dist <= 0.0 {
                    continue;
                }
                touching.push((i, j));
                let normal = d * (1.0 / dist);
                let va = a.vec_to_field(self.body(i).velocity().linear());
                let vb = b.vec_to_field(self.body(j).velocity().linear());
                let closing = (va - vb).dot(normal);
                if !self.touching.contains(&(i, j)) {
                    self.collisions += 1;
                    let mut rng = self.rng.fork(self.collisions as u64);
                    self.body_mut(i).collide(closing, &mut rng);
                    self.body_mut(j).collide(closing, &mut rng);
                }
                // Push apart, half each.
                let push = normal * ((2.0 * radius - dist) / 2.0);
                let (pa, pb) = (self.body(i).pose(), self.body(j).pose());
                self.body_mut(i).set_pose_keep_motion(Pose2 { position: pa.position - push, heading: pa.heading });
                self.body_mut(j).set_pose_keep_motion(Pose2 { position: pb.position + push, heading: pb.heading });
            }
        }
        self.touching = touching;
    }

    fn body(&self, i: usize) -> &HumanoidSim {
        if i < self.home.len() { &self.home[i].body } else { &self.away[i - self.home.len()].body }
    }

    fn body_mut(&mut self, i: usize) -> &mut HumanoidSim {
        let h = self.home.len();
        if i < h { &mut self.home[i].body } else { &mut self.away[i - h].body }
    }

    fn move_ball(&mut self, dt: f64) {
        let profile = self.kit.profile.clone();
        let reach = profile.robot.radius + profile.ball.radius;
        let mut contacts = Vec::new();
        for i in 0..self.home.len() + self.away.len() {
            let body = self.body(i);
            if body.fallen() {
                continue;
            }
            let pose = body.pose();
            let local = pose.to_robot(self.ball);
            let dist = local.coords().norm();
            if dist >= reach {
                continue;
            }
            let v = body.velocity();
            let forward = pose.vec_to_field(Vec2::new(1.0, 0.0));
            contacts.push(i);
            if local.x > 0.0 && v.vx > 0.02 && !self.ball_contacts.contains(&i) {
                // Walking into it: the kick.
                let speed = self.params.kick_speed * (v.vx / body.params().walk.max_forward).min(1.0);
                let spread = self.rng.gaussian(0.1);
                self.ball_velocity = forward.rotated(spread) * speed;
                self.kicks += 1;
            }
            // Out of the body, at least.
            let out = if dist > 1e-9 { local.coords() * (reach / dist) } else { Vec2::new(reach, 0.0) };
            self.ball = pose.to_field(Point2::new(out.x, out.y));
        }
        self.ball_contacts = contacts;
        let speed = self.ball_velocity.norm();
        if speed > 0.0 {
            let slower = (speed - profile.ball.rolling_deceleration * dt).max(0.0);
            self.ball += self.ball_velocity * dt;
            self.ball_velocity = self.ball_velocity * (slower / speed);
        }
        let (hl, hw) = (profile.half_length(), profile.half_width());
        if self.ball.x.abs() > hl {
            if self.ball.y.abs() < profile.field.goal_width / 2.0 {
                self.goals[usize::from(self.ball.x < 0.0)] += 1;
                self.ball = Point2::origin();
            } else {
                self.ball = Point2::new(self.ball.x.signum() * (hl - 1.0), self.ball.y.clamp(-hw + 0.4, hw - 0.4));
            }
            self.ball_velocity = Vec2::new(0.0, 0.0);
        } else if self.ball.y.abs() > hw {
            self.ball = Point2::new(self.ball.x, self.ball.y.signum() * (hw - 0.4));
            self.ball_velocity = Vec2::new(0.0, 0.0);
        }
    }

    pub fn figures(&self) -> SplMatchFigures {
        let med = |xs: &[f64]| quantile(xs, 0.5);
        let delays: Vec<f64> = self.home.iter().flat_map(|r| r.vision.delays().iter().map(|d| d * 1000.0)).collect();
        let captures: usize = self.home.iter().map(|r| r.vision.capture_times().len()).sum();
        SplMatchFigures {
            agent_calibration: self.params.agent_calibration,
            loc_err_m_median: med(&self.loc_errors),
            loc_err_m_p90: quantile(&self.loc_errors, 0.9),
            loc_err_deg_median: med(&self.loc_errors_deg),
            localizations: self.loc_errors.len(),
            loc_err_m_median_playing: med(&self.playing_errors),
            look_arounds: self.home.iter().map(|r| r.agent.look_arounds()).sum(),
            look_around_coverage_deg_min: self.coverage.iter().copied().reduce(f64::min),
            falls: self.home.iter().map(|r| r.body.falls()).sum::<usize>()
                + self.away.iter().map(|o| o.body.falls()).sum::<usize>(),
            penalties: self.penalties,
            collisions: self.collisions,
            goals_home: self.goals[0],
            goals_away: self.goals[1],
            kicks: self.kicks,
            vision_fps: if self.time > 0.0 { captures as f64 / self.home.len().max(1) as f64 / self.time } else { 0.0 },
            vision_delay_ms_median: med(&delays),
            ball_err_m_median: med(&self.ball_errors),
            agent_errors: self.home.iter().map(|r| r.agent_errors).sum(),
            vision_mode: self.kit.vision_mode,
            image_vision: self.image_vision_score().map(|score| ImageVisionFigures {
                line_precision: score.line_precision(),
                ball_detection_rate: score.ball_detection_rate(),
                ball_false_positives_per_frame: score.ball_false_positives_per_frame(),
                line_points_per_frame: score.line_points as f64 / score.frames.max(1) as f64,
                score,
            }),
        }
    }

    /// Every home robot's image vision scored together; None without images.
    pub fn image_vision_score(&self) -> Option<VisionScore> {
        let mut all: Option<VisionScore> = None;
        for r in &self.home {
            if let Some(images) = r.vision.images() {
                all.get_or_insert_with(VisionScore::default).add(&images.score);
            }
        }
        all
    }

    /// The wall time of every rendered frame and its vision (not deterministic, so no figure).
    pub fn vision_timings(&self) -> Vec<FrameTiming> {
        self.home.iter().filter_map(|r| r.vision.images()).flat_map(|i| i.timings.iter().copied()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kit() -> SplKit {
        SplKit::builtin(Arc::new(crate::fixtures::spl()))
    }

    #[test]
    fn a_short_match_localizes_every_robot_after_its_first_look_around() {
        let mut m = SplMatch::new(kit(), SplMatchParams::builtin(), 3).unwrap();
        while m.time() < 25.0 {
            m.step(&mut Untimed);
        }
        let f = m.figures();
        assert!(f.localizations >= 5, "{f:?}");
        assert!(f.loc_err_m_median.unwrap() < 0.15, "{f:?}");
        assert!(f.look_around_coverage_deg_min.unwrap() >= 270.0, "{f:?}");
        assert!((7.0..=15.0).contains(&f.vision_fps), "{f:?}");
        assert!(f.vision_delay_ms_median.unwrap() > 0.0);
        assert_eq!(f.agent_errors, 0);
    }

    #[test]
    fn a_kidnapped_robot_relocalises_by_look_around() {
        let kit = kit();
        let truth = Pose2::new(-2.0, 1.0, 0.3);
        let hidden = [CameraCalibration::default(); 2];
        let mut r = SplRobot::new(&kit, 1, truth, truth, hidden, kit.nominal.clone(), SimRng::seeded(5)).unwrap();
        let mut scene = VisionScene::new(&kit.profile, &kit.vision);
        scene.ball = None;
        let mut t = 0.0;
        let mut updates = Vec::new();
        let run = |r: &mut SplRobot, until: f64, t: &mut f64, updates: &mut Vec<LocalizationUpdate>| {
            while *t < until {
                updates.extend(r.step(*t, 0.01, &scene, false, &[], &mut Untimed));
                *t += 0.01;
            }
        };
        run(&mut r, 15.0, &mut t, &mut updates);
        assert!(!updates.is_empty(), "localized at the start");
        let looks = r.agent.look_arounds();
        // Carried off, unknown to it.
        r.body.set_pose(Pose2::new(-3.0, -1.5, 1.5));
        updates.clear();
        run(&mut r, 50.0, &mut t, &mut updates);
        assert!(r.agent.look_arounds() > looks, "the poor fit called a look-around");
        let last = updates.last().expect("relocalized");
        let truth = r.body.pose();
        assert!(r.agent.pose().position.distance(truth.position) < 0.2, "{:?} vs {truth:?} ({last:?})", r.agent.pose());
    }
}
