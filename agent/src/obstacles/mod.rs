//! Stage 6, obstacles (thesis §4.5), in the thesis' order:
//!
//! 1. build obstacles from the border points with the field context
//!    ([`crate::obstacles::obstacle_builder`], Algorithm 3);
//! 2. drop the small ones and split the merged blobs ([`crate::obstacles::obstacle_selection`]);
//! 3. identify team mates ([`crate::obstacles::teammate_identification`]);
//! 4. track the others, the opponents ([`crate::obstacles::obstacle_tracker`], Algorithm 4);
//! 5. add what team mates shared ([`crate::obstacles::shared_obstacles`]).
//!
//! Each step is its own file in this folder; the stage that runs them is below.

pub mod obstacle_builder;
pub mod obstacle_selection;
pub mod obstacle_tracker;
pub mod shared_obstacles;
pub mod teammate_identification;

use crate::frames::{Field, Point2, Pose2, Robot};
use crate::league::LeagueProfile;
use crate::obstacles::obstacle_builder::{ObstacleBuilderInput, build_obstacles};
use crate::obstacles::obstacle_selection::select_obstacles;
use crate::obstacles::obstacle_tracker::{ObstacleId, ObstacleTracker, TrackObservation};
use crate::obstacles::shared_obstacles::{SharedObstacleInput, join_shared_obstacles};
use crate::obstacles::teammate_identification::{ObstacleCircle, identify_teammates};
use crate::params::ObstacleParams;
use crate::worldstate::{FIRST_NON_TEAMMATE_ID, ObstacleRecord, RobotId, TeamMate};

pub struct ObstacleStageInput<'a> {
    pub time: f64,
    pub pose: Pose2,
    /// Border points in scanline order.
    pub points: &'a [Point2<Robot>],
    pub me: RobotId,
    /// Team mates heard recently.
    pub mates: &'a [&'a TeamMate],
    pub profile: &'a LeagueProfile,
}

/// One obstacle this robot saw this cycle, for the GUI: its limits and how it
/// was labelled.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SeenObstacle {
    pub right: Point2<Field>,
    pub left: Point2<Field>,
    /// The measured centre (the tracked position may differ).
    pub centre: Point2<Field>,
    pub width: f64,
    /// The team mate's number, or the track id.
    pub id: ObstacleId,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObstacleStageOutput {
    /// Team mates seen, tracked opponents, then team mates' obstacles.
    pub obstacles: Vec<ObstacleRecord>,
    pub seen: Vec<SeenObstacle>,
}

pub struct ObstacleStage {
    params: ObstacleParams,
    tracker: ObstacleTracker,
}

impl ObstacleStage {
    pub fn new(params: ObstacleParams) -> Self {
        let tracker = ObstacleTracker::new(params.tracking.clone(), params.noise_poly, FIRST_NON_TEAMMATE_ID);
        ObstacleStage { params, tracker }
    }

    pub fn cycle(&mut self, input: ObstacleStageInput<'_>) -> ObstacleStageOutput {
        let p = &self.params;
        let pose = input.pose;
        let visual =
            build_obstacles(ObstacleBuilderInput { pose, points: input.points, profile: input.profile }, &p.builder);
        let candidates = select_obstacles(&visual, input.profile.robot.radius, &p.selection);

        // Team mates where they are now: the shared position moved on by the shared velocity.
        let mates: Vec<(RobotId, Point2<Field>)> = input
            .mates
            .iter()
            .map(|m| {
                let r = &m.shared.robot;
                let age = (input.time - m.received_at).max(0.0);
                (r.id, r.pose.position + r.velocity.linear * age)
            })
            .collect();
        let circles: Vec<ObstacleCircle> = candidates
            .iter()
            // The visible area between the limits.
            .map(|c| ObstacleCircle { centre: pose.to_field(c.centre), radius: c.right.distance(c.left) / 2.0 })
            .collect();
        let identities = identify_teammates(&circles, pose.position, &mates, &p.noise_poly, &p.identification);

        let mut opponents = Vec::new();
        let mut opponent_of = Vec::with_capacity(candidates.len());
        for (c, (circle, identity)) in candidates.iter().zip(circles.iter().zip(&identities)) {
            opponent_of.push(identity.is_none().then_some(opponents.len()));
            if identity.is_none() {
                opponents.push(TrackObservation {
                    position: circle.centre,
                    distance: c.centre.coords().norm(),
                    radius: c.width / 2.0,
                });
            }
        }
        let track_ids = self.tracker.cycle(input.time, &opponents);

        let mut obstacles = Vec::with_capacity(candidates.len() + self.tracker.tracks().len());
        let mut seen = Vec::with_capacity(candidates.len());
        for (k, c) in candidates.iter().enumerate() {
            let id = match (identities[k], opponent_of[k]) {
                (Some(mate), _) => {
                    obstacles.push(ObstacleRecord {
                        position: circles[k].centre,
                        id: ObstacleId::from(mate),
                        radius: c.width / 2.0,
                        seen: true,
                    });
                    ObstacleId::from(mate)
                }
                (None, Some(o)) => match track_ids[o] {
                    Some(id) => id,
                    None => continue,
                },
                (None, None) => continue,
            };
            seen.push(SeenObstacle {
                right: pose.to_field(c.right),
                left: pose.to_field(c.left),
                centre: circles[k].centre,
                width: c.width,
                id,
            });
        }
        // Every confirmed track, including those living on prediction for a moment.
        obstacles.extend(self.tracker.tracks().iter().filter_map(|t| {
            t.id.map(|id| ObstacleRecord { position: t.position(), id, radius: t.radius, seen: true })
        }));

        let shared: Vec<&[ObstacleRecord]> = input.mates.iter().map(|m| m.shared.obstacles.as_slice()).collect();
        join_shared_obstacles(
            &mut obstacles,
            SharedObstacleInput { me: input.me, my_position: pose.position, mates: &mates, shared: &shared },
            &p.shared,
        );
        ObstacleStageOutput { obstacles, seen }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::league::tests::msl;
    use crate::obstacles::obstacle_builder::tests::scan;
    use crate::params::tests::agent_params;
    use crate::worldstate::{RobotRecord, SharedState};

    fn mate(id: RobotId, at: Point2<Field>, obstacles: Vec<ObstacleRecord>) -> TeamMate {
        TeamMate {
            shared: SharedState {
                robot: RobotRecord { id, pose: Pose2 { position: at, heading: 0.0 }, ..Default::default() },
                obstacles,
                ..Default::default()
            },
            received_at: 0.0,
        }
    }

    #[test]
    fn team_mates_are_numbered_opponents_tracked_and_shared_ones_not_seen() {
        let profile = msl();
        let params = agent_params().obstacles;
        let confirm_updates = params.tracking.confirm_updates;
        let mut stage = ObstacleStage::new(params);
        let pose = Pose2::new(-2.0, 0.0, 0.0);
        let r = profile.robot.radius;
        let mate_at = Point2::<Field>::new(0.0, 1.0);
        let opponent_at = Point2::<Field>::new(-2.0, -2.5);
        let far_opponent = Point2::<Field>::new(4.0, 4.0);
        let three = mate(3, mate_at, vec![ObstacleRecord { position: far_opponent, id: 120, radius: r, seen: true }]);
        let mates = [&three];
        let mut first_id = None;
        for k in 0..10u32 {
            let points = scan(&[pose.to_robot(mate_at), pose.to_robot(opponent_at)], r);
            let out = stage.cycle(ObstacleStageInput {
                time: k as f64 * 0.04,
                pose,
                points: &points,
                me: 2,
                mates: &mates,
                profile: &profile,
            });
            let find = |at: Point2<Field>| out.obstacles.iter().find(|o| o.position.distance(at) < 0.15).copied();
            let m = find(mate_at).expect("team mate obstacle");
            assert_eq!((m.id, m.seen), (3, true));
            let shared = find(far_opponent).expect("shared obstacle");
            assert!(!shared.seen);
            // The opponent's track is tentative, out of the world model, until enough sightings confirm it.
            if k + 1 < confirm_updates {
                assert!(find(opponent_at).is_none());
                assert_eq!((out.obstacles.len(), out.seen.len()), (2, 1));
                continue;
            }
            let o = find(opponent_at).expect("opponent obstacle");
            assert!(o.seen && o.id >= FIRST_NON_TEAMMATE_ID);
            assert!(first_id.is_none_or(|id| id == o.id), "the opponent keeps its id");
            first_id = Some(o.id);
            assert_eq!(out.obstacles.len(), 3);
            assert_eq!(out.seen.len(), 2);
            assert!(out.seen.iter().all(|s| s.left.distance(s.right) > 0.1));
        }
    }
}
