//! Kicks (thesis §6.1.4, §6.1.5): kick power estimation (Table 6.1) and the
//! laser range lob analyzer that calibrates it.

pub mod kick_power;
pub mod lob_analyzer;
