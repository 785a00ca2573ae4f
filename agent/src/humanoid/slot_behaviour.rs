//! Slot behaviours (thesis §5.1.1.2 and §6.2.1): a movement as a sequence of
//! static body poses over time — "the positions of every motor of the robot
//! body for each movement pose". The joint puppeteer exports them and the
//! cursor's buttons trigger them (§6.2.4).
//!
//! A file (`assets/slot_behaviours/*.toml`) lists keyframes; each gives the
//! time to reach it from the one before and the angles of the joints it
//! moves (radians, by the body model's names). A joint a keyframe leaves
//! out holds where the previous keyframe put it. The executor interpolates
//! between keyframes with a smooth (cosine) profile, so each motor starts
//! and ends each segment at rest, and joint targets are clamped to the
//! body model's limits.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::humanoid::body_model::BodyModel;
use crate::humanoid::kinematics::JointAngles;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One pose of a slot behaviour.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keyframe {
    /// Time to move from the previous pose (or the start) to this one, s.
    pub duration_s: f64,
    /// Target angles, rad, by joint name.
    pub joints: BTreeMap<String, f64>,
}

/// A whole slot behaviour, as its file holds it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlotBehaviour {
    pub name: String,
    #[serde(rename = "keyframe")]
    pub keyframes: Vec<Keyframe>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SlotBehaviourError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("writing the slot behaviour: {0}")]
    Write(String),
}

impl SlotBehaviour {
    /// Parses a file and checks it against `model`: known joints, finite
    /// angles within the limits, positive durations.
    pub fn from_toml(text: &str, source_name: &str, model: &BodyModel) -> Result<Self, ConfigError> {
        let b: Self = parse_toml(text, source_name)?;
        b.validate(model).map_err(|m| invalid(source_name, m))?;
        Ok(b)
    }

    pub fn validate(&self, model: &BodyModel) -> Result<(), String> {
        if self.keyframes.is_empty() {
            return Err("a slot behaviour needs at least one keyframe".into());
        }
        for (k, frame) in self.keyframes.iter().enumerate() {
            if !(frame.duration_s.is_finite() && frame.duration_s > 0.0) {
                return Err(format!("keyframe {}: duration_s must be positive", k + 1));
            }
            for (name, &angle) in &frame.joints {
                let joint = model
                    .joint_id(name)
                    .and_then(|id| model.joint(id))
                    .ok_or_else(|| format!("keyframe {}: no joint {name:?} in the body model", k + 1))?;
                if !angle.is_finite() || angle < joint.min || angle > joint.max {
                    return Err(format!(
                        "keyframe {}: {name} = {angle} rad is outside [{}, {}]",
                        k + 1,
                        joint.min,
                        joint.max
                    ));
                }
            }
        }
        Ok(())
    }

    /// The file text: what the puppeteer exports.
    pub fn to_toml(&self) -> Result<String, SlotBehaviourError> {
        let body = toml::to_string(self).map_err(|e| SlotBehaviourError::Write(e.to_string()))?;
        Ok(format!(
            "# Slot behaviour \"{}\": keyframes, angles in radians (agent/src/slot_behaviour.rs).\n{body}",
            self.name
        ))
    }

    /// A behaviour from captured whole poses (the puppeteer's list), each
    /// with the time to reach it: the first keyframe names every joint,
    /// the later ones only the joints that moved (the rest hold).
    pub fn from_poses(name: &str, model: &BodyModel, poses: &[(f64, JointAngles)]) -> Self {
        let mut previous: Option<&JointAngles> = None;
        let keyframes = poses
            .iter()
            .map(|(duration_s, pose)| {
                let joints = model
                    .joints()
                    .iter()
                    .zip(pose.as_slice())
                    .enumerate()
                    .filter(|(i, (_, a))| previous.is_none_or(|p| p.as_slice().get(*i) != Some(*a)))
                    .map(|(_, (j, a))| (j.name.clone(), *a))
                    .collect();
                previous = Some(pose);
                Keyframe { duration_s: *duration_s, joints }
            })
            .collect();
        Self { name: name.to_string(), keyframes }
    }

    /// Time from the start to the last pose, s.
    pub fn duration_s(&self) -> f64 {
        self.keyframes.iter().map(|k| k.duration_s).sum()
    }

    /// Each keyframe as a whole pose: joints it leaves out hold the previous
    /// pose's angle, starting from `start`.
    pub fn poses(&self, model: &BodyModel, start: &JointAngles) -> Vec<JointAngles> {
        let mut current = start.clone();
        let mut out = Vec::with_capacity(self.keyframes.len());
        for frame in &self.keyframes {
            for (name, &angle) in &frame.joints {
                // Names and limits were checked when the file was read; a
                // model without the joint simply leaves it out.
                if let Some(joint) = model.joint_id(name).and_then(|id| model.joint(id)) {
                    let _ = current.set(model, name, angle.clamp(joint.min, joint.max));
                }
            }
            out.push(current.clone());
        }
        out
    }
}

/// A slot behaviour being played from a starting pose.
#[derive(Clone, Debug)]
pub struct SlotPlayer {
    model: BodyModel,
    start: JointAngles,
    poses: Vec<JointAngles>,
    /// Cumulative end time of each keyframe, s from the start.
    ends: Vec<f64>,
    started_at: f64,
}

/// What the executor asks of the joints this cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct SlotTargets {
    pub joints: JointAngles,
    /// Index of the keyframe being moved to.
    pub keyframe: usize,
    pub finished: bool,
}

/// Smooth step: zero speed at both ends of a segment.
fn ease(s: f64) -> f64 {
    0.5 - 0.5 * (std::f64::consts::PI * s.clamp(0.0, 1.0)).cos()
}

impl SlotPlayer {
    /// Starts `behaviour` at agent time `now` from the body's current angles.
    pub fn start(behaviour: &SlotBehaviour, model: &BodyModel, current: &JointAngles, now: f64) -> Self {
        let poses = behaviour.poses(model, current);
        let mut t = 0.0;
        let ends = behaviour
            .keyframes
            .iter()
            .map(|k| {
                t += k.duration_s;
                t
            })
            .collect();
        Self { model: model.clone(), start: current.clone(), poses, ends, started_at: now }
    }

    /// Joint targets at agent time `now`.
    pub fn targets(&self, now: f64) -> SlotTargets {
        let t = (now - self.started_at).max(0.0);
        let k = self.ends.iter().position(|&end| t < end);
        let Some(k) = k else {
            let last = self.poses.len() - 1;
            return SlotTargets { joints: self.poses[last].clone(), keyframe: last, finished: true };
        };
        let from = if k == 0 { &self.start } else { &self.poses[k - 1] };
        let to = &self.poses[k];
        let begin = if k == 0 { 0.0 } else { self.ends[k - 1] };
        let s = ease((t - begin) / (self.ends[k] - begin));
        let angles = from.as_slice().iter().zip(to.as_slice()).map(|(a, b)| a + (b - a) * s).collect();
        // Both poses come from the same model, so the count always matches.
        let joints = JointAngles::from_vec(&self.model, angles).unwrap_or_else(|_| to.clone());
        SlotTargets { joints, keyframe: k, finished: false }
    }

    /// Agent time when keyframe `k` is due, s.
    pub fn keyframe_time(&self, k: usize) -> Option<f64> {
        self.ends.get(k).map(|e| self.started_at + e)
    }

    pub fn pose(&self, k: usize) -> Option<&JointAngles> {
        self.poses.get(k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> BodyModel {
        BodyModel::builtin_nao()
    }

    fn kick() -> SlotBehaviour {
        SlotBehaviour::from_toml(BUILTIN_KICK_LEFT, "kick_left.toml", &model()).unwrap()
    }

    const BUILTIN_KICK_LEFT: &str = include_str!("../../../assets/slot_behaviours/kick_left.toml");

    #[test]
    fn both_kicks_read_and_mirror_each_other() {
        let m = model();
        let right = include_str!("../../../assets/slot_behaviours/kick_right.toml");
        let right = SlotBehaviour::from_toml(right, "kick_right.toml", &m).unwrap();
        let left = kick();
        assert_eq!(right.keyframes.len(), left.keyframes.len());
        assert_eq!(right.duration_s(), left.duration_s());
        let swing = |b: &SlotBehaviour, joint: &str| b.keyframes[3].joints[joint];
        assert_eq!(swing(&left, "LHipPitch"), swing(&right, "RHipPitch"));
    }

    #[test]
    fn a_behaviour_round_trips_through_its_file() {
        let b = kick();
        let text = b.to_toml().unwrap();
        let back = SlotBehaviour::from_toml(&text, "exported.toml", &model()).unwrap();
        assert_eq!(back, b);
    }

    #[test]
    fn the_player_passes_through_every_keyframe_and_holds_the_last() {
        let m = model();
        let b = kick();
        let start = JointAngles::zeros(&m);
        let player = SlotPlayer::start(&b, &m, &start, 10.0);
        for k in 0..b.keyframes.len() {
            let at = player.keyframe_time(k).unwrap();
            // Just before the keyframe's time the targets are at its pose (the ease ends at rest).
            let near = player.targets(at - 1e-6);
            for (got, want) in near.joints.as_slice().iter().zip(player.pose(k).unwrap().as_slice()) {
                assert!((got - want).abs() < 1e-6, "keyframe {k}: {got} against {want}");
            }
        }
        let end = player.targets(10.0 + b.duration_s() + 1.0);
        assert!(end.finished);
        assert_eq!(&end.joints, player.pose(b.keyframes.len() - 1).unwrap());
        // Half-way through the first segment, half-way between the poses.
        let half = player.targets(10.0 + b.keyframes[0].duration_s / 2.0);
        let j = m.joint_id(b.keyframes[0].joints.keys().next().unwrap()).unwrap();
        let want = b.keyframes[0].joints.values().next().unwrap() / 2.0;
        assert!((half.joints.get(j).unwrap() - want).abs() < 1e-9);
    }

    #[test]
    fn captured_poses_name_every_joint_first_then_only_what_moved() {
        let m = model();
        let first = JointAngles::from_named(&m, &[("HeadYaw", 0.25), ("LKneePitch", 1.0)]).unwrap().within_limits(&m);
        let mut second = first.clone();
        second.set(&m, "LKneePitch", 0.5).unwrap();
        let b = SlotBehaviour::from_poses("captured", &m, &[(1.0, first.clone()), (0.5, second.clone())]);
        assert_eq!(b.keyframes[0].joints.len(), m.joints().len());
        assert_eq!(b.keyframes[1].joints, BTreeMap::from([("LKneePitch".to_string(), 0.5)]));
        assert_eq!(b.poses(&m, &JointAngles::zeros(&m)), vec![first, second]);
        let back = SlotBehaviour::from_toml(&b.to_toml().unwrap(), "captured.toml", &m).unwrap();
        assert_eq!(back, b);
    }

    #[test]
    fn a_joint_left_out_holds_its_previous_angle() {
        let m = model();
        let b = SlotBehaviour {
            name: "t".into(),
            keyframes: vec![
                Keyframe { duration_s: 0.5, joints: BTreeMap::from([("HeadYaw".to_string(), 0.5)]) },
                Keyframe { duration_s: 0.5, joints: BTreeMap::from([("HeadPitch".to_string(), 0.2)]) },
            ],
        };
        let poses = b.poses(&m, &JointAngles::zeros(&m));
        let yaw = m.joint_id("HeadYaw").unwrap();
        assert_eq!(poses[1].get(yaw), Some(0.5));
    }

    #[test]
    fn unknown_joints_angles_out_of_limits_and_bad_durations_are_refused() {
        let m = model();
        let bad_joint = "name = \"x\"\n[[keyframe]]\nduration_s = 0.5\njoints = { Tail = 0.1 }\n";
        assert!(SlotBehaviour::from_toml(bad_joint, "x.toml", &m).unwrap_err().message.contains("Tail"));
        let too_far = "name = \"x\"\n[[keyframe]]\nduration_s = 0.5\njoints = { HeadYaw = 9.0 }\n";
        assert!(SlotBehaviour::from_toml(too_far, "x.toml", &m).unwrap_err().message.contains("outside"));
        let no_time = "name = \"x\"\n[[keyframe]]\nduration_s = 0.0\njoints = { HeadYaw = 0.1 }\n";
        assert!(SlotBehaviour::from_toml(no_time, "x.toml", &m).is_err());
        assert!(SlotBehaviour::from_toml("name = \"x\"\nkeyframe = []\n", "x.toml", &m).is_err());
    }
}
