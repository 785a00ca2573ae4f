//! The monitor's and the agent heartbeat's parameters, from
//! `assets/monitor/monitor.toml` (thesis §3.2.1.2).

use serde::{Deserialize, Serialize};
use std::time::Duration;
use touchline_agent::config::{ConfigError, invalid, parse_toml};

pub const BUILTIN_MONITOR: &str = include_str!("../../../assets/monitor/monitor.toml");

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonitorParams {
    pub agent: AgentHeartbeatParams,
    pub supervisor: SupervisorParams,
}

/// What an agent's heartbeat says of its body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AgentHeartbeatParams {
    /// No sensor frame for this long means no body, s.
    pub no_body_after_s: f64,
}

/// How the monitor watches its agents.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupervisorParams {
    /// Check period, s.
    pub poll_s: f64,
    /// A heartbeat silent for longer means hung, s.
    pub hung_after_s: f64,
    /// Time a started agent has for its first beat, s.
    pub startup_grace_s: f64,
    /// Time from SIGTERM to SIGKILL when stopping, s.
    pub stop_grace_s: f64,
    /// Wait before restarting an agent that exited without ever beating, s.
    pub restart_backoff_s: f64,
}

impl SupervisorParams {
    pub fn poll(&self) -> Duration {
        Duration::from_secs_f64(self.poll_s)
    }
    pub fn hung_after(&self) -> Duration {
        Duration::from_secs_f64(self.hung_after_s)
    }
    pub fn startup_grace(&self) -> Duration {
        Duration::from_secs_f64(self.startup_grace_s)
    }
    pub fn stop_grace(&self) -> Duration {
        Duration::from_secs_f64(self.stop_grace_s)
    }
    pub fn restart_backoff(&self) -> Duration {
        Duration::from_secs_f64(self.restart_backoff_s)
    }
}

impl MonitorParams {
    pub fn from_toml(text: &str, source_name: &str) -> Result<Self, ConfigError> {
        let p: Self = parse_toml(text, source_name)?;
        p.validate().map_err(|m| invalid(source_name, m))?;
        Ok(p)
    }

    /// The file at `path`, or the built-in one.
    pub fn load(path: Option<&std::path::Path>) -> Result<Self, ConfigError> {
        match path {
            None => Ok(Self::builtin()),
            Some(p) => {
                let name = p.display().to_string();
                let text = std::fs::read_to_string(p).map_err(|e| invalid(&name, format!("cannot read: {e}")))?;
                Self::from_toml(&text, &name)
            }
        }
    }

    pub fn builtin() -> Self {
        Self::from_toml(BUILTIN_MONITOR, "assets/monitor/monitor.toml").expect("the built-in monitor file is valid")
    }

    fn validate(&self) -> Result<(), String> {
        let s = &self.supervisor;
        let positive = [
            ("agent.no_body_after_s", self.agent.no_body_after_s),
            ("supervisor.poll_s", s.poll_s),
            ("supervisor.hung_after_s", s.hung_after_s),
            ("supervisor.startup_grace_s", s.startup_grace_s),
            ("supervisor.stop_grace_s", s.stop_grace_s),
            ("supervisor.restart_backoff_s", s.restart_backoff_s),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be a positive number of seconds, got {v}"));
            }
        }
        if s.poll_s >= s.hung_after_s {
            return Err("supervisor.poll_s must be shorter than supervisor.hung_after_s".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_file_parses() {
        let p = MonitorParams::builtin();
        assert_eq!(p.supervisor.hung_after_s, 0.3);
        assert!(p.agent.no_body_after_s > 0.0);
    }

    #[test]
    fn bad_files_name_the_line_or_the_field() {
        let unknown = BUILTIN_MONITOR.replace("poll_s", "pol_s");
        let e = MonitorParams::from_toml(&unknown, "m.toml").unwrap_err();
        assert!(e.to_string().contains("m.toml:"), "{e}");
        let negative = BUILTIN_MONITOR.replace("hung_after_s = 0.3", "hung_after_s = -1");
        let e = MonitorParams::from_toml(&negative, "m.toml").unwrap_err();
        assert!(e.to_string().contains("hung_after_s"), "{e}");
        let slow_poll = BUILTIN_MONITOR.replace("poll_s = 0.01", "poll_s = 1.0");
        assert!(MonitorParams::from_toml(&slow_poll, "m.toml").is_err());
    }
}
