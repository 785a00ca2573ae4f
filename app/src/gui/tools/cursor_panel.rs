//! The MSL cursor (thesis §6.1.2, figure 6.3): direct control of one robot's
//! platform — wheel velocities by sliders or the keyboard, kick and pass with
//! a power (only while the barrier is active, §6.1.2.1), the grabber's modes
//! and its low/high calibration — and its body's status: batteries, compass,
//! IMU yaw and the heading's running mean (for the field's magnetic
//! reference), odometry, the kicker's voltage, the barrier and the arms.
//! Degrees only here; the commands go out in SI units. A gamepad drives it
//! too while its dead-man is held ([`PadControl`], shared with the SPL
//! cursor: `remote::gamepad_mapping` says what the pad asks for).

use crate::gui::Panel;
use crate::remote::gamepad_device::{GamepadHub, PadReading};
use crate::remote::gamepad_mapping::{
    DeadMan, GamepadMapping, Learner, MslStep, PadDriver, PadMotion, PadState, Role, axis_name, button_name,
};
use crate::station::view::StationView;
use egui::{Color32, RichText};
use std::sync::Arc;
use std::time::Duration;
use touchline_agent::remote::cursor::{CursorCommand, CursorMotion, Strike};
use touchline_agent::remote::grabber::{GrabberCalibration, GrabberMode};
use touchline_agent::remote::heading_mean::HeadingMean;
use touchline_agent::worldstate::RobotId;
use touchline_net::codec::CursorRequest;

/// The operator's sliders reach this far, m/s and rad/s (the role clamps anyway).
const MAX_SPEED: f64 = 2.0;
const MAX_OMEGA: f64 = 4.0;
/// The keyboard's speeds, m/s and rad/s.
const KEY_SPEED: f64 = 0.8;
const KEY_OMEGA: f64 = 2.0;
/// A command goes out this often while driving, s (the dead-man stop is 0.3 s).
const SEND_PERIOD: f64 = 0.02;

#[derive(Default)]
pub struct CursorPanel {
    pub robot: Option<RobotId>,
    pub vx: f64,
    pub vy: f64,
    pub omega: f64,
    /// Arrows/WASD drive, Q/E rotate, Space stops.
    pub keyboard: bool,
    pub power: f64,
    pub grabber: GrabberMode,
    strike: Option<Strike>,
    calibrate: Option<GrabberCalibration>,
    request: u32,
    heading_mean: HeadingMean,
    /// Body time of the telemetry last added to the mean.
    heard_at: f64,
    since_sent: f64,
    outgoing: Vec<CursorRequest>,
    /// The chosen robot's telemetry as last shown.
    pub shown: Option<touchline_agent::remote::msl_telemetry::MslTelemetry>,
    pub pad: PadControl,
}

impl CursorPanel {
    /// The commands to send since the app last took them.
    pub fn take_requests(&mut self) -> Vec<CursorRequest> {
        std::mem::take(&mut self.outgoing)
    }

    /// Lets the station's gamepad drive this panel (and shows its "Gamepad" section).
    pub fn attach_gamepad(&mut self, pad: Arc<GamepadHub>) {
        self.pad.attach(pad);
    }

    /// The pad's demand on the sliders, kick and pass (kick and pass as the buttons: only with a ball in the gap).
    fn drive_by_pad(&mut self, step: MslStep, barrier: bool) {
        match step.motion {
            PadMotion::Drive(w) => {
                (self.vx, self.vy, self.omega) = (w.vx * MAX_SPEED, w.vy * MAX_SPEED, w.omega * MAX_OMEGA)
            }
            PadMotion::Stop(_) => {
                (self.vx, self.vy, self.omega) = (0.0, 0.0, 0.0);
                // The stop goes out this frame.
                self.since_sent = SEND_PERIOD;
            }
            PadMotion::Idle => {}
        }
        if step.kick || step.pass {
            if barrier {
                self.request = self.request.wrapping_add(1);
                let power = self.power;
                self.strike = Some(if step.kick { Strike::Kick { power } } else { Strike::Pass { power } });
            } else {
                self.pad.status = Some((false, NO_BALL.into()));
            }
        }
    }

    fn keys(&mut self, ui: &egui::Ui) {
        use egui::Key;
        ui.input(|i| {
            let axis = |plus: [Key; 2], minus: [Key; 2]| {
                let on = |ks: [Key; 2]| ks.iter().any(|k| i.key_down(*k));
                f64::from(i8::from(on(plus)) - i8::from(on(minus)))
            };
            self.vx = KEY_SPEED * axis([Key::ArrowUp, Key::W], [Key::ArrowDown, Key::S]);
            self.vy = KEY_SPEED * axis([Key::ArrowLeft, Key::A], [Key::ArrowRight, Key::D]);
            self.omega = KEY_OMEGA * axis([Key::Q, Key::Q], [Key::E, Key::E]);
        });
    }

    fn queue(&mut self, robot: RobotId, dt: f64) {
        self.since_sent += dt;
        let one_shot = self.strike.is_some() || self.calibrate.is_some();
        if self.since_sent < SEND_PERIOD && !one_shot {
            return;
        }
        self.since_sent = 0.0;
        self.outgoing.push(CursorRequest {
            robot,
            command: CursorCommand {
                motion: CursorMotion::Wheels { vx: self.vx, vy: self.vy, omega: self.omega },
                strike: self.strike,
                slot: None,
                request: self.request,
            },
            grabber: self.grabber,
            calibrate: self.calibrate.take(),
        });
    }
}

const NO_BALL: &str = "no ball in the gap: the barrier is off";

/// The MSL cursor's roles on the pad.
fn msl_roles() -> Vec<(Role, String)> {
    let labels = ["Dead-man", "vx forward", "vy left", "ω turn left", "Kick", "Pass"];
    Role::MSL.into_iter().zip(labels).map(|(r, l)| (r, l.to_string())).collect()
}

fn deg(rad: f64) -> String {
    format!("{:.1}°", rad.to_degrees())
}

impl Panel for CursorPanel {
    fn title(&self) -> &str {
        "Cursor"
    }

    fn ui(&mut self, ui: &mut egui::Ui, view: &StationView) {
        ui.horizontal(|ui| {
            ui.label("Robot");
            for &id in view.telemetry.keys() {
                if ui.selectable_label(self.robot == Some(id), id.to_string()).clicked() {
                    self.robot = Some(id);
                    self.heading_mean.reset();
                    self.heard_at = 0.0;
                }
            }
            if view.telemetry.is_empty() {
                ui.weak("no robot reports its body");
            }
        });
        // The dead-man follows the pad every frame, robot or not, so an unplug is never missed.
        let step = self.pad.poll().map(|(state, map)| self.pad.driver.msl(&state, &map));
        self.pad.repaint(ui.ctx());
        let Some(robot) = self.robot else {
            ui.weak("Choose a robot to drive.");
            self.pad.ui(ui, &msl_roles());
            return;
        };
        let t = view.telemetry.get(&robot).cloned().unwrap_or_default();
        self.shown = view.telemetry.get(&robot).cloned();
        ui.separator();
        ui.checkbox(&mut self.keyboard, "keyboard drive (arrows/WASD, Q/E rotate, Space stop)");
        if self.keyboard {
            self.keys(ui);
        }
        if let Some(step) = step {
            self.drive_by_pad(step, t.grabber.barrier);
        }
        ui.add(egui::Slider::new(&mut self.vx, -MAX_SPEED..=MAX_SPEED).text("vx m/s"));
        ui.add(egui::Slider::new(&mut self.vy, -MAX_SPEED..=MAX_SPEED).text("vy m/s"));
        ui.add(egui::Slider::new(&mut self.omega, -MAX_OMEGA..=MAX_OMEGA).text("ω rad/s"));
        if ui.button("Stop").clicked() || ui.input(|i| i.key_pressed(egui::Key::Space)) {
            (self.vx, self.vy, self.omega) = (0.0, 0.0, 0.0);
        }
        self.pad.ui(ui, &msl_roles());
        ui.separator();
        ui.add(egui::Slider::new(&mut self.power, 0.0..=1.0).text("power"));
        let why = NO_BALL;
        ui.horizontal(|ui| {
            let barrier = t.grabber.barrier;
            let kick = ui.add_enabled(barrier, egui::Button::new("Kick")).on_disabled_hover_text(why);
            let pass = ui.add_enabled(barrier, egui::Button::new("Pass")).on_disabled_hover_text(why);
            if kick.clicked() || pass.clicked() {
                self.request = self.request.wrapping_add(1);
                let power = self.power;
                self.strike = Some(if kick.clicked() { Strike::Kick { power } } else { Strike::Pass { power } });
            }
        });
        ui.horizontal(|ui| {
            ui.label("Grabber");
            for mode in GrabberMode::ALL {
                if ui.selectable_label(self.grabber == mode, format!("{mode:?}")).clicked() {
                    self.grabber = mode;
                }
            }
        });
        ui.horizontal(|ui| {
            if ui.button("Calibrate low").on_hover_text("The arms are at rest now").clicked() {
                self.calibrate = Some(GrabberCalibration::Low);
            }
            if ui.button("Calibrate high").on_hover_text("The ball is fully inside now").clicked() {
                self.calibrate = Some(GrabberCalibration::High);
            }
        });
        ui.separator();
        for (k, b) in t.batteries.iter().enumerate() {
            ui.label(format!("Battery {}: {:.2} V, {:.0} %", k + 1, b.volts, b.charge * 100.0));
        }
        if t.time > self.heard_at {
            self.heading_mean.add(t.compass);
            self.heard_at = t.time;
        }
        ui.horizontal(|ui| {
            ui.label(format!("Compass {} · IMU yaw {}", deg(t.compass), deg(t.imu_yaw)));
            let mean = self.heading_mean.mean().map_or("–".into(), deg);
            ui.label(format!("· mean {mean} ({} readings)", self.heading_mean.count()));
            if ui.small_button("reset").clicked() {
                self.heading_mean.reset();
            }
        });
        let o = t.odometry;
        ui.label(format!("Odometry x {:.3} m · y {:.3} m · θ {}", o.x, o.y, deg(o.theta)));
        let kicker = if t.kicker.ready {
            RichText::new(format!("Kicker {:.0} V ready", t.kicker.volts)).color(Color32::from_rgb(40, 160, 60))
        } else {
            RichText::new(format!("Kicker {:.0} V charging", t.kicker.volts)).color(Color32::from_rgb(210, 140, 20))
        };
        ui.label(kicker);
        ui.label(if t.grabber.barrier { "Barrier: ball held" } else { "Barrier: off" });
        for (name, arm) in ["Left arm", "Right arm"].iter().zip(&t.grabber.arms) {
            let share = arm.percent().unwrap_or(0.0) / 100.0;
            ui.add(
                egui::ProgressBar::new(share as f32)
                    .text(format!("{name}: raw {:.0} ({:.0}–{:.0})", arm.raw, arm.low, arm.high)),
            );
        }
        let c = t.cursor;
        ui.weak(format!(
            "cursor {} · {} commands taken",
            if c.deadman {
                "dead-man stop"
            } else if c.active {
                "driving"
            } else {
                "idle"
            },
            c.commands
        ));
        let dt = f64::from(ui.input(|i| i.stable_dt));
        self.queue(robot, dt);
        self.strike = None;
    }
}

/// Starts the station's gamepad reader with the operator's mapping, saved as
/// `gamepad.toml` beside the GUI settings file; one hub serves both cursors.
pub fn start_gamepad() -> Arc<GamepadHub> {
    let settings = crate::gui::settings::settings_path();
    GamepadHub::start(settings.map(|p| crate::remote::gamepad_mapping::mapping_path(&p)))
}

/// The widest dead zone the slider offers, a share of full deflection.
const DEAD_ZONE_SLIDER_MAX: f64 = 0.5;

/// One cursor panel's view of the station's gamepad: the shared hub, this
/// panel's dead-man, and "Set" learning; its "Gamepad" section shows them.
/// Without a hub it does nothing and shows nothing.
#[derive(Default)]
pub struct PadControl {
    hub: Option<Arc<GamepadHub>>,
    pub driver: PadDriver,
    /// Learning a role (with its label for the status line).
    learning: Option<(Learner, String)>,
    reading: PadReading,
    /// The last learning, saving or pad message: ok, text.
    pub status: Option<(bool, String)>,
}

impl PadControl {
    pub fn attach(&mut self, hub: Arc<GamepadHub>) {
        self.hub = Some(hub);
    }

    pub fn attached(&self) -> bool {
        self.hub.is_some()
    }

    /// The pad as the panel should map it this frame, and the mapping. While
    /// learning the pad reads as gone, so nothing drives and a fresh dead-man
    /// press is needed afterwards.
    pub fn poll(&mut self) -> Option<(PadState, GamepadMapping)> {
        let hub = self.hub.as_ref()?;
        self.reading = hub.reading();
        let mut map = hub.mapping();
        let Some((learner, label)) = &mut self.learning else { return Some((self.reading.state.clone(), map)) };
        if let Some(result) = learner.observe(&self.reading.state, &mut map) {
            self.status = Some(match result {
                Ok(binding) => {
                    hub.set_mapping(map.clone());
                    (true, format!("{label}: {binding}"))
                }
                Err(e) => (false, format!("{label} not set: {e}")),
            });
            self.learning = None;
        }
        Some((PadState::default(), map))
    }

    /// Keeps the frames coming while a hub is attached: a pad's input is no egui event.
    pub fn repaint(&self, ctx: &egui::Context) {
        let Some(hub) = &self.hub else { return };
        let m = hub.mapping();
        let every = if self.reading.state.connected { m.repaint_s } else { m.device.rescan_s };
        ctx.request_repaint_after(Duration::from_secs_f64(every));
    }

    /// The collapsible "Gamepad" section: the pad, the live sticks, the dead-man, and the mapping of `roles`.
    pub fn ui(&mut self, ui: &mut egui::Ui, roles: &[(Role, String)]) {
        let Some(hub) = self.hub.clone() else { return };
        let head = format!("Gamepad: {}", self.reading.name.as_deref().unwrap_or("none"));
        egui::CollapsingHeader::new(head).id_salt("gamepad").show(ui, |ui| {
            let r = &self.reading;
            ui.label(r.status.as_str());
            if let Some(note) = hub.load_note() {
                ui.colored_label(ui.visuals().warn_fg_color, note);
            }
            let deadman = match self.driver.state() {
                DeadMan::NoPad => "Dead-man: no pad",
                DeadMan::Released => "Dead-man: released (hold it to drive)",
                DeadMan::Driving => "Dead-man: held, the pad drives",
                DeadMan::Rearm => "Dead-man: release it and press again",
            };
            ui.label(deadman);
            if r.state.connected {
                ui.horizontal_wrapped(|ui| {
                    for (&code, v) in &r.state.axes {
                        ui.monospace(format!("{} {v:+.2}", axis_name(code)));
                    }
                    for &b in &r.state.buttons {
                        ui.monospace(button_name(b));
                    }
                });
            }
            let mut m = hub.mapping();
            let before = m.clone();
            ui.add(egui::Slider::new(&mut m.dead_zone, 0.0..=DEAD_ZONE_SLIDER_MAX).text("dead zone"));
            egui::Grid::new("gamepad_roles").num_columns(4).striped(true).show(ui, |ui| {
                for (role, label) in roles {
                    ui.label(label.as_str());
                    ui.monospace(role.binding(&m));
                    match role.axis_mut(&mut m) {
                        Some(axis) => ui.checkbox(&mut axis.invert, "invert"),
                        None => ui.label(""),
                    };
                    let learning = self.learning.as_ref().is_some_and(|(l, _)| l.role == *role);
                    if learning {
                        if ui.button("Cancel").on_hover_text(role.prompt()).clicked() {
                            self.learning = None;
                        }
                        ui.weak(role.prompt());
                    } else if ui.button("Set").on_hover_text(role.prompt()).clicked() {
                        self.learning = Some((Learner::new(*role, &self.reading.state), label.clone()));
                    }
                    ui.end_row();
                }
            });
            if m != before {
                match m.validate() {
                    Ok(()) => hub.set_mapping(m),
                    Err(e) => self.status = Some((false, e)),
                }
            }
            ui.horizontal(|ui| {
                if ui.button("Save mapping").clicked() {
                    self.status = Some(match hub.save_mapping() {
                        Ok(msg) => (true, msg),
                        Err(e) => (false, e),
                    });
                }
                if ui.button("Reset to default").on_hover_text("The built-in mapping; Save keeps it").clicked() {
                    hub.set_mapping(GamepadMapping::builtin());
                    self.learning = None;
                    self.status = Some((true, "the built-in mapping (not saved yet)".into()));
                }
            });
            match &self.status {
                Some((true, msg)) => {
                    ui.label(msg.as_str());
                }
                Some((false, msg)) => {
                    ui.colored_label(ui.visuals().error_fg_color, msg.as_str());
                }
                None => {}
            }
        });
    }
}
