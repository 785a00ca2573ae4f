//! LoLA's frames as the humanoid agent's body frames, both ways and on both
//! sides of the socket (issue 21):
//!
//! - the agent's side: a [`LolaSensors`] frame as a [`HumanoidSensorFrame`]
//!   (no camera frames and no odometry travel over LoLA; the fall comes from
//!   the IMU's angles), and a [`HumanoidCommand`] as a [`LolaActuators`]
//!   frame;
//! - the simulator's side, which speaks LoLA to the agent: the served
//!   body's frame as LoLA would send it, and LoLA's actuators as the body's
//!   command.
//!
//! LoLA moves joints only; it has no walk engine. A walk request therefore
//! stands (the legs hold where they are measured) until a walk engine that
//! writes leg positions is built; the gaze, the puppeteer's and slot
//! behaviours' joints, and the safe state go through.

use crate::lola::body::LolaJointMap;
use crate::lola::indices::{JOINTS, Joint, Touch};
use crate::lola::{LolaActuators, LolaSensors};
use touchline_agent::frames::Twist2;
use touchline_agent::humanoid::body_model::BodyModel;
use touchline_agent::humanoid::humanoid_io::{HumanoidCommand, HumanoidSensorFrame, JointReading, TOUCH_SENSORS};
use touchline_agent::humanoid::joint_control::JointDrive;
use touchline_agent::worldstate::{RobotId, TeamColour};

/// The agent's frame of LoLA frame `s` at body time `time`. The robot
/// counts as fallen once the torso's roll or pitch passes `fallen_angle`, rad.
pub fn frame_from_lola(
    map: &LolaJointMap,
    model: &BodyModel,
    (robot, team): (RobotId, TeamColour),
    time: f64,
    s: &LolaSensors,
    fallen_angle: f64,
) -> HumanoidSensorFrame {
    let senses = map.senses(model, s);
    let joints = senses
        .joints
        .as_slice()
        .iter()
        .zip(map.slots())
        .map(|(&position, slot)| {
            let i = slot.unwrap_or(Joint::LHipYawPitch).index();
            JointReading { position, stiffness: s.stiffness[i], current: s.current[i], temperature: s.temperature[i] }
        })
        .collect();
    let touch = (0..TOUCH_SENSORS).filter(|&i| s.touch[i] > 0.5).fold(0u16, |bits, i| bits | 1 << i);
    let fallen = senses.imu.roll.abs() > fallen_angle || senses.imu.pitch.abs() > fallen_angle;
    HumanoidSensorFrame {
        robot,
        team,
        time,
        joints,
        accelerometer: s.accelerometer,
        gyroscope: s.gyroscope,
        imu: senses.imu,
        fsr: s.fsr,
        battery: s.battery.charge.clamp(0.0, 1.0),
        sonar: s.sonar,
        touch,
        fallen,
        penalised: false,
        odometry: Twist2::ZERO,
        cursor_applied: None,
        vision: Vec::new(),
    }
}

/// The LoLA frame of the agent's `command`, the body measured at `measured`.
/// Soft: LoLA's safe state at `safe_stiffness`. Joints: as driven. Otherwise
/// the head to its targets and every other joint held where it is, at
/// `hold_stiffness`.
pub fn lola_from_command(
    map: &LolaJointMap,
    model: &BodyModel,
    command: &HumanoidCommand,
    measured: &LolaSensors,
    (safe_stiffness, hold_stiffness): (f32, f32),
) -> LolaActuators {
    if command.soft {
        return LolaActuators::safe(Some(measured), safe_stiffness);
    }
    let drives: Vec<JointDrive> = match &command.joints {
        Some(d) => d.clone(),
        None => model
            .joints()
            .iter()
            .zip(map.slots())
            .map(|(j, slot)| {
                let i = slot.unwrap_or(Joint::LHipYawPitch).index();
                let target = match j.name.as_str() {
                    "HeadYaw" => command.head[0],
                    "HeadPitch" => command.head[1],
                    _ => f64::from(measured.position[i]),
                };
                JointDrive { target: target.clamp(j.min, j.max), stiffness: f64::from(hold_stiffness) }
            })
            .collect(),
    };
    map.actuators(model, &drives, measured, hold_stiffness)
        .unwrap_or_else(|_| LolaActuators::safe(Some(measured), safe_stiffness))
}

/// The simulated body's frame as LoLA would send it.
pub fn lola_from_frame(map: &LolaJointMap, f: &HumanoidSensorFrame) -> LolaSensors {
    let mut s = LolaSensors::default();
    for (reading, slot) in f.joints.iter().zip(map.slots()) {
        let Some(j) = slot else { continue };
        let i = j.index();
        s.position[i] = reading.position as f32;
        s.stiffness[i] = reading.stiffness;
        s.current[i] = reading.current;
        s.temperature[i] = reading.temperature;
    }
    s.accelerometer = f.accelerometer;
    s.gyroscope = f.gyroscope;
    s.angles = [f.imu.roll as f32, f.imu.pitch as f32];
    s.fsr = f.fsr;
    s.battery.charge = f.battery;
    s.battery.temperature_c = 30.0;
    s.battery.current_a = -1.0;
    s.sonar = f.sonar;
    for (i, t) in s.touch.iter_mut().enumerate() {
        *t = if f.touch & (1 << i) != 0 { 1.0 } else { 0.0 };
    }
    s.robot_config.body_version = "6.0.0".into();
    s.robot_config.head_version = "6.0.0".into();
    s.robot_config.body_id = format!("SIMULATED-BODY-{}", f.robot);
    s.robot_config.head_id = format!("SIMULATED-HEAD-{}", f.robot);
    // The chest button's index is part of the touch order above.
    debug_assert_eq!(Touch::ChestButton.index(), 0);
    s
}

/// LoLA's actuator frame as the simulated body's command: every model
/// joint driven as LoLA was told (the coupled hip yaw-pitch follows its
/// motor), standing; every joint at stiffness 0 is the soft safe state.
pub fn command_from_lola(map: &LolaJointMap, robot: RobotId, a: &LolaActuators) -> HumanoidCommand {
    let joints = map
        .slots()
        .iter()
        .map(|slot| {
            let i = slot.unwrap_or(Joint::LHipYawPitch).index();
            JointDrive { target: f64::from(a.position[i]), stiffness: f64::from(a.stiffness[i]) }
        })
        .collect();
    // Every joint limp is LoLA's safe state: the body's own soft state.
    if a.stiffness.iter().all(|s| *s == 0.0) {
        return HumanoidCommand::safe(robot);
    }
    HumanoidCommand { robot, joints: Some(joints), ..HumanoidCommand::default() }
}

const _: () = assert!(JOINTS == 25);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_survives_lola_both_ways_and_a_command_drives_the_head_and_holds_the_rest() {
        let model = BodyModel::builtin_nao();
        let map = LolaJointMap::new(&model).unwrap();
        let n = model.joints().len();
        let mut f = HumanoidSensorFrame {
            robot: 3,
            joints: (0..n)
                .map(|i| JointReading { position: 0.01 * i as f64, stiffness: 0.5, current: 0.1, temperature: 30.0 })
                .collect(),
            battery: 0.5,
            fsr: [1.0; 8],
            touch: 1,
            ..HumanoidSensorFrame::default()
        };
        // The coupled joint reads its motor's angle on the way back.
        let lhyp = model.joint_id("LHipYawPitch").unwrap().index();
        let rhyp = model.joint_id("RHipYawPitch").unwrap().index();
        f.joints[rhyp].position = f.joints[lhyp].position;
        let lola = lola_from_frame(&map, &f);
        let back = frame_from_lola(&map, &model, (3, TeamColour::Cyan), 1.0, &lola, 0.8);
        for (a, b) in f.joints.iter().zip(&back.joints) {
            assert!((a.position - b.position).abs() < 1e-6 && a.stiffness == b.stiffness);
        }
        assert_eq!((back.touch, back.battery, back.fallen), (1, 0.5, false));
        let mut fallen = lola.clone();
        fallen.angles = [1.2, 0.0];
        assert!(frame_from_lola(&map, &model, (3, TeamColour::Cyan), 1.0, &fallen, 0.8).fallen);

        let gaze = HumanoidCommand { robot: 3, head: [0.4, 0.1], ..HumanoidCommand::default() };
        let a = lola_from_command(&map, &model, &gaze, &lola, (0.0, 0.8));
        assert!((a.position[Joint::HeadYaw.index()] - 0.4).abs() < 1e-6);
        let knee = Joint::LKneePitch.index();
        assert_eq!((a.position[knee], a.stiffness[knee]), (lola.position[knee], 0.8));
        let soft = lola_from_command(&map, &model, &HumanoidCommand::safe(3), &lola, (0.0, 0.8));
        assert!(soft.stiffness.iter().all(|s| *s == 0.0));
        let driven = command_from_lola(&map, 3, &a);
        let drives = driven.joints.unwrap();
        assert_eq!(drives.len(), n);
        assert!((drives[model.joint_id("HeadYaw").unwrap().index()].target - 0.4).abs() < 1e-6);
        assert_eq!(drives[rhyp], drives[lhyp]);
        assert!(command_from_lola(&map, 3, &soft).soft, "limp everywhere is the safe state");
    }
}
