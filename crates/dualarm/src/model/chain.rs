//! The immutable description of a serial arm (Pinocchio's `Model`): joints, fixed transforms,
//! joint ranges. Buffers for one configuration live apart, in [`crate::kinematics::KinematicsData`].

use crate::model::ModelError;
use crate::range::JOINT_VELOCITY;
use crate::spatial::{pose_is_finite, Pose};

/// How a joint moves its child frame: about or along the local z axis of its joint frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the joint frame's z axis; the joint variable is an angle (rad).
    Revolute,
    /// Translation along the joint frame's z axis; the joint variable is a length (m).
    Prismatic,
}

impl JointKind {
    /// The unit of the joint variable: `"rad"` (revolute) or `"m"` (prismatic), as in summaries,
    /// figures and messages.
    pub fn unit(self) -> &'static str {
        match self {
            JointKind::Revolute => "rad",
            JointKind::Prismatic => "m",
        }
    }
}

/// The range of a joint variable, in the user's joint variable `q` (rad or m).
///
/// A continuous joint has `lower = -∞`, `upper = +∞`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointRange {
    /// Lower bound (rad or m).
    pub lower: f64,
    /// Upper bound (rad or m).
    pub upper: f64,
}

impl JointRange {
    /// No bound: a continuous joint.
    pub const UNBOUNDED: JointRange = JointRange {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
    };

    /// Whether `q` lies inside the closed range.
    pub fn contains(&self, q: f64) -> bool {
        q >= self.lower && q <= self.upper
    }
}

/// One joint of a serial chain.
///
/// The joint's frame is reached from the previous joint's *moved* frame (or from the chain's base
/// for the first joint) by the fixed transform `previous_from_joint`; the joint then rotates about,
/// or translates along, that frame's z axis by the motion variable `θ = sign·q + offset`, where `q`
/// is the joint variable the user sees (a manufacturer's angle, say) and `θ` the one the geometry
/// uses (a DH angle).
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Name, for messages and logs.
    pub name: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Fixed transform from the previous moved frame (or the base) to this joint's frame.
    pub previous_from_joint: Pose,
    /// `±1`: the sign in `θ = sign·q + offset`.
    pub sign: f64,
    /// The offset in `θ = sign·q + offset` (rad or m).
    pub offset: f64,
    /// The range of `q`.
    pub range: JointRange,
    /// The largest speed `|q̇|` the model gives (rad/s, or m/s for a prismatic joint): a URDF's
    /// `<limit velocity>`, a DH table's `max_velocity`; `None` when the model gives none. Finite,
    /// positive. Hard joint bounds take the smaller of it and the stack's speed bound
    /// ([`crate::controller::JointBounds::from_rig`]); the paper's soft controller does not use it.
    pub max_velocity: Option<f64>,
}

/// An immutable serial chain of revolute and prismatic joints, from its base frame to its tool
/// frame:
///
/// `base_from_tool(q) = X_1·M_1(θ_1)·X_2·M_2(θ_2)···X_n·M_n(θ_n)·X_tool`
///
/// with `X_i = joints[i].previous_from_joint`, `M_i` the rotation `Rz(θ_i)` or translation
/// `Tz(θ_i)`, and `X_tool = last_from_tool`. Every joint moves about its own local z axis: loaders
/// rotate the fixed transforms so that this holds (see [`crate::spatial::rotation_z_to`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SerialChain {
    name: String,
    joints: Vec<Joint>,
    last_from_tool: Pose,
}

impl SerialChain {
    /// Builds a chain, checking that it has at least one joint and at most
    /// [`crate::range::MAX_JOINTS`], that every number is finite (ranges may be infinite), that
    /// signs are ±1, that each range has `lower ≤ upper` and that each speed limit lies in
    /// [`crate::range::JOINT_VELOCITY`].
    pub fn new(
        name: impl Into<String>,
        joints: Vec<Joint>,
        last_from_tool: Pose,
    ) -> Result<SerialChain, ModelError> {
        let name = name.into();
        if joints.is_empty() {
            return Err(ModelError::NoMovableJoint { model: name });
        }
        if joints.len() > crate::range::MAX_JOINTS {
            return Err(ModelError::Invalid {
                model: name,
                message: format!(
                    "{} movable joints, above the limit of {}",
                    joints.len(),
                    crate::range::MAX_JOINTS
                ),
            });
        }
        for (i, joint) in joints.iter().enumerate() {
            let where_ = || format!("joint {} ({})", i + 1, joint.name);
            if !pose_is_finite(&joint.previous_from_joint) {
                return Err(ModelError::Invalid {
                    model: name.clone(),
                    message: format!("{}: non-finite fixed transform", where_()),
                });
            }
            if joint.sign != 1.0 && joint.sign != -1.0 {
                return Err(ModelError::Invalid {
                    model: name.clone(),
                    message: format!("{}: sign must be 1 or -1, got {}", where_(), joint.sign),
                });
            }
            if !joint.offset.is_finite() {
                return Err(ModelError::Invalid {
                    model: name.clone(),
                    message: format!("{}: non-finite offset", where_()),
                });
            }
            let r = joint.range;
            if r.lower.is_nan() || r.upper.is_nan() || r.lower > r.upper {
                return Err(ModelError::Invalid {
                    model: name.clone(),
                    message: format!(
                        "{}: joint range [{}, {}] is empty or not a number",
                        where_(),
                        r.lower,
                        r.upper
                    ),
                });
            }
            if let Some(Err(m)) = joint.max_velocity.map(|v| JOINT_VELOCITY.check(v)) {
                return Err(ModelError::Invalid {
                    model: name.clone(),
                    message: format!("{}: max_velocity {m}", where_()),
                });
            }
        }
        if !pose_is_finite(&last_from_tool) {
            return Err(ModelError::Invalid {
                model: name,
                message: "non-finite tool transform".into(),
            });
        }
        Ok(SerialChain {
            name,
            joints,
            last_from_tool,
        })
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Gives the model another name (for messages and logs).
    pub fn rename(&mut self, name: impl Into<String>) {
        self.name = name.into();
    }

    /// The number of joints n (the length of q).
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The joints, base to tool.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The fixed transform from the last joint's moved frame to the tool frame.
    pub fn last_from_tool(&self) -> &Pose {
        &self.last_from_tool
    }

    /// The joint ranges, base to tool.
    pub fn ranges(&self) -> impl Iterator<Item = JointRange> + '_ {
        self.joints.iter().map(|j| j.range)
    }

    /// The joints' speed limits from the model (rad/s or m/s), base to tool; `None` where the model
    /// gives none.
    pub fn max_velocities(&self) -> impl Iterator<Item = Option<f64>> + '_ {
        self.joints.iter().map(|j| j.max_velocity)
    }

    /// A copy of this chain with `world_from_base` put in front of the first joint: its base frame
    /// becomes the world frame.
    pub fn with_base(&self, world_from_base: &Pose) -> SerialChain {
        let mut out = self.clone();
        out.joints[0].previous_from_joint = world_from_base * out.joints[0].previous_from_joint;
        out
    }

    /// A copy of this chain with `tool_from_new_tool` appended after its tool frame.
    pub fn with_tool(&self, tool_from_new_tool: &Pose) -> SerialChain {
        let mut out = self.clone();
        out.last_from_tool *= tool_from_new_tool;
        out
    }
}
