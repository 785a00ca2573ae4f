//! Sensor models of the MSL robot (thesis §4.1, §4.3, §4.4): line points and
//! obstacle border points along radial scanlines, ball candidates with false
//! positives, the heading sensor and slipping odometry. Vision noise follows
//! σ(d) of eq. 4.3 along the viewing ray. A flying ball leaves the mirror
//! above a height and, below it, projects beyond where it is (§4.3.3.4).

use crate::world::simulator::Simulator;
use touchline_agent::frames::{Point2, Robot, Vec2};
use touchline_agent::math::geometry::{ray_enters_circle, ray_feature_hits};
use touchline_agent::messages::{RefereeSignal, SensorFrame};

/// The barrier sees a ball this close beyond touching, m.
const GAP_TOLERANCE: f64 = 0.02;

/// The sensor frame of robot `i`, consuming its odometry since the last one.
pub fn sense(sim: &mut Simulator, i: usize) -> SensorFrame {
    let odometry = sim.take_odometry(i);
    let vision = sim.params.vision.clone();
    let robot_radius = sim.profile.robot.radius;
    let ball_radius = sim.profile.ball.radius;
    let time = sim.time();
    let me = &sim.robots()[i];
    let referee = RefereeSignal { penalized: sim.referee().is_penalized(me.team, me.id), ..sim.referee_signal() };
    let others: Vec<Point2<touchline_agent::frames::Field>> =
        sim.robots().iter().enumerate().filter(|(j, _)| *j != i).map(|(_, r)| r.pose.position).collect();
    let ball = sim.ball().clone();
    let held_here = ball.held_by == Some(i);
    let (hl, hw, border) = (sim.profile.half_length(), sim.profile.half_width(), sim.profile.field.border);
    let me = sim.robots()[i].clone();
    let features = std::mem::take(&mut sim.features);
    let grabber_half_angle = sim.params.body.grabber_half_angle;
    let rng = &mut sim.robot_mut(i).rng;

    let origin = me.pose.position;
    let mut line_points = Vec::new();
    let mut obstacle_points = Vec::new();
    let mut hits = Vec::new();
    let step = std::f64::consts::TAU / vision.scanlines as f64;
    for k in 0..vision.scanlines {
        let local_angle = k as f64 * step;
        let dir = Vec2::from_angle(me.pose.heading + local_angle);
        let nearest_robot = others
            .iter()
            .filter_map(|c| ray_enters_circle(origin, dir, *c, robot_radius))
            .fold(f64::INFINITY, f64::min);
        let ray = Vec2::<Robot>::from_angle(local_angle);
        if nearest_robot <= vision.obstacle_max_range {
            let d = (nearest_robot + rng.gaussian(vision.sigma(nearest_robot))).max(vision.min_range);
            obstacle_points.push(Point2::origin() + ray * d);
        }
        hits.clear();
        let visible_to = vision.line_max_range.min(nearest_robot);
        for feature in &features {
            ray_feature_hits(origin, dir, feature, &mut hits);
        }
        for &t in &hits {
            if t < vision.min_range || t > visible_to || !rng.chance(vision.line_detection_probability) {
                continue;
            }
            let d = t + rng.gaussian(vision.sigma(t));
            // The mirror and a shaking body bend the ray a little too.
            let bent = ray.rotated(rng.gaussian(vision.line_angle_noise_std));
            line_points.push(Point2::origin() + bent * d);
        }
        // White that is no line: robot markings, reflections, a shirt at the border.
        if rng.chance(vision.line_false_positive_probability) && visible_to > vision.min_range {
            let d = rng.range(vision.min_range, visible_to.min(vision.line_max_range));
            line_points.push(Point2::origin() + ray * d);
        }
    }

    let mut ball_candidates = Vec::new();
    let to_ball = ball.position - origin;
    let distance = to_ball.norm();
    let height = ball.vertical.height;
    let in_mirror = height <= vision.ball_max_height;
    if in_mirror && distance <= vision.ball_max_range && (held_here || distance > robot_radius) {
        let dir = to_ball.normalized();
        let occluded = !held_here
            && others
                .iter()
                .any(|c| ray_enters_circle(origin, dir, *c, robot_radius).is_some_and(|t| t < distance - ball_radius));
        let seen_at = distance * ground_projection_scale(height, ball_radius, vision.camera_height);
        if !occluded && seen_at <= vision.ball_max_range && rng.chance(vision.ball_detection_probability) {
            let sigma = vision.sigma(seen_at);
            let rel = me.pose.to_robot(ball.position).coords() * (seen_at / distance.max(1e-9));
            ball_candidates.push(Point2::new(rel.x + rng.gaussian(sigma), rel.y + rng.gaussian(sigma)));
        }
    }
    if rng.chance(vision.ball_false_positive_probability) {
        // Something ball-coloured beside the field: a shirt, a ball in the crowd.
        let beyond = border + rng.range(0.3, 3.0);
        let side = if rng.chance(0.5) { 1.0 } else { -1.0 };
        let out = if rng.chance(0.5) {
            Point2::new(rng.range(-hl, hl), side * (hw + beyond))
        } else {
            Point2::new(side * (hl + beyond), rng.range(-hw, hw))
        };
        ball_candidates.push(me.pose.to_robot(out));
    }

    sim.features = features;
    let (frontal_blobs, depth_balls) = crate::sensors::goalkeeper_sensors::sense(sim, i);
    let heading = sim.read_heading(i);
    let depth = if held_here {
        1.0
    } else {
        let rel = me.pose.to_robot(ball.position);
        crate::world::msl_body::gap_depth(
            rel.x,
            rel.y,
            robot_radius + ball_radius,
            grabber_half_angle,
            sim.params.msl_body.arms.entry_depth,
        )
    };
    let body_params = sim.params.msl_body.clone();
    let body = &mut sim.robot_mut(i).body;
    let grabber = body.sense_arms(&body_params, depth);
    let (batteries, kicker) = (body.batteries(&body_params), body.kicker(&body_params));
    let in_gap = held_here || {
        let rel = me.pose.to_robot(ball.position);
        let contact = robot_radius + ball_radius;
        rel.coords().norm() <= contact + GAP_TOLERANCE && rel.y.atan2(rel.x).abs() <= grabber_half_angle
    };
    SensorFrame {
        robot: me.id,
        team: me.team,
        time,
        line_points,
        obstacle_points,
        ball_candidates,
        heading: heading.imu,
        compass: heading.compass,
        odometry,
        battery: me.battery as f32,
        ball_in_gap: in_gap,
        fallen: false,
        referee,
        frontal_blobs,
        depth_balls,
        batteries,
        kicker,
        grabber,
        cursor_applied: None,
    }
}

/// How much farther than it is a ball `height` above the ground seems to the
/// omni camera, whose distance map assumes every ball lies on the ground:
/// the ray from the viewpoint through the ball's centre meets the
/// ground-ball plane beyond it (similar triangles).
pub fn ground_projection_scale(height: f64, ball_radius: f64, camera_height: f64) -> f64 {
    let above_centre_plane = camera_height - ball_radius;
    let above_ball = (camera_height - ball_radius - height).max(1e-6);
    above_centre_plane / above_ball
}

#[cfg(test)]
mod tests {
    use super::ground_projection_scale;
    use crate::world::simulator::HOME_TEAM;
    use crate::world::simulator::tests::simulator;
    use touchline_agent::frames::Pose2;

    #[test]
    fn line_points_lie_near_the_markings() {
        let mut sim = simulator(5);
        let frame = sim.sense(HOME_TEAM, 3).unwrap();
        let i = sim.robot_index(HOME_TEAM, 3).unwrap();
        let pose: Pose2 = sim.robots()[i].pose;
        assert!(frame.line_points.len() > 20, "only {} line points", frame.line_points.len());
        let features = sim.profile.line_features();
        let mut near = 0;
        for p in &frame.line_points {
            let d = sim.profile.distance_to_lines(&features, pose.to_field(*p));
            if d < 0.2 {
                near += 1;
            }
        }
        assert!(near as f64 >= 0.9 * frame.line_points.len() as f64, "{near} of {}", frame.line_points.len());
    }

    #[test]
    fn noise_grows_with_distance() {
        let sim = simulator(5);
        let v = &sim.params.vision;
        assert!((v.sigma(1.0) - (0.0038 - 0.0026 + 0.0109)).abs() < 1e-12);
        assert!(v.sigma(5.0) > v.sigma(1.0));
    }

    #[test]
    fn the_mirror_loses_a_high_ball_and_projects_a_low_one_farther() {
        let mut sim = simulator(5);
        let i = sim.robot_index(HOME_TEAM, 3).unwrap();
        let me = sim.robots()[i].pose;
        let ball_at = me.position + touchline_agent::frames::Vec2::new(3.0, 0.0);
        let seen = |sim: &mut crate::Simulator, height: f64| {
            let mut got = Vec::new();
            for _ in 0..40 {
                sim.place_ball(ball_at);
                sim.ball_mut().vertical.height = height;
                let frame = sim.sense(HOME_TEAM, 3).unwrap();
                got.extend(frame.ball_candidates.iter().map(|c| me.to_field(*c)).filter(|c| c.distance(ball_at) < 4.0));
            }
            got
        };
        let ground = seen(&mut sim, 0.0);
        assert!(ground.len() > 30);
        let mean = |v: &[touchline_agent::frames::Point2<touchline_agent::frames::Field>]| {
            v.iter().map(|c| c.distance(me.position)).sum::<f64>() / v.len() as f64
        };
        assert!((mean(&ground) - 3.0).abs() < 0.1, "{}", mean(&ground));
        let limit = sim.params.vision.ball_max_height;
        let low = seen(&mut sim, 0.5 * limit);
        let scale = ground_projection_scale(0.5 * limit, sim.profile.ball.radius, sim.params.vision.camera_height);
        assert!(scale > 1.2, "{scale}");
        assert!((mean(&low) - 3.0 * scale).abs() < 0.2, "{} vs {}", mean(&low), 3.0 * scale);
        assert!(seen(&mut sim, limit + 0.05).is_empty(), "above the mirror's limit the ball is unseen");
    }

    #[test]
    fn teammates_are_seen_as_obstacle_points() {
        let mut sim = simulator(5);
        let frame = sim.sense(HOME_TEAM, 1).unwrap();
        assert!(!frame.obstacle_points.is_empty());
    }
}
