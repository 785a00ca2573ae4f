//! The log form of the station's robot set-up (channel `/station/setup`).

use super::{OutOfRange, goal, goal_code, narrow, role, team, team_code};
use crate::codec::RobotSetup;
use touchline_agent::play::formation::FormationName;

#[derive(Clone, PartialEq, prost::Message)]
pub struct RobotSetupPb {
    #[prost(uint32, tag = "1")]
    pub robot: u32,
    #[prost(uint32, tag = "2")]
    pub sequence: u32,
    #[prost(int32, tag = "3")]
    pub team: i32,
    #[prost(int32, tag = "4")]
    pub goal: i32,
    #[prost(bool, tag = "5")]
    pub running: bool,
    #[prost(int32, optional, tag = "6")]
    pub forced_role: Option<i32>,
    #[prost(string, optional, tag = "7")]
    pub formation: Option<String>,
}

impl From<&RobotSetup> for RobotSetupPb {
    fn from(s: &RobotSetup) -> Self {
        let RobotSetup { robot, sequence, team, goal, running, forced_role, formation } = s;
        RobotSetupPb {
            robot: u32::from(*robot),
            sequence: *sequence,
            team: team_code(*team),
            goal: goal_code(*goal),
            running: *running,
            forced_role: forced_role.map(|r| i32::from(r.code())),
            formation: formation.map(|f| f.as_str().to_string()),
        }
    }
}

/// A [`RobotSetup`] that cannot be rebuilt.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum SetupError {
    #[error(transparent)]
    Range(#[from] OutOfRange),
    #[error("formation: {0}")]
    Formation(String),
}

impl TryFrom<RobotSetupPb> for RobotSetup {
    type Error = SetupError;
    fn try_from(pb: RobotSetupPb) -> Result<Self, SetupError> {
        Ok(RobotSetup {
            robot: narrow("robot", pb.robot)?,
            sequence: pb.sequence,
            team: team(pb.team)?,
            goal: goal(pb.goal)?,
            running: pb.running,
            forced_role: pb.forced_role.map(role).transpose()?,
            formation: pb
                .formation
                .map(|f| FormationName::new(&f).map_err(|e| SetupError::Formation(e.to_string())))
                .transpose()?,
        })
    }
}
