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
use touchline_net::referee::gamecontroller::{GcVersion, Penalty, SetPlay, State};
use touchline_net::referee::refbox::Command;

/// A GameController name for people: "PUSHING_FREE_KICK" → "Pushing free kick".
fn label(name: &str) -> String {
    let lower = name.to_lowercase().replace('_', " ");
    let mut chars = lower.chars();
    chars.next().map_or_else(String::new, |c| c.to_uppercase().chain(chars).collect())
}

/// The GameController version the station's referee speaks for `league`:
/// the league's newest.
fn version_of(league: &touchline_agent::league::LeagueProfile) -> GcVersion {
    league
        .referee
        .gamecontroller_versions
        .iter()
        .filter_map(|&v| GcVersion::from_number(v))
        .max()
        .unwrap_or(GcVersion::V18)
}

/// The penalties a referee gives one robot in `version`: not a substitute
/// (the team's choice), and not cautions or sending off, which have their own calls.
fn penalties(version: GcVersion) -> impl Iterator<Item = Penalty> {
    Penalty::of(version)
        .filter(|p| !matches!(p, Penalty::NONE | Penalty::SUBSTITUTE | Penalty::CAUTIONED | Penalty::SENT_OFF))
}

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
        let version = version_of(&view.league);
        let mut push = |call| self.calls.push(RefereeCall::spl(call));
        ui.menu_button("Referee", |ui| {
            ui.label(RichText::new(format!("GameController v{version}")).weak());
            for state in State::of(version) {
                if ui.button(label(&format!("{state:?}"))).clicked() {
                    push(SplCall::State(state));
                }
            }
            if version.is_hsl() {
                ui.separator();
                for (on, text) in [(true, "Stop play"), (false, "Resume play")] {
                    if ui.button(text).clicked() {
                        push(SplCall::Stop(on));
                    }
                }
            }
            ui.separator();
            for (first, text) in [(true, "First half"), (false, "Second half")] {
                if ui.button(text).clicked() {
                    push(SplCall::Half { first });
                }
            }
            if ui.button("Penalty shoot-out").clicked() {
                push(SplCall::ShootOut);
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
                    for set_play in SetPlay::of(version).filter(|p| *p != SetPlay::NONE) {
                        if ui.button(label(&format!("{set_play:?}"))).clicked() {
                            push(SplCall::SetPlay { team, set_play });
                        }
                    }
                    ui.separator();
                    for robot in 1..=players {
                        ui.menu_button(format!("{name} robot {robot}"), |ui| {
                            for penalty in penalties(version) {
                                if ui.button(label(&format!("{penalty:?}"))).clicked() {
                                    push(SplCall::Penalise { team, robot, penalty });
                                }
                            }
                            ui.separator();
                            if ui.button("Unpenalise").clicked() {
                                push(SplCall::Unpenalise { team, robot });
                            }
                            if version.is_hsl() {
                                ui.separator();
                                if ui.button("Caution").clicked() {
                                    push(SplCall::Caution { team, robot });
                                }
                                if version == GcVersion::V19 && ui.button("Warning").clicked() {
                                    push(SplCall::Warn { team, robot });
                                }
                                if ui.button("Send off").clicked() {
                                    push(SplCall::SendOff { team, robot });
                                }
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
