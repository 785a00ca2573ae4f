//! A [`SensorFrame`], body to agent on the local RTDB (kind 2): the robot's
//! vision, odometry, referee call and body block.

use touchline_agent::frames::{Point2, Point3, Robot, Twist2};
use touchline_agent::messages::{FrontalBlob, SensorFrame};

use super::body_block::{MAX_BODY_BLOCK_LEN, SENSOR_BODY_FLAGS_KNOWN, read_body_block, write_body_block};
use super::frame::{DecodeError, Kind};
use super::referee::{REFEREE_LEN, read_referee_signal, write_referee};
use super::wire::{F32, F64, POINT_F32, Reader, U8, Writer, bit, evenly_spaced, team_code, team_from_code};

/// At most this many line points travel in a sensor frame.
pub const MAX_LINE_POINTS: usize = 104;
/// At most this many obstacle border points travel in a sensor frame.
pub const MAX_OBSTACLE_POINTS: usize = 32;
/// At most this many ball candidates travel in a sensor frame.
pub const MAX_BALL_CANDIDATES: usize = 12;
/// At most this many frontal-camera ball blobs travel in a sensor frame.
pub const MAX_FRONTAL_BLOBS: usize = 4;
/// At most this many depth-sensor balls travel in a sensor frame.
pub const MAX_DEPTH_BALLS: usize = 4;

/// robot, team, time, heading, compass, odometry (3), battery, flags, referee, five counts.
const SENSOR_FIXED_LEN: usize = 2 * U8 + F64 + 2 * F32 + 3 * F32 + F32 + U8 + REFEREE_LEN + 5 * U8;
pub(super) const MAX_SENSOR_FRAME_PAYLOAD: usize = SENSOR_FIXED_LEN
    + (MAX_LINE_POINTS + MAX_OBSTACLE_POINTS + MAX_BALL_CANDIDATES) * POINT_F32
    + (MAX_FRONTAL_BLOBS + MAX_DEPTH_BALLS) * 3 * F32
    + MAX_BODY_BLOCK_LEN;

const SENSOR_FLAG_BALL_IN_GAP: u8 = 1 << 0;
const SENSOR_FLAG_PENALIZED: u8 = 1 << 1;
const SENSOR_FLAG_FALLEN: u8 = 1 << 2;
const SENSOR_FLAGS_KNOWN: u8 = SENSOR_FLAG_BALL_IN_GAP | SENSOR_FLAG_PENALIZED | SENSOR_FLAG_FALLEN;

/// Encodes a sensor frame. Point lists longer than their cap are thinned by
/// taking evenly spaced points, so that a radial scan keeps its whole angular
/// coverage rather than losing one sector.
pub fn encode_sensor_frame(f: &SensorFrame, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::SensorFrame, sent_unix_us);
    w.u8(f.robot);
    w.u8(team_code(f.team));
    w.f64(f.time);
    w.f32(f.heading);
    w.f32(f.compass);
    w.f32(f.odometry.vx);
    w.f32(f.odometry.vy);
    w.f32(f.odometry.omega);
    w.f32_raw(f.battery);
    w.u8(bit(f.ball_in_gap, SENSOR_FLAG_BALL_IN_GAP)
        | bit(f.referee.penalized, SENSOR_FLAG_PENALIZED)
        | bit(f.fallen, SENSOR_FLAG_FALLEN));
    write_referee(&mut w, &f.referee);

    let lists: [(&[Point2<Robot>], usize); 3] = [
        (&f.line_points, MAX_LINE_POINTS),
        (&f.obstacle_points, MAX_OBSTACLE_POINTS),
        (&f.ball_candidates, MAX_BALL_CANDIDATES),
    ];
    // All counts first, then all points, so a reader can bound the whole
    // frame before touching any point.
    for (points, cap) in lists {
        w.count(points.len().min(cap));
    }
    w.count(f.frontal_blobs.len().min(MAX_FRONTAL_BLOBS));
    w.count(f.depth_balls.len().min(MAX_DEPTH_BALLS));
    for (points, cap) in lists {
        for p in evenly_spaced(points, cap) {
            w.point(p.x, p.y);
        }
    }
    for b in f.frontal_blobs.iter().take(MAX_FRONTAL_BLOBS) {
        w.f32_raw(b.u);
        w.f32_raw(b.v);
        w.f32_raw(b.width);
    }
    for p in f.depth_balls.iter().take(MAX_DEPTH_BALLS) {
        w.f32(p.x);
        w.f32(p.y);
        w.f32(p.z);
    }
    write_body_block(&mut w, &f.batteries, f.kicker, &f.grabber, f.cursor_applied, 0);
    w.finish()
}

pub(super) fn read_sensor_frame(r: &mut Reader<'_>) -> Result<SensorFrame, DecodeError> {
    let robot = r.u8("robot")?;
    let team = team_from_code(r.u8("team")?).ok_or(DecodeError::InvalidField("team"))?;
    let time = r.f64("time")?;
    let heading = r.f32("heading")?;
    let compass = r.f32("compass")?;
    let odometry = Twist2 { vx: r.f32("odometry")?, vy: r.f32("odometry")?, omega: r.f32("odometry")? };
    let battery = r.f32_raw("battery")?;
    let flags = r.flags("flags", SENSOR_FLAGS_KNOWN)?;
    let referee = read_referee_signal(r, flags & SENSOR_FLAG_PENALIZED != 0)?;

    let lines = r.count("line_points", MAX_LINE_POINTS)?;
    let obstacles = r.count("obstacle_points", MAX_OBSTACLE_POINTS)?;
    let balls = r.count("ball_candidates", MAX_BALL_CANDIDATES)?;
    let blobs = r.count("frontal_blobs", MAX_FRONTAL_BLOBS)?;
    let depths = r.count("depth_balls", MAX_DEPTH_BALLS)?;
    let line_points = r.points("line_points", lines)?;
    let obstacle_points = r.points("obstacle_points", obstacles)?;
    let ball_candidates = r.points("ball_candidates", balls)?;
    let mut frontal_blobs = Vec::with_capacity(blobs);
    for _ in 0..blobs {
        let (u, v, width) = (r.f32_raw("frontal_blobs")?, r.f32_raw("frontal_blobs")?, r.f32_raw("frontal_blobs")?);
        if !(u.is_finite() && v.is_finite() && width.is_finite() && width > 0.0) {
            return Err(DecodeError::InvalidField("frontal_blobs"));
        }
        frontal_blobs.push(FrontalBlob { u, v, width });
    }
    let mut depth_balls = Vec::with_capacity(depths);
    for _ in 0..depths {
        let (x, y, z) = (r.f32("depth_balls")?, r.f32("depth_balls")?, r.f32("depth_balls")?);
        depth_balls.push(Point3::new(x, y, z));
    }
    let body = read_body_block(r, SENSOR_BODY_FLAGS_KNOWN)?;
    Ok(SensorFrame {
        batteries: body.batteries,
        kicker: body.kicker,
        grabber: body.grabber,
        cursor_applied: body.applied,
        robot,
        team,
        time,
        line_points,
        obstacle_points,
        ball_candidates,
        heading,
        compass,
        odometry,
        battery,
        ball_in_gap: flags & SENSOR_FLAG_BALL_IN_GAP != 0,
        fallen: flags & SENSOR_FLAG_FALLEN != 0,
        referee,
        frontal_blobs,
        depth_balls,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::tests::{STAMP, arb_sensor_frame, assert_sensor_close, sample_sensor_frame};
    use crate::codec::{Body, HEADER_LEN, decode};
    use proptest::prelude::*;

    #[test]
    fn sensor_frame_round_trips() {
        let f = sample_sensor_frame();
        let d = decode(&encode_sensor_frame(&f, STAMP)).unwrap();
        assert_eq!(d.sent_unix_us, STAMP);
        let Body::SensorFrame(got) = d.body else { panic!("wrong kind") };
        assert_sensor_close(&got, &f);
    }

    #[test]
    fn thinning_keeps_the_whole_scan_evenly() {
        let n = 3 * MAX_LINE_POINTS;
        let f = SensorFrame { line_points: (0..n).map(|i| Point2::new(i as f64, 0.0)).collect(), ..Default::default() };
        let Body::SensorFrame(got) = decode(&encode_sensor_frame(&f, 0)).unwrap().body else { panic!() };
        let xs: Vec<f64> = got.line_points.iter().map(|p| p.x).collect();
        let want: Vec<f64> = (0..MAX_LINE_POINTS).map(|k| (3 * k) as f64).collect();
        assert_eq!(xs, want);
    }

    #[test]
    fn over_limit_point_counts_are_rejected() {
        const LINE_COUNT: usize = HEADER_LEN + SENSOR_FIXED_LEN - 5 * U8;
        let mut b = encode_sensor_frame(&sample_sensor_frame(), 0);
        b[LINE_COUNT] = (MAX_LINE_POINTS + 1) as u8;
        assert!(matches!(decode(&b), Err(DecodeError::TooMany { field: "line_points", .. })));
        b[LINE_COUNT] = u8::MAX;
        assert!(matches!(decode(&b), Err(DecodeError::TooMany { field: "line_points", .. })));
    }

    proptest! {
        #[test]
        fn random_sensor_frames_round_trip(f in arb_sensor_frame()) {
            let Body::SensorFrame(got) = decode(&encode_sensor_frame(&f, STAMP)).unwrap().body else {
                panic!("wrong kind")
            };
            assert_sensor_close(&got, &f);
        }
    }
}
