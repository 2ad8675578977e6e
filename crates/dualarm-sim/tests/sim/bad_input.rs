//! Bad scenario input never gives a silent wrong result, an endless run or an error that
//! loses its key. One regression test per defect found, named after it.

use std::path::Path;

use dualarm::controller::StepOutcome;
use dualarm_sim::scenario::ranges;
use dualarm_sim::scenario::{LoadOptions, RobotResponse, Scenario, ScenarioError};
use dualarm_sim::sim::{no_progress, run_summary, SimError, Simulation};

use crate::scenario_files::{assert_names, base, error_of, root};

/// The line (from 1) of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle} in {text}"));
    text[..at].matches('\n').count() + 1
}

fn circle(text: &str, fields: &str) -> String {
    text.replace(
        "type = \"line\"\nvelocity = [0.01, 0.0]\nduration_s = 0.5",
        &format!("type = \"circle\"\n{fields}"),
    )
}

fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::parse(text, Path::new("bad.toml"))
}

// Defect 1: non-finite outputs printed as `null`.

#[test]
fn values_that_made_summary_fields_null_are_refused_by_name() {
    let text = circle(
        &base(),
        "radius_m = 1e300\nnormal = [0.0, 0.0, 1.0]\ncentre_direction = [1.0, 0.0, 0.0]\nperiod_s = 1.0",
    );
    let line = format!("line {}", line_of(&text, "radius_m"));
    assert_names(
        &text,
        "task.segments[0].radius_m",
        &["(0, 1000] m", "1e300", &line],
    );
    let text = base().replace("[relative]\n", "[relative]\ngain = 1e308\n");
    let line = format!("line {}", line_of(&text, "gain = 1e308"));
    assert_names(&text, "relative.gain", &["[0, 100] 1/s", "1e308", &line]);
}

#[test]
fn a_summary_with_a_non_finite_number_names_it() {
    let scenario = parse(&base()).unwrap();
    let mut summary = run_summary(&scenario).unwrap();
    assert_eq!(summary.first_non_finite(), None);
    summary.joint_limits[1].min_margin_rad = f64::NAN;
    assert_eq!(
        summary.first_non_finite().map(|(k, _)| k),
        Some("joint_limits[1].min_margin_rad".to_string())
    );
    summary.max_path_error_m = f64::INFINITY;
    assert_eq!(
        summary.first_non_finite(),
        Some(("max_path_error_m".to_string(), f64::INFINITY))
    );
    // With hard bounds, a bounded joint's figures too.
    let mut summary = run_summary(&scenario).unwrap();
    assert!(summary.hard_bounds && summary.bounded_joints.len() == 6);
    assert_eq!(summary.first_non_finite(), None);
    summary.bounded_joints[4].max_speed = f64::NAN;
    assert_eq!(
        summary.first_non_finite().map(|(k, _)| k),
        Some("bounded_joints[4].max_speed".to_string())
    );
}

// Defect 2: endless or absurd runs accepted.

#[test]
fn endless_durations_and_periods_are_refused() {
    for (from, to, key, words) in [
        (
            "duration_s = 1.0",
            "duration_s = 1e308",
            "duration_s",
            "(0, 1e6] s",
        ),
        (
            "duration_s = 1.0",
            "duration_s = inf",
            "duration_s",
            "(0, 1e6] s",
        ),
        (
            "duration_s = 1.0",
            "duration_s = 1e9",
            "duration_s",
            "(0, 1e6] s",
        ),
        (
            "period_s = 0.01",
            "period_s = 1e-320",
            "period_s",
            "[1e-6, 1] s",
        ),
        (
            "period_s = 0.01",
            "period_s = nan",
            "period_s",
            "[1e-6, 1] s",
        ),
        (
            "period_s = 0.01",
            "period_s = 5e-324",
            "period_s",
            "[1e-6, 1] s",
        ),
    ] {
        let text = base().replace(from, to);
        assert_names(
            &text,
            key,
            &[words, &format!("line {}", line_of(&text, to))],
        );
    }
}

#[test]
fn a_duration_that_is_no_whole_number_of_periods_is_refused_at_any_step_count() {
    // 1000.0015 s at 1 ms was accepted and ran as 1000.002 s; so was anything from 500 000 steps.
    let at_1_khz = |duration: &str| {
        base()
            .replace("period_s = 0.01", "period_s = 0.001")
            .replace("duration_s = 1.0", &format!("duration_s = {duration}"))
    };
    let lenient = LoadOptions {
        max_steps: 10_000_000,
    };
    for duration in ["1000.0015", "500.0005", "2000.0001", "0.0015"] {
        let e = Scenario::parse_with(&at_1_khz(duration), Path::new("bad.toml"), &lenient)
            .expect_err(duration);
        assert_eq!(e.key(), Some("duration_s"), "{e}");
        assert!(e.to_string().contains("whole number"), "{e}");
    }
    let s = Scenario::parse_with(&at_1_khz("1000.001"), Path::new("ok.toml"), &lenient).unwrap();
    assert_eq!(s.steps, 1_000_001);
}

#[test]
fn runs_above_the_step_limit_are_refused_unless_allowed() {
    let text = base()
        .replace("period_s = 0.01", "period_s = 0.001")
        .replace("duration_s = 1.0", "duration_s = 2000.0");
    assert_names(
        &text,
        "duration_s",
        &["2000000 steps", "limit of 1000000", "--max-steps"],
    );
    let allowed = LoadOptions {
        max_steps: 2_000_000,
    };
    let s = Scenario::parse_with(&text, Path::new("ok.toml"), &allowed).unwrap();
    assert_eq!(s.steps, 2_000_000);
    assert_eq!(LoadOptions::default().max_steps, ranges::DEFAULT_MAX_STEPS);
}

// Defect 3: failed steps hidden.

#[test]
fn failed_steps_are_counted_named_and_the_summary_stays_finite() {
    // No file can make every step fail any more; a scenario spoiled after validation can: the
    // sensors of arm A report infinite noise, so the controller refuses every step (the true
    // state, and the errors measured on it, stay finite: the command is zero).
    let text = base().replace(
        "model = \"ideal\"",
        "model = \"hardware\"\n[robot.a]\nnoise_std = 0.001",
    );
    let mut scenario = parse(&text).unwrap();
    let RobotResponse::Hardware(hardware) = &mut scenario.response else {
        panic!("hardware")
    };
    hardware.arms[0].noise_std = f64::INFINITY;
    let mut sim = Simulation::new(&scenario).unwrap();
    let summary = sim.run::<std::io::Sink>(None, &mut no_progress).unwrap();
    assert_eq!(summary.failed_steps, summary.steps);
    let first = sim.first_failed_step().unwrap();
    assert_eq!((first.index, first.time_s), (0, 0.0));
    assert_eq!(first.outcome, StepOutcome::NonFiniteInput);
    // Its smallest singular value over no successful step was +∞, written as `null`.
    assert_eq!(summary.first_non_finite(), None, "{summary:?}");
    assert_eq!(summary.min_relative_singular_value, 0.0);
}

#[test]
fn a_diverging_run_stops_with_an_error_naming_the_joint() {
    // A joint-limit gain of 1e308 drove q_A3 to -4.8e285 rad over 91 525 failed steps.
    let text = base().replacen("gain = 20.0", "gain = 1e308", 1);
    assert_names(&text, "arms.a.joint_limits[0].gain", &["[0, 100] 1/s"]);
    // Past validation, the simulator stops the run at the first absurd value.
    let mut scenario = parse(&base()).unwrap();
    scenario.controller.joint_limits[1].as_mut().unwrap().gain = 1e6;
    scenario.initial_joints[1] = 3.0; // beyond the upper threshold 2.94: repelled at once
                                      // The controller's default speed bound (10 rad/s) would keep the command bounded: lift it, so
                                      // that only the simulator's own bound stops the run.
    scenario.controller.max_joint_speed = 1e12;
    // Hard bounds (on by default) would keep the command bounded too.
    scenario.controller.bounds = None;
    match run_summary(&scenario) {
        Err(e @ SimError::Diverged { .. }) => {
            let message = e.to_string();
            assert!(
                message.contains("diverged at step") && message.contains("q_A"),
                "{message}"
            );
        }
        other => panic!("expected a divergence, got {other:?}"),
    }
}

// Defect 4: overflowing norms.

#[test]
fn huge_or_tiny_circle_vectors_keep_their_direction() {
    // `normal = [0, 0, 1e300]` became the zero vector (a back-and-forth line), and
    // `centre_direction = [1e300, 0, 0]` made every step fail.
    let make = |normal: &str, direction: &str| {
        let text = circle(
            &base(),
            &format!(
                "radius_m = 0.04\nnormal = {normal}\ncentre_direction = {direction}\nperiod_s = 0.5"
            ),
        );
        parse(&text).unwrap_or_else(|e| panic!("{normal} {direction}: {e}"))
    };
    let reference = make("[0.0, 0.0, 1.0]", "[1.0, 0.0, 0.0]");
    for (normal, direction) in [
        ("[0.0, 0.0, 1e300]", "[1.0, 0.0, 0.0]"),
        ("[0.0, 0.0, 1.0]", "[1e300, 0.0, 0.0]"),
        ("[0.0, 0.0, 5e-324]", "[5e-324, 0.0, 0.0]"),
        ("[0.0, 0.0, 1.7e308]", "[1e-300, 0.0, 0.0]"),
    ] {
        let s = make(normal, direction);
        let (a, b) = (&s.references.master, &reference.references.master);
        let (mut ca, mut cb) = (0, 0);
        for k in 0..=100 {
            let t = k as f64 * 0.005;
            let (pa, pb) = (a.sample(t, &mut ca), b.sample(t, &mut cb));
            let d = (pa.pose.translation.vector - pb.pose.translation.vector).norm();
            assert!(d < 1e-12, "{normal} {direction} at {t} s: {d}");
        }
        let summary = run_summary(&s).unwrap();
        assert_eq!(summary.failed_steps, 0, "{normal} {direction}");
    }
    let text = circle(
        &base(),
        "radius_m = 0.04\nnormal = [0.0, 0.0, 0.0]\ncentre_direction = [1.0, 0.0, 0.0]\nperiod_s = 0.5",
    );
    assert_names(&text, "task.segments[0].normal", &["zero"]);
}

// Defect 5: errors lose the key inside tagged tables.

#[test]
fn errors_inside_tagged_tables_name_the_key_and_its_line() {
    let hardware = base().replace(
        "model = \"ideal\"",
        "model = \"hardware\"\nseed = 1\n[robot.a]\ntime_constant_s = 0.01\ndelay_periods = 1",
    );
    let claim = |body: &str| {
        format!(
            "{}\n[[expect]]\nid = \"c\"\npaper = \"p\"\n{body}\n",
            base()
        )
    };
    let cases = [
        (
            base().replace("duration_s = 0.5", "duration_s = \"20 s\""),
            "task.segments[0].duration_s",
            "\"20 s\"",
        ),
        (
            base().replace("type = \"line\"", "type = \"spiral\""),
            "task.segments[0].type",
            "spiral",
        ),
        (
            base().replace("duration_s = 0.5", "duration_s = 0.5\nradius_m = 1.0"),
            "task.segments[0].radius_m",
            "radius_m",
        ),
        (
            hardware.replace("time_constant_s = 0.01", "time_constant_s = \"fast\""),
            "robot.a.time_constant_s",
            "\"fast\"",
        ),
        (
            hardware.replace("delay_periods = 1", "delay_period = 1"),
            "robot.a.delay_period",
            "delay_period",
        ),
        (
            hardware.replace("seed = 1", "seed = -1"),
            "robot.seed",
            "seed = -1",
        ),
        (
            base().replace(
                "[controller]\n",
                "[controller]\ninverse = { method = \"damped\", threshold = \"x\" }\n",
            ),
            "controller.inverse.threshold",
            "threshold = \"x\"",
        ),
        (
            base().replace(
                "[controller]\n",
                "[controller.inverse]\nmethod = \"exact\"\nthreshold = 0.1\n[controller]\n",
            ),
            "controller.inverse.threshold",
            "threshold = 0.1",
        ),
        (
            claim("check = \"metric\"\nmetric = \"max_path_error_m\"\nmax = \"small\""),
            "expect[0].max",
            "max = \"small\"",
        ),
        (
            claim("check = \"guess\"\nmetric = \"max_path_error_m\""),
            "expect[0].check",
            "check = \"guess\"",
        ),
    ];
    for (text, key, at) in cases {
        let line = format!("line {}", line_of(&text, at));
        assert_names(&text, key, &[&line]);
    }
    // A missing tag names the table, at its header.
    let text = base().replace("type = \"line\"\n", "");
    let line = format!("line {}", line_of(&text, "[[task.segments]]"));
    assert_names(&text, "task.segments[0]", &["missing field `type`", &line]);
}

#[test]
fn duplicate_key_names_its_path_and_line() {
    // It said `(document): duplicate key`.
    let cases = [
        (
            base().replace("period_s = 0.01", "period_s = 0.01\nduration_s = 2.0"),
            "duration_s",
            "duration_s = 2.0",
        ),
        (
            base().replace("band = 0.2", "band = 0.2\nband = 0.3"),
            "arms.a.joint_limits[0].band",
            "band = 0.3",
        ),
        (
            base().replace("duration_s = 0.5", "duration_s = 0.5\nduration_s = 0.6"),
            "task.segments[0].duration_s",
            "duration_s = 0.6",
        ),
        (
            format!("{}\n[robot]\nmodel = \"ideal\"\n", base()),
            "robot",
            "\n[robot]\nmodel = \"ideal\"\n\n",
        ),
        (
            base().replace(
                "rpy = [0.0, 0.0, 3.141592653589793] }",
                "rpy = [0.0, 0.0, 3.1], rpy = [0.0, 0.0, 3.2] }",
            ),
            "arms.b.base.rpy",
            "rpy = [0.0, 0.0, 3.1]",
        ),
    ];
    for (text, key, at) in cases {
        let mut line = line_of(&text, at);
        if at.starts_with('\n') {
            // The second `[robot]` header: after the newline and the blank line.
            line = text
                .rfind("[robot]")
                .map(|i| text[..i].matches('\n').count() + 1)
                .unwrap();
        }
        assert_names(&text, key, &["duplicate key", &format!("line {line}")]);
    }
}

#[test]
fn value_errors_name_the_line_of_their_key() {
    let text = base().replace(
        "initial_joints = [0.3, 1.2, -0.6]",
        "initial_joints = [\n  0.3,\n  1e9,\n  -0.6]",
    );
    assert_names(
        &text,
        "arms.a.initial_joints[1]",
        &[
            "[-1000, 1000] rad or m",
            &format!("line {}", line_of(&text, "1e9")),
        ],
    );
    let text = base().replace("upper_threshold = 2.94", "upper_threshold = 3.5");
    assert_names(
        &text,
        "arms.b.joint_limits[0].upper_threshold",
        &[&format!("line {}", line_of(&text, "upper_threshold"))],
    );
    // A missing key: the line of its table.
    let text = base().replace("initial_joints = [0.4, -1.0, 0.3]\n", "");
    assert_names(
        &text,
        "arms.b",
        &[&format!("line {}", line_of(&text, "[arms.b]"))],
    );
    let text = base().replacen("planar3r.toml", "no_such_arm.toml", 1);
    let e = error_of(&text);
    assert!(
        e.to_string().contains(&format!(
            "arms.a.model (line {})",
            line_of(&text, "no_such_arm")
        )),
        "{e}"
    );
}

// Defect 6: files without a size bound.

#[test]
fn scenario_files_above_the_size_bound_or_not_regular_are_refused() {
    let dir = std::env::temp_dir().join(format!("dualarm-scenario-size-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let huge = dir.join("huge.toml");
    // A sparse file: 300 MB long, nothing on disk.
    std::fs::File::create(&huge)
        .unwrap()
        .set_len(300 << 20)
        .unwrap();
    for (path, words) in [
        (huge.as_path(), "above the limit of 1048576 bytes"),
        (dir.as_path(), "not a regular file"),
        (Path::new("/dev/zero"), "not a regular file"),
    ] {
        if !path.exists() {
            continue;
        }
        let e = Scenario::load(path).unwrap_err();
        assert!(matches!(e, ScenarioError::Io { .. }), "{e}");
        assert!(e.to_string().contains(words), "{e}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

// The ranges: every one documented, and enforced at its ends.

#[test]
fn every_range_is_documented_in_docs_scenarios_md() {
    let doc = std::fs::read_to_string(root().join("docs/scenarios.md")).unwrap();
    let start = doc.find("## Ranges").expect("a Ranges section");
    let section = &doc[start..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |i| i + 3)];
    let rows: Vec<(String, String)> = section
        .lines()
        .filter(|l| l.starts_with("| `") || l.starts_with("| the "))
        .map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            (cells[1].replace('`', ""), cells[2].replace('`', ""))
        })
        .collect();
    let expected: Vec<(String, String)> = ranges::documented()
        .into_iter()
        .map(|(k, r)| (k.to_string(), r.replace('`', "")))
        .collect();
    assert_eq!(
        rows, expected,
        "docs/scenarios.md's Ranges table differs from the code"
    );
}

#[test]
fn documented_range_ends_are_enforced() {
    let lenient = LoadOptions {
        max_steps: usize::MAX,
    };
    let load = |text: &str| Scenario::parse_with(text, Path::new("bad.toml"), &lenient);
    let with_circle = |field: &str| {
        circle(
            &base(),
            &format!(
                "radius_m = 0.04\nnormal = [0.0, 0.0, 1.0]\ncentre_direction = [1.0, 0.0, 0.0]\nperiod_s = 0.5\n{field}"
            ),
        )
    };
    let hardware = |field: &str| {
        base().replace(
            "model = \"ideal\"",
            &format!("model = \"hardware\"\n[robot.a]\n{field}"),
        )
    };
    // (text inside the range at its end, text just outside, the key)
    let cases: Vec<(String, String, &str)> = vec![
        (
            base().replace("duration_s = 1.0", "duration_s = 1e6"),
            base().replace("duration_s = 1.0", "duration_s = 1.00000001e6"),
            "duration_s",
        ),
        (
            base()
                .replace("period_s = 0.01", "period_s = 1.0")
                .replace("duration_s = 0.5", "duration_s = 1.0")
                .replace("gain = 20.0", "gain = 1.0")
                .replace("[relative]\n", "[relative]\ngain = 1.0\n")
                .replace("[task]\n", "[task]\ngain = 1.0\n"),
            base().replace("period_s = 0.01", "period_s = 1.0000001"),
            "period_s",
        ),
        (
            base().replace("velocity = [0.01, 0.0]", "to = [1000.0, 0.0]"),
            base().replace("velocity = [0.01, 0.0]", "to = [1000.001, 0.0]"),
            "task.segments[0].to[0]",
        ),
        (
            base()
                .replace("velocity = [0.01, 0.0]", "velocity = [1000.0, 0.0]")
                .replace("duration_s = 0.5", "duration_s = 0.01"),
            base().replace("velocity = [0.01, 0.0]", "velocity = [1000.01, 0.0]"),
            "task.segments[0].velocity[0]",
        ),
        (
            base().replace("duration_s = 0.5", "duration_s = 0.01"),
            base().replace("duration_s = 0.5", "duration_s = 0.0099"),
            "task.segments[0].duration_s",
        ),
        (
            base().replace("band = 0.2", "band = 2.4"),
            base().replace("band = 0.2", "band = 2.42"),
            "arms.a.joint_limits[0].band",
        ),
        (
            base().replacen("gain = 20.0", "gain = 100.0", 1),
            base().replacen("gain = 20.0", "gain = 100.001", 1),
            "arms.a.joint_limits[0].gain",
        ),
        (
            base().replace("upper = 3.14", "upper = 1000.0"),
            base().replacen("upper = 3.14", "upper = 1000.5", 1),
            "arms.a.joint_limits[0].upper",
        ),
        (
            with_circle("turns = 1e6"),
            with_circle("turns = 1.0000001e6"),
            "task.segments[0].turns",
        ),
        (
            hardware("noise_std = 1.0"),
            hardware("noise_std = 1.01"),
            "robot.a.noise_std",
        ),
        (
            hardware("delay_periods = 10000"),
            hardware("delay_periods = 10001"),
            "robot.a.delay_periods",
        ),
        (
            hardware("max_joint_velocity = 1000.0"),
            hardware("max_joint_velocity = 0.0"),
            "robot.a.max_joint_velocity",
        ),
        (
            base().replace("[controller]\n", "[controller]\nmax_joint_speed = 1000.0\n"),
            base().replace("[controller]\n", "[controller]\nmax_joint_speed = 1001.0\n"),
            "controller.max_joint_speed",
        ),
        (
            base().replace("[log]", "").replace(
                "[controller]\n",
                "[log]\nevery_steps = 1000000000\n[controller]\n",
            ),
            base().replace("[controller]\n", "[log]\nevery_steps = 0\n[controller]\n"),
            "log.every_steps",
        ),
    ];
    for (inside, outside, key) in cases {
        if let Err(e) = load(&inside) {
            panic!("{key}: the end of the range should be accepted: {e}");
        }
        let e = load(&outside).expect_err(key);
        assert_eq!(e.key(), Some(key), "{e}");
    }
}

// Defect: an arm's key written in `[robot]` itself (or a misspelled `seed`) was read as an arm's
// table and refused with "invalid type: integer `1`, expected struct ArmHardwareFile": the name of
// a Rust type, no word of what the key should be or where it belongs.

#[test]
fn a_non_table_key_of_the_hardware_robot_says_where_arm_keys_go() {
    for (key, value) in [("delay_periods", "1"), ("noise_std", "0.001"), ("sed", "3")] {
        let text = base().replace(
            "model = \"ideal\"",
            &format!("model = \"hardware\"\n{key} = {value}"),
        );
        let line = format!("line {}", line_of(&text, &format!("{key} = {value}")));
        let message = error_of(&text).to_string();
        assert!(!message.contains("ArmHardwareFile"), "{message}");
        assert_names(
            &text,
            &format!("robot.{key}"),
            &["unknown key", "seed", "[robot.NAME]", "[robot.a]", &line],
        );
    }
}

// Defect: an empty `task.components` was refused by the controller's stack check, and its key
// came back as `task` with the line of the `[task]` header, not `task.components` (an empty
// `relative.components` was already named by its key).

#[test]
fn an_empty_master_task_is_named_by_its_components_key() {
    let text = base().replace(
        "[task]\ncomponents = [\"x\", \"y\", \"rz\"]",
        "[task]\ncomponents = []",
    );
    let line = format!("line {}", line_of(&text, "components = []"));
    assert_names(&text, "task.components", &["at least one component", &line]);
}

// Defect: a `[[tasks]]` level was checked against the tasks listed before it, so a valid stack
// written out of level order (a level-4 task before a level-3 one) was refused with
// "3..=3, got 4". Any order is valid; the levels of all the tasks must fill 3..=the deepest.

/// `base()` with posture tasks `(name, level, arm, joint)`, listed in the order given.
fn with_tasks(tasks: &[(&str, i64, &str, usize)]) -> String {
    let mut block = String::new();
    for (name, level, arm, joint) in tasks {
        block.push_str(&format!(
            "[[tasks]]\ntype = \"posture\"\nname = \"{name}\"\nlevel = {level}\narm = \"{arm}\"\njoints = [{joint}]\n\n"
        ));
    }
    base().replace("[controller]", &format!("{block}[controller]"))
}

#[test]
fn tasks_may_be_listed_in_any_level_order() {
    let (p, q, r) = (("p", 3, "a", 1), ("q", 4, "a", 3), ("r", 3, "b", 2));
    let in_order = parse(&with_tasks(&[p, r, q])).unwrap();
    let levels: Vec<(&str, usize)> = in_order
        .tasks
        .iter()
        .map(|t| (t.name.as_str(), t.level))
        .collect();
    assert_eq!(levels, [("p", 2), ("r", 2), ("q", 3)]);
    for order in [[q, p, r], [p, q, r], [q, r, p], [r, q, p]] {
        let mut other = parse(&with_tasks(&order)).unwrap_or_else(|e| panic!("{order:?}: {e}"));
        // The stack (its levels, each with its tasks in the order listed) is that of the same
        // file with its tasks sorted by level; only the listing order of `tasks` (the summary's
        // and the log's) follows the file.
        let mut sorted = order;
        sorted.sort_by_key(|t| t.1);
        let mut expected = parse(&with_tasks(&sorted)).unwrap();
        expected.tasks.sort_by(|a, b| a.name.cmp(&b.name));
        other.tasks.sort_by(|a, b| a.name.cmp(&b.name));
        assert_eq!(other, expected, "{order:?}");
    }
    // Written out of order, the tasks of one level keep their listed order: r before p here.
    assert_ne!(
        parse(&with_tasks(&[q, r, p])).unwrap().controller,
        in_order.controller
    );
}

#[test]
fn a_skipped_task_level_is_refused_by_key_and_line_in_any_order() {
    let at = |name, level| (name, level, "a", 1);
    for tasks in [
        [at("p", 3), ("q", 5, "a", 2), ("r", 3, "b", 1)],
        [("q", 5, "a", 2), at("p", 3), ("r", 3, "b", 1)],
        [at("p", 5), ("q", 6, "a", 2), ("r", 3, "b", 1)],
    ] {
        let text = with_tasks(&tasks);
        let skipped = tasks.iter().position(|t| t.1 == 5).unwrap();
        let line = format!("line {}", line_of(&text, "level = 5"));
        assert_names(
            &text,
            &format!("tasks[{skipped}].level"),
            &["no level skipped", "no task sits at level 4, got 5", &line],
        );
    }
    // No level-3 task at all.
    let text = with_tasks(&[at("p", 4), ("q", 4, "b", 1)]);
    let line = format!("line {}", line_of(&text, "level = 4"));
    assert_names(
        &text,
        "tasks[0].level",
        &["no task sits at level 3, got 4", &line],
    );
    let text = with_tasks(&[at("p", 3), ("q", 2, "b", 1)]);
    let line = format!("line {}", line_of(&text, "level = 2"));
    assert_names(&text, "tasks[1].level", &["level 3 or below", &line]);
}

// Defect: a `ratio` or `compare` claim over a denominator of 0 passed with `inf`
// (`x / 0 = inf ≥ 1 → pass`); 0 / 0 failed as NaN. A ratio over 0 shows nothing: the claim fails
// and its row says why, with no `inf` or `NaN` in it (nor in results.json, which holds the row).

#[test]
fn a_ratio_claim_over_a_zero_denominator_fails_and_says_why() {
    use dualarm_sim::sim::claims::evaluate;
    let claims = r#"
[[expect]]
id = "over_zero"
paper = "A ratio over a count that is 0 in this run."
check = "ratio"
numerator = "max_path_error_m"
denominator = "failed_steps"
min = 1.0

[[expect]]
id = "zero_over_zero"
paper = "0 / 0."
check = "ratio"
numerator = "failed_steps"
denominator = "failed_steps"
max = 1.0

[[expect]]
id = "same_as_other"
paper = "This run against another whose value is 0."
check = "compare"
metric = "max_path_error_m"
other = "OTHER"
min_ratio = 1.0

[[expect]]
id = "missing_value"
paper = "A physics figure of a run without physics."
check = "ratio"
numerator = "max_path_error_m"
denominator = "max_internal_force_n"
min = 0.0

[[expect]]
id = "shown"
paper = "A ratio over a non-zero value still holds."
check = "ratio"
numerator = "max_path_error_m"
denominator = "max_path_error_m"
min = 0.999
max = 1.001
"#;
    // The other run is the lookup's below; its file only has to exist.
    let other_file = root().join("scenarios/paper/caseB_ideal.toml");
    let claims = claims.replace("OTHER", &other_file.display().to_string());
    let scenario = parse(&format!("{}\n{claims}", base())).unwrap_or_else(|e| panic!("{e}"));
    let summary = run_summary(&scenario).unwrap();
    assert_eq!(summary.failed_steps, 0);
    assert!(summary.max_path_error_m > 0.0);
    let mut other = summary.clone();
    other.max_path_error_m = 0.0;
    let mut lookup = |_: &_| Ok(other.clone());
    let mut row = |id: &str| {
        let e = scenario.expectations.iter().find(|e| e.id == id).unwrap();
        evaluate(e, &scenario.path, &summary, &mut lookup)
    };
    for (id, why) in [
        ("over_zero", "the denominator is 0"),
        ("zero_over_zero", "the denominator is 0"),
        ("same_as_other", "the denominator is 0"),
        ("missing_value", "a value is missing"),
    ] {
        let r = row(id);
        assert!(r.checked && !r.passed, "{id}: {r:?}");
        assert!(r.measured.contains(why), "{id}: {}", r.measured);
        for bad in ["inf", "NaN", "null"] {
            assert!(!r.measured.contains(bad), "{id}: {}", r.measured);
        }
        assert!(!r.expected.is_empty(), "{id}: the bound is still shown");
    }
    let r = row("shown");
    assert!(r.checked && r.passed, "{r:?}");
    assert!(r.measured.ends_with("= 1.0000"), "{}", r.measured);
}

/// `scenarios/stack/two_lwr_b_orientation.toml` with its model paths made absolute, arm A's start
/// (its `initial_tool` and `ik_seed` lines) replaced by `a_start`, B's `ik_seed` line by `b_seed`.
fn two_lwr(a_start: &str, b_seed: &str) -> String {
    let text = std::fs::read_to_string(root().join("scenarios/stack/two_lwr_b_orientation.toml"))
        .unwrap()
        .replace(
            "../../models/",
            &format!("{}/", root().join("models").display()),
        );
    let seed = "ik_seed = [0.0, -0.5, 0.0, 1.5, 0.0, 0.5, 0.0]\n";
    let a = "initial_tool = { xyz = [0.40, 0.0, 0.6], rpy = [0.0, 1.5707963267948966, 0.0] }\n";
    let (head, b) = text.split_at(text.find("[arms.b]").unwrap());
    assert!(head.contains(&format!("{a}{seed}")) && b.contains(seed));
    format!(
        "{}{}",
        head.replacen(&format!("{a}{seed}"), a_start, 1),
        b.replacen(seed, b_seed, 1)
    )
}

// Defect: an out-of-range `initial_joints` of the master was checked only after every arm's start
// was solved, so a held arm's inverse kinematics from that start failed first and the error named
// `arms.b.relative_pose`, not the joint given.

#[test]
fn given_initial_joints_are_checked_before_inverse_kinematics_starts_from_them() {
    let seed = "ik_seed = [0.0, -0.5, 0.0, 1.5, 0.0, 0.5, 0.0]\n";
    let text = two_lwr(
        "initial_joints = [3.0, -0.5, 0.0, 1.5, 0.0, 0.5, 0.0]\n",
        seed,
    );
    let line = format!("line {}", line_of(&text, "initial_joints = [3.0"));
    assert_names(
        &text,
        "arms.a.initial_joints[0]",
        &["initial q_A1 = 3 lies outside the model's range", &line],
    );
    // A held arm's given joints, beyond their joint limit, before the other's inverse kinematics.
    let text = base()
        .replace(
            "initial_joints = [0.4, -1.0, 0.3]",
            "initial_joints = [-0.8, -1.0, 0.3]",
        )
        .replace(
            "initial_joints = [0.3, 1.2, -0.6]",
            "initial_tool = { xyz = [9.0, 0.0, 0.0] }",
        );
    let line = format!("line {}", line_of(&text, "initial_joints = [-0.8"));
    assert_names(
        &text,
        "arms.b.initial_joints[0]",
        &[
            "initial q_B1 = -0.8 lies beyond its joint limit [-0.7, 3.14]",
            &line,
        ],
    );
}

// Defect: a start solved by inverse kinematics outside a joint's range was reported as
// "initial q_B4 = 2.519… lies outside the model's range", as if the file had given it; an
// `ik_seed` outside a range was not named at all (its solution was blamed instead). Then the solve
// ignored the ranges, and the error blamed the seed even where no seed finds a solution inside
// them (the LWR's elbow angle q_B4 is fixed by the pose: 2.519 rad, beyond its 2.094).

#[test]
fn a_pose_without_a_solution_inside_the_ranges_names_the_pose_and_the_joint_on_its_edge() {
    let seed = "ik_seed = [0.0, -0.5, 0.0, 1.5, 0.0, 0.5, 0.0]\n";
    let text = two_lwr(
        "initial_joints = [0.0, -0.5, 0.0, 1.5, 0.0, 0.5, 0.0]\n",
        seed,
    );
    let line = format!("line {}", line_of(&text, "relative_pose = "));
    assert_names(
        &text,
        "arms.b.relative_pose",
        &[
            "inverse kinematics of this pose finds no solution inside the joint ranges",
            "from arms.b.ik_seed it ends with q_B4 = 2.0943951023931953 at the upper end of the \
             model's range [-2.0943951023931953, 2.0943951023931953] of joint 'a4'",
            "none of 16 other starts",
            "(without the ranges the solve from arms.b.ik_seed reaches the pose with \
             q_B4 = 2.519",
            "beyond [-2.0943951023931953, 2.0943951023931953])",
            "give arms.b.initial_joints",
            &line,
        ],
    );
    // Without a seed: the same, from the default seed.
    let text = two_lwr(
        "initial_joints = [0.0, -0.5, 0.0, 1.5, 0.0, 0.5, 0.0]\n",
        "",
    );
    assert_names(
        &text,
        "arms.b.relative_pose",
        &["from the default ik_seed", "q_B4 = 2.094", &line],
    );
    // A seed outside a range is named as the seed.
    let text = two_lwr(
        "initial_tool = { xyz = [0.40, 0.0, 0.6], rpy = [0.0, 1.5707963267948966, 0.0] }\n\
         ik_seed = [3.5, -0.5, 0.0, 1.5, 0.0, 0.5, 0.0]\n",
        seed,
    );
    let line = format!("line {}", line_of(&text, "ik_seed = [3.5"));
    assert_names(
        &text,
        "arms.a.ik_seed[0]",
        &["the seed 3.5 lies outside the model's range", &line],
    );
}

/// The base scenario with A's start given as its tool pose at q = (0.3, 1.9, -0.6) (elbow up),
/// solved from `seed`, and A's limit on q_A2 narrowed to `[lower, 3.14]`.
fn planar_a_from_its_tool(seed: &str, lower: &str) -> String {
    base()
        .replacen(
            "initial_joints = [0.3, 1.2, -0.6]",
            &format!(
                "initial_tool = {{ xyz = [0.3522356107196163, 1.6038034120016826, 0.0], \
                 rpy = [0.0, 0.0, 1.6] }}\nik_seed = {seed}"
            ),
            1,
        )
        .replacen("lower = -1.7", &format!("lower = {lower}"), 1)
}

// Defect: the inverse kinematics of an initial tool pose ignored the joint ranges: from a seed on
// the elbow-down side it gave q_A2 = -1.9, beyond A's joint limit [-1.7, 3.14], and the scenario
// was refused ("the solve does not keep to the ranges"), although the elbow-up solution
// q_A2 = 1.9 lies inside.

#[test]
fn an_initial_tool_is_solved_inside_the_joint_limits() {
    let text = planar_a_from_its_tool("[2.0, -1.5, 1.2]", "-1.7");
    let s = Scenario::parse(&text, Path::new("ok.toml")).unwrap();
    let q = &s.initial_joints[..3];
    for (got, want) in q.iter().zip([0.3, 1.9, -0.6]) {
        assert!((got - want).abs() < 1e-9, "{q:?}");
    }
    // The paper's narrowed limit is a range the solve keeps, not only the model's: with q_A2 at
    // least 2.0 neither branch is inside, and the error names the limit and its edge.
    let text = planar_a_from_its_tool("[2.0, -1.5, 1.2]", "2.0");
    let line = format!("line {}", line_of(&text, "initial_tool = "));
    assert_names(
        &text,
        "arms.a.initial_tool",
        &[
            "finds no solution inside the joint ranges",
            "from arms.a.ik_seed it ends with q_A2 = 2 at the lower end of its joint limit \
             [2, 3.14] (arms.a.joint_limits)",
            "reaches the pose with q_A2 = -1.9",
            &line,
        ],
    );
}

// Defect: `base_link` or `tip_link` on a DH model was blamed on `arms.X.model` and its line.

#[test]
fn links_on_a_dh_model_are_named_by_their_own_key_and_line() {
    for key in ["base_link", "tip_link"] {
        let text = base().replacen(
            "initial_joints = [0.3, 1.2, -0.6]",
            &format!("initial_joints = [0.3, 1.2, -0.6]\n{key} = \"x\""),
            1,
        );
        let line = format!("(line {})", line_of(&text, &format!("{key} = ")));
        assert_names(
            &text,
            &format!("arms.a.{key}"),
            &["base and tip links are for URDF files", &line],
        );
        // A link the URDF does not have: the same key.
        let text = text.replacen("planar3r.toml", "planar3r.urdf", 1);
        assert_names(
            &text,
            &format!("arms.a.{key}"),
            &["unknown link 'x'", &line],
        );
    }
}

// Defect: a segment that ends after the run (a line, circle or hold longer than what is left of
// duration_s) loaded with no word: the run stopped inside it, or before it started.

#[test]
fn a_segment_that_ends_after_the_run_is_noted_with_its_key_and_line() {
    // The base run lasts 1 s; its line, 0.5 s. Exactly the run: no note.
    let fits = base().replace(
        "duration_s = 0.5\n",
        "duration_s = 0.5\n[[task.segments]]\ntype = \"hold\"\nduration_s = 0.5\n",
    );
    assert_eq!(
        Scenario::parse(&fits, Path::new("ok.toml")).unwrap().notes,
        []
    );
    // A line to 1.5 s, then a hold from 1.5 s.
    let text = base().replace(
        "duration_s = 0.5\n",
        "duration_s = 1.5\n[[task.segments]]\ntype = \"hold\"\nduration_s = 0.2\n",
    );
    let s = Scenario::parse(&text, Path::new("long.toml")).unwrap();
    let notes: Vec<String> = s.notes.iter().map(|n| n.to_string()).collect();
    assert_eq!(notes.len(), 2, "{notes:?}");
    let line = |k: usize| {
        text.match_indices("[[task.segments]]")
            .nth(k)
            .map(|(at, _)| text[..at].lines().count() + 1)
            .unwrap()
    };
    assert_eq!(s.notes[0].key, "task.segments[0]");
    assert_eq!(
        notes[0],
        format!(
            "scenario file long.toml: task.segments[0]: this line runs from t = 0 s to 1.5 s, \
             after the end of the run (duration_s = 1 s): the run stops 0.5 s before its end \
             (line {})",
            line(0)
        )
    );
    assert_eq!(
        notes[1],
        format!(
            "scenario file long.toml: task.segments[1]: this hold starts at t = 1.5 s, at or \
             after the end of the run (duration_s = 1 s): none of it is run (line {})",
            line(1)
        )
    );
    // A note, not an error: it runs.
    assert_eq!(run_summary(&s).unwrap().failed_steps, 0);
}

// Defect: a rig of planar arms accepted task rows it can never move (z, rx, ry of arms turning
// about z only), with no word: the rows stayed zero, the damped inverse damped the whole level
// for ever (σ_min = 0; the relative error ten times larger than with x, y, rz), and the rows'
// errors were never corrected. And a path out of the plane was followed only in its projection,
// with no word either.

#[test]
fn a_planar_rig_refuses_rows_it_can_never_move_naming_them_and_their_line() {
    // Written: the key's own line.
    let text = base().replacen(
        "components = [\"x\", \"y\", \"rz\"]",
        "components = [\"x\", \"y\", \"z\", \"rz\"]",
        1,
    );
    let line = format!(
        "line {}",
        line_of(&text, "components = [\"x\", \"y\", \"z\"")
    );
    assert_names(
        &text,
        "relative.components",
        &[
            "arms a and b move only in parallel planes (normal [0, 0, 1] in a's tool frame",
            "arm b's relative task (level 1) can never move z (the rows [x, y, z, rz] are asked)",
            "a subset of the plane's [x, y, rz]",
            &line,
        ],
    );
    // The default, all six: the table's line.
    let text = base().replacen(
        "[relative]\ncomponents = [\"x\", \"y\", \"rz\"]\n",
        "[relative]\n",
        1,
    );
    let line = format!("line {}", line_of(&text, "[relative]"));
    assert_names(
        &text,
        "relative.components",
        &[
            "can never move z, rx, ry (the rows [x, y, z, rx, ry, rz] are asked; all six is the \
             default when components is not given)",
            &line,
        ],
    );
    // The master's task, in the world.
    let text = base().replace(
        "[task]\ncomponents = [\"x\", \"y\", \"rz\"]",
        "[task]\ncomponents = [\"x\", \"y\", \"rx\"]",
    );
    let line = format!(
        "line {}",
        line_of(&text, "components = [\"x\", \"y\", \"rx\"]")
    );
    assert_names(
        &text,
        "task.components",
        &[
            "arm a moves only in a plane (normal [0, 0, 1] in the world",
            "the master's task (level 2) can never move rx",
            &line,
        ],
    );
    // A task below level 2.
    let text = format!(
        "{}\n[[tasks]]\ntype = \"tool_pose\"\nname = \"lift\"\nlevel = 3\narm = \"b\"\n\
         components = [\"z\"]\n",
        base()
    );
    let line = format!("line {}", line_of(&text, "components = [\"z\"]"));
    assert_names(
        &text,
        "tasks[0].components",
        &[
            "arm b moves only in a plane",
            "task 'lift' can never move z",
            &line,
        ],
    );
    // The arms' plane need not be the world's x-y plane: both bases rolled by 90° turn it to
    // x-z, where y and rx, rz are what they cannot move.
    let rolled = base()
        .replacen(
            "initial_joints = [0.3, 1.2, -0.6]",
            "base = { rpy = [1.5707963267948966, 0.0, 0.0] }\ninitial_joints = [0.3, 1.2, -0.6]",
            1,
        )
        .replace(
            "rpy = [0.0, 0.0, 3.141592653589793] }",
            "rpy = [1.5707963267948966, 0.0, 3.141592653589793] }",
        )
        .replace("velocity = [0.01, 0.0]", "velocity = [0.01, 0.0, 0.0]");
    let text = rolled.replace(
        "[task]\ncomponents = [\"x\", \"y\", \"rz\"]",
        "[task]\ncomponents = [\"x\", \"z\", \"ry\"]",
    );
    Scenario::parse(&text, Path::new("ok.toml")).unwrap();
    let text = rolled.replace(
        "[task]\ncomponents = [\"x\", \"y\", \"rz\"]",
        "[task]\ncomponents = [\"x\", \"z\", \"rz\"]",
    );
    assert_names(
        &text,
        "task.components",
        &["normal [0, -1, 0] in the world", "can never move rz"],
    );
}

#[test]
fn a_planar_path_out_of_the_plane_is_noted_with_its_key_and_line() {
    // A line with a z velocity the x, y, rz task does not control.
    let text = base().replace("velocity = [0.01, 0.0]", "velocity = [0.01, 0.0, 0.02]");
    let s = Scenario::parse(&text, Path::new("up.toml")).unwrap();
    let notes: Vec<String> = s.notes.iter().map(|n| n.to_string()).collect();
    assert_eq!(
        notes,
        [format!(
            "scenario file up.toml: task.segments[0].velocity: the segment moves 0.01 m along the \
             normal [0, 0, 1] of the plane arm a moves in, which it can never follow: its tool \
             keeps to the plane, on the segment's projection onto it (line {})",
            line_of(&text, "velocity = [0.01, 0.0, 0.02]")
        )]
    );
    assert_eq!(run_summary(&s).unwrap().failed_steps, 0);
    // In the plane, with a z of 0 written: no note.
    let text = base().replace("velocity = [0.01, 0.0]", "velocity = [0.01, 0.0, 0.0]");
    assert_eq!(
        Scenario::parse(&text, Path::new("ok.toml")).unwrap().notes,
        []
    );
    // A circle turning about x.
    let text = base().replace(
        "type = \"line\"\nvelocity = [0.01, 0.0]\nduration_s = 0.5",
        "type = \"circle\"\nradius_m = 0.01\nnormal = [1.0, 0.0, 0.0]\n\
         centre_direction = [0.0, 1.0, 0.0]\nperiod_s = 0.5",
    );
    let s = Scenario::parse(&text, Path::new("c.toml")).unwrap();
    assert_eq!(s.notes.len(), 1, "{:?}", s.notes);
    assert_eq!(s.notes[0].key, "task.segments[0].normal");
    assert!(
        s.notes[0]
            .message
            .contains("the circle's plane is not the plane arm a moves in")
            && s.notes[0]
                .message
                .ends_with(&format!("(line {})", line_of(&text, "normal = [1.0"))),
        "{}",
        s.notes[0]
    );
    // A projector row the held arm never moves adds nothing: a note.
    let text = base().replacen(
        "initial_joints = [0.4, -1.0, 0.3]",
        "initial_joints = [0.4, -1.0, 0.3]\nprojector_components = [\"x\", \"y\", \"z\"]",
        1,
    );
    let s = Scenario::parse(&text, Path::new("p.toml")).unwrap();
    assert_eq!(s.notes.len(), 1, "{:?}", s.notes);
    assert_eq!(s.notes[0].key, "arms.b.projector_components");
    assert!(
        s.notes[0].message.contains("rows z are zero"),
        "{}",
        s.notes[0]
    );
}

#[test]
fn a_planar_pose_out_of_the_plane_is_noted_with_its_key_and_line() {
    // B's relative pose at the start of the base scenario, then raised by 0.1 m and rolled by
    // 0.2 rad: rows the relative task (x, y, rz) does not control, which B's given start keeps.
    let reference = Scenario::parse(&base(), Path::new("ok.toml")).unwrap();
    let relative = reference.references.relative[1].unwrap();
    let p = relative.translation.vector;
    let yaw = relative.rotation.euler_angles().2;
    let pose = |z: f64, roll: f64| {
        base().replace(
            "[relative]\n",
            &format!(
                "[relative]\npose = {{ xyz = [{}, {}, {z}], rpy = [{roll}, 0.0, {yaw}] }}\n",
                p.x, p.y
            ),
        )
    };
    assert_eq!(
        Scenario::parse(&pose(0.0, 0.0), Path::new("ok.toml"))
            .unwrap()
            .notes,
        []
    );
    let text = pose(0.1, 0.2);
    let s = Scenario::parse(&text, Path::new("up.toml")).unwrap();
    assert_eq!(s.notes.len(), 1, "{:?}", s.notes);
    assert_eq!(s.notes[0].key, "relative.pose");
    let message = &s.notes[0].message;
    assert!(
        message
            .starts_with("this pose is 0.1 m along the normal [0, 0, 1] of the plane and 0.2 rad")
            && message.contains("arm b's relative task can never reach")
            && message.ends_with(&format!("(line {})", line_of(&text, "pose = {"))),
        "{message}"
    );
    // A tool pose task's target above the plane.
    let text = format!(
        "{}\n[[tasks]]\ntype = \"tool_pose\"\nname = \"keep\"\nlevel = 3\narm = \"b\"\n\
         components = [\"x\", \"y\"]\npose = {{ xyz = [2.0, 0.5, 0.3] }}\n",
        base()
    );
    let s = Scenario::parse(&text, Path::new("t.toml")).unwrap();
    assert_eq!(s.notes.len(), 1, "{:?}", s.notes);
    assert_eq!(s.notes[0].key, "tasks[0].pose");
    assert!(
        s.notes[0]
            .message
            .starts_with("this pose is 0.3 m along the normal [0, 0, 1]")
            && s.notes[0].message.contains("task 'keep' can never reach"),
        "{}",
        s.notes[0]
    );
}

// Defect: an initial tool pose off a planar arm's plane (a z, a roll) failed as "inverse kinematics
// did not converge ... the pose may be out of reach: try another ik_seed", which no seed mends.

#[test]
fn a_planar_start_off_the_plane_is_named_as_such() {
    let text = base().replacen(
        "initial_joints = [0.3, 1.2, -0.6]",
        "initial_tool = { xyz = [1.0, 1.5, 0.1], rpy = [0.2, 0.0, 0.5] }",
        1,
    );
    let line = format!("line {}", line_of(&text, "initial_tool = "));
    assert_names(
        &text,
        "arms.a.initial_tool",
        &[
            "arm a moves only in a plane (normal [0, 0, 1] in the world",
            "this pose is 0.1 m off it and 0.2 rad of turn out of it: no configuration reaches it",
            &line,
        ],
    );
    // A held arm solved from a relative pose off the plane: the pose's key.
    let text = base()
        .replace(
            "initial_joints = [0.4, -1.0, 0.3]",
            "ik_seed = [0.4, -1.0, 0.3]",
        )
        .replace(
            "[relative]\n",
            "[relative]\npose = { xyz = [0.2, 0.0, 0.05], rpy = [0.0, 0.0, 3.141592653589793] }\n",
        );
    assert_names(
        &text,
        "relative.pose",
        &["arm b moves only in a plane", "0.05 m off it and 0 rad"],
    );
    // In the plane but out of reach: as before.
    let text = base().replace(
        "initial_joints = [0.3, 1.2, -0.6]",
        "initial_tool = { xyz = [5.0, 0.0, 0.0] }",
    );
    assert_names(&text, "arms.a.initial_tool", &["did not converge"]);
}
