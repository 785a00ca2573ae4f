//! What each tab of the dock draws: the panels, borrowed from the
//! basestation for one frame, drawing the frame's view.

use super::{Tab, Tool};
use crate::gui::Panel;
use crate::gui::panels::field_panel::FieldPanel;
use crate::gui::panels::inspector;
use crate::gui::panels::league_monitor_panel::LeagueMonitorPanel;
use crate::gui::panels::player_panel::PlayerPanel;
use crate::gui::panels::plot_panel::PlotPanel;
use crate::gui::panels::team_control_panel::TeamControlPanel;
use crate::gui::panels::team_panel::TeamTablePanel;
use crate::gui::tools::calibration_panel::CalibrationPanel;
use crate::gui::tools::colour_calibration_panel::ColourCalibrationPanel;
use crate::gui::tools::cursor_panel::CursorPanel;
use crate::gui::tools::lob_analyzer::LobAnalyzerPanel;
use crate::gui::tools::puppeteer_panel::PuppeteerPanel;
use crate::gui::tools::robot_eye_panel::RobotEyePanel;
use crate::gui::tools::sonar_lab::SonarLabPanel;
use crate::gui::tools::spl_cursor_panel::SplCursorPanel;
use crate::station::view::StationView;
use egui_dock::{NodePath, TabViewer};
use std::collections::BTreeMap;

/// The panels one frame of the dock draws, and what it asks of the workspace.
pub struct Tabs<'a> {
    pub view: &'a StationView,
    /// Whether the view is live (a replay shows the past: nothing to command).
    pub live: bool,
    pub fields: &'a mut BTreeMap<u32, FieldPanel>,
    pub plots: &'a mut BTreeMap<u32, PlotPanel>,
    pub team: &'a mut TeamTablePanel,
    pub control: &'a mut TeamControlPanel,
    pub player: &'a mut PlayerPanel,
    pub sonar_lab: &'a mut SonarLabPanel,
    pub lob_analyzer: &'a mut LobAnalyzerPanel,
    pub calibration: &'a mut CalibrationPanel,
    pub cursor: &'a mut CursorPanel,
    pub cursor_error: &'a Option<String>,
    pub puppeteer: &'a mut PuppeteerPanel,
    pub spl_cursor: &'a mut SplCursorPanel,
    pub league_monitor: &'a mut LeagueMonitorPanel,
    pub colour_calibration: &'a mut ColourCalibrationPanel,
    pub robot_eye: &'a mut RobotEyePanel,
    /// Tabs the operator added from a leaf's "+" menu, applied after the dock is drawn.
    pub added: Vec<(NodePath, Tab)>,
    /// The numbers the next new field view and plot take.
    pub next_field: u32,
    pub next_plot: u32,
}

impl TabViewer for Tabs<'_> {
    type Tab = Tab;

    fn id(&mut self, tab: &mut Tab) -> egui::Id {
        egui::Id::unique(("basestation_tab", *tab))
    }

    fn title(&mut self, tab: &mut Tab) -> egui::WidgetText {
        tab.title().into()
    }

    fn ui(&mut self, ui: &mut egui::Ui, tab: &mut Tab) {
        let view = self.view;
        match *tab {
            Tab::Field(n) => self.fields.entry(n).or_default().ui(ui, view),
            Tab::Plot(n) => self.plots.entry(n).or_default().ui(ui, view),
            Tab::TeamTable => self.team.ui(ui, view),
            Tab::TeamControl => {
                let live = self.live;
                ui.add_enabled_ui(live, |ui| self.control.ui(ui, view));
            }
            Tab::Inspector => match self.team.selected.and_then(|id| view.robots.get(&id)) {
                Some(entry) => {
                    if inspector::show(ui, entry) {
                        self.team.selected = None;
                    }
                }
                None => {
                    ui.weak("Click a robot in the team table to inspect it.");
                }
            },
            Tab::LogPlayer => {
                if self.player.is_replaying() {
                    self.player.ui(ui);
                } else {
                    self.player.idle_ui(ui);
                }
            }
            Tab::Tool(tool) => {
                if tool == Tool::RobotEye {
                    // The viewer classifies with the table as it is being painted.
                    let c = &self.colour_calibration;
                    self.robot_eye.set_table(c.shared_table(), c.table_version());
                }
                let panel: &mut dyn Panel = match tool {
                    Tool::SonarLab => self.sonar_lab,
                    Tool::LobAnalyzer => self.lob_analyzer,
                    Tool::CameraCalibration => self.calibration,
                    Tool::Cursor => self.cursor,
                    Tool::Puppeteer => self.puppeteer,
                    Tool::SplCursor => self.spl_cursor,
                    Tool::LeagueMonitor => self.league_monitor,
                    Tool::ColourCalibration => self.colour_calibration,
                    Tool::RobotEye => self.robot_eye,
                };
                panel.ui(ui, view);
                if tool == Tool::Cursor
                    && let Some(e) = self.cursor_error
                {
                    ui.colored_label(ui.visuals().warn_fg_color, e);
                }
            }
        }
    }

    fn scroll_bars(&self, tab: &Tab) -> [bool; 2] {
        // The field, plots and tools with canvases fill their tab; the
        // table and the forms scroll.
        match tab {
            Tab::Field(_) | Tab::Plot(_) | Tab::LogPlayer => [false, false],
            Tab::Tool(
                Tool::SonarLab | Tool::LobAnalyzer | Tool::CameraCalibration | Tool::ColourCalibration | Tool::RobotEye,
            ) => [false, false],
            _ => [true, true],
        }
    }

    fn add_popup(&mut self, ui: &mut egui::Ui, path: NodePath) {
        ui.set_min_width(180.0);
        if ui.button("New field view").clicked() {
            self.added.push((path, Tab::Field(self.next_field)));
        }
        if ui.button("New plot").clicked() {
            self.added.push((path, Tab::Plot(self.next_plot)));
        }
        ui.separator();
        for tab in Tab::SINGLE.into_iter().chain(Tool::ALL.map(Tab::Tool)) {
            if ui.button(tab.title()).clicked() {
                self.added.push((path, tab));
            }
        }
    }
}
