//! A humanoid robot's GameController link (thesis §5.1, GCWatcher): it
//! reads control packets on its own port, in the versions its league's
//! referee sends (SPL v18, HSL v19 and v20), turns those that list its team
//! into the agent's [`RefereeSignal`] for its team and player number, and
//! answers with a return packet at the configured rate, sent to the return
//! port (3939) of the host the control packets come from. Packets that do
//! not list its team (another field's game, or a misconfigured referee) are
//! ignored and counted, as the league's teams do.

use serde::Serialize;
use std::net::SocketAddr;
use std::time::{SystemTime, UNIX_EPOCH};
use touchline_agent::humanoid::message_budget::{BudgetState, MessageBudgetParams};
use touchline_agent::league::LeagueProfile;
use touchline_agent::messages::RefereeSignal;
use touchline_agent::worldstate::{RobotId, SharedState, TeamColour};
use touchline_net::referee::gamecontroller::{ControlPacket, GcVersion, State};
use touchline_net::referee::gamecontroller_link::{
    GameControllerListener, GameControllerParams, ListenerParams, ReturnSender, return_packet,
};
use touchline_net::referee::referee_signal::{RobotStanding, gc_robot, gc_signal};

/// Who the robot is in the GameController's packets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SplIdentity {
    pub team_number: u8,
    pub colour: TeamColour,
    pub player: RobotId,
}

/// State changes kept for the report, so a long game cannot grow it without bound.
const CHANGES_KEPT: usize = 256;

/// One change of the referee's call, as this robot took it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SignalChange {
    /// What the robot was told: the state and set play, with `stopped` and
    /// its own penalty.
    pub call: String,
    /// The control packet that brought it.
    pub packet_number: u8,
    /// When that packet was read, µs since the Unix epoch.
    pub heard_unix_us: u64,
    /// When the first agent cycle under it ended, µs since the Unix epoch.
    pub acted_unix_us: Option<u64>,
}

/// The figures of `agent --gamecontroller` (the agent's JSON report).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct GameControllerReport {
    /// Control packets taken.
    pub packets: u64,
    /// Valid packets that did not list this robot's team: ignored.
    pub foreign_packets: u64,
    /// Datagrams refused by the decoder, including versions the league does not use.
    pub rejected: u64,
    pub last_rejection: Option<String>,
    /// The control-packet versions taken.
    pub versions_heard: Vec<u8>,
    /// Every game state heard, in the order first heard.
    pub states_seen: Vec<String>,
    /// Agent cycles the robot spent penalised.
    pub penalized_cycles: u64,
    /// This robot's cautions and whether it was sent off, as last heard.
    pub cautions: u8,
    pub sent_off: bool,
    pub returns_sent: u64,
    pub return_errors: u64,
    /// Where the return packets went.
    pub returns_to: Option<SocketAddr>,
    /// Each change of the call (the first [`CHANGES_KEPT`]).
    pub changes: Vec<SignalChange>,
}

/// The robot's control port when the command line names none: the
/// configured listener's port plus the player number, so that robots on
/// one machine do not share one (DESIGN.md "Ports on one machine").
pub fn default_listen(params: &ListenerParams, player: RobotId) -> SocketAddr {
    SocketAddr::new(params.bind.ip(), params.bind.port().saturating_add(u16::from(player)))
}

fn unix_now_us() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_micros() as u64)
}

/// The built-in HSL league profile (its Small division).
pub const BUILTIN_HSL_LEAGUE: &str = include_str!("../../../assets/leagues/hsl.toml");

/// The GameController versions and message limits of `league`, or, for a
/// league without a GameController (an MSL robot in a lab), those of the
/// built-in SPL profile, or the HSL's when `hsl`.
pub fn gamecontroller_league(league: &LeagueProfile, hsl: bool) -> LeagueProfile {
    if league.league.is_humanoid() {
        return league.clone();
    }
    let (text, name) = if hsl {
        (BUILTIN_HSL_LEAGUE, "assets/leagues/hsl.toml")
    } else {
        (crate::runtime::match_run::BUILTIN_SPL_LEAGUE, "assets/leagues/spl.toml")
    };
    LeagueProfile::from_toml(text, name).expect("the built-in league profiles are checked by tests")
}

pub struct GameControllerAgent {
    me: SplIdentity,
    league: LeagueProfile,
    listener: GameControllerListener,
    returns: ReturnSender,
    return_params: touchline_net::referee::gamecontroller_link::ReturnSenderParams,
    latest: Option<ControlPacket>,
    foreign: u64,
    versions: Vec<GcVersion>,
    states_seen: Vec<State>,
    standing: RobotStanding,
    penalized_cycles: u64,
    last_call: Option<String>,
    changes: Vec<SignalChange>,
}

impl GameControllerAgent {
    /// Listens on `listen` for the versions of `league`, a humanoid league
    /// (see [`gamecontroller_league`]); returns go from a free port on the
    /// same host.
    pub fn bind(
        params: &GameControllerParams,
        listen: SocketAddr,
        me: SplIdentity,
        league: &LeagueProfile,
    ) -> std::io::Result<Self> {
        let league = league.clone();
        let versions: Vec<GcVersion> =
            league.referee.gamecontroller_versions.iter().filter_map(|&v| GcVersion::from_number(v)).collect();
        let listener = GameControllerListener::bind(&ListenerParams { bind: listen, ..params.listener.clone() })?
            .accepting(&versions);
        let returns = ReturnSender::new(SocketAddr::new(listen.ip(), 0), &params.return_packets)?;
        Ok(Self {
            me,
            league,
            listener,
            returns,
            return_params: params.return_packets.clone(),
            latest: None,
            foreign: 0,
            versions: Vec::new(),
            states_seen: Vec::new(),
            standing: RobotStanding::default(),
            penalized_cycles: 0,
            last_call: None,
            changes: Vec::new(),
        })
    }

    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.listener.local_addr()
    }

    /// The league whose GameController this is.
    pub fn league(&self) -> &LeagueProfile {
        &self.league
    }

    /// How this robot rations its team's messages under that league.
    pub fn message_budget(&self) -> MessageBudgetParams {
        MessageBudgetParams::for_league(&self.league)
    }

    /// Takes what has arrived; the call of the latest packet that lists this
    /// robot's team, if any was ever heard, with this robot's own penalty.
    pub fn poll(&mut self) -> Option<RefereeSignal> {
        for (p, from) in self.listener.poll_from() {
            if p.team(self.me.team_number).is_none() {
                self.foreign += 1;
                continue;
            }
            // Returns go to the return port of the GameController heard.
            let to = self.return_params.destination(from);
            if self.returns.destination() != Some(to) {
                self.returns.set_destination(to);
            }
            if !self.states_seen.contains(&p.state) {
                self.states_seen.push(p.state);
            }
            if !self.versions.contains(&p.version) {
                self.versions.push(p.version);
            }
            self.standing = gc_robot(&p, self.me.team_number, self.me.player);
            let call = format!(
                "{:?} {:?}{}{}",
                p.state,
                p.set_play,
                if p.is_stopped() { " stopped" } else { "" },
                self.standing.penalty.map_or_else(String::new, |pen| format!(" {pen:?}"))
            );
            if self.last_call.as_ref() != Some(&call) {
                if self.changes.len() < CHANGES_KEPT {
                    self.changes.push(SignalChange {
                        call: call.clone(),
                        packet_number: p.packet_number,
                        heard_unix_us: unix_now_us(),
                        acted_unix_us: None,
                    });
                }
                self.last_call = Some(call);
            }
            self.latest = Some(p);
        }
        let p = self.latest.as_ref()?;
        Some(RefereeSignal {
            penalized: self.standing.penalty.is_some(),
            ..gc_signal(p, self.me.team_number, self.me.colour)
        })
    }

    /// The team's message budget as the latest packet gives it, and the
    /// players a team fields (who share it); `None` before any packet.
    pub fn budget(&self) -> Option<(BudgetState, usize)> {
        let p = self.latest.as_ref()?;
        let team = p.team(self.me.team_number)?;
        let state = BudgetState {
            remaining: team.message_budget,
            secs_remaining: f64::from(p.secs_remaining),
            first_half: p.first_half,
        };
        Some((state, usize::from(p.players_per_team.max(1))))
    }

    /// Counts one agent cycle under `signal`, which has just ended.
    pub fn count_cycle(&mut self, signal: &RefereeSignal) {
        if signal.penalized {
            self.penalized_cycles += 1;
        }
        if let Some(c) = self.changes.last_mut().filter(|c| c.acted_unix_us.is_none()) {
            c.acted_unix_us = Some(unix_now_us());
        }
    }

    /// Sends the return packet when one is due and the GameController has
    /// been heard (before that there is nobody to answer).
    pub fn tick_return(&mut self, now_s: f64, shared: &SharedState, fallen: bool, ball_age_s: f32) {
        let packet = return_packet(shared, self.me.team_number, fallen, ball_age_s);
        // A lost return packet is repaired by the next one.
        let _ = self.returns.tick(now_s, &packet);
    }

    pub fn report(&self) -> GameControllerReport {
        let stats = self.listener.stats();
        let returns = self.returns.stats();
        GameControllerReport {
            packets: stats.decoded - self.foreign.min(stats.decoded),
            foreign_packets: self.foreign,
            rejected: stats.rejected.total(),
            last_rejection: stats.rejected.last_error.clone(),
            versions_heard: self.versions.iter().map(|v| v.number()).collect(),
            states_seen: self.states_seen.iter().map(|s| format!("{s:?}")).collect(),
            penalized_cycles: self.penalized_cycles,
            cautions: self.standing.cautions,
            sent_off: self.standing.sent_off,
            returns_sent: returns.sent,
            return_errors: returns.io_errors,
            returns_to: self.returns.destination(),
            changes: self.changes.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::net::UdpSocket;
    use std::time::{Duration, Instant};
    use touchline_net::referee::gamecontroller::{Penalty, decode_return, encode_control};
    use touchline_net::referee::gamecontroller_sim::{GameControllerSimulator, GameSimParams, SimCommand};

    fn sim(params: &GameControllerParams) -> GameControllerSimulator {
        GameControllerSimulator::new(&GameSimParams { auto: false, script: Vec::new(), ..params.game.clone() }).unwrap()
    }

    fn msl() -> LeagueProfile {
        LeagueProfile::from_toml(include_str!("../../../assets/leagues/msl.toml"), "msl.toml").unwrap()
    }

    fn spl() -> LeagueProfile {
        gamecontroller_league(&msl(), false)
    }

    fn hsl() -> LeagueProfile {
        gamecontroller_league(&msl(), true)
    }

    #[test]
    fn an_msl_team_takes_the_spl_or_the_hsl_rules_and_a_humanoid_team_its_own() {
        assert_eq!(spl().referee.gamecontroller_versions, vec![18]);
        assert_eq!(hsl().referee.gamecontroller_versions, vec![19, 20]);
        assert_eq!(gamecontroller_league(&hsl(), false).league, touchline_agent::league::League::Hsl);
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

    /// A GameController as GameController3 runs one: control packets from
    /// an ephemeral port, returns read on port 3939 of its host. Its host is
    /// a loopback address of this test's own, so nothing else on the
    /// machine holds that port.
    struct LikeGameController {
        control: UdpSocket,
        returns: UdpSocket,
    }

    impl LikeGameController {
        fn on(host: &str) -> Self {
            let returns = UdpSocket::bind(format!("{host}:3939")).unwrap();
            returns.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
            Self { control: UdpSocket::bind(format!("{host}:0")).unwrap(), returns }
        }
    }

    #[test]
    fn return_packets_go_to_port_3939_of_the_gamecontrollers_host_not_its_source_port() {
        let params = GameControllerParams::builtin();
        let mut gc_sim = sim(&params);
        let team = gc_sim.params().teams[0].number;
        let me = SplIdentity { team_number: team, colour: TeamColour::Cyan, player: 2 };
        let mut agent = GameControllerAgent::bind(&params, "127.0.0.1:0".parse().unwrap(), me, &spl()).unwrap();
        let to = agent.local_addr().unwrap();
        let gc = LikeGameController::on("127.0.0.83");
        assert!(agent.poll().is_none(), "a signal before any packet");

        gc_sim.command(&SimCommand::Penalise { team: 0, player: 2, penalty: Penalty::PLAYER_PUSHING }).unwrap();
        gc.control.send_to(&encode_control(&gc_sim.next_packet()).unwrap(), to).unwrap();
        gc.control.send_to(b"RGme but not really", to).unwrap();
        let s = wait_for(|| agent.poll());
        assert!(s.penalized);
        agent.count_cycle(&s);

        let mut shared = SharedState::default();
        shared.robot.id = 2;
        agent.tick_return(0.0, &shared, false, -1.0);
        let mut buf = [0u8; 256];
        let (len, from) = gc.returns.recv_from(&mut buf).unwrap();
        assert_eq!(from.ip(), to.ip());
        let r = decode_return(&buf[..len]).unwrap();
        assert_eq!((r.team_number, r.player_number), (team, 2));
        // Nothing went back to the port the control packets came from.
        gc.control.set_nonblocking(true).unwrap();
        assert!(gc.control.recv_from(&mut buf).is_err());

        wait_for(|| (agent.report().rejected == 1).then_some(()));
        let report = agent.report();
        assert_eq!((report.packets, report.penalized_cycles, report.returns_sent), (1, 1, 1));
        assert_eq!(report.returns_to, Some("127.0.0.83:3939".parse().unwrap()));
        assert_eq!(report.states_seen, vec!["INITIAL".to_string()]);
        assert_eq!(report.versions_heard, vec![18]);
        assert!(report.last_rejection.is_some());
        assert_eq!(report.changes.len(), 1);
        assert!(report.changes[0].acted_unix_us >= Some(report.changes[0].heard_unix_us));
    }

    #[test]
    fn a_packet_without_our_team_is_ignored_and_counted() {
        let params = GameControllerParams::builtin();
        let mut gc_sim = sim(&params);
        // Team 99 plays on another field: its packets list teams 1 and 2.
        let me = SplIdentity { team_number: 99, colour: TeamColour::Cyan, player: 1 };
        let mut agent = GameControllerAgent::bind(&params, "127.0.0.1:0".parse().unwrap(), me, &spl()).unwrap();
        let to = agent.local_addr().unwrap();
        let gc = LikeGameController::on("127.0.0.84");
        gc_sim.command(&SimCommand::SetState(State::PLAYING)).unwrap();
        for _ in 0..3 {
            gc.control.send_to(&encode_control(&gc_sim.next_packet()).unwrap(), to).unwrap();
        }
        wait_for(|| {
            assert!(agent.poll().is_none(), "a foreign packet was taken");
            (agent.report().foreign_packets == 3).then_some(())
        });
        let r = agent.report();
        assert_eq!((r.packets, r.rejected, r.returns_to), (0, 0, None));
        assert!(r.states_seen.is_empty());
        // Nor does it answer a GameController that is not its own.
        agent.tick_return(0.0, &SharedState::default(), false, -1.0);
        assert_eq!(agent.report().returns_sent, 0);
    }

    #[test]
    fn an_hsl_robot_takes_v19_and_v20_refuses_v18_and_counts_cautions() {
        let mut params = GameControllerParams::builtin();
        params.game = touchline_net::referee::gamecontroller_link::GameControllerParams::from_toml(
            include_str!("../../../assets/referee/gamecontroller_hsl.toml"),
            "hsl.toml",
        )
        .unwrap()
        .game;
        let team = params.game.teams[1].number;
        let me = SplIdentity { team_number: team, colour: TeamColour::Magenta, player: 2 };
        let mut agent = GameControllerAgent::bind(&params, "127.0.0.1:0".parse().unwrap(), me, &hsl()).unwrap();
        let to = agent.local_addr().unwrap();
        let gc = LikeGameController::on("127.0.0.85");
        let spl_packet = encode_control(&sim(&GameControllerParams::builtin()).next_packet()).unwrap();
        gc.control.send_to(&spl_packet, to).unwrap();
        for version in [GcVersion::V19, GcVersion::V20] {
            let mut g = GameControllerSimulator::new(&GameSimParams {
                version,
                auto: false,
                script: Vec::new(),
                ..params.game.clone()
            })
            .unwrap();
            g.command(&SimCommand::SetState(State::PLAYING)).unwrap();
            g.command(&SimCommand::Caution { team: 1, player: 2 }).unwrap();
            g.command(&SimCommand::SetPlay {
                team: 0,
                set_play: touchline_net::referee::gamecontroller::SetPlay::THROW_IN,
            })
            .unwrap();
            gc.control.send_to(&encode_control(&g.next_packet()).unwrap(), to).unwrap();
        }
        let s = wait_for(|| {
            let s = agent.poll();
            (agent.report().packets == 2).then_some(s).flatten()
        });
        // Play is stopped for the throw-in: the robot stands.
        assert_eq!(s.phase, touchline_agent::messages::RefereePhase::Stop);
        let r = agent.report();
        assert_eq!((r.versions_heard.clone(), r.rejected, r.cautions), (vec![19, 20], 1, 1));
        assert!(r.last_rejection.unwrap().contains("version-18 control packet"));
        // v20 penalises a caution; the robot is off.
        assert!(s.penalized);
        assert_eq!(agent.message_budget().max_bytes, 512);
    }

    #[test]
    fn each_robot_gets_its_own_default_port() {
        let p = GameControllerParams::builtin().listener;
        assert_ne!(default_listen(&p, 1), default_listen(&p, 2));
        assert_eq!(default_listen(&p, 3).port(), p.bind.port() + 3);
    }
}
