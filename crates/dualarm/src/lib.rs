//! # dualarm
//!
//! Cooperative control of robot arms that hold one object, after *Dual-Arm Cooperative
//! Manipulation under Joint Limit Constraints*: the relative Jacobian of two serial arms (eq. 2-4),
//! closed-loop inverse kinematics on the relative pose (eq. 8), a strict task hierarchy by null-space
//! projection (eq. 10, 16) and smooth joint-limit repulsion (eq. 13-15) with priority promotion for
//! arms without spare redundancy (eq. 18) — generalised to a stack of tasks over any number of arms.
//!
//! ## The principal types
//!
//! * [`model::SerialChain`]: an immutable arm, from a DH table or a URDF (`model::load_model`,
//!   feature `loaders`, on by default) or built in code ([`model::samples`]).
//! * [`kinematics::Rig`] and [`kinematics::RigData`]: N arms placed in one world frame, one stacked
//!   joint vector; forward kinematics, tool Jacobians, relative poses and relative Jacobians of any
//!   pair, without allocation. ([`kinematics::DualArm`] is the two-arm view of the paper.)
//! * [`controller::Task`]: a relative pose, a tool pose or a posture, with its rows, gains and target;
//!   [`controller::StackConfig`]: levels of tasks, the joint-limit term
//!   ([`controller::JointLimitTerm`]), the form of the hierarchy, the inverse, the speed bound.
//! * [`controller::Controller`]: built once from a rig and a stack (validated:
//!   [`controller::ConfigError`] names the task, joint or field); its [`controller::Controller::step`]
//!   maps joint positions to joint velocities and a `Copy` [`controller::StepStatus`] (per level:
//!   rank, σ_min, damping, residual, met). The step never allocates and never panics.
//! * [`controller::CooperativeConfig`]: the paper's controller as one stack (a master arm following
//!   a world trajectory, every other arm held at a relative pose to it).
//! * [`linalg::Hierarchy`], [`linalg::RowInverse`], [`linalg::DenseInverse`]: the strict hierarchy
//!   (the paper's form and the exact one) and the exact or damped inverses it uses.
//!
//! Conventions (frames, twist order `[v; ω]`, units, joint order) are written once, in [`spatial`];
//! the documented ranges of the numbers read from files, in [`range`].
//!
//! ## One step
//!
//! `step(q, out)`: forward kinematics and Jacobians of every arm → each task's rows, error and
//! desired velocity `ẋ_d + K·e` → joint-limit repulsion `q̇⁺ = H·W·(q_T − q)`, promoted or below →
//! the hierarchy (`J₁⁺v₁ + P₁(J₂⁺v₂ + u₂ + …)` or the exact recursion) → the uniform speed bound →
//! each level measured on the command written to `out`.
//!
//! ## The paper's stack
//!
//! The experiment's Jaco (master) and LWR 4+, from the sample arms, both targets held:
//!
//! ```
//! use dualarm::controller::{Controller, CooperativeConfig, JointLimit, StepOutcome};
//! use dualarm::kinematics::{Arm, Rig};
//! use dualarm::model::samples;
//! use dualarm::spatial::{pose_from_xyz_rpy, Twist};
//!
//! let rig = Rig::new(vec![
//!     ("a".into(), Arm { model: samples::jaco2_j2n6s300(), world_from_base: pose_from_xyz_rpy([0.0; 3], [0.0; 3]) }),
//!     ("b".into(), Arm { model: samples::lwr4plus(), world_from_base: pose_from_xyz_rpy([1.48, 0.0, 0.0], [0.0, 0.0, std::f64::consts::PI]) }),
//! ])?;
//! let mut config = CooperativeConfig::new(&rig, 0); // relative task, then A's tool, gains 10
//! config.joint_limits[2] = Some(JointLimit::symmetric_band(0.1, 0.59, 0.05, 20.0)); // q_A3, Table 4
//! let mut controller = Controller::new(&rig, config.stack(&rig)?)?;
//!
//! let q = [-2.8633, 3.4293, 0.4192, 1.4803, 1.8250, -2.0283, 0.49, -0.9738, -0.5587, 1.1097, -0.1147, 0.4614, 0.5572];
//! let mut data = dualarm::kinematics::RigData::new(&rig);
//! data.update(&rig, &q)?;
//! let relative = controller.task_id("relative_b").unwrap();
//! let tool = controller.task_id("tool_a").unwrap();
//! controller.set_pose_target(relative, &data.relative_pose(0, 1), &Twist::zeros())?;
//! controller.set_pose_target(tool, data.world_from_tool(0), &Twist::new(0.01, 0.0, 0.0, 0.0, 0.0, 0.0))?;
//!
//! let mut qdot = [0.0; 13];
//! let status = controller.step(&q, &mut qdot);
//! assert_eq!(status.outcome, StepOutcome::Ok);
//! assert!(status.levels[0].met); // the relative pose is kept exactly
//! assert_eq!(controller.promotion_name(), "P_IB"); // the Jaco has no spare DoF
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## A stack of your own: three arms and a posture
//!
//! Three planar arms carry one object: B and C held in A's tool frame (level 1, six rows stacked),
//! A's tool position in the world (level 2), and a posture for C's first joint (level 3), in the exact
//! form of the hierarchy (a lower level never disturbs a higher one, none being damped here):
//!
//! ```
//! use dualarm::controller::{Controller, StackConfig, StepOutcome, Target, Task};
//! use dualarm::kinematics::{Arm, Rig, RigData};
//! use dualarm::linalg::HierarchyForm;
//! use dualarm::model::samples;
//! use dualarm::spatial::{pose_from_xyz_rpy, Components};
//!
//! let arm = |x: f64, yaw: f64| Arm { model: samples::planar(&[0.5, 0.5, 0.5]), world_from_base: pose_from_xyz_rpy([x, 0.0, 0.0], [0.0, 0.0, yaw]) };
//! let rig = Rig::new(vec![("a".into(), arm(0.0, 0.0)), ("b".into(), arm(1.6, 3.14)), ("c".into(), arm(0.8, 1.57))])?;
//! let q = [0.3, 0.9, 0.4, -0.3, -0.9, -0.4, 0.2, 0.8, 0.5];
//! let mut data = RigData::new(&rig);
//! data.update(&rig, &q)?;
//! let held = |arm: usize| Task::relative_pose(format!("hold_{arm}"), arm, 0).with_components(Components::PLANAR).with_target(Target::hold(data.relative_pose(0, arm)));
//! let levels = vec![
//!     vec![held(1), held(2)],
//!     vec![Task::tool_pose("path", 0).with_components(Components::PLANAR_POSITION).with_target(Target::hold(*data.world_from_tool(0)))],
//!     vec![Task::posture("c1", vec![6]).with_target(Target::hold_joints(&[0.0]))],
//! ];
//! let stack = StackConfig { form: HierarchyForm::Exact, ..StackConfig::new(levels) };
//! let mut controller = Controller::new(&rig, stack)?;
//! let mut qdot = [0.0; 9];
//! let status = controller.step(&q, &mut qdot);
//! assert_eq!(status.outcome, StepOutcome::Ok);
//! assert!(status.levels[0].met && status.levels[1].met);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod controller;
#[cfg(feature = "loaders")]
pub mod files;
pub mod kinematics;
pub mod linalg;
pub mod model;
pub mod random;
pub mod range;
pub mod spatial;
