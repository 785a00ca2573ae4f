//! A window's source that is still being found: the GUI listens for the
//! team's robots, and hosts a match when there are none, on a thread, so
//! that the window draws its first frame at once instead of after the
//! listening and the match's start. Until the source is ready the window
//! shows an empty field and says what it is doing.

use crate::gui::ViewSource;
use crate::referee::manual::RefereeCall;
use crate::remote::team_control::ControlCommand;
use crate::station::RemoteCommand;
use crate::station::view::StationView;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, TryRecvError, channel};
use touchline_agent::league::LeagueProfile;
use touchline_agent::worldstate::RobotId;

/// What the status corner says while the source starts.
const STARTING: &str = "looking for the team's robots…";
const NOT_YET: &str = "the window's source is still starting";

pub struct DeferredSource {
    pending: Option<Receiver<Result<Box<dyn ViewSource>, String>>>,
    source: Option<Box<dyn ViewSource>>,
    /// The view shown until then: the league's empty field.
    waiting: StationView,
}

impl DeferredSource {
    /// Starts `find` on a thread; `league` is the field drawn until it answers.
    pub fn start(
        league: Arc<LeagueProfile>,
        find: impl FnOnce() -> Result<Box<dyn ViewSource>, String> + Send + 'static,
    ) -> Self {
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            // The window may have closed meanwhile and dropped the receiver.
            let _ = tx.send(find());
        });
        let mut waiting = StationView::empty(league);
        waiting.source = STARTING.into();
        DeferredSource { pending: Some(rx), source: None, waiting }
    }

    /// The source, once it has started.
    fn ready(&mut self) -> Option<&mut Box<dyn ViewSource>> {
        if let Some(rx) = &self.pending {
            match rx.try_recv() {
                Ok(Ok(source)) => {
                    self.source = Some(source);
                    self.pending = None;
                }
                Ok(Err(e)) => {
                    eprintln!("touchline: no source for the window: {e}");
                    self.waiting.source = format!("no source: {e}");
                    self.pending = None;
                }
                Err(TryRecvError::Empty) => {}
                Err(TryRecvError::Disconnected) => {
                    self.waiting.source = "no source: its start failed".into();
                    self.pending = None;
                }
            }
        }
        self.source.as_mut()
    }

    /// Whether the source has started.
    pub fn is_ready(&mut self) -> bool {
        self.ready().is_some()
    }
}

impl ViewSource for DeferredSource {
    fn snapshot(&mut self) -> StationView {
        match self.ready() {
            Some(s) => s.snapshot(),
            None => self.waiting.clone(),
        }
    }

    fn command(&mut self, command: ControlCommand) {
        if let Some(s) = self.ready() {
            s.command(command);
        }
    }

    fn referee(&mut self, call: RefereeCall) -> Result<(), String> {
        self.ready().ok_or_else(|| NOT_YET.to_string())?.referee(call)
    }

    fn last_hour(&mut self) -> Result<Vec<u8>, String> {
        self.ready().ok_or_else(|| NOT_YET.to_string())?.last_hour()
    }

    fn remote(&mut self, command: RemoteCommand) -> Result<(), String> {
        self.ready().ok_or_else(|| NOT_YET.to_string())?.remote(command)
    }

    fn log_images(&mut self, request: Option<crate::station::image_log::ImageLogRequest>) -> Result<(), String> {
        match self.ready() {
            Some(s) => s.log_images(request),
            None if request.is_none() => Ok(()),
            None => Err(NOT_YET.to_string()),
        }
    }

    fn push_joint(&mut self, robot: RobotId, joint: &str, angle: f64) -> Result<(), String> {
        self.ready().ok_or_else(|| NOT_YET.to_string())?.push_joint(robot, joint, angle)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Named(StationView);

    impl ViewSource for Named {
        fn snapshot(&mut self) -> StationView {
            self.0.clone()
        }
    }

    #[test]
    fn the_empty_field_shows_until_the_source_has_started_then_the_source() {
        let league = crate::setup::Setup::load(None).unwrap().profile;
        let (go, wait) = channel::<()>();
        let mut view = StationView::empty(league.clone());
        view.source = "found".into();
        let mut deferred = DeferredSource::start(league, move || {
            wait.recv().map_err(|e| e.to_string())?;
            Ok(Box::new(Named(view)) as Box<dyn ViewSource>)
        });
        assert_eq!(deferred.snapshot().source, STARTING);
        assert!(deferred.last_hour().is_err());
        go.send(()).unwrap();
        let end = std::time::Instant::now() + std::time::Duration::from_secs(10);
        while !deferred.is_ready() {
            assert!(std::time::Instant::now() < end, "the source never started");
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert_eq!(deferred.snapshot().source, "found");
    }

    #[test]
    fn a_source_that_fails_to_start_says_why() {
        let league = crate::setup::Setup::load(None).unwrap().profile;
        let mut deferred = DeferredSource::start(league, || Err("the port is taken".into()));
        let end = std::time::Instant::now() + std::time::Duration::from_secs(10);
        while deferred.snapshot().source == STARTING {
            assert!(std::time::Instant::now() < end);
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert_eq!(deferred.snapshot().source, "no source: the port is taken");
    }
}
