//! A robot's [`SharedState`] on the team network (kind 1): its own record,
//! the ball, its coordination and the obstacles it knows.

use touchline_agent::frames::{Point2, Pose2, Vec2};
use touchline_agent::worldstate::{
    BallRecord, Behaviour, Coordination, FieldVelocity, ObstacleRecord, PassLine, RobotFlags, RobotRecord, Role,
    SharedState,
};

use super::frame::{DecodeError, Kind};
use super::wire::{
    F32, F64, POINT_F32, Reader, U8, U32, Writer, bit, goal_code, goal_from_code, team_code, team_from_code,
};

/// At most this many obstacles travel in a shared state.
pub const MAX_SHARED_OBSTACLES: usize = 16;

/// id, role, behaviour, team, goal, flags; pose (3), velocity (3), battery, quality.
pub(super) const ROBOT_RECORD_LEN: usize = 7 * U8 + 8 * F32;
/// flags; position, relative, velocity.
pub(super) const BALL_RECORD_LEN: usize = U8 + 3 * POINT_F32;
/// id (u16), flags, position, radius.
const OBSTACLE_LEN: usize = 2 * U8 + U8 + POINT_F32 + F32;
/// pass line, pass target, covered track.
pub(super) const COORDINATION_LEN: usize = 2 * U8 + 2 * U8;
/// robot, ball, agent time, cycle, coordination, obstacle count, obstacles.
pub(super) const MAX_SHARED_STATE_PAYLOAD: usize =
    ROBOT_RECORD_LEN + BALL_RECORD_LEN + F64 + U32 + COORDINATION_LEN + U8 + MAX_SHARED_OBSTACLES * OBSTACLE_LEN;

const ROBOT_FLAG_RUNNING: u8 = 1 << 0;
const ROBOT_FLAG_ROLE_FORCED: u8 = 1 << 1;
const ROBOT_FLAG_COACHED: u8 = 1 << 2;
const ROBOT_FLAG_FALLEN: u8 = 1 << 3;
const ROBOT_FLAG_LOST: u8 = 1 << 4;
const ROBOT_FLAG_HEADING_MISMATCH: u8 = 1 << 5;
const ROBOT_FLAGS_KNOWN: u8 = ROBOT_FLAG_RUNNING
    | ROBOT_FLAG_ROLE_FORCED
    | ROBOT_FLAG_COACHED
    | ROBOT_FLAG_FALLEN
    | ROBOT_FLAG_LOST
    | ROBOT_FLAG_HEADING_MISMATCH;
const BALL_FLAG_VISIBLE: u8 = 1 << 0;
const BALL_FLAG_ENGAGED: u8 = 1 << 1;
const BALL_FLAGS_KNOWN: u8 = BALL_FLAG_VISIBLE | BALL_FLAG_ENGAGED;
/// The robot saw the obstacle itself (not only a team mate).
const OBSTACLE_FLAG_SEEN: u8 = 1 << 0;
const OBSTACLE_FLAGS_KNOWN: u8 = OBSTACLE_FLAG_SEEN;
/// "No robot" and "no track" in the coordination fields.
const NO_ROBOT: u8 = 0;
const NO_TRACK: u16 = u16::MAX;

/// Encodes a shared state; obstacles beyond [`MAX_SHARED_OBSTACLES`] are
/// dropped (the first ones are kept: the agent lists the nearest first).
/// Non-finite values are written as they are and the receiver rejects them.
pub fn encode_shared_state(s: &SharedState, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::SharedState, sent_unix_us);
    let r = &s.robot;
    w.u8(r.id);
    w.u8(r.role.code());
    w.u8(r.behaviour.code());
    w.u8(team_code(r.team));
    w.u8(goal_code(r.goal));
    w.u8(robot_flags_code(r.flags));
    w.f32(r.pose.position.x);
    w.f32(r.pose.position.y);
    w.f32(r.pose.heading);
    w.f32(r.velocity.linear.x);
    w.f32(r.velocity.linear.y);
    w.f32(r.velocity.angular);
    w.f32_raw(r.battery);
    w.f32_raw(r.localization_quality);
    w.u8(r.formation);

    let b = &s.ball;
    w.u8(bit(b.visible, BALL_FLAG_VISIBLE) | bit(b.engaged, BALL_FLAG_ENGAGED));
    w.point(b.position.x, b.position.y);
    w.point(b.relative.x, b.relative.y);
    w.point(b.velocity.x, b.velocity.y);

    w.f64(s.agent_time);
    w.u32(s.cycle);
    let c = &s.coordination;
    w.u8(c.pass_line.code());
    w.u8(c.pass_to.unwrap_or(NO_ROBOT));
    w.u16(c.covering.unwrap_or(NO_TRACK));
    let obstacles = &s.obstacles[..s.obstacles.len().min(MAX_SHARED_OBSTACLES)];
    w.count(obstacles.len());
    for o in obstacles {
        w.u16(o.id);
        w.u8(bit(o.seen, OBSTACLE_FLAG_SEEN));
        w.point(o.position.x, o.position.y);
        w.f32(o.radius);
    }
    w.finish()
}

/// A shared state that cannot fit a league's team-message limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("a shared state needs {needed} bytes without obstacles; the limit is {limit}")]
pub struct TooLarge {
    pub needed: usize,
    pub limit: usize,
}

/// Encodes a shared state within `max_bytes` (the SPL's 128-byte team
/// message, DESIGN.md "Team network"): when the whole state is larger, the
/// obstacles farthest from the robot stay home, since team mates mostly
/// need the ones near the sender.
pub fn encode_shared_state_within(s: &SharedState, sent_unix_us: u64, max_bytes: usize) -> Result<Vec<u8>, TooLarge> {
    let whole = encode_shared_state(s, sent_unix_us);
    if whole.len() <= max_bytes {
        return Ok(whole);
    }
    let mut nearest = s.clone();
    let at = s.robot.pose.position;
    nearest.obstacles.sort_by(|a, b| a.position.distance(at).total_cmp(&b.position.distance(at)));
    while !nearest.obstacles.is_empty() {
        nearest.obstacles.pop();
        let bytes = encode_shared_state(&nearest, sent_unix_us);
        if bytes.len() <= max_bytes {
            return Ok(bytes);
        }
    }
    Err(TooLarge { needed: encode_shared_state(&nearest, sent_unix_us).len(), limit: max_bytes })
}

pub(super) fn read_shared_state(r: &mut Reader<'_>) -> Result<SharedState, DecodeError> {
    let id = r.u8("robot.id")?;
    let role = Role::from_code(r.u8("robot.role")?).ok_or(DecodeError::InvalidField("robot.role"))?;
    let behaviour =
        Behaviour::from_code(r.u8("robot.behaviour")?).ok_or(DecodeError::InvalidField("robot.behaviour"))?;
    let team = team_from_code(r.u8("robot.team")?).ok_or(DecodeError::InvalidField("robot.team"))?;
    let goal = goal_from_code(r.u8("robot.goal")?).ok_or(DecodeError::InvalidField("robot.goal"))?;
    let flags = r.flags("robot.flags", ROBOT_FLAGS_KNOWN)?;
    let x = r.f32("robot.pose")?;
    let y = r.f32("robot.pose")?;
    let heading = r.f32("robot.pose")?;
    let vx = r.f32("robot.velocity")?;
    let vy = r.f32("robot.velocity")?;
    let angular = r.f32("robot.velocity")?;
    let battery = r.f32_raw("robot.battery")?;
    let localization_quality = r.f32_raw("robot.localization_quality")?;
    let formation = r.u8("robot.formation")?;
    let robot = RobotRecord {
        id,
        role,
        behaviour,
        team,
        goal,
        // Not Pose2::new: the sender already wrapped the heading, and
        // re-wrapping could move a value at exactly ±π.
        pose: Pose2 { position: Point2::new(x, y), heading },
        velocity: FieldVelocity { linear: Vec2::new(vx, vy), angular },
        flags: RobotFlags {
            running: flags & ROBOT_FLAG_RUNNING != 0,
            role_forced: flags & ROBOT_FLAG_ROLE_FORCED != 0,
            coached: flags & ROBOT_FLAG_COACHED != 0,
            fallen: flags & ROBOT_FLAG_FALLEN != 0,
            lost: flags & ROBOT_FLAG_LOST != 0,
            heading_mismatch: flags & ROBOT_FLAG_HEADING_MISMATCH != 0,
        },
        battery,
        localization_quality,
        formation,
    };

    let ball_flags = r.flags("ball.flags", BALL_FLAGS_KNOWN)?;
    let (px, py) = r.point("ball.position")?;
    let (rx, ry) = r.point("ball.relative")?;
    let (vx, vy) = r.point("ball.velocity")?;
    let ball = BallRecord {
        position: Point2::new(px, py),
        relative: Point2::new(rx, ry),
        velocity: Vec2::new(vx, vy),
        visible: ball_flags & BALL_FLAG_VISIBLE != 0,
        engaged: ball_flags & BALL_FLAG_ENGAGED != 0,
    };

    let agent_time = r.f64("agent_time")?;
    let cycle = r.u32("cycle")?;
    let pass_line = PassLine::from_code(r.u8("coordination.pass_line")?)
        .ok_or(DecodeError::InvalidField("coordination.pass_line"))?;
    let coordination = Coordination {
        pass_line,
        pass_to: Some(r.u8("coordination.pass_to")?).filter(|&id| id != NO_ROBOT),
        covering: Some(r.u16("coordination.covering")?).filter(|&id| id != NO_TRACK),
    };
    let count = r.count("obstacles", MAX_SHARED_OBSTACLES)?;
    let mut obstacles = Vec::with_capacity(count);
    for _ in 0..count {
        let id = r.u16("obstacles")?;
        let flags = r.flags("obstacles", OBSTACLE_FLAGS_KNOWN)?;
        let (x, y) = r.point("obstacles")?;
        let radius = r.f32("obstacles")?;
        if radius < 0.0 {
            return Err(DecodeError::InvalidField("obstacles"));
        }
        obstacles.push(ObstacleRecord {
            position: Point2::new(x, y),
            id,
            radius,
            seen: flags & OBSTACLE_FLAG_SEEN != 0,
        });
    }
    Ok(SharedState { robot, ball, obstacles, agent_time, cycle, coordination })
}

fn robot_flags_code(f: RobotFlags) -> u8 {
    bit(f.running, ROBOT_FLAG_RUNNING)
        | bit(f.role_forced, ROBOT_FLAG_ROLE_FORCED)
        | bit(f.coached, ROBOT_FLAG_COACHED)
        | bit(f.fallen, ROBOT_FLAG_FALLEN)
        | bit(f.lost, ROBOT_FLAG_LOST)
        | bit(f.heading_mismatch, ROBOT_FLAG_HEADING_MISMATCH)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::tests::{STAMP, arb_shared_state, assert_shared_close, sample_shared_state};
    use crate::codec::{Body, decode};
    use proptest::prelude::*;

    #[test]
    fn shared_state_round_trips() {
        let s = sample_shared_state();
        let bytes = encode_shared_state(&s, STAMP);
        let d = decode(&bytes).unwrap();
        assert_eq!(d.sent_unix_us, STAMP);
        let Body::SharedState(got) = d.body else { panic!("wrong kind {:?}", d.body.kind()) };
        assert_shared_close(&got, &s);
    }

    #[test]
    fn a_shared_state_keeps_within_the_spl_limit_by_leaving_far_obstacles_home() {
        let s = sample_shared_state();
        let whole = encode_shared_state(&s, STAMP);
        assert!(whole.len() > 128, "the sample must be too large for the test to mean anything");
        let bytes = encode_shared_state_within(&s, STAMP, 128).unwrap();
        assert!(bytes.len() <= 128, "{} bytes", bytes.len());
        let Body::SharedState(got) = decode(&bytes).unwrap().body else { panic!("wrong kind") };
        assert!(!got.obstacles.is_empty() && got.obstacles.len() < s.obstacles.len());
        // The nearest to the robot at (1.25, -2.5) are the ones kept.
        let far = |o: &ObstacleRecord| o.position.distance(s.robot.pose.position);
        let kept_worst = got.obstacles.iter().map(far).fold(0.0, f64::max);
        let dropped_best = s
            .obstacles
            .iter()
            .filter(|o| !got.obstacles.iter().any(|g| g.id == o.id))
            .map(far)
            .fold(f64::INFINITY, f64::min);
        assert!(kept_worst <= dropped_best + 1e-6);
        // One that fits goes whole; a limit below the fixed part is refused.
        assert_eq!(encode_shared_state_within(&s, STAMP, whole.len()).unwrap(), whole);
        assert!(matches!(encode_shared_state_within(&s, STAMP, 40), Err(TooLarge { limit: 40, .. })));
    }

    proptest! {
        #[test]
        fn random_shared_states_round_trip(s in arb_shared_state()) {
            let Body::SharedState(got) = decode(&encode_shared_state(&s, STAMP)).unwrap().body else {
                panic!("wrong kind")
            };
            assert_shared_close(&got, &s);
        }
    }
}
