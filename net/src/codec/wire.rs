//! The little-endian primitives under every kind: the [`Writer`] that
//! builds a datagram behind its header, the checked [`Reader`] over an
//! untrusted payload, field sizes, bit flags and the enum code tables.

use touchline_agent::frames::{Point2, Robot};
use touchline_agent::messages::{RefereePhase, SetPiece};
use touchline_agent::remote::grabber::{GrabberCalibration, GrabberMode};
use touchline_agent::worldstate::{GoalColour, TeamColour};

use super::frame::{DecodeError, HEADER_LEN, Kind, LENGTH_RANGE, MAGIC, MAX_DATAGRAM, VERSION};

pub(super) const F32: usize = 4;
pub(super) const F64: usize = 8;
pub(super) const U64: usize = 8;
pub(super) const U8: usize = 1;
pub(super) const U16: usize = 2;
pub(super) const U32: usize = 4;
pub(super) const POINT_F32: usize = 2 * F32;

/// `cap` evenly spaced elements of `items` (all of them when there are few enough).
pub(super) fn evenly_spaced<T>(items: &[T], cap: usize) -> impl Iterator<Item = &T> {
    let len = items.len();
    let n = len.min(cap);
    // k·len/n is strictly increasing in k and below len, so no element repeats.
    (0..n).filter_map(move |k| items.get(k * len / n))
}

pub(super) fn bit(on: bool, mask: u8) -> u8 {
    if on { mask } else { 0 }
}

// Enum codes are spelled out rather than taken from declaration order, so
// that reordering an agent enum cannot silently change the wire format. One
// table per enum gives both directions.
macro_rules! wire_codes {
    ($ty:ident, $to:ident, $from:ident, { $($variant:ident = $code:literal),+ $(,)? }) => {
        pub(super) fn $to(v: $ty) -> u8 {
            match v {
                $($ty::$variant => $code,)+
            }
        }
        pub(super) fn $from(c: u8) -> Option<$ty> {
            match c {
                $($code => Some($ty::$variant),)+
                _ => None,
            }
        }
    };
}
wire_codes!(TeamColour, team_code, team_from_code, { Cyan = 0, Magenta = 1 });
wire_codes!(GrabberMode, grabber_code, grabber_from_code, { Off = 0, Grab = 1, Hold = 2, Release = 3 });
wire_codes!(GrabberCalibration, calibration_code, calibration_from_code, { Low = 1, High = 2 });
wire_codes!(GoalColour, goal_code, goal_from_code, { Yellow = 0, Blue = 1 });
wire_codes!(RefereePhase, phase_code, phase_from_code, { Stop = 0, Prepare = 1, Play = 2 });
wire_codes!(SetPiece, set_piece_code, set_piece_from_code, {
    KickOff = 0, ThrowIn = 1, DropBall = 2, GoalKick = 3, FreeKick = 4, CornerKick = 5, Penalty = 6
});

pub(super) struct Writer {
    buf: Vec<u8>,
}

impl Writer {
    pub(super) fn new(kind: Kind, sent_unix_us: u64) -> Self {
        let mut buf = Vec::with_capacity(MAX_DATAGRAM);
        buf.extend_from_slice(&MAGIC);
        buf.push(VERSION);
        buf.push(kind.code());
        buf.extend_from_slice(&[0, 0]); // payload length, patched by finish()
        buf.extend_from_slice(&sent_unix_us.to_le_bytes());
        Self { buf }
    }
    pub(super) fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    pub(super) fn u16(&mut self, v: u16) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub(super) fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub(super) fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    /// A metric value narrowed to f32 for compactness.
    pub(super) fn f32(&mut self, v: f64) {
        self.f32_raw(v as f32);
    }
    pub(super) fn f32_raw(&mut self, v: f32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub(super) fn f64(&mut self, v: f64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub(super) fn bytes(&mut self, b: &[u8]) {
        self.buf.extend_from_slice(b);
    }
    pub(super) fn point(&mut self, x: f64, y: f64) {
        self.f32(x);
        self.f32(y);
    }
    /// A list count; callers have already capped it below 256 (asserted at compile time).
    pub(super) fn count(&mut self, n: usize) {
        self.u8(u8::try_from(n).unwrap_or(u8::MAX));
    }
    pub(super) fn finish(mut self) -> Vec<u8> {
        // The compile-time size assertions keep every payload within u16.
        let payload = u16::try_from(self.buf.len() - HEADER_LEN).unwrap_or(u16::MAX);
        self.buf[LENGTH_RANGE].copy_from_slice(&payload.to_le_bytes());
        self.buf
    }
}

/// A cursor over untrusted payload bytes; every read is checked.
pub(super) struct Reader<'a> {
    pub(super) rest: &'a [u8],
}

impl<'a> Reader<'a> {
    pub(super) fn take<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], DecodeError> {
        let (head, tail) = self.rest.split_first_chunk::<N>().ok_or(DecodeError::PayloadTooShort(field))?;
        self.rest = tail;
        Ok(*head)
    }
    pub(super) fn u8(&mut self, field: &'static str) -> Result<u8, DecodeError> {
        Ok(self.take::<1>(field)?[0])
    }
    pub(super) fn u16(&mut self, field: &'static str) -> Result<u16, DecodeError> {
        Ok(u16::from_le_bytes(self.take(field)?))
    }
    pub(super) fn u32(&mut self, field: &'static str) -> Result<u32, DecodeError> {
        Ok(u32::from_le_bytes(self.take(field)?))
    }
    pub(super) fn u64(&mut self, field: &'static str) -> Result<u64, DecodeError> {
        Ok(u64::from_le_bytes(self.take(field)?))
    }
    pub(super) fn f32_raw(&mut self, field: &'static str) -> Result<f32, DecodeError> {
        let v = f32::from_le_bytes(self.take(field)?);
        if v.is_finite() { Ok(v) } else { Err(DecodeError::InvalidField(field)) }
    }
    pub(super) fn f32(&mut self, field: &'static str) -> Result<f64, DecodeError> {
        self.f32_raw(field).map(f64::from)
    }
    pub(super) fn f64(&mut self, field: &'static str) -> Result<f64, DecodeError> {
        let v = f64::from_le_bytes(self.take(field)?);
        if v.is_finite() { Ok(v) } else { Err(DecodeError::InvalidField(field)) }
    }
    pub(super) fn bytes(&mut self, field: &'static str, n: usize) -> Result<Vec<u8>, DecodeError> {
        if self.rest.len() < n {
            return Err(DecodeError::PayloadTooShort(field));
        }
        let (head, tail) = self.rest.split_at(n);
        self.rest = tail;
        Ok(head.to_vec())
    }
    pub(super) fn point(&mut self, field: &'static str) -> Result<(f64, f64), DecodeError> {
        Ok((self.f32(field)?, self.f32(field)?))
    }
    pub(super) fn points(&mut self, field: &'static str, n: usize) -> Result<Vec<Point2<Robot>>, DecodeError> {
        // Check the bytes are there before allocating for them.
        if self.rest.len() < n * POINT_F32 {
            return Err(DecodeError::PayloadTooShort(field));
        }
        (0..n).map(|_| self.point(field).map(|(x, y)| Point2::new(x, y))).collect()
    }
    pub(super) fn count(&mut self, field: &'static str, max: usize) -> Result<usize, DecodeError> {
        let count = usize::from(self.u8(field)?);
        if count > max { Err(DecodeError::TooMany { field, count, max }) } else { Ok(count) }
    }
    /// A bit set in which unknown bits are an error, so that a newer sender's
    /// meaning is never silently dropped.
    pub(super) fn flags(&mut self, field: &'static str, known: u8) -> Result<u8, DecodeError> {
        let v = self.u8(field)?;
        if v & !known != 0 { Err(DecodeError::InvalidField(field)) } else { Ok(v) }
    }
}
