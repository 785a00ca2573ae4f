//! Decisions (thesis §3.2.1.4, §4.2 stages 7–11, §5.1.1.2): the game state
//! from the referee, the team's strategy and formation, role selection and
//! the behaviours roles run, set-piece passes, the coach, the charge limit
//! and head control.

pub mod behaviours;
pub mod charge_limit;
pub mod coach;
pub mod formation;
pub mod game_state;
pub mod head;
pub mod pass_coordination;
pub mod roles;
pub mod strategy;
