//! The simulated robots of a run: the kinematic [`Plant`] (ideal or hardware response) or, with
//! the cargo feature `mujoco`, the physics plant (`[robot] model = "mujoco"`).

use crate::scenario::{RobotResponse, Scenario};
use crate::sim::plant::Plant;
use crate::sim::wrench::{InternalWrenchStats, InternalWrenches};
use crate::sim::SimError;

/// The robots' response to the commanded joint velocities.
// The kinematic plant, every paper run's, stays inline; the physics plant is boxed.
#[cfg_attr(feature = "mujoco", allow(clippy::large_enum_variant))]
#[derive(Clone, Debug)]
pub(crate) enum Robots {
    /// Joint velocities integrated (ideal), or lagged, delayed and saturated (hardware).
    Kinematic(Plant),
    /// Rigid-body physics.
    #[cfg(feature = "mujoco")]
    Physics(Box<crate::sim::mujoco::PhysicsPlant>),
}

impl Robots {
    /// Allocates: the robots of `scenario`.
    pub(crate) fn new(scenario: &Scenario) -> Result<Robots, SimError> {
        let rig = &scenario.rig;
        let joints: Vec<usize> = (0..rig.arm_count()).map(|i| rig.joints(i).len()).collect();
        match &scenario.response {
            #[cfg(feature = "mujoco")]
            RobotResponse::Mujoco(physics) => {
                crate::sim::mujoco::PhysicsPlant::new(scenario, physics)
                    .map(|p| Robots::Physics(Box::new(p)))
                    .map_err(|e| SimError::Physics {
                        scenario: scenario.name.clone(),
                        message: e.to_string(),
                    })
            }
            #[cfg(not(feature = "mujoco"))]
            RobotResponse::Mujoco(_) => Err(SimError::Physics {
                scenario: scenario.name.clone(),
                message: "robot.model = \"mujoco\" needs the cargo feature `mujoco`".into(),
            }),
            response => Ok(Robots::Kinematic(Plant::new(
                response,
                &joints,
                scenario.period_s,
            ))),
        }
    }

    pub(crate) fn exact_sensing(&self) -> bool {
        match self {
            Robots::Kinematic(p) => p.exact_sensing(),
            #[cfg(feature = "mujoco")]
            Robots::Physics(p) => p.exact_sensing(),
        }
    }

    pub(crate) fn velocity(&self) -> &[f64] {
        match self {
            Robots::Kinematic(p) => p.velocity(),
            #[cfg(feature = "mujoco")]
            Robots::Physics(p) => p.velocity(),
        }
    }

    pub(crate) fn measure(&mut self, q: &[f64], out: &mut [f64]) {
        match self {
            Robots::Kinematic(p) => p.measure(q, out),
            #[cfg(feature = "mujoco")]
            Robots::Physics(p) => p.measure(q, out),
        }
    }

    pub(crate) fn advance(&mut self, command: &[f64], q: &mut [f64]) {
        match self {
            Robots::Kinematic(p) => p.advance(command, q),
            #[cfg(feature = "mujoco")]
            Robots::Physics(p) => p.advance(command, q),
        }
    }

    /// The internal wrench at the last physics step, per grasp and for the object (physics only).
    pub(crate) fn internal_wrenches(&self) -> Option<&InternalWrenches> {
        match self {
            Robots::Kinematic(_) => None,
            #[cfg(feature = "mujoco")]
            Robots::Physics(p) => Some(p.internal_wrenches()),
        }
    }

    /// The object's internal wrench's maxima and RMS so far, each grasp's, and MuJoCo's warning
    /// count (physics only).
    pub(crate) fn internal_stats(
        &self,
    ) -> Option<(&InternalWrenchStats, &[InternalWrenchStats], usize)> {
        match self {
            Robots::Kinematic(_) => None,
            #[cfg(feature = "mujoco")]
            Robots::Physics(p) => Some((p.internal_stats(), p.grasp_stats(), p.warnings())),
        }
    }
}
