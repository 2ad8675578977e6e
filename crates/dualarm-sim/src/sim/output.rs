//! A run written into a directory (`log.csv` and `summary.json`), as `dualarm run` and the Python
//! package's `run_scenario(path, out=...)` do: a directory that holds another run is refused unless
//! overwriting is allowed, and every file is written through a temporary file renamed when complete,
//! so a file is either absent, the previous one, or whole (never half a result).

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::scenario::Scenario;
use crate::sim::{CsvLog, SimError, Simulation, Summary};

/// The log of a run in its directory.
pub const LOG_FILE: &str = "log.csv";
/// The summary of a run in its directory (the JSON of [`Summary`], pretty-printed, one final
/// newline).
pub const SUMMARY_FILE: &str = "summary.json";

/// An output directory that cannot take a run, or a file that cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output path exists and is a file.
    #[error("output {} exists and is not a directory", path.display())]
    NotADirectory {
        /// The path.
        path: PathBuf,
    },
    /// The directory holds files of another run and overwriting was not allowed.
    #[error("output directory {} holds another run ({})", path.display(), files.join(", "))]
    HoldsAnotherRun {
        /// The directory.
        path: PathBuf,
        /// The run's files found there.
        files: Vec<String>,
    },
    /// The directory could not be created.
    #[error("cannot create {}: {source}", path.display())]
    Create {
        /// The directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// Refuses a directory that holds another run (a [`LOG_FILE`] or a [`SUMMARY_FILE`]) unless
/// `overwrite`; creates it (and its parents) if missing.
pub fn prepare_output_dir(dir: &Path, overwrite: bool) -> Result<(), OutputError> {
    if dir.exists() && !dir.is_dir() {
        return Err(OutputError::NotADirectory {
            path: dir.to_path_buf(),
        });
    }
    let files: Vec<String> = [LOG_FILE, SUMMARY_FILE]
        .into_iter()
        .filter(|f| dir.join(f).exists())
        .map(String::from)
        .collect();
    if !files.is_empty() && !overwrite {
        return Err(OutputError::HoldsAnotherRun {
            path: dir.to_path_buf(),
            files,
        });
    }
    fs::create_dir_all(dir).map_err(|source| OutputError::Create {
        path: dir.to_path_buf(),
        source,
    })
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename, so that
/// `path` is either absent, the old file, or complete.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let tmp = temporary_name(path);
    let result = (|| -> std::io::Result<()> {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    result.map_err(|source| {
        let _ = fs::remove_file(&tmp);
        OutputError::Write {
            path: path.to_path_buf(),
            source,
        }
    })
}

/// `dir/.NAME.PID.tmp`: hidden, and distinct per process.
fn temporary_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Runs `scenario` into `dir`, which [`prepare_output_dir`] has prepared: the log through a
/// temporary file renamed when the run is complete, then the summary, written atomically.
/// `progress(done, total)` is called as in [`Simulation::run`]. On an error no temporary file is
/// left behind.
pub fn run_into_dir(
    scenario: &Scenario,
    dir: &Path,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Summary, SimError> {
    let mut sim = Simulation::new(scenario)?;
    let log_path = dir.join(LOG_FILE);
    let log_tmp = temporary_name(&log_path);
    let write_error = |source| {
        SimError::Output(OutputError::Write {
            path: log_path.clone(),
            source,
        })
    };
    let file = File::create(&log_tmp).map_err(write_error)?;
    let result = (|| -> Result<Summary, SimError> {
        let mut log =
            CsvLog::new(BufWriter::with_capacity(1 << 20, file), scenario).map_err(write_error)?;
        let summary = sim.run(Some(&mut log), progress).map_err(|e| match e {
            SimError::Log(source) => write_error(source),
            other => other,
        })?;
        let file = log
            .into_inner()
            .into_inner()
            .map_err(|e| write_error(e.into_error()))?;
        file.sync_all().map_err(write_error)?;
        fs::rename(&log_tmp, &log_path).map_err(write_error)?;
        Ok(summary)
    })();
    let summary = result.inspect_err(|_| {
        let _ = fs::remove_file(&log_tmp);
    })?;
    // Serialising a summary (numbers, strings, lists) cannot fail; the error is mapped, not
    // unwrapped, so that nothing here can panic.
    let json = serde_json::to_string_pretty(&summary).map_err(|e| {
        SimError::Output(OutputError::Write {
            path: dir.join(SUMMARY_FILE),
            source: e.into(),
        })
    })?;
    write_atomically(&dir.join(SUMMARY_FILE), format!("{json}\n").as_bytes())?;
    Ok(summary)
}
