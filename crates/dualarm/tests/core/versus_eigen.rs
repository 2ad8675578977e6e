//! Our control step computes the C++/Eigen step's command where the methods agree, so that the
//! side-by-side benchmark (`benches/versus_eigen.rs`) times the same work.
//!
//! The chain of evidence:
//!
//! 1. [`reference`] transcribes the C++ step (its DH recursion, `J_R` assembly, task velocities,
//!    pseudo-inverses and projectors formed as matrices, eq. 16) into dense nalgebra. With the C++
//!    side's own orientation error and smoothstep activation it reproduces the C++ command stored in
//!    `fixtures/eigen_check.txt` to 1e-9 (SVD pseudo-inverses and damped least squares).
//! 2. With this crate's orientation error (`log(R_d·Rᵀ)`) and activation (eq. 15) in the same
//!    transcription, our [`Controller`] gives the same command to 1e-9 over the whole table: the exact
//!    inverse against the SVD pseudo-inverse wherever every Jacobian of the step is well enough
//!    conditioned for the Gram matrix's precision (see `linalg::inverse`), and the damped inverse
//!    with constant damping (λ = 0.01) against damped least squares everywhere.
//! 3. Configured with the C++ side's formulas (`OrientationError::Cross`, `Activation::Cubic`,
//!    `RepulsionTarget::Centre`: [`eigen_job::Formulas::Cpp`]), our [`Controller`] itself gives the
//!    stored C++ command to 1e-9, with no transcription between: the exact inverse against the SVD
//!    where the step's Jacobians are well conditioned, constant damping against DLS everywhere.

// Index loops mirror the C++ code they transcribe.
#![allow(clippy::needless_range_loop)]

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::eigen_job::{self, Formulas, N, NA, NB, TABLE};
use dualarm::controller::{Activation, Controller};
use dualarm::linalg::{HierarchyForm, InverseMethod};
use dualarm::spatial::orientation_error;

/// The C++ DLS damping λ² and the SVD cut-off relative to σ_max.
const LAMBDA_SQ: f64 = 1e-4;
const RCOND: f64 = 1e-10;

#[derive(Clone, Copy, PartialEq)]
enum Pinv {
    Svd,
    Dls,
}

struct RefArm {
    d: Vec<f64>,
    a: Vec<f64>,
    alpha: Vec<f64>,
}

/// The C++ `fk_jac`: standard DH without matrices, `u = c·r0 + s·r1`, `v = c·r1 − s·r0`,
/// `p += a·u + d·r2`, `r1 ← cα·v + sα·r2`, `r2 ← cα·r2 − sα·v`; Jacobian in the base frame.
fn fk_jac(arm: &RefArm, q: &[f64]) -> (Matrix3<f64>, Vector3<f64>, DMatrix<f64>) {
    let n = q.len();
    let (mut r0, mut r1, mut r2) = (Vector3::x(), Vector3::y(), Vector3::z());
    let mut pos = Vector3::zeros();
    let mut z = Vec::with_capacity(n);
    let mut o = Vec::with_capacity(n);
    for i in 0..n {
        z.push(r2);
        o.push(pos);
        let (s, c) = q[i].sin_cos();
        let u = r0 * c + r1 * s;
        let v = r1 * c - r0 * s;
        pos += u * arm.a[i] + r2 * arm.d[i];
        let (ca, sa) = (arm.alpha[i].cos(), arm.alpha[i].sin());
        let n1 = v * ca + r2 * sa;
        let n2 = r2 * ca - v * sa;
        r0 = u;
        r1 = n1;
        r2 = n2;
    }
    let mut j = DMatrix::zeros(6, n);
    for i in 0..n {
        let v = z[i].cross(&(pos - o[i]));
        for k in 0..3 {
            j[(k, i)] = v[k];
            j[(3 + k, i)] = z[i][k];
        }
    }
    (Matrix3::from_columns(&[r0, r1, r2]), pos, j)
}

fn cpp_orientation_error(r: &Matrix3<f64>, rd: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * (r.column(0).cross(&rd.column(0))
        + r.column(1).cross(&rd.column(1))
        + r.column(2).cross(&rd.column(2)))
}

/// The C++ step's constant data.
struct Reference {
    a: RefArm,
    b: RefArm,
    /// `R_{A_b}ᵀ·R_{B_b}`, `R_{A_b}ᵀ·(p_{B_b} − p_{A_b})`.
    m: Matrix3<f64>,
    c: Vector3<f64>,
    r_ad: Matrix3<f64>,
    p_ad: Vector3<f64>,
    r_rd: Matrix3<f64>,
    p_rd: Vector3<f64>,
}

impl Reference {
    fn new() -> Reference {
        let (ja, lb) = (eigen_job::jaco(), eigen_job::lwr4());
        let a = RefArm {
            d: ja.d.to_vec(),
            a: ja.a.to_vec(),
            alpha: ja.alpha.to_vec(),
        };
        let b = RefArm {
            d: lb.d.to_vec(),
            a: lb.a.to_vec(),
            alpha: lb.alpha.to_vec(),
        };
        let (base_a, base_b) = (
            eigen_job::world_from_base_a(),
            eigen_job::world_from_base_b(),
        );
        let m = base_a.rotation.matrix().transpose() * base_b.rotation.matrix();
        let c = base_a.rotation.matrix().transpose()
            * (base_b.translation.vector - base_a.translation.vector);
        let q = eigen_job::configuration(eigen_job::NOMINAL);
        let (r_a, p_a, _) = fk_jac(&a, &q[..NA]);
        let (r_b, p_b, _) = fk_jac(&b, &q[NA..]);
        Reference {
            r_rd: r_a.transpose() * m * r_b,
            p_rd: r_a.transpose() * (m * p_b + c - p_a),
            r_ad: r_a,
            p_ad: p_a,
            a,
            b,
            m,
            c,
        }
    }

    /// The C++ `front` without the task velocities: both arms' kinematics, the relative pose
    /// `(R_R, P_R)` in A's tool frame and `J_R = [ −Ψ·Ω_A·J_A , Ω_B·J_B ]`.
    fn front(&self, q: &[f64]) -> Front {
        let (r_a, p_a, j_a) = fk_jac(&self.a, &q[..NA]);
        let (r_b, p_b, j_b) = fk_jac(&self.b, &q[NA..]);
        let r_at = r_a.transpose();
        let r_ab = r_at * self.m;
        let p_r = r_at * (self.m * p_b + self.c - p_a);
        let mut j_r = DMatrix::zeros(6, N);
        for j in 0..NA {
            let v = r_at * Vector3::new(j_a[(0, j)], j_a[(1, j)], j_a[(2, j)]);
            let w = r_at * Vector3::new(j_a[(3, j)], j_a[(4, j)], j_a[(5, j)]);
            let lin = p_r.cross(&w) - v;
            for k in 0..3 {
                j_r[(k, j)] = lin[k];
                j_r[(3 + k, j)] = -w[k];
            }
        }
        for j in 0..NB {
            let v = r_ab * Vector3::new(j_b[(0, j)], j_b[(1, j)], j_b[(2, j)]);
            let w = r_ab * Vector3::new(j_b[(3, j)], j_b[(4, j)], j_b[(5, j)]);
            for k in 0..3 {
                j_r[(k, NA + j)] = v[k];
                j_r[(3 + k, NA + j)] = w[k];
            }
        }
        Front {
            r_r: r_ab * r_b,
            p_r,
            r_a,
            p_a,
            j_a,
            j_b,
            j_r,
        }
    }

    /// The C++ `step_explicit<SVD>` or `step_explicit<DLS>`: q̇ for configuration `q`.
    fn step(&self, q: &[f64], formulas: Formulas, pinv: Pinv) -> DVector<f64> {
        let f = self.front(q);
        let rotation = nalgebra::Rotation3::from_matrix_unchecked;
        let (o_r, o_a) = match formulas {
            Formulas::Cpp => (
                cpp_orientation_error(&f.r_r, &self.r_rd),
                cpp_orientation_error(&f.r_a, &self.r_ad),
            ),
            Formulas::Paper => (
                orientation_error(&rotation(self.r_rd), &rotation(f.r_r)),
                orientation_error(&rotation(self.r_ad), &rotation(f.r_a)),
            ),
        };
        let (e_rp, e_ap) = (self.p_rd - f.p_r, self.p_ad - f.p_a);
        let v_r = DVector::from_fn(6, |i, _| {
            let e = if i < 3 { e_rp[i] } else { o_r[i - 3] };
            eigen_job::RELATIVE_TWIST[i] + eigen_job::RELATIVE_GAIN * e
        });
        let v_a = DVector::from_fn(6, |i, _| {
            let e = if i < 3 { e_ap[i] } else { o_a[i - 3] };
            eigen_job::MASTER_TWIST[i] + eigen_job::MASTER_GAIN * e
        });
        // H·W·(q_T − q)
        let z = DVector::from_fn(N, |j, _| {
            let (centre, half) = eigen_job::centre_and_half(j);
            match formulas {
                Formulas::Cpp => {
                    let t = (((q[j] - centre).abs() / half - 0.6) * 2.5).clamp(0.0, 1.0);
                    let h = t * t * (3.0 - 2.0 * t);
                    h / (half * half) * (centre - q[j])
                }
                Formulas::Paper => {
                    eigen_job::joint_limit(j)
                        .repulsion(q[j], Activation::Smooth)
                        .velocity
                }
            }
        });
        let pinv_of = |j: &DMatrix<f64>| -> DMatrix<f64> {
            match pinv {
                Pinv::Svd => {
                    let svd = j.clone().svd(true, true);
                    let cut = RCOND * svd.singular_values.max();
                    svd.pseudo_inverse(cut).unwrap()
                }
                Pinv::Dls => {
                    let gram = j * j.transpose() + DMatrix::identity(6, 6) * LAMBDA_SQ;
                    j.transpose() * gram.try_inverse().unwrap()
                }
            }
        };
        let (p_jr, p_ja, p_jb) = (pinv_of(&f.j_r), pinv_of(&f.j_a), pinv_of(&f.j_b));
        let proj_r = DMatrix::identity(N, N) - &p_jr * &f.j_r;
        let proj_a = DMatrix::identity(NA, NA) - &p_ja * &f.j_a;
        let proj_b = DMatrix::identity(NB, NB) - &p_jb * &f.j_b;
        // [J_A 0]⁺·v_A + P_AB·z = [J_A⁺·v_A + P_A·z_A; P_B·z_B]
        let inner_a = &p_ja * &v_a + &proj_a * z.rows(0, NA);
        let inner_b = &proj_b * z.rows(NA, NB);
        let inner = DVector::from_iterator(N, inner_a.iter().chain(inner_b.iter()).copied());
        &p_jr * &v_r + &proj_r * inner
    }

    /// The largest σ_max/σ_min of the step's three Jacobians (J_R, J_A, J_B).
    fn condition(&self, q: &[f64]) -> f64 {
        let f = self.front(q);
        [&f.j_r, &f.j_a, &f.j_b]
            .into_iter()
            .map(|j| {
                let s = j.clone().svd(false, false).singular_values;
                s.max() / s.min()
            })
            .fold(0.0, f64::max)
    }
}

struct Front {
    r_r: Matrix3<f64>,
    p_r: Vector3<f64>,
    r_a: Matrix3<f64>,
    p_a: Vector3<f64>,
    j_a: DMatrix<f64>,
    j_b: DMatrix<f64>,
    j_r: DMatrix<f64>,
}

/// The C++ command stored in the fixture: (variant, configuration, q̇).
fn fixture() -> Vec<(String, usize, Vec<f64>)> {
    let text = include_str!("fixtures/eigen_check.txt");
    text.lines()
        .filter(|l| l.starts_with("CHECK "))
        .map(|l| {
            let mut words = l.split_whitespace().skip(1);
            let variant = words.next().unwrap().to_string();
            let k = words.next().unwrap().parse().unwrap();
            let values: Vec<f64> = words.map(|w| w.parse().unwrap()).collect();
            assert_eq!(values.len(), N, "{l}");
            (variant, k, values)
        })
        .collect()
}

fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let diff = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt();
    let norm = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    diff / norm.max(1.0)
}

#[test]
fn the_transcription_reproduces_the_cpp_command() {
    let reference = Reference::new();
    let rows = fixture();
    assert_eq!(rows.len(), 16);
    for (variant, k, expected) in rows {
        let pinv = if variant == "svd" {
            Pinv::Svd
        } else {
            Pinv::Dls
        };
        let q = eigen_job::configuration(k);
        let ours = reference.step(&q, Formulas::Cpp, pinv);
        let d = relative_difference(ours.as_slice(), &expected);
        assert!(d < 1e-9, "{variant} {k}: {d:e}\n{ours}\n{expected:?}");
    }
}

fn command(controller: &mut Controller, q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; N];
    let status = controller.step(q, &mut out);
    assert_eq!(status.outcome, dualarm::controller::StepOutcome::Ok);
    out
}

/// The largest condition number of the step's Jacobians at which the exact inverse (through the
/// Gram matrix, rank tolerance 1e-6) and the SVD (cut-off 1e-10) are compared: below it both invert
/// every direction, and the Gram matrix, whose precision in the weakest direction is about
/// 1e-16·κ², keeps the command within 1e-9. 1021 of the 1024 configurations qualify; the other
/// three (κ = 1.3e4 to 5.9e4) agree to 1e-8.
const WELL_CONDITIONED: f64 = 1e4;

#[test]
fn our_step_equals_the_cpp_method_where_the_methods_agree() {
    let reference = Reference::new();
    let mut exact = eigen_job::controller(HierarchyForm::Paper, InverseMethod::EXACT);
    let mut dls = eigen_job::controller(
        HierarchyForm::Paper,
        InverseMethod::constant_damping(LAMBDA_SQ.sqrt()),
    );
    let (mut compared, mut worst_exact, mut worst_dls) = (0, 0.0f64, 0.0f64);
    for k in 0..TABLE {
        let q = eigen_job::configuration(k);
        let expected = reference.step(&q, Formulas::Paper, Pinv::Dls);
        let d = relative_difference(&command(&mut dls, &q), expected.as_slice());
        worst_dls = worst_dls.max(d);
        assert!(d < 1e-9, "damped, configuration {k}: {d:e}");
        let ours = command(&mut exact, &q);
        if reference.condition(&q) <= WELL_CONDITIONED {
            let expected = reference.step(&q, Formulas::Paper, Pinv::Svd);
            let d = relative_difference(&ours, expected.as_slice());
            worst_exact = worst_exact.max(d);
            assert!(d < 1e-9, "exact, configuration {k}: {d:e}");
            compared += 1;
        }
    }
    // The exact comparison covers the table but for a few ill-conditioned configurations.
    assert!(compared >= TABLE - 8, "{compared} of {TABLE} compared");
    eprintln!(
        "exact vs SVD: {compared} of {TABLE} configurations, worst {worst_exact:.1e}; \
         constant damping vs DLS: all, worst {worst_dls:.1e}"
    );
}

/// The direct check: our controller with the C++ formulas against the C++ command itself.
#[test]
fn our_step_with_the_cpp_formulas_reproduces_the_cpp_command() {
    let reference = Reference::new();
    let cpp = Formulas::Cpp;
    let mut exact = eigen_job::controller_with(HierarchyForm::Paper, InverseMethod::EXACT, cpp);
    let mut dls = eigen_job::controller_with(
        HierarchyForm::Paper,
        InverseMethod::constant_damping(LAMBDA_SQ.sqrt()),
        cpp,
    );
    let (mut exact_rows, mut dls_rows) = (0, 0);
    let (mut worst_exact, mut worst_dls) = (0.0f64, 0.0f64);
    for (variant, k, expected) in fixture() {
        let q = eigen_job::configuration(k);
        // Joints inside their bands, so that the activation and the target are exercised.
        let banded = (0..N)
            .filter(|&j| {
                eigen_job::joint_limit(j)
                    .repulsion(q[j], Activation::Smooth)
                    .critical
            })
            .count();
        assert!(
            banded >= 4,
            "configuration {k}: {banded} joints in their bands"
        );
        if variant == "svd" {
            if reference.condition(&q) > WELL_CONDITIONED {
                continue;
            }
            let d = relative_difference(&command(&mut exact, &q), &expected);
            assert!(d < 1e-9, "exact vs SVD, configuration {k}: {d:e}");
            worst_exact = worst_exact.max(d);
            exact_rows += 1;
        } else {
            let d = relative_difference(&command(&mut dls, &q), &expected);
            assert!(
                d < 1e-9,
                "constant damping vs DLS, configuration {k}: {d:e}"
            );
            worst_dls = worst_dls.max(d);
            dls_rows += 1;
        }
    }
    assert_eq!(dls_rows, 8);
    assert!(exact_rows >= 7, "{exact_rows} of 8 SVD rows compared");
    eprintln!(
        "C++ formulas against the C++ command: exact vs SVD {exact_rows} of 8, worst \
         {worst_exact:.1e}; constant damping vs DLS 8 of 8, worst {worst_dls:.1e}"
    );
    // The paper's formulas do not give the C++ command: the check above can fail.
    let mut paper = eigen_job::controller(
        HierarchyForm::Paper,
        InverseMethod::constant_damping(LAMBDA_SQ.sqrt()),
    );
    let (_, k, expected) = &fixture()[1];
    let d = relative_difference(
        &command(&mut paper, &eigen_job::configuration(*k)),
        expected,
    );
    assert!(
        d > 1e-3,
        "the paper's formulas give the C++ command ({d:e})"
    );
    eprintln!("the paper's formulas against the C++ command, configuration {k}: {d:.1e}");
}
