//! The basestation's docked layout and theme: which panels are docked
//! around the field and how big, remembered between runs, and a command to
//! put everything back as it was first.

use egui::PopupCloseBehavior;
use egui::containers::menu::{MenuButton, MenuConfig};
use serde::{Deserialize, Serialize};

/// Height the team dock starts with: a header and a full MSL team.
const TEAM_DOCK_HEIGHT: f32 = 180.0;
const INSPECTOR_WIDTH: f32 = 320.0;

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

/// Which panels are docked and their sizes, in points.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Layout {
    /// The team table docked under the field.
    pub team_table: bool,
    /// Team control beside the team table.
    pub team_control: bool,
    /// The inspector docked right of the field, while a robot is selected.
    pub inspector: bool,
    pub team_dock_height: f32,
    pub inspector_width: f32,
    /// Bumped by a reset, so the docks forget the sizes they were dragged to.
    #[serde(skip)]
    pub generation: u32,
}

impl Default for Layout {
    fn default() -> Self {
        Layout {
            team_table: true,
            team_control: true,
            inspector: true,
            team_dock_height: TEAM_DOCK_HEIGHT,
            inspector_width: INSPECTOR_WIDTH,
            generation: 0,
        }
    }
}

impl Layout {
    /// Everything docked where it was first, at its first size.
    pub fn reset(&mut self) {
        *self = Layout { generation: self.generation.wrapping_add(1), ..Layout::default() };
    }

    /// The id salt of a dock, new after each reset.
    pub fn dock_id(&self, name: &'static str) -> (&'static str, u32) {
        (name, self.generation)
    }

    /// Remembers a dock's size as dragged, to whole points (so that a
    /// redraw's rounding is not a change to save).
    pub fn remember(size: &mut f32, now: f32) {
        if now.is_finite() && now > 0.0 {
            *size = now.round();
        }
    }

    /// The "View" menu: the docks shown, the theme, and the reset.
    /// The View menu; its last entry opens the camera calibration tool
    /// (a menu entry, so the top bar's row stays as it was).
    pub fn menu_ui(&mut self, ui: &mut egui::Ui, theme: &mut Theme, tool: &mut Option<super::Tool>) {
        // Several switches in a row: only a click outside closes the menu.
        let config = MenuConfig::new().close_behavior(PopupCloseBehavior::CloseOnClickOutside);
        MenuButton::new("View").config(config).ui(ui, |ui| {
            ui.checkbox(&mut self.team_table, "Show team table");
            ui.checkbox(&mut self.team_control, "Show team control");
            ui.checkbox(&mut self.inspector, "Show inspector");
            ui.separator();
            for t in Theme::ALL {
                ui.radio_value(theme, t, t.label());
            }
            ui.separator();
            if ui
                .button("Reset layout")
                .on_hover_text("Dock every panel where it was first, at its first size")
                .clicked()
            {
                self.reset();
                ui.close();
            }
            ui.separator();
            if ui
                .button("Camera calibration")
                .on_hover_text("Open the camera calibration tool in place of the field")
                .clicked()
            {
                *tool = Some(super::Tool::CameraCalibration);
                ui.close();
            }
            if ui.button("Cursor").on_hover_text("Drive one robot and see its body (MSL)").clicked() {
                *tool = Some(super::Tool::Cursor);
                ui.close();
            }
            if ui
                .button("Joint puppeteer")
                .on_hover_text("Set a humanoid's joints and stiffness, capture poses and play them (SPL)")
                .clicked()
            {
                *tool = Some(super::Tool::Puppeteer);
                ui.close();
            }
            if ui
                .button("SPL cursor")
                .on_hover_text("Drive a humanoid's walk and play its slot behaviours (SPL)")
                .clicked()
            {
                *tool = Some(super::Tool::SplCursor);
                ui.close();
            }
            if ui
                .button("League monitor")
                .on_hover_text("Both teams' robots and the game as the GameController tells its monitors (--monitor)")
                .clicked()
            {
                *tool = Some(super::Tool::LeagueMonitor);
                ui.close();
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reset_restores_the_first_layout_under_new_dock_ids() {
        let mut l = Layout { team_table: false, inspector_width: 500.0, ..Layout::default() };
        let before = l.dock_id("team");
        l.reset();
        assert_eq!(Layout { generation: 0, ..l }, Layout::default());
        assert_ne!(l.dock_id("team"), before);
    }

    #[test]
    fn sizes_are_remembered_to_whole_points_and_nonsense_is_ignored() {
        let mut size = 180.0;
        Layout::remember(&mut size, 201.4);
        assert_eq!(size, 201.0);
        Layout::remember(&mut size, f32::NAN);
        Layout::remember(&mut size, 0.0);
        assert_eq!(size, 201.0);
    }
}
