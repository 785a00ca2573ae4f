//! The humanoid's proprioception and pixel-to-metric step, as the SPL agent
//! cycle runs them (thesis §5.1.1.1 and §5.2.2): every 10 ms cycle, forward
//! kinematics from the joint angles, each camera's pose from the kinematics
//! and the IMU, recorded with its time (§5.2.2); when a frame's detections
//! arrive, their pixels go to the ground through the pose of the frame's
//! capture time (Algorithm 10) and the projection model (eq. 5.1–5.8).
//!
//! While the robot is fallen the camera is not trusted (§5.2.2: its
//! information is ignored until the robot is up): no pose is recorded and
//! the histories restart, so frames from the fall find no pose.

use crate::frames::{Point2, Robot};
use crate::humanoid::body_model::{BodyModel, CameraId};
use crate::humanoid::camera_pose::{CameraPose, CameraPoseError, CameraPoseInput, ImuAngles, extract_camera_pose};
use crate::humanoid::kinematics::{BodyPose, JointAngles, KinematicsError, forward_kinematics};
use crate::humanoid::pose_history::{PoseHistory, PoseHistoryError, PoseHistoryParams, SyncedPose};
use crate::humanoid::projection::{CameraParams, Pixel, ProjectionError, Projector};

/// One cycle's body senses.
#[derive(Clone, Copy, Debug)]
pub struct HumanoidBodyInput<'a> {
    /// Agent time, s.
    pub time: f64,
    pub joints: &'a JointAngles,
    pub imu: ImuAngles,
    pub fallen: bool,
}

/// What the cycle learnt: every link's transform and each camera's pose
/// (None while fallen or when the pose cannot be had, say looking straight down).
#[derive(Clone, Debug, PartialEq)]
pub struct HumanoidBodyOutput {
    pub body: BodyPose,
    pub cameras: [Option<CameraPose>; 2],
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HumanoidBodyError {
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    #[error(transparent)]
    History(#[from] PoseHistoryError),
    #[error(transparent)]
    Projection(#[from] ProjectionError),
    #[error("camera parameters: {0}")]
    Params(String),
}

/// The body model, the cameras' parameters and their pose histories.
#[derive(Clone, Debug)]
pub struct HumanoidBody {
    model: BodyModel,
    cameras: CameraParams,
    projectors: [Projector; 2],
    histories: [PoseHistory; 2],
}

fn slot(camera: CameraId) -> usize {
    match camera {
        CameraId::Top => 0,
        CameraId::Bottom => 1,
    }
}

impl HumanoidBody {
    pub fn new(model: BodyModel, cameras: CameraParams, history: PoseHistoryParams) -> Result<Self, HumanoidBodyError> {
        cameras.validate().map_err(HumanoidBodyError::Params)?;
        let history = PoseHistory::new(history)?;
        let projectors = CameraId::ALL.map(|c| Projector::new(cameras.camera(c)));
        Ok(Self { model, cameras, projectors, histories: [history.clone(), history] })
    }

    /// The built-in NAO with uncalibrated cameras.
    pub fn builtin_nao() -> Self {
        Self::new(BodyModel::builtin_nao(), CameraParams::builtin(), PoseHistoryParams::builtin())
            .expect("the built-in humanoid files are valid")
    }

    pub fn model(&self) -> &BodyModel {
        &self.model
    }
    pub fn cameras(&self) -> &CameraParams {
        &self.cameras
    }
    pub fn history(&self, camera: CameraId) -> &PoseHistory {
        &self.histories[slot(camera)]
    }
    pub fn projector(&self, camera: CameraId) -> &Projector {
        &self.projectors[slot(camera)]
    }

    /// New calibration (from the calibration panel, say). Poses already
    /// recorded were computed with the old one, so the histories restart.
    pub fn set_cameras(&mut self, cameras: CameraParams) -> Result<(), HumanoidBodyError> {
        cameras.validate().map_err(HumanoidBodyError::Params)?;
        self.projectors = CameraId::ALL.map(|c| Projector::new(cameras.camera(c)));
        self.cameras = cameras;
        self.histories.iter_mut().for_each(PoseHistory::clear);
        Ok(())
    }

    /// One agent cycle's proprioception.
    pub fn cycle(&mut self, input: HumanoidBodyInput<'_>) -> Result<HumanoidBodyOutput, HumanoidBodyError> {
        let body = forward_kinematics(&self.model, input.joints)?;
        if input.fallen {
            self.histories.iter_mut().for_each(PoseHistory::clear);
            return Ok(HumanoidBodyOutput { body, cameras: [None, None] });
        }
        let mut cameras = [None, None];
        for camera in CameraId::ALL {
            let pose = extract_camera_pose(CameraPoseInput {
                model: &self.model,
                body: &body,
                camera,
                calibration: &self.cameras.camera(camera).calibration,
                imu: input.imu,
            });
            match pose {
                Ok(p) => {
                    self.histories[slot(camera)].push(input.time, p)?;
                    cameras[slot(camera)] = Some(p);
                }
                // No usable pose this cycle: frames captured now will match a
                // neighbour within the history's reach, or none.
                Err(CameraPoseError::FocalAxisVertical | CameraPoseError::NotAboveGround { .. }) => {}
                Err(CameraPoseError::NonFiniteImu | CameraPoseError::ModelMismatch) => {
                    self.histories[slot(camera)].clear();
                }
            }
        }
        Ok(HumanoidBodyOutput { body, cameras })
    }

    /// The camera's pose when a frame was captured (Algorithm 10).
    pub fn pose_at(&self, camera: CameraId, capture_time: f64) -> Result<SyncedPose, HumanoidBodyError> {
        Ok(self.histories[slot(camera)].pose_at(capture_time)?)
    }

    /// A frame's pixels on the ground, robot frame, through the pose of its
    /// capture time; one result per pixel (above the horizon, say, is an error).
    pub fn project_frame(
        &self,
        camera: CameraId,
        capture_time: f64,
        pixels: &[Pixel],
    ) -> Result<Vec<Result<Point2<Robot>, ProjectionError>>, HumanoidBodyError> {
        let pose = self.pose_at(camera, capture_time)?.pose;
        let projector = self.projector(camera);
        Ok(pixels.iter().map(|&p| projector.pixel_to_ground(p, &pose)).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::projection::CameraCalibration;

    fn yawed(body: &HumanoidBody, yaw: f64) -> JointAngles {
        JointAngles::from_named(body.model(), &[("HeadYaw", yaw), ("HeadPitch", 0.4)]).unwrap()
    }

    #[test]
    fn frames_are_projected_with_the_pose_of_their_capture_time() {
        let mut body = HumanoidBody::builtin_nao();
        // The head turns 0.5 rad/s for 0.5 s.
        for k in 0..=50 {
            let t = f64::from(k) * 0.01;
            let joints = yawed(&body, 0.5 * t - 0.1);
            let out =
                body.cycle(HumanoidBodyInput { time: t, joints: &joints, imu: ImuAngles::default(), fallen: false });
            assert!(out.unwrap().cameras.iter().all(Option::is_some));
        }
        // A frame captured at 0.2 s: the centre pixel sees what the camera looked at then.
        let centre = Pixel::new(320.0, 240.0);
        let got = body.project_frame(CameraId::Top, 0.2, &[centre]).unwrap()[0].clone().unwrap();
        let mut then = HumanoidBody::builtin_nao();
        let joints = yawed(&then, 0.5 * 0.2 - 0.1);
        let out =
            then.cycle(HumanoidBodyInput { time: 0.2, joints: &joints, imu: ImuAngles::default(), fallen: false });
        let pose_then = out.unwrap().cameras[0].unwrap();
        let expected = then.projector(CameraId::Top).pixel_to_ground(centre, &pose_then).unwrap();
        assert!(got.distance(expected) < 1e-12, "{got:?} vs {expected:?}");
        // The latest pose would put it elsewhere: the head has turned 0.15 rad since.
        let now = body.history(CameraId::Top).latest().unwrap().pose;
        let stale = body.projector(CameraId::Top).pixel_to_ground(centre, &now).unwrap();
        assert!(stale.distance(expected) > 0.1, "{stale:?}");
    }

    #[test]
    fn a_fall_discards_the_poses() {
        let mut body = HumanoidBody::builtin_nao();
        let joints = yawed(&body, 0.0);
        let imu = ImuAngles::default();
        body.cycle(HumanoidBodyInput { time: 0.0, joints: &joints, imu, fallen: false }).unwrap();
        assert!(body.pose_at(CameraId::Bottom, 0.0).is_ok());
        let out = body.cycle(HumanoidBodyInput { time: 0.01, joints: &joints, imu, fallen: true }).unwrap();
        assert_eq!(out.cameras, [None, None]);
        assert_eq!(body.pose_at(CameraId::Bottom, 0.0), Err(HumanoidBodyError::History(PoseHistoryError::Empty)));
        assert!(body.project_frame(CameraId::Top, 0.0, &[Pixel::new(1.0, 1.0)]).is_err());
    }

    #[test]
    fn new_calibration_applies_and_restarts_the_history() {
        let mut body = HumanoidBody::builtin_nao();
        let joints = yawed(&body, 0.0);
        let imu = ImuAngles::default();
        let before = body.cycle(HumanoidBodyInput { time: 0.0, joints: &joints, imu, fallen: false }).unwrap();
        let mut cameras = body.cameras().clone();
        cameras.top.calibration = CameraCalibration { pitch: 0.02, ..Default::default() };
        body.set_cameras(cameras).unwrap();
        assert!(body.history(CameraId::Top).is_empty());
        let after = body.cycle(HumanoidBodyInput { time: 0.01, joints: &joints, imu, fallen: false }).unwrap();
        let (b, a) = (before.cameras[0].unwrap(), after.cameras[0].unwrap());
        assert!((a.pitch - b.pitch - 0.02).abs() < 1e-12, "{b:?} {a:?}");
        let mut bad = body.cameras().clone();
        bad.top.intrinsics.focal_length = 0.0;
        assert!(matches!(body.set_cameras(bad), Err(HumanoidBodyError::Params(_))));
    }

    #[test]
    fn out_of_order_time_is_an_error() {
        let mut body = HumanoidBody::builtin_nao();
        let joints = yawed(&body, 0.0);
        let imu = ImuAngles::default();
        body.cycle(HumanoidBodyInput { time: 1.0, joints: &joints, imu, fallen: false }).unwrap();
        let e = body.cycle(HumanoidBodyInput { time: 0.5, joints: &joints, imu, fallen: false }).unwrap_err();
        assert!(matches!(e, HumanoidBodyError::History(PoseHistoryError::NotAfterLast { .. })), "{e}");
    }
}
