//! The match's panels: the field, the team table and control, the
//! inspector, the log player, the plots and the league monitor.

pub mod field_panel;
pub mod inspector;
pub mod league_monitor_panel;
pub mod player_panel;
pub mod plot_panel;
pub mod team_control_panel;
pub mod team_panel;
