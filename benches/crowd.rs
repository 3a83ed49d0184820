//! 100, 1,000 and 10,000 robots in one world at the same density, each
//! with its own supervisor: one step of the whole crowd. Uses both cores
//! from 64 robots up.
//!
//! `cargo bench --bench crowd`

mod common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sobot::sim::Simulation;

fn crowd(c: &mut Criterion) {
    let mut group = c.benchmark_group("crowd");
    group.sample_size(10);
    for n in [100usize, 1_000, 10_000] {
        let (map, robots) = common::crowd(n, 11);
        let make =
            || Simulation::with_robots(&map, &robots, common::endless()).expect("world builds");
        let mut sim = make();
        group.throughput(Throughput::Elements(1));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter_custom(|iters| common::time_steps(iters, &mut sim, &make))
        });
    }
    group.finish();
}

criterion_group!(benches, crowd);
criterion_main!(benches);
