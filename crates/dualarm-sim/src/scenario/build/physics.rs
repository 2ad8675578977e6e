//! Validation of `[robot] model = "mujoco"` into a [`PhysicsResponse`].

use std::path::Path;

use super::{Builder, Result};
use crate::scenario::physics::{
    load_dynamics, names, ArmPhysics, ArmPhysicsFile, HeldObject, PhysicsFile, PhysicsResponse,
    Weld,
};
use crate::scenario::{ranges, ScenarioError};
use dualarm::kinematics::Rig;

impl Builder<'_> {
    /// Validates the physics response of a scenario with control period `period_s`: every arm of
    /// the rig (two or more, any names; `[robot.NAME]` each) holding one object.
    pub(super) fn physics(
        &self,
        file: &PhysicsFile,
        rig: &Rig,
        dir: &Path,
        period_s: f64,
    ) -> Result<PhysicsResponse> {
        // The scenario has at least two arms: `arms` refuses fewer (the lone-arm test of
        // tests/sim/mujoco.rs), so the object always has two or more hands here.
        // `model` is the table's tag, the others its own keys.
        let own_keys = PhysicsFile::own_keys();
        if let Some(name) = rig
            .names()
            .iter()
            .find(|n| *n == "model" || own_keys.contains(&n.as_str()))
        {
            return Err(self.invalid(
                format!("arms.{name}"),
                format!(
                    "under the physics model an arm cannot be named '{name}': [robot.{name}] is \
                     the model's own key (model, {}); rename the arm",
                    own_keys.join(", ")
                ),
            ));
        }
        // MuJoCo refuses a model with two elements of one kind of the same name.
        let arms: Vec<(&str, usize)> = (0..rig.arm_count())
            .map(|i| (rig.names()[i].as_str(), rig.joints(i).len()))
            .collect();
        let elements = names::elements(&arms);
        if let Some((first, second)) = names::first_clash(&elements) {
            let whose = |e: &names::Element| match e.arm {
                Some(i) => format!("arm '{}''s {}", rig.names()[i], e.role),
                None => e.role.clone(),
            };
            // Every element named after an arm belongs to one; report the later arm's table.
            let arm = second.arm.or(first.arm).unwrap_or(0);
            return Err(self.invalid(
                format!("arms.{}", rig.names()[arm]),
                format!(
                    "under the physics model two MuJoCo {} would both be named '{}' ({} and {}), \
                     which MuJoCo refuses; rename one of the arms",
                    first.kind.plural(),
                    first.name,
                    whose(first),
                    whose(second)
                ),
            ));
        }
        if let Some(name) = file.arms.keys().find(|n| rig.index_of(n).is_none()) {
            return Err(self.invalid(
                format!("robot.{name}"),
                format!(
                    "no arm '{name}': the physics model takes one table per arm, [robot.{}] (and \
                     its own keys {})",
                    rig.names().join("], [robot."),
                    own_keys.join(", ")
                ),
            ));
        }
        let h = self.range(
            file.own.physics_period_s.unwrap_or(0.001),
            &ranges::physics_period(period_s),
            "robot.physics_period_s",
        )?;
        let ratio = period_s / h;
        if h > period_s || (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(self.invalid(
                "robot.physics_period_s",
                format!(
                    "must divide the control period period_s = {period_s} into a whole number of \
                     physics steps, got {h} ({ratio} steps)"
                ),
            ));
        }
        let gravity = self.range(
            file.own.gravity_m_s2.unwrap_or(9.81),
            &ranges::GRAVITY_M_S2,
            "robot.gravity_m_s2",
        )?;
        let default_arm = ArmPhysicsFile::default();
        let arms = (0..rig.arm_count())
            .map(|i| {
                let table = file.arms.get(&rig.names()[i]).unwrap_or(&default_arm);
                self.arm_physics(table, rig, i, dir, h)
            })
            .collect::<Result<Vec<_>>>()?;
        let object = file.own.object.clone().unwrap_or_default();
        let object = HeldObject {
            mass_kg: self.range(
                object.mass_kg.unwrap_or(0.5),
                &ranges::MASS_KG,
                "robot.object.mass_kg",
            )?,
            radius_m: self.range(
                object.radius_m.unwrap_or(0.02),
                &ranges::OBJECT_RADIUS_M,
                "robot.object.radius_m",
            )?,
        };
        let weld = file.own.weld.clone().unwrap_or_default();
        // MuJoCo's soft constraints are not stable below two physics steps.
        let time_constant_s = self.range(
            weld.time_constant_s.unwrap_or(0.005),
            &ranges::weld_time_constant(h),
            "robot.weld.time_constant_s",
        )?;
        let weld = Weld {
            time_constant_s,
            damping_ratio: self.range(
                weld.damping_ratio.unwrap_or(1.0),
                &ranges::DAMPING_RATIO,
                "robot.weld.damping_ratio",
            )?,
        };
        Ok(PhysicsResponse {
            seed: file.own.seed.unwrap_or(0),
            physics_period_s: h,
            gravity_m_s2: gravity,
            arms,
            object,
            weld,
        })
    }

    fn arm_physics(
        &self,
        file: &ArmPhysicsFile,
        rig: &Rig,
        index: usize,
        dir: &Path,
        h: f64,
    ) -> Result<ArmPhysics> {
        let name = rig.names()[index].as_str();
        let arm = &rig.arms()[index];
        let key = |f: &str| format!("robot.{name}.{f}");
        let n = arm.model.dof();
        let Some(dynamics) = &file.dynamics else {
            return Err(self.invalid(
                key("dynamics"),
                "the physics model needs the arm's link masses and inertias: give a dynamics \
                 file (e.g. models/dynamics/lwr4plus.toml), relative to the scenario file",
            ));
        };
        let dynamics_path = dir.join(dynamics);
        let dynamics = load_dynamics(&dynamics_path, &arm.model).map_err(|e| {
            ScenarioError::invalid(
                self.path,
                key("dynamics"),
                format!("dynamics file {}: {e}", dynamics_path.display()),
            )
        })?;
        // The explicit part of the servo (its stiffness) is stable for ω_n·h well below 2; keep a
        // wide margin, since the joints couple through the mass matrix and the weld.
        let frequency = self.range(
            file.servo_frequency_rad_s.unwrap_or(50.0),
            &ranges::servo_frequency(h),
            &key("servo_frequency_rad_s"),
        )?;
        let damping = self.range(
            file.servo_damping_ratio.unwrap_or(1.0),
            &ranges::DAMPING_RATIO,
            &key("servo_damping_ratio"),
        )?;
        let (low, high) = ranges::DELAY_PERIODS;
        let delay_periods = match file.delay_periods.unwrap_or(0) {
            d if (low..=high).contains(&d) => d as usize,
            d => {
                return Err(self.invalid(
                    key("delay_periods"),
                    format!("must be a whole number of periods in {low}..={high}, got {d}"),
                ))
            }
        };
        let max_joint_velocity = self.joint_speeds(
            file.max_joint_velocity.as_ref(),
            n,
            &key("max_joint_velocity"),
        )?;
        Ok(ArmPhysics {
            dynamics,
            servo_frequency_rad_s: frequency,
            servo_damping_ratio: damping,
            delay_periods,
            max_joint_velocity,
            noise_std: self.range(
                file.noise_std.unwrap_or(0.0),
                &ranges::NOISE_STD,
                &key("noise_std"),
            )?,
            payload_compensation: file.payload_compensation.unwrap_or(true),
        })
    }
}
