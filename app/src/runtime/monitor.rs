//! The monitor (thesis §3.2.1.2): "a monitoring process running with a lower
//! cycle ... constantly verifying if all the other processes are still
//! running, both by checking if the processes themselves exist and by
//! verifying if they have been active writing on the RTDB. In case any of
//! the processes have failed, it starts them again".
//!
//! `touchline monitor --robots 1,2,3` starts one `touchline agent --robot N`
//! per robot and watches two things of each: the child process (has it
//! exited?) and its heartbeat on the local RTDB ([`touchline_net::rtdb::heartbeat`]:
//! silent for longer than `hung_after_s` means hung, and the monitor kills
//! it by its pid). Either way the agent is started again, handed the last
//! pose its heartbeat carried so that it resumes localization from there.
//! Every event is reported as it happens ([`MonitorEvent`], one JSON line
//! each on the command line). SIGTERM or SIGINT stops the children with
//! SIGTERM, so they remove their shared memory, and only those.

use serde::Serialize;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};
use touchline_agent::frames::Pose2;
use touchline_agent::worldstate::{RobotId, TeamColour};
use touchline_net::rtdb::heartbeat::{AgentState, Beat, HeartbeatWatch};
use touchline_net::rtdb::{RtdbError, shutdown_requested};
use touchline_net::team::unix_now_us;

use crate::runtime::StopWhen;
use crate::runtime::monitor_params::SupervisorParams;

/// What to start and where.
#[derive(Clone, Debug)]
pub struct MonitorPlan {
    /// The `touchline` binary (the monitor's own, normally).
    pub exe: PathBuf,
    /// The team set-up file handed to every agent.
    pub config: Option<PathBuf>,
    pub robots: Vec<RobotId>,
    /// The team's RTDB domain and colour, where the heartbeats are.
    pub domain: String,
    pub team: TeamColour,
    /// More arguments for every agent (after `agent --robot N`).
    pub agent_args: Vec<String>,
}

/// How a child ended: its exit code, or the signal that killed it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct ExitInfo {
    pub code: Option<i32>,
    pub signal: Option<i32>,
}

impl From<ExitStatus> for ExitInfo {
    fn from(s: ExitStatus) -> Self {
        ExitInfo { code: s.code(), signal: s.signal() }
    }
}

/// One thing the monitor saw or did. `t_s` is seconds since it started;
/// `unix_us` the wall clock, to compare with other processes' stamps.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum MonitorEvent {
    /// An agent process was started; `restart` counts the robot's restarts.
    Started { robot: RobotId, pid: u32, restart: u32, resume_pose: Option<[f64; 3]>, t_s: f64, unix_us: u64 },
    /// Its first heartbeat. After a restart, `downtime_ms` runs from the
    /// last beat of the agent before it.
    Beating { robot: RobotId, pid: u32, state: AgentState, downtime_ms: Option<f64>, t_s: f64, unix_us: u64 },
    /// What its heartbeat says of the body changed; with the pose it beat.
    Body { robot: RobotId, pid: u32, state: AgentState, pose: Option<[f64; 3]>, t_s: f64, unix_us: u64 },
    /// The process ended by itself (or by someone else's signal).
    Exited { robot: RobotId, pid: u32, status: ExitInfo, t_s: f64, unix_us: u64 },
    /// Its heartbeat stopped for `silent_ms`: the monitor killed it.
    Hung { robot: RobotId, pid: u32, silent_ms: f64, t_s: f64, unix_us: u64 },
    /// Stopped by the monitor on its way out.
    Stopped { robot: RobotId, pid: u32, status: ExitInfo, t_s: f64, unix_us: u64 },
}

impl std::fmt::Display for ExitInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match (self.code, self.signal) {
            (Some(code), _) => write!(f, "status {code}"),
            (None, Some(signal)) => write!(f, "signal {signal}"),
            (None, None) => write!(f, "unknown status"),
        }
    }
}

/// One line for people (`--json` gives the fields).
impl std::fmt::Display for MonitorEvent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let state = |s: &AgentState| match s {
            AgentState::Running => "running on its body",
            AgentState::NoBody => "waiting for its body",
        };
        match self {
            MonitorEvent::Started { robot, pid, restart, t_s, .. } => match restart {
                0 => write!(f, "{t_s:7.1} s  robot {robot}: agent started (pid {pid})"),
                n => write!(f, "{t_s:7.1} s  robot {robot}: agent restarted (pid {pid}, restart {n})"),
            },
            MonitorEvent::Beating { robot, state: s, downtime_ms, t_s, .. } => {
                write!(f, "{t_s:7.1} s  robot {robot}: beating, {}", state(s))?;
                match downtime_ms {
                    Some(ms) => write!(f, " after {ms:.0} ms down"),
                    None => Ok(()),
                }
            }
            MonitorEvent::Body { robot, state: s, t_s, .. } => write!(f, "{t_s:7.1} s  robot {robot}: {}", state(s)),
            MonitorEvent::Exited { robot, pid, status, t_s, .. } => {
                write!(f, "{t_s:7.1} s  robot {robot}: agent (pid {pid}) exited with {status}")
            }
            MonitorEvent::Hung { robot, pid, silent_ms, t_s, .. } => {
                write!(f, "{t_s:7.1} s  robot {robot}: agent (pid {pid}) silent {silent_ms:.0} ms, killed")
            }
            MonitorEvent::Stopped { robot, pid, status, t_s, .. } => {
                write!(f, "{t_s:7.1} s  robot {robot}: agent (pid {pid}) stopped, {status}")
            }
        }
    }
}

/// The monitor's run in figures.
#[derive(Clone, Debug, Default, Serialize)]
pub struct MonitorReport {
    pub robots: Vec<RobotId>,
    pub restarts: u32,
    pub exits: u32,
    pub hangs: u32,
    /// Longest time from an agent's last beat to its successor's first, ms.
    pub longest_downtime_ms: Option<f64>,
    /// Ended by SIGTERM or SIGINT rather than its duration.
    pub interrupted: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum MonitorError {
    #[error("no robots to monitor")]
    NoRobots,
    #[error("cannot start the agent of robot {robot}: {source}")]
    Spawn { robot: RobotId, source: std::io::Error },
    #[error(transparent)]
    Rtdb(#[from] RtdbError),
}

/// One supervised robot: its child and what its heartbeat said.
struct Slot {
    robot: RobotId,
    child: Child,
    started: Instant,
    restarts: u32,
    watch: HeartbeatWatch,
    /// This child's last beat, and when the monitor read it.
    last_beat: Option<(Instant, Beat)>,
    /// The previous child's last beat (for the downtime and the resume pose).
    predecessor: Option<Beat>,
    /// The child is gone and its successor starts then.
    restart_at: Option<Instant>,
}

/// Why a child has to go.
enum Failure {
    Exited(ExitStatus),
    Hung(Duration),
}

/// Decides, from what the monitor knows of a running child, whether it is hung:
/// silent for longer than `hung_after` since its last beat, or without any
/// beat for longer than `startup_grace` since it started.
pub fn is_hung(
    now: Instant,
    started: Instant,
    last_beat: Option<Instant>,
    params: &SupervisorParams,
) -> Option<Duration> {
    match last_beat {
        Some(t) => Some(now.saturating_duration_since(t)).filter(|d| *d > params.hung_after()),
        None => Some(now.saturating_duration_since(started)).filter(|d| *d > params.startup_grace()),
    }
}

fn pose_array(p: Pose2) -> [f64; 3] {
    [p.position.x, p.position.y, p.heading]
}

/// The `--resume-pose` argument a restarted agent gets.
pub fn resume_pose_arg(p: Pose2) -> String {
    format!("{},{},{}", p.position.x, p.position.y, p.heading)
}

/// Parses `X,Y,HEADING` (m, m, rad), as [`resume_pose_arg`] writes it.
pub fn parse_resume_pose(text: &str) -> Result<Pose2, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let [x, y, h] = parts.as_slice() else {
        return Err(format!("--resume-pose {text:?}: expected X,Y,HEADING"));
    };
    let num = |s: &str| -> Result<f64, String> {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("--resume-pose {text:?}: {s:?} is not a finite number"))
    };
    Ok(Pose2::new(num(x)?, num(y)?, num(h)?))
}

/// Sends SIGTERM to one process we started.
fn terminate(pid: u32) {
    if let Ok(pid) = libc::pid_t::try_from(pid) {
        // SAFETY: kill(2) takes plain integers and touches no memory of ours.
        unsafe {
            libc::kill(pid, libc::SIGTERM);
        }
    }
}

pub struct Monitor {
    plan: MonitorPlan,
    params: SupervisorParams,
    started: Instant,
    slots: Vec<Slot>,
    report: MonitorReport,
}

impl Monitor {
    /// Opens every robot's heartbeat and starts its agent.
    pub fn start(
        plan: MonitorPlan,
        params: SupervisorParams,
        events: &mut dyn FnMut(&MonitorEvent),
    ) -> Result<Self, MonitorError> {
        if plan.robots.is_empty() {
            return Err(MonitorError::NoRobots);
        }
        let started = Instant::now();
        let report = MonitorReport { robots: plan.robots.clone(), ..Default::default() };
        let mut monitor = Monitor { plan, params, started, slots: Vec::new(), report };
        for robot in monitor.plan.robots.clone() {
            let watch = HeartbeatWatch::open(&monitor.plan.domain, monitor.plan.team, robot)?;
            let child = monitor.spawn(robot, None)?;
            let slot = Slot {
                robot,
                child,
                started: Instant::now(),
                restarts: 0,
                watch,
                last_beat: None,
                predecessor: None,
                restart_at: None,
            };
            monitor.emit_started(&slot, None, events);
            monitor.slots.push(slot);
        }
        Ok(monitor)
    }

    fn t_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    fn spawn(&self, robot: RobotId, resume: Option<Pose2>) -> Result<Child, MonitorError> {
        let mut cmd = Command::new(&self.plan.exe);
        // `{robot}` in an agent argument is this robot's number (a LoLA socket per robot).
        let args = self.plan.agent_args.iter().map(|a| a.replace("{robot}", &robot.to_string()));
        cmd.args(["agent", "--robot", &robot.to_string()]).args(args);
        if let Some(c) = &self.plan.config {
            cmd.arg("--config").arg(c);
        }
        if let Some(p) = resume {
            // One argument: a negative x must not read as an option.
            cmd.arg(format!("--resume-pose={}", resume_pose_arg(p)));
        }
        // Its own process group: a Ctrl-C at the terminal reaches the
        // monitor alone, which then stops its children in order.
        cmd.stdin(Stdio::null()).stdout(Stdio::null()).process_group(0);
        cmd.spawn().map_err(|source| MonitorError::Spawn { robot, source })
    }

    fn emit_started(&self, slot: &Slot, resume: Option<Pose2>, events: &mut dyn FnMut(&MonitorEvent)) {
        events(&MonitorEvent::Started {
            robot: slot.robot,
            pid: slot.child.id(),
            restart: slot.restarts,
            resume_pose: resume.map(pose_array),
            t_s: self.t_s(),
            unix_us: unix_now_us(),
        });
    }

    /// Pids of the agents running now, by robot.
    pub fn pids(&self) -> Vec<(RobotId, u32)> {
        self.slots.iter().map(|s| (s.robot, s.child.id())).collect()
    }

    /// One supervision round: reads heartbeats, notices exited and hung
    /// agents and starts them again.
    pub fn check(&mut self, events: &mut dyn FnMut(&MonitorEvent)) -> Result<(), MonitorError> {
        for i in 0..self.slots.len() {
            if self.slots[i].restart_at.is_some() {
                self.restart_due(i, events)?;
                continue;
            }
            self.read_beats(i, events)?;
            let slot = &mut self.slots[i];
            let failure = match slot.child.try_wait() {
                Ok(Some(status)) => Some(Failure::Exited(status)),
                // A child we cannot ask about is treated as alive; its heartbeat decides.
                Ok(None) | Err(_) => {
                    is_hung(Instant::now(), slot.started, slot.last_beat.map(|(t, _)| t), &self.params)
                        .map(Failure::Hung)
                }
            };
            if let Some(f) = failure {
                // A signal to stop may be why it exited: stop, do not restart.
                if shutdown_requested() {
                    return Ok(());
                }
                self.replace(i, f, events)?;
            }
        }
        Ok(())
    }

    fn read_beats(&mut self, i: usize, events: &mut dyn FnMut(&MonitorEvent)) -> Result<(), MonitorError> {
        let t_s = self.t_s();
        let slot = &mut self.slots[i];
        let pid = slot.child.id();
        // A beat still queued may be the dead predecessor's.
        let Some(beat) = slot.watch.latest()?.filter(|b| b.pid == pid) else {
            return Ok(());
        };
        // A new agent starts without a body, until its heartbeat says otherwise.
        let previous = slot.last_beat.map_or(AgentState::NoBody, |(_, b)| b.state);
        if slot.last_beat.is_none() {
            let downtime_ms = slot.predecessor.map(|p| beat.unix_us.saturating_sub(p.unix_us) as f64 / 1000.0);
            if let Some(d) = downtime_ms {
                self.report.longest_downtime_ms = Some(self.report.longest_downtime_ms.map_or(d, |m| m.max(d)));
            }
            let unix_us = unix_now_us();
            events(&MonitorEvent::Beating { robot: slot.robot, pid, state: beat.state, downtime_ms, t_s, unix_us });
        }
        if beat.state != previous {
            let pose = beat.pose.map(pose_array);
            let unix_us = unix_now_us();
            events(&MonitorEvent::Body { robot: slot.robot, pid, state: beat.state, pose, t_s, unix_us });
        }
        slot.last_beat = Some((Instant::now(), beat));
        Ok(())
    }

    /// Reports why child `i` failed, makes sure it is gone, and starts its successor.
    fn replace(
        &mut self,
        i: usize,
        failure: Failure,
        events: &mut dyn FnMut(&MonitorEvent),
    ) -> Result<(), MonitorError> {
        let t_s = self.t_s();
        let slot = &mut self.slots[i];
        let pid = slot.child.id();
        match failure {
            Failure::Exited(status) => {
                self.report.exits += 1;
                events(&MonitorEvent::Exited {
                    robot: slot.robot,
                    pid,
                    status: status.into(),
                    t_s,
                    unix_us: unix_now_us(),
                });
            }
            Failure::Hung(silent) => {
                self.report.hangs += 1;
                events(&MonitorEvent::Hung {
                    robot: slot.robot,
                    pid,
                    silent_ms: silent.as_secs_f64() * 1000.0,
                    t_s,
                    unix_us: unix_now_us(),
                });
                // SIGKILL to our own child's pid; it works on a stopped process too.
                let _ = slot.child.kill();
                let _ = slot.child.wait();
            }
        }
        // One that never beat failed to start (a bad set-up, say): its
        // successor waits a little, so as not to start it in a tight loop.
        let never_beat = slot.last_beat.is_none();
        slot.predecessor = slot.last_beat.map(|(_, b)| b).or(slot.predecessor);
        slot.last_beat = None;
        slot.restart_at =
            Some(if never_beat { Instant::now() + self.params.restart_backoff() } else { Instant::now() });
        self.restart_due(i, events)
    }

    /// Starts robot `i`'s successor agent if one is due, from the last pose beat.
    fn restart_due(&mut self, i: usize, events: &mut dyn FnMut(&MonitorEvent)) -> Result<(), MonitorError> {
        let slot = &self.slots[i];
        if slot.restart_at.is_none_or(|t| Instant::now() < t) {
            return Ok(());
        }
        let resume = slot.predecessor.and_then(|b| b.pose);
        let child = self.spawn(slot.robot, resume)?;
        let slot = &mut self.slots[i];
        slot.child = child;
        slot.started = Instant::now();
        slot.restarts += 1;
        slot.restart_at = None;
        self.report.restarts += 1;
        let slot = &self.slots[i];
        self.emit_started(slot, resume, events);
        Ok(())
    }

    /// Supervises until `stop` or SIGTERM/SIGINT, then stops the children.
    pub fn run(mut self, stop: StopWhen, events: &mut dyn FnMut(&MonitorEvent)) -> Result<MonitorReport, MonitorError> {
        let poll = self.params.poll();
        let result = loop {
            if stop.due(self.started) {
                break Ok(());
            }
            if let Err(e) = self.check(events) {
                break Err(e);
            }
            let waited = self.slots.first().map_or(Ok(()), |s| s.watch.wait(poll));
            if waited.is_err() || shutdown_requested() {
                self.report.interrupted = true;
                break Ok(());
            }
        };
        self.stop_children(events);
        result.map(|()| std::mem::take(&mut self.report))
    }

    /// SIGTERM to every child, then SIGKILL to any still there after the grace.
    fn stop_children(&mut self, events: &mut dyn FnMut(&MonitorEvent)) {
        for slot in self.slots.iter().filter(|s| s.restart_at.is_none()) {
            terminate(slot.child.id());
        }
        let deadline = Instant::now() + self.params.stop_grace();
        // A slot waiting to restart has no child left to stop.
        let mut pending: Vec<usize> = (0..self.slots.len()).filter(|&i| self.slots[i].restart_at.is_none()).collect();
        while !pending.is_empty() {
            let t_s = self.t_s();
            pending.retain(|&i| {
                let slot = &mut self.slots[i];
                let status = match slot.child.try_wait() {
                    Ok(Some(s)) => s,
                    Ok(None) if Instant::now() < deadline => return true,
                    _ => {
                        let _ = slot.child.kill();
                        match slot.child.wait() {
                            Ok(s) => s,
                            Err(_) => return false,
                        }
                    }
                };
                events(&MonitorEvent::Stopped {
                    robot: slot.robot,
                    pid: slot.child.id(),
                    status: status.into(),
                    t_s,
                    unix_us: unix_now_us(),
                });
                false
            });
            if !pending.is_empty() {
                std::thread::sleep(self.params.poll());
            }
        }
    }
}

impl Drop for Monitor {
    /// However the monitor ends, no child of it outlives it.
    fn drop(&mut self) {
        for slot in &mut self.slots {
            if matches!(slot.child.try_wait(), Ok(None)) {
                let _ = slot.child.kill();
                let _ = slot.child.wait();
            }
        }
    }
}

/// `--robots 1,2,3`.
pub fn parse_robots(text: &str) -> Result<Vec<RobotId>, String> {
    let mut robots = Vec::new();
    for part in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let id: RobotId = part.parse().map_err(|_| format!("--robots {text:?}: {part:?} is not a robot number"))?;
        if robots.contains(&id) {
            return Err(format!("--robots {text:?}: robot {id} is named twice"));
        }
        robots.push(id);
    }
    if robots.is_empty() {
        return Err(format!("--robots {text:?}: name at least one robot"));
    }
    Ok(robots)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::runtime::monitor_params::MonitorParams;

    #[test]
    fn silence_past_the_limit_is_a_hang() {
        let p = MonitorParams::builtin().supervisor;
        let t0 = Instant::now();
        let ms = Duration::from_millis;
        assert_eq!(is_hung(t0 + ms(300), t0, Some(t0), &p), None, "at the limit it is not yet hung");
        assert_eq!(is_hung(t0 + ms(301), t0, Some(t0), &p), Some(ms(301)));
        // Before its first beat, a starting agent has the start-up grace.
        assert_eq!(is_hung(t0 + ms(1000), t0, None, &p), None);
        assert!(is_hung(t0 + p.startup_grace() + ms(1), t0, None, &p).is_some());
    }

    #[test]
    fn resume_pose_round_trips_and_bad_text_is_refused() {
        let p = Pose2::new(-3.25, 1.5, 2.0);
        assert_eq!(parse_resume_pose(&resume_pose_arg(p)).unwrap(), p);
        for bad in ["", "1,2", "1,2,3,4", "a,b,c", "1,NaN,0", "1,inf,0"] {
            assert!(parse_resume_pose(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn robot_lists_are_checked() {
        assert_eq!(parse_robots("1,2, 3").unwrap(), vec![1, 2, 3]);
        for bad in ["", "1,x", "1,1", "300"] {
            assert!(parse_robots(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn events_print_as_tagged_json() {
        let e = MonitorEvent::Exited {
            robot: 2,
            pid: 77,
            status: ExitInfo { code: None, signal: Some(9) },
            t_s: 1.5,
            unix_us: 10,
        };
        let v: serde_json::Value = serde_json::from_str(&serde_json::to_string(&e).unwrap()).unwrap();
        assert_eq!(v["event"], "exited");
        assert_eq!(v["status"]["signal"], 9);
        assert_eq!(v["robot"], 2);
    }
}
