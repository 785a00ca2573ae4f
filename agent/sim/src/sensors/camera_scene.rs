//! The 3D scene a humanoid's camera looks at (issue 23, for the thesis'
//! NAO vision, §5.3): an SPL hall with the carpet and its white lines, the
//! floor beyond, walls with boards and people, the two white goals, the
//! ball and the other robots, as ray-testable primitives.
//!
//! What does not move is precomputed once, in field coordinates:
//! - a line raster: per cell (1 cm) the index of the nearest line feature
//!   (or none within `line_search`), so a pixel needs one lookup and one
//!   exact distance, and the lines keep their true width and sharp edges;
//! - a coarse raster of the floor's brightness (static light field, the
//!   carpet's mottling and mowing stripes), a periodic fine blade tile and a
//!   periodic cloud tile, all deterministic from position so that nothing
//!   flickers from frame to frame;
//! - the walls' texture as a palette-indexed raster along the perimeter.

use super::camera_image::CameraImageParams;
use super::camera_truth::PixelClass;
use touchline_agent::frames::{Field, Point2, Pose2, Robot};
use touchline_agent::league::{LeagueProfile, LineFeature, goal_posts};
use touchline_agent::worldstate::TeamColour;

/// A colour in full-range BT.601 YUV with the chroma centred on 0, so that
/// a brightness factor multiplies all three.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub(crate) struct Yuvf {
    pub y: f32,
    pub u: f32,
    pub v: f32,
}

impl Yuvf {
    pub fn from_rgb([r, g, b]: [u8; 3]) -> Self {
        let (r, g, b) = (f32::from(r), f32::from(g), f32::from(b));
        Self {
            y: 0.299 * r + 0.587 * g + 0.114 * b,
            u: -0.168_736 * r - 0.331_264 * g + 0.5 * b,
            v: 0.5 * r - 0.418_688 * g - 0.081_312 * b,
        }
    }
    pub fn scaled(self, k: f32) -> Self {
        Self { y: self.y * k, u: self.u * k, v: self.v * k }
    }
    pub fn mix(self, other: Self, t: f32) -> Self {
        Self {
            y: self.y + (other.y - self.y) * t,
            u: self.u + (other.u - self.u) * t,
            v: self.v + (other.v - self.v) * t,
        }
    }
}

/// A 64-bit mix of integer coordinates and a seed (SplitMix64's finaliser).
fn hash(a: i64, b: i64, seed: u64) -> u64 {
    let mut z = (a as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ (b as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
        ^ seed.wrapping_mul(0x1656_67B1_9E37_79F9);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Uniform in [−1, 1), from a hash.
fn signed_unit(h: u64) -> f64 {
    (h >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
}

/// Smooth value noise in [−1, 1] with lattice spacing `size`.
fn value_noise(x: f64, y: f64, size: f64, seed: u64) -> f64 {
    let (fx, fy) = (x / size, y / size);
    let (ix, iy) = (fx.floor(), fy.floor());
    let smooth = |t: f64| t * t * (3.0 - 2.0 * t);
    let (sx, sy) = (smooth(fx - ix), smooth(fy - iy));
    let (ix, iy) = (ix as i64, iy as i64);
    let n = |a: i64, b: i64| signed_unit(hash(a, b, seed));
    let top = n(ix, iy) + (n(ix + 1, iy) - n(ix, iy)) * sx;
    let bottom = n(ix, iy + 1) + (n(ix + 1, iy + 1) - n(ix, iy + 1)) * sx;
    top + (bottom - top) * sy
}

/// A line feature prepared for a fast exact distance.
#[derive(Clone, Copy, Debug)]
pub(crate) enum FastFeature {
    Segment {
        a: [f64; 2],
        dir: [f64; 2],
        length: f64,
    },
    Circle {
        centre: [f64; 2],
        radius: f64,
    },
    /// Partial arcs (corner arcs): the league's own closest point.
    Arc(LineFeature),
}

impl FastFeature {
    fn of(f: &LineFeature) -> Self {
        match *f {
            LineFeature::Segment { a, b } => {
                let (dx, dy) = (b.x - a.x, b.y - a.y);
                let length = dx.hypot(dy);
                FastFeature::Segment { a: [a.x, a.y], dir: [dx / length, dy / length], length }
            }
            LineFeature::Arc { centre, radius, sweep, .. } if sweep >= std::f64::consts::TAU - 1e-9 => {
                FastFeature::Circle { centre: [centre.x, centre.y], radius }
            }
            arc => FastFeature::Arc(arc),
        }
    }

    /// The distance from (x, y) to the line's centre line, m, and the unit
    /// normal of the line there (for the pixel footprint across it).
    #[inline]
    pub fn distance(&self, x: f64, y: f64) -> (f64, [f64; 2]) {
        match *self {
            FastFeature::Segment { a, dir, length } => {
                let (px, py) = (x - a[0], y - a[1]);
                let along = (px * dir[0] + py * dir[1]).clamp(0.0, length);
                let (qx, qy) = (px - along * dir[0], py - along * dir[1]);
                ((qx * qx + qy * qy).sqrt(), [-dir[1], dir[0]])
            }
            FastFeature::Circle { centre, radius } => {
                let (px, py) = (x - centre[0], y - centre[1]);
                let r = (px * px + py * py).sqrt().max(1e-12);
                ((r - radius).abs(), [px / r, py / r])
            }
            FastFeature::Arc(f) => {
                let p = Point2::<Field>::new(x, y);
                let c = f.closest_point(p);
                let (qx, qy) = (x - c.x, y - c.y);
                let d = (qx * qx + qy * qy).sqrt().max(1e-12);
                (d, [qx / d, qy / d])
            }
        }
    }

    /// An axis-aligned box around the feature, [x0, y0, x1, y1].
    fn bounds(&self) -> [f64; 4] {
        match *self {
            FastFeature::Segment { a, dir, length } => {
                let b = [a[0] + dir[0] * length, a[1] + dir[1] * length];
                [a[0].min(b[0]), a[1].min(b[1]), a[0].max(b[0]), a[1].max(b[1])]
            }
            FastFeature::Circle { centre, radius } => {
                [centre[0] - radius, centre[1] - radius, centre[0] + radius, centre[1] + radius]
            }
            FastFeature::Arc(LineFeature::Arc { centre, radius, .. }) => {
                [centre.x - radius, centre.y - radius, centre.x + radius, centre.y + radius]
            }
            FastFeature::Arc(LineFeature::Segment { a, b }) => [a.x.min(b.x), a.y.min(b.y), a.x.max(b.x), a.y.max(b.y)],
        }
    }
}

/// Floor coordinates in fixed point: 1/[`FIXED_UNIT`] m from
/// (−[`FIXED_OFFSET`], −[`FIXED_OFFSET`]), so that one conversion per pixel
/// and shifts give every raster's cell.
pub(crate) const FIXED_UNIT: f64 = 1024.0;
pub(crate) const FIXED_OFFSET: f64 = 64.0;

#[inline]
pub(crate) fn fixed(x: f64) -> i32 {
    ((x + FIXED_OFFSET) * FIXED_UNIT) as i32
}

/// The shift whose cell (2^shift fixed units) is nearest to `cell` m.
pub(crate) fn shift_for(cell: f64) -> u32 {
    (cell * FIXED_UNIT).log2().round().clamp(0.0, 16.0) as u32
}

/// The side of a cell of `shift`, m.
pub(crate) fn cell_of(shift: u32) -> f64 {
    f64::from(1u32 << shift) / FIXED_UNIT
}

/// A regular raster over a rectangle of the floor, cells of 2^shift fixed units.
#[derive(Clone, Debug)]
pub(crate) struct Grid {
    x0: i32,
    y0: i32,
    shift: u32,
    pub nx: usize,
    pub ny: usize,
}

impl Grid {
    fn new(half: [f64; 2], cell: f64) -> Self {
        let shift = shift_for(cell);
        let cell = cell_of(shift);
        let nx = (2.0 * half[0] / cell).ceil() as usize + 2;
        let ny = (2.0 * half[1] / cell).ceil() as usize + 2;
        Self { x0: fixed(-half[0] - cell), y0: fixed(-half[1] - cell), shift, nx, ny }
    }
    fn centre(&self, i: usize, j: usize) -> [f64; 2] {
        let c = |o: i32, k: usize| {
            (f64::from(o) + ((k as f64 + 0.5) * f64::from(1u32 << self.shift))) / FIXED_UNIT - FIXED_OFFSET
        };
        [c(self.x0, i), c(self.y0, j)]
    }
    /// The cell holding fixed-point (x, y), clamped to the raster.
    #[inline]
    pub fn index_fixed(&self, x: i32, y: i32) -> usize {
        let i = (((x - self.x0).max(0) >> self.shift) as usize).min(self.nx - 1);
        let j = (((y - self.y0).max(0) >> self.shift) as usize).min(self.ny - 1);
        j * self.nx + i
    }
    #[inline]
    pub fn index(&self, x: f64, y: f64) -> usize {
        self.index_fixed(fixed(x.clamp(-FIXED_OFFSET, FIXED_OFFSET)), fixed(y.clamp(-FIXED_OFFSET, FIXED_OFFSET)))
    }
}

/// No line feature near this cell.
pub(crate) const NO_LINE: u8 = u8::MAX;
/// Fine tiles are this many cells a side (a power of two).
pub(crate) const TILE: usize = 256;
/// The cloud tile's side, cells.
pub(crate) const CLOUD_TILE: usize = 64;

/// A shape the camera's rays can hit.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Shape {
    Sphere {
        centre: [f64; 3],
        radius: f64,
    },
    /// Axis vertical, from `z0` to `z1`, with a top cap.
    Cylinder {
        centre: [f64; 2],
        radius: f64,
        z0: f64,
        z1: f64,
    },
    /// A box turned by `heading` about the vertical; `half` sizes along its own axes.
    Box {
        centre: [f64; 3],
        half: [f64; 3],
        cos: f64,
        sin: f64,
    },
    /// A horizontal bar along the field's y axis (a crossbar).
    BarY {
        x: f64,
        z: f64,
        radius: f64,
        y0: f64,
        y1: f64,
    },
}

/// How a primitive's colour varies.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Material {
    pub base: Yuvf,
    /// A horizontal band of another colour (jersey, eyes): [z0, z1], colour.
    pub band: Option<([f64; 2], Yuvf)>,
    /// Lit from above by (top, bottom) brightness instead of ambient + diffuse.
    pub top_bottom: Option<[f32; 2]>,
    /// The local light (light field at the object's place).
    pub light: f32,
}

#[derive(Clone, Copy, Debug)]
pub(crate) struct Primitive {
    pub shape: Shape,
    pub material: Material,
    pub class: PixelClass,
}

/// The nearest hit of a ray (origin `o`, direction `d`) with t in (0, t_max):
/// its t and the surface normal.
#[inline]
pub(crate) fn intersect(shape: &Shape, o: [f64; 3], d: [f64; 3], t_max: f64) -> Option<(f64, [f64; 3])> {
    match *shape {
        Shape::Sphere { centre, radius } => {
            let oc = [o[0] - centre[0], o[1] - centre[1], o[2] - centre[2]];
            let a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            let b = oc[0] * d[0] + oc[1] * d[1] + oc[2] * d[2];
            let c = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - radius * radius;
            let disc = b * b - a * c;
            if disc < 0.0 {
                return None;
            }
            let t = (-b - disc.sqrt()) / a;
            if !(t > 0.0 && t < t_max) {
                return None;
            }
            let n = [(oc[0] + t * d[0]) / radius, (oc[1] + t * d[1]) / radius, (oc[2] + t * d[2]) / radius];
            Some((t, n))
        }
        Shape::Cylinder { centre, radius, z0, z1 } => {
            let (ox, oy) = (o[0] - centre[0], o[1] - centre[1]);
            let a = d[0] * d[0] + d[1] * d[1];
            let mut best: Option<(f64, [f64; 3])> = None;
            if a > 1e-18 {
                let b = ox * d[0] + oy * d[1];
                let c = ox * ox + oy * oy - radius * radius;
                let disc = b * b - a * c;
                if disc >= 0.0 {
                    let t = (-b - disc.sqrt()) / a;
                    let z = o[2] + t * d[2];
                    if t > 0.0 && t < t_max && (z0..=z1).contains(&z) {
                        best = Some((t, [(ox + t * d[0]) / radius, (oy + t * d[1]) / radius, 0.0]));
                    }
                }
            }
            // The top cap, seen from above.
            if o[2] > z1 && d[2] < 0.0 {
                let t = (z1 - o[2]) / d[2];
                let (x, y) = (ox + t * d[0], oy + t * d[1]);
                if t > 0.0 && t < best.map_or(t_max, |b| b.0) && x * x + y * y <= radius * radius {
                    best = Some((t, [0.0, 0.0, 1.0]));
                }
            }
            best
        }
        Shape::Box { centre, half, cos, sin } => {
            // Into the box's own frame: rotate by −heading.
            let (px, py, pz) = (o[0] - centre[0], o[1] - centre[1], o[2] - centre[2]);
            let lo = [cos * px + sin * py, -sin * px + cos * py, pz];
            let ld = [cos * d[0] + sin * d[1], -sin * d[0] + cos * d[1], d[2]];
            let (mut t0, mut t1, mut axis, mut sign) = (0.0f64, t_max, usize::MAX, 0.0);
            for k in 0..3 {
                if ld[k].abs() < 1e-18 {
                    if lo[k].abs() > half[k] {
                        return None;
                    }
                    continue;
                }
                let inv = 1.0 / ld[k];
                let (mut ta, mut tb) = ((-half[k] - lo[k]) * inv, (half[k] - lo[k]) * inv);
                let mut s = -1.0;
                if ta > tb {
                    std::mem::swap(&mut ta, &mut tb);
                    s = 1.0;
                }
                if ta > t0 {
                    t0 = ta;
                    axis = k;
                    sign = s;
                }
                t1 = t1.min(tb);
                if t0 > t1 {
                    return None;
                }
            }
            if axis == usize::MAX {
                return None; // the camera is inside the box
            }
            let mut ln = [0.0; 3];
            ln[axis] = sign;
            Some((t0, [cos * ln[0] - sin * ln[1], sin * ln[0] + cos * ln[1], ln[2]]))
        }
        Shape::BarY { x, z, radius, y0, y1 } => {
            let (ox, oz) = (o[0] - x, o[2] - z);
            let a = d[0] * d[0] + d[2] * d[2];
            if a < 1e-18 {
                return None;
            }
            let b = ox * d[0] + oz * d[2];
            let c = ox * ox + oz * oz - radius * radius;
            let disc = b * b - a * c;
            if disc < 0.0 {
                return None;
            }
            let t = (-b - disc.sqrt()) / a;
            let y = o[1] + t * d[1];
            if t > 0.0 && t < t_max && (y0..=y1).contains(&y) {
                Some((t, [(ox + t * d[0]) / radius, 0.0, (oz + t * d[2]) / radius]))
            } else {
                None
            }
        }
    }
}

impl Shape {
    /// An axis-aligned box around the shape: [min, max].
    pub fn bounds(&self) -> [[f64; 3]; 2] {
        match *self {
            Shape::Sphere { centre: c, radius: r } => [[c[0] - r, c[1] - r, c[2] - r], [c[0] + r, c[1] + r, c[2] + r]],
            Shape::Cylinder { centre: c, radius: r, z0, z1 } => [[c[0] - r, c[1] - r, z0], [c[0] + r, c[1] + r, z1]],
            Shape::Box { centre: c, half: h, cos, sin } => {
                let ex = (cos * h[0]).abs() + (sin * h[1]).abs();
                let ey = (sin * h[0]).abs() + (cos * h[1]).abs();
                [[c[0] - ex, c[1] - ey, c[2] - h[2]], [c[0] + ex, c[1] + ey, c[2] + h[2]]]
            }
            Shape::BarY { x, z, radius: r, y0, y1 } => [[x - r, y0, z - r], [x + r, y1, z + r]],
        }
    }
}

/// A goal's net: a see-through rectangle in an axis plane (axis 0: x = at,
/// 1: y = at, 2: z = at) spanning `range` in the other two axes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct NetPanel {
    pub axis: usize,
    pub at: f64,
    pub range: [[f64; 2]; 2],
}

impl NetPanel {
    #[inline]
    pub fn intersect(&self, o: [f64; 3], d: [f64; 3]) -> Option<f64> {
        if d[self.axis].abs() < 1e-18 {
            return None;
        }
        let t = (self.at - o[self.axis]) / d[self.axis];
        if t <= 0.0 {
            return None;
        }
        let others = match self.axis {
            0 => [1, 2],
            1 => [0, 2],
            _ => [0, 1],
        };
        for (k, r) in others.iter().zip(self.range) {
            let c = o[*k] + t * d[*k];
            if !(r[0]..=r[1]).contains(&c) {
                return None;
            }
        }
        Some(t)
    }

    pub fn bounds(&self) -> [[f64; 3]; 2] {
        let mut lo = [self.at; 3];
        let mut hi = [self.at; 3];
        let others = match self.axis {
            0 => [1, 2],
            1 => [0, 2],
            _ => [0, 1],
        };
        for (k, r) in others.iter().zip(self.range) {
            lo[*k] = r[0];
            hi[*k] = r[1];
        }
        [lo, hi]
    }
}

/// Everything that does not move, prepared for per-pixel lookups.
#[derive(Clone, Debug)]
pub struct StaticScene {
    /// The carpet's half size, m (the field plus its border).
    pub(crate) carpet_half: [f64; 2],
    /// The walls' half size, m.
    pub(crate) room_half: [f64; 2],
    pub(crate) wall_height: f64,
    pub(crate) half_line_width: f64,
    pub(crate) features: Vec<FastFeature>,
    pub(crate) line_grid: Grid,
    /// The nearest two line features of each cell ([`NO_LINE`]: none).
    pub(crate) line_nearest: Vec<[u8; 2]>,
    /// Brightness factor of the floor (light field × mottling × stripes).
    pub(crate) coarse_grid: Grid,
    pub(crate) coarse: Vec<f32>,
    /// Fine blade texture, TILE × TILE, in [−1, 1].
    pub(crate) fine: Vec<f32>,
    pub(crate) fine_shift: u32,
    /// Drifting clouds, CLOUD_TILE², in [−1, 1].
    pub(crate) cloud: Vec<f32>,
    pub(crate) cloud_shift: u32,
    /// The walls' palette indices, along the perimeter (x) by height (rows from the floor).
    pub(crate) wall: Vec<u8>,
    pub(crate) wall_nx: usize,
    pub(crate) wall_ny: usize,
    pub(crate) wall_inv_cell: f64,
    pub(crate) wall_palette: Vec<Yuvf>,
    pub(crate) goals: Vec<Primitive>,
    pub(crate) nets: Vec<NetPanel>,
}

/// The room's perimeter coordinate of a wall point, m from the +x wall's −y end.
#[inline]
pub(crate) fn perimeter(room: [f64; 2], side: usize, x: f64, y: f64) -> f64 {
    let [rx, ry] = room;
    match side {
        0 => y + ry,
        1 => 2.0 * ry + (rx - x),
        2 => 2.0 * ry + 2.0 * rx + (ry - y),
        _ => 4.0 * ry + 2.0 * rx + (x + rx),
    }
}

impl StaticScene {
    pub fn new(profile: &LeagueProfile, params: &CameraImageParams) -> Self {
        let c = &params.carpet;
        let f = &profile.field;
        let carpet_half = [profile.half_length() + f.border, profile.half_width() + f.border];
        let room_half = [carpet_half[0] + params.hall.floor_margin, carpet_half[1] + params.hall.floor_margin];
        let seed = c.seed;

        // The line raster: each feature paints its nearest-ness over its box.
        let features: Vec<FastFeature> = profile.line_features().iter().map(FastFeature::of).collect();
        assert!(features.len() < usize::from(NO_LINE), "too many line features for the raster");
        let line_grid = Grid::new(carpet_half, c.line_cell);
        let cells = line_grid.nx * line_grid.ny;
        let mut line_nearest = vec![[NO_LINE; 2]; cells];
        let mut best = vec![[c.line_search as f32; 2]; cells];
        for (k, feature) in features.iter().enumerate() {
            let [x0, y0, x1, y1] = feature.bounds();
            let r = c.line_search;
            let i0 = line_grid.index(x0 - r, y0 - r);
            let i1 = line_grid.index(x1 + r, y1 + r);
            let (ia, ja) = (i0 % line_grid.nx, i0 / line_grid.nx);
            let (ib, jb) = (i1 % line_grid.nx, i1 / line_grid.nx);
            for j in ja..=jb {
                for i in ia..=ib {
                    let [x, y] = line_grid.centre(i, j);
                    let d = feature.distance(x, y).0 as f32;
                    let cell = j * line_grid.nx + i;
                    let (b, n) = (&mut best[cell], &mut line_nearest[cell]);
                    if d < b[0] {
                        (b[1], n[1]) = (b[0], n[0]);
                        (b[0], n[0]) = (d, k as u8);
                    } else if d < b[1] {
                        (b[1], n[1]) = (d, k as u8);
                    }
                }
            }
        }

        // The coarse floor brightness.
        let l = &params.lighting;
        let coarse_grid = Grid::new(room_half, c.coarse_cell);
        let mut coarse = vec![1.0f32; coarse_grid.nx * coarse_grid.ny];
        for j in 0..coarse_grid.ny {
            for i in 0..coarse_grid.nx {
                let [x, y] = coarse_grid.centre(i, j);
                let light = 1.0 + l.field_amplitude * value_noise(x, y, l.field_size, seed ^ 0x11);
                let mottle = c.mottle_amplitude
                    * (0.7 * value_noise(x, y, c.mottle_size, seed ^ 0x22)
                        + 0.3 * value_noise(x, y, c.mottle_size / 3.0, seed ^ 0x33));
                let on_carpet = x.abs() <= carpet_half[0] && y.abs() <= carpet_half[1];
                let stripe = if on_carpet && c.stripe_width > 0.0 {
                    let k = ((x + carpet_half[0]) / c.stripe_width).floor() as i64;
                    if k.rem_euclid(2) == 0 { c.stripe_amplitude } else { -c.stripe_amplitude }
                } else {
                    0.0
                };
                coarse[j * coarse_grid.nx + i] = (light * (1.0 + mottle + stripe)) as f32;
            }
        }

        // Blades: random per cell, smeared a little along a random slant per tuft.
        let mut raw = vec![0.0f64; TILE * TILE];
        for (k, r) in raw.iter_mut().enumerate() {
            *r = signed_unit(hash((k % TILE) as i64, (k / TILE) as i64, seed ^ 0x44));
        }
        let mut fine = vec![0.0f32; TILE * TILE];
        for j in 0..TILE {
            for i in 0..TILE {
                let at = |di: usize, dj: usize| raw[((j + dj) % TILE) * TILE + (i + di) % TILE];
                let v = 0.5 * at(0, 0) + 0.25 * at(1, 0) + 0.25 * at(TILE - 1, 1) + 0.3 * at(0, 1);
                fine[j * TILE + i] = v.clamp(-1.0, 1.0) as f32;
            }
        }
        // Clouds: a periodic sum of waves of about `cloud_size`.
        let cloud_shift = shift_for(l.cloud_size / 6.0);
        let cloud_cell = cell_of(cloud_shift);
        let period = cloud_cell * CLOUD_TILE as f64;
        let waves = (period / l.cloud_size).round().max(1.0);
        let mut cloud = vec![0.0f32; CLOUD_TILE * CLOUD_TILE];
        for j in 0..CLOUD_TILE {
            for i in 0..CLOUD_TILE {
                let (x, y) = (i as f64 / CLOUD_TILE as f64, j as f64 / CLOUD_TILE as f64);
                let tau = std::f64::consts::TAU;
                let v = 0.5 * (tau * waves * x + 0.3).sin() * (tau * (waves - 1.0).max(1.0) * y + 1.1).cos()
                    + 0.5 * (tau * (waves + 1.0) * (x + y) + 2.0).sin();
                cloud[j * CLOUD_TILE + i] = v as f32;
            }
        }

        let (wall, wall_nx, wall_ny, wall_palette) = Self::walls(room_half, params);
        let (goals, nets) = Self::goals(profile, params);
        Self {
            carpet_half,
            room_half,
            wall_height: params.hall.wall_height,
            half_line_width: f.line_width / 2.0,
            features,
            line_grid,
            line_nearest,
            coarse_grid,
            coarse,
            fine,
            fine_shift: shift_for(c.fine_cell),
            cloud,
            cloud_shift,
            wall,
            wall_nx,
            wall_ny,
            wall_inv_cell: 1.0 / params.hall.wall_cell,
            wall_palette,
            goals,
            nets,
        }
    }

    /// The walls' texture: plain wall, people standing along it, boards at its foot.
    fn walls(room: [f64; 2], params: &CameraImageParams) -> (Vec<u8>, usize, usize, Vec<Yuvf>) {
        let h = &params.hall;
        let col = &params.colours;
        let length = 4.0 * (room[0] + room[1]);
        let nx = (length / h.wall_cell).ceil() as usize;
        let ny = (h.wall_height / h.wall_cell).ceil() as usize;
        let mut palette = vec![Yuvf::from_rgb(col.wall), Yuvf::from_rgb(col.wall).scaled(0.8)];
        let people0 = palette.len();
        palette.extend(col.people.iter().map(|&c| Yuvf::from_rgb(c)));
        let boards0 = palette.len();
        palette.extend(col.boards.iter().map(|&c| Yuvf::from_rgb(c)));
        assert!(palette.len() <= 256, "too many wall colours");
        let mut wall = vec![0u8; nx * ny];
        // The upper wall a little darker, away from the lights.
        for row in ny * 2 / 3..ny {
            wall[row * nx..(row + 1) * nx].fill(1);
        }
        let seed = params.carpet.seed ^ 0x55;
        let cell = h.wall_cell;
        let fill = |wall: &mut Vec<u8>, s0: f64, s1: f64, z0: f64, z1: f64, colour: u8| {
            let (i0, i1) = ((s0 / cell).floor().max(0.0) as usize, ((s1 / cell).ceil() as usize).min(nx));
            let (j0, j1) = ((z0 / cell).floor().max(0.0) as usize, ((z1 / cell).ceil() as usize).min(ny));
            for j in j0..j1 {
                wall[j * nx + i0.min(i1)..j * nx + i1].fill(colour);
            }
        };
        if !col.people.is_empty() {
            for k in 0..h.people {
                let r = |salt: i64| (signed_unit(hash(k as i64, salt, seed)) + 1.0) / 2.0;
                let s = r(1) * length;
                let height = h.person_height[0] + (h.person_height[1] - h.person_height[0]) * r(2);
                let width = h.person_width[0] + (h.person_width[1] - h.person_width[0]) * r(3);
                let body = people0 + (r(4) * col.people.len() as f64) as usize % col.people.len();
                let legs = people0 + (r(5) * col.people.len() as f64) as usize % col.people.len();
                let head = height * 0.13;
                fill(&mut wall, s - width / 2.0, s + width / 2.0, 0.0, height * 0.48, legs as u8);
                fill(&mut wall, s - width / 2.0, s + width / 2.0, height * 0.48, height - head, body as u8);
                fill(&mut wall, s - head * 0.4, s + head * 0.4, height - head, height, people0 as u8);
            }
        }
        if !col.boards.is_empty() && h.board_length > 0.0 {
            let n = (length / h.board_length) as usize;
            for k in 0..n {
                let s0 = k as f64 * h.board_length;
                let board = boards0 + k % col.boards.len();
                let stripe = boards0 + (k + 1) % col.boards.len();
                fill(&mut wall, s0 + 0.05, s0 + h.board_length - 0.05, 0.0, h.board_height, board as u8);
                fill(&mut wall, s0 + 0.05, s0 + h.board_length - 0.05, 0.0, h.board_height * 0.22, stripe as u8);
                fill(&mut wall, s0 + 0.4, s0 + 1.0, h.board_height * 0.45, h.board_height * 0.75, stripe as u8);
            }
        }
        (wall, nx, ny, palette)
    }

    fn goals(profile: &LeagueProfile, params: &CameraImageParams) -> (Vec<Primitive>, Vec<NetPanel>) {
        let g = &params.goal;
        let r = g.post_diameter / 2.0;
        let top = profile.field.goal_height + 2.0 * r;
        let material = Material {
            base: Yuvf::from_rgb(params.colours.goal),
            band: None,
            top_bottom: None,
            light: params.lighting.gain as f32,
        };
        let mut prims = Vec::new();
        for p in goal_posts(profile) {
            prims.push(Primitive {
                shape: Shape::Cylinder { centre: [p.x, p.y], radius: r, z0: 0.0, z1: top },
                material,
                class: PixelClass::Goal,
            });
        }
        let half = profile.field.goal_width / 2.0;
        let depth = profile.field.goal_depth;
        let mut nets = Vec::new();
        for side in [-1.0, 1.0] {
            let x = side * profile.half_length();
            prims.push(Primitive {
                shape: Shape::BarY { x, z: top - r, radius: r, y0: -half, y1: half },
                material,
                class: PixelClass::Goal,
            });
            if g.net_opacity > 0.0 && depth > 0.0 {
                let back = x + side * depth;
                let xs = [x.min(back), x.max(back)];
                nets.push(NetPanel { axis: 0, at: back, range: [[-half, half], [0.0, top]] });
                nets.push(NetPanel { axis: 1, at: -half, range: [xs, [0.0, top]] });
                nets.push(NetPanel { axis: 1, at: half, range: [xs, [0.0, top]] });
                nets.push(NetPanel { axis: 2, at: top, range: [xs, [-half, half]] });
                let pole = g.net_depth_pole;
                for y in [-half, half] {
                    prims.push(Primitive {
                        shape: Shape::Cylinder { centre: [back, y], radius: pole, z0: 0.0, z1: top },
                        material: Material { base: Yuvf::from_rgb(params.colours.net), ..material },
                        class: PixelClass::Beyond,
                    });
                }
            }
        }
        (prims, nets)
    }

    /// The floor's brightness factor at (x, y) at time `time` (static light
    /// field, mottling, stripes, drifting clouds; no shadows).
    #[inline]
    pub(crate) fn floor_light(&self, x: f64, y: f64, cloud_offset: [f64; 2], cloud_amplitude: f32) -> f32 {
        self.coarse[self.coarse_grid.index(x, y)] * (1.0 + cloud_amplitude * self.cloud_at(x, y, cloud_offset))
    }

    #[inline]
    pub(crate) fn cloud_at(&self, x: f64, y: f64, offset: [f64; 2]) -> f32 {
        let (x, y) = ((x - offset[0]).rem_euclid(FIXED_OFFSET), (y - offset[1]).rem_euclid(FIXED_OFFSET));
        self.cloud_fixed(fixed(x), fixed(y))
    }

    /// The cloud at fixed-point coordinates already shifted by the drift.
    #[inline]
    pub(crate) fn cloud_fixed(&self, x: i32, y: i32) -> f32 {
        let i = ((x >> self.cloud_shift) as usize) & (CLOUD_TILE - 1);
        let j = ((y >> self.cloud_shift) as usize) & (CLOUD_TILE - 1);
        self.cloud[j * CLOUD_TILE + i]
    }
}

/// Another robot on the field, as the camera sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OtherRobot {
    /// Its true pose on the field.
    pub pose: Pose2,
    pub team: TeamColour,
}

/// Appends a NAO-like robot's primitives (legs, dark pelvis, torso with the
/// team's jersey band, arms, head with a dark eye band).
pub(crate) fn push_robot(out: &mut Vec<Primitive>, robot: &OtherRobot, params: &CameraImageParams, light: f32) {
    let r = &params.robot;
    let col = &params.colours;
    let light_c = Yuvf::from_rgb(col.robot_light);
    let dark = Yuvf::from_rgb(col.robot_dark);
    let team = Yuvf::from_rgb(match robot.team {
        TeamColour::Cyan => col.team_cyan,
        TeamColour::Magenta => col.team_magenta,
    });
    let plain = Material { base: light_c, band: None, top_bottom: None, light };
    let (sin, cos) = robot.pose.heading.sin_cos();
    let at = |x: f64, y: f64| {
        let p = robot.pose.to_field(Point2::<Robot>::new(x, y));
        [p.x, p.y]
    };
    let head_z = r.height - r.head_radius;
    let torso_z0 = r.leg_height + r.pelvis_height;
    let torso_z1 = head_z - r.head_radius * 0.8;
    for side in [-1.0, 1.0] {
        out.push(Primitive {
            shape: Shape::Cylinder {
                centre: at(0.0, side * r.leg_spacing / 2.0),
                radius: r.leg_radius,
                z0: 0.0,
                z1: r.leg_height,
            },
            material: Material { band: Some(([0.0, 0.035], dark)), ..plain },
            class: PixelClass::Robot,
        });
        let arm = at(0.0, side * (r.torso_width + r.arm_width) / 2.0);
        let arm_z = [torso_z0 + 0.02, torso_z1];
        out.push(Primitive {
            shape: Shape::Box {
                centre: [arm[0], arm[1], (arm_z[0] + arm_z[1]) / 2.0],
                half: [r.arm_width / 2.0, r.arm_width / 2.0, (arm_z[1] - arm_z[0]) / 2.0],
                cos,
                sin,
            },
            material: Material { band: Some(([arm_z[0], arm_z[0] + 0.04], dark)), ..plain },
            class: PixelClass::Robot,
        });
    }
    let c = at(0.0, 0.0);
    out.push(Primitive {
        shape: Shape::Box {
            centre: [c[0], c[1], r.leg_height + r.pelvis_height / 2.0],
            half: [r.torso_depth / 2.0, r.torso_width / 2.0, r.pelvis_height / 2.0],
            cos,
            sin,
        },
        material: Material { base: dark, ..plain },
        class: PixelClass::Robot,
    });
    out.push(Primitive {
        shape: Shape::Box {
            centre: [c[0], c[1], (torso_z0 + torso_z1) / 2.0],
            half: [r.torso_depth / 2.0, r.torso_width / 2.0, (torso_z1 - torso_z0) / 2.0],
            cos,
            sin,
        },
        material: Material { band: Some((r.jersey, team)), ..plain },
        class: PixelClass::Robot,
    });
    out.push(Primitive {
        shape: Shape::Sphere { centre: [c[0], c[1], head_z], radius: r.head_radius },
        material: Material { band: Some((r.eye_band, dark)), ..plain },
        class: PixelClass::Robot,
    });
}
