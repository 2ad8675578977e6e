//! The strict hierarchy's defining properties: the top task is met exactly whatever the lower levels
//! ask; in the exact form a feasible level 2 is met too; the paper's form misses it by a measured
//! amount; lower levels never disturb higher ones. On random tasks and through the controller.

use crate::pair;

use dualarm::controller::{ArmSet, JointLimit, PriorityMode};
use dualarm::linalg::{Hierarchy, HierarchyForm, InverseMethod, Level, LevelShape, TaskMatrix};
use dualarm::random::Rng;
use dualarm::spatial::{Components, Pose, Twist};
use nalgebra::{DMatrix, Matrix6xX, Translation3, UnitQuaternion, Vector3, Vector6};
use pair::{experiment, perturb, EXPERIMENT_Q_A, EXPERIMENT_Q_B};

fn random_matrix(n: usize, rng: &mut Rng) -> Matrix6xX<f64> {
    Matrix6xX::from_fn(n, |_, _| rng.range(-1.0, 1.0))
}

fn random_vector(rng: &mut Rng) -> Vector6<f64> {
    Vector6::from_fn(|_, _| rng.range(-1.0, 1.0))
}

fn six(j: &Matrix6xX<f64>, rows: Components) -> TaskMatrix {
    TaskMatrix::Six {
        matrix: j.clone(),
        rows,
    }
}

const TWO: [LevelShape; 2] = [LevelShape::Six, LevelShape::Six];

/// Levels 1 and 2 of a test: (Jacobian, desired velocity) each, and level 2's joint velocity.
fn two_levels<'a>(
    first: (&'a TaskMatrix, &'a Vector6<f64>),
    second: (&'a TaskMatrix, &'a Vector6<f64>),
    joint_velocity: Option<&'a [f64]>,
) -> [Level<'a>; 2] {
    [
        Level {
            jacobian: first.0,
            desired: first.1.as_slice(),
            joint_velocity: None,
        },
        Level {
            jacobian: second.0,
            desired: second.1.as_slice(),
            joint_velocity,
        },
    ]
}

fn residual(j: &Matrix6xX<f64>, rows: Components, q: &[f64], v: &Vector6<f64>) -> f64 {
    let mut e = 0.0f64;
    for r in 0..6 {
        if rows.contains_row(r) {
            let a: f64 = (0..j.ncols()).map(|c| j[(r, c)] * q[c]).sum();
            e = e.max((a - v[r]).abs());
        }
    }
    e
}

#[test]
fn top_level_is_met_exactly_in_both_forms_whatever_lower_levels_ask() {
    let mut rng = Rng::new(11);
    let mut checked = 0;
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        for method in [InverseMethod::EXACT, InverseMethod::DAMPED] {
            for _ in 0..200 {
                let n = 13;
                let j1 = random_matrix(n, &mut rng);
                let j2 = random_matrix(n, &mut rng);
                let (v1, v2) = (random_vector(&mut rng), random_vector(&mut rng) * 50.0);
                let u2: Vec<f64> = (0..n).map(|_| rng.range(-30.0, 30.0)).collect();
                let bottom: Vec<f64> = (0..n).map(|_| rng.range(-30.0, 30.0)).collect();
                let mut h = Hierarchy::new(n, &TWO, form, method);
                let mut q = vec![0.0; n];
                let (t1, t2) = (six(&j1, Components::ALL), six(&j2, Components::PLANAR));
                let levels = two_levels((&t1, &v1), (&t2, &v2), Some(&u2[..]));
                h.solve(&levels, Some(&bottom), &mut q).unwrap();
                h.evaluate(&levels, &q);
                if h.reports()[0].inverse.damping > 0.0 {
                    continue; // damped near a singularity: level 1 met in the least-squares sense only
                }
                let e = residual(&j1, Components::ALL, &q, &v1);
                assert!(e < 1e-9, "{form:?} {method:?}: level 1 residual {e}");
                assert!(h.reports()[0].met);
                checked += 1;
            }
        }
    }
    assert!(checked > 700, "only {checked} of 800 cases were undamped");
}

#[test]
fn exact_form_meets_a_feasible_level_two_and_the_paper_form_does_not() {
    let mut rng = Rng::new(12);
    let mut paper_worst = 0.0f64;
    for _ in 0..100 {
        // 6 + 6 rows in 13 joints: level 2 is feasible in the null space of level 1.
        let n = 13;
        let j1 = random_matrix(n, &mut rng);
        let j2 = random_matrix(n, &mut rng);
        let (v1, v2) = (random_vector(&mut rng), random_vector(&mut rng));
        let solve = |form| {
            let mut h = Hierarchy::new(n, &TWO, form, InverseMethod::EXACT);
            let mut q = vec![0.0; n];
            let (t1, t2) = (six(&j1, Components::ALL), six(&j2, Components::ALL));
            let levels = two_levels((&t1, &v1), (&t2, &v2), None);
            h.solve(&levels, None, &mut q).unwrap();
            h.evaluate(&levels, &q);
            (q, h.reports()[1])
        };
        let (q_exact, report) = solve(HierarchyForm::Exact);
        assert_eq!(report.inverse.rank, 6);
        let e = residual(&j2, Components::ALL, &q_exact, &v2);
        assert!(e < 1e-8, "exact form level 2 residual {e}");
        assert!(report.met);
        let (q_paper, _) = solve(HierarchyForm::Paper);
        paper_worst = paper_worst.max(residual(&j2, Components::ALL, &q_paper, &v2));
    }
    // The paper's form (J₂⁺ projected by P₁) ignores the coupling between the levels: on random
    // tasks it misses level 2 by a large fraction of ‖v₂‖ (about 1).
    println!("paper form: largest level-2 residual on random tasks: {paper_worst:.3}");
    assert!(
        paper_worst > 0.1,
        "the paper form was expected to miss level 2: {paper_worst}"
    );
}

#[test]
fn bottom_term_never_disturbs_the_levels_above_in_the_exact_form() {
    let mut rng = Rng::new(13);
    for _ in 0..100 {
        let n = 13;
        let j1 = random_matrix(n, &mut rng);
        let j2 = random_matrix(n, &mut rng);
        let (v1, v2) = (random_vector(&mut rng), random_vector(&mut rng));
        let run = |bottom: &[f64]| {
            let mut h = Hierarchy::new(n, &TWO, HierarchyForm::Exact, InverseMethod::EXACT);
            let mut q = vec![0.0; n];
            let (t1, t2) = (six(&j1, Components::ALL), six(&j2, Components::ALL));
            let levels = two_levels((&t1, &v1), (&t2, &v2), None);
            h.solve(&levels, Some(bottom), &mut q).unwrap();
            q
        };
        let zero = vec![0.0; n];
        let big: Vec<f64> = (0..n).map(|_| rng.range(-100.0, 100.0)).collect();
        let (q0, q1) = (run(&zero), run(&big));
        for (j, rows) in [(&j1, Components::ALL), (&j2, Components::ALL)] {
            let dq: Vec<f64> = q0.iter().zip(&q1).map(|(a, b)| b - a).collect();
            let e = residual(j, rows, &dq, &Vector6::zeros());
            assert!(e < 1e-8, "the bottom term moved a higher task by {e}");
        }
    }
}

fn random_targets(rng: &mut Rng, data: &dualarm::kinematics::DualArmData) -> [(Pose, Twist); 2] {
    let offset =
        |rng: &mut Rng, s: f64| Vector3::new(rng.range(-s, s), rng.range(-s, s), rng.range(-s, s));
    let perturb_pose = |rng: &mut Rng, p: &Pose| {
        let rot = UnitQuaternion::from_scaled_axis(offset(rng, 0.1)).to_rotation_matrix();
        Pose::from_parts(
            Translation3::from(p.translation.vector + offset(rng, 0.02)),
            rot * p.rotation,
        )
    };
    [
        (
            perturb_pose(rng, data.a_tool_from_b_tool()),
            random_vector(rng) * 0.1,
        ),
        (
            perturb_pose(rng, data.world_from_a_tool()),
            random_vector(rng) * 0.1,
        ),
    ]
}

#[test]
fn controller_meets_the_relative_task_whatever_the_lower_levels_ask() {
    let arms = experiment();
    let mut rng = Rng::new(14);
    let mut checked = 0;
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        for method in [InverseMethod::EXACT, InverseMethod::DAMPED] {
            for promotion in [ArmSet::EMPTY, ArmSet::of(&[0]), ArmSet::of(&[0, 1])] {
                let mut config = pair::config(&arms, false);
                config.hierarchy = form;
                config.inverse = method;
                config.priority = PriorityMode::Explicit(promotion);
                config.max_joint_speed = 1e6;
                // Limits tight around the start so that repulsion is active on many joints.
                let limit = |q: f64| Some(JointLimit::symmetric_band(q - 0.3, q + 0.3, 0.29, 50.0));
                config.joint_limits = EXPERIMENT_Q_A
                    .iter()
                    .chain(&EXPERIMENT_Q_B)
                    .map(|&q| limit(q))
                    .collect();
                let mut c = pair::cooperative(&arms, &config, &EXPERIMENT_Q_A, &EXPERIMENT_Q_B);
                for _ in 0..30 {
                    let q_a = perturb(&EXPERIMENT_Q_A, 0.25, &mut rng);
                    let q_b = perturb(&EXPERIMENT_Q_B, 0.25, &mut rng);
                    let data = pair::kinematics(&arms, &q_a, &q_b);
                    let [relative, master] = random_targets(&mut rng, &data);
                    c.controller
                        .set_pose_target(c.relative, &relative.0, &relative.1)
                        .unwrap();
                    c.controller
                        .set_pose_target(c.master, &master.0, &master.1)
                        .unwrap();
                    let mut qdot = vec![0.0; 13];
                    let status = c.controller.step(&pair::stacked(&q_a, &q_b), &mut qdot);
                    assert!(status.critical_joints > 0);
                    if status.levels[0].inverse.damping > 0.0 {
                        continue;
                    }
                    // J_R·q̇ = ẋ_Rd + K_R·e_R
                    let e =
                        Vector6::from_column_slice(c.controller.task_error(c.relative).unwrap());
                    let v1 = relative.1 + e * 10.0;
                    let res = residual(
                        data.relative_jacobian_in_a_tool(),
                        Components::ALL,
                        &qdot,
                        &v1,
                    );
                    assert!(
                        res < 1e-9,
                        "{form:?} {method:?} {promotion:?}: residual {res}"
                    );
                    assert!(status.levels[0].met);
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 300, "only {checked} of 360 steps were undamped");
}

#[test]
fn project_below_lands_in_the_null_space_of_the_levels_above() {
    let mut rng = Rng::new(15);
    let n = 13;
    let j1 = random_matrix(n, &mut rng);
    let j2 = random_matrix(n, &mut rng);
    let (v1, v2) = (random_vector(&mut rng), random_vector(&mut rng));
    let (t1, t2) = (six(&j1, Components::ALL), six(&j2, Components::PLANAR));
    let levels = two_levels((&t1, &v1), (&t2, &v2), None);
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        let mut h = Hierarchy::new(n, &TWO, form, InverseMethod::EXACT);
        let mut q = vec![0.0; n];
        h.solve(&levels, None, &mut q).unwrap();
        let x: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
        // Below level 1, in both forms: J₁·x' = 0.
        let mut below_one = x.clone();
        h.project_below(&levels, 1, &mut below_one);
        assert!(residual(&j1, Components::ALL, &below_one, &Vector6::zeros()) < 1e-10);
        // Below level 2 in the exact form: both J₁·x' = 0 and J₂·x' = 0.
        let mut below_two = x.clone();
        h.project_below(&levels, 2, &mut below_two);
        assert!(
            residual(&j1, Components::ALL, &below_two, &Vector6::zeros()) < 1e-10,
            "{form:?}"
        );
        if form == HierarchyForm::Exact {
            assert!(residual(&j2, Components::PLANAR, &below_two, &Vector6::zeros()) < 1e-10);
        }
        assert!(
            below_two.iter().zip(&x).any(|(a, b)| (a - b).abs() > 1e-3),
            "nothing was projected"
        );
    }
}

fn dense_residual(j: &DMatrix<f64>, q: &[f64], v: &[f64]) -> f64 {
    let jq = j * nalgebra::DVector::from_column_slice(q);
    (0..j.nrows()).fold(0.0f64, |m, r| m.max((jq[r] - v[r]).abs()))
}

/// Levels of many rows (stacked tasks, posture): in the exact form each feasible level is met and a
/// change of a lower level never moves a higher one; in both forms level 1 is met.
#[test]
fn tall_levels_are_met_and_never_disturbed_by_lower_ones() {
    let mut rng = Rng::new(16);
    let n = 28;
    let heights = [12, 9, 6];
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        for method in [InverseMethod::EXACT, InverseMethod::DAMPED] {
            for _ in 0..20 {
                let js: Vec<DMatrix<f64>> = heights
                    .iter()
                    .map(|&r| DMatrix::from_fn(r, n, |_, _| rng.range(-1.0, 1.0)))
                    .collect();
                let vs: Vec<Vec<f64>> = heights
                    .iter()
                    .map(|&r| (0..r).map(|_| rng.range(-1.0, 1.0)).collect())
                    .collect();
                let matrices: Vec<TaskMatrix> =
                    js.iter().map(|j| TaskMatrix::Dense(j.clone())).collect();
                let shapes: Vec<LevelShape> = matrices.iter().map(TaskMatrix::shape).collect();
                let solve = |last: &[f64]| {
                    let levels: Vec<Level<'_>> = matrices
                        .iter()
                        .zip(&vs)
                        .enumerate()
                        .map(|(i, (m, v))| Level {
                            jacobian: m,
                            desired: if i == 2 { last } else { v },
                            joint_velocity: None,
                        })
                        .collect();
                    let mut h = Hierarchy::new(n, &shapes, form, method);
                    let mut q = vec![0.0; n];
                    h.solve(&levels, None, &mut q).unwrap();
                    h.evaluate(&levels, &q);
                    (q, h.reports().to_vec())
                };
                let (q, reports) = solve(&vs[2]);
                if reports.iter().any(|r| r.inverse.damping > 0.0) {
                    continue;
                }
                assert!(
                    dense_residual(&js[0], &q, &vs[0]) < 1e-8,
                    "{form:?} {method:?}"
                );
                assert!(reports[0].met);
                if form == HierarchyForm::Exact {
                    for k in 0..3 {
                        let e = dense_residual(&js[k], &q, &vs[k]);
                        assert!(e < 1e-7, "{method:?}: level {k} residual {e}");
                        assert!(reports[k].met);
                    }
                    // Another wish at level 3 moves neither level 1 nor level 2.
                    let other: Vec<f64> = (0..6).map(|_| rng.range(-50.0, 50.0)).collect();
                    let (q2, _) = solve(&other);
                    let dq: Vec<f64> = q.iter().zip(&q2).map(|(a, b)| b - a).collect();
                    for k in 0..2 {
                        let e = dense_residual(&js[k], &dq, &vec![0.0; heights[k]]);
                        assert!(e < 1e-7, "{method:?}: level {k} moved by {e}");
                    }
                }
            }
        }
    }
}

/// A level of at most six rows gives the same command whether it is held in the six-row layout
/// (fixed-size kernels) or as a dense matrix.
#[test]
fn six_row_and_dense_levels_give_the_same_command() {
    let mut rng = Rng::new(17);
    let n = 13;
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        for method in [InverseMethod::EXACT, InverseMethod::DAMPED] {
            let j1 = random_matrix(n, &mut rng);
            let j2 = random_matrix(n, &mut rng);
            let (v1, v2) = (random_vector(&mut rng), random_vector(&mut rng));
            let u: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
            let (s1, s2) = (six(&j1, Components::ALL), six(&j2, Components::ALL));
            let dense =
                |j: &Matrix6xX<f64>| TaskMatrix::Dense(DMatrix::from_fn(6, n, |r, c| j[(r, c)]));
            let (d1, d2) = (dense(&j1), dense(&j2));
            let run = |a: &TaskMatrix, b: &TaskMatrix| {
                let levels = two_levels((a, &v1), (b, &v2), Some(&u[..]));
                let mut h = Hierarchy::new(n, &[a.shape(), b.shape()], form, method);
                let mut q = vec![0.0; n];
                h.solve(&levels, Some(&u), &mut q).unwrap();
                q
            };
            let (q_six, q_dense) = (run(&s1, &s2), run(&d1, &d2));
            for c in 0..n {
                assert!(
                    (q_six[c] - q_dense[c]).abs() < 1e-9 * (1.0 + q_six[c].abs()),
                    "{form:?} {method:?}: {} vs {}",
                    q_six[c],
                    q_dense[c]
                );
            }
        }
    }
}

#[test]
fn levels_that_do_not_fit_are_an_error_and_a_zero_command() {
    let n = 5;
    let mut h = Hierarchy::new(n, &TWO, HierarchyForm::Paper, InverseMethod::DAMPED);
    let wide = six(&Matrix6xX::from_element(n + 1, 1.0), Components::ALL);
    let v = Vector6::repeat(1.0);
    let levels = [Level {
        jacobian: &wide,
        desired: v.as_slice(),
        joint_velocity: None,
    }];
    let mut q = vec![1.0; n];
    assert!(h.solve(&levels, None, &mut q).is_err());
    assert!(q.iter().all(|x| *x == 0.0));
    let ok = six(&Matrix6xX::from_element(n, 1.0), Components::ALL);
    let three = [levels[0], levels[0], levels[0]].map(|l| Level { jacobian: &ok, ..l });
    assert!(matches!(
        h.solve(&three, None, &mut q),
        Err(dualarm::linalg::HierarchyError::TooManyLevels {
            given: 3,
            capacity: 2
        })
    ));
}

/// `Hierarchy::factor` then `solve` gives the command of `solve` alone, bit for bit, and the
/// factor it exposes projects one arm's columns exactly as that arm's own Jacobian factored alone
/// (how the controller takes the paper's `P_A` from the level of arm A's task instead of factoring
/// it twice). Near singularities too, where the damped inverse iterates and damps.
#[test]
fn a_level_factored_before_the_solve_serves_the_solve_and_an_own_task_projector_bit_for_bit() {
    use dualarm::linalg::{RowInverse, TaskInverse};
    let mut rng = Rng::new(17);
    let (n, n_a) = (13, 6);
    for method in [InverseMethod::EXACT, InverseMethod::DAMPED] {
        let mut together = Hierarchy::new(n, &TWO, HierarchyForm::Paper, method);
        let mut alone = Hierarchy::new(n, &TWO, HierarchyForm::Paper, method);
        let mut own = RowInverse::new(method);
        for step in 0..200 {
            let j1 = random_matrix(n, &mut rng);
            // Level 2: arm A's task, zero on arm B's columns; every tenth step near singular.
            let mut j_a = Matrix6xX::from_fn(n_a, |_, _| rng.range(-1.0, 1.0));
            if step % 10 == 0 {
                for c in 0..n_a {
                    j_a[(5, c)] = j_a[(4, c)] + 1e-3 * j_a[(5, c)];
                }
            }
            let mut j2 = Matrix6xX::zeros(n);
            j2.columns_mut(0, n_a).copy_from(&j_a);
            let (v1, v2) = (random_vector(&mut rng), random_vector(&mut rng));
            let z_a: Vec<f64> = (0..n_a).map(|_| rng.range(-1.0, 1.0)).collect();
            let (t1, t2) = (six(&j1, Components::ALL), six(&j2, Components::ALL));
            let mut u2 = vec![0.0; n];
            // Through the level's factor …
            let levels = two_levels((&t1, &v1), (&t2, &v2), None);
            together.factor(&levels).unwrap();
            let mut shared = z_a.clone();
            match together.inverse(1) {
                Some(TaskInverse::Six(inverse)) => inverse.project_columns(&j2, 0, &mut shared),
                _ => panic!("a six-row level"),
            }
            u2[..n_a].copy_from_slice(&shared);
            let levels = two_levels((&t1, &v1), (&t2, &v2), Some(&u2[..]));
            let mut q_together = vec![0.0; n];
            together.solve(&levels, None, &mut q_together).unwrap();
            // … and factored again, as before.
            own.factor(&j_a, Components::ALL);
            let mut separate = z_a.clone();
            own.project(&j_a, &mut separate);
            let mut q_alone = vec![0.0; n];
            alone.solve(&levels, None, &mut q_alone).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&shared), bits(&separate), "{method:?}, step {step}");
            assert_eq!(bits(&q_together), bits(&q_alone), "{method:?}, step {step}");
            assert_eq!(together.reports(), alone.reports());
        }
    }
}
