//! How good the line points are against a hand-labelled mask: precision
//! (the share of points on or near a line pixel) and coverage (the share
//! of the mask's line pixels near some point). Points on pixels labelled
//! uncertain are left out of the precision, and uncertain pixels are never
//! line pixels. Label colours and the two distances:
//! `assets/vision/label_colours.toml`.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::humanoid::projection::Pixel;
use serde::{Deserialize, Serialize};

/// A mask pixel's class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Label {
    Line,
    Field,
    Robot,
    Background,
    Goal,
    Ball,
    Uncertain,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScoreParams {
    pub right_within_px: u32,
    pub covered_within_px: u32,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelColours {
    pub line: [u8; 3],
    pub field: [u8; 3],
    pub robot: [u8; 3],
    pub background: [u8; 3],
    pub goal: [u8; 3],
    pub ball: [u8; 3],
    pub uncertain: [u8; 3],
    pub score: ScoreParams,
}

impl LabelColours {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let c: Self = parse_toml(text, source_name)?;
        let all = c.table();
        if all.iter().enumerate().any(|(i, a)| all[..i].iter().any(|b| b.0 == a.0)) {
            return Err(invalid(source_name, "two classes share a colour"));
        }
        Ok(c)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../assets/vision/label_colours.toml"), "assets/vision/label_colours.toml")
            .expect("the built-in label colours are valid")
    }

    fn table(&self) -> [([u8; 3], Label); 7] {
        [
            (self.line, Label::Line),
            (self.field, Label::Field),
            (self.robot, Label::Robot),
            (self.background, Label::Background),
            (self.goal, Label::Goal),
            (self.ball, Label::Ball),
            (self.uncertain, Label::Uncertain),
        ]
    }

    pub fn label(&self, rgb: [u8; 3]) -> Option<Label> {
        self.table().iter().find(|(c, _)| *c == rgb).map(|(_, l)| *l)
    }
}

/// A label mask, rows from the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LabelMask {
    pub width: u32,
    pub height: u32,
    pub labels: Vec<Label>,
}

impl LabelMask {
    /// From packed RGB; an unknown colour is an error naming the pixel.
    pub fn from_rgb(width: u32, height: u32, rgb: &[u8], colours: &LabelColours) -> Result<Self, String> {
        if rgb.len() != width as usize * height as usize * 3 {
            return Err(format!("a {width} × {height} mask has {} RGB bytes, not {}", width * height * 3, rgb.len()));
        }
        let labels = rgb
            .chunks_exact(3)
            .enumerate()
            .map(|(i, c)| {
                colours.label([c[0], c[1], c[2]]).ok_or_else(|| {
                    format!(
                        "pixel ({}, {}) has colour {c:?}, which is no class",
                        i % width as usize,
                        i / width as usize
                    )
                })
            })
            .collect::<Result<_, _>>()?;
        Ok(Self { width, height, labels })
    }

    pub fn get(&self, u: u32, v: u32) -> Label {
        self.labels[v as usize * self.width as usize + u as usize]
    }

    /// The pixel under a continuous position, if it lies in the mask.
    fn at(&self, p: Pixel) -> Option<(u32, u32)> {
        let (u, v) = (p.u.floor(), p.v.floor());
        (u >= 0.0 && v >= 0.0 && u < f64::from(self.width) && v < f64::from(self.height))
            .then_some((u as u32, v as u32))
    }
}

/// One image's (or, summed, many images') score.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct LineScore {
    pub precision: f64,
    pub coverage: f64,
    /// Points not on uncertain pixels.
    pub points_scored: usize,
    pub points_right: usize,
    pub line_pixels: usize,
    pub line_pixels_covered: usize,
}

impl LineScore {
    fn with_ratios(mut self) -> Self {
        self.precision =
            if self.points_scored > 0 { self.points_right as f64 / self.points_scored as f64 } else { 0.0 };
        self.coverage =
            if self.line_pixels > 0 { self.line_pixels_covered as f64 / self.line_pixels as f64 } else { 0.0 };
        self
    }

    /// Pooled over images: the counts summed, the ratios of the sums.
    pub fn pooled(scores: &[LineScore]) -> Self {
        let mut s = LineScore::default();
        for x in scores {
            s.points_scored += x.points_scored;
            s.points_right += x.points_right;
            s.line_pixels += x.line_pixels;
            s.line_pixels_covered += x.line_pixels_covered;
        }
        s.with_ratios()
    }
}

/// Scores `points` against `mask`.
pub fn score_lines(points: &[Pixel], mask: &LabelMask, p: &ScoreParams) -> LineScore {
    let (w, h) = (mask.width as i64, mask.height as i64);
    let disc = |r: u32| {
        let r = i64::from(r);
        (-r..=r).flat_map(move |dv| (-r..=r).map(move |du| (du, dv))).filter(move |(du, dv)| du * du + dv * dv <= r * r)
    };
    let mut s = LineScore::default();
    let mut covered = vec![false; mask.labels.len()];
    for &pt in points {
        let Some((u, v)) = mask.at(pt) else { continue };
        let (u, v) = (i64::from(u), i64::from(v));
        for (du, dv) in disc(p.covered_within_px) {
            let (x, y) = (u + du, v + dv);
            if (0..w).contains(&x) && (0..h).contains(&y) {
                covered[(y * w + x) as usize] = true;
            }
        }
        if mask.get(u as u32, v as u32) == Label::Uncertain {
            continue;
        }
        s.points_scored += 1;
        let right = disc(p.right_within_px).any(|(du, dv)| {
            let (x, y) = (u + du, v + dv);
            (0..w).contains(&x) && (0..h).contains(&y) && mask.get(x as u32, y as u32) == Label::Line
        });
        if right {
            s.points_right += 1;
        }
    }
    for (l, c) in mask.labels.iter().zip(&covered) {
        if *l == Label::Line {
            s.line_pixels += 1;
            if *c {
                s.line_pixels_covered += 1;
            }
        }
    }
    s.with_ratios()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn precision_and_coverage_count_what_they_say() {
        let colours = LabelColours::builtin();
        // A 40 × 20 field with a line in rows 8..10 and an uncertain row 7.
        let mut rgb = Vec::new();
        for v in 0..20 {
            for _ in 0..40 {
                rgb.extend(match v {
                    8 | 9 => colours.line,
                    7 => colours.uncertain,
                    _ => colours.field,
                });
            }
        }
        let mask = LabelMask::from_rgb(40, 20, &rgb, &colours).unwrap();
        let p = ScoreParams { right_within_px: 3, covered_within_px: 10 };
        let pts = [Pixel::new(5.5, 8.5), Pixel::new(30.5, 12.5), Pixel::new(20.5, 18.5), Pixel::new(25.5, 7.5)];
        let s = score_lines(&pts, &mask, &p);
        // The point on row 7 is uncertain: left out; row 12 is 3 px from row 9: right.
        assert_eq!((s.points_scored, s.points_right), (3, 2));
        assert!((s.precision - 2.0 / 3.0).abs() < 1e-12);
        assert_eq!(s.line_pixels, 80);
        // Covered: within 10 px of a point, columns 0..=40 nearly all.
        assert!(s.coverage > 0.9, "{s:?}");
        let none = score_lines(&[], &mask, &p);
        assert_eq!((none.coverage, none.precision), (0.0, 0.0));
        let pooled = LineScore::pooled(&[s, none]);
        assert_eq!(pooled.line_pixels, 160);
        assert!((pooled.coverage - s.coverage / 2.0).abs() < 1e-12);
        assert!(LabelMask::from_rgb(1, 1, &[1, 2, 3], &colours).unwrap_err().contains("(0, 0)"));
    }
}
