//! The body's hardware block that a sensor frame and an MSL telemetry
//! message both carry: batteries, kicker, grabber and the applied cursor.

use touchline_agent::messages::{BatteryReading, CursorApplied, KickerReading};
use touchline_agent::remote::grabber::{ArmReading, GrabberReading};
use touchline_agent::remote::msl_telemetry::MAX_BATTERIES;

use super::frame::DecodeError;
use super::wire::{F32, Reader, U8, U16, U64, Writer, bit, grabber_code, grabber_from_code};

/// The body's hardware: battery count and batteries, kicker volts, flags,
/// grabber mode, two arms (raw, low, high), an applied cursor stamp pair.
pub(super) const MAX_BODY_BLOCK_LEN: usize = U8 + MAX_BATTERIES * 2 * F32 + F32 + U8 + U8 + 2 * 3 * U16 + 2 * U64;

const BODY_FLAG_KICKER_READY: u8 = 1 << 0;
const BODY_FLAG_BARRIER: u8 = 1 << 1;
const BODY_FLAG_CURSOR_APPLIED: u8 = 1 << 2;
pub(super) const BODY_FLAG_CURSOR_ACTIVE: u8 = 1 << 3;
pub(super) const BODY_FLAG_DEADMAN: u8 = 1 << 4;
pub(super) const SENSOR_BODY_FLAGS_KNOWN: u8 = BODY_FLAG_KICKER_READY | BODY_FLAG_BARRIER | BODY_FLAG_CURSOR_APPLIED;
pub(super) const TELEMETRY_FLAGS_KNOWN: u8 = SENSOR_BODY_FLAGS_KNOWN | BODY_FLAG_CURSOR_ACTIVE | BODY_FLAG_DEADMAN;

/// The body's hardware, as a sensor frame and a telemetry message carry
/// it; batteries beyond [`MAX_BATTERIES`] stay home. `extra_flags` are the
/// telemetry's own.
pub(super) fn write_body_block(
    w: &mut Writer,
    batteries: &[BatteryReading],
    kicker: KickerReading,
    grabber: &GrabberReading,
    applied: Option<CursorApplied>,
    extra_flags: u8,
) {
    let batteries = &batteries[..batteries.len().min(MAX_BATTERIES)];
    w.count(batteries.len());
    for b in batteries {
        w.f32_raw(b.volts);
        w.f32_raw(b.charge);
    }
    w.f32_raw(kicker.volts);
    w.u8(bit(kicker.ready, BODY_FLAG_KICKER_READY)
        | bit(grabber.barrier, BODY_FLAG_BARRIER)
        | bit(applied.is_some(), BODY_FLAG_CURSOR_APPLIED)
        | extra_flags);
    w.u8(grabber_code(grabber.mode));
    // Raw counts, as the grabber's microcontroller reads them.
    for a in &grabber.arms {
        w.u16(counts(a.raw));
        w.u16(counts(a.low));
        w.u16(counts(a.high));
    }
    if let Some(a) = applied {
        w.u64(a.stamp_unix_us);
        w.u64(a.at_unix_us);
    }
}

/// A raw arm position as a whole count (saturating; NaN is 0).
fn counts(v: f32) -> u16 {
    v.round() as u16
}

/// What [`write_body_block`] wrote, and its flags.
pub(super) struct BodyBlock {
    pub(super) batteries: Vec<BatteryReading>,
    pub(super) kicker: KickerReading,
    pub(super) grabber: GrabberReading,
    pub(super) applied: Option<CursorApplied>,
    pub(super) flags: u8,
}

pub(super) fn read_body_block(r: &mut Reader<'_>, known_flags: u8) -> Result<BodyBlock, DecodeError> {
    let count = r.count("batteries", MAX_BATTERIES)?;
    let mut batteries = Vec::with_capacity(count);
    for _ in 0..count {
        let (volts, charge) = (r.f32_raw("batteries")?, r.f32_raw("batteries")?);
        if volts < 0.0 || !(0.0..=1.0).contains(&charge) {
            return Err(DecodeError::InvalidField("batteries"));
        }
        batteries.push(BatteryReading { volts, charge });
    }
    let volts = r.f32_raw("kicker")?;
    let flags = r.flags("body.flags", known_flags)?;
    let mode = grabber_from_code(r.u8("grabber.mode")?).ok_or(DecodeError::InvalidField("grabber.mode"))?;
    let mut arms = [ArmReading::default(); 2];
    for a in &mut arms {
        let mut read = || r.u16("grabber.arms").map(f32::from);
        *a = ArmReading { raw: read()?, low: read()?, high: read()? };
    }
    let applied = if flags & BODY_FLAG_CURSOR_APPLIED != 0 {
        Some(CursorApplied { stamp_unix_us: r.u64("cursor_applied")?, at_unix_us: r.u64("cursor_applied")? })
    } else {
        None
    };
    Ok(BodyBlock {
        batteries,
        kicker: KickerReading { volts, ready: flags & BODY_FLAG_KICKER_READY != 0 },
        grabber: GrabberReading { mode, arms, barrier: flags & BODY_FLAG_BARRIER != 0 },
        applied,
        flags,
    })
}
