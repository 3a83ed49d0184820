//! The fast path allocates nothing: once warmed up, a control loop and a
//! world step (one robot, supervisor included) make no heap allocation.
//! Checked with a counting global allocator.

use sobot::hal::RobotDescription;
use sobot::map::Map;
use sobot::sim::{RunOptions, Simulation};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards every call to the system allocator unchanged; it only
// counts allocations made on the calling thread.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> u64 {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

/// The classic on seed_0000, after 100 warm-up steps (scratch buffers
/// reach their working size): heap allocations in the next 1000 steps,
/// which the run must still be taking.
fn allocations_in_1000_classic_steps(noise: Option<sobot::noise::NoiseConfig>) -> u64 {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/maps/seed_0000.toml");
    let map = Map::load(path).unwrap();
    let mut sim = Simulation::new(
        &map,
        &RobotDescription::khepera_iii(),
        RunOptions::default(),
    )
    .unwrap();
    if let Some(noise) = noise {
        sim = sim.with_noise(&noise).unwrap();
    }
    for _ in 0..100 {
        sim.step();
    }
    allocations_during(|| {
        for _ in 0..1000 {
            assert!(sim.step().is_none(), "the run should still be going");
        }
    })
}

#[test]
fn world_steps_and_control_loops_do_not_allocate() {
    // Seed_0000 takes 1461 steps: these 1000 cover wall following,
    // avoidance and both slides.
    let n = allocations_in_1000_classic_steps(None);
    assert_eq!(n, 0, "{n} heap allocations in 1000 steps");
}

#[test]
fn the_navigator_allocates_only_while_its_scratch_grows() {
    use sobot::brain::BrainConfig;
    use sobot::brains::builtin_kind;
    use sobot::map::{random_map, RandomMapSpec};
    let config = BrainConfig::new(builtin_kind("navigator").unwrap());
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/maps/seed_0000.toml");
    let (mut all, mut all_steps) = (0, 0);
    // The Khepera IV's too: its sonar's evidence allocates nothing either.
    let robots = [
        RobotDescription::khepera_iii(),
        RobotDescription::khepera_iv(),
    ];
    let runs = robots.iter().flat_map(|robot| {
        let mut maps = vec![Map::load(path).unwrap()];
        maps.extend((0..10).map(|seed| random_map(seed, &RandomMapSpec::default(), robot)));
        maps.into_iter().map(move |map| (robot, map))
    });
    for (robot, map) in runs {
        let map = &map;
        let mut sim = Simulation::with_brain(map, robot, &config, RunOptions::default()).unwrap();
        // Warm up: the map, the planner's scratch and the route reach
        // about their working size.
        for _ in 0..100 {
            if sim.step().is_some() {
                break;
            }
        }
        let mut steps = 0;
        let n = allocations_during(|| {
            while sim.step().is_none() {
                steps += 1;
            }
        });
        // What allocates is a scratch list (the open list's pool and
        // overflow heap, the expanded cells, a route's points) growing
        // past its largest size so far, doubling each time: a few times
        // a run, never once a step.
        assert!(
            n <= 24,
            "{} ({}): {n} heap allocations in {steps} steps",
            map.display_name(),
            robot.name
        );
        all += n;
        all_steps += steps;
    }
    assert!(
        all * 50 < all_steps,
        "{all} heap allocations in {all_steps} steps"
    );
}

#[test]
fn steps_with_realistic_noise_do_not_allocate_either() {
    // With noise the classic times out on seed_0000 (2400 steps).
    let n = allocations_in_1000_classic_steps(Some(sobot::noise::NoiseConfig::realistic()));
    assert_eq!(n, 0, "{n} heap allocations in 1000 noisy steps");
}
