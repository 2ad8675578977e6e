//! Hard bounds hold step by step, whatever the state: 10⁶ steps from random joint positions (inside,
//! on and outside the position bounds), random previous commands and random targets (also far
//! outside the workspace, with large feed-forward twists), on the planar pair and Jaco + LWR 4+,
//! both forms and both inverses, with and without acceleration bounds. Every command is finite,
//! within every speed bound, within `a·Δt` of the previous command, keeps the next position inside
//! the position bounds when the box is feasible, and brings a joint outside back. Then: a joint
//! that starts outside is brought back at its speed bound, without error; with an acceleration
//! bound the command never changes by more than `a·Δt`.

use crate::pair;
use crate::sns_qp::below;

use dualarm::controller::{
    Controller, CooperativeConfig, JointBounds, JointLimit, StepOutcome, TargetError, TaskId,
};
use dualarm::kinematics::{DualArm, Rig};
use dualarm::linalg::{HierarchyForm, InverseMethod};
use dualarm::random::Rng;
use dualarm::spatial::{pose_from_xyz_rpy, Twist};

const DT: f64 = 0.002;

struct Setup {
    controller: Controller,
    bounds: JointBounds,
    relative: dualarm::controller::TaskId,
    master: dualarm::controller::TaskId,
    centre: Vec<f64>,
}

fn setup(
    arms: &DualArm,
    planar: bool,
    form: HierarchyForm,
    inverse: InverseMethod,
    accel: bool,
) -> Setup {
    let rig = Rig::from_pair(arms);
    let n = rig.dof();
    let (q_a, q_b): (Vec<f64>, Vec<f64>) = if planar {
        (vec![0.3, 1.2, -0.6], vec![0.4, -1.0, 0.3])
    } else {
        (pair::EXPERIMENT_Q_A.to_vec(), pair::EXPERIMENT_Q_B.to_vec())
    };
    let centre = pair::stacked(&q_a, &q_b);
    let mut config = pair::config(arms, planar);
    config.hierarchy = form;
    config.inverse = inverse;
    let mut bounds = JointBounds::from_rig(&rig, DT, 1.0);
    for (i, b) in bounds.joints.iter_mut().enumerate() {
        // The model's ranges, narrowed around the centre on every other joint.
        if i % 2 == 0 {
            b.lower = b.lower.max(centre[i] - 0.3);
            b.upper = b.upper.min(centre[i] + 0.3);
            config.joint_limits[i] = Some(JointLimit::symmetric_band(b.lower, b.upper, 0.05, 20.0));
        }
        b.max_velocity = 0.5 + 0.1 * i as f64;
        if accel {
            b.max_acceleration = 20.0 + i as f64;
        }
    }
    config.bounds = Some(bounds.clone());
    let controller = Controller::new(&rig, config.stack(&rig).unwrap()).unwrap();
    let relative = controller
        .task_id(&CooperativeConfig::relative_task_name(&rig, 1))
        .unwrap();
    let master = controller.task_id(&config.master_task_name(&rig)).unwrap();
    let _ = n;
    Setup {
        controller,
        bounds,
        relative,
        master,
        centre,
    }
}

/// A random position: mostly near the centre's bounds, sometimes outside or far.
fn random_position(rng: &mut Rng, setup: &Setup, i: usize) -> f64 {
    let b = &setup.bounds.joints[i];
    let c = setup.centre[i];
    let (lo, hi) = (b.lower.max(c - 1.0), b.upper.min(c + 1.0));
    match below(rng, 10) {
        0 => lo - rng.range(0.0, 0.05),
        1 => hi + rng.range(0.0, 0.05),
        2 => lo,
        3 => hi,
        4 => lo + rng.range(0.0, 1e-4),
        5 => hi - rng.range(0.0, 1e-4),
        _ => rng.range(lo, hi),
    }
}

#[test]
fn a_million_random_steps_keep_every_bound() {
    let mut rng = Rng::new(0x5_7e95);
    let planar = pair::planar();
    let experiment = pair::experiment();
    let mut steps = 0usize;
    let (mut outside_seen, mut infeasible_seen, mut active_seen) = (0usize, 0usize, 0usize);
    let mut configurations = 0;
    for (arms, is_planar) in [(&planar, true), (&experiment, false)] {
        for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
            for inverse in [InverseMethod::DAMPED, InverseMethod::EXACT] {
                for accel in [false, true] {
                    configurations += 1;
                    let mut s = setup(arms, is_planar, form, inverse, accel);
                    let n = s.centre.len();
                    let mut q = vec![0.0; n];
                    let mut previous = vec![0.0; n];
                    let mut out = vec![0.0; n];
                    for _ in 0..62_500 {
                        for i in 0..n {
                            q[i] = random_position(&mut rng, &s, i);
                            let v = s.bounds.joints[i].max_velocity;
                            previous[i] = rng.range(-v, v);
                        }
                        s.controller.set_previous_command(&previous).unwrap();
                        // Targets: near, or far outside the workspace, with a large feed-forward.
                        let far = if below(&mut rng, 4) == 0 { 100.0 } else { 0.2 };
                        let pose = pose_from_xyz_rpy(
                            [
                                rng.range(-far, far),
                                rng.range(-far, far),
                                rng.range(-far, far),
                            ],
                            [
                                rng.range(-3.0, 3.0),
                                rng.range(-1.5, 1.5),
                                rng.range(-3.0, 3.0),
                            ],
                        );
                        let size = if below(&mut rng, 4) == 0 { 1e6 } else { 0.5 };
                        let twist = Twist::from_fn(|_, _| rng.range(-size, size));
                        s.controller
                            .set_pose_target(s.master, &pose, &twist)
                            .unwrap();
                        let relative = pose_from_xyz_rpy(
                            [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 0.0],
                            [0.0, 0.0, rng.range(-3.0, 3.0)],
                        );
                        s.controller
                            .set_pose_target(s.relative, &relative, &Twist::zeros())
                            .unwrap();
                        let status = s.controller.step(&q, &mut out);
                        assert_eq!(status.outcome, StepOutcome::Ok);
                        // Scales are in [0, 1], and a level that adds nothing says 0, not −0.
                        for level in status.levels() {
                            assert!(
                                (0.0..=1.0).contains(&level.scale)
                                    && level.scale.is_sign_positive(),
                                "scale {:?}",
                                level.scale
                            );
                        }
                        assert!(status.bounds.min_scale.is_sign_positive());
                        steps += 1;
                        outside_seen += (status.bounds.outside_joints > 0) as usize;
                        infeasible_seen += (!status.bounds.feasible) as usize;
                        active_seen += status.bounds.active as usize;
                        let (lo, hi) = s.controller.velocity_box().unwrap();
                        for i in 0..n {
                            let b = &s.bounds.joints[i];
                            assert!(out[i].is_finite());
                            assert!(out[i].abs() <= b.max_velocity, "speed {}", out[i]);
                            assert!(out[i] >= lo[i] && out[i] <= hi[i], "outside its box");
                            if accel {
                                assert!(
                                    (out[i] - previous[i]).abs()
                                        <= b.max_acceleration * DT * (1.0 + 1e-12),
                                    "change {}",
                                    out[i] - previous[i]
                                );
                            }
                            let next = q[i] + out[i] * DT;
                            if q[i] >= b.lower && q[i] <= b.upper {
                                if status.bounds.feasible {
                                    assert!(
                                        next >= b.lower && next <= b.upper,
                                        "joint {i}: {} → {next} outside [{}, {}]",
                                        q[i],
                                        b.lower,
                                        b.upper
                                    );
                                }
                            } else {
                                // Outside: never further out, unless the acceleration bound keeps
                                // the joint from turning at once; then it brakes as hard as it may.
                                let v = b.max_velocity;
                                let step = b.max_acceleration * DT;
                                if q[i] < b.lower {
                                    let hardest = (previous[i] + step).min(v);
                                    assert!(
                                        out[i] >= 0.0 || out[i] == hardest,
                                        "joint {i} below its bound moves away"
                                    );
                                } else {
                                    let hardest = (previous[i] - step).max(-v);
                                    assert!(
                                        out[i] <= 0.0 || out[i] == hardest,
                                        "joint {i} above its bound moves away"
                                    );
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    assert_eq!(configurations, 16);
    assert_eq!(steps, 1_000_000);
    // The draws reach the cases that matter.
    assert!(outside_seen > 100_000, "{outside_seen}");
    assert!(active_seen > 500_000, "{active_seen}");
    assert!(infeasible_seen > 1_000, "{infeasible_seen}");
}

#[test]
fn a_joint_outside_its_bound_is_brought_back_at_its_speed_bound() {
    let arms = pair::planar();
    let rig = Rig::from_pair(&arms);
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        for accel in [None, Some(5.0)] {
            let mut config = pair::config(&arms, true);
            config.hierarchy = form;
            let mut bounds = JointBounds::from_rig(&rig, 0.01, 0.5);
            // q_A2 starts at 1.2 rad, 0.4 rad above its bound.
            bounds.joints[1].lower = -1.0;
            bounds.joints[1].upper = 0.8;
            if let Some(a) = accel {
                for b in &mut bounds.joints {
                    b.max_acceleration = a;
                }
            }
            config.bounds = Some(bounds);
            let q_a = [0.3, 1.2, -0.6];
            let q_b = [0.4, -1.0, 0.3];
            let mut c = pair::cooperative(&arms, &config, &q_a, &q_b);
            let mut q = pair::stacked(&q_a, &q_b);
            let mut out = [0.0; 6];
            let mut previous = 0.0f64;
            let mut back = None;
            for k in 0..300 {
                let status = c.controller.step(&q, &mut out);
                assert_eq!(status.outcome, StepOutcome::Ok, "step {k}");
                assert!(out[1] >= -0.5 && out[1] <= 0.5);
                if let Some(a) = accel {
                    assert!((out[1] - previous).abs() <= a * 0.01 * (1.0 + 1e-12));
                }
                previous = out[1];
                if q[1] > 0.8 {
                    assert!(out[1] < 0.0, "step {k}: q_A2 {} not coming back", q[1]);
                    assert_eq!(status.bounds.outside_joints, 1);
                } else {
                    back.get_or_insert(k);
                    assert!(q[1] <= 0.8, "step {k}: out again");
                }
                for i in 0..6 {
                    q[i] += out[i] * 0.01;
                }
            }
            let back = back.expect("q_A2 came back");
            // 0.4 rad at 0.5 rad/s: 80 periods at the speed bound (more while accelerating).
            let least = 80;
            assert!(
                back >= least,
                "{form:?}: back in {back} periods, faster than its bound"
            );
            match accel {
                None => assert!(back <= 82, "{form:?}: back in {back} periods"),
                Some(_) => assert!(back <= 100, "{form:?} accel: back in {back} periods"),
            }
        }
    }
}

#[test]
fn with_an_acceleration_bound_the_command_changes_by_at_most_a_dt() {
    let arms = pair::experiment();
    let rig = Rig::from_pair(&arms);
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        let mut config = pair::config(&arms, false);
        config.hierarchy = form;
        let mut bounds = JointBounds::from_rig(&rig, 1e-3, 1.0);
        for b in &mut bounds.joints {
            b.max_acceleration = 2.0;
        }
        config.bounds = Some(bounds);
        let mut c = pair::cooperative(&arms, &config, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
        let mut q = pair::stacked(&pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
        // A step of the target: without the bound the command would jump.
        let mut target = *pair::kinematics(&arms, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B)
            .world_from_a_tool();
        target.translation.vector.x += 0.05;
        c.controller
            .set_pose_target(c.master, &target, &Twist::zeros())
            .unwrap();
        let mut out = [0.0; 13];
        let mut previous = [0.0; 13];
        let mut largest = 0.0f64;
        let mut scaled = 0;
        for _ in 0..2_000 {
            let status = c.controller.step(&q, &mut out);
            assert_eq!(status.outcome, StepOutcome::Ok);
            scaled += (status.bounds.min_scale < 1.0) as usize;
            for i in 0..13 {
                let change = (out[i] - previous[i]).abs();
                assert!(
                    change <= 2.0 * 1e-3 * (1.0 + 1e-12),
                    "{form:?}: change {change}"
                );
                largest = largest.max(change);
                q[i] += out[i] * 1e-3;
            }
            previous = out;
        }
        // The bound was reached (the command ramped), and the task was scaled meanwhile.
        assert!(largest > 1.9e-3, "{form:?}: largest change {largest}");
        assert!(scaled > 10, "{form:?}: scaled in {scaled} steps");
        // And the target is reached in the end.
        let status = c.controller.step(&q, &mut out);
        assert!(
            status.levels[1].met || status.levels[1].residual < 1e-3,
            "{status:?}"
        );
    }
}

#[test]
fn bad_bounds_are_refused_by_name() {
    use dualarm::controller::{BoundField, BoundsError, ConfigError};
    let arms = pair::planar();
    let rig = Rig::from_pair(&arms);
    let check = |spoil: &dyn Fn(&mut JointBounds), expect: &dyn Fn(&BoundsError) -> bool| {
        let mut config = pair::config(&arms, true);
        let mut bounds = JointBounds::from_rig(&rig, 0.01, 1.0);
        spoil(&mut bounds);
        config.bounds = Some(bounds);
        let stack = config.stack(&rig).unwrap();
        match Controller::new(&rig, stack) {
            Err(ConfigError::Bounds(e)) => {
                assert!(expect(&e), "{e}");
                assert!(!e.to_string().is_empty());
            }
            other => panic!("accepted or wrong error: {:?}", other.err()),
        }
    };
    let field = |index: usize, field: BoundField| move |e: &BoundsError| matches!(e, BoundsError::Joint { index: i, error } if *i == index && error.field == field);
    check(&|b| b.period_s = 0.0, &|e| {
        matches!(e, BoundsError::Period(_))
    });
    check(&|b| b.period_s = f64::NAN, &|e| {
        matches!(e, BoundsError::Period(_))
    });
    check(
        &|b| {
            b.joints.pop();
        },
        &|e| {
            matches!(
                e,
                BoundsError::Count {
                    expected: 6,
                    got: 5
                }
            )
        },
    );
    check(
        &|b| b.joints[2].lower = f64::NAN,
        &field(2, BoundField::Lower),
    );
    check(
        &|b| {
            b.joints[3].lower = 1.0;
            b.joints[3].upper = 0.5;
        },
        &field(3, BoundField::Upper),
    );
    check(
        &|b| b.joints[4].max_velocity = 0.0,
        &field(4, BoundField::MaxVelocity),
    );
    check(
        &|b| b.joints[4].max_velocity = f64::INFINITY,
        &field(4, BoundField::MaxVelocity),
    );
    check(
        &|b| b.joints[5].max_acceleration = -1.0,
        &field(5, BoundField::MaxAcceleration),
    );
    // A NaN speed bound is refused also where every model gives its own (the smaller of the two
    // would otherwise drop the NaN).
    let experiment = pair::experiment();
    let experiment_rig = Rig::from_pair(&experiment);
    assert!(experiment_rig
        .arms()
        .iter()
        .flat_map(|a| a.model.joints())
        .all(|j| j.max_velocity.is_some()));
    let mut config = pair::config(&experiment, false);
    config.bounds = Some(JointBounds::from_rig(&experiment_rig, 0.01, f64::NAN));
    match Controller::new(&experiment_rig, config.stack(&experiment_rig).unwrap()) {
        Err(ConfigError::Bounds(e)) => assert!(field(0, BoundField::MaxVelocity)(&e), "{e}"),
        other => panic!("accepted or wrong error: {:?}", other.err()),
    }
    // The previous command: right length, finite.
    let mut config = pair::config(&arms, true);
    config.bounds = Some(JointBounds::from_rig(&rig, 0.01, 1.0));
    let mut controller = Controller::new(&rig, config.stack(&rig).unwrap()).unwrap();
    assert!(controller.set_previous_command(&[0.0; 5]).is_err());
    assert!(controller
        .set_previous_command(&[0.0, 0.0, f64::NAN, 0.0, 0.0, 0.0])
        .is_err());
    assert!(controller.set_previous_command(&[0.1; 6]).is_ok());
    // Without hard bounds it has no effect, but the values are checked the same way.
    let mut controller =
        Controller::new(&rig, pair::config(&arms, true).stack(&rig).unwrap()).unwrap();
    assert!(matches!(
        controller.set_previous_command(&[0.0; 5]),
        Err(TargetError::WrongLength {
            expected: 6,
            got: 5
        })
    ));
    assert!(matches!(
        controller.set_previous_command(&[0.0, 0.0, f64::INFINITY, 0.0, 0.0, 0.0]),
        Err(TargetError::NonFinite)
    ));
    assert!(controller.set_previous_command(&[0.1; 6]).is_ok());
    // A task id of no task of this controller has no error (as it has no name or level).
    let unknown = TaskId(controller.task_count());
    assert!(controller.task_error(unknown).is_none() && controller.task_name(unknown).is_none());
    assert_eq!(controller.task_error(TaskId(0)).map(<[f64]>::len), Some(6));
}

/// The planar pair's cooperative controller at its start (q_A2 = 1.2 rad), the master's target
/// 0.6 m along −x: the motion drives q_A2 up. Returns the controller and the start.
fn pulled_up(arms: &DualArm, config: &CooperativeConfig) -> (pair::Cooperative, Vec<f64>) {
    let q_a = [0.3, 1.2, -0.6];
    let q_b = [0.4, -1.0, 0.3];
    let mut c = pair::cooperative(arms, config, &q_a, &q_b);
    let mut target = *pair::kinematics(arms, &q_a, &q_b).world_from_a_tool();
    target.translation.vector.x -= 0.6;
    c.controller
        .set_pose_target(c.master, &target, &Twist::zeros())
        .unwrap();
    (c, pair::stacked(&q_a, &q_b))
}

/// A robot that moves by each command `d` periods after it is sent (a pure delay, as the
/// simulator's hardware model): driven into a position bound, its joint overshoots the bound and
/// swings about it when the box is computed at the measured position, and stays inside with
/// `latency_periods = d` (the box kept at the position where the command starts to act).
#[test]
fn with_its_latency_a_delayed_joint_stops_at_its_bound() {
    let arms = pair::planar();
    let rig = Rig::from_pair(&arms);
    let dt = 0.01;
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        for delay in [1usize, 2, 3] {
            // The worst excursion past q_A2's upper bound, with and without the latency.
            let mut beyond = [f64::NEG_INFINITY; 2];
            for (case, latency) in [0, delay].into_iter().enumerate() {
                let mut config = pair::config(&arms, true);
                config.hierarchy = form;
                let mut bounds = JointBounds::from_rig(&rig, dt, 1.0).with_latency(latency);
                // q_A2 starts at 1.2 rad; the target below pulls it up into 1.3 rad.
                bounds.joints[1].upper = 1.3;
                config.bounds = Some(bounds);
                let (mut c, mut q) = pulled_up(&arms, &config);
                // The commands on their way: the robot executes the one sent `delay` periods ago.
                let mut in_flight = vec![[0.0; 6]; delay];
                let mut out = [0.0; 6];
                for k in 0..400 {
                    let status = c.controller.step(&q, &mut out);
                    assert_eq!(status.outcome, StepOutcome::Ok, "step {k}");
                    // Outside means the measured position, whatever is predicted.
                    assert_eq!(status.bounds.outside_joints, (q[1] > 1.3) as u16);
                    let applied = in_flight.remove(0);
                    in_flight.push(out);
                    for i in 0..6 {
                        q[i] += applied[i] * dt;
                    }
                    beyond[case] = beyond[case].max(q[1] - 1.3);
                }
            }
            assert!(
                beyond[0] > 1e-3,
                "{form:?} delay {delay}: without the latency only {} past",
                beyond[0]
            );
            // The bound is reached (the target lies beyond it), not crossed.
            assert!(
                beyond[1] > -1e-3 && beyond[1] <= 1e-12,
                "{form:?} delay {delay}: {} past the bound with its latency",
                beyond[1]
            );
        }
    }
}

/// Regression: a joint whose bounds meet (`lower == upper`, a joint locked in place, which the DH
/// and URDF loaders accept) was refused ("upper must be above lower"), so that a model with one
/// made no controller with hard bounds (and a scenario, whose hard bounds default to on, no run).
/// Its box is `[0, 0]`: it is held still while the others move.
#[test]
fn a_joint_whose_bounds_meet_is_held_still() {
    use dualarm::kinematics::Arm;
    use dualarm::model::dh::parse_dh_toml;
    let locked = parse_dh_toml(
        r#"
name = "planar3r_locked"
convention = "standard"
[[joints]]
name = "q1"
a = 1.0
alpha = 0.0
d = 0.0
theta = 0.0
[[joints]]
name = "q2"
a = 1.0
alpha = 0.0
d = 0.0
theta = 0.0
lower = 1.2
upper = 1.2
[[joints]]
name = "q3"
a = 0.5
alpha = 0.0
d = 0.0
theta = 0.0
"#,
        std::path::Path::new("planar3r_locked.toml"),
    )
    .unwrap();
    let planar = pair::planar();
    let arms = DualArm {
        a: Arm {
            model: locked,
            world_from_base: planar.a.world_from_base,
        },
        b: planar.b,
    };
    let rig = Rig::from_pair(&arms);
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        for accel in [None, Some(5.0)] {
            let mut config = pair::config(&arms, true);
            config.hierarchy = form;
            // The master's tool position only: with q_A2 locked, five joints for five rows.
            config.master_components = dualarm::spatial::Components::PLANAR_POSITION;
            let mut bounds = JointBounds::from_rig(&rig, 0.01, 0.5);
            assert_eq!((bounds.joints[1].lower, bounds.joints[1].upper), (1.2, 1.2));
            if let Some(a) = accel {
                for b in &mut bounds.joints {
                    b.max_acceleration = a;
                }
            }
            config.bounds = Some(bounds);
            // (Not q_A3 = -0.6: there A's joints 1 and 3 and its tool are nearly in line, so that
            // q_A1 and q_A3 alone can hardly move the tool.)
            let q_a = [0.3, 1.2, 0.5];
            let q_b = [0.4, -1.0, 0.3];
            let mut c = pair::cooperative(&arms, &config, &q_a, &q_b);
            let mut target = *pair::kinematics(&arms, &q_a, &q_b).world_from_a_tool();
            target.translation.vector.y += 0.1;
            c.controller
                .set_pose_target(c.master, &target, &Twist::zeros())
                .unwrap();
            let start = pair::stacked(&q_a, &q_b);
            let mut q = start.clone();
            let mut out = [0.0; 6];
            let mut moved = 0.0f64;
            for k in 0..200 {
                let status = c.controller.step(&q, &mut out);
                assert_eq!(status.outcome, StepOutcome::Ok, "{form:?} step {k}");
                assert!(status.bounds.feasible, "{form:?} step {k}");
                assert_eq!(out[1], 0.0, "{form:?} step {k}: the locked joint moves");
                for i in 0..6 {
                    q[i] += out[i] * 0.01;
                }
                for i in [0, 2, 3, 4, 5] {
                    moved = moved.max((q[i] - start[i]).abs());
                }
            }
            assert_eq!(q[1], 1.2);
            // The other joints still follow the target.
            assert!(moved > 0.01, "{form:?}: nothing moved ({moved})");
        }
    }
}

/// Regression: a previous command beyond the speed bound by more than `a·Δt` (set from outside, e.g.
/// a rig measured moving faster than its bound) leaves no command that keeps both the speed and the
/// acceleration bound; the speed bound wins, and the command jumps by more than `a·Δt`. The step
/// reported the box feasible all the same, so that a loop trusting `feasible` took the jump for an
/// admissible change. The joint's box is empty: it counts as infeasible.
#[test]
fn a_previous_command_beyond_the_speed_bound_makes_the_box_infeasible() {
    use dualarm::controller::JointBound;
    let bound = JointBound::new(-1.0, 1.0, 1.0).with_acceleration(10.0);
    let bounds = JointBounds {
        period_s: 0.01, // a·Δt = 0.1
        joints: vec![bound; 2],
        latency_periods: 0,
        max_scale_rise_per_s: f64::INFINITY,
    };
    let (mut lower, mut upper) = ([0.0; 2], [0.0; 2]);
    // Joint 0 at 5 rad/s, joint 1 within a·Δt of its speed bound.
    let report = bounds.velocity_box(&[0.0, 0.0], &[5.0, 1.05], 10.0, &mut lower, &mut upper);
    assert_eq!((lower[0], upper[0]), (1.0, 1.0));
    assert!((lower[1] - 0.95).abs() < 1e-15 && upper[1] == 1.0);
    assert_eq!(report.infeasible, 1, "{report:?}");
    assert_eq!(report.outside, 0);

    // Through the controller.
    let arms = pair::planar();
    let rig = Rig::from_pair(&arms);
    let mut config = pair::config(&arms, true);
    let mut bounds = JointBounds::from_rig(&rig, 0.01, 1.0);
    for b in &mut bounds.joints {
        b.max_acceleration = 10.0;
    }
    config.bounds = Some(bounds);
    let q_a = [0.3, 1.2, 0.5];
    let q_b = [0.4, -1.0, 0.3];
    let mut c = pair::cooperative(&arms, &config, &q_a, &q_b);
    let q = pair::stacked(&q_a, &q_b);
    let mut out = [0.0; 6];
    c.controller
        .set_previous_command(&[-4.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        .unwrap();
    let status = c.controller.step(&q, &mut out);
    assert_eq!(status.outcome, StepOutcome::Ok);
    assert_eq!(out[0], -1.0);
    assert!(!status.bounds.feasible, "{:?}", status.bounds);
    assert_eq!(status.bounds.infeasible_joints, 1);
    // From then on the command is within a·Δt of the previous one: feasible again.
    let status = c.controller.step(&q, &mut out);
    assert!(status.bounds.feasible, "{:?}", status.bounds);
}

/// Regression: a failed step (here a non-finite joint position) sends zero, so that no level
/// contributed anything, yet its status said every level fit (each level's `scale` 1,
/// `bounds.min_scale` 1) after a step in which the bounds had scaled them. A failed step under hard
/// bounds reports scale 0 for every level, no joint at an edge and saturation in the null space not
/// run, as the simulator's log already writes it.
#[test]
fn without_hard_bounds_a_failed_step_also_reports_that_no_level_contributed() {
    let arms = pair::planar();
    let config = pair::config(&arms, true);
    assert!(config.bounds.is_none());
    let q_a = [0.3, 1.2, 0.5];
    let q_b = [0.4, -1.0, 0.3];
    let mut c = pair::cooperative(&arms, &config, &q_a, &q_b);
    let q = pair::stacked(&q_a, &q_b);
    let mut out = [0.0; 6];
    assert_eq!(c.controller.step(&q, &mut out).outcome, StepOutcome::Ok);
    let mut bad = q.clone();
    bad[4] = f64::INFINITY;
    for status in [
        c.controller.step(&bad, &mut out),
        c.controller.step(&q[..5], &mut out),
    ] {
        assert_ne!(status.outcome, StepOutcome::Ok);
        assert_eq!(out, [0.0; 6]);
        assert!(!status.bounds.enabled);
        assert_eq!(status.bounds.min_scale, 0.0, "{:?}", status.bounds);
        assert!(!status.levels().is_empty());
        for level in status.levels() {
            assert_eq!((level.scale, level.saturated, level.met), (0.0, 0, false));
        }
    }
    let status = c.controller.step(&q, &mut out);
    assert_eq!(status.outcome, StepOutcome::Ok);
    assert_eq!(status.bounds.min_scale, 1.0);
    assert!(status.levels().iter().all(|l| l.scale == 1.0));
}

#[test]
fn a_failed_step_reports_that_no_level_contributed() {
    let arms = pair::planar();
    let rig = Rig::from_pair(&arms);
    let mut config = pair::config(&arms, true);
    config.bounds = Some(JointBounds::from_rig(&rig, 0.01, 0.05));
    let q_a = [0.3, 1.2, 0.5];
    let q_b = [0.4, -1.0, 0.3];
    let mut c = pair::cooperative(&arms, &config, &q_a, &q_b);
    let mut target = *pair::kinematics(&arms, &q_a, &q_b).world_from_a_tool();
    target.translation.vector.y += 0.5;
    c.controller
        .set_pose_target(c.master, &target, &Twist::zeros())
        .unwrap();
    let q = pair::stacked(&q_a, &q_b);
    let mut out = [0.0; 6];
    let status = c.controller.step(&q, &mut out);
    assert_eq!(status.outcome, StepOutcome::Ok);
    assert!(
        status.bounds.active && status.bounds.at_edge > 0,
        "{status:?}"
    );
    assert!(status.levels()[1].scale < 1.0, "{status:?}");
    let mut bad = q.clone();
    bad[2] = f64::NAN;
    let status = c.controller.step(&bad, &mut out);
    assert_eq!(status.outcome, StepOutcome::NonFiniteInput);
    assert_eq!(out, [0.0; 6]);
    assert!(status.bounds.enabled);
    assert_eq!(status.bounds.min_scale, 0.0, "{:?}", status.bounds);
    assert_eq!(status.bounds.at_edge, 0);
    assert!(!status.bounds.active);
    for level in status.levels() {
        assert_eq!((level.scale, level.saturated), (0.0, 0), "{level:?}");
    }
    let status = c.controller.step(&q[..5], &mut out);
    assert_eq!(status.outcome, StepOutcome::WrongLength);
    assert_eq!(status.bounds.min_scale, 0.0, "{:?}", status.bounds);
    // A step that succeeds again reports its own scales.
    let status = c.controller.step(&q, &mut out);
    assert_eq!(status.outcome, StepOutcome::Ok);
    assert!(status.bounds.min_scale > 0.0, "{:?}", status.bounds);
}

/// One good step at `q` (then moved by it over `dt`): its command, which must lie within `a·dt`
/// of `braking` on every joint.
fn continues_from(
    c: &mut pair::Cooperative,
    q: &mut [f64],
    braking: &[f64; 6],
    (a, dt): (f64, f64),
    what: &str,
) -> [f64; 6] {
    let mut out = [0.0; 6];
    assert_eq!(c.controller.step(q, &mut out).outcome, StepOutcome::Ok);
    for i in 0..6 {
        assert!(
            (out[i] - braking[i]).abs() <= a * dt * (1.0 + 1e-12),
            "{what} joint {i}: {} after braking at {}",
            out[i],
            braking[i]
        );
        q[i] += out[i] * dt;
    }
    out
}

/// Under acceleration bounds a failed step (a non-finite position, a missing target) does not tell
/// a robot at speed to stop within one period: each joint's command moves towards zero by `a·Δt`,
/// step after step, until it is zero; the position bounds hold on the way (the braking bound), and
/// a step that succeeds again starts from the braking command (also after a step that could not
/// write its command). Without an acceleration bound the
/// command is zero, as without hard bounds.
#[test]
fn under_acceleration_bounds_a_failed_step_brakes_within_them() {
    let arms = pair::planar();
    let rig = Rig::from_pair(&arms);
    let dt = 0.01;
    let a = 2.0;
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        let mut config = pair::config(&arms, true);
        config.hierarchy = form;
        let mut bounds = JointBounds::from_rig(&rig, dt, 1.0);
        for b in &mut bounds.joints {
            b.max_acceleration = a;
        }
        // q_A2 (1.2 rad at the start) bounded ahead of the motion below.
        bounds.joints[1].upper = 1.5;
        config.bounds = Some(bounds.clone());
        let (mut c, mut q) = pulled_up(&arms, &config);
        let mut out = [0.0; 6];
        let mut previous = [0.0; 6];
        // Up to speed.
        for _ in 0..60 {
            assert_eq!(c.controller.step(&q, &mut out).outcome, StepOutcome::Ok);
            for i in 0..6 {
                q[i] += out[i] * dt;
            }
            previous = out;
        }
        let fastest = previous.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(fastest > 0.3, "{form:?}: only {fastest} rad/s");
        // A short failure: three braking steps, then a good step continues from the braking
        // command (still fast) within a·Δt, not from zero.
        let mut bad = q.clone();
        bad[4] = f64::NAN;
        let mut braking = previous;
        for _ in 0..3 {
            let status = c.controller.step(&bad, &mut out);
            assert_eq!(status.outcome, StepOutcome::NonFiniteInput);
            braking = out;
            for i in 0..6 {
                q[i] += out[i] * dt;
            }
        }
        let braking_fastest = braking.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(braking_fastest > 10.0 * a * dt, "{form:?}: {braking:?}");
        previous = continues_from(&mut c, &mut q, &braking, (a, dt), &format!("{form:?}"));
        // A step that cannot write its command (an output of the wrong length) counts as one
        // that braked: the next good step is within a·Δt of the braking command, not of rest.
        let mut short = [0.0; 5];
        let status = c.controller.step(&q, &mut short);
        assert_eq!(status.outcome, StepOutcome::WrongLength);
        let braking = previous.map(|v| v - v.clamp(-a * dt, a * dt));
        for i in 0..6 {
            q[i] += braking[i] * dt;
        }
        let what = format!("{form:?}, after an unwritten step");
        previous = continues_from(&mut c, &mut q, &braking, (a, dt), &what);
        let fastest = previous.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // Then the sensors fail for good: the commands ramp down at a·Δt per period, to zero.
        let mut bad = q.clone();
        bad[4] = f64::NAN;
        let mut stopped = None;
        for k in 0..200 {
            let status = c.controller.step(&bad, &mut out);
            assert_eq!(status.outcome, StepOutcome::NonFiniteInput);
            for i in 0..6 {
                let expected = previous[i] - previous[i].clamp(-a * dt, a * dt);
                assert_eq!(out[i], expected, "{form:?} step {k} joint {i}");
                q[i] += out[i] * dt;
                assert!(q[i] <= bounds.joints[i].upper && q[i] >= bounds.joints[i].lower);
            }
            previous = out;
            if out == [0.0; 6] {
                stopped.get_or_insert(k);
            }
        }
        // From the fastest joint's speed at a rad/s²: within its time to stop, plus a period.
        let stopped = stopped.expect("the command reaches zero");
        assert!(
            stopped as f64 <= fastest / (a * dt) + 1.0,
            "{form:?}: zero after {stopped} periods"
        );
        // The next good step starts from the braking command (here zero) within a·Δt.
        assert_eq!(c.controller.step(&q, &mut out).outcome, StepOutcome::Ok);
        assert!(
            out.iter().all(|v| v.abs() <= a * dt * (1.0 + 1e-12)),
            "{out:?}"
        );
    }
    // No acceleration bound: zero at once.
    let mut config = pair::config(&arms, true);
    config.bounds = Some(JointBounds::from_rig(&rig, dt, 1.0));
    let mut c = pair::cooperative(&arms, &config, &[0.3, 1.2, -0.6], &[0.4, -1.0, 0.3]);
    let q = pair::stacked(&[0.3, 1.2, -0.6], &[0.4, -1.0, 0.3]);
    let mut out = [0.0; 6];
    c.controller.set_previous_command(&[0.5; 6]).unwrap();
    let mut bad = q.clone();
    bad[0] = f64::INFINITY;
    assert_eq!(
        c.controller.step(&bad, &mut out).outcome,
        StepOutcome::NonFiniteInput
    );
    assert_eq!(out, [0.0; 6]);
}

/// With `max_scale_rise_per_s = r`, no level's scale rises by more than r·Δt from one step to the
/// next, and every command stays in its box; a level that was scaled comes back to 1. Jaco + LWR
/// 4+ with narrow position bounds on the master's joints and a master target that jumps every 300
/// steps (near, or out of reach), both forms and both inverses. The same runs without the limit
/// rise by more than 0.5 in a step (on a new target), which the limit turns into ramps of exactly
/// r·Δt a step; in the exact form the command changes by less than 0.01 rad/s a step all along a
/// ramp, the step where the level reaches 1 again included. (The paper form still jumps, by about
/// 0.6 rad/s, where a returning level stops being solved through `(J_i·P₁···P_{i−1})⁺` and
/// contributes eq. (16)'s term again, with or without the limit: docs/controller.md.)
#[test]
fn with_a_rise_limit_a_scaled_level_comes_back_no_faster() {
    let arms = pair::experiment();
    let rig = Rig::from_pair(&arms);
    let dt = 1e-3;
    let rise = 5.0;
    let centre = pair::stacked(&pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        for inverse in [InverseMethod::DAMPED, InverseMethod::EXACT] {
            let mut largest_rise = [0.0f64; 2];
            for (run, limit) in [f64::INFINITY, rise].into_iter().enumerate() {
                let mut config = pair::config(&arms, false);
                config.hierarchy = form;
                config.inverse = inverse;
                let mut bounds = JointBounds::from_rig(&rig, dt, 1.0).with_max_scale_rise(limit);
                for (i, b) in bounds.joints.iter_mut().enumerate().take(6) {
                    b.lower = b.lower.max(centre[i] - 0.05);
                    b.upper = b.upper.min(centre[i] + 0.05);
                }
                config.bounds = Some(bounds);
                let mut c =
                    pair::cooperative(&arms, &config, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
                let start = *pair::kinematics(&arms, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B)
                    .world_from_a_tool();
                let mut rng = Rng::new(0x71_5e);
                let mut q = centre.clone();
                let mut out = [0.0; 13];
                let mut previous = [1.0f64; 8];
                let (mut ramped, mut scaled) = (0usize, 0usize);
                let mut last = [0.0; 13];
                let (mut rejoin_change, mut ramp_change) = (0.0f64, 0.0f64);
                for k in 0..3_000 {
                    if k % 300 == 0 {
                        // Near (reachable inside the bounds) or out of reach of them.
                        let reach = if (k / 300) % 2 == 0 { 0.01 } else { 0.2 };
                        let mut target = start;
                        for axis in 0..3 {
                            target.translation.vector[axis] += rng.range(-reach, reach);
                        }
                        if k >= 2_400 {
                            target = start;
                        }
                        c.controller
                            .set_pose_target(c.master, &target, &Twist::zeros())
                            .unwrap();
                    }
                    let status = c.controller.step(&q, &mut out);
                    assert_eq!(status.outcome, StepOutcome::Ok, "{form:?} {inverse:?} {k}");
                    let (lo, hi) = c.controller.velocity_box().unwrap();
                    for i in 0..13 {
                        assert!(out[i] >= lo[i] && out[i] <= hi[i], "{form:?} step {k}");
                        q[i] += out[i] * dt;
                    }
                    let change = out
                        .iter()
                        .zip(&last)
                        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                    last = out;
                    if k % 300 > 1 {
                        for (level, before) in status.levels().iter().zip(&previous) {
                            if level.scale == 1.0 && *before < 1.0 {
                                rejoin_change = rejoin_change.max(change);
                            } else if level.scale > *before {
                                ramp_change = ramp_change.max(change);
                            }
                        }
                    }
                    for (level, before) in status.levels().iter().zip(previous.iter_mut()) {
                        let up = level.scale - *before;
                        largest_rise[run] = largest_rise[run].max(up);
                        if limit.is_finite() {
                            assert!(
                                up <= rise * dt + 1e-12,
                                "{form:?} {inverse:?} step {k}: {before} → {}",
                                level.scale
                            );
                            ramped += (up > 0.0 && (up - rise * dt).abs() < 1e-12) as usize;
                        }
                        scaled += (level.scale < 0.5) as usize;
                        *before = level.scale;
                    }
                }
                assert!(
                    scaled > 100,
                    "{form:?} {inverse:?}: scaled in {scaled} steps"
                );
                // Back at the start's pose at the end: every level back to full scale.
                assert!(previous.iter().all(|s| *s == 1.0), "{previous:?}");
                if limit.is_finite() {
                    assert!(ramped > 100, "{form:?} {inverse:?}: ramped {ramped} steps");
                    if form == HierarchyForm::Exact {
                        // Measured 0.0019 rad/s on the rejoining steps, 0.0050 on the ramps.
                        assert!(
                            rejoin_change < 0.01 && ramp_change < 0.01,
                            "{inverse:?}: {rejoin_change} rad/s rejoining, {ramp_change} ramping"
                        );
                    }
                }
            }
            assert!(
                largest_rise[0] > 0.5,
                "{form:?} {inverse:?}: without the limit the largest rise is {}",
                largest_rise[0]
            );
        }
    }
}

/// Under a rise limit a failed step (here a non-finite joint reading) leaves the levels' last good
/// scales: the next good step has every level at full scale again, not held to `r·Δt` as if the
/// levels started again from 0 (one bad reading must not hold the relative task back).
#[test]
fn with_a_rise_limit_a_failed_step_does_not_restart_the_levels() {
    let arms = pair::experiment();
    let rig = Rig::from_pair(&arms);
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        let mut config = pair::config(&arms, false);
        config.hierarchy = form;
        config.bounds = Some(JointBounds::from_rig(&rig, 1e-3, 1.0).with_max_scale_rise(5.0));
        let mut c = pair::cooperative(&arms, &config, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
        let q = pair::stacked(&pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
        let mut out = [0.0; 13];
        let full = |status: &dualarm::controller::StepStatus| {
            status.levels().iter().all(|l| l.scale == 1.0)
        };
        let status = c.controller.step(&q, &mut out);
        assert!(
            status.outcome == StepOutcome::Ok && full(&status),
            "{status:?}"
        );
        let mut bad = q.clone();
        bad[3] = f64::NAN;
        let failed = c.controller.step(&bad, &mut out);
        assert_ne!(failed.outcome, StepOutcome::Ok);
        assert!(failed.levels().iter().all(|l| l.scale == 0.0));
        let status = c.controller.step(&q, &mut out);
        assert!(
            status.outcome == StepOutcome::Ok && full(&status),
            "{form:?}: {status:?}"
        );
    }
}

/// Each level names the joints it holds at an edge: as many as its count, each once; in this run
/// (no rise limit, no level dropped by the final check) every level scaled below 1 names what holds
/// it back, joints it holds or the joint that stopped it; none after a failed step, and no list
/// for a level the stack does not have. On the Jaco + LWR 4+ stack started off both targets, with
/// a speed bound of 0.05 rad/s on every joint while the master's target moves at 0.1 m/s. (That
/// they are at their edge in the level's own solution: `sns_qp.rs`.)
#[test]
fn each_level_names_the_joints_it_holds() {
    let arms = pair::experiment();
    let rig = Rig::from_pair(&arms);
    let data = pair::kinematics(&arms, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
    for form in [HierarchyForm::Paper, HierarchyForm::Exact] {
        let mut config = pair::config(&arms, false);
        config.hierarchy = form;
        config.bounds = Some(JointBounds::from_rig(&rig, 1e-3, 0.05));
        let mut c = pair::cooperative(&arms, &config, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
        let mut q = pair::stacked(&pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
        for (i, p) in q.iter_mut().enumerate() {
            *p += 0.03 * ((i % 3) as f64 - 1.0);
        }
        let mut out = [0.0; 13];
        let (mut held_steps, mut limited_steps) = (0, 0);
        for k in 0..400 {
            // The master's target moves on a circle (a feed-forward of 0.1 m/s).
            let t = k as f64 * 1e-3;
            let velocity = Twist::new(
                0.1 * (3.0 * t).cos(),
                0.1 * (3.0 * t).sin(),
                0.05,
                0.0,
                0.0,
                0.0,
            );
            let mut pose = *data.world_from_a_tool();
            pose.translation.vector += velocity.fixed_rows::<3>(0) * t;
            c.controller
                .set_pose_target(c.master, &pose, &velocity)
                .unwrap();
            let status = c.controller.step(&q, &mut out);
            assert_eq!(status.outcome, StepOutcome::Ok, "{form:?} step {k}");
            for (level, report) in status.levels().iter().enumerate() {
                let held = c.controller.saturated_joints(level).unwrap();
                let what = format!("{form:?} step {k} level {level}: {report:?}, {held:?}");
                assert_eq!(held.len(), report.saturated as usize, "{what}");
                for (p, &j) in held.iter().enumerate() {
                    assert!(j < 13 && !held[..p].contains(&j), "{what}");
                }
                if report.scale < 1.0 {
                    assert!(
                        !held.is_empty() || report.limiting_joint.is_some(),
                        "{what}"
                    );
                }
                if let Some(j) = report.limiting_joint {
                    assert!(report.scale < 1.0 && j < 13, "{what}");
                    limited_steps += 1;
                }
                held_steps += !held.is_empty() as usize;
            }
            assert!(c.controller.saturated_joints(status.level_count).is_none());
            for (p, v) in q.iter_mut().zip(&out) {
                *p += v * 1e-3;
            }
        }
        assert!(
            held_steps > 0 && limited_steps > 0,
            "{form:?}: joints held in {held_steps} level-steps, a limiting joint in {limited_steps}"
        );
        // A failed step sends no level's command: nothing is held.
        let mut bad = q.clone();
        bad[3] = f64::NAN;
        let status = c.controller.step(&bad, &mut out);
        assert_eq!(status.outcome, StepOutcome::NonFiniteInput);
        for (level, report) in status.levels().iter().enumerate() {
            assert_eq!(c.controller.saturated_joints(level), Some(&[][..]));
            assert_eq!(report.limiting_joint, None);
        }
    }
}
