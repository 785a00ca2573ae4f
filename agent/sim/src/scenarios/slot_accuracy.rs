//! How closely a slot behaviour played on the simulated NAO reaches its
//! poses (thesis §6.2.1: the puppeteer exports poses "in the format used
//! on the slot behaviors", and the robot must then take them): the
//! behaviour is sent to a hosted robot's remote as the station would,
//! played through its body's joint servos, and at each keyframe's time
//! every joint's measured angle is compared with the keyframe's pose.

use crate::matches::spl_match::{SplKit, SplMatchError, SplRobot, Untimed};
use crate::sensors::humanoid_vision::VisionScene;
use serde::Serialize;
use touchline_agent::frames::Pose2;
use touchline_agent::humanoid::humanoid_remote::{JointsCommand, RemoteError};
use touchline_agent::humanoid::kinematics::JointAngles;
use touchline_agent::humanoid::projection::CameraCalibration;
use touchline_agent::humanoid::slot_behaviour::SlotBehaviour;
use touchline_agent::humanoid::slot_executor::{SlotError, SlotSequence};
use touchline_agent::math::rng::SimRng;

/// The figure: the worst joint error at each keyframe's time, degrees.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SlotAccuracy {
    pub name: String,
    pub keyframes: usize,
    pub per_keyframe_deg: Vec<f64>,
    pub worst_deg: f64,
    /// The joint and keyframe (1-based) of the worst error.
    pub worst_joint: String,
    pub worst_keyframe: usize,
    pub dt_s: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SlotAccuracyError {
    #[error(transparent)]
    Robot(#[from] SplMatchError),
    #[error(transparent)]
    Remote(#[from] RemoteError),
    #[error(transparent)]
    Slot(#[from] SlotError),
}

/// Plays `behaviour` on a simulated robot standing at `start` (set by hand
/// with the motors off, then fixed), stepping `dt_s`, and measures it.
pub fn slot_accuracy(
    kit: &SplKit,
    behaviour: &SlotBehaviour,
    start: &JointAngles,
    dt_s: f64,
) -> Result<SlotAccuracy, SlotAccuracyError> {
    let model = &kit.model;
    let pose = Pose2::new(-1.0, 0.0, 0.0);
    let hidden = [CameraCalibration::default(); 2];
    let mut r = SplRobot::new(kit, 1, pose, pose, hidden, kit.nominal.clone(), SimRng::seeded(7))?;
    let scene = VisionScene::new(&kit.profile, &kit.vision);
    let names: Vec<String> = model.joints().iter().map(|j| j.name.clone()).collect();
    // The puppeteer: motors off, the body put in its start pose by hand, motors on.
    let mut t = 0.0;
    let off = JointsCommand { connected: true, motors: false, joints: Vec::new() };
    r.remote.joints_command(t, &off, r.body.joints());
    for (name, &a) in names.iter().zip(start.as_slice()) {
        let _ = r.body.push_joint(name, a);
    }
    r.step(t, dt_s, &scene, false, &[], &mut Untimed);
    t += dt_s;
    let on = JointsCommand { motors: true, ..off };
    r.remote.joints_command(t, &on, r.body.joints());
    let sequence = SlotSequence::from_behaviour(behaviour, model)?;
    let from = r.body.joints().clone();
    r.remote.slot_play(t, 1, &sequence, &from)?;
    let poses = behaviour.poses(model, &from);
    let mut due = Vec::new();
    let mut at = t;
    for k in &behaviour.keyframes {
        at += k.duration_s;
        due.push(at);
    }
    let mut per_keyframe_deg = Vec::with_capacity(poses.len());
    let (mut worst_deg, mut worst_joint, mut worst_keyframe) = (0.0_f64, String::new(), 0);
    for (k, (&when, want)) in due.iter().zip(&poses).enumerate() {
        // Step until the body's time reaches the keyframe's, repeating the
        // puppeteer's command as the station does.
        while t + dt_s <= when + 1e-9 {
            r.remote.joints_command(t, &on, r.body.joints());
            r.step(t, dt_s, &scene, false, &[], &mut Untimed);
            t += dt_s;
        }
        let mut worst_here = 0.0_f64;
        for ((name, got), want) in names.iter().zip(r.body.joints().as_slice()).zip(want.as_slice()) {
            let e = (got - want).abs().to_degrees();
            if e > worst_deg {
                (worst_deg, worst_joint, worst_keyframe) = (e, name.clone(), k + 1);
            }
            worst_here = worst_here.max(e);
        }
        per_keyframe_deg.push(worst_here);
    }
    Ok(SlotAccuracy {
        name: behaviour.name.clone(),
        keyframes: poses.len(),
        per_keyframe_deg,
        worst_deg,
        worst_joint,
        worst_keyframe,
        dt_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;
    use touchline_agent::humanoid::body_model::BodyModel;

    fn kit() -> SplKit {
        SplKit::builtin(Arc::new(crate::fixtures::spl()))
    }

    /// Poses as an operator captures them: joints moved by hand, a second each.
    fn captured(m: &BodyModel) -> Vec<(f64, JointAngles)> {
        let named: [&[(&str, f64)]; 3] = [
            &[("LShoulderPitch", 0.5), ("LShoulderRoll", 0.3), ("HeadYaw", -0.4)],
            &[("LShoulderPitch", -1.2), ("LElbowRoll", -1.0), ("RKneePitch", 0.8), ("RHipPitch", -0.4)],
            &[("LShoulderPitch", 1.4), ("RKneePitch", 0.2), ("HeadPitch", 0.3)],
        ];
        named.iter().map(|n| (1.0, JointAngles::from_named(m, n).unwrap().within_limits(m))).collect()
    }

    #[test]
    fn an_exported_pose_file_round_trips_and_plays_to_each_keyframe_within_a_degree() {
        let kit = kit();
        let m = &kit.model;
        let poses = captured(m);
        let b = SlotBehaviour::from_poses("captured", m, &poses);
        let text = b.to_toml().unwrap();
        let back = SlotBehaviour::from_toml(&text, "captured.toml", m).unwrap();
        assert_eq!(back, b);
        let start = JointAngles::from_named(m, &[("RShoulderPitch", 0.6)]).unwrap().within_limits(m);
        let a = slot_accuracy(&kit, &back, &start, 0.01).unwrap();
        assert_eq!(a.keyframes, 3);
        assert!(a.worst_deg < 1.0, "{a:?}");
        eprintln!("captured poses played: {a:?}");
        // The measure can fail: a keyframe too fast for the servos misses its pose.
        let mut rushed = back.clone();
        rushed.keyframes[1].duration_s = 0.1;
        let a = slot_accuracy(&kit, &rushed, &start, 0.01).unwrap();
        assert!(a.worst_deg > 1.0 && a.worst_keyframe == 2, "{a:?}");
        eprintln!("keyframe 2 rushed to 0.1 s: {a:?}");
    }

    #[test]
    fn the_built_in_kicks_reach_every_pose_within_a_degree() {
        let kit = kit();
        for name in ["kick_left", "kick_right"] {
            let kick = kit.slots.get(name).unwrap().clone();
            let a = slot_accuracy(&kit, &kick, &JointAngles::zeros(&kit.model), 0.01).unwrap();
            assert_eq!(a.per_keyframe_deg.len(), kick.keyframes.len());
            // Their timing suits the servos' speed, so every pose is reached on time.
            assert!(a.worst_deg < 1.0, "{name}: {a:?}");
            eprintln!("{name}: {a:?}");
        }
    }
}
