//! The "Sonar lab" panel: the sonar simulation tool of thesis §4.6.2.1
//! (fig. 4.47). The robot, its perception and the sonar are configured, a
//! thesis scenario picked or one drawn on the canvas, N runs played
//! ([`run_scenario`]) and each run's path drawn with the outlines at the
//! closest approach and, at a chosen time step, the sonar's sections.
//!
//! Canvas: click adds a static obstacle (or moves the start or goal, in
//! those modes); shift-click adds a moving obstacle heading for the start,
//! shift-drag one moving along the drag; right-click removes the nearest.

use crate::gui::Panel;
use crate::station::view::StationView;
use crate::tools::load_sonar_lab;
use egui::{Color32, DragValue, RichText, Ui};
use touchline_agent::frames::{Field, Point2, Pose2, Vec2};
use touchline_agent::motion::sonar::{SonarAvoidance, SonarParams};
use touchline_sim::scenarios::sonar_lab::{
    LabConfig, LabObstacle, PerceptionModel, RobotModel, Scenario, SonarLabConfig, SonarLabResult, run_scenario,
};
use touchline_widgets::sonar_view::{
    SectionState, SonarMoment, SonarObstacle, SonarRunPath, SonarScene, SonarSection, SonarView,
};

/// Width of the settings column, points.
const SETTINGS_WIDTH: f32 = 310.0;
/// Room kept under the canvas for the step slider, the summary and the
/// table's header, and for each of its first rows, points.
const BELOW_CANVAS: f32 = 100.0;
const RUN_ROW: f32 = 22.0;
const ROWS_SHOWN: usize = 8;
/// The step slider starts this long before the closest approach, s.
const STEP_LEAD: f64 = 0.6;
/// Points on each obstacle's outline tested against the sections.
const OUTLINE_SAMPLES: usize = 36;
/// Id of a drawn scenario (the thesis's are 1–3).
const DRAWN_ID: u32 = 0;
/// Right-click removes an obstacle this near the pointer, m.
const PICK_RADIUS: f64 = 1.0;
/// Canvas area always shown around start and goal, half-extents, m.
const MIN_EXTENT: (f64, f64) = (6.5, 3.0);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EditMode {
    Obstacles,
    Start,
    Goal,
}

/// The configuration a result was played with, kept beside it.
struct Played {
    lab: LabConfig,
    result: SonarLabResult,
}

pub struct SonarLabPanel {
    /// The lab file's scenarios and configurations.
    file: Result<SonarLabConfig, String>,
    pub robot: RobotModel,
    pub perception: PerceptionModel,
    pub sonar: SonarParams,
    pub scenario: Scenario,
    pub runs: usize,
    pub seed: u64,
    pub avoidance: bool,
    pub edit: EditMode,
    /// New obstacles: radius, m; moving ones' speed, m/s, and acceleration, m/s².
    pub obstacle_radius: f64,
    pub obstacle_speed: f64,
    pub obstacle_acceleration: f64,
    played: Option<Played>,
    pub error: Option<String>,
    pub selected: usize,
    pub show_sections: bool,
    pub step: usize,
    /// A shift-drag in progress: where it started and the pointer's last point.
    drag_from: Option<Point2<Field>>,
    drag_to: Option<Point2<Field>>,
}

impl Default for SonarLabPanel {
    fn default() -> Self {
        Self::new(load_sonar_lab(None).map_err(|e| e.to_string()))
    }
}

impl SonarLabPanel {
    /// Starts on the file's scenario 1 with its first sonar configuration.
    pub fn new(file: Result<SonarLabConfig, String>) -> Self {
        let fallback = Scenario {
            id: DRAWN_ID,
            name: "drawn scenario".into(),
            runs: 1,
            start: Point2::new(-6.0, 0.0),
            goal: Point2::new(6.0, 0.0),
            obstacles: Vec::new(),
        };
        let (robot, perception, sonar, scenario) = match &file {
            Ok(f) => {
                let lab = f.lab_with(
                    f.configs.first().map_or(f.sonar.number_of_sections, |c| c.number_of_sections),
                    f.configs.first().map_or(f.sonar.max_sonar_opening, |c| c.max_sonar_opening),
                    true,
                );
                (lab.robot, lab.perception, lab.sonar, f.scenarios.first().cloned().unwrap_or(fallback))
            }
            // Without the file, the panel shows why and has nothing to run.
            Err(_) => (
                RobotModel {
                    diameter: 0.5,
                    max_speed: 3.0,
                    max_acceleration: 5.0,
                    control_period: 0.02,
                    goal_tolerance: 0.05,
                    max_time: 15.0,
                },
                PerceptionModel {
                    beams: 120,
                    beam_width: 0.0,
                    max_range: 5.0,
                    translation_sigma: 0.0,
                    rotation_sigma: 0.0,
                },
                SonarParams {
                    max_sonar_opening: 0.9,
                    max_sonar_distance: 3.0,
                    threshold_distance: 1.5,
                    number_of_sections: 15,
                    body_oversize: 1.1,
                    shape: Default::default(),
                    choice: Default::default(),
                },
                fallback,
            ),
        };
        let error = file.as_ref().err().cloned();
        Self {
            runs: scenario.runs,
            file,
            robot,
            perception,
            sonar,
            scenario,
            seed: 1,
            avoidance: true,
            edit: EditMode::Obstacles,
            obstacle_radius: 0.25,
            obstacle_speed: 3.0,
            obstacle_acceleration: 0.0,
            played: None,
            error,
            selected: 0,
            show_sections: false,
            step: 0,
            drag_from: None,
            drag_to: None,
        }
    }

    pub fn result(&self) -> Option<&SonarLabResult> {
        self.played.as_ref().map(|p| &p.result)
    }

    /// Picks the lab file's scenario `id`, with its number of runs.
    pub fn select_scenario(&mut self, id: u32) {
        if let Some(s) = self.file.as_ref().ok().and_then(|f| f.scenario(id)) {
            self.scenario = s.clone();
            self.runs = s.runs;
            self.played = None;
        }
    }

    /// Plays the scenario `runs` times with the current settings.
    pub fn run(&mut self) {
        let lab = LabConfig {
            robot: self.robot.clone(),
            perception: self.perception.clone(),
            sonar: self.sonar.clone(),
            avoidance: self.avoidance,
        };
        match run_scenario(&lab, &self.scenario, self.runs, self.seed) {
            Ok(result) => {
                self.selected = 0;
                let run = &result.runs[0];
                // Start the step slider a little before the closest approach, where the sonar is busy.
                self.step = run.closest.saturating_sub((STEP_LEAD / lab.robot.control_period) as usize);
                self.played = Some(Played { lab, result });
                self.error = None;
            }
            Err(e) => {
                self.played = None;
                self.error = Some(e.to_string());
            }
        }
    }

    /// The scenario as drawn from now on: edits leave the thesis's.
    fn drawn(&mut self) -> &mut Scenario {
        if self.scenario.id != DRAWN_ID {
            self.scenario.id = DRAWN_ID;
            self.scenario.name = format!("drawn (from scenario: {})", self.scenario.name);
        }
        self.played = None;
        &mut self.scenario
    }

    pub fn add_obstacle(&mut self, centre: Point2<Field>, velocity: Vec2<Field>) {
        let (radius, acceleration) = (self.obstacle_radius, self.obstacle_acceleration);
        self.drawn().obstacles.push(LabObstacle { centre, radius, velocity, acceleration });
    }

    /// A moving obstacle's velocity along `direction` at the set speed.
    fn velocity_along(&self, direction: Vec2<Field>) -> Vec2<Field> {
        if direction.norm() < 1e-6 { Vec2::zero() } else { direction.normalized() * self.obstacle_speed }
    }

    fn settings(&mut self, ui: &mut Ui) {
        egui::CollapsingHeader::new("Robot").default_open(true).show(ui, |ui| {
            egui::Grid::new("sonar_robot").num_columns(2).show(ui, |ui| {
                let r = &mut self.robot;
                row(ui, "Diameter", DragValue::new(&mut r.diameter).range(0.1..=1.5).speed(0.01).suffix(" m"));
                row(ui, "Max speed", DragValue::new(&mut r.max_speed).range(0.1..=6.0).speed(0.05).suffix(" m/s"));
                row(
                    ui,
                    "Max acceleration",
                    DragValue::new(&mut r.max_acceleration).range(0.1..=20.0).speed(0.1).suffix(" m/s²"),
                );
                let mut ms = r.control_period * 1000.0;
                if row(ui, "Control period", DragValue::new(&mut ms).range(5.0..=100.0).speed(1.0).suffix(" ms"))
                    .changed()
                {
                    r.control_period = ms / 1000.0;
                }
                let p = &mut self.perception;
                row(
                    ui,
                    "Point noise σ",
                    DragValue::new(&mut p.translation_sigma).range(0.0..=0.5).speed(0.005).suffix(" m"),
                );
                let mut deg = p.rotation_sigma.to_degrees();
                if row(ui, "Rotation noise σ", DragValue::new(&mut deg).range(0.0..=20.0).speed(0.1).suffix("°"))
                    .changed()
                {
                    p.rotation_sigma = deg.to_radians();
                }
            });
        });
        egui::CollapsingHeader::new("Sonar").default_open(true).show(ui, |ui| {
            if let Ok(f) = &self.file {
                ui.horizontal(|ui| {
                    for c in &f.configs {
                        if ui
                            .button(&c.name)
                            .on_hover_text(format!("{} sections, {} m", c.number_of_sections, c.max_sonar_opening))
                            .clicked()
                        {
                            self.sonar.number_of_sections = c.number_of_sections;
                            self.sonar.max_sonar_opening = c.max_sonar_opening;
                        }
                    }
                });
            }
            egui::Grid::new("sonar_params").num_columns(2).show(ui, |ui| {
                let s = &mut self.sonar;
                row(ui, "Sections", DragValue::new(&mut s.number_of_sections).range(2..=120));
                row(
                    ui,
                    "Max opening",
                    DragValue::new(&mut s.max_sonar_opening).range(0.05..=5.0).speed(0.01).suffix(" m"),
                );
                row(
                    ui,
                    "Max distance",
                    DragValue::new(&mut s.max_sonar_distance).range(0.1..=10.0).speed(0.05).suffix(" m"),
                );
                row(
                    ui,
                    "Threshold",
                    DragValue::new(&mut s.threshold_distance).range(0.0..=10.0).speed(0.05).suffix(" m"),
                );
                row(
                    ui,
                    "Body oversize",
                    DragValue::new(&mut s.body_oversize).range(0.1..=3.0).speed(0.01).suffix(" ×"),
                );
            });
        });
        egui::CollapsingHeader::new("Scenario").default_open(true).show(ui, |ui| {
            let ids: Vec<(u32, String)> = self
                .file
                .as_ref()
                .map(|f| f.scenarios.iter().map(|s| (s.id, s.name.clone())).collect())
                .unwrap_or_default();
            let current =
                if self.scenario.id == DRAWN_ID { "drawn".to_string() } else { format!("{}", self.scenario.id) };
            egui::ComboBox::from_label("scenario").selected_text(current).show_ui(ui, |ui| {
                for (id, name) in &ids {
                    if ui.selectable_label(self.scenario.id == *id, format!("{id}: {name}")).clicked() {
                        self.select_scenario(*id);
                    }
                }
            });
            ui.label(RichText::new(&self.scenario.name).weak());
            ui.horizontal(|ui| {
                ui.label("Click sets:");
                ui.selectable_value(&mut self.edit, EditMode::Obstacles, "obstacle");
                ui.selectable_value(&mut self.edit, EditMode::Start, "start");
                ui.selectable_value(&mut self.edit, EditMode::Goal, "goal");
            });
            egui::Grid::new("sonar_obstacle").num_columns(2).show(ui, |ui| {
                row(
                    ui,
                    "Obstacle radius",
                    DragValue::new(&mut self.obstacle_radius).range(0.05..=1.0).speed(0.01).suffix(" m"),
                );
                row(
                    ui,
                    "Moving speed",
                    DragValue::new(&mut self.obstacle_speed).range(0.0..=6.0).speed(0.05).suffix(" m/s"),
                );
                row(
                    ui,
                    "Moving accel.",
                    DragValue::new(&mut self.obstacle_acceleration).range(0.0..=20.0).speed(0.1).suffix(" m/s²"),
                );
            });
            ui.label(RichText::new("shift-click/drag: moving obstacle · right-click: remove").weak().small());
            if ui.button("Clear obstacles").clicked() {
                self.drawn().obstacles.clear();
            }
        });
        ui.separator();
        ui.horizontal(|ui| {
            let name = ui.label("Runs");
            ui.add(DragValue::new(&mut self.runs).range(1..=50)).labelled_by(name.id);
            let name = ui.label("Seed");
            ui.add(DragValue::new(&mut self.seed)).labelled_by(name.id);
        });
        ui.checkbox(&mut self.avoidance, "Sonar avoidance (off: straight at the goal)");
        if ui.button(RichText::new("Run").strong()).clicked() {
            self.run();
        }
        if let Some(e) = &self.error {
            ui.colored_label(ui.visuals().error_fg_color, e);
        }
    }

    /// What the canvas draws from the scenario and the played runs.
    fn moment(&self, played: &Played, k: usize, with_sections: bool) -> Option<SonarMoment> {
        let run = played.result.runs.get(self.selected)?;
        let k = k.min(run.robot.len().checked_sub(1)?);
        let robot = run.robot[k];
        let obstacles: Vec<(Point2<Field>, f64)> =
            played.result.scenario.obstacles.iter().zip(&run.obstacles).map(|(o, path)| (path[k], o.radius)).collect();
        let mut sections = Vec::new();
        if with_sections && let Ok(sonar) = SonarAvoidance::new(played.lab.sonar.clone(), played.lab.robot.radius()) {
            let pose = Pose2 { position: robot, heading: run.heading };
            let target = pose.vec_to_robot(played.result.scenario.goal - robot).angle();
            let chosen = run.sections.get(k).copied().filter(|_| played.lab.avoidance);
            let n = played.lab.sonar.number_of_sections as i32;
            let points: Vec<_> = obstacles
                .iter()
                .flat_map(|&(c, r)| {
                    (0..OUTLINE_SAMPLES).map(move |i| {
                        c + Vec2::from_angle(std::f64::consts::TAU * i as f64 / OUTLINE_SAMPLES as f64) * r
                    })
                })
                .map(|p| pose.to_robot(p))
                .collect();
            for i in 0..n {
                let index = if i > n / 2 { i - n } else { i };
                let state = if chosen == Some(index) {
                    SectionState::Chosen
                } else if points.iter().any(|&p| sonar.contains(index, target, p)) {
                    SectionState::Occupied
                } else {
                    SectionState::Free
                };
                let outline = sonar.section_outline(index, target).into_iter().map(|p| pose.to_field(p)).collect();
                sections.push(SonarSection { outline, state });
            }
        }
        let note = if with_sections {
            format!("t = {:.2} s", k as f64 * played.result.period_s)
        } else {
            format!("closest {:.2} m", run.min_clearance_m)
        };
        Some(SonarMoment { robot, obstacles, sections, note })
    }

    fn canvas(&mut self, ui: &mut Ui, size: egui::Vec2) {
        let played = self.played.as_ref();
        let runs: Vec<SonarRunPath<'_>> = played
            .map(|p| p.result.runs.iter().map(|r| SonarRunPath { path: &r.robot, hit: r.hit }).collect())
            .unwrap_or_default();
        let obstacle_paths = played
            .and_then(|p| p.result.runs.get(self.selected))
            .map(|r| r.obstacles.iter().map(Vec::as_slice).collect())
            .unwrap_or_default();
        let scenario = played.map_or(&self.scenario, |p| &p.result.scenario);
        let shift = ui.input(|i| i.modifiers.shift);
        let mut scene = SonarScene {
            start: scenario.start,
            goal: scenario.goal,
            robot_radius: played.map_or(self.robot.radius(), |p| p.result.robot_radius),
            obstacles: scenario
                .obstacles
                .iter()
                .map(|o| SonarObstacle { centre: o.centre, radius: o.radius, velocity: o.velocity })
                .collect(),
            runs,
            selected: Some(self.selected),
            obstacle_paths,
            closest: played
                .and_then(|p| p.result.runs.get(self.selected).and_then(|r| self.moment(p, r.closest, false))),
            step: played.filter(|_| self.show_sections).and_then(|p| self.moment(p, self.step, true)),
            drag: None,
            min_extent: MIN_EXTENT,
        };
        scene.drag = self.drag_from.zip(self.drag_to);
        let r = SonarView::new(&scene).show(ui, size);
        let pointer = r.response.interact_pointer_pos().map(|p| r.to_field(p));
        self.drag_to = pointer;
        if r.response.drag_started() && shift {
            self.drag_from = pointer;
        }
        if r.response.drag_stopped()
            && let (Some(from), Some(to)) = (self.drag_from.take(), pointer)
        {
            let v = self.velocity_along(to - from);
            let v = if v.norm() > 0.0 { v } else { self.velocity_along(self.scenario.start - from) };
            self.add_obstacle(from, v);
        } else if r.response.clicked()
            && let Some(p) = pointer
        {
            if shift {
                let v = self.velocity_along(self.scenario.start - p);
                self.add_obstacle(p, v);
            } else {
                match self.edit {
                    EditMode::Obstacles => self.add_obstacle(p, Vec2::zero()),
                    EditMode::Start => self.drawn().start = p,
                    EditMode::Goal => self.drawn().goal = p,
                }
            }
        } else if r.response.secondary_clicked()
            && let Some(p) = pointer
        {
            let nearest = self
                .scenario
                .obstacles
                .iter()
                .enumerate()
                .map(|(i, o)| (i, o.centre.distance(p)))
                .filter(|&(_, d)| d < PICK_RADIUS)
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((i, _)) = nearest {
                self.drawn().obstacles.remove(i);
            }
        }
    }

    fn results(&mut self, ui: &mut Ui) {
        let Some(played) = &self.played else {
            ui.label("Press Run to play the scenario.");
            return;
        };
        let run_len = played.result.runs.get(self.selected).map_or(1, |r| r.robot.len());
        let period = played.result.period_s;
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.show_sections, "Sonar sections at step");
            ui.add_enabled(
                self.show_sections,
                egui::Slider::new(&mut self.step, 0..=run_len.saturating_sub(1))
                    .text("step")
                    .custom_formatter(move |k, _| format!("{k:.0} (t = {:.2} s)", k * period)),
            );
            ui.label(RichText::new("occupancy from the true obstacle outlines").weak().small());
        });
        let f = &played.result.figures;
        let fmt = |v: Option<f64>| v.filter(|v| v.is_finite()).map_or("-".to_string(), |v| format!("{v:.2}"));
        ui.label(
            RichText::new(format!(
                "Runs: {}; min distance {} m (without hit {} m), mean time {} s, hits {} / {} ({:.1} %), reached {}",
                f.runs,
                fmt(Some(f.min_distance_m)),
                fmt(f.min_distance_no_hit_m),
                fmt(f.time_s),
                f.hits,
                f.runs,
                100.0 * f.hits as f64 / f.runs.max(1) as f64,
                f.reached
            ))
            .strong(),
        );
        let mut select = None;
        egui::ScrollArea::vertical().max_height(ui.available_height()).show(ui, |ui| {
            egui::Grid::new("sonar_runs").striped(true).num_columns(5).show(ui, |ui| {
                for h in ["run", "min distance (m)", "time (s)", "hit", "seed"] {
                    ui.strong(h);
                }
                ui.end_row();
                for (i, r) in played.result.runs.iter().enumerate() {
                    if ui.selectable_label(self.selected == i, format!("run {}", i + 1)).clicked() {
                        select = Some(i);
                    }
                    ui.label(fmt(Some(r.min_clearance_m)));
                    ui.label(fmt(r.time_s));
                    if r.hit {
                        ui.colored_label(Color32::from_rgb(210, 30, 30), "hit");
                    } else {
                        ui.label("no");
                    }
                    ui.monospace(format!("{:016x}", r.seed));
                    ui.end_row();
                }
            });
        });
        if let Some(i) = select {
            self.selected = i;
        }
    }

    /// The whole panel: settings on the left, canvas and runs on the right.
    pub fn show(&mut self, ui: &mut Ui) {
        egui::Panel::left("sonar_lab_settings").exact_size(SETTINGS_WIDTH).resizable(false).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| self.settings(ui));
        });
        egui::CentralPanel::default_margins().show(ui, |ui| {
            let size = ui.available_size();
            let rows = self.played.as_ref().map_or(1, |p| p.result.runs.len().min(ROWS_SHOWN));
            let below = BELOW_CANVAS + RUN_ROW * rows as f32;
            let canvas = egui::vec2(size.x, (size.y - below).max(200.0));
            self.canvas(ui, canvas);
            self.results(ui);
        });
    }
}

fn row(ui: &mut Ui, label: &str, widget: impl egui::Widget) -> egui::Response {
    let name = ui.label(label);
    let r = ui.add(widget).labelled_by(name.id);
    ui.end_row();
    r
}

impl Panel for SonarLabPanel {
    fn title(&self) -> &str {
        "Sonar lab"
    }

    fn ui(&mut self, ui: &mut Ui, _view: &StationView) {
        self.show(ui);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_the_default_scenario_and_draws_its_sections() {
        let mut p = SonarLabPanel::default();
        assert_eq!(p.scenario.id, 1);
        p.run();
        let played = p.played.as_ref().unwrap();
        assert_eq!(played.result.figures.runs, 1);
        let closest = p.moment(played, played.result.runs[0].closest, true).unwrap();
        assert_eq!(closest.sections.len(), p.sonar.number_of_sections);
        // Near the obstacle, some section is occupied and one was chosen.
        assert!(closest.sections.iter().any(|s| s.state == SectionState::Occupied));
        assert_eq!(closest.sections.iter().filter(|s| s.state == SectionState::Chosen).count(), 1);
    }

    #[test]
    fn editing_draws_a_new_scenario_and_bad_settings_show_an_error() {
        let mut p = SonarLabPanel::default();
        p.run();
        p.add_obstacle(Point2::new(1.0, 1.0), Vec2::zero());
        assert_eq!(p.scenario.id, DRAWN_ID);
        assert_eq!(p.scenario.obstacles.len(), 2);
        assert!(p.result().is_none(), "an edit invalidates the runs");
        p.sonar.number_of_sections = 1;
        p.run();
        assert!(p.error.as_deref().is_some_and(|e| e.contains("number_of_sections")), "{:?}", p.error);
    }
}
