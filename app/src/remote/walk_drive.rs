//! `touchline drive --league spl`: the NAO cursor without its window
//! (thesis §6.2.4), as [`crate::remote::drive`] is the wheeled one's. It
//! sends one humanoid signed walk commands (fractions of the walk's full
//! step in x, y and θ, and a step frequency) at a steady rate, then none, so
//! that the robot's dead-man stop halts it, and measures from the robot's
//! telemetry what happened. The figures are the wheeled drive's:
//!
//! - `latency_ms_*`: for each cursor command the body applied, the body's
//!   wall clock when it took the command off the RTDB (or out of LoLA's
//!   reply) minus the station's stamp in the command's header, echoed by the
//!   body in its frames and by the agent in its telemetry; each stamp once.
//! - `deadman_latency_ms`: the last command sent to the first telemetry
//!   showing the dead-man stop holding the robot.
//! - `stop_latency_ms`: the last command sent to the first telemetry whose
//!   walk request stands; the walk engine then brings the body to rest
//!   within its own deceleration.
//! - `moved_m`: how far the walk's odometry in the first and the last
//!   telemetry heard are apart.

use crate::remote::drive::{DriveError, DriveFigures, DriveParams, DrivenTelemetry, Orders, run_drive};
use crate::station::Station;
use crate::station::view::StationView;
use touchline_agent::humanoid::humanoid_remote::HumanoidTelemetry;
use touchline_agent::messages::CursorApplied;
use touchline_agent::remote::cursor::{CursorCommand, CursorMotion};
use touchline_agent::remote::grabber::GrabberMode;
use touchline_agent::worldstate::RobotId;
use touchline_net::codec::CursorRequest;

/// What to walk: fractions of the full step (−1…1) at `step_hz`, for `seconds`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkDrive {
    pub robot: RobotId,
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub step_hz: f64,
    pub seconds: f64,
}

/// Walks robot `d.robot` with `station` (which must sign its commands) and measures.
pub fn walk_drive(station: &mut Station, d: WalkDrive, p: &DriveParams) -> Result<DriveFigures, DriveError> {
    let fractions = [d.x, d.y, d.theta];
    if !(d.seconds.is_finite() && d.seconds >= 0.0 && fractions.iter().all(|v| v.is_finite() && v.abs() <= 1.0)) {
        return Err(DriveError::Bad("walk fractions must be within -1..1, seconds finite and not negative".into()));
    }
    if !(d.step_hz.is_finite() && d.step_hz > 0.0) {
        return Err(DriveError::Bad("the step frequency must be positive".into()));
    }
    let request = |x, y, theta| CursorRequest {
        robot: d.robot,
        command: CursorCommand {
            motion: CursorMotion::Walk { x, y, theta, step_hz: d.step_hz },
            strike: None,
            slot: None,
            request: 0,
        },
        grabber: GrabberMode::Off,
        calibrate: None,
    };
    let orders = Orders { hold: request(0.0, 0.0, 0.0), drive: request(d.x, d.y, d.theta), seconds: d.seconds };
    run_drive::<HumanoidTelemetry>(station, d.robot, orders, p)
}

impl DrivenTelemetry for HumanoidTelemetry {
    fn of(view: &StationView, robot: RobotId) -> Option<Self> {
        view.humanoid.get(&robot).cloned()
    }
    /// Its telemetry says the cursor has it (a puppeteered robot's would not).
    fn taken(&self) -> bool {
        self.cursor_active
    }
    fn time(&self) -> f64 {
        self.time
    }
    fn commands(&self) -> u32 {
        self.cursor_commands
    }
    fn applied(&self) -> Option<CursorApplied> {
        self.cursor_applied
    }
    fn deadman(&self) -> bool {
        self.deadman
    }
    /// The walk asked to stand; the walk engine decelerates within its own limits.
    fn stopped(&self, _stop_speed: f64) -> bool {
        self.walk.step_frequency == 0.0
    }
    fn position(&self) -> (f64, f64) {
        (self.odometry.position.x, self.odometry.position.y)
    }
}
