//! A whole match in one process: the simulator, the home team's agents and
//! their team network as direct calls, stepped as fast as the caller likes.
//! Shared states reach team mates one frame later, as over a real network.

use crate::matches::match_events::{MatchEvents, MatchFigures};
use crate::params::SimParams;
use crate::scenarios::localization_comparison::{LocalizationComparison, LocalizationFigures, TwinSample};
use crate::scenarios::perception_figures::{PerceptionFigures, PerceptionLog};
use crate::world::simulator::{HOME_TEAM, Simulator};
use std::sync::Arc;
use touchline_agent::frames::wrap_angle;
use touchline_agent::league::LeagueProfile;
use touchline_agent::localization::LocalizationMethod;
use touchline_agent::msl::agent::{Agent, CycleInput, RobotConfig};
use touchline_agent::params::AgentParams;
use touchline_agent::play::coach::{CoachParams, CoverAssignment, assign_covers};
use touchline_agent::worldstate::{GoalColour, SharedState, TeamMate, record_team_mate};

/// Wraps each agent cycle, so a caller with a clock can time it; the agent
/// crate itself has no clock.
pub trait CycleTimer {
    fn time_cycle<R>(&mut self, cycle: impl FnOnce() -> R) -> R;
    /// Wraps one localization step of `method` (the comparison's twins).
    fn time_localizer<R>(&mut self, method: LocalizationMethod, step: impl FnOnce() -> R) -> R {
        let _ = method;
        step()
    }
}

/// Runs cycles untimed.
pub struct Untimed;
impl CycleTimer for Untimed {
    fn time_cycle<R>(&mut self, cycle: impl FnOnce() -> R) -> R {
        cycle()
    }
}

/// Belief against truth, gathered every agent cycle.
#[derive(Clone, Debug, Default)]
pub struct AccuracyLog {
    pub loc_err_m: Vec<f64>,
    pub loc_err_rad: Vec<f64>,
}

pub struct TeamMatch {
    pub sim: Simulator,
    agents: Vec<Agent>,
    inbox: Vec<TeamMate>,
    pub accuracy: AccuracyLog,
    /// Both localization methods on every home robot's inputs.
    pub localization: LocalizationComparison,
    /// When set, the twins' inputs queue here for the caller (see
    /// [`Self::defer_comparison`]) instead of feeding `localization`.
    deferred: Option<Vec<TwinSample>>,
    /// Ball and obstacle perception against truth.
    pub perception: PerceptionLog,
    /// Passes, shots, collisions and goals.
    pub events: MatchEvents,
    /// The coach, as the station would run it.
    coach_params: CoachParams,
    coach: Vec<CoverAssignment>,
}

impl TeamMatch {
    pub fn new(profile: Arc<LeagueProfile>, sim_params: SimParams, agent_params: AgentParams, seed: u64) -> Self {
        let perception =
            PerceptionLog::new(sim_params.frame_period, agent_params.obstacles.identification.max_distance);
        let sim = Simulator::new(profile.clone(), sim_params, seed);
        let config = RobotConfig {
            team: HOME_TEAM,
            goal: GoalColour::Yellow,
            running: agent_params.team.start_running,
            forced_role: None,
            formation: None,
        };
        let localization = LocalizationComparison::new(profile.clone(), &agent_params, config.goal);
        let agents: Vec<Agent> =
            (1..=profile.team_size).map(|id| Agent::new(id, profile.clone(), agent_params.clone(), config)).collect();
        TeamMatch {
            sim,
            agents,
            inbox: Vec::new(),
            accuracy: AccuracyLog::default(),
            localization,
            deferred: None,
            perception,
            events: MatchEvents::new(),
            coach_params: agent_params.coach.clone(),
            coach: Vec::new(),
        }
    }

    pub fn agents(&self) -> &[Agent] {
        &self.agents
    }

    /// One physics step, and an agent cycle for every home robot when a frame is due.
    pub fn step(&mut self, timer: &mut impl CycleTimer) {
        self.sim.step();
        self.events.observe(&self.sim);
        if !self.sim.frame_due() {
            return;
        }
        let mut outgoing = Vec::new();
        // Sensing and commanding move nothing, so one snapshot serves every robot.
        let truth = self.sim.truth();
        for agent in &mut self.agents {
            let Some(frame) = self.sim.sense(HOME_TEAM, agent.id()) else { continue };
            let (mates, coach) = (&self.inbox, &self.coach);
            let out = timer
                .time_cycle(|| agent.cycle(CycleInput { time: frame.time, sensors: &frame, team_mates: mates, coach }));
            self.sim.command(HOME_TEAM, agent.id(), out.command);
            if let Some(true_me) = truth.robot(HOME_TEAM, agent.id()) {
                let me = agent.world().me.pose;
                self.accuracy.loc_err_m.push(me.position.distance(true_me.pose.position));
                self.accuracy.loc_err_rad.push(wrap_angle(me.heading - true_me.pose.heading).abs());
                match &mut self.deferred {
                    Some(queue) => queue.push(TwinSample { id: agent.id(), frame: frame.clone(), truth: true_me.pose }),
                    None => self.localization.cycle(agent.id(), &frame, true_me.pose, timer),
                }
            }
            self.perception.record(agent, &truth);
            if let Some(share) = out.share {
                outgoing.push(share);
            }
        }
        let now = self.sim.time();
        let shared_now = !outgoing.is_empty();
        for share in outgoing {
            record_team_mate(&mut self.inbox, share, now);
        }
        if shared_now {
            self.coach = coach_duties(&self.coach_params, &self.inbox);
        }
    }

    /// From now on the localization comparison's inputs queue up for
    /// [`Self::take_twin_samples`], so that a caller can run the twins
    /// elsewhere (on other threads). Returns one fresh comparison per
    /// method to feed them to; [`LocalizationComparison::absorb`] them into
    /// one and put it in [`Self::localization`] for the figures. The match
    /// itself plays the same.
    pub fn defer_comparison(&mut self) -> Vec<LocalizationComparison> {
        self.deferred.get_or_insert_with(Vec::new);
        self.localization.per_method()
    }

    /// The twins' inputs queued since the last call, in order.
    pub fn take_twin_samples(&mut self) -> Vec<TwinSample> {
        self.deferred.as_mut().map(std::mem::take).unwrap_or_default()
    }

    /// Whether a set-piece pass is still on its way (not yet judged).
    pub fn events_pass_pending(&self) -> bool {
        self.events.pass_pending()
    }

    /// Set-piece passes, shots, collisions and goals so far.
    pub fn match_figures(&self) -> MatchFigures {
        self.events.figures()
    }

    /// Localization accuracy so far: the agents' and each method's.
    pub fn localization_figures(&self) -> LocalizationFigures {
        self.localization.figures(&self.accuracy)
    }

    /// Ball and obstacle perception so far.
    pub fn perception_figures(&self) -> PerceptionFigures {
        self.perception.figures()
    }

    /// The latest shared state of each home robot, by number.
    pub fn shared(&self) -> Vec<SharedState> {
        let mut all: Vec<SharedState> = self.inbox.iter().map(|m| m.shared.clone()).collect();
        all.sort_by_key(|s| s.robot.id);
        all
    }
}

/// The coach's cover duties on the team's latest shared states, with the
/// freshest ball any robot sees.
pub fn coach_duties(params: &CoachParams, team: &[TeamMate]) -> Vec<CoverAssignment> {
    let shared: Vec<SharedState> = team.iter().map(|m| m.shared.clone()).collect();
    let ball = shared
        .iter()
        .filter(|s| s.ball.visible)
        .max_by(|a, b| a.agent_time.total_cmp(&b.agent_time))
        .map(|s| s.ball.position);
    ball.map_or_else(Vec::new, |ball| assign_covers(params, ball, &shared))
}

pub use crate::matches::statistics::median;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::agent_params;
    use crate::fixtures::msl;
    use crate::world::simulator::tests::sim_params;

    fn run(seed: u64, seconds: f64) -> TeamMatch {
        let mut m = TeamMatch::new(Arc::new(msl()), sim_params(), agent_params(), seed);
        while m.sim.time() < seconds {
            m.step(&mut Untimed);
        }
        m
    }

    #[test]
    fn agents_know_where_they_are() {
        let m = run(2, 20.0);
        let err = median(&m.accuracy.loc_err_m).unwrap();
        assert!(err < 0.25, "median localization error {err} m");
        assert!(!m.shared().is_empty());
    }

    #[test]
    fn the_team_moves_and_the_ball_is_played() {
        let m = run(3, 30.0);
        let moved = m
            .sim
            .robots()
            .iter()
            .filter(|r| r.team == HOME_TEAM)
            .any(|r| r.velocity.norm() > 0.1 || r.pose.position.x > -3.0);
        assert!(moved);
        assert!(
            m.sim.ball().position.distance(touchline_agent::frames::Point2::origin()) > 0.5
                || m.sim.referee_signal().score_cyan > 0
        );
    }

    #[test]
    fn the_localization_heading_goes_back_to_the_imu() {
        let m = run(5, 40.0);
        let truth = m.sim.truth();
        // A penalised robot is off the field, and may still be searching for its pose.
        for r in m.sim.robots().iter().filter(|r| r.team == HOME_TEAM && !m.sim.referee().is_penalized(HOME_TEAM, r.id))
        {
            let fed_back = r.command.localization_heading.expect("localization and heading sensor agree");
            let true_heading = truth.robot(HOME_TEAM, r.id).unwrap().pose.heading;
            assert!(wrap_angle(fed_back - true_heading).abs() < 0.05, "robot {}", r.id);
        }
        // Some robot stood where the compass is good long enough to recalibrate its IMU.
        assert!(m.sim.robots().iter().any(|r| r.imu.recalibrations() > 0));
    }

    #[test]
    fn the_match_counts_set_piece_passes_and_the_coach_gives_duties() {
        let mut m = TeamMatch::new(Arc::new(msl()), sim_params(), agent_params(), 1);
        let mut covered = false;
        while m.sim.time() < 60.0 {
            m.step(&mut Untimed);
            covered |= m.shared().iter().any(|s| s.coordination.covering.is_some());
        }
        let f = m.match_figures();
        // The opening kick-off is ours, and its first kick is a pass.
        assert!(f.setpiece_passes >= 1, "{f:?}");
        assert!(f.setpiece_passes_completed <= f.setpiece_passes);
        assert_eq!(
            f.setpiece_passes,
            f.setpiece_passes_completed
                + f.setpiece_passes_intercepted
                + f.setpiece_passes_retouched
                + f.setpiece_passes_lost
                + u64::from(m.events_pass_pending()),
        );
        assert!(covered, "some robot followed a coach duty at an opponent set piece");
    }

    #[test]
    fn same_seed_same_match() {
        let a = run(11, 10.0);
        let b = run(11, 10.0);
        assert_eq!(a.sim.truth(), b.sim.truth());
        assert_eq!(a.shared(), b.shared());
    }

    /// Issue 8 / thesis §3.2.1.2: an agent restarted by the monitor with its
    /// last shared pose is localized from its first cycle, without a global search.
    #[test]
    fn a_restarted_agent_resumes_from_its_last_pose() {
        use crate::fixtures::agent_params;
        use crate::world::simulator::tests::simulator;
        use crate::{HOME_TEAM, Simulator};
        use touchline_agent::msl::agent::{Agent, CycleInput, RobotConfig};
        use touchline_agent::worldstate::GoalColour;
        let mut sim = simulator(5);
        let profile = sim.profile.clone();
        let config = RobotConfig { team: HOME_TEAM, goal: GoalColour::Yellow, running: true, ..Default::default() };
        let id = 3;
        let mut first = Agent::new(id, profile.clone(), agent_params(), config);
        let error = |sim: &Simulator, a: &Agent| {
            let truth = sim.truth();
            let me = truth.robot(HOME_TEAM, id).unwrap().pose;
            a.world().me.pose.position.distance(me.position)
        };
        // Play until it has localized and moved about.
        let cycle = |sim: &mut Simulator, a: &mut Agent| loop {
            sim.step();
            if sim.frame_due() {
                let frame = sim.sense(HOME_TEAM, id).unwrap();
                let out = a.cycle(CycleInput { time: frame.time, sensors: &frame, team_mates: &[], coach: &[] });
                sim.command(HOME_TEAM, id, out.command);
                return;
            }
        };
        for _ in 0..150 {
            cycle(&mut sim, &mut first);
        }
        assert!(error(&sim, &first) < 0.2, "the first agent is localized: {} m", error(&sim, &first));
        let last_pose = first.world().me.pose;
        // It dies; its successor starts from the pose it shared.
        let mut resumed = Agent::new(id, profile, agent_params(), config);
        resumed.resume_from(last_pose);
        cycle(&mut sim, &mut resumed);
        let resumed_err = error(&sim, &resumed);
        assert!(resumed_err < 0.2, "resumed agent's first cycle is {resumed_err} m off");
        assert!(resumed.localization().estimate().is_some_and(|e| !e.relocalized), "no global search was needed");
        // Tracking, it stays put as well.
        for _ in 0..30 {
            cycle(&mut sim, &mut resumed);
        }
        assert!(error(&sim, &resumed) < 0.2, "{} m", error(&sim, &resumed));
        eprintln!("first cycle after restart: {resumed_err:.3} m off");
    }
}
