//! One world step (motion, collision detection, nine IR ray casts) plus the
//! robot's control loop, for one robot on the conformance map `seed_0000`,
//! averaged over its real run.
//!
//! `cargo bench --bench world_step`

mod common;

use criterion::{criterion_group, criterion_main, Criterion};
use sobot::hal::RobotDescription;
use sobot::map::Map;
use sobot::sim::{RunOptions, Simulation};

fn world_step(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/maps/seed_0000.toml");
    let map = Map::load(path).expect("seed_0000 loads");
    let spec = RobotDescription::khepera_iii();
    // The reference's own run: 1461 steps to the goal, then start over.
    let make = || Simulation::new(&map, &spec, RunOptions::default()).expect("world builds");
    let mut sim = make();
    c.bench_function("world_step/seed_0000", |b| {
        b.iter_custom(|iters| common::time_steps(iters, &mut sim, &make))
    });
}

criterion_group!(benches, world_step);
criterion_main!(benches);
