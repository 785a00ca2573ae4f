//! A whole agent cycle in a running simulated match, closed loop: the MSL
//! agent (agent.rs, thesis §3.2's cycle: perception, localization, ball,
//! obstacles, strategy, role, behaviour) and the SPL humanoid's agent
//! (spl_agent.rs, §5.1; its localizer runs in its own process and is timed
//! apart). Only the cycles are timed; the simulator steps in between.
//! Target: p99 ≤ 250 µs (issue 8); criterion gives the mean and median.
//!
//! `cargo bench -p touchline-agent --bench agent_cycle`

mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use std::sync::Arc;
use std::time::{Duration, Instant};
use touchline_agent::league::LeagueProfile;
use touchline_agent::localization::LocalizationMethod;
use touchline_sim::matches::spl_match::{SplKit, SplMatch, SplMatchParams, SplTimer};
use touchline_sim::matches::team_match::TeamMatch;

#[derive(Default)]
struct SplAccumulate {
    cycles: u64,
    time: Duration,
}

impl SplTimer for SplAccumulate {
    fn time_cycle<R>(&mut self, cycle: impl FnOnce() -> R) -> R {
        let t = Instant::now();
        let r = cycle();
        self.time += t.elapsed();
        self.cycles += 1;
        r
    }
    fn time_localizer(&mut self, step: impl FnOnce() -> bool) -> bool {
        step()
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("agent_cycle");
    let mut msl = TeamMatch::new(common::profile(), common::sim_params(), common::agent_params(), 1);
    g.bench_function("msl", |b| {
        b.iter_custom(|iters| {
            let mut timer = common::Accumulate::default();
            while timer.cycles < iters {
                msl.step(&mut timer);
            }
            timer.cycle_time.mul_f64(iters as f64 / timer.cycles as f64)
        })
    });

    // The same match's localization twins: tribots and the particle filter
    // on identical inputs, every home robot, every cycle.
    for method in [LocalizationMethod::Tribots, LocalizationMethod::ParticleFilter] {
        let mut m = TeamMatch::new(common::profile(), common::sim_params(), common::agent_params(), 1);
        g.bench_function(format!("msl_in_match_localizer/{}", method.name()), |b| {
            b.iter_custom(|iters| {
                let mut timer = common::Accumulate { localizer: Some(method), ..Default::default() };
                while timer.localizer_steps < iters {
                    m.step(&mut timer);
                }
                timer.localizer_time.mul_f64(iters as f64 / timer.localizer_steps as f64)
            })
        });
    }

    let spl_profile =
        Arc::new(LeagueProfile::from_toml(include_str!("../../../assets/leagues/spl.toml"), "spl.toml").unwrap());
    let mut spl = SplMatch::new(SplKit::builtin(spl_profile), SplMatchParams::builtin(), 1).unwrap();
    g.bench_function("spl", |b| {
        b.iter_custom(|iters| {
            let mut timer = SplAccumulate::default();
            while timer.cycles < iters {
                spl.step(&mut timer);
            }
            timer.time.mul_f64(iters as f64 / timer.cycles as f64)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
