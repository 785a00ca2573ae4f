//! What the sonar lab and the lob analyzer (CLI and GUI) start from: their
//! built-in asset files, loaded and checked, and the error that tells bad
//! usage (exit 2) from a runtime failure (exit 1).

use crate::setup::{BUILTIN_LEAGUE, BUILTIN_SIM};
use std::path::Path;
use touchline_agent::config::ConfigError;
use touchline_agent::kick::kick_power::KickPowerParams;
use touchline_agent::league::LeagueProfile;
use touchline_sim::SimParams;
use touchline_sim::scenarios::kick_calibration::{KickCalibrationParams, KickWorld};
use touchline_sim::scenarios::sonar_lab::SonarLabConfig;

pub const BUILTIN_SONAR_LAB: &str = include_str!("../../assets/sonar/lab.toml");
pub const BUILTIN_KICK_CALIBRATION: &str = include_str!("../../assets/sim/kick_calibration.toml");
pub const BUILTIN_KICK_POWER: &str = include_str!("../../assets/kick/kick_power.toml");

/// A tool command's failure: bad usage or configuration, or a runtime failure.
#[derive(Debug, thiserror::Error)]
pub enum ToolError {
    #[error("{0}")]
    Usage(String),
    #[error(transparent)]
    Runtime(#[from] anyhow::Error),
}

impl From<ConfigError> for ToolError {
    fn from(e: ConfigError) -> Self {
        ToolError::Usage(e.to_string())
    }
}

/// The sonar lab file at `path`, or the built-in `assets/sonar/lab.toml`.
pub fn load_sonar_lab(path: Option<&Path>) -> Result<SonarLabConfig, ToolError> {
    match path {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .map_err(|e| ToolError::Usage(format!("cannot read {}: {e}", p.display())))?;
            Ok(SonarLabConfig::from_toml_str(&text, &p.display().to_string())?)
        }
        None => Ok(SonarLabConfig::from_toml_str(BUILTIN_SONAR_LAB, "built-in assets/sonar/lab.toml")?),
    }
}

/// Everything the kicker calibration needs.
#[derive(Clone, Debug)]
pub struct KickLab {
    pub world: KickWorld,
    pub params: KickCalibrationParams,
    pub kick_power: KickPowerParams,
    /// The simulator whose robots' kickers the lab measures.
    sim: SimParams,
    /// Robots 1..=this are the team's.
    team_size: u8,
}

impl KickLab {
    /// The built-in calibration set-up with `league`'s ball and robot and `sim`'s ball flight.
    pub fn new(league: &LeagueProfile, sim: &SimParams) -> Result<Self, ToolError> {
        let params =
            KickCalibrationParams::from_toml(BUILTIN_KICK_CALIBRATION, "built-in assets/sim/kick_calibration.toml")?;
        let mut lab = Self {
            world: KickWorld::new(league, &sim.ball_flight),
            kick_power: KickPowerParams::from_toml(BUILTIN_KICK_POWER, "built-in assets/kick/kick_power.toml")?,
            sim: sim.clone(),
            team_size: league.team_size,
            params,
        };
        lab.select_robot(lab.params.robot)?;
        Ok(lab)
    }

    /// Puts home robot `robot`, with its own simulated kicker, on the
    /// calibration stand; a robot that is not the team's is a usage error.
    pub fn select_robot(&mut self, robot: u8) -> Result<(), ToolError> {
        if !(1..=self.team_size).contains(&robot) {
            return Err(ToolError::Usage(format!(
                "robot {robot} is not one of the team's robots 1..={}",
                self.team_size
            )));
        }
        self.params.robot = robot;
        self.params.kicker = self.sim.kicker_of(robot);
        Ok(())
    }

    /// The built-in MSL league and simulator.
    pub fn builtin() -> Result<Self, ToolError> {
        let league = LeagueProfile::from_toml(BUILTIN_LEAGUE, "built-in assets/leagues/msl.toml")?;
        let sim = SimParams::from_toml(BUILTIN_SIM, "built-in assets/sim/msl.toml")?;
        Self::new(&league, &sim)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_assets_load() {
        let lab = load_sonar_lab(None).unwrap();
        assert_eq!(lab.scenarios.len(), 3);
        let mut kick = KickLab::builtin().unwrap();
        assert_eq!(kick.params.robot, 2);
        // Each robot stands with its own kicker.
        let robot2 = kick.params.kicker.clone();
        kick.select_robot(5).unwrap();
        assert!(matches!(kick.clone().select_robot(99), Err(ToolError::Usage(m)) if m.contains("robot 99")));
        assert!(kick.clone().select_robot(0).is_err());
        assert_eq!(kick.params.robot, 5);
        assert_ne!(kick.params.kicker, robot2);
    }

    #[test]
    fn unreadable_lab_file_is_a_usage_error() {
        let e = load_sonar_lab(Some(Path::new("/nonexistent/lab.toml"))).unwrap_err();
        assert!(matches!(e, ToolError::Usage(ref m) if m.contains("/nonexistent/lab.toml")), "{e}");
    }
}
