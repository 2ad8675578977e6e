//! `dualarm kinematics` and `dualarm relative`, run as a user runs them: output shapes, exit codes
//! and messages.

use std::path::PathBuf;
use std::process::{Command, Output};

fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models")
}

fn model(file: &str) -> String {
    models().join(file).to_string_lossy().into_owned()
}

fn dualarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dualarm"))
        .args(args)
        .output()
        .expect("run dualarm")
}

fn json(output: &Output) -> serde_json::Value {
    assert!(
        output.status.success(),
        "exit {:?}: {}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("stdout is one JSON object")
}

fn fails_with(output: &Output, needles: &[&str]) {
    assert!(!output.status.success(), "expected failure, got success");
    let stderr = String::from_utf8_lossy(&output.stderr);
    for needle in needles {
        assert!(stderr.contains(needle), "stderr lacks {needle:?}: {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(output.stdout.is_empty(), "nothing on stdout on failure");
}

fn shape(value: &serde_json::Value, rows: usize, cols: usize) {
    let rows_v = value.as_array().expect("array of rows");
    assert_eq!(rows_v.len(), rows);
    for row in rows_v {
        let row = row.as_array().expect("row");
        assert_eq!(row.len(), cols);
        assert!(row.iter().all(|v| v.as_f64().is_some_and(f64::is_finite)));
    }
}

#[test]
fn kinematics_prints_pose_and_jacobian_for_dh_and_urdf() {
    for (file, q) in [
        ("lwr4plus.toml", "0.1,-0.5,0.3,1.2,-0.4,0.7,0.2"),
        ("lwr4plus.urdf", "0.1,-0.5,0.3,1.2,-0.4,0.7,0.2"),
        ("jaco2_j2n6s300.urdf", "-2.86,3.43,0.42,1.48,1.83,-2.03"),
        ("planar3r.toml", "-0.5,1.2,0"),
    ] {
        let n = q.split(',').count();
        let out = json(&dualarm(&["kinematics", "--model", &model(file), "--q", q]));
        let position = out["position"].as_array().unwrap();
        assert_eq!(position.len(), 3);
        shape(&out["rotation"], 3, 3);
        shape(&out["jacobian"], 6, n);
    }
}

#[test]
fn dh_and_urdf_agree_through_the_cli() {
    let q = "0.1,-0.5,0.3,1.2,-0.4,0.7,0.2";
    let a = json(&dualarm(&[
        "kinematics",
        "--model",
        &model("lwr4plus.toml"),
        "--q",
        q,
    ]));
    let b = json(&dualarm(&[
        "kinematics",
        "--model",
        &model("lwr4plus.urdf"),
        "--q",
        q,
    ]));
    for key in ["position", "rotation", "jacobian"] {
        let flat = |v: &serde_json::Value| -> Vec<f64> {
            let mut out = Vec::new();
            fn walk(v: &serde_json::Value, out: &mut Vec<f64>) {
                match v {
                    serde_json::Value::Array(a) => a.iter().for_each(|x| walk(x, out)),
                    x => out.push(x.as_f64().unwrap()),
                }
            }
            walk(v, &mut out);
            out
        };
        let (x, y) = (flat(&a[key]), flat(&b[key]));
        assert_eq!(x.len(), y.len());
        for (u, v) in x.iter().zip(&y) {
            assert!((u - v).abs() < 1e-9, "{key}: {u} vs {v}");
        }
    }
}

#[test]
fn negative_values_work_as_typed_and_with_equals() {
    let out = dualarm(&[
        "kinematics",
        "--model",
        &model("planar3r.toml"),
        "--q",
        "-0.5,-1.2,-0",
    ]);
    json(&out);
    let out = dualarm(&[
        "kinematics",
        "--model",
        &model("planar3r.toml"),
        "--q=-0.5,1.2,0",
    ]);
    json(&out);
}

#[test]
fn urdf_link_selection_and_its_errors() {
    let file = model("lwr4plus.urdf");
    let out = json(&dualarm(&[
        "kinematics",
        "--model",
        &file,
        "--base-link",
        "lwr_base",
        "--tip-link",
        "lwr_link_4",
        "--q",
        "0.1,0.2,0.3,0.4",
    ]));
    shape(&out["jacobian"], 6, 4);
    let out = dualarm(&[
        "kinematics",
        "--model",
        &file,
        "--tip-link",
        "no_such_link",
        "--q",
        "0",
    ]);
    fails_with(&out, &["no_such_link", "lwr_base", "lwr_flange"]);
}

#[test]
fn bad_inputs_exit_non_zero_naming_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    // Missing file.
    fails_with(
        &dualarm(&["kinematics", "--model", "/nonexistent/arm.toml", "--q", "0"]),
        &["/nonexistent/arm.toml"],
    );
    // Malformed TOML: the key is named.
    let bad_toml = write(
        "bad.toml",
        "name = \"x\"\nconvention = \"standard\"\n[[joints]]\na = 1.0\nalpha = \"ninety\"\nd = 0.0\ntheta = 0.0\n",
    );
    fails_with(
        &dualarm(&["kinematics", "--model", &bad_toml, "--q", "0"]),
        &["bad.toml", "joints[0].alpha"],
    );
    // Misspelled key.
    let typo = write(
        "typo.toml",
        "name = \"x\"\nconvention = \"standard\"\n[[joints]]\na = 1.0\nalpah = 0.0\nalpha = 0.0\nd = 0.0\ntheta = 0.0\n",
    );
    fails_with(
        &dualarm(&["kinematics", "--model", &typo, "--q", "0"]),
        &["alpah"],
    );
    // Malformed URDF.
    let bad_urdf = write("bad.urdf", "<robot name=\"r\"><link name=\"a\"/><joint name=\"j\" type=\"revolute\"><parent link=\"a\"/></robot>");
    fails_with(
        &dualarm(&["kinematics", "--model", &bad_urdf, "--q", "0"]),
        &["bad.urdf"],
    );
    // No movable joint.
    let fixed = write(
        "fixed.urdf",
        "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint></robot>",
    );
    fails_with(
        &dualarm(&["kinematics", "--model", &fixed, "--q", ""]),
        &["no movable joint"],
    );
    // Wrong number of joint values.
    fails_with(
        &dualarm(&[
            "kinematics",
            "--model",
            &model("planar3r.toml"),
            "--q",
            "0,0",
        ]),
        &["3 joints", "2 values"],
    );
    // Non-finite and non-numeric values.
    fails_with(
        &dualarm(&[
            "kinematics",
            "--model",
            &model("planar3r.toml"),
            "--q",
            "0,nan,0",
        ]),
        &["not finite"],
    );
    fails_with(
        &dualarm(&[
            "kinematics",
            "--model",
            &model("planar3r.toml"),
            "--q",
            "0,x,0",
        ]),
        &["'x'", "not a number"],
    );
    // Unknown format.
    let other = write("arm.json", "{}");
    fails_with(
        &dualarm(&["kinematics", "--model", &other, "--q", "0"]),
        &["extension"],
    );
}

#[test]
fn relative_prints_pose_and_relative_jacobian() {
    let out = json(&dualarm(&[
        "relative",
        "--model-a",
        &model("jaco2_j2n6s300.toml"),
        "--model-b",
        &model("lwr4plus.urdf"),
        "--base-b",
        "1.48,0,0,0,0,3.141592653589793",
        "--qa",
        "-2.8633,3.4293,0.4192,1.4803,1.8250,-2.0283",
        "--qb",
        "0.49,-0.9738,-0.5587,1.1097,-0.1147,0.4614,0.5572",
    ]));
    shape(&out["rotation"], 3, 3);
    shape(&out["relative_jacobian"], 6, 13);
    // The experiment's start (docs/paper-cases.md): B's flange sits at P_R = (0, 0.5, 0) in the
    // Jaco's hand frame.
    let p: Vec<f64> = out["position"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert!(
        (p[0]).abs() < 2e-3 && (p[1] - 0.5).abs() < 2e-3 && p[2].abs() < 2e-3,
        "{p:?}"
    );
}

#[test]
fn relative_bad_inputs() {
    let planar = model("planar3r.toml");
    fails_with(
        &dualarm(&[
            "relative",
            "--model-a",
            &planar,
            "--model-b",
            &planar,
            "--qa",
            "0,0,0",
            "--qb",
            "0,0",
        ]),
        &["--qb", "3 joints"],
    );
    fails_with(
        &dualarm(&[
            "relative",
            "--model-a",
            &planar,
            "--model-b",
            &planar,
            "--base-a",
            "0,0,0",
            "--qa",
            "0,0,0",
            "--qb",
            "0,0,0",
        ]),
        &["--base-a", "6 values"],
    );
    fails_with(
        &dualarm(&[
            "relative",
            "--model-a",
            &planar,
            "--model-b",
            &planar,
            "--base-b",
            "0,0,0,0,0,inf",
            "--qa",
            "0,0,0",
            "--qb",
            "0,0,0",
        ]),
        &["--base-b", "not finite"],
    );
}

/// A regression: results that are not finite were printed as `null`, with exit 0; then joint
/// values and base poses of any finite size were taken (1e308 overflowed, 1e20 gave meaningless
/// poses). They are held to a scenario file's ranges (|q| ≤ 1000, |xyz| ≤ 1000 m, |rpy| ≤ 1000
/// rad); a value beyond its joint's model range is computed, with a note.
#[test]
fn overflowing_results_are_errors_not_null() {
    let dir = tempfile::tempdir().unwrap();
    let joint = "[[joints]]\ntype = \"prismatic\"\na = 0.0\nalpha = 0.0\nd = 0.0\ntheta = 0.0\n";
    let prismatic = dir.path().join("prismatic.toml");
    std::fs::write(
        &prismatic,
        format!("name = \"p\"\nconvention = \"standard\"\n{joint}{joint}"),
    )
    .unwrap();
    let prismatic = prismatic.to_string_lossy().into_owned();
    fails_with(
        &dualarm(&["kinematics", "--model", &prismatic, "--q", "1e308,1e308"]),
        &[
            "--q: value 1 (joint 'joint1')",
            "[-1000, 1000] rad or m",
            "1e308",
        ],
    );
    fails_with(
        &dualarm(&["kinematics", "--model", &prismatic, "--q", "0,1e20"]),
        &["--q: value 2 (joint 'joint2')", "1e20"],
    );
    // Beyond the LWR 4+'s range of A1 (±2.967 rad): computed, with a note naming the joint.
    let lwr = dualarm(&[
        "kinematics",
        "--model",
        &model("lwr4plus.toml"),
        "--q",
        "3.5,0,0,0,0,0,0",
    ]);
    json(&lwr);
    let note = String::from_utf8_lossy(&lwr.stderr);
    assert!(
        note.contains("note: --q: value 1 = 3.5 lies outside the range") && note.contains("'a1'"),
        "{note}"
    );
    // Finite joint values of sane size still work.
    json(&dualarm(&[
        "kinematics",
        "--model",
        &prismatic,
        "--q",
        "1,2",
    ]));

    let long_link = dir.path().join("long.toml");
    std::fs::write(
        &long_link,
        "name = \"l\"\nconvention = \"standard\"\n[[joints]]\na = 1e308\nalpha = 0.0\nd = 0.0\ntheta = 0.0\n",
    )
    .unwrap();
    fails_with(
        &dualarm(&[
            "kinematics",
            "--model",
            &long_link.to_string_lossy(),
            "--q",
            "0",
        ]),
        &[
            "long.toml",
            "joints[0].a",
            "[-1000, 1000] m",
            "1e308",
            "line 4",
        ],
    );

    let far = dir.path().join("far.urdf");
    std::fs::write(
        &far,
        r#"<robot name="f"><link name="a"/><link name="b"/>
        <joint name="j" type="continuous"><parent link="a"/><child link="b"/>
        <origin xyz="1e308 0 0"/></joint></robot>"#,
    )
    .unwrap();
    fails_with(
        &dualarm(&["kinematics", "--model", &far.to_string_lossy(), "--q", "0"]),
        &[
            "far.urdf",
            "<joint name=\"j\">",
            "<origin xyz=\"1e308 0 0\">",
        ],
    );

    let planar = model("planar3r.toml");
    fails_with(
        &dualarm(&[
            "relative",
            "--model-a",
            &planar,
            "--model-b",
            &planar,
            "--qa",
            "0,0,0",
            "--qb",
            "0,0,0",
            "--base-a",
            "1e308,0,0,0,0,0",
            "--base-b",
            "-1e308,0,0,0,0,0",
        ]),
        &["--base-a: x (value 1)", "[-1000, 1000] m", "1e308"],
    );
    fails_with(
        &dualarm(&[
            "relative",
            "--model-a",
            &planar,
            "--model-b",
            &planar,
            "--qa",
            "0,0,0",
            "--qb",
            "0,0,0",
            "--base-b",
            "0,0,0,0,0,2000",
        ]),
        &["--base-b: yaw (value 6)", "[-1000, 1000] rad", "2000"],
    );
}

/// `dualarm model` on every shipped model: one line per joint (its name, kind, range and speed
/// limit as the model gives them), the tool at q = 0 as `kinematics` computes it, and a reach that
/// no configuration exceeds (checked at 30 seeded configurations inside the ranges).
#[test]
fn model_lists_the_joints_the_tool_at_zero_and_a_reach_no_configuration_exceeds() {
    for file in [
        "lwr4plus.urdf",
        "lwr4plus.toml",
        "jaco2_j2n6s300.toml",
        "jaco2_j2n6s300.urdf",
        "planar3r.toml",
    ] {
        let o = dualarm(&["model", "--model", &model(file)]);
        assert!(
            o.status.success(),
            "{file}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        let chain = dualarm::model::load_model(
            &models().join(file),
            &dualarm::model::ChainSelection::default(),
        )
        .unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert!(
            lines[0].ends_with(&format!("{} joints, base to tool:", chain.dof())),
            "{text}"
        );
        for (i, joint) in chain.joints().iter().enumerate() {
            let line = lines[2 + i];
            assert!(
                line.trim_start()
                    .starts_with(&format!("{}  {}", i + 1, joint.name)),
                "{line}"
            );
            assert!(
                line.contains(if joint.range.lower.is_finite() {
                    "] rad"
                } else {
                    "unbounded"
                }),
                "{line}"
            );
            assert_eq!(
                line.contains("rad/s"),
                joint.max_velocity.is_some(),
                "{line}"
            );
        }
        let number_after = |key: &str| -> Vec<f64> {
            let rest = &text[text.find(key).unwrap() + key.len()..];
            let end = rest.find(']').unwrap();
            rest[..end]
                .split(',')
                .map(|v| v.trim().parse().unwrap())
                .collect()
        };
        let zeros = vec!["0"; chain.dof()].join(",");
        let k = json(&dualarm(&[
            "kinematics",
            "--model",
            &model(file),
            "--q",
            &zeros,
        ]));
        for (shown, computed) in number_after("xyz [")
            .iter()
            .zip(k["position"].as_array().unwrap())
        {
            let computed = computed.as_f64().unwrap();
            assert!(
                (shown - computed).abs() <= 1e-5 * (1.0 + computed.abs()),
                "{file}: {shown} vs {computed}"
            );
        }
        let reach_text = &text[text.find("within ").unwrap() + 7..];
        let reach: f64 = reach_text[..reach_text.find(' ').unwrap()].parse().unwrap();
        let mut rng = dualarm::random::Rng::new(7);
        let mut data = dualarm::kinematics::KinematicsData::new(&chain);
        for _ in 0..30 {
            let q: Vec<f64> = chain
                .ranges()
                .map(|r| rng.range(r.lower.max(-3.1), r.upper.min(3.1)))
                .collect();
            data.update(&chain, &q).unwrap();
            let distance = data.base_from_tool().translation.vector.norm();
            assert!(
                distance <= reach * (1.0 + 1e-5),
                "{file}: {distance} m beyond the reach {reach} m"
            );
        }
    }
    // A model that cannot be read: the file named, a non-zero exit, nothing on stdout.
    fails_with(
        &dualarm(&["model", "--model", "/nonexistent/arm.urdf"]),
        &["/nonexistent/arm.urdf"],
    );
    fails_with(
        &dualarm(&[
            "model",
            "--model",
            &model("lwr4plus.urdf"),
            "--tip-link",
            "nope",
        ]),
        &["unknown link 'nope'"],
    );
}
