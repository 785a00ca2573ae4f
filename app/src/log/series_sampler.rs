//! The plots' view of a whole log: chosen numbers sampled at evenly spaced
//! instants through the same replay the player draws (thesis §6.1.1), on a
//! reader of its own, so a plot shows the log from start to end while the
//! player's cursor moves over it.

use crate::log::replay::{LogOrigin, LogReplay, ReplayError};
use crate::station::numeric_fields::{SeriesKey, sample};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};
use touchline_agent::league::LeagueProfile;

const NS_PER_S: f64 = 1e9;

/// How finely a log is sampled (`assets/station/plots.toml`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SamplingParams {
    pub max_samples: usize,
    pub min_step_s: f64,
}

/// Each key's (log time s, value) points; instants where a key had no value
/// (its robot not heard yet) are left out.
pub type SampledSeries = Vec<Vec<[f64; 2]>>;

/// The instants sampled over a log of `duration_s`, from its start.
pub fn sample_times(duration_s: f64, params: SamplingParams) -> Vec<f64> {
    if !(duration_s.is_finite() && duration_s > 0.0) {
        return vec![0.0];
    }
    let by_step = (duration_s / params.min_step_s).floor() as usize + 1;
    let n = by_step.min(params.max_samples.max(2));
    (0..n).map(|i| duration_s * i as f64 / (n - 1).max(1) as f64).collect()
}

/// Samples `keys` through `replay` at [`sample_times`].
pub fn sample_log(
    replay: &mut LogReplay,
    keys: &[SeriesKey],
    params: SamplingParams,
) -> Result<SampledSeries, ReplayError> {
    let start = replay.start_ns();
    let duration_s = (replay.end_ns() - start) as f64 / NS_PER_S;
    let mut series = vec![Vec::new(); keys.len()];
    for t in sample_times(duration_s, params) {
        let view = replay.view_at(start + (t * NS_PER_S) as u64)?;
        for (points, value) in series.iter_mut().zip(sample(&view, keys)) {
            if let Some(v) = value {
                points.push([t, v]);
            }
        }
    }
    Ok(series)
}

/// Samples the log at `origin` on a thread; the answer arrives once.
pub fn spawn_sampler(
    origin: LogOrigin,
    league: Arc<LeagueProfile>,
    keys: Vec<SeriesKey>,
    params: SamplingParams,
) -> Receiver<Result<SampledSeries, String>> {
    let (tx, rx) = channel();
    std::thread::spawn(move || {
        let result = LogReplay::reopen(&origin, league)
            .and_then(|mut replay| sample_log(&mut replay, &keys, params))
            .map_err(|e| e.to_string());
        // The plot may have moved on and dropped its receiver.
        let _ = tx.send(result);
    });
    rx
}

#[cfg(test)]
mod tests {
    use super::*;

    const PARAMS: SamplingParams = SamplingParams { max_samples: 5, min_step_s: 0.1 };

    #[test]
    fn a_log_is_sampled_evenly_from_start_to_end_and_never_finer_than_the_step() {
        assert_eq!(sample_times(8.0, PARAMS), [0.0, 2.0, 4.0, 6.0, 8.0]);
        assert_eq!(sample_times(0.2, PARAMS), [0.0, 0.1, 0.2]);
        assert_eq!(sample_times(0.0, PARAMS), [0.0]);
    }
}
