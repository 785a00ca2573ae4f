//! The GameController's side of the monitor protocol (DESIGN.md
//! "GameController monitor side"), for Touchline's referee simulator: it
//! takes monitors' requests on UDP 3636 and remembers each monitor's IPv4
//! address, as GameController3 does; it then sends that address the
//! true-data control packets at `control_port` (3838) and every robot's
//! status packet at `status_port` (3940), behind the robot's IPv4 address.
//! Both ports are parameters, so that tests on one machine can use free ones.
//!
//! Only unicast monitors are taken. Control and status packets leave from a
//! socket of their own, on an ephemeral port, as GameController3's do.

use std::collections::BTreeSet;
use std::io;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, UdpSocket};

use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid};

use crate::referee::gamecontroller::monitor::decode_monitor_request;
use crate::referee::gamecontroller_link::{RejectCounts, is_unicast_ip};

/// Requests are 5 bytes; room to count a longer datagram at its length.
const RECV_BUFFER_LEN: usize = 2048;

/// `[service]` of `assets/referee/league_monitor.toml`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonitorServiceParams {
    /// Where requests arrive.
    pub bind: SocketAddr,
    /// A monitor's control-packet port.
    pub control_port: u16,
    /// A monitor's status-forward port.
    pub status_port: u16,
    /// Monitors remembered at most.
    pub max_monitors: usize,
    /// Most requests read per poll.
    pub max_per_poll: usize,
}

impl MonitorServiceParams {
    pub(crate) fn check(&self, source: &str) -> Result<(), ConfigError> {
        let ip = self.bind.ip();
        if ip.is_multicast() || matches!(ip, IpAddr::V4(v4) if v4.is_broadcast()) {
            return Err(invalid(source, format!("service.bind {}: groups are not joined", self.bind)));
        }
        if self.control_port == 0 || self.status_port == 0 {
            return Err(invalid(source, "service.control_port and service.status_port must not be 0"));
        }
        if self.max_monitors == 0 || self.max_per_poll == 0 {
            return Err(invalid(source, "service.max_monitors and service.max_per_poll must be at least 1"));
        }
        Ok(())
    }
}

/// What the service has done.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MonitorServiceStats {
    /// Valid requests, repeats included.
    pub requests: u64,
    pub rejected: RejectCounts,
    /// Requests from a group, an unspecified or an IPv6 address, or beyond
    /// `max_monitors`.
    pub refused: u64,
    /// Control packets sent, one per monitor.
    pub control_sent: u64,
    /// Status packets forwarded, one per monitor.
    pub status_forwarded: u64,
    pub io_errors: u64,
}

/// The GameController's monitor service.
pub struct MonitorService {
    requests: UdpSocket,
    out: UdpSocket,
    control_port: u16,
    status_port: u16,
    max_monitors: usize,
    max_per_poll: usize,
    monitors: BTreeSet<Ipv4Addr>,
    buf: Box<[u8; RECV_BUFFER_LEN]>,
    stats: MonitorServiceStats,
}

impl MonitorService {
    /// Binds the request port (`params.bind`; port 0 picks a free one) and a
    /// sending socket on an ephemeral port of the same host.
    pub fn bind(params: &MonitorServiceParams) -> io::Result<Self> {
        let requests = UdpSocket::bind(params.bind)?;
        requests.set_nonblocking(true)?;
        let out = UdpSocket::bind(SocketAddr::new(params.bind.ip(), 0))?;
        out.set_nonblocking(true)?;
        Ok(Self {
            requests,
            out,
            control_port: params.control_port,
            status_port: params.status_port,
            max_monitors: params.max_monitors,
            max_per_poll: params.max_per_poll,
            monitors: BTreeSet::new(),
            buf: Box::new([0; RECV_BUFFER_LEN]),
            stats: MonitorServiceStats::default(),
        })
    }

    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.requests.local_addr()
    }

    /// Where control and status packets leave from.
    pub fn sender_addr(&self) -> io::Result<SocketAddr> {
        self.out.local_addr()
    }

    /// Moves every monitor's control and status ports (tests whose monitor
    /// bound free ports).
    pub fn set_monitor_ports(&mut self, control_port: u16, status_port: u16) {
        (self.control_port, self.status_port) = (control_port, status_port);
    }

    /// The monitors registered, by address.
    pub fn monitors(&self) -> impl Iterator<Item = Ipv4Addr> + '_ {
        self.monitors.iter().copied()
    }

    pub fn stats(&self) -> &MonitorServiceStats {
        &self.stats
    }

    /// Takes the requests waiting (up to `max_per_poll`) and returns the
    /// monitors new since the last poll; never waits.
    pub fn poll(&mut self) -> Vec<Ipv4Addr> {
        let mut new = Vec::new();
        for _ in 0..self.max_per_poll {
            let (len, from) = match self.requests.recv_from(&mut self.buf[..]) {
                Ok(r) => r,
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => break,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(_) => {
                    self.stats.io_errors += 1;
                    break;
                }
            };
            if let Err(e) = decode_monitor_request(self.buf.get(..len).unwrap_or_default()) {
                self.stats.rejected.count(&e);
                continue;
            }
            self.stats.requests += 1;
            let ip = match from.ip() {
                IpAddr::V4(ip) if is_unicast_ip(IpAddr::V4(ip)) => ip,
                _ => {
                    self.stats.refused += 1;
                    continue;
                }
            };
            if self.monitors.contains(&ip) {
                continue;
            }
            if self.monitors.len() >= self.max_monitors {
                self.stats.refused += 1;
                continue;
            }
            self.monitors.insert(ip);
            new.push(ip);
        }
        new
    }

    /// Sends `bytes` to every monitor at `port`; a monitor that cannot be
    /// reached does not stop the others, and the first error is returned.
    fn send_all(&mut self, bytes: &[u8], port: u16) -> io::Result<usize> {
        let (mut sent, mut first_error) = (0, None);
        for ip in &self.monitors {
            match self.out.send_to(bytes, SocketAddr::from((*ip, port))) {
                Ok(_) => sent += 1,
                Err(e) => {
                    self.stats.io_errors += 1;
                    first_error.get_or_insert(e);
                }
            }
        }
        first_error.map_or(Ok(sent), Err)
    }

    /// Sends a control packet (the true data, as encoded) to every monitor;
    /// returns how many it went to.
    pub fn send_control(&mut self, control: &[u8]) -> io::Result<usize> {
        let sent = self.send_all(control, self.control_port)?;
        self.stats.control_sent += sent as u64;
        Ok(sent)
    }

    /// Forwards a robot's status (return) packet, as it arrived from
    /// `robot_ip`, to every monitor, behind the robot's address.
    pub fn forward_status(&mut self, robot_ip: Ipv4Addr, raw_return: &[u8]) -> io::Result<usize> {
        let mut bytes = Vec::with_capacity(4 + raw_return.len());
        bytes.extend_from_slice(&robot_ip.octets());
        bytes.extend_from_slice(raw_return);
        let sent = self.send_all(&bytes, self.status_port)?;
        self.stats.status_forwarded += sent as u64;
        Ok(sent)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::referee::gamecontroller::monitor::{MONITOR_REQUEST_LEN, decode_forwarded_status};
    use crate::referee::gamecontroller::{ReturnPacket, encode_return};
    use crate::referee::league_monitor::{LeagueMonitor, LeagueMonitorParams, MonitorChannel, MonitorHeard};
    use std::time::{Duration, Instant};

    const WAIT: Duration = Duration::from_secs(5);

    fn service_params() -> MonitorServiceParams {
        MonitorServiceParams { bind: "127.0.0.1:0".parse().unwrap(), ..LeagueMonitorParams::builtin().service }
    }

    fn receiver() -> UdpSocket {
        let s = UdpSocket::bind("127.0.0.1:0").unwrap();
        s.set_read_timeout(Some(WAIT)).unwrap();
        s
    }

    fn until_registered(service: &mut MonitorService) -> Vec<Ipv4Addr> {
        let deadline = Instant::now() + WAIT;
        loop {
            let new = service.poll();
            if !new.is_empty() || Instant::now() > deadline {
                return new;
            }
        }
    }

    #[test]
    fn a_request_registers_its_address_once_and_gets_control_and_status() {
        let mut service = MonitorService::bind(&service_params()).unwrap();
        let (control, status) = (receiver(), receiver());
        service.set_monitor_ports(control.local_addr().unwrap().port(), status.local_addr().unwrap().port());
        let monitor = UdpSocket::bind("127.0.0.1:0").unwrap();
        for _ in 0..3 {
            monitor.send_to(b"RGTr\x00", service.local_addr().unwrap()).unwrap();
        }
        assert_eq!(until_registered(&mut service), vec![Ipv4Addr::LOCALHOST]);
        let deadline = Instant::now() + WAIT;
        while service.stats().requests < 3 && Instant::now() < deadline {
            service.poll();
        }
        assert_eq!(service.monitors().collect::<Vec<_>>(), vec![Ipv4Addr::LOCALHOST]);
        assert_eq!(service.send_control(b"control bytes").unwrap(), 1);
        let p = ReturnPacket {
            player_number: 3,
            team_number: 12,
            fallen: true,
            pose: [1.0, 2.0, 3.0],
            ball_age: -1.0,
            ball: [0.0, 0.0],
        };
        assert_eq!(service.forward_status(Ipv4Addr::new(127, 0, 0, 3), &encode_return(&p)).unwrap(), 1);
        let mut buf = [0u8; 256];
        let (n, from) = control.recv_from(&mut buf).unwrap();
        assert_eq!((&buf[..n], from), (&b"control bytes"[..], service.sender_addr().unwrap()));
        let (n, _) = status.recv_from(&mut buf).unwrap();
        let f = decode_forwarded_status(&buf[..n]).unwrap();
        assert_eq!((f.robot_address, f.status), (Ipv4Addr::new(127, 0, 0, 3), p));
        let s = service.stats();
        assert_eq!((s.requests, s.control_sent, s.status_forwarded, s.refused), (3, 1, 1, 0));
    }

    #[test]
    fn bad_requests_are_counted_and_monitors_beyond_the_limit_refused() {
        let mut service = MonitorService::bind(&MonitorServiceParams { max_monitors: 1, ..service_params() }).unwrap();
        let to = service.local_addr().unwrap();
        let one = UdpSocket::bind("127.0.0.1:0").unwrap();
        one.send_to(b"RGTr", to).unwrap();
        one.send_to(b"XXXX\x00", to).unwrap();
        one.send_to(&[0u8; MONITOR_REQUEST_LEN + 1], to).unwrap();
        one.send_to(b"RGTr\x07", to).unwrap();
        assert_eq!(until_registered(&mut service), vec![Ipv4Addr::LOCALHOST]);
        // A second host, 127.0.0.2, is one too many.
        if let Ok(two) = UdpSocket::bind("127.0.0.2:0") {
            two.send_to(b"RGTr\x00", to).unwrap();
            let deadline = Instant::now() + WAIT;
            while service.stats().refused == 0 && Instant::now() < deadline {
                service.poll();
            }
            assert_eq!(service.stats().refused, 1);
        }
        let r = &service.stats().rejected;
        assert_eq!((r.wrong_length, r.wrong_header), (2, 1));
        assert_eq!(service.monitors().count(), 1);
    }

    #[test]
    fn the_league_monitor_registers_itself_and_hears_both_teams() {
        let mut service = MonitorService::bind(&service_params()).unwrap();
        let params = LeagueMonitorParams::builtin();
        let monitor_params = crate::referee::league_monitor::MonitorParams {
            control_bind: "127.0.0.1:0".parse().unwrap(),
            status_bind: "127.0.0.1:0".parse().unwrap(),
            ..params.monitor
        };
        let mut monitor = LeagueMonitor::bind(&monitor_params, service.local_addr().unwrap()).unwrap();
        service.set_monitor_ports(monitor.control_addr().unwrap().port(), monitor.status_addr().unwrap().port());
        monitor.poll(0.0);
        assert_eq!(until_registered(&mut service), vec![Ipv4Addr::LOCALHOST]);
        for (team, player) in [(5u8, 1u8), (5, 2), (12, 1)] {
            let p = ReturnPacket {
                player_number: player,
                team_number: team,
                fallen: false,
                pose: [0.0; 3],
                ball_age: -1.0,
                ball: [0.0; 2],
            };
            service.forward_status(Ipv4Addr::new(127, 0, team, player), &encode_return(&p)).unwrap();
        }
        let deadline = Instant::now() + WAIT;
        let mut heard = Vec::new();
        while heard.len() < 3 && Instant::now() < deadline {
            for d in monitor.poll(0.0) {
                if let (MonitorChannel::Status, Ok(MonitorHeard::Status(f))) = (d.channel, d.heard) {
                    heard.push((f.status.team_number, f.status.player_number, f.robot_address));
                }
            }
        }
        assert_eq!(
            heard,
            vec![
                (5, 1, Ipv4Addr::new(127, 0, 5, 1)),
                (5, 2, Ipv4Addr::new(127, 0, 5, 2)),
                (12, 1, Ipv4Addr::new(127, 0, 12, 1))
            ]
        );
    }
}
