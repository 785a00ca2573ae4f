//! When a body stopped after its commands stopped coming: the figure "robot
//! stopped after its agent dies" (issue 8). The simulated body's watchdog
//! (DESIGN.md "Processes and data flow": it "stops if it hears no actuator
//! command for 100 ms", `body.command_timeout` in assets/sim/msl.toml) cuts
//! the motors; this log stamps, on the wall clock, the last command a body
//! heard and the step at which it came to rest, so a test that kills an
//! agent can time the stop from the kill.

use serde::Serialize;
use std::collections::BTreeMap;
use touchline_agent::worldstate::RobotId;
use touchline_sim::{HOME_TEAM, Simulator};

/// One body brought to rest by its watchdog while it was moving.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BodyStop {
    pub robot: RobotId,
    /// Wall clock of the last command it heard, µs since the Unix epoch.
    pub last_command_unix_us: u64,
    /// Wall clock of the step that left it with zero velocity.
    pub stopped_unix_us: u64,
    pub stopped_after_last_command_ms: f64,
    /// Its speed the step before, m/s.
    pub speed_before_m_s: f64,
}

#[derive(Clone, Debug, Default)]
pub struct BodyStopLog {
    last_command_us: BTreeMap<RobotId, u64>,
    /// Each body's speed and turn rate at the last step.
    moving: BTreeMap<RobotId, (f64, f64)>,
    stops: Vec<BodyStop>,
}

impl BodyStopLog {
    /// Robot `id` heard a command at `unix_us`.
    pub fn command(&mut self, id: RobotId, unix_us: u64) {
        self.last_command_us.insert(id, unix_us);
    }

    /// After a step taken at `unix_us`: notes every home robot of `robots`
    /// that was moving and now stands because its watchdog ran out.
    pub fn observe(&mut self, sim: &Simulator, robots: &[RobotId], unix_us: u64) {
        let timeout = sim.params.body.command_timeout;
        for &id in robots {
            let Some(i) = sim.robot_index(HOME_TEAM, id) else { continue };
            let r = &sim.robots()[i];
            let now = (r.velocity.norm(), r.omega.abs());
            let before = self.moving.insert(id, now).unwrap_or((0.0, 0.0));
            let was_moving = before.0 > 0.0 || before.1 > 0.0;
            let rests = now == (0.0, 0.0) && r.watchdog_stopped(sim.time(), timeout);
            if was_moving
                && rests
                && let Some(&last) = self.last_command_us.get(&id)
            {
                self.stops.push(BodyStop {
                    robot: id,
                    last_command_unix_us: last,
                    stopped_unix_us: unix_us,
                    stopped_after_last_command_ms: unix_us.saturating_sub(last) as f64 / 1000.0,
                    speed_before_m_s: before.0,
                });
            }
        }
    }

    pub fn stops(&self) -> &[BodyStop] {
        &self.stops
    }

    pub fn into_stops(self) -> Vec<BodyStop> {
        self.stops
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::frames::Twist2;
    use touchline_agent::messages::ActuatorCommand;

    #[test]
    fn a_driving_body_left_without_commands_is_logged_once_at_rest() {
        let setup = crate::setup::Setup::load(None).unwrap();
        let mut sim = Simulator::new(setup.profile.clone(), setup.sim.clone(), 1);
        let dt_us = (sim.params.physics_dt * 1e6) as u64;
        let cmd = ActuatorCommand { robot: 2, velocity: Twist2 { vx: 1.5, vy: 0.0, omega: 0.0 }, ..Default::default() };
        let mut log = BodyStopLog::default();
        let mut clock = 1_000_000u64;
        for _ in 0..100 {
            sim.command(HOME_TEAM, 2, cmd);
            log.command(2, clock);
            sim.step();
            clock += dt_us;
            log.observe(&sim, &[2], clock);
        }
        assert!(log.stops().is_empty(), "still commanded, still driving");
        let last_command = clock - dt_us;
        for _ in 0..50 {
            sim.step();
            clock += dt_us;
            log.observe(&sim, &[2], clock);
        }
        let stops = log.stops();
        assert_eq!(stops.len(), 1, "{stops:?}");
        assert_eq!(stops[0].last_command_unix_us, last_command);
        assert!(stops[0].speed_before_m_s > 1.0, "{stops:?}");
        // The watchdog's timeout, to within a physics step or two.
        let timeout_ms = sim.params.body.command_timeout * 1000.0;
        let step_ms = sim.params.physics_dt * 1000.0;
        let after = stops[0].stopped_after_last_command_ms;
        assert!(after > timeout_ms && after <= timeout_ms + 2.0 * step_ms, "{after} ms");
    }
}
