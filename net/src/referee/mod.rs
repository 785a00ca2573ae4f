//! Both leagues' referees and what the robots take from them: the SPL
//! GameController (DESIGN.md "SPL GameController"; thesis §3.1.2, §5.1) —
//! its packets ([`gamecontroller`]), UDP links ([`gamecontroller_link`]) and
//! referee simulator ([`gamecontroller_sim`]); the MSL RefBox (DESIGN.md
//! "MSL RefBox"; thesis §3.1.1, §3.2.1.5) — its protocol ([`refbox`]) and
//! TCP client and referee simulator ([`refbox_link`]); and either one's
//! calls as the agent's referee signal ([`referee_signal`], thesis §4.2).
//! The GameController's monitor protocol: the station's league monitor
//! ([`league_monitor`]) and the referee simulator's side of it
//! ([`monitor_service`]).

pub mod gamecontroller;
pub mod gamecontroller_link;
pub mod gamecontroller_sim;
pub mod league_monitor;
pub mod monitor_service;
pub mod refbox;
pub mod refbox_link;
pub mod referee_signal;
