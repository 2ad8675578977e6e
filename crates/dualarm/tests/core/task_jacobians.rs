//! Every task kind's Jacobian is the derivative of its error (mink's check), by central finite
//! differences along random directions at random configurations, 3-D and planar, in six-row,
//! packed and dense levels:
//!
//! * position rows and posture rows: `∂e/∂q·δ = −J·δ` exactly;
//! * rotation rows (`e = log(R_d·Rᵀ)`): `∂e/∂q·δ = −J_r⁻¹(e)·J_ω·δ`, `J_r` the right Jacobian of
//!   SO(3), which is `−J_ω·δ` at `e = 0` (checked on its own with the target at the current pose).

use dualarm::random::Rng as Lcg;

use dualarm::controller::{Controller, StackConfig, Target, Task, TaskId};
use dualarm::kinematics::{Arm, Rig, RigData};
use dualarm::linalg::TaskMatrix;
use dualarm::model::samples;
use dualarm::spatial::{pose_from_xyz_rpy, rotation_exp, skew, Components, Pose};
use nalgebra::{Matrix3, Translation3, Vector3};

fn random_q(rig: &Rig, rng: &mut Lcg) -> Vec<f64> {
    rig.arms()
        .iter()
        .flat_map(|arm| arm.model.ranges().collect::<Vec<_>>())
        .map(|r| {
            let lo = r.lower.max(-3.0) + 0.05;
            let hi = r.upper.min(3.0) - 0.05;
            rng.range(lo, hi)
        })
        .collect()
}

/// A pose near `p`: a few centimetres and up to about 1.2 rad away, so that the rotation errors are
/// large enough for `J_r⁻¹(e)` to differ from the identity.
fn near(p: &Pose, rng: &mut Lcg) -> Pose {
    let v =
        |rng: &mut Lcg, s: f64| Vector3::new(rng.range(-s, s), rng.range(-s, s), rng.range(-s, s));
    Pose::from_parts(
        Translation3::from(p.translation.vector + v(rng, 0.05)),
        nalgebra::Rotation3::from_matrix_unchecked(
            rotation_exp(&v(rng, 0.7)) * p.rotation.matrix(),
        ),
    )
}

/// `J_r⁻¹(e) = I + ½[e]× + (1/θ² − (1 + cos θ)/(2θ·sin θ))·[e]×²`.
fn right_jacobian_inverse(e: &Vector3<f64>) -> Matrix3<f64> {
    let theta = e.norm();
    let k = skew(e);
    if theta < 1e-8 {
        return Matrix3::identity() + k * 0.5;
    }
    let c = 1.0 / (theta * theta) - (1.0 + theta.cos()) / (2.0 * theta * theta.sin());
    Matrix3::identity() + k * 0.5 + k * k * c
}

fn errors(controller: &mut Controller, q: &[f64], task: TaskId) -> Vec<f64> {
    let mut out = vec![0.0; q.len()];
    let _ = controller.step(q, &mut out);
    controller.task_error(task).unwrap().to_vec()
}

/// Checks every task of `controller` at `q` along `directions` random directions.
fn check_tasks(controller: &mut Controller, q: &[f64], rng: &mut Lcg, label: &str) {
    let n = q.len();
    let h = 1e-6;
    for t in 0..controller.task_count() {
        let task = TaskId(t);
        let layout = controller.task_layout(task).unwrap();
        let e0 = errors(controller, q, task);
        let jacobian: TaskMatrix = controller.level_jacobian(layout.level).unwrap().clone();
        let pose = controller
            .config()
            .levels
            .iter()
            .flatten()
            .nth(t)
            .unwrap()
            .is_pose();
        for _ in 0..4 {
            let delta: Vec<f64> = (0..n).map(|_| rng.range(-1.0, 1.0)).collect();
            let plus: Vec<f64> = q.iter().zip(&delta).map(|(a, d)| a + h * d).collect();
            let minus: Vec<f64> = q.iter().zip(&delta).map(|(a, d)| a - h * d).collect();
            let (ep, em) = (
                errors(controller, &plus, task),
                errors(controller, &minus, task),
            );
            let de: Vec<f64> = ep
                .iter()
                .zip(&em)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect();
            // J·δ on the task's rows, placed at the error's indices.
            let mut jd = vec![0.0; e0.len()];
            for &(row, index) in &layout.rows {
                jd[index] = (0..n).map(|c| jacobian.get(row, c) * delta[c]).sum();
            }
            let expect: Vec<f64> = if pose {
                let omega = Vector3::new(jd[3], jd[4], jd[5]);
                let e_rot = Vector3::new(e0[3], e0[4], e0[5]);
                let rot = -right_jacobian_inverse(&e_rot) * omega;
                let rotation_selected = layout.rows.iter().any(|(_, i)| *i >= 3);
                // Rows outside the task have no Jacobian row here: J_r⁻¹(e)·ω needs ω whole, which
                // holds when the task has all three rotation rows, or when the error has no
                // component outside them (planar arms: e and ω about z only).
                (0..6)
                    .map(|i| match i {
                        0..=2 => -jd[i],
                        _ if rotation_selected => rot[i - 3],
                        _ => de[i], // rows not in the task: nothing to compare
                    })
                    .collect()
            } else {
                jd.iter().map(|v| -v).collect()
            };
            for &(_, index) in &layout.rows {
                // A rotation row depends on all three rotation rows through J_r⁻¹: compare it when
                // the task holds all three, or the others are zero in the error.
                let held = |i: usize| layout.rows.iter().any(|(_, j)| *j == i);
                if pose && index >= 3 && !(3..6).all(|i| held(i) || e0[i].abs() < 1e-12) {
                    continue;
                }
                assert!(
                    (de[index] - expect[index]).abs() < 1e-6 * (1.0 + de[index].abs()),
                    "{label}: task {} row {index}: finite difference {} vs {}",
                    controller.task_name(task).unwrap(),
                    de[index],
                    expect[index]
                );
            }
        }
    }
}

/// The tasks of a rig, every level given its targets near the poses of `q`.
fn stack_at(rig: &Rig, q: &[f64], levels: Vec<Vec<Task>>, rng: &mut Lcg) -> Controller {
    let mut data = RigData::new(rig);
    data.update(rig, q).unwrap();
    let levels = levels
        .into_iter()
        .map(|tasks| {
            tasks
                .into_iter()
                .map(|task| {
                    let target = match task.kind {
                        dualarm::controller::TaskKind::RelativePose { arm, reference } => {
                            Target::hold(near(&data.relative_pose(reference, arm), rng))
                        }
                        dualarm::controller::TaskKind::ToolPose { arm } => {
                            Target::hold(near(data.world_from_tool(arm), rng))
                        }
                        dualarm::controller::TaskKind::Posture { ref joints } => {
                            Target::hold_joints(&vec![0.1; joints.len()])
                        }
                        _ => unreachable!("a task kind this test does not know"),
                    };
                    task.with_target(target)
                })
                .collect()
        })
        .collect();
    let mut config = StackConfig::new(levels);
    config.max_joint_speed = 1e9;
    Controller::new(rig, config).unwrap()
}

fn arm(model: dualarm::model::SerialChain, xyz: [f64; 3], yaw: f64) -> Arm {
    Arm {
        model,
        world_from_base: pose_from_xyz_rpy(xyz, [0.1, -0.2, yaw]),
    }
}

#[test]
fn three_dimensional_tasks_jacobians_are_the_derivatives_of_their_errors() {
    let mut rng = Lcg::new(21);
    let rig = Rig::new(vec![
        ("a".into(), arm(samples::jaco2_j2n6s300(), [0.0; 3], 0.0)),
        ("b".into(), arm(samples::lwr4plus(), [1.3, 0.2, 0.1], 3.0)),
        ("c".into(), arm(samples::lwr4plus(), [0.6, 1.0, 0.0], -1.4)),
    ])
    .unwrap();
    for trial in 0..6 {
        let q = random_q(&rig, &mut rng);
        // Level 1: two relative tasks stacked (12 rows, dense). Level 2: A's full pose (six-row,
        // native). Level 3: C's orientation and a posture of B packed together (3 + 2 rows).
        let levels = vec![
            vec![
                Task::relative_pose("b_in_a", 1, 0),
                Task::relative_pose("c_in_a", 2, 0),
            ],
            vec![Task::tool_pose("a", 0)],
            vec![
                Task::tool_pose("c_orientation", 2).with_components(Components::from_list(&[
                    dualarm::spatial::Component::Rx,
                    dualarm::spatial::Component::Ry,
                    dualarm::spatial::Component::Rz,
                ])),
                Task::posture("b_posture", vec![6, 9]),
            ],
        ];
        let mut controller = stack_at(&rig, &q, levels, &mut rng);
        check_tasks(&mut controller, &q, &mut rng, &format!("3-D trial {trial}"));
    }
}

#[test]
fn planar_tasks_jacobians_are_the_derivatives_of_their_errors() {
    let mut rng = Lcg::new(22);
    let planar = || samples::planar(&[0.5, 0.5, 0.5]);
    let flat = |model, x: f64, yaw: f64| Arm {
        model,
        world_from_base: pose_from_xyz_rpy([x, 0.3, 0.0], [0.0, 0.0, yaw]),
    };
    let rig = Rig::new(vec![
        ("a".into(), flat(planar(), 0.0, 0.0)),
        ("b".into(), flat(planar(), 1.5, 3.0)),
        ("c".into(), flat(planar(), 0.7, 1.6)),
    ])
    .unwrap();
    for trial in 0..6 {
        let q = random_q(&rig, &mut rng);
        let levels = vec![
            // Two planar relative tasks: 6 rows packed into one six-row level.
            vec![
                Task::relative_pose("b_in_a", 1, 0).with_components(Components::PLANAR),
                Task::relative_pose("c_in_a", 2, 0).with_components(Components::PLANAR),
            ],
            vec![Task::tool_pose("a", 0).with_components(Components::PLANAR_POSITION)],
            vec![Task::posture("all", (0..9).collect())],
        ];
        let mut controller = stack_at(&rig, &q, levels, &mut rng);
        check_tasks(
            &mut controller,
            &q,
            &mut rng,
            &format!("planar trial {trial}"),
        );
    }
}

/// At `e = 0` (targets at the current poses) every row, rotation rows included, is `−J·δ` exactly.
#[test]
fn at_zero_error_every_row_is_minus_the_jacobian() {
    let mut rng = Lcg::new(23);
    let rig = Rig::new(vec![
        ("a".into(), arm(samples::lwr4plus(), [0.0; 3], 0.0)),
        (
            "b".into(),
            arm(samples::jaco2_j2n6s300(), [1.2, 0.0, 0.0], 3.1),
        ),
    ])
    .unwrap();
    let q = random_q(&rig, &mut rng);
    let mut data = RigData::new(&rig);
    data.update(&rig, &q).unwrap();
    let levels = vec![
        vec![
            Task::relative_pose("b_in_a", 1, 0).with_target(Target::hold(data.relative_pose(0, 1)))
        ],
        vec![Task::tool_pose("a", 0).with_target(Target::hold(*data.world_from_tool(0)))],
    ];
    let mut config = StackConfig::new(levels);
    config.max_joint_speed = 1e9;
    let mut controller = Controller::new(&rig, config).unwrap();
    let h = 1e-6;
    for t in 0..2 {
        let task = TaskId(t);
        let layout = controller.task_layout(task).unwrap();
        let _ = errors(&mut controller, &q, task);
        let jacobian = controller.level_jacobian(layout.level).unwrap().clone();
        for _ in 0..5 {
            let delta: Vec<f64> = (0..q.len()).map(|_| rng.range(-1.0, 1.0)).collect();
            let plus: Vec<f64> = q.iter().zip(&delta).map(|(a, d)| a + h * d).collect();
            let minus: Vec<f64> = q.iter().zip(&delta).map(|(a, d)| a - h * d).collect();
            let ep = errors(&mut controller, &plus, task);
            let em = errors(&mut controller, &minus, task);
            for &(row, index) in &layout.rows {
                let de = (ep[index] - em[index]) / (2.0 * h);
                let jd: f64 = (0..q.len()).map(|c| jacobian.get(row, c) * delta[c]).sum();
                assert!(
                    (de + jd).abs() < 1e-7 * (1.0 + jd.abs()),
                    "task {t} row {index}: {de} vs {}",
                    -jd
                );
            }
        }
    }
}
