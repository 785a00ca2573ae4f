//! The MSL cursor (thesis §6.1.2, figure 6.3): direct control of one robot's
//! platform — wheel velocities by sliders or the keyboard, kick and pass with
//! a power (only while the barrier is active, §6.1.2.1), the grabber's modes
//! and its low/high calibration — and its body's status: batteries, compass,
//! IMU yaw and the heading's running mean (for the field's magnetic
//! reference), odometry, the kicker's voltage, the barrier and the arms.
//! Degrees only here; the commands go out in SI units. Gamepads (gilrs) are
//! left out.

use crate::gui::Panel;
use crate::station::view::StationView;
use egui::{Color32, RichText};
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
}

impl CursorPanel {
    /// The commands to send since the app last took them.
    pub fn take_requests(&mut self) -> Vec<CursorRequest> {
        std::mem::take(&mut self.outgoing)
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
        let Some(robot) = self.robot else {
            ui.weak("Choose a robot to drive.");
            return;
        };
        let t = view.telemetry.get(&robot).cloned().unwrap_or_default();
        self.shown = view.telemetry.get(&robot).cloned();
        ui.separator();
        ui.checkbox(&mut self.keyboard, "keyboard drive (arrows/WASD, Q/E rotate, Space stop)");
        if self.keyboard {
            self.keys(ui);
        }
        ui.add(egui::Slider::new(&mut self.vx, -MAX_SPEED..=MAX_SPEED).text("vx m/s"));
        ui.add(egui::Slider::new(&mut self.vy, -MAX_SPEED..=MAX_SPEED).text("vy m/s"));
        ui.add(egui::Slider::new(&mut self.omega, -MAX_OMEGA..=MAX_OMEGA).text("ω rad/s"));
        if ui.button("Stop").clicked() || ui.input(|i| i.key_pressed(egui::Key::Space)) {
            (self.vx, self.vy, self.omega) = (0.0, 0.0, 0.0);
        }
        ui.separator();
        ui.add(egui::Slider::new(&mut self.power, 0.0..=1.0).text("power"));
        let why = "no ball in the gap: the barrier is off";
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
