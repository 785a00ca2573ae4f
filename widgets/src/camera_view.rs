//! A camera image with overlays in its pixel coordinates: the camera
//! parameters tool's main display (thesis §6.2.2, Fig. 6.10), where a
//! virtual ground grid, the field lines and detected points are drawn over
//! the frame through the projection model. Pure drawing of what it is
//! given: the image as an egui texture, the overlays as pixel segments and
//! points in the camera's image of `image_size` pixels.

use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Stroke, TextureId, Ui, Vec2, pos2, vec2};
use touchline_agent::humanoid::projection::Pixel;

/// Accessible label of the image, for tests.
pub const CAMERA_VIEW_LABEL: &str = "Camera image";

/// What is drawn over the image; an empty list draws nothing.
#[derive(Clone, Debug, Default)]
pub struct CameraOverlay<'a> {
    pub grid: &'a [[Pixel; 2]],
    pub field_lines: &'a [[Pixel; 2]],
    pub points: &'a [Pixel],
    /// Written in the top-left corner ("frame 3 of 5 · …").
    pub note: &'a str,
}

/// Colours and sizes of the overlays.
#[derive(Clone, Debug)]
pub struct CameraViewStyle {
    pub grid: Stroke,
    pub field_lines: Stroke,
    pub point: Color32,
    pub point_radius: f32,
    pub background: Color32,
    pub note: Color32,
}

impl Default for CameraViewStyle {
    fn default() -> Self {
        Self {
            grid: Stroke::new(1.8, Color32::from_rgb(255, 40, 190)),
            field_lines: Stroke::new(2.0, Color32::from_rgb(40, 200, 255)),
            point: Color32::from_rgb(255, 210, 0),
            point_radius: 2.0,
            background: Color32::from_gray(20),
            note: Color32::WHITE,
        }
    }
}

/// Where image pixels land on the screen: the image scaled to fit, aspect kept.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageToScreen {
    pub rect: Rect,
    /// Screen points per image pixel.
    pub scale: f32,
}

impl ImageToScreen {
    /// The largest rect of the image's aspect inside `available`, centred.
    pub fn fit(available: Rect, image_size: [u32; 2]) -> Self {
        let (w, h) = (image_size[0].max(1) as f32, image_size[1].max(1) as f32);
        let scale = (available.width() / w).min(available.height() / h).max(0.0);
        let rect = Rect::from_center_size(available.center(), vec2(w * scale, h * scale));
        Self { rect, scale }
    }

    pub fn to_screen(&self, p: Pixel) -> Pos2 {
        pos2(self.rect.min.x + p.u as f32 * self.scale, self.rect.min.y + p.v as f32 * self.scale)
    }
}

/// Draws the image (or a dark rect when there is none) at most `size`, and
/// the overlays on it, clipped to it. Returns where the image went.
pub fn show_camera_view(
    ui: &mut Ui,
    texture: Option<TextureId>,
    image_size: [u32; 2],
    overlay: &CameraOverlay<'_>,
    style: &CameraViewStyle,
    size: Vec2,
) -> ImageToScreen {
    let (area, response) = ui.allocate_exact_size(size, Sense::hover());
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Image, true, CAMERA_VIEW_LABEL));
    let t = ImageToScreen::fit(area, image_size);
    let painter = ui.painter_at(t.rect);
    match texture {
        Some(id) => {
            painter.image(id, t.rect, Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0)), Color32::WHITE);
        }
        None => {
            painter.rect_filled(t.rect, 0.0, style.background);
        }
    }
    for [a, b] in overlay.grid {
        painter.line_segment([t.to_screen(*a), t.to_screen(*b)], style.grid);
    }
    for [a, b] in overlay.field_lines {
        painter.line_segment([t.to_screen(*a), t.to_screen(*b)], style.field_lines);
    }
    for p in overlay.points {
        painter.circle_filled(t.to_screen(*p), style.point_radius, style.point);
    }
    if !overlay.note.is_empty() {
        let at = t.rect.min + vec2(6.0, 4.0);
        let font = FontId::proportional(13.0);
        let galley = painter.layout_no_wrap(overlay.note.to_string(), font.clone(), style.note);
        let back = Rect::from_min_size(at - vec2(3.0, 1.0), galley.size() + vec2(6.0, 2.0));
        painter.rect_filled(back, 3.0, Color32::from_black_alpha(160));
        painter.text(at, Align2::LEFT_TOP, overlay.note, font, style.note);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_keeps_the_aspect_and_centres() {
        let t = ImageToScreen::fit(Rect::from_min_size(pos2(10.0, 0.0), vec2(800.0, 300.0)), [640, 480]);
        assert!((t.scale - 300.0 / 480.0).abs() < 1e-6);
        assert!((t.rect.width() - 400.0).abs() < 1e-3 && (t.rect.height() - 300.0).abs() < 1e-3);
        assert!((t.rect.center().x - 410.0).abs() < 1e-3);
        let corner = t.to_screen(Pixel::new(640.0, 480.0));
        assert!((corner - t.rect.max).length() < 1e-3, "{corner:?}");
    }

    #[test]
    fn the_image_is_found_by_label_at_its_fitted_size() {
        use egui_kittest::Harness;
        use egui_kittest::kittest::Queryable;
        let grid = [[Pixel::new(0.0, 240.0), Pixel::new(640.0, 240.0)]];
        let points = [Pixel::new(320.0, 100.0)];
        let overlay = CameraOverlay { grid: &grid, points: &points, note: "frame 1", ..Default::default() };
        let harness = Harness::new_ui(|ui| {
            show_camera_view(ui, None, [640, 480], &overlay, &CameraViewStyle::default(), vec2(320.0, 400.0));
        });
        let node = harness.get_by_label(CAMERA_VIEW_LABEL);
        let r = node.rect();
        // The widget takes the space asked for; the image inside it is 320 × 240.
        assert!((r.width() - 320.0).abs() < 1.0 && (r.height() - 400.0).abs() < 1.0, "{r:?}");
    }
}
