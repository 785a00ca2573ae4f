//! An in-app file dialog drawn with egui alone (no native dialogs, which
//! need GTK or a portal the robots' laptops may lack): open a file, open a
//! folder, or save a file, with a typed location bar, extension filters,
//! hidden files on request and each purpose's recent files at the side.
//!
//! The dialog is a window over a dimmed backdrop that takes the input from
//! everything under it. Its buttons carry the fixed labels below, which
//! tests find them by. [`PathField`] puts a "…" browse button after a text
//! field, so a panel that takes a path gets a picker in two lines.

mod listing;
mod path_field;
mod recent;
mod rows;
#[cfg(test)]
mod tests;

pub use listing::{Entry, FileFilter, expand_home, folder_error, format_size, format_time, home_dir, read_folder};
pub use path_field::{PathField, PathFieldResponse, path_field, show_dialog};
pub use recent::{RECENT_CAP, RecentFiles};

use egui::{Align, Align2, Color32, Frame, Id, Key, Layout, Order, RichText, Ui, Vec2};
use std::path::{Path, PathBuf};

pub const OPEN_LABEL: &str = "Open";
pub const SAVE_LABEL: &str = "Save";
pub const CHOOSE_FOLDER_LABEL: &str = "Choose folder";
pub const CANCEL_LABEL: &str = "Cancel";
pub const UP_LABEL: &str = "Up";
pub const HOME_LABEL: &str = "Home";
pub const WORKING_FOLDER_LABEL: &str = "Working folder";
pub const REFRESH_LABEL: &str = "Refresh";
pub const LOCATION_LABEL: &str = "Location";
pub const NAME_LABEL: &str = "File name";
pub const FILTER_LABEL: &str = "File type";
pub const HIDDEN_LABEL: &str = "Show hidden";
pub const REPLACE_LABEL: &str = "Replace";
pub const KEEP_LABEL: &str = "Keep it";
pub const RECENT_HEADING: &str = "Recent";
/// The browse button's text; its label for tests is [`browse_label`].
pub const BROWSE_TEXT: &str = "…";

const DEFAULT_SIZE: Vec2 = Vec2::new(800.0, 480.0);
const MIN_SIZE: Vec2 = Vec2::new(560.0, 320.0);
/// Width of the recent files column, points.
const SIDE_WIDTH: f32 = 200.0;
/// How dark the backdrop dims what is under the dialog.
const BACKDROP_ALPHA: u8 = 120;
/// Space around the dialog's sections, points.
const SECTION_GAP: f32 = 6.0;
/// Where the frame number of the last shown dialog is kept, for [`FileDialog::any_open`].
const OPEN_STAMP_ID: &str = "touchline_file_dialog_shown";

/// What the dialog is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DialogMode {
    OpenFile,
    OpenFolder,
    /// With a name field, and a question before an existing file is replaced.
    SaveFile,
}

/// What one frame of the dialog ended in.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum DialogResult {
    Pending,
    Picked(PathBuf),
    Cancelled,
}

impl DialogResult {
    /// `self` unless it is pending, then `other`: the first answer of a frame wins.
    fn or(self, other: DialogResult) -> DialogResult {
        if self == DialogResult::Pending { other } else { self }
    }
}

/// The accessible label of a path field's browse button: "Browse for Log file".
pub fn browse_label(field_label: &str) -> String {
    format!("Browse for {field_label}")
}

/// One open dialog; keep it while [`FileDialog::show`] says `Pending`.
pub struct FileDialog {
    id: Id,
    mode: DialogMode,
    kind: String,
    title: String,
    filters: Vec<FileFilter>,
    filter: usize,
    /// Where to start, as asked; taken on the first frame.
    start: Option<PathBuf>,
    /// The folder shown; `None` before the first frame.
    dir: Option<PathBuf>,
    /// The location bar's text.
    location: String,
    /// The save mode's file name.
    name: String,
    entries: Result<Vec<Entry>, String>,
    selected: Option<PathBuf>,
    show_hidden: bool,
    /// Why a typed location or name led nowhere.
    error: Option<String>,
    /// The existing file a save waits to replace.
    replace: Option<PathBuf>,
    focus_name: bool,
    list: rows::ListScroll,
}

impl FileDialog {
    fn new(mode: DialogMode, kind: String, title: String, filters: Vec<FileFilter>) -> Self {
        let filters = if filters.is_empty() { vec![FileFilter::all()] } else { filters };
        Self {
            id: Id::unique(("file_dialog", &kind, &title)),
            mode,
            kind,
            title,
            filters,
            filter: 0,
            start: None,
            dir: None,
            location: String::new(),
            name: String::new(),
            entries: Ok(Vec::new()),
            selected: None,
            show_hidden: false,
            error: None,
            replace: None,
            focus_name: mode == DialogMode::SaveFile,
            list: rows::ListScroll::default(),
        }
    }

    /// Picks an existing file passing one of `filters` (the first is the
    /// default; none means every file). `kind` names the recent list.
    pub fn open_file(kind: impl Into<String>, title: impl Into<String>, filters: Vec<FileFilter>) -> Self {
        Self::new(DialogMode::OpenFile, kind.into(), title.into(), filters)
    }

    /// Picks a folder: the selected one, or the one shown.
    pub fn open_folder(kind: impl Into<String>, title: impl Into<String>) -> Self {
        Self::new(DialogMode::OpenFolder, kind.into(), title.into(), Vec::new())
    }

    /// Picks where to save, named `default_name` unless changed; a name
    /// without an extension gets the filter's first.
    pub fn save_file(
        kind: impl Into<String>,
        title: impl Into<String>,
        filters: Vec<FileFilter>,
        default_name: impl Into<String>,
    ) -> Self {
        let mut dialog = Self::new(DialogMode::SaveFile, kind.into(), title.into(), filters);
        dialog.name = default_name.into();
        dialog
    }

    /// Starts in `path` if it is a folder, else in its folder with the file
    /// selected (open) or named (save). Without it, or when it leads
    /// nowhere, the dialog starts where this kind's last file was, else in
    /// the working folder.
    pub fn start_in(mut self, path: impl AsRef<Path>) -> Self {
        let path = path.as_ref();
        if !path.as_os_str().is_empty() {
            self.start = Some(path.to_path_buf());
        }
        self
    }

    /// Starts with hidden files shown or not.
    pub fn show_hidden(mut self, show: bool) -> Self {
        self.show_hidden = show;
        self
    }

    pub fn mode(&self) -> DialogMode {
        self.mode
    }

    pub fn kind(&self) -> &str {
        &self.kind
    }

    /// The folder shown, once the dialog was shown.
    pub fn current_dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    /// Why the folder cannot be listed, or a typed location led nowhere.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref().or(self.entries.as_ref().err().map(String::as_str))
    }

    /// The save mode's file name.
    pub fn file_name(&self) -> &str {
        &self.name
    }

    /// Whether a dialog was shown this frame or the last: panels with
    /// keyboard shortcuts leave the keys to it.
    pub fn any_open(ctx: &egui::Context) -> bool {
        let now = ctx.cumulative_frame_nr();
        ctx.data(|d| d.get_temp::<u64>(Id::unique(OPEN_STAMP_ID))).is_some_and(|shown| shown + 1 >= now)
    }

    /// Shows the dialog for one frame. On `Picked` the path goes first in
    /// its kind's [`RecentFiles`]; on `Picked` and `Cancelled` drop the dialog.
    pub fn show(&mut self, ctx: &egui::Context) -> DialogResult {
        if self.dir.is_none() {
            self.begin(ctx);
        }
        let frame_nr = ctx.cumulative_frame_nr();
        ctx.data_mut(|d| d.insert_temp(Id::unique(OPEN_STAMP_ID), frame_nr));
        // Modal: the layers under the window take no input, and are dimmed
        // by a backdrop painted first in the window's own layer, so nothing
        // (a dock's floating areas included) comes between the two.
        let layer = egui::LayerId::new(Order::Foreground, self.id);
        ctx.memory_mut(|m| m.set_modal_layer(layer));
        let screen = ctx.content_rect();
        ctx.layer_painter(layer).rect_filled(screen, 0.0, Color32::from_black_alpha(BACKDROP_ALPHA));
        let mut open = true;
        let mut result = DialogResult::Pending;
        egui::Window::new(self.title.clone())
            .id(self.id)
            .order(Order::Foreground)
            .open(&mut open)
            .collapsible(false)
            .resizable(true)
            .default_size(DEFAULT_SIZE)
            .min_size(MIN_SIZE)
            .pivot(Align2::CENTER_CENTER)
            .default_pos(screen.center())
            .vscroll(false)
            .show(ctx, |ui| result = self.contents(ui));
        if !open {
            result = DialogResult::Cancelled;
        }
        if let DialogResult::Picked(path) = &result {
            RecentFiles::remember(ctx, &self.kind, path);
        }
        result
    }

    /// The first frame: the start folder from `start_in`, recent files or the working folder.
    fn begin(&mut self, ctx: &egui::Context) {
        let wanted = self.start.take().map(|p| absolute(&expand_home(&p.to_string_lossy())));
        if let Some(path) = wanted {
            if path.is_dir() {
                return self.go_to(path);
            }
            if let Some(parent) = path.parent().filter(|p| p.is_dir()) {
                match self.mode {
                    DialogMode::OpenFile if path.is_file() => self.reveal(&path),
                    _ => self.go_to(parent.to_path_buf()),
                }
                if self.mode == DialogMode::SaveFile {
                    self.take_name(&path);
                }
                return;
            }
            if self.mode == DialogMode::SaveFile {
                self.take_name(&path);
            }
        }
        let recent = RecentFiles::get(ctx);
        let last = recent.paths(&self.kind).iter().find_map(|p| {
            let folder = if self.mode == DialogMode::OpenFolder { Some(p.as_path()) } else { p.parent() };
            folder.filter(|f| f.is_dir()).map(Path::to_path_buf)
        });
        let fallback = std::env::current_dir().ok().or_else(home_dir).unwrap_or_else(|| PathBuf::from("/"));
        self.go_to(last.unwrap_or(fallback));
    }

    fn take_name(&mut self, path: &Path) {
        if let Some(name) = path.file_name() {
            self.name = name.to_string_lossy().into_owned();
        }
    }

    /// Shows `dir`, read afresh; a folder that cannot be read shows why.
    fn go_to(&mut self, dir: PathBuf) {
        let dir = absolute(&dir);
        self.entries = read_folder(&dir);
        self.location = dir.display().to_string();
        self.dir = Some(dir);
        self.selected = None;
        self.error = None;
        self.replace = None;
        self.list.scroll_to_top();
    }

    fn refresh(&mut self) {
        let selected = self.selected.take();
        if let Some(dir) = self.dir.clone() {
            self.go_to(dir);
        }
        self.selected = selected;
    }

    fn filter(&self) -> &FileFilter {
        &self.filters[self.filter.min(self.filters.len() - 1)]
    }

    /// The entries the list shows, in order.
    fn visible(&self) -> Vec<&Entry> {
        let Ok(entries) = &self.entries else { return Vec::new() };
        let filter = self.filter();
        entries
            .iter()
            .filter(|e| self.show_hidden || !e.hidden())
            .filter(|e| e.is_dir || self.mode == DialogMode::OpenFolder || filter.matches(&e.name))
            .collect()
    }

    /// Files are shown but not picked when a folder is wanted.
    fn selectable(&self, entry: &Entry) -> bool {
        entry.is_dir || self.mode != DialogMode::OpenFolder
    }

    /// A click: the entry becomes the selection (and the save name).
    fn select(&mut self, path: PathBuf, is_dir: bool) {
        if self.mode == DialogMode::SaveFile && !is_dir {
            self.take_name(&path);
        }
        self.selected = Some(path);
        self.replace = None;
    }

    /// A double click or Enter on an entry: into a folder, or pick a file.
    fn activate(&mut self, path: PathBuf, is_dir: bool) -> DialogResult {
        if is_dir {
            self.go_to(path);
            return DialogResult::Pending;
        }
        match self.mode {
            DialogMode::OpenFile => DialogResult::Picked(path),
            DialogMode::SaveFile => {
                self.take_name(&path);
                self.confirm_save()
            }
            DialogMode::OpenFolder => DialogResult::Pending,
        }
    }

    fn can_confirm(&self) -> bool {
        match self.mode {
            DialogMode::OpenFile => self.selected.is_some(),
            DialogMode::OpenFolder => self.dir.is_some() && self.entries.is_ok(),
            DialogMode::SaveFile => self.dir.is_some() && !self.name.trim().is_empty(),
        }
    }

    /// The confirm button: open the selection, choose the folder, or save.
    fn confirm(&mut self) -> DialogResult {
        match self.mode {
            DialogMode::OpenFile => match self.selected.clone() {
                Some(path) => {
                    let is_dir = path.is_dir();
                    self.activate(path, is_dir)
                }
                None => DialogResult::Pending,
            },
            DialogMode::OpenFolder => match self.selected.clone().filter(|p| p.is_dir()).or_else(|| self.dir.clone()) {
                Some(dir) => DialogResult::Picked(dir),
                None => DialogResult::Pending,
            },
            DialogMode::SaveFile => self.confirm_save(),
        }
    }

    /// The typed name in the folder shown: a folder opens, an existing file
    /// asks first, a missing folder says so.
    fn confirm_save(&mut self) -> DialogResult {
        let (Some(dir), name) = (self.dir.clone(), self.name.trim().to_string()) else {
            return DialogResult::Pending;
        };
        if name.is_empty() {
            return DialogResult::Pending;
        }
        let mut target = dir.join(expand_home(&name));
        if target.is_dir() {
            self.name.clear();
            self.go_to(target);
            return DialogResult::Pending;
        }
        if target.extension().is_none()
            && let Some(ext) = self.filter().default_extension()
        {
            target.set_extension(ext);
        }
        if target.exists() {
            self.replace = Some(target);
            return DialogResult::Pending;
        }
        match target.parent() {
            Some(parent) if !parent.is_dir() => {
                self.error = Some(format!("Cannot save there: {} is no folder", parent.display()));
                DialogResult::Pending
            }
            _ => DialogResult::Picked(target),
        }
    }

    /// Enter in the location bar: a folder opens, a file is picked (open)
    /// or named (save), anything else says why not.
    fn go_to_typed(&mut self) -> DialogResult {
        let typed = expand_home(self.location.trim());
        let path = match &self.dir {
            Some(dir) if typed.is_relative() => dir.join(typed),
            _ => typed,
        };
        if path.is_dir() {
            self.go_to(path);
            return DialogResult::Pending;
        }
        let parent = path.parent().filter(|p| p.is_dir()).map(Path::to_path_buf);
        match (self.mode, parent) {
            (DialogMode::OpenFile, Some(_)) if path.is_file() => DialogResult::Picked(absolute(&path)),
            (DialogMode::SaveFile, Some(parent)) => {
                self.go_to(parent);
                self.take_name(&path);
                self.confirm_save()
            }
            (DialogMode::OpenFolder, Some(parent)) if path.is_file() => {
                self.go_to(parent);
                DialogResult::Pending
            }
            _ => {
                self.error = Some(format!("No such file or folder: {}", path.display()));
                DialogResult::Pending
            }
        }
    }

    /// Arrows move the selection; Backspace goes up; Enter opens; Escape cancels.
    fn keys(&mut self, ui: &Ui) -> DialogResult {
        let (enter, escape, up, down, back) = ui.input(|i| {
            (
                i.key_pressed(Key::Enter),
                i.key_pressed(Key::Escape),
                i.key_pressed(Key::ArrowUp),
                i.key_pressed(Key::ArrowDown),
                i.key_pressed(Key::Backspace),
            )
        });
        if escape {
            return if self.replace.take().is_some() { DialogResult::Pending } else { DialogResult::Cancelled };
        }
        if ui.ctx().text_edit_focused() {
            return DialogResult::Pending;
        }
        if up || down {
            self.move_selection(if down { 1 } else { -1 });
        }
        if back && let Some(parent) = self.dir.as_ref().and_then(|d| d.parent()) {
            self.go_to(parent.to_path_buf());
        }
        if !enter {
            return DialogResult::Pending;
        }
        if let Some(path) = self.replace.take() {
            return DialogResult::Picked(path);
        }
        match self.selected.clone() {
            Some(path) if self.mode != DialogMode::OpenFolder || path.is_dir() => {
                let is_dir = path.is_dir();
                self.activate(path, is_dir)
            }
            _ => self.confirm(),
        }
    }

    fn move_selection(&mut self, step: isize) {
        let choices: Vec<(PathBuf, bool)> =
            self.visible().into_iter().filter(|e| self.selectable(e)).map(|e| (e.path.clone(), e.is_dir)).collect();
        if choices.is_empty() {
            return;
        }
        let at = self.selected.as_ref().and_then(|s| choices.iter().position(|(p, _)| p == s));
        let next = match at {
            None if step > 0 => 0,
            None => choices.len() - 1,
            Some(i) => i.saturating_add_signed(step).min(choices.len() - 1),
        };
        let (path, is_dir) = choices[next].clone();
        if let Some(row) = self.visible().iter().position(|e| e.path == path) {
            self.list.reveal(row);
        }
        self.select(path, is_dir);
    }

    /// The window's inside: tool bar, recent files, the list, and the name and buttons.
    fn contents(&mut self, ui: &mut Ui) -> DialogResult {
        let mut result = DialogResult::Pending;
        let panel_frame = Frame::NONE.inner_margin(egui::Margin::symmetric(0, SECTION_GAP as i8));
        egui::Panel::top(self.id.with("toolbar")).frame(panel_frame).show(ui, |ui| {
            result = result.clone().or(self.toolbar(ui));
        });
        egui::Panel::bottom(self.id.with("footer")).frame(panel_frame).show(ui, |ui| {
            result = result.clone().or(self.footer(ui));
        });
        egui::Panel::left(self.id.with("recent"))
            .frame(Frame::NONE.inner_margin(egui::Margin { right: SECTION_GAP as i8, ..Default::default() }))
            .resizable(false)
            .exact_size(SIDE_WIDTH)
            .show(ui, |ui| {
                result = result.clone().or(self.recent(ui));
            });
        egui::CentralPanel::no_frame().show(ui, |ui| {
            result = result.clone().or(self.entry_list(ui));
        });
        result.or(self.keys(ui))
    }

    fn toolbar(&mut self, ui: &mut Ui) -> DialogResult {
        let mut result = DialogResult::Pending;
        ui.horizontal(|ui| {
            let parent = self.dir.as_ref().and_then(|d| d.parent()).map(Path::to_path_buf);
            let up = ui.add_enabled(parent.is_some(), egui::Button::new(UP_LABEL));
            if up.on_hover_text("The folder above (Backspace)").clicked()
                && let Some(parent) = parent
            {
                self.go_to(parent);
            }
            if let Some(home) = home_dir()
                && ui.button(HOME_LABEL).on_hover_text(home.display().to_string()).clicked()
            {
                self.go_to(home);
            }
            if let Ok(cwd) = std::env::current_dir()
                && ui
                    .button(WORKING_FOLDER_LABEL)
                    .on_hover_text(format!("The folder Touchline was started in: {}", cwd.display()))
                    .clicked()
            {
                self.go_to(cwd);
            }
            if ui.button(REFRESH_LABEL).on_hover_text("Read the folder again").clicked() {
                self.refresh();
            }
            ui.separator();
            let label = ui.label(LOCATION_LABEL);
            let field = ui
                .add(egui::TextEdit::singleline(&mut self.location).desired_width(ui.available_width()))
                .labelled_by(label.id)
                .on_hover_text("Type a folder or a file and press Enter; ~ is your home folder");
            if field.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter)) {
                result = self.go_to_typed();
            }
        });
        if let Some(e) = &self.error {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
        result
    }

    fn footer(&mut self, ui: &mut Ui) -> DialogResult {
        let mut result = DialogResult::Pending;
        if self.mode == DialogMode::SaveFile {
            ui.horizontal(|ui| {
                let label = ui.label(NAME_LABEL);
                let field = ui
                    .add(egui::TextEdit::singleline(&mut self.name).desired_width(ui.available_width()))
                    .labelled_by(label.id);
                if std::mem::take(&mut self.focus_name) {
                    field.request_focus();
                }
                if field.changed() {
                    self.replace = None;
                    self.error = None;
                }
                if field.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter)) {
                    result = self.confirm_save();
                }
            });
        }
        ui.horizontal(|ui| {
            if let Some(path) = self.replace.clone() {
                let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into());
                ui.colored_label(ui.visuals().warn_fg_color, format!("{name} already exists. Replace it?"));
                ui.with_layout(Layout::right_to_left(Align::Center), |ui| {
                    if ui.button(REPLACE_LABEL).clicked() {
                        result = DialogResult::Picked(path);
                    }
                    if ui.button(KEEP_LABEL).clicked() {
                        self.replace = None;
                    }
                });
                return;
            }
            ui.checkbox(&mut self.show_hidden, HIDDEN_LABEL);
            if self.mode != DialogMode::OpenFolder {
                let mut chosen = self.filter;
                ui.separator();
                let label = ui.label(FILTER_LABEL);
                let combo = egui::ComboBox::from_id_salt(self.id.with("filter"))
                    .selected_text(self.filter().label())
                    .width(ui.available_width().min(rows::FILTER_WIDTH))
                    .show_ui(ui, |ui| {
                        for (i, f) in self.filters.iter().enumerate() {
                            ui.selectable_value(&mut chosen, i, f.label());
                        }
                    });
                combo.response.labelled_by(label.id);
                if chosen != self.filter {
                    self.filter = chosen;
                    self.selected = None;
                }
            }
            ui.with_layout(Layout::right_to_left(Align::Center), |ui| {
                let confirm = match self.mode {
                    DialogMode::OpenFile => OPEN_LABEL,
                    DialogMode::OpenFolder => CHOOSE_FOLDER_LABEL,
                    DialogMode::SaveFile => SAVE_LABEL,
                };
                let button = egui::Button::new(RichText::new(confirm).strong());
                if ui.add_enabled(self.can_confirm(), button).clicked() {
                    result = self.confirm();
                }
                if ui.button(CANCEL_LABEL).on_hover_text("Escape").clicked() {
                    result = DialogResult::Cancelled;
                }
            });
        });
        result
    }

    /// This kind's recent files, the most recent first; missing ones greyed out.
    fn recent(&mut self, ui: &mut Ui) -> DialogResult {
        let mut result = DialogResult::Pending;
        ui.horizontal(|ui| {
            ui.add_space(rows::ROW_PADDING);
            ui.strong(RECENT_HEADING);
        });
        ui.add_space(SECTION_GAP / 2.0);
        let recent = RecentFiles::get(ui.ctx()).paths(&self.kind).to_vec();
        if recent.is_empty() {
            ui.horizontal(|ui| {
                ui.add_space(rows::ROW_PADDING);
                ui.weak("Nothing yet");
            });
            return result;
        }
        egui::ScrollArea::vertical().id_salt(self.id.with("recent_scroll")).auto_shrink([false, false]).show(
            ui,
            |ui| {
                ui.spacing_mut().item_spacing.y = 0.0;
                for path in recent {
                    let exists = if self.mode == DialogMode::OpenFolder { path.is_dir() } else { path.is_file() };
                    let selected = self.selected.as_ref() == Some(&path);
                    let response = rows::recent_row(ui, &path, exists, selected);
                    if response.double_clicked() {
                        result = if self.mode == DialogMode::SaveFile {
                            self.take_name(&path);
                            self.replace = Some(path.clone());
                            DialogResult::Pending
                        } else {
                            DialogResult::Picked(path.clone())
                        };
                    } else if response.clicked() {
                        self.reveal(&path);
                    }
                }
            },
        );
        result
    }

    /// A recent path clicked: its folder shown with it selected (a folder: shown).
    fn reveal(&mut self, path: &Path) {
        if self.mode == DialogMode::OpenFolder {
            return self.go_to(path.to_path_buf());
        }
        if let Some(parent) = path.parent() {
            self.go_to(parent.to_path_buf());
        }
        if let Some(row) = self.visible().iter().position(|e| e.path == path) {
            self.list.reveal(row);
        }
        self.select(path.to_path_buf(), false);
    }

    fn entry_list(&mut self, ui: &mut Ui) -> DialogResult {
        let mut result = DialogResult::Pending;
        rows::header(ui);
        if let Err(e) = &self.entries {
            ui.add_space(SECTION_GAP * 4.0);
            ui.vertical_centered(|ui| ui.colored_label(ui.visuals().error_fg_color, e));
            return result;
        }
        let visible: Vec<Entry> = self.visible().into_iter().cloned().collect();
        if visible.is_empty() {
            ui.add_space(SECTION_GAP * 4.0);
            let why = if self.entries.as_ref().is_ok_and(Vec::is_empty) {
                "This folder is empty".to_string()
            } else {
                format!("Nothing here matches {}", self.filter().label())
            };
            ui.vertical_centered(|ui| ui.weak(why));
            return result;
        }
        let mut clicked = None;
        let mut activated = None;
        let (mode, current) = (self.mode, self.selected.clone());
        self.list.show(ui, self.id.with("entries"), visible.len(), |ui, i| {
            let entry = &visible[i];
            let enabled = entry.is_dir || mode != DialogMode::OpenFolder;
            let selected = current.as_ref() == Some(&entry.path);
            let response = rows::entry_row(ui, entry, enabled, selected, i % 2 == 1);
            if response.double_clicked() {
                activated = Some((entry.path.clone(), entry.is_dir));
            } else if response.clicked() {
                clicked = Some((entry.path.clone(), entry.is_dir));
            }
        });
        if let Some((path, is_dir)) = clicked {
            self.select(path, is_dir);
        }
        if let Some((path, is_dir)) = activated {
            result = self.activate(path, is_dir);
        }
        result
    }
}

/// `path` from the working folder when relative.
fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}
