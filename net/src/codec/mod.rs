//! The one wire format of Touchline: a compact, little-endian binary codec
//! inside a versioned, length-checked envelope.
//!
//! Every datagram, whether it crosses the team network (UDP) or the local
//! RTDB (iceoryx2), is
//!
//! ```text
//! offset  size  field
//!      0     4  magic "TLNT"
//!      4     1  version (= VERSION)
//!      5     1  kind (Kind code)
//!      6     2  payload length in bytes, u16
//!      8     8  sender wall clock, µs since the UNIX epoch, u64
//!     16     n  payload
//! ```
//!
//! Positions, velocities and angles travel as `f32` (sub-millimetre at field
//! scale, and half the bytes); times stay `f64` so that long runs keep their
//! microseconds. The decoder trusts nothing: it checks the envelope, that
//! the payload is consumed exactly, every enum code, every float's
//! finiteness and every list's count, and it never panics.
//!
//! The envelope, [`Kind`], [`Body`], [`encode`] and [`decode`] are in
//! `frame.rs`, the byte-level `Writer` and `Reader` in `wire.rs`, and each
//! message kind in its own file: `shared_state.rs`, `sensor_frame.rs`
//! (with `body_block.rs`, the body's hardware it shares with
//! `telemetry.rs`), `actuator_command.rs`, `detail.rs`, `coach.rs`,
//! `referee.rs`, `setup.rs`, `cursor.rs`, `humanoid.rs`, `humanoid_body.rs`
//! (a humanoid body and its agent on the RTDB) and `camera_frame.rs` (camera
//! images on request). Every public
//! item is re-exported here, at `codec::`.

mod actuator_command;
mod body_block;
mod camera_frame;
mod coach;
mod cursor;
mod detail;
mod frame;
mod humanoid;
mod humanoid_body;
mod referee;
mod sensor_frame;
mod setup;
mod shared_state;
mod telemetry;
#[cfg(test)]
pub(crate) mod tests;
mod wire;

pub use actuator_command::encode_actuator_command;
pub use camera_frame::{
    CameraChunk, CameraImageMessage, CameraRequest, ImageAssembler, ImageTooLarge, MAX_CHUNK_BYTES, MAX_CHUNKS,
    camera_code, camera_from_code, chunk_image, encode_camera_chunk, encode_camera_request,
};
pub use coach::{CoachMessage, MAX_COVER_ASSIGNMENTS, encode_coach};
pub use cursor::{CursorRequest, encode_cursor};
pub use detail::{
    MAX_DETAIL_BALLS, MAX_DETAIL_LINE_POINTS, MAX_DETAIL_OBSTACLES, MAX_DETAIL_TRAJECTORY, encode_detail,
};
pub use frame::{
    Body, Datagram, DecodeError, EncodeError, HEADER_LEN, Kind, MAGIC, MAX_DATAGRAM, VERSION, decode, encode,
};
pub use humanoid::{
    JointsRequest, MAX_COMMAND_DATAGRAM, MAX_JOINTS, SlotPlayError, SlotPlayRequest, encode_humanoid_telemetry,
    encode_joints, encode_slot_play,
};
pub use humanoid_body::{
    MAX_VISION_LINE_PIXELS, MAX_VISION_POSTS, encode_humanoid_command, encode_humanoid_sensors, encode_vision_frame,
};
pub use referee::{RefereeRelay, encode_referee};
pub use sensor_frame::{
    MAX_BALL_CANDIDATES, MAX_DEPTH_BALLS, MAX_FRONTAL_BLOBS, MAX_LINE_POINTS, MAX_OBSTACLE_POINTS, encode_sensor_frame,
};
pub use setup::{ALL_ROBOTS, RobotSetup, encode_setup};
pub use shared_state::{MAX_SHARED_OBSTACLES, TooLarge, encode_shared_state, encode_shared_state_within};
pub use telemetry::encode_msl_telemetry;

/// One sample of each humanoid kind, for tests across the crate.
#[cfg(test)]
pub(crate) fn humanoid_samples()
-> (JointsRequest, SlotPlayRequest, touchline_agent::humanoid::humanoid_remote::HumanoidTelemetry) {
    (humanoid::tests::sample_joints(), humanoid::tests::kick_request(), humanoid::tests::sample_telemetry())
}
