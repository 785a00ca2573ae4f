//! The top bar's game state and counters: the referee's call and score, the
//! team network's counters, and in the corner where the view comes from,
//! its clock and the robots heard.

use crate::station::view::StationView;
use crate::station::view::referee_text;

/// The player's or a drop's last word, the game and the team network's
/// counters, in one line cut short (whole on hover) where the window is
/// narrow, so that they never run under the status corner.
pub(super) fn game(ui: &mut egui::Ui, view: &StationView, notes: &[(&str, bool)]) {
    let visuals = ui.visuals();
    let (normal, weak, warn) = (visuals.text_color(), visuals.weak_text_color(), visuals.warn_fg_color);
    let mut parts: Vec<(String, egui::Color32)> =
        notes.iter().map(|(text, bad)| (text.to_string(), if *bad { warn } else { weak })).collect();
    parts.push(match &view.referee {
        Some(signal) => (referee_text(signal), normal),
        None => ("No referee".into(), weak),
    });
    parts.push((format!("{} messages", view.messages), normal));
    let errors = view.decode_errors;
    parts.push((format!("{errors} decode errors"), if errors > 0 { warn } else { normal }));
    if let Some(meter) = &view.team_messages {
        // Ours: the team the robots say they play for.
        let team = view.robots.values().next().map_or(Default::default(), |e| e.shared.robot.team);
        parts.push((meter.text(team), if meter.alarming(team) { warn } else { normal }));
    }
    let font = egui::TextStyle::Body.resolve(ui.style());
    let mut job = egui::text::LayoutJob::default();
    for (k, (text, colour)) in parts.iter().enumerate() {
        if k > 0 {
            job.append(PART_GAP, 0.0, egui::TextFormat::simple(font.clone(), weak));
        }
        job.append(text, 0.0, egui::TextFormat::simple(font.clone(), *colour));
    }
    let whole: Vec<&str> = parts.iter().map(|(t, _)| t.as_str()).collect();
    let hover = format!(
        "{}\nMessages: shared states heard; world-model details {}. Decode errors: datagrams dropped as malformed.",
        whole.join(PART_GAP),
        view.details
    );
    ui.add(egui::Label::new(job).truncate()).on_hover_text(hover);
}

/// Between the top bar's parts.
const PART_GAP: &str = "  ·  ";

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
