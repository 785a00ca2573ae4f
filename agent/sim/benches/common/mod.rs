//! Realistic inputs for the agent benchmarks: the shipped MSL files, and a
//! recording of what one home robot sensed and believed in a simulated match
//! (the same loop as `touchline match`, stepped here so the frames can be kept).

#![allow(dead_code)]

use std::sync::Arc;
use std::time::{Duration, Instant};
use touchline_agent::frames::Pose2;
use touchline_agent::league::LeagueProfile;
use touchline_agent::messages::SensorFrame;
use touchline_agent::msl::agent::{Agent, CycleInput, RobotConfig};
use touchline_agent::params::AgentParams;
use touchline_agent::worldstate::{GoalColour, TeamMate, record_team_mate};
use touchline_sim::matches::team_match::CycleTimer;
use touchline_sim::{HOME_TEAM, SimParams, Simulator};

pub fn profile() -> Arc<LeagueProfile> {
    Arc::new(LeagueProfile::from_toml(include_str!("../../../../assets/leagues/msl.toml"), "msl.toml").unwrap())
}

pub fn agent_params() -> AgentParams {
    AgentParams::from_toml(include_str!("../../../../assets/agent/msl.toml"), "msl.toml").unwrap()
}

pub fn sim_params() -> SimParams {
    SimParams::from_toml(include_str!("../../../../assets/sim/msl.toml"), "msl.toml").unwrap()
}

pub fn config(params: &AgentParams) -> RobotConfig {
    RobotConfig {
        team: HOME_TEAM,
        goal: GoalColour::Yellow,
        running: params.team.start_running,
        forced_role: None,
        formation: None,
    }
}

/// One agent cycle of the recorded robot: its sensor frame, the team mates
/// it had heard, and the pose it then believed.
#[derive(Clone)]
pub struct Step {
    pub frame: SensorFrame,
    pub mates: Vec<TeamMate>,
    pub pose: Pose2,
}

/// `seconds` of a seeded five-a-side MSL match; the steps of robot `robot`.
pub fn record(robot: u8, seconds: f64, seed: u64) -> Vec<Step> {
    let profile = profile();
    let params = agent_params();
    let mut sim = Simulator::new(profile.clone(), sim_params(), seed);
    let mut agents: Vec<Agent> =
        (1..=profile.team_size).map(|id| Agent::new(id, profile.clone(), params.clone(), config(&params))).collect();
    let mut inbox: Vec<TeamMate> = Vec::new();
    let mut steps = Vec::new();
    while sim.time() < seconds {
        sim.step();
        if !sim.frame_due() {
            continue;
        }
        let mut outgoing = Vec::new();
        for agent in &mut agents {
            let Some(frame) = sim.sense(HOME_TEAM, agent.id()) else { continue };
            let out = agent.cycle(CycleInput { time: frame.time, sensors: &frame, team_mates: &inbox, coach: &[] });
            sim.command(HOME_TEAM, agent.id(), out.command);
            if agent.id() == robot {
                steps.push(Step { frame, mates: inbox.clone(), pose: agent.world().me.pose });
            }
            if let Some(s) = out.share {
                outgoing.push(s);
            }
        }
        let now = sim.time();
        for s in outgoing {
            record_team_mate(&mut inbox, s, now);
        }
    }
    steps
}

/// Adds up the wall time of only what it wraps: a match's agent cycles, or
/// one localization method's steps.
#[derive(Default)]
pub struct Accumulate {
    pub cycles: u64,
    pub cycle_time: Duration,
    pub localizer: Option<touchline_agent::localization::LocalizationMethod>,
    pub localizer_steps: u64,
    pub localizer_time: Duration,
}

impl CycleTimer for Accumulate {
    fn time_cycle<R>(&mut self, cycle: impl FnOnce() -> R) -> R {
        let t = Instant::now();
        let r = cycle();
        self.cycle_time += t.elapsed();
        self.cycles += 1;
        r
    }
    fn time_localizer<R>(
        &mut self,
        method: touchline_agent::localization::LocalizationMethod,
        step: impl FnOnce() -> R,
    ) -> R {
        if self.localizer != Some(method) {
            return step();
        }
        let t = Instant::now();
        let r = step();
        self.localizer_time += t.elapsed();
        self.localizer_steps += 1;
        r
    }
}
