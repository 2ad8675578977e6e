//! A whole run: Case B of the experiment (Jaco 6 + LWR 4+ 7 = 13 joints, q_A3 limited), 100 s at
//! 1 kHz = 100 001 control steps, logging included (CSV into an in-memory buffer). Target: under
//! 0.5 s per run.
//!
//! `cargo bench -p dualarm-sim --bench simulation`

use std::path::Path;

use dualarm_sim::scenario::Scenario;
use dualarm_sim::sim::{no_progress, CsvLog, Simulation};

fn main() {
    divan::main();
}

fn case_b() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper/caseB_ideal.toml");
    let scenario = Scenario::load(&path).expect("shipped scenario");
    assert_eq!(scenario.steps, 100_000);
    assert_eq!(scenario.rig.dof(), 13);
    scenario
}

fn run(scenario: &Scenario, log: bool) -> usize {
    let mut sim = Simulation::new(scenario).unwrap();
    if log {
        let mut log = CsvLog::new(Vec::with_capacity(1 << 20), scenario).unwrap();
        sim.run(Some(&mut log), &mut no_progress).unwrap();
        log.into_inner().len()
    } else {
        sim.run::<std::io::Sink>(None, &mut no_progress)
            .unwrap()
            .steps
    }
}

/// As shipped: one log row every 10 steps (10 001 rows).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn case_b_100s_1khz_log_every_10_steps(bencher: divan::Bencher) {
    let scenario = case_b();
    bencher.bench(|| run(divan::black_box(&scenario), true));
}

/// Every step logged (100 001 rows, about 29 MB of CSV).
#[divan::bench(sample_count = 5, sample_size = 1)]
fn case_b_100s_1khz_log_every_step(bencher: divan::Bencher) {
    let mut scenario = case_b();
    scenario.log_every_steps = 1;
    bencher.bench(|| run(divan::black_box(&scenario), true));
}

/// No log: the simulation alone.
#[divan::bench(sample_count = 5, sample_size = 1)]
fn case_b_100s_1khz_no_log(bencher: divan::Bencher) {
    let scenario = case_b();
    bencher.bench(|| run(divan::black_box(&scenario), false));
}
