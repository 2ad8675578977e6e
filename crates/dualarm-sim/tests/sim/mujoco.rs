//! Physics in the loop (cargo feature `mujoco`): the generated MJCF against our kinematics, the
//! grasp wrenches against statics, and the checked claims of `scenarios/mujoco/*.toml`, one test a
//! claim (a `report` entry is a row of `results.md`, not a test).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use mujoco_rs::prelude::*;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};

use crate::paper_claims::check_claim;
use dualarm::kinematics::{Arm, KinematicsData};
use dualarm_sim::scenario::physics::PhysicsResponse;
use dualarm_sim::scenario::{RobotResponse, Scenario};
use dualarm_sim::sim::mujoco::mjcf::{self, MjcfInput, ServoGains};
use dualarm_sim::sim::mujoco::PhysicsPlant;
use dualarm_sim::sim::no_progress;

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/mujoco")
}

fn load(file: &str) -> Scenario {
    Scenario::load(&scenarios_dir().join(file)).unwrap_or_else(|e| panic!("{e}"))
}

fn physics(scenario: &Scenario) -> &PhysicsResponse {
    match &scenario.response {
        RobotResponse::Mujoco(p) => p,
        other => panic!("{} is not a physics scenario: {other:?}", scenario.name),
    }
}

/// A small deterministic generator (SplitMix64) for test configurations.
struct Draw(u64);

impl Draw {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn joints(&mut self, arm: &Arm) -> Vec<f64> {
        arm.model
            .ranges()
            .map(|r| {
                let (lo, hi) = if r.lower.is_finite() && r.upper.is_finite() {
                    (r.lower, r.upper)
                } else {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                };
                lo + (hi - lo) * self.unit()
            })
            .collect()
    }
}

fn world_pose(
    data: &MjData<Arc<MjModel>>,
    body: Option<usize>,
    site: Option<usize>,
) -> (Vector3<f64>, Matrix3<f64>) {
    match (body, site) {
        (Some(b), _) => (
            Vector3::from(data.xpos()[b]),
            Matrix3::from_row_slice(&data.xmat()[b]),
        ),
        (_, Some(s)) => (
            Vector3::from(data.site_xpos()[s]),
            Matrix3::from_row_slice(&data.site_xmat()[s]),
        ),
        _ => unreachable!(),
    }
}

#[test]
fn the_generated_mjcf_puts_every_link_and_tool_where_our_kinematics_does_to_1e_9() {
    let scenario = load("caseD.toml");
    let rig = &scenario.rig;
    let n = rig.dof();
    let (arm_a, arm_b) = (&rig.arms()[0], &rig.arms()[1]);
    let xml = mjcf::generate(&MjcfInput {
        rig,
        master: scenario.master,
        physics: physics(&scenario),
        initial: &scenario.initial_joints,
        gains: &vec![ServoGains { kp: 1.0, kd: 1.0 }; n],
    });
    let model = Arc::new(MjModel::from_xml_string(&xml).unwrap());
    let mut data = MjData::new(model.clone());
    let mut draw = Draw(14);
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        for (prefix, arm) in [("a", arm_a), ("b", arm_b)] {
            let q = draw.joints(arm);
            for (i, &qi) in q.iter().enumerate() {
                let j = model
                    .name_to_id(MjtObjBase::mjOBJ_JOINT, &format!("{prefix}_q{}", i + 1))
                    .unwrap();
                data.qpos_mut()[model.jnt_qposadr()[j] as usize] = qi;
            }
            data.forward();
            let mut ours = KinematicsData::new(&arm.model);
            ours.update(&arm.model, &q).unwrap();
            let mut frames: Vec<_> = ours
                .joint_frames()
                .iter()
                .enumerate()
                .map(|(i, f)| {
                    let body = model
                        .name_to_id(MjtObjBase::mjOBJ_BODY, &format!("{prefix}_link{}", i + 1));
                    (arm.world_from_base * f, body, None)
                })
                .collect();
            let site = model.name_to_id(MjtObjBase::mjOBJ_SITE, &format!("{prefix}_tool"));
            frames.push((arm.world_from_base * ours.base_from_tool(), None, site));
            for (expected, body, site) in frames {
                assert!(body.is_some() || site.is_some());
                let (p, r) = world_pose(&data, body, site);
                worst = worst
                    .max((p - expected.translation.vector).abs().max())
                    .max((r - expected.rotation.matrix()).abs().max());
            }
        }
    }
    assert!(worst < 1e-9, "largest difference {worst:.3e}");
    // The joint ranges are MuJoCo's limits.
    for (prefix, arm) in [("a", arm_a), ("b", arm_b)] {
        for (i, joint) in arm.model.joints().iter().enumerate() {
            let j = model
                .name_to_id(MjtObjBase::mjOBJ_JOINT, &format!("{prefix}_q{}", i + 1))
                .unwrap();
            let limited = model.jnt_limited()[j];
            let range = model.jnt_range()[j];
            if joint.range.lower.is_finite() {
                assert!(limited, "{prefix}_q{} should be limited", i + 1);
                assert_eq!(range, [joint.range.lower, joint.range.upper]);
            } else {
                assert!(!limited, "{prefix}_q{} should turn freely", i + 1);
            }
        }
    }
}

#[test]
fn the_mass_of_each_arm_in_mujoco_is_that_of_its_dynamics_file() {
    let scenario = load("caseA.toml");
    let p = physics(&scenario);
    let plant = PhysicsPlant::new(&scenario, p).unwrap();
    let model = plant.model();
    for (prefix, arm) in [("a", &p.arms[0]), ("b", &p.arms[1])] {
        let expected: f64 = arm.dynamics.links.iter().map(|l| l.mass_kg).sum();
        let got: f64 = (1..=arm.dynamics.links.len())
            .map(|i| {
                let b = model
                    .name_to_id(MjtObjBase::mjOBJ_BODY, &format!("{prefix}_link{i}"))
                    .unwrap();
                model.body_mass()[b]
            })
            .sum();
        assert!(
            (got - expected).abs() < 1e-12,
            "{prefix}: {got} vs {expected}"
        );
    }
}

fn with_payload_compensation(scenario: &Scenario, on: bool) -> Scenario {
    let mut s = scenario.clone();
    if let RobotResponse::Mujoco(p) = &mut s.response {
        for arm in &mut p.arms {
            arm.payload_compensation = on;
            arm.noise_std = 0.0;
        }
    }
    s
}

fn settle(scenario: &Scenario, periods: usize) -> PhysicsPlant {
    let p = physics(scenario).clone();
    let mut plant = PhysicsPlant::new(scenario, &p).unwrap();
    let n = scenario.rig.dof();
    let mut q = scenario.initial_joints.clone();
    for _ in 0..periods {
        plant.advance(&vec![0.0; n], &mut q);
    }
    plant
}

#[test]
fn at_rest_the_two_grasps_hold_exactly_the_bar_s_weight() {
    // No payload compensation: the servos give a little under the bar, then hold it.
    let scenario = with_payload_compensation(&load("caseA.toml"), false);
    let p = physics(&scenario).clone();
    let plant = settle(&scenario, 300);
    let [a, b] = plant.grasp_wrenches_on_object() else {
        panic!("two grasps")
    };
    let (a, b) = (*a, *b);
    let weight = p.object.mass_kg * p.gravity_m_s2;
    let net = a.force + b.force;
    assert!(
        (net - Vector3::new(0.0, 0.0, weight)).norm() < 1e-3 * weight,
        "the grasps hold {net:?}, the bar weighs {weight} N"
    );
    // No net moment about the bar's centre (midway between the grasps).
    let c = 0.5 * (a.point + b.point);
    let moment =
        a.moment + b.moment + (a.point - c).cross(&a.force) + (b.point - c).cross(&b.force);
    assert!(
        moment.norm() < 1e-3 * weight * (b.point - a.point).norm(),
        "{moment:?}"
    );
    assert_eq!(plant.warnings(), 0);
}

#[test]
fn with_the_payload_set_each_arm_carries_half_and_nothing_squeezes_the_bar() {
    let scenario = with_payload_compensation(&load("caseA.toml"), true);
    let p = physics(&scenario).clone();
    let plant = settle(&scenario, 300);
    let weight = p.object.mass_kg * p.gravity_m_s2;
    for g in plant.grasp_wrenches_on_object() {
        assert!((g.force.z - weight / 2.0).abs() < 0.02 * weight, "{g:?}");
    }
    let w = plant.internal_wrench();
    assert!(
        w.force_n < 0.02 * weight && w.torque_nm < 0.01 * weight,
        "{w:?}"
    );
}

#[test]
fn moving_one_tool_along_the_grasp_line_stretches_then_squeezes_the_bar() {
    let scenario = with_payload_compensation(&load("caseA.toml"), true);
    let p = physics(&scenario).clone();
    let mut plant = PhysicsPlant::new(&scenario, &p).unwrap();
    let rig = &scenario.rig;
    let (arm_a, arm_b) = (&rig.arms()[0], &rig.arms()[1]);
    let n_a = rig.joints(0).len();
    let n = rig.dof();
    let mut q = scenario.initial_joints.clone();
    // B's joint velocities for its tool moving at `speed` along the grasp line (A to B), world
    // frame: q̇_B = J_B⁺·[v; 0].
    let command = |q: &[f64], speed: f64| -> Vec<f64> {
        let mut a = KinematicsData::new(&arm_a.model);
        a.update(&arm_a.model, &q[..n_a]).unwrap();
        let mut b = KinematicsData::new(&arm_b.model);
        b.update(&arm_b.model, &q[n_a..]).unwrap();
        let pa = (arm_a.world_from_base * a.base_from_tool())
            .translation
            .vector;
        let pb = (arm_b.world_from_base * b.base_from_tool())
            .translation
            .vector;
        let u = (pb - pa).normalize();
        let r = arm_b.world_from_base.rotation.inverse();
        let v_base = r * (u * speed);
        let twist = Vector6::new(v_base.x, v_base.y, v_base.z, 0.0, 0.0, 0.0);
        let j = DMatrix::from_column_slice(6, n - n_a, b.jacobian_in_base().as_slice());
        let dq = j.pseudo_inverse(1e-9).unwrap() * DVector::from_column_slice(twist.as_slice());
        let mut out = vec![0.0; n];
        out[n_a..].copy_from_slice(dq.as_slice());
        out
    };
    for _ in 0..20 {
        let u = command(&q, 0.01);
        plant.advance(&u, &mut q);
    }
    let stretch = *plant.internal_wrench();
    assert!(
        stretch.axial_n > 0.5,
        "pulling B away stretches the bar: {stretch:?}"
    );
    assert!(stretch.axial_n.abs() > 2.0 * stretch.shear_n, "{stretch:?}");
    for _ in 0..40 {
        let u = command(&q, -0.01);
        plant.advance(&u, &mut q);
    }
    let squeeze = *plant.internal_wrench();
    assert!(
        squeeze.axial_n < -0.5,
        "pushing B towards A squeezes it: {squeeze:?}"
    );
    assert_eq!(plant.warnings(), 0);
}

#[test]
fn a_scenario_without_a_dynamics_file_or_with_another_arm_s_is_refused() {
    let text = std::fs::read_to_string(scenarios_dir().join("caseA.toml")).unwrap();
    let path = scenarios_dir().join("bad.toml");
    let missing = text.replace(
        "dynamics = \"../../models/dynamics/jaco2_j2n6s300.toml\"\n",
        "",
    );
    let e = Scenario::parse(&missing, &path).unwrap_err().to_string();
    assert!(
        e.contains("robot.a.dynamics") && e.contains("masses"),
        "{e}"
    );
    let swapped = text.replace(
        "models/dynamics/jaco2_j2n6s300.toml",
        "models/dynamics/lwr4plus.toml",
    );
    let e = Scenario::parse(&swapped, &path).unwrap_err().to_string();
    assert!(e.contains("robot.a.dynamics") && e.contains("7"), "{e}");
    let stiff = text.replace(
        "servo_frequency_rad_s = 100.0",
        "servo_frequency_rad_s = 900.0",
    );
    let e = Scenario::parse(&stiff, &path).unwrap_err().to_string();
    assert!(e.contains("robot.b.servo_frequency_rad_s"), "{e}");
    let uneven = text.replace("physics_period_s = 0.001", "physics_period_s = 0.003");
    let e = Scenario::parse(&uneven, &path).unwrap_err().to_string();
    assert!(e.contains("robot.physics_period_s"), "{e}");
}

#[test]
fn the_physics_log_adds_the_internal_wrench_columns() {
    let scenario = load("caseA.toml");
    let header = dualarm_sim::sim::log::header(&scenario);
    let columns: Vec<&str> = header.trim_end().split(',').collect();
    // After `critical` the internal wrench, then (Case A keeps hard bounds) the bounds' columns.
    let at = columns.iter().position(|c| *c == "critical").unwrap();
    assert_eq!(
        &columns[at + 7..],
        &["bounds_active", "at_edge", "level1_scale", "level2_scale"]
    );
    assert_eq!(
        &columns[at..at + 7],
        &[
            "critical",
            "int_force_n",
            "int_axial_n",
            "int_shear_n",
            "int_torque_nm",
            "int_twist_nm",
            "int_bending_nm"
        ]
    );
    let mut sim = dualarm_sim::sim::Simulation::new(&scenario).unwrap();
    let mut log = dualarm_sim::sim::CsvLog::new(Vec::new(), &scenario).unwrap();
    for _ in 0..20 {
        sim.step().unwrap();
        log.write_row(&sim).unwrap();
    }
    let text = String::from_utf8(log.into_inner()).unwrap();
    for line in text.lines() {
        assert_eq!(line.split(',').count(), columns.len(), "{line}");
    }
    let summary = sim.summary();
    let json = serde_json::to_value(&summary).unwrap();
    for key in [
        "max_internal_force_n",
        "rms_internal_force_n",
        "max_internal_torque_nm",
        "rms_internal_torque_nm",
        "physics_warnings",
    ] {
        assert!(json[key].is_number(), "{key}: {}", json[key]);
    }
}

const THREE: &str = "three_lwr_circle.toml";

fn run(scenario: &Scenario) -> dualarm_sim::sim::Summary {
    let mut sim = dualarm_sim::sim::Simulation::new(scenario).unwrap();
    sim.run::<Vec<u8>>(None, &mut no_progress)
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn three_arms_make_one_object_welded_where_each_tool_starts() {
    let scenario = load(THREE);
    let p = physics(&scenario);
    assert_eq!(p.arms.len(), 3);
    let plant = PhysicsPlant::new(&scenario, p).unwrap();
    let model = plant.model();
    let data = MjData::new(Arc::new(
        MjModel::from_xml_string(&mjcf::generate(&MjcfInput {
            rig: &scenario.rig,
            master: scenario.master,
            physics: p,
            initial: &scenario.initial_joints,
            gains: &vec![ServoGains { kp: 1.0, kd: 1.0 }; scenario.rig.dof()],
        }))
        .unwrap(),
    ));
    let mut data = data;
    let qpos: Vec<usize> = dualarm_sim::sim::mujoco::plant::joint_names(&scenario.rig)
        .iter()
        .map(|n| {
            let j = model.name_to_id(MjtObjBase::mjOBJ_JOINT, n).unwrap();
            model.jnt_qposadr()[j] as usize
        })
        .collect();
    for (&a, &q) in qpos.iter().zip(&scenario.initial_joints) {
        data.qpos_mut()[a] = q;
    }
    data.forward();
    let site = |name: &str| {
        let s = model.name_to_id(MjtObjBase::mjOBJ_SITE, name).unwrap();
        world_pose(&data, None, Some(s))
    };
    let mut centroid = Vector3::zeros();
    for (i, name) in scenario.rig.names().iter().enumerate() {
        let (p_tool, r_tool) = site(&format!("{name}_tool"));
        let (p_grasp, r_grasp) = site(&format!("object_grasp_{name}"));
        assert!((p_tool - p_grasp).norm() < 1e-9 && (r_tool - r_grasp).abs().max() < 1e-9);
        let ours = mjcf::world_from_tool(
            &scenario.rig.arms()[i],
            &scenario.initial_joints[scenario.rig.joints(i)],
        );
        assert!((p_tool - ours.translation.vector).norm() < 1e-9, "{name}");
        centroid += p_tool / 3.0;
    }
    // The object's frame: at the grasps' centroid (its centre of mass), the master's orientation.
    let object = model.name_to_id(MjtObjBase::mjOBJ_BODY, "object").unwrap();
    let (origin, r) = world_pose(&data, Some(object), None);
    let (_, r_master) = site("a_tool");
    assert!((origin - centroid).norm() < 1e-9 && (r - r_master).abs().max() < 1e-9);
    // MuJoCo's dynamics put its weight at that centroid: at rest (no payload set) the grasps carry
    // it, with no net moment about the grasp points' centroid (a horizontal offset of the centre of
    // mass of 0.2 mm would exceed the bound; one of 1 cm, tried, gives 0.08 N·m).
    let rest = with_payload_compensation(&scenario, false);
    let plant = settle(&rest, 300);
    let grasps = plant.grasp_wrenches_on_object();
    let c: Vector3<f64> = grasps.iter().map(|g| g.point).sum::<Vector3<f64>>() / 3.0;
    let moment: Vector3<f64> = grasps
        .iter()
        .map(|g| g.moment + (g.point - c).cross(&g.force))
        .sum();
    let weight = p.object.mass_kg * p.gravity_m_s2;
    let reach = grasps
        .iter()
        .map(|g| (g.point - c).norm())
        .fold(0.0, f64::max);
    assert!(moment.norm() < 1e-3 * weight * reach, "{moment:?}");
    let net: Vector3<f64> = grasps.iter().map(|g| g.force).sum();
    assert!(
        (net - Vector3::new(0.0, 0.0, weight)).norm() < 1e-3 * weight,
        "{net:?}"
    );
}

#[test]
fn three_arms_at_rest_hold_the_weight_and_with_the_payload_set_each_carries_a_third() {
    let scenario = with_payload_compensation(&load(THREE), false);
    let p = physics(&scenario).clone();
    let weight = p.object.mass_kg * p.gravity_m_s2;
    let plant = settle(&scenario, 300);
    let grasps = plant.grasp_wrenches_on_object();
    assert_eq!(grasps.len(), 3);
    let net: Vector3<f64> = grasps.iter().map(|g| g.force).sum();
    assert!(
        (net - Vector3::new(0.0, 0.0, weight)).norm() < 1e-3 * weight,
        "the grasps hold {net:?}, the object weighs {weight} N"
    );
    assert_eq!(plant.warnings(), 0);
    let scenario = with_payload_compensation(&load(THREE), true);
    let plant = settle(&scenario, 300);
    for g in plant.grasp_wrenches_on_object() {
        assert!((g.force.z - weight / 3.0).abs() < 0.02 * weight, "{g:?}");
    }
    let w = plant.internal_wrench();
    assert!(
        w.force_n < 0.02 * weight && w.torque_nm < 0.01 * weight,
        "{w:?}"
    );
    assert_eq!(plant.warnings(), 0);
}

/// The shipped three-arm cell under physics: the relative poses kept and the object barely loaded.
///
/// The bounds, with their reasons: the relative position error stays under 0.5 mm (measured
/// 0.10 mm; the two-arm cases give 0.14 mm): what is left is the welds' give, the servos' lag, one
/// period of delay and the sensor noise, which level 1 keeps correcting; a weld away from its tool,
/// a grasp missing or a wrong weight share would take it to millimetres. The object's internal force
/// stays under 10 N and its RMS under 3 N (measured 3.7 N and 1.5 N, for an object of 5.9 N): with
/// three servos of 100 rad/s (each about 4·10⁴ N/m stiff at the tool) a tenth of a millimetre of
/// disagreement between the tools is a few newtons.
///
/// The same cell under independent controllers (`coordination = "independent"`) gives the same
/// figures to 0.1 %: three identical arms with identical servos track their own world paths alike,
/// so nothing separates them here (in Case B the Jaco's joint-limit avoidance does); that run is
/// not repeated in this test.
#[test]
fn three_lwr_under_physics_keep_the_relative_poses_and_barely_load_the_object() {
    let summary = run(&load(THREE));
    let p = summary.physics.as_ref().unwrap();
    assert_eq!(p.physics_warnings, 0);
    assert!(
        summary.max_relative_position_error_m < 5e-4,
        "{}",
        summary.max_relative_position_error_m
    );
    let held: Vec<&str> = summary
        .relative_tasks
        .iter()
        .map(|r| r.arm.as_str())
        .collect();
    assert_eq!(held, ["b", "c"]);
    for r in &summary.relative_tasks {
        assert!(r.max_position_error_m < 5e-4, "{r:?}");
    }
    assert!(
        summary.max_path_error_m < 1e-3,
        "{}",
        summary.max_path_error_m
    );
    let w = &p.internal_wrench;
    assert!(
        w.max_internal_force_n < 10.0 && w.rms_internal_force_n < 3.0,
        "{w:?}"
    );
    assert!(
        w.max_internal_force_n > 0.0 && w.max_internal_torque_nm < 1.0,
        "{w:?}"
    );
    // Each arm's grasp has its own figures (the object's are the largest of theirs: the max rule's
    // unit test in wrench.rs).
    let arms: Vec<&str> = p
        .internal_wrench_arms
        .iter()
        .map(|a| a.arm.as_str())
        .collect();
    assert_eq!(arms, ["a", "b", "c"]);
}

/// The robots of `three_lwr_limit.toml` move by a command a period after it is sent and their
/// servos follow it about a period behind: with the scenario's `latency_periods = 2` the bound on
/// q_A5 holds (its claim: within 0.5 mrad; measured 0), with the box at the measured position
/// (`latency_periods = 0`) the joint overshoots it (measured 4.6 mrad).
#[test]
fn on_the_simulated_robots_the_bound_holds_with_their_latency_and_not_without() {
    let text = std::fs::read_to_string(scenarios_dir().join("three_lwr_limit.toml")).unwrap();
    assert!(text.contains("\nlatency_periods = 2\n"));
    let path = scenarios_dir().join("three_lwr_limit_latency0.toml");
    let without = text.replace("\nlatency_periods = 2\n", "\nlatency_periods = 0\n");
    let scenario = Scenario::parse(&without, &path).unwrap_or_else(|e| panic!("{e}"));
    let summary = run(&scenario);
    assert!(summary.hard_bounds);
    let crossed = summary.max_bound_violation_rad;
    assert!(
        crossed > 2e-3,
        "without the latency the bound is crossed by only {crossed} rad"
    );
    // The summary names the joint: q_A5 alone went past its bound, by the run's violation.
    let violated: Vec<String> = summary
        .bounded_joints
        .iter()
        .filter(|j| j.violated)
        .map(|j| format!("q_{}{}", j.arm, j.joint))
        .collect();
    assert_eq!(violated, ["q_a5"]);
    assert_eq!(-summary.bounded_joints[4].min_margin.unwrap(), crossed);
    let with = run(&load("three_lwr_limit.toml"));
    let kept = with.max_bound_violation_rad;
    assert!(kept <= 5e-4, "{kept}");
    // Every joint of the three arms within its speed bound, with its acceleration bound where it
    // has one (q_A5: 1 rad/s²; a failed step brakes within it too).
    assert_eq!(with.bounded_joints.len(), 21);
    for j in &with.bounded_joints {
        assert!(!j.speed_exceeded, "{j:?}");
        if let (Some(a), Some(change)) = (j.max_acceleration, j.max_command_change_per_s) {
            assert!(change <= a * (1.0 + 1e-9), "{j:?}");
        }
    }
}

/// When q_A5 leaves its bound in `three_lwr_limit.toml`, A's pose level comes back from a scale of
/// about 0.13; with the scenario's `max_scale_rise_per_s = 2` it does so over 0.44 s, and
/// the object is squeezed less than when it comes back within one period (measured: RMS internal
/// force 4.3 N against 6.6 N, largest 74 N against 115 N, relative error 0.35 mm against 0.67 mm),
/// the bound kept in both; the price is a longer way back to the path (19 mm against 17 mm).
#[test]
fn a_level_that_comes_back_gradually_squeezes_the_object_less() {
    let text = std::fs::read_to_string(scenarios_dir().join("three_lwr_limit.toml")).unwrap();
    let rise = "\nmax_scale_rise_per_s = 2.0\n";
    assert!(text.contains(rise));
    let path = scenarios_dir().join("three_lwr_limit_at_once.toml");
    let at_once =
        Scenario::parse(&text.replace(rise, "\n"), &path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        at_once
            .controller
            .bounds
            .as_ref()
            .unwrap()
            .max_scale_rise_per_s,
        f64::INFINITY
    );
    let (fast, gradual) = (run(&at_once), run(&load("three_lwr_limit.toml")));
    let force = |s: &dualarm_sim::sim::Summary| s.physics.as_ref().unwrap().internal_wrench;
    let (f, g) = (force(&fast), force(&gradual));
    assert!(
        g.rms_internal_force_n < 0.8 * f.rms_internal_force_n,
        "RMS {} N gradually, {} N at once",
        g.rms_internal_force_n,
        f.rms_internal_force_n
    );
    assert!(
        g.max_internal_force_n < 0.8 * f.max_internal_force_n,
        "largest {} N gradually, {} N at once",
        g.max_internal_force_n,
        f.max_internal_force_n
    );
    assert!(
        gradual.max_relative_position_error_m < 0.8 * fast.max_relative_position_error_m,
        "{} m gradually, {} m at once",
        gradual.max_relative_position_error_m,
        fast.max_relative_position_error_m
    );
    for s in [&fast, &gradual] {
        assert!(
            s.max_bound_violation_rad <= 5e-4,
            "{}",
            s.max_bound_violation_rad
        );
    }
    // The bound bit in both: A's pose level was scaled down to below 0.2 (the rise limit's own
    // per-step property is checked in crates/dualarm/tests/core/bounded_steps.rs).
    for s in [&fast, &gradual] {
        assert!(s.levels[1].min_scale < 0.2, "{}", s.levels[1].min_scale);
    }
}

#[test]
fn a_physics_scenario_names_the_arm_without_dynamics_the_stray_table_and_the_lone_arm() {
    let text = std::fs::read_to_string(scenarios_dir().join(THREE)).unwrap();
    let path = scenarios_dir().join("bad.toml");
    let c = "[robot.c]\ndynamics = \"../../models/dynamics/lwr4plus.toml\"\n";
    assert!(text.contains(c));
    let missing = text.replace(c, "[robot.c]\n");
    let e = Scenario::parse(&missing, &path).unwrap_err();
    assert_eq!(e.key(), Some("robot.c.dynamics"), "{e}");
    assert!(e.to_string().contains("masses"), "{e}");
    // No [robot.c] at all: the same key.
    let start = text.find("[robot.c]").unwrap();
    let end = start + text[start..].find("[robot.object]").unwrap();
    let absent = format!("{}{}", &text[..start], &text[end..]);
    let e = Scenario::parse(&absent, &path).unwrap_err();
    assert_eq!(e.key(), Some("robot.c.dynamics"), "{e}");
    // A table for an arm the scenario does not have.
    let stray = text.replace("[robot.c]", "[robot.d]");
    let e = Scenario::parse(&stray, &path).unwrap_err();
    assert_eq!(e.key(), Some("robot.d"), "{e}");
    assert!(e.to_string().contains("no arm 'd'"), "{e}");
    // One arm: the object needs two hands.
    let a_only = std::fs::read_to_string(scenarios_dir().join("caseA.toml")).unwrap();
    let start = a_only.find("[arms.b]").unwrap();
    let end = start + a_only[start..].find("[relative]").unwrap();
    let lone = format!("{}{}", &a_only[..start], &a_only[end..]);
    let e = Scenario::parse(&lone, &path).unwrap_err();
    assert_eq!(e.key(), Some("arms"), "{e}");
    assert!(e.to_string().contains("at least two arms"), "{e}");
    // An arm named after one of the model's own keys: its [robot.weld] would be the welds'.
    let weld = a_only.replace("[arms.b]", "[arms.weld]");
    let e = Scenario::parse(&weld, &path).unwrap_err();
    assert_eq!(e.key(), Some("arms.weld"), "{e}");
    assert!(e.to_string().contains("rename the arm"), "{e}");
}

/// Arms `a_tool` and `object_grasp_a` would give MuJoCo two sites named `object_grasp_a_tool` (the
/// first's grasp site, the second's tool site): refused at load, naming the file, the later arm's
/// table and its line, before MuJoCo is asked.
#[test]
fn a_physics_scenario_whose_arm_names_clash_in_mujoco_is_refused_at_load() {
    let text = std::fs::read_to_string(scenarios_dir().join("caseA.toml")).unwrap();
    let path = scenarios_dir().join("clash.toml");
    let clash = text
        .replace("[arms.a]", "[arms.a_tool]")
        .replace("[arms.b]", "[arms.object_grasp_a]")
        .replace("[robot.a]", "[robot.a_tool]")
        .replace("[robot.b]", "[robot.object_grasp_a]");
    let e = Scenario::parse(&clash, &path).unwrap_err();
    assert_eq!(e.key(), Some("arms.object_grasp_a"), "{e}");
    let line = 1 + clash[..clash.find("[arms.object_grasp_a]").unwrap()]
        .matches('\n')
        .count();
    let message = e.to_string();
    for part in [
        path.to_str().unwrap(),
        "'object_grasp_a_tool'",
        "sites",
        "rename one of the arms",
        &format!("(line {line})"),
    ] {
        assert!(message.contains(part), "{part}: {message}");
    }
    // Other names than these two load (the same file, arms renamed apart) ...
    let apart = clash.replace("object_grasp_a]", "object_grasp_b]");
    let s = Scenario::parse(&apart, &path).unwrap_or_else(|e| panic!("{e}"));
    // ... and MuJoCo itself refuses the model of the clashing names.
    let arms = s.rig.arms();
    let rig = dualarm::kinematics::Rig::new(vec![
        ("a_tool".to_string(), arms[0].clone()),
        ("object_grasp_a".to_string(), arms[1].clone()),
    ])
    .unwrap();
    let xml = mjcf::generate(&MjcfInput {
        rig: &rig,
        master: s.master,
        physics: physics(&s),
        initial: &s.initial_joints,
        gains: &vec![ServoGains { kp: 1.0, kd: 1.0 }; rig.dof()],
    });
    let refused = MjModel::from_xml_string(&xml).expect_err("MuJoCo refuses it");
    assert!(
        refused.to_string().contains("object_grasp_a_tool"),
        "{refused}"
    );
}

#[test]
fn a_three_arm_physics_log_has_each_arm_s_internal_wrench_columns() {
    let scenario = load(THREE);
    let header = dualarm_sim::sim::log::header(&scenario);
    let columns: Vec<&str> = header.trim_end().split(',').collect();
    let tail: Vec<String> = std::iter::once(String::new())
        .chain(["a", "b", "c"].iter().map(|a| format!("_{a}")))
        .flat_map(|arm| {
            let n = ["force", "axial", "shear"].map(|q| format!("int_{q}{arm}_n"));
            let nm = ["torque", "twist", "bending"].map(|q| format!("int_{q}{arm}_nm"));
            n.into_iter().chain(nm)
        })
        .collect();
    // After `critical`: the object's six, then each arm's (the bounds' columns follow).
    let at = columns.iter().position(|c| *c == "critical").unwrap();
    assert_eq!(&columns[at + 1..at + 25], tail.as_slice());
    let mut sim = dualarm_sim::sim::Simulation::new(&scenario).unwrap();
    let mut log = dualarm_sim::sim::CsvLog::new(Vec::new(), &scenario).unwrap();
    for _ in 0..20 {
        sim.step().unwrap();
        log.write_row(&sim).unwrap();
    }
    let text = String::from_utf8(log.into_inner()).unwrap();
    for line in text.lines().skip(1) {
        let cells: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(cells.len(), columns.len(), "{line}");
    }
}

fn check(file: &str, id: &str) {
    check_claim(&scenarios_dir().join(file), id);
}

macro_rules! claims {
    ($($name:ident => $file:literal,)*) => {
        $(
            #[test]
            fn $name() {
                check($file, stringify!($name));
            }
        )*
        const TESTED: &[(&str, &str)] = &[$(($file, stringify!($name)),)*];
    };
}

claims! {
    case_a_mujoco_relative_error_within_measured => "caseA.toml",
    case_a_mujoco_physics_sound => "caseA.toml",
    case_b_mujoco_relative_error_within_measured => "caseB.toml",
    case_b_mujoco_q_a3_kept => "caseB.toml",
    case_b_mujoco_physics_sound => "caseB.toml",
    case_c_mujoco_relative_error_within_measured => "caseC.toml",
    case_c_mujoco_q_b1_kept => "caseC.toml",
    case_c_mujoco_physics_sound => "caseC.toml",
    case_d_mujoco_relative_error_within_measured => "caseD.toml",
    case_d_mujoco_q_a3_kept => "caseD.toml",
    case_d_mujoco_q_b1_kept => "caseD.toml",
    case_d_mujoco_physics_sound => "caseD.toml",
    case_b_mujoco_independent_q_a3_kept => "caseB_independent.toml",
    case_b_mujoco_independent_physics_sound => "caseB_independent.toml",
    case_b_mujoco_independent_loads_the_bar_more => "caseB_independent.toml",
    three_lwr_mujoco_physics_sound => "three_lwr_circle.toml",
    three_lwr_limit_mujoco_physics_sound => "three_lwr_limit.toml",
    three_lwr_limit_mujoco_bound_kept => "three_lwr_limit.toml",
    three_lwr_limit_mujoco_object_held => "three_lwr_limit.toml",
    three_lwr_limit_mujoco_independent_physics_sound => "three_lwr_limit_independent.toml",
    three_lwr_limit_mujoco_independent_loads_the_object_more => "three_lwr_limit_independent.toml",
}

#[test]
fn every_checked_mujoco_claim_has_a_test_and_no_report_has_one() {
    let mut missing = Vec::new();
    let mut files: Vec<PathBuf> = std::fs::read_dir(scenarios_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 8, "{files:?}");
    for path in files {
        let file = path.file_name().unwrap().to_str().unwrap().to_string();
        for e in Scenario::load(&path).unwrap().expectations {
            let tested = TESTED.contains(&(file.as_str(), e.id.as_str()));
            if e.check.is_checked() && !tested {
                missing.push(format!("{file}: {}", e.id));
            }
            assert!(
                e.check.is_checked() || !tested,
                "{file}: {} is a report, not a test",
                e.id
            );
        }
    }
    assert!(
        missing.is_empty(),
        "checked claims without a test: {missing:?}"
    );
}
