//! `dualarm run` and `dualarm reproduce`, run as a user would: exit codes, messages, outputs, and
//! the refusal to overwrite another run.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn dualarm(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dualarm"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the binary runs")
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn models() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../models")
        .canonicalize()
        .unwrap()
}

/// A short planar scenario (1 s at 100 Hz) with one limited joint and a claim.
pub fn small_scenario(extra: &str) -> String {
    let model = models().join("planar3r.toml");
    format!(
        r#"
name = "small"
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
[relative]
components = ["x", "y", "rz"]
[task]
components = ["x", "y", "rz"]
[[task.segments]]
type = "line"
velocity = [0.01, 0.0]
duration_s = 0.5
{extra}
"#,
        model = model.display()
    )
}

pub const CLAIM: &str = r#"
[[expect]]
id = "small_relative_pose_kept"
paper = "The relative pose is kept."
check = "metric"
metric = "max_relative_position_error_m"
max = 1e-6
"#;

#[test]
fn run_writes_log_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), small_scenario("")).unwrap();
    let o = dualarm(&["run", "s.toml", "--out", "out"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    // No progress bar when stderr is not a terminal: only the closing line.
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("small: 101 steps"), "{}", stderr(&o));

    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("out/summary.json")).unwrap(),
    )
    .unwrap();
    for key in [
        "max_relative_position_error_m",
        "max_relative_orientation_error_rad",
        "max_path_error_m",
        "final_path_error_m",
        "max_joint_velocity_rad_s",
        "max_joint_velocity_jump_rad_s",
        "max_joint_acceleration_jump_rad_s2",
    ] {
        assert!(summary[key].is_number(), "{key}: {summary}");
    }
    let limits = summary["joint_limits"].as_array().unwrap();
    assert_eq!(limits.len(), 1);
    assert_eq!(limits[0]["arm"], "a");
    assert_eq!(limits[0]["joint"], 2);
    for key in ["lower_rad", "upper_rad", "min_margin_rad"] {
        assert!(limits[0][key].is_number(), "{key}");
    }
    assert!(limits[0]["violated"].is_boolean());

    let log = std::fs::read_to_string(dir.path().join("out/log.csv")).unwrap();
    let mut lines = log.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("time_s,qa1,qa2,qa3,qb1,qb2,qb3,dqa1,"),
        "{header}"
    );
    for column in [
        "w_a2",
        "dqplus_a2",
        "rel_pos_err_m",
        "rel_ori_err_rad",
        "path_err_m",
        "a_des_x",
        "b_z",
    ] {
        assert!(
            header.split(',').any(|c| c == column),
            "{column} in {header}"
        );
    }
    assert_eq!(lines.count(), 101);
    // No temporary file is left behind.
    let names: Vec<String> = std::fs::read_dir(dir.path().join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

// Defect: a segment longer than the run loaded and ran with no word.

#[test]
fn run_notes_a_segment_that_ends_after_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let text = small_scenario("").replace("duration_s = 0.5", "duration_s = 2.5");
    std::fs::write(dir.path().join("s.toml"), &text).unwrap();
    let o = dualarm(&["run", "s.toml", "--out", "out"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let line = text[..text.find("[[task.segments]]").unwrap()]
        .lines()
        .count()
        + 1;
    let note = format!(
        "note: scenario file s.toml: task.segments[0]: this line runs from t = 0 s to 2.5 s, \
         after the end of the run (duration_s = 1 s): the run stops 1.5 s before its end \
         (line {line})"
    );
    assert_eq!(
        stderr(&o).lines().next(),
        Some(note.as_str()),
        "{}",
        stderr(&o)
    );
    // reproduce says it too (the file found in the folder `.`).
    let o = dualarm(
        &["reproduce", "--scenarios", ".", "--out", "res"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let note = note.replace("file s.toml", "file ./s.toml");
    assert!(stderr(&o).contains(&note), "{}", stderr(&o));
    // And check, on stderr (stdout is the description).
    let o = dualarm(&["check", "s.toml"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let note = note.replace("file ./s.toml", "file s.toml");
    assert_eq!(stderr(&o).trim_end(), note, "{}", stderr(&o));
    assert!(!String::from_utf8_lossy(&o.stdout).contains("note:"));
}

#[test]
fn run_refuses_to_overwrite_another_run_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), small_scenario("")).unwrap();
    assert!(dualarm(&["run", "s.toml", "--out", "out"], dir.path())
        .status
        .success());
    let before = std::fs::read(dir.path().join("out/summary.json")).unwrap();
    let o = dualarm(&["run", "s.toml", "--out", "out"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("holds another run"), "{}", stderr(&o));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(dir.path().join("out/summary.json")).unwrap(),
        before
    );
    let o = dualarm(&["run", "s.toml", "--out", "out", "--force"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    // A directory with only a log in it also holds a run.
    std::fs::create_dir(dir.path().join("half")).unwrap();
    std::fs::write(dir.path().join("half/log.csv"), "time_s\n").unwrap();
    let o = dualarm(&["run", "s.toml", "--out", "half"], dir.path());
    assert_eq!(o.status.code(), Some(1));
}

/// A regression: `dualarm run --force` refused a run directory holding the figures that
/// `dualarm plot DIR --out DIR` had written into it, saying that dualarm did not write them.
#[test]
fn run_force_replaces_a_run_with_the_figures_plot_wrote_beside_its_log() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), small_scenario("")).unwrap();
    assert!(dualarm(&["run", "s.toml", "--out", "out"], dir.path())
        .status
        .success());
    let o = dualarm(&["plot", "out", "--out", "out"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(dir.path().join("out/fig9_errors.png").is_file());
    // Without --force: another run, named by its log and summary.
    let o = dualarm(&["run", "s.toml", "--out", "out"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains(
            "holds another run (log.csv, summary.json); choose another --out or \
             pass --force"
        ),
        "{}",
        stderr(&o)
    );
    // With --force: the run and its figures are replaced by the new run.
    let o = dualarm(&["run", "s.toml", "--out", "out", "--force"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let mut names: Vec<String> = std::fs::read_dir(dir.path().join("out"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["log.csv", "summary.json"]);

    // Figures written into a directory of their own are replaced only with --force.
    let o = dualarm(&["plot", "out", "--out", "figs"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = dualarm(&["run", "s.toml", "--out", "figs"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("holds another run (fig10_joint_limits.png, "),
        "{}",
        stderr(&o)
    );
    assert!(dir.path().join("figs/fig9_errors.svg").is_file());

    // A report in a run directory (older versions of `dualarm plot --report` wrote one there) is
    // not part of the run: the message says so and what to do, and nothing is touched.
    std::fs::write(dir.path().join("out/report.html"), "<html></html>").unwrap();
    let before = std::fs::read(dir.path().join("out/log.csv")).unwrap();
    let o = dualarm(&["run", "s.toml", "--out", "out", "--force"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).starts_with(
            "error: output directory out holds files that are not part of a run (report.html); \
             it is replaced as a whole, which would delete them: move them out of it, or choose \
             another --out"
        ),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("did not write"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read(dir.path().join("out/log.csv")).unwrap(),
        before
    );
    assert!(dir.path().join("out/report.html").is_file());
}

/// The library refuses what it cannot replace (dualarm_sim::sim::output); the CLI says which flag
/// gets past it.
#[test]
fn outputs_that_cannot_be_replaced_are_refused_naming_them_and_the_flag() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), small_scenario("")).unwrap();
    std::fs::create_dir(dir.path().join("mine")).unwrap();
    std::fs::write(dir.path().join("mine/notes.txt"), "mine").unwrap();
    assert!(dualarm(&["run", "s.toml", "--out", "run"], dir.path())
        .status
        .success());
    std::fs::create_dir(dir.path().join("sc")).unwrap();
    std::fs::write(dir.path().join("sc/one.toml"), small_scenario("")).unwrap();
    for (args, expected) in [
        (
            &["run", "s.toml", "--out", ".", "--force"][..],
            "error: output . is replaced as a whole and needs a directory name of its own (not \
             `.`, `..` or `/`): e.g. --out out/run\n",
        ),
        (
            &["run", "s.toml", "--out", "mine", "--force"][..],
            "error: output directory mine holds files that are not part of a run (notes.txt); it \
             is replaced as a whole, which would delete them: move them out of it, or choose \
             another --out (an absent or empty directory)\n",
        ),
        (
            &["reproduce", "--scenarios", "sc", "--out", "run"][..],
            "error: run holds the output of `dualarm run` (log.csv, summary.json); choose \
             another --out for reproduce\n",
        ),
        (
            &["run", "s.toml", "--out", "s.toml/run"][..],
            "error: cannot create s.toml\n  caused by: ",
        ),
    ] {
        let o = dualarm(args, dir.path());
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).starts_with(expected), "{args:?}: {}", stderr(&o));
    }
    assert_eq!(
        std::fs::read_to_string(dir.path().join("mine/notes.txt")).unwrap(),
        "mine"
    );
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["mine", "run", "s.toml", "sc"]);
}

#[test]
fn bad_scenario_exits_non_zero_naming_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            small_scenario("").replace("band = 0.2", "bandd = 0.2"),
            "arms.a.joint_limits[0].bandd",
        ),
        (
            small_scenario("[controller]\nhierarchy = \"precise\""),
            "controller.hierarchy",
        ),
        (
            small_scenario("").replacen("planar3r.toml", "missing.toml", 1),
            "arms.a.model",
        ),
        (
            small_scenario("").replace("period_s = 0.01", "period_s = 0.0"),
            "period_s",
        ),
    ];
    for (i, (text, key)) in cases.iter().enumerate() {
        let name = format!("bad{i}.toml");
        std::fs::write(dir.path().join(&name), text).unwrap();
        let o = dualarm(&["run", &name, "--out", &format!("out{i}")], dir.path());
        assert_eq!(o.status.code(), Some(1), "{key}");
        let message = stderr(&o);
        assert!(message.contains(&name), "{message}");
        assert!(message.contains(key), "{key}: {message}");
        assert!(!dir.path().join(format!("out{i}/summary.json")).exists());
    }
    let o = dualarm(&["run", "nowhere.toml", "--out", "x"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("nowhere.toml"));
    // A missing --out is a usage error.
    let o = dualarm(&["run", "bad0.toml"], dir.path());
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn reproduce_writes_results_with_each_claim() {
    let dir = tempfile::tempdir().unwrap();
    let scenarios = dir.path().join("scenarios/paper");
    let stack = dir.path().join("scenarios/stack");
    std::fs::create_dir_all(&scenarios).unwrap();
    std::fs::create_dir_all(&stack).unwrap();
    std::fs::write(scenarios.join("one.toml"), small_scenario(CLAIM)).unwrap();
    let compare = r#"
[[expect]]
id = "two_same_path_error_as_one"
paper = "Same path error as one."
check = "compare"
metric = "max_path_error_m"
other = "../paper/one.toml"
min_ratio = 0.99
max_ratio = 1.01
"#;
    // The second default folder, scenarios/stack.
    std::fs::write(
        stack.join("two.toml"),
        small_scenario(compare).replace("name = \"small\"", "name = \"two\""),
    )
    .unwrap();
    // The default folders are relative to the current directory.
    let o = dualarm(&["reproduce"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let results = std::fs::read_to_string(dir.path().join("out/reproduce/results.md")).unwrap();
    assert!(
        results.contains("| small | `small_relative_pose_kept` |"),
        "{results}"
    );
    assert!(results.contains("two_same_path_error_as_one"), "{results}");
    assert!(results.contains("| pass |"), "{results}");
    // It names the folders it ran (it said "every scenario of the paper's cases" for any folder).
    assert!(
        results.contains(
            "every scenario file of `scenarios/paper`, `scenarios/stack` was run (2 cases)"
        ),
        "{results}"
    );
    assert!(
        stderr(&o).contains("2 cases, 2 claims checked, 0 failed"),
        "{}",
        stderr(&o)
    );
    for case in ["one", "two"] {
        assert!(dir
            .path()
            .join(format!("out/reproduce/{case}/summary.json"))
            .is_file());
        assert!(dir
            .path()
            .join(format!("out/reproduce/{case}/log.csv"))
            .is_file());
    }
    // Running again replaces reproduce's own output.
    let o = dualarm(&["reproduce"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
}

// Defect: on a folder of the user's, results.md still spoke of the paper ("Reproduction of the
// paper's claims", "the paper says", "the same claims the tests check"), and report.html of "the
// paper's claims checked on our simulations".

#[test]
fn reproduce_on_a_folder_of_ones_own_does_not_claim_the_paper() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("mine")).unwrap();
    std::fs::write(dir.path().join("mine/one.toml"), small_scenario(CLAIM)).unwrap();
    let o = dualarm(
        &["reproduce", "--scenarios", "mine", "--out", "res"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let results = std::fs::read_to_string(dir.path().join("res/results.md")).unwrap();
    assert!(
        results.starts_with("# Claims of the scenario files, checked on their runs\n"),
        "{results}"
    );
    assert!(
        results.contains("every scenario file of `mine` was run (1 case)"),
        "{results}"
    );
    assert!(results.contains("| in words (`paper`) |"), "{results}");
    let report = std::fs::read_to_string(dir.path().join("res/report.html")).unwrap();
    for text in [&results, &report] {
        for paper in [
            "paper's claims",
            "the paper says",
            "the same claims the tests",
        ] {
            assert!(!text.contains(paper), "'{paper}' in: {text}");
        }
    }
}

#[test]
fn reproduce_fails_when_a_claim_does_not_hold() {
    let dir = tempfile::tempdir().unwrap();
    let claim = CLAIM.replace("max = 1e-6", "max = 1e-30");
    std::fs::write(dir.path().join("one.toml"), small_scenario(&claim)).unwrap();
    let o = dualarm(
        &["reproduce", "--scenarios", ".", "--out", "results"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("small_relative_pose_kept"),
        "{}",
        stderr(&o)
    );
    assert!(
        stderr(&o).contains("1 case, 1 claim checked, 1 failed"),
        "{}",
        stderr(&o)
    );
    let results = std::fs::read_to_string(dir.path().join("results/results.md")).unwrap();
    assert!(results.contains("**FAIL**"), "{results}");
}

#[test]
fn reproduce_without_scenarios_says_where_it_looked() {
    let dir = tempfile::tempdir().unwrap();
    let o = dualarm(&["reproduce"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("scenarios/paper"), "{}", stderr(&o));
    assert!(stderr(&o).contains("--scenarios"), "{}", stderr(&o));
}

#[test]
fn a_shipped_hardware_scenario_runs_from_the_cli() {
    let dir = tempfile::tempdir().unwrap();
    let scenario =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper/caseB_hardware.toml");
    let o = dualarm(
        &["run", scenario.to_str().unwrap(), "--out", "b"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("b/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["robot"], "hardware");
    assert_eq!(summary["priority"], "P_IB");
    assert_eq!(summary["joint_limits"][0]["violated"], false);
}

/// A regression: absurd runs were accepted; now every number has a range and runs above a
/// step limit need `--max-steps`.
#[test]
fn runs_above_the_step_limit_need_max_steps() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("s.toml"), small_scenario("")).unwrap();
    let o = dualarm(
        &["run", "s.toml", "--out", "a", "--max-steps", "99"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    for words in [
        "s.toml",
        "duration_s",
        "100 steps",
        "--max-steps 100",
        "line 3",
    ] {
        assert!(stderr(&o).contains(words), "{words}: {}", stderr(&o));
    }
    assert!(!dir.path().join("a").exists());
    let o = dualarm(
        &["run", "s.toml", "--out", "a", "--max-steps", "100"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // A duration of 1e308 s ran forever; it is out of range.
    std::fs::write(
        dir.path().join("forever.toml"),
        small_scenario("").replace("duration_s = 1.0", "duration_s = 1e308"),
    )
    .unwrap();
    let o = dualarm(&["run", "forever.toml", "--out", "b"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("duration_s: must be in (0, 1e6] s, got 1e308"),
        "{}",
        stderr(&o)
    );
}

/// Long runs show a progress bar on a terminal, and print nothing while they run otherwise.
#[test]
fn progress_bar_on_a_terminal_only() {
    let dir = tempfile::tempdir().unwrap();
    // 200 000 steps: long enough for the bar to be drawn.
    let long = small_scenario("[log]\nevery_steps = 1000")
        .replace("duration_s = 1.0", "duration_s = 200.0")
        .replace("period_s = 0.01", "period_s = 0.001");
    std::fs::write(dir.path().join("long.toml"), long).unwrap();
    let o = dualarm(&["run", "long.toml", "--out", "quiet"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o).lines().count(), 1, "{}", stderr(&o));
    // util-linux `script` gives the command a terminal.
    let command = format!(
        "{} run long.toml --out shown",
        env!("CARGO_BIN_EXE_dualarm")
    );
    let Ok(o) = Command::new("script")
        .args(["-qefc", &command, "/dev/null"])
        .current_dir(dir.path())
        .output()
    else {
        eprintln!("SKIPPED: no `script` command to give the run a terminal");
        return;
    };
    let shown = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{shown}");
    assert!(shown.contains("/200001 steps"), "{shown}");
}

/// A regression: `results.json` printed `"pass": null` for a claim that is only reported.
#[test]
fn reproduce_prints_no_null() {
    let dir = tempfile::tempdir().unwrap();
    let report = r#"
[[expect]]
id = "small_figures"
paper = "Figures."
check = "report"
metrics = ["max_path_error_m", "time_critical_s"]
"#;
    std::fs::write(
        dir.path().join("one.toml"),
        small_scenario(&format!("{CLAIM}{report}")),
    )
    .unwrap();
    let o = dualarm(&["reproduce", "--scenarios", ".", "--out", "r"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let results = std::fs::read_to_string(dir.path().join("r/results.json")).unwrap();
    assert!(!results.contains("null"), "{results}");
    let rows: serde_json::Value = serde_json::from_str(&results).unwrap();
    assert_eq!(rows[1]["pass"], "reported");
    assert_eq!(rows[0]["pass"], true);
    // A summary holds no null either (the critical times of a run where no joint became critical
    // are absent).
    let summary = std::fs::read_to_string(dir.path().join("r/one/summary.json")).unwrap();
    assert!(!summary.contains("null"), "{summary}");
}

#[cfg(not(feature = "mujoco"))]
#[test]
fn a_physics_scenario_without_the_feature_fails_naming_robot_model_and_the_feature() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let out = std::env::temp_dir().join(format!("dualarm-cli-mujoco-{}", std::process::id()));
    let o = dualarm(
        &[
            "run",
            "scenarios/mujoco/caseB.toml",
            "--out",
            out.to_str().unwrap(),
        ],
        &root,
    );
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("robot.model") && e.contains("--features mujoco") && e.contains("caseB.toml"),
        "{e}"
    );
    assert!(!out.join("summary.json").exists() && !out.join("log.csv").exists());
}

#[cfg(feature = "mujoco")]
#[test]
fn a_physics_run_writes_the_internal_wrench_columns_and_keys() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = std::env::temp_dir().join(format!("dualarm-cli-mujoco-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Case A under MuJoCo, shortened to 2 s.
    let text = std::fs::read_to_string(root.join("scenarios/mujoco/caseA.toml"))
        .unwrap()
        .replace("duration_s = 100.0", "duration_s = 2.0")
        .replace("../../models/", &format!("{}/", models().display()));
    let text = text[..text.find("[[expect]]").unwrap()].to_string();
    let file = dir.join("short.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("run");
    let o = dualarm(
        &[
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let log = std::fs::read_to_string(out.join("log.csv")).unwrap();
    // The internal wrench after `critical`, then (Case A keeps hard bounds by default) the
    // bounds' columns.
    assert!(log.lines().next().unwrap().ends_with(
        ",critical,int_force_n,int_axial_n,int_shear_n,int_torque_nm,int_twist_nm,int_bending_nm,\
         bounds_active,at_edge,level1_scale,level2_scale"
    ));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["robot"], "mujoco");
    assert!(summary["max_internal_force_n"].as_f64().unwrap() >= 0.0);
    assert_eq!(summary["physics_warnings"], 0);
    std::fs::remove_dir_all(&dir).ok();
}

/// An error prints each cause once: a model that cannot be read was the scenario error's line
/// followed by two `caused by` lines repeating it (docs/scenarios.md shows the one line).
#[test]
fn an_error_says_its_causes_once() {
    let dir = tempfile::tempdir().unwrap();
    let text = small_scenario("").replacen(
        &format!("model = \"{}\"", models().join("planar3r.toml").display()),
        "model = \"./no_such_arm.toml\"",
        1,
    );
    std::fs::write(dir.path().join("case.toml"), text).unwrap();
    let o = dualarm(&["run", "case.toml", "--out", "out"], dir.path());
    assert_eq!(o.status.code(), Some(1));
    let text = stderr(&o);
    assert!(
        text.starts_with(
            "error: scenario file case.toml: arms.a.model (line 6): cannot read model file"
        ),
        "{text}"
    );
    assert_eq!(text.lines().count(), 1, "{text}");
    assert_eq!(
        text.matches("No such file or directory").count(),
        1,
        "{text}"
    );
}
