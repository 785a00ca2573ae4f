//! Stage 8, strategy (thesis §3.2.1.4): the team's strategic positions.
//! In free play each formation slot sits at a base position pulled towards
//! the ball; before a set piece the slots are the kick-off spots, and at the
//! opponents' set pieces every slot keeps its distance from the ball.

use crate::frames::{Field, Point2};
use crate::league::LeagueProfile;
use crate::messages::SetPiece;
use crate::params::StrategyParams;
use crate::play::formation::Formation;
use crate::play::game_state::GameState;

/// Strategic positions of the field-player slots, own field frame.
pub fn strategic_positions(
    params: &StrategyParams,
    formation: &Formation,
    profile: &LeagueProfile,
    game: GameState,
    ball: Point2<Field>,
) -> Vec<Point2<Field>> {
    let hl = profile.half_length() - params.field_margin;
    let hw = profile.half_width() - params.field_margin;
    let clamp = |p: Point2<Field>| Point2::new(p.x.clamp(-hl, hl), p.y.clamp(-hw, hw));
    let slots = formation.slots.len();
    let mut out: Vec<Point2<Field>> = match game {
        GameState::Prepare { .. } | GameState::Stopped => {
            (0..slots).map(|k| formation.kickoff_position(k + 1)).collect()
        }
        _ => formation
            .slots
            .iter()
            .map(|s| clamp(Point2::new(s.base[0] + s.ball_follow[0] * ball.x, s.base[1] + s.ball_follow[1] * ball.y)))
            .collect(),
    };
    let keep_out =
        matches!(game, GameState::SetPiece { ours: false, .. } | GameState::Prepare { ours: Some(false), .. });
    if keep_out {
        for p in &mut out {
            let away = *p - ball;
            if away.norm() < params.keep_out {
                let dir = if away.norm() > 1e-6 { away.normalized() } else { (profile.own_goal() - ball).normalized() };
                *p = clamp(ball + dir * params.keep_out);
            }
        }
    }
    out
}

/// Where receiver `k` waits at our set piece: the formation's spot for this
/// restart, inside the field.
pub fn receiver_spot(
    params: &StrategyParams,
    formation: &Formation,
    profile: &LeagueProfile,
    set_piece: SetPiece,
    ball: Point2<Field>,
    k: usize,
) -> Point2<Field> {
    let hl = profile.half_length() - params.field_margin;
    let hw = profile.half_width() - params.field_margin;
    let spot = match set_piece {
        SetPiece::KickOff => formation.kickoff_receiver(k),
        SetPiece::Penalty => formation.penalty_waiting(k),
        _ => formation.set_piece_receiver(k, ball),
    };
    Point2::new(spot.x.clamp(-hl, hl), spot.y.clamp(-hw, hw))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::league::tests::msl;
    use crate::params::tests::agent_params;

    #[test]
    fn formation_follows_the_ball() {
        let all = agent_params();
        let (params, f) = (&all.strategy, &all.formation);
        let a = strategic_positions(params, f, &msl(), GameState::FreePlay, Point2::new(-4.0, 0.0));
        let b = strategic_positions(params, f, &msl(), GameState::FreePlay, Point2::new(4.0, 0.0));
        assert!(b[0].x > a[0].x);
    }

    #[test]
    fn slots_keep_out_at_their_set_piece() {
        let all = agent_params();
        let params = &all.strategy;
        let ball = Point2::new(-1.5, 2.5);
        let ps = strategic_positions(
            params,
            &all.formation,
            &msl(),
            GameState::SetPiece { set_piece: SetPiece::ThrowIn, ours: false },
            ball,
        );
        for p in ps {
            assert!(p.distance(ball) >= params.keep_out - 1e-9);
        }
    }

    #[test]
    fn receivers_wait_inside_the_field_at_a_corner() {
        let all = agent_params();
        let corner = Point2::new(8.5, 5.5);
        for k in 0..3 {
            let p = receiver_spot(&all.strategy, &all.formation, &msl(), SetPiece::CornerKick, corner, k);
            assert!(p.x.abs() <= 9.0 - 0.6 + 1e-9 && p.y.abs() <= 6.0 - 0.6 + 1e-9, "{p:?}");
            assert!(p.distance(corner) > 1.0);
        }
    }
}
