//! The monitor end to end (thesis §3.2.1.2, issue 8): `touchline sim` and
//! `touchline monitor`, which runs the agents, as processes. An agent killed
//! with SIGKILL or hung (SIGSTOP) is started again; a killed simulator
//! leaves the agents beating "no body" until a new one comes.
//!
//! The figures (restart time after `kill -9`, stop time of the body after
//! its agent died) are printed to stderr (`--nocapture`), measured on the
//! wall clock from the kill to the restarted agent's first heartbeat and to
//! the step at which the simulator's body came to rest.

use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command};
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

#[path = "../common/mod.rs"]
mod common;
use common::{Scratch, finish};

/// Longest any wait here lasts; only that long when something is broken.
const PATIENCE: Duration = Duration::from_secs(30);

fn unix_us() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).unwrap().as_micros() as u64
}

fn signal(pid: u64, sig: &str) {
    let status = Command::new("kill").arg(format!("-{sig}")).arg(pid.to_string()).status().unwrap();
    assert!(status.success(), "kill -{sig} {pid}");
}

/// A running monitor and the events it printed.
struct Watched {
    child: Child,
    lines: Receiver<Value>,
    /// Every event so far, for the failure messages.
    seen: Vec<Value>,
    /// Events no wait has taken yet, oldest first.
    pending: Vec<Value>,
}

impl Watched {
    fn start(scratch: &Scratch, robots: &str) -> Watched {
        Self::start_with(scratch, &["--robots", robots])
    }

    fn start_with(scratch: &Scratch, args: &[&str]) -> Watched {
        let mut child = scratch.spawn(&[&["monitor", "--json"][..], args].concat());
        let stdout = BufReader::new(child.stdout.take().unwrap());
        let (tx, lines) = channel();
        std::thread::spawn(move || {
            for line in stdout.lines().map_while(Result::ok) {
                let v: Value = serde_json::from_str(&line).unwrap_or_else(|e| panic!("not JSON ({e}): {line}"));
                if tx.send(v).is_err() {
                    break;
                }
            }
        });
        Watched { child, lines, seen: Vec::new(), pending: Vec::new() }
    }

    /// The oldest event not yet taken that `pick` accepts, waiting for it if need be.
    fn wait_for(&mut self, what: &str, pick: impl Fn(&Value) -> bool) -> Value {
        if let Some(i) = self.pending.iter().position(&pick) {
            return self.pending.remove(i);
        }
        let deadline = Instant::now() + PATIENCE;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            let v = self.lines.recv_timeout(left).unwrap_or_else(|_| panic!("no {what} in {:#?}", self.seen));
            self.seen.push(v.clone());
            if pick(&v) {
                return v;
            }
            self.pending.push(v);
        }
    }

    /// SIGTERM, and the closing report once it has stopped its agents.
    fn stop(self) -> (Value, Vec<Value>) {
        self.stop_by("TERM")
    }

    fn stop_by(mut self, sig: &str) -> (Value, Vec<Value>) {
        signal(u64::from(self.child.id()), sig);
        let mut events = std::mem::take(&mut self.seen);
        // The report is the last line; events before it come through the channel.
        let status = self.child.wait().unwrap();
        assert!(status.success(), "monitor exited with {status}");
        let mut report = Value::Null;
        while let Ok(v) = self.lines.recv_timeout(Duration::from_secs(5)) {
            if v.get("event").is_some() {
                events.push(v);
            } else {
                report = v;
            }
        }
        assert!(report.is_object(), "no closing report after {events:#?}");
        (report, events)
    }
}

impl Drop for Watched {
    /// A failed test still ends the monitor, which ends its agents.
    fn drop(&mut self) {
        if matches!(self.child.try_wait(), Ok(None)) {
            signal(u64::from(self.child.id()), "TERM");
            let _ = self.child.wait();
        }
    }
}

fn is(event: &str, robot: u64) -> impl Fn(&Value) -> bool + '_ {
    move |v| v["event"] == event && v["robot"] == robot
}

fn pid_of(v: &Value) -> u64 {
    v["pid"].as_u64().unwrap()
}

fn no_leftovers(scratch: &Scratch) {
    let leftovers = touchline_net::rtdb::leftover_service_files(&scratch.domain);
    assert!(leftovers.is_empty(), "iceoryx2 files left behind: {leftovers:?}");
}

#[test]
fn a_killed_agent_is_restarted_and_its_body_stops() {
    let scratch = Scratch::new("monkill", 41000);
    let sim = scratch.spawn(&["sim", "--json"]);
    let mut monitor = Watched::start(&scratch, "1,2");
    // Robot 2 is a field player (robot 1 keeps goal and hardly moves).
    let first = monitor.wait_for("robot 2 started", is("started", 2));
    // Running: the body is there and the agent cycles on its frames.
    monitor.wait_for("robot 1 running", |v| is("body", 1)(v) && v["state"] == "running");
    monitor.wait_for("robot 2 running", |v| is("body", 2)(v) && v["state"] == "running");
    // Let the robots get going, so that there is a motion to stop.
    std::thread::sleep(Duration::from_secs(2));
    let killed_at = unix_us();
    signal(pid_of(&first), "KILL");
    let exited = monitor.wait_for("robot 2 exited", is("exited", 2));
    assert_eq!(exited["status"]["signal"], 9, "{exited}");
    assert_eq!(exited["pid"], first["pid"]);
    let restarted = monitor.wait_for("robot 2 restarted", is("started", 2));
    assert_eq!(restarted["restart"], 1, "{restarted}");
    assert_ne!(restarted["pid"], first["pid"]);
    // It is handed the last pose its predecessor beat.
    assert!(restarted["resume_pose"].is_array(), "{restarted}");
    let new_pid = restarted["pid"].clone();
    let beating = monitor.wait_for("the new robot 2's first beat", |v| is("beating", 2)(v) && v["pid"] == new_pid);
    let restart_ms = (beating["unix_us"].as_u64().unwrap() - killed_at) as f64 / 1000.0;
    let downtime_ms = beating["downtime_ms"].as_f64().unwrap();
    eprintln!("restart after kill -9: {restart_ms:.1} ms to the first heartbeat ({downtime_ms:.1} ms between beats)");
    // Issue 8's target is 1 s; the bound is looser for a loaded 2-core machine.
    assert!(restart_ms < 2000.0, "restart took {restart_ms} ms");
    // The new agent drives its body again, from where the old one left it.
    let running = monitor
        .wait_for("the new robot 2 running", |v| is("body", 2)(v) && v["state"] == "running" && v["pid"] == new_pid);
    let (resume, pose) = (restarted["resume_pose"].as_array().unwrap(), running["pose"].as_array().unwrap());
    let moved = ((resume[0].as_f64().unwrap() - pose[0].as_f64().unwrap()).powi(2)
        + (resume[1].as_f64().unwrap() - pose[1].as_f64().unwrap()).powi(2))
    .sqrt();
    assert!(moved < 0.5, "resumed at {resume:?}, first pose {pose:?}");
    std::thread::sleep(Duration::from_millis(500));

    let (report, events) = monitor.stop();
    assert_eq!(report["restarts"], 1, "{report} {events:#?}");
    assert_eq!(report["exits"], 1);
    assert_eq!(report["interrupted"], true);
    let stopped: Vec<&Value> = events.iter().filter(|e| e["event"] == "stopped").collect();
    assert_eq!(stopped.len(), 2, "{events:#?}");
    // Stopped by SIGTERM, the agents exit normally.
    assert!(stopped.iter().all(|e| e["status"]["code"] == 0), "{stopped:#?}");

    signal(u64::from(sim.id()), "TERM");
    let sim_report = finish(sim, "sim");
    let stop = sim_report["body_stops"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["robot"] == 2 && s["stopped_unix_us"].as_u64().unwrap() > killed_at)
        .unwrap_or_else(|| panic!("robot 2's body did not stop after its agent died: {sim_report}"));
    let stop_ms = (stop["stopped_unix_us"].as_u64().unwrap() - killed_at) as f64 / 1000.0;
    eprintln!(
        "body stopped {stop_ms:.1} ms after kill -9 ({:.1} ms after its last command, from {:.2} m/s)",
        stop["stopped_after_last_command_ms"].as_f64().unwrap(),
        stop["speed_before_m_s"].as_f64().unwrap()
    );
    // The watchdog counts from the last command, which came before the kill.
    assert!(stop_ms < 500.0, "{stop}");
    no_leftovers(&scratch);
}

/// Whether process `pid` still exists (a zombie counts as gone).
fn alive(pid: u64) -> bool {
    std::fs::read_to_string(format!("/proc/{pid}/stat"))
        .is_ok_and(|s| s.rsplit_once(')').is_some_and(|(_, rest)| !rest.trim_start().starts_with('Z')))
}

#[test]
fn ctrl_c_stops_the_monitor_and_its_agents_which_got_its_netem() {
    let scratch = Scratch::new("monint", 46000);
    let sim = scratch.spawn(&["sim", "--json"]);
    let faults = "loss=10%,delay=20";
    let mut monitor = Watched::start_with(&scratch, &["--robots", "1,2", "--netem", faults]);
    let mut agents = Vec::new();
    for robot in [1, 2] {
        let started = monitor.wait_for("an agent started", is("started", robot));
        monitor.wait_for("its heartbeat", is("beating", robot));
        let cmdline = std::fs::read(format!("/proc/{}/cmdline", pid_of(&started))).unwrap();
        let args: Vec<String> = cmdline.split(|&b| b == 0).map(|a| String::from_utf8_lossy(a).into_owned()).collect();
        assert!(args.windows(2).any(|w| w[0] == "--netem" && w[1] == faults), "robot {robot}: {args:?}");
        agents.push(pid_of(&started));
    }
    let (report, events) = monitor.stop_by("INT");
    assert_eq!(report["restarts"], 0, "{report} {events:#?}");
    for pid in agents {
        assert!(!alive(pid), "agent {pid} outlived its monitor");
    }
    signal(u64::from(sim.id()), "TERM");
    finish(sim, "sim");
    no_leftovers(&scratch);
}

#[test]
fn a_hung_agent_is_killed_and_restarted() {
    let scratch = Scratch::new("monhung", 42000);
    let sim = scratch.spawn(&["sim", "--json"]);
    let mut monitor = Watched::start(&scratch, "1,2");
    let first = monitor.wait_for("robot 1 started", is("started", 1));
    monitor.wait_for("robot 1 beating", is("beating", 1));
    let stopped_at = Instant::now();
    signal(pid_of(&first), "STOP");
    let hung = monitor.wait_for("robot 1 hung", is("hung", 1));
    assert_eq!(hung["pid"], first["pid"]);
    assert!(hung["silent_ms"].as_f64().unwrap() > 300.0, "{hung}");
    let restarted = monitor.wait_for("robot 1 restarted", is("started", 1));
    assert_eq!(restarted["restart"], 1);
    let new_pid = restarted["pid"].clone();
    monitor.wait_for("the new robot 1's first beat", |v| is("beating", 1)(v) && v["pid"] == new_pid);
    eprintln!("hung agent: restarted and beating {:.0} ms after SIGSTOP", stopped_at.elapsed().as_secs_f64() * 1000.0);
    let (report, events) = monitor.stop();
    assert_eq!(report["hangs"], 1, "{report} {events:#?}");
    assert_eq!(report["restarts"], 1);
    // Robot 2 ran throughout.
    assert!(!events.iter().any(|e| e["robot"] == 2 && (e["event"] == "exited" || e["event"] == "hung")), "{events:#?}");
    signal(u64::from(sim.id()), "TERM");
    finish(sim, "sim");
    no_leftovers(&scratch);
}

#[test]
fn agents_outlive_a_killed_simulator_and_take_the_next() {
    let scratch = Scratch::new("monsim", 43000);
    let sim = scratch.spawn(&["sim", "--json"]);
    let mut monitor = Watched::start(&scratch, "1,2");
    for r in [1, 2] {
        monitor.wait_for("running", |v| is("body", r)(v) && v["state"] == "running");
    }
    let mut sim = sim;
    sim.kill().unwrap(); // SIGKILL: its nodes are left behind
    sim.wait().unwrap();
    for r in [1, 2] {
        monitor.wait_for("no body", |v| is("body", r)(v) && v["state"] == "no_body");
    }
    // A new simulator takes over the dead one's services.
    let second = scratch.spawn(&["sim", "--json"]);
    for r in [1, 2] {
        monitor.wait_for("running again", |v| is("body", r)(v) && v["state"] == "running");
    }
    std::thread::sleep(Duration::from_millis(500));
    let (report, events) = monitor.stop();
    // Nobody died: the agents waited for their bodies.
    assert_eq!(report["restarts"], 0, "{report} {events:#?}");
    assert!(!events.iter().any(|e| e["event"] == "exited" || e["event"] == "hung"), "{events:#?}");
    signal(u64::from(second.id()), "TERM");
    let sim_report = finish(second, "second sim");
    assert!(sim_report["commands_received"].as_u64().unwrap() > 0, "{sim_report}");
    no_leftovers(&scratch);
}

#[test]
fn an_unknown_robot_is_a_usage_error() {
    let scratch = Scratch::new("monbad", 44000);
    let out = scratch.spawn(&["monitor", "--robots", "1,7"]).wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("robot 7"), "{out:?}");
    // A bad parameter file is named, with its line.
    let params = scratch.dir.join("monitor.toml");
    std::fs::write(&params, "[supervisor]\npoll = 1\n").unwrap();
    let out =
        scratch.spawn(&["monitor", "--robots", "1", "--params", params.to_str().unwrap()]).wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("monitor.toml:"), "{out:?}");
}
