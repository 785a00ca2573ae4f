//! Localization (thesis §4.4, Algorithms 1–3): one tracking step and one
//! global localization of the tribots method and of the particle-filter
//! baseline, on the same recorded inputs of a simulated MSL match, in one run
//! so that their ratio compares like with like (docs/PERFORMANCE.md).
//!
//! `cargo bench -p touchline-agent --bench localization`

mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::sync::Arc;
use std::time::{Duration, Instant};
use touchline_agent::frames::{Point2, Robot, Twist2};
use touchline_agent::localization::distance_map::DistanceMap;
use touchline_agent::localization::{Localization, LocalizationInput, LocalizationMethod};
use touchline_agent::msl::perception::perceive;
use touchline_agent::msl::proprioception::proprioception;
use touchline_agent::worldstate::GoalColour;

/// Cycles run untimed before timing, so the estimate is tracking.
const WARM_UP: usize = 30;
/// Untimed cycles after each forced global localization, before the next.
const SETTLE: usize = 5;

struct Inputs {
    odometry: Twist2,
    heading: f64,
    line_points: Vec<Point2<Robot>>,
}

fn inputs() -> Vec<Inputs> {
    let params = common::agent_params();
    common::record(2, 40.0, 1)
        .iter()
        .map(|s| {
            let body = proprioception(&s.frame, GoalColour::Yellow);
            let percepts = perceive(&s.frame, &params.perception);
            Inputs { odometry: body.odometry, heading: body.heading, line_points: percepts.line_points }
        })
        .collect()
}

fn input(i: &Inputs) -> LocalizationInput<'_> {
    LocalizationInput { odometry: i.odometry, heading: i.heading, line_points: &i.line_points }
}

fn bench(c: &mut Criterion) {
    let profile = common::profile();
    let params = common::agent_params().localization;
    let map = Arc::new(DistanceMap::new(&profile, &params.map));
    let steps = inputs();
    let make = |method| Localization::with_method(&params, method, map.clone(), &profile, 2);
    let mut g = c.benchmark_group("localization");
    for method in [LocalizationMethod::Tribots, LocalizationMethod::ParticleFilter] {
        g.bench_function(format!("tracking/{}", method.name()), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut done = 0;
                while done < iters {
                    let mut loc = make(method);
                    for s in &steps[..WARM_UP] {
                        loc.cycle(input(s));
                    }
                    for s in &steps[WARM_UP..] {
                        if done == iters {
                            break;
                        }
                        let t = Instant::now();
                        black_box(loc.cycle(input(s)));
                        total += t.elapsed();
                        done += 1;
                    }
                }
                total
            })
        });
        g.bench_function(format!("global/{}", method.name()), |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut done = 0;
                while done < iters {
                    let mut loc = make(method);
                    for s in &steps[..WARM_UP] {
                        loc.cycle(input(s));
                    }
                    for chunk in steps[WARM_UP..].chunks(SETTLE + 1) {
                        if done == iters {
                            break;
                        }
                        loc.force_global();
                        let t = Instant::now();
                        black_box(loc.cycle(input(&chunk[0])));
                        total += t.elapsed();
                        done += 1;
                        for s in &chunk[1..] {
                            loc.cycle(input(s));
                        }
                    }
                }
                total
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
