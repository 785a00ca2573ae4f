//! The joint puppeteer's picture of the humanoid (thesis §6.2.1): the body
//! model's stick figure by forward kinematics, in front and side views and
//! a 3-D view that a drag turns. The measured pose is drawn over the target
//! pose, which shows as a faded ghost, so the operator sees where the
//! joints are and where they are told to go. A click on a limb (a bone or a
//! joint's dot) selects that joint; the widget gives back its name as the
//! body model spells it.
//!
//! The body model has no shapes, only frames, so the head, the torso's
//! block and the soles are drawing sizes here, not the model's.

use egui::{Align2, Color32, CursorIcon, FontId, Pos2, Rect, Response, Sense, Shape, Stroke, Ui, Vec2};
use touchline_agent::frames::Point3;
use touchline_agent::humanoid::body_model::{BodyModel, CameraId, JointId, LinkId};
use touchline_agent::humanoid::kinematics::{BodyPose, JointAngles, Skeleton, Torso, forward_kinematics};

/// Accessible label of the figure, for tests.
pub const ROBOT_FIGURE_LABEL: &str = "Robot figure";

/// The head's sphere in the head link's frame: centre and radius, m (a NAO's
/// head reaches about 0.11 m above its neck joint; the cameras sit on the rim).
const HEAD_CENTRE_M: [f64; 3] = [0.0, 0.0, 0.05];
const HEAD_RADIUS_M: f64 = 0.06;
/// Half the torso block's depth (x), m; its width and height are the
/// shoulders' and hips' positions.
const TORSO_HALF_DEPTH_M: f64 = 0.04;
/// A sole plate in the sole's frame, m.
const SOLE_FRONT_M: f64 = 0.10;
const SOLE_BACK_M: f64 = 0.055;
const SOLE_HALF_WIDTH_M: f64 = 0.045;

/// The 3-D view's default direction: the viewer's azimuth about z from the
/// robot's front (negative: to its right) and elevation, rad.
const ORBIT_AZIMUTH_RAD: f64 = -0.65;
const ORBIT_ELEVATION_RAD: f64 = 0.3;
/// A drag turns the 3-D view by this much per pixel, rad.
const ORBIT_RAD_PER_PX: f64 = 0.01;
/// The 3-D view is kept from looking straight down or up, rad.
const ORBIT_ELEVATION_LIMIT_RAD: f64 = 1.45;

/// Screen sizes, px.
const BONE_WIDTH_PX: f32 = 4.0;
const GHOST_WIDTH_PX: f32 = 8.0;
const OUTLINE_WIDTH_PX: f32 = 1.5;
const DOT_RADIUS_PX: f32 = 3.5;
const SELECTED_RING_PX: f32 = 7.0;
const EYE_RADIUS_PX: f32 = 2.0;
/// A click this near a joint's dot picks it; this near a bone, the bone's joint.
const DOT_HIT_PX: f32 = 7.0;
const BONE_HIT_PX: f32 = 6.0;
const VIEW_GAP_PX: f32 = 6.0;
const TITLE_HEIGHT_PX: f32 = 16.0;
const TITLE_FONT_PX: f32 = 12.0;
const LABEL_OFFSET_PX: Vec2 = Vec2::new(8.0, -6.0);
/// Room left around the fitted figure, a fraction of its extent.
const FIT_PADDING: f64 = 0.06;
/// How strongly the ghost shows on the background (its colour is blended
/// in advance, so its overlapping bones do not darken each other).
const GHOST_OPACITY: f32 = 0.4;
/// How strongly the torso's block fills.
const TORSO_FILL_OPACITY: f32 = 0.35;

const LEFT_COLOUR: Color32 = Color32::from_rgb(80, 160, 255);
const RIGHT_COLOUR: Color32 = Color32::from_rgb(255, 140, 60);
const SELECTED_COLOUR: Color32 = Color32::from_rgb(255, 215, 0);

/// The figure's colours.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotFigureStyle {
    pub background: Color32,
    /// Torso, neck and head.
    pub centre: Color32,
    /// The limbs on the robot's left (y > 0) and right.
    pub left: Color32,
    pub right: Color32,
    /// The target pose, before it is blended onto the background.
    pub ghost: Color32,
    /// The selected joint and what it moves.
    pub selected: Color32,
    pub text: Color32,
    pub ground: Color32,
}

impl RobotFigureStyle {
    pub fn from_visuals(v: &egui::Visuals) -> Self {
        Self {
            background: v.extreme_bg_color,
            centre: v.strong_text_color(),
            left: LEFT_COLOUR,
            right: RIGHT_COLOUR,
            ghost: v.text_color(),
            selected: SELECTED_COLOUR,
            text: v.weak_text_color(),
            ground: v.widgets.noninteractive.bg_stroke.color,
        }
    }
}

/// Which way a view looks at the robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewKind {
    /// From in front: the robot's left on the screen's right.
    Front,
    /// From the robot's right: its front towards the screen's right.
    Side,
    /// From any direction, turned by dragging.
    Turned,
}

impl ViewKind {
    fn title(self) -> &'static str {
        match self {
            ViewKind::Front => "Front",
            ViewKind::Side => "Side (from the right)",
            ViewKind::Turned => "3-D (drag to turn)",
        }
    }
}

/// An orthographic projection of the torso frame: the screen's right and
/// up, and the direction towards the viewer (depth), as unit vectors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    right: [f64; 3],
    up: [f64; 3],
    toward: [f64; 3],
}

impl Projection {
    /// The viewer at `azimuth` about z from the robot's front and `elevation`
    /// above its horizontal plane, rad; (0, 0) is the front view.
    pub fn orbit(azimuth: f64, elevation: f64) -> Self {
        let (sa, ca) = azimuth.sin_cos();
        let (se, ce) = elevation.sin_cos();
        let toward = [ce * ca, ce * sa, se];
        let right = [-sa, ca, 0.0];
        // up = toward × right
        let up = [-se * ca, -se * sa, ce * ca * ca + ce * sa * sa];
        Self { right, up, toward }
    }

    fn of(kind: ViewKind, orbit: (f64, f64)) -> Self {
        match kind {
            ViewKind::Front => Self::orbit(0.0, 0.0),
            ViewKind::Side => Self::orbit(-std::f64::consts::FRAC_PI_2, 0.0),
            ViewKind::Turned => Self::orbit(orbit.0, orbit.1),
        }
    }

    /// (right, up) in the view's plane, m.
    pub fn plane(&self, p: Point3<Torso>) -> (f64, f64) {
        (dot(self.right, p), dot(self.up, p))
    }

    /// Towards the viewer, m: nearer parts are drawn over farther ones.
    pub fn depth(&self, p: Point3<Torso>) -> f64 {
        dot(self.toward, p)
    }
}

fn dot(a: [f64; 3], p: Point3<Torso>) -> f64 {
    a[0] * p.x + a[1] * p.y + a[2] * p.z
}

/// One view's place on the screen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewLayout {
    pub kind: ViewKind,
    /// The view's cell, title included.
    pub cell: Rect,
    /// Where the robot is drawn.
    pub plot: Rect,
    pub projection: Projection,
    /// px per m, the same in every view.
    pub scale: f32,
    /// The plane point at the plot's centre, m.
    centre: (f64, f64),
}

impl ViewLayout {
    pub fn to_screen(&self, p: Point3<Torso>) -> Pos2 {
        let (u, v) = self.projection.plane(p);
        let c = self.plot.center();
        Pos2::new(c.x + ((u - self.centre.0) as f32) * self.scale, c.y - ((v - self.centre.1) as f32) * self.scale)
    }
}

/// Left, right or on the robot's middle, by where its chain leaves the torso.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Side {
    Left,
    Right,
    Centre,
}

/// One pose's shapes in the torso frame.
#[derive(Clone, Debug)]
struct PoseShapes {
    skeleton: Skeleton,
    head: Point3<Torso>,
    eyes: Vec<Point3<Torso>>,
    /// The torso block's corners.
    torso: Vec<Point3<Torso>>,
    /// Each sole plate's corners, in order round it, with the link it is on.
    soles: Vec<(LinkId, [Point3<Torso>; 4])>,
}

impl PoseShapes {
    fn new(model: &BodyModel, angles: &JointAngles) -> Option<Self> {
        let pose: BodyPose = forward_kinematics(model, angles).ok()?;
        let skeleton = pose.skeleton(model);
        let head = pose.link_point(model.head(), HEAD_CENTRE_M)?;
        let eyes = CameraId::ALL.iter().map(|&c| skeleton.frames[model.camera(c).index()]).collect();
        let mut torso = Vec::new();
        for j in model.joints() {
            // The body model hands out ids by link: the joint whose child a link is.
            let id = model.parent_joint(j.child)?;
            if j.parent == model.root() && !moves(model, id, model.head()) {
                for dx in [-TORSO_HALF_DEPTH_M, TORSO_HALF_DEPTH_M] {
                    let t = j.translation;
                    torso.push(pose.link_point(model.root(), [t.x + dx, t.y, t.z])?);
                }
            }
        }
        let mut soles = Vec::new();
        for &f in model.ground_contacts() {
            let corner = |x: f64, y: f64| pose.frame_point(f, [x, y, 0.0]);
            let w = SOLE_HALF_WIDTH_M;
            let plate = [
                corner(SOLE_FRONT_M, w)?,
                corner(SOLE_FRONT_M, -w)?,
                corner(-SOLE_BACK_M, -w)?,
                corner(-SOLE_BACK_M, w)?,
            ];
            soles.push((model.frame(f)?.link, plate));
        }
        Some(Self { skeleton, head, eyes, torso, soles })
    }

    /// Every point the shapes reach, for fitting the view; the head as its
    /// extreme points along the view's axes.
    fn extent(&self, p: &Projection) -> [f64; 4] {
        let mut b = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
        let mut add = |(u, v): (f64, f64), r: f64| {
            b = [b[0].min(u - r), b[1].max(u + r), b[2].min(v - r), b[3].max(v + r)];
        };
        let points = self.skeleton.joints.iter().chain(&self.skeleton.frames).chain(&self.torso);
        for &q in points.chain(self.soles.iter().flat_map(|(_, s)| s)) {
            add(p.plane(q), 0.0);
        }
        add(p.plane(self.head), HEAD_RADIUS_M);
        b
    }
}

/// Whether turning `joint` moves `link`.
fn moves(model: &BodyModel, joint: JointId, link: LinkId) -> bool {
    let mut l = link;
    while let Some(j) = model.parent_joint(l) {
        if j == joint {
            return true;
        }
        let Some(parent) = model.joint(j) else { return false };
        l = parent.parent;
    }
    false
}

fn side_of(model: &BodyModel, link: LinkId) -> Side {
    let mut l = link;
    let mut y = 0.0;
    while let Some(j) = model.parent_joint(l).and_then(|j| model.joint(j)) {
        y = j.translation.y;
        l = j.parent;
    }
    if y > 0.0 {
        Side::Left
    } else if y < 0.0 {
        Side::Right
    } else {
        Side::Centre
    }
}

/// Where everything is on the screen, for drawing and for clicks.
#[derive(Clone, Debug)]
pub struct FigureGeometry {
    views: Vec<ViewLayout>,
    names: Vec<String>,
    measured: Option<PoseShapes>,
    ghost: Option<PoseShapes>,
}

impl FigureGeometry {
    pub fn views(&self) -> &[ViewLayout] {
        &self.views
    }

    pub fn view(&self, kind: ViewKind) -> Option<&ViewLayout> {
        self.views.iter().find(|v| v.kind == kind)
    }

    /// The pose clicks go to: the measured one, else the ghost.
    fn active(&self) -> Option<&PoseShapes> {
        self.measured.as_ref().or(self.ghost.as_ref())
    }

    /// Where the named joint's dot is in a view.
    pub fn joint_on_screen(&self, kind: ViewKind, joint: &str) -> Option<Pos2> {
        let i = self.names.iter().position(|n| n == joint)?;
        Some(self.view(kind)?.to_screen(*self.active()?.skeleton.joints.get(i)?))
    }

    /// The middle of the first bone the named joint turns, in a view.
    pub fn bone_on_screen(&self, kind: ViewKind, joint: &str) -> Option<Pos2> {
        let i = self.names.iter().position(|n| n == joint)?;
        let view = self.view(kind)?;
        let b = self.active()?.skeleton.bones.iter().find(|b| b.joint.is_some_and(|j| j.index() == i))?;
        Some(view.to_screen(b.from).lerp(view.to_screen(b.to), 0.5))
    }

    /// The joint a click at `pos` picks. Dots come before bones. Where several
    /// dots lie under the pointer (shoulder pitch and roll share a point), the
    /// one after `selected` is picked, so that clicking again steps through them.
    pub fn hit(&self, pos: Pos2, selected: Option<&str>) -> Option<&str> {
        let view = self.views.iter().find(|v| v.plot.contains(pos))?;
        let shapes = self.active()?;
        let p = &view.projection;
        let mut dots: Vec<(usize, f64)> = shapes
            .skeleton
            .joints
            .iter()
            .enumerate()
            .filter(|(_, q)| view.to_screen(**q).distance(pos) <= DOT_HIT_PX)
            .map(|(i, q)| (i, p.depth(*q)))
            .collect();
        if !dots.is_empty() {
            // Nearest the viewer first, then the model's order (outwards along a chain).
            dots.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
            let current = selected.and_then(|s| dots.iter().position(|(i, _)| self.names[*i] == s));
            let pick = current.map_or(0, |k| (k + 1) % dots.len());
            return Some(&self.names[dots[pick].0]);
        }
        shapes
            .skeleton
            .bones
            .iter()
            .filter_map(|b| {
                let j = b.joint?;
                let d = segment_distance(pos, view.to_screen(b.from), view.to_screen(b.to));
                let depth = p.depth(b.from) + p.depth(b.to);
                (d <= BONE_HIT_PX).then_some((j.index(), d, depth))
            })
            .min_by(|a, b| a.1.total_cmp(&b.1).then(b.2.total_cmp(&a.2)))
            .map(|(i, _, _)| self.names[i].as_str())
    }
}

fn segment_distance(p: Pos2, a: Pos2, b: Pos2) -> f32 {
    let ab = b - a;
    let t = if ab.length_sq() > 0.0 { ((p - a).dot(ab) / ab.length_sq()).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(a + ab * t)
}

/// What the figure gives back.
pub struct RobotFigureResponse {
    pub response: Response,
    /// The joint a click picked this frame, by its body-model name.
    pub clicked: Option<String>,
    pub geometry: FigureGeometry,
    /// The 3-D view's direction after this frame's drag: (azimuth, elevation), rad.
    pub orbit: (f64, f64),
}

/// The humanoid's figure: measured pose over target ghost, selectable limbs.
pub struct RobotFigure<'a> {
    model: &'a BodyModel,
    measured: Option<&'a JointAngles>,
    target: Option<&'a JointAngles>,
    selected: Option<&'a str>,
    turned_view: bool,
    style: Option<RobotFigureStyle>,
    id_salt: &'static str,
}

impl<'a> RobotFigure<'a> {
    pub fn new(model: &'a BodyModel) -> Self {
        Self {
            model,
            measured: None,
            target: None,
            selected: None,
            turned_view: true,
            style: None,
            id_salt: "robot_figure",
        }
    }

    /// The robot's measured joint angles, drawn solid; clicks pick from them.
    pub fn measured(mut self, angles: Option<&'a JointAngles>) -> Self {
        self.measured = angles;
        self
    }

    /// The target angles, drawn as the ghost.
    pub fn target(mut self, angles: Option<&'a JointAngles>) -> Self {
        self.target = angles;
        self
    }

    /// The selected joint, by name: highlighted with all it moves.
    pub fn selected(mut self, joint: Option<&'a str>) -> Self {
        self.selected = joint;
        self
    }

    /// With the 3-D view beside the front and side views (the default).
    pub fn turned_view(mut self, on: bool) -> Self {
        self.turned_view = on;
        self
    }

    pub fn style(mut self, style: RobotFigureStyle) -> Self {
        self.style = Some(style);
        self
    }

    /// Where everything goes in `rect`, the 3-D view looking from `orbit`
    /// (azimuth, elevation, rad). Every view has one scale, fitted to both
    /// poses and the zero pose (so that the figure keeps its size while the
    /// robot stands and only shrinks for a pose that needs more room).
    pub fn layout(&self, rect: Rect, orbit: (f64, f64)) -> FigureGeometry {
        let kinds: &[ViewKind] = if self.turned_view {
            &[ViewKind::Front, ViewKind::Side, ViewKind::Turned]
        } else {
            &[ViewKind::Front, ViewKind::Side]
        };
        let measured = self.measured.and_then(|a| PoseShapes::new(self.model, a));
        let ghost = self.target.and_then(|a| PoseShapes::new(self.model, a));
        let zero = PoseShapes::new(self.model, &JointAngles::zeros(self.model));
        let n = kinds.len() as f32;
        let cell_w = ((rect.width() - VIEW_GAP_PX * (n - 1.0)) / n).max(1.0);
        let mut views = Vec::with_capacity(kinds.len());
        let mut scale = f32::INFINITY;
        for (k, &kind) in kinds.iter().enumerate() {
            let cell = Rect::from_min_size(
                Pos2::new(rect.left() + k as f32 * (cell_w + VIEW_GAP_PX), rect.top()),
                Vec2::new(cell_w, rect.height()),
            );
            let plot = Rect::from_min_max(Pos2::new(cell.left(), cell.top() + TITLE_HEIGHT_PX), cell.max);
            let projection = Projection::of(kind, orbit);
            let mut b = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY];
            for s in [&measured, &ghost, &zero].into_iter().flatten() {
                let e = s.extent(&projection);
                b = [b[0].min(e[0]), b[1].max(e[1]), b[2].min(e[2]), b[3].max(e[3])];
            }
            let (w, h) = ((b[1] - b[0]) * (1.0 + 2.0 * FIT_PADDING), (b[3] - b[2]) * (1.0 + 2.0 * FIT_PADDING));
            if w > 0.0 && h > 0.0 {
                scale = scale.min((plot.width() / w as f32).min(plot.height() / h as f32));
            }
            let centre = ((b[0] + b[1]) / 2.0, (b[2] + b[3]) / 2.0);
            let centre = if centre.0.is_finite() && centre.1.is_finite() { centre } else { (0.0, 0.0) };
            views.push(ViewLayout { kind, cell, plot, projection, scale: 0.0, centre });
        }
        let scale = if scale.is_finite() { scale.max(0.0) } else { 0.0 };
        views.iter_mut().for_each(|v| v.scale = scale);
        let names = self.model.joints().iter().map(|j| j.name.clone()).collect();
        FigureGeometry { views, names, measured, ghost }
    }

    /// Draws the figure filling `size`; a click on a limb picks its joint, a
    /// drag on the 3-D view turns it.
    pub fn show(self, ui: &mut Ui, size: Vec2) -> RobotFigureResponse {
        let (rect, response) = ui.allocate_exact_size(size, Sense::click_and_drag());
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, ROBOT_FIGURE_LABEL));
        let id = ui.make_persistent_id(self.id_salt);
        let mut orbit: (f64, f64) =
            ui.ctx().data(|d| d.get_temp(id)).unwrap_or((ORBIT_AZIMUTH_RAD, ORBIT_ELEVATION_RAD));
        let geometry = self.layout(rect, orbit);
        if response.dragged() {
            let from_turned = ui
                .input(|i| i.pointer.press_origin())
                .is_some_and(|p| geometry.view(ViewKind::Turned).is_some_and(|v| v.cell.contains(p)));
            if from_turned {
                let d = response.drag_delta();
                orbit.0 -= f64::from(d.x) * ORBIT_RAD_PER_PX;
                orbit.1 = (orbit.1 + f64::from(d.y) * ORBIT_RAD_PER_PX)
                    .clamp(-ORBIT_ELEVATION_LIMIT_RAD, ORBIT_ELEVATION_LIMIT_RAD);
                ui.ctx().data_mut(|d| d.insert_temp(id, orbit));
                ui.ctx().request_repaint();
            }
        }
        let clicked = if response.clicked() {
            response.interact_pointer_pos().and_then(|p| geometry.hit(p, self.selected)).map(str::to_string)
        } else {
            None
        };
        let hovered = response.hover_pos().and_then(|p| geometry.hit(p, None)).map(str::to_string);
        if hovered.is_some() {
            ui.ctx().set_cursor_icon(CursorIcon::PointingHand);
        }
        let style = self.style.clone().unwrap_or_else(|| RobotFigureStyle::from_visuals(ui.visuals()));
        let selected = clicked.as_deref().or(self.selected);
        let painter =
            Painter { model: self.model, style: &style, selected: selected.and_then(|s| self.model.joint_id(s)) };
        for view in &geometry.views {
            let p = ui.painter_at(view.cell);
            painter.view(&p, view, &geometry, hovered.as_deref());
        }
        RobotFigureResponse { response, clicked, geometry, orbit }
    }
}

/// A shape of one pose, with its depth, to be drawn far to near.
enum Item {
    Torso(Vec<Pos2>),
    Bone(Pos2, Pos2, LinkId),
    Sole(Vec<Pos2>, LinkId),
    Head(Pos2),
    Eye(Pos2),
    Dot(Pos2, usize, LinkId),
}

struct Painter<'a> {
    model: &'a BodyModel,
    style: &'a RobotFigureStyle,
    selected: Option<JointId>,
}

impl Painter<'_> {
    fn view(&self, p: &egui::Painter, view: &ViewLayout, g: &FigureGeometry, hovered: Option<&str>) {
        let st = self.style;
        p.rect_filled(view.cell, 2.0, st.background);
        let title_at = Pos2::new(view.cell.left() + 4.0, view.cell.top() + 2.0);
        p.text(title_at, Align2::LEFT_TOP, view.kind.title(), FontId::proportional(TITLE_FONT_PX), st.text);
        if let Some(h) = hovered {
            let at = Pos2::new(view.cell.right() - 4.0, view.cell.top() + 2.0);
            p.text(at, Align2::RIGHT_TOP, h, FontId::proportional(TITLE_FONT_PX), st.text);
        }
        if view.kind != ViewKind::Turned
            && let Some(s) = g.active()
        {
            // The ground, under the lowest sole.
            let ground = s.soles.iter().flat_map(|(_, c)| c).map(|&c| view.to_screen(c).y).fold(f32::MIN, f32::max);
            if ground > f32::MIN {
                let stroke = Stroke::new(1.0, st.ground);
                p.line_segment([Pos2::new(view.plot.left(), ground), Pos2::new(view.plot.right(), ground)], stroke);
            }
        }
        let r_head = HEAD_RADIUS_M as f32 * view.scale;
        if let Some(ghost) = &g.ghost {
            let colour = st.background.lerp_to_gamma(st.ghost, GHOST_OPACITY);
            for (_, item) in self.items(view, ghost) {
                match item {
                    Item::Torso(pts) | Item::Sole(pts, _) => {
                        p.add(Shape::convex_polygon(pts, colour, Stroke::new(GHOST_WIDTH_PX / 2.0, colour)));
                    }
                    Item::Bone(a, b, _) => {
                        p.line_segment([a, b], Stroke::new(GHOST_WIDTH_PX, colour));
                        p.circle_filled(a, GHOST_WIDTH_PX / 2.0, colour);
                        p.circle_filled(b, GHOST_WIDTH_PX / 2.0, colour);
                    }
                    Item::Head(c) => {
                        p.circle_stroke(c, r_head, Stroke::new(GHOST_WIDTH_PX / 2.0, colour));
                    }
                    Item::Eye(_) | Item::Dot(..) => {}
                }
            }
        }
        let Some(measured) = &g.measured else { return };
        let mut label = None;
        for (_, item) in self.items(view, measured) {
            match item {
                Item::Torso(pts) => {
                    let fill = st.background.lerp_to_gamma(st.centre, TORSO_FILL_OPACITY);
                    p.add(Shape::convex_polygon(pts, fill, Stroke::new(OUTLINE_WIDTH_PX, st.centre)));
                }
                Item::Sole(pts, link) => {
                    let c = self.colour(link);
                    let fill = st.background.lerp_to_gamma(c, TORSO_FILL_OPACITY);
                    p.add(Shape::convex_polygon(pts, fill, Stroke::new(OUTLINE_WIDTH_PX, c)));
                }
                Item::Bone(a, b, link) => {
                    let c = self.colour(link);
                    p.line_segment([a, b], Stroke::new(BONE_WIDTH_PX, c));
                    p.circle_filled(a, BONE_WIDTH_PX / 2.0, c);
                    p.circle_filled(b, BONE_WIDTH_PX / 2.0, c);
                }
                Item::Head(c) => {
                    let colour = self.colour(self.model.head());
                    p.circle(c, r_head, st.background.lerp_to_gamma(st.centre, TORSO_FILL_OPACITY), (2.0, colour));
                }
                Item::Eye(c) => {
                    p.circle_filled(c, EYE_RADIUS_PX, st.centre);
                }
                Item::Dot(c, i, link) => {
                    p.circle(c, DOT_RADIUS_PX, self.colour(link), (1.0, st.background));
                    if self.selected.is_some_and(|s| s.index() == i) {
                        p.circle_stroke(c, SELECTED_RING_PX, Stroke::new(2.0, st.selected));
                        label = Some((c, i));
                    }
                }
            }
        }
        if let Some((c, i)) = label {
            // Right of the dot, or left of it where the view's edge would cut the name.
            let name = self.model.joints()[i].name.clone();
            let galley = p.layout_no_wrap(name, FontId::proportional(TITLE_FONT_PX), st.selected);
            let right = c + LABEL_OFFSET_PX;
            let at = if right.x + galley.size().x <= view.cell.right() {
                Align2::LEFT_BOTTOM.anchor_size(right, galley.size()).min
            } else {
                Align2::RIGHT_BOTTOM.anchor_size(Pos2::new(c.x - LABEL_OFFSET_PX.x, right.y), galley.size()).min
            };
            p.galley(at, galley, st.selected);
        }
    }

    /// The limb colour of `link`: its side's, or the highlight if the selected joint moves it.
    fn colour(&self, link: LinkId) -> Color32 {
        if self.selected.is_some_and(|j| moves(self.model, j, link)) {
            return self.style.selected;
        }
        match side_of(self.model, link) {
            Side::Left => self.style.left,
            Side::Right => self.style.right,
            Side::Centre => self.style.centre,
        }
    }

    /// The pose's shapes on the screen, far to near.
    fn items(&self, view: &ViewLayout, s: &PoseShapes) -> Vec<(f64, Item)> {
        let pr = &view.projection;
        let at = |q: Point3<Torso>| view.to_screen(q);
        let mut items = Vec::new();
        if !s.torso.is_empty() {
            let pts: Vec<Pos2> = s.torso.iter().map(|&q| at(q)).collect();
            items.push((0.0, Item::Torso(convex_hull(pts))));
        }
        for b in &s.skeleton.bones {
            let mut depth = (pr.depth(b.from) + pr.depth(b.to)) / 2.0;
            if b.joint.is_none() {
                // The torso's own bones run inside its block: behind it, only the neck shows.
                depth = depth.min(-TORSO_HALF_DEPTH_M - HEAD_RADIUS_M);
            }
            items.push((depth, Item::Bone(at(b.from), at(b.to), b.link)));
        }
        for (link, plate) in &s.soles {
            let depth = plate.iter().map(|&q| pr.depth(q)).sum::<f64>() / 4.0;
            items.push((depth, Item::Sole(plate.iter().map(|&q| at(q)).collect(), *link)));
        }
        items.push((pr.depth(s.head), Item::Head(at(s.head))));
        for &e in &s.eyes {
            // The cameras look out of the face: hidden when the head is between.
            if pr.depth(e) >= pr.depth(s.head) {
                items.push((pr.depth(e) + HEAD_RADIUS_M, Item::Eye(at(e))));
            }
        }
        for (i, (&q, j)) in s.skeleton.joints.iter().zip(self.model.joints()).enumerate() {
            // A dot is drawn just over the bones that meet at it.
            items.push((pr.depth(q) + 1e-4, Item::Dot(at(q), i, j.child)));
        }
        items.sort_by(|a, b| a.0.total_cmp(&b.0));
        items
    }
}

/// The convex hull of screen points, in order round it (Andrew's monotone chain).
fn convex_hull(mut pts: Vec<Pos2>) -> Vec<Pos2> {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: Pos2, a: Pos2, b: Pos2| (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    let mut hull: Vec<Pos2> = Vec::with_capacity(pts.len() * 2);
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Pos2>> =
            if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &p in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable;

    const RECT: Rect = Rect { min: Pos2::new(0.0, 0.0), max: Pos2::new(900.0, 320.0) };

    fn arm_out(model: &BodyModel) -> JointAngles {
        JointAngles::from_named(model, &[("LShoulderPitch", 0.4), ("LShoulderRoll", 0.5), ("RShoulderPitch", 1.4)])
            .unwrap()
    }

    #[test]
    fn the_front_view_puts_the_left_arm_on_the_right_and_keeps_proportions() {
        let m = BodyModel::builtin_nao();
        let a = arm_out(&m);
        let g = RobotFigure::new(&m).measured(Some(&a)).target(Some(&a)).layout(RECT, (0.0, 0.0));
        let front = g.view(ViewKind::Front).unwrap();
        let side = g.view(ViewKind::Side).unwrap();
        let l = g.joint_on_screen(ViewKind::Front, "LShoulderPitch").unwrap();
        let r = g.joint_on_screen(ViewKind::Front, "RShoulderPitch").unwrap();
        // The robot faces the viewer: its left shoulder is on the screen's right.
        assert!(l.x > r.x && (l.y - r.y).abs() < 1e-3, "{l:?} {r:?}");
        assert!(((l.x - r.x) - 0.196 * front.scale).abs() < 1e-3);
        // The knee is a thigh's length under the hip, on the same scale.
        let hip = g.joint_on_screen(ViewKind::Front, "LHipPitch").unwrap();
        let knee = g.joint_on_screen(ViewKind::Front, "LKneePitch").unwrap();
        assert!((knee.y - hip.y - 0.1 * front.scale).abs() < 1e-3);
        // Side view from the right: forward is the screen's right.
        let shoulder = g.joint_on_screen(ViewKind::Side, "RShoulderPitch").unwrap();
        let elbow = g.joint_on_screen(ViewKind::Side, "RElbowYaw").unwrap();
        assert!(elbow.x > shoulder.x && elbow.y > shoulder.y, "arm forward and down: {shoulder:?} {elbow:?}");
        // Everything, the head too, lies inside its view.
        for v in g.views() {
            assert!(v.scale > 100.0, "{}", v.scale);
            for j in m.joints() {
                assert!(v.plot.contains(g.joint_on_screen(v.kind, &j.name).unwrap()), "{:?} {}", v.kind, j.name);
            }
        }
        assert_eq!(front.scale, side.scale);
    }

    #[test]
    fn a_click_on_a_bone_or_dot_picks_its_joint() {
        let m = BodyModel::builtin_nao();
        let a = arm_out(&m);
        let g = RobotFigure::new(&m).measured(Some(&a)).layout(RECT, (ORBIT_AZIMUTH_RAD, ORBIT_ELEVATION_RAD));
        for kind in [ViewKind::Front, ViewKind::Turned] {
            // The shin is turned by the knee; the forearm by the elbow roll.
            let shin = g.bone_on_screen(kind, "LKneePitch").unwrap();
            assert_eq!(g.hit(shin, None), Some("LKneePitch"), "{kind:?}");
        }
        // From the right side the legs cover each other: the nearer, right one is picked.
        let shin = g.bone_on_screen(ViewKind::Side, "LKneePitch").unwrap();
        assert_eq!(g.hit(shin, None), Some("RKneePitch"));
        let forearm = g.bone_on_screen(ViewKind::Side, "LElbowRoll").unwrap();
        assert_eq!(g.hit(forearm, None), Some("LElbowRoll"));
        // A little off the bone still hits it.
        let thigh = g.bone_on_screen(ViewKind::Front, "LHipPitch").unwrap();
        assert_eq!(g.hit(thigh + Vec2::new(BONE_HIT_PX - 1.0, 0.0), None), Some("LHipPitch"));
        // The shoulder's dot holds pitch and roll: clicking again steps on.
        let shoulder = g.joint_on_screen(ViewKind::Front, "LShoulderPitch").unwrap();
        let first = g.hit(shoulder, None).unwrap();
        assert_eq!(first, "LShoulderPitch");
        assert_eq!(g.hit(shoulder, Some(first)), Some("LShoulderRoll"));
        assert_eq!(g.hit(shoulder, Some("LShoulderRoll")), Some("LShoulderPitch"));
        // Empty space, and the space between views, pick nothing.
        let front = g.view(ViewKind::Front).unwrap();
        assert_eq!(g.hit(front.plot.left_top() + Vec2::splat(2.0), None), None);
        assert_eq!(g.hit(Pos2::new(front.cell.right() + VIEW_GAP_PX / 2.0, 200.0), None), None);
    }

    #[test]
    fn without_a_measured_pose_the_ghost_takes_the_clicks() {
        let m = BodyModel::builtin_nao();
        let a = JointAngles::zeros(&m);
        let g = RobotFigure::new(&m).target(Some(&a)).turned_view(false).layout(RECT, (0.0, 0.0));
        assert_eq!(g.views().len(), 2);
        let p = g.bone_on_screen(ViewKind::Side, "RHipPitch").unwrap();
        assert_eq!(g.hit(p, None), Some("RHipPitch"));
        let none = RobotFigure::new(&m).layout(RECT, (0.0, 0.0));
        assert_eq!(none.hit(p, None), None);
    }

    #[test]
    fn the_orbit_projection_is_orthonormal() {
        for (az, el) in [(0.0, 0.0), (-0.65, 0.3), (2.0, -1.0)] {
            let p = Projection::orbit(az, el);
            let d = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            for (a, b, e) in [(p.right, p.right, 1.0), (p.up, p.up, 1.0), (p.toward, p.toward, 1.0)] {
                assert!((d(a, b) - e).abs() < 1e-12);
            }
            assert!(d(p.right, p.up).abs() < 1e-12 && d(p.up, p.toward).abs() < 1e-12);
            assert!(d(p.right, p.toward).abs() < 1e-12);
        }
        let side = Projection::of(ViewKind::Side, (0.0, 0.0));
        assert!((side.plane(Point3::new(1.0, 0.0, 0.0)).0 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_click_in_the_widget_returns_the_joint_and_a_drag_turns_the_3d_view() {
        let m = BodyModel::builtin_nao();
        let a = arm_out(&m);
        type State = (Vec<String>, (f64, f64));
        let mut h = Harness::builder().with_size(egui::vec2(900.0, 340.0)).build_ui_state(
            |ui, state: &mut State| {
                let r = RobotFigure::new(&m).measured(Some(&a)).target(Some(&a)).show(ui, Vec2::new(880.0, 320.0));
                state.0.extend(r.clicked);
                state.1 = r.orbit;
            },
            (Vec::new(), (0.0, 0.0)),
        );
        h.run();
        assert_eq!(h.state().1, (ORBIT_AZIMUTH_RAD, ORBIT_ELEVATION_RAD));
        let rect = h.get_by_label(ROBOT_FIGURE_LABEL).rect();
        let g = RobotFigure::new(&m).measured(Some(&a)).target(Some(&a)).layout(rect, h.state().1);
        let knee = g.bone_on_screen(ViewKind::Front, "RKneePitch").unwrap();
        h.hover_at(knee);
        h.drag_at(knee);
        h.step();
        h.drop_at(knee);
        h.run();
        assert_eq!(h.state().0, ["RKneePitch".to_string()]);
        // A drag to the right across the 3-D view swings the viewer round to the robot's right.
        let start = g.view(ViewKind::Turned).unwrap().plot.center();
        h.hover_at(start);
        h.drag_at(start);
        for k in 1..=4 {
            h.hover_at(start + Vec2::new(15.0 * k as f32, 0.0));
            h.step();
        }
        h.drop_at(start + Vec2::new(60.0, 0.0));
        h.run();
        assert_eq!(h.state().0.len(), 1, "a drag is not a click");
        assert!(h.state().1.0 < ORBIT_AZIMUTH_RAD - 0.2, "{:?}", h.state().1);
        assert_eq!(h.state().1.1, ORBIT_ELEVATION_RAD);
    }
}
