//! An SPL robot's GameController link (thesis §5.1, GCWatcher): it reads
//! control packets on its own port, turns them into the agent's
//! [`RefereeSignal`] for its team and player number, and answers with a
//! return packet at the configured rate, sent to wherever the control
//! packets come from.

use serde::Serialize;
use std::net::SocketAddr;
use touchline_agent::humanoid::message_budget::BudgetState;
use touchline_agent::messages::RefereeSignal;
use touchline_agent::worldstate::{RobotId, SharedState, TeamColour};
use touchline_net::referee::gamecontroller::{ControlPacket, Penalty, State};
use touchline_net::referee::gamecontroller_link::{
    GameControllerListener, GameControllerParams, ListenerParams, ReturnSender, return_packet,
};
use touchline_net::referee::referee_signal::{spl_penalty, spl_signal};

/// Who the robot is in the GameController's packets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplIdentity {
    pub team_number: u8,
    pub colour: TeamColour,
    pub player: RobotId,
}

/// The figures of `agent --gamecontroller` (the agent's JSON report).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct GameControllerReport {
    /// Control packets taken.
    pub packets: u64,
    /// Datagrams refused by the decoder.
    pub rejected: u64,
    pub last_rejection: Option<String>,
    /// Every game state heard, in the order first heard.
    pub states_seen: Vec<String>,
    /// Agent cycles the robot spent penalised.
    pub penalized_cycles: u64,
    pub returns_sent: u64,
    pub return_errors: u64,
}

/// The robot's control port when the command line names none: the
/// configured listener's port plus the player number, so that robots on
/// one machine do not share one (DESIGN.md "Ports on one machine").
pub fn default_listen(params: &ListenerParams, player: RobotId) -> SocketAddr {
    SocketAddr::new(params.bind.ip(), params.bind.port().saturating_add(u16::from(player)))
}

pub struct GameControllerAgent {
    me: SplIdentity,
    listener: GameControllerListener,
    returns: ReturnSender,
    latest: Option<ControlPacket>,
    states_seen: Vec<State>,
    penalized_cycles: u64,
}

impl GameControllerAgent {
    /// Listens on `listen`; returns go from a free port on the same host.
    pub fn bind(params: &GameControllerParams, listen: SocketAddr, me: SplIdentity) -> std::io::Result<Self> {
        let listener = GameControllerListener::bind(&ListenerParams { bind: listen, ..params.listener.clone() })?;
        let returns = ReturnSender::new(SocketAddr::new(listen.ip(), 0), &params.return_packets)?;
        Ok(Self { me, listener, returns, latest: None, states_seen: Vec::new(), penalized_cycles: 0 })
    }

    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.listener.local_addr()
    }

    /// Takes what has arrived; the call of the latest packet, if any was
    /// ever heard, with this robot's own penalty.
    pub fn poll(&mut self) -> Option<RefereeSignal> {
        for p in self.listener.poll() {
            if !self.states_seen.contains(&p.state) {
                self.states_seen.push(p.state);
            }
            self.latest = Some(p);
        }
        // Returns go back where the control packets come from.
        if let Some(from) = self.listener.stats().last_source
            && from != self.returns.destination()
        {
            self.returns.set_destination(from);
        }
        let p = self.latest.as_ref()?;
        let penalty = spl_penalty(p, self.me.team_number, self.me.player);
        let penalized = penalty.is_some_and(|p| p != Penalty::NONE);
        Some(RefereeSignal { penalized, ..spl_signal(p, self.me.team_number, self.me.colour) })
    }

    /// The team's message budget as the latest packet gives it, and the
    /// players a team fields (who share it); `None` before any packet.
    pub fn budget(&self) -> Option<(BudgetState, usize)> {
        let p = self.latest.as_ref()?;
        let team = p.teams.iter().find(|t| t.team_number == self.me.team_number)?;
        let state = BudgetState {
            remaining: team.message_budget,
            secs_remaining: f64::from(p.secs_remaining),
            first_half: p.first_half,
        };
        Some((state, usize::from(p.players_per_team.max(1))))
    }

    /// Counts one agent cycle under `signal`.
    pub fn count_cycle(&mut self, signal: &RefereeSignal) {
        if signal.penalized {
            self.penalized_cycles += 1;
        }
    }

    /// Sends the return packet when one is due and the GameController has
    /// been heard (before that there is nobody to answer).
    pub fn tick_return(&mut self, now_s: f64, shared: &SharedState, fallen: bool, ball_age_s: f32) {
        if self.listener.stats().last_source.is_none() {
            return;
        }
        let packet = return_packet(shared, self.me.team_number, fallen, ball_age_s);
        // A lost return packet is repaired by the next one.
        let _ = self.returns.tick(now_s, &packet);
    }

    pub fn report(&self) -> GameControllerReport {
        let stats = self.listener.stats();
        let returns = self.returns.stats();
        GameControllerReport {
            packets: stats.decoded,
            rejected: stats.rejected.total(),
            last_rejection: stats.rejected.last_error.clone(),
            states_seen: self.states_seen.iter().map(|s| format!("{s:?}")).collect(),
            penalized_cycles: self.penalized_cycles,
            returns_sent: returns.sent,
            return_errors: returns.io_errors,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};
    use touchline_net::referee::gamecontroller::{decode_return, encode_control};
    use touchline_net::referee::gamecontroller_sim::{GameControllerSimulator, GameSimParams, SimCommand};

    fn sim(params: &GameControllerParams) -> GameControllerSimulator {
        GameControllerSimulator::new(&GameSimParams { auto: false, script: Vec::new(), ..params.game.clone() }).unwrap()
    }

    /// Polls until `f` gives something, for up to 5 s (only long when broken).
    fn wait_for<T>(mut f: impl FnMut() -> Option<T>) -> T {
        let end = Instant::now() + Duration::from_secs(5);
        loop {
            if let Some(v) = f() {
                return v;
            }
            assert!(Instant::now() < end, "nothing arrived");
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    #[test]
    fn packets_become_this_robots_signal_and_returns_go_back_to_the_sender() {
        let params = GameControllerParams::builtin();
        let mut gc = sim(&params);
        let team = gc.params().teams[0].number;
        let me = SplIdentity { team_number: team, colour: TeamColour::Cyan, player: 2 };
        let mut agent = GameControllerAgent::bind(&params, "127.0.0.1:0".parse().unwrap(), me).unwrap();
        let to = agent.local_addr().unwrap();
        let gc_socket = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
        assert!(agent.poll().is_none(), "a signal before any packet");

        gc.command(&SimCommand::Penalise { team: 0, player: 2, penalty: Penalty::PLAYER_PUSHING }).unwrap();
        gc_socket.send_to(&encode_control(&gc.next_packet()), to).unwrap();
        gc_socket.send_to(b"RGme but not really", to).unwrap();
        let s = wait_for(|| agent.poll());
        assert!(s.penalized);
        agent.count_cycle(&s);

        let mut shared = SharedState::default();
        shared.robot.id = 2;
        agent.tick_return(0.0, &shared, false, -1.0);
        gc_socket.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        let mut buf = [0u8; 256];
        let (len, from) = gc_socket.recv_from(&mut buf).unwrap();
        assert_eq!(from.ip(), to.ip());
        let r = decode_return(&buf[..len]).unwrap();
        assert_eq!((r.team_number, r.player_number), (team, 2));

        // Player 1 is not penalised; the garbage was counted, not taken.
        wait_for(|| (agent.report().rejected == 1).then_some(()));
        let report = agent.report();
        assert_eq!((report.packets, report.penalized_cycles, report.returns_sent), (1, 1, 1));
        assert_eq!(report.states_seen, vec!["INITIAL".to_string()]);
        assert!(report.last_rejection.is_some());
    }

    #[test]
    fn each_robot_gets_its_own_default_port() {
        let p = GameControllerParams::builtin().listener;
        assert_ne!(default_listen(&p, 1), default_listen(&p, 2));
        assert_eq!(default_listen(&p, 3).port(), p.bind.port() + 3);
    }
}
