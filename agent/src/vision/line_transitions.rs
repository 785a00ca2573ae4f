//! Line points from green → white → green transitions along the scanlines
//! (thesis §4.1: "points over the white lines are detected by searching for
//! green→white→green transitions"). A transition is a rising edge of Y
//! followed by a falling one; the run between them is a line when
//!
//! - green (the field class) lies on both sides of it, so a run not bounded
//!   by the field (a robot's leg, a wall, the border) makes no point;
//! - its width suits a line: with the camera pose, within a generous band
//!   around a line's expected width at that pixel; without, under a limit;
//! - it is brighter than the green on *each* side by a contrast, and less
//!   saturated than that green, so that a shadow's edge, a sunlit patch of
//!   carpet or the carpet's own texture make none;
//! - it is not itself mostly field-green.
//!
//! The point is the run's centre; a run much wider than the point spacing
//! also gives points across its width, so a line close to the camera is
//! represented across its whole width.

use crate::humanoid::projection::Pixel;
use crate::vision::classified_image::Classifier;
use crate::vision::colour_table::ColourClass;
use crate::vision::scanlines::{Direction, Scanline};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LineParams {
    /// An edge: |Y(i + k) − Y(i − k)| at least this, with k = `edge_reach_px`
    /// (a blurred edge rises over several pixels).
    pub edge_threshold: i32,
    pub edge_reach_px: u32,
    /// The run's mean Y above each side's green by at least this …
    pub min_contrast: f64,
    /// … and by at least this share of that side's Y.
    pub relative_contrast: f64,
    /// Pixels read on each side, and the gap left between them and the edge.
    pub side_px: u32,
    pub side_gap_px: u32,
    /// The share of each side's pixels that must be field-green.
    pub min_side_green_share: f64,
    /// The most of the run's pixels that may be field-green.
    pub max_inside_green_share: f64,
    /// The run's saturation at most this share of the sides'.
    pub max_saturation_ratio: f64,
    /// Saturation: chroma length over (Y + this).
    pub saturation_y_offset: f64,
    /// The narrowest run, px.
    pub min_width_px: u32,
    /// Without the camera pose: the widest run down a column and along a row, px.
    pub max_width_vertical_px: u32,
    pub max_width_horizontal_px: u32,
    /// With it: the widest run is this many expected widths plus the slack.
    pub expected_width_factor: f64,
    pub expected_width_slack_px: f64,
    /// A field line's width, m (SPL rules: 5 cm).
    pub line_width_m: f64,
    /// Runs wider than twice this also give points across their width this
    /// far apart, px; 0: the centre only.
    pub points_across_px: u32,
    /// A point is kept when at least `min_neighbours` points of other
    /// scanlines lie within `neighbour_radius_px` (a line crosses several
    /// scanlines; a speck of the carpet one).
    pub neighbour_radius_px: f64,
    pub min_neighbours: usize,
    /// An edge must also reach this many times the scanline's mean |ΔY|
    /// (the carpet's texture close to the camera).
    pub edge_noise_factor: f64,
}

impl LineParams {
    pub fn validate(&self) -> Result<(), String> {
        let share = |v: f64| (0.0..=1.0).contains(&v);
        if !(share(self.min_side_green_share) && share(self.max_inside_green_share)) {
            return Err("lines: the green shares must be in [0, 1]".into());
        }
        for (name, v) in [
            ("min_contrast", self.min_contrast),
            ("relative_contrast", self.relative_contrast),
            ("max_saturation_ratio", self.max_saturation_ratio),
            ("saturation_y_offset", self.saturation_y_offset),
            ("expected_width_slack_px", self.expected_width_slack_px),
            ("neighbour_radius_px", self.neighbour_radius_px),
            ("edge_noise_factor", self.edge_noise_factor),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("lines.{name} must not be negative"));
            }
        }
        if !(self.expected_width_factor > 0.0 && self.line_width_m > 0.0) {
            return Err("lines: expected_width_factor and line_width_m must be positive".into());
        }
        if self.edge_threshold <= 0 || self.edge_reach_px == 0 || self.side_px == 0 || self.min_width_px == 0 {
            return Err("lines: edge_threshold, side_px and min_width_px must be at least 1".into());
        }
        Ok(())
    }
}

/// An edge of Y along a scanline: its index (the middle of the strongest
/// stretch, `mid`, rounded down) and whether Y rises there.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Edge {
    at: u32,
    mid: f64,
    rising: bool,
}

/// The strongest pixels of each stretch where |Y(i + k) − Y(i − k)| ≥
/// threshold (the middle of them where several are equally strong).
fn edges(ys: &[i32], k: usize, threshold: i32, out: &mut Vec<Edge>) {
    out.clear();
    // (first and last index of the strongest value, the value)
    let mut best: Option<(usize, usize, i32)> = None;
    let emit = |out: &mut Vec<Edge>, (a, b, d): (usize, usize, i32)| {
        let mid = (a + b) as f64 / 2.0;
        out.push(Edge { at: mid as u32, mid, rising: d > 0 });
    };
    for i in k..ys.len().saturating_sub(k) {
        let d = ys[i + k] - ys[i - k];
        let strong = d.abs() >= threshold;
        if let Some(b) = best
            && (!strong || (d > 0) != (b.2 > 0))
        {
            emit(out, b);
            best = None;
        }
        if strong {
            best = match best {
                Some((a, _, bd)) if d == bd => Some((a, i, d)),
                Some(b) if d.abs() < b.2.abs() => Some(b),
                _ => Some((i, i, d)),
            };
        }
    }
    if let Some(b) = best {
        emit(out, b);
    }
}

/// Means over a stretch of a scanline.
#[derive(Clone, Copy, Debug, Default)]
struct Stretch {
    saturation: f64,
    green_share: f64,
}

fn stretch(cls: &Classifier, line: &Scanline, from: u32, to: u32, sat_offset: f64) -> Stretch {
    let n = f64::from(to - from);
    let (mut sat, mut green) = (0.0, 0.0);
    for i in from..to {
        let (u, v) = line.pixel(i);
        let yuv = cls.yuv(u, v);
        let yf = f64::from(yuv[0]);
        sat += (f64::from(yuv[1]) - 128.0).hypot(f64::from(yuv[2]) - 128.0) / (yf + sat_offset);
        if cls.table.classify(yuv).has(ColourClass::Field) {
            green += 1.0;
        }
    }
    Stretch { saturation: sat / n, green_share: green / n }
}

/// Scratch buffers, kept between frames.
#[derive(Clone, Debug, Default)]
pub struct LineScratch {
    ys: Vec<i32>,
    edges: Vec<Edge>,
}

/// Whether the run between edge indices `r` and `f` is a line.
fn is_line(
    cls: &Classifier,
    line: &Scanline,
    ys: &[i32],
    (r, f): (u32, u32),
    expected_width: &dyn Fn(Pixel) -> Option<f64>,
    p: &LineParams,
) -> bool {
    let width = f - r;
    if width < p.min_width_px {
        return false;
    }
    // Both sides must lie on the scanline: a run at its end is not bounded.
    let reach = p.side_gap_px + p.side_px;
    if r < reach || f + reach >= line.len() {
        return false;
    }
    let (before, after) = ((r - reach, r - p.side_gap_px), (f + p.side_gap_px + 1, f + reach + 1));
    let inside = if width >= 3 { (r + 1, f) } else { (r, f + 1) };
    // The cheap checks first: the contrast from the Y already read …
    let mean_y = |(a, b): (u32, u32)| ys[a as usize..b as usize].iter().sum::<i32>() as f64 / f64::from(b - a);
    let (yb, ya, yi) = (mean_y(before), mean_y(after), mean_y(inside));
    let bright = |side: f64| yi - side >= p.min_contrast.max(p.relative_contrast * side);
    if !(bright(yb) && bright(ya)) {
        return false;
    }
    // … then the width, which may need the projection …
    let centre = pixel_at(line, f64::from(r + f) / 2.0);
    let max_width = match expected_width(centre) {
        Some(e) => p.expected_width_factor * e + p.expected_width_slack_px,
        None => f64::from(match line.direction {
            Direction::Vertical => p.max_width_vertical_px,
            Direction::Horizontal => p.max_width_horizontal_px,
        }),
    };
    if f64::from(width) > max_width {
        return false;
    }
    // … then the colours.
    let before = stretch(cls, line, before.0, before.1, p.saturation_y_offset);
    let after = stretch(cls, line, after.0, after.1, p.saturation_y_offset);
    if before.green_share < p.min_side_green_share || after.green_share < p.min_side_green_share {
        return false;
    }
    let inside = stretch(cls, line, inside.0, inside.1, p.saturation_y_offset);
    if inside.green_share > p.max_inside_green_share {
        return false;
    }
    inside.saturation <= p.max_saturation_ratio * (before.saturation + after.saturation) / 2.0
}

/// The pixel centre at position `i` (fractional) along `line`.
fn pixel_at(line: &Scanline, i: f64) -> Pixel {
    match line.direction {
        Direction::Vertical => Pixel::new(f64::from(line.at) + 0.5, f64::from(line.from) + i + 0.5),
        Direction::Horizontal => Pixel::new(f64::from(line.from) + i + 0.5, f64::from(line.at) + 0.5),
    }
}

/// Appends the line points on `line` to `out`. `expected_width` gives a
/// line's width in px at a pixel when the camera pose is known.
pub fn line_points(
    cls: &Classifier,
    line: &Scanline,
    expected_width: &dyn Fn(Pixel) -> Option<f64>,
    p: &LineParams,
    scratch: &mut LineScratch,
    out: &mut Vec<Pixel>,
) {
    let ys = &mut scratch.ys;
    ys.clear();
    // Y straight from the YUYV bytes: every second byte, rows 2·width apart.
    let data = cls.image.yuyv();
    let row = cls.width() as usize * 2;
    let (first, stride) = match line.direction {
        Direction::Vertical => (line.from as usize * row + line.at as usize * 2, row),
        Direction::Horizontal => (line.at as usize * row + line.from as usize * 2, 2),
    };
    ys.extend(data[first..].iter().step_by(stride).take(line.len() as usize).map(|&y| i32::from(y)));
    let k = p.edge_reach_px as usize;
    let n = ys.len().saturating_sub(2 * k).max(1) as f64;
    let noise = ys.windows(2 * k + 1).map(|w| f64::from((w[2 * k] - w[0]).abs())).sum::<f64>() / n;
    let threshold = p.edge_threshold.max((p.edge_noise_factor * noise).ceil() as i32);
    edges(ys, k, threshold, &mut scratch.edges);
    let found = &scratch.edges;
    let mut group_start = 0; // the first rising edge since the last falling one
    for (k, e) in found.iter().enumerate() {
        if e.rising {
            continue;
        }
        // The nearest rising edge first, then earlier ones since the last fall.
        let run =
            (group_start..k).rev().map(|j| found[j]).find(|r| is_line(cls, line, ys, (r.at, e.at), expected_width, p));
        if let Some(r) = run {
            let (a, b) = (r.mid, e.mid);
            out.push(pixel_at(line, (a + b) / 2.0));
            let step = f64::from(p.points_across_px);
            if step > 0.0 && b - a > 2.0 * step {
                let mut off = step;
                while off < (b - a) / 2.0 - step / 2.0 {
                    out.push(pixel_at(line, (a + b) / 2.0 - off));
                    out.push(pixel_at(line, (a + b) / 2.0 + off));
                    off += step;
                }
            }
        }
        group_start = k + 1;
    }
}

/// The points with at least `min` points of other scanlines within
/// `radius` (`points` pairs each point with its scanline's index).
pub fn supported(points: &[(Pixel, u32)], radius: f64, min: usize) -> Vec<Pixel> {
    if min == 0 {
        return points.iter().map(|p| p.0).collect();
    }
    // A dense grid of cells `radius` wide, filled by counting sort.
    let cell = radius.max(1.0);
    let key = |p: Pixel| ((p.u / cell).floor().max(0.0) as usize, (p.v / cell).floor().max(0.0) as usize);
    let cols = points.iter().map(|p| key(p.0).0).max().unwrap_or(0) + 1;
    let rows = points.iter().map(|p| key(p.0).1).max().unwrap_or(0) + 1;
    let mut start = vec![0usize; cols * rows + 1];
    for (p, _) in points {
        let (x, y) = key(*p);
        start[y * cols + x + 1] += 1;
    }
    for i in 1..start.len() {
        start[i] += start[i - 1];
    }
    let mut fill = start.clone();
    let mut order = vec![0usize; points.len()];
    for (i, (p, _)) in points.iter().enumerate() {
        let (x, y) = key(*p);
        order[fill[y * cols + x]] = i;
        fill[y * cols + x] += 1;
    }
    points
        .iter()
        .filter(|(p, line)| {
            let (cx, cy) = key(*p);
            let mut n = 0;
            for gy in cy.saturating_sub(1)..=(cy + 1).min(rows - 1) {
                for gx in cx.saturating_sub(1)..=(cx + 1).min(cols - 1) {
                    let c = gy * cols + gx;
                    for &j in &order[start[c]..start[c + 1]] {
                        let (q, other) = points[j];
                        if other != *line && (q.u - p.u).hypot(q.v - p.v) <= radius {
                            n += 1;
                        }
                    }
                }
            }
            n >= min
        })
        .map(|p| p.0)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vision::colour_table::ColourTable;
    use crate::vision::yuv_image::YuvImage;

    pub(crate) fn params() -> LineParams {
        crate::vision::vision_pipeline::VisionParams::builtin().lines
    }

    fn table() -> ColourTable {
        let mut t = ColourTable::empty();
        // Greens from deep shadow to sunlight.
        for y in (20..200).step_by(8) {
            t.paint([y, 100, 100], ColourClass::Field, 1, true);
        }
        t
    }

    fn column(img: &YuvImage) -> Scanline {
        Scanline { direction: Direction::Vertical, at: 0, from: 0, to: img.height() }
    }

    fn points(img: &YuvImage, expected: &dyn Fn(Pixel) -> Option<f64>) -> Vec<Pixel> {
        let t = table();
        let mut out = Vec::new();
        line_points(
            &Classifier::new(img, &t),
            &column(img),
            expected,
            &params(),
            &mut LineScratch::default(),
            &mut out,
        );
        out
    }

    fn paint(img: &mut YuvImage, rows: std::ops::Range<u32>, yuv: [u8; 3]) {
        for v in rows {
            img.set_yuv(0, v, yuv);
            img.set_yuv(1, v, yuv);
        }
    }

    #[test]
    fn a_white_band_on_green_gives_its_centre() {
        let mut img = YuvImage::filled(2, 100, [80, 100, 100]).unwrap();
        paint(&mut img, 40..50, [200, 126, 126]);
        let pts = points(&img, &|_| None);
        assert_eq!(pts.len(), 1, "{pts:?}");
        assert!((pts[0].v - 45.0).abs() <= 0.5, "{pts:?}");
        // Too wide for a line 2 px wide where the pose is known.
        assert!(points(&img, &|_| Some(2.0)).is_empty());
        assert_eq!(points(&img, &|_| Some(5.0)).len(), 1);
    }

    #[test]
    fn shadows_sunlit_carpet_and_unbounded_white_make_no_points() {
        // Shadow band: darker green.
        let mut img = YuvImage::filled(2, 100, [120, 100, 100]).unwrap();
        paint(&mut img, 30..40, [40, 104, 104]);
        // A sunlit patch: brighter, still green.
        paint(&mut img, 60..66, [190, 100, 100]);
        assert!(points(&img, &|_| None).is_empty());
        // White with no green below it (a robot's leg to the scan's end).
        let mut leg = YuvImage::filled(2, 100, [80, 100, 100]).unwrap();
        paint(&mut leg, 70..100, [210, 127, 127]);
        assert!(points(&leg, &|_| None).is_empty());
        // A bright but grey run between a shadow and sunlit green: brighter
        // than the shadow only.
        let mut step = YuvImage::filled(2, 100, [40, 104, 104]).unwrap();
        paint(&mut step, 50..55, [120, 127, 127]);
        paint(&mut step, 55..100, [150, 100, 100]);
        assert!(points(&step, &|_| None).is_empty());
    }

    #[test]
    fn lone_points_are_dropped_and_points_along_a_line_kept() {
        let mut pts: Vec<(Pixel, u32)> = (0..5).map(|i| (Pixel::new(10.0 + 6.0 * f64::from(i), 20.0), i)).collect();
        pts.push((Pixel::new(100.0, 80.0), 9));
        // Two points of the same scanline do not support each other.
        pts.push((Pixel::new(200.0, 80.0), 10));
        pts.push((Pixel::new(200.0, 84.0), 10));
        let kept = supported(&pts, 9.0, 1);
        assert_eq!(kept.len(), 5, "{kept:?}");
        assert!(kept.iter().all(|p| p.v == 20.0));
        assert_eq!(supported(&pts, 9.0, 0).len(), 8);
    }

    #[test]
    fn edges_take_the_strongest_pixel_of_each_stretch() {
        let ys = [10, 10, 10, 30, 60, 80, 80, 80, 40, 10, 10];
        let mut out = Vec::new();
        edges(&ys, 1, 20, &mut out);
        let at = |e: &Vec<Edge>| e.iter().map(|e| (e.mid, e.rising)).collect::<Vec<_>>();
        // d = 0, 20, 50, 50, 20, 0, −40, −70, −30: the rise's plateau 3–4, the fall at 8.
        assert_eq!(at(&out), vec![(3.5, true), (8.0, false)]);
        // Reaching two pixels, the blurred rise is one edge.
        edges(&ys, 2, 40, &mut out);
        assert_eq!(at(&out), vec![(3.5, true), (7.5, false)]);
    }
}
