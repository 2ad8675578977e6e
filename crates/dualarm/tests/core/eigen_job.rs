//! The job of the C++/Eigen step we measure ourselves against (`benches/versus_eigen.rs`), built
//! with this crate's own model API: the same two arms (a 6-joint Jaco-like arm A and the 7-joint
//! LWR 4+ B, standard DH tables, bases 0.8 m apart), the same table of 1024 joint configurations,
//! desired poses, feed-forward twists, gains, joint limits on all 13 joints and the paper's `P_AB`
//! (no promotion: each arm's repulsion projected by its own task's projector).
//!
//! The C++ side is a careful Eigen 3.4 implementation of eq. (16) with fixed-size matrices (its
//! `dualarm.hpp` holds the arms and the table, `controller.hpp` the step, `bench.hpp` the timing);
//! it is not part of this repository. The two jobs differ only where this crate follows the paper:
//! the orientation error is `log(R_d·Rᵀ)` here and `½·Σ rᵢ × r_dᵢ` there, and the joint-limit
//! repulsion is eq. (13)-(15) here (tanh activation, towards the nearer threshold) and a cubic
//! smoothstep towards the centre of the range there, on the same bands (the outer 40 % of each half
//! range) with the same weights `1/half²`. [`Formulas::Cpp`] configures our controller with the C++
//! side's formulas (all three are choices of the library, never its defaults);
//! `tests/core/versus_eigen.rs` checks that it then reproduces the stored C++ command, and that with
//! the paper's formulas the rest — kinematics, task Jacobians, inverses and the hierarchy — gives
//! the same command as a transcription of the C++ step.

#![allow(dead_code)] // the bench and the tests use different parts

use std::f64::consts::PI;

use dualarm::controller::{
    Activation, ArmSet, Controller, CooperativeConfig, JointLimit, PriorityMode, RelativeSpec,
    RepulsionTarget, TaskId,
};
use dualarm::kinematics::{Arm, Rig, RigData};
use dualarm::linalg::{HierarchyForm, InverseMethod};
use dualarm::model::dh::{DhConvention, DhJointType, DhRow, DhTable};
use dualarm::model::SerialChain;
use dualarm::spatial::{pose_from_xyz_rpy, Components, OrientationError, Pose, Twist};

/// Joints of arm A (the master), of arm B and of the rig.
pub const NA: usize = 6;
/// See [`NA`].
pub const NB: usize = 7;
/// See [`NA`].
pub const N: usize = NA + NB;
/// The number of configurations in the table (a power of two: the index is `i & (TABLE − 1)`).
pub const TABLE: usize = 1024;

/// One arm's standard DH table (`A_i = Rz(q_i)·Tz(d_i)·Tx(a_i)·Rx(α_i)`, no offsets) and ranges.
pub struct DhArm<const J: usize> {
    /// d (m).
    pub d: [f64; J],
    /// a (m).
    pub a: [f64; J],
    /// α (rad).
    pub alpha: [f64; J],
    /// Lower joint limits (rad).
    pub lower: [f64; J],
    /// Upper joint limits (rad).
    pub upper: [f64; J],
}

/// Arm A: a 6-joint Jaco-like table (plausible, not Kinova's: the geometry only sets the cost).
pub fn jaco() -> DhArm<NA> {
    DhArm {
        d: [0.2755, 0.0, -0.0098, -0.2502, -0.0858, -0.2116],
        a: [0.0, 0.41, 0.0, 0.0, 0.0, 0.0],
        alpha: [PI / 2.0, PI, PI / 2.0, PI / 3.0, PI / 3.0, PI],
        lower: [-3.0, 0.8, 0.6, -3.0, -3.0, -3.0],
        upper: [3.0, 5.4, 5.6, 3.0, 3.0, 3.0],
    }
}

/// Arm B: the KUKA LWR 4+ (7 joints, ±170° and ±120°).
pub fn lwr4() -> DhArm<NB> {
    let r = PI / 180.0;
    let (big, small) = (170.0 * r, 120.0 * r);
    DhArm {
        d: [0.3105, 0.0, 0.4, 0.0, 0.39, 0.0, 0.078],
        a: [0.0; NB],
        alpha: [
            PI / 2.0,
            -PI / 2.0,
            -PI / 2.0,
            PI / 2.0,
            PI / 2.0,
            -PI / 2.0,
            0.0,
        ],
        lower: [-big, -small, -big, -small, -big, -small, -big],
        upper: [big, small, big, small, big, small, big],
    }
}

impl<const J: usize> DhArm<J> {
    /// The chain, through this crate's DH loader.
    pub fn chain(&self, name: &str) -> SerialChain {
        let joints = (0..J)
            .map(|i| DhRow {
                name: Some(format!("q{}", i + 1)),
                kind: DhJointType::Revolute,
                a: self.a[i],
                alpha: self.alpha[i],
                d: self.d[i],
                theta: 0.0,
                sign: 1.0,
                lower: Some(self.lower[i]),
                upper: Some(self.upper[i]),
                max_velocity: None,
            })
            .collect();
        DhTable {
            name: name.into(),
            convention: DhConvention::Standard,
            notes: None,
            base: None,
            tool: None,
            joints,
        }
        .to_chain(std::path::Path::new(name))
        .expect("a valid DH table")
    }

    /// The centre of joint `j`'s range.
    pub fn centre(&self, j: usize) -> f64 {
        0.5 * (self.lower[j] + self.upper[j])
    }

    /// Half of joint `j`'s range.
    pub fn half(&self, j: usize) -> f64 {
        0.5 * (self.upper[j] - self.lower[j])
    }
}

/// `W ← A_b`: A's base 0.4 m along −y, not rotated.
pub fn world_from_base_a() -> Pose {
    pose_from_xyz_rpy([0.0, -0.4, 0.0], [0.0; 3])
}

/// `W ← B_b`: B's base 0.4 m along +y, turned by −90° about z.
pub fn world_from_base_b() -> Pose {
    pose_from_xyz_rpy([0.0, 0.4, 0.0], [0.0, 0.0, -PI / 2.0])
}

/// The rig: A (`a`, the master) then B (`b`).
pub fn rig() -> Rig {
    Rig::new(vec![
        (
            "a".into(),
            Arm {
                model: jaco().chain("jaco"),
                world_from_base: world_from_base_a(),
            },
        ),
        (
            "b".into(),
            Arm {
                model: lwr4().chain("lwr4"),
                world_from_base: world_from_base_b(),
            },
        ),
    ])
    .expect("two named arms")
}

/// The centre and half range of stacked joint `j`.
pub fn centre_and_half(j: usize) -> (f64, f64) {
    if j < NA {
        (jaco().centre(j), jaco().half(j))
    } else {
        (lwr4().centre(j - NA), lwr4().half(j - NA))
    }
}

/// Configuration `k` of the table: `q_j = c_j + 0.8·h_j·sin(1.3k + 0.7j + 0.05kj)` inside the
/// limits (`c`, `h` the centre and half range of joint j), the C++ formula to the bit.
pub fn configuration(k: usize) -> [f64; N] {
    std::array::from_fn(|j| {
        let (c, h) = centre_and_half(j);
        let (kf, jf) = (k as f64, j as f64);
        c + 0.8 * h * (1.3 * kf + 0.7 * jf + 0.05 * kf * jf).sin()
    })
}

/// The whole table, configuration after configuration (`TABLE × N`).
pub fn table() -> Vec<f64> {
    (0..TABLE).flat_map(configuration).collect()
}

/// The configuration whose poses are the targets.
pub const NOMINAL: usize = 7;
/// `ẋ_Rd`: the relative task's feed-forward `[v; ω]` in A's tool frame.
pub const RELATIVE_TWIST: [f64; 6] = [0.01, 0.02, -0.01, 0.0, 0.01, 0.0];
/// `ẋ_Ad`: the master's feed-forward `[v; ω]` in the world (= A's base frame, not rotated).
pub const MASTER_TWIST: [f64; 6] = [0.0, 0.01, 0.02, 0.01, 0.0, -0.01];
/// `K_R` per row (1/s).
pub const RELATIVE_GAIN: f64 = 5.0;
/// `K_A` per row (1/s).
pub const MASTER_GAIN: f64 = 2.0;
/// The activation band: the outer 40 % of each half range.
pub const BAND: f64 = 0.4;

/// The targets: B's tool in A's tool frame and A's tool in the world, at [`NOMINAL`].
pub fn targets(rig: &Rig) -> (Pose, Pose) {
    let mut data = RigData::new(rig);
    data.update(rig, &configuration(NOMINAL))
        .expect("a finite configuration");
    (data.relative_pose(0, 1), *data.world_from_tool(0))
}

/// Joint `j`'s limit: the range of the table, thresholds [`BAND`] of the half range inside it,
/// gain `1/half²` (the C++ weights).
pub fn joint_limit(j: usize) -> JointLimit {
    let (c, h) = centre_and_half(j);
    JointLimit::symmetric_band(c - h, c + h, BAND * h, 1.0 / (h * h))
}

/// The formulas where the two jobs may differ.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formulas {
    /// The paper's (our defaults): `log(R_d·Rᵀ)`, eq. (15)'s tanh towards the nearer threshold.
    Paper,
    /// The C++ side's: `½·Σ rᵢ × r_dᵢ`, the cubic smoothstep towards the range's centre.
    Cpp,
}

/// The paper's stack for the job, in `form` with `inverse`.
pub fn config(rig: &Rig, form: HierarchyForm, inverse: InverseMethod) -> CooperativeConfig {
    config_with(rig, form, inverse, Formulas::Paper)
}

/// The stack for the job with `formulas`, in `form` with `inverse`.
pub fn config_with(
    rig: &Rig,
    form: HierarchyForm,
    inverse: InverseMethod,
    formulas: Formulas,
) -> CooperativeConfig {
    let (relative, _) = targets(rig);
    let mut config = CooperativeConfig::new(rig, 0);
    config.relative[1] = RelativeSpec {
        components: Components::ALL,
        gain: [RELATIVE_GAIN; 6],
        pose: Some(relative),
    };
    config.master_gain = [MASTER_GAIN; 6];
    config.joint_limits = (0..N).map(|j| Some(joint_limit(j))).collect();
    // P_AB: no promotion, each arm's repulsion projected by its own task's projector.
    config.priority = PriorityMode::Explicit(ArmSet::EMPTY);
    config.hierarchy = form;
    config.inverse = inverse;
    // The C++ step has no speed bound.
    config.max_joint_speed = 1e9;
    if formulas == Formulas::Cpp {
        config.orientation_error = OrientationError::Cross;
        config.activation = Activation::Cubic;
        config.repulsion_target = RepulsionTarget::Centre;
    }
    config
}

/// The controller for the job, both targets set with their feed-forward twists.
pub fn controller(form: HierarchyForm, inverse: InverseMethod) -> Controller {
    controller_with(form, inverse, Formulas::Paper)
}

/// The controller for the job with `formulas`, both targets set with their feed-forward twists.
pub fn controller_with(
    form: HierarchyForm,
    inverse: InverseMethod,
    formulas: Formulas,
) -> Controller {
    let rig = rig();
    let (relative, master) = targets(&rig);
    let stack = config_with(&rig, form, inverse, formulas)
        .stack(&rig)
        .unwrap();
    let mut controller = Controller::new(&rig, stack).expect("a valid stack");
    let set = |c: &mut Controller, name: &str, pose: &Pose, twist: [f64; 6]| {
        let id: TaskId = c.task_id(name).expect("the preset's task");
        c.set_pose_target(id, pose, &Twist::from_column_slice(&twist))
            .expect("a valid target");
    };
    set(&mut controller, "relative_b", &relative, RELATIVE_TWIST);
    set(&mut controller, "tool_a", &master, MASTER_TWIST);
    controller
}
