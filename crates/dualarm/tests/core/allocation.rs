//! The control step never allocates: a counting global allocator sees zero allocations over
//! 10 000 steps after a warm-up, for every combination of hierarchy form and inverse, with the
//! paper's formulas and with the C++ comparison's (cubic activation towards the range's centre,
//! first-order orientation error).

use crate::pair;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use dualarm::controller::{Activation, JointLimit, RepulsionTarget};
use dualarm::linalg::{HierarchyForm, InverseMethod};
use dualarm::spatial::{OrientationError, Twist};

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

#[test]
fn ten_thousand_steps_allocate_nothing() {
    let arms = pair::experiment();
    let formulas = [
        (
            OrientationError::Log,
            Activation::Smooth,
            RepulsionTarget::Threshold,
        ),
        (
            OrientationError::Cross,
            Activation::Cubic,
            RepulsionTarget::Centre,
        ),
    ];
    for (form, inverse, (orientation, activation, repulsion_target)) in
        [HierarchyForm::Paper, HierarchyForm::Exact]
            .into_iter()
            .flat_map(|f| [InverseMethod::EXACT, InverseMethod::DAMPED].map(|i| (f, i)))
            .flat_map(|(f, i)| formulas.map(|x| (f, i, x)))
    {
        let mut config = pair::config(&arms, false);
        config.hierarchy = form;
        config.inverse = inverse;
        config.orientation_error = orientation;
        config.activation = activation;
        config.repulsion_target = repulsion_target;
        config.max_joint_speed = 1.0;
        config.joint_limits[2] = Some(JointLimit::symmetric_band(0.1, 0.59, 0.05, 20.0));
        config.joint_limits[6] = Some(JointLimit::symmetric_band(0.1, 0.88, 0.05, 20.0));
        let mut c = pair::cooperative(&arms, &config, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
        let mut q = pair::stacked(&pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
        let mut target = *pair::kinematics(&arms, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B)
            .world_from_a_tool();
        let feed_forward = Twist::new(0.01, 0.0, 0.0, 0.0, 0.0, 0.0);
        let mut qdot = [0.0; 13];
        let dt = 1e-3;
        let mut run = |steps: usize, c: &mut pair::Cooperative| {
            for _ in 0..steps {
                c.controller
                    .set_pose_target(c.master, &target, &feed_forward)
                    .unwrap();
                let status = c.controller.step(&q, &mut qdot);
                assert_eq!(status.outcome, dualarm::controller::StepOutcome::Ok);
                for i in 0..13 {
                    q[i] += qdot[i] * dt;
                }
                target.translation.vector.x += 0.01 * dt;
            }
        };
        run(100, &mut c);
        COUNT.with(|c| c.set(0));
        COUNTING.with(|c| c.set(true));
        run(10_000, &mut c);
        COUNTING.with(|c| c.set(false));
        let count = COUNT.with(|c| c.get());
        assert_eq!(
                count, 0,
                "{form:?} {inverse:?} {orientation:?} {activation:?}: {count} allocations in 10 000 steps"
            );
    }
}

/// With hard bounds that bind (saturation in the null space on most steps, an acceleration
/// bound, a third level, with and without a latency, with and without a rise limit on the
/// levels' scales), both forms and both inverses: still zero allocations.
#[test]
fn bounded_steps_allocate_nothing() {
    use dualarm::controller::{JointBounds, Task};
    use dualarm::kinematics::Rig;
    let arms = pair::experiment();
    let rig = Rig::from_pair(&arms);
    let q0 = pair::stacked(&pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        for inverse in [InverseMethod::EXACT, InverseMethod::DAMPED] {
            let mut config = pair::config(&arms, false);
            config.hierarchy = form;
            config.inverse = inverse;
            config.joint_limits[2] = Some(JointLimit::symmetric_band(0.1, 0.59, 0.05, 20.0));
            // Level 3: B's tool orientation.
            config.lower_levels = vec![vec![Task::tool_pose("tool_b", 1)
                .with_components(dualarm::spatial::Components::from_list(&[
                    dualarm::spatial::Component::Rx,
                    dualarm::spatial::Component::Ry,
                    dualarm::spatial::Component::Rz,
                ]))
                .with_target(dualarm::controller::Target::hold(
                    *pair::kinematics(&arms, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B)
                        .world_from_b_tool(),
                ))]];
            // The paper form's runs with a latency (the box at the predicted positions), the damped
            // runs with a rise limit on the levels' scales.
            let latency = if form == HierarchyForm::Paper { 2 } else { 0 };
            let rise = if inverse == InverseMethod::DAMPED {
                5.0
            } else {
                f64::INFINITY
            };
            let mut bounds = JointBounds::from_rig(&rig, 1e-3, 0.05)
                .with_latency(latency)
                .with_max_scale_rise(rise);
            for (i, b) in bounds.joints.iter_mut().enumerate() {
                b.max_acceleration = 5.0;
                if i % 3 == 0 {
                    // A bound just ahead of the start.
                    b.lower = b.lower.max(q0[i] - 0.002);
                    b.upper = b.upper.min(q0[i] + 0.002);
                }
            }
            config.bounds = Some(bounds);
            let mut c =
                pair::cooperative(&arms, &config, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
            let mut q = q0.clone();
            let mut target = *pair::kinematics(&arms, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B)
                .world_from_a_tool();
            let feed_forward = Twist::new(0.05, 0.02, 0.0, 0.0, 0.0, 0.0);
            let mut qdot = [0.0; 13];
            let dt = 1e-3;
            let mut active = 0;
            let mut run = |steps: usize, c: &mut pair::Cooperative, active: &mut usize| {
                for _ in 0..steps {
                    c.controller
                        .set_pose_target(c.master, &target, &feed_forward)
                        .unwrap();
                    let status = c.controller.step(&q, &mut qdot);
                    assert_eq!(status.outcome, dualarm::controller::StepOutcome::Ok);
                    *active += status.bounds.active as usize;
                    // Reading which joints each level holds allocates nothing either.
                    for (level, report) in status.levels().iter().enumerate() {
                        let held = c
                            .controller
                            .saturated_joints(level)
                            .map_or(0, <[usize]>::len);
                        assert_eq!(held, report.saturated as usize);
                    }
                    for i in 0..13 {
                        q[i] += qdot[i] * dt;
                    }
                    target.translation.vector.x += 0.05 * dt;
                    target.translation.vector.y += 0.02 * dt;
                }
            };
            run(100, &mut c, &mut active);
            active = 0;
            COUNT.with(|c| c.set(0));
            COUNTING.with(|c| c.set(true));
            run(5_000, &mut c, &mut active);
            COUNTING.with(|c| c.set(false));
            let count = COUNT.with(|c| c.get());
            assert_eq!(
                count, 0,
                "{form:?} {inverse:?}: {count} allocations in 5 000 bounded steps"
            );
            assert!(
                active > 2_500,
                "{form:?} {inverse:?}: SNS ran in {active} steps"
            );
        }
    }
}
