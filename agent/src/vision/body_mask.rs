//! The binary mask of the pixels that show the robot's own body (thesis
//! §4.1: the omni camera's mask leaves out the robot's reflection; on the
//! NAO the bottom camera sees the robot's chest and shoulders in its lowest
//! rows). Pixels under the mask are never scanned. The mask is the body's
//! upper edge per camera, a polyline across the image; every pixel at or
//! below it is body.

use crate::humanoid::body_model::CameraId;
use serde::{Deserialize, Serialize};

/// The body's upper edge per camera, `[u, v]` px, left to right; empty: none.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyMaskParams {
    pub top: Vec<[f64; 2]>,
    pub bottom: Vec<[f64; 2]>,
}

impl BodyMaskParams {
    pub fn validate(&self) -> Result<(), String> {
        for (name, edge) in [("top", &self.top), ("bottom", &self.bottom)] {
            if edge.iter().flatten().any(|c| !c.is_finite()) || edge.windows(2).any(|p| p[1][0] <= p[0][0]) {
                return Err(format!("body_mask.{name} must be finite points with u increasing"));
            }
        }
        Ok(())
    }

    pub fn edge(&self, camera: CameraId) -> &[[f64; 2]] {
        match camera {
            CameraId::Top => &self.top,
            CameraId::Bottom => &self.bottom,
        }
    }
}

/// Per image column, the first row of the body (the image height: none).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BodyMask {
    first_body_row: Vec<u32>,
}

impl BodyMask {
    /// The mask of `camera` for a `width × height` image.
    pub fn new(params: &BodyMaskParams, camera: CameraId, width: u32, height: u32) -> Self {
        let edge = params.edge(camera);
        let first_body_row = (0..width)
            .map(|u| {
                let x = f64::from(u) + 0.5;
                let v = match edge {
                    [] => f64::from(height),
                    [only] => only[1],
                    _ => {
                        let i = edge.windows(2).position(|p| x <= p[1][0]).unwrap_or(edge.len() - 2);
                        let (a, b) = (edge[i], edge[i + 1]);
                        let t = ((x - a[0]) / (b[0] - a[0])).clamp(0.0, 1.0);
                        a[1] + t * (b[1] - a[1])
                    }
                };
                v.ceil().clamp(0.0, f64::from(height)) as u32
            })
            .collect();
        Self { first_body_row }
    }

    /// Column `u`'s first body row (pixels above it are free).
    #[inline]
    pub fn first_body_row(&self, u: u32) -> u32 {
        self.first_body_row[u as usize]
    }

    /// Whether pixel (`u`, `v`) shows the body.
    pub fn is_body(&self, u: u32, v: u32) -> bool {
        v >= self.first_body_row(u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_edge_is_interpolated_and_an_empty_edge_masks_nothing() {
        let p = BodyMaskParams { top: vec![], bottom: vec![[0.0, 40.0], [100.0, 20.0], [200.0, 40.0]] };
        assert!(p.validate().is_ok());
        let m = BodyMask::new(&p, CameraId::Bottom, 200, 48);
        assert_eq!(m.first_body_row(99), 21);
        assert!(m.is_body(0, 40) && !m.is_body(0, 39));
        assert!(m.is_body(150, 31) && !m.is_body(150, 29));
        let top = BodyMask::new(&p, CameraId::Top, 200, 48);
        assert!((0..200).all(|u| top.first_body_row(u) == 48));
        let bad = BodyMaskParams { top: vec![[10.0, 1.0], [5.0, 2.0]], bottom: vec![] };
        assert!(bad.validate().is_err());
    }
}
