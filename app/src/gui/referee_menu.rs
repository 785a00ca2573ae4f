//! The referee's buttons (MSL RefBox commands): every call of the game, so
//! that any situation can be played out with the team or the embedded match.
//! The menu only asks; the source relays the call to the robots.

use crate::manual_referee::RefereeCall;
use crate::station_view::StationView;
use egui::{Color32, RichText};
use touchline_agent::worldstate::TeamColour;
use touchline_net::refbox::Command;

/// Calls for both teams at once.
const GAME_CALLS: [(Command, &str); 8] = [
    (Command::START, "Start"),
    (Command::STOP, "Stop"),
    (Command::DROP_BALL, "Dropped ball"),
    (Command::FIRST_HALF, "First half"),
    (Command::HALF_TIME, "Half time"),
    (Command::SECOND_HALF, "Second half"),
    (Command::END_GAME, "End of game"),
    (Command::RESET, "Reset"),
];

/// Calls for one team.
const TEAM_CALLS: [(Command, &str); 8] = [
    (Command::KICKOFF, "Kick-off"),
    (Command::FREEKICK, "Free kick"),
    (Command::GOALKICK, "Goal kick"),
    (Command::THROWIN, "Throw-in"),
    (Command::CORNER, "Corner"),
    (Command::PENALTY, "Penalty"),
    (Command::GOAL, "Goal"),
    (Command::SUBGOAL, "Goal taken back"),
];

/// Calls for one robot of a team.
const ROBOT_CALLS: [(Command, &str); 6] = [
    (Command::YELLOW_CARD, "Yellow card"),
    (Command::DOUBLE_YELLOW, "Second yellow"),
    (Command::RED_CARD, "Red card"),
    (Command::REPAIR, "Out for repair"),
    (Command::REPAIR_END, "Back from repair"),
    (Command::SUBSTITUTION, "Substituted back"),
];

#[derive(Default)]
pub struct RefereeMenu {
    calls: Vec<RefereeCall>,
    /// Why the last call was refused.
    pub last_error: Option<String>,
}

impl RefereeMenu {
    pub fn take_calls(&mut self) -> Vec<RefereeCall> {
        std::mem::take(&mut self.calls)
    }

    pub fn ui(&mut self, ui: &mut egui::Ui, view: &StationView) {
        let players = view.league.team_size;
        ui.menu_button("Referee", |ui| {
            for (command, label) in GAME_CALLS {
                if ui.button(label).clicked() {
                    self.calls.push(RefereeCall::both(command));
                }
            }
            ui.separator();
            for (team, name) in [(TeamColour::Cyan, "Cyan"), (TeamColour::Magenta, "Magenta")] {
                ui.menu_button(name, |ui| {
                    for (command, label) in TEAM_CALLS {
                        if ui.button(label).clicked() {
                            self.calls.push(RefereeCall::team(command, team));
                        }
                    }
                    ui.separator();
                    for robot in 1..=players {
                        ui.menu_button(format!("{name} robot {robot}"), |ui| {
                            for (command, label) in ROBOT_CALLS {
                                if ui.button(label).clicked() {
                                    self.calls.push(RefereeCall::robot(command, team, robot));
                                }
                            }
                        });
                    }
                });
            }
        });
        if let Some(e) = &self.last_error {
            ui.label(RichText::new(e).color(Color32::from_rgb(230, 120, 60)));
        }
    }
}
