//! The manual recording of thesis §6.1.1 (start, stop, save), independent of
//! the always-on recorder: its own file, written by the same writer and
//! flushed as often, so a crash mid-recording is recoverable too.

use crate::log::message::LogRecord;
use crate::log::recorder::{LiveFile, RecorderError, RecorderParams};
use std::path::{Path, PathBuf};

/// Where a manual recording stands.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ManualState {
    Idle,
    Recording {
        path: PathBuf,
        messages: u64,
    },
    /// Stopped and complete at `path`, waiting to be saved.
    Stopped {
        path: PathBuf,
        messages: u64,
    },
}

#[derive(Debug, thiserror::Error)]
pub enum ManualError {
    #[error("a recording is already running")]
    AlreadyRecording,
    #[error("no recording is running")]
    NotRecording,
    #[error("no stopped recording to save")]
    NothingToSave,
    #[error(transparent)]
    Recorder(#[from] RecorderError),
    #[error("saving to {path}: {source}")]
    Save { path: String, source: std::io::Error },
}

pub struct ManualRecorder {
    params: RecorderParams,
    live: Option<LiveFile>,
    stopped: Option<(PathBuf, u64)>,
}

impl ManualRecorder {
    pub fn new(params: RecorderParams) -> Self {
        ManualRecorder { params, live: None, stopped: None }
    }

    pub fn state(&self) -> ManualState {
        match (&self.live, &self.stopped) {
            (Some(l), _) => ManualState::Recording { path: l.path.clone(), messages: l.writer.messages() },
            (None, Some((path, messages))) => ManualState::Stopped { path: path.clone(), messages: *messages },
            (None, None) => ManualState::Idle,
        }
    }

    /// Starts recording into `work_path` (a stopped, unsaved recording is kept until saved over).
    pub fn start(&mut self, work_path: &Path, now_ns: u64) -> Result<(), ManualError> {
        if self.live.is_some() {
            return Err(ManualError::AlreadyRecording);
        }
        self.live = Some(LiveFile::create(work_path.to_path_buf(), self.params.live_options(), now_ns)?);
        Ok(())
    }

    /// Records a message if a recording is running.
    pub fn record(&mut self, record: &LogRecord) -> Result<(), ManualError> {
        if let Some(l) = self.live.as_mut() {
            l.write(record)?;
            l.tick(record.log_time_ns, RecorderParams::ns_of(self.params.flush_s))?;
        }
        Ok(())
    }

    pub fn tick(&mut self, now_ns: u64) -> Result<(), ManualError> {
        if let Some(l) = self.live.as_mut() {
            l.tick(now_ns, RecorderParams::ns_of(self.params.flush_s))?;
        }
        Ok(())
    }

    /// Stops: the recording becomes a complete MCAP at its work path.
    pub fn stop(&mut self) -> Result<PathBuf, ManualError> {
        let live = self.live.take().ok_or(ManualError::NotRecording)?;
        let messages = live.writer.messages();
        let path = live.finish()?;
        self.stopped = Some((path.clone(), messages));
        Ok(path)
    }

    /// Moves the stopped recording to `to`.
    pub fn save(&mut self, to: &Path) -> Result<u64, ManualError> {
        let (from, messages) = self.stopped.take().ok_or(ManualError::NothingToSave)?;
        let save_err = |source| ManualError::Save { path: to.display().to_string(), source };
        if std::fs::rename(&from, to).is_err() {
            // Another file system: copy, then remove.
            if let Err(e) = std::fs::copy(&from, to) {
                self.stopped = Some((from, messages));
                return Err(save_err(e));
            }
            let _ = std::fs::remove_file(&from);
        }
        Ok(messages)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::recorder::tests::{S, record_at, scratch};
    use crate::log::recover::scan_bytes;

    #[test]
    fn start_stop_save_keeps_exactly_what_was_recorded() {
        let dir = scratch("manual");
        std::fs::create_dir_all(&dir).unwrap();
        let mut m = ManualRecorder::new(RecorderParams::builtin());
        let t0 = 1_765_000_000 * S;
        // Before start: not recorded.
        m.record(&record_at(t0, 1)).unwrap();
        assert_eq!(m.state(), ManualState::Idle);
        assert!(matches!(m.stop(), Err(ManualError::NotRecording)));
        m.start(&dir.join("work.mcap"), t0).unwrap();
        assert!(matches!(m.start(&dir.join("other.mcap"), t0), Err(ManualError::AlreadyRecording)));
        let kept: Vec<LogRecord> = (1..=30).map(|i| record_at(t0 + i * S / 10, 2)).collect();
        for r in &kept {
            m.record(r).unwrap();
        }
        assert!(matches!(m.state(), ManualState::Recording { messages: 30, .. }));
        m.stop().unwrap();
        // After stop: not recorded.
        m.record(&record_at(t0 + 10 * S, 1)).unwrap();
        let to = dir.join("saved.mcap");
        assert_eq!(m.save(&to).unwrap(), 30);
        assert_eq!(m.state(), ManualState::Idle);
        assert!(matches!(m.save(&to), Err(ManualError::NothingToSave)));
        let bytes = std::fs::read(&to).unwrap();
        let scan = scan_bytes(&bytes, "saved").unwrap();
        assert!(!scan.torn);
        assert_eq!(scan.records, kept);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
