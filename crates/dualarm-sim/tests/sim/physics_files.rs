//! The physics response's files, with or without the cargo feature `mujoco`: the arms' dynamics
//! files (`models/dynamics/*.toml`) and the `[robot] model = "mujoco"` table.

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use dualarm::kinematics::KinematicsData;
use dualarm::model::{load_model, ChainSelection, SerialChain};
use dualarm_sim::scenario::physics::{load_dynamics, ArmDynamics};
use dualarm_sim::scenario::Scenario;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn model(file: &str) -> SerialChain {
    load_model(
        &root().join("models").join(file),
        &ChainSelection::default(),
    )
    .unwrap()
}

/// The arm's centre of mass in its base frame at `q`.
fn centre_of_mass(chain: &SerialChain, dynamics: &ArmDynamics, q: &[f64]) -> Vector3<f64> {
    let mut data = KinematicsData::new(chain);
    data.update(chain, q).unwrap();
    let mut sum = Vector3::zeros();
    let mut mass = 0.0;
    for (frame, link) in data.joint_frames().iter().zip(&dynamics.links) {
        sum += link.mass_kg * frame.transform_point(&link.com_m.into()).coords;
        mass += link.mass_kg;
    }
    sum / mass
}

#[test]
fn link_inertias_written_in_one_model_s_frames_move_onto_another_model_of_the_same_arm() {
    // Kinova's inertias are written in the URDF's link frames; the scenarios use the DH table.
    for (dh, urdf, file) in [
        (
            "jaco2_j2n6s300.toml",
            "jaco2_j2n6s300.urdf",
            "dynamics/jaco2_j2n6s300.toml",
        ),
        ("lwr4plus.urdf", "lwr4plus.toml", "dynamics/lwr4plus.toml"),
    ] {
        let (a, b) = (model(dh), model(urdf));
        let path = root().join("models").join(file);
        let on_a = load_dynamics(&path, &a).unwrap();
        let on_b = load_dynamics(&path, &b).unwrap();
        for k in 0..20 {
            let q: Vec<f64> = (0..a.dof())
                .map(|i| {
                    let r = a.joints()[i].range;
                    let t = ((k * 7 + i * 3) % 11) as f64 / 11.0;
                    if r.lower.is_finite() {
                        r.lower + (r.upper - r.lower) * (0.05 + 0.9 * t)
                    } else {
                        -3.0 + 6.0 * t
                    }
                })
                .collect();
            let (ca, cb) = (centre_of_mass(&a, &on_a, &q), centre_of_mass(&b, &on_b, &q));
            assert!((ca - cb).norm() < 1e-12, "{file} at {q:?}: {ca} vs {cb}");
            // Each link's inertia about its centre, seen in the base frame, agrees as well.
            let (mut da, mut db) = (KinematicsData::new(&a), KinematicsData::new(&b));
            da.update(&a, &q).unwrap();
            db.update(&b, &q).unwrap();
            for i in 0..a.dof() {
                let ra = da.joint_frames()[i].rotation.matrix();
                let rb = db.joint_frames()[i].rotation.matrix();
                let ia = ra * on_a.links[i].inertia_kg_m2 * ra.transpose();
                let ib = rb * on_b.links[i].inertia_kg_m2 * rb.transpose();
                assert!((ia - ib).abs().max() < 1e-15, "{file} link {}", i + 1);
            }
        }
    }
}

#[test]
fn the_shipped_arms_weigh_what_their_sources_say() {
    let jaco = load_dynamics(
        &root().join("models/dynamics/jaco2_j2n6s300.toml"),
        &model("jaco2_j2n6s300.toml"),
    )
    .unwrap();
    let lwr = load_dynamics(
        &root().join("models/dynamics/lwr4plus.toml"),
        &model("lwr4plus.toml"),
    )
    .unwrap();
    let mass = |d: &ArmDynamics| d.links.iter().map(|l| l.mass_kg).sum::<f64>();
    // Kinova: 0.7477 + 0.99 + 0.6763 + 2·0.426367 + 0.99 (no fingers); Gaz et al.: 17.5 kg.
    assert!((mass(&jaco) - 4.256734).abs() < 1e-12, "{}", mass(&jaco));
    assert!((mass(&lwr) - 17.5).abs() < 1e-12, "{}", mass(&lwr));
    assert_eq!(
        jaco.links
            .iter()
            .map(|l| l.max_torque_nm)
            .collect::<Vec<_>>(),
        [40.0, 80.0, 40.0, 20.0, 20.0, 20.0]
    );
}

#[test]
fn a_bad_dynamics_file_names_its_key() {
    let dir = std::env::temp_dir().join(format!("dualarm-dynamics-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = std::fs::read_to_string(root().join("models/dynamics/jaco2_j2n6s300.toml"))
        .unwrap()
        .replace(
            "model = \"../jaco2_j2n6s300.urdf\"",
            &format!(
                "model = {:?}",
                root()
                    .join("models/jaco2_j2n6s300.urdf")
                    .display()
                    .to_string()
            ),
        );
    let arm = model("jaco2_j2n6s300.toml");
    let cases = [
        (
            good.replacen("mass_kg = 0.99", "mass_kg = -0.99", 1),
            "links[1].mass_kg",
        ),
        (
            good.replacen(
                "ixx = 0.01050225, iyy = 0.000792, izz = 0.01050225",
                "ixx = 0.001, iyy = 0.000792, izz = 0.01050225",
                1,
            ),
            "links[1].inertia",
        ),
        (good.replacen("mass_kg", "mas_kg", 1), "links[0]"),
        (
            good.replacen("max_torque_nm = 40.0", "max_torque_nm = 0.0", 1),
            "links[0].max_torque_nm",
        ),
    ];
    for (text, key) in cases {
        let path = dir.join("arm_dynamics.toml");
        std::fs::write(&path, text).unwrap();
        let e = load_dynamics(&path, &arm).unwrap_err();
        assert!(e.key.starts_with(key), "expected {key}, got {e}");
    }
    // The LWR's parameters on the Jaco: not the same arm.
    let e = load_dynamics(&root().join("models/dynamics/lwr4plus.toml"), &arm).unwrap_err();
    assert!(e.to_string().contains("6 joints"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

fn mujoco_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios/mujoco"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

/// serde loses the key path inside the internally tagged `[robot]` table (its content is buffered
/// to read the tag first), so the message names `robot`, the misspelled key, the valid ones and the
/// line.
#[test]
fn a_misspelled_key_of_the_physics_table_is_named() {
    let path = root().join("scenarios/mujoco/caseA.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    for (from, to, key) in [
        (
            "servo_frequency_rad_s = 20.0",
            "servo_frequncy_rad_s = 20.0",
            "servo_frequency_rad_s",
        ),
        ("mass_kg = 0.5", "mass = 0.5", "mass_kg"),
        (
            "physics_period_s = 0.001",
            "physics_step_s = 0.001",
            "physics_period_s",
        ),
    ] {
        let e = Scenario::parse(&text.replace(from, to), &path)
            .unwrap_err()
            .to_string();
        let misspelled = to.split(' ').next().unwrap();
        assert!(
            e.contains(": robot")
                && e.contains(misspelled)
                && e.contains(key)
                && e.contains("(line "),
            "{e}"
        );
    }
}

#[cfg(not(feature = "mujoco"))]
#[test]
fn without_the_feature_a_physics_scenario_names_robot_model_and_how_to_enable_it() {
    let files = mujoco_files();
    assert_eq!(files.len(), 8, "{files:?}");
    for file in files {
        let e = Scenario::load(&file).unwrap_err();
        assert_eq!(e.key(), Some("robot.model"), "{e}");
        let message = e.to_string();
        assert!(
            message.contains(file.to_str().unwrap())
                && message.contains("--features mujoco")
                && message.contains("scripts/mujoco.sh"),
            "{message}"
        );
    }
}

#[cfg(feature = "mujoco")]
#[test]
fn with_the_feature_every_physics_scenario_loads() {
    for file in mujoco_files() {
        let s = Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.response.name(), "mujoco");
        assert_eq!(s.period_s, 0.01, "{}: the paper's 100 Hz", s.name);
    }
}
