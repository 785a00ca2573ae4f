//! The simulator's referee automaton: kick-off, goals, outs, fouls and
//! restarts, and the penalties that take a robot off the field.
//!
//! Stop → Prepare (take positions, ball placed) → Play; a goal, an out
//! ball or a foul goes back to Stop. Out over a side line is a throw-in;
//! over a goal line a goal kick or a corner, by who touched it last. A
//! push is a free kick for the other team, a penalty kick inside the
//! pusher's own penalty area, and the pusher leaves the field for a while.
//! A ball nobody touches for too long is dropped.

use crate::params::RefereeParams;
use crate::world::simulator::{AWAY_TEAM, HOME_TEAM, SimBall};
use touchline_agent::frames::{Field, Point2, Vec2};
use touchline_agent::league::LeagueProfile;
use touchline_agent::messages::{RefereePhase, RefereeSignal, SetPiece};
use touchline_agent::worldstate::{RobotId, TeamColour};

/// What the ball did this step that the referee must judge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BallEvent {
    Goal { scorer: TeamColour },
    Out { at: Point2<Field> },
}

/// A robot that pushed an opponent, and where.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Foul {
    pub team: TeamColour,
    pub robot: RobotId,
    pub at: Point2<Field>,
}

/// A robot off the field until `until`, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Penalty {
    pub team: TeamColour,
    pub robot: RobotId,
    pub until: f64,
}

/// Robots whose penalty began or ended this step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PenaltyChanges {
    pub started: Vec<(TeamColour, RobotId)>,
    pub ended: Vec<(TeamColour, RobotId)>,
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
    penalties: Vec<Penalty>,
    /// Pushes called against each team: (home, away).
    fouls: (u64, u64),
    /// A referee outside the simulator (a RefBox) whose calls replace this
    /// automaton's while set.
    external: Option<RefereeSignal>,
    /// The robots that referee has sent off, taken at the next step.
    external_off: Option<Vec<(TeamColour, RobotId)>>,
}

fn other(team: TeamColour) -> TeamColour {
    if team == HOME_TEAM { AWAY_TEAM } else { HOME_TEAM }
}

/// The x sign of the goal `team` defends: the home team's is at −x.
fn own_goal_side(team: TeamColour) -> f64 {
    if team == HOME_TEAM { -1.0 } else { 1.0 }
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
            penalties: Vec::new(),
            fouls: (0, 0),
            external: None,
            external_off: None,
        }
    }

    /// Hands the whistle to an outside referee (`Some`), or takes it back
    /// (`None`, which goes on from where this automaton left off).
    pub fn set_external(&mut self, signal: Option<RefereeSignal>) {
        self.external = signal.map(|s| RefereeSignal { penalized: false, ..s });
    }

    /// The robots the outside referee has sent off (cards, repair): they
    /// leave the field at the next step until it sends them back.
    pub fn set_external_penalties(&mut self, off: &[(TeamColour, RobotId)]) {
        self.external_off = Some(off.to_vec());
    }

    pub fn external(&self) -> Option<RefereeSignal> {
        self.external
    }

    /// The call every robot hears; whether it is penalised itself is added per robot.
    pub fn signal(&self) -> RefereeSignal {
        if let Some(s) = self.external {
            return s;
        }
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
            penalized: false,
        }
    }

    pub fn is_penalized(&self, team: TeamColour, robot: RobotId) -> bool {
        self.penalties.iter().any(|p| p.team == team && p.robot == robot)
    }

    pub fn penalties(&self) -> &[Penalty] {
        &self.penalties
    }

    /// Pushes called against (home, away) so far.
    pub fn fouls(&self) -> (u64, u64) {
        self.fouls
    }

    /// When the current set piece's play started, if play is on.
    pub fn play_since(&self) -> Option<f64> {
        match self.state {
            State::Play { since, .. } => Some(since),
            _ => None,
        }
    }

    /// Judges one step. `last_touch_time` is when any robot last touched the ball.
    pub fn update(
        &mut self,
        now: f64,
        event: Option<BallEvent>,
        fouls: &[Foul],
        last_touch_time: f64,
        profile: &LeagueProfile,
        ball: &mut SimBall,
    ) -> PenaltyChanges {
        let mut changes = PenaltyChanges::default();
        self.penalties.retain(|p| {
            let over = now >= p.until;
            if over {
                changes.ended.push((p.team, p.robot));
            }
            !over
        });
        if let Some(off) = self.external_off.take() {
            for &(team, robot) in &off {
                if !self.is_penalized(team, robot) {
                    // Off until the outside referee says otherwise.
                    self.penalties.push(Penalty { team, robot, until: f64::INFINITY });
                    changes.started.push((team, robot));
                }
            }
            self.penalties.retain(|p| {
                let keep = p.until.is_finite() || off.contains(&(p.team, p.robot));
                if !keep {
                    changes.ended.push((p.team, p.robot));
                }
                keep
            });
        }
        if let Some(s) = self.external {
            // The outside referee judges; out of play the ball stays where
            // it is, as a person would place it for a restart.
            if s.phase != RefereePhase::Play {
                ball.velocity = Vec2::zero();
                ball.last_touch_time = now;
            }
            return changes;
        }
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
                if let Some(foul) = fouls.iter().find(|f| !self.is_penalized(f.team, f.robot)) {
                    let next = self.judge_foul(*foul, profile);
                    if foul.team == HOME_TEAM {
                        self.fouls.0 += 1;
                    } else {
                        self.fouls.1 += 1;
                    }
                    self.penalties.push(Penalty {
                        team: foul.team,
                        robot: foul.robot,
                        until: now + self.params.penalty_time,
                    });
                    changes.started.push((foul.team, foul.robot));
                    ball.velocity = Vec2::zero();
                    self.state = State::Stop { until: now + self.params.stop_time, next };
                } else if let Some(event) = event {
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
        changes
    }

    fn inside(&self, profile: &LeagueProfile, at: Point2<Field>) -> Point2<Field> {
        let inset = self.params.replace_inset;
        let hl = profile.half_length() - inset;
        let hw = profile.half_width() - inset;
        Point2::new(at.x.clamp(-hl, hl), at.y.clamp(-hw, hw))
    }

    fn judge_foul(&self, foul: Foul, profile: &LeagueProfile) -> Restart {
        let side = own_goal_side(foul.team);
        let f = &profile.field;
        let in_own_penalty_area = foul.at.x * side > profile.half_length() - f.penalty_area_depth
            && foul.at.y.abs() < f.penalty_area_width / 2.0;
        let kicker = Some(other(foul.team));
        if in_own_penalty_area {
            let mark = Point2::new(side * (profile.half_length() - f.penalty_mark_distance), 0.0);
            Restart { set_piece: SetPiece::Penalty, kicker, ball_at: mark }
        } else {
            Restart { set_piece: SetPiece::FreeKick, kicker, ball_at: self.inside(profile, foul.at) }
        }
    }

    fn judge(&mut self, event: BallEvent, profile: &LeagueProfile, last_touch: Option<TeamColour>) -> Restart {
        match event {
            BallEvent::Goal { scorer } => {
                match scorer {
                    TeamColour::Cyan => self.score_cyan = self.score_cyan.saturating_add(1),
                    TeamColour::Magenta => self.score_magenta = self.score_magenta.saturating_add(1),
                }
                Restart { set_piece: SetPiece::KickOff, kicker: Some(other(scorer)), ball_at: Point2::origin() }
            }
            BallEvent::Out { at } => {
                let Some(touched) = last_touch else {
                    return Restart { set_piece: SetPiece::DropBall, kicker: None, ball_at: self.inside(profile, at) };
                };
                if at.x.abs() <= profile.half_length() {
                    return Restart {
                        set_piece: SetPiece::ThrowIn,
                        kicker: Some(other(touched)),
                        ball_at: self.inside(profile, at),
                    };
                }
                // Over a goal line: the team defending that goal.
                let defender = if at.x < 0.0 { HOME_TEAM } else { AWAY_TEAM };
                let (sx, sy) = (at.x.signum(), if at.y < 0.0 { -1.0 } else { 1.0 });
                if touched == defender {
                    let corner = Point2::new(sx * profile.half_length(), sy * profile.half_width());
                    Restart {
                        set_piece: SetPiece::CornerKick,
                        kicker: Some(other(defender)),
                        ball_at: self.inside(profile, corner),
                    }
                } else {
                    let [depth, off] = self.params.goal_kick_spot;
                    let spot = Point2::new(sx * (profile.half_length() - depth), sy * off);
                    Restart { set_piece: SetPiece::GoalKick, kicker: Some(defender), ball_at: spot }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::msl;

    fn params() -> RefereeParams {
        RefereeParams {
            prepare_time: 1.0,
            stop_time: 0.5,
            stuck_time: 5.0,
            replace_inset: 0.5,
            goal_kick_spot: [1.0, 1.5],
            foul_speed: 1.8,
            penalty_time: 20.0,
        }
    }

    fn run(referee: &mut Referee, from: f64, to: f64, ball: &mut SimBall) {
        let mut t = from;
        while t < to {
            t += 0.01;
            referee.update(t, None, &[], t, &msl(), ball);
        }
    }

    #[test]
    fn an_external_referee_replaces_the_automaton_and_freezes_the_ball_out_of_play() {
        let profile = msl();
        let mut r = Referee::new(params());
        let call = RefereeSignal {
            phase: RefereePhase::Stop,
            set_piece: SetPiece::CornerKick,
            kicker: Some(AWAY_TEAM),
            score_cyan: 2,
            ..Default::default()
        };
        r.set_external(Some(RefereeSignal { penalized: true, ..call }));
        // The team-wide call, without anyone's own penalty.
        assert_eq!(r.signal(), call);
        let mut ball = SimBall { position: Point2::new(1.0, 2.0), velocity: Vec2::new(3.0, 0.0), ..SimBall::default() };
        // Long past when the automaton would have moved on, and with a goal.
        let event = Some(BallEvent::Goal { scorer: HOME_TEAM });
        r.update(100.0, event, &[], 0.0, &profile, &mut ball);
        assert_eq!(r.signal(), call);
        assert_eq!((ball.position, ball.velocity), (Point2::new(1.0, 2.0), Vec2::zero()));
        // In play the ball is left to the physics.
        r.set_external(Some(RefereeSignal { phase: RefereePhase::Play, ..call }));
        ball.velocity = Vec2::new(3.0, 0.0);
        r.update(101.0, None, &[], 0.0, &profile, &mut ball);
        assert_eq!(ball.velocity, Vec2::new(3.0, 0.0));
        r.set_external(None);
        assert_eq!(r.signal().score_cyan, 0);
    }

    #[test]
    fn the_outside_referee_sends_robots_off_until_it_calls_them_back() {
        let profile = msl();
        let mut r = Referee::new(params());
        let mut ball = SimBall::default();
        r.set_external(Some(RefereeSignal { phase: RefereePhase::Play, ..Default::default() }));
        r.set_external_penalties(&[(HOME_TEAM, 3), (AWAY_TEAM, 2)]);
        let changes = r.update(1.0, None, &[], 1.0, &profile, &mut ball);
        assert_eq!(changes.started, [(HOME_TEAM, 3), (AWAY_TEAM, 2)]);
        // However long it lasts, and reported once.
        let changes = r.update(500.0, None, &[], 500.0, &profile, &mut ball);
        assert_eq!(changes, PenaltyChanges::default());
        assert!(r.is_penalized(HOME_TEAM, 3) && r.is_penalized(AWAY_TEAM, 2));
        r.set_external_penalties(&[(AWAY_TEAM, 2)]);
        let changes = r.update(501.0, None, &[], 501.0, &profile, &mut ball);
        assert_eq!((changes.started, changes.ended), (vec![], vec![(HOME_TEAM, 3)]));
        assert!(!r.is_penalized(HOME_TEAM, 3) && r.is_penalized(AWAY_TEAM, 2));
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
        r.update(1.1, Some(BallEvent::Goal { scorer: HOME_TEAM }), &[], 1.1, &msl(), &mut ball);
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
        r.update(1.1, Some(BallEvent::Out { at: Point2::new(3.0, 6.3) }), &[], 1.1, &msl(), &mut ball);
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
            r.update(t, None, &[], 1.0, &msl(), &mut ball);
        }
        assert_eq!(r.signal().set_piece, SetPiece::DropBall);
    }

    fn restart_after(event: Option<BallEvent>, fouls: &[Foul], last_touch: Option<TeamColour>) -> (Referee, SimBall) {
        let mut r = Referee::new(params());
        let mut ball = SimBall { last_touch, ..Default::default() };
        run(&mut r, 0.0, 1.05, &mut ball);
        r.update(1.1, event, fouls, 1.1, &msl(), &mut ball);
        run(&mut r, 1.1, 1.7, &mut ball);
        assert_eq!(r.signal().phase, RefereePhase::Prepare);
        (r, ball)
    }

    #[test]
    fn over_the_goal_line_a_goal_kick_or_a_corner() {
        // The attackers (home) kicked it over the away goal line, beside the goal.
        let (r, ball) = restart_after(Some(BallEvent::Out { at: Point2::new(9.2, -3.0) }), &[], Some(HOME_TEAM));
        assert_eq!((r.signal().set_piece, r.signal().kicker), (SetPiece::GoalKick, Some(AWAY_TEAM)));
        assert_eq!(ball.position, Point2::new(8.0, -1.5));
        // The defenders (away) put it out themselves: a corner for home.
        let (r, ball) = restart_after(Some(BallEvent::Out { at: Point2::new(9.2, 3.0) }), &[], Some(AWAY_TEAM));
        assert_eq!((r.signal().set_piece, r.signal().kicker), (SetPiece::CornerKick, Some(HOME_TEAM)));
        assert_eq!(ball.position, Point2::new(8.5, 5.5));
    }

    #[test]
    fn a_push_is_a_free_kick_or_a_penalty_and_the_pusher_sits_out() {
        let push = Foul { team: AWAY_TEAM, robot: 3, at: Point2::new(-2.0, 1.0) };
        let (mut r, mut ball) = restart_after(None, &[push], None);
        assert_eq!((r.signal().set_piece, r.signal().kicker), (SetPiece::FreeKick, Some(HOME_TEAM)));
        assert_eq!(ball.position, Point2::new(-2.0, 1.0));
        assert!(r.is_penalized(AWAY_TEAM, 3) && !r.is_penalized(HOME_TEAM, 3));
        // The penalty ends after its time.
        let changes = r.update(1.1 + 20.0, None, &[], 1.1, &msl(), &mut ball);
        assert_eq!(changes.ended, vec![(AWAY_TEAM, 3)]);
        assert!(!r.is_penalized(AWAY_TEAM, 3));
        // A home robot pushing inside its own penalty area gives away a penalty kick.
        let push = Foul { team: HOME_TEAM, robot: 2, at: Point2::new(-7.5, 1.0) };
        let (r, ball) = restart_after(None, &[push], None);
        assert_eq!((r.signal().set_piece, r.signal().kicker), (SetPiece::Penalty, Some(AWAY_TEAM)));
        assert_eq!(ball.position, Point2::new(-6.0, 0.0));
    }
}
