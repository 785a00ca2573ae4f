//! Stage 12, actuation: the behaviour's motion turned into the body's
//! command, in the robot frame and within the league's limits. A robot that
//! is switched off stands still.

use crate::frames::{Pose2, Twist2};
use crate::league::RobotLimits;
use crate::messages::ActuatorCommand;
use crate::play::behaviours::Motion;
use crate::worldstate::RobotId;

pub fn actuate(
    robot: RobotId,
    frame_time: f64,
    pose: Pose2,
    motion: &Motion,
    limits: &RobotLimits,
    running: bool,
    kick_limit: f64,
) -> ActuatorCommand {
    if !running {
        return ActuatorCommand { robot, frame_time, ..Default::default() };
    }
    let v = pose.vec_to_robot(motion.velocity.clamped(limits.max_speed));
    ActuatorCommand {
        robot,
        frame_time,
        velocity: Twist2 {
            vx: v.x,
            vy: v.y,
            omega: motion.omega.clamp(-limits.max_angular_speed, limits.max_angular_speed),
        },
        kick_speed: motion.kick_speed.clamp(0.0, kick_limit) as f32,
        kick_power: motion.kick_power.max(0.0) as f32,
        dribbler: motion.dribbler,
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frames::Vec2;
    use crate::league::tests::msl;

    #[test]
    fn field_velocity_becomes_robot_frame_and_is_limited() {
        let limits = msl().robot;
        let motion = Motion { velocity: Vec2::new(0.0, 10.0), omega: 100.0, ..Default::default() };
        // Facing +y: a field +y velocity is straight ahead.
        let cmd = actuate(2, 0.0, Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_2), &motion, &limits, true, 8.0);
        assert!((cmd.velocity.vx - limits.max_speed).abs() < 1e-9 && cmd.velocity.vy.abs() < 1e-9);
        assert_eq!(cmd.velocity.omega, limits.max_angular_speed);
        let off = actuate(2, 0.0, Pose2::default(), &motion, &limits, false, 8.0);
        assert_eq!(off.velocity, Twist2::ZERO);
    }
}
