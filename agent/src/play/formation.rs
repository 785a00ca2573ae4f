//! The team's formation (thesis §3.2.1.4): free-play slots that follow the
//! ball, kick-off spots, and the receivers' spots at our set pieces
//! (§6.1.1). It lives in its own file under `assets/formations/` so a team
//! can edit it without touching the agent's tuning. The basestation's team
//! control switches between the formations of a [`FormationLibrary`] by name.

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

pub const BUILTIN_FORMATION: &str = include_str!("../../../assets/formations/msl.toml");

/// Every formation shipped in `assets/formations/`, built in so that a fresh
/// clone has them; the first is the default.
pub const BUILTIN_FORMATIONS: [(&str, &str); 3] = [
    ("assets/formations/msl.toml", BUILTIN_FORMATION),
    ("assets/formations/defensive.toml", include_str!("../../../assets/formations/defensive.toml")),
    ("assets/formations/attacking.toml", include_str!("../../../assets/formations/attacking.toml")),
];

/// Longest formation name, in bytes: it travels in the station's set-up datagram.
pub const MAX_FORMATION_NAME: usize = 32;

/// A formation name that is not one.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum FormationNameError {
    #[error("a formation name may not be empty")]
    Empty,
    #[error("formation name {0:?} is longer than {MAX_FORMATION_NAME} bytes")]
    TooLong(String),
}

/// A formation's name, at most [`MAX_FORMATION_NAME`] bytes of UTF-8 and not
/// empty. Fixed-size so that a set-up stays `Copy`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct FormationName {
    len: u8,
    bytes: [u8; MAX_FORMATION_NAME],
}

impl FormationName {
    pub fn new(name: &str) -> Result<Self, FormationNameError> {
        if name.is_empty() {
            return Err(FormationNameError::Empty);
        }
        if name.len() > MAX_FORMATION_NAME {
            return Err(FormationNameError::TooLong(name.to_string()));
        }
        let mut bytes = [0; MAX_FORMATION_NAME];
        bytes[..name.len()].copy_from_slice(name.as_bytes());
        // The length was checked against MAX_FORMATION_NAME, which fits a u8.
        Ok(Self { len: name.len() as u8, bytes })
    }

    pub fn as_str(&self) -> &str {
        // Built only from a &str, so the bytes are UTF-8 up to len.
        std::str::from_utf8(&self.bytes[..usize::from(self.len)]).unwrap_or("")
    }
}

const _: () = assert!(MAX_FORMATION_NAME <= u8::MAX as usize);

impl std::fmt::Debug for FormationName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:?}", self.as_str())
    }
}

impl std::fmt::Display for FormationName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl TryFrom<String> for FormationName {
    type Error = FormationNameError;
    fn try_from(s: String) -> Result<Self, Self::Error> {
        Self::new(&s)
    }
}

impl From<FormationName> for String {
    fn from(n: FormationName) -> String {
        n.as_str().to_string()
    }
}

/// The formations a robot can be switched between, in order: a robot shares
/// the index of the one it plays.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FormationLibrary {
    formations: Vec<Formation>,
}

impl Default for FormationLibrary {
    fn default() -> Self {
        Self::builtin()
    }
}

impl FormationLibrary {
    /// Formations with distinct names that fit a [`FormationName`]; at most 255,
    /// so an index fits the shared record's byte.
    pub fn new(formations: Vec<Formation>, source_name: &str) -> Result<Self, ConfigError> {
        if formations.is_empty() || formations.len() > usize::from(u8::MAX) {
            return Err(invalid(source_name, "a formation library holds 1..=255 formations"));
        }
        for (i, f) in formations.iter().enumerate() {
            FormationName::new(&f.name).map_err(|e| invalid(source_name, e.to_string()))?;
            if formations[..i].iter().any(|g| g.name == f.name) {
                return Err(invalid(source_name, format!("two formations are named {:?}", f.name)));
            }
        }
        Ok(Self { formations })
    }

    /// The formations of `assets/formations/`.
    pub fn builtin() -> Self {
        let formations = BUILTIN_FORMATIONS
            .iter()
            .map(|(name, text)| Formation::from_toml(text, name).expect("the built-in formations are valid"))
            .collect();
        Self::new(formations, "assets/formations").expect("the built-in formation names are distinct")
    }

    /// Puts `formation` in the library, in place of one of the same name;
    /// returns its index.
    pub fn insert(&mut self, formation: Formation) -> Result<u8, ConfigError> {
        let mut formations = self.formations.clone();
        let at = match formations.iter().position(|f| f.name == formation.name) {
            Some(i) => {
                formations[i] = formation;
                i
            }
            None => {
                formations.push(formation);
                formations.len() - 1
            }
        };
        *self = Self::new(formations, "formation library")?;
        // new() keeps at most 255 formations.
        Ok(at as u8)
    }

    pub fn formations(&self) -> &[Formation] {
        &self.formations
    }

    pub fn names(&self) -> Vec<String> {
        self.formations.iter().map(|f| f.name.clone()).collect()
    }

    /// The index of the formation named `name`.
    pub fn index_of(&self, name: &str) -> Option<u8> {
        // new() keeps at most 255 formations.
        self.formations.iter().position(|f| f.name == name).map(|i| i as u8)
    }

    pub fn get(&self, index: u8) -> Option<&Formation> {
        self.formations.get(usize::from(index))
    }
}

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
    fn the_library_holds_every_shipped_formation_with_distinct_shapes() {
        let lib = FormationLibrary::builtin();
        assert_eq!(lib.names(), ["2-1 diamond", "defensive 3-back", "attacking 1-2"]);
        assert_eq!(lib.get(0), Some(&Formation::builtin()));
        let depth = |i: u8| lib.get(i).unwrap().slots.iter().map(|s| s.base[0]).sum::<f64>();
        // The defensive shape stands deeper than the default, the attacking one higher.
        assert!(depth(1) < depth(0) && depth(0) < depth(2));
        assert_eq!(lib.index_of("attacking 1-2"), Some(2));
        assert_eq!(lib.index_of("wall"), None);
    }

    #[test]
    fn a_team_formation_joins_the_library_or_replaces_its_namesake() {
        let mut lib = FormationLibrary::builtin();
        let wall = Formation { name: "wall".into(), ..Formation::builtin() };
        assert_eq!(lib.insert(wall.clone()).unwrap(), 3);
        let moved = Formation { kickoff: vec![[-1.0, 0.0]], ..wall };
        assert_eq!(lib.insert(moved).unwrap(), 3);
        assert_eq!(lib.get(3).unwrap().kickoff, [[-1.0, 0.0]]);
        let long = Formation { name: "x".repeat(MAX_FORMATION_NAME + 1), ..Formation::builtin() };
        assert!(lib.insert(long).unwrap_err().to_string().contains("longer than"));
    }

    #[test]
    fn formation_names_are_bounded_and_round_trip_as_strings() {
        let n = FormationName::new("defensive 3-back").unwrap();
        assert_eq!(n.as_str(), "defensive 3-back");
        assert_eq!(serde_json::to_string(&n).unwrap(), "\"defensive 3-back\"");
        assert_eq!(serde_json::from_str::<FormationName>("\"defensive 3-back\"").unwrap(), n);
        assert_eq!(FormationName::new(""), Err(FormationNameError::Empty));
        assert!(FormationName::new(&"é".repeat(17)).is_err());
        assert!(serde_json::from_str::<FormationName>("\"\"").is_err());
    }

    #[test]
    fn an_empty_list_is_refused() {
        let text = BUILTIN_FORMATION
            .replace("penalty_waiting = [[0.0, 3.0], [0.0, -3.0], [-2.0, 0.0]]", "penalty_waiting = []");
        let err = Formation::from_toml(&text, "f.toml").unwrap_err().to_string();
        assert!(err.contains("f.toml"), "{err}");
    }
}
