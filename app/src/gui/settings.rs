//! What the basestation remembers between runs: the dock's arrangement, each
//! field view's layers, each plot's series, the operator's own layout, the
//! theme and the recent files. A TOML file in the user's configuration
//! folder (or `$TOUCHLINE_GUI_SETTINGS`), written whenever the choice
//! changes, so a crash does not lose it.

use super::dock::Workspace;
use super::panels::plot_panel::PlotSettings;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use touchline_widgets::FieldLayers;

/// One field view's choices.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FieldSettings {
    pub id: u32,
    pub layers: FieldLayers,
}

/// One plot's choices.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlotEntry {
    pub id: u32,
    pub plot: PlotSettings,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct GuiSettings {
    /// The first field view's layers (older files keep only these).
    pub layers: FieldLayers,
    pub theme: super::Theme,
    /// The other field views' layers.
    pub fields: Vec<FieldSettings>,
    pub plots: Vec<PlotEntry>,
    /// The arrangement as last left; `None` for the "Match" preset.
    pub workspace: Option<Workspace>,
    /// The arrangement the operator saved as theirs.
    pub my_layout: Option<Workspace>,
    /// The files opened lately, by what for.
    pub recent_files: touchline_widgets::file_dialog::RecentFiles,
}

/// Where the settings live: `$TOUCHLINE_GUI_SETTINGS`, else
/// `$XDG_CONFIG_HOME/touchline/gui.toml`, else `~/.config/touchline/gui.toml`.
pub fn settings_path() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("TOUCHLINE_GUI_SETTINGS") {
        return Some(PathBuf::from(p));
    }
    let config = std::env::var_os("XDG_CONFIG_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config")))?;
    Some(config.join("touchline").join("gui.toml"))
}

/// The settings at `path`: the defaults when there is no file yet, and an
/// error naming the file when it cannot be read.
pub fn load(path: &Path) -> Result<GuiSettings, String> {
    match std::fs::read_to_string(path) {
        Ok(text) => toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(GuiSettings::default()),
        Err(e) => Err(format!("cannot read {}: {e}", path.display())),
    }
}

pub fn save(path: &Path, settings: &GuiSettings) -> Result<(), String> {
    let text = toml::to_string(settings).map_err(|e| e.to_string())?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    // Written aside and renamed, so a crash mid-write leaves the old file.
    let aside = path.with_extension("toml.new");
    std::fs::write(&aside, text).map_err(|e| format!("cannot write {}: {e}", aside.display()))?;
    std::fs::rename(&aside, path).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gui::dock::{Preset, Tab, Tool};
    use crate::station::numeric_fields::{Channel, SeriesKey};

    #[test]
    fn a_damaged_saved_layout_is_left_out_and_the_window_starts_as_match() {
        let damaged = crate::gui::dock::tests::truncated(&Preset::Drive.workspace(), 1);
        let saved = GuiSettings { workspace: Some(damaged.clone()), my_layout: Some(damaged), ..Default::default() };
        let station = crate::gui::Basestation::from_settings(&saved);
        assert_eq!(station.workspace, Preset::Match.workspace());
        assert!(station.my_layout.is_none());
    }

    #[test]
    fn the_layout_layers_and_plots_survive_a_restart_and_bad_files_are_named() {
        let dir = std::env::temp_dir().join(format!("touchline-gui-settings-{}", std::process::id()));
        let path = dir.join("gui.toml");
        assert_eq!(load(&path).unwrap(), GuiSettings::default());
        let mut settings = GuiSettings::default();
        settings.layers.ground_truth = false;
        settings.layers.line_points = true;
        settings.theme = crate::gui::Theme::Light;
        let mut drive = Preset::Drive.workspace();
        drive.open(Tab::Field(1));
        drive.open(Tab::Tool(Tool::Puppeteer));
        settings.workspace = Some(drive);
        settings.my_layout = Some(Preset::Calibrate.workspace());
        settings.fields.push(FieldSettings { id: 1, layers: FieldLayers::all() });
        let key = SeriesKey { robot: Some(2), channel: Channel::Shared, path: "/robot/battery".into() };
        settings
            .plots
            .push(PlotEntry { id: 0, plot: PlotSettings { series: vec![key], window_s: 30.0, follow: None } });
        save(&path, &settings).unwrap();
        assert_eq!(load(&path).unwrap(), settings);
        // A file from an older build, without some layers, keeps their defaults.
        std::fs::write(&path, "[layers]\nrobots = false\n").unwrap();
        let old = load(&path).unwrap();
        assert!(!old.layers.robots && old.layers.ball && old.workspace.is_none());
        std::fs::write(&path, "[layers]\nrobots = 3\n").unwrap();
        assert!(load(&path).unwrap_err().contains("gui.toml"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
