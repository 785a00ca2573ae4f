//! How well the ball and obstacle stages perceive, against the simulator's
//! ground truth, gathered each agent cycle of a [`crate::matches::team_match::TeamMatch`].
//!
//! - **Ball:** over the cycles where a robot saw the ball itself (its filter
//!   used a measurement) and the ball was on the ground, the distance from
//!   the true ball of the filtered position and of the raw measurement used
//!   (through the robot's believed pose). Medians of both.
//! - **Team-mate identification:** an obstacle the robot saw this cycle
//!   "really is" robot R when R is the true robot nearest the obstacle's
//!   measured centre and within [`TRUTH_TOLERANCE`] of it. Precision: of the
//!   obstacles labelled team mate k, the fraction that really are k. Recall:
//!   of the team mates truly within the identification range that the robot
//!   saw as an obstacle (an obstacle really is them), the fraction whose
//!   obstacle (the nearest, if several) is labelled with their number.
//! - **Track identifier switches:** for each (observer, opponent) pair, each
//!   cycle the opponent's true position is associated with the nearest of the
//!   observer's own tracked obstacles (seen by it, not a team mate) within
//!   [`TRACK_GATE`]. A switch is a change of the associated identifier
//!   between consecutive cycles that are both associated; the rate divides by
//!   the total minutes of association. Two stricter counts come beside it:
//!   across a gap of up to [`TRACK_HIDDEN_GAP`] (a short occlusion), and
//!   across gaps of any length (CLEAR-MOT identity switches, which also count
//!   an opponent that comes back into view after a long absence).

use crate::world::simulator::{AWAY_TEAM, HOME_TEAM};
use serde::Serialize;
use touchline_agent::frames::{Field, Point2};
use touchline_agent::msl::agent::Agent;
use touchline_agent::truth::GroundTruth;
use touchline_agent::worldstate::{FIRST_NON_TEAMMATE_ID, RobotId};

/// A seen obstacle is a true robot only this near it, m.
pub const TRUTH_TOLERANCE: f64 = 0.5;
/// A true opponent is followed by a track only this near it, m.
pub const TRACK_GATE: f64 = 0.5;
/// For the stricter switch count: an opponent unassociated this long was
/// hidden for a moment, not gone, and should come back with its identifier, s.
pub const TRACK_HIDDEN_GAP: f64 = 2.0;
/// A ball higher than this is in the air, not the ground ball's business, m.
const AIRBORNE_ABOVE: f64 = 0.05;

/// The figures for `touchline match --json`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PerceptionFigures {
    pub ball_err_m_median: Option<f64>,
    pub ball_raw_err_m_median: Option<f64>,
    /// Cycles behind the two ball medians.
    pub ball_samples: usize,
    pub teammate_id_precision: Option<f64>,
    pub teammate_id_recall: Option<f64>,
    /// Obstacles labelled as team mates, and team mates seen in range.
    pub teammate_labels: u64,
    pub teammate_sightings: u64,
    /// Switches between consecutive cycles that are both associated.
    pub track_id_switches_per_min: Option<f64>,
    pub track_id_switches: u64,
    /// Stricter: also across a gap of up to [`TRACK_HIDDEN_GAP`] without association.
    pub track_id_switches_per_min_within_gap: Option<f64>,
    /// Strictest: across gaps of any length (CLEAR-MOT identity switches).
    pub track_id_switches_per_min_any_gap: Option<f64>,
    pub tracked_opponent_minutes: f64,
}

/// What the figures are computed from, gathered every agent cycle.
#[derive(Clone, Debug)]
pub struct PerceptionLog {
    frame_period: f64,
    identification_range: f64,
    ball_err: Vec<f64>,
    ball_raw_err: Vec<f64>,
    labels: u64,
    labels_right: u64,
    sightings: u64,
    sightings_labelled: u64,
    /// The last associated track id per (observer, opponent), and when.
    last_track: Vec<((RobotId, RobotId), (u16, f64))>,
    switches: u64,
    switches_within_gap: u64,
    switches_any_gap: u64,
    associated_cycles: u64,
}

fn ratio(part: u64, whole: u64) -> Option<f64> {
    (whole > 0).then(|| part as f64 / whole as f64)
}

impl PerceptionLog {
    /// `frame_period`: seconds per agent cycle; `identification_range`: the
    /// agent's team-mate identification limit, m.
    pub fn new(frame_period: f64, identification_range: f64) -> Self {
        PerceptionLog {
            frame_period,
            identification_range,
            ball_err: Vec::new(),
            ball_raw_err: Vec::new(),
            labels: 0,
            labels_right: 0,
            sightings: 0,
            sightings_labelled: 0,
            last_track: Vec::new(),
            switches: 0,
            switches_within_gap: 0,
            switches_any_gap: 0,
            associated_cycles: 0,
        }
    }

    /// One home agent's cycle just run, against the truth of that instant.
    pub fn record(&mut self, agent: &Agent, truth: &GroundTruth) {
        let Some(observer) = truth.robot(HOME_TEAM, agent.id()) else { return };
        let me = observer.pose.position;

        let ball = agent.ball_estimate();
        if let (Some(raw), true) = (ball.measurement, truth.ball_height <= AIRBORNE_ABOVE) {
            self.ball_err.push(ball.record.position.distance(truth.ball));
            self.ball_raw_err.push(raw.distance(truth.ball));
        }

        // The true robot an obstacle centre really is.
        let really = |at: Point2<Field>| {
            truth
                .robots
                .iter()
                .filter(|r| !(r.team == HOME_TEAM && r.id == agent.id()))
                .map(|r| (r, r.pose.position.distance(at)))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .filter(|(_, d)| *d <= TRUTH_TOLERANCE)
                .map(|(r, _)| (r.team, r.id))
        };
        let seen = agent.seen_obstacles();
        for o in seen.iter().filter(|o| o.id < FIRST_NON_TEAMMATE_ID) {
            self.labels += 1;
            if really(o.centre) == Some((HOME_TEAM, o.id as RobotId)) {
                self.labels_right += 1;
            }
        }
        for mate in truth.robots.iter().filter(|r| r.team == HOME_TEAM && r.id != agent.id()) {
            if mate.pose.position.distance(me) > self.identification_range {
                continue;
            }
            let its_obstacle = seen
                .iter()
                .filter(|o| really(o.centre) == Some((HOME_TEAM, mate.id)))
                .min_by(|a, b| a.centre.distance(mate.pose.position).total_cmp(&b.centre.distance(mate.pose.position)));
            if let Some(o) = its_obstacle {
                self.sightings += 1;
                if o.id == u16::from(mate.id) {
                    self.sightings_labelled += 1;
                }
            }
        }

        let tracks = agent.world().obstacles.iter().filter(|o| o.seen && o.id >= FIRST_NON_TEAMMATE_ID);
        let tracks: Vec<_> = tracks.collect();
        for opponent in truth.robots.iter().filter(|r| r.team == AWAY_TEAM) {
            let at = opponent.pose.position;
            let nearest = tracks
                .iter()
                .map(|o| (o.id, o.position.distance(at)))
                .filter(|(_, d)| *d <= TRACK_GATE)
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let Some((id, _)) = nearest else { continue };
            self.associated_cycles += 1;
            let key = (agent.id(), opponent.id);
            let now = truth.time;
            match self.last_track.iter_mut().find(|(k, _)| *k == key) {
                Some((_, last)) => {
                    if last.0 != id {
                        let gap = now - last.1;
                        // The next cycle, with half a period of slack for the clock.
                        if gap <= 1.5 * self.frame_period {
                            self.switches += 1;
                        }
                        if gap <= TRACK_HIDDEN_GAP {
                            self.switches_within_gap += 1;
                        }
                        self.switches_any_gap += 1;
                    }
                    *last = (id, now);
                }
                None => self.last_track.push((key, (id, now))),
            }
        }
    }

    pub fn figures(&self) -> PerceptionFigures {
        let minutes = self.associated_cycles as f64 * self.frame_period / 60.0;
        let per_minute = |n: u64| (minutes > 0.0).then(|| n as f64 / minutes);
        PerceptionFigures {
            ball_err_m_median: crate::matches::team_match::median(&self.ball_err),
            ball_raw_err_m_median: crate::matches::team_match::median(&self.ball_raw_err),
            ball_samples: self.ball_err.len(),
            teammate_id_precision: ratio(self.labels_right, self.labels),
            teammate_id_recall: ratio(self.sightings_labelled, self.sightings),
            teammate_labels: self.labels,
            teammate_sightings: self.sightings,
            track_id_switches_per_min: per_minute(self.switches),
            track_id_switches: self.switches,
            track_id_switches_per_min_within_gap: per_minute(self.switches_within_gap),
            track_id_switches_per_min_any_gap: per_minute(self.switches_any_gap),
            tracked_opponent_minutes: minutes,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::agent_params;
    use crate::fixtures::msl;
    use crate::matches::team_match::{TeamMatch, Untimed};
    use crate::world::simulator::tests::sim_params;
    use std::sync::Arc;

    fn run(seed: u64, seconds: f64) -> PerceptionFigures {
        let mut m = TeamMatch::new(Arc::new(msl()), sim_params(), agent_params(), seed);
        while m.sim.time() < seconds {
            m.step(&mut Untimed);
        }
        m.perception_figures()
    }

    #[test]
    fn a_short_match_gives_every_figure_within_loose_bounds() {
        let f = run(5, 30.0);
        assert!(f.ball_samples > 100, "{f:?}");
        let (ball, raw) = (f.ball_err_m_median.unwrap(), f.ball_raw_err_m_median.unwrap());
        assert!(ball < raw, "{f:?}");
        assert!(f.teammate_id_precision.unwrap() > 0.9, "{f:?}");
        assert!(f.teammate_id_recall.unwrap() > 0.8, "{f:?}");
        assert!(f.tracked_opponent_minutes > 0.5, "{f:?}");
        assert!(f.track_id_switches_per_min.unwrap() < 5.0, "{f:?}");
    }

    /// The figures of 10-minute matches, to quote:
    /// `cargo test -p touchline-agent --release -- --ignored --nocapture perception_figures_of_full_matches`
    /// `PERCEPTION_SEEDS=1,2` and `PERCEPTION_SECONDS=200` select others.
    #[test]
    #[ignore]
    fn perception_figures_of_full_matches() {
        let seeds: Vec<u64> = std::env::var("PERCEPTION_SEEDS")
            .map_or_else(|_| vec![1, 2, 3], |s| s.split(',').map(|x| x.trim().parse().unwrap()).collect());
        let seconds = std::env::var("PERCEPTION_SECONDS").map_or(600.0, |s| s.parse().unwrap());
        for seed in seeds {
            println!("seed {seed}, {seconds} s: {:?}", run(seed, seconds));
        }
    }
}
