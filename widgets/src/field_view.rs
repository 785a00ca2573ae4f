//! The field view: the league's field with the team's robots, ball and
//! obstacles drawn on it in switchable layers, fitted to the widget, with
//! zoom (scroll or pinch), pan (drag) and reset (double-click).

use crate::transform::{FieldToScreen, FieldViewState};
use egui::{Align2, Color32, FontId, Pos2, Rect, Response, Sense, Shape, Stroke, StrokeKind, Ui};
use std::f64::consts::TAU;
use touchline_agent::detail::WorldModelDetail;
use touchline_agent::frames::{Field, Point2, Pose2, Vec2};
use touchline_agent::league::{LeagueProfile, LineFeature};
use touchline_agent::truth::GroundTruth;
use touchline_agent::worldstate::{
    BallRecord, FIRST_NON_TEAMMATE_ID, GoalColour, PassLine, RobotId, Role, SharedState, TeamColour,
};

/// Which layers the field view draws. Plain fields so the app can persist
/// them; a layer missing from a saved file takes its default.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct FieldLayers {
    pub robots: bool,
    /// Numbers and role letters on the robots, ids on team-mate obstacles.
    pub labels: bool,
    pub ball: bool,
    pub obstacles: bool,
    /// The simulator's true robots and ball, where the source has them.
    pub ground_truth: bool,
    /// Localization: the line points each robot used, through its pose.
    pub line_points: bool,
    /// Ball: each robot's raw measurements of this cycle.
    pub ball_measurements: bool,
    /// Obstacles: the limits each robot built them from, with track ids.
    pub obstacle_limits: bool,
    /// The airborne ball's predicted trajectory and goal-line crossing.
    pub trajectory: bool,
    /// Set pieces (thesis Fig. 6.1): each receiver's line to the ball, dashed
    /// green when it judges it free and red when occupied; the replacer's
    /// chosen pass solid.
    pub pass_lines: bool,
    /// The coach's cover duties: each robot to the opponent it follows.
    pub covers: bool,
}

impl Default for FieldLayers {
    /// The match view: the detailed world-model layers start off.
    fn default() -> Self {
        Self { line_points: false, ball_measurements: false, obstacle_limits: false, ..Self::all() }
    }
}

impl FieldLayers {
    /// Every layer on.
    pub fn all() -> Self {
        Self {
            robots: true,
            labels: true,
            ball: true,
            obstacles: true,
            ground_truth: true,
            line_points: true,
            ball_measurements: true,
            obstacle_limits: true,
            trajectory: true,
            pass_lines: true,
            covers: true,
        }
    }

    /// Every switch in order, for counting and menus.
    pub fn switches(&self) -> [bool; 11] {
        [
            self.robots,
            self.labels,
            self.ball,
            self.obstacles,
            self.ground_truth,
            self.line_points,
            self.ball_measurements,
            self.obstacle_limits,
            self.trajectory,
            self.pass_lines,
            self.covers,
        ]
    }

    /// "7 of 11 layers", for a collapsed layer menu.
    pub fn summary(&self) -> String {
        let on = self.switches().iter().filter(|s| **s).count();
        format!("{on} of {} layers", self.switches().len())
    }
}

/// One of the team's robots as the field view draws it.
#[derive(Clone, Copy, Debug)]
pub struct SceneRobot<'a> {
    pub state: &'a SharedState,
    /// Not heard from recently: drawn grey, and its ball and obstacles are not drawn.
    pub stale: bool,
    /// How it built its latest world model, for the per-stage layers.
    pub detail: Option<&'a WorldModelDetail>,
}

/// Everything the field view draws in one frame, in the team's field frame.
#[derive(Clone, Debug)]
pub struct FieldScene<'a> {
    pub league: &'a LeagueProfile,
    pub robots: Vec<SceneRobot<'a>>,
    pub truth: Option<&'a GroundTruth>,
    /// Draw the per-stage layers of this robot only; `None` for all robots.
    pub focus: Option<RobotId>,
}

impl<'a> FieldScene<'a> {
    /// The fresh robots whose per-stage layers are drawn, with their details.
    pub fn detailed(&self) -> impl Iterator<Item = (&'a SharedState, &'a WorldModelDetail)> + '_ {
        self.robots
            .iter()
            .filter(|r| !r.stale && self.focus.is_none_or(|id| id == r.state.robot.id))
            .filter_map(|r| r.detail.map(|d| (r.state, d)))
    }

    /// The team's marker colour and defended goal, from the robots' own
    /// records; the defaults when no robot has been heard yet.
    pub fn team(&self) -> (TeamColour, GoalColour) {
        self.robots.first().map_or_else(Default::default, |r| (r.state.robot.team, r.state.robot.goal))
    }
}

/// Colours and sizes of the field view.
#[derive(Clone, Debug)]
pub struct FieldStyle {
    /// Around the field, in the dark theme and in the light one.
    pub background: Color32,
    pub background_light: Color32,
    pub carpet: Color32,
    pub line: Color32,
    pub yellow_goal: Color32,
    pub blue_goal: Color32,
    pub cyan: Color32,
    pub magenta: Color32,
    pub robot_outline: Color32,
    pub robot_text: Color32,
    pub ball: Color32,
    pub obstacle: Color32,
    pub obstacle_text: Color32,
    /// Fill of robots not heard from recently (their position is old).
    pub stale_fill: Color32,
    /// Lines are drawn at least this wide, points, however far one zooms out.
    pub min_line_px: f32,
    pub outline_px: f32,
    pub truth_px: f32,
    /// A marker is drawn at least this big, points, so it stays visible zoomed out.
    pub min_marker_px: f32,
    /// Robot number font, as a fraction of the robot's screen radius.
    pub number_font_ratio: f32,
    /// Role letter and obstacle id font, as a fraction of the robot's screen radius.
    pub small_font_ratio: f32,
    /// Robot numbers are drawn at least this big, points, so they stay legible.
    pub min_number_font_px: f32,
    pub min_font_px: f32,
    /// Heading line from this fraction of the robot radius out to the next.
    pub heading_line: (f32, f32),
    /// Opacity of the role letter's backing.
    pub role_backing_alpha: f32,
    /// Line points a robot used, and its raw ball measurements.
    pub line_point: Color32,
    pub ball_measurement: Color32,
    pub obstacle_limit: Color32,
    pub trajectory: Color32,
    pub crossing: Color32,
    pub pass_free: Color32,
    pub pass_occupied: Color32,
    pub pass_chosen: Color32,
    pub cover: Color32,
    /// Radius of a line-point or measurement dot, points.
    pub point_px: f32,
    /// Ball velocity arrow: seconds of travel it shows.
    pub velocity_arrow_s: f64,
    /// Pointer distance within which a marker counts as hovered, points.
    pub hover_slack_px: f32,
    /// Segments per full turn when drawing arcs.
    pub arc_segments: usize,
}

impl Default for FieldStyle {
    fn default() -> Self {
        Self {
            background: Color32::from_rgb(40, 44, 40),
            background_light: Color32::from_rgb(214, 220, 214),
            carpet: Color32::from_rgb(34, 120, 54),
            line: Color32::from_rgb(245, 245, 240),
            yellow_goal: Color32::from_rgb(240, 200, 40),
            blue_goal: Color32::from_rgb(40, 90, 220),
            cyan: Color32::from_rgb(40, 200, 220),
            magenta: Color32::from_rgb(220, 60, 180),
            robot_outline: Color32::from_rgb(20, 20, 20),
            robot_text: Color32::from_rgb(10, 10, 10),
            ball: Color32::from_rgb(255, 140, 0),
            obstacle: Color32::from_rgba_unmultiplied(15, 15, 15, 150),
            obstacle_text: Color32::from_rgb(230, 230, 230),
            stale_fill: Color32::from_rgb(150, 160, 160),
            // Magenta dots on the lines, as the thesis' vision shows them (Fig. 4.30).
            line_point: Color32::from_rgb(255, 40, 220),
            ball_measurement: Color32::from_rgb(255, 230, 60),
            obstacle_limit: Color32::from_rgb(250, 250, 120),
            trajectory: Color32::from_rgb(120, 220, 255),
            crossing: Color32::from_rgb(255, 60, 60),
            pass_free: Color32::from_rgb(60, 235, 90),
            pass_occupied: Color32::from_rgb(240, 50, 50),
            pass_chosen: Color32::from_rgb(250, 250, 250),
            cover: Color32::from_rgb(255, 170, 40),
            point_px: 1.6,
            min_line_px: 1.0,
            outline_px: 1.5,
            truth_px: 2.0,
            min_marker_px: 3.0,
            number_font_ratio: 1.3,
            small_font_ratio: 0.8,
            min_number_font_px: 14.0,
            min_font_px: 10.0,
            heading_line: (0.7, 1.45),
            role_backing_alpha: 0.85,
            velocity_arrow_s: 1.0,
            hover_slack_px: 3.0,
            arc_segments: 96,
        }
    }
}

impl FieldStyle {
    pub fn team_colour(&self, team: TeamColour) -> Color32 {
        match team {
            TeamColour::Cyan => self.cyan,
            TeamColour::Magenta => self.magenta,
        }
    }
    pub fn goal_colour(&self, goal: GoalColour) -> Color32 {
        match goal {
            GoalColour::Yellow => self.yellow_goal,
            GoalColour::Blue => self.blue_goal,
        }
    }
}

/// The one-letter role shown on a robot (empty for no role).
pub fn role_abbreviation(role: Role) -> &'static str {
    match role {
        Role::None => "",
        Role::Goalie => "G",
        Role::Striker => "S",
        Role::Midfielder => "M",
        Role::Penalized => "X",
        Role::Penalty => "PK",
        Role::StrikerDummy => "D",
        Role::KickoffKick => "KO",
        Role::Replacer => "R",
        Role::Receiver => "Rx",
    }
}

/// "Robot 3 · Striker · (1.20, -0.40) m · 45°".
pub fn robot_tooltip(state: &SharedState) -> String {
    let r = &state.robot;
    format!("Robot {} · {} · {}", r.id, r.role.name(), pose_text(&r.pose))
}

/// "(1.20, -0.40) m · 45°".
pub fn pose_text(pose: &Pose2) -> String {
    format!("{} · {:.0}°", point_text(pose.position), pose.heading.to_degrees())
}

fn point_text(p: Point2<Field>) -> String {
    format!("({:.2}, {:.2}) m", p.x, p.y)
}

/// The ball belief to show: the visible ball seen from nearest, since the
/// ball's measurement noise grows with distance (thesis eq. 4.3).
pub fn best_ball<'a>(robots: &[SceneRobot<'a>]) -> Option<&'a SharedState> {
    robots
        .iter()
        .filter(|r| r.state.ball.visible && !r.stale)
        .map(|r| r.state)
        .min_by(|a, b| seen_from(&a.ball).total_cmp(&seen_from(&b.ball)))
}

fn seen_from(ball: &BallRecord) -> f64 {
    ball.relative.coords().norm()
}

/// A scroll of this many points doubles the zoom.
const SCROLL_PER_DOUBLING: f32 = 200.0;
/// Centre spot and penalty marks: radius in line widths.
const MARK_RADIUS_IN_LINES: f32 = 1.5;
/// Padding and corner radius of a label's backing, points.
const LABEL_PAD: f32 = 1.0;
const LABEL_CORNER: f32 = 2.0;

/// Something under the pointer that has a tooltip.
struct HoverTarget {
    centre: Pos2,
    radius: f32,
    text: String,
}

/// The field view widget; keep a [`FieldViewState`] between frames for zoom and pan.
pub struct FieldView<'a> {
    scene: &'a FieldScene<'a>,
    layers: FieldLayers,
    style: FieldStyle,
}

/// Accessible name of the widget, so tests can find it.
pub const FIELD_VIEW_LABEL: &str = "Field view";

impl<'a> FieldView<'a> {
    pub fn new(scene: &'a FieldScene<'a>, layers: FieldLayers) -> Self {
        Self { scene, layers, style: FieldStyle::default() }
    }

    pub fn style(mut self, style: FieldStyle) -> Self {
        self.style = style;
        self
    }

    /// Fills the available space of `ui`.
    pub fn show(self, ui: &mut Ui, view: &mut FieldViewState) -> Response {
        let (response, painter) = ui.allocate_painter(ui.available_size(), Sense::click_and_drag());
        response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, FIELD_VIEW_LABEL));
        let rect = response.rect;
        let league = self.scene.league;
        let extent = (league.half_length() + league.field.border, league.half_width() + league.field.border);

        self.handle_input(ui, &response, rect, extent, view);
        let t = FieldToScreen::fit(rect, extent, view);

        let mut p = Canvas { painter, t, style: &self.style, hover: Vec::new() };
        let background = if ui.visuals().dark_mode { self.style.background } else { self.style.background_light };
        p.painter.rect_filled(rect, 0.0, background);
        p.field(league, self.scene.team().1);
        if self.layers.obstacles {
            p.obstacles(self.scene, self.layers.labels, self.layers.robots);
        }
        if self.layers.obstacle_limits {
            p.obstacle_limits(self.scene, self.layers.labels);
        }
        if self.layers.line_points {
            p.line_points(self.scene);
        }
        if self.layers.ground_truth
            && let Some(truth) = self.scene.truth
        {
            p.truth(league, truth, self.scene.team().0);
        }
        if self.layers.robots {
            p.robots(self.scene, self.layers.labels);
        }
        if self.layers.ball
            && let Some(seer) = best_ball(&self.scene.robots)
        {
            p.ball(league, seer);
        }
        if self.layers.ball_measurements {
            p.ball_measurements(self.scene);
        }
        if self.layers.trajectory {
            p.trajectory(self.scene);
        }
        if self.layers.pass_lines {
            p.pass_lines(self.scene);
        }
        if self.layers.covers {
            p.covers(self.scene);
        }

        let hovered = response.hover_pos().and_then(|pos| p.target_at(pos));
        match hovered {
            Some(text) => response.on_hover_text_at_pointer(text),
            None => response,
        }
    }

    fn handle_input(&self, ui: &Ui, response: &Response, rect: Rect, extent: (f64, f64), view: &mut FieldViewState) {
        if response.double_clicked() {
            view.reset();
            return;
        }
        if response.dragged() {
            let t = FieldToScreen::fit(rect, extent, view);
            view.pan_by(&t, response.drag_delta());
        }
        if let Some(pointer) = response.hover_pos() {
            let (scroll, pinch) = ui.input(|i| (i.smooth_scroll_delta().y, i.zoom_delta()));
            let factor = pinch * (scroll / SCROLL_PER_DOUBLING).exp2();
            if factor != 1.0 {
                let t = FieldToScreen::fit(rect, extent, view);
                view.zoom_about(&t, pointer, factor);
            }
        }
    }
}

/// A painter, the transform and the hover targets collected while drawing.
struct Canvas<'s> {
    painter: egui::Painter,
    t: FieldToScreen,
    style: &'s FieldStyle,
    hover: Vec<HoverTarget>,
}

impl Canvas<'_> {
    fn px(&self, metres: f64, min: f32) -> f32 {
        self.t.len_to_screen(metres).max(min)
    }

    fn field_rect(&self, min: (f64, f64), max: (f64, f64)) -> Rect {
        Rect::from_two_pos(self.t.to_screen(Point2::new(min.0, min.1)), self.t.to_screen(Point2::new(max.0, max.1)))
    }

    fn field(&mut self, league: &LeagueProfile, own_goal: GoalColour) {
        let f = &league.field;
        let (hl, hw) = (league.half_length(), league.half_width());
        let carpet = self.field_rect((-hl - f.border, -hw - f.border), (hl + f.border, hw + f.border));
        self.painter.rect_filled(carpet, 0.0, self.style.carpet);

        let line = Stroke::new(self.px(f.line_width, self.style.min_line_px), self.style.line);
        // Goals sit behind the goal lines; the defended one is on −x.
        let other_goal = match own_goal {
            GoalColour::Yellow => GoalColour::Blue,
            GoalColour::Blue => GoalColour::Yellow,
        };
        for (side, goal) in [(-1.0, own_goal), (1.0, other_goal)] {
            let x_line = side * hl;
            let x_back = side * (hl + f.goal_depth);
            let r = self.field_rect((x_line, -f.goal_width / 2.0), (x_back, f.goal_width / 2.0));
            self.painter.rect(r, 0.0, self.style.goal_colour(goal), line, StrokeKind::Middle);
        }

        for feature in league.line_features() {
            match feature {
                LineFeature::Segment { a, b } => {
                    self.painter.line_segment([self.t.to_screen(a), self.t.to_screen(b)], line);
                }
                LineFeature::Arc { centre, radius, start, sweep } => {
                    let n = ((sweep / TAU) * self.style.arc_segments as f64).ceil().max(2.0) as usize;
                    let points = (0..=n)
                        .map(|i| {
                            let a = start + sweep * i as f64 / n as f64;
                            self.t.to_screen(centre + Vec2::from_angle(a) * radius)
                        })
                        .collect();
                    self.painter.add(Shape::line(points, line));
                }
            }
        }
        // The centre spot and the penalty marks are points, not lines.
        let mark = (line.width * MARK_RADIUS_IN_LINES).max(self.style.min_marker_px / 2.0);
        for x in [0.0, hl - f.penalty_mark_distance, -(hl - f.penalty_mark_distance)] {
            self.painter.circle_filled(self.t.to_screen(Point2::new(x, 0.0)), mark, self.style.line);
        }
    }

    fn robot_radius_px(&self, league: &LeagueProfile) -> f32 {
        self.px(league.robot.radius, self.style.min_marker_px)
    }

    fn number_font(&self, radius: f32) -> FontId {
        FontId::proportional((radius * self.style.number_font_ratio).max(self.style.min_number_font_px))
    }

    fn small_font(&self, radius: f32) -> FontId {
        FontId::proportional((radius * self.style.small_font_ratio).max(self.style.min_font_px))
    }

    fn robots(&mut self, scene: &FieldScene<'_>, labels: bool) {
        let radius = self.robot_radius_px(scene.league);
        for r in &scene.robots {
            let rec = &r.state.robot;
            let centre = self.t.to_screen(rec.pose.position);
            let fill = if r.stale { self.style.stale_fill } else { self.style.team_colour(rec.team) };
            let outline = Stroke::new(self.style.outline_px, self.style.robot_outline);
            self.painter.circle(centre, radius, fill, outline);
            // The heading line runs from the centre out past the rim, so it
            // reads even under the number.
            let dir = self.t.vec_to_screen(Vec2::from_angle(rec.pose.heading)).normalized();
            let (inner, outer) = self.style.heading_line;
            self.painter.line_segment([centre + dir * radius * inner, centre + dir * radius * outer], outline);
            if labels {
                let text = self.style.robot_text;
                self.painter.text(centre, Align2::CENTER_CENTER, rec.id, self.number_font(radius), text);
                let role = role_abbreviation(rec.role);
                if !role.is_empty() {
                    // Role letter on a light backing at the upper right, on the rim.
                    let at = centre + egui::vec2(radius, -radius) * std::f32::consts::FRAC_1_SQRT_2;
                    let galley = self.painter.layout_no_wrap(role.to_owned(), self.small_font(radius), text);
                    let bg = Align2::LEFT_BOTTOM.anchor_size(at, galley.size()).expand(LABEL_PAD);
                    let backing = self.style.line.gamma_multiply(self.style.role_backing_alpha);
                    self.painter.rect_filled(bg, LABEL_CORNER, backing);
                    self.painter.galley(bg.min + egui::Vec2::splat(LABEL_PAD), galley, text);
                }
            }
            let stale = if r.stale { " · stale" } else { "" };
            self.hover.push(HoverTarget { centre, radius, text: format!("{}{stale}", robot_tooltip(r.state)) });
        }
    }

    fn ball(&mut self, league: &LeagueProfile, seer: &SharedState) {
        let ball = &seer.ball;
        let centre = self.t.to_screen(ball.position);
        let radius = self.px(league.ball.radius, self.style.min_marker_px);
        self.painter.circle(
            centre,
            radius,
            self.style.ball,
            Stroke::new(self.style.min_line_px, self.style.robot_outline),
        );
        let arrow = self.t.vec_to_screen(ball.velocity * self.style.velocity_arrow_s);
        if arrow.length() > radius {
            self.painter.arrow(centre, arrow, Stroke::new(self.style.truth_px, self.style.ball));
        }
        let speed = ball.velocity.norm();
        self.hover.push(HoverTarget {
            centre,
            radius,
            text: format!("Ball · {} · {speed:.1} m/s · seen by Robot {}", point_text(ball.position), seer.robot.id),
        });
    }

    fn obstacles(&mut self, scene: &FieldScene<'_>, labels: bool, robots_drawn: bool) {
        let radius = self.robot_radius_px(scene.league);
        // A team-mate id needs no label where that team mate is itself drawn
        // with its number, and several robots see the same team mate: label
        // each id once per place.
        let mut labelled: Vec<(u16, Pos2)> = if robots_drawn {
            scene
                .robots
                .iter()
                .map(|r| (u16::from(r.state.robot.id), self.t.to_screen(r.state.robot.pose.position)))
                .collect()
        } else {
            Vec::new()
        };
        let near = 2.0 * radius;
        for r in scene.robots.iter().filter(|r| !r.stale) {
            for o in &r.state.obstacles {
                let centre = self.t.to_screen(o.position);
                // What a team mate shared but this robot did not see itself is fainter.
                let fill = if o.seen { self.style.obstacle } else { self.style.obstacle.gamma_multiply(0.5) };
                self.painter.circle_filled(centre, radius, fill);
                let mate = o.id < FIRST_NON_TEAMMATE_ID;
                if labels && mate && !labelled.iter().any(|&(id, at)| id == o.id && at.distance(centre) < near) {
                    labelled.push((o.id, centre));
                    self.painter.text(
                        centre,
                        Align2::CENTER_CENTER,
                        o.id,
                        self.small_font(radius),
                        self.style.obstacle_text,
                    );
                }
                let who = if mate { format!("team mate {}", o.id) } else { format!("id {}", o.id) };
                let how = if o.seen { "seen by" } else { "shared with" };
                let text = format!("Obstacle · {who} · {} · {how} Robot {}", point_text(o.position), r.state.robot.id);
                self.hover.push(HoverTarget { centre, radius, text });
            }
        }
    }

    fn dot(&mut self, at: Pos2, colour: Color32, text: String) {
        let radius = self.style.point_px;
        self.painter.circle_filled(at, radius, colour);
        self.hover.push(HoverTarget { centre: at, radius, text });
    }

    fn line_points(&mut self, scene: &FieldScene<'_>) {
        for (state, detail) in scene.detailed() {
            let pose = state.robot.pose;
            for p in &detail.line_points {
                let at = pose.to_field(*p);
                let text = format!("Line point · {} · used by Robot {}", point_text(at), state.robot.id);
                self.dot(self.t.to_screen(at), self.style.line_point, text);
            }
        }
    }

    fn ball_measurements(&mut self, scene: &FieldScene<'_>) {
        for (state, detail) in scene.detailed() {
            for m in &detail.ball_measurements {
                let at = state.robot.pose.to_field(*m);
                let centre = self.t.to_screen(at);
                // A cross, so a measurement reads apart from the filtered ball.
                let k = self.style.point_px * 2.0;
                let stroke = Stroke::new(self.style.min_line_px, self.style.ball_measurement);
                self.painter.line_segment([centre - egui::vec2(k, k), centre + egui::vec2(k, k)], stroke);
                self.painter.line_segment([centre - egui::vec2(k, -k), centre + egui::vec2(k, -k)], stroke);
                let text = format!("Raw ball measurement · {} · by Robot {}", point_text(at), state.robot.id);
                self.hover.push(HoverTarget { centre, radius: k, text });
            }
        }
    }

    fn obstacle_limits(&mut self, scene: &FieldScene<'_>, labels: bool) {
        let radius = self.robot_radius_px(scene.league);
        // Several robots track the same opponent, each with its own ids:
        // stack their labels instead of printing them over each other.
        let mut placed: Vec<Pos2> = Vec::new();
        for (state, detail) in scene.detailed() {
            for o in &detail.obstacles {
                let (l, r) = (self.t.to_screen(o.left), self.t.to_screen(o.right));
                let stroke = Stroke::new(self.style.truth_px, self.style.obstacle_limit);
                self.painter.line_segment([l, r], stroke);
                for end in [l, r] {
                    self.painter.circle_filled(end, self.style.point_px * 1.5, self.style.obstacle_limit);
                }
                let mid = l + (r - l) * 0.5;
                let mate = o.id < FIRST_NON_TEAMMATE_ID;
                if labels && !mate {
                    let font = self.small_font(radius);
                    let line = font.size;
                    let mut at = mid + egui::vec2(0.0, -radius);
                    while placed.iter().any(|p| (p.x - at.x).abs() < 2.0 * line && (p.y - at.y).abs() < line) {
                        at.y -= line;
                    }
                    placed.push(at);
                    let text = format!("{}:{}", state.robot.id, o.id);
                    self.painter.text(at, Align2::CENTER_BOTTOM, text, font, self.style.obstacle_limit);
                }
                let who = if mate { format!("team mate {}", o.id) } else { format!("track {}", o.id) };
                let width = o.left.distance(o.right);
                let text = format!("Obstacle limits · {who} · {width:.2} m wide · built by Robot {}", state.robot.id);
                self.hover.push(HoverTarget { centre: mid, radius: (r - l).length() / 2.0, text });
            }
        }
    }

    fn pass_lines(&mut self, scene: &FieldScene<'_>) {
        let Some(ball) = best_ball(&scene.robots).map(|s| s.ball.position) else { return };
        let width = self.style.truth_px;
        for r in scene.robots.iter().filter(|r| !r.stale) {
            let c = &r.state.coordination;
            let me = r.state.robot.pose.position;
            let (colour, verdict) = match c.pass_line {
                PassLine::None => (None, ""),
                PassLine::Free => (Some(self.style.pass_free), "free"),
                PassLine::Occupied => (Some(self.style.pass_occupied), "occupied"),
            };
            if let Some(colour) = colour {
                let points = [self.t.to_screen(me), self.t.to_screen(ball)];
                self.painter.add(Shape::dashed_line(&points, Stroke::new(width, colour), 8.0, 5.0));
                let mid = Point2::new((me.x + ball.x) / 2.0, (me.y + ball.y) / 2.0);
                let text = format!("Pass line · Robot {} judges it {verdict}", r.state.robot.id);
                self.hover.push(HoverTarget { centre: self.t.to_screen(mid), radius: 8.0, text });
            }
            let receiver = c.pass_to.and_then(|id| scene.robots.iter().find(|o| o.state.robot.id == id));
            if let Some(to) = receiver {
                let at = to.state.robot.pose.position;
                let stroke = Stroke::new(width * 1.5, self.style.pass_chosen);
                self.painter.line_segment([self.t.to_screen(ball), self.t.to_screen(at)], stroke);
                let mid = Point2::new((at.x + ball.x) / 2.0, (at.y + ball.y) / 2.0);
                let text = format!("Chosen pass · Robot {} to Robot {}", r.state.robot.id, to.state.robot.id);
                self.hover.push(HoverTarget { centre: self.t.to_screen(mid), radius: 8.0, text });
            }
        }
    }

    fn covers(&mut self, scene: &FieldScene<'_>) {
        for r in scene.robots.iter().filter(|r| !r.stale) {
            let Some(track) = r.state.coordination.covering else { continue };
            // The opponent by this robot's own track id.
            let Some(opponent) = r.state.obstacles.iter().find(|o| o.id == track) else { continue };
            let me = self.t.to_screen(r.state.robot.pose.position);
            let them = self.t.to_screen(opponent.position);
            let stroke = Stroke::new(self.style.truth_px, self.style.cover);
            self.painter.line_segment([me, them], stroke);
            let ring = self.t.len_to_screen(opponent.radius.max(0.25) + 0.1).max(self.style.min_marker_px);
            self.painter.circle_stroke(them, ring, stroke);
            let text = format!("Cover · Robot {} follows track {track} for the coach", r.state.robot.id);
            self.hover.push(HoverTarget { centre: them, radius: ring, text });
        }
    }

    fn trajectory(&mut self, scene: &FieldScene<'_>) {
        for (state, detail) in scene.detailed() {
            if detail.trajectory.len() >= 2 {
                let points: Vec<Pos2> = detail.trajectory.iter().map(|p| self.t.to_screen(p.ground())).collect();
                self.painter.add(Shape::dashed_line(
                    &points,
                    Stroke::new(self.style.truth_px, self.style.trajectory),
                    6.0,
                    4.0,
                ));
                for p in &detail.trajectory {
                    let text = format!(
                        "Airborne ball · {} · {:.2} m high · predicted by Robot {}",
                        point_text(p.ground()),
                        p.z,
                        state.robot.id
                    );
                    self.dot(self.t.to_screen(p.ground()), self.style.trajectory, text);
                }
            }
            if let Some(c) = detail.crossing {
                let centre = self.t.to_screen(c);
                let k = self.px(scene.league.ball.radius, self.style.min_marker_px) * 1.5;
                let stroke = Stroke::new(self.style.truth_px, self.style.crossing);
                self.painter.line_segment([centre - egui::vec2(k, k), centre + egui::vec2(k, k)], stroke);
                self.painter.line_segment([centre - egui::vec2(k, -k), centre + egui::vec2(k, -k)], stroke);
                let text = format!("Predicted goal-line crossing · {} · by Robot {}", point_text(c), state.robot.id);
                self.hover.push(HoverTarget { centre, radius: k, text });
            }
        }
    }

    fn truth(&mut self, league: &LeagueProfile, truth: &GroundTruth, own: TeamColour) {
        let radius = self.robot_radius_px(league);
        for r in &truth.robots {
            let centre = self.t.to_screen(r.pose.position);
            let stroke = Stroke::new(self.style.truth_px, self.style.team_colour(r.team));
            self.painter.circle_stroke(centre, radius, stroke);
            let dir = self.t.vec_to_screen(Vec2::from_angle(r.pose.heading)).normalized();
            self.painter.line_segment([centre, centre + dir * radius], stroke);
            let team = if r.team == own { "own" } else { "opponent" };
            let text = format!("True robot {} ({team}) · {}", r.id, pose_text(&r.pose));
            self.hover.push(HoverTarget { centre, radius, text });
        }
        let centre = self.t.to_screen(truth.ball);
        let radius = self.px(league.ball.radius, self.style.min_marker_px);
        self.painter.circle_stroke(centre, radius, Stroke::new(self.style.truth_px, self.style.ball));
        let text = format!("True ball · {} · {:.2} m high", point_text(truth.ball), truth.ball_height);
        self.hover.push(HoverTarget { centre, radius, text });
    }

    /// The topmost (last drawn) target under `pos`.
    fn target_at(&mut self, pos: Pos2) -> Option<String> {
        let slack = self.style.hover_slack_px;
        let i = self.hover.iter().rposition(|h| h.centre.distance(pos) <= h.radius + slack)?;
        Some(self.hover.swap_remove(i).text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable;
    use touchline_agent::frames::Robot;
    use touchline_agent::worldstate::RobotRecord;

    fn robot(id: u8, role: Role, pose: Pose2) -> SharedState {
        SharedState { robot: RobotRecord { id, role, pose, ..Default::default() }, ..Default::default() }
    }

    #[test]
    fn tooltip_names_robot_role_pose_in_degrees() {
        let s = robot(3, Role::Striker, Pose2::new(1.2, -0.4, 45f64.to_radians()));
        assert_eq!(robot_tooltip(&s), "Robot 3 · Striker · (1.20, -0.40) m · 45°");
    }

    #[test]
    fn roles_have_one_letter() {
        assert_eq!(role_abbreviation(Role::Goalie), "G");
        assert_eq!(role_abbreviation(Role::Striker), "S");
        assert_eq!(role_abbreviation(Role::Midfielder), "M");
        assert_eq!(role_abbreviation(Role::None), "");
    }

    fn msl() -> LeagueProfile {
        LeagueProfile::from_toml(include_str!("../../assets/leagues/msl.toml"), "msl.toml").unwrap()
    }

    /// A harness showing one striker on the MSL field, `step_dt` seconds a
    /// frame; its state is the view.
    fn harness<'a>(league: &'a LeagueProfile, striker: &'a SharedState, step_dt: f32) -> Harness<'a, FieldViewState> {
        Harness::builder().with_size(egui::vec2(800.0, 600.0)).with_step_dt(step_dt).build_ui_state(
            move |ui, view: &mut FieldViewState| {
                let scene = FieldScene {
                    league,
                    robots: vec![SceneRobot { state: striker, stale: false, detail: None }],
                    truth: None,
                    focus: None,
                };
                FieldView::new(&scene, FieldLayers::default()).show(ui, view);
            },
            FieldViewState::default(),
        )
    }

    fn transform(h: &Harness<'_, FieldViewState>, league: &LeagueProfile) -> FieldToScreen {
        let rect = h.get_by_label(FIELD_VIEW_LABEL).rect();
        let extent = (league.half_length() + league.field.border, league.half_width() + league.field.border);
        FieldToScreen::fit(rect, extent, h.state())
    }

    #[test]
    fn hovering_a_robot_says_what_it_is() {
        let league = msl();
        let striker = robot(3, Role::Striker, Pose2::new(1.2, -0.4, 45f64.to_radians()));
        // Long frames, so that the tooltip's delay passes.
        let mut h = harness(&league, &striker, 0.25);
        let at = transform(&h, &league).to_screen(striker.robot.pose.position);
        h.hover_at(at);
        h.run();
        h.get_by_label("Robot 3 · Striker · (1.20, -0.40) m · 45°");
    }

    #[test]
    fn drag_pans_zoom_zooms_and_double_click_resets() {
        let league = msl();
        let striker = robot(3, Role::Striker, Pose2::new(1.2, -0.4, 0.0));
        // Short frames, so that two clicks a frame apart count as a double-click.
        let mut h = harness(&league, &striker, 1.0 / 60.0);
        let before = transform(&h, &league);
        let start = before.to_screen(Point2::new(-4.0, 2.0));
        let delta = egui::vec2(60.0, -40.0);
        h.drag_at(start);
        h.step();
        h.hover_at(start + delta * 0.5);
        h.step();
        h.hover_at(start + delta);
        h.step();
        h.drop_at(start + delta);
        h.run();
        let after = transform(&h, &league);
        // Part of the first movement goes to egui's drag threshold; the field
        // follows the pointer from then on.
        assert!(h.state().centre.x < 0.0 && h.state().centre.y < 0.0, "{:?}", h.state());
        assert!((after.to_screen(Point2::new(-4.0, 2.0)) - (start + delta)).length() < 10.0);

        let centre = h.get_by_label(FIELD_VIEW_LABEL).rect().center();
        h.hover_at(centre);
        h.event(egui::Event::Zoom(2.0));
        h.run();
        assert!((h.state().zoom - 2.0).abs() < 1e-3, "{:?}", h.state());

        // Two clicks in consecutive frames make a double-click.
        h.get_by_label(FIELD_VIEW_LABEL).click();
        h.step();
        h.get_by_label(FIELD_VIEW_LABEL).click();
        h.run();
        assert_eq!(*h.state(), FieldViewState::default());
    }

    #[test]
    fn best_ball_is_the_nearest_fresh_sighting() {
        let mut far = robot(1, Role::Striker, Pose2::default());
        far.ball = BallRecord { visible: true, relative: Point2::<Robot>::new(5.0, 0.0), ..Default::default() };
        let mut near = robot(2, Role::Midfielder, Pose2::default());
        near.ball = BallRecord { visible: true, relative: Point2::<Robot>::new(1.0, 1.0), ..Default::default() };
        let mut blind = robot(3, Role::Goalie, Pose2::default());
        blind.ball.visible = false;
        let mut stale = near.clone();
        stale.robot.id = 4;
        stale.ball.relative = Point2::new(0.1, 0.0);
        let rows = [
            SceneRobot { state: &far, stale: false, detail: None },
            SceneRobot { state: &near, stale: false, detail: None },
            SceneRobot { state: &blind, stale: false, detail: None },
            SceneRobot { state: &stale, stale: true, detail: None },
        ];
        assert_eq!(best_ball(&rows).map(|s| s.robot.id), Some(2));
        assert!(best_ball(&rows[2..3]).is_none());
    }
}
