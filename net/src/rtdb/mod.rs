//! The local RTDB between one robot's body (the simulator, or the hardware
//! process) and its agent: iceoryx2 publish-subscribe over shared memory.
//! Beside the link, [`heartbeat`]: each agent's cycle heartbeat on it
//! (thesis §3.2.1.2).
//!
//! Each robot has one service pair, `{domain}/robot-{team}-{id}/sensors`
//! (body → agent, [`SensorFrame`]) and `…/actuators` (agent → body,
//! [`ActuatorCommand`]). Samples are byte slices holding the codec's
//! datagrams, so there is one wire format and the same validation on both
//! transports.
//!
//! # Domains and iceoryx2's files
//!
//! A domain isolates a set of processes completely: it becomes the iceoryx2
//! file-name prefix `tl_{domain}_` (through [`Config`]), so concurrent tests or
//! matches on one machine neither see each other's services nor clean up each
//! other's "dead" nodes. iceoryx2 0.10 keeps
//!
//! - node and service descriptions as files under its root path,
//!   `/tmp/iceoryx2/` on Linux (`nodes/<node id>/…`, `nodes/<prefix>….node_monitor`,
//!   `services/<prefix><hash>.service`), and
//! - shared memory (data segments, connections, dynamic service state) as
//!   POSIX shared-memory objects, which Linux shows in `/dev/shm/<prefix>…`.
//!
//! Dropping a link removes all of them, except one object iceoryx2 keeps on
//! purpose: the per-domain node counter `…node.<version>.global_mgmt`, which
//! it uses to make node ids unique. [`leftover_service_files`] lists what is
//! left of a domain apart from that counter, for tests that check clean
//! shutdown; [`remove_domain_files`] deletes everything, counter included,
//! once no process uses the domain any more. [`stale_domains`] sweeps the
//! embedded domains of processes killed before they could.

pub mod heartbeat;
pub mod humanoid_link;
pub mod stale_domains;

pub use humanoid_link::{HumanoidAgentLink, HumanoidBodyLink};
pub use stale_domains::{StaleSweep, embedded_domain, remove_stale_embedded_domains};

use std::path::{Path as StdPath, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;
use iceoryx2_bb_posix::signal::NonFatalFetchableSignal;
use touchline_agent::messages::{ActuatorCommand, SensorFrame};
use touchline_agent::worldstate::{RobotId, TeamColour};

use crate::codec::{self, Body, MAX_DATAGRAM};
use crate::team::unix_now_us;

/// Longest accepted domain name: it becomes part of every iceoryx2 file
/// name, which must stay within the file-system's name limit.
pub const MAX_DOMAIN_LEN: usize = 32;
/// Prefix of every iceoryx2 file Touchline creates, before the domain.
const PREFIX_HEAD: &str = "tl_";
/// Ends the domain in the prefix. Domains cannot contain it, so no domain's
/// prefix is a prefix of another's.
const PREFIX_END: char = '_';
/// Suffix of the node counter iceoryx2 deliberately never removes.
const NODE_COUNTER_SUFFIX: &str = ".global_mgmt";
/// Where Linux shows POSIX shared-memory objects.
const SHM_DIR: &str = "/dev/shm";
/// How deep under the iceoryx2 root its files can be (`nodes/<id>/<file>`).
const ROOT_SCAN_DEPTH: usize = 3;

/// Frames an agent has not yet taken, at most; older ones are overwritten,
/// since the agent only wants the latest.
const SENSOR_BUFFER: usize = 4;
/// Commands a body has not yet taken, at most; older ones are overwritten.
const COMMAND_BUFFER: usize = 4;
/// One body and one agent per robot: a second publisher would mean two
/// processes think they are the same robot, which must fail loudly.
const MAX_PUBLISHERS: usize = 1;
/// The peer, plus room for a local monitor or logger.
const MAX_SUBSCRIBERS: usize = 2;

/// Set once any link has seen SIGINT or SIGTERM. iceoryx2 reports a signal
/// to only the first waiter; this keeps it for every link in the process.
static SHUTDOWN: AtomicBool = AtomicBool::new(false);

/// Why an RTDB link could not be opened or used.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum RtdbError {
    #[error("invalid RTDB domain {0:?}: use 1 to {MAX_DOMAIN_LEN} ASCII letters, digits or '-'")]
    InvalidDomain(String),
    #[error("iceoryx2 could not {action}: {detail}")]
    Ipc { action: &'static str, detail: String },
}

/// Maps an iceoryx2 error to [`RtdbError::Ipc`], naming what we were doing.
pub(crate) fn ipc_error<E: std::fmt::Debug>(action: &'static str) -> impl FnOnce(E) -> RtdbError {
    move |e| RtdbError::Ipc { action, detail: format!("{e:?}") }
}

/// A SIGINT or SIGTERM was received: the process should shut down.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("shutdown requested (SIGINT or SIGTERM)")]
pub struct Shutdown;

/// Whether SIGINT or SIGTERM has been seen by any link's [`BodyLink::wait`]
/// or [`AgentLink::wait`] in this process.
pub fn shutdown_requested() -> bool {
    SHUTDOWN.load(Ordering::Relaxed)
}

/// Whether SIGINT or SIGTERM has come, for a loop that waits on no link
/// (a LoLA socket's): asks iceoryx2's handler, as a link's wait would.
pub fn poll_shutdown() -> bool {
    install_signal_handlers() || shutdown_requested()
}

/// Has iceoryx2 install its signal handlers now; true if SIGINT or SIGTERM
/// had already come. iceoryx2 replaces whatever handlers it finds when it
/// first needs its own (a node's first wait, on any thread), so a process
/// with handlers of its own calls this before registering them: they then
/// chain to iceoryx2's, and both see the signal.
pub fn install_signal_handlers() -> bool {
    // Asking for the last signal creates iceoryx2's handler; it also forgets
    // that signal, so keep it for this process's links.
    let last = iceoryx2_bb_posix::signal::SignalHandler::last_signal();
    let terminating = matches!(last, Some(NonFatalFetchableSignal::Interrupt | NonFatalFetchableSignal::Terminate));
    if terminating {
        note_shutdown();
    }
    terminating
}

type ByteService = PortFactory<ipc::Service, [u8], ()>;
type BytePublisher = Publisher<ipc::Service, [u8], ()>;
type ByteSubscriber = Subscriber<ipc::Service, [u8], ()>;

/// Checks a domain name and returns its iceoryx2 file-name prefix.
fn domain_prefix(domain: &str) -> Result<String, RtdbError> {
    let valid = !domain.is_empty()
        && domain.len() <= MAX_DOMAIN_LEN
        && domain.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'-');
    if valid {
        Ok(format!("{PREFIX_HEAD}{domain}{PREFIX_END}"))
    } else {
        Err(RtdbError::InvalidDomain(domain.to_string()))
    }
}

/// iceoryx2's configuration for a domain: defaults, with the domain prefix.
/// Defaults rather than iceoryx2's global config file, so that every
/// Touchline process agrees on the root path whatever the machine has.
fn domain_config(domain: &str) -> Result<Config, RtdbError> {
    let prefix = domain_prefix(domain)?;
    let mut config = Config::default();
    config.global.prefix = FileName::new(prefix.as_bytes()).map_err(ipc_error("name files"))?;
    // A process killed with SIGKILL leaves its node behind, and with it its
    // publisher, which with one publisher per robot would lock its restart
    // out. [`create_node`] removes dead nodes itself (so it can count them);
    // opening a service removes any still left.
    config.global.node.cleanup_dead_nodes_on_creation = false;
    config.global.service.cleanup_dead_nodes_on_open = true;
    Ok(config)
}

/// A node of one robot in `domain`, named `touchline-{role}-{team}-{id}`,
/// after removing the dead nodes of killed processes in the domain; also
/// returns how many it removed.
pub(crate) fn create_node(
    domain: &str,
    team: TeamColour,
    id: RobotId,
    role: &str,
) -> Result<(Node<ipc::Service>, u64), RtdbError> {
    let config = domain_config(domain)?;
    let node_name =
        NodeName::new(&format!("touchline-{role}-{}-{id}", team_name(team))).map_err(ipc_error("name the node"))?;
    let node = NodeBuilder::new()
        .name(&node_name)
        .config(&config)
        .create::<ipc::Service>()
        .map_err(ipc_error("create a node"))?;
    let cleaned = node.try_cleanup_dead_nodes();
    Ok((node, cleaned.cleanups))
}

/// Records that a signal ended (or will end) a wait.
pub(crate) fn note_shutdown() {
    SHUTDOWN.store(true, Ordering::Relaxed);
}

/// Sleeps on `node` for `period`; `Err(Shutdown)` once SIGINT or SIGTERM arrived.
pub(crate) fn wait_on(node: &Node<ipc::Service>, period: Duration) -> Result<(), Shutdown> {
    if SHUTDOWN.load(Ordering::Relaxed) {
        return Err(Shutdown);
    }
    // Both failures (SIGINT interrupting the sleep, SIGTERM seen after it)
    // mean the same to us.
    node.wait(period).map_err(|_| {
        note_shutdown();
        Shutdown
    })
}

fn team_name(team: TeamColour) -> &'static str {
    match team {
        TeamColour::Cyan => "cyan",
        TeamColour::Magenta => "magenta",
    }
}

/// The service name of one robot's channel, e.g. `lab/robot-cyan-3/sensors`.
pub fn service_name(domain: &str, team: TeamColour, id: RobotId, channel: &str) -> String {
    format!("{domain}/robot-{}-{id}/{channel}", team_name(team))
}

/// One direction of a robot's RTDB.
pub(crate) struct Channel {
    pub(crate) name: &'static str,
    /// Samples a subscriber holds before the oldest is overwritten.
    pub(crate) buffer: usize,
}

const SENSORS: Channel = Channel { name: "sensors", buffer: SENSOR_BUFFER };
const ACTUATORS: Channel = Channel { name: "actuators", buffer: COMMAND_BUFFER };

/// The iceoryx2 node and both services of one robot; shared by both ends.
pub(crate) struct Endpoint {
    // Ports are declared (and so dropped) before the services and the node
    // they belong to.
    publisher: BytePublisher,
    subscriber: ByteSubscriber,
    _published: ByteService,
    _subscribed: ByteService,
    node: Node<ipc::Service>,
    pub(crate) rejected: u64,
    pub(crate) stale_nodes_removed: u64,
}

impl Endpoint {
    pub(crate) fn open(
        domain: &str,
        team: TeamColour,
        id: RobotId,
        role: &str,
        publish_to: Channel,
        subscribe_to: Channel,
    ) -> Result<Self, RtdbError> {
        let (node, stale_nodes_removed) = create_node(domain, team, id, role)?;
        let published = open_service(&node, &service_name(domain, team, id, publish_to.name), publish_to.buffer)?;
        let subscribed = open_service(&node, &service_name(domain, team, id, subscribe_to.name), subscribe_to.buffer)?;
        let publisher = published
            .publisher_builder()
            .initial_max_slice_len(MAX_DATAGRAM)
            .create()
            .map_err(ipc_error("create a publisher (is another process already this robot?)"))?;
        let subscriber = subscribed.subscriber_builder().create().map_err(ipc_error("create a subscriber"))?;
        // iceoryx2 installs its SIGINT/SIGTERM handlers on the first wait;
        // do it now, so a signal before the first cycle is not fatal.
        if node.wait(Duration::ZERO).is_err() {
            note_shutdown();
        }
        Ok(Self {
            publisher,
            subscriber,
            _published: published,
            _subscribed: subscribed,
            node,
            rejected: 0,
            stale_nodes_removed,
        })
    }

    pub(crate) fn publish(&self, bytes: &[u8]) -> Result<(), RtdbError> {
        let sample = self.publisher.loan_slice_uninit(bytes.len()).map_err(ipc_error("loan a sample"))?;
        sample.write_from_slice(bytes).send().map_err(ipc_error("send a sample"))?;
        Ok(())
    }

    /// Drains the subscriber, keeping the bodies `pick` accepts and counting
    /// the rest as rejected.
    pub(crate) fn drain<T>(&mut self, pick: impl Fn(Body) -> Option<T>) -> Result<Vec<T>, RtdbError> {
        let mut out = Vec::new();
        while let Some(sample) = self.subscriber.receive().map_err(ipc_error("receive a sample"))? {
            match codec::decode(sample.payload()).ok().and_then(|d| pick(d.body)) {
                Some(v) => out.push(v),
                None => self.rejected += 1,
            }
        }
        Ok(out)
    }

    pub(crate) fn wait(&self, period: Duration) -> Result<(), Shutdown> {
        wait_on(&self.node, period)
    }
}

fn open_service(node: &Node<ipc::Service>, name: &str, buffer: usize) -> Result<ByteService, RtdbError> {
    let name = ServiceName::new(name).map_err(ipc_error("name a service"))?;
    // Both ends ask for identical settings, so whichever comes first creates
    // the service and the other opens it.
    node.service_builder(&name)
        .publish_subscribe::<[u8]>()
        .subscriber_max_buffer_size(buffer)
        .history_size(0)
        .max_publishers(MAX_PUBLISHERS)
        .max_subscribers(MAX_SUBSCRIBERS)
        .enable_safe_overflow(true)
        .open_or_create()
        .map_err(ipc_error("open or create a service"))
}

/// The body's end: publishes sensor frames, takes actuator commands.
pub struct BodyLink {
    endpoint: Endpoint,
}

impl BodyLink {
    /// Opens robot `id` of `team` in `domain`, whether or not its agent is up.
    pub fn open(domain: &str, team: TeamColour, id: RobotId) -> Result<Self, RtdbError> {
        Ok(Self { endpoint: Endpoint::open(domain, team, id, "body", SENSORS, ACTUATORS)? })
    }

    /// Publishes a frame, stamped with the wall clock. Point lists beyond the
    /// codec's caps are thinned (see [`codec::encode_sensor_frame`]).
    pub fn publish_sensors(&self, frame: &SensorFrame) -> Result<(), RtdbError> {
        self.endpoint.publish(&codec::encode_sensor_frame(frame, unix_now_us()))
    }

    /// All commands that arrived since the last call, oldest first, without
    /// blocking. Malformed samples are dropped and counted in [`Self::rejected`].
    pub fn take_commands(&mut self) -> Result<Vec<ActuatorCommand>, RtdbError> {
        self.endpoint.drain(|body| match body {
            Body::ActuatorCommand(c) => Some(c),
            _ => None,
        })
    }

    /// The newest command since the last call, discarding older ones.
    pub fn latest_command(&mut self) -> Result<Option<ActuatorCommand>, RtdbError> {
        Ok(self.take_commands()?.pop())
    }

    /// Samples dropped because they did not decode to an actuator command.
    pub fn rejected(&self) -> u64 {
        self.endpoint.rejected
    }

    /// Dead nodes (of killed processes) removed when this link opened.
    pub fn stale_nodes_removed(&self) -> u64 {
        self.endpoint.stale_nodes_removed
    }

    /// Sleeps for `period`; `Err(Shutdown)` once SIGINT or SIGTERM arrived.
    pub fn wait(&self, period: Duration) -> Result<(), Shutdown> {
        self.endpoint.wait(period)
    }
}

/// The agent's end: publishes actuator commands, takes sensor frames.
pub struct AgentLink {
    endpoint: Endpoint,
}

impl AgentLink {
    /// Opens robot `id` of `team` in `domain`, whether or not its body is up.
    pub fn open(domain: &str, team: TeamColour, id: RobotId) -> Result<Self, RtdbError> {
        Ok(Self { endpoint: Endpoint::open(domain, team, id, "agent", ACTUATORS, SENSORS)? })
    }

    pub fn publish_command(&self, command: &ActuatorCommand) -> Result<(), RtdbError> {
        self.endpoint.publish(&codec::encode_actuator_command(command, unix_now_us()))
    }

    /// All frames that arrived since the last call (at most the newest
    /// few), oldest first, without blocking.
    pub fn take_sensors(&mut self) -> Result<Vec<SensorFrame>, RtdbError> {
        self.endpoint.drain(|body| match body {
            Body::SensorFrame(f) => Some(f),
            _ => None,
        })
    }

    /// The newest frame since the last call, discarding older ones.
    pub fn latest_sensors(&mut self) -> Result<Option<SensorFrame>, RtdbError> {
        Ok(self.take_sensors()?.pop())
    }

    /// Samples dropped because they did not decode to a sensor frame.
    pub fn rejected(&self) -> u64 {
        self.endpoint.rejected
    }

    /// Dead nodes (of killed processes) removed when this link opened.
    pub fn stale_nodes_removed(&self) -> u64 {
        self.endpoint.stale_nodes_removed
    }

    /// Sleeps for `period`; `Err(Shutdown)` once SIGINT or SIGTERM arrived.
    pub fn wait(&self, period: Duration) -> Result<(), Shutdown> {
        self.endpoint.wait(period)
    }
}

fn std_path(p: &Path) -> PathBuf {
    PathBuf::from(String::from_utf8_lossy(p.as_bytes()).into_owned())
}

/// Every file of `domain` under the iceoryx2 root and in shared memory.
fn domain_files(domain: &str) -> Vec<PathBuf> {
    let (Ok(prefix), Ok(config)) = (domain_prefix(domain), domain_config(domain)) else {
        return Vec::new(); // an invalid domain can never have had files
    };
    let mut found = Vec::new();
    collect_prefixed(&std_path(config.global.root_path()), &prefix, ROOT_SCAN_DEPTH, &mut found);
    collect_prefixed(StdPath::new(SHM_DIR), &prefix, 1, &mut found);
    found.sort();
    found
}

fn collect_prefixed(dir: &StdPath, prefix: &str, depth: usize, found: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        if is_dir {
            if depth > 1 {
                collect_prefixed(&path, prefix, depth - 1, found);
            }
        } else if entry.file_name().to_string_lossy().starts_with(prefix) {
            found.push(path);
        }
    }
}

/// Files iceoryx2 left behind for `domain`: empty once every node of the
/// domain has been dropped or its process has exited normally. The node
/// counter iceoryx2 keeps on purpose is not listed.
pub fn leftover_service_files(domain: &str) -> Vec<PathBuf> {
    let mut files = domain_files(domain);
    files.retain(|p| !p.to_string_lossy().ends_with(NODE_COUNTER_SUFFIX));
    files
}

/// Deletes every iceoryx2 file of `domain`, node counter included, and
/// returns how many there were. Only for when no process uses the domain any
/// more (a test's teardown): a live process would lose its shared memory.
pub fn remove_domain_files(domain: &str) -> std::io::Result<usize> {
    let files = domain_files(domain);
    for f in &files {
        std::fs::remove_file(f)?;
    }
    Ok(files.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::tests::{sample_actuator_command, sample_sensor_frame};
    use touchline_agent::frames::Point2;

    /// A domain no other test (or earlier run) uses.
    fn unique_domain(test: &str) -> String {
        format!("t{}-{test}-{}", std::process::id(), unix_now_us() % 1_000_000)
    }

    #[test]
    fn body_and_agent_exchange_both_ways() {
        let domain = unique_domain("exchange");
        {
            let mut body = BodyLink::open(&domain, TeamColour::Cyan, 3).unwrap();
            let mut agent = AgentLink::open(&domain, TeamColour::Cyan, 3).unwrap();

            let frame = sample_sensor_frame();
            body.publish_sensors(&frame).unwrap();
            let got = agent.take_sensors().unwrap();
            assert_eq!(got.len(), 1);
            assert_eq!((got[0].robot, got[0].time), (frame.robot, frame.time));
            assert_eq!(got[0].line_points.len(), frame.line_points.len());
            assert!(agent.take_sensors().unwrap().is_empty(), "taking drains");

            let command = sample_actuator_command();
            agent.publish_command(&command).unwrap();
            agent.publish_command(&ActuatorCommand { frame_time: 1.0, ..command }).unwrap();
            let got = body.take_commands().unwrap();
            assert_eq!(got.iter().map(|c| c.frame_time).collect::<Vec<_>>(), vec![command.frame_time, 1.0]);
            assert_eq!(got[0].kick_speed, command.kick_speed);
            assert_eq!((body.rejected(), agent.rejected()), (0, 0));
        }
        remove_domain_files(&domain).unwrap();
    }

    #[test]
    fn agent_may_open_before_body() {
        let domain = unique_domain("order");
        {
            let mut agent = AgentLink::open(&domain, TeamColour::Magenta, 1).unwrap();
            let body = BodyLink::open(&domain, TeamColour::Magenta, 1).unwrap();
            body.publish_sensors(&SensorFrame { time: 7.0, ..Default::default() }).unwrap();
            assert_eq!(agent.latest_sensors().unwrap().map(|f| f.time), Some(7.0));
        }
        remove_domain_files(&domain).unwrap();
    }

    #[test]
    fn robots_and_domains_are_separate() {
        let domain = unique_domain("separate");
        let other_domain = unique_domain("separate-other");
        {
            let body = BodyLink::open(&domain, TeamColour::Cyan, 1).unwrap();
            let mut same = AgentLink::open(&domain, TeamColour::Cyan, 1).unwrap();
            let mut other_robot = AgentLink::open(&domain, TeamColour::Cyan, 2).unwrap();
            let mut other_team = AgentLink::open(&domain, TeamColour::Magenta, 1).unwrap();
            let mut other_domain = AgentLink::open(&other_domain, TeamColour::Cyan, 1).unwrap();
            body.publish_sensors(&SensorFrame::default()).unwrap();
            assert_eq!(same.take_sensors().unwrap().len(), 1);
            assert!(other_robot.take_sensors().unwrap().is_empty());
            assert!(other_team.take_sensors().unwrap().is_empty());
            assert!(other_domain.take_sensors().unwrap().is_empty());
        }
        remove_domain_files(&domain).unwrap();
        remove_domain_files(&other_domain).unwrap();
    }

    #[test]
    fn a_slow_agent_gets_the_newest_frames() {
        let domain = unique_domain("overflow");
        {
            let body = BodyLink::open(&domain, TeamColour::Cyan, 4).unwrap();
            let mut agent = AgentLink::open(&domain, TeamColour::Cyan, 4).unwrap();
            let frames = 3 * SENSOR_BUFFER;
            for t in 0..frames {
                body.publish_sensors(&SensorFrame { time: t as f64, ..Default::default() }).unwrap();
            }
            let times: Vec<f64> = agent.take_sensors().unwrap().iter().map(|f| f.time).collect();
            let want: Vec<f64> = (frames - SENSOR_BUFFER..frames).map(|t| t as f64).collect();
            assert_eq!(times, want);

            for t in 0..frames {
                body.publish_sensors(&SensorFrame { time: t as f64, ..Default::default() }).unwrap();
            }
            assert_eq!(agent.latest_sensors().unwrap().map(|f| f.time), Some((frames - 1) as f64));
            assert_eq!(agent.latest_sensors().unwrap(), None);
        }
        remove_domain_files(&domain).unwrap();
    }

    #[test]
    fn a_second_agent_for_one_robot_is_refused() {
        let domain = unique_domain("twice");
        {
            let _first = AgentLink::open(&domain, TeamColour::Cyan, 5).unwrap();
            assert!(matches!(AgentLink::open(&domain, TeamColour::Cyan, 5), Err(RtdbError::Ipc { .. })));
        }
        remove_domain_files(&domain).unwrap();
    }

    #[test]
    fn malformed_samples_are_counted_and_dropped() {
        let domain = unique_domain("malformed");
        {
            let body = BodyLink::open(&domain, TeamColour::Cyan, 6).unwrap();
            let mut agent = AgentLink::open(&domain, TeamColour::Cyan, 6).unwrap();
            body.endpoint.publish(b"garbage").unwrap();
            // Well-formed, but a command has no business on the sensor channel.
            body.endpoint.publish(&codec::encode_actuator_command(&sample_actuator_command(), 0)).unwrap();
            body.publish_sensors(&SensorFrame { ball_candidates: vec![Point2::new(1.0, 2.0)], ..Default::default() })
                .unwrap();
            let got = agent.take_sensors().unwrap();
            assert_eq!(got.len(), 1);
            assert_eq!(got[0].ball_candidates.len(), 1);
            assert_eq!(agent.rejected(), 2);
        }
        remove_domain_files(&domain).unwrap();
    }

    #[test]
    fn dropping_both_ends_leaves_no_files() {
        let domain = unique_domain("cleanup");
        let body = BodyLink::open(&domain, TeamColour::Cyan, 7).unwrap();
        let agent = AgentLink::open(&domain, TeamColour::Cyan, 7).unwrap();
        body.publish_sensors(&sample_sensor_frame()).unwrap();
        agent.publish_command(&sample_actuator_command()).unwrap();
        // The check must be able to see the files, or an empty answer below proves nothing.
        let open_files = leftover_service_files(&domain);
        assert!(open_files.iter().any(|p| p.to_string_lossy().ends_with(".service")), "{open_files:?}");
        assert!(open_files.iter().any(|p| p.starts_with(SHM_DIR)), "{open_files:?}");

        drop(agent);
        assert!(!leftover_service_files(&domain).is_empty(), "the body still holds the services");
        drop(body);
        assert_eq!(leftover_service_files(&domain), Vec::<PathBuf>::new());
        // Only the node counter remains, and teardown removes it.
        assert_eq!(remove_domain_files(&domain).unwrap(), 1);
        assert!(domain_files(&domain).is_empty());
    }

    #[test]
    fn bad_domains_are_refused() {
        for bad in ["", "has space", "under_score", "slash/y", "dot.ted", &"x".repeat(MAX_DOMAIN_LEN + 1)] {
            assert!(matches!(BodyLink::open(bad, TeamColour::Cyan, 1), Err(RtdbError::InvalidDomain(_))), "{bad:?}");
            assert!(leftover_service_files(bad).is_empty());
        }
        assert!(domain_prefix(&"x".repeat(MAX_DOMAIN_LEN)).is_ok());
    }

    #[test]
    fn domain_prefixes_do_not_overlap() {
        // "a-b" must not be cleaned up or listed as part of "a".
        let a = domain_prefix("a").unwrap();
        let ab = domain_prefix("a-b").unwrap();
        assert!(!ab.starts_with(&a) && !a.starts_with(&ab));
    }

    /// Environment variable that turns [`signal_child`] from a no-op into the
    /// child process of [`sigterm_ends_wait_and_cleans_up`].
    const CHILD_DOMAIN_ENV: &str = "TOUCHLINE_NET_SIGNAL_CHILD_DOMAIN";
    const CHILD_READY: &str = "child-ready";
    const CHILD_PERIOD: Duration = Duration::from_millis(10);
    /// The child gives up (and fails) if no signal comes within this many periods.
    const CHILD_MAX_CYCLES: u32 = 1000;

    /// Run only as a child process by [`sigterm_ends_wait_and_cleans_up`].
    #[test]
    #[ignore = "child process of sigterm_ends_wait_and_cleans_up"]
    fn signal_child() {
        let Ok(domain) = std::env::var(CHILD_DOMAIN_ENV) else {
            return;
        };
        let body = BodyLink::open(&domain, TeamColour::Cyan, 8).unwrap();
        let agent = AgentLink::open(&domain, TeamColour::Cyan, 8).unwrap();
        println!("{CHILD_READY}");
        for _ in 0..CHILD_MAX_CYCLES {
            if agent.wait(CHILD_PERIOD).is_err() {
                // Every other link of the process sees the shutdown too.
                assert_eq!(body.wait(CHILD_PERIOD), Err(Shutdown));
                assert!(shutdown_requested());
                return;
            }
        }
        panic!("no shutdown signal arrived");
    }

    /// Environment variable that turns [`killed_child`] from a no-op into the
    /// child process of [`a_killed_agent_can_be_restarted`].
    const KILLED_DOMAIN_ENV: &str = "TOUCHLINE_NET_KILLED_CHILD_DOMAIN";

    /// Run only as a child process by [`a_killed_agent_can_be_restarted`]:
    /// opens robot 9's agent end and waits to be killed.
    #[test]
    #[ignore = "child process of a_killed_agent_can_be_restarted"]
    fn killed_child() {
        let Ok(domain) = std::env::var(KILLED_DOMAIN_ENV) else {
            return;
        };
        let agent = AgentLink::open(&domain, TeamColour::Cyan, 9).unwrap();
        let _heart = crate::rtdb::heartbeat::HeartbeatPublisher::open(&domain, TeamColour::Cyan, 9).unwrap();
        println!("{CHILD_READY}");
        for _ in 0..CHILD_MAX_CYCLES {
            let _ = agent.wait(CHILD_PERIOD);
        }
    }

    #[test]
    fn a_killed_agent_can_be_restarted() {
        let domain = unique_domain("killed");
        {
            // The body outlives the agent, as the simulator does.
            let body = BodyLink::open(&domain, TeamColour::Cyan, 9).unwrap();
            let (mut child, _stdout) = spawn_ready_child("rtdb::tests::killed_child", KILLED_DOMAIN_ENV, &domain);
            // While it lives, the robot's one publisher slot is taken.
            assert!(AgentLink::open(&domain, TeamColour::Cyan, 9).is_err());
            child.kill().unwrap(); // SIGKILL: no clean-up of its own
            child.wait().unwrap();
            let mut agent = AgentLink::open(&domain, TeamColour::Cyan, 9).unwrap();
            assert!(agent.stale_nodes_removed() >= 1, "the dead agent's nodes were removed");
            let heart = crate::rtdb::heartbeat::HeartbeatPublisher::open(&domain, TeamColour::Cyan, 9);
            assert!(heart.is_ok(), "{:?}", heart.err());
            // And the restarted agent talks to the body that stayed.
            body.publish_sensors(&SensorFrame { time: 3.0, ..Default::default() }).unwrap();
            assert_eq!(agent.latest_sensors().unwrap().map(|f| f.time), Some(3.0));
        }
        remove_domain_files(&domain).unwrap();
    }

    /// Runs the ignored test `name` of this binary as a child process with
    /// `env` = `domain`, and returns it and its output once it says it is ready.
    fn spawn_ready_child(
        name: &str,
        env: &str,
        domain: &str,
    ) -> (std::process::Child, std::io::BufReader<std::process::ChildStdout>) {
        use std::io::{BufRead, BufReader};
        use std::process::{Command, Stdio};
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args(["--exact", name, "--ignored", "--nocapture", "--test-threads=1"])
            .env(env, domain)
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        while !line.contains(CHILD_READY) {
            line.clear();
            assert!(stdout.read_line(&mut line).unwrap() > 0, "child exited before it was ready");
        }
        (child, stdout)
    }

    #[test]
    fn sigterm_ends_wait_and_cleans_up() {
        let domain = unique_domain("sigterm");
        let (mut child, mut stdout) = spawn_ready_child("rtdb::tests::signal_child", CHILD_DOMAIN_ENV, &domain);
        assert!(!leftover_service_files(&domain).is_empty());
        let killed = std::process::Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
        assert!(killed.success());
        // Keep reading, so the child never writes into a closed pipe.
        std::io::copy(&mut stdout, &mut std::io::sink()).unwrap();
        let status = child.wait().unwrap();
        assert!(status.success(), "child failed: {status:?}");
        assert_eq!(leftover_service_files(&domain), Vec::<PathBuf>::new());
        remove_domain_files(&domain).unwrap();
    }
}
