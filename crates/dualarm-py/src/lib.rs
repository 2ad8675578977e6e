//! # dualarm-py
//!
//! The Python package `dualarm`: the [`dualarm`] library's models, kinematics and relative
//! kinematics, and [`dualarm_sim`]'s scenario runs, from Python with numpy arrays in and out.
//! This crate builds the extension module `dualarm._dualarm` (PyO3, abi3 for CPython ≥ 3.9);
//! `python/dualarm` is the package around it (re-exports, type stubs). Build and install it with
//! `pip install crates/dualarm-py` (maturin is its PEP 517 backend); its tests are
//! `crates/dualarm-py/tests/*.py` (pytest).
//!
//! * `load_model(path, base_link=None, tip_link=None)` → [`model::Model`]: `dof`, joint names and
//!   ranges, `kinematics(q)` → [`model::Kinematics`] (`position` (3,), `rotation` (3, 3),
//!   `jacobian` (6, n), base frame, rows `[v; ω]`).
//! * [`rig::Rig`]`(models, bases=None, names=None)`: arms placed in the world;
//!   `relative(q, arm=1, master=0)` → [`rig::Relative`] (eq. 2-4).
//! * `run_scenario(path, out=None, force=False)` → the summary as a dict, the GIL released.
//! * Errors: [`errors::Error`] (a `ValueError`) and its subclasses, naming the file and key path.
//!
//! Conventions are the library's ([`dualarm::spatial`]): SI units, twists `[v; ω]`, Jacobians in
//! the frame their name says.

pub mod arrays;
pub mod controller;
pub mod errors;
pub mod model;
pub mod rig;
pub mod scenario;

use pyo3::prelude::*;

/// The native part of the dualarm package (import `dualarm`, not this module).
#[pymodule]
fn _dualarm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(model::load_model, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::load_scenario, m)?)?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<model::Model>()?;
    m.add_class::<model::Kinematics>()?;
    m.add_class::<rig::Rig>()?;
    m.add_class::<rig::Relative>()?;
    m.add_class::<controller::Task>()?;
    m.add_class::<controller::JointLimit>()?;
    m.add_class::<controller::JointLimits>()?;
    m.add_class::<controller::JointBound>()?;
    m.add_class::<controller::JointBounds>()?;
    m.add_class::<controller::BoundsStatus>()?;
    m.add_class::<controller::Controller>()?;
    m.add_class::<controller::StepStatus>()?;
    m.add_class::<controller::LevelStatus>()?;
    m.add("Error", py.get_type::<errors::Error>())?;
    m.add("ModelError", py.get_type::<errors::ModelError>())?;
    m.add("ScenarioError", py.get_type::<errors::ScenarioError>())?;
    m.add("InputError", py.get_type::<errors::InputError>())?;
    m.add("OutputError", py.get_type::<errors::OutputError>())?;
    m.add("ConfigError", py.get_type::<errors::ConfigError>())?;
    Ok(())
}
