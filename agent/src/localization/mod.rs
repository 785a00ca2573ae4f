//! Stage 3, localization (thesis §4.4): the robot's pose from the seen line
//! points, odometry and the heading sensor. This module is the thin
//! dispatcher the agent calls; the configured method does the work:
//! [`crate::localization::tribots_localization`] (CAMBADA's, after Lauer et al.) or the
//! Monte Carlo baseline [`crate::localization::particle_filter`] (§2.1.3). Both read the
//! same [`DistanceMap`] of the field lines.
//!
//! Folder: the stage below, the two localizers, the distance map of the
//! field lines (§2.2.1.4) and the heading-sensor check (§4.4, §4.4.1).

pub mod distance_map;
pub mod heading_check;
pub mod particle_filter;
pub mod tribots_localization;

use crate::config::{ConfigError, invalid};
use crate::frames::{Field, Point2, Pose2, Robot, Twist2};
use crate::league::LeagueProfile;
use crate::localization::distance_map::DistanceMap;
use crate::localization::particle_filter::ParticleFilter;
use crate::localization::tribots_localization::TribotsLocalization;
use crate::params::LocalizationParams;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Which localization algorithm drives the pose.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LocalizationMethod {
    #[default]
    Tribots,
    ParticleFilter,
}

impl LocalizationMethod {
    pub const ALL: [LocalizationMethod; 2] = [LocalizationMethod::Tribots, LocalizationMethod::ParticleFilter];

    pub fn name(self) -> &'static str {
        match self {
            LocalizationMethod::Tribots => "tribots",
            LocalizationMethod::ParticleFilter => "particle_filter",
        }
    }

    /// The other method, for a side-by-side comparison.
    pub fn other(self) -> LocalizationMethod {
        match self {
            LocalizationMethod::Tribots => LocalizationMethod::ParticleFilter,
            LocalizationMethod::ParticleFilter => LocalizationMethod::Tribots,
        }
    }
}

pub struct LocalizationInput<'a> {
    /// Displacement since the last cycle, robot frame.
    pub odometry: Twist2,
    /// Heading sensor, field frame.
    pub heading: f64,
    pub line_points: &'a [Point2<Robot>],
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PoseEstimate {
    pub pose: Pose2,
    /// How well the pose fits the seen lines: 1 − the mean robust point
    /// error, 0 (nothing fits, or no points) .. 1 (every point on a line).
    pub quality: f64,
    /// Line points the fit used.
    pub points: usize,
    /// The localization found itself lost this cycle, or has no pose yet.
    pub lost: bool,
    /// Global localization ran this cycle: tribots placed the pose; the
    /// particle filter spread its set over the field again.
    pub relocalized: bool,
    /// The pose was replaced by its mirror image on the heading sensor's word.
    pub mirrored: bool,
    /// The heading to feed back to the IMU, field frame; `None` on a
    /// discrepancy with the heading sensor (§4.4.1).
    pub heading_feedback: Option<f64>,
}

enum Method {
    Tribots(Box<TribotsLocalization>),
    ParticleFilter(Box<ParticleFilter>),
}

pub struct Localization {
    method: Method,
    estimate: Option<PoseEstimate>,
}

impl Localization {
    /// The configured method; `seed` (the robot number, say) seeds any randomness.
    pub fn new(params: &LocalizationParams, profile: &LeagueProfile, seed: u64) -> Self {
        let map = Arc::new(DistanceMap::new(profile, &params.map));
        Self::with_method(params, params.method, map, profile, seed)
    }

    /// A given method over a shared distance map.
    pub fn with_method(
        params: &LocalizationParams,
        method: LocalizationMethod,
        map: Arc<DistanceMap>,
        profile: &LeagueProfile,
        seed: u64,
    ) -> Self {
        let method = match method {
            LocalizationMethod::Tribots => Method::Tribots(Box::new(TribotsLocalization::new(
                params.tribots.clone(),
                params.heading.clone(),
                map,
                profile,
                params.min_points,
                params.max_points,
            ))),
            LocalizationMethod::ParticleFilter => Method::ParticleFilter(Box::new(ParticleFilter::new(
                params.particle_filter.clone(),
                params.heading.clone(),
                map,
                profile,
                params.min_points,
                seed,
            ))),
        };
        Self { method, estimate: None }
    }

    /// Forces a global localization: the robot was carried somewhere (a
    /// penalty, a manual placement), so its track means nothing.
    pub fn force_global(&mut self) {
        match &mut self.method {
            Method::Tribots(t) => t.forget(),
            Method::ParticleFilter(p) => p.forget(),
        }
    }

    /// Resumes tracking from a known pose instead of localizing globally:
    /// an agent restarted by the monitor takes its last shared pose (§3.2.1.2).
    pub fn resume_from(&mut self, pose: Pose2) {
        match &mut self.method {
            Method::Tribots(t) => t.reset_to(pose),
            Method::ParticleFilter(p) => p.reset_to(pose),
        }
    }

    pub fn method(&self) -> LocalizationMethod {
        match self.method {
            Method::Tribots(_) => LocalizationMethod::Tribots,
            Method::ParticleFilter(_) => LocalizationMethod::ParticleFilter,
        }
    }

    /// The last cycle's estimate; `None` before the first.
    pub fn estimate(&self) -> Option<PoseEstimate> {
        self.estimate
    }

    /// The line points of the last cycle in the field frame, placed by the
    /// estimated pose (the GUI's localization layer).
    pub fn used_points(&self) -> &[Point2<Field>] {
        match &self.method {
            Method::Tribots(t) => t.used_points(),
            Method::ParticleFilter(p) => p.used_points(),
        }
    }

    pub fn cycle(&mut self, input: LocalizationInput<'_>) -> PoseEstimate {
        let estimate = match &mut self.method {
            Method::Tribots(t) => t.cycle(&input),
            Method::ParticleFilter(p) => p.cycle(&input),
        };
        self.estimate = Some(estimate);
        estimate
    }
}

impl LocalizationParams {
    /// Checks what the types cannot.
    pub fn validate(&self, source_name: &str) -> Result<(), ConfigError> {
        let r = self.map.resolution;
        if !(r > 0.0 && r <= DistanceMap::MAX_RESOLUTION) {
            return Err(invalid(
                source_name,
                format!("localization.map.resolution must be in (0, {}] m, got {r}", DistanceMap::MAX_RESOLUTION),
            ));
        }
        let g = &self.tribots.global;
        if !(g.grid_step > 0.0 && g.heading_step > 0.0) || g.candidates == 0 {
            return Err(invalid(source_name, "localization.tribots.global needs positive steps and candidates >= 1"));
        }
        if self.particle_filter.particles == 0 || self.max_points == 0 {
            return Err(invalid(source_name, "localization needs max_points >= 1 and particle_filter.particles >= 1"));
        }
        Ok(())
    }
}

/// Every k-th point into `out` so that at most `max` remain, spread over
/// the whole scan (the points come in scanline order).
pub fn subsample(points: &[Point2<Robot>], max: usize, out: &mut Vec<Point2<Robot>>) {
    out.clear();
    if points.len() <= max {
        out.extend_from_slice(points);
    } else {
        out.extend((0..max).map(|k| points[k * points.len() / max]));
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::frames::{Vec2, wrap_angle};
    use crate::league::tests::msl;
    use crate::params::tests::agent_params;

    /// Exact line points seen from `pose`: every marking crossing 72 rays.
    pub(crate) fn seen_from(profile: &LeagueProfile, pose: Pose2) -> Vec<Point2<Robot>> {
        let features = profile.line_features();
        let mut out = vec![];
        let mut hits = vec![];
        for k in 0..72 {
            let a = k as f64 * std::f64::consts::TAU / 72.0;
            let dir = Vec2::<Field>::from_angle(pose.heading + a);
            hits.clear();
            for f in &features {
                crate::math::geometry::ray_feature_hits(pose.position, dir, f, &mut hits);
            }
            for &t in hits.iter().filter(|t| **t > 0.3 && **t < 6.0) {
                out.push(Point2::new(t * a.cos(), t * a.sin()));
            }
        }
        out
    }

    #[test]
    fn shipped_config_drives_with_tribots_and_validates() {
        let p = agent_params().localization;
        assert_eq!(p.method, LocalizationMethod::Tribots);
        p.validate("msl.toml").unwrap();
        let mut coarse = p.clone();
        coarse.map.resolution = 0.1;
        assert!(coarse.validate("x.toml").unwrap_err().message.contains("resolution"));
    }

    #[test]
    fn method_names_match_the_config_spelling() {
        for m in LocalizationMethod::ALL {
            let text = format!("m = \"{}\"", m.name());
            #[derive(serde::Deserialize)]
            struct T {
                m: LocalizationMethod,
            }
            assert_eq!(toml::from_str::<T>(&text).unwrap().m, m);
            assert_eq!(m.other().other(), m);
        }
    }

    #[test]
    fn both_methods_find_a_robot_from_scratch() {
        let profile = msl();
        let truth = Pose2::new(4.2, -2.1, -1.0);
        let points = seen_from(&profile, truth);
        for method in LocalizationMethod::ALL {
            let mut params = agent_params().localization;
            params.method = method;
            let mut loc = Localization::new(&params, &profile, 3);
            let mut e = PoseEstimate::default();
            for _ in 0..60 {
                e = loc.cycle(LocalizationInput {
                    odometry: Twist2::ZERO,
                    heading: truth.heading,
                    line_points: &points,
                });
            }
            assert_eq!(loc.method(), method);
            assert!(e.pose.position.distance(truth.position) < 0.1, "{method:?}: {:?}", e.pose);
            assert!(wrap_angle(e.pose.heading - truth.heading).abs() < 0.05, "{method:?}: {:?}", e.pose);
            assert_eq!(e.heading_feedback, Some(e.pose.heading));
            assert_eq!(loc.used_points().len(), e.points);
            assert!(loc.used_points().iter().all(|p| profile.distance_to_lines(&profile.line_features(), *p) < 0.1));
        }
    }

    #[test]
    fn subsample_spreads_over_the_scan() {
        let points: Vec<Point2<Robot>> = (0..10).map(|k| Point2::new(k as f64, 0.0)).collect();
        let mut out = vec![];
        subsample(&points, 5, &mut out);
        assert_eq!(out.iter().map(|p| p.x).collect::<Vec<_>>(), vec![0.0, 2.0, 4.0, 6.0, 8.0]);
        subsample(&points, 20, &mut out);
        assert_eq!(out.len(), 10);
    }
}
