//! The referee's buttons of the station's league: every MSL RefBox command,
//! or every SPL GameController signal (game states, set plays, the kicking
//! team, goals, the half, and each robot's penalties), so that any situation
//! can be played out with the team or the embedded match. The menu only
//! asks; the source relays the call to the robots.

use crate::referee::manual::RefereeCall;
use crate::referee::spl::SplCall;
use crate::station::view::StationView;
use egui::{Color32, RichText};
use touchline_agent::league::League;
use touchline_agent::worldstate::TeamColour;
use touchline_net::referee::gamecontroller::{Penalty, SetPlay, State};
use touchline_net::referee::refbox::Command;

/// SPL game states, in the GameController's order of play.
const SPL_STATES: [(State, &str); 6] = [
    (State::INITIAL, "Initial"),
    (State::STANDBY, "Standby"),
    (State::READY, "Ready"),
    (State::SET, "Set"),
    (State::PLAYING, "Playing"),
    (State::FINISHED, "Finished"),
];

/// SPL set plays for one team.
const SPL_SET_PLAYS: [(SetPlay, &str); 5] = [
    (SetPlay::GOAL_KICK, "Goal kick"),
    (SetPlay::PUSHING_FREE_KICK, "Pushing free kick"),
    (SetPlay::CORNER_KICK, "Corner kick"),
    (SetPlay::KICK_IN, "Kick-in"),
    (SetPlay::PENALTY_KICK, "Penalty kick"),
];

/// SPL penalties the referee gives one robot (v18; SUBSTITUTE is the team's choice, not a call).
const SPL_PENALTIES: [(Penalty, &str); 12] = [
    (Penalty::ILLEGAL_BALL_CONTACT, "Illegal ball contact"),
    (Penalty::PLAYER_PUSHING, "Player pushing"),
    (Penalty::ILLEGAL_MOTION_IN_SET, "Illegal motion in set"),
    (Penalty::INACTIVE_PLAYER, "Inactive player"),
    (Penalty::ILLEGAL_POSITION, "Illegal position"),
    (Penalty::LEAVING_THE_FIELD, "Leaving the field"),
    (Penalty::REQUEST_FOR_PICKUP, "Request for pickup"),
    (Penalty::LOCAL_GAME_STUCK, "Local game stuck"),
    (Penalty::ILLEGAL_POSITION_IN_SET, "Illegal position in set"),
    (Penalty::PLAYER_STANCE, "Player stance"),
    (Penalty::ILLEGAL_MOTION_IN_STANDBY, "Illegal motion in standby"),
    (Penalty::MANUAL, "Manual penalty"),
];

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
        match view.league.league {
            League::Msl => self.refbox_ui(ui, view),
            League::Spl | League::Hsl => self.gamecontroller_ui(ui, view),
        }
        if let Some(e) = &self.last_error {
            ui.label(RichText::new(e).color(Color32::from_rgb(230, 120, 60)));
        }
    }

    /// The SPL GameController's buttons.
    fn gamecontroller_ui(&mut self, ui: &mut egui::Ui, view: &StationView) {
        let players = view.league.team_size;
        let mut push = |call| self.calls.push(RefereeCall::spl(call));
        ui.menu_button("Referee", |ui| {
            for (state, label) in SPL_STATES {
                if ui.button(label).clicked() {
                    push(SplCall::State(state));
                }
            }
            ui.separator();
            for (first, label) in [(true, "First half"), (false, "Second half")] {
                if ui.button(label).clicked() {
                    push(SplCall::Half { first });
                }
            }
            ui.separator();
            for (team, name) in [(TeamColour::Cyan, "Cyan"), (TeamColour::Magenta, "Magenta")] {
                ui.menu_button(format!("{name} team"), |ui| {
                    if ui.button("Kicking team").clicked() {
                        push(SplCall::KickingTeam(team));
                    }
                    if ui.button("Goal").clicked() {
                        push(SplCall::Goal(team));
                    }
                    ui.separator();
                    for (set_play, label) in SPL_SET_PLAYS {
                        if ui.button(label).clicked() {
                            push(SplCall::SetPlay { team, set_play });
                        }
                    }
                    ui.separator();
                    for robot in 1..=players {
                        ui.menu_button(format!("{name} robot {robot}"), |ui| {
                            for (penalty, label) in SPL_PENALTIES {
                                if ui.button(label).clicked() {
                                    push(SplCall::Penalise { team, robot, penalty });
                                }
                            }
                            ui.separator();
                            if ui.button("Unpenalise").clicked() {
                                push(SplCall::Unpenalise { team, robot });
                            }
                        });
                    }
                });
            }
        });
    }

    /// The MSL RefBox's buttons.
    fn refbox_ui(&mut self, ui: &mut egui::Ui, view: &StationView) {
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
    }
}
