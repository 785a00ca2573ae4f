//! The coach (thesis §3.2.1.2, §4.5.4): from the robots' shared worldstates
//! it picks the opponents that could receive a pass at their set piece and
//! gives each of our field players one to cover. An assignment names the
//! opponent by the covering robot's own track id when that robot tracks it,
//! so the robot can follow it wherever it runs (Fig. 4.44).
//!
//! It has no sensors and no clock of its own: the station runs it on what
//! the robots send.

use crate::frames::{Field, Point2};
use crate::worldstate::{FIRST_NON_TEAMMATE_ID, RobotId, SharedState};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CoachParams {
    /// Sightings of opponents closer than this are one robot, m.
    pub merge_distance: f64,
    /// The opponent this close to the ball is the replacer: nobody covers it, m.
    pub replacer_distance: f64,
    /// A covering robot stands this far from its opponent towards the ball, m.
    pub cover_distance: f64,
    /// The goalkeeper stays home.
    pub goalie_id: RobotId,
}

/// One robot's cover duty.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoverAssignment {
    pub robot: RobotId,
    /// The opponent's track id on `robot`, or [`UNTRACKED`] when only team mates see it.
    pub track: u16,
    /// Where the opponent is, field frame of the team.
    pub opponent: Point2<Field>,
    /// Where the coach wants the robot: between the opponent and the ball.
    pub cover_at: Point2<Field>,
}

/// The track id of an assignment whose robot does not track the opponent itself.
pub const UNTRACKED: u16 = u16::MAX;

/// One opponent as the team sees it, with each robot's track id for it.
#[derive(Clone, Debug, PartialEq)]
struct Opponent {
    position: Point2<Field>,
    tracks: Vec<(RobotId, u16)>,
}

/// The point between `opponent` and the ball where a coverer stands.
pub fn cover_point(params: &CoachParams, opponent: Point2<Field>, ball: Point2<Field>) -> Point2<Field> {
    let to_ball = ball - opponent;
    let d = to_ball.norm();
    if d < 1e-9 { opponent } else { opponent + to_ball * (params.cover_distance.min(d / 2.0) / d) }
}

/// Cover assignments for the robots whose shared states are `team` (running
/// robots only), with the ball at `ball`.
pub fn assign_covers(params: &CoachParams, ball: Point2<Field>, team: &[SharedState]) -> Vec<CoverAssignment> {
    let mut opponents: Vec<Opponent> = Vec::new();
    for s in team {
        for o in s.obstacles.iter().filter(|o| o.seen && o.id >= FIRST_NON_TEAMMATE_ID) {
            match opponents.iter_mut().find(|k| k.position.distance(o.position) < params.merge_distance) {
                Some(k) => {
                    let n = k.tracks.len() as f64;
                    k.position = Point2::new(
                        (k.position.x * n + o.position.x) / (n + 1.0),
                        (k.position.y * n + o.position.y) / (n + 1.0),
                    );
                    k.tracks.push((s.robot.id, o.id));
                }
                None => opponents.push(Opponent { position: o.position, tracks: vec![(s.robot.id, o.id)] }),
            }
        }
    }
    opponents.retain(|o| o.position.distance(ball) > params.replacer_distance);
    let robots: Vec<&SharedState> =
        team.iter().filter(|s| s.robot.flags.running && s.robot.id != params.goalie_id).collect();
    let pairs = best_matching(&robots, &opponents, params, ball);
    pairs
        .into_iter()
        .map(|(r, o)| {
            let robot = robots[r].robot.id;
            let opponent = &opponents[o];
            let track = opponent.tracks.iter().find(|(by, _)| *by == robot).map_or(UNTRACKED, |(_, id)| *id);
            CoverAssignment {
                robot,
                track,
                opponent: opponent.position,
                cover_at: cover_point(params, opponent.position, ball),
            }
        })
        .collect()
}

/// The assignment of robots to opponents with the least total walk, over
/// every way to pick min(robots, opponents) pairs (a team is at most five).
fn best_matching(
    robots: &[&SharedState],
    opponents: &[Opponent],
    params: &CoachParams,
    ball: Point2<Field>,
) -> Vec<(usize, usize)> {
    fn search(
        cost: &[Vec<f64>],
        r: usize,
        used: &mut Vec<bool>,
        current: &mut Vec<(usize, usize)>,
        total: f64,
        best: &mut (f64, usize, Vec<(usize, usize)>),
    ) {
        if r == cost.len() {
            // More pairs first, then less walking.
            if current.len() > best.1 || (current.len() == best.1 && total < best.0) {
                *best = (total, current.len(), current.clone());
            }
            return;
        }
        search(cost, r + 1, used, current, total, best);
        for o in 0..used.len() {
            if !used[o] {
                used[o] = true;
                current.push((r, o));
                search(cost, r + 1, used, current, total + cost[r][o], best);
                current.pop();
                used[o] = false;
            }
        }
    }
    let cost: Vec<Vec<f64>> = robots
        .iter()
        .map(|s| {
            opponents.iter().map(|o| s.robot.pose.position.distance(cover_point(params, o.position, ball))).collect()
        })
        .collect();
    let mut best = (f64::INFINITY, 0, Vec::new());
    search(&cost, 0, &mut vec![false; opponents.len()], &mut Vec::new(), 0.0, &mut best);
    best.2
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::Pose2;
    use crate::worldstate::ObstacleRecord;

    fn params() -> CoachParams {
        CoachParams { merge_distance: 0.6, replacer_distance: 1.0, cover_distance: 0.8, goalie_id: 1 }
    }

    fn robot(id: RobotId, x: f64, y: f64, seen: &[(f64, f64, u16)]) -> SharedState {
        let mut s = SharedState::default();
        s.robot.id = id;
        s.robot.flags.running = true;
        s.robot.pose = Pose2::new(x, y, 0.0);
        s.obstacles = seen
            .iter()
            .map(|&(x, y, id)| ObstacleRecord { position: Point2::new(x, y), id, radius: 0.25, seen: true })
            .collect();
        s
    }

    #[test]
    fn each_field_player_covers_its_nearest_receiver_by_its_own_track() {
        let ball = Point2::new(3.0, 0.0);
        // Opponent replacer at the ball; receivers at (0, 3) and (0, −3).
        let team = [
            robot(1, -8.0, 0.0, &[(0.0, 3.0, 140)]),
            robot(2, -1.0, 3.5, &[(3.3, 0.0, 101), (0.1, 3.0, 105), (0.0, -3.1, 106)]),
            robot(3, -1.0, -3.5, &[(0.0, -3.0, 117)]),
        ];
        let covers = assign_covers(&params(), ball, &team);
        assert_eq!(covers.len(), 2, "{covers:?}");
        let of = |id| covers.iter().find(|c| c.robot == id).unwrap();
        assert_eq!(of(2).track, 105);
        assert_eq!(of(3).track, 117);
        assert!(of(3).opponent.y < 0.0);
        // The cover point lies between the opponent and the ball.
        let c = of(2);
        assert!((c.opponent.distance(c.cover_at) - 0.8).abs() < 1e-9);
        assert!(c.cover_at.distance(ball) < c.opponent.distance(ball));
        // The goalkeeper covers nobody.
        assert!(covers.iter().all(|c| c.robot != 1));
    }

    #[test]
    fn an_opponent_seen_only_by_others_is_untracked_for_its_coverer() {
        let ball = Point2::new(3.0, 0.0);
        let team = [robot(2, 0.0, 2.0, &[]), robot(3, -5.0, 0.0, &[(0.0, 3.0, 130)])];
        let covers = assign_covers(&params(), ball, &team);
        let c2 = covers.iter().find(|c| c.robot == 2).unwrap();
        assert_eq!(c2.track, UNTRACKED);
        assert_eq!(covers.len(), 1);
    }
}
