//! What the basestation sends the robots to steer them (thesis §6.1.1–6.1.2):
//! team control — colour, goal side, formation, the virtual ON/OFF switch,
//! fixed roles ([`team_control`]) — and the cursor without its window,
//! `touchline drive` ([`drive`]; a humanoid's walk, [`walk_drive`]) — and the
//! station's gamepad for both cursor panels: its evdev reader
//! ([`gamepad_device`]) and what it asks of the cursors ([`gamepad_mapping`]).

pub mod drive;
pub mod gamepad_device;
pub mod gamepad_mapping;
pub mod team_control;
pub mod walk_drive;
