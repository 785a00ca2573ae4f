//! Whole matches faster than real time: the MSL team match and the SPL
//! match, each running full teams of agents against the simulated world,
//! with their events and the order statistics of the figures they report.

pub mod match_events;
pub mod spl_match;
pub mod statistics;
pub mod team_match;
