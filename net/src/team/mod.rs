//! The team network: each robot's [`SharedState`] as one UDP datagram to
//! every peer (team mates and the basestation), in the codec's envelope.
//! Beside it: [`netem`] and [`stream_netem`], the field network's faults
//! (thesis §3.2.1.3) injected on a UDP or a TCP link, and [`schedule`],
//! fixed-rate sending with time as an input.
//!
//! Peers are plain socket addresses. Tests and defaults only ever use
//! 127.0.0.0/8 unicast addresses.

pub mod netem;
pub mod schedule;
pub mod stream_netem;

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use touchline_agent::detail::WorldModelDetail;
use touchline_agent::worldstate::SharedState;

use crate::codec::{self, Body, MAX_DATAGRAM};
use crate::command_auth::{self, CommandSigner, CommandVerifier, RejectionCounts};
use crate::team::netem::{Netem, NetemParams, NetemStats};

/// Room for one byte more than any valid datagram, so that an oversized one
/// is seen as oversized rather than silently cut to a valid-looking length.
const RECV_BUFFER_LEN: usize = MAX_DATAGRAM + 1;

/// The wall clock in µs since the UNIX epoch (0 if the clock is before it).
pub fn unix_now_us() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| u64::try_from(d.as_micros()).unwrap_or(u64::MAX))
}

/// Counters of what a [`TeamSocket`] has done.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TeamStats {
    /// Valid shared states received and returned.
    pub received: u64,
    /// Datagrams dropped because they did not decode, or decoded to a kind
    /// that does not belong on the team network.
    pub decode_errors: u64,
    /// Datagrams sent, one per peer.
    pub sent: u64,
    /// Socket errors on send or receive (other than timeouts).
    pub io_errors: u64,
    /// Commands refused by a robot that checks signatures: forged,
    /// replayed, stale, another team's, or not signed at all.
    pub commands_rejected: u64,
    /// Signed commands that checked.
    pub commands_accepted: u64,
}

/// A shared state as it arrived.
#[derive(Clone, Debug, PartialEq)]
pub struct Received {
    pub from: SocketAddr,
    pub state: SharedState,
    /// The sender's wall clock when it sent, µs since the UNIX epoch.
    pub sent_unix_us: u64,
    /// Our wall clock when it arrived, µs since the UNIX epoch.
    pub received_unix_us: u64,
}

/// What a robot sends on the team network.
#[derive(Clone, Debug, PartialEq)]
pub enum TeamMessage {
    /// Its shared state, to team mates and the basestation.
    Shared(SharedState),
    /// How it built its world model, to the basestation only.
    Detail(WorldModelDetail),
    /// The coach's cover duties, from the basestation.
    Coach(codec::CoachMessage),
    /// The referee's call, relayed by the basestation.
    Referee(codec::RefereeRelay),
    /// Team control: the basestation's set-up of a robot.
    Setup(codec::RobotSetup),
    /// The joint puppeteer's targets and stiffness, from the basestation.
    Joints(codec::JointsRequest),
    /// A slot behaviour to play, from the basestation.
    SlotPlay(codec::SlotPlayRequest),
    /// A remote-controlled humanoid's report, to the basestation.
    HumanoidTelemetry(touchline_agent::humanoid::humanoid_remote::HumanoidTelemetry),
    /// The operator's cursor, from the basestation to one robot.
    Cursor(codec::CursorRequest),
    /// An MSL robot's body and cursor state, to the basestation.
    MslTelemetry(touchline_agent::remote::msl_telemetry::MslTelemetry),
    /// The station asks a humanoid for one camera image (its chunks go to
    /// the asking port, not through the team socket).
    CameraRequest(codec::CameraRequest),
}

/// A team message as received, with its timing.
#[derive(Clone, Debug, PartialEq)]
pub struct ReceivedMessage {
    pub from: SocketAddr,
    pub message: TeamMessage,
    pub sent_unix_us: u64,
    pub received_unix_us: u64,
    /// Size of the datagram as it arrived, bytes.
    pub bytes: usize,
}

impl Received {
    /// Sender stamp to receipt, µs; negative when the clocks disagree.
    pub fn latency_us(&self) -> i64 {
        latency_us(self.sent_unix_us, self.received_unix_us)
    }
}

impl ReceivedMessage {
    /// Sender stamp to receipt, µs; negative when the clocks disagree.
    pub fn latency_us(&self) -> i64 {
        latency_us(self.sent_unix_us, self.received_unix_us)
    }
}

fn latency_us(sent_unix_us: u64, received_unix_us: u64) -> i64 {
    let diff = i128::from(received_unix_us) - i128::from(sent_unix_us);
    i64::try_from(diff).unwrap_or(if diff < 0 { i64::MIN } else { i64::MAX })
}

/// One robot's or the station's socket on the team network.
pub struct TeamSocket {
    socket: UdpSocket,
    buf: Box<[u8; RECV_BUFFER_LEN]>,
    stats: TeamStats,
    /// Faults injected into this socket's sends (`--netem`).
    netem: Option<Netem>,
    /// The station signs its commands…
    signer: Option<CommandSigner>,
    /// …and a robot obeys only commands that check.
    verifier: Option<CommandVerifier>,
    unsigned_commands: u64,
}

impl TeamSocket {
    /// Binds a UDP socket; port 0 picks a free port (see [`Self::local_addr`]).
    pub fn bind(addr: SocketAddr) -> io::Result<Self> {
        let socket = UdpSocket::bind(addr)?;
        Ok(Self {
            socket,
            buf: Box::new([0; RECV_BUFFER_LEN]),
            stats: TeamStats::default(),
            netem: None,
            signer: None,
            verifier: None,
            unsigned_commands: 0,
        })
    }

    /// Asks the kernel for a receive queue of `bytes`, so that a burst
    /// survives a reader that stalls (a station whose UI thread is busy).
    /// Returns the size granted: Linux caps the request at
    /// `net.core.rmem_max` and reports twice what it keeps, for its own
    /// bookkeeping.
    pub fn set_receive_buffer(&self, bytes: usize) -> io::Result<usize> {
        use std::os::fd::AsRawFd;
        let fd = self.socket.as_raw_fd();
        let requested = libc::c_int::try_from(bytes).unwrap_or(libc::c_int::MAX);
        let int_len = std::mem::size_of::<libc::c_int>() as libc::socklen_t;
        // SAFETY: `fd` is this socket's open descriptor, and each option
        // value points at a live c_int of the length passed.
        let set = unsafe {
            libc::setsockopt(
                fd,
                libc::SOL_SOCKET,
                libc::SO_RCVBUF,
                (&raw const requested).cast::<libc::c_void>(),
                int_len,
            )
        };
        if set != 0 {
            return Err(io::Error::last_os_error());
        }
        let mut granted: libc::c_int = 0;
        let mut len = int_len;
        // SAFETY: as above; `len` says how much room `granted` has.
        let got = unsafe {
            libc::getsockopt(
                fd,
                libc::SOL_SOCKET,
                libc::SO_RCVBUF,
                (&raw mut granted).cast::<libc::c_void>(),
                &raw mut len,
            )
        };
        if got != 0 {
            return Err(io::Error::last_os_error());
        }
        Ok(usize::try_from(granted).unwrap_or(0))
    }

    /// Passes every later send through a faulty network (`--netem`); the
    /// datagrams held leave as later sends and receives come by.
    pub fn set_netem(&mut self, params: NetemParams, seed: u64) {
        self.netem = Some(Netem::new(params, seed));
    }

    pub fn netem_stats(&self) -> Option<NetemStats> {
        self.netem.as_ref().map(Netem::stats)
    }

    /// Signs every command this socket sends (the station's side).
    pub fn set_signer(&mut self, signer: CommandSigner) {
        self.signer = Some(signer);
    }

    /// Takes only commands signed with the team key (a robot's side);
    /// unsigned ones are refused from then on.
    pub fn set_verifier(&mut self, verifier: CommandVerifier) {
        self.verifier = Some(verifier);
    }

    /// Why commands were refused, when this socket checks them; and how
    /// many arrived unsigned.
    pub fn command_rejections(&self) -> Option<(RejectionCounts, u64)> {
        self.verifier.as_ref().map(|v| (v.rejected(), self.unsigned_commands))
    }

    /// A command datagram as it goes out: signed when the socket signs.
    fn command_bytes(&mut self, datagram: Vec<u8>) -> Vec<u8> {
        match self.signer.as_mut() {
            Some(signer) => signer.sign(&datagram, unix_now_us()),
            None => datagram,
        }
    }

    /// Sends the datagrams the fault injector holds that are due now.
    pub fn pump(&mut self) {
        let Some(netem) = self.netem.as_mut() else { return };
        for (to, bytes) in netem.due(Instant::now()) {
            match self.socket.send_to(&bytes, to) {
                Ok(_) => self.stats.sent += 1,
                Err(_) => self.stats.io_errors += 1,
            }
        }
    }

    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    pub fn stats(&self) -> TeamStats {
        self.stats
    }

    /// Sends `state`, stamped with the wall clock, to every peer. A peer that
    /// fails does not stop the others; the first error is returned.
    pub fn send_shared(&mut self, state: &SharedState, peers: &[SocketAddr]) -> io::Result<()> {
        self.send_bytes(&codec::encode_shared_state(state, unix_now_us()), peers)
    }

    /// Sends a shared state within a league's team-message limit (the SPL's
    /// 128 bytes): the bytes sent, or why it cannot fit.
    pub fn send_shared_within(
        &mut self,
        state: &SharedState,
        peers: &[SocketAddr],
        max_bytes: usize,
    ) -> io::Result<usize> {
        let bytes = codec::encode_shared_state_within(state, unix_now_us(), max_bytes)
            .map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
        self.send_bytes(&bytes, peers)?;
        Ok(bytes.len())
    }

    /// Sends a world-model detail to every peer (normally the basestation only).
    pub fn send_detail(&mut self, detail: &WorldModelDetail, peers: &[SocketAddr]) -> io::Result<()> {
        self.send_bytes(&codec::encode_detail(detail, unix_now_us()), peers)
    }

    fn send_bytes(&mut self, bytes: &[u8], peers: &[SocketAddr]) -> io::Result<()> {
        if let Some(netem) = self.netem.as_mut() {
            let now = Instant::now();
            for &peer in peers {
                netem.offer(now, peer, bytes);
            }
            self.pump();
            return Ok(());
        }
        let mut first_error = None;
        for peer in peers {
            match self.socket.send_to(bytes, peer) {
                Ok(_) => self.stats.sent += 1,
                Err(e) => {
                    self.stats.io_errors += 1;
                    first_error.get_or_insert(e);
                }
            }
        }
        first_error.map_or(Ok(()), Err)
    }

    /// Sends the coach's duties to every robot in `peers`.
    pub fn send_coach(&mut self, coach: &codec::CoachMessage, peers: &[SocketAddr]) -> io::Result<()> {
        let bytes = self.command_bytes(codec::encode_coach(coach, unix_now_us()));
        self.send_bytes(&bytes, peers)
    }

    /// Sends one robot its relayed referee call.
    pub fn send_referee(&mut self, relay: &codec::RefereeRelay, peer: SocketAddr) -> io::Result<()> {
        let bytes = self.command_bytes(codec::encode_referee(relay, unix_now_us()));
        self.send_bytes(&bytes, &[peer])
    }

    /// The basestation's set-up, to one robot.
    pub fn send_setup(&mut self, setup: &codec::RobotSetup, peer: SocketAddr) -> io::Result<()> {
        let bytes = self.command_bytes(codec::encode_setup(setup, unix_now_us()));
        self.send_bytes(&bytes, &[peer])
    }

    /// An MSL robot's telemetry, to the basestation.
    pub fn send_telemetry(
        &mut self,
        telemetry: &touchline_agent::remote::msl_telemetry::MslTelemetry,
        peer: SocketAddr,
    ) -> io::Result<()> {
        self.send_bytes(&codec::encode_msl_telemetry(telemetry, unix_now_us()), &[peer])
    }

    /// The puppeteer's joint command, to one robot.
    pub fn send_joints(&mut self, joints: &codec::JointsRequest, peer: SocketAddr) -> io::Result<()> {
        let bytes = self.command_bytes(codec::encode_joints(joints, unix_now_us()));
        self.send_bytes(&bytes, &[peer])
    }

    /// A slot behaviour to play, to one robot.
    pub fn send_slot_play(&mut self, play: &codec::SlotPlayRequest, peer: SocketAddr) -> io::Result<()> {
        let bytes = self.command_bytes(codec::encode_slot_play(play, unix_now_us()));
        self.send_bytes(&bytes, &[peer])
    }

    /// A camera-image request, to one robot.
    pub fn send_camera_request(&mut self, request: &codec::CameraRequest, peer: SocketAddr) -> io::Result<()> {
        let bytes = self.command_bytes(codec::encode_camera_request(request, unix_now_us()));
        self.send_bytes(&bytes, &[peer])
    }

    /// A humanoid's telemetry, to the basestation.
    pub fn send_humanoid_telemetry(
        &mut self,
        telemetry: &touchline_agent::humanoid::humanoid_remote::HumanoidTelemetry,
        peers: &[SocketAddr],
    ) -> io::Result<()> {
        self.send_bytes(&codec::encode_humanoid_telemetry(telemetry, unix_now_us()), peers)
    }

    /// The operator's cursor, to one robot; a slot name that cannot travel
    /// is an `InvalidInput` error.
    pub fn send_cursor(&mut self, cursor: &codec::CursorRequest, peer: SocketAddr) -> io::Result<()> {
        let bytes =
            codec::encode_cursor(cursor, unix_now_us()).map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
        let bytes = self.command_bytes(bytes);
        self.send_bytes(&bytes, &[peer])
    }

    /// Sends raw bytes to one peer, bypassing the codec: for tests and tools
    /// that probe how peers handle bad input.
    pub fn send_raw(&mut self, bytes: &[u8], peer: SocketAddr) -> io::Result<()> {
        self.socket.send_to(bytes, peer).map(|_| ())
    }

    /// Waits up to `timeout` for the next valid shared state, skipping
    /// world-model details (which only the basestation reads).
    pub fn recv(&mut self, timeout: Duration) -> Option<Received> {
        let deadline = Instant::now() + timeout;
        loop {
            let m = self.recv_message(deadline.saturating_duration_since(Instant::now()))?;
            if let TeamMessage::Shared(state) = m.message {
                return Some(Received {
                    from: m.from,
                    state,
                    sent_unix_us: m.sent_unix_us,
                    received_unix_us: m.received_unix_us,
                });
            }
        }
    }

    /// Waits up to `timeout` for the next valid team message. Malformed
    /// datagrams, and kinds that do not belong on the team network, are
    /// counted in [`TeamStats::decode_errors`] and skipped while the wait
    /// goes on. A zero timeout only drains what has already arrived.
    pub fn recv_message(&mut self, timeout: Duration) -> Option<ReceivedMessage> {
        let deadline = Instant::now() + timeout;
        loop {
            self.pump();
            let now = Instant::now();
            let mut remaining = deadline.saturating_duration_since(now);
            // Wake for the fault injector's next datagram; a spurious
            // timeout then only goes round the loop again.
            if let Some(due) = self.netem.as_ref().and_then(Netem::next_due) {
                let until = due.saturating_duration_since(now).max(Duration::from_micros(100));
                remaining = remaining.min(until);
            }
            // std refuses a zero read timeout, so a spent wait polls instead.
            let armed = if remaining.is_zero() {
                self.socket.set_nonblocking(true)
            } else {
                self.socket.set_nonblocking(false).and_then(|()| self.socket.set_read_timeout(Some(remaining)))
            };
            if armed.is_err() {
                self.stats.io_errors += 1;
                return None;
            }
            let (len, from) = match self.socket.recv_from(&mut self.buf[..]) {
                Ok(got) => got,
                Err(e) if matches!(e.kind(), io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut) => {
                    if Instant::now() < deadline {
                        continue;
                    }
                    self.pump();
                    return None;
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(_) => {
                    // e.g. an ICMP error reported for an earlier send; the
                    // socket stays usable, so count it and keep waiting.
                    self.stats.io_errors += 1;
                    if remaining.is_zero() {
                        return None;
                    }
                    continue;
                }
            };
            let received_unix_us = unix_now_us();
            let datagram = &self.buf[..len];
            let signed = datagram.starts_with(&command_auth::MAGIC);
            let inner = match (signed, self.verifier.as_mut()) {
                (true, Some(v)) => match v.verify(datagram, received_unix_us) {
                    Ok(ok) => Some(ok.command),
                    Err(_) => {
                        self.stats.commands_rejected += 1;
                        continue;
                    }
                },
                // Only robots check signatures; nobody else is sent commands.
                (true, None) => None,
                (false, _) => Some(datagram),
            };
            match inner.map(codec::decode) {
                Some(Ok(codec::Datagram { sent_unix_us, body })) => {
                    let command = matches!(
                        body,
                        Body::Coach(_)
                            | Body::Referee(_)
                            | Body::Setup(_)
                            | Body::Joints(_)
                            | Body::SlotPlay(_)
                            | Body::Cursor(_)
                            | Body::CameraRequest(_)
                    );
                    if command && self.verifier.is_some() {
                        if signed {
                            self.stats.commands_accepted += 1;
                        } else {
                            self.unsigned_commands += 1;
                            self.stats.commands_rejected += 1;
                            continue;
                        }
                    }
                    let message = match body {
                        Body::SharedState(state) => TeamMessage::Shared(state),
                        Body::Detail(detail) => TeamMessage::Detail(detail),
                        Body::Coach(coach) => TeamMessage::Coach(coach),
                        Body::Referee(relay) => TeamMessage::Referee(relay),
                        Body::Setup(setup) => TeamMessage::Setup(setup),
                        Body::Joints(j) => TeamMessage::Joints(j),
                        Body::SlotPlay(p) => TeamMessage::SlotPlay(p),
                        Body::HumanoidTelemetry(t) => TeamMessage::HumanoidTelemetry(t),
                        Body::Cursor(cursor) => TeamMessage::Cursor(cursor),
                        Body::MslTelemetry(t) => TeamMessage::MslTelemetry(t),
                        Body::CameraRequest(r) => TeamMessage::CameraRequest(r),
                        Body::CameraChunk(_)
                        | Body::SensorFrame(_)
                        | Body::ActuatorCommand(_)
                        | Body::HumanoidSensors(_)
                        | Body::HumanoidVision(..)
                        | Body::HumanoidCommand(_) => {
                            self.stats.decode_errors += 1;
                            continue;
                        }
                    };
                    self.stats.received += 1;
                    return Some(ReceivedMessage { from, message, sent_unix_us, received_unix_us, bytes: len });
                }
                _ => self.stats.decode_errors += 1,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::tests::{sample_actuator_command, sample_shared_state};
    use crate::codec::{HEADER_LEN, encode_actuator_command, encode_shared_state};
    use std::net::{Ipv4Addr, SocketAddrV4};

    /// Long enough for loopback delivery on a loaded machine; tests only
    /// wait this long when something is wrong.
    const WAIT: Duration = Duration::from_secs(5);

    fn loopback_socket() -> TeamSocket {
        TeamSocket::bind(SocketAddr::V4(SocketAddrV4::new(Ipv4Addr::LOCALHOST, 0))).unwrap()
    }

    /// Sends `count` shared states to `to` before it reads any, then counts
    /// what it can still read.
    fn burst_survivors(to: &mut TeamSocket, count: usize) -> usize {
        let mut robot = loopback_socket();
        let addr = to.local_addr().unwrap();
        for _ in 0..count {
            robot.send_shared(&sample_shared_state(), &[addr]).unwrap();
        }
        std::iter::from_fn(|| to.recv(Duration::from_millis(50))).count()
    }

    #[test]
    fn the_receive_buffer_asked_for_decides_how_much_of_a_burst_survives() {
        let burst = 200;
        let mut small = loopback_socket();
        let small_granted = small.set_receive_buffer(2048).unwrap();
        let mut large = loopback_socket();
        let large_granted = large.set_receive_buffer(1 << 20).unwrap();
        assert!(large_granted > small_granted, "{large_granted} vs {small_granted}");
        assert!(burst_survivors(&mut small, burst) < burst, "a 2 KiB queue cannot hold the burst");
        assert_eq!(burst_survivors(&mut large, burst), burst);
    }

    #[test]
    fn shared_state_crosses_loopback() {
        let mut robot = loopback_socket();
        let mut station = loopback_socket();
        let station_addr = station.local_addr().unwrap();
        assert!(station_addr.ip().is_loopback());
        let state = sample_shared_state();
        let before = unix_now_us();
        robot.send_shared(&state, &[station_addr]).unwrap();

        let got = station.recv(WAIT).expect("nothing received");
        assert_eq!(got.from, robot.local_addr().unwrap());
        assert_eq!(got.state.robot.id, state.robot.id);
        assert_eq!(got.state.obstacles.len(), state.obstacles.len());
        assert_eq!(got.state.cycle, state.cycle);
        assert!(got.sent_unix_us >= before && got.received_unix_us >= got.sent_unix_us);
        assert!(got.latency_us() >= 0);
        assert_eq!(robot.stats(), TeamStats { sent: 1, ..Default::default() });
        assert_eq!(station.stats(), TeamStats { received: 1, ..Default::default() });
    }

    #[test]
    fn a_faulty_network_holds_datagrams_back_and_drops_the_lost() {
        let mut robot = loopback_socket();
        let mut station = loopback_socket();
        let to = station.local_addr().unwrap();
        robot.set_netem("delay=200".parse().unwrap(), 1);
        robot.send_shared(&sample_shared_state(), &[to]).unwrap();
        // Held by the sender: nothing has left yet.
        assert_eq!(robot.netem_stats().unwrap().delivered, 0);
        assert!(station.recv(Duration::ZERO).is_none());
        // The sender's own receive loop lets it go when due.
        let end = Instant::now() + WAIT;
        while robot.netem_stats().unwrap().delivered == 0 {
            assert!(Instant::now() < end, "the held datagram never left");
            let _ = robot.recv_message(Duration::from_millis(20));
        }
        assert!(station.recv(WAIT).is_some());
        let mut lossy = loopback_socket();
        lossy.set_netem("loss=100%".parse().unwrap(), 1);
        for _ in 0..10 {
            lossy.send_shared(&sample_shared_state(), &[to]).unwrap();
        }
        assert_eq!(lossy.netem_stats().unwrap().lost, 10);
        assert!(station.recv(Duration::from_millis(200)).is_none());
    }

    #[test]
    fn details_reach_the_station_and_peers_reading_shared_states_skip_them() {
        let mut robot = loopback_socket();
        let mut station = loopback_socket();
        let addr = station.local_addr().unwrap();
        let detail = crate::codec::tests::sample_detail();
        robot.send_detail(&detail, &[addr]).unwrap();
        robot.send_shared(&sample_shared_state(), &[addr]).unwrap();
        let got = station.recv_message(WAIT).expect("nothing received");
        let TeamMessage::Detail(d) = got.message else { panic!("expected the detail first") };
        assert_eq!(d.robot, detail.robot);
        robot.send_detail(&detail, &[addr]).unwrap();
        // `recv` passes over the second detail and returns the shared state.
        let shared = station.recv(WAIT).expect("shared state lost");
        assert_eq!(shared.state.robot.id, sample_shared_state().robot.id);
        assert!(station.recv(Duration::ZERO).is_none());
        assert_eq!(station.stats().decode_errors, 0);
    }

    #[test]
    fn a_relayed_referee_call_crosses_loopback() {
        let mut station = loopback_socket();
        let mut robot = loopback_socket();
        let relay = crate::codec::RefereeRelay {
            robot: 2,
            signal: touchline_agent::messages::RefereeSignal { penalized: true, score_cyan: 4, ..Default::default() },
        };
        station.send_referee(&relay, robot.local_addr().unwrap()).unwrap();
        let got = robot.recv_message(WAIT).expect("nothing received");
        assert_eq!(got.from, station.local_addr().unwrap());
        assert_eq!(got.message, TeamMessage::Referee(relay));
    }

    #[test]
    fn a_robot_that_checks_signatures_obeys_only_its_own_stations_commands() {
        use crate::command_auth::{AuthParams, CommandSigner, CommandVerifier, TeamKey};
        let key = || TeamKey::from_hex(&"5a".repeat(32)).unwrap();
        let mut station = loopback_socket();
        station.set_signer(CommandSigner::new(1, key(), unix_now_us()));
        let mut robot = loopback_socket();
        robot.set_verifier(CommandVerifier::new(1, key(), AuthParams::builtin()));
        let to = robot.local_addr().unwrap();
        let relay = crate::codec::RefereeRelay { robot: 2, signal: Default::default() };
        station.send_referee(&relay, to).unwrap();
        assert_eq!(robot.recv_message(WAIT).unwrap().message, TeamMessage::Referee(relay));
        // A stranger's command, unsigned or signed with another key, never arrives as a message.
        let mut stranger = loopback_socket();
        stranger.send_referee(&relay, to).unwrap();
        stranger.set_signer(CommandSigner::new(1, TeamKey::from_hex(&"77".repeat(32)).unwrap(), unix_now_us()));
        stranger.send_referee(&relay, to).unwrap();
        // A replay of the station's datagram, byte for byte.
        let mut replayer = loopback_socket();
        let mut signer = CommandSigner::new(1, key(), 1);
        let old = signer.sign(&crate::codec::encode_referee(&relay, unix_now_us()), unix_now_us());
        replayer.send_raw(&old, to).unwrap();
        replayer.send_raw(&old, to).unwrap();
        // Shared states are not commands: team mates' arrive as ever.
        stranger.send_shared(&sample_shared_state(), &[to]).unwrap();
        let got = robot.recv_message(WAIT).unwrap();
        assert!(matches!(got.message, TeamMessage::Shared(_)), "{got:?}");
        let (why, unsigned) = robot.command_rejections().unwrap();
        assert_eq!(unsigned, 1);
        assert_eq!(why.forged, 1);
        // The replayer's first copy is older than what the robot took; its second, a replay.
        assert_eq!(why.out_of_order + why.replayed, 2, "{why:?}");
        assert_eq!(robot.stats().commands_rejected, 4);
        assert_eq!(robot.stats().commands_accepted, 1);
    }

    #[test]
    fn a_robot_takes_only_signed_joint_and_slot_commands_and_telemetry_reaches_the_station() {
        use crate::codec::humanoid_samples;
        use crate::command_auth::{AuthParams, CommandSigner, CommandVerifier, TeamKey};
        let key = || TeamKey::from_hex(&"5a".repeat(32)).unwrap();
        let mut station = loopback_socket();
        station.set_signer(CommandSigner::new(1, key(), unix_now_us()));
        let mut robot = loopback_socket();
        robot.set_verifier(CommandVerifier::new(1, key(), AuthParams::builtin()));
        let to = robot.local_addr().unwrap();
        let (joints, play, telemetry) = humanoid_samples();
        // Unsigned first: refused.
        loopback_socket().send_joints(&joints, to).unwrap();
        station.send_joints(&joints, to).unwrap();
        station.send_slot_play(&play, to).unwrap();
        assert_eq!(robot.recv_message(WAIT).unwrap().message, TeamMessage::Joints(joints));
        assert_eq!(robot.recv_message(WAIT).unwrap().message, TeamMessage::SlotPlay(play));
        assert_eq!(robot.command_rejections().unwrap().1, 1);
        robot.send_humanoid_telemetry(&telemetry, &[station.local_addr().unwrap()]).unwrap();
        let TeamMessage::HumanoidTelemetry(got) = station.recv_message(WAIT).unwrap().message else {
            panic!("not telemetry")
        };
        assert_eq!(got.robot, telemetry.robot);
    }

    #[test]
    fn a_cursor_reaches_a_robot_only_signed_with_its_teams_key() {
        use crate::command_auth::{AuthParams, CommandSigner, CommandVerifier, TeamKey};
        let key = || TeamKey::from_hex(&"5a".repeat(32)).unwrap();
        let mut station = loopback_socket();
        station.set_signer(CommandSigner::new(1, key(), unix_now_us()));
        let mut robot = loopback_socket();
        robot.set_verifier(CommandVerifier::new(1, key(), AuthParams::builtin()));
        let to = robot.local_addr().unwrap();
        let cursor = crate::codec::tests::sample_cursor();
        let mut stranger = loopback_socket();
        stranger.send_cursor(&cursor, to).unwrap();
        stranger.set_signer(CommandSigner::new(1, TeamKey::from_hex(&"77".repeat(32)).unwrap(), unix_now_us()));
        stranger.send_cursor(&cursor, to).unwrap();
        station.send_cursor(&cursor, to).unwrap();
        assert_eq!(robot.recv_message(WAIT).unwrap().message, TeamMessage::Cursor(cursor.clone()));
        assert_eq!(robot.stats().commands_rejected, 2);
        assert_eq!(robot.stats().commands_accepted, 1);
        // A name too long to travel is refused at the sender.
        let mut long = cursor;
        long.command.slot = Some("s".repeat(touchline_agent::remote::cursor::MAX_SLOT_NAME + 1));
        let err = station.send_cursor(&long, to).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
    }

    #[test]
    fn one_send_reaches_every_peer() {
        let mut robot = loopback_socket();
        let mut peers = [loopback_socket(), loopback_socket(), loopback_socket()];
        let addrs: Vec<SocketAddr> = peers.iter().map(|p| p.local_addr().unwrap()).collect();
        robot.send_shared(&sample_shared_state(), &addrs).unwrap();
        assert_eq!(robot.stats().sent, 3);
        for p in &mut peers {
            assert!(p.recv(WAIT).is_some());
        }
    }

    #[test]
    fn malformed_datagrams_are_counted_and_dropped() {
        let mut sender = loopback_socket();
        let mut station = loopback_socket();
        let to = station.local_addr().unwrap();
        let good = encode_shared_state(&sample_shared_state(), unix_now_us());

        let mut wrong_version = good.clone();
        wrong_version[4] ^= 0xff;
        let mut oversized = good.clone();
        oversized.resize(MAX_DATAGRAM + 100, 0);
        let bad: Vec<Vec<u8>> = vec![
            b"hello, not a datagram".to_vec(),
            Vec::new(),
            good[..HEADER_LEN].to_vec(),
            good[..good.len() - 1].to_vec(),
            wrong_version,
            oversized,
            // Valid, but an RTDB message has no business on the team network.
            encode_actuator_command(&sample_actuator_command(), 0),
        ];
        for b in &bad {
            sender.send_raw(b, to).unwrap();
        }
        // Loopback keeps order, so once the good one arrives every bad one
        // before it has been seen and dropped.
        sender.send_raw(&good, to).unwrap();

        let got = station.recv(WAIT).expect("the valid datagram was not returned");
        assert_eq!(got.state.cycle, sample_shared_state().cycle);
        assert_eq!(station.stats().decode_errors, bad.len() as u64);
        assert_eq!(station.stats().received, 1);
        assert!(station.recv(Duration::ZERO).is_none());
    }

    #[test]
    fn only_garbage_returns_nothing() {
        let mut sender = loopback_socket();
        let mut station = loopback_socket();
        let to = station.local_addr().unwrap();
        sender.send_raw(&[0xAB; 64], to).unwrap();
        // Wait for it to be delivered and dropped, then time out empty.
        assert!(station.recv(Duration::from_millis(300)).is_none());
        assert_eq!(station.stats(), TeamStats { decode_errors: 1, ..Default::default() });
    }

    #[test]
    fn recv_times_out_when_silent() {
        let mut station = loopback_socket();
        let start = Instant::now();
        let timeout = Duration::from_millis(50);
        assert!(station.recv(timeout).is_none());
        assert!(start.elapsed() >= timeout);
        assert!(station.recv(Duration::ZERO).is_none());
        assert_eq!(station.stats(), TeamStats::default());
    }
}
