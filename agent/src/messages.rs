//! What crosses the body/agent boundary on one robot (the local RTDB):
//! sensor frames up, actuator commands down.

use crate::frames::{Point2, Point3, Robot, Twist2};
use crate::remote::grabber::{GrabberCalibration, GrabberMode, GrabberReading};
use crate::worldstate::{RobotId, TeamColour};
use serde::{Deserialize, Serialize};

/// Phase of play as the referee has called it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum RefereePhase {
    /// Everybody stands still.
    #[default]
    Stop,
    /// Take positions for the coming set piece.
    Prepare,
    /// The ball is in play.
    Play,
}

/// The restart the referee is preparing or has just started.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum SetPiece {
    #[default]
    KickOff,
    ThrowIn,
    GoalKick,
    FreeKick,
    CornerKick,
    Penalty,
    DropBall,
}

impl SetPiece {
    pub const ALL: [SetPiece; 7] = [
        SetPiece::KickOff,
        SetPiece::ThrowIn,
        SetPiece::GoalKick,
        SetPiece::FreeKick,
        SetPiece::CornerKick,
        SetPiece::Penalty,
        SetPiece::DropBall,
    ];
}

/// The referee's current call, as relayed to each robot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RefereeSignal {
    pub phase: RefereePhase,
    pub set_piece: SetPiece,
    /// The team that takes the set piece; `None` for a dropped ball.
    pub kicker: Option<TeamColour>,
    pub score_cyan: u8,
    pub score_magenta: u8,
    /// This robot is penalised: it must stay inactive (thesis §5.1.1.2 Penalized).
    pub penalized: bool,
}

/// A ball blob in the goalkeeper's frontal perspective camera (§4.3.3.2):
/// its centre and width in pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FrontalBlob {
    /// Column of the blob centre, pixels from the image's left edge.
    pub u: f32,
    /// Row of the blob centre, pixels from the image's top edge.
    pub v: f32,
    pub width: f32,
}

/// One battery as the body measures it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BatteryReading {
    pub volts: f32,
    /// Charge left, 0..1.
    pub charge: f32,
}

/// The kicker's capacitors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct KickerReading {
    pub volts: f32,
    /// Charged enough to kick (the operator's reference, §6.1.2.1).
    pub ready: bool,
}

/// A cursor command the body applied: the station's stamp on it and the
/// body's wall clock when it took it, both µs since the UNIX epoch (one
/// machine's clock in the simulator, so their difference is the latency).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CursorApplied {
    pub stamp_unix_us: u64,
    pub at_unix_us: u64,
}

/// One sensor frame from the body (or simulator) to the agent.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SensorFrame {
    pub robot: RobotId,
    pub team: TeamColour,
    /// Body clock at capture, s.
    pub time: f64,
    /// Points on white lines found along the radial scanlines.
    pub line_points: Vec<Point2<Robot>>,
    /// Points on the near border of dark obstacles along the scanlines.
    pub obstacle_points: Vec<Point2<Robot>>,
    /// Ball blobs, possibly including false positives.
    pub ball_candidates: Vec<Point2<Robot>>,
    /// Heading sensor (IMU yaw, calibrated against the compass): angle of
    /// the robot's front from the direction of the blue goal, rad.
    pub heading: f64,
    /// Raw electronic compass, same reference; disturbed by magnetic fields
    /// around the field (§4.4.1).
    pub compass: f64,
    /// Wheel odometry: displacement since the previous frame, robot frame.
    pub odometry: Twist2,
    /// Battery charge, 0..1.
    pub battery: f32,
    /// The ball-in-gap barrier of the grabber.
    pub ball_in_gap: bool,
    /// The body lies on the ground (a humanoid's IMU; a wheeled robot never falls).
    pub fallen: bool,
    pub referee: RefereeSignal,
    /// Goalkeeper only: ball blobs in the frontal camera image.
    pub frontal_blobs: Vec<FrontalBlob>,
    /// Goalkeeper only: flying balls found by the depth sensor, robot frame.
    pub depth_balls: Vec<Point3<Robot>>,
    /// Wheeled bodies: each battery (a humanoid reports none).
    pub batteries: Vec<BatteryReading>,
    pub kicker: KickerReading,
    /// The grabber arms and the barrier they make (§6.1.2.1).
    pub grabber: GrabberReading,
    /// The newest cursor command the body applied, if any.
    pub cursor_applied: Option<CursorApplied>,
}

/// One actuator command from the agent to the body.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ActuatorCommand {
    pub robot: RobotId,
    /// Time of the sensor frame this command answers, s.
    pub frame_time: f64,
    /// Wanted velocity in the robot frame.
    pub velocity: Twist2,
    /// Kick the ball with this speed, m/s; 0 for no kick.
    pub kick_speed: f32,
    /// Grabber rollers on.
    pub dribbler: bool,
    /// Elevation of the kick, rad: 0 kicks along the ground, more lobs.
    pub kick_elevation: f32,
    /// The lob kicker's power setpoint (thesis §6.1.5); 0 for none. Its exit
    /// speed and angle are the kicker's own, which the kick table models.
    pub kick_power: f32,
    /// The heading the localization believes, fed back to the IMU so it can
    /// recalibrate (§4.4.1); `None` signals a discrepancy.
    pub localization_heading: Option<f64>,
    /// The cursor's grabber mode; `None`: the dribbler flag decides (autonomous play).
    pub grabber: Option<GrabberMode>,
    /// Calibrate the grabber arms from their present raw positions.
    pub grabber_calibrate: Option<GrabberCalibration>,
    /// The station's stamp of the cursor command this carries, µs since the
    /// UNIX epoch; 0 when it answers no cursor command.
    pub cursor_stamp_unix_us: u64,
    /// The dead-man stop: cut the motors now, as the body's own watchdog
    /// does, rather than brake at the acceleration limit.
    pub halt: bool,
}
