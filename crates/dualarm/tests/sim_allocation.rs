//! `Simulation::step` never allocates: a counting global allocator over thousands of steps after a
//! warm-up, for the ideal robot and for the hardware model (delay ring, lag, noise).

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use dualarm::scenario::Scenario;
use dualarm::sim::Simulation;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn steps_allocate(file: &str) -> usize {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/paper")
        .join(file);
    let scenario = Scenario::load(&path).unwrap();
    let mut sim = Simulation::new(&scenario).unwrap();
    for _ in 0..500 {
        sim.step().unwrap();
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..5000 {
        sim.step().unwrap();
    }
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

// One test function: the counter is global, and tests of one binary run in parallel threads.
#[test]
fn simulation_steps_never_allocate() {
    for file in [
        "caseD_ideal.toml",
        "caseD_hardware.toml",
        "case2_exact.toml",
    ] {
        assert_eq!(steps_allocate(file), 0, "{file}");
    }
}
