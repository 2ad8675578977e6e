//! Scenario files: a closed TOML schema ([`schema`]) validated into a typed [`Scenario`] before the
//! first step, with errors that name the file and the key path ([`ScenarioError`]).
//!
//! A scenario holds everything a run needs: the arms placed in the world ([`Rig`]), the
//! controller's configuration ([`CooperativeConfig`], the paper's preset of the stack), the initial joint positions (given, or solved
//! by inverse kinematics, [`ik`]), the references ([`References`]: the desired relative poses, held,
//! and the master's tool trajectory), the tasks below level 2 ([`ExtraTask`]), the robot response model ([`RobotResponse`]), the duration and the
//! control period, and the paper's claims to check on the run ([`Expectation`]). `docs/scenarios.md`
//! documents every key with a complete example; [`crate::sim`] runs a scenario.
//!
//! ```no_run
//! let scenario = dualarm_sim::scenario::Scenario::load("scenarios/paper/case1_smooth.toml".as_ref())?;
//! println!("{}: {} steps of {} s", scenario.name, scenario.steps, scenario.period_s);
//! # Ok::<(), dualarm_sim::scenario::ScenarioError>(())
//! ```

mod build;
mod error;
pub mod expect;
pub mod ik;
pub mod physics;
pub mod ranges;
pub mod reference;
pub mod response;
pub mod schema;

use std::ops::RangeInclusive;
use std::path::{Path, PathBuf};

pub use error::{Note, ScenarioError};
pub use expect::{Bounds, Check, Expectation, Metric, TaskError};
pub use reference::{Profile, References, Segment, Trajectory, TrajectorySample};
pub use response::{ArmHardware, HardwareResponse, RobotResponse};

use dualarm::controller::{CooperativeConfig, JointLimit};
use dualarm::kinematics::Rig;
use dualarm::spatial::{Components, Pose};

/// A validated scenario: everything a run needs, typed.
#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    /// Name (the file's `name`, or its stem).
    pub name: String,
    /// The file's description.
    pub description: String,
    /// The scenario file.
    pub path: PathBuf,
    /// The arms in the world, in the alphabetical order of their names (the stacked joint order).
    pub rig: Rig,
    /// The master arm (its tool follows the trajectory), an index into the rig.
    pub master: usize,
    /// The controller's configuration (tasks, gains, joint limits, options).
    pub controller: CooperativeConfig,
    /// The initial joint positions, stacked in the rig's order.
    pub initial_joints: Vec<f64>,
    /// The desired relative poses and the master's trajectory.
    pub references: References,
    /// The tasks below level 2, as the summaries and logs report them.
    pub tasks: Vec<ExtraTask>,
    /// How the robots respond to commands.
    pub response: RobotResponse,
    /// Simulated time (s), `steps · period_s`.
    pub duration_s: f64,
    /// Control period Δt (s).
    pub period_s: f64,
    /// Number of control periods.
    pub steps: usize,
    /// One log row every this many steps (and the last).
    pub log_every_steps: usize,
    /// The claims checked on this run.
    pub expectations: Vec<Expectation>,
    /// How the arms are coordinated: the paper's relative task, or independent world tasks.
    pub coordination: Coordination,
    /// What the file asks that loads but may not do what was meant, in the file's order of
    /// checks; empty for every shipped scenario.
    pub notes: Vec<Note>,
}

/// How a run coordinates the two arms (`[controller] coordination`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Coordination {
    /// The paper's stack ([`CooperativeConfig`]): B's relative pose to A at level 1, A's world
    /// trajectory at level 2.
    #[default]
    Relative,
    /// No relative task: one level with each arm's own world pose task, A's on the trajectory and
    /// B's on A's desired pose composed with the desired relative pose (same rows and gains as A's),
    /// the joint-limit repulsion promoted to that level or below it — two independent controllers
    /// (`crate::sim` builds this stack).
    Independent,
}

/// A task below level 2 (`[[tasks]]`), with its (held) target.
#[derive(Clone, Debug, PartialEq)]
pub struct ExtraTask {
    /// Its name (the controller's task name too).
    pub name: String,
    /// Its level, from 0 (2 is the paper's level 3).
    pub level: usize,
    /// The arm it belongs to.
    pub arm: usize,
    /// What it controls.
    pub kind: ExtraTaskKind,
}

/// What an [`ExtraTask`] controls.
#[derive(Clone, Debug, PartialEq)]
pub enum ExtraTaskKind {
    /// The arm's tool pose in the world, on some components.
    ToolPose {
        /// The rows controlled.
        components: Components,
        /// `world ← tool`, held.
        target: Pose,
    },
    /// Joint positions.
    Posture {
        /// Stacked joint indices.
        joints: Vec<usize>,
        /// Their targets (rad or m), held.
        targets: Vec<f64>,
    },
}

/// How a scenario file is loaded: the limits that are a choice of the caller, not of the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LoadOptions {
    /// The most control periods (`duration_s / period_s`) a scenario may have; default
    /// [`ranges::DEFAULT_MAX_STEPS`]. A longer one is refused naming `duration_s`.
    pub max_steps: usize,
}

impl Default for LoadOptions {
    fn default() -> Self {
        LoadOptions {
            max_steps: ranges::DEFAULT_MAX_STEPS,
        }
    }
}

/// A limited joint of a scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitedJoint {
    /// Which arm (index into the rig).
    pub arm: usize,
    /// The arm's name.
    pub arm_name: String,
    /// Joint number from 1.
    pub joint: usize,
    /// Index in the stacked joint vector, from 0.
    pub index: usize,
    /// The limit.
    pub limit: JointLimit,
}

/// The number of priority levels of the stack `controller` builds: level 1 (the relative tasks),
/// level 2 (the master's world task), then one per entry of `lower_levels`.
pub fn level_count(controller: &CooperativeConfig) -> usize {
    2 + controller.lower_levels.len()
}

/// The levels a run's stack has, numbered as the scenario file numbers them (the `level` of
/// `[[tasks]]`, the summary's `levels`, the log's `level<i>_scale`, the claims' `level_<i>_…`):
/// 1 to [`level_count`] with the relative tasks; without them (`coordination = "independent"`)
/// from 2, the level of the arms' own world poses (the master's, the held arms' beside it), since
/// that stack has no level 1.
pub fn run_levels(
    controller: &CooperativeConfig,
    coordination: Coordination,
) -> RangeInclusive<usize> {
    let first = match coordination {
        Coordination::Relative => 1,
        Coordination::Independent => 2,
    };
    first..=level_count(controller)
}

impl Scenario {
    /// Reads and validates a scenario file, with the default [`LoadOptions`].
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        Scenario::load_with(path, &LoadOptions::default())
    }

    /// Reads and validates a scenario file: a regular file of at most
    /// [`dualarm::files::MAX_SCENARIO_FILE_BYTES`].
    pub fn load_with(path: &Path, options: &LoadOptions) -> Result<Scenario, ScenarioError> {
        let text = dualarm::files::read_text_file(path, dualarm::files::MAX_SCENARIO_FILE_BYTES)
            .map_err(|source| ScenarioError::Io {
                path: path.to_path_buf(),
                source,
            })?;
        Scenario::parse_with(&text, path, options)
    }

    /// Validates scenario text with the default [`LoadOptions`]; `path` names the file in
    /// messages and anchors relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        Scenario::parse_with(text, path, &LoadOptions::default())
    }

    /// Validates scenario text; `path` names the file in messages and anchors relative paths.
    pub fn parse_with(
        text: &str,
        path: &Path,
        options: &LoadOptions,
    ) -> Result<Scenario, ScenarioError> {
        let (file, lines): (schema::ScenarioFile, _) =
            dualarm::files::parse_toml(text, schema::TAGGED_TABLES).map_err(|e| {
                ScenarioError::Invalid {
                    path: path.to_path_buf(),
                    key: e.key,
                    message: e.message,
                }
            })?;
        let mut scenario = build::build(file, path, options).map_err(|e| e.located(&lines))?;
        scenario.notes = std::mem::take(&mut scenario.notes)
            .into_iter()
            .map(|n| n.located(&lines))
            .collect();
        Ok(scenario)
    }

    /// The limited joints, in stacked joint order.
    pub fn limited_joints(&self) -> Vec<LimitedJoint> {
        self.controller
            .joint_limits
            .iter()
            .enumerate()
            .filter_map(|(index, l)| {
                let (arm, j) = self.rig.arm_of_joint(index)?;
                l.map(|limit| LimitedJoint {
                    arm,
                    arm_name: self.rig.names()[arm].clone(),
                    joint: j + 1,
                    index,
                    limit,
                })
            })
            .collect()
    }

    /// Whether the logs and the summary give figures of each arm of their own: with more than two
    /// arms. With two, the one held arm's relative errors are the run's and both grasps have the
    /// same internal wrench, so the two-arm (paper's) format has none.
    pub fn has_per_arm_figures(&self) -> bool {
        self.rig.arm_count() > 2
    }

    /// The levels of the stack this scenario runs, numbered as the file numbers them
    /// ([`run_levels`]).
    pub fn levels(&self) -> RangeInclusive<usize> {
        run_levels(&self.controller, self.coordination)
    }

    /// The held arms (every arm but the master), in rig order.
    pub fn held_arms(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.rig.arm_count()).filter(move |&i| i != self.master)
    }

    /// The same scenario with every repulsion gain h set to 0: no joint-limit avoidance, the limits
    /// still measured.
    pub fn without_avoidance(&self) -> Scenario {
        let mut out = self.clone();
        for limit in out.controller.joint_limits.iter_mut().flatten() {
            limit.gain = 0.0;
        }
        out.name = format!("{} (without avoidance)", self.name);
        out
    }
}
