//! The protobuf form of each logged message (thesis §6.1.1;
//! docs/LOG_FORMAT.md; the schema is [`crate::log::schema`] and
//! `assets/log/touchline.proto`): fixed-point integers with the unit in
//! the field name, points flattened to `x`/`y` fields or packed
//! `x0, y0, x1, y1, …` lists.
//!
//! Precision: the points a robot's vision measured (line points, ball
//! measurements, obstacle borders) 1 cm — they are pixels projected on the
//! ground through the distance map (§4.1, figure 4.2), and a pixel covers
//! more than a centimetre across most of what a robot sees; every other
//! position, radius and trajectory sample 1 mm; headings 1 mrad; speeds
//! 1 mm/s and 1 mrad/s; battery and localization quality 1/1000; agent
//! time 1 µs. Every measured quantity crossed the team network as an `f32`,
//! so nothing a sensor resolves is lost.
//!
//! The conversions match every field of the agent types exhaustively, so a
//! field added to one of them fails to compile here until its log form
//! (and the schema table) is decided.
//!
//! One file per channel: `shared.rs`, `detail.rs`, `telemetry.rs`,
//! `referee.rs`, `coach.rs`, `setup.rs`, `cursor.rs`, `humanoid.rs` and
//! `monitor.rs`;
//! the fixed-point units and enum codes they share are here. Every public
//! item is re-exported here, at `log::proto::`.

use touchline_agent::frames::{Frame, Point2};
use touchline_agent::messages::{RefereePhase, SetPiece};
use touchline_agent::remote::grabber::{GrabberCalibration, GrabberMode};
use touchline_agent::worldstate::{Behaviour, GoalColour, PassLine, Role, TeamColour};

mod coach;
mod cursor;
mod detail;
mod humanoid;
mod monitor;
mod referee;
mod setup;
mod shared;
mod telemetry;

pub use coach::{CoachMessagePb, CoverAssignmentPb};
pub use cursor::{CursorRequestPb, CursorStrikePb, CursorWalkPb, CursorWheelsPb};
pub use detail::{ObstacleOutlinePb, PointMmPb, WorldModelDetailPb};
pub use humanoid::{
    CameraRequestPb, HumanoidTelemetryPb, JointSetpointPb, JointTelemetryPb, JointsRequestPb, SlotKeyframePb,
    SlotLogError, SlotPlayRequestPb,
};
pub use monitor::MonitorDatagramPb;
pub use referee::{RefereeRelayPb, RefereeSignalPb};
pub use setup::{RobotSetupPb, SetupError};
pub use shared::{BallRecordPb, CoordinationPb, ObstacleRecordPb, RobotFlagsPb, RobotRecordPb, SharedStatePb};
pub use telemetry::{BatteryPb, CursorStatePb, GrabberArmPb, MslTelemetryPb};

/// Fixed-point scales: units per metre (or radian, second, whole).
const MM: f64 = 1e3;
const CM: f64 = 1e2;
const MRAD: f64 = 1e3;
const PERMILLE: f64 = 1e3;
const US: f64 = 1e6;

/// A value that does not fit the agent type it stands for.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error("{field} = {value} is out of range")]
pub struct OutOfRange {
    pub field: &'static str,
    pub value: i64,
}

fn fixed(v: f64, scale: f64) -> i32 {
    // `as` saturates, and a NaN becomes 0: no panic on any input.
    (v * scale).round() as i32
}

fn unfixed(v: i32, scale: f64) -> f64 {
    f64::from(v) / scale
}

fn permille(v: f32) -> u32 {
    (f64::from(v) * PERMILLE).round() as u32
}

fn unpermille(v: u32) -> f32 {
    (f64::from(v) / PERMILLE) as f32
}

fn micros(t: f64) -> i64 {
    (t * US).round() as i64
}

fn unmicros(t: i64) -> f64 {
    t as f64 / US
}

fn narrow<T: TryFrom<u32>>(field: &'static str, v: u32) -> Result<T, OutOfRange> {
    T::try_from(v).map_err(|_| OutOfRange { field, value: i64::from(v) })
}

fn code<T: TryFrom<i32>>(field: &'static str, v: i32) -> Result<T, OutOfRange> {
    T::try_from(v).map_err(|_| OutOfRange { field, value: i64::from(v) })
}

fn bad(field: &'static str, v: i32) -> OutOfRange {
    OutOfRange { field, value: i64::from(v) }
}

fn role(v: i32) -> Result<Role, OutOfRange> {
    Role::from_code(code("role", v)?).ok_or(bad("role", v))
}

fn behaviour(v: i32) -> Result<Behaviour, OutOfRange> {
    Behaviour::from_code(code("behaviour", v)?).ok_or(bad("behaviour", v))
}

fn team_code(t: TeamColour) -> i32 {
    match t {
        TeamColour::Cyan => 0,
        TeamColour::Magenta => 1,
    }
}

fn team(v: i32) -> Result<TeamColour, OutOfRange> {
    match v {
        0 => Ok(TeamColour::Cyan),
        1 => Ok(TeamColour::Magenta),
        _ => Err(bad("team", v)),
    }
}

fn goal_code(g: GoalColour) -> i32 {
    match g {
        GoalColour::Yellow => 0,
        GoalColour::Blue => 1,
    }
}

fn goal(v: i32) -> Result<GoalColour, OutOfRange> {
    match v {
        0 => Ok(GoalColour::Yellow),
        1 => Ok(GoalColour::Blue),
        _ => Err(bad("goal", v)),
    }
}

fn phase_code(p: RefereePhase) -> i32 {
    match p {
        RefereePhase::Stop => 0,
        RefereePhase::Prepare => 1,
        RefereePhase::Play => 2,
    }
}

fn phase(v: i32) -> Result<RefereePhase, OutOfRange> {
    match v {
        0 => Ok(RefereePhase::Stop),
        1 => Ok(RefereePhase::Prepare),
        2 => Ok(RefereePhase::Play),
        _ => Err(bad("phase", v)),
    }
}

fn set_piece_code(s: SetPiece) -> i32 {
    match s {
        SetPiece::KickOff => 0,
        SetPiece::ThrowIn => 1,
        SetPiece::GoalKick => 2,
        SetPiece::FreeKick => 3,
        SetPiece::CornerKick => 4,
        SetPiece::Penalty => 5,
        SetPiece::DropBall => 6,
    }
}

fn set_piece(v: i32) -> Result<SetPiece, OutOfRange> {
    let i = usize::try_from(v).map_err(|_| bad("set_piece", v))?;
    SetPiece::ALL.get(i).copied().filter(|s| set_piece_code(*s) == v).ok_or(bad("set_piece", v))
}

fn pass_line(v: i32) -> Result<PassLine, OutOfRange> {
    PassLine::from_code(code("pass_line", v)?).ok_or(bad("pass_line", v))
}

/// Points as a packed `x0, y0, x1, y1, …` list at `scale`.
fn flat<F: Frame>(points: &[Point2<F>], scale: f64) -> Vec<i32> {
    points.iter().flat_map(|p| [fixed(p.x, scale), fixed(p.y, scale)]).collect()
}

fn unflat<F: Frame>(field: &'static str, v: &[i32], scale: f64) -> Result<Vec<Point2<F>>, OutOfRange> {
    if !v.len().is_multiple_of(2) {
        return Err(OutOfRange { field, value: v.len() as i64 });
    }
    Ok(v.chunks_exact(2).map(|c| Point2::new(unfixed(c[0], scale), unfixed(c[1], scale))).collect())
}

fn grabber_code(m: GrabberMode) -> i32 {
    match m {
        GrabberMode::Off => 0,
        GrabberMode::Grab => 1,
        GrabberMode::Hold => 2,
        GrabberMode::Release => 3,
    }
}

fn grabber(v: i32) -> Result<GrabberMode, OutOfRange> {
    let i = code::<usize>("grabber", v)?;
    GrabberMode::ALL.get(i).copied().ok_or(bad("grabber", v))
}

fn calibration_code(c: GrabberCalibration) -> i32 {
    match c {
        GrabberCalibration::Low => 0,
        GrabberCalibration::High => 1,
    }
}

fn calibration(v: i32) -> Result<GrabberCalibration, OutOfRange> {
    match v {
        0 => Ok(GrabberCalibration::Low),
        1 => Ok(GrabberCalibration::High),
        _ => Err(bad("calibrate", v)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::schema::ENUMS;
    use touchline_agent::humanoid::humanoid_remote::RemoteMode;

    use crate::codec::{CoachMessage, CursorRequest, RefereeRelay, RobotSetup};
    use touchline_agent::detail::WorldModelDetail;
    use touchline_agent::remote::cursor::MAX_SLOT_NAME;
    use touchline_agent::worldstate::SharedState;
    fn enum_values(name: &str) -> &'static [&'static str] {
        crate::log::schema::enum_def(name).unwrap().values
    }

    /// `StrikerDummy` → `STRIKER_DUMMY`.
    fn screaming(name: &str) -> String {
        let mut out = String::new();
        for (i, c) in name.chars().enumerate() {
            if c.is_uppercase() && i > 0 {
                out.push('_');
            }
            out.extend(c.to_uppercase());
        }
        out
    }

    #[test]
    fn enum_codes_are_the_schema_values() {
        for r in Role::ALL {
            assert_eq!(enum_values("Role")[usize::from(r.code())], format!("ROLE_{}", screaming(r.name())));
            assert_eq!(role(i32::from(r.code())), Ok(r));
        }
        assert_eq!(enum_values("Role").len(), Role::ALL.len());
        for b in Behaviour::ALL {
            assert_eq!(enum_values("Behaviour")[usize::from(b.code())], format!("BEHAVIOUR_{}", screaming(b.name())));
            assert_eq!(behaviour(i32::from(b.code())), Ok(b));
        }
        assert_eq!(enum_values("Behaviour").len(), Behaviour::ALL.len());
        for (t, name) in [(TeamColour::Cyan, "CYAN"), (TeamColour::Magenta, "MAGENTA")] {
            assert_eq!(enum_values("TeamColour")[team_code(t) as usize], format!("TEAM_COLOUR_{name}"));
            assert_eq!(team(team_code(t)), Ok(t));
        }
        for (g, name) in [(GoalColour::Yellow, "YELLOW"), (GoalColour::Blue, "BLUE")] {
            assert_eq!(enum_values("GoalColour")[goal_code(g) as usize], format!("GOAL_COLOUR_{name}"));
            assert_eq!(goal(goal_code(g)), Ok(g));
        }
        for p in PassLine::ALL {
            assert_eq!(
                enum_values("PassLine")[usize::from(p.code())],
                format!("PASS_LINE_{}", screaming(&format!("{p:?}")))
            );
            assert_eq!(pass_line(i32::from(p.code())), Ok(p));
        }
        for p in [RefereePhase::Stop, RefereePhase::Prepare, RefereePhase::Play] {
            let name = format!("REFEREE_PHASE_{}", screaming(&format!("{p:?}")));
            assert_eq!(enum_values("RefereePhase")[phase_code(p) as usize], name);
            assert_eq!(phase(phase_code(p)), Ok(p));
        }
        assert_eq!(enum_values("RefereePhase").len(), 3);
        for s in SetPiece::ALL {
            let name = format!("SET_PIECE_{}", screaming(&format!("{s:?}")));
            assert_eq!(enum_values("SetPiece")[set_piece_code(s) as usize], name);
            assert_eq!(set_piece(set_piece_code(s)), Ok(s));
        }
        assert_eq!(enum_values("SetPiece").len(), SetPiece::ALL.len());
        // One past the last value of each enum is refused.
        assert!(role(Role::ALL.len() as i32).is_err() && role(-1).is_err());
        assert!(behaviour(Behaviour::ALL.len() as i32).is_err());
        assert!(team(2).is_err() && goal(2).is_err() && phase(3).is_err() && pass_line(3).is_err());
        assert!(set_piece(SetPiece::ALL.len() as i32).is_err() && set_piece(-1).is_err());
        for m in [RemoteMode::Autonomous, RemoteMode::Puppeteer, RemoteMode::Cursor] {
            let name = format!("REMOTE_MODE_{}", screaming(&format!("{m:?}")));
            assert_eq!(enum_values("RemoteMode")[humanoid::remote_mode_code(m) as usize], name);
            assert_eq!(humanoid::remote_mode(humanoid::remote_mode_code(m)), Ok(m));
        }
        assert!(humanoid::remote_mode(3).is_err());
        for m in GrabberMode::ALL {
            let name = format!("GRABBER_MODE_{}", screaming(&format!("{m:?}")));
            assert_eq!(enum_values("GrabberMode")[grabber_code(m) as usize], name);
            assert_eq!(grabber(grabber_code(m)), Ok(m));
        }
        assert_eq!(enum_values("GrabberMode").len(), GrabberMode::ALL.len());
        for c in [GrabberCalibration::Low, GrabberCalibration::High] {
            let name = format!("GRABBER_CALIBRATION_{}", screaming(&format!("{c:?}")));
            assert_eq!(enum_values("GrabberCalibration")[calibration_code(c) as usize], name);
            assert_eq!(calibration(calibration_code(c)), Ok(c));
        }
        assert!(grabber(4).is_err() && grabber(-1).is_err() && calibration(2).is_err());
        use crate::referee::league_monitor::MonitorChannel;
        for (c, name) in [
            (MonitorChannel::Control, "CONTROL"),
            (MonitorChannel::Status, "STATUS"),
            (MonitorChannel::TeamMessage(3), "TEAM_MESSAGE"),
        ] {
            let pb = MonitorDatagramPb::new(c, &[]);
            assert_eq!(enum_values("MonitorChannel")[pb.channel as usize], format!("MONITOR_CHANNEL_{name}"));
            assert_eq!(pb.channel(), Ok(c));
        }
        assert_eq!(ENUMS.len(), 11);
    }

    #[test]
    fn fixed_point_rounds_to_the_unit_and_never_panics() {
        assert_eq!(fixed(1.2345, MM), 1235);
        assert_eq!(fixed(-0.0004, MM), 0);
        assert_eq!(fixed(-1.234_567, CM), -123);
        assert_eq!(fixed(f64::NAN, MM), 0);
        assert_eq!(fixed(1e12, MM), i32::MAX);
        assert_eq!(fixed(-1e12, MM), i32::MIN);
        assert_eq!(permille(0.8), 800);
        assert_eq!(permille(-0.5), 0);
        assert_eq!(unpermille(800), 0.8);
        assert_eq!(micros(12_345.678_901), 12_345_678_901);
        assert_eq!(unmicros(12_345_678_901), 12_345.678_901);
        // A read value written again gives the same integer.
        for k in [-9_999, -1, 0, 1, 1235, 4_000_000] {
            assert_eq!(fixed(unfixed(k, MM), MM), k);
            assert_eq!(fixed(unfixed(k, CM), CM), k);
        }
    }

    #[test]
    fn malformed_lists_and_values_are_errors() {
        let pb = WorldModelDetailPb { line_points_cm: vec![1, 2, 3], ..Default::default() };
        assert!(WorldModelDetail::try_from(pb).is_err());
        let pb = WorldModelDetailPb { trajectory_mm: vec![1, 2], ..Default::default() };
        assert!(WorldModelDetail::try_from(pb).is_err());
        let pb = WorldModelDetailPb { robot: 256, ..Default::default() };
        assert_eq!(WorldModelDetail::try_from(pb), Err(OutOfRange { field: "robot", value: 256 }));
        let pb = RobotSetupPb { formation: Some(String::new()), ..Default::default() };
        assert!(matches!(RobotSetup::try_from(pb), Err(SetupError::Formation(_))));
        let pb = RobotSetupPb { formation: Some("x".repeat(200)), ..Default::default() };
        assert!(matches!(RobotSetup::try_from(pb), Err(SetupError::Formation(_))));
        let pb = CoachMessagePb { assignments: vec![CoverAssignmentPb { track: 70_000, ..Default::default() }] };
        assert!(CoachMessage::try_from(pb).is_err());
        let pb = RefereeRelayPb { robot: 1, signal: Some(RefereeSignalPb { score_cyan: 300, ..Default::default() }) };
        assert!(RefereeRelay::try_from(pb).is_err());
        let both = CursorRequestPb {
            wheels: Some(CursorWheelsPb::default()),
            walk: Some(CursorWalkPb::default()),
            ..Default::default()
        };
        assert!(CursorRequest::try_from(both).is_err());
        let strong = CursorRequestPb {
            strike: Some(CursorStrikePb { pass: false, power_permille: 1001 }),
            ..Default::default()
        };
        assert!(CursorRequest::try_from(strong).is_err());
        let long = CursorRequestPb { slot: Some("s".repeat(MAX_SLOT_NAME + 1)), ..Default::default() };
        assert!(CursorRequest::try_from(long).is_err());
        // Absent sub-messages are their defaults, as proto3 reads them.
        let empty = SharedState::try_from(SharedStatePb::default()).unwrap();
        assert_eq!(empty, SharedState::default());
    }
}
