//! Runs killed part way. A run directory, and a reproduce directory,
//! change all at once: after a kill they hold the old complete output, and the next command
//! leaves nothing of the killed one behind.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::run_cli::{dualarm, small_scenario, stderr, CLAIM};

/// Every file under `dir`, by its path relative to `dir`, with its bytes. While a run is writing
/// (the polls of [`kill_when`]) a file or directory listed may be gone (renamed, swapped, removed)
/// before it is read: it is left out, as if listed a moment later.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Vec<u8>>) {
        let gone = |e: &std::io::Error| e.kind() == std::io::ErrorKind::NotFound;
        let entries = match std::fs::read_dir(dir) {
            Err(e) if gone(&e) => return,
            entries => entries.unwrap(),
        };
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                match std::fs::read(&path) {
                    Err(e) if gone(&e) => {}
                    bytes => {
                        let bytes = bytes.unwrap();
                        out.insert(path.strip_prefix(root).unwrap().to_path_buf(), bytes);
                    }
                }
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// `dir` holds exactly the files of `old`, byte for byte; the message lists what differs.
fn assert_unchanged(dir: &Path, old: &BTreeMap<PathBuf, Vec<u8>>, what: &str) {
    let now = snapshot(dir);
    let differing: Vec<String> = old
        .keys()
        .chain(now.keys())
        .filter(|p| old.get(*p) != now.get(*p))
        .map(|p| p.display().to_string())
        .collect();
    assert!(
        differing.is_empty(),
        "{what}: {differing:?} changed, appeared or went"
    );
}

fn names(dir: &Path) -> Vec<String> {
    let mut n: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    n.sort();
    n
}

fn spawn(args: &[&str], cwd: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_dualarm"))
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// Waits (at most 30 s) until `ready` holds, then kills `child`; panics if it ended first.
fn kill_when(mut child: Child, what: &str, ready: impl Fn() -> bool) {
    let start = Instant::now();
    while !ready() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("{what}: ended ({status}) before it could be interrupted");
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "{what}: never ready"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap();
    child.wait().unwrap();
}

/// Some file under `dir` (at any depth) is named `name` and was not in `before`.
fn new_file_named(dir: &Path, name: &str, before: &BTreeMap<PathBuf, Vec<u8>>) -> bool {
    snapshot(dir).iter().any(|(path, bytes)| {
        path.file_name().is_some_and(|n| n == name) && before.get(path) != Some(bytes)
    })
}

/// One million steps, logged every 100th: a few seconds, a few megabytes.
fn long_scenario() -> String {
    small_scenario("[log]\nevery_steps = 100")
        .replace("duration_s = 1.0", "duration_s = 1000.0")
        .replace("period_s = 0.01", "period_s = 0.001")
}

#[test]
fn a_killed_forced_rerun_leaves_the_old_run_whole_and_no_leftovers() {
    // The log was renamed into place before the summary (a kill in between left the new log
    // beside the old summary), and every kill left a `.log.csv.<pid>.tmp` behind.
    let root = tempfile::tempdir().unwrap();
    let work = root.path();
    std::fs::write(work.join("short.toml"), small_scenario("")).unwrap();
    std::fs::write(work.join("long.toml"), long_scenario()).unwrap();
    let o = dualarm(&["run", "short.toml", "--out", "out"], work);
    assert!(o.status.success(), "{}", stderr(&o));
    let old = snapshot(&work.join("out"));
    let before = snapshot(work);

    // Killed early (as soon as it writes), and later (with part of a log written).
    for min_log_bytes in [0, 200_000] {
        let child = spawn(&["run", "long.toml", "--out", "out", "--force"], work);
        kill_when(child, "the long run", || {
            snapshot(work).iter().any(|(path, bytes)| {
                path.file_name().is_some_and(|n| n == "log.csv")
                    && before.get(path) != Some(bytes)
                    && bytes.len() >= min_log_bytes
            })
        });
        assert_unchanged(&work.join("out"), &old, "the old run");
    }

    // The next run replaces the old one and removes what the killed ones left.
    let o = dualarm(&["run", "short.toml", "--out", "out", "--force"], work);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(names(work), ["long.toml", "out", "short.toml"]);
    assert_eq!(names(&work.join("out")), ["log.csv", "summary.json"]);
}

#[test]
fn an_interrupted_reproduce_leaves_results_that_describe_the_runs_beside_them() {
    // After an interrupted rerun, results.md and report.html still said 0 FAIL beside a
    // rewritten case summary with a crossed limit.
    let root = tempfile::tempdir().unwrap();
    let work = root.path();
    let scenarios = work.join("scenarios");
    std::fs::create_dir(&scenarios).unwrap();
    let write_cases = |first: String, second: String| {
        std::fs::write(scenarios.join("a_first.toml"), first).unwrap();
        std::fs::write(scenarios.join("b_second.toml"), second).unwrap();
    };
    let args = [
        "reproduce",
        "--scenarios",
        "scenarios",
        "--out",
        "out/reproduce",
    ];
    write_cases(small_scenario(CLAIM), small_scenario(""));
    let o = dualarm(&args, work);
    assert!(o.status.success(), "{}", stderr(&o));
    let old = snapshot(&work.join("out/reproduce"));
    assert!(old.contains_key(Path::new("report.html")));

    // The rerun: the first case now crosses its limit (no repulsion, a long push towards it) and
    // fails its claim; the second is long. Killed once the first case's new summary exists.
    let crossing = small_scenario(&CLAIM.replace("max = 1e-6", "max = 1e-30"))
        .replace("gain = 20.0", "gain = 0.0")
        .replace("velocity = [0.01, 0.0]", "velocity = [0.3, 0.0]");
    write_cases(crossing, long_scenario());
    let before = snapshot(work);
    let child = spawn(&args, work);
    kill_when(child, "the rerun", || {
        new_file_named(work, "summary.json", &before)
    });
    assert_unchanged(&work.join("out/reproduce"), &old, "the reproduce directory");

    // A complete rerun replaces it whole, and reports the failure beside the run that failed.
    write_cases(
        small_scenario(&CLAIM.replace("max = 1e-6", "max = 1e-30")),
        small_scenario(""),
    );
    let o = dualarm(&args, work);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(names(&work.join("out")), ["reproduce"]);
    let results = std::fs::read_to_string(work.join("out/reproduce/results.md")).unwrap();
    assert!(results.contains("**FAIL**"), "{results}");
    assert_eq!(
        names(&work.join("out/reproduce")),
        [
            "a_first",
            "b_second",
            "report.html",
            "results.json",
            "results.md"
        ]
    );
}
