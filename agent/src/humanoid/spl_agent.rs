//! The SPL humanoid agent's cycle (thesis §5.1.1.1, every 10 ms):
//! proprioception through [`HumanoidBody::cycle`] (joint angles and IMU to
//! camera poses, recorded for Algorithm 10), perception by projecting each
//! delivered frame's pixels to the ground through the pose of its capture
//! time with the robot's *own* camera calibration, odometry from the walk,
//! and localization by look-around (§5.2.3: [`crate::humanoid::look_around`] gathers
//! the cloud, [`crate::humanoid::spl_localizer`] estimates the pose while the agent
//! stands and waits). A look-around is due at the start, after a get-up,
//! after a penalty, when the believed pose fits the seen lines poorly and
//! after a long time without one. Play is modest: the robot nearest the
//! ball walks behind it and through it towards the goal (the kick); the
//! others keep to their places. Parameters: `assets/agent/spl.toml`.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::{Field, Point2, Pose2, Robot, Twist2, Vec2, wrap_angle};
use crate::humanoid::body_model::{BodyModel, CameraId};
use crate::humanoid::camera_pose::ImuAngles;
use crate::humanoid::humanoid_body::{HumanoidBody, HumanoidBodyError, HumanoidBodyInput};
use crate::humanoid::kinematics::JointAngles;
use crate::humanoid::look_around::{GroundView, LookAround, LookAroundParams};
use crate::humanoid::pose_history::PoseHistoryParams;
use crate::humanoid::projection::CameraParams;
use crate::humanoid::spl_localizer::{LocalizationRequest, LocalizationResult, SplLocalizer, SplLocalizerParams};
use crate::humanoid::vision_frame::VisionFrame;
use crate::league::LeagueProfile;
use crate::localization::distance_map::{DistanceMap, DistanceMapParams};
use crate::motion::walk_primitives::WalkCommand;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QualityParams {
    pub error_width: f64,
    pub min_points: usize,
    pub smoothing: f64,
    pub threshold: f64,
    pub min_interval: f64,
    pub max_interval: f64,
    pub accept_quality: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlayParams {
    pub step_frequency: f64,
    pub approach_distance: f64,
    pub align_position: f64,
    pub align_heading: f64,
    pub position_gain: f64,
    pub turn_gain: f64,
    pub ball_memory: f64,
    pub search_turn: f64,
    pub scan_amplitude: f64,
    pub scan_period: f64,
    pub scan_pitch: f64,
    pub near_pitch: f64,
    pub pitch_per_metre: f64,
    pub home: Vec<[f64; 2]>,
    pub ball_attraction: f64,
}

/// `assets/agent/spl.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SplAgentParams {
    pub map: DistanceMapParams,
    pub look_around: LookAroundParams,
    pub localizer: SplLocalizerParams,
    pub quality: QualityParams,
    pub play: PlayParams,
}

impl SplAgentParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        p.look_around.validate(source_name)?;
        p.localizer.validate(source_name)?;
        if !(p.map.resolution > 0.0 && p.map.resolution <= DistanceMap::MAX_RESOLUTION) {
            return Err(invalid(source_name, "map.resolution must be in (0, 0.05]"));
        }
        let q = &p.quality;
        if !(q.smoothing > 0.0 && q.smoothing <= 1.0 && q.error_width > 0.0 && q.min_interval >= 0.0) {
            return Err(invalid(source_name, "quality: need 0 < smoothing <= 1, error_width > 0, min_interval >= 0"));
        }
        if q.max_interval.is_nan() || q.max_interval <= q.min_interval {
            return Err(invalid(source_name, "quality.max_interval must exceed quality.min_interval"));
        }
        let pl = &p.play;
        if !(pl.step_frequency > 0.0 && pl.scan_period > 0.0 && pl.ball_memory > 0.0) {
            return Err(invalid(source_name, "play: step_frequency, scan_period and ball_memory must be positive"));
        }
        if pl.home.is_empty() {
            return Err(invalid(source_name, "play.home needs at least one place"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../assets/agent/spl.toml"), "assets/agent/spl.toml")
            .expect("the built-in SPL agent parameters are valid")
    }
}

/// What a team mate shares (in the simulator, passed in-process).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SplShared {
    pub id: u8,
    /// Its distance to the ball as it believes; None when it sees none or cannot play.
    pub ball_distance: Option<f64>,
}

/// One cycle's inputs.
#[derive(Clone, Copy, Debug)]
pub struct SplAgentInput<'a> {
    pub time: f64,
    pub joints: &'a JointAngles,
    pub imu: ImuAngles,
    pub fallen: bool,
    /// The GameController says this robot is penalised.
    pub penalised: bool,
    /// The walk's odometry since the last cycle, robot frame.
    pub odometry: Twist2,
    pub frames: &'a [VisionFrame],
    pub teammates: &'a [SplShared],
}

/// What the agent is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum SplMode {
    Fallen,
    Penalised,
    LookingAround,
    WaitingForLocalizer,
    Striker,
    Supporter,
}

/// One cycle's orders to the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplAgentOutput {
    pub walk: WalkCommand,
    /// [yaw, pitch] targets, rad.
    pub head: [f64; 2],
    pub mode: SplMode,
}

/// A localizer result the agent applied: its belief then.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LocalizationUpdate {
    pub time: f64,
    pub pose: Pose2,
    pub quality: f64,
    pub points: usize,
    pub coverage_deg: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SplAgentError {
    #[error(transparent)]
    Body(#[from] HumanoidBodyError),
    #[error("the body model has no {0} joint")]
    MissingJoint(&'static str),
}

/// Relative pose of `b` in `a`'s robot frame (x, y in `a`'s frame, heading relative).
fn relative(a: Pose2, b: Pose2) -> Pose2 {
    let r = a.to_robot(b.position);
    Pose2 { position: Point2::new(r.x, r.y), heading: wrap_angle(b.heading - a.heading) }
}

/// `a` followed by the relative pose `rel`.
fn compose(a: Pose2, rel: Pose2) -> Pose2 {
    Pose2 {
        position: a.to_field(Point2::new(rel.position.x, rel.position.y)),
        heading: wrap_angle(a.heading + rel.heading),
    }
}

/// A frame on the ground: capture time, odometry pose then, line points and posts (robot frame then).
type ProjectedView = (f64, Pose2, Vec<Point2<Robot>>, Vec<Point2<Robot>>);

enum Localizing {
    /// Nothing under way.
    Idle,
    /// Looking around; the cloud is gathered in the robot frame of odometry pose `origin`.
    Looking { look: Box<LookAround>, origin: Pose2 },
    /// Waiting for the localizer's answer to request `id`; the cloud was
    /// taken in the robot frame of odometry pose `origin`.
    Waiting { id: u64, origin: Pose2, coverage_deg: f64 },
}

pub struct SplAgent {
    id: u8,
    params: SplAgentParams,
    profile: Arc<LeagueProfile>,
    body: HumanoidBody,
    map: Arc<DistanceMap>,
    localizer: SplLocalizer,
    head_yaw: crate::humanoid::body_model::JointId,
    head_pitch: crate::humanoid::body_model::JointId,
    half_fov: f64,
    /// Believed pose on the field.
    pose: Pose2,
    /// Pure dead reckoning since the start (never corrected), with its recent history.
    odometry_pose: Pose2,
    odometry_history: Vec<(f64, Pose2)>,
    localizing: Localizing,
    due: bool,
    retried: bool,
    next_request: u64,
    last_localized: f64,
    quality: f64,
    was_fallen: bool,
    was_penalised: bool,
    /// Back from a penalty: only the own half is known (the robot re-enters at its sideline).
    own_half_prior: bool,
    ball: Option<(Point2<Field>, f64)>,
    look_arounds: usize,
    updates: Vec<LocalizationUpdate>,
    mode: SplMode,
    /// The newest frame's line points, robot frame: the station's layer.
    last_lines: Vec<Point2<Robot>>,
}

impl SplAgent {
    /// Robot `id` (1-based) with its own camera calibration `cameras`, its
    /// belief starting at `prior` (where the robot is set down).
    #[allow(clippy::too_many_arguments)] // each is one file's content or one robot's fact
    pub fn new(
        id: u8,
        params: SplAgentParams,
        profile: Arc<LeagueProfile>,
        map: Arc<DistanceMap>,
        model: BodyModel,
        cameras: CameraParams,
        history: PoseHistoryParams,
        prior: Pose2,
    ) -> Result<Self, SplAgentError> {
        let head_yaw = model.joint_id("HeadYaw").ok_or(SplAgentError::MissingJoint("HeadYaw"))?;
        let head_pitch = model.joint_id("HeadPitch").ok_or(SplAgentError::MissingJoint("HeadPitch"))?;
        let i = &cameras.top.intrinsics;
        let half_fov = (f64::from(i.image_size[0]) / 2.0 * i.pixel_size / i.focal_length).atan();
        let body = HumanoidBody::new(model, cameras, history)?;
        let localizer = SplLocalizer::new(params.localizer.clone(), map.clone(), &profile);
        Ok(Self {
            id,
            params,
            profile,
            body,
            map,
            localizer,
            head_yaw,
            head_pitch,
            half_fov,
            pose: prior,
            odometry_pose: Pose2::default(),
            odometry_history: Vec::new(),
            localizing: Localizing::Idle,
            due: true,
            retried: false,
            next_request: 1,
            last_localized: f64::NEG_INFINITY,
            quality: 1.0,
            was_fallen: false,
            was_penalised: false,
            own_half_prior: false,
            ball: None,
            look_arounds: 0,
            updates: Vec::new(),
            mode: SplMode::LookingAround,
            last_lines: Vec::new(),
        })
    }

    pub fn id(&self) -> u8 {
        self.id
    }
    /// Believed pose.
    pub fn pose(&self) -> Pose2 {
        self.pose
    }
    /// Dead reckoning since the start, never corrected.
    pub fn odometry_pose(&self) -> Pose2 {
        self.odometry_pose
    }
    pub fn ball(&self) -> Option<Point2<Field>> {
        self.ball.map(|b| b.0)
    }
    /// The line points of the newest frame, robot frame (for the station).
    pub fn line_points(&self) -> &[Point2<Robot>] {
        &self.last_lines
    }

    pub fn mode(&self) -> SplMode {
        self.mode
    }
    pub fn look_arounds(&self) -> usize {
        self.look_arounds
    }
    /// Smoothed fit of the seen lines at the believed pose.
    pub fn quality(&self) -> f64 {
        self.quality
    }
    pub fn body(&self) -> &HumanoidBody {
        &self.body
    }
    /// New camera calibration (the calibration panel's).
    pub fn set_cameras(&mut self, cameras: CameraParams) -> Result<(), SplAgentError> {
        Ok(self.body.set_cameras(cameras)?)
    }
    /// The results applied since the last call.
    pub fn take_updates(&mut self) -> Vec<LocalizationUpdate> {
        std::mem::take(&mut self.updates)
    }
    /// Asks for a look-around at the next chance (a role's decision, a test).
    pub fn request_look_around(&mut self) {
        self.due = true;
    }

    /// What this robot tells its team mates.
    pub fn shared(&self, time: f64) -> SplShared {
        let playing = matches!(self.mode, SplMode::Striker | SplMode::Supporter);
        let ball_distance = self
            .ball
            .filter(|&(_, t)| playing && time - t <= self.params.play.ball_memory)
            .map(|(b, _)| b.distance(self.pose.position));
        SplShared { id: self.id, ball_distance }
    }

    /// One cycle of the localizer process that this agent drives. On a
    /// robot it runs beside the agent (the thesis' separate process); the
    /// host calls it once per agent cycle. True when it estimated a pose.
    pub fn run_localizer(&mut self) -> bool {
        self.localizer.step()
    }

    /// The localizer's flags for one cycle, its computation left to the
    /// caller's thread: the request it read, to answer through
    /// [`Self::deliver_localization`] with [`Self::localizer_worker`]'s result.
    pub fn poll_localizer(&mut self) -> Option<LocalizationRequest> {
        self.localizer.step_detached()
    }

    pub fn deliver_localization(&mut self, result: LocalizationResult) {
        self.localizer.deliver(result);
    }

    /// A localizer that computes only, for a thread of its own.
    pub fn localizer_worker(&self) -> SplLocalizer {
        self.localizer.worker()
    }

    fn odometry_at(&self, time: f64) -> Pose2 {
        self.odometry_history
            .iter()
            .min_by(|a, b| (a.0 - time).abs().total_cmp(&(b.0 - time).abs()))
            .map_or(self.odometry_pose, |e| e.1)
    }

    /// The agent cycle.
    pub fn cycle(&mut self, input: SplAgentInput<'_>) -> Result<SplAgentOutput, SplAgentError> {
        let t = input.time;
        self.body.cycle(HumanoidBodyInput { time: t, joints: input.joints, imu: input.imu, fallen: input.fallen })?;
        let head = [input.joints.get(self.head_yaw).unwrap_or(0.0), input.joints.get(self.head_pitch).unwrap_or(0.0)];
        // Odometry: the belief and the dead-reckoning pose move alike.
        if !input.fallen {
            self.pose = self.pose.moved_by(input.odometry);
            self.odometry_pose = self.odometry_pose.moved_by(input.odometry);
        }
        self.odometry_history.push((t, self.odometry_pose));
        let keep_from = t - self.body.history(CameraId::Top).params().duration;
        self.odometry_history.retain(|e| e.0 >= keep_from);

        // Perception: each frame's pixels through its capture-time pose.
        let mut views: Vec<ProjectedView> = Vec::new();
        for f in input.frames {
            let Ok(lines) = self.body.project_frame(f.camera, f.capture_time, &f.line_pixels) else { continue };
            let lines: Vec<Point2<Robot>> = lines.into_iter().filter_map(Result::ok).collect();
            let posts = self
                .body
                .project_frame(f.camera, f.capture_time, &f.posts)
                .map(|v| v.into_iter().filter_map(Result::ok).collect())
                .unwrap_or_default();
            let odo = self.odometry_at(f.capture_time);
            // The believed pose at capture: now, taken back by the odometry since.
            let at_capture = compose(self.pose, relative(self.odometry_pose, odo));
            if let Some(b) = f.ball.and_then(|px| self.body.project_frame(f.camera, f.capture_time, &[px]).ok())
                && let Some(Ok(b)) = b.first()
            {
                self.ball = Some((at_capture.to_field(*b), f.capture_time));
            }
            self.last_lines.clone_from(&lines);
            views.push((f.capture_time, odo, lines, posts));
        }

        // Triggers.
        if input.fallen || input.penalised {
            self.abort_localizing();
            self.mode = if input.fallen { SplMode::Fallen } else { SplMode::Penalised };
            self.was_fallen |= input.fallen;
            self.was_penalised |= input.penalised;
            return Ok(SplAgentOutput { walk: WalkCommand::STAND, head: [0.0, 0.0], mode: self.mode });
        }
        if std::mem::take(&mut self.was_penalised) {
            self.own_half_prior = true;
            self.due = true;
        }
        if std::mem::take(&mut self.was_fallen) {
            self.due = true;
        }
        let playing = matches!(self.localizing, Localizing::Idle);
        if playing {
            self.monitor_quality(&views);
            let since = t - self.last_localized;
            let q = &self.params.quality;
            if (self.quality < q.threshold && since >= q.min_interval) || since >= q.max_interval {
                self.due = true;
            }
        }
        if self.due && playing {
            self.due = false;
            self.retried = false;
            self.start_look_around(t);
        }

        // Localization in progress: stand, look, wait.
        match &mut self.localizing {
            Localizing::Looking { look: la, origin } => {
                let origin = *origin;
                let gv: Vec<GroundView<'_>> = views
                    .iter()
                    .map(|(ct, odo, lines, posts)| GroundView {
                        capture_time: *ct,
                        motion: relative(origin, *odo),
                        lines,
                        posts,
                    })
                    .collect();
                let order = la.cycle(t, head, &gv);
                if order.finished {
                    let Localizing::Looking { look: la, .. } =
                        std::mem::replace(&mut self.localizing, Localizing::Idle)
                    else {
                        unreachable!("matched above")
                    };
                    let cloud = la.into_cloud();
                    let id = self.next_request;
                    self.next_request += 1;
                    let (prior, prior_heading) = if std::mem::take(&mut self.own_half_prior) {
                        (Pose2::new(-self.profile.half_length() / 2.0, 0.0, 0.0), false)
                    } else {
                        (self.pose, true)
                    };
                    let request =
                        LocalizationRequest { lines: cloud.lines, posts: cloud.posts, prior, prior_heading, id };
                    // An aborted request's start flag was lowered, so this one is taken.
                    if self.localizer.request(request).is_ok() {
                        self.localizing = Localizing::Waiting { id, origin, coverage_deg: cloud.coverage_deg };
                    } else {
                        self.due = true;
                    }
                }
                self.mode = SplMode::LookingAround;
                return Ok(SplAgentOutput { walk: WalkCommand::STAND, head: order.head, mode: self.mode });
            }
            Localizing::Waiting { .. } => {
                if let Some(r) = self.localizer.take_result() {
                    self.apply(r, t);
                }
                if !matches!(self.localizing, Localizing::Idle) {
                    self.mode = SplMode::WaitingForLocalizer;
                    let pitch = self.params.look_around.head_pitch;
                    return Ok(SplAgentOutput { walk: WalkCommand::STAND, head: [0.0, pitch], mode: self.mode });
                }
            }
            Localizing::Idle => {}
        }
        Ok(self.play(t, input.teammates))
    }

    fn start_look_around(&mut self, t: f64) {
        self.look_arounds += 1;
        let look = Box::new(LookAround::start(self.params.look_around.clone(), self.half_fov, t));
        self.localizing = Localizing::Looking { look, origin: self.odometry_pose };
    }

    /// A fall or a penalty: the views so far show another place. A request
    /// already read by the localizer still finishes; its id no longer
    /// matches, so `apply` ignores it.
    fn abort_localizing(&mut self) {
        self.localizing = Localizing::Idle;
        self.localizer.cancel();
    }

    fn apply(&mut self, r: LocalizationResult, t: f64) {
        let Localizing::Waiting { id, origin, coverage_deg } = self.localizing else { return };
        if r.id != id {
            return;
        }
        self.localizing = Localizing::Idle;
        match r.pose {
            Some(pose) if r.quality >= self.params.quality.accept_quality || self.retried => {
                // The cloud's frame is the odometry pose `origin`; carry it to now.
                self.pose = compose(pose, relative(origin, self.odometry_pose));
                self.last_localized = t;
                self.quality = r.quality;
                self.updates.push(LocalizationUpdate {
                    time: t,
                    pose: self.pose,
                    quality: r.quality,
                    points: r.points,
                    coverage_deg,
                });
            }
            _ => {
                // Poor or no estimate: look again once before going on.
                if !self.retried {
                    self.retried = true;
                    self.start_look_around(t);
                } else {
                    self.last_localized = t;
                }
            }
        }
    }

    /// The fit of each frame's line points at the believed pose, smoothed.
    fn monitor_quality(&mut self, views: &[ProjectedView]) {
        let q = &self.params.quality;
        let c2 = q.error_width.powi(2);
        for (_, odo, lines, _) in views {
            if lines.len() < q.min_points {
                continue;
            }
            let at = compose(self.pose, relative(self.odometry_pose, *odo));
            let err: f64 = lines
                .iter()
                .map(|p| {
                    let d = self.map.distance(at.to_field(*p));
                    1.0 - c2 / (c2 + d * d)
                })
                .sum::<f64>()
                / lines.len() as f64;
            self.quality += q.smoothing * ((1.0 - err) - self.quality);
        }
    }

    /// Walk velocities (fractions) towards `target` in the robot frame, turning to `face`.
    fn walk_to(&self, target: Point2<Field>, face: f64) -> WalkCommand {
        let pl = &self.params.play;
        let local = self.pose.to_robot(target);
        let v = Vec2::<Robot>::new(local.x, local.y) * pl.position_gain;
        let v = if v.norm() > 1.0 { v.normalized() } else { v };
        let turn = (wrap_angle(face - self.pose.heading) * pl.turn_gain).clamp(-1.0, 1.0);
        WalkCommand { x: v.x, y: v.y, theta: turn, step_frequency: pl.step_frequency }
    }

    fn play(&mut self, t: f64, teammates: &[SplShared]) -> SplAgentOutput {
        let pl = self.params.play.clone();
        let ball = self.ball.filter(|&(_, seen)| t - seen <= pl.ball_memory).map(|b| b.0);
        let Some(ball) = ball else {
            // Lost ball: turn on the spot and scan.
            self.mode = SplMode::Supporter;
            let yaw = pl.scan_amplitude * (std::f64::consts::TAU * t / pl.scan_period).sin();
            let walk = WalkCommand { x: 0.0, y: 0.0, theta: pl.search_turn, step_frequency: pl.step_frequency };
            return SplAgentOutput { walk, head: [yaw, pl.scan_pitch], mode: self.mode };
        };
        let mine = ball.distance(self.pose.position);
        let striker = teammates
            .iter()
            .filter(|m| m.id != self.id)
            .filter_map(|m| m.ball_distance.map(|d| (d, m.id)))
            .all(|(d, id)| (mine, self.id) < (d, id));
        let local = self.pose.to_robot(ball);
        let yaw = local.y.atan2(local.x).clamp(-2.0, 2.0);
        let pitch = (pl.near_pitch - pl.pitch_per_metre * mine).clamp(0.0, pl.near_pitch);
        let walk = if striker {
            self.mode = SplMode::Striker;
            let goal = self.profile.opponent_goal();
            let dir = (goal - ball).normalized();
            let behind = ball - dir * pl.approach_distance;
            let aligned = self.pose.position.distance(behind) < pl.align_position
                || (local.x > 0.0 && local.y.abs() < pl.align_position && mine < pl.approach_distance * 1.5);
            let facing = wrap_angle(dir.angle() - self.pose.heading).abs() < pl.align_heading;
            if aligned && facing {
                // The kick: walk through the ball towards the goal.
                self.walk_to(ball + dir * pl.approach_distance, dir.angle())
            } else {
                self.walk_to(behind, (ball - self.pose.position).angle())
            }
        } else {
            self.mode = SplMode::Supporter;
            let home = pl.home[(usize::from(self.id) + pl.home.len() - 1) % pl.home.len()];
            let place = Point2::<Field>::new(home[0], home[1]) + (ball - Point2::origin()) * pl.ball_attraction;
            let cmd = self.walk_to(place, (ball - self.pose.position).angle());
            if self.pose.position.distance(place) < pl.align_position {
                WalkCommand { x: 0.0, y: 0.0, ..cmd }
            } else {
                cmd
            }
        };
        SplAgentOutput { walk, head: [yaw, pitch], mode: self.mode }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_parameters_load_and_bad_ones_are_refused() {
        let p = SplAgentParams::builtin();
        assert_eq!(p.look_around.head_yaws.len(), 6);
        let text = include_str!("../../../assets/agent/spl.toml");
        let e = SplAgentParams::from_toml(&text.replace("frames_per_pose = 2", "frames_per_pose = 0"), "s.toml");
        assert!(e.unwrap_err().message.contains("frames_per_pose"));
        let e = SplAgentParams::from_toml(&text.replace("resolution = 0.02", "resolution = 0.2"), "s.toml");
        assert!(e.unwrap_err().message.contains("resolution"));
    }

    #[test]
    fn relative_and_compose_are_inverse() {
        let a = Pose2::new(1.0, -2.0, 0.7);
        let b = Pose2::new(-0.5, 0.3, -2.9);
        let c = compose(a, relative(a, b));
        assert!(c.position.distance(b.position) < 1e-12 && wrap_angle(c.heading - b.heading).abs() < 1e-12);
    }
}
