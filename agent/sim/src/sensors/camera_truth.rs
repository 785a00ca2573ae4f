//! Ground truth of one rendered camera frame (issue 23): what each pixel
//! shows, where the ball and the goal posts' feet are, so that the NAO
//! vision (thesis §5.3: line points, Algorithm 1's ball, the goal posts) can
//! be scored against what the renderer drew. The distance transform is the
//! exact squared Euclidean one, computed by the lower envelope of parabolas
//! in two separable passes (Felzenszwalb & Huttenlocher's method), so that
//! "is a detected point within 3 px of a line pixel" costs one lookup.

use touchline_agent::humanoid::projection::Pixel;

/// What a pixel of the ideal (noise-free, unblurred) frame shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum PixelClass {
    /// Past the carpet: the hall's floor, walls, boards, people, ceiling.
    Beyond = 0,
    /// The green carpet.
    Field = 1,
    /// A white field line (the centre of the pixel lies on it, or the line
    /// covers at least half of the pixel's footprint).
    Line = 2,
    Ball = 3,
    /// Another robot.
    Robot = 4,
    /// A goal post or crossbar.
    Goal = 5,
}

impl PixelClass {
    pub const ALL: [PixelClass; 6] = [
        PixelClass::Beyond,
        PixelClass::Field,
        PixelClass::Line,
        PixelClass::Ball,
        PixelClass::Robot,
        PixelClass::Goal,
    ];

    pub fn from_u8(v: u8) -> Option<PixelClass> {
        Self::ALL.get(usize::from(v)).copied()
    }
}

/// The ball as the camera sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallTruth {
    /// Where the ball's centre projects (pinhole), px; may lie outside the image.
    pub centre: Pixel,
    /// The apparent radius across the line of sight, px.
    pub radius: f64,
    /// Visible pixels over the disc's area `π·radius²`, in [0, 1]: 0 when it
    /// is hidden or outside the image.
    pub visible_share: f64,
    /// Where the ball touches the ground, px (what `VisionFrame::ball` reports).
    pub ground_contact: Option<Pixel>,
}

/// A goal post's foot that the camera sees (not hidden, inside the image).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PostFootTruth {
    /// Index into `league::goal_posts`.
    pub index: usize,
    pub pixel: Pixel,
}

/// The truth of one frame: a class per pixel, rows from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameTruth {
    pub width: u32,
    pub height: u32,
    /// `width × height` [`PixelClass`] values as `u8`.
    pub labels: Vec<u8>,
    /// None when the ball is not in front of the camera (or there is none).
    pub ball: Option<BallTruth>,
    pub post_feet: Vec<PostFootTruth>,
}

impl FrameTruth {
    pub(crate) fn new(width: u32, height: u32) -> Self {
        Self { width, height, labels: vec![0; width as usize * height as usize], ball: None, post_feet: Vec::new() }
    }

    /// The class of pixel column `u`, row `v`; None outside the image.
    pub fn class_at(&self, u: u32, v: u32) -> Option<PixelClass> {
        if u >= self.width || v >= self.height {
            return None;
        }
        PixelClass::from_u8(self.labels[v as usize * self.width as usize + u as usize])
    }

    /// How many pixels show `class`.
    pub fn count(&self, class: PixelClass) -> usize {
        self.labels.iter().filter(|&&l| l == class as u8).count()
    }

    /// The distance from pixel position (u, v) (continuous, px) to the
    /// nearest pixel centre of `class`, searching at most `max_radius` px
    /// away; `f64::INFINITY` when none lies that near. For a few queries;
    /// [`FrameTruth::distance_map`] answers many at once.
    pub fn distance_to_nearest(&self, class: PixelClass, u: f64, v: f64, max_radius: f64) -> f64 {
        let (w, h) = (i64::from(self.width), i64::from(self.height));
        let r = max_radius.max(0.0).ceil() as i64 + 1;
        let (cu, cv) = (u.floor() as i64, v.floor() as i64);
        let mut best = f64::INFINITY;
        for row in (cv - r).max(0)..=(cv + r).min(h - 1) {
            for col in (cu - r).max(0)..=(cu + r).min(w - 1) {
                if self.labels[(row * w + col) as usize] == class as u8 {
                    let d = (col as f64 + 0.5 - u).hypot(row as f64 + 0.5 - v);
                    best = best.min(d);
                }
            }
        }
        if best <= max_radius { best } else { f64::INFINITY }
    }

    /// The exact Euclidean distance transform of `class`'s pixels.
    pub fn distance_map(&self, class: PixelClass) -> DistanceMap {
        DistanceMap::of(self, class)
    }
}

/// Per pixel, the distance to the nearest pixel of one class, px (between
/// pixel centres; `f64::INFINITY` everywhere when the class is absent).
#[derive(Clone, Debug, PartialEq)]
pub struct DistanceMap {
    pub width: u32,
    pub height: u32,
    squared: Vec<f64>,
}

/// One row or column of the squared distance transform: `f` holds 0 at the
/// class's pixels and ∞ elsewhere (or the previous pass' values); `out`
/// gets `min_q (p − q)² + f(q)`.
fn edt_1d(f: &[f64], out: &mut [f64], vertex: &mut [usize], bound: &mut [f64]) {
    let n = f.len();
    let mut k = 0usize;
    let Some(first) = f.iter().position(|v| v.is_finite()) else {
        out.iter_mut().for_each(|o| *o = f64::INFINITY);
        return;
    };
    vertex[0] = first;
    bound[0] = f64::NEG_INFINITY;
    bound[1] = f64::INFINITY;
    for q in first + 1..n {
        if !f[q].is_finite() {
            continue;
        }
        // The lower envelope's first bound is −∞, so this stops at k = 0.
        let mut s;
        loop {
            let p = vertex[k];
            s = ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q as f64 - p as f64));
            if s > bound[k] {
                break;
            }
            k -= 1;
        }
        k += 1;
        vertex[k] = q;
        bound[k] = s;
        bound[k + 1] = f64::INFINITY;
    }
    let mut j = 0;
    for (p, o) in out.iter_mut().enumerate() {
        while bound[j + 1] < p as f64 {
            j += 1;
        }
        let d = p as f64 - vertex[j] as f64;
        *o = d * d + f[vertex[j]];
    }
}

impl DistanceMap {
    fn of(truth: &FrameTruth, class: PixelClass) -> Self {
        let (w, h) = (truth.width as usize, truth.height as usize);
        let mut squared: Vec<f64> =
            truth.labels.iter().map(|&l| if l == class as u8 { 0.0 } else { f64::INFINITY }).collect();
        let n = w.max(h);
        let (mut f, mut out) = (vec![0.0; n], vec![0.0; n]);
        let (mut vertex, mut bound) = (vec![0usize; n], vec![0.0; n + 1]);
        for col in 0..w {
            for row in 0..h {
                f[row] = squared[row * w + col];
            }
            edt_1d(&f[..h], &mut out[..h], &mut vertex, &mut bound);
            for row in 0..h {
                squared[row * w + col] = out[row];
            }
        }
        for row in squared.chunks_exact_mut(w) {
            f[..w].copy_from_slice(row);
            edt_1d(&f[..w], &mut out[..w], &mut vertex, &mut bound);
            row.copy_from_slice(&out[..w]);
        }
        Self { width: truth.width, height: truth.height, squared }
    }

    /// The distance at pixel column `u`, row `v`, px; ∞ outside the image.
    pub fn at(&self, u: u32, v: u32) -> f64 {
        if u >= self.width || v >= self.height {
            return f64::INFINITY;
        }
        self.squared[v as usize * self.width as usize + u as usize].sqrt()
    }

    /// The distance at a continuous position (the pixel it falls in), px.
    pub fn at_pixel(&self, p: Pixel) -> f64 {
        if !(p.u >= 0.0 && p.v >= 0.0) {
            return f64::INFINITY;
        }
        self.at(p.u as u32, p.v as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn truth_with(points: &[(u32, u32)], class: PixelClass) -> FrameTruth {
        let mut t = FrameTruth::new(40, 30);
        for &(u, v) in points {
            t.labels[(v * 40 + u) as usize] = class as u8;
        }
        t
    }

    #[test]
    fn the_distance_map_is_the_brute_force_distance() {
        let t = truth_with(&[(3, 4), (30, 20), (31, 20), (10, 29), (39, 0)], PixelClass::Line);
        let map = t.distance_map(PixelClass::Line);
        for v in 0..30 {
            for u in 0..40 {
                let brute = t.distance_to_nearest(PixelClass::Line, f64::from(u) + 0.5, f64::from(v) + 0.5, 100.0);
                assert!((map.at(u, v) - brute).abs() < 1e-9, "({u}, {v}): {} vs {brute}", map.at(u, v));
            }
        }
        assert_eq!(map.at(3, 4), 0.0);
        assert!((map.at(6, 8) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn an_absent_class_is_infinitely_far() {
        let t = truth_with(&[(3, 4)], PixelClass::Line);
        assert!(t.distance_map(PixelClass::Ball).at(0, 0).is_infinite());
        assert!(t.distance_to_nearest(PixelClass::Line, 20.5, 20.5, 3.0).is_infinite());
        assert!((t.distance_to_nearest(PixelClass::Line, 5.5, 4.5, 3.0) - 2.0).abs() < 1e-12);
        assert_eq!(t.class_at(3, 4), Some(PixelClass::Line));
        assert_eq!(t.class_at(40, 4), None);
        assert_eq!(t.count(PixelClass::Line), 1);
    }
}
