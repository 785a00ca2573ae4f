//! The basestation as the referee (issue "basestation": a button for every
//! referee signal of both leagues, so that any game situation can be
//! simulated). A call is a RefBox command in the MSL and a GameController
//! action in the SPL ([`crate::referee::spl`]). The operator's MSL calls are
//! RefBox commands folded by the same
//! [`RefBoxRelay`] a real RefBox's go through, and relayed to each robot
//! with its own penalty, repeated so that a robot that missed one, or
//! joined late, hears the current call.

use crate::referee::spl::SplCall;
use std::time::{Duration, Instant};
use touchline_agent::league::League;
use touchline_agent::messages::RefereeSignal;
use touchline_agent::worldstate::{RobotId, TeamColour};
use touchline_net::referee::refbox::{Command, RefBoxCommand};
use touchline_net::referee::refbox_link::RefBoxParams;
use touchline_net::referee::referee_signal::{RefBoxRelay, RelayError};

/// The relay is repeated this often, as a RefBox relay is.
pub const RELAY_PERIOD: Duration = Duration::from_millis(100);

/// One MSL referee button: a RefBox command, for a team and a robot where it needs them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RefBoxCall {
    pub command: Command,
    pub team: Option<TeamColour>,
    pub robot: Option<RobotId>,
}

impl RefBoxCall {
    pub fn both(command: Command) -> Self {
        Self { command, team: None, robot: None }
    }
    pub fn team(command: Command, team: TeamColour) -> Self {
        Self { command, team: Some(team), robot: None }
    }
    pub fn robot(command: Command, team: TeamColour, robot: RobotId) -> Self {
        Self { command, team: Some(team), robot: Some(robot) }
    }
}

/// One referee button of either league.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RefereeCall {
    /// MSL: a RefBox command.
    RefBox(RefBoxCall),
    /// SPL: a GameController action.
    GameController(SplCall),
}

impl RefereeCall {
    pub fn both(command: Command) -> Self {
        Self::RefBox(RefBoxCall::both(command))
    }
    pub fn team(command: Command, team: TeamColour) -> Self {
        Self::RefBox(RefBoxCall::team(command, team))
    }
    pub fn robot(command: Command, team: TeamColour, robot: RobotId) -> Self {
        Self::RefBox(RefBoxCall::robot(command, team, robot))
    }
    pub fn spl(call: SplCall) -> Self {
        Self::GameController(call)
    }
    /// The league whose referee makes this call.
    pub fn league(&self) -> League {
        match self {
            Self::RefBox(_) => League::Msl,
            Self::GameController(_) => League::Spl,
        }
    }
}

pub struct ManualReferee {
    params: RefBoxParams,
    relay: RefBoxRelay,
    last_relay: Option<Instant>,
    /// Every call taken, in order, by its RefBox name.
    pub calls: Vec<String>,
}

impl ManualReferee {
    pub fn new(params: RefBoxParams) -> Self {
        Self { relay: RefBoxRelay::new(params.teams.clone()), params, last_relay: None, calls: Vec::new() }
    }

    /// Takes one call; it goes out at once.
    pub fn call(&mut self, call: RefBoxCall) -> Result<RefereeSignal, RelayError> {
        let teams = &self.params.teams;
        let mut command = match call.team {
            Some(TeamColour::Cyan) => RefBoxCommand::team(call.command, &teams.cyan),
            Some(TeamColour::Magenta) => RefBoxCommand::team(call.command, &teams.magenta),
            None => RefBoxCommand::both(call.command),
        };
        if let Some(robot) = call.robot {
            command = command.with_robot(robot);
        }
        let signal = self.relay.apply(&command)?;
        self.calls.push(call.command.name().to_string());
        self.last_relay = None;
        Ok(signal)
    }

    /// The team-wide call.
    pub fn signal(&self) -> RefereeSignal {
        self.relay.signal()
    }

    pub fn signal_for(&self, team: TeamColour, robot: RobotId) -> RefereeSignal {
        self.relay.signal_for(team, robot)
    }

    /// Robots sent off now, by team.
    pub fn sent_off(&self) -> &[(TeamColour, RobotId)] {
        self.relay.sent_off()
    }

    /// Whether the relay is due: after a call, then every relay period.
    pub fn due(&mut self, now: Instant) -> bool {
        if self.last_relay.is_some_and(|t| now.duration_since(t) < RELAY_PERIOD) {
            return false;
        }
        self.last_relay = Some(now);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::messages::{RefereePhase, SetPiece};

    #[test]
    fn calls_fold_into_the_signal_each_robot_hears() {
        let mut r = ManualReferee::new(RefBoxParams::builtin());
        assert_eq!(r.signal().phase, RefereePhase::Stop);
        r.call(RefBoxCall::team(Command::CORNER, TeamColour::Magenta)).unwrap();
        let s = r.signal();
        assert_eq!(
            (s.phase, s.set_piece, s.kicker),
            (RefereePhase::Prepare, SetPiece::CornerKick, Some(TeamColour::Magenta))
        );
        r.call(RefBoxCall::robot(Command::YELLOW_CARD, TeamColour::Cyan, 3)).unwrap();
        assert!(r.signal_for(TeamColour::Cyan, 3).penalized);
        assert!(!r.signal_for(TeamColour::Cyan, 2).penalized);
        assert_eq!(r.sent_off(), [(TeamColour::Cyan, 3)]);
        r.call(RefBoxCall::team(Command::GOAL, TeamColour::Cyan)).unwrap();
        r.call(RefBoxCall::both(Command::START)).unwrap();
        assert_eq!((r.signal().phase, r.signal().score_cyan), (RefereePhase::Play, 1));
        // A card needs its robot.
        assert!(r.call(RefBoxCall::team(Command::RED_CARD, TeamColour::Cyan)).is_err());
        assert_eq!(r.calls, ["CORNER", "YELLOW_CARD", "GOAL", "START"]);
    }

    #[test]
    fn a_call_goes_out_at_once_then_every_period() {
        let mut r = ManualReferee::new(RefBoxParams::builtin());
        let t0 = Instant::now();
        assert!(r.due(t0));
        assert!(!r.due(t0 + Duration::from_millis(50)));
        assert!(r.due(t0 + Duration::from_millis(100)));
        r.call(RefBoxCall::both(Command::STOP)).unwrap();
        assert!(r.due(t0 + Duration::from_millis(110)));
    }
}
