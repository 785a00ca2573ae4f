//! The agent's side of the monitor's watch (thesis §3.2.1.2): one heartbeat
//! on the local RTDB per loop iteration, saying whether its body is there.
//!
//! The beat does not wait for a sensor frame, so an agent whose simulator
//! or hardware process is gone keeps beating ("no body") and the monitor
//! leaves it alone; it runs again on the first frame of a new body.

use serde::Serialize;
use std::time::{Duration, Instant};
use touchline_agent::frames::Pose2;
use touchline_agent::worldstate::{RobotId, TeamColour};
use touchline_net::rtdb::RtdbError;
use touchline_net::rtdb::heartbeat::{AgentState, HeartbeatPublisher};

use crate::runtime::monitor_params::AgentHeartbeatParams;

/// Whether the body is there: a frame within `no_body_after` of `now`.
pub fn body_state(last_frame: Option<Instant>, now: Instant, no_body_after: Duration) -> AgentState {
    match last_frame {
        Some(t) if now.saturating_duration_since(t) <= no_body_after => AgentState::Running,
        _ => AgentState::NoBody,
    }
}

/// What the heartbeat saw over the agent's run.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct HeartbeatReport {
    pub beats: u64,
    /// Times the body went silent after it had been there.
    pub body_lost: u64,
    /// Times a body came back after going silent.
    pub body_returned: u64,
    /// Dead iceoryx2 nodes of killed processes removed on start.
    pub stale_nodes_removed: u64,
}

/// Counts the body's comings and goings from the states beat in turn.
#[derive(Clone, Debug, Default)]
struct BodyTally {
    seen: bool,
    last: Option<AgentState>,
    lost: u64,
    returned: u64,
}

impl BodyTally {
    fn note(&mut self, state: AgentState) {
        match (self.last, state) {
            (Some(AgentState::Running), AgentState::NoBody) => self.lost += 1,
            (Some(AgentState::NoBody), AgentState::Running) if self.seen => self.returned += 1,
            _ => {}
        }
        self.seen |= state == AgentState::Running;
        self.last = Some(state);
    }
}

pub struct AgentHeartbeat {
    heart: HeartbeatPublisher,
    no_body_after: Duration,
    last_frame: Option<Instant>,
    tally: BodyTally,
}

impl AgentHeartbeat {
    pub fn open(domain: &str, team: TeamColour, id: RobotId, params: &AgentHeartbeatParams) -> Result<Self, RtdbError> {
        Ok(Self {
            heart: HeartbeatPublisher::open(domain, team, id)?,
            no_body_after: Duration::from_secs_f64(params.no_body_after_s),
            last_frame: None,
            tally: BodyTally::default(),
        })
    }

    /// A sensor frame arrived at `now`.
    pub fn frame(&mut self, now: Instant) {
        self.last_frame = Some(now);
    }

    /// Beats once, with the agent's last pose estimate.
    pub fn beat(&mut self, now: Instant, pose: Option<Pose2>) -> Result<AgentState, RtdbError> {
        let state = body_state(self.last_frame, now, self.no_body_after);
        self.tally.note(state);
        self.heart.beat(state, pose)?;
        Ok(state)
    }

    pub fn report(&self) -> HeartbeatReport {
        HeartbeatReport {
            beats: self.heart.count(),
            body_lost: self.tally.lost,
            body_returned: self.tally.returned,
            stale_nodes_removed: self.heart.stale_nodes_removed(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_frame_for_too_long_is_no_body() {
        let t0 = Instant::now();
        let after = Duration::from_millis(200);
        assert_eq!(body_state(None, t0, after), AgentState::NoBody, "before the first frame");
        assert_eq!(body_state(Some(t0), t0 + Duration::from_millis(200), after), AgentState::Running);
        assert_eq!(body_state(Some(t0), t0 + Duration::from_millis(201), after), AgentState::NoBody);
    }

    #[test]
    fn the_tally_counts_losses_and_returns_of_a_body_once_seen() {
        use AgentState::{NoBody, Running};
        let mut t = BodyTally::default();
        // Waiting for the first body is neither.
        for s in [NoBody, NoBody, Running, Running, NoBody, NoBody, Running, NoBody, Running] {
            t.note(s);
        }
        assert_eq!((t.lost, t.returned), (2, 2));
    }
}
