//! What the basestation knows at one instant: the snapshot every panel draws.
//! It is filled by a live team-network receiver or, later, by a log player.

use std::collections::BTreeMap;
use std::sync::Arc;
use touchline_agent::detail::WorldModelDetail;
use touchline_agent::league::LeagueProfile;
use touchline_agent::messages::RefereeSignal;
use touchline_agent::worldstate::{RobotId, SharedState};
use touchline_sim::GroundTruth;

/// One robot as the station last heard it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RobotEntry {
    pub shared: SharedState,
    /// Datagrams received from this robot.
    pub messages: u64,
    /// Time since its last datagram, ms.
    pub staleness_ms: f64,
    /// Sender timestamp to receipt of the last datagram, ms.
    pub latency_ms: f64,
    /// How it built its latest world model, when it sent one.
    pub detail: Option<WorldModelDetail>,
}

/// The station's whole picture of the team.
#[derive(Clone, Debug)]
pub struct StationView {
    pub league: Arc<LeagueProfile>,
    pub robots: BTreeMap<RobotId, RobotEntry>,
    /// Shared states received, all robots.
    pub messages: u64,
    /// World-model details received, all robots.
    pub details: u64,
    /// Datagrams dropped as malformed.
    pub decode_errors: u64,
    /// Latest referee call heard from the team, if any.
    pub referee: Option<RefereeSignal>,
    /// The simulator's ground truth, in the team's field frame, when the
    /// station hosts the simulator itself (embedded mode).
    pub truth: Option<GroundTruth>,
    /// Seconds since the source started.
    pub time: f64,
    /// The coach's latest cover duties.
    pub coach: Vec<touchline_agent::play::coach::CoverAssignment>,
    /// What the operator has set through team control.
    pub control: crate::remote::team_control::TeamControl,
    /// Where the view comes from, for the status corner (live, embedded, a log).
    pub source: String,
    /// The SPL's team-message budget as heard; `None` in the MSL.
    pub team_messages: Option<crate::station::team_message_meter::TeamMessageMeter>,
    /// Each MSL robot's latest body and cursor state (thesis §6.1.2).
    pub telemetry: BTreeMap<RobotId, touchline_agent::remote::msl_telemetry::MslTelemetry>,
    /// Each remote-controlled humanoid's newest telemetry (§6.2.1, §6.2.4).
    pub humanoid: BTreeMap<RobotId, touchline_agent::humanoid::humanoid_remote::HumanoidTelemetry>,
    /// The league monitor's picture of both teams, when the station monitors a GameController.
    pub league_monitor: Option<crate::station::league_monitor::LeagueMonitorView>,
    /// Each humanoid's newest camera image asked for (the calibration panel's live feed).
    pub camera_images: BTreeMap<RobotId, touchline_net::codec::CameraImageMessage>,
}

impl StationView {
    pub fn empty(league: Arc<LeagueProfile>) -> Self {
        Self {
            league,
            robots: BTreeMap::new(),
            messages: 0,
            details: 0,
            decode_errors: 0,
            referee: None,
            truth: None,
            time: 0.0,
            coach: Vec::new(),
            control: Default::default(),
            team_messages: None,
            source: String::new(),
            telemetry: BTreeMap::new(),
            humanoid: BTreeMap::new(),
            league_monitor: None,
            camera_images: BTreeMap::new(),
        }
    }
}

/// "Cyan 1 : 0 Magenta · Play · KickOff (Cyan)".
pub fn referee_text(s: &RefereeSignal) -> String {
    let kicker = s.kicker.map_or_else(String::new, |k| format!(" ({k:?})"));
    format!("Cyan {} : {} Magenta · {:?} · {:?}{kicker}", s.score_cyan, s.score_magenta, s.phase, s.set_piece)
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::messages::{RefereePhase, SetPiece};
    use touchline_agent::worldstate::TeamColour;

    #[test]
    fn referee_text_shows_score_phase_and_kicker() {
        let s = RefereeSignal {
            phase: RefereePhase::Play,
            set_piece: SetPiece::KickOff,
            kicker: Some(TeamColour::Cyan),
            score_cyan: 1,
            score_magenta: 0,
            penalized: false,
        };
        assert_eq!(referee_text(&s), "Cyan 1 : 0 Magenta · Play · KickOff (Cyan)");
    }
}
