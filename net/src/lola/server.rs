//! LoLA's side of the socket, for the simulator and for tests: listen on a
//! path, send sensor frames, read the client's actuator frames.

use super::actuators::LolaActuators;
use super::decode::LolaDecodeError;
use super::framer::{FrameError, Framer};
use super::sensors::LolaSensors;
use std::io::{ErrorKind, Read, Write};
use std::os::unix::fs::FileTypeExt;
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[derive(Debug, thiserror::Error)]
pub enum LolaServerError {
    #[error("{path}: {source}")]
    Bind { path: PathBuf, source: std::io::Error },
    #[error("{path} exists and is not a socket; not replacing it")]
    NotASocket { path: PathBuf },
    #[error("the client closed the socket")]
    Closed,
    #[error("bad actuator frame: {0}")]
    Decode(#[from] LolaDecodeError),
    #[error("garbage from the client: {0}")]
    Framing(#[from] FrameError),
    #[error("LoLA server socket: {0}")]
    Io(#[from] std::io::Error),
}

/// A listening socket; removes its file when dropped.
pub struct LolaServer {
    listener: UnixListener,
    path: PathBuf,
}

impl LolaServer {
    /// Listens on `path`, replacing a stale socket file left there (never
    /// any other kind of file).
    pub fn bind(path: impl AsRef<Path>) -> Result<Self, LolaServerError> {
        let path = path.as_ref().to_path_buf();
        if let Ok(meta) = std::fs::symlink_metadata(&path) {
            if !meta.file_type().is_socket() {
                return Err(LolaServerError::NotASocket { path });
            }
            std::fs::remove_file(&path).map_err(|source| LolaServerError::Bind { path: path.clone(), source })?;
        }
        let listener =
            UnixListener::bind(&path).map_err(|source| LolaServerError::Bind { path: path.clone(), source })?;
        Ok(LolaServer { listener, path })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A client if one is waiting, without blocking (a server that must
    /// also notice when to stop polls this).
    pub fn try_accept(&self, max_frame: usize) -> Result<Option<LolaServerConn>, LolaServerError> {
        self.listener.set_nonblocking(true)?;
        let accepted = self.listener.accept();
        self.listener.set_nonblocking(false)?;
        match accepted {
            Ok((stream, _)) => {
                stream.set_nonblocking(false)?;
                Ok(Some(LolaServerConn { stream, framer: Framer::new(max_frame), sent_at: None, reply_latency: None }))
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => Ok(None),
            Err(e) => Err(e.into()),
        }
    }

    /// Waits for one client.
    pub fn accept(&self, max_frame: usize) -> Result<LolaServerConn, LolaServerError> {
        let (stream, _) = self.listener.accept()?;
        Ok(LolaServerConn { stream, framer: Framer::new(max_frame), sent_at: None, reply_latency: None })
    }
}

impl Drop for LolaServer {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// One connected client.
pub struct LolaServerConn {
    stream: UnixStream,
    framer: Framer,
    sent_at: Option<Instant>,
    reply_latency: Option<Duration>,
}

impl LolaServerConn {
    pub fn send_sensors(&mut self, sensors: &LolaSensors) -> Result<(), LolaServerError> {
        self.send_raw(&sensors.encode())?;
        self.sent_at = Some(Instant::now());
        Ok(())
    }

    /// From the last sensor frame sent to the first whole actuator frame
    /// read after it: how long the client took to answer, as LoLA sees it
    /// (issue 21's figure: p99 ≤ 2 ms).
    pub fn reply_latency(&self) -> Option<Duration> {
        self.reply_latency
    }

    /// Any bytes, for tests of bad input.
    pub fn send_raw(&mut self, bytes: &[u8]) -> Result<(), LolaServerError> {
        self.stream.write_all(bytes).map_err(|e| match e.kind() {
            ErrorKind::BrokenPipe | ErrorKind::ConnectionReset => LolaServerError::Closed,
            _ => LolaServerError::Io(e),
        })
    }

    /// The next actuator frame within `timeout`, or `Ok(None)`.
    pub fn receive_actuators(&mut self, timeout: Duration) -> Result<Option<LolaActuators>, LolaServerError> {
        let deadline = Instant::now() + timeout;
        let mut buf = [0u8; 4096];
        loop {
            if let Some(frame) = self.framer.next_frame() {
                if let Some(sent) = self.sent_at.take() {
                    self.reply_latency = Some(sent.elapsed());
                }
                return Ok(Some(LolaActuators::decode(&frame?)?.0));
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            self.stream.set_read_timeout(Some(left))?;
            match self.stream.read(&mut buf) {
                Ok(0) => return Err(LolaServerError::Closed),
                Ok(n) => self.framer.push(&buf[..n]),
                Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted) => {}
                Err(e) if e.kind() == ErrorKind::ConnectionReset => return Err(LolaServerError::Closed),
                Err(e) => return Err(e.into()),
            }
        }
    }
}
