//! The "Joint puppeteer" panel: the direct joint control tool of thesis
//! §6.2.1 (Fig. 6.9). A robot is chosen (one at a time: choosing another
//! while connected lets the first go), connected, and its motors enabled or
//! disabled. Each joint shows its current angle (read-only, from the
//! robot's telemetry), its target angle and its stiffness (0 free, 1 full
//! force), the IMU's roll and pitch beside. With the motors disabled the
//! robot is puppeted by hand (on the simulated robot, the push tool moves
//! the selected joint); enabling them fixes the pose. Poses are captured
//! into a list, reordered, timed, exported as a slot-behaviour file (the
//! format of `assets/slot_behaviours/`) or imported from one, and played on
//! the robot. Degrees in the panel, radians on the wire and in the files.
//! The robot is drawn beside the table by forward kinematics, its measured
//! pose over the target's ghost; a click on a limb selects the joint in the
//! table (and for the push tool). Parameters: `assets/station/puppeteer.toml`.

use crate::gui::Panel;
use crate::station::RemoteCommand;
use crate::station::view::StationView;
use egui::{DragValue, RichText, Ui};
use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::humanoid::body_model::BodyModel;
use touchline_agent::humanoid::humanoid_remote::{HumanoidTelemetry, JointsCommand, RemoteMode};
use touchline_agent::humanoid::joint_control::JointSetpoint;
use touchline_agent::humanoid::kinematics::JointAngles;
use touchline_agent::humanoid::slot_behaviour::SlotBehaviour;
use touchline_agent::humanoid::slot_executor::SlotSequence;
use touchline_agent::worldstate::RobotId;
use touchline_net::codec::{JointsRequest, SlotPlayRequest};
use touchline_widgets::file_dialog::{FileDialog, FileFilter, PathField};
use touchline_widgets::robot_figure::RobotFigure;
/// The figure's geometry and label, for tests that click on it.
pub use touchline_widgets::robot_figure::{FigureGeometry, ROBOT_FIGURE_LABEL, ViewKind};

/// The robot figure's height, px; it takes the width it is given.
const FIGURE_HEIGHT_PX: f32 = 280.0;
/// From this panel width, px, the figure goes beside the joint table, over
/// the pose list; a narrower panel (a dock tab) has it above the table.
const WIDE_LAYOUT_MIN_WIDTH_PX: f32 = 900.0;
/// From this figure width, px, a 3-D view joins the front and side views.
const TURNED_VIEW_MIN_WIDTH_PX: f32 = 540.0;

/// `assets/station/puppeteer.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PuppeteerParams {
    /// The joint command is repeated this often while connected, s (the robot lets go after its silence limit).
    pub repeat_s: f64,
    /// The push tool's step, degrees.
    pub nudge_deg: f64,
    /// A captured pose's time to reach it, s.
    pub pose_duration_s: f64,
    /// Where "Export" writes and "Import" reads, by default.
    pub file: String,
    /// The exported behaviour's name, by default.
    pub name: String,
}

const BUILTIN: &str = include_str!("../../../../assets/station/puppeteer.toml");
/// The recent-files list of slot-behaviour files, shared with the SPL cursor.
pub const RECENT_SLOT_FILES: &str = "slot-behaviours";

impl PuppeteerParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        for (name, v) in [("repeat_s", p.repeat_s), ("nudge_deg", p.nudge_deg), ("pose_duration_s", p.pose_duration_s)]
        {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(source_name, format!("{name} must be positive, got {v}")));
            }
        }
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN, "assets/station/puppeteer.toml").expect("the built-in puppeteer.toml is valid")
    }
}

/// One pose of the list: the whole body, and the time to reach it.
#[derive(Clone, Debug, PartialEq)]
pub struct CapturedPose {
    pub duration_s: f64,
    pub angles: JointAngles,
}

pub struct PuppeteerPanel {
    pub params: PuppeteerParams,
    model: BodyModel,
    /// The robot chosen.
    pub robot: RobotId,
    pub connected: bool,
    pub motors: bool,
    /// Target angles and stiffness the operator set, body-model order; `None` leaves the robot's.
    pub targets: Vec<Option<f64>>,
    pub stiffness: Vec<Option<f64>>,
    /// The joint selected in the table (by a click on its name or on the
    /// figure): the one the push tool moves.
    pub joint: usize,
    pub nudge_deg: f64,
    pub poses: Vec<CapturedPose>,
    pub name: String,
    pub file: String,
    /// The slot file's picker, while open.
    file_dialog: Option<FileDialog>,
    /// The last action's outcome: (ok, message).
    pub status: Option<(bool, String)>,
    request: u32,
    last_sent: Option<f64>,
    dirty: bool,
    /// The robot the last connect went to.
    connected_to: Option<RobotId>,
    outbox: Vec<RemoteCommand>,
    pushes: Vec<(RobotId, String, f64)>,
    telemetry: Option<HumanoidTelemetry>,
    figure: Option<FigureGeometry>,
}

impl Default for PuppeteerPanel {
    fn default() -> Self {
        Self::new(PuppeteerParams::builtin(), BodyModel::builtin_nao())
    }
}

impl PuppeteerPanel {
    pub fn new(params: PuppeteerParams, model: BodyModel) -> Self {
        let n = model.joints().len();
        Self {
            nudge_deg: params.nudge_deg,
            name: params.name.clone(),
            file: params.file.clone(),
            file_dialog: None,
            params,
            model,
            robot: 1,
            connected: false,
            motors: true,
            targets: vec![None; n],
            stiffness: vec![None; n],
            joint: 0,
            poses: Vec::new(),
            status: None,
            request: 0,
            last_sent: None,
            dirty: false,
            connected_to: None,
            outbox: Vec::new(),
            pushes: Vec::new(),
            telemetry: None,
            figure: None,
        }
    }

    pub fn model(&self) -> &BodyModel {
        &self.model
    }

    /// The chosen robot's newest telemetry, as the panel last saw it.
    pub fn telemetry(&self) -> Option<&HumanoidTelemetry> {
        self.telemetry.as_ref()
    }

    /// Where the figure drew the robot last frame (for tests: where a limb is).
    pub fn figure(&self) -> Option<&FigureGeometry> {
        self.figure.as_ref()
    }

    /// The measured angles, as the telemetry reports them; `None` without
    /// telemetry or when it does not fit the body model.
    pub fn measured_angles(&self) -> Option<JointAngles> {
        let t = self.telemetry.as_ref()?;
        JointAngles::from_vec(&self.model, t.joints.iter().map(|j| j.angle).collect()).ok()
    }

    /// The target angles as the table shows them: the operator's, else the
    /// robot's own target, else zero.
    pub fn target_angles(&self) -> JointAngles {
        let reported = |i: usize| self.telemetry.as_ref().and_then(|t| t.joints.get(i)).map(|j| j.target);
        let angles = (0..self.model.joints().len()).map(|i| self.targets[i].or(reported(i)).unwrap_or(0.0)).collect();
        JointAngles::from_vec(&self.model, angles).unwrap_or_else(|_| JointAngles::zeros(&self.model))
    }

    /// Selects the named joint, as a click on the figure does; false if the model has no such joint.
    pub fn select_joint(&mut self, name: &str) -> bool {
        match self.model.joint_id(name) {
            Some(id) => {
                self.joint = id.index();
                true
            }
            None => false,
        }
    }

    /// The commands to send, oldest first.
    pub fn take_commands(&mut self) -> Vec<RemoteCommand> {
        std::mem::take(&mut self.outbox)
    }

    /// The hand's pushes to carry out: (robot, joint, angle in rad).
    pub fn take_pushes(&mut self) -> Vec<(RobotId, String, f64)> {
        std::mem::take(&mut self.pushes)
    }

    fn say(&mut self, ok: bool, message: impl Into<String>) {
        self.status = Some((ok, message.into()));
    }

    /// The joint command as it stands.
    pub fn joints_command(&self) -> JointsCommand {
        let joints = self
            .targets
            .iter()
            .zip(&self.stiffness)
            .map(|(&target, &stiffness)| JointSetpoint { target, stiffness })
            .collect();
        JointsCommand { connected: true, motors: self.motors, joints }
    }

    fn release(&mut self, robot: RobotId) {
        let command = JointsCommand { connected: false, motors: self.motors, joints: Vec::new() };
        self.outbox.push(RemoteCommand::Joints(JointsRequest { robot, command }));
    }

    /// Enables or disables the motors; enabling holds the pose the hand left.
    pub fn set_motors(&mut self, on: bool) {
        if on && !self.motors {
            self.targets.iter_mut().for_each(|t| *t = None);
        }
        self.motors = on;
        self.dirty = true;
    }

    /// The connection's bookkeeping at view time `now`: connect, let go,
    /// and repeat the joint command while connected.
    pub fn sync(&mut self, now: f64) {
        if self.connected && self.connected_to != Some(self.robot) {
            if let Some(old) = self.connected_to {
                self.release(old);
            }
            self.connected_to = Some(self.robot);
            self.targets.iter_mut().for_each(|t| *t = None);
            self.stiffness.iter_mut().for_each(|s| *s = None);
            self.dirty = true;
        }
        if !self.connected {
            if let Some(old) = self.connected_to.take() {
                self.release(old);
            }
            return;
        }
        let due = self.last_sent.is_none_or(|t| now - t >= self.params.repeat_s || now < t);
        if self.dirty || due {
            let command = self.joints_command();
            self.outbox.push(RemoteCommand::Joints(JointsRequest { robot: self.robot, command }));
            self.last_sent = Some(now);
            self.dirty = false;
        }
    }

    /// Adds the robot's current pose to the list.
    pub fn capture(&mut self) {
        let Some(t) = &self.telemetry else {
            self.say(false, "no telemetry from the robot: connect first");
            return;
        };
        let angles: Vec<f64> =
            t.joints.iter().zip(self.model.joints()).map(|(j, m)| j.angle.clamp(m.min, m.max)).collect();
        match JointAngles::from_vec(&self.model, angles) {
            Ok(angles) => {
                self.poses.push(CapturedPose { duration_s: self.params.pose_duration_s, angles });
                let n = self.poses.len();
                self.say(true, format!("pose {n} captured"));
            }
            Err(e) => self.say(false, format!("the robot's joints do not fit the body model: {e}")),
        }
    }

    /// Moves pose `k` one place up (towards the start).
    pub fn move_up(&mut self, k: usize) {
        if k > 0 && k < self.poses.len() {
            self.poses.swap(k - 1, k);
        }
    }

    pub fn move_down(&mut self, k: usize) {
        if k + 1 < self.poses.len() {
            self.poses.swap(k, k + 1);
        }
    }

    pub fn delete(&mut self, k: usize) {
        if k < self.poses.len() {
            self.poses.remove(k);
        }
    }

    /// The list as a slot behaviour.
    pub fn behaviour(&self) -> Result<SlotBehaviour, String> {
        if self.poses.is_empty() {
            return Err("no poses: capture some first".into());
        }
        let poses: Vec<(f64, JointAngles)> = self.poses.iter().map(|p| (p.duration_s, p.angles.clone())).collect();
        let b = SlotBehaviour::from_poses(self.name.trim(), &self.model, &poses);
        b.validate(&self.model)?;
        Ok(b)
    }

    /// Writes the list to the file, in the slot-behaviour format.
    pub fn export(&mut self) {
        let written = self
            .behaviour()
            .and_then(|b| b.to_toml().map_err(|e| e.to_string()))
            .and_then(|text| std::fs::write(&self.file, text).map_err(|e| format!("cannot write {}: {e}", self.file)));
        match written {
            Ok(()) => {
                let msg = format!("{} poses exported to {}", self.poses.len(), self.file);
                self.say(true, msg)
            }
            Err(e) => self.say(false, e),
        }
    }

    /// Replaces the list with the file's poses.
    pub fn import(&mut self) {
        let read = std::fs::read_to_string(&self.file)
            .map_err(|e| format!("cannot read {}: {e}", self.file))
            .and_then(|text| SlotBehaviour::from_toml(&text, &self.file, &self.model).map_err(|e| e.to_string()));
        match read {
            Ok(b) => {
                // A keyframe that leaves joints out holds the pose before; the first starts from zero.
                let poses = b.poses(&self.model, &JointAngles::zeros(&self.model));
                self.poses = b
                    .keyframes
                    .iter()
                    .zip(poses)
                    .map(|(k, angles)| CapturedPose { duration_s: k.duration_s, angles })
                    .collect();
                self.name = b.name;
                let msg = format!("{} poses imported from {}", self.poses.len(), self.file);
                self.say(true, msg);
            }
            Err(e) => self.say(false, e),
        }
    }

    /// Sends the list to the robot to play.
    pub fn play(&mut self) {
        let request = self
            .behaviour()
            .and_then(|b| SlotSequence::from_behaviour(&b, &self.model).map_err(|e| e.to_string()))
            .and_then(|s| SlotPlayRequest::new(self.robot, self.request + 1, s).map_err(|e| e.to_string()));
        match request {
            Ok(r) => {
                self.request += 1;
                self.outbox.push(RemoteCommand::SlotPlay(r));
                self.say(true, format!("playing {} poses on robot {}", self.poses.len(), self.robot));
            }
            Err(e) => self.say(false, e),
        }
    }

    /// The hand moves the selected joint by `sign` steps from where it is.
    pub fn nudge(&mut self, sign: f64) {
        let (Some(t), Some(j)) = (&self.telemetry, self.model.joints().get(self.joint)) else {
            self.say(false, "no telemetry from the robot: connect first");
            return;
        };
        let Some(now) = t.joints.get(self.joint).map(|j| j.angle) else { return };
        let angle = (now + sign * self.nudge_deg.to_radians()).clamp(j.min, j.max);
        self.pushes.push((self.robot, j.name.clone(), angle));
    }

    pub fn show(&mut self, ui: &mut Ui, view: &StationView) {
        if needs_a_humanoid(ui, view, "The joint puppeteer drives a humanoid's joints") {
            return;
        }
        self.telemetry = view.humanoid.get(&self.robot).cloned();
        self.connection_row(ui, view);
        ui.separator();
        let wide = visible_width(ui) >= WIDE_LAYOUT_MIN_WIDTH_PX;
        if !wide {
            self.robot_figure(ui);
            ui.separator();
        }
        ui.horizontal_top(|ui| {
            ui.vertical(|ui| self.joint_table(ui));
            ui.separator();
            ui.vertical(|ui| {
                if wide {
                    self.robot_figure(ui);
                    ui.separator();
                }
                self.imu_and_hand(ui);
                ui.separator();
                self.pose_list(ui);
            });
        });
        self.sync(view.time);
    }

    fn connection_row(&mut self, ui: &mut Ui, view: &StationView) {
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.connected, "Connected")
                .on_hover_text("Open or close the connection to the chosen robot");
            ui.label("Robot:");
            for id in humanoid_robots(view) {
                ui.selectable_value(&mut self.robot, id, id.to_string());
            }
            ui.separator();
            let mut motors = self.motors;
            if ui.checkbox(&mut motors, "Motors enabled").changed() {
                self.set_motors(motors);
            }
            ui.separator();
            match &self.telemetry {
                Some(t) => {
                    let mode = match t.mode {
                        RemoteMode::Autonomous => "own play",
                        RemoteMode::Puppeteer => "puppeteer",
                        RemoteMode::Cursor => "cursor",
                    };
                    ui.label(format!("Driven by the {mode}"));
                    if t.fallen {
                        ui.colored_label(ui.visuals().warn_fg_color, "Fallen");
                    }
                    slot_playing(ui, t);
                }
                None => {
                    ui.weak(NO_TELEMETRY);
                }
            }
        });
    }

    /// The robot by forward kinematics: the measured pose over the target's ghost.
    fn robot_figure(&mut self, ui: &mut Ui) {
        let measured = self.measured_angles();
        let target = self.target_angles();
        let selected = self.model.joints().get(self.joint).map(|j| j.name.clone());
        let size = egui::vec2(visible_width(ui), FIGURE_HEIGHT_PX);
        let shown = RobotFigure::new(&self.model)
            .turned_view(size.x >= TURNED_VIEW_MIN_WIDTH_PX)
            .measured(measured.as_ref())
            .target(Some(&target))
            .selected(selected.as_deref())
            .show(ui, size);
        let shown = (shown.clicked, shown.geometry);
        if let Some(name) = shown.0 {
            self.select_joint(&name);
        }
        self.figure = Some(shown.1);
    }

    fn joint_table(&mut self, ui: &mut Ui) {
        ui.strong("Joints");
        let enabled = self.connected;
        let telemetry = self.telemetry.clone();
        egui::ScrollArea::vertical().id_salt("puppeteer_joints").show(ui, |ui| {
            egui::Grid::new("puppeteer_joint_grid").striped(true).spacing([14.0, 3.0]).show(ui, |ui| {
                ui.strong("Joint");
                ui.strong("Angle");
                ui.strong("Target");
                ui.strong("Stiffness");
                ui.end_row();
                let joints: Vec<(String, f64, f64)> =
                    self.model.joints().iter().map(|j| (j.name.clone(), j.min, j.max)).collect();
                for (i, (name, min, max)) in joints.into_iter().enumerate() {
                    let reported = telemetry.as_ref().and_then(|t| t.joints.get(i));
                    if ui.selectable_label(self.joint == i, name.as_str()).clicked() {
                        self.joint = i;
                    }
                    match reported {
                        Some(j) => ui.monospace(format!("{:7.1}°", j.angle.to_degrees())),
                        None => ui.monospace("      —"),
                    };
                    let mut deg = self.targets[i].or(reported.map(|j| j.target)).unwrap_or(0.0).to_degrees();
                    let drag = DragValue::new(&mut deg)
                        .range(min.to_degrees()..=max.to_degrees())
                        .speed(0.5)
                        .fixed_decimals(1)
                        .suffix("°");
                    if ui.add_enabled_ui(enabled, |ui| ui.add_sized([72.0, 18.0], drag)).inner.changed() {
                        self.targets[i] = Some(deg.to_radians());
                        self.dirty = true;
                    }
                    let mut s = self.stiffness[i].or(reported.map(|j| j.stiffness)).unwrap_or(1.0);
                    let drag = DragValue::new(&mut s).range(0.0..=1.0).speed(0.01).fixed_decimals(2);
                    if ui.add_enabled_ui(enabled, |ui| ui.add_sized([56.0, 18.0], drag)).inner.changed() {
                        self.stiffness[i] = Some(s);
                        self.dirty = true;
                    }
                    ui.end_row();
                }
            });
        });
    }

    fn imu_and_hand(&mut self, ui: &mut Ui) {
        ui.strong("Inertial unit");
        let (roll, pitch) = self.telemetry.as_ref().map_or((None, None), |t| (Some(t.imu.roll), Some(t.imu.pitch)));
        let deg = |v: Option<f64>| v.map_or_else(|| "—".to_string(), |v| format!("{:.1}°", v.to_degrees()));
        egui::Grid::new("puppeteer_imu").show(ui, |ui| {
            ui.label("Roll");
            ui.monospace(deg(roll));
            ui.end_row();
            ui.label("Pitch");
            ui.monospace(deg(pitch));
            ui.end_row();
        });
        ui.add_space(6.0);
        ui.strong("Hand");
        ui.weak("Moves a passive joint (stiffness 0 or motors disabled) of the simulated robot.");
        ui.horizontal(|ui| {
            let names: Vec<String> = self.model.joints().iter().map(|j| j.name.clone()).collect();
            let shown = names.get(self.joint).cloned().unwrap_or_default();
            egui::ComboBox::from_id_salt("puppeteer_push_joint").selected_text(shown).show_ui(ui, |ui| {
                for (i, n) in names.iter().enumerate() {
                    ui.selectable_value(&mut self.joint, i, n.as_str());
                }
            });
            ui.add(DragValue::new(&mut self.nudge_deg).range(0.1..=45.0).speed(0.5).fixed_decimals(1).suffix("°"));
            let ready = self.connected && self.telemetry.is_some();
            if ui.add_enabled(ready, egui::Button::new("Push −")).clicked() {
                self.nudge(-1.0);
            }
            if ui.add_enabled(ready, egui::Button::new("Push +")).clicked() {
                self.nudge(1.0);
            }
        });
    }

    fn pose_list(&mut self, ui: &mut Ui) {
        ui.horizontal(|ui| {
            ui.strong("Poses");
            let ready = self.telemetry.is_some();
            if ui.add_enabled(ready, egui::Button::new("Capture pose")).clicked() {
                self.capture();
            }
            let can_play = self.connected && self.motors && !self.poses.is_empty();
            if ui
                .add_enabled(can_play, egui::Button::new("Play on robot"))
                .on_disabled_hover_text("Connect, enable the motors and capture poses first")
                .clicked()
            {
                self.play();
            }
        });
        let mut action: Option<(usize, &str)> = None;
        egui::ScrollArea::vertical().id_salt("puppeteer_poses").max_height(300.0).show(ui, |ui| {
            egui::Grid::new("puppeteer_pose_grid").striped(true).show(ui, |ui| {
                ui.strong("#");
                ui.strong("Time to reach");
                ui.end_row();
                let n = self.poses.len();
                for (k, pose) in self.poses.iter_mut().enumerate() {
                    ui.label(format!("{}", k + 1));
                    ui.add(
                        DragValue::new(&mut pose.duration_s)
                            .range(0.05..=60.0)
                            .speed(0.02)
                            .fixed_decimals(2)
                            .suffix(" s"),
                    );
                    if ui.add_enabled(k > 0, egui::Button::new("Up")).clicked() {
                        action = Some((k, "up"));
                    }
                    if ui.add_enabled(k + 1 < n, egui::Button::new("Down")).clicked() {
                        action = Some((k, "down"));
                    }
                    if ui.button("Delete").clicked() {
                        action = Some((k, "delete"));
                    }
                    ui.end_row();
                }
            });
        });
        match action {
            Some((k, "up")) => self.move_up(k),
            Some((k, "down")) => self.move_down(k),
            Some((k, _)) => self.delete(k),
            None => {}
        }
        ui.add_space(6.0);
        ui.horizontal(|ui| {
            ui.add_sized([36.0, 18.0], egui::Label::new("Name"));
            ui.add(egui::TextEdit::singleline(&mut self.name).desired_width(320.0));
        });
        ui.horizontal(|ui| {
            // Export and Import both use the file: the dialog only picks it.
            PathField::new("File", &mut self.file).width(320.0).show(ui, &mut self.file_dialog, || {
                FileDialog::open_file(RECENT_SLOT_FILES, "A slot-behaviour file", vec![FileFilter::toml()])
            });
        });
        ui.horizontal(|ui| {
            if ui.add_enabled(!self.poses.is_empty(), egui::Button::new("Export")).clicked() {
                self.export();
            }
            if ui.button("Import").clicked() {
                self.import();
            }
        });
        if let Some((ok, message)) = &self.status {
            let text = RichText::new(message);
            if *ok {
                ui.label(text);
            } else {
                ui.colored_label(ui.visuals().error_fg_color, text);
            }
        }
    }
}

impl Panel for PuppeteerPanel {
    fn title(&self) -> &str {
        "Joint puppeteer"
    }

    fn ui(&mut self, ui: &mut Ui, view: &StationView) {
        self.show(ui, view);
    }
}

/// The width from the cursor to the right edge of what is shown: in a tab
/// that scrolls sideways the available width is the widest row's, which
/// may reach past the tab's edge.
fn visible_width(ui: &Ui) -> f32 {
    ui.available_width().min(ui.clip_rect().right() - ui.cursor().left()).max(0.0)
}

/// The robots a humanoid tool offers: those heard and those reporting, or
/// the league's numbers before any is.
pub(crate) fn humanoid_robots(view: &StationView) -> Vec<RobotId> {
    let mut ids: Vec<RobotId> = view.robots.keys().chain(view.humanoid.keys()).copied().collect();
    ids.sort_unstable();
    ids.dedup();
    if ids.is_empty() {
        ids = (1..=view.league.team_size).collect();
    }
    ids
}

/// What the humanoid tools say of a robot that has not reported.
pub(crate) const NO_TELEMETRY: &str = "No telemetry from this robot";

/// The slot behaviour a humanoid is playing, and its keyframe, if any.
pub(crate) fn slot_playing(ui: &mut Ui, t: &HumanoidTelemetry) {
    if let Some((name, k)) = t.slot.as_ref().filter(|_| t.slot_playing) {
        ui.label(format!("Playing {name}, keyframe {}", k + 1));
    }
}

/// A humanoid tool on a wheeled team (an MSL station, no humanoid heard):
/// says so plainly, with how to start a humanoid team, instead of listing
/// robots it cannot drive. `true` when it did.
pub(crate) fn needs_a_humanoid(ui: &mut Ui, view: &StationView, what: &str) -> bool {
    if view.league.league.is_humanoid() || !view.humanoid.is_empty() {
        return false;
    }
    ui.add_space(8.0);
    let league = view.league.league.name().to_uppercase();
    ui.strong(format!("{what}, and this team is {league}: wheeled robots, no joints to drive."));
    ui.add_space(4.0);
    ui.label("To work with a NAO:");
    ui.monospace("touchline --spl");
    ui.label("hosts a simulated SPL match of five NAOs. Or run humanoid agents as their own processes:");
    ui.monospace("touchline sim --league spl &");
    ui.monospace("touchline agent --league spl --robot 1 &");
    ui.label("on a NAO V6, the agent through the robot's LoLA:");
    ui.monospace("touchline agent --league spl --robot 1 --body lola");
    ui.label("and open the station with a team set-up whose league is SPL or HSL:");
    ui.monospace("touchline station --config my-spl-team.toml");
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn telemetry(model: &BodyModel, angle: f64) -> HumanoidTelemetry {
        let joints = model
            .joints()
            .iter()
            .map(|_| touchline_agent::humanoid::humanoid_remote::JointTelemetry {
                angle,
                target: angle,
                stiffness: 1.0,
            })
            .collect();
        HumanoidTelemetry { robot: 1, mode: RemoteMode::Puppeteer, motors: true, joints, ..Default::default() }
    }

    #[test]
    fn connecting_choosing_another_robot_and_letting_go_send_the_right_commands() {
        let mut p = PuppeteerPanel::default();
        p.sync(0.0);
        assert!(p.take_commands().is_empty(), "nothing while not connected");
        p.connected = true;
        p.sync(0.0);
        let sent = p.take_commands();
        assert!(matches!(&sent[..], [RemoteCommand::Joints(j)] if j.robot == 1 && j.command.connected));
        p.sync(0.1);
        assert!(p.take_commands().is_empty(), "not due yet");
        p.sync(p.params.repeat_s + 0.01);
        assert_eq!(p.take_commands().len(), 1, "repeated");
        p.robot = 3;
        p.sync(1.0);
        let sent = p.take_commands();
        assert!(matches!(&sent[..], [RemoteCommand::Joints(a), RemoteCommand::Joints(b)]
            if a.robot == 1 && !a.command.connected && b.robot == 3 && b.command.connected));
        p.connected = false;
        p.sync(1.1);
        assert!(matches!(&p.take_commands()[..], [RemoteCommand::Joints(a)] if a.robot == 3 && !a.command.connected));
    }

    #[test]
    fn enabling_the_motors_forgets_the_targets_so_the_robot_holds_its_pose() {
        let mut p = PuppeteerPanel::default();
        p.targets[2] = Some(0.4);
        p.set_motors(false);
        assert_eq!(p.targets[2], Some(0.4));
        p.set_motors(true);
        assert!(p.joints_command().joints.iter().all(|j| j.target.is_none()));
    }

    #[test]
    fn the_figure_gets_the_measured_and_target_angles_and_selects_by_name() {
        let mut p = PuppeteerPanel::default();
        assert!(p.measured_angles().is_none());
        let m = p.model().clone();
        p.telemetry = Some(telemetry(&m, 0.2));
        p.targets[3] = Some(-0.5);
        assert_eq!(p.measured_angles().unwrap().as_slice(), vec![0.2; m.joints().len()]);
        let t = p.target_angles();
        assert_eq!((t.as_slice()[3], t.as_slice()[4]), (-0.5, 0.2), "the operator's target, else the robot's");
        assert!(p.select_joint("RKneePitch") && !p.select_joint("Tail"));
        assert_eq!(p.joint, m.joint_id("RKneePitch").unwrap().index());
    }

    #[test]
    fn poses_reorder_and_bad_files_are_reported() {
        let mut p = PuppeteerPanel::default();
        p.capture();
        assert!(matches!(&p.status, Some((false, _))));
        let m = p.model().clone();
        for a in [0.1, 0.2, 0.3] {
            p.telemetry = Some(telemetry(&m, a));
            p.capture();
        }
        p.move_up(2);
        p.move_down(0);
        p.delete(1);
        let first: Vec<f64> = p.poses.iter().map(|q| q.angles.as_slice()[0]).collect();
        assert_eq!(first, [0.3, 0.2]);
        p.file = "/nonexistent/dir/x.toml".into();
        p.export();
        assert!(matches!(&p.status, Some((false, m)) if m.contains("cannot write")));
        p.import();
        assert!(matches!(&p.status, Some((false, m)) if m.contains("cannot read")));
        p.poses.clear();
        p.play();
        assert!(matches!(&p.status, Some((false, m)) if m.contains("no poses")));
    }
}
