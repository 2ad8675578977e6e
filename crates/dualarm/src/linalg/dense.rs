//! Pseudo-inverses of task Jacobians with any number of rows, applied without forming them: the
//! same method as [`super::inverse::RowInverse`] (which serves tasks of at most six rows with
//! fixed-size kernels), for the levels that stack several tasks or a posture task.
//!
//! A level's Jacobian `J` is an r×n matrix, every row a task row. Everything goes through the Gram
//! matrix `G = J·Jᵀ` (r×r):
//!
//! * `J⁺y = Jᵀ·G⁺·y` (exact) or `Jᵀ·(G + λ²I)⁻¹·y` (damped), and `P·x = x − J⁺(J·x)`;
//! * **exact**: Cholesky with diagonal pivoting stopped at the first pivot below
//!   `(rtol·σ̂_max)²` (σ̂_max the largest row norm), `Πᵀ·G·Π = L·Lᵀ` with L of full column rank k,
//!   and `G⁺ = Π·L·(LᵀL)⁻²·Lᵀ·Πᵀ`;
//! * **damped**: `λ² = λ_max²·(1 − (σ_min/ε)²)` below ε, 0 above, with σ_min bounded cheaply from the
//!   factor (det and trace, then `1/tr(G⁻¹)`) and computed by inverse iteration from two starts
//!   only where the bounds are inconclusive.
//!
//! Every buffer is sized once for at most `capacity` rows; nothing allocates after construction.

// Index loops mirror the matrix formulas (rows, columns, pivots) and are kept as written.
#![allow(clippy::needless_range_loop)]

use nalgebra::DMatrix;

use crate::linalg::inverse::{constant_damping_shift, InverseMethod, InverseReport};

/// A factorised r×n task Jacobian of any height (up to the capacity it was built for).
#[derive(Clone, Debug)]
pub struct DenseInverse {
    method: InverseMethod,
    capacity: usize,
    r: usize,
    /// Row-major `capacity × capacity` buffers.
    gram: Vec<f64>,
    l: Vec<f64>,
    inverse_diagonal: Vec<f64>,
    permutation: Vec<usize>,
    k: usize,
    m: Vec<f64>,
    m_inverse_diagonal: Vec<f64>,
    smallest_direction: Vec<f64>,
    /// Scratch vectors of length `capacity`.
    x: Vec<f64>,
    z: Vec<f64>,
    y: Vec<f64>,
    report: InverseReport,
    valid: bool,
}

impl DenseInverse {
    /// Allocates: an inverse for Jacobians of at most `capacity` rows.
    pub fn new(method: InverseMethod, capacity: usize) -> DenseInverse {
        let square = capacity * capacity;
        DenseInverse {
            method,
            capacity,
            r: 0,
            gram: vec![0.0; square],
            l: vec![0.0; square],
            inverse_diagonal: vec![0.0; capacity],
            permutation: (0..capacity).collect(),
            k: 0,
            m: vec![0.0; square],
            m_inverse_diagonal: vec![0.0; capacity],
            smallest_direction: vec![1.0; capacity],
            x: vec![0.0; capacity],
            z: vec![0.0; capacity],
            y: vec![0.0; capacity],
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

    /// The largest number of rows it factorises.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Factorises the r×n matrix `j` (every row a task row, r ≤ the capacity). Never allocates; a
    /// matrix taller than the capacity or with a non-finite entry gives an invalid factor
    /// (`J⁺ = 0`, `P = I`) and a zero rank.
    pub fn factor(&mut self, j: &DMatrix<f64>) -> InverseReport {
        let r = j.nrows();
        self.valid = false;
        self.report = InverseReport {
            rows: r.min(u8::MAX as usize) as u8,
            ..InverseReport::default()
        };
        if r == 0 || r > self.capacity {
            self.r = 0;
            return self.report;
        }
        if r != self.r {
            self.smallest_direction[..r].fill(1.0);
        }
        self.r = r;
        let cap = self.capacity;
        for a in 0..r {
            for b in a..r {
                self.gram[a * cap + b] = 0.0;
            }
        }
        for col in j.as_slice().chunks_exact(r) {
            for a in 0..r {
                let ca = col[a];
                if ca == 0.0 {
                    continue;
                }
                for b in a..r {
                    self.gram[a * cap + b] += ca * col[b];
                }
            }
        }
        for a in 0..r {
            for b in 0..a {
                self.gram[a * cap + b] = self.gram[b * cap + a];
            }
        }
        if !(0..r).all(|a| self.gram[a * cap + a].is_finite()) {
            return self.report;
        }
        match self.method {
            InverseMethod::Exact { relative_tolerance } => self.factor_exact(relative_tolerance),
            InverseMethod::Damped {
                threshold,
                max_damping,
            } => self.factor_damped(threshold, max_damping),
        }
        self.report
    }

    fn factor_exact(&mut self, relative_tolerance: f64) {
        let (r, cap) = (self.r, self.capacity);
        // Work on a copy of G in `m` (free until the rank-deficient branch needs it).
        self.m[..cap * cap].copy_from_slice(&self.gram[..cap * cap]);
        let largest_diagonal = (0..r).fold(0.0f64, |m, i| m.max(self.gram[i * cap + i]));
        let tolerance = (relative_tolerance * largest_diagonal.sqrt()).max(1e-12);
        let tolerance_sq = tolerance * tolerance;
        for p in 0..r {
            self.permutation[p] = p;
        }
        for v in &mut self.l[..cap * cap] {
            *v = 0.0;
        }
        let mut k = r;
        let mut residual_pivot = 0.0;
        for jj in 0..r {
            let mut p = jj;
            for i in jj + 1..r {
                if self.m[i * cap + i] > self.m[p * cap + p] {
                    p = i;
                }
            }
            if self.m[p * cap + p] <= tolerance_sq {
                k = jj;
                residual_pivot = self.m[p * cap + p].max(0.0);
                break;
            }
            if p != jj {
                swap_rows(&mut self.m, cap, p, jj);
                swap_columns(&mut self.m, cap, r, p, jj);
                swap_rows(&mut self.l, cap, p, jj);
                self.permutation.swap(p, jj);
            }
            let d = self.m[jj * cap + jj].sqrt();
            self.l[jj * cap + jj] = d;
            self.inverse_diagonal[jj] = 1.0 / d;
            for i in jj + 1..r {
                self.l[i * cap + jj] = self.m[i * cap + jj] / d;
            }
            for i in jj + 1..r {
                for q in jj + 1..=i {
                    let v = self.m[i * cap + q] - self.l[i * cap + jj] * self.l[q * cap + jj];
                    self.m[i * cap + q] = v;
                    self.m[q * cap + i] = v;
                }
            }
        }
        self.k = k;
        if k < r {
            // M = LᵀL (k×k), for (LLᵀ)⁺ = L·M⁻²·Lᵀ.
            for a in 0..k {
                for b in a..k {
                    let mut s = 0.0;
                    for i in 0..r {
                        s += self.l[i * cap + a] * self.l[i * cap + b];
                    }
                    self.y[b] = s;
                }
                for b in a..k {
                    self.m[a * cap + b] = self.y[b];
                    self.m[b * cap + a] = self.y[b];
                }
            }
            if !cholesky_in_place(&mut self.m, cap, k, 0.0, &mut self.m_inverse_diagonal) {
                return;
            }
            self.report.smallest_singular_value = residual_pivot.sqrt();
        } else {
            let refine_below = 1e-6 * largest_diagonal;
            let trace: f64 = (0..r).map(|i| self.gram[i * cap + i]).sum();
            let bound = self.smallest_eigenvalue_bound(trace, 0.0, refine_below);
            self.report.smallest_singular_value = if bound >= refine_below {
                bound.sqrt()
            } else {
                self.smallest_eigenvalue().sqrt()
            };
        }
        self.report.rank = k.min(u8::MAX as usize) as u8;
        self.valid = true;
    }

    fn factor_damped(&mut self, threshold: f64, max_damping: f64) {
        let (r, cap) = (self.r, self.capacity);
        for p in 0..r {
            self.permutation[p] = p;
        }
        self.k = r;
        let trace: f64 = (0..r).map(|i| self.gram[i * cap + i]).sum();
        if trace.is_nan() || trace <= 1e-200 {
            return;
        }
        let regularisation = 1e-14 * trace;
        if threshold == f64::INFINITY {
            // Constant damping: one factor of G + λ²I, and the bound on σ_min from it less the
            // shift.
            let shift = constant_damping_shift(max_damping, regularisation);
            self.l[..cap * cap].copy_from_slice(&self.gram[..cap * cap]);
            if !cholesky_in_place(&mut self.l, cap, r, shift, &mut self.inverse_diagonal) {
                return;
            }
            self.report.rank = r.min(u8::MAX as usize) as u8;
            let bound = self.smallest_eigenvalue_bound(trace, shift, 0.0);
            self.report.smallest_singular_value = bound.sqrt();
            self.report.damping = max_damping;
            self.valid = true;
            return;
        }
        self.l[..cap * cap].copy_from_slice(&self.gram[..cap * cap]);
        if !cholesky_in_place(
            &mut self.l,
            cap,
            r,
            regularisation,
            &mut self.inverse_diagonal,
        ) {
            return;
        }
        let rank_floor = 1e-18 * trace;
        self.report.rank = (0..r)
            .filter(|&k| {
                let d = self.l[k * cap + k];
                d * d > rank_floor + regularisation
            })
            .count()
            .min(u8::MAX as usize) as u8;
        let enough = threshold * threshold;
        let bound = self.smallest_eigenvalue_bound(trace, regularisation, enough);
        let sigma_min = if bound >= enough {
            bound.sqrt()
        } else {
            self.smallest_eigenvalue().sqrt()
        };
        let damping_sq = if sigma_min < threshold {
            let ratio = sigma_min / threshold;
            max_damping * max_damping * (1.0 - ratio * ratio)
        } else {
            0.0
        };
        if damping_sq > 0.0 {
            self.l[..cap * cap].copy_from_slice(&self.gram[..cap * cap]);
            if !cholesky_in_place(
                &mut self.l,
                cap,
                r,
                regularisation + damping_sq,
                &mut self.inverse_diagonal,
            ) {
                return;
            }
        }
        self.report.smallest_singular_value = sigma_min;
        self.report.damping = damping_sq.sqrt();
        self.valid = true;
    }

    /// A lower bound on λ_min of G from the full-rank factor of `G + shift·I`: first
    /// `det·((r − 1)/tr)^(r−1)`, then, if that is not `enough`, `1/tr(G⁻¹)` (within a factor r of
    /// λ_min); the shift is subtracted from both.
    fn smallest_eigenvalue_bound(&mut self, trace: f64, shift: f64, enough: f64) -> f64 {
        let (r, cap) = (self.r, self.capacity);
        let mut first: f64 = (0..r)
            .map(|k| self.l[k * cap + k] * self.l[k * cap + k])
            .product();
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
        let sum = self.inverse_trace();
        let second = 1.0 / sum - shift;
        if second.is_finite() {
            first.max(second)
        } else {
            first
        }
    }

    /// `tr(G⁻¹) = ‖L⁻¹‖²_F`, column by column of `L⁻¹` (forward substitution on the unit vectors,
    /// each column in the scratch vector `z`).
    fn inverse_trace(&mut self) -> f64 {
        let (r, cap) = (self.r, self.capacity);
        let mut sum = 0.0;
        for j in 0..r {
            self.z[j] = self.inverse_diagonal[j];
            sum += self.z[j] * self.z[j];
            for i in j + 1..r {
                let mut s = 0.0;
                for k in j..i {
                    s += self.l[i * cap + k] * self.z[k];
                }
                self.z[i] = -s * self.inverse_diagonal[i];
                sum += self.z[i] * self.z[i];
            }
        }
        sum
    }

    /// λ_min of G by inverse iteration on the full-rank factor, from the warm start and from a
    /// fixed vector with components on every axis; three steps each, then the Rayleigh quotient.
    fn smallest_eigenvalue(&mut self) -> f64 {
        let (r, cap) = (self.r, self.capacity);
        let mut best = f64::INFINITY;
        for start in 0..2 {
            for i in 0..r {
                self.x[i] = if start == 0 {
                    self.smallest_direction[i]
                } else {
                    generic_start(i)
                };
            }
            let norm = self.x[..r].iter().map(|v| v * v).sum::<f64>().sqrt();
            if !(norm > 1e-6 && norm.is_finite()) {
                continue;
            }
            for v in &mut self.x[..r] {
                *v /= norm;
            }
            for _ in 0..3 {
                solve_factored(&self.l, &self.inverse_diagonal, cap, r, &mut self.x[..r]);
                let norm = self.x[..r].iter().map(|v| v * v).sum::<f64>().sqrt();
                if !(norm.is_finite() && norm > 0.0) {
                    return 0.0;
                }
                for v in &mut self.x[..r] {
                    *v /= norm;
                }
            }
            let mut q = 0.0;
            for a in 0..r {
                let row = self.permutation[a] * cap;
                let mut s = 0.0;
                for b in 0..r {
                    s += self.gram[row + self.permutation[b]] * self.x[b];
                }
                q += self.x[a] * s;
            }
            if q < best {
                best = q;
                self.z[..r].copy_from_slice(&self.x[..r]);
            }
        }
        if best.is_finite() {
            self.smallest_direction[..r].copy_from_slice(&self.z[..r]);
            best.max(0.0)
        } else {
            0.0
        }
    }

    /// `y ← G⁺·y` (exact) or `(G + λ²I)⁻¹·y` (damped), in place, `y` of length r.
    fn solve_gram(&mut self, y: &mut [f64]) {
        let (r, cap, k) = (self.r, self.capacity, self.k);
        if !self.valid || y.len() != r {
            y.fill(0.0);
            return;
        }
        for p in 0..r {
            self.x[p] = y[self.permutation[p]];
        }
        if k == r {
            solve_factored(&self.l, &self.inverse_diagonal, cap, r, &mut self.x[..r]);
        } else {
            for a in 0..k {
                self.z[a] = (0..r).map(|i| self.l[i * cap + a] * self.x[i]).sum();
            }
            solve_factored(&self.m, &self.m_inverse_diagonal, cap, k, &mut self.z[..k]);
            solve_factored(&self.m, &self.m_inverse_diagonal, cap, k, &mut self.z[..k]);
            for i in 0..r {
                self.x[i] = (0..k).map(|a| self.l[i * cap + a] * self.z[a]).sum();
            }
        }
        for p in 0..r {
            y[self.permutation[p]] = self.x[p];
        }
    }

    /// `out += J⁺·y` for a task-space vector y of length r. Never allocates.
    pub fn add_pinv(&mut self, j: &DMatrix<f64>, y: &[f64], out: &mut [f64]) {
        if !self.valid {
            return;
        }
        let r = self.r;
        let mut w = std::mem::take(&mut self.y);
        w[..r].copy_from_slice(&y[..r]);
        self.solve_gram(&mut w[..r]);
        add_transpose_times(j, &w[..r], 1.0, out);
        self.y = w;
    }

    /// `x ← (I − J⁺J)·x`, in place.
    pub fn project(&mut self, j: &DMatrix<f64>, x: &mut [f64]) {
        if !self.valid {
            return;
        }
        let r = self.r;
        let mut w = std::mem::take(&mut self.y);
        multiply_into(j, x, &mut w[..r]);
        self.solve_gram(&mut w[..r]);
        add_transpose_times(j, &w[..r], -1.0, x);
        self.y = w;
    }
}

/// Components on every axis, decreasing and alternating: a start of inverse iteration that no
/// singular direction is orthogonal to in practice.
fn generic_start(i: usize) -> f64 {
    const FIRST: [f64; 6] = [1.0, -0.83, 0.61, -0.47, 0.37, -0.29];
    if i < 6 {
        FIRST[i]
    } else {
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        sign * 0.9 / (1.0 + 0.37 * i as f64)
    }
}

/// `y = J·x` (r = J's rows), `x` of length n.
pub fn multiply_into(j: &DMatrix<f64>, x: &[f64], y: &mut [f64]) {
    let r = j.nrows();
    y[..r].fill(0.0);
    for (col, &xc) in j.as_slice().chunks_exact(r.max(1)).zip(x) {
        if xc == 0.0 {
            continue;
        }
        for (yi, ji) in y.iter_mut().zip(col) {
            *yi += ji * xc;
        }
    }
}

/// `out += s·Jᵀ·w`.
fn add_transpose_times(j: &DMatrix<f64>, w: &[f64], s: f64, out: &mut [f64]) {
    let r = j.nrows();
    for (col, o) in j.as_slice().chunks_exact(r.max(1)).zip(out.iter_mut()) {
        let dot: f64 = col.iter().zip(w).map(|(a, b)| a * b).sum();
        *o += s * dot;
    }
}

fn swap_rows(a: &mut [f64], cap: usize, p: usize, q: usize) {
    for c in 0..cap {
        a.swap(p * cap + c, q * cap + c);
    }
}

fn swap_columns(a: &mut [f64], cap: usize, rows: usize, p: usize, q: usize) {
    for i in 0..rows {
        a.swap(i * cap + p, i * cap + q);
    }
}

/// In-place Cholesky of the leading n×n block of `a + shift·I` (row-major, stride `cap`): the lower
/// triangle becomes L, with its reciprocal diagonal in `inverse_diagonal`. False if not positive
/// definite (or a pivot is not finite).
fn cholesky_in_place(
    a: &mut [f64],
    cap: usize,
    n: usize,
    shift: f64,
    inverse_diagonal: &mut [f64],
) -> bool {
    for k in 0..n {
        let mut d = a[k * cap + k] + shift;
        for q in 0..k {
            d -= a[k * cap + q] * a[k * cap + q];
        }
        if !(d > 0.0 && d < f64::INFINITY) {
            return false;
        }
        let s = d.sqrt();
        let inv = 1.0 / s;
        if inv.is_infinite() {
            return false;
        }
        a[k * cap + k] = s;
        inverse_diagonal[k] = inv;
        for i in k + 1..n {
            let mut v = a[i * cap + k];
            for q in 0..k {
                v -= a[i * cap + q] * a[k * cap + q];
            }
            a[i * cap + k] = v * inv;
        }
    }
    // The strict upper triangle is never read as L; zero it so the factor is a clean L.
    for i in 0..n {
        for c in i + 1..n {
            a[i * cap + c] = 0.0;
        }
    }
    true
}

/// Solves `L·Lᵀ·x = y` in place (n×n lower-triangular L, row-major stride `cap`).
fn solve_factored(l: &[f64], inverse_diagonal: &[f64], cap: usize, n: usize, y: &mut [f64]) {
    for i in 0..n {
        let mut s = y[i];
        for k in 0..i {
            s -= l[i * cap + k] * y[k];
        }
        y[i] = s * inverse_diagonal[i];
    }
    for i in (0..n).rev() {
        let mut s = y[i];
        for k in i + 1..n {
            s -= l[k * cap + i] * y[k];
        }
        y[i] = s * inverse_diagonal[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::inverse::RowInverse;
    use crate::spatial::Components;
    use nalgebra::{DVector, Matrix6xX, Vector6};

    fn draws(seed: u64) -> impl FnMut() -> f64 {
        let mut rng = crate::random::Rng::new(seed);
        move || rng.range(-1.0, 1.0)
    }

    #[test]
    fn exact_matches_the_svd_pseudo_inverse_for_tall_and_rank_deficient_tasks() {
        for (seed, r, n, rank) in [
            (1, 12, 13, 12),
            (2, 9, 21, 7),
            (3, 18, 28, 18),
            (4, 8, 8, 5),
        ] {
            let mut draw = draws(seed);
            let left = DMatrix::from_fn(r, rank, |_, _| draw());
            let right = DMatrix::from_fn(rank, n, |_, _| draw());
            let j = &left * &right;
            let mut inv = DenseInverse::new(InverseMethod::EXACT, 32);
            let report = inv.factor(&j);
            assert_eq!(report.rank as usize, rank, "seed {seed}");
            let y = DVector::from_fn(r, |_, _| draw());
            let mut out = vec![0.0; n];
            inv.add_pinv(&j, y.as_slice(), &mut out);
            let expect = j.clone().pseudo_inverse(1e-9).unwrap() * &y;
            for c in 0..n {
                assert!(
                    (out[c] - expect[c]).abs() < 1e-8 * (1.0 + expect.amax()),
                    "seed {seed}: {} vs {}",
                    out[c],
                    expect[c]
                );
            }
            // The projector annihilates the row space and is idempotent.
            let mut x: Vec<f64> = (0..n).map(|_| draw()).collect();
            inv.project(&j, &mut x);
            let jx = &j * DVector::from_column_slice(&x);
            assert!(jx.amax() < 1e-9, "seed {seed}: {}", jx.amax());
        }
    }

    /// For tasks of at most six rows both inverses implement the same method: they agree.
    #[test]
    fn agrees_with_the_six_row_inverse() {
        for method in [InverseMethod::EXACT, InverseMethod::DAMPED] {
            for (seed, scale) in [(5, 1.0), (6, 0.03), (7, 0.001)] {
                let mut draw = draws(seed);
                let mut six = Matrix6xX::from_fn(9, |_, _| draw());
                for c in 0..9 {
                    six[(2, c)] *= scale; // a nearly singular direction
                }
                let dense = DMatrix::from_fn(6, 9, |r, c| six[(r, c)]);
                let mut a = RowInverse::new(method);
                let mut b = DenseInverse::new(method, 6);
                let ra = a.factor(&six, Components::ALL);
                let rb = b.factor(&dense);
                assert_eq!(ra.rank, rb.rank);
                assert!((ra.damping - rb.damping).abs() < 1e-9, "{ra:?} {rb:?}");
                let y = Vector6::from_fn(|_, _| draw());
                let mut out_a = vec![0.0; 9];
                let mut out_b = vec![0.0; 9];
                a.add_pinv(&six, &y, &mut out_a);
                b.add_pinv(&dense, y.as_slice(), &mut out_b);
                for c in 0..9 {
                    assert!(
                        (out_a[c] - out_b[c]).abs() < 1e-9 * (1.0 + out_a[c].abs()),
                        "{method:?} seed {seed}"
                    );
                }
            }
        }
    }

    #[test]
    fn damping_follows_the_smallest_singular_value_of_a_tall_task() {
        let method = InverseMethod::Damped {
            threshold: 0.1,
            max_damping: 0.05,
        };
        let mut inv = DenseInverse::new(method, 10);
        for s in [0.5, 0.2, 0.1, 0.05, 0.01, 0.0] {
            let mut j = DMatrix::zeros(10, 12);
            for i in 0..10 {
                j[(i, i)] = 1.0 + 0.1 * i as f64;
            }
            j[(7, 7)] = s;
            let report = inv.factor(&j);
            let expect = if s < 0.1 {
                0.05 * (1.0 - (s / 0.1f64).powi(2)).sqrt()
            } else {
                0.0
            };
            assert!(
                (report.damping - expect).abs() < 1e-6,
                "s = {s}: {report:?}"
            );
            let mut out = vec![0.0; 12];
            let mut y = vec![0.0; 10];
            y[7] = 1.0;
            inv.add_pinv(&j, &y, &mut out);
            assert!(out.iter().all(|v| v.is_finite()));
            let gain = s / (s * s + expect * expect).max(1e-300);
            assert!(
                (out[7] - gain).abs() < 1e-6 * (1.0 + gain),
                "s = {s}: {out:?}"
            );
        }
    }

    #[test]
    fn too_tall_empty_or_non_finite_give_zero_and_the_identity_projector() {
        let mut inv = DenseInverse::new(InverseMethod::DAMPED, 4);
        let tall = DMatrix::from_element(5, 3, 1.0);
        assert_eq!(inv.factor(&tall).rank, 0);
        let mut x = vec![1.0, 2.0, 3.0];
        inv.project(&tall, &mut x);
        assert_eq!(x, vec![1.0, 2.0, 3.0]);
        let mut bad = DMatrix::from_element(3, 3, 1.0);
        bad[(1, 1)] = f64::NAN;
        assert_eq!(inv.factor(&bad).rank, 0);
        let mut out = vec![0.0; 3];
        inv.add_pinv(&bad, &[1.0, 1.0, 1.0], &mut out);
        assert_eq!(out, vec![0.0; 3]);
        let zero = DMatrix::zeros(3, 3);
        assert_eq!(inv.factor(&zero).rank, 0);
        inv.add_pinv(&zero, &[1.0, 1.0, 1.0], &mut out);
        assert_eq!(out, vec![0.0; 3]);
    }
}
