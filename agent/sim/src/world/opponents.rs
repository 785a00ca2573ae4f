//! The simple opposing team built into the simulator. It sees the world as
//! it is (no perception) and plays plainly: a goalkeeper on its line, the
//! nearest player chases the ball and shoots, the others hold a shape.
//! Some shots are lobs (thesis §4.3.3), aimed to dip under the crossbar.
//! At their own set pieces the replacer passes to the team mate with the
//! clearest line, which is what a covering opponent (§4.5.4) spoils; a
//! penalised robot stands still off the field.

use crate::params::{OpponentParams, SimParams};
use crate::world::ball_flight::lob_speed_on_the_move;
use crate::world::simulator::{AWAY_TEAM, SimBall, SimRobot, initial_position};
use touchline_agent::frames::{Field, Point2, Pose2, Twist2, Vec2, wrap_angle};
use touchline_agent::league::LeagueProfile;
use touchline_agent::math::rng::SimRng;
use touchline_agent::messages::{ActuatorCommand, RefereePhase, RefereeSignal, SetPiece};
use touchline_agent::worldstate::RobotId;

/// What the opponents know of the game beyond the referee's call.
#[derive(Clone, Debug, Default)]
pub struct Situation {
    pub signal: RefereeSignal,
    /// Their robots the referee has taken off.
    pub penalized: Vec<RobotId>,
    /// Play has restarted and nobody has touched the ball yet.
    pub set_piece_on: bool,
}

pub struct OpponentTeam {
    params: OpponentParams,
    pub enabled: bool,
    /// Chooses which shots are lobs and how high they come in.
    rng: SimRng,
}

/// Gain from position error to speed, 1/s, and from heading error to turn rate.
const POSITION_GAIN: f64 = 2.0;
const HEADING_GAIN: f64 = 3.0;

impl OpponentTeam {
    pub fn new(params: OpponentParams, rng: SimRng) -> Self {
        Self { params, enabled: true, rng }
    }

    /// Commands for every away robot, by robot index.
    pub fn commands(
        &mut self,
        profile: &LeagueProfile,
        sim: &SimParams,
        robots: &[SimRobot],
        ball: &SimBall,
        situation: &Situation,
    ) -> Vec<(usize, ActuatorCommand)> {
        if !self.enabled {
            return Vec::new();
        }
        let signal = &situation.signal;
        // Work in the away team's own field frame, then map back.
        let to_own = |p: Point2<Field>| Point2::<Field>::new(-p.x, -p.y);
        let ball_own = to_own(ball.position);
        let max_speed = profile.robot.max_speed * self.params.speed_fraction;
        let chaser = robots
            .iter()
            .enumerate()
            .filter(|(_, r)| r.team == AWAY_TEAM && r.id != 1 && !situation.penalized.contains(&r.id))
            .min_by(|a, b| {
                let da = to_own(a.1.pose.position).distance(ball_own);
                let db = to_own(b.1.pose.position).distance(ball_own);
                da.total_cmp(&db)
            })
            .map(|(i, _)| i);
        let our_set_piece = signal.kicker == Some(AWAY_TEAM);
        let pass_to = (our_set_piece && situation.set_piece_on && signal.set_piece != SetPiece::Penalty)
            .then(|| open_receiver(robots, chaser, ball_own, &situation.penalized, to_own))
            .flatten();
        let mut out = Vec::new();
        for (i, r) in robots.iter().enumerate().filter(|(_, r)| r.team == AWAY_TEAM) {
            let pose = r.pose.mirrored();
            let mut command = ActuatorCommand { robot: r.id, ..Default::default() };
            if situation.penalized.contains(&r.id) {
                out.push((i, command));
                continue;
            }
            match signal.phase {
                RefereePhase::Stop => {}
                RefereePhase::Prepare => {
                    let mut target = initial_position(profile, r.id);
                    if our_set_piece && Some(i) == chaser {
                        let behind = ball_own - Vec2::new(profile.robot.radius + 0.4, 0.0);
                        target = Pose2 { position: behind, heading: 0.0 };
                    }
                    command.velocity = drive(&pose, target.position, target.heading, max_speed);
                }
                RefereePhase::Play => {
                    if r.id == 1 {
                        let x = -profile.half_length() + 0.4;
                        let y = ball_own.y.clamp(-profile.field.goal_width / 2.0, profile.field.goal_width / 2.0);
                        command.velocity = drive(&pose, Point2::new(x, y), 0.0, max_speed);
                    } else if Some(i) == chaser {
                        let holding = ball.held_by == Some(i);
                        command = match pass_to {
                            Some(target) if holding => self.pass(profile, sim, &pose, r, target, max_speed),
                            _ => self.chase(profile, sim, &pose, r, holding, ball_own, max_speed),
                        };
                    } else {
                        let home = initial_position(profile, r.id).position;
                        let shifted = Point2::new(home.x + 0.5 * ball_own.x, home.y + 0.3 * ball_own.y);
                        let face = (ball_own - pose.position).angle();
                        command.velocity = drive(&pose, shifted, face, max_speed);
                    }
                }
            }
            command.robot = r.id;
            out.push((i, command));
        }
        out
    }

    #[allow(clippy::too_many_arguments)]
    fn chase(
        &mut self,
        profile: &LeagueProfile,
        sim: &SimParams,
        pose: &Pose2,
        robot: &SimRobot,
        holding: bool,
        ball_own: Point2<Field>,
        max_speed: f64,
    ) -> ActuatorCommand {
        let goal = profile.opponent_goal();
        let to_goal = (goal - ball_own).normalized();
        let mut command = ActuatorCommand { robot: robot.id, dribbler: true, ..Default::default() };
        if holding {
            let heading_to_goal = (goal - pose.position).angle();
            let aligned = wrap_angle(heading_to_goal - pose.heading).abs() < 0.2;
            if aligned && pose.position.distance(goal) < self.params.shoot_distance {
                command.kick_speed = self.params.kick_speed.min(sim.body.max_kick_speed) as f32;
                if self.rng.chance(self.params.lob_fraction) {
                    // The ball's ground distance to the goal line along the shot.
                    let distance = (goal.x - ball_own.x) / pose.heading.cos().max(0.1);
                    let [low, high] = self.params.lob_height;
                    let height = self.rng.range(low, high);
                    // It allows for its own run, which the ball keeps.
                    let forward = (-robot.velocity).dot(Vec2::from_angle(pose.heading));
                    if let Some(speed) = lob_speed_on_the_move(distance, self.params.lob_elevation, height, forward) {
                        command.kick_speed = speed.min(sim.body.max_kick_speed) as f32;
                        command.kick_elevation = self.params.lob_elevation as f32;
                    }
                }
            }
            command.velocity = drive(pose, goal, heading_to_goal, max_speed * 0.6);
        } else {
            // Come at the ball from behind, facing the goal.
            let behind = ball_own - to_goal * (profile.robot.radius + profile.ball.radius);
            let far = pose.position.distance(behind) > 0.5;
            let target = if far { behind - to_goal * 0.3 } else { behind + to_goal * 0.2 };
            command.velocity = drive(pose, target, to_goal.angle(), max_speed);
        }
        command
    }
}

impl OpponentTeam {
    /// Turns towards the receiver with the ball and kicks it so it arrives at a catchable speed.
    fn pass(
        &self,
        profile: &LeagueProfile,
        sim: &SimParams,
        pose: &Pose2,
        robot: &SimRobot,
        target: Point2<Field>,
        max_speed: f64,
    ) -> ActuatorCommand {
        let heading = (target - pose.position).angle();
        let mut command = ActuatorCommand { robot: robot.id, dribbler: true, ..Default::default() };
        command.velocity = drive(pose, pose.position, heading, max_speed);
        if wrap_angle(heading - pose.heading).abs() < 0.1 {
            let d = pose.position.distance(target);
            let arrive = self.params.pass_arrival_speed;
            let speed = (arrive * arrive + 2.0 * profile.ball.rolling_deceleration * d).sqrt();
            command.kick_speed = speed.min(sim.body.max_kick_speed) as f32;
        }
        command
    }
}

/// The team mate (own frame) whose line from the ball passes farthest from
/// any home robot.
fn open_receiver(
    robots: &[SimRobot],
    replacer: Option<usize>,
    ball_own: Point2<Field>,
    penalized: &[RobotId],
    to_own: impl Fn(Point2<Field>) -> Point2<Field>,
) -> Option<Point2<Field>> {
    let defenders: Vec<Point2<Field>> =
        robots.iter().filter(|r| r.team != AWAY_TEAM).map(|r| to_own(r.pose.position)).collect();
    robots
        .iter()
        .enumerate()
        .filter(|(i, r)| r.team == AWAY_TEAM && r.id != 1 && Some(*i) != replacer && !penalized.contains(&r.id))
        .map(|(_, r)| {
            let at = to_own(r.pose.position);
            let clearance = defenders.iter().map(|d| d.distance_to_segment(ball_own, at)).fold(f64::INFINITY, f64::min);
            (at, clearance)
        })
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(at, _)| at)
}

/// A proportional drive towards `target` with final heading, as a robot-frame twist.
fn drive(pose: &Pose2, target: Point2<Field>, heading: f64, max_speed: f64) -> Twist2 {
    let v = ((target - pose.position) * POSITION_GAIN).clamped(max_speed);
    let local = pose.vec_to_robot(v);
    Twist2 { vx: local.x, vy: local.y, omega: HEADING_GAIN * wrap_angle(heading - pose.heading) }
}
