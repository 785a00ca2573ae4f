//! Rebuilding a valid log after a crash (thesis §6.1.1: the temporary files
//! "can be used to manually build a log file in case ... the basestation
//! crashed"): every complete chunk of every segment is kept, a torn tail is
//! dropped, and garbage is an error, never a panic.

use crate::log::message::{LogRecord, Topic};
use crate::log::writer::{LogWriteError, LogWriter, WriterOptions};
use mcap::records::Record;
use serde::Serialize;
use std::collections::HashMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// What one file held that could be kept.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scan {
    pub records: Vec<LogRecord>,
    /// Chunks read whole, and chunks dropped as torn or damaged.
    pub chunks: u64,
    pub chunks_dropped: u64,
    /// Messages dropped: on an unknown channel, or not decoding.
    pub messages_dropped: u64,
    /// The file ended before its footer: it was being written.
    pub torn: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum RecoverError {
    #[error("{0}: not an MCAP file")]
    NotMcap(String),
    #[error("{0}: no segment files (segment-<n>.mcap) to recover")]
    NoSegments(String),
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error(transparent)]
    Write(#[from] LogWriteError),
}

const MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// Everything recoverable from one file's bytes, torn or whole.
pub fn scan_bytes(bytes: &[u8], name: &str) -> Result<Scan, RecoverError> {
    if !bytes.starts_with(MAGIC) {
        return Err(RecoverError::NotMcap(name.to_string()));
    }
    let mut scan = Scan { torn: true, ..Scan::default() };
    let mut channels: HashMap<u16, Option<Topic>> = HashMap::new();
    // Walked here rather than by mcap's LinearReader: its attachment parser
    // panics on a body too short for its own length fields (found by
    // fuzzing), and Touchline writes no attachments, so they are skipped.
    for (_, op, body) in inner_records(&bytes[MAGIC.len()..]) {
        let record = match body {
            Some(_) if op == OP_ATTACHMENT => continue,
            Some(body) => mcap::parse_record(op, body),
            // Cut short: the rest of the file is the torn tail (or the end magic).
            None => break,
        };
        let Ok(record) = record else {
            // A damaged record: the rest of the file is the torn tail.
            break;
        };
        match record {
            Record::Chunk { header, data } if !plausible_chunk(&header, data.len()) => scan.chunks_dropped += 1,
            Record::Chunk { header, data } => match decompress_chunk(&header, &data) {
                Some(raw) => {
                    let inner: Option<Vec<Record>> = inner_records(&raw)
                        .filter(|&(_, op, _)| matches!(op, OP_SCHEMA | OP_CHANNEL | OP_MESSAGE))
                        .map(|(_, op, body)| body.and_then(|b| mcap::parse_record(op, b).ok()))
                        .collect();
                    match inner {
                        Some(records) => {
                            scan.chunks += 1;
                            for r in records {
                                take(r, &mut channels, &mut scan);
                            }
                        }
                        None => scan.chunks_dropped += 1,
                    }
                }
                None => scan.chunks_dropped += 1,
            },
            Record::Footer(_) => scan.torn = false,
            other => take(other, &mut channels, &mut scan),
        }
    }
    Ok(scan)
}

/// The largest chunk a Touchline log writes, uncompressed, with room to spare.
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;
/// No JSON chunk compresses better than this; a header that claims more is damaged.
const MAX_COMPRESSION_RATIO: u64 = 1024;

/// Whether a chunk header fits its data: damaged sizes must not make the
/// decompressor allocate gigabytes.
pub fn plausible_chunk(header: &mcap::records::ChunkHeader, data_len: usize) -> bool {
    let data_len = data_len as u64;
    header.uncompressed_size <= MAX_CHUNK_BYTES
        && match header.compression.as_str() {
            "" => header.uncompressed_size == data_len,
            "zstd" => header.uncompressed_size <= data_len.saturating_mul(MAX_COMPRESSION_RATIO),
            _ => false,
        }
}

const OP_SCHEMA: u8 = 0x03;
const OP_CHANNEL: u8 = 0x04;
pub(crate) const OP_MESSAGE: u8 = 0x05;
const OP_ATTACHMENT: u8 = 0x09;

/// A chunk's records, uncompressed and checked against its CRC; `None` for
/// a damaged chunk.
pub fn decompress_chunk(header: &mcap::records::ChunkHeader, data: &[u8]) -> Option<Vec<u8>> {
    if !plausible_chunk(header, data.len()) {
        return None;
    }
    let raw = match header.compression.as_str() {
        "" => data.to_vec(),
        _ => zstd::bulk::decompress(data, header.uncompressed_size as usize).ok()?,
    };
    let crc_ok = header.uncompressed_crc == 0 || crc32fast::hash(&raw) == header.uncompressed_crc;
    (raw.len() as u64 == header.uncompressed_size && crc_ok).then_some(raw)
}

/// The records inside an uncompressed chunk: offset, opcode and body
/// (`None` for a record that runs past the end, which ends the walk).
pub fn inner_records(raw: &[u8]) -> impl Iterator<Item = (usize, u8, Option<&[u8]>)> {
    let mut at = 0usize;
    let mut done = false;
    std::iter::from_fn(move || {
        if done || at >= raw.len() {
            return None;
        }
        let record = record_at(raw, at);
        let start = at;
        match record {
            Some((op, body)) => {
                at += 9 + body.len();
                Some((start, op, Some(body)))
            }
            None => {
                done = true;
                Some((start, raw[start], None))
            }
        }
    })
}

/// The record at `at`: opcode, then its body of a u64 length.
pub fn record_at(raw: &[u8], at: usize) -> Option<(u8, &[u8])> {
    let head = raw.get(at..at.checked_add(9)?)?;
    let len = usize::try_from(u64::from_le_bytes(head[1..9].try_into().ok()?)).ok()?;
    let body = raw.get(at + 9..(at + 9).checked_add(len)?)?;
    Some((head[0], body))
}

fn take(record: Record, channels: &mut HashMap<u16, Option<Topic>>, scan: &mut Scan) {
    match record {
        Record::Channel(c) => {
            channels.insert(c.id, Topic::parse(&c.topic));
        }
        Record::Message { header, data } => {
            let Some(Some(topic)) = channels.get(&header.channel_id).copied() else {
                scan.messages_dropped += 1;
                return;
            };
            let r = LogRecord {
                topic,
                log_time_ns: header.log_time,
                publish_time_ns: header.publish_time,
                payload: data.into_owned(),
            };
            if r.is_readable() {
                scan.records.push(r);
            } else {
                scan.messages_dropped += 1;
            }
        }
        _ => {}
    }
}

/// The segment files of a recorder directory, oldest first.
pub fn segment_files(dir: &Path) -> Result<Vec<(u64, PathBuf)>, RecoverError> {
    let io = |source| RecoverError::Io { path: dir.display().to_string(), source };
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        let seq = path
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.strip_prefix("segment-"))
            .and_then(|n| n.strip_suffix(".mcap"))
            .and_then(|n| n.parse::<u64>().ok());
        if let Some(seq) = seq {
            out.push((seq, path));
        }
    }
    out.sort();
    Ok(out)
}

/// What `touchline log recover` did.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RecoverReport {
    pub output: String,
    pub segments: usize,
    /// Segment files that were not MCAP at all.
    pub unreadable: Vec<String>,
    /// Segments that ended without a footer (the one being written at the crash).
    pub torn_segments: usize,
    pub messages: u64,
    pub chunks: u64,
    pub chunks_dropped: u64,
    pub messages_dropped: u64,
    pub first_ns: Option<u64>,
    pub last_ns: Option<u64>,
}

/// Rebuilds one complete MCAP at `out` from `sources`, in order.
pub fn rebuild(sources: &[PathBuf], out: &Path, options: WriterOptions) -> Result<RecoverReport, RecoverError> {
    let mut report = RecoverReport { output: out.display().to_string(), ..Default::default() };
    let mut records = Vec::new();
    for path in sources {
        let name = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| RecoverError::Io { path: name.clone(), source })?;
        match scan_bytes(&bytes, &name) {
            Ok(scan) => {
                report.segments += 1;
                report.torn_segments += usize::from(scan.torn);
                report.chunks += scan.chunks;
                report.chunks_dropped += scan.chunks_dropped;
                report.messages_dropped += scan.messages_dropped;
                records.extend(scan.records);
            }
            Err(RecoverError::NotMcap(n)) => report.unreadable.push(n),
            Err(e) => return Err(e),
        }
    }
    // Segments follow each other; within one, messages are in arrival order.
    records.sort_by_key(|r| r.log_time_ns);
    report.messages = records.len() as u64;
    report.first_ns = records.first().map(|r| r.log_time_ns);
    report.last_ns = records.last().map(|r| r.log_time_ns);
    // Written beside the target and renamed: a half-written output never
    // stands where a complete one is expected.
    let partial = out.with_extension("mcap.partial");
    let io = |source| RecoverError::Io { path: partial.display().to_string(), source };
    let file = File::create(&partial).map_err(io)?;
    let mut w = LogWriter::new(BufWriter::new(file), options)?;
    w.write_grouped(&records)?;
    w.finish()?;
    std::fs::rename(&partial, out).map_err(|source| RecoverError::Io { path: out.display().to_string(), source })?;
    Ok(report)
}

/// `touchline log recover`: a directory's segments (or one damaged file) into `out`.
pub fn recover(source: &Path, out: &Path, options: WriterOptions) -> Result<RecoverReport, RecoverError> {
    let sources: Vec<PathBuf> = if source.is_dir() {
        segment_files(source)?.into_iter().map(|(_, p)| p).collect()
    } else if source.is_file() {
        vec![source.to_path_buf()]
    } else {
        return Err(RecoverError::Io {
            path: source.display().to_string(),
            source: std::io::Error::from(std::io::ErrorKind::NotFound),
        });
    };
    if sources.is_empty() {
        return Err(RecoverError::NoSegments(source.display().to_string()));
    }
    let report = rebuild(&sources, out, options)?;
    if report.segments == 0 {
        let _ = std::fs::remove_file(out);
        return Err(RecoverError::NotMcap(report.unreadable.join(", ")));
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::tests::sample_shared_state;
    use crate::team::TeamMessage;
    use std::io::Cursor;

    const OPTIONS: WriterOptions = WriterOptions { zstd_level: 3, chunk_bytes: 1 << 20 };
    const MS: u64 = 1_000_000;
    /// Opcode, length, summary start, summary offset start, summary CRC.
    const FOOTER_RECORD: usize = 1 + 8 + 8 + 8 + 4;

    fn record(i: u64) -> LogRecord {
        let mut s = sample_shared_state();
        s.cycle = i as u32;
        s.robot.pose.position.x = i as f64 * 0.01;
        LogRecord::new(&TeamMessage::Shared(s), i * 100 * MS + 7, i * 100 * MS)
    }

    /// A segment as the recorder writes it, ten messages a second and one
    /// chunk per second, with where each chunk ends.
    fn segment(seconds: u64) -> (Vec<u8>, Vec<u64>) {
        segment_from(0, seconds)
    }

    fn segment_from(first: u64, seconds: u64) -> (Vec<u8>, Vec<u64>) {
        let mut w = LogWriter::new(Cursor::new(Vec::new()), OPTIONS).unwrap();
        for i in first..first + seconds * 10 {
            w.write(&record(i)).unwrap();
            if i % 10 == 9 {
                w.flush().unwrap();
            }
        }
        let bytes = w.finish().unwrap().into_inner();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let ends = summary.chunk_indexes.iter().map(|c| c.chunk_start_offset + c.chunk_length).collect();
        (bytes, ends)
    }

    #[test]
    fn a_malformed_attachment_is_skipped_and_the_messages_around_it_kept() {
        let (bytes, _) = segment(2);
        let whole = scan_bytes(&bytes, "whole").unwrap();
        // An attachment whose body holds its header and data length but not
        // the CRC after them: mcap's own parser panicked on it (fuzzing).
        let mut attachment = vec![OP_ATTACHMENT];
        attachment.extend(32u64.to_le_bytes());
        attachment.extend([0u8; 32]);
        let (_, header_body) = record_at(&bytes, MAGIC.len()).unwrap();
        let after_header = MAGIC.len() + 9 + header_body.len();
        let mut spliced = bytes[..after_header].to_vec();
        spliced.extend(&attachment);
        spliced.extend(&bytes[after_header..]);
        let scan = scan_bytes(&spliced, "spliced").unwrap();
        assert_eq!(scan.records, whole.records);
        assert_eq!(scan.records.len(), 20);
        assert!(!scan.torn);
    }

    #[test]
    fn a_segment_cut_anywhere_keeps_every_chunk_before_the_cut() {
        let (bytes, ends) = segment(5);
        assert_eq!(ends.len(), 5);
        let all: Vec<LogRecord> = (0..50).map(record).collect();
        let mut cuts: Vec<usize> = (MAGIC.len()..bytes.len()).step_by(97).collect();
        // Right at, just before and just after every chunk's end.
        for &e in &ends {
            cuts.extend([e as usize - 1, e as usize, e as usize + 1]);
        }
        // A cut inside the end magic leaves the footer whole: that file is not torn.
        let footer_at = bytes.len() - MAGIC.len() - FOOTER_RECORD;
        cuts.retain(|&c| c < footer_at);
        for cut in cuts {
            let scan = scan_bytes(&bytes[..cut], "cut").unwrap();
            let whole_chunks = ends.iter().filter(|&&e| e as usize <= cut).count();
            assert_eq!(scan.records.len(), 10 * whole_chunks, "cut at {cut}");
            assert_eq!(scan.records[..], all[..scan.records.len()], "cut at {cut}");
            // What is lost is at most the second being written (plus what was not yet written).
            let written_before_cut = 10 * (whole_chunks + 1).min(5);
            assert!(written_before_cut - scan.records.len() <= 10, "cut at {cut}");
            assert!(scan.torn, "cut at {cut} of {}", bytes.len());
        }
    }

    #[test]
    fn a_directory_of_segments_becomes_one_valid_file() {
        let dir = std::env::temp_dir().join(format!("touchline-recover-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let (bytes, _) = segment(3);
        std::fs::write(dir.join("segment-2.mcap"), &bytes).unwrap();
        // The segment being written at the crash: cut inside its last chunk.
        let (second, ends) = segment_from(30, 3);
        std::fs::write(dir.join("segment-10.mcap"), &second[..ends[2] as usize - 20]).unwrap();
        std::fs::write(dir.join("segment-11.mcap"), b"garbage").unwrap();
        std::fs::write(dir.join("notes.txt"), b"not a segment").unwrap();
        let out = dir.join("out.mcap");
        let report = recover(&dir, &out, OPTIONS).unwrap();
        assert_eq!(report.segments, 2);
        assert_eq!(report.torn_segments, 1);
        assert_eq!(report.unreadable.len(), 1);
        assert_eq!(report.messages, 50);
        let back = std::fs::read(&out).unwrap();
        let scan = scan_bytes(&back, "out").unwrap();
        assert!(!scan.torn);
        assert_eq!(scan.records, (0..50).map(record).collect::<Vec<_>>());
        assert_eq!(mcap::MessageStream::new(&back).unwrap().count(), 50);
        assert!(matches!(recover(&dir.join("nothing"), &out, OPTIONS), Err(RecoverError::Io { .. })));
        let empty = dir.join("empty");
        std::fs::create_dir_all(&empty).unwrap();
        assert!(matches!(recover(&empty, &out, OPTIONS), Err(RecoverError::NoSegments(_))));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_whole_file_comes_back_whole() {
        let (bytes, _) = segment(3);
        let scan = scan_bytes(&bytes, "x").unwrap();
        assert!(!scan.torn);
        assert_eq!(scan.records, (0..30).map(record).collect::<Vec<_>>());
        assert_eq!(scan.chunks, 3);
    }

    #[test]
    fn garbage_is_an_error_and_never_a_panic() {
        assert!(matches!(scan_bytes(b"", "e"), Err(RecoverError::NotMcap(_))));
        assert!(matches!(scan_bytes(b"hello world, not mcap", "e"), Err(RecoverError::NotMcap(_))));
        // The magic, then noise: nothing kept, no panic.
        let mut state = 12345u64;
        for len in [1usize, 9, 17, 100, 4096] {
            let mut b = MAGIC.to_vec();
            for _ in 0..len {
                state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                b.push((state >> 33) as u8);
            }
            let scan = scan_bytes(&b, "noise").unwrap();
            assert!(scan.records.is_empty());
        }
        // A real file with bytes flipped anywhere: an error or fewer records, never a panic.
        let (bytes, _) = segment(2);
        for at in (0..bytes.len()).step_by(7) {
            let mut b = bytes.clone();
            b[at] ^= 0x5a;
            if let Ok(scan) = scan_bytes(&b, "flipped") {
                assert!(scan.records.len() <= 20);
            }
        }
    }
}
