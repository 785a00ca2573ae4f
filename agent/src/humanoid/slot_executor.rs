//! The slot-behaviour executor on the robot (thesis §5.1.1.2, §6.2.1,
//! §6.2.4): plays a sequence of poses the station sent (the puppeteer's
//! "play") or a slot behaviour the robot knows by name (the cursor's
//! buttons: `kick_left`, `kick_right` from `assets/slot_behaviours/`),
//! through [`SlotPlayer`], from the body's current pose.
//!
//! A sequence on the wire names joints by their index in the body model
//! ([`SlotSequence`]); it becomes a [`SlotBehaviour`] here and is checked
//! against the model like a file: known joints, angles within the limits,
//! positive durations.

use crate::humanoid::body_model::BodyModel;
use crate::humanoid::kinematics::JointAngles;
use crate::humanoid::slot_behaviour::{Keyframe, SlotBehaviour, SlotPlayer, SlotTargets};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One pose of a sequence by joint index.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IndexedKeyframe {
    pub duration_s: f64,
    /// (joint index in the body model, angle in rad).
    pub joints: Vec<(u8, f64)>,
}

/// A slot behaviour as the station sends it: by name alone when the robot
/// knows it (no keyframes), or whole.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SlotSequence {
    pub name: String,
    pub keyframes: Vec<IndexedKeyframe>,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SlotError {
    #[error("no slot behaviour named {0:?} on this robot")]
    Unknown(String),
    #[error("joint index {0} is not in the body model")]
    JointIndex(u8),
    #[error("the body model has more than 256 joints")]
    TooManyJoints,
    #[error("{0}")]
    Invalid(String),
}

impl SlotSequence {
    /// The wire form of `b` (joint names to indices).
    pub fn from_behaviour(b: &SlotBehaviour, model: &BodyModel) -> Result<Self, SlotError> {
        let keyframes = b
            .keyframes
            .iter()
            .map(|k| {
                let joints = k
                    .joints
                    .iter()
                    .map(|(name, &a)| {
                        let id =
                            model.joint_id(name).ok_or_else(|| SlotError::Invalid(format!("no joint {name:?}")))?;
                        let i = u8::try_from(id.index()).map_err(|_| SlotError::TooManyJoints)?;
                        Ok((i, a))
                    })
                    .collect::<Result<Vec<_>, SlotError>>()?;
                Ok(IndexedKeyframe { duration_s: k.duration_s, joints })
            })
            .collect::<Result<Vec<_>, SlotError>>()?;
        Ok(Self { name: b.name.clone(), keyframes })
    }

    /// The behaviour it stands for, checked against `model`.
    pub fn to_behaviour(&self, model: &BodyModel) -> Result<SlotBehaviour, SlotError> {
        let keyframes = self
            .keyframes
            .iter()
            .map(|k| {
                let joints = k
                    .joints
                    .iter()
                    .map(|&(i, a)| {
                        let j = model.joints().get(usize::from(i)).ok_or(SlotError::JointIndex(i))?;
                        Ok((j.name.clone(), a))
                    })
                    .collect::<Result<BTreeMap<_, _>, SlotError>>()?;
                Ok(Keyframe { duration_s: k.duration_s, joints })
            })
            .collect::<Result<Vec<_>, SlotError>>()?;
        let b = SlotBehaviour { name: self.name.clone(), keyframes };
        b.validate(model).map_err(SlotError::Invalid)?;
        Ok(b)
    }
}

/// The slot behaviours a robot knows by name.
#[derive(Clone, Debug, Default)]
pub struct SlotLibrary {
    behaviours: Vec<SlotBehaviour>,
}

const BUILTIN_SLOTS: [(&str, &str); 2] = [
    ("assets/slot_behaviours/kick_left.toml", include_str!("../../../assets/slot_behaviours/kick_left.toml")),
    ("assets/slot_behaviours/kick_right.toml", include_str!("../../../assets/slot_behaviours/kick_right.toml")),
];

impl SlotLibrary {
    /// The built-in kicks, checked against `model`.
    pub fn builtin(model: &BodyModel) -> Result<Self, crate::config::ConfigError> {
        let behaviours = BUILTIN_SLOTS
            .iter()
            .map(|(name, text)| SlotBehaviour::from_toml(text, name, model))
            .collect::<Result<_, _>>()?;
        Ok(Self { behaviours })
    }

    pub fn get(&self, name: &str) -> Option<&SlotBehaviour> {
        self.behaviours.iter().find(|b| b.name == name)
    }

    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.behaviours.iter().map(|b| b.name.as_str())
    }
}

/// What the executor is playing.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SlotStatus {
    pub name: String,
    /// The keyframe being moved to (the last one once finished).
    pub keyframe: usize,
    pub keyframes: usize,
}

/// Plays one slot behaviour at a time.
#[derive(Clone, Debug)]
pub struct SlotExecutor {
    model: BodyModel,
    library: SlotLibrary,
    playing: Option<(String, usize, SlotPlayer)>,
    last: Option<SlotStatus>,
}

impl SlotExecutor {
    pub fn new(model: BodyModel, library: SlotLibrary) -> Self {
        Self { model, library, playing: None, last: None }
    }

    pub fn library(&self) -> &SlotLibrary {
        &self.library
    }

    /// Starts `sequence` (or the known behaviour it names) at `now` from
    /// `current`; a behaviour already playing is replaced.
    pub fn start(&mut self, sequence: &SlotSequence, current: &JointAngles, now: f64) -> Result<(), SlotError> {
        let b = if sequence.keyframes.is_empty() {
            self.library.get(&sequence.name).cloned().ok_or_else(|| SlotError::Unknown(sequence.name.clone()))?
        } else {
            sequence.to_behaviour(&self.model)?
        };
        let player = SlotPlayer::start(&b, &self.model, current, now);
        self.playing = Some((b.name.clone(), b.keyframes.len(), player));
        Ok(())
    }

    pub fn is_playing(&self) -> bool {
        self.playing.is_some()
    }

    /// Stops whatever plays (the operator took the joints back).
    pub fn stop(&mut self) {
        self.playing = None;
    }

    /// The joint targets at `now`, while something plays; once it has
    /// reached its last pose it is done and returns that pose one last time.
    pub fn cycle(&mut self, now: f64) -> Option<SlotTargets> {
        let (name, count, player) = self.playing.as_ref()?;
        let t = player.targets(now);
        self.last = Some(SlotStatus { name: name.clone(), keyframe: t.keyframe, keyframes: *count });
        if t.finished {
            self.playing = None;
        }
        Some(t)
    }

    /// The behaviour playing now, or the one that played last.
    pub fn status(&self) -> Option<&SlotStatus> {
        self.last.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn executor() -> (BodyModel, SlotExecutor) {
        let m = BodyModel::builtin_nao();
        let lib = SlotLibrary::builtin(&m).unwrap();
        (m.clone(), SlotExecutor::new(m, lib))
    }

    #[test]
    fn a_named_slot_plays_from_the_library_to_its_last_pose() {
        let (m, mut e) = executor();
        assert_eq!(e.library().names().collect::<Vec<_>>(), ["kick_left", "kick_right"]);
        let named = SlotSequence { name: "kick_right".into(), keyframes: vec![] };
        e.start(&named, &JointAngles::zeros(&m), 1.0).unwrap();
        let kick = e.library().get("kick_right").unwrap().clone();
        let mid = e.cycle(1.0 + kick.keyframes[0].duration_s + 0.01).unwrap();
        assert_eq!((mid.keyframe, mid.finished), (1, false));
        assert_eq!(e.status().unwrap().name, "kick_right");
        let end = e.cycle(1.0 + kick.duration_s() + 0.1).unwrap();
        assert!(end.finished);
        assert_eq!(e.status().unwrap().keyframe, kick.keyframes.len() - 1);
        assert!(e.cycle(5.0).is_none() && !e.is_playing());
        let unknown = SlotSequence { name: "dance".into(), keyframes: vec![] };
        assert_eq!(e.start(&unknown, &JointAngles::zeros(&m), 0.0), Err(SlotError::Unknown("dance".into())));
    }

    #[test]
    fn a_sent_sequence_round_trips_by_index_and_bad_ones_are_refused() {
        let (m, mut e) = executor();
        let kick = e.library().get("kick_left").unwrap().clone();
        let wire = SlotSequence::from_behaviour(&kick, &m).unwrap();
        assert_eq!(wire.to_behaviour(&m).unwrap(), kick);
        e.start(&wire, &JointAngles::zeros(&m), 0.0).unwrap();
        assert!(e.is_playing());
        let bad_index = SlotSequence {
            name: "x".into(),
            keyframes: vec![IndexedKeyframe { duration_s: 0.5, joints: vec![(200, 0.1)] }],
        };
        assert_eq!(e.start(&bad_index, &JointAngles::zeros(&m), 0.0), Err(SlotError::JointIndex(200)));
        let too_far = SlotSequence {
            name: "x".into(),
            keyframes: vec![IndexedKeyframe { duration_s: 0.5, joints: vec![(0, 9.0)] }],
        };
        assert!(
            matches!(e.start(&too_far, &JointAngles::zeros(&m), 0.0), Err(SlotError::Invalid(m)) if m.contains("outside"))
        );
        let no_time = SlotSequence {
            name: "x".into(),
            keyframes: vec![IndexedKeyframe { duration_s: 0.0, joints: vec![(0, 0.1)] }],
        };
        assert!(e.start(&no_time, &JointAngles::zeros(&m), 0.0).is_err());
        // The refused ones left the kick playing.
        assert_eq!(e.cycle(0.1).map(|t| t.keyframe), Some(0));
    }
}
