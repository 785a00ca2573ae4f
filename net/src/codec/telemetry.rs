//! An MSL robot's telemetry, robot to basestation (kind 9; thesis §6.1.2):
//! its body block, compass, odometry, velocity and cursor state.

use touchline_agent::frames::Twist2;
use touchline_agent::msl::odometry_pose::OdometryPose;
use touchline_agent::remote::msl_telemetry::{CursorState, MAX_BATTERIES, MslTelemetry};

use super::body_block::{BODY_FLAG_CURSOR_ACTIVE, BODY_FLAG_DEADMAN, MAX_BODY_BLOCK_LEN, TELEMETRY_FLAGS_KNOWN};
use super::body_block::{read_body_block, write_body_block};
use super::frame::{DecodeError, HEADER_LEN, Kind, MAX_COUNT, MAX_DATAGRAM};
use super::wire::{F32, F64, Reader, U8, U32, Writer, bit};

/// robot, time, the body block, compass, yaw, odometry (3), velocity (3),
/// cursor flags, request, commands, commanded velocity (3).
const MAX_TELEMETRY_PAYLOAD: usize = U8 + F64 + MAX_BODY_BLOCK_LEN + 2 * F32 + 6 * F32 + U8 + 2 * U32 + 3 * F32;
const _: () = assert!(HEADER_LEN + MAX_TELEMETRY_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(MAX_BATTERIES <= MAX_COUNT);

/// Encodes an MSL robot's telemetry.
pub fn encode_msl_telemetry(t: &MslTelemetry, sent_unix_us: u64) -> Vec<u8> {
    let mut w = Writer::new(Kind::MslTelemetry, sent_unix_us);
    w.u8(t.robot);
    w.f64(t.time);
    let c = &t.cursor;
    let extra = bit(c.active, BODY_FLAG_CURSOR_ACTIVE) | bit(c.deadman, BODY_FLAG_DEADMAN);
    write_body_block(&mut w, &t.batteries, t.kicker, &t.grabber, c.applied, extra);
    w.f32(t.compass);
    w.f32(t.imu_yaw);
    w.f32(t.odometry.x);
    w.f32(t.odometry.y);
    w.f32(t.odometry.theta);
    w.f32(t.velocity.vx);
    w.f32(t.velocity.vy);
    w.f32(t.velocity.omega);
    w.u32(c.request);
    w.u32(c.commands);
    w.f32(c.commanded.vx);
    w.f32(c.commanded.vy);
    w.f32(c.commanded.omega);
    w.finish()
}

pub(super) fn read_msl_telemetry(r: &mut Reader<'_>) -> Result<MslTelemetry, DecodeError> {
    let robot = r.u8("robot")?;
    let time = r.f64("time")?;
    let body = read_body_block(r, TELEMETRY_FLAGS_KNOWN)?;
    let compass = r.f32("compass")?;
    let imu_yaw = r.f32("imu_yaw")?;
    let odometry = OdometryPose { x: r.f32("odometry")?, y: r.f32("odometry")?, theta: r.f32("odometry")? };
    let velocity = Twist2 { vx: r.f32("velocity")?, vy: r.f32("velocity")?, omega: r.f32("velocity")? };
    let request = r.u32("cursor.request")?;
    let commands = r.u32("cursor.commands")?;
    let commanded =
        Twist2 { vx: r.f32("cursor.commanded")?, vy: r.f32("cursor.commanded")?, omega: r.f32("cursor.commanded")? };
    Ok(MslTelemetry {
        robot,
        time,
        batteries: body.batteries,
        compass,
        imu_yaw,
        odometry,
        velocity,
        kicker: body.kicker,
        grabber: body.grabber,
        cursor: CursorState {
            active: body.flags & BODY_FLAG_CURSOR_ACTIVE != 0,
            deadman: body.flags & BODY_FLAG_DEADMAN != 0,
            request,
            commands,
            commanded,
            applied: body.applied,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::tests::{STAMP, sample_telemetry};
    use crate::codec::{Body, decode};
    use touchline_agent::messages::BatteryReading;

    #[test]
    fn telemetry_round_trips_and_refuses_bad_batteries() {
        let t = sample_telemetry();
        let bytes = encode_msl_telemetry(&t, STAMP);
        assert!(bytes.len() <= HEADER_LEN + MAX_TELEMETRY_PAYLOAD);
        // Every sample value is exact in f32.
        assert_eq!(decode(&bytes).unwrap().body, Body::MslTelemetry(t.clone()));
        let quiet =
            MslTelemetry { cursor: CursorState { applied: None, ..t.cursor }, batteries: Vec::new(), ..t.clone() };
        assert_eq!(decode(&encode_msl_telemetry(&quiet, 0)).unwrap().body, Body::MslTelemetry(quiet));
        let mut bad = t.clone();
        bad.batteries[0].charge = 1.5;
        assert_eq!(decode(&encode_msl_telemetry(&bad, 0)), Err(DecodeError::InvalidField("batteries")));
        let mut many = t;
        many.batteries = vec![BatteryReading { volts: 1.0, charge: 1.0 }; MAX_BATTERIES + 3];
        let Body::MslTelemetry(got) = decode(&encode_msl_telemetry(&many, 0)).unwrap().body else { panic!() };
        assert_eq!(got.batteries.len(), MAX_BATTERIES);
    }
}
