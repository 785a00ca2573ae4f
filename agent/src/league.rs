//! League profiles: field geometry and the physical limits of the robots and
//! ball of one league, loaded from `assets/leagues/*.toml`.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::{Field, Point2, Vec2};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum League {
    Msl,
    Spl,
    /// The Humanoid Soccer League (2026: the SPL and the Humanoid League
    /// merged); its humanoids play as the SPL's do.
    Hsl,
}

impl League {
    pub fn name(self) -> &'static str {
        match self {
            League::Msl => "msl",
            League::Spl => "spl",
            League::Hsl => "hsl",
        }
    }

    /// Whether the league's robots are humanoids refereed by a GameController.
    pub fn is_humanoid(self) -> bool {
        matches!(self, League::Spl | League::Hsl)
    }
}

/// Field markings and goals, metres. Lengths along x, widths along y.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldGeometry {
    pub length: f64,
    pub width: f64,
    pub goal_area_depth: f64,
    pub goal_area_width: f64,
    pub penalty_area_depth: f64,
    pub penalty_area_width: f64,
    pub centre_circle_radius: f64,
    pub corner_arc_radius: f64,
    pub penalty_mark_distance: f64,
    pub goal_width: f64,
    pub goal_depth: f64,
    /// Underside of the crossbar above the ground: a goal counts only below it.
    pub goal_height: f64,
    pub line_width: f64,
    /// Green carpet beyond the outer lines.
    pub border: f64,
}

/// Motion limits and size of one league's robots.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotLimits {
    pub radius: f64,
    /// Top of the body above the ground: a flying ball higher than this passes over.
    pub height: f64,
    pub max_speed: f64,
    pub max_acceleration: f64,
    pub max_angular_speed: f64,
    pub max_angular_acceleration: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallProperties {
    pub radius: f64,
    /// Rolling friction as a constant deceleration, m/s².
    pub rolling_deceleration: f64,
    /// Fraction of normal speed kept after bouncing off a robot or a goal post.
    pub restitution: f64,
}

/// How the league referees and what it lets a team say.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefereeRules {
    /// The GameController control-packet versions the league's referee
    /// sends (empty: the league has no GameController, the MSL's RefBox).
    pub gamecontroller_versions: Vec<u8>,
}

/// The league's limits on robot-to-robot team messages.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeamMessageRules {
    /// Largest team message, bytes; none where the league sets no limit.
    pub max_bytes: Option<usize>,
    /// Messages a team may send in a game; none where unlimited.
    pub budget: Option<u32>,
    /// Messages added for each minute of extra time.
    pub budget_per_extra_minute: Option<u32>,
}

/// One league's field, robots and ball.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LeagueProfile {
    pub league: League,
    pub team_size: u8,
    pub field: FieldGeometry,
    pub robot: RobotLimits,
    pub ball: BallProperties,
    pub referee: RefereeRules,
    pub team_messages: TeamMessageRules,
}

/// One painted field marking, in the field frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LineFeature {
    Segment {
        a: Point2<Field>,
        b: Point2<Field>,
    },
    /// Counter-clockwise from `start` to `start + sweep` radians.
    Arc {
        centre: Point2<Field>,
        radius: f64,
        start: f64,
        sweep: f64,
    },
}

impl LineFeature {
    /// The closest point of this marking to `p`.
    pub fn closest_point(&self, p: Point2<Field>) -> Point2<Field> {
        match *self {
            LineFeature::Segment { a, b } => {
                let ab = b - a;
                let t = ((p - a).dot(ab) / ab.norm_squared()).clamp(0.0, 1.0);
                a + ab * t
            }
            LineFeature::Arc { centre, radius, start, sweep } => {
                let rel = (p - centre).angle();
                let t = crate::frames::wrap_angle(rel - start).rem_euclid(std::f64::consts::TAU);
                let angle = if t <= sweep {
                    rel
                } else {
                    // Outside the sweep: the nearer end point.
                    let to_start = std::f64::consts::TAU - t;
                    let to_end = t - sweep;
                    if to_start < to_end { start } else { start + sweep }
                };
                centre + Vec2::from_angle(angle) * radius
            }
        }
    }
}

impl LeagueProfile {
    /// Parses a profile; `source_name` names it in errors.
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let profile: LeagueProfile = parse_toml(text, source_name)?;
        profile.validate(source_name)?;
        Ok(profile)
    }

    fn validate(&self, source_name: &str) -> Result<(), ConfigError> {
        let f = &self.field;
        let positive = [
            ("field.length", f.length),
            ("field.width", f.width),
            ("field.goal_width", f.goal_width),
            ("field.goal_height", f.goal_height),
            ("field.line_width", f.line_width),
            ("robot.radius", self.robot.radius),
            ("robot.height", self.robot.height),
            ("robot.max_speed", self.robot.max_speed),
            ("robot.max_acceleration", self.robot.max_acceleration),
            ("ball.radius", self.ball.radius),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(invalid(source_name, format!("{name} must be a positive number, got {value}")));
            }
        }
        if f.penalty_area_width >= f.width || f.goal_area_width >= f.penalty_area_width {
            return Err(invalid(source_name, "areas must nest: goal area < penalty area < field width"));
        }
        if self.league.is_humanoid() == self.referee.gamecontroller_versions.is_empty() {
            return Err(invalid(
                source_name,
                "referee.gamecontroller_versions: a humanoid league names its GameController versions, the MSL none",
            ));
        }
        if let Some(v) = self.referee.gamecontroller_versions.iter().find(|v| !(18..=20).contains(*v)) {
            return Err(invalid(source_name, format!("referee.gamecontroller_versions: {v} is not 18, 19 or 20")));
        }
        if self.team_messages.max_bytes == Some(0) || self.team_messages.budget == Some(0) {
            return Err(invalid(source_name, "team_messages: a limit of 0 leaves a team mute; leave it out for none"));
        }
        if self.team_size == 0 || self.team_size > 11 {
            return Err(invalid(source_name, format!("team_size must be 1..=11, got {}", self.team_size)));
        }
        Ok(())
    }

    pub fn half_length(&self) -> f64 {
        self.field.length / 2.0
    }
    pub fn half_width(&self) -> f64 {
        self.field.width / 2.0
    }

    /// Centre of the opponent goal line (the goal the team attacks).
    pub fn opponent_goal(&self) -> Point2<Field> {
        Point2::new(self.half_length(), 0.0)
    }
    pub fn own_goal(&self) -> Point2<Field> {
        Point2::new(-self.half_length(), 0.0)
    }

    /// Whether `p` is inside the outer lines, grown by `margin`.
    pub fn inside_field(&self, p: Point2<Field>, margin: f64) -> bool {
        p.x.abs() <= self.half_length() + margin && p.y.abs() <= self.half_width() + margin
    }

    /// Every painted marking: outer lines, halfway line, both goal and
    /// penalty areas, the centre circle and the corner arcs.
    pub fn line_features(&self) -> Vec<LineFeature> {
        let f = &self.field;
        let (hl, hw) = (self.half_length(), self.half_width());
        let seg = |ax: f64, ay: f64, bx: f64, by: f64| LineFeature::Segment {
            a: Point2::new(ax, ay),
            b: Point2::new(bx, by),
        };
        let mut lines = vec![
            seg(-hl, -hw, hl, -hw),
            seg(-hl, hw, hl, hw),
            seg(-hl, -hw, -hl, hw),
            seg(hl, -hw, hl, hw),
            seg(0.0, -hw, 0.0, hw),
            LineFeature::Arc {
                centre: Point2::origin(),
                radius: f.centre_circle_radius,
                start: 0.0,
                sweep: std::f64::consts::TAU,
            },
        ];
        for side in [-1.0, 1.0] {
            for (depth, width) in [(f.goal_area_depth, f.goal_area_width), (f.penalty_area_depth, f.penalty_area_width)]
            {
                let x_line = side * hl;
                let x_in = side * (hl - depth);
                let w = width / 2.0;
                lines.push(seg(x_line, -w, x_in, -w));
                lines.push(seg(x_line, w, x_in, w));
                lines.push(seg(x_in, -w, x_in, w));
            }
        }
        if f.corner_arc_radius > 0.0 {
            for (cx, cy, start) in [(hl, hw, PI), (-hl, hw, -FRAC_PI_2), (-hl, -hw, 0.0), (hl, -hw, FRAC_PI_2)] {
                lines.push(LineFeature::Arc {
                    centre: Point2::new(cx, cy),
                    radius: f.corner_arc_radius,
                    start,
                    sweep: FRAC_PI_2,
                });
            }
        }
        lines
    }

    /// Distance from `p` to the nearest painted marking.
    pub fn distance_to_lines(&self, features: &[LineFeature], p: Point2<Field>) -> f64 {
        features.iter().map(|l| l.closest_point(p).distance(p)).fold(f64::INFINITY, f64::min)
    }
}

/// Points every `spacing` metres along each painted marking.
pub fn line_samples(profile: &LeagueProfile, spacing: f64) -> Vec<Point2<Field>> {
    let mut out = Vec::new();
    for feature in profile.line_features() {
        match feature {
            LineFeature::Segment { a, b } => {
                let n = (a.distance(b) / spacing).ceil().max(1.0) as usize;
                out.extend((0..=n).map(|i| a.lerp(b, i as f64 / n as f64)));
            }
            LineFeature::Arc { centre, radius, start, sweep } => {
                let n = (radius * sweep / spacing).ceil().max(1.0) as usize;
                out.extend((0..n).map(|i| centre + Vec2::from_angle(start + sweep * i as f64 / n as f64) * radius));
            }
        }
    }
    out
}

/// The feet of the four goal posts.
pub fn goal_posts(profile: &LeagueProfile) -> [Point2<Field>; 4] {
    let (x, y) = (profile.half_length(), profile.field.goal_width / 2.0);
    [Point2::new(x, y), Point2::new(x, -y), Point2::new(-x, y), Point2::new(-x, -y)]
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn msl() -> LeagueProfile {
        LeagueProfile::from_toml(include_str!("../../assets/leagues/msl.toml"), "msl.toml").unwrap()
    }

    #[test]
    fn msl_profile_is_18_by_12() {
        let p = msl();
        assert_eq!(p.league, League::Msl);
        assert_eq!((p.field.length, p.field.width), (18.0, 12.0));
        assert_eq!(p.team_size, 5);
    }

    pub(crate) fn spl() -> LeagueProfile {
        LeagueProfile::from_toml(include_str!("../../assets/leagues/spl.toml"), "spl.toml").unwrap()
    }

    #[test]
    fn spl_profile_is_9_by_6_with_five_a_side() {
        let p = spl();
        assert_eq!(p.league, League::Spl);
        assert_eq!((p.field.length, p.field.width, p.team_size), (9.0, 6.0, 5));
        assert_eq!((p.field.goal_width, p.field.line_width, p.field.border), (1.5, 0.05, 0.7));
        assert!(p.robot.max_speed <= 0.3);
        let lines = p.line_features();
        // Centre circle Ø 1.5 m, penalty box 1.65 m deep and 4 m wide, goal box 0.6 × 2.2 m.
        for q in [(0.75, 0.0), (0.0, -0.75), (4.5 - 1.65, 2.0), (-4.5 + 0.6, -1.1), (4.5, 3.0)] {
            let d = p.distance_to_lines(&lines, Point2::new(q.0, q.1));
            assert!(d < 1e-9, "{q:?} is {d} m off the markings");
        }
        // No corner arcs on an SPL field.
        assert!(p.distance_to_lines(&lines, Point2::new(4.5 - 0.53, 3.0 - 0.53)) > 0.4);
    }

    pub(crate) fn hsl() -> LeagueProfile {
        LeagueProfile::from_toml(include_str!("../../assets/leagues/hsl.toml"), "hsl.toml").unwrap()
    }

    #[test]
    fn hsl_profile_is_the_small_division_s_field() {
        let p = hsl();
        assert!(p.league.is_humanoid() && !League::Msl.is_humanoid());
        assert_eq!((p.field.length, p.field.width, p.field.border), (9.0, 6.0, 1.0));
        assert_eq!(p.referee.gamecontroller_versions, vec![19, 20]);
        assert_eq!((p.team_messages.max_bytes, p.team_messages.budget), (Some(512), Some(12000)));
        assert_eq!(p.team_messages.budget_per_extra_minute, Some(600));
        let lines = p.line_features();
        // Goal area 1 × 3 m, penalty area 2 × 4 m, centre circle Ø 1.5 m.
        for q in [(4.5 - 1.0, 1.5), (-4.5 + 2.0, -2.0), (0.0, 0.75)] {
            let d = p.distance_to_lines(&lines, Point2::new(q.0, q.1));
            assert!(d < 1e-9, "{q:?} is {d} m off the markings");
        }
        let spl = spl();
        assert_eq!(spl.referee.gamecontroller_versions, vec![18]);
        assert_eq!((spl.team_messages.max_bytes, spl.team_messages.budget), (Some(128), Some(1200)));
        assert_eq!(msl().team_messages.max_bytes, None);
    }

    #[test]
    fn referee_rules_must_fit_the_league() {
        let text = include_str!("../../assets/leagues/spl.toml")
            .replace("gamecontroller_versions = [18]", "gamecontroller_versions = []");
        assert!(LeagueProfile::from_toml(&text, "bad.toml").unwrap_err().message.contains("gamecontroller_versions"));
        let text = include_str!("../../assets/leagues/spl.toml")
            .replace("gamecontroller_versions = [18]", "gamecontroller_versions = [21]");
        assert!(LeagueProfile::from_toml(&text, "bad.toml").unwrap_err().message.contains("21"));
    }

    #[test]
    fn markings_pass_through_known_points() {
        let p = msl();
        let lines = p.line_features();
        for q in [(0.0, 0.0), (0.0, 2.0), (9.0, 5.0), (-9.0 + 2.25, 1.0), (2.0, 0.0), (8.25, 1.75)] {
            let d = p.distance_to_lines(&lines, Point2::new(q.0, q.1));
            assert!(d < 1e-9, "{q:?} is {d} m off the markings");
        }
        let off = p.distance_to_lines(&lines, Point2::new(4.0, 3.0));
        assert!(off > 0.5);
    }

    #[test]
    fn arc_closest_point_respects_sweep() {
        let arc = LineFeature::Arc { centre: Point2::origin(), radius: 1.0, start: 0.0, sweep: FRAC_PI_2 };
        // Behind the arc, just below its start: the start end point is nearest.
        let c = arc.closest_point(Point2::new(1.0, -0.1));
        assert!((c.x - 1.0).abs() < 1e-12 && c.y.abs() < 1e-12);
        let inside = arc.closest_point(Point2::new(2.0, 2.0));
        assert!((inside.x - inside.y).abs() < 1e-12);
    }

    #[test]
    fn bad_profile_gets_a_located_error() {
        let text = include_str!("../../assets/leagues/msl.toml").replace("length = 18.0", "length = -1.0");
        let err = LeagueProfile::from_toml(&text, "bad.toml").unwrap_err();
        assert!(err.message.contains("field.length"), "{err}");
    }
}
