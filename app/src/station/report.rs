//! What `station --headless --json` prints: the figures of a listening run.

use crate::station::log::LogSummary;
use serde::Serialize;
use std::collections::BTreeMap;
use touchline_agent::worldstate::RobotId;

#[derive(Debug, Serialize)]
pub struct RobotReport {
    pub messages: u64,
    /// The robot's own cycle counter in its last message.
    pub last_cycle: u32,
    /// Pose (x m, y m, heading rad) in its first and last message.
    pub first_pose: [f64; 3],
    pub last_pose: [f64; 3],
    /// Its longest silence up to the end of listening, ms: how stale the
    /// station's picture of it got.
    pub max_staleness_ms: f64,
}

#[derive(Debug, Serialize)]
pub struct StationReport {
    pub seconds: f64,
    pub robots_heard: Vec<RobotId>,
    /// Shared states received.
    pub messages: u64,
    /// World-model details received (the robots' per-stage layers).
    pub details: u64,
    pub decode_errors: u64,
    /// Commands are not authenticated yet; nothing can be rejected.
    pub auth_rejects: u64,
    /// Longest silence of any heard robot, up to the end of listening, ms.
    pub max_staleness_ms: f64,
    pub latency_ms_p50: f64,
    pub latency_ms_p99: f64,
    pub per_robot: BTreeMap<String, RobotReport>,
    /// With `--log-dir` only: what was logged, and the merged file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub log: Option<LogSummary>,
}
