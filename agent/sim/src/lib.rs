//! The deterministic, seeded simulator that stands in for the robots: the
//! world and its physics, the referee, the sensor models and a simple
//! opposing team, with ground truth beside every belief. It depends on the
//! agent crate (`touchline-agent`), whose agents it runs; the agent crate
//! never depends on it.
//!
//! - [`world`]: bodies, ball, referee and opponents;
//! - [`sensors`]: what each robot's senses report, noise included;
//! - [`matches`]: the MSL and SPL matches, their events and statistics;
//! - [`scenarios`]: one set-up per measured figure or tool;
//! - [`params`]: the simulator's parameters (`assets/sim/*.toml`).

#[cfg(test)]
mod fixtures;
pub mod fuzzing;
pub mod matches;
pub mod params;
pub mod scenarios;
pub mod sensors;
pub mod world;

pub use params::SimParams;
pub use touchline_agent::truth::{GroundTruth, TruthRobot};
pub use world::simulator::{AWAY_TEAM, HOME_TEAM, Simulator};

#[cfg(test)]
mod tests {
    /// The simulator stands on the agent crate alone: no I/O crate, no GUI.
    #[test]
    fn the_simulator_depends_only_on_the_agent_crate() {
        let manifest: toml::Table = include_str!("../Cargo.toml").parse().expect("agent/sim/Cargo.toml parses");
        for section in ["dependencies", "dev-dependencies", "build-dependencies"] {
            let Some(deps) = manifest.get(section).and_then(|d| d.as_table()) else { continue };
            for name in deps.keys().filter(|n| n.starts_with("touchline")) {
                assert_eq!(name, "touchline-agent", "agent/sim/Cargo.toml [{section}] names {name}");
            }
        }
    }
}
