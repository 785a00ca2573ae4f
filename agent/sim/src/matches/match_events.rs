//! The match's events as the referee's assistant would count them, from the
//! simulator's truth: set-piece passes and whether they reached a team mate
//! (§6.1.1), shots and whether they came in at a useful height (Table 6.1:
//! under the crossbar), collisions, and goals conceded from lobs (§4.3.3).

use crate::world::simulator::{AWAY_TEAM, HOME_TEAM, KickEvent, Simulator};
use serde::Serialize;
use touchline_agent::messages::{RefereePhase, SetPiece};

/// A pass not reached by anyone in this long has failed, s.
const PASS_TIMEOUT: f64 = 6.0;
/// Touches by the kicker this soon after its kick are the kick itself, s.
const RETOUCH_GRACE: f64 = 0.1;

#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MatchFigures {
    /// Our first kicks at our own restarts (kick-off, throw-in, goal, free and corner kicks).
    pub setpiece_passes: u64,
    /// Of those, the ones a team mate touched next.
    pub setpiece_passes_completed: u64,
    /// An opponent touched it next.
    pub setpiece_passes_intercepted: u64,
    /// The kicker itself touched it next (it bounced back off someone or never left).
    pub setpiece_passes_retouched: u64,
    /// Play stopped, or nobody reached it in time.
    pub setpiece_passes_lost: u64,
    /// Our kicks aimed at the goal mouth that reached the goal line.
    pub shots: u64,
    /// Of those, the ones under the crossbar.
    pub shots_on_height: u64,
    /// Our shots that someone touched, or play stopped, before the goal line.
    pub shots_blocked: u64,
    /// New contacts between one of our robots and any other robot.
    pub collisions: u64,
    /// Pushes the referee called on us, each a free kick or penalty kick and a robot off for a while.
    pub fouls_committed: u64,
    /// Pushes called on the opponents.
    pub fouls_suffered: u64,
    pub goals_scored: u64,
    pub goals_conceded: u64,
    /// Goals conceded whose last kick was an opponent's lob.
    pub goals_conceded_from_lobs: u64,
}

#[derive(Clone, Copy, Debug)]
struct PendingPass {
    kicker: usize,
    time: f64,
}

#[derive(Default)]
pub struct MatchEvents {
    figures: MatchFigures,
    kicks_seen: u64,
    last_phase: RefereePhase,
    /// Our restart is on and its first kick is still to come.
    restart_open: bool,
    /// When the current restart's play began, s.
    restart_time: f64,
    pass: Option<PendingPass>,
    shot: Option<KickEvent>,
    last_away_kick_was_lob: bool,
    score: (u8, u8),
}

impl MatchEvents {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn figures(&self) -> MatchFigures {
        self.figures.clone()
    }

    /// A set-piece pass not judged yet.
    pub fn pass_pending(&self) -> bool {
        self.pass.is_some()
    }

    /// Looks at the world after one physics step.
    pub fn observe(&mut self, sim: &Simulator) {
        let signal = sim.referee_signal();
        let ball = sim.ball();
        let profile = &sim.profile;
        let now = sim.time();
        // A shot is judged where it meets the goal line, before the referee's call matters.
        if let Some(shot) = self.shot {
            let touched_since = ball.last_touch_time > shot.time + 1e-9;
            if ball.position.x >= profile.half_length() {
                let under_bar = ball.vertical.height + 2.0 * profile.ball.radius <= profile.field.goal_height;
                self.figures.shots += 1;
                self.figures.shots_on_height += u64::from(under_bar);
                self.shot = None;
            } else if touched_since || signal.phase != RefereePhase::Play {
                self.figures.shots_blocked += 1;
                self.shot = None;
            }
        }
        if let Some(pass) = self.pass {
            // The kicker's own grabber is still on the ball just after the kick.
            let next_touch = ball.last_touch_robot.filter(|_| ball.last_touch_time > pass.time + RETOUCH_GRACE);
            match next_touch {
                Some(i) if i == pass.kicker => {
                    self.figures.setpiece_passes_retouched += 1;
                    self.pass = None;
                }
                Some(i) if sim.robots()[i].team == HOME_TEAM => {
                    self.figures.setpiece_passes_completed += 1;
                    self.pass = None;
                }
                Some(_) => {
                    self.figures.setpiece_passes_intercepted += 1;
                    self.pass = None;
                }
                None if signal.phase != RefereePhase::Play || now - pass.time > PASS_TIMEOUT => {
                    self.figures.setpiece_passes_lost += 1;
                    self.pass = None;
                }
                None => {}
            }
        }
        let restart_begins = signal.phase == RefereePhase::Play && self.last_phase != RefereePhase::Play;
        if restart_begins {
            self.restart_time = now;
            self.restart_open =
                signal.kicker == Some(HOME_TEAM) && !matches!(signal.set_piece, SetPiece::Penalty | SetPiece::DropBall);
        }
        if signal.phase != RefereePhase::Play {
            self.restart_open = false;
        }
        // The touch that caused the restart is history; only a touch since closes it.
        let touched_since_restart = ball.last_touch_time > self.restart_time;
        if self.restart_open && touched_since_restart && ball.last_touch.is_some_and(|t| t == AWAY_TEAM) {
            self.restart_open = false;
        }
        self.last_phase = signal.phase;

        let (count, last) = sim.kicks();
        if count != self.kicks_seen {
            self.kicks_seen = count;
            if let Some(kick) = last {
                self.classify(sim, kick);
            }
        }

        let score = (signal.score_cyan, signal.score_magenta);
        if score != self.score {
            let scored = score.0.saturating_sub(self.score.0) as u64;
            let conceded = score.1.saturating_sub(self.score.1) as u64;
            self.figures.goals_scored += scored;
            self.figures.goals_conceded += conceded;
            if conceded > 0 && self.last_away_kick_was_lob {
                self.figures.goals_conceded_from_lobs += conceded;
            }
            self.score = score;
        }
        self.figures.collisions = sim.home_collisions();
        (self.figures.fouls_committed, self.figures.fouls_suffered) = sim.referee().fouls();
    }

    fn classify(&mut self, sim: &Simulator, kick: KickEvent) {
        if kick.team == AWAY_TEAM {
            self.last_away_kick_was_lob = kick.vertical_speed > 0.0;
            return;
        }
        let profile = &sim.profile;
        let hl = profile.half_length();
        let at_goal = kick.velocity.x > 0.0 && {
            let y_at_line = kick.position.y + kick.velocity.y * (hl - kick.position.x) / kick.velocity.x;
            y_at_line.abs() <= profile.field.goal_width / 2.0 + profile.ball.radius
        };
        // A restart's first kick is a pass unless it goes at the goal.
        if self.restart_open && !at_goal {
            self.restart_open = false;
            let kicker = sim.robot_index(HOME_TEAM, kick.robot).unwrap_or(usize::MAX);
            self.figures.setpiece_passes += 1;
            self.pass = Some(PendingPass { kicker, time: kick.time });
            return;
        }
        self.restart_open = false;
        if at_goal {
            self.shot = Some(kick);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::simulator::tests::simulator;
    use touchline_agent::frames::{Twist2, Vec2};
    use touchline_agent::messages::{ActuatorCommand, RefereeSignal};

    /// One physics step, watched.
    fn step(sim: &mut Simulator, events: &mut MatchEvents) {
        sim.step();
        events.observe(sim);
    }

    #[test]
    fn a_restart_won_from_an_opponent_touch_counts_its_first_kick_as_a_pass() {
        let mut sim = simulator(3);
        sim.set_opponents_enabled(false);
        let mut events = MatchEvents::new();
        let stop = RefereeSignal {
            phase: RefereePhase::Stop,
            set_piece: SetPiece::GoalKick,
            kicker: Some(HOME_TEAM),
            ..Default::default()
        };
        sim.set_external_referee(Some(stop));
        step(&mut sim, &mut events);
        // Robot 2 stands wide of the goal: a kick along its heading is no shot.
        let i = sim.robot_index(HOME_TEAM, 2).unwrap();
        let pose = sim.robots()[i].pose;
        let contact = sim.profile.robot.radius + sim.profile.ball.radius;
        sim.place_ball(pose.position + Vec2::from_angle(pose.heading) * (contact + 0.3));
        // The opponents touched the ball last: that is why the restart is ours.
        sim.launch_ball(Vec2::zero(), 0.0, AWAY_TEAM);
        step(&mut sim, &mut events);
        sim.set_external_referee(Some(RefereeSignal { phase: RefereePhase::Play, ..stop }));
        // It drives up to the ball over a few steps, the opponents' touch still the last.
        let forward = Twist2 { vx: 0.5, vy: 0.0, omega: 0.0 };
        let grab = ActuatorCommand { robot: 2, dribbler: true, velocity: forward, ..Default::default() };
        for _ in 0..200 {
            if sim.ball().held_by.is_some() {
                break;
            }
            sim.command(HOME_TEAM, 2, grab);
            step(&mut sim, &mut events);
        }
        assert_eq!(sim.ball().held_by, Some(i), "the robot should hold the ball");
        sim.command(HOME_TEAM, 2, ActuatorCommand { kick_speed: 3.0, ..grab });
        step(&mut sim, &mut events);
        assert_eq!(sim.kicks().0, 1);
        let figures = events.figures();
        assert_eq!(figures.setpiece_passes, 1, "{figures:?}");
        assert_eq!(figures.shots, 0);
    }
}
