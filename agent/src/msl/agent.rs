//! The agent: one cycle runs every stage in thesis order (§4.2, DESIGN.md
//! "The agent cycle") as a function of the previous state, the inputs and
//! the time.

use crate::ball::airborne_ball::{AirborneBall, AirborneInput, omni_sighting};
use crate::ball::ball_filter::{BallEstimate, BallFilter, BallFilterInput};
use crate::detail::{ObstacleOutline, WorldModelDetail};
use crate::frames::Twist2;
use crate::kick::kick_power::KickModel;
use crate::league::LeagueProfile;
use crate::localization::{Localization, LocalizationInput};
use crate::messages::{ActuatorCommand, SensorFrame};
use crate::motion::actuation::actuate;
use crate::msl::odometry_pose::OdometryPose;
use crate::msl::own_velocity::OwnVelocity;
use crate::msl::perception::perceive;
use crate::msl::proprioception::{heading_to_sensor, proprioception};
use crate::obstacles::{ObstacleStage, ObstacleStageInput, SeenObstacle};
use crate::params::AgentParams;
use crate::play::behaviours::{BehaviourContext, run_behaviour};
use crate::play::charge_limit::limit_charge;
use crate::play::coach::{CoverAssignment, UNTRACKED, cover_point};
use crate::play::formation::FormationName;
use crate::play::game_state::{GameState, GameStateTracker};
use crate::play::head::{HeadCommand, head_control};
use crate::play::pass_coordination::{ReceiverFlag, choose_receiver, evaluate_pass_line};
use crate::play::roles::{Candidate, RoleInput, RoleSituation, SetPiecePlan, execute_role, select_role};
use crate::play::strategy::{receiver_spot, strategic_positions};
use crate::remote::cursor::{Cursor, CursorCommand, CursorOutput};
use crate::remote::cursor_actuation::{CursorBody, cursor_actuate};
use crate::remote::grabber::{GrabberCalibration, GrabberMode};
use crate::remote::msl_telemetry::{CursorState, MslTelemetry};
use crate::worldstate::{
    Coordination, GoalColour, PassLine, RobotFlags, RobotId, RobotRecord, Role, SharedState, TeamColour, TeamMate,
    WorldState,
};
use std::sync::Arc;

/// What the basestation has configured on this robot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotConfig {
    pub team: TeamColour,
    pub goal: GoalColour,
    pub running: bool,
    pub forced_role: Option<Role>,
    /// The formation to play, by name; `None` keeps the one it plays.
    pub formation: Option<FormationName>,
}

/// A cursor command as it reached the robot (thesis §6.1.2).
#[derive(Clone, Debug, PartialEq)]
pub struct CursorOrder {
    pub command: CursorCommand,
    pub grabber: GrabberMode,
    pub calibrate: Option<GrabberCalibration>,
    /// The station's stamp on it, µs since the UNIX epoch.
    pub stamp_unix_us: u64,
}

pub struct CycleInput<'a> {
    /// Agent time, s (the sensor frame's clock).
    pub time: f64,
    pub sensors: &'a SensorFrame,
    /// The latest shared state of each team mate, with arrival times.
    pub team_mates: &'a [TeamMate],
    /// The coach's latest cover duties for the team (§4.5.4).
    pub coach: &'a [CoverAssignment],
}

#[derive(Clone, Debug)]
pub struct CycleOutput {
    pub command: ActuatorCommand,
    /// Due for the team network this cycle.
    pub share: Option<SharedState>,
    /// Due for the basestation with the share: how this cycle's beliefs were built.
    pub detail: Option<WorldModelDetail>,
    pub head: HeadCommand,
    pub game: GameState,
}

pub struct Agent {
    id: RobotId,
    profile: Arc<LeagueProfile>,
    params: AgentParams,
    config: RobotConfig,
    localization: Localization,
    own_velocity: OwnVelocity,
    ball_filter: BallFilter,
    airborne: AirborneBall,
    obstacle_stage: ObstacleStage,
    /// This cycle's ball stage, for the GUI and the figures.
    ball_estimate: BallEstimate,
    /// This cycle's own obstacles with their limits, for the GUI and the figures.
    seen_obstacles: Vec<SeenObstacle>,
    game_state: GameStateTracker,
    world: WorldState,
    cycles: u32,
    /// Agent time when the next shared state is due.
    next_share: f64,
    /// When play started at our current set piece, for the replacer's patience.
    restart_since: Option<f64>,
    /// As the replacer: the receiver chosen for this set piece.
    pass_choice: Option<RobotId>,
    /// The set-piece pass this robot sent: to whom, and when.
    pass_sent: Option<(RobotId, f64)>,
    /// What this robot shares about the set piece.
    coordination: Coordination,
    was_penalized: bool,
    /// This robot's own kick table (§6.1.5).
    kick: Option<KickModel>,
    /// Index of `params.formation` in `params.formations`, shared in the record.
    formation_index: u8,
    /// The operator's cursor, which sets the robot's own play aside while engaged.
    cursor: Cursor,
    cursor_body: CursorBody,
    cursor_commands: u32,
    /// The role's output last time it ran.
    cursor_out: Option<CursorOutput>,
    /// The robot's own command of the last cycle, and the barrier it saw.
    own_command: ActuatorCommand,
    barrier: bool,
    /// Wheel odometry summed, and the last frame's velocity and time.
    odometry: OdometryPose,
    measured: Twist2,
    last_frame_time: Option<f64>,
}

/// The freshest ball a team mate saw, as this robot's belief, moved on by
/// its velocity since it arrived.
fn team_ball(mates: &[&TeamMate], pose: crate::frames::Pose2, time: f64) -> Option<crate::worldstate::BallRecord> {
    mates
        .iter()
        .filter(|m| m.shared.ball.visible)
        .max_by(|a, b| a.shared.agent_time.total_cmp(&b.shared.agent_time))
        .map(|m| {
            let ball = m.shared.ball;
            let position = ball.position + ball.velocity * (time - m.received_at).max(0.0);
            crate::worldstate::BallRecord {
                position,
                relative: pose.to_robot(position),
                visible: false,
                engaged: false,
                ..ball
            }
        })
}

/// Most kick speed an agent asks for, m/s: the league's fastest legal shot.
const MAX_KICK_SPEED: f64 = 12.0;

impl Agent {
    pub fn new(id: RobotId, profile: Arc<LeagueProfile>, mut params: AgentParams, config: RobotConfig) -> Self {
        let params_cursor = params.cursor.clone();
        // The formation it starts with is one it can be switched back to; a
        // library that cannot take it (full, or a bad name) leaves it unshared as 0.
        let formation_index = params.formations.insert(params.formation.clone()).unwrap_or(0);
        let world = WorldState {
            me: RobotRecord {
                id,
                team: config.team,
                goal: config.goal,
                flags: RobotFlags {
                    running: config.running,
                    role_forced: config.forced_role.is_some(),
                    ..Default::default()
                },
                formation: formation_index,
                ..Default::default()
            },
            ..Default::default()
        };
        let kick = params.kick.for_robot(id);
        let mut agent = Agent {
            id,
            localization: Localization::new(&params.localization, &profile, id as u64),
            own_velocity: OwnVelocity::new(params.own_velocity.clone()),
            ball_filter: BallFilter::new(params.ball.clone(), &profile),
            airborne: AirborneBall::new(params.airborne.clone(), &profile),
            obstacle_stage: ObstacleStage::new(params.obstacles.clone()),
            ball_estimate: BallEstimate::default(),
            seen_obstacles: Vec::new(),
            game_state: GameStateTracker::new(params.game_state.clone()),
            profile,
            params,
            config,
            world,
            cycles: 0,
            next_share: f64::NEG_INFINITY,
            restart_since: None,
            pass_choice: None,
            pass_sent: None,
            coordination: Coordination::default(),
            was_penalized: false,
            kick,
            formation_index,
            cursor: Cursor::new(params_cursor),
            cursor_body: CursorBody::default(),
            cursor_commands: 0,
            cursor_out: None,
            own_command: ActuatorCommand { robot: id, ..Default::default() },
            barrier: false,
            odometry: OdometryPose::default(),
            measured: Twist2::ZERO,
            last_frame_time: None,
        };
        agent.switch_formation(config.formation);
        agent
    }

    /// Takes a cursor command at agent time `now` (the body's clock, moved
    /// on to when it arrived) and returns the body's command at once, so
    /// that the robot obeys without waiting for its next frame.
    pub fn cursor(&mut self, now: f64, order: CursorOrder) -> ActuatorCommand {
        self.cursor.command(now, order.command);
        self.cursor_body =
            CursorBody { grabber: order.grabber, calibrate: order.calibrate, stamp_unix_us: order.stamp_unix_us };
        self.cursor_commands = self.cursor_commands.wrapping_add(1);
        self.cursor_command(now)
    }

    /// The cursor's command for the body now; a calibration goes once.
    fn cursor_command(&mut self, now: f64) -> ActuatorCommand {
        let out = self.cursor.cycle(now, self.barrier);
        let command = cursor_actuate(&self.own_command, &out, &self.cursor_body, self.cursor.params());
        self.cursor_body.calibrate = None;
        self.cursor_out = Some(out);
        command
    }

    /// The dead-man stop is due at agent time `now` and the body has not
    /// been told yet. The runtime asks between sensor frames, so the robot
    /// stops on time rather than at its next frame.
    pub fn cursor_halt_due(&self, now: f64) -> bool {
        let told = self.cursor_out.as_ref().is_some_and(|o| o.deadman);
        let silent = self.cursor.last().is_some_and(|(at, _)| now - at > self.cursor.params().deadman_s);
        self.cursor.engaged(now) && silent && !told
    }

    /// The body's command for the dead-man stop at agent time `now`: the
    /// motors cut (`halt`), see [`Agent::cursor_halt_due`].
    pub fn cursor_halt(&mut self, now: f64) -> ActuatorCommand {
        self.cursor_command(now)
    }

    /// The cursor steers the robot at agent time `now`.
    pub fn cursor_engaged(&self, now: f64) -> bool {
        self.cursor.engaged(now)
    }

    /// The Cursor role as the robot runs it at agent time `now`.
    pub fn cursor_state(&self, now: f64) -> CursorState {
        let engaged = self.cursor.engaged(now);
        let out = self.cursor_out.as_ref().filter(|_| engaged);
        CursorState {
            active: out.is_some_and(|o| !o.deadman),
            deadman: out.is_some_and(|o| o.deadman),
            request: self.cursor.last().map_or(0, |(_, c)| c.request),
            commands: self.cursor_commands,
            commanded: out.and_then(|o| o.motion.twist()).unwrap_or(Twist2::ZERO),
            applied: None,
        }
    }

    /// What the cursor shows of this robot's body and role, from the frame
    /// the last cycle ran on.
    pub fn telemetry(&self, frame: &SensorFrame) -> MslTelemetry {
        MslTelemetry {
            robot: self.id,
            time: frame.time,
            batteries: frame.batteries.clone(),
            compass: frame.compass,
            imu_yaw: frame.heading,
            odometry: self.odometry,
            velocity: self.measured,
            kicker: frame.kicker,
            grabber: frame.grabber,
            cursor: CursorState { applied: frame.cursor_applied, ..self.cursor_state(frame.time) },
        }
    }

    pub fn id(&self) -> RobotId {
        self.id
    }
    pub fn world(&self) -> &WorldState {
        &self.world
    }
    pub fn config(&self) -> RobotConfig {
        self.config
    }

    /// Takes the basestation's set-up (team control). Defending the other
    /// goal turns the field frame round, so the old pose means nothing then.
    pub fn configure(&mut self, config: RobotConfig) {
        if config.goal != self.config.goal {
            self.localization.force_global();
        }
        self.config = config;
        self.switch_formation(config.formation);
    }

    /// Plays the library's formation `name`; an unknown name changes nothing,
    /// and the shared record keeps showing the formation played.
    fn switch_formation(&mut self, name: Option<FormationName>) {
        let Some(name) = name else { return };
        if let Some(index) = self.params.formations.index_of(name.as_str())
            && let Some(formation) = self.params.formations.get(index)
        {
            self.params.formation = formation.clone();
            self.formation_index = index;
            self.world.me.formation = index;
        }
    }

    /// The formation played now, and its index in the library.
    pub fn formation(&self) -> (&crate::play::formation::Formation, u8) {
        (&self.params.formation, self.formation_index)
    }
    /// Resumes localization from `pose` (field frame): a restarted agent's
    /// last shared pose, handed over by the monitor.
    pub fn resume_from(&mut self, pose: crate::frames::Pose2) {
        self.localization.resume_from(pose);
    }
    /// Stage 3's state: its estimate and the line points it used.
    pub fn localization(&self) -> &Localization {
        &self.localization
    }
    /// This cycle's ball stage: the raw measurement, the Kalman velocity.
    pub fn ball_estimate(&self) -> &BallEstimate {
        &self.ball_estimate
    }
    /// The obstacles this robot saw this cycle, with their limits.
    pub fn seen_obstacles(&self) -> &[SeenObstacle] {
        &self.seen_obstacles
    }

    /// Follows our set pieces: when their play started, and forgets the
    /// replacer's choice and the sent pass once the restart is over.
    fn track_restart(&mut self, time: f64, game: GameState) {
        match game {
            GameState::SetPiece { ours: true, .. } => {
                self.restart_since.get_or_insert(time);
            }
            GameState::Prepare { .. } | GameState::Stopped => {
                self.restart_since = None;
                self.pass_choice = None;
                self.pass_sent = None;
            }
            GameState::SetPiece { ours: false, .. } => self.restart_since = None,
            GameState::FreePlay => {
                // The replacer may still hold the ball; the restart ends with its pass.
                if self.pass_sent.is_some() || self.world.me.role != Role::Replacer {
                    self.restart_since = None;
                }
            }
        }
    }

    /// This cycle's set-piece plan (§6.1.1, §4.5.4), and the flags to share.
    #[allow(clippy::too_many_arguments)]
    fn plan_set_piece(
        &mut self,
        time: f64,
        role: Role,
        slot: usize,
        game: GameState,
        pose: crate::frames::Pose2,
        ball: &crate::worldstate::BallRecord,
        obstacles: &[crate::worldstate::ObstacleRecord],
        mates: &[&TeamMate],
        coach: &[CoverAssignment],
        pass_receiver: Option<RobotId>,
    ) -> SetPiecePlan {
        let mut plan = SetPiecePlan { receiving: pass_receiver == Some(self.id), ..Default::default() };
        self.coordination.pass_line = PassLine::None;
        self.coordination.covering = None;
        let set_piece = match game {
            GameState::Prepare { set_piece, .. } | GameState::SetPiece { set_piece, .. } => Some(set_piece),
            _ => None,
        };
        let params = &self.params;
        match role {
            Role::Receiver => {
                if let Some(set_piece) = set_piece {
                    plan.receiver_spot = Some(receiver_spot(
                        &params.strategy,
                        &params.formation,
                        &self.profile,
                        set_piece,
                        ball.position,
                        slot,
                    ));
                }
                self.coordination.pass_line =
                    evaluate_pass_line(&params.pass_coordination, ball.position, pose.position, obstacles);
            }
            Role::Replacer => {
                let receivers: Vec<ReceiverFlag> = mates
                    .iter()
                    .filter(|m| m.shared.robot.role == Role::Receiver)
                    .map(|m| ReceiverFlag {
                        id: m.shared.robot.id,
                        position: m.shared.robot.pose.position,
                        speed: m.shared.robot.velocity.linear.norm(),
                        line: m.shared.coordination.pass_line,
                    })
                    .collect();
                let in_play = matches!(game, GameState::SetPiece { ours: true, .. } | GameState::FreePlay);
                // A chosen line that has closed since is given up for a free one.
                let closed = self.pass_choice.is_some_and(|id| {
                    receivers.iter().any(|r| r.id == id && r.line == PassLine::Occupied)
                        && receivers.iter().any(|r| r.line == PassLine::Free)
                });
                if closed && self.pass_sent.is_none() {
                    self.pass_choice = None;
                }
                if self.pass_choice.is_none() && in_play {
                    let waited = self.restart_since.map_or(0.0, |since| time - since);
                    self.pass_choice = choose_receiver(&params.pass_coordination, ball.position, &receivers, waited);
                }
                // Before play starts it faces the best receiver it hears of, without committing.
                let choice = self.pass_choice.or_else(|| {
                    (!in_play)
                        .then(|| choose_receiver(&params.pass_coordination, ball.position, &receivers, f64::INFINITY))
                        .flatten()
                });
                plan.pass_to = choice.and_then(|id| receivers.iter().find(|r| r.id == id).map(|r| (id, r.position)));
            }
            _ => {}
        }
        let theirs =
            matches!(game, GameState::Prepare { ours: Some(false), .. } | GameState::SetPiece { ours: false, .. });
        if theirs && let Some(duty) = coach.iter().find(|c| c.robot == self.id) {
            let tracked = (duty.track != UNTRACKED).then(|| obstacles.iter().find(|o| o.id == duty.track)).flatten();
            let target = tracked.map_or(duty.cover_at, |o| cover_point(&params.coach, o.position, ball.position));
            // The rules keep everyone away from the ball at their restart.
            let away = target - ball.position;
            let keep_out = params.strategy.keep_out;
            let target = if away.norm() < keep_out && away.norm() > 1e-6 {
                ball.position + away.normalized() * keep_out
            } else {
                target
            };
            plan.cover_at = Some(target);
            self.coordination.covering = Some(duty.track);
        }
        plan
    }

    pub fn cycle(&mut self, input: CycleInput<'_>) -> CycleOutput {
        let time = input.time;
        // 1–2. Proprioception and perception.
        let body = proprioception(input.sensors, self.config.goal);
        let percepts = perceive(input.sensors, &self.params.perception);
        // 3–4. Localization and own velocity. A robot whose penalty is over
        // has been carried back onto the field: its old pose means nothing.
        let penalized = input.sensors.referee.penalized;
        if self.was_penalized && !penalized {
            self.localization.force_global();
        }
        self.was_penalized = penalized;
        let estimate = self.localization.cycle(LocalizationInput {
            odometry: body.odometry,
            heading: body.heading,
            line_points: &percepts.line_points,
        });
        let pose = estimate.pose;
        let velocity = self.own_velocity.cycle(time, pose);
        // Team mates heard recently enough to count.
        let timeout = self.params.team.team_mate_timeout;
        let mates: Vec<&TeamMate> = input
            .team_mates
            .iter()
            .filter(|m| m.shared.robot.id != self.id && time - m.received_at <= timeout)
            .collect();
        // 5. Ball.
        let ball_estimate = self.ball_filter.cycle(BallFilterInput {
            time,
            pose,
            candidates: &percepts.ball_candidates,
            in_gap: body.ball_in_gap,
        });
        let omni_ball = ball_estimate.record;
        // Without a sighting of its own (and nothing in its grabber), the robot plays the team's ball.
        let own = omni_ball.visible || omni_ball.engaged;
        let team = if own { None } else { team_ball(&mates, pose, time) };
        let ground_ball_known = own || team.is_some();
        let ball = team.unwrap_or(omni_ball);
        // 5b. Airborne ball: the frontal sensors come after the omni camera and the team.
        let margin = self.params.airborne.omni_field_margin;
        let airborne = self.airborne.cycle(AirborneInput {
            time,
            pose,
            omni: omni_sighting(pose, &percepts.ball_candidates, &omni_ball, &self.profile, margin),
            ground_ball: ground_ball_known.then_some(ball.position),
            frontal_blobs: &input.sensors.frontal_blobs,
            depth_balls: &input.sensors.depth_balls,
        });
        let ball = airborne.integrate(ball, ground_ball_known, pose);
        // 6. Obstacles.
        let obstacle_stage = self.obstacle_stage.cycle(ObstacleStageInput {
            time,
            pose,
            points: &percepts.obstacle_points,
            me: self.id,
            mates: &mates,
            profile: &self.profile,
        });
        let obstacles = obstacle_stage.obstacles;
        // 7. Game state.
        let game = self.game_state.cycle(time, &input.sensors.referee, self.config.team, ball.position);
        // 8. Strategy.
        let slots =
            strategic_positions(&self.params.strategy, &self.params.formation, &self.profile, game, ball.position);
        // 9. Role, after the fallen and forced-relocalization checks.
        let leading = |role: Role| matches!(role, Role::Striker | Role::Replacer | Role::Penalty);
        let mut players: Vec<Candidate> = mates
            .iter()
            .filter(|m| m.shared.robot.flags.running && !matches!(m.shared.robot.role, Role::Penalized))
            .map(|m| Candidate {
                id: m.shared.robot.id,
                position: m.shared.robot.pose.position,
                ball_distance: m.shared.ball.relative.coords().norm(),
                was_striker: leading(m.shared.robot.role),
            })
            .collect();
        players.push(Candidate {
            id: self.id,
            position: pose.position,
            ball_distance: ball.relative.coords().norm(),
            was_striker: leading(self.world.me.role),
        });
        self.track_restart(time, game);
        let pass_window = self.params.roles.pass_window;
        let pass_receiver = self.pass_sent.filter(|(_, at)| time - at <= pass_window).map(|(to, _)| to).or_else(|| {
            mates.iter().find_map(|m| m.shared.coordination.pass_to.filter(|_| m.shared.robot.role != Role::Replacer))
        });
        // Holding the ball at our restart, the replacer stays one until it has passed.
        let set_piece_timeout = self.params.game_state.set_piece_timeout;
        let still_replacing = self.world.me.role == Role::Replacer
            && ball.engaged
            && self.pass_sent.is_none()
            && self.restart_since.is_some_and(|since| time - since < set_piece_timeout);
        let situation = RoleSituation {
            game,
            ball: ball.position,
            forced: self.config.forced_role.or(still_replacing.then_some(Role::Replacer)),
            penalized: input.sensors.referee.penalized,
            localized: estimate.quality as f32 >= self.params.roles.min_localization_quality,
            pass_receiver,
        };
        let (role, slot) = select_role(&self.params.roles, self.id, &players, &situation);
        let plan =
            self.plan_set_piece(time, role, slot, game, pose, &ball, &obstacles, &mates, input.coach, pass_receiver);
        let request = if body.fallen || estimate.lost {
            // Neither a role nor a behaviour makes sense lying down or lost.
            if body.fallen {
                crate::play::behaviours::BehaviourRequest::Stop
            } else {
                crate::play::behaviours::BehaviourRequest::Relocalize
            }
        } else {
            execute_role(&RoleInput {
                role,
                slot,
                game,
                pose,
                ball: &ball,
                slots: &slots,
                kickoff_spot: self.params.formation.kickoff_position(0),
                params: &self.params.behaviour,
                own_goal: self.profile.own_goal(),
                airborne: &airborne,
                plan,
            })
        };
        // 10. Behaviour.
        let motion = run_behaviour(
            request,
            &BehaviourContext {
                pose,
                ball: &ball,
                obstacles: &obstacles,
                profile: &self.profile,
                params: &self.params.behaviour,
                pass: &self.params.pass_coordination,
                kick: self.kick.as_ref(),
                mov2d: &self.params.mov2d,
                velocity: velocity.linear,
            },
        );
        // No behaviour may charge an opponent (a push sends the robot off).
        let motion = crate::play::behaviours::Motion {
            velocity: limit_charge(
                &self.params.charge_limit,
                &self.profile.robot,
                pose.position,
                motion.velocity,
                &obstacles,
            ),
            ..motion
        };
        if motion.behaviour == crate::worldstate::Behaviour::Pass
            && motion.kick_speed > 0.0
            && let Some((to, _)) = plan.pass_to
        {
            self.pass_sent = Some((to, time));
        }
        self.coordination.pass_to = self
            .pass_sent
            .filter(|(_, at)| time - at <= pass_window)
            .map(|(to, _)| to)
            .or((role == Role::Replacer).then_some(plan.pass_to.map(|(to, _)| to)).flatten());
        // 11. Head.
        let head = head_control(&ball);
        // 12. Actuation.
        let mut command = actuate(
            self.id,
            input.sensors.time,
            pose,
            &motion,
            &self.profile.robot,
            self.config.running,
            MAX_KICK_SPEED,
        );
        // The IMU recalibrates against the localization's heading (§4.4.1).
        command.localization_heading = estimate.heading_feedback.map(|h| heading_to_sensor(h, self.config.goal));
        // The body as the cursor shows it: odometry summed, velocity measured.
        let step = input.sensors.odometry;
        self.odometry.add(step);
        if let Some(dt) = self.last_frame_time.map(|t| time - t).filter(|dt| *dt > 0.0) {
            self.measured = step.scaled(1.0 / dt);
        }
        self.last_frame_time = Some(time);
        self.own_command = command;
        self.barrier = input.sensors.grabber.barrier;
        // While the cursor is engaged the robot obeys only the cursor.
        if self.cursor.engaged(time) {
            command = self.cursor_command(time);
        }

        self.cycles = self.cycles.wrapping_add(1);
        self.world.me = RobotRecord {
            id: self.id,
            role,
            behaviour: motion.behaviour,
            team: self.config.team,
            goal: self.config.goal,
            pose,
            velocity,
            flags: RobotFlags {
                running: self.config.running,
                role_forced: self.config.forced_role.is_some(),
                coached: self.coordination.covering.is_some(),
                fallen: body.fallen,
                lost: estimate.lost,
                heading_mismatch: !estimate.lost && estimate.heading_feedback.is_none(),
            },
            battery: body.battery,
            localization_quality: estimate.quality as f32,
            formation: self.formation_index,
        };
        self.world.ball = ball;
        self.world.airborne = airborne;
        self.world.obstacles = obstacles;
        self.ball_estimate = ball_estimate;
        self.seen_obstacles = obstacle_stage.seen;
        self.world.team_mates = mates.into_iter().cloned().collect();

        // Keep the share rate on average even when it is not a whole number of cycles.
        let share = (time >= self.next_share - 1e-9).then(|| {
            let period = self.params.team.share_period;
            self.next_share = if self.next_share + period > time { self.next_share + period } else { time + period };
            SharedState {
                robot: self.world.me,
                ball: self.world.ball,
                obstacles: self.world.obstacles.clone(),
                agent_time: time,
                cycle: self.cycles,
                coordination: self.coordination,
            }
        });
        let detail = share.as_ref().map(|_| WorldModelDetail {
            robot: self.id,
            agent_time: time,
            line_points: self.localization.used_points().iter().map(|p| pose.to_robot(*p)).collect(),
            ball_measurements: percepts.ball_candidates.clone(),
            obstacles: self
                .seen_obstacles
                .iter()
                .map(|o| ObstacleOutline { left: o.left, right: o.right, id: o.id })
                .collect(),
            trajectory: self.world.airborne.drawn.clone(),
            crossing: self.world.airborne.goal_crossing.map(|c| c.point.ground()),
        });
        CycleOutput { command, share, detail, head, game }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::Point2;
    use crate::league::tests::msl;
    use crate::params::tests::agent_params;
    use crate::play::formation::FormationName;

    #[test]
    fn a_setup_switches_the_formation_and_the_free_play_slots_move() {
        let profile = Arc::new(msl());
        let params = agent_params();
        let config = RobotConfig { running: true, ..Default::default() };
        let mut agent = Agent::new(2, profile.clone(), params.clone(), config);
        let ball = Point2::new(1.0, -2.0);
        let slots =
            |a: &Agent| strategic_positions(&params.strategy, a.formation().0, &profile, GameState::FreePlay, ball);
        let depth = |s: &[Point2<crate::frames::Field>]| s.iter().map(|p| p.x).sum::<f64>();
        let before = slots(&agent);
        assert_eq!(agent.formation().1, 0);
        assert_eq!(agent.world().me.formation, 0);
        agent.configure(RobotConfig { formation: Some(FormationName::new("defensive 3-back").unwrap()), ..config });
        let after = slots(&agent);
        assert_eq!(agent.formation().0.name, "defensive 3-back");
        assert_ne!(before, after);
        assert!(depth(&after) < depth(&before) - 1.0, "{before:?} → {after:?}");
        // Its shared record shows the formation it took.
        let frame = SensorFrame { robot: 2, ..Default::default() };
        agent.cycle(CycleInput { time: 0.0, sensors: &frame, team_mates: &[], coach: &[] });
        assert_eq!(agent.world().me.formation, 1);
        // A name its library lacks changes nothing; no name keeps the formation too.
        agent.configure(RobotConfig { formation: Some(FormationName::new("wall").unwrap()), ..config });
        agent.configure(config);
        assert_eq!((agent.formation().0.name.as_str(), agent.formation().1), ("defensive 3-back", 1));
        agent.configure(RobotConfig { formation: Some(FormationName::new("attacking 1-2").unwrap()), ..config });
        assert!(depth(&slots(&agent)) > depth(&before) + 1.0);
    }

    /// Issue 8: when team mates go quiet (a lossy network), the robot falls
    /// back on its own perception instead of their last word.
    #[test]
    fn a_quiet_team_mate_is_no_longer_believed() {
        use crate::worldstate::{BallRecord, SharedState};
        let profile = Arc::new(msl());
        let params = agent_params();
        let timeout = params.team.team_mate_timeout;
        let config = RobotConfig { running: true, ..Default::default() };
        let mut heard = Agent::new(2, profile.clone(), params.clone(), config);
        let mut alone = Agent::new(2, profile, params, config);
        let team_ball = Point2::new(2.5, 1.5);
        let mut shared = SharedState::default();
        shared.robot.id = 1;
        shared.ball = BallRecord { position: team_ball, visible: true, ..Default::default() };
        let mates = [TeamMate { shared, received_at: 0.0 }];
        // The robot sees no ball itself.
        let frame = SensorFrame { robot: 2, ..Default::default() };
        let cycle = |a: &mut Agent, time: f64, mates: &[TeamMate]| {
            a.cycle(CycleInput { time, sensors: &frame, team_mates: mates, coach: &[] });
            a.world().ball
        };
        let fresh = cycle(&mut heard, 0.1, &mates);
        cycle(&mut alone, 0.1, &[]);
        assert!((fresh.position - team_ball).norm() < 1e-9, "a fresh mate's ball is played: {fresh:?}");
        // Past the timeout the mate's word is dropped: the same as never hearing it.
        let late = 0.1 + timeout + 0.05;
        let quiet = cycle(&mut heard, late, &mates);
        let own = cycle(&mut alone, late, &[]);
        assert!((quiet.position - team_ball).norm() > 0.1, "a quiet mate's ball is still played: {quiet:?}");
        assert_eq!(quiet.position, own.position);
    }

    #[test]
    fn under_the_cursor_the_robot_obeys_at_once_stops_on_the_deadman_and_kicks_only_with_the_barrier() {
        use crate::remote::cursor::{CursorMotion, Strike};
        let params = agent_params();
        let deadman = params.cursor.deadman_s;
        let mut agent = Agent::new(2, Arc::new(msl()), params, RobotConfig { running: true, ..Default::default() });
        let frame = |time: f64, barrier: bool| SensorFrame {
            robot: 2,
            time,
            grabber: crate::remote::grabber::GrabberReading { barrier, ..Default::default() },
            ..Default::default()
        };
        let cycle = |agent: &mut Agent, f: &SensorFrame| {
            agent.cycle(CycleInput { time: f.time, sensors: f, team_mates: &[], coach: &[] }).command
        };
        cycle(&mut agent, &frame(0.0, false));
        let order = |vx, strike, request| CursorOrder {
            command: CursorCommand {
                motion: CursorMotion::Wheels { vx, vy: 0.0, omega: 0.0 },
                strike,
                slot: None,
                request,
            },
            grabber: GrabberMode::Grab,
            calibrate: Some(GrabberCalibration::Low),
            stamp_unix_us: 77,
        };
        let now = agent.cursor(0.01, order(0.5, None, 0));
        assert_eq!(now.velocity.vx, 0.5);
        assert_eq!(
            (now.grabber, now.grabber_calibrate, now.cursor_stamp_unix_us),
            (Some(GrabberMode::Grab), Some(GrabberCalibration::Low), 77)
        );
        // The next cycle obeys the cursor too, and the calibration went once.
        let next = cycle(&mut agent, &frame(0.04, false));
        assert_eq!((next.velocity.vx, next.grabber_calibrate), (0.5, None));
        assert!(agent.cursor_state(0.04).active);
        // No ball in the gap: no kick; with the barrier, one.
        assert_eq!(agent.cursor(0.05, order(0.0, Some(Strike::Kick { power: 1.0 }), 1)).kick_speed, 0.0);
        assert!(cycle(&mut agent, &frame(0.08, true)).kick_speed > 0.0);
        assert_eq!(cycle(&mut agent, &frame(0.12, true)).kick_speed, 0.0);
        // Between frames the halt is due once the dead-man time has passed, and once only.
        assert!(!agent.cursor_halt_due(0.05 + deadman * 0.9));
        assert!(agent.cursor_halt_due(0.05 + deadman * 1.1));
        let halt = agent.cursor_halt(0.05 + deadman * 1.1);
        assert!(halt.halt && halt.velocity == Twist2::ZERO);
        assert!(!agent.cursor_halt_due(0.05 + deadman * 1.2));
        // Silence for longer than the dead-man time: stopped, and it says so.
        let late = 0.05 + deadman + 0.05;
        let stopped = cycle(&mut agent, &frame(late, false));
        assert!(stopped.velocity == Twist2::ZERO && stopped.halt);
        let state = agent.cursor_state(late);
        assert!(state.deadman && !state.active);
        assert_eq!(state.commands, 2);
    }

    #[test]
    fn a_team_formation_outside_the_library_joins_it() {
        let mut params = agent_params();
        params.formation.name = "wall".into();
        let agent = Agent::new(1, Arc::new(msl()), params, RobotConfig::default());
        assert_eq!(agent.formation().1, 3);
        assert_eq!(agent.world().me.formation, 3);
    }
}
