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

const HEADERS: [&str; 10] =
    ["Robot", "Role", "Behaviour", "x m", "y m", "Heading °", "Loc fit", "Battery", "Age ms", "Anomalies"];

/// Something in a robot's record an operator should notice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anomaly {
    /// Not heard from for longer than [`STALE_AFTER_MS`].
    Stale,
    LowBattery,
    /// Its localization is lost and searching.
    Lost,
    /// Its heading sensor disagrees with its localization.
    HeadingMismatch,
    Fallen,
    /// Its role was fixed by the basestation.
    RoleForced,
    /// The coach is steering it.
    Coached,
}

impl Anomaly {
    pub fn tag(self) -> &'static str {
        match self {
            Anomaly::Stale => "stale",
            Anomaly::LowBattery => "battery",
            Anomaly::Lost => "lost",
            Anomaly::HeadingMismatch => "heading",
            Anomaly::Fallen => "fallen",
            Anomaly::RoleForced => "forced",
            Anomaly::Coached => "coached",
        }
    }
    pub fn explanation(self) -> &'static str {
        match self {
            Anomaly::Stale => "Not heard from for more than 500 ms",
            Anomaly::LowBattery => "Battery low",
            Anomaly::Lost => "Localization lost: searching for its pose",
            Anomaly::HeadingMismatch => "Heading sensor and localization disagree",
            Anomaly::Fallen => "Fallen: waiting to get up",
            Anomaly::RoleForced => "Role fixed by the basestation",
            Anomaly::Coached => "Steered by the coach",
        }
    }
    /// Faults are drawn in the warning colour, states the operator chose in a quiet one.
    pub fn is_fault(self) -> bool {
        !matches!(self, Anomaly::RoleForced | Anomaly::Coached)
    }
}

/// Every anomaly of `row`, faults first.
pub fn anomalies(row: &TeamRow<'_>, style: &TeamTableStyle) -> Vec<Anomaly> {
    let r = &row.state.robot;
    let f = r.flags;
    [
        (row.is_stale(), Anomaly::Stale),
        (r.battery < style.low_battery_below, Anomaly::LowBattery),
        (f.lost, Anomaly::Lost),
        (f.heading_mismatch, Anomaly::HeadingMismatch),
        (f.fallen, Anomaly::Fallen),
        (f.role_forced, Anomaly::RoleForced),
        (f.coached, Anomaly::Coached),
    ]
    .into_iter()
    .filter_map(|(on, a)| on.then_some(a))
    .collect()
}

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

impl TeamTableStyle {
    /// Faults in the warning colour, the operator's own choices in a quiet one.
    pub fn anomaly_colour(&self, anomaly: Anomaly, ui: &Ui) -> Color32 {
        if anomaly.is_fault() { self.poor_localization } else { ui.visuals().weak_text_color() }
    }
}

/// The team table widget.
pub struct TeamTable<'a> {
    rows: &'a [TeamRow<'a>],
    style: TeamTableStyle,
    selected: Option<u8>,
}

impl<'a> TeamTable<'a> {
    pub fn new(rows: &'a [TeamRow<'a>]) -> Self {
        Self { rows, style: TeamTableStyle::default(), selected: None }
    }

    pub fn style(mut self, style: TeamTableStyle) -> Self {
        self.style = style;
        self
    }

    /// The robot whose row is highlighted.
    pub fn selected(mut self, robot: Option<u8>) -> Self {
        self.selected = robot;
        self
    }

    /// Draws the table; returns the robot whose row was clicked.
    pub fn show(self, ui: &mut Ui) -> Option<u8> {
        if self.rows.is_empty() {
            ui.label("No robots heard yet.");
            return None;
        }
        let mut clicked = None;
        egui::Grid::new("team_table").striped(true).num_columns(HEADERS.len()).show(ui, |ui| {
            for h in HEADERS {
                ui.strong(h);
            }
            ui.end_row();
            for row in self.rows {
                if self.row(ui, row) {
                    clicked = Some(row.state.robot.id);
                }
                ui.end_row();
            }
        });
        clicked
    }

    /// One row; whether its robot was clicked.
    fn row(&self, ui: &mut Ui, row: &TeamRow<'_>) -> bool {
        let r = &row.state.robot;
        let clicked = ui
            .selectable_label(self.selected == Some(r.id), robot_label(r.id))
            .on_hover_text("Inspect this robot and show its layers")
            .clicked();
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
        ui.horizontal(|ui| {
            for a in anomalies(row, &self.style) {
                let colour = self.style.anomaly_colour(a, ui);
                ui.label(RichText::new(a.tag()).color(colour)).on_hover_text(a.explanation());
            }
        });
        clicked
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
    fn anomalies_list_faults_then_the_operator_s_choices() {
        use touchline_agent::worldstate::RobotFlags;
        let mut s = SharedState::default();
        s.robot.battery = 0.9;
        let style = TeamTableStyle::default();
        assert!(anomalies(&TeamRow { state: &s, staleness_ms: 10.0 }, &style).is_empty());
        s.robot.battery = 0.1;
        s.robot.flags = RobotFlags { fallen: true, heading_mismatch: true, role_forced: true, ..RobotFlags::default() };
        let found = anomalies(&TeamRow { state: &s, staleness_ms: 900.0 }, &style);
        assert_eq!(
            found,
            [Anomaly::Stale, Anomaly::LowBattery, Anomaly::HeadingMismatch, Anomaly::Fallen, Anomaly::RoleForced]
        );
        assert!(found.iter().take(4).all(|a| a.is_fault()) && !Anomaly::RoleForced.is_fault());
    }

    #[test]
    fn rows_are_labelled_by_robot_number() {
        assert_eq!(robot_label(3), "Robot 3");
    }
}
