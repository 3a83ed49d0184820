//! One robot among 50, 1,000 and 10,000 obstacles at the same density:
//! the per-step cost should barely grow (the broad phase's BVH keeps the
//! ray casts local).
//!
//! `cargo bench --bench obstacles`

mod common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use sobot::hal::RobotDescription;
use sobot::sim::Simulation;

fn obstacles(c: &mut Criterion) {
    let spec = RobotDescription::khepera_iii();
    let mut group = c.benchmark_group("obstacles");
    for n in [50usize, 1_000, 10_000] {
        let map = common::obstacle_field(n, 7);
        let make = || Simulation::new(&map, &spec, common::endless()).expect("world builds");
        let mut sim = make();
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter_custom(|iters| common::time_steps(iters, &mut sim, &make))
        });
    }
    group.finish();
}

criterion_group!(benches, obstacles);
criterion_main!(benches);
