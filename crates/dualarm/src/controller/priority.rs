//! Where the joint-limit term sits in the hierarchy: eq. (16) with `P_AB`, or eq. (18) with
//! `P_IB`, `P_IA` or `I`, and the automatic choice.
//!
//! In eq. (16) the repulsive velocity `q̇⁺ = [q̇⁺_A; q̇⁺_B]` enters as `P_R·P_X·q̇⁺`, below arm A's
//! world task. For an arm without spare redundancy the paper replaces its block of
//! `P_AB = diag(P_A, P_B)` by the identity (eq. 18): that arm's repulsion is *promoted* to the
//! priority of arm A's world task (level 2), still below the relative task. [`Promotion`] says which
//! arms are promoted: none = `P_AB`, A = `P_IB`, B = `P_IA`, both = `I`.
//!
//! **The automatic mode** ([`PriorityMode::Auto`]) decides per arm from the redundancy that the two
//! higher levels actually leave to it, not from `n − r` of the arm alone. With
//! `S = [J_R(relative rows); [J_A 0](A's task rows)]`, the self-motions that keep both higher tasks
//! are `null(S)`, of dimension `n − rank S`. Those that leave arm X still are
//! `null(S) ∩ {q̇_X = 0}`, of dimension `n_Y − rank S_{:,Y}` (Y the other arm, `S_{:,Y}` its columns).
//! The redundancy left to X is the difference:
//!
//! `d_X = (n − rank S) − (n_Y − rank S_{:,Y})`,
//!
//! the dimension of the motions of X's joints that disturb neither higher task. X is promoted when
//! `d_X = 0`. The ranks are the *generic* ones: the largest over a few configurations drawn (with a
//! fixed seed) from the joint ranges when the controller is built, so that a singular start does not
//! change the decision and the projector does not switch during a run.
//!
//! This reproduces the paper's choices: Case I (both tasks x, y, yaw): `d_A = d_B = 0`, `I`;
//! Case II (both x, y): `d_A = d_B = 1`, `P_AB`; the experiment (Jaco 6 with a full pose task, LWR 7):
//! `d_A = 0`, `d_B = 1`, `P_IB`. In Case III (A: x, y, yaw; B: x, y) the paper counts one spare
//! degree of freedom for B, but with the relative task and A's full planar pose there is none:
//! `d_B = 0`, and the automatic mode promotes B as well (`I`), which the paper found necessary after
//! its `P_IB` run violated q_B1.

use nalgebra::DMatrix;

use crate::kinematics::{DualArm, DualArmData};
use crate::spatial::Components;

/// Which arms' joint-limit repulsion is promoted to the priority of arm A's world task.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Hash)]
pub struct Promotion {
    /// Arm A's repulsion at level 2 (identity block instead of P_A).
    pub a: bool,
    /// Arm B's repulsion at level 2 (identity block instead of P_B).
    pub b: bool,
}

impl Promotion {
    /// `P_AB` of eq. (16): no promotion.
    pub const P_AB: Promotion = Promotion { a: false, b: false };
    /// `P_IB` of eq. (18): arm A promoted (A non-redundant).
    pub const P_IB: Promotion = Promotion { a: true, b: false };
    /// `P_IA` of eq. (18): arm B promoted (B non-redundant).
    pub const P_IA: Promotion = Promotion { a: false, b: true };
    /// `I`: both promoted.
    pub const IDENTITY: Promotion = Promotion { a: true, b: true };

    /// The paper's name of the projector: `P_AB`, `P_IB`, `P_IA` or `I`.
    pub fn name(self) -> &'static str {
        match (self.a, self.b) {
            (false, false) => "P_AB",
            (true, false) => "P_IB",
            (false, true) => "P_IA",
            (true, true) => "I",
        }
    }

    /// Parses `P_AB`, `P_IB`, `P_IA` or `I` (case-insensitive, underscore optional).
    pub fn parse(name: &str) -> Option<Promotion> {
        match name.to_ascii_uppercase().replace('_', "").as_str() {
            "PAB" => Some(Promotion::P_AB),
            "PIB" => Some(Promotion::P_IB),
            "PIA" => Some(Promotion::P_IA),
            "I" => Some(Promotion::IDENTITY),
            _ => None,
        }
    }
}

/// How the controller places the joint-limit term.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PriorityMode {
    /// Decide per arm from the redundancy the higher levels leave to it (see the module docs).
    #[default]
    Auto,
    /// The paper's explicit choice.
    Explicit(Promotion),
}

/// The redundancy that levels 1 and 2 leave to each arm, and the promotion that follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RedundancyAnalysis {
    /// `n − rank S`: self-motions keeping both higher tasks.
    pub self_motion_dimension: usize,
    /// `d_A`: the part of them that moves arm A's joints.
    pub left_to_a: usize,
    /// `d_B`: the part of them that moves arm B's joints.
    pub left_to_b: usize,
}

impl RedundancyAnalysis {
    /// Promote each arm with no redundancy left.
    pub fn promotion(&self) -> Promotion {
        Promotion {
            a: self.left_to_a == 0,
            b: self.left_to_b == 0,
        }
    }
}

/// Computes the generic redundancy left to each arm (module docs). Allocates; for construction.
pub fn analyse_redundancy(
    arms: &DualArm,
    relative_rows: Components,
    arm_a_rows: Components,
) -> RedundancyAnalysis {
    let n_a = arms.a.model.dof();
    let n_b = arms.b.model.dof();
    let n = n_a + n_b;
    let mut data = DualArmData::new(arms);
    let mut rank_s = 0;
    let mut rank_cols_a = 0;
    let mut rank_cols_b = 0;
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut draw = |range: crate::model::JointRange| {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let u = (seed >> 11) as f64 / (1u64 << 53) as f64;
        let lo = if range.lower.is_finite() {
            range.lower
        } else {
            -std::f64::consts::PI
        };
        let hi = if range.upper.is_finite() {
            range.upper
        } else {
            std::f64::consts::PI
        };
        lo + (hi - lo) * u
    };
    for _ in 0..6 {
        let q_a: Vec<f64> = arms.a.model.ranges().map(&mut draw).collect();
        let q_b: Vec<f64> = arms.b.model.ranges().map(&mut draw).collect();
        if data.update(arms, &q_a, &q_b).is_err() {
            continue;
        }
        let jr = data.relative_jacobian_in_a_tool();
        let world_rot = arms.a.world_from_base.rotation.matrix();
        let ja = data.a.jacobian_in_base();
        let rows_r: Vec<usize> = (0..6).filter(|r| relative_rows.contains_row(*r)).collect();
        let rows_a: Vec<usize> = (0..6).filter(|r| arm_a_rows.contains_row(*r)).collect();
        let mut s = DMatrix::<f64>::zeros(rows_r.len() + rows_a.len(), n);
        for (i, &r) in rows_r.iter().enumerate() {
            for c in 0..n {
                s[(i, c)] = jr[(r, c)];
            }
        }
        for c in 0..n_a {
            let col = ja.column(c);
            let v = world_rot * nalgebra::Vector3::new(col[0], col[1], col[2]);
            let w = world_rot * nalgebra::Vector3::new(col[3], col[4], col[5]);
            let world = [v.x, v.y, v.z, w.x, w.y, w.z];
            for (i, &r) in rows_a.iter().enumerate() {
                s[(rows_r.len() + i, c)] = world[r];
            }
        }
        rank_s = rank_s.max(rank(&s));
        rank_cols_a = rank_cols_a.max(rank(&s.columns(0, n_a).into_owned()));
        rank_cols_b = rank_cols_b.max(rank(&s.columns(n_a, n_b).into_owned()));
    }
    let self_motion = n - rank_s;
    RedundancyAnalysis {
        self_motion_dimension: self_motion,
        left_to_a: self_motion.saturating_sub(n_b - rank_cols_b),
        left_to_b: self_motion.saturating_sub(n_a - rank_cols_a),
    }
}

fn rank(m: &DMatrix<f64>) -> usize {
    if m.nrows() == 0 || m.ncols() == 0 {
        return 0;
    }
    let svd = m.clone().svd(false, false);
    let largest = svd.singular_values.max();
    let tolerance = 1e-9 * largest.max(1e-300) * (m.nrows().max(m.ncols()) as f64);
    svd.singular_values
        .iter()
        .filter(|s| **s > tolerance)
        .count()
}
