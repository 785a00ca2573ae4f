//! The last hour of the match in memory (thesis §6.1.1: "a circular buffer
//! approach that, after reaching the buffer limit, removes the oldest
//! information"), so the log player can replay it at once.
//!
//! Records come in blocks (one per recorder flush), each zstd-compressed;
//! the ring drops the oldest blocks once they are older than its span *or*
//! once its bytes exceed its bound, so its memory is bounded either way.

use crate::log::message::{LogRecord, Topic};
use crate::log::writer::{LogWriteError, LogWriter, WriterOptions};
use serde::Serialize;
use std::collections::VecDeque;
use std::io::Cursor;
use touchline_agent::humanoid::body_model::CameraId;

/// The ring's two bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RingLimits {
    /// Newest minus oldest log time kept, ns.
    pub span_ns: u64,
    /// Compressed bytes kept, block overheads included.
    pub max_bytes: u64,
    pub zstd_level: i32,
}

/// A block's fixed cost besides its compressed bytes: its header and the deque slot.
const BLOCK_OVERHEAD: u64 = std::mem::size_of::<Block>() as u64;

/// A pending record's cost besides its payload.
const PENDING_OVERHEAD: usize = std::mem::size_of::<LogRecord>();

struct Block {
    first_ns: u64,
    last_ns: u64,
    records: u32,
    compressed: Vec<u8>,
}

/// What the ring holds now.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RingStats {
    pub blocks: usize,
    pub records: u64,
    /// Memory held, bytes: the compressed blocks and the records not yet sealed.
    pub bytes: u64,
    /// Of which records not yet sealed.
    pub pending_bytes: u64,
    pub first_ns: Option<u64>,
    pub last_ns: Option<u64>,
    /// Blocks dropped so far for age, and for the byte bound.
    pub dropped_for_age: u64,
    pub dropped_for_bytes: u64,
}

#[derive(Debug, thiserror::Error)]
pub enum RingError {
    #[error("the in-memory log ring is damaged: {0}")]
    Corrupt(String),
    #[error(transparent)]
    Write(#[from] LogWriteError),
}

pub struct LogRing {
    limits: RingLimits,
    blocks: VecDeque<Block>,
    pending: Vec<LogRecord>,
    bytes: u64,
    dropped_for_age: u64,
    dropped_for_bytes: u64,
}

impl LogRing {
    pub fn new(limits: RingLimits) -> Self {
        LogRing {
            limits,
            blocks: VecDeque::new(),
            pending: Vec::new(),
            bytes: 0,
            dropped_for_age: 0,
            dropped_for_bytes: 0,
        }
    }

    /// Adds a record; it is held uncompressed until the next [`Self::seal`].
    pub fn push(&mut self, record: LogRecord) {
        self.pending.push(record);
    }

    /// Compresses what was pushed since the last seal into one block, then
    /// drops the oldest blocks beyond either bound.
    pub fn seal(&mut self) {
        if self.pending.is_empty() {
            return;
        }
        let mut raw = Vec::new();
        for r in &self.pending {
            put_record(&mut raw, r);
        }
        let mut compressed = zstd::bulk::compress(&raw, self.limits.zstd_level).unwrap_or_default();
        // The compressor allocates its worst case; keep only what is used.
        compressed.shrink_to_fit();
        let first_ns = self.pending.iter().map(|r| r.log_time_ns).min().unwrap_or(0);
        let last_ns = self.pending.iter().map(|r| r.log_time_ns).max().unwrap_or(0);
        let records = u32::try_from(self.pending.len()).unwrap_or(u32::MAX);
        self.pending.clear();
        self.bytes += compressed.capacity() as u64 + BLOCK_OVERHEAD;
        self.blocks.push_back(Block { first_ns, last_ns, records, compressed });
        let newest = self.blocks.iter().map(|b| b.last_ns).max().unwrap_or(last_ns);
        while self.blocks.front().is_some_and(|b| newest.saturating_sub(b.last_ns) > self.limits.span_ns) {
            self.drop_front();
            self.dropped_for_age += 1;
        }
        while self.bytes > self.limits.max_bytes && !self.blocks.is_empty() {
            self.drop_front();
            self.dropped_for_bytes += 1;
        }
    }

    fn drop_front(&mut self) {
        if let Some(b) = self.blocks.pop_front() {
            self.bytes -= b.compressed.capacity() as u64 + BLOCK_OVERHEAD;
        }
    }

    pub fn stats(&self) -> RingStats {
        let pending_bytes: u64 = self.pending.iter().map(|r| (r.payload.capacity() + PENDING_OVERHEAD) as u64).sum();
        RingStats {
            pending_bytes,
            blocks: self.blocks.len(),
            records: self.blocks.iter().map(|b| u64::from(b.records)).sum(),
            bytes: self.bytes + pending_bytes,
            first_ns: self.blocks.iter().map(|b| b.first_ns).min(),
            last_ns: self.blocks.iter().map(|b| b.last_ns).max(),
            dropped_for_age: self.dropped_for_age,
            dropped_for_bytes: self.dropped_for_bytes,
        }
    }

    /// Every sealed record, oldest first.
    pub fn records(&self) -> Result<Vec<LogRecord>, RingError> {
        let mut out = Vec::new();
        for b in &self.blocks {
            let raw = zstd::stream::decode_all(&b.compressed[..]).map_err(|e| RingError::Corrupt(e.to_string()))?;
            let mut rest = &raw[..];
            while !rest.is_empty() {
                out.push(take_record(&mut rest).ok_or_else(|| RingError::Corrupt("a torn record".into()))?);
            }
        }
        Ok(out)
    }

    /// The ring as a complete MCAP in memory: "the last hour" for the log
    /// player, up to the newest record (the block not yet sealed included).
    pub fn to_mcap(&self, options: WriterOptions) -> Result<Vec<u8>, RingError> {
        let mut w = LogWriter::new(Cursor::new(Vec::new()), options)?;
        for r in self.records()?.iter().chain(&self.pending) {
            w.write(r)?;
        }
        Ok(w.finish()?.into_inner())
    }
}

/// topic kind, robot, log time, publish time, payload length, payload.
fn put_record(out: &mut Vec<u8>, r: &LogRecord) {
    let (kind, robot) = match r.topic {
        Topic::Shared(n) => (0u8, n),
        Topic::Detail(n) => (1, n),
        Topic::Referee => (2, 0),
        Topic::Coach => (3, 0),
        Topic::Setup => (4, 0),
        Topic::Humanoid(n) => (10, n),
        Topic::Joints => (11, 0),
        Topic::Slot => (12, 0),
        Topic::Cursor => (5, 0),
        Topic::Telemetry(n) => (6, n),
        Topic::Monitor => (13, 0),
        Topic::Camera => (14, 0),
        Topic::Image(n, CameraId::Top) => (15, n),
        Topic::Image(n, CameraId::Bottom) => (16, n),
    };
    out.extend_from_slice(&[kind, robot]);
    out.extend_from_slice(&r.log_time_ns.to_le_bytes());
    out.extend_from_slice(&r.publish_time_ns.to_le_bytes());
    out.extend_from_slice(&(r.payload.len() as u32).to_le_bytes());
    out.extend_from_slice(&r.payload);
}

fn take_record(rest: &mut &[u8]) -> Option<LogRecord> {
    let (head, tail) = rest.split_at_checked(2 + 8 + 8 + 4)?;
    let topic = match head[0] {
        0 => Topic::Shared(head[1]),
        1 => Topic::Detail(head[1]),
        2 => Topic::Referee,
        3 => Topic::Coach,
        4 => Topic::Setup,
        10 => Topic::Humanoid(head[1]),
        11 => Topic::Joints,
        12 => Topic::Slot,
        5 => Topic::Cursor,
        6 => Topic::Telemetry(head[1]),
        13 => Topic::Monitor,
        14 => Topic::Camera,
        15 => Topic::Image(head[1], CameraId::Top),
        16 => Topic::Image(head[1], CameraId::Bottom),
        _ => return None,
    };
    let log_time_ns = u64::from_le_bytes(head[2..10].try_into().ok()?);
    let publish_time_ns = u64::from_le_bytes(head[10..18].try_into().ok()?);
    let len = u32::from_le_bytes(head[18..22].try_into().ok()?) as usize;
    let (payload, tail) = tail.split_at_checked(len)?;
    *rest = tail;
    Some(LogRecord { topic, log_time_ns, publish_time_ns, payload: payload.to_vec() })
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: u64 = 1_000_000_000;

    fn record(t_ns: u64, len: usize) -> LogRecord {
        // Varying bytes, so compression cannot make the bound trivial.
        let payload = (0..len).map(|i| (i as u64 * 7919 + t_ns / 1_000_003) as u8).collect();
        LogRecord { topic: Topic::Shared(1), log_time_ns: t_ns, publish_time_ns: t_ns - 5, payload }
    }

    fn limits(span_s: u64, max_bytes: u64) -> RingLimits {
        RingLimits { span_ns: span_s * S, max_bytes, zstd_level: 1 }
    }

    #[test]
    fn keeps_records_in_order_and_the_last_hour_includes_the_unsealed_ones() {
        let mut ring = LogRing::new(limits(3600, u64::MAX));
        let all: Vec<LogRecord> = (1..=20).map(|i| record(i * S / 10, 40)).collect();
        for (i, r) in all.iter().enumerate() {
            ring.push(r.clone());
            if i % 5 == 4 {
                ring.seal();
            }
        }
        ring.push(record(3 * S, 40));
        assert_eq!(ring.records().unwrap(), all);
        assert_eq!(ring.stats().records, 20);
        let bytes = ring.to_mcap(crate::log::writer::WriterOptions { zstd_level: 3, chunk_bytes: 1 << 20 }).unwrap();
        assert_eq!(mcap::MessageStream::new(&bytes).unwrap().count(), 21);
    }

    #[test]
    fn drops_what_is_older_than_its_span() {
        let mut ring = LogRing::new(limits(60, u64::MAX));
        // Two minutes at one block a second.
        for s in 1..=120 {
            ring.push(record(s * S, 100));
            ring.seal();
        }
        let st = ring.stats();
        assert_eq!(st.last_ns, Some(120 * S));
        assert_eq!(st.first_ns, Some(60 * S));
        assert_eq!(st.dropped_for_age, 59);
        assert_eq!(ring.records().unwrap().first().unwrap().log_time_ns, 60 * S);
    }

    #[test]
    fn stays_under_its_byte_bound() {
        let max = 20_000;
        let mut ring = LogRing::new(limits(3600, max));
        for s in 1..=500 {
            ring.push(record(s * S, 2000));
            ring.seal();
            assert!(ring.stats().bytes <= max, "{:?}", ring.stats());
        }
        let st = ring.stats();
        assert!(st.dropped_for_bytes > 0 && st.blocks > 0, "{st:?}");
        // The newest survive.
        assert_eq!(st.last_ns, Some(500 * S));
    }

    #[test]
    fn torn_block_bytes_are_not_records() {
        let mut raw = Vec::new();
        put_record(&mut raw, &record(S, 30));
        for cut in 0..raw.len() {
            assert!(take_record(&mut &raw[..cut]).is_none(), "cut at {cut}");
        }
        let mut bad = raw.clone();
        bad[0] = 9;
        assert!(take_record(&mut &bad[..]).is_none());
        assert_eq!(take_record(&mut &raw[..]).unwrap(), record(S, 30));
    }
}
