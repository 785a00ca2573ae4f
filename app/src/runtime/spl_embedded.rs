//! Embedded SPL mode: with an SPL team set-up and no robots on the network,
//! the basestation hosts a simulated SPL match (five NAOs localizing by
//! look-around, `touchline_sim::matches::spl_match`) on a thread, in real
//! time. Each robot talks to the station as a real one would: its shared
//! state over loopback UDP within the league's 128 bytes, as often as its
//! message ration allows, and its line points in a detail. The station's
//! remote operation reaches them the same way (thesis §6.2.1, §6.2.4):
//! signed joint and slot commands, which each robot checks with the team
//! key before its remote takes them, and telemetry back while they are
//! remote-controlled. The operator's hand is simulated too: it moves a
//! robot's passive joints ([`SplEmbedded::push_joint`]).

use crate::gui::ViewSource;
use crate::remote::team_control::ControlCommand;
use crate::setup::TeamConfig;
use crate::station::log::StationLog;
use crate::station::view::StationView;
use crate::station::{RemoteCommand, Station};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use touchline_agent::detail::WorldModelDetail;
use touchline_agent::frames::{Pose2, Twist2};
use touchline_agent::humanoid::humanoid_controller::spl_shared_state;
use touchline_agent::humanoid::message_budget::{MessageBudgetParams, MessageRation};
use touchline_agent::league::LeagueProfile;
use touchline_agent::truth::TruthRobot;
use touchline_agent::worldstate::RobotId;
use touchline_agent::worldstate::{GoalColour, SharedState, TeamColour};
use touchline_net::team::{TeamMessage, TeamSocket};
use touchline_sim::GroundTruth;
use touchline_sim::matches::spl_match::{SplKit, SplMatch, SplMatchParams, SplRobot, Untimed};

/// What the hosted SPL match shows of itself, as its agents would share it.
pub fn shared_state(r: &SplRobot, time: f64, cycle: u32) -> SharedState {
    spl_shared_state(&r.agent, time, cycle, r.body.fallen(), 1.0, TeamColour::Cyan, GoalColour::Yellow)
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

/// A hosted robot's body as the simulator knows it (for tests and the operator's hand).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HostedBody {
    pub robot: RobotId,
    pub pose: Pose2,
    /// Robot frame.
    pub velocity: Twist2,
    pub angles: Vec<f64>,
    pub targets: Vec<f64>,
    pub stiffness: Vec<f64>,
}

/// A hand moving robot `robot`'s joint `joint` to `angle`, rad.
type Push = (RobotId, String, f64);

/// What the match thread shares with the station's side.
#[derive(Default)]
struct Shared {
    truth: Mutex<Option<GroundTruth>>,
    bodies: Mutex<Vec<HostedBody>>,
    pushes: Mutex<Vec<Push>>,
}

pub struct SplEmbedded {
    station: Station,
    shared: Arc<Shared>,
    joint_names: Vec<String>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl SplEmbedded {
    /// Starts the hosted match with `seed`; its robots send to a station on
    /// a free loopback port, and take only commands signed with `team`'s key.
    pub fn start(
        profile: Arc<LeagueProfile>,
        seed: u64,
        log: Option<StationLog>,
        team: &TeamConfig,
    ) -> anyhow::Result<Self> {
        let mut station = Station::bind("127.0.0.1:0".parse()?, profile.clone())?;
        station.serve_team(team);
        if let Some(log) = log {
            station = station.with_log(log);
        }
        let to = station.local_addr()?;
        let kit = SplKit::builtin(profile);
        let joint_names = kit.model.joints().iter().map(|j| j.name.clone()).collect();
        let game = SplMatch::new(kit, SplMatchParams::builtin(), seed)?;
        let sockets = (0..game.home().len())
            .map(|_| {
                let mut s = TeamSocket::bind("127.0.0.1:0".parse()?)?;
                s.set_verifier(team.command_verifier());
                Ok(s)
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let shared = Arc::new(Shared::default());
        let stop = Arc::new(AtomicBool::new(false));
        let (t, s) = (shared.clone(), stop.clone());
        let thread =
            std::thread::Builder::new().name("spl-match".into()).spawn(move || play(game, sockets, to, &t, &s))?;
        Ok(Self { station, shared, joint_names, stop, thread: Some(thread) })
    }

    /// A hand moves joint `joint` of robot `robot` to `angle` (rad, within
    /// its limits): a passive joint stays there, a stiff one returns.
    pub fn push_joint(&self, robot: RobotId, joint: &str, angle: f64) -> Result<(), String> {
        if !self.joint_names.iter().any(|n| n == joint) {
            return Err(format!("no joint {joint:?} on the simulated NAO"));
        }
        if !angle.is_finite() {
            return Err(format!("{joint}: the angle must be finite"));
        }
        let mut pushes = self.shared.pushes.lock().map_err(|_| "the hosted match stopped".to_string())?;
        pushes.push((robot, joint.to_string(), angle));
        Ok(())
    }

    /// The hosted robots' bodies as of the match thread's last round.
    pub fn bodies(&self) -> Vec<HostedBody> {
        self.shared.bodies.lock().map(|b| b.clone()).unwrap_or_default()
    }

    /// A handle that reads the bodies while the source is borrowed elsewhere (a GUI harness).
    pub fn body_watch(&self) -> BodyWatch {
        BodyWatch(self.shared.clone())
    }
}

/// Reads the hosted robots' bodies from another thread.
#[derive(Clone)]
pub struct BodyWatch(Arc<Shared>);

impl BodyWatch {
    pub fn bodies(&self) -> Vec<HostedBody> {
        self.0.bodies.lock().map(|b| b.clone()).unwrap_or_default()
    }
    pub fn body(&self, robot: RobotId) -> Option<HostedBody> {
        self.bodies().into_iter().find(|b| b.robot == robot)
    }
}

fn hosted(r: &SplRobot) -> HostedBody {
    let b = &r.body;
    HostedBody {
        robot: r.agent.id(),
        pose: b.pose(),
        velocity: b.velocity(),
        angles: b.joints().as_slice().to_vec(),
        targets: b.targets().to_vec(),
        stiffness: b.stiffness().to_vec(),
    }
}

/// Hands the station's remote commands to robot `r`'s remote, as its agent
/// would take them from its socket at agent time `t`.
fn take_commands(r: &mut SplRobot, socket: &mut TeamSocket, station: SocketAddr, t: f64) {
    while let Some(m) = socket.recv_message(Duration::ZERO) {
        // Only the own station's, and only for this robot (the socket checked the signature).
        if m.from != station {
            continue;
        }
        let id = r.agent.id();
        match m.message {
            TeamMessage::Joints(j) if j.robot == id => r.remote.joints_command(t, &j.command, r.body.joints()),
            TeamMessage::Cursor(c) if c.robot == id => r.remote.cursor_command(t, c.command, r.body.joints()),
            TeamMessage::SlotPlay(p) if p.robot() == id => {
                let current = r.body.joints().clone();
                // A refusal is counted by the remote and shows in its telemetry.
                let _ = r.remote.slot_play(t, p.request(), p.sequence(), &current);
            }
            _ => {}
        }
    }
}

/// Steps the match at wall-clock speed until told to stop.
fn play(mut game: SplMatch, mut sockets: Vec<TeamSocket>, to: SocketAddr, shared: &Shared, stop: &AtomicBool) {
    let budget = MessageBudgetParams::for_league(&game.kit.profile);
    let mut rations: Vec<MessageRation> = sockets.iter().map(|_| MessageRation::new(budget.clone())).collect();
    let team_size = sockets.len();
    let started = Instant::now();
    let mut cycle = 0u32;
    while !stop.load(Ordering::Relaxed) {
        let due = started.elapsed().as_secs_f64();
        let now = game.time();
        for (r, socket) in game.home_mut().iter_mut().zip(&mut sockets) {
            take_commands(r, socket, to, now);
        }
        let pushes = shared.pushes.lock().map(|mut p| std::mem::take(&mut *p)).unwrap_or_default();
        for (robot, joint, angle) in pushes {
            if let Some(r) = game.home_mut().iter_mut().find(|r| r.agent.id() == robot) {
                // Checked by push_joint: a known joint, a finite angle.
                let _ = r.body.push_joint(&joint, angle);
            }
        }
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
            for (r, socket) in game.home_mut().iter_mut().zip(&mut sockets) {
                if r.remote.telemetry_due(t) {
                    let _ = socket.send_humanoid_telemetry(&r.telemetry(t), &[to]);
                }
            }
        }
        if let Ok(mut slot) = shared.truth.lock() {
            *slot = Some(self::truth(&game));
        }
        if let Ok(mut bodies) = shared.bodies.lock() {
            *bodies = game.home().iter().map(hosted).collect();
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

impl ViewSource for SplEmbedded {
    fn snapshot(&mut self) -> StationView {
        self.station.drain();
        if let Ok(t) = self.shared.truth.lock() {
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

    fn log_images(&mut self, request: Option<crate::station::image_log::ImageLogRequest>) -> Result<(), String> {
        self.station.set_image_log(request);
        Ok(())
    }

    fn remote(&mut self, command: RemoteCommand) -> Result<(), String> {
        self.station.remote(command).map_err(|e| e.to_string())
    }

    fn push_joint(&mut self, robot: RobotId, joint: &str, angle: f64) -> Result<(), String> {
        SplEmbedded::push_joint(self, robot, joint, angle)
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
        Arc::new(LeagueProfile::from_toml(crate::runtime::match_run::BUILTIN_SPL_LEAGUE, "spl.toml").unwrap())
    }

    fn team() -> TeamConfig {
        crate::setup::Setup::load(None).unwrap().team
    }

    /// Waits until `done` holds (or fails after a long while); `done`
    /// takes the team's datagrams and may repeat commands, as the GUI does every frame.
    fn wait_for(source: &mut SplEmbedded, what: &str, mut done: impl FnMut(&mut SplEmbedded) -> bool) {
        let end = Instant::now() + Duration::from_secs(30);
        while !done(source) {
            assert!(Instant::now() < end, "{what}: never happened");
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    #[test]
    fn the_puppeteer_drives_a_hosted_robot_and_the_hand_moves_its_passive_joints() {
        use touchline_agent::humanoid::humanoid_remote::{JointsCommand, RemoteMode};
        use touchline_agent::humanoid::joint_control::JointSetpoint;
        use touchline_net::codec::JointsRequest;
        let mut source = SplEmbedded::start(spl(), 2, None, &team()).unwrap();
        wait_for(&mut source, "robot 2 heard", |s| s.snapshot().robots.contains_key(&2));
        let n = source.joint_names.len();
        let arm = source.joint_names.iter().position(|j| j == "LShoulderPitch").unwrap();
        let mut joints = vec![JointSetpoint::default(); n];
        // Beyond its limit and stiffness: the robot clamps both.
        joints[arm] = JointSetpoint { target: Some(5.0), stiffness: Some(1.5) };
        let command = move |motors: bool, joints: &[JointSetpoint]| {
            let command = JointsCommand { connected: true, motors, joints: joints.to_vec() };
            RemoteCommand::Joints(JointsRequest { robot: 2, command })
        };
        wait_for(&mut source, "the clamped target reached", |s| {
            s.remote(command(true, &joints)).unwrap();
            let driven = s.snapshot().humanoid.get(&2).is_some_and(|t| t.mode == RemoteMode::Puppeteer);
            let body = s.body_watch().body(2).unwrap_or_default();
            driven && body.angles.get(arm).is_some_and(|a| (a - 2.0857).abs() < 1e-3) && body.stiffness[arm] == 1.0
        });
        // Motors off: the hand moves the arm, and it stays there.
        wait_for(&mut source, "limp", |s| {
            s.remote(command(false, &[])).unwrap();
            s.snapshot();
            s.body_watch().body(2).is_some_and(|b| b.stiffness.iter().all(|x| *x == 0.0))
        });
        source.push_joint(2, "LShoulderPitch", -0.5).unwrap();
        wait_for(&mut source, "pushed", |s| {
            s.remote(command(false, &[])).unwrap();
            s.snapshot().humanoid.get(&2).is_some_and(|t| !t.motors && (t.joints[arm].angle + 0.5).abs() < 1e-6)
        });
        assert!(source.push_joint(2, "Tail", 0.0).is_err());
        assert!(source.push_joint(2, "HeadYaw", f64::NAN).is_err());
    }

    #[test]
    fn the_hosted_spl_match_reaches_the_station_within_128_bytes_with_line_points() {
        let mut source = SplEmbedded::start(spl(), 1, None, &team()).unwrap();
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
