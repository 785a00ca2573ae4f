//! Laser range lob analyzer (thesis §6.1.4): a laser range finder scans the
//! vertical plane a lob is kicked in, and the ball's parabola is measured
//! from its scans.
//!
//! 1. The first scans, taken before the kick with the plane clear of moving
//!    objects, give the background: the median range of each beam.
//! 2. A return clearly nearer than its beam's background is foreground.
//! 3. Foreground points are clustered by distance; a cluster no wider than
//!    the ball is the ball.
//! 4. The points lie on the near side of the ball, so the centre lies one
//!    ball radius beyond them, away from the laser: along the ray through
//!    the middle of the cluster, each point at ray offset δ and range ρ puts
//!    the centre at ρ·cos δ + √(r² − ρ²·sin² δ) (for the middle point,
//!    ρ + r: the thesis' projection); the median of these is taken.
//! 5. A parabola is fitted by least squares to the centres of the first arc
//!    (up to the first bounce); the lob distance D is between the points where
//!    the ball's bottom meets the ground and the height H is its apex's.
//!
//! The laser frame [`LaserPlane`] has its origin at the laser, x horizontal
//! along the kick, y up; beam angles are counter-clockwise from x.

use crate::frames::{Frame, Point2, Vec2};
use crate::kick::kick_power::{KickSetpoint, KickTable, KickTableError};
use crate::math::polynomial_fit::{eval_polynomial, fit_polynomial};
use serde::{Deserialize, Serialize};

/// The laser's scan plane: origin at the laser, x along the kick, y up.
#[derive(Clone, Copy, Default, Debug, PartialEq, Eq)]
pub struct LaserPlane;
impl Frame for LaserPlane {}

/// One sweep of the laser: a range per beam, `None` where nothing answered.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LaserScan {
    /// s.
    pub time: f64,
    /// m, one per beam.
    pub ranges: Vec<Option<f64>>,
}

/// A capture: the beam layout, the set-up, and the scans in time order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LaserRecording {
    /// Angle of beam 0, rad.
    pub angle_min: f64,
    /// Angle between neighbouring beams, rad.
    pub angle_step: f64,
    /// Height of the laser above the ground, measured at set-up, m.
    pub mount_height: f64,
    pub scans: Vec<LaserScan>,
}

impl LaserRecording {
    pub fn beam_angle(&self, beam: usize) -> f64 {
        self.angle_min + beam as f64 * self.angle_step
    }
    /// The point a beam's return marks, in the laser frame.
    pub fn point(&self, beam: usize, range: f64) -> Point2<LaserPlane> {
        Point2::origin() + Vec2::from_angle(self.beam_angle(beam)) * range
    }
    /// Height of the ground in the laser frame, m.
    pub fn ground_y(&self) -> f64 {
        -self.mount_height
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LobAnalyzerParams {
    /// Scans before the kick that build the background.
    pub background_scans: usize,
    /// A return this much nearer than its beam's background is foreground, m.
    pub foreground_margin: f64,
    /// Neighbouring foreground points this close belong to one cluster, m.
    pub cluster_gap: f64,
    /// A ball cluster has at least this many points.
    pub min_cluster_points: usize,
    /// A ball cluster spans at most this many ball diameters.
    pub max_cluster_diameters: f64,
    /// A neighbouring beam this much nearer than the cluster hides part of it, m.
    pub occlusion_margin: f64,
    /// After the apex, a centre this much higher than the one before marks
    /// the bounce that ends the first arc, m.
    pub bounce_rise: f64,
    /// After the apex, the first centre with the ball's bottom this near the
    /// ground is the touchdown, the first arc's last point, m.
    pub touchdown_height: f64,
    /// Centres farther than this from the fitted parabola are dropped, the
    /// worst first, and the parabola refitted, m.
    pub max_residual: f64,
    /// A parabola needs at least this many centres.
    pub min_arc_points: usize,
}

impl LobAnalyzerParams {
    /// What is wrong with these parameters, if anything.
    pub fn problem(&self) -> Option<&'static str> {
        let lengths = [
            self.foreground_margin,
            self.cluster_gap,
            self.max_cluster_diameters,
            self.occlusion_margin,
            self.bounce_rise,
            self.touchdown_height,
            self.max_residual,
        ];
        if !lengths.iter().all(|v| v.is_finite() && *v >= 0.0) {
            return Some("analyzer lengths must be finite and not negative");
        }
        if self.background_scans == 0 || self.min_cluster_points == 0 || self.min_arc_points < 3 {
            return Some("analyzer needs background_scans >= 1, min_cluster_points >= 1, min_arc_points >= 3");
        }
        None
    }
}

/// The foreground points of one scan that cluster together.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointCluster {
    /// Beam indices, rising.
    pub beams: Vec<usize>,
    pub points: Vec<Point2<LaserPlane>>,
}

/// What one scan showed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScanAnalysis {
    pub time: f64,
    pub clusters: Vec<PointCluster>,
    /// The cluster taken for the ball, and the centre estimated from it.
    pub ball_cluster: Option<usize>,
    /// The ball cluster is partly hidden, so no centre was taken from it.
    pub ball_hidden: bool,
    pub ball_centre: Option<Point2<LaserPlane>>,
}

/// The parabola y = c0 + c1·x + c2·x² of the ball's centre, laser frame.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LobFit {
    pub coefficients: [f64; 3],
    /// Where the ball's bottom leaves and meets the ground, x in the laser frame.
    pub launch_x: f64,
    pub landing_x: f64,
    /// Apex of the centre.
    pub apex: Point2<LaserPlane>,
    /// D, m.
    pub distance: f64,
    /// H of the ball's bottom, m.
    pub height: f64,
    /// Root mean square of the fitted centres' vertical residuals, m.
    pub rms_residual: f64,
    /// Indices into [`LobAnalysis::scans`] of the centres fitted.
    pub fitted_scans: Vec<usize>,
}

impl LobFit {
    /// The centre's height on the parabola at `x`.
    pub fn centre_y(&self, x: f64) -> f64 {
        eval_polynomial(&self.coefficients, x)
    }
    /// `n` ≥ 2 points of the centre's parabola from launch to landing, for drawing.
    pub fn curve(&self, n: usize) -> Vec<Point2<LaserPlane>> {
        let n = n.max(2);
        (0..n)
            .map(|i| {
                let x = self.launch_x + (self.landing_x - self.launch_x) * i as f64 / (n - 1) as f64;
                Point2::new(x, self.centre_y(x))
            })
            .collect()
    }
}

/// Everything the analyzer found in a recording, for the lob and for drawing.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LobAnalysis {
    /// Median range of each beam over the background scans.
    pub background: Vec<Option<f64>>,
    /// `scans[i]` is the recording's scan `first_scan + i`: the background
    /// scans come first and are not analysed.
    pub first_scan: usize,
    pub scans: Vec<ScanAnalysis>,
    pub fit: LobFit,
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LobAnalysisError {
    #[error("recording has {scans} scans, fewer than the {needed} background scans plus one")]
    TooFewScans { scans: usize, needed: usize },
    #[error("scan {scan} has {got} beams, the first has {expected}")]
    BeamCountMismatch { scan: usize, got: usize, expected: usize },
    #[error("recording set-up is not finite or its angle step is not positive")]
    BadSetup,
    #[error("ball radius must be positive, got {0}")]
    BadBallRadius(f64),
    #[error("the ball was seen in {found} scans of its first arc, {needed} needed for a parabola")]
    TooFewCentres { found: usize, needed: usize },
    #[error("the ball's centres do not make a downward parabola that meets the ground")]
    NotALob,
}

/// Measures the lob in `recording` of a ball of radius `ball_radius`.
pub fn analyze_lob(
    recording: &LaserRecording,
    ball_radius: f64,
    params: &LobAnalyzerParams,
) -> Result<LobAnalysis, LobAnalysisError> {
    if !(ball_radius.is_finite() && ball_radius > 0.0) {
        return Err(LobAnalysisError::BadBallRadius(ball_radius));
    }
    if !(recording.angle_min.is_finite()
        && recording.angle_step.is_finite()
        && recording.angle_step > 0.0
        && recording.mount_height.is_finite())
    {
        return Err(LobAnalysisError::BadSetup);
    }
    let needed = params.background_scans.max(1);
    if recording.scans.len() <= needed {
        return Err(LobAnalysisError::TooFewScans { scans: recording.scans.len(), needed });
    }
    let beams = recording.scans[0].ranges.len();
    if let Some((scan, s)) = recording.scans.iter().enumerate().find(|(_, s)| s.ranges.len() != beams) {
        return Err(LobAnalysisError::BeamCountMismatch { scan, got: s.ranges.len(), expected: beams });
    }
    let background = extract_background(&recording.scans[..needed], beams);
    let scans: Vec<ScanAnalysis> = recording.scans[needed..]
        .iter()
        .map(|scan| analyze_scan(recording, scan, &background, ball_radius, params))
        .collect();
    let fit = fit_first_arc(&scans, recording.ground_y() + ball_radius, params)?;
    Ok(LobAnalysis { background, first_scan: needed, scans, fit })
}

/// Per-beam median of the valid returns; a beam that answered in fewer than
/// half the scans has no background.
fn extract_background(scans: &[LaserScan], beams: usize) -> Vec<Option<f64>> {
    (0..beams)
        .map(|b| {
            let mut rs: Vec<f64> = scans.iter().filter_map(|s| s.ranges[b]).filter(|r| r.is_finite()).collect();
            if 2 * rs.len() < scans.len() {
                return None;
            }
            rs.sort_by(f64::total_cmp);
            Some(rs[rs.len() / 2])
        })
        .collect()
}

fn analyze_scan(
    recording: &LaserRecording,
    scan: &LaserScan,
    background: &[Option<f64>],
    ball_radius: f64,
    params: &LobAnalyzerParams,
) -> ScanAnalysis {
    let mut clusters: Vec<PointCluster> = Vec::new();
    for (beam, (range, bg)) in scan.ranges.iter().zip(background).enumerate() {
        let Some(r) = range.filter(|r| r.is_finite() && *r > 0.0) else { continue };
        if bg.is_some_and(|bg| r > bg - params.foreground_margin) {
            continue;
        }
        let p = recording.point(beam, r);
        match clusters.last_mut() {
            Some(c) if c.points.last().is_some_and(|q| q.distance(p) <= params.cluster_gap) => {
                c.beams.push(beam);
                c.points.push(p);
            }
            _ => clusters.push(PointCluster { beams: vec![beam], points: vec![p] }),
        }
    }
    let max_extent = params.max_cluster_diameters * 2.0 * ball_radius;
    let ball_cluster = clusters
        .iter()
        .enumerate()
        .filter(|(_, c)| {
            c.points.len() >= params.min_cluster_points
                && c.points[0].distance(*c.points.last().unwrap_or(&c.points[0])) <= max_extent
        })
        .max_by_key(|(_, c)| c.points.len())
        .map(|(i, _)| i);
    let ball_hidden = ball_cluster.is_some_and(|i| partly_hidden(scan, &clusters[i], params.occlusion_margin));
    let ball_centre =
        ball_cluster.filter(|_| !ball_hidden).and_then(|i| ball_centre(recording, &clusters[i], ball_radius));
    ScanAnalysis { time: scan.time, clusters, ball_cluster, ball_hidden, ball_centre }
}

/// Whether the beam just outside either end of `cluster` returns nearer
/// than the cluster by more than `margin`: something in front hides its edge.
fn partly_hidden(scan: &LaserScan, cluster: &PointCluster, margin: f64) -> bool {
    let nearest = cluster.points.iter().map(|p| p.coords().norm()).fold(f64::INFINITY, f64::min);
    let (first, last) = (cluster.beams[0], cluster.beams[cluster.beams.len() - 1]);
    let outside = [first.checked_sub(1), Some(last + 1)];
    outside.into_iter().flatten().any(|b| scan.ranges.get(b).copied().flatten().is_some_and(|r| r < nearest - margin))
}

/// The centre one radius beyond the cluster, along the ray through its middle.
fn ball_centre(recording: &LaserRecording, cluster: &PointCluster, r: f64) -> Option<Point2<LaserPlane>> {
    let first = recording.beam_angle(cluster.beams[0]);
    let last = recording.beam_angle(*cluster.beams.last()?);
    let mid = (first + last) / 2.0;
    let mut ds: Vec<f64> = cluster
        .beams
        .iter()
        .zip(&cluster.points)
        .filter_map(|(&b, p)| {
            let rho = p.coords().norm();
            let delta = recording.beam_angle(b) - mid;
            let off = rho * delta.sin();
            (off.abs() < r).then(|| rho * delta.cos() + (r * r - off * off).sqrt())
        })
        .collect();
    if ds.is_empty() {
        return None;
    }
    ds.sort_by(f64::total_cmp);
    let n = ds.len();
    let d = if n % 2 == 1 { ds[n / 2] } else { (ds[n / 2 - 1] + ds[n / 2]) / 2.0 };
    Some(Point2::origin() + Vec2::from_angle(mid) * d)
}

/// Fits the first arc's centres; `rest_y` is the centre's height when the
/// ball lies on the ground.
fn fit_first_arc(scans: &[ScanAnalysis], rest_y: f64, params: &LobAnalyzerParams) -> Result<LobFit, LobAnalysisError> {
    let seen: Vec<(usize, Point2<LaserPlane>)> =
        scans.iter().enumerate().filter_map(|(i, s)| s.ball_centre.map(|c| (i, c))).collect();
    let needed = params.min_arc_points.max(3);
    let too_few = |found| LobAnalysisError::TooFewCentres { found, needed };
    // The first arc holds the highest centre: the bounces are lower.
    let apex = seen.iter().enumerate().max_by(|a, b| a.1.1.y.total_cmp(&b.1.1.y)).map(|(k, _)| k).ok_or(too_few(0))?;
    let mut end = seen.len();
    for k in apex + 1..seen.len() {
        if seen[k].1.y > seen[k - 1].1.y + params.bounce_rise {
            end = k;
            break;
        }
        if seen[k].1.y - rest_y <= params.touchdown_height {
            end = k + 1;
            break;
        }
    }
    let mut arc: Vec<(usize, Point2<LaserPlane>)> = seen[..end].to_vec();
    loop {
        if arc.len() < needed {
            return Err(too_few(arc.len()));
        }
        let xs: Vec<f64> = arc.iter().map(|(_, p)| p.x).collect();
        let ys: Vec<f64> = arc.iter().map(|(_, p)| p.y).collect();
        let c = fit_polynomial(&xs, &ys, 2).ok_or(LobAnalysisError::NotALob)?;
        let residuals: Vec<f64> = xs.iter().zip(&ys).map(|(&x, &y)| y - eval_polynomial(&c, x)).collect();
        let (worst, worst_abs) =
            residuals.iter().map(|r| r.abs()).enumerate().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap_or((0, 0.0));
        if worst_abs > params.max_residual {
            arc.remove(worst);
            continue;
        }
        let rms = (residuals.iter().map(|r| r * r).sum::<f64>() / residuals.len() as f64).sqrt();
        return parabola(c, rest_y, rms, arc.iter().map(|(i, _)| *i).collect());
    }
}

fn parabola(c: Vec<f64>, rest_y: f64, rms: f64, fitted_scans: Vec<usize>) -> Result<LobFit, LobAnalysisError> {
    let (c0, c1, c2) = (c[0], c[1], c[2]);
    if c2.is_nan() || c2 >= 0.0 {
        return Err(LobAnalysisError::NotALob);
    }
    // Roots of c2·x² + c1·x + (c0 − rest_y) = 0.
    let disc = c1 * c1 - 4.0 * c2 * (c0 - rest_y);
    if disc.is_nan() || disc <= 0.0 {
        return Err(LobAnalysisError::NotALob);
    }
    let s = disc.sqrt();
    let (a, b) = ((-c1 + s) / (2.0 * c2), (-c1 - s) / (2.0 * c2));
    let (launch_x, landing_x) = (a.min(b), a.max(b));
    let apex_x = -c1 / (2.0 * c2);
    let apex = Point2::new(apex_x, c0 + c1 * apex_x + c2 * apex_x * apex_x);
    Ok(LobFit {
        coefficients: [c0, c1, c2],
        launch_x,
        landing_x,
        apex,
        distance: landing_x - launch_x,
        height: apex.y - rest_y,
        rms_residual: rms,
        fitted_scans,
    })
}

/// One measured lob: the power it was kicked with and its D and H.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LobMeasurement {
    pub power: f64,
    pub distance: f64,
    pub height: f64,
}

/// The kick table of `robot` from its measured lobs (thesis §6.1.5): the
/// trials of one power are averaged into its setpoint, and the table's θ is
/// the mean of every lob's atan(4H/D).
pub fn build_kick_table(robot: u8, measurements: &[LobMeasurement]) -> Result<KickTable, KickTableError> {
    if measurements.is_empty() {
        return Err(KickTableError::NoMeasurements);
    }
    for (index, m) in measurements.iter().enumerate() {
        for (field, value) in [("power", m.power), ("distance", m.distance), ("height", m.height)] {
            if !value.is_finite() {
                return Err(KickTableError::NotFinite { index, field });
            }
            if field != "power" && value <= 0.0 {
                return Err(KickTableError::NotPositive { index, field, value });
            }
        }
    }
    let elevation =
        measurements.iter().map(|m| (4.0 * m.height / m.distance).atan()).sum::<f64>() / measurements.len() as f64;
    let mut sorted = measurements.to_vec();
    sorted.sort_by(|a, b| a.power.total_cmp(&b.power));
    let mut setpoints: Vec<KickSetpoint> = Vec::new();
    let mut counts: Vec<f64> = Vec::new();
    for m in sorted {
        match setpoints.last_mut() {
            Some(s) if s.power == m.power => {
                let n = counts.last_mut().expect("a count per setpoint");
                s.distance = (s.distance * *n + m.distance) / (*n + 1.0);
                s.height = (s.height * *n + m.height) / (*n + 1.0);
                *n += 1.0;
            }
            _ => {
                setpoints.push(KickSetpoint { power: m.power, distance: m.distance, height: m.height });
                counts.push(1.0);
            }
        }
    }
    KickTable::new(robot, elevation, setpoints)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn analyzer_params() -> LobAnalyzerParams {
        LobAnalyzerParams {
            background_scans: 5,
            foreground_margin: 0.1,
            cluster_gap: 0.08,
            min_cluster_points: 3,
            max_cluster_diameters: 1.5,
            occlusion_margin: 0.25,
            bounce_rise: 0.03,
            touchdown_height: 0.03,
            max_residual: 0.05,
            min_arc_points: 6,
        }
    }

    /// A noiseless recording of a ball on y = x·(1 − x/6)·0.8 (bottom
    /// above a floor 1 m below the laser), over a floor-only background.
    fn synthetic(r: f64) -> LaserRecording {
        let (angle_min, angle_step, beams) = (-1.5, 0.002, 1500);
        let mount = 1.0;
        let bottom = |x: f64| 0.8 * x * (1.0 - x / 6.0);
        let trace = |ball: Option<(f64, f64)>| -> Vec<Option<f64>> {
            (0..beams)
                .map(|b| {
                    let a: f64 = angle_min + b as f64 * angle_step;
                    let (dx, dy) = (a.cos(), a.sin());
                    let floor = (dy < 0.0).then(|| -mount / dy).filter(|r| *r < 30.0);
                    let hit = ball.and_then(|(cx, cy)| {
                        let along = cx * dx + cy * dy;
                        let off2 = cx * cx + cy * cy - along * along;
                        (along > 0.0 && off2 < r * r).then(|| along - (r * r - off2).sqrt())
                    });
                    match (hit, floor) {
                        (Some(h), Some(f)) => Some(h.min(f)),
                        (h, f) => h.or(f),
                    }
                })
                .collect()
        };
        let mut scans: Vec<LaserScan> =
            (0..5).map(|i| LaserScan { time: i as f64 * 0.025, ranges: trace(None) }).collect();
        for k in 0..40 {
            let x = 0.3 + k as f64 * 0.15;
            let b = bottom(x - 0.2);
            let ball = (b >= 0.0).then_some((x, b - mount + r));
            scans.push(LaserScan { time: 0.2 + k as f64 * 0.025, ranges: trace(ball) });
        }
        LaserRecording { angle_min, angle_step, mount_height: mount, scans }
    }

    #[test]
    fn recovers_a_parabolas_distance_and_height() {
        let rec = synthetic(0.11);
        let a = analyze_lob(&rec, 0.11, &analyzer_params()).unwrap();
        // The bottom's arc: D = 6, H = 0.8·3·0.5 = 1.2, launched at x = 0.2.
        assert!((a.fit.distance - 6.0).abs() < 0.02, "{:?}", a.fit);
        assert!((a.fit.height - 1.2).abs() < 0.01, "{:?}", a.fit);
        assert!((a.fit.launch_x - 0.2).abs() < 0.02, "{:?}", a.fit);
        assert!(a.fit.rms_residual < 0.01);
        // Every scan with the ball in the air found one ball cluster.
        let with_ball = a.scans.iter().filter(|s| s.ball_centre.is_some()).count();
        assert!(with_ball >= 30, "{with_ball}");
        assert_eq!(a.background.len(), rec.scans[0].ranges.len());
        assert_eq!((a.first_scan, a.scans.len()), (5, rec.scans.len() - 5));
        assert_eq!(a.scans[0].time, rec.scans[5].time);
    }

    #[test]
    fn the_centre_lies_a_radius_beyond_the_points() {
        let rec = synthetic(0.11);
        let a = analyze_lob(&rec, 0.11, &analyzer_params()).unwrap();
        // Scan k has its ball centre at x = 0.3 + 0.15·k.
        let s = &a.scans[10];
        let c = s.ball_centre.unwrap();
        let truth = Point2::<LaserPlane>::new(1.8, 0.8 * 1.6 * (1.0 - 1.6 / 6.0) - 1.0 + 0.11);
        assert!(c.distance(truth) < 0.005, "{c:?} vs {truth:?}");
        // Without the projection the nearest point is a radius short.
        let nearest = s.clusters[s.ball_cluster.unwrap()].points.iter().map(|p| p.distance(truth)).fold(9.0, f64::min);
        assert!((nearest - 0.11).abs() < 0.01);
    }

    #[test]
    fn bad_parameters_are_named() {
        assert_eq!(analyzer_params().problem(), None);
        let mut p = analyzer_params();
        p.cluster_gap = f64::NAN;
        assert!(p.problem().is_some());
        let mut p = analyzer_params();
        p.min_arc_points = 2;
        assert!(p.problem().unwrap().contains("min_arc_points"));
    }

    #[test]
    fn bad_recordings_get_clear_errors() {
        let p = analyzer_params();
        let mut rec = synthetic(0.11);
        assert_eq!(analyze_lob(&rec, 0.0, &p).unwrap_err(), LobAnalysisError::BadBallRadius(0.0));
        rec.scans[7].ranges.pop();
        assert!(matches!(analyze_lob(&rec, 0.11, &p), Err(LobAnalysisError::BeamCountMismatch { scan: 7, .. })));
        rec.scans.truncate(5);
        assert!(matches!(analyze_lob(&rec, 0.11, &p), Err(LobAnalysisError::TooFewScans { .. })));
        // Only the background: no ball anywhere.
        let mut still = synthetic(0.11);
        let bg = still.scans[0].ranges.clone();
        for s in &mut still.scans {
            s.ranges = bg.clone();
        }
        assert!(matches!(analyze_lob(&still, 0.11, &p), Err(LobAnalysisError::TooFewCentres { found: 0, .. })));
    }

    #[test]
    fn a_kick_table_averages_trials_and_means_the_angles() {
        let m = |power, distance, height| LobMeasurement { power, distance, height };
        let t =
            build_kick_table(3, &[m(40.0, 5.2, 0.9), m(20.0, 2.0, 0.5), m(40.0, 4.8, 0.7), m(20.0, 2.0, 0.5)]).unwrap();
        assert_eq!(t.setpoints.iter().map(|s| s.power).collect::<Vec<_>>(), vec![20.0, 40.0]);
        assert!((t.setpoints[1].distance - 5.0).abs() < 1e-12 && (t.setpoints[1].height - 0.8).abs() < 1e-12);
        let mean = ((1.0f64).atan() * 2.0 + (3.6f64 / 5.2).atan() + (2.8f64 / 4.8).atan()) / 4.0;
        assert!((t.elevation - mean).abs() < 1e-12);
        assert_eq!(build_kick_table(3, &[]), Err(KickTableError::NoMeasurements));
        assert!(matches!(build_kick_table(3, &[m(1.0, f64::NAN, 1.0)]), Err(KickTableError::NotFinite { .. })));
        assert_eq!(
            build_kick_table(3, &[m(20.0, 2.0, 0.5), m(20.0, 2.1, 0.5)]),
            Err(KickTableError::TooFewSetpoints(1))
        );
    }
}
