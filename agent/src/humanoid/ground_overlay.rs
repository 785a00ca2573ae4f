//! The camera calibration tool's overlay (thesis §5.2.1.2, Fig. 5.8): a grid
//! of lines on the ground, of a given cell size and offset, drawn on the
//! image through the inverse projection model (eq. 5.6 and 5.8 solved for
//! the pixel). A straight ground line is straight in the image (pinhole
//! model), so each segment is cut to the part in front of the camera,
//! projected at its ends, and clipped to the image.

use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::{Point2, Robot};
use crate::humanoid::camera_pose::CameraPose;
use crate::humanoid::projection::{Pixel, Projector};
use serde::{Deserialize, Serialize};

/// A square grid on the ground ahead of the robot, centred on its front
/// axis (`assets/robot/calibration_grid.toml`), m.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundGrid {
    pub cell: f64,
    /// The nearest line across, ahead of the robot centre.
    pub first_row: f64,
    /// Cells along and across.
    pub rows: u32,
    pub columns: u32,
    /// Segment parts nearer the camera than this along its focal axis are cut.
    pub min_depth: f64,
}

impl GroundGrid {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let g: Self = parse_toml(text, source_name)?;
        g.validate().map_err(|m| invalid(source_name, m))?;
        Ok(g)
    }

    pub fn builtin() -> Self {
        Self::from_toml(
            include_str!("../../../assets/robot/calibration_grid.toml"),
            "assets/robot/calibration_grid.toml",
        )
        .expect("the built-in calibration grid is valid")
    }

    pub fn validate(&self) -> Result<(), String> {
        if !(self.cell.is_finite() && self.cell > 0.0) {
            return Err("cell must be positive".into());
        }
        if !self.first_row.is_finite() {
            return Err("first_row must be finite".into());
        }
        if self.rows == 0 || self.columns == 0 {
            return Err("rows and columns must be at least 1".into());
        }
        if !(self.min_depth.is_finite() && self.min_depth > 0.0) {
            return Err("min_depth must be positive".into());
        }
        Ok(())
    }

    /// The grid's lines on the ground: `rows + 1` across, `columns + 1` along.
    pub fn lines(&self) -> Vec<[Point2<Robot>; 2]> {
        let near = self.first_row;
        let far = near + self.cell * f64::from(self.rows);
        let half = self.cell * f64::from(self.columns) / 2.0;
        let across = (0..=self.rows).map(|i| {
            let x = near + self.cell * f64::from(i);
            [Point2::new(x, -half), Point2::new(x, half)]
        });
        let along = (0..=self.columns).map(|j| {
            let y = -half + self.cell * f64::from(j);
            [Point2::new(near, y), Point2::new(far, y)]
        });
        across.chain(along).collect()
    }

    /// Every grid line that shows, in pixels.
    pub fn project(&self, projector: &Projector, pose: &CameraPose) -> Vec<[Pixel; 2]> {
        self.lines().iter().filter_map(|&[a, b]| project_segment(projector, pose, a, b, self.min_depth)).collect()
    }
}

/// The image of the ground segment from `a` to `b`: its part at least
/// `min_depth` in front of the camera, clipped to the image; None when no
/// part shows.
pub fn project_segment(
    projector: &Projector,
    pose: &CameraPose,
    a: Point2<Robot>,
    b: Point2<Robot>,
    min_depth: f64,
) -> Option<[Pixel; 2]> {
    let (da, db) = (projector.depth(a, pose), projector.depth(b, pose));
    if da < min_depth && db < min_depth {
        return None;
    }
    // Depth is affine along the segment: cut it where it reaches min_depth.
    let cut =
        |keep: Point2<Robot>, dk: f64, drop: Point2<Robot>, dd: f64| keep.lerp(drop, (dk - min_depth) / (dk - dd));
    let (a, b) = match (da >= min_depth, db >= min_depth) {
        (true, true) => (a, b),
        (true, false) => (a, cut(a, da, b, db)),
        _ => (cut(b, db, a, da), b),
    };
    let pa = projector.ground_to_pixel(a, pose).ok()?;
    let pb = projector.ground_to_pixel(b, pose).ok()?;
    let [w, h] = projector.image_size();
    clip_to_rect(pa, pb, f64::from(w), f64::from(h))
}

/// Liang–Barsky: the part of the segment inside [0, w] × [0, h].
fn clip_to_rect(a: Pixel, b: Pixel, w: f64, h: f64) -> Option<[Pixel; 2]> {
    let (du, dv) = (b.u - a.u, b.v - a.v);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [(-du, a.u), (du, w - a.u), (-dv, a.v), (dv, h - a.v)] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| Pixel::new(a.u + t * du, a.v + t * dv);
    Some([at(t0), at(t1)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::projection::CameraParams;

    fn setup() -> (Projector, CameraPose) {
        let pr = Projector::new(&CameraParams::builtin().bottom);
        let pose = CameraPose { height: 0.477, position: Point2::new(0.05, 0.0), roll: 0.01, pitch: 0.69, yaw: 0.1 };
        (pr, pose)
    }

    #[test]
    fn grid_has_its_lines_where_set() {
        let g = GroundGrid::builtin();
        let lines = g.lines();
        assert_eq!(lines.len(), (g.rows + 1 + g.columns + 1) as usize);
        let first = lines[0];
        assert!(first[0].distance(Point2::new(0.311, -0.432)) < 1e-12, "{first:?}");
        assert!(first[1].distance(Point2::new(0.311, 0.432)) < 1e-12, "{first:?}");
        let last_along = lines.last().unwrap();
        assert!((last_along[1].x - (0.311 + 24.0 * 0.036)).abs() < 1e-12 && (last_along[0].y - 0.432).abs() < 1e-12);
    }

    #[test]
    fn projected_lines_lie_on_the_ground_points_they_draw() {
        let (pr, pose) = setup();
        let g = GroundGrid::builtin();
        let drawn = g.project(&pr, &pose);
        assert!(drawn.len() > 20, "{}", drawn.len());
        for [a, b] in drawn {
            assert!(pr.contains(a) && pr.contains(b));
            // Every drawn pixel along the segment sees a point on one of the grid lines.
            for t in [0.0, 0.3, 0.7, 1.0] {
                let p = Pixel::new(a.u + t * (b.u - a.u), a.v + t * (b.v - a.v));
                let q = pr.pixel_to_ground(p, &pose).unwrap();
                let on_line = g.lines().iter().any(|&[s, e]| q.distance_to_segment(s, e) < 1e-6);
                assert!(on_line, "{p:?} sees {q:?}");
            }
        }
    }

    #[test]
    fn segments_behind_or_outside_are_cut() {
        let (pr, pose) = setup();
        // Wholly behind the camera.
        assert_eq!(project_segment(&pr, &pose, Point2::new(-1.0, -1.0), Point2::new(-1.0, 1.0), 0.01), None);
        // From behind to ahead: only the part in the image remains, and it reaches the image edge.
        let [a, b] = project_segment(&pr, &pose, Point2::new(-1.0, 0.0), Point2::new(0.6, 0.0), 0.01).unwrap();
        assert!(pr.contains(a) && pr.contains(b));
        assert!([a, b].iter().any(|p| p.v.abs() < 1e-9 || (p.v - 480.0).abs() < 1e-9), "{a:?} {b:?}");
        // Far to the side: not in the image.
        assert_eq!(project_segment(&pr, &pose, Point2::new(0.5, 5.0), Point2::new(0.6, 5.0), 0.01), None);
    }

    #[test]
    fn bad_grids_are_rejected() {
        let text = include_str!("../../../assets/robot/calibration_grid.toml");
        let e = GroundGrid::from_toml(&text.replace("cell = 0.036", "cell = 0.0"), "g.toml").unwrap_err();
        assert!(e.message.contains("cell"), "{e}");
        let e = GroundGrid::from_toml(&text.replace("rows = 24", "rows = 0"), "g.toml").unwrap_err();
        assert!(e.message.contains("rows"), "{e}");
    }
}
