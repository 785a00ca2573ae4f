//! Camera pose matching (thesis §5.2.2.2, Algorithm 10): a bounded,
//! timestamped history of one camera's poses, one per agent cycle (10 ms),
//! and the pose at a frame's capture time.
//!
//! Vision runs far slower than the agent (137.8 ± 68.2 ms a frame in the
//! thesis), so by the time a frame's points arrive the camera has moved on;
//! projecting them with the pose of the capture moment keeps them true.
//! The thesis keeps one list per camera: so does the agent, one
//! [`PoseHistory`] each.
//!
//! Algorithm 10 takes the pose whose timestamp is nearest the capture time
//! ([`SyncMode::Nearest`]); ties go to the older pose, as its strict `<`
//! scan from the oldest does. Its last line indexes the list with
//! `minTimeLapse`, evidently meaning `poseIdx`; that is what is done here.
//! Its initial `minTimeLapse` of 10000 ms becomes the parameter
//! `max_time_lapse`: no pose that near is an error, not pose −1.
//! Beyond the thesis, [`SyncMode::Interpolated`] blends the two poses around
//! the capture time, linearly (angles along the shorter way).

use crate::config::{ConfigError, invalid, parse_toml};
use crate::frames::{Point2, wrap_angle};
use crate::humanoid::camera_pose::CameraPose;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SyncMode {
    /// Algorithm 10: the pose nearest the capture time.
    Nearest,
    /// Linear between the poses before and after the capture time.
    Interpolated,
}

/// `assets/robot/pose_history.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseHistoryParams {
    /// The agent cycle, one pose each, s.
    pub cycle_period: f64,
    /// How far back the history reaches, s: the slowest frame's delay.
    pub duration: f64,
    /// A pose further than this from the capture time does not match it, s.
    pub max_time_lapse: f64,
    pub mode: SyncMode,
}

impl PoseHistoryParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        p.validate().map_err(|m| invalid(source_name, m))?;
        Ok(p)
    }

    pub fn builtin() -> Self {
        Self::from_toml(include_str!("../../../assets/robot/pose_history.toml"), "assets/robot/pose_history.toml")
            .expect("the built-in pose history file is valid")
    }

    pub fn validate(&self) -> Result<(), String> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.cycle_period) {
            return Err("cycle_period must be positive".into());
        }
        if !(positive(self.duration) && self.duration >= self.cycle_period) {
            return Err("duration must be at least one cycle_period".into());
        }
        if !positive(self.max_time_lapse) {
            return Err("max_time_lapse must be positive".into());
        }
        Ok(())
    }

    /// Poses kept: one per cycle over `duration`, plus the current one.
    pub fn capacity(&self) -> usize {
        // Validated positive and finite; the rounding absorbs 1.0 / 0.01 = 99.999….
        (self.duration / self.cycle_period - 1e-9).ceil() as usize + 1
    }
}

/// One cycle's camera pose with the time it was measured, s.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StampedPose {
    pub time: f64,
    pub pose: CameraPose,
}

/// The pose for a frame, and how far its source lies from the capture time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SyncedPose {
    pub pose: CameraPose,
    /// Nearest history pose's time minus the capture time, s (Algorithm
    /// 10's `currTimeLapse`); 0 when interpolated between two.
    pub time_lapse: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PoseHistoryError {
    #[error("pose history parameters: {0}")]
    InvalidParams(String),
    #[error("time {0} is not finite")]
    NonFiniteTime(f64),
    #[error("pose at {time} s is not after the last one at {last} s")]
    NotAfterLast { time: f64, last: f64 },
    #[error("the pose history is empty")]
    Empty,
    #[error("no pose within {max_time_lapse} s of capture time {capture_time} s (nearest {nearest_lapse} s away)")]
    NoPoseNear { capture_time: f64, nearest_lapse: f64, max_time_lapse: f64 },
}

/// One camera's recent poses, oldest first.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseHistory {
    params: PoseHistoryParams,
    capacity: usize,
    poses: VecDeque<StampedPose>,
}

impl PoseHistory {
    pub fn new(params: PoseHistoryParams) -> Result<Self, PoseHistoryError> {
        params.validate().map_err(PoseHistoryError::InvalidParams)?;
        let capacity = params.capacity();
        Ok(Self { params, capacity, poses: VecDeque::with_capacity(capacity) })
    }

    pub fn params(&self) -> &PoseHistoryParams {
        &self.params
    }
    pub fn capacity(&self) -> usize {
        self.capacity
    }
    pub fn len(&self) -> usize {
        self.poses.len()
    }
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }
    pub fn latest(&self) -> Option<&StampedPose> {
        self.poses.back()
    }
    pub fn iter(&self) -> impl Iterator<Item = &StampedPose> {
        self.poses.iter()
    }
    /// After a fall, say: old poses say nothing about the new stance.
    pub fn clear(&mut self) {
        self.poses.clear();
    }

    /// Records this cycle's pose; the oldest goes when the history is full.
    pub fn push(&mut self, time: f64, pose: CameraPose) -> Result<(), PoseHistoryError> {
        if !time.is_finite() {
            return Err(PoseHistoryError::NonFiniteTime(time));
        }
        if let Some(last) = self.poses.back()
            && time <= last.time
        {
            return Err(PoseHistoryError::NotAfterLast { time, last: last.time });
        }
        if self.poses.len() == self.capacity {
            self.poses.pop_front();
        }
        self.poses.push_back(StampedPose { time, pose });
        Ok(())
    }

    /// Algorithm 10: the index of the pose nearest `capture_time`, and its lapse.
    fn nearest(&self, capture_time: f64) -> Option<(usize, f64)> {
        let mut min_time_lapse = f64::INFINITY;
        let mut pose_idx = None;
        for (t, p) in self.poses.iter().enumerate() {
            let curr_time_lapse = p.time - capture_time;
            if curr_time_lapse.abs() < min_time_lapse {
                pose_idx = Some((t, curr_time_lapse));
                min_time_lapse = curr_time_lapse.abs();
            }
        }
        pose_idx
    }

    /// The camera pose when the frame captured at `capture_time` was grabbed.
    pub fn pose_at(&self, capture_time: f64) -> Result<SyncedPose, PoseHistoryError> {
        if !capture_time.is_finite() {
            return Err(PoseHistoryError::NonFiniteTime(capture_time));
        }
        let (idx, lapse) = self.nearest(capture_time).ok_or(PoseHistoryError::Empty)?;
        let max = self.params.max_time_lapse;
        if lapse.abs() > max {
            return Err(PoseHistoryError::NoPoseNear { capture_time, nearest_lapse: lapse, max_time_lapse: max });
        }
        let nearest = self.poses[idx];
        if self.params.mode == SyncMode::Interpolated {
            // The neighbour on the other side of the capture time, if it is near enough too.
            let other = if lapse < 0.0 { idx.checked_add(1) } else { idx.checked_sub(1) };
            if let Some(other) = other.and_then(|i| self.poses.get(i))
                && (other.time - capture_time).abs() <= max
                && lapse != 0.0
            {
                let (a, b) = if lapse < 0.0 { (nearest, *other) } else { (*other, nearest) };
                let s = (capture_time - a.time) / (b.time - a.time);
                return Ok(SyncedPose { pose: interpolate(&a.pose, &b.pose, s), time_lapse: 0.0 });
            }
        }
        Ok(SyncedPose { pose: nearest.pose, time_lapse: lapse })
    }
}

/// `a` at `s = 0`, `b` at `s = 1`; angles along the shorter way.
pub fn interpolate(a: &CameraPose, b: &CameraPose, s: f64) -> CameraPose {
    let lerp = |x: f64, y: f64| x + (y - x) * s;
    let angle = |x: f64, y: f64| wrap_angle(x + wrap_angle(y - x) * s);
    CameraPose {
        height: lerp(a.height, b.height),
        position: Point2::new(lerp(a.position.x, b.position.x), lerp(a.position.y, b.position.y)),
        roll: angle(a.roll, b.roll),
        pitch: angle(a.pitch, b.pitch),
        yaw: angle(a.yaw, b.yaw),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(mode: SyncMode) -> PoseHistoryParams {
        PoseHistoryParams { mode, ..PoseHistoryParams::builtin() }
    }

    /// The head turning left at 0.5 rad/s, one pose per 10 ms cycle.
    fn turning(history: &mut PoseHistory, from: f64, cycles: usize) {
        for k in 0..cycles {
            let t = from + k as f64 * 0.01;
            let pose =
                CameraPose { height: 0.5, position: Point2::new(0.05, 0.0), roll: 0.0, pitch: 0.3, yaw: 0.5 * t };
            history.push(t, pose).unwrap();
        }
    }

    #[test]
    fn builtin_params_keep_one_second_at_the_10_ms_cycle() {
        let p = PoseHistoryParams::builtin();
        assert_eq!(p.cycle_period, 0.01);
        assert_eq!(p.mode, SyncMode::Nearest);
        assert_eq!(p.capacity(), 101);
        let h = PoseHistory::new(p).unwrap();
        assert_eq!(h.capacity(), 101);
    }

    #[test]
    fn nearest_pose_is_the_one_of_the_capture_time() {
        let mut h = PoseHistory::new(params(SyncMode::Nearest)).unwrap();
        turning(&mut h, 10.0, 50);
        // Captured at 10.133: the pose of 10.13 is nearest, 3 ms before.
        let s = h.pose_at(10.133).unwrap();
        assert!((s.pose.yaw - 0.5 * 10.13).abs() < 1e-12, "{s:?}");
        assert!((s.time_lapse + 0.003).abs() < 1e-9, "{s:?}");
        // 10.137: 10.14 is nearer.
        assert!((h.pose_at(10.137).unwrap().pose.yaw - 0.5 * 10.14).abs() < 1e-12);
        // Exactly half way: the older pose, as Algorithm 10's strict `<` gives.
        let mut h2 = PoseHistory::new(PoseHistoryParams { max_time_lapse: 1.0, ..params(SyncMode::Nearest) }).unwrap();
        let pose = h.latest().unwrap().pose;
        h2.push(1.0, CameraPose { yaw: 1.0, ..pose }).unwrap();
        h2.push(2.0, CameraPose { yaw: 2.0, ..pose }).unwrap();
        assert_eq!(h2.pose_at(1.5).unwrap().pose.yaw, 1.0);
    }

    #[test]
    fn interpolated_pose_lies_between_its_neighbours() {
        let mut h = PoseHistory::new(params(SyncMode::Interpolated)).unwrap();
        turning(&mut h, 10.0, 50);
        for capture in [10.133, 10.137, 10.2, 10.0001] {
            let s = h.pose_at(capture).unwrap();
            assert!(wrap_angle(s.pose.yaw - 0.5 * capture).abs() < 1e-9, "{capture}: {s:?}");
        }
        // Past the newest pose there is nothing to blend with: the newest, within reach.
        let s = h.pose_at(10.495).unwrap();
        assert!((s.pose.yaw - 0.5 * 10.49).abs() < 1e-12 && (s.time_lapse + 0.005).abs() < 1e-9);
    }

    #[test]
    fn interpolation_takes_the_shorter_way_round() {
        let base = CameraPose { height: 0.4, position: Point2::new(0.0, 0.0), roll: 0.0, pitch: 0.0, yaw: 3.1 };
        let mid = interpolate(&base, &CameraPose { height: 0.6, yaw: -3.1, ..base }, 0.5);
        assert!((mid.yaw.abs() - std::f64::consts::PI).abs() < 1e-12 && (mid.height - 0.5).abs() < 1e-12, "{mid:?}");
    }

    #[test]
    fn the_history_is_bounded() {
        let mut h = PoseHistory::new(params(SyncMode::Nearest)).unwrap();
        turning(&mut h, 0.0, 300);
        assert_eq!(h.len(), h.capacity());
        assert!((h.iter().next().unwrap().time - 1.99).abs() < 1e-9);
        // A frame older than the history finds no pose.
        assert!(matches!(h.pose_at(1.0), Err(PoseHistoryError::NoPoseNear { .. })));
        assert!(h.pose_at(1.99).is_ok());
        h.clear();
        assert_eq!(h.pose_at(2.5), Err(PoseHistoryError::Empty));
    }

    #[test]
    fn bad_input_gets_clear_errors() {
        let mut h = PoseHistory::new(params(SyncMode::Nearest)).unwrap();
        turning(&mut h, 0.0, 3);
        let pose = h.latest().unwrap().pose;
        assert_eq!(h.push(0.02, pose), Err(PoseHistoryError::NotAfterLast { time: 0.02, last: 0.02 }));
        assert_eq!(h.push(f64::NAN, pose).unwrap_err().to_string(), "time NaN is not finite");
        assert!(matches!(h.pose_at(f64::INFINITY), Err(PoseHistoryError::NonFiniteTime(_))));
        let text = include_str!("../../../assets/robot/pose_history.toml");
        for (from, to, expected) in [
            ("cycle_period = 0.01", "cycle_period = 0.0", "cycle_period"),
            ("duration = 1.0", "duration = 0.001", "duration"),
            ("max_time_lapse = 0.05", "max_time_lapse = -1.0", "max_time_lapse"),
            ("mode = \"nearest\"", "mode = \"closest\"", "closest"),
        ] {
            assert!(text.contains(from), "{from}");
            let e = PoseHistoryParams::from_toml(&text.replacen(from, to, 1), "h.toml").unwrap_err();
            assert!(e.message.contains(expected), "{expected}: {e}");
        }
        assert!(PoseHistory::new(PoseHistoryParams { duration: -1.0, ..PoseHistoryParams::builtin() }).is_err());
    }
}
