//! The team's formation (thesis §3.2.1.4): free-play slots that follow the
//! ball, kick-off spots, and the receivers' spots at our set pieces
//! (§6.1.1). It lives in its own file under `assets/formations/` so a team
//! can edit it without touching the agent's tuning.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::{Field, Point2};
use serde::{Deserialize, Serialize};

/// One free-play slot: a base position in the own field frame and how much
/// of the ball's position it follows, per axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormationSlot {
    pub base: [f64; 2],
    pub ball_follow: [f64; 2],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Formation {
    pub name: String,
    #[serde(rename = "slot")]
    pub slots: Vec<FormationSlot>,
    /// Field players' kick-off spots; the first is the taker's.
    pub kickoff: Vec<[f64; 2]>,
    /// Receivers' spots relative to the ball at our set pieces, y towards the field's middle.
    pub set_piece_receivers: Vec<[f64; 2]>,
    /// Receivers' spots at our kick-off, absolute.
    pub kickoff_receivers: Vec<[f64; 2]>,
    /// Where the robots not involved in a penalty kick wait.
    pub penalty_waiting: Vec<[f64; 2]>,
}

pub const BUILTIN_FORMATION: &str = include_str!("../../assets/formations/msl.toml");

fn pick(list: &[[f64; 2]], k: usize) -> Point2<Field> {
    let p = list.get(k).or(list.last()).copied().unwrap_or([0.0, 0.0]);
    Point2::new(p[0], p[1])
}

impl Formation {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let f: Formation = parse_toml(text, source_name)?;
        let lists = [&f.kickoff, &f.set_piece_receivers, &f.kickoff_receivers, &f.penalty_waiting];
        if f.slots.is_empty() || lists.iter().any(|l| l.is_empty()) {
            return Err(invalid(source_name, "a formation needs at least one slot and one spot in every list"));
        }
        let finite = f.slots.iter().flat_map(|s| s.base.iter().chain(&s.ball_follow)).all(|v| v.is_finite())
            && lists.iter().flat_map(|l| l.iter().flatten()).all(|v| v.is_finite());
        if !finite {
            return Err(invalid(source_name, "formation positions must be finite numbers"));
        }
        Ok(f)
    }

    /// The formation shipped in `assets/formations/msl.toml`.
    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN_FORMATION, "assets/formations/msl.toml").expect("the built-in formation is valid")
    }

    pub fn kickoff_position(&self, k: usize) -> Point2<Field> {
        pick(&self.kickoff, k)
    }
    pub fn kickoff_receiver(&self, k: usize) -> Point2<Field> {
        pick(&self.kickoff_receivers, k)
    }
    pub fn penalty_waiting(&self, k: usize) -> Point2<Field> {
        pick(&self.penalty_waiting, k)
    }
    /// Receiver `k`'s spot for a set piece with the ball at `ball`, before clamping to the field.
    pub fn set_piece_receiver(&self, k: usize, ball: Point2<Field>) -> Point2<Field> {
        let offset = pick(&self.set_piece_receivers, k);
        let inward = if ball.y > 0.0 { -1.0 } else { 1.0 };
        Point2::new(ball.x + offset.x, ball.y + inward * offset.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_formation_loads() {
        let f = Formation::builtin();
        assert_eq!(f.slots.len(), 3);
        assert_eq!(f.kickoff_position(0), Point2::new(-0.6, 0.0));
    }

    #[test]
    fn receivers_stand_towards_the_middle() {
        let f = Formation::builtin();
        let near_top = f.set_piece_receiver(0, Point2::new(0.0, 5.5));
        let near_bottom = f.set_piece_receiver(0, Point2::new(0.0, -5.5));
        assert!(near_top.y < 5.5 && near_bottom.y > -5.5);
    }

    #[test]
    fn an_empty_list_is_refused() {
        let text = BUILTIN_FORMATION
            .replace("penalty_waiting = [[0.0, 3.0], [0.0, -3.0], [-2.0, 0.0]]", "penalty_waiting = []");
        let err = Formation::from_toml(&text, "f.toml").unwrap_err().to_string();
        assert!(err.contains("f.toml"), "{err}");
    }
}
