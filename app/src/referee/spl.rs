//! The basestation as the SPL GameController (issue "Team control": a
//! button for every referee signal of both leagues, so that any game
//! situation can be simulated; thesis §3.1.2 and §5.1: the GameController
//! talks to each robot's GCWatcher directly). The operator's calls drive the
//! referee simulator's state machine ([`GameControllerSimulator`]) with its
//! automatic steps and script off, and its control packet goes to every
//! robot's own GameController port, unicast only, repeated at the
//! GameController's rate (DESIGN.md "SPL GameController", "Ports on one
//! machine"; the period is `simulator.period` of
//! `assets/referee/gamecontroller.toml`).
//!
//! Like a real GameController it also reads the robots' return packets on
//! its return port (`simulator.bind`, 3939) and serves monitors (requests
//! on 3636 of the same host): each takes its port only when it is free, so
//! a `referee serve` on the same host keeps them.

use std::net::{IpAddr, SocketAddr, UdpSocket};
use std::time::{Duration, Instant};
use touchline_agent::messages::RefereeSignal;
use touchline_agent::worldstate::{RobotId, TeamColour};
use touchline_net::referee::gamecontroller::{ControlPacket, Penalty, SetPlay, State, encode_control};
use touchline_net::referee::gamecontroller_link::GameControllerParams;
use touchline_net::referee::gamecontroller_sim::{GameControllerSimulator, GameSimParams, SimCommand, SimError};
use touchline_net::referee::league_monitor::LeagueMonitorParams;
use touchline_net::referee::monitor_service::MonitorService;
use touchline_net::referee::referee_signal::{gc_signal, spl_penalty};

/// Return datagrams read per poll at most.
const RETURNS_PER_POLL: usize = 64;

/// One GameController button.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SplCall {
    /// A game state: INITIAL, READY, SET, PLAYING, FINISHED or STANDBY.
    State(State),
    /// A set play for a team (NONE ends the one under way).
    SetPlay {
        team: TeamColour,
        set_play: SetPlay,
    },
    /// The team that kicks off next.
    KickingTeam(TeamColour),
    Goal(TeamColour),
    /// The first or the second half, from its start.
    Half {
        first: bool,
    },
    Penalise {
        team: TeamColour,
        robot: RobotId,
        penalty: Penalty,
    },
    Unpenalise {
        team: TeamColour,
        robot: RobotId,
    },
    /// HSL: stop play, or let it go on.
    Stop(bool),
    /// HSL: a caution (the second sends the robot off).
    Caution {
        team: TeamColour,
        robot: RobotId,
    },
    /// HSL v19: a warning.
    Warn {
        team: TeamColour,
        robot: RobotId,
    },
    /// HSL: off for the rest of the game.
    SendOff {
        team: TeamColour,
        robot: RobotId,
    },
    /// The penalty shoot-out, after the second half.
    ShootOut,
}

impl SplCall {
    /// How the call is listed, after the GameController's own names.
    pub fn name(&self) -> String {
        match self {
            SplCall::State(s) => format!("{s:?}"),
            SplCall::SetPlay { team, set_play } => format!("{set_play:?} {}", colour_name(*team)),
            SplCall::KickingTeam(team) => format!("KICKING_TEAM {}", colour_name(*team)),
            SplCall::Goal(team) => format!("GOAL {}", colour_name(*team)),
            SplCall::Half { first: true } => "FIRST_HALF".into(),
            SplCall::Half { first: false } => "SECOND_HALF".into(),
            SplCall::Penalise { team, robot, penalty } => format!("{penalty:?} {} {robot}", colour_name(*team)),
            SplCall::Unpenalise { team, robot } => format!("UNPENALISE {} {robot}", colour_name(*team)),
            SplCall::Stop(true) => "STOP".into(),
            SplCall::Stop(false) => "RESUME".into(),
            SplCall::Caution { team, robot } => format!("CAUTION {} {robot}", colour_name(*team)),
            SplCall::Warn { team, robot } => format!("WARN {} {robot}", colour_name(*team)),
            SplCall::SendOff { team, robot } => format!("SEND_OFF {} {robot}", colour_name(*team)),
            SplCall::ShootOut => "PENALTY_SHOOT_OUT".into(),
        }
    }
}

/// Why the GameController could not start or send.
#[derive(Debug, thiserror::Error)]
pub enum SplRefereeError {
    #[error("GameController: {0}")]
    Game(#[from] SimError),
    #[error("GameController socket on {addr}: {source}")]
    Socket { addr: SocketAddr, source: std::io::Error },
    #[error("simulator.period {0} s is not a period")]
    Period(f64),
    #[error("{0} is not one robot's unicast address: the GameController never broadcasts")]
    NotUnicast(SocketAddr),
    #[error("GameController packet: {0}")]
    Packet(#[from] touchline_net::referee::gamecontroller::GameControllerError),
}

fn colour_name(team: TeamColour) -> &'static str {
    match team {
        TeamColour::Cyan => "cyan",
        TeamColour::Magenta => "magenta",
    }
}

/// Index of a team colour in the game's teams: cyan first.
fn index(team: TeamColour) -> usize {
    match team {
        TeamColour::Cyan => 0,
        TeamColour::Magenta => 1,
    }
}

pub use touchline_net::referee::gamecontroller_link::is_unicast;

/// The GameController the station runs for a humanoid league: the SPL's
/// (version 18) or the HSL's (its newest version, 20).
pub fn gamecontroller_params(league: touchline_agent::league::League) -> GameControllerParams {
    match league {
        touchline_agent::league::League::Hsl => crate::referee::serve::hsl_gamecontroller(false),
        _ => GameControllerParams::builtin(),
    }
}

pub struct SplReferee {
    params: GameControllerParams,
    sim: GameControllerSimulator,
    socket: UdpSocket,
    started: Instant,
    last_sent: Option<Instant>,
    period: Duration,
    /// Packets sent, one per robot per period.
    pub sent: u64,
    pub send_errors: u64,
    /// Every call taken, in order, by [`SplCall::name`].
    pub calls: Vec<String>,
    /// The return port, when it was free.
    returns: Option<UdpSocket>,
    /// Valid return packets read, and datagrams refused there.
    pub returns_received: u64,
    pub returns_rejected: u64,
    /// The monitor side, when its port was free.
    monitor: Option<MonitorService>,
}

impl SplReferee {
    /// A game in INITIAL between the parameters' two teams, the first
    /// playing cyan; packets leave from a free port on `simulator.bind`'s host.
    pub fn new(params: &GameControllerParams) -> Result<Self, SplRefereeError> {
        let game = GameSimParams { auto: false, script: Vec::new(), ..params.game.clone() };
        let sim = GameControllerSimulator::new(&game)?;
        let addr = SocketAddr::new(params.simulator.bind.ip(), 0);
        let socket = UdpSocket::bind(addr).map_err(|source| SplRefereeError::Socket { addr, source })?;
        let period = Duration::try_from_secs_f64(params.simulator.period)
            .map_err(|_| SplRefereeError::Period(params.simulator.period))?;
        let mut referee = SplReferee {
            params: GameControllerParams { game, ..params.clone() },
            sim,
            socket,
            started: Instant::now(),
            last_sent: None,
            period,
            sent: 0,
            send_errors: 0,
            calls: Vec::new(),
            returns: UdpSocket::bind(params.simulator.bind).and_then(|s| s.set_nonblocking(true).map(|()| s)).ok(),
            returns_received: 0,
            returns_rejected: 0,
            monitor: {
                let mut service = LeagueMonitorParams::builtin().service;
                service.bind = SocketAddr::new(params.simulator.bind.ip(), service.bind.port());
                MonitorService::bind(&service).ok()
            },
        };
        referee.sim.advance(0.0);
        Ok(referee)
    }

    /// [`SplReferee::new`] with our team, `team_number` in `colour`; the
    /// other team keeps its number, or takes ours' from the parameters when
    /// the two would be the same.
    pub fn for_team(
        params: &GameControllerParams,
        team_number: u8,
        colour: TeamColour,
    ) -> Result<Self, SplRefereeError> {
        let mut params = params.clone();
        let (ours, theirs) = (index(colour), 1 - index(colour));
        if params.game.teams[theirs].number == team_number {
            params.game.teams[theirs].number = params.game.teams[ours].number;
        }
        params.game.teams[ours].number = team_number;
        Self::new(&params)
    }

    /// The GameController number of the team playing `colour`.
    pub fn team_number(&self, colour: TeamColour) -> u8 {
        self.params.game.teams[index(colour)].number
    }

    /// Where robot `robot` on `host` listens for control packets: the
    /// listener's port plus the robot's number, as `agent --gamecontroller` does.
    /// Counts `count` team messages heard from `team` against its budget.
    pub fn hear_team_messages(&mut self, team: TeamColour, count: u64) {
        self.sim.hear_messages(index(team), count);
    }

    /// Team messages `team` may still send, as its packets say.
    pub fn message_budget(&self, team: TeamColour) -> u16 {
        self.sim.message_budget(index(team))
    }

    pub fn control_port(&self, host: IpAddr, robot: RobotId) -> SocketAddr {
        SocketAddr::new(host, self.params.listener.bind.port().saturating_add(u16::from(robot)))
    }

    fn now_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Takes one call at the current time; it goes out at once.
    pub fn call(&mut self, call: SplCall) -> Result<RefereeSignal, SimError> {
        self.sim.advance(self.now_s());
        let command = match call {
            SplCall::State(s) => SimCommand::SetState(s),
            SplCall::SetPlay { team, set_play } => SimCommand::SetPlay { team: index(team), set_play },
            SplCall::KickingTeam(team) => SimCommand::KickingTeam { team: index(team) },
            SplCall::Goal(team) => SimCommand::Goal { team: index(team) },
            SplCall::Half { first } => SimCommand::Half { first },
            SplCall::Penalise { team, robot, penalty } => {
                SimCommand::Penalise { team: index(team), player: robot, penalty }
            }
            SplCall::Unpenalise { team, robot } => SimCommand::Unpenalise { team: index(team), player: robot },
            SplCall::Stop(on) => SimCommand::Stop(on),
            SplCall::Caution { team, robot } => SimCommand::Caution { team: index(team), player: robot },
            SplCall::Warn { team, robot } => SimCommand::Warn { team: index(team), player: robot },
            SplCall::SendOff { team, robot } => SimCommand::SendOff { team: index(team), player: robot },
            SplCall::ShootOut => SimCommand::ShootOut,
        };
        self.sim.command(&command)?;
        self.calls.push(call.name());
        self.last_sent = None;
        Ok(self.signal())
    }

    /// Reads the return packets waiting and forwards the valid ones to the
    /// monitors; never waits.
    pub fn poll_returns(&mut self) {
        let Some(socket) = &self.returns else { return };
        let mut buf = [0u8; 2048];
        for _ in 0..RETURNS_PER_POLL {
            let Ok((len, from)) = socket.recv_from(&mut buf) else { return };
            let bytes = buf.get(..len).unwrap_or_default();
            if touchline_net::referee::gamecontroller::decode_return(bytes).is_err() {
                self.returns_rejected += 1;
                continue;
            }
            self.returns_received += 1;
            if let (Some(m), IpAddr::V4(ip)) = (self.monitor.as_mut(), from.ip()) {
                m.poll();
                let _ = m.forward_status(ip, bytes);
            }
        }
    }

    /// Where it reads return packets, and where monitors ask, when it holds those ports.
    pub fn returns_addr(&self) -> Option<SocketAddr> {
        self.returns.as_ref().and_then(|s| s.local_addr().ok())
    }

    pub fn monitor_addr(&self) -> Option<SocketAddr> {
        self.monitor.as_ref().and_then(|m| m.local_addr().ok())
    }

    /// The control-packet version it speaks.
    pub fn version(&self) -> touchline_net::referee::gamecontroller::GcVersion {
        self.params.game.version
    }

    /// The packet of the game now.
    pub fn packet(&mut self) -> ControlPacket {
        self.sim.advance(self.now_s());
        self.sim.packet()
    }

    /// The team-wide call, as the cyan team reads it.
    pub fn signal(&self) -> RefereeSignal {
        gc_signal(&self.sim.packet(), self.team_number(TeamColour::Cyan), TeamColour::Cyan)
    }

    /// The call robot `robot` of `team` reads from the packet, with its own penalty.
    pub fn signal_for(&self, team: TeamColour, robot: RobotId) -> RefereeSignal {
        let p = self.sim.packet();
        let number = self.team_number(team);
        RefereeSignal { penalized: spl_penalty(&p, number, robot).is_some(), ..gc_signal(&p, number, team) }
    }

    /// Whether a packet is due: after a call at once, then every period.
    pub fn due(&mut self, now: Instant) -> bool {
        if self.last_sent.is_some_and(|t| now.duration_since(t) < self.period) {
            return false;
        }
        self.last_sent = Some(now);
        true
    }

    /// Sends the current packet, one number for all, to each of `to`; an
    /// address that is not unicast is refused and nothing goes to it. A
    /// robot that cannot be reached does not stop the others.
    pub fn send(&mut self, to: &[SocketAddr]) -> Result<ControlPacket, SplRefereeError> {
        self.sim.advance(self.now_s());
        let packet = self.sim.next_packet();
        let bytes = encode_control(&packet)?;
        let mut refused = None;
        for &addr in to {
            if !is_unicast(addr) {
                refused.get_or_insert(addr);
                continue;
            }
            match self.socket.send_to(&bytes, addr) {
                Ok(_) => self.sent += 1,
                Err(_) => self.send_errors += 1,
            }
        }
        if let Some(m) = self.monitor.as_mut() {
            m.poll();
            // A monitor gone away is counted in its stats.
            let _ = m.send_control(&bytes);
        }
        match refused {
            Some(addr) => Err(SplRefereeError::NotUnicast(addr)),
            None => Ok(packet),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::messages::{RefereePhase, SetPiece};
    use touchline_net::referee::gamecontroller::decode_control;

    fn referee() -> SplReferee {
        SplReferee::new(&GameControllerParams::builtin()).unwrap()
    }

    #[test]
    fn calls_walk_the_game_and_each_robot_reads_its_own_penalty() {
        let mut r = referee();
        assert_eq!(r.packet().state, State::INITIAL);
        r.call(SplCall::KickingTeam(TeamColour::Magenta)).unwrap();
        let s = r.call(SplCall::State(State::READY)).unwrap();
        assert_eq!((s.phase, s.kicker), (RefereePhase::Prepare, Some(TeamColour::Magenta)));
        r.call(SplCall::State(State::PLAYING)).unwrap();
        let s = r.call(SplCall::SetPlay { team: TeamColour::Cyan, set_play: SetPlay::CORNER_KICK }).unwrap();
        assert_eq!(
            (s.phase, s.set_piece, s.kicker),
            (RefereePhase::Play, SetPiece::CornerKick, Some(TeamColour::Cyan))
        );
        r.call(SplCall::Penalise { team: TeamColour::Magenta, robot: 2, penalty: Penalty::PLAYER_PUSHING }).unwrap();
        assert!(r.signal_for(TeamColour::Magenta, 2).penalized);
        assert!(!r.signal_for(TeamColour::Cyan, 2).penalized && !r.signal_for(TeamColour::Magenta, 3).penalized);
        let p = r.packet();
        assert_eq!(p.teams[1].players[1].penalty, Penalty::PLAYER_PUSHING);
        r.call(SplCall::Unpenalise { team: TeamColour::Magenta, robot: 2 }).unwrap();
        assert!(!r.signal_for(TeamColour::Magenta, 2).penalized);
        let s = r.call(SplCall::Goal(TeamColour::Cyan)).unwrap();
        assert_eq!((s.phase, s.score_cyan), (RefereePhase::Prepare, 1));
        r.call(SplCall::Half { first: false }).unwrap();
        assert!(!r.packet().first_half);
        // The state machine refuses what the GameController would.
        let e = r.call(SplCall::SetPlay { team: TeamColour::Cyan, set_play: SetPlay::KICK_IN }).unwrap_err();
        assert!(e.to_string().contains("PLAYING"), "{e}");
        let players = GameControllerParams::builtin().game.players_per_team;
        let beyond = SplCall::Penalise { team: TeamColour::Cyan, robot: players + 1, penalty: Penalty::MANUAL };
        assert!(r.call(beyond).is_err());
        assert_eq!(r.calls.len(), 8);
        assert_eq!(r.calls[0], "KICKING_TEAM magenta");
    }

    #[test]
    fn our_team_takes_its_number_and_the_other_keeps_a_different_one() {
        let params = GameControllerParams::builtin();
        let r = SplReferee::for_team(&params, params.game.teams[1].number, TeamColour::Magenta).unwrap();
        assert_eq!(r.team_number(TeamColour::Magenta), params.game.teams[1].number);
        let r = SplReferee::for_team(&params, params.game.teams[1].number, TeamColour::Cyan).unwrap();
        assert_eq!(r.team_number(TeamColour::Cyan), params.game.teams[1].number);
        assert_eq!(r.team_number(TeamColour::Magenta), params.game.teams[0].number);
        let host = "127.0.0.1".parse().unwrap();
        assert_eq!(r.control_port(host, 3).port(), params.listener.bind.port() + 3);
    }

    #[test]
    fn packets_go_unicast_at_once_after_a_call_then_every_period() {
        let mut r = referee();
        let t0 = Instant::now();
        assert!(r.due(t0));
        assert!(!r.due(t0 + r.period / 2));
        assert!(r.due(t0 + r.period));
        r.call(SplCall::State(State::SET)).unwrap();
        assert!(r.due(t0 + r.period + Duration::from_millis(1)));
        let robot = UdpSocket::bind("127.0.0.1:0").unwrap();
        let to = robot.local_addr().unwrap();
        let broadcast: SocketAddr = "255.255.255.255:3838".parse().unwrap();
        assert!(matches!(r.send(&[broadcast, to]), Err(SplRefereeError::NotUnicast(a)) if a == broadcast));
        assert_eq!(r.sent, 1);
        let mut buf = [0u8; 256];
        robot.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        let n = robot.recv(&mut buf).unwrap();
        assert_eq!(decode_control(&buf[..n]).unwrap().state, State::SET);
    }

    /// The station's GameController on a loopback host of this test's own:
    /// a robot's return packet reaches its port 3939, and a monitor that
    /// asked on 3636 gets the control packets and the robot's status.
    #[test]
    fn it_reads_returns_and_serves_a_monitor_as_a_real_gamecontroller() {
        use touchline_net::referee::gamecontroller::monitor::{
            MonitorRequest, decode_forwarded_status, encode_monitor_request,
        };
        use touchline_net::referee::gamecontroller::{ReturnPacket, encode_return};
        let mut params = GameControllerParams::builtin();
        params.simulator.bind = "127.0.0.86:3939".parse().unwrap();
        let mut r = SplReferee::new(&params).unwrap();
        assert_eq!(r.returns_addr(), Some(params.simulator.bind));
        let ask = r.monitor_addr().expect("the monitor port was free");
        let control = UdpSocket::bind("127.0.0.87:3838").unwrap();
        let status = UdpSocket::bind("127.0.0.87:3940").unwrap();
        for s in [&control, &status] {
            s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        }
        control.send_to(&encode_monitor_request(&MonitorRequest { version: 0 }), ask).unwrap();
        std::thread::sleep(Duration::from_millis(50));
        r.send(&[]).unwrap();
        let mut buf = [0u8; 256];
        let n = control.recv(&mut buf).unwrap();
        assert_eq!(decode_control(&buf[..n]).unwrap().version, r.version());
        let robot = UdpSocket::bind("127.0.0.1:0").unwrap();
        let p = ReturnPacket {
            player_number: 2,
            team_number: 1,
            fallen: false,
            pose: [0.0; 3],
            ball_age: -1.0,
            ball: [0.0; 2],
        };
        robot.send_to(&encode_return(&p), params.simulator.bind).unwrap();
        robot.send_to(b"RGrt", params.simulator.bind).unwrap();
        let deadline = Instant::now() + Duration::from_secs(5);
        while r.returns_received + r.returns_rejected < 2 && Instant::now() < deadline {
            r.poll_returns();
        }
        assert_eq!((r.returns_received, r.returns_rejected), (1, 1));
        let n = status.recv(&mut buf).unwrap();
        let f = decode_forwarded_status(&buf[..n]).unwrap();
        assert_eq!((f.robot_address, f.status), (std::net::Ipv4Addr::LOCALHOST, p));
    }
}
