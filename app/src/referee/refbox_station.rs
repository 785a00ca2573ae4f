//! The basestation as the MSL RefBox's client (thesis §3.2.1.5): every
//! command is folded by [`RefBoxRelay`] into the agents' [`RefereeSignal`]
//! and relayed to every robot heard, each with its own `penalized`; and the
//! team's world state, built from the robots' shared states, goes back to
//! the RefBox every `worldstate_period`.

use crate::station::Station;
use serde::Serialize;
use std::time::Instant;
use touchline_agent::messages::RefereeSignal;
use touchline_agent::worldstate::{SharedState, TeamColour};
use touchline_net::codec::RefereeRelay;
use touchline_net::referee::refbox::{BallState, ObstacleState, RobotState, WorldState};
use touchline_net::referee::refbox_link::{RefBoxClient, RefBoxParams};
use touchline_net::referee::referee_signal::RefBoxRelay;

/// Robots silent longer than this are left out of the world state, ms.
const STALE_FOR_WORLDSTATE_MS: f64 = 500.0;

/// The `refbox` figures of `station --headless --json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RefBoxStationReport {
    pub connected: bool,
    pub connects: u64,
    pub commands_received: u64,
    /// Commands folded into a signal and sent on to the robots.
    pub commands_relayed: u64,
    /// Relay datagrams sent, one per robot per relay.
    pub relays_sent: u64,
    pub worldstates_sent: u64,
    /// Frames and commands refused, connection failures and refused
    /// commands, all together.
    pub errors: u64,
    pub last_error: Option<String>,
    /// Every command name received, in order.
    pub commands: Vec<String>,
}

pub struct RefBoxStation {
    client: RefBoxClient,
    relay: RefBoxRelay,
    team: TeamColour,
    team_name: String,
    started: Instant,
    commands: Vec<String>,
    relayed: u64,
    relays_sent: u64,
    refused: u64,
    last_refusal: Option<String>,
    /// Relays go out again every world-state period, so a robot that
    /// missed one, or joined late, hears the current call.
    last_relay: Option<Instant>,
    period_s: f64,
}

impl RefBoxStation {
    /// A client of the RefBox at `params.client.server`, for a team playing as `team`.
    pub fn new(params: &RefBoxParams, team: TeamColour) -> Self {
        let team_name = match team {
            TeamColour::Cyan => params.teams.cyan.clone(),
            TeamColour::Magenta => params.teams.magenta.clone(),
        };
        Self {
            client: RefBoxClient::new(&params.client),
            relay: RefBoxRelay::new(params.teams.clone()),
            team,
            team_name,
            started: Instant::now(),
            commands: Vec::new(),
            relayed: 0,
            relays_sent: 0,
            refused: 0,
            last_refusal: None,
            last_relay: None,
            period_s: params.client.worldstate_period,
        }
    }

    /// Takes the RefBox's commands, relays the call, and sends the world
    /// state when due; never waits.
    pub fn tick(&mut self, station: &mut Station) {
        let mut changed = false;
        for c in self.client.poll() {
            self.commands.push(c.command.name().to_string());
            match self.relay.apply(&c) {
                Ok(_) => {
                    self.relayed += 1;
                    changed = true;
                }
                Err(e) => {
                    self.refused += 1;
                    self.last_refusal = Some(e.to_string());
                }
            }
        }
        let repeat = self.last_relay.is_none_or(|t| t.elapsed().as_secs_f64() >= self.period_s);
        if (changed || repeat) && self.client.is_connected() {
            self.send_relays(station);
        }
        let world = world_state(&self.team_name, station);
        // A dropped world state is counted by the client; the next one follows.
        let _ = self.client.tick(self.started.elapsed().as_secs_f64(), &world);
    }

    fn send_relays(&mut self, station: &mut Station) {
        self.last_relay = Some(Instant::now());
        for (robot, addr) in station.robot_addrs() {
            let relay = RefereeRelay { robot, signal: self.relay.signal_for(self.team, robot) };
            if station.send_referee(&relay, addr).is_ok() {
                self.relays_sent += 1;
            }
        }
    }

    /// The referee's current call for this team, as relayed.
    pub fn signal(&self) -> RefereeSignal {
        self.relay.signal_for(self.team, 0)
    }

    pub fn report(&self) -> RefBoxStationReport {
        let s = self.client.stats();
        RefBoxStationReport {
            connected: s.connected,
            connects: s.connects,
            commands_received: s.commands,
            commands_relayed: self.relayed,
            relays_sent: self.relays_sent,
            worldstates_sent: s.worldstates_sent,
            errors: s.frame_errors + s.parse_errors + s.connect_failures + self.refused,
            last_error: self.last_refusal.clone().or(s.last_error),
            commands: self.commands.clone(),
        }
    }
}

/// The team's world state from the robots' latest shared states: each
/// fresh robot, the ball of the robot that sees it with the best
/// localization, and what that robot knows of the obstacles.
pub fn world_state(team_name: &str, station: &mut Station) -> WorldState {
    let view = station.view();
    let fresh: Vec<&SharedState> =
        view.robots.values().filter(|e| e.staleness_ms < STALE_FOR_WORLDSTATE_MS).map(|e| &e.shared).collect();
    let age_ms = view.robots.values().map(|e| e.staleness_ms).fold(0.0, f64::max);
    let mut w = WorldState::new(team_name, "play", age_ms.min(u64::MAX as f64) as u64);
    w.robots = fresh.iter().map(|s| RobotState::from_shared(s)).collect();
    let seer = fresh
        .iter()
        .filter(|s| s.ball.visible)
        .max_by(|a, b| a.robot.localization_quality.total_cmp(&b.robot.localization_quality));
    if let Some(s) = seer {
        let confidence = f64::from(s.robot.localization_quality).clamp(0.0, 1.0);
        w.balls.push(BallState::from_record(&s.ball, confidence));
        w.obstacles = s.obstacles.iter().map(|o| ObstacleState::from_record(o, confidence)).collect();
    }
    w
}

/// `station --headless --json` with a RefBox: the station's figures and the link's.
#[derive(Debug, Serialize)]
pub struct HeadlessRefBoxReport {
    #[serde(flatten)]
    pub station: crate::station::StationReport,
    pub refbox: RefBoxStationReport,
}

/// [`crate::station::run_headless`] while serving the RefBox.
pub fn run_headless_with_refbox(
    station: &mut Station,
    refbox: &mut RefBoxStation,
    seconds: f64,
) -> HeadlessRefBoxReport {
    let end = crate::station::headless_end(seconds);
    // Short waits, so the RefBox is served well above its 10 Hz.
    while let Some(wait) = crate::station::headless_wait(end, POLL) {
        station.poll(wait);
        refbox.tick(station);
    }
    HeadlessRefBoxReport { station: station.report(), refbox: refbox.report() }
}

/// Longest the station blocks in one receive while it serves the RefBox.
const POLL: std::time::Duration = std::time::Duration::from_millis(10);

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;
    use touchline_agent::messages::RefereePhase;
    use touchline_net::referee::refbox::{Command, RefBoxCommand};
    use touchline_net::referee::refbox_link::{RefBoxClientParams, RefBoxServer};
    use touchline_net::team::{TeamMessage, TeamSocket};

    fn league() -> std::sync::Arc<touchline_agent::league::LeagueProfile> {
        crate::setup::Setup::load(None).unwrap().profile
    }

    /// Runs `f` every few ms until it says done, for up to 5 s (only long when broken).
    fn until(mut f: impl FnMut() -> bool) {
        let end = Instant::now() + Duration::from_secs(5);
        while !f() {
            assert!(Instant::now() < end, "timed out");
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    #[test]
    fn commands_reach_each_robot_with_its_own_penalty_and_world_states_reach_the_refbox() {
        let mut params = RefBoxParams::builtin();
        params.server.bind = "127.0.0.1:0".parse().unwrap();
        let mut server = RefBoxServer::bind(&params.server).unwrap();
        params.client = RefBoxClientParams { server: server.local_addr().unwrap(), ..params.client };
        let mut station = Station::bind("127.0.0.1:0".parse().unwrap(), league()).unwrap();
        let to = station.local_addr().unwrap();
        let mut robots = [
            TeamSocket::bind("127.0.0.1:0".parse().unwrap()).unwrap(),
            TeamSocket::bind("127.0.0.1:0".parse().unwrap()).unwrap(),
        ];
        for (i, r) in robots.iter_mut().enumerate() {
            let mut s = SharedState::default();
            s.robot.id = i as u8 + 1;
            r.send_shared(&s, &[to]).unwrap();
        }
        until(|| {
            station.drain();
            station.robot_addrs().len() == 2
        });
        let mut rs = RefBoxStation::new(&params, TeamColour::Cyan);
        until(|| {
            rs.tick(&mut station);
            server.poll();
            server.client_count() == 1
        });
        server.send(&RefBoxCommand::team(Command::YELLOW_CARD, "cyan").with_robot(2));
        server.send(&RefBoxCommand::both(Command::START));
        server.send(&RefBoxCommand::team(Command::GOAL, "nobody"));
        until(|| {
            rs.tick(&mut station);
            rs.report().commands_received == 3
        });
        let mut last = [None, None];
        for (i, r) in robots.iter_mut().enumerate() {
            while let Some(m) = r.recv_message(Duration::from_millis(200)) {
                if let TeamMessage::Referee(relay) = m.message {
                    assert_eq!(relay.robot, i as u8 + 1);
                    last[i] = Some(relay.signal);
                }
            }
        }
        let [one, two] = last.map(|s| s.expect("no relay"));
        assert_eq!((one.phase, one.penalized), (RefereePhase::Play, false));
        assert_eq!((two.phase, two.penalized), (RefereePhase::Play, true));
        until(|| {
            rs.tick(&mut station);
            server.poll().iter().any(|(_, w)| w.robots.len() == 2 && w.team_name == "cyan")
        });
        let report = rs.report();
        assert_eq!((report.commands_relayed, report.errors), (2, 1), "{report:?}");
        assert!(report.connected && report.worldstates_sent >= 1);
        assert_eq!(report.commands, vec!["YELLOW_CARD", "START", "GOAL"]);
    }
}
