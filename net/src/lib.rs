//! Everything of Touchline that crosses a process or machine boundary.
//!
//! - [`codec`]: the one compact, versioned, length-checked binary format;
//! - [`gamecontroller`]: the SPL GameController's control and return packets;
//! - [`team`]: the UDP team network carrying each robot's shared state;
//! - [`rtdb`]: the local RTDB between a robot's body and its agent, over
//!   iceoryx2 shared memory.
//!
//! Nothing here panics on bad input: malformed data is an error value, or is
//! counted and dropped.

pub mod codec;
pub mod gamecontroller;
pub mod rtdb;
pub mod team;
