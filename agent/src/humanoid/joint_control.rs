//! Direct joint control, the robot's side of the joint puppeteer (thesis
//! §6.2.1): the station sets each motor's position angle and stiffness (0:
//! motor free, 1: full force), and a switch enables or disables all motors.
//! With the motors disabled the body is passive and the operator moves it
//! by hand ("puppet the robot"); enabling them fixes it in that pose.
//!
//! The robot trusts none of it: targets are clamped to the body model's
//! limits and stiffness to [0, 1] here, whatever the station sent, and a
//! non-finite value is ignored. A joint that is passive (motors disabled or
//! stiffness 0) keeps its target on its current angle, so that giving it
//! force again holds it where the hand left it instead of jerking it back.

use crate::humanoid::body_model::BodyModel;
use crate::humanoid::kinematics::JointAngles;
use serde::{Deserialize, Serialize};

/// One joint's setpoint from the station; a part left out keeps its value.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JointSetpoint {
    /// Position angle, rad.
    pub target: Option<f64>,
    /// 0 (free) to 1 (full force).
    pub stiffness: Option<f64>,
}

/// What a joint is told this cycle.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JointDrive {
    pub target: f64,
    pub stiffness: f64,
}

/// How much of a command was out of range (and clamped).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Clamped {
    pub targets: usize,
    pub stiffness: usize,
    /// Non-finite values, ignored.
    pub ignored: usize,
}

/// The puppeteer's state on the robot.
#[derive(Clone, Debug)]
pub struct JointControl {
    limits: Vec<(f64, f64)>,
    targets: Vec<f64>,
    stiffness: Vec<f64>,
    motors: bool,
}

impl JointControl {
    /// Motors enabled, every joint holding `current` at full stiffness.
    pub fn new(model: &BodyModel, current: &JointAngles) -> Self {
        let limits: Vec<(f64, f64)> = model.joints().iter().map(|j| (j.min, j.max)).collect();
        let targets = current.as_slice().iter().zip(&limits).map(|(a, (lo, hi))| a.clamp(*lo, *hi)).collect();
        Self { stiffness: vec![1.0; limits.len()], limits, targets, motors: true }
    }

    pub fn motors(&self) -> bool {
        self.motors
    }

    /// Takes the station's command: `setpoints` in body-model order (a
    /// shorter list leaves the rest alone, extra entries are ignored).
    pub fn apply(&mut self, motors: bool, setpoints: &[JointSetpoint]) -> Clamped {
        let mut clamped = Clamped::default();
        self.motors = motors;
        for (i, sp) in setpoints.iter().enumerate().take(self.limits.len()) {
            if let Some(t) = sp.target {
                let (lo, hi) = self.limits[i];
                if !t.is_finite() {
                    clamped.ignored += 1;
                } else {
                    clamped.targets += usize::from(!(lo..=hi).contains(&t));
                    self.targets[i] = t.clamp(lo, hi);
                }
            }
            if let Some(s) = sp.stiffness {
                if !s.is_finite() {
                    clamped.ignored += 1;
                } else {
                    clamped.stiffness += usize::from(!(0.0..=1.0).contains(&s));
                    self.stiffness[i] = s.clamp(0.0, 1.0);
                }
            }
        }
        clamped
    }

    /// Holds `pose` (within the limits): the end of a slot behaviour.
    pub fn hold(&mut self, pose: &JointAngles) {
        for ((t, a), (lo, hi)) in self.targets.iter_mut().zip(pose.as_slice()).zip(&self.limits) {
            *t = a.clamp(*lo, *hi);
        }
    }

    /// The stiffness a joint has now: 0 everywhere with the motors disabled.
    pub fn effective_stiffness(&self, joint: usize) -> f64 {
        if self.motors { self.stiffness.get(joint).copied().unwrap_or(0.0) } else { 0.0 }
    }

    /// This cycle's drive of every joint, given the body's `current` angles:
    /// passive joints' targets follow the hand.
    pub fn cycle(&mut self, current: &JointAngles) -> Vec<JointDrive> {
        let n = self.limits.len();
        (0..n)
            .map(|i| {
                let stiffness = self.effective_stiffness(i);
                if stiffness <= 0.0
                    && let Some(&a) = current.as_slice().get(i)
                {
                    let (lo, hi) = self.limits[i];
                    self.targets[i] = a.clamp(lo, hi);
                }
                JointDrive { target: self.targets[i], stiffness }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (BodyModel, JointControl) {
        let m = BodyModel::builtin_nao();
        let c = JointControl::new(&m, &JointAngles::zeros(&m));
        (m, c)
    }

    fn all(m: &BodyModel, sp: JointSetpoint) -> Vec<JointSetpoint> {
        vec![sp; m.joints().len()]
    }

    #[test]
    fn targets_are_clamped_to_the_limits_and_stiffness_to_0_1_at_the_robot() {
        let (m, mut c) = setup();
        let got = c.apply(true, &all(&m, JointSetpoint { target: Some(9.0), stiffness: Some(1.7) }));
        assert_eq!(got, Clamped { targets: m.joints().len(), stiffness: m.joints().len(), ignored: 0 });
        let drive = c.cycle(&JointAngles::zeros(&m));
        for (d, j) in drive.iter().zip(m.joints()) {
            assert_eq!((d.target, d.stiffness), (j.max, 1.0), "{}", j.name);
        }
        c.apply(true, &all(&m, JointSetpoint { target: Some(-9.0), stiffness: Some(-0.5) }));
        // Stiffness clamped to 0: passive, so the target follows the body (at 0, within the limits).
        let drive = c.cycle(&JointAngles::zeros(&m));
        for (d, j) in drive.iter().zip(m.joints()) {
            assert_eq!((d.target, d.stiffness), (0.0_f64.clamp(j.min, j.max), 0.0), "{}", j.name);
        }
        c.apply(true, &all(&m, JointSetpoint { target: Some(-9.0), stiffness: Some(0.5) }));
        let drive = c.cycle(&JointAngles::zeros(&m));
        for (d, j) in drive.iter().zip(m.joints()) {
            assert_eq!((d.target, d.stiffness), (j.min, 0.5));
        }
        // Non-finite values are ignored, not applied.
        let got = c.apply(true, &all(&m, JointSetpoint { target: Some(f64::NAN), stiffness: Some(f64::INFINITY) }));
        assert_eq!(got.ignored, 2 * m.joints().len());
        assert!(c.cycle(&JointAngles::zeros(&m)).iter().all(|d| d.stiffness == 0.5));
    }

    #[test]
    fn motors_disabled_make_every_joint_passive_and_enabling_holds_the_pushed_pose() {
        let (m, mut c) = setup();
        let yaw = m.joint_id("HeadYaw").unwrap().index();
        let mut sp = vec![JointSetpoint::default(); m.joints().len()];
        sp[yaw] = JointSetpoint { target: Some(0.5), stiffness: Some(0.8) };
        c.apply(false, &sp);
        let mut pushed = JointAngles::zeros(&m);
        pushed.set(&m, "HeadYaw", -0.3).unwrap();
        let drive = c.cycle(&pushed);
        assert!(drive.iter().all(|d| d.stiffness == 0.0));
        assert_eq!(drive[yaw].target, -0.3, "a passive joint's target follows the hand");
        // Motors on, no new target: it holds where it was pushed, at its stiffness.
        c.apply(true, &[]);
        let drive = c.cycle(&pushed);
        assert_eq!((drive[yaw].target, drive[yaw].stiffness), (-0.3, 0.8));
        assert_eq!(drive[0..yaw].iter().chain(&drive[yaw + 1..]).map(|d| d.stiffness).sum::<f64>(), 23.0);
    }

    #[test]
    fn a_joint_left_out_keeps_its_setpoint() {
        let (m, mut c) = setup();
        c.apply(true, &[JointSetpoint { target: Some(0.4), stiffness: None }]);
        c.apply(true, &[JointSetpoint { target: None, stiffness: Some(0.3) }]);
        let d = c.cycle(&JointAngles::zeros(&m))[0];
        assert_eq!((d.target, d.stiffness), (0.4, 0.3));
        assert_eq!(c.effective_stiffness(99), 0.0);
    }
}
