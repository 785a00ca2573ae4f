//! The eframe basestation: panels that draw a [`StationView`], each a tab of
//! one dock the operator arranges ([`dock`]), fed by a [`ViewSource`] (live
//! network, embedded simulated match or log player).

pub mod dock;
mod frame_driver;
mod layout;
pub mod panels;
mod referee_menu;
mod render;
mod screenshot;
pub mod settings;
pub mod tools;
mod top_bar;

pub use panels::{
    field_panel, inspector, league_monitor_panel, player_panel, plot_panel, team_control_panel, team_panel,
};
pub use tools::{
    calibration_panel, camera_images, colour_calibration_panel, cursor_panel, lob_analyzer, puppeteer_panel,
    robot_eye_panel, sonar_lab, spl_cursor_panel,
};

pub use calibration_panel::{CAMERA_VIEW_LABEL, CalibrationPanel};
pub use colour_calibration_panel::ColourCalibrationPanel;
pub use dock::{Preset, Tab, Tool, Workspace};
pub use field_panel::FieldPanel;
pub use frame_driver::FrameDriver;
pub use layout::Theme;
pub use league_monitor_panel::{LEAGUE_MONITOR_FIELD_LABEL, LEAGUE_MONITOR_TABLE_LABEL, LeagueMonitorPanel};
pub use lob_analyzer::{LobAnalyzerPanel, kick_label};
pub use player_panel::{PlayerPanel, time_label};
pub use plot_panel::{PLOT_LABEL, PlotPanel};
pub use puppeteer_panel::PuppeteerPanel;
pub use render::{
    basestation_harness, calibration_panel_harness, cursor_panel_harness, dock_harness_builder, league_monitor_demo,
    league_monitor_harness, lob_analyzer_harness, render_basestation_png, render_layout_png, render_league_monitor_png,
    render_puppeteer_png, render_spl_cursor_png, render_tool_png, sonar_lab_harness,
};
pub use robot_eye_panel::{ImageLogRequest, RobotEyePanel};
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
use std::collections::BTreeMap;
use std::sync::Arc;
use touchline_agent::league::LeagueProfile;
use touchline_agent::worldstate::RobotId;
use touchline_widgets::file_dialog::RecentFiles;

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
    /// Starts, changes or (with `None`) stops logging a robot's camera
    /// images into the match log; why not, when the source keeps no log.
    fn log_images(&mut self, request: Option<ImageLogRequest>) -> Result<(), String> {
        match request {
            None => Ok(()),
            Some(_) => Err("this source keeps no log of camera images".into()),
        }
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

const WINDOW_SIZE: [f32; 2] = [1280.0, 800.0];
const APP_NAME: &str = "Touchline";
/// How often an idle window checks for SIGTERM or SIGINT.
const SIGNAL_POLL: std::time::Duration = std::time::Duration::from_millis(200);
/// Set, the window reports when its first frame was drawn (the start-up figure).
const FIRST_FRAME_ENV: &str = "TOUCHLINE_REPORT_FIRST_FRAME";
/// What a dropped file is opened as, by its extension.
const LOG_EXTENSIONS: [&str; 1] = ["mcap"];
const IMAGE_EXTENSIONS: [&str; 4] = ["png", "jpg", "jpeg", "yuv"];

/// The basestation's panels and their dock, without a source: the eframe
/// app and the offscreen renderer both drive it.
pub struct Basestation {
    /// The dock: which panels are open, and where.
    pub workspace: Workspace,
    /// Each field view's layers, zoom and focus, by the number in its tab.
    pub fields: BTreeMap<u32, FieldPanel>,
    pub plots: BTreeMap<u32, PlotPanel>,
    pub team: TeamTablePanel,
    pub control: TeamControlPanel,
    pub referee: referee_menu::RefereeMenu,
    /// The log player: while it replays, every panel draws its view.
    pub player: PlayerPanel,
    pub theme: Theme,
    /// The theme last handed to egui.
    applied_theme: Option<Theme>,
    /// The robot the inspector showed last frame.
    inspected: Option<RobotId>,
    /// The tool last brought forward; setting it opens that tool's tab
    /// (`None` brings the first field view forward).
    pub tool: Option<Tool>,
    shown_tool: Option<Tool>,
    /// The operator's own layout, saved from the Layout menu.
    pub my_layout: Option<Workspace>,
    pub sonar_lab: SonarLabPanel,
    pub lob_analyzer: LobAnalyzerPanel,
    pub calibration: CalibrationPanel,
    pub cursor: cursor_panel::CursorPanel,
    /// Why the last cursor command could not go.
    pub cursor_error: Option<String>,
    pub puppeteer: PuppeteerPanel,
    pub spl_cursor: SplCursorPanel,
    pub league_monitor: LeagueMonitorPanel,
    /// NaoCalib: the colour table, shared with the robot's eye.
    pub colour_calibration: ColourCalibrationPanel,
    /// NaoViewer: its `image_log_request()` is the operator's request to log images.
    pub robot_eye: RobotEyePanel,
    /// Whether the player replayed last frame, to bring it forward when a replay starts.
    was_replaying: bool,
    /// Why the last file dropped onto the window could not be opened.
    pub drop_error: Option<String>,
    /// The view drawn last frame (live or replayed).
    last_view: Option<StationView>,
    /// The files picked or opened, by purpose, as the file dialogs keep them
    /// (in egui's memory, so that any panel adds to them).
    pub recent_files: RecentFiles,
    /// Whether `recent_files` has been handed to egui's memory yet.
    recent_files_shared: bool,
}

impl Default for Basestation {
    fn default() -> Self {
        Basestation::with_preset(Preset::Match)
    }
}

impl Basestation {
    /// A basestation laid out as `preset`, its plots following what the preset is for.
    pub fn with_preset(preset: Preset) -> Self {
        let mut station = Basestation {
            workspace: preset.workspace(),
            fields: BTreeMap::from([(0, FieldPanel::default())]),
            plots: BTreeMap::new(),
            team: TeamTablePanel::default(),
            control: TeamControlPanel::default(),
            referee: Default::default(),
            player: PlayerPanel::default(),
            theme: Theme::default(),
            applied_theme: None,
            inspected: None,
            tool: None,
            shown_tool: None,
            my_layout: None,
            sonar_lab: SonarLabPanel::default(),
            lob_analyzer: LobAnalyzerPanel::default(),
            calibration: CalibrationPanel::default(),
            cursor: Default::default(),
            cursor_error: None,
            puppeteer: PuppeteerPanel::default(),
            spl_cursor: SplCursorPanel::default(),
            league_monitor: LeagueMonitorPanel::default(),
            colour_calibration: ColourCalibrationPanel::default(),
            robot_eye: RobotEyePanel::default(),
            was_replaying: false,
            drop_error: None,
            last_view: None,
            recent_files: RecentFiles::default(),
            recent_files_shared: false,
        };
        station.plots.insert(0, PlotPanel::following(preset.plotted_field()));
        station
    }

    /// The view drawn last frame, live or replayed.
    pub fn last_view(&self) -> Option<&StationView> {
        self.last_view.as_ref()
    }

    /// The first field view (the one that follows the team table's selection).
    pub fn field(&self) -> &FieldPanel {
        self.fields.get(&0).or_else(|| self.fields.values().next()).expect("a basestation keeps its first field view")
    }

    pub fn field_mut(&mut self) -> &mut FieldPanel {
        self.fields.entry(0).or_default()
    }

    /// Opens `tab` (or brings it forward), with fresh state for a new field view or plot.
    pub fn open(&mut self, tab: Tab) {
        match tab {
            Tab::Field(n) => {
                self.fields.entry(n).or_default();
            }
            Tab::Plot(n) => {
                self.plots.entry(n).or_default();
            }
            Tab::Tool(t) => {
                self.tool = Some(t);
                self.shown_tool = Some(t);
            }
            _ => {}
        }
        self.workspace.open(tab);
    }

    /// Lays the dock out as `preset`.
    pub fn apply_preset(&mut self, preset: Preset) {
        self.workspace = preset.workspace();
        self.plots.entry(0).or_insert_with(|| PlotPanel::following(preset.plotted_field()));
    }

    fn act(&mut self, action: layout::MenuAction) {
        use layout::MenuAction;
        match action {
            MenuAction::Open(tab) => self.open(tab),
            MenuAction::Close(tab) => self.workspace.close(tab),
            MenuAction::NewField => self.open(Tab::Field(Workspace::next_number(&self.workspace.fields()))),
            MenuAction::NewPlot => {
                let n = Workspace::next_number(&self.workspace.plots());
                // A plot number reused starts empty.
                self.plots.insert(n, PlotPanel::default());
                self.open(Tab::Plot(n));
            }
            MenuAction::Preset(p) => self.apply_preset(p),
            MenuAction::SaveMine => self.my_layout = Some(self.workspace.clone()),
            MenuAction::RestoreMine => {
                if let Some(mine) = &self.my_layout {
                    self.workspace = mine.clone();
                }
            }
        }
    }

    /// Top bar (menus, game state, status), then the dock.
    pub fn show(&mut self, ui: &mut egui::Ui, view: &StationView) {
        if self.applied_theme != Some(self.theme) {
            ui.ctx().set_theme(self.theme.preference());
            self.applied_theme = Some(self.theme);
        }
        if self.tool != self.shown_tool {
            self.shown_tool = self.tool;
            let tab = self.tool.map_or(Tab::Field(0), Tab::Tool);
            self.open(tab);
        }
        let replaying = self.player.is_replaying();
        if replaying && !self.was_replaying {
            self.workspace.open(Tab::LogPlayer);
        }
        self.was_replaying = replaying;
        let mut actions = Vec::new();
        egui::Panel::top("basestation_top_bar").show(ui, |ui| {
            ui.horizontal(|ui| {
                layout::panels_menu(ui, &self.workspace, &mut actions);
                layout::layout_menu(ui, self.my_layout.is_some(), &mut self.theme, &mut actions);
                self.player.menu_ui(ui, &view.league);
                // A replay shows the past: nothing to command or referee in it.
                ui.add_enabled_ui(!replaying, |ui| self.referee.ui(ui, view));
                ui.separator();
                // The status corner first, so the game's counters get what is left.
                ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                    top_bar::status(ui, view);
                    ui.separator();
                    ui.with_layout(egui::Layout::left_to_right(egui::Align::Center), |ui| {
                        let mut notes = Vec::new();
                        if let Some(e) = &self.drop_error {
                            notes.push((e.as_str(), true));
                        }
                        if let Some(m) = &self.player.message {
                            notes.push((m.as_str(), false));
                        }
                        top_bar::game(ui, view, &notes);
                    });
                });
            });
        });
        self.dock(ui, view);
        for action in actions {
            self.act(action);
        }
        // The inspected robot's layers are the ones the first field view shows.
        if self.team.selected != self.inspected {
            self.field_mut().focus = self.team.selected;
            self.inspected = self.team.selected;
        }
    }

    fn dock(&mut self, ui: &mut egui::Ui, view: &StationView) {
        let next_field = Workspace::next_number(&self.workspace.fields());
        let next_plot = Workspace::next_number(&self.workspace.plots());
        let Basestation {
            workspace,
            fields,
            plots,
            team,
            control,
            player,
            sonar_lab,
            lob_analyzer,
            calibration,
            cursor,
            cursor_error,
            puppeteer,
            spl_cursor,
            league_monitor,
            colour_calibration,
            robot_eye,
            ..
        } = self;
        let mut tabs = dock::tabs::Tabs {
            view,
            live: !player.is_replaying(),
            fields,
            plots,
            team,
            control,
            player,
            sonar_lab,
            lob_analyzer,
            calibration,
            cursor,
            cursor_error,
            puppeteer,
            spl_cursor,
            league_monitor,
            colour_calibration,
            robot_eye,
            added: Vec::new(),
            next_field,
            next_plot,
        };
        egui::CentralPanel::default_margins().show(ui, |ui| {
            egui_dock::DockArea::new(&mut workspace.dock)
                .id(egui::Id::unique("basestation_dock"))
                .style(egui_dock::Style::from_egui(ui.style()))
                .show_add_buttons(true)
                .show_add_popup(true)
                .show_leaf_collapse_buttons(false)
                .show_leaf_close_all_buttons(false)
                .show_inside(ui, &mut tabs);
        });
        for (path, tab) in std::mem::take(&mut tabs.added) {
            if self.workspace.is_open(tab) {
                self.open(tab);
                continue;
            }
            if let Tab::Plot(n) = tab {
                self.plots.insert(n, PlotPanel::default());
            }
            self.workspace.dock.set_focused_node_and_surface(path);
            self.workspace.dock.push_to_focused_leaf(tab);
        }
    }

    /// Opens what was dropped onto the window: a log in the player, an image
    /// or a folder of images in camera calibration.
    fn open_dropped(&mut self, files: Vec<egui::DroppedFileHandle>, league: &Arc<LeagueProfile>) {
        for file in files {
            let path = file.path().to_path_buf();
            let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).unwrap_or_default();
            if LOG_EXTENSIONS.contains(&ext.as_str()) {
                self.player.open_file(path, league.clone());
                self.workspace.open(Tab::LogPlayer);
                self.drop_error = None;
            } else if path.is_dir() || IMAGE_EXTENSIONS.contains(&ext.as_str()) {
                // Into the vision tool in front, else camera calibration.
                match self.tool {
                    Some(Tool::ColourCalibration) => self.colour_calibration.feed.open_path(&path),
                    Some(Tool::RobotEye) => self.robot_eye.feed.open_path(&path),
                    _ => {
                        self.calibration.open_path(&path);
                        self.open(Tab::Tool(Tool::CameraCalibration));
                    }
                }
                self.drop_error = None;
            } else {
                self.drop_error = Some(format!(
                    "{}: drop a log (.mcap), an image (.png, .jpg, .yuv) or a folder of images",
                    path.display()
                ));
            }
        }
    }

    /// One frame: the source's view drawn, then the operator's commands carried out.
    /// While the player replays, the live source still runs (and records),
    /// so going back to live needs no restart.
    pub fn frame(&mut self, ui: &mut egui::Ui, source: &mut dyn ViewSource) {
        if !std::mem::replace(&mut self.recent_files_shared, true) {
            RecentFiles::set(ui.ctx(), self.recent_files.clone());
        }
        let live = source.snapshot();
        // Live plots keep sampling while a log replays or the plot is hidden.
        let mut sampler = crate::station::numeric_fields::ViewSampler::new(&live);
        for plot in self.plots.values_mut() {
            plot.record_from(&mut sampler);
        }
        drop(sampler);
        let dropped = ui.input(|i| i.raw.dropped_files.clone());
        if !dropped.is_empty() {
            self.open_dropped(dropped, &live.league);
        }
        if self.player.take_last_hour_request() {
            match source.last_hour() {
                Ok(bytes) => self.player.open_bytes(bytes, "the last hour", live.league.clone()),
                Err(e) => self.player.message = Some(e),
            }
        }
        let wall_s = f64::from(ui.input(|i| i.stable_dt));
        let view = self.player.view(wall_s).unwrap_or(live);
        for plot in self.plots.values_mut() {
            let frame = self.player.replay_source().map(|(replay_id, origin, league, cursor_s)| {
                plot_panel::ReplayFrame { replay_id, origin, league, cursor_s }
            });
            plot.follow(frame);
        }
        self.show(ui, &view);
        self.last_view = Some(view);
        self.recent_files = RecentFiles::get(ui.ctx());
        let seek = self.plots.values_mut().filter_map(PlotPanel::take_seek).last();
        if let Some(t) = seek {
            self.player.seek_s(t);
        }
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
        for command in self.colour_calibration.take_commands() {
            self.colour_calibration.feed.robot.error = source.remote(command).err();
        }
        for command in self.robot_eye.take_commands() {
            self.robot_eye.feed.robot.error = source.remote(command).err();
        }
        if let Err(e) = source.log_images(self.robot_eye.image_log_request()) {
            self.robot_eye.feed.robot.error = Some(e);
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

    /// What the window remembers of this basestation.
    pub fn settings(&self) -> settings::GuiSettings {
        settings::GuiSettings {
            layers: self.field().layers,
            theme: self.theme,
            fields: (self.fields.iter())
                .filter(|(n, _)| **n != 0)
                .map(|(n, f)| settings::FieldSettings { id: *n, layers: f.layers })
                .collect(),
            plots: (self.plots.iter()).map(|(n, p)| settings::PlotEntry { id: *n, plot: p.settings() }).collect(),
            workspace: Some(self.workspace.clone()),
            my_layout: self.my_layout.clone(),
            recent_files: self.recent_files.clone(),
        }
    }

    /// A basestation as `saved` left it.
    pub fn from_settings(saved: &settings::GuiSettings) -> Self {
        let mut station = Basestation::default();
        station.field_mut().layers = saved.layers;
        for f in &saved.fields {
            station.fields.insert(f.id, FieldPanel::with_layers(f.layers));
        }
        for p in &saved.plots {
            station.plots.insert(p.id, PlotPanel::from_settings(&p.plot));
        }
        // A damaged layout is left out, not drawn (the dock would panic on it).
        let sound = |w: &&Workspace, what: &str| {
            let ok = w.is_sound();
            if !ok {
                eprintln!("GUI settings: the saved {what} is damaged; left out");
            }
            ok
        };
        if let Some(w) = saved.workspace.as_ref().filter(|w| sound(w, "layout")) {
            station.workspace = w.clone();
        }
        station.my_layout = saved.my_layout.as_ref().filter(|w| sound(w, "own layout")).cloned();
        station.theme = saved.theme;
        station.recent_files = saved.recent_files.clone();
        station
    }
}

/// The basestation window: asks its source for a view every frame.
pub struct BasestationApp {
    source: Box<dyn ViewSource>,
    station: Basestation,
    settings_path: Option<std::path::PathBuf>,
    saved: settings::GuiSettings,
    /// `--screenshot`: takes the picture and closes the window.
    photographer: Option<screenshot::Photographer>,
    /// Whether the first frame has been drawn (its time is reported once).
    first_frame: bool,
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
        let mut station = Basestation::from_settings(&saved);
        // The real window reads the gamepads; the offscreen harnesses do not.
        let pad = cursor_panel::start_gamepad();
        station.cursor.attach_gamepad(pad.clone());
        station.spl_cursor.attach_gamepad(pad);
        Self { source, station, settings_path, saved, photographer: None, first_frame: false }
    }

    /// Saves the settings when the operator changed them (a dock being
    /// dragged is saved once let go).
    fn remember(&mut self, ctx: &egui::Context) {
        let now = self.station.settings();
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
        if !std::mem::replace(&mut self.first_frame, true) && std::env::var_os(FIRST_FRAME_ENV).is_some() {
            eprintln!("first frame drawn {:.3} s after start", crate::started().elapsed().as_secs_f64());
        }
        self.remember(ui.ctx());
        if let Some(p) = &mut self.photographer {
            p.frame(ui.ctx());
        }
        // A live view: the data changes whether or not the user does anything.
        ui.ctx().request_repaint();
    }
}

/// How the window starts: its layout, a log to replay at once, and whether
/// it photographs itself and closes.
#[derive(Debug, Default)]
pub struct WindowRequest {
    pub shot: Option<ScreenshotRequest>,
    /// Start laid out as this preset instead of as last left.
    pub layout: Option<Preset>,
    /// A log to replay from the start.
    pub open: Option<std::path::PathBuf>,
}

/// Opens the basestation window (wgpu renderer) and runs until it is closed.
pub fn run_gui(source: Box<dyn ViewSource>, request: WindowRequest) -> anyhow::Result<()> {
    let mut app = BasestationApp::new(source);
    if let Some(preset) = request.layout {
        app.station.apply_preset(preset);
    }
    if let Some(path) = request.open {
        let league = app.source.snapshot().league;
        app.station.player.open_file(path, league);
    }
    match request.shot {
        None => run_window(app),
        Some(shot) => run_gui_with_screenshot(app, shot).map_err(anyhow::Error::from),
    }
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
