//! The log form of a robot's shared state (channel `/robot/<N>/shared`).

use super::{MM, MRAD, OutOfRange, behaviour, fixed, goal, goal_code, micros, narrow, pass_line, permille, role};
use super::{team, team_code, unfixed, unmicros, unpermille};
use touchline_agent::frames::{Point2, Pose2, Robot, Vec2};
use touchline_agent::worldstate::{
    BallRecord, Coordination, FieldVelocity, ObstacleRecord, RobotFlags, RobotRecord, SharedState,
};

#[derive(Clone, PartialEq, prost::Message)]
pub struct SharedStatePb {
    #[prost(message, optional, tag = "1")]
    pub robot: Option<RobotRecordPb>,
    #[prost(message, optional, tag = "2")]
    pub ball: Option<BallRecordPb>,
    #[prost(message, repeated, tag = "3")]
    pub obstacles: Vec<ObstacleRecordPb>,
    #[prost(sint64, tag = "4")]
    pub agent_time_us: i64,
    #[prost(uint32, tag = "5")]
    pub cycle: u32,
    #[prost(message, optional, tag = "6")]
    pub coordination: Option<CoordinationPb>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct RobotRecordPb {
    #[prost(uint32, tag = "1")]
    pub id: u32,
    /// `Role`, by its code.
    #[prost(int32, tag = "2")]
    pub role: i32,
    #[prost(int32, tag = "3")]
    pub behaviour: i32,
    #[prost(int32, tag = "4")]
    pub team: i32,
    #[prost(int32, tag = "5")]
    pub goal: i32,
    #[prost(sint32, tag = "6")]
    pub x_mm: i32,
    #[prost(sint32, tag = "7")]
    pub y_mm: i32,
    #[prost(sint32, tag = "8")]
    pub heading_mrad: i32,
    #[prost(sint32, tag = "9")]
    pub vx_mm_s: i32,
    #[prost(sint32, tag = "10")]
    pub vy_mm_s: i32,
    #[prost(sint32, tag = "11")]
    pub angular_mrad_s: i32,
    #[prost(message, optional, tag = "12")]
    pub flags: Option<RobotFlagsPb>,
    #[prost(uint32, tag = "13")]
    pub battery_permille: u32,
    #[prost(uint32, tag = "14")]
    pub localization_quality_permille: u32,
    #[prost(uint32, tag = "15")]
    pub formation: u32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct RobotFlagsPb {
    #[prost(bool, tag = "1")]
    pub running: bool,
    #[prost(bool, tag = "2")]
    pub role_forced: bool,
    #[prost(bool, tag = "3")]
    pub coached: bool,
    #[prost(bool, tag = "4")]
    pub fallen: bool,
    #[prost(bool, tag = "5")]
    pub lost: bool,
    #[prost(bool, tag = "6")]
    pub heading_mismatch: bool,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct BallRecordPb {
    #[prost(sint32, tag = "1")]
    pub x_mm: i32,
    #[prost(sint32, tag = "2")]
    pub y_mm: i32,
    #[prost(sint32, tag = "3")]
    pub relative_x_mm: i32,
    #[prost(sint32, tag = "4")]
    pub relative_y_mm: i32,
    #[prost(sint32, tag = "5")]
    pub vx_mm_s: i32,
    #[prost(sint32, tag = "6")]
    pub vy_mm_s: i32,
    #[prost(bool, tag = "7")]
    pub visible: bool,
    #[prost(bool, tag = "8")]
    pub engaged: bool,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct ObstacleRecordPb {
    #[prost(sint32, tag = "1")]
    pub x_mm: i32,
    #[prost(sint32, tag = "2")]
    pub y_mm: i32,
    #[prost(uint32, tag = "3")]
    pub id: u32,
    #[prost(uint32, tag = "4")]
    pub radius_mm: u32,
    #[prost(bool, tag = "5")]
    pub seen: bool,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct CoordinationPb {
    #[prost(int32, tag = "1")]
    pub pass_line: i32,
    #[prost(uint32, optional, tag = "2")]
    pub pass_to: Option<u32>,
    #[prost(uint32, optional, tag = "3")]
    pub covering: Option<u32>,
}

impl From<&SharedState> for SharedStatePb {
    fn from(s: &SharedState) -> Self {
        let SharedState { robot, ball, obstacles, agent_time, cycle, coordination } = s;
        let RobotRecord {
            id,
            role,
            behaviour,
            team,
            goal,
            pose: Pose2 { position, heading },
            velocity: FieldVelocity { linear, angular },
            flags: RobotFlags { running, role_forced, coached, fallen, lost, heading_mismatch },
            battery,
            localization_quality,
            formation,
        } = robot;
        let BallRecord { position: ball_at, relative, velocity, visible, engaged } = ball;
        let Coordination { pass_line, pass_to, covering } = coordination;
        SharedStatePb {
            robot: Some(RobotRecordPb {
                id: u32::from(*id),
                role: i32::from(role.code()),
                behaviour: i32::from(behaviour.code()),
                team: team_code(*team),
                goal: goal_code(*goal),
                x_mm: fixed(position.x, MM),
                y_mm: fixed(position.y, MM),
                heading_mrad: fixed(*heading, MRAD),
                vx_mm_s: fixed(linear.x, MM),
                vy_mm_s: fixed(linear.y, MM),
                angular_mrad_s: fixed(*angular, MRAD),
                flags: Some(RobotFlagsPb {
                    running: *running,
                    role_forced: *role_forced,
                    coached: *coached,
                    fallen: *fallen,
                    lost: *lost,
                    heading_mismatch: *heading_mismatch,
                }),
                battery_permille: permille(*battery),
                localization_quality_permille: permille(*localization_quality),
                formation: u32::from(*formation),
            }),
            ball: Some(BallRecordPb {
                x_mm: fixed(ball_at.x, MM),
                y_mm: fixed(ball_at.y, MM),
                relative_x_mm: fixed(relative.x, MM),
                relative_y_mm: fixed(relative.y, MM),
                vx_mm_s: fixed(velocity.x, MM),
                vy_mm_s: fixed(velocity.y, MM),
                visible: *visible,
                engaged: *engaged,
            }),
            obstacles: obstacles
                .iter()
                .map(|&ObstacleRecord { position, id, radius, seen }| ObstacleRecordPb {
                    x_mm: fixed(position.x, MM),
                    y_mm: fixed(position.y, MM),
                    id: u32::from(id),
                    radius_mm: fixed(radius, MM).max(0) as u32,
                    seen,
                })
                .collect(),
            agent_time_us: micros(*agent_time),
            cycle: *cycle,
            coordination: Some(CoordinationPb {
                pass_line: i32::from(pass_line.code()),
                pass_to: pass_to.map(u32::from),
                covering: covering.map(u32::from),
            }),
        }
    }
}

impl TryFrom<SharedStatePb> for SharedState {
    type Error = OutOfRange;
    fn try_from(pb: SharedStatePb) -> Result<Self, OutOfRange> {
        let r = pb.robot.unwrap_or_default();
        let flags = r.flags.unwrap_or_default();
        let b = pb.ball.unwrap_or_default();
        let c = pb.coordination.unwrap_or_default();
        let robot = RobotRecord {
            id: narrow("robot.id", r.id)?,
            role: role(r.role)?,
            behaviour: behaviour(r.behaviour)?,
            team: team(r.team)?,
            goal: goal(r.goal)?,
            pose: Pose2 {
                position: Point2::new(unfixed(r.x_mm, MM), unfixed(r.y_mm, MM)),
                heading: unfixed(r.heading_mrad, MRAD),
            },
            velocity: FieldVelocity {
                linear: Vec2::new(unfixed(r.vx_mm_s, MM), unfixed(r.vy_mm_s, MM)),
                angular: unfixed(r.angular_mrad_s, MRAD),
            },
            flags: RobotFlags {
                running: flags.running,
                role_forced: flags.role_forced,
                coached: flags.coached,
                fallen: flags.fallen,
                lost: flags.lost,
                heading_mismatch: flags.heading_mismatch,
            },
            battery: unpermille(r.battery_permille),
            localization_quality: unpermille(r.localization_quality_permille),
            formation: narrow("robot.formation", r.formation)?,
        };
        let ball = BallRecord {
            position: Point2::new(unfixed(b.x_mm, MM), unfixed(b.y_mm, MM)),
            relative: Point2::<Robot>::new(unfixed(b.relative_x_mm, MM), unfixed(b.relative_y_mm, MM)),
            velocity: Vec2::new(unfixed(b.vx_mm_s, MM), unfixed(b.vy_mm_s, MM)),
            visible: b.visible,
            engaged: b.engaged,
        };
        let obstacles = pb
            .obstacles
            .into_iter()
            .map(|o| {
                Ok(ObstacleRecord {
                    position: Point2::new(unfixed(o.x_mm, MM), unfixed(o.y_mm, MM)),
                    id: narrow("obstacles.id", o.id)?,
                    radius: f64::from(o.radius_mm) / MM,
                    seen: o.seen,
                })
            })
            .collect::<Result<_, OutOfRange>>()?;
        let coordination = Coordination {
            pass_line: pass_line(c.pass_line)?,
            pass_to: c.pass_to.map(|v| narrow("coordination.pass_to", v)).transpose()?,
            covering: c.covering.map(|v| narrow("coordination.covering", v)).transpose()?,
        };
        Ok(SharedState {
            robot,
            ball,
            obstacles,
            agent_time: unmicros(pb.agent_time_us),
            cycle: pb.cycle,
            coordination,
        })
    }
}
