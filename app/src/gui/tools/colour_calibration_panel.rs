//! The "Colour calibration" panel: NaoCalib of thesis §3.2.2.3 (Fig. 3.15 c),
//! the tool that calibrates the colours of interest. A frame from a robot,
//! a log or image files is shown beside its classified image through the
//! current [`ColourTable`]; clicking (a brush of a few table steps) or
//! lassoing pixels gives their colours the chosen class, a right click or
//! the erase mode takes it away, and each stroke can be undone. The table
//! is saved per robot or per venue under the user's config folder.

use crate::gui::Panel;
use crate::gui::tools::camera_images::{
    ClassShares, FeedKind, ImageFeed, VisionPanelParams, automatic_table, classify_image, rgb_texture, screen_to_pixel,
    show_image, yuv_texture,
};
use crate::station::RemoteCommand;
use crate::station::view::StationView;
use egui::{Color32, DragValue, RichText, Sense, Stroke, TextureHandle, Ui};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use touchline_agent::vision::colour_table::{ColourClass, ColourTable};
use touchline_agent::vision::yuv_image::YuvImage;

/// Accessible labels of the two images, for tests.
pub const COLOUR_IMAGE_LABEL: &str = "Colour calibration image";
pub const CLASSIFIED_IMAGE_LABEL: &str = "Classified image";
/// Width of the tools column, points.
const TOOLS_WIDTH: f32 = 300.0;

/// How a drag on the image marks pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MarkTool {
    /// Each pixel under the pointer, with the brush.
    Brush,
    /// A closed polygon: every pixel inside.
    Lasso,
}

/// Which images are shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImageLayout {
    SideBySide,
    Image,
    Classified,
}

/// Whom a saved table is for.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TableTarget {
    Robot(u8),
    Venue(String),
}

impl TableTarget {
    /// The file's name in the tables folder: `robot3.toml`, `venue-hall-b.toml`.
    pub fn file_name(&self) -> Result<String, String> {
        match self {
            TableTarget::Robot(n) => Ok(format!("robot{n}.toml")),
            TableTarget::Venue(name) => {
                let slug: String = name
                    .trim()
                    .chars()
                    .map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' })
                    .collect();
                let slug = slug.trim_matches('-').to_string();
                if slug.is_empty() { Err("give the venue a name".into()) } else { Ok(format!("venue-{slug}.toml")) }
            }
        }
    }

    /// The note saved in the file.
    pub fn note(&self) -> String {
        match self {
            TableTarget::Robot(n) => format!("robot {n}"),
            TableTarget::Venue(name) => format!("venue {}", name.trim()),
        }
    }
}

/// The user's folder for colour tables: beside the GUI settings.
pub fn default_tables_dir(folder: &str) -> PathBuf {
    crate::gui::settings::settings_path()
        .and_then(|p| p.parent().map(Path::to_path_buf))
        .unwrap_or_else(|| PathBuf::from("."))
        .join(folder)
}

/// A table as its file, through a temporary file beside it.
pub fn save_table(path: &Path, table: &ColourTable, note: &str) -> Result<(), String> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot make {}: {e}", dir.display()))?;
    }
    let header = "# A colour table (thesis §3.2.2.3), written by the colour calibration panel.\n";
    let text = format!("{header}{}", table.to_toml(note));
    crate::gui::calibration_panel::write_through_temporary(path, &text)
}

/// The classified image of one frame with one table version.
struct Classified {
    key: (u64, u64),
    texture: Option<TextureHandle>,
    shares: ClassShares,
}

pub struct ColourCalibrationPanel {
    pub params: VisionPanelParams,
    pub feed: ImageFeed,
    table: Arc<ColourTable>,
    /// Bumped on every change of the table.
    table_version: u64,
    undo: Vec<ColourTable>,
    pub class: ColourClass,
    pub tool: MarkTool,
    /// Marks take the class away instead.
    pub erase: bool,
    pub brush_radius: u8,
    pub layout: ImageLayout,
    /// The lasso being drawn, in image pixels.
    lasso: Vec<[f64; 2]>,
    pub target: TableTarget,
    /// The robot number and venue name the target choice edits.
    pub robot_number: u8,
    pub venue: String,
    pub tables_dir: PathBuf,
    /// The note of the table loaded last.
    pub note: String,
    /// The last save, load or automatic table: ok, and what to say.
    pub status: Option<(bool, String)>,
    shown: Option<(u64, TextureHandle)>,
    classified: Option<Classified>,
    cells: Option<(u64, [usize; 5])>,
}

impl Default for ColourCalibrationPanel {
    fn default() -> Self {
        Self::new(VisionPanelParams::builtin())
    }
}

impl ColourCalibrationPanel {
    pub fn new(params: VisionPanelParams) -> Self {
        let c = &params.calibration;
        Self {
            feed: ImageFeed::new(params.source.clone()),
            table: Arc::new(ColourTable::empty()),
            table_version: 0,
            undo: Vec::new(),
            class: ColourClass::Field,
            tool: MarkTool::Brush,
            erase: false,
            brush_radius: c.brush_radius,
            layout: ImageLayout::SideBySide,
            lasso: Vec::new(),
            target: TableTarget::Robot(c.default_robot),
            robot_number: c.default_robot,
            venue: c.default_venue.clone(),
            tables_dir: default_tables_dir(&c.tables_folder),
            note: String::new(),
            status: None,
            shown: None,
            classified: None,
            cells: None,
            params,
        }
    }

    /// The table, shared: the robot's-eye viewer classifies with it.
    pub fn shared_table(&self) -> Arc<ColourTable> {
        self.table.clone()
    }

    pub fn table(&self) -> &ColourTable {
        &self.table
    }

    /// Changes with every change of the table.
    pub fn table_version(&self) -> u64 {
        self.table_version
    }

    /// Replaces the table (an undoable stroke).
    pub fn set_table(&mut self, table: ColourTable) {
        self.begin_stroke();
        self.table = Arc::new(table);
    }

    /// Cells per class, in [`ColourClass::ALL`]'s order.
    pub fn cell_counts(&mut self) -> [usize; 5] {
        if let Some((v, c)) = self.cells
            && v == self.table_version
        {
            return c;
        }
        let c = ColourClass::ALL.map(|k| self.table.cells_of(k));
        self.cells = Some((self.table_version, c));
        c
    }

    /// The current frame's pixels in each class, with the current table.
    pub fn shares(&mut self) -> Option<ClassShares> {
        let frame = self.feed.current().ok()?.clone();
        let (_, shares) = classify_image(&frame.image, &self.table, &self.params.class_colours);
        Some(shares)
    }

    /// Keeps the table as it is for undo, before a stroke changes it.
    fn begin_stroke(&mut self) {
        self.undo.push((*self.table).clone());
        let depth = self.params.calibration.undo_depth;
        if self.undo.len() > depth {
            self.undo.drain(..self.undo.len() - depth);
        }
        self.table_version += 1;
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Takes the last stroke back.
    pub fn undo(&mut self) {
        if let Some(t) = self.undo.pop() {
            self.table = Arc::new(t);
            self.table_version += 1;
        }
    }

    /// One brush mark at image pixel `[u, v]` of `image`: its colour and its
    /// neighbours within the brush get the class (or lose it).
    pub fn mark_pixel(&mut self, image: &YuvImage, [u, v]: [u32; 2], erase: bool) {
        if u >= image.width() || v >= image.height() {
            return;
        }
        let yuv = image.yuv(u, v);
        Arc::make_mut(&mut self.table).paint(yuv, self.class, self.brush_radius, !erase);
        self.table_version += 1;
    }

    /// A click: one stroke of one mark.
    pub fn click_pixel(&mut self, pixel: [u32; 2], erase: bool) {
        let Ok(frame) = self.feed.current() else { return };
        let image = frame.image.clone();
        self.begin_stroke();
        self.mark_pixel(&image, pixel, erase);
    }

    /// A closed lasso in image pixels: one stroke giving each pixel's colour
    /// inside it the class (or taking it away). Returns the pixels inside.
    pub fn lasso_pixels(&mut self, polygon: &[[f64; 2]], erase: bool) -> usize {
        let Ok(frame) = self.feed.current() else { return 0 };
        let image = frame.image.clone();
        let inside = pixels_inside(polygon, [image.width(), image.height()]);
        if inside.is_empty() {
            return 0;
        }
        self.begin_stroke();
        let mut seen = std::collections::HashSet::new();
        let radius = self.params.calibration.lasso_radius;
        let table = Arc::make_mut(&mut self.table);
        for [u, v] in &inside {
            // One paint per table cell.
            let yuv = image.yuv(*u, *v);
            if seen.insert(yuv.map(|c| c >> 2)) {
                table.paint(yuv, self.class, radius, !erase);
            }
        }
        self.table_version += 1;
        inside.len()
    }

    /// Clears the chosen class from every colour.
    pub fn clear_class(&mut self) {
        self.begin_stroke();
        Arc::make_mut(&mut self.table).clear_class(self.class);
    }

    /// The first table from the image itself.
    pub fn automatic_table(&mut self) {
        let Ok(frame) = self.feed.current() else {
            self.status = Some((false, "no image to make a table from".into()));
            return;
        };
        let image = frame.image.clone();
        let (table, how) = automatic_table(&image);
        self.set_table(table);
        self.status = Some((true, how));
    }

    /// Where the table for the current target is saved.
    pub fn table_path(&self) -> Result<PathBuf, String> {
        Ok(self.tables_dir.join(self.target.file_name()?))
    }

    pub fn save(&mut self) {
        let outcome = self.table_path().and_then(|p| {
            let note = self.target.note();
            save_table(&p, &self.table, &note).map(|()| (p, note))
        });
        self.status = Some(match outcome {
            Ok((p, note)) => {
                self.note = note;
                (true, format!("saved {}", p.display()))
            }
            Err(e) => (false, e),
        });
    }

    pub fn load(&mut self) {
        let outcome = self.table_path().and_then(|p| {
            let text = std::fs::read_to_string(&p).map_err(|e| format!("cannot read {}: {e}", p.display()))?;
            ColourTable::from_toml(&text, &p.display().to_string()).map(|t| (p, t)).map_err(|e| e.to_string())
        });
        self.status = Some(match outcome {
            Ok((p, (table, note))) => {
                self.set_table(table);
                self.note = note;
                (true, format!("loaded {} ({})", p.display(), self.note))
            }
            Err(e) => (false, e),
        });
    }

    pub fn take_commands(&mut self) -> Vec<RemoteCommand> {
        self.feed.take_commands()
    }

    fn tools_ui(&mut self, ui: &mut Ui) {
        ui.strong("Class");
        ui.horizontal_wrapped(|ui| {
            for c in ColourClass::ALL {
                let (swatch, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), Sense::hover());
                ui.painter().rect_filled(swatch, 2.0, self.params.class_colours.colour32(c));
                ui.selectable_value(&mut self.class, c, c.name());
            }
        });
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.tool, MarkTool::Brush, "Brush");
            ui.selectable_value(&mut self.tool, MarkTool::Lasso, "Lasso");
            ui.checkbox(&mut self.erase, "Erase");
        });
        ui.horizontal(|ui| {
            let l = ui.label("Brush radius");
            ui.add(DragValue::new(&mut self.brush_radius).range(0..=self.params.calibration.max_brush_radius))
                .labelled_by(l.id)
                .on_hover_text("Table steps (4 levels each) around the clicked colour in Y, U and V");
        });
        ui.weak("Left click or drag: give the class · right: take it away");
        ui.horizontal(|ui| {
            if ui.add_enabled(self.can_undo(), egui::Button::new("Undo")).clicked() {
                self.undo();
            }
            if ui.button(format!("Clear {}", self.class.name())).clicked() {
                self.clear_class();
            }
            if ui.button("Automatic table").on_hover_text("A first table from this image").clicked() {
                self.automatic_table();
            }
        });
        ui.separator();
        ui.strong("Table");
        let cells = self.cell_counts();
        let shares = self.classified.as_ref().map(|c| c.shares);
        egui::Grid::new("colour_calibration_counts").num_columns(3).striped(true).show(ui, |ui| {
            ui.weak("class");
            ui.weak("cells");
            ui.weak("of the image");
            ui.end_row();
            for c in ColourClass::ALL {
                ui.label(RichText::new(c.name()).color(self.params.class_colours.colour32(c)));
                ui.label(cells[c as usize].to_string());
                ui.label(shares.map_or("–".into(), |s| format!("{:.1} %", 100.0 * s.share(c))));
                ui.end_row();
            }
            ui.label("none");
            ui.label("");
            ui.label(
                shares.map_or("–".into(), |s| {
                    format!("{:.1} %", 100.0 * s.unclassified as f64 / s.total.max(1) as f64)
                }),
            );
            ui.end_row();
        });
        ui.separator();
        ui.strong("Save or load");
        let mut for_robot = matches!(self.target, TableTarget::Robot(_));
        ui.horizontal(|ui| {
            ui.radio_value(&mut for_robot, true, "for robot");
            let l = ui.label("number");
            ui.add(DragValue::new(&mut self.robot_number).range(1..=20)).labelled_by(l.id);
        });
        ui.horizontal(|ui| {
            let r = ui.radio_value(&mut for_robot, false, "for venue");
            ui.add(egui::TextEdit::singleline(&mut self.venue).desired_width(140.0)).labelled_by(r.id);
        });
        self.target =
            if for_robot { TableTarget::Robot(self.robot_number) } else { TableTarget::Venue(self.venue.clone()) };
        ui.horizontal(|ui| {
            if ui.button("Save table").clicked() {
                self.save();
            }
            if ui.button("Load table").clicked() {
                self.load();
            }
        });
        let path = self.table_path().map_or_else(|e| e, |p| p.display().to_string());
        ui.label(RichText::new(path).weak().small());
        if !self.note.is_empty() {
            ui.label(RichText::new(format!("table of {}", self.note)).weak());
        }
        if let Some((ok, m)) = &self.status {
            let colour = if *ok { ui.visuals().text_color() } else { ui.visuals().error_fg_color };
            ui.colored_label(colour, m);
        }
    }

    /// Keeps the textures of the current frame and table.
    fn refresh(&mut self, ctx: &egui::Context) {
        let Ok(frame) = self.feed.current() else {
            self.shown = None;
            self.classified = None;
            return;
        };
        let (id, image) = (frame.id, frame.image.clone());
        if self.shown.as_ref().is_none_or(|(i, _)| *i != id) {
            self.shown = Some((id, yuv_texture(ctx, "colour-calibration-frame", &image)));
        }
        let key = (id, self.table_version);
        if self.classified.as_ref().is_none_or(|c| c.key != key) {
            let (rgb, shares) = classify_image(&image, &self.table, &self.params.class_colours);
            let size = [image.width(), image.height()];
            let texture = Some(rgb_texture(ctx, "colour-calibration-classified", size, &rgb));
            self.classified = Some(Classified { key, texture, shares });
        }
    }

    /// One image, marked by the pointer.
    fn marked_image(&mut self, ui: &mut Ui, label: &str, classified: bool, size: egui::Vec2) {
        let image_size = self.feed.current().map_or([640, 480], |f| [f.image.width(), f.image.height()]);
        let texture = if classified {
            self.classified.as_ref().and_then(|c| c.texture.as_ref()).map(TextureHandle::id)
        } else {
            self.shown.as_ref().map(|(_, t)| t.id())
        };
        let (response, t) = show_image(ui, label, texture, image_size, size, Sense::click_and_drag());
        let pos = response.interact_pointer_pos();
        let pixel = pos.and_then(|p| screen_to_pixel(&t, p, image_size));
        let secondary = ui.input(|i| i.pointer.secondary_down() || i.pointer.secondary_released());
        match self.tool {
            MarkTool::Brush => {
                if response.clicked() || response.secondary_clicked() {
                    if let Some(px) = pixel {
                        self.click_pixel(px, self.erase ^ response.secondary_clicked());
                    }
                } else if response.drag_started() {
                    self.begin_stroke();
                }
                if response.dragged()
                    && let (Some(px), Ok(frame)) = (pixel, self.feed.current())
                {
                    let image = frame.image.clone();
                    self.mark_pixel(&image, px, self.erase ^ secondary);
                }
            }
            MarkTool::Lasso => {
                if response.drag_started() {
                    self.lasso.clear();
                }
                if response.dragged()
                    && let Some(p) = pos
                {
                    let u = f64::from((p.x - t.rect.min.x) / t.scale.max(1e-6));
                    let v = f64::from((p.y - t.rect.min.y) / t.scale.max(1e-6));
                    self.lasso.push([u, v]);
                }
                if response.drag_stopped() {
                    let polygon = std::mem::take(&mut self.lasso);
                    self.lasso_pixels(&polygon, self.erase ^ secondary);
                }
                if self.lasso.len() > 1 {
                    let points: Vec<egui::Pos2> = self
                        .lasso
                        .iter()
                        .map(|&[u, v]| t.to_screen(touchline_agent::humanoid::projection::Pixel::new(u, v)))
                        .collect();
                    let colour = self.params.class_colours.colour32(self.class);
                    ui.painter_at(t.rect).add(egui::Shape::closed_line(points, Stroke::new(1.5, colour)));
                }
            }
        }
        if response.hovered()
            && let Some(p) = ui.input(|i| i.pointer.hover_pos())
            && let (Some([u, v]), Ok(frame)) = (screen_to_pixel(&t, p, image_size), self.feed.current())
        {
            let [y, cu, cv] = frame.image.yuv(u, v);
            let classes: Vec<&str> = ColourClass::ALL
                .iter()
                .filter(|c| self.table.classify([y, cu, cv]).has(**c))
                .map(|c| c.name())
                .collect();
            let note = format!("({u}, {v}) YUV {y} {cu} {cv} {}", classes.join(" "));
            ui.painter_at(t.rect).text(
                t.rect.left_bottom() + egui::vec2(4.0, -4.0),
                egui::Align2::LEFT_BOTTOM,
                note,
                egui::FontId::monospace(12.0),
                Color32::WHITE,
            );
        }
    }

    pub fn show(&mut self, ui: &mut Ui) {
        self.feed.ui(ui);
        // A new venue starts from something that works: the automatic table of the first image.
        if self.undo.is_empty()
            && self.feed.current().is_ok()
            && ColourClass::ALL.iter().all(|c| self.table.cells_of(*c) == 0)
        {
            self.automatic_table();
        }
        self.refresh(ui.ctx());
        ui.horizontal(|ui| {
            ui.strong("Show:");
            ui.selectable_value(&mut self.layout, ImageLayout::SideBySide, "Side by side");
            ui.selectable_value(&mut self.layout, ImageLayout::Image, "Image");
            ui.selectable_value(&mut self.layout, ImageLayout::Classified, "Classified");
            if let Ok(f) = self.feed.current() {
                ui.weak(format!("{} · {} × {}", f.what, f.image.width(), f.image.height()));
            }
        });
        let size = ui.available_size();
        ui.horizontal_top(|ui| {
            let image_w = (size.x - TOOLS_WIDTH - 24.0).max(200.0);
            let height = (size.y - 40.0).max(150.0);
            ui.vertical(|ui| {
                match self.layout {
                    ImageLayout::SideBySide => {
                        let each = egui::vec2(image_w / 2.0 - 4.0, height);
                        ui.horizontal_top(|ui| {
                            self.marked_image(ui, COLOUR_IMAGE_LABEL, false, each);
                            self.marked_image(ui, CLASSIFIED_IMAGE_LABEL, true, each);
                        });
                    }
                    ImageLayout::Image => self.marked_image(ui, COLOUR_IMAGE_LABEL, false, egui::vec2(image_w, height)),
                    ImageLayout::Classified => {
                        self.marked_image(ui, CLASSIFIED_IMAGE_LABEL, true, egui::vec2(image_w, height));
                    }
                }
                if let Err(e) = self.feed.current() {
                    let e = e.to_string();
                    ui.colored_label(ui.visuals().warn_fg_color, e);
                } else if let Some(e) = &self.feed.error {
                    ui.colored_label(ui.visuals().warn_fg_color, e);
                }
            });
            ui.separator();
            ui.vertical(|ui| {
                ui.set_width(TOOLS_WIDTH);
                egui::ScrollArea::vertical().id_salt("colour_calibration_tools").show(ui, |ui| self.tools_ui(ui));
            });
        });
        if self.feed.kind == FeedKind::Robot {
            ui.ctx().request_repaint_after(std::time::Duration::from_millis(100));
        }
    }
}

/// The pixels whose centres lie inside `polygon` (image pixels, even–odd rule).
pub fn pixels_inside(polygon: &[[f64; 2]], size: [u32; 2]) -> Vec<[u32; 2]> {
    if polygon.len() < 3 {
        return Vec::new();
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in polygon {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let clamp = |x: f64, n: u32| x.clamp(0.0, f64::from(n)) as u32;
    let mut out = Vec::new();
    for v in clamp(lo[1].floor(), size[1])..clamp(hi[1].ceil(), size[1]) {
        let y = f64::from(v) + 0.5;
        // Where the polygon's edges cross this row, left to right.
        let mut xs: Vec<f64> = Vec::new();
        for (i, a) in polygon.iter().enumerate() {
            let b = polygon[(i + 1) % polygon.len()];
            if (a[1] <= y) != (b[1] <= y) {
                xs.push(a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]));
            }
        }
        xs.sort_by(f64::total_cmp);
        for pair in xs.chunks_exact(2) {
            let from = clamp((pair[0] - 0.5).ceil(), size[0]);
            let to = clamp((pair[1] - 0.5).ceil(), size[0]);
            out.extend((from..to).map(|u| [u, v]));
        }
    }
    out
}

impl Panel for ColourCalibrationPanel {
    fn title(&self) -> &str {
        "Colour calibration"
    }

    fn ui(&mut self, ui: &mut Ui, view: &StationView) {
        self.feed.follow(view);
        self.show(ui);
    }
}

/// A harness showing `panel` alone at `size` points (dark theme): tests and `touchline render`.
pub fn harness(
    panel: ColourCalibrationPanel,
    size: (u32, u32),
) -> egui_kittest::Harness<'static, ColourCalibrationPanel> {
    super::camera_images::panel_harness(panel, size, ColourCalibrationPanel::show)
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::vision::yuv_image::rgb_to_yuv;

    #[test]
    fn a_lasso_takes_the_pixels_inside_it() {
        let square = [[2.0, 2.0], [6.0, 2.0], [6.0, 6.0], [2.0, 6.0]];
        let inside = pixels_inside(&square, [10, 10]);
        assert_eq!(inside.len(), 16);
        assert!(inside.contains(&[2, 2]) && inside.contains(&[5, 5]) && !inside.contains(&[6, 6]));
        let triangle = [[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]];
        let n = pixels_inside(&triangle, [10, 10]).len();
        assert!((40..=55).contains(&n), "{n}");
        assert!(pixels_inside(&square[..2], [10, 10]).is_empty());
    }

    fn panel_on(rgb: [u8; 3]) -> ColourCalibrationPanel {
        let dir = std::env::temp_dir().join(format!("touchline-colourcal-{}-{}", rgb[0], std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        image::RgbImage::from_pixel(16, 8, image::Rgb(rgb)).save(dir.join("f.png")).unwrap();
        let mut p = ColourCalibrationPanel::default();
        p.feed.files_path = dir.join("f.png").display().to_string();
        p.feed.open_files();
        p.feed.current().unwrap();
        p.tables_dir = dir.join("tables");
        p
    }

    #[test]
    fn marks_paint_and_undo_takes_a_stroke_back() {
        let mut p = panel_on([40, 150, 50]);
        p.click_pixel([3, 3], false);
        assert_eq!(p.cell_counts()[0], 27, "a brush of one step");
        assert!(p.table().classify(rgb_to_yuv([40, 150, 50])).has(ColourClass::Field));
        assert!((p.shares().unwrap().share(ColourClass::Field) - 1.0).abs() < 1e-12);
        p.class = ColourClass::Ball;
        let n = p.lasso_pixels(&[[0.0, 0.0], [8.0, 0.0], [8.0, 8.0], [0.0, 8.0]], false);
        assert_eq!(n, 64);
        assert_eq!(p.cell_counts()[2], 1, "one colour, one cell");
        p.undo();
        assert_eq!(p.cell_counts()[2], 0);
        p.class = ColourClass::Field;
        p.click_pixel([3, 3], true);
        assert_eq!(p.cell_counts()[0], 0, "a right click takes it away");
        p.undo();
        p.undo();
        assert!(!p.can_undo());
        assert_eq!(p.cell_counts(), [0; 5]);
        std::fs::remove_dir_all(p.tables_dir.parent().unwrap()).ok();
    }

    #[test]
    fn tables_save_per_robot_and_venue_with_their_note() {
        let mut p = panel_on([200, 120, 20]);
        p.class = ColourClass::Ball;
        p.click_pixel([0, 0], false);
        p.target = TableTarget::Robot(3);
        p.save();
        assert!(matches!(&p.status, Some((true, _))), "{:?}", p.status);
        let text = std::fs::read_to_string(p.tables_dir.join("robot3.toml")).unwrap();
        let (back, note) = ColourTable::from_toml(&text, "saved").unwrap();
        assert_eq!((&back, note.as_str()), (p.table(), "robot 3"));
        p.target = TableTarget::Venue("Hall B!".into());
        assert_eq!(p.table_path().unwrap().file_name().unwrap(), "venue-hall-b.toml");
        p.load();
        assert!(matches!(&p.status, Some((false, m)) if m.contains("cannot read")), "{:?}", p.status);
        p.set_table(ColourTable::empty());
        p.target = TableTarget::Robot(3);
        p.load();
        assert_eq!(p.table(), &back);
        assert_eq!(p.note, "robot 3");
        assert!(TableTarget::Venue("  ".into()).file_name().is_err());
        std::fs::remove_dir_all(p.tables_dir.parent().unwrap()).ok();
    }
}
