//! A run is a function of its scenario: the same file gives the same log to the bit, noise
//! included (the seed is part of the scenario), and another seed gives another run.

use std::path::PathBuf;

use dualarm_sim::scenario::{RobotResponse, Scenario};
use dualarm_sim::sim::{no_progress, CsvLog, Simulation};

fn scenario(file: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/paper")
        .join(file);
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The whole log of a run, as written to log.csv.
fn log_of(scenario: &Scenario) -> Vec<u8> {
    let mut bytes = Vec::new();
    {
        let mut log = CsvLog::new(&mut bytes, scenario).unwrap();
        let mut sim = Simulation::new(scenario).unwrap();
        sim.run(Some(&mut log), &mut no_progress).unwrap();
    }
    bytes
}

#[test]
fn the_same_scenario_gives_the_same_log_to_the_bit() {
    for file in ["caseB_hardware.toml", "case1_smooth.toml"] {
        let s = scenario(file);
        let (first, second) = (log_of(&s), log_of(&s));
        assert!(first.len() > 10_000, "{file}: log too short");
        assert!(first == second, "{file}: two runs differ");
    }
}

#[test]
fn another_noise_seed_gives_another_run() {
    let s = scenario("caseB_hardware.toml");
    let mut other = s.clone();
    match &mut other.response {
        RobotResponse::Hardware(h) => h.seed += 1,
        _ => panic!("caseB_hardware should use the hardware model"),
    }
    assert!(
        log_of(&s) != log_of(&other),
        "the seed did not change the run"
    );
}
