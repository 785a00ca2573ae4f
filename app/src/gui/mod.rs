//! The eframe basestation: panels that draw a [`StationView`], composed into
//! one window, fed by a [`ViewSource`] (live network, embedded simulated
//! match or log player).

mod layout;
pub mod panels;
mod referee_menu;
mod render;
mod screenshot;
mod settings;
pub mod tools;
mod top_bar;

pub use panels::{field_panel, inspector, league_monitor_panel, player_panel, team_control_panel, team_panel};
pub use tools::{calibration_panel, cursor_panel, lob_analyzer, puppeteer_panel, sonar_lab, spl_cursor_panel};

pub use calibration_panel::{CAMERA_VIEW_LABEL, CalibrationPanel};
pub use field_panel::FieldPanel;
pub use layout::{Layout, Theme};
pub use league_monitor_panel::{LEAGUE_MONITOR_FIELD_LABEL, LEAGUE_MONITOR_TABLE_LABEL, LeagueMonitorPanel};
pub use lob_analyzer::{LobAnalyzerPanel, kick_label};
pub use player_panel::{PlayerPanel, time_label};
pub use puppeteer_panel::PuppeteerPanel;
pub use render::{
    basestation_harness, calibration_panel_harness, cursor_panel_harness, league_monitor_demo, league_monitor_harness,
    lob_analyzer_harness, render_basestation_png, render_league_monitor_png, render_puppeteer_png,
    render_spl_cursor_png, render_tool_png, sonar_lab_harness,
};
pub use screenshot::{ScreenshotError, ScreenshotRequest, run_gui_with_screenshot, write_png};
pub use sonar_lab::{EditMode, SonarLabPanel};
pub use spl_cursor_panel::SplCursorPanel;
pub use team_control_panel::TeamControlPanel;
pub use team_panel::TeamTablePanel;
// The widget types the panels expose, so users of the app need not name the widgets crate.
pub use touchline_widgets::lob_view::{LOB_PARABOLAS_LABEL, LOB_SCAN_LABEL};
pub use touchline_widgets::sonar_view::SONAR_VIEW_LABEL;
pub use touchline_widgets::{FIELD_VIEW_LABEL, FieldLayers, FieldViewState};

use crate::referee::manual::RefereeCall;
use crate::remote::team_control::ControlCommand;
pub use crate::station::RemoteCommand;
use crate::station::view::StationView;
use touchline_agent::worldstate::RobotId;

/// Where the basestation gets what it draws; asked once per frame.
pub trait ViewSource: Send {
    fn snapshot(&mut self) -> StationView;
    /// Carries out the operator's team control; a source without robots to
    /// command (a log) ignores it.
    fn command(&mut self, command: ControlCommand) {
        let _ = command;
    }
    /// Makes the operator's referee call; why not, when the source cannot.
    fn referee(&mut self, call: RefereeCall) -> Result<(), String> {
        let _ = call;
        Err("this source has no robots to referee".into())
    }
    /// The last hour this source recorded, as an MCAP for the log player.
    fn last_hour(&mut self) -> Result<Vec<u8>, String> {
        Err("this source keeps no log".into())
    }
    /// Sends a remote-operation command (the cursors', the joint
    /// puppeteer's) to its robot; why not, when the source cannot.
    fn remote(&mut self, command: RemoteCommand) -> Result<(), String> {
        let _ = command;
        Err("this source has no robots to drive".into())
    }
    /// The operator's hand on a simulated robot: moves joint `joint` of
    /// robot `robot` to `angle`, rad.
    fn push_joint(&mut self, robot: RobotId, joint: &str, angle: f64) -> Result<(), String> {
        let _ = (robot, joint, angle);
        Err("only a hosted simulated robot can be moved from here: move a real one by hand".into())
    }
}

/// One panel of the basestation: it draws the current view into its ui.
pub trait Panel {
    fn title(&self) -> &str;
    fn ui(&mut self, ui: &mut egui::Ui, view: &StationView);
}

/// Room for the team-control panel beside the team table.
const TEAM_CONTROL_WIDTH: f32 = 360.0;
const WINDOW_SIZE: [f32; 2] = [1280.0, 800.0];
const APP_NAME: &str = "Touchline";
/// How often an idle window checks for SIGTERM or SIGINT.
const SIGNAL_POLL: std::time::Duration = std::time::Duration::from_millis(200);

/// The tools the top bar opens in place of the field view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    SonarLab,
    LobAnalyzer,
    CameraCalibration,
    Cursor,
    /// The joint puppeteer (§6.2.1).
    Puppeteer,
    /// The NAO cursor (§6.2.4).
    SplCursor,
    /// Both teams as the GameController's monitor side sees them.
    LeagueMonitor,
}

/// The basestation's panels and layout, without a source: the eframe app and
/// the offscreen renderer both drive it.
#[derive(Default)]
pub struct Basestation {
    pub field: FieldPanel,
    pub team: TeamTablePanel,
    pub control: TeamControlPanel,
    pub referee: referee_menu::RefereeMenu,
    /// The log player: while it replays, every panel draws its view.
    pub player: PlayerPanel,
    pub layout: Layout,
    pub theme: Theme,
    /// The theme last handed to egui.
    applied_theme: Option<Theme>,
    /// The robot the inspector showed last frame.
    inspected: Option<touchline_agent::worldstate::RobotId>,
    /// The tool shown instead of the field and team; `None` for the field.
    pub tool: Option<Tool>,
    pub sonar_lab: SonarLabPanel,
    pub lob_analyzer: LobAnalyzerPanel,
    pub calibration: CalibrationPanel,
    pub cursor: cursor_panel::CursorPanel,
    /// Why the last cursor command could not go.
    pub cursor_error: Option<String>,
    pub puppeteer: PuppeteerPanel,
    pub spl_cursor: SplCursorPanel,
    pub league_monitor: LeagueMonitorPanel,
}

impl Basestation {
    /// Top bar, team table at the bottom, field view in the rest (or the chosen tool).
    pub fn show(&mut self, ui: &mut egui::Ui, view: &StationView) {
        if self.applied_theme != Some(self.theme) {
            ui.ctx().set_theme(self.theme.preference());
            self.applied_theme = Some(self.theme);
        }
        egui::Panel::top("basestation_top_bar").show(ui, |ui| {
            top_bar::show(ui, &mut self.field.layers, &mut self.field.focus, view);
            let live = !self.player.is_replaying();
            ui.horizontal(|ui| {
                top_bar::tools(ui, &mut self.tool);
                ui.separator();
                self.layout.menu_ui(ui, &mut self.theme, &mut self.tool);
                self.player.menu_ui(ui, &view.league);
                ui.separator();
                // A replay shows the past: nothing to command or referee in it.
                ui.add_enabled_ui(live, |ui| self.referee.ui(ui, view));
                ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| top_bar::status(ui, view));
            });
        });
        let tool: Option<&mut dyn Panel> = match self.tool {
            Some(Tool::SonarLab) => Some(&mut self.sonar_lab),
            Some(Tool::LobAnalyzer) => Some(&mut self.lob_analyzer),
            Some(Tool::CameraCalibration) => Some(&mut self.calibration),
            Some(Tool::Cursor) => Some(&mut self.cursor),
            Some(Tool::Puppeteer) => Some(&mut self.puppeteer),
            Some(Tool::SplCursor) => Some(&mut self.spl_cursor),
            Some(Tool::LeagueMonitor) => Some(&mut self.league_monitor),
            None => None,
        };
        if self.player.is_replaying() {
            egui::Panel::bottom("basestation_player").show(ui, |ui| self.player.ui(ui));
        }
        if let Some(panel) = tool {
            egui::CentralPanel::default_margins().show(ui, |ui| panel.ui(ui, view));
            return;
        }
        let layout = self.layout;
        if layout.team_table || layout.team_control {
            let dock = egui::Panel::bottom(layout.dock_id("basestation_team"))
                .resizable(true)
                .default_size(layout.team_dock_height)
                .show(ui, |ui| self.team_dock(ui, view));
            Layout::remember(&mut self.layout.team_dock_height, dock.response.rect.height());
        }
        let inspected = self.team.selected.filter(|_| layout.inspector).and_then(|id| view.robots.get(&id));
        if let Some(entry) = inspected {
            let dock = egui::Panel::right(layout.dock_id("basestation_inspector"))
                .resizable(true)
                .default_size(layout.inspector_width)
                .show(ui, |ui| inspector::show(ui, entry));
            Layout::remember(&mut self.layout.inspector_width, dock.response.rect.width());
            if dock.inner {
                self.team.selected = None;
            }
        }
        // The inspected robot's layers are the ones the field shows.
        if self.team.selected != self.inspected {
            self.field.focus = self.team.selected;
            self.inspected = self.team.selected;
        }
        egui::CentralPanel::default_margins().show(ui, |ui| self.field.ui(ui, view));
    }
}

impl Basestation {
    /// The team table and, beside it, team control: whichever are docked.
    fn team_dock(&mut self, ui: &mut egui::Ui, view: &StationView) {
        let live = !self.player.is_replaying();
        let (table, control) = (self.layout.team_table, self.layout.team_control);
        ui.horizontal_top(|ui| {
            if table {
                // The team table takes what team control leaves, and scrolls.
                let table_width = if control {
                    (ui.available_width() - TEAM_CONTROL_WIDTH).max(TEAM_CONTROL_WIDTH)
                } else {
                    ui.available_width()
                };
                let size = egui::vec2(table_width, ui.available_height());
                ui.allocate_ui_with_layout(size, egui::Layout::top_down(egui::Align::Min), |ui| {
                    ui.set_width(table_width);
                    panel_with_title(ui, &mut self.team, view);
                });
            }
            if table && control {
                ui.separator();
            }
            if control {
                ui.vertical(|ui| ui.add_enabled_ui(live, |ui| panel_with_title(ui, &mut self.control, view)));
            }
        });
    }

    /// One frame: the source's view drawn, then the operator's commands carried out.
    /// While the player replays, the live source still runs (and records),
    /// so going back to live needs no restart.
    pub fn frame(&mut self, ui: &mut egui::Ui, source: &mut dyn ViewSource) {
        let live = source.snapshot();
        if self.player.take_last_hour_request() {
            match source.last_hour() {
                Ok(bytes) => self.player.open_bytes(bytes, "the last hour", live.league.clone()),
                Err(e) => self.player.message = Some(e),
            }
        }
        let wall_s = f64::from(ui.input(|i| i.stable_dt));
        let view = self.player.view(wall_s).unwrap_or(live);
        self.show(ui, &view);
        let commands = self.control.take_commands();
        let calls = self.referee.take_calls();
        let mut remote: Vec<RemoteCommand> =
            self.cursor.take_requests().into_iter().map(RemoteCommand::Cursor).collect();
        let msl_cursor = remote.len();
        remote.extend(self.puppeteer.take_commands());
        remote.extend(self.spl_cursor.take_commands());
        let pushes = self.puppeteer.take_pushes();
        if self.player.is_replaying() {
            return;
        }
        for (k, command) in remote.into_iter().enumerate() {
            let cursor = matches!(command, RemoteCommand::Cursor(_));
            let sent = source.remote(command);
            if k < msl_cursor {
                self.cursor_error = sent.err();
            } else if let Err(e) = sent {
                let status = if cursor { &mut self.spl_cursor.status } else { &mut self.puppeteer.status };
                *status = Some((false, e));
            }
        }
        for command in self.calibration.take_commands() {
            self.calibration.feed.error = source.remote(command).err();
        }
        for (robot, joint, angle) in pushes {
            if let Err(e) = source.push_joint(robot, &joint, angle) {
                self.puppeteer.status = Some((false, e));
            }
        }
        for command in commands {
            source.command(command);
        }
        for call in calls {
            self.referee.last_error = source.referee(call).err();
        }
    }
}

fn panel_with_title(ui: &mut egui::Ui, panel: &mut dyn Panel, view: &StationView) {
    ui.heading(panel.title());
    panel.ui(ui, view);
}

/// The basestation window: asks its source for a view every frame.
pub struct BasestationApp {
    source: Box<dyn ViewSource>,
    station: Basestation,
    settings_path: Option<std::path::PathBuf>,
    saved: settings::GuiSettings,
    /// `--screenshot`: takes the picture and closes the window.
    photographer: Option<screenshot::Photographer>,
}

impl BasestationApp {
    pub fn new(source: Box<dyn ViewSource>) -> Self {
        let settings_path = settings::settings_path();
        let saved = match settings_path.as_deref().map(settings::load) {
            Some(Ok(s)) => s,
            Some(Err(e)) => {
                eprintln!("GUI settings ignored: {e}");
                settings::GuiSettings::default()
            }
            None => settings::GuiSettings::default(),
        };
        let mut station = Basestation::default();
        station.field.layers = saved.layers;
        station.layout = saved.layout;
        station.theme = saved.theme;
        Self { source, station, settings_path, saved, photographer: None }
    }

    /// Saves the settings when the operator changed them (a dock being
    /// dragged is saved once let go).
    fn remember(&mut self, ctx: &egui::Context) {
        let now = settings::GuiSettings {
            layers: self.station.field.layers,
            layout: self.station.layout,
            theme: self.station.theme,
        };
        if now == self.saved || ctx.input(|i| i.pointer.any_down()) {
            return;
        }
        if let Some(path) = &self.settings_path
            && let Err(e) = settings::save(path, &now)
        {
            eprintln!("GUI settings not saved: {e}");
        }
        self.saved = now;
    }
}

impl eframe::App for BasestationApp {
    /// Runs every frame, painted or not (a minimised window): a SIGTERM or
    /// SIGINT closes the window, so the usual exit drops the source, which
    /// merges its log and releases its shared memory.
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        if crate::station::termination_requested() {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
        // Keeps checking while nothing else asks for a frame.
        ctx.request_repaint_after(SIGNAL_POLL);
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.station.frame(ui, self.source.as_mut());
        self.remember(ui.ctx());
        if let Some(p) = &mut self.photographer {
            p.frame(ui.ctx());
        }
        // A live view: the data changes whether or not the user does anything.
        ui.ctx().request_repaint();
    }
}

/// Opens the basestation window (wgpu renderer) and runs until it is closed.
pub fn run_gui(source: Box<dyn ViewSource>) -> anyhow::Result<()> {
    run_window(BasestationApp::new(source))
}

/// Runs the window until it closes (by the user, a screenshot or a signal).
/// eframe drops the app, and with it the source, before it returns.
fn run_window(app: BasestationApp) -> anyhow::Result<()> {
    crate::station::stop_on_termination()?;
    let options = eframe::NativeOptions {
        renderer: eframe::Renderer::Wgpu,
        viewport: egui::ViewportBuilder::default().with_title(APP_NAME).with_inner_size(WINDOW_SIZE),
        ..Default::default()
    };
    eframe::run_native(APP_NAME, options, Box::new(|_cc| Ok(Box::new(app))))
        .map_err(|e| anyhow::anyhow!("the basestation window failed: {e}"))
}
