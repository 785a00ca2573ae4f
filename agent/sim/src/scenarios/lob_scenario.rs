//! The lob scenario (thesis §4.3.3): repeated lobs at the home goal from
//! varied spots, each aimed to dip under the crossbar inside the posts,
//! against the home goalkeeper running the full agent cycle with its
//! frontal camera and depth sensor. Every shot is played three times with
//! the same seed: once with the goalkeeper out of the way, which gives the
//! true crossing of the goal line; once with airborne detection on; once
//! with it off.
//!
//! A **save** is a shot that does not end in a goal within the shot time:
//! the goalkeeper blocked or deflected it (a shot that misses is no lob of
//! this scenario: only shots that score with the goal left empty count).
//! The **crossing error** of a lob is the distance, in the plane of the
//! goal line, between the truth crossing of the ball's centre and the last
//! crossing the goalkeeper predicted at least the lead time before it.

use crate::matches::statistics::{median, quantile};
use crate::params::SimParams;
use crate::world::ball_flight::lob_speed;
use crate::world::simulator::{AWAY_TEAM, HOME_TEAM, Simulator};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use touchline_agent::ball::ball_trajectory::Crossing;
use touchline_agent::frames::{Field, Point2, Vec2};
use touchline_agent::league::LeagueProfile;
use touchline_agent::math::rng::SimRng;
use touchline_agent::messages::RefereePhase;
use touchline_agent::msl::agent::{Agent, CycleInput, RobotConfig};
use touchline_agent::params::AgentParams;
use touchline_agent::worldstate::GoalColour;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LobScenarioParams {
    pub shots: usize,
    /// Distance of the kick spot from the goal's centre, m.
    pub distance: [f64; 2],
    /// Most angle of the kick spot off the goal's axis, rad.
    pub max_angle: f64,
    /// Kick elevations, rad.
    pub elevation: [f64; 2],
    /// Height of the ball's bottom as it crosses the goal line, m.
    pub crossing_height: [f64; 2],
    /// The aimed point keeps this far inside the posts, m.
    pub post_margin: f64,
    /// The goalkeeper settles this long with the ball on its spot, s.
    pub settle_time: f64,
    /// A shot is over after this long, s.
    pub shot_time: f64,
    /// The judged prediction is the last one made this long before the crossing, s.
    pub prediction_lead_time: f64,
}

/// What the scenario measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LobFigures {
    /// Lobs that score into an empty goal, and so count.
    pub lobs: usize,
    /// Lobs drawn that would have missed the empty goal: left out.
    pub off_target: usize,
    /// Lobs for which the goalkeeper predicted a crossing in time.
    pub predicted: usize,
    pub crossing_err_m_median: Option<f64>,
    pub crossing_err_m_p90: Option<f64>,
    /// Along the goal line only: what the goalkeeper's position depends on.
    pub crossing_lateral_err_m_median: Option<f64>,
    pub save_rate_with_airborne: f64,
    pub save_rate_without_airborne: f64,
}

/// One lob: where it is kicked from and how.
#[derive(Clone, Copy, Debug)]
struct Shot {
    seed: u64,
    spot: Point2<Field>,
    velocity: Vec2<Field>,
    vertical_speed: f64,
}

/// What one playing of a shot gave.
struct Played {
    goal: bool,
    /// Truth crossing of the goal line: time, side and centre height.
    crossing: Option<Crossing>,
    /// The goalkeeper's predictions: made at, predicted crossing.
    predictions: Vec<(f64, Crossing)>,
}

fn draw_shots(profile: &LeagueProfile, sim: &SimParams, seed: u64) -> Vec<Shot> {
    let p = &sim.lob_scenario;
    let mut rng = SimRng::seeded(seed);
    let goal = profile.own_goal();
    let reach = profile.field.goal_width / 2.0 - profile.ball.radius - p.post_margin;
    let mut shots = Vec::with_capacity(p.shots);
    while shots.len() < p.shots {
        let angle = rng.range(-p.max_angle, p.max_angle);
        let spot = goal + Vec2::from_angle(angle) * rng.range(p.distance[0], p.distance[1]);
        let aim = Point2::new(goal.x, rng.range(-reach, reach));
        let elevation = rng.range(p.elevation[0], p.elevation[1]);
        let height = rng.range(p.crossing_height[0], p.crossing_height[1]);
        let along = aim - spot;
        let seed = rng.next_u64();
        let Some(speed) = lob_speed(along.norm(), elevation, height) else { continue };
        if speed > sim.body.max_kick_speed {
            continue;
        }
        shots.push(Shot {
            seed,
            spot,
            velocity: along.normalized() * (speed * elevation.cos()),
            vertical_speed: speed * elevation.sin(),
        });
    }
    shots
}

/// A match in play with the opponents off and every robot but the home
/// goalkeeper (if `keeper` is kept) parked beside the field, far from the lob.
fn setup(profile: &Arc<LeagueProfile>, sim: &SimParams, seed: u64, keeper: Option<u8>) -> Simulator {
    let mut world = Simulator::new(profile.clone(), sim.clone(), seed);
    world.set_opponents_enabled(false);
    let parked_y = -(profile.half_width() + profile.field.border - profile.robot.radius);
    let spacing = 3.0 * profile.robot.radius;
    for i in 0..world.robots().len() {
        let r = &world.robots()[i];
        if r.team == HOME_TEAM && Some(r.id) == keeper {
            continue;
        }
        world.robot_mut(i).pose.position = Point2::new(i as f64 * spacing, parked_y);
    }
    while world.referee_signal().phase != RefereePhase::Play {
        world.step();
    }
    world
}

/// Where the ball's centre crossed x = `line` between two steps.
fn crossed(line: f64, before: (f64, Point2<Field>, f64), after: (f64, Point2<Field>, f64)) -> Option<Crossing> {
    let ((t0, p0, z0), (t1, p1, z1)) = (before, after);
    if !(p0.x >= line && p1.x < line) {
        return None;
    }
    let s = (p0.x - line) / (p0.x - p1.x);
    let at = p0.lerp(p1, s);
    Some(Crossing {
        time: t0 + (t1 - t0) * s,
        point: touchline_agent::frames::Point3::new(line, at.y, z0 + (z1 - z0) * s),
        after_touchdown: false,
    })
}

fn play(
    profile: &Arc<LeagueProfile>,
    sim: &SimParams,
    agent_params: Option<&AgentParams>,
    shot: &Shot,
    keeper: u8,
) -> Played {
    let p = &sim.lob_scenario;
    let mut world = setup(profile, sim, shot.seed, agent_params.map(|_| keeper));
    let config =
        RobotConfig { team: HOME_TEAM, goal: GoalColour::Yellow, running: true, forced_role: None, formation: None };
    let mut agent = agent_params.map(|a| Agent::new(keeper, profile.clone(), a.clone(), config));
    world.place_ball(shot.spot);
    let kick_at = world.time() + p.settle_time;
    let end = kick_at + p.shot_time;
    let goals_before = world.referee_signal().score_magenta;
    let line = profile.own_goal().x;
    let radius = profile.ball.radius;
    let mut kicked = false;
    let mut crossing = None;
    let mut predictions = Vec::new();
    while world.time() < end && world.referee_signal().phase == RefereePhase::Play {
        if !kicked && world.time() >= kick_at {
            world.launch_ball(shot.velocity, shot.vertical_speed, AWAY_TEAM);
            kicked = true;
        }
        let before = (world.time(), world.ball().position, world.ball().vertical.height + radius);
        world.step();
        let after = (world.time(), world.ball().position, world.ball().vertical.height + radius);
        if kicked && crossing.is_none() {
            crossing = crossed(line, before, after);
        }
        if let Some(agent) = agent.as_mut().filter(|_| world.frame_due())
            && let Some(frame) = world.sense(HOME_TEAM, keeper)
        {
            let out = agent.cycle(CycleInput { time: frame.time, sensors: &frame, team_mates: &[], coach: &[] });
            world.command(HOME_TEAM, keeper, out.command);
            if let (true, Some(c)) = (kicked, agent.world().airborne.goal_crossing) {
                predictions.push((frame.time, c));
            }
        }
    }
    Played { goal: world.referee_signal().score_magenta > goals_before, crossing, predictions }
}

/// Plays `lob_scenario.shots` lobs (see the module's doc for what is
/// measured). The same `seed` gives the same figures.
pub fn run_lob_scenario(
    profile: Arc<LeagueProfile>,
    sim: &SimParams,
    agent_params: &AgentParams,
    seed: u64,
) -> LobFigures {
    let keeper = agent_params.roles.goalie_id;
    let lead = sim.lob_scenario.prediction_lead_time;
    let with = AgentParams {
        airborne: touchline_agent::ball::airborne_ball::AirborneParams {
            enabled: true,
            ..agent_params.airborne.clone()
        },
        ..agent_params.clone()
    };
    let without = AgentParams {
        airborne: touchline_agent::ball::airborne_ball::AirborneParams {
            enabled: false,
            ..agent_params.airborne.clone()
        },
        ..agent_params.clone()
    };
    let (mut lobs, mut off_target, mut saved_with, mut saved_without) = (0, 0, 0, 0);
    let (mut errors, mut lateral) = (Vec::new(), Vec::new());
    for shot in draw_shots(&profile, sim, seed) {
        let empty = play(&profile, sim, None, &shot, keeper);
        let Some(truth) = empty.crossing.filter(|_| empty.goal) else {
            off_target += 1;
            continue;
        };
        lobs += 1;
        let on = play(&profile, sim, Some(&with), &shot, keeper);
        let off = play(&profile, sim, Some(&without), &shot, keeper);
        saved_with += usize::from(!on.goal);
        saved_without += usize::from(!off.goal);
        if let Some((_, c)) = on.predictions.iter().rev().find(|(at, _)| *at <= truth.time - lead) {
            let (dy, dz) = (c.point.y - truth.point.y, c.point.z - truth.point.z);
            errors.push((dy * dy + dz * dz).sqrt());
            lateral.push(dy.abs());
        }
    }
    let rate = |saved: usize| if lobs == 0 { 0.0 } else { saved as f64 / lobs as f64 };
    LobFigures {
        lobs,
        off_target,
        predicted: errors.len(),
        crossing_err_m_median: median(&errors),
        crossing_err_m_p90: quantile(&errors, 0.9),
        crossing_lateral_err_m_median: median(&lateral),
        save_rate_with_airborne: rate(saved_with),
        save_rate_without_airborne: rate(saved_without),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::agent_params;
    use crate::fixtures::msl;
    use crate::world::simulator::tests::sim_params;

    fn few_shots(n: usize) -> SimParams {
        let mut sim = sim_params();
        sim.lob_scenario.shots = n;
        sim
    }

    #[test]
    fn shots_are_lobs_that_an_empty_goal_concedes() {
        let profile = Arc::new(msl());
        let sim = few_shots(4);
        let shots = draw_shots(&profile, &sim, 3);
        assert_eq!(shots.len(), 4);
        for shot in &shots {
            assert!(shot.vertical_speed > 0.0 && shot.velocity.x < 0.0);
            let empty = play(&profile, &sim, None, shot, 1);
            let c = empty.crossing.expect("the lob reaches the goal line");
            assert!(empty.goal, "{shot:?} missed at {c:?}");
            let bottom = c.point.z - profile.ball.radius;
            let [low, high] = sim.lob_scenario.crossing_height;
            assert!(bottom > low - 0.05 && bottom < high + 0.05, "crossed {bottom} m high");
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_figures() {
        let profile = Arc::new(msl());
        let sim = few_shots(2);
        let a = run_lob_scenario(profile.clone(), &sim, &agent_params(), 5);
        let b = run_lob_scenario(profile, &sim, &agent_params(), 5);
        assert_eq!(a, b);
        assert_eq!(a.lobs + a.off_target, 2);
    }

    #[test]
    #[ignore = "measures the lob figures; run in release with --nocapture"]
    fn lob_figures() {
        let profile = Arc::new(msl());
        for seed in [1, 2, 3] {
            let figures = run_lob_scenario(profile.clone(), &sim_params(), &agent_params(), seed);
            println!("seed {seed}: {figures:?}");
        }
        // The thesis' first set-up: the frontal camera alone, without the depth sensor.
        let mut camera_only = sim_params();
        camera_only.goalkeeper_sensors.depth_sensor.enabled = false;
        let figures = run_lob_scenario(profile, &camera_only, &agent_params(), 1);
        println!("frontal camera only, seed 1: {figures:?}");
    }

    #[test]
    #[ignore = "plays whole matches with the opponents' lobs; run in release with --nocapture"]
    fn matches_with_lobs() {
        use crate::matches::team_match::{TeamMatch, Untimed};
        for seed in [1, 2, 3] {
            for lob_fraction in [0.0, sim_params().opponents.lob_fraction] {
                let mut sim = sim_params();
                sim.opponents.lob_fraction = lob_fraction;
                let mut m = TeamMatch::new(Arc::new(msl()), sim, agent_params(), seed);
                let (mut flying_s, mut tracked_cycles) = (0.0, 0);
                while m.sim.time() < 600.0 {
                    m.step(&mut Untimed);
                    if m.sim.ball().vertical.height > 0.0 {
                        flying_s += m.sim.params.physics_dt;
                    }
                    tracked_cycles += usize::from(m.sim.frame_due() && m.agents()[0].world().airborne.tracking);
                }
                let s = m.sim.referee_signal();
                println!(
                    "seed {seed} lob fraction {lob_fraction}: score {}-{}, ball in the air {flying_s:.1} s, \
                     goalkeeper tracking a flying ball {tracked_cycles} cycles",
                    s.score_cyan, s.score_magenta
                );
            }
        }
    }
}
