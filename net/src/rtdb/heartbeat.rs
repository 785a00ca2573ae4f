//! An agent's cycle heartbeat on the local RTDB (thesis §3.2.1.2: the
//! monitor checks "if they have been active writing on the RTDB").
//!
//! Every agent loop iteration publishes one [`Beat`] on
//! `{domain}/robot-{team}-{id}/heartbeat`, whether or not its body is
//! there: a counter, what the agent is doing ([`AgentState`]), its process
//! id and its last localization estimate. A monitor subscribes to it to tell
//! a hung agent from a live one, and hands the last pose to a restarted
//! agent so that it resumes localization from there.
//!
//! No history is kept: an agent beats every loop iteration (about a
//! millisecond), so a watcher that joins late hears the next beat at once.

use std::time::Duration;

use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;
use serde::Serialize;
use touchline_agent::frames::Pose2;
use touchline_agent::worldstate::{RobotId, TeamColour};

use crate::rtdb::{self, RtdbError, Shutdown};
use crate::team::unix_now_us;

/// The heartbeat channel's name under the robot's services.
const CHANNEL: &str = "heartbeat";
/// Beats a subscriber holds before the oldest is overwritten: only the
/// newest matters.
const BEAT_BUFFER: usize = 2;
/// Nothing kept for late subscribers: the next beat comes within milliseconds.
const BEAT_HISTORY: usize = 0;
/// One agent per robot.
const MAX_PUBLISHERS: usize = 1;
/// The monitor, plus room for a logger.
const MAX_SUBSCRIBERS: usize = 2;

/// What the agent is doing when it beats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AgentState {
    /// Sensor frames arrive and the agent cycles on them.
    Running,
    /// No sensor frame for a while: the body (simulator or hardware
    /// process) is gone or silent. The agent waits for it.
    NoBody,
}

impl AgentState {
    fn to_byte(self) -> u8 {
        match self {
            AgentState::Running => 1,
            AgentState::NoBody => 2,
        }
    }

    fn from_byte(b: u8) -> Option<Self> {
        match b {
            1 => Some(AgentState::Running),
            2 => Some(AgentState::NoBody),
            _ => None,
        }
    }
}

/// One heartbeat, as the monitor reads it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Beat {
    /// Loop iterations since the agent started; goes up by one per beat.
    pub counter: u64,
    /// Wall clock when it was sent, µs since the Unix epoch.
    pub unix_us: u64,
    pub pid: u32,
    pub state: AgentState,
    /// The agent's last localization estimate (field frame), if any yet.
    pub pose: Option<Pose2>,
}

/// The sample in shared memory: plain old data, so any process can map it.
#[derive(Clone, Copy, Debug, Default, ZeroCopySend)]
#[repr(C)]
struct BeatSample {
    counter: u64,
    unix_us: u64,
    pose: [f64; 3],
    pid: u32,
    state: u8,
    pose_valid: u8,
}

impl BeatSample {
    fn from_beat(b: &Beat) -> Self {
        let pose = b.pose.map_or([0.0; 3], |p| [p.position.x, p.position.y, p.heading]);
        BeatSample {
            counter: b.counter,
            unix_us: b.unix_us,
            pose,
            pid: b.pid,
            state: b.state.to_byte(),
            pose_valid: u8::from(b.pose.is_some()),
        }
    }

    /// `None` for a sample no agent of ours could have written.
    fn to_beat(self) -> Option<Beat> {
        let state = AgentState::from_byte(self.state)?;
        let pose = match self.pose_valid {
            0 => None,
            1 if self.pose.iter().all(|v| v.is_finite()) => Some(Pose2::new(self.pose[0], self.pose[1], self.pose[2])),
            _ => return None,
        };
        Some(Beat { counter: self.counter, unix_us: self.unix_us, pid: self.pid, state, pose })
    }
}

type BeatService = PortFactory<ipc::Service, BeatSample, ()>;

fn open_service(
    domain: &str,
    team: TeamColour,
    id: RobotId,
    role: &str,
) -> Result<(Node<ipc::Service>, BeatService, u64), RtdbError> {
    let (node, removed) = rtdb::create_node(domain, team, id, role)?;
    let name =
        ServiceName::new(&rtdb::service_name(domain, team, id, CHANNEL)).map_err(rtdb::ipc_error("name a service"))?;
    let service = node
        .service_builder(&name)
        .publish_subscribe::<BeatSample>()
        .subscriber_max_buffer_size(BEAT_BUFFER)
        .history_size(BEAT_HISTORY)
        .max_publishers(MAX_PUBLISHERS)
        .max_subscribers(MAX_SUBSCRIBERS)
        .enable_safe_overflow(true)
        .open_or_create()
        .map_err(rtdb::ipc_error("open or create the heartbeat service"))?;
    Ok((node, service, removed))
}

/// The agent's end: one beat per loop iteration.
pub struct HeartbeatPublisher {
    // Declared before the service and node it belongs to, so dropped first.
    publisher: Publisher<ipc::Service, BeatSample, ()>,
    _service: BeatService,
    _node: Node<ipc::Service>,
    counter: u64,
    stale_nodes_removed: u64,
}

impl HeartbeatPublisher {
    pub fn open(domain: &str, team: TeamColour, id: RobotId) -> Result<Self, RtdbError> {
        let (node, service, removed) = open_service(domain, team, id, "heart")?;
        let publisher = service
            .publisher_builder()
            .create()
            .map_err(rtdb::ipc_error("create the heartbeat publisher (is another agent already this robot?)"))?;
        Ok(Self { publisher, _service: service, _node: node, counter: 0, stale_nodes_removed: removed })
    }

    /// Publishes the next beat.
    pub fn beat(&mut self, state: AgentState, pose: Option<Pose2>) -> Result<Beat, RtdbError> {
        self.counter += 1;
        let beat = Beat { counter: self.counter, unix_us: unix_now_us(), pid: std::process::id(), state, pose };
        let sample = self.publisher.loan_uninit().map_err(rtdb::ipc_error("loan a heartbeat sample"))?;
        sample.write_payload(BeatSample::from_beat(&beat)).send().map_err(rtdb::ipc_error("send a heartbeat"))?;
        Ok(beat)
    }

    /// Beats sent so far.
    pub fn count(&self) -> u64 {
        self.counter
    }

    /// Dead iceoryx2 nodes (of killed processes) this one removed on opening.
    pub fn stale_nodes_removed(&self) -> u64 {
        self.stale_nodes_removed
    }
}

/// The monitor's end: the newest beat of one robot's agent.
pub struct HeartbeatWatch {
    subscriber: Subscriber<ipc::Service, BeatSample, ()>,
    _service: BeatService,
    node: Node<ipc::Service>,
    rejected: u64,
}

impl HeartbeatWatch {
    pub fn open(domain: &str, team: TeamColour, id: RobotId) -> Result<Self, RtdbError> {
        let (node, service, _) = open_service(domain, team, id, "watch")?;
        let subscriber =
            service.subscriber_builder().create().map_err(rtdb::ipc_error("create the heartbeat subscriber"))?;
        if node.wait(Duration::ZERO).is_err() {
            rtdb::note_shutdown();
        }
        Ok(Self { subscriber, _service: service, node, rejected: 0 })
    }

    /// The newest beat since the last call, without blocking; samples that
    /// are not a beat are dropped and counted in [`Self::rejected`].
    pub fn latest(&mut self) -> Result<Option<Beat>, RtdbError> {
        let mut newest = None;
        while let Some(sample) = self.subscriber.receive().map_err(rtdb::ipc_error("receive a heartbeat"))? {
            match sample.payload().to_beat() {
                Some(b) => newest = Some(b),
                None => self.rejected += 1,
            }
        }
        Ok(newest)
    }

    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// Sleeps for `period`; `Err(Shutdown)` once SIGINT or SIGTERM arrived.
    pub fn wait(&self, period: Duration) -> Result<(), Shutdown> {
        rtdb::wait_on(&self.node, period)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rtdb::remove_domain_files;

    fn unique_domain(test: &str) -> String {
        format!("h{}-{test}-{}", std::process::id(), unix_now_us() % 1_000_000)
    }

    #[test]
    fn beats_reach_the_watch_with_state_and_pose() {
        let domain = unique_domain("beats");
        {
            let mut heart = HeartbeatPublisher::open(&domain, TeamColour::Cyan, 1).unwrap();
            let mut watch = HeartbeatWatch::open(&domain, TeamColour::Cyan, 1).unwrap();
            assert_eq!(watch.latest().unwrap(), None);
            heart.beat(AgentState::NoBody, None).unwrap();
            let pose = Pose2::new(1.5, -2.0, 0.25);
            heart.beat(AgentState::Running, Some(pose)).unwrap();
            let got = watch.latest().unwrap().unwrap();
            assert_eq!(got.counter, 2, "the newest beat");
            assert_eq!(got.state, AgentState::Running);
            assert_eq!(got.pose, Some(pose));
            assert_eq!(got.pid, std::process::id());
            assert_eq!(watch.latest().unwrap(), None, "taking drains");
            assert_eq!(heart.count(), 2);
        }
        remove_domain_files(&domain).unwrap();
    }

    #[test]
    fn a_second_heart_for_one_robot_is_refused() {
        let domain = unique_domain("twice");
        {
            let _first = HeartbeatPublisher::open(&domain, TeamColour::Cyan, 3).unwrap();
            assert!(matches!(HeartbeatPublisher::open(&domain, TeamColour::Cyan, 3), Err(RtdbError::Ipc { .. })));
        }
        remove_domain_files(&domain).unwrap();
    }

    #[test]
    fn samples_no_agent_writes_are_refused() {
        let ok = Beat { counter: 1, unix_us: 2, pid: 3, state: AgentState::Running, pose: None };
        assert_eq!(BeatSample::from_beat(&ok).to_beat(), Some(ok));
        let bad_state = BeatSample { state: 9, ..BeatSample::from_beat(&ok) };
        assert_eq!(bad_state.to_beat(), None);
        let bad_flag = BeatSample { pose_valid: 7, ..BeatSample::from_beat(&ok) };
        assert_eq!(bad_flag.to_beat(), None);
        let nan_pose = BeatSample { pose_valid: 1, pose: [f64::NAN, 0.0, 0.0], ..BeatSample::from_beat(&ok) };
        assert_eq!(nan_pose.to_beat(), None);
    }
}
