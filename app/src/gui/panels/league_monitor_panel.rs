//! The League monitor panel (DESIGN.md "GameController monitor side"): the
//! game line from the GameController's true data (state, clocks, set play,
//! kicking team, each team's budget and largest message), a table of both
//! teams' robots from their forwarded status packets, and the robots on a
//! small field, the second team turned to attack the other way.

use crate::gui::Panel;
use crate::station::league_monitor::{GameLine, LeagueMonitorView, MonitorRobot};
use crate::station::view::StationView;
use egui::{Align2, Color32, FontId, Pos2, Rect, Sense, Stroke};
use std::f64::consts::TAU;
use touchline_agent::frames::{Point2, Vec2};
use touchline_agent::league::{LeagueProfile, LineFeature};
use touchline_net::referee::gamecontroller::{Colour, Penalty};
use touchline_widgets::{FieldStyle, FieldToScreen, FieldViewState};

/// Accessible name of the robots' table, so tests can find it.
pub const LEAGUE_MONITOR_TABLE_LABEL: &str = "League monitor robots";
/// Accessible name of the small field.
pub const LEAGUE_MONITOR_FIELD_LABEL: &str = "League monitor field";
/// The table's share of the panel's width; the field takes the rest.
const TABLE_SHARE: f32 = 0.55;
/// Robots and numbers drawn at least this big, points.
const MIN_ROBOT_PX: f32 = 7.0;
const NUMBER_FONT_PX: f32 = 11.0;
/// A robot silent this long is drawn faded, s (the league's slowest status rate is 0.5 Hz).
const SILENT_AFTER_S: f64 = 2.0;
const DEG_PER_RAD: f64 = 180.0 / std::f64::consts::PI;

pub struct LeagueMonitorPanel {
    /// The field the league plays on: the SPL's, whatever league the station serves.
    field: Option<LeagueProfile>,
    style: FieldStyle,
}

impl Default for LeagueMonitorPanel {
    fn default() -> Self {
        let field =
            LeagueProfile::from_toml(crate::runtime::match_run::BUILTIN_SPL_LEAGUE, "assets/leagues/spl.toml").ok();
        Self { field, style: FieldStyle::default() }
    }
}

impl Panel for LeagueMonitorPanel {
    fn title(&self) -> &str {
        "League monitor"
    }

    fn ui(&mut self, ui: &mut egui::Ui, view: &StationView) {
        ui.heading(self.title());
        let Some(m) = &view.league_monitor else {
            ui.label("Not monitoring a GameController: start the station with --monitor GC_ADDR.");
            return;
        };
        game_lines(ui, m);
        ui.separator();
        let league = self.field.as_ref().unwrap_or(view.league.as_ref());
        let size = ui.available_size();
        ui.horizontal_top(|ui| {
            let table = egui::vec2(size.x * TABLE_SHARE, size.y);
            ui.allocate_ui_with_layout(table, egui::Layout::top_down(egui::Align::Min), |ui| {
                egui::ScrollArea::both().id_salt("league_monitor_table").show(ui, |ui| robot_table(ui, m));
            });
            ui.separator();
            draw_field(ui, m, league, &self.style);
        });
    }
}

fn game_lines(ui: &mut egui::Ui, m: &LeagueMonitorView) {
    let asking = m.gamecontroller.as_deref().map_or(String::new(), |gc| format!("GameController {gc} · "));
    match &m.control {
        Some((c, _)) => {
            let line = GameLine::of(c);
            ui.strong(format!("{} · v{} · packet {}", line.text(), line.version, line.packet_number));
        }
        None => {
            ui.strong("No control packet yet");
        }
    }
    ui.horizontal_wrapped(|ui| {
        for team in m.teams() {
            let messages = m.team_messages.get(&team).copied().unwrap_or_default();
            let budget = m.budget(team).map_or("budget ?".to_string(), |b| format!("budget {b}"));
            let score = m
                .control
                .as_ref()
                .and_then(|(c, _)| c.team(team))
                .map_or(String::new(), |t| format!(" · score {}", t.score));
            let largest = if messages.messages > 0 {
                format!(" · largest {} B of {}", messages.largest_bytes, messages.messages)
            } else {
                String::new()
            };
            ui.label(format!("Team {team}: {budget}{largest}{score}"));
            ui.separator();
        }
    });
    ui.horizontal_wrapped(|ui| {
        ui.weak(format!(
            "{asking}{} requests · {} control, {} status packets",
            m.requests_sent, m.control_packets, m.status_packets
        ));
        let errors = format!("Decode errors: {}", m.decode_errors());
        if m.decode_errors() > 0 {
            ui.colored_label(ui.visuals().warn_fg_color, errors);
        } else {
            ui.weak(errors);
        }
    });
}

fn penalty_text(p: Option<(Penalty, u8)>) -> String {
    match p {
        None => "?".into(),
        Some((Penalty::NONE, _)) => "—".into(),
        Some((p, 0)) => format!("{p:?}"),
        Some((p, s)) => format!("{p:?} {s} s"),
    }
}

fn robot_table(ui: &mut egui::Ui, m: &LeagueMonitorView) {
    let grid = egui::Grid::new("league_monitor_robots").striped(true).num_columns(9).show(ui, |ui| {
        for h in ["Team", "#", "IP", "x, y (m)", "θ (°)", "Fallen", "Ball (m) · age", "Penalty", "Heard"] {
            ui.strong(h);
        }
        ui.end_row();
        for r in m.robots.values() {
            ui.label(r.team.to_string());
            ui.label(r.player.to_string());
            ui.monospace(r.ip.to_string());
            ui.monospace(format!("{:+.2}, {:+.2}", r.pose.position.x, r.pose.position.y));
            ui.monospace(format!("{:+.0}", r.pose.heading * DEG_PER_RAD));
            if r.fallen {
                ui.colored_label(ui.visuals().warn_fg_color, "fallen");
            } else {
                ui.label("");
            }
            match r.ball {
                Some(b) => ui.monospace(format!("{:+.2}, {:+.2} · {:.1} s", b.x, b.y, r.ball_age_s)),
                None => ui.weak("never seen"),
            };
            ui.label(penalty_text(r.penalty));
            let age = r.age(m.time);
            let heard = format!("{age:.1} s ago");
            if age > SILENT_AFTER_S {
                ui.colored_label(ui.visuals().warn_fg_color, heard);
            } else {
                ui.label(heard);
            }
            ui.end_row();
        }
    });
    grid.response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Grid, true, LEAGUE_MONITOR_TABLE_LABEL));
    if m.robots.is_empty() {
        ui.weak("No status packet yet.");
    }
}

/// Above this brightness a robot's number is drawn dark, below it light.
const HALF_LUMA: u32 = 128;

/// Perceived brightness, 0..=255 (ITU-R BT.601 weights).
fn luma(c: Color32) -> u32 {
    (299 * u32::from(c.r()) + 587 * u32::from(c.g()) + 114 * u32::from(c.b())) / 1000
}

/// A jersey colour on screen.
fn jersey(c: Colour) -> Color32 {
    match c {
        Colour::BLUE => Color32::from_rgb(40, 90, 220),
        Colour::RED => Color32::from_rgb(220, 40, 40),
        Colour::YELLOW => Color32::from_rgb(240, 210, 40),
        Colour::BLACK => Color32::from_rgb(25, 25, 25),
        Colour::WHITE => Color32::from_rgb(245, 245, 245),
        Colour::GREEN => Color32::from_rgb(40, 170, 60),
        Colour::ORANGE => Color32::from_rgb(250, 140, 20),
        Colour::PURPLE => Color32::from_rgb(140, 60, 200),
        Colour::BROWN => Color32::from_rgb(130, 80, 40),
        Colour::GRAY => Color32::from_rgb(140, 140, 140),
    }
}

/// The robot's fill: its team's jersey (keeper's for the keeper), else the
/// field view's team colours by the team's place in the packet.
fn fill(m: &LeagueMonitorView, r: &MonitorRobot, style: &FieldStyle) -> Color32 {
    let team = m.control.as_ref().and_then(|(c, _)| c.team(r.team));
    match team {
        Some(t) if t.goalkeeper == r.player => jersey(t.goalkeeper_colour),
        Some(t) => jersey(t.field_player_colour),
        None if m.teams().first() == Some(&r.team) => style.cyan,
        None => style.magenta,
    }
}

fn draw_field(ui: &mut egui::Ui, m: &LeagueMonitorView, league: &LeagueProfile, style: &FieldStyle) {
    let f = &league.field;
    let extent = (league.half_length() + f.border, league.half_width() + f.border);
    let width = ui.available_width();
    let height = (width * (extent.1 / extent.0) as f32).min(ui.available_height());
    let (response, painter) = ui.allocate_painter(egui::vec2(width, height), Sense::hover());
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Canvas, true, LEAGUE_MONITOR_FIELD_LABEL));
    let t = FieldToScreen::fit(response.rect, extent, &FieldViewState::default());
    let at = |x: f64, y: f64| t.to_screen(Point2::new(x, y));
    painter.rect_filled(response.rect, 0.0, style.carpet);
    let line = Stroke::new(t.len_to_screen(f.line_width).max(style.min_line_px), style.line);
    let hl = league.half_length();
    for side in [-1.0, 1.0] {
        let goal =
            Rect::from_two_pos(at(side * hl, -f.goal_width / 2.0), at(side * (hl + f.goal_depth), f.goal_width / 2.0));
        painter.rect_stroke(goal, 0.0, line, egui::StrokeKind::Middle);
    }
    for feature in league.line_features() {
        match feature {
            LineFeature::Segment { a, b } => {
                painter.line_segment([t.to_screen(a), t.to_screen(b)], line);
            }
            LineFeature::Arc { centre, radius, start, sweep } => {
                let n = ((sweep / TAU) * style.arc_segments as f64).ceil().max(2.0) as usize;
                let points: Vec<Pos2> = (0..=n)
                    .map(|i| t.to_screen(centre + Vec2::from_angle(start + sweep * i as f64 / n as f64) * radius))
                    .collect();
                painter.add(egui::Shape::line(points, line));
            }
        }
    }
    let radius = t.len_to_screen(league.robot.radius).max(MIN_ROBOT_PX);
    for r in m.robots.values() {
        let pose = m.common_pose(r);
        let centre = t.to_screen(pose.position);
        if let Some(ball) = r.ball {
            painter.circle_filled(t.to_screen(pose.to_field(ball)), radius * 0.4, style.ball);
        }
        let penalised = r.penalty.is_some_and(|(p, _)| p.keeps_off());
        let silent = r.age(m.time) > SILENT_AFTER_S;
        let body = if penalised || silent { style.stale_fill } else { fill(m, r, style) };
        let outline = if r.fallen { ui.visuals().warn_fg_color } else { style.robot_outline };
        painter.circle(centre, radius, body, Stroke::new(style.outline_px * if r.fallen { 2.0 } else { 1.0 }, outline));
        let heading = t.vec_to_screen(Vec2::from_angle(pose.heading)) / t.scale().max(f32::EPSILON);
        let (from, to) = style.heading_line;
        painter.line_segment(
            [centre + heading * radius * from, centre + heading * radius * to],
            Stroke::new(style.outline_px, outline),
        );
        let text = if luma(body) > HALF_LUMA { style.robot_text } else { style.line };
        painter.text(centre, Align2::CENTER_CENTER, r.player.to_string(), FontId::proportional(NUMBER_FONT_PX), text);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gui::{league_monitor_demo, league_monitor_harness};
    use egui_kittest::kittest::Queryable;

    fn view(monitor: Option<LeagueMonitorView>) -> StationView {
        let mut v = StationView::empty(crate::setup::Setup::load(None).unwrap().profile);
        v.league_monitor = monitor;
        v
    }

    #[test]
    fn the_game_line_and_both_teams_robots_are_shown() {
        let harness =
            league_monitor_harness(LeagueMonitorPanel::default(), view(Some(league_monitor_demo())), (1200, 600));
        harness.get_by_label(LEAGUE_MONITOR_TABLE_LABEL);
        harness.get_by_label(LEAGUE_MONITOR_FIELD_LABEL);
        harness.get_by_label("PLAYING · 6:52 · CORNER_KICK 0:18 · kick: team 12 · v20 · packet 117");
        harness.get_by_label("Team 12: budget 11902 · largest 400 B of 3 · score 0");
        harness.get_by_label("PUSHING 23 s");
        assert_eq!(harness.get_all_by_label("127.0.12.5").count(), 1);
        assert_eq!(harness.get_all_by_label("fallen").count(), 1);
    }

    #[test]
    fn a_station_that_does_not_monitor_says_how_to() {
        let harness = league_monitor_harness(LeagueMonitorPanel::default(), view(None), (800, 400));
        harness.get_by_label("Not monitoring a GameController: start the station with --monitor GC_ADDR.");
    }

    #[test]
    fn penalties_read_as_the_gamecontroller_names_them() {
        assert_eq!(penalty_text(None), "?");
        assert_eq!(penalty_text(Some((Penalty::NONE, 0))), "—");
        assert_eq!(penalty_text(Some((Penalty::PICK_UP, 0))), "PICK_UP");
        assert_eq!(penalty_text(Some((Penalty::PUSHING, 9))), "PUSHING 9 s");
    }
}
