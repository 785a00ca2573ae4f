//! The scanlines of the perspective camera (thesis §4.1: the transitions
//! and clusters are searched only along scanlines, never over the whole
//! image; the omni camera's are radial, a perspective camera's are
//! straight). Vertical scanlines run from the field boundary down to the
//! body mask, every so many columns; horizontal ones run across the field
//! below the boundary every so many rows, so that lines running up the
//! image, which a vertical scanline only grazes, are crossed too.

use crate::vision::body_mask::BodyMask;
use crate::vision::field_boundary::FieldBoundary;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScanlineParams {
    /// Vertical scanlines, px apart.
    pub vertical_spacing_px: u32,
    /// Horizontal scanlines, px apart.
    pub horizontal_spacing_px: u32,
    /// Scanning starts this far below the boundary (its edge pixels are mixed).
    pub below_boundary_px: f64,
    /// Spans shorter than this are not scanned, px.
    pub min_length_px: u32,
}

impl ScanlineParams {
    pub fn validate(&self) -> Result<(), String> {
        if self.vertical_spacing_px == 0 || self.horizontal_spacing_px == 0 {
            return Err("scanlines: the spacings must be at least 1 px".into());
        }
        if !self.below_boundary_px.is_finite() {
            return Err("scanlines: below_boundary_px must be finite".into());
        }
        Ok(())
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Direction {
    /// Down a column.
    Vertical,
    /// Along a row, left to right.
    Horizontal,
}

/// One scanline: pixels `from..to` of column (vertical) or row (horizontal) `at`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Scanline {
    pub direction: Direction,
    pub at: u32,
    pub from: u32,
    pub to: u32,
}

impl Scanline {
    pub fn len(&self) -> u32 {
        self.to - self.from
    }

    pub fn is_empty(&self) -> bool {
        self.to <= self.from
    }

    /// The `i`-th pixel of the line, (u, v).
    #[inline]
    pub fn pixel(&self, i: u32) -> (u32, u32) {
        match self.direction {
            Direction::Vertical => (self.at, self.from + i),
            Direction::Horizontal => (self.from + i, self.at),
        }
    }
}

/// Per column, the rows a scan may read: `top[u]..bottom[u]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScanArea {
    pub top: Vec<u32>,
    pub bottom: Vec<u32>,
}

impl ScanArea {
    /// Below the boundary (by `below_boundary_px`) and above the body.
    pub fn new(boundary: &FieldBoundary, mask: &BodyMask, width: u32, p: &ScanlineParams) -> Self {
        let bottom: Vec<u32> = (0..width).map(|u| mask.first_body_row(u)).collect();
        let top = (0..width)
            .map(|u| {
                let v = (boundary.v_at(f64::from(u) + 0.5) + p.below_boundary_px).ceil().max(0.0);
                (v as u32).min(bottom[u as usize])
            })
            .collect();
        Self { top, bottom }
    }

    pub fn contains(&self, u: u32, v: u32) -> bool {
        (self.top[u as usize]..self.bottom[u as usize]).contains(&v)
    }
}

/// The scanlines over `area`.
pub fn make_scanlines(area: &ScanArea, height: u32, p: &ScanlineParams) -> Vec<Scanline> {
    let width = area.top.len() as u32;
    let mut lines = Vec::new();
    for u in (p.vertical_spacing_px / 2..width).step_by(p.vertical_spacing_px as usize) {
        let (from, to) = (area.top[u as usize], area.bottom[u as usize]);
        if to >= from + p.min_length_px.max(1) {
            lines.push(Scanline { direction: Direction::Vertical, at: u, from, to });
        }
    }
    let first_row = area.top.iter().copied().min().unwrap_or(height);
    let offset = p.horizontal_spacing_px / 2;
    for v in (first_row + offset..height).step_by(p.horizontal_spacing_px as usize) {
        let mut u = 0;
        while u < width {
            if !area.contains(u, v) {
                u += 1;
                continue;
            }
            let from = u;
            while u < width && area.contains(u, v) {
                u += 1;
            }
            if u >= from + p.min_length_px.max(1) {
                lines.push(Scanline { direction: Direction::Horizontal, at: v, from, to: u });
            }
        }
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::body_model::CameraId;
    use crate::humanoid::projection::Pixel;
    use crate::vision::body_mask::BodyMaskParams;

    #[test]
    fn scanlines_cover_the_field_below_the_boundary_and_above_the_body() {
        let boundary = FieldBoundary {
            points: vec![Pixel::new(0.0, 40.0), Pixel::new(100.0, 20.0)],
            reach_px: 4.0,
            image_height: 80.0,
        };
        let body = BodyMaskParams { top: vec![], bottom: vec![[0.0, 70.0], [100.0, 70.0]] };
        let mask = BodyMask::new(&body, CameraId::Bottom, 100, 80);
        let p = ScanlineParams {
            vertical_spacing_px: 10,
            horizontal_spacing_px: 10,
            below_boundary_px: 2.0,
            min_length_px: 4,
        };
        let area = ScanArea::new(&boundary, &mask, 100, &p);
        let lines = make_scanlines(&area, 80, &p);
        let vertical: Vec<_> = lines.iter().filter(|l| l.direction == Direction::Vertical).collect();
        assert_eq!(vertical.len(), 10);
        for l in &vertical {
            let b = boundary.v_at(f64::from(l.at) + 0.5);
            assert!(f64::from(l.from) >= b + 2.0 && f64::from(l.from) < b + 3.0 && l.to == 70, "{l:?}");
        }
        let rows: Vec<_> = lines.iter().filter(|l| l.direction == Direction::Horizontal).collect();
        assert!(!rows.is_empty());
        for l in &rows {
            assert!(l.at < 70);
            for i in 0..l.len() {
                let (u, v) = l.pixel(i);
                assert!(area.contains(u, v), "{l:?} pixel {i}");
            }
            // Each row's span starts where the boundary (plus the margin) is above it.
            assert!(l.from == 0 || !area.contains(l.from - 1, l.at));
        }
    }
}
