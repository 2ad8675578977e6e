//! `dualarm check`: a scenario validated as `run` would, nothing written, what it would run printed.

use std::path::Path;

use crate::run_cli::{dualarm, small_scenario, stderr, CLAIM};

fn stdout(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn repository() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn check_prints_the_arms_the_stack_and_the_claims_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let extra = format!(
        "{CLAIM}\n[controller]\nhard_bounds = true\n[[tasks]]\ntype = \"posture\"\nname = \"posture_b\"\nlevel = 3\narm = \"b\"\njoints = [2]\n"
    );
    std::fs::write(dir.path().join("s.toml"), small_scenario(&extra)).unwrap();
    let o = dualarm(&["check", "s.toml"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for line in [
        "s.toml: valid",
        "run small: 1 s at Δt = 0.01 s (100 periods), ideal robots",
        "arms (6 joints, stacked in this order):",
        "  a: planar3r, 3 joints, q[0..3], master, starts at [0.3, 1.2, -0.6]",
        "  b: planar3r, 3 joints, q[3..6], starts at [0.4, -1, 0.3]",
        "  level 1: relative_b (b's tool in a's tool frame), 3 rows [x, y, rz]",
        "  level 2: tool_a (a's tool in the world), 3 rows [x, y, rz]",
        "  level 3: posture_b (posture of b.2), 1 row",
        "  a.2: [-1.7, 3.14], thresholds [-1.5, 2.94], gain 20",
        "hard bounds: on, 6 joints, speed bound 10 rad/s, 0 with an acceleration bound",
        "claims (1, checked by `dualarm reproduce`): small_relative_pose_kept",
    ] {
        assert!(text.contains(line), "no {line:?} in:\n{text}");
    }
    let mut names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    assert_eq!(names, ["s.toml"]);
}

#[test]
fn check_of_a_bad_file_names_the_file_the_key_and_the_line_and_fails() {
    let dir = tempfile::tempdir().unwrap();
    let text = small_scenario("").replace("gain = 20.0", "gain = -20.0");
    std::fs::write(dir.path().join("bad.toml"), text).unwrap();
    let o = dualarm(&["check", "bad.toml"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    let message = stderr(&o);
    assert!(
        message.contains("bad.toml") && message.contains("gain"),
        "{message}"
    );
    assert!(message.contains("line "), "{message}");
    assert!(stdout(&o).is_empty());
}

#[test]
fn every_shipped_scenario_checks_as_valid() {
    // The physics scenarios need the cargo feature `mujoco`; without it they are refused by name.
    for folder in ["paper", "stack"] {
        let dir = repository().join("scenarios").join(folder);
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().is_some_and(|e| e == "toml") {
                let o = dualarm(&["check", path.to_str().unwrap()], &repository());
                assert!(o.status.success(), "{}: {}", path.display(), stderr(&o));
                assert!(stdout(&o).contains(": valid\n"), "{}", path.display());
            }
        }
    }
}

#[test]
fn check_numbers_the_levels_as_the_file_does_without_relative_tasks() {
    let dir = tempfile::tempdir().unwrap();
    let text = small_scenario("[controller]\ncoordination = \"independent\"\n");
    std::fs::write(dir.path().join("s.toml"), text).unwrap();
    let o = dualarm(&["check", "s.toml"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(!text.contains("level 1:"), "{text}");
    assert!(
        text.contains("  level 2: tool_a (a's tool in the world)"),
        "{text}"
    );
}
