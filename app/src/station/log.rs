//! The station's logging (thesis §6.1.1): everything it receives and sends
//! goes to the always-on recorder and, while one runs, to a manual
//! recording. A failing disk never stops the station: errors are counted.

use serde::Serialize;
use std::path::{Path, PathBuf};
use touchline_net::log::manual::{ManualError, ManualRecorder};
use touchline_net::log::message::LogRecord;
use touchline_net::log::recorder::{LogRecorder, RecorderError, RecorderParams};
use touchline_net::log::ring::{LogRing, RingStats};
use touchline_net::referee::league_monitor::MonitorChannel;
use touchline_net::team::{TeamMessage, unix_now_us};

/// Where the GUI station records when not told: `$TOUCHLINE_LOG_DIR`, or
/// `touchline/logs` in the XDG data directory (`~/.local/share` by default).
pub fn default_log_dir() -> Option<PathBuf> {
    let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    var("TOUCHLINE_LOG_DIR")
        .or_else(|| var("XDG_DATA_HOME").map(|d| d.join("touchline/logs")))
        .or_else(|| var("HOME").map(|h| h.join(".local/share/touchline/logs")))
}

pub struct StationLog {
    recorder: LogRecorder,
    pub manual: ManualRecorder,
    errors: u64,
    last_error: Option<String>,
}

/// What the log did, for `station --headless --json`.
#[derive(Clone, Debug, Serialize)]
pub struct LogSummary {
    pub dir: String,
    pub records: u64,
    pub errors: u64,
    pub last_error: Option<String>,
    /// The merged match file written on exit.
    pub merged: Option<String>,
    pub merged_messages: u64,
    /// A crashed earlier run's segments, rebuilt when this one opened.
    pub recovered_at_start: Option<String>,
    pub ring: RingStats,
}

impl StationLog {
    pub fn open(dir: &Path, params: RecorderParams) -> Result<Self, RecorderError> {
        let manual = ManualRecorder::new(params.clone());
        Ok(StationLog { recorder: LogRecorder::open(dir, params)?, manual, errors: 0, last_error: None })
    }

    fn failed(&mut self, e: impl std::fmt::Display) {
        self.errors += 1;
        self.last_error = Some(e.to_string());
    }

    /// Records a message received (times from the datagram) or sent.
    pub fn record(&mut self, message: &TeamMessage, log_time_ns: u64, publish_time_ns: u64) {
        self.keep(LogRecord::new(message, log_time_ns, publish_time_ns));
    }

    /// Records a datagram the league monitor received at `log_time_ns`, raw.
    pub fn record_monitor(&mut self, channel: MonitorChannel, bytes: &[u8], log_time_ns: u64) {
        self.keep(LogRecord::monitor(channel, bytes, log_time_ns));
    }

    /// Records a camera image received now (a PNG or JPEG file; other bytes are counted as an error).
    pub fn record_image(&mut self, image: &touchline_net::codec::CameraImageMessage) {
        let now = unix_now_us().saturating_mul(1000);
        match LogRecord::image(image.robot, image.camera, &image.png, now, now) {
            Some(record) => self.keep(record),
            None => self.failed(format!("robot {}'s camera image is no PNG or JPEG file", image.robot)),
        }
    }

    fn keep(&mut self, record: LogRecord) {
        if let Err(e) = self.manual.record(&record) {
            self.failed(e);
        }
        if let Err(e) = self.recorder.record(record) {
            self.failed(e);
        }
    }

    /// Records a message the station sends now.
    pub fn record_sent(&mut self, message: &TeamMessage) {
        let now = unix_now_us().saturating_mul(1000);
        self.record(message, now, now);
    }

    /// Flushes when due; call it often.
    pub fn tick(&mut self) {
        let now = unix_now_us().saturating_mul(1000);
        if let Err(e) = self.recorder.tick(now) {
            self.failed(e);
        }
        if let Err(e) = self.manual.tick(now) {
            self.failed(e);
        }
    }

    /// The last hour in memory, for the log player.
    pub fn ring(&self) -> &LogRing {
        self.recorder.ring()
    }

    /// The last hour as a complete MCAP, for the log player.
    pub fn last_hour(&self) -> Result<Vec<u8>, touchline_net::log::ring::RingError> {
        self.recorder.ring().to_mcap(self.recorder.params().merged_options())
    }

    pub fn start_manual(&mut self, work_path: &Path) -> Result<(), ManualError> {
        self.manual.start(work_path, unix_now_us().saturating_mul(1000))
    }

    /// A normal exit: stops a manual recording (left at its work path) and
    /// merges the segments into `to`, or `match-<start>.mcap` in the log directory.
    pub fn finish(mut self, to: Option<&Path>) -> LogSummary {
        if matches!(self.manual.state(), touchline_net::log::manual::ManualState::Recording { .. })
            && let Err(e) = self.manual.stop()
        {
            self.failed(e);
        }
        let dir = self.recorder.dir().display().to_string();
        let records = self.recorder.records();
        let recovered_at_start = self.recorder.recovered_at_start.as_ref().map(|r| r.output.clone());
        let ring = self.recorder.ring().stats();
        let (mut merged, mut merged_messages) = (None::<PathBuf>, 0);
        let (mut errors, mut last_error) = (self.errors, self.last_error.clone());
        match self.recorder.finish(to) {
            Ok(report) => {
                if let Some(m) = report.merged {
                    merged = Some(PathBuf::from(m.output));
                    merged_messages = m.messages;
                }
            }
            Err(e) => {
                errors += 1;
                last_error = Some(e.to_string());
            }
        }
        LogSummary {
            dir,
            records,
            errors,
            last_error,
            merged: merged.map(|p| p.display().to_string()),
            merged_messages,
            recovered_at_start,
            ring,
        }
    }
}
