//! The league monitor's picture (DESIGN.md "GameController monitor side"):
//! what the GUI's League monitor panel and `station --headless --monitor`
//! both read. It is fed the datagrams the monitor's sockets received
//! (`touchline_net::referee::league_monitor`), live or from a log, and
//! keeps the latest control packet, each team's message budget and largest
//! team message, and every robot of both teams from its forwarded status
//! packets, with when it was first heard and first shown.
//!
//! Time is an input (`now`, seconds on any clock the caller keeps to), so
//! the model is the same live, replayed and under test.

use serde::Serialize;
use std::collections::BTreeMap;
use std::net::Ipv4Addr;
use touchline_agent::frames::{Point2, Pose2, Robot};
use touchline_net::referee::gamecontroller::monitor::ForwardedStatus;
use touchline_net::referee::gamecontroller::{
    ControlPacket, GameControllerError, GamePhase, GcVersion, Penalty, SetPlay, State,
};
use touchline_net::referee::gamecontroller_link::RejectCounts;
use touchline_net::referee::league_monitor::{MonitorChannel, MonitorHeard, TeamMessageStats};

/// The return packet's unit of length per metre.
const MM_PER_M: f64 = 1000.0;
const MS_PER_S: f64 = 1000.0;

/// One robot of either team, as its latest forwarded status packet says.
#[derive(Clone, Debug, PartialEq)]
pub struct MonitorRobot {
    pub team: u8,
    pub player: u8,
    /// Metres and radians, in its own team's field frame.
    pub pose: Pose2,
    pub fallen: bool,
    /// Where it last saw the ball, relative to itself, m; `None` if never.
    pub ball: Option<Point2<Robot>>,
    /// Seconds since it last saw the ball, as it said; −1 when never.
    pub ball_age_s: f32,
    /// Its penalty in the latest control packet, and the seconds left of it;
    /// `None` before any control packet lists it.
    pub penalty: Option<(Penalty, u8)>,
    /// Who sent the status packet to the GameController.
    pub ip: Ipv4Addr,
    pub packets: u64,
    pub first_heard: f64,
    pub last_heard: f64,
    /// When a picture holding it was first handed out ([`LeagueMonitorView::mark_shown`]).
    pub first_shown: Option<f64>,
}

impl MonitorRobot {
    /// Seconds since it was last heard.
    pub fn age(&self, now: f64) -> f64 {
        (now - self.last_heard).max(0.0)
    }

    /// From first heard to first shown, s.
    pub fn shown_after(&self) -> Option<f64> {
        self.first_shown.map(|t| (t - self.first_heard).max(0.0))
    }
}

/// The league monitor's whole picture.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LeagueMonitorView {
    /// The GameController asked for the data, as given (live only).
    pub gamecontroller: Option<String>,
    /// The newest valid control packet, and when it came.
    pub control: Option<(ControlPacket, f64)>,
    pub control_packets: u64,
    pub status_packets: u64,
    pub control_errors: RejectCounts,
    pub status_errors: RejectCounts,
    /// Per team number: team messages counted on its port.
    pub team_messages: BTreeMap<u8, TeamMessageStats>,
    /// Keyed by (team number, player number).
    pub robots: BTreeMap<(u8, u8), MonitorRobot>,
    /// Requests sent to the GameController (live only).
    pub requests_sent: u64,
    /// The picture's instant: the last datagram taken in, or the last time shown.
    pub time: f64,
}

impl LeagueMonitorView {
    pub fn new(gamecontroller: Option<String>) -> Self {
        Self { gamecontroller, ..Self::default() }
    }

    /// Takes in one datagram of `channel` received at `now`, as read.
    pub fn take(&mut self, channel: MonitorChannel, heard: Result<&MonitorHeard, &GameControllerError>, now: f64) {
        self.time = self.time.max(now);
        match heard {
            Ok(MonitorHeard::Control(p)) => {
                self.control_packets += 1;
                self.control = Some((ControlPacket::clone(p), now));
                for r in self.robots.values_mut() {
                    r.penalty = penalty_in(p, r.team, r.player);
                }
            }
            Ok(MonitorHeard::Status(s)) => {
                self.status_packets += 1;
                self.hear_robot(s, now);
            }
            Ok(MonitorHeard::TeamMessage { team, bytes }) => {
                let t = self.team_messages.entry(*team).or_default();
                t.messages += 1;
                t.largest_bytes = t.largest_bytes.max(*bytes);
            }
            Err(e) => match channel {
                MonitorChannel::Control => self.control_errors.count(e),
                _ => self.status_errors.count(e),
            },
        }
    }

    fn hear_robot(&mut self, s: &ForwardedStatus, now: f64) {
        let p = &s.status;
        let penalty = self.control.as_ref().and_then(|(c, _)| penalty_in(c, p.team_number, p.player_number));
        let mm = |v: f32| f64::from(v) / MM_PER_M;
        let robot = self.robots.entry((p.team_number, p.player_number)).or_insert_with(|| MonitorRobot {
            team: p.team_number,
            player: p.player_number,
            pose: Pose2::default(),
            fallen: false,
            ball: None,
            ball_age_s: -1.0,
            penalty,
            ip: s.robot_address,
            packets: 0,
            first_heard: now,
            last_heard: now,
            first_shown: None,
        });
        robot.pose = Pose2::new(mm(p.pose[0]), mm(p.pose[1]), f64::from(p.pose[2]));
        robot.fallen = p.fallen;
        robot.ball_age_s = p.ball_age;
        robot.ball = (p.ball_age >= 0.0).then(|| Point2::new(mm(p.ball[0]), mm(p.ball[1])));
        robot.penalty = penalty;
        robot.ip = s.robot_address;
        robot.packets += 1;
        robot.last_heard = now;
    }

    /// The picture is being shown at `now`: every robot in it not shown
    /// before is shown from now on.
    pub fn mark_shown(&mut self, now: f64) {
        self.time = self.time.max(now);
        for r in self.robots.values_mut().filter(|r| r.first_shown.is_none()) {
            r.first_shown = Some(now);
        }
    }

    /// Decode errors of both GameController sockets.
    pub fn decode_errors(&self) -> u64 {
        self.control_errors.total() + self.status_errors.total()
    }

    /// The team numbers known: from the control packet, its order first,
    /// then any other team heard from.
    pub fn teams(&self) -> Vec<u8> {
        let mut teams: Vec<u8> =
            self.control.as_ref().map(|(c, _)| c.teams.iter().map(|t| t.team_number).collect()).unwrap_or_default();
        for t in self.robots.keys().map(|k| k.0).chain(self.team_messages.keys().copied()) {
            if !teams.contains(&t) {
                teams.push(t);
            }
        }
        teams
    }

    /// A team's message budget left, from the control packet.
    pub fn budget(&self, team: u8) -> Option<u16> {
        self.control.as_ref().and_then(|(c, _)| c.team(team)).map(|t| t.message_budget)
    }

    /// Robot `r`'s pose in one frame for both teams: the first team's own
    /// frame; every other team's turned half a turn, as it attacks the other way.
    pub fn common_pose(&self, r: &MonitorRobot) -> Pose2 {
        if self.teams().first() == Some(&r.team) { r.pose } else { r.pose.mirrored() }
    }

    /// The figures of `station --headless --monitor --json`.
    pub fn report(&self) -> LeagueMonitorReport {
        let mut robots_heard: BTreeMap<String, Vec<u8>> = BTreeMap::new();
        for (team, player) in self.robots.keys() {
            robots_heard.entry(team.to_string()).or_default().push(*player);
        }
        let teams = self
            .teams()
            .into_iter()
            .map(|t| {
                let m = self.team_messages.get(&t).copied().unwrap_or_default();
                let report = TeamReport {
                    message_budget: self.budget(t),
                    team_messages: m.messages,
                    largest_message_bytes: m.largest_bytes,
                    score: self.control.as_ref().and_then(|(c, _)| c.team(t)).map(|t| t.score),
                };
                (t.to_string(), report)
            })
            .collect();
        let robots: Vec<RobotReport> = self.robots.values().map(RobotReport::of).collect();
        let latencies = robots.iter().filter_map(|r| r.first_shown_latency_ms);
        LeagueMonitorReport {
            gamecontroller: self.gamecontroller.clone(),
            requests_sent: self.requests_sent,
            control_packets: self.control_packets,
            status_packets: self.status_packets,
            decode_errors: self.decode_errors(),
            decode_errors_by_kind: DecodeErrorsReport {
                control: self.control_errors.clone(),
                status: self.status_errors.clone(),
            },
            game: self.control.as_ref().map(|(c, _)| GameLine::of(c)),
            teams,
            robots_heard,
            first_shown_latency_ms_max: latencies.fold(None, |m: Option<f64>, l| Some(m.map_or(l, |m| m.max(l)))),
            robots,
        }
    }
}

/// A robot's slot in a control packet (player numbers are 1-based).
fn penalty_in(c: &ControlPacket, team: u8, player: u8) -> Option<(Penalty, u8)> {
    let slot = c.team(team)?.players.get(usize::from(player).checked_sub(1)?)?;
    Some((slot.penalty, slot.secs_till_unpenalised))
}

/// The game line: what the control packet says of the game.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GameLine {
    pub version: GcVersion,
    pub state: State,
    /// v19 and v20 only.
    pub stopped: Option<bool>,
    pub set_play: SetPlay,
    pub game_phase: GamePhase,
    pub first_half: bool,
    /// The kicking team's number; `None` for neither.
    pub kicking_team: Option<u8>,
    pub secs_remaining: i16,
    pub secondary_time: i16,
    pub packet_number: u8,
}

impl GameLine {
    pub fn of(c: &ControlPacket) -> Self {
        GameLine {
            version: c.version,
            state: c.state,
            stopped: c.stopped,
            set_play: c.set_play,
            game_phase: c.game_phase,
            first_half: c.first_half,
            kicking_team: c.kicking_team,
            secs_remaining: c.secs_remaining,
            secondary_time: c.secondary_time,
            packet_number: c.packet_number,
        }
    }

    /// "PLAYING · 9:40 · THROW_IN 0:12 · kick: team 12", "· stopped" when so.
    pub fn text(&self) -> String {
        let clock = |s: i16| {
            let sign = if s < 0 { "-" } else { "" };
            let s = s.unsigned_abs();
            format!("{sign}{}:{:02}", s / 60, s % 60)
        };
        let mut text = format!("{:?} · {}", self.state, clock(self.secs_remaining));
        if self.set_play != SetPlay::NONE {
            text += &format!(" · {:?} {}", self.set_play, clock(self.secondary_time));
        } else if self.secondary_time != 0 {
            text += &format!(" · {}", clock(self.secondary_time));
        }
        if self.game_phase != GamePhase::NORMAL {
            text += &format!(" · {:?}", self.game_phase);
        }
        if self.stopped == Some(true) {
            text += " · stopped";
        }
        match self.kicking_team {
            Some(t) => text += &format!(" · kick: team {t}"),
            None => text += " · kick: none",
        }
        text
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TeamReport {
    /// Team messages it may still send, as the GameController says.
    pub message_budget: Option<u16>,
    /// Team messages counted on its port (when the monitor listens there).
    pub team_messages: u64,
    pub largest_message_bytes: usize,
    pub score: Option<u8>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DecodeErrorsReport {
    pub control: RejectCounts,
    pub status: RejectCounts,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobotReport {
    pub team: u8,
    pub player: u8,
    pub ip: Ipv4Addr,
    pub packets: u64,
    /// x m, y m, heading rad, its team's frame.
    pub pose: [f64; 3],
    pub fallen: bool,
    pub penalty: Option<Penalty>,
    pub secs_till_unpenalised: Option<u8>,
    pub first_heard_s: f64,
    pub first_shown_s: Option<f64>,
    /// From its first status packet heard to its first picture, ms.
    pub first_shown_latency_ms: Option<f64>,
}

impl RobotReport {
    fn of(r: &MonitorRobot) -> Self {
        RobotReport {
            team: r.team,
            player: r.player,
            ip: r.ip,
            packets: r.packets,
            pose: [r.pose.position.x, r.pose.position.y, r.pose.heading],
            fallen: r.fallen,
            penalty: r.penalty.map(|p| p.0),
            secs_till_unpenalised: r.penalty.map(|p| p.1),
            first_heard_s: r.first_heard,
            first_shown_s: r.first_shown,
            first_shown_latency_ms: r.shown_after().map(|s| s * MS_PER_S),
        }
    }
}

/// The `monitor` object of `station --headless --monitor --json`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LeagueMonitorReport {
    pub gamecontroller: Option<String>,
    pub requests_sent: u64,
    pub control_packets: u64,
    pub status_packets: u64,
    /// Both sockets' refused datagrams.
    pub decode_errors: u64,
    pub decode_errors_by_kind: DecodeErrorsReport,
    /// The latest control packet's game line; `None` before one came.
    pub game: Option<GameLine>,
    /// Per team number.
    pub teams: BTreeMap<String, TeamReport>,
    /// Per team number, the player numbers heard.
    pub robots_heard: BTreeMap<String, Vec<u8>>,
    pub robots: Vec<RobotReport>,
    /// The slowest robot's first-shown latency, ms.
    pub first_shown_latency_ms_max: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_net::referee::gamecontroller::monitor::encode_forwarded_status;
    use touchline_net::referee::gamecontroller::{
        Colour, MAX_PLAYERS, ReturnPacket, RobotInfo, TeamInfo, encode_control,
    };
    use touchline_net::referee::league_monitor::read_datagram;

    /// Team 5 against team 12 (v20), playing; robot 3 of team 12 out for pushing.
    fn control(budget: u16) -> ControlPacket {
        let v = GcVersion::V20;
        let team = |number, colour| TeamInfo {
            team_number: number,
            field_player_colour: colour,
            goalkeeper_colour: Colour::YELLOW,
            goalkeeper: 1,
            score: 0,
            penalty_shot: 0,
            single_shots: 0,
            message_budget: budget,
            players: [RobotInfo::new(Penalty::NONE, 0, v); MAX_PLAYERS],
        };
        let mut away = team(12, Colour::RED);
        away.players[2] = RobotInfo::new(Penalty::PUSHING, 25, v);
        ControlPacket {
            version: v,
            packet_number: 9,
            players_per_team: 5,
            competition_phase: None,
            competition_type: 0,
            stopped: Some(false),
            game_phase: GamePhase::NORMAL,
            state: State::PLAYING,
            set_play: SetPlay::THROW_IN,
            first_half: true,
            kicking_team: Some(12),
            secs_remaining: 581,
            secondary_time: 12,
            teams: [team(5, Colour::BLUE), away],
        }
    }

    fn status(team: u8, player: u8, x_mm: f32) -> Vec<u8> {
        let p = ReturnPacket {
            player_number: player,
            team_number: team,
            fallen: player == 2,
            pose: [x_mm, -500.0, 0.5],
            ball_age: if player == 1 { -1.0 } else { 0.25 },
            ball: [800.0, 100.0],
        };
        encode_forwarded_status(&ForwardedStatus { robot_address: Ipv4Addr::new(127, 0, team, player), status: p })
            .to_vec()
    }

    fn feed(m: &mut LeagueMonitorView, channel: MonitorChannel, bytes: &[u8], now: f64) {
        m.take(channel, read_datagram(channel, bytes).as_ref(), now);
    }

    #[test]
    fn both_teams_robots_are_kept_in_metres_with_their_penalty_and_times() {
        let mut m = LeagueMonitorView::new(Some("127.0.0.1:3636".into()));
        feed(&mut m, MonitorChannel::Status, &status(12, 3, 1500.0), 10.0);
        // Heard before any control packet: no penalty known yet.
        assert_eq!(m.robots[&(12, 3)].penalty, None);
        feed(&mut m, MonitorChannel::Control, &encode_control(&control(11990)).unwrap(), 10.2);
        for (team, player) in [(5, 1), (5, 2), (12, 1)] {
            feed(&mut m, MonitorChannel::Status, &status(team, player, 1000.0), 10.5);
        }
        feed(&mut m, MonitorChannel::Status, &status(12, 3, 2000.0), 11.0);
        let r = &m.robots[&(12, 3)];
        assert_eq!((r.pose, r.packets, r.ip), (Pose2::new(2.0, -0.5, 0.5), 2, Ipv4Addr::new(127, 0, 12, 3)));
        assert_eq!(r.penalty, Some((Penalty::PUSHING, 25)));
        assert_eq!((r.first_heard, r.last_heard, r.age(11.5)), (10.0, 11.0, 0.5));
        let ball = r.ball.unwrap();
        assert!((ball.x - 0.8).abs() < 1e-9 && (ball.y - 0.1).abs() < 1e-9);
        assert_eq!(m.robots[&(12, 1)].ball, None);
        assert!(m.robots[&(5, 2)].fallen && !m.robots[&(5, 1)].fallen);
        assert_eq!(m.robots[&(5, 1)].penalty, Some((Penalty::NONE, 0)));
        // Shown once: the first picture's time stays.
        assert!(m.robots.values().all(|r| r.first_shown.is_none()));
        m.mark_shown(11.25);
        m.mark_shown(12.0);
        assert_eq!(m.robots[&(12, 3)].shown_after(), Some(1.25));
        assert_eq!(m.robots[&(5, 1)].shown_after(), Some(0.75));
        let report = m.report();
        assert_eq!(report.robots_heard, BTreeMap::from([("5".into(), vec![1, 2]), ("12".into(), vec![1, 3])]));
        assert_eq!((report.control_packets, report.status_packets, report.decode_errors), (1, 5, 0));
        assert_eq!(report.first_shown_latency_ms_max, Some(1250.0));
        let game = report.game.unwrap();
        assert_eq!((game.state, game.kicking_team, game.secs_remaining), (State::PLAYING, Some(12), 581));
        assert_eq!(game.text(), "PLAYING · 9:41 · THROW_IN 0:12 · kick: team 12");
        assert_eq!(report.teams["12"].message_budget, Some(11990));
    }

    #[test]
    fn a_new_control_packet_updates_every_penalty_and_the_budgets() {
        let mut m = LeagueMonitorView::default();
        feed(&mut m, MonitorChannel::Status, &status(12, 3, 0.0), 1.0);
        feed(&mut m, MonitorChannel::Control, &encode_control(&control(100)).unwrap(), 2.0);
        assert_eq!(m.robots[&(12, 3)].penalty, Some((Penalty::PUSHING, 25)));
        let mut later = control(90);
        later.teams[1].players[2] = RobotInfo::new(Penalty::NONE, 0, GcVersion::V20);
        feed(&mut m, MonitorChannel::Control, &encode_control(&later).unwrap(), 3.0);
        assert_eq!(m.robots[&(12, 3)].penalty, Some((Penalty::NONE, 0)));
        assert_eq!((m.budget(5), m.budget(12), m.budget(7)), (Some(90), Some(90), None));
        assert_eq!(m.teams(), vec![5, 12]);
    }

    #[test]
    fn team_messages_are_counted_by_size_and_bad_datagrams_by_kind() {
        let mut m = LeagueMonitorView::default();
        for len in [40, 512, 100] {
            feed(&mut m, MonitorChannel::TeamMessage(7), &vec![0; len], 1.0);
        }
        feed(&mut m, MonitorChannel::Control, b"RGme\x11", 1.0);
        feed(&mut m, MonitorChannel::Status, b"short", 1.0);
        let mut bad = status(5, 1, 0.0);
        bad[4] = b'X';
        feed(&mut m, MonitorChannel::Status, &bad, 1.0);
        assert_eq!(m.team_messages[&7], TeamMessageStats { messages: 3, largest_bytes: 512 });
        assert_eq!(
            (m.control_errors.wrong_version, m.status_errors.wrong_length, m.status_errors.wrong_header),
            (1, 1, 1)
        );
        assert_eq!((m.decode_errors(), m.status_packets), (3, 0));
        assert!(m.robots.is_empty());
        let report = m.report();
        assert_eq!(report.teams["7"].largest_message_bytes, 512);
        assert_eq!(report.first_shown_latency_ms_max, None);
    }

    #[test]
    fn the_second_team_is_drawn_turned_half_a_turn() {
        let mut m = LeagueMonitorView::default();
        feed(&mut m, MonitorChannel::Control, &encode_control(&control(1)).unwrap(), 0.0);
        feed(&mut m, MonitorChannel::Status, &status(5, 1, 1000.0), 0.0);
        feed(&mut m, MonitorChannel::Status, &status(12, 1, 1000.0), 0.0);
        let home = m.common_pose(&m.robots[&(5, 1)]);
        let away = m.common_pose(&m.robots[&(12, 1)]);
        assert_eq!(home, Pose2::new(1.0, -0.5, 0.5));
        assert!((away.position.x + 1.0).abs() < 1e-9 && (away.position.y - 0.5).abs() < 1e-9);
    }
}
