//! Ball position from a frontal-camera blob (thesis §4.3.3.3).
//!
//! The distance along the camera axis comes from the blob's width in pixels
//! by a fitted 3rd-degree polynomial, completed by a straight line for the
//! wide blobs of near balls, where the cubic turns (Fig. 4.22b: the thesis
//! splits at a width of 100 px on its 1296 px sensor). The coefficients are
//! fitted from captures ([`touchline_sim::scenarios::frontal_camera_fit`]), not from the
//! datasheet, whose pinhole relation (eq. 4.7) the real camera does not
//! follow. The lateral and vertical offsets then follow from the pixel's
//! offset from the image centre and the pixel size at that distance
//! (eqs. 4.4–4.5). Thesis frames: its YY (ahead) is our robot x, its XX (to
//! the right) is our −y; the camera sits `forward_offset` ahead of the
//! robot's centre.

use crate::frames::{Point3, Robot};
use crate::math::polynomial_fit::eval_polynomial;
use crate::messages::FrontalBlob;
use serde::{Deserialize, Serialize};

/// The agent's knowledge of its frontal camera: datasheet geometry and the
/// calibrated width→distance relation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrontalCameraParams {
    pub image_width_px: f64,
    pub image_height_px: f64,
    /// Datasheet horizontal opening angle, rad.
    pub horizontal_fov: f64,
    /// Focal point ahead of the robot's centre and above the ground, m.
    pub forward_offset: f64,
    pub mount_height: f64,
    /// Blobs wider than this are near balls: the linear part applies, px.
    pub split_width_px: f64,
    /// Distance (m) from width w (px) up to the split: c0 + c1·w + c2·w² + c3·w³.
    pub cubic: [f64; 4],
    /// Beyond the split: a0 + a1·w.
    pub linear: [f64; 2],
    /// The calibrated range of widths; blobs outside it are not trusted, px.
    pub min_width_px: f64,
    pub max_width_px: f64,
}

/// Distance of a blob of `width` px along the camera axis, m.
pub fn distance_from_width(params: &FrontalCameraParams, width: f64) -> Option<f64> {
    if !(params.min_width_px..=params.max_width_px).contains(&width) {
        return None;
    }
    let d = if width <= params.split_width_px {
        eval_polynomial(&params.cubic, width)
    } else {
        eval_polynomial(&params.linear, width)
    };
    (d > 0.0).then_some(d)
}

/// The ball's centre relative to the robot from one blob.
pub fn ball_from_blob(params: &FrontalCameraParams, blob: &FrontalBlob) -> Option<Point3<Robot>> {
    let depth = distance_from_width(params, blob.width as f64)?;
    // Eq. 4.4–4.5: the width of the view at this distance over the image's width.
    let pixel_size = 2.0 * depth * (params.horizontal_fov / 2.0).tan() / params.image_width_px;
    let right = (blob.u as f64 - params.image_width_px / 2.0) * pixel_size;
    let up = (params.image_height_px / 2.0 - blob.v as f64) * pixel_size;
    Some(Point3::new(depth + params.forward_offset, -right, params.mount_height + up))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::tests::agent_params;

    fn params() -> FrontalCameraParams {
        agent_params().airborne.frontal_camera
    }

    #[test]
    fn the_cubic_serves_narrow_blobs_and_the_line_wide_ones() {
        let mut p = params();
        let split = p.split_width_px;
        // Make the two parts disagree so that each side's source shows.
        p.cubic = [10.0, 0.0, 0.0, 0.0];
        p.linear = [1.0, 0.0];
        assert_eq!(distance_from_width(&p, split), Some(10.0));
        assert_eq!(distance_from_width(&p, split - 5.0), Some(10.0));
        assert_eq!(distance_from_width(&p, split + 0.5), Some(1.0));
        assert_eq!(distance_from_width(&p, p.min_width_px - 1.0), None);
        assert_eq!(distance_from_width(&p, p.max_width_px + 1.0), None);
    }

    #[test]
    fn the_shipped_relation_falls_with_width_and_meets_at_the_split() {
        let p = params();
        let mut last = f64::INFINITY;
        let mut w = p.min_width_px;
        while w <= p.max_width_px {
            let d = distance_from_width(&p, w).unwrap();
            let crossed_split = w > p.split_width_px && w - 0.5 <= p.split_width_px;
            assert!(crossed_split || d < last + 1e-9, "not decreasing at {w} px: {d} after {last}");
            last = d;
            w += 0.5;
        }
        let cubic = eval_polynomial(&p.cubic, p.split_width_px);
        let line = eval_polynomial(&p.linear, p.split_width_px);
        assert!((cubic - line).abs() < 0.15, "parts meet badly: {cubic} vs {line}");
    }

    #[test]
    fn offsets_from_the_image_centre_give_side_and_height() {
        let p = params();
        let centre =
            FrontalBlob { u: (p.image_width_px / 2.0) as f32, v: (p.image_height_px / 2.0) as f32, width: 30.0 };
        let ahead = ball_from_blob(&p, &centre).unwrap();
        assert!(ahead.y.abs() < 1e-9 && (ahead.z - p.mount_height).abs() < 1e-9);
        assert!((ahead.x - p.forward_offset - distance_from_width(&p, 30.0).unwrap()).abs() < 1e-9);
        let up_left = FrontalBlob { u: centre.u - 100.0, v: centre.v - 50.0, ..centre };
        let q = ball_from_blob(&p, &up_left).unwrap();
        assert!(q.y > 0.0 && q.z > p.mount_height);
        assert!((q.x - ahead.x).abs() < 1e-9);
    }
}
