//! The world↔screen mapping of the field view, and the zoom and pan that the
//! user controls. Field frame: metres, y to the left; screen: points, y down.

use egui::{Pos2, Rect};
use touchline_agent::frames::{Field, Point2, Vec2};

/// Smallest and largest zoom relative to fit-to-rect.
pub const MIN_ZOOM: f32 = 0.5;
pub const MAX_ZOOM: f32 = 20.0;

/// A uniform scale and a flip of y: `centre` (field) appears at `screen_centre`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldToScreen {
    screen_centre: Pos2,
    centre: Point2<Field>,
    /// Screen points per metre.
    scale: f32,
}

impl FieldToScreen {
    pub fn new(screen_centre: Pos2, centre: Point2<Field>, scale: f32) -> Self {
        Self { screen_centre, centre, scale }
    }

    /// Fits a field area of `half_extent` (half length, half width, metres)
    /// into `rect`, then applies the user's zoom and pan from `view`.
    pub fn fit(rect: Rect, half_extent: (f64, f64), view: &FieldViewState) -> Self {
        let sx = rect.width() / (2.0 * half_extent.0 as f32);
        let sy = rect.height() / (2.0 * half_extent.1 as f32);
        // A degenerate rect (first frame, collapsed panel) must not give a zero scale.
        let fit = sx.min(sy).max(f32::EPSILON);
        Self::new(rect.center(), view.centre, fit * view.zoom)
    }

    pub fn scale(&self) -> f32 {
        self.scale
    }

    pub fn to_screen(&self, p: Point2<Field>) -> Pos2 {
        let d = self.vec_to_screen(p - self.centre);
        self.screen_centre + d
    }

    pub fn to_field(&self, p: Pos2) -> Point2<Field> {
        let d = p - self.screen_centre;
        self.centre + Vec2::new(f64::from(d.x / self.scale), f64::from(-d.y / self.scale))
    }

    /// A field displacement (metres) as a screen displacement (points).
    pub fn vec_to_screen(&self, v: Vec2<Field>) -> egui::Vec2 {
        egui::vec2(v.x as f32 * self.scale, -(v.y as f32) * self.scale)
    }

    /// A field length in screen points.
    pub fn len_to_screen(&self, metres: f64) -> f32 {
        metres as f32 * self.scale
    }
}

/// What the user did to the view: zoom relative to fit-to-rect, and the field
/// point at the centre of the widget.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldViewState {
    pub zoom: f32,
    pub centre: Point2<Field>,
}

impl Default for FieldViewState {
    fn default() -> Self {
        Self { zoom: 1.0, centre: Point2::origin() }
    }
}

impl FieldViewState {
    pub fn reset(&mut self) {
        *self = Self::default();
    }

    /// Multiplies the zoom by `factor` (clamped to [`MIN_ZOOM`]..[`MAX_ZOOM`])
    /// keeping the field point under `anchor` where it is on screen, as maps do.
    pub fn zoom_about(&mut self, current: &FieldToScreen, anchor: Pos2, factor: f32) {
        let zoom = (self.zoom * factor).clamp(MIN_ZOOM, MAX_ZOOM);
        let applied = zoom / self.zoom;
        let under = current.to_field(anchor);
        let scale = current.scale * applied;
        let d = anchor - current.screen_centre;
        self.centre = under - Vec2::new(f64::from(d.x / scale), f64::from(-d.y / scale));
        self.zoom = zoom;
    }

    /// Moves the view so that the field follows a drag of `screen_delta`.
    pub fn pan_by(&mut self, current: &FieldToScreen, screen_delta: egui::Vec2) {
        let scale = current.scale;
        self.centre = self.centre - Vec2::new(f64::from(screen_delta.x / scale), f64::from(-screen_delta.y / scale));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::pos2;

    fn close(a: Pos2, b: Pos2) -> bool {
        (a - b).length() < 1e-3
    }

    #[test]
    fn field_to_screen_round_trips() {
        let t = FieldToScreen::new(pos2(400.0, 300.0), Point2::new(1.5, -2.0), 37.0);
        for (x, y) in [(0.0, 0.0), (9.0, 6.0), (-10.0, 7.0), (3.25, -4.5)] {
            let p = Point2::<Field>::new(x, y);
            let back = t.to_field(t.to_screen(p));
            assert!(back.distance(p) < 1e-4, "{p:?} came back as {back:?}");
        }
    }

    #[test]
    fn field_y_up_is_screen_y_down() {
        let t = FieldToScreen::new(pos2(100.0, 100.0), Point2::origin(), 10.0);
        assert!(close(t.to_screen(Point2::new(0.0, 1.0)), pos2(100.0, 90.0)));
        assert!(close(t.to_screen(Point2::new(1.0, 0.0)), pos2(110.0, 100.0)));
        assert_eq!(t.vec_to_screen(Vec2::new(0.0, 2.0)), egui::vec2(0.0, -20.0));
    }

    #[test]
    fn fit_shows_the_whole_extent_centred() {
        let rect = Rect::from_min_size(pos2(10.0, 20.0), egui::vec2(400.0, 400.0));
        let t = FieldToScreen::fit(rect, (10.0, 7.0), &FieldViewState::default());
        // Length is the limiting side: 20 m across 400 points.
        assert_eq!(t.scale(), 20.0);
        assert!(close(t.to_screen(Point2::origin()), rect.center()));
        assert!(close(t.to_screen(Point2::new(-10.0, 0.0)), pos2(rect.left(), rect.center().y)));
        assert!(rect.contains(t.to_screen(Point2::new(10.0, 7.0))));
    }

    #[test]
    fn zoom_keeps_the_point_under_the_pointer() {
        let rect = Rect::from_min_size(Pos2::ZERO, egui::vec2(800.0, 600.0));
        let mut view = FieldViewState::default();
        let before = FieldToScreen::fit(rect, (10.0, 7.0), &view);
        let anchor = pos2(650.0, 120.0);
        let under = before.to_field(anchor);
        view.zoom_about(&before, anchor, 2.5);
        let after = FieldToScreen::fit(rect, (10.0, 7.0), &view);
        assert!((after.scale() - before.scale() * 2.5).abs() < 1e-3);
        assert!(close(after.to_screen(under), anchor));
    }

    #[test]
    fn zoom_is_clamped_and_reset_restores_fit() {
        let rect = Rect::from_min_size(Pos2::ZERO, egui::vec2(800.0, 600.0));
        let mut view = FieldViewState::default();
        let t = FieldToScreen::fit(rect, (10.0, 7.0), &view);
        view.zoom_about(&t, rect.center(), 1000.0);
        assert_eq!(view.zoom, MAX_ZOOM);
        view.reset();
        assert_eq!(view, FieldViewState::default());
    }

    #[test]
    fn drag_moves_the_field_with_the_pointer() {
        let rect = Rect::from_min_size(Pos2::ZERO, egui::vec2(800.0, 600.0));
        let mut view = FieldViewState::default();
        let before = FieldToScreen::fit(rect, (10.0, 7.0), &view);
        let p = Point2::new(2.0, 3.0);
        let delta = egui::vec2(-30.0, 45.0);
        view.pan_by(&before, delta);
        let after = FieldToScreen::fit(rect, (10.0, 7.0), &view);
        assert!(close(after.to_screen(p), before.to_screen(p) + delta));
    }
}
