//! The log form of the relayed referee call (channel `/station/referee`).

use super::{OutOfRange, narrow, phase, phase_code, set_piece, set_piece_code, team, team_code};
use crate::codec::RefereeRelay;
use touchline_agent::messages::RefereeSignal;

#[derive(Clone, PartialEq, prost::Message)]
pub struct RefereeRelayPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    #[prost(message, optional, tag = "2")]
    pub signal: Option<RefereeSignalPb>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct RefereeSignalPb {
    #[prost(int32, tag = "1")]
    pub phase: i32,
    #[prost(int32, tag = "2")]
    pub set_piece: i32,
    #[prost(int32, optional, tag = "3")]
    pub kicker: Option<i32>,
    #[prost(uint32, tag = "4")]
    pub score_cyan: u32,
    #[prost(uint32, tag = "5")]
    pub score_magenta: u32,
    #[prost(bool, tag = "6")]
    pub penalized: bool,
}

impl From<&RefereeRelay> for RefereeRelayPb {
    fn from(r: &RefereeRelay) -> Self {
        let RefereeRelay { robot, signal } = r;
        let RefereeSignal { phase, set_piece, kicker, score_cyan, score_magenta, penalized } = signal;
        RefereeRelayPb {
            robot: u32::from(*robot),
            signal: Some(RefereeSignalPb {
                phase: phase_code(*phase),
                set_piece: set_piece_code(*set_piece),
                kicker: kicker.map(team_code),
                score_cyan: u32::from(*score_cyan),
                score_magenta: u32::from(*score_magenta),
                penalized: *penalized,
            }),
        }
    }
}

impl TryFrom<RefereeRelayPb> for RefereeRelay {
    type Error = OutOfRange;
    fn try_from(pb: RefereeRelayPb) -> Result<Self, OutOfRange> {
        let s = pb.signal.unwrap_or_default();
        Ok(RefereeRelay {
            robot: narrow("robot", pb.robot)?,
            signal: RefereeSignal {
                phase: phase(s.phase)?,
                set_piece: set_piece(s.set_piece)?,
                kicker: s.kicker.map(team).transpose()?,
                score_cyan: narrow("signal.score_cyan", s.score_cyan)?,
                score_magenta: narrow("signal.score_magenta", s.score_magenta)?,
                penalized: s.penalized,
            },
        })
    }
}
