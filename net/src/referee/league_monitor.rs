//! The league monitor's sockets (DESIGN.md "GameController monitor side"):
//! what the league's TeamCommunicationMonitor does, inside the station. It
//! asks the GameController for the true data with a request to its UDP 3636,
//! at start and every `request_period` (a restarted GameController forgets
//! its monitors), then takes the control packets on `control_bind` (3838)
//! and both teams' forwarded status packets on `status_bind` (3940). It may
//! also count the team messages on the teams' ports (10000 + team), any
//! team's, without decoding them: only their number and largest size.
//!
//! Every datagram is handed back raw with what it decoded to, so the station
//! can log the bytes and a replay can read them again through
//! [`read_datagram`]. Bad datagrams are counted by kind, never a panic.
//! Parameters: `assets/referee/league_monitor.toml`; the GameController's
//! side is [`super::monitor_service`].

use std::collections::BTreeMap;
use std::io;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, UdpSocket};

use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};

use crate::referee::gamecontroller::monitor::{
    ForwardedStatus, MonitorRequest, decode_forwarded_status, encode_monitor_request,
};
use crate::referee::gamecontroller::{ControlPacket, GameControllerError, decode_control};
use crate::referee::gamecontroller_link::{RejectCounts, bind_nonblocking, drain, is_unicast_ip};
use crate::referee::monitor_service::MonitorServiceParams;
use crate::team::schedule::Schedule;

/// The built-in parameters.
pub const BUILTIN_PARAMS: &str = include_str!("../../../assets/referee/league_monitor.toml");
const BUILTIN_SOURCE: &str = "assets/referee/league_monitor.toml";

/// The largest UDP payload: a team message of any size is counted at its
/// real length, never cut to the buffer's.
const RECV_BUFFER_LEN: usize = 65_536;

/// One team's message port.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeamPortParams {
    /// The team's GameController number: what the datagrams are counted under.
    pub team: u8,
    pub bind: SocketAddr,
}

/// The monitor's side.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonitorParams {
    pub control_bind: SocketAddr,
    pub status_bind: SocketAddr,
    /// The GameController's request port, when only its host is given.
    pub request_port: u16,
    /// Seconds between requests.
    pub request_period: f64,
    pub request_version: u8,
    /// Most datagrams read from each socket per poll.
    pub max_per_poll: usize,
    pub team_messages: Vec<TeamPortParams>,
}

/// `assets/referee/league_monitor.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LeagueMonitorParams {
    pub monitor: MonitorParams,
    pub service: MonitorServiceParams,
}

/// A bind may be any local address but not a group: groups are never joined.
fn check_bind(source: &str, what: &str, addr: SocketAddr) -> Result<(), ConfigError> {
    let broadcast = matches!(addr.ip(), IpAddr::V4(v4) if v4.is_broadcast());
    if addr.ip().is_multicast() || broadcast {
        return Err(invalid(source, format!("{what} {addr}: multicast and broadcast groups are not joined")));
    }
    Ok(())
}

impl LeagueMonitorParams {
    /// Parses and checks the parameters; errors name the file and field.
    pub fn from_toml(text: &str, source: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source)?;
        let m = &p.monitor;
        check_bind(source, "monitor.control_bind", m.control_bind)?;
        check_bind(source, "monitor.status_bind", m.status_bind)?;
        if !(m.request_period.is_finite() && (0.05..=60.0).contains(&m.request_period)) {
            return Err(invalid(
                source,
                format!("monitor.request_period {} s is not in 0.05..=60 s", m.request_period),
            ));
        }
        if m.request_port == 0 {
            return Err(invalid(source, "monitor.request_port must not be 0"));
        }
        let mut teams = std::collections::BTreeSet::new();
        for t in &m.team_messages {
            check_bind(source, "monitor.team_messages.bind", t.bind)?;
            if !teams.insert(t.team) {
                return Err(invalid(source, format!("monitor.team_messages: team {} listed twice", t.team)));
            }
        }
        p.service.check(source)?;
        if m.max_per_poll == 0 {
            return Err(invalid(source, "monitor.max_per_poll must be at least 1"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN_PARAMS, BUILTIN_SOURCE)
            .expect("the built-in league monitor parameters are checked by a test")
    }
}

/// The GameController to ask, from `host` or `host:port` (the port
/// defaulting to `default_port`): one IPv4 unicast host, as the monitor
/// protocol's forwarded addresses are IPv4.
pub fn gamecontroller_addr(text: &str, default_port: u16) -> Result<SocketAddr, String> {
    let addr = match text.parse::<SocketAddr>() {
        Ok(a) => a,
        Err(_) => match text.parse::<Ipv4Addr>() {
            Ok(ip) => SocketAddr::from((ip, default_port)),
            Err(_) => return Err(format!("{text:?} is neither an IPv4 address nor address:port")),
        },
    };
    if !addr.is_ipv4() || !is_unicast_ip(addr.ip()) || addr.port() == 0 {
        return Err(format!("{addr} is not one IPv4 unicast host and port"));
    }
    Ok(addr)
}

/// Which socket a datagram came in on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub enum MonitorChannel {
    Control,
    Status,
    /// A team's message port, by team number.
    TeamMessage(u8),
}

/// What a datagram says.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum MonitorHeard {
    /// Boxed: a control packet is eight times a status.
    Control(Box<ControlPacket>),
    Status(ForwardedStatus),
    /// A team message, counted by size only.
    TeamMessage {
        team: u8,
        bytes: usize,
    },
}

/// Reads one datagram of `channel`: a control packet, a forwarded status, or
/// (not decoded) a team message. The live monitor and a replay both read
/// through this.
pub fn read_datagram(channel: MonitorChannel, bytes: &[u8]) -> Result<MonitorHeard, GameControllerError> {
    Ok(match channel {
        MonitorChannel::Control => MonitorHeard::Control(Box::new(decode_control(bytes)?)),
        MonitorChannel::Status => MonitorHeard::Status(decode_forwarded_status(bytes)?),
        MonitorChannel::TeamMessage(team) => MonitorHeard::TeamMessage { team, bytes: bytes.len() },
    })
}

/// One datagram as received, and what it was read as.
#[derive(Clone, Debug, PartialEq)]
pub struct MonitorDatagram {
    pub channel: MonitorChannel,
    pub bytes: Vec<u8>,
    pub heard: Result<MonitorHeard, GameControllerError>,
}

/// One team's messages on its port.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct TeamMessageStats {
    pub messages: u64,
    pub largest_bytes: usize,
}

/// What the monitor has done.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MonitorStats {
    pub requests_sent: u64,
    /// Valid control packets.
    pub control_packets: u64,
    pub control_rejected: RejectCounts,
    /// Valid forwarded status packets.
    pub status_packets: u64,
    pub status_rejected: RejectCounts,
    /// Per team number.
    pub team_messages: BTreeMap<u8, TeamMessageStats>,
    /// Socket errors other than "nothing to read" (a failed request among them).
    pub io_errors: u64,
    /// Who sent the last valid control packet.
    pub last_control_source: Option<SocketAddr>,
}

/// The monitor's sockets.
pub struct LeagueMonitor {
    control: UdpSocket,
    status: UdpSocket,
    teams: Vec<(u8, UdpSocket)>,
    gamecontroller: SocketAddr,
    request: [u8; 5],
    schedule: Schedule,
    max_per_poll: usize,
    buf: Box<[u8]>,
    stats: MonitorStats,
}

impl LeagueMonitor {
    /// Binds every socket (port 0 picks a free one) and will ask
    /// `gamecontroller` (see [`gamecontroller_addr`]) for the true data.
    pub fn bind(params: &MonitorParams, gamecontroller: SocketAddr) -> io::Result<Self> {
        if !is_unicast_ip(gamecontroller.ip()) {
            return Err(io::Error::new(io::ErrorKind::InvalidInput, format!("{gamecontroller} is not a unicast host")));
        }
        let teams = params
            .team_messages
            .iter()
            .map(|t| -> io::Result<(u8, UdpSocket)> { Ok((t.team, bind_nonblocking(t.bind)?)) })
            .collect::<io::Result<Vec<_>>>()?;
        Ok(Self {
            control: bind_nonblocking(params.control_bind)?,
            status: bind_nonblocking(params.status_bind)?,
            teams,
            gamecontroller,
            request: encode_monitor_request(&MonitorRequest { version: params.request_version }),
            schedule: Schedule::new(params.request_period),
            max_per_poll: params.max_per_poll,
            buf: vec![0; RECV_BUFFER_LEN].into_boxed_slice(),
            stats: MonitorStats::default(),
        })
    }

    /// Where the control packets arrive; the requests leave from here, so
    /// the GameController answers at this socket's address.
    pub fn control_addr(&self) -> io::Result<SocketAddr> {
        self.control.local_addr()
    }

    pub fn status_addr(&self) -> io::Result<SocketAddr> {
        self.status.local_addr()
    }

    /// Each counted team's port.
    pub fn team_addrs(&self) -> io::Result<Vec<(u8, SocketAddr)>> {
        self.teams.iter().map(|(team, s)| Ok((*team, s.local_addr()?))).collect()
    }

    pub fn gamecontroller(&self) -> SocketAddr {
        self.gamecontroller
    }

    pub fn stats(&self) -> &MonitorStats {
        &self.stats
    }

    /// Sends the request when due (`now_s` on any steady clock, s), then
    /// reads what has arrived on each socket (up to `max_per_poll` each);
    /// never waits.
    pub fn poll(&mut self, now_s: f64) -> Vec<MonitorDatagram> {
        if self.schedule.due(now_s) {
            match self.control.send_to(&self.request, self.gamecontroller) {
                Ok(_) => self.stats.requests_sent += 1,
                Err(_) => self.stats.io_errors += 1,
            }
        }
        let mut out = Vec::new();
        let sockets = [(MonitorChannel::Control, &self.control), (MonitorChannel::Status, &self.status)]
            .into_iter()
            .chain(self.teams.iter().map(|(team, s)| (MonitorChannel::TeamMessage(*team), s)));
        let stats = &mut self.stats;
        for (channel, socket) in sockets {
            drain(socket, &mut self.buf, self.max_per_poll, &mut stats.io_errors, |bytes, from| {
                let heard = read_datagram(channel, bytes);
                match (&heard, channel) {
                    (Ok(MonitorHeard::Control(_)), _) => {
                        stats.control_packets += 1;
                        stats.last_control_source = Some(from);
                    }
                    (Ok(MonitorHeard::Status(_)), _) => stats.status_packets += 1,
                    (Ok(MonitorHeard::TeamMessage { team, bytes }), _) => {
                        let t = stats.team_messages.entry(*team).or_default();
                        t.messages += 1;
                        t.largest_bytes = t.largest_bytes.max(*bytes);
                    }
                    (Err(e), MonitorChannel::Control) => stats.control_rejected.count(e),
                    (Err(e), _) => stats.status_rejected.count(e),
                }
                out.push(MonitorDatagram { channel, bytes: bytes.to_vec(), heard });
            });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::referee::gamecontroller::monitor::{MONITOR_REQUEST_PORT, STATUS_FORWARD_PORT, decode_monitor_request};
    use crate::referee::gamecontroller::{CONTROL_PORT, ReturnPacket, encode_return};
    use std::time::{Duration, Instant};

    /// Loopback delivers at once; tests only wait this long when broken.
    const WAIT: Duration = Duration::from_secs(5);

    fn loopback() -> SocketAddr {
        "127.0.0.1:0".parse().unwrap()
    }

    fn params(teams: Vec<TeamPortParams>) -> MonitorParams {
        MonitorParams {
            control_bind: loopback(),
            status_bind: loopback(),
            team_messages: teams,
            ..LeagueMonitorParams::builtin().monitor
        }
    }

    fn poll_until(m: &mut LeagueMonitor, now_s: f64, n: usize) -> Vec<MonitorDatagram> {
        let deadline = Instant::now() + WAIT;
        let mut got = Vec::new();
        while got.len() < n && Instant::now() < deadline {
            got.extend(m.poll(now_s));
        }
        got
    }

    #[test]
    fn builtin_parameters_are_loopback_on_the_league_ports() {
        let p = LeagueMonitorParams::builtin();
        assert!(p.monitor.control_bind.ip().is_loopback() && p.monitor.status_bind.ip().is_loopback());
        assert_eq!((p.monitor.control_bind.port(), p.monitor.status_bind.port()), (CONTROL_PORT, STATUS_FORWARD_PORT));
        assert_eq!(p.monitor.request_port, MONITOR_REQUEST_PORT);
        assert!(p.service.bind.ip().is_loopback());
        assert_eq!((p.service.bind.port(), p.service.control_port, p.service.status_port), (3636, 3838, 3940));
    }

    #[test]
    fn groups_unknown_fields_and_bad_periods_are_refused() {
        let bad = [
            ("control_bind = \"127.0.0.1:3838\"", "control_bind = \"239.0.0.1:3838\"", "monitor.control_bind"),
            ("status_bind = \"127.0.0.1:3940\"", "status_bind = \"255.255.255.255:3940\"", "monitor.status_bind"),
            ("team_messages = []", "team_messages = [{ team = 1, bind = \"224.0.0.9:10001\" }]", "team_messages"),
            ("request_period = 2.0", "request_period = 0.0", "request_period"),
            ("max_per_poll = 256", "max_per_poll = 0", "max_per_poll"),
            ("request_version = 0", "request_version = 0\nrequest_verison = 1", "request_verison"),
            ("bind = \"127.0.0.1:3636\"", "bind = \"239.1.1.1:3636\"", "service.bind"),
        ];
        for (from, to, named) in bad {
            let text = BUILTIN_PARAMS.replace(from, to);
            assert_ne!(text, BUILTIN_PARAMS, "{from}");
            let e = LeagueMonitorParams::from_toml(&text, "lm.toml").unwrap_err().to_string();
            assert!(e.starts_with("lm.toml") && e.contains(named), "{named}: {e}");
        }
        let twice =
            "team_messages = [{ team = 1, bind = \"127.0.0.1:10001\" }, { team = 1, bind = \"127.0.0.1:10002\" }]";
        assert!(
            LeagueMonitorParams::from_toml(&BUILTIN_PARAMS.replace("team_messages = []", twice), "lm.toml").is_err()
        );
    }

    #[test]
    fn the_gamecontroller_is_one_ipv4_unicast_host() {
        assert_eq!(gamecontroller_addr("127.0.0.1", 3636), Ok("127.0.0.1:3636".parse().unwrap()));
        assert_eq!(gamecontroller_addr("127.0.0.5:4000", 3636), Ok("127.0.0.5:4000".parse().unwrap()));
        for bad in ["255.255.255.255", "239.1.2.3:3636", "0.0.0.0", "[::1]:3636", "gc.local", "127.0.0.1:0", ""] {
            assert!(gamecontroller_addr(bad, 3636).is_err(), "{bad}");
        }
    }

    fn status(team: u8, player: u8) -> ReturnPacket {
        ReturnPacket {
            player_number: player,
            team_number: team,
            fallen: false,
            pose: [1000.0, -500.0, 0.5],
            ball_age: 1.5,
            ball: [300.0, 100.0],
        }
    }

    #[test]
    fn requests_go_out_at_start_and_every_period_from_the_control_socket() {
        let gc = UdpSocket::bind(loopback()).unwrap();
        gc.set_read_timeout(Some(WAIT)).unwrap();
        let mut m = LeagueMonitor::bind(&params(Vec::new()), gc.local_addr().unwrap()).unwrap();
        let period = LeagueMonitorParams::builtin().monitor.request_period;
        // 0, one period and two periods on: three requests, none between.
        for t in [0.0, period * 0.5, period, period * 1.5, period * 2.0] {
            m.poll(t);
        }
        assert_eq!(m.stats().requests_sent, 3);
        let mut buf = [0u8; 64];
        for _ in 0..3 {
            let (n, from) = gc.recv_from(&mut buf).unwrap();
            assert_eq!(decode_monitor_request(&buf[..n]).unwrap().version, 0);
            assert_eq!(from, m.control_addr().unwrap());
        }
    }

    #[test]
    fn control_status_and_team_messages_are_read_counted_and_kept_raw() {
        let gc = UdpSocket::bind(loopback()).unwrap();
        let team = TeamPortParams { team: 7, bind: loopback() };
        let mut m = LeagueMonitor::bind(&params(vec![team]), gc.local_addr().unwrap()).unwrap();
        let raw = UdpSocket::bind(loopback()).unwrap();
        let forwarded = |ip: [u8; 4], p: ReturnPacket| {
            let mut b = ip.to_vec();
            b.extend_from_slice(&encode_return(&p));
            b
        };
        let status_to = m.status_addr().unwrap();
        raw.send_to(&forwarded([127, 0, 0, 9], status(7, 2)), status_to).unwrap();
        raw.send_to(&forwarded([127, 0, 0, 10], status(12, 4)), status_to).unwrap();
        // A bare return packet (no address), and garbage.
        raw.send_to(&encode_return(&status(7, 3)), status_to).unwrap();
        let mut bad_header = forwarded([127, 0, 0, 9], status(7, 2));
        bad_header[4] = b'X';
        raw.send_to(&bad_header, status_to).unwrap();
        // A control packet of no known version, and one far too short.
        let control_to = m.control_addr().unwrap();
        raw.send_to(b"RGme\x11", control_to).unwrap();
        raw.send_to(b"RG", control_to).unwrap();
        let team_to = m.team_addrs().unwrap()[0].1;
        raw.send_to(&[0xAB; 40], team_to).unwrap();
        raw.send_to(&[0xCD; 3000], team_to).unwrap();
        let got = poll_until(&mut m, 0.0, 8);
        assert_eq!(got.len(), 8);
        let s = m.stats();
        assert_eq!((s.status_packets, s.status_rejected.wrong_length, s.status_rejected.wrong_header), (2, 1, 1));
        assert_eq!((s.control_packets, s.control_rejected.wrong_version, s.control_rejected.wrong_length), (0, 1, 1));
        assert_eq!(s.team_messages[&7], TeamMessageStats { messages: 2, largest_bytes: 3000 });
        let statuses: Vec<(Ipv4Addr, u8, u8)> = got
            .iter()
            .filter_map(|d| match &d.heard {
                Ok(MonitorHeard::Status(f)) => Some((f.robot_address, f.status.team_number, f.status.player_number)),
                _ => None,
            })
            .collect();
        assert_eq!(statuses, vec![(Ipv4Addr::new(127, 0, 0, 9), 7, 2), (Ipv4Addr::new(127, 0, 0, 10), 12, 4)]);
        // The bytes kept read back to the same thing.
        for d in &got {
            assert_eq!(read_datagram(d.channel, &d.bytes), d.heard);
        }
        assert!(m.poll(0.0).is_empty());
    }

    #[test]
    fn a_flood_is_read_a_batch_per_poll_per_socket() {
        let gc = UdpSocket::bind(loopback()).unwrap();
        let mut m =
            LeagueMonitor::bind(&MonitorParams { max_per_poll: 3, ..params(Vec::new()) }, gc.local_addr().unwrap())
                .unwrap();
        let raw = UdpSocket::bind(loopback()).unwrap();
        for _ in 0..10 {
            raw.send_to(b"noise", m.status_addr().unwrap()).unwrap();
        }
        let deadline = Instant::now() + WAIT;
        let mut batches = Vec::new();
        while batches.iter().sum::<usize>() < 10 && Instant::now() < deadline {
            let n = m.poll(0.0).len();
            if n > 0 {
                batches.push(n);
            }
        }
        assert_eq!(batches.iter().sum::<usize>(), 10);
        assert!(batches.iter().all(|&n| n <= 3), "{batches:?}");
    }
}
