//! Stage 9, role selection and execution (thesis §3.2.1.4, §5.1.1): the
//! goalkeeper is fixed by number; among the field players the one nearest
//! the ball becomes the Striker (with hysteresis), the others Midfielders
//! on the strategic slots. Each role then picks a behaviour. The
//! goalkeeper answers a lob at its goal by standing where the airborne
//! stage predicts it to cross (§4.3.3).

use crate::airborne_ball::AirborneEstimate;
use crate::behaviours::BehaviourRequest;
use crate::frames::{Field, Point2, Pose2};
use crate::game_state::GameState;
use crate::messages::SetPiece;
use crate::params::{BehaviourParams, RoleParams};
use crate::worldstate::{BallRecord, RobotId, Role};

/// A field player as role selection sees it.
#[derive(Clone, Copy, Debug)]
pub struct Candidate {
    pub id: RobotId,
    pub position: Point2<Field>,
    /// It said it was the Striker: it keeps the benefit of the hysteresis.
    pub was_striker: bool,
}

/// Chooses this robot's role. `players` includes this robot.
pub fn select_role(
    params: &RoleParams,
    me: RobotId,
    players: &[Candidate],
    ball: Point2<Field>,
    forced: Option<Role>,
) -> (Role, usize) {
    if let Some(role) = forced {
        return (role, 0);
    }
    if me == params.goalie_id {
        return (Role::Goalie, 0);
    }
    let field: Vec<&Candidate> = players.iter().filter(|c| c.id != params.goalie_id).collect();
    let cost = |c: &Candidate| {
        let bonus = if c.was_striker { params.striker_hysteresis } else { 0.0 };
        c.position.distance(ball) - bonus
    };
    let striker = field.iter().min_by(|a, b| cost(a).total_cmp(&cost(b)).then(a.id.cmp(&b.id))).map(|c| c.id);
    if striker == Some(me) {
        return (Role::Striker, 0);
    }
    // Midfield slots by number, so every robot agrees without talking.
    let slot = field.iter().filter(|c| Some(c.id) != striker && c.id < me).count();
    (Role::Midfielder, slot)
}

/// What the role wants this cycle.
#[allow(clippy::too_many_arguments)]
pub fn execute_role(
    role: Role,
    slot: usize,
    game: GameState,
    pose: Pose2,
    ball: &BallRecord,
    slots: &[Point2<Field>],
    kickoff_spot: Point2<Field>,
    params: &BehaviourParams,
    own_goal: Point2<Field>,
    airborne: &AirborneEstimate,
) -> BehaviourRequest {
    let face_ball = (ball.position - pose.position).angle();
    let in_play = matches!(game, GameState::FreePlay | GameState::SetPiece { .. });
    if role == Role::Goalie
        && in_play
        && let Some(request) = airborne_intercept(airborne, pose, params, own_goal)
    {
        return request;
    }
    match game {
        GameState::Stopped => BehaviourRequest::Stop,
        GameState::Prepare { set_piece, ours } => match role {
            Role::Goalie => BehaviourRequest::Guard,
            Role::Striker if ours == Some(true) || set_piece == SetPiece::DropBall => {
                // Wait just behind the ball, facing the opponent goal.
                let spot = ball.position + crate::frames::Vec2::new(-(params.approach_distance + 0.3), 0.0);
                BehaviourRequest::MoveToPoint { target: spot, heading: 0.0 }
            }
            Role::Striker => BehaviourRequest::MoveToPoint { target: kickoff_spot, heading: face_ball },
            _ => BehaviourRequest::MoveToPoint { target: slot_at(slots, slot), heading: face_ball },
        },
        GameState::SetPiece { ours: false, .. } => match role {
            Role::Goalie => BehaviourRequest::Guard,
            _ => BehaviourRequest::MoveToPoint {
                target: slot_at(slots, slot.min(slots.len().saturating_sub(1))),
                heading: face_ball,
            },
        },
        GameState::SetPiece { ours: true, .. } | GameState::FreePlay => match role {
            Role::Goalie => {
                let near_goal = ball.visible && ball.position.distance(own_goal) < params.goalie_clear_distance + 1.0;
                if near_goal { BehaviourRequest::ClearBall } else { BehaviourRequest::Guard }
            }
            Role::Striker if ball.engaged => BehaviourRequest::AttackWithBall,
            Role::Striker => BehaviourRequest::GetBall,
            _ => BehaviourRequest::MoveToPoint { target: slot_at(slots, slot), heading: face_ball },
        },
    }
}

/// Where a lob at the goal crosses the goalkeeper's guard line.
fn airborne_intercept(
    airborne: &AirborneEstimate,
    pose: Pose2,
    params: &BehaviourParams,
    own_goal: Point2<Field>,
) -> Option<BehaviourRequest> {
    let crossing = airborne.goal_crossing?;
    let path = airborne.trajectory?;
    let guard_x = own_goal.x + params.goalie_line_offset;
    // The ground track is straight: where it meets the guard line, or the goal line when it is parallel.
    let y = if path.velocity.x.abs() > 1e-9 {
        path.at(path.t0 + (guard_x - path.origin.x) / path.velocity.x).y
    } else {
        crossing.point.y
    };
    let heading = airborne.position.map_or(pose.heading, |p| (p.ground() - pose.position).angle());
    Some(BehaviourRequest::Intercept { target: Point2::new(guard_x, y), heading })
}

fn slot_at(slots: &[Point2<Field>], k: usize) -> Point2<Field> {
    slots.get(k).or(slots.last()).copied().unwrap_or(Point2::origin())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> RoleParams {
        RoleParams { goalie_id: 1, striker_hysteresis: 0.5 }
    }

    fn players() -> Vec<Candidate> {
        vec![
            Candidate { id: 1, position: Point2::new(-8.0, 0.0), was_striker: false },
            Candidate { id: 2, position: Point2::new(1.0, 0.0), was_striker: false },
            Candidate { id: 3, position: Point2::new(-2.0, 0.0), was_striker: false },
            Candidate { id: 4, position: Point2::new(-4.0, 2.0), was_striker: false },
        ]
    }

    #[test]
    fn nearest_field_player_strikes_others_take_slots() {
        let ball = Point2::new(0.0, 0.0);
        assert_eq!(select_role(&params(), 1, &players(), ball, None).0, Role::Goalie);
        assert_eq!(select_role(&params(), 2, &players(), ball, None).0, Role::Striker);
        assert_eq!(select_role(&params(), 3, &players(), ball, None), (Role::Midfielder, 0));
        assert_eq!(select_role(&params(), 4, &players(), ball, None), (Role::Midfielder, 1));
    }

    #[test]
    fn the_striker_keeps_its_role_within_the_hysteresis() {
        let ball = Point2::new(-0.6, 0.0);
        // Robot 3 is 1.4 m away, robot 2 is 1.6 m away but is the striker.
        let mut ps = players();
        ps[1].was_striker = true;
        let (role, _) = select_role(&params(), 2, &ps, ball, None);
        assert_eq!(role, Role::Striker);
    }

    #[test]
    fn the_goalie_goes_where_a_lob_crosses_its_line() {
        use crate::ball_trajectory::{Ballistic, Crossing};
        use crate::frames::{Point3, Vec2};
        let behaviour = crate::params::tests::agent_params().behaviour;
        let own_goal = Point2::new(-9.0, 0.0);
        let path = Ballistic {
            t0: 0.0,
            origin: Point3::new(-5.0, 0.0, 1.0),
            velocity: Vec2::new(-4.0, 2.0),
            vertical_speed: 0.0,
        };
        let airborne = AirborneEstimate {
            tracking: true,
            position: Some(path.origin),
            trajectory: Some(path),
            goal_crossing: Some(Crossing { time: 1.0, point: Point3::new(-9.0, 2.0, 0.3), after_touchdown: false }),
            ..Default::default()
        };
        let ball = BallRecord { visible: true, position: Point2::new(-5.0, 0.0), ..Default::default() };
        let request = |airborne: &AirborneEstimate| {
            execute_role(
                Role::Goalie,
                0,
                GameState::FreePlay,
                Pose2::new(-8.6, 0.0, 0.0),
                &ball,
                &[],
                Point2::origin(),
                &behaviour,
                own_goal,
                airborne,
            )
        };
        let guard_x = own_goal.x + behaviour.goalie_line_offset;
        match request(&airborne) {
            BehaviourRequest::Intercept { target, .. } => {
                assert!((target.x - guard_x).abs() < 1e-9);
                assert!((target.y - 0.5 * (guard_x + 5.0).abs()).abs() < 1e-9, "{target:?}");
            }
            other => panic!("expected an interception, got {other:?}"),
        }
        // No predicted crossing: the usual guard.
        let calm = AirborneEstimate { goal_crossing: None, ..airborne };
        assert_eq!(request(&calm), BehaviourRequest::Guard);
    }

    #[test]
    fn a_forced_role_wins() {
        let (role, _) = select_role(&params(), 1, &players(), Point2::origin(), Some(Role::Striker));
        assert_eq!(role, Role::Striker);
    }
}
