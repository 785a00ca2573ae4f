//! The sonar lab's canvas (thesis §4.6.2.1, figs. 4.51–4.53): start and
//! goal, the obstacles, each run's path, the obstacles' paths, the robot and
//! obstacle outlines at the closest approach and, at a chosen time step, the
//! sonar's sections. Pure drawing of the data it is given; the response and
//! transform let the caller turn clicks into field points.

use crate::plot_frame::{LegendEntry, LegendSymbol, PlotBounds, PlotFrame, PlotTransform};
use egui::epaint::{Mesh, Vertex, WHITE_UV};
use egui::{Align2, Color32, FontId, Pos2, Response, Sense, Shape, Stroke, Ui, Vec2 as ScreenVec};
use touchline_agent::frames::{Field, Point2, Vec2};

/// Accessible label of the canvas, for tests.
pub const SONAR_VIEW_LABEL: &str = "Sonar lab canvas";

/// An obstacle as placed: centre at time 0 and cruise velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SonarObstacle {
    pub centre: Point2<Field>,
    pub radius: f64,
    pub velocity: Vec2<Field>,
}

/// One run's path; `hit` runs are drawn dashed.
#[derive(Clone, Copy, Debug)]
pub struct SonarRunPath<'a> {
    pub path: &'a [Point2<Field>],
    pub hit: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SectionState {
    Free,
    Occupied,
    /// The section the sonar sent the robot along.
    Chosen,
}

/// One sonar section's outline in the field frame.
#[derive(Clone, Debug, PartialEq)]
pub struct SonarSection {
    pub outline: Vec<Point2<Field>>,
    pub state: SectionState,
}

/// The robot and the obstacles at one instant, with the sonar's sections.
#[derive(Clone, Debug, PartialEq)]
pub struct SonarMoment {
    pub robot: Point2<Field>,
    pub obstacles: Vec<(Point2<Field>, f64)>,
    pub sections: Vec<SonarSection>,
    /// Written beside the robot ("0.36 m", "t = 1.20 s").
    pub note: String,
}

/// Everything the canvas draws.
#[derive(Clone, Debug)]
pub struct SonarScene<'a> {
    pub start: Point2<Field>,
    pub goal: Point2<Field>,
    pub robot_radius: f64,
    pub obstacles: Vec<SonarObstacle>,
    pub runs: Vec<SonarRunPath<'a>>,
    /// The run drawn bold, whose outlines are shown.
    pub selected: Option<usize>,
    pub obstacle_paths: Vec<&'a [Point2<Field>]>,
    pub closest: Option<SonarMoment>,
    pub step: Option<SonarMoment>,
    /// A moving obstacle being dragged out: from, to.
    pub drag: Option<(Point2<Field>, Point2<Field>)>,
    /// Always shown, so that there is room to place obstacles, m.
    pub min_extent: (f64, f64),
}

/// Colours of the canvas.
#[derive(Clone, Debug)]
pub struct SonarStyle {
    pub runs: [Color32; 8],
    pub obstacle: Color32,
    pub obstacle_path: Color32,
    pub robot: Color32,
    pub closest_obstacle: Color32,
    pub start: Color32,
    pub goal: Color32,
    pub section_free: Color32,
    pub section_occupied: Color32,
    pub section_chosen: Color32,
    pub text: Color32,
}

impl Default for SonarStyle {
    fn default() -> Self {
        Self {
            runs: [
                Color32::from_rgb(31, 119, 180),
                Color32::from_rgb(255, 127, 14),
                Color32::from_rgb(44, 160, 44),
                Color32::from_rgb(148, 103, 189),
                Color32::from_rgb(140, 86, 75),
                Color32::from_rgb(227, 119, 194),
                Color32::from_rgb(23, 190, 207),
                Color32::from_rgb(188, 189, 34),
            ],
            obstacle: Color32::from_gray(70),
            obstacle_path: Color32::from_gray(130),
            robot: Color32::from_rgb(20, 60, 200),
            closest_obstacle: Color32::from_rgb(210, 30, 30),
            start: Color32::from_rgb(0, 140, 60),
            goal: Color32::from_rgb(200, 0, 120),
            section_free: Color32::from_rgba_unmultiplied(90, 90, 90, 150),
            section_occupied: Color32::from_rgba_unmultiplied(230, 60, 40, 60),
            section_chosen: Color32::from_rgba_unmultiplied(40, 170, 60, 110),
            text: Color32::from_gray(20),
        }
    }
}

/// What the canvas gives back: its response, and where field points are.
pub struct SonarViewResponse {
    pub response: Response,
    pub transform: PlotTransform,
}

impl SonarViewResponse {
    /// The field point under the pointer, if it is over the canvas.
    pub fn hover_field(&self) -> Option<Point2<Field>> {
        let p = self.response.hover_pos().filter(|p| self.transform.rect.contains(*p))?;
        let d = self.transform.to_data(p);
        Some(Point2::new(d[0], d[1]))
    }

    pub fn to_field(&self, p: Pos2) -> Point2<Field> {
        let d = self.transform.to_data(p);
        Point2::new(d[0], d[1])
    }
}

pub struct SonarView<'a> {
    scene: &'a SonarScene<'a>,
    style: SonarStyle,
}

fn xy(p: Point2<Field>) -> [f64; 2] {
    [p.x, p.y]
}

impl<'a> SonarView<'a> {
    pub fn new(scene: &'a SonarScene<'a>) -> Self {
        Self { scene, style: SonarStyle::default() }
    }

    fn bounds(&self) -> PlotBounds {
        let s = self.scene;
        let mut b = PlotBounds::EMPTY;
        let (hx, hy) = s.min_extent;
        let mid = s.start.lerp(s.goal, 0.5);
        b.include([mid.x - hx, mid.y - hy]);
        b.include([mid.x + hx, mid.y + hy]);
        for p in [s.start, s.goal] {
            b.include_disc(xy(p), s.robot_radius);
        }
        for o in &s.obstacles {
            b.include_disc(xy(o.centre), o.radius);
        }
        for p in s.runs.iter().flat_map(|r| r.path).chain(s.obstacle_paths.iter().flat_map(|p| p.iter())) {
            b.include(xy(*p));
        }
        b.padded(0.5)
    }

    fn legend(&self) -> Vec<LegendEntry> {
        let st = &self.style;
        let s = self.scene;
        let mut l = vec![
            LegendEntry::new(LegendSymbol::Dot(st.start), "start"),
            LegendEntry::new(LegendSymbol::Ring(Stroke::new(2.0, st.goal)), "goal"),
            LegendEntry::new(LegendSymbol::Fill(st.obstacle), "obstacle at t = 0"),
        ];
        if !s.runs.is_empty() {
            l.push(LegendEntry::new(LegendSymbol::Line(Stroke::new(2.5, st.runs[0])), "robot path (one colour a run)"));
            l.push(LegendEntry::new(LegendSymbol::Dashed(Stroke::new(2.0, st.runs[0])), "run with a hit"));
        }
        if s.obstacle_paths.iter().any(|p| p.first() != p.last()) {
            l.push(LegendEntry::new(LegendSymbol::Dashed(Stroke::new(1.5, st.obstacle_path)), "obstacle path"));
        }
        if s.closest.is_some() {
            l.push(LegendEntry::new(LegendSymbol::Ring(Stroke::new(2.0, st.robot)), "robot at closest approach"));
            l.push(LegendEntry::new(
                LegendSymbol::Ring(Stroke::new(2.0, st.closest_obstacle)),
                "obstacle at closest approach",
            ));
        }
        if s.step.as_ref().is_some_and(|m| !m.sections.is_empty()) {
            l.push(LegendEntry::new(LegendSymbol::Line(Stroke::new(1.0, st.section_free)), "free section"));
            l.push(LegendEntry::new(LegendSymbol::Fill(st.section_occupied), "occupied section"));
            l.push(LegendEntry::new(LegendSymbol::Fill(st.section_chosen), "chosen section"));
        }
        l
    }

    /// Draws the canvas filling `size` and senses clicks and drags on it.
    pub fn show(self, ui: &mut Ui, size: ScreenVec) -> SonarViewResponse {
        let (rect, response) = ui.allocate_exact_size(size, Sense::click_and_drag());
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, SONAR_VIEW_LABEL));
        let mut frame = PlotFrame::new("x (m)", "y (m)");
        frame.equal_aspect = true;
        frame.legend = self.legend();
        let t = frame.draw(ui, rect, self.bounds());
        let painter = ui.painter_at(t.rect);
        self.paint(&painter, &t);
        SonarViewResponse { response, transform: t }
    }

    fn paint(&self, painter: &egui::Painter, t: &PlotTransform) {
        let s = self.scene;
        let st = &self.style;
        let at = |p: Point2<Field>| t.to_screen(xy(p));
        let r_px = |r: f64| t.len_to_screen(r).max(2.0);
        if let Some(m) = &s.step {
            for sec in m.sections.iter().filter(|x| x.state == SectionState::Free) {
                painter.add(Shape::closed_line(
                    sec.outline.iter().map(|&p| at(p)).collect(),
                    Stroke::new(1.0, st.section_free),
                ));
            }
            for sec in m.sections.iter().filter(|x| x.state != SectionState::Free) {
                let colour = if sec.state == SectionState::Chosen { st.section_chosen } else { st.section_occupied };
                painter.add(fan(sec.outline.iter().map(|&p| at(p)).collect(), colour));
            }
        }
        for path in &s.obstacle_paths {
            let pts: Vec<Pos2> = path.iter().map(|&p| at(p)).collect();
            painter.extend(Shape::dashed_line(&pts, Stroke::new(1.5, st.obstacle_path), 6.0, 4.0));
        }
        for o in &s.obstacles {
            painter.circle_filled(at(o.centre), r_px(o.radius), st.obstacle);
            if o.velocity.norm() > 0.0 {
                arrow(painter, at(o.centre), at(o.centre + o.velocity * 0.5), Stroke::new(2.0, st.obstacle));
            }
        }
        for (i, run) in s.runs.iter().enumerate() {
            let colour = st.runs[i % st.runs.len()];
            let width = if s.selected == Some(i) { 3.0 } else { 1.5 };
            let pts: Vec<Pos2> = run.path.iter().map(|&p| at(p)).collect();
            if run.hit {
                painter.extend(Shape::dashed_line(&pts, Stroke::new(width, colour), 7.0, 4.0));
            } else {
                painter.add(Shape::line(pts, Stroke::new(width, colour)));
            }
        }
        let font = FontId::proportional(12.0);
        for (m, fill) in [(&s.closest, false), (&s.step, true)] {
            let Some(m) = m else { continue };
            for &(c, r) in &m.obstacles {
                painter.circle_stroke(at(c), r_px(r), Stroke::new(2.0, st.closest_obstacle));
            }
            let robot = at(m.robot);
            if fill {
                painter.circle_filled(robot, r_px(s.robot_radius), st.robot.gamma_multiply(0.35));
            }
            painter.circle_stroke(robot, r_px(s.robot_radius), Stroke::new(2.0, st.robot));
            let offset = egui::vec2(r_px(s.robot_radius) + 3.0, -r_px(s.robot_radius) - 3.0);
            painter.text(robot + offset, Align2::LEFT_BOTTOM, &m.note, font.clone(), st.text);
        }
        painter.circle_filled(at(s.start), 5.0, st.start);
        painter.text(at(s.start) + egui::vec2(0.0, 8.0), Align2::CENTER_TOP, "start", font.clone(), st.start);
        painter.circle_stroke(at(s.goal), r_px(s.robot_radius), Stroke::new(2.0, st.goal));
        painter.text(
            at(s.goal) + egui::vec2(0.0, r_px(s.robot_radius) + 2.0),
            Align2::CENTER_TOP,
            "goal",
            font,
            st.goal,
        );
        if let Some((a, b)) = s.drag {
            painter.circle_stroke(at(a), r_px(0.25), Stroke::new(1.5, st.obstacle));
            arrow(painter, at(a), at(b), Stroke::new(2.0, st.obstacle));
        }
    }
}

/// A filled polygon, star-shaped about its centroid, without seams.
fn fan(points: Vec<Pos2>, colour: Color32) -> Shape {
    let n = points.len();
    if n < 3 {
        return Shape::Noop;
    }
    let c = points.iter().fold(egui::Vec2::ZERO, |a, p| a + p.to_vec2()) / n as f32;
    let mut mesh = Mesh::default();
    mesh.vertices.push(Vertex { pos: c.to_pos2(), uv: WHITE_UV, color: colour });
    mesh.vertices.extend(points.iter().map(|&pos| Vertex { pos, uv: WHITE_UV, color: colour }));
    for i in 0..n as u32 {
        mesh.add_triangle(0, 1 + i, 1 + (i + 1) % n as u32);
    }
    Shape::mesh(mesh)
}

fn arrow(painter: &egui::Painter, from: Pos2, to: Pos2, stroke: Stroke) {
    let d = to - from;
    if d.length() < 1.0 {
        return;
    }
    painter.line_segment([from, to], stroke);
    let back = -d.normalized() * 8.0;
    let side = back.rot90() * 0.5;
    painter.line_segment([to, to + back + side], stroke);
    painter.line_segment([to, to + back - side], stroke);
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable;

    fn scene(path: &[Point2<Field>]) -> SonarScene<'_> {
        SonarScene {
            start: Point2::new(-6.0, 0.0),
            goal: Point2::new(6.0, 0.0),
            robot_radius: 0.25,
            obstacles: vec![SonarObstacle { centre: Point2::origin(), radius: 0.25, velocity: Vec2::zero() }],
            runs: vec![SonarRunPath { path, hit: false }],
            selected: Some(0),
            obstacle_paths: vec![],
            closest: None,
            step: None,
            drag: None,
            min_extent: (6.0, 3.0),
        }
    }

    #[test]
    fn canvas_maps_clicks_back_to_field_points() {
        let path = [Point2::new(-6.0, 0.0), Point2::new(0.0, 1.0), Point2::new(6.0, 0.0)];
        let s = scene(&path);
        let mut seen = None;
        let mut harness = Harness::new_ui(|ui| {
            let r = SonarView::new(&s).show(ui, egui::vec2(600.0, 400.0));
            let p = r.transform.to_screen([2.0, -1.0]);
            seen = Some(r.to_field(p));
        });
        harness.run();
        harness.get_by_label(SONAR_VIEW_LABEL);
        drop(harness);
        let p = seen.unwrap();
        assert!((p.x - 2.0).abs() < 1e-3 && (p.y + 1.0).abs() < 1e-3, "{p:?}");
    }

    #[test]
    fn legend_follows_what_is_drawn() {
        let s = scene(&[]);
        let labels: Vec<String> = SonarView::new(&s).legend().into_iter().map(|e| e.label).collect();
        assert!(labels.iter().any(|l| l.starts_with("robot path")));
        assert!(!labels.iter().any(|l| l.contains("section")));
        let mut s = scene(&[]);
        s.step = Some(SonarMoment {
            robot: Point2::origin(),
            obstacles: vec![],
            sections: vec![SonarSection { outline: vec![], state: SectionState::Chosen }],
            note: String::new(),
        });
        let labels: Vec<String> = SonarView::new(&s).legend().into_iter().map(|e| e.label).collect();
        assert!(labels.iter().any(|l| l == "chosen section"));
    }
}
