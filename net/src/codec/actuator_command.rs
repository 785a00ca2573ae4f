//! An [`ActuatorCommand`], agent to body on the local RTDB (kind 3).

use touchline_agent::frames::Twist2;
use touchline_agent::messages::ActuatorCommand;

use super::cursor::CALIBRATE_NONE;
use super::frame::{DecodeError, Kind};
use super::wire::{F32, F64, Reader, U8, U64, Writer, bit, calibration_code, calibration_from_code};
use super::wire::{grabber_code, grabber_from_code};

/// robot, frame time, velocity (3), kick speed, elevation and power, flags,
/// localization heading, grabber mode, calibration, cursor stamp.
pub(super) const ACTUATOR_COMMAND_PAYLOAD: usize = U8 + F64 + 3 * F32 + 3 * F32 + U8 + F32 + 2 * U8 + U64;

const COMMAND_FLAG_DRIBBLER: u8 = 1 << 0;
/// The command carries the localization heading for the IMU.
const COMMAND_FLAG_LOCALIZATION_HEADING: u8 = 1 << 1;
/// The command is the dead-man stop: the body cuts its motors.
const COMMAND_FLAG_HALT: u8 = 1 << 2;
const COMMAND_FLAGS_KNOWN: u8 = COMMAND_FLAG_DRIBBLER | COMMAND_FLAG_LOCALIZATION_HEADING | COMMAND_FLAG_HALT;
/// "No grabber mode" in an actuator command: the dribbler flag decides.
const NO_GRABBER: u8 = 0xFF;

/// Encodes an actuator command.
pub fn encode_actuator_command(c: &ActuatorCommand, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::ActuatorCommand, sent_unix_us);
    w.u8(c.robot);
    w.f64(c.frame_time);
    w.f32(c.velocity.vx);
    w.f32(c.velocity.vy);
    w.f32(c.velocity.omega);
    w.f32_raw(c.kick_speed);
    w.f32_raw(c.kick_elevation);
    w.f32_raw(c.kick_power);
    w.u8(bit(c.dribbler, COMMAND_FLAG_DRIBBLER)
        | bit(c.localization_heading.is_some(), COMMAND_FLAG_LOCALIZATION_HEADING)
        | bit(c.halt, COMMAND_FLAG_HALT));
    w.f32(c.localization_heading.unwrap_or(0.0));
    w.u8(c.grabber.map_or(NO_GRABBER, grabber_code));
    w.u8(c.grabber_calibrate.map_or(CALIBRATE_NONE, calibration_code));
    w.u64(c.cursor_stamp_unix_us);
    w.finish()
}

pub(super) fn read_actuator_command(r: &mut Reader<'_>) -> Result<ActuatorCommand, DecodeError> {
    let robot = r.u8("robot")?;
    let frame_time = r.f64("frame_time")?;
    let velocity = Twist2 { vx: r.f32("velocity")?, vy: r.f32("velocity")?, omega: r.f32("velocity")? };
    let kick_speed = r.f32_raw("kick_speed")?;
    let kick_elevation = r.f32_raw("kick_elevation")?;
    let kick_power = r.f32_raw("kick_power")?;
    let flags = r.flags("flags", COMMAND_FLAGS_KNOWN)?;
    let heading = r.f32("localization_heading")?;
    let grabber = match r.u8("grabber")? {
        NO_GRABBER => None,
        code => Some(grabber_from_code(code).ok_or(DecodeError::InvalidField("grabber"))?),
    };
    let grabber_calibrate = match r.u8("grabber_calibrate")? {
        CALIBRATE_NONE => None,
        code => Some(calibration_from_code(code).ok_or(DecodeError::InvalidField("grabber_calibrate"))?),
    };
    let cursor_stamp_unix_us = r.u64("cursor_stamp")?;
    Ok(ActuatorCommand {
        grabber,
        grabber_calibrate,
        cursor_stamp_unix_us,
        robot,
        frame_time,
        velocity,
        kick_speed,
        dribbler: flags & COMMAND_FLAG_DRIBBLER != 0,
        kick_elevation,
        kick_power,
        localization_heading: (flags & COMMAND_FLAG_LOCALIZATION_HEADING != 0).then_some(heading),
        halt: flags & COMMAND_FLAG_HALT != 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::tests::{STAMP, close, close_twist, sample_actuator_command};
    use crate::codec::{Body, decode};

    #[test]
    fn actuator_command_round_trips() {
        let c = sample_actuator_command();
        let d = decode(&encode_actuator_command(&c, STAMP)).unwrap();
        assert_eq!(d.sent_unix_us, STAMP);
        let Body::ActuatorCommand(got) = d.body else { panic!("wrong kind") };
        assert_eq!(
            (got.robot, got.frame_time, got.kick_speed, got.dribbler),
            (c.robot, c.frame_time, c.kick_speed, c.dribbler)
        );
        assert!(close_twist(got.velocity, c.velocity));
        assert_eq!(got.kick_elevation, c.kick_elevation);
        assert_eq!(got.kick_power, c.kick_power);
        assert!(close(got.localization_heading.unwrap(), c.localization_heading.unwrap()));
        assert_eq!(
            (got.grabber, got.grabber_calibrate, got.cursor_stamp_unix_us, got.halt),
            (c.grabber, c.grabber_calibrate, c.cursor_stamp_unix_us, true)
        );
        let none =
            ActuatorCommand { localization_heading: None, grabber: None, grabber_calibrate: None, halt: false, ..c };
        let Body::ActuatorCommand(got) = decode(&encode_actuator_command(&none, STAMP)).unwrap().body else { panic!() };
        assert_eq!((got.localization_heading, got.grabber, got.grabber_calibrate, got.halt), (None, None, None, false));
    }
}
