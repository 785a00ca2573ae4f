//! The operator's cursor, basestation to one robot (kind 8; thesis
//! §6.1.2): motion, strike, slot and the grabber's mode and calibration.

use touchline_agent::remote::cursor::{CursorCommand, CursorMotion, MAX_SLOT_NAME, Strike};
use touchline_agent::remote::grabber::{GrabberCalibration, GrabberMode};
use touchline_agent::worldstate::RobotId;

use super::frame::{DecodeError, EncodeError, HEADER_LEN, Kind, MAX_COUNT, MAX_DATAGRAM};
use super::wire::grabber_from_code;
use super::wire::{F32, Reader, U8, U32, Writer, calibration_code, calibration_from_code, grabber_code};

/// robot, motion tag and four values, strike tag and power, slot length
/// and bytes, request, grabber mode, calibration.
const MAX_CURSOR_PAYLOAD: usize = U8 + U8 + 4 * F32 + U8 + F32 + U8 + MAX_SLOT_NAME + U32 + U8 + U8;
const _: () = assert!(HEADER_LEN + MAX_CURSOR_PAYLOAD <= MAX_DATAGRAM);
const _: () = assert!(MAX_SLOT_NAME <= MAX_COUNT);

/// The operator's cursor as the basestation sends it to one robot (thesis
/// §6.1.2): the motion, strike and slot of the Cursor role, and the
/// grabber's mode and calibration, which go to the body as they are. The
/// station repeats it at a steady rate while the operator drives; the
/// robot's dead-man stop takes over when it stops coming.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CursorRequest {
    /// The robot it is meant for (never [`ALL_ROBOTS`](super::ALL_ROBOTS): a cursor drives one robot).
    pub robot: RobotId,
    pub command: CursorCommand,
    pub grabber: GrabberMode,
    /// Take the arms' present raw positions as their low or high position.
    pub calibrate: Option<GrabberCalibration>,
}

const MOTION_WHEELS: u8 = 0;
const MOTION_WALK: u8 = 1;
const STRIKE_NONE: u8 = 0;
const STRIKE_KICK: u8 = 1;
const STRIKE_PASS: u8 = 2;
pub(super) const CALIBRATE_NONE: u8 = 0;

/// Encodes a cursor request; a slot name that is empty or longer than
/// [`MAX_SLOT_NAME`] bytes is refused rather than cut.
pub fn encode_cursor(c: &CursorRequest, sent_unix_us: u64) -> Result<Vec<u8>, EncodeError> {
    let slot = c.command.slot.as_deref().unwrap_or("");
    if c.command.slot.is_some() && (slot.is_empty() || slot.len() > MAX_SLOT_NAME) {
        return Err(EncodeError::SlotName { len: slot.len() });
    }
    let mut w = Writer::new(Kind::Cursor, sent_unix_us);
    w.u8(c.robot);
    match c.command.motion {
        CursorMotion::Wheels { vx, vy, omega } => {
            w.u8(MOTION_WHEELS);
            w.f32(vx);
            w.f32(vy);
            w.f32(omega);
        }
        CursorMotion::Walk { x, y, theta, step_hz } => {
            w.u8(MOTION_WALK);
            w.f32(x);
            w.f32(y);
            w.f32(theta);
            w.f32(step_hz);
        }
    }
    match c.command.strike {
        None => w.u8(STRIKE_NONE),
        Some(Strike::Kick { power }) => {
            w.u8(STRIKE_KICK);
            w.f32(power);
        }
        Some(Strike::Pass { power }) => {
            w.u8(STRIKE_PASS);
            w.f32(power);
        }
    }
    // Length-prefixed UTF-8; length 0 is "no slot".
    w.count(slot.len());
    for &b in slot.as_bytes() {
        w.u8(b);
    }
    w.u32(c.command.request);
    w.u8(grabber_code(c.grabber));
    w.u8(c.calibrate.map_or(CALIBRATE_NONE, calibration_code));
    Ok(w.finish())
}

pub(super) fn read_cursor(r: &mut Reader<'_>) -> Result<CursorRequest, DecodeError> {
    let robot = r.u8("cursor.robot")?;
    let motion = match r.u8("cursor.motion")? {
        MOTION_WHEELS => CursorMotion::Wheels {
            vx: r.f32("cursor.motion")?,
            vy: r.f32("cursor.motion")?,
            omega: r.f32("cursor.motion")?,
        },
        MOTION_WALK => CursorMotion::Walk {
            x: r.f32("cursor.motion")?,
            y: r.f32("cursor.motion")?,
            theta: r.f32("cursor.motion")?,
            step_hz: r.f32("cursor.motion")?,
        },
        _ => return Err(DecodeError::InvalidField("cursor.motion")),
    };
    let power = |r: &mut Reader<'_>| {
        let p = r.f32("cursor.strike")?;
        if (0.0..=1.0).contains(&p) { Ok(p) } else { Err(DecodeError::InvalidField("cursor.strike")) }
    };
    let strike = match r.u8("cursor.strike")? {
        STRIKE_NONE => None,
        STRIKE_KICK => Some(Strike::Kick { power: power(r)? }),
        STRIKE_PASS => Some(Strike::Pass { power: power(r)? }),
        _ => return Err(DecodeError::InvalidField("cursor.strike")),
    };
    let len = r.count("cursor.slot", MAX_SLOT_NAME)?;
    let mut name = Vec::with_capacity(len);
    for _ in 0..len {
        name.push(r.u8("cursor.slot")?);
    }
    let slot = match len {
        0 => None,
        _ => Some(String::from_utf8(name).map_err(|_| DecodeError::InvalidField("cursor.slot"))?),
    };
    let request = r.u32("cursor.request")?;
    let grabber = grabber_from_code(r.u8("cursor.grabber")?).ok_or(DecodeError::InvalidField("cursor.grabber"))?;
    let calibrate = match r.u8("cursor.calibrate")? {
        CALIBRATE_NONE => None,
        code => Some(calibration_from_code(code).ok_or(DecodeError::InvalidField("cursor.calibrate"))?),
    };
    Ok(CursorRequest { robot, command: CursorCommand { motion, strike, slot, request }, grabber, calibrate })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::tests::{STAMP, sample_cursor};
    use crate::codec::{Body, decode};

    #[test]
    fn cursor_requests_round_trip_in_every_form() {
        let walk = CursorMotion::Walk { x: 0.5, y: -0.25, theta: 1.0, step_hz: 2.0 };
        let mut forms = vec![sample_cursor()];
        for (motion, strike, slot, grabber, calibrate) in [
            (CursorMotion::STOP, None, None, GrabberMode::Off, None),
            (walk, Some(Strike::Kick { power: 1.0 }), Some("kick_left".to_string()), GrabberMode::Grab, None),
            (walk, None, Some("é".repeat(MAX_SLOT_NAME / 2)), GrabberMode::Release, Some(GrabberCalibration::Low)),
        ] {
            forms.push(CursorRequest {
                robot: 1,
                command: CursorCommand { motion, strike, slot, request: 0 },
                grabber,
                calibrate,
            });
        }
        for c in forms {
            let bytes = encode_cursor(&c, STAMP).unwrap();
            assert!(bytes.len() <= HEADER_LEN + MAX_CURSOR_PAYLOAD);
            let d = decode(&bytes).unwrap();
            assert_eq!(d.sent_unix_us, STAMP);
            // Every sample value is exact in f32.
            assert_eq!(d.body, Body::Cursor(c));
        }
    }

    #[test]
    fn a_cursor_request_with_a_bad_slot_power_or_code_is_refused() {
        let mut c = sample_cursor();
        c.command.slot = Some("s".repeat(MAX_SLOT_NAME + 1));
        assert_eq!(encode_cursor(&c, 0), Err(EncodeError::SlotName { len: MAX_SLOT_NAME + 1 }));
        c.command.slot = Some(String::new());
        assert_eq!(encode_cursor(&c, 0), Err(EncodeError::SlotName { len: 0 }));
        // Offsets in the sample's payload: robot, motion tag, three f32, strike tag, power.
        const MOTION: usize = HEADER_LEN + U8;
        const STRIKE: usize = MOTION + U8 + 3 * F32;
        const POWER: usize = STRIKE + U8;
        const GRABBER: usize = POWER + F32 + U8 + U32;
        let good = encode_cursor(&sample_cursor(), 0).unwrap();
        let mut b = good.clone();
        b[MOTION] = 2;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("cursor.motion")));
        let mut b = good.clone();
        b[STRIKE] = 3;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("cursor.strike")));
        for bad in [1.5f32, -0.1, f32::NAN] {
            let mut b = good.clone();
            b[POWER..POWER + F32].copy_from_slice(&bad.to_le_bytes());
            assert_eq!(decode(&b), Err(DecodeError::InvalidField("cursor.strike")));
        }
        let mut b = good.clone();
        b[GRABBER] = 4;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("cursor.grabber")));
        let mut b = good.clone();
        b[GRABBER + 1] = 3;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("cursor.calibrate")));
        // A slot name that is not UTF-8, or longer than the cap.
        let mut c = sample_cursor();
        c.command.slot = Some("ab".into());
        let mut b = encode_cursor(&c, 0).unwrap();
        let slot = POWER + F32;
        b[slot + 1] = 0xFF;
        assert_eq!(decode(&b), Err(DecodeError::InvalidField("cursor.slot")));
        b[slot] = (MAX_SLOT_NAME + 1) as u8;
        assert!(matches!(decode(&b), Err(DecodeError::TooMany { field: "cursor.slot", .. })));
    }
}
