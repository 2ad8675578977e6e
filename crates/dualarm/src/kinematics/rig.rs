//! A rig: any number of serial arms placed in one world frame, with one stacked joint vector.
//!
//! **Joint order.** The rig's joint vector stacks the arms in the order they were given:
//! `q = [q_0; q_1; …; q_{N−1}]`, arm i's joints at columns `offset(i)..offset(i) + n_i` of every
//! Jacobian over the rig. A task of one arm (its tool pose) has zero columns for every other arm; the
//! relative pose of arm X in arm R's tool frame has the columns of R and X (eq. 2-4).
//!
//! [`Rig`] is the immutable description (Pinocchio's `Model`); [`RigData`] holds the kinematics of
//! every arm at one configuration and is updated without allocation.

use nalgebra::Matrix6xX;

use crate::kinematics::relative::{write_relative_jacobian, RelativeFrames};
use crate::kinematics::{rotate_jacobian, Arm, DualArm, KinematicsData, KinematicsError};
use crate::spatial::Pose;

/// The largest number of arms a rig holds (sets of arms are bit masks of this width).
pub const MAX_ARMS: usize = 32;

/// A rig that cannot be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RigError {
    /// No arm given.
    #[error("a rig needs at least one arm")]
    Empty,
    /// More arms than [`MAX_ARMS`].
    #[error("a rig holds at most {MAX_ARMS} arms, got {0}")]
    TooManyArms(usize),
    /// Two arms with one name.
    #[error("two arms are named '{0}'")]
    DuplicateName(String),
    /// An empty name.
    #[error("arm {0} (from 0) has an empty name")]
    EmptyName(usize),
    /// A base pose with a non-finite entry.
    #[error("arm '{0}': its base pose is not finite")]
    NonFiniteBase(String),
}

/// A joint vector that does not fit a rig.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RigKinematicsError {
    /// The stacked vector has the wrong length.
    #[error("expected {expected} joint values (all arms stacked), got {got}")]
    WrongLength {
        /// The rig's number of joints.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A value of one arm is not finite.
    #[error("arm {arm} (from 0): {error}")]
    Arm {
        /// Which arm.
        arm: usize,
        /// What is wrong.
        error: KinematicsError,
    },
}

/// N arms in one world frame, each with a name (for messages, files and logs).
#[derive(Clone, Debug, PartialEq)]
pub struct Rig {
    arms: Vec<Arm>,
    names: Vec<String>,
    offsets: Vec<usize>,
    dof: usize,
}

impl Rig {
    /// Builds a rig from named, placed arms, in joint order. Names must be unique and non-empty.
    pub fn new(arms: Vec<(String, Arm)>) -> Result<Rig, RigError> {
        if arms.is_empty() {
            return Err(RigError::Empty);
        }
        if arms.len() > MAX_ARMS {
            return Err(RigError::TooManyArms(arms.len()));
        }
        let mut names: Vec<String> = Vec::with_capacity(arms.len());
        let mut out = Vec::with_capacity(arms.len());
        let mut offsets = Vec::with_capacity(arms.len());
        let mut dof = 0;
        for (i, (name, arm)) in arms.into_iter().enumerate() {
            if name.is_empty() {
                return Err(RigError::EmptyName(i));
            }
            if names.contains(&name) {
                return Err(RigError::DuplicateName(name));
            }
            if !crate::spatial::pose_is_finite(&arm.world_from_base) {
                return Err(RigError::NonFiniteBase(name));
            }
            offsets.push(dof);
            dof += arm.model.dof();
            names.push(name);
            out.push(arm);
        }
        Ok(Rig {
            arms: out,
            names,
            offsets,
            dof,
        })
    }

    /// The rig of a [`DualArm`]: arm A named `a` first, arm B named `b`.
    pub fn from_pair(arms: &DualArm) -> Rig {
        Rig::new(vec![
            ("a".into(), arms.a.clone()),
            ("b".into(), arms.b.clone()),
        ])
        .expect("two named arms with finite bases make a rig")
    }

    /// The number of arms N.
    pub fn arm_count(&self) -> usize {
        self.arms.len()
    }

    /// Arm `i` (from 0), if there is one.
    pub fn arm(&self, i: usize) -> Option<&Arm> {
        self.arms.get(i)
    }

    /// All arms, in joint order.
    pub fn arms(&self) -> &[Arm] {
        &self.arms
    }

    /// The name of arm `i`.
    pub fn name(&self, i: usize) -> Option<&str> {
        self.names.get(i).map(String::as_str)
    }

    /// The names, in joint order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The index of the arm named `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The total number of joints `Σ n_i` (the length of the stacked q).
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The column of arm `i`'s first joint in the stacked vector (0 past the end).
    pub fn offset(&self, i: usize) -> usize {
        self.offsets.get(i).copied().unwrap_or(0)
    }

    /// The columns of arm `i`'s joints, `offset(i)..offset(i) + n_i` (empty past the end).
    pub fn joints(&self, i: usize) -> std::ops::Range<usize> {
        match self.arms.get(i) {
            Some(arm) => self.offsets[i]..self.offsets[i] + arm.model.dof(),
            None => 0..0,
        }
    }

    /// The arm that stacked joint `index` belongs to, and its joint number within the arm (from 0).
    pub fn arm_of_joint(&self, index: usize) -> Option<(usize, usize)> {
        (0..self.arms.len())
            .find(|&i| self.joints(i).contains(&index))
            .map(|i| (i, index - self.offsets[i]))
    }
}

/// The kinematics of every arm of a rig at one configuration: per arm its [`KinematicsData`] (base
/// frame) and its tool pose in the world. Sized once; [`RigData::update`] never allocates.
#[derive(Clone, Debug)]
pub struct RigData {
    arms: Vec<KinematicsData>,
    world_from_tool: Vec<Pose>,
}

impl RigData {
    /// Allocates: buffers for `rig`.
    pub fn new(rig: &Rig) -> RigData {
        RigData {
            arms: rig
                .arms
                .iter()
                .map(|a| KinematicsData::new(&a.model))
                .collect(),
            world_from_tool: vec![Pose::identity(); rig.arms.len()],
        }
    }

    /// Forward kinematics and Jacobians of every arm at the stacked `q`, and every tool pose in the
    /// world (`W ← X_e = (W ← X_b)·(X_b ← X_e)`). Never allocates.
    pub fn update(&mut self, rig: &Rig, q: &[f64]) -> Result<(), RigKinematicsError> {
        if q.len() != rig.dof || self.arms.len() != rig.arms.len() {
            return Err(RigKinematicsError::WrongLength {
                expected: rig.dof,
                got: q.len(),
            });
        }
        for (i, (arm, data)) in rig.arms.iter().zip(&mut self.arms).enumerate() {
            data.update(&arm.model, &q[rig.joints(i)])
                .map_err(|error| RigKinematicsError::Arm { arm: i, error })?;
            self.world_from_tool[i] = arm.world_from_base * data.base_from_tool();
        }
        Ok(())
    }

    /// The kinematics of arm `i` in its base frame.
    pub fn arm(&self, i: usize) -> &KinematicsData {
        &self.arms[i]
    }

    /// `W ← X_e` of arm `i`.
    pub fn world_from_tool(&self, i: usize) -> &Pose {
        &self.world_from_tool[i]
    }

    /// `R_e ← X_e`: arm `arm`'s tool in arm `reference`'s tool frame (`reference_from_arm`; the
    /// reference first, as in the frame names, whereas [`crate::controller::Task::relative_pose`]
    /// takes `arm, reference`: `Task::relative_pose("rel", x, r)` holds `relative_pose(r, x)`).
    pub fn relative_pose(&self, reference: usize, arm: usize) -> Pose {
        self.world_from_tool[reference].inv_mul(&self.world_from_tool[arm])
    }

    /// Writes arm `i`'s tool Jacobian rotated into the world frame (rows `[v; ω]` in W, `v` of the
    /// tool origin) into columns `offset..offset + n_i` of `out`.
    pub fn write_world_jacobian(
        &self,
        rig: &Rig,
        i: usize,
        out: &mut Matrix6xX<f64>,
        offset: usize,
    ) {
        rotate_jacobian(
            rig.arms[i].world_from_base.rotation.matrix(),
            self.arms[i].jacobian_in_base(),
            out,
            offset,
        );
    }

    /// Writes the relative Jacobian (eq. 2-4) of arm `arm`'s tool in arm `reference`'s tool frame
    /// into `out` (6 × the rig's joints; rows `[v; ω]` in `R_e`): the columns of both arms, the
    /// others left as they are. `reference_tool_from_tool` is [`RigData::relative_pose`].
    pub fn write_relative_jacobian(
        &self,
        rig: &Rig,
        reference: usize,
        arm: usize,
        reference_tool_from_tool: &Pose,
        out: &mut Matrix6xX<f64>,
    ) {
        write_relative_jacobian(
            RelativeFrames {
                world_from_reference_tool: &self.world_from_tool[reference],
                reference_tool_from_tool,
                reference_base_rotation: rig.arms[reference].world_from_base.rotation.matrix(),
                base_rotation: rig.arms[arm].world_from_base.rotation.matrix(),
            },
            self.arms[reference].jacobian_in_base(),
            rig.offset(reference),
            self.arms[arm].jacobian_in_base(),
            rig.offset(arm),
            out,
        );
    }
}
