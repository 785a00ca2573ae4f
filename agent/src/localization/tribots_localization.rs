//! Tribots localization (thesis §2.2.1.4 after Lauer et al. [24], and §4.4):
//! self-localization as the minimisation of a robust error between the seen
//! line points and the field lines of a distance look-up table, by RPROP
//! over (x, y, θ).
//!
//! - **Error:** e = 1 − c²/(c² + d²) per point, d read from the
//!   [`DistanceMap`]: a point far from every line costs at most 1, so
//!   outliers cannot drag the pose.
//! - **Tracking:** each cycle RPROP starts from the pose odometry predicts
//!   and from four poses one robot diameter away from it (±x, ±y); the best
//!   minimum is the visual estimate.
//! - **Reliability and fusion:** the error's curvature at the minimum says
//!   how well each direction is determined (a single line fixes only its
//!   normal); the visual estimate is fused with the odometry prediction in
//!   information form, the "stochastic sensor fusion" of §4.4. The quality
//!   reported is 1 − the mean point error at the final pose (1: every point
//!   on a line).
//! - **Global localization:** at start and when lost, a grid of positions ×
//!   headings is scored and its best candidates refined by RPROP. A trusted
//!   heading sensor limits the headings to its acceptance area; otherwise
//!   every heading is tried and the sensor only picks between a pose and its
//!   mirror image.
//! - **Heading sensor (Fig. 4.31):** see [`HeadingCheck`]: near ±180° the
//!   pose is mirrored; outside the acceptance area for 10 cycles, or with a
//!   persistently poor fit, the robot is lost and localizes globally. If
//!   even the global search disagrees with the sensor, the sensor is
//!   distrusted until it agrees again (a drifted IMU must not keep the robot
//!   lost); meanwhile a good fit is still fed back so that the IMU can
//!   recalibrate against its compass (§4.4.1).

use crate::frames::{Field, Point2, Pose2, Robot, Twist2, wrap_angle};
use crate::league::LeagueProfile;
use crate::localization::distance_map::DistanceMap;
use crate::localization::heading_check::{HeadingCheck, HeadingCheckParams, HeadingVerdict};
use crate::localization::{LocalizationInput, PoseEstimate, subsample};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};
use std::sync::Arc;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TribotsParams {
    /// Width c of the robust error 1 − c²/(c² + d²), m.
    pub error_width: f64,
    /// A fit with a quality below this ...
    pub lost_below_quality: f64,
    /// ... for this many cycles in a row means lost.
    pub lost_after_poor_cycles: usize,
    /// A distrusted heading sensor is trusted again once it comes this close
    /// to the pose, rad: well inside the acceptance area, so that a sensor
    /// drifting along its edge does not flip between trusted and not.
    pub retrust_heading_error: f64,
    pub rprop: RpropParams,
    pub fusion: FusionParams,
    pub global: GlobalSearchParams,
}

/// Resilient backpropagation (Riedmiller & Braun), one step size per axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RpropParams {
    /// From the predicted pose, per cycle.
    pub iterations: usize,
    /// From each of the four poses around it: they only need to show a
    /// clearly better minimum, not refine it.
    pub alternative_iterations: usize,
    pub initial_step_position: f64,
    pub initial_step_heading: f64,
    pub min_step_position: f64,
    pub min_step_heading: f64,
    pub max_step_position: f64,
    pub max_step_heading: f64,
    /// Step growth while the gradient keeps its sign (η⁺ > 1) ...
    pub increase: f64,
    /// ... and shrinkage when it flips (0 < η⁻ < 1).
    pub decrease: f64,
}

/// Fusion of the visual estimate with the odometry prediction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FusionParams {
    /// Odometry error per unit of motion (relative standard deviation).
    pub odometry_noise: f64,
    /// Prediction noise added every cycle, m and rad.
    pub process_noise_position: f64,
    pub process_noise_heading: f64,
    /// σ(r) = a·r² + b·r + c of a line point at range r, m (thesis eq. 4.3).
    pub point_noise_poly: [f64; 3],
    /// Fraction of the points' information credited: neighbouring points
    /// and the table's interpolation share errors, so they are not independent.
    pub information_scale: f64,
    /// Standard deviation given to a pose found by global localization.
    pub reset_std_position: f64,
    pub reset_std_heading: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GlobalSearchParams {
    /// Spacing of the candidate positions over the field, m.
    pub grid_step: f64,
    /// Spacing of the candidate headings, rad.
    pub heading_step: f64,
    /// Points that score each candidate.
    pub score_points: usize,
    /// Wider error width for scoring and the first refinement, m.
    pub error_width: f64,
    /// Best-scoring candidates that RPROP refines.
    pub candidates: usize,
    /// RPROP iterations with the wide and then the normal error width.
    pub coarse_iterations: usize,
    pub fine_iterations: usize,
    /// Cycles to wait before searching again after a search found nothing good.
    pub retry_after_cycles: usize,
}

type Mat3 = [[f64; 3]; 3];

/// The tracked belief: pose and its covariance (x, y, θ).
#[derive(Clone, Copy, Debug)]
struct Track {
    pose: Pose2,
    covariance: Mat3,
}

/// One pose's fit to the points.
#[derive(Clone, Copy, Debug)]
struct Fit {
    pose: Pose2,
    /// Sum of the point errors.
    error: f64,
}

pub struct TribotsLocalization {
    params: TribotsParams,
    map: Arc<DistanceMap>,
    check: HeadingCheck,
    min_points: usize,
    max_points: usize,
    /// One robot diameter: how far the four extra tracking starts lie.
    start_offset: f64,
    field_half: (f64, f64),
    track: Option<Track>,
    /// Last pose given out, carried by odometry while there is no track.
    dead_reckoning: Pose2,
    poor_cycles: usize,
    /// Cycles left before a failed global search may run again.
    retry_wait: usize,
    heading_trusted: bool,
    points: Vec<Point2<Robot>>,
    used_points: Vec<Point2<Field>>,
}

impl TribotsLocalization {
    pub fn new(
        params: TribotsParams,
        heading: HeadingCheckParams,
        map: Arc<DistanceMap>,
        profile: &LeagueProfile,
        min_points: usize,
        max_points: usize,
    ) -> Self {
        Self {
            params,
            map,
            check: HeadingCheck::new(heading),
            min_points,
            max_points,
            start_offset: 2.0 * profile.robot.radius,
            field_half: (profile.half_length(), profile.half_width()),
            track: None,
            dead_reckoning: Pose2::default(),
            poor_cycles: 0,
            retry_wait: 0,
            heading_trusted: true,
            points: Vec::new(),
            used_points: Vec::new(),
        }
    }

    /// The line points of the last cycle, in the field frame at the pose given out.
    pub fn used_points(&self) -> &[Point2<Field>] {
        &self.used_points
    }

    /// Starts tracking from `pose`, as if a global search had found it.
    pub fn reset_to(&mut self, pose: Pose2) {
        self.track = Some(Track { pose, covariance: self.reset_covariance() });
        self.dead_reckoning = pose;
        self.poor_cycles = 0;
        self.check.reset();
    }

    /// Forgets the track: the next cycle with enough points localizes globally.
    pub fn forget(&mut self) {
        self.track = None;
        self.retry_wait = 0;
    }

    pub fn cycle(&mut self, input: &LocalizationInput<'_>) -> PoseEstimate {
        subsample(input.line_points, self.max_points, &mut self.points);
        let points = std::mem::take(&mut self.points);
        let enough = points.len() >= self.min_points;
        let sensor = input.heading;
        let mut relocalized = false;
        let mut mirrored = false;
        let mut lost = false;

        let mut track = match self.track {
            Some(t) => {
                let predicted = self.predict(t, input.odometry);
                Some(if enough { self.track_step(&points, predicted) } else { predicted })
            }
            None => None,
        };
        if let Some(t) = track.as_mut() {
            let quality = self.quality(&points, t.pose);
            if enough {
                self.poor_cycles = if quality < self.params.lost_below_quality { self.poor_cycles + 1 } else { 0 };
            }
            if self.heading_trusted {
                match self.check.check(t.pose.heading, sensor) {
                    HeadingVerdict::Mirror => {
                        t.pose = t.pose.mirrored();
                        mirrored = true;
                    }
                    HeadingVerdict::Disagree { lost: true } => lost = true,
                    _ => {}
                }
            } else if wrap_angle(sensor - t.pose.heading).abs() <= self.params.retrust_heading_error {
                self.heading_trusted = true;
                self.check.reset();
            }
            if self.poor_cycles >= self.params.lost_after_poor_cycles {
                lost = true;
            }
        } else {
            lost = true;
        }
        if lost {
            track = None;
            self.poor_cycles = 0;
            self.check.reset();
            if enough && self.retry_wait == 0 {
                match self.global(&points, sensor) {
                    Some(found) => {
                        track = Some(found);
                        relocalized = true;
                    }
                    None => self.retry_wait = self.params.global.retry_after_cycles,
                }
            } else {
                self.retry_wait = self.retry_wait.saturating_sub(1);
            }
        }
        self.track = track;
        let pose = match track {
            Some(t) => t.pose,
            None => self.dead_reckoning.moved_by(input.odometry),
        };
        self.dead_reckoning = pose;
        let quality = self.quality(&points, pose);
        self.used_points.clear();
        self.used_points.extend(points.iter().map(|&p| pose.to_field(p)));
        let heading_feedback = if track.is_none() {
            None
        } else if self.heading_trusted {
            self.check.agrees(pose.heading, sensor).then_some(pose.heading)
        } else {
            (enough && quality >= self.params.lost_below_quality).then_some(pose.heading)
        };
        self.points = points;
        PoseEstimate {
            pose,
            quality,
            points: self.points.len(),
            lost: lost || track.is_none(),
            relocalized,
            mirrored,
            heading_feedback,
        }
    }

    fn reset_covariance(&self) -> Mat3 {
        let f = &self.params.fusion;
        diagonal([f.reset_std_position.powi(2), f.reset_std_position.powi(2), f.reset_std_heading.powi(2)])
    }

    /// The odometry prediction and its grown covariance.
    fn predict(&self, t: Track, odometry: Twist2) -> Track {
        let f = &self.params.fusion;
        let moved = odometry.vx.hypot(odometry.vy);
        let sp = f.process_noise_position + f.odometry_noise * moved;
        let sh = f.process_noise_heading + f.odometry_noise * odometry.omega.abs();
        let mut covariance = t.covariance;
        covariance[0][0] += sp * sp;
        covariance[1][1] += sp * sp;
        covariance[2][2] += sh * sh;
        Track { pose: t.pose.moved_by(odometry), covariance }
    }

    /// RPROP from the prediction and four poses around it; the best minimum
    /// fused with the prediction.
    fn track_step(&self, points: &[Point2<Robot>], predicted: Track) -> Track {
        let c2 = self.params.error_width.powi(2);
        let r = &self.params.rprop;
        let steps = [r.initial_step_position, r.initial_step_position, r.initial_step_heading];
        let base = predicted.pose;
        let o = self.start_offset;
        let mut best = self.rprop(points, base, c2, steps, r.iterations);
        for (dx, dy) in [(o, 0.0), (-o, 0.0), (0.0, o), (0.0, -o)] {
            let start = Pose2 { position: base.position + crate::frames::Vec2::new(dx, dy), heading: base.heading };
            let fit = self.rprop(points, start, c2, steps, r.alternative_iterations);
            if fit.error < best.error {
                best = self.rprop(points, fit.pose, c2, steps, r.iterations);
            }
        }
        self.fuse(points, predicted, best.pose)
    }

    /// Information-form fusion of the prediction with the visual estimate
    /// `visual`, whose information comes from the error's curvature there.
    fn fuse(&self, points: &[Point2<Robot>], predicted: Track, visual: Pose2) -> Track {
        let f = &self.params.fusion;
        let c2 = self.params.error_width.powi(2);
        let (s, co) = visual.heading.sin_cos();
        let mut info = [[0.0; 3]; 3];
        for p in points {
            let (ax, ay) = (co * p.x - s * p.y, s * p.x + co * p.y);
            let (d, gx, gy) = self.map.sample_at(visual.position.x + ax, visual.position.y + ay);
            let norm = gx.hypot(gy);
            if norm < 1e-9 {
                continue;
            }
            let (nx, ny) = (gx / norm, gy / norm);
            let j = [nx, ny, nx * -ay + ny * ax];
            let robust = c2 / (c2 + d * d);
            let [a, b, c] = f.point_noise_poly;
            let range = p.x.hypot(p.y);
            let sigma = (a * range * range + b * range + c).max(1e-3);
            let w = f.information_scale * robust * robust / (sigma * sigma);
            for (row, jr) in info.iter_mut().zip(j) {
                for (cell, jc) in row.iter_mut().zip(j) {
                    *cell += w * jr * jc;
                }
            }
        }
        let Some(prior_info) = invert(predicted.covariance) else { return predicted };
        let posterior_info = add(prior_info, info);
        let Some(covariance) = invert(posterior_info) else { return predicted };
        let pred = predicted.pose;
        let innovation = [
            visual.position.x - pred.position.x,
            visual.position.y - pred.position.y,
            wrap_angle(visual.heading - pred.heading),
        ];
        let delta = mul(covariance, mul(info, innovation));
        Track {
            pose: Pose2::new(pred.position.x + delta[0], pred.position.y + delta[1], pred.heading + delta[2]),
            covariance,
        }
    }

    /// Sum of the robust point errors at `pose` and its gradient.
    fn error_and_gradient(&self, points: &[Point2<Robot>], pose: [f64; 3], c2: f64) -> (f64, [f64; 3]) {
        let (s, co) = pose[2].sin_cos();
        let mut error = 0.0;
        let mut g = [0.0; 3];
        for p in points {
            let (ax, ay) = (co * p.x - s * p.y, s * p.x + co * p.y);
            let (d, gx, gy) = self.map.sample_at(pose[0] + ax, pose[1] + ay);
            let den = c2 + d * d;
            error += d * d / den;
            // de/dd of d²/(c² + d²), chained through the table's gradient.
            let de = 2.0 * d * c2 / (den * den);
            g[0] += de * gx;
            g[1] += de * gy;
            g[2] += de * (gx * -ay + gy * ax);
        }
        (error, g)
    }

    fn error(&self, points: &[Point2<Robot>], pose: Pose2, c2: f64) -> f64 {
        let (s, co) = pose.heading.sin_cos();
        points
            .iter()
            .map(|p| {
                let d =
                    self.map.distance_at(pose.position.x + co * p.x - s * p.y, pose.position.y + s * p.x + co * p.y);
                d * d / (c2 + d * d)
            })
            .sum()
    }

    /// 1 − the mean point error at `pose`; 0 without points.
    fn quality(&self, points: &[Point2<Robot>], pose: Pose2) -> f64 {
        if points.is_empty() {
            return 0.0;
        }
        1.0 - self.error(points, pose, self.params.error_width.powi(2)) / points.len() as f64
    }

    /// RPROP (the iRPROP⁻ variant: a flipped gradient shrinks the step and
    /// skips the move) from `start`; returns the best pose evaluated.
    fn rprop(&self, points: &[Point2<Robot>], start: Pose2, c2: f64, mut steps: [f64; 3], iterations: usize) -> Fit {
        let r = &self.params.rprop;
        let min = [r.min_step_position, r.min_step_position, r.min_step_heading];
        let max = [r.max_step_position, r.max_step_position, r.max_step_heading];
        let mut x = [start.position.x, start.position.y, start.heading];
        let mut previous = [0.0; 3];
        let mut best = Fit { pose: start, error: f64::INFINITY };
        for _ in 0..=iterations {
            let (error, mut g) = self.error_and_gradient(points, x, c2);
            if error < best.error {
                best = Fit { pose: Pose2::new(x[0], x[1], x[2]), error };
            }
            for k in 0..3 {
                let turn = g[k] * previous[k];
                if turn > 0.0 {
                    steps[k] = (steps[k] * r.increase).min(max[k]);
                } else if turn < 0.0 {
                    steps[k] = (steps[k] * r.decrease).max(min[k]);
                    g[k] = 0.0;
                }
                if g[k] > 0.0 {
                    x[k] -= steps[k];
                } else if g[k] < 0.0 {
                    x[k] += steps[k];
                }
                previous[k] = g[k];
            }
        }
        best
    }

    /// Candidate headings: the sensor's acceptance area, or the whole circle.
    fn headings(&self, sensor: f64, around_sensor: bool) -> Vec<f64> {
        let step = self.params.global.heading_step;
        if around_sensor {
            let k = (self.check.params().acceptance_half_angle / step).floor() as i64;
            (-k..=k).map(|i| wrap_angle(sensor + i as f64 * step)).collect()
        } else {
            let n = (TAU / step).round().max(1.0) as usize;
            (0..n).map(|i| wrap_angle(sensor + i as f64 * TAU / n as f64)).collect()
        }
    }

    /// Global localization; `None` when even the best pose fits poorly.
    fn global(&mut self, points: &[Point2<Robot>], sensor: f64) -> Option<Track> {
        if self.heading_trusted
            && let Some((pose, quality)) = self.search(points, sensor, true)
            && quality >= self.params.lost_below_quality
        {
            return Some(self.found(pose));
        }
        let (mut pose, quality) = self.search(points, sensor, false)?;
        // The field looks the same rotated by 180°: the sensor picks the half.
        if wrap_angle(sensor - pose.heading).abs() > PI / 2.0 {
            pose = pose.mirrored();
        }
        if quality < self.params.lost_below_quality {
            return None;
        }
        if !self.check.agrees(pose.heading, sensor) {
            self.heading_trusted = false;
        }
        Some(self.found(pose))
    }

    fn found(&mut self, pose: Pose2) -> Track {
        self.check.reset();
        self.poor_cycles = 0;
        Track { pose, covariance: self.reset_covariance() }
    }

    /// Best pose of the grid search and its quality.
    fn search(&self, points: &[Point2<Robot>], sensor: f64, around_sensor: bool) -> Option<(Pose2, f64)> {
        let g = &self.params.global;
        let mut sparse = Vec::new();
        subsample(points, g.score_points, &mut sparse);
        if sparse.is_empty() {
            return None;
        }
        let wide = g.error_width.powi(2);
        let headings = self.headings(sensor, around_sensor);
        let (hl, hw) = self.field_half;
        let nx = (2.0 * hl / g.grid_step).floor() as usize;
        let ny = (2.0 * hw / g.grid_step).floor() as usize;
        let (x0, y0) = (-(nx as f64) * g.grid_step / 2.0, -(ny as f64) * g.grid_step / 2.0);
        // The best few, worst last.
        let mut best: Vec<Fit> = Vec::with_capacity(g.candidates + 1);
        for i in 0..=nx {
            for j in 0..=ny {
                for &h in &headings {
                    let pose = Pose2::new(x0 + i as f64 * g.grid_step, y0 + j as f64 * g.grid_step, h);
                    let error = self.error(&sparse, pose, wide);
                    if best.len() < g.candidates || error < best[best.len() - 1].error {
                        let at = best.partition_point(|f| f.error <= error);
                        best.insert(at, Fit { pose, error });
                        best.truncate(g.candidates);
                    }
                }
            }
        }
        let fine = self.params.error_width.powi(2);
        let coarse_steps = [g.grid_step / 4.0, g.grid_step / 4.0, g.heading_step / 4.0];
        let r = &self.params.rprop;
        let fine_steps = [r.initial_step_position, r.initial_step_position, r.initial_step_heading];
        best.iter()
            .map(|c| {
                let rough = self.rprop(&sparse, c.pose, wide, coarse_steps, g.coarse_iterations);
                self.rprop(points, rough.pose, fine, fine_steps, g.fine_iterations)
            })
            .min_by(|a, b| a.error.total_cmp(&b.error))
            .map(|f| (f.pose, self.quality(points, f.pose)))
    }
}

fn diagonal(d: [f64; 3]) -> Mat3 {
    [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]
}

fn add(a: Mat3, b: Mat3) -> Mat3 {
    let mut out = a;
    for (row, brow) in out.iter_mut().zip(b) {
        for (cell, bc) in row.iter_mut().zip(brow) {
            *cell += bc;
        }
    }
    out
}

fn mul(a: Mat3, v: [f64; 3]) -> [f64; 3] {
    a.map(|row| row[0] * v[0] + row[1] * v[1] + row[2] * v[2])
}

/// Inverse by the adjugate; `None` when singular.
fn invert(m: Mat3) -> Option<Mat3> {
    let c = |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    let adj = [
        [c(1, 2, 1, 2), -c(0, 2, 1, 2), c(0, 1, 1, 2)],
        [-c(1, 2, 0, 2), c(0, 2, 0, 2), -c(0, 1, 0, 2)],
        [c(1, 2, 0, 1), -c(0, 2, 0, 1), c(0, 1, 0, 1)],
    ];
    let det = m[0][0] * adj[0][0] + m[0][1] * adj[1][0] + m[0][2] * adj[2][0];
    if !det.is_finite() || det.abs() <= f64::MIN_POSITIVE {
        return None;
    }
    Some(adj.map(|row| row.map(|v| v / det)))
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::league::tests::msl;
    use crate::localization::tests::seen_from;
    use crate::math::rng::SimRng;
    use crate::params::tests::agent_params;

    fn localizer_with(tune: impl FnOnce(&mut TribotsParams)) -> TribotsLocalization {
        let profile = msl();
        let params = agent_params().localization;
        let mut tribots = params.tribots.clone();
        tune(&mut tribots);
        let map = Arc::new(DistanceMap::new(&profile, &params.map));
        TribotsLocalization::new(tribots, params.heading.clone(), map, &profile, params.min_points, params.max_points)
    }

    fn localizer() -> TribotsLocalization {
        localizer_with(|_| {})
    }

    /// Line points seen from `pose` with the thesis' range noise σ(d) (eq. 4.3).
    fn noisy_seen_from(pose: Pose2, rng: &mut SimRng) -> Vec<Point2<Robot>> {
        let [a, b, c] = agent_params().localization.tribots.fusion.point_noise_poly;
        seen_from(&msl(), pose)
            .into_iter()
            .map(|p| {
                let r = p.x.hypot(p.y);
                let k = 1.0 + rng.gaussian(a * r * r + b * r + c) / r;
                Point2::new(p.x * k, p.y * k)
            })
            .collect()
    }

    fn still(points: &[Point2<Robot>], heading: f64) -> LocalizationInput<'_> {
        LocalizationInput { odometry: Twist2::ZERO, heading, line_points: points }
    }

    #[test]
    fn rprop_converges_from_a_perturbed_pose() {
        let t = localizer();
        let mut rng = SimRng::seeded(1);
        for truth in [Pose2::new(-3.0, 1.5, 0.4), Pose2::new(6.0, -4.0, -2.5), Pose2::new(0.5, 0.2, 1.6)] {
            let mut points = Vec::new();
            subsample(&noisy_seen_from(truth, &mut rng), 48, &mut points);
            let start = Pose2::new(truth.position.x + 0.2, truth.position.y - 0.15, truth.heading + 0.08);
            let r = &t.params.rprop;
            let steps = [r.initial_step_position, r.initial_step_position, r.initial_step_heading];
            let fit = t.rprop(&points, start, t.params.error_width.powi(2), steps, 40);
            assert!(fit.pose.position.distance(truth.position) < 0.04, "{truth:?} -> {:?}", fit.pose);
            assert!(wrap_angle(fit.pose.heading - truth.heading).abs() < 0.01, "{truth:?} -> {:?}", fit.pose);
            assert!(fit.error < t.error(&points, start, t.params.error_width.powi(2)));
        }
    }

    #[test]
    fn tracking_follows_a_driving_robot() {
        let mut t = localizer();
        let mut rng = SimRng::seeded(2);
        let mut truth = Pose2::new(-6.0, -2.0, 0.3);
        t.reset_to(truth);
        let step = Twist2 { vx: 0.08, vy: 0.02, omega: 0.02 };
        let mut worst = 0.0f64;
        for _ in 0..150 {
            truth = truth.moved_by(step);
            let points = noisy_seen_from(truth, &mut rng);
            // Slipping wheels: odometry 10 % short.
            let odometry = step.scaled(0.9);
            let e = t.cycle(&LocalizationInput { odometry, heading: truth.heading, line_points: &points });
            worst = worst.max(e.pose.position.distance(truth.position));
            assert!(!e.lost && e.quality > 0.8, "{e:?}");
            assert_eq!(e.heading_feedback, Some(e.pose.heading));
        }
        assert!(worst < 0.06, "worst {worst} m");
    }

    #[test]
    fn first_pose_comes_from_the_global_search() {
        let mut rng = SimRng::seeded(3);
        for (truth, sensor_error) in
            [(Pose2::new(4.2, -2.1, -1.0), 0.0), (Pose2::new(-7.5, 4.0, 2.8), 0.35), (Pose2::new(1.0, 0.5, 0.0), -0.3)]
        {
            let mut t = localizer();
            let points = noisy_seen_from(truth, &mut rng);
            let e = t.cycle(&still(&points, truth.heading + sensor_error));
            assert!(e.relocalized && e.lost, "{e:?}");
            assert!(e.pose.position.distance(truth.position) < 0.1, "{truth:?}: {:?}", e.pose);
            assert!(wrap_angle(e.pose.heading - truth.heading).abs() < 0.03, "{truth:?}: {:?}", e.pose);
            let e = t.cycle(&still(&points, truth.heading + sensor_error));
            assert!(!e.lost && !e.relocalized, "{e:?}");
        }
    }

    #[test]
    fn a_heading_error_near_180_degrees_mirrors_the_pose() {
        let mut t = localizer();
        let truth = Pose2::new(3.0, 2.0, 0.7);
        let points = seen_from(&msl(), truth);
        // Tracking the mirror image, which fits the lines just as well.
        t.reset_to(truth.mirrored());
        let e = t.cycle(&still(&points, truth.heading));
        assert!(e.mirrored && !e.lost, "{e:?}");
        assert!(e.pose.position.distance(truth.position) < 0.05, "{:?}", e.pose);
        let e = t.cycle(&still(&points, truth.heading));
        assert!(!e.mirrored && e.pose.position.distance(truth.position) < 0.05);
    }

    #[test]
    fn ten_cycles_outside_the_acceptance_area_mean_lost_then_global_localization() {
        // Only the heading may declare it lost here.
        let mut t = localizer_with(|p| p.lost_after_poor_cycles = usize::MAX);
        let lost_after = agent_params().localization.heading.lost_after_cycles;
        let truth = Pose2::new(-4.0, -1.0, 0.2);
        let points = seen_from(&msl(), truth);
        // A wrong belief, a quarter turn off the (right) heading sensor.
        t.reset_to(Pose2::new(2.0, 3.0, truth.heading + std::f64::consts::FRAC_PI_2));
        for cycle in 1..lost_after {
            let e = t.cycle(&still(&points, truth.heading));
            assert!(!e.lost && !e.relocalized, "cycle {cycle}: {e:?}");
            assert_eq!(e.heading_feedback, None, "a discrepancy feeds nothing back");
        }
        let e = t.cycle(&still(&points, truth.heading));
        assert!(e.lost && e.relocalized, "{e:?}");
        assert!(e.pose.position.distance(truth.position) < 0.05, "{:?}", e.pose);
        assert_eq!(e.heading_feedback, Some(e.pose.heading));
    }

    #[test]
    fn a_persistently_poor_fit_means_lost() {
        let mut t = localizer();
        let poor_after = agent_params().localization.tribots.lost_after_poor_cycles;
        let mut rng = SimRng::seeded(4);
        let before = Pose2::new(-4.2, 1.2, 0.0);
        t.reset_to(before);
        // Carried off with the same heading: only the fit can tell.
        let truth = Pose2::new(2.5, -3.0, 0.1);
        let mut relocalized_at = None;
        for cycle in 1..=poor_after + 2 {
            let points = noisy_seen_from(truth, &mut rng);
            let e = t.cycle(&still(&points, truth.heading));
            if e.relocalized {
                relocalized_at = Some(cycle);
                assert!(e.pose.position.distance(truth.position) < 0.1, "{:?}", e.pose);
            }
        }
        assert_eq!(relocalized_at, Some(poor_after));
    }

    #[test]
    fn a_sensor_that_even_the_global_search_contradicts_is_distrusted() {
        let mut t = localizer();
        let truth = Pose2::new(5.0, 1.0, -0.5);
        let points = seen_from(&msl(), truth);
        // A drifted IMU, 70° off: outside the acceptance area, far from a mirror.
        let sensor = truth.heading + 70f64.to_radians();
        for cycle in 0..30 {
            let e = t.cycle(&still(&points, sensor));
            assert!(e.pose.position.distance(truth.position) < 0.05, "cycle {cycle}: {e:?}");
            assert_eq!(e.relocalized, cycle == 0, "cycle {cycle}: {e:?}");
            // The IMU still hears the pose, so it can recalibrate to its compass.
            assert_eq!(e.heading_feedback, Some(e.pose.heading));
        }
        assert!(!t.heading_trusted);
        // Back at the edge of the acceptance area it stays distrusted; well
        // inside, it is trusted again.
        t.cycle(&still(&points, truth.heading + 40f64.to_radians()));
        assert!(!t.heading_trusted);
        t.cycle(&still(&points, truth.heading));
        assert!(t.heading_trusted);
    }

    #[test]
    fn without_lines_odometry_carries_the_pose() {
        let mut t = localizer();
        t.reset_to(Pose2::new(0.0, 0.0, 0.0));
        let e = t.cycle(&LocalizationInput {
            odometry: Twist2 { vx: 0.5, vy: 0.0, omega: 0.0 },
            heading: 0.0,
            line_points: &[],
        });
        assert!((e.pose.position.x - 0.5).abs() < 1e-9 && !e.lost);
        assert_eq!(e.quality, 0.0);
        assert!(t.used_points().is_empty());
    }

    #[test]
    fn inverse_of_a_3x3_matrix() {
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, -0.2], [0.5, -0.2, 2.0]];
        let inv = invert(m).unwrap();
        for (r, row) in m.iter().enumerate() {
            let product = mul(inv, *row);
            // Row r of m times the inverse (symmetric here) is the unit row r.
            for (c, v) in product.iter().enumerate() {
                assert!((v - if r == c { 1.0 } else { 0.0 }).abs() < 1e-12, "{product:?}");
            }
        }
        assert_eq!(invert([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 0.0, 1.0]]), None);
    }
}
