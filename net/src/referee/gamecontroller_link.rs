//! The GameController over UDP (DESIGN.md "SPL GameController", "Humanoid
//! Soccer League"; thesis §3.1.2, and §5.1's GCWatcher, which listens on
//! each robot): the robot's side ([`GameControllerListener`] for control
//! packets, [`ReturnSender`] for its return packet) and the referee
//! simulator's side ([`GameControllerSender`]: control packets out from an
//! ephemeral port, return packets read on their own port, as GameController3
//! does, so a robot must send them to port 3939 of the GameController's host
//! rather than back to the control packets' source port).
//!
//! The league broadcasts control packets; Touchline never does. Every
//! destination is one unicast address from the parameters
//! (`assets/referee/gamecontroller.toml`), and the defaults are loopback.
//! Bad datagrams are counted by kind and dropped, never a panic.

use std::collections::BTreeMap;
use std::io;
use std::net::{SocketAddr, UdpSocket};

use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};

use crate::referee::gamecontroller::{
    ControlPacket, GameControllerError, GcVersion, ReturnPacket, decode_control_accepting, decode_return,
    encode_control, encode_return,
};
use crate::referee::gamecontroller_sim::{GameControllerSimulator, GameSimParams};
use crate::referee::monitor_service::{MonitorService, MonitorServiceStats};
use crate::team::schedule::Schedule;

/// The built-in parameters.
pub const BUILTIN_PARAMS: &str = include_str!("../../../assets/referee/gamecontroller.toml");

/// Room well beyond both packets, so an oversized datagram is counted with
/// its real length instead of being cut to a plausible one.
const RECV_BUFFER_LEN: usize = 2048;

/// Where the robot listens for control packets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ListenerParams {
    pub bind: SocketAddr,
    /// Most datagrams read per poll, so a flood cannot hold the caller.
    pub max_per_poll: usize,
}

/// Where and how often the robot sends its return packet.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReturnSenderParams {
    /// The GameController's return port (3939), on the host its control
    /// packets come from.
    pub port: u16,
    /// A fixed unicast destination instead of the host heard.
    #[serde(default)]
    pub to: Option<SocketAddr>,
    /// Seconds between return packets (the league allows 0.5–2 Hz).
    pub period: f64,
}

impl ReturnSenderParams {
    /// Where return packets go once control packets came from `source`.
    pub fn destination(&self, source: SocketAddr) -> SocketAddr {
        self.to.unwrap_or_else(|| SocketAddr::new(source.ip(), self.port))
    }
}

/// The referee simulator's sockets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulatorLinkParams {
    /// Where return packets arrive (port 3939). Control packets leave from
    /// a free port on the same host, as a real GameController's do.
    pub bind: SocketAddr,
    /// Each robot's control port, unicast (one per robot when they share a
    /// machine, DESIGN.md "Ports on one machine").
    pub to: Vec<SocketAddr>,
    /// Seconds between control packets (the league sends at 2 Hz).
    pub period: f64,
    /// Most return datagrams read per poll.
    pub max_per_poll: usize,
}

/// `assets/referee/gamecontroller.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GameControllerParams {
    pub listener: ListenerParams,
    pub return_packets: ReturnSenderParams,
    pub simulator: SimulatorLinkParams,
    pub game: GameSimParams,
}

/// Whether `ip` is one host: not multicast, broadcast or unspecified.
pub fn is_unicast_ip(ip: std::net::IpAddr) -> bool {
    let broadcast = matches!(ip, std::net::IpAddr::V4(v4) if v4.is_broadcast());
    !(ip.is_multicast() || broadcast || ip.is_unspecified())
}

/// Whether `addr` is one host's port: Touchline sends unicast only.
pub fn is_unicast(addr: SocketAddr) -> bool {
    is_unicast_ip(addr.ip()) && addr.port() != 0
}

/// Refuses a destination that is not one host's port.
fn check_unicast(source: &str, what: &str, addr: SocketAddr) -> Result<(), ConfigError> {
    if !is_unicast(addr) {
        return Err(invalid(source, format!("{what} {addr} is not a unicast host and port")));
    }
    Ok(())
}

fn check_period(source: &str, what: &str, period: f64, lo: f64, hi: f64) -> Result<(), ConfigError> {
    if period.is_finite() && (lo..=hi).contains(&period) {
        Ok(())
    } else {
        Err(invalid(source, format!("{what} {period} s is not in {lo}..={hi} s")))
    }
}

impl GameControllerParams {
    /// Parses and checks the parameters; errors name the file and field.
    pub fn from_toml(text: &str, source: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source)?;
        if p.listener.bind.ip().is_multicast() {
            return Err(invalid(source, "listener.bind: multicast groups are not joined"));
        }
        if let Some(to) = p.return_packets.to {
            check_unicast(source, "return_packets.to", to)?;
        }
        if p.return_packets.port == 0 {
            return Err(invalid(source, "return_packets.port: 0 is not a port"));
        }
        check_period(source, "return_packets.period", p.return_packets.period, 0.5, 2.0)?;
        for to in &p.simulator.to {
            check_unicast(source, "simulator.to", *to)?;
        }
        check_period(source, "simulator.period", p.simulator.period, 0.05, 10.0)?;
        if p.listener.max_per_poll == 0 || p.simulator.max_per_poll == 0 {
            return Err(invalid(source, "max_per_poll must be at least 1"));
        }
        p.game.validate().map_err(|e| invalid(source, format!("game: {e}")))?;
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN_PARAMS, "assets/referee/gamecontroller.toml")
            .expect("the built-in GameController parameters are checked by a test")
    }
}

/// Datagrams refused, by why.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RejectCounts {
    pub wrong_length: u64,
    pub wrong_header: u64,
    pub wrong_version: u64,
    /// An enumerated field or flag out of range.
    pub invalid_field: u64,
    /// A NaN or infinite number (return packets).
    pub not_finite: u64,
    /// The last refusal, as text.
    pub last_error: Option<String>,
}

impl RejectCounts {
    pub fn count(&mut self, e: &GameControllerError) {
        let n = match e {
            GameControllerError::TooShort { .. }
            | GameControllerError::ControlLength { .. }
            | GameControllerError::ReturnLength { .. }
            | GameControllerError::MonitorLength { .. } => &mut self.wrong_length,
            GameControllerError::BadHeader { .. } => &mut self.wrong_header,
            GameControllerError::UnsupportedVersion { .. } | GameControllerError::NotAccepted { .. } => {
                &mut self.wrong_version
            }
            GameControllerError::InvalidValue { .. } | GameControllerError::NotInVersion { .. } => {
                &mut self.invalid_field
            }
            GameControllerError::NotFinite { .. } => &mut self.not_finite,
        };
        *n += 1;
        self.last_error = Some(e.to_string());
    }

    pub fn total(&self) -> u64 {
        self.wrong_length + self.wrong_header + self.wrong_version + self.invalid_field + self.not_finite
    }
}

/// What a [`GameControllerListener`] has seen.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ListenerStats {
    /// Datagrams read.
    pub received: u64,
    /// Of them, valid control packets returned.
    pub decoded: u64,
    pub rejected: RejectCounts,
    /// Valid packets whose number was not one more than the last one's:
    /// lost or reordered packets, or a restarted GameController. They are
    /// still returned; a new state always wins.
    pub sequence_gaps: u64,
    /// Socket errors other than "nothing to read".
    pub io_errors: u64,
    /// Who sent the last valid packet.
    pub last_source: Option<SocketAddr>,
}

/// Reads up to `max` datagrams waiting on a non-blocking socket, handing
/// each to `f`.
pub(crate) fn drain(
    socket: &UdpSocket,
    buf: &mut [u8],
    max: usize,
    io_errors: &mut u64,
    mut f: impl FnMut(&[u8], SocketAddr),
) {
    for _ in 0..max {
        match socket.recv_from(buf) {
            Ok((len, from)) => f(buf.get(..len).unwrap_or_default(), from),
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => return,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(_) => {
                // e.g. an ICMP "port unreachable" for an earlier send: the
                // socket stays usable. Stop for this poll in case it repeats.
                *io_errors += 1;
                return;
            }
        }
    }
}

pub(crate) fn bind_nonblocking(addr: SocketAddr) -> io::Result<UdpSocket> {
    let socket = UdpSocket::bind(addr)?;
    socket.set_nonblocking(true)?;
    Ok(socket)
}

/// The robot's control-packet socket.
pub struct GameControllerListener {
    socket: UdpSocket,
    accepted: Vec<GcVersion>,
    max_per_poll: usize,
    buf: Box<[u8; RECV_BUFFER_LEN]>,
    stats: ListenerStats,
    last_number: Option<u8>,
}

impl GameControllerListener {
    /// Binds a non-blocking socket; port 0 picks a free port.
    pub fn bind(params: &ListenerParams) -> io::Result<Self> {
        Ok(Self {
            socket: bind_nonblocking(params.bind)?,
            accepted: GcVersion::ALL.to_vec(),
            max_per_poll: params.max_per_poll,
            buf: Box::new([0; RECV_BUFFER_LEN]),
            stats: ListenerStats::default(),
            last_number: None,
        })
    }

    /// Takes only control packets of `versions` (a league's); the others
    /// are refused and counted as the wrong version.
    pub fn accepting(mut self, versions: &[GcVersion]) -> Self {
        self.accepted = versions.to_vec();
        self
    }

    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    pub fn stats(&self) -> &ListenerStats {
        &self.stats
    }

    /// The valid control packets that have arrived since the last poll (up
    /// to `max_per_poll` datagrams; the rest wait for the next), in arrival
    /// order; never waits.
    pub fn poll(&mut self) -> Vec<ControlPacket> {
        self.poll_from().into_iter().map(|(p, _)| p).collect()
    }

    /// [`Self::poll`], with who sent each packet.
    pub fn poll_from(&mut self) -> Vec<(ControlPacket, SocketAddr)> {
        let mut out = Vec::new();
        let stats = &mut self.stats;
        let last_number = &mut self.last_number;
        let accepted = &self.accepted;
        drain(&self.socket, &mut self.buf[..], self.max_per_poll, &mut stats.io_errors, |bytes, from| {
            stats.received += 1;
            match decode_control_accepting(bytes, accepted) {
                Ok(p) => {
                    if last_number.is_some_and(|n| n.wrapping_add(1) != p.packet_number) {
                        stats.sequence_gaps += 1;
                    }
                    *last_number = Some(p.packet_number);
                    stats.decoded += 1;
                    stats.last_source = Some(from);
                    out.push((p, from));
                }
                Err(e) => stats.rejected.count(&e),
            }
        });
        out
    }
}

/// What a [`ReturnSender`] has done.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct ReturnSenderStats {
    pub sent: u64,
    pub io_errors: u64,
}

/// The robot's return packets, at a fixed rate to one unicast address.
pub struct ReturnSender {
    socket: UdpSocket,
    to: Option<SocketAddr>,
    schedule: Schedule,
    stats: ReturnSenderStats,
}

impl ReturnSender {
    /// Sends from a free port on the host of `bind` (normally 127.0.0.1:0).
    pub fn new(bind: SocketAddr, params: &ReturnSenderParams) -> io::Result<Self> {
        Ok(Self {
            socket: bind_nonblocking(bind)?,
            to: params.to,
            schedule: Schedule::new(params.period),
            stats: ReturnSenderStats::default(),
        })
    }

    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// Where return packets go; `None` until a GameController is heard.
    pub fn destination(&self) -> Option<SocketAddr> {
        self.to
    }

    /// Sends to another address from now on: the return port on the host of
    /// the GameController heard ([`ReturnSenderParams::destination`]).
    pub fn set_destination(&mut self, to: SocketAddr) {
        self.to = Some(to);
    }

    pub fn stats(&self) -> ReturnSenderStats {
        self.stats
    }

    /// Sends `packet` if one is due at `now_s`; true when it was sent.
    pub fn tick(&mut self, now_s: f64, packet: &ReturnPacket) -> io::Result<bool> {
        let Some(to) = self.to else { return Ok(false) };
        if !self.schedule.due(now_s) {
            return Ok(false);
        }
        match self.socket.send_to(&encode_return(packet), to) {
            Ok(_) => {
                self.stats.sent += 1;
                Ok(true)
            }
            Err(e) => {
                self.stats.io_errors += 1;
                Err(e)
            }
        }
    }
}

/// A robot's return packet from what it shares with its team: the league
/// wants millimetres, Touchline keeps metres. `ball_age_s` is the time since
/// it last saw the ball, −1 when it never has.
pub fn return_packet(
    shared: &touchline_agent::worldstate::SharedState,
    team_number: u8,
    fallen: bool,
    ball_age_s: f32,
) -> ReturnPacket {
    const MM_PER_M: f64 = 1000.0;
    let r = &shared.robot;
    let mm = |m: f64| (m * MM_PER_M) as f32;
    ReturnPacket {
        player_number: r.id,
        team_number,
        fallen,
        pose: [mm(r.pose.position.x), mm(r.pose.position.y), r.pose.heading as f32],
        ball_age: ball_age_s,
        ball: [mm(shared.ball.relative.x), mm(shared.ball.relative.y)],
    }
}

/// Return packets heard from one robot.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobotReturns {
    pub team_number: u8,
    pub player_number: u8,
    pub count: u64,
    pub last: ReturnPacket,
    pub last_source: SocketAddr,
}

/// What a [`GameControllerSender`] has done.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SenderStats {
    /// Control packets sent, one per destination.
    pub sent: u64,
    pub io_errors: u64,
    /// Datagrams that arrived on the return port.
    pub returns_received: u64,
    pub returns_rejected: RejectCounts,
    /// Per robot, in (team, player) order.
    pub robots: Vec<RobotReturns>,
    /// The monitor side, when it serves one.
    pub monitor: Option<MonitorServiceStats>,
    /// The monitors registered.
    pub monitors: Vec<std::net::Ipv4Addr>,
}

/// The referee simulator's socket: sends the simulator's control packet to
/// every robot at a fixed rate and counts the return packets.
pub struct GameControllerSender {
    /// Control packets leave from here: a free port.
    control: UdpSocket,
    /// Return packets arrive here.
    socket: UdpSocket,
    max_per_poll: usize,
    to: Vec<SocketAddr>,
    schedule: Schedule,
    buf: Box<[u8; RECV_BUFFER_LEN]>,
    stats: SenderStats,
    robots: BTreeMap<(u8, u8), RobotReturns>,
    /// Monitors' requests, and what goes to them (GameController3's monitor side).
    monitor: Option<MonitorService>,
}

impl GameControllerSender {
    /// Binds the return port (`params.bind`; port 0 picks a free one).
    pub fn bind(params: &SimulatorLinkParams) -> io::Result<Self> {
        Ok(Self {
            control: bind_nonblocking(SocketAddr::new(params.bind.ip(), 0))?,
            socket: bind_nonblocking(params.bind)?,
            max_per_poll: params.max_per_poll,
            to: params.to.clone(),
            schedule: Schedule::new(params.period),
            buf: Box::new([0; RECV_BUFFER_LEN]),
            stats: SenderStats::default(),
            robots: BTreeMap::new(),
            monitor: None,
        })
    }

    /// Serves monitors too: each registered one gets every control packet
    /// and every valid status packet, behind the robot's address.
    pub fn with_monitor_service(mut self, service: MonitorService) -> Self {
        self.monitor = Some(service);
        self
    }

    /// Where monitors send their requests, when it serves them.
    pub fn monitor_addr(&self) -> Option<io::Result<SocketAddr>> {
        self.monitor.as_ref().map(MonitorService::local_addr)
    }

    /// The return port's address.
    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// Where control packets come from.
    pub fn control_addr(&self) -> io::Result<SocketAddr> {
        self.control.local_addr()
    }

    /// Replaces the robots' addresses.
    pub fn set_destinations(&mut self, to: Vec<SocketAddr>) {
        self.to = to;
    }

    pub fn stats(&self) -> SenderStats {
        SenderStats {
            robots: self.robots.values().cloned().collect(),
            monitor: self.monitor.as_ref().map(|m| m.stats().clone()),
            monitors: self.monitor.as_ref().map(|m| m.monitors().collect()).unwrap_or_default(),
            ..self.stats.clone()
        }
    }

    /// Runs the game to `now_s` and, when one is due, sends its next packet
    /// to every robot; returns the packet sent. A robot that cannot be
    /// reached does not stop the others; the first error is returned.
    pub fn tick(&mut self, now_s: f64, sim: &mut GameControllerSimulator) -> io::Result<Option<ControlPacket>> {
        sim.advance(now_s);
        if !self.schedule.due(now_s) {
            return Ok(None);
        }
        let packet = sim.next_packet();
        let bytes = encode_control(&packet).map_err(io::Error::other)?;
        let mut first_error = None;
        for to in &self.to {
            match self.control.send_to(&bytes, to) {
                Ok(_) => self.stats.sent += 1,
                Err(e) => {
                    self.stats.io_errors += 1;
                    first_error.get_or_insert(e);
                }
            }
        }
        // The simulator has no delayed states: the true data is what the robots get.
        if let Some(m) = self.monitor.as_mut() {
            m.poll();
            // A monitor that went away is its own business; counted in its stats.
            let _ = m.send_control(&bytes);
        }
        first_error.map_or(Ok(Some(packet)), Err)
    }

    /// The valid return packets that have arrived since the last poll (up
    /// to `max_per_poll` datagrams).
    pub fn poll_returns(&mut self) -> Vec<ReturnPacket> {
        let mut out = Vec::new();
        let stats = &mut self.stats;
        let robots = &mut self.robots;
        let mut monitor = self.monitor.as_mut();
        if let Some(m) = monitor.as_deref_mut() {
            m.poll();
        }
        drain(&self.socket, &mut self.buf[..], self.max_per_poll, &mut stats.io_errors, |bytes, from| {
            stats.returns_received += 1;
            match decode_return(bytes) {
                Ok(p) => {
                    if let (Some(m), std::net::IpAddr::V4(ip)) = (monitor.as_deref_mut(), from.ip()) {
                        let _ = m.forward_status(ip, bytes);
                    }
                    let r = robots.entry((p.team_number, p.player_number)).or_insert(RobotReturns {
                        team_number: p.team_number,
                        player_number: p.player_number,
                        count: 0,
                        last: p,
                        last_source: from,
                    });
                    r.count += 1;
                    r.last = p;
                    r.last_source = from;
                    out.push(p);
                }
                Err(e) => stats.returns_rejected.count(&e),
            }
        });
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::referee::gamecontroller::{GcVersion, Penalty, SetPlay, State};
    use std::collections::BTreeSet;
    use std::time::{Duration, Instant};

    /// Loopback delivers at once; tests only wait this long when broken.
    const WAIT: Duration = Duration::from_secs(5);

    fn loopback() -> SocketAddr {
        "127.0.0.1:0".parse().unwrap()
    }

    fn listen() -> ListenerParams {
        ListenerParams { bind: loopback(), max_per_poll: 64 }
    }

    /// Polls until `n` packets have arrived (or the wait runs out).
    fn poll_n(l: &mut GameControllerListener, n: usize) -> Vec<ControlPacket> {
        let deadline = Instant::now() + WAIT;
        let mut got = Vec::new();
        while got.len() < n && Instant::now() < deadline {
            got.extend(l.poll());
        }
        got
    }

    #[test]
    fn builtin_parameters_are_valid_and_loopback() {
        let p = GameControllerParams::builtin();
        assert!(p.listener.bind.ip().is_loopback() && p.return_packets.to.is_none());
        assert!(p.simulator.to.iter().all(|a| a.ip().is_loopback()));
        assert_eq!((p.listener.bind.port(), p.return_packets.port), (3838, 3939));
        // Returns go to the return port of whoever sent the control packets.
        let gc: SocketAddr = "127.0.0.7:50123".parse().unwrap();
        assert_eq!(p.return_packets.destination(gc), "127.0.0.7:3939".parse().unwrap());
        assert_eq!(p.simulator.period, 0.5);
    }

    #[test]
    fn broadcast_and_bad_rates_are_refused() {
        let text = BUILTIN_PARAMS.replace("port = 3939", "port = 3939\nto = \"255.255.255.255:3939\"");
        let e = GameControllerParams::from_toml(&text, "gc.toml").unwrap_err().to_string();
        assert!(e.starts_with("gc.toml") && e.contains("return_packets.to"), "{e}");
        let text = BUILTIN_PARAMS.replace("to = [\"127.0.0.1:3838\"]", "to = [\"239.1.2.3:3838\"]");
        assert!(GameControllerParams::from_toml(&text, "gc.toml").unwrap_err().to_string().contains("simulator.to"));
        let text = BUILTIN_PARAMS.replace("period = 1.0", "period = 5.0");
        assert!(GameControllerParams::from_toml(&text, "gc.toml").is_err());
        let text = BUILTIN_PARAMS.replace("half_duration = 600.0", "half_duration = 600.0\nhalf_lenght = 1.0");
        let e = GameControllerParams::from_toml(&text, "gc.toml").unwrap_err().to_string();
        assert!(e.contains("half_lenght"), "{e}");
    }

    #[test]
    fn the_simulator_reaches_the_listener_with_every_state_and_penalty() {
        let mut listener = GameControllerListener::bind(&listen()).unwrap();
        let params = GameControllerParams::builtin();
        let link = SimulatorLinkParams {
            bind: loopback(),
            to: vec![listener.local_addr().unwrap()],
            period: 0.5,
            max_per_poll: 64,
        };
        let mut sender = GameControllerSender::bind(&link).unwrap();
        let mut sim = GameControllerSimulator::new(&params.game).unwrap();
        let (mut sent, mut got) = (Vec::new(), Vec::new());
        for i in 0..=16000 {
            if let Some(p) = sender.tick(f64::from(i) * 0.1, &mut sim).unwrap() {
                sent.push(p);
                got.extend(poll_n(&mut listener, 1));
            }
        }
        // 2 Hz over 1600 s, the first at 0.
        assert_eq!(sent.len(), 3201);
        assert_eq!(got, sent);
        let states: BTreeSet<u8> = got.iter().map(|p| p.state.code_in(GcVersion::V18).unwrap()).collect();
        assert_eq!(states, (0..=5).collect());
        let plays: BTreeSet<u8> = got.iter().map(|p| p.set_play.code_in(GcVersion::V18).unwrap()).collect();
        assert_eq!(plays, (0..=5).collect());
        let penalties: BTreeSet<(u8, usize, u8)> = got
            .iter()
            .flat_map(|p| {
                p.teams.iter().enumerate().flat_map(|(t, team)| {
                    team.players.iter().enumerate().filter_map(move |(i, r)| {
                        (!matches!(r.penalty, Penalty::NONE | Penalty::SUBSTITUTE)).then_some((
                            r.penalty.code_in(GcVersion::V18).unwrap(),
                            t,
                            i as u8 + 1,
                        ))
                    })
                })
            })
            .collect();
        assert_eq!(
            penalties,
            BTreeSet::from([
                (Penalty::PLAYER_PUSHING.code_in(GcVersion::V18).unwrap(), 1, 3),
                (Penalty::ILLEGAL_POSITION.code_in(GcVersion::V18).unwrap(), 0, 2)
            ])
        );
        assert!(got.iter().any(|p| p.state == State::READY && p.set_play == SetPlay::PENALTY_KICK));
        let s = listener.stats();
        assert_eq!((s.received, s.decoded, s.sequence_gaps, s.rejected.total()), (3201, 3201, 0, 0));
        assert_eq!(s.last_source, Some(sender.control_addr().unwrap()));
        assert_ne!(sender.control_addr().unwrap(), sender.local_addr().unwrap(), "control goes out from its own port");
        assert_eq!(sender.stats().sent, 3201);
    }

    #[test]
    fn garbage_is_counted_by_kind_and_not_fatal() {
        let mut listener = GameControllerListener::bind(&listen()).unwrap();
        let to = listener.local_addr().unwrap();
        let raw = UdpSocket::bind(loopback()).unwrap();
        let mut sim = GameControllerSimulator::new(&GameControllerParams::builtin().game).unwrap();
        let good = encode_control(&sim.next_packet()).unwrap();
        let with = |at: usize, v: u8| {
            let mut b = good.clone();
            b[at] = v;
            b.to_vec()
        };
        let bad: Vec<Vec<u8>> = vec![
            Vec::new(),
            b"hello".to_vec(),
            vec![0xAB; 3000],
            // A return packet on the control port.
            encode_return(&ReturnPacket {
                player_number: 1,
                team_number: 1,
                fallen: false,
                pose: [0.0; 3],
                ball_age: -1.0,
                ball: [0.0; 2],
            })
            .to_vec(),
            with(0, b'X'),
            with(4, 17),
            with(10, 9),
        ];
        for b in &bad {
            raw.send_to(b, to).unwrap();
        }
        raw.send_to(&good, to).unwrap();
        let got = poll_n(&mut listener, 1);
        assert_eq!(got.len(), 1);
        assert_eq!(encode_control(&got[0]).unwrap(), good);
        let s = listener.stats();
        assert_eq!((s.received, s.decoded), (bad.len() as u64 + 1, 1));
        let r = &s.rejected;
        // The header is read first: only the empty datagram is too short;
        // "hello", the 3000 bytes and the return packet are not "RGme".
        assert_eq!((r.wrong_length, r.wrong_header, r.wrong_version, r.invalid_field), (1, 4, 1, 1));
        assert!(r.last_error.as_deref().is_some_and(|e| e.contains("state")), "{:?}", r.last_error);
        assert_eq!(good.len(), GcVersion::V18.control_len());
        assert!(listener.poll().is_empty());
    }

    #[test]
    fn a_flood_is_read_a_batch_per_poll() {
        let mut listener = GameControllerListener::bind(&ListenerParams { bind: loopback(), max_per_poll: 4 }).unwrap();
        let to = listener.local_addr().unwrap();
        let raw = UdpSocket::bind(loopback()).unwrap();
        let mut sim = GameControllerSimulator::new(&GameControllerParams::builtin().game).unwrap();
        for _ in 0..10 {
            raw.send_to(&encode_control(&sim.next_packet()).unwrap(), to).unwrap();
        }
        let mut batches = Vec::new();
        let deadline = Instant::now() + WAIT;
        while batches.iter().sum::<usize>() < 10 && Instant::now() < deadline {
            let n = listener.poll().len();
            if n > 0 {
                batches.push(n);
            }
        }
        assert_eq!(batches.iter().sum::<usize>(), 10);
        assert!(batches.iter().all(|&n| n <= 4), "{batches:?}");
    }

    #[test]
    fn a_lost_packet_is_a_sequence_gap_but_still_returned() {
        let mut listener = GameControllerListener::bind(&listen()).unwrap();
        let to = listener.local_addr().unwrap();
        let raw = UdpSocket::bind(loopback()).unwrap();
        let mut sim = GameControllerSimulator::new(&GameControllerParams::builtin().game).unwrap();
        raw.send_to(&encode_control(&sim.next_packet()).unwrap(), to).unwrap();
        sim.next_packet();
        raw.send_to(&encode_control(&sim.next_packet()).unwrap(), to).unwrap();
        assert_eq!(poll_n(&mut listener, 2).len(), 2);
        assert_eq!(listener.stats().sequence_gaps, 1);
    }

    #[test]
    fn a_return_packet_from_the_shared_state_is_in_millimetres() {
        let mut s = touchline_agent::worldstate::SharedState::default();
        s.robot.id = 3;
        s.robot.pose = touchline_agent::frames::Pose2::new(1.25, -0.5, 0.75);
        s.ball.relative = touchline_agent::frames::Point2::new(0.8, 0.1);
        let p = return_packet(&s, 7, true, 0.5);
        assert_eq!((p.player_number, p.team_number, p.fallen, p.ball_age), (3, 7, true, 0.5));
        assert_eq!(p.pose, [1250.0, -500.0, 0.75]);
        assert!((p.ball[0] - 800.0).abs() < 1e-3 && (p.ball[1] - 100.0).abs() < 1e-3);
        assert_eq!(decode_return(&encode_return(&p)).unwrap(), p);
    }

    #[test]
    fn return_packets_go_out_at_their_rate_and_are_counted_per_robot() {
        let link = SimulatorLinkParams { bind: loopback(), to: Vec::new(), period: 0.5, max_per_poll: 64 };
        let mut referee = GameControllerSender::bind(&link).unwrap();
        let params = ReturnSenderParams { port: 3939, to: Some(referee.local_addr().unwrap()), period: 1.0 };
        let mut robots =
            [ReturnSender::new(loopback(), &params).unwrap(), ReturnSender::new(loopback(), &params).unwrap()];
        let packet = |player| ReturnPacket {
            player_number: player,
            team_number: 1,
            fallen: false,
            pose: [1000.0, -500.0, 0.25],
            ball_age: 0.5,
            ball: [300.0, 0.0],
        };
        let mut sent = 0;
        // 10 s in 0.05-s cycles: the first at 0, then one per second.
        for i in 0..200 {
            for (r, robot) in robots.iter_mut().enumerate() {
                sent += usize::from(robot.tick(f64::from(i) * 0.05, &packet(r as u8 + 1)).unwrap());
            }
        }
        assert_eq!(sent, 20);
        assert_eq!(robots[0].stats(), ReturnSenderStats { sent: 10, io_errors: 0 });
        let deadline = Instant::now() + WAIT;
        let mut got = 0;
        while got < sent && Instant::now() < deadline {
            got += referee.poll_returns().len();
        }
        let s = referee.stats();
        assert_eq!((got, s.returns_received), (20, 20));
        let counts: Vec<(u8, u8, u64)> = s.robots.iter().map(|r| (r.team_number, r.player_number, r.count)).collect();
        assert_eq!(counts, vec![(1, 1, 10), (1, 2, 10)]);
        assert_eq!(s.robots[1].last, packet(2));
        assert_eq!(s.robots[0].last_source, robots[0].local_addr().unwrap());
        // A bad return packet is counted, not fatal.
        UdpSocket::bind(loopback()).unwrap().send_to(b"RGrt\x03", referee.local_addr().unwrap()).unwrap();
        let deadline = Instant::now() + WAIT;
        while referee.stats().returns_received < 21 && Instant::now() < deadline {
            referee.poll_returns();
        }
        assert_eq!(referee.stats().returns_rejected.wrong_length, 1);
    }
}
