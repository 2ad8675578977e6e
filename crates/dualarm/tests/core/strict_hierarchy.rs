//! The strict hierarchy under hard bounds: in the exact form a bounded level never moves the
//! command off a level above, also when a level above is nearly singular (found by a user's
//! 6R + 7R rig from DH tables: a posture level took level 1 off its target while it reported a
//! scale of 1).

use std::f64::consts::{FRAC_PI_2 as HALF_PI, PI};

use dualarm::controller::{Controller, JointBound, JointBounds, StackConfig, Target, Task};
use dualarm::kinematics::{Arm, Rig, RigData};
use dualarm::linalg::{HierarchyForm, InverseMethod};
use dualarm::model::dh::{DhConvention, DhRow, DhTable, XyzRpy};
use dualarm::model::SerialChain;
use dualarm::spatial::pose_from_xyz_rpy;

/// A revolute chain from rows `[a, α, d, θ, lower, upper, max_velocity]`, built in code.
fn chain(convention: DhConvention, rows: &[[f64; 7]], tool_z: f64) -> SerialChain {
    let joints = rows
        .iter()
        .map(|r| {
            DhRow::revolute(r[0], r[1], r[2], r[3])
                .with_range(r[4], r[5])
                .with_max_velocity(r[6])
        })
        .collect();
    DhTable::new("arm", convention, joints)
        .with_tool(XyzRpy {
            xyz: [0.0, 0.0, tool_z],
            rpy: [0.0; 3],
        })
        .build()
        .unwrap()
}

/// A 6R arm (standard DH, UR-like) and a 7R arm (modified DH, LWR-like), 1.1 m apart, facing.
fn rig() -> Rig {
    let six = chain(
        DhConvention::Standard,
        &[
            [0.0, HALF_PI, 0.089, 0.0, -3.0, 3.0, 2.0],
            [-0.425, 0.0, 0.0, 0.0, -3.0, 0.2, 2.0],
            [-0.392, 0.0, 0.0, 0.0, -2.8, 2.8, 2.5],
            [0.0, HALF_PI, 0.109, 0.0, -3.0, 3.0, 3.0],
            [0.0, -HALF_PI, 0.095, 0.0, -3.0, 3.0, 3.0],
            [0.0, 0.0, 0.082, 0.0, -3.0, 3.0, 3.0],
        ],
        0.05,
    );
    let seven = chain(
        DhConvention::Modified,
        &[
            [0.0, 0.0, 0.34, 0.0, -2.9, 2.9, 1.9],
            [0.0, -HALF_PI, 0.0, 0.1, -2.0, 2.0, 1.9],
            [0.0, HALF_PI, 0.40, 0.0, -2.9, 2.9, 2.2],
            [0.02, HALF_PI, 0.0, 0.0, -2.0, 2.0, 2.2],
            [0.0, -HALF_PI, 0.39, 0.0, -2.9, 2.9, 3.5],
            [0.0, -HALF_PI, 0.0, 0.0, -2.0, 2.0, 3.2],
            [0.0, HALF_PI, 0.126, 0.0, -2.9, 2.9, 3.2],
        ],
        0.1,
    );
    Rig::new(vec![
        (
            "a".into(),
            Arm {
                model: six,
                world_from_base: pose_from_xyz_rpy([0.0; 3], [0.0; 3]),
            },
        ),
        (
            "b".into(),
            Arm {
                model: seven,
                world_from_base: pose_from_xyz_rpy([1.1, 0.0, 0.0], [0.0, 0.0, PI]),
            },
        ),
    ])
    .unwrap()
}

const Q0: [f64; 13] = [
    0.3, -1.2, 1.4, -0.5, 1.2, 0.2, 0.1, 0.6, -0.2, -1.2, 0.3, 0.8, -0.4,
];

/// B held at its pose relative to A (level 1), A's tool sent far away (level 2, often near a
/// singularity on the way), B's joints held (level 3); exact form and inverse, hard bounds from
/// the models (speed 2.5 rad/s at most) with `max_acceleration` (∞: none).
fn controller(rig: &Rig, posture: bool, max_acceleration: f64) -> Controller {
    let mut data = RigData::new(rig);
    data.update(rig, &Q0).unwrap();
    let far = pose_from_xyz_rpy([-2.0, 0.5, 1.0], [0.0, -1.0, 2.0]) * *data.world_from_tool(0);
    let mut levels = vec![
        vec![Task::relative_pose("rel_b", 1, 0).with_target(Target::hold(data.relative_pose(0, 1)))],
        vec![Task::tool_pose("tool_a", 0)
            .with_gain(5.0)
            .with_target(Target::hold(far))],
    ];
    if posture {
        levels
            .push(vec![Task::posture("b_joints", (6..13).collect())
                .with_target(Target::hold_joints(&Q0[6..]))]);
    }
    let mut bounds = JointBounds::from_rig(rig, 0.001, 2.5);
    for joint in &mut bounds.joints {
        *joint = JointBound {
            max_acceleration,
            ..*joint
        };
    }
    let stack = StackConfig {
        form: HierarchyForm::Exact,
        inverse: InverseMethod::EXACT,
        max_joint_speed: 2.0,
        bounds: Some(bounds),
        ..StackConfig::new(levels)
    };
    Controller::new(rig, stack).unwrap()
}

/// Level 1's residual on the command sent, and its desired velocity's norm.
fn first_level(controller: &Controller, command: &[f64]) -> (f64, f64) {
    let j = controller.level_jacobian(0).unwrap();
    let v = controller.level_desired(0).unwrap();
    let mut scratch = vec![0.0; j.height()];
    j.residual(command, v, &mut scratch)
}

#[test]
fn a_level_below_a_nearly_singular_one_leaves_the_first_level_met() {
    // At this configuration A's pose task (level 2) is nearly singular (σ_min about 5e-5, kept
    // at full rank by the exact inverse) and SNS scales it to almost nothing; the posture below
    // saturated a joint with almost no freedom left, and the rounding of the projector, times
    // its multiplier of 6.6e4, stepped 4.7e-5 rad/s out of the box: clamped, level 1 was off by
    // 12 % of its desired velocity.
    let rig = rig();
    let q = [
        -0.05137263563077804,
        -1.3780265717397286,
        1.8630139595863326,
        -0.5413964455134882,
        0.5850215125673139,
        0.004450292259699575,
        -0.45095621571825695,
        1.0984653914457922,
        -0.13275853165335494,
        -0.050451627203170944,
        0.23071273128310127,
        1.506415000926294,
        -0.9460682861914196,
    ];
    for posture in [false, true] {
        let mut controller = controller(&rig, posture, f64::INFINITY);
        let mut command = [0.0; 13];
        let status = controller.step(&q, &mut command);
        let (residual, size) = first_level(&controller, &command);
        assert!(size > 1e-4, "level 1 has something to do: |v| = {size}");
        assert!(
            residual <= 1e-9 && status.levels()[0].met,
            "posture {posture}: level 1 off by {residual:e} (|v| {size:e}): {:?}",
            status.levels()[0]
        );
    }
}

#[test]
fn in_a_closed_loop_under_hard_bounds_a_lower_level_never_moves_the_first_one() {
    // The same rig in a 1 kHz loop with acceleration bounds, A's tool sent far away and back:
    // level 1, reported at scale 1, was off its target in 10 of the 4 000 steps (by up to 83
    // times its desired velocity).
    let rig = rig();
    let mut controller = controller(&rig, true, 20.0);
    let tool = controller.task_id("tool_a").unwrap();
    let mut data = RigData::new(&rig);
    data.update(&rig, &Q0).unwrap();
    let back = *data.world_from_tool(0);
    let mut q = Q0;
    let mut command = [0.0; 13];
    let mut scaled = 0;
    for k in 0..4000 {
        if k == 1500 {
            controller
                .set_pose_target(tool, &back, &dualarm::spatial::Twist::zeros())
                .unwrap();
        }
        let status = controller.step(&q, &mut command);
        assert_eq!(status.outcome, dualarm::controller::StepOutcome::Ok);
        let first = status.levels()[0];
        let (residual, size) = first_level(&controller, &command);
        if first.scale >= 1.0 {
            assert!(
                residual <= 1e-6 * (1.0 + size),
                "period {k}: level 1 reports scale 1 but is off by {residual:e} (|v| {size:e})"
            );
        } else {
            scaled += 1;
        }
        for (qi, vi) in q.iter_mut().zip(&command) {
            *qi += 0.001 * vi;
        }
    }
    assert!(scaled < 4000, "level 1 was met at times");
}
