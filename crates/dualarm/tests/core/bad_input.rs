//! Non-finite joint positions, refused targets and wrong lengths give their own status and a zero
//! command; bad configurations are typed errors naming the task, joint or field.

use crate::pair;

use dualarm::controller::{
    ConfigError, CooperativeConfig, JointLimit, LimitError, StepOutcome, TargetError,
};
use dualarm::kinematics::Rig;
use dualarm::linalg::InverseMethod;
use dualarm::spatial::{Pose, Twist};
use nalgebra::{Matrix3, Rotation3};

fn controller() -> pair::Cooperative {
    let arms = pair::experiment();
    pair::cooperative(
        &arms,
        &pair::config(&arms, false),
        &pair::EXPERIMENT_Q_A,
        &pair::EXPERIMENT_Q_B,
    )
}

fn start() -> Vec<f64> {
    pair::stacked(&pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B)
}

#[test]
fn non_finite_joint_positions_give_zero_and_say_so() {
    let mut c = controller();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for joint in [0, 5, 12] {
            let mut q = start();
            q[joint] = bad;
            let mut out = [1.0; 13];
            let status = c.controller.step(&q, &mut out);
            assert_eq!(status.outcome, StepOutcome::NonFiniteInput);
            assert!(out.iter().all(|v| *v == 0.0));
        }
    }
}

/// Regression (issue "bad input"): a zero rotation gave 55.9 rad/s with status Ok, `1e300·I` was
/// taken for the identity, NaN entries passed. A target that is not a pose is refused with an error
/// of its own, the task is left without a target, and steps stop (zero command, `MissingTarget`)
/// until a valid one is set.
#[test]
fn targets_that_are_not_poses_are_refused_and_stop_the_command() {
    let mut c = controller();
    let arms = pair::experiment();
    let good =
        *pair::kinematics(&arms, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B).world_from_a_tool();
    let mut q = start();
    let mut out = [0.0; 13];
    let with_rotation = |m: Matrix3<f64>| {
        let mut p = good;
        p.rotation = Rotation3::from_matrix_unchecked(m);
        p
    };
    let mut nan_translation = good;
    nan_translation.translation.vector.x = f64::NAN;
    let cases: Vec<(Pose, Twist)> = vec![
        (with_rotation(Matrix3::zeros()), Twist::zeros()),
        (with_rotation(Matrix3::identity() * 1e300), Twist::zeros()),
        (with_rotation(-Matrix3::identity()), Twist::zeros()),
        (nan_translation, Twist::zeros()),
        (good, Twist::new(0.0, f64::INFINITY, 0.0, 0.0, 0.0, 0.0)),
    ];
    for (pose, twist) in cases {
        let refused = c.controller.set_pose_target(c.master, &pose, &twist);
        assert!(
            matches!(
                refused,
                Err(TargetError::NotARotation { .. }) | Err(TargetError::NonFinite)
            ),
            "{refused:?}"
        );
        let mut out = [1.0; 13];
        let status = c.controller.step(&q, &mut out);
        assert_eq!(status.outcome, StepOutcome::MissingTarget);
        assert_eq!(c.controller.missing_target(), Some(c.master));
        assert!(out.iter().all(|v| *v == 0.0));
    }
    // A valid target makes the next step work again.
    c.controller
        .set_pose_target(c.master, &good, &Twist::zeros())
        .unwrap();
    q[0] += 0.01;
    let status = c.controller.step(&q, &mut out);
    assert_eq!(status.outcome, StepOutcome::Ok);
    assert!(out.iter().all(|v| v.is_finite()));
}

#[test]
fn a_refused_rotation_says_whether_it_drifted_or_is_a_reflection() {
    let mut c = controller();
    let arms = pair::experiment();
    let good =
        *pair::kinematics(&arms, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B).world_from_a_tool();
    let mut drifted = good;
    drifted.rotation = Rotation3::from_matrix_unchecked(good.rotation.matrix() * 1.000002);
    let text = c
        .controller
        .set_pose_target(c.master, &drifted, &Twist::zeros())
        .unwrap_err()
        .to_string();
    assert!(
        text.contains("above the tolerance") && text.contains("renormalize"),
        "{text}"
    );
    // Re-orthonormalised as the message says, the same target is taken.
    let mut mended = drifted;
    mended.rotation.renormalize();
    c.controller
        .set_pose_target(c.master, &mended, &Twist::zeros())
        .unwrap();
    let mut mirrored = good;
    let flip = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, -1.0));
    mirrored.rotation = Rotation3::from_matrix_unchecked(good.rotation.matrix() * flip);
    let text = c
        .controller
        .set_pose_target(c.master, &mirrored, &Twist::zeros())
        .unwrap_err()
        .to_string();
    assert!(text.contains("reflection"), "{text}");
}

#[test]
fn wrong_lengths_give_zero_and_say_so() {
    let mut c = controller();
    let mut out = [1.0; 13];
    let status = c.controller.step(&start()[..12], &mut out);
    assert_eq!(status.outcome, StepOutcome::WrongLength);
    assert!(out.iter().all(|v| *v == 0.0));
    let mut short = [1.0; 12];
    let status = c.controller.step(&start(), &mut short);
    assert_eq!(status.outcome, StepOutcome::WrongLength);
    assert!(short.iter().all(|v| *v == 0.0));
}

#[test]
fn configuration_errors_name_the_task_joint_or_field() {
    let arms = pair::experiment();
    let rig = Rig::from_pair(&arms);
    let check = |spoil: &dyn Fn(&mut CooperativeConfig), expect: &dyn Fn(&ConfigError) -> bool| {
        let mut config = CooperativeConfig::new(&rig, 0);
        spoil(&mut config);
        let err = config
            .stack(&rig)
            .and_then(|stack| dualarm::controller::Controller::new(&rig, stack))
            .unwrap_err();
        assert!(expect(&err), "unexpected error: {err}");
    };
    check(
        &|c| c.relative[1].gain[2] = -1.0,
        &|e| matches!(e, ConfigError::Gain { task, row: 2, .. } if task == "relative_b"),
    );
    check(
        &|c| c.master_gain[0] = f64::NAN,
        &|e| matches!(e, ConfigError::Gain { task, row: 0, .. } if task == "tool_a"),
    );
    check(&|c| c.joint_limits.truncate(12), &|e| {
        matches!(
            e,
            ConfigError::LimitCount {
                expected: 13,
                got: 12
            }
        )
    });
    check(
        &|c| c.joint_limits[2] = Some(JointLimit::symmetric_band(0.1, 0.59, 0.0, 20.0)),
        &|e| {
            matches!(
                e,
                ConfigError::JointLimit {
                    index: 2,
                    error: LimitError::LowerBand { .. }
                }
            )
        },
    );
    check(
        &|c| {
            c.joint_limits[2] = Some(JointLimit {
                lower: 0.6,
                upper: 0.5,
                lower_threshold: 0.55,
                upper_threshold: 0.56,
                gain: 20.0,
            })
        },
        &|e| {
            matches!(
                e,
                ConfigError::JointLimit {
                    index: 2,
                    error: LimitError::Range { .. }
                }
            )
        },
    );
    check(
        &|c| c.joint_limits[6] = Some(JointLimit::symmetric_band(0.1, 0.88, 0.05, -20.0)),
        &|e| {
            matches!(
                e,
                ConfigError::JointLimit {
                    index: 6,
                    error: LimitError::NegativeGain(_)
                }
            )
        },
    );
    check(
        &|c| {
            c.inverse = InverseMethod::Damped {
                threshold: 0.0,
                max_damping: 0.1,
            }
        },
        &|e| matches!(e, ConfigError::Inverse(i) if i.field == "threshold"),
    );
    check(&|c| c.max_joint_speed = -1.0, &|e| {
        matches!(e, ConfigError::MaxJointSpeed(_))
    });
    check(&|c| c.max_joint_speed = f64::INFINITY, &|e| {
        matches!(e, ConfigError::MaxJointSpeed(_))
    });
    check(
        &|c| c.relative[1].components = dualarm::spatial::Components::NONE,
        &|e| matches!(e, ConfigError::Task { task, .. } if task == "relative_b"),
    );
    check(
        &|c| c.master = 2,
        &|e| matches!(e, ConfigError::Task { message, .. } if message.contains("master arm 2")),
    );
}

#[test]
fn speed_bound_scales_the_command_uniformly_and_the_status_says_what_was_sent() {
    let arms = pair::experiment();
    let q = start();
    let mut free = pair::cooperative(
        &arms,
        &pair::config(&arms, false),
        &pair::EXPERIMENT_Q_A,
        &pair::EXPERIMENT_Q_B,
    );
    let mut config = pair::config(&arms, false);
    config.max_joint_speed = 0.1;
    let mut bounded =
        pair::cooperative(&arms, &config, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
    // Large errors in both tasks: a fast command.
    let data = pair::kinematics(&arms, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
    let mut target = *data.world_from_a_tool();
    target.translation.vector.x += 0.2;
    let mut relative = *data.a_tool_from_b_tool();
    relative.translation.vector.x += 0.05;
    for c in [&mut free, &mut bounded] {
        c.controller
            .set_pose_target(c.master, &target, &Twist::zeros())
            .unwrap();
        c.controller
            .set_pose_target(c.relative, &relative, &Twist::zeros())
            .unwrap();
    }
    let (mut a, mut b) = ([0.0; 13], [0.0; 13]);
    let unscaled = free.controller.step(&q, &mut a);
    let status = bounded.controller.step(&q, &mut b);
    let largest = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(status.velocity_scale < 1.0);
    assert!((largest - 0.1).abs() < 1e-12);
    for i in 0..13 {
        assert!((a[i] * status.velocity_scale - b[i]).abs() < 1e-12);
    }
    // Regression (issue "newcomer"): the status measured the command before scaling. The relative
    // task (level 1) is met by the unscaled command; the scaled one does not meet it, and the
    // status says so.
    assert!(unscaled.levels[0].met);
    assert!(!status.levels[0].met, "{:?}", status.levels[0]);
    assert!(status.levels[0].residual > 1e-3);
}
