//! Embedded SPL mode: with an SPL team set-up and no robots on the network,
//! the basestation hosts a simulated SPL match (five NAOs localizing by
//! look-around, `touchline_agent::sim::spl_match`) on a thread, in real
//! time. Each robot talks to the station as a real one would: its shared
//! state over loopback UDP within the league's 128 bytes, as often as its
//! message ration allows, and its line points in a detail.

use crate::gui::ViewSource;
use crate::station::Station;
use crate::station_log::StationLog;
use crate::station_view::StationView;
use crate::team_control::ControlCommand;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use touchline_agent::detail::WorldModelDetail;
use touchline_agent::league::LeagueProfile;
use touchline_agent::message_budget::{MessageBudgetParams, MessageRation};
use touchline_agent::sim::GroundTruth;
use touchline_agent::sim::spl_match::{SplKit, SplMatch, SplMatchParams, SplRobot, Untimed};
use touchline_agent::sim::truth::TruthRobot;
use touchline_agent::spl_agent::SplMode;
use touchline_agent::worldstate::{
    BallRecord, Behaviour, GoalColour, RobotFlags, RobotRecord, Role, SharedState, TeamColour,
};
use touchline_net::team::TeamSocket;

/// What the hosted SPL match shows of itself, as its agents would share it.
pub fn shared_state(r: &SplRobot, time: f64, cycle: u32) -> SharedState {
    let a = &r.agent;
    let mode = a.mode();
    let pose = a.pose();
    let ball = a.ball();
    SharedState {
        robot: RobotRecord {
            id: a.id(),
            role: match mode {
                SplMode::Striker => Role::Striker,
                SplMode::Supporter => Role::Midfielder,
                SplMode::Penalised => Role::Penalized,
                SplMode::Fallen | SplMode::LookingAround | SplMode::WaitingForLocalizer => Role::None,
            },
            behaviour: match mode {
                SplMode::Striker => Behaviour::MoveToBall,
                _ => Behaviour::Stop,
            },
            team: TeamColour::Cyan,
            goal: GoalColour::Yellow,
            pose,
            flags: RobotFlags {
                running: true,
                fallen: r.body.fallen(),
                lost: matches!(mode, SplMode::LookingAround | SplMode::WaitingForLocalizer),
                ..RobotFlags::default()
            },
            battery: 1.0,
            localization_quality: a.quality() as f32,
            ..RobotRecord::default()
        },
        ball: BallRecord {
            position: ball.unwrap_or_default(),
            relative: ball.map(|b| pose.to_robot(b)).unwrap_or_default(),
            visible: ball.is_some(),
            ..BallRecord::default()
        },
        obstacles: Vec::new(),
        agent_time: time,
        cycle,
        coordination: Default::default(),
    }
}

/// The station's layer of one robot's line points.
pub fn detail(r: &SplRobot, time: f64) -> WorldModelDetail {
    WorldModelDetail {
        robot: r.agent.id(),
        agent_time: time,
        line_points: r.agent.line_points().to_vec(),
        ball_measurements: Vec::new(),
        obstacles: Vec::new(),
        trajectory: Vec::new(),
        crossing: None,
    }
}

fn truth(m: &SplMatch) -> GroundTruth {
    let robots = m
        .home()
        .iter()
        .map(|r| TruthRobot {
            team: TeamColour::Cyan,
            id: r.agent.id(),
            pose: r.body.pose(),
            velocity: Default::default(),
        })
        .chain(m.away_poses().into_iter().enumerate().map(|(k, pose)| TruthRobot {
            team: TeamColour::Magenta,
            id: k as u8 + 1,
            pose,
            velocity: Default::default(),
        }))
        .collect();
    GroundTruth { time: m.time(), robots, ball: m.ball(), ..GroundTruth::default() }
}

pub struct SplEmbedded {
    station: Station,
    truth: Arc<Mutex<Option<GroundTruth>>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl SplEmbedded {
    /// Starts the hosted match with `seed`; its robots send to a station on a free loopback port.
    pub fn start(profile: Arc<LeagueProfile>, seed: u64, log: Option<StationLog>) -> anyhow::Result<Self> {
        let mut station = Station::bind("127.0.0.1:0".parse()?, profile.clone())?;
        if let Some(log) = log {
            station = station.with_log(log);
        }
        let to = station.local_addr()?;
        let kit = SplKit::builtin(profile);
        let game = SplMatch::new(kit, SplMatchParams::builtin(), seed)?;
        let sockets = (0..game.home().len())
            .map(|_| TeamSocket::bind("127.0.0.1:0".parse()?).map_err(anyhow::Error::from))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let truth = Arc::new(Mutex::new(None));
        let stop = Arc::new(AtomicBool::new(false));
        let (t, s) = (truth.clone(), stop.clone());
        let thread =
            std::thread::Builder::new().name("spl-match".into()).spawn(move || play(game, sockets, to, &t, &s))?;
        Ok(Self { station, truth, stop, thread: Some(thread) })
    }
}

/// Steps the match at wall-clock speed until told to stop.
fn play(
    mut game: SplMatch,
    mut sockets: Vec<TeamSocket>,
    to: SocketAddr,
    truth: &Mutex<Option<GroundTruth>>,
    stop: &AtomicBool,
) {
    let budget = MessageBudgetParams::builtin();
    let mut rations: Vec<MessageRation> = sockets.iter().map(|_| MessageRation::new(budget.clone())).collect();
    let team_size = sockets.len();
    let started = Instant::now();
    let mut cycle = 0u32;
    while !stop.load(Ordering::Relaxed) {
        let due = started.elapsed().as_secs_f64();
        while game.time() < due {
            game.step(&mut Untimed);
            cycle = cycle.wrapping_add(1);
            let t = game.time();
            for ((r, socket), ration) in game.home().iter().zip(&mut sockets).zip(&mut rations) {
                // No GameController in the lab: only the shortest period holds.
                if ration.take(t, None, team_size) {
                    // A lost datagram is the network's business.
                    let _ = socket.send_shared_within(&shared_state(r, t, cycle), &[to], budget.max_bytes);
                    let _ = socket.send_detail(&detail(r, t), &[to]);
                }
            }
        }
        if let Ok(mut slot) = truth.lock() {
            *slot = Some(self::truth(&game));
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

impl ViewSource for SplEmbedded {
    fn snapshot(&mut self) -> StationView {
        self.station.drain();
        if let Ok(t) = self.truth.lock() {
            self.station.view_mut().truth = t.clone();
        }
        self.station.view_mut().source = "embedded simulated SPL match".into();
        self.station.view().clone()
    }

    fn command(&mut self, command: ControlCommand) {
        // The hosted humanoids take no team control yet; the station still records it.
        self.station.command(command);
    }

    fn last_hour(&mut self) -> Result<Vec<u8>, String> {
        self.station.last_hour()
    }
}

impl Drop for SplEmbedded {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spl() -> Arc<LeagueProfile> {
        Arc::new(LeagueProfile::from_toml(crate::match_run::BUILTIN_SPL_LEAGUE, "spl.toml").unwrap())
    }

    #[test]
    fn the_hosted_spl_match_reaches_the_station_within_128_bytes_with_line_points() {
        let mut source = SplEmbedded::start(spl(), 1, None).unwrap();
        let end = Instant::now() + Duration::from_secs(30);
        loop {
            let view = source.snapshot();
            let with_points =
                view.robots.values().filter(|e| e.detail.as_ref().is_some_and(|d| !d.line_points.is_empty()));
            if view.robots.len() == 5 && with_points.count() >= 1 && view.truth.is_some() {
                let meter = view.team_messages.expect("an SPL station counts team messages");
                let cyan = meter.team(TeamColour::Cyan);
                assert!(cyan.heard >= 5 && cyan.largest_bytes <= 128 && cyan.oversize == 0, "{cyan:?}");
                assert_eq!(view.league.field.length, spl().field.length);
                break;
            }
            assert!(
                Instant::now() < end,
                "the hosted SPL robots never all reached the station: {:?}",
                view.robots.keys()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}
