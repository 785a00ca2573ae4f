//! The coach's cover duties, basestation to robots (kind 5; thesis §4.5.4).

use touchline_agent::frames::Point2;
use touchline_agent::play::coach::CoverAssignment;

use super::frame::{DecodeError, HEADER_LEN, Kind, MAX_DATAGRAM};
use super::wire::{POINT_F32, Reader, U8, Writer};

/// At most this many cover duties in one coach message (a team's field players).
pub const MAX_COVER_ASSIGNMENTS: usize = 8;
/// robot, track, opponent, cover point.
const COVER_LEN: usize = U8 + 2 * U8 + 2 * POINT_F32;
const _: () = assert!(HEADER_LEN + U8 + MAX_COVER_ASSIGNMENTS * COVER_LEN <= MAX_DATAGRAM);

/// The coach's cover duties as the basestation sends them (§4.5.4).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CoachMessage {
    pub assignments: Vec<CoverAssignment>,
}

/// Encodes the coach's duties; those beyond [`MAX_COVER_ASSIGNMENTS`] are dropped.
pub fn encode_coach(c: &CoachMessage, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::Coach, sent_unix_us);
    let list = &c.assignments[..c.assignments.len().min(MAX_COVER_ASSIGNMENTS)];
    w.count(list.len());
    for a in list {
        w.u8(a.robot);
        w.u16(a.track);
        w.point(a.opponent.x, a.opponent.y);
        w.point(a.cover_at.x, a.cover_at.y);
    }
    w.finish()
}

pub(super) fn read_coach(r: &mut Reader<'_>) -> Result<CoachMessage, DecodeError> {
    let count = r.count("assignments", MAX_COVER_ASSIGNMENTS)?;
    let mut assignments = Vec::with_capacity(count);
    for _ in 0..count {
        let robot = r.u8("assignments.robot")?;
        let track = r.u16("assignments.track")?;
        let (ox, oy) = r.point("assignments.opponent")?;
        let (cx, cy) = r.point("assignments.cover_at")?;
        assignments.push(CoverAssignment {
            robot,
            track,
            opponent: Point2::new(ox, oy),
            cover_at: Point2::new(cx, cy),
        });
    }
    Ok(CoachMessage { assignments })
}
