//! Goal posts (thesis §3.2.2.3: the vision gives the goal posts' pixels).
//! SPL goals are white like the lines, so a post is told by its place: a
//! white column that rises above the field boundary, its foot on the field
//! just under the boundary. Columns along the boundary are read upward
//! (white above the boundary) and downward (to the post's foot, where the
//! green begins); neighbouring white columns form a post when they are
//! wider than a line's noise and no wider than a post can look (with the
//! camera pose, within a band around a post's expected width at its foot).

use crate::humanoid::projection::Pixel;
use crate::vision::body_mask::BodyMask;
use crate::vision::classified_image::Classifier;
use crate::vision::colour_table::{ClassSet, ColourClass};
use crate::vision::field_boundary::FieldBoundary;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PostParams {
    /// Columns read, px apart.
    pub column_step_px: u32,
    /// A post column is white for at least this far above the boundary, px …
    pub min_height_above_px: u32,
    /// … with at most this many non-white pixels in a row on the way.
    pub max_gap_px: u32,
    /// Its foot lies at most this far under the boundary, px.
    pub max_foot_below_px: u32,
    /// Without the pose: a post's width, px.
    pub min_width_px: u32,
    pub max_width_px: u32,
    /// With it: the width band as shares of the expected width.
    pub width_of_expected: [f64; 2],
    /// A post's diameter, m (SPL rules: 10 cm).
    pub post_diameter_m: f64,
}

impl PostParams {
    pub fn validate(&self) -> Result<(), String> {
        if self.column_step_px == 0 || self.min_height_above_px == 0 || self.min_width_px > self.max_width_px {
            return Err("posts: column_step_px and min_height_above_px ≥ 1, min_width_px ≤ max_width_px".into());
        }
        let [lo, hi] = self.width_of_expected;
        if !(lo > 0.0 && lo <= hi && self.post_diameter_m > 0.0) {
            return Err("posts: width_of_expected must be [low, high] above 0, post_diameter_m positive".into());
        }
        Ok(())
    }
}

fn white(c: ClassSet) -> bool {
    (c.has(ColourClass::Goal) || c.has(ColourClass::Line)) && !c.has(ColourClass::Field)
}

/// Column `u`'s post foot, when a white column rises above the boundary there.
fn post_column(cls: &Classifier, mask: &BodyMask, u: u32, boundary_v: f64, p: &PostParams) -> Option<f64> {
    let h = cls.height();
    let b = boundary_v.round();
    if !(1.0..f64::from(h)).contains(&b) {
        return None;
    }
    let b = b as u32;
    // Upward: white with short gaps.
    let (mut v, mut gap, mut top) = (b, 0, b);
    while v > 0 && gap <= p.max_gap_px {
        v -= 1;
        if white(cls.classes(u, v)) {
            top = v;
            gap = 0;
        } else {
            gap += 1;
        }
        if b - top >= p.min_height_above_px {
            break;
        }
    }
    if b - top < p.min_height_above_px {
        return None;
    }
    // Downward: not green, to the post's foot.
    let end = mask.first_body_row(u).min(b + p.max_foot_below_px);
    let mut foot = b;
    while foot < end && !cls.is(u, foot, ColourClass::Field) {
        foot += 1;
    }
    (foot < end).then_some(f64::from(foot))
}

/// The posts' feet. `expected_width` gives a post's width in px at its foot
/// when the camera pose is known.
pub fn goal_posts(
    cls: &Classifier,
    mask: &BodyMask,
    boundary: &FieldBoundary,
    expected_width: &dyn Fn(Pixel) -> Option<f64>,
    p: &PostParams,
) -> Vec<Pixel> {
    let step = p.column_step_px;
    let mut posts = Vec::new();
    let mut group: Vec<(u32, f64)> = Vec::new();
    let mut close = |group: &mut Vec<(u32, f64)>| {
        if let (Some(first), Some(last)) = (group.first(), group.last()) {
            let width = f64::from(last.0 - first.0 + step);
            let u = (f64::from(first.0) + f64::from(last.0 + 1)) / 2.0;
            let foot = group.iter().map(|c| c.1).fold(0.0, f64::max);
            let at = Pixel::new(u, foot);
            let (lo, hi) = match expected_width(at) {
                Some(e) => (p.width_of_expected[0] * e, p.width_of_expected[1] * e),
                None => (f64::from(p.min_width_px), f64::from(p.max_width_px)),
            };
            if (lo..=hi).contains(&width) {
                posts.push(at);
            }
        }
        group.clear();
    };
    for u in (step / 2..cls.width()).step_by(step as usize) {
        match post_column(cls, mask, u, boundary.v_at(f64::from(u) + 0.5), p) {
            Some(foot) => group.push((u, foot)),
            None => close(&mut group),
        }
    }
    close(&mut group);
    posts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::body_model::CameraId;
    use crate::vision::body_mask::BodyMaskParams;
    use crate::vision::colour_table::ColourTable;
    use crate::vision::yuv_image::YuvImage;

    const GREEN: [u8; 3] = [80, 100, 100];
    const WHITE: [u8; 3] = [210, 128, 128];
    const WALL: [u8; 3] = [60, 150, 110];

    #[test]
    fn a_white_post_standing_on_the_border_is_found_and_a_wide_wall_is_not() {
        let (w, h) = (200, 120);
        let mut img = YuvImage::filled(w, h, WALL).unwrap();
        for u in 0..w {
            for v in 50..h {
                img.set_yuv(u, v, GREEN);
            }
        }
        // A post 8 px wide from row 10 to its foot at row 54, and a white
        // board 80 px wide above the border.
        for u in 40..48 {
            for v in 10..55 {
                img.set_yuv(u, v, WHITE);
            }
        }
        for u in 100..180 {
            for v in 20..50 {
                img.set_yuv(u, v, WHITE);
            }
        }
        let mut t = ColourTable::empty();
        t.paint(GREEN, ColourClass::Field, 0, true);
        t.paint(WHITE, ColourClass::Line, 0, true);
        let boundary = FieldBoundary {
            points: vec![Pixel::new(0.0, 50.0), Pixel::new(200.0, 50.0)],
            reach_px: 4.0,
            image_height: 120.0,
        };
        let mask = BodyMask::new(&BodyMaskParams::default(), CameraId::Top, w, h);
        let p = PostParams {
            column_step_px: 2,
            min_height_above_px: 15,
            max_gap_px: 2,
            max_foot_below_px: 30,
            min_width_px: 4,
            max_width_px: 30,
            width_of_expected: [0.5, 2.0],
            post_diameter_m: 0.1,
        };
        let posts = goal_posts(&Classifier::new(&img, &t), &mask, &boundary, &|_| None, &p);
        assert_eq!(posts.len(), 1, "{posts:?}");
        assert!((posts[0].u - 44.0).abs() <= 2.0 && (posts[0].v - 55.0).abs() <= 1.0, "{posts:?}");
        // Where the pose says a post is 25 px wide, 8 px is too thin (and the board too wide).
        assert!(goal_posts(&Classifier::new(&img, &t), &mask, &boundary, &|_| Some(25.0), &p).is_empty());
        assert_eq!(goal_posts(&Classifier::new(&img, &t), &mask, &boundary, &|_| Some(8.0), &p).len(), 1);
    }
}
