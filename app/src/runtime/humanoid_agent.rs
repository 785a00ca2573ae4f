//! `touchline agent --league spl`: one humanoid agent as its own process
//! (issue 21), between its body and the team network. Each body frame is
//! one cycle of [`HumanoidController`] (the SPL agent's 10 ms cycle and the
//! station's remote over it), then the localizer's step, timed apart as the
//! thesis' separate localizer process would be. The body is the simulator's
//! over the local RTDB, or a NAO V6's LoLA (`--body lola[:PATH]`), whose
//! every frame is answered at once.
//!
//! The team network works as for MSL: shared states to the team and the
//! station within the league's size and message budget, the line points in
//! a detail, telemetry while the station drives; team control, the
//! GameController (or the station's relay of it), the puppeteer, the cursor
//! and slot behaviours from the station, signed. Bad input from LoLA puts
//! the robot in the safe state and the link reconnects.

use crate::referee::gamecontroller_agent::{GameControllerAgent, GameControllerReport};
use crate::runtime::agent_heartbeat::{AgentHeartbeat, HeartbeatReport};
use crate::runtime::cpu_clock::thread_cpu_ns;
use crate::runtime::match_run::quantile;
use crate::runtime::{CommandReport, StopWhen, TeamLinks, TeamMessageReport};
use serde::Serialize;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use touchline_agent::detail::WorldModelDetail;
use touchline_agent::humanoid::body_model::BodyModel;
use touchline_agent::humanoid::humanoid_controller::{HumanoidController, HumanoidSetup, spl_team_mate};
use touchline_agent::humanoid::humanoid_io::HumanoidCommand;
use touchline_agent::humanoid::message_budget::{MessageBudgetParams, MessageRation};
use touchline_agent::humanoid::spl_agent::SplShared;
use touchline_agent::humanoid::spl_localizer::{LocalizationRequest, LocalizationResult, SplLocalizer};
use touchline_agent::messages::{RefereePhase, RefereeSignal};
use touchline_agent::worldstate::{TeamColour, TeamMate, record_team_mate};
use touchline_net::codec::ALL_ROBOTS;
use touchline_net::lola::humanoid_frames::{frame_from_lola, lola_from_command};
use touchline_net::lola::{LolaActuators, LolaJointMap, LolaLink, LolaLinkError, LolaLinkParams};
use touchline_net::rtdb::HumanoidAgentLink;
use touchline_net::team::TeamMessage;

/// Where the agent's body is.
#[derive(Clone, Debug, PartialEq)]
pub enum HumanoidBody {
    /// The simulator's (or a body process's) humanoid services on the local RTDB.
    Rtdb,
    /// A NAO V6's LoLA socket.
    Lola { path: PathBuf, params: LolaLinkParams },
}

/// How the agent holds a robot over LoLA, which has no walk engine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LolaHold {
    /// Stiffness of the joints held where they stand, 0…1.
    pub hold_stiffness: f32,
    /// Torso roll or pitch beyond which the robot has fallen, rad.
    pub fallen_angle: f64,
}

/// The LoLA side of the agent's run.
#[derive(Clone, Debug, Default, Serialize)]
pub struct LolaAgentReport {
    pub socket: PathBuf,
    pub frames: u64,
    /// Frames answered with an actuator frame.
    pub answered: u64,
    /// From a sensor frame's arrival to its answer written, µs.
    pub answer_us_p50: f64,
    pub answer_us_p99: f64,
    pub answer_us_max: f64,
    /// Frames decoded behind a newer one and so not cycled on.
    pub skipped: u64,
    pub decode_errors: u64,
    pub framing_errors: u64,
    pub reconnects: u64,
    pub disconnects: u64,
    /// Safe states sent after bad input.
    pub safe_states_sent: u64,
    /// The newest error, in words.
    pub last_error: Option<String>,
}

#[derive(Debug, Serialize)]
pub struct HumanoidAgentReport {
    pub robot: u8,
    pub league: String,
    pub body: &'static str,
    pub cycles: u64,
    /// The agent's cycle (the controller, without the localizer), wall and CPU time, µs.
    pub cycle_us_p50: f64,
    pub cycle_us_p99: f64,
    pub cycle_us_max: f64,
    pub cycle_cpu_us_p99: f64,
    /// The localizer's runs (on their own thread), µs.
    pub localizer_runs: usize,
    pub localizer_us_p50: f64,
    pub localizer_us_max: f64,
    pub cycle_errors: u64,
    /// Cycles the agent's own step failed in (the robot then stood).
    pub agent_errors: u64,
    pub shared_sent: u64,
    pub team_messages_received: u64,
    pub team_decode_errors: u64,
    pub longest_without_body_ms: f64,
    pub interrupted: bool,
    pub setups_taken: u64,
    pub joints_taken: u64,
    pub cursor_taken: u64,
    pub slots_taken: u64,
    pub telemetry_sent: u64,
    /// Camera images asked for, and their chunks sent back (a LoLA body has no camera).
    pub camera_requests: u64,
    pub camera_chunks_sent: u64,
    pub look_arounds: usize,
    pub mode: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamecontroller: Option<GameControllerReport>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub commands: Option<CommandReport>,
    pub team_messages: TeamMessageReport,
    pub heartbeat: HeartbeatReport,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lola: Option<LolaAgentReport>,
}

/// How often the agent looks for a new frame on the RTDB.
const AGENT_POLL: Duration = Duration::from_millis(1);
/// Camera requests whose images are still forwarded (the station asks a few a second).
const CAMERA_REPLIES_KEPT: usize = 8;
/// A relayed referee call older than this gives way to the body's own.
const RELAY_TIMEOUT: Duration = Duration::from_secs(1);

enum Body {
    Rtdb(HumanoidAgentLink),
    Lola {
        link: Box<LolaLink>,
        map: LolaJointMap,
        hold: LolaHold,
        /// The safe state's stiffness, from the link's parameters.
        safe: f32,
        report: LolaAgentReport,
        answers: Vec<f64>,
    },
}

/// The localizer process of the thesis (§5.2.3) as a thread: requests in,
/// results with their compute time (µs) out. It ends when the agent drops it.
struct LocalizerThread {
    requests: std::sync::mpsc::Sender<LocalizationRequest>,
    results: std::sync::mpsc::Receiver<(LocalizationResult, f64)>,
}

impl LocalizerThread {
    fn spawn(worker: SplLocalizer) -> std::io::Result<Self> {
        let (requests, inbox) = std::sync::mpsc::channel::<LocalizationRequest>();
        let (outbox, results) = std::sync::mpsc::channel();
        std::thread::Builder::new().name("localizer".into()).spawn(move || {
            for request in inbox {
                let t0 = Instant::now();
                let result = worker.localize(&request);
                if outbox.send((result, t0.elapsed().as_secs_f64() * 1e6)).is_err() {
                    break;
                }
            }
        })?;
        Ok(Self { requests, results })
    }
}

/// What one run of the agent needs besides its controller.
pub struct HumanoidAgentRun {
    pub domain: String,
    pub team: TeamColour,
    pub model: BodyModel,
    pub body: HumanoidBody,
    pub hold: LolaHold,
    pub budget: MessageBudgetParams,
    pub league: String,
}

/// Runs `controller` until `stop`.
pub fn run_humanoid_agent(
    mut controller: HumanoidController,
    run: HumanoidAgentRun,
    mut team: TeamLinks,
    stop: StopWhen,
    mut gamecontroller: Option<GameControllerAgent>,
) -> anyhow::Result<HumanoidAgentReport> {
    let id = controller.id();
    let mut body = match &run.body {
        HumanoidBody::Rtdb => Body::Rtdb(HumanoidAgentLink::open(&run.domain, run.team, id)?),
        HumanoidBody::Lola { path, params } => Body::Lola {
            link: Box::new(LolaLink::new(path, params.clone())),
            map: LolaJointMap::new(&run.model)?,
            hold: run.hold,
            safe: params.safe_stiffness,
            report: LolaAgentReport { socket: path.clone(), ..LolaAgentReport::default() },
            answers: Vec::new(),
        },
    };
    let heartbeat_params = crate::runtime::monitor_params::MonitorParams::builtin().agent;
    let mut heart = AgentHeartbeat::open(&run.domain, run.team, id, &heartbeat_params)?;
    let localizer = LocalizerThread::spawn(controller.localizer_worker())?;
    let started = Instant::now();
    let mut ration = MessageRation::new(gamecontroller.as_ref().map_or(run.budget.clone(), |g| g.message_budget()));
    let verifies = team.socket.command_rejections().is_some();
    let mut inbox: Vec<TeamMate> = Vec::new();
    let mut relayed: Option<(RefereeSignal, Instant)> = None;
    let mut operator: Option<std::net::SocketAddr> = None;
    let (mut cycle_us, mut cycle_cpu_us, mut localizer_us) = (Vec::new(), Vec::new(), Vec::new());
    let (mut shared_sent, mut setups, mut joints_taken, mut cursor_taken, mut slots_taken, mut telemetry_sent) =
        (0u64, 0u64, 0u64, 0u64, 0u64, 0u64);
    let (mut cycle_errors, mut largest, mut cycle) = (0u64, 0usize, 0u32);
    let mut last_frame_at: Option<Instant> = None;
    let mut last_time = 0.0;
    let mut longest_without_body = Duration::ZERO;
    let mut ball_seen_at: Option<f64> = None;
    let mut interrupted = false;
    let mut camera_replies: std::collections::BTreeMap<u32, std::net::SocketAddr> = Default::default();
    let (mut camera_requests, mut camera_chunks_sent) = (0u64, 0u64);
    while !stop.due(started) {
        // Agent time between frames: the last frame's, moved on by the wall clock.
        let now = last_time + last_frame_at.map_or(0.0, |t| t.elapsed().as_secs_f64());
        let mut immediate: Option<HumanoidCommand> = None;
        while let Some(m) = team.socket.recv_message(Duration::ZERO) {
            let from_station = m.from == team.station;
            match m.message {
                TeamMessage::Shared(state) if state.robot.id != id => record_team_mate(&mut inbox, state, now),
                TeamMessage::Setup(s) if from_station && (s.robot == id || s.robot == ALL_ROBOTS) => {
                    controller.configure(HumanoidSetup { team: s.team, goal: s.goal, running: s.running });
                    setups += 1;
                }
                // Commands: only signed ones reach here when the socket has the key.
                TeamMessage::Joints(j) if j.robot == id && verifies => {
                    controller.joints_command(now, &j.command);
                    joints_taken += 1;
                }
                TeamMessage::SlotPlay(p) if p.robot() == id && verifies => {
                    // A refusal is counted by the remote and shows in its telemetry.
                    let _ = controller.slot_play(now, p.request(), p.sequence());
                    slots_taken += 1;
                }
                TeamMessage::Cursor(c) if c.robot == id && verifies => {
                    if !from_station {
                        operator = Some(m.from);
                    }
                    immediate = Some(controller.cursor_command(now, c.command, m.sent_unix_us));
                    cursor_taken += 1;
                }
                TeamMessage::Referee(r) if from_station && r.robot == id => relayed = Some((r.signal, Instant::now())),
                // A camera image, for the calibration panel: the chunks go to the asking port.
                TeamMessage::CameraRequest(r) if r.robot == id && verifies => {
                    controller.request_camera(r.camera, r.request);
                    camera_replies.insert(r.request, std::net::SocketAddr::new(m.from.ip(), r.reply_port));
                    camera_requests += 1;
                }
                _ => {}
            }
        }
        let gc_signal = gamecontroller.as_mut().and_then(GameControllerAgent::poll);
        let relay = relayed.filter(|(_, at)| at.elapsed() <= RELAY_TIMEOUT).map(|(s, _)| s);
        let referee = gc_signal.or(relay);
        // The cursor's orders go to the body at once, not at the next frame.
        if let (Some(c), Body::Rtdb(link)) = (&immediate, &body) {
            link.publish_command(c)?;
        }
        let frame = match &mut body {
            Body::Rtdb(link) => {
                let frame = link.latest_sensors()?;
                for chunk in link.take_camera_chunks() {
                    if let Some(&to) = camera_replies.get(&chunk.request) {
                        let bytes =
                            touchline_net::codec::encode_camera_chunk(&chunk, touchline_net::team::unix_now_us());
                        if team.socket.send_raw(&bytes, to).is_ok() {
                            camera_chunks_sent += 1;
                        }
                    }
                }
                // Only the newest few requests are still answered.
                while camera_replies.len() > CAMERA_REPLIES_KEPT {
                    camera_replies.pop_first();
                }
                frame
            }
            Body::Lola { link, map, hold, report, .. } => match link.receive(AGENT_POLL) {
                Ok(Some(s)) => {
                    let t = started.elapsed().as_secs_f64();
                    report.frames += 1;
                    Some(frame_from_lola(map, &run.model, (id, run.team), t, &s, hold.fallen_angle))
                }
                Ok(None) => None,
                Err(LolaLinkError::NotConnected { retry_in, .. }) => {
                    // No LoLA yet: wait for it rather than spin.
                    std::thread::sleep(retry_in.min(AGENT_POLL));
                    None
                }
                Err(e) => {
                    // Bad input: the robot goes soft, and the link reconnects if it closed.
                    report.last_error = Some(e.to_string());
                    if link.send_safe().is_ok() {
                        report.safe_states_sent += 1;
                    }
                    None
                }
            },
        };
        if let Some(mut frame) = frame {
            let arrived = Instant::now();
            heart.frame(arrived);
            if let Some(t) = last_frame_at {
                longest_without_body = longest_without_body.max(arrived - t);
            }
            last_frame_at = Some(arrived);
            last_time = frame.time;
            if let Some(s) = referee {
                frame.penalised = s.penalized;
            }
            let teammates: Vec<SplShared> = inbox.iter().map(spl_team_mate).collect();
            let (wall0, cpu0) = (Instant::now(), thread_cpu_ns());
            let mut command = match controller.cycle(&frame, &teammates, referee.map(|s| s.penalized)) {
                Ok(c) => c,
                Err(_) => {
                    cycle_errors += 1;
                    HumanoidCommand::safe(id)
                }
            };
            // Not playing (initial, ready, set, finished): stand where it is.
            if referee.is_some_and(|s| s.phase != RefereePhase::Play) && command.joints.is_none() {
                command.walk = touchline_agent::motion::walk_primitives::WalkCommand::STAND;
            }
            cycle_us.push(wall0.elapsed().as_secs_f64() * 1e6);
            cycle_cpu_us.push(thread_cpu_ns().saturating_sub(cpu0) as f64 / 1e3);
            match &mut body {
                Body::Rtdb(link) => link.publish_command(&command)?,
                Body::Lola { link, map, hold, safe, report, answers } => {
                    // The frame just taken is the one measured.
                    let a = match link.last() {
                        Some(measured) => {
                            lola_from_command(map, &run.model, &command, measured, (*safe, hold.hold_stiffness))
                        }
                        None => LolaActuators::safe(None, *safe),
                    };
                    match link.send(&a) {
                        Ok(()) => {
                            report.answered += 1;
                            answers.push(arrived.elapsed().as_secs_f64() * 1e6);
                        }
                        Err(e) => report.last_error = Some(e.to_string()),
                    }
                }
            }
            // The localizer runs on its own thread, as the thesis' own process.
            if let Some(request) = controller.poll_localizer() {
                let _ = localizer.requests.send(request);
            }
            while let Ok((result, took_us)) = localizer.results.try_recv() {
                controller.deliver_localization(result);
                localizer_us.push(took_us);
            }
            cycle = cycle.wrapping_add(1);
            let share = controller.shared_state(frame.time, cycle, frame.fallen, frame.battery);
            if share.ball.visible {
                ball_seen_at = Some(frame.time);
            }
            let budget = gamecontroller.as_ref().and_then(GameControllerAgent::budget);
            let team_size = budget.as_ref().map_or(1, |(_, n)| *n);
            if ration.take(frame.time, budget.as_ref().map(|(b, _)| b), team_size) {
                let limit = ration.params().max_bytes;
                if let Ok(bytes) = team.socket.send_shared_within(&share, &team.peers, limit) {
                    largest = largest.max(bytes);
                    shared_sent += 1;
                }
                let detail = WorldModelDetail {
                    robot: id,
                    agent_time: frame.time,
                    line_points: controller.agent().line_points().to_vec(),
                    ..WorldModelDetail::default()
                };
                // A lost datagram is the network's business.
                let _ = team.socket.send_detail(&detail, &[team.station]);
            }
            if let Some(gc) = gamecontroller.as_mut() {
                gc.count_cycle(&referee.unwrap_or_default());
                let ball_age = ball_seen_at.map_or(-1.0, |t| (frame.time - t) as f32);
                gc.tick_return(started.elapsed().as_secs_f64(), &share, frame.fallen, ball_age);
            }
            if controller.telemetry_due(frame.time) {
                let t = controller.telemetry(&frame);
                let mut to = vec![team.station];
                to.extend(operator);
                if team.socket.send_humanoid_telemetry(&t, &to).is_ok() {
                    telemetry_sent += 1;
                }
            } else if controller.remote().mode() == Default::default() {
                operator = None;
            }
        }
        // Every iteration, body or not: the monitor's sign of life.
        heart.beat(Instant::now(), Some(controller.agent().pose()))?;
        let signalled = match &body {
            Body::Rtdb(link) => link.wait(AGENT_POLL).is_err(),
            // LoLA's receive waited already.
            Body::Lola { .. } => touchline_net::rtdb::poll_shutdown(),
        };
        if signalled {
            interrupted = true;
            break;
        }
    }
    // Leaving: the body goes soft rather than keeping the last order.
    match &mut body {
        Body::Rtdb(link) => {
            let _ = link.publish_command(&HumanoidCommand::safe(id));
        }
        Body::Lola { link, .. } => {
            let _ = link.send_safe();
        }
    }
    let stats = team.socket.stats();
    let lola = match body {
        Body::Lola { link, mut report, answers, .. } => {
            let c = link.counters();
            report.skipped = c.skipped;
            report.decode_errors = c.decode_errors_total();
            report.framing_errors = c.framing_errors;
            report.reconnects = c.reconnects;
            report.disconnects = c.disconnects;
            report.answer_us_p50 = quantile(&answers, 0.5);
            report.answer_us_p99 = quantile(&answers, 0.99);
            report.answer_us_max = answers.iter().copied().fold(0.0, f64::max);
            Some(report)
        }
        Body::Rtdb(_) => None,
    };
    Ok(HumanoidAgentReport {
        robot: id,
        league: run.league,
        body: match run.body {
            HumanoidBody::Rtdb => "rtdb",
            HumanoidBody::Lola { .. } => "lola",
        },
        cycles: cycle_us.len() as u64,
        cycle_us_p50: quantile(&cycle_us, 0.5),
        cycle_us_p99: quantile(&cycle_us, 0.99),
        cycle_us_max: cycle_us.iter().copied().fold(0.0, f64::max),
        cycle_cpu_us_p99: quantile(&cycle_cpu_us, 0.99),
        localizer_runs: localizer_us.len(),
        localizer_us_p50: quantile(&localizer_us, 0.5),
        localizer_us_max: localizer_us.iter().copied().fold(0.0, f64::max),
        cycle_errors,
        agent_errors: controller.errors(),
        shared_sent,
        team_messages_received: stats.received,
        team_decode_errors: stats.decode_errors,
        longest_without_body_ms: longest_without_body.as_secs_f64() * 1000.0,
        interrupted,
        setups_taken: setups,
        joints_taken,
        cursor_taken,
        slots_taken,
        telemetry_sent,
        camera_requests,
        camera_chunks_sent,
        look_arounds: controller.agent().look_arounds(),
        mode: format!("{:?}", controller.agent().mode()),
        gamecontroller: gamecontroller.as_ref().map(GameControllerAgent::report),
        commands: CommandReport::of(&team.socket),
        team_messages: TeamMessageReport {
            withheld: ration.withheld(),
            largest_bytes: largest,
            limit_bytes: ration.params().max_bytes,
        },
        heartbeat: heart.report(),
        lola,
    })
}
