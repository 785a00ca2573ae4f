//! The MSL RefBox over TCP (DESIGN.md "MSL RefBox"; thesis §3.2.1.5): the basestation's
//! client ([`RefBoxClient`]), which hears the referee's commands, relays
//! them and answers with the team's world state, and the MSL referee
//! simulator ([`RefBoxServer`]), which sends commands to its clients and
//! collects their world states.
//!
//! Both sides are non-blocking and never panic on what the peer sends:
//! bad frames and messages are counted and skipped, and the client
//! reconnects, with a growing back-off, whenever the connection drops.
//! Parameters come from `assets/referee/refbox.toml`; the defaults stay on
//! loopback.

use std::io::{self, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};

use crate::referee::refbox::{
    FrameDecoder, RefBoxCommand, RefBoxError, WorldState, encode_command, encode_worldstate, parse_command,
    parse_worldstate,
};
use crate::team::netem::NetemParams;
use crate::team::schedule::Schedule;
use crate::team::stream_netem::{RetransmitParams, StreamNetem, StreamNetemStats};

/// The built-in parameters.
pub const BUILTIN_PARAMS: &str = include_str!("../../../assets/referee/refbox.toml");

/// Bytes read from a socket at a time.
const READ_CHUNK: usize = 4096;

/// The basestation's connection to the RefBox.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefBoxClientParams {
    pub server: SocketAddr,
    /// Longest wait for one connection attempt, s (it waits on its own
    /// thread, never the caller's).
    pub connect_timeout: f64,
    /// First wait before reconnecting, s; it doubles after each failure...
    pub reconnect_min: f64,
    /// ...up to this, s.
    pub reconnect_max: f64,
    /// Seconds between world states from [`RefBoxClient::tick`]; the RefBox
    /// wants 10 Hz or more.
    pub worldstate_period: f64,
    /// Longest command frame, bytes.
    pub max_frame: usize,
    /// Unsent bytes above which new world states are dropped.
    pub max_outbox: usize,
    /// Most bytes read per poll, so a flooding peer cannot hold the caller.
    pub read_budget: usize,
    /// How a lost segment is retried under `--netem` ([`RefBoxClient::set_netem`]).
    pub netem_retransmit: RetransmitParams,
}

/// The MSL referee simulator's listening socket.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefBoxServerParams {
    pub bind: SocketAddr,
    /// Longest world-state frame, bytes.
    pub max_frame: usize,
    /// Unsent bytes above which a client that does not read is dropped.
    pub max_outbox: usize,
    /// Most bytes read per client per poll.
    pub read_budget: usize,
}

/// `assets/referee/refbox.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefBoxParams {
    pub client: RefBoxClientParams,
    pub server: RefBoxServerParams,
    /// How `targetTeam` names each team.
    pub teams: crate::referee::referee_signal::RefBoxTeams,
}

impl RefBoxParams {
    /// Parses and checks the parameters; errors name the file and field.
    pub fn from_toml(text: &str, source: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source)?;
        let c = &p.client;
        let seconds = [
            ("client.connect_timeout", c.connect_timeout, 0.001, 60.0),
            ("client.reconnect_min", c.reconnect_min, 0.001, 60.0),
            ("client.reconnect_max", c.reconnect_max, c.reconnect_min, 600.0),
            ("client.worldstate_period", c.worldstate_period, 0.001, 0.1),
            ("client.netem_retransmit.timeout_s", c.netem_retransmit.timeout_s, 0.001, 60.0),
        ];
        for (name, v, lo, hi) in seconds {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(invalid(source, format!("{name} {v} s is not in {lo}..={hi} s")));
            }
        }
        let ip = c.server.ip();
        if ip.is_multicast() || ip.is_unspecified() || c.server.port() == 0 {
            return Err(invalid(source, format!("client.server {} is not one host and port", c.server)));
        }
        let sizes = [
            ("client.max_frame", c.max_frame),
            ("client.max_outbox", c.max_outbox),
            ("client.read_budget", c.read_budget),
            ("server.max_frame", p.server.max_frame),
            ("server.max_outbox", p.server.max_outbox),
            ("server.read_budget", p.server.read_budget),
        ];
        if let Some((name, v)) = sizes.iter().find(|(_, v)| *v < 64) {
            return Err(invalid(source, format!("{name} {v} bytes is too small (at least 64)")));
        }
        if p.teams.cyan.is_empty() || p.teams.cyan == p.teams.magenta {
            return Err(invalid(
                source,
                "teams.cyan and teams.magenta must differ and not be empty (empty means both)",
            ));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN_PARAMS, "assets/referee/refbox.toml")
            .expect("the built-in RefBox parameters are checked by a test")
    }
}

fn seconds(s: f64) -> Duration {
    Duration::try_from_secs_f64(s).unwrap_or(Duration::ZERO)
}

/// One open TCP connection: its framing and its unsent bytes.
struct Connection {
    stream: TcpStream,
    peer: SocketAddr,
    decoder: FrameDecoder,
    outbox: Vec<u8>,
}

impl Connection {
    fn new(stream: TcpStream, peer: SocketAddr, max_frame: usize) -> io::Result<Self> {
        stream.set_nonblocking(true)?;
        stream.set_nodelay(true)?;
        Ok(Self { stream, peer, decoder: FrameDecoder::new(max_frame), outbox: Vec::new() })
    }

    /// Queues a frame unless `cap` unsent bytes are already waiting, then
    /// writes what the socket takes. False when the frame was not queued.
    fn send(&mut self, frame: &[u8], cap: usize) -> io::Result<bool> {
        let queued = self.outbox.len() <= cap;
        if queued {
            self.outbox.extend_from_slice(frame);
        }
        self.flush()?;
        Ok(queued)
    }

    fn flush(&mut self) -> io::Result<()> {
        while !self.outbox.is_empty() {
            match self.stream.write(&self.outbox) {
                Ok(0) => return Err(io::ErrorKind::WriteZero.into()),
                Ok(n) => {
                    self.outbox.drain(..n);
                }
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => return Ok(()),
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
        Ok(())
    }

    /// Reads up to `budget` bytes and returns the frames they complete, and
    /// whether the connection is still open.
    fn read(&mut self, budget: usize) -> (Vec<Result<String, RefBoxError>>, bool) {
        let mut frames = Vec::new();
        let mut buf = [0u8; READ_CHUNK];
        let mut read = 0;
        while read < budget {
            match self.stream.read(&mut buf) {
                Ok(0) => return (frames, false),
                Ok(n) => {
                    read += n;
                    frames.extend(self.decoder.feed(buf.get(..n).unwrap_or_default()));
                }
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => break,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(_) => return (frames, false),
            }
        }
        (frames, true)
    }
}

/// What a [`RefBoxClient`] has done.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RefBoxClientStats {
    pub connected: bool,
    pub connects: u64,
    pub connect_failures: u64,
    /// Connections that dropped after they were made.
    pub disconnects: u64,
    /// Valid commands returned.
    pub commands: u64,
    /// Frames refused by the framing: too long, or not UTF-8.
    pub frame_errors: u64,
    /// Frames that were not a valid command.
    pub parse_errors: u64,
    pub worldstates_sent: u64,
    /// World states not sent: no connection, or the backlog was full.
    pub worldstates_dropped: u64,
    pub last_error: Option<String>,
}

/// Why a world state could not be sent.
#[derive(Debug, thiserror::Error)]
pub enum RefBoxLinkError {
    #[error(transparent)]
    Message(#[from] RefBoxError),
    #[error("RefBox connection lost: {0}")]
    Io(#[from] io::Error),
}

/// The basestation's RefBox client.
pub struct RefBoxClient {
    params: RefBoxClientParams,
    conn: Option<Connection>,
    connecting: Option<mpsc::Receiver<io::Result<TcpStream>>>,
    next_attempt: Option<Instant>,
    backoff: Duration,
    schedule: Schedule,
    stats: RefBoxClientStats,
    /// Faults on the link (`--netem`): commands in, world states out.
    netem: Option<LinkFaults>,
}

struct LinkFaults {
    inbound: StreamNetem<RefBoxCommand>,
    outbound: StreamNetem<Vec<u8>>,
}

/// What the faults did to each direction of the link.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct RefBoxNetemStats {
    pub commands: StreamNetemStats,
    pub worldstates: StreamNetemStats,
}

impl RefBoxClient {
    /// A client that connects at its first poll.
    pub fn new(params: &RefBoxClientParams) -> Self {
        Self {
            params: params.clone(),
            conn: None,
            connecting: None,
            next_attempt: None,
            backoff: seconds(params.reconnect_min),
            schedule: Schedule::new(params.worldstate_period),
            stats: RefBoxClientStats::default(),
            netem: None,
        }
    }

    /// Injects `faults` into both directions of the link, as TCP would see
    /// them ([`StreamNetem`]): commands reach [`Self::poll_at`]'s caller, and
    /// world states the RefBox, late but in order.
    pub fn set_netem(&mut self, faults: NetemParams, seed: u64) {
        let retransmit = self.params.netem_retransmit;
        self.netem = Some(LinkFaults {
            inbound: StreamNetem::new(faults, retransmit, seed),
            outbound: StreamNetem::new(faults, retransmit, seed.wrapping_add(1)),
        });
    }

    pub fn netem_stats(&self) -> Option<RefBoxNetemStats> {
        self.netem.as_ref().map(|f| RefBoxNetemStats { commands: f.inbound.stats(), worldstates: f.outbound.stats() })
    }

    pub fn is_connected(&self) -> bool {
        self.conn.is_some()
    }

    /// The RefBox's address as this end sees it, while connected.
    pub fn peer(&self) -> Option<SocketAddr> {
        self.conn.as_ref().map(|c| c.peer)
    }

    pub fn stats(&self) -> RefBoxClientStats {
        RefBoxClientStats { connected: self.conn.is_some(), ..self.stats.clone() }
    }

    /// [`Self::poll_at`] now.
    pub fn poll(&mut self) -> Vec<RefBoxCommand> {
        self.poll_at(Instant::now())
    }

    /// Connects or reconnects when due, and returns every command that has
    /// arrived, in order; never waits.
    pub fn poll_at(&mut self, now: Instant) -> Vec<RefBoxCommand> {
        self.connect(now);
        let Some(conn) = self.conn.as_mut() else { return Vec::new() };
        let (frames, open) = conn.read(self.params.read_budget);
        let flushed = conn.flush();
        let mut out = Vec::new();
        for frame in frames {
            match frame.and_then(|f| parse_command(&f)) {
                Ok(c) => {
                    self.stats.commands += 1;
                    out.push(c);
                }
                Err(e) => {
                    match e {
                        RefBoxError::FrameTooLong { .. } | RefBoxError::NotUtf8 { .. } => self.stats.frame_errors += 1,
                        _ => self.stats.parse_errors += 1,
                    }
                    self.stats.last_error = Some(e.to_string());
                }
            }
        }
        if !open || flushed.is_err() {
            self.drop_connection(now, "closed by the RefBox");
        }
        match self.netem.as_mut() {
            Some(faults) => {
                out.into_iter().for_each(|c| faults.inbound.offer(now, c));
                let due = faults.outbound.due(now);
                for frame in due {
                    // A dead connection is dropped there; the rest wait for none.
                    if self.put_frame(&frame).is_err() {
                        break;
                    }
                }
                self.netem.as_mut().map_or_else(Vec::new, |f| f.inbound.due(now))
            }
            None => out,
        }
    }

    /// Sends a world state now, if connected. Ok(false) when it was dropped
    /// (no connection, or the backlog is full); a dead connection is closed
    /// and reconnected later.
    pub fn send_worldstate(&mut self, w: &WorldState) -> Result<bool, RefBoxLinkError> {
        let frame = encode_worldstate(w)?;
        if let Some(faults) = self.netem.as_mut() {
            // Held by the faults; it leaves at a later poll, if connected then.
            faults.outbound.offer(Instant::now(), frame);
            return Ok(true);
        }
        self.put_frame(&frame)
    }

    fn put_frame(&mut self, frame: &[u8]) -> Result<bool, RefBoxLinkError> {
        let Some(conn) = self.conn.as_mut() else {
            self.stats.worldstates_dropped += 1;
            return Ok(false);
        };
        match conn.send(frame, self.params.max_outbox) {
            Ok(true) => {
                self.stats.worldstates_sent += 1;
                Ok(true)
            }
            Ok(false) => {
                self.stats.worldstates_dropped += 1;
                Ok(false)
            }
            Err(e) => {
                self.stats.worldstates_dropped += 1;
                self.drop_connection(Instant::now(), &e.to_string());
                Err(e.into())
            }
        }
    }

    /// Sends `w` when one is due at `now_s` (every `worldstate_period`);
    /// Ok(true) when it went out.
    pub fn tick(&mut self, now_s: f64, w: &WorldState) -> Result<bool, RefBoxLinkError> {
        if self.schedule.due(now_s) { self.send_worldstate(w) } else { Ok(false) }
    }

    fn connect(&mut self, now: Instant) {
        if self.conn.is_some() {
            return;
        }
        if let Some(rx) = &self.connecting {
            let result = match rx.try_recv() {
                Ok(r) => r,
                Err(mpsc::TryRecvError::Empty) => return,
                Err(mpsc::TryRecvError::Disconnected) => Err(io::Error::other("connection attempt vanished")),
            };
            self.connecting = None;
            match result.and_then(|s| Connection::new(s, self.params.server, self.params.max_frame)) {
                Ok(c) => {
                    self.conn = Some(c);
                    self.stats.connects += 1;
                    self.backoff = seconds(self.params.reconnect_min);
                }
                Err(e) => {
                    self.stats.connect_failures += 1;
                    self.stats.last_error = Some(format!("connecting to {}: {e}", self.params.server));
                    self.next_attempt = Some(now + self.backoff);
                    self.backoff = (self.backoff * 2).min(seconds(self.params.reconnect_max));
                }
            }
            return;
        }
        if self.next_attempt.is_some_and(|t| now < t) {
            return;
        }
        let (tx, rx) = mpsc::channel();
        let (addr, timeout) = (self.params.server, seconds(self.params.connect_timeout));
        // The attempt blocks for up to its timeout, so it runs on its own
        // thread; a result nobody waits for any more is simply dropped.
        let spawned = std::thread::Builder::new().name("refbox-connect".into()).spawn(move || {
            let _ = tx.send(TcpStream::connect_timeout(&addr, timeout));
        });
        match spawned {
            Ok(_) => self.connecting = Some(rx),
            Err(e) => {
                self.stats.connect_failures += 1;
                self.stats.last_error = Some(format!("connecting to {}: {e}", self.params.server));
                self.next_attempt = Some(now + self.backoff);
            }
        }
    }

    fn drop_connection(&mut self, now: Instant, why: &str) {
        if self.conn.take().is_some() {
            self.stats.disconnects += 1;
            self.stats.last_error = Some(format!("RefBox connection dropped: {why}"));
            self.backoff = seconds(self.params.reconnect_min);
            self.next_attempt = Some(now + self.backoff);
        }
    }
}

/// What the simulator has heard from one client.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RefBoxPeerStats {
    pub peer: SocketAddr,
    pub worldstates: u64,
    pub frame_errors: u64,
    pub parse_errors: u64,
    pub last_worldstate: Option<WorldState>,
    pub last_error: Option<String>,
}

/// What a [`RefBoxServer`] has done.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RefBoxServerStats {
    pub accepted: u64,
    /// Clients that left, or were dropped for not reading.
    pub disconnected: u64,
    /// Commands queued, one per client.
    pub commands_sent: u64,
    pub worldstates: u64,
    pub frame_errors: u64,
    pub parse_errors: u64,
    /// The clients connected now.
    pub clients: Vec<RefBoxPeerStats>,
}

/// The MSL referee simulator: a RefBox server.
pub struct RefBoxServer {
    params: RefBoxServerParams,
    listener: TcpListener,
    clients: Vec<(Connection, RefBoxPeerStats)>,
    stats: RefBoxServerStats,
}

impl RefBoxServer {
    /// Listens on `params.bind` (port 0 picks a free port).
    pub fn bind(params: &RefBoxServerParams) -> io::Result<Self> {
        let listener = TcpListener::bind(params.bind)?;
        listener.set_nonblocking(true)?;
        Ok(Self { params: params.clone(), listener, clients: Vec::new(), stats: RefBoxServerStats::default() })
    }

    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.listener.local_addr()
    }

    pub fn client_count(&self) -> usize {
        self.clients.len()
    }

    pub fn stats(&self) -> RefBoxServerStats {
        RefBoxServerStats { clients: self.clients.iter().map(|(_, s)| s.clone()).collect(), ..self.stats.clone() }
    }

    /// Accepts new clients and returns every world state that has arrived,
    /// with who sent it; never waits.
    pub fn poll(&mut self) -> Vec<(SocketAddr, WorldState)> {
        loop {
            match self.listener.accept() {
                Ok((stream, peer)) => {
                    if let Ok(c) = Connection::new(stream, peer, self.params.max_frame) {
                        self.stats.accepted += 1;
                        let peer_stats = RefBoxPeerStats {
                            peer,
                            worldstates: 0,
                            frame_errors: 0,
                            parse_errors: 0,
                            last_worldstate: None,
                            last_error: None,
                        };
                        self.clients.push((c, peer_stats));
                    }
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                // WouldBlock: nobody waiting; anything else: try next poll.
                Err(_) => break,
            }
        }
        let mut out = Vec::new();
        let stats = &mut self.stats;
        self.clients.retain_mut(|(conn, peer)| {
            let (frames, open) = conn.read(self.params.read_budget);
            for frame in frames {
                match frame.and_then(|f| parse_worldstate(&f)) {
                    Ok(w) => {
                        peer.worldstates += 1;
                        stats.worldstates += 1;
                        peer.last_worldstate = Some(w.clone());
                        out.push((peer.peer, w));
                    }
                    Err(e) => {
                        if matches!(e, RefBoxError::FrameTooLong { .. } | RefBoxError::NotUtf8 { .. }) {
                            peer.frame_errors += 1;
                            stats.frame_errors += 1;
                        } else {
                            peer.parse_errors += 1;
                            stats.parse_errors += 1;
                        }
                        peer.last_error = Some(e.to_string());
                    }
                }
            }
            let keep = open && conn.flush().is_ok();
            stats.disconnected += u64::from(!keep);
            keep
        });
        out
    }

    /// Sends a command to every client; returns how many it was sent to.
    pub fn send(&mut self, c: &RefBoxCommand) -> usize {
        let n = self.send_raw(&encode_command(c));
        self.stats.commands_sent += n as u64;
        n
    }

    /// Sends raw bytes to every client: for tests and tools that probe how
    /// a client takes bad input. Returns how many clients it went to.
    pub fn send_raw(&mut self, bytes: &[u8]) -> usize {
        let cap = self.params.max_outbox;
        let before = self.clients.len();
        // A client whose backlog is full is not reading: drop it rather than
        // let it miss commands silently.
        self.clients.retain_mut(|(conn, _)| matches!(conn.send(bytes, cap), Ok(true)));
        self.stats.disconnected += (before - self.clients.len()) as u64;
        self.clients.len()
    }

    /// Closes every client connection (they may reconnect).
    pub fn disconnect_all(&mut self) {
        self.stats.disconnected += self.clients.len() as u64;
        self.clients.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::referee::refbox::Command;
    use crate::referee::refbox::tests::sample_worldstate;

    /// Loopback is fast; tests only wait this long when something is broken.
    const WAIT: Duration = Duration::from_secs(10);

    fn server() -> RefBoxServer {
        RefBoxServer::bind(&RefBoxServerParams {
            bind: "127.0.0.1:0".parse().unwrap(),
            ..RefBoxParams::builtin().server
        })
        .unwrap()
    }

    fn client_of(addr: SocketAddr) -> RefBoxClient {
        let params = RefBoxClientParams {
            server: addr,
            reconnect_min: 0.01,
            reconnect_max: 0.05,
            ..RefBoxParams::builtin().client
        };
        RefBoxClient::new(&params)
    }

    /// Polls both ends until `done` holds (or the wait runs out); returns
    /// the commands the client received meanwhile.
    fn pump(
        client: &mut RefBoxClient,
        server: &mut RefBoxServer,
        mut done: impl FnMut(&RefBoxClient, &RefBoxServer, &[RefBoxCommand]) -> bool,
    ) -> Vec<RefBoxCommand> {
        let deadline = Instant::now() + WAIT;
        let mut got = Vec::new();
        while !done(client, server, &got) && Instant::now() < deadline {
            got.extend(client.poll());
            server.poll();
            std::thread::sleep(Duration::from_millis(1));
        }
        got
    }

    fn connected_pair() -> (RefBoxClient, RefBoxServer) {
        let mut server = server();
        let mut client = client_of(server.local_addr().unwrap());
        pump(&mut client, &mut server, |c, s, _| c.is_connected() && s.client_count() == 1);
        assert!(client.is_connected() && server.client_count() == 1);
        (client, server)
    }

    #[test]
    fn builtin_parameters_are_valid_and_loopback() {
        let p = RefBoxParams::builtin();
        assert_eq!(p.client.server, "127.0.0.1:28097".parse().unwrap());
        assert!(p.server.bind.ip().is_loopback());
        assert!(p.client.worldstate_period <= 0.1);
        assert_eq!((p.teams.cyan.as_str(), p.teams.magenta.as_str()), ("cyan", "magenta"));
        let same = BUILTIN_PARAMS.replace("magenta = \"magenta\"", "magenta = \"cyan\"");
        assert!(RefBoxParams::from_toml(&same, "refbox.toml").unwrap_err().to_string().contains("teams.cyan"));
        let slow = BUILTIN_PARAMS.replace("worldstate_period = 0.1", "worldstate_period = 0.5");
        let e = RefBoxParams::from_toml(&slow, "refbox.toml").unwrap_err().to_string();
        assert!(e.starts_with("refbox.toml") && e.contains("worldstate_period"), "{e}");
        let typo =
            BUILTIN_PARAMS.replace("max_frame = 65536\nmax_outbox", "max_frame = 65536\nmax_inbox = 1\nmax_outbox");
        assert!(RefBoxParams::from_toml(&typo, "refbox.toml").unwrap_err().to_string().contains("max_inbox"));
    }

    #[test]
    fn under_netem_commands_arrive_late_but_in_order_and_all_of_them() {
        let (mut client, mut server) = connected_pair();
        client.set_netem("loss=30%,delay=50,jitter=20,reorder=10%,duplicate=5%".parse().unwrap(), 5);
        let sent: Vec<RefBoxCommand> = (0..40)
            .map(|i| if i % 2 == 0 { RefBoxCommand::both(Command::STOP) } else { RefBoxCommand::both(Command::START) })
            .collect();
        let start = Instant::now();
        for c in &sent {
            assert_eq!(server.send(c), 1);
        }
        let mut first_at = None;
        let got = pump(&mut client, &mut server, |_, _, got| {
            if !got.is_empty() {
                first_at.get_or_insert_with(|| start.elapsed());
            }
            got.len() >= sent.len()
        });
        assert_eq!(got, sent, "TCP loses, reorders and duplicates nothing; it only waits");
        assert!(first_at.unwrap() >= Duration::from_millis(30), "held for the delay: {first_at:?}");
        let stats = client.netem_stats().unwrap();
        assert_eq!(stats.commands.offered, 40);
        assert_eq!(stats.commands.delivered, 40);
        assert!(stats.commands.retransmits > 0, "{stats:?}");
        // World states are held the same way, then reach the RefBox.
        for _ in 0..5 {
            client.send_worldstate(&crate::referee::refbox::tests::sample_worldstate()).unwrap();
        }
        let mut heard = 0;
        let deadline = Instant::now() + WAIT;
        while heard < 5 && Instant::now() < deadline {
            client.poll();
            heard += server.poll().len();
            std::thread::sleep(Duration::from_millis(1));
        }
        assert_eq!(heard, 5);
        assert_eq!(client.netem_stats().unwrap().worldstates.delivered, 5);
    }

    #[test]
    fn commands_arrive_in_order() {
        let (mut client, mut server) = connected_pair();
        let sent: Vec<RefBoxCommand> = vec![
            RefBoxCommand::both(Command::WELCOME),
            RefBoxCommand::team(Command::KICKOFF, "team-a"),
            RefBoxCommand::both(Command::START),
            RefBoxCommand::team(Command::YELLOW_CARD, "team-b").with_robot(4),
            RefBoxCommand::both(Command::STOP),
            RefBoxCommand::team(Command::FREEKICK, "team-b"),
            RefBoxCommand::both(Command::IS_ALIVE),
        ];
        for c in &sent {
            assert_eq!(server.send(c), 1);
        }
        let got = pump(&mut client, &mut server, |_, _, got| got.len() >= sent.len());
        assert_eq!(got, sent);
        assert_eq!(client.stats().commands, sent.len() as u64);
        assert_eq!(server.stats().commands_sent, sent.len() as u64);
    }

    #[test]
    fn worldstates_at_10_hz_reach_the_server() {
        let (mut client, mut server) = connected_pair();
        let mut w = sample_worldstate();
        let mut sent = 0;
        // 2 s of 5-ms cycles: due at 0, 0.1 ... 1.9.
        for i in 0..400 {
            w.age_ms = i;
            sent += usize::from(client.tick(i as f64 * 0.005, &w).unwrap());
        }
        assert_eq!(sent, 20);
        let mut got = Vec::new();
        let deadline = Instant::now() + WAIT;
        while got.len() < sent && Instant::now() < deadline {
            got.extend(server.poll());
        }
        let ages: Vec<u64> = got.iter().map(|(_, w)| w.age_ms).collect();
        assert_eq!(ages, (0..20).map(|k| k * 20).collect::<Vec<u64>>());
        let s = server.stats();
        assert_eq!((s.worldstates, s.parse_errors, s.frame_errors), (20, 0, 0));
        let last = s.clients[0].last_worldstate.as_ref().unwrap();
        assert_eq!(last.robots, sample_worldstate().robots);
        assert_eq!(client.stats().worldstates_sent, 20);
    }

    #[test]
    fn hostile_input_is_counted_and_the_client_keeps_working() {
        let (mut client, mut server) = connected_pair();
        let max = RefBoxParams::builtin().client.max_frame;
        // A frame far over the limit, cut by a NUL only at its end.
        server.send_raw(&vec![b'{'; 4 * max]);
        server.send_raw(b"still the huge frame\0");
        server.send_raw(b"{\"command\": \"START\", \"targetTeam\": \0");
        server.send_raw(b"\xff\xfe\x00\x01binary\x80\0");
        server.send_raw(b"{\"command\": \"TELEPORT\", \"targetTeam\": \"\"}\0");
        server.send(&RefBoxCommand::both(Command::DROP_BALL));
        let got = pump(&mut client, &mut server, |_, _, got| !got.is_empty());
        assert_eq!(got, vec![RefBoxCommand::both(Command::DROP_BALL)]);
        let s = client.stats();
        // Too long, and the two halves of the binary frame (split by its
        // NUL), neither UTF-8; invalid JSON and an unknown command.
        assert_eq!((s.frame_errors, s.parse_errors), (3, 2), "{s:?}");
        assert!(s.last_error.as_deref().is_some_and(|e| e.contains("TELEPORT")));
        assert!(client.is_connected());
        // The server, too, survives garbage from a client.
        let mut raw = TcpStream::connect(server.local_addr().unwrap()).unwrap();
        raw.write_all(b"\0not json\0\xc3\x28\0").unwrap();
        raw.write_all(&vec![b'a'; 2 * RefBoxParams::builtin().server.max_frame]).unwrap();
        raw.write_all(b"\0").unwrap();
        assert!(client.send_worldstate(&sample_worldstate()).unwrap());
        let deadline = Instant::now() + WAIT;
        let mut worldstates = 0;
        while (worldstates < 1 || server.stats().frame_errors < 2) && Instant::now() < deadline {
            worldstates += server.poll().len();
        }
        let s = server.stats();
        assert_eq!((worldstates, s.parse_errors, s.frame_errors), (1, 1, 2), "{s:?}");
    }

    #[test]
    fn the_client_reconnects_when_the_server_drops_it() {
        let (mut client, mut server) = connected_pair();
        server.disconnect_all();
        pump(&mut client, &mut server, |c, _, _| c.stats().disconnects == 1);
        pump(&mut client, &mut server, |c, s, _| c.is_connected() && s.client_count() == 1);
        assert_eq!((client.stats().connects, client.stats().disconnects), (2, 1));
        server.send(&RefBoxCommand::both(Command::PARK));
        let got = pump(&mut client, &mut server, |_, _, got| !got.is_empty());
        assert_eq!(got, vec![RefBoxCommand::both(Command::PARK)]);
        assert_eq!(server.stats().accepted, 2);
    }

    #[test]
    fn the_client_keeps_trying_until_a_server_appears() {
        // A port that was free a moment ago.
        let addr = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap();
        let mut client = client_of(addr);
        let deadline = Instant::now() + WAIT;
        while client.stats().connect_failures < 2 && Instant::now() < deadline {
            assert!(client.poll().is_empty());
        }
        assert!(client.stats().connect_failures >= 2 && !client.is_connected());
        assert!(!client.send_worldstate(&sample_worldstate()).unwrap());
        assert_eq!(client.stats().worldstates_dropped, 1);
        let mut server =
            RefBoxServer::bind(&RefBoxServerParams { bind: addr, ..RefBoxParams::builtin().server }).unwrap();
        pump(&mut client, &mut server, |c, s, _| c.is_connected() && s.client_count() == 1);
        assert!(client.is_connected());
        assert_eq!(client.stats().connects, 1);
    }

    #[test]
    fn a_worldstate_json_cannot_carry_is_refused_before_sending() {
        let (mut client, _server) = connected_pair();
        let mut w = sample_worldstate();
        w.balls[0].velocity[0] = f64::NAN;
        assert!(matches!(client.send_worldstate(&w), Err(RefBoxLinkError::Message(RefBoxError::NotFinite("balls")))));
        assert!(client.is_connected());
    }
}
