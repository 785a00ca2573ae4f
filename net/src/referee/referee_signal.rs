//! The referee's calls as the agent's game state takes them (thesis §4.2,
//! stage 7, [`RefereeSignal`]; the basestation relays the referee box,
//! §3.2.1.5, and GCWatcher reads the GameController, §5.1): folded from the
//! MSL RefBox's commands
//! ([`RefBoxRelay`], on the basestation, which relays the result to its
//! robots) or read off the SPL GameController's control packet
//! ([`gc_signal`], on each robot, for every GameController version).
//!
//! Every restart maps to its own [`SetPiece`]: the MSL's FREEKICK,
//! GOALKICK, CORNER and PENALTY, and the SPL's set plays (a KICK_IN is a
//! throw-in, a PUSHING_FREE_KICK a free kick). Cards and repairs name one
//! robot: [`RefBoxRelay::penalized`] says whether that robot must stay off.

use serde::{Deserialize, Serialize};
use touchline_agent::messages::{RefereePhase, RefereeSignal, SetPiece};
use touchline_agent::worldstate::TeamColour;

use crate::referee::gamecontroller::{ControlPacket, Penalty, SetPlay, State};
use crate::referee::refbox::{Command, RefBoxCommand, TeamTarget};

/// How the RefBox names each team in `targetTeam`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefBoxTeams {
    pub cyan: String,
    pub magenta: String,
}

/// Why a command could not be taken.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RelayError {
    #[error("{command:?} for team {target:?}, which is neither cyan ({cyan:?}) nor magenta ({magenta:?})")]
    UnknownTeam { command: Command, target: String, cyan: String, magenta: String },
    #[error("{0:?} needs a target team")]
    NoTeam(Command),
    #[error("{0:?} needs a robotID")]
    NoRobot(Command),
}

fn other(c: TeamColour) -> TeamColour {
    match c {
        TeamColour::Cyan => TeamColour::Magenta,
        TeamColour::Magenta => TeamColour::Cyan,
    }
}

fn score_of(s: &mut RefereeSignal, team: TeamColour) -> &mut u8 {
    match team {
        TeamColour::Cyan => &mut s.score_cyan,
        TeamColour::Magenta => &mut s.score_magenta,
    }
}

/// The RefBox's commands so far, as one signal.
#[derive(Clone, Debug)]
pub struct RefBoxRelay {
    teams: RefBoxTeams,
    signal: RefereeSignal,
    /// Robots sent off by a card or for repair, and not yet back.
    off: Vec<(TeamColour, u8)>,
}

impl RefBoxRelay {
    /// Starts stopped, 0–0.
    pub fn new(teams: RefBoxTeams) -> Self {
        Self { teams, signal: RefereeSignal::default(), off: Vec::new() }
    }

    pub fn signal(&self) -> RefereeSignal {
        self.signal
    }

    /// Whether robot `robot` of `team` is off the field (yellow or red
    /// card, or out for repair).
    pub fn penalized(&self, team: TeamColour, robot: u8) -> bool {
        self.off.contains(&(team, robot))
    }

    /// The signal robot `robot` of `team` should hear.
    /// Every robot sent off now, by team.
    pub fn sent_off(&self) -> &[(TeamColour, u8)] {
        &self.off
    }

    pub fn signal_for(&self, team: TeamColour, robot: u8) -> RefereeSignal {
        RefereeSignal { penalized: self.penalized(team, robot), ..self.signal }
    }

    /// Who is sent off (`on`) or back (`!on`) by a command naming one robot.
    fn send_off(&mut self, c: &RefBoxCommand, on: bool) -> Result<(), RelayError> {
        let team = self.team(c)?;
        let robot = c.robot_id.ok_or(RelayError::NoRobot(c.command))?;
        self.off.retain(|&r| r != (team, robot));
        if on {
            self.off.push((team, robot));
        }
        Ok(())
    }

    fn team(&self, c: &RefBoxCommand) -> Result<TeamColour, RelayError> {
        match &c.target {
            TeamTarget::Both => Err(RelayError::NoTeam(c.command)),
            TeamTarget::Team(t) if *t == self.teams.cyan => Ok(TeamColour::Cyan),
            TeamTarget::Team(t) if *t == self.teams.magenta => Ok(TeamColour::Magenta),
            TeamTarget::Team(t) => Err(RelayError::UnknownTeam {
                command: c.command,
                target: t.clone(),
                cyan: self.teams.cyan.clone(),
                magenta: self.teams.magenta.clone(),
            }),
        }
    }

    /// Takes one command and returns the team-wide signal after it.
    /// Commands about one robot change only [`Self::penalized`]: a yellow or
    /// red card or REPAIR sends it off, REPAIR_END and SUBSTITUTION bring it
    /// back (a red card is for good). Housekeeping (WELCOME, IS_ALIVE, test
    /// mode) leaves everything as it was; a refused command changes nothing.
    pub fn apply(&mut self, c: &RefBoxCommand) -> Result<RefereeSignal, RelayError> {
        use Command as C;
        let mut s = self.signal;
        let prepare = |s: &mut RefereeSignal, set_piece, kicker| {
            s.phase = RefereePhase::Prepare;
            s.set_piece = set_piece;
            s.kicker = kicker;
        };
        match c.command {
            C::STOP
            | C::HALF_TIME
            | C::END_PART
            | C::END_GAME
            | C::GAMEOVER
            | C::PARK
            | C::FIRST_HALF
            | C::SECOND_HALF
            | C::FIRST_HALF_OVERTIME
            | C::SECOND_HALF_OVERTIME => s.phase = RefereePhase::Stop,
            C::RESET => {
                s = RefereeSignal::default();
                self.off.clear();
            }
            C::START => s.phase = RefereePhase::Play,
            C::KICKOFF => prepare(&mut s, SetPiece::KickOff, Some(self.team(c)?)),
            C::THROWIN => prepare(&mut s, SetPiece::ThrowIn, Some(self.team(c)?)),
            C::FREEKICK => prepare(&mut s, SetPiece::FreeKick, Some(self.team(c)?)),
            C::GOALKICK => prepare(&mut s, SetPiece::GoalKick, Some(self.team(c)?)),
            C::CORNER => prepare(&mut s, SetPiece::CornerKick, Some(self.team(c)?)),
            C::PENALTY => prepare(&mut s, SetPiece::Penalty, Some(self.team(c)?)),
            C::DROP_BALL => prepare(&mut s, SetPiece::DropBall, None),
            C::GOAL => {
                let n = score_of(&mut s, self.team(c)?);
                *n = n.saturating_add(1);
            }
            // A goal taken back.
            C::SUBGOAL => {
                let n = score_of(&mut s, self.team(c)?);
                *n = n.saturating_sub(1);
            }
            C::YELLOW_CARD | C::RED_CARD | C::DOUBLE_YELLOW | C::REPAIR => self.send_off(c, true)?,
            C::REPAIR_END | C::SUBSTITUTION => self.send_off(c, false)?,
            C::WELCOME | C::TESTMODE_ON | C::TESTMODE_OFF | C::IS_ALIVE => {}
        }
        self.signal = s;
        Ok(s)
    }
}

/// The signal a GameController control packet of any version (SPL v18,
/// HSL v19 and v20) gives a robot of team `our_team`, which plays as
/// `our_colour`. READY is the time to take positions, PLAYING is play (a
/// kick-off or set play with its kicking team still named is the agent's
/// set piece), and every other state is a stop. The HSL's `stopped` flag is
/// a stop too, whatever the state: robots halt at once (a brief stop, or a
/// set play's ball being placed) and take the set play when it clears.
///
/// Set plays map by what the robots must do: the SPL's kick-in and the
/// HSL's throw-in are a throw-in, the SPL's pushing free kick and the HSL's
/// direct and indirect free kicks are a free kick (the agent's set piece
/// does not tell direct from indirect; the kicker passes in both).
pub fn gc_signal(p: &ControlPacket, our_team: u8, our_colour: TeamColour) -> RefereeSignal {
    let colour = |number: u8| if number == our_team { our_colour } else { other(our_colour) };
    let phase = match p.state {
        _ if p.is_stopped() => RefereePhase::Stop,
        State::READY => RefereePhase::Prepare,
        State::PLAYING => RefereePhase::Play,
        State::INITIAL | State::STANDBY | State::SET | State::FINISHED => RefereePhase::Stop,
    };
    let set_piece = match p.set_play {
        SetPlay::NONE => SetPiece::KickOff,
        SetPlay::GOAL_KICK => SetPiece::GoalKick,
        SetPlay::PUSHING_FREE_KICK | SetPlay::DIRECT_FREE_KICK | SetPlay::INDIRECT_FREE_KICK => SetPiece::FreeKick,
        SetPlay::CORNER_KICK => SetPiece::CornerKick,
        SetPlay::KICK_IN | SetPlay::THROW_IN => SetPiece::ThrowIn,
        SetPlay::PENALTY_KICK => SetPiece::Penalty,
    };
    let mut s = RefereeSignal { phase, set_piece, kicker: p.kicking_team.map(colour), ..Default::default() };
    for t in &p.teams {
        *score_of(&mut s, colour(t.team_number)) = t.score;
    }
    s
}

/// One robot as a control packet lists it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RobotStanding {
    /// The penalty it serves (a substitute, a robot sent off, or one not in
    /// the packet is off too); `None` when it plays.
    pub penalty: Option<Penalty>,
    /// Seconds until the penalty lifts, as the GameController shows them.
    pub secs_till_unpenalised: u8,
    /// Cautions (v19, v20) and warnings (v19) so far.
    pub cautions: u8,
    pub warnings: u8,
    /// Off for the rest of the game.
    pub sent_off: bool,
}

/// Robot `player` (from 1) of team `team` in `p`.
pub fn gc_robot(p: &ControlPacket, team: u8, player: u8) -> RobotStanding {
    let slot = usize::from(player).checked_sub(1);
    match p.team(team).and_then(|t| slot.and_then(|i| t.players.get(i))) {
        Some(r) => RobotStanding {
            penalty: (r.penalty != Penalty::NONE).then_some(r.penalty),
            secs_till_unpenalised: r.secs_till_unpenalised,
            cautions: r.cautions.unwrap_or(0),
            warnings: r.warnings.unwrap_or(0),
            sent_off: r.penalty.is_sent_off(),
        },
        None => RobotStanding { penalty: Some(Penalty::SUBSTITUTE), ..Default::default() },
    }
}

/// The penalty robot `player` (from 1) of team `team` serves, if any; a
/// robot not in the packet, or a substitute, is off the field too.
pub fn spl_penalty(p: &ControlPacket, team: u8, player: u8) -> Option<Penalty> {
    gc_robot(p, team, player).penalty
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::referee::gamecontroller_link::GameControllerParams;
    use crate::referee::gamecontroller_sim::{GameControllerSimulator, GameSimParams, SimCommand};

    fn relay() -> RefBoxRelay {
        RefBoxRelay::new(RefBoxTeams { cyan: "224.16.32.201".into(), magenta: "224.16.32.202".into() })
    }

    #[test]
    fn a_refbox_sequence_folds_into_signals() {
        let mut r = relay();
        let cyan = |c| RefBoxCommand::team(c, "224.16.32.201");
        let magenta = |c| RefBoxCommand::team(c, "224.16.32.202");
        let s = r.apply(&cyan(Command::KICKOFF)).unwrap();
        assert_eq!(
            (s.phase, s.set_piece, s.kicker),
            (RefereePhase::Prepare, SetPiece::KickOff, Some(TeamColour::Cyan))
        );
        let s = r.apply(&RefBoxCommand::both(Command::START)).unwrap();
        // START keeps whose set piece it is, for the moved-ball rule.
        assert_eq!((s.phase, s.kicker), (RefereePhase::Play, Some(TeamColour::Cyan)));
        r.apply(&RefBoxCommand::both(Command::STOP)).unwrap();
        let s = r.apply(&magenta(Command::GOAL)).unwrap();
        assert_eq!((s.phase, s.score_cyan, s.score_magenta), (RefereePhase::Stop, 0, 1));
        for (c, piece) in [
            (Command::THROWIN, SetPiece::ThrowIn),
            (Command::FREEKICK, SetPiece::FreeKick),
            (Command::GOALKICK, SetPiece::GoalKick),
            (Command::CORNER, SetPiece::CornerKick),
            (Command::PENALTY, SetPiece::Penalty),
        ] {
            let s = r.apply(&magenta(c)).unwrap();
            assert_eq!((s.phase, s.set_piece, s.kicker), (RefereePhase::Prepare, piece, Some(TeamColour::Magenta)));
        }
        let s = r.apply(&RefBoxCommand::both(Command::DROP_BALL)).unwrap();
        assert_eq!((s.phase, s.set_piece, s.kicker), (RefereePhase::Prepare, SetPiece::DropBall, None));
        let before = r.signal();
        assert_eq!(r.apply(&magenta(Command::YELLOW_CARD).with_robot(2)).unwrap(), before);
        // The card is for that robot only.
        assert!(r.penalized(TeamColour::Magenta, 2));
        assert!(!r.penalized(TeamColour::Magenta, 1) && !r.penalized(TeamColour::Cyan, 2));
        assert!(r.signal_for(TeamColour::Magenta, 2).penalized);
        assert!(!r.signal_for(TeamColour::Magenta, 3).penalized);
        r.apply(&cyan(Command::REPAIR).with_robot(4)).unwrap();
        assert!(r.penalized(TeamColour::Cyan, 4));
        r.apply(&cyan(Command::REPAIR_END).with_robot(4)).unwrap();
        assert!(!r.penalized(TeamColour::Cyan, 4));
        // A card without a robot is refused.
        assert_eq!(r.apply(&cyan(Command::RED_CARD)), Err(RelayError::NoRobot(Command::RED_CARD)));
        assert_eq!(r.apply(&RefBoxCommand::both(Command::IS_ALIVE)).unwrap(), before);
        let s = r.apply(&magenta(Command::SUBGOAL)).unwrap();
        assert_eq!(s.score_magenta, 0);
        r.apply(&cyan(Command::GOAL)).unwrap();
        assert_eq!(r.apply(&RefBoxCommand::both(Command::RESET)).unwrap(), RefereeSignal::default());
        assert!(!r.penalized(TeamColour::Magenta, 2));
    }

    #[test]
    fn unknown_or_missing_teams_are_refused_and_change_nothing() {
        let mut r = relay();
        r.apply(&RefBoxCommand::team(Command::THROWIN, "224.16.32.201")).unwrap();
        let before = r.signal();
        let e = r.apply(&RefBoxCommand::team(Command::FREEKICK, "10.0.0.9")).unwrap_err();
        assert!(e.to_string().contains("10.0.0.9"), "{e}");
        assert_eq!(r.apply(&RefBoxCommand::both(Command::GOAL)), Err(RelayError::NoTeam(Command::GOAL)));
        assert_eq!(r.signal(), before);
    }

    fn sim() -> GameControllerSimulator {
        let game = GameControllerParams::builtin().game;
        GameControllerSimulator::new(&GameSimParams { auto: false, script: Vec::new(), ..game }).unwrap()
    }

    #[test]
    fn spl_states_map_to_phases_with_our_colour() {
        let mut sim = sim();
        let (us, them) = (sim.params().teams[1].number, sim.params().teams[0].number);
        sim.advance(0.0);
        let s = gc_signal(&sim.packet(), us, TeamColour::Magenta);
        // Team 0 kicks off the first half: the other colour.
        assert_eq!((s.phase, s.kicker), (RefereePhase::Stop, Some(TeamColour::Cyan)));
        sim.command(&SimCommand::SetState(State::READY)).unwrap();
        assert_eq!(gc_signal(&sim.packet(), us, TeamColour::Magenta).phase, RefereePhase::Prepare);
        sim.command(&SimCommand::SetState(State::PLAYING)).unwrap();
        sim.advance(20.0);
        let s = gc_signal(&sim.packet(), us, TeamColour::Magenta);
        assert_eq!((s.phase, s.kicker), (RefereePhase::Play, None));
        for (play, piece) in [
            (SetPlay::KICK_IN, SetPiece::ThrowIn),
            (SetPlay::GOAL_KICK, SetPiece::GoalKick),
            (SetPlay::CORNER_KICK, SetPiece::CornerKick),
            (SetPlay::PUSHING_FREE_KICK, SetPiece::FreeKick),
            (SetPlay::PENALTY_KICK, SetPiece::Penalty),
        ] {
            let mut p = sim.packet();
            p.set_play = play;
            p.kicking_team = Some(us);
            let s = gc_signal(&p, us, TeamColour::Magenta);
            assert_eq!((s.set_piece, s.kicker), (piece, Some(TeamColour::Magenta)), "{play:?}");
        }
        sim.command(&SimCommand::SetPlay { team: 1, set_play: SetPlay::KICK_IN }).unwrap();
        let s = gc_signal(&sim.packet(), us, TeamColour::Magenta);
        assert_eq!((s.set_piece, s.kicker), (SetPiece::ThrowIn, Some(TeamColour::Magenta)));
        sim.command(&SimCommand::Goal { team: 1 }).unwrap();
        let s = gc_signal(&sim.packet(), us, TeamColour::Magenta);
        assert_eq!((s.score_magenta, s.score_cyan, s.kicker), (1, 0, Some(TeamColour::Cyan)));
        assert_eq!(gc_signal(&sim.packet(), them, TeamColour::Cyan).score_magenta, 1);
    }

    #[test]
    fn spl_penalties_by_robot() {
        let mut sim = sim();
        let team = sim.params().teams[0].number;
        sim.command(&SimCommand::Penalise { team: 0, player: 2, penalty: Penalty::LEAVING_THE_FIELD }).unwrap();
        let p = sim.packet();
        assert_eq!(spl_penalty(&p, team, 2), Some(Penalty::LEAVING_THE_FIELD));
        assert_eq!(spl_penalty(&p, team, 1), None);
        // Slots past the team size, player 0, and unknown teams are off.
        assert_eq!(spl_penalty(&p, team, 8), Some(Penalty::SUBSTITUTE));
        assert_eq!(spl_penalty(&p, team, 0), Some(Penalty::SUBSTITUTE));
        assert_eq!(spl_penalty(&p, 99, 1), Some(Penalty::SUBSTITUTE));
    }
}
