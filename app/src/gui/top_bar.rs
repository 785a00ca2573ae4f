//! The top bar: layer switches, the referee's call and score, the
//! team network's counters, and the tools in place of the field.

use super::Tool;
use crate::station::view::StationView;
use crate::station::view::referee_text;
use touchline_agent::worldstate::RobotId;
use touchline_widgets::FieldLayers;

/// The status corner: where the view comes from, its time, the robots heard.
pub(super) fn status(ui: &mut egui::Ui, view: &StationView) {
    let heard: Vec<String> = view.robots.keys().map(|id| id.to_string()).collect();
    let robots = if heard.is_empty() { "no robots heard".to_string() } else { format!("robots {}", heard.join(" ")) };
    let source = if view.source.is_empty() { "no source" } else { view.source.as_str() };
    // Right to left: the last label drawn is the leftmost.
    ui.weak(robots);
    ui.separator();
    ui.monospace(format!("{:.1} s", view.time));
    ui.separator();
    ui.label(source);
}

pub(super) fn show(ui: &mut egui::Ui, layers: &mut FieldLayers, focus: &mut Option<RobotId>, view: &StationView) {
    ui.horizontal(|ui| {
        ui.strong("Layers:");
        ui.checkbox(&mut layers.robots, "Robots");
        ui.checkbox(&mut layers.labels, "Labels");
        ui.checkbox(&mut layers.ball, "Ball");
        ui.checkbox(&mut layers.obstacles, "Obstacles");
        ui.add_enabled(view.truth.is_some(), egui::Checkbox::new(&mut layers.ground_truth, "Ground truth"));
        ui.separator();
        match &view.referee {
            Some(signal) => ui.label(referee_text(signal)),
            None => ui.weak("No referee"),
        };
        ui.separator();
        ui.label(format!("Messages: {}", view.messages));
        if let Some(meter) = &view.team_messages {
            // Ours: the team the robots say they play for.
            let team = view.robots.values().next().map_or(Default::default(), |e| e.shared.robot.team);
            let text = meter.text(team);
            if meter.alarming(team) {
                ui.colored_label(ui.visuals().warn_fg_color, text);
            } else {
                ui.label(text);
            }
        }
        let errors = format!("Decode errors: {}", view.decode_errors);
        if view.decode_errors > 0 {
            ui.colored_label(ui.visuals().warn_fg_color, errors)
        } else {
            ui.label(errors)
        };
        ui.separator();
        ui.monospace(format!("t = {:.1} s", view.time));
    });
    ui.horizontal(|ui| {
        ui.strong("World model:");
        ui.checkbox(&mut layers.line_points, "Line points");
        ui.checkbox(&mut layers.ball_measurements, "Ball measurements");
        ui.checkbox(&mut layers.obstacle_limits, "Obstacle limits");
        ui.checkbox(&mut layers.trajectory, "Airborne trajectory");
        ui.separator();
        ui.strong("Play:");
        ui.checkbox(&mut layers.pass_lines, "Pass lines");
        ui.checkbox(&mut layers.covers, "Covers");
        ui.separator();
        egui::ComboBox::from_label("shown").selected_text(focus_text(*focus)).show_ui(ui, |ui| {
            ui.selectable_value(focus, None, focus_text(None));
            for id in view.robots.keys() {
                ui.selectable_value(focus, Some(*id), focus_text(Some(*id)));
            }
        });
        ui.separator();
        ui.label(format!("Details: {}", view.details));
    });
}

/// The tools shown in place of the field.
pub(super) fn tools(ui: &mut egui::Ui, tool: &mut Option<Tool>) {
    ui.strong("Show:");
    ui.selectable_value(tool, None, "Field");
    ui.selectable_value(tool, Some(Tool::SonarLab), "Sonar lab");
    ui.selectable_value(tool, Some(Tool::LobAnalyzer), "Lob analyzer");
}

/// "All robots" or "Robot 3".
fn focus_text(focus: Option<RobotId>) -> String {
    focus.map_or_else(|| "All robots".to_string(), |id| format!("Robot {id}"))
}
