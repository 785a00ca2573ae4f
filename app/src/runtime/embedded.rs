//! Embedded mode: when no robot is reachable, the basestation hosts the
//! simulator and the home team's agents itself, on threads, over the same
//! transports as separate processes (local RTDB and loopback UDP), so a
//! first run shows a live match.

use crate::gui::ViewSource;
use crate::referee::manual::RefereeCall;
use crate::referee::refbox_station::RefBoxStation;
use crate::remote::team_control::ControlCommand;
use crate::runtime::{SimReferee, SimWatch, StationCall, StopWhen, TeamLinks, run_agent, run_sim_with};
use crate::setup::Setup;
use crate::station::Station;
use crate::station::log::StationLog;
use crate::station::view::StationView;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use touchline_agent::messages::RefereeSignal;
use touchline_agent::msl::agent::Agent;
use touchline_net::codec::RefereeRelay;
use touchline_net::team::{TeamMessage, TeamSocket};
use touchline_sim::Simulator;

/// The robot number of a relay meant for the whole team.
const ALL_ROBOTS: u8 = 0;

pub struct EmbeddedMatch {
    station: Station,
    /// The operator's referee call, for the hosted simulator to obey.
    call: Arc<Mutex<Option<StationCall>>>,
    watch: Arc<Mutex<SimWatch>>,
    stop: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
    domain: String,
    /// The hosted referee's call last written to the log.
    logged_referee: Option<RefereeSignal>,
}

/// Any free loopback port.
const EPHEMERAL: &str = "127.0.0.1:0";

impl EmbeddedMatch {
    /// Starts the simulator and one agent per configured robot. Every socket
    /// is bound to a free loopback port first, so nothing clashes with a real
    /// team on the league ports.
    pub fn start(setup: &Setup, seed: u64) -> anyhow::Result<Self> {
        Self::start_with_log(setup, seed, None)
    }

    /// As [`Self::start`], recording the station's traffic, and the hosted
    /// referee's calls, into `log`.
    pub fn start_with_log(setup: &Setup, seed: u64, log: Option<StationLog>) -> anyhow::Result<Self> {
        let any: SocketAddr = EPHEMERAL.parse()?;
        let mut station = Station::bind(any, setup.profile.clone())?;
        station.serve_team(&setup.team);
        if let Some(log) = log {
            station = station.with_log(log);
        }
        let station_addr = station.local_addr()?;
        let mut sockets = Vec::new();
        for &id in &setup.team.robots {
            let mut s = TeamSocket::bind(any)?;
            s.set_verifier(setup.team.command_verifier());
            let addr = s.local_addr()?;
            sockets.push((id, s, addr));
        }
        let domain = touchline_net::rtdb::embedded_domain(std::process::id(), seed);
        let stop = Arc::new(AtomicBool::new(false));
        let watch = Arc::new(Mutex::new(SimWatch::default()));
        let mut threads = Vec::new();
        let when = StopWhen { after: None, flag: Some(stop.clone()) };
        let call = Arc::new(Mutex::new(None));
        {
            let sim = Simulator::new(setup.profile.clone(), setup.sim.clone(), seed);
            let (domain, robots, when, watch) =
                (domain.clone(), setup.team.robots.clone(), when.clone(), watch.clone());
            let referee = SimReferee::Station(call.clone());
            threads.push(std::thread::Builder::new().name("sim".into()).spawn(move || {
                if let Err(e) = run_sim_with(sim, &domain, &robots, when, Some(watch), referee) {
                    eprintln!("embedded simulator stopped: {e}");
                }
            })?);
        }
        let addrs: Vec<SocketAddr> = sockets.iter().map(|(_, _, a)| *a).collect();
        for (id, socket, own) in sockets {
            let mut peers = vec![station_addr];
            peers.extend(addrs.iter().copied().filter(|a| *a != own));
            let agent = Agent::new(id, setup.profile.clone(), setup.agent.clone(), setup.robot_config());
            let (domain, when) = (domain.clone(), when.clone());
            threads.push(std::thread::Builder::new().name(format!("agent-{id}")).spawn(move || {
                if let Err(e) = run_agent(agent, &domain, TeamLinks { socket, peers, station: station_addr }, when) {
                    eprintln!("embedded agent {id} stopped: {e}");
                }
            })?);
        }
        Ok(EmbeddedMatch { station, call, watch, stop, threads, domain, logged_referee: None })
    }
}

impl EmbeddedMatch {
    /// The hosted station, for tools that speak to the robots through it
    /// (the headless cursor).
    pub fn station_mut(&mut self) -> &mut Station {
        &mut self.station
    }
}

impl ViewSource for EmbeddedMatch {
    fn snapshot(&mut self) -> StationView {
        self.station.drain();
        // The simulator's view of the world, which a real station never has.
        if let Ok(w) = self.watch.lock()
            && w.truth.time > 0.0
        {
            let view = self.station.view_mut();
            view.truth = Some(w.truth.clone());
            view.referee = Some(w.referee);
            // The hosted referee is what a RefBox is to a live station: its
            // calls (and so the goals) belong in the log.
            if self.logged_referee != Some(w.referee)
                && let Some(log) = self.station.log_mut()
            {
                log.record_sent(&TeamMessage::Referee(RefereeRelay { robot: ALL_ROBOTS, signal: w.referee }));
                self.logged_referee = Some(w.referee);
            }
        }
        self.station.view_mut().source = "embedded simulated match".into();
        self.station.view().clone()
    }

    fn command(&mut self, command: ControlCommand) {
        self.station.command(command);
    }

    fn last_hour(&mut self) -> Result<Vec<u8>, String> {
        self.station.last_hour()
    }

    fn log_images(&mut self, request: Option<crate::station::image_log::ImageLogRequest>) -> Result<(), String> {
        self.station.set_image_log(request);
        Ok(())
    }

    fn remote(&mut self, command: crate::station::RemoteCommand) -> Result<(), String> {
        self.station.remote(command).map_err(|e| e.to_string())
    }

    fn referee(&mut self, call: RefereeCall) -> Result<(), String> {
        self.station.referee_call(call).map_err(|e| e.to_string())?;
        // The hosted world obeys the same call as the robots.
        if let (Some(referee), Ok(mut slot)) = (self.station.manual_referee(), self.call.lock()) {
            *slot = Some(StationCall { signal: referee.signal(), sent_off: referee.sent_off().to_vec() });
        }
        Ok(())
    }
}

impl Drop for EmbeddedMatch {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
        // Every node of the domain is gone now; iceoryx2 keeps one counter file on purpose.
        let _ = touchline_net::rtdb::remove_domain_files(&self.domain);
    }
}

/// A station fed by real robots on the team network, and by the MSL RefBox
/// when it is connected to one.
pub struct LiveStation {
    pub station: Station,
    pub refbox: Option<RefBoxStation>,
}

impl ViewSource for LiveStation {
    fn snapshot(&mut self) -> StationView {
        self.station.drain();
        if let Some(link) = &mut self.refbox {
            link.tick(&mut self.station);
            // The call as the robots hear it, for the operator.
            self.station.view_mut().referee = Some(link.signal());
        }
        let source = match (&self.refbox, self.station.local_addr()) {
            (Some(_), Ok(addr)) => format!("live team on {addr}, RefBox"),
            (None, Ok(addr)) => format!("live team on {addr}"),
            (_, Err(_)) => "live team".to_string(),
        };
        self.station.view_mut().source = source;
        self.station.view().clone()
    }

    fn command(&mut self, command: ControlCommand) {
        self.station.command(command);
    }

    fn log_images(&mut self, request: Option<crate::station::image_log::ImageLogRequest>) -> Result<(), String> {
        self.station.set_image_log(request);
        Ok(())
    }

    fn remote(&mut self, command: crate::station::RemoteCommand) -> Result<(), String> {
        self.station.remote(command).map_err(|e| e.to_string())
    }

    fn referee(&mut self, call: RefereeCall) -> Result<(), String> {
        if self.refbox.is_some() {
            return Err("the RefBox calls this game".into());
        }
        self.station.referee_call(call).map(|_| ()).map_err(|e| e.to_string())
    }

    fn last_hour(&mut self) -> Result<Vec<u8>, String> {
        self.station.last_hour()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, Instant};
    use touchline_agent::messages::RefereePhase;
    use touchline_net::referee::refbox::{Command, RefBoxCommand};
    use touchline_net::referee::refbox_link::{RefBoxClientParams, RefBoxParams, RefBoxServer};

    #[test]
    fn the_live_station_shows_the_refbox_call_it_relays() {
        let setup = Setup::load(None).unwrap();
        let mut params = RefBoxParams::builtin();
        params.server.bind = "127.0.0.1:0".parse().unwrap();
        let mut server = RefBoxServer::bind(&params.server).unwrap();
        params.client = RefBoxClientParams { server: server.local_addr().unwrap(), ..params.client };
        let station = Station::bind("127.0.0.1:0".parse().unwrap(), setup.profile.clone()).unwrap();
        let refbox = Some(RefBoxStation::new(&params, setup.team.team));
        let mut live = LiveStation { station, refbox };
        let end = Instant::now() + Duration::from_secs(5);
        let wait_for = |live: &mut LiveStation, server: &mut RefBoxServer, done: &dyn Fn(&StationView) -> bool| loop {
            let view = live.snapshot();
            server.poll();
            if done(&view) {
                return view;
            }
            assert!(Instant::now() < end, "timed out");
            std::thread::sleep(Duration::from_millis(5));
        };
        let before = wait_for(&mut live, &mut server, &|_| true);
        assert_eq!(before.referee.map(|r| r.phase), Some(RefereePhase::Stop));
        while server.client_count() == 0 {
            wait_for(&mut live, &mut server, &|_| true);
        }
        server.send(&RefBoxCommand::both(Command::START));
        let view = wait_for(&mut live, &mut server, &|v| v.referee.is_some_and(|r| r.phase == RefereePhase::Play));
        assert_eq!(view.referee.unwrap().phase, RefereePhase::Play);
    }
}
