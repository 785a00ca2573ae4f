//! The field view panel: the station's robots, their ball and obstacles, and
//! the simulator's ground truth when there is one. Each field view keeps its
//! own layers, chosen from a compact strip above it, so one view can show
//! the team while another shows one robot's world model.

use crate::gui::Panel;
use crate::station::view::StationView;
use egui::PopupCloseBehavior;
use egui::containers::menu::{MenuButton, MenuConfig};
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

impl FieldPanel {
    pub fn with_layers(layers: FieldLayers) -> Self {
        FieldPanel { layers, ..FieldPanel::default() }
    }

    /// The strip above the field: the layers menu and whose layers are shown.
    fn strip(&mut self, ui: &mut egui::Ui, view: &StationView) {
        ui.horizontal(|ui| {
            let config = MenuConfig::new().close_behavior(PopupCloseBehavior::CloseOnClickOutside);
            MenuButton::new("Layers").config(config).ui(ui, |ui| layer_switches(ui, &mut self.layers, view));
            egui::ComboBox::from_id_salt(ui.scope_id().with("shown"))
                .selected_text(focus_text(self.focus))
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut self.focus, None, focus_text(None));
                    for id in view.robots.keys() {
                        ui.selectable_value(&mut self.focus, Some(*id), focus_text(Some(*id)));
                    }
                })
                .response
                .on_hover_text("Whose world-model layers this view draws");
            ui.weak(self.layers.summary());
        });
    }
}

/// Every layer, grouped as the thesis' basestation groups them.
fn layer_switches(ui: &mut egui::Ui, layers: &mut FieldLayers, view: &StationView) {
    ui.strong("Match");
    ui.checkbox(&mut layers.robots, "Robots");
    ui.checkbox(&mut layers.labels, "Labels");
    ui.checkbox(&mut layers.ball, "Ball");
    ui.checkbox(&mut layers.obstacles, "Obstacles");
    ui.add_enabled(view.truth.is_some(), egui::Checkbox::new(&mut layers.ground_truth, "Ground truth"))
        .on_disabled_hover_text("Only a hosted simulated match knows the truth");
    ui.separator();
    ui.strong("World model");
    ui.checkbox(&mut layers.line_points, "Line points");
    ui.checkbox(&mut layers.ball_measurements, "Ball measurements");
    ui.checkbox(&mut layers.obstacle_limits, "Obstacle limits");
    ui.checkbox(&mut layers.trajectory, "Airborne trajectory");
    ui.separator();
    ui.strong("Play");
    ui.checkbox(&mut layers.pass_lines, "Pass lines");
    ui.checkbox(&mut layers.covers, "Covers");
    ui.separator();
    ui.horizontal(|ui| {
        if ui.button("All").clicked() {
            *layers = FieldLayers::all();
        }
        if ui.button("Match view").clicked() {
            *layers = FieldLayers::default();
        }
    });
}

/// "All robots" or "Robot 3".
fn focus_text(focus: Option<RobotId>) -> String {
    focus.map_or_else(|| "All robots".to_string(), |id| format!("Robot {id}"))
}

impl Panel for FieldPanel {
    fn title(&self) -> &str {
        "Field"
    }

    fn ui(&mut self, ui: &mut egui::Ui, view: &StationView) {
        self.strip(ui, view);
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
