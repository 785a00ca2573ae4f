//! Stage 10, behaviours (thesis §3.2.1.4, §5.1.1.2): the actions roles are
//! built from. Each turns a request into a wanted field-frame velocity, a
//! turn rate and the grabber and kicker commands; obstacles push the path
//! aside on the way.

use crate::frames::{Field, Point2, Pose2, Vec2, wrap_angle};
use crate::kick::kick_power::KickModel;
use crate::league::LeagueProfile;
use crate::motion::mov2d::{Mov2dParams, mov2d_velocity};
use crate::params::BehaviourParams;
use crate::play::pass_coordination::{PassCoordinationParams, pass_speed};
use crate::worldstate::{BallRecord, Behaviour, ObstacleRecord};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BehaviourRequest {
    Stop,
    MoveToPoint {
        target: Point2<Field>,
        heading: f64,
    },
    /// Go round behind the ball and take it in the grabber.
    GetBall,
    /// With the ball held: dribble towards the goal and shoot when aimed.
    AttackWithBall,
    /// The goalkeeper's stand between the ball and the goal.
    Guard,
    /// The goalkeeper goes out to a ball close to its goal and kicks it away.
    ClearBall,
    /// The goalkeeper runs to where a lob will cross its line (§4.3.3).
    Intercept {
        target: Point2<Field>,
        heading: f64,
    },
    /// With the ball held: turn to the receiver at `target` and pass (§6.1.1).
    Pass {
        target: Point2<Field>,
    },
    /// Meet a pass on its way: step onto the ball's path, facing it.
    Receive,
    /// Stand between an opponent and the ball (§4.5.4).
    Cover {
        target: Point2<Field>,
        heading: f64,
    },
    /// Without a pose: go straight at the ball, and with it keep going the
    /// way the robot came (StrikerDummy).
    DummyDribble,
    /// Without a pose, facing the opponents at our kick-off: kick straight ahead.
    KickForward,
    /// Stand still while localization searches for the pose.
    Relocalize,
    /// Arrive at `target` with `final_velocity` on a mov2d trajectory (§4.7):
    /// a receiver reaching its spot at rest, ready for the pass.
    ArriveAt {
        target: Point2<Field>,
        heading: f64,
        final_velocity: Vec2<Field>,
    },
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    pub behaviour: Behaviour,
    pub velocity: Vec2<Field>,
    pub omega: f64,
    pub kick_speed: f64,
    /// A lob through the kick table: the kicker's power setpoint, 0 for none.
    pub kick_power: f64,
    pub dribbler: bool,
}

pub struct BehaviourContext<'a> {
    pub pose: Pose2,
    pub ball: &'a BallRecord,
    pub obstacles: &'a [ObstacleRecord],
    pub profile: &'a LeagueProfile,
    pub params: &'a BehaviourParams,
    pub pass: &'a PassCoordinationParams,
    /// The robot's kick table; without one it shoots flat.
    pub kick: Option<&'a KickModel>,
    pub mov2d: &'a Mov2dParams,
    /// The robot's own velocity, field frame, for the kick compensation.
    pub velocity: Vec2<Field>,
}

pub fn run_behaviour(request: BehaviourRequest, ctx: &BehaviourContext<'_>) -> Motion {
    let p = ctx.params;
    let max_speed = ctx.profile.robot.max_speed;
    let goal = ctx.profile.opponent_goal();
    match request {
        BehaviourRequest::Stop => Motion::default(),
        BehaviourRequest::MoveToPoint { target, heading } => {
            Motion { behaviour: Behaviour::MoveToPoint, ..move_to(ctx, target, heading, max_speed, true) }
        }
        BehaviourRequest::GetBall => {
            let ball = ctx.ball.position;
            let aim = (goal - ball).normalized();
            let contact = ctx.profile.robot.radius + ctx.profile.ball.radius;
            let behind = ball - aim * (contact + p.approach_distance);
            let lined_up = ctx.pose.position.distance(behind) < p.approach_distance
                || (ctx.pose.to_robot(ball).x > 0.0
                    && ctx.pose.position.distance(ball) < contact + p.approach_distance);
            let target = if lined_up { ball } else { behind };
            let heading = (ball - ctx.pose.position).angle();
            let mut m = move_to(ctx, target, heading, max_speed, !lined_up);
            m.behaviour = Behaviour::MoveToBall;
            m.dribbler = true;
            m
        }
        BehaviourRequest::AttackWithBall => {
            let heading = (goal - ctx.pose.position).angle();
            let aim_error = wrap_angle(heading - ctx.pose.heading).abs();
            let in_range = ctx.pose.position.distance(goal) < p.kick_distance;
            if in_range && aim_error < p.kick_alignment {
                // A lob that crosses the goal line at the wanted height (§6.1.5); a
                // flat shot if the table cannot reach it.
                let along = ctx.pose.heading.cos();
                let to_line = (goal.x - ctx.ball.position.x) / along.max(0.1);
                let velocity = ctx.pose.vec_to_robot(ctx.velocity);
                return match ctx.kick.map(|kick| kick.shot(to_line, p.shot_height, velocity)) {
                    Some(Ok(k)) if k.reach == crate::kick::kick_power::Reach::Within => {
                        Motion { behaviour: Behaviour::Kick, kick_power: k.power, dribbler: true, ..Default::default() }
                    }
                    _ => Motion {
                        behaviour: Behaviour::Kick,
                        kick_speed: p.kick_speed,
                        dribbler: true,
                        ..Default::default()
                    },
                };
            }
            let mut m = move_to(ctx, goal, heading, max_speed * p.dribble_speed_fraction, true);
            m.omega = m.omega.clamp(-p.dribble_max_turn, p.dribble_max_turn);
            // Turning with the ball: slow down so it stays in the grabber.
            m.velocity = m.velocity * (1.0 - (aim_error / std::f64::consts::PI)).max(0.2);
            m.behaviour = Behaviour::Dribble;
            m.dribbler = true;
            m
        }
        BehaviourRequest::Guard => {
            let own = ctx.profile.own_goal();
            let half_goal = ctx.profile.field.goal_width / 2.0;
            let ball = ctx.ball.position;
            let x = own.x + p.goalie_line_offset;
            // Stand where the line from the ball to the goal centre crosses the guard line.
            let y = if ctx.ball.visible && (ball.x - own.x).abs() > 1e-3 {
                ((ball.y - own.y) * (x - own.x) / (ball.x - own.x)).clamp(-half_goal, half_goal)
            } else {
                0.0
            };
            let heading = (ball - ctx.pose.position).angle();
            Motion { behaviour: Behaviour::Guard, ..move_to(ctx, Point2::new(x, y), heading, max_speed, false) }
        }
        BehaviourRequest::Intercept { target, heading } => {
            let urgent = BehaviourParams { position_gain: p.goalie_intercept_gain, ..p.clone() };
            let ctx = BehaviourContext { params: &urgent, ..*ctx };
            Motion { behaviour: Behaviour::Guard, ..move_to(&ctx, target, heading, max_speed, false) }
        }
        BehaviourRequest::Pass { target } => {
            let heading = (target - ctx.ball.position).angle();
            if wrap_angle(heading - ctx.pose.heading).abs() < p.kick_alignment {
                let distance = ctx.ball.position.distance(target);
                return Motion {
                    behaviour: Behaviour::Pass,
                    kick_speed: pass_speed(ctx.pass, distance, ctx.profile.ball.rolling_deceleration),
                    dribbler: true,
                    ..Default::default()
                };
            }
            // Turn around the ball, not the body (§5.1.1.2's rotate about a
            // point): the ball keeps its spot, so a restart is not put in play
            // by the turn before the pass.
            let omega = (p.heading_gain * wrap_angle(heading - ctx.pose.heading))
                .clamp(-p.dribble_max_turn, p.dribble_max_turn);
            let radius = ctx.ball.relative.coords().norm();
            let velocity = ctx.pose.vec_to_field(Vec2::new(0.0, -omega * radius));
            Motion { behaviour: Behaviour::Pass, velocity, omega, dribbler: true, ..Default::default() }
        }
        BehaviourRequest::Receive => {
            // The nearest point of the ball's rolling line, not behind the ball.
            let ball = ctx.ball.position;
            let v = ctx.ball.velocity;
            let meet = if v.norm() > 0.2 {
                let dir = v.normalized();
                ball + dir * (ctx.pose.position - ball).dot(dir).max(0.0)
            } else {
                ball
            };
            let heading = (ball - ctx.pose.position).angle();
            let mut m = move_to(ctx, meet, heading, max_speed, false);
            m.behaviour = Behaviour::MoveToBall;
            m.dribbler = true;
            m
        }
        BehaviourRequest::Cover { target, heading } => {
            Motion { behaviour: Behaviour::Cover, ..move_to(ctx, target, heading, max_speed, true) }
        }
        BehaviourRequest::DummyDribble => {
            let rel = ctx.ball.relative;
            if ctx.ball.engaged {
                let forward = ctx.pose.vec_to_field(Vec2::new(max_speed * p.dribble_speed_fraction, 0.0));
                return Motion {
                    behaviour: Behaviour::Dribble,
                    velocity: forward,
                    dribbler: true,
                    ..Default::default()
                };
            }
            let toward = ctx.pose.vec_to_field(Vec2::new(rel.x, rel.y)) * p.position_gain;
            Motion {
                behaviour: Behaviour::MoveToBall,
                velocity: toward.clamped(max_speed),
                omega: p.heading_gain * rel.y.atan2(rel.x),
                dribbler: true,
                ..Default::default()
            }
        }
        BehaviourRequest::KickForward => {
            Motion { behaviour: Behaviour::Kick, kick_speed: p.kick_speed, dribbler: true, ..Default::default() }
        }
        BehaviourRequest::Relocalize => Motion { behaviour: Behaviour::Relocalize, ..Default::default() },
        BehaviourRequest::ArriveAt { target, heading, final_velocity } => {
            let limits = &ctx.profile.robot;
            let planned = mov2d_velocity(
                ctx.mov2d,
                ctx.pose.position,
                ctx.velocity,
                target,
                final_velocity,
                max_speed,
                limits.max_acceleration,
            );
            // Where mov2d has no plan (already there, or Alg. 8 gives up), the plain drive.
            let mut m = move_to(ctx, target, heading, max_speed, true);
            if let Ok(v) = planned {
                m.velocity = v;
            }
            Motion { behaviour: Behaviour::MoveToPoint, ..m }
        }
        BehaviourRequest::ClearBall => {
            if ctx.ball.engaged {
                let heading = (goal - ctx.pose.position).angle();
                if wrap_angle(heading - ctx.pose.heading).abs() < 2.0 * p.kick_alignment {
                    return Motion {
                        behaviour: Behaviour::Kick,
                        kick_speed: p.kick_speed,
                        dribbler: true,
                        ..Default::default()
                    };
                }
                let mut m = move_to(ctx, ctx.pose.position, heading, 0.0, false);
                m.behaviour = Behaviour::Kick;
                m.dribbler = true;
                return m;
            }
            let heading = (ctx.ball.position - ctx.pose.position).angle();
            let mut m = move_to(ctx, ctx.ball.position, heading, max_speed, false);
            m.behaviour = Behaviour::MoveToBall;
            m.dribbler = true;
            m
        }
    }
}

/// Proportional drive to a point with a final heading, slowed near the goal
/// point and pushed away from near obstacles.
fn move_to(ctx: &BehaviourContext<'_>, target: Point2<Field>, heading: f64, max_speed: f64, avoid: bool) -> Motion {
    let p = ctx.params;
    let mut v = (target - ctx.pose.position) * p.position_gain;
    if avoid {
        for o in ctx.obstacles {
            let away = ctx.pose.position - o.position;
            let d = away.norm();
            if d < p.avoid_distance && d > 1e-6 && o.position.distance(target) > 0.3 {
                v += away.normalized() * (p.avoid_gain * (p.avoid_distance - d) / p.avoid_distance * max_speed);
            }
        }
    }
    Motion {
        velocity: v.clamped(max_speed),
        omega: p.heading_gain * wrap_angle(heading - ctx.pose.heading),
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::league::tests::msl;
    use crate::params::tests::agent_params;

    /// Runs `check` in a context at `pose` seeing `ball`, with the shipped parameters.
    fn in_context<R>(pose: Pose2, ball: &BallRecord, check: impl FnOnce(&BehaviourContext<'_>) -> R) -> R {
        let profile = msl();
        let all = agent_params();
        check(&BehaviourContext {
            pose,
            ball,
            obstacles: &[],
            profile: &profile,
            params: &all.behaviour,
            pass: &all.pass_coordination,
            kick: all.kick.for_robot(2).as_ref(),
            mov2d: &all.mov2d,
            velocity: Vec2::zero(),
        })
    }

    #[test]
    fn move_to_point_heads_for_the_target() {
        let ball = BallRecord::default();
        in_context(Pose2::new(0.0, 0.0, 0.0), &ball, |ctx| {
            let m = run_behaviour(BehaviourRequest::MoveToPoint { target: Point2::new(0.0, 3.0), heading: 1.0 }, ctx);
            assert!(m.velocity.y > 0.0 && m.velocity.x.abs() < 1e-9);
            assert!(m.omega > 0.0);
            assert_eq!(m.behaviour, Behaviour::MoveToPoint);
        });
    }

    #[test]
    fn aimed_striker_with_the_ball_kicks() {
        let ball = BallRecord { engaged: true, visible: true, position: Point2::new(5.3, 0.0), ..Default::default() };
        in_context(Pose2::new(5.0, 0.0, 0.0), &ball, |ctx| {
            let m = run_behaviour(BehaviourRequest::AttackWithBall, ctx);
            assert_eq!(m.behaviour, Behaviour::Kick);
            // A lob through the kick table, not a flat kick.
            assert!(m.kick_power > 0.0 && m.kick_speed == 0.0, "{m:?}");
            // Far away it dribbles instead.
            let far = BehaviourContext { pose: Pose2::new(-5.0, 0.0, 0.0), ..*ctx };
            assert_eq!(run_behaviour(BehaviourRequest::AttackWithBall, &far).behaviour, Behaviour::Dribble);
        });
    }

    #[test]
    fn goalie_stands_between_ball_and_goal() {
        let ball = BallRecord { visible: true, position: Point2::new(0.0, 4.0), ..Default::default() };
        in_context(Pose2::new(-8.6, 0.0, 0.0), &ball, |ctx| {
            let m = run_behaviour(BehaviourRequest::Guard, ctx);
            assert!(m.velocity.y > 0.0, "should move towards the ball side: {:?}", m.velocity);
        });
    }

    #[test]
    fn a_pass_turns_to_the_receiver_then_kicks_for_the_distance() {
        let ball = BallRecord { engaged: true, visible: true, position: Point2::new(0.3, 0.0), ..Default::default() };
        in_context(Pose2::new(0.0, 0.0, 0.0), &ball, |ctx| {
            let behind = run_behaviour(BehaviourRequest::Pass { target: Point2::new(0.0, 4.0) }, ctx);
            assert_eq!(behind.kick_speed, 0.0);
            assert!(behind.omega > 0.0);
            let near = run_behaviour(BehaviourRequest::Pass { target: Point2::new(2.3, 0.0) }, ctx);
            let far = run_behaviour(BehaviourRequest::Pass { target: Point2::new(6.3, 0.0) }, ctx);
            assert!(near.kick_speed > 0.0 && far.kick_speed > near.kick_speed);
        });
    }

    #[test]
    fn a_pass_turns_around_the_ball_so_the_ball_keeps_its_spot() {
        let target = Point2::new(-3.0, 0.3);
        let (mut pose, dt) = (Pose2::new(-0.3, 0.0, 0.0), 0.02);
        let front = |pose: Pose2| pose.position + Vec2::from_angle(pose.heading) * 0.3;
        let spot = front(pose);
        for _ in 0..500 {
            let position = front(pose);
            let ball = BallRecord {
                engaged: true,
                visible: true,
                position,
                relative: pose.to_robot(position),
                ..Default::default()
            };
            let m = in_context(pose, &ball, |ctx| run_behaviour(BehaviourRequest::Pass { target }, ctx));
            if m.kick_speed > 0.0 {
                // Turned to the receiver, with the ball where it was.
                assert!(wrap_angle(pose.heading - (target - spot).angle()).abs() < 0.2, "{pose:?}");
                assert!(pose.position.x > spot.x, "it went round the ball: {pose:?}");
                assert!(front(pose).distance(spot) < 0.05, "{:?} vs {spot:?}", front(pose));
                return;
            }
            pose.position += m.velocity * dt;
            pose.heading = wrap_angle(pose.heading + m.omega * dt);
        }
        panic!("never passed: {pose:?}");
    }

    #[test]
    fn arrive_at_follows_a_mov2d_plan_within_the_limits() {
        let ball = BallRecord::default();
        let target = Point2::new(3.0, 1.0);
        in_context(Pose2::new(0.0, 0.0, 0.0), &ball, |start| {
            let (mut pose, mut velocity) = (start.pose, Vec2::<Field>::zero());
            let dt = start.mov2d.period;
            let mut max_accel: f64 = 0.0;
            for _ in 0..400 {
                let ctx = BehaviourContext { pose, velocity, ..*start };
                let request = BehaviourRequest::ArriveAt { target, heading: 0.0, final_velocity: Vec2::zero() };
                let m = run_behaviour(request, &ctx);
                max_accel = max_accel.max((m.velocity - velocity).norm() / dt);
                velocity = m.velocity;
                pose.position += velocity * dt;
            }
            assert!(pose.position.distance(target) < 0.02, "{:?}", pose.position);
            assert!(velocity.norm() < 0.05);
            assert!(max_accel <= start.profile.robot.max_acceleration * 1.01, "{max_accel}");
        });
    }
}
