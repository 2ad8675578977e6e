//! One full control step of eq. (16) (the cooperative preset of the stack: the master's new target,
//! forward kinematics and Jacobians included) for the paper's
//! experiment pair (Jaco 6 + LWR 4+ 7) and the planar 3+3 pair, with each inverse and form.
//!
//! Each call is one period of a closed 1 kHz loop (`support/circle.rs`): the master's target
//! moves along a circle (2 cm, 4 s a revolution; 5 cm for the planar pair) and the command is
//! integrated, so every step sees a new configuration, as on a robot. (A step timed again and again
//! at one configuration flatters it: its warm starts never see anything new.) The side-by-side
//! comparison with a C++ step over a table of 1024 configurations is `benches/versus_eigen.rs`.
//!
//! `cargo bench -p dualarm --bench controller`

// The same two-arm fixtures as the tests: one definition of the experiment's geometry and start.
#[path = "support/circle.rs"]
mod circle;
#[path = "../tests/core/pair.rs"]
mod pair;

use circle::CircleLoop;

use dualarm::controller::{CooperativeConfig, JointLimit};
use dualarm::kinematics::DualArm;
use dualarm::linalg::{HierarchyForm, InverseMethod};

fn main() {
    divan::main();
}

fn experiment(form: HierarchyForm, inverse: InverseMethod) -> CircleLoop {
    let arms = pair::experiment();
    let mut config = pair::config(&arms, false);
    config.hierarchy = form;
    config.inverse = inverse;
    // Both limits of Table 4 active at the start: the joint-limit term is computed and projected.
    config.joint_limits[2] = Some(JointLimit::symmetric_band(0.1, 0.59, 0.05, 20.0));
    config.joint_limits[6] = Some(JointLimit::symmetric_band(0.1, 0.88, 0.05, 20.0));
    setup(
        &arms,
        config,
        &pair::EXPERIMENT_Q_A,
        &pair::EXPERIMENT_Q_B,
        0.02,
    )
}

fn planar(form: HierarchyForm, inverse: InverseMethod) -> CircleLoop {
    planar_at(form, inverse, &[0.3, 1.2, -0.6], 0.05)
}

#[allow(clippy::approx_constant)] // 3.14 is Table 1's limit, not π
fn planar_at(
    form: HierarchyForm,
    inverse: InverseMethod,
    q_a: &[f64],
    radius_m: f64,
) -> CircleLoop {
    let arms = pair::planar();
    let mut config = pair::config(&arms, true);
    config.hierarchy = form;
    config.inverse = inverse;
    config.master_components = dualarm::spatial::Components::PLANAR_POSITION;
    config.joint_limits[1] = Some(JointLimit::symmetric_band(-1.7, 3.14, 0.2, 20.0));
    config.joint_limits[3] = Some(JointLimit::symmetric_band(-0.7, 3.14, 0.2, 20.0));
    setup(&arms, config, q_a, &[0.4, -1.0, 0.3], radius_m)
}

/// Both targets at the start's poses, the master's circle of `radius_m` starting there.
fn setup(
    arms: &DualArm,
    config: CooperativeConfig,
    q_a: &[f64],
    q_b: &[f64],
    radius_m: f64,
) -> CircleLoop {
    let c = pair::cooperative(arms, &config, q_a, q_b);
    let start = *pair::kinematics(arms, q_a, q_b).world_from_a_tool();
    CircleLoop::new(
        c.controller,
        c.master,
        pair::stacked(q_a, q_b),
        start,
        radius_m,
        REVOLUTION,
    )
}

/// One period of the loop.
fn run(bencher: divan::Bencher, mut s: CircleLoop) {
    bencher.bench_local(move || {
        let _ = divan::black_box(s.tick());
    });
}

#[divan::bench]
fn jaco_lwr_damped_paper(bencher: divan::Bencher) {
    run(
        bencher,
        experiment(HierarchyForm::Paper, InverseMethod::DAMPED),
    );
}

#[divan::bench]
fn jaco_lwr_exact_paper(bencher: divan::Bencher) {
    run(
        bencher,
        experiment(HierarchyForm::Paper, InverseMethod::EXACT),
    );
}

#[divan::bench]
fn jaco_lwr_damped_exact_form(bencher: divan::Bencher) {
    run(
        bencher,
        experiment(HierarchyForm::Exact, InverseMethod::DAMPED),
    );
}

#[divan::bench]
fn jaco_lwr_exact_exact_form(bencher: divan::Bencher) {
    run(
        bencher,
        experiment(HierarchyForm::Exact, InverseMethod::EXACT),
    );
}

#[divan::bench]
fn planar_damped_paper(bencher: divan::Bencher) {
    run(bencher, planar(HierarchyForm::Paper, InverseMethod::DAMPED));
}

#[divan::bench]
fn planar_exact_exact_form(bencher: divan::Bencher) {
    run(bencher, planar(HierarchyForm::Exact, InverseMethod::EXACT));
}

/// Arm A almost stretched (q_A2 = 0.02 rad) and its target circling 1 cm around its tool, half the
/// circle out of reach: its task Jacobian stays near singular, so the damped inverse takes its
/// damped path (second factorisation, σ_min by inverse iteration) in every step.
#[divan::bench]
fn planar_damped_paper_near_singular(bencher: divan::Bencher) {
    let mut s = planar_at(
        HierarchyForm::Paper,
        InverseMethod::DAMPED,
        &[0.3, 0.02, 0.0],
        0.01,
    );
    let status = s.tick();
    assert!(
        status.levels[1].inverse.damping > 0.0,
        "not near a singularity: {status:?}"
    );
    run(bencher, s);
}

/// How the 13-joint, 3-level step is bounded.
#[derive(Clone, Copy, PartialEq)]
enum Bounds {
    /// No hard bounds (the soft repulsion and the uniform speed bound only).
    Off,
    /// Hard bounds that the command never reaches on the whole circle (the model's ranges widened
    /// by 0.5 rad: the loop drives one Jaco joint to its model range after ~1 400 periods): the box
    /// is computed and checked, nothing more.
    Inactive,
    /// Two position bounds reached at the start: saturation in the null space runs whenever the
    /// loop moves those joints into them.
    Active,
    /// A speed bound far below what the command asks on most joints: many joints saturate and
    /// levels are scaled (a worst case).
    Saturated,
}

/// The periods of one revolution of the loop's circle. The three-level benchmarks time each of
/// them alone (one step a sample): how much saturation a bounded step needs changes along the
/// circle, so their median is that of every step of one whole revolution (divan's own choice of
/// sample size would time the first hundred steps only).
const REVOLUTION: usize = 4000;

/// The experiment pair with a third level (B's tool orientation in the world), the Table 4 limits,
/// and hard bounds off, inactive or active.
fn three_levels(form: HierarchyForm, bounds: Bounds) -> CircleLoop {
    use dualarm::controller::{JointBounds, Target, Task};
    use dualarm::kinematics::Rig;
    use dualarm::spatial::{Component, Components};
    let arms = pair::experiment();
    let rig = Rig::from_pair(&arms);
    let mut config = pair::config(&arms, false);
    config.hierarchy = form;
    config.joint_limits[2] = Some(JointLimit::symmetric_band(0.1, 0.59, 0.05, 20.0));
    config.joint_limits[6] = Some(JointLimit::symmetric_band(0.1, 0.88, 0.05, 20.0));
    let data = pair::kinematics(&arms, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
    let mut b_orientation = *data.world_from_b_tool();
    b_orientation.rotation = dualarm::spatial::pose_from_xyz_rpy([0.0; 3], [0.02, -0.01, 0.03])
        .rotation
        * b_orientation.rotation;
    config.lower_levels = vec![vec![Task::tool_pose("tool_b", 1)
        .with_components(Components::from_list(&[
            Component::Rx,
            Component::Ry,
            Component::Rz,
        ]))
        .with_target(Target::hold(b_orientation))]];
    let q = pair::stacked(&pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
    match bounds {
        Bounds::Off => {}
        Bounds::Inactive => {
            let mut b = JointBounds::from_rig(&rig, 1e-3, 2.0);
            for joint in &mut b.joints {
                joint.lower -= 0.5;
                joint.upper += 0.5;
            }
            config.bounds = Some(b);
        }
        Bounds::Active => {
            // The joints that the step moves most, each at a position bound it moves towards.
            let mut b = JointBounds::from_rig(&rig, 1e-3, 2.0);
            b.joints[0].lower = q[0] - 1e-6;
            b.joints[7].upper = q[7] + 1e-6;
            config.bounds = Some(b);
        }
        Bounds::Saturated => {
            let mut b = JointBounds::from_rig(&rig, 1e-3, 0.02);
            b.joints[4].upper = q[4] + 1e-5;
            b.joints[9].lower = q[9] - 1e-5;
            config.bounds = Some(b);
        }
    }
    let mut s = setup(
        &arms,
        config,
        &pair::EXPERIMENT_Q_A,
        &pair::EXPERIMENT_Q_B,
        0.02,
    );
    let status = s.tick();
    if bounds == Bounds::Inactive {
        // Inactive on the whole timed revolution, not only at the start.
        let mut probe = s.clone();
        for k in 0..REVOLUTION {
            let status = probe.tick();
            assert!(
                !status.bounds.active,
                "bounds active at period {k}: {status:?}"
            );
        }
    }
    match bounds {
        Bounds::Off => assert!(!status.bounds.enabled),
        Bounds::Inactive => assert!(status.bounds.enabled && !status.bounds.active),
        Bounds::Active | Bounds::Saturated => assert!(
            status.bounds.active
                && status
                    .levels()
                    .iter()
                    .any(|l| l.saturated > 0 || l.scale < 1.0),
            "the bounds do not bind: {status:?}"
        ),
    }
    s
}

#[divan::bench(sample_count = REVOLUTION as u32, sample_size = 1)]
fn three_levels_paper_unbounded(bencher: divan::Bencher) {
    run(bencher, three_levels(HierarchyForm::Paper, Bounds::Off));
}

#[divan::bench(sample_count = REVOLUTION as u32, sample_size = 1)]
fn three_levels_paper_bounds_inactive(bencher: divan::Bencher) {
    run(
        bencher,
        three_levels(HierarchyForm::Paper, Bounds::Inactive),
    );
}

#[divan::bench(sample_count = REVOLUTION as u32, sample_size = 1)]
fn three_levels_paper_bounds_active(bencher: divan::Bencher) {
    run(bencher, three_levels(HierarchyForm::Paper, Bounds::Active));
}

#[divan::bench(sample_count = REVOLUTION as u32, sample_size = 1)]
fn three_levels_paper_bounds_saturated(bencher: divan::Bencher) {
    run(
        bencher,
        three_levels(HierarchyForm::Paper, Bounds::Saturated),
    );
}

#[divan::bench(sample_count = REVOLUTION as u32, sample_size = 1)]
fn three_levels_exact_bounds_saturated(bencher: divan::Bencher) {
    run(
        bencher,
        three_levels(HierarchyForm::Exact, Bounds::Saturated),
    );
}

#[divan::bench(sample_count = REVOLUTION as u32, sample_size = 1)]
fn three_levels_exact_unbounded(bencher: divan::Bencher) {
    run(bencher, three_levels(HierarchyForm::Exact, Bounds::Off));
}

#[divan::bench(sample_count = REVOLUTION as u32, sample_size = 1)]
fn three_levels_exact_bounds_inactive(bencher: divan::Bencher) {
    run(
        bencher,
        three_levels(HierarchyForm::Exact, Bounds::Inactive),
    );
}

#[divan::bench(sample_count = REVOLUTION as u32, sample_size = 1)]
fn three_levels_exact_bounds_active(bencher: divan::Bencher) {
    run(bencher, three_levels(HierarchyForm::Exact, Bounds::Active));
}
