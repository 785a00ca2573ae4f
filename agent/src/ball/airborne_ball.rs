//! Stage 5b, the airborne ball (thesis §4.3.3.4–5): a stage after the ground
//! ball filter that integrates the goalkeeper's frontal camera and depth
//! sensor.
//!
//! Sources by priority: the omni camera, then the team mates' ball, then
//! the frontal sensors (the depth sensor before the camera, as the thesis
//! trusts it more, Fig. 4.29). A frontal candidate must lie inside the
//! field and off the ground. On first acceptance it must also lie within a
//! few degrees of the bearing of the last omni-camera ball, since the omni
//! camera's distance to a rising ball is wrong (it projects beyond) but its
//! direction is not; a camera candidate is first accepted only once the
//! omni camera is losing the ball (the depth sensor, which sees only
//! flying objects, needs no such check, as the thesis simplifies it for
//! the Kinect). From then on the same ball is followed by distance. A candidate
//! seen for longer than a flight lasts (2 s) is discarded: a false
//! positive, or the referee holding the ball. Accepted detections feed the
//! ballistic trajectory ([`crate::ball::ball_trajectory`]), from which follow the
//! touchdown point and the crossing of the own goal line.

use crate::ball::ball_trajectory::{BallTrajectory, Ballistic, Crossing, TrajectoryParams};
use crate::ball::frontal_ball_distance::{FrontalCameraParams, ball_from_blob};
use crate::frames::{Field, Point2, Point3, Pose2, Robot, wrap_angle};
use crate::league::LeagueProfile;
use crate::messages::FrontalBlob;
use crate::worldstate::BallRecord;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AirborneParams {
    /// Off: the stage does nothing (for comparison in the lob scenario).
    pub enabled: bool,
    /// Frontal candidates farther outside the field than this are dropped, m.
    pub field_margin: f64,
    /// Omni-camera candidates farther outside than this are not the ball, m.
    pub omni_field_margin: f64,
    /// A frontal candidate whose bottom is lower than this is on the ground,
    /// where the omni camera sees it better, m.
    pub min_height: f64,
    /// First acceptance: at most this far in bearing from the last omni ball, rad.
    pub max_bearing_difference: f64,
    /// The last omni ball's bearing is trusted for this long, s.
    pub omni_bearing_max_age: f64,
    /// A followed ball's next detection lies this close to where it was expected, m.
    pub track_distance: f64,
    /// Unseen this long, the followed ball is let go, s.
    pub lost_after: f64,
    /// A ball seen continuously for longer than this is discarded, s.
    pub max_visible_time: f64,
    /// The trajectory is reported once this many detections of the followed
    /// ball agree: a lone false positive makes none.
    pub min_detections: usize,
    /// A crossing this far outside a post still threatens the goal, m.
    pub post_margin: f64,
    /// Points of the drawn trajectory, and how far ahead it is drawn at most, s.
    pub drawn_points: usize,
    pub drawn_horizon: f64,
    pub trajectory: TrajectoryParams,
    pub frontal_camera: FrontalCameraParams,
}

/// Which frontal sensor saw the ball.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum AirborneSource {
    DepthSensor,
    FrontalCamera,
}

/// The stage's result.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AirborneEstimate {
    /// A flying ball is being followed and has a trajectory.
    pub tracking: bool,
    /// Its centre now, field frame.
    pub position: Option<Point3<Field>>,
    /// The source of this cycle's detection, if any.
    pub source: Option<AirborneSource>,
    pub trajectory: Option<Ballistic>,
    /// The trajectory from now to touchdown, for the GUI layer.
    pub drawn: Vec<Point3<Field>>,
    pub touchdown: Option<Point2<Field>>,
    /// Where and when it will cross the own goal line inside the posts
    /// (plus the margin) and under the crossbar.
    pub goal_crossing: Option<Crossing>,
}

pub struct AirborneInput<'a> {
    pub time: f64,
    pub pose: Pose2,
    /// This cycle's own omni-camera ball, if it saw one ([`omni_sighting`]).
    pub omni: Option<Point2<Field>>,
    /// The ground ball when the omni camera (its filter) or a team mate
    /// knows it: they come first for the worldstate ball, and their bearing
    /// serves when the own omni camera is blind (a robot in the way).
    pub ground_ball: Option<Point2<Field>>,
    pub frontal_blobs: &'a [FrontalBlob],
    pub depth_balls: &'a [Point3<Robot>],
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Follow {
    Idle,
    Tracking {
        since: f64,
        last_seen: f64,
        last: Point3<Field>,
        /// Detections of it so far.
        detections: usize,
    },
    /// Seen too long: its detections are ignored until it goes away.
    Discarded {
        last_seen: f64,
        last: Point3<Field>,
    },
}

pub struct AirborneBall {
    params: AirborneParams,
    half: (f64, f64),
    own_goal_x: f64,
    half_goal: f64,
    goal_height: f64,
    ball_radius: f64,
    /// Time and field-frame bearing of the last omni-camera ball.
    omni_bearing: Option<(f64, f64)>,
    follow: Follow,
    trajectory: BallTrajectory,
}

/// The omni camera's ball this cycle: of its candidates inside the field
/// (plus `margin`), the nearest to the filtered ball.
pub fn omni_sighting(
    pose: Pose2,
    candidates: &[Point2<Robot>],
    filtered: &BallRecord,
    profile: &LeagueProfile,
    margin: f64,
) -> Option<Point2<Field>> {
    candidates
        .iter()
        .map(|c| pose.to_field(*c))
        .filter(|c| profile.inside_field(*c, margin))
        .min_by(|a, b| a.distance(filtered.position).total_cmp(&b.distance(filtered.position)))
}

impl AirborneBall {
    pub fn new(params: AirborneParams, profile: &LeagueProfile) -> Self {
        AirborneBall {
            trajectory: BallTrajectory::new(params.trajectory.clone()),
            params,
            half: (profile.half_length(), profile.half_width()),
            own_goal_x: profile.own_goal().x,
            half_goal: profile.field.goal_width / 2.0,
            goal_height: profile.field.goal_height,
            ball_radius: profile.ball.radius,
            omni_bearing: None,
            follow: Follow::Idle,
        }
    }

    pub fn params(&self) -> &AirborneParams {
        &self.params
    }

    fn inside(&self, p: Point3<Field>) -> bool {
        let m = self.params.field_margin;
        p.x.abs() <= self.half.0 + m && p.y.abs() <= self.half.1 + m
    }

    pub fn cycle(&mut self, input: AirborneInput<'_>) -> AirborneEstimate {
        if !self.params.enabled {
            return AirborneEstimate::default();
        }
        let time = input.time;
        let here = input.pose.position;
        if let Some(p) = input.omni.or(input.ground_ball) {
            self.omni_bearing = Some((time, (p - here).angle()));
        }
        let candidates = self.candidates(&input);
        let expected = |last: Point3<Field>| self.trajectory.trajectory().map_or(last, |t| t.at(time));
        let nearest = |to: Point3<Field>| {
            // The depth sensor first; the camera only when it has nothing near.
            candidates
                .iter()
                .filter(|(_, p)| p.distance(to) <= self.params.track_distance)
                .min_by(|a, b| (a.0 as u8, a.1.distance(to)).partial_cmp(&(b.0 as u8, b.1.distance(to))).unwrap())
                .copied()
        };
        let mut accepted = None;
        self.follow = match self.follow {
            Follow::Idle => match self.first_acceptance(&input, &candidates) {
                Some(c) => {
                    accepted = Some(c);
                    Follow::Tracking { since: time, last_seen: time, last: c.1, detections: 1 }
                }
                None => Follow::Idle,
            },
            Follow::Tracking { since, last_seen, last, detections } => match nearest(expected(last)) {
                Some(_) if time - since > self.params.max_visible_time => Follow::Discarded { last_seen: time, last },
                Some(c) => {
                    accepted = Some(c);
                    Follow::Tracking { since, last_seen: time, last: c.1, detections: detections + 1 }
                }
                None if time - last_seen > self.params.lost_after => Follow::Idle,
                None => Follow::Tracking { since, last_seen, last, detections },
            },
            Follow::Discarded { last_seen, last } => match nearest(last) {
                Some(c) => Follow::Discarded { last_seen: time, last: c.1 },
                None if time - last_seen > self.params.lost_after => Follow::Idle,
                None => Follow::Discarded { last_seen, last },
            },
        };
        match self.follow {
            Follow::Tracking { .. } => {
                self.trajectory.cycle(time, accepted.map(|c| c.1));
            }
            _ => self.trajectory.clear(),
        }
        self.estimate(time, accepted)
    }

    /// Frontal candidates in the field frame, inside the field, depth sensor first.
    fn candidates(&self, input: &AirborneInput<'_>) -> Vec<(AirborneSource, Point3<Field>)> {
        let depth = input.depth_balls.iter().map(|p| (AirborneSource::DepthSensor, *p));
        let camera = input
            .frontal_blobs
            .iter()
            .filter_map(|b| ball_from_blob(&self.params.frontal_camera, b))
            .map(|p| (AirborneSource::FrontalCamera, p));
        depth
            .chain(camera)
            .filter(|(_, p)| p.is_finite())
            .map(|(s, p)| (s, input.pose.to_field3(p)))
            .filter(|(_, p)| self.inside(*p) && p.z - self.ball_radius >= self.params.min_height)
            .collect()
    }

    /// A candidate close in bearing to the recent omni ball, best first by
    /// source then by bearing.
    fn first_acceptance(
        &self,
        input: &AirborneInput<'_>,
        candidates: &[(AirborneSource, Point3<Field>)],
    ) -> Option<(AirborneSource, Point3<Field>)> {
        let (seen_at, bearing) = self.omni_bearing?;
        if input.time - seen_at > self.params.omni_bearing_max_age {
            return None;
        }
        let here = input.pose.position;
        let off = |p: &Point3<Field>| wrap_angle((p.ground() - here).angle() - bearing).abs();
        let omni_losing_it = input.omni.is_none();
        candidates
            .iter()
            .filter(|(source, _)| *source == AirborneSource::DepthSensor || omni_losing_it)
            .filter(|(_, p)| off(p) <= self.params.max_bearing_difference)
            .min_by(|a, b| (a.0 as u8, off(&a.1)).partial_cmp(&(b.0 as u8, off(&b.1))).unwrap())
            .copied()
    }

    fn estimate(&self, time: f64, accepted: Option<(AirborneSource, Point3<Field>)>) -> AirborneEstimate {
        let tracking_ball = matches!(self.follow, Follow::Tracking { .. });
        let established =
            matches!(self.follow, Follow::Tracking { detections, .. } if detections >= self.params.min_detections);
        let trajectory = if established { self.trajectory.trajectory() } else { None };
        let Some(path) = trajectory else {
            return AirborneEstimate {
                position: accepted.map(|c| c.1).filter(|_| tracking_ball),
                source: accepted.map(|c| c.0),
                ..Default::default()
            };
        };
        let landing = path.touchdown(self.ball_radius, time);
        let drawn_until =
            landing.map_or(time + self.params.drawn_horizon, |(t, _)| t.min(time + self.params.drawn_horizon));
        let goal_crossing = path.crossing_x(self.own_goal_x, time, self.ball_radius).filter(|c| {
            c.point.y.abs() <= self.half_goal + self.params.post_margin
                && c.point.z + self.ball_radius <= self.goal_height
                && path.velocity.x < 0.0
        });
        AirborneEstimate {
            tracking: true,
            position: Some(path.at(time)),
            source: accepted.map(|c| c.0),
            trajectory: Some(path),
            drawn: path.sampled(time, drawn_until, self.params.drawn_points),
            touchdown: landing.map(|(_, p)| p),
            goal_crossing,
        }
    }
}

impl AirborneEstimate {
    /// The worldstate ball after the priority rules: `ground` when the omni
    /// camera or a team mate knows it, otherwise the airborne ball's ground
    /// projection.
    pub fn integrate(&self, ground: BallRecord, ground_ball_known: bool, pose: Pose2) -> BallRecord {
        match (ground_ball_known, self.tracking, self.position, self.trajectory) {
            (false, true, Some(p), Some(path)) => BallRecord {
                position: p.ground(),
                relative: pose.to_robot(p.ground()),
                velocity: path.velocity,
                visible: true,
                engaged: false,
            },
            _ => ground,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::Vec2;
    use crate::league::tests::msl;
    use crate::params::tests::agent_params;

    const DT: f64 = 0.04;

    fn stage() -> AirborneBall {
        AirborneBall::new(agent_params().airborne, &msl())
    }

    /// A goalkeeper on its line, facing up the field.
    fn keeper() -> Pose2 {
        Pose2::new(-8.6, 0.0, 0.0)
    }

    /// A lob from (−3, 1) towards the keeper's goal.
    fn lob() -> Ballistic {
        Ballistic {
            t0: 0.0,
            origin: Point3::new(-3.0, 1.0, 0.11),
            velocity: Vec2::new(-6.0, -0.9),
            vertical_speed: 3.5,
        }
    }

    fn input<'a>(time: f64, omni: Option<Point2<Field>>, depth: &'a [Point3<Robot>]) -> AirborneInput<'a> {
        AirborneInput { time, pose: keeper(), omni, ground_ball: None, frontal_blobs: &[], depth_balls: depth }
    }

    /// Runs the lob: the omni camera sees it at the kick, the depth sensor then.
    fn run_lob(stage: &mut AirborneBall, omni_bearing_error: f64) -> AirborneEstimate {
        let path = lob();
        let omni_at = keeper().position + (path.origin.ground() - keeper().position).rotated(omni_bearing_error);
        stage.cycle(input(0.0, Some(omni_at), &[]));
        let mut out = AirborneEstimate::default();
        for k in 1..=8 {
            let t = k as f64 * DT;
            let seen = [keeper().to_robot3(path.at(t))];
            out = stage.cycle(input(t, None, &seen));
        }
        out
    }

    #[test]
    fn a_lob_in_line_with_the_omni_ball_is_tracked_to_the_goal_line() {
        let mut s = stage();
        let out = run_lob(&mut s, 0.0);
        assert!(out.tracking);
        assert_eq!(out.source, Some(AirborneSource::DepthSensor));
        let truth = lob().crossing_x(-9.0, 0.0, 0.11).unwrap();
        let c = out.goal_crossing.expect("the lob comes at the goal");
        assert!((c.point.y - truth.point.y).abs() < 1e-6 && (c.time - truth.time).abs() < 1e-6);
        assert!(!out.drawn.is_empty() && out.touchdown.is_some());
        // With no omni or team ball, the worldstate ball is its ground projection.
        let ball = out.integrate(BallRecord::default(), false, keeper());
        assert!(ball.visible && ball.position.distance(out.position.unwrap().ground()) < 1e-9);
        let kept = out.integrate(BallRecord { position: Point2::new(1.0, 1.0), ..Default::default() }, true, keeper());
        assert_eq!(kept.position, Point2::new(1.0, 1.0));
    }

    #[test]
    fn a_candidate_off_the_omni_bearing_is_not_accepted() {
        let gate = agent_params().airborne.max_bearing_difference;
        let mut near = stage();
        assert!(run_lob(&mut near, 0.5 * gate).tracking);
        let mut off = stage();
        let out = run_lob(&mut off, 3.0 * gate);
        assert!(!out.tracking && out.position.is_none());
        // Nor without any omni ball at all.
        let mut blind = stage();
        let seen = [keeper().to_robot3(lob().at(3.0 * DT))];
        assert!(blind.cycle(input(DT, None, &seen)).position.is_none());
        // A team mate's ball gives the bearing when the own camera is blind.
        let team = AirborneInput { ground_ball: Some(lob().origin.ground()), ..input(2.0 * DT, None, &[]) };
        blind.cycle(team);
        assert!(blind.cycle(input(3.0 * DT, None, &seen)).position.is_some());
    }

    #[test]
    fn a_ball_seen_for_longer_than_a_flight_is_discarded() {
        let p = agent_params().airborne;
        let mut s = stage();
        // A ball held still in the air ahead (the referee's hands).
        let held = Point3::<Field>::new(-6.0, 0.0, 1.2);
        s.cycle(input(0.0, Some(held.ground()), &[]));
        let seen = [keeper().to_robot3(held)];
        let mut t = 0.0;
        let mut last = AirborneEstimate::default();
        while t < p.max_visible_time - DT {
            t += DT;
            last = s.cycle(input(t, Some(held.ground()), &seen));
        }
        assert!(last.position.is_some(), "followed while young");
        for _ in 0..3 {
            t += DT;
            last = s.cycle(input(t, Some(held.ground()), &seen));
        }
        assert!(last.position.is_none() && !last.tracking, "discarded after {t} s");
        // Still there: still ignored, even in line with the omni ball.
        t += DT;
        assert!(s.cycle(input(t, Some(held.ground()), &seen)).position.is_none());
    }

    #[test]
    fn candidates_outside_the_field_are_dropped() {
        let mut s = stage();
        let outside = Point3::<Field>::new(-9.5, 0.0, 1.0);
        let seen = [keeper().to_robot3(outside)];
        // The omni ball straight behind the keeper.
        s.cycle(input(0.0, Some(Point2::new(-8.9, 0.0)), &[]));
        // Beyond the goal line, though in line with the omni ball: never a candidate.
        let out = s.cycle(input(DT, None, &seen));
        assert!(out.position.is_none());
        let inside = [keeper().to_robot3(Point3::new(-8.8, 0.0, 1.0))];
        assert!(s.cycle(input(2.0 * DT, None, &inside)).position.is_some(), "the same bearing inside is accepted");
    }

    #[test]
    fn a_camera_ball_waits_until_the_omni_camera_loses_it_and_ground_balls_are_left_to_it() {
        let p = agent_params().airborne.frontal_camera;
        let width = 30.0;
        let depth = crate::ball::frontal_ball_distance::distance_from_width(&p, width).unwrap();
        let pixel_size = 2.0 * depth * (p.horizontal_fov / 2.0).tan() / p.image_width_px;
        // A blob straight ahead, 1 m above the camera.
        let blob = FrontalBlob {
            u: (p.image_width_px / 2.0) as f32,
            v: (p.image_height_px / 2.0 - 1.0 / pixel_size) as f32,
            width: width as f32,
        };
        let ahead = keeper().to_field(Point2::new(depth, 0.0));
        let mut s = stage();
        let with_blob =
            |time, omni| AirborneInput { frontal_blobs: std::slice::from_ref(&blob), ..input(time, omni, &[]) };
        assert!(s.cycle(with_blob(0.0, Some(ahead))).position.is_none(), "the omni camera still sees it");
        let out = s.cycle(with_blob(DT, None));
        assert_eq!(out.source, Some(AirborneSource::FrontalCamera));
        assert!((out.position.unwrap().z - (p.mount_height + 1.0)).abs() < 1e-6);
        // A depth ball on the ground is the omni camera's.
        let mut s = stage();
        let rolling = [keeper().to_robot3(Point3::new(ahead.x, ahead.y, msl().ball.radius))];
        s.cycle(input(0.0, Some(ahead), &[]));
        assert!(s.cycle(input(DT, None, &rolling)).position.is_none());
    }

    #[test]
    fn a_trajectory_needs_a_few_agreeing_detections() {
        let needed = agent_params().airborne.min_detections;
        let mut s = stage();
        let path = lob();
        s.cycle(input(0.0, Some(path.origin.ground()), &[]));
        for k in 1..=needed {
            let t = (k + 2) as f64 * DT;
            let seen = [keeper().to_robot3(path.at(t))];
            let out = s.cycle(input(t, None, &seen));
            assert_eq!(out.tracking, k >= needed, "after {k} detections");
            assert!(out.position.is_some());
        }
    }

    #[test]
    fn switched_off_it_does_nothing() {
        let mut params = agent_params().airborne;
        params.enabled = false;
        let mut s = AirborneBall::new(params, &msl());
        let out = run_lob(&mut s, 0.0);
        assert_eq!(out, AirborneEstimate::default());
    }
}
