//! The "SPL cursor" panel: the NAO cursor of thesis §6.2.4 (Fig. 6.12). The
//! walk is set as the Aldebaran walk takes it, percentages of the largest
//! step in x, y and θ and a step frequency; "Stop" stands the robot. The
//! buttons play slot behaviours bound to them (kick with the left leg and
//! with the right by default); the bindings are the panel's to edit and
//! save. Unlike CAMBADA's cursor, which runs on the robot, this one runs on
//! the station and its commands go through the basestation, signed; the
//! robot's dead-man stop halts it when they stop coming. A gamepad walks it
//! too while its dead-man is held, and plays the slot buttons
//! (`remote::gamepad_mapping`); unplugged, it stands the robot and goes silent.
//! Parameters and bindings: `assets/station/spl_cursor.toml`.

use crate::gui::Panel;
use crate::gui::tools::cursor_panel::PadControl;
use crate::remote::gamepad_device::GamepadHub;
use crate::remote::gamepad_mapping::{PadMotion, Role, StopCause};
use crate::station::RemoteCommand;
use crate::station::view::StationView;
use egui::{RichText, Slider, Ui};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::remote::cursor::{CursorCommand, CursorMotion, CursorParams};
use touchline_agent::remote::grabber::GrabberMode;
use touchline_agent::worldstate::RobotId;
use touchline_net::codec::CursorRequest;
use touchline_widgets::file_dialog::{FileDialog, FileFilter, PathField};

/// A button and the slot behaviour it plays.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlotBinding {
    pub label: String,
    pub slot: String,
}

/// `assets/station/spl_cursor.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SplCursorParams {
    /// The command is repeated this often while driving, s (well inside the robot's dead-man time).
    pub repeat_s: f64,
    /// The step frequency the panel starts with, Hz.
    pub step_hz: f64,
    #[serde(rename = "button")]
    pub buttons: Vec<SlotBinding>,
}

/// The recent-files list of the cursor's bindings files.
const RECENT_BINDINGS: &str = "spl-cursor-bindings";
/// Below this width the walk and the slot behaviours stack, points.
const TWO_COLUMNS_WIDTH: f32 = 760.0;
/// Room the walk grid's labels and values take beside a slider, points.
const SLIDER_LABELS_WIDTH: f32 = 190.0;
const MIN_SLIDER_WIDTH: f32 = 120.0;
const MAX_SLIDER_WIDTH: f32 = 300.0;
pub const BUILTIN_SPL_CURSOR: &str = include_str!("../../../../assets/station/spl_cursor.toml");

impl SplCursorParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        p.validate().map_err(|m| invalid(source_name, m))?;
        Ok(p)
    }

    pub fn validate(&self) -> Result<(), String> {
        let limits = CursorParams::builtin();
        if !(self.repeat_s.is_finite() && self.repeat_s > 0.0 && self.repeat_s < limits.deadman_s) {
            return Err(format!("repeat_s must be positive and below the dead-man time {} s", limits.deadman_s));
        }
        if !(self.step_hz.is_finite() && self.step_hz > 0.0) {
            return Err("step_hz must be positive".into());
        }
        for (i, b) in self.buttons.iter().enumerate() {
            if b.label.trim().is_empty() || b.slot.trim().is_empty() {
                return Err(format!("button {}: a label and a slot behaviour's name are needed", i + 1));
            }
        }
        Ok(())
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN_SPL_CURSOR, "assets/station/spl_cursor.toml")
            .expect("the built-in spl_cursor.toml is valid")
    }

    /// The file text: what "Save bindings" writes.
    pub fn to_toml(&self) -> Result<String, String> {
        let body = toml::to_string(self).map_err(|e| e.to_string())?;
        Ok(format!("# The SPL cursor's settings and slot buttons (app/src/gui/tools/spl_cursor_panel.rs).\n{body}"))
    }
}

pub struct SplCursorPanel {
    pub params: SplCursorParams,
    limits: CursorParams,
    pub robot: RobotId,
    /// Sending commands: the robot walks as the sliders say.
    pub driving: bool,
    /// Walk fractions in percent (−100..100) and the step frequency, Hz.
    pub x_percent: f64,
    pub y_percent: f64,
    pub theta_percent: f64,
    pub step_hz: f64,
    /// The bindings file "Save bindings" writes.
    pub bindings_file: String,
    /// The bindings file's picker, while open.
    bindings_dialog: Option<FileDialog>,
    pub editing: bool,
    pub status: Option<(bool, String)>,
    request: u32,
    slot: Option<String>,
    last_sent: Option<f64>,
    outbox: Vec<RemoteCommand>,
    telemetry: Option<touchline_agent::humanoid::humanoid_remote::HumanoidTelemetry>,
    pub pad: PadControl,
}

/// The sliders' full scale: percent.
const PERCENT: f64 = 100.0;

impl Default for SplCursorPanel {
    fn default() -> Self {
        Self::new(SplCursorParams::builtin(), CursorParams::builtin())
    }
}

impl SplCursorPanel {
    pub fn new(params: SplCursorParams, limits: CursorParams) -> Self {
        Self {
            step_hz: params.step_hz.clamp(limits.min_step_hz, limits.max_step_hz),
            params,
            limits,
            robot: 1,
            driving: false,
            x_percent: 0.0,
            y_percent: 0.0,
            theta_percent: 0.0,
            bindings_file: "spl_cursor.toml".into(),
            bindings_dialog: None,
            editing: false,
            status: None,
            request: 0,
            slot: None,
            last_sent: None,
            outbox: Vec::new(),
            telemetry: None,
            pad: PadControl::default(),
        }
    }

    pub fn take_commands(&mut self) -> Vec<RemoteCommand> {
        std::mem::take(&mut self.outbox)
    }

    /// The command to send now, for the chosen robot (a humanoid has no grabber).
    fn request(&self) -> RemoteCommand {
        RemoteCommand::Cursor(CursorRequest {
            robot: self.robot,
            command: self.command(),
            grabber: GrabberMode::Off,
            calibrate: None,
        })
    }

    /// The command as the sliders stand.
    pub fn command(&self) -> CursorCommand {
        let motion = CursorMotion::Walk {
            x: self.x_percent / PERCENT,
            y: self.y_percent / PERCENT,
            theta: self.theta_percent / PERCENT,
            step_hz: self.step_hz,
        };
        CursorCommand { motion, strike: None, slot: self.slot.clone(), request: self.request }
    }

    /// Stands the robot: every slider at zero.
    pub fn stop(&mut self) {
        self.x_percent = 0.0;
        self.y_percent = 0.0;
        self.theta_percent = 0.0;
        self.last_sent = None;
    }

    /// Plays the slot behaviour bound to button `k`.
    pub fn press(&mut self, k: usize) {
        let Some(b) = self.params.buttons.get(k) else { return };
        if !self.driving {
            self.status = Some((false, "start driving first".into()));
            return;
        }
        self.request = self.request.wrapping_add(1);
        self.slot = Some(b.slot.clone());
        self.status = Some((true, format!("{} ({})", b.label, b.slot)));
        self.last_sent = None;
    }

    /// Lets the station's gamepad drive this panel (and shows its "Gamepad" section).
    pub fn attach_gamepad(&mut self, pad: Arc<GamepadHub>) {
        self.pad.attach(pad);
    }

    /// Takes the pad's demand: the dead-man held walks (and drives), its
    /// release stands the robot, an unplug stands it with one last command
    /// and stops driving; slot buttons play as the panel's do.
    pub fn drive_by_pad(&mut self) {
        let Some((state, map)) = self.pad.poll() else { return };
        let step = self.pad.driver.spl(&state, &map);
        match step.motion {
            PadMotion::Drive(w) => {
                self.driving = true;
                self.x_percent = w.forward * PERCENT;
                self.y_percent = w.sideways * PERCENT;
                self.theta_percent = w.turn * PERCENT;
            }
            PadMotion::Stop(StopCause::Released) => self.stop(),
            PadMotion::Stop(StopCause::Unplugged) => {
                self.stop();
                if self.driving {
                    self.outbox.push(self.request());
                }
                self.driving = false;
                self.status = Some((false, "the gamepad is gone: robot stood, driving off".into()));
            }
            PadMotion::Idle => {}
        }
        for k in step.slots {
            self.press(k);
        }
    }

    /// The SPL cursor's roles on the pad: the walk and one per slot button.
    fn pad_roles(&self) -> Vec<(Role, String)> {
        let labels = ["Dead-man", "Forward x", "Left y", "Turn θ"];
        let motion = Role::SPL_MOTION.into_iter().zip(labels).map(|(r, l)| (r, l.to_string()));
        let slots = self.params.buttons.iter().enumerate().map(|(k, b)| (Role::SplSlot(k), b.label.clone()));
        motion.chain(slots).collect()
    }

    /// Sends the command at view time `now` when due.
    pub fn sync(&mut self, now: f64) {
        if !self.driving {
            return;
        }
        let due = self.last_sent.is_none_or(|t| now - t >= self.params.repeat_s || now < t);
        if due {
            self.outbox.push(self.request());
            self.last_sent = Some(now);
        }
    }

    /// Writes the bindings file.
    pub fn save_bindings(&mut self) {
        let saved = self.params.validate().and_then(|()| self.params.to_toml()).and_then(|t| {
            std::fs::write(&self.bindings_file, t).map_err(|e| format!("cannot write {}: {e}", self.bindings_file))
        });
        self.status = Some(match saved {
            Ok(()) => (true, format!("bindings saved to {}", self.bindings_file)),
            Err(e) => (false, e),
        });
    }

    /// Reads the bindings file.
    pub fn load_bindings(&mut self) {
        let read = std::fs::read_to_string(&self.bindings_file)
            .map_err(|e| format!("cannot read {}: {e}", self.bindings_file))
            .and_then(|t| SplCursorParams::from_toml(&t, &self.bindings_file).map_err(|e| e.to_string()));
        self.status = Some(match read {
            Ok(p) => {
                self.params = p;
                (true, format!("bindings loaded from {}", self.bindings_file))
            }
            Err(e) => (false, e),
        });
    }

    /// The chosen robot's newest telemetry, as the panel last saw it.
    pub fn last_telemetry(&self) -> Option<&touchline_agent::humanoid::humanoid_remote::HumanoidTelemetry> {
        self.telemetry.as_ref()
    }

    pub fn show(&mut self, ui: &mut Ui, view: &StationView) {
        if crate::gui::tools::puppeteer_panel::needs_a_humanoid(ui, view, "The SPL cursor walks a humanoid") {
            return;
        }
        self.telemetry = view.humanoid.get(&self.robot).cloned();
        self.drive_by_pad();
        self.pad.repaint(ui.ctx());
        ui.horizontal(|ui| {
            let was = self.driving;
            ui.checkbox(&mut self.driving, "Drive").on_hover_text("Send the walk to the chosen robot");
            if was && !self.driving {
                self.stop();
                // One last command that stands it, then silence.
                self.outbox.push(self.request());
            }
            ui.label("Robot:");
            for id in crate::gui::tools::puppeteer_panel::humanoid_robots(view) {
                ui.selectable_value(&mut self.robot, id, id.to_string());
            }
        });
        ui.separator();
        // Side by side where the tab is wide; one above the other in a narrow dock.
        if ui.available_width() >= TWO_COLUMNS_WIDTH {
            ui.columns(2, |cols| {
                self.walk_ui(&mut cols[0], view);
                self.slots_ui(&mut cols[1]);
            });
        } else {
            self.walk_ui(ui, view);
            ui.separator();
            self.slots_ui(ui);
        }
        self.sync(view.time);
    }

    /// The walk's sliders, Stop, and what the robot reports walking.
    fn walk_ui(&mut self, ui: &mut Ui, view: &StationView) {
        ui.strong("Walk");
        ui.spacing_mut().slider_width =
            (ui.available_width() - SLIDER_LABELS_WIDTH).clamp(MIN_SLIDER_WIDTH, MAX_SLIDER_WIDTH);
        egui::Grid::new("spl_cursor_walk").num_columns(2).spacing([12.0, 8.0]).show(ui, |ui| {
            ui.label("Forward x");
            ui.add(Slider::new(&mut self.x_percent, -100.0..=100.0).suffix(" %").fixed_decimals(0));
            ui.end_row();
            ui.label("Left y");
            ui.add(Slider::new(&mut self.y_percent, -100.0..=100.0).suffix(" %").fixed_decimals(0));
            ui.end_row();
            ui.label("Turn θ");
            ui.add(Slider::new(&mut self.theta_percent, -100.0..=100.0).suffix(" %").fixed_decimals(0));
            ui.end_row();
            ui.label("Step frequency");
            let (lo, hi) = (self.limits.min_step_hz, self.limits.max_step_hz);
            ui.add(Slider::new(&mut self.step_hz, lo..=hi).suffix(" Hz").fixed_decimals(2));
            ui.end_row();
        });
        ui.add_space(8.0);
        let stop = ui.horizontal(|ui| ui.add_sized([120.0, 32.0], egui::Button::new(RichText::new("Stop").strong())));
        if stop.inner.clicked() {
            self.stop();
        }
        ui.add_space(8.0);
        ui.strong("Robot");
        match view.humanoid.get(&self.robot) {
            Some(t) => {
                let w = t.walk;
                ui.monospace(format!(
                    "walking x {:+.0} %  y {:+.0} %  θ {:+.0} %  at {:.2} Hz",
                    w.x * 100.0,
                    w.y * 100.0,
                    w.theta * 100.0,
                    w.step_frequency
                ));
                if t.deadman {
                    ui.colored_label(ui.visuals().warn_fg_color, "Dead-man stop: no command for too long");
                }
                crate::gui::tools::puppeteer_panel::slot_playing(ui, t);
            }
            None => {
                ui.weak(crate::gui::tools::puppeteer_panel::NO_TELEMETRY);
            }
        }
    }

    /// The slot-behaviour buttons, their bindings, the gamepad and the last status.
    fn slots_ui(&mut self, ui: &mut Ui) {
        ui.strong("Slot behaviours");
        ui.horizontal_wrapped(|ui| {
            for k in 0..self.params.buttons.len() {
                let label = self.params.buttons[k].label.clone();
                if ui.add_sized([120.0, 32.0], egui::Button::new(label)).clicked() {
                    self.press(k);
                }
            }
        });
        ui.add_space(8.0);
        ui.checkbox(&mut self.editing, "Edit bindings");
        if self.editing {
            self.bindings_ui(ui);
        }
        let roles = self.pad_roles();
        self.pad.ui(ui, &roles);
        if let Some((ok, message)) = &self.status {
            if *ok {
                ui.label(message.as_str());
            } else {
                ui.colored_label(ui.visuals().error_fg_color, message);
            }
        }
    }

    fn bindings_ui(&mut self, ui: &mut Ui) {
        let mut remove = None;
        egui::Grid::new("spl_cursor_bindings").striped(true).show(ui, |ui| {
            ui.strong("Button");
            ui.strong("Slot behaviour");
            ui.end_row();
            for (k, b) in self.params.buttons.iter_mut().enumerate() {
                ui.add_sized([140.0, 20.0], egui::TextEdit::singleline(&mut b.label));
                ui.add_sized([140.0, 20.0], egui::TextEdit::singleline(&mut b.slot));
                if ui.button("Remove").clicked() {
                    remove = Some(k);
                }
                ui.end_row();
            }
        });
        if let Some(k) = remove {
            self.params.buttons.remove(k);
        }
        ui.horizontal_wrapped(|ui| {
            if ui.button("Add button").clicked() {
                self.params.buttons.push(SlotBinding { label: "New".into(), slot: "kick_left".into() });
            }
            PathField::new("Bindings file", &mut self.bindings_file).width(180.0).show(
                ui,
                &mut self.bindings_dialog,
                || FileDialog::open_file(RECENT_BINDINGS, "The cursor's bindings", vec![FileFilter::toml()]),
            );
            if ui.button("Save bindings").clicked() {
                self.save_bindings();
            }
            if ui.button("Load bindings").clicked() {
                self.load_bindings();
            }
        });
    }
}

impl Panel for SplCursorPanel {
    fn title(&self) -> &str {
        "SPL cursor"
    }

    fn ui(&mut self, ui: &mut Ui, view: &StationView) {
        self.show(ui, view);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sliders_become_walk_fractions_and_a_button_one_request() {
        let mut p = SplCursorPanel::default();
        p.sync(0.0);
        assert!(p.take_commands().is_empty(), "silent until driving");
        p.driving = true;
        p.x_percent = 50.0;
        p.theta_percent = -25.0;
        p.sync(0.0);
        let sent = p.take_commands();
        let [RemoteCommand::Cursor(CursorRequest { robot: 1, command, .. })] = &sent[..] else { panic!("{sent:?}") };
        assert_eq!(command.motion, CursorMotion::Walk { x: 0.5, y: 0.0, theta: -0.25, step_hz: p.step_hz });
        p.sync(p.params.repeat_s / 2.0);
        assert!(p.take_commands().is_empty(), "not due yet");
        p.press(1);
        p.sync(p.params.repeat_s / 2.0 + 0.001);
        let sent = p.take_commands();
        let [RemoteCommand::Cursor(CursorRequest { command, .. })] = &sent[..] else { panic!("{sent:?}") };
        assert_eq!((command.slot.as_deref(), command.request), (Some("kick_right"), 1));
        p.stop();
        assert!(p.command().motion.is_still());
    }

    #[test]
    fn bindings_save_load_and_bad_ones_are_refused() {
        let dir = std::env::temp_dir().join(format!("touchline-spl-cursor-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut p = SplCursorPanel { bindings_file: dir.join("b.toml").display().to_string(), ..Default::default() };
        p.params.buttons.push(SlotBinding { label: "Wave".into(), slot: "wave".into() });
        p.save_bindings();
        assert!(matches!(&p.status, Some((true, _))), "{:?}", p.status);
        let saved = p.params.clone();
        p.params.buttons.clear();
        p.load_bindings();
        assert_eq!(p.params, saved);
        p.params.buttons[0].slot = " ".into();
        p.save_bindings();
        assert!(matches!(&p.status, Some((false, m)) if m.contains("button 1")));
        let bad = BUILTIN_SPL_CURSOR.replace("repeat_s = 0.1", "repeat_s = 0.5");
        assert!(SplCursorParams::from_toml(&bad, "c.toml").unwrap_err().message.contains("dead-man"));
    }

    #[test]
    fn the_gamepad_walks_with_the_dead_man_plays_slots_and_an_unplug_stops_once() {
        use crate::remote::gamepad_device::PadReading;
        use crate::remote::gamepad_mapping::{GamepadMapping, PadState, Trigger};
        let map = GamepadMapping::builtin();
        let Trigger::Button(deadman) = map.deadman else { panic!("the default dead-man is a button") };
        let hub = GamepadHub::manual(map.clone(), None);
        let mut p = SplCursorPanel::default();
        p.attach_gamepad(hub.clone());
        let mut now = 0.0;
        let mut frame = |p: &mut SplCursorPanel, state: PadState| {
            hub.publish(PadReading { state, ..Default::default() });
            p.drive_by_pad();
            p.sync(now);
            now += p.params.repeat_s;
            p.take_commands()
        };
        let pad = |session, axes: &[(u16, f64)], buttons: &[u16]| PadState {
            connected: true,
            session,
            axes: axes.iter().copied().collect(),
            buttons: buttons.iter().copied().collect(),
        };
        let forward = [(map.spl.forward.code, if map.spl.forward.invert { -1.0 } else { 1.0 })];
        let walk = |sent: &[RemoteCommand]| match sent {
            [RemoteCommand::Cursor(r)] => r.command.clone(),
            other => panic!("one command expected: {other:?}"),
        };
        assert!(frame(&mut p, pad(1, &forward, &[])).is_empty(), "the stick alone sends nothing");
        let c = walk(&frame(&mut p, pad(1, &forward, &[deadman])));
        assert_eq!(c.motion, CursorMotion::Walk { x: map.spl.full_stick, y: 0.0, theta: 0.0, step_hz: p.step_hz });
        let c = walk(&frame(&mut p, pad(1, &forward, &[deadman, map.spl.slots[1]])));
        assert_eq!(c.slot.as_deref(), Some(p.params.buttons[1].slot.as_str()));
        let request = c.request;
        assert_eq!(walk(&frame(&mut p, pad(1, &forward, &[deadman, map.spl.slots[1]]))).request, request, "once");
        assert!(walk(&frame(&mut p, pad(1, &forward, &[]))).motion.is_still(), "released: it stands");
        frame(&mut p, pad(1, &forward, &[deadman]));
        assert!(walk(&frame(&mut p, PadState::default())).motion.is_still(), "unplugged: one stop");
        assert!(!p.driving);
        for _ in 0..3 {
            assert!(frame(&mut p, PadState::default()).is_empty(), "then silence");
        }
        assert!(frame(&mut p, pad(2, &forward, &[deadman])).is_empty(), "back with the trigger held: nothing");
    }
}
