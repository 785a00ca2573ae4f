//! The distance look-up table of the field lines (thesis §2.2.1.4, Fig. 2.6,
//! and §4.4): for every node of a regular grid over the field and its
//! border, the distance to the nearest painted marking. Localization reads
//! distance and gradient by bilinear interpolation, so that matching a line
//! point costs four table reads instead of a search over the markings.

use crate::frames::{Field, Point2, Vec2};
use crate::league::{LeagueProfile, LineFeature};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DistanceMapParams {
    /// Spacing of the table's nodes, m; at most [`DistanceMap::MAX_RESOLUTION`].
    pub resolution: f64,
    /// How far beyond the carpet's edge the table still reaches, m; farther
    /// queries read the nearest edge of the table.
    pub margin: f64,
}

/// Distance and its gradient at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DistanceSample {
    /// To the nearest marking, m.
    pub distance: f64,
    /// Of the interpolated distance, per metre: points away from the lines.
    pub gradient: Vec2<Field>,
}

/// Distances to the field lines on a grid whose nodes lie at whole multiples
/// of the resolution from the centre, so that the straight lines of a
/// metric field fall on nodes.
#[derive(Clone, Debug)]
pub struct DistanceMap {
    /// Field coordinates of node (0, 0), the table's lowest x and y.
    x0: f64,
    y0: f64,
    resolution: f64,
    inverse_resolution: f64,
    nx: usize,
    ny: usize,
    /// Highest node index along x and y, as a grid coordinate.
    last_x: f64,
    last_y: f64,
    /// Row-major (y rows of x nodes).
    values: Vec<f32>,
}

impl DistanceMap {
    /// The coarsest table the localization accepts, m (issue 3: ≤ 5 cm).
    pub const MAX_RESOLUTION: f64 = 0.05;

    pub fn new(profile: &LeagueProfile, params: &DistanceMapParams) -> Self {
        let features = profile.line_features();
        let resolution = params.resolution;
        let reach_x = profile.half_length() + profile.field.border + params.margin;
        let reach_y = profile.half_width() + profile.field.border + params.margin;
        let half_nodes_x = (reach_x / resolution).ceil() as usize;
        let half_nodes_y = (reach_y / resolution).ceil() as usize;
        let (nx, ny) = (2 * half_nodes_x + 1, 2 * half_nodes_y + 1);
        let x0 = -(half_nodes_x as f64) * resolution;
        let y0 = -(half_nodes_y as f64) * resolution;
        let mut values = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let p = Point2::new(x0 + i as f64 * resolution, y0 + j as f64 * resolution);
                values.push(nearest_distance(&features, p) as f32);
            }
        }
        DistanceMap {
            x0,
            y0,
            resolution,
            inverse_resolution: 1.0 / resolution,
            nx,
            ny,
            last_x: (nx - 1) as f64,
            last_y: (ny - 1) as f64,
            values,
        }
    }

    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// The field area the table covers: lowest and highest corner.
    pub fn extent(&self) -> (Point2<Field>, Point2<Field>) {
        let far = |n: usize| (n - 1) as f64 * self.resolution;
        (Point2::new(self.x0, self.y0), Point2::new(self.x0 + far(self.nx), self.y0 + far(self.ny)))
    }

    /// Cell of `p` (clamped to the table) and the position inside it, 0..1.
    #[inline]
    fn cell(&self, x: f64, y: f64) -> (usize, f64, f64) {
        // Clamped first, so truncation is the floor (and cheaper than `floor`).
        let gx = ((x - self.x0) * self.inverse_resolution).clamp(0.0, self.last_x);
        let gy = ((y - self.y0) * self.inverse_resolution).clamp(0.0, self.last_y);
        let (ix, iy) = ((gx as usize).min(self.nx - 2), (gy as usize).min(self.ny - 2));
        (iy * self.nx + ix, gx - ix as f64, gy - iy as f64)
    }

    #[inline]
    fn corners(&self, k: usize) -> [f64; 4] {
        let v = &self.values;
        [v[k] as f64, v[k + 1] as f64, v[k + self.nx] as f64, v[k + self.nx + 1] as f64]
    }

    /// Interpolated distance to the nearest line at field point (`x`, `y`).
    #[inline]
    pub fn distance_at(&self, x: f64, y: f64) -> f64 {
        let (k, u, v) = self.cell(x, y);
        let [f00, f10, f01, f11] = self.corners(k);
        let bottom = f00 + u * (f10 - f00);
        let top = f01 + u * (f11 - f01);
        bottom + v * (top - bottom)
    }

    /// Interpolated distance and the gradient of the interpolation at (`x`, `y`).
    #[inline]
    pub fn sample_at(&self, x: f64, y: f64) -> (f64, f64, f64) {
        let (k, u, v) = self.cell(x, y);
        let [f00, f10, f01, f11] = self.corners(k);
        let bottom = f00 + u * (f10 - f00);
        let top = f01 + u * (f11 - f01);
        let distance = bottom + v * (top - bottom);
        let gx = ((1.0 - v) * (f10 - f00) + v * (f11 - f01)) * self.inverse_resolution;
        let gy = (top - bottom) * self.inverse_resolution;
        (distance, gx, gy)
    }

    pub fn distance(&self, p: Point2<Field>) -> f64 {
        self.distance_at(p.x, p.y)
    }

    pub fn sample(&self, p: Point2<Field>) -> DistanceSample {
        let (distance, gx, gy) = self.sample_at(p.x, p.y);
        DistanceSample { distance, gradient: Vec2::new(gx, gy) }
    }
}

/// Exact distance to the nearest marking; an arc is skipped when even its
/// full circle is no nearer than the best so far.
fn nearest_distance(features: &[LineFeature], p: Point2<Field>) -> f64 {
    let mut best = f64::INFINITY;
    for f in features {
        if let LineFeature::Arc { centre, radius, .. } = *f
            && (p.distance(centre) - radius).abs() >= best
        {
            continue;
        }
        best = best.min(f.closest_point(p).distance(p));
    }
    best
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::league::tests::msl;
    use crate::math::rng::SimRng;
    use crate::params::tests::agent_params;

    pub(crate) fn msl_map() -> DistanceMap {
        DistanceMap::new(&msl(), &agent_params().localization.map)
    }

    #[test]
    fn shipped_resolution_is_at_most_5_cm() {
        let params = agent_params().localization.map;
        assert!(params.resolution > 0.0 && params.resolution <= DistanceMap::MAX_RESOLUTION);
        assert_eq!(msl_map().resolution(), params.resolution);
    }

    #[test]
    fn table_matches_the_exact_distance_to_the_lines() {
        let profile = msl();
        let features = profile.line_features();
        let map = msl_map();
        let mut rng = SimRng::seeded(4);
        let (mut worst, mut sum) = (0.0f64, 0.0);
        let n = 20_000;
        let reach = (profile.half_length() + profile.field.border, profile.half_width() + profile.field.border);
        for _ in 0..n {
            let p = Point2::new(rng.range(-reach.0, reach.0), rng.range(-reach.1, reach.1));
            let err = (map.distance(p) - profile.distance_to_lines(&features, p)).abs();
            worst = worst.max(err);
            sum += err;
        }
        // Bilinear interpolation of a 1-Lipschitz distance is off by at most
        // half a cell at a line, and far less on average.
        assert!(worst <= map.resolution() * 0.75, "worst {worst} m");
        assert!(sum / n as f64 <= map.resolution() * 0.1, "mean {} m", sum / n as f64);
    }

    #[test]
    fn gradient_points_away_from_the_nearest_line() {
        let map = msl_map();
        // 0.4 m inside the +y touch line, away from other markings.
        let s = map.sample(Point2::new(4.0, 5.6));
        assert!((s.distance - 0.4).abs() < 1e-3, "{s:?}");
        assert!(s.gradient.x.abs() < 1e-4 && (s.gradient.y + 1.0).abs() < 1e-4, "{s:?}");
        // Between the halfway line and the circle, nearer the line.
        let s = map.sample(Point2::new(0.5, 3.3));
        assert!(s.gradient.x > 0.9, "{s:?}");
    }

    #[test]
    fn queries_outside_the_table_are_clamped_to_its_edge() {
        let map = msl_map();
        let (low, high) = map.extent();
        let edge = map.distance(Point2::new(high.x, 0.3));
        assert_eq!(map.distance(Point2::new(high.x + 50.0, 0.3)), edge);
        let corner = map.distance(low);
        assert_eq!(map.distance(Point2::new(low.x - 3.0, low.y - 7.0)), corner);
        assert!(map.sample(Point2::new(1e9, -1e9)).distance.is_finite());
    }
}
