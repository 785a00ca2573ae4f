//! A robot's [`WorldModelDetail`], to the basestation (kind 4): what its
//! world model saw, for the station's views.

use touchline_agent::detail::{ObstacleOutline, WorldModelDetail};
use touchline_agent::frames::{Point2, Point3};

use super::frame::{DecodeError, Kind};
use super::wire::{F32, F64, POINT_F32, Reader, U8, Writer, evenly_spaced};

/// At most this many line points travel in a world-model detail.
pub const MAX_DETAIL_LINE_POINTS: usize = 64;
/// At most this many raw ball measurements travel in a world-model detail.
pub const MAX_DETAIL_BALLS: usize = 8;
/// At most this many obstacle outlines travel in a world-model detail.
pub const MAX_DETAIL_OBSTACLES: usize = 16;
/// At most this many trajectory samples travel in a world-model detail.
pub const MAX_DETAIL_TRAJECTORY: usize = 16;

/// left, right, id.
const OUTLINE_LEN: usize = 2 * POINT_F32 + 2 * U8;
/// robot, agent time, four counts, crossing flag, lists, crossing point.
pub(super) const MAX_DETAIL_PAYLOAD: usize = U8
    + F64
    + 5 * U8
    + (MAX_DETAIL_LINE_POINTS + MAX_DETAIL_BALLS) * POINT_F32
    + MAX_DETAIL_OBSTACLES * OUTLINE_LEN
    + MAX_DETAIL_TRAJECTORY * 3 * F32
    + POINT_F32;
/// Encodes a world-model detail; lists beyond their caps are thinned evenly.
pub fn encode_detail(d: &WorldModelDetail, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::Detail, sent_unix_us);
    w.u8(d.robot);
    w.f64(d.agent_time);
    w.count(d.line_points.len().min(MAX_DETAIL_LINE_POINTS));
    w.count(d.ball_measurements.len().min(MAX_DETAIL_BALLS));
    w.count(d.obstacles.len().min(MAX_DETAIL_OBSTACLES));
    w.count(d.trajectory.len().min(MAX_DETAIL_TRAJECTORY));
    w.u8(u8::from(d.crossing.is_some()));
    for p in evenly_spaced(&d.line_points, MAX_DETAIL_LINE_POINTS) {
        w.point(p.x, p.y);
    }
    for p in evenly_spaced(&d.ball_measurements, MAX_DETAIL_BALLS) {
        w.point(p.x, p.y);
    }
    for o in d.obstacles.iter().take(MAX_DETAIL_OBSTACLES) {
        w.point(o.left.x, o.left.y);
        w.point(o.right.x, o.right.y);
        w.u16(o.id);
    }
    for p in evenly_spaced(&d.trajectory, MAX_DETAIL_TRAJECTORY) {
        w.f32(p.x);
        w.f32(p.y);
        w.f32(p.z);
    }
    if let Some(c) = d.crossing {
        w.point(c.x, c.y);
    }
    w.finish()
}

pub(super) fn read_detail(r: &mut Reader<'_>) -> Result<WorldModelDetail, DecodeError> {
    let robot = r.u8("robot")?;
    let agent_time = r.f64("agent_time")?;
    let lines = r.count("line_points", MAX_DETAIL_LINE_POINTS)?;
    let balls = r.count("ball_measurements", MAX_DETAIL_BALLS)?;
    let obstacles = r.count("obstacles", MAX_DETAIL_OBSTACLES)?;
    let samples = r.count("trajectory", MAX_DETAIL_TRAJECTORY)?;
    let has_crossing = match r.u8("crossing")? {
        0 => false,
        1 => true,
        _ => return Err(DecodeError::InvalidField("crossing")),
    };
    let line_points = r.points("line_points", lines)?;
    let ball_measurements = r.points("ball_measurements", balls)?;
    let mut outlines = Vec::with_capacity(obstacles);
    for _ in 0..obstacles {
        let (lx, ly) = r.point("obstacles")?;
        let (rx, ry) = r.point("obstacles")?;
        let id = r.u16("obstacles")?;
        outlines.push(ObstacleOutline { left: Point2::new(lx, ly), right: Point2::new(rx, ry), id });
    }
    let mut trajectory = Vec::with_capacity(samples);
    for _ in 0..samples {
        trajectory.push(Point3::new(r.f32("trajectory")?, r.f32("trajectory")?, r.f32("trajectory")?));
    }
    let crossing = if has_crossing {
        let (x, y) = r.point("crossing")?;
        Some(Point2::new(x, y))
    } else {
        None
    };
    Ok(WorldModelDetail {
        robot,
        agent_time,
        line_points,
        ball_measurements,
        obstacles: outlines,
        trajectory,
        crossing,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::tests::{STAMP, close, close_pt, sample_detail};
    use crate::codec::{Body, DecodeError, HEADER_LEN, MAX_DATAGRAM, decode};

    #[test]
    fn detail_round_trips_with_lists_thinned_to_their_caps() {
        let d = sample_detail();
        let bytes = encode_detail(&d, STAMP);
        assert!(bytes.len() <= MAX_DATAGRAM);
        let Body::Detail(got) = decode(&bytes).unwrap().body else { panic!("wrong kind") };
        assert_eq!((got.robot, got.agent_time), (d.robot, d.agent_time));
        assert_eq!(got.line_points.len(), MAX_DETAIL_LINE_POINTS);
        assert_eq!(got.trajectory.len(), MAX_DETAIL_TRAJECTORY);
        assert!(close(got.trajectory[1].x, 0.2) && close(got.trajectory[1].z, 0.5));
        assert_eq!(got.obstacles[0].id, 4321);
        assert!(close_pt(got.obstacles[0].right, d.obstacles[0].right));
        assert!(close_pt(got.ball_measurements[0], d.ball_measurements[0]));
        assert!(close_pt(got.crossing.unwrap(), d.crossing.unwrap()));
        let none = WorldModelDetail { crossing: None, ..d };
        let Body::Detail(got) = decode(&encode_detail(&none, 0)).unwrap().body else { panic!() };
        assert_eq!(got.crossing, None);
        // The crossing flag is a bool: anything else is refused.
        let mut bad = encode_detail(&none, 0);
        bad[HEADER_LEN + U8 + F64 + 4 * U8] = 2;
        assert_eq!(decode(&bad), Err(DecodeError::InvalidField("crossing")));
    }
}
