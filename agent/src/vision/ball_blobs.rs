//! The ball by horizontal scanlines and blobs: thesis §4.3.3, Algorithm 1.
//! Every scanned row is read pixel by pixel; each run of more than two
//! ball-coloured pixels is kept; runs on neighbouring scanned rows that
//! overlap (within a small gap) are clustered into blobs; a blob is a ball
//! candidate when
//!
//! - its size is at least the minimum (200 px in the thesis; with the
//!   camera pose, a share of the ball's expected area at that pixel), and
//!   at most a maximum (a red wall is no ball);
//! - its solidity (its pixels over its convex hull's area) is at least 20 %;
//! - its width over its height lies in [0.75, 4];
//! - its colour gradient from top to bottom is ≤ 0 (light comes from above).
//!
//! Rows are scanned every `row_step` rows (2 by default: every second row,
//! every pixel in it), from a little above the field boundary down.

use crate::humanoid::projection::Pixel;
use crate::vision::classified_image::Classifier;
use crate::vision::colour_table::ColourClass;
use crate::vision::vision_pipeline::BallPixel;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallParams {
    /// Scan every this many rows.
    pub row_step: u32,
    /// Runs of more than this many ball pixels are kept (Algorithm 1: 2).
    pub min_run_exclusive_px: u32,
    /// Runs on neighbouring scanned rows join when they overlap within this gap, px.
    pub join_gap_px: u32,
    /// Scan from this far above the field boundary (a ball in the air), px.
    pub above_boundary_px: f64,
    /// Without the pose: the blob's least and most pixels (thesis: 200 least).
    pub min_size_px: f64,
    pub max_size_px: f64,
    /// With it: the least and most pixels as shares of the expected disc.
    pub min_size_of_expected: f64,
    pub max_size_of_expected: f64,
    pub min_solidity: f64,
    pub min_width_over_height: f64,
    pub max_width_over_height: f64,
    /// The largest mean-Y slope from top to bottom, Y per px (thesis: 0).
    pub max_gradient: f64,
    /// The ball's radius, m (SPL rules: 5 cm).
    pub ball_radius_m: f64,
}

impl BallParams {
    pub fn validate(&self) -> Result<(), String> {
        if self.row_step == 0 {
            return Err("ball.row_step must be at least 1".into());
        }
        if !(self.min_size_px <= self.max_size_px && self.min_size_of_expected <= self.max_size_of_expected) {
            return Err("ball: each minimum size must not exceed its maximum".into());
        }
        if !(self.min_width_over_height > 0.0 && self.min_width_over_height <= self.max_width_over_height) {
            return Err("ball: 0 < min_width_over_height ≤ max_width_over_height".into());
        }
        if !(0.0..=1.0).contains(&self.min_solidity)
            || self.ball_radius_m.is_nan()
            || self.ball_radius_m <= 0.0
            || !self.max_gradient.is_finite()
        {
            return Err("ball: min_solidity in [0, 1], ball_radius_m positive, max_gradient finite".into());
        }
        Ok(())
    }
}

/// One run of ball pixels on row `row`: columns `start..end`, with its Y sum.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Run {
    row: u32,
    start: u32,
    end: u32,
    y_sum: u32,
}

/// A cluster of runs and the figures Algorithm 1 checks.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BallBlob {
    /// Left, top, right, bottom (exclusive), px.
    pub bbox: [u32; 4],
    /// Pixels it stands for (each run counts `row_step` rows).
    pub size: f64,
    pub solidity: f64,
    pub width_over_height: f64,
    /// Mean Y's slope from top to bottom, per px.
    pub gradient: f64,
}

impl BallBlob {
    /// computeBallFromBlob: the bounding box's centre, radius half its larger side.
    pub fn ball(&self) -> BallPixel {
        let [l, t, r, b] = self.bbox.map(f64::from);
        BallPixel { u: (l + r) / 2.0, v: (t + b) / 2.0, radius: (r - l).max(b - t) / 2.0 }
    }
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Scratch buffers kept between frames.
#[derive(Clone, Debug, Default)]
pub struct BallScratch {
    runs: Vec<Run>,
    parent: Vec<usize>,
}

/// Lines 1–17: the runs of ball pixels on every scanned row from `first_row`
/// to the last row not under the body (`last_row`, exclusive).
fn runs(cls: &Classifier, first_row: u32, last_row: u32, p: &BallParams, out: &mut Vec<Run>) {
    out.clear();
    let w = cls.width() as usize;
    let data = cls.image.yuyv();
    let cells = cls.table.cells();
    let ball = ColourClass::Ball.bit();
    let index = |y: u8, u: u8, v: u8| ((usize::from(y >> 2) << 12) | (usize::from(u >> 2) << 6)) | usize::from(v >> 2);
    for row in (first_row..last_row).step_by(p.row_step as usize) {
        let bytes = &data[row as usize * w * 2..(row as usize + 1) * w * 2];
        // The run open at the current pixel: its start and Y sum.
        let mut open: Option<(u32, u32)> = None;
        let mut close = |open: &mut Option<(u32, u32)>, col: u32| {
            if let Some((start, y_sum)) = open.take()
                && col - start > p.min_run_exclusive_px
            {
                out.push(Run { row, start, end: col, y_sum });
            }
        };
        for (pair, q) in bytes.chunks_exact(4).enumerate() {
            for (k, y) in [q[0], q[2]].into_iter().enumerate() {
                let col = (pair * 2 + k) as u32;
                if cells[index(y, q[1], q[3])] & ball != 0 {
                    let run = open.get_or_insert((col, 0));
                    run.1 += u32::from(y);
                } else {
                    close(&mut open, col);
                }
            }
        }
        close(&mut open, w as u32);
    }
}

/// The convex hull's area of the runs' rectangles (each `step` rows tall).
fn hull_area(runs: &[Run], step: u32) -> f64 {
    let mut pts: Vec<(f64, f64)> = runs
        .iter()
        .flat_map(|r| {
            let (l, rr, t, b) = (f64::from(r.start), f64::from(r.end), f64::from(r.row), f64::from(r.row + step));
            [(l, t), (rr, t), (l, b), (rr, b)]
        })
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    pts.dedup();
    if pts.len() < 3 {
        return 0.0;
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let mut hull: Vec<(f64, f64)> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &(f64, f64)>> =
            if pass == 0 { Box::new(pts.iter()) } else { Box::new(pts.iter().rev()) };
        for &q in iter {
            while hull.len() >= start + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0 {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    let n = hull.len();
    (0..n).map(|i| hull[i].0 * hull[(i + 1) % n].1 - hull[(i + 1) % n].0 * hull[i].1).sum::<f64>().abs() / 2.0
}

/// Line 18: estimateBlobs, then the figures of each blob.
fn blobs(scratch: &mut BallScratch, p: &BallParams) -> Vec<BallBlob> {
    let runs = &scratch.runs;
    let parent = &mut scratch.parent;
    parent.clear();
    parent.extend(0..runs.len());
    // Runs come row by row: compare each with the previous scanned row's.
    let (mut prev_start, mut cur_start) = (0, 0);
    for i in 0..runs.len() {
        if i > 0 && runs[i].row != runs[i - 1].row {
            prev_start = if runs[i - 1].row + p.row_step == runs[i].row { cur_start } else { i };
            cur_start = i;
        }
        for j in prev_start..cur_start {
            let (a, b) = (runs[j], runs[i]);
            if a.start <= b.end + p.join_gap_px && b.start <= a.end + p.join_gap_px {
                let (ra, rb) = (find(parent, j), find(parent, i));
                parent[ra.max(rb)] = ra.min(rb);
            }
        }
    }
    let mut groups: Vec<(usize, Vec<Run>)> = Vec::new();
    for (i, run) in runs.iter().enumerate() {
        let root = find(parent, i);
        match groups.iter_mut().find(|(r, _)| *r == root) {
            Some((_, g)) => g.push(*run),
            None => groups.push((root, vec![*run])),
        }
    }
    let step = p.row_step;
    groups
        .into_iter()
        .map(|(_, g)| {
            let l = g.iter().map(|r| r.start).min().unwrap_or(0);
            let r = g.iter().map(|r| r.end).max().unwrap_or(0);
            let t = g.iter().map(|r| r.row).min().unwrap_or(0);
            let b = g.iter().map(|r| r.row + step).max().unwrap_or(0);
            let size: f64 = g.iter().map(|r| f64::from((r.end - r.start) * step)).sum();
            let hull = hull_area(&g, step);
            // Least squares of each run's mean Y on its row, weighted by length.
            let (mut sw, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for run in &g {
                let n = f64::from(run.end - run.start);
                let (x, y) = (f64::from(run.row), f64::from(run.y_sum) / n);
                sw += n;
                sx += n * x;
                sy += n * y;
                sxx += n * x * x;
                sxy += n * x * y;
            }
            let var = sw * sxx - sx * sx;
            let gradient = if var > 0.0 { (sw * sxy - sx * sy) / var } else { 0.0 };
            BallBlob {
                bbox: [l, t, r, b],
                size,
                solidity: if hull > 0.0 { size / hull } else { 0.0 },
                width_over_height: f64::from(r - l) / f64::from(b - t),
                gradient,
            }
        })
        .collect()
}

/// The ball candidates (lines 19–26), largest first. `expected_radius`
/// gives the ball's radius in px where its bottom would touch the ground,
/// when the camera pose is known.
pub fn ball_candidates(
    cls: &Classifier,
    first_row: u32,
    last_row: u32,
    expected_radius: &dyn Fn(Pixel) -> Option<f64>,
    p: &BallParams,
    scratch: &mut BallScratch,
) -> Vec<(BallBlob, BallPixel)> {
    runs(cls, first_row, last_row, p, &mut scratch.runs);
    let mut found: Vec<(BallBlob, BallPixel)> = blobs(scratch, p)
        .into_iter()
        .filter(|b| {
            let ball = b.ball();
            let (min, max) = match expected_radius(Pixel::new(ball.u, ball.v + ball.radius)) {
                Some(r) => {
                    let disc = std::f64::consts::PI * r * r;
                    (p.min_size_of_expected * disc, p.max_size_of_expected * disc)
                }
                None => (p.min_size_px, p.max_size_px),
            };
            (min..=max).contains(&b.size)
                && b.solidity >= p.min_solidity
                && (p.min_width_over_height..=p.max_width_over_height).contains(&b.width_over_height)
                && b.gradient <= p.max_gradient
        })
        .map(|b| {
            let ball = b.ball();
            (b, ball)
        })
        .collect();
    found.sort_by(|a, b| b.0.size.total_cmp(&a.0.size));
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vision::colour_table::ColourTable;
    use crate::vision::yuv_image::YuvImage;

    fn params() -> BallParams {
        crate::vision::vision_pipeline::VisionParams::builtin().ball
    }

    /// A green image with an orange disc, brighter at its top.
    fn disc(cu: f64, cv: f64, r: f64, lit_from_below: bool) -> (YuvImage, ColourTable) {
        let mut img = YuvImage::filled(160, 120, [80, 100, 100]).unwrap();
        for v in 0..120 {
            for u in 0..160 {
                let (du, dv) = (f64::from(u) + 0.5 - cu, f64::from(v) + 0.5 - cv);
                if du.hypot(dv) <= r {
                    let shade = if lit_from_below { dv } else { -dv };
                    img.set_yuv(u, v, [(150.0 + shade * 2.0) as u8, 90, 200]);
                }
            }
        }
        let mut t = ColourTable::empty();
        for y in (60..255).step_by(4) {
            t.set([y, 90, 200], ColourClass::Ball, true);
        }
        (img, t)
    }

    #[test]
    fn an_orange_disc_lit_from_above_is_the_ball() {
        let (img, t) = disc(80.0, 60.0, 12.0, false);
        let mut s = BallScratch::default();
        let found = ball_candidates(&Classifier::new(&img, &t), 0, 120, &|_| None, &params(), &mut s);
        assert_eq!(found.len(), 1, "{found:?}");
        let (blob, ball) = &found[0];
        assert!((ball.u - 80.0).abs() <= 1.5 && (ball.v - 60.0).abs() <= 1.5, "{ball:?}");
        assert!((ball.radius - 12.0).abs() <= 1.5, "{ball:?}");
        assert!(blob.solidity > 0.8 && blob.gradient < 0.0, "{blob:?}");
        // Expected much larger where the pose is known: too small.
        assert!(ball_candidates(&Classifier::new(&img, &t), 0, 120, &|_| Some(60.0), &params(), &mut s).is_empty());
        assert_eq!(ball_candidates(&Classifier::new(&img, &t), 0, 120, &|_| Some(12.0), &params(), &mut s).len(), 1);
    }

    #[test]
    fn lit_from_below_small_or_thin_blobs_are_no_ball() {
        let mut s = BallScratch::default();
        let (img, t) = disc(80.0, 60.0, 12.0, true);
        assert!(ball_candidates(&Classifier::new(&img, &t), 0, 120, &|_| None, &params(), &mut s).is_empty());
        let (img, t) = disc(80.0, 60.0, 5.0, false);
        assert!(ball_candidates(&Classifier::new(&img, &t), 0, 120, &|_| None, &params(), &mut s).is_empty());
        // A thin horizontal bar: too wide for its height.
        let mut bar = YuvImage::filled(160, 120, [80, 100, 100]).unwrap();
        for v in 50..58 {
            for u in 10..150 {
                bar.set_yuv(u, v, [150 - (v - 50) as u8, 90, 200]);
            }
        }
        assert!(ball_candidates(&Classifier::new(&bar, &t), 0, 120, &|_| None, &params(), &mut s).is_empty());
    }

    #[test]
    fn the_hull_of_a_rectangle_is_its_area() {
        let runs = [Run { row: 0, start: 0, end: 10, y_sum: 0 }, Run { row: 2, start: 0, end: 10, y_sum: 0 }];
        assert!((hull_area(&runs, 2) - 40.0).abs() < 1e-9);
    }
}
