//! The colour look-up table of thesis §4.1 and §3.2.2.3 (NaoCalib): every
//! YUV colour maps to an 8-bit set of classes, one bit a class, so that a
//! pixel may belong to several at once. The table is indexed by the top
//! bits of Y, U and V (`LEVELS` steps each), which keeps it small enough to
//! stay in cache (64³ = 256 KiB) while the calibration stays fine-grained.
//!
//! On disk it is TOML: the classes' names and the table run-length encoded
//! in index order, so that a file round-trips exactly and a diff shows
//! whether anything changed.

use crate::config::{ConfigError, invalid, parse_toml};
use serde::{Deserialize, Serialize};

/// The colours of interest (NaoCalib's classes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ColourClass {
    /// The green carpet.
    Field,
    /// The white lines (and the white goals and ball panels).
    Line,
    /// The ball's own colour.
    Ball,
    /// Robots: their dark parts and jerseys.
    Robot,
    /// The goal, where its colour differs from the lines'.
    Goal,
}

impl ColourClass {
    pub const ALL: [ColourClass; 5] =
        [ColourClass::Field, ColourClass::Line, ColourClass::Ball, ColourClass::Robot, ColourClass::Goal];

    /// This class's bit in a [`ClassSet`].
    pub const fn bit(self) -> u8 {
        1 << self as u8
    }

    pub fn name(self) -> &'static str {
        match self {
            ColourClass::Field => "field",
            ColourClass::Line => "line",
            ColourClass::Ball => "ball",
            ColourClass::Robot => "robot",
            ColourClass::Goal => "goal",
        }
    }
}

/// A pixel's classes: one bit each ([`ColourClass::bit`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct ClassSet(pub u8);

impl ClassSet {
    pub const EMPTY: ClassSet = ClassSet(0);

    #[inline]
    pub fn has(self, class: ColourClass) -> bool {
        self.0 & class.bit() != 0
    }

    pub fn with(self, class: ColourClass) -> Self {
        Self(self.0 | class.bit())
    }

    pub fn without(self, class: ColourClass) -> Self {
        Self(self.0 & !class.bit())
    }
}

/// Steps per channel: the top 6 bits of Y, U and V.
pub const LEVELS: usize = 64;
const SHIFT: u32 = 2;
const CELLS: usize = LEVELS * LEVELS * LEVELS;

/// The index of a colour's cell.
#[inline]
fn cell([y, u, v]: [u8; 3]) -> usize {
    ((usize::from(y >> SHIFT) * LEVELS) + usize::from(u >> SHIFT)) * LEVELS + usize::from(v >> SHIFT)
}

/// The look-up table.
#[derive(Clone, PartialEq, Eq)]
pub struct ColourTable {
    cells: Vec<u8>,
}

impl std::fmt::Debug for ColourTable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let counts: Vec<(&str, usize)> = ColourClass::ALL.iter().map(|c| (c.name(), self.cells_of(*c))).collect();
        write!(f, "ColourTable({counts:?})")
    }
}

impl Default for ColourTable {
    fn default() -> Self {
        Self::empty()
    }
}

/// `colour_table.toml`'s shape.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TableFile {
    /// Which bit is which class, lowest first.
    classes: Vec<ColourClass>,
    /// Steps per channel (must be [`LEVELS`]).
    levels: usize,
    /// Free text: the robot or venue it was calibrated for.
    #[serde(default)]
    note: String,
    /// `[value, count]` runs over the cells in Y, U, V order.
    runs: Vec<[u32; 2]>,
}

impl ColourTable {
    /// Every colour unclassified.
    pub fn empty() -> Self {
        Self { cells: vec![0; CELLS] }
    }

    /// A colour's classes.
    #[inline]
    pub fn classify(&self, yuv: [u8; 3]) -> ClassSet {
        ClassSet(self.cells[cell(yuv)])
    }

    /// Gives `yuv`'s cell `class` (or takes it away).
    pub fn set(&mut self, yuv: [u8; 3], class: ColourClass, on: bool) {
        let c = &mut self.cells[cell(yuv)];
        *c = if on { *c | class.bit() } else { *c & !class.bit() };
    }

    /// Gives `class` to every cell within `radius` table steps of `yuv` in
    /// each channel (a cube: one click covers the colour's close
    /// neighbours, as a calibration brush does).
    pub fn paint(&mut self, yuv: [u8; 3], class: ColourClass, radius: u8, on: bool) {
        let centre = yuv.map(|c| i32::from(c >> SHIFT));
        let r = i32::from(radius);
        let range = |c: i32| (c - r).max(0)..=(c + r).min(LEVELS as i32 - 1);
        for y in range(centre[0]) {
            for u in range(centre[1]) {
                for v in range(centre[2]) {
                    let i = ((y as usize * LEVELS) + u as usize) * LEVELS + v as usize;
                    let c = &mut self.cells[i];
                    *c = if on { *c | class.bit() } else { *c & !class.bit() };
                }
            }
        }
    }

    /// Takes `class` away from every colour.
    pub fn clear_class(&mut self, class: ColourClass) {
        for c in &mut self.cells {
            *c &= !class.bit();
        }
    }

    /// How many cells hold `class`.
    pub fn cells_of(&self, class: ColourClass) -> usize {
        self.cells.iter().filter(|c| **c & class.bit() != 0).count()
    }

    /// The raw cells, indexed `(y >> 2) · 64² + (u >> 2) · 64 + (v >> 2)`.
    pub fn cells(&self) -> &[u8] {
        &self.cells
    }

    /// The TOML file, with a free-text `note` (robot or venue).
    pub fn to_toml(&self, note: &str) -> String {
        let mut runs: Vec<[u32; 2]> = Vec::new();
        for &c in &self.cells {
            match runs.last_mut() {
                Some([v, n]) if *v == u32::from(c) => *n += 1,
                _ => runs.push([u32::from(c), 1]),
            }
        }
        let file = TableFile { classes: ColourClass::ALL.to_vec(), levels: LEVELS, note: note.to_owned(), runs };
        toml::to_string(&file).expect("a colour table serialises")
    }

    /// Reads [`ColourTable::to_toml`]'s file; returns the table and its note.
    pub fn from_toml(text: &str, source_name: &str) -> Result<(Self, String), ConfigError> {
        let file: TableFile = parse_toml(text, source_name)?;
        if file.classes != ColourClass::ALL {
            return Err(invalid(source_name, "classes must be [\"field\", \"line\", \"ball\", \"robot\", \"goal\"]"));
        }
        if file.levels != LEVELS {
            return Err(invalid(source_name, format!("levels must be {LEVELS}")));
        }
        let mut cells = Vec::with_capacity(CELLS);
        for [value, count] in file.runs {
            let value = u8::try_from(value)
                .ok()
                .filter(|v| *v < 1 << ColourClass::ALL.len())
                .ok_or_else(|| invalid(source_name, format!("run value {value} is not a set of the five classes")))?;
            if cells.len() + count as usize > CELLS {
                return Err(invalid(source_name, format!("the runs cover more than {CELLS} cells")));
            }
            cells.extend(std::iter::repeat_n(value, count as usize));
        }
        if cells.len() != CELLS {
            return Err(invalid(source_name, format!("the runs cover {} of {CELLS} cells", cells.len())));
        }
        Ok((Self { cells }, file.note))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_colour_may_hold_several_classes_and_painting_reaches_its_neighbours() {
        let mut t = ColourTable::empty();
        t.paint([120, 90, 100], ColourClass::Field, 1, true);
        assert!(t.classify([120, 90, 100]).has(ColourClass::Field));
        assert!(t.classify([124, 86, 104]).has(ColourClass::Field), "one step away in each channel");
        assert!(!t.classify([132, 90, 100]).has(ColourClass::Field), "three steps away");
        assert_eq!(t.cells_of(ColourClass::Field), 27);
        t.set([120, 90, 100], ColourClass::Line, true);
        let s = t.classify([121, 91, 101]);
        assert!(s.has(ColourClass::Field) && s.has(ColourClass::Line) && !s.has(ColourClass::Ball));
        t.clear_class(ColourClass::Field);
        assert_eq!(t.cells_of(ColourClass::Field), 0);
        assert_eq!(t.cells_of(ColourClass::Line), 1);
        // Painting at the cube's edge stays inside it.
        t.paint([255, 0, 255], ColourClass::Ball, 2, true);
        assert_eq!(t.cells_of(ColourClass::Ball), 27);
    }

    #[test]
    fn the_file_round_trips_and_bad_files_are_named() {
        let mut t = ColourTable::empty();
        t.paint([200, 128, 128], ColourClass::Line, 3, true);
        t.paint([90, 80, 90], ColourClass::Field, 4, true);
        let text = t.to_toml("venue: hall B");
        assert!(text.len() < 20_000, "{} bytes", text.len());
        let (back, note) = ColourTable::from_toml(&text, "t.toml").unwrap();
        assert_eq!(back, t);
        assert_eq!(note, "venue: hall B");
        let short = text.replace("runs = [", "runs = [[1, 5], ");
        assert!(ColourTable::from_toml(&short, "t.toml").unwrap_err().to_string().contains("t.toml"));
        let bad = "classes = [\"field\"]\nlevels = 64\nruns = []\n";
        assert!(ColourTable::from_toml(bad, "b.toml").is_err());
    }
}
