//! The field view panel: the station's robots, their ball and obstacles, and
//! the simulator's ground truth when there is one.

use crate::gui::Panel;
use crate::station::view::StationView;
use touchline_agent::worldstate::RobotId;
use touchline_widgets::{FieldLayers, FieldScene, FieldView, FieldViewState, SceneRobot, TeamRow};

/// Keeps the layer switches and the user's zoom and pan between frames.
#[derive(Default)]
pub struct FieldPanel {
    pub layers: FieldLayers,
    pub view: FieldViewState,
    /// Whose world-model layers are drawn; `None` for the whole team.
    pub focus: Option<RobotId>,
}

impl Panel for FieldPanel {
    fn title(&self) -> &str {
        "Field"
    }

    fn ui(&mut self, ui: &mut egui::Ui, view: &StationView) {
        let robots = view
            .robots
            .values()
            .map(|e| SceneRobot {
                state: &e.shared,
                stale: TeamRow { state: &e.shared, staleness_ms: e.staleness_ms }.is_stale(),
                detail: e.detail.as_ref(),
            })
            .collect();
        let scene = FieldScene { league: &view.league, robots, truth: view.truth.as_ref(), focus: self.focus };
        FieldView::new(&scene, self.layers).show(ui, &mut self.view);
    }
}
