//! The team table panel: one row per robot the station has heard.

use super::Panel;
use crate::station_view::StationView;
use touchline_widgets::{TeamRow, TeamTable};

#[derive(Default)]
pub struct TeamTablePanel;

impl Panel for TeamTablePanel {
    fn title(&self) -> &str {
        "Team"
    }

    fn ui(&mut self, ui: &mut egui::Ui, view: &StationView) {
        let rows: Vec<TeamRow<'_>> =
            view.robots.values().map(|e| TeamRow { state: &e.shared, staleness_ms: e.staleness_ms }).collect();
        egui::ScrollArea::vertical().show(ui, |ui| TeamTable::new(&rows).show(ui));
    }
}
