//! A metric plot frame for the tool views: a data rectangle fitted into a
//! widget (optionally with equal scales on both axes), a grid with tick
//! labels, axis titles with units, and a legend below the plot, so that
//! nothing of the frame is drawn over the data.

use egui::{Align2, Color32, FontId, Pos2, Rect, Shape, Stroke, StrokeKind, Ui, pos2, vec2};

/// The data area to show, in data units (x right, y up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotBounds {
    pub min: [f64; 2],
    pub max: [f64; 2],
}

impl PlotBounds {
    /// Nothing yet: the first [`Self::include`] sets it.
    pub const EMPTY: Self = Self { min: [f64::INFINITY; 2], max: [f64::NEG_INFINITY; 2] };

    pub fn include(&mut self, p: [f64; 2]) {
        if p[0].is_finite() && p[1].is_finite() {
            for (i, v) in p.into_iter().enumerate() {
                self.min[i] = self.min[i].min(v);
                self.max[i] = self.max[i].max(v);
            }
        }
    }

    /// Includes a disc's bounding box.
    pub fn include_disc(&mut self, c: [f64; 2], r: f64) {
        self.include([c[0] - r, c[1] - r]);
        self.include([c[0] + r, c[1] + r]);
    }

    /// Grown by `margin` on every side; a fallback extent when empty or flat.
    pub fn padded(mut self, margin: f64) -> Self {
        if !(self.min[0] <= self.max[0] && self.min[1] <= self.max[1]) {
            self = Self { min: [0.0, 0.0], max: [1.0, 1.0] };
        }
        for i in 0..2 {
            let m = margin.max(1e-3);
            self.min[i] -= m;
            self.max[i] += m;
        }
        self
    }

    fn span(&self, i: usize) -> f64 {
        (self.max[i] - self.min[i]).max(1e-9)
    }
}

/// Where data points land in the widget: linear in x and y, y up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotTransform {
    pub bounds: PlotBounds,
    /// The plot area, screen points.
    pub rect: Rect,
}

impl PlotTransform {
    /// Fits `bounds` into `rect`; with `equal_aspect` the bounds grow on
    /// one axis so that a metre is as long across as up.
    pub fn fit(rect: Rect, mut bounds: PlotBounds, equal_aspect: bool) -> Self {
        if equal_aspect {
            let sx = f64::from(rect.width()) / bounds.span(0);
            let sy = f64::from(rect.height()) / bounds.span(1);
            let s = sx.min(sy);
            for (i, size) in [(0, rect.width()), (1, rect.height())] {
                let want = f64::from(size) / s;
                let grow = (want - bounds.span(i)) / 2.0;
                bounds.min[i] -= grow;
                bounds.max[i] += grow;
            }
        }
        Self { bounds, rect }
    }

    fn scale(&self, i: usize) -> f64 {
        let size = if i == 0 { self.rect.width() } else { self.rect.height() };
        f64::from(size) / self.bounds.span(i)
    }

    pub fn to_screen(&self, p: [f64; 2]) -> Pos2 {
        pos2(
            self.rect.left() + ((p[0] - self.bounds.min[0]) * self.scale(0)) as f32,
            self.rect.bottom() - ((p[1] - self.bounds.min[1]) * self.scale(1)) as f32,
        )
    }

    pub fn to_data(&self, p: Pos2) -> [f64; 2] {
        [
            self.bounds.min[0] + f64::from(p.x - self.rect.left()) / self.scale(0),
            self.bounds.min[1] + f64::from(self.rect.bottom() - p.y) / self.scale(1),
        ]
    }

    /// A length along x in screen points.
    pub fn len_to_screen(&self, d: f64) -> f32 {
        (d * self.scale(0)) as f32
    }
}

/// A tick spacing of 1, 2 or 5 times a power of ten giving about `target` ticks over `span`.
pub fn nice_step(span: f64, target: f64) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let raw = span / target.max(1.0);
    let power = 10f64.powf(raw.log10().floor());
    // The nearest of them on a log scale.
    let off = |s: f64| (s / raw).ln().abs();
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * power).min_by(|a, b| off(*a).total_cmp(&off(*b))).unwrap_or(power)
}

/// How a legend entry's symbol is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LegendSymbol {
    Line(Stroke),
    Dashed(Stroke),
    Dot(Color32),
    Ring(Stroke),
    Fill(Color32),
}

#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    pub symbol: LegendSymbol,
    pub label: String,
}

impl LegendEntry {
    pub fn new(symbol: LegendSymbol, label: impl Into<String>) -> Self {
        Self { symbol, label: label.into() }
    }
}

/// The axes' titles, units included, and the legend.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotFrame {
    pub x_label: String,
    pub y_label: String,
    pub equal_aspect: bool,
    pub legend: Vec<LegendEntry>,
    /// Fill of the plot area.
    pub background: Color32,
    pub grid: Color32,
}

const TICK_FONT: f32 = 11.0;
const LEGEND_FONT: f32 = 12.0;
const LEFT_MARGIN: f32 = 52.0;
const BOTTOM_AXIS: f32 = 34.0;
const OUTER_MARGIN: f32 = 8.0;
const LEGEND_ROW: f32 = 18.0;
const LEGEND_SYMBOL: f32 = 22.0;
const LEGEND_GAP: f32 = 16.0;
/// About this many grid lines along x, and along the shorter axis with equal scales.
const TICKS: f64 = 8.0;
const SHORT_AXIS_TICKS: f64 = 4.0;
/// Legend text, on the plot's background colour.
const LEGEND_TEXT: Color32 = Color32::from_gray(20);

impl PlotFrame {
    pub fn new(x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            x_label: x_label.into(),
            y_label: y_label.into(),
            equal_aspect: false,
            legend: Vec::new(),
            background: Color32::from_gray(248),
            grid: Color32::from_gray(215),
        }
    }

    /// Lays the legend out in rows across `width`: per row, the entries' x offsets.
    fn legend_rows(&self, ui: &Ui, width: f32) -> Vec<Vec<(f32, usize)>> {
        let font = FontId::proportional(LEGEND_FONT);
        let mut rows: Vec<Vec<(f32, usize)>> = Vec::new();
        let mut x = f32::INFINITY;
        for (i, e) in self.legend.iter().enumerate() {
            let w = LEGEND_SYMBOL
                + 4.0
                + ui.painter().layout_no_wrap(e.label.clone(), font.clone(), Color32::WHITE).size().x
                + LEGEND_GAP;
            if x + w > width {
                rows.push(Vec::new());
                x = 0.0;
            }
            if let Some(row) = rows.last_mut() {
                row.push((x, i));
            }
            x += w;
        }
        rows
    }

    /// Draws the frame in `rect` around `bounds` and returns where data goes;
    /// the caller then paints the data with the transform, clipped to its rect.
    pub fn draw(&self, ui: &Ui, rect: Rect, bounds: PlotBounds) -> PlotTransform {
        let painter = ui.painter_at(rect);
        let text = ui.visuals().text_color();
        let rows = self.legend_rows(ui, rect.width() - LEFT_MARGIN - OUTER_MARGIN);
        let legend_h = rows.len() as f32 * LEGEND_ROW;
        let area = Rect::from_min_max(
            pos2(rect.left() + LEFT_MARGIN, rect.top() + OUTER_MARGIN),
            pos2(rect.right() - OUTER_MARGIN, rect.bottom() - BOTTOM_AXIS - legend_h - OUTER_MARGIN),
        );
        let area = if area.is_positive() { area } else { Rect::from_min_size(area.min, vec2(1.0, 1.0)) };
        let t = PlotTransform::fit(area, bounds, self.equal_aspect);
        painter.rect_filled(area, 0.0, self.background);
        let tick_font = FontId::proportional(TICK_FONT);
        let shorter = t.bounds.span(0).min(t.bounds.span(1));
        // One step on both axes with equal scales, so the grid is square;
        // taken from the shorter axis so that it has labels too.
        let shared = nice_step(shorter, SHORT_AXIS_TICKS);
        for axis in 0..2 {
            let span = t.bounds.span(axis);
            let step = if self.equal_aspect { shared } else { nice_step(span, if axis == 0 { TICKS } else { 5.0 }) };
            let first = (t.bounds.min[axis] / step).ceil() as i64;
            let last = (t.bounds.max[axis] / step).floor() as i64;
            if last - first > 200 {
                continue;
            }
            for k in first..=last {
                let v = k as f64 * step;
                let label = format_tick(v, step);
                if axis == 0 {
                    let x = t.to_screen([v, t.bounds.min[1]]).x;
                    painter.line_segment([pos2(x, area.top()), pos2(x, area.bottom())], Stroke::new(1.0, self.grid));
                    painter.text(pos2(x, area.bottom() + 3.0), Align2::CENTER_TOP, label, tick_font.clone(), text);
                } else {
                    let y = t.to_screen([t.bounds.min[0], v]).y;
                    painter.line_segment([pos2(area.left(), y), pos2(area.right(), y)], Stroke::new(1.0, self.grid));
                    painter.text(pos2(area.left() - 4.0, y), Align2::RIGHT_CENTER, label, tick_font.clone(), text);
                }
            }
        }
        painter.rect_stroke(area, 0.0, Stroke::new(1.0, Color32::from_gray(120)), StrokeKind::Inside);
        let title = FontId::proportional(LEGEND_FONT);
        painter.text(
            pos2(area.center().x, area.bottom() + 17.0),
            Align2::CENTER_TOP,
            &self.x_label,
            title.clone(),
            text,
        );
        // The y title runs up the left margin.
        let galley = painter.layout_no_wrap(self.y_label.clone(), title.clone(), text);
        let at = pos2(rect.left() + 2.0, area.center().y + galley.size().x / 2.0);
        painter.add(egui::epaint::TextShape::new(at, galley, text).with_angle(-std::f32::consts::FRAC_PI_2));
        let legend_top = area.bottom() + BOTTOM_AXIS + OUTER_MARGIN / 2.0;
        if !rows.is_empty() {
            // On the plot's colour, so that the symbols look as they do in the plot.
            let r = Rect::from_min_size(pos2(area.left(), legend_top), vec2(area.width(), legend_h));
            painter.rect_filled(r, 2.0, self.background);
        }
        for (r, row) in rows.iter().enumerate() {
            let y = legend_top + r as f32 * LEGEND_ROW + LEGEND_ROW / 2.0;
            for &(x, i) in row {
                let e = &self.legend[i];
                let x0 = area.left() + x;
                let sym = Rect::from_min_max(pos2(x0, y - 5.0), pos2(x0 + LEGEND_SYMBOL, y + 5.0));
                draw_symbol(&painter, sym, e.symbol);
                painter.text(pos2(sym.right() + 4.0, y), Align2::LEFT_CENTER, &e.label, title.clone(), LEGEND_TEXT);
            }
        }
        t
    }
}

fn draw_symbol(painter: &egui::Painter, r: Rect, s: LegendSymbol) {
    let (a, b) = (pos2(r.left(), r.center().y), pos2(r.right(), r.center().y));
    match s {
        LegendSymbol::Line(stroke) => {
            painter.line_segment([a, b], stroke);
        }
        LegendSymbol::Dashed(stroke) => {
            painter.extend(Shape::dashed_line(&[a, b], stroke, 5.0, 3.0));
        }
        LegendSymbol::Dot(c) => {
            painter.circle_filled(r.center(), 3.5, c);
        }
        LegendSymbol::Ring(stroke) => {
            painter.circle_stroke(r.center(), 5.0, stroke);
        }
        LegendSymbol::Fill(c) => {
            painter.rect_filled(r, 2.0, c);
        }
    }
}

/// A tick value with as many decimals as its step needs.
fn format_tick(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 { 0 } else { (-step.log10()).ceil() as usize };
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    format!("{v:.decimals$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps_are_1_2_5() {
        assert_eq!(nice_step(12.0, 8.0), 2.0);
        assert_eq!(nice_step(2.2, 5.0), 0.5);
        assert_eq!(nice_step(100.0, 10.0), 10.0);
        assert_eq!(nice_step(0.0, 5.0), 1.0);
        assert_eq!(nice_step(8.7, 4.0), 2.0);
    }

    #[test]
    fn transform_round_trips_and_y_is_up() {
        let rect = Rect::from_min_size(pos2(10.0, 20.0), vec2(400.0, 200.0));
        let b = PlotBounds { min: [-6.0, -3.0], max: [6.0, 3.0] };
        let t = PlotTransform::fit(rect, b, false);
        let p = t.to_screen([1.5, 2.0]);
        let back = t.to_data(p);
        assert!((back[0] - 1.5).abs() < 1e-4 && (back[1] - 2.0).abs() < 1e-4);
        assert!(t.to_screen([0.0, 1.0]).y < t.to_screen([0.0, 0.0]).y);
        assert_eq!(t.to_screen([-6.0, -3.0]), rect.left_bottom());
    }

    #[test]
    fn equal_aspect_keeps_metres_square_and_everything_inside() {
        let rect = Rect::from_min_size(Pos2::ZERO, vec2(400.0, 400.0));
        let b = PlotBounds { min: [-6.0, -1.0], max: [6.0, 1.0] };
        let t = PlotTransform::fit(rect, b, true);
        let dx = t.to_screen([1.0, 0.0]).x - t.to_screen([0.0, 0.0]).x;
        let dy = t.to_screen([0.0, 0.0]).y - t.to_screen([0.0, 1.0]).y;
        assert!((dx - dy).abs() < 1e-3, "{dx} {dy}");
        for p in [[-6.0, -1.0], [6.0, 1.0]] {
            assert!(rect.expand(0.01).contains(t.to_screen(p)));
        }
    }

    #[test]
    fn bounds_grow_around_their_points() {
        let mut b = PlotBounds::EMPTY;
        b.include([1.0, 2.0]);
        b.include_disc([3.0, 0.0], 0.5);
        b.include([f64::NAN, 9.0]);
        assert_eq!(b, PlotBounds { min: [1.0, -0.5], max: [3.5, 2.0] });
        assert_eq!(PlotBounds::EMPTY.padded(1.0), PlotBounds { min: [-1.0, -1.0], max: [2.0, 2.0] });
    }

    #[test]
    fn ticks_show_the_decimals_of_their_step() {
        assert_eq!(format_tick(1.5, 0.5), "1.5");
        assert_eq!(format_tick(4.0, 2.0), "4");
        assert_eq!(format_tick(-1e-17, 0.2), "0.0");
    }
}
