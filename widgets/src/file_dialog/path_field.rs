//! A text field for a path with a "…" button after it that opens a
//! [`FileDialog`]: a picker for any panel that takes a path, in two lines.

use super::{BROWSE_TEXT, DialogResult, FileDialog, browse_label};
use egui::{Key, Ui};
use std::path::PathBuf;

/// Width of a path field's text box unless told, points.
const PATH_FIELD_WIDTH: f32 = 260.0;

/// Shows the dialog in `slot`, if any, and empties the slot once it is
/// answered; the picked path.
pub fn show_dialog(ctx: &egui::Context, slot: &mut Option<FileDialog>) -> Option<PathBuf> {
    let result = slot.as_mut()?.show(ctx);
    match result {
        DialogResult::Pending => None,
        DialogResult::Picked(path) => {
            *slot = None;
            Some(path)
        }
        DialogResult::Cancelled => {
            *slot = None;
            None
        }
    }
}

/// A labelled path text field followed by a "…" browse button; lay it out in a row.
pub struct PathField<'a> {
    label: &'a str,
    text: &'a mut String,
    width: f32,
    hint: &'a str,
}

/// What a path field did this frame.
pub struct PathFieldResponse {
    pub field: egui::Response,
    pub browse: egui::Response,
    /// Enter was pressed in the field.
    pub submitted: bool,
    /// The dialog picked this path (now also the field's text).
    pub picked: Option<PathBuf>,
}

impl<'a> PathField<'a> {
    /// `label` is shown before the field and names it for tests.
    pub fn new(label: &'a str, text: &'a mut String) -> Self {
        Self { label, text, width: PATH_FIELD_WIDTH, hint: "" }
    }

    /// The text box's width, points.
    pub fn width(mut self, width: f32) -> Self {
        self.width = width;
        self
    }

    /// Grey text shown while the field is empty.
    pub fn hint(mut self, hint: &'a str) -> Self {
        self.hint = hint;
        self
    }

    /// Draws the field and its button, which puts `make_dialog()`, started
    /// at the typed path, in `slot`; shows the dialog in `slot` and writes a
    /// picked path into the field.
    pub fn show(
        mut self,
        ui: &mut Ui,
        slot: &mut Option<FileDialog>,
        make_dialog: impl FnOnce() -> FileDialog,
    ) -> PathFieldResponse {
        let mut response = self.draw(ui, slot, make_dialog);
        response.picked = show_dialog(ui.ctx(), slot);
        if let Some(path) = &response.picked {
            *self.text = path.display().to_string();
        }
        response
    }

    /// As [`PathField::show`], without showing the dialog: for a field in a
    /// menu, which closes while the dialog stays; show it with [`show_dialog`].
    pub fn show_without_dialog(
        mut self,
        ui: &mut Ui,
        slot: &mut Option<FileDialog>,
        make_dialog: impl FnOnce() -> FileDialog,
    ) -> PathFieldResponse {
        self.draw(ui, slot, make_dialog)
    }

    fn draw(
        &mut self,
        ui: &mut Ui,
        slot: &mut Option<FileDialog>,
        make_dialog: impl FnOnce() -> FileDialog,
    ) -> PathFieldResponse {
        let label = ui.label(self.label);
        let field = ui
            .add(egui::TextEdit::singleline(&mut *self.text).hint_text(self.hint).desired_width(self.width))
            .labelled_by(label.id);
        let submitted = field.lost_focus() && ui.input(|i| i.key_pressed(Key::Enter));
        let browse = ui.button(BROWSE_TEXT).on_hover_text("Browse…");
        let name = browse_label(self.label);
        browse.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, true, &name));
        if browse.clicked() {
            *slot = Some(make_dialog().start_in(self.text.trim()));
        }
        PathFieldResponse { field, browse, submitted, picked: None }
    }
}

/// A [`PathField`] with the default width; the path the dialog picked.
pub fn path_field(
    ui: &mut Ui,
    label: &str,
    text: &mut String,
    slot: &mut Option<FileDialog>,
    make_dialog: impl FnOnce() -> FileDialog,
) -> Option<PathBuf> {
    PathField::new(label, text).show(ui, slot, make_dialog).picked
}
