//! Everything of Touchline that crosses a process or machine boundary.
//!
//! - [`codec`]: the one compact, versioned, length-checked binary format;
//! - [`gamecontroller`]: the SPL GameController's control and return packets;
//! - [`gamecontroller_link`]: their UDP sockets, robot and referee side;
//! - [`gamecontroller_sim`]: the SPL referee simulator's game;
//! - [`log_message`], [`log_writer`], [`log_recorder`], [`log_ring`],
//!   [`log_manual`], [`log_recover`], [`log_reader`]: the MCAP match logs;
//!   [`log_schema`] and [`log_proto`]: their protobuf schema and messages;
//! - [`referee_signal`]: either referee's calls as the agent's referee signal;
//! - [`refbox`]: the MSL RefBox's commands, world state and framing;
//! - [`refbox_link`]: the RefBox's TCP client and the MSL referee simulator;
//! - [`schedule`]: fixed-rate sending with time as an input;
//! - [`team`]: the UDP team network carrying each robot's shared state;
//! - [`rtdb`]: the local RTDB between a robot's body and its agent, over
//!   iceoryx2 shared memory; [`heartbeat`]: each agent's cycle heartbeat on it.
//! - [`fuzzing`]: one entry point per decoder for the fuzz targets.
//!
//! Nothing here panics on bad input: malformed data is an error value, or is
//! counted and dropped.

pub mod codec;
pub mod command_auth;
pub mod fuzzing;
pub mod gamecontroller;
pub mod gamecontroller_link;
pub mod gamecontroller_sim;
pub mod heartbeat;
pub mod log_clip;
pub mod log_figures;
pub mod log_json;
pub mod log_manual;
pub mod log_message;
pub mod log_proto;
pub mod log_reader;
pub mod log_recorder;
pub mod log_recover;
pub mod log_ring;
pub mod log_schema;
pub mod log_synth;
pub mod log_writer;
pub mod netem;
pub mod refbox;
pub mod refbox_link;
pub mod referee_signal;
pub mod rtdb;
pub mod schedule;
pub mod stream_netem;
pub mod team;
