//! Stage 9, role selection and execution (thesis §3.2.1.4, §5.1.1.2).
//!
//! Selection, in order: a penalised robot is Penalized; a role forced by
//! the basestation wins; the goalkeeper is fixed by number; without a
//! trusted pose a robot is StrikerDummy, or KickoffKick at our kick-off if
//! it is nearest the ball. At our set pieces the field player nearest the
//! ball is the Replacer (Penalty at a penalty kick) and the others are
//! Receivers (§6.1.1). In free play the nearest is the Striker, with
//! hysteresis, or the receiver a set-piece pass was just sent to; the
//! others are Midfielders on the strategic slots.
//!
//! Execution turns the role into a behaviour request. The goalkeeper
//! answers a lob at its goal by standing where the airborne stage predicts
//! it to cross (§4.3.3); at the opponents' set pieces a robot follows the
//! opponent the coach gave it (§4.5.4).

use crate::ball::airborne_ball::AirborneEstimate;
use crate::frames::{Field, Point2, Pose2, Vec2};
use crate::messages::SetPiece;
use crate::params::{BehaviourParams, RoleParams};
use crate::play::behaviours::BehaviourRequest;
use crate::play::game_state::GameState;
use crate::worldstate::{BallRecord, RobotId, Role};

/// A field player as role selection sees it.
#[derive(Clone, Copy, Debug)]
pub struct Candidate {
    pub id: RobotId,
    pub position: Point2<Field>,
    /// Its own distance to the ball, m: usable without localization.
    pub ball_distance: f64,
    /// It said it was the Striker or Replacer: it keeps the benefit of the hysteresis.
    pub was_striker: bool,
}

/// What role selection needs beyond the players.
#[derive(Clone, Copy, Debug)]
pub struct RoleSituation {
    pub game: GameState,
    pub ball: Point2<Field>,
    pub forced: Option<Role>,
    pub penalized: bool,
    /// The pose is good enough to play by.
    pub localized: bool,
    /// The receiver of a set-piece pass still on its way.
    pub pass_receiver: Option<RobotId>,
}

fn our_restart(game: GameState) -> Option<SetPiece> {
    match game {
        GameState::Prepare { set_piece, ours: Some(true) } | GameState::SetPiece { set_piece, ours: true }
            if set_piece != SetPiece::DropBall =>
        {
            Some(set_piece)
        }
        _ => None,
    }
}

/// Chooses this robot's role and its slot among its kind. `players` includes this robot.
pub fn select_role(
    params: &RoleParams,
    me: RobotId,
    players: &[Candidate],
    situation: &RoleSituation,
) -> (Role, usize) {
    if situation.penalized {
        return (Role::Penalized, 0);
    }
    if let Some(role) = situation.forced {
        return (role, 0);
    }
    if me == params.goalie_id {
        return (Role::Goalie, 0);
    }
    let field: Vec<&Candidate> = players.iter().filter(|c| c.id != params.goalie_id).collect();
    let ball = situation.ball;
    if !situation.localized {
        // Only distances to the ball can be trusted: the nearest one goes.
        let nearest = field.iter().min_by(|a, b| a.ball_distance.total_cmp(&b.ball_distance).then(a.id.cmp(&b.id)));
        let kickoff = our_restart(situation.game) == Some(SetPiece::KickOff);
        return if kickoff && nearest.map(|c| c.id) == Some(me) {
            (Role::KickoffKick, 0)
        } else {
            (Role::StrikerDummy, 0)
        };
    }
    let cost = |c: &Candidate| {
        let bonus = if c.was_striker { params.striker_hysteresis } else { 0.0 };
        c.position.distance(ball) - bonus
    };
    let nearest = field.iter().min_by(|a, b| cost(a).total_cmp(&cost(b)).then(a.id.cmp(&b.id))).map(|c| c.id);
    // Slots by number among the others, so every robot agrees without talking.
    let slot_among_others =
        |leader: Option<RobotId>| field.iter().filter(|c| Some(c.id) != leader && c.id < me).count();
    if let Some(set_piece) = our_restart(situation.game) {
        if nearest == Some(me) {
            let role = if set_piece == SetPiece::Penalty { Role::Penalty } else { Role::Replacer };
            return (role, 0);
        }
        let role = if set_piece == SetPiece::Penalty { Role::Midfielder } else { Role::Receiver };
        return (role, slot_among_others(nearest));
    }
    let striker = match situation.pass_receiver {
        Some(r) if matches!(situation.game, GameState::FreePlay) && field.iter().any(|c| c.id == r) => Some(r),
        _ => nearest,
    };
    if striker == Some(me) {
        return (Role::Striker, 0);
    }
    (Role::Midfielder, slot_among_others(striker))
}

/// The set-piece plan that execution follows.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SetPiecePlan {
    /// As a receiver: my waiting spot.
    pub receiver_spot: Option<Point2<Field>>,
    /// As the replacer: the receiver chosen, and where it stands.
    pub pass_to: Option<(RobotId, Point2<Field>)>,
    /// At the opponents' set piece: where the coach wants me.
    pub cover_at: Option<Point2<Field>>,
    /// I am the receiver of a pass on its way.
    pub receiving: bool,
}

/// Everything a role needs to decide this cycle.
pub struct RoleInput<'a> {
    pub role: Role,
    pub slot: usize,
    pub game: GameState,
    pub pose: Pose2,
    pub ball: &'a BallRecord,
    pub slots: &'a [Point2<Field>],
    pub kickoff_spot: Point2<Field>,
    pub params: &'a BehaviourParams,
    pub own_goal: Point2<Field>,
    pub airborne: &'a AirborneEstimate,
    pub plan: SetPiecePlan,
}

/// What the role wants this cycle.
pub fn execute_role(input: &RoleInput<'_>) -> BehaviourRequest {
    let RoleInput { role, slot, game, pose, ball, slots, kickoff_spot, params, own_goal, airborne, plan } = *input;
    let face_ball = (ball.position - pose.position).angle();
    let in_play = matches!(game, GameState::FreePlay | GameState::SetPiece { .. });
    if role == Role::Penalized {
        return BehaviourRequest::Stop;
    }
    if role == Role::Goalie
        && in_play
        && let Some(request) = airborne_intercept(airborne, pose, params, own_goal)
    {
        return request;
    }
    if matches!(role, Role::StrikerDummy | Role::KickoffKick) {
        return match game {
            GameState::Stopped => BehaviourRequest::Stop,
            GameState::Prepare { .. } => BehaviourRequest::MoveToPoint { target: pose.position, heading: pose.heading },
            _ if role == Role::KickoffKick && ball.engaged => BehaviourRequest::KickForward,
            _ => BehaviourRequest::DummyDribble,
        };
    }
    match game {
        GameState::Stopped => BehaviourRequest::Stop,
        GameState::Prepare { set_piece, ours } => match role {
            Role::Goalie => BehaviourRequest::Guard,
            Role::Replacer | Role::Penalty => {
                // Wait just behind the ball, facing where it will go; at a
                // kick-off everyone stays in the own half, so it waits facing
                // forward and turns with the ball once play starts.
                let heading = match plan.pass_to {
                    Some((_, at)) if set_piece != SetPiece::KickOff => (at - ball.position).angle(),
                    _ => 0.0,
                };
                let spot = ball.position - Vec2::from_angle(heading) * (params.approach_distance + 0.3);
                BehaviourRequest::MoveToPoint { target: spot, heading }
            }
            Role::Receiver => match plan.receiver_spot {
                // At rest on the spot when play starts: a mov2d move with a zero final velocity.
                Some(target) => BehaviourRequest::ArriveAt { target, heading: face_ball, final_velocity: Vec2::zero() },
                None => BehaviourRequest::MoveToPoint { target: slot_at(slots, slot), heading: face_ball },
            },
            Role::Striker if set_piece == SetPiece::DropBall => {
                let spot = ball.position + Vec2::new(-(params.approach_distance + 0.3), 0.0);
                BehaviourRequest::MoveToPoint { target: spot, heading: 0.0 }
            }
            Role::Striker if ours == Some(false) => match plan.cover_at {
                Some(target) => BehaviourRequest::Cover { target, heading: face_ball },
                None => BehaviourRequest::MoveToPoint { target: kickoff_spot, heading: face_ball },
            },
            Role::Striker => BehaviourRequest::MoveToPoint { target: kickoff_spot, heading: face_ball },
            _ => match plan.cover_at {
                Some(target) if ours == Some(false) => BehaviourRequest::Cover { target, heading: face_ball },
                _ => BehaviourRequest::MoveToPoint { target: slot_at(slots, slot), heading: face_ball },
            },
        },
        GameState::SetPiece { ours: false, .. } => match role {
            Role::Goalie => BehaviourRequest::Guard,
            _ => match plan.cover_at {
                Some(target) => BehaviourRequest::Cover { target, heading: face_ball },
                None => BehaviourRequest::MoveToPoint {
                    target: slot_at(slots, slot.min(slots.len().saturating_sub(1))),
                    heading: face_ball,
                },
            },
        },
        GameState::SetPiece { ours: true, .. } | GameState::FreePlay => match role {
            Role::Goalie => {
                // At our restart the replacer takes the ball, even beside the goal.
                let near_goal = ball.visible && ball.position.distance(own_goal) < params.goalie_clear_distance + 1.0;
                if near_goal && game == GameState::FreePlay {
                    BehaviourRequest::ClearBall
                } else {
                    BehaviourRequest::Guard
                }
            }
            Role::Replacer => match plan.pass_to {
                Some((_, at)) if ball.engaged => BehaviourRequest::Pass { target: at },
                Some(_) => BehaviourRequest::GetBall,
                // No free line yet: hold where it waited, facing the ball; a
                // walk round to another side could brush the ball into play.
                None => BehaviourRequest::MoveToPoint { target: pose.position, heading: face_ball },
            },
            Role::Receiver => match plan.receiver_spot {
                Some(target) => BehaviourRequest::MoveToPoint { target, heading: face_ball },
                None => BehaviourRequest::MoveToPoint { target: slot_at(slots, slot), heading: face_ball },
            },
            Role::Striker | Role::Penalty if ball.engaged => BehaviourRequest::AttackWithBall,
            Role::Striker if plan.receiving => BehaviourRequest::Receive,
            Role::Striker | Role::Penalty => BehaviourRequest::GetBall,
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
        RoleParams { goalie_id: 1, striker_hysteresis: 0.5, min_localization_quality: 0.2, pass_window: 3.0 }
    }

    fn players() -> Vec<Candidate> {
        let c = |id, x: f64, y: f64| Candidate {
            id,
            position: Point2::new(x, y),
            ball_distance: (x * x + y * y).sqrt(),
            was_striker: false,
        };
        vec![c(1, -8.0, 0.0), c(2, 1.0, 0.0), c(3, -2.0, 0.0), c(4, -4.0, 2.0)]
    }

    fn free_play(ball: Point2<Field>) -> RoleSituation {
        RoleSituation {
            game: GameState::FreePlay,
            ball,
            forced: None,
            penalized: false,
            localized: true,
            pass_receiver: None,
        }
    }

    #[test]
    fn nearest_field_player_strikes_others_take_slots() {
        let s = free_play(Point2::origin());
        assert_eq!(select_role(&params(), 1, &players(), &s).0, Role::Goalie);
        assert_eq!(select_role(&params(), 2, &players(), &s).0, Role::Striker);
        assert_eq!(select_role(&params(), 3, &players(), &s), (Role::Midfielder, 0));
        assert_eq!(select_role(&params(), 4, &players(), &s), (Role::Midfielder, 1));
    }

    #[test]
    fn the_striker_keeps_its_role_within_the_hysteresis() {
        // Robot 3 is 1.4 m away, robot 2 is 1.6 m away but is the striker.
        let mut ps = players();
        ps[1].was_striker = true;
        let (role, _) = select_role(&params(), 2, &ps, &free_play(Point2::new(-0.6, 0.0)));
        assert_eq!(role, Role::Striker);
    }

    #[test]
    fn at_our_set_piece_the_nearest_replaces_and_the_others_receive() {
        let s = RoleSituation {
            game: GameState::SetPiece { set_piece: SetPiece::ThrowIn, ours: true },
            ..free_play(Point2::origin())
        };
        assert_eq!(select_role(&params(), 2, &players(), &s).0, Role::Replacer);
        assert_eq!(select_role(&params(), 3, &players(), &s), (Role::Receiver, 0));
        assert_eq!(select_role(&params(), 4, &players(), &s), (Role::Receiver, 1));
        let penalty =
            RoleSituation { game: GameState::Prepare { set_piece: SetPiece::Penalty, ours: Some(true) }, ..s };
        assert_eq!(select_role(&params(), 2, &players(), &penalty).0, Role::Penalty);
        // Theirs: nobody replaces.
        let theirs = RoleSituation { game: GameState::SetPiece { set_piece: SetPiece::ThrowIn, ours: false }, ..s };
        assert_eq!(select_role(&params(), 2, &players(), &theirs).0, Role::Striker);
    }

    #[test]
    fn the_receiver_of_a_pass_becomes_the_striker() {
        let s = RoleSituation { pass_receiver: Some(4), ..free_play(Point2::origin()) };
        assert_eq!(select_role(&params(), 4, &players(), &s).0, Role::Striker);
        assert_eq!(select_role(&params(), 2, &players(), &s).0, Role::Midfielder);
    }

    #[test]
    fn penalised_and_unlocalized_robots() {
        let s = RoleSituation { penalized: true, ..free_play(Point2::origin()) };
        assert_eq!(select_role(&params(), 1, &players(), &s).0, Role::Penalized);
        let lost = RoleSituation { localized: false, ..free_play(Point2::origin()) };
        assert_eq!(select_role(&params(), 3, &players(), &lost).0, Role::StrikerDummy);
        let kickoff = RoleSituation { game: GameState::SetPiece { set_piece: SetPiece::KickOff, ours: true }, ..lost };
        assert_eq!(select_role(&params(), 2, &players(), &kickoff).0, Role::KickoffKick);
        assert_eq!(select_role(&params(), 3, &players(), &kickoff).0, Role::StrikerDummy);
    }

    #[test]
    fn a_forced_role_wins() {
        let s = RoleSituation { forced: Some(Role::Striker), ..free_play(Point2::origin()) };
        assert_eq!(select_role(&params(), 1, &players(), &s).0, Role::Striker);
    }

    fn input<'a>(
        role: Role,
        game: GameState,
        ball: &'a BallRecord,
        params: &'a BehaviourParams,
        airborne: &'a AirborneEstimate,
        plan: SetPiecePlan,
    ) -> RoleInput<'a> {
        RoleInput {
            role,
            slot: 0,
            game,
            pose: Pose2::new(-8.6, 0.0, 0.0),
            ball,
            slots: &[],
            kickoff_spot: Point2::origin(),
            params,
            own_goal: Point2::new(-9.0, 0.0),
            airborne,
            plan,
        }
    }

    #[test]
    fn replacer_passes_once_it_holds_the_ball_and_covers_follow_the_coach() {
        let behaviour = crate::params::tests::agent_params().behaviour;
        let airborne = AirborneEstimate::default();
        let held = BallRecord { visible: true, engaged: true, ..Default::default() };
        let at = Point2::new(3.0, 2.0);
        let plan = SetPiecePlan { pass_to: Some((3, at)), ..Default::default() };
        let game = GameState::SetPiece { set_piece: SetPiece::GoalKick, ours: true };
        let r = execute_role(&input(Role::Replacer, game, &held, &behaviour, &airborne, plan));
        assert_eq!(r, BehaviourRequest::Pass { target: at });
        // Without a choice it waits.
        let r = execute_role(&input(Role::Replacer, game, &held, &behaviour, &airborne, SetPiecePlan::default()));
        assert!(matches!(r, BehaviourRequest::MoveToPoint { .. }));
        let cover = SetPiecePlan { cover_at: Some(at), ..Default::default() };
        let theirs = GameState::SetPiece { set_piece: SetPiece::GoalKick, ours: false };
        let r = execute_role(&input(Role::Midfielder, theirs, &held, &behaviour, &airborne, cover));
        assert!(matches!(r, BehaviourRequest::Cover { target, .. } if target == at));
        let r = execute_role(&input(Role::Penalized, theirs, &held, &behaviour, &airborne, cover));
        assert_eq!(r, BehaviourRequest::Stop);
    }

    #[test]
    fn the_replacer_waits_facing_its_receiver_but_in_the_own_half_at_a_kick_off() {
        let behaviour = crate::params::tests::agent_params().behaviour;
        let airborne = AirborneEstimate::default();
        let ball = BallRecord { visible: true, ..Default::default() };
        let behind_origin = Point2::new(-2.0, 0.0);
        let plan = SetPiecePlan { pass_to: Some((3, behind_origin)), ..Default::default() };
        let waiting = |set_piece| {
            let game = GameState::Prepare { set_piece, ours: Some(true) };
            match execute_role(&input(Role::Replacer, game, &ball, &behaviour, &airborne, plan)) {
                BehaviourRequest::MoveToPoint { target, heading } => (target, heading),
                other => panic!("{other:?}"),
            }
        };
        // A free kick: on the far side of the ball, facing the receiver behind it.
        let (spot, heading) = waiting(SetPiece::FreeKick);
        assert!(spot.x > 0.0 && (heading.abs() - std::f64::consts::PI).abs() < 1e-9, "{spot:?} {heading}");
        // A kick-off: on the own side, facing forward.
        let (spot, heading) = waiting(SetPiece::KickOff);
        assert!(spot.x < 0.0 && heading == 0.0, "{spot:?} {heading}");
    }

    #[test]
    fn the_goalie_goes_where_a_lob_crosses_its_line() {
        use crate::ball::ball_trajectory::{Ballistic, Crossing};
        use crate::frames::Point3;
        let behaviour = crate::params::tests::agent_params().behaviour;
        let own_goal: Point2<Field> = Point2::new(-9.0, 0.0);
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
            execute_role(&input(
                Role::Goalie,
                GameState::FreePlay,
                &ball,
                &behaviour,
                airborne,
                SetPiecePlan::default(),
            ))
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
}
