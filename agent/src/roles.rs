//! Stage 9, role selection and execution (thesis §3.2.1.4, §5.1.1): the
//! goalkeeper is fixed by number; among the field players the one nearest
//! the ball becomes the Striker (with hysteresis), the others Midfielders
//! on the strategic slots. Each role then picks a behaviour.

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
) -> BehaviourRequest {
    let face_ball = (ball.position - pose.position).angle();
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
    fn a_forced_role_wins() {
        let (role, _) = select_role(&params(), 1, &players(), Point2::origin(), Some(Role::Striker));
        assert_eq!(role, Role::Striker);
    }
}
