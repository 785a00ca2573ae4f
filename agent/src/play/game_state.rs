//! Stage 7, game state (thesis §4.2): the referee's calls interpreted for
//! this team, including the rule that the opponents' set piece becomes free
//! play once the ball has moved.

use crate::frames::{Field, Point2};
use crate::messages::{RefereePhase, RefereeSignal, SetPiece};
use crate::params::GameStateParams;
use crate::worldstate::TeamColour;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GameState {
    #[default]
    Stopped,
    /// Taking positions for a set piece; `ours` says who takes it.
    Prepare {
        set_piece: SetPiece,
        ours: Option<bool>,
    },
    /// The set piece is on and the ball has not moved yet.
    SetPiece {
        set_piece: SetPiece,
        ours: bool,
    },
    FreePlay,
}

pub struct GameStateTracker {
    params: GameStateParams,
    state: GameState,
    /// Where the ball was and when play started, for the moved-ball rule.
    play_started: Option<(f64, Point2<Field>)>,
}

impl GameStateTracker {
    pub fn new(params: GameStateParams) -> Self {
        Self { params, state: GameState::Stopped, play_started: None }
    }

    pub fn cycle(&mut self, time: f64, referee: &RefereeSignal, team: TeamColour, ball: Point2<Field>) -> GameState {
        let ours = referee.kicker.map(|k| k == team);
        self.state = match referee.phase {
            RefereePhase::Stop => {
                self.play_started = None;
                GameState::Stopped
            }
            RefereePhase::Prepare => {
                self.play_started = None;
                GameState::Prepare { set_piece: referee.set_piece, ours }
            }
            RefereePhase::Play => {
                let (since, at) = *self.play_started.get_or_insert((time, ball));
                match (self.state, ours) {
                    (GameState::FreePlay, _) | (_, None) => GameState::FreePlay,
                    (_, Some(ours)) => {
                        let moved = ball.distance(at) > self.params.ball_moved_distance;
                        let expired = time - since > self.params.set_piece_timeout;
                        if moved || expired {
                            GameState::FreePlay
                        } else {
                            GameState::SetPiece { set_piece: referee.set_piece, ours }
                        }
                    }
                }
            }
        };
        self.state
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tracker() -> GameStateTracker {
        GameStateTracker::new(GameStateParams { ball_moved_distance: 0.4, set_piece_timeout: 7.0 })
    }

    fn signal(phase: RefereePhase, kicker: Option<TeamColour>) -> RefereeSignal {
        RefereeSignal { phase, set_piece: SetPiece::KickOff, kicker, ..Default::default() }
    }

    #[test]
    fn their_set_piece_becomes_free_play_when_the_ball_moves() {
        let mut g = tracker();
        let them = signal(RefereePhase::Play, Some(TeamColour::Magenta));
        assert_eq!(
            g.cycle(0.0, &them, TeamColour::Cyan, Point2::origin()),
            GameState::SetPiece { set_piece: SetPiece::KickOff, ours: false }
        );
        assert_eq!(
            g.cycle(1.0, &them, TeamColour::Cyan, Point2::new(0.1, 0.0)),
            GameState::SetPiece { set_piece: SetPiece::KickOff, ours: false }
        );
        assert_eq!(g.cycle(1.1, &them, TeamColour::Cyan, Point2::new(0.6, 0.0)), GameState::FreePlay);
        assert_eq!(g.cycle(1.2, &them, TeamColour::Cyan, Point2::new(0.0, 0.0)), GameState::FreePlay);
    }

    #[test]
    fn set_piece_times_out() {
        let mut g = tracker();
        let us = signal(RefereePhase::Play, Some(TeamColour::Cyan));
        g.cycle(0.0, &us, TeamColour::Cyan, Point2::origin());
        assert_eq!(g.cycle(7.5, &us, TeamColour::Cyan, Point2::origin()), GameState::FreePlay);
    }

    #[test]
    fn prepare_says_whose_set_piece_it_is() {
        let mut g = tracker();
        let s =
            g.cycle(0.0, &signal(RefereePhase::Prepare, Some(TeamColour::Cyan)), TeamColour::Magenta, Point2::origin());
        assert_eq!(s, GameState::Prepare { set_piece: SetPiece::KickOff, ours: Some(false) });
    }
}
