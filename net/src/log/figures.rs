//! The logging figures of issue 5: the size of a match log, the time to
//! open and index it and to seek in it, and the memory of the last-hour
//! ring, measured on a synthetic team ([`crate::log::synth`]) recorded
//! exactly as the station records.

use crate::log::message::{LogRecord, Topic};
use crate::log::reader::{LogReadError, LogReader};
use crate::log::recorder::{LogRecorder, RecorderError, RecorderParams};
use crate::log::synth::{SynthParams, SyntheticMatch};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

#[derive(Debug, thiserror::Error)]
pub enum FiguresError {
    #[error(transparent)]
    Record(#[from] RecorderError),
    #[error(transparent)]
    Read(#[from] LogReadError),
    #[error("{0}")]
    Other(String),
}

/// What one kind of message costs in the log: its protobuf payloads, and
/// those compressed alone in chunks like the merged file's.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct KindBytes {
    /// `shared`, `detail`, `referee`, `coach` or `setup`.
    pub kind: &'static str,
    pub messages: u64,
    pub payload_bytes: u64,
    pub zstd_bytes: u64,
    pub payload_bytes_per_message: f64,
    pub zstd_bytes_per_message: f64,
    /// The same messages as the JSON of the logs before protobuf, for
    /// comparison: raw, and compressed alike.
    pub json_bytes: u64,
    pub json_zstd_bytes: u64,
    pub json_bytes_per_message: f64,
    pub json_zstd_bytes_per_message: f64,
}

/// A kind's payloads, compressed a chunk at a time as they come.
struct KindMeter {
    bytes: KindBytes,
    pending: Vec<u8>,
    pending_json: Vec<u8>,
}

/// Compresses `pending` once it holds a chunk (or `now`), adding the size to `total`.
fn compress(
    pending: &mut Vec<u8>,
    total: &mut u64,
    chunk_bytes: usize,
    level: i32,
    now: bool,
) -> Result<(), FiguresError> {
    if !pending.is_empty() && (now || pending.len() >= chunk_bytes) {
        let z = zstd::bulk::compress(pending, level).map_err(|e| FiguresError::Other(e.to_string()))?;
        *total += z.len() as u64;
        pending.clear();
    }
    Ok(())
}

impl KindMeter {
    fn add(&mut self, payload: &[u8], json: &[u8], chunk_bytes: usize, level: i32) -> Result<(), FiguresError> {
        self.bytes.messages += 1;
        self.bytes.payload_bytes += payload.len() as u64;
        self.bytes.json_bytes += json.len() as u64;
        self.pending.extend_from_slice(payload);
        self.pending_json.extend_from_slice(json);
        compress(&mut self.pending, &mut self.bytes.zstd_bytes, chunk_bytes, level, false)?;
        compress(&mut self.pending_json, &mut self.bytes.json_zstd_bytes, chunk_bytes, level, false)
    }

    fn finish(&mut self, level: i32) -> Result<(), FiguresError> {
        compress(&mut self.pending, &mut self.bytes.zstd_bytes, 0, level, true)?;
        compress(&mut self.pending_json, &mut self.bytes.json_zstd_bytes, 0, level, true)?;
        let n = self.bytes.messages.max(1) as f64;
        self.bytes.payload_bytes_per_message = self.bytes.payload_bytes as f64 / n;
        self.bytes.zstd_bytes_per_message = self.bytes.zstd_bytes as f64 / n;
        self.bytes.json_bytes_per_message = self.bytes.json_bytes as f64 / n;
        self.bytes.json_zstd_bytes_per_message = self.bytes.json_zstd_bytes as f64 / n;
        Ok(())
    }
}

fn kind_name(topic: Topic) -> &'static str {
    match topic {
        Topic::Shared(_) => "shared",
        Topic::Detail(_) => "detail",
        Topic::Telemetry(_) => "telemetry",
        Topic::Referee => "referee",
        Topic::Coach => "coach",
        Topic::Setup => "setup",
        Topic::Humanoid(_) => "humanoid",
        Topic::Joints => "joints",
        Topic::Slot => "slot",
        Topic::Cursor => "cursor",
        Topic::Monitor => "monitor",
        Topic::Camera => "camera",
        Topic::Image(..) => "image",
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct LogFigures {
    pub match_minutes: f64,
    pub robots: u8,
    pub share_hz: f64,
    pub messages: u64,
    /// The merged match file.
    pub file_bytes: u64,
    pub file_mb: f64,
    pub bytes_per_message: f64,
    /// Of the file: the compressed chunks (every message, with its record
    /// header), and the message indexes beside them (16 bytes a message).
    pub chunk_bytes: u64,
    pub message_index_bytes: u64,
    /// What each kind of message costs, before and after compression.
    pub kinds: Vec<KindBytes>,
    /// Opening and indexing the file (read, summary, message indexes), ms:
    /// median of `open_runs`.
    pub open_index_ms: f64,
    pub open_runs: usize,
    /// A seek to a random time, decoding every channel's newest message, ms.
    pub seek_ms_median: f64,
    pub seek_ms_p99: f64,
    pub seek_ms_max: f64,
    pub seeks: usize,
    /// The in-memory ring at the end of the match.
    pub ring_bytes: u64,
    pub ring_mb: f64,
    pub ring_records: u64,
    pub ring_span_s: f64,
    /// Recording cost on this machine: wall time of the station's side
    /// (encoding, segments, ring) per message, µs.
    pub record_us_per_message: f64,
    /// The normal exit's merge of every segment into the match file, s.
    pub merge_s: f64,
    pub merged_zstd_level: u32,
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

/// Records `minutes` of the synthetic five-robot match into `dir`, merges
/// it, and measures the file.
pub fn measure(minutes: f64, dir: &Path, seed: u64) -> Result<LogFigures, FiguresError> {
    measure_with_progress(minutes, dir, seed, &mut |_, _| {})
}

/// [`measure`], telling `progress` the phase it is in (`recording`,
/// `merging`, `opening`, `seeking`) and the fraction of it done, at the
/// start of each phase and about every 1 % of the recording.
pub fn measure_with_progress(
    minutes: f64,
    dir: &Path,
    seed: u64,
    progress: &mut dyn FnMut(&str, f64),
) -> Result<LogFigures, FiguresError> {
    let synth = SynthParams::MSL_FIVE;
    let params = RecorderParams::builtin();
    let mut recorder = LogRecorder::open(dir, params.clone())?;
    let mut team = SyntheticMatch::new(synth, seed);
    let t0: u64 = 1_765_000_000_000_000_000;
    let steps = (minutes * 60.0 / synth.period_s).round() as u64;
    let period_ns = (synth.period_s * 1e9) as u64;
    let mut messages = 0u64;
    let mut record_s = 0.0;
    let chunk_len = usize::try_from(params.merged_chunk_bytes).unwrap_or(usize::MAX);
    let level = params.merged_zstd_level as i32;
    let mut meter_s = 0.0;
    let mut meters: BTreeMap<&'static str, KindMeter> = BTreeMap::new();
    let every = (steps / 100).max(1);
    for step in 0..steps {
        if step % every == 0 {
            progress("recording", step as f64 / steps as f64);
        }
        let batch = team.step();
        let started = Instant::now();
        for (k, m) in batch.iter().enumerate() {
            // Datagrams arrive spread over the period, a few ms late.
            let t = t0 + step * period_ns + k as u64 * 7_000_000;
            let record = LogRecord::new(m, t, t - 2_000_000);
            let kind = kind_name(record.topic);
            let meter = meters.entry(kind).or_insert_with(|| KindMeter {
                bytes: KindBytes { kind, ..KindBytes::default() },
                pending: Vec::with_capacity(chunk_len),
                pending_json: Vec::with_capacity(chunk_len),
            });
            // The meter is the figures' own work, not the station's.
            let metering = Instant::now();
            meter.add(&record.payload, &crate::log::json::legacy_payload(m), chunk_len, level)?;
            meter_s += metering.elapsed().as_secs_f64();
            recorder.record(record)?;
            messages += 1;
        }
        recorder.tick(t0 + step * period_ns + period_ns - 1)?;
        record_s += started.elapsed().as_secs_f64() - meter_s;
        meter_s = 0.0;
    }
    let mut kinds = Vec::new();
    for (_, mut meter) in meters {
        meter.finish(level)?;
        kinds.push(meter.bytes);
    }
    let out = dir.join("figures.mcap");
    progress("merging", 0.0);
    let merge_started = Instant::now();
    let finished = recorder.finish(Some(&out))?;
    let merge_s = merge_started.elapsed().as_secs_f64();
    let ring = finished.ring;
    let file_bytes = std::fs::metadata(&out).map_err(|e| FiguresError::Other(e.to_string()))?.len();
    if finished.merged.map(|m| m.messages) != Some(messages) {
        return Err(FiguresError::Other("the merged file lost messages".into()));
    }

    let bytes = std::fs::read(&out).map_err(|e| FiguresError::Other(e.to_string()))?;
    let summary = mcap::Summary::read(&bytes)
        .map_err(|e| FiguresError::Other(e.to_string()))?
        .ok_or_else(|| FiguresError::Other("the merged file has no summary".into()))?;
    let chunk_bytes = summary.chunk_indexes.iter().map(|c| c.chunk_length).sum();
    let message_index_bytes = summary.chunk_indexes.iter().map(|c| c.message_index_length).sum();
    drop(bytes);

    progress("opening", 0.0);
    let open_runs = 5;
    let mut opens = Vec::new();
    let mut reader = None;
    for _ in 0..open_runs {
        let started = Instant::now();
        let r = LogReader::open(&out)?;
        opens.push(started.elapsed().as_secs_f64() * 1e3);
        reader = Some(r);
    }
    let mut reader = reader.ok_or_else(|| FiguresError::Other("no open run".into()))?;
    opens.sort_by(f64::total_cmp);

    let (start, end) = (reader.start_ns().unwrap_or(0), reader.end_ns().unwrap_or(0));
    progress("seeking", 0.0);
    let seeks = 500;
    let mut probe = seed | 1;
    let mut times = Vec::with_capacity(seeks);
    for _ in 0..seeks {
        probe = probe.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let at = start + (probe >> 11) % (end - start).max(1);
        let started = Instant::now();
        let frame = reader.seek(at)?;
        for r in &frame.latest {
            r.decode().map_err(|e| FiguresError::Other(e.to_string()))?;
        }
        times.push(started.elapsed().as_secs_f64() * 1e3);
    }
    times.sort_by(f64::total_cmp);
    Ok(LogFigures {
        match_minutes: minutes,
        robots: synth.robots,
        share_hz: 1.0 / synth.period_s,
        messages,
        file_bytes,
        file_mb: file_bytes as f64 / 1e6,
        bytes_per_message: file_bytes as f64 / messages.max(1) as f64,
        chunk_bytes,
        message_index_bytes,
        kinds,
        open_index_ms: quantile(&opens, 0.5),
        open_runs,
        seek_ms_median: quantile(&times, 0.5),
        seek_ms_p99: quantile(&times, 0.99),
        seek_ms_max: times.last().copied().unwrap_or(0.0),
        seeks,
        ring_bytes: ring.bytes,
        ring_mb: ring.bytes as f64 / 1e6,
        ring_records: ring.records,
        ring_span_s: ring.last_ns.zip(ring.first_ns).map_or(0.0, |(l, f)| (l - f) as f64 / 1e9),
        record_us_per_message: record_s * 1e6 / messages.max(1) as f64,
        merge_s,
        merged_zstd_level: params.merged_zstd_level,
    })
}

/// What grouping each chunk's messages by channel saves in a merged file.
#[derive(Clone, Debug, Serialize)]
pub struct GroupingFigures {
    pub match_minutes: f64,
    pub messages: u64,
    /// The merged file written in arrival order, and grouped by channel within each chunk.
    pub arrival_order_bytes: u64,
    pub grouped_bytes: u64,
    /// `grouped_bytes / arrival_order_bytes - 1`, negative when grouping saves.
    pub change: f64,
}

/// Writes `minutes` of the synthetic five-robot match as a merged file
/// both ways, in memory, and compares the sizes.
pub fn grouping_gain(minutes: f64, seed: u64) -> Result<GroupingFigures, FiguresError> {
    let synth = SynthParams::MSL_FIVE;
    let options = RecorderParams::builtin().merged_options();
    let mut team = SyntheticMatch::new(synth, seed);
    let t0: u64 = 1_765_000_000_000_000_000;
    let period_ns = (synth.period_s * 1e9) as u64;
    let steps = (minutes * 60.0 / synth.period_s).round() as u64;
    let mut records = Vec::new();
    for step in 0..steps {
        for (k, m) in team.step().iter().enumerate() {
            let t = t0 + step * period_ns + k as u64 * 7_000_000;
            records.push(LogRecord::new(m, t, t - 2_000_000));
        }
    }
    let write = |grouped: bool| -> Result<u64, FiguresError> {
        let mut w = crate::log::writer::LogWriter::new(std::io::Cursor::new(Vec::new()), options)
            .map_err(|e| FiguresError::Other(e.to_string()))?;
        let written = if grouped { w.write_grouped(&records) } else { records.iter().try_for_each(|r| w.write(r)) };
        written.map_err(|e| FiguresError::Other(e.to_string()))?;
        Ok(w.finish().map_err(|e| FiguresError::Other(e.to_string()))?.into_inner().len() as u64)
    };
    let (arrival_order_bytes, grouped_bytes) = (write(false)?, write(true)?);
    Ok(GroupingFigures {
        match_minutes: minutes,
        messages: records.len() as u64,
        arrival_order_bytes,
        grouped_bytes,
        change: grouped_bytes as f64 / arrival_order_bytes.max(1) as f64 - 1.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("touchline-figures-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    #[test]
    fn a_short_match_is_measured_whole() {
        let dir = scratch("short");
        let mut heard: Vec<(String, f64)> = Vec::new();
        let f = measure_with_progress(0.5, &dir, 3, &mut |phase, done| heard.push((phase.into(), done))).unwrap();
        // Each phase in turn; the recording's fraction rises from 0 below 1.
        let mut phases: Vec<&str> = heard.iter().map(|(p, _)| p.as_str()).collect();
        phases.dedup();
        assert_eq!(phases, ["recording", "merging", "opening", "seeking"]);
        let recording: Vec<f64> = heard.iter().filter(|(p, _)| p == "recording").map(|(_, d)| *d).collect();
        assert!(recording.len() >= 100 && recording[0] == 0.0 && recording.is_sorted() && recording[99] < 1.0);
        // 30 s at 10 Hz, five robots, a share and a detail each.
        assert_eq!(f.messages, 300 * 10);
        assert_eq!(f.ring_records, f.messages);
        assert!(f.file_bytes > 0 && f.ring_bytes > 0);
        // Both kinds measured, each smaller as protobuf than as the JSON it replaced.
        assert_eq!(f.kinds.iter().map(|k| k.kind).collect::<Vec<_>>(), ["detail", "shared"]);
        for k in &f.kinds {
            assert_eq!(k.messages, 1500);
            assert!(k.payload_bytes < k.json_bytes && k.zstd_bytes < k.json_zstd_bytes, "{k:?}");
            assert!(k.zstd_bytes < k.payload_bytes);
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// The figures: `cargo test -p touchline-net --release log_figures -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn log_figures_ten_minutes() {
        let dir = scratch("ten");
        let f = measure(10.0, &dir, 1).unwrap();
        println!("{}", serde_json::to_string(&f).unwrap());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// `cargo test -p touchline-net --release log_grouping_figures -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn log_grouping_figures() {
        let f = grouping_gain(6.0, 1).unwrap();
        println!("{}", serde_json::to_string(&f).unwrap());
    }

    #[test]
    fn grouping_is_measured_on_the_same_messages() {
        let f = grouping_gain(0.2, 3).unwrap();
        assert_eq!(f.messages, 120 * 10);
        assert!(f.arrival_order_bytes > 0 && f.grouped_bytes > 0);
    }

    #[test]
    #[ignore]
    fn log_figures_one_hour_five_robots() {
        let dir = scratch("hour");
        let f = measure(60.0, &dir, 1).unwrap();
        println!("{}", serde_json::to_string(&f).unwrap());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
