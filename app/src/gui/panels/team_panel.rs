//! The team table panel: one row per robot the station has heard.

use crate::gui::Panel;
use crate::station::view::StationView;
use touchline_widgets::{TeamRow, TeamTable};

#[derive(Default)]
pub struct TeamTablePanel {
    /// The robot being inspected, whose layers the field shows.
    pub selected: Option<touchline_agent::worldstate::RobotId>,
}

impl Panel for TeamTablePanel {
    fn title(&self) -> &str {
        "Team"
    }

    fn ui(&mut self, ui: &mut egui::Ui, view: &StationView) {
        let rows: Vec<TeamRow<'_>> =
            view.robots.values().map(|e| TeamRow { state: &e.shared, staleness_ms: e.staleness_ms }).collect();
        let clicked = egui::ScrollArea::both().show(ui, |ui| TeamTable::new(&rows).selected(self.selected).show(ui));
        if let Some(id) = clicked.inner {
            // A second click on the same row lets it go.
            self.selected = (self.selected != Some(id)).then_some(id);
        }
    }
}
