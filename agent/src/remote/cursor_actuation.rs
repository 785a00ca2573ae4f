//! Actuation under the cursor (thesis §6.1.2): the Cursor role's output
//! turned into the body's command, in place of the robot's own. The
//! operator's velocity (already clamped by the role) goes to the wheels as
//! it is, a strike becomes a kick of the role's speed for its power (the
//! role fires it only with the barrier active), and the grabber's mode and
//! a calibration go to the body as they came. Only what the body needs
//! from the agent itself is kept: the IMU's heading feedback.

use crate::frames::Twist2;
use crate::messages::ActuatorCommand;
use crate::remote::cursor::{CursorOutput, CursorParams, Strike};
use crate::remote::grabber::{GrabberCalibration, GrabberMode};

/// What came with the newest cursor command besides the role's part.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CursorBody {
    pub grabber: GrabberMode,
    /// A calibration not yet passed to the body.
    pub calibrate: Option<GrabberCalibration>,
    /// The station's stamp on the newest command, µs since the UNIX epoch.
    pub stamp_unix_us: u64,
}

/// The body's command under the cursor; `own` is the command the robot's
/// own cycle made, of which only the heading feedback is kept.
pub fn cursor_actuate(
    own: &ActuatorCommand,
    out: &CursorOutput,
    body: &CursorBody,
    p: &CursorParams,
) -> ActuatorCommand {
    let kick_speed = match out.strike {
        Some(Strike::Kick { power }) => p.kick_speed * power.clamp(0.0, 1.0),
        Some(Strike::Pass { power }) => p.pass_speed * power.clamp(0.0, 1.0),
        None => 0.0,
    };
    ActuatorCommand {
        robot: own.robot,
        frame_time: own.frame_time,
        // A walk has no wheel velocity: a wheeled body stands.
        velocity: out.motion.twist().unwrap_or(Twist2::ZERO),
        kick_speed: kick_speed as f32,
        dribbler: matches!(body.grabber, GrabberMode::Grab | GrabberMode::Hold),
        kick_elevation: 0.0,
        kick_power: 0.0,
        localization_heading: own.localization_heading,
        grabber: Some(body.grabber),
        grabber_calibrate: body.calibrate,
        cursor_stamp_unix_us: body.stamp_unix_us,
        halt: out.deadman,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::remote::cursor::CursorMotion;

    #[test]
    fn the_cursor_replaces_the_robots_own_motion_and_kicks_only_what_the_role_fires() {
        let p = CursorParams::builtin();
        let own = ActuatorCommand {
            robot: 3,
            frame_time: 7.0,
            velocity: Twist2 { vx: 2.0, vy: 0.0, omega: 1.0 },
            kick_speed: 8.0,
            kick_power: 30.0,
            localization_heading: Some(0.5),
            ..Default::default()
        };
        let out = CursorOutput {
            motion: CursorMotion::Wheels { vx: 0.25, vy: -0.5, omega: 0.0 },
            strike: None,
            slot: None,
            deadman: false,
        };
        let body =
            CursorBody { grabber: GrabberMode::Hold, calibrate: Some(GrabberCalibration::High), stamp_unix_us: 42 };
        let c = cursor_actuate(&own, &out, &body, &p);
        assert_eq!(c.velocity, Twist2 { vx: 0.25, vy: -0.5, omega: 0.0 });
        assert_eq!((c.kick_speed, c.kick_power), (0.0, 0.0));
        assert_eq!((c.robot, c.frame_time, c.localization_heading), (3, 7.0, Some(0.5)));
        assert_eq!(
            (c.grabber, c.grabber_calibrate, c.cursor_stamp_unix_us),
            (Some(GrabberMode::Hold), body.calibrate, 42)
        );
        assert!(c.dribbler);
        let pass = CursorOutput { strike: Some(Strike::Pass { power: 0.5 }), ..out.clone() };
        assert_eq!(f64::from(cursor_actuate(&own, &pass, &body, &p).kick_speed), p.pass_speed * 0.5);
        let walk = CursorOutput { motion: CursorMotion::Walk { x: 1.0, y: 0.0, theta: 0.0, step_hz: 2.0 }, ..out };
        let off = CursorBody { grabber: GrabberMode::Off, ..body };
        let c = cursor_actuate(&own, &walk, &off, &p);
        assert_eq!(c.velocity, Twist2::ZERO);
        assert!(!c.dribbler);
    }
}
