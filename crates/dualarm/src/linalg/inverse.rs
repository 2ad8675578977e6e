//! Pseudo-inverses of task Jacobians with at most six rows, applied without forming them.
//!
//! A task Jacobian `J` is stored as a 6×n matrix with a row mask ([`Components`]); the rows outside
//! the mask are ignored (treated as zero). Every operation goes through the Gram matrix
//! `G = J·Jᵀ` (r×r, r ≤ 6), never through an n-wide decomposition:
//!
//! * `J⁺y = Jᵀ·G⁺·y` (exact) or `Jᵀ·(G + λ²I)⁻¹·y` (damped);
//! * the matching null-space projector is applied as `P·x = x − J⁺(J·x)` and never formed.
//!
//! The **exact** inverse factorises `G` by Cholesky with diagonal (complete) pivoting, stopped at
//! the first pivot below `tol² = (rtol·σ̂_max)²` (σ̂_max: the largest row norm of J, within √r of
//! σ_max): `Πᵀ·G·Π = L·Lᵀ`, L of full column rank k, the numerical rank. Then
//! `G⁺ = Π·L·(LᵀL)⁻²·Lᵀ·Πᵀ` and `J⁺ = Jᵀ·G⁺` is the Moore-Penrose pseudo-inverse of J with the
//! directions below the tolerance dropped. For positive semi-definite matrices of this size
//! pivoted Cholesky reveals the rank as reliably as an SVD (Higham, *Accuracy and Stability of
//! Numerical Algorithms*, ch. 10) at the cost of a plain Cholesky. Working on `G` squares the
//! condition number, so singular values below about `1e-8·σ_max` cannot be told from zero, and one
//! just above the default relative tolerance `1e-6` is inverted to about `1e-4` relative accuracy
//! (the projector is idempotent to about that): raise the tolerance where that matters. The
//! smallest singular value reported is described at [`InverseReport::smallest_singular_value`].
//!
//! The **damped** (singularity-robust) inverse follows Nakamura-Hanafusa and Chiaverini: no damping
//! while the smallest singular value σ_min stays above a threshold ε, and
//! `λ² = λ_max²·(1 − (σ_min/ε)²)` below it, so the damping rises continuously in σ_min from 0 at ε to
//! λ_max at a singularity. Far from singularities a lower bound from the Cholesky factor (det and
//! trace, or `σ_min ≥ 1/√tr(G⁻¹)`, within √r of σ_min) proves that no damping is due; below it σ_min is computed by
//! inverse iteration on the factor from two starts (the previous step's direction and a fixed
//! one), so that a direction that has just become singular is not missed.

// Index loops mirror the matrix formulas (rows, columns, pivots) and are kept as written.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Matrix6xX, Vector6};

use crate::spatial::Components;

/// How a task Jacobian is inverted. Selectable per controller.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum InverseMethod {
    /// Moore-Penrose pseudo-inverse; directions whose Cholesky pivot of `G = J·Jᵀ` falls below
    /// `(relative_tolerance·σ̂_max)²` (σ̂_max the largest row norm of J) are treated as zero (the
    /// rank tolerance; see the module documentation).
    Exact {
        /// Relative rank tolerance (dimensionless), e.g. `1e-6`.
        relative_tolerance: f64,
    },
    /// Singularity-robust damped least squares with damping rising smoothly as σ_min falls below
    /// `threshold`: `λ² = max_damping²·(1 − (σ_min/threshold)²)`. With `threshold = +∞` the formula
    /// gives `λ = max_damping` everywhere: classic damped least squares with constant damping
    /// ([`InverseMethod::constant_damping`]), whose σ_min is then only bounded, never iterated.
    Damped {
        /// ε: the smallest singular value (in the Jacobian's units) below which damping starts;
        /// `+∞` for constant damping.
        threshold: f64,
        /// λ_max: the damping at a singularity (same units as the singular values).
        max_damping: f64,
    },
}

impl InverseMethod {
    /// The exact pseudo-inverse with relative tolerance `1e-6`.
    pub const EXACT: InverseMethod = InverseMethod::Exact {
        relative_tolerance: 1e-6,
    };

    /// The damped inverse with ε = 0.04 and λ_max = 0.04: typical for arms of about a metre.
    pub const DAMPED: InverseMethod = InverseMethod::Damped {
        threshold: 0.04,
        max_damping: 0.04,
    };

    /// Damped least squares with the constant damping λ = `damping` (in the Jacobian's units):
    /// `J⁺ = Jᵀ·(J·Jᵀ + λ²I)⁻¹` at every configuration (Nakamura-Hanafusa, Wampler), the damped
    /// method with `threshold = +∞`.
    pub const fn constant_damping(damping: f64) -> InverseMethod {
        InverseMethod::Damped {
            threshold: f64::INFINITY,
            max_damping: damping,
        }
    }

    /// Checks that the parameters are finite (a damping threshold may be `+∞`: constant damping),
    /// the tolerance and threshold positive and the maximum damping non-negative; the error names
    /// the bad one.
    pub fn validate(&self) -> Result<(), InverseError> {
        match *self {
            InverseMethod::Exact { relative_tolerance } => {
                if !(relative_tolerance.is_finite() && relative_tolerance > 0.0) {
                    return Err(InverseError {
                        field: "relative_tolerance",
                        value: relative_tolerance,
                        expected: "finite and > 0",
                    });
                }
            }
            InverseMethod::Damped {
                threshold,
                max_damping,
            } => {
                // +∞ is constant damping.
                if threshold.is_nan() || threshold <= 0.0 {
                    return Err(InverseError {
                        field: "threshold",
                        value: threshold,
                        expected: "> 0 (+inf: constant damping)",
                    });
                }
                if !(max_damping.is_finite() && max_damping >= 0.0) {
                    return Err(InverseError {
                        field: "max_damping",
                        value: max_damping,
                        expected: "finite and >= 0",
                    });
                }
            }
        }
        Ok(())
    }

    /// `exact` or `damped`, as in files.
    pub fn name(&self) -> &'static str {
        match self {
            InverseMethod::Exact { .. } => "exact",
            InverseMethod::Damped { .. } => "damped",
        }
    }
}

/// A parameter of an [`InverseMethod`] out of its range.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("{field} must be {expected}, got {value}")]
pub struct InverseError {
    /// `relative_tolerance`, `threshold` or `max_damping`.
    pub field: &'static str,
    /// The value given.
    pub value: f64,
    /// The valid range, in words.
    pub expected: &'static str,
}

/// What one factorisation found.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct InverseReport {
    /// The task dimension r (selected rows).
    pub rows: u8,
    /// The numerical rank: the pivots of the rank-revealing factorisation above the tolerance
    /// (exact), or the Cholesky pivots of G above `(1e-9·σ̂_max)²` (damped; σ̂_max² = tr G). With
    /// constant damping r: no direction is dropped (how near to singular the rows are is in
    /// `smallest_singular_value`).
    pub rank: u8,
    /// σ_min of J over the selected rows. Where it matters it is computed by inverse iteration
    /// (from the warm start and from a fixed start, to about 1e-9 near a singularity): when the
    /// cheap bound below is under the damping threshold ε (damped method) or under `1e-3·σ̂_max`
    /// (exact method). Elsewhere it is a guaranteed lower bound (from det and trace of G, or
    /// `1/√tr(G⁻¹)`, within √r of σ_min),
    /// which proves that no damping is due. At a rank deficiency (exact method) it is the square root
    /// of the first dropped pivot. With constant damping always that lower bound.
    pub smallest_singular_value: f64,
    /// The damping λ applied (0 with the exact method or away from singularities).
    pub damping: f64,
}

/// A factorised task Jacobian: applies `J⁺` and `I − J⁺J` to vectors. Buffers are inline (no heap).
///
/// Internally the selected rows are compressed to `0..r`, so that the small factorisations run
/// without branches on the mask.
#[derive(Clone, Debug)]
pub struct RowInverse {
    method: InverseMethod,
    rows: Components,
    /// The selected rows, compressed: `index[0..r]`.
    index: [usize; 6],
    r: usize,
    /// Lower-triangular (trapezoidal, r×k) Cholesky factor of the permuted `G` (exact) or of
    /// `G + λ²I` (damped), in compressed, permuted coordinates.
    l: [[f64; 6]; 6],
    inverse_diagonal: [f64; 6],
    /// Pivot order: position p holds compressed row `permutation[p]` (identity when damped).
    permutation: [usize; 6],
    /// Columns of `l`: the numerical rank (exact) or r (damped).
    k: usize,
    /// Exact and rank-deficient: Cholesky factor of `LᵀL` (k×k).
    m: [[f64; 6]; 6],
    m_inverse_diagonal: [f64; 6],
    /// Warm start of the inverse iteration for σ_min (compressed, permuted coordinates).
    smallest_direction: [f64; 6],
    report: InverseReport,
    /// Whether the factorisation succeeded (false: `J⁺ = 0`).
    valid: bool,
    /// The shift of the diagonal that `l` factors: 0 (exact), the regularisation plus λ² (damped).
    shift: f64,
}

/// The factor of a [`RowInverse`]'s last factorisation, lent to the bounded level solver so that
/// it does not factor the same rows again: the kept rows in pivot order and the Cholesky factor
/// of their Gram matrix plus `shift·I`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LentFactor<'a> {
    /// The kept rows (the numerical rank with the exact inverse, every selected row when damped).
    pub kept: usize,
    /// Pivot position p → the row of the 6×n matrix.
    pub row_of: [usize; 6],
    /// `l[p][q]`, q ≤ p: the lower-triangular factor in pivot order.
    pub l: &'a [[f64; 6]; 6],
    /// `1/l[p][p]`.
    pub inverse_diagonal: &'a [f64; 6],
    /// The diagonal shift the factor includes.
    pub shift: f64,
}

type Square = [[f64; 6]; 6];

impl RowInverse {
    /// An inverse using `method`; call [`RowInverse::factor`] before applying it.
    pub fn new(method: InverseMethod) -> RowInverse {
        RowInverse {
            method,
            rows: Components::NONE,
            index: [0; 6],
            r: 0,
            l: [[0.0; 6]; 6],
            inverse_diagonal: [0.0; 6],
            permutation: [0, 1, 2, 3, 4, 5],
            k: 0,
            m: [[0.0; 6]; 6],
            m_inverse_diagonal: [0.0; 6],
            smallest_direction: [1.0; 6],
            report: InverseReport::default(),
            valid: false,
            shift: 0.0,
        }
    }

    /// The method.
    pub fn method(&self) -> InverseMethod {
        self.method
    }

    /// What the last factorisation found.
    pub fn report(&self) -> InverseReport {
        self.report
    }

    /// The factor of the last factorisation, if it succeeded ([`LentFactor`]).
    pub(crate) fn lend(&self) -> Option<LentFactor<'_>> {
        if !self.valid {
            return None;
        }
        let mut row_of = [0; 6];
        for (p, row) in row_of.iter_mut().enumerate().take(self.k) {
            *row = self.index[self.permutation[p]];
        }
        Some(LentFactor {
            kept: self.k,
            row_of,
            l: &self.l,
            inverse_diagonal: &self.inverse_diagonal,
            shift: self.shift,
        })
    }

    /// Factorises the rows `rows` of the 6×n matrix `j` (the other rows are ignored). Never
    /// allocates.
    pub fn factor(&mut self, j: &Matrix6xX<f64>, rows: Components) -> InverseReport {
        if rows != self.rows {
            self.smallest_direction = [1.0; 6];
        }
        self.rows = rows;
        let mut r = 0;
        for row in 0..6 {
            if rows.contains_row(row) {
                self.index[r] = row;
                r += 1;
            }
        }
        self.r = r;
        self.report = InverseReport {
            rows: r as u8,
            ..InverseReport::default()
        };
        self.valid = false;
        self.shift = 0.0;
        if r == 0 {
            return self.report;
        }
        // G = J·Jᵀ of the full columns (a fixed 6×6: the compiler unrolls and vectorises it), then
        // compressed to the selected rows.
        let mut gram = gram_of_columns(j.as_slice());
        if r < 6 {
            // In place: index[a] ≥ a and index[b] ≥ b, so in row-major order every entry is read
            // before it is overwritten.
            for a in 0..r {
                for b in 0..r {
                    gram[a][b] = gram[self.index[a]][self.index[b]];
                }
            }
        }
        // A NaN or ∞ anywhere in J reaches every diagonal entry it touches.
        if !(0..r).all(|a| gram[a][a].is_finite()) {
            return self.report;
        }
        match self.method {
            InverseMethod::Exact { relative_tolerance } => {
                self.factor_exact(&gram, relative_tolerance)
            }
            InverseMethod::Damped {
                threshold,
                max_damping,
            } => self.factor_damped(&gram, threshold, max_damping),
        }
        self.report
    }

    /// Cholesky with diagonal pivoting, stopped at the first pivot below the rank tolerance: a
    /// rank-revealing factorisation `Πᵀ·G·Π = L·Lᵀ` with L of full column rank k.
    fn factor_exact(&mut self, gram: &Square, relative_tolerance: f64) {
        let r = self.r;
        let mut a = *gram;
        let largest_diagonal = (0..r).fold(0.0f64, |m, i| m.max(a[i][i]));
        // σ_max is estimated by the largest row norm of J (within a factor √r of it).
        let tolerance = (relative_tolerance * largest_diagonal.sqrt()).max(1e-12);
        let tolerance_sq = tolerance * tolerance;
        let refine_below = 1e-6 * largest_diagonal;
        // Far from a rank deficiency, a plain Cholesky factor certifies it: every pivot of the
        // pivoted factorisation is at least λ_min, so a bound λ_min > tol² proves full rank, and
        // then G⁺ = G⁻¹ needs no pivoting.
        let full_rank = match r {
            6 => self.factor_full_rank_n::<6>(gram, refine_below.max(tolerance_sq)),
            5 => self.factor_full_rank_n::<5>(gram, refine_below.max(tolerance_sq)),
            4 => self.factor_full_rank_n::<4>(gram, refine_below.max(tolerance_sq)),
            3 => self.factor_full_rank_n::<3>(gram, refine_below.max(tolerance_sq)),
            2 => self.factor_full_rank_n::<2>(gram, refine_below.max(tolerance_sq)),
            1 => self.factor_full_rank_n::<1>(gram, refine_below.max(tolerance_sq)),
            _ => false,
        };
        if full_rank {
            return;
        }
        for p in 0..r {
            self.permutation[p] = p;
        }
        self.l = [[0.0; 6]; 6];
        let mut k = r;
        let mut residual_pivot = 0.0;
        for jj in 0..r {
            let mut p = jj;
            for i in jj + 1..r {
                if a[i][i] > a[p][p] {
                    p = i;
                }
            }
            if a[p][p] <= tolerance_sq {
                k = jj;
                residual_pivot = a[p][p].max(0.0);
                break;
            }
            if p != jj {
                a.swap(p, jj);
                for row in a.iter_mut() {
                    row.swap(p, jj);
                }
                self.l.swap(p, jj);
                self.permutation.swap(p, jj);
            }
            let d = a[jj][jj].sqrt();
            self.l[jj][jj] = d;
            self.inverse_diagonal[jj] = 1.0 / d;
            for i in jj + 1..r {
                self.l[i][jj] = a[i][jj] / d;
            }
            for i in jj + 1..r {
                for m in jj + 1..=i {
                    a[i][m] -= self.l[i][jj] * self.l[m][jj];
                    a[m][i] = a[i][m];
                }
            }
        }
        self.k = k;
        if k < r {
            // M = LᵀL (k×k), for (LLᵀ)⁺ = L·M⁻²·Lᵀ.
            let mut m: Square = [[0.0; 6]; 6];
            for a_ in 0..k {
                for b in a_..k {
                    let mut s = 0.0;
                    for i in 0..r {
                        s += self.l[i][a_] * self.l[i][b];
                    }
                    m[a_][b] = s;
                    m[b][a_] = s;
                }
            }
            if !cholesky(&m, k, 0.0, &mut self.m, &mut self.m_inverse_diagonal) {
                return;
            }
            self.report.smallest_singular_value = residual_pivot.sqrt();
        } else {
            let trace: f64 = (0..r).map(|i| gram[i][i]).sum();
            let bound = self.smallest_eigenvalue_bound(trace, 0.0, refine_below);
            self.report.smallest_singular_value = if bound >= refine_below {
                bound.sqrt()
            } else {
                self.smallest_eigenvalue(gram).sqrt()
            };
        }
        self.report.rank = k as u8;
        self.valid = true;
    }

    /// The exact inverse's fast path for r = N: an unpivoted Cholesky factor of G and a bound
    /// `λ_min(G) ≥ enough` from it. False (and nothing reported) when either fails.
    #[inline(always)]
    fn factor_full_rank_n<const N: usize>(&mut self, gram: &Square, enough: f64) -> bool {
        if !cholesky_n::<N>(gram, 0.0, &mut self.l, &mut self.inverse_diagonal) {
            return false;
        }
        let trace: f64 = (0..N).map(|i| gram[i][i]).sum();
        let bound = self.smallest_eigenvalue_bound_n::<N>(trace, 0.0, enough);
        if bound.is_nan() || bound < enough {
            return false;
        }
        for p in 0..N {
            self.permutation[p] = p;
        }
        self.k = N;
        self.report.smallest_singular_value = bound.sqrt();
        self.report.rank = N as u8;
        self.valid = true;
        true
    }

    fn factor_damped(&mut self, gram: &Square, threshold: f64, max_damping: f64) {
        // Fixed sizes let the compiler unroll the factorisations, bounds and solves.
        match self.r {
            6 => self.factor_damped_n::<6>(gram, threshold, max_damping),
            5 => self.factor_damped_n::<5>(gram, threshold, max_damping),
            4 => self.factor_damped_n::<4>(gram, threshold, max_damping),
            3 => self.factor_damped_n::<3>(gram, threshold, max_damping),
            2 => self.factor_damped_n::<2>(gram, threshold, max_damping),
            1 => self.factor_damped_n::<1>(gram, threshold, max_damping),
            _ => {}
        }
    }

    /// [`RowInverse::factor_damped`] for r = N.
    #[inline(always)]
    fn factor_damped_n<const N: usize>(&mut self, gram: &Square, threshold: f64, max_damping: f64) {
        let r = N;
        for p in 0..r {
            self.permutation[p] = p;
        }
        self.k = r;
        let trace: f64 = (0..r).map(|i| gram[i][i]).sum();
        if trace.is_nan() || trace <= 1e-200 {
            // An all-zero task: J⁺ = 0 and P = I (the factor stays invalid, which does exactly that).
            return;
        }
        // A tiny regularisation keeps the factor defined at exact singularities.
        let regularisation = 1e-14 * trace;
        if threshold == f64::INFINITY {
            // Constant damping: one factor of G + λ²I, and the bound on σ_min from it less the
            // shift.
            let shift = constant_damping_shift(max_damping, regularisation);
            if !cholesky_n::<N>(gram, shift, &mut self.l, &mut self.inverse_diagonal) {
                return;
            }
            self.report.rank = r as u8;
            let bound = self.smallest_eigenvalue_bound_n::<N>(trace, shift, 0.0);
            self.report.smallest_singular_value = bound.sqrt();
            self.report.damping = max_damping;
            self.shift = shift;
            self.valid = true;
            return;
        }
        if !cholesky_n::<N>(
            gram,
            regularisation,
            &mut self.l,
            &mut self.inverse_diagonal,
        ) {
            return;
        }
        // The numerical rank from the pivots of G (before any damping).
        let sigma_max_sq = trace; // ≥ σ_max²
        let rank_floor = 1e-18 * sigma_max_sq;
        self.report.rank = (0..r)
            .filter(|&k| self.l[k][k] * self.l[k][k] > rank_floor + regularisation)
            .count() as u8;
        // Far from a singularity a bound from the factor proves that no damping is due, and the
        // inverse iteration is skipped.
        let enough = threshold * threshold;
        let bound = self.smallest_eigenvalue_bound_n::<N>(trace, regularisation, enough);
        let sigma_min = if bound >= enough {
            bound.sqrt()
        } else {
            self.smallest_eigenvalue_n::<N>(gram).sqrt()
        };
        let damping_sq = if sigma_min < threshold {
            let ratio = sigma_min / threshold;
            max_damping * max_damping * (1.0 - ratio * ratio)
        } else {
            0.0
        };
        if damping_sq > 0.0
            && !cholesky_n::<N>(
                gram,
                regularisation + damping_sq,
                &mut self.l,
                &mut self.inverse_diagonal,
            )
        {
            return;
        }
        self.report.smallest_singular_value = sigma_min;
        self.report.damping = damping_sq.sqrt();
        self.shift = if damping_sq > 0.0 {
            regularisation + damping_sq
        } else {
            regularisation
        };
        self.valid = true;
    }

    /// A lower bound on λ_min of the Gram matrix G from the Cholesky factor of `G + shift·I`
    /// (`trace = tr G`), as cheap as it can be for the question "is λ_min at least `enough`?":
    ///
    /// 1. `λ_min ≥ det·((r − 1)/tr)^(r−1)` (the other eigenvalues' product is at most
    ///    `(tr/(r − 1))^(r−1)`; `det = Π l_kk²`): free, tight when the singular values are alike;
    /// 2. if that is not enough, `λ_min ≥ 1/tr(G⁻¹) = 1/‖L⁻¹‖²_F`: within a factor r of λ_min (√r in
    ///    σ), so conclusive whenever σ_min ≥ √r·√enough.
    ///
    /// The shift is subtracted from both; the larger bound is returned.
    fn smallest_eigenvalue_bound(&self, trace: f64, shift: f64, enough: f64) -> f64 {
        match self.r {
            6 => self.smallest_eigenvalue_bound_n::<6>(trace, shift, enough),
            5 => self.smallest_eigenvalue_bound_n::<5>(trace, shift, enough),
            4 => self.smallest_eigenvalue_bound_n::<4>(trace, shift, enough),
            3 => self.smallest_eigenvalue_bound_n::<3>(trace, shift, enough),
            2 => self.smallest_eigenvalue_bound_n::<2>(trace, shift, enough),
            1 => self.smallest_eigenvalue_bound_n::<1>(trace, shift, enough),
            _ => 0.0,
        }
    }

    /// [`RowInverse::smallest_eigenvalue_bound`] for r = N.
    #[inline(always)]
    fn smallest_eigenvalue_bound_n<const N: usize>(
        &self,
        trace: f64,
        shift: f64,
        enough: f64,
    ) -> f64 {
        let r = N;
        let det: f64 = (0..r).map(|k| self.l[k][k] * self.l[k][k]).product();
        let mut first = det;
        if r > 1 {
            let base = (r - 1) as f64 / (trace + r as f64 * shift);
            for _ in 0..r - 1 {
                first *= base;
            }
        }
        let first = if first.is_finite() {
            (first - shift).max(0.0)
        } else {
            0.0
        };
        if first >= enough {
            return first;
        }
        let second = 1.0 / inverse_trace_n::<N>(&self.l, &self.inverse_diagonal) - shift;
        if second.is_finite() {
            first.max(second)
        } else {
            first
        }
    }

    /// λ_min of the Gram matrix by inverse iteration with the current full-rank factor, from two
    /// starts: the previous step's direction (warm start: it tracks a slowly varying Jacobian) and a
    /// fixed vector with components on every axis (so that a direction that has just become
    /// singular is not missed when the warm start is orthogonal to it). Three steps each, then the
    /// Rayleigh quotient (≥ λ_min; error of order (λ_min/λ_next)⁶); the smaller one wins and becomes
    /// the next warm start. Runs only where the cheap bounds are inconclusive (σ_min < √r·ε).
    fn smallest_eigenvalue(&mut self, gram: &Square) -> f64 {
        // Fixed sizes let the compiler unroll the solves of both starts and overlap them.
        match self.r {
            6 => self.smallest_eigenvalue_n::<6>(gram),
            5 => self.smallest_eigenvalue_n::<5>(gram),
            4 => self.smallest_eigenvalue_n::<4>(gram),
            3 => self.smallest_eigenvalue_n::<3>(gram),
            2 => self.smallest_eigenvalue_n::<2>(gram),
            1 => self.smallest_eigenvalue_n::<1>(gram),
            _ => 0.0,
        }
    }

    /// [`RowInverse::smallest_eigenvalue`] for r = N. Both starts are iterated side by side: each
    /// is a chain of dependent solves, and two independent chains take little longer than one.
    /// The arithmetic of each start is that of iterating it alone.
    #[inline(always)]
    fn smallest_eigenvalue_n<const N: usize>(&mut self, gram: &Square) -> f64 {
        const GENERIC: [f64; 6] = [1.0, -0.83, 0.61, -0.47, 0.37, -0.29];
        let norm_of = |x: &[f64; 6]| (0..N).map(|i| x[i] * x[i]).sum::<f64>().sqrt();
        let mut warm = self.smallest_direction;
        let mut generic = GENERIC;
        // A warm start of (almost) zero length is skipped; the generic one never is.
        let warm_norm = norm_of(&warm);
        let use_warm = warm_norm > 1e-6 && warm_norm.is_finite();
        let generic_norm = norm_of(&generic);
        for i in 0..N {
            if use_warm {
                warm[i] /= warm_norm;
            }
            generic[i] /= generic_norm;
        }
        for _ in 0..3 {
            if use_warm {
                triangular_solve_pair_n::<N>(
                    &self.l,
                    &self.inverse_diagonal,
                    &mut warm,
                    &mut generic,
                );
            } else {
                triangular_solve_n::<N>(&self.l, &self.inverse_diagonal, &mut generic);
            }
            let (wn, gn) = (norm_of(&warm), norm_of(&generic));
            // A start whose iterate vanishes or overflows: no estimate (the factor is unusable).
            if (use_warm && !(wn.is_finite() && wn > 0.0)) || !(gn.is_finite() && gn > 0.0) {
                return 0.0;
            }
            for i in 0..N {
                if use_warm {
                    warm[i] /= wn;
                }
                generic[i] /= gn;
            }
        }
        // The Rayleigh quotient xᵀGx (pivot order).
        let rayleigh = |x: &[f64; 6]| {
            let mut q = 0.0;
            for a in 0..N {
                let row = &gram[self.permutation[a]];
                let mut s = 0.0;
                for b in 0..N {
                    s += row[self.permutation[b]] * x[b];
                }
                q += x[a] * s;
            }
            q
        };
        let mut best = f64::INFINITY;
        let mut best_direction = GENERIC;
        if use_warm {
            let q = rayleigh(&warm);
            if q < best {
                best = q;
                best_direction = warm;
            }
        }
        let q = rayleigh(&generic);
        if q < best {
            best = q;
            best_direction = generic;
        }
        self.smallest_direction = best_direction;
        if best.is_finite() {
            best.max(0.0)
        } else {
            0.0
        }
    }

    /// `G⁺·y` (exact) or `(G + λ²I)⁻¹·y` (damped), in place; unselected rows give 0.
    pub fn solve_gram(&self, y: &mut Vector6<f64>) {
        if !self.valid {
            y.fill(0.0);
            return;
        }
        let r = self.r;
        let mut x = [0.0; 6];
        for p in 0..r {
            x[p] = y[self.index[self.permutation[p]]];
        }
        if self.k == r {
            triangular_solve(&self.l, &self.inverse_diagonal, r, &mut x);
        } else {
            // (LLᵀ)⁺x = L·M⁻¹·M⁻¹·Lᵀx.
            let k = self.k;
            let mut z = [0.0; 6];
            for (a, za) in z.iter_mut().enumerate().take(k) {
                *za = (0..r).map(|i| self.l[i][a] * x[i]).sum();
            }
            triangular_solve(&self.m, &self.m_inverse_diagonal, k, &mut z);
            triangular_solve(&self.m, &self.m_inverse_diagonal, k, &mut z);
            for (i, xi) in x.iter_mut().enumerate().take(r) {
                *xi = (0..k).map(|a| self.l[i][a] * z[a]).sum();
            }
        }
        y.fill(0.0);
        for p in 0..r {
            y[self.index[self.permutation[p]]] = x[p];
        }
    }

    /// `out = J⁺·y` for a task-space vector y (rows outside the mask ignored). Never allocates.
    pub fn apply_pinv(&self, j: &Matrix6xX<f64>, y: &Vector6<f64>, out: &mut [f64]) {
        if !self.valid {
            out.fill(0.0);
            return;
        }
        let mut z = *y;
        self.solve_gram(&mut z);
        for (c, o) in out.iter_mut().enumerate().take(j.ncols()) {
            *o = j.column(c).dot(&z);
        }
    }

    /// `out += J⁺·y`.
    pub fn add_pinv(&self, j: &Matrix6xX<f64>, y: &Vector6<f64>, out: &mut [f64]) {
        if !self.valid {
            return;
        }
        let mut z = *y;
        self.solve_gram(&mut z);
        for (c, o) in out.iter_mut().enumerate().take(j.ncols()) {
            *o += j.column(c).dot(&z);
        }
    }

    /// `x ← (I − J⁺J)·x`, the null-space projector matching this inverse, in place.
    pub fn project(&self, j: &Matrix6xX<f64>, x: &mut [f64]) {
        if !self.valid {
            return;
        }
        self.project_over(j, 0..j.ncols().min(x.len()), x);
    }

    /// The body of [`RowInverse::project`] over the columns `columns` only (a valid factor,
    /// `columns` inside `j` and `x`): `y = J·x` over them, `y ← G⁻¹y`, `x −= Jᵀy` over them.
    #[inline]
    fn project_over(&self, j: &Matrix6xX<f64>, columns: std::ops::Range<usize>, x: &mut [f64]) {
        let mut y = Vector6::zeros();
        for c in columns.clone() {
            y += j.column(c) * x[c];
        }
        for r in 0..6 {
            if !self.rows.contains_row(r) {
                y[r] = 0.0;
            }
        }
        self.solve_gram(&mut y);
        for c in columns {
            x[c] -= j.column(c).dot(&y);
        }
    }

    /// `x ← (I − J_X⁺J_X)·x` for `J_X` the columns `first..first + x.len()` of `j`, when this is the
    /// factor of `j` and `j` has no other non-zero column (one arm's tool task in a level over a
    /// whole rig): the arm's own-task projector, with the arithmetic of [`RowInverse::project`] on
    /// `J_X` alone.
    pub fn project_columns(&self, j: &Matrix6xX<f64>, first: usize, x: &mut [f64]) {
        if !self.valid || first + x.len() > j.ncols() {
            return;
        }
        let mut y = Vector6::zeros();
        for (c, &xc) in x.iter().enumerate() {
            y += j.column(first + c) * xc;
        }
        for r in 0..6 {
            if !self.rows.contains_row(r) {
                y[r] = 0.0;
            }
        }
        self.solve_gram(&mut y);
        for (c, o) in x.iter_mut().enumerate() {
            *o -= j.column(first + c).dot(&y);
        }
    }

    /// Each row r of `m` in `rows`, as a vector of the joints, replaced by `(I − J⁺J)·m_r` (this
    /// factor's projector, `j` the matrix it factored): what [`RowInverse::project`] does to each
    /// row alone, bit for bit, the rows' chains of dependent operations overlapped. Rows outside
    /// `rows` are left as they are.
    pub fn project_rows(&self, j: &Matrix6xX<f64>, m: &mut Matrix6xX<f64>, rows: Components) {
        if !self.valid || m.ncols() != j.ncols() {
            return;
        }
        self.project_rows_over(j, m, rows, 0..j.ncols(), 0..j.ncols());
    }

    /// [`RowInverse::project_rows`] skipping exact zeros: the products `J·mᵣᵀ` over the columns
    /// `read` only (outside them `j`, or every selected row of `m`, is zero: one arm's task over a
    /// whole rig), the update of `m` over the columns `write` only (outside them `j` is zero). The
    /// same values as [`RowInverse::project_rows`] for every finite `m` (a zero entry may change
    /// its sign); ranges beyond `j` give [`RowInverse::project_rows`] itself.
    pub(crate) fn project_rows_skipping(
        &self,
        j: &Matrix6xX<f64>,
        m: &mut Matrix6xX<f64>,
        rows: Components,
        read: std::ops::Range<usize>,
        write: std::ops::Range<usize>,
    ) {
        if !self.valid || m.ncols() != j.ncols() || read.end > j.ncols() || write.end > j.ncols() {
            self.project_rows(j, m, rows);
            return;
        }
        self.project_rows_over(j, m, rows, read, write);
    }

    /// The body of [`RowInverse::project_rows`]: the products `J·mᵣᵀ` over the columns `read`,
    /// the update of `m` over the columns `write` (a valid factor, `m` as wide as `j`, both
    /// ranges inside both).
    #[inline]
    fn project_rows_over(
        &self,
        j: &Matrix6xX<f64>,
        m: &mut Matrix6xX<f64>,
        rows: Components,
        read: std::ops::Range<usize>,
        write: std::ops::Range<usize>,
    ) {
        let mut y = [Vector6::<f64>::zeros(); 6];
        for c in read {
            let column = j.column(c);
            for (r, y) in y.iter_mut().enumerate() {
                if rows.contains_row(r) {
                    *y += column * m[(r, c)];
                }
            }
        }
        for y in &mut y {
            for k in 0..6 {
                if !self.rows.contains_row(k) {
                    y[k] = 0.0;
                }
            }
        }
        self.solve_gram_rows(&mut y, rows);
        for c in write {
            let column = j.column(c);
            for (r, y) in y.iter().enumerate() {
                if rows.contains_row(r) {
                    m[(r, c)] -= column.dot(y);
                }
            }
        }
    }

    /// [`RowInverse::project`] when every column of `j` outside `columns` is zero (one arm's task
    /// in a level over a whole rig): those columns are skipped. The arithmetic on the others is
    /// that of [`RowInverse::project`]; the skipped terms are exact zeros (`0·x`), so the result
    /// is the same value for every finite `x` (a zero entry may change its sign).
    pub(crate) fn project_within(
        &self,
        j: &Matrix6xX<f64>,
        columns: std::ops::Range<usize>,
        x: &mut [f64],
    ) {
        if !self.valid || columns.end > j.ncols().min(x.len()) {
            self.project(j, x);
            return;
        }
        self.project_over(j, columns, x);
    }

    /// [`RowInverse::solve_gram`] of the vectors `ys[r]`, r in `which`, each with its arithmetic,
    /// side by side.
    fn solve_gram_rows(&self, ys: &mut [Vector6<f64>; 6], which: Components) {
        let r = self.r;
        if !self.valid || self.k != r {
            for (i, y) in ys.iter_mut().enumerate() {
                if which.contains_row(i) {
                    self.solve_gram(y);
                }
            }
            return;
        }
        let mut xs = [[0.0; 6]; 6];
        for (x, y) in xs.iter_mut().zip(ys.iter()) {
            for p in 0..r {
                x[p] = y[self.index[self.permutation[p]]];
            }
        }
        match r {
            6 => triangular_solve_many_n::<6>(&self.l, &self.inverse_diagonal, &mut xs),
            5 => triangular_solve_many_n::<5>(&self.l, &self.inverse_diagonal, &mut xs),
            4 => triangular_solve_many_n::<4>(&self.l, &self.inverse_diagonal, &mut xs),
            3 => triangular_solve_many_n::<3>(&self.l, &self.inverse_diagonal, &mut xs),
            2 => triangular_solve_many_n::<2>(&self.l, &self.inverse_diagonal, &mut xs),
            1 => triangular_solve_many_n::<1>(&self.l, &self.inverse_diagonal, &mut xs),
            _ => {}
        }
        for (i, (x, y)) in xs.iter().zip(ys.iter_mut()).enumerate() {
            if !which.contains_row(i) {
                continue;
            }
            y.fill(0.0);
            for p in 0..r {
                y[self.index[self.permutation[p]]] = x[p];
            }
        }
    }

    /// The row mask of the last factorisation.
    pub fn rows(&self) -> Components {
        self.rows
    }
}

/// The diagonal shift of constant damping (`InverseMethod::constant_damping`): λ², or the
/// regularisation alone if λ = 0 (the factor of `G + shift·I` stays defined at singularities).
#[inline]
pub(crate) fn constant_damping_shift(max_damping: f64, regularisation: f64) -> f64 {
    let damping_sq = max_damping * max_damping;
    if damping_sq > 0.0 {
        damping_sq
    } else {
        regularisation
    }
}

/// `G = J·Jᵀ` (6×6) of a column-major 6×c matrix given as its columns, `6·c` values.
///
/// Only the blocks on and above the diagonal, in pairs of entries, are accumulated: rows 0-1 against
/// columns 0-5, rows 2-3 against 2-5, rows 4-5 against 4-5 (12 pairs, 24 products per column instead
/// of 36, and few enough accumulators to stay in registers); the rest is mirrored.
#[inline]
fn gram_of_columns(columns: &[f64]) -> Square {
    let mut top = [[0.0f64; 2]; 6]; // rows 0, 1 × column pairs 01, 23, 45
    let mut middle = [[0.0f64; 2]; 4]; // rows 2, 3 × column pairs 23, 45
    let mut bottom = [[0.0f64; 2]; 2]; // rows 4, 5 × column pair 45
    for col in columns.chunks_exact(6) {
        let pairs = [[col[0], col[1]], [col[2], col[3]], [col[4], col[5]]];
        for a in 0..2 {
            for p in 0..3 {
                for l in 0..2 {
                    top[3 * a + p][l] += col[a] * pairs[p][l];
                }
            }
        }
        for a in 0..2 {
            for p in 0..2 {
                for l in 0..2 {
                    middle[2 * a + p][l] += col[2 + a] * pairs[1 + p][l];
                }
            }
        }
        for a in 0..2 {
            for l in 0..2 {
                bottom[a][l] += col[4 + a] * pairs[2][l];
            }
        }
    }
    let mut g: Square = [[0.0; 6]; 6];
    for a in 0..2 {
        for b in 0..6 {
            g[a][b] = top[3 * a + b / 2][b % 2];
        }
        for b in 2..6 {
            g[2 + a][b] = middle[2 * a + (b - 2) / 2][b % 2];
        }
        for b in 4..6 {
            g[4 + a][b] = bottom[a][b % 2];
        }
    }
    for a in 0..6 {
        for b in 0..a {
            g[a][b] = g[b][a];
        }
    }
    g
}

/// Cholesky factor of `a + shift·I` (n×n, n ≤ 6) into `l` with reciprocal diagonal; false if not
/// positive definite.
fn cholesky(
    a: &Square,
    n: usize,
    shift: f64,
    l: &mut Square,
    inverse_diagonal: &mut [f64; 6],
) -> bool {
    // Fixed sizes let the compiler unroll the loops and overlap the independent updates.
    match n {
        6 => cholesky_n::<6>(a, shift, l, inverse_diagonal),
        5 => cholesky_n::<5>(a, shift, l, inverse_diagonal),
        4 => cholesky_n::<4>(a, shift, l, inverse_diagonal),
        3 => cholesky_n::<3>(a, shift, l, inverse_diagonal),
        2 => cholesky_n::<2>(a, shift, l, inverse_diagonal),
        1 => cholesky_n::<1>(a, shift, l, inverse_diagonal),
        _ => false,
    }
}

#[inline(always)]
fn cholesky_n<const N: usize>(
    a: &Square,
    shift: f64,
    l: &mut Square,
    inverse_diagonal: &mut [f64; 6],
) -> bool {
    // Right-looking LDLᵀ first: the dependency chain from one pivot to the next is one division, one
    // multiplication and one subtraction (no square root; the products w_ik·w_mk do not wait for
    // the pivot), which is what bounds the time of a 6×6 factorisation.
    let mut w = *a;
    let mut d = [0.0f64; 6];
    let mut inverse_d = [0.0f64; 6];
    // One pivot, its index a literal: every loop below has constant bounds and is unrolled, so
    // that the working matrix lives in registers rather than in memory (a rolled loop here costs
    // twice the time of the factorisation's dependency chain).
    macro_rules! pivot {
        ($k:literal) => {
            if $k < N {
                let dk = w[$k][$k] + shift;
                // Positive and finite (NaN fails both comparisons).
                if !(dk > 0.0 && dk < f64::INFINITY) {
                    return false;
                }
                let inv = 1.0 / dk;
                if inv.is_infinite() {
                    return false; // a subnormal pivot
                }
                d[$k] = dk;
                inverse_d[$k] = inv;
                for i in $k + 1..N {
                    for m in $k + 1..=i {
                        w[i][m] -= (w[i][$k] * w[m][$k]) * inv;
                    }
                }
                for i in $k + 1..N {
                    l[i][$k] = w[i][$k] * inv;
                }
            }
        };
    }
    pivot!(0);
    pivot!(1);
    pivot!(2);
    pivot!(3);
    pivot!(4);
    pivot!(5);
    // Then L·D^½, with all square roots independent of each other.
    for k in 0..N {
        let s = d[k].sqrt();
        l[k][k] = s;
        inverse_diagonal[k] = inverse_d[k].sqrt();
        for i in k + 1..N {
            l[i][k] *= s;
        }
    }
    true
}

/// `tr(G⁻¹) = ‖L⁻¹‖²_F` for `G = L·Lᵀ`, n×n, L lower-triangular with its reciprocal diagonal
/// given, column by column of `L⁻¹` (forward substitution on the unit vectors).
#[inline(always)]
fn inverse_trace_n<const N: usize>(l: &Square, inverse_diagonal: &[f64; 6]) -> f64 {
    let mut sum = 0.0;
    for j in 0..N {
        let mut x = [0.0f64; 6];
        x[j] = inverse_diagonal[j];
        sum += x[j] * x[j];
        for i in j + 1..N {
            let mut s = 0.0;
            for k in j..i {
                s += l[i][k] * x[k];
            }
            x[i] = -s * inverse_diagonal[i];
            sum += x[i] * x[i];
        }
    }
    sum
}

/// Solves `L·Lᵀ·x = y` in place (n×n lower-triangular L with reciprocal diagonal).
fn triangular_solve(l: &Square, inverse_diagonal: &[f64; 6], n: usize, y: &mut [f64; 6]) {
    // Fixed sizes let the compiler unroll the loops.
    match n {
        6 => triangular_solve_n::<6>(l, inverse_diagonal, y),
        5 => triangular_solve_n::<5>(l, inverse_diagonal, y),
        4 => triangular_solve_n::<4>(l, inverse_diagonal, y),
        3 => triangular_solve_n::<3>(l, inverse_diagonal, y),
        2 => triangular_solve_n::<2>(l, inverse_diagonal, y),
        1 => triangular_solve_n::<1>(l, inverse_diagonal, y),
        _ => {}
    }
}

#[inline(always)]
fn triangular_solve_n<const N: usize>(l: &Square, inverse_diagonal: &[f64; 6], y: &mut [f64; 6]) {
    for i in 0..N {
        let mut s = y[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s * inverse_diagonal[i];
    }
    for i in (0..N).rev() {
        let mut s = y[i];
        for k in i + 1..N {
            s -= l[k][i] * y[k];
        }
        y[i] = s * inverse_diagonal[i];
    }
}

/// [`triangular_solve_n`] of two right-hand sides at once, each with the arithmetic of solving it
/// alone; the two chains of dependent operations overlap.
#[inline(always)]
fn triangular_solve_pair_n<const N: usize>(
    l: &Square,
    inverse_diagonal: &[f64; 6],
    y: &mut [f64; 6],
    z: &mut [f64; 6],
) {
    for i in 0..N {
        let (mut s, mut t) = (y[i], z[i]);
        for k in 0..i {
            s -= l[i][k] * y[k];
            t -= l[i][k] * z[k];
        }
        y[i] = s * inverse_diagonal[i];
        z[i] = t * inverse_diagonal[i];
    }
    for i in (0..N).rev() {
        let (mut s, mut t) = (y[i], z[i]);
        for k in i + 1..N {
            s -= l[k][i] * y[k];
            t -= l[k][i] * z[k];
        }
        y[i] = s * inverse_diagonal[i];
        z[i] = t * inverse_diagonal[i];
    }
}

/// [`triangular_solve_n`] of six right-hand sides at once, each with the arithmetic of solving it
/// alone.
#[inline(always)]
fn triangular_solve_many_n<const N: usize>(
    l: &Square,
    inverse_diagonal: &[f64; 6],
    ys: &mut [[f64; 6]; 6],
) {
    for i in 0..N {
        let mut s = [0.0; 6];
        for (s, y) in s.iter_mut().zip(ys.iter()) {
            *s = y[i];
        }
        for k in 0..i {
            for (s, y) in s.iter_mut().zip(ys.iter()) {
                *s -= l[i][k] * y[k];
            }
        }
        for (s, y) in s.iter().zip(ys.iter_mut()) {
            y[i] = s * inverse_diagonal[i];
        }
    }
    for i in (0..N).rev() {
        let mut s = [0.0; 6];
        for (s, y) in s.iter_mut().zip(ys.iter()) {
            *s = y[i];
        }
        for k in i + 1..N {
            for (s, y) in s.iter_mut().zip(ys.iter()) {
                *s -= l[k][i] * y[k];
            }
        }
        for (s, y) in s.iter().zip(ys.iter_mut()) {
            y[i] = s * inverse_diagonal[i];
        }
    }
}

/// `J·x` over the selected rows (others 0).
pub fn multiply(j: &Matrix6xX<f64>, rows: Components, x: &[f64]) -> Vector6<f64> {
    let mut y = Vector6::zeros();
    for (c, &xc) in x.iter().enumerate().take(j.ncols()) {
        y += j.column(c) * xc;
    }
    for r in 0..6 {
        if !rows.contains_row(r) {
            y[r] = 0.0;
        }
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn sample(n: usize, seed: u64) -> Matrix6xX<f64> {
        let mut rng = crate::random::Rng::new(seed);
        Matrix6xX::from_fn(n, |_, _| rng.range(-1.0, 1.0))
    }

    fn reference_pinv(j: &Matrix6xX<f64>, rows: Components) -> DMatrix<f64> {
        let sel: Vec<usize> = (0..6).filter(|r| rows.contains_row(*r)).collect();
        let m = DMatrix::from_fn(sel.len(), j.ncols(), |r, c| j[(sel[r], c)]);
        m.pseudo_inverse(1e-10).unwrap()
    }

    #[test]
    fn exact_matches_svd_pseudo_inverse() {
        for (seed, rows) in [
            (1, Components::ALL),
            (2, Components::PLANAR),
            (3, Components::POSITION),
        ] {
            let j = sample(9, seed);
            let mut inv = RowInverse::new(InverseMethod::EXACT);
            let rep = inv.factor(&j, rows);
            assert_eq!(rep.rank as usize, rows.count());
            let reference = reference_pinv(&j, rows);
            let y = Vector6::new(0.3, -0.2, 0.5, 0.1, -0.7, 0.25);
            let mut out = vec![0.0; 9];
            inv.apply_pinv(&j, &y, &mut out);
            let ysel: Vec<f64> = (0..6)
                .filter(|r| rows.contains_row(*r))
                .map(|r| y[r])
                .collect();
            let expect = &reference * nalgebra::DVector::from_vec(ysel);
            for c in 0..9 {
                assert!(
                    (out[c] - expect[c]).abs() < 1e-10,
                    "{seed}: {out:?} vs {expect}"
                );
            }
        }
    }

    #[test]
    fn exact_drops_a_dependent_row() {
        let mut j = sample(7, 4);
        for c in 0..7 {
            j[(5, c)] = 2.0 * j[(0, c)] - j[(1, c)];
        }
        let mut inv = RowInverse::new(InverseMethod::EXACT);
        let rep = inv.factor(&j, Components::ALL);
        assert_eq!(rep.rank, 5);
        assert!(rep.smallest_singular_value < 1e-7);
        // The projector still annihilates the row space: J·P·x = 0.
        let mut x = vec![0.3, -1.0, 0.2, 0.8, 0.1, -0.4, 0.6];
        inv.project(&j, &mut x);
        let jx = multiply(&j, Components::ALL, &x);
        assert!(jx.norm() < 1e-9, "{jx}");
    }

    /// Rows zero outside some columns (one arm's task over a rig) mapped reading those columns
    /// only give the values of mapping them whole (a zero's sign aside), both inverses, all rows
    /// or some; and the rows are changed (the map is not skipped).
    #[test]
    fn rows_read_over_their_nonzero_columns_map_as_whole_rows() {
        for (method, rows) in [
            (InverseMethod::EXACT, Components::ALL),
            (InverseMethod::DAMPED, Components::ALL),
            (InverseMethod::DAMPED, Components::POSITION),
        ] {
            let j = sample(13, 31);
            let mut inv = RowInverse::new(method);
            inv.factor(&j, Components::ALL);
            let mut m = sample(13, 32);
            for c in (0..13).filter(|c| !(3..9).contains(c)) {
                for r in 0..6 {
                    m[(r, c)] = 0.0;
                }
            }
            let (mut whole, mut read) = (m.clone(), m.clone());
            inv.project_rows(&j, &mut whole, rows);
            inv.project_rows_skipping(&j, &mut read, rows, 3..9, 0..13);
            assert_eq!(whole, read, "{method:?} {rows:?}");
            assert!(whole != m);
        }
    }

    #[test]
    fn projector_is_idempotent_and_orthogonal_to_rows() {
        for method in [InverseMethod::EXACT, InverseMethod::DAMPED] {
            let j = sample(8, 5);
            let mut inv = RowInverse::new(method);
            let rep = inv.factor(&j, Components::PLANAR);
            assert_eq!(rep.damping, 0.0);
            let mut x: Vec<f64> = (0..8).map(|i| (i as f64 * 0.37).sin()).collect();
            inv.project(&j, &mut x);
            let jx = multiply(&j, Components::PLANAR, &x);
            assert!(jx.norm() < 1e-12);
            let before = x.clone();
            inv.project(&j, &mut x);
            for c in 0..8 {
                assert!((x[c] - before[c]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn damping_rises_smoothly_near_a_singularity() {
        let (threshold, max_damping) = (0.1, 0.05);
        let method = InverseMethod::Damped {
            threshold,
            max_damping,
        };
        let mut last = -1.0;
        // Shrink one singular direction: J = diag(1, 1, s) padded.
        for s in [0.5, 0.2, 0.1, 0.08, 0.05, 0.02, 0.0] {
            let mut j = Matrix6xX::zeros(4);
            j[(0, 0)] = 1.0;
            j[(1, 1)] = 1.0;
            j[(2, 2)] = s;
            let mut inv = RowInverse::new(method);
            let rep = inv.factor(&j, Components::POSITION);
            // Where damping matters σ_min is computed (to the square root of the 1e-14
            // regularisation at s = 0); far from it the report is a lower bound that proves no
            // damping is due.
            if s < threshold {
                assert!((rep.smallest_singular_value - s).abs() <= 1e-6, "{rep:?}");
            } else {
                let sigma = rep.smallest_singular_value;
                assert!(sigma <= s + 1e-9 && sigma >= threshold - 1e-9, "{rep:?}");
            }
            let expect = if s < threshold {
                max_damping * (1.0 - (s / threshold).powi(2)).sqrt()
            } else {
                0.0
            };
            assert!((rep.damping - expect).abs() < 1e-9, "s={s}: {rep:?}");
            assert!(rep.damping >= last);
            last = rep.damping;
            // The damped solution stays bounded.
            let mut out = vec![0.0; 4];
            inv.apply_pinv(&j, &Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0), &mut out);
            // The damped solution is σ/(σ² + λ²) along the shrinking direction: bounded.
            let gain = s / (s * s + expect * expect).max(1e-300);
            assert!(
                (out[2] - gain).abs() < 1e-6 * (1.0 + gain),
                "s={s}: {out:?}"
            );
            assert!(out.iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn empty_and_non_finite_give_zero() {
        let j = sample(5, 6);
        let mut inv = RowInverse::new(InverseMethod::EXACT);
        inv.factor(&j, Components::NONE);
        let mut out = vec![1.0; 5];
        inv.apply_pinv(&j, &Vector6::repeat(1.0), &mut out);
        assert!(out.iter().all(|v| *v == 0.0));
        let mut bad = j.clone();
        bad[(0, 0)] = f64::NAN;
        let mut inv = RowInverse::new(InverseMethod::DAMPED);
        inv.factor(&bad, Components::ALL);
        inv.apply_pinv(&bad, &Vector6::repeat(1.0), &mut out);
        assert!(out.iter().all(|v| *v == 0.0));
    }

    /// Regression (review): a warm start aligned with the old singular direction must not hide a
    /// new one. diag(0.03, 1) → diag(0.2, 0.2) → diag(1, 0.01): the last step must be damped.
    #[test]
    fn a_new_singular_direction_is_not_missed_after_a_warm_start() {
        let method = InverseMethod::DAMPED; // ε = λ_max = 0.04
        let mut inv = RowInverse::new(method);
        let diag = |a: f64, b: f64| {
            let mut j = Matrix6xX::zeros(2);
            j[(0, 0)] = a;
            j[(1, 1)] = b;
            j
        };
        let rows = Components::PLANAR_POSITION;
        for (a, b) in [(0.03, 1.0), (0.2, 0.2), (1.0, 0.01)] {
            let j = diag(a, b);
            let rep = inv.factor(&j, rows);
            let sigma = a.min(b);
            assert!(
                (rep.smallest_singular_value - sigma).abs() < 1e-6
                    || (sigma >= 0.04 && rep.damping == 0.0),
                "σ = {sigma}: {rep:?}"
            );
            let expect = if sigma < 0.04 {
                0.04 * (1.0 - (sigma / 0.04).powi(2)).sqrt()
            } else {
                0.0
            };
            assert!((rep.damping - expect).abs() < 1e-6, "σ = {sigma}: {rep:?}");
        }
        // Slightly misaligned, along a continuous path: damping follows σ_min at every step.
        for k in 0..=100 {
            let t = k as f64 / 100.0;
            let (a, b) = (0.03 + 0.97 * t, 1.0 - 0.99 * t);
            let mut j = diag(a, b);
            j[(0, 1)] = 1e-6;
            let rep = inv.factor(&j, rows);
            let svd = nalgebra::DMatrix::from_fn(2, 2, |r, c| j[(r, c)]).svd(false, false);
            let sigma = svd.singular_values.min();
            let expect = if sigma < 0.04 {
                0.04 * (1.0 - (sigma / 0.04).powi(2)).sqrt()
            } else {
                0.0
            };
            assert!(
                (rep.damping - expect).abs() < 1e-5,
                "t = {t}, σ = {sigma}: {rep:?}"
            );
        }
    }

    /// Constant damping is classic damped least squares, `Jᵀ·(J·Jᵀ + λ²I)⁻¹`, near a singularity
    /// and far from one, on all rows and on a mask.
    #[test]
    fn constant_damping_is_classic_damped_least_squares() {
        use nalgebra::{DMatrix, DVector};
        let lambda = 0.01;
        for (seed, rows, shrink, rank) in [
            (11, Components::ALL, 1.0, 6),
            (12, Components::ALL, 1e-3, 6),
            (14, Components::ALL, 0.0, 6),
            (13, Components::POSITION, 1.0, 3),
        ] {
            let mut j = sample(7, seed);
            for c in 0..7 {
                j[(5, c)] = j[(4, c)] + shrink * j[(5, c)];
            }
            let mut inv = RowInverse::new(InverseMethod::constant_damping(lambda));
            let rep = inv.factor(&j, rows);
            assert_eq!(rep.damping, lambda);
            assert_eq!(rep.rank, rank, "{seed}");
            let sel: Vec<usize> = (0..6).filter(|r| rows.contains_row(*r)).collect();
            let m = DMatrix::from_fn(sel.len(), 7, |r, c| j[(sel[r], c)]);
            // σ_min is bounded from below, never iterated.
            let sigma = m.clone().svd(false, false).singular_values.min();
            assert!(
                rep.smallest_singular_value <= sigma + 1e-12,
                "{seed}: {rep:?}"
            );
            let gram =
                &m * m.transpose() + DMatrix::identity(sel.len(), sel.len()) * lambda.powi(2);
            let y = Vector6::new(0.3, -0.2, 0.5, 0.1, -0.7, 0.25);
            let ysel = DVector::from_iterator(sel.len(), sel.iter().map(|&r| y[r]));
            let expect = m.transpose() * gram.clone().cholesky().unwrap().solve(&ysel);
            let mut out = vec![0.0; 7];
            inv.apply_pinv(&j, &y, &mut out);
            for c in 0..7 {
                assert!(
                    (out[c] - expect[c]).abs() < 1e-10 * (1.0 + expect.amax()),
                    "{seed}"
                );
            }
            // The same through the dense inverse.
            let mut dense = crate::linalg::DenseInverse::new(inv.method(), 6);
            let dense_report = dense.factor(&m);
            assert_eq!((dense_report.damping, dense_report.rank), (lambda, rank));
            let mut out = vec![0.0; 7];
            dense.add_pinv(&m, ysel.as_slice(), &mut out);
            for c in 0..7 {
                assert!(
                    (out[c] - expect[c]).abs() < 1e-10 * (1.0 + expect.amax()),
                    "{seed}"
                );
            }
        }
        assert!(InverseMethod::constant_damping(lambda).validate().is_ok());
        let nan = InverseMethod::Damped {
            threshold: f64::NAN,
            max_damping: lambda,
        };
        assert_eq!(nan.validate().unwrap_err().field, "threshold");
    }

    #[test]
    fn damped_rank_counts_every_dependent_row() {
        let mut j = sample(7, 8);
        for c in 0..7 {
            j[(4, c)] = 0.0;
            j[(5, c)] = 0.0;
        }
        for method in [InverseMethod::EXACT, InverseMethod::DAMPED] {
            let mut inv = RowInverse::new(method);
            assert_eq!(inv.factor(&j, Components::ALL).rank, 4, "{method:?}");
        }
    }

    #[test]
    fn an_all_zero_task_gives_zero_and_the_identity_projector_without_nan() {
        let j = Matrix6xX::zeros(4);
        for method in [
            InverseMethod::EXACT,
            InverseMethod::DAMPED,
            InverseMethod::Damped {
                threshold: 0.04,
                max_damping: 0.0,
            },
        ] {
            let mut inv = RowInverse::new(method);
            let rep = inv.factor(&j, Components::from_list(&[crate::spatial::Component::X]));
            assert_eq!(rep.rank, 0, "{method:?}");
            let mut out = vec![1.0; 4];
            inv.apply_pinv(&j, &Vector6::repeat(1.0), &mut out);
            assert!(out.iter().all(|v| *v == 0.0), "{method:?}: {out:?}");
            let mut x = vec![0.5, -0.25, 1.0, 2.0];
            inv.project(&j, &mut x);
            assert_eq!(x, vec![0.5, -0.25, 1.0, 2.0]);
        }
    }

    /// The rank-deficient formula G⁺ = Π·L·(LᵀL)⁻²·Lᵀ·Πᵀ against the closed form of a product:
    /// for J = U·S with U (6×k) of orthonormal columns scaled and S (k×n) of orthonormal rows,
    /// J⁺ = Sᵀ·(UᵀU)⁻¹·Uᵀ.
    #[test]
    fn exact_rank_deficient_pseudo_inverse_matches_the_closed_form() {
        use nalgebra::{DMatrix, DVector};
        for seed in 20..40u64 {
            let (k, n) = (3, 8);
            let mut rng = crate::random::Rng::new(seed);
            let mut draw = || rng.range(-1.0, 1.0);
            let u = DMatrix::from_fn(6, k, |_, _| draw());
            let s_raw = DMatrix::from_fn(k, n, |_, _| draw());
            let s = s_raw.transpose().qr().q().transpose(); // k×n, orthonormal rows
            let j_dense = &u * &s;
            let j = Matrix6xX::from_fn(n, |r, c| j_dense[(r, c)]);
            let mut inv = RowInverse::new(InverseMethod::EXACT);
            assert_eq!(inv.factor(&j, Components::ALL).rank as usize, k);
            let y = Vector6::from_fn(|_, _| draw());
            let mut out = vec![0.0; n];
            inv.apply_pinv(&j, &y, &mut out);
            let utu = u.transpose() * &u;
            let expect = s.transpose()
                * utu.try_inverse().unwrap()
                * u.transpose()
                * DVector::from_column_slice(y.as_slice());
            for c in 0..n {
                assert!(
                    (out[c] - expect[c]).abs() < 1e-8 * (1.0 + expect.amax()),
                    "seed {seed}"
                );
            }
        }
    }
}
