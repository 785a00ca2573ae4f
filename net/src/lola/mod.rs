//! The NAO V6 body back-end: LoLA, the robot's low-level interface (issue
//! 21; the facts and their sources are in docs/ROBOTS.md, "LoLA").
//!
//! LoLA listens on a Unix stream socket ([`DEFAULT_SOCKET_PATH`]) and, every
//! [`LOLA_PERIOD_S`], writes one MessagePack map of sensor values
//! ([`LolaSensors`]); the client answers with one map of actuator values
//! ([`LolaActuators`]).
//!
//! - [`msgpack`]: the reader and writer of the MessagePack subset LoLA uses;
//! - [`indices`]: the order inside each array (joints, foot sensors, touch);
//! - [`decode`]: typed decode errors and the strict map walk both messages use;
//! - [`sensors`], [`actuators`]: the two messages, both directions, and the
//!   safe-state actuator frame;
//! - [`framer`]: whole messages out of a byte stream, with resynchronisation;
//! - [`link`]: the agent's client, newest frame first, with reconnects;
//!   [`params`] its tunables (`assets/robot/lola.toml`);
//! - [`server`]: LoLA's side, for the simulator and tests;
//! - [`body`]: the frames in the humanoid agent's terms (its body model's
//!   joints and the IMU), and its joint drives as an actuator frame;
//! - [`humanoid_frames`]: whole frames and commands of the humanoid's RTDB
//!   both ways, for the agent's `--body lola` and the simulator's `--lola`.

pub mod actuators;
pub mod body;
pub mod decode;
pub mod framer;
pub mod humanoid_frames;
pub mod indices;
pub mod link;
pub mod msgpack;
pub mod params;
pub mod sensors;
pub mod server;

#[cfg(test)]
mod socket_tests;
#[cfg(test)]
pub(crate) mod tests;

pub use actuators::LolaActuators;
pub use body::{LolaBodyError, LolaJointMap, LolaSenses};
pub use decode::{DecodeErrorKind, LolaDecodeError};
pub use indices::{Fsr, JOINTS, Joint, Touch};
pub use link::{LolaCounters, LolaLink, LolaLinkError};
pub use params::LolaLinkParams;
pub use sensors::{Battery, LolaSensors, RobotConfig};
pub use server::{LolaServer, LolaServerConn, LolaServerError};

/// Where LoLA listens on a NAO V6.
pub const DEFAULT_SOCKET_PATH: &str = "/tmp/robocup";

/// s between LoLA's sensor frames (about 83 Hz).
pub const LOLA_PERIOD_S: f64 = 0.012;
