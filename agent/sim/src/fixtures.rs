//! The shipped files the simulator's tests run on: the agent crate's own
//! test helpers are not compiled into a dependency, so these load the same
//! assets.

use touchline_agent::kick::kick_power::{BUILTIN_KICK_POWER, KickPowerParams};
use touchline_agent::league::LeagueProfile;
use touchline_agent::params::AgentParams;

pub fn msl() -> LeagueProfile {
    LeagueProfile::from_toml(include_str!("../../../assets/leagues/msl.toml"), "msl.toml").unwrap()
}

pub fn spl() -> LeagueProfile {
    LeagueProfile::from_toml(include_str!("../../../assets/leagues/spl.toml"), "spl.toml").unwrap()
}

pub fn agent_params() -> AgentParams {
    AgentParams::from_toml(include_str!("../../../assets/agent/msl.toml"), "msl.toml").unwrap()
}

pub fn kick_power_params() -> KickPowerParams {
    KickPowerParams::from_toml(BUILTIN_KICK_POWER, "kick_power.toml").unwrap()
}
