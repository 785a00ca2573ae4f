//! Multiple-hypothesis tracking of the seen opponents (thesis §4.5.4,
//! Algorithm 4).
//!
//! Each track is a hypothesis: a constant-velocity Kalman filter per axis
//! ([`crate::kalman`]), an identifier, how long it has lived on prediction
//! alone and how long it has lived. Each cycle:
//!
//! 1. every track is predicted to now; a track that has had no measurement
//!    for more than the prediction limit (100 ms) is erased, since a track
//!    without visual support would put a false positive in the world model;
//! 2. each detected opponent is compared with the tracks: one in proximity is
//!    updated with it, its measurement noise set from the distance (σ(d) of
//!    eq. 4.3). Pairs are taken nearest first, one observation per track;
//! 3. an observation that matches no track starts a new one, with an
//!    identifier from a game-wide counter, so that identifiers are unique;
//! 4. two tracks nearer than two robots can stand are one obstacle seen
//!    twice (a blob split differently from one cycle to the next): the
//!    younger hypothesis is pruned.
//!
//! `estimateID` of the pseudo-code is read as re-identification: a new track
//! within reach of where a recently erased one was lost (a distance growing
//! with the time since, at a robot's plausible speed) takes its identifier,
//! so an opponent hidden for a moment, behind another robot or beyond the
//! camera's range, keeps its number. No two live tracks ever share one. A
//! zero window turns it off.

use crate::frames::{Field, Point2, Vec2};
use crate::kalman::Kalman2;
use crate::vision_noise::NoiseModel;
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
    pub id: ObstacleId,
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

    /// estimateID: the identifier of the recently erased track that this
    /// observation most plausibly continues (it is within where that
    /// opponent could have got to since), else a fresh one.
    fn estimate_id(&mut self, at: Point2<Field>, now: f64) -> ObstacleId {
        let p = &self.params;
        let best = self
            .lost
            .iter()
            .enumerate()
            .map(|(k, l)| {
                let elapsed = now - l.lost_at;
                let reach = p.reidentify_distance + p.reidentify_speed * elapsed;
                (k, l.position.distance(at) / reach)
            })
            .filter(|(_, d)| *d <= 1.0)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        match best {
            Some((k, _)) => self.lost.swap_remove(k).id,
            None => self.fresh_id(),
        }
    }

    /// One cycle of Algorithm 4. Returns the track identifier of each observation.
    pub fn cycle(&mut self, now: f64, observations: &[TrackObservation]) -> Vec<ObstacleId> {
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
            self.lost.push(LostTrack { id: t.id, position: t.position(), lost_at: now });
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
        let mut ids: Vec<Option<ObstacleId>> = vec![None; observations.len()];
        let mut updated = vec![false; self.tracks.len()];
        for (_, o, k) in pairs {
            if ids[o].is_some() || updated[k] {
                continue;
            }
            let obs = observations[o];
            let sigma = self.params.measurement_noise_factor * self.noise.sigma(obs.distance);
            let t = &mut self.tracks[k];
            t.filter.update(obs.position, sigma * sigma);
            t.last_update = now;
            t.radius = obs.radius;
            updated[k] = true;
            ids[o] = Some(t.id);
        }

        // 3. New tracks for the rest.
        let mut out = Vec::with_capacity(observations.len());
        for (o, obs) in observations.iter().enumerate() {
            let id = match ids[o] {
                Some(id) => id,
                None => {
                    let id = self.estimate_id(obs.position, now);
                    let sigma = self.params.measurement_noise_factor * self.noise.sigma(obs.distance);
                    let v0 = self.params.initial_velocity_std;
                    self.tracks.push(Track {
                        id,
                        filter: Kalman2::start(obs.position, sigma * sigma, v0 * v0),
                        last_update: now,
                        born: now,
                        radius: obs.radius,
                    });
                    id
                }
            };
            out.push(id);
        }

        // 4. Two hypotheses closer than two robots can stand are one: the
        // older keeps its identifier, and the younger's observations map to it.
        let merge = self.params.merge_distance;
        let mut k = 0;
        while k < self.tracks.len() {
            let duplicate_of = (0..self.tracks.len()).find(|&j| {
                j != k
                    && self.tracks[j].position().distance(self.tracks[k].position()) < merge
                    && (self.tracks[j].born, self.tracks[j].id) < (self.tracks[k].born, self.tracks[k].id)
            });
            match duplicate_of {
                Some(j) => {
                    let (young, old) = (self.tracks[k].id, self.tracks[j].id);
                    if self.tracks[k].last_update > self.tracks[j].last_update {
                        self.tracks[j].last_update = self.tracks[k].last_update;
                    }
                    self.tracks.remove(k);
                    out.iter_mut().filter(|id| **id == young).for_each(|id| *id = old);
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
            assert!(id.is_none_or(|i| i == ids[0]), "cycle {k}: {ids:?}");
            id = Some(ids[0]);
        }
        assert_eq!(tracker.tracks().len(), 2);
        let t = tracker.tracks().iter().find(|t| Some(t.id) == id).unwrap();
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
        assert_eq!(ids, vec![101]);
    }

    #[test]
    fn identifiers_are_unique_over_the_game_and_start_above_team_mates() {
        let mut tracker = ObstacleTracker::new(params(), NOISE, 100);
        let mut seen = std::collections::HashSet::new();
        // 15 000 cycles (a 10-minute match at 25 Hz), a new opponent in each:
        // every observation is far from every track.
        for k in 0..15_000 {
            let ids = tracker.cycle(k as f64 * DT, &[obs(k as f64, 0.0)]);
            assert!(ids[0] >= 100);
            assert!(seen.insert(ids[0]), "identifier {} reused at cycle {k}", ids[0]);
        }
        assert!(tracker.tracks().len() <= 3, "old tracks must go");
    }

    #[test]
    fn far_observations_start_their_own_track() {
        let mut tracker = ObstacleTracker::new(params(), NOISE, 100);
        tracker.cycle(0.0, &[obs(0.0, 0.0)]);
        let ids = tracker.cycle(DT, &[obs(2.0, 0.0), obs(0.05, 0.0)]);
        assert_eq!(ids, vec![101, 100]);
    }

    #[test]
    fn a_duplicate_hypothesis_is_pruned_and_the_older_identifier_stays() {
        let mut tracker = ObstacleTracker::new(params(), NOISE, 100);
        tracker.cycle(0.0, &[obs(1.0, 1.0)]);
        // The same robot seen as two pieces: the second piece starts another track ...
        let ids = tracker.cycle(DT, &[obs(1.0, 1.0), obs(1.05, 1.0)]);
        // ... pruned at once in favour of the older.
        assert_eq!(ids, vec![100, 100]);
        assert_eq!(tracker.tracks().len(), 1);
        // A robot beside it (two radii away) is another.
        let ids = tracker.cycle(2.0 * DT, &[obs(1.0, 1.0), obs(1.55, 1.0)]);
        assert_eq!(ids, vec![100, 102]);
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
        assert_eq!(ids, vec![100, 101]);
        // Out of reach of where it was lost: a new identifier.
        for k in 41..45 {
            tracker.cycle(k as f64 * DT, &[]);
        }
        let ids = tracker.cycle(45.0 * DT, &[obs(4.0, 0.0)]);
        assert_eq!(ids, vec![102]);
    }
}
