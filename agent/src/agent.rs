//! The agent: one cycle runs every stage in thesis order (§4.2, DESIGN.md
//! "The agent cycle") as a function of the previous state, the inputs and
//! the time.

use crate::actuation::actuate;
use crate::airborne_ball::{AirborneBall, AirborneInput, omni_sighting};
use crate::ball_filter::{BallEstimate, BallFilter, BallFilterInput};
use crate::behaviours::{BehaviourContext, run_behaviour};
use crate::detail::{ObstacleOutline, WorldModelDetail};
use crate::game_state::{GameState, GameStateTracker};
use crate::head::{HeadCommand, head_control};
use crate::league::LeagueProfile;
use crate::localization::{Localization, LocalizationInput};
use crate::messages::{ActuatorCommand, SensorFrame};
use crate::obstacles::{ObstacleStage, ObstacleStageInput, SeenObstacle};
use crate::own_velocity::OwnVelocity;
use crate::params::AgentParams;
use crate::perception::perceive;
use crate::proprioception::{heading_to_sensor, proprioception};
use crate::roles::{Candidate, execute_role, select_role};
use crate::strategy::strategic_positions;
use crate::worldstate::{
    GoalColour, RobotFlags, RobotId, RobotRecord, Role, SharedState, TeamColour, TeamMate, WorldState,
};
use std::sync::Arc;

/// What the basestation has configured on this robot.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotConfig {
    pub team: TeamColour,
    pub goal: GoalColour,
    pub running: bool,
    pub forced_role: Option<Role>,
}

pub struct CycleInput<'a> {
    /// Agent time, s (the sensor frame's clock).
    pub time: f64,
    pub sensors: &'a SensorFrame,
    /// The latest shared state of each team mate, with arrival times.
    pub team_mates: &'a [TeamMate],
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
    pub fn new(id: RobotId, profile: Arc<LeagueProfile>, params: AgentParams, config: RobotConfig) -> Self {
        let world = WorldState {
            me: RobotRecord {
                id,
                team: config.team,
                goal: config.goal,
                flags: RobotFlags {
                    running: config.running,
                    role_forced: config.forced_role.is_some(),
                    coached: false,
                },
                ..Default::default()
            },
            ..Default::default()
        };
        Agent {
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

    pub fn cycle(&mut self, input: CycleInput<'_>) -> CycleOutput {
        let time = input.time;
        // 1–2. Proprioception and perception.
        let body = proprioception(input.sensors, self.config.goal);
        let percepts = perceive(input.sensors, &self.params.perception);
        // 3–4. Localization and own velocity.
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
        let slots = strategic_positions(&self.params.strategy, &self.profile, game, ball.position);
        // 9. Role.
        let mut players: Vec<Candidate> = mates
            .iter()
            .filter(|m| m.shared.robot.flags.running)
            .map(|m| Candidate {
                id: m.shared.robot.id,
                position: m.shared.robot.pose.position,
                was_striker: m.shared.robot.role == Role::Striker,
            })
            .collect();
        players.push(Candidate {
            id: self.id,
            position: pose.position,
            was_striker: self.world.me.role == Role::Striker,
        });
        let (role, slot) = select_role(&self.params.roles, self.id, &players, ball.position, self.config.forced_role);
        let request = execute_role(
            role,
            slot,
            game,
            pose,
            &ball,
            &slots,
            self.params.strategy.kickoff_position(0),
            &self.params.behaviour,
            self.profile.own_goal(),
            &airborne,
        );
        // 10. Behaviour.
        let motion = run_behaviour(
            request,
            &BehaviourContext {
                pose,
                ball: &ball,
                obstacles: &obstacles,
                profile: &self.profile,
                params: &self.params.behaviour,
            },
        );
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
                coached: false,
            },
            battery: body.battery,
            localization_quality: estimate.quality as f32,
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
