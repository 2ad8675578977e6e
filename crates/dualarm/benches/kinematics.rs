//! Forward kinematics and tool Jacobian (`KinematicsData::update`) of the shipped arms.
//!
//! Each call is a new configuration of a table of 1024 inside the joint ranges (the sines and
//! cosines, whose cost depends on the angle, see angles all over the range).
//!
//! `cargo bench -p dualarm --bench kinematics`. Forward kinematics against a C++ implementation, in
//! one run: `benches/versus_eigen.rs` (`fk_lwr7`, `fk_jaco6`).

use std::path::PathBuf;

use dualarm::kinematics::KinematicsData;
use dualarm::model::{load_model, ChainSelection, SerialChain};

fn main() {
    divan::main();
}

fn load(file: &str) -> SerialChain {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .join(file);
    load_model(&path, &ChainSelection::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// 1024 configurations inside the model's joint ranges (±π for a continuous joint):
/// `q_j = c_j + 0.8·h_j·sin(1.3k + 0.7j + 0.05kj)`, `c`, `h` the centre and half of the range.
fn table(model: &SerialChain) -> Vec<Vec<f64>> {
    let ranges: Vec<(f64, f64)> = model
        .ranges()
        .map(|r| {
            if r.lower.is_finite() && r.upper.is_finite() {
                (0.5 * (r.lower + r.upper), 0.5 * (r.upper - r.lower))
            } else {
                (0.0, std::f64::consts::PI)
            }
        })
        .collect();
    (0..1024)
        .map(|k| {
            let kf = k as f64;
            ranges
                .iter()
                .enumerate()
                .map(|(j, (c, h))| {
                    let jf = j as f64;
                    c + 0.8 * h * (1.3 * kf + 0.7 * jf + 0.05 * kf * jf).sin()
                })
                .collect()
        })
        .collect()
}

/// Each call a new configuration of the table, in turn.
fn bench_update(bencher: divan::Bencher, file: &str) {
    let model = load(file);
    let mut data = KinematicsData::new(&model);
    let table = table(&model);
    let mut k = 0;
    bencher.bench_local(|| {
        k = (k + 1) & 1023;
        data.update(divan::black_box(&model), divan::black_box(&table[k]))
            .unwrap();
        divan::black_box(&data);
    });
}

/// The LWR 4+ (7 joints, standard DH).
#[divan::bench]
fn lwr4plus(bencher: divan::Bencher) {
    bench_update(bencher, "lwr4plus.toml");
}

/// The same arm from its URDF (axes rewritten to z: same cost expected).
#[divan::bench]
fn lwr4plus_urdf(bencher: divan::Bencher) {
    bench_update(bencher, "lwr4plus.urdf");
}

/// The JACO2 (6 joints, Kinova DH with signs and offsets).
#[divan::bench]
fn jaco2_j2n6s300(bencher: divan::Bencher) {
    bench_update(bencher, "jaco2_j2n6s300.toml");
}

/// The planar 3R arm.
#[divan::bench]
fn planar3r(bencher: divan::Bencher) {
    bench_update(bencher, "planar3r.toml");
}
