//! The goalkeeper's extra sensors for airborne balls (thesis §4.3.3): a
//! frontal perspective camera that reports ball blobs (§4.3.3.1–2) and a
//! Kinect-like depth sensor that reports flying balls in 3D (§4.3.3.5).
//! Only the configured home robot carries them.
//!
//! The camera is a pinhole looking straight ahead with its axis parallel to
//! the ground, but its lens is not the datasheet's: the real focal length
//! differs by a factor, the lens has barrel distortion and the segmented
//! blob grows by a halo. So, as in the thesis (Table 4.5 against 4.4), the
//! blob width does not follow the theoretical relation to distance and the
//! agent must calibrate it ([`crate::scenarios::frontal_camera_fit`]).
//!
//! The depth sensor finds objects that float clear of the ground (the voxel
//! mask of Fig. 4.26), within its range and field of view, with a detection
//! rate that falls with distance as in Table 4.6, noise growing with
//! distance and an occasional false positive. Both report ball centres.

use crate::world::simulator::{HOME_TEAM, Simulator};
use serde::{Deserialize, Serialize};
use touchline_agent::frames::{Field, Point2, Point3, Robot};
use touchline_agent::math::geometry::ray_enters_circle;
use touchline_agent::math::rng::SimRng;
use touchline_agent::messages::FrontalBlob;
use touchline_agent::worldstate::RobotId;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalkeeperSensorParams {
    /// The home robot that carries them (the goalkeeper's number).
    pub robot: RobotId,
    pub frontal_camera: FrontalCameraModel,
    pub depth_sensor: DepthSensorModel,
    /// How the frontal camera's width→distance relation is calibrated.
    pub calibration: crate::scenarios::frontal_camera_fit::CalibrationSetup,
}

/// The real frontal camera: its datasheet geometry and how the real lens
/// and segmentation depart from it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrontalCameraModel {
    pub enabled: bool,
    /// Time between captures, s. A capture is taken at a sensor frame once
    /// this has passed, so the camera never runs faster than the frames.
    pub frame_period: f64,
    pub image_width_px: f64,
    pub image_height_px: f64,
    /// Datasheet opening angles, rad.
    pub horizontal_fov: f64,
    pub vertical_fov: f64,
    /// Focal point ahead of the robot's centre, m, and above the ground.
    pub forward_offset: f64,
    pub mount_height: f64,
    /// Real focal length over the datasheet's.
    pub focal_scale: f64,
    /// Radial distortion k1 on normalised image coordinates (negative: barrel).
    pub radial_distortion: f64,
    /// Pixels the segmented blob grows by around the ball (blur, halo).
    pub blob_halo_px: f64,
    /// Rows below this are cropped: the camera looks for balls in the air, px.
    pub max_row_px: f64,
    /// Narrower blobs are not found, px.
    pub min_width_px: f64,
    pub centre_noise_px: f64,
    /// Width noise σ = px + fraction × width.
    pub width_noise_px: f64,
    pub width_noise_fraction: f64,
    pub detection_probability: f64,
    /// Chance per capture of a ball-coloured blob that is not the ball.
    pub false_positive_probability: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DepthSensorModel {
    pub enabled: bool,
    pub frame_period: f64,
    pub horizontal_fov: f64,
    pub vertical_fov: f64,
    pub forward_offset: f64,
    pub mount_height: f64,
    /// Nearer than this along the axis the sensor sees nothing, m.
    pub min_range: f64,
    /// (distance m, detection probability) pairs, interpolated linearly;
    /// nothing beyond the last (thesis Table 4.6).
    pub detection_by_range: Vec<[f64; 2]>,
    /// Noise along the viewing ray σ(d) = a·d² + b·d + c, m.
    pub range_noise_poly: [f64; 3],
    /// Noise across the ray as a fraction of the range noise.
    pub lateral_noise_fraction: f64,
    /// A ball whose bottom is lower than this touches the ground in the voxel
    /// mask and is not a flying object, m.
    pub min_height: f64,
    /// Chance per capture of a detection where there is no ball.
    pub false_positive_probability: f64,
}

impl DepthSensorModel {
    pub fn detection_probability(&self, distance: f64) -> f64 {
        let table = &self.detection_by_range;
        let Some(first) = table.first() else { return 0.0 };
        if distance <= first[0] {
            return first[1];
        }
        for pair in table.windows(2) {
            let ([d0, p0], [d1, p1]) = (pair[0], pair[1]);
            if distance <= d1 {
                return p0 + (p1 - p0) * (distance - d0) / (d1 - d0).max(1e-9);
            }
        }
        0.0
    }

    pub fn max_range(&self) -> f64 {
        self.detection_by_range.last().map_or(0.0, |p| p[0])
    }

    fn range_sigma(&self, d: f64) -> f64 {
        let [a, b, c] = self.range_noise_poly;
        (a * d * d + b * d + c).max(0.0)
    }
}

/// A point in a forward-looking sensor's frame: `depth` along its axis,
/// `left` and `up` across it, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorPoint {
    pub depth: f64,
    pub left: f64,
    pub up: f64,
}

impl SensorPoint {
    /// A robot-frame point seen from a sensor `forward_offset` ahead of the
    /// centre and `mount_height` up, looking along the robot's x axis.
    pub fn from_robot(p: Point3<Robot>, forward_offset: f64, mount_height: f64) -> Self {
        SensorPoint { depth: p.x - forward_offset, left: p.y, up: p.z - mount_height }
    }
    pub fn to_robot(self, forward_offset: f64, mount_height: f64) -> Point3<Robot> {
        Point3::new(self.depth + forward_offset, self.left, self.up + mount_height)
    }
    fn within(self, horizontal_fov: f64, vertical_fov: f64) -> bool {
        self.depth > 0.0
            && self.left.abs() <= self.depth * (horizontal_fov / 2.0).tan()
            && self.up.abs() <= self.depth * (vertical_fov / 2.0).tan()
    }
}

impl FrontalCameraModel {
    /// Focal length of the datasheet pinhole, px.
    pub fn nominal_focal_px(&self) -> f64 {
        self.image_width_px / 2.0 / (self.horizontal_fov / 2.0).tan()
    }

    /// Image position of a direction given by normalised coordinates
    /// (right, down), through the real lens.
    fn to_pixels(&self, right: f64, down: f64) -> (f64, f64) {
        let f = self.nominal_focal_px() * self.focal_scale;
        let k = 1.0 + self.radial_distortion * (right * right + down * down);
        (self.image_width_px / 2.0 + f * right * k, self.image_height_px / 2.0 + f * down * k)
    }

    /// The noiseless blob of a ball of `radius` centred at `p`, whatever
    /// its place in the image; `None` behind the camera.
    pub fn ideal_blob(&self, p: SensorPoint, radius: f64) -> Option<FrontalBlob> {
        let range = (p.depth * p.depth + p.left * p.left + p.up * p.up).sqrt();
        if p.depth <= radius || range <= radius {
            return None;
        }
        let (right, down) = (-p.left / p.depth, -p.up / p.depth);
        // The ball's horizontal limbs: its angular radius either side of the centre's bearing.
        let bearing = right.atan();
        let half_angle = (radius / range).asin();
        let (left_edge, _) = self.to_pixels((bearing - half_angle).tan(), down);
        let (right_edge, _) = self.to_pixels((bearing + half_angle).tan(), down);
        let (u, v) = self.to_pixels(right, down);
        let width = (right_edge - left_edge) + self.blob_halo_px;
        Some(FrontalBlob { u: u as f32, v: v as f32, width: width as f32 })
    }

    /// The blob as the detector reports it: noisy, its width in whole
    /// pixels, and only if it lies in the used part of the image.
    pub fn measure(&self, p: SensorPoint, radius: f64, rng: &mut SimRng) -> Option<FrontalBlob> {
        let ideal = self.ideal_blob(p, radius)?;
        let sigma = self.width_noise_px + self.width_noise_fraction * ideal.width as f64;
        let width = (ideal.width as f64 + rng.gaussian(sigma)).round();
        let u = ideal.u as f64 + rng.gaussian(self.centre_noise_px);
        let v = ideal.v as f64 + rng.gaussian(self.centre_noise_px);
        let in_image = (0.0..self.image_width_px).contains(&u) && (0.0..=self.max_row_px).contains(&v);
        (in_image && width >= self.min_width_px).then_some(FrontalBlob {
            u: u as f32,
            v: v as f32,
            width: width as f32,
        })
    }
}

/// Capture timing and noise of the goalkeeper's sensors.
pub struct GoalkeeperSensors {
    params: GoalkeeperSensorParams,
    rng: SimRng,
    next_frontal: f64,
    next_depth: f64,
}

impl GoalkeeperSensors {
    pub fn new(params: GoalkeeperSensorParams, rng: SimRng) -> Self {
        GoalkeeperSensors { params, rng, next_frontal: f64::NEG_INFINITY, next_depth: f64::NEG_INFINITY }
    }
}

/// Whether a capture is due at `now`, and schedules the next one.
fn due(next: &mut f64, now: f64, period: f64) -> bool {
    if now + 1e-9 < *next {
        return false;
    }
    *next = if *next + period > now { *next + period } else { now + period };
    true
}

/// Whether a robot stands between a sensor at `from` (height `from_z`) and
/// a ball at `to` (centre height `to_z`), below its own top.
fn occluded(
    from: Point2<Field>,
    from_z: f64,
    to: Point2<Field>,
    to_z: f64,
    bodies: &[Point2<Field>],
    radius: f64,
    body_height: f64,
) -> bool {
    let along = to - from;
    let distance = along.norm();
    if distance <= 1e-9 {
        return false;
    }
    let dir = along * (1.0 / distance);
    bodies.iter().any(|c| {
        ray_enters_circle(from, dir, *c, radius)
            .is_some_and(|t| t < distance && from_z + (to_z - from_z) * t / distance < body_height)
    })
}

/// The frontal camera's blobs and the depth sensor's balls for robot `i`
/// at this sensor frame; empty for every robot but the goalkeeper.
pub fn sense(sim: &mut Simulator, i: usize) -> (Vec<FrontalBlob>, Vec<Point3<Robot>>) {
    let me = &sim.robots()[i];
    if me.team != HOME_TEAM || me.id != sim.goalkeeper.params.robot {
        return (Vec::new(), Vec::new());
    }
    let pose = me.pose;
    let now = sim.time();
    let ball = sim.ball().clone();
    let radius = sim.profile.ball.radius;
    let (body_radius, body_height) = (sim.profile.robot.radius, sim.profile.robot.height);
    let others: Vec<Point2<Field>> =
        sim.robots().iter().enumerate().filter(|(j, _)| *j != i).map(|(_, r)| r.pose.position).collect();
    let centre_height = ball.vertical.height + radius;
    let ball_here = pose.to_robot3(Point3::new(ball.position.x, ball.position.y, centre_height));
    let held = ball.held_by.is_some();
    let gk = &mut sim.goalkeeper;
    let mut blobs = Vec::new();
    let mut balls = Vec::new();

    let cam = &gk.params.frontal_camera;
    if cam.enabled && due(&mut gk.next_frontal, now, cam.frame_period) {
        let at = pose.to_field(Point2::new(cam.forward_offset, 0.0));
        let seen =
            !held && !occluded(at, cam.mount_height, ball.position, centre_height, &others, body_radius, body_height);
        let p = SensorPoint::from_robot(ball_here, cam.forward_offset, cam.mount_height);
        if seen && gk.rng.chance(cam.detection_probability) {
            blobs.extend(cam.measure(p, radius, &mut gk.rng));
        }
        if gk.rng.chance(cam.false_positive_probability) {
            // Something ball-coloured in the crowd: anywhere, any size.
            let u = gk.rng.range(0.0, cam.image_width_px);
            let v = gk.rng.range(0.0, cam.max_row_px);
            let width = gk.rng.range(cam.min_width_px, cam.image_width_px / 8.0).round();
            blobs.push(FrontalBlob { u: u as f32, v: v as f32, width: width as f32 });
        }
    }

    let depth = &gk.params.depth_sensor;
    if depth.enabled && due(&mut gk.next_depth, now, depth.frame_period) {
        let at = pose.to_field(Point2::new(depth.forward_offset, 0.0));
        let p = SensorPoint::from_robot(ball_here, depth.forward_offset, depth.mount_height);
        let range = (p.depth * p.depth + p.left * p.left + p.up * p.up).sqrt();
        let flying = ball.vertical.height >= depth.min_height && !held;
        let seen = flying
            && p.depth >= depth.min_range
            && p.within(depth.horizontal_fov, depth.vertical_fov)
            && !occluded(at, depth.mount_height, ball.position, centre_height, &others, body_radius, body_height);
        if seen && gk.rng.chance(depth.detection_probability(range)) {
            let sigma = depth.range_sigma(range);
            let across = sigma * depth.lateral_noise_fraction;
            // Range noise along the ray, the rest across it.
            let stretch = 1.0 + gk.rng.gaussian(sigma) / range;
            let noisy = SensorPoint {
                depth: p.depth * stretch,
                left: p.left * stretch + gk.rng.gaussian(across),
                up: p.up * stretch + gk.rng.gaussian(across),
            };
            balls.push(noisy.to_robot(depth.forward_offset, depth.mount_height));
        }
        if gk.rng.chance(depth.false_positive_probability) {
            let d = gk.rng.range(depth.min_range, depth.max_range());
            let left = d * (depth.horizontal_fov / 2.0).tan() * gk.rng.range(-1.0, 1.0);
            let up = d * (depth.vertical_fov / 2.0).tan() * gk.rng.range(-1.0, 1.0);
            let ghost = SensorPoint { depth: d, left, up }.to_robot(depth.forward_offset, depth.mount_height);
            if ghost.z - radius >= depth.min_height {
                balls.push(ghost);
            }
        }
    }
    (blobs, balls)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::simulator::tests::simulator;
    use touchline_agent::frames::Vec2;

    /// A point `distance` straight ahead of a robot.
    fn ahead(pose: touchline_agent::frames::Pose2, distance: f64) -> Point2<Field> {
        pose.position + Vec2::from_angle(pose.heading) * distance
    }

    fn goalie(sim: &Simulator) -> usize {
        sim.robot_index(HOME_TEAM, sim.params.goalkeeper_sensors.robot).unwrap()
    }

    #[test]
    fn only_the_goalkeeper_has_them_and_a_flying_ball_is_found() {
        let mut sim = simulator(3);
        let g = goalie(&sim);
        let pose = sim.robots()[g].pose;
        sim.place_ball(ahead(pose, 3.0));
        sim.ball_mut().vertical.height = 0.9;
        let mut depth_hits = 0;
        let mut blob_hits = 0;
        for k in 0..50 {
            // Frames a sensor period apart, so every capture is due.
            sim.set_time_for_tests(k as f64 * 0.05);
            let frame = sim.sense(HOME_TEAM, sim.params.goalkeeper_sensors.robot).unwrap();
            for b in &frame.depth_balls {
                if (b.x - 3.0).abs() < 0.2 && b.y.abs() < 0.2 && (b.z - 1.01).abs() < 0.2 {
                    depth_hits += 1;
                }
            }
            blob_hits += frame.frontal_blobs.iter().filter(|b| (b.u - 320.0).abs() < 10.0).count();
            let other = sim.sense(HOME_TEAM, 2).unwrap();
            assert!(other.frontal_blobs.is_empty() && other.depth_balls.is_empty());
        }
        assert!(depth_hits >= 45, "{depth_hits}");
        assert!(blob_hits >= 25, "{blob_hits}");
    }

    #[test]
    fn the_depth_sensor_ignores_a_ball_on_the_ground_and_far_balls() {
        let mut sim = simulator(3);
        let g = goalie(&sim);
        let pose = sim.robots()[g].pose;
        let max = sim.params.goalkeeper_sensors.depth_sensor.max_range();
        for (distance, height) in [(3.0, 0.0), (max + 0.5, 1.0)] {
            sim.place_ball(ahead(pose, distance));
            sim.ball_mut().vertical.height = height;
            let mut near = 0;
            for k in 0..30 {
                sim.set_time_for_tests(k as f64 * 0.05);
                let frame = sim.sense(HOME_TEAM, sim.params.goalkeeper_sensors.robot).unwrap();
                near += frame.depth_balls.iter().filter(|b| (b.x - distance).abs() < 0.5 && b.y.abs() < 0.5).count();
            }
            assert_eq!(near, 0, "ball at {distance} m, {height} m high");
        }
    }

    #[test]
    fn the_real_lens_departs_from_the_datasheet_pinhole() {
        let cam = crate::world::simulator::tests::sim_params().goalkeeper_sensors.frontal_camera;
        let radius = 0.11;
        let f = cam.nominal_focal_px();
        let mut most = 0.0_f64;
        for d in [1.0, 2.0, 4.0, 8.0] {
            let theory = 2.0 * radius * f / d; // eq. 4.7
            let blob = cam.ideal_blob(SensorPoint { depth: d, left: 0.0, up: 0.0 }, radius).unwrap();
            assert!((blob.u - 320.0).abs() < 1e-3 && (blob.v - 240.0).abs() < 1e-3);
            most = most.max((blob.width as f64 - theory).abs() / theory);
            assert!(blob.width as f64 > theory, "at {d} m: {} vs {theory}", blob.width);
        }
        assert!(most > 0.05, "the relation should not be the theory's: {most}");
        // Barrel distortion narrows a ball at the image's edge.
        let centre = cam.ideal_blob(SensorPoint { depth: 3.0, left: 0.0, up: 0.0 }, radius).unwrap();
        let edge = cam.ideal_blob(SensorPoint { depth: 3.0, left: 1.4, up: 0.0 }, radius).unwrap();
        assert!(edge.width < centre.width && edge.u < 320.0);
    }

    #[test]
    fn a_robot_in_the_way_hides_a_low_ball_but_not_a_high_one() {
        let bodies = [Point2::<Field>::new(1.0, 0.0)];
        let (from, to) = (Point2::new(0.0, 0.0), Point2::new(3.0, 0.0));
        assert!(occluded(from, 0.6, to, 0.3, &bodies, 0.26, 0.8));
        assert!(!occluded(from, 0.6, to, 2.5, &bodies, 0.26, 0.8));
        assert!(!occluded(from, 0.6, Point2::new(0.5, 0.0), 0.3, &bodies, 0.26, 0.8));
    }

    #[test]
    fn detection_falls_with_distance_as_in_table_4_6() {
        let depth = crate::world::simulator::tests::sim_params().goalkeeper_sensors.depth_sensor;
        assert_eq!(depth.detection_probability(2.0), 1.0);
        assert!(depth.detection_probability(6.5) < depth.detection_probability(5.5));
        assert_eq!(depth.detection_probability(depth.max_range() + 0.1), 0.0);
    }
}
