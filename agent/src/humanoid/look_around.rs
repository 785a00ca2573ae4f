//! The look-around of the SPL localization (thesis §5.2.3): the robot stops
//! and stands still, moves its head to each configured direction in turn,
//! and at each one gathers the line points (and goal posts) that vision
//! reports, already projected to the ground. The views are merged into one
//! cloud in the robot frame of the look-around's start, each through the
//! robot's motion since then (odometry; nearly none, as it stands), the
//! merging of Fig. 5.17–5.18. With the head's yaw range and the lens'
//! opening, everything but the 90° behind the robot is covered.
//! Parameters: the `[look_around]` section of `assets/agent/spl.toml`.

use crate::config::ConfigError;
use crate::frames::{Point2, Pose2, Robot};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LookAroundParams {
    /// Head yaws visited in order, rad.
    pub head_yaws: Vec<f64>,
    /// Head pitch at every direction, rad.
    pub head_pitch: f64,
    /// Standing still before the first direction: the walk stops and the sway dies out, s.
    pub stop_time: f64,
    /// Waiting after the head arrives, before frames count, s.
    pub settle_time: f64,
    /// Frames (capture instants) gathered at each direction.
    pub frames_per_pose: usize,
    /// The head has arrived when both joints are this near their target, rad.
    pub head_tolerance: f64,
    /// A direction that yields no frames is given up after this long, s.
    pub pose_timeout: f64,
}

impl LookAroundParams {
    pub fn validate(&self, source_name: &str) -> Result<(), ConfigError> {
        let bad = |m: &str| Err(crate::config::invalid(source_name, format!("look_around.{m}")));
        if self.head_yaws.is_empty() || self.head_yaws.iter().any(|y| !y.is_finite()) {
            return bad("head_yaws must be a non-empty list of finite angles");
        }
        let times = [self.stop_time, self.settle_time, self.head_tolerance];
        if times.iter().any(|v| !(v.is_finite() && *v >= 0.0)) || self.pose_timeout.is_nan() || self.pose_timeout <= 0.0
        {
            return bad("stop_time, settle_time and head_tolerance must be >= 0, pose_timeout > 0");
        }
        if self.frames_per_pose == 0 {
            return bad("frames_per_pose must be at least 1");
        }
        Ok(())
    }
}

/// One projected frame as the look-around takes it.
#[derive(Clone, Debug)]
pub struct GroundView<'a> {
    pub capture_time: f64,
    /// The robot's pose at capture relative to the look-around's start
    /// (odometry): x, y in the start's robot frame, heading relative.
    pub motion: Pose2,
    pub lines: &'a [Point2<Robot>],
    pub posts: &'a [Point2<Robot>],
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum LookAroundPhase {
    Stopping { until: f64 },
    Turning { index: usize, since: f64 },
    Settling { index: usize, until: f64 },
    Gathering { index: usize, since: f64 },
    Done,
}

/// This cycle's orders: where the head should point; the body stands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LookAroundOrder {
    pub head: [f64; 2],
    pub finished: bool,
}

/// The merged cloud, robot frame of the start.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct LookAroundCloud {
    pub lines: Vec<Point2<Robot>>,
    pub posts: Vec<Point2<Robot>>,
    /// Head yaws where frames were gathered, rad.
    pub yaws: Vec<f64>,
    /// Angle around the robot seen by at least one gathered view, degrees.
    pub coverage_deg: f64,
    pub started: f64,
    pub finished: f64,
}

/// One look-around in progress.
#[derive(Clone, Debug)]
pub struct LookAround {
    params: LookAroundParams,
    /// Half the camera's horizontal opening, rad.
    half_fov: f64,
    phase: LookAroundPhase,
    frames_here: Vec<f64>,
    cloud: LookAroundCloud,
}

/// Degrees of the circle covered by views centred on `yaws`, each `half_fov` to either side.
pub fn coverage_deg(yaws: &[f64], half_fov: f64) -> f64 {
    if yaws.is_empty() {
        return 0.0;
    }
    if 2.0 * half_fov >= TAU {
        return 360.0;
    }
    // Intervals on [0, 2π), split where they wrap, then merged.
    let mut spans = Vec::new();
    for &y in yaws {
        let lo = (y - half_fov).rem_euclid(TAU);
        let hi = lo + 2.0 * half_fov;
        if hi > TAU {
            spans.push((lo, TAU));
            spans.push((0.0, hi - TAU));
        } else {
            spans.push((lo, hi));
        }
    }
    spans.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut total, mut cur) = (0.0, spans[0]);
    for &(lo, hi) in &spans[1..] {
        if lo <= cur.1 {
            cur.1 = cur.1.max(hi);
        } else {
            total += cur.1 - cur.0;
            cur = (lo, hi);
        }
    }
    total += cur.1 - cur.0;
    total.to_degrees()
}

impl LookAround {
    /// Starts at `time`; `half_fov` is half the camera's horizontal opening.
    pub fn start(params: LookAroundParams, half_fov: f64, time: f64) -> Self {
        let phase = LookAroundPhase::Stopping { until: time + params.stop_time };
        Self {
            params,
            half_fov,
            phase,
            frames_here: Vec::new(),
            cloud: LookAroundCloud { started: time, ..Default::default() },
        }
    }

    pub fn phase(&self) -> LookAroundPhase {
        self.phase
    }

    pub fn cloud(&self) -> &LookAroundCloud {
        &self.cloud
    }

    /// Takes the finished cloud.
    pub fn into_cloud(self) -> LookAroundCloud {
        self.cloud
    }

    fn target(&self, index: usize) -> [f64; 2] {
        [self.params.head_yaws[index], self.params.head_pitch]
    }

    fn next(&mut self, index: usize, time: f64) {
        self.frames_here.clear();
        self.phase = if index + 1 < self.params.head_yaws.len() {
            LookAroundPhase::Turning { index: index + 1, since: time }
        } else {
            self.cloud.finished = time;
            self.cloud.coverage_deg = coverage_deg(&self.cloud.yaws, self.half_fov);
            LookAroundPhase::Done
        };
    }

    /// One agent cycle: `head` is the measured [yaw, pitch], `views` the
    /// frames delivered this cycle.
    pub fn cycle(&mut self, time: f64, head: [f64; 2], views: &[GroundView<'_>]) -> LookAroundOrder {
        let p = self.params.clone();
        match self.phase {
            LookAroundPhase::Stopping { until } if time >= until => {
                self.phase = LookAroundPhase::Turning { index: 0, since: time };
            }
            LookAroundPhase::Turning { index, since } => {
                let t = self.target(index);
                if (head[0] - t[0]).abs() <= p.head_tolerance && (head[1] - t[1]).abs() <= p.head_tolerance {
                    self.phase = LookAroundPhase::Settling { index, until: time + p.settle_time };
                } else if time - since > p.pose_timeout {
                    self.next(index, time);
                }
            }
            LookAroundPhase::Settling { index, until } if time >= until => {
                self.phase = LookAroundPhase::Gathering { index, since: until };
            }
            _ => {}
        }
        if let LookAroundPhase::Gathering { index, since } = self.phase {
            // Only frames captured after the head settled here count.
            for v in views.iter().filter(|v| v.capture_time >= since) {
                let m = v.motion;
                let to_start = |q: &Point2<Robot>| {
                    let f = m.to_field(*q);
                    Point2::<Robot>::new(f.x, f.y)
                };
                self.cloud.lines.extend(v.lines.iter().map(to_start));
                self.cloud.posts.extend(v.posts.iter().map(to_start));
                if !self.frames_here.contains(&v.capture_time) {
                    self.frames_here.push(v.capture_time);
                }
            }
            if self.frames_here.len() >= p.frames_per_pose {
                self.cloud.yaws.push(self.params.head_yaws[index]);
                self.next(index, time);
            } else if time - since > p.pose_timeout {
                self.next(index, time);
            }
        }
        let head = match self.phase {
            LookAroundPhase::Stopping { .. } => self.target(0),
            LookAroundPhase::Turning { index, .. }
            | LookAroundPhase::Settling { index, .. }
            | LookAroundPhase::Gathering { index, .. } => self.target(index),
            LookAroundPhase::Done => [0.0, self.params.head_pitch],
        };
        LookAroundOrder { head, finished: self.phase == LookAroundPhase::Done }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> LookAroundParams {
        crate::humanoid::spl_agent::SplAgentParams::builtin().look_around
    }

    #[test]
    fn coverage_of_unions() {
        let hf = 30f64.to_radians();
        assert!((coverage_deg(&[0.0], hf) - 60.0).abs() < 1e-9);
        assert!((coverage_deg(&[0.0, 0.5], hf) - (60.0 + 0.5f64.to_degrees())).abs() < 1e-9);
        // Wrapping round the back is not counted twice.
        assert!((coverage_deg(&[3.0, -3.0], hf) - (60.0 + (TAU - 6.0).to_degrees())).abs() < 1e-9);
        assert_eq!(coverage_deg(&[], hf), 0.0);
    }

    #[test]
    fn a_full_look_around_covers_all_but_the_back_and_merges_through_the_motion() {
        let p = params();
        let half_fov = 30.5f64.to_radians();
        let mut la = LookAround::start(p.clone(), half_fov, 0.0);
        let mut head = [0.0, 0.0];
        let (mut t, mut frame_t) = (0.0, 0.0);
        // One point 1 m ahead of the robot in every view; the robot has
        // turned by 0.1 rad since the start, so merged it lies turned.
        let lines = [Point2::<Robot>::new(1.0, 0.0)];
        let motion = Pose2::new(0.0, 0.0, 0.1);
        while t < 60.0 {
            t += 0.01;
            // A head that reaches its target at once, frames every 0.1 s.
            let due = t - frame_t >= 0.1;
            if due {
                frame_t = t;
            }
            let view = GroundView { capture_time: t, motion, lines: &lines, posts: &[] };
            let views = if due { vec![view] } else { Vec::new() };
            let order = la.cycle(t, head, &views);
            head = order.head;
            if order.finished {
                break;
            }
        }
        let cloud = la.into_cloud();
        assert_eq!(cloud.yaws, p.head_yaws, "every direction gathered");
        assert!(cloud.coverage_deg >= 270.0, "{}", cloud.coverage_deg);
        assert!(cloud.lines.len() >= p.head_yaws.len() * p.frames_per_pose);
        for q in &cloud.lines {
            assert!((q.y - 0.1f64.sin()).abs() < 1e-12 && (q.x - 0.1f64.cos()).abs() < 1e-12, "{q:?}");
        }
        assert!(cloud.finished > cloud.started + p.stop_time);
    }

    #[test]
    fn frames_from_before_the_head_settled_are_ignored() {
        let p = params();
        let mut la = LookAround::start(p.clone(), 0.5, 0.0);
        let lines = [Point2::<Robot>::new(1.0, 0.0)];
        let target = [p.head_yaws[0], p.head_pitch];
        // Stopping, then the head arrives at 1 s.
        la.cycle(p.stop_time + 0.01, [0.0, 0.0], &[]);
        la.cycle(1.0, target, &[]);
        let t = 1.0 + p.settle_time + 0.01;
        let early = GroundView { capture_time: 1.0, motion: Pose2::default(), lines: &lines, posts: &[] };
        la.cycle(t, target, &[early]);
        assert!(la.cloud().lines.is_empty(), "{:?}", la.phase());
        let late = GroundView { capture_time: t, motion: Pose2::default(), lines: &lines, posts: &[] };
        la.cycle(t + 0.01, target, &[late]);
        assert_eq!(la.cloud().lines.len(), 1);
    }
}
