//! Where each arm's joint-limit repulsion sits in the hierarchy: below every level with the paper's
//! own-task projection (eq. 16), or *promoted* to a task level (eq. 18), chosen explicitly or
//! automatically per arm.
//!
//! In eq. (16) the repulsive velocity `q̇⁺ = [q̇⁺_A; q̇⁺_B]` enters as `P_R·P_X·q̇⁺`, below arm A's
//! world task. For an arm without spare redundancy the paper replaces its block of
//! `P_AB = diag(P_A, P_B)` by the identity (eq. 18): that arm's repulsion is promoted to the priority
//! of arm A's world task (level 2), still below the relative task. With two arms the four choices
//! are the paper's `P_AB` (none promoted), `P_IB` (A), `P_IA` (B) and `I` (both); with N arms a
//! promotion is any [`ArmSet`].
//!
//! **The automatic mode** ([`PriorityMode::Auto`]) decides per arm from the redundancy that the
//! levels down to the promotion level actually leave to it, not from `n − r` of the arm alone. With
//! `S` the stacked task rows of those levels, the self-motions that keep them all are `null(S)`, of
//! dimension `n − rank S`. Those that leave arm X still are `null(S) ∩ {q̇_X = 0}`, of dimension
//! `n_¬X − rank S_{:,¬X}` (¬X the other arms' joints, `S_{:,¬X}` their columns). The redundancy left
//! to X is the difference:
//!
//! `d_X = (n − rank S) − (n_¬X − rank S_{:,¬X})`,
//!
//! the dimension of the motions of X's joints that disturb none of those levels. X is promoted when
//! `d_X = 0`. The ranks are the *generic* ones: the largest over a few configurations drawn (with a
//! fixed seed) from the joint ranges when the controller is built, so that a singular start does not
//! change the decision and the projector does not switch during a run.
//!
//! This reproduces the paper's choices: Case I (both tasks x, y, yaw): `d_A = d_B = 0`, `I`;
//! Case II (both x, y): `d_A = d_B = 1`, `P_AB`; the experiment (Jaco 6 with a full pose task, LWR 7):
//! `d_A = 0`, `d_B = 1`, `P_IB`. In Case III (A: x, y, yaw; B: x, y) the paper counts one spare
//! degree of freedom for B, but with the relative task and A's full planar pose there is none:
//! `d_B = 0`, and the automatic mode promotes B as well (`I`), which the paper found necessary after
//! its `P_IB` run violated q_B1 (docs/controller.md).

use nalgebra::DMatrix;

use crate::kinematics::{Rig, RigData, MAX_ARMS};

/// A set of arms of a rig, by index (a bit mask of [`MAX_ARMS`] bits). Displayed as the list of
/// its indices, `{0, 2}`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Hash)]
pub struct ArmSet(u32);

impl std::fmt::Display for ArmSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{{")?;
        for (k, i) in self.iter().enumerate() {
            write!(f, "{}{i}", if k == 0 { "" } else { ", " })?;
        }
        write!(f, "}}")
    }
}

impl ArmSet {
    /// No arm.
    pub const EMPTY: ArmSet = ArmSet(0);

    /// The set of the listed arms (indices ≥ [`MAX_ARMS`] are ignored).
    pub fn of(arms: &[usize]) -> ArmSet {
        ArmSet(
            arms.iter()
                .filter(|&&i| i < MAX_ARMS)
                .fold(0, |m, &i| m | (1 << i)),
        )
    }

    /// Whether arm `i` is in the set.
    pub fn contains(self, i: usize) -> bool {
        i < MAX_ARMS && self.0 & (1 << i) != 0
    }

    /// The set with arm `i` added (ignored beyond [`MAX_ARMS`]).
    pub fn with(self, i: usize) -> ArmSet {
        if i < MAX_ARMS {
            ArmSet(self.0 | (1 << i))
        } else {
            self
        }
    }

    /// The number of arms in the set.
    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }

    /// Whether the set is empty.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }

    /// The arms in the set, ascending.
    pub fn iter(self) -> impl Iterator<Item = usize> {
        (0..MAX_ARMS).filter(move |&i| self.contains(i))
    }

    /// The largest index in the set plus one (0 for the empty set).
    pub fn span(self) -> usize {
        MAX_ARMS - self.0.leading_zeros() as usize
    }

    /// With two arms, the paper's name of the projector, arm `master` being the paper's A (the arm
    /// that follows the world trajectory) and the other one B: `P_AB` (none promoted), `P_IB` (the
    /// master), `P_IA` (the held arm) or `I` (both); with other arm counts (or a `master` outside
    /// the rig) the promoted arms' names joined by `+`, or `none`.
    pub fn promotion_name(self, names: &[String], master: usize) -> String {
        if names.len() == 2 && master < 2 {
            return match (self.contains(master), self.contains(1 - master)) {
                (false, false) => "P_AB",
                (true, false) => "P_IB",
                (false, true) => "P_IA",
                (true, true) => "I",
            }
            .into();
        }
        let promoted: Vec<&str> = self
            .iter()
            .filter_map(|i| names.get(i).map(String::as_str))
            .collect();
        if promoted.is_empty() {
            "none".into()
        } else {
            promoted.join("+")
        }
    }

    /// Parses the paper's names for two arms (`P_AB`, `P_IB`, `P_IA`, `I`; case-insensitive,
    /// underscore optional), arm 0 being the paper's A (the master).
    pub fn parse_paper_name(name: &str) -> Option<ArmSet> {
        match name.to_ascii_uppercase().replace('_', "").as_str() {
            "PAB" => Some(ArmSet::EMPTY),
            "PIB" => Some(ArmSet::of(&[0])),
            "PIA" => Some(ArmSet::of(&[1])),
            "I" => Some(ArmSet::of(&[0, 1])),
            _ => None,
        }
    }
}

/// How the stack places each arm's joint-limit term.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum PriorityMode {
    /// Promote each arm the higher levels leave no redundancy to (see the module docs).
    #[default]
    Auto,
    /// These arms are promoted, the others below every level (the paper's explicit choice).
    Explicit(ArmSet),
}

/// The redundancy that the levels down to the promotion level leave to each arm, and the promotion
/// that follows.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RedundancyAnalysis {
    /// `n − rank S`: self-motions keeping those levels.
    pub self_motion_dimension: usize,
    /// `d_X` per arm: the part of them that moves arm X's joints.
    pub left_to_arm: Vec<usize>,
}

impl RedundancyAnalysis {
    /// Promote each arm with no redundancy left.
    pub fn promotion(&self) -> ArmSet {
        ArmSet::of(
            &self
                .left_to_arm
                .iter()
                .enumerate()
                .filter(|(_, d)| **d == 0)
                .map(|(i, _)| i)
                .collect::<Vec<_>>(),
        )
    }
}

/// Computes the generic redundancy left to each arm by the task rows that `rows_at` writes for a
/// configuration (module docs). `rows_at(data, q, s)` appends the stacked task rows at `q` to `s`
/// (each row n long). Allocates; for construction.
pub fn analyse_redundancy(
    rig: &Rig,
    mut rows_at: impl FnMut(&RigData, &[f64], &mut Vec<Vec<f64>>),
) -> RedundancyAnalysis {
    let n = rig.dof();
    let mut data = RigData::new(rig);
    let mut rank_s = 0;
    let mut rank_others = vec![0; rig.arm_count()];
    let mut rng = crate::random::Rng::new(0x9e37_79b9_7f4a_7c15);
    for _ in 0..6 {
        let q: Vec<f64> = rig
            .arms()
            .iter()
            .flat_map(|arm| arm.model.ranges())
            .map(|range| {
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
                rng.range(lo, hi)
            })
            .collect();
        if data.update(rig, &q).is_err() {
            continue;
        }
        let mut rows = Vec::new();
        rows_at(&data, &q, &mut rows);
        let s = DMatrix::from_fn(rows.len(), n, |r, c| rows[r][c]);
        rank_s = rank_s.max(rank(&s));
        for (x, best) in rank_others.iter_mut().enumerate() {
            let joints = rig.joints(x);
            let others: Vec<usize> = (0..n).filter(|c| !joints.contains(c)).collect();
            let columns = DMatrix::from_fn(rows.len(), others.len(), |r, c| s[(r, others[c])]);
            *best = (*best).max(rank(&columns));
        }
    }
    let self_motion = n - rank_s;
    RedundancyAnalysis {
        self_motion_dimension: self_motion,
        left_to_arm: (0..rig.arm_count())
            .map(|x| {
                let n_others = n - rig.joints(x).len();
                self_motion.saturating_sub(n_others - rank_others[x])
            })
            .collect(),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_names_round_trip_and_other_counts_list_the_arms() {
        let two = vec!["a".to_string(), "b".to_string()];
        for name in ["P_AB", "P_IB", "P_IA", "I"] {
            let set = ArmSet::parse_paper_name(name).unwrap();
            assert_eq!(set.promotion_name(&two, 0), name);
        }
        // With arm 1 as the master, the roles and so the names swap.
        assert_eq!(ArmSet::of(&[1]).promotion_name(&two, 1), "P_IB");
        assert_eq!(ArmSet::of(&[0]).promotion_name(&two, 1), "P_IA");
        assert_eq!(ArmSet::of(&[0, 1]).promotion_name(&two, 1), "I");
        let three = vec!["a".to_string(), "b".to_string(), "c".to_string()];
        assert_eq!(ArmSet::of(&[0, 2]).promotion_name(&three, 0), "a+c");
        assert_eq!(ArmSet::EMPTY.promotion_name(&three, 0), "none");
        assert_eq!(ArmSet::of(&[0, 2]).iter().collect::<Vec<_>>(), vec![0, 2]);
        assert_eq!(ArmSet::of(&[0, 2]).span(), 3);
    }
}
