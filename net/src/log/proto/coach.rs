//! The log form of the coach's cover duties (channel `/station/coach`).

use super::{MM, OutOfRange, fixed, narrow, unfixed};
use crate::codec::CoachMessage;
use touchline_agent::frames::Point2;
use touchline_agent::play::coach::CoverAssignment;

#[derive(Clone, PartialEq, prost::Message)]
pub struct CoachMessagePb {
    #[prost(message, repeated, tag = "1")]
    pub assignments: Vec<CoverAssignmentPb>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct CoverAssignmentPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    #[prost(uint32, tag = "2")]
    pub track: u32,
    #[prost(sint32, tag = "3")]
    pub opponent_x_mm: i32,
    #[prost(sint32, tag = "4")]
    pub opponent_y_mm: i32,
    #[prost(sint32, tag = "5")]
    pub cover_at_x_mm: i32,
    #[prost(sint32, tag = "6")]
    pub cover_at_y_mm: i32,
}

impl From<&CoachMessage> for CoachMessagePb {
    fn from(c: &CoachMessage) -> Self {
        let CoachMessage { assignments } = c;
        CoachMessagePb {
            assignments: assignments
                .iter()
                .map(|&CoverAssignment { robot, track, opponent, cover_at }| CoverAssignmentPb {
                    robot: u32::from(robot),
                    track: u32::from(track),
                    opponent_x_mm: fixed(opponent.x, MM),
                    opponent_y_mm: fixed(opponent.y, MM),
                    cover_at_x_mm: fixed(cover_at.x, MM),
                    cover_at_y_mm: fixed(cover_at.y, MM),
                })
                .collect(),
        }
    }
}

impl TryFrom<CoachMessagePb> for CoachMessage {
    type Error = OutOfRange;
    fn try_from(pb: CoachMessagePb) -> Result<Self, OutOfRange> {
        let assignments = pb
            .assignments
            .into_iter()
            .map(|a| {
                Ok(CoverAssignment {
                    robot: narrow("assignments.robot", a.robot)?,
                    track: narrow("assignments.track", a.track)?,
                    opponent: Point2::new(unfixed(a.opponent_x_mm, MM), unfixed(a.opponent_y_mm, MM)),
                    cover_at: Point2::new(unfixed(a.cover_at_x_mm, MM), unfixed(a.cover_at_y_mm, MM)),
                })
            })
            .collect::<Result<_, OutOfRange>>()?;
        Ok(CoachMessage { assignments })
    }
}
