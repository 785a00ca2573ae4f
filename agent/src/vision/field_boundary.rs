//! The field's upper boundary in the image (thesis §4.1: only the pixels
//! that can hold objects of interest are processed; on the perspective
//! camera that is the green field below its upper border, and never above
//! the horizon the camera pose gives, [`Projector::horizon`]).
//!
//! On vertical scanlines from the top (or the horizon) down, the first
//! green sample followed by mostly green ones is the field's top in that
//! column (dark backgrounds hold green specks, never mostly green). Those
//! points, less isolated spikes (green things above the field), are fitted
//! by their upper convex hull: the field is a convex polygon on the ground,
//! so its image is convex, and robots standing in front of the border only
//! push points down, below the hull.
//!
//! [`Projector::horizon`]: crate::humanoid::projection::Projector::horizon

use crate::humanoid::projection::Pixel;
use crate::vision::body_mask::BodyMask;
use crate::vision::classified_image::Classifier;
use crate::vision::colour_table::ColourClass;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldBoundaryParams {
    /// Columns scanned, px apart.
    pub column_spacing_px: u32,
    /// Rows sampled on a column, px apart.
    pub sample_step_px: u32,
    /// The field's top is the first green sample from which at least
    /// `min_green_share` of the next `window_samples` samples are green.
    pub window_samples: u32,
    pub min_green_share: f64,
    /// A point this far above the median of its neighbours is no border.
    pub spike_px: f64,
    /// How many neighbours on each side that median takes.
    pub spike_window: usize,
}

impl FieldBoundaryParams {
    pub fn validate(&self) -> Result<(), String> {
        if self.column_spacing_px == 0 || self.sample_step_px == 0 || self.window_samples == 0 {
            return Err("field_boundary: spacing, step and window_samples must be at least 1".into());
        }
        if !(self.min_green_share > 0.0 && self.min_green_share <= 1.0) {
            return Err("field_boundary: min_green_share must be in (0, 1]".into());
        }
        if !(self.spike_px.is_finite() && self.spike_px > 0.0) || self.spike_window == 0 {
            return Err("field_boundary: spike_px must be positive and spike_window at least 1".into());
        }
        Ok(())
    }
}

/// The horizon as a function of `u`: the row of the line through its two points.
pub fn horizon_v(horizon: &[Pixel; 2], u: f64) -> f64 {
    let [a, b] = horizon;
    if (b.u - a.u).abs() < f64::EPSILON { a.v } else { a.v + (b.v - a.v) * (u - a.u) / (b.u - a.u) }
}

/// The boundary: a polyline left to right (empty: no field in sight).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FieldBoundary {
    pub points: Vec<Pixel>,
    /// Columns beyond the polyline's ends this close still take its end rows.
    pub reach_px: f64,
    pub image_height: f64,
}

impl FieldBoundary {
    /// The boundary's row at column `u` (the image height where there is no field).
    pub fn v_at(&self, u: f64) -> f64 {
        let (Some(first), Some(last)) = (self.points.first(), self.points.last()) else {
            return self.image_height;
        };
        if u < first.u {
            return if first.u - u <= self.reach_px { first.v } else { self.image_height };
        }
        if u >= last.u {
            return if u - last.u <= self.reach_px { last.v } else { self.image_height };
        }
        let i = self.points.partition_point(|p| p.u <= u).max(1) - 1;
        let (a, b) = (self.points[i], self.points[i + 1]);
        a.v + (b.v - a.v) * (u - a.u) / (b.u - a.u)
    }
}

/// The top of the field in each scanned column, px (none where no field).
fn column_tops(cls: &Classifier, mask: &BodyMask, horizon: Option<&[Pixel; 2]>, p: &FieldBoundaryParams) -> Vec<Pixel> {
    let (w, h) = (cls.width(), cls.height());
    let mut tops = Vec::new();
    for u in (p.column_spacing_px / 2..w).step_by(p.column_spacing_px as usize) {
        let uc = f64::from(u) + 0.5;
        let start = horizon.map_or(0.0, |hz| horizon_v(hz, uc).max(0.0));
        if start >= f64::from(h) {
            continue;
        }
        let end = mask.first_body_row(u);
        let rows: Vec<u32> = (start as u32..end).step_by(p.sample_step_px as usize).collect();
        let window = p.window_samples as usize;
        let need = (p.min_green_share * window as f64).ceil() as usize;
        // Green flags as far as they are needed, and the window's count.
        let mut green: Vec<bool> = Vec::with_capacity(rows.len());
        let mut count = 0;
        for (i, &v) in rows.iter().enumerate() {
            let g = cls.is(u, v, ColourClass::Field);
            green.push(g);
            count += usize::from(g);
            if i >= window {
                count -= usize::from(green[i - window]);
            }
            // The window is rows[i + 1 − window ..= i]; near the bottom a short one.
            let first = (i + 1).saturating_sub(window);
            let full = i + 1 >= window || i + 1 == rows.len();
            if full && green[first] && count >= need.min(i + 1 - first) {
                tops.push(Pixel::new(uc, f64::from(rows[first])));
                break;
            }
        }
    }
    tops
}

/// Drops points far above the median of their neighbours.
fn without_spikes(tops: &[Pixel], p: &FieldBoundaryParams) -> Vec<Pixel> {
    let k = p.spike_window;
    (0..tops.len())
        .filter(|&i| {
            let mut near: Vec<f64> =
                (i.saturating_sub(k)..(i + k + 1).min(tops.len())).filter(|&j| j != i).map(|j| tops[j].v).collect();
            if near.is_empty() {
                return true;
            }
            near.sort_by(f64::total_cmp);
            tops[i].v >= near[near.len() / 2] - p.spike_px
        })
        .map(|i| tops[i])
        .collect()
}

/// The upper convex hull (smallest `v`) of points sorted by `u`.
pub fn upper_hull(points: &[Pixel]) -> Vec<Pixel> {
    let mut hull: Vec<Pixel> = Vec::with_capacity(points.len());
    for &c in points {
        while hull.len() >= 2 {
            let (a, b) = (hull[hull.len() - 2], hull[hull.len() - 1]);
            let cross = (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
            // b on or below the segment a–c: not on the upper hull.
            if cross <= 0.0 {
                hull.pop();
            } else {
                break;
            }
        }
        hull.push(c);
    }
    hull
}

/// Finds the boundary in the image seen through `cls`.
pub fn find_field_boundary(
    cls: &Classifier,
    mask: &BodyMask,
    horizon: Option<&[Pixel; 2]>,
    p: &FieldBoundaryParams,
) -> FieldBoundary {
    let tops = column_tops(cls, mask, horizon, p);
    let kept = without_spikes(&tops, p);
    FieldBoundary {
        points: upper_hull(&kept),
        reach_px: f64::from(p.column_spacing_px),
        image_height: f64::from(cls.height()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::body_model::CameraId;
    use crate::vision::body_mask::BodyMaskParams;
    use crate::vision::colour_table::ColourTable;
    use crate::vision::yuv_image::YuvImage;

    const GREEN: [u8; 3] = [90, 100, 100];
    const SKY: [u8; 3] = [200, 128, 128];

    fn params() -> FieldBoundaryParams {
        FieldBoundaryParams {
            column_spacing_px: 8,
            sample_step_px: 2,
            window_samples: 6,
            min_green_share: 0.8,
            spike_px: 15.0,
            spike_window: 2,
        }
    }

    #[test]
    fn the_border_is_the_upper_hull_of_the_green_tops_without_spikes_and_robots() {
        let (w, h) = (160, 120);
        let mut img = YuvImage::filled(w, h, SKY).unwrap();
        for u in 0..w {
            // The border rises from row 60 on the left to row 40 on the right.
            let top = 60 - u * 20 / w;
            for v in top..h {
                img.set_yuv(u, v, GREEN);
            }
        }
        // A robot in front of the border (not green) and a green jersey above it.
        for u in 40..60 {
            for v in 40..80 {
                img.set_yuv(u, v, SKY);
            }
        }
        for u in 100..108 {
            for v in 5..20 {
                img.set_yuv(u, v, GREEN);
            }
        }
        let mut t = ColourTable::empty();
        t.paint(GREEN, ColourClass::Field, 0, true);
        let mask = BodyMask::new(&BodyMaskParams::default(), CameraId::Top, w, h);
        let b = find_field_boundary(&Classifier::new(&img, &t), &mask, None, &params());
        for u in [4.0, 50.0, 104.0, 150.0] {
            let want = 60.0 - u * 20.0 / 160.0;
            assert!((b.v_at(u) - want).abs() <= 3.0, "at u = {u}: {} vs {want}", b.v_at(u));
        }
        // With a horizon below the jersey the scan starts under it anyway.
        let hz = [Pixel::new(0.0, 30.0), Pixel::new(160.0, 30.0)];
        let b2 = find_field_boundary(&Classifier::new(&img, &t), &mask, Some(&hz), &params());
        assert!((b2.v_at(104.0) - (60.0 - 104.0 * 20.0 / 160.0)).abs() <= 3.0);
    }

    #[test]
    fn no_green_no_boundary() {
        let img = YuvImage::filled(64, 48, SKY).unwrap();
        let mut t = ColourTable::empty();
        t.paint(GREEN, ColourClass::Field, 0, true);
        let mask = BodyMask::new(&BodyMaskParams::default(), CameraId::Top, 64, 48);
        let b = find_field_boundary(&Classifier::new(&img, &t), &mask, None, &params());
        assert!(b.points.is_empty());
        assert_eq!(b.v_at(10.0), 48.0);
    }
}
