//! Scenario files: every shipped scenario loads and runs; malformed ones fail before the first step
//! with a message naming the file and the key path (and the valid choices where there are some).

use std::path::{Path, PathBuf};

use dualarm::controller::{ArmSet, PriorityMode};
use dualarm_sim::scenario::{Check, Metric, RobotResponse, Scenario, ScenarioError};
use dualarm_sim::sim::{CsvLog, Simulation};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn shipped() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios/paper"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

#[test]
fn every_shipped_scenario_loads_and_runs() {
    let files = shipped();
    assert!(files.len() >= 19, "{files:?}");
    for file in files {
        let scenario = Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(scenario.notes, [], "{}", file.display());
        assert!(
            !scenario.expectations.is_empty(),
            "{}: no claim",
            file.display()
        );
        let mut sim = Simulation::new(&scenario).unwrap();
        let mut log = CsvLog::new(Vec::new(), &scenario).unwrap();
        // The first 2000 steps, each logged: the full runs are the claims' tests.
        for _ in 0..2000 {
            if sim.step().is_none() {
                break;
            }
            log.write_row(&sim).unwrap();
        }
        let summary = sim.summary();
        assert_eq!(summary.failed_steps, 0, "{}", file.display());
        assert!(summary.max_relative_position_error_m.is_finite());
        let text = String::from_utf8(log.into_inner()).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header[0], "time_s");
        assert!(
            header.contains(&"qa1") && header.contains(&"dqb1") && header.contains(&"path_err_m")
        );
        let rows: Vec<&str> = lines.collect();
        assert_eq!(rows.len(), 2000.min(scenario.steps + 1));
        for row in rows.iter().take(3) {
            let values: Vec<f64> = row.split(',').map(|v| v.parse().unwrap()).collect();
            assert_eq!(values.len(), header.len());
            assert!(values.iter().all(|v| v.is_finite()));
        }
    }
}

/// The whole run's log and summary.
fn run_text(scenario: &Scenario) -> (String, dualarm_sim::sim::Summary) {
    let mut sim = Simulation::new(scenario).unwrap();
    let mut log = CsvLog::new(Vec::new(), scenario).unwrap();
    while sim.step().is_some() {
        log.write_row(&sim).unwrap();
    }
    (String::from_utf8(log.into_inner()).unwrap(), sim.summary())
}

/// The C++/Eigen comparison's formulas (docs/controller.md) are choices of `[controller]`: the cubic
/// activation, the first-order orientation error and the repulsion towards the range's centre parse
/// into the controller, run, track as well as the paper's, and change the run.
#[test]
fn the_comparison_formulas_parse_and_run() {
    use dualarm::controller::{Activation, RepulsionTarget};
    use dualarm::spatial::OrientationError;
    let paper = Scenario::parse(&base(), Path::new("paper.toml")).unwrap();
    assert_eq!(paper.controller.activation, Activation::Smooth);
    assert_eq!(paper.controller.orientation_error, OrientationError::Log);
    assert_eq!(
        paper.controller.repulsion_target,
        RepulsionTarget::Threshold
    );
    let text = base().replace(
        "activation = \"smooth\"",
        "activation = \"cubic\"\norientation_error = \"cross\"\nrepulsion_target = \"centre\"",
    );
    let cpp = Scenario::parse(&text, Path::new("cpp.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(cpp.controller.activation, Activation::Cubic);
    assert_eq!(cpp.controller.orientation_error, OrientationError::Cross);
    assert_eq!(cpp.controller.repulsion_target, RepulsionTarget::Centre);
    let (paper_log, paper_summary) = run_text(&paper);
    let (cpp_log, cpp_summary) = run_text(&cpp);
    assert_eq!(cpp_summary.failed_steps, 0);
    assert_eq!(cpp_summary.activation, "cubic");
    assert_ne!(paper_log, cpp_log, "the choices change nothing");
    for (ours, theirs) in [
        (
            cpp_summary.max_relative_position_error_m,
            paper_summary.max_relative_position_error_m,
        ),
        (
            cpp_summary.max_relative_orientation_error_rad,
            paper_summary.max_relative_orientation_error_rad,
        ),
    ] {
        assert!(
            ours.is_finite() && ours <= 2.0 * theirs + 1e-9,
            "{ours} vs {theirs}"
        );
    }
}

#[test]
fn hardware_scenarios_use_the_100_hz_model() {
    for file in shipped() {
        let scenario = Scenario::load(&file).unwrap();
        if let RobotResponse::Hardware(_) = scenario.response {
            assert_eq!(scenario.period_s, 0.01, "{}", file.display());
        }
    }
}

pub fn base() -> String {
    let model = root().join("models/planar3r.toml");
    format!(
        r#"
duration_s = 1.0
period_s = 0.01
[arms.a]
model = "{model}"
initial_joints = [0.3, 1.2, -0.6]
[[arms.a.joint_limits]]
joint = 2
lower = -1.7
upper = 3.14
band = 0.2
gain = 20.0
[arms.b]
model = "{model}"
base = {{ xyz = [3.0, 0.0, 0.0], rpy = [0.0, 0.0, 3.141592653589793] }}
initial_joints = [0.4, -1.0, 0.3]
[[arms.b.joint_limits]]
joint = 1
lower = -0.7
upper = 3.14
lower_threshold = -0.5
upper_threshold = 2.94
gain = 20.0
[relative]
components = ["x", "y", "rz"]
[task]
components = ["x", "y", "rz"]
[[task.segments]]
type = "line"
velocity = [0.01, 0.0]
duration_s = 0.5
[controller]
activation = "smooth"
[robot]
model = "ideal"
"#,
        model = model.display()
    )
}

pub fn error_of(text: &str) -> ScenarioError {
    Scenario::parse(text, Path::new("bad.toml")).expect_err("the scenario should be rejected")
}

pub fn assert_names(text: &str, key: &str, words: &[&str]) {
    let e = error_of(text);
    let message = e.to_string();
    assert_eq!(e.key(), Some(key), "{message}");
    assert!(message.contains("bad.toml"), "{message}");
    assert!(message.contains(key), "{message}");
    for w in words {
        assert!(message.contains(w), "'{w}' missing in: {message}");
    }
}

#[test]
fn the_test_base_is_valid() {
    let s = Scenario::parse(&base(), Path::new("ok.toml")).unwrap();
    assert_eq!(s.steps, 100);
    assert_eq!(s.limited_joints().len(), 2);
}

#[test]
fn misspelled_key_names_its_path_and_the_valid_keys() {
    let text = base().replace("lower_threshold = -0.5", "lower_treshold = -0.5");
    assert_names(
        &text,
        "arms.b.joint_limits[0].lower_treshold",
        &["unknown field", "lower_threshold", "line 21"],
    );
    let text = base().replace("[controller]\n", "[controler]\n");
    assert_names(&text, "controler", &["unknown field", "controller"]);
}

#[test]
fn unknown_field_in_a_tagged_variant_is_rejected() {
    let text = base().replace(
        "velocity = [0.01, 0.0]",
        "velocity = [0.01, 0.0]\nradius_m = 0.1",
    );
    let e = error_of(&text);
    assert!(e.to_string().contains("radius_m"), "{e}");
    assert!(e.to_string().contains("task.segments"), "{e}");
    let text = base().replace(
        "model = \"ideal\"",
        "model = \"hardware\"\n[robot.a]\ntau = 0.1",
    );
    let e = error_of(&text);
    assert!(
        e.to_string().contains("tau") && e.to_string().contains("robot"),
        "{e}"
    );
    let text = base().replace("model = \"ideal\"", "model = \"ideal\"\nseed = 3");
    let e = error_of(&text);
    assert!(e.to_string().contains("seed"), "{e}");
}

#[test]
fn bad_choice_names_the_valid_ones() {
    let text = base().replace("activation = \"smooth\"", "activation = \"smoth\"");
    assert_names(
        &text,
        "controller.activation",
        &["smoth", "smooth", "binary", "cubic"],
    );
    let text = base().replace("activation = \"smooth\"", "orientation_error = \"quat\"");
    assert_names(
        &text,
        "controller.orientation_error",
        &["quat", "log", "cross"],
    );
    let text = base().replace("activation = \"smooth\"", "repulsion_target = \"middle\"");
    assert_names(
        &text,
        "controller.repulsion_target",
        &["middle", "threshold", "centre"],
    );
    let text = base().replace("activation = \"smooth\"", "priority = \"PIB\"");
    assert_names(&text, "controller.priority", &["P_IB", "auto"]);
    let text = base().replace(
        "components = [\"x\", \"y\", \"rz\"]\n[[task",
        "components = [\"x\", \"yy\"]\n[[task",
    );
    assert_names(&text, "task.components[1]", &["yy", "rz"]);
}

#[test]
fn bad_value_names_its_key() {
    let text = base().replace("period_s = 0.01", "period_s = -0.01");
    assert_names(&text, "period_s", &["[1e-6, 1] s", "line 3"]);
    let text = base().replace("joint = 2", "joint = 4");
    assert_names(&text, "arms.a.joint_limits[0].joint", &["1 to 3"]);
    let text = base().replace("lower_threshold = -0.5", "lower_threshold = -0.9");
    assert_names(
        &text,
        "arms.b.joint_limits[0].lower_threshold",
        &["must be above lower (-0.7)"],
    );
    // The order of a limit's values is the library's to check (`JointLimit::validate`); the file
    // only gives the key, whether the thresholds are given or derived from a band.
    let text = base().replace(
        "upper = 3.14
band = 0.2",
        "upper = -1.8
band = 0.2",
    );
    assert_names(
        &text,
        "arms.a.joint_limits[0].upper",
        &["upper (-1.8) must be above lower (-1.7)"],
    );
    let text = base().replace("upper_threshold = 2.94", "upper_threshold = -0.6");
    assert_names(
        &text,
        "arms.b.joint_limits[0].lower_threshold",
        &["must be below upper_threshold (-0.6)"],
    );
    let text = base().replace("band = 0.2", "band = 0.2\nlower_threshold = -1.5");
    assert_names(&text, "arms.a.joint_limits[0]", &["either band"]);
    let text = base().replace(
        "initial_joints = [0.3, 1.2, -0.6]",
        "initial_joints = [0.3, 1.2]",
    );
    assert_names(&text, "arms.a.initial_joints", &["3 joints"]);
    let text = base().replace("duration_s = 1.0", "duration_s = 1.005");
    assert_names(&text, "duration_s", &["whole number"]);
    let text = base().replace(
        "initial_joints = [0.3, 1.2, -0.6]",
        "initial_joints = [0.3, -1.8, -0.6]",
    );
    assert_names(
        &text,
        "arms.a.initial_joints[1]",
        &["initial q_A2 = -1.8 lies beyond its joint limit"],
    );
    let text = base().replace("gain = 20.0\n[arms.b]", "gain = \"high\"\n[arms.b]");
    assert_names(&text, "arms.a.joint_limits[0].gain", &["line"]);
}

#[test]
fn missing_model_names_the_key_and_the_file() {
    let text = base().replacen("planar3r.toml", "no_such_arm.toml", 1);
    let e = error_of(&text);
    assert_eq!(e.key(), Some("arms.a.model"));
    assert!(e.to_string().contains("no_such_arm.toml"), "{e}");
}

#[test]
fn model_path_is_relative_to_the_scenario_file() {
    let text = base().replace(&root().join("models").display().to_string(), "../models");
    let s = Scenario::parse(&text, &root().join("scenarios/bad.toml")).unwrap();
    assert_eq!(s.rig.arms()[0].model.name(), "planar3r");
    let e = Scenario::parse(&text, &root().join("bad.toml")).unwrap_err();
    assert_eq!(e.key(), Some("arms.a.model"));
}

#[test]
fn unreachable_initial_tool_fails_inverse_kinematics_clearly() {
    let text = base().replace(
        "initial_joints = [0.3, 1.2, -0.6]",
        "initial_tool = { xyz = [5.0, 0.0, 0.0] }",
    );
    let e = error_of(&text);
    assert_eq!(e.key(), Some("arms.a.initial_tool"));
    assert!(
        e.to_string()
            .contains("inverse kinematics did not converge"),
        "{e}"
    );
}

#[test]
fn arm_b_starts_from_the_desired_relative_pose() {
    // The relative pose of the base scenario's start, asked for again from a perturbed seed.
    let reference = Scenario::parse(&base(), Path::new("ok.toml")).unwrap();
    let relative = reference.references.relative[1].unwrap();
    let p = relative.translation.vector;
    let yaw = relative.rotation.euler_angles().2;
    let text = base()
        .replace(
            "initial_joints = [0.4, -1.0, 0.3]",
            "ik_seed = [0.5, -0.9, 0.2]",
        )
        .replace(
            "[relative]\n",
            &format!(
                "[relative]\npose = {{ xyz = [{}, {}, 0.0], rpy = [0.0, 0.0, {yaw}] }}\n",
                p.x, p.y
            ),
        );
    let s = Scenario::parse(&text, Path::new("ok.toml")).unwrap();
    for (a, b) in s.initial_joints[3..]
        .iter()
        .zip(&reference.initial_joints[3..])
    {
        assert!((a - b).abs() < 1e-8, "{:?}", s.initial_joints);
    }
    // Without a relative pose B needs its own start.
    let text = base().replace("initial_joints = [0.4, -1.0, 0.3]", "");
    assert_names(&text, "arms.b", &["relative.pose"]);
}

#[test]
fn circle_centre_off_the_start_is_rejected() {
    let text = base().replace(
        "type = \"line\"\nvelocity = [0.01, 0.0]\nduration_s = 0.5",
        "type = \"circle\"\nradius_m = 0.04\nnormal = [0.0, 0.0, 1.0]\ncentre = [0.0, 0.0, 0.0]\nperiod_s = 10.0",
    );
    assert_names(&text, "task.segments[0].centre", &["not on the circle"]);
}

#[test]
fn a_claim_on_an_unlimited_joint_or_unknown_metric_is_rejected() {
    let text = format!(
        "{}\n[[expect]]\nid = \"x\"\npaper = \"p\"\ncheck = \"joint_margin\"\narm = \"a\"\njoint = 1\nmin_rad = 0.0\n",
        base()
    );
    assert_names(&text, "expect[0].joint", &["no limit", "[2]"]);
    let text = format!(
        "{}\n[[expect]]\nid = \"x\"\npaper = \"p\"\ncheck = \"metric\"\nmetric = \"max_error\"\nmax = 1.0\n",
        base()
    );
    assert_names(
        &text,
        "expect[0].metric",
        &[
            "max_error",
            "max_path_error_m",
            "q_<arm><joint>_min_margin_rad",
        ],
    );
}

#[test]
fn a_claim_can_name_a_joint_margin_as_a_metric() {
    let claim = |metrics: &str| {
        format!(
            "{}\n[[expect]]\nid = \"x\"\npaper = \"p\"\ncheck = \"report\"\nmetrics = {metrics}\n",
            base()
        )
    };
    // q_A2 is the limited joint of the base scenario.
    let s = Scenario::parse(
        &claim(r#"["q_a2_min_margin_rad", "max_path_error_m"]"#),
        Path::new("ok.toml"),
    )
    .unwrap();
    assert_eq!(
        s.expectations[0].check,
        Check::Report {
            metrics: vec![
                Metric::JointMargin {
                    arm: "a".into(),
                    joint: 2
                },
                Metric::MaxPathError
            ]
        }
    );
    assert!(!s.expectations[0].check.is_checked());
    // A joint without a limit has no margin to name.
    assert_names(
        &claim(r#"["max_path_error_m", "q_a1_min_margin_rad"]"#),
        "expect[0].metrics[1]",
        &["no limit", "[2]"],
    );
}

#[test]
fn reference_steps_are_left_out_of_continuity_metrics() {
    // The line stops at 0.5 s: the feed-forward velocity steps there, and so does the command.
    let scenario = Scenario::parse(&base(), Path::new("ok.toml")).unwrap();
    assert_eq!(scenario.references.master.step_times, vec![0.0, 0.5]);
    let mut sim = Simulation::new(&scenario).unwrap();
    let mut largest_jump = 0.0f64;
    let mut previous: Option<Vec<f64>> = None;
    while let Some(record) = sim.step() {
        let index = record.index;
        let command = sim.command().to_vec();
        if let Some(p) = &previous {
            let jump = command
                .iter()
                .zip(p)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            if index == 50 {
                largest_jump = jump;
            }
        }
        previous = Some(command);
    }
    let summary = sim.summary();
    assert!(
        largest_jump > 5e-3,
        "the command steps at 0.5 s: {largest_jump}"
    );
    assert!(
        summary.max_joint_velocity_jump_rad_s < 0.2 * largest_jump,
        "{} vs {largest_jump}",
        summary.max_joint_velocity_jump_rad_s
    );
    assert!(summary.max_joint_acceleration_jump_rad_s2 < 0.2 * largest_jump / scenario.period_s);
}

#[test]
fn the_documented_example_is_a_valid_scenario() {
    let doc = std::fs::read_to_string(root().join("docs/scenarios.md")).unwrap();
    let start = doc.find("```toml\n").expect("a toml example") + "```toml\n".len();
    let end = start + doc[start..].find("```").unwrap();
    // The example's paths are those of a file in scenarios/paper/.
    let s = Scenario::parse(
        &doc[start..end],
        &root().join("scenarios/paper/example.toml"),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.steps, 100_000);
    assert_eq!(s.expectations.len(), 1);
    assert!(
        (s.initial_joints[6] - 0.70).abs() < 1e-3,
        "{:?}",
        s.initial_joints
    );
}

/// `[[tasks]]` is a tagged table like the others: an error inside one names its key and line.
#[test]
fn errors_inside_a_task_table_name_the_key_and_its_line() {
    let text = base().replace(
        "[controller]",
        "[[tasks]]\ntype = \"posture\"\nname = \"b_elbow\"\nlevel = 3\narm = \"b\"\njoints = [2]\ngain = \"fast\"\n\n[controller]",
    );
    let e = error_of(&text);
    assert_eq!(e.key(), Some("tasks[0].gain"), "{e}");
    assert!(e.to_string().contains("line"), "{e}");
    let text = base().replace(
        "[controller]",
        "[[tasks]]\ntype = \"joint_space\"\nname = \"x\"\nlevel = 3\narm = \"b\"\n\n[controller]",
    );
    let e = error_of(&text);
    assert!(
        e.to_string().contains("tool_pose") && e.to_string().contains("posture"),
        "{e}"
    );
}

/// `scenarios/stack/three_planar_line.toml` with its model paths made absolute (to parse it from
/// anywhere).
fn three_planar_line() -> String {
    std::fs::read_to_string(root().join("scenarios/stack/three_planar_line.toml"))
        .unwrap()
        .replace(
            "../../models/",
            &format!("{}/", root().join("models").display()),
        )
}

/// The hardware model takes one table per arm, `[robot.NAME]`, whatever the arms' names.
#[test]
fn the_hardware_model_takes_a_table_per_named_arm() {
    let three = three_planar_line();
    let hardware = |tables: &str| {
        three.replace(
            "[robot]\nmodel = \"ideal\"",
            &format!("[robot]\nmodel = \"hardware\"\nseed = 7\n{tables}"),
        )
    };
    let s = Scenario::parse(
        &hardware("[robot.c]\ndelay_periods = 2\nnoise_std = 1e-5\n"),
        Path::new("three.toml"),
    )
    .unwrap();
    let dualarm_sim::scenario::RobotResponse::Hardware(h) = &s.response else {
        panic!("hardware")
    };
    assert_eq!(h.seed, 7);
    assert_eq!(
        h.arms.iter().map(|a| a.delay_periods).collect::<Vec<_>>(),
        vec![0, 0, 2]
    );
    assert_eq!(h.arms[2].noise_std, 1e-5);
    let e = Scenario::parse(
        &hardware("[robot.z]\ndelay_periods = 1\n"),
        Path::new("bad.toml"),
    )
    .unwrap_err();
    assert_eq!(e.key(), Some("robot.z"), "{e}");
    assert!(e.to_string().contains("[robot.c]"), "{e}");
    let e = Scenario::parse(
        &hardware("[robot.c]\nnoise_sd = 1e-5\n"),
        Path::new("bad.toml"),
    )
    .unwrap_err();
    assert_eq!(e.key(), Some("robot.c.noise_sd"), "{e}");
    assert!(e.to_string().contains("line"), "{e}");
}

/// A misspelled own key of the hardware model is not taken for an arm: the message names it, the
/// model's own keys and the line (the visitor the physics model shares).
#[test]
fn a_misspelled_own_key_of_the_hardware_model_names_the_own_keys() {
    let three = three_planar_line();
    let text = three.replace(
        "[robot]\nmodel = \"ideal\"",
        "[robot]\nmodel = \"hardware\"\nsed = 7\n",
    );
    let e = Scenario::parse(&text, Path::new("bad.toml"))
        .unwrap_err()
        .to_string();
    for part in [
        "bad.toml",
        "unknown key `sed`",
        "takes `model`, `seed` and one table per arm",
        "(line ",
    ] {
        assert!(e.contains(part), "{part}: {e}");
    }
}

/// The summary records the controller's choices beside `activation`: the paper's by default, the
/// opt-in `cross` orientation error and `centre` repulsion target when the file chooses them.
#[test]
fn the_summary_records_the_orientation_error_and_the_repulsion_target() {
    let json = |text: &str| {
        let s = Scenario::parse(text, Path::new("choices.toml")).unwrap();
        serde_json::to_value(dualarm_sim::sim::run_summary(&s).unwrap()).unwrap()
    };
    let paper = json(&base());
    assert_eq!(paper["orientation_error"], "log");
    assert_eq!(paper["repulsion_target"], "threshold");
    let text = base().replace(
        "activation = \"smooth\"",
        "activation = \"cubic\"\norientation_error = \"cross\"\nrepulsion_target = \"centre\"",
    );
    let opted = json(&text);
    assert_eq!(opted["activation"], "cubic");
    assert_eq!(opted["orientation_error"], "cross");
    assert_eq!(opted["repulsion_target"], "centre");
}

/// `priority` and the summary's name for it follow the roles: with arm `b` as the master,
/// `P_IB` promotes `b` (the master) and `P_IA` promotes `a` (the held arm), and the summary gives
/// back the name the file used.
#[test]
fn the_paper_priority_names_follow_the_master() {
    let cases: [(&str, &[usize]); 4] = [
        ("P_IB", &[1]),
        ("P_IA", &[0]),
        ("I", &[0, 1]),
        ("P_AB", &[]),
    ];
    for (name, promoted) in cases {
        let text = base().replace("[task]\n", "[task]\narm = \"b\"\n").replace(
            "activation = \"smooth\"",
            &format!("activation = \"smooth\"\npriority = \"{name}\""),
        );
        let s = Scenario::parse(&text, Path::new("master_b.toml")).unwrap();
        assert_eq!(s.master, 1);
        assert_eq!(
            s.controller.priority,
            PriorityMode::Explicit(ArmSet::of(promoted)),
            "{name}"
        );
        let summary = dualarm_sim::sim::run_summary(&s).unwrap();
        assert_eq!(summary.priority, name);
    }
}
