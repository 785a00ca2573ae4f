//! What an agent did under each referee call: how many cycles, how fast it
//! told its body to move, and the roles it took (thesis §4.2 stage 7 and
//! §5.1.1.2: stopped robots stand, penalised robots are Penalized). The
//! agent's JSON report carries these, so an end-to-end test can check that
//! the referee's whistle reached the robots.

use serde::Serialize;
use std::collections::BTreeMap;
use touchline_agent::messages::{ActuatorCommand, RefereePhase, RefereeSignal};
use touchline_agent::worldstate::Role;

/// Where the call an agent obeyed came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RefereeSource {
    /// Its body (the simulator's own referee).
    Body,
    /// The basestation's relay of the RefBox.
    Relay,
    /// The SPL GameController.
    GameController,
}

/// Cycles and commanded speeds under one phase.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PhaseFigures {
    pub cycles: u64,
    /// Median and largest commanded translational speed, m/s.
    pub speed_p50: f64,
    pub speed_max: f64,
}

/// The agent's referee figures.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RefereeFigures {
    /// Relays from the station taken (meant for this robot).
    pub relays_received: u64,
    /// Relays for another robot or from another address, ignored.
    pub relays_ignored: u64,
    pub cycles_from_body: u64,
    pub cycles_from_relay: u64,
    pub cycles_from_gamecontroller: u64,
    pub penalized_cycles: u64,
    /// Keyed by phase name: "Stop", "Prepare", "Play".
    pub phases: BTreeMap<String, PhaseFigures>,
    /// Every role taken, in the order first taken.
    pub roles_seen: Vec<String>,
}

/// Gathers [`RefereeFigures`] cycle by cycle.
#[derive(Debug, Default)]
pub struct RefereeTally {
    figures: RefereeFigures,
    speeds: BTreeMap<String, Vec<f64>>,
}

fn phase_name(p: RefereePhase) -> String {
    format!("{p:?}")
}

impl RefereeTally {
    pub fn relay(&mut self, taken: bool) {
        if taken {
            self.figures.relays_received += 1;
        } else {
            self.figures.relays_ignored += 1;
        }
    }

    /// One cycle under `signal` from `source`, which commanded `command`;
    /// `role` is the role in the cycle's shared state, when one was shared.
    pub fn cycle(
        &mut self,
        source: RefereeSource,
        signal: &RefereeSignal,
        command: &ActuatorCommand,
        role: Option<Role>,
    ) {
        let f = &mut self.figures;
        match source {
            RefereeSource::Body => f.cycles_from_body += 1,
            RefereeSource::Relay => f.cycles_from_relay += 1,
            RefereeSource::GameController => f.cycles_from_gamecontroller += 1,
        }
        if signal.penalized {
            f.penalized_cycles += 1;
        }
        let v = command.velocity;
        let speed = v.vx.hypot(v.vy);
        let name = phase_name(signal.phase);
        let phase = f.phases.entry(name.clone()).or_default();
        phase.cycles += 1;
        phase.speed_max = phase.speed_max.max(speed);
        self.speeds.entry(name).or_default().push(speed);
        if let Some(role) = role {
            let role = format!("{role:?}");
            if !f.roles_seen.contains(&role) {
                f.roles_seen.push(role);
            }
        }
    }

    pub fn figures(&self) -> RefereeFigures {
        let mut f = self.figures.clone();
        for (name, speeds) in &self.speeds {
            if let Some(p) = f.phases.get_mut(name) {
                p.speed_p50 = crate::runtime::match_run::quantile(speeds, 0.5);
            }
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use touchline_agent::frames::Twist2;

    fn moving(speed: f64) -> ActuatorCommand {
        ActuatorCommand { velocity: Twist2 { vx: speed, vy: 0.0, omega: 0.0 }, ..Default::default() }
    }

    #[test]
    fn figures_are_kept_per_phase_and_source() {
        let mut t = RefereeTally::default();
        let stop = RefereeSignal { phase: RefereePhase::Stop, ..Default::default() };
        let play = RefereeSignal { phase: RefereePhase::Play, ..Default::default() };
        t.cycle(RefereeSource::Relay, &stop, &moving(0.0), None);
        t.cycle(RefereeSource::Relay, &play, &moving(1.0), Some(Role::Striker));
        t.cycle(RefereeSource::Body, &play, &moving(3.0), Some(Role::Striker));
        let penalized = RefereeSignal { penalized: true, ..stop };
        t.cycle(RefereeSource::GameController, &penalized, &moving(0.0), Some(Role::Penalized));
        t.relay(true);
        t.relay(false);
        let f = t.figures();
        assert_eq!((f.cycles_from_body, f.cycles_from_relay, f.cycles_from_gamecontroller), (1, 2, 1));
        assert_eq!((f.relays_received, f.relays_ignored, f.penalized_cycles), (1, 1, 1));
        assert_eq!(f.phases["Stop"], PhaseFigures { cycles: 2, speed_p50: 0.0, speed_max: 0.0 });
        assert_eq!(f.phases["Play"].cycles, 2);
        assert_eq!(f.phases["Play"].speed_max, 3.0);
        assert_eq!(f.roles_seen, vec!["Striker".to_string(), "Penalized".to_string()]);
    }
}
