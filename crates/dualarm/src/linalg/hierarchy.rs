//! A strict task hierarchy by null-space projection, with any number of levels of any height, in
//! two forms.
//!
//! Level i has a task Jacobian `J_i` (a [`TaskMatrix`]: rows × n), a desired task velocity `v_i`
//! (feed-forward plus feedback) and optionally a joint-space velocity `u_i` added at the same
//! priority; a last joint-space velocity `u_∞` may be added below all levels.
//!
//! **The paper's form** (eq. 10 and 16; Chiaverini 1997, "P₁·J₂⁺"):
//!
//! `q̇ = J₁⁺v₁ + u₁ + P₁( J₂⁺v₂ + u₂ + P₂( ··· + P_L u_∞ ) )`, with `P_i = I − J_i⁺J_i`.
//!
//! Level 1 is met exactly when it is feasible; a lower level i is met only approximately, since
//! `J_i·P_{i−1}·J_i⁺ ≠ I` in general, and its solution ignores what the higher levels already do
//! along `J_i` (docs/controller.md).
//!
//! **The exact recursive form** (Nakamura 1987; Siciliano-Slotine 1991):
//!
//! `q̇₀ = 0`, `q̇_i = q̇_{i−1} + (J_i·Pᴬ_{i−1})⁺·(v_i − J_i·q̇_{i−1}) + Pᴬ_{i−1}·u_i`, then
//! `q̇ = q̇_L + Pᴬ_L·u_∞`,
//!
//! where `Pᴬ_i` projects onto the null space of the stacked `[J₁; …; J_i]`
//! (`Pᴬ_i = Pᴬ_{i−1} − (J_iPᴬ_{i−1})⁺(J_iPᴬ_{i−1})`, `Pᴬ₀ = I`). Each level is met exactly whenever
//! it is feasible inside the null space of the levels above, and never disturbs them while none of
//! them is damped.
//!
//! With the exact inverse both forms give level 1 exactly; with the damped inverse every level is
//! met in the damped least-squares sense near singularities. Projectors are never formed: each is
//! applied to vectors through its level's Gram matrix.
//!
//! With a damped level above level i (exact form), `Pᴬ_{i−1} = P̂_{i−1}···P̂₁` with
//! `P̂_j = I − Ĵ_j⁺Ĵ_j` is no projector (it leaves a damped level's directions partly to the levels
//! below); level i then uses `Ĵ_i = J_i·Pᴬ_{i−1}` and contributes `Pᴬ_{i−1}·Ĵ_i⁺·(v_i − J_i·q̇_{i−1})`,
//! whose effect on its own task is `Ĵ_i·Ĵ_i⁺` of its correction (without the map it could cancel
//! many times the motion of the damped level above: docs/controller.md, "The stack of tasks").
//!
//! [`Hierarchy::solve`] computes q̇ and each level's inverse; [`Hierarchy::evaluate`] measures
//! each level's residual on the command finally sent (after any scaling), so that a report never
//! says a level is met when the command does not meet it.

// Index loops mirror the matrix formulas (rows, columns, pivots) and are kept as written.
#![allow(clippy::needless_range_loop)]

use nalgebra::Vector6;

use crate::linalg::bounded::{BoundedSolver, JointVelocity, TaskBlock, VelocityBox};
use crate::linalg::inverse::{multiply, InverseMethod, InverseReport};
use crate::linalg::matrix::{LevelShape, TaskInverse, TaskMatrix};

/// Which form of the hierarchy a solver uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum HierarchyForm {
    /// Eq. (10)/(16) of the paper: `J₁⁺v₁ + P₁(J₂⁺v₂ + P₂(…))`.
    #[default]
    Paper,
    /// The exact recursive form `(J_i·Pᴬ_{i−1})⁺(v_i − J_i·q̇_{i−1})`.
    Exact,
}

impl HierarchyForm {
    /// `paper` or `exact`, as in files and summaries.
    pub fn name(self) -> &'static str {
        match self {
            HierarchyForm::Paper => "paper",
            HierarchyForm::Exact => "exact",
        }
    }
}

/// One level of a hierarchy, borrowed for one solve.
#[derive(Clone, Copy, Debug)]
pub struct Level<'a> {
    /// The task Jacobian, rows × n.
    pub jacobian: &'a TaskMatrix,
    /// The desired task velocity, [`TaskMatrix::height`] entries (unselected rows ignored).
    pub desired: &'a [f64],
    /// A joint-space velocity added at this level's priority (length n), if any.
    pub joint_velocity: Option<&'a [f64]>,
}

/// What a solve found at one level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelReport {
    /// The inverse of the level's (projected, in the exact form) Jacobian.
    pub inverse: InverseReport,
    /// `‖J_i·q̇ − v_i‖` over the level's rows for the command evaluated by
    /// [`Hierarchy::evaluate`] (task-space units).
    pub residual: f64,
    /// Whether the level is met by that command up to `1e-6·(1 + ‖v_i‖)`. In the paper's form a
    /// lower level is in general not met exactly even when it is feasible (its residual is the
    /// form's lag); in the exact form `false` means the level conflicts with the ones above, is
    /// singular, or the command was scaled down.
    pub met: bool,
    /// [`Hierarchy::solve_bounded`]: the factor s ∈ [0, 1] by which the level's contribution was
    /// scaled to stay inside the box, or held at its limit ([`Hierarchy::solve_bounded_limited`])
    /// (1: the level fits; always 1 for [`Hierarchy::solve`]).
    pub scale: f64,
    /// [`Hierarchy::solve_bounded`]: how many joints the level holds at an edge of the box in its
    /// own solution, the command after it (which: [`Hierarchy::saturated_joints`]; a level below
    /// may move such a joint back inside, within this level's null space).
    pub saturated: u16,
    /// [`Hierarchy::solve_bounded`]: the joint (index into the command) whose edge stopped the
    /// level's scale below its limit because no saturation could make room for it (its motion
    /// lies in what the level's own rows and the joints it holds determine: e.g. the base joint
    /// of a square task); at its edge in the command after this level, like the held joints. At
    /// scale 0 it was at its edge already when the level started (a level above put it there).
    /// `None` when the level fits, its scale was limited from outside (a rise limit, or the
    /// check that drops a level that disturbs the ones above), or its saturated joints alone
    /// hold it back. (`u16` like the other counts of this `Copy` report.)
    pub limiting_joint: Option<u16>,
}

impl Default for LevelReport {
    fn default() -> LevelReport {
        LevelReport {
            inverse: InverseReport::default(),
            residual: 0.0,
            met: false,
            scale: 1.0,
            saturated: 0,
            limiting_joint: None,
        }
    }
}

/// What [`Hierarchy::solve_bounded`] did beyond the levels' reports.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct BoundedSolve {
    /// Whether the command without bounds left the box, so that SNS ran level by level.
    pub active: bool,
    /// The scale of the joint-space velocity below every level (`bottom`), 1 if it fits or there is
    /// none.
    pub bottom_scale: f64,
    /// The number of joints at an edge of the box in the command written.
    pub at_edge: usize,
}

/// Why a solve could not run. The buffers were sized for other levels: a programming error of the
/// caller, reported instead of a panic.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum HierarchyError {
    /// More levels than the hierarchy was built for.
    #[error("{given} levels given, the hierarchy holds {capacity}")]
    TooManyLevels {
        /// Levels given.
        given: usize,
        /// Levels the buffers hold.
        capacity: usize,
    },
    /// A Jacobian, a desired velocity or a joint-space vector does not fit.
    #[error("level {level}: a matrix or vector does not fit the hierarchy's buffers")]
    Shape {
        /// The level (from 0; the number of levels for the output or `u_∞`).
        level: usize,
    },
}

/// Buffers for a hierarchy over n joints, sized once for given level shapes.
#[derive(Clone, Debug)]
pub struct Hierarchy {
    form: HierarchyForm,
    n: usize,
    /// Per level: the inverse (of J_i, or of J_i·Pᴬ_{i−1} in the exact form).
    inverses: Vec<TaskInverse>,
    /// Exact form, per level: `J_i·Pᴬ_{i−1}`.
    projected: Vec<TaskMatrix>,
    levels_used: usize,
    reports: Vec<LevelReport>,
    scratch: Vec<f64>,
    row_buffer: Vec<f64>,
    /// Task-space scratch, as long as the tallest level.
    task: Vec<f64>,
    correction: Vec<f64>,
    method: InverseMethod,
    /// Saturation in the null space ([`Hierarchy::solve_bounded`]).
    bounded: BoundedSolver,
    command: Vec<f64>,
    /// SNS: the command after each level (row-major, levels × n), for the check that no level
    /// moved it off a level above ([`keep_above`]).
    after: Vec<f64>,
    /// Paper form, SNS: per level `J_i·P₁···P_{i−1}` and its inverse.
    paper_projected: Vec<TaskMatrix>,
    paper_inverses: Vec<TaskInverse>,
    /// Paper form: how many levels [`Hierarchy::factor`] factored for the next solve (0: none).
    factored: usize,
    /// SNS, per level: the rows of the level's matrix M mapped by the null-space map Q above it
    /// (`Q·Mᵣᵀ` as row r), when Q is not a projector.
    null_rows: Vec<TaskMatrix>,
    /// SNS, paper form, per level: the columns outside of which its Jacobian is zero.
    spans: Vec<(usize, usize)>,
    /// SNS, per level (levels × n): the joints the level holds at an edge, in the order they were
    /// saturated; the first `reports[k].saturated` of row k are valid.
    held: Vec<usize>,
    /// Exact form: the bottom term as the last solve added it, `Pᴬ_k·u_∞`, and whether it is
    /// there (SNS starts its bottom level from it instead of projecting `u_∞` again).
    bottom_projected: Vec<f64>,
    bottom_projected_valid: bool,
}

impl Hierarchy {
    /// Allocates: buffers for levels of the given shapes over `n` joints.
    pub fn new(
        n: usize,
        shapes: &[LevelShape],
        form: HierarchyForm,
        method: InverseMethod,
    ) -> Hierarchy {
        let height = shapes
            .iter()
            .map(|s| match s {
                LevelShape::Six => 6,
                LevelShape::Dense { rows } => *rows,
            })
            .max()
            .unwrap_or(6);
        Hierarchy {
            form,
            n,
            inverses: shapes
                .iter()
                .map(|s| TaskInverse::new(*s, method))
                .collect(),
            projected: match form {
                HierarchyForm::Exact => shapes.iter().map(|s| TaskMatrix::zeros(*s, n)).collect(),
                HierarchyForm::Paper => Vec::new(),
            },
            levels_used: 0,
            reports: vec![LevelReport::default(); shapes.len()],
            scratch: vec![0.0; n],
            row_buffer: vec![0.0; n],
            bottom_projected: vec![0.0; n],
            bottom_projected_valid: false,
            task: vec![0.0; height],
            correction: vec![0.0; height],
            method,
            bounded: BoundedSolver::new(n, height),
            command: vec![0.0; n],
            after: vec![0.0; n * shapes.len()],
            paper_projected: match form {
                HierarchyForm::Paper => shapes.iter().map(|s| TaskMatrix::zeros(*s, n)).collect(),
                HierarchyForm::Exact => Vec::new(),
            },
            paper_inverses: match form {
                HierarchyForm::Paper => shapes
                    .iter()
                    .map(|s| TaskInverse::new(*s, method))
                    .collect(),
                HierarchyForm::Exact => Vec::new(),
            },
            factored: 0,
            null_rows: shapes.iter().map(|s| TaskMatrix::zeros(*s, n)).collect(),
            spans: vec![(0, n); shapes.len()],
            held: vec![0; n * shapes.len()],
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

    fn check(
        &self,
        levels: &[Level<'_>],
        bottom: Option<&[f64]>,
        out: &[f64],
    ) -> Result<(), HierarchyError> {
        self.check_levels(levels)?;
        let n = self.n;
        if out.len() != n || bottom.is_some_and(|b| b.len() != n) {
            return Err(HierarchyError::Shape {
                level: levels.len(),
            });
        }
        Ok(())
    }

    fn check_levels(&self, levels: &[Level<'_>]) -> Result<(), HierarchyError> {
        if levels.len() > self.inverses.len() {
            return Err(HierarchyError::TooManyLevels {
                given: levels.len(),
                capacity: self.inverses.len(),
            });
        }
        let n = self.n;
        for (i, level) in levels.iter().enumerate() {
            let fits = level.jacobian.ncols() == n
                && level.desired.len() == level.jacobian.height()
                && level.jacobian.height() <= self.task.len()
                && self.inverses[i].fits(level.jacobian.shape())
                && level.joint_velocity.is_none_or(|u| u.len() == n);
            if !fits {
                return Err(HierarchyError::Shape { level: i });
            }
        }
        Ok(())
    }

    /// Paper form: factorises the levels' Jacobians now, as the next [`Hierarchy::solve`] (or
    /// [`Hierarchy::solve_bounded`]) would, and lets it use these factors instead: a caller that
    /// needs a level's inverse before the solve ([`Hierarchy::inverse`], e.g. for a projector onto
    /// the null space of one arm's task that is also a level) gets the very factor the solve uses,
    /// at no extra cost. The levels' Jacobians must not change until that solve. The exact form
    /// factors the projected Jacobians inside its solve: there this does nothing.
    pub fn factor(&mut self, levels: &[Level<'_>]) -> Result<(), HierarchyError> {
        self.factored = 0;
        if self.form != HierarchyForm::Paper {
            return Ok(());
        }
        self.check_levels(levels)?;
        for (i, level) in levels.iter().enumerate() {
            self.reports[i].inverse = self.inverses[i].factor(level.jacobian);
        }
        self.factored = levels.len();
        Ok(())
    }

    /// The inverse of level `level` from the last [`Hierarchy::factor`] or solve: of `J_i` (paper
    /// form) or of `J_i·Pᴬ_{i−1}` (exact form).
    pub fn inverse(&self, level: usize) -> Option<&TaskInverse> {
        self.inverses.get(level)
    }

    /// Solves the hierarchy for `levels` (highest priority first) and the lowest-priority
    /// joint-space velocity `bottom`, writing q̇ into `out` (length n). Never allocates. On an error
    /// (levels that do not fit the buffers) `out` is zero.
    pub fn solve(
        &mut self,
        levels: &[Level<'_>],
        bottom: Option<&[f64]>,
        out: &mut [f64],
    ) -> Result<(), HierarchyError> {
        // Factors from `factor` serve the next solve only, and only for as many levels.
        let factored = std::mem::take(&mut self.factored) == levels.len();
        if let Err(e) = self.check(levels, bottom, out) {
            out.fill(0.0);
            self.levels_used = 0;
            self.bottom_projected_valid = false;
            return Err(e);
        }
        self.levels_used = levels.len();
        self.bottom_projected_valid = false;
        for report in &mut self.reports[..levels.len()] {
            report.scale = 1.0;
            report.saturated = 0;
            report.limiting_joint = None;
        }
        match self.form {
            HierarchyForm::Paper => self.solve_paper(levels, bottom, out, factored),
            HierarchyForm::Exact => self.solve_exact(levels, bottom, out),
        }
        Ok(())
    }

    /// Solves the hierarchy as [`Hierarchy::solve`] does, then keeps the command inside `bounds`
    /// by saturation in the null space (SNS, [`crate::linalg::bounded`]): when the command without
    /// bounds leaves the box, the levels are solved again from the top, each inside the box and in
    /// the null space of the levels above it, in the solver's form; a joint that would leave the box
    /// is held at its edge and the level solved again with the others, and a level that cannot fit
    /// is scaled (same direction, factor < 1), the levels below using what is left. The first level
    /// starts from the point of the box nearest to zero. When the command without bounds fits, it
    /// is written as it is. Each level's report gets its scale and saturated joints. Never
    /// allocates; on an error `out` is zero.
    ///
    /// Level i asks for `J_i·q̇ = J_i·q̇_{i−1} + s·(v_i − J_i·q̇_{i−1})` within the null space of the
    /// levels above: `Pᴬ_{i−1}` in the exact form, the paper form's own `P₁···P_{i−1}` in the paper
    /// form. In the paper form a level below the first that fits in the box contributes as eq. (16)
    /// does (`P₁···P_{i−1}·(J_i⁺v_i + u_i)`); one that does not is solved for what reaches its task
    /// (`(J_i·P₁···P_{i−1})⁺`: saturating eq. (16)'s projected pre-image would not control the task
    /// it produces).
    pub fn solve_bounded(
        &mut self,
        levels: &[Level<'_>],
        bottom: Option<&[f64]>,
        bounds: &VelocityBox<'_>,
        out: &mut [f64],
    ) -> Result<BoundedSolve, HierarchyError> {
        self.solve_bounded_limited(levels, bottom, bounds, &[], out)
    }

    /// [`Hierarchy::solve_bounded`] with a limit on each level's scale: level i takes the largest
    /// scale s ≤ `max_scales[i]` that fits in the box (an entry of 1 or more: no limit; one below
    /// 0, or NaN: 0). `max_scales` holds one entry per level, or none (no limits: the same as
    /// [`Hierarchy::solve_bounded`]); another length is a [`HierarchyError::Shape`]. When a level
    /// is held below 1 the levels are solved again from the top as by SNS even if the command
    /// without bounds fits, and each report says its scale; the term below every level is not
    /// limited. A level that fits contributes its unbounded contribution times its limit (in the
    /// paper form, eq. (16)'s). Used to let a level that was scaled come back at a bounded rate
    /// ([`crate::controller::JointBounds`]'s `max_scale_rise_per_s`). [`BoundedSolve::active`]
    /// still says whether the command without bounds left the box.
    pub fn solve_bounded_limited(
        &mut self,
        levels: &[Level<'_>],
        bottom: Option<&[f64]>,
        bounds: &VelocityBox<'_>,
        max_scales: &[f64],
        out: &mut [f64],
    ) -> Result<BoundedSolve, HierarchyError> {
        let limits_fit = max_scales.is_empty() || max_scales.len() == levels.len();
        if bounds.lower.len() != self.n || bounds.upper.len() != self.n || !limits_fit {
            out.fill(0.0);
            self.levels_used = 0;
            self.factored = 0;
            return Err(HierarchyError::Shape {
                level: levels.len(),
            });
        }
        self.solve(levels, bottom, out)?;
        let mut result = BoundedSolve {
            active: false,
            bottom_scale: 1.0,
            at_edge: 0,
        };
        let limit = |k: usize| level_limit(max_scales, k);
        result.active = !bounds.contains(out);
        if result.active || (0..levels.len()).any(|k| limit(k) < 1.0) {
            result.bottom_scale = self.saturate(levels, bottom, bounds, max_scales, out);
        }
        result.at_edge = out
            .iter()
            .zip(bounds.lower.iter().zip(bounds.upper))
            .filter(|(v, (lo, hi))| **v <= **lo || **v >= **hi)
            .count();
        Ok(result)
    }

    /// SNS from the top (see [`Hierarchy::solve_bounded`]); returns the bottom term's scale.
    fn saturate(
        &mut self,
        levels: &[Level<'_>],
        bottom: Option<&[f64]>,
        bounds: &VelocityBox<'_>,
        max_scales: &[f64],
        out: &mut [f64],
    ) -> f64 {
        let Hierarchy {
            form,
            inverses,
            projected,
            reports,
            task,
            correction,
            method,
            bounded,
            command,
            row_buffer,
            scratch,
            paper_projected,
            paper_inverses,
            null_rows,
            spans,
            bottom_projected,
            bottom_projected_valid,
            after,
            held,
            n,
            ..
        } = self;
        let n = *n;
        let form = *form;
        // Paper form: the levels' own Jacobians are the projectors' matrices; one arm's task in a
        // level over the whole rig has the other arm's columns zero, skipped in the projections.
        let spans: &[(usize, usize)] = match form {
            HierarchyForm::Paper => {
                for (span, level) in spans.iter_mut().zip(levels) {
                    *span = column_span(level.jacobian);
                }
                &spans[..levels.len()]
            }
            HierarchyForm::Exact => &[],
        };
        let x = command;
        x.fill(0.0);
        bounds.clamp(x);
        for (k, level) in levels.iter().enumerate() {
            let h = level.jacobian.height();
            let max_scale = level_limit(max_scales, k);
            if form == HierarchyForm::Paper && k > 0 {
                // A paper-form level that fits in the box contributes as eq. (16) does:
                // P₁···P_{i−1}·(J_i⁺v_i + u_i), times its limit (1 without one), so that a level
                // coming back at a bounded rate meets eq. (16) when its limit reaches 1.
                scratch.fill(0.0);
                inverses[k].add_pinv(level.jacobian, level.desired, scratch);
                if let Some(u) = level.joint_velocity {
                    for (a, b) in scratch.iter_mut().zip(u) {
                        *a += b;
                    }
                }
                apply_null(
                    form,
                    &mut inverses[..k],
                    &projected[..0],
                    levels,
                    spans,
                    scratch,
                    false,
                );
                for (a, b) in scratch.iter_mut().zip(x.iter()) {
                    *a = if max_scale < 1.0 {
                        b + max_scale * *a
                    } else {
                        *a + b
                    };
                }
                if bounds.contains(scratch) {
                    x.copy_from_slice(scratch);
                    reports[k].scale = max_scale;
                    after[k * n..(k + 1) * n].copy_from_slice(x);
                    continue;
                }
            }
            // Every level asks for its correction `v_i − J_i·q̇_{i−1}` (see solve_bounded).
            level.jacobian.multiply(x, &mut task[..h]);
            for r in 0..h {
                correction[r] = level.desired[r] - task[r];
            }
            let (above, rest) = inverses.split_at_mut(k);
            let (projected_above, matrix, inverse, report) = match form {
                HierarchyForm::Exact => {
                    let (a, b) = projected.split_at(k);
                    (a, &b[0], &mut rest[0], reports[k].inverse)
                }
                HierarchyForm::Paper if k == 0 => (
                    &projected[..0],
                    level.jacobian,
                    &mut rest[0],
                    reports[k].inverse,
                ),
                HierarchyForm::Paper => {
                    // J_i·P₁···P_{i−1}, row by row (Qᵀ applied to each row), and its factor.
                    let target = &mut paper_projected[k];
                    copy_matrix(level.jacobian, target);
                    apply_null_rows(
                        form,
                        above,
                        &projected[..0],
                        levels,
                        spans,
                        target,
                        true,
                        row_buffer,
                    );
                    let report = paper_inverses[k].factor(target);
                    (&projected[..0], &*target, &mut paper_inverses[k], report)
                }
            };
            let block = match *method {
                InverseMethod::Exact { relative_tolerance } => TaskBlock::Exact(relative_tolerance),
                InverseMethod::Damped { .. } => TaskBlock::Damped(report.damping),
            };
            // Q·Mᵣᵀ of the level's rows, side by side, when the solver needs them (Q neither the
            // identity nor a projector).
            let premultiplied = if k > 0 && !orthogonal(form, &reports[..k]) {
                let rows = &mut null_rows[k];
                copy_matrix(matrix, rows);
                apply_null_rows(
                    form,
                    above,
                    projected_above,
                    levels,
                    spans,
                    rows,
                    false,
                    row_buffer,
                );
                Some(&*rows)
            } else {
                None
            };
            let outcome = bounded.solve_level(
                Some((matrix, inverse)),
                premultiplied,
                &correction[..h],
                block,
                level
                    .joint_velocity
                    .map_or(JointVelocity::None, JointVelocity::Raw),
                x,
                bounds,
                k == 0,
                orthogonal(form, &reports[..k]),
                max_scale,
                |v, transpose| {
                    apply_null(form, above, projected_above, levels, spans, v, transpose)
                },
            );
            reports[k].scale = outcome.scale;
            let saturated = bounded.saturated();
            held[k * n..k * n + saturated.len()].copy_from_slice(saturated);
            reports[k].saturated = u16::try_from(saturated.len()).unwrap_or(u16::MAX);
            reports[k].limiting_joint = outcome.limiting.and_then(|j| u16::try_from(j).ok());
            after[k * n..(k + 1) * n].copy_from_slice(x);
        }
        let mut bottom_scale = 1.0;
        if let Some(b) = bottom {
            let k = levels.len();
            let projected_above = match form {
                HierarchyForm::Exact => &projected[..k],
                HierarchyForm::Paper => &projected[..0],
            };
            let above = &mut inverses[..k];
            // The exact form's last solve left `Pᴬ_k·u_∞` at hand: the same values the solver's
            // own mapping of `u_∞` would give (the same projections in the same order).
            let u = match form {
                HierarchyForm::Exact if *bottom_projected_valid => {
                    JointVelocity::Mapped(bottom_projected)
                }
                _ => JointVelocity::Raw(b),
            };
            let outcome = bounded.solve_level(
                None,
                None,
                &[],
                TaskBlock::Damped(0.0),
                u,
                x,
                bounds,
                k == 0,
                orthogonal(form, &reports[..k]),
                1.0,
                |v, transpose| {
                    apply_null(form, above, projected_above, levels, spans, v, transpose)
                },
            );
            bottom_scale = outcome.scale;
        }
        if keep_above(form, levels, reports, after, x) && bottom.is_some() {
            bottom_scale = 0.0;
        }
        out.copy_from_slice(x);
        bottom_scale
    }

    /// The joints (indices into the command) that level `level` of the last
    /// [`Hierarchy::solve_bounded`] holds at an edge of the box, in the order it saturated them:
    /// as many as its report's `saturated`. They are at their edge in the level's own solution,
    /// the command after it; a level below may move one back inside (within this level's null
    /// space), so the command sent may hold fewer at an edge ([`BoundedSolve::at_edge`] counts
    /// those). Empty after [`Hierarchy::solve`], for a level that fitted without saturating a
    /// joint, for a level dropped by the final check, and for a level beyond the last solve's.
    pub fn saturated_joints(&self, level: usize) -> &[usize] {
        match self.reports.get(level) {
            Some(report) if level < self.levels_used => {
                let start = level * self.n;
                &self.held[start..start + report.saturated as usize]
            }
            _ => &[],
        }
    }

    /// Measures every level of the last solve on `command` (usually the solved q̇ after any
    /// scaling): residual and whether the level is met. `levels` must be those of the solve.
    pub fn evaluate(&mut self, levels: &[Level<'_>], command: &[f64]) {
        for (i, level) in levels.iter().enumerate().take(self.levels_used) {
            let (error, scale) = level
                .jacobian
                .residual(command, level.desired, &mut self.task);
            self.reports[i].residual = error;
            self.reports[i].met = error <= 1e-6 * (1.0 + scale);
        }
    }

    fn solve_paper(
        &mut self,
        levels: &[Level<'_>],
        bottom: Option<&[f64]>,
        out: &mut [f64],
        factored: bool,
    ) {
        // The levels' own Jacobians are used as they are: no copy.
        if !factored {
            for (i, level) in levels.iter().enumerate() {
                let report = self.inverses[i].factor(level.jacobian);
                self.reports[i].inverse = report;
            }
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
            if let (TaskMatrix::Six { matrix, rows }, TaskInverse::Six(inverse)) =
                (level.jacobian, &mut self.inverses[i])
            {
                // The six-row path on fixed-size vectors.
                let desired = Vector6::from_column_slice(level.desired);
                if zero {
                    inverse.add_pinv(matrix, &desired, out);
                } else {
                    let correction = desired - multiply(matrix, *rows, out);
                    inverse.add_pinv(matrix, &correction, out);
                }
            } else {
                let h = level.jacobian.height();
                if zero {
                    self.correction[..h].copy_from_slice(level.desired);
                } else {
                    level.jacobian.multiply(out, &mut self.task[..h]);
                    for r in 0..h {
                        self.correction[r] = level.desired[r] - self.task[r];
                    }
                }
                self.inverses[i].add_pinv(level.jacobian, &self.correction[..h], out);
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
        let n = self.n;
        for (i, level) in levels.iter().enumerate() {
            let (inverses_above, inverses_rest) = self.inverses.split_at_mut(i);
            let (projected_above, projected_rest) = self.projected.split_at_mut(i);
            let inverse = &mut inverses_rest[0];
            let projected = &mut projected_rest[0];
            // Ĵ_i = J_i·Pᴬ_{i−1}: each selected row projected by (Pᴬ_{i−1})ᵀ, the maps applied
            // last to first; with no damped level above they are commuting symmetric projectors
            // and are applied first to last, as always (the same values).
            if let (TaskMatrix::Six { rows, .. }, TaskMatrix::Six { rows: target, .. }) =
                (level.jacobian, &mut *projected)
            {
                *target = *rows;
            }
            let six_above = inverses_above
                .iter()
                .zip(projected_above.iter())
                .all(|p| matches!(p, (TaskInverse::Six(_), TaskMatrix::Six { .. })));
            // A damped level above makes `P̂_j = I − Ĵ_j⁺Ĵ_j` (damped `Ĵ_j⁺`) a symmetric map that
            // is not idempotent, and `Pᴬ_{i−1} = P̂_{i−1}···P̂₁` neither symmetric nor idempotent:
            // the rows are then those of `J_i·Pᴬ_{i−1}` (the levels above applied last to first)
            // and the level's contribution is mapped by `Pᴬ_{i−1}`, so that what it does to its
            // own task is `Ĵ_i·Ĵ_i⁺` of its correction (see below).
            let damped_above = !orthogonal(HierarchyForm::Exact, &self.reports[..i]);
            match (level.jacobian, &mut *projected) {
                (
                    TaskMatrix::Six {
                        matrix: source,
                        rows,
                    },
                    TaskMatrix::Six { matrix: target, .. },
                ) if six_above => {
                    // Six-row levels all the way up: the rows projected side by side, each with
                    // the arithmetic of projecting it alone.
                    for r in 0..6 {
                        let selected = rows.contains_row(r);
                        for c in 0..n {
                            target[(r, c)] = if selected { source[(r, c)] } else { 0.0 };
                        }
                    }
                    // The first projection reads the rows only where the level's Jacobian is
                    // non-zero (one arm's task over the whole rig); after it they are full.
                    let (first, end) = column_span(level.jacobian);
                    for step in 0..i {
                        let j = if damped_above { i - 1 - step } else { step };
                        if let (TaskInverse::Six(inverse), TaskMatrix::Six { matrix, .. }) =
                            (&inverses_above[j], &projected_above[j])
                        {
                            if step == 0 {
                                inverse.project_rows_skipping(
                                    matrix,
                                    target,
                                    *rows,
                                    first..end,
                                    0..n,
                                );
                            } else {
                                inverse.project_rows(matrix, target, *rows);
                            }
                        }
                    }
                }
                _ => {
                    for r in 0..level.jacobian.height() {
                        if !level.jacobian.is_selected(r) {
                            for c in 0..n {
                                projected.set(r, c, 0.0);
                            }
                            continue;
                        }
                        for c in 0..n {
                            self.row_buffer[c] = level.jacobian.get(r, c);
                        }
                        if damped_above {
                            project_through_transposed(
                                inverses_above,
                                projected_above,
                                &mut self.row_buffer,
                            );
                        } else {
                            project_through(inverses_above, projected_above, &mut self.row_buffer);
                        }
                        for c in 0..n {
                            projected.set(r, c, self.row_buffer[c]);
                        }
                    }
                }
            }
            self.reports[i].inverse = inverse.factor(projected);
            // v_i − J_i·q̇_{i−1}
            let h = level.jacobian.height();
            level.jacobian.multiply(out, &mut self.task[..h]);
            for r in 0..h {
                self.correction[r] = level.desired[r] - self.task[r];
            }
            if damped_above {
                // Pᴬ_{i−1}·Ĵ_i⁺·(v_i − J_i·q̇_{i−1}): without the map, J_i·Ĵ_i⁺ is not Ĵ_i·Ĵ_i⁺,
                // and the level would cancel the motion of a damped level above by up to
                // 1/ρ times it (ρ = λ²/(σ² + λ²), that level's share left to the levels below):
                // the two fight, and the rig runs away along the self-motion they share.
                self.row_buffer.fill(0.0);
                inverse.add_pinv(projected, &self.correction[..h], &mut self.row_buffer);
                project_through(inverses_above, projected_above, &mut self.row_buffer);
                for (o, v) in out.iter_mut().zip(&self.row_buffer) {
                    *o += v;
                }
            } else {
                inverse.add_pinv(projected, &self.correction[..h], out);
            }
            if let Some(u) = level.joint_velocity {
                self.scratch.copy_from_slice(u);
                project_through(inverses_above, projected_above, &mut self.scratch);
                for (o, si) in out.iter_mut().zip(&self.scratch) {
                    *o += si;
                }
            }
        }
        // Pᴬ_k·u_∞, kept for SNS.
        self.bottom_projected_valid = bottom.is_some();
        if let Some(b) = bottom {
            self.bottom_projected.copy_from_slice(b);
            let k = levels.len();
            project_through(
                &mut self.inverses[..k],
                &self.projected[..k],
                &mut self.bottom_projected,
            );
            for (o, si) in out.iter_mut().zip(&self.bottom_projected) {
                *o += si;
            }
        }
    }

    /// Applies to `x` the null-space projection below the first `k` levels of the last solve, in
    /// the solver's form: `P₁·P₂···P_k·x` (paper) or `Pᴬ_k·x` (exact). Use it to add a joint-space
    /// velocity at priority k+1 after a solve; `levels` must be those of that solve. `k` is clamped
    /// to the levels solved.
    pub fn project_below(&mut self, levels: &[Level<'_>], k: usize, x: &mut [f64]) {
        let k = k.min(self.levels_used).min(levels.len());
        match self.form {
            HierarchyForm::Exact => {
                project_through(&mut self.inverses[..k], &self.projected[..k], x)
            }
            HierarchyForm::Paper => {
                for i in (0..k).rev() {
                    self.inverses[i].project(levels[i].jacobian, x);
                }
            }
        }
    }

    /// What the last solve (and [`Hierarchy::evaluate`]) found at each level.
    pub fn reports(&self) -> &[LevelReport] {
        &self.reports[..self.levels_used]
    }
}

/// The strict hierarchy checked on the bounded command `x`: each level j whose null space the
/// levels below must keep (the exact form: every level with no damped level at or above it; the
/// paper form: the first, when undamped) must see what the levels below added,
/// `δ = x − x_j` (`after[j]`, the command after level j), as `J_j·δ = 0` to rounding or a tenth
/// of what level j counts as met ([`disturbance`]). Where that fails, the levels below came out of KKT systems too
/// ill-conditioned to trust (an undamped level near a singularity above, whose huge
/// intermediate values turn the rounding of the projections into motion along the rows above):
/// the command goes back to the one before the first level below whose contribution disturbs
/// level j, and that level and every one below it report scale 0 (they add nothing). Returns
/// whether the term below every level was dropped.
fn keep_above(
    form: HierarchyForm,
    levels: &[Level<'_>],
    reports: &mut [LevelReport],
    after: &[f64],
    x: &mut [f64],
) -> bool {
    let (n, count) = (x.len(), levels.len());
    // Level j's null space is kept exactly by the levels below when the map below it is an
    // orthogonal projector.
    let protected = (0..count)
        .take_while(|&j| orthogonal(form, &reports[..=j]))
        .count();
    // The command the levels from `end` on (`count`: the term below them) have not added yet.
    let mut end = count + 1;
    let mut j = 0;
    while j < protected.min(end.saturating_sub(1)) {
        let start = &after[j * n..(j + 1) * n];
        let command: &[f64] = if end > count {
            x
        } else {
            &after[(end - 1) * n..end * n]
        };
        if !disturbance(levels[j].jacobian, start, command) {
            j += 1;
            continue;
        }
        // The first level below j whose command disturbs j (the term below all levels if none).
        let culprit = (j + 1..end.min(count))
            .find(|&k| disturbance(levels[j].jacobian, start, &after[k * n..(k + 1) * n]))
            .unwrap_or(count);
        for report in &mut reports[culprit.min(count)..count] {
            report.scale = 0.0;
            report.saturated = 0;
            report.limiting_joint = None;
        }
        end = culprit;
        j = 0;
    }
    if end <= count {
        x.copy_from_slice(&after[(end - 1) * n..end * n]);
        return true;
    }
    false
}

/// Whether `J·(x − x₀)` exceeds, on a selected row, 1e-7 of `Σ_c |J_rc·(x − x₀)_c|` (the
/// magnitude its rounding is relative to) plus 1e-7 of `1 + Σ_c |J_rc·x_c|` (a tenth of what the
/// row's level counts as met, `1e-6·(1 + |v|)`: a leak below it is not worth a level).
fn disturbance(j: &TaskMatrix, x0: &[f64], x: &[f64]) -> bool {
    // The allowance of row r: Σ_c |J_rc|·w_c + 1e-7, w_c = 1e-7·(|x_c − x₀_c| + |x_c|).
    let weight = |a: f64, b: f64| 1e-7 * ((a - b).abs() + a.abs());
    match j {
        TaskMatrix::Six { matrix, rows } => {
            let (mut value, mut allowance) = (Vector6::<f64>::zeros(), Vector6::<f64>::zeros());
            for (c, (a, b)) in x.iter().zip(x0).enumerate().take(matrix.ncols()) {
                let column = matrix.column(c);
                value += column * (a - b);
                allowance += column.abs() * weight(*a, *b);
            }
            (0..6).any(|r| rows.contains_row(r) && value[r].abs() > allowance[r] + 1e-7)
        }
        TaskMatrix::Dense(m) => (0..m.nrows()).any(|r| {
            let (mut value, mut allowance) = (0.0f64, 0.0f64);
            for (c, (a, b)) in x.iter().zip(x0).enumerate().take(m.ncols()) {
                value += m[(r, c)] * (a - b);
                allowance += m[(r, c)].abs() * weight(*a, *b);
            }
            value.abs() > allowance + 1e-7
        }),
    }
}

/// Level k's limit on its scale from [`Hierarchy::solve_bounded_limited`]'s `max_scales`, in
/// [0, 1] (NaN: 0).
fn level_limit(max_scales: &[f64], k: usize) -> f64 {
    match max_scales.get(k) {
        Some(&limit) if limit >= 1.0 => 1.0,
        Some(&limit) if limit > 0.0 => limit,
        Some(_) => 0.0,
        None => 1.0,
    }
}

/// Whether the null-space map below these levels is an orthogonal projector: no damping above
/// (the exact inverse's `I − J⁺J`, or the damped one away from singularities), and in the paper
/// form a single level (`P₁·P₂` is not a projector).
fn orthogonal(form: HierarchyForm, above: &[LevelReport]) -> bool {
    let undamped = above.iter().all(|r| r.inverse.damping == 0.0);
    match form {
        HierarchyForm::Exact => undamped,
        HierarchyForm::Paper => undamped && above.len() <= 1,
    }
}

/// `x ← Q·x` (or `Qᵀ·x`) for the null space below the levels whose inverses are given: the paper
/// form's `P₁···P_k` (innermost applied first) or the exact form's `Pᴬ_k`.
///
/// `spans` (paper form; empty: none known) gives per level the columns outside of which its
/// Jacobian is zero ([`column_span`]); those columns are skipped, with the same values.
fn apply_null(
    form: HierarchyForm,
    inverses: &mut [TaskInverse],
    projected: &[TaskMatrix],
    levels: &[Level<'_>],
    spans: &[(usize, usize)],
    x: &mut [f64],
    transpose: bool,
) {
    let k = inverses.len();
    match (form, transpose) {
        (HierarchyForm::Paper, false) => {
            for i in (0..k).rev() {
                project_paper(&mut inverses[i], levels[i].jacobian, spans.get(i), x);
            }
        }
        (HierarchyForm::Paper, true) => {
            for i in 0..k {
                project_paper(&mut inverses[i], levels[i].jacobian, spans.get(i), x);
            }
        }
        (HierarchyForm::Exact, false) => {
            for i in 0..k {
                inverses[i].project(&projected[i], x);
            }
        }
        (HierarchyForm::Exact, true) => {
            for i in (0..k).rev() {
                inverses[i].project(&projected[i], x);
            }
        }
    }
}

/// `x ← P_i·x` for a paper-form level (its own Jacobian `j` and factor), skipping the columns
/// outside `span` where `j` is zero.
fn project_paper(
    inverse: &mut TaskInverse,
    j: &TaskMatrix,
    span: Option<&(usize, usize)>,
    x: &mut [f64],
) {
    match (inverse, j, span) {
        (TaskInverse::Six(inverse), TaskMatrix::Six { matrix, .. }, Some(&(first, end))) => {
            inverse.project_within(matrix, first..end, x)
        }
        (TaskInverse::Six(inverse), TaskMatrix::Six { matrix, .. }, None) => {
            inverse.project(matrix, x)
        }
        (TaskInverse::Dense(inverse), TaskMatrix::Dense(m), _) => inverse.project(m, x),
        _ => {}
    }
}

/// The columns `first..end` outside of which a six-row matrix is zero (all six rows; `0..0` for
/// a zero matrix); `0..ncols` for a dense one.
fn column_span(j: &TaskMatrix) -> (usize, usize) {
    match j {
        TaskMatrix::Six { matrix, .. } => {
            let nonzero = |c: &usize| matrix.column(*c).iter().any(|v| *v != 0.0);
            let n = matrix.ncols();
            match (0..n).find(nonzero) {
                Some(first) => (first, (0..n).rev().find(nonzero).map_or(n, |c| c + 1)),
                None => (0, 0),
            }
        }
        TaskMatrix::Dense(m) => (0, m.ncols()),
    }
}

/// Each selected row of `m`, as a vector of the joints, replaced by `Q·row` (or `Qᵀ·row`), as
/// [`apply_null`] maps one vector (`spans` as there); with six-row levels all the way the rows are projected side by
/// side ([`RowInverse::project_rows`](crate::linalg::RowInverse::project_rows), the same
/// arithmetic), otherwise one by one through `buffer` (length n).
#[allow(clippy::too_many_arguments)]
fn apply_null_rows(
    form: HierarchyForm,
    inverses: &mut [TaskInverse],
    projected: &[TaskMatrix],
    levels: &[Level<'_>],
    spans: &[(usize, usize)],
    m: &mut TaskMatrix,
    transpose: bool,
    buffer: &mut [f64],
) {
    let k = inverses.len();
    let matrix_of = |i: usize| match form {
        HierarchyForm::Paper => levels[i].jacobian,
        HierarchyForm::Exact => &projected[i],
    };
    // The order in which apply_null applies the levels' projectors.
    let forward = matches!(
        (form, transpose),
        (HierarchyForm::Paper, true) | (HierarchyForm::Exact, false)
    );
    if let TaskMatrix::Six {
        matrix: target,
        rows,
    } = m
    {
        let six = (0..k).all(|i| {
            matches!(
                (&inverses[i], matrix_of(i)),
                (TaskInverse::Six(_), TaskMatrix::Six { .. })
            )
        });
        if six {
            for step in 0..k {
                let i = if forward { step } else { k - 1 - step };
                if let (TaskInverse::Six(inverse), TaskMatrix::Six { matrix, .. }) =
                    (&inverses[i], matrix_of(i))
                {
                    match (form, spans.get(i)) {
                        (HierarchyForm::Paper, Some(&(first, end))) => inverse
                            .project_rows_skipping(matrix, target, *rows, first..end, first..end),
                        _ => inverse.project_rows(matrix, target, *rows),
                    }
                }
            }
            return;
        }
    }
    for r in 0..m.height() {
        if !m.is_selected(r) {
            continue;
        }
        for c in 0..buffer.len() {
            buffer[c] = m.get(r, c);
        }
        apply_null(form, inverses, projected, levels, spans, buffer, transpose);
        for c in 0..buffer.len() {
            m.set(r, c, buffer[c]);
        }
    }
}

/// `target ← source` (same kind and size; the row mask of a six-row matrix included).
fn copy_matrix(source: &TaskMatrix, target: &mut TaskMatrix) {
    match (source, target) {
        (
            TaskMatrix::Six { matrix, rows },
            TaskMatrix::Six {
                matrix: to,
                rows: mask,
            },
        ) if to.ncols() == matrix.ncols() => {
            to.copy_from(matrix);
            *mask = *rows;
        }
        (TaskMatrix::Dense(m), TaskMatrix::Dense(to)) if to.shape() == m.shape() => to.copy_from(m),
        (source, target) => {
            for r in 0..source.height().min(target.height()) {
                for c in 0..source.ncols().min(target.ncols()) {
                    target.set(r, c, source.get(r, c));
                }
            }
        }
    }
}

/// `x ← (Pᴬ_k)ᵀ·x`: [`project_through`]'s maps applied last to first (the same as it when no level
/// is damped, where each map is a symmetric projector and they commute).
fn project_through_transposed(
    inverses: &mut [TaskInverse],
    projected: &[TaskMatrix],
    x: &mut [f64],
) {
    for (inverse, j) in inverses.iter_mut().zip(projected).rev() {
        inverse.project(j, x);
    }
}

/// `x ← Pᴬ_k·x` for the k levels given (exact form: the projector onto the null space of the
/// stacked levels) from their projected Jacobians and factors:
/// `Pᴬ_k x = y − Ĵ_k⁺(Ĵ_k y)` with `y = Pᴬ_{k−1} x`.
fn project_through(inverses: &mut [TaskInverse], projected: &[TaskMatrix], x: &mut [f64]) {
    for (inverse, j) in inverses.iter_mut().zip(projected) {
        inverse.project(j, x);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::Rng;
    use crate::spatial::Components;
    use nalgebra::{DMatrix, Matrix6xX};

    fn six(n: usize, rows: Components, rng: &mut Rng) -> TaskMatrix {
        TaskMatrix::Six {
            matrix: Matrix6xX::from_fn(n, |_, _| rng.range(-1.0, 1.0)),
            rows,
        }
    }

    /// One level per matrix, with its desired velocity and no joint-space term.
    fn levels_of<'a>(matrices: &'a [TaskMatrix], desired: &'a [Vec<f64>]) -> Vec<Level<'a>> {
        matrices
            .iter()
            .zip(desired)
            .map(|(m, d)| Level {
                jacobian: m,
                desired: d,
                joint_velocity: None,
            })
            .collect()
    }

    /// Exact form: the bounded solve's bottom level starts from `Pᴬ_k·u_∞` as the unbounded solve
    /// left it, and gives the command, bit for bit, of mapping `u_∞` again (random problems whose
    /// bounds bind, both inverses, with a dense level).
    #[test]
    fn the_kept_bottom_term_gives_the_command_of_mapping_it_again() {
        let n = 13;
        let mut rng = Rng::new(11);
        let mut binding = 0;
        for trial in 0..300 {
            let method = if trial % 2 == 0 {
                InverseMethod::EXACT
            } else {
                InverseMethod::DAMPED
            };
            let matrices = [
                six(n, Components::ALL, &mut rng),
                six(n, Components::POSITION, &mut rng),
                TaskMatrix::Dense(DMatrix::from_fn(2, n, |_, _| rng.range(-1.0, 1.0))),
            ];
            let desired: Vec<Vec<f64>> = matrices
                .iter()
                .map(|m| (0..m.height()).map(|_| rng.range(-1.0, 1.0)).collect())
                .collect();
            let levels = levels_of(&matrices, &desired);
            let bottom: Vec<f64> = (0..n).map(|_| rng.range(-2.0, 2.0)).collect();
            let lower: Vec<f64> = (0..n).map(|_| rng.range(-1.0, -0.05)).collect();
            let upper: Vec<f64> = (0..n).map(|_| rng.range(0.05, 1.0)).collect();
            let bounds = VelocityBox {
                lower: &lower,
                upper: &upper,
            };
            let shapes: Vec<LevelShape> = matrices.iter().map(|m| m.shape()).collect();
            let mut kept = Hierarchy::new(n, &shapes, HierarchyForm::Exact, method);
            let mut again = kept.clone();
            let mut out_kept = vec![0.0; n];
            let mut out_again = vec![0.0; n];
            let a = kept
                .solve_bounded(&levels, Some(&bottom), &bounds, &mut out_kept)
                .unwrap();
            assert!(kept.bottom_projected_valid);
            // The same solve with the kept term withdrawn: SNS maps u_∞ itself.
            again.solve(&levels, Some(&bottom), &mut out_again).unwrap();
            again.bottom_projected_valid = false;
            if !bounds.contains(&out_again) {
                binding += 1;
                let scale = again.saturate(&levels, Some(&bottom), &bounds, &[], &mut out_again);
                assert_eq!(scale.to_bits(), a.bottom_scale.to_bits(), "trial {trial}");
            }
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&out_kept), bits(&out_again), "trial {trial}");
        }
        assert!(binding > 200, "only {binding} of 300 problems bind");
    }

    /// A level's scale limit in closed form, inside a box that holds every command: the first
    /// level limited to c gives c times its command without bounds; the second level limited
    /// (the first not) keeps the first level met exactly and adds c times its own contribution
    /// (exact form `q̇₁ + c·(J₂Pᴬ₁)⁺(v₂ − J₂q̇₁)`, paper form `q̇₁ + c·P₁J₂⁺v₂`), so that a limit
    /// just below 1 gives the command of none (no jump when a level's limit reaches 1); a limit of
    /// 1 or more changes nothing, one of 0 (or below, or NaN) takes the level out; limits of
    /// another length than the levels' are refused. Both forms, both inverses.
    #[test]
    fn a_limited_scale_scales_the_level_in_closed_form() {
        let n = 13;
        let mut rng = Rng::new(23);
        let wide = [1e3; 13];
        let lower: Vec<f64> = wide.iter().map(|v| -v).collect();
        let bounds = VelocityBox {
            lower: &lower,
            upper: &wide,
        };
        for trial in 0..40 {
            let method = [InverseMethod::EXACT, InverseMethod::DAMPED][trial % 2];
            let form = [HierarchyForm::Exact, HierarchyForm::Paper][(trial / 2) % 2];
            let matrices = [
                six(n, Components::ALL, &mut rng),
                six(n, Components::POSITION, &mut rng),
            ];
            let desired: Vec<Vec<f64>> = (0..2)
                .map(|_| (0..6).map(|_| rng.range(-1.0, 1.0)).collect())
                .collect();
            let levels = levels_of(&matrices, &desired);
            let shapes: Vec<LevelShape> = matrices.iter().map(|m| m.shape()).collect();
            let mut h = Hierarchy::new(n, &shapes, form, method);
            let c = rng.range(0.05, 0.95);
            let close = |a: &[f64], b: &[f64]| {
                let size = b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-9 * size)
            };
            // The first level alone.
            let mut free = vec![0.0; n];
            h.solve(&levels[..1], None, &mut free).unwrap();
            let mut limited = vec![0.0; n];
            for (limit, factor) in [(c, c), (1.0, 1.0), (7.0, 1.0), (0.0, 0.0), (-1.0, 0.0)] {
                h.solve_bounded_limited(&levels[..1], None, &bounds, &[limit], &mut limited)
                    .unwrap();
                let expected: Vec<f64> = free.iter().map(|v| factor * v).collect();
                assert!(close(&limited, &expected), "trial {trial}, limit {limit}");
                let scale = h.reports()[0].scale;
                assert!(
                    (scale - factor).abs() < 1e-12,
                    "trial {trial}: scale {scale}"
                );
            }
            h.solve_bounded_limited(&levels[..1], None, &bounds, &[f64::NAN], &mut limited)
                .unwrap();
            assert!(
                limited.iter().all(|v| *v == 0.0),
                "trial {trial}: NaN limit"
            );
            // The second level limited: `q̇₁ + c·(q̇ − q̇₁)`, the second level's unbounded
            // contribution times c (exact form `(J₂Pᴬ₁)⁺(v₂ − J₂q̇₁)`, paper form `P₁J₂⁺v₂`).
            let mut first = vec![0.0; n];
            h.solve(&levels[..1], None, &mut first).unwrap();
            let mut both = vec![0.0; n];
            h.solve(&levels, None, &mut both).unwrap();
            h.solve_bounded_limited(&levels, None, &bounds, &[1.0, c], &mut limited)
                .unwrap();
            let expected: Vec<f64> = first
                .iter()
                .zip(&both)
                .map(|(a, b)| a + c * (b - a))
                .collect();
            assert!(close(&limited, &expected), "trial {trial}: second level");
            let reports = h.reports();
            assert_eq!(reports[0].scale, 1.0);
            assert!((reports[1].scale - c).abs() < 1e-12);
            let mut task = [0.0; 6];
            matrices[0].multiply(&limited, &mut task);
            let met = task
                .iter()
                .zip(&desired[0])
                .all(|(a, b)| (a - b).abs() < 1e-9);
            assert!(
                met || method != InverseMethod::EXACT,
                "trial {trial}: level 1 disturbed"
            );
            let mut nearly = vec![0.0; n];
            h.solve_bounded_limited(&levels, None, &bounds, &[1.0, 1.0 - 1e-12], &mut nearly)
                .unwrap();
            assert!(close(&nearly, &both), "trial {trial}: a limit just below 1");
            assert_eq!(
                h.solve_bounded_limited(&levels, None, &bounds, &[0.5], &mut limited),
                Err(HierarchyError::Shape { level: 2 })
            );
        }
    }

    /// The rows mapped side by side are the rows mapped one by one through `apply_null`, bit for
    /// bit, in both forms, both directions, with and without a dense level above.
    #[test]
    fn rows_mapped_side_by_side_equal_rows_mapped_one_by_one() {
        let n = 13;
        let mut rng = Rng::new(7);
        for (method, dense_above, zero_columns) in [
            (InverseMethod::DAMPED, false, false),
            (InverseMethod::DAMPED, true, false),
            (InverseMethod::DAMPED, false, true),
            (InverseMethod::EXACT, false, false),
            (InverseMethod::EXACT, true, false),
            (InverseMethod::EXACT, true, true),
        ] {
            {
                let mut above = vec![
                    six(n, Components::ALL, &mut rng),
                    six(n, Components::POSITION, &mut rng),
                ];
                if zero_columns {
                    // One arm's tasks in levels over the rig: the other arm's columns are zero.
                    for (m, zeros) in above.iter_mut().zip([0..2, 6..13]) {
                        for c in zeros {
                            for r in 0..6 {
                                m.set(r, c, 0.0);
                            }
                        }
                    }
                }
                if dense_above {
                    above.push(TaskMatrix::Dense(DMatrix::from_fn(8, n, |_, _| {
                        rng.range(-1.0, 1.0)
                    })));
                }
                let mut inverses: Vec<TaskInverse> = above
                    .iter()
                    .map(|m| TaskInverse::new(m.shape(), method))
                    .collect();
                for (inverse, m) in inverses.iter_mut().zip(&above) {
                    inverse.factor(m);
                }
                let desired = [0.0; 8];
                let levels: Vec<Level<'_>> = above
                    .iter()
                    .map(|m| Level {
                        jacobian: m,
                        desired: &desired[..m.height()],
                        joint_velocity: None,
                    })
                    .collect();
                let spans: Vec<(usize, usize)> = above.iter().map(column_span).collect();
                if zero_columns {
                    assert_eq!(spans[..2], [(2, n), (0, 6)]);
                }
                for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
                    for transpose in [false, true] {
                        let source = six(n, Components::PLANAR, &mut rng);
                        let mut batched = source.clone();
                        let mut buffer = vec![0.0; n];
                        apply_null_rows(
                            form,
                            &mut inverses,
                            &above,
                            &levels,
                            &spans,
                            &mut batched,
                            transpose,
                            &mut buffer,
                        );
                        for r in 0..6 {
                            let mut row: Vec<f64> = (0..n).map(|c| source.get(r, c)).collect();
                            let mut full = row.clone();
                            if source.is_selected(r) {
                                apply_null(
                                    form,
                                    &mut inverses,
                                    &above,
                                    &levels,
                                    &spans,
                                    &mut row,
                                    transpose,
                                );
                                apply_null(
                                    form,
                                    &mut inverses,
                                    &above,
                                    &levels,
                                    &[],
                                    &mut full,
                                    transpose,
                                );
                            }
                            for c in 0..n {
                                assert_eq!(
                                    batched.get(r, c).to_bits(),
                                    row[c].to_bits(),
                                    "{method:?} dense above {dense_above} {form:?} \
                                     transpose {transpose} row {r} column {c}"
                                );
                                // Skipping the zero columns keeps every value (a zero's sign
                                // aside).
                                assert_eq!(
                                    row[c], full[c],
                                    "{method:?} zero columns {zero_columns} {form:?} \
                                     transpose {transpose} row {r} column {c}"
                                );
                            }
                        }
                        // A mapped row left the map's null space as the map does (not a no-op).
                        assert!((0..n).any(|c| batched.get(0, c) != source.get(0, c)));
                    }
                }
            }
        }
    }

    /// `copy_matrix` copies values and the row mask.
    #[test]
    fn a_copied_matrix_equals_its_source() {
        let mut rng = Rng::new(3);
        let source = six(13, Components::POSITION, &mut rng);
        let mut target = TaskMatrix::zeros(LevelShape::Six, 13);
        copy_matrix(&source, &mut target);
        assert_eq!(source, target);
        let source = TaskMatrix::Dense(DMatrix::from_fn(7, 13, |_, _| rng.range(-1.0, 1.0)));
        let mut target = TaskMatrix::zeros(LevelShape::Dense { rows: 7 }, 13);
        copy_matrix(&source, &mut target);
        assert_eq!(source, target);
    }
}
