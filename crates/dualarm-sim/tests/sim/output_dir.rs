//! `run_into_dir`: a run written into a directory that changes all at once (what `dualarm run`,
//! each case of `dualarm reproduce` and the Python package's `run_scenario(out=...)` call). The
//! kills mid-run are tested on the binary (crates/dualarm-cli/tests/cli/interrupted_runs.rs).

use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use dualarm::controller::StepOutcome;
use dualarm_sim::scenario::{RobotResponse, Scenario};
use dualarm_sim::sim::output::{LOG_FILE, SUMMARY_FILE};
use dualarm_sim::sim::{no_progress, run_into_dir, run_summary, OutputError, SimError};

use crate::scenario_files::base;

fn scenario() -> Scenario {
    Scenario::parse(&base(), Path::new("out.toml")).unwrap()
}

/// Every file under `dir` by its path relative to `dir`, with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                let bytes = std::fs::read(&path).unwrap();
                out.insert(path.strip_prefix(root).unwrap().to_path_buf(), bytes);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// A progress callback that stops the run (Ctrl-C in Python) leaves the directory as it was and
/// nothing beside it, and says where it stopped; at the last call too (a caller that stops gets no
/// output, whenever it asks).
#[test]
fn a_run_stopped_by_its_progress_callback_writes_nothing() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("out");
    // 3 001 steps: the callback is asked after 1 000, 2 000 and at the end.
    let long = Scenario::parse(
        &base()
            .replace("duration_s = 1.0", "duration_s = 3.0")
            .replace("period_s = 0.01", "period_s = 0.001"),
        Path::new("long.toml"),
    )
    .unwrap();
    run_into_dir(&scenario(), &target, false, &mut no_progress).unwrap();
    let before = snapshot(&target);
    let mut calls = Vec::new();
    let e = run_into_dir(&long, &target, true, &mut |done, total| {
        calls.push((done, total));
        if done >= 2000 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap_err();
    assert_eq!(calls, [(1000, 3001), (2000, 3001)]);
    match e {
        SimError::Stopped { done, total, .. } => assert_eq!((done, total), (2000, 3001)),
        other => panic!("not a stop: {other}"),
    }
    assert!(
        e.to_string()
            .contains("stopped after 2000 of 3001 steps; nothing is written"),
        "{e}"
    );
    assert_eq!(snapshot(&target), before);
    assert_eq!(names(root.path()), ["out"]);
    let e = run_into_dir(&long, &target, true, &mut |done, total| {
        if done == total {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })
    .unwrap_err();
    assert!(
        matches!(
            e,
            SimError::Stopped {
                done: 3001,
                total: 3001,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(snapshot(&target), before);
    assert_eq!(names(root.path()), ["out"]);
    // Going on at every call writes the run.
    let outcome = run_into_dir(&long, &target, true, &mut no_progress).unwrap();
    assert_eq!(outcome.summary.steps, 3001);
    assert_ne!(snapshot(&target), before);
}

fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    n.sort();
    n
}

#[test]
fn a_run_into_a_directory_writes_its_log_and_its_summary_and_nothing_else() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("nested/out");
    let scenario = scenario();
    let mut calls = Vec::new();
    let outcome = run_into_dir(&scenario, &target, false, &mut |done, total| {
        calls.push((done, total));
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(calls.last(), Some(&(101, 101)));
    assert_eq!(outcome.first_failed, None);
    assert_eq!(outcome.summary.failed_steps, 0);
    // The summary written is the one returned, and the one of a run without a log.
    let written = std::fs::read_to_string(target.join(SUMMARY_FILE)).unwrap();
    let json = |s| serde_json::to_string_pretty(s).unwrap();
    assert_eq!(written, format!("{}\n", json(&outcome.summary)));
    assert_eq!(
        json(&outcome.summary),
        json(&run_summary(&scenario).unwrap())
    );
    // A header and one row per step (the base logs every step).
    let log = std::fs::read_to_string(target.join(LOG_FILE)).unwrap();
    assert!(log.starts_with("time_s,qa1,"), "{log}");
    assert_eq!(log.lines().count(), 1 + 101);
    assert_eq!(names(&target), [LOG_FILE, SUMMARY_FILE]);
    // No staged or old directory is left beside it.
    assert_eq!(names(&root.path().join("nested")), ["out"]);
}

#[test]
fn another_run_is_replaced_only_when_forced() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("out");
    let scenario = scenario();
    run_into_dir(&scenario, &target, false, &mut no_progress).unwrap();
    std::fs::create_dir(target.join("figures")).unwrap();
    std::fs::write(target.join("figures/fig.svg"), "<svg/>").unwrap();
    let old = snapshot(&target);
    match run_into_dir(&scenario, &target, false, &mut no_progress) {
        Err(SimError::Output(e @ OutputError::HoldsAnotherRun { .. })) => {
            let OutputError::HoldsAnotherRun { path, files } = &e else {
                unreachable!()
            };
            assert_eq!(path, &target);
            assert_eq!(files, &[LOG_FILE, SUMMARY_FILE]);
            assert!(e.to_string().contains(&target.display().to_string()), "{e}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    assert_eq!(snapshot(&target), old);
    // Forced: the new run replaces the old one whole, its figures with it.
    run_into_dir(&scenario, &target, true, &mut no_progress).unwrap();
    assert_eq!(names(&target), [LOG_FILE, SUMMARY_FILE]);
    assert_eq!(names(root.path()), ["out"]);
    // A user's file in the target: never replaced, even when forced.
    std::fs::write(target.join("notes.txt"), "mine").unwrap();
    let e = run_into_dir(&scenario, &target, true, &mut no_progress).unwrap_err();
    assert!(
        matches!(&e, SimError::Output(OutputError::HoldsForeignFiles { files, .. }) if files == &["notes.txt"]),
        "{e}"
    );
    assert!(target.join("notes.txt").exists() && target.join(LOG_FILE).exists());
}

#[test]
fn a_summary_with_a_non_finite_number_is_an_error_and_nothing_is_written() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("out");
    run_into_dir(&scenario(), &target, false, &mut no_progress).unwrap();
    let old = snapshot(&target);
    // No file can give such a summary any more; a scenario spoiled after validation can (the
    // summary reports the scenario's duration).
    let mut spoiled = scenario();
    spoiled.duration_s = f64::INFINITY;
    let e = run_into_dir(&spoiled, &target, true, &mut no_progress).unwrap_err();
    match &e {
        SimError::NonFiniteSummary { key, value, .. } => {
            assert_eq!((key.as_str(), *value), ("duration_s", f64::INFINITY));
        }
        other => panic!("expected a non-finite summary, got {other:?}"),
    }
    let message = e.to_string();
    assert!(
        message.contains("duration_s is inf") && message.contains("no summary is written"),
        "{message}"
    );
    // The old run is whole, and neither the new log nor a staged directory is left.
    assert_eq!(snapshot(&target), old);
    assert_eq!(names(root.path()), ["out"]);
    // Nor into a fresh directory.
    let fresh = root.path().join("fresh");
    assert!(run_into_dir(&spoiled, &fresh, false, &mut no_progress).is_err());
    assert!(!fresh.exists());
}

#[test]
fn a_run_with_failed_steps_is_written_and_names_the_first() {
    // As in bad_input.rs: infinite sensor noise on arm A makes the controller refuse every step.
    let text = base().replace(
        "model = \"ideal\"",
        "model = \"hardware\"\n[robot.a]\nnoise_std = 0.001",
    );
    let mut scenario = Scenario::parse(&text, Path::new("failing.toml")).unwrap();
    let RobotResponse::Hardware(hardware) = &mut scenario.response else {
        panic!("hardware")
    };
    hardware.arms[0].noise_std = f64::INFINITY;
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("out");
    let outcome = run_into_dir(&scenario, &target, false, &mut no_progress).unwrap();
    let first = outcome.first_failed.unwrap();
    assert_eq!(
        (first.index, first.outcome),
        (0, StepOutcome::NonFiniteInput)
    );
    assert_eq!(outcome.summary.failed_steps, outcome.summary.steps);
    // Whether such a run fails is the caller's rule; the run is written either way.
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(target.join(SUMMARY_FILE)).unwrap()).unwrap();
    assert_eq!(written["failed_steps"], outcome.summary.steps);
}

#[test]
fn a_diverging_run_leaves_the_target_as_it_was() {
    let root = tempfile::tempdir().unwrap();
    let target = root.path().join("out");
    run_into_dir(&scenario(), &target, false, &mut no_progress).unwrap();
    let old = snapshot(&target);
    // As in bad_input.rs: a huge repulsion with the speed bound lifted.
    let mut diverging = scenario();
    diverging.controller.joint_limits[1].as_mut().unwrap().gain = 1e6;
    diverging.initial_joints[1] = 3.0;
    diverging.controller.max_joint_speed = 1e12;
    diverging.controller.bounds = None;
    let e = run_into_dir(&diverging, &target, true, &mut no_progress).unwrap_err();
    assert!(matches!(e, SimError::Diverged { .. }), "{e}");
    assert_eq!(snapshot(&target), old);
    assert_eq!(names(root.path()), ["out"]);
}
