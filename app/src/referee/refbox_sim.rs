//! The simulator as a RefBox client: the MSL referee's whistle acts on the
//! simulated world itself (thesis §3.2.1.5; the world takes the external
//! call through [`Simulator::set_external_referee`]), so that a match under
//! a real or simulated RefBox stops, restarts and scores as it says.

use serde::Serialize;
use touchline_agent::messages::RefereeSignal;
use touchline_net::referee::refbox_link::{RefBoxClient, RefBoxParams};
use touchline_net::referee::referee_signal::RefBoxRelay;
use touchline_sim::Simulator;

/// The `refbox` figures of `sim --json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SimRefBoxReport {
    pub connected: bool,
    pub commands_received: u64,
    pub commands_applied: u64,
    pub errors: u64,
    pub last_error: Option<String>,
    /// What `--netem` did to the link, when it was on.
    pub netem: Option<touchline_net::referee::refbox_link::RefBoxNetemStats>,
}

pub struct SimRefBox {
    client: RefBoxClient,
    relay: RefBoxRelay,
    applied: u64,
    refused: u64,
    last_refusal: Option<String>,
}

impl SimRefBox {
    pub fn new(params: &RefBoxParams) -> Self {
        Self {
            client: RefBoxClient::new(&params.client),
            relay: RefBoxRelay::new(params.teams.clone()),
            applied: 0,
            refused: 0,
            last_refusal: None,
        }
    }

    /// Faults on the RefBox link (`sim --netem`), the simulator's only
    /// network connection.
    pub fn set_netem(&mut self, faults: touchline_net::team::netem::NetemParams, seed: u64) {
        self.client.set_netem(faults, seed);
    }

    /// Takes the RefBox's commands and returns the call now. Until the
    /// RefBox speaks the call is a stop: nobody plays before the whistle.
    pub fn poll(&mut self) -> RefereeSignal {
        for c in self.client.poll() {
            match self.relay.apply(&c) {
                Ok(_) => self.applied += 1,
                Err(e) => {
                    self.refused += 1;
                    self.last_refusal = Some(e.to_string());
                }
            }
        }
        self.relay.signal()
    }

    /// Takes the commands and hands the call to the world.
    pub fn apply_to(&mut self, sim: &mut Simulator) {
        let signal = self.poll();
        sim.set_external_referee(Some(signal));
        sim.set_external_penalties(self.relay.sent_off());
    }

    pub fn report(&self) -> SimRefBoxReport {
        let s = self.client.stats();
        SimRefBoxReport {
            connected: s.connected,
            commands_received: s.commands,
            commands_applied: self.applied,
            errors: s.frame_errors + s.parse_errors + self.refused,
            last_error: self.last_refusal.clone().or(s.last_error),
            netem: self.client.netem_stats(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};
    use touchline_agent::messages::RefereePhase;
    use touchline_net::referee::refbox::{Command, RefBoxCommand};
    use touchline_net::referee::refbox_link::{RefBoxClientParams, RefBoxServer};
    use touchline_sim::world::simulator::HOME_TEAM;

    #[test]
    fn the_refbox_calls_the_simulated_game() {
        let setup = crate::setup::Setup::load(None).unwrap();
        let mut params = RefBoxParams::builtin();
        params.server.bind = "127.0.0.1:0".parse().unwrap();
        let mut server = RefBoxServer::bind(&params.server).unwrap();
        params.client = RefBoxClientParams { server: server.local_addr().unwrap(), ..params.client };
        let mut sim = Simulator::new(setup.profile.clone(), setup.sim.clone(), 1);
        let mut refbox = SimRefBox::new(&params);
        refbox.apply_to(&mut sim);
        // Before the whistle: stopped, whatever the built-in referee wanted.
        assert_eq!(sim.referee_signal().phase, RefereePhase::Stop);
        let end = Instant::now() + Duration::from_secs(5);
        while server.client_count() == 0 {
            assert!(Instant::now() < end, "no connection");
            refbox.poll();
            server.poll();
            std::thread::sleep(Duration::from_millis(5));
        }
        server.send(&RefBoxCommand::team(Command::GOAL, "magenta"));
        server.send(&RefBoxCommand::both(Command::START));
        while refbox.report().commands_received < 2 {
            assert!(Instant::now() < end, "commands lost");
            refbox.apply_to(&mut sim);
            std::thread::sleep(Duration::from_millis(5));
        }
        for _ in 0..100 {
            sim.step();
        }
        let s = sim.referee_signal();
        assert_eq!((s.phase, s.score_magenta), (RefereePhase::Play, 1));
        assert_eq!(refbox.report().commands_applied, 2);
        // Repair: the robot is carried off the field until the referee lets it back.
        let off_field = |sim: &Simulator| {
            let i = sim.robot_index(HOME_TEAM, 3).unwrap();
            sim.robots()[i].pose.position.y.abs() > sim.profile.half_width()
        };
        assert!(!off_field(&sim));
        for (command, received) in [(Command::REPAIR, 3), (Command::REPAIR_END, 4)] {
            server.send(&RefBoxCommand::team(command, "cyan").with_robot(3));
            while refbox.report().commands_received < received {
                assert!(Instant::now() < end, "commands lost");
                refbox.apply_to(&mut sim);
                std::thread::sleep(Duration::from_millis(5));
            }
            sim.step();
            let penalized = sim.sense(HOME_TEAM, 3).unwrap().referee.penalized;
            assert_eq!(
                (off_field(&sim), penalized),
                (command == Command::REPAIR, command == Command::REPAIR),
                "{command:?}"
            );
        }
    }
}
