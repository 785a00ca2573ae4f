//! The basestation's workspace: every panel is a tab of one dock
//! (egui_dock), which the operator splits, drags, closes and reopens, with
//! presets for the work at hand ([`presets`]) and the arrangement remembered
//! between runs. More than one field view or plot can be open; each keeps its
//! own layers or series, by the number in its tab.

pub mod presets;
pub mod tabs;

use egui_dock::{DockState, Node, NodeIndex, SurfaceIndex};
use serde::{Deserialize, Serialize};

pub use presets::Preset;

/// The tools that work on one robot or one experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Tool {
    SonarLab,
    LobAnalyzer,
    CameraCalibration,
    /// The MSL cursor (thesis §6.1.2).
    Cursor,
    /// The joint puppeteer (§6.2.1).
    Puppeteer,
    /// The NAO cursor (§6.2.4).
    SplCursor,
    /// Both teams as the GameController's monitor side sees them.
    LeagueMonitor,
    /// The colours of interest (NaoCalib, §3.2.2.3).
    ColourCalibration,
    /// What the robot sees (NaoViewer, §3.2.2.3).
    RobotEye,
}

impl Tool {
    pub const ALL: [Tool; 9] = [
        Tool::Cursor,
        Tool::SplCursor,
        Tool::Puppeteer,
        Tool::CameraCalibration,
        Tool::ColourCalibration,
        Tool::RobotEye,
        Tool::SonarLab,
        Tool::LobAnalyzer,
        Tool::LeagueMonitor,
    ];

    pub fn title(self) -> &'static str {
        match self {
            Tool::SonarLab => "Sonar lab",
            Tool::LobAnalyzer => "Lob analyzer",
            Tool::CameraCalibration => "Camera calibration",
            Tool::Cursor => "Cursor (MSL)",
            Tool::Puppeteer => "Joint puppeteer",
            Tool::SplCursor => "Cursor (SPL)",
            Tool::LeagueMonitor => "League monitor",
            Tool::ColourCalibration => "Colour calibration",
            Tool::RobotEye => "Robot's eye",
        }
    }

    pub fn hint(self) -> &'static str {
        match self {
            Tool::SonarLab => "The sonar avoidance scenarios of the thesis, played and drawn",
            Tool::LobAnalyzer => "Calibration kicks, their fitted parabolas and the kick table",
            Tool::CameraCalibration => "The camera's angles against a grid overlay",
            Tool::Cursor => "Drive one wheeled robot and see its body (MSL)",
            Tool::Puppeteer => "Set a humanoid's joints and stiffness, capture poses and play them (SPL)",
            Tool::SplCursor => "Drive a humanoid's walk and play its slot behaviours (SPL)",
            Tool::LeagueMonitor => "Both teams' robots and the game as the GameController tells its monitors",
            Tool::ColourCalibration => "Paint the colours of interest on a camera image into the colour table",
            Tool::RobotEye => "A camera image through the vision: what the robot sees, and where on the ground",
        }
    }
}

/// One tab of the dock.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Tab {
    /// A field view; 0 is the first, which follows the team table's selection.
    Field(u32),
    TeamTable,
    TeamControl,
    Inspector,
    /// The log player's transport bar and timeline.
    LogPlayer,
    Plot(u32),
    Tool(Tool),
}

impl Tab {
    pub fn title(self) -> String {
        match self {
            Tab::Field(0) => "Field".into(),
            Tab::Field(n) => format!("Field {}", n + 1),
            Tab::TeamTable => "Team".into(),
            Tab::TeamControl => "Team control".into(),
            Tab::Inspector => "Inspector".into(),
            Tab::LogPlayer => "Log player".into(),
            Tab::Plot(0) => "Plot".into(),
            Tab::Plot(n) => format!("Plot {}", n + 1),
            Tab::Tool(t) => t.title().into(),
        }
    }

    /// The panels a menu offers, one of each kind (field views and plots
    /// are added as new ones).
    pub const SINGLE: [Tab; 4] = [Tab::TeamTable, Tab::TeamControl, Tab::Inspector, Tab::LogPlayer];
}

/// The dock and what is in it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Workspace {
    pub dock: DockState<Tab>,
}

impl Default for Workspace {
    fn default() -> Self {
        Preset::Match.workspace()
    }
}

impl PartialEq for Workspace {
    /// Two workspaces are the same when their dock serialises the same: the
    /// dock keeps no equality of its own.
    fn eq(&self, other: &Self) -> bool {
        serde_json::to_value(&self.dock).ok() == serde_json::to_value(&other.dock).ok()
    }
}

impl Workspace {
    pub fn is_open(&self, tab: Tab) -> bool {
        self.dock.find_tab(&tab).is_some()
    }

    /// Every tab open, in the dock's order.
    pub fn tabs(&self) -> Vec<Tab> {
        self.dock.iter_all_tabs().map(|(_, t)| *t).collect()
    }

    /// The numbers of the open field views (or plots).
    pub fn fields(&self) -> Vec<u32> {
        self.tabs().into_iter().filter_map(|t| if let Tab::Field(n) = t { Some(n) } else { None }).collect()
    }

    pub fn plots(&self) -> Vec<u32> {
        self.tabs().into_iter().filter_map(|t| if let Tab::Plot(n) = t { Some(n) } else { None }).collect()
    }

    /// Brings `tab` to the front, opening it where its kind belongs when it
    /// is not open: tools beside the field, plots and the team under it, the
    /// log player along the bottom, the inspector on the right.
    pub fn open(&mut self, tab: Tab) {
        if let Some(path) = self.dock.find_tab(&tab) {
            let _ = self.dock.set_active_tab(path);
            self.dock.set_focused_node_and_surface(path.node_path());
            return;
        }
        let sibling = |t: &Tab| match tab {
            Tab::Tool(_) => matches!(t, Tab::Tool(_)),
            Tab::Plot(_) => matches!(t, Tab::Plot(_)),
            Tab::Field(_) => matches!(t, Tab::Field(_)),
            Tab::TeamTable | Tab::TeamControl => matches!(t, Tab::TeamTable | Tab::TeamControl),
            Tab::Inspector | Tab::LogPlayer => false,
        };
        if let Some(path) = self.dock.find_tab_from(sibling) {
            self.dock.set_focused_node_and_surface(path.node_path());
            self.dock.push_to_focused_leaf(tab);
            return;
        }
        let field =
            self.dock.find_tab_from(|t| matches!(t, Tab::Field(_))).filter(|p| p.surface.is_main()).map(|p| p.node);
        let tree = self.dock.main_surface_mut();
        if tree.is_empty() {
            tree.push_to_first_leaf(tab);
            return;
        }
        let at = field.unwrap_or(NodeIndex::root());
        let [_, new] = match tab {
            Tab::Tool(_) => tree.split_right(at, 1.0 - presets::TOOL_SHARE, vec![tab]),
            Tab::Inspector => tree.split_right(at, 1.0 - presets::SIDE_SHARE, vec![tab]),
            Tab::LogPlayer => tree.split_below(NodeIndex::root(), 1.0 - presets::PLAYER_SHARE, vec![tab]),
            _ => tree.split_below(at, 1.0 - presets::BOTTOM_SHARE, vec![tab]),
        };
        self.dock.set_focused_node_and_surface(egui_dock::NodePath { surface: SurfaceIndex::main(), node: new });
    }

    /// Opens `tab` in a leaf of its own under the newest of its kind, which
    /// keeps `upper_share` of its height (three plots one above the other),
    /// or where [`Workspace::open`] puts it.
    pub fn open_split(&mut self, tab: Tab, upper_share: f32) {
        let kind = std::mem::discriminant(&tab);
        let last =
            self.dock.iter_all_tabs().filter(|(p, t)| p.surface.is_main() && std::mem::discriminant(*t) == kind).last();
        match last.map(|(p, _)| p.node) {
            Some(node) if !self.is_open(tab) => {
                self.dock.main_surface_mut().split_below(node, upper_share, vec![tab]);
            }
            _ => self.open(tab),
        }
    }

    /// Closes `tab` wherever it is.
    pub fn close(&mut self, tab: Tab) {
        if let Some(path) = self.dock.find_tab(&tab) {
            self.dock.remove_tab(path);
        }
    }

    /// Whether the dock's trees hold together as egui_dock needs: every
    /// split has both its halves, every leaf's active tab is one of its own.
    /// A hand-edited or damaged settings file can break that, and the dock
    /// would panic drawing it.
    pub fn is_sound(&self) -> bool {
        self.dock.iter_surfaces().filter_map(|s| s.node_tree()).all(|tree| {
            tree.iter().enumerate().all(|(i, node)| match node {
                Node::Empty => true,
                Node::Leaf(leaf) => leaf.tabs.is_empty() || leaf.active.0 < leaf.tabs.len(),
                Node::Vertical(_) | Node::Horizontal(_) => {
                    let split = NodeIndex(i);
                    [split.left(), split.right()].into_iter().all(|c| c.0 < tree.len() && !tree[c].is_empty())
                }
            })
        })
    }

    /// The first number not used by an open field view (or plot).
    pub fn next_number(used: &[u32]) -> u32 {
        (0..).find(|n| !used.contains(n)).unwrap_or(0)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn opening_an_open_tab_brings_it_forward_and_a_closed_one_comes_back_beside_its_kind() {
        let mut w = Preset::Match.workspace();
        assert!(w.is_open(Tab::Field(0)) && !w.is_open(Tab::Tool(Tool::Cursor)));
        let before = w.tabs().len();
        w.open(Tab::Tool(Tool::Cursor));
        w.open(Tab::Tool(Tool::Cursor));
        assert_eq!(w.tabs().len(), before + 1);
        w.open(Tab::Tool(Tool::Puppeteer));
        let cursor = w.dock.find_tab(&Tab::Tool(Tool::Cursor)).unwrap();
        let puppeteer = w.dock.find_tab(&Tab::Tool(Tool::Puppeteer)).unwrap();
        assert_eq!(cursor.node, puppeteer.node, "tools share a leaf");
        w.close(Tab::TeamTable);
        assert!(!w.is_open(Tab::TeamTable));
        w.open(Tab::TeamTable);
        assert!(w.is_open(Tab::TeamTable));
        assert_eq!(Workspace::next_number(&w.fields()), 1);
    }

    #[test]
    fn a_workspace_with_every_tab_closed_takes_a_new_one() {
        let mut w = Preset::Match.workspace();
        for t in w.tabs() {
            w.close(t);
        }
        assert!(w.tabs().is_empty());
        w.open(Tab::Field(0));
        assert_eq!(w.tabs(), [Tab::Field(0)]);
    }

    /// `w` through its settings form with only its first `keep` nodes.
    pub(crate) fn truncated(w: &Workspace, keep: usize) -> Workspace {
        let mut value = toml::Value::try_from(w).unwrap();
        let surfaces = value["dock"]["surfaces"].as_array_mut().unwrap();
        surfaces[0]["Main"]["nodes"].as_array_mut().unwrap().truncate(keep);
        value.try_into().unwrap()
    }

    #[test]
    fn a_damaged_dock_is_found_unsound() {
        let w = Preset::Match.workspace();
        assert!(w.is_sound());
        // The splits alone: their halves cut off, as a truncated file would leave them.
        let damaged = truncated(&w, 3);
        assert!(!damaged.is_sound());
    }

    #[test]
    fn every_preset_survives_the_settings_file() {
        for preset in Preset::ALL {
            let w = preset.workspace();
            let text = toml::to_string(&w).unwrap();
            let back: Workspace = toml::from_str(&text).unwrap();
            assert_eq!(back, w, "{preset:?}");
        }
    }
}
