//! The log form of a league-monitor datagram (channel `/station/monitor`):
//! the bytes as received, so that a replay reads them through the same
//! decoder as the live monitor (`crate::referee::league_monitor::read_datagram`).

use super::OutOfRange;
use crate::referee::league_monitor::MonitorChannel;

#[derive(Clone, PartialEq, prost::Message)]
pub struct MonitorDatagramPb {
    #[prost(int32, tag = "1")]
    pub channel: i32,
    #[prost(uint32, tag = "2")]
    pub team: u32,
    #[prost(bytes = "vec", tag = "3")]
    pub data: Vec<u8>,
}

impl MonitorDatagramPb {
    pub fn new(channel: MonitorChannel, data: &[u8]) -> Self {
        let (channel, team) = match channel {
            MonitorChannel::Control => (0, 0),
            MonitorChannel::Status => (1, 0),
            MonitorChannel::TeamMessage(team) => (2, u32::from(team)),
        };
        MonitorDatagramPb { channel, team, data: data.to_vec() }
    }

    /// The channel it names; an error for a code or team out of range.
    pub fn channel(&self) -> Result<MonitorChannel, OutOfRange> {
        match self.channel {
            0 => Ok(MonitorChannel::Control),
            1 => Ok(MonitorChannel::Status),
            2 => Ok(MonitorChannel::TeamMessage(super::narrow("team", self.team)?)),
            v => Err(OutOfRange { field: "channel", value: i64::from(v) }),
        }
    }
}
