//! Forward kinematics of the body model (thesis §5.1.1.1, "Proprioception
//! update"): from the joint angles, the transform of every body part
//! relative to the torso and, as the thesis keeps them for perception,
//! relative to the head, where the cameras are. The same walk, as points
//! ([`Skeleton`]), is what the joint puppeteer (thesis §6.2.1) draws.

use crate::frames::{Frame, Point3};
use crate::humanoid::body_model::{BodyModel, CameraId, FrameId, JointId, LinkId};
use nalgebra::Isometry3;

/// The torso's frame, relative to which [`BodyPose`] places every part:
/// x forward, y left, z up, origin at the torso link's origin; metres.
#[derive(Clone, Copy, Default, Debug, PartialEq, Eq)]
pub struct Torso;
impl Frame for Torso {}

/// A rigid segment of one link, between two points it carries: where its
/// parent joint is, and one of its child joints or fixed frames.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bone {
    pub link: LinkId,
    /// The joint that turns the link (its parent joint); `None` on the root.
    pub joint: Option<JointId>,
    pub from: Point3<Torso>,
    pub to: Point3<Torso>,
}

/// Whole-body forward kinematics as points in the torso frame: a stick
/// figure of the body for one set of joint angles.
#[derive(Clone, Debug, PartialEq)]
pub struct Skeleton {
    /// Each joint's position (its child link's origin), in the model's joint order.
    pub joints: Vec<Point3<Torso>>,
    /// Each fixed frame's position, in the model's frame order.
    pub frames: Vec<Point3<Torso>>,
    /// Every link's segments longer than [`BONE_MIN_LENGTH_M`]; joints that
    /// share an origin (shoulder pitch and roll) give no segment between them.
    /// Cameras are left out: they are points on the head, not limbs.
    pub bones: Vec<Bone>,
}

/// Shorter segments are coincident joints, not bones, m.
pub const BONE_MIN_LENGTH_M: f64 = 1e-6;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    #[error("{got} joint angles for a model of {expected} joints")]
    WrongCount { expected: usize, got: usize },
    #[error("joint `{joint}`: angle {angle} is not finite")]
    NonFinite { joint: String, angle: f64 },
    #[error("unknown joint `{0}`")]
    UnknownJoint(String),
    #[error("joint `{joint}`: angle {angle} outside its limits [{min}, {max}]")]
    OutOfLimits { joint: String, angle: f64, min: f64, max: f64 },
}

/// One angle per joint of a model, in the model's joint order, rad.
#[derive(Clone, Debug, PartialEq)]
pub struct JointAngles {
    angles: Vec<f64>,
}

impl JointAngles {
    /// All joints at zero.
    pub fn zeros(model: &BodyModel) -> Self {
        Self { angles: vec![0.0; model.joints().len()] }
    }

    /// From angles in the model's joint order.
    pub fn from_vec(model: &BodyModel, angles: Vec<f64>) -> Result<Self, KinematicsError> {
        let expected = model.joints().len();
        if angles.len() != expected {
            return Err(KinematicsError::WrongCount { expected, got: angles.len() });
        }
        Ok(Self { angles })
    }

    /// Zero but for the named joints.
    pub fn from_named(model: &BodyModel, named: &[(&str, f64)]) -> Result<Self, KinematicsError> {
        let mut a = Self::zeros(model);
        for &(name, angle) in named {
            a.set(model, name, angle)?;
        }
        Ok(a)
    }

    pub fn set(&mut self, model: &BodyModel, name: &str, angle: f64) -> Result<(), KinematicsError> {
        let id = model.joint_id(name).ok_or_else(|| KinematicsError::UnknownJoint(name.to_string()))?;
        self.angles[id.index()] = angle;
        Ok(())
    }

    pub fn get(&self, joint: JointId) -> Option<f64> {
        self.angles.get(joint.index()).copied()
    }

    pub fn as_slice(&self) -> &[f64] {
        &self.angles
    }

    /// The same angles brought within each joint's limits (a measured
    /// angle may overshoot a little; zero is outside some limits).
    pub fn within_limits(&self, model: &BodyModel) -> Self {
        let angles = self.angles.iter().zip(model.joints()).map(|(a, j)| a.clamp(j.min, j.max)).collect();
        Self { angles }
    }

    /// The first joint outside its limits, as an error. Forward kinematics
    /// accepts such angles (a measured angle may overshoot a little); a
    /// command should be checked with this.
    pub fn check_limits(&self, model: &BodyModel) -> Result<(), KinematicsError> {
        for (j, &angle) in model.joints().iter().zip(&self.angles) {
            if !(j.min..=j.max).contains(&angle) {
                return Err(KinematicsError::OutOfLimits { joint: j.name.clone(), angle, min: j.min, max: j.max });
            }
        }
        Ok(())
    }
}

/// Every link's and fixed frame's transform for one set of joint angles.
/// A transform `a_in_b` maps coordinates in frame `a` to frame `b`.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyPose {
    links_in_torso: Vec<Isometry3<f64>>,
    frames_in_torso: Vec<Isometry3<f64>>,
    torso_in_head: Isometry3<f64>,
}

/// Forward kinematics: walks the joints from the torso outwards.
pub fn forward_kinematics(model: &BodyModel, angles: &JointAngles) -> Result<BodyPose, KinematicsError> {
    let joints = model.joints();
    if angles.angles.len() != joints.len() {
        return Err(KinematicsError::WrongCount { expected: joints.len(), got: angles.angles.len() });
    }
    let mut links_in_torso = vec![Isometry3::identity(); model.links().len()];
    for (j, &angle) in joints.iter().zip(&angles.angles) {
        if !angle.is_finite() {
            return Err(KinematicsError::NonFinite { joint: j.name.clone(), angle });
        }
        // The model orders joints so that the parent is already placed.
        links_in_torso[j.child.index()] = links_in_torso[j.parent.index()] * j.transform(angle);
    }
    let frames_in_torso = model.frames().iter().map(|f| links_in_torso[f.link.index()] * f.transform).collect();
    let torso_in_head = links_in_torso[model.head().index()].inverse();
    Ok(BodyPose { links_in_torso, frames_in_torso, torso_in_head })
}

impl BodyPose {
    pub fn link_in_torso(&self, link: LinkId) -> Option<Isometry3<f64>> {
        self.links_in_torso.get(link.index()).copied()
    }
    pub fn link_in_head(&self, link: LinkId) -> Option<Isometry3<f64>> {
        self.link_in_torso(link).map(|t| self.torso_in_head * t)
    }
    pub fn frame_in_torso(&self, frame: FrameId) -> Option<Isometry3<f64>> {
        self.frames_in_torso.get(frame.index()).copied()
    }
    pub fn frame_in_head(&self, frame: FrameId) -> Option<Isometry3<f64>> {
        self.frame_in_torso(frame).map(|t| self.torso_in_head * t)
    }
    /// All links relative to the torso, in the model's link order.
    pub fn links_in_torso(&self) -> &[Isometry3<f64>] {
        &self.links_in_torso
    }
    /// All links relative to the head, in the model's link order (the
    /// thesis' set of transformation matrices for perception).
    pub fn links_in_head(&self) -> Vec<Isometry3<f64>> {
        self.links_in_torso.iter().map(|t| self.torso_in_head * t).collect()
    }
    /// The torso in the head's frame.
    pub fn torso_in_head(&self) -> Isometry3<f64> {
        self.torso_in_head
    }

    /// A point given in `link`'s frame (m), in the torso frame.
    pub fn link_point(&self, link: LinkId, local: [f64; 3]) -> Option<Point3<Torso>> {
        self.link_in_torso(link).map(|t| torso_point(t * nalgebra::Point3::from(local)))
    }

    /// A point given in the fixed frame `frame` (m), in the torso frame: a sole's corner.
    pub fn frame_point(&self, frame: FrameId, local: [f64; 3]) -> Option<Point3<Torso>> {
        self.frame_in_torso(frame).map(|t| torso_point(t * nalgebra::Point3::from(local)))
    }

    /// The stick figure of this pose; `model` is the one the pose was computed with.
    pub fn skeleton(&self, model: &BodyModel) -> Skeleton {
        let origin = |link: LinkId| torso_point(self.links_in_torso[link.index()].translation.vector.into());
        let joints: Vec<Point3<Torso>> = model.joints().iter().map(|j| origin(j.child)).collect();
        let frames: Vec<Point3<Torso>> =
            self.frames_in_torso.iter().map(|t| torso_point(t.translation.vector.into())).collect();
        let cameras = [model.camera(CameraId::Top), model.camera(CameraId::Bottom)];
        let mut bones = Vec::new();
        for (l, _) in model.links().iter().enumerate() {
            let link = LinkId(l);
            let from = origin(link);
            let joint = model.parent_joint(link);
            let ends =
                model.joints().iter().enumerate().filter(|(_, j)| j.parent == link).map(|(i, _)| joints[i]).chain(
                    model
                        .frames()
                        .iter()
                        .enumerate()
                        .filter(|(i, f)| f.link == link && !cameras.contains(&FrameId(*i)))
                        .map(|(i, _)| frames[i]),
                );
            for to in ends {
                if from.distance(to) > BONE_MIN_LENGTH_M {
                    bones.push(Bone { link, joint, from, to });
                }
            }
        }
        Skeleton { joints, frames, bones }
    }
}

fn torso_point(p: nalgebra::Point3<f64>) -> Point3<Torso> {
    Point3::new(p.x, p.y, p.z)
}

/// Forward kinematics to the stick figure in one call.
pub fn skeleton(model: &BodyModel, angles: &JointAngles) -> Result<Skeleton, KinematicsError> {
    forward_kinematics(model, angles).map(|p| p.skeleton(model))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use std::f64::consts::FRAC_PI_2;

    fn close(a: Vector3<f64>, b: Vector3<f64>) -> bool {
        (a - b).norm() < 1e-12
    }

    fn pos(m: &BodyModel, p: &BodyPose, link: &str) -> Vector3<f64> {
        p.link_in_torso(m.link_id(link).unwrap()).unwrap().translation.vector
    }

    #[test]
    fn zero_angles_give_the_summed_offsets() {
        let m = BodyModel::builtin_nao();
        let p = forward_kinematics(&m, &JointAngles::zeros(&m)).unwrap();
        assert!(close(pos(&m, &p, "Head"), Vector3::new(0.0, 0.0, 0.1265)));
        // Shoulder (0, .098, .1) + upper arm (.105, .015, 0) + lower arm (.05595, 0, 0).
        assert!(close(pos(&m, &p, "LHand"), Vector3::new(0.16095, 0.113, 0.1)));
        assert!(close(pos(&m, &p, "RHand"), Vector3::new(0.16095, -0.113, 0.1)));
        // Hip (0, .05, -.085) + thigh .1 + tibia .1029.
        assert!(close(pos(&m, &p, "LFoot"), Vector3::new(0.0, 0.05, -0.2879)));
        let sole = p.frame_in_torso(m.frame_id("RSole").unwrap()).unwrap().translation.vector;
        assert!(close(sole, Vector3::new(0.0, -0.05, -0.33309)));
        let cam = p.frame_in_torso(m.camera(CameraId::Top)).unwrap().translation.vector;
        assert!(close(cam, Vector3::new(0.05871, 0.0, 0.1265 + 0.06364)));
        for t in p.links_in_torso() {
            assert!(t.rotation.angle() < 1e-12);
        }
    }

    #[test]
    fn head_yaw_90_deg_turns_the_camera_to_the_left() {
        let m = BodyModel::builtin_nao();
        let a = JointAngles::from_named(&m, &[("HeadYaw", FRAC_PI_2)]).unwrap();
        let p = forward_kinematics(&m, &a).unwrap();
        let cam = p.frame_in_torso(m.camera(CameraId::Top)).unwrap();
        assert!(close(cam.translation.vector, Vector3::new(0.0, 0.05871, 0.1265 + 0.06364)));
        let focal_axis = cam.rotation * Vector3::x();
        // Left, tilted down by the camera's 0.0209 rad.
        assert!(close(focal_axis, Vector3::new(0.0, 0.0209f64.cos(), -0.0209f64.sin())), "{focal_axis}");
    }

    #[test]
    fn camera_heights_match_hand_computed_values() {
        let m = BodyModel::builtin_nao();
        let sole = 0.085 + 0.1 + 0.1029 + 0.04519;
        let height = |a: &JointAngles, cam: CameraId| {
            let p = forward_kinematics(&m, a).unwrap();
            let c = p.frame_in_torso(m.camera(cam)).unwrap().translation.z;
            let s = p.frame_in_torso(m.frame_id("LSole").unwrap()).unwrap().translation.z;
            c - s
        };
        let zero = JointAngles::zeros(&m);
        assert!((height(&zero, CameraId::Top) - (sole + 0.1265 + 0.06364)).abs() < 1e-12);
        assert!((height(&zero, CameraId::Bottom) - (sole + 0.1265 + 0.01774)).abs() < 1e-12);
        // Head pitched down 0.5 rad: the camera swings forward and down about the neck.
        let th = 0.5f64;
        let pitched = JointAngles::from_named(&m, &[("HeadPitch", th)]).unwrap();
        let expected = sole + 0.1265 - 0.05871 * th.sin() + 0.06364 * th.cos();
        assert!((height(&pitched, CameraId::Top) - expected).abs() < 1e-12);
        // Crouched with an upright torso: each leg segment shortens by cos a.
        let a = 0.4f64;
        let crouch =
            JointAngles::from_named(&m, &[("LHipPitch", -a), ("LKneePitch", 2.0 * a), ("LAnklePitch", -a)]).unwrap();
        let expected = 0.085 + (0.1 + 0.1029) * a.cos() + 0.04519 + 0.1265 + 0.06364;
        assert!((height(&crouch, CameraId::Top) - expected).abs() < 1e-12);
    }

    #[test]
    fn transforms_relative_to_the_head_are_consistent() {
        let m = BodyModel::builtin_nao();
        let a = JointAngles::from_named(&m, &[("HeadYaw", 0.7), ("HeadPitch", -0.3), ("LKneePitch", 1.0)]).unwrap();
        let p = forward_kinematics(&m, &a).unwrap();
        let head = m.head();
        assert!(p.link_in_head(head).unwrap().translation.vector.norm() < 1e-12);
        assert!(p.link_in_head(head).unwrap().rotation.angle() < 1e-12);
        let torso = p.link_in_head(m.root()).unwrap();
        assert!((torso * p.link_in_torso(head).unwrap()).translation.vector.norm() < 1e-12);
        let cam_head = p.frame_in_head(m.camera(CameraId::Bottom)).unwrap();
        assert!(close(cam_head.translation.vector, Vector3::new(0.05071, 0.0, 0.01774)));
        assert_eq!(p.links_in_head().len(), m.links().len());
    }

    #[test]
    fn bad_angles_get_clear_errors() {
        let m = BodyModel::builtin_nao();
        let e = JointAngles::from_vec(&m, vec![0.0; 3]).unwrap_err();
        assert_eq!(e, KinematicsError::WrongCount { expected: 24, got: 3 });
        let a = JointAngles::from_named(&m, &[("HeadYaw", f64::NAN)]).unwrap();
        assert!(
            matches!(forward_kinematics(&m, &a), Err(KinematicsError::NonFinite { joint, .. }) if joint == "HeadYaw")
        );
        assert!(matches!(JointAngles::from_named(&m, &[("Tail", 0.0)]), Err(KinematicsError::UnknownJoint(_))));
        let a = JointAngles::from_named(&m, &[("HeadPitch", 0.6)]).unwrap();
        assert!(matches!(a.check_limits(&m), Err(KinematicsError::OutOfLimits { joint, .. }) if joint == "HeadPitch"));
        // LElbowRoll's range excludes zero, so zeros are not within limits either.
        let e = JointAngles::zeros(&m).check_limits(&m).unwrap_err();
        assert!(matches!(e, KinematicsError::OutOfLimits { joint, .. } if joint == "LElbowRoll"));
    }

    fn at(s: &Skeleton, m: &BodyModel, joint: &str) -> Vector3<f64> {
        let p = s.joints[m.joint_id(joint).unwrap().index()];
        Vector3::new(p.x, p.y, p.z)
    }

    fn frame_at(s: &Skeleton, m: &BodyModel, frame: &str) -> Vector3<f64> {
        let p = s.frames[m.frame_id(frame).unwrap().index()];
        Vector3::new(p.x, p.y, p.z)
    }

    #[test]
    fn the_zero_pose_skeleton_stands_on_the_models_offsets() {
        let m = BodyModel::builtin_nao();
        let s = skeleton(&m, &JointAngles::zeros(&m)).unwrap();
        assert_eq!((s.joints.len(), s.frames.len()), (m.joints().len(), m.frames().len()));
        assert!(close(at(&s, &m, "LShoulderPitch"), Vector3::new(0.0, 0.098, 0.1)));
        assert!(close(at(&s, &m, "LShoulderRoll"), at(&s, &m, "LShoulderPitch")));
        assert!(close(at(&s, &m, "RElbowYaw"), Vector3::new(0.105, -0.113, 0.1)));
        assert!(close(at(&s, &m, "LKneePitch"), Vector3::new(0.0, 0.05, -0.185)));
        assert!(close(frame_at(&s, &m, "LSole"), Vector3::new(0.0, 0.05, -0.33309)));
        // Torso to neck, shoulders and hips; per arm bicep, forearm, hand;
        // per leg thigh, tibia, foot; no bone to a camera.
        assert_eq!(s.bones.len(), 5 + 2 * 3 + 2 * 3);
        let root_bones = s.bones.iter().filter(|b| b.joint.is_none()).count();
        assert_eq!(root_bones, 5);
        let tibia = s.bones.iter().find(|b| b.joint == m.joint_id("RKneePitch")).unwrap();
        assert!((tibia.from.distance(tibia.to) - 0.1029).abs() < 1e-12);
        assert!(s.bones.iter().all(|b| b.link != m.head()));
    }

    #[test]
    fn shoulder_pitch_90_deg_swings_the_arm_from_forward_to_down() {
        let m = BodyModel::builtin_nao();
        let shoulder = Vector3::new(0.0, 0.098, 0.1);
        let zero = skeleton(&m, &JointAngles::zeros(&m)).unwrap();
        // Pitch 0: the arm points forward, the hand tip an arm's length in front.
        let reach = frame_at(&zero, &m, "LHandTip") - shoulder;
        let length = 0.105 + 0.05595 + 0.05775;
        assert!(close(reach, Vector3::new(length, 0.015, -0.01231)), "{reach}");
        // Pitch +90° (the axis is y): forward turns to down, the length kept.
        let a = JointAngles::from_named(&m, &[("LShoulderPitch", FRAC_PI_2)]).unwrap();
        let down = skeleton(&m, &a).unwrap();
        let reach = frame_at(&down, &m, "LHandTip") - shoulder;
        assert!((reach - Vector3::new(-0.01231, 0.015, -length)).norm() < 1e-9, "{reach}");
        assert!(close(at(&down, &m, "LShoulderPitch"), shoulder));
        // The other arm stays where it was.
        assert!(close(frame_at(&down, &m, "RHandTip"), frame_at(&zero, &m, "RHandTip")));
    }

    #[test]
    fn mirrored_angles_give_a_mirrored_body() {
        let m = BodyModel::builtin_nao();
        let mirror = |v: Vector3<f64>| Vector3::new(v.x, -v.y, v.z);
        // A mirrored joint turns the other way when its axis is the mirror
        // image (roll, yaw) and the same way when it is its negative (pitch).
        let mut a = JointAngles::zeros(&m);
        for (i, j) in m.joints().iter().enumerate() {
            let Some(r) = j.name.strip_prefix('L').and_then(|rest| m.joint_id(&format!("R{rest}"))) else { continue };
            let left = 0.1 + 0.05 * i as f64;
            let sign = if (m.joint(r).unwrap().axis.into_inner() - mirror(j.axis.into_inner())).norm() < 1e-9 {
                -1.0
            } else {
                1.0
            };
            a.set(&m, &j.name, left).unwrap();
            a.set(&m, &m.joint(r).unwrap().name.clone(), sign * left).unwrap();
        }
        let s = skeleton(&m, &a).unwrap();
        for j in m.joints().iter().filter(|j| j.name.starts_with('L')) {
            let right = format!("R{}", &j.name[1..]);
            assert!((at(&s, &m, &right) - mirror(at(&s, &m, &j.name))).norm() < 1e-12, "{}", j.name);
        }
        for (l, r) in [("LSole", "RSole"), ("LHandTip", "RHandTip")] {
            assert!((frame_at(&s, &m, r) - mirror(frame_at(&s, &m, l))).norm() < 1e-12, "{l}");
        }
        let corner = |f: &str, y: f64| {
            let p = forward_kinematics(&m, &a).unwrap().frame_point(m.frame_id(f).unwrap(), [0.1, y, 0.0]).unwrap();
            Vector3::new(p.x, p.y, p.z)
        };
        assert!((corner("RSole", -0.04) - mirror(corner("LSole", 0.04))).norm() < 1e-12);
    }
}
