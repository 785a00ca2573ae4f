//! Tribots against the particle filter in the same match (issue 3,
//! "localization methods"): every home robot's localization inputs of every
//! cycle also feed one twin localizer per method, so both methods see
//! exactly the same odometry, heading and line points, and both are
//! measured against ground truth.
//!
//! The twin of the method that drives the agent is a replica of the agent's
//! own localizer (same parameters, seed and inputs, so the same estimates);
//! it exists so that a [`CycleTimer`] can time each method's step on its
//! own, apart from the rest of the agent cycle.

use crate::matches::statistics::{median, quantile};
use crate::matches::team_match::{AccuracyLog, CycleTimer};
use serde::Serialize;
use std::sync::Arc;
use touchline_agent::frames::{Pose2, wrap_angle};
use touchline_agent::league::LeagueProfile;
use touchline_agent::localization::distance_map::DistanceMap;
use touchline_agent::localization::{Localization, LocalizationInput, LocalizationMethod};
use touchline_agent::messages::SensorFrame;
use touchline_agent::msl::perception::perceive;
use touchline_agent::msl::proprioception::proprioception;
use touchline_agent::params::{AgentParams, LocalizationParams, PerceptionParams};
use touchline_agent::worldstate::{GoalColour, RobotId};

/// One method's errors against ground truth, one entry per robot cycle.
#[derive(Clone, Debug, Default)]
pub struct MethodLog {
    pub err_m: Vec<f64>,
    pub err_rad: Vec<f64>,
}

/// One method's accuracy over a match.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MethodFigures {
    pub err_m_median: Option<f64>,
    pub err_m_p95: Option<f64>,
    pub err_deg_median: Option<f64>,
    pub cycles: usize,
}

impl MethodFigures {
    pub fn from_errors(err_m: &[f64], err_rad: &[f64]) -> Self {
        MethodFigures {
            err_m_median: median(err_m),
            err_m_p95: quantile(err_m, 0.95),
            err_deg_median: median(err_rad).map(f64::to_degrees),
            cycles: err_m.len(),
        }
    }
}

/// The localization figures of a match: the driving method's (what the
/// agents believed) and each method's from the twins.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LocalizationFigures {
    /// The method that drove the agents.
    pub method: LocalizationMethod,
    pub loc_err_m_median: Option<f64>,
    pub loc_err_m_p95: Option<f64>,
    pub loc_err_deg_median: Option<f64>,
    pub tribots: MethodFigures,
    pub particle_filter: MethodFigures,
}

/// The twins of one robot, in the order of [`LocalizationComparison::methods`].
struct Twins {
    id: RobotId,
    localizers: Vec<Localization>,
}

/// What one robot's twins are fed in one cycle: the agent's sensor frame and
/// the robot's true pose. A match can hand these to another thread, since the
/// twins only read them.
#[derive(Clone, Debug)]
pub struct TwinSample {
    pub id: RobotId,
    pub frame: SensorFrame,
    pub truth: Pose2,
}

pub struct LocalizationComparison {
    params: LocalizationParams,
    perception: PerceptionParams,
    goal: GoalColour,
    profile: Arc<LeagueProfile>,
    map: Arc<DistanceMap>,
    /// The methods with twins here: all of them, or a share of them when
    /// the comparison is split across threads.
    methods: Vec<LocalizationMethod>,
    robots: Vec<Twins>,
    /// One per entry of `methods`.
    logs: Vec<MethodLog>,
}

impl LocalizationComparison {
    /// For a team defending `goal`, whose agents run with `params`.
    pub fn new(profile: Arc<LeagueProfile>, params: &AgentParams, goal: GoalColour) -> Self {
        Self::of_methods(profile, params, goal, &LocalizationMethod::ALL)
    }

    /// Twins of `methods` only. Comparisons of disjoint methods, fed the same
    /// samples in the same order and then [`Self::absorb`]ed, give exactly
    /// the figures of one with all methods: no twin sees another's output.
    pub fn of_methods(
        profile: Arc<LeagueProfile>,
        params: &AgentParams,
        goal: GoalColour,
        methods: &[LocalizationMethod],
    ) -> Self {
        let map = Arc::new(DistanceMap::new(&profile, &params.localization.map));
        LocalizationComparison {
            params: params.localization.clone(),
            perception: params.perception.clone(),
            goal,
            profile,
            map,
            methods: methods.to_vec(),
            robots: Vec::new(),
            logs: vec![MethodLog::default(); methods.len()],
        }
    }

    /// Fresh comparisons of one method each, with these parameters and this
    /// distance table: the shares of a comparison split across threads.
    pub fn per_method(&self) -> Vec<LocalizationComparison> {
        self.methods
            .iter()
            .map(|&m| LocalizationComparison {
                params: self.params.clone(),
                perception: self.perception.clone(),
                goal: self.goal,
                profile: self.profile.clone(),
                map: self.map.clone(),
                methods: vec![m],
                robots: Vec::new(),
                logs: vec![MethodLog::default()],
            })
            .collect()
    }

    /// Takes over `other`'s methods, twins and logs (one fed the same
    /// samples, for methods this one lacks).
    pub fn absorb(&mut self, other: LocalizationComparison) {
        debug_assert!(other.methods.iter().all(|m| !self.methods.contains(m)), "disjoint methods");
        self.methods.extend(other.methods);
        self.logs.extend(other.logs);
        for theirs in other.robots {
            match self.robots.iter_mut().find(|mine| mine.id == theirs.id) {
                Some(mine) => mine.localizers.extend(theirs.localizers),
                None => self.robots.push(theirs),
            }
        }
    }

    /// [`Self::cycle`] on a queued sample.
    pub fn feed(&mut self, sample: &TwinSample, timer: &mut impl CycleTimer) {
        self.cycle(sample.id, &sample.frame, sample.truth, timer);
    }

    /// The method that drives the agents.
    pub fn driving(&self) -> LocalizationMethod {
        self.params.method
    }

    /// Runs both twins of robot `id` on `frame` and logs their errors
    /// against `truth` (the robot's true pose in its team's field frame).
    pub fn cycle(&mut self, id: RobotId, frame: &SensorFrame, truth: Pose2, timer: &mut impl CycleTimer) {
        // The agent's own stages 1–2, so the twins see what its localization sees.
        let body = proprioception(frame, self.goal);
        let percepts = perceive(frame, &self.perception);
        let k = match self.robots.iter().position(|r| r.id == id) {
            Some(k) => k,
            None => {
                let localizers = self
                    .methods
                    .iter()
                    .map(|&m| Localization::with_method(&self.params, m, self.map.clone(), &self.profile, id as u64))
                    .collect();
                self.robots.push(Twins { id, localizers });
                self.robots.len() - 1
            }
        };
        for (localizer, log) in self.robots[k].localizers.iter_mut().zip(&mut self.logs) {
            let input = LocalizationInput {
                odometry: body.odometry,
                heading: body.heading,
                line_points: &percepts.line_points,
            };
            let estimate = timer.time_localizer(localizer.method(), || localizer.cycle(input));
            log.err_m.push(estimate.pose.position.distance(truth.position));
            log.err_rad.push(wrap_angle(estimate.pose.heading - truth.heading).abs());
        }
    }

    /// `method`'s errors; empty for a method without twins here.
    pub fn log(&self, method: LocalizationMethod) -> &MethodLog {
        static EMPTY: MethodLog = MethodLog { err_m: Vec::new(), err_rad: Vec::new() };
        self.methods.iter().position(|&m| m == method).map_or(&EMPTY, |k| &self.logs[k])
    }

    /// Robot `id`'s twin running `method`.
    pub fn twin(&self, id: RobotId, method: LocalizationMethod) -> Option<&Localization> {
        let twins = self.robots.iter().find(|r| r.id == id)?;
        twins.localizers.iter().find(|l| l.method() == method)
    }

    /// The figures, with the driving method's taken from what the agents
    /// believed (`driving`, gathered by the match).
    pub fn figures(&self, driving: &AccuracyLog) -> LocalizationFigures {
        let of = |m: LocalizationMethod| {
            let log = self.log(m);
            MethodFigures::from_errors(&log.err_m, &log.err_rad)
        };
        let agents = MethodFigures::from_errors(&driving.loc_err_m, &driving.loc_err_rad);
        LocalizationFigures {
            method: self.driving(),
            loc_err_m_median: agents.err_m_median,
            loc_err_m_p95: agents.err_m_p95,
            loc_err_deg_median: agents.err_deg_median,
            tribots: of(LocalizationMethod::Tribots),
            particle_filter: of(LocalizationMethod::ParticleFilter),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::agent_params;
    use crate::fixtures::msl;
    use crate::matches::team_match::TeamMatch;
    use crate::world::simulator::tests::sim_params;

    /// Counts each method's timed steps.
    #[derive(Default)]
    struct CountingTimer {
        cycles: usize,
        steps: [usize; 2],
    }
    impl CycleTimer for CountingTimer {
        fn time_cycle<R>(&mut self, cycle: impl FnOnce() -> R) -> R {
            self.cycles += 1;
            cycle()
        }
        fn time_localizer<R>(&mut self, method: LocalizationMethod, step: impl FnOnce() -> R) -> R {
            self.steps[method as usize] += 1;
            step()
        }
    }

    #[test]
    fn both_methods_are_measured_on_the_same_inputs() {
        let mut m = TeamMatch::new(Arc::new(msl()), sim_params(), agent_params(), 4);
        let mut timer = CountingTimer::default();
        while m.sim.time() < 12.0 {
            m.step(&mut timer);
        }
        let f = m.localization_figures();
        assert_eq!(f.method, LocalizationMethod::Tribots);
        assert_eq!(timer.steps, [timer.cycles, timer.cycles], "each method timed once per agent cycle");
        for method in [&f.tribots, &f.particle_filter] {
            assert_eq!(method.cycles, timer.cycles);
            assert!(method.err_m_median.unwrap() < 0.3, "{f:?}");
            assert!(method.err_deg_median.unwrap() < 5.0, "{f:?}");
        }
        // The driving method's twin is a replica of the agents' own localizer.
        assert_eq!(f.tribots.err_m_median, f.loc_err_m_median);
        for agent in m.agents() {
            let twin = m.localization.twin(agent.id(), LocalizationMethod::Tribots).unwrap();
            assert_eq!(twin.estimate().unwrap().pose, agent.world().me.pose);
        }
        assert!(m.localization.twin(1, LocalizationMethod::ParticleFilter).is_some());
        // The keys `match --json` reports, through serde (TOML here: the crate has no JSON).
        let text = toml::to_string(&f).unwrap();
        for key in ["loc_err_m_median", "loc_err_m_p95", "loc_err_deg_median", "[particle_filter]", "err_m_p95"] {
            assert!(text.contains(key), "{key} missing from {text}");
        }
    }

    /// Wall-clock µs of each method's steps; for the printout only.
    #[derive(Default)]
    struct StepClock {
        us: [Vec<f64>; 2],
        cycle_us: Vec<f64>,
    }
    impl CycleTimer for StepClock {
        fn time_cycle<R>(&mut self, cycle: impl FnOnce() -> R) -> R {
            let start = std::time::Instant::now();
            let out = cycle();
            self.cycle_us.push(start.elapsed().as_secs_f64() * 1e6);
            out
        }
        fn time_localizer<R>(&mut self, method: LocalizationMethod, step: impl FnOnce() -> R) -> R {
            let start = std::time::Instant::now();
            let out = step();
            self.us[method as usize].push(start.elapsed().as_secs_f64() * 1e6);
            out
        }
    }

    #[derive(serde::Deserialize)]
    struct Method {
        m: LocalizationMethod,
    }

    /// The figures: 10-minute matches, thesis noise on (seeds in
    /// `SEEDS`, length in `SECONDS`, driving method in `METHOD`).
    /// `cargo test -p touchline-agent --release -- --ignored --nocapture localization_figures`
    #[test]
    #[ignore]
    fn localization_figures() {
        let seeds: Vec<u64> =
            std::env::var("SEEDS").map_or(vec![1, 2, 3], |s| s.split(',').filter_map(|x| x.parse().ok()).collect());
        let seconds: f64 = std::env::var("SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(600.0);
        let mut pooled = AccuracyLog::default();
        let mut pooled_methods = vec![MethodLog::default(); 2];
        let mut params = agent_params();
        if let Ok(method) = std::env::var("METHOD") {
            params.localization.method = toml::from_str::<Method>(&format!("m = \"{method}\"")).unwrap().m;
        }
        for &seed in &seeds {
            let mut m = TeamMatch::new(Arc::new(msl()), sim_params(), params.clone(), seed);
            let mut clock = StepClock::default();
            let start = std::time::Instant::now();
            while m.sim.time() < seconds - 1e-9 {
                m.step(&mut clock);
            }
            let f = m.localization_figures();
            println!("seed {seed} ({:.1} s wall): {f:?}", start.elapsed().as_secs_f64());
            println!(
                "  agent cycle µs p50 {:.0} p99 {:.0}; tribots µs p50 {:.0} p99 {:.0} max {:.0}; particle filter µs p50 {:.0} p99 {:.0}",
                quantile(&clock.cycle_us, 0.5).unwrap_or(0.0),
                quantile(&clock.cycle_us, 0.99).unwrap_or(0.0),
                quantile(&clock.us[0], 0.5).unwrap_or(0.0),
                quantile(&clock.us[0], 0.99).unwrap_or(0.0),
                quantile(&clock.us[0], 1.0).unwrap_or(0.0),
                quantile(&clock.us[1], 0.5).unwrap_or(0.0),
                quantile(&clock.us[1], 0.99).unwrap_or(0.0),
            );
            pooled.loc_err_m.extend(&m.accuracy.loc_err_m);
            pooled.loc_err_rad.extend(&m.accuracy.loc_err_rad);
            for method in LocalizationMethod::ALL {
                let log = m.localization.log(method);
                pooled_methods[method as usize].err_m.extend(&log.err_m);
                pooled_methods[method as usize].err_rad.extend(&log.err_rad);
            }
        }
        println!("all seeds: {:?}", MethodFigures::from_errors(&pooled.loc_err_m, &pooled.loc_err_rad));
        for method in LocalizationMethod::ALL {
            let log = &pooled_methods[method as usize];
            println!("  {}: {:?}", method.name(), MethodFigures::from_errors(&log.err_m, &log.err_rad));
        }
    }
}
