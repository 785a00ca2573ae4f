//! The top bar's "Panels" and "Layout" menus: open or close any panel, add
//! field views and plots, pick a preset, keep one's own layout, and the theme.

use super::dock::{Preset, Tab, Tool, Workspace};
use egui::PopupCloseBehavior;
use egui::containers::menu::{MenuButton, MenuConfig};
use serde::{Deserialize, Serialize};

/// The light or dark look, or whatever the system prefers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Theme {
    #[default]
    Dark,
    Light,
    System,
}

impl Theme {
    pub const ALL: [Theme; 3] = [Theme::Dark, Theme::Light, Theme::System];

    pub fn label(self) -> &'static str {
        match self {
            Theme::Dark => "Dark",
            Theme::Light => "Light",
            Theme::System => "Follow the system",
        }
    }

    pub fn preference(self) -> egui::ThemePreference {
        match self {
            Theme::Dark => egui::ThemePreference::Dark,
            Theme::Light => egui::ThemePreference::Light,
            Theme::System => egui::ThemePreference::System,
        }
    }
}

/// What the menus asked for this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MenuAction {
    Open(Tab),
    Close(Tab),
    NewField,
    NewPlot,
    Preset(Preset),
    SaveMine,
    RestoreMine,
}

/// Several switches in a row: only a click outside closes the menu.
fn sticky() -> MenuConfig {
    MenuConfig::new().close_behavior(PopupCloseBehavior::CloseOnClickOutside)
}

/// "Panels": every panel with whether it is open; a click opens (or brings
/// forward) or closes it.
pub fn panels_menu(ui: &mut egui::Ui, workspace: &Workspace, actions: &mut Vec<MenuAction>) {
    MenuButton::new("Panels").config(sticky()).ui(ui, |ui| {
        let mut entry = |ui: &mut egui::Ui, tab: Tab, hint: &str| {
            let mut open = workspace.is_open(tab);
            if ui.checkbox(&mut open, tab.title()).on_hover_text(hint).changed() {
                actions.push(if open { MenuAction::Open(tab) } else { MenuAction::Close(tab) });
            }
        };
        for n in workspace.fields() {
            entry(ui, Tab::Field(n), "A field view with its own layers");
        }
        for tab in Tab::SINGLE {
            entry(ui, tab, "");
        }
        for n in workspace.plots() {
            entry(ui, Tab::Plot(n), "Any number over time");
        }
        ui.separator();
        for tool in Tool::ALL {
            entry(ui, Tab::Tool(tool), tool.hint());
        }
        ui.separator();
        if ui.button("New field view").on_hover_text("Another field, for example one per robot's layers").clicked() {
            actions.push(MenuAction::NewField);
        }
        if ui.button("New plot").on_hover_text("Plot any number a robot or the team sends").clicked() {
            actions.push(MenuAction::NewPlot);
        }
    });
}

/// "Layout": the presets, the operator's own layout, and the theme.
pub fn layout_menu(ui: &mut egui::Ui, has_mine: bool, theme: &mut Theme, actions: &mut Vec<MenuAction>) {
    MenuButton::new("Layout").config(sticky()).ui(ui, |ui| {
        for preset in Preset::ALL {
            if ui.button(preset.title()).on_hover_text(preset.hint()).clicked() {
                actions.push(MenuAction::Preset(preset));
                ui.close();
            }
        }
        ui.separator();
        if ui.button("Save as my layout").on_hover_text("Keep this arrangement to come back to").clicked() {
            actions.push(MenuAction::SaveMine);
            ui.close();
        }
        if ui
            .add_enabled(has_mine, egui::Button::new("My layout"))
            .on_hover_text("The arrangement saved last")
            .clicked()
        {
            actions.push(MenuAction::RestoreMine);
            ui.close();
        }
        ui.separator();
        for t in Theme::ALL {
            ui.radio_value(theme, t, t.label());
        }
    });
}
