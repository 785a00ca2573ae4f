//! Draws a frame's detections over its image (NaoViewer's validation marks,
//! thesis §3.2.2.3): the scanlines faintly, the field boundary and the
//! horizon, the line and obstacle points, the ball's circle and the posts.
//! Style: `assets/vision/draw.toml`.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::humanoid::projection::Pixel;
use crate::vision::vision_pipeline::VisionResult;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrawStyle {
    pub scanline: [u8; 3],
    pub scanline_alpha: f64,
    pub field_boundary: [u8; 3],
    pub horizon: [u8; 3],
    pub line_point: [u8; 3],
    pub line_point_radius_px: u32,
    pub obstacle_point: [u8; 3],
    pub obstacle_point_radius_px: u32,
    pub ball: [u8; 3],
    pub post: [u8; 3],
    pub post_height_px: u32,
}

impl DrawStyle {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let s: Self = parse_toml(text, source_name)?;
        if !(0.0..=1.0).contains(&s.scanline_alpha) {
            return Err(invalid(source_name, "scanline_alpha must be in [0, 1]"));
        }
        Ok(s)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../assets/vision/draw.toml"), "assets/vision/draw.toml")
            .expect("the built-in draw style is valid")
    }
}

/// A packed RGB picture to draw on.
pub struct Canvas<'a> {
    pub rgb: &'a mut [u8],
    pub width: u32,
    pub height: u32,
}

impl Canvas<'_> {
    fn blend(&mut self, x: i64, y: i64, c: [u8; 3], alpha: f64) {
        if x < 0 || y < 0 || x >= i64::from(self.width) || y >= i64::from(self.height) {
            return;
        }
        let i = (y as usize * self.width as usize + x as usize) * 3;
        for (px, new) in self.rgb[i..i + 3].iter_mut().zip(c) {
            let old = f64::from(*px);
            *px = (old + (f64::from(new) - old) * alpha).round() as u8;
        }
    }

    fn segment(&mut self, a: Pixel, b: Pixel, c: [u8; 3], alpha: f64) {
        let n = (b.u - a.u).abs().max((b.v - a.v).abs()).ceil().max(1.0) as i64;
        for i in 0..=n {
            let t = i as f64 / n as f64;
            self.blend((a.u + (b.u - a.u) * t).floor() as i64, (a.v + (b.v - a.v) * t).floor() as i64, c, alpha);
        }
    }

    fn dot(&mut self, p: Pixel, r: u32, c: [u8; 3]) {
        let (x, y, r) = (p.u.floor() as i64, p.v.floor() as i64, i64::from(r));
        for dy in -r..=r {
            for dx in -r..=r {
                if dx * dx + dy * dy <= r * r {
                    self.blend(x + dx, y + dy, c, 1.0);
                }
            }
        }
    }

    fn circle(&mut self, centre: Pixel, r: f64, c: [u8; 3]) {
        let n = (r * 8.0).ceil().max(16.0) as usize;
        for i in 0..n {
            let a = i as f64 / n as f64 * std::f64::consts::TAU;
            self.blend((centre.u + r * a.cos()).floor() as i64, (centre.v + r * a.sin()).floor() as i64, c, 1.0);
        }
    }
}

/// Draws `result` over `canvas`.
pub fn draw_result(canvas: &mut Canvas<'_>, result: &VisionResult, style: &DrawStyle) {
    for s in &result.scanlines {
        canvas.segment(s.start, s.end, style.scanline, style.scanline_alpha);
    }
    for w in result.field_boundary.windows(2) {
        canvas.segment(w[0], w[1], style.field_boundary, 1.0);
    }
    if let Some([a, b]) = result.horizon {
        canvas.segment(a, b, style.horizon, 1.0);
    }
    for p in &result.frame.line_pixels {
        canvas.dot(*p, style.line_point_radius_px, style.line_point);
    }
    for p in &result.obstacle_pixels {
        let r = f64::from(style.obstacle_point_radius_px);
        canvas.segment(Pixel::new(p.u - r, p.v), Pixel::new(p.u + r, p.v), style.obstacle_point, 1.0);
        canvas.segment(Pixel::new(p.u, p.v - r), Pixel::new(p.u, p.v + r), style.obstacle_point, 1.0);
    }
    if let Some(b) = result.ball {
        canvas.circle(Pixel::new(b.u, b.v), b.radius, style.ball);
    }
    for p in &result.frame.posts {
        let top = Pixel::new(p.u, p.v - f64::from(style.post_height_px));
        for du in [-1.0, 0.0, 1.0] {
            canvas.segment(Pixel::new(p.u + du, p.v), Pixel::new(top.u + du, top.v), style.post, 1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::body_model::CameraId;
    use crate::humanoid::vision_frame::VisionFrame;
    use crate::vision::vision_pipeline::BallPixel;

    #[test]
    fn the_marks_land_where_the_detections_are() {
        let result = VisionResult {
            frame: VisionFrame {
                camera: CameraId::Top,
                capture_time: 0.0,
                line_pixels: vec![Pixel::new(10.5, 10.5)],
                ball: None,
                posts: vec![],
            },
            ball: Some(BallPixel { u: 30.0, v: 20.0, radius: 5.0 }),
            obstacle_pixels: vec![],
            field_boundary: vec![Pixel::new(0.0, 2.5), Pixel::new(40.0, 2.5)],
            horizon: None,
            scanlines: vec![],
        };
        let mut rgb = vec![0u8; 40 * 30 * 3];
        let style = DrawStyle::builtin();
        draw_result(&mut Canvas { rgb: &mut rgb, width: 40, height: 30 }, &result, &style);
        let at = |u: usize, v: usize| [rgb[(v * 40 + u) * 3], rgb[(v * 40 + u) * 3 + 1], rgb[(v * 40 + u) * 3 + 2]];
        assert_eq!(at(10, 10), style.line_point);
        assert_eq!(at(20, 2), style.field_boundary);
        assert_eq!(at(35, 20), style.ball);
        assert_eq!(at(30, 20), [0, 0, 0], "the circle is not filled");
    }
}
