//! The top bar's game state and counters: the referee's call and score, the
//! team network's counters, and in the corner where the view comes from,
//! its clock and the robots heard.

use crate::station::view::StationView;
use crate::station::view::referee_text;

/// The game and the team network's counters.
pub(super) fn game(ui: &mut egui::Ui, view: &StationView) {
    match &view.referee {
        Some(signal) => ui.label(referee_text(signal)),
        None => ui.weak("No referee"),
    };
    ui.separator();
    ui.label(format!("{} messages", view.messages))
        .on_hover_text(format!("Shared states heard; world-model details: {}", view.details));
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
    let errors = format!("{} decode errors", view.decode_errors);
    let label =
        if view.decode_errors > 0 { ui.colored_label(ui.visuals().warn_fg_color, errors) } else { ui.label(errors) };
    label.on_hover_text("Datagrams dropped as malformed");
}

/// The status corner: where the view comes from, its time, the robots heard.
pub(super) fn status(ui: &mut egui::Ui, view: &StationView) {
    let heard: Vec<String> = view.robots.keys().map(|id| id.to_string()).collect();
    let robots = if heard.is_empty() { "no robots heard".to_string() } else { format!("robots {}", heard.join(" ")) };
    let source = if view.source.is_empty() { "no source" } else { view.source.as_str() };
    // Right to left: the last label drawn is the leftmost.
    ui.weak(robots);
    ui.separator();
    ui.monospace(format!("t = {:.1} s", view.time));
    ui.separator();
    ui.label(source);
}
