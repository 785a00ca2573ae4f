//! The team table: one row per robot with its role, behaviour, pose, how
//! well its pose fits the field lines, battery and how long ago the station
//! last heard from it.

use egui::{Color32, RichText, Ui};
use touchline_agent::worldstate::SharedState;

/// A robot not heard from for longer than this is stale (ms): at the team
/// network's 10 Hz, five missed datagrams in a row.
pub const STALE_AFTER_MS: f64 = 500.0;

/// One row of the table.
#[derive(Clone, Copy, Debug)]
pub struct TeamRow<'a> {
    pub state: &'a SharedState,
    /// Time since the robot's last datagram, ms.
    pub staleness_ms: f64,
}

impl TeamRow<'_> {
    pub fn is_stale(&self) -> bool {
        self.staleness_ms > STALE_AFTER_MS
    }
}

/// The label of a robot's row, which tests and screen readers find it by.
pub fn robot_label(id: u8) -> String {
    format!("Robot {id}")
}

const HEADERS: [&str; 9] = ["Robot", "Role", "Behaviour", "x m", "y m", "Heading °", "Loc fit", "Battery", "Age ms"];

/// Colours of the table.
#[derive(Clone, Debug)]
pub struct TeamTableStyle {
    pub stale: Color32,
    /// Battery below this fraction is shown in `low_battery`.
    pub low_battery_below: f32,
    pub low_battery: Color32,
    /// Localization fit below this fraction is shown in `poor_localization`.
    pub poor_localization_below: f32,
    pub poor_localization: Color32,
}

impl Default for TeamTableStyle {
    fn default() -> Self {
        Self {
            stale: Color32::from_rgb(230, 50, 50),
            low_battery_below: 0.2,
            low_battery: Color32::from_rgb(230, 150, 30),
            poor_localization_below: 0.5,
            poor_localization: Color32::from_rgb(230, 150, 30),
        }
    }
}

/// The team table widget.
pub struct TeamTable<'a> {
    rows: &'a [TeamRow<'a>],
    style: TeamTableStyle,
}

impl<'a> TeamTable<'a> {
    pub fn new(rows: &'a [TeamRow<'a>]) -> Self {
        Self { rows, style: TeamTableStyle::default() }
    }

    pub fn style(mut self, style: TeamTableStyle) -> Self {
        self.style = style;
        self
    }

    pub fn show(self, ui: &mut Ui) {
        if self.rows.is_empty() {
            ui.label("No robots heard yet.");
            return;
        }
        egui::Grid::new("team_table").striped(true).num_columns(HEADERS.len()).show(ui, |ui| {
            for h in HEADERS {
                ui.strong(h);
            }
            ui.end_row();
            for row in self.rows {
                self.row(ui, row);
                ui.end_row();
            }
        });
    }

    fn row(&self, ui: &mut Ui, row: &TeamRow<'_>) {
        let r = &row.state.robot;
        ui.label(robot_label(r.id));
        ui.label(r.role.name());
        ui.label(r.behaviour.name());
        ui.monospace(format!("{:6.2}", r.pose.position.x));
        ui.monospace(format!("{:6.2}", r.pose.position.y));
        ui.monospace(format!("{:4.0}", r.pose.heading.to_degrees()));
        let fit = RichText::new(format!("{:3.0} %", r.localization_quality * 100.0)).monospace();
        ui.label(if r.localization_quality < self.style.poor_localization_below {
            fit.color(self.style.poor_localization)
        } else {
            fit
        });
        let battery = RichText::new(format!("{:3.0} %", r.battery * 100.0)).monospace();
        ui.label(if r.battery < self.style.low_battery_below {
            battery.color(self.style.low_battery)
        } else {
            battery
        });
        let age = RichText::new(format!("{:5.0}", row.staleness_ms)).monospace();
        ui.label(if row.is_stale() { age.color(self.style.stale).strong() } else { age });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stale_after_half_a_second() {
        let s = SharedState::default();
        assert!(!TeamRow { state: &s, staleness_ms: STALE_AFTER_MS }.is_stale());
        assert!(TeamRow { state: &s, staleness_ms: STALE_AFTER_MS + 1.0 }.is_stale());
    }

    #[test]
    fn rows_are_labelled_by_robot_number() {
        assert_eq!(robot_label(3), "Robot 3");
    }
}
