//! Camera pose extraction (thesis §5.2.2 and §5.2.2.1, "CCD angles
//! extraction"): the camera's height, ground position and CCD roll, pitch
//! and yaw relative to the ground, from the kinematic chain and the IMU's
//! torso roll and pitch.
//!
//! Steps, as in the thesis:
//! - the head relative to the torso (forward kinematics) and the torso
//!   relative to gravity (the IMU) give the head relative to gravity;
//! - the camera's configured place and angles on the head (body model plus
//!   calibration offsets, which add to the model's angles, §5.2.1.2) give the
//!   camera relative to gravity, `[R]`;
//! - the angles come from cross products with the gravity axis `refZZ` and
//!   the robot front axis `refXX`:
//!   `xCCD = R·refXX`, `yVertCCD = refZZ × xCCD`, `zVertCCD = xCCD × yVertCCD`,
//!   pitch = ∠(zVertCCD, refZZ); `zCCD = R·refZZ`, roll = ∠(zVertCCD, zCCD);
//!   `xVertRot = yVertCCD × refZZ`, yaw = ∠(xVertRot, refXX).
//!
//! Adapted: the thesis' `acos` of a dot product gives an unsigned angle, and
//! its vectors are not normalised; here `yVertCCD` is normalised, each angle
//! is `atan2(|a × b|, a · b)` (the same angle, accurate near 0) and takes
//! the sign of the rotation it measures: pitch positive looking down, roll
//! positive about the focal axis, yaw positive to the left. The angles are
//! then those of `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
//!
//! The ground: at least one foot is flat on it (§5.2.2), so it lies at the
//! lowest of the body model's ground contacts. The robot centre is the
//! torso origin's projection on the ground; `refXX` is the torso's front
//! projected on the ground.

use crate::frames::{Point2, Robot};
use crate::humanoid::body_model::{BodyModel, CameraId};
use crate::humanoid::kinematics::BodyPose;
use crate::humanoid::projection::CameraCalibration;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// The torso's orientation relative to gravity, from the inertial unit, rad:
/// roll about the torso's x (positive leans right), pitch about its y
/// (positive leans forward).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ImuAngles {
    pub roll: f64,
    pub pitch: f64,
}

/// A camera's pose relative to the ground, as the projection needs it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CameraPose {
    /// The focal point above the ground, m.
    pub height: f64,
    /// The focal point's projection on the ground, from the robot centre's, m.
    pub position: Point2<Robot>,
    /// CCD angles relative to the ground, rad.
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
}

/// The three CCD angles of §5.2.2.1, rad.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CcdAngles {
    pub roll: f64,
    pub pitch: f64,
    pub yaw: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraPoseError {
    #[error("IMU angles are not finite")]
    NonFiniteImu,
    #[error("the camera's focal axis is vertical: its yaw and roll are undefined")]
    FocalAxisVertical,
    #[error("the camera is {height} m above the ground contacts; it must be above them")]
    NotAboveGround { height: f64 },
    #[error("the body pose does not belong to this body model")]
    ModelMismatch,
}

/// Below this horizontal length of the focal axis, the axis is vertical.
const VERTICAL_EPSILON: f64 = 1e-9;

/// The unsigned angle between two vectors, rad in [0, π].
fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// The thesis' cross-product construction: the CCD angles of a camera whose
/// rotation relative to the gravity-aligned robot frame is `r`.
pub fn ccd_angles(r: &UnitQuaternion<f64>) -> Result<CcdAngles, CameraPoseError> {
    let ref_xx = Vector3::x();
    let ref_zz = Vector3::z();
    let x_ccd = r * ref_xx;
    let y_vert = ref_zz.cross(&x_ccd);
    let horizontal = y_vert.norm();
    if horizontal.is_nan() || horizontal <= VERTICAL_EPSILON {
        return Err(CameraPoseError::FocalAxisVertical);
    }
    let y_vert = y_vert / horizontal;
    let z_vert = x_ccd.cross(&y_vert);
    // Looking down tips zVertCCD forward, away from refZZ.
    let pitch = angle_between(&z_vert, &ref_zz).copysign(-x_ccd.z);
    let z_ccd = r * ref_zz;
    // Positive roll about the focal axis turns zCCD away from yVertCCD.
    let roll = angle_between(&z_vert, &z_ccd).copysign(-z_ccd.dot(&y_vert));
    let x_vert_rot = y_vert.cross(&ref_zz);
    let yaw = angle_between(&x_vert_rot, &ref_xx).copysign(x_vert_rot.y);
    Ok(CcdAngles { roll, pitch, yaw })
}

/// The camera frame on the head with its calibration: the body model's
/// place and angles, the calibration's angles added to them.
pub fn calibrated_camera_in_head(
    model: &BodyModel,
    body: &BodyPose,
    camera: CameraId,
    calibration: &CameraCalibration,
) -> Result<Isometry3<f64>, CameraPoseError> {
    let frame = model.frame(model.camera(camera)).ok_or(CameraPoseError::ModelMismatch)?;
    let [roll, pitch, yaw] = frame.rpy;
    let on_link = Isometry3::from_parts(
        Translation3::from(frame.transform.translation.vector),
        UnitQuaternion::from_euler_angles(roll + calibration.roll, pitch + calibration.pitch, yaw + calibration.yaw),
    );
    if frame.link == model.head() {
        return Ok(on_link);
    }
    let link_in_head = body.link_in_head(frame.link).ok_or(CameraPoseError::ModelMismatch)?;
    Ok(link_in_head * on_link)
}

/// The torso relative to gravity: Ry(pitch)·Rx(roll), no yaw (the robot
/// frame's x is the torso's front on the ground).
pub fn torso_in_gravity(imu: ImuAngles) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(imu.roll, imu.pitch, 0.0)
}

/// The camera relative to the gravity-aligned frame at the torso origin
/// (the thesis' `[R]` with its translation).
pub fn camera_in_gravity(
    model: &BodyModel,
    body: &BodyPose,
    camera: CameraId,
    calibration: &CameraCalibration,
    imu: ImuAngles,
) -> Result<Isometry3<f64>, CameraPoseError> {
    if !(imu.roll.is_finite() && imu.pitch.is_finite()) {
        return Err(CameraPoseError::NonFiniteImu);
    }
    let head_in_torso = body.link_in_torso(model.head()).ok_or(CameraPoseError::ModelMismatch)?;
    let camera_in_head = calibrated_camera_in_head(model, body, camera, calibration)?;
    let gravity = Isometry3::from_parts(Translation3::identity(), torso_in_gravity(imu));
    Ok(gravity * head_in_torso * camera_in_head)
}

/// The torso origin's height above the ground in the gravity frame: the
/// lowest ground contact is on the ground, m.
pub fn torso_height(model: &BodyModel, body: &BodyPose, imu: ImuAngles) -> Result<f64, CameraPoseError> {
    let r = torso_in_gravity(imu);
    let mut lowest = f64::INFINITY;
    for &c in model.ground_contacts() {
        let p = body.frame_in_torso(c).ok_or(CameraPoseError::ModelMismatch)?.translation.vector;
        lowest = lowest.min((r * p).z);
    }
    Ok(-lowest)
}

/// Everything a camera needs this cycle.
#[derive(Clone, Copy, Debug)]
pub struct CameraPoseInput<'a> {
    pub model: &'a BodyModel,
    pub body: &'a BodyPose,
    pub camera: CameraId,
    pub calibration: &'a CameraCalibration,
    pub imu: ImuAngles,
}

/// §5.2.2: the camera's pose relative to the ground.
pub fn extract_camera_pose(input: CameraPoseInput<'_>) -> Result<CameraPose, CameraPoseError> {
    let CameraPoseInput { model, body, camera, calibration, imu } = input;
    let cam = camera_in_gravity(model, body, camera, calibration, imu)?;
    let angles = ccd_angles(&cam.rotation)?;
    let t = cam.translation.vector;
    let height = t.z + torso_height(model, body, imu)?;
    if height.is_nan() || height <= 0.0 {
        return Err(CameraPoseError::NotAboveGround { height });
    }
    Ok(CameraPose { height, position: Point2::new(t.x, t.y), roll: angles.roll, pitch: angles.pitch, yaw: angles.yaw })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::kinematics::{JointAngles, forward_kinematics};
    use std::f64::consts::FRAC_PI_2;

    const SOLE: f64 = 0.085 + 0.1 + 0.1029 + 0.04519;
    const TOP_PITCH: f64 = 0.0209;

    fn pose_of(
        joints: &[(&str, f64)],
        imu: ImuAngles,
        camera: CameraId,
        calibration: CameraCalibration,
    ) -> Result<CameraPose, CameraPoseError> {
        let m = BodyModel::builtin_nao();
        let body = forward_kinematics(&m, &JointAngles::from_named(&m, joints).unwrap()).unwrap();
        extract_camera_pose(CameraPoseInput { model: &m, body: &body, camera, calibration: &calibration, imu })
    }

    fn near(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn the_construction_recovers_zyx_euler_angles() {
        for roll in [-1.0, -0.2, 0.0, 0.3, 1.2] {
            for pitch in [-1.4, -0.5, 0.0, 0.02, 0.7, 1.5] {
                for yaw in [-3.0, -1.0, 0.0, 0.4, FRAC_PI_2, 2.9] {
                    let a = ccd_angles(&UnitQuaternion::from_euler_angles(roll, pitch, yaw)).unwrap();
                    assert!(
                        near(a.roll, roll) && near(a.pitch, pitch) && near(a.yaw, yaw),
                        "{roll} {pitch} {yaw}: {a:?}"
                    );
                }
            }
        }
        let down = UnitQuaternion::from_euler_angles(0.0, FRAC_PI_2, 0.0);
        assert_eq!(ccd_angles(&down), Err(CameraPoseError::FocalAxisVertical));
    }

    #[test]
    fn standing_upright_the_camera_has_its_mounting_angles() {
        let top = pose_of(&[], ImuAngles::default(), CameraId::Top, CameraCalibration::default()).unwrap();
        assert!(near(top.height, SOLE + 0.1265 + 0.06364), "{top:?}");
        assert!(near(top.position.x, 0.05871) && near(top.position.y, 0.0));
        assert!(near(top.pitch, TOP_PITCH) && near(top.roll, 0.0) && near(top.yaw, 0.0), "{top:?}");
        let bottom = pose_of(&[], ImuAngles::default(), CameraId::Bottom, CameraCalibration::default()).unwrap();
        assert!(near(bottom.height, SOLE + 0.1265 + 0.01774) && near(bottom.pitch, 0.6929), "{bottom:?}");
    }

    #[test]
    fn head_pitch_and_yaw_add_to_the_camera_angles() {
        let p = pose_of(
            &[("HeadYaw", 0.5), ("HeadPitch", 0.3)],
            ImuAngles::default(),
            CameraId::Top,
            CameraCalibration::default(),
        )
        .unwrap();
        assert!(near(p.pitch, 0.3 + TOP_PITCH) && near(p.yaw, 0.5) && near(p.roll, 0.0), "{p:?}");
        let reach = 0.05871 * 0.3f64.cos() + 0.06364 * 0.3f64.sin();
        assert!(near(p.position.x, reach * 0.5f64.cos()) && near(p.position.y, reach * 0.5f64.sin()), "{p:?}");
        assert!(near(p.height, SOLE + 0.1265 - 0.05871 * 0.3f64.sin() + 0.06364 * 0.3f64.cos()));
    }

    #[test]
    fn a_torso_tilted_forward_pitches_the_camera_down() {
        let tilt = 0.1f64;
        let imu = ImuAngles { roll: 0.0, pitch: tilt };
        let p = pose_of(&[], imu, CameraId::Top, CameraCalibration::default()).unwrap();
        assert!(near(p.pitch, tilt + TOP_PITCH) && near(p.roll, 0.0) && near(p.yaw, 0.0), "{p:?}");
        // Ry(tilt) about the torso origin; the soles (x = 0) stay below it.
        let cam_z = -0.05871 * tilt.sin() + (0.1265 + 0.06364) * tilt.cos();
        assert!(near(p.height, cam_z + SOLE * tilt.cos()), "{p:?}");
        assert!(near(p.position.x, 0.05871 * tilt.cos() + (0.1265 + 0.06364) * tilt.sin()));
    }

    #[test]
    fn looking_sideways_a_forward_tilt_becomes_roll() {
        // The calibration cancels the top camera's mounting pitch, so the
        // head turned 90° left with the torso tilted forward is a pure roll.
        let tilt = 0.15;
        let level = CameraCalibration { pitch: -TOP_PITCH, ..Default::default() };
        let p = pose_of(&[("HeadYaw", FRAC_PI_2)], ImuAngles { roll: 0.0, pitch: tilt }, CameraId::Top, level).unwrap();
        assert!(near(p.yaw, FRAC_PI_2) && near(p.pitch, 0.0) && near(p.roll, tilt), "{p:?}");
        // And a torso rolled to the right rolls a forward-looking camera the same way.
        let p = pose_of(&[], ImuAngles { roll: 0.2, pitch: 0.0 }, CameraId::Top, level).unwrap();
        assert!(near(p.roll, 0.2) && near(p.pitch, 0.0) && near(p.yaw, 0.0), "{p:?}");
    }

    #[test]
    fn calibration_offsets_add_to_the_angles() {
        let cal = CameraCalibration { roll: 0.01, pitch: 0.02, yaw: -0.03, focal_length_error: 0.0 };
        let p = pose_of(&[], ImuAngles::default(), CameraId::Top, cal).unwrap();
        assert!(near(p.roll, 0.01) && near(p.pitch, TOP_PITCH + 0.02) && near(p.yaw, -0.03), "{p:?}");
    }

    #[test]
    fn general_pose_angles_rebuild_the_camera_rotation() {
        let m = BodyModel::builtin_nao();
        let joints = [("HeadYaw", -0.8), ("HeadPitch", 0.4), ("LKneePitch", 0.6), ("LHipPitch", -0.3)];
        let body = forward_kinematics(&m, &JointAngles::from_named(&m, &joints).unwrap()).unwrap();
        let cal = CameraCalibration { roll: 0.02, pitch: -0.01, yaw: 0.03, focal_length_error: 0.0 };
        let imu = ImuAngles { roll: -0.07, pitch: 0.12 };
        for camera in CameraId::ALL {
            let r = camera_in_gravity(&m, &body, camera, &cal, imu).unwrap().rotation;
            let p = extract_camera_pose(CameraPoseInput { model: &m, body: &body, camera, calibration: &cal, imu })
                .unwrap();
            let rebuilt = UnitQuaternion::from_euler_angles(p.roll, p.pitch, p.yaw);
            assert!(rebuilt.angle_to(&r) < 1e-12, "{camera:?}: {p:?}");
        }
    }

    #[test]
    fn the_lowest_sole_is_the_ground() {
        // The right leg bent: the straight left leg stands, the height is unchanged.
        let p =
            pose_of(&[("RKneePitch", 1.0)], ImuAngles::default(), CameraId::Top, CameraCalibration::default()).unwrap();
        assert!(near(p.height, SOLE + 0.1265 + 0.06364), "{p:?}");
    }

    #[test]
    fn bad_input_gets_clear_errors() {
        let imu = ImuAngles { roll: f64::NAN, pitch: 0.0 };
        assert_eq!(pose_of(&[], imu, CameraId::Top, CameraCalibration::default()), Err(CameraPoseError::NonFiniteImu));
        // Upside down: the robot's head is below its feet.
        let imu = ImuAngles { roll: std::f64::consts::PI, pitch: 0.0 };
        assert!(matches!(
            pose_of(&[], imu, CameraId::Top, CameraCalibration::default()),
            Err(CameraPoseError::NotAboveGround { .. })
        ));
    }
}
