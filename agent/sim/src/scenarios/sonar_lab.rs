//! The sonar analysis tool (thesis §4.6.2.1): one omnidirectional robot
//! drives to a goal among round obstacles, steered by the sonar
//! ([`touchline_agent::motion::sonar`]), so that parameter sets can be compared before they
//! go on a robot. The thesis's three scenarios (figs. 4.48–4.50) and three
//! sonar configurations come from `assets/sonar/lab.toml`; a scenario of
//! one's own is the same [`Scenario`] type.
//!
//! - **Robot.** Holonomic, its heading fixed towards the goal, speed
//!   limited and ramped by a bounded acceleration, slowing down to stop on
//!   the goal; one control step every `control_period`. Bodies pass through
//!   each other: a contact is counted, not simulated.
//! - **Perception.** A ring of beams in the robot frame, each returning
//!   the nearest obstacle surface within its width, placed on its axis (a
//!   sonar's echo, or a vision scan line when the width is 0). As in the
//!   thesis, the perceived points carry Gaussian noise: a translation of
//!   each point and a rotation of the whole frame's points.
//! - **Figures.** Clearance is the distance between the robot's body and
//!   an obstacle's surface; a run *hits* when it is ever ≤ 0. Time is from
//!   the start until the robot is within `goal_tolerance` of the goal.

use serde::{Deserialize, Serialize};
use touchline_agent::config::{ConfigError, invalid, parse_toml};
use touchline_agent::frames::{Field, Point2, Pose2, Robot, Vec2, wrap_angle};
use touchline_agent::math::rng::SimRng;
use touchline_agent::motion::sonar::{ObstacleReading, SonarAvoidance, SonarError, SonarParams};

/// The simulated robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotModel {
    pub diameter: f64,
    /// m/s.
    pub max_speed: f64,
    /// Bound on the change of the velocity vector, m/s².
    pub max_acceleration: f64,
    /// One sonar decision and velocity command per period, s.
    pub control_period: f64,
    /// The goal is reached this near, m.
    pub goal_tolerance: f64,
    /// A run not at its goal by then ends unfinished, s.
    pub max_time: f64,
}

/// The simulated obstacle perception.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerceptionModel {
    /// Beams evenly spread around the robot, the first straight ahead.
    pub beams: usize,
    /// Full width of each beam's cone, rad.
    pub beam_width: f64,
    /// Nothing is seen farther, m.
    pub max_range: f64,
    /// σ of each perceived point's displacement, in x and in y, m.
    pub translation_sigma: f64,
    /// σ of one rotation of all of a frame's points about the robot, rad.
    pub rotation_sigma: f64,
}

/// One of the sonar configurations compared: the properties varied.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SonarConfigSet {
    pub name: String,
    pub number_of_sections: usize,
    pub max_sonar_opening: f64,
}

/// A round obstacle, at rest or moving in a straight line.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabObstacle {
    /// Centre at time 0.
    pub centre: Point2<Field>,
    pub radius: f64,
    /// Cruise velocity, m/s (zero: static).
    #[serde(default)]
    pub velocity: Vec2<Field>,
    /// Reaches the cruise velocity from rest at this rate, m/s²; 0: moves
    /// at it from the start.
    #[serde(default)]
    pub acceleration: f64,
}

impl LabObstacle {
    /// Centre at time `t`.
    pub fn centre_at(&self, t: f64) -> Point2<Field> {
        let speed = self.velocity.norm();
        if speed == 0.0 {
            return self.centre;
        }
        let along = if self.acceleration > 0.0 {
            let ramp = speed / self.acceleration;
            if t < ramp { 0.5 * self.acceleration * t * t } else { 0.5 * speed * ramp + speed * (t - ramp) }
        } else {
            speed * t
        };
        self.centre + self.velocity.normalized() * along
    }
}

/// Where the robot starts and must go, and what is in the way.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// The thesis numbers its scenarios 1–3.
    pub id: u32,
    pub name: String,
    /// Runs for the table (several where noise changes the outcome).
    pub runs: usize,
    pub start: Point2<Field>,
    pub goal: Point2<Field>,
    #[serde(default)]
    pub obstacles: Vec<LabObstacle>,
}

/// The whole lab file: `assets/sonar/lab.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SonarLabConfig {
    pub robot: RobotModel,
    pub perception: PerceptionModel,
    /// The properties shared by every configuration.
    pub sonar: SonarParams,
    pub configs: Vec<SonarConfigSet>,
    pub scenarios: Vec<Scenario>,
}

/// What one simulation runs with.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LabConfig {
    pub robot: RobotModel,
    pub perception: PerceptionModel,
    pub sonar: SonarParams,
    /// Off: the robot drives straight at the goal (the reference).
    pub avoidance: bool,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SonarLabError {
    #[error("{0}")]
    Sonar(#[from] SonarError),
    #[error("invalid lab setting: {0}")]
    Invalid(String),
}

fn check(ok: bool, what: impl FnOnce() -> String) -> Result<(), SonarLabError> {
    if ok { Ok(()) } else { Err(SonarLabError::Invalid(what())) }
}

fn finite_positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

fn finite_non_negative(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}

impl RobotModel {
    pub fn radius(&self) -> f64 {
        self.diameter / 2.0
    }

    fn validate(&self) -> Result<(), SonarLabError> {
        for (name, v) in [
            ("robot.diameter", self.diameter),
            ("robot.max_speed", self.max_speed),
            ("robot.max_acceleration", self.max_acceleration),
            ("robot.control_period", self.control_period),
            ("robot.goal_tolerance", self.goal_tolerance),
            ("robot.max_time", self.max_time),
        ] {
            check(finite_positive(v), || format!("{name} = {v} must be finite and > 0"))?;
        }
        check(self.max_time / self.control_period <= 1e6, || "robot.max_time is over a million periods".into())
    }
}

impl PerceptionModel {
    fn validate(&self) -> Result<(), SonarLabError> {
        check((1..=10_000).contains(&self.beams), || format!("perception.beams = {} must be 1..=10000", self.beams))?;
        check(finite_positive(self.max_range), || format!("perception.max_range = {} must be > 0", self.max_range))?;
        for (name, v) in [
            ("perception.beam_width", self.beam_width),
            ("perception.translation_sigma", self.translation_sigma),
            ("perception.rotation_sigma", self.rotation_sigma),
        ] {
            check(finite_non_negative(v), || format!("{name} = {v} must be finite and ≥ 0"))?;
        }
        Ok(())
    }
}

impl Scenario {
    pub fn validate(&self) -> Result<(), SonarLabError> {
        let name = &self.name;
        check(self.start.is_finite() && self.goal.is_finite(), || {
            format!("scenario {name}: start and goal must be finite")
        })?;
        check(self.start != self.goal, || format!("scenario {name}: start and goal are the same point"))?;
        for (i, o) in self.obstacles.iter().enumerate() {
            check(o.centre.is_finite() && finite_positive(o.radius), || {
                format!("scenario {name}: obstacle {i} needs a finite centre and a radius > 0")
            })?;
            check(o.velocity.x.is_finite() && o.velocity.y.is_finite() && finite_non_negative(o.acceleration), || {
                format!("scenario {name}: obstacle {i} needs a finite velocity and an acceleration ≥ 0")
            })?;
        }
        Ok(())
    }
}

impl LabConfig {
    pub fn validate(&self) -> Result<(), SonarLabError> {
        self.robot.validate()?;
        self.perception.validate()?;
        self.sonar.validate(Some(self.robot.radius()))?;
        Ok(())
    }
}

impl SonarLabConfig {
    /// Parses and checks the lab file's text (the caller reads the file).
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let c: Self = parse_toml(text, source_name)?;
        c.validate().map_err(|e| invalid(source_name, e.to_string()))?;
        Ok(c)
    }

    fn validate(&self) -> Result<(), SonarLabError> {
        self.robot.validate()?;
        self.perception.validate()?;
        check(!self.configs.is_empty(), || "no sonar configs".into())?;
        for i in 0..self.configs.len() {
            self.lab(i, true)?.validate()?;
        }
        for (i, s) in self.scenarios.iter().enumerate() {
            s.validate()?;
            check(s.runs >= 1, || format!("scenario {} needs runs ≥ 1", s.name))?;
            check(self.scenarios[..i].iter().all(|o| o.id != s.id), || format!("scenario id {} repeats", s.id))?;
        }
        Ok(())
    }

    /// The scenario numbered `id`.
    pub fn scenario(&self, id: u32) -> Option<&Scenario> {
        self.scenarios.iter().find(|s| s.id == id)
    }

    /// The lab with configuration `index` (0-based) of [`Self::configs`].
    pub fn lab(&self, index: usize, avoidance: bool) -> Result<LabConfig, SonarLabError> {
        let set = self.configs.get(index).ok_or_else(|| {
            SonarLabError::Invalid(format!("sonar config {index} does not exist ({} known)", self.configs.len()))
        })?;
        Ok(self.lab_with(set.number_of_sections, set.max_sonar_opening, avoidance))
    }

    /// The lab with the shared sonar properties and these two varied ones
    /// (what `--sections N --opening M` give); check it with
    /// [`LabConfig::validate`] or let [`run_scenario`] do it.
    pub fn lab_with(&self, number_of_sections: usize, max_sonar_opening: f64, avoidance: bool) -> LabConfig {
        LabConfig {
            robot: self.robot.clone(),
            perception: self.perception.clone(),
            sonar: SonarParams { number_of_sections, max_sonar_opening, ..self.sonar.clone() },
            avoidance,
        }
    }
}

/// One simulated run, sampled every control period (sample k at k·period).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SonarRun {
    /// The seed of this run's noise: [`run_once`] with it plays it again.
    pub seed: u64,
    /// Robot centre per sample.
    pub robot: Vec<Point2<Field>>,
    /// Per obstacle, its centre per sample.
    pub obstacles: Vec<Vec<Point2<Field>>>,
    /// The robot's fixed heading (towards the goal), field frame, rad: the
    /// robot frame of [`SonarAvoidance::section_outline`].
    pub heading: f64,
    /// Direction the robot was sent in after each sample but the last, field frame, rad.
    pub directions: Vec<f64>,
    /// The sonar section chosen after each sample but the last (0 without avoidance).
    pub sections: Vec<i32>,
    /// Smallest clearance to any obstacle per sample, m (+∞ with none).
    pub clearance: Vec<f64>,
    /// The sample of least clearance: where to draw the outlines.
    pub closest: usize,
    pub min_clearance_m: f64,
    pub hit: bool,
    /// Time to the goal, s; None when not reached within `max_time`.
    pub time_s: Option<f64>,
}

/// Summary of a scenario's runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SonarFigures {
    /// Least clearance over all runs, m (negative: the bodies overlapped).
    pub min_distance_m: f64,
    /// Least clearance over the runs without a hit (the thesis's table 4.11), m.
    pub min_distance_no_hit_m: Option<f64>,
    /// Mean time to the goal over the runs that reached it, s.
    pub time_s: Option<f64>,
    /// Runs with a contact (clearance ≤ 0).
    pub hits: usize,
    pub runs: usize,
    /// Runs that reached the goal.
    pub reached: usize,
}

/// A scenario's runs and their figures, with what the GUI needs to draw them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SonarLabResult {
    pub scenario: Scenario,
    pub period_s: f64,
    pub robot_radius: f64,
    pub runs: Vec<SonarRun>,
    pub figures: SonarFigures,
}

/// One row of the thesis-style table (tables 4.9–4.11).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SonarTableRow {
    pub scenario: u32,
    pub scenario_name: String,
    pub config: String,
    pub number_of_sections: usize,
    pub max_sonar_opening: f64,
    #[serde(flatten)]
    pub figures: SonarFigures,
}

/// Nearest obstacle surface within the beam on `axis` of half-width `half`,
/// for an obstacle of radius `r` centred at `c` (robot frame).
fn beam_range(c: Vec2<Robot>, r: f64, axis: f64, half: f64) -> Option<f64> {
    let dist = c.norm();
    if dist <= r {
        return Some(0.0);
    }
    if wrap_angle(c.angle() - axis).abs() <= half {
        return Some(dist - r);
    }
    // Otherwise the nearest point in the cone lies on one of its edges.
    [axis - half, axis + half]
        .into_iter()
        .filter_map(|edge| {
            let u = Vec2::<Robot>::from_angle(edge);
            let b = c.dot(u);
            let disc = b * b - (dist * dist - r * r);
            (disc >= 0.0 && b - disc.sqrt() > 0.0).then(|| b - disc.sqrt())
        })
        .min_by(f64::total_cmp)
}

/// What the robot perceives at `pose` of obstacles at `centres`.
fn perceive(
    p: &PerceptionModel,
    pose: &Pose2,
    obstacles: &[LabObstacle],
    centres: &[Point2<Field>],
    rng: &mut SimRng,
) -> Vec<ObstacleReading> {
    let local: Vec<(Vec2<Robot>, f64)> =
        obstacles.iter().zip(centres).map(|(o, &c)| (pose.to_robot(c).coords(), o.radius)).collect();
    let rotation = rng.gaussian(p.rotation_sigma);
    let mut readings = Vec::new();
    for i in 0..p.beams {
        let axis = i as f64 * std::f64::consts::TAU / p.beams as f64;
        let nearest =
            local.iter().filter_map(|&(c, r)| beam_range(c, r, axis, p.beam_width / 2.0)).min_by(f64::total_cmp);
        let Some(range) = nearest.filter(|&d| d <= p.max_range) else { continue };
        let seen = Vec2::<Robot>::from_angle(axis + rotation) * range
            + Vec2::new(rng.gaussian(p.translation_sigma), rng.gaussian(p.translation_sigma));
        readings.push(ObstacleReading::from_point(Point2::origin() + seen));
    }
    readings
}

fn clearance(at: Point2<Field>, robot_radius: f64, obstacles: &[LabObstacle], centres: &[Point2<Field>]) -> f64 {
    obstacles.iter().zip(centres).map(|(o, &c)| at.distance(c) - robot_radius - o.radius).fold(f64::INFINITY, f64::min)
}

/// Plays `scenario` once with the noise of `seed`.
pub fn run_once(lab: &LabConfig, scenario: &Scenario, seed: u64) -> Result<SonarRun, SonarLabError> {
    lab.validate()?;
    scenario.validate()?;
    let robot = &lab.robot;
    let radius = robot.radius();
    let mut sonar = SonarAvoidance::new(lab.sonar.clone(), radius)?;
    let mut rng = SimRng::seeded(seed);
    let dt = robot.control_period;
    let steps = (robot.max_time / dt).ceil() as usize;
    let heading = (scenario.goal - scenario.start).angle();
    let mut pose = Pose2 { position: scenario.start, heading };
    let mut velocity = Vec2::<Field>::zero();
    let mut run = SonarRun {
        seed,
        robot: Vec::with_capacity(steps + 1),
        obstacles: vec![Vec::with_capacity(steps + 1); scenario.obstacles.len()],
        heading,
        directions: Vec::with_capacity(steps),
        sections: Vec::with_capacity(steps),
        clearance: Vec::with_capacity(steps + 1),
        closest: 0,
        min_clearance_m: f64::INFINITY,
        hit: false,
        time_s: None,
    };
    for k in 0..=steps {
        let t = k as f64 * dt;
        let centres: Vec<Point2<Field>> = scenario.obstacles.iter().map(|o| o.centre_at(t)).collect();
        let gap = clearance(pose.position, radius, &scenario.obstacles, &centres);
        run.robot.push(pose.position);
        for (path, &c) in run.obstacles.iter_mut().zip(&centres) {
            path.push(c);
        }
        if gap < run.min_clearance_m {
            run.min_clearance_m = gap;
            run.closest = k;
        }
        run.clearance.push(gap);
        let to_goal = scenario.goal - pose.position;
        if to_goal.norm() <= robot.goal_tolerance {
            run.time_s = Some(t);
            break;
        }
        if k == steps {
            break;
        }
        let target = pose.vec_to_robot(to_goal).angle();
        let (direction, section) = if lab.avoidance {
            let readings = perceive(&lab.perception, &pose, &scenario.obstacles, &centres, &mut rng);
            let d = sonar.step(&readings, target)?;
            (d.direction, d.index)
        } else {
            (target, 0)
        };
        let field_direction = wrap_angle(direction + heading);
        run.directions.push(field_direction);
        run.sections.push(section);
        // Stop on the goal: never faster than braking at max_acceleration allows.
        let speed = robot.max_speed.min((2.0 * robot.max_acceleration * to_goal.norm()).sqrt());
        let wanted = Vec2::from_angle(field_direction) * speed;
        velocity += (wanted - velocity).clamped(robot.max_acceleration * dt);
        pose.position += velocity * dt;
    }
    run.hit = run.min_clearance_m <= 0.0;
    Ok(run)
}

/// Plays `scenario` `runs` times, run i with the i-th seed drawn from `seed`.
pub fn run_scenario(
    lab: &LabConfig,
    scenario: &Scenario,
    runs: usize,
    seed: u64,
) -> Result<SonarLabResult, SonarLabError> {
    check(runs >= 1, || "runs must be at least 1".into())?;
    let mut seeds = SimRng::seeded(seed);
    let runs = (0..runs).map(|_| run_once(lab, scenario, seeds.next_u64())).collect::<Result<Vec<_>, _>>()?;
    let figures = figures(&runs);
    Ok(SonarLabResult {
        scenario: scenario.clone(),
        period_s: lab.robot.control_period,
        robot_radius: lab.robot.radius(),
        runs,
        figures,
    })
}

fn figures(runs: &[SonarRun]) -> SonarFigures {
    let times: Vec<f64> = runs.iter().filter_map(|r| r.time_s).collect();
    let least = |rs: &mut dyn Iterator<Item = &SonarRun>| rs.map(|r| r.min_clearance_m).reduce(f64::min);
    SonarFigures {
        min_distance_m: least(&mut runs.iter()).unwrap_or(f64::INFINITY),
        min_distance_no_hit_m: least(&mut runs.iter().filter(|r| !r.hit)),
        time_s: (!times.is_empty()).then(|| times.iter().sum::<f64>() / times.len() as f64),
        hits: runs.iter().filter(|r| r.hit).count(),
        runs: runs.len(),
        reached: times.len(),
    }
}

/// Every scenario of the lab file with every sonar configuration, each
/// scenario with its own number of runs, all from the same `seed`.
pub fn sonar_table(config: &SonarLabConfig, seed: u64) -> Result<Vec<SonarTableRow>, SonarLabError> {
    let mut rows = Vec::new();
    for scenario in &config.scenarios {
        for (i, set) in config.configs.iter().enumerate() {
            let result = run_scenario(&config.lab(i, true)?, scenario, scenario.runs, seed)?;
            rows.push(SonarTableRow {
                scenario: scenario.id,
                scenario_name: scenario.name.clone(),
                config: set.name.clone(),
                number_of_sections: set.number_of_sections,
                max_sonar_opening: set.max_sonar_opening,
                figures: result.figures,
            });
        }
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    const LAB: &str = include_str!("../../../../assets/sonar/lab.toml");

    fn config() -> SonarLabConfig {
        SonarLabConfig::from_toml_str(LAB, "lab.toml").unwrap()
    }

    #[test]
    fn asset_holds_the_thesis_setup() {
        let c = config();
        assert_eq!(c.scenarios.iter().map(|s| s.id).collect::<Vec<_>>(), vec![1, 2, 3]);
        let sets: Vec<_> = c.configs.iter().map(|s| (s.number_of_sections, s.max_sonar_opening)).collect();
        assert_eq!(sets, vec![(15, 0.9), (15, 1.5), (30, 1.5)]);
        assert_eq!((c.sonar.max_sonar_distance, c.sonar.threshold_distance, c.sonar.body_oversize), (3.0, 1.5, 1.1));
        assert_eq!((c.robot.max_speed, c.robot.control_period), (3.0, 0.02));
        assert_eq!(c.scenario(3).unwrap().runs, 8);
        // The corridor of scenario 2 is about 1 m wide between the surfaces.
        let s2 = c.scenario(2).unwrap();
        let (a, b) = (&s2.obstacles[0], &s2.obstacles[1]);
        let gap = a.centre.distance(b.centre) - a.radius - b.radius;
        assert!((gap - 1.0).abs() < 0.1, "{gap}");
        // The obstacle of scenario 3 comes straight at the robot at its speed.
        let o = &c.scenario(3).unwrap().obstacles[0];
        assert!((o.velocity.norm() - 3.0).abs() < 1e-9);
    }

    #[test]
    fn bad_lab_files_are_named() {
        let e = SonarLabConfig::from_toml_str(&LAB.replace("diameter = 0.5", "diameter = -0.5"), "lab.toml");
        assert!(e.unwrap_err().to_string().contains("robot.diameter"));
        let e = SonarLabConfig::from_toml_str(&LAB.replace("[robot]", "[robot]\nwheels = 3"), "lab.toml");
        let e = e.unwrap_err();
        assert!(e.message.contains("wheels") && e.line > 0, "{e}");
        let e = SonarLabConfig::from_toml_str(&LAB.replace("id = 3", "id = 1"), "lab.toml");
        assert!(e.unwrap_err().to_string().contains("repeats"));
        let mut lab = config().lab(0, true).unwrap();
        lab.sonar.number_of_sections = 1;
        assert!(run_scenario(&lab, config().scenario(1).unwrap(), 1, 0).is_err());
        assert!(config().lab(7, true).is_err());
        assert!(run_scenario(&config().lab(0, true).unwrap(), config().scenario(1).unwrap(), 0, 0).is_err());
    }

    #[test]
    fn beam_sees_the_nearest_surface_in_its_cone() {
        let c = Vec2::<Robot>::new(2.0, 0.0);
        assert!((beam_range(c, 0.25, 0.0, 0.0).unwrap() - 1.75).abs() < 1e-12);
        // Off axis by 10° with a 0-width beam: missed; a 30°-wide beam sees
        // it through its edge, farther than the nearest point.
        let off = c.rotated(10f64.to_radians());
        assert!(beam_range(off, 0.25, 0.0, 0.0).is_none());
        let edge = beam_range(off, 0.25, 0.0, 15f64.to_radians()).unwrap();
        assert!((edge - 1.75).abs() < 1e-12);
        let edge = beam_range(off, 0.25, 0.0, 4f64.to_radians()).unwrap();
        assert!(edge > 1.75 && edge < 2.0, "{edge}");
        assert!(beam_range(-c, 0.25, 0.0, 0.2).is_none());
    }

    #[test]
    fn scenario_one_reaches_the_goal_without_a_hit() {
        let c = config();
        let s1 = c.scenario(1).unwrap();
        for i in 0..c.configs.len() {
            let r = run_scenario(&c.lab(i, true).unwrap(), s1, 2, 5).unwrap();
            let f = &r.figures;
            assert_eq!((f.hits, f.reached, f.runs), (0, 2, 2), "config {i}: {f:?}");
            assert!(f.min_distance_m > 0.05, "config {i}: {f:?}");
            // The detour costs time over the straight 12 m at 3 m/s.
            assert!(f.time_s.unwrap() > 4.0 && f.time_s.unwrap() < 6.0, "config {i}: {f:?}");
            let run = &r.runs[0];
            assert!(run.robot.last().unwrap().distance(s1.goal) <= c.robot.goal_tolerance);
            assert_eq!(run.clearance[run.closest], run.min_clearance_m);
            // It went round: at the closest sample it is off the straight line.
            assert!(run.robot[run.closest].y.abs() > 0.5, "{:?}", run.robot[run.closest]);
        }
    }

    #[test]
    fn scenario_one_without_avoidance_hits_the_obstacle() {
        let c = config();
        let r = run_scenario(&c.lab(0, false).unwrap(), c.scenario(1).unwrap(), 1, 5).unwrap();
        assert_eq!(r.figures.hits, 1);
        assert!(r.figures.min_distance_m < -0.4, "{:?}", r.figures);
        assert_eq!(r.figures.min_distance_no_hit_m, None);
        // A straight run takes the braking-limited straight-line time.
        // Speed-up, cruise and braking, less the braking left inside the tolerance.
        let (v, a, tol) = (c.robot.max_speed, c.robot.max_acceleration, c.robot.goal_tolerance);
        let straight = 12.0 / v + v / a - (2.0 * tol / a).sqrt();
        let t = r.figures.time_s.unwrap();
        assert!((t - straight).abs() < 0.05, "{t} against {straight}");
    }

    #[test]
    fn narrow_corridor_config_drives_through_scenario_two() {
        // Without noise: the 0.9 m sections leave 5 cm each side to the
        // surfaces of a 1 m gap, less than the file's 0.05 m σ.
        let c = config();
        let s2 = c.scenario(2).unwrap();
        let quiet = |i| {
            let mut lab = c.lab(i, true).unwrap();
            lab.perception.translation_sigma = 0.0;
            lab.perception.rotation_sigma = 0.0;
            lab
        };
        let narrow = run_scenario(&quiet(0), s2, 1, 3).unwrap();
        let wide = run_scenario(&quiet(1), s2, 1, 3).unwrap();
        let max_y = |r: &SonarLabResult| r.runs[0].robot.iter().map(|p| p.y.abs()).fold(0.0, f64::max);
        assert!(max_y(&narrow) < 0.25, "{}", max_y(&narrow));
        assert!(max_y(&wide) > 0.75, "{}", max_y(&wide));
        assert!(narrow.figures.time_s.unwrap() < wide.figures.time_s.unwrap());
        assert_eq!(narrow.figures.hits, 0);
    }

    #[test]
    fn moving_obstacle_paths_are_recorded() {
        let c = config();
        let s3 = c.scenario(3).unwrap();
        let r = run_scenario(&c.lab(0, true).unwrap(), s3, 1, 1).unwrap();
        let run = &r.runs[0];
        assert_eq!(run.obstacles.len(), 1);
        assert_eq!(run.obstacles[0].len(), run.robot.len());
        assert_eq!(run.directions.len() + 1, run.robot.len());
        assert_eq!(run.sections.len(), run.directions.len());
        // The head-on obstacle made the sonar deviate, and the sent direction
        // is the chosen section's.
        let k = run.sections.iter().position(|&i| i != 0).expect("a deviation");
        let step = std::f64::consts::TAU / c.sonar.number_of_sections as f64;
        let pos = run.robot[k];
        let target = (s3.goal - pos).angle();
        let expected = wrap_angle(target + run.sections[k] as f64 * step);
        assert!(wrap_angle(run.directions[k] - expected).abs() < 1e-9);
        assert!(run.obstacles[0].last().unwrap().x < s3.obstacles[0].centre.x - 5.0);
    }

    #[test]
    fn same_seed_same_runs_other_seed_other_noise() {
        let c = config();
        let lab = c.lab(2, true).unwrap();
        let s3 = c.scenario(3).unwrap();
        let a = run_scenario(&lab, s3, 3, 11).unwrap();
        let b = run_scenario(&lab, s3, 3, 11).unwrap();
        assert_eq!(a, b);
        let other = run_scenario(&lab, s3, 3, 12).unwrap();
        assert_ne!(a.runs[0].robot, other.runs[0].robot);
        // A run replays from its own seed.
        assert_eq!(run_once(&lab, s3, a.runs[1].seed).unwrap(), a.runs[1]);
    }

    #[test]
    fn user_scenario_with_a_crossing_obstacle() {
        let c = config();
        let s = Scenario {
            id: 99,
            name: "crossing".into(),
            runs: 1,
            start: Point2::new(-4.0, 0.0),
            goal: Point2::new(4.0, 1.0),
            obstacles: vec![LabObstacle {
                centre: Point2::new(0.0, -3.0),
                radius: 0.3,
                velocity: Vec2::new(0.0, 1.0),
                acceleration: 0.0,
            }],
        };
        let r = run_scenario(&c.lab(0, true).unwrap(), &s, 1, 2).unwrap();
        assert_eq!(r.figures.reached, 1);
        assert!((r.runs[0].obstacles[0][50].y - (-3.0 + 50.0 * 0.02)).abs() < 1e-9);
        let mut bad = s.clone();
        bad.obstacles[0].radius = f64::NAN;
        assert!(run_scenario(&c.lab(0, true).unwrap(), &bad, 1, 2).is_err());
    }

    #[test]
    fn obstacle_ramps_to_its_velocity() {
        let o = LabObstacle {
            centre: Point2::new(6.0, 0.0),
            radius: 0.25,
            velocity: Vec2::new(-3.0, 0.0),
            acceleration: 5.0,
        };
        assert!((o.centre_at(0.4).x - (6.0 - 0.5 * 5.0 * 0.16)).abs() < 1e-12);
        assert!((o.centre_at(1.6).x - (6.0 - 0.9 - 3.0)).abs() < 1e-12);
    }

    /// The thesis-style table: `cargo test -p touchline-agent --release --lib
    /// sonar_lab::tests::print_table -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn print_table() {
        let noisy = config();
        let mut quiet = noisy.clone();
        quiet.perception.translation_sigma = 0.0;
        quiet.perception.rotation_sigma = 0.0;
        for (label, c) in [("noise as in lab.toml", noisy), ("no perception noise", quiet)] {
            println!("{label}:");
            for row in sonar_table(&c, 1).unwrap() {
                println!("{}", serde_json::to_string(&row).unwrap());
            }
        }
    }

    #[test]
    fn figures_serialize_with_their_names() {
        let c = config();
        let r = run_scenario(&c.lab(0, true).unwrap(), c.scenario(1).unwrap(), 1, 1).unwrap();
        let json = serde_json::to_value(&r.figures).unwrap();
        for key in ["min_distance_m", "time_s", "hits", "runs"] {
            assert!(json.get(key).is_some(), "{key} missing in {json}");
        }
        let row = SonarTableRow {
            scenario: 1,
            scenario_name: "s".into(),
            config: "c".into(),
            number_of_sections: 15,
            max_sonar_opening: 0.9,
            figures: r.figures.clone(),
        };
        assert_eq!(serde_json::to_value(&row).unwrap()["hits"], 0);
    }
}
