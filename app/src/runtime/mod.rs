//! The robot-side processes and the loops that run them: the agent and the
//! simulator in real time (here), the monitor that supervises the agents
//! (thesis §3.2.1.2: [`monitor`], [`monitor_params`], [`agent_heartbeat`]),
//! the embedded MSL and SPL matches the basestation hosts ([`embedded`],
//! [`spl_embedded`]), `touchline match` as fast as it runs ([`match_run`]),
//! what they measure with ([`body_stop`], [`cpu_clock`]), a long run's
//! progress line ([`progress`]), and the humanoid's simulator and agent as
//! their own processes ([`humanoid_sim`], [`humanoid_agent`]).
//!
//! The real-time loops of the robot-side processes: the simulator serving
//! bodies over the local RTDB, and an agent between its body and the team
//! network. `touchline sim` and `touchline agent` run one each; embedded
//! mode runs them on threads over the same transports.

pub mod agent_heartbeat;
pub mod body_stop;
pub mod cpu_clock;
pub mod deferred;
pub mod embedded;
pub mod humanoid_agent;
pub mod humanoid_sim;
pub mod match_run;
pub mod monitor;
pub mod monitor_params;
pub mod progress;
pub mod spl_embedded;

use crate::runtime::match_run::quantile;
use serde::Serialize;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use touchline_agent::humanoid::message_budget::MessageRation;
use touchline_agent::messages::CursorApplied;
use touchline_agent::msl::agent::{Agent, CursorOrder, CycleInput, RobotConfig};
use touchline_agent::play::coach::CoverAssignment;
use touchline_agent::worldstate::{RobotId, TeamMate, record_team_mate};
use touchline_net::codec::ALL_ROBOTS;
use touchline_net::rtdb::{AgentLink, BodyLink, RtdbError};
use touchline_net::team::unix_now_us;
use touchline_net::team::{TeamMessage, TeamSocket};
use touchline_sim::{GroundTruth, HOME_TEAM, Simulator};

use crate::referee::figures::{RefereeFigures, RefereeSource, RefereeTally};
use crate::referee::gamecontroller_agent::{GameControllerAgent, GameControllerReport};
use crate::runtime::agent_heartbeat::{AgentHeartbeat, HeartbeatReport};
use touchline_agent::messages::RefereeSignal;

/// When a loop ends: after a wall-clock duration, when asked to, or on
/// SIGINT/SIGTERM (seen through the RTDB's wait).
#[derive(Clone, Default)]
pub struct StopWhen {
    pub after: Option<Duration>,
    pub flag: Option<Arc<AtomicBool>>,
}

impl StopWhen {
    pub fn due(&self, started: Instant) -> bool {
        self.after.is_some_and(|d| started.elapsed() >= d)
            || self.flag.as_ref().is_some_and(|f| f.load(Ordering::Relaxed))
    }
}

#[derive(Debug, Serialize)]
pub struct SimReport {
    pub sim_seconds: f64,
    pub wall_seconds: f64,
    pub frames_published: u64,
    pub commands_received: u64,
    pub score: [u8; 2],
    /// Ended by a signal rather than by its duration.
    pub interrupted: bool,
    /// With `--refbox` only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub refbox: Option<crate::referee::refbox_sim::SimRefBoxReport>,
    /// Bodies their watchdog stopped when commands stopped coming.
    pub body_stops: Vec<crate::runtime::body_stop::BodyStop>,
}

/// What a viewer hosting the simulator may see of it (embedded mode).
#[derive(Clone, Debug, Default)]
pub struct SimWatch {
    pub truth: GroundTruth,
    pub referee: touchline_agent::messages::RefereeSignal,
}

/// Runs the simulator in real time, serving the bodies of `robots` of the
/// home team. `watch`, when given, is refreshed every frame for a viewer.
pub fn run_sim(
    sim: Simulator,
    domain: &str,
    robots: &[RobotId],
    stop: StopWhen,
    watch: Option<Arc<Mutex<SimWatch>>>,
) -> Result<SimReport, RtdbError> {
    run_sim_with(sim, domain, robots, stop, watch, SimReferee::Own)
}

/// The basestation's own call, for a simulator it hosts to obey.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StationCall {
    pub signal: RefereeSignal,
    pub sent_off: Vec<(touchline_agent::worldstate::TeamColour, RobotId)>,
}

/// Who calls the simulated game.
pub enum SimReferee {
    /// The simulator's own referee.
    Own,
    /// An outside RefBox.
    RefBox(Box<crate::referee::refbox_sim::SimRefBox>),
    /// The basestation's referee buttons, once pressed (`None` until then).
    Station(Arc<Mutex<Option<StationCall>>>),
}

/// [`run_sim`], with the game called by `referee`.
pub fn run_sim_with(
    mut sim: Simulator,
    domain: &str,
    robots: &[RobotId],
    stop: StopWhen,
    watch: Option<Arc<Mutex<SimWatch>>>,
    mut referee: SimReferee,
) -> Result<SimReport, RtdbError> {
    let mut links = Vec::new();
    for &id in robots {
        links.push((id, BodyLink::open(domain, HOME_TEAM, id)?));
    }
    let dt = Duration::from_secs_f64(sim.params.physics_dt);
    let started = Instant::now();
    let mut next = started;
    let (mut frames, mut commands) = (0u64, 0u64);
    let mut interrupted = false;
    let mut body_stops = crate::runtime::body_stop::BodyStopLog::default();
    // Per robot, the newest cursor command its body applied and when, on
    // this machine's wall clock: echoed in its frames for the latency.
    let mut applied: Vec<Option<CursorApplied>> = vec![None; links.len()];
    'run: while !stop.due(started) {
        for (k, (id, link)) in links.iter_mut().enumerate() {
            for cmd in link.take_commands()? {
                commands += 1;
                body_stops.command(*id, unix_now_us());
                let stamp = cmd.cursor_stamp_unix_us;
                if stamp != 0 && applied[k].is_none_or(|a| a.stamp_unix_us != stamp) {
                    applied[k] = Some(CursorApplied { stamp_unix_us: stamp, at_unix_us: unix_now_us() });
                }
                sim.command(HOME_TEAM, *id, cmd);
            }
        }
        match &mut referee {
            SimReferee::Own => {}
            SimReferee::RefBox(r) => r.apply_to(&mut sim),
            SimReferee::Station(call) => {
                if let Ok(slot) = call.lock()
                    && let Some(c) = slot.as_ref()
                {
                    sim.set_external_referee(Some(c.signal));
                    sim.set_external_penalties(&c.sent_off);
                }
            }
        }
        sim.step();
        body_stops.observe(&sim, robots, unix_now_us());
        if sim.frame_due() {
            for (k, (id, link)) in links.iter().enumerate() {
                if let Some(mut frame) = sim.sense(HOME_TEAM, *id) {
                    frame.cursor_applied = applied[k];
                    link.publish_sensors(&frame)?;
                    frames += 1;
                }
            }
            if let Some(w) = &watch
                && let Ok(mut slot) = w.lock()
            {
                *slot = SimWatch { truth: sim.truth(), referee: sim.referee_signal() };
            }
        }
        next += dt;
        let wait = next.saturating_duration_since(Instant::now());
        if let Some((_, link)) = links.first() {
            if link.wait(wait).is_err() {
                interrupted = true;
                break 'run;
            }
        } else {
            std::thread::sleep(wait);
        }
    }
    let signal = sim.referee_signal();
    Ok(SimReport {
        sim_seconds: sim.time(),
        wall_seconds: started.elapsed().as_secs_f64(),
        frames_published: frames,
        commands_received: commands,
        score: [signal.score_cyan, signal.score_magenta],
        interrupted,
        refbox: match &referee {
            SimReferee::RefBox(r) => Some(r.report()),
            _ => None,
        },
        body_stops: body_stops.into_stops(),
    })
}

/// Where an agent's shared state goes.
pub struct TeamLinks {
    pub socket: TeamSocket,
    /// The station and the team mates.
    pub peers: Vec<SocketAddr>,
    /// The basestation, which also gets the world-model details.
    pub station: SocketAddr,
}

#[derive(Debug, Serialize)]
pub struct AgentReport {
    pub robot: RobotId,
    pub cycles: u64,
    /// Shared states sent to the station (one per share period).
    pub shared_sent: u64,
    pub team_messages_received: u64,
    pub team_decode_errors: u64,
    pub agent_cycle_us_p50: f64,
    pub agent_cycle_us_p99: f64,
    /// No sensor frame arrived for longer than this many ms at some point.
    pub longest_without_body_ms: f64,
    pub interrupted: bool,
    /// Which referee calls it obeyed, and how it moved under each.
    pub referee: RefereeFigures,
    /// Team-control set-ups from the station that it took.
    pub setups_taken: u64,
    /// Cursor commands from the station that it took.
    pub cursor_taken: u64,
    /// With `--gamecontroller` only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamecontroller: Option<GameControllerReport>,
    /// Commands from the station: taken, and refused by reason.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub commands: Option<CommandReport>,
    /// SPL only: the team-message budget's effect on this robot.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub team_messages: Option<TeamMessageReport>,
    /// Its heartbeat on the local RTDB, and the body's comings and goings.
    pub heartbeat: HeartbeatReport,
}

/// What the robot made of the commands it was sent.
#[derive(Clone, Debug, Serialize)]
pub struct CommandReport {
    pub accepted: u64,
    pub rejected: u64,
    pub unsigned: u64,
    pub by_reason: touchline_net::command_auth::RejectionCounts,
}

impl CommandReport {
    /// What `socket` made of the commands it was sent; `None` when it checks no signatures.
    pub fn of(socket: &TeamSocket) -> Option<Self> {
        let stats = socket.stats();
        socket.command_rejections().map(|(by_reason, unsigned)| CommandReport {
            accepted: stats.commands_accepted,
            rejected: stats.commands_rejected,
            unsigned,
            by_reason,
        })
    }
}

/// How an SPL robot kept within the league's team-message rules.
#[derive(Clone, Debug, Serialize)]
pub struct TeamMessageReport {
    /// Shares the budget held back.
    pub withheld: u64,
    pub largest_bytes: usize,
    pub limit_bytes: usize,
}

/// How often the agent looks for a new sensor frame.
const AGENT_POLL: Duration = Duration::from_millis(1);
/// Cover duties older than this are dropped: the coach has gone quiet.
const COACH_TIMEOUT: Duration = Duration::from_millis(500);

/// A relayed referee call older than this gives way to the body's own: the
/// station or its RefBox has gone quiet (the station relays every 100 ms).
const RELAY_TIMEOUT: Duration = Duration::from_secs(1);

/// Runs one agent: each sensor frame from the body is one cycle; the command
/// goes back to the body and, every share period, the shared state to the team.
pub fn run_agent(agent: Agent, domain: &str, team: TeamLinks, stop: StopWhen) -> Result<AgentReport, RtdbError> {
    run_agent_with(agent, domain, team, stop, None)
}

/// [`run_agent`], with the referee's call taken, in this order, from the
/// SPL GameController when `gamecontroller` is given and has been heard,
/// from the station's relay heard within [`RELAY_TIMEOUT`], or else from
/// the body.
pub fn run_agent_with(
    mut agent: Agent,
    domain: &str,
    mut team: TeamLinks,
    stop: StopWhen,
    mut gamecontroller: Option<GameControllerAgent>,
) -> Result<AgentReport, RtdbError> {
    let id = agent.id();
    let mut tally = RefereeTally::default();
    let mut relayed: Option<(RefereeSignal, Instant)> = None;
    let mut last_share: Option<touchline_agent::worldstate::SharedState> = None;
    let mut ball_seen_at: Option<f64> = None;
    let mut link = AgentLink::open(domain, agent.config().team, id)?;
    let heartbeat_params = crate::runtime::monitor_params::MonitorParams::builtin().agent;
    let mut heart = AgentHeartbeat::open(domain, agent.config().team, id, &heartbeat_params)?;
    let started = Instant::now();
    let mut inbox: Vec<TeamMate> = Vec::new();
    let mut coach: Vec<CoverAssignment> = Vec::new();
    let mut coach_heard = Instant::now();
    let mut cycle_us = Vec::new();
    let mut shared_sent = 0;
    let mut agent_time = 0.0;
    let mut last_frame = Instant::now();
    let mut longest_without_body = Duration::ZERO;
    let mut interrupted = false;
    let mut setups_taken = 0;
    // A humanoid league's robot (it has a GameController) rations its team's
    // messages within that league's size and budget.
    let mut ration = gamecontroller.as_ref().map(|gc| MessageRation::new(gc.message_budget()));
    let mut largest_team_message = 0;
    let verifies = team.socket.command_rejections().is_some();
    let mut cursor_taken = 0u64;
    // Who drives the cursor from outside the station, while it is engaged.
    let mut operator: Option<std::net::SocketAddr> = None;
    let mut next_telemetry = 0.0;
    let cursor_params = touchline_agent::remote::cursor::CursorParams::builtin();
    while !stop.due(started) {
        while let Some(m) = team.socket.recv_message(Duration::ZERO) {
            match m.message {
                TeamMessage::Shared(state) if state.robot.id != id => record_team_mate(&mut inbox, state, agent_time),
                // The station's coach: only the station may give duties.
                TeamMessage::Coach(c) if m.from == team.station => {
                    coach = c.assignments;
                    coach_heard = Instant::now();
                }
                // Team control: only the station may set a robot up.
                TeamMessage::Setup(s) if m.from == team.station && (s.robot == id || s.robot == ALL_ROBOTS) => {
                    agent.configure(RobotConfig {
                        team: s.team,
                        goal: s.goal,
                        running: s.running,
                        forced_role: s.forced_role,
                        formation: s.formation,
                    });
                    setups_taken += 1;
                }
                // The operator's cursor: only signed (the socket verifies
                // when it has the team key, so the signature, not the
                // address, is the authority), only for this robot; applied to
                // the body at once. The station's, or `touchline drive`'s
                // from its own socket: that one gets the telemetry too.
                TeamMessage::Cursor(c) if c.robot == id && verifies => {
                    if m.from != team.station {
                        operator = Some(m.from);
                    }
                    let now = agent_time + last_frame.elapsed().as_secs_f64();
                    let order = CursorOrder {
                        command: c.command,
                        grabber: c.grabber,
                        calibrate: c.calibrate,
                        stamp_unix_us: m.sent_unix_us,
                    };
                    link.publish_command(&agent.cursor(now, order))?;
                    cursor_taken += 1;
                }
                // The station's relay of the referee, for this robot only.
                TeamMessage::Referee(r) => {
                    let taken = m.from == team.station && r.robot == id;
                    tally.relay(taken);
                    if taken {
                        relayed = Some((r.signal, Instant::now()));
                    }
                }
                _ => {}
            }
        }
        if coach_heard.elapsed() > COACH_TIMEOUT {
            coach.clear();
        }
        let gc_signal = gamecontroller.as_mut().and_then(GameControllerAgent::poll);
        if let Some(mut frame) = link.latest_sensors()? {
            let relay = relayed.filter(|(_, at)| at.elapsed() <= RELAY_TIMEOUT).map(|(s, _)| s);
            let source = match (gc_signal, relay) {
                (Some(s), _) => {
                    frame.referee = s;
                    RefereeSource::GameController
                }
                (None, Some(s)) => {
                    frame.referee = s;
                    RefereeSource::Relay
                }
                (None, None) => RefereeSource::Body,
            };
            let now = Instant::now();
            heart.frame(now);
            longest_without_body = longest_without_body.max(now - last_frame);
            last_frame = now;
            agent_time = frame.time;
            let t0 = Instant::now();
            let out = agent.cycle(CycleInput { time: frame.time, sensors: &frame, team_mates: &inbox, coach: &coach });
            cycle_us.push(t0.elapsed().as_secs_f64() * 1e6);
            link.publish_command(&out.command)?;
            tally.cycle(source, &frame.referee, &out.command, out.share.as_ref().map(|s| s.robot.role));
            if let Some(share) = out.share {
                match (&mut ration, gamecontroller.as_ref()) {
                    // Within the league's size, and only as often as the team's budget lasts.
                    (Some(ration), Some(gc)) => {
                        let budget = gc.budget();
                        let team_size = budget.map_or(1, |(_, n)| n);
                        if ration.take(frame.time, budget.as_ref().map(|(b, _)| b), team_size) {
                            let limit = ration.params().max_bytes;
                            if let Ok(bytes) = team.socket.send_shared_within(&share, &team.peers, limit) {
                                largest_team_message = largest_team_message.max(bytes);
                                shared_sent += 1;
                            }
                        }
                    }
                    _ => {
                        // A lost datagram is the network's business, not a reason to stop.
                        let _ = team.socket.send_shared(&share, &team.peers);
                        shared_sent += 1;
                    }
                }
                if share.ball.visible {
                    ball_seen_at = Some(frame.time);
                }
                last_share = Some(share);
            }
            if let Some(gc) = gamecontroller.as_mut() {
                gc.count_cycle(&frame.referee);
                if let Some(share) = &last_share {
                    let ball_age = ball_seen_at.map_or(-1.0, |t| (frame.time - t) as f32);
                    gc.tick_return(started.elapsed().as_secs_f64(), share, frame.fallen, ball_age);
                }
            }
            if let Some(detail) = out.detail {
                let _ = team.socket.send_detail(&detail, &[team.station]);
            }
            // An MSL body's telemetry: often while the cursor drives, seldom otherwise.
            if gamecontroller.is_none() && frame.time >= next_telemetry {
                let period = if agent.cursor_engaged(frame.time) {
                    cursor_params.telemetry_period_s
                } else {
                    cursor_params.idle_telemetry_period_s
                };
                next_telemetry = frame.time + period - 1e-6;
                let telemetry = agent.telemetry(&frame);
                let _ = team.socket.send_telemetry(&telemetry, team.station);
                match operator {
                    Some(to) if agent.cursor_engaged(frame.time) => {
                        let _ = team.socket.send_telemetry(&telemetry, to);
                    }
                    _ => operator = None,
                }
            }
        }
        // The dead-man stop goes to the body the moment it is due, not at the next frame.
        let now = agent_time + last_frame.elapsed().as_secs_f64();
        if agent.cursor_halt_due(now) {
            link.publish_command(&agent.cursor_halt(now))?;
        }
        // Every iteration, body or not: the monitor's sign of life.
        heart.beat(Instant::now(), agent.localization().estimate().map(|e| e.pose))?;
        if link.wait(AGENT_POLL).is_err() {
            interrupted = true;
            break;
        }
    }
    let stats = team.socket.stats();
    Ok(AgentReport {
        robot: id,
        cycles: cycle_us.len() as u64,
        shared_sent,
        team_messages_received: stats.received,
        team_decode_errors: stats.decode_errors,
        agent_cycle_us_p50: quantile(&cycle_us, 0.5),
        agent_cycle_us_p99: quantile(&cycle_us, 0.99),
        longest_without_body_ms: longest_without_body.max(last_frame.elapsed()).as_secs_f64() * 1000.0,
        interrupted,
        referee: tally.figures(),
        setups_taken,
        cursor_taken,
        gamecontroller: gamecontroller.as_ref().map(GameControllerAgent::report),
        commands: CommandReport::of(&team.socket),
        team_messages: ration.map(|r| TeamMessageReport {
            withheld: r.withheld(),
            largest_bytes: largest_team_message,
            limit_bytes: r.params().max_bytes,
        }),
        heartbeat: heart.report(),
    })
}
