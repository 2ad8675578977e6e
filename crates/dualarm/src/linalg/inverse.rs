//! Pseudo-inverses of task Jacobians with at most six rows, applied without forming them.
//!
//! A task Jacobian `J` is stored as a 6×n matrix with a row mask ([`Components`]); the rows outside
//! the mask are ignored (treated as zero). Every operation goes through the Gram matrix
//! `G = J·Jᵀ` (r×r, r ≤ 6), never through an n-wide decomposition:
//!
//! * `J⁺y = Jᵀ·G⁺·y` (exact) or `Jᵀ·(G + λ²I)⁻¹·y` (damped);
//! * the matching null-space projector is applied as `P·x = x − J⁺(J·x)` and never formed.
//!
//! The **exact** inverse takes the symmetric eigen-decomposition `G = V·diag(σᵢ²)·Vᵀ` and drops the
//! directions with `σᵢ ≤ max(rtol·σ_max, atol)`: the Moore-Penrose pseudo-inverse of J with that rank
//! tolerance. Working on `G` squares the condition number, so singular values below about
//! `1e-8·σ_max` cannot be told from zero: the default relative tolerance is `1e-6`, far above that.
//!
//! The **damped** (singularity-robust) inverse follows Nakamura-Hanafusa and Chiaverini: no damping
//! while the smallest singular value σ_min stays above a threshold ε, and
//! `λ² = λ_max²·(1 − (σ_min/ε)²)` below it, so the damping rises smoothly (C¹ in σ_min) from 0 at ε to
//! λ_max at a singularity. σ_min is estimated by inverse iteration on the Cholesky factor of `G`,
//! warm-started from the previous step's direction; it converges fastest exactly where damping
//! matters (σ_min ≪ the next singular value).

use nalgebra::{Matrix6, Matrix6xX, SymmetricEigen, Vector6};

use crate::spatial::Components;

/// How a task Jacobian is inverted. Selectable per controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum InverseMethod {
    /// Moore-Penrose pseudo-inverse; singular values `σ ≤ max(relative_tolerance·σ_max, 1e-12)` are
    /// treated as zero (the rank tolerance).
    Exact {
        /// Relative rank tolerance (dimensionless), e.g. `1e-6`.
        relative_tolerance: f64,
    },
    /// Singularity-robust damped least squares with damping rising smoothly as σ_min falls below
    /// `threshold`: `λ² = max_damping²·(1 − (σ_min/threshold)²)`.
    Damped {
        /// ε: the smallest singular value (in the Jacobian's units) below which damping starts.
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

    /// Checks that the parameters are finite and positive; the message names the bad one.
    pub fn validate(&self) -> Result<(), String> {
        match *self {
            InverseMethod::Exact { relative_tolerance } => {
                if !(relative_tolerance.is_finite() && relative_tolerance > 0.0) {
                    return Err(format!(
                        "relative_tolerance must be finite and > 0, got {relative_tolerance}"
                    ));
                }
            }
            InverseMethod::Damped {
                threshold,
                max_damping,
            } => {
                if !(threshold.is_finite() && threshold > 0.0) {
                    return Err(format!("threshold must be finite and > 0, got {threshold}"));
                }
                if !(max_damping.is_finite() && max_damping >= 0.0) {
                    return Err(format!(
                        "max_damping must be finite and >= 0, got {max_damping}"
                    ));
                }
            }
        }
        Ok(())
    }
}

/// What one factorisation found.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct InverseReport {
    /// The task dimension r (selected rows).
    pub rows: u8,
    /// The numerical rank: singular values above the tolerance (exact) or above `1e-9·σ_max`
    /// (damped).
    pub rank: u8,
    /// The smallest singular value of J over the selected rows (an estimate with the damped method).
    pub smallest_singular_value: f64,
    /// The damping λ applied (0 with the exact method or away from singularities).
    pub damping: f64,
}

/// A factorised task Jacobian: applies `J⁺` and `I − J⁺J` to vectors. Buffers are inline (no heap).
#[derive(Clone, Debug)]
pub struct RowInverse {
    method: InverseMethod,
    rows: Components,
    /// Exact: eigenvectors of G. Damped: the Cholesky factor L of `G + λ²I` (lower triangle).
    factor: Matrix6<f64>,
    /// Exact: `1/σᵢ²` or 0 per eigenvector.
    inverse_eigenvalues: Vector6<f64>,
    /// Damped: warm start of the inverse iteration for σ_min.
    smallest_direction: Vector6<f64>,
    report: InverseReport,
    /// Whether the factorisation succeeded (false: `J⁺ = 0`).
    valid: bool,
}

impl RowInverse {
    /// An inverse using `method`; call [`RowInverse::factor`] before applying it.
    pub fn new(method: InverseMethod) -> RowInverse {
        RowInverse {
            method,
            rows: Components::NONE,
            factor: Matrix6::identity(),
            inverse_eigenvalues: Vector6::zeros(),
            smallest_direction: Vector6::repeat(1.0 / 6f64.sqrt()),
            report: InverseReport::default(),
            valid: false,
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

    /// Factorises the rows `rows` of the 6×n matrix `j` (the other rows are ignored). Never
    /// allocates.
    pub fn factor(&mut self, j: &Matrix6xX<f64>, rows: Components) -> InverseReport {
        self.rows = rows;
        let mut gram = Matrix6::<f64>::zeros();
        for c in 0..j.ncols() {
            let col = j.column(c);
            for r in 0..6 {
                if !rows.contains_row(r) {
                    continue;
                }
                let a = col[r];
                if a == 0.0 {
                    continue;
                }
                for k in r..6 {
                    if rows.contains_row(k) {
                        gram[(r, k)] += a * col[k];
                    }
                }
            }
        }
        for r in 0..6 {
            for k in 0..r {
                gram[(r, k)] = gram[(k, r)];
            }
        }
        let count = rows.count() as u8;
        self.report = InverseReport {
            rows: count,
            ..InverseReport::default()
        };
        self.valid = false;
        if count == 0 {
            return self.report;
        }
        if !gram.iter().all(|v| v.is_finite()) {
            return self.report;
        }
        match self.method {
            InverseMethod::Exact { relative_tolerance } => {
                self.factor_exact(gram, relative_tolerance)
            }
            InverseMethod::Damped {
                threshold,
                max_damping,
            } => self.factor_damped(gram, threshold, max_damping),
        }
        self.report
    }

    fn factor_exact(&mut self, mut gram: Matrix6<f64>, relative_tolerance: f64) {
        // Unselected rows get eigenvalue −1: exactly decoupled, and below every real eigenvalue (≥ 0).
        for r in 0..6 {
            if !self.rows.contains_row(r) {
                gram[(r, r)] = -1.0;
            }
        }
        let Some(eig) = SymmetricEigen::try_new(gram, 1e-15, 200) else {
            return;
        };
        let mut largest = 0.0f64;
        let mut smallest = f64::INFINITY;
        for &l in eig.eigenvalues.iter() {
            if l > -0.5 {
                let s = l.max(0.0).sqrt();
                largest = largest.max(s);
                smallest = smallest.min(s);
            }
        }
        let tolerance = (relative_tolerance * largest).max(1e-12);
        let mut rank = 0u8;
        for i in 0..6 {
            let l = eig.eigenvalues[i];
            if l > -0.5 && l.max(0.0).sqrt() > tolerance {
                self.inverse_eigenvalues[i] = 1.0 / l;
                rank += 1;
            } else {
                self.inverse_eigenvalues[i] = 0.0;
            }
        }
        self.factor = eig.eigenvectors;
        self.report.rank = rank;
        self.report.smallest_singular_value = if smallest.is_finite() { smallest } else { 0.0 };
        self.valid = true;
    }

    fn factor_damped(&mut self, gram: Matrix6<f64>, threshold: f64, max_damping: f64) {
        let trace = gram.trace();
        // A tiny regularisation keeps the factor defined at exact singularities.
        let regularisation = 1e-14 * trace.max(1e-300);
        let Some(l) = self.cholesky(&gram, regularisation) else {
            return;
        };
        // Inverse iteration for the smallest eigenvalue of G.
        let mut x = self.smallest_direction;
        self.mask(&mut x);
        if x.norm() < 1e-6 {
            x = Vector6::repeat(1.0);
            self.mask(&mut x);
        }
        x.normalize_mut();
        for _ in 0..4 {
            cholesky_solve(&l, self.rows, &mut x);
            let norm = x.norm();
            if !(norm.is_finite() && norm > 0.0) {
                break;
            }
            x /= norm;
        }
        let rayleigh = (x.transpose() * gram * x)[0].max(0.0);
        self.smallest_direction = x;
        let sigma_min = rayleigh.sqrt();
        let damping_sq = if sigma_min < threshold {
            let ratio = sigma_min / threshold;
            max_damping * max_damping * (1.0 - ratio * ratio)
        } else {
            0.0
        };
        let l = if damping_sq > 0.0 {
            match self.cholesky(&gram, regularisation + damping_sq) {
                Some(l) => l,
                None => return,
            }
        } else {
            l
        };
        let sigma_max = trace.max(0.0).sqrt();
        self.report.rank = if sigma_min > 1e-9 * sigma_max {
            self.report.rows
        } else {
            self.report.rows.saturating_sub(1)
        };
        self.report.smallest_singular_value = sigma_min;
        self.report.damping = damping_sq.sqrt();
        self.factor = l;
        self.valid = true;
    }

    /// Cholesky factor of `gram + shift·I` over the selected rows; identity on the others.
    fn cholesky(&self, gram: &Matrix6<f64>, shift: f64) -> Option<Matrix6<f64>> {
        let mut l = Matrix6::<f64>::identity();
        for i in 0..6 {
            if !self.rows.contains_row(i) {
                continue;
            }
            for k in 0..=i {
                if !self.rows.contains_row(k) {
                    continue;
                }
                let mut sum = gram[(i, k)];
                if i == k {
                    sum += shift;
                }
                for m in 0..k {
                    sum -= l[(i, m)] * l[(k, m)];
                }
                if i == k {
                    if !(sum > 0.0) {
                        return None;
                    }
                    l[(i, i)] = sum.sqrt();
                } else {
                    l[(i, k)] = sum / l[(k, k)];
                }
            }
        }
        Some(l)
    }

    fn mask(&self, y: &mut Vector6<f64>) {
        for r in 0..6 {
            if !self.rows.contains_row(r) {
                y[r] = 0.0;
            }
        }
    }

    /// `G⁺·y` (exact) or `(G + λ²I)⁻¹·y` (damped), in place; unselected rows give 0.
    pub fn solve_gram(&self, y: &mut Vector6<f64>) {
        self.mask(y);
        if !self.valid {
            y.fill(0.0);
            return;
        }
        match self.method {
            InverseMethod::Exact { .. } => {
                let v = &self.factor;
                let mut z = v.tr_mul(y);
                z.component_mul_assign(&self.inverse_eigenvalues);
                *y = v * z;
                self.mask(y);
            }
            InverseMethod::Damped { .. } => cholesky_solve(&self.factor, self.rows, y),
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
        let mut y = multiply(j, self.rows, x);
        self.solve_gram(&mut y);
        for (c, o) in x.iter_mut().enumerate().take(j.ncols()) {
            *o -= j.column(c).dot(&y);
        }
    }

    /// The row mask of the last factorisation.
    pub fn rows(&self) -> Components {
        self.rows
    }
}

/// `J·x` over the selected rows (others 0).
pub fn multiply(j: &Matrix6xX<f64>, rows: Components, x: &[f64]) -> Vector6<f64> {
    let mut y = Vector6::zeros();
    for (c, &xc) in x.iter().enumerate().take(j.ncols()) {
        if xc != 0.0 {
            y += j.column(c) * xc;
        }
    }
    for r in 0..6 {
        if !rows.contains_row(r) {
            y[r] = 0.0;
        }
    }
    y
}

/// Solves `L·Lᵀ·x = y` in place over the selected rows.
fn cholesky_solve(l: &Matrix6<f64>, rows: Components, y: &mut Vector6<f64>) {
    for i in 0..6 {
        if !rows.contains_row(i) {
            y[i] = 0.0;
            continue;
        }
        let mut s = y[i];
        for k in 0..i {
            if rows.contains_row(k) {
                s -= l[(i, k)] * y[k];
            }
        }
        y[i] = s / l[(i, i)];
    }
    for i in (0..6).rev() {
        if !rows.contains_row(i) {
            continue;
        }
        let mut s = y[i];
        for k in i + 1..6 {
            if rows.contains_row(k) {
                s -= l[(k, i)] * y[k];
            }
        }
        y[i] = s / l[(i, i)];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn sample(n: usize, seed: u64) -> Matrix6xX<f64> {
        let mut state = seed;
        Matrix6xX::from_fn(n, |_, _| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        })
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
            // Inverse iteration converges fastest where damping matters (σ_min ≪ the others).
            let tolerance = if s < threshold { 1e-9 } else { 1e-3 * s };
            assert!(
                (rep.smallest_singular_value - s).abs() <= tolerance,
                "{rep:?}"
            );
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
}
