//! The automatic first colour table: made from the image itself, so that
//! a camera image can be read before anyone has calibrated the venue's
//! colours with the NaoCalib-like tool (thesis §3.2.2.3, §4.1: the colours
//! of interest are the green field, the white lines, the dark robots and
//! the ball's colour). The dominant green is the peak of a U/V histogram of
//! the lower image; the field is that hue, with a chroma like the green's
//! at the same brightness (sunlit carpet is paler than shadowed carpet)
//! and within the green's range of Y; the lines are unsaturated and not
//! darker than the green; the ball is orange (saturated, high V); the
//! SPL's goals are white like the lines.
//!
//! Parameters: `assets/vision/auto_colour_table.toml`.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::vision::colour_table::{ColourClass, ColourTable, LEVELS};
use crate::vision::yuv_image::YuvImage;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AutoColourParams {
    pub sample_from_row_share: f64,
    pub sample_step_px: u32,
    pub peak_max_v_offset: i32,
    pub peak_max_u_offset: i32,
    pub green_hue_window_deg: f64,
    pub green_min_chroma: f64,
    pub min_green_samples: usize,
    pub y_bin_width: u32,
    pub min_bin_samples: usize,
    pub field_hue_percentiles: [f64; 2],
    pub field_hue_margin_deg: f64,
    pub field_min_chroma_of_green: f64,
    pub field_min_y_percentile: f64,
    pub field_min_y_factor: f64,
    pub field_max_y_percentile: f64,
    pub field_max_y_margin: f64,
    pub line_max_chroma_of_green: f64,
    pub line_min_y_percentile: f64,
    pub robot_max_y_of_green: f64,
    pub ball_hue_deg: [f64; 2],
    pub ball_min_v_offset: i32,
    pub ball_min_y: u8,
}

impl AutoColourParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        p.validate().map_err(|m| invalid(source_name, m))?;
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(
            include_str!("../../../assets/vision/auto_colour_table.toml"),
            "assets/vision/auto_colour_table.toml",
        )
        .expect("the built-in automatic colour table file is valid")
    }

    pub fn validate(&self) -> Result<(), String> {
        let share = |v: f64| (0.0..=1.0).contains(&v);
        if !share(self.sample_from_row_share) || self.sample_step_px == 0 {
            return Err("sample_from_row_share must be in [0, 1] and sample_step_px at least 1".into());
        }
        let [lo, hi] = self.field_hue_percentiles;
        if !(share(lo) && share(hi) && lo < hi) {
            return Err("field_hue_percentiles must be two shares, the first below the second".into());
        }
        if ![self.field_min_y_percentile, self.field_max_y_percentile, self.line_min_y_percentile]
            .into_iter()
            .all(share)
        {
            return Err(
                "field_min_y_percentile, field_max_y_percentile and line_min_y_percentile must be in [0, 1]".into()
            );
        }
        if self.y_bin_width == 0 || self.y_bin_width > 128 || self.min_bin_samples == 0 {
            return Err("y_bin_width must be in 1..=128 and min_bin_samples at least 1".into());
        }
        for (name, v) in [
            ("green_hue_window_deg", self.green_hue_window_deg),
            ("field_min_chroma_of_green", self.field_min_chroma_of_green),
            ("field_min_y_factor", self.field_min_y_factor),
            ("line_max_chroma_of_green", self.line_max_chroma_of_green),
            ("robot_max_y_of_green", self.robot_max_y_of_green),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be positive"));
            }
        }
        if !(self.green_min_chroma >= 0.0 && self.field_hue_margin_deg >= 0.0 && self.field_max_y_margin >= 0.0) {
            return Err("green_min_chroma, field_hue_margin_deg and field_max_y_margin must not be negative".into());
        }
        if self.ball_hue_deg[0] >= self.ball_hue_deg[1] {
            return Err("ball_hue_deg must be [low, high]".into());
        }
        Ok(())
    }
}

/// What the image's green was found to be.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GreenModel {
    /// The histogram peak's hue, deg.
    pub hue_deg: f64,
    /// The field class's hue range, deg.
    pub hue_range_deg: [f64; 2],
    /// The green's median chroma length per Y bin (bins without enough
    /// samples take their nearest neighbour's).
    pub chroma_by_y: Vec<f64>,
    pub y_bin_width: u32,
    /// The field class's Y range.
    pub y_range: [f64; 2],
    /// The least Y of a line (the green's Y at `line_min_y_percentile`).
    pub line_min_y: f64,
    pub samples: usize,
}

/// The table and the green it was made from (none: no field in the image).
#[derive(Clone, Debug)]
pub struct AutoColourTable {
    pub table: ColourTable,
    pub green: Option<GreenModel>,
}

impl GreenModel {
    /// The green's typical chroma length at brightness `y`.
    pub fn chroma_at(&self, y: f64) -> f64 {
        let n = self.chroma_by_y.len();
        let x = (y / f64::from(self.y_bin_width) - 0.5).clamp(0.0, (n - 1) as f64);
        let (i, t) = (x.floor() as usize, x.fract());
        let j = (i + 1).min(n - 1);
        self.chroma_by_y[i] * (1.0 - t) + self.chroma_by_y[j] * t
    }
}

/// Median chroma per Y bin of the green samples `(y, chroma)`; bins with
/// too few samples copy the nearest bin that has enough.
fn chroma_by_y(samples: &[(f64, f64)], bin: u32, min_samples: usize) -> Vec<f64> {
    let bins = 256usize.div_ceil(bin as usize);
    let mut per: Vec<Vec<f64>> = vec![Vec::new(); bins];
    for &(y, c) in samples {
        per[(y as usize / bin as usize).min(bins - 1)].push(c);
    }
    let medians: Vec<Option<f64>> = per
        .into_iter()
        .map(|mut v| {
            (v.len() >= min_samples).then(|| {
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            })
        })
        .collect();
    (0..bins)
        .map(|i| {
            (0..bins)
                .filter_map(|j| medians[j].map(|m| (i.abs_diff(j), m)))
                .min_by_key(|(d, _)| *d)
                .map_or(0.0, |(_, m)| m)
        })
        .collect()
}

fn hue_deg(cu: f64, cv: f64) -> f64 {
    cv.atan2(cu).to_degrees()
}

/// `a − b` wrapped to (−180°, 180°].
fn hue_diff(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    if d > 180.0 { d - 360.0 } else { d }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// The dominant green's hue: the 3 × 3-smoothed U/V histogram's peak among
/// green-looking chroma. None when no sample is green-looking.
fn green_peak(samples: &[[u8; 3]], p: &AutoColourParams) -> Option<f64> {
    let mut hist = vec![0u32; LEVELS * LEVELS];
    for s in samples {
        hist[usize::from(s[1] >> 2) * LEVELS + usize::from(s[2] >> 2)] += 1;
    }
    let max_u = ((128 + p.peak_max_u_offset).clamp(0, 255) as usize) >> 2;
    let max_v = ((128 + p.peak_max_v_offset).clamp(0, 255) as usize) >> 2;
    let mut best = (0u32, 0usize, 0usize);
    for u in 0..max_u.min(LEVELS) {
        for v in 0..max_v.min(LEVELS) {
            let mut n = 0;
            for du in u.saturating_sub(1)..=(u + 1).min(LEVELS - 1) {
                for dv in v.saturating_sub(1)..=(v + 1).min(LEVELS - 1) {
                    n += hist[du * LEVELS + dv];
                }
            }
            if n > best.0 {
                best = (n, u, v);
            }
        }
    }
    let centre = |c: usize| (c * 4 + 2) as f64 - 128.0;
    (best.0 > 0).then(|| hue_deg(centre(best.1), centre(best.2)))
}

/// Makes the first table from `image`.
pub fn auto_colour_table(image: &YuvImage, p: &AutoColourParams) -> AutoColourTable {
    let (w, h) = (image.width(), image.height());
    let step = p.sample_step_px as usize;
    let first_row = ((f64::from(h) * p.sample_from_row_share) as u32).min(h - 1);
    let samples: Vec<[u8; 3]> = (first_row..h)
        .step_by(step)
        .flat_map(|v| (0..w).step_by(step).map(move |u| (u, v)))
        .map(|(u, v)| image.yuv(u, v))
        .collect();
    let mut table = ColourTable::empty();
    let green = green_peak(&samples, p).and_then(|peak| {
        let (mut hues, mut ys, mut chroma) = (Vec::new(), Vec::new(), Vec::new());
        for s in &samples {
            let (y, cu, cv) = (f64::from(s[0]), f64::from(s[1]) - 128.0, f64::from(s[2]) - 128.0);
            let d = hue_diff(hue_deg(cu, cv), peak);
            if cu.hypot(cv) >= p.green_min_chroma && d.abs() <= p.green_hue_window_deg {
                hues.push(d);
                ys.push(y);
                chroma.push((y, cu.hypot(cv)));
            }
        }
        if hues.len() < p.min_green_samples {
            return None;
        }
        hues.sort_by(f64::total_cmp);
        ys.sort_by(f64::total_cmp);
        let [lo, hi] = p.field_hue_percentiles;
        Some(GreenModel {
            hue_deg: peak,
            hue_range_deg: [
                peak + percentile(&hues, lo) - p.field_hue_margin_deg,
                peak + percentile(&hues, hi) + p.field_hue_margin_deg,
            ],
            chroma_by_y: chroma_by_y(&chroma, p.y_bin_width, p.min_bin_samples),
            y_bin_width: p.y_bin_width,
            y_range: [
                percentile(&ys, p.field_min_y_percentile) * p.field_min_y_factor,
                percentile(&ys, p.field_max_y_percentile) + p.field_max_y_margin,
            ],
            line_min_y: percentile(&ys, p.line_min_y_percentile),
            samples: hues.len(),
        })
    });
    // Hue and chroma depend on U and V only: once per (U, V) cell, then over Y.
    let centre = |c: usize| (c * 4 + 2) as f64;
    for cu in 0..LEVELS {
        for cv in 0..LEVELS {
            let (du, dv) = (centre(cu) - 128.0, centre(cv) - 128.0);
            let (hue, chroma) = (hue_deg(du, dv), du.hypot(dv));
            for cy in 0..LEVELS {
                let y = centre(cy);
                let yuv = [(cy * 4) as u8, (cu * 4) as u8, (cv * 4) as u8];
                if let Some(g) = &green {
                    let [hlo, hhi] = g.hue_range_deg;
                    let d = hue_diff(hue, g.hue_deg);
                    let in_hue = d >= hlo - g.hue_deg && d <= hhi - g.hue_deg;
                    let typical = g.chroma_at(y);
                    if in_hue
                        && chroma >= p.field_min_chroma_of_green * typical
                        && (g.y_range[0]..=g.y_range[1]).contains(&y)
                    {
                        table.set(yuv, ColourClass::Field, true);
                    } else if chroma <= p.line_max_chroma_of_green * typical && y >= g.line_min_y {
                        table.set(yuv, ColourClass::Line, true);
                        table.set(yuv, ColourClass::Goal, true);
                    } else if y <= p.robot_max_y_of_green * g.line_min_y {
                        table.set(yuv, ColourClass::Robot, true);
                    }
                }
                let [blo, bhi] = p.ball_hue_deg;
                if (blo..=bhi).contains(&hue)
                    && centre(cv) >= f64::from(128 + p.ball_min_v_offset)
                    && y >= f64::from(p.ball_min_y)
                {
                    table.set(yuv, ColourClass::Ball, true);
                }
            }
        }
    }
    AutoColourTable { table, green }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vision::yuv_image::rgb_to_yuv;

    #[test]
    fn green_field_white_line_and_orange_ball_are_told_apart() {
        // A green carpet, half in shadow, with a white band and an orange patch.
        let (w, h) = (160u32, 120u32);
        let mut rgb = Vec::new();
        for v in 0..h {
            for u in 0..w {
                let px = if (60..66).contains(&v) {
                    [235, 240, 235]
                } else if (100..112).contains(&u) && (80..90).contains(&v) {
                    [240, 120, 20]
                } else if u < 80 {
                    [40, 150, 50]
                } else {
                    [15, 60, 22]
                };
                rgb.extend(px);
            }
        }
        let img = YuvImage::from_rgb(w, h, &rgb).unwrap();
        let auto = auto_colour_table(&img, &AutoColourParams::builtin());
        let g = auto.green.expect("the carpet is found");
        assert!(g.hue_deg < -90.0 && g.hue_deg > -180.0, "green's hue lies between −U and −V: {g:?}");
        let t = &auto.table;
        let class = |c: [u8; 3]| t.classify(rgb_to_yuv(c));
        assert!(class([40, 150, 50]).has(ColourClass::Field));
        assert!(class([15, 60, 22]).has(ColourClass::Field), "the shadowed green too");
        assert!(class([235, 240, 235]).has(ColourClass::Line) && !class([235, 240, 235]).has(ColourClass::Field));
        assert!(class([240, 120, 20]).has(ColourClass::Ball));
        assert!(!class([40, 150, 50]).has(ColourClass::Ball) && !class([235, 240, 235]).has(ColourClass::Ball));
        assert!(class([5, 5, 5]).has(ColourClass::Robot));
    }

    #[test]
    fn an_image_without_green_has_no_field() {
        let img = YuvImage::filled(32, 32, rgb_to_yuv([120, 30, 160])).unwrap();
        let auto = auto_colour_table(&img, &AutoColourParams::builtin());
        assert!(auto.green.is_none());
        assert_eq!(auto.table.cells_of(ColourClass::Field), 0);
        let bad = include_str!("../../../assets/vision/auto_colour_table.toml")
            .replace("sample_step_px = 4", "sample_step_px = 0");
        assert!(AutoColourParams::from_toml(&bad, "a.toml").is_err());
    }
}
