//! The basestation's log player (thesis §6.1.1): a recorded match log
//! replayed into the station's picture, with its markers ([`replay`]), and
//! the player's clock and clip marks ([`player`]). The station records in
//! [`crate::station::log`]; the log tools are `touchline log`. The plots
//! sample a whole log on their own reader ([`series_sampler`]).

pub mod player;
pub mod replay;
pub mod series_sampler;
