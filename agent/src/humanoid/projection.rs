//! Pixel ↔ ground projection of a humanoid's camera (thesis §5.2.1,
//! eq. 5.1–5.8, and §5.2.1.1 for a camera that rolls, pitches and yaws).
//!
//! Pixel to ground, in the thesis' order:
//! 1. the pixel, taken from the CCD centre, is rotated by the camera's roll
//!    to undo it (§5.2.1.1);
//! 2. the pitch gives α_offset, the angle from the vertical to the focal
//!    axis, and eq. 5.6 and 5.8 give the point on the ground as if the robot
//!    front were the camera's heading;
//! 3. that point is rotated by the camera's yaw, last.
//!
//! Ground to pixel solves eq. 5.6 and 5.8 for the pixel (§5.2.1.2), in the
//! reverse order. Adapted: the thesis' `r_offset` (the camera's distance from
//! the robot centre along its heading) is here the camera's full ground
//! position ([`CameraPose::position`]), added after the yaw, which is the same
//! when the camera sits on its own heading line and exact when it does not.
//! Eq. 5.3's rounding to whole pixels is left out: pixels are continuous.
//!
//! Pixels: `u` along a row to the right, `v` down a column, from the image's
//! top-left corner. The thesis' `pixel_n` is `v − ccd_centre.v` (down) and
//! `pixel_m` is `ccd_centre.u − u` (to the robot's left, its YY axis).
//!
//! The camera parameters (intrinsics and each camera's calibration offsets)
//! live in `assets/robot/camera.toml`; the offsets' angles enter through
//! [`crate::humanoid::camera_pose`], the focal length error here.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::{Point2, Robot};
use crate::humanoid::body_model::CameraId;
use crate::humanoid::camera_pose::CameraPose;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// A camera's intrinsics (§5.2.1): the same for every robot of a model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraIntrinsics {
    /// Lens to CCD, m.
    pub focal_length: f64,
    /// One pixel's side on the CCD, m.
    pub pixel_size: f64,
    /// Where the focal axis meets the image, [u, v] px.
    pub ccd_centre: [f64; 2],
    /// [width, height] px.
    pub image_size: [u32; 2],
}

/// One camera's calibration on one robot (§5.2.1.2): its angles on the head,
/// which add to the body model's, and the error of its focal length.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraCalibration {
    /// rad, about the focal axis.
    pub roll: f64,
    /// rad, positive down.
    pub pitch: f64,
    /// rad, positive left.
    pub yaw: f64,
    /// Relative: the focal length in use is `focal_length · (1 + focal_length_error)`.
    pub focal_length_error: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraConfig {
    pub intrinsics: CameraIntrinsics,
    pub calibration: CameraCalibration,
}

/// Both cameras of a robot (`assets/robot/camera.toml`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraParams {
    pub top: CameraConfig,
    pub bottom: CameraConfig,
}

/// Calibration angles beyond this are not a mounting error but a mistake, rad.
const MAX_OFFSET_ANGLE: f64 = FRAC_PI_2;

impl CameraParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        p.validate().map_err(|m| invalid(source_name, m))?;
        Ok(p)
    }

    /// The default NAO cameras, uncalibrated (`assets/robot/camera.toml`).
    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../assets/robot/camera.toml"), "assets/robot/camera.toml")
            .expect("the built-in camera file is valid")
    }

    pub fn camera(&self, camera: CameraId) -> &CameraConfig {
        match camera {
            CameraId::Top => &self.top,
            CameraId::Bottom => &self.bottom,
        }
    }

    pub fn camera_mut(&mut self, camera: CameraId) -> &mut CameraConfig {
        match camera {
            CameraId::Top => &mut self.top,
            CameraId::Bottom => &mut self.bottom,
        }
    }

    /// The checks of [`CameraParams::from_toml`], for edited parameters.
    pub fn validate(&self) -> Result<(), String> {
        for (name, c) in [("top", &self.top), ("bottom", &self.bottom)] {
            let i = &c.intrinsics;
            let positive = |v: f64| v.is_finite() && v > 0.0;
            if !positive(i.focal_length) {
                return Err(format!("{name}.intrinsics.focal_length must be positive"));
            }
            if !positive(i.pixel_size) {
                return Err(format!("{name}.intrinsics.pixel_size must be positive"));
            }
            let [w, h] = i.image_size;
            if w == 0 || h == 0 {
                return Err(format!("{name}.intrinsics.image_size must be at least 1 × 1"));
            }
            let [cu, cv] = i.ccd_centre;
            if !((0.0..=f64::from(w)).contains(&cu) && (0.0..=f64::from(h)).contains(&cv)) {
                return Err(format!("{name}.intrinsics.ccd_centre must lie in the image"));
            }
            let k = &c.calibration;
            for (field, v) in [("roll", k.roll), ("pitch", k.pitch), ("yaw", k.yaw)] {
                if !(v.is_finite() && v.abs() <= MAX_OFFSET_ANGLE) {
                    return Err(format!("{name}.calibration.{field} must be finite and within ±π/2"));
                }
            }
            if !(k.focal_length_error.is_finite() && k.focal_length_error > -1.0) {
                return Err(format!("{name}.calibration.focal_length_error must be finite and above -1"));
            }
        }
        Ok(())
    }
}

/// A position in the image, px (continuous; `u` right, `v` down).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pixel {
    pub u: f64,
    pub v: f64,
}

impl Pixel {
    pub const fn new(u: f64, v: f64) -> Self {
        Self { u, v }
    }
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProjectionError {
    #[error("pixel ({u}, {v}) is not finite or lies outside the {width} × {height} image")]
    OutsideImage { u: f64, v: f64, width: u32, height: u32 },
    #[error("pixel ({u}, {v}) looks above the horizon: its ray never meets the ground")]
    AboveHorizon { u: f64, v: f64 },
    #[error("ground point ({x}, {y}) is behind the camera")]
    BehindCamera { x: f64, y: f64 },
    #[error("ground point is not finite")]
    NonFinitePoint,
    #[error("camera pose is not usable: height {height} m must be positive and every angle finite")]
    BadPose { height: f64 },
}

/// One camera's projection model: its intrinsics with the calibrated focal length.
#[derive(Clone, Debug, PartialEq)]
pub struct Projector {
    focal_length: f64,
    pixel_size: f64,
    ccd_centre: [f64; 2],
    image_size: [u32; 2],
}

impl Projector {
    pub fn new(camera: &CameraConfig) -> Self {
        let i = &camera.intrinsics;
        Self {
            focal_length: i.focal_length * (1.0 + camera.calibration.focal_length_error),
            pixel_size: i.pixel_size,
            ccd_centre: i.ccd_centre,
            image_size: i.image_size,
        }
    }

    /// The focal length in use, m.
    pub fn focal_length(&self) -> f64 {
        self.focal_length
    }

    /// Whether `p` lies in the image (edges included).
    pub fn contains(&self, p: Pixel) -> bool {
        let [w, h] = self.image_size;
        (0.0..=f64::from(w)).contains(&p.u) && (0.0..=f64::from(h)).contains(&p.v)
    }

    fn check_pose(pose: &CameraPose) -> Result<(), ProjectionError> {
        let finite = [pose.roll, pose.pitch, pose.yaw, pose.position.x, pose.position.y].iter().all(|v| v.is_finite());
        if finite && pose.height.is_finite() && pose.height > 0.0 {
            Ok(())
        } else {
            Err(ProjectionError::BadPose { height: pose.height })
        }
    }

    /// The ground point a pixel sees, relative to the robot centre's
    /// projection on the ground (x front, y left), m.
    pub fn pixel_to_ground(&self, pixel: Pixel, pose: &CameraPose) -> Result<Point2<Robot>, ProjectionError> {
        Self::check_pose(pose)?;
        if !self.contains(pixel) {
            let [width, height] = self.image_size;
            return Err(ProjectionError::OutsideImage { u: pixel.u, v: pixel.v, width, height });
        }
        let (f, s, h) = (self.focal_length, self.pixel_size, pose.height);
        let n0 = pixel.v - self.ccd_centre[1];
        let m0 = self.ccd_centre[0] - pixel.u;
        // 1. Roll correction: rotate the pixel back by the camera's roll.
        let (sr, cr) = pose.roll.sin_cos();
        let m = cr * m0 + sr * n0;
        let n = -sr * m0 + cr * n0;
        // 2. Pitch: eq. 5.1's α_offset, the angle from the vertical to the focal axis.
        let alpha = FRAC_PI_2 - pose.pitch;
        let ang_n = (n * s / f).atan(); // eq. 5.3: the pixel's angle below the focal axis
        let from_vertical = alpha - ang_n;
        if from_vertical.abs() >= FRAC_PI_2 {
            return Err(ProjectionError::AboveHorizon { u: pixel.u, v: pixel.v });
        }
        let x = h * from_vertical.tan(); // eq. 5.6, from the camera's ground projection
        let x_diag = h / from_vertical.cos(); // focal point to pixel_n on the ground
        let y = m * x_diag * (s / f) * ang_n.cos(); // eq. 5.8
        // 3. Yaw last, then from the camera's ground position to the robot centre's.
        let (sy, cy) = pose.yaw.sin_cos();
        let p = Point2::new(pose.position.x + cy * x - sy * y, pose.position.y + sy * x + cy * y);
        if p.is_finite() { Ok(p) } else { Err(ProjectionError::AboveHorizon { u: pixel.u, v: pixel.v }) }
    }

    /// How far a ground point lies in front of the camera, along its focal
    /// axis, m (negative behind it). Affine along a ground segment, so a
    /// segment can be clipped to the part in front before projecting.
    pub fn depth(&self, point: Point2<Robot>, pose: &CameraPose) -> f64 {
        let (sy, cy) = pose.yaw.sin_cos();
        let x = cy * (point.x - pose.position.x) + sy * (point.y - pose.position.y);
        let (sp, cp) = pose.pitch.sin_cos();
        x * cp + pose.height * sp
    }

    /// The horizon's pixel coordinate across the roll-corrected image: the
    /// pixels whose ray is level have `pixel_n = −tan(pitch)·f/s` once the
    /// roll is undone. Returns two points on the horizon line (not clipped).
    pub fn horizon(&self, pose: &CameraPose) -> [Pixel; 2] {
        let n = -pose.pitch.tan() * self.focal_length / self.pixel_size;
        let half = f64::from(self.image_size[0].max(self.image_size[1]));
        let (sr, cr) = pose.roll.sin_cos();
        [-half, half].map(|m| {
            let m0 = cr * m - sr * n;
            let n0 = sr * m + cr * n;
            Pixel::new(self.ccd_centre[0] - m0, self.ccd_centre[1] + n0)
        })
    }

    /// [width, height], px.
    pub fn image_size(&self) -> [u32; 2] {
        self.image_size
    }

    /// The pixel where a ground point appears (eq. 5.6 and 5.8 solved for
    /// the pixel). It may lie outside the image: see [`Projector::contains`].
    pub fn ground_to_pixel(&self, point: Point2<Robot>, pose: &CameraPose) -> Result<Pixel, ProjectionError> {
        Self::check_pose(pose)?;
        if !point.is_finite() {
            return Err(ProjectionError::NonFinitePoint);
        }
        let (f, s, h) = (self.focal_length, self.pixel_size, pose.height);
        // Undo 3: from the robot centre to the camera, then the yaw.
        let dx = point.x - pose.position.x;
        let dy = point.y - pose.position.y;
        let (sy, cy) = pose.yaw.sin_cos();
        let x = cy * dx + sy * dy;
        let y = -sy * dx + cy * dy;
        // Undo 2: eq. 5.2 gives the angle below the focal axis, eq. 5.4 the pixel.
        let alpha = FRAC_PI_2 - pose.pitch;
        let ang_n = alpha - x.atan2(h);
        let x_diag = h.hypot(x);
        let depth = x_diag * ang_n.cos(); // along the focal axis
        if depth.is_nan() || depth <= 0.0 {
            return Err(ProjectionError::BehindCamera { x: point.x, y: point.y });
        }
        let n = ang_n.tan() * f / s;
        let m = y * f / (s * depth); // eq. 5.8 solved for pixel_m
        // Undo 1: the camera's roll.
        let (sr, cr) = pose.roll.sin_cos();
        let m0 = cr * m - sr * n;
        let n0 = sr * m + cr * n;
        let p = Pixel::new(self.ccd_centre[0] - m0, self.ccd_centre[1] + n0);
        if p.u.is_finite() && p.v.is_finite() {
            Ok(p)
        } else {
            Err(ProjectionError::BehindCamera { x: point.x, y: point.y })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3};

    fn pose(height: f64, x: f64, y: f64, roll: f64, pitch: f64, yaw: f64) -> CameraPose {
        CameraPose { height, position: Point2::new(x, y), roll, pitch, yaw }
    }

    fn top() -> Projector {
        Projector::new(&CameraParams::builtin().top)
    }

    /// Independent ground truth: the pixel's ray through a camera rotated by
    /// Rz(yaw)·Ry(pitch)·Rx(roll), intersected with the ground.
    fn ray_cast(pr: &Projector, px: Pixel, p: &CameraPose) -> Option<Point2<Robot>> {
        let s = pr.pixel_size;
        let ray_cam = Vector3::new(pr.focal_length, (pr.ccd_centre[0] - px.u) * s, (pr.ccd_centre[1] - px.v) * s);
        let ray = UnitQuaternion::from_euler_angles(p.roll, p.pitch, p.yaw) * ray_cam;
        if ray.z >= 0.0 {
            return None;
        }
        let t = p.height / -ray.z;
        Some(Point2::new(p.position.x + t * ray.x, p.position.y + t * ray.y))
    }

    fn poses() -> Vec<CameraPose> {
        vec![
            pose(0.52, 0.0587, 0.0, 0.0, 0.0209, 0.0),
            pose(0.48, 0.03, 0.04, 0.05, 0.45, 0.6),
            pose(0.45, -0.01, -0.05, -0.12, 0.8, -1.9),
            pose(0.5, 0.02, 0.0, 0.3, 0.2, 3.0),
        ]
    }

    #[test]
    fn pixel_to_ground_matches_a_ray_cast() {
        let pr = top();
        for p in poses() {
            for u in (0..=640).step_by(40) {
                for v in (0..=480).step_by(40) {
                    let px = Pixel::new(f64::from(u), f64::from(v));
                    match (pr.pixel_to_ground(px, &p), ray_cast(&pr, px, &p)) {
                        (Ok(g), Some(t)) => {
                            let tol = 1e-9 * (1.0 + t.coords().norm());
                            assert!(g.distance(t) < tol, "{px:?} {p:?}: {g:?} vs {t:?}")
                        }
                        (Err(ProjectionError::AboveHorizon { .. }), None) => {}
                        (g, t) => panic!("{px:?} {p:?}: {g:?} vs {t:?}"),
                    }
                }
            }
        }
    }

    #[test]
    fn kinematics_camera_pose_and_projection_agree_with_the_3d_chain() {
        use crate::humanoid::body_model::BodyModel;
        use crate::humanoid::camera_pose::{
            CameraPoseInput, ImuAngles, camera_in_gravity, extract_camera_pose, torso_height,
        };
        use crate::humanoid::kinematics::{JointAngles, forward_kinematics};
        let m = BodyModel::builtin_nao();
        let joints = [("HeadYaw", 0.6), ("HeadPitch", 0.25), ("RKneePitch", 0.5), ("RHipPitch", -0.25)];
        let body = forward_kinematics(&m, &JointAngles::from_named(&m, &joints).unwrap()).unwrap();
        let imu = ImuAngles { roll: 0.04, pitch: -0.06 };
        let params = CameraParams::builtin();
        for camera in CameraId::ALL {
            let mut config = params.camera(camera).clone();
            config.calibration = CameraCalibration { roll: 0.03, pitch: -0.02, yaw: 0.01, focal_length_error: -0.01 };
            let cal = config.calibration;
            let pr = Projector::new(&config);
            let pose = extract_camera_pose(CameraPoseInput { model: &m, body: &body, camera, calibration: &cal, imu })
                .unwrap();
            let cam = camera_in_gravity(&m, &body, camera, &cal, imu).unwrap();
            let ground_z = -torso_height(&m, &body, imu).unwrap();
            for (u, v) in [(320.0, 240.0), (10.0, 470.0), (600.0, 300.0), (200.0, 420.0)] {
                let ray_cam = Vector3::new(pr.focal_length, (320.0 - u) * pr.pixel_size, (240.0 - v) * pr.pixel_size);
                let ray = cam.rotation * ray_cam;
                let origin = cam.translation.vector;
                let t = (ground_z - origin.z) / ray.z;
                assert!(t > 0.0, "{camera:?} ({u}, {v}) must see the ground");
                let expected = Point2::<Robot>::new(origin.x + t * ray.x, origin.y + t * ray.y);
                let got = pr.pixel_to_ground(Pixel::new(u, v), &pose).unwrap();
                assert!(got.distance(expected) < 1e-9, "{camera:?} ({u}, {v}): {got:?} vs {expected:?}");
            }
        }
    }

    #[test]
    fn round_trip_pixel_ground_pixel_is_exact_over_a_grid() {
        let mut checked = 0;
        for camera in CameraId::ALL {
            let mut config = CameraParams::builtin().camera(camera).clone();
            config.calibration.focal_length_error = 0.02;
            let pr = Projector::new(&config);
            for p in poses() {
                for u in (0..=640).step_by(20) {
                    for v in (0..=480).step_by(20) {
                        let px = Pixel::new(f64::from(u) + 0.25, f64::from(v) + 0.5);
                        let Ok(g) = pr.pixel_to_ground(px, &p) else { continue };
                        if g.distance(p.position) > 20.0 {
                            continue; // grazing the horizon, beyond any field
                        }
                        let back = pr.ground_to_pixel(g, &p).unwrap();
                        let err = (back.u - px.u).hypot(back.v - px.v);
                        assert!(err < 1e-6, "{camera:?} {px:?} {p:?}: back at {back:?}");
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 1000, "{checked}");
    }

    #[test]
    fn above_the_horizon_is_an_error() {
        let pr = top();
        let p = pose(0.52, 0.0, 0.0, 0.0, 0.0209, 0.0);
        let e = pr.pixel_to_ground(Pixel::new(320.0, 0.0), &p).unwrap_err();
        assert_eq!(e, ProjectionError::AboveHorizon { u: 320.0, v: 0.0 });
        // Level camera: the centre row is the horizon itself.
        let level = pose(0.52, 0.0, 0.0, 0.0, 0.0, 0.0);
        assert!(pr.pixel_to_ground(Pixel::new(320.0, 240.0), &level).is_err());
        assert!(pr.pixel_to_ground(Pixel::new(320.0, 241.0), &level).is_ok());
    }

    #[test]
    fn the_centre_pixel_sees_the_point_directly_ahead() {
        let pr = top();
        // 0.5 m high, looking down atan(0.5): the focal axis meets the ground 1 m ahead.
        let p = pose(0.5, 0.05, 0.0, 0.0, 0.5f64.atan(), 0.0);
        let g = pr.pixel_to_ground(Pixel::new(320.0, 240.0), &p).unwrap();
        assert!(g.distance(Point2::new(1.05, 0.0)) < 1e-12, "{g:?}");
        // Roll turns the image about the centre: the centre still sees the same point.
        let rolled = CameraPose { roll: 0.3, ..p };
        assert!(pr.pixel_to_ground(Pixel::new(320.0, 240.0), &rolled).unwrap().distance(g) < 1e-12);
        // Left of centre is the robot's left; lower is nearer.
        let left = pr.pixel_to_ground(Pixel::new(200.0, 240.0), &p).unwrap();
        assert!(left.y > 0.0);
        let lower = pr.pixel_to_ground(Pixel::new(320.0, 400.0), &p).unwrap();
        assert!(lower.x < g.x && lower.y.abs() < 1e-12);
        // Yawed left 90°: the point is 1 m to the left of the camera.
        let yawed = CameraPose { yaw: FRAC_PI_2, ..p };
        let g = pr.pixel_to_ground(Pixel::new(320.0, 240.0), &yawed).unwrap();
        assert!(g.distance(Point2::new(0.05, 1.0)) < 1e-12, "{g:?}");
        let back = pr.ground_to_pixel(Point2::new(0.05, 1.0), &yawed).unwrap();
        assert!((back.u - 320.0).abs() < 1e-9 && (back.v - 240.0).abs() < 1e-9, "{back:?}");
    }

    #[test]
    fn depth_and_horizon_agree_with_the_projection() {
        let pr = top();
        for p in poses() {
            for (x, y) in [(1.0, 0.2), (0.3, -0.5), (2.5, 1.0), (-0.5, 0.3)] {
                let g = Point2::new(x, y);
                let d = pr.depth(g, &p);
                // The point in the camera's heading frame, against the focal axis.
                let (dx, dy) = (x - p.position.x, y - p.position.y);
                let along = Vector3::new(dx * p.yaw.cos() + dy * p.yaw.sin(), 0.0, -p.height);
                let axis = Vector3::new(p.pitch.cos(), 0.0, -p.pitch.sin());
                assert!((d - along.dot(&axis)).abs() < 1e-12);
                assert_eq!(d > 0.0, pr.ground_to_pixel(g, &p).is_ok(), "{g:?} {p:?}");
            }
            // Just below the horizon the ground is far; just above there is none.
            let [a, b] = pr.horizon(&p);
            let (du, dv) = (b.u - a.u, b.v - a.v);
            let len = du.hypot(dv);
            let (nu, nv) = (-dv / len, du / len); // unit normal
            let mid = Pixel::new((a.u + b.u) / 2.0, (a.v + b.v) / 2.0);
            let side = |k: f64| Pixel::new(mid.u + k * nu, mid.v + k * nv);
            let (below, above) = if pr.pixel_to_ground(side(1e-3), &p).is_ok() { (1e-3, -1e-3) } else { (-1e-3, 1e-3) };
            if pr.contains(mid) {
                assert!(pr.pixel_to_ground(side(above), &p).is_err(), "{p:?}");
                let far = pr.pixel_to_ground(side(below), &p).unwrap();
                assert!(far.distance(p.position) > 100.0, "{p:?}: {far:?}");
            }
        }
    }

    #[test]
    fn focal_length_error_scales_the_focal_length() {
        let mut config = CameraParams::builtin().top;
        let nominal = Projector::new(&config);
        config.calibration.focal_length_error = 0.05;
        let longer = Projector::new(&config);
        assert!((longer.focal_length() - nominal.focal_length() * 1.05).abs() < 1e-15);
        let p = pose(0.5, 0.0, 0.0, 0.0, 0.5, 0.0);
        let a = nominal.pixel_to_ground(Pixel::new(100.0, 400.0), &p).unwrap();
        let b = longer.pixel_to_ground(Pixel::new(100.0, 400.0), &p).unwrap();
        assert!(a.distance(b) > 1e-3, "the focal length error must change the projection");
    }

    #[test]
    fn bad_input_gets_clear_errors() {
        let pr = top();
        let p = pose(0.5, 0.0, 0.0, 0.0, 0.5, 0.0);
        assert!(matches!(pr.pixel_to_ground(Pixel::new(-1.0, 100.0), &p), Err(ProjectionError::OutsideImage { .. })));
        assert!(matches!(pr.pixel_to_ground(Pixel::new(f64::NAN, 1.0), &p), Err(ProjectionError::OutsideImage { .. })));
        let sunk = CameraPose { height: 0.0, ..p };
        assert!(matches!(pr.pixel_to_ground(Pixel::new(1.0, 1.0), &sunk), Err(ProjectionError::BadPose { .. })));
        let behind = pr.ground_to_pixel(Point2::new(-1.0, 0.0), &p).unwrap_err();
        assert_eq!(behind, ProjectionError::BehindCamera { x: -1.0, y: 0.0 });
        assert_eq!(pr.ground_to_pixel(Point2::new(f64::INFINITY, 0.0), &p), Err(ProjectionError::NonFinitePoint));
    }

    #[test]
    fn camera_file_is_validated() {
        let text = include_str!("../../../assets/robot/camera.toml");
        let builtin = CameraParams::builtin();
        // Both default cameras see about 61° × 48° (DESIGN.md).
        for c in [&builtin.top, &builtin.bottom] {
            let i = &c.intrinsics;
            let fov = |px: u32| 2.0 * (f64::from(px) / 2.0 * i.pixel_size / i.focal_length).atan().to_degrees();
            assert!((fov(i.image_size[0]) - 61.0).abs() < 0.5 && (fov(i.image_size[1]) - 48.0).abs() < 0.5);
        }
        for (from, to, expected) in [
            ("focal_length = ", "focal_length = -", "focal_length must be positive"),
            ("ccd_centre = [320.0", "ccd_centre = [920.0", "ccd_centre"),
            ("roll = 0.0", "roll = 2.0", "roll"),
            ("focal_length_error = 0.0", "focal_length_error = -1.0", "focal_length_error"),
            ("roll = 0.0", "rol = 0.0", "rol"),
        ] {
            assert!(text.contains(from), "{from}");
            let e = CameraParams::from_toml(&text.replacen(from, to, 1), "camera.toml").unwrap_err();
            assert!(e.message.contains(expected) && e.to_string().starts_with("camera.toml:"), "{expected}: {e}");
        }
    }
}
