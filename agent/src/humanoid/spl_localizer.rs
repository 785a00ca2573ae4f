//! The SPL localizer (thesis §5.2.3): the tribots algorithm (§2.2.1.4,
//! §4.4: the robust error 1 − c²/(c² + d²) of each line point read from a
//! distance look-up table, minimised by RPROP) run not every cycle but on
//! the merged cloud of a look-around, as a separate process that the agent
//! drives through flags: the agent writes the data and raises the *start*
//! flag; the localizer, polling the flag once a period (1 s in the thesis),
//! reads the data, estimates the pose and raises the *ready* flag; the
//! agent takes the result. Here the process is [`SplLocalizer::step`],
//! called once per agent cycle by whoever hosts it (in the simulator the
//! match, deterministically; on a robot it may be a thread), and the result
//! arrives a configured number of cycles after the poll that read it.
//!
//! The prior pose after a look-around is far from sure (a fall, a penalty,
//! odometry drift), so every run is a global search: a grid of positions ×
//! headings scored on a subset of the points, the best candidates refined
//! by RPROP. The goal posts add an error term (distance to the nearest post)
//! that pins the orientation along lines that alone leave it open. Both
//! goals look alike, so the field stays symmetric under a half turn: of the
//! refined candidates that fit about as well as the best, the one nearest
//! the prior wins. Parameters: `[localizer]` of `assets/agent/spl.toml`.

use crate::config::{ConfigError, invalid};
use crate::frames::{Field, Point2, Pose2, Robot, Vec2, wrap_angle};
use crate::league::LeagueProfile;
use crate::localization::distance_map::DistanceMap;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SplLocalizerParams {
    /// The localizer process checks the start flag every this many agent cycles.
    pub poll_period_cycles: u64,
    /// Cycles from the poll that read the data to the ready flag.
    pub compute_cycles: u64,
    /// Fewer line points than this: no estimate.
    pub min_points: usize,
    /// Points used to score grid candidates, and at most in the refinement.
    pub score_points: usize,
    pub max_points: usize,
    /// Grid spacing over the field and its border, m, and of headings, rad.
    pub grid_step: f64,
    pub heading_step: f64,
    /// Error width c while scoring and coarse refining, then finally, m.
    pub coarse_error_width: f64,
    pub error_width: f64,
    /// A goal post counts as this many line points; its error width, m.
    pub post_weight: f64,
    pub post_error_width: f64,
    /// Grid candidates refined.
    pub candidates: usize,
    pub coarse_iterations: usize,
    pub fine_iterations: usize,
    pub initial_step_position: f64,
    pub initial_step_heading: f64,
    pub increase: f64,
    pub decrease: f64,
    pub max_step_position: f64,
    pub max_step_heading: f64,
    /// Candidates whose quality is within this of the best are ties, broken by the prior.
    pub tie_quality: f64,
    /// Metres a radian of heading counts as, comparing candidates with the prior.
    pub prior_heading_weight: f64,
}

impl SplLocalizerParams {
    pub fn validate(&self, source_name: &str) -> Result<(), ConfigError> {
        let pos = [
            ("grid_step", self.grid_step),
            ("heading_step", self.heading_step),
            ("coarse_error_width", self.coarse_error_width),
            ("error_width", self.error_width),
            ("post_error_width", self.post_error_width),
            ("initial_step_position", self.initial_step_position),
            ("initial_step_heading", self.initial_step_heading),
            ("max_step_position", self.max_step_position),
            ("max_step_heading", self.max_step_heading),
        ];
        for (n, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(invalid(source_name, format!("localizer.{n} must be positive, got {v}")));
            }
        }
        if !(self.increase > 1.0 && self.decrease > 0.0 && self.decrease < 1.0) {
            return Err(invalid(source_name, "localizer: need increase > 1 and 0 < decrease < 1"));
        }
        if self.poll_period_cycles == 0 || self.candidates == 0 || self.score_points == 0 || self.max_points == 0 {
            return Err(invalid(
                source_name,
                "localizer: poll_period_cycles, candidates and point counts must be >= 1",
            ));
        }
        if !(self.post_weight >= 0.0 && self.tie_quality >= 0.0 && self.prior_heading_weight >= 0.0) {
            return Err(invalid(source_name, "localizer: post_weight, tie_quality, prior_heading_weight must be >= 0"));
        }
        Ok(())
    }
}

/// What the agent writes for the localizer.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct LocalizationRequest {
    /// Line points, robot frame of the look-around's start.
    pub lines: Vec<Point2<Robot>>,
    pub posts: Vec<Point2<Robot>>,
    /// The agent's belief, to break the field's symmetry.
    pub prior: Pose2,
    /// Whether the prior's heading means anything (not after a penalty, when
    /// only the half the robot re-enters on is known).
    pub prior_heading: bool,
    /// The agent's tag, returned with the result.
    pub id: u64,
}

/// What the localizer writes back.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LocalizationResult {
    pub id: u64,
    /// The pose of the cloud's frame on the field; None with too few points.
    pub pose: Option<Pose2>,
    /// 1 − the mean point error at the pose (1: every point on a line).
    pub quality: f64,
    pub points: usize,
    /// Candidates within the tie margin (2 for a mirror-symmetric view).
    pub ties: usize,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LocalizerError {
    #[error("request {0} still waits for the localizer to read it")]
    Busy(u64),
}

/// The localizer process and its flags.
pub struct SplLocalizer {
    params: SplLocalizerParams,
    map: Arc<DistanceMap>,
    posts: [Point2<Field>; 4],
    extent: (f64, f64),
    cycle: u64,
    /// The start flag with its data.
    start: Option<LocalizationRequest>,
    /// Read at a poll; finishes at the cycle given.
    running: Option<(u64, LocalizationRequest)>,
    /// The ready flag with its data.
    ready: Option<LocalizationResult>,
    runs: usize,
}

/// Evenly spread `max` of `points` (all when fewer).
fn spread(points: &[Point2<Robot>], max: usize) -> Vec<Point2<Robot>> {
    if points.len() <= max {
        return points.to_vec();
    }
    (0..max).map(|i| points[i * points.len() / max]).collect()
}

fn robust(d2: f64, c2: f64) -> f64 {
    1.0 - c2 / (c2 + d2)
}

impl SplLocalizer {
    pub fn new(params: SplLocalizerParams, map: Arc<DistanceMap>, profile: &LeagueProfile) -> Self {
        let (x, y) = (profile.half_length(), profile.field.goal_width / 2.0);
        Self {
            params,
            map,
            posts: [Point2::new(x, y), Point2::new(x, -y), Point2::new(-x, y), Point2::new(-x, -y)],
            extent: (profile.half_length() + profile.field.border, profile.half_width() + profile.field.border),
            cycle: 0,
            start: None,
            running: None,
            ready: None,
            runs: 0,
        }
    }

    /// The agent raises the start flag with its data.
    /// The flag stays up until a poll finds the localizer free to read it.
    pub fn request(&mut self, request: LocalizationRequest) -> Result<(), LocalizerError> {
        if let Some(r) = &self.start {
            return Err(LocalizerError::Busy(r.id));
        }
        self.ready = None;
        self.start = Some(request);
        Ok(())
    }

    /// Lowers the start flag and drops a result not yet taken; a run under
    /// way still finishes (the agent tells its result by the id).
    pub fn cancel(&mut self) {
        self.start = None;
        self.ready = None;
    }

    /// Whether a request waits or runs.
    pub fn busy(&self) -> bool {
        self.start.is_some() || self.running.is_some()
    }

    /// The ready flag.
    pub fn ready(&self) -> bool {
        self.ready.is_some()
    }

    /// Takes the result and lowers the ready flag.
    pub fn take_result(&mut self) -> Option<LocalizationResult> {
        self.ready.take()
    }

    /// Estimates run so far.
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// One agent cycle of the localizer process; true when it estimated a pose this cycle.
    pub fn step(&mut self) -> bool {
        self.cycle += 1;
        let mut ran = false;
        if let Some((done_at, _)) = &self.running
            && self.cycle >= *done_at
        {
            let (_, request) = self.running.take().expect("checked");
            self.ready = Some(self.localize(&request));
            self.runs += 1;
            ran = true;
        }
        if self.running.is_none()
            && self.cycle.is_multiple_of(self.params.poll_period_cycles)
            && let Some(request) = self.start.take()
        {
            self.running = Some((self.cycle + self.params.compute_cycles, request));
        }
        ran
    }

    /// One agent cycle of the flags for a localizer that computes elsewhere
    /// (its own thread, as the thesis' own process): a request read at this
    /// poll is handed out, to come back through [`Self::deliver`].
    pub fn step_detached(&mut self) -> Option<LocalizationRequest> {
        self.cycle += 1;
        if self.running.is_none()
            && self.cycle.is_multiple_of(self.params.poll_period_cycles)
            && let Some(request) = self.start.take()
        {
            self.running = Some((u64::MAX, request.clone()));
            return Some(request);
        }
        None
    }

    /// The result of a request handed out by [`Self::step_detached`]: the ready flag goes up.
    pub fn deliver(&mut self, result: LocalizationResult) {
        if self.running.as_ref().is_some_and(|(_, r)| r.id == result.id) {
            self.running = None;
            self.ready = Some(result);
            self.runs += 1;
        }
    }

    /// A copy that computes only ([`Self::localize`]), for another thread.
    pub fn worker(&self) -> SplLocalizer {
        SplLocalizer {
            params: self.params.clone(),
            map: self.map.clone(),
            posts: self.posts,
            extent: self.extent,
            cycle: 0,
            start: None,
            running: None,
            ready: None,
            runs: 0,
        }
    }

    /// Total robust error of `lines` and `posts` at `pose`, width c² (`c2`, posts `pc2`).
    fn error(&self, lines: &[Point2<Robot>], posts: &[Point2<Robot>], pose: Pose2, c2: f64, pc2: f64) -> f64 {
        let (s, c) = pose.heading.sin_cos();
        let (x, y) = (pose.position.x, pose.position.y);
        let mut e = 0.0;
        for p in lines {
            let d = self.map.distance_at(x + c * p.x - s * p.y, y + s * p.x + c * p.y);
            e += robust(d * d, c2);
        }
        for p in posts {
            let f = Point2::<Field>::new(x + c * p.x - s * p.y, y + s * p.x + c * p.y);
            let d2 = self.posts.iter().map(|q| (f - *q).norm_squared()).fold(f64::INFINITY, f64::min);
            e += self.params.post_weight * robust(d2, pc2);
        }
        e
    }

    /// The error and its gradient in (x, y, θ).
    fn gradient(&self, lines: &[Point2<Robot>], posts: &[Point2<Robot>], pose: Pose2, c2: f64, pc2: f64) -> [f64; 3] {
        let (s, c) = pose.heading.sin_cos();
        let (x, y) = (pose.position.x, pose.position.y);
        let mut g = [0.0; 3];
        for p in lines {
            let (rx, ry) = (c * p.x - s * p.y, s * p.x + c * p.y);
            let (d, gx, gy) = self.map.sample_at(x + rx, y + ry);
            let k = 2.0 * d * c2 / (c2 + d * d).powi(2);
            g[0] += k * gx;
            g[1] += k * gy;
            g[2] += k * (-gx * ry + gy * rx);
        }
        for p in posts {
            let (rx, ry) = (c * p.x - s * p.y, s * p.x + c * p.y);
            let f = Point2::<Field>::new(x + rx, y + ry);
            let q = self
                .posts
                .iter()
                .min_by(|a, b| (f - **a).norm_squared().total_cmp(&(f - **b).norm_squared()))
                .expect("four posts");
            let r: Vec2<Field> = f - *q;
            let d2 = r.norm_squared();
            let k = self.params.post_weight * pc2 / (pc2 + d2).powi(2) * 2.0;
            g[0] += k * r.x;
            g[1] += k * r.y;
            g[2] += k * (-r.x * ry + r.y * rx);
        }
        g
    }

    /// RPROP from `start`.
    fn rprop(
        &self,
        lines: &[Point2<Robot>],
        posts: &[Point2<Robot>],
        start: Pose2,
        c2: f64,
        pc2: f64,
        iterations: usize,
    ) -> Pose2 {
        let p = &self.params;
        let mut pose = start;
        let mut step = [p.initial_step_position, p.initial_step_position, p.initial_step_heading];
        let max = [p.max_step_position, p.max_step_position, p.max_step_heading];
        let mut last = [0.0; 3];
        for _ in 0..iterations {
            let g = self.gradient(lines, posts, pose, c2, pc2);
            let mut delta = [0.0; 3];
            for i in 0..3 {
                if g[i] * last[i] > 0.0 {
                    step[i] = (step[i] * p.increase).min(max[i]);
                } else if g[i] * last[i] < 0.0 {
                    step[i] *= p.decrease;
                }
                delta[i] = -g[i].signum() * step[i];
                last[i] = g[i];
            }
            pose = Pose2 {
                position: Point2::new(pose.position.x + delta[0], pose.position.y + delta[1]),
                heading: wrap_angle(pose.heading + delta[2]),
            };
        }
        pose
    }

    /// The algorithm itself: the pose of the request's cloud on the field.
    pub fn localize(&self, request: &LocalizationRequest) -> LocalizationResult {
        let p = &self.params;
        let lines = spread(&request.lines, p.max_points);
        let posts = &request.posts;
        let none = LocalizationResult { id: request.id, pose: None, quality: 0.0, points: lines.len(), ties: 0 };
        if lines.len() < p.min_points {
            return none;
        }
        let score = spread(&lines, p.score_points);
        let cc2 = p.coarse_error_width.powi(2);
        let pc2 = p.post_error_width.powi(2);
        // Grid search: rotate the score points once per heading.
        let (ex, ey) = self.extent;
        let nx = (ex / p.grid_step).floor() as i64;
        let ny = (ey / p.grid_step).floor() as i64;
        let nh = (std::f64::consts::TAU / p.heading_step).round().max(1.0) as usize;
        let mut scored: Vec<(f64, Pose2)> = Vec::with_capacity(((2 * nx + 1) * (2 * ny + 1)) as usize * nh);
        let mut rotated = Vec::with_capacity(score.len());
        let mut rotated_posts = Vec::with_capacity(posts.len());
        for k in 0..nh {
            let heading = wrap_angle(k as f64 * std::f64::consts::TAU / nh as f64);
            let (s, c) = heading.sin_cos();
            rotated.clear();
            rotated.extend(score.iter().map(|q| (c * q.x - s * q.y, s * q.x + c * q.y)));
            rotated_posts.clear();
            rotated_posts.extend(posts.iter().map(|q| (c * q.x - s * q.y, s * q.x + c * q.y)));
            for ix in -nx..=nx {
                for iy in -ny..=ny {
                    let (x, y) = (ix as f64 * p.grid_step, iy as f64 * p.grid_step);
                    let mut e = 0.0;
                    for &(rx, ry) in &rotated {
                        let d = self.map.distance_at(x + rx, y + ry);
                        e += robust(d * d, cc2);
                    }
                    for &(rx, ry) in &rotated_posts {
                        let f = Point2::<Field>::new(x + rx, y + ry);
                        let d2 = self.posts.iter().map(|q| (f - *q).norm_squared()).fold(f64::INFINITY, f64::min);
                        e += p.post_weight * robust(d2, pc2);
                    }
                    scored.push((e, Pose2 { position: Point2::new(x, y), heading }));
                }
            }
        }
        let keep = p.candidates.min(scored.len());
        scored.select_nth_unstable_by(keep - 1, |a, b| a.0.total_cmp(&b.0));
        scored.truncate(keep);
        let c2 = p.error_width.powi(2);
        let weight = lines.len() as f64 + p.post_weight * posts.len() as f64;
        let mut refined: Vec<(f64, Pose2)> = scored
            .iter()
            .map(|&(_, start)| {
                let coarse = self.rprop(&lines, posts, start, cc2, pc2, p.coarse_iterations);
                let fine = self.rprop(&lines, posts, coarse, c2, pc2, p.fine_iterations);
                (1.0 - self.error(&lines, posts, fine, c2, pc2) / weight, fine)
            })
            .collect();
        refined.sort_by(|a, b| b.0.total_cmp(&a.0));
        let best = refined[0].0;
        // Distinct poses that fit about as well as the best: ties.
        let mut ties: Vec<(f64, Pose2)> = Vec::new();
        for &(q, pose) in refined.iter().filter(|(q, _)| *q >= best - p.tie_quality) {
            let same = ties.iter().any(|(_, t)| {
                t.position.distance(pose.position) < 2.0 * p.grid_step
                    && wrap_angle(t.heading - pose.heading).abs() < 2.0 * p.heading_step
            });
            if !same {
                ties.push((q, pose));
            }
        }
        let prior = request.prior;
        let heading_weight = if request.prior_heading { p.prior_heading_weight } else { 0.0 };
        let cost = |pose: &Pose2| {
            pose.position.distance(prior.position) + heading_weight * wrap_angle(pose.heading - prior.heading).abs()
        };
        let (quality, pose) =
            ties.iter().copied().min_by(|a, b| cost(&a.1).total_cmp(&cost(&b.1))).expect("at least the best");
        LocalizationResult { id: request.id, pose: Some(pose), quality, points: lines.len(), ties: ties.len() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::spl_agent::SplAgentParams;

    fn setup() -> (SplLocalizer, LeagueProfile) {
        let profile = crate::league::tests::spl();
        let params = SplAgentParams::builtin();
        let map = Arc::new(DistanceMap::new(&profile, &params.map));
        (SplLocalizer::new(params.localizer, map, &profile), profile)
    }

    /// Line points within `range` of the robot at `truth`, seen all round but the back.
    fn cloud(profile: &LeagueProfile, truth: Pose2, range: f64) -> (Vec<Point2<Robot>>, Vec<Point2<Robot>>) {
        let lines = crate::league::line_samples(profile, 0.1)
            .into_iter()
            .map(|p| truth.to_robot(p))
            .filter(|p| p.coords().norm() < range && p.coords().angle().abs() < 2.35)
            .collect();
        let posts = crate::league::goal_posts(profile)
            .into_iter()
            .map(|p| truth.to_robot(p))
            .filter(|p| p.coords().norm() < 5.0 && p.coords().angle().abs() < 2.35)
            .collect();
        (lines, posts)
    }

    #[test]
    fn finds_the_pose_anywhere_and_the_prior_breaks_the_symmetry() {
        let (loc, profile) = setup();
        for truth in [Pose2::new(-2.0, 1.0, 0.4), Pose2::new(1.2, -2.2, 2.5), Pose2::new(-3.6, -0.5, -0.3)] {
            let (lines, posts) = cloud(&profile, truth, 3.0);
            let prior = Pose2::new(truth.position.x + 0.8, truth.position.y - 0.5, truth.heading + 0.5);
            let r = loc.localize(&LocalizationRequest {
                lines: lines.clone(),
                posts: posts.clone(),
                prior,
                prior_heading: true,
                id: 1,
            });
            let pose = r.pose.unwrap();
            assert!(pose.position.distance(truth.position) < 0.03, "{truth:?} -> {pose:?} ({r:?})");
            assert!(wrap_angle(pose.heading - truth.heading).abs() < 0.02, "{truth:?} -> {pose:?}");
            assert!(r.quality > 0.9, "{r:?}");
            // A prior on the other half picks the mirror image.
            let mirrored = loc.localize(&LocalizationRequest {
                lines: lines.clone(),
                posts: posts.clone(),
                prior: prior.mirrored(),
                prior_heading: true,
                id: 2,
            });
            let m = mirrored.pose.unwrap();
            assert!(m.position.distance(truth.mirrored().position) < 0.03, "{m:?}");
            // Knowing only the half (after a penalty) picks the pose on that half.
            let half = Pose2::new(truth.position.x.signum() * 2.25, 0.0, truth.heading + 3.0);
            let r = loc.localize(&LocalizationRequest { lines, posts, prior: half, prior_heading: false, id: 3 });
            assert!(r.pose.unwrap().position.distance(truth.position) < 0.03, "{r:?}");
        }
    }

    #[test]
    fn the_result_arrives_only_after_the_request_and_a_poll() {
        let (mut loc, profile) = setup();
        let truth = Pose2::new(-1.0, 0.5, 0.0);
        let (lines, posts) = cloud(&profile, truth, 3.0);
        for _ in 0..250 {
            assert!(!loc.step(), "nothing to do without a request");
        }
        assert!(!loc.ready() && loc.take_result().is_none());
        loc.request(LocalizationRequest { lines, posts, prior: truth, prior_heading: true, id: 7 }).unwrap();
        assert!(loc.request(LocalizationRequest::default()).is_err(), "one at a time");
        let p = SplAgentParams::builtin().localizer;
        let mut cycles = 0;
        while !loc.ready() {
            assert!(loc.busy());
            loc.step();
            cycles += 1;
            assert!(cycles <= p.poll_period_cycles + p.compute_cycles, "too slow");
        }
        assert!(cycles >= p.compute_cycles.max(1), "arrived after {cycles} cycles");
        let r = loc.take_result().unwrap();
        assert_eq!(r.id, 7);
        assert!(r.pose.unwrap().position.distance(truth.position) < 0.05);
        assert!(!loc.ready() && !loc.busy() && loc.runs() == 1);
    }

    #[test]
    fn too_few_points_give_no_pose() {
        let (loc, _) = setup();
        let r = loc.localize(&LocalizationRequest { lines: vec![Point2::new(1.0, 0.0)], ..Default::default() });
        assert_eq!(r.pose, None);
    }
}
