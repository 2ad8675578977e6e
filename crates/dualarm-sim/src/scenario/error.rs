//! Errors of scenario files, and notes on values that load but may not do what was meant: every
//! message names the file and the key path.

use std::path::PathBuf;

use dualarm::model::ModelError;

/// A scenario file that cannot be read, does not fit the schema, or holds a value that makes no
/// run. Each message names the file, the key path (`arms.b.joint_limits[0].lower_threshold`) and
/// the key's line (or its table's, for a missing key), and, where there is a choice, the valid
/// ones.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A key or value that does not fit the schema, or a value out of its range.
    #[error("scenario file {path}: {key}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The key path.
        key: String,
        /// What is wrong, with the valid choices and the line (`(line 12)`).
        message: String,
    },
    /// A model file that cannot be loaded.
    #[error("scenario file {path}: {key}{}: {source}", at_line(*line))]
    Model {
        /// The scenario file.
        path: PathBuf,
        /// The key path of the model (`arms.a.model`).
        key: String,
        /// The line of the key in the scenario file.
        line: Option<usize>,
        /// The model's error (boxed: it is large).
        source: Box<ModelError>,
    },
    /// An initial tool pose that inverse kinematics could not reach.
    #[error(
        "scenario file {path}: {key}{}: inverse kinematics did not converge after {iterations} iterations \
         (remaining error {position_error_m:.3e} m, {orientation_error_rad:.3e} rad); \
         the pose may be out of reach: try another ik_seed or give initial_joints", at_line(*line)
    )]
    InverseKinematics {
        /// The file.
        path: PathBuf,
        /// The key path of the target.
        key: String,
        /// The line of the key in the scenario file.
        line: Option<usize>,
        /// Iterations done.
        iterations: usize,
        /// Remaining position error over the solved rows (m).
        position_error_m: f64,
        /// Remaining orientation error over the solved rows (rad).
        orientation_error_rad: f64,
    },
}

/// A value that loads and runs, but may not do what was meant (a segment that ends after the
/// run, a component the arms cannot move that no task controls): said once, when the file is
/// loaded (`dualarm run`, `dualarm reproduce` and `dualarm check` print each on stderr as
/// `note: …`). The message names the file, the key path and the key's line, as a
/// [`ScenarioError`] does.
#[derive(Clone, Debug, PartialEq)]
pub struct Note {
    /// The file.
    pub path: PathBuf,
    /// The key path.
    pub key: String,
    /// What the value does, with the line (`(line 12)`).
    pub message: String,
}

impl std::fmt::Display for Note {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "scenario file {}: {}: {}",
            self.path.display(),
            self.key,
            self.message
        )
    }
}

impl Note {
    pub(crate) fn new(
        path: &std::path::Path,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> Note {
        Note {
            path: path.to_path_buf(),
            key: key.into(),
            message: message.into(),
        }
    }

    /// The same note with the line of its key from `lines`.
    pub(crate) fn located(self, lines: &dualarm::files::KeyLines) -> Note {
        Note {
            message: lines.annotate(&self.key, &self.message),
            ..self
        }
    }
}

/// ` (line N)`, after a key path.
fn at_line(line: Option<usize>) -> String {
    line.map(|l| format!(" (line {l})")).unwrap_or_default()
}

impl ScenarioError {
    pub(crate) fn invalid(
        path: &std::path::Path,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> ScenarioError {
        ScenarioError::Invalid {
            path: path.to_path_buf(),
            key: key.into(),
            message: message.into(),
        }
    }

    /// The same error with the line of its key from `lines` (unless it has one).
    pub(crate) fn located(self, lines: &dualarm::files::KeyLines) -> ScenarioError {
        match self {
            ScenarioError::Invalid { path, key, message } => ScenarioError::Invalid {
                message: lines.annotate(&key, &message),
                path,
                key,
            },
            ScenarioError::Model {
                path,
                key,
                line: None,
                source,
            } => ScenarioError::Model {
                line: lines.line(&key),
                path,
                key,
                source,
            },
            ScenarioError::InverseKinematics {
                path,
                key,
                line: None,
                iterations,
                position_error_m,
                orientation_error_rad,
            } => ScenarioError::InverseKinematics {
                line: lines.line(&key),
                path,
                key,
                iterations,
                position_error_m,
                orientation_error_rad,
            },
            other => other,
        }
    }

    /// The key path the error names, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            ScenarioError::Io { .. } => None,
            ScenarioError::Invalid { key, .. }
            | ScenarioError::Model { key, .. }
            | ScenarioError::InverseKinematics { key, .. } => Some(key),
        }
    }
}
