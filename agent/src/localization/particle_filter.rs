//! Monte Carlo localization (thesis §2.1.3): the baseline beside tribots,
//! with the same inputs (odometry, heading sensor, line points) and the same
//! [`DistanceMap`].
//!
//! - **Motion:** every particle moves by the odometry with noise.
//! - **Weight:** exp(−β Σ eᵢ) with the robust point error eᵢ = dᵢ²/(c² + dᵢ²)
//!   (a likelihood whose tails stay flat, so outliers cannot kill the right
//!   particle), times a Gaussian of the heading sensor's error.
//! - **Estimate:** the weighted mean of the particles near the heaviest one
//!   (the mean of the whole set would fall between two modes).
//! - **Start and lost:** a large set spread over the field, facing where the
//!   heading sensor says, which the first resampling thins out.
//! - **Resampling:** low-variance (systematic) resampling every cycle; when
//!   the fit is poor a fraction of the set is replaced by random particles,
//!   the usual extension that lets the filter recover from a wrong state.
//! - **Heading sensor:** the same checks as tribots ([`HeadingCheck`]): near
//!   ±180° the set is mirrored; lost after 10 cycles outside the acceptance
//!   area, or after a persistently poor fit, which spreads the set over the
//!   field again.
//!
//! Randomness is a [`SimRng`] seeded by the caller, so runs repeat exactly.

use crate::frames::{Field, Point2, Pose2, Robot, Twist2, wrap_angle};
use crate::league::LeagueProfile;
use crate::localization::distance_map::DistanceMap;
use crate::localization::heading_check::{HeadingCheck, HeadingCheckParams, HeadingVerdict};
use crate::localization::{LocalizationInput, PoseEstimate, subsample};
use crate::math::rng::SimRng;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleFilterParams {
    pub particles: usize,
    /// A fresh set (at start, when lost) is this large; its first
    /// resampling brings it down to `particles`.
    pub initial_particles: usize,
    /// Line points that weigh each particle.
    pub points: usize,
    /// Width c of the robust point error, m.
    pub error_width: f64,
    /// β: log-likelihood lost per unit of summed point error.
    pub likelihood_gain: f64,
    /// σ of the heading sensor in the likelihood, rad.
    pub heading_sigma: f64,
    /// Odometry error per unit of motion (relative standard deviation).
    pub odometry_noise: f64,
    /// Noise added to every particle every cycle, m and rad.
    pub process_noise_position: f64,
    pub process_noise_heading: f64,
    /// Particles within this of the heaviest form the estimate, m.
    pub estimate_radius: f64,
    /// A fit below this quality injects random particles ...
    pub inject_below_quality: f64,
    /// ... this fraction of the set each cycle.
    pub inject_fraction: f64,
    /// A fit below this quality ...
    pub lost_below_quality: f64,
    /// ... for this many cycles in a row means lost: the set is spread again.
    pub lost_after_poor_cycles: usize,
}

#[derive(Clone, Copy, Debug)]
struct Particle {
    pose: Pose2,
    /// Log weight, then normalised weight.
    weight: f64,
}

pub struct ParticleFilter {
    params: ParticleFilterParams,
    map: Arc<DistanceMap>,
    check: HeadingCheck,
    min_points: usize,
    field_half: (f64, f64),
    rng: SimRng,
    particles: Vec<Particle>,
    scratch: Vec<Particle>,
    points: Vec<Point2<Robot>>,
    used_points: Vec<Point2<Field>>,
    last_pose: Pose2,
    poor_cycles: usize,
}

impl ParticleFilter {
    pub fn new(
        params: ParticleFilterParams,
        heading: HeadingCheckParams,
        map: Arc<DistanceMap>,
        profile: &LeagueProfile,
        min_points: usize,
        seed: u64,
    ) -> Self {
        Self {
            particles: Vec::with_capacity(params.particles),
            scratch: Vec::with_capacity(params.particles),
            params,
            map,
            check: HeadingCheck::new(heading),
            min_points,
            field_half: (profile.half_length(), profile.half_width()),
            rng: SimRng::seeded(seed),
            points: Vec::new(),
            used_points: Vec::new(),
            last_pose: Pose2::default(),
            poor_cycles: 0,
        }
    }

    pub fn used_points(&self) -> &[Point2<Field>] {
        &self.used_points
    }

    /// A particle anywhere on the field, facing about where the sensor says.
    fn random_particle(&mut self, sensor: f64) -> Particle {
        let (hl, hw) = self.field_half;
        let x = self.rng.range(-hl, hl);
        let y = self.rng.range(-hw, hw);
        let h = sensor + self.rng.gaussian(self.params.heading_sigma);
        Particle { pose: Pose2::new(x, y, h), weight: 0.0 }
    }

    /// Starts from `pose` (every particle there; the motion noise spreads
    /// them), as a restarted agent does from its last shared pose.
    pub fn reset_to(&mut self, pose: Pose2) {
        self.particles.clear();
        let weight = 1.0 / self.params.particles.max(1) as f64;
        self.particles.resize(self.params.particles, Particle { pose, weight });
        self.last_pose = pose;
        self.poor_cycles = 0;
        self.check.reset();
    }

    /// Forgets the pose: the next cycle spreads the particles over the field again.
    pub fn forget(&mut self) {
        self.particles.clear();
    }

    fn spread(&mut self, sensor: f64) {
        self.particles.clear();
        self.poor_cycles = 0;
        for _ in 0..self.params.initial_particles.max(self.params.particles) {
            let p = self.random_particle(sensor);
            self.particles.push(p);
        }
        self.check.reset();
    }

    pub fn cycle(&mut self, input: &LocalizationInput<'_>) -> PoseEstimate {
        subsample(input.line_points, self.params.points, &mut self.points);
        let sensor = input.heading;
        let mut relocalized = false;
        if self.particles.is_empty() {
            self.spread(sensor);
            relocalized = true;
        }
        self.predict(input.odometry);
        let enough = self.points.len() >= self.min_points;
        if enough {
            self.weigh(sensor);
        } else {
            let w = 1.0 / self.particles.len() as f64;
            self.particles.iter_mut().for_each(|p| p.weight = w);
        }
        let mut pose = self.estimate();
        let quality = self.quality(pose);
        let mut mirrored = false;
        let mut lost = false;
        let verdict = self.check.check(pose.heading, sensor);
        match verdict {
            HeadingVerdict::Mirror => {
                self.particles.iter_mut().for_each(|p| p.pose = p.pose.mirrored());
                pose = pose.mirrored();
                mirrored = true;
            }
            HeadingVerdict::Disagree { lost: true } => lost = true,
            _ => {}
        }
        if enough {
            self.poor_cycles = if quality < self.params.lost_below_quality { self.poor_cycles + 1 } else { 0 };
        }
        if self.poor_cycles >= self.params.lost_after_poor_cycles {
            lost = true;
        }
        if lost {
            self.spread(sensor);
            relocalized = true;
        } else if enough {
            self.resample();
            if quality < self.params.inject_below_quality {
                self.inject(sensor);
            }
        }
        self.last_pose = pose;
        self.used_points.clear();
        self.used_points.extend(self.points.iter().map(|&p| pose.to_field(p)));
        PoseEstimate {
            pose,
            quality,
            points: self.points.len(),
            lost,
            relocalized,
            mirrored,
            heading_feedback: (!lost && self.check.agrees(pose.heading, sensor)).then_some(pose.heading),
        }
    }

    fn predict(&mut self, odometry: Twist2) {
        let p = &self.params;
        let (sp, sh) = (p.process_noise_position, p.process_noise_heading);
        let k = p.odometry_noise;
        for i in 0..self.particles.len() {
            let noisy = Twist2 {
                vx: odometry.vx * (1.0 + self.rng.gaussian(k)) + self.rng.gaussian(sp),
                vy: odometry.vy * (1.0 + self.rng.gaussian(k)) + self.rng.gaussian(sp),
                omega: odometry.omega * (1.0 + self.rng.gaussian(k)) + self.rng.gaussian(sh),
            };
            let particle = &mut self.particles[i];
            particle.pose = particle.pose.moved_by(noisy);
        }
    }

    /// Normalised weights from the points and the heading sensor.
    fn weigh(&mut self, sensor: f64) {
        let c2 = self.params.error_width.powi(2);
        let beta = self.params.likelihood_gain;
        let inv_var = 1.0 / self.params.heading_sigma.powi(2);
        let mut max = f64::NEG_INFINITY;
        for particle in &mut self.particles {
            let pose = particle.pose;
            let (s, co) = pose.heading.sin_cos();
            let mut error = 0.0;
            for p in &self.points {
                let d =
                    self.map.distance_at(pose.position.x + co * p.x - s * p.y, pose.position.y + s * p.x + co * p.y);
                error += d * d / (c2 + d * d);
            }
            let h = wrap_angle(sensor - pose.heading);
            particle.weight = -beta * error - 0.5 * h * h * inv_var;
            max = max.max(particle.weight);
        }
        let mut sum = 0.0;
        for particle in &mut self.particles {
            particle.weight = (particle.weight - max).exp();
            sum += particle.weight;
        }
        self.particles.iter_mut().for_each(|p| p.weight /= sum);
    }

    /// Weighted mean of the particles near the heaviest one.
    fn estimate(&self) -> Pose2 {
        let Some(best) = self.particles.iter().max_by(|a, b| a.weight.total_cmp(&b.weight)) else {
            return self.last_pose;
        };
        let r2 = self.params.estimate_radius.powi(2);
        let (mut sw, mut sx, mut sy, mut ss, mut sc) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for p in &self.particles {
            if (p.pose.position - best.pose.position).norm_squared() > r2 {
                continue;
            }
            sw += p.weight;
            sx += p.weight * p.pose.position.x;
            sy += p.weight * p.pose.position.y;
            let (s, c) = p.pose.heading.sin_cos();
            ss += p.weight * s;
            sc += p.weight * c;
        }
        if sw <= 0.0 {
            return best.pose;
        }
        Pose2::new(sx / sw, sy / sw, ss.atan2(sc))
    }

    fn quality(&self, pose: Pose2) -> f64 {
        if self.points.is_empty() {
            return 0.0;
        }
        let c2 = self.params.error_width.powi(2);
        let (s, co) = pose.heading.sin_cos();
        let error: f64 = self
            .points
            .iter()
            .map(|p| {
                let d =
                    self.map.distance_at(pose.position.x + co * p.x - s * p.y, pose.position.y + s * p.x + co * p.y);
                d * d / (c2 + d * d)
            })
            .sum();
        1.0 - error / self.points.len() as f64
    }

    /// Low-variance resampling to `particles`: one random offset, then
    /// evenly spaced picks.
    fn resample(&mut self) {
        let n = self.particles.len();
        let step = 1.0 / self.params.particles as f64;
        let mut target = self.rng.uniform() * step;
        let mut cumulative = self.particles[0].weight;
        let mut i = 0;
        self.scratch.clear();
        for _ in 0..self.params.particles {
            while target > cumulative && i + 1 < n {
                i += 1;
                cumulative += self.particles[i].weight;
            }
            self.scratch.push(Particle { pose: self.particles[i].pose, weight: step });
            target += step;
        }
        std::mem::swap(&mut self.particles, &mut self.scratch);
    }

    fn inject(&mut self, sensor: f64) {
        let n = self.particles.len();
        let count = ((n as f64) * self.params.inject_fraction).round() as usize;
        for _ in 0..count.min(n) {
            let at = (self.rng.uniform() * n as f64) as usize % n;
            self.particles[at] = self.random_particle(sensor);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::league::tests::msl;
    use crate::localization::tests::seen_from;
    use crate::params::tests::agent_params;

    fn filter(seed: u64) -> ParticleFilter {
        let params = agent_params().localization;
        let profile = msl();
        let map = Arc::new(DistanceMap::new(&profile, &params.map));
        ParticleFilter::new(params.particle_filter, params.heading, map, &profile, params.min_points, seed)
    }

    fn settle(pf: &mut ParticleFilter, truth: Pose2, cycles: usize) -> PoseEstimate {
        let points = seen_from(&msl(), truth);
        let mut e = PoseEstimate::default();
        for _ in 0..cycles {
            e = pf.cycle(&LocalizationInput { odometry: Twist2::ZERO, heading: truth.heading, line_points: &points });
        }
        e
    }

    #[test]
    fn converges_from_a_spread_over_the_field() {
        let mut pf = filter(1);
        let truth = Pose2::new(-2.5, 3.1, 2.0);
        let first = settle(&mut pf, truth, 1);
        assert!(first.relocalized);
        let e = settle(&mut pf, truth, 30);
        assert!(e.pose.position.distance(truth.position) < 0.1, "{:?}", e.pose);
        assert!(wrap_angle(e.pose.heading - truth.heading).abs() < 0.05);
        assert!(e.quality > 0.8 && !e.lost && e.heading_feedback.is_some(), "{e:?}");
        assert_eq!(pf.particles.len(), agent_params().localization.particle_filter.particles);
    }

    #[test]
    fn follows_the_robot_as_it_drives() {
        let profile = msl();
        let mut pf = filter(2);
        let mut truth = Pose2::new(-6.0, -2.0, 0.3);
        settle(&mut pf, truth, 20);
        let step = Twist2 { vx: 0.06, vy: 0.02, omega: 0.01 };
        let mut worst = 0.0f64;
        for _ in 0..150 {
            truth = truth.moved_by(step);
            let points = seen_from(&profile, truth);
            let e = pf.cycle(&LocalizationInput { odometry: step, heading: truth.heading, line_points: &points });
            worst = worst.max(e.pose.position.distance(truth.position));
        }
        assert!(worst < 0.15, "worst {worst} m");
    }

    #[test]
    fn random_particles_find_a_moved_robot() {
        let mut pf = filter(3);
        settle(&mut pf, Pose2::new(3.0, 2.0, 0.0), 20);
        // Carried off without odometry: the old mode no longer fits.
        let truth = Pose2::new(-4.0, -3.5, 0.0);
        let e = settle(&mut pf, truth, 150);
        assert!(e.pose.position.distance(truth.position) < 0.15, "{e:?}");
    }

    #[test]
    fn same_seed_same_estimates() {
        let truth = Pose2::new(1.0, -1.0, -0.5);
        let a = settle(&mut filter(5), truth, 10);
        let b = settle(&mut filter(5), truth, 10);
        assert_eq!(a, b);
    }

    #[test]
    fn a_heading_sensor_half_a_turn_away_mirrors_the_set() {
        let mut pf = filter(4);
        let truth = Pose2::new(2.0, 1.0, 0.5);
        settle(&mut pf, truth, 20);
        let points = seen_from(&msl(), truth);
        let e = pf.cycle(&LocalizationInput {
            odometry: Twist2::ZERO,
            heading: wrap_angle(truth.heading + std::f64::consts::PI),
            line_points: &points,
        });
        assert!(e.mirrored, "{e:?}");
        assert_eq!(e.heading_feedback, Some(e.pose.heading), "the mirrored pose agrees with the sensor");
        assert!(e.pose.position.distance(truth.mirrored().position) < 0.15, "{e:?}");
    }
}
