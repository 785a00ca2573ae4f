//! The kidnapping scenario (issue 3; thesis §4.4's lost detection and
//! global localization): a match in which home robots are picked up and put
//! down at random poses on the field, one at a time, and each kidnapped
//! robot's belief is followed until it has found itself again.
//!
//! **Recovery**, precisely: after a teleport at time t₀, the robot has
//! recovered when its believed pose stays within `recovered_distance` and
//! `recovered_angle` of the truth for `hold` seconds without a break (every
//! agent cycle of that stretch); the recovery time is from t₀ to the start
//! of that stretch. A stretch that has not started within `window` seconds
//! of t₀ is a failure. In the p95 figure a failure counts as `window`
//! seconds, so the p95 can only meet a target below the window if at least
//! 95 % of the kidnaps recovered.

use crate::matches::statistics::{median, quantile};
use crate::matches::team_match::{CycleTimer, TeamMatch};
use crate::params::SimParams;
use crate::world::simulator::HOME_TEAM;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use touchline_agent::frames::{Pose2, wrap_angle};
use touchline_agent::league::LeagueProfile;
use touchline_agent::math::rng::SimRng;
use touchline_agent::params::AgentParams;
use touchline_agent::worldstate::RobotId;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KidnapParams {
    /// Kidnaps spread evenly over the match ...
    pub count: usize,
    /// ... the first this long after the start, s.
    pub start_after: f64,
    /// Robots are put down at least this far inside the outer lines, m ...
    pub field_margin: f64,
    /// ... and at least this far from where they were, m.
    pub min_jump: f64,
    /// Recovered: within this distance, m ...
    pub recovered_distance: f64,
    /// ... and this heading error, rad ...
    pub recovered_angle: f64,
    /// ... held this long, s ...
    pub hold: f64,
    /// ... starting within this long after the kidnap, s.
    pub window: f64,
}

/// Tries to find a free spot for a kidnapped robot before taking any.
const PLACEMENT_TRIES: usize = 50;
/// Salt of the scenario's random stream, apart from the simulator's.
const KIDNAP_SALT: u64 = 0x4B49_444E;

/// One kidnap and how it ended.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Kidnap {
    /// Simulator time of the teleport, s.
    pub at: f64,
    pub robot: RobotId,
    /// Where it was put down, world frame.
    pub to: Pose2,
    /// Seconds until the recovered stretch began; `None`: not recovered.
    pub recovery_s: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KidnapFigures {
    pub kidnaps: usize,
    pub recovered: usize,
    pub kidnap_recovered_fraction: f64,
    pub kidnap_recovery_s_median: Option<f64>,
    /// Failures count as the whole window (see the module documentation).
    pub kidnap_recovery_s_p95: Option<f64>,
    /// Of the recovered ones.
    pub kidnap_recovery_s_max: Option<f64>,
}

/// The kidnap being followed.
struct Following {
    index: usize,
    streak_since: Option<f64>,
}

/// A match with kidnaps; step it like a [`TeamMatch`].
pub struct KidnapScenario {
    pub team_match: TeamMatch,
    params: KidnapParams,
    /// Teleport times still to come, earliest last.
    schedule: Vec<f64>,
    rng: SimRng,
    following: Option<Following>,
    kidnaps: Vec<Kidnap>,
}

impl KidnapScenario {
    /// A match of `seconds` with the kidnaps of `sim_params.kidnap` spread
    /// over it, each followed for its whole window before the next.
    pub fn new(
        profile: Arc<LeagueProfile>,
        sim_params: SimParams,
        agent_params: AgentParams,
        seed: u64,
        seconds: f64,
    ) -> Self {
        let params = sim_params.kidnap.clone();
        let span = params.window + params.hold;
        let interval = ((seconds - params.start_after) / params.count.max(1) as f64).max(span);
        let mut schedule: Vec<f64> = (0..params.count)
            .map(|k| params.start_after + k as f64 * interval)
            .take_while(|t| t + span <= seconds + 1e-9)
            .collect();
        schedule.reverse();
        KidnapScenario {
            team_match: TeamMatch::new(profile, sim_params, agent_params, seed),
            params,
            schedule,
            rng: SimRng::seeded(seed ^ KIDNAP_SALT),
            following: None,
            kidnaps: Vec::new(),
        }
    }

    pub fn kidnaps(&self) -> &[Kidnap] {
        &self.kidnaps
    }

    /// One physics step: a teleport when one is due, then the match.
    pub fn step(&mut self, timer: &mut impl CycleTimer) {
        let now = self.team_match.sim.time();
        if self.schedule.last().is_some_and(|&t| now >= t - 1e-9) {
            self.schedule.pop();
            self.kidnap(now);
        }
        self.team_match.step(timer);
        if self.team_match.sim.frame_due() {
            self.follow();
        }
    }

    pub fn run(&mut self, seconds: f64, timer: &mut impl CycleTimer) {
        while self.team_match.sim.time() < seconds - 1e-9 {
            self.step(timer);
        }
    }

    fn kidnap(&mut self, now: f64) {
        let sim = &mut self.team_match.sim;
        let ids: Vec<RobotId> = sim.robots().iter().filter(|r| r.team == HOME_TEAM).map(|r| r.id).collect();
        if ids.is_empty() {
            return;
        }
        let robot = ids[((self.rng.uniform() * ids.len() as f64) as usize).min(ids.len() - 1)];
        let Some(i) = sim.robot_index(HOME_TEAM, robot) else { return };
        let from = sim.robots()[i].pose;
        let p = &self.params;
        let (hl, hw) = (sim.profile.half_length() - p.field_margin, sim.profile.half_width() - p.field_margin);
        let clearance = 2.0 * sim.profile.robot.radius + p.field_margin;
        let mut to = from;
        for _ in 0..PLACEMENT_TRIES {
            let candidate = Pose2::new(
                self.rng.range(-hl, hl),
                self.rng.range(-hw, hw),
                self.rng.range(-std::f64::consts::PI, std::f64::consts::PI),
            );
            let free = sim
                .robots()
                .iter()
                .enumerate()
                .all(|(j, r)| j == i || r.pose.position.distance(candidate.position) >= clearance);
            to = candidate;
            if free && candidate.position.distance(from.position) >= p.min_jump {
                break;
            }
        }
        sim.teleport(HOME_TEAM, robot, to);
        self.kidnaps.push(Kidnap { at: now, robot, to, recovery_s: None });
        self.following = Some(Following { index: self.kidnaps.len() - 1, streak_since: None });
    }

    /// Checks the kidnapped robot's belief after an agent cycle.
    fn follow(&mut self) {
        let Some(f) = self.following.as_mut() else { return };
        let kidnap = self.kidnaps[f.index];
        let m = &self.team_match;
        let now = m.sim.time();
        let (Some(agent), Some(truth)) =
            (m.agents().iter().find(|a| a.id() == kidnap.robot), m.sim.truth().robot(HOME_TEAM, kidnap.robot).copied())
        else {
            return;
        };
        let belief = agent.world().me.pose;
        let p = &self.params;
        let close = belief.position.distance(truth.pose.position) < p.recovered_distance
            && wrap_angle(belief.heading - truth.pose.heading).abs() < p.recovered_angle;
        f.streak_since = if close { f.streak_since.or(Some(now)) } else { None };
        if let Some(since) = f.streak_since
            && since - kidnap.at <= p.window
            && now - since >= p.hold - 1e-9
        {
            self.kidnaps[f.index].recovery_s = Some(since - kidnap.at);
            self.following = None;
        } else if now - kidnap.at > p.window + p.hold {
            self.following = None;
        }
    }

    pub fn figures(&self) -> KidnapFigures {
        // Kidnaps still inside their window at the end are left out.
        let done: Vec<&Kidnap> = self
            .kidnaps
            .iter()
            .enumerate()
            .filter(|(k, kidnap)| kidnap.recovery_s.is_some() || self.following.as_ref().is_none_or(|f| f.index != *k))
            .map(|(_, kidnap)| kidnap)
            .collect();
        let recovered: Vec<f64> = done.iter().filter_map(|k| k.recovery_s).collect();
        let censored: Vec<f64> = done.iter().map(|k| k.recovery_s.unwrap_or(self.params.window)).collect();
        KidnapFigures {
            kidnaps: done.len(),
            recovered: recovered.len(),
            kidnap_recovered_fraction: if done.is_empty() { 0.0 } else { recovered.len() as f64 / done.len() as f64 },
            kidnap_recovery_s_median: median(&recovered),
            kidnap_recovery_s_p95: quantile(&censored, 0.95),
            kidnap_recovery_s_max: recovered.iter().copied().reduce(f64::max),
        }
    }
}

/// Plays a kidnapping match of `seconds` and returns its figures.
pub fn run_kidnap(
    profile: Arc<LeagueProfile>,
    sim_params: SimParams,
    agent_params: AgentParams,
    seed: u64,
    seconds: f64,
    timer: &mut impl CycleTimer,
) -> KidnapFigures {
    let mut scenario = KidnapScenario::new(profile, sim_params, agent_params, seed, seconds);
    scenario.run(seconds, timer);
    scenario.figures()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::agent_params;
    use crate::fixtures::msl;
    use crate::matches::team_match::Untimed;
    use crate::world::simulator::tests::sim_params;

    #[test]
    fn kidnapped_robots_find_themselves_again() {
        let mut params = sim_params();
        params.kidnap.count = 3;
        params.kidnap.start_after = 5.0;
        let seconds = 5.0 + 3.0 * (params.kidnap.window + params.kidnap.hold);
        let mut scenario = KidnapScenario::new(Arc::new(msl()), params.clone(), agent_params(), 7, seconds);
        scenario.run(seconds, &mut Untimed);
        let f = scenario.figures();
        assert_eq!(f.kidnaps, 3, "{:?}", scenario.kidnaps());
        for k in scenario.kidnaps() {
            assert!(k.at >= params.kidnap.start_after - 1e-6);
        }
        assert_eq!(f.recovered, 3, "{:?}", scenario.kidnaps());
        assert!(f.kidnap_recovery_s_p95.unwrap() <= 2.0, "{f:?}");
        assert_eq!(f.kidnap_recovered_fraction, 1.0);
    }

    #[test]
    fn kidnaps_fit_the_match_one_at_a_time() {
        let params = sim_params();
        let span = params.kidnap.window + params.kidnap.hold;
        let s = KidnapScenario::new(Arc::new(msl()), params.clone(), agent_params(), 1, 600.0);
        assert_eq!(s.schedule.len(), params.kidnap.count);
        let times: Vec<f64> = s.schedule.iter().rev().copied().collect();
        assert!(times.windows(2).all(|w| w[1] - w[0] >= span - 1e-9), "{times:?}");
        assert!(times[0] >= params.kidnap.start_after && times.last().unwrap() + span <= 600.0);
        let short = KidnapScenario::new(Arc::new(msl()), params, agent_params(), 1, 30.0);
        assert!(short.schedule.len() <= 2);
    }

    /// The scenario: 50 kidnaps in a 10-minute match, per seed.
    /// `cargo test -p touchline-agent --release -- --ignored --nocapture kidnap_figures`
    #[test]
    #[ignore]
    fn kidnap_figures() {
        let seeds: Vec<u64> =
            std::env::var("SEEDS").map_or(vec![1, 2, 3], |s| s.split(',').filter_map(|x| x.parse().ok()).collect());
        for seed in seeds {
            let mut scenario = KidnapScenario::new(Arc::new(msl()), sim_params(), agent_params(), seed, 600.0);
            scenario.run(600.0, &mut Untimed);
            let f = scenario.figures();
            println!("seed {seed}: {f:?}");
            for k in scenario.kidnaps().iter().filter(|k| k.recovery_s.is_none_or(|s| s > 2.0)) {
                println!("  slow or lost: {k:?}");
            }
        }
    }
}
