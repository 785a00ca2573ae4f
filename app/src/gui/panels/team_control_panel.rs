//! Team control (thesis §6.1.1): the team colour, the goal side, the
//! formation (§3.2.1.4), the virtual ON/OFF switch of each robot and of all, and a role fixed for
//! tests. The panel only asks; each row says whether the robot's own record
//! shows it took what was asked.

use crate::gui::Panel;
use crate::remote::team_control::ControlCommand;
use crate::station::view::StationView;
use egui::{Color32, RichText};
use touchline_agent::play::formation::FormationName;
use touchline_agent::worldstate::{GoalColour, Role, TeamColour};
// egui's Role names widget kinds; the robot's Role is the worldstate one.
use egui::Role as WidgetRole;

/// Roles an operator may fix; the rest come from the situation.
const FIXABLE_ROLES: [Role; 3] = [Role::Goalie, Role::Striker, Role::Midfielder];

#[derive(Default)]
pub struct TeamControlPanel {
    /// The operator's actions since the app last took them.
    commands: Vec<ControlCommand>,
}

impl TeamControlPanel {
    /// The operator's actions, for the source to carry out.
    pub fn take_commands(&mut self) -> Vec<ControlCommand> {
        std::mem::take(&mut self.commands)
    }
}

impl Panel for TeamControlPanel {
    fn title(&self) -> &str {
        "Team control"
    }

    fn ui(&mut self, ui: &mut egui::Ui, view: &StationView) {
        let first = view.robots.values().next().map(|e| e.shared.robot);
        ui.horizontal(|ui| {
            if ui.button("All ON").clicked() {
                self.commands.push(ControlCommand::Running { robot: None, on: true });
            }
            if ui.button("All OFF").clicked() {
                self.commands.push(ControlCommand::Running { robot: None, on: false });
            }
        });
        // Wraps in a narrow dock rather than hiding the goal colours.
        ui.horizontal_wrapped(|ui| {
            let team = first.map(|r| r.team);
            for (t, name) in [(TeamColour::Cyan, "Cyan"), (TeamColour::Magenta, "Magenta")] {
                if ui.selectable_label(team == Some(t), name).clicked() {
                    self.commands.push(ControlCommand::Team(t));
                }
            }
            ui.separator();
            ui.label("defends");
            let goal = first.map(|r| r.goal);
            for (g, name) in [(GoalColour::Yellow, "Yellow"), (GoalColour::Blue, "Blue")] {
                if ui.selectable_label(goal == Some(g), name).clicked() {
                    self.commands.push(ControlCommand::Goal(g));
                }
            }
        });
        ui.horizontal(|ui| {
            ui.label("formation");
            let playing = first.and_then(|r| view.control.formation_of(&r)).unwrap_or("—").to_string();
            let combo = egui::ComboBox::from_id_salt("formation").selected_text(playing.as_str()).show_ui(ui, |ui| {
                for name in view.control.formations() {
                    if ui.selectable_label(*name == playing, name.as_str()).clicked()
                        && let Ok(f) = FormationName::new(name)
                    {
                        self.commands.push(ControlCommand::Formation(f));
                    }
                }
            });
            combo.response.widget_info(|| egui::WidgetInfo::labeled(WidgetRole::ComboBox, true, "Formation"));
        });
        if view.robots.is_empty() {
            ui.label("No robots heard yet.");
            return;
        }
        egui::Grid::new("team_control").striped(true).num_columns(4).show(ui, |ui| {
            for h in ["Robot", "ON", "Fixed role", "Robot says"] {
                ui.strong(h);
            }
            ui.end_row();
            for (&id, entry) in &view.robots {
                let record = &entry.shared.robot;
                ui.label(format!("#{id}"));
                let mut on = record.flags.running;
                let switch = ui.checkbox(&mut on, "ON").on_hover_text("The robot's virtual ON/OFF switch");
                let name = format!("Robot {id} ON");
                switch.widget_info(|| egui::WidgetInfo::selected(WidgetRole::CheckBox, true, on, &name));
                if switch.changed() {
                    self.commands.push(ControlCommand::Running { robot: Some(id), on });
                }
                let fixed = record.flags.role_forced.then_some(record.role);
                let label = fixed.map_or("Auto", Role::name);
                let combo = egui::ComboBox::from_id_salt(("fixed_role", id)).selected_text(label).show_ui(ui, |ui| {
                    if ui.selectable_label(fixed.is_none(), "Auto").clicked() {
                        self.commands.push(ControlCommand::ForcedRole { robot: id, role: None });
                    }
                    for role in FIXABLE_ROLES {
                        if ui.selectable_label(fixed == Some(role), role.name()).clicked() {
                            self.commands.push(ControlCommand::ForcedRole { robot: id, role: Some(role) });
                        }
                    }
                });
                // Named for screen readers and tests, without a visible label.
                let name = format!("Fixed role of robot {id}");
                combo.response.widget_info(|| egui::WidgetInfo::labeled(WidgetRole::ComboBox, true, &name));
                if !view.control.is_active() {
                    ui.label("—");
                } else if view.control.taken(record) {
                    ui.label(RichText::new("took it").color(Color32::from_rgb(90, 180, 90)));
                } else {
                    ui.label(RichText::new("pending").color(Color32::from_rgb(230, 160, 40)))
                        .on_hover_text("Its record does not show the set-up yet");
                }
                ui.end_row();
            }
        });
    }
}
