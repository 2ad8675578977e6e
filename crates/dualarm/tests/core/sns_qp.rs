//! For a single level, saturation in the null space solves the bounded least-squares problem it
//! stands for, as an interior-point solver (clarabel, a dev-dependency only) solves it:
//!
//! ```text
//! s* = max { s ∈ [0, 1] : ∃ q̇ ∈ [lo, hi], J·q̇ = J·x₀ + s·(v − J·x₀) }          (a linear program)
//! q̇* = argmin { ½‖q̇‖² : q̇ ∈ [lo, hi], J·q̇ = J·x₀ + s*·(v − J·x₀) }             (a quadratic program)
//! ```
//!
//! with `x₀` the point of the box nearest to zero (zero itself when the box holds it; then the
//! equality is `J·q̇ = s·v`), so that a level that fits is the minimum-norm solution. Random
//! tasks (rows 1 to joints − 2, at most 12; joints 3-13), random targets large enough to need
//! scaling, random boxes (some without zero); both forms and both inverses (damped where no damping
//! is due); scale and command to 1e-6. Where no free direction is left (the command is a vertex of
//! the feasible set) the command is checked against its own scale and the task, and the scale
//! against the LP's within 1e-3 from below (near a degenerate vertex the homotopy may stop short of
//! the largest scale, never beyond it).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
    SupportedConeT, ZeroConeT,
};

use dualarm::linalg::{
    Hierarchy, HierarchyForm, InverseMethod, Level, LevelShape, TaskMatrix, VelocityBox,
};
use dualarm::random::Rng;
use dualarm::spatial::Components;

/// A column-major dense matrix (`rows × cols`) as a clarabel CSC matrix, zeros left out.
fn csc(rows: usize, cols: usize, entry: impl Fn(usize, usize) -> f64) -> CscMatrix<f64> {
    let mut colptr = vec![0];
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    for c in 0..cols {
        for r in 0..rows {
            let v = entry(r, c);
            if v != 0.0 {
                rowval.push(r);
                nzval.push(v);
            }
        }
        colptr.push(rowval.len());
    }
    CscMatrix::new(rows, cols, colptr, rowval, nzval)
}

fn solve(
    p: &CscMatrix<f64>,
    q: &[f64],
    a: &CscMatrix<f64>,
    b: &[f64],
    equalities: usize,
    inequalities: usize,
) -> Option<Vec<f64>> {
    // Tight tolerances first; a degenerate problem the interior point cannot finish at 1e-12 gets
    // a second try at 1e-10.
    for tolerance in [1e-12, 1e-10] {
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .tol_gap_abs(tolerance)
            .tol_gap_rel(tolerance)
            .tol_feas(tolerance)
            .max_iter(400)
            .build()
            .unwrap();
        let cones: [SupportedConeT<f64>; 2] =
            [ZeroConeT(equalities), NonnegativeConeT(inequalities)];
        let mut solver = DefaultSolver::new(p, q, a, b, &cones, settings).ok()?;
        solver.solve();
        if matches!(
            solver.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            return Some(solver.solution.x.clone());
        }
    }
    None
}

/// The largest scale and the command there, by the linear program over `(q̇, s)`.
fn largest_scale(
    j: &[Vec<f64>],
    c: &[f64],
    d: &[f64],
    lo: &[f64],
    hi: &[f64],
) -> Option<(f64, Vec<f64>)> {
    let (m, n) = (j.len(), lo.len());
    let vars = n + 1;
    // J·q̇ − s·d = c; q̇ ≤ hi; −q̇ ≤ −lo; s ≤ 1; −s ≤ 0.
    let rows = m + 2 * n + 2;
    let a = csc(rows, vars, |r, col| {
        if r < m {
            if col < n {
                j[r][col]
            } else {
                -d[r]
            }
        } else if r < m + n {
            (col == r - m) as u8 as f64
        } else if r < m + 2 * n {
            -((col == r - m - n) as u8 as f64)
        } else if r == m + 2 * n {
            (col == n) as u8 as f64
        } else {
            -((col == n) as u8 as f64)
        }
    });
    let mut b: Vec<f64> = c.to_vec();
    b.extend_from_slice(hi);
    b.extend(lo.iter().map(|v| -v));
    b.push(1.0);
    b.push(0.0);
    let mut q = vec![0.0; vars];
    q[n] = -1.0;
    let p = csc(vars, vars, |_, _| 0.0);
    solve(&p, &q, &a, &b, m, 2 * n + 2).map(|x| (x[n], x[..n].to_vec()))
}

/// The bounded minimum-norm step at scale s, by the quadratic program.
fn bounded_step(j: &[Vec<f64>], rhs: &[f64], lo: &[f64], hi: &[f64]) -> Option<Vec<f64>> {
    let (m, n) = (j.len(), lo.len());
    let rows = m + 2 * n;
    let a = csc(rows, n, |r, col| {
        if r < m {
            j[r][col]
        } else if r < m + n {
            (col == r - m) as u8 as f64
        } else {
            -((col == r - m - n) as u8 as f64)
        }
    });
    let mut b = rhs.to_vec();
    b.extend_from_slice(hi);
    b.extend(lo.iter().map(|v| -v));
    let p = csc(n, n, |r, c| (r == c) as u8 as f64);
    solve(&p, &vec![0.0; n], &a, &b, m, 2 * n)
}

/// A uniform index in `0..k`.
pub fn below(rng: &mut Rng, k: usize) -> usize {
    ((rng.uniform() * k as f64) as usize).min(k - 1)
}

struct Case {
    j: Vec<Vec<f64>>,
    v: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
}

fn draw(rng: &mut Rng) -> Case {
    let n = [3, 4, 6, 7, 9, 13][below(rng, 6)];
    let m = 1 + below(rng, (n - 2).min(12));
    let j: Vec<Vec<f64>> = (0..m)
        .map(|_| (0..n).map(|_| rng.range(-1.0, 1.0)).collect())
        .collect();
    let size = [0.1, 1.0, 5.0, 30.0][below(rng, 4)];
    let v: Vec<f64> = (0..m).map(|_| size * rng.range(-1.0, 1.0)).collect();
    let mut lo = Vec::new();
    let mut hi = Vec::new();
    for _ in 0..n {
        let (mut a, mut b) = (rng.range(-2.0, 0.3), rng.range(-0.3, 2.0));
        if below(rng, 10) == 0 {
            // A box without zero (a joint to bring back, or an acceleration bound).
            let c = rng.range(0.2, 1.0) * if below(rng, 2) == 0 { 1.0 } else { -1.0 };
            a = c - 0.1;
            b = c + 0.1;
        }
        if a > b {
            std::mem::swap(&mut a, &mut b);
        }
        lo.push(a);
        hi.push(b + 1e-3);
    }
    Case { j, v, lo, hi }
}

#[test]
fn a_single_bounded_level_is_the_bounded_least_squares_solution() {
    let mut rng = Rng::new(0x5e5_1e7e1);
    let (mut compared, mut scaled, mut saturated_met, mut held_seen) = (0, 0, 0, 0);
    let mut held_off = 0.0f64;
    let (mut degenerate, mut vertices, mut short, mut at_vertex, mut shortfall) =
        (0, 0, 0, 0, 0.0f64);
    for trial in 0..3000 {
        let case = draw(&mut rng);
        let (m, n) = (case.j.len(), case.lo.len());
        let form = if trial % 2 == 0 {
            HierarchyForm::Paper
        } else {
            HierarchyForm::Exact
        };
        let method = if trial % 4 < 2 {
            InverseMethod::EXACT
        } else {
            InverseMethod::DAMPED
        };
        let shape = LevelShape::for_rows(m);
        let mut matrix = TaskMatrix::zeros(shape, n);
        if let TaskMatrix::Six { rows, .. } = &mut matrix {
            *rows = Components::first(m);
        }
        let mut desired = vec![0.0; matrix.height()];
        for (r, row) in case.j.iter().enumerate() {
            for (c, value) in row.iter().enumerate() {
                matrix.set(r, c, *value);
            }
            desired[r] = case.v[r];
        }
        let mut hierarchy = Hierarchy::new(n, &[shape], form, method);
        let levels = [Level {
            jacobian: &matrix,
            desired: &desired,
            joint_velocity: None,
        }];
        let bounds = VelocityBox {
            lower: &case.lo,
            upper: &case.hi,
        };
        let mut out = vec![0.0; n];
        hierarchy
            .solve_bounded(&levels, None, &bounds, &mut out)
            .unwrap();
        let report = hierarchy.reports()[0];
        if report.inverse.damping > 0.0 {
            continue; // damped: not the same problem
        }
        assert!(bounds.contains(&out), "trial {trial}: outside the box");
        // The joints it reports holding are as many as its count, each once, each at an edge of
        // the box in the command.
        let held = hierarchy.saturated_joints(0);
        assert_eq!(held.len(), report.saturated as usize, "trial {trial}");
        for (p, &j) in held.iter().enumerate() {
            // The KKT solve puts a held joint at its edge up to its rounding (seen: up to 1.4e-8
            // of 3 000 problems, 2026-12-15).
            let tolerance = 1e-7 * (1.0 + out[j].abs());
            let off = (out[j] - case.lo[j]).abs().min((out[j] - case.hi[j]).abs());
            held_off = held_off.max(off);
            assert!(
                (out[j] - case.lo[j]).abs() <= tolerance
                    || (out[j] - case.hi[j]).abs() <= tolerance,
                "trial {trial}: joint {j} reported held but at {} in [{}, {}]",
                out[j],
                case.lo[j],
                case.hi[j]
            );
            assert!(!held[..p].contains(&j), "trial {trial}: joint {j} twice");
        }
        held_seen += held.len();
        let x0: Vec<f64> = (0..n)
            .map(|i| 0.0f64.max(case.lo[i]).min(case.hi[i]))
            .collect();
        let jx0: Vec<f64> = (0..m)
            .map(|r| (0..n).map(|c| case.j[r][c] * x0[c]).sum())
            .collect();
        let d: Vec<f64> = (0..m).map(|r| case.v[r] - jx0[r]).collect();
        let Some((s_lp, x_lp)) = largest_scale(&case.j, &jx0, &d, &case.lo, &case.hi) else {
            panic!("trial {trial}: the LP failed");
        };
        let vertex = report.saturated as usize + m >= n;
        let residual = (0..m).fold(0.0f64, |e, r| {
            let jx: f64 = (0..n).map(|c| case.j[r][c] * out[c]).sum();
            e.max((jx - jx0[r] - report.scale * d[r]).abs())
        });
        let target_size = d.iter().fold(1.0f64, |e, v| e.max(v.abs()));
        assert!(
            residual < 1e-6 * target_size,
            "trial {trial}: the task is off its scaled target by {residual}"
        );
        scaled += (report.scale < 1.0) as usize;
        saturated_met += (report.scale == 1.0 && report.saturated > 0) as usize;
        if vertex {
            // No free direction is left: the command is a vertex of the feasible set, fixed by the
            // scale and the task (checked). At the largest scale it is the LP's own solution.
            // Near a degenerate vertex the last rows are nearly dependent, and the homotopy may
            // stop short of the largest scale (never beyond it).
            assert!(
                report.scale <= s_lp + 1e-6 && report.scale >= s_lp - 1e-3,
                "trial {trial} (vertex): scale {} against {s_lp}",
                report.scale
            );
            vertices += 1;
            if (report.scale - s_lp).abs() >= 1e-6 {
                short += 1;
                shortfall = shortfall.max(s_lp - report.scale);
            } else if report.scale < 1.0 {
                let error = out
                    .iter()
                    .zip(&x_lp)
                    .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
                let size = x_lp.iter().fold(1.0f64, |e, v| e.max(v.abs()));
                assert!(
                    error < 1e-6 * size,
                    "trial {trial} (vertex): {out:?} against the LP's {x_lp:?}"
                );
                at_vertex += 1;
            }
            continue;
        }
        assert!(
            (report.scale - s_lp).abs() < 1e-6,
            "trial {trial} (n {n}, m {m}): scale {} against {s_lp}",
            report.scale
        );
        // The QP at the solver's scale (or the LP's, a hair lower, if that one is infeasible).
        let mut reference = None;
        let lower = report.scale.min(s_lp);
        for s in [
            report.scale,
            report.scale * (1.0 - 1e-10),
            lower,
            lower * (1.0 - 1e-8),
        ] {
            let rhs: Vec<f64> = (0..m).map(|r| jx0[r] + s * d[r]).collect();
            reference = bounded_step(&case.j, &rhs, &case.lo, &case.hi);
            if reference.is_some() {
                break;
            }
        }
        let Some(reference) = reference else {
            // A feasible set without interior (the scale at its very limit): the interior point
            // does not converge. The scale was checked against the LP above.
            degenerate += 1;
            continue;
        };
        let error = out
            .iter()
            .zip(&reference)
            .fold(0.0f64, |e, (a, b)| e.max((a - b).abs()));
        let size = reference.iter().fold(1.0f64, |e, v| e.max(v.abs()));
        assert!(
            error < 1e-6 * size,
            "trial {trial} ({form:?}, {method:?}, n {n}, m {m}, scale {}, saturated {}): \
             {out:?} against {reference:?}",
            report.scale,
            report.saturated
        );
        compared += 1;
    }
    eprintln!(
        "compared {compared}, scaled {scaled}, met with saturation {saturated_met}; vertices \
         {vertices} ({at_vertex} compared with the LP's, {short} short of the largest scale, by up to \
         {shortfall:e}); without interior {degenerate}; {held_seen} held joints, at their edge \
         within {held_off:e}"
    );
    // The draws cover the cases that matter: scaled levels, and levels met with saturated joints.
    assert!(compared >= 800, "{compared} compared");
    assert!(held_seen >= 1000, "{held_seen} held joints seen");
    assert!(at_vertex >= 1000, "{at_vertex} compared at vertices");
    assert!(
        short * 100 <= vertices,
        "{short} of {vertices} vertices short"
    );
    assert!(scaled >= 300, "{scaled} scaled");
    assert!(saturated_met >= 300, "{saturated_met} met with saturation");
    assert!(degenerate <= 10, "{degenerate} without interior");
}

/// A level of `rows` (over `n` joints) as a six-row or a dense task matrix.
fn task_matrix(rows: &[Vec<f64>], n: usize, dense: bool) -> TaskMatrix {
    let m = rows.len();
    let shape = if dense {
        LevelShape::Dense { rows: m }
    } else {
        LevelShape::Six
    };
    let mut matrix = TaskMatrix::zeros(shape, n);
    if let TaskMatrix::Six { rows, .. } = &mut matrix {
        *rows = Components::first(m);
    }
    for (r, row) in rows.iter().enumerate() {
        for (c, value) in row.iter().enumerate() {
            matrix.set(r, c, *value);
        }
    }
    matrix
}

/// A six-row level's bounded solve borrows the factor of the level's own inverse (its kept rows in
/// its pivot order); a dense level is factored by the bounded solver itself. Both give the same
/// command, in both forms, with both inverses, with one or two levels, and with dependent rows
/// (the exact inverse keeps fewer rows than it is given).
#[test]
fn a_lent_factor_gives_the_command_of_a_factor_of_its_own() {
    let mut rng = Rng::new(0x1e47_fac7);
    let mut compared = 0;
    let mut dependent = 0;
    for trial in 0..3000 {
        let case = draw(&mut rng);
        let n = case.lo.len();
        let m = case.j.len().min(6);
        let mut first: Vec<Vec<f64>> = case.j[..m].to_vec();
        if m >= 2 && below(&mut rng, 3) == 0 {
            // A dependent row: the sum of two others.
            let sum: Vec<f64> = (0..n).map(|c| first[0][c] + first[1][c]).collect();
            first[m - 1] = sum;
            dependent += 1;
        }
        let two = below(&mut rng, 2) == 0 && n > m + 1;
        let second: Vec<Vec<f64>> = (0..1 + below(&mut rng, 3))
            .map(|_| (0..n).map(|_| rng.range(-1.0, 1.0)).collect())
            .collect();
        let form = [HierarchyForm::Paper, HierarchyForm::Exact][trial % 2];
        let method = [InverseMethod::EXACT, InverseMethod::DAMPED][(trial / 2) % 2];
        let desired_first: Vec<f64> = case.v[..m].to_vec();
        let desired_second: Vec<f64> = (0..second.len()).map(|_| rng.range(-2.0, 2.0)).collect();
        let bounds = VelocityBox {
            lower: &case.lo,
            upper: &case.hi,
        };
        let mut results = Vec::new();
        for dense in [false, true] {
            let a = task_matrix(&first, n, dense);
            let b = task_matrix(&second, n, dense);
            // A six-row level takes six desired values (the unselected ones unused).
            let padded = |v: &[f64], height: usize| {
                let mut out = v.to_vec();
                out.resize(height, 0.0);
                out
            };
            let (va, vb) = (
                padded(&desired_first, a.height()),
                padded(&desired_second, b.height()),
            );
            let mut levels = vec![Level {
                jacobian: &a,
                desired: &va,
                joint_velocity: None,
            }];
            if two {
                levels.push(Level {
                    jacobian: &b,
                    desired: &vb,
                    joint_velocity: None,
                });
            }
            let shapes: Vec<LevelShape> = levels
                .iter()
                .map(|l| match l.jacobian {
                    TaskMatrix::Six { .. } => LevelShape::Six,
                    TaskMatrix::Dense(d) => LevelShape::Dense { rows: d.nrows() },
                })
                .collect();
            let mut hierarchy = Hierarchy::new(n, &shapes, form, method);
            let mut out = vec![0.0; n];
            hierarchy
                .solve_bounded(&levels, None, &bounds, &mut out)
                .unwrap();
            let reports: Vec<_> = hierarchy.reports()[..levels.len()].to_vec();
            results.push((out, reports));
        }
        let ((six, six_reports), (dense, dense_reports)) = (&results[0], &results[1]);
        // The two inverses may damp differently; compare where they chose the same damping. At a
        // vertex (no free direction left) the homotopy may stop short of the largest scale
        // (docs/controller.md): not compared either.
        let vertex =
            |r: &dualarm::linalg::LevelReport| r.saturated as usize + r.inverse.rank as usize >= n;
        if six_reports.iter().zip(dense_reports).any(|(a, b)| {
            (a.inverse.damping - b.inverse.damping).abs() > 1e-12 || vertex(a) || vertex(b)
        }) {
            continue;
        }
        let size = six.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for (c, (a, b)) in six.iter().zip(dense).enumerate() {
            assert!(
                (a - b).abs() <= 1e-6 * size,
                "trial {trial}, joint {c}: {a} (lent factor) against {b} (own factor)"
            );
        }
        for (a, b) in six_reports.iter().zip(dense_reports) {
            assert!(
                (a.scale - b.scale).abs() <= 1e-6,
                "trial {trial}: scale {} against {}",
                a.scale,
                b.scale
            );
        }
        compared += 1;
    }
    assert!(
        compared > 1000 && dependent > 500,
        "{compared} compared, {dependent} dependent"
    );
}

/// What a level of a multi-level stack reports holding is its own solution's: on random two- and
/// three-level stacks (both forms, the exact inverse), each level's held joints and limiting joint
/// are those of the same stack cut below it, and at their edge in that stack's command (the
/// command after the level). A level below may move a held joint back inside the box, within the
/// level's null space: how often is printed, not asserted (2026-12-15: about 3 % of the held
/// joints of a level above the last).
#[test]
fn a_levels_held_and_limiting_joints_are_those_of_its_own_solution() {
    let mut rng = Rng::new(0x4e1d_0b5e);
    let (mut compared, mut held_seen, mut limiting_seen, mut moved_back) = (0, 0, 0, 0);
    for trial in 0..2000 {
        let n = 4 + below(&mut rng, 6);
        let count = 2 + trial % 2;
        let form = if trial % 4 < 2 {
            HierarchyForm::Paper
        } else {
            HierarchyForm::Exact
        };
        let mut matrices = Vec::new();
        let mut desired = Vec::new();
        for _ in 0..count {
            let m = 1 + below(&mut rng, 2);
            let rows: Vec<Vec<f64>> = (0..m)
                .map(|_| (0..n).map(|_| rng.range(-1.0, 1.0)).collect())
                .collect();
            let matrix = task_matrix(&rows, n, false);
            let mut d = vec![0.0; matrix.height()];
            for v in d.iter_mut().take(m) {
                *v = rng.range(-3.0, 3.0);
            }
            matrices.push(matrix);
            desired.push(d);
        }
        let shapes: Vec<LevelShape> = matrices.iter().map(TaskMatrix::shape).collect();
        let levels: Vec<Level> = matrices
            .iter()
            .zip(&desired)
            .map(|(m, d)| Level {
                jacobian: m,
                desired: d,
                joint_velocity: None,
            })
            .collect();
        let lo: Vec<f64> = (0..n).map(|_| -rng.range(0.2, 1.0)).collect();
        let hi: Vec<f64> = (0..n).map(|_| rng.range(0.2, 1.0)).collect();
        let bounds = VelocityBox {
            lower: &lo,
            upper: &hi,
        };
        let at_edge = |x: &[f64], j: usize| {
            let t = 1e-7 * (1.0 + x[j].abs());
            (x[j] - lo[j]).abs() <= t || (x[j] - hi[j]).abs() <= t
        };
        let mut full = Hierarchy::new(n, &shapes, form, InverseMethod::EXACT);
        let mut out = vec![0.0; n];
        full.solve_bounded(&levels, None, &bounds, &mut out)
            .unwrap();
        for k in 0..count {
            let report = full.reports()[k];
            let held = full.saturated_joints(k);
            assert_eq!(held.len(), report.saturated as usize, "trial {trial}");
            if held.is_empty() && report.limiting_joint.is_none() {
                continue;
            }
            // The stack cut below level k: the same solve from the top, so the same level k when
            // SNS runs in it too (its command without bounds may fit where the whole one did not).
            let mut cut = Hierarchy::new(n, &shapes[..=k], form, InverseMethod::EXACT);
            let mut after = vec![0.0; n];
            let solve = cut
                .solve_bounded(&levels[..=k], None, &bounds, &mut after)
                .unwrap();
            if !solve.active {
                continue;
            }
            compared += 1;
            let what =
                format!("trial {trial} ({form:?}) level {k} of {count}: {report:?} {held:?}");
            assert_eq!(cut.saturated_joints(k), held, "{what}");
            assert_eq!(
                cut.reports()[k].limiting_joint,
                report.limiting_joint,
                "{what}"
            );
            for &j in held {
                assert!(
                    at_edge(&after, j),
                    "{what}: joint {j} at {} after the level",
                    after[j]
                );
                held_seen += 1;
                moved_back += !at_edge(&out, j) as usize;
            }
            if let Some(j) = report.limiting_joint {
                assert!(report.scale < 1.0, "{what}");
                assert!(
                    at_edge(&after, j.into()),
                    "{what}: limiting joint {j} off its edge"
                );
                limiting_seen += 1;
            }
        }
    }
    eprintln!(
        "{compared} levels compared with their cut stack: {held_seen} held joints ({moved_back} \
         moved back inside by a level below), {limiting_seen} limiting joints"
    );
    assert!(compared >= 1000 && held_seen >= 1000 && limiting_seen >= 500);
}

/// A level that the level above leaves no room (level 1, `q̇₀ + q̇₁ = 3` in [−1, 1]², ends at the
/// corner (1, 1)) is stopped at scale 0 by a joint that the level above put at its edge: that joint
/// is its limiting joint, and it holds none.
#[test]
fn a_level_left_no_room_names_the_joint_already_at_its_edge() {
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        let first = task_matrix(&[vec![1.0, 1.0]], 2, false);
        let second = task_matrix(&[vec![1.0, -1.0]], 2, false);
        let mut d1 = vec![0.0; first.height()];
        d1[0] = 3.0;
        let mut d2 = vec![0.0; second.height()];
        d2[0] = 1.0;
        let mut h = Hierarchy::new(
            2,
            &[first.shape(), second.shape()],
            form,
            InverseMethod::EXACT,
        );
        let levels = [
            Level {
                jacobian: &first,
                desired: &d1,
                joint_velocity: None,
            },
            Level {
                jacobian: &second,
                desired: &d2,
                joint_velocity: None,
            },
        ];
        let bounds = VelocityBox {
            lower: &[-1.0, -1.0],
            upper: &[1.0, 1.0],
        };
        let mut out = [0.0; 2];
        h.solve_bounded(&levels, None, &bounds, &mut out).unwrap();
        assert!(
            (out[0] - 1.0).abs() < 1e-12 && (out[1] - 1.0).abs() < 1e-12,
            "{out:?}"
        );
        let report = h.reports()[1];
        assert_eq!((report.scale, report.saturated), (0.0, 0), "{form:?}");
        let j = usize::from(report.limiting_joint.expect("a limiting joint"));
        assert!((out[j] - 1.0).abs() < 1e-12, "{form:?}: joint {j}");
    }
}
