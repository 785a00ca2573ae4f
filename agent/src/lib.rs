//! Touchline's robot software, free of I/O: the worldstate and the agent
//! cycles of both leagues. Time is always an input, so every run is
//! reproducible. The simulator that stands in for the robots is its own
//! crate (`touchline-sim`, in `agent/sim`), which depends on this one.
//!
//! The core types sit at the top: coordinate [`frames`], the [`worldstate`]
//! records, [`league`] profiles, the [`messages`] between body and agent,
//! the agent [`params`] and their [`config`] parsing, the world-model
//! [`detail`] a robot shows the basestation, and ground [`truth`].
//!
//! The subsystems, one folder each:
//!
//! - [`msl`]: the CAMBADA agent's cycle (thesis §4.2) and its own stages;
//! - [`localization`] (§4.4, §2.2.1.4), [`ball`] (§4.3), [`obstacles`] (§4.5);
//! - [`play`]: game state, strategy, roles and behaviours (§3.2.1.4, §5.1.1.2);
//! - [`motion`]: mov2d, sonar, actions and actuation (§4.6, §4.7);
//! - [`humanoid`]: the NAO's body, cameras, localizer and cycle (ch. 5);
//! - [`remote`]: the robot's side of the MSL cursor (§6.1.2);
//! - [`kick`]: kick power and the lob analyzer (§6.1.4, §6.1.5);
//! - [`vision`]: the NAO's vision on camera images (§3.2.2.3, §4.1, §4.3.3);
//! - [`math`]: the filters and geometry they share (ch. 2).
//!
//! [`fuzzing`] holds the entry points of the parsers' fuzz targets.

pub mod ball;
pub mod config;
pub mod detail;
pub mod frames;
pub mod fuzzing;
pub mod humanoid;
pub mod kick;
pub mod league;
pub mod localization;
pub mod math;
pub mod messages;
pub mod motion;
pub mod msl;
pub mod obstacles;
pub mod params;
pub mod play;
pub mod remote;
pub mod truth;
pub mod vision;
pub mod worldstate;

#[cfg(test)]
mod tests {
    /// The layering of DESIGN.md: the robot software depends on no other
    /// Touchline crate, the simulator above all (it depends on this one).
    #[test]
    fn the_agent_crate_depends_on_no_other_touchline_crate() {
        let manifest: toml::Table = include_str!("../Cargo.toml").parse().expect("agent/Cargo.toml parses");
        for section in ["dependencies", "dev-dependencies", "build-dependencies"] {
            let Some(deps) = manifest.get(section).and_then(|d| d.as_table()) else { continue };
            for name in deps.keys() {
                assert!(!name.starts_with("touchline"), "agent/Cargo.toml [{section}] names {name}");
            }
        }
    }
}
