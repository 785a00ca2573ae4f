//! The simulator's referee automaton: kick-off, goals, outs and restarts.
//!
//! Stop → Prepare (take positions, ball placed) → Play; a goal or an out
//! ball goes back to Stop. A ball nobody touches for too long is dropped.

use super::params::RefereeParams;
use super::world::{AWAY_TEAM, HOME_TEAM, SimBall};
use crate::frames::{Field, Point2, Vec2};
use crate::league::LeagueProfile;
use crate::messages::{RefereePhase, RefereeSignal, SetPiece};
use crate::worldstate::TeamColour;

/// What the ball did this step that the referee must judge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BallEvent {
    Goal { scorer: TeamColour },
    Out { at: Point2<Field> },
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Restart {
    set_piece: SetPiece,
    kicker: Option<TeamColour>,
    ball_at: Point2<Field>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum State {
    Stop { until: f64, next: Restart },
    Prepare { until: f64, restart: Restart },
    Play { restart: Restart, since: f64 },
}

pub struct Referee {
    params: RefereeParams,
    state: State,
    score_cyan: u8,
    score_magenta: u8,
}

impl Referee {
    /// A referee about to call the opening kick-off for the home team.
    pub fn new(params: RefereeParams) -> Self {
        let restart = Restart { set_piece: SetPiece::KickOff, kicker: Some(HOME_TEAM), ball_at: Point2::origin() };
        Referee {
            state: State::Prepare { until: params.prepare_time, restart },
            params,
            score_cyan: 0,
            score_magenta: 0,
        }
    }

    pub fn signal(&self) -> RefereeSignal {
        let (phase, restart) = match self.state {
            State::Stop { next, .. } => (RefereePhase::Stop, next),
            State::Prepare { restart, .. } => (RefereePhase::Prepare, restart),
            State::Play { restart, .. } => (RefereePhase::Play, restart),
        };
        RefereeSignal {
            phase,
            set_piece: restart.set_piece,
            kicker: restart.kicker,
            score_cyan: self.score_cyan,
            score_magenta: self.score_magenta,
        }
    }

    /// Judges one step. `last_touch_time` is when any robot last touched the ball.
    pub fn update(
        &mut self,
        now: f64,
        event: Option<BallEvent>,
        last_touch_time: f64,
        profile: &LeagueProfile,
        ball: &mut SimBall,
    ) {
        match self.state {
            State::Stop { until, next } => {
                if now >= until {
                    self.state = State::Prepare { until: now + self.params.prepare_time, restart: next };
                }
            }
            State::Prepare { until, restart } => {
                // The ball waits on its spot until play starts.
                ball.position = restart.ball_at;
                ball.velocity = Vec2::zero();
                ball.last_touch_time = now;
                if now >= until {
                    self.state = State::Play { restart, since: now };
                }
            }
            State::Play { since, .. } => {
                if let Some(event) = event {
                    let next = self.judge(event, profile, ball.last_touch);
                    ball.velocity = Vec2::zero();
                    self.state = State::Stop { until: now + self.params.stop_time, next };
                } else if now - last_touch_time.max(since) > self.params.stuck_time {
                    let at = ball.position;
                    let next = Restart { set_piece: SetPiece::DropBall, kicker: None, ball_at: at };
                    self.state = State::Stop { until: now + self.params.stop_time, next };
                }
            }
        }
    }

    fn judge(&mut self, event: BallEvent, profile: &LeagueProfile, last_touch: Option<TeamColour>) -> Restart {
        match event {
            BallEvent::Goal { scorer } => {
                match scorer {
                    TeamColour::Cyan => self.score_cyan = self.score_cyan.saturating_add(1),
                    TeamColour::Magenta => self.score_magenta = self.score_magenta.saturating_add(1),
                }
                let conceded = if scorer == HOME_TEAM { AWAY_TEAM } else { HOME_TEAM };
                Restart { set_piece: SetPiece::KickOff, kicker: Some(conceded), ball_at: Point2::origin() }
            }
            BallEvent::Out { at } => {
                let kicker = match last_touch {
                    Some(TeamColour::Cyan) => Some(TeamColour::Magenta),
                    Some(TeamColour::Magenta) => Some(TeamColour::Cyan),
                    None => None,
                };
                let inset = self.params.replace_inset;
                let hl = profile.half_length() - inset;
                let hw = profile.half_width() - inset;
                let ball_at = Point2::new(at.x.clamp(-hl, hl), at.y.clamp(-hw, hw));
                Restart {
                    set_piece: if kicker.is_some() { SetPiece::ThrowIn } else { SetPiece::DropBall },
                    kicker,
                    ball_at,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::league::tests::msl;

    fn params() -> RefereeParams {
        RefereeParams { prepare_time: 1.0, stop_time: 0.5, stuck_time: 5.0, replace_inset: 0.5 }
    }

    fn run(referee: &mut Referee, from: f64, to: f64, ball: &mut SimBall) {
        let mut t = from;
        while t < to {
            t += 0.01;
            referee.update(t, None, t, &msl(), ball);
        }
    }

    #[test]
    fn kick_off_then_play() {
        let mut r = Referee::new(params());
        let mut ball = SimBall::default();
        assert_eq!(r.signal().phase, RefereePhase::Prepare);
        assert_eq!(r.signal().kicker, Some(HOME_TEAM));
        run(&mut r, 0.0, 1.05, &mut ball);
        assert_eq!(r.signal().phase, RefereePhase::Play);
    }

    #[test]
    fn goal_scores_and_gives_kick_off_to_the_other_team() {
        let mut r = Referee::new(params());
        let mut ball = SimBall::default();
        run(&mut r, 0.0, 1.05, &mut ball);
        r.update(1.1, Some(BallEvent::Goal { scorer: HOME_TEAM }), 1.1, &msl(), &mut ball);
        let s = r.signal();
        assert_eq!((s.phase, s.score_cyan, s.score_magenta), (RefereePhase::Stop, 1, 0));
        assert_eq!((s.set_piece, s.kicker), (SetPiece::KickOff, Some(AWAY_TEAM)));
        run(&mut r, 1.1, 1.7, &mut ball);
        assert_eq!(r.signal().phase, RefereePhase::Prepare);
        assert_eq!(ball.position, Point2::origin());
    }

    #[test]
    fn out_ball_goes_to_the_other_team_inside_the_field() {
        let mut r = Referee::new(params());
        let mut ball = SimBall { last_touch: Some(AWAY_TEAM), ..Default::default() };
        run(&mut r, 0.0, 1.05, &mut ball);
        r.update(1.1, Some(BallEvent::Out { at: Point2::new(3.0, 6.3) }), 1.1, &msl(), &mut ball);
        run(&mut r, 1.1, 1.7, &mut ball);
        let s = r.signal();
        assert_eq!((s.set_piece, s.kicker), (SetPiece::ThrowIn, Some(HOME_TEAM)));
        assert_eq!(ball.position, Point2::new(3.0, 5.5));
    }

    #[test]
    fn untouched_ball_is_dropped() {
        let mut r = Referee::new(params());
        let mut ball = SimBall::default();
        run(&mut r, 0.0, 1.05, &mut ball);
        let mut t = 1.05;
        while t < 7.0 {
            t += 0.01;
            r.update(t, None, 1.0, &msl(), &mut ball);
        }
        assert_eq!(r.signal().set_piece, SetPiece::DropBall);
    }
}
