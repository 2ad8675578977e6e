//! A strict task hierarchy by null-space projection, with any number of levels, in two forms.
//!
//! Level i has a task Jacobian `J_i` (6×n with a row mask, see [`super::inverse`]), a desired
//! task velocity `v_i` (feed-forward plus feedback) and optionally a joint-space velocity `u_i`
//! added at the same priority; a last joint-space velocity `u_∞` may be added below all levels.
//!
//! **The paper's form** (eq. 10 and 16; Chiaverini 1997, "P₁·J₂⁺"):
//!
//! `q̇ = J₁⁺v₁ + u₁ + P₁( J₂⁺v₂ + u₂ + P₂( ··· + P_L u_∞ ) )`, with `P_i = I − J_i⁺J_i`.
//!
//! Level 1 is met exactly when it is feasible; a lower level i is met only approximately, since
//! `J_i·P_{i−1}·J_i⁺ ≠ I` in general, and its solution ignores what the higher levels already do
//! along `J_i`. This is the form the paper writes (paper note 6).
//!
//! **The exact recursive form** (Nakamura 1987; Siciliano-Slotine 1991):
//!
//! `q̇₀ = 0`, `q̇_i = q̇_{i−1} + (J_i·Pᴬ_{i−1})⁺·(v_i − J_i·q̇_{i−1}) + Pᴬ_{i−1}·u_i`, then
//! `q̇ = q̇_L + Pᴬ_L·u_∞`,
//!
//! where `Pᴬ_i` projects onto the null space of the stacked `[J₁; …; J_i]`
//! (`Pᴬ_i = Pᴬ_{i−1} − (J_iPᴬ_{i−1})⁺(J_iPᴬ_{i−1})`, `Pᴬ₀ = I`). Each level is met exactly whenever
//! it is feasible inside the null space of the levels above, and never disturbs them.
//!
//! With the exact inverse both forms give level 1 exactly; with the damped inverse every level is
//! met in the damped least-squares sense near singularities. Projectors are never formed: each is
//! applied to vectors through its level's Gram matrix.

// Index loops mirror the matrix formulas (rows, columns, pivots) and are kept as written.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix6xX, Vector6};

use crate::linalg::inverse::{multiply, InverseMethod, InverseReport, RowInverse};
use crate::spatial::Components;

/// Which form of the hierarchy a solver uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum HierarchyForm {
    /// Eq. (10)/(16) of the paper: `J₁⁺v₁ + P₁(J₂⁺v₂ + P₂(…))`.
    #[default]
    Paper,
    /// The exact recursive form `(J_i·Pᴬ_{i−1})⁺(v_i − J_i·q̇_{i−1})`.
    Exact,
}

/// One level of a hierarchy, borrowed for one solve.
#[derive(Clone, Copy, Debug)]
pub struct Level<'a> {
    /// The task Jacobian, 6×n; only the rows in `rows` count.
    pub jacobian: &'a Matrix6xX<f64>,
    /// The task's rows.
    pub rows: Components,
    /// The desired task velocity (rows outside `rows` ignored).
    pub desired: &'a Vector6<f64>,
    /// A joint-space velocity added at this level's priority (length n), if any.
    pub joint_velocity: Option<&'a [f64]>,
}

/// What a solve found at one level.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LevelReport {
    /// The inverse of the level's (projected, in the exact form) Jacobian.
    pub inverse: InverseReport,
    /// `‖J_i·q̇ − v_i‖` over the level's rows, for the final q̇ (task-space units).
    pub residual: f64,
    /// Whether the level is met up to `1e-6·(1 + ‖v_i‖)`. In the paper's form a lower level is in
    /// general not met exactly even when it is feasible (its residual is the form's lag); in the
    /// exact form `false` means the level conflicts with the ones above or is singular.
    pub met: bool,
}

/// Buffers for a hierarchy of up to `max_levels` levels over n joints, sized once.
#[derive(Clone, Debug)]
pub struct Hierarchy {
    form: HierarchyForm,
    n: usize,
    /// Per level: the inverse (of J_i, or of J_i·Pᴬ_{i−1} in the exact form).
    inverses: Vec<RowInverse>,
    /// Per level: the Jacobian the inverse belongs to (J_i copied, or J_i·Pᴬ_{i−1}).
    jacobians: Vec<Matrix6xX<f64>>,
    levels_used: usize,
    reports: Vec<LevelReport>,
    scratch: Vec<f64>,
    row_buffer: Vec<f64>,
}

impl Hierarchy {
    /// Allocates: buffers for `max_levels` levels over `n` joints.
    pub fn new(n: usize, max_levels: usize, form: HierarchyForm, method: InverseMethod) -> Self {
        Hierarchy {
            form,
            n,
            inverses: vec![RowInverse::new(method); max_levels],
            jacobians: vec![Matrix6xX::zeros(n); max_levels],
            levels_used: 0,
            reports: vec![LevelReport::default(); max_levels],
            scratch: vec![0.0; n],
            row_buffer: vec![0.0; n],
        }
    }

    /// The form.
    pub fn form(&self) -> HierarchyForm {
        self.form
    }

    /// The number of joints n.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Solves the hierarchy for `levels` (highest priority first) and the lowest-priority
    /// joint-space velocity `bottom`, writing q̇ into `out` (length n). Never allocates.
    ///
    /// Returns `false` (and writes zeros) if there are more levels than the buffers hold or a
    /// dimension does not fit.
    pub fn solve(&mut self, levels: &[Level<'_>], bottom: Option<&[f64]>, out: &mut [f64]) -> bool {
        let n = self.n;
        let fits = levels.len() <= self.inverses.len()
            && out.len() == n
            && bottom.is_none_or(|b| b.len() == n)
            && levels
                .iter()
                .all(|l| l.jacobian.ncols() == n && l.joint_velocity.is_none_or(|u| u.len() == n));
        if !fits {
            out.fill(0.0);
            return false;
        }
        self.levels_used = levels.len();
        match self.form {
            HierarchyForm::Paper => self.solve_paper(levels, bottom, out),
            HierarchyForm::Exact => self.solve_exact(levels, bottom, out),
        }
        for (i, level) in levels.iter().enumerate() {
            let achieved = multiply(level.jacobian, level.rows, out);
            let mut error = 0.0f64;
            let mut scale = 0.0f64;
            for r in 0..6 {
                if level.rows.contains_row(r) {
                    error += (achieved[r] - level.desired[r]).powi(2);
                    scale += level.desired[r].powi(2);
                }
            }
            self.reports[i].residual = error.sqrt();
            self.reports[i].met = error.sqrt() <= 1e-6 * (1.0 + scale.sqrt());
        }
        true
    }

    fn solve_paper(&mut self, levels: &[Level<'_>], bottom: Option<&[f64]>, out: &mut [f64]) {
        // The levels' own Jacobians are used as they are: no copy.
        for (i, level) in levels.iter().enumerate() {
            let report = self.inverses[i].factor(level.jacobian, level.rows);
            self.reports[i].inverse = report;
        }
        // Innermost first: t = u_∞; t ← J_i⁺v_i + u_i + P_i·t.
        let mut zero = match bottom {
            Some(b) => {
                out.copy_from_slice(b);
                false
            }
            None => {
                out.fill(0.0);
                true
            }
        };
        for (i, level) in levels.iter().enumerate().rev() {
            // P_i·t + J_i⁺v_i = t + J_i⁺(v_i − J_i·t): one solve instead of two (the projector and
            // the inverse share the same Gram factor, damped or not).
            if zero {
                self.inverses[i].add_pinv(level.jacobian, level.desired, out);
            } else {
                let residual = level.desired - multiply(level.jacobian, level.rows, out);
                self.inverses[i].add_pinv(level.jacobian, &residual, out);
            }
            zero = false;
            if let Some(u) = level.joint_velocity {
                for (o, ui) in out.iter_mut().zip(u) {
                    *o += ui;
                }
            }
        }
    }

    fn solve_exact(&mut self, levels: &[Level<'_>], bottom: Option<&[f64]>, out: &mut [f64]) {
        out.fill(0.0);
        for (i, level) in levels.iter().enumerate() {
            // Ĵ_i = J_i·Pᴬ_{i−1}: each selected row projected (Pᴬ is symmetric).
            for r in 0..6 {
                if !level.rows.contains_row(r) {
                    for c in 0..self.n {
                        self.jacobians[i][(r, c)] = 0.0;
                    }
                    continue;
                }
                for c in 0..self.n {
                    self.row_buffer[c] = level.jacobian[(r, c)];
                }
                let mut row = std::mem::take(&mut self.row_buffer);
                self.project_levels(i, &mut row);
                for c in 0..self.n {
                    self.jacobians[i][(r, c)] = row[c];
                }
                self.row_buffer = row;
            }
            let report = self.inverses[i].factor(&self.jacobians[i], level.rows);
            self.reports[i].inverse = report;
            // v_i − J_i·q̇_{i−1}
            let achieved = multiply(level.jacobian, level.rows, out);
            let correction = level.desired - achieved;
            self.inverses[i].add_pinv(&self.jacobians[i], &correction, out);
            if let Some(u) = level.joint_velocity {
                self.scratch.copy_from_slice(u);
                let mut s = std::mem::take(&mut self.scratch);
                self.project_levels(i, &mut s);
                for (o, si) in out.iter_mut().zip(&s) {
                    *o += si;
                }
                self.scratch = s;
            }
        }
        if let Some(b) = bottom {
            self.scratch.copy_from_slice(b);
            let mut s = std::mem::take(&mut self.scratch);
            self.project_levels(levels.len(), &mut s);
            for (o, si) in out.iter_mut().zip(&s) {
                *o += si;
            }
            self.scratch = s;
        }
    }

    /// `x ← Pᴬ_k·x` (exact form: the projector onto the null space of the stacked first k levels)
    /// using the factorisations of the current solve. Requires `k ≤` the levels solved.
    fn project_levels(&self, k: usize, x: &mut [f64]) {
        // Pᴬ_k x = y − Ĵ_k⁺(Ĵ_k y) with y = Pᴬ_{k−1} x, and Ĵ_k y = Ĵ_k x' for y in range(Pᴬ_{k−1}).
        for i in 0..k {
            self.inverses[i].project(&self.jacobians[i], x);
        }
    }

    /// Applies to `x` the null-space projection below the first `k` levels of the last solve, in
    /// the solver's form: `P₁·P₂···P_k·x` (paper) or `Pᴬ_k·x` (exact). Use it to add a joint-space
    /// velocity at priority k+1 after a solve; `levels` must be those of that solve. `k` is clamped
    /// to the levels solved.
    pub fn project_below(&self, levels: &[Level<'_>], k: usize, x: &mut [f64]) {
        let k = k.min(self.levels_used).min(levels.len());
        match self.form {
            HierarchyForm::Exact => self.project_levels(k, x),
            HierarchyForm::Paper => {
                for i in (0..k).rev() {
                    self.inverses[i].project(levels[i].jacobian, x);
                }
            }
        }
    }

    /// What the last solve found at each level.
    pub fn reports(&self) -> &[LevelReport] {
        &self.reports[..self.levels_used]
    }
}
