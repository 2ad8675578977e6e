//! Hard bounds are never crossed in closed loop: 1 200 randomized runs of the cooperative stack
//! (planar 3R + 3R and Jaco + LWR 4+), each with a random base of B in reach, a random start, a random
//! line for the master's tool, one or two position bounds placed across the motion the stack makes
//! without them, repulsion gains h of 5-40, priorities automatic or explicit, both activations,
//! both forms and both inverses, some with an acceleration bound, a third with a rise limit on the
//! levels' scales (`max_scale_rise_per_s`). Each run integrates the command exactly
//! (`q ← q + q̇·Δt`) and checks every step: no position outside its bounds, no speed above its
//! bound, no change of command above `a·Δt`. The same runs with the soft repulsion alone cross
//! the bounds in a good share of them (the runs test something).

use crate::pair;
use crate::sns_qp::below;

use dualarm::controller::{
    Activation, ArmSet, CooperativeConfig, JointBounds, JointLimit, PriorityMode, StepOutcome,
};
use dualarm::kinematics::{Arm, DualArm, Rig};
use dualarm::linalg::{HierarchyForm, InverseMethod};
use dualarm::random::Rng;
use dualarm::spatial::{pose_from_xyz_rpy, Pose, Twist};

const DT: f64 = 0.01;
const STEPS: usize = 200;
const SPEED: f64 = 1.5;

struct Run {
    arms: DualArm,
    planar: bool,
    q_a: Vec<f64>,
    q_b: Vec<f64>,
    /// The master's line: direction times length (m), over the run.
    line: [f64; 3],
}

fn draw_run(rng: &mut Rng, planar: bool) -> Run {
    if planar {
        let base = pair::planar();
        let distance = rng.range(2.0, 3.2);
        let angle = rng.range(-0.4, 0.4);
        let arms = DualArm {
            a: base.a.clone(),
            b: Arm {
                model: base.b.model.clone(),
                world_from_base: pose_from_xyz_rpy(
                    [distance * angle.cos(), distance * angle.sin(), 0.0],
                    [0.0, 0.0, std::f64::consts::PI + rng.range(-0.3, 0.3)],
                ),
            },
        };
        let q_a = vec![
            rng.range(-0.6, 0.6),
            rng.range(0.3, 1.5),
            rng.range(-1.2, 0.0),
        ];
        let q_b = vec![
            rng.range(-0.6, 0.6),
            rng.range(-1.5, -0.3),
            rng.range(0.0, 1.2),
        ];
        let heading = rng.range(0.0, std::f64::consts::TAU);
        let length = rng.range(0.2, 0.6);
        Run {
            arms,
            planar,
            q_a,
            q_b,
            line: [length * heading.cos(), length * heading.sin(), 0.0],
        }
    } else {
        let base = pair::experiment();
        let arms = DualArm {
            a: base.a.clone(),
            b: Arm {
                model: base.b.model.clone(),
                world_from_base: pose_from_xyz_rpy(
                    [
                        rng.range(1.40, 1.56),
                        rng.range(-0.06, 0.06),
                        rng.range(-0.04, 0.04),
                    ],
                    [0.0, 0.0, std::f64::consts::PI + rng.range(-0.05, 0.05)],
                ),
            },
        };
        let q_a = pair::perturb(&pair::EXPERIMENT_Q_A, 0.08, rng);
        let q_b = pair::perturb(&pair::EXPERIMENT_Q_B, 0.08, rng);
        let mut direction = [rng.normal(), rng.normal(), rng.normal()];
        let norm = direction.iter().map(|v| v * v).sum::<f64>().sqrt();
        let length = rng.range(0.05, 0.15);
        for v in &mut direction {
            *v *= length / norm;
        }
        Run {
            arms,
            planar,
            q_a,
            q_b,
            line: direction,
        }
    }
}

struct Options {
    form: HierarchyForm,
    inverse: InverseMethod,
    activation: Activation,
    priority: PriorityMode,
    gain: f64,
    acceleration: Option<f64>,
}

fn draw_options(rng: &mut Rng) -> Options {
    Options {
        form: [HierarchyForm::Paper, HierarchyForm::Exact][below(rng, 2)],
        inverse: [InverseMethod::DAMPED, InverseMethod::EXACT][below(rng, 2)],
        activation: [Activation::Smooth, Activation::Binary][below(rng, 2)],
        priority: [
            PriorityMode::Auto,
            PriorityMode::Explicit(ArmSet::of(&[0])),
            PriorityMode::Explicit(ArmSet::of(&[0, 1])),
            PriorityMode::Explicit(ArmSet::EMPTY),
        ][below(rng, 4)],
        gain: rng.range(5.0, 40.0),
        acceleration: (below(rng, 3) == 0).then(|| rng.range(10.0, 40.0)),
    }
}

/// One run: the joint positions of every step, the commands, and whether the controller stepped.
fn simulate(
    run: &Run,
    config: &CooperativeConfig,
    mut check: impl FnMut(&[f64], &[f64], &[f64]),
) -> Option<Vec<Vec<f64>>> {
    let rig = Rig::from_pair(&run.arms);
    let mut controller =
        dualarm::controller::Controller::new(&rig, config.stack(&rig).ok()?).ok()?;
    let relative = controller.task_id(&CooperativeConfig::relative_task_name(&rig, 1))?;
    let master = controller.task_id(&config.master_task_name(&rig))?;
    let data = pair::kinematics(&run.arms, &run.q_a, &run.q_b);
    controller
        .set_pose_target(relative, data.a_tool_from_b_tool(), &Twist::zeros())
        .ok()?;
    let start: Pose = *data.world_from_a_tool();
    let speed = [
        run.line[0] / (STEPS as f64 * DT),
        run.line[1] / (STEPS as f64 * DT),
        run.line[2] / (STEPS as f64 * DT),
    ];
    let twist = Twist::new(speed[0], speed[1], speed[2], 0.0, 0.0, 0.0);
    let mut q = pair::stacked(&run.q_a, &run.q_b);
    let n = q.len();
    let mut previous = vec![0.0; n];
    let mut qdot = vec![0.0; n];
    let mut path = vec![q.clone()];
    for k in 0..STEPS {
        let t = k as f64 * DT;
        let mut target = start;
        for (i, v) in speed.iter().enumerate() {
            target.translation.vector[i] += v * t;
        }
        controller.set_pose_target(master, &target, &twist).ok()?;
        let status = controller.step(&q, &mut qdot);
        if status.outcome != StepOutcome::Ok {
            return None;
        }
        check(&q, &qdot, &previous);
        for i in 0..n {
            q[i] += qdot[i] * DT;
        }
        previous.copy_from_slice(&qdot);
        path.push(q.clone());
    }
    Some(path)
}

#[test]
fn randomized_runs_never_cross_a_hard_bound() {
    let mut rng = Rng::new(0xb0_0d5);
    let (mut runs, mut soft_crossed) = (0, 0);
    let mut planar_runs = 0;
    let mut attempts = 0;
    while runs < 1_200 {
        attempts += 1;
        assert!(
            attempts < 4_000,
            "too few usable draws: {runs} of {attempts}"
        );
        let planar = runs % 2 == 0;
        let run = draw_run(&mut rng, planar);
        let options = draw_options(&mut rng);
        let rig = Rig::from_pair(&run.arms);
        let n = rig.dof();
        let mut config = pair::config(&run.arms, run.planar);
        config.hierarchy = options.form;
        config.inverse = options.inverse;
        config.activation = options.activation;
        config.priority = options.priority;
        // The motion without any limit.
        let Some(free) = simulate(&run, &config, |_, _, _| {}) else {
            continue;
        };
        // One or two bounds across it: on the joints that move most, a fraction of the way.
        let mut travel: Vec<(f64, usize)> = (0..n)
            .map(|i| {
                let (lo, hi) = free
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                        (a.min(q[i]), b.max(q[i]))
                    });
                (hi - lo, i)
            })
            .collect();
        travel.sort_by(|a, b| b.0.total_cmp(&a.0));
        if travel[0].0 < 0.05 {
            continue;
        }
        let start = &free[0];
        // A third of the runs with a rise limit on the levels' scales (from the run's index, so
        // that the draws stay those of the runs without).
        let rise = if runs % 3 == 1 { 5.0 } else { f64::INFINITY };
        let mut bounds = JointBounds::from_rig(&rig, DT, SPEED).with_max_scale_rise(rise);
        for b in &mut bounds.joints {
            b.lower = b.lower.min(-1e3);
            b.upper = b.upper.max(1e3);
            if let Some(a) = options.acceleration {
                b.max_acceleration = a;
            }
        }
        let count = 1 + below(&mut rng, 2);
        for &(amount, i) in travel.iter().take(count) {
            if amount < 0.02 {
                continue;
            }
            let (lo, hi) = free
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                    (a.min(q[i]), b.max(q[i]))
                });
            let fraction = rng.range(0.2, 0.7);
            let beta = 0.25 * amount;
            // The bound on the side the joint travels furthest from its start.
            let (lower, upper) = if hi - start[i] > start[i] - lo {
                let upper = start[i] + fraction * (hi - start[i]);
                (start[i] - 10.0, upper.max(start[i] + 0.6 * beta))
            } else {
                let lower = start[i] - fraction * (start[i] - lo);
                (lower.min(start[i] - 0.6 * beta), start[i] + 10.0)
            };
            bounds.joints[i].lower = lower;
            bounds.joints[i].upper = upper;
            config.joint_limits[i] =
                Some(JointLimit::symmetric_band(lower, upper, beta, options.gain));
        }
        // Soft only.
        let crossed = |path: &[Vec<f64>]| {
            path.iter().any(|q| {
                q.iter()
                    .zip(&bounds.joints)
                    .any(|(v, b)| *v < b.lower || *v > b.upper)
            })
        };
        let Some(soft) = simulate(&run, &config, |_, _, _| {}) else {
            continue;
        };
        // Hard.
        config.bounds = Some(bounds.clone());
        let checked = simulate(&run, &config, |q, qdot, previous| {
            for i in 0..n {
                let b = &bounds.joints[i];
                assert!(
                    qdot[i].abs() <= b.max_velocity,
                    "run {runs}: speed {} on joint {i}",
                    qdot[i]
                );
                if b.max_acceleration.is_finite() {
                    assert!(
                        (qdot[i] - previous[i]).abs() <= b.max_acceleration * DT * (1.0 + 1e-12),
                        "run {runs}: change {} on joint {i}",
                        qdot[i] - previous[i]
                    );
                }
                let next = q[i] + qdot[i] * DT;
                assert!(
                    next >= b.lower && next <= b.upper,
                    "run {runs} ({:?}, {:?}, {:?}): joint {i} at {next} outside [{}, {}]",
                    options.form,
                    options.inverse,
                    options.priority,
                    b.lower,
                    b.upper
                );
            }
        });
        let path = checked.expect("the bounded run steps");
        assert!(!crossed(&path));
        soft_crossed += crossed(&soft) as usize;
        planar_runs += planar as usize;
        runs += 1;
    }
    eprintln!(
        "{runs} runs ({planar_runs} planar): the soft repulsion alone crossed a bound in \
         {soft_crossed}; the hard bounds in none"
    );
    assert!(
        soft_crossed >= runs / 5,
        "only {soft_crossed} soft runs crossed"
    );
}
