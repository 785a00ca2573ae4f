//! Reactive obstacle avoidance, the "sonar" (thesis §4.6, Algorithms 5 and 6).
//!
//! The space around the robot is cut into `number_of_sections` directions,
//! one every 2π/N, section 0 pointing straight at the target. A section is
//! occupied when an obstacle point lies inside its shape; the robot takes
//! the free section of least deviation, searched in the order of the
//! choice rule.
//!
//! - **Shape (§4.6.2, fig. 4.46).** A triangle that does not start at the
//!   robot centre, followed by a corridor: at the source (the line through
//!   the robot centre perpendicular to the section) the section is
//!   `2·body_oversize·radius` wide; it opens linearly until
//!   `threshold_distance`, where it is `max_sonar_opening` wide, and keeps
//!   that width as a corridor up to `max_sonar_distance`. The part of the
//!   triangle behind the source is "the back" and is not considered. The
//!   previous model (§4.6.1, fig. 4.45) is kept for comparison: simple
//!   slices from the robot centre, 2π/N wide, up to `max_sonar_distance`.
//! - **Choice.** Algorithm 5: search alternately on both sides of the
//!   target, first free wins. Algorithm 6: the last chosen index is state;
//!   with a deviation in course the search keeps its side (see
//!   [`search_order`]). Where the pseudo-code and the prose of Algorithm 6
//!   disagree (the opposite-side counter of the "moving away" branch
//!   restarts at 1 in the listing, but "from the equivalent to half last
//!   deviation, where the algorithm stopped before" in the text), the text
//!   is followed.
//!
//! With no free section both algorithms end with deviation 0: the robot
//! heads for the target; [`SonarDecision::blocked`] says so.
//!
//! Section indices are signed here: +k is k steps counter-clockwise (left)
//! of the target, −k clockwise; with an even N, +N/2 and −N/2 are the same
//! section. With no deviation in course the left side is searched first.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::{Point2, Robot, Vec2, wrap_angle};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, TAU};

/// The shape of a section.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SectionShape {
    /// §4.6.2: triangle from the robot's border, then a corridor.
    #[default]
    TriangleCorridor,
    /// §4.6.1: a simple slice from the robot centre.
    Slice,
}

/// The order in which sections are searched.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChoiceRule {
    /// Algorithm 6: the last direction keeps the deviation's side.
    #[default]
    LastDirection,
    /// Algorithm 5: always alternate from the target, no memory.
    Alternating,
}

/// The sonar's parameters (thesis names in camelCase, here snake_case).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SonarParams {
    /// Width of the corridor part of a section, m.
    pub max_sonar_opening: f64,
    /// Length of a section: obstacles farther are ignored, m.
    pub max_sonar_distance: f64,
    /// Where the triangle ends and the corridor begins, from the source, m.
    pub threshold_distance: f64,
    /// Sections around the robot: the resolution of the direction.
    pub number_of_sections: usize,
    /// Factor on the robot radius giving the half-width at the source.
    pub body_oversize: f64,
    #[serde(default)]
    pub shape: SectionShape,
    #[serde(default)]
    pub choice: ChoiceRule,
}

/// Parameters or inputs the sonar cannot work with.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SonarError {
    #[error("sonar parameter {name} = {value} is invalid: {why}")]
    InvalidParam { name: &'static str, value: f64, why: &'static str },
    #[error("target direction {0} is not a finite angle")]
    NonFiniteTarget(f64),
}

impl SonarParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        p.validate(None).map_err(|e| invalid(source_name, e.to_string()))?;
        Ok(p)
    }

    /// Checks the values (and, given one, the robot radius they are used with).
    pub fn validate(&self, robot_radius: Option<f64>) -> Result<(), SonarError> {
        let bad = |name, value: f64, why| Err(SonarError::InvalidParam { name, value, why });
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(self.max_sonar_opening) {
            return bad("max_sonar_opening", self.max_sonar_opening, "must be finite and > 0");
        }
        if !positive(self.max_sonar_distance) {
            return bad("max_sonar_distance", self.max_sonar_distance, "must be finite and > 0");
        }
        if !(self.threshold_distance.is_finite()
            && self.threshold_distance >= 0.0
            && self.threshold_distance <= self.max_sonar_distance)
        {
            return bad("threshold_distance", self.threshold_distance, "must be in [0, max_sonar_distance]");
        }
        if self.number_of_sections < 2 {
            return bad("number_of_sections", self.number_of_sections as f64, "must be at least 2");
        }
        if !positive(self.body_oversize) {
            return bad("body_oversize", self.body_oversize, "must be finite and > 0");
        }
        if let Some(r) = robot_radius
            && !positive(r)
        {
            return bad("robot_radius", r, "must be finite and > 0");
        }
        Ok(())
    }

    /// Angle between neighbouring sections, rad.
    pub fn step(&self) -> f64 {
        TAU / self.number_of_sections as f64
    }

    /// Index of the section most opposite to the target.
    pub fn half(&self) -> i32 {
        (self.number_of_sections / 2) as i32
    }
}

/// One obstacle detection in the robot frame: a sonar's axis and its
/// echo's range, or the bearing and distance of a perceived obstacle point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObstacleReading {
    /// Angle from the robot's x axis, counter-clockwise, rad.
    pub bearing: f64,
    /// Distance from the robot centre, m.
    pub range: f64,
}

impl ObstacleReading {
    pub fn from_point(p: Point2<Robot>) -> Self {
        let v = p.coords();
        Self { bearing: v.angle(), range: v.norm() }
    }

    pub fn point(&self) -> Point2<Robot> {
        Point2::origin() + Vec2::from_angle(self.bearing) * self.range
    }

    /// A reading the sonar can use: finite, in front of the centre (a zero
    /// range has no direction).
    pub fn is_usable(&self) -> bool {
        self.bearing.is_finite() && self.range.is_finite() && self.range > 0.0
    }
}

/// What one step chose.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SonarDecision {
    /// Direction to move in, robot frame, rad.
    pub direction: f64,
    /// Chosen section, signed (0 = straight at the target).
    pub index: i32,
    /// `direction` minus the target direction, rad.
    pub deviation: f64,
    /// No section was free: `direction` is the target's.
    pub blocked: bool,
    /// Readings left out as unusable (non-finite or not positive range).
    pub rejected_readings: usize,
}

/// The sonar with its one piece of state, the last chosen section.
#[derive(Clone, Debug, PartialEq)]
pub struct SonarAvoidance {
    params: SonarParams,
    robot_radius: f64,
    last_index: i32,
}

impl SonarAvoidance {
    pub fn new(params: SonarParams, robot_radius: f64) -> Result<Self, SonarError> {
        params.validate(Some(robot_radius))?;
        Ok(Self { params, robot_radius, last_index: 0 })
    }

    pub fn params(&self) -> &SonarParams {
        &self.params
    }

    pub fn last_index(&self) -> i32 {
        self.last_index
    }

    /// Forgets the deviation in course (a new target, say).
    pub fn reset(&mut self) {
        self.last_index = 0;
    }

    /// Chooses the direction to take towards `target_direction` (robot frame,
    /// rad) given the obstacle `readings`, and remembers it.
    pub fn step(&mut self, readings: &[ObstacleReading], target_direction: f64) -> Result<SonarDecision, SonarError> {
        if !target_direction.is_finite() {
            return Err(SonarError::NonFiniteTarget(target_direction));
        }
        let points: Vec<Point2<Robot>> = readings.iter().filter(|r| r.is_usable()).map(|r| r.point()).collect();
        let last = match self.params.choice {
            ChoiceRule::LastDirection => self.last_index,
            ChoiceRule::Alternating => 0,
        };
        let chosen = search_order(self.params.number_of_sections, last)
            .into_iter()
            .find(|&k| !points.iter().any(|&p| self.contains(k, target_direction, p)));
        let index = chosen.unwrap_or(0);
        self.last_index = index;
        let deviation = index as f64 * self.params.step();
        Ok(SonarDecision {
            direction: wrap_angle(target_direction + deviation),
            index,
            deviation,
            blocked: chosen.is_none(),
            rejected_readings: readings.len() - points.len(),
        })
    }

    /// Direction of section `index` in the robot frame, rad.
    pub fn section_direction(&self, index: i32, target_direction: f64) -> f64 {
        wrap_angle(target_direction + index as f64 * self.params.step())
    }

    /// Whether `p` lies inside section `index`.
    pub fn contains(&self, index: i32, target_direction: f64, p: Point2<Robot>) -> bool {
        let d = Vec2::<Robot>::from_angle(self.section_direction(index, target_direction));
        let v = p.coords();
        let along = v.dot(d);
        let across = v.cross(d).abs();
        let p = &self.params;
        if !(0.0..=p.max_sonar_distance).contains(&along) {
            return false;
        }
        match p.shape {
            SectionShape::TriangleCorridor => across <= self.half_width(along),
            SectionShape::Slice => across <= along * (p.step() / 2.0).tan() || p.step() / 2.0 >= FRAC_PI_2,
        }
    }

    /// Half-width of a triangle-and-corridor section at `along` from its source.
    fn half_width(&self, along: f64) -> f64 {
        let p = &self.params;
        let source = p.body_oversize * self.robot_radius;
        let corridor = p.max_sonar_opening / 2.0;
        if along >= p.threshold_distance {
            corridor
        } else {
            source + (corridor - source) * along / p.threshold_distance
        }
    }

    /// Outline of section `index` in the robot frame, for drawing: the
    /// source edge, the end of the triangle and the end of the corridor
    /// (a slice is drawn as its two far corners and the centre).
    pub fn section_outline(&self, index: i32, target_direction: f64) -> Vec<Point2<Robot>> {
        let d = Vec2::<Robot>::from_angle(self.section_direction(index, target_direction));
        let n = d.perp();
        let o = Point2::<Robot>::origin();
        let p = &self.params;
        match p.shape {
            SectionShape::TriangleCorridor => {
                let (s, c) = (self.half_width(0.0), p.max_sonar_opening / 2.0);
                let (t, l) = (p.threshold_distance, p.max_sonar_distance);
                vec![o + n * s, o + d * t + n * c, o + d * l + n * c, o + d * l - n * c, o + d * t - n * c, o - n * s]
            }
            SectionShape::Slice => {
                let half = p.step() / 2.0;
                let a = Vec2::<Robot>::from_angle(half).rotated(d.angle()) * p.max_sonar_distance;
                let b = Vec2::<Robot>::from_angle(-half).rotated(d.angle()) * p.max_sonar_distance;
                vec![o, o + a, o + b]
            }
        }
    }
}

/// The order in which Algorithm 6 tests the sections (Algorithm 5 is the
/// `last = 0` case), as signed indices, each at most once.
///
/// With `last = 0`: 0, +1, −1, +2, −2, … up to the half circle. With a
/// deviation `last` in course (side s, size m) and the half circle at h:
/// - |angle| < 90°: the deviation's side from 0 up to 2m; then on from 2m
///   to h on that side, each alternated with the opposite side from 1; then
///   the rest of the opposite side.
/// - |angle| ≥ 90°: the deviation's side from 0 to m; the opposite side up
///   to m/2; from m to h on the deviation's side, alternated with the
///   opposite side from m/2 on; then the rest of the opposite side.
pub fn search_order(number_of_sections: usize, last: i32) -> Vec<i32> {
    let n = number_of_sections.max(1) as i32;
    let h = n / 2;
    let mut order = Vec::with_capacity(n as usize + 1);
    let mut seen = vec![false; n as usize];
    let mut push = |k: i32| {
        let slot = k.rem_euclid(n) as usize;
        if !seen[slot] {
            seen[slot] = true;
            order.push(k);
        }
    };
    let m = last.unsigned_abs().min(h as u32) as i32;
    if m == 0 {
        for j in 0..=h {
            push(j);
            push(-j);
        }
        return order;
    }
    let s = last.signum();
    let toward_target = (m as f64 * TAU / n as f64) < FRAC_PI_2;
    let mut opposite = 1;
    if toward_target {
        let begin = (2 * m).min(h);
        for j in 0..begin {
            push(s * j);
        }
        for j in begin..=h {
            push(s * j);
            push(-s * opposite);
            opposite += 1;
        }
    } else {
        for j in 0..=m {
            push(s * j);
        }
        for j in 1..=m / 2 {
            push(-s * j);
        }
        opposite = m / 2 + 1;
        for j in m..=h {
            push(s * j);
            push(-s * opposite);
            opposite += 1;
        }
    }
    for j in opposite..=h {
        push(-s * j);
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const RADIUS: f64 = 0.25;

    fn params(sections: usize, opening: f64) -> SonarParams {
        SonarParams {
            max_sonar_opening: opening,
            max_sonar_distance: 3.0,
            threshold_distance: 1.5,
            number_of_sections: sections,
            body_oversize: 1.1,
            shape: SectionShape::TriangleCorridor,
            choice: ChoiceRule::LastDirection,
        }
    }

    fn sonar(sections: usize, opening: f64) -> SonarAvoidance {
        SonarAvoidance::new(params(sections, opening), RADIUS).unwrap()
    }

    fn at(x: f64, y: f64) -> ObstacleReading {
        ObstacleReading::from_point(Point2::new(x, y))
    }

    /// Points on a round obstacle's near half, as a perception would see it.
    fn disc(cx: f64, cy: f64, r: f64) -> Vec<ObstacleReading> {
        let facing = (-cy).atan2(-cx);
        (-8..=8).map(|i| facing + i as f64 * FRAC_PI_2 / 8.0).map(|a| at(cx + r * a.cos(), cy + r * a.sin())).collect()
    }

    #[test]
    fn free_path_keeps_the_target_direction() {
        let mut s = sonar(15, 0.9);
        // Behind, beside (outside every forward section) and beyond range.
        let readings = [at(-1.0, 0.0), at(0.0, 1.2), at(4.0, 0.0)];
        let d = s.step(&readings, 0.3).unwrap();
        assert_eq!(d.index, 0);
        assert!(!d.blocked);
        assert!((d.direction - 0.3).abs() < 1e-12);
        assert_eq!(s.last_index(), 0);
    }

    #[test]
    fn obstacle_straight_ahead_deflects_to_a_free_section() {
        let mut s = sonar(15, 0.9);
        let obstacle = disc(2.0, 0.0, 0.25);
        let d = s.step(&obstacle, 0.0).unwrap();
        assert_ne!(d.index, 0);
        assert!(!d.blocked);
        assert!((d.direction - d.index as f64 * TAU / 15.0).abs() < 1e-12);
        // The chosen section really is clear and section 0 is not.
        assert!(obstacle.iter().all(|r| !s.contains(d.index, 0.0, r.point())));
        assert!(obstacle.iter().any(|r| s.contains(0, 0.0, r.point())));
        // With nothing ahead but this on the left the deflection is to the right.
        let mut s = sonar(15, 0.9);
        let left = disc(2.0, 0.3, 0.25);
        assert!(s.step(&left, 0.0).unwrap().index < 0);
    }

    #[test]
    fn section_is_a_triangle_from_the_body_then_a_corridor() {
        let s = sonar(15, 0.9);
        // Source: 1.1·r = 0.275 half-width at the centre line.
        assert!(s.contains(0, 0.0, Point2::new(0.01, 0.27)));
        assert!(!s.contains(0, 0.0, Point2::new(0.01, 0.29)));
        // Half-way up the triangle: (0.275 + 0.45) / 2 = 0.3625.
        assert!(s.contains(0, 0.0, Point2::new(0.75, 0.36)));
        assert!(!s.contains(0, 0.0, Point2::new(0.75, 0.37)));
        // The corridor keeps 0.45 from 1.5 m to 3 m, then ends.
        for x in [1.5, 2.2, 2.99] {
            assert!(s.contains(0, 0.0, Point2::new(x, 0.44)), "{x}");
            assert!(!s.contains(0, 0.0, Point2::new(x, 0.46)), "{x}");
        }
        assert!(!s.contains(0, 0.0, Point2::new(3.01, 0.0)));
        // The back of the section is not part of it.
        assert!(!s.contains(0, 0.0, Point2::new(-0.01, 0.0)));
        // A slice keeps opening: at 2.9 m it is 2.9·tan(12°) = 0.62 wide each side.
        let slice = SonarAvoidance::new(SonarParams { shape: SectionShape::Slice, ..params(15, 0.9) }, RADIUS).unwrap();
        assert!(slice.contains(0, 0.0, Point2::new(2.9, 0.6)));
        assert!(!slice.contains(0, 0.0, Point2::new(0.1, 0.05)));
        assert!(!s.contains(0, 0.0, Point2::new(2.9, 0.6)));
    }

    #[test]
    fn corridor_lets_the_robot_through_a_gap_wider_than_the_opening() {
        // Two obstacles 1 m apart at their surfaces, centred 2 m ahead.
        let mut gap = disc(2.0, 0.75, 0.25);
        gap.extend(disc(2.0, -0.75, 0.25));
        let mut narrow = sonar(15, 0.9);
        assert_eq!(narrow.step(&gap, 0.0).unwrap().index, 0);
        // A 1.5 m corridor does not fit a 1 m gap.
        let mut wide = sonar(15, 1.5);
        assert_ne!(wide.step(&gap, 0.0).unwrap().index, 0);
        // Old slices at the same length see the far obstacle edges in slice 0.
        let mut slices =
            SonarAvoidance::new(SonarParams { shape: SectionShape::Slice, ..params(15, 0.9) }, RADIUS).unwrap();
        let far: Vec<_> = disc(2.8, 0.75, 0.25).into_iter().chain(disc(2.8, -0.75, 0.25)).collect();
        assert_ne!(slices.step(&far, 0.0).unwrap().index, 0);
        assert_eq!(narrow.step(&far, 0.0).unwrap().index, 0);
    }

    #[test]
    fn last_direction_prevents_left_right_oscillation() {
        let p = params(15, 0.9);
        let mut with_memory = SonarAvoidance::new(p.clone(), RADIUS).unwrap();
        let mut without = SonarAvoidance::new(SonarParams { choice: ChoiceRule::Alternating, ..p }, RADIUS).unwrap();
        // Cycle 1: obstacle a little right of ahead: both go left (+1).
        let first = disc(1.6, -0.2, 0.25);
        assert_eq!(with_memory.step(&first, 0.0).unwrap().index, 1);
        assert_eq!(without.step(&first, 0.0).unwrap().index, 1);
        // Cycle 2: the obstacle seen on the slice limit now blocks 0 and +1
        // but not −1: Algorithm 5 flips to the right, Algorithm 6 keeps left.
        let second = disc(1.6, 0.35, 0.25);
        let blocks = |s: &SonarAvoidance, k| second.iter().any(|r| s.contains(k, 0.0, r.point()));
        assert!(blocks(&with_memory, 0) && blocks(&with_memory, 1) && !blocks(&with_memory, -1));
        assert!(!blocks(&with_memory, 2));
        assert_eq!(without.step(&second, 0.0).unwrap().index, -1);
        assert_eq!(with_memory.step(&second, 0.0).unwrap().index, 2);
        // Alternating back and forth never flips the remembering sonar.
        for i in 0..6 {
            let seen = if i % 2 == 0 { &first } else { &second };
            assert!(with_memory.step(seen, 0.0).unwrap().index > 0, "cycle {i}");
        }
    }

    #[test]
    fn search_order_follows_algorithm_6() {
        // No deviation: alternate, left first.
        assert_eq!(search_order(8, 0), vec![0, 1, -1, 2, -2, 3, -3, 4]);
        // Deviation +1 of 15 (24°, towards the target): 0, 1, then 2..7 with −1..
        assert_eq!(search_order(15, 1), vec![0, 1, 2, -1, 3, -2, 4, -3, 5, -4, 6, -5, 7, -6, -7]);
        // Deviation −2 of 15: its side up to −3, then −4.. alternating with +1..
        assert_eq!(search_order(15, -2), vec![0, -1, -2, -3, -4, 1, -5, 2, -6, 3, -7, 4, 5, 6, 7]);
        // Deviation +5 of 15 (120°, moving away): 0..5, −1..−2, then 5..7 with −3.. (5 again first)
        assert_eq!(search_order(15, 5), vec![0, 1, 2, 3, 4, 5, -1, -2, -3, 6, -4, 7, -5, -6, -7]);
        // Every order covers every section exactly once.
        for n in [2usize, 3, 8, 15, 30] {
            for last in -(n as i32)..=(n as i32) {
                let order = search_order(n, last);
                let mut slots: Vec<_> = order.iter().map(|k| k.rem_euclid(n as i32)).collect();
                slots.sort();
                assert_eq!(slots, (0..n as i32).collect::<Vec<_>>(), "n {n} last {last}");
            }
        }
    }

    #[test]
    fn surrounded_robot_is_blocked_and_heads_for_the_target() {
        let mut s = sonar(15, 0.9);
        s.step(&disc(2.0, 0.0, 0.25), 0.0).unwrap();
        let ring: Vec<_> = (0..60).map(|i| i as f64 * TAU / 60.0).map(|a| at(0.5 * a.cos(), 0.5 * a.sin())).collect();
        let d = s.step(&ring, 1.0).unwrap();
        assert!(d.blocked);
        assert_eq!(d.index, 0);
        assert!((d.direction - 1.0).abs() < 1e-12);
        assert_eq!(s.last_index(), 0);
    }

    #[test]
    fn degenerate_inputs_give_clear_results() {
        let mut s = sonar(15, 0.9);
        // No readings at all: the way is free.
        let d = s.step(&[], -2.0).unwrap();
        assert_eq!((d.index, d.blocked, d.rejected_readings), (0, false, 0));
        // Zero, negative and non-finite readings are counted out, not used.
        let bad = [
            ObstacleReading { bearing: 0.0, range: 0.0 },
            ObstacleReading { bearing: 0.0, range: -1.0 },
            ObstacleReading { bearing: f64::NAN, range: 1.0 },
            ObstacleReading { bearing: 0.0, range: f64::NAN },
            ObstacleReading { bearing: 0.0, range: f64::INFINITY },
        ];
        let d = s.step(&bad, 0.0).unwrap();
        assert_eq!((d.index, d.blocked, d.rejected_readings), (0, false, 5));
        // A target that is not an angle is an error, and the state is kept.
        s.step(&disc(2.0, 0.0, 0.25), 0.0).unwrap();
        let last = s.last_index();
        assert_ne!(last, 0);
        assert!(matches!(s.step(&[], f64::NAN), Err(SonarError::NonFiniteTarget(_))));
        assert_eq!(s.last_index(), last);
        // Targets are any angle: 3π behaves as π.
        let d = s.step(&[], 3.0 * PI).unwrap();
        assert!((d.direction.abs() - PI).abs() < 1e-9);
    }

    #[test]
    fn bad_parameters_are_named() {
        let err = |p: SonarParams, r: f64| SonarAvoidance::new(p, r).unwrap_err().to_string();
        assert!(err(SonarParams { number_of_sections: 0, ..params(15, 0.9) }, RADIUS).contains("number_of_sections"));
        assert!(err(params(15, f64::NAN), RADIUS).contains("max_sonar_opening"));
        assert!(err(SonarParams { threshold_distance: 4.0, ..params(15, 0.9) }, RADIUS).contains("threshold"));
        assert!(err(SonarParams { body_oversize: 0.0, ..params(15, 0.9) }, RADIUS).contains("body_oversize"));
        assert!(err(params(15, 0.9), -0.1).contains("robot_radius"));
        // From TOML: unknown field and bad value, with the file named.
        let toml = "max_sonar_opening = 0.9\nmax_sonar_distance = 3.0\nthreshold_distance = 1.5\n\
                    number_of_sections = 15\nbody_oversize = 1.1\n";
        let p = SonarParams::from_toml(toml, "s.toml").unwrap();
        assert_eq!((p.shape, p.choice), (SectionShape::TriangleCorridor, ChoiceRule::LastDirection));
        let e = SonarParams::from_toml(&format!("{toml}max_sonar_openin = 1.0\n"), "s.toml").unwrap_err();
        assert!(e.to_string().starts_with("s.toml:6:"), "{e}");
        let e = SonarParams::from_toml(&toml.replace("15", "1"), "s.toml").unwrap_err();
        assert!(e.to_string().contains("number_of_sections"), "{e}");
    }

    #[test]
    fn outline_corners_lie_on_the_section_edge() {
        let s = sonar(15, 0.9);
        let outline = s.section_outline(2, 0.4);
        assert_eq!(outline.len(), 6);
        // Each corner pulled a little towards the section's middle is inside.
        let mid = Point2::<Robot>::origin() + Vec2::from_angle(s.section_direction(2, 0.4)) * 1.5;
        for &p in &outline {
            assert!(s.contains(2, 0.4, mid + (p - mid) * 0.999), "{p:?}");
            assert!(!s.contains(2, 0.4, mid + (p - mid) * 1.001), "{p:?}");
        }
    }
}
