//! The basestation's station (thesis §6.1): the receiving end of the team
//! network and what it keeps — the [`StationView`] every panel draws
//! ([`view`]), its recording ([`log`]), the SPL team-message budget
//! ([`team_message_meter`]), the league monitor's picture of both teams
//! ([`league_monitor`], fed by [`monitor_link`]) — and the load test that
//! measures it ([`load_test`]).
//!
//! The basestation's receiving end of the team network: it keeps the
//! [`StationView`] up to date and the figures `station --headless` reports.

pub mod camera_feed;
pub mod image_log;
pub mod league_monitor;
pub mod load_test;
pub mod log;
pub mod monitor_link;
pub mod numeric_fields;
pub mod report;
pub mod scrub_load;
pub mod team_message_meter;
pub mod view;

use crate::referee::manual::{ManualReferee, RefereeCall};
use crate::referee::spl::{SplReferee, SplRefereeError, is_unicast};
use crate::remote::team_control::{ControlCommand, TeamControl};
use crate::runtime::match_run::quantile;
use crate::station::log::{LogSummary, StationLog};
use crate::station::team_message_meter::TeamMessageMeter;
use crate::station::view::{RobotEntry, StationView};
pub use report::{RobotReport, StationReport};
use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};
use touchline_agent::humanoid::message_budget::MessageBudgetParams;
use touchline_agent::league::{League, LeagueProfile};
use touchline_agent::messages::RefereeSignal;
use touchline_agent::play::coach::CoachParams;
use touchline_agent::worldstate::TeamColour;
use touchline_agent::worldstate::{RobotId, TeamMate};
use touchline_net::codec::CoachMessage;
use touchline_net::codec::RefereeRelay;
use touchline_net::referee::gamecontroller_link::GameControllerParams;
use touchline_net::referee::refbox_link::RefBoxParams;
use touchline_net::referee::referee_signal::RelayError;
use touchline_net::team::{ReceivedMessage, TeamMessage, TeamSocket};
use touchline_sim::matches::team_match::coach_duties;

/// A humanoid remote-operation command for one robot (thesis §6.2.1, §6.2.4).
#[derive(Clone, Debug, PartialEq)]
pub enum RemoteCommand {
    Joints(touchline_net::codec::JointsRequest),
    SlotPlay(touchline_net::codec::SlotPlayRequest),
    /// The SPL cursor's walk and slot buttons (§6.2.4).
    Cursor(touchline_net::codec::CursorRequest),
    /// One image of a humanoid's camera, for the calibration panel (§6.2.2).
    Camera {
        robot: RobotId,
        camera: touchline_agent::humanoid::body_model::CameraId,
    },
}

impl RemoteCommand {
    pub fn robot(&self) -> RobotId {
        match self {
            RemoteCommand::Joints(j) => j.robot,
            RemoteCommand::SlotPlay(p) => p.robot(),
            RemoteCommand::Cursor(c) => c.robot,
            RemoteCommand::Camera { robot, .. } => *robot,
        }
    }
}

/// Why the station could not send a remote command.
#[derive(Debug, thiserror::Error)]
pub enum RemoteSendError {
    #[error("robot {0} has not been heard yet: there is no address to send to")]
    Unheard(RobotId),
    #[error("sending to robot {robot}: {source}")]
    Io { robot: RobotId, source: std::io::Error },
}

/// Why the station could not make a referee call.
#[derive(Debug, thiserror::Error)]
pub enum RefereeCallError {
    #[error(transparent)]
    RefBox(#[from] RelayError),
    #[error(transparent)]
    GameController(#[from] SplRefereeError),
    #[error("this is an {} game: its referee has no {} call", .station.name().to_uppercase(), .call.name().to_uppercase())]
    OtherLeague { call: League, station: League },
}

/// A robot silent for longer than this is left out of the coach's plan, ms.
const STALE_FOR_COACH_MS: f64 = 500.0;

/// Per robot: when it was last heard, and the worst silence so far.
#[derive(Clone, Copy, Debug)]
struct Heard {
    last: Instant,
    worst_gap: Duration,
}

pub struct Station {
    socket: TeamSocket,
    view: StationView,
    started: Instant,
    heard: BTreeMap<RobotId, Heard>,
    latencies_ms: Vec<f64>,
    first_pose: BTreeMap<RobotId, touchline_agent::frames::Pose2>,
    /// Where each robot sends from: where the coach's duties go.
    robot_addrs: BTreeMap<RobotId, SocketAddr>,
    coach: Option<CoachParams>,
    next_coach: Instant,
    control: TeamControl,
    setups_sent: u64,
    /// The operator's referee buttons, once one is pressed (MSL).
    referee: Option<ManualReferee>,
    /// The operator's GameController, once a button is pressed (SPL).
    spl: Option<SplReferee>,
    /// How the SPL GameController is set up, and our team's number and colour in it.
    spl_params: (GameControllerParams, Option<(u8, TeamColour)>),
    /// Robots' GameController ports given by configuration, instead of
    /// their host's listener port plus their number.
    gamecontroller_addrs: BTreeMap<RobotId, SocketAddr>,
    /// Everything received and sent, when logging.
    log: Option<StationLog>,
    /// The league monitor's sockets, with `--monitor`.
    league_monitor: Option<monitor_link::MonitorLink>,
    /// Camera images asked of humanoids, on a port of their own.
    camera: camera_feed::CameraFeed,
    /// The operator's request to log camera images.
    image_log: image_log::ImageLog,
}

impl Drop for Station {
    /// However the station ends (a window closed, a panic unwinding), a log
    /// still running is merged; a station that finished its log explicitly has none left.
    fn drop(&mut self) {
        if let Some(summary) = self.finish_log(None) {
            match (&summary.merged, &summary.last_error) {
                (Some(file), _) => eprintln!("match log written: {file}"),
                (None, Some(e)) => eprintln!("the match log was not merged: {e}"),
                (None, None) => {}
            }
        }
    }
}

/// The coach speaks as often as the robots share.
const COACH_PERIOD: Duration = Duration::from_millis(100);

impl Station {
    pub fn new(socket: TeamSocket, league: Arc<LeagueProfile>) -> Self {
        let spl_params = crate::referee::spl::gamecontroller_params(league.league);
        let mut view = StationView::empty(league);
        if view.league.league.is_humanoid() {
            let limit = MessageBudgetParams::for_league(&view.league).max_bytes;
            let budget = view
                .league
                .team_messages
                .budget
                .map_or(spl_params.game.message_budget, |b| u16::try_from(b).unwrap_or(u16::MAX));
            view.team_messages = Some(TeamMessageMeter::new(limit, budget));
        }
        // The camera feed listens where the team socket does.
        let camera_ip = socket.local_addr().map_or(std::net::Ipv4Addr::LOCALHOST.into(), |a| a.ip());
        Station {
            socket,
            view,
            started: Instant::now(),
            heard: BTreeMap::new(),
            latencies_ms: Vec::new(),
            first_pose: BTreeMap::new(),
            robot_addrs: BTreeMap::new(),
            coach: None,
            next_coach: Instant::now(),
            control: TeamControl::default(),
            setups_sent: 0,
            referee: None,
            spl: None,
            spl_params: (spl_params, None),
            gamecontroller_addrs: BTreeMap::new(),
            camera: camera_feed::CameraFeed::new(camera_ip),
            image_log: image_log::ImageLog::default(),
            log: None,
            league_monitor: None,
        }
    }

    /// In the SPL, the GameController the station runs: its parameters, and
    /// our team's GameController number and colour (else the parameters' first team, cyan).
    pub fn with_gamecontroller(mut self, params: GameControllerParams, team: Option<(u8, TeamColour)>) -> Self {
        if let Some(meter) = self.view.team_messages.as_mut() {
            meter.budget = params.game.message_budget;
        }
        self.spl_params = (params, team);
        self
    }

    /// Robot `robot`'s GameController port, from configuration; it then gets
    /// control packets whether heard or not. Only one host's unicast port.
    pub fn set_gamecontroller_addr(&mut self, robot: RobotId, addr: SocketAddr) -> Result<(), SplRefereeError> {
        if !is_unicast(addr) {
            return Err(SplRefereeError::NotUnicast(addr));
        }
        self.gamecontroller_addrs.insert(robot, addr);
        Ok(())
    }

    /// Logs everything the station receives and sends (thesis §6.1.1).
    pub fn with_log(mut self, log: StationLog) -> Self {
        self.log = Some(log);
        self
    }

    pub fn log(&self) -> Option<&StationLog> {
        self.log.as_ref()
    }

    pub fn log_mut(&mut self) -> Option<&mut StationLog> {
        self.log.as_mut()
    }

    /// The last hour the log holds, as an MCAP; why not, without a log.
    pub fn last_hour(&self) -> Result<Vec<u8>, String> {
        let log = self.log.as_ref().ok_or("this station keeps no log (started with --no-log?)")?;
        log.last_hour().map_err(|e| e.to_string())
    }

    /// A normal exit of a logging station: the segments merged into one file.
    pub fn finish_log(&mut self, to: Option<&std::path::Path>) -> Option<LogSummary> {
        self.log.take().map(|log| log.finish(to))
    }

    /// Runs the coach (§4.5.4) on what the robots send, and sends each robot its cover duty.
    pub fn with_coach(mut self, params: CoachParams) -> Self {
        self.coach = Some(params);
        self
    }

    /// Every coach period: cover duties from the latest shared states.
    fn run_coach(&mut self) {
        let Some(params) = &self.coach else { return };
        let now = Instant::now();
        if now < self.next_coach {
            return;
        }
        self.next_coach = now + COACH_PERIOD;
        let mates: Vec<TeamMate> = self
            .view
            .robots
            .values()
            .filter(|e| e.staleness_ms < STALE_FOR_COACH_MS)
            .map(|e| TeamMate { shared: e.shared.clone(), received_at: 0.0 })
            .collect();
        let assignments = coach_duties(params, &mates);
        let peers: Vec<SocketAddr> = self.robot_addrs.values().copied().collect();
        // A lost datagram is repaired by the next period's.
        let message = CoachMessage { assignments: assignments.clone() };
        if self.socket.send_coach(&message, &peers).is_ok()
            && let Some(log) = self.log.as_mut()
        {
            log.record_sent(&TeamMessage::Coach(message));
        }
        self.view.coach = assignments;
    }

    pub fn bind(addr: SocketAddr, league: Arc<LeagueProfile>) -> std::io::Result<Self> {
        sweep_stale_shared_memory();
        Ok(Self::new(TeamSocket::bind(addr)?, league))
    }

    /// A station on `addr` if some robot talks to it within `wait`: how the
    /// GUI decides between a live team and its own embedded match. `None`
    /// when nobody talks; the error when the port cannot be had.
    pub fn listen_for_team(
        addr: SocketAddr,
        league: Arc<LeagueProfile>,
        wait: Duration,
    ) -> std::io::Result<Option<Station>> {
        let mut station = Station::bind(addr, league)?;
        Ok(station.poll(wait).then_some(station))
    }

    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// Where robot `id` listens, before it is heard: a station that sends
    /// first (`touchline drive`) takes it from the team set-up.
    pub fn expect_robot(&mut self, id: RobotId, addr: SocketAddr) {
        self.robot_addrs.entry(id).or_insert(addr);
    }

    /// Every robot heard, and where it sends from.
    pub fn robot_addrs(&self) -> Vec<(RobotId, SocketAddr)> {
        self.robot_addrs.iter().map(|(&id, &a)| (id, a)).collect()
    }

    /// Relays a referee call to one robot.
    pub fn send_referee(&mut self, relay: &touchline_net::codec::RefereeRelay, to: SocketAddr) -> std::io::Result<()> {
        self.socket.send_referee(relay, to)?;
        if let Some(log) = self.log.as_mut() {
            log.record_sent(&TeamMessage::Referee(*relay));
        }
        Ok(())
    }

    /// Waits up to `timeout` for one datagram and takes it in; `false` if none came.
    pub fn poll(&mut self, timeout: Duration) -> bool {
        let got = match self.socket.recv_message(timeout) {
            Some(r) => {
                self.take(r);
                true
            }
            None => false,
        };
        self.poll_league_monitor();
        if let Some((robot, camera)) = self.image_log.due(Instant::now()) {
            // An unheard robot is asked again next period.
            let _ = self.remote(RemoteCommand::Camera { robot, camera });
        }
        for image in self.camera.poll() {
            if self.image_log.take(&image)
                && let Some(log) = self.log.as_mut()
            {
                log.record_image(&image);
            }
            self.view.camera_images.insert(image.robot, image);
        }
        if let Some(log) = self.log.as_mut() {
            log.tick();
        }
        got
    }

    /// Takes in everything already waiting, without blocking, and lets the
    /// coach and team control speak.
    pub fn drain(&mut self) {
        while self.poll(Duration::ZERO) {}
        self.run_coach();
        self.run_control();
        self.run_referee();
    }

    /// The operator's referee call: relayed to the robots at once, and
    /// repeated. A call of the other league's referee is refused.
    pub fn referee_call(&mut self, call: RefereeCall) -> Result<RefereeSignal, RefereeCallError> {
        let league = self.view.league.league;
        if call.league().is_humanoid() != league.is_humanoid() {
            return Err(RefereeCallError::OtherLeague { call: call.league(), station: league });
        }
        let signal = match call {
            RefereeCall::RefBox(c) => {
                self.referee.get_or_insert_with(|| ManualReferee::new(RefBoxParams::builtin())).call(c)?
            }
            RefereeCall::GameController(c) => {
                let spl = match self.spl.take() {
                    Some(spl) => spl,
                    None => match &self.spl_params {
                        (params, Some((number, colour))) => SplReferee::for_team(params, *number, *colour)?,
                        (params, None) => SplReferee::new(params)?,
                    },
                };
                let spl = self.spl.insert(spl);
                if let Some(meter) = &self.view.team_messages
                    && spl.calls.is_empty()
                {
                    // A GameController started mid-game still charges what was sent before.
                    for team in [TeamColour::Cyan, TeamColour::Magenta] {
                        spl.hear_team_messages(team, meter.team(team).heard);
                    }
                }
                spl.call(c).map_err(SplRefereeError::from)?
            }
        };
        self.run_referee();
        Ok(signal)
    }

    /// The operator's referee, once a button was pressed (MSL).
    pub fn manual_referee(&self) -> Option<&ManualReferee> {
        self.referee.as_ref()
    }

    /// The operator's GameController, once a button was pressed (SPL).
    pub fn spl_referee(&self) -> Option<&SplReferee> {
        self.spl.as_ref()
    }

    fn run_referee(&mut self) {
        self.run_gamecontroller();
        let Some(referee) = &mut self.referee else { return };
        self.view.referee = Some(referee.signal());
        if !referee.due(Instant::now()) {
            return;
        }
        let relays: Vec<(RefereeRelay, SocketAddr)> = self
            .robot_addrs
            .iter()
            .map(|(id, addr)| {
                let team = self.view.robots.get(id).map_or(TeamColour::Cyan, |e| e.shared.robot.team);
                (RefereeRelay { robot: *id, signal: referee.signal_for(team, *id) }, *addr)
            })
            .collect();
        for (relay, addr) in relays {
            // A lost datagram is repaired by the next period's.
            let _ = self.send_referee(&relay, addr);
        }
    }

    /// The SPL GameController: its packet to every robot's control port, at
    /// once after a call and then every period; what each robot reads from
    /// it is logged on the referee channel.
    fn run_gamecontroller(&mut self) {
        let Some(spl) = &mut self.spl else { return };
        spl.poll_returns();
        self.view.referee = Some(spl.signal());
        if !spl.due(Instant::now()) {
            return;
        }
        let mut robots: BTreeMap<RobotId, SocketAddr> =
            self.robot_addrs.iter().map(|(&id, from)| (id, spl.control_port(from.ip(), id))).collect();
        robots.extend(self.gamecontroller_addrs.iter().map(|(&id, &a)| (id, a)));
        let to: Vec<SocketAddr> = robots.values().copied().collect();
        // Every address is unicast (checked when configured, or a robot's own
        // host), and a lost datagram is repaired by the next period's.
        if spl.send(&to).is_err() {
            return;
        }
        let relays: Vec<RefereeRelay> = robots
            .keys()
            .map(|&id| {
                let team = self.view.robots.get(&id).map_or(TeamColour::Cyan, |e| e.shared.robot.team);
                RefereeRelay { robot: id, signal: spl.signal_for(team, id) }
            })
            .collect();
        if let Some(log) = self.log.as_mut() {
            for relay in relays {
                log.record_sent(&TeamMessage::Referee(relay));
            }
        }
    }

    /// Signs every command the station sends with the team key.
    pub fn set_signer(&mut self, signer: touchline_net::command_auth::CommandSigner) {
        self.socket.set_signer(signer);
    }

    /// Serves `team`: signs commands with its key, and takes the receive
    /// queue its network section asks for. Returns the queue the kernel
    /// granted; one smaller than asked for (its cap) is reported on stderr,
    /// since bursts may then be lost.
    pub fn serve_team(&mut self, team: &crate::setup::TeamConfig) -> Option<usize> {
        self.set_signer(team.command_signer());
        let bytes = team.network.station_receive_buffer?;
        match self.socket.set_receive_buffer(bytes) {
            Ok(granted) => {
                if granted < bytes {
                    eprintln!("station: receive queue {granted} bytes, {bytes} asked for (net.core.rmem_max caps it)");
                }
                Some(granted)
            }
            Err(e) => {
                eprintln!("station: cannot set the receive queue: {e}");
                None
            }
        }
    }

    /// Injects network faults into everything the station sends (`--netem`).
    pub fn set_netem(&mut self, faults: touchline_net::team::netem::NetemParams) {
        self.socket.set_netem(faults, 0);
    }

    /// The operator's team control: applied at once, repeated every second.
    pub fn command(&mut self, command: ControlCommand) {
        self.control.apply(command);
        self.view.control = self.control.clone();
        self.run_control();
    }

    pub fn control(&self) -> &TeamControl {
        &self.control
    }

    /// Sends a remote-operation command to its robot, signed like every
    /// command, and logs it.
    pub fn remote(&mut self, command: RemoteCommand) -> Result<(), RemoteSendError> {
        let robot = command.robot();
        let addr = *self.robot_addrs.get(&robot).ok_or(RemoteSendError::Unheard(robot))?;
        let (sent, message) = match command {
            RemoteCommand::Joints(j) => (self.socket.send_joints(&j, addr), TeamMessage::Joints(j)),
            RemoteCommand::SlotPlay(p) => (self.socket.send_slot_play(&p, addr), TeamMessage::SlotPlay(p)),
            RemoteCommand::Cursor(c) => (self.socket.send_cursor(&c, addr), TeamMessage::Cursor(c)),
            RemoteCommand::Camera { robot, camera } => {
                let request =
                    self.camera.request(robot, camera).map_err(|source| RemoteSendError::Io { robot, source })?;
                (self.socket.send_camera_request(&request, addr), TeamMessage::CameraRequest(request))
            }
        };
        sent.map_err(|source| RemoteSendError::Io { robot, source })?;
        if let Some(log) = self.log.as_mut() {
            log.record_sent(&message);
        }
        Ok(())
    }

    /// Starts, changes or stops logging camera images (the robot's-eye viewer's request).
    pub fn set_image_log(&mut self, request: Option<image_log::ImageLogRequest>) {
        self.image_log.set(request);
    }

    /// The image-logging request in force and the images logged under it.
    pub fn image_log(&self) -> (Option<image_log::ImageLogRequest>, u64) {
        (self.image_log.request(), self.image_log.logged)
    }

    /// Set-up datagrams sent so far.
    pub fn setups_sent(&self) -> u64 {
        self.setups_sent
    }

    fn run_control(&mut self) {
        if !self.control.due(Instant::now()) {
            return;
        }
        for (id, addr) in &self.robot_addrs {
            let Some(entry) = self.view.robots.get(id) else { continue };
            let setup = self.control.setup_for(&entry.shared.robot);
            // A lost datagram is repaired by the next repetition.
            if self.socket.send_setup(&setup, *addr).is_ok() {
                self.setups_sent += 1;
                if let Some(log) = self.log.as_mut() {
                    log.record_sent(&TeamMessage::Setup(setup));
                }
            }
        }
    }

    fn take(&mut self, r: ReceivedMessage) {
        if let Some(log) = self.log.as_mut()
            && matches!(
                r.message,
                TeamMessage::Shared(_)
                    | TeamMessage::Detail(_)
                    | TeamMessage::MslTelemetry(_)
                    | TeamMessage::HumanoidTelemetry(_)
            )
        {
            log.record(&r.message, r.received_unix_us.saturating_mul(1000), r.sent_unix_us.saturating_mul(1000));
        }
        let latency_ms = r.latency_us() as f64 / 1000.0;
        let state = match r.message {
            TeamMessage::Shared(state) => state,
            // Duties and referee calls go from the station to robots, never back.
            TeamMessage::Coach(_)
            | TeamMessage::Referee(_)
            | TeamMessage::Setup(_)
            | TeamMessage::Joints(_)
            | TeamMessage::SlotPlay(_)
            | TeamMessage::Cursor(_)
            | TeamMessage::CameraRequest(_) => return,
            TeamMessage::MslTelemetry(t) => {
                self.view.telemetry.insert(t.robot, t);
                return;
            }
            TeamMessage::HumanoidTelemetry(t) => {
                // Its socket is where the remote commands go.
                self.robot_addrs.insert(t.robot, r.from);
                self.view.humanoid.insert(t.robot, t);
                return;
            }
            TeamMessage::Detail(detail) => {
                // A detail only adds layers to a robot already heard from.
                if let Some(entry) = self.view.robots.get_mut(&detail.robot) {
                    entry.detail = Some(detail);
                }
                self.view.details += 1;
                return;
            }
        };
        if let Some(meter) = self.view.team_messages.as_mut() {
            let team = state.robot.team;
            meter.hear(team, r.bytes);
            if let Some(spl) = self.spl.as_mut() {
                spl.hear_team_messages(team, 1);
                meter.set_budget_left(team, spl.message_budget(team));
            }
        }
        let now = Instant::now();
        self.latencies_ms.push(latency_ms);
        let id = state.robot.id;
        self.robot_addrs.insert(id, r.from);
        self.first_pose.entry(id).or_insert(state.robot.pose);
        let heard = self.heard.entry(id).or_insert(Heard { last: now, worst_gap: Duration::ZERO });
        heard.worst_gap = heard.worst_gap.max(now - heard.last);
        heard.last = now;
        let entry = self.view.robots.entry(id).or_insert_with(|| RobotEntry {
            shared: state.clone(),
            messages: 0,
            staleness_ms: 0.0,
            latency_ms,
            detail: None,
        });
        entry.shared = state;
        entry.messages += 1;
        entry.latency_ms = latency_ms;
        entry.staleness_ms = 0.0;
        self.view.messages += 1;
    }

    /// The current picture, with staleness brought up to now.
    pub fn view(&mut self) -> &StationView {
        let now = Instant::now();
        for (id, entry) in self.view.robots.iter_mut() {
            if let Some(h) = self.heard.get(id) {
                entry.staleness_ms = (now - h.last).as_secs_f64() * 1000.0;
            }
        }
        let stats = self.socket.stats();
        self.view.decode_errors = stats.decode_errors;
        self.view.time = (now - self.started).as_secs_f64();
        if let Some(m) = self.view.league_monitor.as_mut() {
            m.mark_shown(monitor_link::unix_now_s());
        }
        &self.view
    }

    pub fn view_mut(&mut self) -> &mut StationView {
        &mut self.view
    }

    /// The figures of `station --headless --json`.
    pub fn report(&mut self) -> StationReport {
        let now = Instant::now();
        let view = self.view().clone();
        let max_staleness =
            self.heard.values().map(|h| h.worst_gap.max(now - h.last)).max().map_or(0.0, |d| d.as_secs_f64() * 1000.0);
        StationReport {
            seconds: view.time,
            robots_heard: view.robots.keys().copied().collect(),
            messages: view.messages,
            details: view.details,
            decode_errors: view.decode_errors,
            auth_rejects: 0,
            max_staleness_ms: max_staleness,
            latency_ms_p50: quantile(&self.latencies_ms, 0.5),
            latency_ms_p99: quantile(&self.latencies_ms, 0.99),
            log: None,
            per_robot: view
                .robots
                .iter()
                .map(|(id, e)| {
                    let pose = |p: &touchline_agent::frames::Pose2| [p.position.x, p.position.y, p.heading];
                    let first = self.first_pose.get(id).map_or([0.0; 3], pose);
                    (
                        id.to_string(),
                        RobotReport {
                            messages: e.messages,
                            last_cycle: e.shared.cycle,
                            first_pose: first,
                            last_pose: pose(&e.shared.robot.pose),
                            max_staleness_ms: self
                                .heard
                                .get(id)
                                .map_or(0.0, |h| h.worst_gap.max(now - h.last).as_secs_f64() * 1000.0),
                        },
                    )
                })
                .collect(),
        }
    }
}

/// When a headless run of `seconds` ends; `None` (never) for an infinite one.
pub fn headless_end(seconds: f64) -> Option<Instant> {
    Duration::try_from_secs_f64(seconds.max(0.0)).ok().and_then(|d| Instant::now().checked_add(d))
}

/// Set by SIGTERM or SIGINT once [`stop_on_termination`] has run.
static TERMINATION: std::sync::OnceLock<Arc<std::sync::atomic::AtomicBool>> = std::sync::OnceLock::new();

/// Lets SIGTERM and SIGINT end a station (headless, or its window) as a
/// normal exit does, reporting and merging its log, instead of killing it.
/// A second signal ends it at once, for a shutdown that hangs.
pub fn stop_on_termination() -> std::io::Result<()> {
    if TERMINATION.get().is_some() {
        return Ok(());
    }
    let flag = Arc::new(std::sync::atomic::AtomicBool::new(false));
    // An embedded match's iceoryx2 would otherwise replace these handlers later.
    if touchline_net::rtdb::install_signal_handlers() {
        flag.store(true, std::sync::atomic::Ordering::Relaxed);
    }
    for signal in [signal_hook::consts::SIGTERM, signal_hook::consts::SIGINT] {
        signal_hook::flag::register_conditional_shutdown(signal, 128 + signal, flag.clone())?;
        signal_hook::flag::register(signal, flag.clone())?;
    }
    let _ = TERMINATION.set(flag);
    Ok(())
}

/// Whether SIGTERM or SIGINT came since [`stop_on_termination`].
pub fn termination_requested() -> bool {
    TERMINATION.get().is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed))
}

/// Once per process, before its first station: removes what embedded
/// matches of killed processes left in shared memory, and says so.
fn sweep_stale_shared_memory() {
    static SWEPT: std::sync::Once = std::sync::Once::new();
    SWEPT.call_once(|| {
        let swept = touchline_net::rtdb::remove_stale_embedded_domains();
        if swept.removed > 0 {
            eprintln!(
                "removed {} shared-memory files left by the embedded matches of ended processes {:?}",
                swept.removed, swept.pids
            );
        }
        if swept.failed > 0 {
            eprintln!("could not remove {} shared-memory files of ended processes", swept.failed);
        }
    });
}

/// The wait left before `end` (`None` once it has come, or once the process
/// was told to terminate), at most `poll`.
pub fn headless_wait(end: Option<Instant>, poll: Duration) -> Option<Duration> {
    if termination_requested() {
        return None;
    }
    match end {
        None => Some(poll),
        Some(end) => end.checked_duration_since(Instant::now()).filter(|d| !d.is_zero()).map(|d| d.min(poll)),
    }
}

/// Listens for `seconds` (for ever when infinite) and reports.
pub fn run_headless(station: &mut Station, seconds: f64) -> StationReport {
    let end = headless_end(seconds);
    while let Some(wait) = headless_wait(end, POLL) {
        station.poll(wait);
    }
    station.report()
}

/// Longest a headless station blocks in one receive.
const POLL: Duration = Duration::from_millis(50);

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::worldstate::SharedState;

    fn league() -> Arc<LeagueProfile> {
        crate::setup::Setup::load(None).unwrap().profile
    }

    /// A loopback address nobody listens on right now.
    fn free_addr() -> SocketAddr {
        TeamSocket::bind("127.0.0.1:0".parse().unwrap()).unwrap().local_addr().unwrap()
    }

    #[test]
    fn a_talking_robot_makes_the_station_live() {
        let addr = free_addr();
        let stop = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let robot = {
            let stop = stop.clone();
            std::thread::spawn(move || {
                let mut socket = TeamSocket::bind("127.0.0.1:0".parse().unwrap()).unwrap();
                while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                    socket.send_shared(&SharedState::default(), &[addr]).unwrap();
                    std::thread::sleep(Duration::from_millis(20));
                }
            })
        };
        let live = Station::listen_for_team(addr, league(), Duration::from_secs(2)).unwrap();
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
        robot.join().unwrap();
        assert!(live.is_some());
    }

    #[test]
    fn an_endless_headless_run_has_no_end_and_a_spent_one_stops() {
        assert_eq!(headless_end(f64::INFINITY), None);
        assert_eq!(headless_wait(None, POLL), Some(POLL));
        assert_eq!(headless_wait(headless_end(0.0), POLL), None);
        let w = headless_wait(headless_end(10.0), POLL).unwrap();
        assert!(w <= POLL && !w.is_zero());
    }

    #[test]
    fn silence_means_no_live_team() {
        assert!(Station::listen_for_team(free_addr(), league(), Duration::from_millis(200)).unwrap().is_none());
    }

    #[test]
    fn counts_robots_messages_and_garbage() {
        let mut station = Station::bind("127.0.0.1:0".parse().unwrap(), league()).unwrap();
        let to = station.local_addr().unwrap();
        let mut robot = TeamSocket::bind("127.0.0.1:0".parse().unwrap()).unwrap();
        for id in [2u8, 3] {
            let mut s = SharedState::default();
            s.robot.id = id;
            robot.send_shared(&s, &[to]).unwrap();
        }
        robot.send_raw(b"not a datagram", to).unwrap();
        let report = run_headless(&mut station, 0.3);
        assert_eq!(report.robots_heard, vec![2, 3]);
        assert_eq!(report.messages, 2);
        assert_eq!(report.decode_errors, 1);
        assert!(report.latency_ms_p99 >= 0.0);
    }

    #[test]
    fn team_control_goes_to_each_robot_heard_and_keeps_the_rest_of_its_set_up() {
        use touchline_agent::worldstate::{GoalColour, Role};
        let mut station = Station::bind("127.0.0.1:0".parse().unwrap(), league()).unwrap();
        let to = station.local_addr().unwrap();
        let mut robot = TeamSocket::bind("127.0.0.1:0".parse().unwrap()).unwrap();
        let mut s = SharedState::default();
        s.robot.id = 4;
        s.robot.flags.running = true;
        robot.send_shared(&s, &[to]).unwrap();
        let end = Instant::now() + Duration::from_secs(5);
        while station.robot_addrs().is_empty() {
            assert!(Instant::now() < end, "the robot was never heard");
            station.poll(Duration::from_millis(50));
        }
        // Silent until the operator sets something.
        station.drain();
        assert_eq!(station.setups_sent(), 0);
        station.command(ControlCommand::ForcedRole { robot: 4, role: Some(Role::Goalie) });
        let setup = loop {
            match robot.recv_message(Duration::from_secs(2)).map(|m| m.message) {
                Some(TeamMessage::Setup(setup)) => break setup,
                Some(_) => continue,
                None => panic!("no set-up arrived"),
            }
        };
        assert_eq!(setup.robot, 4);
        assert_eq!(setup.forced_role, Some(Role::Goalie));
        // What the operator did not touch is what the robot says.
        assert!(setup.running);
        assert_eq!(setup.goal, GoalColour::Yellow);
        assert!(!station.control().taken(&s.robot));
    }

    #[test]
    fn in_the_spl_team_messages_are_counted_and_charged_to_the_teams_budget() {
        use crate::referee::spl::SplCall;
        use touchline_net::referee::gamecontroller::State;
        use touchline_net::referee::gamecontroller_link::{GameControllerListener, ListenerParams};
        let spl = Arc::new(LeagueProfile { league: League::Spl, ..(*league()).clone() });
        let mut station = Station::bind("127.0.0.1:0".parse().unwrap(), spl).unwrap();
        let to = station.local_addr().unwrap();
        let mut robot = TeamSocket::bind("127.0.0.1:0".parse().unwrap()).unwrap();
        let mut s = SharedState::default();
        s.robot.id = 2;
        let heard = |station: &mut Station, n: u64| {
            let end = Instant::now() + Duration::from_secs(5);
            while station.view().team_messages.as_ref().unwrap().team(TeamColour::Cyan).heard < n {
                assert!(Instant::now() < end, "only some messages were heard");
                station.poll(Duration::from_millis(20));
            }
        };
        let first = robot.send_shared_within(&s, &[to], 128).unwrap();
        robot.send_shared_within(&s, &[to], 128).unwrap();
        heard(&mut station, 2);
        let meter = station.view().team_messages.clone().unwrap();
        assert_eq!(meter.team(TeamColour::Cyan).largest_bytes, first);
        assert_eq!(meter.team(TeamColour::Magenta).heard, 0);
        let full = GameControllerParams::builtin().game.message_budget;
        // The GameController, started later, charges the two already sent, then each one heard.
        let mut listener =
            GameControllerListener::bind(&ListenerParams { bind: "127.0.0.1:0".parse().unwrap(), max_per_poll: 64 })
                .unwrap();
        station.set_gamecontroller_addr(2, listener.local_addr().unwrap()).unwrap();
        station.referee_call(RefereeCall::spl(SplCall::State(State::READY))).unwrap();
        robot.send_shared_within(&s, &[to], 128).unwrap();
        heard(&mut station, 3);
        let number = station.spl_referee().unwrap().team_number(TeamColour::Cyan);
        let meter = station.view().team_messages.clone().unwrap();
        assert_eq!(meter.team(TeamColour::Cyan).budget_left, Some(full - 3));
        let end = Instant::now() + Duration::from_secs(5);
        loop {
            station.drain();
            let packets = listener.poll();
            let ours = |p: &touchline_net::referee::gamecontroller::ControlPacket| {
                p.teams.iter().find(|t| t.team_number == number).map(|t| t.message_budget)
            };
            if packets.iter().any(|p| ours(p) == Some(full - 3)) {
                break;
            }
            assert!(Instant::now() < end, "no packet told the robots their budget");
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    #[test]
    fn an_msl_station_keeps_no_team_message_budget() {
        let mut station = Station::bind("127.0.0.1:0".parse().unwrap(), league()).unwrap();
        assert!(station.view().team_messages.is_none());
    }

    #[test]
    fn in_the_spl_the_buttons_reach_each_robot_as_gamecontroller_packets() {
        use crate::referee::spl::SplCall;
        use touchline_net::referee::gamecontroller::{Penalty, State};
        use touchline_net::referee::gamecontroller_link::{GameControllerListener, ListenerParams};
        use touchline_net::referee::referee_signal::spl_penalty;
        let spl = Arc::new(LeagueProfile { league: League::Spl, ..(*league()).clone() });
        let mut station = Station::bind("127.0.0.1:0".parse().unwrap(), spl).unwrap();
        let to = station.local_addr().unwrap();
        let mut robot = TeamSocket::bind("127.0.0.1:0".parse().unwrap()).unwrap();
        let mut s = SharedState::default();
        s.robot.id = 3;
        robot.send_shared(&s, &[to]).unwrap();
        let end = Instant::now() + Duration::from_secs(5);
        while station.robot_addrs().is_empty() {
            assert!(Instant::now() < end, "the robot was never heard");
            station.poll(Duration::from_millis(50));
        }
        let mut listener =
            GameControllerListener::bind(&ListenerParams { bind: "127.0.0.1:0".parse().unwrap(), max_per_poll: 64 })
                .unwrap();
        station.set_gamecontroller_addr(3, listener.local_addr().unwrap()).unwrap();
        assert!(station.set_gamecontroller_addr(4, "255.255.255.255:3842".parse().unwrap()).is_err());
        // The MSL RefBox's calls are not this game's.
        let e = station.referee_call(RefereeCall::both(touchline_net::referee::refbox::Command::START)).unwrap_err();
        assert!(e.to_string().contains("SPL"), "{e}");
        station.referee_call(RefereeCall::spl(SplCall::State(State::PLAYING))).unwrap();
        let pushing = SplCall::Penalise { team: TeamColour::Cyan, robot: 3, penalty: Penalty::PLAYER_PUSHING };
        station.referee_call(RefereeCall::spl(pushing)).unwrap();
        let number = station.spl_referee().unwrap().team_number(TeamColour::Cyan);
        let mut wait_for =
            |what: &str, done: &dyn Fn(&touchline_net::referee::gamecontroller::ControlPacket) -> bool| {
                let end = Instant::now() + Duration::from_secs(5);
                loop {
                    station.drain();
                    if let Some(p) = listener.poll().into_iter().find(|p| done(p)) {
                        return p;
                    }
                    assert!(Instant::now() < end, "no packet with {what} arrived");
                    std::thread::sleep(Duration::from_millis(20));
                }
            };
        let p = wait_for("robot 3 pushing", &|p| {
            p.state == State::PLAYING && spl_penalty(p, number, 3) == Some(Penalty::PLAYER_PUSHING)
        });
        // Robot 3 alone is off: its team mates and the other team play.
        assert_eq!(spl_penalty(&p, number, 2), None);
        assert!(p.teams.iter().filter(|t| t.team_number != number).all(|t| t.players[2].penalty == Penalty::NONE));
        let first = p.packet_number;
        // Repeated while nothing changes, with the packet number moving on.
        wait_for("a repetition", &|p| p.packet_number != first && p.state == State::PLAYING);
        station.referee_call(RefereeCall::spl(SplCall::Unpenalise { team: TeamColour::Cyan, robot: 3 })).unwrap();
        station.referee_call(RefereeCall::spl(SplCall::State(State::FINISHED))).unwrap();
        let end = Instant::now() + Duration::from_secs(5);
        loop {
            station.drain();
            if listener.poll().iter().any(|p| p.state == State::FINISHED && spl_penalty(p, number, 3).is_none()) {
                break;
            }
            assert!(Instant::now() < end, "the unpenalised robot never heard the end");
            std::thread::sleep(Duration::from_millis(20));
        }
        assert_eq!(station.view().referee.map(|r| r.phase), Some(touchline_agent::messages::RefereePhase::Stop));
    }
}
