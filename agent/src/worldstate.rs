//! The worldstate records of thesis §3.3.3: what a robot knows about itself,
//! the ball, the obstacles, its team mates and the coach.

use crate::frames::{Field, Point2, Pose2, Robot, Vec2};
use serde::{Deserialize, Serialize};

/// A robot's number within its team, 1-based.
pub type RobotId = u8;

/// The role a robot plays (thesis §3.2.1.4, §5.1.1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Role {
    #[default]
    None,
    Goalie,
    Striker,
    Midfielder,
    /// Kept inactive while the referee penalises the robot.
    Penalized,
    /// Takes our penalty kick.
    Penalty,
    /// Without localization: goes for the ball and keeps it moving (§5.1.1.2).
    StrikerDummy,
    /// Without localization, at our kick-off: kicks the ball forward.
    KickoffKick,
    /// Puts the ball back in play at our set piece (§6.1.1).
    Replacer,
    /// A potential receiver of the replacer's pass.
    Receiver,
}

impl Role {
    pub const ALL: [Role; 10] = [
        Role::None,
        Role::Goalie,
        Role::Striker,
        Role::Midfielder,
        Role::Penalized,
        Role::Penalty,
        Role::StrikerDummy,
        Role::KickoffKick,
        Role::Replacer,
        Role::Receiver,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Role::None => "None",
            Role::Goalie => "Goalie",
            Role::Striker => "Striker",
            Role::Midfielder => "Midfielder",
            Role::Penalized => "Penalized",
            Role::Penalty => "Penalty",
            Role::StrikerDummy => "StrikerDummy",
            Role::KickoffKick => "KickoffKick",
            Role::Replacer => "Replacer",
            Role::Receiver => "Receiver",
        }
    }
    pub fn code(self) -> u8 {
        self as u8
    }
    pub fn from_code(code: u8) -> Option<Role> {
        Self::ALL.get(code as usize).copied()
    }
}

/// The action a role chose this cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Behaviour {
    #[default]
    Stop,
    MoveToPoint,
    MoveToBall,
    Dribble,
    Kick,
    Guard,
    Pass,
    Cover,
    Relocalize,
}

impl Behaviour {
    pub const ALL: [Behaviour; 9] = [
        Behaviour::Stop,
        Behaviour::MoveToPoint,
        Behaviour::MoveToBall,
        Behaviour::Dribble,
        Behaviour::Kick,
        Behaviour::Guard,
        Behaviour::Pass,
        Behaviour::Cover,
        Behaviour::Relocalize,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Behaviour::Stop => "Stop",
            Behaviour::MoveToPoint => "MoveToPoint",
            Behaviour::MoveToBall => "MoveToBall",
            Behaviour::Dribble => "Dribble",
            Behaviour::Kick => "Kick",
            Behaviour::Guard => "Guard",
            Behaviour::Pass => "Pass",
            Behaviour::Cover => "Cover",
            Behaviour::Relocalize => "Relocalize",
        }
    }
    pub fn code(self) -> u8 {
        self as u8
    }
    pub fn from_code(code: u8) -> Option<Behaviour> {
        Self::ALL.get(code as usize).copied()
    }
}

/// MSL team marker colour.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum TeamColour {
    #[default]
    Cyan,
    Magenta,
}

/// Which goal the team defends, named by colour as CAMBADA does: it fixes
/// which half of the world the field frame's −x side is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum GoalColour {
    #[default]
    Yellow,
    Blue,
}

/// Internal flags of thesis §3.3.3.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RobotFlags {
    /// The virtual ON switch of the basestation.
    pub running: bool,
    /// The role was fixed by the basestation rather than chosen.
    pub role_forced: bool,
    /// The coach is steering this robot.
    pub coached: bool,
    /// It is lying down and waits to get up (the fallen check, §5.1.1.2).
    pub fallen: bool,
    /// Its localization has lost itself and is searching (§4.4.2).
    pub lost: bool,
    /// Its heading sensor disagrees with the localization's heading (§4.4.1).
    pub heading_mismatch: bool,
}

/// Linear velocity on the ground in the field frame, and rotation rate.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FieldVelocity {
    pub linear: Vec2<Field>,
    pub angular: f64,
}

/// One robot as it describes itself to the team.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RobotRecord {
    pub id: RobotId,
    pub role: Role,
    pub behaviour: Behaviour,
    pub team: TeamColour,
    pub goal: GoalColour,
    pub pose: Pose2,
    pub velocity: FieldVelocity,
    pub flags: RobotFlags,
    /// Battery charge, 0..1.
    pub battery: f32,
    /// How well the pose fits the seen lines, 0 (lost) .. 1.
    pub localization_quality: f32,
    /// Index of the formation it plays in its formation library (team control).
    pub formation: u8,
}

/// The ball as one robot believes it is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BallRecord {
    pub position: Point2<Field>,
    pub relative: Point2<Robot>,
    pub velocity: Vec2<Field>,
    pub visible: bool,
    /// Held in the robot's grabber (MSL).
    pub engaged: bool,
}

/// Obstacle ids at or above this value are tracks, not team mates (whose
/// numbers are 1..=team size).
pub const FIRST_NON_TEAMMATE_ID: u16 = 100;

/// One obstacle in a robot's world model (thesis §4.5).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ObstacleRecord {
    pub position: Point2<Field>,
    /// A team mate's number if identified as one, otherwise the track id,
    /// ≥ [`FIRST_NON_TEAMMATE_ID`] and unique over the game on the robot that
    /// tracks it.
    pub id: u16,
    /// Half the visible width, m.
    pub radius: f64,
    /// Seen by this robot itself; false when it comes from a team mate.
    pub seen: bool,
}

/// Information from the coach agent, which has no sensors of its own.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Coach {
    /// Index into the available formations.
    pub formation: u8,
    /// Positions the coach assigned to robots to cover opponents at set pieces.
    pub cover: Vec<(RobotId, Point2<Field>)>,
}

/// A team mate's last shared state and when it arrived (agent time, s).
#[derive(Clone, Debug, PartialEq)]
pub struct TeamMate {
    pub shared: SharedState,
    pub received_at: f64,
}

/// Keeps only the newest shared state of each team mate in `inbox`.
pub fn record_team_mate(inbox: &mut Vec<TeamMate>, shared: SharedState, received_at: f64) {
    let id = shared.robot.id;
    inbox.retain(|m| m.shared.robot.id != id);
    inbox.push(TeamMate { shared, received_at });
}

/// A receiver's judgement of the line from the ball to itself (§6.1.1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum PassLine {
    /// Not a receiver now.
    #[default]
    None,
    Free,
    Occupied,
}

impl PassLine {
    pub const ALL: [PassLine; 3] = [PassLine::None, PassLine::Free, PassLine::Occupied];
    pub fn code(self) -> u8 {
        self as u8
    }
    pub fn from_code(code: u8) -> Option<PassLine> {
        Self::ALL.get(code as usize).copied()
    }
}

/// The set-piece coordination flags a robot shares (§6.1.1), and the
/// opponent it covers for the coach (§4.5.4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Coordination {
    /// As a receiver: is its pass line free?
    pub pass_line: PassLine,
    /// As the replacer: the team mate it has chosen to pass to.
    pub pass_to: Option<RobotId>,
    /// The opponent it follows, by its own track id.
    pub covering: Option<u16>,
}

/// What one robot shares with its team and the basestation each period.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SharedState {
    pub robot: RobotRecord,
    pub ball: BallRecord,
    pub obstacles: Vec<ObstacleRecord>,
    /// Agent time of the cycle that produced it, s.
    pub agent_time: f64,
    /// Agent cycles run so far: a heartbeat that shows the agent is alive.
    pub cycle: u32,
    pub coordination: Coordination,
}

/// The whole worldstate of one agent.
#[derive(Clone, Debug, Default)]
pub struct WorldState {
    pub me: RobotRecord,
    pub ball: BallRecord,
    pub obstacles: Vec<ObstacleRecord>,
    pub team_mates: Vec<TeamMate>,
    pub coach: Coach,
    /// The goalkeeper's flying ball and its trajectory (§4.3.3).
    pub airborne: crate::ball::airborne_ball::AirborneEstimate,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn role_and_behaviour_codes_round_trip() {
        for r in Role::ALL {
            assert_eq!(Role::from_code(r.code()), Some(r));
        }
        for b in Behaviour::ALL {
            assert_eq!(Behaviour::from_code(b.code()), Some(b));
        }
        assert_eq!(Role::from_code(200), None);
    }
}
