//! The comparison stack without coordination ([`crate::scenario::Coordination::Independent`]): each
//! arm follows its own world trajectory, as independent controllers would.
//!
//! ```text
//! level 1: the master's tool pose in the world (on the trajectory) and each held arm's tool pose
//!          in the world (on the master's desired pose composed with its desired relative pose),
//!          all with the rows and gains of the master's task
//! joint limits: promoted to level 1 or placed below it, each arm projected on its own task rows
//! ```
//!
//! Without the relative tasks nothing corrects the drift of one tool against another: with a rigid
//! object in the hands (physics runs), that drift is what loads the object.

use dualarm::controller::{ConfigError, CooperativeConfig, StackConfig, Task};
use dualarm::kinematics::Rig;

/// The name of a held arm's world task in this stack: `tool_<name>`.
pub(crate) fn held_task_name(rig: &Rig, arm: usize) -> String {
    format!("tool_{}", rig.name(arm).unwrap_or("?"))
}

/// The independent stack for the paper's configuration `config`.
pub(crate) fn independent_stack(
    config: &CooperativeConfig,
    rig: &Rig,
) -> Result<StackConfig, ConfigError> {
    let mut stack = config.stack(rig)?;
    // Drop level 1 (the relative tasks); the master's level becomes level 1, the held arms' own
    // world tasks beside it.
    stack.levels.remove(0);
    for arm in (0..rig.arm_count()).filter(|&a| a != config.master) {
        stack.levels[0].push(
            Task::tool_pose(held_task_name(rig, arm), arm)
                .with_components(config.master_components)
                .with_gains(&config.master_gain),
        );
    }
    if let Some(limits) = &mut stack.joint_limits {
        limits.promote_to = 0;
        for (arm, rows) in limits.own_task_rows.iter_mut().enumerate() {
            if arm != config.master {
                *rows = config.master_components;
            }
        }
    }
    Ok(stack)
}
