//! Saturation in the null space (SNS): one level of a hierarchy solved inside a box of admissible
//! joint velocities, by a parametric active-set method (docs/controller.md, "Hard joint bounds").
//!
//! A level contributes `δ(s) = Q·(s·u + w)` to the command `x = x₀ + δ`, where `x₀` (inside the box)
//! is what the levels above have already decided, `Q` maps the level's joint-space vector into the
//! null space of the levels above (identity for the first level), `u` is the joint-space velocity
//! of the level and `w` its task solution. For a scale `s ∈ [0, 1]`:
//!
//! ```text
//! w(s) = argmin ½‖w‖² + ‖M·w − s·r‖²/(2λ²)     subject to  lo ≤ x₀ + Q·(s·u + w) ≤ hi
//! ```
//!
//! (with `λ = 0`: the minimum-norm `w` with `M·w = s·r`), `M` the level's task rows, `r` its target,
//! λ its damping. For the first level (`Q = I`) the norm is that of the command itself,
//! `½‖x₀ + w‖²`, so that the level is the bounded minimum-norm solution (the one without bounds
//! when it fits). The level takes the largest feasible `s` (1 when the level fits in the box: then
//! `w = M⁺·r` exactly as without bounds), or the largest up to a limit `s_max < 1` the caller
//! sets, and the `w(s)` of that scale. `s = 0` (the level adds
//! nothing) is always feasible, since `x₀` is inside the box.
//!
//! `w(s)` is followed from `s = 0` upwards (a homotopy, as in parametric quadratic programming): with
//! the set S of joints held at an edge of the box, it is affine in s and solves the equality-
//! constrained problem through the KKT system
//!
//! ```text
//! [ M·Mᵀ + λ²I   M·Q_Sᵀ ] [ζ]   [ s·r                  ]
//! [ Q_S·Mᵀ      Q_S·Q_Sᵀ] [μ] = [ edge_S − x₀_S − s·g_S ],   w = Mᵀζ + Q_Sᵀμ,   g = Q·u,
//! ```
//!
//! `Q_S` the rows of `Q` at the saturated joints. s grows until a free joint reaches an edge (it is
//! saturated there: the SNS step) or the multiplier of a saturated joint changes sign (the joint
//! would move back inside: it is released, as in the optimal SNS); a joint whose row depends on the
//! others swaps with the saturated joint the multipliers designate, or, if none, the level cannot
//! grow further: its scale is that s. The command of every step stays inside the box.
//!
//! Sources: F. Flacco, A. De Luca, O. Khatib, "Motion control of redundant robots under joint
//! constraints: saturation in the null space", ICRA 2012, and "Control of redundant robots under
//! hard joint constraints: saturation in the null space", IEEE T-RO 31(3), 2015.

// Index loops mirror the matrix formulas (rows, columns, pivots) and are kept as written.
#![allow(clippy::needless_range_loop)]

use crate::linalg::inverse::LentFactor;
use crate::linalg::matrix::{TaskInverse, TaskMatrix};

/// The box of admissible joint velocities for one solve: `lower[i] ≤ q̇_i ≤ upper[i]` (rad/s or
/// m/s), `lower[i] ≤ upper[i]`, finite.
#[derive(Clone, Copy, Debug)]
pub struct VelocityBox<'a> {
    /// Lower bounds, one per joint.
    pub lower: &'a [f64],
    /// Upper bounds, one per joint.
    pub upper: &'a [f64],
}

impl VelocityBox<'_> {
    /// Whether `x` lies inside the box (closed; no tolerance).
    pub fn contains(&self, x: &[f64]) -> bool {
        x.iter()
            .zip(self.lower.iter().zip(self.upper))
            .all(|(v, (lo, hi))| *v >= *lo && *v <= *hi)
    }

    /// How far `x` lies outside the box: the largest distance of a joint beyond its interval
    /// (0 inside).
    pub fn distance_outside(&self, x: &[f64]) -> f64 {
        x.iter()
            .zip(self.lower.iter().zip(self.upper))
            .fold(0.0f64, |m, (v, (lo, hi))| m.max(lo - v).max(v - hi))
    }

    /// `x` moved into the box, joint by joint.
    pub fn clamp(&self, x: &mut [f64]) {
        for (v, (lo, hi)) in x.iter_mut().zip(self.lower.iter().zip(self.upper)) {
            *v = v.max(*lo).min(*hi);
        }
    }
}

/// What one bounded level did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LevelOutcome {
    /// The scale factor s ∈ [0, 1] (1: the level fits in the box).
    pub scale: f64,
    /// The joints the level holds at an edge of the box.
    pub saturated: usize,
    /// The joint that stopped the level's scale: it reached its edge where no saturation could
    /// make room for it (its row in the span of the level's rows and the held joints'), or `None`.
    pub limiting: Option<usize>,
}

/// Which inverse a level's KKT system imitates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum TaskBlock {
    /// Damped with λ (λ = 0: full rank expected; rows that are numerically dependent are dropped).
    Damped(f64),
    /// Exact pseudo-inverse semantics: rows dependent below this relative tolerance are dropped.
    Exact(f64),
}

/// A level's joint-space velocity `u` for [`BoundedSolver::solve_level`].
#[derive(Clone, Copy, Debug)]
pub(crate) enum JointVelocity<'a> {
    /// None (`u = 0`).
    None,
    /// `u`, which the solver maps by `Q`.
    Raw(&'a [f64]),
    /// `Q·u`, already mapped by the caller (the same values the solver's own mapping gives).
    Mapped(&'a [f64]),
}

/// Constraint rows whose pivot falls below this fraction of their squared norm count as dependent
/// on the rows already in the KKT system.
const DEPENDENT: f64 = 1e-10;

/// A saturated joint's row `Qᵀe_j` of squared norm at most this (`|e_j|² = 1`) leaves the joint no
/// motion in the level's null space: it is not saturated, only kept out of the events.
const FROZEN: f64 = 1e-18;

/// Buffers of the bounded level solver, sized once for `n` joints and levels of at most
/// `max_rows` task rows. Never allocates after construction.
#[derive(Clone, Debug)]
pub(crate) struct BoundedSolver {
    n: usize,
    /// Capacity of the KKT system: `max_rows + n`.
    cap: usize,
    /// The level's task rows, kept ones first (row-major, `max_rows × n`).
    rows: Vec<f64>,
    target: Vec<f64>,
    /// Task rows in the system.
    kept: usize,
    /// Whether the task rows' Gram block of `kkt` is formed (a lent factor defers it), and the
    /// diagonal shift of that block.
    task_gram_ready: bool,
    task_shift: f64,
    /// Saturated joints: index, upper edge or not; their rows `q_j = Qᵀe_j` (row-major).
    active: Vec<usize>,
    upper_side: Vec<bool>,
    qrows: Vec<f64>,
    is_active: Vec<bool>,
    /// The KKT matrix (symmetric, `cap × cap`, row-major) and its Cholesky factor.
    kkt: Vec<f64>,
    factor: Vec<f64>,
    inverse_diagonal: Vec<f64>,
    z0: Vec<f64>,
    z1: Vec<f64>,
    kvec: Vec<f64>,
    w0: Vec<f64>,
    w1: Vec<f64>,
    a: Vec<f64>,
    b: Vec<f64>,
    g: Vec<f64>,
    x0: Vec<f64>,
    scratch: Vec<f64>,
    /// Task-space scratch (the tallest level).
    task: Vec<f64>,
    /// `M·x₀` of the kept rows (first level: the norm is that of the command).
    centre: Vec<f64>,
    /// Whether the objective is `½‖x₀ + w‖²` (the first level) rather than `½‖w‖²`.
    centred: bool,
    /// The point at the last event, before the active set changed.
    held: Vec<f64>,
    /// `Q·Mᵢᵀ` of the kept task rows and `Q·q_p` of the saturated rows (row-major): the command's
    /// part of each KKT row, so that a solve needs no projection.
    qm: Vec<f64>,
    qq: Vec<f64>,
    /// The smallest pivot of the KKT factor relative to its row's squared norm: below 1e-8 the
    /// solves are refined.
    conditioning: f64,
    /// Whether Q is an orthogonal projector (its range holds every row: `Q·w = w`).
    projector: bool,
    /// Whether the task block's factor is the level's own inverse's (lent) with every selected row
    /// kept, so that the unbounded `w` of [`BoundedSolver::solve_level`] solves the same system.
    lent: bool,
    /// The joint that stopped the last homotopy ([`LevelOutcome::limiting`]).
    limiting: Option<usize>,
}

/// The largest magnitude of `x` (0 for an empty slice).
fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Row r of a task matrix into `out` (n entries), read from its column-major storage.
fn copy_row(matrix: &TaskMatrix, r: usize, out: &mut [f64]) {
    let (values, height) = match matrix {
        TaskMatrix::Six { matrix, .. } => (matrix.as_slice(), 6),
        TaskMatrix::Dense(m) => (m.as_slice(), m.nrows()),
    };
    for (o, v) in out.iter_mut().zip(values.iter().skip(r).step_by(height)) {
        *o = *v;
    }
}

enum Event {
    Done,
    Add(usize, bool),
    Remove(usize),
}

impl BoundedSolver {
    /// Allocates: buffers for `n` joints and levels of at most `max_rows` rows.
    pub(crate) fn new(n: usize, max_rows: usize) -> BoundedSolver {
        let cap = max_rows + n;
        BoundedSolver {
            n,
            cap,
            rows: vec![0.0; max_rows * n],
            target: vec![0.0; max_rows],
            kept: 0,
            task_gram_ready: true,
            task_shift: 0.0,
            active: Vec::with_capacity(n),
            upper_side: Vec::with_capacity(n),
            qrows: vec![0.0; n * n],
            is_active: vec![false; n],
            kkt: vec![0.0; cap * cap],
            factor: vec![0.0; cap * cap],
            inverse_diagonal: vec![0.0; cap],
            z0: vec![0.0; cap],
            z1: vec![0.0; cap],
            kvec: vec![0.0; cap],
            w0: vec![0.0; n],
            w1: vec![0.0; n],
            a: vec![0.0; n],
            b: vec![0.0; n],
            g: vec![0.0; n],
            x0: vec![0.0; n],
            scratch: vec![0.0; n],
            task: vec![0.0; max_rows.max(6)],
            centre: vec![0.0; max_rows],
            centred: false,
            held: vec![0.0; n],
            qm: vec![0.0; max_rows * n],
            qq: vec![0.0; n * n],
            conditioning: 1.0,
            projector: false,
            lent: false,
            limiting: None,
        }
    }

    /// The joints that the last [`BoundedSolver::solve_level`]'s level holds at an edge, in the
    /// order they were saturated (its outcome's `saturated` of them; none when the level fitted
    /// without a homotopy).
    pub(crate) fn saturated(&self) -> &[usize] {
        &self.active
    }

    /// Solves one level inside the box (module docs). `x` holds `x₀` on entry (inside the box) and
    /// the level's result on exit (inside the box). `matrix` and `inverse` are the level's rows `M`
    /// and their factor (used as they are when the level fits), `target` the level's `r`
    /// ([`TaskMatrix::height`] entries), `u` its joint-space velocity (or `Q·u`); `q(x, transpose)` applies `Q`
    /// (or `Qᵀ`) in place; `identity` says that Q is the identity (it is then never called).
    /// `premultiplied`, if given, holds `Q·Mᵣᵀ` as its row r for every selected row r of `M` (the
    /// caller projects them side by side; otherwise they are projected here one by one when
    /// needed). `max_scale` ∈ [0, 1] limits the scale (1: none; the homotopy stops there even
    /// when the level would fit).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn solve_level<F: FnMut(&mut [f64], bool)>(
        &mut self,
        level: Option<(&TaskMatrix, &mut TaskInverse)>,
        premultiplied: Option<&TaskMatrix>,
        target: &[f64],
        block: TaskBlock,
        u: JointVelocity<'_>,
        x: &mut [f64],
        bounds: &VelocityBox<'_>,
        identity: bool,
        projector: bool,
        max_scale: f64,
        mut q: F,
    ) -> LevelOutcome {
        let n = self.n;
        // No joint held until the homotopy holds one (a level that fits returns before it).
        self.active.clear();
        self.upper_side.clear();
        // An orthogonal projector keeps the vectors of its range: the rows of M and Qᵀe_j are
        // there, so Q·w = w and no projection of them is needed.
        self.projector = projector && !identity;
        // g = Q·u
        match u {
            JointVelocity::Raw(u) => {
                self.g.copy_from_slice(u);
                if !identity {
                    q(&mut self.g, false);
                }
            }
            JointVelocity::Mapped(g) => self.g.copy_from_slice(g),
            JointVelocity::None => self.g.fill(0.0),
        }
        self.x0.copy_from_slice(x);
        self.centred = identity;
        // The level as without bounds: w = M⁺r (first level: M⁺(r + M·x₀) − x₀),
        // x = x₀ + g + Q·w.
        self.w1.fill(0.0);
        let mut rows = None;
        if let Some((matrix, inverse)) = level {
            let h = matrix.height();
            if self.centred {
                matrix.multiply(&self.x0, &mut self.task[..h]);
                for r in 0..h {
                    self.task[r] += target[r];
                }
                inverse.add_pinv(matrix, &self.task[..h], &mut self.w1);
            } else {
                inverse.add_pinv(matrix, target, &mut self.w1);
            }
            rows = Some((matrix, &*inverse));
        }
        if self.centred {
            for i in 0..n {
                self.w1[i] -= self.x0[i];
            }
        }
        if !identity && !self.projector {
            q(&mut self.w1, false);
        }
        for i in 0..n {
            self.scratch[i] = self.x0[i] + self.g[i] + self.w1[i];
        }
        if bounds.contains(&self.scratch) {
            if max_scale >= 1.0 {
                x.copy_from_slice(&self.scratch);
                return LevelOutcome {
                    scale: 1.0,
                    saturated: 0,
                    limiting: None,
                };
            }
            if !self.centred {
                // Below the first level `x(s) = x₀ + s·(g + Q·w)` with both ends in the (convex)
                // box: the limited level is that point, no homotopy needed.
                let s = max_scale.max(0.0);
                for i in 0..n {
                    x[i] = self.x0[i] + s * (self.g[i] + self.w1[i]);
                }
                bounds.clamp(x);
                return LevelOutcome {
                    scale: s,
                    saturated: 0,
                    limiting: None,
                };
            }
        }
        // The homotopy from s = 0. With Q an orthogonal projector the solver takes `Q·w = w`
        // (its rows lie in Q's range); that holds only as far as the computed Q is idempotent,
        // which a nearly singular level above spoils (the error is about ε·κ², times the
        // multipliers). A large multiplier (a saturated joint with almost no freedom left) then
        // shows as a step out of the box that clamping would take from the levels above: in that
        // case the level is solved once more with Q applied to every row, where the saturated
        // joints' rows and the command agree whatever Q's rounding.
        let mut mapped = false;
        loop {
            let (s, broken) = self.homotopy(
                rows,
                premultiplied,
                target,
                block,
                bounds,
                identity,
                max_scale,
                mapped,
                &mut q,
            );
            if broken {
                x.copy_from_slice(&self.held);
            } else if s > 0.0 {
                for i in 0..n {
                    x[i] = self.a[i] + s * self.b[i];
                }
            } else {
                // s = 0: the level adds nothing (x₀ is the solution there, in either objective).
                x.copy_from_slice(&self.x0);
            }
            let outside = bounds.distance_outside(x) > 1e-9 * (1.0 + max_abs(x));
            if outside && self.projector && !mapped {
                self.projector = false;
                mapped = true;
                continue;
            }
            // The clamp is a rounding-level correction; where it is more (KKT systems too
            // ill-conditioned to trust), the hierarchy's check of the levels above catches it.
            bounds.clamp(x);
            return LevelOutcome {
                scale: s,
                saturated: self.active.len(),
                limiting: self.limiting,
            };
        }
    }

    /// The homotopy of [`BoundedSolver::solve_level`] from s = 0 to its end: the scale reached
    /// and whether the path broke (then `held` is the point before the event). `mapped`: a
    /// second run with Q applied to every row (the unbounded `w` of the first is not reused).
    #[allow(clippy::too_many_arguments)]
    fn homotopy<F: FnMut(&mut [f64], bool)>(
        &mut self,
        rows: Option<(&TaskMatrix, &TaskInverse)>,
        premultiplied: Option<&TaskMatrix>,
        target: &[f64],
        block: TaskBlock,
        bounds: &VelocityBox<'_>,
        identity: bool,
        max_scale: f64,
        mapped: bool,
        q: &mut F,
    ) -> (f64, bool) {
        let n = self.n;
        self.load_task(rows, premultiplied, target, block, identity, q);
        self.limiting = None;
        self.active.clear();
        self.upper_side.clear();
        self.is_active.fill(false);
        if self.centred {
            self.hold_start();
        }
        if !mapped
            && self.active.is_empty()
            && (self.kept == 0 || self.lent)
            && self.conditioning >= 1e-8
            && self.starts_at_x0()
        {
            // No joint held at the start: the path is `x₀ + s·(g + Q·w)` with the level's
            // unbounded `w` computed above (the KKT system's own solution for this empty set,
            // from the same factor), so it is not solved again. (Below the conditioning at which
            // `recompute` refines its solves, it is solved there, refined like the segments after
            // it.)
            for i in 0..n {
                self.a[i] = self.x0[i];
                self.b[i] = self.g[i] + self.w1[i];
            }
        } else {
            self.recompute(bounds, identity);
        }
        let mut s = 0.0f64;
        let mut just_added: Option<usize> = None;
        let mut last_s = -1.0f64;
        for _ in 0..(4 * n + 8) {
            let event = self.next_event(bounds, s, just_added.filter(|_| last_s == s), max_scale);
            let (s_next, event) = event;
            match event {
                Event::Done => return (max_scale, false),
                Event::Add(j, upper) => {
                    s = s_next.max(s);
                    last_s = s;
                    self.hold(s);
                    match self.add(j, upper, bounds, s, identity, q) {
                        Some(()) => just_added = Some(j),
                        None => {
                            // The level cannot grow past s: j is what stops it.
                            self.limiting = Some(j);
                            return (s, false);
                        }
                    }
                }
                Event::Remove(p) => {
                    s = s_next.max(s);
                    last_s = s;
                    self.hold(s);
                    just_added = None;
                    self.remove(p);
                    self.recompute(bounds, identity);
                }
            }
            // The path is continuous in s: a jump at the event means that the new system is too
            // ill-conditioned to trust. Stop at s with the point before the event.
            if !self.continuous(s) {
                return (s, true);
            }
        }
        (s, false)
    }

    /// Copies the level's task rows and target and the factor of `M·Mᵀ + λ²I`: the one of the
    /// level's own inverse when it has one (six-row levels: the rows it kept, in its pivot order),
    /// else factored here with diagonal pivoting, keeping the rows above the tolerance (all of them
    /// when damped).
    fn load_task<F: FnMut(&mut [f64], bool)>(
        &mut self,
        level: Option<(&TaskMatrix, &TaskInverse)>,
        premultiplied: Option<&TaskMatrix>,
        target: &[f64],
        block: TaskBlock,
        identity: bool,
        q: &mut F,
    ) {
        let n = self.n;
        // Q·Mᵢᵀ is needed when Q is neither the identity nor a projector.
        let premultiplied = premultiplied.filter(|_| !identity && !self.projector);
        let lent = match level {
            Some((matrix, TaskInverse::Six(inverse))) => inverse
                .lend()
                .filter(|f| (0..f.kept).all(|p| matrix.is_selected(f.row_of[p])))
                .map(|f| (matrix, f)),
            _ => None,
        };
        // The unbounded `w` solves this same system when the factor is lent and keeps every
        // selected row (a dropped dependent row leaves the pseudo-inverse's least-squares `w`,
        // not the kept rows' exact one).
        self.lent = lent
            .is_some_and(|(m, f)| f.kept == (0..m.height()).filter(|&r| m.is_selected(r)).count());
        let (kept, largest) = match lent {
            Some((matrix, factor)) => self.lend_task(matrix, factor, premultiplied, target),
            None => self.factor_task(level.map(|(m, _)| m), premultiplied, target, block),
        };
        self.kept = kept;
        self.conditioning = 1.0;
        for k in 0..kept {
            let d = self.factor[k * self.cap + k];
            self.conditioning = self.conditioning.min(d * d / largest.max(1e-300));
        }
        if !identity && !self.projector && premultiplied.is_none() {
            for i in 0..kept {
                let (rows, qm) = (&self.rows, &mut self.qm);
                qm[i * n..(i + 1) * n].copy_from_slice(&rows[i * n..(i + 1) * n]);
                q(&mut qm[i * n..(i + 1) * n], false);
            }
        }
        if self.centred {
            for i in 0..kept {
                let row = &self.rows[i * n..(i + 1) * n];
                self.centre[i] = row.iter().zip(&self.x0).map(|(a, b)| a * b).sum();
            }
        }
    }

    /// The task block from a lent factor: rows, targets (and `Q·Mᵢᵀ`) in its pivot order, its
    /// factor. The Gram block of the KKT matrix is formed only if a refinement needs it
    /// ([`BoundedSolver::task_gram`]). Returns the rows kept and the largest diagonal entry.
    fn lend_task(
        &mut self,
        matrix: &TaskMatrix,
        factor: LentFactor<'_>,
        premultiplied: Option<&TaskMatrix>,
        target: &[f64],
    ) -> (usize, f64) {
        let (n, cap) = (self.n, self.cap);
        let mut largest = 0.0f64;
        for p in 0..factor.kept {
            let r = factor.row_of[p];
            copy_row(matrix, r, &mut self.rows[p * n..(p + 1) * n]);
            if let Some(qm) = premultiplied {
                copy_row(qm, r, &mut self.qm[p * n..(p + 1) * n]);
            }
            self.target[p] = target[r];
            let row = &self.rows[p * n..(p + 1) * n];
            let diagonal: f64 = row.iter().map(|v| v * v).sum::<f64>() + factor.shift;
            largest = largest.max(diagonal);
            self.factor[p * cap..p * cap + p + 1].copy_from_slice(&factor.l[p][..=p]);
            self.inverse_diagonal[p] = factor.inverse_diagonal[p];
        }
        self.task_shift = factor.shift;
        self.task_gram_ready = false;
        (factor.kept, largest)
    }

    /// Forms the Gram block of the KKT matrix for a lent factor (its rows plus the factor's shift),
    /// once.
    fn task_gram(&mut self) {
        if self.task_gram_ready {
            return;
        }
        self.write_gram(self.kept, self.task_shift);
        self.task_gram_ready = true;
    }

    /// The KKT matrix's task block: the Gram matrix of the first `m` task rows plus `shift·I`.
    fn write_gram(&mut self, m: usize, shift: f64) {
        let (n, cap) = (self.n, self.cap);
        for i in 0..m {
            let row_i = &self.rows[i * n..(i + 1) * n];
            for j in i..m {
                let row_j = &self.rows[j * n..(j + 1) * n];
                let mut s = 0.0;
                for (a, b) in row_i.iter().zip(row_j) {
                    s += a * b;
                }
                self.kkt[i * cap + j] = s;
                self.kkt[j * cap + i] = s;
            }
            self.kkt[i * cap + i] += shift;
        }
    }

    /// The task block factored here (no factor to borrow): the Gram matrix of the selected rows
    /// and its Cholesky factor with diagonal pivoting. Returns the rows kept and the largest
    /// diagonal entry.
    fn factor_task(
        &mut self,
        matrix: Option<&TaskMatrix>,
        premultiplied: Option<&TaskMatrix>,
        target: &[f64],
        block: TaskBlock,
    ) -> (usize, f64) {
        let n = self.n;
        let cap = self.cap;
        self.task_gram_ready = true;
        let mut m = 0;
        if let Some(matrix) = matrix {
            for r in 0..matrix.height() {
                if !matrix.is_selected(r) {
                    continue;
                }
                copy_row(matrix, r, &mut self.rows[m * n..(m + 1) * n]);
                if let Some(qm) = premultiplied {
                    copy_row(qm, r, &mut self.qm[m * n..(m + 1) * n]);
                }
                self.target[m] = target[r];
                m += 1;
            }
        }
        // Dependent rows are dropped below (rtol·σ̂_max)² (exact, as the exact inverse) or far below
        // any damping (damped).
        let (shift, tolerance) = match block {
            TaskBlock::Damped(lambda) => (lambda * lambda, 1e-10),
            TaskBlock::Exact(rtol) => (0.0, rtol),
        };
        // Gram of the rows, then pivoted Cholesky (rows swapped in place as pivots are chosen).
        self.write_gram(m, shift);
        let largest = (0..m).fold(0.0f64, |a, i| a.max(self.kkt[i * cap + i]));
        let floor = (tolerance * tolerance * largest).max(1e-300);
        // Diagonal pivoting on the Schur complements, held in `factor` as it is built.
        for i in 0..m {
            self.factor[i * cap..i * cap + m].fill(0.0);
        }
        let mut kept = 0;
        for k in 0..m {
            // The remaining diagonal of each candidate row.
            let mut best = k;
            let mut best_value = f64::NEG_INFINITY;
            for i in k..m {
                let mut d = self.kkt[i * cap + i];
                for p in 0..k {
                    d -= self.factor[i * cap + p] * self.factor[i * cap + p];
                }
                if d > best_value {
                    best_value = d;
                    best = i;
                }
            }
            if best_value.is_nan() || best_value <= floor || !best_value.is_finite() {
                break;
            }
            if best != k {
                self.swap_task_rows(best, k, m);
            }
            let d = best_value.sqrt();
            self.factor[k * cap + k] = d;
            self.inverse_diagonal[k] = 1.0 / d;
            for i in k + 1..m {
                let mut v = self.kkt[i * cap + k];
                for p in 0..k {
                    v -= self.factor[i * cap + p] * self.factor[k * cap + p];
                }
                self.factor[i * cap + k] = v / d;
            }
            kept = k + 1;
        }
        (kept, largest)
    }

    /// Swaps task rows a and b of the m in the system: their coefficients, targets, KKT rows and
    /// columns, factor rows (no saturated row is there yet: only the m × m block is in use).
    fn swap_task_rows(&mut self, a: usize, b: usize, m: usize) {
        let (n, cap) = (self.n, self.cap);
        for c in 0..n {
            self.rows.swap(a * n + c, b * n + c);
            self.qm.swap(a * n + c, b * n + c);
        }
        self.target.swap(a, b);
        for c in 0..m {
            self.kkt.swap(a * cap + c, b * cap + c);
        }
        for r in 0..m {
            self.kkt.swap(r * cap + a, r * cap + b);
        }
        for c in 0..m {
            self.factor.swap(a * cap + c, b * cap + c);
        }
    }

    /// The size of the KKT system.
    fn size(&self) -> usize {
        self.kept + self.active.len()
    }

    /// `y ← K⁻¹·y` with the Cholesky factor of the KKT system.
    fn solve(&self, y: &mut [f64]) {
        let (size, cap) = (self.size(), self.cap);
        for i in 0..size {
            let row = &self.factor[i * cap..i * cap + i];
            let mut s = y[i];
            for (l, v) in row.iter().zip(&y[..i]) {
                s -= l * v;
            }
            y[i] = s * self.inverse_diagonal[i];
        }
        for i in (0..size).rev() {
            let mut s = y[i];
            for k in i + 1..size {
                s -= self.factor[k * cap + i] * y[k];
            }
            y[i] = s * self.inverse_diagonal[i];
        }
    }

    /// `y ← K⁻¹·y` with one step of iterative refinement (`y += K⁻¹(b − K·y)`), which keeps the
    /// solution accurate when a saturated row leaves the system nearly singular.
    fn solve_refined(&mut self, y: &mut [f64]) {
        if self.conditioning >= 1e-8 {
            self.solve(y);
            return;
        }
        self.task_gram();
        let (size, cap) = (y.len(), self.cap);
        let mut residual = std::mem::take(&mut self.kvec);
        residual[..size].copy_from_slice(y);
        self.solve(y);
        for i in 0..size {
            let row = &self.kkt[i * cap..i * cap + size];
            let ky: f64 = row.iter().zip(y.iter()).map(|(a, b)| a * b).sum();
            residual[i] -= ky;
        }
        self.solve(&mut residual[..size]);
        for i in 0..size {
            y[i] += residual[i];
        }
        self.kvec = residual;
    }

    /// The affine solution of the current active set: `x(s) = a + s·b`, multipliers `z0 + s·z1`.
    fn recompute(&mut self, bounds: &VelocityBox<'_>, identity: bool) {
        let (n, kept) = (self.n, self.kept);
        let size = self.size();
        // Centred (first level, Q = I), in y = x₀ + w: targets M·x₀ + s·r and edge − s·g.
        for i in 0..kept {
            self.z0[i] = if self.centred { self.centre[i] } else { 0.0 };
            self.z1[i] = self.target[i];
        }
        for (p, &j) in self.active.iter().enumerate() {
            let edge = if self.upper_side[p] {
                bounds.upper[j]
            } else {
                bounds.lower[j]
            };
            self.z0[kept + p] = if self.centred {
                edge
            } else {
                edge - self.x0[j]
            };
            self.z1[kept + p] = -self.g[j];
        }
        let mut z0 = std::mem::take(&mut self.z0);
        let mut z1 = std::mem::take(&mut self.z1);
        self.solve_refined(&mut z0[..size]);
        self.solve_refined(&mut z1[..size]);
        // Q·w = Σ ζ_i·Q·Mᵢᵀ + Σ μ_p·Q·q_p, from the rows kept projected.
        let (task_rows, saturated_rows) = if identity || self.projector {
            (&self.rows, &self.qrows)
        } else {
            (&self.qm, &self.qq)
        };
        self.w0.fill(0.0);
        self.w1.fill(0.0);
        for i in 0..kept + self.active.len() {
            let row = if i < kept {
                &task_rows[i * n..(i + 1) * n]
            } else {
                &saturated_rows[(i - kept) * n..(i - kept + 1) * n]
            };
            let (a, b) = (z0[i], z1[i]);
            for ((w0, w1), r) in self.w0.iter_mut().zip(self.w1.iter_mut()).zip(row) {
                *w0 += a * r;
                *w1 += b * r;
            }
        }
        self.z0 = z0;
        self.z1 = z1;
        if self.centred {
            for c in 0..n {
                self.w0[c] -= self.x0[c];
            }
        }
        for i in 0..n {
            self.a[i] = self.x0[i] + self.w0[i];
            self.b[i] = self.g[i] + self.w1[i];
        }
    }

    /// The next event on the way from s to `end` (1, or the level's limit), and where it happens.
    fn next_event(
        &self,
        bounds: &VelocityBox<'_>,
        s: f64,
        protected: Option<usize>,
        end: f64,
    ) -> (f64, Event) {
        let n = self.n;
        let scale = max_abs(&self.b);
        let moving = 1e-12 * scale.max(1e-300);
        let mut best = end;
        let mut event = Event::Done;
        for j in 0..n {
            if self.is_active[j] {
                continue;
            }
            let b = self.b[j];
            if b > moving {
                let t = (bounds.upper[j] - self.a[j]) / b;
                if t < best {
                    best = t;
                    event = Event::Add(j, true);
                }
            } else if b < -moving {
                let t = (bounds.lower[j] - self.a[j]) / b;
                if t < best {
                    best = t;
                    event = Event::Add(j, false);
                }
            }
        }
        let kept = self.kept;
        let mu_scale = (0..self.active.len()).fold(0.0f64, |m, p| m.max(self.z1[kept + p].abs()));
        let turning = 1e-12 * mu_scale.max(1e-300);
        for (p, &j) in self.active.iter().enumerate() {
            let (m0, m1) = (self.z0[kept + p], self.z1[kept + p]);
            // Upper edge: μ ≤ 0 is valid; lower edge: μ ≥ 0.
            let wrong_way = if self.upper_side[p] {
                m1 > turning
            } else {
                m1 < -turning
            };
            if wrong_way {
                let t = -m0 / m1;
                // A joint just saturated at s is not released at that same s (a cycle).
                if protected == Some(j) && t <= s {
                    continue;
                }
                if t < best {
                    best = t;
                    event = Event::Remove(p);
                }
            }
        }
        // (lower − a)/b is −0 for a joint at its lower edge (b < 0); + 0.0 makes it 0, so that a
        // level held at the start reports the scale 0, not −0.
        (best.max(s) + 0.0, event)
    }

    /// Saturates joint j at its upper (or lower) edge at scale s: appends its row to the KKT system,
    /// or, if the row depends on the rows there, swaps it with the saturated joint the multipliers
    /// designate. `None`: no swap is possible; the level cannot grow past s.
    fn add<F: FnMut(&mut [f64], bool)>(
        &mut self,
        j: usize,
        upper: bool,
        bounds: &VelocityBox<'_>,
        s: f64,
        identity: bool,
        q: &mut F,
    ) -> Option<()> {
        let n = self.n;
        if self.active.len() >= n {
            return None;
        }
        // q_j = Qᵀ·e_j, in the next free row of `qrows`.
        let p_new = self.active.len();
        {
            let row = &mut self.qrows[p_new * n..(p_new + 1) * n];
            row.fill(0.0);
            row[j] = 1.0;
            if !identity {
                q(row, true);
            }
        }
        // (Q·q_j is needed only once the row is in the system.)
        let pivot = self.border(p_new);
        // A joint that the null space leaves (numerically) no motion, `|Qᵀe_j| ≤ 1e-9`, can only
        // reach an edge by rounding: it is held out of the events instead of entering the
        // system, where its row of rounding errors would take a multiplier of ~1/|Qᵀe_j| and
        // turn those errors into motion along the levels above.
        if !identity && self.candidate_diagonal() <= FROZEN {
            self.is_active[j] = true;
            return Some(());
        }
        if self.independent(pivot) {
            self.fill_qq(p_new, identity, q);
            self.append(j, upper, pivot);
            self.recompute(bounds, identity);
            return Some(());
        }
        if self.active.is_empty() {
            // Dependent on the task rows alone: no saturated joint can make room for it.
            return None;
        }
        // Dependent: c = K⁻¹·k_j gives q_j = Σ c_i·(row i). Raising j's multiplier with the sign
        // its edge needs (σ = −1 upper, +1 lower) moves each saturated multiplier by −σ·t·c_p; the
        // first to reach zero leaves.
        let size = self.size();
        let kept = self.kept;
        let mut c = std::mem::take(&mut self.kvec);
        self.solve(&mut c[..size]);
        let sigma = if upper { -1.0 } else { 1.0 };
        let mut leave = None;
        let mut best = f64::INFINITY;
        for (p, _) in self.active.iter().enumerate() {
            let cp = sigma * c[kept + p];
            let mu = self.z0[kept + p] + s * self.z1[kept + p];
            let towards_zero = if self.upper_side[p] {
                cp < -1e-12
            } else {
                cp > 1e-12
            };
            if towards_zero {
                let t = (mu / cp).max(0.0);
                if t < best {
                    best = t;
                    leave = Some(p);
                }
            }
        }
        self.kvec = c;
        let p = leave?;
        // Keep j's row aside, drop p, then add j.
        self.scratch
            .copy_from_slice(&self.qrows[p_new * n..(p_new + 1) * n]);
        let (left, left_upper) = (self.active[p], self.upper_side[p]);
        self.g_aside(p);
        self.remove(p);
        let p_new = self.active.len();
        self.qrows[p_new * n..(p_new + 1) * n].copy_from_slice(&self.scratch);
        let pivot = self.border(p_new);
        if self.independent(pivot) {
            self.fill_qq(p_new, identity, q);
            self.append(j, upper, pivot);
            self.recompute(bounds, identity);
            Some(())
        } else {
            // Numerically still dependent: put the joint that left back, and stop at s.
            let p_back = self.active.len();
            self.qrows[p_back * n..(p_back + 1) * n].copy_from_slice(&self.w0);
            let pivot = self.border(p_back);
            if self.independent(pivot) {
                self.fill_qq(p_back, identity, q);
                self.append(left, left_upper, pivot);
            }
            self.recompute(bounds, identity);
            None
        }
    }

    /// `qq[p] = Q·qrows[p]` (not needed when Q = I).
    fn fill_qq<F: FnMut(&mut [f64], bool)>(&mut self, p: usize, identity: bool, q: &mut F) {
        if identity || self.projector {
            return;
        }
        let n = self.n;
        let (rows, qq) = (&self.qrows, &mut self.qq);
        qq[p * n..(p + 1) * n].copy_from_slice(&rows[p * n..(p + 1) * n]);
        q(&mut qq[p * n..(p + 1) * n], false);
    }

    /// Keeps the row of saturated joint p aside (in `w0`, recomputed before it is read again).
    fn g_aside(&mut self, p: usize) {
        let n = self.n;
        let (rows, aside) = (&self.qrows, &mut self.w0);
        aside.copy_from_slice(&rows[p * n..(p + 1) * n]);
    }

    /// Whether the path starts at `x₀` with no task multiplier: below the first level always
    /// (`ζ(0) = 0`), for the first level when `x₀ = 0` (its objective is `½‖x₀ + w‖²`, so
    /// `ζ(0) = (M·Mᵀ)⁻¹·M·x₀`).
    fn starts_at_x0(&self) -> bool {
        !self.centred || self.x0.iter().all(|v| *v == 0.0)
    }

    /// Keeps the point of the current active set at s (before an event changes the set).
    fn hold(&mut self, s: f64) {
        for i in 0..self.n {
            self.held[i] = self.a[i] + s * self.b[i];
        }
    }

    /// Whether the point of the new active set at s is the one held before the event.
    fn continuous(&self, s: f64) -> bool {
        let mut size = 1.0f64;
        let mut jump = 0.0f64;
        for i in 0..self.n {
            let x = self.a[i] + s * self.b[i];
            size = size.max(self.held[i].abs());
            jump = jump.max((x - self.held[i]).abs());
        }
        jump.is_finite() && jump <= 1e-6 * size
    }

    /// The first level's start (Q = I): at s = 0 the solution is x₀ itself, held by the joints the
    /// box keeps from zero, with multipliers `μ_j = x₀_j` (of the right sign: an upper edge below
    /// zero, a lower edge above). When their rows and the task's are dependent, the set is reduced
    /// to an independent one whose multipliers keep their signs (Carathéodory): a dependent row
    /// `e_j = Σ c_i·(row i)` trades its multiplier against the others' until one reaches zero, and
    /// that one leaves.
    fn hold_start(&mut self) {
        let n = self.n;
        // The start's multipliers, per joint (in `scratch`, free until the homotopy).
        let mut mu = std::mem::take(&mut self.scratch);
        mu.fill(0.0);
        for j in 0..n {
            let upper = if self.x0[j] < 0.0 {
                true
            } else if self.x0[j] > 0.0 {
                false
            } else {
                continue;
            };
            let mut mu_j = self.x0[j];
            loop {
                let p_new = self.active.len();
                if p_new >= n {
                    break;
                }
                let row = &mut self.qrows[p_new * n..(p_new + 1) * n];
                row.fill(0.0);
                row[j] = 1.0;
                let pivot = self.border(p_new);
                if self.independent(pivot) {
                    self.append(j, upper, pivot);
                    mu[j] = mu_j;
                    break;
                }
                // e_j = Σ β_i M_i + Σ α_p e_p: move t from 0 towards μ_j along
                // μ_p ← μ_p + t·α_p, μ_j ← μ_j − t, until a multiplier reaches zero.
                let size = self.size();
                let kept = self.kept;
                let mut c = std::mem::take(&mut self.kvec);
                self.solve(&mut c[..size]);
                let mut leave = None;
                let mut reach = mu_j.abs();
                for (p, &k) in self.active.iter().enumerate() {
                    let alpha = c[kept + p] * mu_j.signum();
                    // μ_k(τ) = μ_k + τ·alpha for τ = |t| ∈ [0, |μ_j|]; valid side kept until zero.
                    let crosses = if self.upper_side[p] {
                        alpha > 0.0
                    } else {
                        alpha < 0.0
                    };
                    if crosses {
                        let tau = (-mu[k] / alpha).max(0.0);
                        if tau < reach {
                            reach = tau;
                            leave = Some(p);
                        }
                    }
                }
                let t = reach * mu_j.signum();
                for (p, &k) in self.active.iter().enumerate() {
                    mu[k] += t * c[kept + p];
                }
                self.kvec = c;
                mu_j -= t;
                match leave {
                    None => break, // j's multiplier reached zero first: it is implied
                    Some(p) => {
                        let k = self.active[p];
                        mu[k] = 0.0;
                        self.remove(p);
                    }
                }
            }
        }
        self.scratch = mu;
    }

    /// Whether the candidate row p (bordered, with this pivot) is independent of the rows in the
    /// KKT system: more than n undamped rows in ℝⁿ never are; otherwise the pivot must stay above
    /// a fraction of the row's squared norm.
    fn independent(&self, pivot: f64) -> bool {
        if self.size() + 1 > self.n {
            return false;
        }
        pivot.is_finite() && pivot > DEPENDENT * self.candidate_diagonal()
    }

    /// The squared norm `q·q` of the row [`BoundedSolver::border`] last bordered the system with
    /// (its diagonal entry of the KKT matrix, stored there).
    fn candidate_diagonal(&self) -> f64 {
        let (cap, size) = (self.cap, self.size());
        self.kkt[size * cap + size]
    }

    /// Fills `kvec` with the KKT column of candidate row p (`[M·q; Q_S·q]`), replaces it by the
    /// forward solve `L⁻¹·k`, and returns the pivot `q·q − ‖L⁻¹k‖²`; the KKT column is stored.
    fn border(&mut self, p_new: usize) -> f64 {
        let (n, cap, kept) = (self.n, self.cap, self.kept);
        let size = self.size();
        let qrow = &self.qrows[p_new * n..(p_new + 1) * n];
        for i in 0..kept {
            let row = &self.rows[i * n..(i + 1) * n];
            self.kvec[i] = row.iter().zip(qrow).map(|(a, b)| a * b).sum();
        }
        for p in 0..self.active.len() {
            let row = &self.qrows[p * n..(p + 1) * n];
            self.kvec[kept + p] = row.iter().zip(qrow).map(|(a, b)| a * b).sum();
        }
        let diagonal: f64 = qrow.iter().map(|v| v * v).sum();
        for i in 0..size {
            self.kkt[size * cap + i] = self.kvec[i];
            self.kkt[i * cap + size] = self.kvec[i];
        }
        self.kkt[size * cap + size] = diagonal;
        // Forward solve into `scratch`-free storage: the new factor row.
        let mut sum = 0.0;
        for i in 0..size {
            let mut v = self.kvec[i];
            for k in 0..i {
                v -= self.factor[i * cap + k] * self.factor[size * cap + k];
            }
            v *= self.inverse_diagonal[i];
            self.factor[size * cap + i] = v;
            sum += v * v;
        }
        diagonal - sum
    }

    /// Appends the bordered row (its factor row already written by `border`).
    fn append(&mut self, j: usize, upper: bool, pivot: f64) {
        let (cap, size) = (self.cap, self.size());
        let diagonal = self.candidate_diagonal().max(1e-300);
        self.conditioning = self.conditioning.min(pivot / diagonal);
        let d = pivot.sqrt();
        self.factor[size * cap + size] = d;
        self.inverse_diagonal[size] = 1.0 / d;
        self.active.push(j);
        self.upper_side.push(upper);
        self.is_active[j] = true;
    }

    /// Releases the saturated joint at position p, then refactors the constraint part.
    fn remove(&mut self, p: usize) {
        let (n, cap, kept) = (self.n, self.cap, self.kept);
        let count = self.active.len();
        let j = self.active[p];
        self.is_active[j] = false;
        self.active.remove(p);
        self.upper_side.remove(p);
        for q in p..count - 1 {
            for c in 0..n {
                self.qrows[q * n + c] = self.qrows[(q + 1) * n + c];
                self.qq[q * n + c] = self.qq[(q + 1) * n + c];
            }
        }
        // Remove row and column kept + p of the KKT matrix.
        let old = kept + count;
        let gone = kept + p;
        for r in gone..old - 1 {
            for c in 0..old {
                self.kkt[r * cap + c] = self.kkt[(r + 1) * cap + c];
            }
        }
        for r in 0..old - 1 {
            for c in gone..old - 1 {
                self.kkt[r * cap + c] = self.kkt[r * cap + c + 1];
            }
        }
        // Refactor from the first constraint row on (the task block's factor is unchanged).
        let size = old - 1;
        for i in kept..size {
            for k in 0..=i {
                let mut v = self.kkt[i * cap + k];
                for m in 0..k {
                    v -= self.factor[i * cap + m] * self.factor[k * cap + m];
                }
                if k == i {
                    let d = v.max(1e-300).sqrt();
                    self.factor[i * cap + i] = d;
                    self.inverse_diagonal[i] = 1.0 / d;
                } else {
                    self.factor[i * cap + k] = v * self.inverse_diagonal[k];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::Components;
    use nalgebra::{DMatrix, Matrix6xX};

    /// `copy_row` reads row r of either kind of task matrix from its column-major storage.
    #[test]
    fn a_copied_row_is_the_matrix_row() {
        let value = |r: usize, c: usize| (10 * r + c) as f64;
        let six = TaskMatrix::Six {
            matrix: Matrix6xX::from_fn(13, value),
            rows: Components::ALL,
        };
        let dense = TaskMatrix::Dense(DMatrix::from_fn(8, 13, value));
        let mut out = [0.0; 13];
        for (matrix, height) in [(&six, 6), (&dense, 8)] {
            for r in 0..height {
                copy_row(matrix, r, &mut out);
                for (c, v) in out.iter().enumerate() {
                    assert_eq!(*v, value(r, c), "row {r} column {c}");
                }
            }
        }
    }
}
