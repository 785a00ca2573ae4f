//! The GameController's monitor side (DESIGN.md "GameController monitor
//! side"; GameController3 and the HSL GameController): a monitor, such as
//! the league's TeamCommunicationMonitor or Touchline's station, sends a
//! 5-byte request ("RGTr" and a version byte) to UDP 3636. The
//! GameController then sends it the control packets with the true data (no
//! delayed states) on 3838, and forwards every status (return) packet it
//! receives on 3939 to the monitor's port 3940, prefixed with the 4-byte
//! IPv4 address of the robot that sent it.

use std::net::Ipv4Addr;

use super::codec::Fields;
use super::{GameControllerError, RETURN_LEN, ReturnPacket, decode_return, encode_return};

/// UDP port where the GameController takes monitor requests.
pub const MONITOR_REQUEST_PORT: u16 = 3636;
/// UDP port where a monitor receives the forwarded status packets.
pub const STATUS_FORWARD_PORT: u16 = 3940;
pub const MONITOR_REQUEST_HEADER: [u8; 4] = *b"RGTr";
/// The request's version byte as Touchline sends it. The GameControllers'
/// value could not be confirmed from their sources here, so Touchline's
/// referee simulator takes any version byte.
pub const MONITOR_REQUEST_VERSION: u8 = 0;
pub const MONITOR_REQUEST_LEN: usize = 5;
/// A forwarded status packet: the robot's IPv4 address, then its return packet.
pub const FORWARDED_STATUS_LEN: usize = 4 + RETURN_LEN;

/// A monitor's request to receive the true data.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct MonitorRequest {
    pub version: u8,
}

/// Encodes a monitor request.
pub fn encode_monitor_request(r: &MonitorRequest) -> [u8; MONITOR_REQUEST_LEN] {
    let [a, b, c, d] = MONITOR_REQUEST_HEADER;
    [a, b, c, d, r.version]
}

/// Decodes a monitor request, checking its length and header.
pub fn decode_monitor_request(bytes: &[u8]) -> Result<MonitorRequest, GameControllerError> {
    if bytes.len() != MONITOR_REQUEST_LEN {
        return Err(GameControllerError::MonitorLength {
            len: bytes.len(),
            what: "a monitor request",
            expected: MONITOR_REQUEST_LEN,
        });
    }
    let mut f = Fields { bytes, at: 0 };
    let got = f.four();
    if got != MONITOR_REQUEST_HEADER {
        return Err(GameControllerError::BadHeader { got, expected: "RGTr" });
    }
    Ok(MonitorRequest { version: f.u8() })
}

/// A robot's status packet as the GameController forwards it to a monitor.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ForwardedStatus {
    /// Who sent it to the GameController.
    pub robot_address: Ipv4Addr,
    pub status: ReturnPacket,
}

/// Encodes a forwarded status packet.
pub fn encode_forwarded_status(s: &ForwardedStatus) -> [u8; FORWARDED_STATUS_LEN] {
    let mut out = [0u8; FORWARDED_STATUS_LEN];
    out[..4].copy_from_slice(&s.robot_address.octets());
    out[4..].copy_from_slice(&encode_return(&s.status));
    out
}

/// Decodes a forwarded status packet: its length, then the return packet
/// behind the address, as strictly as [`decode_return`].
pub fn decode_forwarded_status(bytes: &[u8]) -> Result<ForwardedStatus, GameControllerError> {
    if bytes.len() != FORWARDED_STATUS_LEN {
        return Err(GameControllerError::MonitorLength {
            len: bytes.len(),
            what: "a forwarded status packet",
            expected: FORWARDED_STATUS_LEN,
        });
    }
    let (address, status) = bytes.split_at(4);
    let octets: [u8; 4] = address.try_into().map_err(|_| GameControllerError::MonitorLength {
        len: bytes.len(),
        what: "a forwarded status packet",
        expected: FORWARDED_STATUS_LEN,
    })?;
    Ok(ForwardedStatus { robot_address: Ipv4Addr::from(octets), status: decode_return(status)? })
}
