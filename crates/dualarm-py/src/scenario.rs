//! `dualarm.run_scenario`: a scenario file run to the end with the GIL released.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use dualarm::controller::CooperativeConfig;
use dualarm_sim::scenario::{Scenario, ScenarioError};
use dualarm_sim::sim::{run_into_dir, SimError, Simulation, Summary};
use pyo3::prelude::*;

use crate::errors::{scenario_error, sim_error};

/// What can go wrong in a run, carried out of the GIL-free section and turned into an exception
/// once the GIL is held again.
enum RunError {
    Scenario(ScenarioError),
    Sim(SimError),
}

/// Runs the scenario at `path`; its notes (what loads but may not do what was meant) go into
/// `notes`, to be warned of once the GIL is held again.
fn run(
    path: &Path,
    out: Option<&Path>,
    force: bool,
    progress: &mut dyn FnMut(usize, usize) -> ControlFlow<()>,
    notes: &mut Vec<String>,
) -> Result<Summary, RunError> {
    let scenario = Scenario::load(path).map_err(RunError::Scenario)?;
    notes.extend(scenario.notes.iter().map(ToString::to_string));
    match out {
        None => {
            let mut sim = Simulation::new(&scenario).map_err(RunError::Sim)?;
            let summary = sim
                .run::<std::io::Sink>(None, progress)
                .map_err(RunError::Sim)?;
            // As with `out`: a number that is not finite would reach Python as None.
            summary.ensure_finite().map_err(RunError::Sim)?;
            Ok(summary)
        }
        Some(dir) => run_into_dir(&scenario, dir, force, progress)
            .map(|outcome| outcome.summary)
            .map_err(RunError::Sim),
    }
}

/// Runs a scenario file (see the repository's `docs/scenarios.md`) to the end and returns its
/// summary, the keys and values of `summary.json` (`dualarm run`), with the GIL released while it
/// runs (other Python threads go on).
///
/// Args:
///     path: the scenario file (str or os.PathLike); relative model paths in it are relative to it.
///     out: a directory to write the run into, as `dualarm run --out`: `log.csv` and
///         `summary.json`, written beside it (`.NAME.dualarm-PID.tmp`), flushed to disk and put in
///         its place when complete, so that `out` is the old run or the new one, never a mix, even
///         if the process is killed. The directory is replaced as a whole: it must be absent, empty
///         or hold only a run (`log.csv`, `summary.json`, its figures: `figures/` or those
///         `dualarm plot` writes beside the log). Default: write nothing.
///     force: overwrite a directory that holds another run (or the figures of one).
///     progress: a callable `progress(done, total)` (steps, the initial state included), called
///         every 1000 steps and once at the end, e.g. to drive a progress bar. Whatever it raises
///         stops the run and is raised, as is KeyboardInterrupt (Ctrl-C, checked at the same
///         times, with or without `progress`, the last one included); `out` is then left as it
///         was.
///
/// Returns:
///     dict: the summary, e.g. `max_relative_position_error_m` (m),
///     `max_relative_orientation_error_rad` (rad), `max_path_error_m` (m), `failed_steps`,
///     `joint_limits` (a list of dicts, one per limited joint); values equal `summary.json`'s bit
///     for bit.
///
/// Raises:
///     dualarm.ScenarioError: the scenario (or a model it names) cannot be read or validated; the
///         message names the file and the key path, as do the `path` and `key` attributes.
///     dualarm.OutputError: `out` holds another run (and not `force`), holds files that are not
///         part of a run, is a file, has no name of its own (`.`), or cannot be written; the
///         message and the `path` attribute name it.
///     dualarm.ScenarioError: also when the run diverges, or its summary would hold a number that
///         is not finite (then nothing is written).
#[pyfunction]
#[pyo3(signature = (path, out = None, force = false, progress = None))]
pub fn run_scenario(
    py: Python<'_>,
    path: PathBuf,
    out: Option<PathBuf>,
    force: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<Py<PyAny>> {
    // The run holds no GIL; every 1000 steps it takes it back to look for Ctrl-C and to call
    // `progress`. What either raises stops the run and is raised here.
    let mut raised: Option<PyErr> = None;
    let mut notes = Vec::new();
    let result = py.detach(|| {
        let progress = &mut |done, total| {
            Python::attach(|py| {
                let called = py.check_signals().and_then(|()| match &progress {
                    Some(f) => f.call1(py, (done, total)).map(drop),
                    None => Ok(()),
                });
                match called {
                    Ok(()) => ControlFlow::Continue(()),
                    Err(e) => {
                        raised = Some(e);
                        ControlFlow::Break(())
                    }
                }
            })
        };
        run(&path, out.as_deref(), force, progress, &mut notes)
    });
    warn_notes(py, &notes)?;
    if let Some(e) = raised {
        return Err(e);
    }
    let summary = result.map_err(|e| match e {
        RunError::Scenario(e) => scenario_error(&e),
        RunError::Sim(e) => sim_error(&e, &path),
    })?;
    // Through JSON text and Python's own parser: the same keys in the same order as summary.json,
    // and the same numbers (serde_json writes the shortest text that reads back to the same f64).
    let text = serde_json::to_string(&summary).map_err(|e| {
        pyo3::exceptions::PyRuntimeError::new_err(format!("cannot serialise the summary: {e}"))
    })?;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// Each of a scenario's notes as a `UserWarning` (what `dualarm run` prints as `note: ...`); an
/// error where the warnings filter turns them into errors.
fn warn_notes(py: Python<'_>, notes: &[String]) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    for note in notes {
        let text = std::ffi::CString::new(format!("note: {note}"))
            .unwrap_or_else(|_| c"note: (a note with a NUL byte)".to_owned());
        PyErr::warn(py, category.as_any(), &text, 1)?;
    }
    Ok(())
}

/// A pose (4, 4) and a twist (6,).
type PoseAndTwist<'py> = (
    Bound<'py, numpy::PyArray2<f64>>,
    Bound<'py, numpy::PyArray1<f64>>,
);

/// A scenario file loaded and validated (`dualarm.load_scenario`): its rig, the paper's stack as
/// the simulator builds it, the initial joint positions and the master arm's reference trajectory,
/// so that a loop written in Python can run what `run_scenario` runs.
///
/// Attributes:
///     name, path: the scenario's name and file.
///     period_s: the control period Δt (s); steps: the number of periods; duration_s: their time.
///     robot: `"ideal"` (`q_{k+1} = q_k + q̇_k·Δt`, exact sensing) or `"hardware"` (a model of the
///         arms' low-level controllers, which only `run_scenario` simulates).
///     initial_q: (dof,) the initial joint positions, arms stacked (rad or m).
///     master: the master arm's name; master_task: its tool-pose task, whose target follows
///         `reference(t)`; relative_targets: the held arms' relative-pose tasks and their targets.
#[pyclass(module = "dualarm", name = "Scenario")]
pub struct PyScenario {
    scenario: Scenario,
    cursor: usize,
}

impl PyScenario {
    /// The held arms and their desired relative poses.
    fn held(&self) -> impl Iterator<Item = (usize, dualarm::spatial::Pose)> + '_ {
        self.scenario
            .held_arms()
            .filter_map(|arm| self.scenario.references.relative[arm].map(|pose| (arm, pose)))
    }
}

#[pymethods]
impl PyScenario {
    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.scenario.name
    }
    /// The scenario file.
    #[getter]
    fn path(&self) -> String {
        self.scenario.path.display().to_string()
    }
    /// The control period Δt (s).
    #[getter]
    fn period_s(&self) -> f64 {
        self.scenario.period_s
    }
    /// The number of control periods (a run evaluates `steps + 1` states).
    #[getter]
    fn steps(&self) -> usize {
        self.scenario.steps
    }
    /// The simulated time `steps · period_s` (s).
    #[getter]
    fn duration_s(&self) -> f64 {
        self.scenario.duration_s
    }
    /// One log row every this many steps (and the last).
    #[getter]
    fn log_every_steps(&self) -> usize {
        self.scenario.log_every_steps
    }
    /// `"ideal"`, `"hardware"` or `"mujoco"`.
    #[getter]
    fn robot(&self) -> &'static str {
        self.scenario.response.name()
    }
    /// The initial joint positions, arms stacked (rad or m).
    #[getter]
    fn initial_q<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        crate::arrays::new_vector(py, &self.scenario.initial_joints)
    }
    /// The scenario's rig (arms in the alphabetical order of their names), a new `dualarm.Rig`.
    #[getter]
    fn rig(&self) -> crate::rig::Rig {
        crate::rig::Rig::from_rig(self.scenario.rig.clone())
    }
    /// The master arm's name (its tool follows the trajectory).
    #[getter]
    fn master(&self) -> String {
        self.scenario
            .rig
            .name(self.scenario.master)
            .unwrap_or("?")
            .to_string()
    }
    /// The name of the master's tool-pose task (level 2).
    #[getter]
    fn master_task(&self) -> String {
        self.scenario
            .controller
            .master_task_name(&self.scenario.rig)
    }
    /// The held arms' relative-pose tasks (level 1) and their targets, held: a dict from task
    /// name to the (4, 4) pose of the arm's tool in the master's tool frame (m).
    #[getter]
    fn relative_targets<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, pyo3::types::PyDict>> {
        let d = pyo3::types::PyDict::new(py);
        for (arm, pose) in self.held() {
            d.set_item(
                CooperativeConfig::relative_task_name(&self.scenario.rig, arm),
                crate::arrays::pose_matrix(py, &pose),
            )?;
        }
        Ok(d)
    }

    /// What the file asks that loads but may not do what was meant (a reference segment that ends
    /// after the run, a target out of a planar rig's plane, ...), each naming the file, the key and
    /// its line: the `note: ...` lines `dualarm run` prints, warned of (UserWarning) by
    /// `load_scenario`. Empty for every shipped scenario.
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.scenario
            .notes
            .iter()
            .map(ToString::to_string)
            .collect()
    }

    /// The scenario in words, as `dualarm check` prints it: the file, the run, the arms in stacked
    /// order, the stack level by level (as the simulator builds it), the joint limits, the hard
    /// bounds and the claims.
    ///
    /// Raises:
    ///     dualarm.ScenarioError: the simulator cannot be built (e.g. a physics scenario in a build
    ///         without MuJoCo).
    fn describe(&self) -> PyResult<String> {
        Simulation::new(&self.scenario)
            .map(|sim| sim.describe())
            .map_err(|e| sim_error(&e, &self.scenario.path))
    }

    /// A new `dualarm.Controller` with the scenario's stack, built as the simulator builds it (the
    /// relative tasks' targets set; the master task's target is the caller's, see `reference`),
    /// with the scenario's hard joint bounds when it has them (`controller.hard_bounds`; see
    /// `Controller.hard_bounds`).
    ///
    /// Raises:
    ///     dualarm.ConfigError: the scenario's controller makes no stack (validation should have
    ///         caught it).
    fn controller(&self) -> PyResult<crate::controller::Controller> {
        let rig = &self.scenario.rig;
        let mut controller = self
            .scenario
            .controller
            .stack(rig)
            .and_then(|stack| dualarm::controller::Controller::new(rig, stack))
            .map_err(|e| crate::controller::stack_config_error(rig, &e))?;
        for (arm, pose) in self.held() {
            let name = CooperativeConfig::relative_task_name(rig, arm);
            let task = controller.task_id(&name).ok_or_else(|| {
                crate::errors::config_error(format!("the stack has no task {name}"))
            })?;
            controller
                .set_pose_target(task, &pose, &dualarm::spatial::Twist::zeros())
                .map_err(|e| crate::errors::config_error(format!("{name}: target: {e}")))?;
        }
        Ok(crate::controller::Controller::from_controller(controller))
    }

    /// The master's reference at time `t` (s), as the simulator sets it: `(pose, twist)`, the
    /// desired `world_from_tool` (4, 4) and the feed-forward twist `[v; ω]` (6,) in the world
    /// frame (the angular part zero: the orientation is held). Pass it as the master task's
    /// reference to `Controller.step`.
    fn reference<'py>(&mut self, py: Python<'py>, t: f64) -> PyResult<PoseAndTwist<'py>> {
        if !t.is_finite() {
            return Err(crate::errors::input_error(format!(
                "t: expected a finite time, got {t}"
            )));
        }
        let sample = self.scenario.references.master.sample(t, &mut self.cursor);
        let v = sample.velocity;
        Ok((
            crate::arrays::pose_matrix(py, &sample.pose),
            crate::arrays::new_vector(py, &[v.x, v.y, v.z, 0.0, 0.0, 0.0]),
        ))
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, {} steps of {} s)",
            self.scenario.name, self.scenario.steps, self.scenario.period_s
        )
    }
}

/// Loads and validates a scenario file (see the repository's `docs/scenarios.md`) without running
/// it: its rig, stack, initial state and references, for a control loop written in Python. Each of
/// its notes (`Scenario.notes`: what loads but may not do what was meant) is warned of as a
/// UserWarning.
///
/// Raises:
///     dualarm.ScenarioError: the file (or a model it names) cannot be read or validated; the
///         message names the file and the key path.
#[pyfunction]
pub fn load_scenario(py: Python<'_>, path: PathBuf) -> PyResult<PyScenario> {
    let scenario = py
        .detach(|| Scenario::load(&path))
        .map_err(|e| scenario_error(&e))?;
    let notes: Vec<String> = scenario.notes.iter().map(ToString::to_string).collect();
    warn_notes(py, &notes)?;
    Ok(PyScenario {
        scenario,
        cursor: 0,
    })
}
