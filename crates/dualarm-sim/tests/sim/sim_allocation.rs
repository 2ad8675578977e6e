//! `Simulation::step` never allocates: a counting global allocator over thousands of steps after a
//! warm-up, for the ideal robot and for the hardware model (delay ring, lag, noise).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

use dualarm_sim::scenario::Scenario;
use dualarm_sim::sim::Simulation;

struct Counting;

// Per thread: the tests of this binary run in parallel threads, and only this thread's
// allocations count.
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // `try_with`: the allocator may run while the thread's locals are being torn down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

fn steps_allocate(file: &str) -> usize {
    steps_allocate_in("paper", file)
}

fn steps_allocate_in(dir: &str, file: &str) -> usize {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(dir)
        .join(file);
    let scenario = Scenario::load(&path).unwrap();
    let mut sim = Simulation::new(&scenario).unwrap();
    for _ in 0..500 {
        sim.step().unwrap();
    }
    let before = allocations();
    for _ in 0..5000 {
        sim.step().unwrap();
    }
    allocations() - before
}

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

/// With the physics plant too (Rust's side: the servo, the weld forces, the internal wrench;
/// MuJoCo steps in the arena it allocated once in `mj_makeData`).
#[cfg(feature = "mujoco")]
#[test]
fn physics_simulation_steps_never_allocate() {
    assert_eq!(steps_allocate_in("mujoco", "caseD.toml"), 0);
}
