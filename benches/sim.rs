//! Simulating the default scenario end to end (issue #3: ≥ 1000× faster than real time).

use acsm_sim::config::SimConfig;
use acsm_sim::scenario;
use acsm_sim::sim::{NoRecorder, run};
use criterion::{Criterion, criterion_group, criterion_main};

fn benches(c: &mut Criterion) {
    let (crack, _) = scenario::build("wandering", 1).unwrap();
    let cfg = SimConfig::default();
    let mut g = c.benchmark_group("sim");
    g.sample_size(20);
    g.bench_function("default_scenario", |b| {
        b.iter(|| run(&crack, &cfg, 1, &mut NoRecorder).unwrap().summary)
    });
    g.finish();
}

criterion_group!(sim, benches);
criterion_main!(sim);
