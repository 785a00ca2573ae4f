//! The simulated world: holonomic robots with velocity and acceleration
//! limits, a ball with rolling friction, kicks (lobs fly in 3D, see
//! [`crate::world::ball_flight`]) and collisions, the body watchdog, and the
//! referee. One [`Simulator::step`] is one physics step.

use crate::params::SimParams;
use crate::sensors::goalkeeper_sensors::GoalkeeperSensors;
use crate::sensors::heading_sensor::{HeadingReading, ImuState, MagneticField};
use crate::sensors::msl_sensors;
use crate::world::ball_flight::{self, FlightStep, Vertical};
use crate::world::msl_body::MslBody;
use crate::world::opponents::OpponentTeam;
use crate::world::referee::{BallEvent, Foul, PenaltyChanges, Referee};
use std::sync::Arc;
use touchline_agent::frames::{Field, Point2, Pose2, Twist2, Vec2, wrap_angle};
use touchline_agent::league::{LeagueProfile, LineFeature};
use touchline_agent::math::rng::SimRng;
use touchline_agent::messages::{ActuatorCommand, RefereeSignal, SensorFrame};
use touchline_agent::remote::grabber::GrabberMode;
use touchline_agent::truth::{GroundTruth, TruthRobot};
use touchline_agent::worldstate::{RobotId, TeamColour};

/// Salt of the random stream that places the magnetic disturbances.
const MAGNETIC_FIELD_SALT: u64 = 0x4D41_474E;

/// A kicked ball starts this far clear of the grabber, m, so it is not caught again.
const KICK_CLEARANCE: f64 = 0.02;
/// Salts of the random streams beside the robots' own.
const OPPONENT_STREAM: u64 = 0x0bb0;
const GOALKEEPER_STREAM: u64 = 0x6001;
/// Salt of the bodies' own streams (grabber-arm noise), forked after all the
/// others so that adding them left every older stream as it was.
const MSL_BODY_STREAM: u64 = 0xB0D1_0000;

/// The team whose field frame is the world frame: it defends the −x goal.
pub const HOME_TEAM: TeamColour = TeamColour::Cyan;
pub const AWAY_TEAM: TeamColour = TeamColour::Magenta;

/// One simulated body.
#[derive(Clone, Debug)]
pub struct SimRobot {
    pub team: TeamColour,
    pub id: RobotId,
    /// World frame.
    pub pose: Pose2,
    pub velocity: Vec2<Field>,
    pub omega: f64,
    pub command: ActuatorCommand,
    /// Simulator time of the last command; −∞ before the first.
    pub last_command_at: f64,
    pub battery: f64,
    /// True displacement since the last sensor frame, robot frame, with slip.
    odometry: Twist2,
    pub(crate) imu: ImuState,
    pub(crate) rng: SimRng,
    /// Batteries, kicker capacitors and grabber arms.
    pub body: MslBody,
}

impl SimRobot {
    /// Whether the body's watchdog has stopped it.
    pub fn watchdog_stopped(&self, now: f64, timeout: f64) -> bool {
        now - self.last_command_at > timeout
    }
}

#[derive(Clone, Debug, Default)]
pub struct SimBall {
    pub position: Point2<Field>,
    pub velocity: Vec2<Field>,
    /// Index of the robot holding it in its grabber.
    pub held_by: Option<usize>,
    pub last_touch: Option<TeamColour>,
    /// Index of the robot that touched it last.
    pub last_touch_robot: Option<usize>,
    pub last_touch_time: f64,
    /// Height and vertical speed: zero while it rolls.
    pub vertical: Vertical,
}

/// A kick as it left the grabber, for the match figures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KickEvent {
    pub team: TeamColour,
    pub robot: RobotId,
    pub time: f64,
    pub position: Point2<Field>,
    pub velocity: Vec2<Field>,
    pub vertical_speed: f64,
}

/// The whole simulated match.
pub struct Simulator {
    pub profile: Arc<LeagueProfile>,
    pub params: SimParams,
    pub(crate) features: Vec<LineFeature>,
    time: f64,
    steps: u64,
    robots: Vec<SimRobot>,
    ball: SimBall,
    referee: Referee,
    opponents: OpponentTeam,
    pub(crate) goalkeeper: GoalkeeperSensors,
    /// Robot pairs touching in the last step, to count new contacts only.
    contacts: Vec<bool>,
    collisions: u64,
    /// New contacts that involved a home robot.
    home_collisions: u64,
    /// Pushes found this step, for the referee.
    fouls: Vec<Foul>,
    kicks: u64,
    last_kick: Option<KickEvent>,
    magnetic: MagneticField,
}

impl Simulator {
    /// A match at kick-off. The same `seed` gives the same match.
    pub fn new(profile: Arc<LeagueProfile>, params: SimParams, seed: u64) -> Self {
        let mut rng = SimRng::seeded(seed);
        let n = profile.team_size as usize;
        let mut robots = Vec::with_capacity(2 * n);
        for team in [HOME_TEAM, AWAY_TEAM] {
            for i in 0..n {
                let id = i as RobotId + 1;
                let own = initial_position(&profile, id);
                let pose = if team == HOME_TEAM { own } else { own.mirrored() };
                robots.push(SimRobot {
                    team,
                    id,
                    pose,
                    velocity: Vec2::zero(),
                    omega: 0.0,
                    command: ActuatorCommand { robot: id, ..Default::default() },
                    last_command_at: f64::NEG_INFINITY,
                    battery: 1.0,
                    odometry: Twist2::ZERO,
                    imu: ImuState::default(),
                    rng: rng.fork(robots.len() as u64 + 1),
                    body: MslBody::new(&params.msl_body, SimRng::seeded(0)),
                });
            }
        }
        let features = profile.line_features();
        let magnetic = MagneticField::new(&params.heading, &profile, &mut rng.fork(MAGNETIC_FIELD_SALT));
        let referee = Referee::new(params.referee.clone());
        let opponents = OpponentTeam::new(params.opponents.clone(), rng.fork(OPPONENT_STREAM));
        let goalkeeper = GoalkeeperSensors::new(params.goalkeeper_sensors.clone(), rng.fork(GOALKEEPER_STREAM));
        for (k, r) in robots.iter_mut().enumerate() {
            r.body = MslBody::new(&params.msl_body, rng.fork(MSL_BODY_STREAM + k as u64));
        }
        let pairs = robots.len() * robots.len();
        Simulator {
            profile,
            params,
            features,
            time: 0.0,
            steps: 0,
            robots,
            ball: SimBall::default(),
            referee,
            opponents,
            goalkeeper,
            contacts: vec![false; pairs],
            collisions: 0,
            home_collisions: 0,
            fouls: Vec::new(),
            kicks: 0,
            last_kick: None,
            magnetic,
        }
    }

    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn robots(&self) -> &[SimRobot] {
        &self.robots
    }
    pub fn ball(&self) -> &SimBall {
        &self.ball
    }
    pub fn referee_signal(&self) -> RefereeSignal {
        self.referee.signal()
    }
    /// Obeys an outside referee's calls while `Some` (its own automaton
    /// stops judging; the ball stays put out of play), or its own again.
    pub fn set_external_referee(&mut self, signal: Option<RefereeSignal>) {
        self.referee.set_external(signal);
    }
    /// The robots the outside referee has sent off: carried to the touch
    /// line at the next step, and back when they leave the list.
    pub fn set_external_penalties(&mut self, off: &[(TeamColour, RobotId)]) {
        self.referee.set_external_penalties(off);
    }
    /// Switches the built-in opposing team on or off (off: its robots stand).
    pub fn set_opponents_enabled(&mut self, enabled: bool) {
        self.opponents.enabled = enabled;
    }

    /// New robot-robot contacts so far.
    pub fn collisions(&self) -> u64 {
        self.collisions
    }
    /// Contacts a home robot was in.
    pub fn home_collisions(&self) -> u64 {
        self.home_collisions
    }
    /// Kicks so far and the latest one.
    pub fn kicks(&self) -> (u64, Option<KickEvent>) {
        (self.kicks, self.last_kick)
    }
    pub fn referee(&self) -> &Referee {
        &self.referee
    }

    pub fn robot_index(&self, team: TeamColour, id: RobotId) -> Option<usize> {
        self.robots.iter().position(|r| r.team == team && r.id == id)
    }

    /// Whether a sensor frame is due after the step just taken.
    pub fn frame_due(&self) -> bool {
        let per_frame = (self.params.frame_period / self.params.physics_dt).round().max(1.0) as u64;
        self.steps.is_multiple_of(per_frame)
    }

    /// Delivers an actuator command to a body; it holds until replaced or
    /// until the watchdog times out.
    pub fn command(&mut self, team: TeamColour, id: RobotId, command: ActuatorCommand) {
        if let Some(i) = self.robot_index(team, id) {
            let mut cmd = sanitize(command);
            let r = &mut self.robots[i];
            // The grabber's microcontroller takes the mode and a calibration
            // as they come; the calibration once, not again every step.
            r.body.set_mode(cmd.grabber.unwrap_or(if cmd.dribbler { GrabberMode::Grab } else { GrabberMode::Off }));
            if let Some(which) = cmd.grabber_calibrate.take() {
                r.body.calibrate(which);
            }
            r.command = cmd;
            r.last_command_at = self.time;
        }
    }

    /// The sensor frame of one robot now, and resets its odometry.
    pub fn sense(&mut self, team: TeamColour, id: RobotId) -> Option<SensorFrame> {
        let i = self.robot_index(team, id)?;
        Some(msl_sensors::sense(self, i))
    }

    /// The compass's disturbance over the field.
    pub fn magnetic_field(&self) -> &MagneticField {
        &self.magnetic
    }

    /// Robot `i`'s IMU and compass now, given its latest heading feedback.
    pub(crate) fn read_heading(&mut self, i: usize) -> HeadingReading {
        let (time, timeout) = (self.time, self.params.body.command_timeout);
        let r = &mut self.robots[i];
        let feedback = if r.watchdog_stopped(time, timeout) { None } else { r.command.localization_heading };
        r.imu.read(&self.params.heading, &self.magnetic, r.pose, time, feedback, &mut r.rng)
    }

    /// Picks a robot up and puts it down at `pose` (world frame), at rest.
    /// The wheels record nothing of the jump; the IMU's gyro feels the turn,
    /// so its error stays as it was. Returns whether the robot exists.
    pub fn teleport(&mut self, team: TeamColour, id: RobotId, pose: Pose2) -> bool {
        let Some(i) = self.robot_index(team, id) else { return false };
        if self.ball.held_by == Some(i) {
            self.ball.held_by = None;
        }
        let r = &mut self.robots[i];
        r.pose = pose;
        r.velocity = Vec2::zero();
        r.omega = 0.0;
        true
    }

    pub(crate) fn take_odometry(&mut self, i: usize) -> Twist2 {
        std::mem::replace(&mut self.robots[i].odometry, Twist2::ZERO)
    }
    pub(crate) fn robot_mut(&mut self, i: usize) -> &mut SimRobot {
        &mut self.robots[i]
    }
    #[cfg(test)]
    pub(crate) fn ball_mut(&mut self) -> &mut SimBall {
        &mut self.ball
    }
    #[cfg(test)]
    pub(crate) fn set_time_for_tests(&mut self, time: f64) {
        self.time = time;
    }

    /// Puts the ball at rest on the ground at `position` (scenarios, tests).
    pub fn place_ball(&mut self, position: Point2<Field>) {
        self.ball = SimBall { position, last_touch_time: self.time, ..SimBall::default() };
    }

    /// Sends the ball off from where it lies as a kick by `team` would: a
    /// ground velocity and an upward speed (scenarios, tests).
    pub fn launch_ball(&mut self, velocity: Vec2<Field>, vertical_speed: f64, team: TeamColour) {
        self.ball.held_by = None;
        self.ball.velocity = velocity;
        self.ball.vertical = Vertical { height: 0.0, speed: vertical_speed.max(0.0) };
        self.ball.last_touch = Some(team);
        self.ball.last_touch_time = self.time;
    }

    /// Everything as it really is, in the world frame.
    pub fn truth(&self) -> GroundTruth {
        GroundTruth {
            time: self.time,
            robots: self
                .robots
                .iter()
                .map(|r| TruthRobot { team: r.team, id: r.id, pose: r.pose, velocity: r.velocity })
                .collect(),
            ball: self.ball.position,
            ball_velocity: self.ball.velocity,
            ball_height: self.ball.vertical.height,
        }
    }

    /// Advances the world by one physics step.
    pub fn step(&mut self) {
        let dt = self.params.physics_dt;
        let signal = self.referee.signal();
        let situation = crate::world::opponents::Situation {
            signal,
            penalized: self.referee.penalties().iter().filter(|p| p.team == AWAY_TEAM).map(|p| p.robot).collect(),
            set_piece_on: self.referee.play_since().is_some_and(|since| self.ball.last_touch_time <= since),
        };
        let away_commands = self.opponents.commands(&self.profile, &self.params, &self.robots, &self.ball, &situation);
        for (i, cmd) in away_commands {
            self.robots[i].command = cmd;
            self.robots[i].last_command_at = self.time;
        }
        for i in 0..self.robots.len() {
            self.move_robot(i, dt);
        }
        self.resolve_robot_collisions();
        self.move_ball(dt);
        self.time += dt;
        self.steps += 1;
        let event = self.ball_event();
        let ball_touched = self.ball.last_touch_time;
        let fouls = std::mem::take(&mut self.fouls);
        let changes = self.referee.update(self.time, event, &fouls, ball_touched, &self.profile, &mut self.ball);
        self.apply_penalties(&changes);
        if self.referee.signal().phase != touchline_agent::messages::RefereePhase::Play {
            self.ball.held_by = None;
        }
    }

    /// A penalised robot is carried off to its side of the touch line, and
    /// back onto the field at the line when its time is over.
    fn apply_penalties(&mut self, changes: &PenaltyChanges) {
        let (hw, border, radius) = (self.profile.half_width(), self.profile.field.border, self.profile.robot.radius);
        let spot = |team: TeamColour, id: RobotId, off_field: bool| {
            let side = if team == HOME_TEAM { -1.0 } else { 1.0 };
            let x = side * (1.0 + 2.5 * radius * f64::from(id));
            let y = if off_field { -(hw + border - radius - 0.05) } else { -(hw - radius - 0.1) };
            Pose2 { position: Point2::new(x, y), heading: std::f64::consts::FRAC_PI_2 }
        };
        for &(team, id) in &changes.started {
            self.teleport(team, id, spot(team, id, true));
        }
        for &(team, id) in &changes.ended {
            self.teleport(team, id, spot(team, id, false));
        }
    }

    fn move_robot(&mut self, i: usize, dt: f64) {
        let limits = &self.profile.robot;
        let timeout = self.params.body.command_timeout;
        let half = Vec2::<Field>::new(
            self.profile.half_length() + self.profile.field.border - limits.radius,
            self.profile.half_width() + self.profile.field.border - limits.radius,
        );
        let now = self.time;
        let r = &mut self.robots[i];
        if r.watchdog_stopped(now, timeout) || r.command.halt {
            // No command for too long, or the cursor's dead-man stop: the
            // motors are cut and the robot stands.
            r.velocity = Vec2::zero();
            r.omega = 0.0;
            r.body.step(&self.params.msl_body, dt, 0.0);
            return;
        }
        let wanted = r.pose.vec_to_field(r.command.velocity.linear()).clamped(limits.max_speed);
        let dv = (wanted - r.velocity).clamped(limits.max_acceleration * dt);
        r.velocity += dv;
        let wanted_omega = r.command.velocity.omega.clamp(-limits.max_angular_speed, limits.max_angular_speed);
        let dw =
            (wanted_omega - r.omega).clamp(-limits.max_angular_acceleration * dt, limits.max_angular_acceleration * dt);
        r.omega += dw;
        let before = r.pose;
        let mut p = r.pose.position + r.velocity * dt;
        p.x = p.x.clamp(-half.x, half.x);
        p.y = p.y.clamp(-half.y, half.y);
        r.pose = Pose2 { position: p, heading: wrap_angle(r.pose.heading + r.omega * dt) };
        // Odometry measures the commanded wheel motion with slip noise.
        let moved = before.vec_to_robot(r.pose.position - before.position);
        let slip = self.params.odometry.slip_std;
        let (ex, ey, ew) = (r.rng.gaussian(slip), r.rng.gaussian(slip), r.rng.gaussian(slip));
        r.odometry.vx += moved.x * (1.0 + ex);
        r.odometry.vy += moved.y * (1.0 + ey);
        r.odometry.omega += r.omega * dt * (1.0 + ew);
        let speed_fraction = r.velocity.norm() / limits.max_speed;
        r.battery = (r.battery - self.params.body.battery_drain_per_s * dt * (0.2 + speed_fraction)).max(0.0);
        r.body.step(&self.params.msl_body, dt, speed_fraction);
    }

    fn resolve_robot_collisions(&mut self) {
        let n = self.robots.len();
        let min_dist = 2.0 * self.profile.robot.radius;
        for i in 0..n {
            for j in (i + 1)..n {
                let d = self.robots[j].pose.position - self.robots[i].pose.position;
                let dist = d.norm();
                let touching = dist < min_dist;
                let key = i * n + j;
                if touching && !self.contacts[key] {
                    self.collisions += 1;
                    let (a, b) = (&self.robots[i], &self.robots[j]);
                    if a.team == HOME_TEAM || b.team == HOME_TEAM {
                        self.home_collisions += 1;
                    }
                    if a.team != b.team && dist > 1e-9 {
                        let normal = d * (1.0 / dist);
                        // Closing fast is a push, by the one that drove in faster.
                        let (a_in, b_in) = (a.velocity.dot(normal), -b.velocity.dot(normal));
                        if a_in + b_in > self.params.referee.foul_speed {
                            let pusher = if a_in >= b_in { a } else { b };
                            let at = a.pose.position + d * 0.5;
                            self.fouls.push(Foul { team: pusher.team, robot: pusher.id, at });
                        }
                    }
                }
                self.contacts[key] = touching;
                if !touching || dist <= 1e-9 {
                    continue;
                }
                let normal = d * (1.0 / dist);
                let push = normal * ((min_dist - dist) / 2.0);
                self.robots[i].pose.position = self.robots[i].pose.position - push;
                self.robots[j].pose.position += push;
                // Remove the closing part of their relative velocity.
                let closing = (self.robots[j].velocity - self.robots[i].velocity).dot(normal);
                if closing < 0.0 {
                    let dv = normal * (closing / 2.0);
                    self.robots[i].velocity += dv;
                    self.robots[j].velocity = self.robots[j].velocity - dv;
                }
            }
        }
    }

    fn move_ball(&mut self, dt: f64) {
        let playing = self.referee.signal().phase == touchline_agent::messages::RefereePhase::Play;
        let robot_r = self.profile.robot.radius;
        let ball_r = self.profile.ball.radius;
        let contact = robot_r + ball_r;
        if let Some(h) = self.ball.held_by {
            let r = &self.robots[h];
            let kick = r.command.kick_speed as f64;
            if grabber_holds(&r.command) || kick > 0.0 || r.command.kick_power > 0.0 {
                let front = Vec2::from_angle(r.pose.heading);
                self.ball.position = r.pose.position + front * contact;
                self.ball.velocity = r.velocity;
                self.ball.vertical = Vertical::default();
                let power = r.command.kick_power as f64;
                if power > 0.0 {
                    // The lob kicker: its own exit speed and angle for the power.
                    let along = r.velocity.dot(front);
                    let side = r.velocity - front * along;
                    let kicker = self.params.kicker_of(r.id);
                    let exit = kicker.kick(power, along, &mut self.robots[h].rng);
                    self.ball.velocity = side + front * exit.horizontal.min(self.params.body.max_kick_speed);
                    self.ball.vertical = Vertical { height: 0.0, speed: exit.vertical };
                } else if kick > 0.0 {
                    let speed = kick.min(self.params.body.max_kick_speed);
                    let elevation =
                        (r.command.kick_elevation as f64).clamp(0.0, self.params.ball_flight.max_kick_elevation);
                    self.ball.velocity = r.velocity + front * (speed * elevation.cos());
                    self.ball.vertical = Vertical { height: 0.0, speed: speed * elevation.sin() };
                }
                if power > 0.0 || kick > 0.0 {
                    let share = (self.ball.velocity - self.robots[h].velocity).norm() / self.params.body.max_kick_speed;
                    self.robots[h].body.kicked(&self.params.msl_body, share);
                    self.ball.position += front * KICK_CLEARANCE;
                    self.ball.held_by = None;
                    self.ball.last_touch_robot = Some(h);
                    self.robots[h].command.kick_speed = 0.0;
                    self.robots[h].command.kick_power = 0.0;
                    self.kicks += 1;
                    self.last_kick = Some(KickEvent {
                        team: self.robots[h].team,
                        robot: self.robots[h].id,
                        time: self.time,
                        position: self.ball.position,
                        velocity: self.ball.velocity,
                        vertical_speed: self.ball.vertical.speed,
                    });
                }
                return;
            }
            let r = &self.robots[h];
            if r.command.grabber == Some(GrabberMode::Release) {
                // The rollers push the ball out of the mouth.
                let front = Vec2::from_angle(r.pose.heading);
                self.ball.velocity = r.velocity + front * self.params.msl_body.arms.release_speed;
                self.ball.position += front * KICK_CLEARANCE;
                self.ball.last_touch_robot = Some(h);
            }
            self.ball.held_by = None;
        }
        if !playing {
            self.ball.velocity = Vec2::zero();
            self.ball.vertical = Vertical::default();
            return;
        }
        match ball_flight::step(&mut self.ball.vertical, dt, &self.params.ball_flight) {
            FlightStep::Rolling => {
                let speed = self.ball.velocity.norm();
                if speed > 0.0 {
                    let slowed = (speed - self.profile.ball.rolling_deceleration * dt).max(0.0);
                    self.ball.velocity = self.ball.velocity * (slowed / speed);
                }
            }
            FlightStep::Flying => {}
            FlightStep::Bounced => {
                self.ball.velocity = self.ball.velocity * self.params.ball_flight.bounce_horizontal_keep
            }
        }
        self.ball.position += self.ball.velocity * dt;
        let height = self.ball.vertical.height;
        if height >= self.profile.robot.height {
            return; // flying over every body
        }
        for i in 0..self.robots.len() {
            let r = &self.robots[i];
            let d = self.ball.position - r.pose.position;
            let dist = d.norm();
            if dist >= contact || dist <= 1e-9 {
                continue;
            }
            let normal = d * (1.0 / dist);
            let relative = self.ball.velocity - r.velocity;
            let in_mouth = wrap_angle(normal.angle() - r.pose.heading).abs() <= self.params.body.grabber_half_angle;
            self.ball.last_touch = Some(r.team);
            self.ball.last_touch_robot = Some(i);
            self.ball.last_touch_time = self.time;
            if in_mouth
                && height <= self.params.ball_flight.capture_max_height
                && (grabber_catches(&r.command) || r.command.kick_speed > 0.0)
                && relative.norm() <= self.params.body.capture_speed
            {
                self.ball.held_by = Some(i);
                self.ball.velocity = r.velocity;
                return;
            }
            let closing = relative.dot(normal);
            if closing < 0.0 {
                self.ball.velocity = self.ball.velocity - normal * ((1.0 + self.profile.ball.restitution) * closing);
            }
            self.ball.position = r.pose.position + normal * contact;
        }
    }

    fn ball_event(&self) -> Option<BallEvent> {
        let p = self.ball.position;
        let (hl, hw) = (self.profile.half_length(), self.profile.half_width());
        let r = self.profile.ball.radius;
        if p.x.abs() > hl + r {
            let under_bar = self.ball.vertical.height + 2.0 * r <= self.profile.field.goal_height;
            if p.y.abs() < self.profile.field.goal_width / 2.0 && under_bar {
                // The −x goal is the home team's.
                let scorer = if p.x < 0.0 { AWAY_TEAM } else { HOME_TEAM };
                return Some(BallEvent::Goal { scorer });
            }
            return Some(BallEvent::Out { at: p });
        }
        if p.y.abs() > hw + r {
            return Some(BallEvent::Out { at: p });
        }
        None
    }
}

/// The grabber keeps a ball it holds: the dribbler in autonomous play, or
/// the cursor's Grab and Hold.
fn grabber_holds(cmd: &ActuatorCommand) -> bool {
    match cmd.grabber {
        None => cmd.dribbler,
        Some(mode) => matches!(mode, GrabberMode::Grab | GrabberMode::Hold),
    }
}

/// The grabber pulls in a ball that reaches its mouth: the dribbler, or
/// the cursor's Grab (Hold only keeps one it has).
fn grabber_catches(cmd: &ActuatorCommand) -> bool {
    match cmd.grabber {
        None => cmd.dribbler,
        Some(mode) => mode == GrabberMode::Grab,
    }
}

/// Replaces anything non-finite by a stop: a body never trusts a command blindly.
fn sanitize(mut cmd: ActuatorCommand) -> ActuatorCommand {
    if !cmd.velocity.is_finite() {
        cmd.velocity = Twist2::ZERO;
    }
    if !cmd.kick_speed.is_finite() || cmd.kick_speed < 0.0 {
        cmd.kick_speed = 0.0;
    }
    if !cmd.kick_elevation.is_finite() || cmd.kick_elevation < 0.0 {
        cmd.kick_elevation = 0.0;
    }
    if !cmd.kick_power.is_finite() || cmd.kick_power < 0.0 {
        cmd.kick_power = 0.0;
    }
    cmd
}

/// Where robot `id` stands at the start, in its own team's field frame:
/// spread over the own half.
pub fn initial_position(profile: &LeagueProfile, id: RobotId) -> Pose2 {
    let hl = profile.half_length();
    let hw = profile.half_width();
    match id {
        1 => Pose2::new(-hl + 0.5, 0.0, 0.0),
        n => {
            let k = (n - 2) as f64;
            Pose2::new(-hl * 0.6 + k * 1.2, hw * (0.6 - 0.4 * k), 0.0)
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::fixtures::msl;

    pub(crate) fn sim_params() -> SimParams {
        SimParams::from_toml(include_str!("../../../../assets/sim/msl.toml"), "msl.toml").unwrap()
    }

    pub(crate) fn simulator(seed: u64) -> Simulator {
        Simulator::new(Arc::new(msl()), sim_params(), seed)
    }

    /// A simulator whose robot 2 has been driving for a second; its index.
    fn robot_2_driving() -> (Simulator, usize) {
        let mut sim = simulator(1);
        let cmd = ActuatorCommand { robot: 2, velocity: Twist2 { vx: 2.0, vy: 0.0, omega: 0.5 }, ..Default::default() };
        for _ in 0..100 {
            sim.command(HOME_TEAM, 2, cmd);
            sim.step();
        }
        let i = sim.robot_index(HOME_TEAM, 2).unwrap();
        assert!(sim.robots()[i].velocity.norm() > 1.0, "the robot should be driving");
        (sim, i)
    }

    #[test]
    fn watchdog_stops_a_body_without_commands() {
        let (mut sim, i) = robot_2_driving();
        // Silence: after the timeout (0.1 s) the body must be at rest.
        let steps = (sim.params.body.command_timeout / sim.params.physics_dt).ceil() as usize + 1;
        for _ in 0..steps {
            sim.step();
        }
        let r = &sim.robots()[i];
        assert_eq!(r.velocity.norm(), 0.0);
        assert_eq!(r.omega, 0.0);
        let still = r.pose;
        sim.step();
        assert_eq!(sim.robots()[i].pose, still);
    }

    #[test]
    fn a_halt_cuts_the_motors_at_the_next_step() {
        let (mut sim, i) = robot_2_driving();
        // A braking command slows at the acceleration limit; a halt stops at once.
        sim.command(HOME_TEAM, 2, ActuatorCommand { robot: 2, ..Default::default() });
        sim.step();
        assert!(sim.robots()[i].velocity.norm() > 1.0);
        sim.command(HOME_TEAM, 2, ActuatorCommand { robot: 2, halt: true, ..Default::default() });
        sim.step();
        assert_eq!((sim.robots()[i].velocity.norm(), sim.robots()[i].omega), (0.0, 0.0));
    }

    #[test]
    fn velocity_and_acceleration_limits_hold() {
        let mut sim = simulator(1);
        let cmd = ActuatorCommand { velocity: Twist2 { vx: 50.0, vy: 0.0, omega: 0.0 }, ..Default::default() };
        let i = sim.robot_index(HOME_TEAM, 3).unwrap();
        let mut last = 0.0;
        for _ in 0..300 {
            sim.command(HOME_TEAM, 3, cmd);
            sim.step();
            let v = sim.robots()[i].velocity.norm();
            assert!(v <= sim.profile.robot.max_speed + 1e-9);
            assert!(v - last <= sim.profile.robot.max_acceleration * sim.params.physics_dt + 1e-9);
            last = v;
        }
    }

    #[test]
    fn ball_rolls_to_a_stop() {
        let mut sim = simulator(3);
        sim.set_opponents_enabled(false);
        while sim.referee_signal().phase != touchline_agent::messages::RefereePhase::Play {
            sim.step();
        }
        sim.ball.position = Point2::new(0.0, -3.0);
        sim.ball.velocity = Vec2::new(1.0, 0.0);
        for _ in 0..200 {
            sim.step();
        }
        let v = sim.ball().velocity.norm();
        assert!(v < 1.0, "friction should slow the ball: {v}");
        for _ in 0..400 {
            sim.step();
        }
        assert!(sim.ball().velocity.norm() < 1e-9);
    }

    #[test]
    fn ball_bounces_off_a_robot() {
        let mut sim = simulator(3);
        sim.set_opponents_enabled(false);
        while sim.referee_signal().phase != touchline_agent::messages::RefereePhase::Play {
            sim.step();
        }
        let i = sim.robot_index(HOME_TEAM, 4).unwrap();
        let at = sim.robots()[i].pose.position;
        sim.ball.position = at + Vec2::new(-1.0, 0.0);
        sim.ball.velocity = Vec2::new(3.0, 0.0);
        // Face away so the grabber cannot catch it.
        sim.robots[i].pose.heading = 0.0;
        for _ in 0..60 {
            sim.step();
        }
        assert!(sim.ball().velocity.x < 0.0, "the ball should come back: {:?}", sim.ball().velocity);
    }

    fn in_play(seed: u64) -> Simulator {
        let mut sim = simulator(seed);
        sim.set_opponents_enabled(false);
        while sim.referee_signal().phase != touchline_agent::messages::RefereePhase::Play {
            sim.step();
        }
        sim
    }

    #[test]
    fn a_lob_flies_over_a_robot_and_comes_down_to_roll() {
        let mut sim = in_play(4);
        let i = sim.robot_index(HOME_TEAM, 4).unwrap();
        let body = sim.robots()[i].pose.position;
        // From 3 m before the robot, high enough to clear it on the way.
        sim.place_ball(body + Vec2::new(-3.0, 0.0));
        sim.launch_ball(Vec2::new(4.0, 0.0), 5.0, AWAY_TEAM);
        let mut apex: f64 = 0.0;
        let mut landed_beyond = false;
        for _ in 0..300 {
            sim.step();
            apex = apex.max(sim.ball().vertical.height);
            if sim.ball().vertical.grounded() && sim.ball().position.x > body.x + 1.0 {
                landed_beyond = true;
            }
        }
        assert!((apex - 25.0 / (2.0 * ball_flight::GRAVITY)).abs() < 0.05, "apex {apex}");
        assert!(landed_beyond, "the ball should pass over the robot: {:?}", sim.ball().position);
        assert_eq!(sim.truth().ball_height, 0.0);
        // The same ball along the ground bounces off the robot instead.
        let mut sim = in_play(4);
        sim.place_ball(body + Vec2::new(-3.0, 0.0));
        sim.launch_ball(Vec2::new(4.0, 0.0), 0.0, AWAY_TEAM);
        for _ in 0..150 {
            sim.step();
        }
        assert!(sim.ball().position.x < body.x, "a rolling ball is blocked: {:?}", sim.ball().position);
    }

    #[test]
    fn a_kick_with_elevation_is_a_lob() {
        let mut sim = in_play(6);
        let i = sim.robot_index(HOME_TEAM, 3).unwrap();
        let front = sim.robots()[i].pose;
        sim.ball.position = front.position + Vec2::from_angle(front.heading) * 0.4;
        sim.ball.held_by = Some(i);
        let lob =
            ActuatorCommand { robot: 3, kick_speed: 6.0, kick_elevation: 0.6, dribbler: true, ..Default::default() };
        sim.command(HOME_TEAM, 3, lob);
        sim.step();
        let v = sim.ball().vertical;
        assert!(sim.ball().held_by.is_none());
        assert!((v.speed - 6.0 * 0.6_f64.sin()).abs() < 1e-6, "{v:?}");
        let ground = sim.ball().velocity - sim.robots()[i].velocity;
        assert!((ground.norm() - 6.0 * 0.6_f64.cos()).abs() < 1e-6, "{ground:?}");
        sim.step();
        assert!(sim.truth().ball_height > 0.0);
    }

    #[test]
    fn the_lob_kicker_turns_power_into_its_own_exit_speed_and_angle() {
        let kick_at = |power: f32| {
            let mut sim = in_play(6);
            let i = sim.robot_index(HOME_TEAM, 3).unwrap();
            let front = sim.robots()[i].pose;
            sim.ball.position = front.position + Vec2::from_angle(front.heading) * 0.4;
            sim.ball.held_by = Some(i);
            sim.command(
                HOME_TEAM,
                3,
                ActuatorCommand { robot: 3, kick_power: power, dribbler: true, ..Default::default() },
            );
            sim.step();
            assert!(sim.ball().held_by.is_none());
            assert_eq!(sim.kicks().0, 1);
            (sim.ball().vertical.speed, (sim.ball().velocity - sim.robots()[i].velocity).norm())
        };
        let (up_weak, along_weak) = kick_at(25.0);
        let (up_strong, along_strong) = kick_at(50.0);
        assert!(up_strong > up_weak && along_strong > along_weak);
        // The kicker's own angle, whatever the power.
        let elevation = sim_params().kicker.elevation;
        assert!(((up_strong / along_strong).atan() - elevation).abs() < 0.05);
    }

    #[test]
    fn a_push_stops_play_and_sends_the_pusher_off_the_field() {
        let mut sim = in_play(6);
        let pusher = sim.robot_index(HOME_TEAM, 3).unwrap();
        let victim = sim.robot_index(AWAY_TEAM, 3).unwrap();
        sim.robots[victim].pose.position = Point2::new(2.0, 0.0);
        sim.robots[victim].velocity = Vec2::zero();
        sim.robots[pusher].pose = Pose2::new(2.0 - 2.0 * sim.profile.robot.radius - 0.01, 0.0, 0.0);
        sim.robots[pusher].velocity = Vec2::new(2.5, 0.0);
        let charge = Twist2 { vx: 2.5, vy: 0.0, omega: 0.0 };
        sim.command(HOME_TEAM, 3, ActuatorCommand { robot: 3, velocity: charge, ..Default::default() });
        sim.step();
        assert_eq!(sim.referee().fouls(), (1, 0));
        assert!(sim.referee().is_penalized(HOME_TEAM, 3));
        assert_eq!(sim.referee_signal().phase, touchline_agent::messages::RefereePhase::Stop);
        // Carried off beyond the side line, and the robot's own frame says so.
        assert!(sim.robots()[pusher].pose.position.y.abs() > sim.profile.half_width());
        assert!(sim.sense(HOME_TEAM, 3).unwrap().referee.penalized);
        assert!(!sim.sense(AWAY_TEAM, 3).unwrap().referee.penalized);
    }

    #[test]
    fn a_goal_counts_only_under_the_crossbar() {
        let score = |vertical_speed: f64| {
            let mut sim = in_play(8);
            let goal_line = -sim.profile.half_length();
            // The home goalkeeper steps aside.
            let keeper = sim.robot_index(HOME_TEAM, 1).unwrap();
            sim.robots[keeper].pose.position = Point2::new(goal_line + 0.5, 4.0);
            sim.place_ball(Point2::new(goal_line + 3.0, 0.0));
            sim.launch_ball(Vec2::new(-6.0, 0.0), vertical_speed, AWAY_TEAM);
            for _ in 0..100 {
                sim.step();
            }
            let s = sim.referee_signal();
            (s.score_magenta, s.phase)
        };
        // 3 m at 6 m/s takes 0.5 s: 2 m/s up is 0 m high again there, 5 m/s is 1.27 m up.
        assert_eq!(score(0.0).0, 1);
        assert_eq!(score(2.0).0, 1);
        let (goals, phase) = score(5.0);
        assert_eq!(goals, 0, "over the crossbar is no goal");
        assert_ne!(phase, touchline_agent::messages::RefereePhase::Play, "but the ball is out");
    }

    #[test]
    fn teleport_leaves_no_odometry_and_keeps_the_imu_error() {
        let mut sim = simulator(2);
        sim.set_opponents_enabled(false);
        sim.sense(HOME_TEAM, 3).unwrap();
        let i = sim.robot_index(HOME_TEAM, 3).unwrap();
        let imu_error = sim.robots()[i].imu.offset();
        let to = Pose2::new(2.0, -4.5, 2.0);
        assert!(sim.teleport(HOME_TEAM, 3, to));
        assert!(!sim.teleport(HOME_TEAM, 99, to));
        sim.step();
        let frame = sim.sense(HOME_TEAM, 3).unwrap();
        assert_eq!(sim.robots()[i].pose, to, "nothing drives it");
        assert_eq!(frame.odometry, Twist2::ZERO, "the wheels saw no jump");
        // The gyro followed the turn: the IMU reads the new heading, off by its old error.
        assert!(
            wrap_angle(frame.heading - (to.heading + imu_error)).abs() < 0.03,
            "{} vs {}",
            frame.heading,
            to.heading
        );
        // The compass is bent by the field where it now stands.
        let bent = to.heading + sim.magnetic_field().disturbance(to.position);
        assert!(wrap_angle(frame.compass - bent).abs() < 4.0 * sim.params.heading.compass_noise_std);
    }

    #[test]
    fn same_seed_same_world() {
        let mut a = simulator(9);
        let mut b = simulator(9);
        for _ in 0..500 {
            a.step();
            b.step();
        }
        assert_eq!(a.truth(), b.truth());
    }
}
