//! LoLA's frames in the humanoid agent's terms, and back: the joint angles
//! of the agent's body model (thesis §5.1.1.1, the NAO's kinematic chain)
//! and the IMU's angles from a sensor frame; a LoLA actuator frame from the
//! agent's joint drives.
//!
//! The NAO has 26 joints and LoLA 25: one motor turns both hip yaw-pitch
//! joints, so the model's RHipYawPitch reads LHipYawPitch's angle, and its
//! drive is not sent (LHipYawPitch's is). Joints LoLA has and the model
//! lacks (the hands) hold where they are measured, at the stiffness the
//! caller gives them.

use crate::lola::indices::{JOINTS, Joint};
use crate::lola::{LolaActuators, LolaSensors};
use touchline_agent::humanoid::body_model::BodyModel;
use touchline_agent::humanoid::camera_pose::ImuAngles;
use touchline_agent::humanoid::joint_control::JointDrive;
use touchline_agent::humanoid::kinematics::JointAngles;

/// The model joint LoLA does not have: it follows [`Joint::LHipYawPitch`].
pub const COUPLED_JOINT: &str = "RHipYawPitch";

/// What the agent senses of its body in one LoLA frame.
#[derive(Clone, Debug, PartialEq)]
pub struct LolaSenses {
    pub joints: JointAngles,
    pub imu: ImuAngles,
    /// State of charge, 0…1.
    pub battery: f32,
    /// kg on the left and right foot (sum of each foot's four sensors).
    pub foot_load_kg: [f32; 2],
    /// The chest button is pressed.
    pub chest_button: bool,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LolaBodyError {
    #[error("the body model's joint {0} has no LoLA counterpart")]
    UnknownJoint(String),
    #[error("joint drives for {got} joints; the body model has {want}")]
    DriveCount { got: usize, want: usize },
    #[error("a non-finite {what} for joint {joint}")]
    NotFinite { what: &'static str, joint: String },
}

/// Where each of the model's joints is in LoLA's arrays, in model order.
#[derive(Clone, Debug, PartialEq)]
pub struct LolaJointMap {
    /// `None`: the coupled joint, which is not sent.
    slots: Vec<Option<Joint>>,
    /// The model's index of LoLA's LHipYawPitch, which the coupled joint reads.
    coupled_source: Option<usize>,
}

impl LolaJointMap {
    /// The map of `model`; every model joint must be a LoLA joint or the coupled one.
    pub fn new(model: &BodyModel) -> Result<Self, LolaBodyError> {
        let slots = model
            .joints()
            .iter()
            .map(|j| match Joint::ALL.iter().find(|l| l.name() == j.name) {
                Some(&l) => Ok(Some(l)),
                None if j.name == COUPLED_JOINT => Ok(None),
                None => Err(LolaBodyError::UnknownJoint(j.name.clone())),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let coupled_source = slots.iter().position(|s| *s == Some(Joint::LHipYawPitch));
        Ok(Self { slots, coupled_source })
    }

    /// Each model joint's LoLA joint, model order; `None` for the coupled one.
    pub fn slots(&self) -> &[Option<Joint>] {
        &self.slots
    }

    /// The agent's senses from one sensor frame (already checked finite by the decoder).
    pub fn senses(&self, model: &BodyModel, s: &LolaSensors) -> LolaSenses {
        let coupled = self.coupled_source.and_then(|i| self.slots[i]).map(|j| s.position[j.index()]);
        let angles = self
            .slots
            .iter()
            .map(|slot| f64::from(slot.map(|j| s.position[j.index()]).or(coupled).unwrap_or(0.0)))
            .collect();
        let joints = JointAngles::from_vec(model, angles).expect("one angle per model joint");
        let foot = |range: std::ops::Range<usize>| s.fsr[range].iter().sum::<f32>();
        LolaSenses {
            joints,
            imu: ImuAngles { roll: f64::from(s.angles[0]), pitch: f64::from(s.angles[1]) },
            battery: s.battery.charge,
            foot_load_kg: [foot(0..4), foot(4..8)],
            chest_button: s.touch[crate::lola::Touch::ChestButton.index()] > 0.5,
        }
    }

    /// The actuator frame of `drives` (one per model joint, model order);
    /// LoLA's joints the model lacks hold at `measured` with `other_stiffness`.
    pub fn actuators(
        &self,
        model: &BodyModel,
        drives: &[JointDrive],
        measured: &LolaSensors,
        other_stiffness: f32,
    ) -> Result<LolaActuators, LolaBodyError> {
        if drives.len() != self.slots.len() {
            return Err(LolaBodyError::DriveCount { got: drives.len(), want: self.slots.len() });
        }
        let mut a = LolaActuators::default();
        let mut driven = [false; JOINTS];
        for ((slot, drive), joint) in self.slots.iter().zip(drives).zip(model.joints()) {
            let Some(j) = slot else { continue };
            let bad = |what| LolaBodyError::NotFinite { what, joint: joint.name.clone() };
            if !drive.target.is_finite() {
                return Err(bad("target"));
            }
            if !drive.stiffness.is_finite() {
                return Err(bad("stiffness"));
            }
            a.position[j.index()] = drive.target as f32;
            a.stiffness[j.index()] = drive.stiffness.clamp(0.0, 1.0) as f32;
            driven[j.index()] = true;
        }
        let other = if other_stiffness.is_finite() { other_stiffness.clamp(0.0, 1.0) } else { 0.0 };
        for j in Joint::ALL.iter().filter(|j| !driven[j.index()]) {
            a.position[j.index()] = measured.position[j.index()];
            a.stiffness[j.index()] = other;
        }
        Ok(a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> LolaSensors {
        let mut s = LolaSensors::default();
        for j in Joint::ALL {
            // Each joint's angle tells which it is.
            s.position[j.index()] = 0.01 * j.index() as f32;
        }
        s.angles = [0.05, -0.1];
        s.fsr = [0.5, 0.5, 0.5, 0.5, 1.0, 1.0, 1.0, 1.0];
        s.battery.charge = 0.8;
        s.touch[crate::lola::Touch::ChestButton.index()] = 1.0;
        s
    }

    #[test]
    fn every_model_joint_reads_its_own_lola_angle_and_the_coupled_one_follows_lhipyawpitch() {
        let model = BodyModel::builtin_nao();
        let map = LolaJointMap::new(&model).unwrap();
        let senses = map.senses(&model, &frame());
        for joint in model.joints() {
            let id = model.joint_id(&joint.name).unwrap();
            let want = match Joint::ALL.iter().find(|l| l.name() == joint.name) {
                Some(l) => 0.01 * l.index() as f32,
                None => 0.01 * Joint::LHipYawPitch.index() as f32,
            };
            assert_eq!(senses.joints.get(id), Some(f64::from(want)), "{}", joint.name);
        }
        assert_eq!((senses.imu.roll, senses.imu.pitch), (f64::from(0.05f32), f64::from(-0.1f32)));
        assert_eq!(senses.foot_load_kg, [2.0, 4.0]);
        assert!(senses.chest_button && senses.battery == 0.8);
    }

    #[test]
    fn drives_land_in_lola_order_and_the_hands_hold_where_they_are() {
        let model = BodyModel::builtin_nao();
        let map = LolaJointMap::new(&model).unwrap();
        let drives: Vec<JointDrive> = (0..model.joints().len())
            .map(|i| JointDrive { target: 0.1 * i as f64, stiffness: if i % 2 == 0 { 0.7 } else { 1.5 } })
            .collect();
        let measured = frame();
        let a = map.actuators(&model, &drives, &measured, 0.2).unwrap();
        for (i, joint) in model.joints().iter().enumerate() {
            let Some(l) = Joint::ALL.iter().find(|l| l.name() == joint.name) else { continue };
            assert_eq!(a.position[l.index()], (0.1 * i as f64) as f32, "{}", joint.name);
            // Stiffness is clamped to 0…1.
            assert_eq!(a.stiffness[l.index()], if i % 2 == 0 { 0.7 } else { 1.0 });
        }
        for hand in [Joint::LHand, Joint::RHand] {
            assert_eq!((a.position[hand.index()], a.stiffness[hand.index()]), (measured.position[hand.index()], 0.2));
        }
        // LHipYawPitch is driven by its own drive, not the coupled joint's.
        let l = model.joint_id("LHipYawPitch").unwrap().index();
        assert_eq!(a.position[Joint::LHipYawPitch.index()], (0.1 * l as f64) as f32);
    }

    #[test]
    fn a_bad_drive_is_refused_never_sent() {
        let model = BodyModel::builtin_nao();
        let map = LolaJointMap::new(&model).unwrap();
        let n = model.joints().len();
        let mut drives = vec![JointDrive { target: 0.0, stiffness: 0.5 }; n];
        assert_eq!(
            map.actuators(&model, &drives[..n - 1], &frame(), 0.0),
            Err(LolaBodyError::DriveCount { got: n - 1, want: n })
        );
        drives[3].target = f64::NAN;
        assert!(matches!(
            map.actuators(&model, &drives, &frame(), 0.0),
            Err(LolaBodyError::NotFinite { what: "target", .. })
        ));
    }
}
