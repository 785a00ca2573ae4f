//! The dialog's list rows, painted by hand so that a row highlights whole
//! and its columns line up under the header; and the list's scrolling,
//! which follows the selection moved by the keyboard.

use super::listing::{Entry, format_size, format_time};
use egui::text::{LayoutJob, TextWrapping};
use egui::{Align2, Color32, FontId, Id, Painter, Pos2, Rect, Response, Sense, TextStyle, Ui, vec2};
use std::path::Path;

/// Widest the file type list grows, points.
pub(super) const FILTER_WIDTH: f32 = 230.0;
const ROW_HEIGHT: f32 = 22.0;
/// A recent file's row holds its name and, smaller, its folder.
const RECENT_ROW_HEIGHT: f32 = 36.0;
const ICON_COLUMN: f32 = 22.0;
const SIZE_COLUMN: f32 = 76.0;
const MODIFIED_COLUMN: f32 = 118.0;
const COLUMN_GAP: f32 = 14.0;
pub(super) const ROW_PADDING: f32 = 6.0;
const ROW_ROUNDING: f32 = 3.0;
/// The icons are drawn, not glyphs: egui's bundled fonts hold no emoji.
const FOLDER_ICON_SIZE: egui::Vec2 = egui::Vec2::new(14.0, 10.0);
const FOLDER_TAB_SIZE: egui::Vec2 = egui::Vec2::new(6.0, 3.0);
const FILE_ICON_SIZE: egui::Vec2 = egui::Vec2::new(10.0, 13.0);
/// The file icon's folded corner, points.
const FILE_FOLD: f32 = 3.5;
const ICON_STROKE: f32 = 1.2;
/// Folders stand out from files by their icon's colour, in both themes.
const FOLDER_COLOUR: Color32 = Color32::from_rgb(0xD4, 0xA0, 0x3A);

/// Where a row's columns are, from its rectangle.
struct Columns {
    icon_x: f32,
    name_x: f32,
    name_width: f32,
    size_right: f32,
    modified_x: f32,
}

impl Columns {
    fn of(rect: Rect) -> Self {
        let modified_x = rect.right() - ROW_PADDING - MODIFIED_COLUMN;
        let size_right = modified_x - COLUMN_GAP;
        let icon_x = rect.left() + ROW_PADDING;
        let name_x = icon_x + ICON_COLUMN;
        let name_width = (size_right - SIZE_COLUMN - COLUMN_GAP - name_x).max(0.0);
        Self { icon_x, name_x, name_width, size_right, modified_x }
    }
}

/// Paints `text` in one line cut at `max_width` with "…", anchored at `pos`.
fn paint_text(painter: &Painter, pos: Pos2, anchor: Align2, text: &str, font: FontId, colour: Color32, max_width: f32) {
    let mut job = LayoutJob::simple_singleline(text.to_string(), font, colour);
    job.wrap = TextWrapping::truncate_at_width(max_width);
    let galley = painter.layout_job(job);
    let at = anchor.anchor_size(pos, galley.size());
    painter.galley(at.min, galley, colour);
}

/// The row's fill: selected, hovered, or every other row faintly.
fn row_fill(ui: &Ui, rect: Rect, response: &Response, enabled: bool, selected: bool, striped: bool) {
    let v = ui.visuals();
    let fill = if selected {
        Some(v.selection.bg_fill)
    } else if enabled && response.hovered() {
        Some(v.widgets.hovered.weak_bg_fill)
    } else if striped {
        Some(v.faint_bg_color)
    } else {
        None
    };
    if let Some(fill) = fill {
        ui.painter().rect_filled(rect, ROW_ROUNDING, fill);
    }
}

/// A folder: a filled body with a tab on its top left.
fn paint_folder(painter: &Painter, centre: Pos2, colour: Color32) {
    let body = Rect::from_center_size(centre + vec2(0.0, FOLDER_TAB_SIZE.y / 2.0), FOLDER_ICON_SIZE);
    let tab = Rect::from_min_size(body.left_top() - vec2(0.0, FOLDER_TAB_SIZE.y), FOLDER_TAB_SIZE);
    painter.rect_filled(tab, 1.0, colour);
    painter.rect_filled(body, 1.5, colour);
}

/// A file: a sheet outline with its top right corner folded.
fn paint_file(painter: &Painter, centre: Pos2, colour: Color32) {
    let r = Rect::from_center_size(centre, FILE_ICON_SIZE);
    let stroke = egui::Stroke::new(ICON_STROKE, colour);
    let fold_top = Pos2::new(r.right() - FILE_FOLD, r.top());
    let fold_side = Pos2::new(r.right(), r.top() + FILE_FOLD);
    let outline = vec![r.left_top(), fold_top, fold_side, r.right_bottom(), r.left_bottom()];
    painter.add(egui::Shape::closed_line(outline, stroke));
    painter.add(egui::Shape::line(vec![fold_top, Pos2::new(fold_top.x, fold_side.y), fold_side], stroke));
}

/// "Name · Size · Modified (UTC)" over the list, with a rule under it.
pub(super) fn header(ui: &mut Ui) {
    let (rect, _) = ui.allocate_exact_size(vec2(ui.available_width(), ROW_HEIGHT), Sense::hover());
    let c = Columns::of(rect);
    let painter = ui.painter();
    let font = TextStyle::Small.resolve(ui.style());
    let colour = ui.visuals().weak_text_color();
    let y = rect.center().y;
    paint_text(painter, Pos2::new(c.name_x, y), Align2::LEFT_CENTER, "Name", font.clone(), colour, c.name_width);
    paint_text(painter, Pos2::new(c.size_right, y), Align2::RIGHT_CENTER, "Size", font.clone(), colour, SIZE_COLUMN);
    let modified = Pos2::new(c.modified_x, y);
    paint_text(painter, modified, Align2::LEFT_CENTER, "Modified (UTC)", font, colour, MODIFIED_COLUMN);
    painter.hline(rect.x_range(), rect.bottom() - 0.5, ui.visuals().widgets.noninteractive.bg_stroke);
}

/// One folder entry: icon, name, size and time; clickable when `enabled`.
pub(super) fn entry_row(ui: &mut Ui, entry: &Entry, enabled: bool, selected: bool, striped: bool) -> Response {
    let sense = if enabled { Sense::click() } else { Sense::hover() };
    let (rect, response) = ui.allocate_exact_size(vec2(ui.available_width(), ROW_HEIGHT), sense);
    if ui.is_rect_visible(rect) {
        row_fill(ui, rect, &response, enabled, selected, striped);
        let v = ui.visuals();
        let text = if selected {
            v.selection.stroke.color
        } else if enabled {
            v.text_color()
        } else {
            v.weak_text_color()
        };
        let weak = if selected { text } else { v.weak_text_color() };
        let c = Columns::of(rect);
        let y = rect.center().y;
        let body = TextStyle::Body.resolve(ui.style());
        let painter = ui.painter();
        let icon_centre = Pos2::new(c.icon_x + FOLDER_ICON_SIZE.x / 2.0, y);
        match (entry.is_dir, enabled) {
            (true, true) => paint_folder(painter, icon_centre, FOLDER_COLOUR),
            (true, false) => paint_folder(painter, icon_centre, weak),
            (false, _) => paint_file(painter, icon_centre, weak),
        }
        paint_text(painter, Pos2::new(c.name_x, y), Align2::LEFT_CENTER, &entry.name, body.clone(), text, c.name_width);
        if let Some(size) = entry.size {
            let at = Pos2::new(c.size_right, y);
            paint_text(painter, at, Align2::RIGHT_CENTER, &format_size(size), body.clone(), weak, SIZE_COLUMN);
        }
        if let Some(t) = entry.modified {
            let at = Pos2::new(c.modified_x, y);
            paint_text(painter, at, Align2::LEFT_CENTER, &format_time(t), body, weak, MODIFIED_COLUMN);
        }
    }
    response.widget_info(|| egui::WidgetInfo::selected(egui::Role::Button, enabled, selected, &entry.name));
    response
}

/// One recent file: its name, and under it its folder; greyed out when gone.
/// Tests find it by its whole path.
pub(super) fn recent_row(ui: &mut Ui, path: &Path, exists: bool, selected: bool) -> Response {
    let sense = if exists { Sense::click() } else { Sense::hover() };
    let (rect, response) = ui.allocate_exact_size(vec2(ui.available_width(), RECENT_ROW_HEIGHT), sense);
    let whole = path.display().to_string();
    if ui.is_rect_visible(rect) {
        row_fill(ui, rect, &response, exists, selected, false);
        let v = ui.visuals();
        let (text, weak) = match (selected, exists) {
            (true, _) => (v.selection.stroke.color, v.selection.stroke.color),
            (false, true) => (v.text_color(), v.weak_text_color()),
            (false, false) => (v.weak_text_color().gamma_multiply(0.7), v.weak_text_color().gamma_multiply(0.7)),
        };
        let name = path.file_name().map_or_else(|| whole.clone(), |n| n.to_string_lossy().into_owned());
        let folder = path.parent().map(|p| p.display().to_string()).unwrap_or_default();
        let width = rect.width() - 2.0 * ROW_PADDING;
        let x = rect.left() + ROW_PADDING;
        let painter = ui.painter();
        let body = TextStyle::Body.resolve(ui.style());
        let small = TextStyle::Small.resolve(ui.style());
        let split = rect.top() + RECENT_ROW_HEIGHT * 0.55;
        paint_text(painter, Pos2::new(x, split), Align2::LEFT_BOTTOM, &name, body, text, width);
        paint_text(painter, Pos2::new(x, split + 1.0), Align2::LEFT_TOP, &folder, small, weak, width);
    }
    let response =
        if exists { response.on_hover_text(&whole) } else { response.on_hover_text(format!("{whole} is missing")) };
    response.widget_info(|| egui::WidgetInfo::selected(egui::Role::Button, exists, selected, &whole));
    response
}

/// The list's scroll state: back to the top for a new folder, and to a row
/// the keyboard selected when it is out of view.
#[derive(Default)]
pub(super) struct ListScroll {
    offset: f32,
    view_height: f32,
    jump: Option<f32>,
    reveal: Option<usize>,
}

impl ListScroll {
    pub(super) fn scroll_to_top(&mut self) {
        self.jump = Some(0.0);
        self.reveal = None;
    }

    pub(super) fn reveal(&mut self, row: usize) {
        self.reveal = Some(row);
    }

    /// `rows` rows of [`ROW_HEIGHT`], drawn by `row` only while in view.
    pub(super) fn show(&mut self, ui: &mut Ui, id: Id, rows: usize, mut row: impl FnMut(&mut Ui, usize)) {
        let mut target = self.jump.take();
        if let Some(r) = self.reveal.take() {
            let top = r as f32 * ROW_HEIGHT;
            let bottom = top + ROW_HEIGHT;
            if top < self.offset {
                target = Some(top);
            } else if self.view_height > 0.0 && bottom > self.offset + self.view_height {
                target = Some(bottom - self.view_height);
            }
        }
        let mut area = egui::ScrollArea::vertical().id_salt(id).auto_shrink([false, false]);
        if let Some(t) = target {
            area = area.vertical_scroll_offset(t);
        }
        ui.spacing_mut().item_spacing.y = 0.0;
        let out = area.show_rows(ui, ROW_HEIGHT, rows, |ui, range| {
            for i in range {
                row(ui, i);
            }
        });
        self.offset = out.state.clamped_offset().y;
        self.view_height = out.inner_rect.height();
    }
}
