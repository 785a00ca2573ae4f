//! The camera parameters tool's first group of values (thesis §6.2.2): the
//! head's height, the offset from the head centre to the camera's CCD and
//! the two neck angles, and the camera pose they give (§5.2.2.1) with the
//! camera's angles on the head (§5.2.1.2). Editable in file mode; in live
//! mode they come from the robot's body model and joints.
//!
//! The chain is the body model's for an upright robot with a level torso:
//! the head pivot `head_height` above the ground, turned by
//! Rz(neck yaw)·Ry(neck pitch); the CCD at `ccd_offset` on the head with the
//! model's mounting angles plus the calibration's (added, as
//! [`calibrated_camera_in_head`](touchline_agent::humanoid::camera_pose::calibrated_camera_in_head)
//! does). The CCD angles are then the thesis' cross-product construction,
//! [`ccd_angles`].

use nalgebra::{UnitQuaternion, Vector3};
use touchline_agent::frames::Point2;
use touchline_agent::humanoid::body_model::{BodyModel, CameraId, JointId};
use touchline_agent::humanoid::camera_pose::{CameraPose, CameraPoseError, ImuAngles, ccd_angles, torso_height};
use touchline_agent::humanoid::kinematics::{JointAngles, forward_kinematics};
use touchline_agent::humanoid::projection::CameraCalibration;

/// The NAO's neck joints, as the body model names them.
pub const NECK_YAW: &str = "HeadYaw";
pub const NECK_PITCH: &str = "HeadPitch";

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeadGeometry {
    /// The neck's pivot above the ground, m.
    pub head_height: f64,
    /// The CCD from the neck's pivot on the head: forward, left, up, m.
    pub ccd_offset: [f64; 3],
    /// The body model's angles of the camera on the head, [roll, pitch, yaw], rad.
    pub mount_rpy: [f64; 3],
    pub neck_yaw: f64,
    pub neck_pitch: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HeadGeometryError {
    #[error("the body model has no joint {0}")]
    MissingJoint(&'static str),
    #[error("the body model's {0:?} camera is not fixed on the head link")]
    CameraNotOnHead(CameraId),
    #[error("the body model's head chain cannot be evaluated: {0}")]
    Model(String),
    #[error("head height {0} m must be positive and the values finite")]
    BadValues(f64),
    #[error(transparent)]
    Pose(#[from] CameraPoseError),
}

/// The neck joints' ids in `model`.
pub fn neck_joints(model: &BodyModel) -> Result<[JointId; 2], HeadGeometryError> {
    let id = |name: &'static str| model.joint_id(name).ok_or(HeadGeometryError::MissingJoint(name));
    Ok([id(NECK_YAW)?, id(NECK_PITCH)?])
}

impl HeadGeometry {
    /// `camera`'s values on a robot of `model` standing straight, with its neck at the given angles.
    pub fn from_model(
        model: &BodyModel,
        camera: CameraId,
        neck_yaw: f64,
        neck_pitch: f64,
    ) -> Result<Self, HeadGeometryError> {
        neck_joints(model)?;
        let body = forward_kinematics(model, &JointAngles::zeros(model))
            .map_err(|e| HeadGeometryError::Model(e.to_string()))?;
        let model_error = || HeadGeometryError::Model("the body pose does not fit the model".into());
        let pivot = body.link_in_torso(model.head()).ok_or_else(model_error)?.translation.vector;
        let ground = torso_height(model, &body, ImuAngles::default())?;
        let frame = model.frame(model.camera(camera)).ok_or_else(model_error)?;
        if frame.link != model.head() {
            return Err(HeadGeometryError::CameraNotOnHead(camera));
        }
        let t = frame.transform.translation.vector;
        Ok(Self {
            head_height: ground + pivot.z,
            ccd_offset: [t.x, t.y, t.z],
            mount_rpy: frame.rpy,
            neck_yaw,
            neck_pitch,
        })
    }

    /// The camera's pose relative to the ground with `calibration`'s angles on the head.
    pub fn camera_pose(&self, calibration: &CameraCalibration) -> Result<CameraPose, HeadGeometryError> {
        let values = [self.head_height, self.neck_yaw, self.neck_pitch, calibration.roll, calibration.pitch]
            .into_iter()
            .chain(self.ccd_offset)
            .chain(self.mount_rpy)
            .chain([calibration.yaw]);
        if !(self.head_height > 0.0 && values.into_iter().all(f64::is_finite)) {
            return Err(HeadGeometryError::BadValues(self.head_height));
        }
        let head = UnitQuaternion::from_euler_angles(0.0, self.neck_pitch, self.neck_yaw);
        let [r, p, y] = self.mount_rpy;
        let on_head =
            UnitQuaternion::from_euler_angles(r + calibration.roll, p + calibration.pitch, y + calibration.yaw);
        let [ox, oy, oz] = self.ccd_offset;
        let at = Vector3::new(0.0, 0.0, self.head_height) + head * Vector3::new(ox, oy, oz);
        if at.z <= 0.0 {
            return Err(CameraPoseError::NotAboveGround { height: at.z }.into());
        }
        let angles = ccd_angles(&(head * on_head))?;
        Ok(CameraPose {
            height: at.z,
            position: Point2::new(at.x, at.y),
            roll: angles.roll,
            pitch: angles.pitch,
            yaw: angles.yaw,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::humanoid::camera_pose::{CameraPoseInput, extract_camera_pose};

    #[test]
    fn the_four_values_give_the_agents_camera_pose() {
        let model = BodyModel::builtin_nao();
        let calibration = CameraCalibration { roll: 0.03, pitch: -0.04, yaw: 0.02, focal_length_error: 0.0 };
        for camera in CameraId::ALL {
            for (yaw, pitch) in [(0.0, 0.0), (0.4, 0.2), (-0.7, -0.3), (1.2, 0.45)] {
                let g = HeadGeometry::from_model(&model, camera, yaw, pitch).unwrap();
                let joints = JointAngles::from_named(&model, &[(NECK_YAW, yaw), (NECK_PITCH, pitch)]).unwrap();
                let body = forward_kinematics(&model, &joints).unwrap();
                let input = CameraPoseInput {
                    model: &model,
                    body: &body,
                    camera,
                    calibration: &calibration,
                    imu: ImuAngles::default(),
                };
                let want = extract_camera_pose(input).unwrap();
                let got = g.camera_pose(&calibration).unwrap();
                for (a, b) in [
                    (got.height, want.height),
                    (got.position.x, want.position.x),
                    (got.position.y, want.position.y),
                    (got.roll, want.roll),
                    (got.pitch, want.pitch),
                    (got.yaw, want.yaw),
                ] {
                    assert!((a - b).abs() < 1e-12, "{camera:?} ({yaw}, {pitch}): {got:?} vs {want:?}");
                }
            }
        }
    }

    #[test]
    fn edited_values_move_the_pose_and_bad_ones_are_refused() {
        let model = BodyModel::builtin_nao();
        let g = HeadGeometry::from_model(&model, CameraId::Bottom, 0.0, 0.0).unwrap();
        // The NAO's bottom camera is about half a metre up, looking down about 40°.
        let p = g.camera_pose(&CameraCalibration::default()).unwrap();
        assert!((0.4..0.6).contains(&p.height) && (0.6..0.75).contains(&p.pitch), "{p:?}");
        let higher = HeadGeometry { head_height: g.head_height + 0.1, ..g }.camera_pose(&Default::default()).unwrap();
        assert!((higher.height - p.height - 0.1).abs() < 1e-12);
        let turned = HeadGeometry { neck_yaw: 0.5, ..g }.camera_pose(&Default::default()).unwrap();
        assert!((turned.yaw - 0.5).abs() < 1e-12, "{turned:?}");
        let sunk = HeadGeometry { head_height: -0.1, ..g };
        assert_eq!(sunk.camera_pose(&Default::default()), Err(HeadGeometryError::BadValues(-0.1)));
        let nan = HeadGeometry { neck_pitch: f64::NAN, ..g };
        assert!(nan.camera_pose(&Default::default()).is_err());
    }
}
