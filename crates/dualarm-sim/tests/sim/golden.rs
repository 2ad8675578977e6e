//! Golden values: the paper's runs do not drift.
//!
//! * Every `summary.json` of the shipped paper scenarios equals the one stored in
//!   `fixtures/paper_summaries/` (written by `dualarm reproduce` before the stack-of-tasks redesign)
//!   to 1e-9 relative, key by key; a summary may add keys, but never lose or change one. Two values
//!   both below [`NOISE`] in magnitude count as equal: at that size (m, rad, m/s, rad/s) a number is
//!   the rounding of the arithmetic, not a result (a relative orientation error of 3.3e-14 rad, a
//!   bound "crossed" by 5.6e-16 rad), and its digits move with any reordering of the operations.
//! * The logs of two runs, one with the ideal robot (Case A) and one with the hardware model and its
//!   seeded noise (Case B), hash to stored FNV-1a values: any change of a single bit of a logged
//!   number fails.
//!
//! Re-mint a golden value only with a note in the commit that says why the runs changed.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::paper_claims::cached_summary;
use dualarm_sim::scenario::Scenario;
use dualarm_sim::sim::claims::RunKey;
use dualarm_sim::sim::{no_progress, CsvLog, Simulation};

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper")
}

fn fixtures_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/sim/fixtures/paper_summaries")
}

/// Below this magnitude (in the summaries' SI units) a value is rounding noise (module docs).
const NOISE: f64 = 1e-12;

/// Compares `expected` (the fixture) with `actual`, collecting the differences as key paths.
fn compare(path: &str, expected: &Value, actual: &Value, out: &mut Vec<String>) {
    match (expected, actual) {
        (Value::Number(e), Value::Number(a)) => {
            let (e, a) = (e.as_f64().unwrap(), a.as_f64().unwrap());
            let noise = e.abs() < NOISE && a.abs() < NOISE;
            if (e - a).abs() > 1e-9 * e.abs().max(a.abs()) && !noise {
                out.push(format!("{path}: {e:e} stored, {a:e} now"));
            }
        }
        (Value::Object(e), Value::Object(a)) => {
            for (key, value) in e {
                match a.get(key) {
                    Some(v) => compare(&format!("{path}.{key}"), value, v, out),
                    None => out.push(format!("{path}.{key}: missing")),
                }
            }
        }
        (Value::Array(e), Value::Array(a)) => {
            if e.len() != a.len() {
                out.push(format!(
                    "{path}: {} entries stored, {} now",
                    e.len(),
                    a.len()
                ));
            }
            for (i, (x, y)) in e.iter().zip(a).enumerate() {
                compare(&format!("{path}[{i}]"), x, y, out);
            }
        }
        (e, a) => {
            if e != a {
                out.push(format!("{path}: {e} stored, {a} now"));
            }
        }
    }
}

/// The comparison passes rounding noise and nothing else: two values below [`NOISE`] are equal,
/// a value above it is held to 1e-9 relative, and a noise-level value against a real one differs.
#[test]
fn the_comparison_ignores_rounding_noise_only() {
    let differences = |e: f64, a: f64| {
        let mut out = Vec::new();
        compare("x", &serde_json::json!(e), &serde_json::json!(a), &mut out);
        out.len()
    };
    assert_eq!(differences(3.290667030268367e-14, 3.346178181499625e-14), 0);
    assert_eq!(differences(5.6e-16, 0.0), 0);
    assert_eq!(differences(0.137, 0.137 * (1.0 + 5e-10)), 0);
    assert_eq!(differences(0.137, 0.137 * (1.0 + 2e-9)), 1);
    assert_eq!(differences(2e-12, 3e-12), 1);
    assert_eq!(differences(5e-13, 2e-12), 1);
    assert_eq!(differences(0.0, 1e-6), 1);
}

#[test]
fn every_paper_summary_equals_its_stored_fixture_to_1e_9() {
    let mut fixtures: Vec<PathBuf> = std::fs::read_dir(fixtures_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    fixtures.sort();
    let shipped = std::fs::read_dir(scenarios_dir())
        .unwrap()
        .filter(|e| e.as_ref().unwrap().path().extension() == Some("toml".as_ref()))
        .count();
    assert_eq!(
        fixtures.len(),
        shipped,
        "one fixture per shipped paper scenario"
    );
    let mut differences = Vec::new();
    for fixture in &fixtures {
        let stem = fixture.file_stem().unwrap().to_str().unwrap();
        let expected: Value =
            serde_json::from_str(&std::fs::read_to_string(fixture).unwrap()).unwrap();
        let summary = cached_summary(&RunKey {
            path: scenarios_dir().join(format!("{stem}.toml")),
            without_avoidance: false,
        })
        .unwrap_or_else(|e| panic!("{stem}: {e}"));
        let actual = serde_json::to_value(&summary).unwrap();
        compare(stem, &expected, &actual, &mut differences);
    }
    assert!(
        differences.is_empty(),
        "{} values moved:\n{}",
        differences.len(),
        differences.join("\n")
    );
}

/// FNV-1a, 64 bits.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

fn log_hash(file: &str) -> (u64, usize) {
    let scenario = Scenario::load(&scenarios_dir().join(file)).unwrap();
    let mut bytes = Vec::new();
    {
        let mut log = CsvLog::new(&mut bytes, &scenario).unwrap();
        let mut sim = Simulation::new(&scenario).unwrap();
        sim.run(Some(&mut log), &mut no_progress).unwrap();
    }
    (fnv1a(&bytes), bytes.len())
}

#[test]
fn the_ideal_case_a_log_hashes_to_its_golden_value() {
    assert_eq!(
        log_hash("caseA_ideal.toml"),
        (0x8fd2_b965_503c_e7a1, 8_677_547)
    );
}

#[test]
fn the_hardware_case_b_log_hashes_to_its_golden_value() {
    assert_eq!(
        log_hash("caseB_hardware.toml"),
        (0x0d2d_2ccc_5e4d_e5a0, 8_904_585)
    );
}
