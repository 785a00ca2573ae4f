//! The always-on match recorder of thesis §6.1.1: the last hour kept in a
//! bounded ring in memory, flushed to segment files of about a minute that
//! are rotated, and merged into one complete log on a normal exit. Chunks
//! are flushed at least every `flush_s`, so a crash loses at most that.
//!
//! Time is an input: every call carries the station's wall clock (ns since
//! the UNIX epoch).

use crate::log::message::LogRecord;
use crate::log::recover::{RecoverError, RecoverReport, rebuild, segment_files};
use crate::log::ring::{LogRing, RingLimits, RingStats};
use crate::log::writer::{LogWriteError, LogWriter, WriterOptions};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use touchline_agent::config::{ConfigError, invalid, parse_toml};

pub const BUILTIN_PARAMS: &str = include_str!("../../../assets/log/recorder.toml");

/// `assets/log/recorder.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecorderParams {
    pub segment_s: f64,
    pub flush_s: f64,
    pub keep_s: f64,
    pub ring_max_bytes: u64,
    pub ring_block_s: f64,
    pub segment_zstd_level: u32,
    pub merged_zstd_level: u32,
    pub merged_chunk_bytes: u64,
}

const NS_PER_S: f64 = 1e9;

impl RecorderParams {
    pub fn from_toml(text: &str, source: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source)?;
        for (name, v, lo, hi) in [
            ("flush_s", p.flush_s, 0.01, 1.0),
            ("segment_s", p.segment_s, p.flush_s, 3600.0),
            ("keep_s", p.keep_s, p.segment_s, 86_400.0),
            ("ring_block_s", p.ring_block_s, p.flush_s, 60.0),
        ] {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(invalid(source, format!("{name} {v} s is not in {lo}..={hi} s")));
            }
        }
        for (name, level) in [("segment_zstd_level", p.segment_zstd_level), ("merged_zstd_level", p.merged_zstd_level)]
        {
            if !(1..=19).contains(&level) {
                return Err(invalid(source, format!("{name} {level} is not in 1..=19")));
            }
        }
        if p.ring_max_bytes < 1 << 20 {
            return Err(invalid(source, format!("ring_max_bytes {} is below 1 MiB", p.ring_max_bytes)));
        }
        if !(1 << 12..=crate::log::recover::MAX_CHUNK_BYTES / 2).contains(&p.merged_chunk_bytes) {
            return Err(invalid(
                source,
                format!("merged_chunk_bytes {} is not in 4 KiB..=128 MiB", p.merged_chunk_bytes),
            ));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN_PARAMS, "assets/log/recorder.toml")
            .expect("the built-in recorder parameters are checked by a test")
    }

    fn ns(s: f64) -> u64 {
        (s * NS_PER_S) as u64
    }

    /// A duration of these parameters in ns.
    pub fn ns_of(s: f64) -> u64 {
        Self::ns(s)
    }

    /// How segments and manual recordings are written: flushed often, so
    /// chunks stay small; compressed fast.
    pub fn live_options(&self) -> WriterOptions {
        WriterOptions { zstd_level: self.segment_zstd_level, chunk_bytes: self.merged_chunk_bytes }
    }

    /// How merged and recovered files are written: large chunks, compressed harder.
    pub fn merged_options(&self) -> WriterOptions {
        WriterOptions { zstd_level: self.merged_zstd_level, chunk_bytes: self.merged_chunk_bytes }
    }

    pub fn ring_limits(&self) -> RingLimits {
        RingLimits {
            span_ns: Self::ns(self.keep_s),
            max_bytes: self.ring_max_bytes,
            zstd_level: self.segment_zstd_level as i32,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RecorderError {
    #[error("{path}: {source}")]
    Io { path: String, source: std::io::Error },
    #[error(transparent)]
    Write(#[from] LogWriteError),
    #[error(transparent)]
    Recover(#[from] RecoverError),
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> RecorderError + '_ {
    move |source| RecorderError::Io { path: path.display().to_string(), source }
}

/// A file being written live, flushed every `flush_s`: a segment, or a manual recording.
pub(crate) struct LiveFile {
    pub(crate) writer: LogWriter<BufWriter<File>>,
    pub(crate) path: PathBuf,
    pub(crate) first_ns: u64,
    pub(crate) last_ns: u64,
    last_flush_ns: u64,
    dirty: bool,
}

impl LiveFile {
    pub(crate) fn create(path: PathBuf, options: WriterOptions, now_ns: u64) -> Result<Self, RecorderError> {
        let file = File::create(&path).map_err(io_error(&path))?;
        let writer = LogWriter::new(BufWriter::new(file), options)?;
        Ok(LiveFile { writer, path, first_ns: now_ns, last_ns: now_ns, last_flush_ns: now_ns, dirty: false })
    }

    pub(crate) fn write(&mut self, record: &LogRecord) -> Result<(), RecorderError> {
        self.writer.write(record)?;
        self.last_ns = self.last_ns.max(record.log_time_ns);
        self.dirty = true;
        Ok(())
    }

    /// Flushes when `flush_ns` has passed since the last flush; whether it did.
    pub(crate) fn tick(&mut self, now_ns: u64, flush_ns: u64) -> Result<bool, RecorderError> {
        if self.dirty && now_ns.saturating_sub(self.last_flush_ns) >= flush_ns {
            self.writer.flush()?;
            self.last_flush_ns = now_ns;
            self.dirty = false;
            return Ok(true);
        }
        Ok(false)
    }

    pub(crate) fn finish(self) -> Result<PathBuf, RecorderError> {
        self.writer.finish()?;
        Ok(self.path)
    }
}

/// A closed segment on disk.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Closed {
    path: PathBuf,
    last_ns: u64,
}

/// What [`LogRecorder::finish`] wrote.
#[derive(Clone, Debug, Serialize)]
pub struct FinishReport {
    /// The merged match file, when anything was recorded.
    pub merged: Option<RecoverReport>,
    pub ring: RingStats,
}

/// The always-on recorder over one directory.
pub struct LogRecorder {
    dir: PathBuf,
    params: RecorderParams,
    next_seq: u64,
    current: Option<LiveFile>,
    closed: VecDeque<Closed>,
    ring: LogRing,
    ring_sealed_ns: u64,
    records: u64,
    /// Leftovers of an earlier run found at start, rebuilt into this file.
    pub recovered_at_start: Option<RecoverReport>,
}

impl LogRecorder {
    /// Records into `dir` (created if missing). Segments an earlier run left
    /// behind (a crash) are first rebuilt into `recovered-<first s>.mcap`
    /// there, so nothing of that run is lost or mixed into this one.
    pub fn open(dir: &Path, params: RecorderParams) -> Result<Self, RecorderError> {
        std::fs::create_dir_all(dir).map_err(io_error(dir))?;
        let leftovers = segment_files(dir)?;
        let next_seq = leftovers.last().map_or(0, |(seq, _)| seq + 1);
        let mut recovered_at_start = None;
        if !leftovers.is_empty() {
            let paths: Vec<PathBuf> = leftovers.iter().map(|(_, p)| p.clone()).collect();
            let tmp = dir.join("recovered.mcap.tmp");
            let report = rebuild(&paths, &tmp, params.merged_options())?;
            let name = format!("recovered-{}.mcap", report.first_ns.unwrap_or(0) / 1_000_000_000);
            let out = dir.join(name);
            std::fs::rename(&tmp, &out).map_err(io_error(&out))?;
            for p in &paths {
                std::fs::remove_file(p).map_err(io_error(p))?;
            }
            recovered_at_start = Some(RecoverReport { output: out.display().to_string(), ..report });
        }
        Ok(LogRecorder {
            dir: dir.to_path_buf(),
            ring: LogRing::new(params.ring_limits()),
            params,
            next_seq,
            current: None,
            closed: VecDeque::new(),
            ring_sealed_ns: 0,
            records: 0,
            recovered_at_start,
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    pub fn params(&self) -> &RecorderParams {
        &self.params
    }

    /// Records one message, at its own log time.
    pub fn record(&mut self, record: LogRecord) -> Result<(), RecorderError> {
        let now = record.log_time_ns;
        let segment_ns = RecorderParams::ns(self.params.segment_s);
        if self.current.as_ref().is_some_and(|c| now.saturating_sub(c.first_ns) >= segment_ns) {
            self.close_segment()?;
        }
        if self.current.is_none() {
            let path = self.dir.join(format!("segment-{}.mcap", self.next_seq));
            self.next_seq += 1;
            self.current = Some(LiveFile::create(path, self.params.live_options(), now)?);
        }
        if let Some(c) = self.current.as_mut() {
            c.write(&record)?;
        }
        self.records += 1;
        self.ring.push(record);
        self.tick(now)
    }

    /// Flushes the open segment's chunk when `flush_s` has passed, and seals
    /// the ring's block every `ring_block_s`: call it often (the station does
    /// every poll).
    pub fn tick(&mut self, now_ns: u64) -> Result<(), RecorderError> {
        let flush_ns = RecorderParams::ns(self.params.flush_s);
        if let Some(c) = self.current.as_mut() {
            c.tick(now_ns, flush_ns)?;
        }
        if now_ns.saturating_sub(self.ring_sealed_ns) >= RecorderParams::ns(self.params.ring_block_s) {
            self.ring.seal();
            self.ring_sealed_ns = now_ns;
        }
        Ok(())
    }

    fn close_segment(&mut self) -> Result<(), RecorderError> {
        let Some(c) = self.current.take() else { return Ok(()) };
        let last_ns = c.last_ns;
        let path = c.finish()?;
        self.ring.seal();
        self.closed.push_back(Closed { path, last_ns });
        // Rotation: segments entirely older than the kept span go.
        let keep_ns = RecorderParams::ns(self.params.keep_s);
        while self.closed.front().is_some_and(|s| last_ns.saturating_sub(s.last_ns) > keep_ns) {
            if let Some(old) = self.closed.pop_front() {
                std::fs::remove_file(&old.path).map_err(io_error(&old.path))?;
            }
        }
        Ok(())
    }

    /// The segment files on disk now, oldest first (the open one last).
    pub fn segments(&self) -> Vec<PathBuf> {
        self.closed.iter().map(|s| s.path.clone()).chain(self.current.as_ref().map(|c| c.path.clone())).collect()
    }

    pub fn records(&self) -> u64 {
        self.records
    }

    /// The last hour in memory.
    pub fn ring(&self) -> &LogRing {
        &self.ring
    }

    /// A normal exit: closes the open segment and merges every segment on
    /// disk into `to` (default `match-<first s>.mcap` in the directory),
    /// then removes the segments.
    pub fn finish(mut self, to: Option<&Path>) -> Result<FinishReport, RecorderError> {
        self.close_segment()?;
        let paths: Vec<PathBuf> = self.closed.iter().map(|s| s.path.clone()).collect();
        if paths.is_empty() {
            return Ok(FinishReport { merged: None, ring: self.ring.stats() });
        }
        let tmp = self.dir.join("match.mcap.tmp");
        let report = rebuild(&paths, &tmp, self.params.merged_options())?;
        let out = match to {
            Some(p) => p.to_path_buf(),
            None => self.dir.join(format!("match-{}.mcap", report.first_ns.unwrap_or(0) / 1_000_000_000)),
        };
        std::fs::rename(&tmp, &out).map_err(io_error(&out))?;
        for p in &paths {
            std::fs::remove_file(p).map_err(io_error(p))?;
        }
        Ok(FinishReport {
            merged: Some(RecoverReport { output: out.display().to_string(), ..report }),
            ring: self.ring.stats(),
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::codec::tests::sample_shared_state;
    use crate::log::recover::scan_bytes;
    use crate::team::TeamMessage;

    pub(crate) const S: u64 = 1_000_000_000;
    const T0: u64 = 1_765_000_000 * S;

    pub(crate) fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("touchline-rec-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    pub(crate) fn record_at(t_ns: u64, robot: u8) -> LogRecord {
        let mut s = sample_shared_state();
        s.robot.id = robot;
        s.agent_time = t_ns as f64 / 1e9;
        s.robot.pose.position.x = (t_ns % 7_000_000_007) as f64 * 1e-9;
        LogRecord::new(&TeamMessage::Shared(s), t_ns, t_ns - 1000)
    }

    fn params(segment_s: f64, keep_s: f64) -> RecorderParams {
        RecorderParams { segment_s, keep_s, ..RecorderParams::builtin() }
    }

    #[test]
    fn builtin_parameters_are_valid() {
        let p = RecorderParams::builtin();
        assert!(p.flush_s <= 1.0);
        let bad = BUILTIN_PARAMS.replace("flush_s = 0.5", "flush_s = 2.0");
        assert!(RecorderParams::from_toml(&bad, "x.toml").is_err());
        let unknown = format!("{BUILTIN_PARAMS}\nfrobnicate = 1\n");
        assert!(RecorderParams::from_toml(&unknown, "x.toml").is_err());
    }

    #[test]
    fn segments_are_valid_files_and_finish_merges_them() {
        let dir = scratch("merge");
        let mut rec = LogRecorder::open(&dir, params(10.0, 3600.0)).unwrap();
        let sent: Vec<LogRecord> = (0..350).map(|i| record_at(T0 + i * S / 10, 1 + (i % 2) as u8)).collect();
        for r in &sent {
            rec.record(r.clone()).unwrap();
        }
        // 35 s in 10 s segments: three closed, one open.
        assert_eq!(rec.segments().len(), 4);
        for closed in &rec.segments()[..3] {
            let bytes = std::fs::read(closed).unwrap();
            assert_eq!(mcap::MessageStream::new(&bytes).unwrap().count(), 100);
        }
        let report = rec.finish(None).unwrap();
        let merged = report.merged.unwrap();
        assert_eq!(merged.messages, 350);
        assert!(merged.output.ends_with("match-1765000000.mcap"), "{}", merged.output);
        let bytes = std::fs::read(&merged.output).unwrap();
        // Grouped by channel within each chunk; in time order within a channel.
        let mut records = scan_bytes(&bytes, "m").unwrap().records;
        records.sort_by_key(|r| r.log_time_ns);
        assert_eq!(records, sent);
        assert!(segment_files(&dir).unwrap().is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn rotation_keeps_the_last_hour_on_disk() {
        let dir = scratch("rotate");
        let mut rec = LogRecorder::open(&dir, params(60.0, 3600.0)).unwrap();
        // 90 minutes at one message every 5 s.
        for i in 0..(90 * 12) {
            rec.record(record_at(T0 + i * 5 * S, 1)).unwrap();
        }
        let on_disk = segment_files(&dir).unwrap();
        assert_eq!(on_disk.len(), rec.segments().len());
        // 60 closed minutes plus the open one, nothing older.
        assert!((60..=62).contains(&on_disk.len()), "{}", on_disk.len());
        let oldest = std::fs::read(&on_disk[0].1).unwrap();
        let first = scan_bytes(&oldest, "o").unwrap().records[0].log_time_ns;
        let newest = T0 + (90 * 12 - 1) * 5 * S;
        // Rotation runs as a segment closes: at most two segments more than the hour.
        assert!(newest - first <= 3600 * S + 2 * 60 * S, "{}", (newest - first) / S);
        assert!(newest - first >= 3600 * S - 60 * S, "{}", (newest - first) / S);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_ring_holds_the_last_hour() {
        let dir = scratch("ring");
        let mut rec = LogRecorder::open(&dir, params(60.0, 600.0)).unwrap();
        for i in 0..(20 * 60) {
            rec.record(record_at(T0 + i * S, 1)).unwrap();
        }
        let st = rec.ring().stats();
        let span = st.last_ns.unwrap() - st.first_ns.unwrap();
        // The span, give or take the one block it drops or keeps whole.
        let block = RecorderParams::ns_of(rec.params().ring_block_s);
        assert!(span <= 600 * S + block && span >= 600 * S - block, "{st:?}");
        assert!(st.bytes <= rec.params().ring_max_bytes);
        drop(rec);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_crashed_run_is_recovered_when_the_next_one_opens() {
        let dir = scratch("reopen");
        let mut rec = LogRecorder::open(&dir, params(10.0, 3600.0)).unwrap();
        for i in 0..150 {
            rec.record(record_at(T0 + i * S / 10, 1)).unwrap();
        }
        // A crash: the recorder is never finished (its files are dropped as they are).
        std::mem::forget(rec);
        let rec = LogRecorder::open(&dir, params(10.0, 3600.0)).unwrap();
        let report = rec.recovered_at_start.clone().unwrap();
        assert!(report.output.ends_with("recovered-1765000000.mcap"));
        // All but the unflushed tail: at most flush_s lost.
        assert!(report.messages >= 150 - 10, "{}", report.messages);
        assert!(segment_files(&dir).unwrap().is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
