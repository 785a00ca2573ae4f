//! What the basestation sends the robots to steer them (thesis §6.1.1–6.1.2):
//! team control — colour, goal side, formation, the virtual ON/OFF switch,
//! fixed roles ([`team_control`]) — and the cursor without its window,
//! `touchline drive` ([`drive`]; a humanoid's walk, [`walk_drive`]).

pub mod drive;
pub mod team_control;
pub mod walk_drive;
