//! Output directories that change all at once.
//!
//! A command writes its whole output into a fresh sibling of the target directory
//! (`.NAME.dualarm-PID.tmp`, beside `NAME`), flushes every file to disk, and only then puts it in
//! place with one rename (on Linux an atomic exchange with the old directory, which is removed
//! afterwards). Whatever happens meanwhile (an error, a kill, a power cut), the target is either
//! the old complete output or the new complete one, never a mix: a new `log.csv` cannot end up
//! beside an old `summary.json`, nor a report beside runs it does not describe.
//!
//! The promise needs, and the code does: each file `fsync`ed before the rename, each staged
//! directory `fsync`ed (so its entries are on disk), and the parent `fsync`ed after the rename (so
//! the new name is). Leftovers of killed commands (staged or old directories whose process is gone)
//! are removed by the next command that writes beside them.
//!
//! A target is only ever replaced when it holds nothing but outputs of the same kind: an existing
//! directory with other files in it is refused, so that `--out .` cannot delete a user's files.

use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

/// The files of a run directory (`dualarm run`).
pub const LOG_FILE: &str = "log.csv";
/// See [`LOG_FILE`].
pub const SUMMARY_FILE: &str = "summary.json";
/// What `dualarm plot RUN_DIR` writes into a run directory by default.
const FIGURES_DIR: &str = "figures";
/// The files of a reproduce directory besides its run directories.
pub const RESULTS_FILES: [&str; 3] = ["results.md", "results.json", "report.html"];

/// What a target directory holds, as far as replacing it is concerned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `dualarm run`: `log.csv`, `summary.json` and perhaps `figures/`.
    Run,
    /// `dualarm reproduce`: results, report and run directories.
    Reproduce,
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
    /// a run only with `force`), removes leftovers of killed commands beside it and creates the
    /// fresh sibling to write into.
    pub fn new(target: &Path, kind: Kind, force: bool) -> Result<Staging> {
        let name = target
            .file_name()
            .with_context(|| {
                format!(
                    "output {} is replaced as a whole and needs a directory name of its own \
                     (not `.`, `..` or `/`): e.g. --out out/run",
                    target.display()
                )
            })?
            .to_string_lossy()
            .into_owned();
        check_target(target, kind, force)?;
        let parent = parent_of(target);
        fs::create_dir_all(&parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
        remove_leftovers(&parent, &name);
        let dir = parent.join(format!(".{name}.dualarm-{}.tmp", std::process::id()));
        if dir.exists() {
            fs::remove_dir_all(&dir).with_context(|| format!("cannot remove {}", dir.display()))?;
        }
        fs::create_dir(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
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

    /// Puts the staged directory in place of the target, durably.
    pub fn commit(mut self) -> Result<()> {
        sync_tree(&self.dir).with_context(|| format!("cannot flush {}", self.dir.display()))?;
        let parent = parent_of(&self.target);
        let context = || format!("cannot move the output into {}", self.target.display());
        if self.target.exists() {
            if exchange(&self.dir, &self.target).is_ok() {
                // The old output is now at the staged path.
                sync_dir(&parent).with_context(context)?;
                self.committed = true;
                let _ = fs::remove_dir_all(&self.dir);
                return Ok(());
            }
            // No atomic exchange here: move the old one aside first. A kill between the two
            // renames leaves no target, never a mixed one, and both halves for the next command
            // to remove.
            let old = self.dir.with_extension("old");
            fs::rename(&self.target, &old).with_context(context)?;
            fs::rename(&self.dir, &self.target).with_context(context)?;
            sync_dir(&parent).with_context(context)?;
            self.committed = true;
            let _ = fs::remove_dir_all(&old);
            return Ok(());
        }
        fs::rename(&self.dir, &self.target).with_context(context)?;
        sync_dir(&parent).with_context(context)?;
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
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    (|| -> std::io::Result<()> {
        let mut f = File::create(path)?;
        f.write_all(bytes)?;
        f.sync_all()
    })()
    .with_context(|| format!("cannot write {}", path.display()))
}

/// Flushes a file written by someone else (the report) to disk.
pub fn sync_file(path: &Path) -> Result<()> {
    File::open(path)
        .and_then(|f| f.sync_all())
        .with_context(|| format!("cannot flush {}", path.display()))
}

/// Whether an entry is a leftover temporary file of ours (`.log.csv.123.tmp`, `.report.html.123.tmp`).
fn is_temporary(name: &str) -> bool {
    name.starts_with('.') && name.ends_with(".tmp")
}

/// The entries of `dir` that an output of `kind` does not write, sorted.
fn foreign_entries(dir: &Path, kind: Kind) -> Result<Vec<String>> {
    let mut foreign = Vec::new();
    for entry in fs::read_dir(dir).with_context(|| format!("cannot list {}", dir.display()))? {
        let entry = entry.with_context(|| format!("cannot list {}", dir.display()))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        let ours = is_temporary(&name)
            || match kind {
                Kind::Run => {
                    (!is_dir && (name == LOG_FILE || name == SUMMARY_FILE))
                        || (is_dir && name == FIGURES_DIR)
                }
                Kind::Reproduce => {
                    (!is_dir && RESULTS_FILES.contains(&name.as_str()))
                        || (is_dir && foreign_entries(&entry.path(), Kind::Run)?.is_empty())
                }
            };
        if !ours {
            foreign.push(name);
        }
    }
    foreign.sort();
    Ok(foreign)
}

fn check_target(target: &Path, kind: Kind, force: bool) -> Result<()> {
    if !target.exists() {
        return Ok(());
    }
    if !target.is_dir() {
        bail!("output {} exists and is not a directory", target.display());
    }
    let existing: Vec<&str> = [LOG_FILE, SUMMARY_FILE]
        .into_iter()
        .filter(|f| target.join(f).exists())
        .collect();
    if kind == Kind::Reproduce && !existing.is_empty() {
        bail!(
            "{} holds the output of `dualarm run` ({}); choose another --out for reproduce",
            target.display(),
            existing.join(", ")
        );
    }
    let foreign = foreign_entries(target, kind)?;
    if !foreign.is_empty() {
        bail!(
            "output directory {} holds files that dualarm did not write ({}); it is replaced as a \
             whole, so choose another --out (an absent or empty directory)",
            target.display(),
            foreign.join(", ")
        );
    }
    if kind == Kind::Run && !existing.is_empty() && !force {
        bail!(
            "output directory {} holds another run ({}); choose another --out or pass --force to \
             overwrite it",
            target.display(),
            existing.join(", ")
        );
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
}
