//! Team mates' obstacles (thesis §4.5, issue: "obstacles shared by team mates
//! join the robot's list, marked as not seen by it").
//!
//! A team mate shares the obstacles it saw itself. Each joins this robot's
//! list as not seen, unless it coincides with one already there (this
//! robot's own, or one another team mate shared), or it is this robot itself
//! or a team mate: an unidentified obstacle at a team mate's position is that
//! team mate, which the robot knows from sharing. A shared obstacle keeps the
//! identifier its sender gave it.

use crate::frames::{Field, Point2};
use crate::worldstate::{FIRST_NON_TEAMMATE_ID, ObstacleRecord, RobotId};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SharedObstacleParams {
    /// Obstacles whose centres are this close are one, m.
    pub merge_distance: f64,
}

pub struct SharedObstacleInput<'a> {
    pub me: RobotId,
    pub my_position: Point2<Field>,
    /// Team mates' shared positions.
    pub mates: &'a [(RobotId, Point2<Field>)],
    /// Each team mate's shared obstacle list.
    pub shared: &'a [&'a [ObstacleRecord]],
}

/// Appends the team mates' obstacles to `own`, marked as not seen.
pub fn join_shared_obstacles(
    own: &mut Vec<ObstacleRecord>,
    input: SharedObstacleInput<'_>,
    params: &SharedObstacleParams,
) {
    let near = |a: Point2<Field>, b: Point2<Field>| a.distance(b) < params.merge_distance;
    for list in input.shared {
        for o in list.iter().filter(|o| o.seen) {
            let is_mate = o.id < FIRST_NON_TEAMMATE_ID;
            if is_mate && (o.id == u16::from(input.me) || own.iter().any(|k| k.id == o.id)) {
                continue;
            }
            let at_a_robot = near(o.position, input.my_position)
                || (!is_mate && input.mates.iter().any(|(_, p)| near(o.position, *p)));
            if at_a_robot || own.iter().any(|k| near(k.position, o.position)) {
                continue;
            }
            own.push(ObstacleRecord { seen: false, ..*o });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> SharedObstacleParams {
        SharedObstacleParams { merge_distance: 0.5 }
    }

    fn obstacle(x: f64, y: f64, id: u16, seen: bool) -> ObstacleRecord {
        ObstacleRecord { position: Point2::new(x, y), id, radius: 0.25, seen }
    }

    #[test]
    fn shared_obstacles_join_as_not_seen_and_merge_with_own() {
        let mut own = vec![obstacle(1.0, 1.0, 100, true)];
        let from_two = [
            obstacle(1.2, 1.1, 104, true),  // the same as own 100
            obstacle(-4.0, 2.0, 107, true), // new
            obstacle(3.0, 3.0, 110, false), // two heard it from another: not echoed
        ];
        let from_three = [
            obstacle(-4.1, 2.1, 101, true), // the same as two's 107
            obstacle(0.0, 0.05, 102, true), // me, unidentified
            obstacle(0.0, 0.0, 1, true),    // me, identified
            obstacle(5.0, -5.0, 2, true),   // team mate 2 at its position
            obstacle(2.0, -2.0, 103, true), // unidentified at team mate 4's position
        ];
        let mates = [(2u8, Point2::new(5.0, -5.0)), (4u8, Point2::new(2.0, -2.0))];
        let shared: [&[ObstacleRecord]; 2] = [&from_two, &from_three];
        join_shared_obstacles(
            &mut own,
            SharedObstacleInput { me: 1, my_position: Point2::new(0.0, 0.0), mates: &mates, shared: &shared },
            &params(),
        );
        let ids: Vec<(u16, bool)> = own.iter().map(|o| (o.id, o.seen)).collect();
        assert_eq!(ids, vec![(100, true), (107, false), (2, false)]);
    }
}
