//! The robot inspector: every field of one robot's record as the station
//! last heard it, with its anomalies spelled out.

use crate::station::view::RobotEntry;
use egui::{Grid, RichText, Ui};
use touchline_agent::worldstate::{GoalColour, PassLine, TeamColour};
use touchline_widgets::team_table::{TeamRow, TeamTableStyle, anomalies};

fn yes(b: bool) -> &'static str {
    if b { "yes" } else { "no" }
}

/// Draws `entry`; returns whether the operator closed the inspector.
pub fn show(ui: &mut Ui, entry: &RobotEntry) -> bool {
    let s = &entry.shared;
    let r = &s.robot;
    let mut close = false;
    ui.horizontal(|ui| {
        ui.heading(format!("Robot {} inspector", r.id));
        close = ui.button("Close").clicked();
    });
    let row = TeamRow { state: s, staleness_ms: entry.staleness_ms };
    let style = TeamTableStyle::default();
    for a in anomalies(&row, &style) {
        let colour = style.anomaly_colour(a, ui);
        ui.label(RichText::new(a.explanation()).color(colour));
    }
    egui::ScrollArea::vertical().show(ui, |ui| {
        Grid::new(("inspector", r.id)).striped(true).num_columns(2).show(ui, |ui| {
            let mut field = |name: &str, value: String| {
                ui.label(name);
                ui.monospace(value);
                ui.end_row();
            };
            let team = match r.team {
                TeamColour::Cyan => "cyan",
                TeamColour::Magenta => "magenta",
            };
            let goal = match r.goal {
                GoalColour::Yellow => "yellow",
                GoalColour::Blue => "blue",
            };
            field("Team, defends", format!("{team}, {goal} goal"));
            field("Role", r.role.name().to_string());
            field("Behaviour", r.behaviour.name().to_string());
            field("Pose x, y", format!("{:.3} m, {:.3} m", r.pose.position.x, r.pose.position.y));
            field("Heading", format!("{:.1}°", r.pose.heading.to_degrees()));
            let v = r.velocity;
            field("Velocity", format!("{:.2}, {:.2} m/s, {:.1}°/s", v.linear.x, v.linear.y, v.angular.to_degrees()));
            field("ON", yes(r.flags.running).into());
            field("Role fixed", yes(r.flags.role_forced).into());
            field("Coached", yes(r.flags.coached).into());
            field("Fallen", yes(r.flags.fallen).into());
            field("Localization lost", yes(r.flags.lost).into());
            field("Heading mismatch", yes(r.flags.heading_mismatch).into());
            field("Localization fit", format!("{:.0} %", r.localization_quality * 100.0));
            field("Battery", format!("{:.0} %", r.battery * 100.0));
            let b = &s.ball;
            field("Ball", format!("{:.2}, {:.2} m", b.position.x, b.position.y));
            field("Ball, robot frame", format!("{:.2}, {:.2} m", b.relative.x, b.relative.y));
            field("Ball velocity", format!("{:.2}, {:.2} m/s", b.velocity.x, b.velocity.y));
            field("Ball seen, held", format!("{}, {}", yes(b.visible), yes(b.engaged)));
            let seen = s.obstacles.iter().filter(|o| o.seen).count();
            field("Obstacles", format!("{} ({seen} its own)", s.obstacles.len()));
            let c = &s.coordination;
            let line = match c.pass_line {
                PassLine::None => "—",
                PassLine::Free => "free",
                PassLine::Occupied => "occupied",
            };
            field("Pass line", line.into());
            field("Passes to", c.pass_to.map_or("—".into(), |id| format!("robot {id}")));
            field("Covers track", c.covering.map_or("—".into(), |t| t.to_string()));
            field("Agent time, cycle", format!("{:.2} s, {}", s.agent_time, s.cycle));
            field("Messages", entry.messages.to_string());
            field("Age, latency", format!("{:.0} ms, {:.1} ms", entry.staleness_ms, entry.latency_ms));
            field("Detail", if entry.detail.is_some() { "received".into() } else { "none yet".into() });
        });
    });
    close
}
