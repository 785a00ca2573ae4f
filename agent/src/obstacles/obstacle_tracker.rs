//! Multiple-hypothesis tracking of the seen opponents (thesis §4.5.4,
//! Algorithm 4).
//!
//! Each track is a hypothesis: a constant-velocity Kalman filter per axis
//! ([`crate::math::kalman`]), an identifier, how long it has lived on prediction
//! alone and how long it has lived. Each cycle:
//!
//! 1. every track is predicted to now; a track that has had no measurement
//!    for more than the prediction limit (100 ms) is erased, since a track
//!    without visual support would put a false positive in the world model;
//! 2. each detected opponent is compared with the tracks: one in proximity is
//!    updated with it, its measurement noise set from the distance (σ(d) of
//!    eq. 4.3). Pairs are taken nearest first, one observation per track;
//! 3. an observation that matches no track starts a new one. It is a
//!    tentative hypothesis, out of the world model and with no identifier,
//!    until it has been updated on a few consecutive cycles: a piece of a
//!    blob split differently for a cycle, in a scrum, then never shows and
//!    never takes a number. Once confirmed it gets one (`estimateID` below),
//!    else a fresh one from a game-wide counter, so identifiers are unique;
//! 4. two tracks nearer than two robots can stand are one obstacle seen
//!    twice (a blob split differently from one cycle to the next): the
//!    younger hypothesis is pruned.
//!
//! `estimateID` of the pseudo-code is read as re-identification: a newly
//! confirmed track within reach of where a recently erased one was lost (a
//! distance growing with the time since, at a robot's plausible speed) takes
//! its identifier, so an opponent hidden for a moment, behind another robot
//! or beyond the camera's range, keeps its number. A confirmed track living
//! on prediction this cycle is a candidate too: when the measurements of an
//! opponent jump beyond the proximity limit (its blob split anew), the new
//! hypothesis takes the coasting one's place and number at once, instead of
//! both showing for up to 100 ms. No two live tracks ever share one. A zero
//! window turns the erased candidates off.

use crate::frames::{Field, Point2, Vec2};
use crate::math::kalman::Kalman2;
use crate::msl::vision_noise::NoiseModel;
use serde::{Deserialize, Serialize};

/// Obstacle identifiers; team mates use their numbers, tracks start at
/// [`crate::worldstate::FIRST_NON_TEAMMATE_ID`].
pub type ObstacleId = u16;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleTrackerParams {
    /// A track with no measurement for longer than this is erased, s (100 ms in the thesis).
    pub prediction_limit: f64,
    /// An observation this near a track's prediction may update it, m.
    pub proximity_limit: f64,
    /// Process noise densities of position (m²/s) and velocity (m²/s³).
    pub process_noise_position: f64,
    pub process_noise_velocity: f64,
    /// The measured centre's standard deviation is this times σ(d): the centre
    /// comes from a few border points and the believed pose.
    pub measurement_noise_factor: f64,
    /// Two tracks closer than this are one obstacle seen twice, m.
    pub merge_distance: f64,
    /// Velocity standard deviation of a new track, m/s.
    pub initial_velocity_std: f64,
    /// An erased track's identifier may be taken up again for this long, s ...
    pub reidentify_window: f64,
    /// ... by a new track within this of where it was lost, m, ...
    pub reidentify_distance: f64,
    /// ... growing at this speed while it stays lost, m/s.
    pub reidentify_speed: f64,
    /// A new track is a tentative hypothesis, with no identifier and not in the
    /// world model, until this many consecutive cycles have updated it (1: at once).
    pub confirm_updates: u32,
}

/// One detected opponent this cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackObservation {
    pub position: Point2<Field>,
    /// From the observer, for the measurement noise, m.
    pub distance: f64,
    /// Half the visible width, m.
    pub radius: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// None while tentative.
    pub id: Option<ObstacleId>,
    /// Consecutive cycles with a measurement.
    hits: u32,
    filter: Kalman2,
    /// Time of the last measurement, s.
    pub last_update: f64,
    /// Time of the first, s.
    pub born: f64,
    pub radius: f64,
}

impl Track {
    pub fn position(&self) -> Point2<Field> {
        self.filter.position()
    }
    pub fn velocity(&self) -> Vec2<Field> {
        self.filter.velocity()
    }
    /// Which of two duplicates stays: the lesser (confirmed, older, lower id).
    fn precedence(&self) -> (bool, f64, ObstacleId) {
        (self.id.is_none(), self.born, self.id.unwrap_or(ObstacleId::MAX))
    }
    /// How long it has lived on prediction alone, s.
    pub fn only_prediction(&self, now: f64) -> f64 {
        now - self.last_update
    }
}

/// An erased track whose identifier may come back.
#[derive(Clone, Copy, Debug, PartialEq)]
struct LostTrack {
    id: ObstacleId,
    position: Point2<Field>,
    lost_at: f64,
}

pub struct ObstacleTracker {
    params: ObstacleTrackerParams,
    noise: NoiseModel,
    tracks: Vec<Track>,
    lost: Vec<LostTrack>,
    next_id: ObstacleId,
    first_id: ObstacleId,
    last_time: Option<f64>,
}

impl ObstacleTracker {
    pub fn new(params: ObstacleTrackerParams, noise: NoiseModel, first_id: ObstacleId) -> Self {
        ObstacleTracker {
            params,
            noise,
            tracks: Vec::new(),
            lost: Vec::new(),
            next_id: first_id,
            first_id,
            last_time: None,
        }
    }

    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    fn fresh_id(&mut self) -> ObstacleId {
        let id = self.next_id;
        // 65 000 identifiers: one new track every cycle for 40 minutes at 25 Hz.
        self.next_id = self.next_id.checked_add(1).unwrap_or(self.first_id);
        id
    }

    /// estimateID, for the tentative track `k` being confirmed: the
    /// identifier of the track it most plausibly continues (within where that
    /// opponent could have got to since it was last seen), else a fresh one.
    /// The candidates are the recently erased tracks and the confirmed ones
    /// living on prediction this cycle: the measurements that fed such a
    /// track now feed this one, which takes its place.
    fn estimate_id(&mut self, k: usize, now: f64) -> ObstacleId {
        let p = &self.params;
        let at = self.tracks[k].position();
        let ratio = |from: Point2<Field>, since: f64| {
            from.distance(at) / (p.reidentify_distance + p.reidentify_speed * (now - since))
        };
        let lost = self.lost.iter().enumerate().map(|(j, l)| (Some(j), None, ratio(l.position, l.lost_at)));
        let coasting = self
            .tracks
            .iter()
            .enumerate()
            .filter(|(_, t)| t.id.is_some() && t.last_update < now)
            .map(|(j, t)| (None, Some(j), ratio(t.position(), t.last_update)));
        let best = lost.chain(coasting).filter(|c| c.2 <= 1.0).min_by(|a, b| a.2.total_cmp(&b.2));
        match best {
            Some((Some(j), _, _)) => self.lost.swap_remove(j).id,
            Some((_, Some(j), _)) => {
                let id = self.tracks[j].id.take().expect("a confirmed track");
                // Erased below, in the same cycle, with no identifier to leave behind.
                self.tracks[j].last_update = f64::NEG_INFINITY;
                id
            }
            _ => self.fresh_id(),
        }
    }

    /// One cycle of Algorithm 4. Returns the track identifier of each
    /// observation, None for one feeding a tentative track.
    pub fn cycle(&mut self, now: f64, observations: &[TrackObservation]) -> Vec<Option<ObstacleId>> {
        let dt = self.last_time.map_or(0.0, |t| (now - t).max(0.0));
        self.last_time = Some(now);
        let p = &self.params;
        let (q_position, q_velocity) = (p.process_noise_position * dt, p.process_noise_velocity * dt);
        // 1. Prediction; tracks without visual support for too long go.
        let limit = p.prediction_limit;
        let window = p.reidentify_window;
        for t in &mut self.tracks {
            t.filter.predict(dt, q_position, q_velocity);
        }
        for t in self.tracks.iter().filter(|t| t.only_prediction(now) > limit) {
            if let Some(id) = t.id {
                self.lost.push(LostTrack { id, position: t.position(), lost_at: now });
            }
        }
        self.tracks.retain(|t| t.only_prediction(now) <= limit);
        self.lost.retain(|l| now - l.lost_at <= window);

        // 2. Update the tracks in proximity, nearest pairs first.
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (o, obs) in observations.iter().enumerate() {
            for (k, t) in self.tracks.iter().enumerate() {
                let d = t.position().distance(obs.position);
                if d < p.proximity_limit {
                    pairs.push((d, o, k));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut track_of: Vec<Option<usize>> = vec![None; observations.len()];
        let mut updated = vec![false; self.tracks.len()];
        for (_, o, k) in pairs {
            if track_of[o].is_some() || updated[k] {
                continue;
            }
            let obs = observations[o];
            let sigma = self.params.measurement_noise_factor * self.noise.sigma(obs.distance);
            let t = &mut self.tracks[k];
            t.filter.update(obs.position, sigma * sigma);
            t.last_update = now;
            t.radius = obs.radius;
            t.hits += 1;
            updated[k] = true;
            track_of[o] = Some(k);
        }
        for (t, _) in self.tracks.iter_mut().zip(&updated).filter(|(_, u)| !**u) {
            t.hits = 0;
        }

        // 3. New, tentative, tracks for the rest.
        for (o, obs) in observations.iter().enumerate() {
            if track_of[o].is_none() {
                let sigma = self.params.measurement_noise_factor * self.noise.sigma(obs.distance);
                let v0 = self.params.initial_velocity_std;
                track_of[o] = Some(self.tracks.len());
                self.tracks.push(Track {
                    id: None,
                    hits: 1,
                    filter: Kalman2::start(obs.position, sigma * sigma, v0 * v0),
                    last_update: now,
                    born: now,
                    radius: obs.radius,
                });
            }
        }
        // Confirmation, oldest first: estimateID.
        for k in 0..self.tracks.len() {
            if self.tracks[k].id.is_none() && self.tracks[k].hits >= self.params.confirm_updates {
                self.tracks[k].id = Some(self.estimate_id(k, now));
            }
        }
        let mut out: Vec<Option<ObstacleId>> = track_of.iter().map(|k| k.and_then(|k| self.tracks[k].id)).collect();
        self.tracks.retain(|t| t.last_update > f64::NEG_INFINITY);

        // 4. Two hypotheses closer than two robots can stand are one: the
        // confirmed, else the older, keeps its identifier, and the other's
        // observations map to it.
        let merge = self.params.merge_distance;
        let mut k = 0;
        while k < self.tracks.len() {
            let duplicate_of = (0..self.tracks.len()).find(|&j| {
                j != k
                    && self.tracks[j].position().distance(self.tracks[k].position()) < merge
                    && self.tracks[j].precedence() < self.tracks[k].precedence()
            });
            match duplicate_of {
                Some(j) => {
                    let (young, old) = (self.tracks[k].id, self.tracks[j].id);
                    if self.tracks[k].last_update > self.tracks[j].last_update {
                        self.tracks[j].last_update = self.tracks[k].last_update;
                    }
                    self.tracks.remove(k);
                    if young.is_some() {
                        out.iter_mut().filter(|id| **id == young).for_each(|id| *id = old);
                    }
                }
                None => k += 1,
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const NOISE: NoiseModel = NoiseModel([0.0038, -0.0026, 0.0109]);
    const DT: f64 = 0.04;

    fn params() -> ObstacleTrackerParams {
        ObstacleTrackerParams {
            prediction_limit: 0.1,
            proximity_limit: 0.6,
            process_noise_position: 0.01,
            process_noise_velocity: 4.0,
            measurement_noise_factor: 2.0,
            merge_distance: 0.3,
            initial_velocity_std: 1.0,
            reidentify_window: 0.0,
            reidentify_distance: 0.0,
            reidentify_speed: 0.0,
            confirm_updates: 1,
        }
    }

    fn obs(x: f64, y: f64) -> TrackObservation {
        TrackObservation { position: Point2::new(x, y), distance: 2.0, radius: 0.25 }
    }

    #[test]
    fn a_moving_opponent_keeps_one_track_that_learns_its_velocity() {
        let mut tracker = ObstacleTracker::new(params(), NOISE, 100);
        let mut id = None;
        for k in 0..60 {
            let t = k as f64 * DT;
            let ids = tracker.cycle(t, &[obs(1.0 + 1.5 * t, 2.0), obs(-3.0, -1.0 - 1.0 * t)]);
            assert_eq!(ids.len(), 2);
            assert_ne!(ids[0], ids[1]);
            assert!(ids[0].is_some());
            assert!(id.is_none_or(|i| i == ids[0]), "cycle {k}: {ids:?}");
            id = Some(ids[0]);
        }
        assert_eq!(tracker.tracks().len(), 2);
        let t = tracker.tracks().iter().find(|t| t.id == id.flatten()).unwrap();
        assert!((t.velocity().x - 1.5).abs() < 0.15, "{:?}", t.velocity());
    }

    #[test]
    fn a_track_without_measurements_lives_100_ms_on_prediction_then_goes() {
        let mut tracker = ObstacleTracker::new(params(), NOISE, 100);
        tracker.cycle(0.0, &[obs(1.0, 1.0)]);
        // 40 and 80 ms without support: still there, predicted.
        tracker.cycle(DT, &[]);
        tracker.cycle(2.0 * DT, &[]);
        assert_eq!(tracker.tracks().len(), 1);
        assert!((tracker.tracks()[0].only_prediction(2.0 * DT) - 0.08).abs() < 1e-9);
        // 120 ms: more than the limit.
        tracker.cycle(3.0 * DT, &[]);
        assert!(tracker.tracks().is_empty());
        // Seen again: a new track with a new identifier.
        let ids = tracker.cycle(4.0 * DT, &[obs(1.0, 1.0)]);
        assert_eq!(ids, vec![Some(101)]);
    }

    #[test]
    fn identifiers_are_unique_over_the_game_and_start_above_team_mates() {
        let mut tracker = ObstacleTracker::new(params(), NOISE, 100);
        let mut seen = std::collections::HashSet::new();
        // 15 000 cycles (a 10-minute match at 25 Hz), a new opponent in each:
        // every observation is far from every track.
        for k in 0..15_000 {
            let ids = tracker.cycle(k as f64 * DT, &[obs(k as f64, 0.0)]);
            assert!(ids[0] >= Some(100));
            assert!(seen.insert(ids[0]), "identifier {:?} reused at cycle {k}", ids[0]);
        }
        assert!(tracker.tracks().len() <= 3, "old tracks must go");
    }

    #[test]
    fn far_observations_start_their_own_track() {
        let mut tracker = ObstacleTracker::new(params(), NOISE, 100);
        tracker.cycle(0.0, &[obs(0.0, 0.0)]);
        let ids = tracker.cycle(DT, &[obs(2.0, 0.0), obs(0.05, 0.0)]);
        assert_eq!(ids, vec![Some(101), Some(100)]);
    }

    #[test]
    fn a_duplicate_hypothesis_is_pruned_and_the_older_identifier_stays() {
        let mut tracker = ObstacleTracker::new(params(), NOISE, 100);
        tracker.cycle(0.0, &[obs(1.0, 1.0)]);
        // The same robot seen as two pieces: the second piece starts another track ...
        let ids = tracker.cycle(DT, &[obs(1.0, 1.0), obs(1.05, 1.0)]);
        // ... pruned at once in favour of the older.
        assert_eq!(ids, vec![Some(100), Some(100)]);
        assert_eq!(tracker.tracks().len(), 1);
        // A robot beside it (two radii away) is another.
        let ids = tracker.cycle(2.0 * DT, &[obs(1.0, 1.0), obs(1.55, 1.0)]);
        assert_eq!(ids, vec![Some(100), Some(102)]);
    }

    #[test]
    fn a_briefly_hidden_opponent_takes_its_identifier_back() {
        let p = ObstacleTrackerParams {
            reidentify_window: 1.0,
            reidentify_distance: 0.3,
            reidentify_speed: 1.0,
            ..params()
        };
        let mut tracker = ObstacleTracker::new(p, NOISE, 100);
        for k in 0..20 {
            tracker.cycle(k as f64 * DT, &[obs(1.0 + 0.04 * k as f64, 0.0)]);
        }
        // Hidden for 0.8 s, then seen on its path; another one appears elsewhere.
        for k in 20..40 {
            tracker.cycle(k as f64 * DT, &[]);
        }
        assert!(tracker.tracks().is_empty());
        let back = 40;
        let ids = tracker.cycle(back as f64 * DT, &[obs(1.0 + 0.04 * back as f64, 0.0), obs(-2.0, 3.0)]);
        assert_eq!(ids, vec![Some(100), Some(101)]);
        // Out of reach of where it was lost: a new identifier.
        for k in 41..45 {
            tracker.cycle(k as f64 * DT, &[]);
        }
        let ids = tracker.cycle(45.0 * DT, &[obs(4.0, 0.0)]);
        assert_eq!(ids, vec![Some(102)]);
    }

    #[test]
    fn a_new_track_gets_its_identifier_when_confirmed_and_a_one_cycle_ghost_none() {
        let p = ObstacleTrackerParams { confirm_updates: 2, ..params() };
        let mut tracker = ObstacleTracker::new(p, NOISE, 100);
        assert_eq!(tracker.cycle(0.0, &[obs(1.0, 1.0), obs(-2.0, 0.0)]), vec![None, None]);
        // Only the first is seen again: it is confirmed; the ghost never had a number.
        assert_eq!(tracker.cycle(DT, &[obs(1.0, 1.0)]), vec![Some(100)]);
        assert_eq!(tracker.cycle(2.0 * DT, &[obs(1.0, 1.0)]), vec![Some(100)]);
        for k in 3..6 {
            tracker.cycle(k as f64 * DT, &[obs(1.0, 1.0)]);
        }
        assert_eq!(tracker.tracks().len(), 1);
        // A sighting missed breaks the run: a tentative track needs consecutive ones.
        tracker.cycle(6.0 * DT, &[obs(1.0, 1.0), obs(3.0, 0.0)]);
        tracker.cycle(7.0 * DT, &[obs(1.0, 1.0)]);
        assert_eq!(tracker.cycle(8.0 * DT, &[obs(1.0, 1.0), obs(3.0, 0.0)]), vec![Some(100), None]);
        assert_eq!(tracker.cycle(9.0 * DT, &[obs(1.0, 1.0), obs(3.0, 0.0)]), vec![Some(100), Some(101)]);
    }

    #[test]
    fn a_track_whose_measurements_jump_away_hands_its_identifier_to_the_new_hypothesis() {
        let p = ObstacleTrackerParams {
            confirm_updates: 2,
            reidentify_window: 1.0,
            reidentify_distance: 1.0,
            reidentify_speed: 1.0,
            ..params()
        };
        let mut tracker = ObstacleTracker::new(p, NOISE, 100);
        for k in 0..5 {
            tracker.cycle(k as f64 * DT, &[obs(1.0, 1.0)]);
        }
        // The blob's centre jumps 0.8 m (beyond the proximity limit), as when
        // a scrum splits differently: the old track coasts, a tentative one starts ...
        assert_eq!(tracker.cycle(5.0 * DT, &[obs(1.8, 1.0)]), vec![None]);
        assert_eq!(tracker.tracks().len(), 2);
        // ... and, confirmed, takes the coasting one's place and identifier.
        assert_eq!(tracker.cycle(6.0 * DT, &[obs(1.8, 1.0)]), vec![Some(100)]);
        assert_eq!(tracker.tracks().len(), 1);
        assert!(tracker.tracks()[0].position().distance(Point2::new(1.8, 1.0)) < 0.05);
        // A far new opponent is not a continuation: a fresh identifier.
        tracker.cycle(7.0 * DT, &[obs(1.8, 1.0), obs(-3.0, 0.0)]);
        assert_eq!(tracker.cycle(8.0 * DT, &[obs(1.8, 1.0), obs(-3.0, 0.0)]), vec![Some(100), Some(101)]);
    }
}
