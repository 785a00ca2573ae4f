//! Obstacle points from green → non-green transitions (thesis §4.1:
//! "points over the robots are detected by searching for green→black
//! transitions"; SPL robots are white and grey, so any long enough run that
//! is neither green nor line-white counts). Down each vertical scanline
//! from the field boundary, a run of non-green pixels that ends on green
//! is an obstacle when it is long enough; its lowest pixel is the
//! obstacle's foot, where it stands on the field. A run that starts at the
//! boundary (the obstacle rises above the field's border, which the
//! boundary's hull passes over) may be of any colour, a white robot
//! included; one with green above it must not be mostly line-white, which
//! a line crossed along its length would be.

use crate::humanoid::projection::Pixel;
use crate::vision::classified_image::Classifier;
use crate::vision::colour_table::ColourClass;
use crate::vision::scanlines::{Direction, Scanline};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleParams {
    /// The shortest obstacle run, px.
    pub min_run_px: u32,
    /// Green pixels in a row that end a run.
    pub green_after_px: u32,
    /// A run with green above it may have at most this share of line-white.
    pub max_line_share: f64,
    /// A run from the scanline's start rises above the boundary only when
    /// the scanline starts at least this far down the image (at the image's
    /// top edge nothing is known above it).
    pub min_boundary_row_px: u32,
}

impl ObstacleParams {
    pub fn validate(&self) -> Result<(), String> {
        if self.min_run_px == 0 || self.green_after_px == 0 || !(0.0..=1.0).contains(&self.max_line_share) {
            return Err("obstacles: min_run_px and green_after_px must be at least 1, max_line_share in [0, 1]".into());
        }
        Ok(())
    }
}

/// An obstacle seen on one vertical scanline: from its top to its foot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObstacleRun {
    pub foot: Pixel,
    /// The run's first row, px.
    pub top_v: f64,
    /// Whether it starts at the scanline's start: it rises above the boundary.
    pub from_boundary: bool,
}

/// Appends the obstacles on a vertical `line` to `out`.
pub fn obstacle_points(cls: &Classifier, line: &Scanline, p: &ObstacleParams, out: &mut Vec<ObstacleRun>) {
    if line.direction != Direction::Vertical {
        return;
    }
    let u = line.at;
    let (mut run_start, mut line_px, mut green) = (Some(0u32), 0u32, 0u32);
    for i in 0..line.len() {
        let (_, v) = line.pixel(i);
        let c = cls.classes(u, v);
        if c.has(ColourClass::Field) {
            green += 1;
            if green == p.green_after_px
                && let Some(start) = run_start
            {
                // The run ended where this green began.
                let end = i + 1 - p.green_after_px;
                let len = end - start;
                let at_boundary = start == 0 && line.from >= p.min_boundary_row_px;
                if len >= p.min_run_px && (at_boundary || f64::from(line_px) <= p.max_line_share * f64::from(len)) {
                    out.push(ObstacleRun {
                        foot: Pixel::new(f64::from(u) + 0.5, f64::from(line.from + end) - 0.5),
                        top_v: f64::from(line.from + start),
                        from_boundary: at_boundary,
                    });
                }
                run_start = None;
            }
        } else {
            if green >= p.green_after_px || run_start.is_none() {
                run_start = Some(i);
                line_px = 0;
            }
            green = 0;
            if c.has(ColourClass::Line) {
                line_px += 1;
            }
        }
    }
}

/// Whether `p` lies on an obstacle that rises above the boundary, seen on
/// a vertical scanline at most `reach_px` to its side (a robot's leg
/// crossed by a horizontal scanline is no line). `runs` must be sorted by
/// their feet's `u`.
pub fn on_obstacle(runs: &[ObstacleRun], p: Pixel, reach_px: f64) -> bool {
    let first = runs.partition_point(|r| r.foot.u < p.u - reach_px);
    runs[first..]
        .iter()
        .take_while(|r| r.foot.u <= p.u + reach_px)
        .any(|r| r.from_boundary && (r.top_v..=r.foot.v).contains(&p.v))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vision::colour_table::ColourTable;
    use crate::vision::yuv_image::YuvImage;

    const GREEN: [u8; 3] = [80, 100, 100];
    const WHITE: [u8; 3] = [210, 128, 128];
    const DARK: [u8; 3] = [20, 128, 128];

    fn feet(img: &YuvImage) -> Vec<ObstacleRun> {
        let mut t = ColourTable::empty();
        t.paint(GREEN, ColourClass::Field, 0, true);
        t.paint(WHITE, ColourClass::Line, 0, true);
        let p = ObstacleParams { min_run_px: 10, green_after_px: 3, max_line_share: 0.5, min_boundary_row_px: 0 };
        let line = Scanline { direction: Direction::Vertical, at: 0, from: 0, to: img.height() };
        let mut out = Vec::new();
        obstacle_points(&Classifier::new(img, &t), &line, &p, &mut out);
        out
    }

    fn column(rows: &[(std::ops::Range<u32>, [u8; 3])]) -> YuvImage {
        let mut img = YuvImage::filled(2, 100, GREEN).unwrap();
        for (r, c) in rows {
            for v in r.clone() {
                img.set_yuv(0, v, *c);
            }
        }
        img
    }

    #[test]
    fn a_dark_robot_gives_its_foot_and_a_line_or_a_speck_none() {
        let robot = column(&[(0..60, DARK)]);
        let f = feet(&robot);
        assert_eq!(f.len(), 1, "{f:?}");
        assert!((f[0].foot.v - 59.5).abs() < 1e-9 && f[0].top_v == 0.0 && f[0].from_boundary, "{f:?}");
        assert!(on_obstacle(&f, Pixel::new(3.0, 40.0), 4.0));
        assert!(!on_obstacle(&f, Pixel::new(3.0, 70.0), 4.0) && !on_obstacle(&f, Pixel::new(9.0, 40.0), 4.0));
        // A white robot rising from the boundary counts; a long white run
        // with green above it is a line seen along its length.
        assert_eq!(feet(&column(&[(0..40, WHITE)])).len(), 1);
        assert!(feet(&column(&[(30..60, WHITE)])).is_empty());
        assert!(feet(&column(&[(30..35, DARK)])).is_empty());
        let mut t = ColourTable::empty();
        t.paint(WHITE, ColourClass::Line, 0, true);
        let p = ObstacleParams { min_run_px: 10, green_after_px: 3, max_line_share: 0.5, min_boundary_row_px: 5 };
        let mut top = Vec::new();
        let img = column(&[(0..40, WHITE)]);
        let l = Scanline { direction: Direction::Vertical, at: 0, from: 0, to: 100 };
        obstacle_points(&Classifier::new(&img, &t), &l, &p, &mut top);
        assert!(top.is_empty(), "white from the image's top edge, with green after: a line, not known to rise");
        let inside = feet(&column(&[(30..60, DARK)]));
        assert!(inside.len() == 1 && !inside[0].from_boundary && !on_obstacle(&inside, Pixel::new(0.5, 40.0), 4.0));
        // A run to the scan's end stands on nothing seen.
        assert!(feet(&column(&[(80..100, DARK)])).is_empty());
    }
}
