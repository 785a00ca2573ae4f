//! The lob analyzer's views (thesis §6.1.4, figs. 6.7 and 6.8): one laser
//! scan of a kick — background points green, moving points black, their
//! clusters, the estimated ball centres red, the laser blue — and the
//! parabolas fitted to every kick, labelled pNN-X. Pure drawing: the caller
//! gives points in the kick plane (x along the kick, y up, m, origin at the
//! kicking robot's centre on the ground).

use crate::plot_frame::{LegendEntry, LegendSymbol, PlotBounds, PlotFrame};
use egui::{Align2, Color32, FontId, Rect, Sense, Shape, Stroke, Ui, Vec2 as ScreenVec};

pub const LOB_SCAN_LABEL: &str = "Laser scan";
pub const LOB_PARABOLAS_LABEL: &str = "Fitted parabolas";

/// A point of the kick plane, m.
pub type PlanePoint = [f64; 2];

/// One cluster of moving points.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanCluster {
    pub points: Vec<PlanePoint>,
    /// Taken for the ball.
    pub ball: bool,
}

/// One scan as the analyzer saw it.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ScanScene {
    pub background: Vec<PlanePoint>,
    pub clusters: Vec<ScanCluster>,
    /// The ball centres estimated up to this scan.
    pub centres: Vec<PlanePoint>,
    /// This scan's estimated centre.
    pub centre: Option<PlanePoint>,
    pub ball_radius: f64,
    pub laser: PlanePoint,
    /// The kick's fitted parabola of the ball's centre.
    pub fit: Vec<PlanePoint>,
    /// The static scene (floor, wall, robot body) as segments.
    pub scene: Vec<[PlanePoint; 2]>,
    /// Written in the top left corner of the plot.
    pub note: String,
}

/// One fitted parabola with its label.
#[derive(Clone, Debug, PartialEq)]
pub struct LabelledCurve {
    pub label: String,
    pub points: Vec<PlanePoint>,
}

pub const BACKGROUND: Color32 = Color32::from_rgb(30, 160, 50);
pub const MOVING: Color32 = Color32::BLACK;
pub const CENTRE: Color32 = Color32::from_rgb(220, 20, 20);
pub const LASER: Color32 = Color32::from_rgb(20, 60, 230);
const SCENE: Color32 = Color32::from_gray(185);
const FIT: Color32 = Color32::from_rgb(230, 120, 20);

/// Ten distinguishable colours for the parabolas.
const CURVES: [Color32; 10] = [
    Color32::from_rgb(31, 119, 180),
    Color32::from_rgb(255, 127, 14),
    Color32::from_rgb(44, 160, 44),
    Color32::from_rgb(214, 39, 40),
    Color32::from_rgb(148, 103, 189),
    Color32::from_rgb(140, 86, 75),
    Color32::from_rgb(227, 119, 194),
    Color32::from_rgb(127, 127, 127),
    Color32::from_rgb(188, 189, 34),
    Color32::from_rgb(23, 190, 207),
];

/// Draws one scan at `size` (fig. 6.7), equal scales on both axes.
pub fn show_scan(ui: &mut Ui, scan: &ScanScene, size: ScreenVec) -> Rect {
    let (rect, response) = ui.allocate_exact_size(size, Sense::hover());
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, LOB_SCAN_LABEL));
    let mut b = PlotBounds::EMPTY;
    for p in scan.background.iter().chain(scan.clusters.iter().flat_map(|c| &c.points)).chain(&scan.fit) {
        b.include(*p);
    }
    b.include(scan.laser);
    b.include([b.min[0], 0.0]);
    let mut frame = PlotFrame::new("distance along the kick (m)", "height (m)");
    frame.equal_aspect = true;
    frame.legend = vec![
        LegendEntry::new(LegendSymbol::Dot(BACKGROUND), "background"),
        LegendEntry::new(LegendSymbol::Dot(MOVING), "moving points (cluster boxed)"),
        LegendEntry::new(LegendSymbol::Dot(CENTRE), "estimated ball centres"),
        LegendEntry::new(LegendSymbol::Ring(Stroke::new(1.5, CENTRE)), "ball in this scan"),
        LegendEntry::new(LegendSymbol::Line(Stroke::new(1.5, FIT)), "fitted parabola"),
        LegendEntry::new(LegendSymbol::Dot(LASER), "laser"),
        LegendEntry::new(LegendSymbol::Line(Stroke::new(2.0, SCENE)), "scene (floor, wall, robot)"),
    ];
    let t = frame.draw(ui, rect, b.padded(0.25));
    let painter = ui.painter_at(t.rect);
    for [a, b] in &scan.scene {
        painter.line_segment([t.to_screen(*a), t.to_screen(*b)], Stroke::new(2.0, SCENE));
    }
    if scan.fit.len() >= 2 {
        painter.add(Shape::line(scan.fit.iter().map(|&p| t.to_screen(p)).collect(), Stroke::new(1.5, FIT)));
    }
    for &p in &scan.background {
        painter.circle_filled(t.to_screen(p), 1.5, BACKGROUND);
    }
    for c in &scan.clusters {
        let mut bb = Rect::NOTHING;
        for &p in &c.points {
            let s = t.to_screen(p);
            painter.circle_filled(s, 2.0, MOVING);
            bb.extend_with(s);
        }
        let stroke = Stroke::new(1.0, if c.ball { MOVING } else { Color32::from_gray(110) });
        painter.rect_stroke(bb.expand(4.0), 1.0, stroke, egui::StrokeKind::Outside);
    }
    for &p in &scan.centres {
        painter.circle_filled(t.to_screen(p), 2.0, CENTRE);
    }
    if let Some(c) = scan.centre {
        let s = t.to_screen(c);
        painter.circle_filled(s, 3.5, CENTRE);
        painter.circle_stroke(s, t.len_to_screen(scan.ball_radius).max(3.0), Stroke::new(1.5, CENTRE));
    }
    painter.circle_filled(t.to_screen(scan.laser), 5.0, LASER);
    painter.text(
        t.rect.left_top() + egui::vec2(6.0, 4.0),
        Align2::LEFT_TOP,
        &scan.note,
        FontId::proportional(12.0),
        Color32::from_gray(20),
    );
    rect
}

/// Draws every fitted parabola (fig. 6.8), each labelled in the legend.
pub fn show_parabolas(ui: &mut Ui, curves: &[LabelledCurve], size: ScreenVec) -> Rect {
    let (rect, response) = ui.allocate_exact_size(size, Sense::hover());
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, LOB_PARABOLAS_LABEL));
    let mut b = PlotBounds::EMPTY;
    b.include([0.0, 0.0]);
    for p in curves.iter().flat_map(|c| &c.points) {
        b.include(*p);
    }
    let mut frame = PlotFrame::new("distance along the kick (m)", "ball centre height (m)");
    frame.legend = curves
        .iter()
        .enumerate()
        .map(|(i, c)| LegendEntry::new(LegendSymbol::Line(Stroke::new(2.0, CURVES[i % CURVES.len()])), &c.label))
        .collect();
    let t = frame.draw(ui, rect, b.padded(0.1));
    let painter = ui.painter_at(t.rect);
    for (i, c) in curves.iter().enumerate() {
        let pts = c.points.iter().map(|&p| t.to_screen(p)).collect();
        painter.add(Shape::line(pts, Stroke::new(2.0, CURVES[i % CURVES.len()])));
    }
    rect
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable;

    #[test]
    fn both_views_are_found_by_label() {
        let scan = ScanScene {
            background: vec![[0.0, 0.0], [5.0, 0.0]],
            clusters: vec![ScanCluster { points: vec![[2.0, 1.0], [2.05, 1.02]], ball: true }],
            centre: Some([2.1, 1.05]),
            ball_radius: 0.11,
            laser: [-1.0, 2.0],
            ..Default::default()
        };
        let curves = vec![LabelledCurve { label: "p20-1".into(), points: vec![[0.0, 0.1], [1.0, 0.5], [2.0, 0.1]] }];
        let mut harness = Harness::new_ui(|ui| {
            show_scan(ui, &scan, egui::vec2(600.0, 250.0));
            show_parabolas(ui, &curves, egui::vec2(600.0, 250.0));
        });
        harness.run();
        harness.get_by_label(LOB_SCAN_LABEL);
        harness.get_by_label(LOB_PARABOLAS_LABEL);
    }
}
