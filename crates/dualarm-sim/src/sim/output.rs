//! Output directories that change all at once, and a run written into one ([`run_into_dir`]:
//! `dualarm run`, each case of `dualarm reproduce`, the Python package's
//! `run_scenario(path, out=...)`).
//!
//! A command writes its whole output into a fresh sibling of the target directory
//! (`.NAME.dualarm-PID.tmp`, beside `NAME`: a [`Staging`]), flushes every file to disk, and only
//! then puts it in place with one rename (on Linux an atomic exchange with the old directory,
//! which is removed afterwards). Whatever happens meanwhile (an error, a kill, a power cut), the
//! target is either the old complete output or the new complete one, never a mix: a new `log.csv`
//! cannot end up beside an old `summary.json`, nor a report beside runs it does not describe.
//!
//! The promise needs, and the code does: each file `fsync`ed before the rename ([`write_file`],
//! [`sync_file`]), each staged directory `fsync`ed (so its entries are on disk), and the parent
//! `fsync`ed after the rename (so the new name is). Leftovers of killed commands (staged or old
//! directories whose process is gone) are removed by the next command that writes beside them.
//!
//! A target is only ever replaced when it holds nothing but outputs of the same [`Kind`]: an
//! existing directory with other files in it is refused, so that an output path of `.` or of a
//! user's folder cannot delete the user's files. A run's figures (`figures/`, or the files of
//! [`FIGURE_STEMS`] that `dualarm plot DIR --out DIR` writes beside the log) are part of its
//! output: replaced with it, and, like the run, only when forcing.
//!
//! Errors are [`OutputError`]s naming the path; their messages name no command-line flag, so that
//! the CLI and the Python package can each add how to get past them (`--force`, `force=True`).

use std::fmt;
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use crate::scenario::Scenario;
use crate::sim::{CsvLog, FailedStep, SimError, Simulation, Summary};

/// The log of a run in its directory ([`CsvLog`]).
pub const LOG_FILE: &str = "log.csv";
/// The summary of a run in its directory (the JSON of [`Summary`], pretty-printed, one final
/// newline).
pub const SUMMARY_FILE: &str = "summary.json";
/// The figures of a run in its directory (what `dualarm plot RUN_DIR` writes by default): they go
/// with the run they describe when it is replaced.
pub const FIGURES_DIR: &str = "figures";
/// The figures `dualarm plot` draws of a run, by file stem; each is written as `<stem>.svg` and
/// `<stem>.png`, into [`FIGURES_DIR`] or wherever `--out` says. Written straight into the run
/// directory (`dualarm plot DIR --out DIR`) they are part of the run's output like
/// [`FIGURES_DIR`]: they go with the run they describe when it is replaced.
pub const FIGURE_STEMS: [&str; 8] = [
    "fig2a_activation",
    "fig3_arms",
    "fig4_joint_space",
    "fig5_cartesian_paths",
    "fig6_joint_velocities",
    "fig9_errors",
    "fig10_joint_limits",
    "internal_wrench",
];
/// The files of a reproduce directory besides its run directories.
pub const RESULTS_FILES: [&str; 3] = ["results.md", "results.json", "report.html"];

/// Whether `name` is the file of a figure of a run (`<stem>.svg` or `<stem>.png` for a stem of
/// [`FIGURE_STEMS`]).
pub fn is_figure_file(name: &str) -> bool {
    name.strip_suffix(".svg")
        .or_else(|| name.strip_suffix(".png"))
        .is_some_and(|stem| FIGURE_STEMS.contains(&stem))
}

/// What a target directory holds, as far as replacing it is concerned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A run ([`run_into_dir`], `dualarm run`): [`LOG_FILE`], [`SUMMARY_FILE`] and perhaps its
    /// figures ([`FIGURES_DIR`], or the files of [`FIGURE_STEMS`] beside the log).
    Run,
    /// `dualarm reproduce`: [`RESULTS_FILES`] and run directories.
    Reproduce,
}

/// `a run`, `a reproduce output`: what the messages say a target may hold.
impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Kind::Run => "a run",
            Kind::Reproduce => "a reproduce output",
        })
    }
}

/// What a file-system call that failed was doing, as its message says it (`cannot create …`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Operation {
    /// Creating a file or a directory.
    Create,
    /// Removing a directory (a leftover, or the old output).
    Remove,
    /// Listing a directory's entries.
    List,
    /// Writing a file.
    Write,
    /// Flushing a file or a directory to disk (`fsync`).
    Flush,
    /// Renaming the staged directory into the target's place.
    Move,
}

impl fmt::Display for Operation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Operation::Create => "create",
            Operation::Remove => "remove",
            Operation::List => "list",
            Operation::Write => "write",
            Operation::Flush => "flush",
            Operation::Move => "move the output into",
        })
    }
}

/// An output directory that cannot be replaced, or a file-system call that failed; each names
/// the path.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The target has no name of its own (`.`, `..`, `/`): there is no sibling to stage it in,
    /// nor a name to rename it to.
    #[error(
        "output {} is replaced as a whole and needs a directory name of its own (not `.`, `..` \
         or `/`)",
        path.display()
    )]
    NoName {
        /// The target.
        path: PathBuf,
    },
    /// The target exists and is not a directory.
    #[error("output {} exists and is not a directory", path.display())]
    NotADirectory {
        /// The target.
        path: PathBuf,
    },
    /// A [`Kind::Reproduce`] target holds the files of a single run.
    #[error("{} holds the output of `dualarm run` ({})", path.display(), files.join(", "))]
    HoldsARun {
        /// The target.
        path: PathBuf,
        /// The run's files found there.
        files: Vec<String>,
    },
    /// The target holds entries that are no part of an output of its kind: replacing it would
    /// delete them.
    #[error(
        "output directory {} holds files that are not part of {kind} ({}); it is replaced as a \
         whole, which would delete them",
        path.display(),
        files.join(", ")
    )]
    HoldsForeignFiles {
        /// The target.
        path: PathBuf,
        /// What the target may hold.
        kind: Kind,
        /// Those entries, sorted.
        files: Vec<String>,
    },
    /// A [`Kind::Run`] target holds another run (or the figures of one) and overwriting was not
    /// allowed.
    #[error("output directory {} holds another run ({})", path.display(), files.join(", "))]
    HoldsAnotherRun {
        /// The target.
        path: PathBuf,
        /// The run's files found there: [`LOG_FILE`] and [`SUMMARY_FILE`] if there, else its
        /// figures ([`FIGURES_DIR`], the files of [`FIGURE_STEMS`]), sorted.
        files: Vec<String>,
    },
    /// A file-system call failed.
    #[error("cannot {operation} {}", path.display())]
    Io {
        /// What it was doing.
        operation: Operation,
        /// The file or directory.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

impl OutputError {
    /// The path the error is about (the target, or the file or directory of a failed call).
    pub fn path(&self) -> &Path {
        match self {
            OutputError::NoName { path }
            | OutputError::NotADirectory { path }
            | OutputError::HoldsARun { path, .. }
            | OutputError::HoldsForeignFiles { path, .. }
            | OutputError::HoldsAnotherRun { path, .. }
            | OutputError::Io { path, .. } => path,
        }
    }
}

/// `map_err` for a failed call on `path`.
fn io_error(operation: Operation, path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        operation,
        path: path.to_path_buf(),
        source,
    }
}

/// A directory being written, put in place of its target by [`Staging::commit`] and removed if
/// dropped before.
pub struct Staging {
    target: PathBuf,
    dir: PathBuf,
    committed: bool,
}

impl Staging {
    /// Checks that `target` may be replaced (absent, empty, or holding only outputs of `kind`;
    /// another run, or the figures of one, only with `force`), removes leftovers of killed commands beside it and creates
    /// the fresh sibling to write into (and the target's parents if missing).
    pub fn new(target: &Path, kind: Kind, force: bool) -> Result<Staging, OutputError> {
        let name = target
            .file_name()
            .ok_or_else(|| OutputError::NoName {
                path: target.to_path_buf(),
            })?
            .to_string_lossy()
            .into_owned();
        check_target(target, kind, force)?;
        let parent = parent_of(target);
        fs::create_dir_all(&parent).map_err(io_error(Operation::Create, &parent))?;
        remove_leftovers(&parent, &name);
        let dir = parent.join(format!(".{name}.dualarm-{}.tmp", std::process::id()));
        if dir.exists() {
            fs::remove_dir_all(&dir).map_err(io_error(Operation::Remove, &dir))?;
        }
        fs::create_dir(&dir).map_err(io_error(Operation::Create, &dir))?;
        Ok(Staging {
            target: target.to_path_buf(),
            dir,
            committed: false,
        })
    }

    /// The directory to write into.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// Puts the staged directory in place of the target, durably. Files written into it must
    /// have been flushed ([`write_file`], [`sync_file`]); its directories are flushed here.
    pub fn commit(mut self) -> Result<(), OutputError> {
        sync_tree(&self.dir).map_err(io_error(Operation::Flush, &self.dir))?;
        let parent = parent_of(&self.target);
        let moved = io_error(Operation::Move, &self.target);
        if self.target.exists() {
            if exchange(&self.dir, &self.target).is_ok() {
                // The old output is now at the staged path.
                sync_dir(&parent).map_err(moved)?;
                self.committed = true;
                let _ = fs::remove_dir_all(&self.dir);
                return Ok(());
            }
            // No atomic exchange here: move the old one aside first. A kill between the two
            // renames leaves no target, never a mixed one, and both halves for the next command
            // to remove.
            let old = self.dir.with_extension("old");
            let result = fs::rename(&self.target, &old)
                .and_then(|()| fs::rename(&self.dir, &self.target))
                .and_then(|()| sync_dir(&parent));
            result.map_err(moved)?;
            self.committed = true;
            let _ = fs::remove_dir_all(&old);
            return Ok(());
        }
        fs::rename(&self.dir, &self.target)
            .and_then(|()| sync_dir(&parent))
            .map_err(moved)?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.dir);
        }
    }
}

fn parent_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes `bytes` to a new file at `path` and flushes it to disk.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    (|| -> std::io::Result<()> {
        let mut f = File::create(path)?;
        f.write_all(bytes)?;
        f.sync_all()
    })()
    .map_err(io_error(Operation::Write, path))
}

/// Flushes a file written by someone else (the report) to disk.
pub fn sync_file(path: &Path) -> Result<(), OutputError> {
    File::open(path)
        .and_then(|f| f.sync_all())
        .map_err(io_error(Operation::Flush, path))
}

/// What [`run_into_dir`] produced.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// The run's summary (every number finite), as written to [`SUMMARY_FILE`].
    pub summary: Summary,
    /// The first step whose controller outcome was not `Ok`, if any failed
    /// ([`Summary::failed_steps`] counts them). A run with failed steps is still written; whether
    /// it is a failure is the caller's rule.
    pub first_failed: Option<FailedStep>,
}

/// Runs `scenario` into the directory `target` through a [`Staging`] of [`Kind::Run`]: the whole
/// run ([`LOG_FILE`], then [`SUMMARY_FILE`], each flushed to disk) is written into the staged
/// sibling and put in place of `target` only when complete, so `target` is the old run or the new
/// one, whatever happens. `target` is refused if it holds another run (unless `force`), or
/// anything else ([`Staging::new`]).
///
/// A summary with a number that is not finite is an error, [`SimError::NonFiniteSummary`], and
/// nothing is written (JSON would print it as `null`); so is a run that diverges. On any error
/// `target` is left as it was and nothing is left beside it. `progress(done, total)` is called as
/// in [`Simulation::run`]; if it stops the run, that is the error [`SimError::Stopped`].
pub fn run_into_dir(
    scenario: &Scenario,
    target: &Path,
    force: bool,
    progress: &mut dyn FnMut(usize, usize) -> ControlFlow<()>,
) -> Result<RunOutcome, SimError> {
    let staging = Staging::new(target, Kind::Run, force)?;
    let outcome = write_run(scenario, staging.path(), progress)?;
    staging.commit()?;
    Ok(outcome)
}

/// Runs `scenario`, writing [`LOG_FILE`] and [`SUMMARY_FILE`] into the fresh directory `dir`.
fn write_run(
    scenario: &Scenario,
    dir: &Path,
    progress: &mut dyn FnMut(usize, usize) -> ControlFlow<()>,
) -> Result<RunOutcome, SimError> {
    let mut sim = Simulation::new(scenario)?;
    let log_path = dir.join(LOG_FILE);
    let file = File::create(&log_path).map_err(io_error(Operation::Create, &log_path))?;
    let mut log = CsvLog::new(BufWriter::with_capacity(1 << 20, file), scenario)
        .map_err(io_error(Operation::Write, &log_path))?;
    let summary = sim.run(Some(&mut log), progress).map_err(|e| match e {
        SimError::Log(source) => io_error(Operation::Write, &log_path)(source).into(),
        other => other,
    })?;
    log.into_inner()
        .into_inner()
        .map_err(|e| e.into_error())
        .and_then(|f| f.sync_all())
        .map_err(io_error(Operation::Write, &log_path))?;
    summary.ensure_finite()?;
    let summary_path = dir.join(SUMMARY_FILE);
    // Serialising a summary (finite numbers, strings, lists) cannot fail; the error is mapped,
    // not unwrapped, so that nothing here can panic.
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| io_error(Operation::Write, &summary_path)(e.into()))?;
    write_file(&summary_path, format!("{json}\n").as_bytes())?;
    Ok(RunOutcome {
        first_failed: sim.first_failed_step(),
        summary,
    })
}

/// Whether an entry is a leftover temporary file or directory of ours (`.NAME.dualarm-PID.tmp`,
/// or the `.log.csv.PID.tmp` of older versions).
fn is_temporary(name: &str) -> bool {
    name.starts_with('.') && name.ends_with(".tmp")
}

/// Whether an entry of a run directory is part of the run: its log, its summary, its figures.
fn is_run_entry(name: &str, is_dir: bool) -> bool {
    if is_dir {
        name == FIGURES_DIR
    } else {
        name == LOG_FILE || name == SUMMARY_FILE || is_figure_file(name)
    }
}

/// The entries of `dir`, leftovers of killed commands aside, sorted and split into those an output
/// of `kind` writes and the others (foreign: replacing `dir` would delete them).
fn entries(dir: &Path, kind: Kind) -> Result<(Vec<String>, Vec<String>), OutputError> {
    let (mut ours, mut foreign) = (Vec::new(), Vec::new());
    for entry in fs::read_dir(dir).map_err(io_error(Operation::List, dir))? {
        let entry = entry.map_err(io_error(Operation::List, dir))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if is_temporary(&name) {
            continue;
        }
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        let is_ours = match kind {
            Kind::Run => is_run_entry(&name, is_dir),
            Kind::Reproduce => {
                (!is_dir && RESULTS_FILES.contains(&name.as_str()))
                    || (is_dir && entries(&entry.path(), Kind::Run)?.1.is_empty())
            }
        };
        if is_ours {
            ours.push(name);
        } else {
            foreign.push(name);
        }
    }
    ours.sort();
    foreign.sort();
    Ok((ours, foreign))
}

fn check_target(target: &Path, kind: Kind, force: bool) -> Result<(), OutputError> {
    if !target.exists() {
        return Ok(());
    }
    let path = || target.to_path_buf();
    if !target.is_dir() {
        return Err(OutputError::NotADirectory { path: path() });
    }
    let existing: Vec<String> = [LOG_FILE, SUMMARY_FILE]
        .into_iter()
        .filter(|f| target.join(f).exists())
        .map(String::from)
        .collect();
    if kind == Kind::Reproduce && !existing.is_empty() {
        return Err(OutputError::HoldsARun {
            path: path(),
            files: existing,
        });
    }
    let (ours, foreign) = entries(target, kind)?;
    if !foreign.is_empty() {
        return Err(OutputError::HoldsForeignFiles {
            path: path(),
            kind,
            files: foreign,
        });
    }
    if kind == Kind::Run && !force {
        // A run, or only the figures of one (`dualarm plot RUN --out DIR`): both are replaced
        // only when forced. The message names the log and the summary if there, else what is.
        let files = if existing.is_empty() { ours } else { existing };
        if !files.is_empty() {
            return Err(OutputError::HoldsAnotherRun {
                path: path(),
                files,
            });
        }
    }
    Ok(())
}

/// Removes `.NAME.dualarm-PID.tmp` and `.NAME.dualarm-PID.old` in `parent` whose process is gone.
fn remove_leftovers(parent: &Path, name: &str) {
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    let prefix = format!(".{name}.dualarm-");
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = file_name.strip_prefix(&prefix) else {
            continue;
        };
        let Some(pid) = rest
            .strip_suffix(".tmp")
            .or_else(|| rest.strip_suffix(".old"))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if pid != std::process::id() && !process_alive(pid) {
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}

#[cfg(unix)]
fn process_alive(pid: u32) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return false;
    };
    // SAFETY: kill with signal 0 only checks whether the process exists; it has no other effect.
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

#[cfg(not(unix))]
fn process_alive(_pid: u32) -> bool {
    // Without a way to ask, keep the leftover: removing a live command's output would be worse.
    true
}

/// Atomically exchanges two existing paths (Linux `renameat2(RENAME_EXCHANGE)`).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let a = CString::new(a.as_os_str().as_bytes())?;
    let b = CString::new(b.as_os_str().as_bytes())?;
    // SAFETY: both are valid NUL-terminated paths that outlive the call; AT_FDCWD resolves them
    // like rename(2) does.
    let r = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> std::io::Result<()> {
    Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
}

/// Flushes a directory's entries to disk.
fn sync_dir(dir: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        File::open(dir)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}

/// Flushes every directory of a tree (files are flushed when written).
fn sync_tree(dir: &Path) -> std::io::Result<()> {
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        if entry.file_type()?.is_dir() {
            sync_tree(&entry.path())?;
        }
    }
    sync_dir(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut n: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        n.sort();
        n
    }

    #[test]
    fn a_commit_replaces_the_whole_directory_and_leaves_nothing_beside_it() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("out");
        for round in 0..3 {
            let staging = Staging::new(&target, Kind::Run, true).unwrap();
            write_file(
                &staging.path().join(LOG_FILE),
                format!("{round}").as_bytes(),
            )
            .unwrap();
            if round == 0 {
                fs::create_dir(staging.path().join(FIGURES_DIR)).unwrap();
            }
            write_file(&staging.path().join(SUMMARY_FILE), b"{}").unwrap();
            staging.commit().unwrap();
            assert_eq!(
                fs::read_to_string(target.join(LOG_FILE)).unwrap(),
                round.to_string()
            );
            // The old run's figures went with it.
            assert_eq!(target.join(FIGURES_DIR).exists(), round == 0);
            assert_eq!(names(root.path()), ["out"]);
        }
    }

    #[test]
    fn a_dropped_staging_leaves_the_target_as_it_was() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("out");
        fs::create_dir(&target).unwrap();
        write_file(&target.join(SUMMARY_FILE), b"old").unwrap();
        {
            let staging = Staging::new(&target, Kind::Run, true).unwrap();
            write_file(&staging.path().join(SUMMARY_FILE), b"new").unwrap();
        }
        assert_eq!(
            fs::read_to_string(target.join(SUMMARY_FILE)).unwrap(),
            "old"
        );
        assert_eq!(names(root.path()), ["out"]);
    }

    #[cfg(unix)]
    #[test]
    fn leftovers_of_dead_processes_are_removed_and_live_ones_kept() {
        let root = tempfile::tempdir().unwrap();
        // No process has pid 4194304 + 1 (above Linux's pid_max).
        let dead = root.path().join(".out.dualarm-4194305.tmp");
        let dead_old = root.path().join(".out.dualarm-4194305.old");
        // This test's parent process is alive.
        let live = root.path().join(format!(
            ".out.dualarm-{}.tmp",
            std::os::unix::process::parent_id()
        ));
        let other = root.path().join(".other.dualarm-4194305.tmp");
        for d in [&dead, &dead_old, &live, &other] {
            fs::create_dir(d).unwrap();
        }
        let staging = Staging::new(&root.path().join("out"), Kind::Run, false).unwrap();
        assert!(!dead.exists() && !dead_old.exists());
        assert!(live.exists() && other.exists());
        drop(staging);
    }

    #[test]
    fn a_directory_with_other_files_is_never_replaced() {
        let root = tempfile::tempdir().unwrap();
        write_file(&root.path().join("notes.txt"), b"mine").unwrap();
        write_file(&root.path().join(SUMMARY_FILE), b"{}").unwrap();
        let e = Staging::new(root.path(), Kind::Run, true).err().unwrap();
        assert!(
            matches!(&e, OutputError::HoldsForeignFiles { files, .. } if files == &["notes.txt"]),
            "{e}"
        );
        assert!(e.to_string().contains("notes.txt"), "{e}");
        // A reproduce directory: results and run directories only.
        let out = root.path().join("repro");
        fs::create_dir_all(out.join("case1/figures")).unwrap();
        write_file(&out.join("case1").join(LOG_FILE), b"").unwrap();
        write_file(&out.join("results.md"), b"").unwrap();
        assert!(Staging::new(&out, Kind::Reproduce, false).is_ok());
        write_file(&out.join("case1/extra.csv"), b"").unwrap();
        let e = Staging::new(&out, Kind::Reproduce, false).err().unwrap();
        assert!(e.to_string().contains("case1"), "{e}");
    }

    /// A regression: `dualarm run --force` refused a run directory holding the figures that
    /// `dualarm plot DIR --out DIR` wrote into it, saying that dualarm did not write them.
    #[test]
    fn a_run_s_figures_beside_its_log_go_with_it_only_when_forced() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("out");
        fs::create_dir_all(target.join(FIGURES_DIR)).unwrap();
        for name in [LOG_FILE, SUMMARY_FILE, "fig9_errors.svg", "fig9_errors.png"] {
            write_file(&target.join(name), b"old").unwrap();
        }
        let e = Staging::new(&target, Kind::Run, false).err().unwrap();
        assert!(
            matches!(&e, OutputError::HoldsAnotherRun { files, .. } if files == &[LOG_FILE, SUMMARY_FILE]),
            "{e}"
        );
        let staging = Staging::new(&target, Kind::Run, true).unwrap();
        write_file(&staging.path().join(LOG_FILE), b"new").unwrap();
        staging.commit().unwrap();
        assert_eq!(names(&target), [LOG_FILE]);

        // Figures alone (`dualarm plot RUN --out DIR`) are a run's output too: replaced only when
        // forced, never silently.
        let figures = root.path().join("figs");
        fs::create_dir(&figures).unwrap();
        for stem in FIGURE_STEMS {
            write_file(&figures.join(format!("{stem}.svg")), b"").unwrap();
            write_file(&figures.join(format!("{stem}.png")), b"").unwrap();
        }
        let e = Staging::new(&figures, Kind::Run, false).err().unwrap();
        assert!(
            matches!(&e, OutputError::HoldsAnotherRun { files, .. } if files.len() == 16),
            "{e}"
        );
        assert!(e.to_string().contains("fig10_joint_limits.png"), "{e}");
        assert!(Staging::new(&figures, Kind::Run, true).is_ok());

        // A report, or a file merely named like a figure, is not part of a run: refused even when
        // forced, and the message says what it is not part of.
        for name in ["report.html", "fig9_errors.pdf", "fig11.svg"] {
            let dir = root.path().join(format!("with-{name}"));
            fs::create_dir(&dir).unwrap();
            write_file(&dir.join(LOG_FILE), b"").unwrap();
            write_file(&dir.join(name), b"").unwrap();
            let e = Staging::new(&dir, Kind::Run, true).err().unwrap();
            assert!(
                matches!(&e, OutputError::HoldsForeignFiles { kind: Kind::Run, files, .. } if files == &[name]),
                "{e}"
            );
            let message = e.to_string();
            assert!(
                message.contains(&format!("holds files that are not part of a run ({name})"))
                    && message.contains("would delete them")
                    && !message.contains("did not write"),
                "{message}"
            );
        }
    }

    #[test]
    fn refusals_name_the_target() {
        let root = tempfile::tempdir().unwrap();
        let file = root.path().join("file");
        write_file(&file, b"x").unwrap();
        let run = root.path().join("run");
        fs::create_dir(&run).unwrap();
        write_file(&run.join(LOG_FILE), b"").unwrap();
        for (target, kind, force, expected) in [
            (
                Path::new("."),
                Kind::Run,
                true,
                "needs a directory name of its own",
            ),
            (
                Path::new("/"),
                Kind::Run,
                true,
                "needs a directory name of its own",
            ),
            (
                file.as_path(),
                Kind::Run,
                true,
                "exists and is not a directory",
            ),
            (
                run.as_path(),
                Kind::Run,
                false,
                "holds another run (log.csv)",
            ),
            (
                run.as_path(),
                Kind::Reproduce,
                true,
                "holds the output of `dualarm run` (log.csv)",
            ),
        ] {
            let e = Staging::new(target, kind, force).err().unwrap();
            assert_eq!(e.path(), target);
            let message = e.to_string();
            assert!(
                message.contains(&target.display().to_string()) && message.contains(expected),
                "{message}"
            );
        }
        assert!(Staging::new(&run, Kind::Run, true).is_ok());
        // A failed call names its path and keeps its cause.
        let e = write_file(&root.path().join("absent/x"), b"").unwrap_err();
        assert!(e.to_string().starts_with("cannot write ") && e.to_string().ends_with("x"));
        assert!(std::error::Error::source(&e).is_some());
    }
}
