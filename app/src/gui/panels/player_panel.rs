//! The log player (thesis §6.1.1): open a file or the station's last hour,
//! play, pause, step and scrub, jump to markers, and cut a clip. While it
//! plays, every panel draws the replayed view exactly as it draws a live one;
//! the live source keeps running, so going back to live needs no restart.

use crate::log::player::{PlayClock, Step, clock_text};
use crate::log::replay::{LogOrigin, LogReplay, Marker, MarkerKind, PlayerParams};
use crate::station::view::StationView;
use egui::containers::menu::{MenuButton, MenuConfig};
use egui::{Color32, Key, PopupCloseBehavior, Sense, Stroke};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};
use touchline_agent::league::LeagueProfile;
use touchline_net::log::clip::export_clip;
use touchline_net::log::reader::LogReader;
use touchline_widgets::file_dialog::{FileDialog, FileFilter, PathField, show_dialog};

/// The file dialog, its labels and the recent files, for the window and its tests.
pub use touchline_widgets::file_dialog::{self, RecentFiles};

const TIMELINE_HEIGHT: f32 = 28.0;
/// How near the pointer must be to a marker to pick it, points.
const MARKER_PICK: f32 = 5.0;
const NS_PER_S: f64 = 1e9;
/// The recent-files lists of the logs opened and the clips exported.
pub const RECENT_LOGS: &str = "logs";
pub const RECENT_CLIPS: &str = "clips";
/// The dialogs' titles, which tests find them by.
pub const OPEN_LOG_TITLE: &str = "Open a log";
pub const EXPORT_CLIP_TITLE: &str = "Export the clip";
/// The "Log" menu's submenu of the recent logs.
pub const RECENT_LOGS_LABEL: &str = "Recent logs";
const LOG_FIELD_WIDTH: f32 = 260.0;
const CLIP_FIELD_WIDTH: f32 = 220.0;

/// The label of the time shown, which tests find it by: "0:01.5 / 0:03.0".
pub fn time_label(clock: &PlayClock) -> String {
    format!("{} / {}", clock_text(clock.elapsed_s()), clock_text(clock.duration_s()))
}

struct Replaying {
    replay: LogReplay,
    clock: PlayClock,
    markers: Vec<Marker>,
    /// The markers, while a thread still reads the whole log for them.
    pending_markers: Option<Receiver<Result<Vec<Marker>, String>>>,
    /// The view at the cursor it was built for.
    view: Option<(u64, StationView)>,
    /// Where the log came from and its league, for readers of their own (the plots).
    origin: LogOrigin,
    league: Arc<LeagueProfile>,
    /// Different for each log opened.
    id: u64,
}

pub struct PlayerPanel {
    params: PlayerParams,
    replaying: Option<Replaying>,
    /// The log file to open, as typed.
    pub path: String,
    /// Where a clip is exported, as typed.
    pub clip_path: String,
    /// What the last open or export did, or why it failed.
    pub message: Option<String>,
    wants_last_hour: bool,
    /// Logs opened so far, to number them.
    opened: u64,
    /// The dialog opening a log, and the one exporting a clip.
    log_dialog: Option<FileDialog>,
    clip_dialog: Option<FileDialog>,
    /// A log opened since the last frame, for the recent logs (dropped ones too).
    to_remember: Option<PathBuf>,
}

impl Default for PlayerPanel {
    fn default() -> Self {
        PlayerPanel {
            params: PlayerParams::builtin(),
            replaying: None,
            path: String::new(),
            clip_path: "clip.mcap".into(),
            message: None,
            wants_last_hour: false,
            opened: 0,
            log_dialog: None,
            clip_dialog: None,
            to_remember: None,
        }
    }
}

impl PlayerPanel {
    pub fn is_replaying(&self) -> bool {
        self.replaying.is_some()
    }

    pub fn clock(&self) -> Option<&PlayClock> {
        self.replaying.as_ref().map(|r| &r.clock)
    }

    pub fn markers(&self) -> &[Marker] {
        self.replaying.as_ref().map_or(&[], |r| &r.markers)
    }

    /// Whether the operator asked for the last hour since the last call.
    pub fn take_last_hour_request(&mut self) -> bool {
        std::mem::take(&mut self.wants_last_hour)
    }

    /// Opens a log file for replay; the markers follow from a thread.
    pub fn open_file(&mut self, path: PathBuf, league: Arc<LeagueProfile>) {
        match LogReplay::open(&path, league.clone()) {
            Ok(replay) => {
                let params = self.params.clone();
                let origin = LogOrigin::File(path.clone());
                self.to_remember = Some(path.clone());
                let markers = spawn_markers(move || LogReader::open(&path).map_err(|e| e.to_string()), params);
                self.start(replay, markers, origin, league);
            }
            Err(e) => self.message = Some(format!("cannot open {}: {e}", path.display())),
        }
    }

    /// Opens an MCAP held in memory, such as the station's last hour.
    pub fn open_bytes(&mut self, bytes: Vec<u8>, name: &str, league: Arc<LeagueProfile>) {
        let copy = bytes.clone();
        let origin = LogOrigin::Memory { bytes: Arc::new(bytes.clone()), name: name.to_string() };
        match LogReplay::from_bytes(bytes, name, league.clone()) {
            Ok(replay) => {
                let params = self.params.clone();
                let markers = spawn_markers(move || LogReader::from_bytes(copy).map_err(|e| e.to_string()), params);
                self.start(replay, markers, origin, league);
            }
            Err(e) => self.message = Some(format!("cannot replay {name}: {e}")),
        }
    }

    fn start(
        &mut self,
        replay: LogReplay,
        markers: Receiver<Result<Vec<Marker>, String>>,
        origin: LogOrigin,
        league: Arc<LeagueProfile>,
    ) {
        let clock = PlayClock::new(self.params.clone(), replay.start_ns(), replay.end_ns());
        self.message = Some(format!("replaying {} ({})", replay.name(), clock_text(clock.duration_s())));
        self.opened += 1;
        let id = self.opened;
        self.replaying = Some(Replaying {
            replay,
            clock,
            markers: Vec::new(),
            pending_markers: Some(markers),
            view: None,
            origin,
            league,
            id,
        });
    }

    /// The log replaying, for a reader of its own: a number that changes
    /// with each log opened, where it came from, its league, and the cursor
    /// in seconds from its start.
    pub fn replay_source(&self) -> Option<(u64, &LogOrigin, &Arc<LeagueProfile>, f64)> {
        self.replaying.as_ref().map(|r| (r.id, &r.origin, &r.league, r.clock.elapsed_s()))
    }

    /// Moves the cursor to `seconds` from the log's start (a plot clicked).
    pub fn seek_s(&mut self, seconds: f64) {
        if let Some(r) = &mut self.replaying {
            let t = r.clock.start_ns() as f64 + seconds.max(0.0) * NS_PER_S;
            r.clock.seek(t as u64);
        }
    }

    /// Back to the live source.
    pub fn close(&mut self) {
        self.replaying = None;
        self.message = None;
    }

    /// The replayed view after `wall_s` seconds of the operator's time;
    /// `None` when live.
    pub fn view(&mut self, wall_s: f64) -> Option<StationView> {
        let r = self.replaying.as_mut()?;
        if let Some(rx) = &r.pending_markers
            && let Ok(found) = rx.try_recv()
        {
            match found {
                Ok(m) => r.markers = m,
                Err(e) => self.message = Some(format!("no markers: {e}")),
            }
            r.pending_markers = None;
        }
        r.clock.advance(wall_s);
        let at = r.clock.cursor_ns();
        if r.view.as_ref().is_none_or(|(t, _)| *t != at) {
            match r.replay.view_at(at) {
                Ok(view) => r.view = Some((at, view)),
                Err(e) => {
                    self.message = Some(format!("replay stopped: {e}"));
                    r.clock.playing = false;
                }
            }
        }
        r.view.as_ref().map(|(_, v)| v.clone())
    }

    /// The top bar's "Log" menu: open a file or the last hour, or go back to live.
    pub fn menu_ui(&mut self, ui: &mut egui::Ui, league: &Arc<LeagueProfile>) {
        // Typing a path must not close the menu, so only a click outside does.
        let config = MenuConfig::new().close_behavior(PopupCloseBehavior::CloseOnClickOutside);
        MenuButton::new("Log").config(config).ui(ui, |ui| {
            ui.horizontal(|ui| {
                // The menu closes under the dialog, so the dialog is shown below, outside it.
                let field = PathField::new("Log file", &mut self.path)
                    .hint("match.mcap")
                    .width(LOG_FIELD_WIDTH)
                    .show_without_dialog(ui, &mut self.log_dialog, open_log_dialog);
                if field.browse.clicked() {
                    ui.close();
                }
                if (ui.button("Open").clicked() || field.submitted) && !self.path.trim().is_empty() {
                    self.open_file(PathBuf::from(self.path.trim()), league.clone());
                    ui.close();
                }
            });
            self.recent_menu(ui, league);
            if ui.button("The last hour").on_hover_text("Replay what this station recorded in the last hour").clicked()
            {
                self.wants_last_hour = true;
                ui.close();
            }
            if ui.add_enabled(self.is_replaying(), egui::Button::new("Back to live")).clicked() {
                self.close();
                ui.close();
            }
        });
        if let Some(path) = show_dialog(ui.ctx(), &mut self.log_dialog) {
            self.path = path.display().to_string();
            self.open_file(path, league.clone());
        }
        if let Some(path) = self.to_remember.take() {
            RecentFiles::remember(ui.ctx(), RECENT_LOGS, &path);
        }
    }

    /// The log player's tab while nothing replays: how to start, in place.
    pub fn idle_ui(&mut self, ui: &mut egui::Ui) {
        ui.weak("No log is replaying. Open one from the Log menu or drop an .mcap file onto the window, or:");
        ui.horizontal(|ui| {
            if ui.button("Open a log…").clicked() {
                self.log_dialog = Some(open_log_dialog());
            }
            if ui.button("Replay the last hour").on_hover_text("What this station recorded in the last hour").clicked()
            {
                self.wants_last_hour = true;
            }
        });
    }

    /// The recent logs, the latest first; a missing one greyed out.
    fn recent_menu(&mut self, ui: &mut egui::Ui, league: &Arc<LeagueProfile>) {
        let recent = RecentFiles::get(ui.ctx());
        let logs = recent.paths(RECENT_LOGS);
        ui.add_enabled_ui(!logs.is_empty(), |ui| {
            ui.menu_button(RECENT_LOGS_LABEL, |ui| {
                for path in logs {
                    let name =
                        path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into());
                    let exists = path.is_file();
                    let button = ui.add_enabled(exists, egui::Button::new(name));
                    let button = if exists {
                        button.on_hover_text(path.display().to_string())
                    } else {
                        button.on_disabled_hover_text(format!("{} is missing", path.display()))
                    };
                    if button.clicked() {
                        self.path = path.display().to_string();
                        self.open_file(path.clone(), league.clone());
                        ui.close();
                    }
                }
                ui.separator();
                if ui.button("Forget them").clicked() {
                    let mut recent = recent.clone();
                    recent.clear(RECENT_LOGS);
                    RecentFiles::set(ui.ctx(), recent);
                    ui.close();
                }
            });
        });
    }

    /// The transport bar and timeline, and the keyboard shortcuts.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        // A file dialog over the player takes the keys.
        let typing = ui.ctx().egui_wants_keyboard_input() || FileDialog::any_open(ui.ctx());
        let Some(r) = self.replaying.as_mut() else { return };
        if !typing {
            shortcuts(ui, &mut r.clock, &r.markers);
        }
        let clock = &mut r.clock;
        ui.horizontal(|ui| {
            ui.strong("Replay");
            for (label, step, forward, keys) in [
                ("−10 s", Step::Long, false, "Ctrl+←"),
                ("−1 s", Step::Short, false, "Shift+←"),
                ("−100 ms", Step::Frame, false, "←"),
            ] {
                if ui.button(label).on_hover_text(keys).clicked() {
                    clock.step(step, forward);
                }
            }
            let play = if clock.playing { "Pause" } else { "Play" };
            if ui.button(play).on_hover_text("Space").clicked() {
                clock.toggle_play();
            }
            for (label, step, forward, keys) in [
                ("+100 ms", Step::Frame, true, "→"),
                ("+1 s", Step::Short, true, "Shift+→"),
                ("+10 s", Step::Long, true, "Ctrl+→"),
            ] {
                if ui.button(label).on_hover_text(keys).clicked() {
                    clock.step(step, forward);
                }
            }
            ui.separator();
            let mut speed = clock.speed_index();
            egui::ComboBox::from_label("speed (− +)").selected_text(speed_text(clock.speed())).show_ui(ui, |ui| {
                for (i, s) in clock.speeds().iter().enumerate() {
                    ui.selectable_value(&mut speed, i, speed_text(*s));
                }
            });
            clock.set_speed_index(speed);
            ui.separator();
            ui.monospace(time_label(clock));
            ui.separator();
            marker_menu(ui, clock, &r.markers, r.pending_markers.is_some());
        });
        timeline(ui, clock, &r.markers);
        ui.horizontal(|ui| {
            ui.strong("Clip");
            if ui.button("In").on_hover_text("Mark the clip's start here (I)").clicked() {
                clock.mark_in();
            }
            if ui.button("Out").on_hover_text("Mark the clip's end here (O)").clicked() {
                clock.mark_out();
            }
            let mark = |t: Option<u64>| t.map_or("–".to_string(), |t| clock_text(since(clock.start_ns(), t)));
            ui.monospace(format!("{} → {}", mark(clock.in_ns()), mark(clock.out_ns())));
            let clip = clock.clip();
            if ui
                .add_enabled(clip.is_some(), egui::Button::new("Preview"))
                .on_hover_text("Play the clip in a loop (P)")
                .clicked()
            {
                clock.start_preview();
            }
            if ui.add_enabled(clock.in_ns().is_some() || clock.out_ns().is_some(), egui::Button::new("Clear")).clicked()
            {
                clock.clear_marks();
            }
            ui.separator();
            let field = PathField::new("Clip file", &mut self.clip_path).width(CLIP_FIELD_WIDTH).show(
                ui,
                &mut self.clip_dialog,
                || FileDialog::save_file(RECENT_CLIPS, EXPORT_CLIP_TITLE, vec![FileFilter::mcap_logs()], "clip.mcap"),
            );
            let can_export = clip.is_some() && !self.clip_path.trim().is_empty();
            let export = ui.add_enabled(can_export, egui::Button::new("Export clip")).clicked();
            // A file picked to save to is saved to at once: the dialog asked before replacing it.
            if (export || field.picked.is_some())
                && let Some((from, to)) = clip
            {
                let out = PathBuf::from(self.clip_path.trim());
                self.message = Some(match export_clip(r.replay.reader_mut(), from, to, &out) {
                    Ok(report) => format!(
                        "clip written: {} ({} messages, {:.1} s)",
                        report.output, report.messages, report.duration_s
                    ),
                    Err(e) => format!("clip not written: {e}"),
                });
            }
        });
    }
}

fn open_log_dialog() -> FileDialog {
    FileDialog::open_file(RECENT_LOGS, OPEN_LOG_TITLE, vec![FileFilter::mcap_logs(), FileFilter::all()])
}

fn since(start_ns: u64, t: u64) -> f64 {
    t.saturating_sub(start_ns) as f64 / NS_PER_S
}

fn speed_text(speed: f64) -> String {
    format!("×{speed}")
}

fn spawn_markers(
    open: impl FnOnce() -> Result<LogReader, String> + Send + 'static,
    params: PlayerParams,
) -> Receiver<Result<Vec<Marker>, String>> {
    let (tx, rx) = channel();
    let work = move || {
        let found = open().and_then(|mut reader| LogReplay::markers(&mut reader, &params).map_err(|e| e.to_string()));
        // The player may have been closed meanwhile; nobody is left to tell.
        let _ = tx.send(found);
    };
    if let Err(e) = std::thread::Builder::new().name("log-markers".into()).spawn(work) {
        let (tx, rx) = channel();
        let _ = tx.send(Err(format!("cannot start the marker scan: {e}")));
        return rx;
    }
    rx
}

fn marker_colour(kind: MarkerKind, ui: &egui::Ui) -> Color32 {
    match kind {
        MarkerKind::Goal => Color32::GOLD,
        MarkerKind::Referee => ui.visuals().hyperlink_color,
        MarkerKind::Anomaly => ui.visuals().warn_fg_color,
    }
}

/// The markers as a menu: each one a button that jumps to it.
fn marker_menu(ui: &mut egui::Ui, clock: &mut PlayClock, markers: &[Marker], scanning: bool) {
    let title = if scanning { "Markers (reading…)".to_string() } else { format!("Markers ({})", markers.len()) };
    ui.menu_button(title, |ui| {
        egui::ScrollArea::vertical().max_height(320.0).show(ui, |ui| {
            for m in markers {
                let text = format!("{}  {}", clock_text(since(clock.start_ns(), m.time_ns)), m.text);
                let colour = marker_colour(m.kind, ui);
                if ui.button(egui::RichText::new(text).color(colour)).clicked() {
                    clock.playing = false;
                    clock.seek(m.time_ns);
                    ui.close();
                }
            }
        });
    });
}

/// The timeline: the log from start to end, the clip, the markers and the
/// cursor. Click or drag to scrub; click a marker to jump to it.
fn timeline(ui: &mut egui::Ui, clock: &mut PlayClock, markers: &[Marker]) {
    let size = egui::vec2(ui.available_width(), TIMELINE_HEIGHT);
    let (rect, response) = ui.allocate_exact_size(size, Sense::click_and_drag());
    let start = clock.start_ns();
    let span = (clock.end_ns() - start).max(1) as f64;
    let x_of = |t: u64| rect.left() + (t.saturating_sub(start) as f64 / span) as f32 * rect.width();
    let t_of = |x: f32| start + (((x - rect.left()) / rect.width()).clamp(0.0, 1.0) as f64 * span) as u64;
    let near = |x: f32| {
        markers
            .iter()
            .map(|m| (m, (x_of(m.time_ns) - x).abs()))
            .filter(|(_, d)| *d <= MARKER_PICK)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(m, _)| m)
    };
    let hovered = response.hover_pos().and_then(|p| near(p.x));
    if let Some(pos) = response.interact_pointer_pos() {
        let picked = if response.clicked() { near(pos.x).map(|m| m.time_ns) } else { None };
        clock.seek(picked.unwrap_or_else(|| t_of(pos.x)));
    }
    let visuals = ui.visuals();
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 3.0, visuals.extreme_bg_color);
    if let Some((from, until)) = clock.clip() {
        let clip = egui::Rect::from_x_y_ranges(x_of(from)..=x_of(until), rect.y_range());
        painter.rect_filled(clip, 0.0, visuals.selection.bg_fill.gamma_multiply(0.5));
    }
    for m in markers {
        let x = x_of(m.time_ns);
        let colour = marker_colour(m.kind, ui);
        painter.line_segment(
            [egui::pos2(x, rect.top() + 2.0), egui::pos2(x, rect.bottom() - 2.0)],
            Stroke::new(2.0, colour),
        );
    }
    let x = x_of(clock.cursor_ns());
    painter.line_segment(
        [egui::pos2(x, rect.top()), egui::pos2(x, rect.bottom())],
        Stroke::new(2.5, visuals.strong_text_color()),
    );
    let response = match hovered {
        Some(m) => response.on_hover_text_at_pointer(format!("{}: {}", clock_text(since(start, m.time_ns)), m.text)),
        None => response.on_hover_text_at_pointer("Click or drag to scrub; click a marker to jump to it"),
    };
    let value = clock.elapsed_s();
    response.widget_info(|| egui::WidgetInfo::slider(true, value, "Timeline"));
}

/// Space play/pause; ← → a frame, with Shift a second, with Ctrl ten;
/// Home and End; − and + the speed; I, O and P the clip; [ and ] the markers.
fn shortcuts(ui: &egui::Ui, clock: &mut PlayClock, markers: &[Marker]) {
    let keys: Vec<(Key, egui::Modifiers)> = ui.input(|i| {
        i.events
            .iter()
            .filter_map(|e| match e {
                egui::Event::Key { key, pressed: true, modifiers, .. } => Some((*key, *modifiers)),
                _ => None,
            })
            .collect()
    });
    for (key, m) in keys {
        let step = if m.command || m.ctrl {
            Step::Long
        } else if m.shift {
            Step::Short
        } else {
            Step::Frame
        };
        match key {
            Key::Space => clock.toggle_play(),
            Key::ArrowRight => clock.step(step, true),
            Key::ArrowLeft => clock.step(step, false),
            Key::Home => clock.seek(clock.start_ns()),
            Key::End => clock.seek(clock.end_ns()),
            Key::Minus => clock.slower(),
            Key::Plus | Key::Equals => clock.faster(),
            Key::I => clock.mark_in(),
            Key::O => clock.mark_out(),
            Key::P => clock.start_preview(),
            Key::OpenBracket => {
                if let Some(m) = markers.iter().rev().find(|m| m.time_ns < clock.cursor_ns()) {
                    clock.seek(m.time_ns);
                }
            }
            Key::CloseBracket => {
                if let Some(m) = markers.iter().find(|m| m.time_ns > clock.cursor_ns()) {
                    clock.seek(m.time_ns);
                }
            }
            _ => {}
        }
    }
}
