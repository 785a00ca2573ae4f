//! The `agent_configs` fuzz target (issue 8, "Fuzzing"; docs/FUZZING.md):
//! the simulator's parameters and every config file of the agent crate
//! ([`touchline_agent::fuzzing::AGENT_CONFIGS`]), the first input byte
//! picking the parser. The simulator's file is byte 0 and the agent's follow
//! in their order, so the kept corpus means what it meant when both lived in
//! one crate.

use std::sync::LazyLock;
use touchline_agent::fuzzing::{AGENT_CONFIGS, ConfigParser, Target, text};

/// Every target of this crate.
pub const TARGETS: &[Target] = &[Target { name: "agent_configs", run: agent_configs }];

/// The simulator's config file and whether a text parses as one.
const SIM_CONFIG: ConfigParser =
    ("assets/sim/msl.toml", |t| crate::params::SimParams::from_toml(t, "fuzz.toml").is_ok());

/// The whole dispatch table: the simulator's file, then the agent's.
pub static CONFIGS: LazyLock<Vec<ConfigParser>> =
    LazyLock::new(|| std::iter::once(SIM_CONFIG).chain(AGENT_CONFIGS.iter().copied()).collect());

/// The first byte picks one of [`CONFIGS`], the rest is its file.
pub fn agent_configs(data: &[u8]) {
    let Some((&pick, rest)) = data.split_first() else { return };
    if let Some(t) = text(rest) {
        (CONFIGS[usize::from(pick) % CONFIGS.len()].1)(t);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_config_parses_through_its_dispatch_byte() {
        touchline_agent::fuzzing::check_dispatch_seeds("agent_configs", &CONFIGS, agent_configs);
    }

    #[test]
    fn the_simulator_file_keeps_byte_zero() {
        assert_eq!(CONFIGS[0].0, "assets/sim/msl.toml");
        assert_eq!(CONFIGS.len(), 1 + AGENT_CONFIGS.len());
    }
}
