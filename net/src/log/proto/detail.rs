//! The log form of a robot's world-model detail (channel `/robot/<N>/detail`).

use super::{CM, MM, OutOfRange, fixed, flat, micros, narrow, unfixed, unflat, unmicros};
use touchline_agent::detail::{ObstacleOutline, WorldModelDetail};
use touchline_agent::frames::{Field, Point2, Point3, Robot};

#[derive(Clone, PartialEq, prost::Message)]
pub struct WorldModelDetailPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    #[prost(sint64, tag = "2")]
    pub agent_time_us: i64,
    #[prost(sint32, repeated, tag = "3")]
    pub line_points_cm: Vec<i32>,
    #[prost(sint32, repeated, tag = "4")]
    pub ball_measurements_cm: Vec<i32>,
    #[prost(message, repeated, tag = "5")]
    pub obstacles: Vec<ObstacleOutlinePb>,
    #[prost(sint32, repeated, tag = "6")]
    pub trajectory_mm: Vec<i32>,
    #[prost(message, optional, tag = "7")]
    pub crossing: Option<PointMmPb>,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct ObstacleOutlinePb {
    #[prost(sint32, tag = "1")]
    pub left_x_cm: i32,
    #[prost(sint32, tag = "2")]
    pub left_y_cm: i32,
    #[prost(sint32, tag = "3")]
    pub right_x_cm: i32,
    #[prost(sint32, tag = "4")]
    pub right_y_cm: i32,
    #[prost(uint32, tag = "5")]
    pub id: u32,
}

#[derive(Clone, PartialEq, prost::Message)]
pub struct PointMmPb {
    #[prost(sint32, tag = "1")]
    pub x_mm: i32,
    #[prost(sint32, tag = "2")]
    pub y_mm: i32,
}

impl From<&WorldModelDetail> for WorldModelDetailPb {
    fn from(d: &WorldModelDetail) -> Self {
        let WorldModelDetail { robot, agent_time, line_points, ball_measurements, obstacles, trajectory, crossing } = d;
        WorldModelDetailPb {
            robot: u32::from(*robot),
            agent_time_us: micros(*agent_time),
            line_points_cm: flat(line_points, CM),
            ball_measurements_cm: flat(ball_measurements, CM),
            obstacles: obstacles
                .iter()
                .map(|&ObstacleOutline { left, right, id }| ObstacleOutlinePb {
                    left_x_cm: fixed(left.x, CM),
                    left_y_cm: fixed(left.y, CM),
                    right_x_cm: fixed(right.x, CM),
                    right_y_cm: fixed(right.y, CM),
                    id: u32::from(id),
                })
                .collect(),
            trajectory_mm: trajectory.iter().flat_map(|p| [fixed(p.x, MM), fixed(p.y, MM), fixed(p.z, MM)]).collect(),
            crossing: crossing.map(|p| PointMmPb { x_mm: fixed(p.x, MM), y_mm: fixed(p.y, MM) }),
        }
    }
}

impl TryFrom<WorldModelDetailPb> for WorldModelDetail {
    type Error = OutOfRange;
    fn try_from(pb: WorldModelDetailPb) -> Result<Self, OutOfRange> {
        if !pb.trajectory_mm.len().is_multiple_of(3) {
            return Err(OutOfRange { field: "trajectory_mm (length)", value: pb.trajectory_mm.len() as i64 });
        }
        Ok(WorldModelDetail {
            robot: narrow("robot", pb.robot)?,
            agent_time: unmicros(pb.agent_time_us),
            line_points: unflat::<Robot>("line_points_cm (length)", &pb.line_points_cm, CM)?,
            ball_measurements: unflat::<Robot>("ball_measurements_cm (length)", &pb.ball_measurements_cm, CM)?,
            obstacles: pb
                .obstacles
                .into_iter()
                .map(|o| {
                    Ok(ObstacleOutline {
                        left: Point2::new(unfixed(o.left_x_cm, CM), unfixed(o.left_y_cm, CM)),
                        right: Point2::new(unfixed(o.right_x_cm, CM), unfixed(o.right_y_cm, CM)),
                        id: narrow("obstacles.id", o.id)?,
                    })
                })
                .collect::<Result<_, OutOfRange>>()?,
            trajectory: pb
                .trajectory_mm
                .chunks_exact(3)
                .map(|c| Point3::<Field>::new(unfixed(c[0], MM), unfixed(c[1], MM), unfixed(c[2], MM)))
                .collect(),
            crossing: pb.crossing.map(|p| Point2::new(unfixed(p.x_mm, MM), unfixed(p.y_mm, MM))),
        })
    }
}
