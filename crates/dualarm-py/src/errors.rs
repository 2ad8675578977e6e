//! The `dualarm.Error` hierarchy (all `ValueError`s) and the conversions from the library's errors.
//!
//! Every exception carries the message the CLI would print (naming the file and the key path) and,
//! as attributes, `path` (the file, or `None`) and `key` (the key path, or `None`).

use std::path::Path;

use dualarm::kinematics::KinematicsError;
use dualarm::model::ModelError as LibModelError;
use dualarm_sim::scenario::ScenarioError as LibScenarioError;
use dualarm_sim::sim::{OutputError as LibOutputError, SimError};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::{create_exception, PyErr};

create_exception!(
    dualarm,
    Error,
    PyValueError,
    "Base of every dualarm error (a ValueError). Attributes: `path` (the file concerned, or None) \
     and `key` (the key path in it, such as `joints[2].alpha`, or None)."
);
create_exception!(
    dualarm,
    ModelError,
    Error,
    "A model file (DH table in TOML, or URDF) that cannot be read, parsed or built into a chain; \
     the message names the file and the key path or element."
);
create_exception!(
    dualarm,
    ScenarioError,
    Error,
    "A scenario file that cannot be read or validated, or a run that cannot be done; the message \
     names the file and the key path."
);
create_exception!(
    dualarm,
    InputError,
    Error,
    "An argument that does not fit: an array of the wrong shape, a non-finite joint value, a base \
     pose that is not a rigid transform, an unknown arm. (A wrong type or dtype is a TypeError.)"
);
create_exception!(
    dualarm,
    ConfigError,
    Error,
    "A stack of tasks, a joint limit or a controller option that makes no controller; the message \
     names the task, joint or field."
);
create_exception!(
    dualarm,
    OutputError,
    Error,
    "An output directory that cannot be replaced by the run (it holds another run, or files that \
     are not part of a run, or is a file), or a file of the run that cannot be written."
);

/// An exception of type `T` with `message` and the attributes `path` and `key`.
fn with_location<T: pyo3::PyTypeInfo>(
    message: String,
    path: Option<&Path>,
    key: Option<&str>,
) -> PyErr {
    Python::attach(|py| {
        let err = PyErr::new::<T, _>(message);
        let value = err.value(py);
        let path = path.map(|p| p.display().to_string());
        // Setting attributes on a fresh exception instance cannot fail; if it did, the exception
        // still carries its message.
        let _ = value.setattr("path", path);
        let _ = value.setattr("key", key);
        err
    })
}

/// An [`InputError`] with no file.
pub fn input_error(message: impl Into<String>) -> PyErr {
    with_location::<InputError>(message.into(), None, None)
}

/// A [`ConfigError`] with no file.
pub fn config_error(message: impl Into<String>) -> PyErr {
    with_location::<ConfigError>(message.into(), None, None)
}

/// A model file's error; `path` is the file the caller asked for, named in the message when the
/// library's message does not (errors about the chain name the model only).
pub fn model_error(error: &LibModelError, path: &Path) -> PyErr {
    let key = match error {
        LibModelError::Toml { key, .. } => Some(key.as_str()),
        _ => None,
    };
    let message = error.to_string();
    let shown = path.display().to_string();
    let message = if message.contains(&shown) {
        message
    } else {
        format!("model file {shown}: {message}")
    };
    with_location::<ModelError>(message, Some(path), key)
}

/// A scenario file's error.
pub fn scenario_error(error: &LibScenarioError) -> PyErr {
    let path = match error {
        LibScenarioError::Io { path, .. }
        | LibScenarioError::Invalid { path, .. }
        | LibScenarioError::Model { path, .. }
        | LibScenarioError::InverseKinematics { path, .. } => path.as_path(),
    };
    with_location::<ScenarioError>(error.to_string(), Some(path), error.key())
}

/// An output directory's error: the library's message (naming the path) with how to get past it
/// in Python, or with its cause.
pub fn output_error(error: &LibOutputError) -> PyErr {
    let mut message = error.to_string();
    match error {
        LibOutputError::NoName { .. } => message.push_str(": e.g. out=\"out/run\""),
        LibOutputError::HoldsAnotherRun { .. } => {
            message.push_str("; choose another `out` or pass `force=True` to overwrite it");
        }
        LibOutputError::HoldsForeignFiles { .. } => {
            message.push_str(
                ": move them out of it, or choose another `out` (an absent or empty directory)",
            );
        }
        // Reproduce directories are the CLI's only.
        LibOutputError::HoldsARun { .. } | LibOutputError::NotADirectory { .. } => {}
        LibOutputError::Io { .. } => {
            let mut cause = std::error::Error::source(error);
            while let Some(c) = cause {
                message.push_str(&format!(": {c}"));
                cause = c.source();
            }
        }
    }
    with_location::<OutputError>(message, Some(error.path()), None)
}

/// A run's error; `scenario` is the scenario file.
pub fn sim_error(error: &SimError, scenario: &Path) -> PyErr {
    match error {
        SimError::Scenario(e) => scenario_error(e),
        SimError::Output(e) => output_error(e),
        SimError::Controller { .. }
        | SimError::Target { .. }
        | SimError::Log(_)
        | SimError::Diverged { .. }
        | SimError::NonFiniteSummary { .. }
        | SimError::Stopped { .. }
        | SimError::Physics { .. } => with_location::<ScenarioError>(
            format!("scenario file {}: {error}", scenario.display()),
            Some(scenario),
            None,
        ),
    }
}

/// A joint vector that does not fit a model; `name` is the argument (`q`).
pub fn kinematics_error(error: &KinematicsError, name: &str) -> PyErr {
    match error {
        KinematicsError::NonFinite { joint } => input_error(format!(
            "{name}[{}] (joint {joint}) is not finite",
            joint - 1
        )),
        KinematicsError::WrongLength { .. } => input_error(format!("{name}: {error}")),
    }
}
