//! The layouts a team starts from: "Match" to watch and steer a game,
//! "Drive" to drive one robot beside the field, "Calibrate" for a camera,
//! its colours (and a humanoid's joints), "Replay" to go through a log.

use super::{Tab, Tool, Workspace};
use crate::station::numeric_fields::Channel;
use egui_dock::{DockState, NodeIndex};
use serde::{Deserialize, Serialize};

// A split's fraction is the share of its first (left or upper) half.

/// A side column's share of the window's width.
pub const SIDE_SHARE: f32 = 0.28;
/// A tool's share beside the field.
pub const TOOL_SHARE: f32 = 0.5;
/// Camera calibration's share: its image and three columns of settings.
pub const CALIBRATION_SHARE: f32 = 0.68;
/// The team table's (or a plot's) share under the field.
pub const BOTTOM_SHARE: f32 = 0.28;
/// Team control's share of the team row, beside the table.
pub const TEAM_CONTROL_SHARE: f32 = 0.4;
/// The log player's share of the height: its transport bar and timeline.
pub const PLAYER_SHARE: f32 = 0.16;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
pub enum Preset {
    Match,
    Drive,
    Calibrate,
    Replay,
}

impl Preset {
    pub const ALL: [Preset; 4] = [Preset::Match, Preset::Drive, Preset::Calibrate, Preset::Replay];

    pub fn title(self) -> &'static str {
        match self {
            Preset::Match => "Match",
            Preset::Drive => "Drive",
            Preset::Calibrate => "Calibrate",
            Preset::Replay => "Replay",
        }
    }

    pub fn hint(self) -> &'static str {
        match self {
            Preset::Match => "The field, the team table and control, the inspector and a plot",
            Preset::Drive => "A cursor beside the field, a plot and the team under it",
            Preset::Calibrate => {
                "Camera and colour calibration beside the field, the robot's eye and the joint puppeteer"
            }
            Preset::Replay => "The field over the log player, with the inspector and a plot",
        }
    }

    /// The field the preset's first plot follows for every robot heard.
    pub fn plotted_field(self) -> (Channel, &'static str) {
        match self {
            Preset::Match | Preset::Replay => (Channel::Shared, "/robot/localization_quality"),
            Preset::Drive => (Channel::Shared, "/robot/velocity/linear/speed"),
            Preset::Calibrate => (Channel::Shared, "/robot/pose/heading"),
        }
    }

    pub fn workspace(self) -> Workspace {
        let mut dock = DockState::new(vec![Tab::Field(0)]);
        let tree = dock.main_surface_mut();
        let root = NodeIndex::root();
        match self {
            Preset::Match => {
                let [field, side] = tree.split_right(root, 1.0 - SIDE_SHARE, vec![Tab::Inspector]);
                let [_, team] = tree.split_below(field, 1.0 - BOTTOM_SHARE, vec![Tab::TeamTable]);
                // Team control beside the table, as the thesis' basestation has it.
                tree.split_right(team, 1.0 - TEAM_CONTROL_SHARE, vec![Tab::TeamControl]);
                tree.split_below(side, 0.5, vec![Tab::Plot(0)]);
            }
            Preset::Drive => {
                let [field, _] =
                    tree.split_right(root, 1.0 - TOOL_SHARE, vec![Tab::Tool(Tool::Cursor), Tab::Tool(Tool::SplCursor)]);
                tree.split_below(field, 1.0 - BOTTOM_SHARE, vec![Tab::Plot(0), Tab::TeamTable]);
            }
            Preset::Calibrate => {
                let calibration = vec![Tab::Tool(Tool::CameraCalibration), Tab::Tool(Tool::ColourCalibration)];
                let [field, _] = tree.split_left(root, CALIBRATION_SHARE, calibration);
                // The robot's eye under the field: what it sees beside where it is.
                let below = vec![Tab::Tool(Tool::RobotEye), Tab::Tool(Tool::Puppeteer), Tab::Inspector];
                tree.split_below(field, 0.5, below);
            }
            Preset::Replay => {
                let [main, _] = tree.split_below(root, 1.0 - PLAYER_SHARE, vec![Tab::LogPlayer]);
                let [_, side] = tree.split_right(main, 1.0 - SIDE_SHARE, vec![Tab::Inspector, Tab::TeamTable]);
                tree.split_below(side, 0.5, vec![Tab::Plot(0)]);
            }
        }
        Workspace { dock }
    }
}
