//! Replaying a recorded log (thesis §6.1.1, the basestation's log player):
//! the station's picture at any instant of an MCAP, rebuilt from the newest
//! message of every channel at that instant, exactly as the live station
//! built it from the datagrams; and the moments an operator jumps to: goals,
//! referee calls and robots' anomalies.

use crate::remote::team_control::TeamControl;
use crate::station::league_monitor::LeagueMonitorView;
use crate::station::view::{RobotEntry, StationView};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::league::LeagueProfile;
use touchline_agent::messages::RefereeSignal;
use touchline_agent::worldstate::{RobotId, SharedState};
use touchline_net::codec::RobotSetup;
use touchline_net::log::message::{LogRecord, Topic};
use touchline_net::log::reader::{LogReadError, LogReader};
use touchline_net::referee::league_monitor::read_datagram;
use touchline_net::team::TeamMessage;
use touchline_widgets::team_table::{Anomaly, TeamRow, TeamTableStyle, anomalies};

const BUILTIN_PARAMS: &str = include_str!("../../../assets/station/player.toml");
const NS_PER_S: f64 = 1e9;
const NS_PER_MS: f64 = 1e6;
/// Set-up records looked back through for each robot's newest: the station
/// sends one per robot per round, so a few rounds cover a whole team.
const SETUP_LOOKBACK: usize = 64;

/// The player's steps and speeds (`assets/station/player.toml`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlayerParams {
    pub frame_s: f64,
    pub short_step_s: f64,
    pub long_step_s: f64,
    pub speeds: Vec<f64>,
    pub anomaly_merge_s: f64,
}

impl PlayerParams {
    pub fn from_toml(text: &str, source: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source)?;
        for (name, v) in [
            ("frame_s", p.frame_s),
            ("short_step_s", p.short_step_s),
            ("long_step_s", p.long_step_s),
            ("anomaly_merge_s", p.anomaly_merge_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(source, format!("{name} {v} s must be positive")));
            }
        }
        if p.speeds.is_empty() || p.speeds.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(invalid(source, "speeds must be positive, and at least one"));
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN_PARAMS, "assets/station/player.toml")
            .expect("the built-in player parameters are checked by a test")
    }
}

/// Where a replayed log came from, so another reader (the plots' sampler,
/// the markers) can open it again without the player's.
#[derive(Clone, Debug)]
pub enum LogOrigin {
    File(std::path::PathBuf),
    /// An MCAP held in memory, such as the station's last hour.
    Memory {
        bytes: Arc<Vec<u8>>,
        name: String,
    },
}

#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    #[error("{0}")]
    Read(#[from] LogReadError),
    #[error("the log holds no Touchline messages")]
    Empty,
}

/// What a timeline marker marks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkerKind {
    Goal,
    Referee,
    Anomaly,
}

/// A moment worth jumping to.
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    pub time_ns: u64,
    pub kind: MarkerKind,
    /// What happened, for the marker's tooltip.
    pub text: String,
}

/// A log opened for replay.
pub struct LogReplay {
    reader: LogReader,
    league: Arc<LeagueProfile>,
    /// What the status corner calls it: the file, or "the last hour".
    name: String,
    start_ns: u64,
    end_ns: u64,
    /// The league monitor's picture as far as it was last replayed.
    monitor: Option<MonitorReplay>,
}

/// The league monitor's picture after the first `next` records of
/// `/station/monitor`: it adds up the whole match (robots first heard,
/// counts, largest messages), so playing forward only feeds the records
/// since, and a seek back starts again from the first.
struct MonitorReplay {
    next: usize,
    view: LeagueMonitorView,
}

impl LogReplay {
    pub fn open(path: &Path, league: Arc<LeagueProfile>) -> Result<Self, ReplayError> {
        let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        Self::new(LogReader::open(path)?, format!("log {name}"), league)
    }

    /// A complete MCAP in memory, such as the station's last hour.
    pub fn from_bytes(bytes: Vec<u8>, name: &str, league: Arc<LeagueProfile>) -> Result<Self, ReplayError> {
        Self::new(LogReader::from_bytes(bytes)?, name.to_string(), league)
    }

    fn new(reader: LogReader, name: String, league: Arc<LeagueProfile>) -> Result<Self, ReplayError> {
        let (Some(start_ns), Some(end_ns)) = (reader.start_ns(), reader.end_ns()) else {
            return Err(ReplayError::Empty);
        };
        Ok(LogReplay { reader, league, name, start_ns, end_ns, monitor: None })
    }

    /// Opens `origin` again, for a reader of its own.
    pub fn reopen(origin: &LogOrigin, league: Arc<LeagueProfile>) -> Result<Self, ReplayError> {
        match origin {
            LogOrigin::File(path) => Self::open(path, league),
            LogOrigin::Memory { bytes, name } => Self::from_bytes(bytes.as_ref().clone(), name, league),
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn start_ns(&self) -> u64 {
        self.start_ns
    }

    pub fn end_ns(&self) -> u64 {
        self.end_ns
    }

    pub fn reader_mut(&mut self) -> &mut LogReader {
        &mut self.reader
    }

    /// The station's picture at `time_ns` (clamped to the log): every robot
    /// as last heard, with its staleness and latency then, the last referee
    /// call, coach duties and team control sent.
    pub fn view_at(&mut self, time_ns: u64) -> Result<StationView, ReplayError> {
        let t = time_ns.clamp(self.start_ns, self.end_ns);
        let frame = self.reader.seek(t)?;
        let mut view = StationView::empty(self.league.clone());
        let mut details = Vec::new();
        // The league monitor's datagrams and camera images are no team messages.
        for record in frame.latest.iter().filter(|r| !matches!(r.topic, Topic::Monitor | Topic::Image(..))) {
            let count = self.reader.index_at(record.topic, t).map_or(0, |i| i as u64 + 1);
            let Ok(message) = record.decode() else {
                view.decode_errors += 1;
                continue;
            };
            match message {
                TeamMessage::Shared(state) => {
                    view.messages += count;
                    view.robots.insert(state.robot.id, entry(state, record, t, count));
                }
                TeamMessage::Detail(detail) => {
                    view.details += count;
                    details.push(detail);
                }
                TeamMessage::Referee(relay) => view.referee = Some(RefereeSignal { penalized: false, ..relay.signal }),
                TeamMessage::Coach(coach) => view.coach = coach.assignments,
                TeamMessage::MslTelemetry(t) => {
                    view.telemetry.insert(t.robot, t);
                }
                TeamMessage::HumanoidTelemetry(t) => {
                    view.humanoid.insert(t.robot, t);
                }
                TeamMessage::Setup(_)
                | TeamMessage::Joints(_)
                | TeamMessage::SlotPlay(_)
                | TeamMessage::Cursor(_)
                | TeamMessage::CameraRequest(_) => {}
            }
        }
        // As live: a detail only adds layers to a robot already heard from.
        for detail in details {
            if let Some(e) = view.robots.get_mut(&detail.robot) {
                e.detail = Some(detail);
            }
        }
        view.control = TeamControl::replayed(&self.newest_setups(t)?);
        view.league_monitor = self.monitor_at(t)?;
        view.time = (t - self.start_ns) as f64 / NS_PER_S;
        view.source = self.name.clone();
        Ok(view)
    }

    /// The league monitor's picture at `t`, read through the same decoder
    /// as live; `None` when the log has no monitor channel.
    fn monitor_at(&mut self, t: u64) -> Result<Option<LeagueMonitorView>, ReplayError> {
        if self.reader.times(Topic::Monitor).is_empty() {
            return Ok(None);
        }
        let upto = self.reader.index_at(Topic::Monitor, t).map_or(0, |i| i + 1);
        let mut replay = match self.monitor.take() {
            Some(m) if m.next <= upto => m,
            _ => MonitorReplay { next: 0, view: LeagueMonitorView::default() },
        };
        for i in replay.next..upto {
            let Some(record) = self.reader.message(Topic::Monitor, i)? else { continue };
            let Ok((channel, bytes)) = record.decode_monitor() else { continue };
            let heard = read_datagram(channel, &bytes);
            replay.view.take(channel, heard.as_ref(), record.log_time_ns as f64 / NS_PER_S);
        }
        replay.next = upto;
        replay.view.mark_shown(t as f64 / NS_PER_S);
        let view = replay.view.clone();
        self.monitor = Some(replay);
        Ok(Some(view))
    }

    /// The newest set-up the station had sent each robot by `t`.
    fn newest_setups(&mut self, t: u64) -> Result<Vec<RobotSetup>, ReplayError> {
        let mut newest: BTreeMap<RobotId, RobotSetup> = BTreeMap::new();
        let Some(last) = self.reader.index_at(Topic::Setup, t) else { return Ok(Vec::new()) };
        for i in (last.saturating_sub(SETUP_LOOKBACK)..=last).rev() {
            if let Some(record) = self.reader.message(Topic::Setup, i)?
                && let Ok(TeamMessage::Setup(setup)) = record.decode()
            {
                newest.entry(setup.robot).or_insert(setup);
            }
        }
        Ok(newest.into_values().collect())
    }

    /// Every goal, change of the referee's call and robot anomaly in the
    /// log, in time order. It decodes every record once, so callers with
    /// long logs run it off the UI thread on their own reader.
    pub fn markers(reader: &mut LogReader, params: &PlayerParams) -> Result<Vec<Marker>, ReplayError> {
        let mut markers = referee_markers(reader)?;
        for topic in reader.topics() {
            if let Topic::Shared(id) = topic {
                markers.extend(anomaly_markers(reader, id, params)?);
            }
        }
        markers.sort_by_key(|m| m.time_ns);
        Ok(markers)
    }
}

fn entry(shared: SharedState, record: &LogRecord, t: u64, messages: u64) -> RobotEntry {
    RobotEntry {
        shared,
        messages,
        staleness_ms: t.saturating_sub(record.log_time_ns) as f64 / NS_PER_MS,
        latency_ms: (record.log_time_ns as i128 - record.publish_time_ns as i128) as f64 / NS_PER_MS,
        detail: None,
    }
}

/// A goal wherever a score rises; a referee marker wherever the call changes.
fn referee_markers(reader: &mut LogReader) -> Result<Vec<Marker>, ReplayError> {
    let mut markers = Vec::new();
    let mut last: Option<RefereeSignal> = None;
    for i in 0..reader.times(Topic::Referee).len() {
        let Some(record) = reader.message(Topic::Referee, i)? else { continue };
        let Ok(TeamMessage::Referee(relay)) = record.decode() else { continue };
        // The station relays one call to every robot; only the call itself matters here.
        let signal = RefereeSignal { penalized: false, ..relay.signal };
        let time_ns = record.log_time_ns;
        if let Some(prev) = last {
            for (team, before, now) in
                [("Cyan", prev.score_cyan, signal.score_cyan), ("Magenta", prev.score_magenta, signal.score_magenta)]
            {
                if now > before {
                    let text = format!("Goal {team}: {} : {}", signal.score_cyan, signal.score_magenta);
                    markers.push(Marker { time_ns, kind: MarkerKind::Goal, text });
                }
            }
        }
        let call_changed =
            last.is_none_or(|p| (p.phase, p.set_piece, p.kicker) != (signal.phase, signal.set_piece, signal.kicker));
        if call_changed {
            let text = format!("Referee: {}", crate::station::view::referee_text(&signal));
            markers.push(Marker { time_ns, kind: MarkerKind::Referee, text });
        }
        last = Some(signal);
    }
    Ok(markers)
}

/// Where robot `id` went quiet for longer than the stale limit, and where
/// each of its faults began; a fault back within the merge time is not marked again.
fn anomaly_markers(reader: &mut LogReader, id: RobotId, params: &PlayerParams) -> Result<Vec<Marker>, ReplayError> {
    let topic = Topic::Shared(id);
    let style = TeamTableStyle::default();
    let merge_ns = (params.anomaly_merge_s * NS_PER_S) as u64;
    let stale_ns = (touchline_widgets::team_table::STALE_AFTER_MS * NS_PER_MS) as u64;
    let mut markers = Vec::new();
    let mut last_marked: BTreeMap<&'static str, u64> = BTreeMap::new();
    let mut active: Vec<Anomaly> = Vec::new();
    let mut mark = |markers: &mut Vec<Marker>, anomaly: Anomaly, time_ns: u64| {
        let recent = last_marked.get(anomaly.tag()).is_some_and(|&t| time_ns.saturating_sub(t) < merge_ns);
        if !recent {
            let text = format!("Robot {id}: {}", anomaly.explanation());
            markers.push(Marker { time_ns, kind: MarkerKind::Anomaly, text });
        }
        last_marked.insert(anomaly.tag(), time_ns);
    };
    let times = reader.times(topic).to_vec();
    for pair in times.windows(2) {
        if pair[1] - pair[0] > stale_ns {
            mark(&mut markers, Anomaly::Stale, pair[0] + stale_ns);
        }
    }
    for i in 0..times.len() {
        let Some(record) = reader.message(topic, i)? else { continue };
        let Ok(TeamMessage::Shared(state)) = record.decode() else { continue };
        let now: Vec<Anomaly> = anomalies(&TeamRow { state: &state, staleness_ms: 0.0 }, &style)
            .into_iter()
            .filter(|a| a.is_fault() && *a != Anomaly::Stale)
            .collect();
        for a in &now {
            if !active.contains(a) {
                mark(&mut markers, *a, record.log_time_ns);
            }
        }
        active = now;
    }
    Ok(markers)
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::messages::{RefereePhase, SetPiece};
    use touchline_agent::worldstate::TeamColour;
    use touchline_net::codec::RefereeRelay;
    use touchline_net::log::recorder::RecorderParams;
    use touchline_net::log::writer::{LogWriter, WriterOptions};

    fn options() -> WriterOptions {
        RecorderParams::builtin().merged_options()
    }

    const MS: u64 = 1_000_000;
    const T0: u64 = 1_700_000_000_000_000_000;

    fn league() -> Arc<LeagueProfile> {
        Arc::new(LeagueProfile::from_toml(include_str!("../../../assets/leagues/msl.toml"), "msl.toml").unwrap())
    }

    fn shared(id: RobotId, x: f64) -> SharedState {
        let mut s = SharedState::default();
        s.robot.id = id;
        s.robot.pose.position.x = x;
        s.robot.battery = 1.0;
        s
    }

    fn referee(phase: RefereePhase, cyan: u8) -> TeamMessage {
        let signal = RefereeSignal {
            phase,
            set_piece: SetPiece::KickOff,
            kicker: Some(TeamColour::Magenta),
            score_cyan: cyan,
            score_magenta: 0,
            penalized: false,
        };
        TeamMessage::Referee(RefereeRelay { robot: 1, signal })
    }

    /// Robot 1 at 10 Hz for 3 s, moving; robot 2 quiet from 1 s to 2 s; a goal at 1.5 s.
    fn log() -> Vec<u8> {
        let mut w = LogWriter::new(std::io::Cursor::new(Vec::new()), options()).unwrap();
        for k in 0..30u64 {
            let t = T0 + k * 100 * MS;
            w.write(&LogRecord::new(&TeamMessage::Shared(shared(1, k as f64 * 0.1)), t, t - 2 * MS)).unwrap();
            if !(10..20).contains(&k) {
                let mut s = shared(2, -1.0);
                s.robot.flags.lost = (25..27).contains(&k);
                w.write(&LogRecord::new(&TeamMessage::Shared(s), t, t)).unwrap();
            }
            if k % 5 == 0 {
                let phase = if k < 15 { RefereePhase::Play } else { RefereePhase::Stop };
                w.write(&LogRecord::new(&referee(phase, u8::from(k >= 15)), t, t)).unwrap();
            }
        }
        w.finish().unwrap().into_inner()
    }

    #[test]
    fn the_builtin_parameters_load_and_bad_ones_are_refused() {
        let p = PlayerParams::builtin();
        assert!((p.frame_s - 0.1).abs() < 1e-12);
        let bad = BUILTIN_PARAMS.replace("frame_s = 0.1", "frame_s = 0");
        assert!(PlayerParams::from_toml(&bad, "x").unwrap_err().to_string().contains("frame_s"));
    }

    #[test]
    fn the_view_at_an_instant_is_what_the_station_last_heard_then() {
        let mut replay = LogReplay::from_bytes(log(), "test log", league()).unwrap();
        let view = replay.view_at(T0 + 1550 * MS).unwrap();
        // Robot 1's 16th record (1.5 s) is the newest, 50 ms old.
        let r1 = &view.robots[&1];
        assert!((r1.shared.robot.pose.position.x - 1.5).abs() < 1e-9);
        assert_eq!(r1.messages, 16);
        assert!((r1.staleness_ms - 50.0).abs() < 1e-6);
        assert!((r1.latency_ms - 2.0).abs() < 1e-6);
        // Robot 2 went quiet after 0.9 s: 650 ms stale.
        assert!((view.robots[&2].staleness_ms - 650.0).abs() < 1e-6);
        assert_eq!(view.messages, 16 + 10);
        let call = view.referee.unwrap();
        assert_eq!((call.phase, call.score_cyan), (RefereePhase::Stop, 1));
        assert!((view.time - 1.55).abs() < 1e-9);
        assert_eq!(view.source, "test log");
    }

    #[test]
    fn the_league_monitor_is_replayed_from_its_raw_datagrams_forward_and_back() {
        use touchline_net::referee::gamecontroller::ReturnPacket;
        use touchline_net::referee::gamecontroller::monitor::{ForwardedStatus, encode_forwarded_status};
        use touchline_net::referee::league_monitor::MonitorChannel;
        let status = |team: u8, player: u8, x_mm: f32| {
            let status = ReturnPacket {
                player_number: player,
                team_number: team,
                fallen: false,
                pose: [x_mm, 0.0, 0.0],
                ball_age: -1.0,
                ball: [0.0; 2],
            };
            let f = ForwardedStatus { robot_address: std::net::Ipv4Addr::new(127, 0, team, player), status };
            encode_forwarded_status(&f).to_vec()
        };
        let mut w = LogWriter::new(std::io::Cursor::new(Vec::new()), options()).unwrap();
        w.write(&LogRecord::new(&TeamMessage::Shared(shared(1, 0.0)), T0, T0)).unwrap();
        // Team 5's robot 1 from 0 s, team 12's robot 2 from 1 s; one bad datagram at 1.5 s.
        for k in 0..20u64 {
            let t = T0 + k * 100 * MS;
            w.write(&LogRecord::monitor(MonitorChannel::Status, &status(5, 1, k as f32 * 100.0), t)).unwrap();
            if k >= 10 {
                w.write(&LogRecord::monitor(MonitorChannel::Status, &status(12, 2, -1000.0), t)).unwrap();
            }
            if k == 15 {
                w.write(&LogRecord::monitor(MonitorChannel::Status, b"bad", t)).unwrap();
            }
        }
        let mut replay = LogReplay::from_bytes(w.finish().unwrap().into_inner(), "m", league()).unwrap();
        let at = |replay: &mut LogReplay, ms: u64| replay.view_at(T0 + ms * MS).unwrap().league_monitor.unwrap();
        let early = at(&mut replay, 550);
        assert_eq!(early.robots.keys().copied().collect::<Vec<_>>(), vec![(5, 1)]);
        assert!((early.robots[&(5, 1)].pose.position.x - 0.5).abs() < 1e-9);
        let late = at(&mut replay, 1950);
        assert_eq!(late.robots.keys().copied().collect::<Vec<_>>(), vec![(5, 1), (12, 2)]);
        assert_eq!((late.status_packets, late.status_errors.wrong_length), (30, 1));
        assert_eq!(late.robots[&(12, 2)].first_heard, (T0 + 1000 * MS) as f64 / NS_PER_S);
        // Back again: the same picture as the first time there.
        let back = at(&mut replay, 550);
        assert_eq!((back.status_packets, back.robots.len()), (early.status_packets, 1));
        // The monitor's channel is no team message: nothing counted as an error.
        assert_eq!(replay.view_at(T0 + 550 * MS).unwrap().decode_errors, 0);
    }

    #[test]
    fn times_outside_the_log_show_its_first_or_last_instant() {
        let mut replay = LogReplay::from_bytes(log(), "t", league()).unwrap();
        assert_eq!(replay.view_at(0).unwrap().robots[&1].messages, 1);
        let end = replay.view_at(u64::MAX).unwrap();
        assert_eq!(end.robots[&1].messages, 30);
        assert!((end.time - 2.9).abs() < 1e-9);
    }

    #[test]
    fn markers_show_the_goal_the_calls_and_each_anomaly_once() {
        let mut reader = LogReader::from_bytes(log()).unwrap();
        let markers = LogReplay::markers(&mut reader, &PlayerParams::builtin()).unwrap();
        let at = |kind| markers.iter().filter(|m| m.kind == kind).map(|m| (m.time_ns - T0) / MS).collect::<Vec<_>>();
        assert_eq!(at(MarkerKind::Goal), vec![1500]);
        // The first call, and the change from Play to Stop.
        assert_eq!(at(MarkerKind::Referee), vec![0, 1500]);
        // Robot 2: stale 500 ms after its record at 0.9 s; lost at 2.5 s.
        assert_eq!(at(MarkerKind::Anomaly), vec![1400, 2500]);
        assert!(markers.iter().any(|m| m.text.starts_with("Robot 2: Localization lost")));
        assert!(markers.iter().any(|m| m.text == "Goal Cyan: 1 : 0"));
    }

    #[test]
    fn a_flickering_fault_is_marked_once_within_the_merge_time() {
        let mut w = LogWriter::new(std::io::Cursor::new(Vec::new()), options()).unwrap();
        for k in 0..40u64 {
            let t = T0 + k * 100 * MS;
            let mut s = shared(3, 0.0);
            s.robot.flags.fallen = k % 4 == 0;
            w.write(&LogRecord::new(&TeamMessage::Shared(s), t, t)).unwrap();
        }
        let mut reader = LogReader::from_bytes(w.finish().unwrap().into_inner()).unwrap();
        let markers = LogReplay::markers(&mut reader, &PlayerParams::builtin()).unwrap();
        assert_eq!(markers.len(), 1, "{markers:?}");
    }

    #[test]
    fn a_file_that_is_no_log_is_refused_with_the_reason() {
        let garbage = b"not an mcap file at all".to_vec();
        assert!(matches!(LogReplay::from_bytes(garbage, "g", league()), Err(ReplayError::Read(_))));
        let mut truncated = log();
        truncated.truncate(truncated.len() / 2);
        assert!(LogReplay::from_bytes(truncated, "t", league()).is_err());
        let missing = LogReplay::open(Path::new("/nonexistent/touchline.mcap"), league());
        assert!(missing.err().is_some_and(|e| e.to_string().contains("touchline.mcap")));
    }

    #[test]
    fn an_empty_log_is_refused() {
        let w = LogWriter::new(std::io::Cursor::new(Vec::new()), options()).unwrap();
        assert!(matches!(
            LogReplay::from_bytes(w.finish().unwrap().into_inner(), "e", league()),
            Err(ReplayError::Empty)
        ));
    }
}
