//! MJCF (MuJoCo's XML) generated from our own arm models: one body per link, in the joint frames
//! of the [`dualarm::model::SerialChain`], with the link masses and inertias of the arm's dynamics
//! file, capsule geometry (no collisions), the joint ranges as limits, a position and a velocity
//! actuator per joint (the servo), and the held object as a free body welded to every arm's tool.
//!
//! Frames: for the arm named `a`, body `a_link{i}` is joint i's moved frame, so that MuJoCo's hinge
//! angle is our `q_i`: the body sits at `previous_from_joint·Rz(offset)` in its parent and turns
//! about `(0, 0, sign)`; a prismatic joint sits at `previous_from_joint·Tz(offset)` and slides along
//! `(0, 0, sign)`. The site `a_tool` is the tool frame (`last_from_tool` in the last body). The
//! object's frame has the orientation of the master's tool at the start and its origin at the
//! centroid of the grasp points (midway between them for two arms); its site `object_grasp_{name}`
//! for each arm coincides with that arm's tool at the start (the tools' relative poses) and is
//! welded to it (`grasp_{name}`). Every name comes from [`names`], which the plant looks them up by
//! and the scenario's validation checks for clashes.

use std::fmt::Write;

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

pub use crate::scenario::physics::names;
use crate::scenario::physics::{ArmPhysics, PhysicsResponse};
use dualarm::kinematics::{Arm, KinematicsData, Rig};
use dualarm::model::JointKind;
use dualarm::spatial::Pose;

/// Radius of the links' capsules (m): drawing only, there are no collisions.
const LINK_RADIUS_M: f64 = 0.03;

/// One joint's servo gains: `τ = kp·(q_ref − q) + kd·(u − q̇)` (N·m/rad, N·m·s/rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoGains {
    /// Stiffness on the integrated command `q_ref` (N·m/rad).
    pub kp: f64,
    /// Damping on the commanded velocity `u` (N·m·s/rad).
    pub kd: f64,
}

/// What the generated model is made of.
pub struct MjcfInput<'a> {
    /// The arms, placed in the world, with their names (two or more; every one holds the object).
    pub rig: &'a Rig,
    /// The master's index in `rig`: the object's frame has its tool's orientation at the start.
    pub master: usize,
    /// The physics response (dynamics, object, weld, time step, gravity).
    pub physics: &'a PhysicsResponse,
    /// The initial joint positions of every arm, stacked in the rig's order: where the object is
    /// created.
    pub initial: &'a [f64],
    /// Servo gains, one per joint, stacked in the rig's order.
    pub gains: &'a [ServoGains],
}

/// The object's pose in the world and its grasp frames, from the tools' initial poses.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectFrames {
    /// `world ← object`: the master's tool orientation, the origin at the grasp points' centroid.
    pub world_from_object: Pose,
    /// `object ← grasp i` (= arm i's tool at the start), one per arm in the rig's order.
    pub object_from_grasp: Vec<Pose>,
}

impl ObjectFrames {
    /// The frames for tools at `world_from_tools` (one per arm, two or more), the object's
    /// orientation that of tool `master`.
    pub fn new(master: usize, world_from_tools: &[Pose]) -> ObjectFrames {
        let mut sum = Vector3::zeros();
        for tool in world_from_tools {
            sum += tool.translation.vector;
        }
        let centroid = sum / world_from_tools.len() as f64;
        let world_from_object = Pose::from_parts(
            nalgebra::Translation3::from(centroid),
            world_from_tools[master].rotation,
        );
        let inv = world_from_object.inverse();
        ObjectFrames {
            world_from_object,
            object_from_grasp: world_from_tools.iter().map(|t| inv * t).collect(),
        }
    }
}

/// The tool pose of `arm` at `q` in the world.
pub fn world_from_tool(arm: &Arm, q: &[f64]) -> Pose {
    let mut data = KinematicsData::new(&arm.model);
    // The scenario's initial joints are finite and of the right length (validated).
    let _ = data.update(&arm.model, q);
    arm.world_from_base * data.base_from_tool()
}

/// The MJCF document.
pub fn generate(input: &MjcfInput) -> String {
    let p = input.physics;
    let mut x = String::with_capacity(16 * 1024);
    let _ = writeln!(x, "<mujoco model=\"dualarm\">");
    let _ = writeln!(
        x,
        "  <compiler angle=\"radian\" inertiafromgeom=\"false\" autolimits=\"false\"/>"
    );
    // Dense constraint Jacobian: the grasp wrenches are read from its rows (see `plant`).
    let _ = writeln!(
        x,
        "  <option timestep=\"{}\" gravity=\"0 0 {}\" integrator=\"implicitfast\" jacobian=\"dense\" solver=\"Newton\">",
        num(p.physics_period_s),
        num(-p.gravity_m_s2)
    );
    let _ = writeln!(x, "    <flag contact=\"disable\"/>");
    let _ = writeln!(x, "  </option>");
    let _ = writeln!(x, "  <worldbody>");
    let rig = input.rig;
    let arm_names = rig.names();
    for (i, (name, arm)) in arm_names.iter().zip(rig.arms()).enumerate() {
        arm_bodies(&mut x, name, i, arm, &p.arms[i]);
    }
    let tools: Vec<Pose> = (0..rig.arm_count())
        .map(|i| world_from_tool(&rig.arms()[i], &input.initial[rig.joints(i)]))
        .collect();
    let frames = ObjectFrames::new(input.master, &tools);
    object_body(&mut x, p, arm_names, &frames);
    let _ = writeln!(x, "  </worldbody>");
    let solref = format!(
        "{} {}",
        num(p.weld.time_constant_s),
        num(p.weld.damping_ratio)
    );
    let _ = writeln!(x, "  <equality>");
    for arm in arm_names {
        let _ = writeln!(
            x,
            "    <weld name=\"{}\" site1=\"{}\" site2=\"{}\" solref=\"{solref}\"/>",
            names::weld(arm),
            names::tool_site(arm),
            names::grasp_site(arm)
        );
    }
    let _ = writeln!(x, "  </equality>");
    let _ = writeln!(x, "  <actuator>");
    for (k, arm) in arm_names.iter().enumerate() {
        for (i, g) in input.gains[rig.joints(k)].iter().enumerate() {
            let joint = names::joint(arm, i + 1);
            let _ = writeln!(
                x,
                "    <position name=\"{}\" joint=\"{joint}\" kp=\"{}\"/>",
                names::position_actuator(arm, i + 1),
                num(g.kp)
            );
            let _ = writeln!(
                x,
                "    <velocity name=\"{}\" joint=\"{joint}\" kv=\"{}\"/>",
                names::velocity_actuator(arm, i + 1),
                num(g.kd)
            );
        }
    }
    let _ = writeln!(x, "  </actuator>");
    let _ = writeln!(x, "</mujoco>");
    x
}

/// Arm `index` of the rig, named `prefix`: its bodies, joints, geometry (drawn in group
/// `index + 1`, at most 5) and tool site.
fn arm_bodies(x: &mut String, prefix: &str, index: usize, arm: &Arm, physics: &ArmPhysics) {
    let joints = arm.model.joints();
    let n = joints.len();
    for (i, joint) in joints.iter().enumerate() {
        let indent = "  ".repeat(i + 2);
        let motion = match joint.kind {
            JointKind::Revolute => Pose::from_parts(
                nalgebra::Translation3::identity(),
                nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), joint.offset),
            ),
            JointKind::Prismatic => Pose::translation(0.0, 0.0, joint.offset),
        };
        let mut parent_from_body = joint.previous_from_joint * motion;
        if i == 0 {
            parent_from_body = arm.world_from_base * parent_from_body;
        }
        let name = names::joint(prefix, i + 1);
        let _ = writeln!(
            x,
            "{indent}<body name=\"{}\" {} gravcomp=\"1\">",
            names::link(prefix, i + 1),
            pose_attributes(&parent_from_body)
        );
        let range = joint.range;
        let limits = if range.lower.is_finite() && range.upper.is_finite() {
            format!(
                " limited=\"true\" range=\"{} {}\"",
                num(range.lower),
                num(range.upper)
            )
        } else {
            " limited=\"false\"".to_string()
        };
        let link = &physics.dynamics.links[i];
        let torque = if link.max_torque_nm.is_finite() {
            format!(
                " actuatorfrclimited=\"true\" actuatorfrcrange=\"{} {}\"",
                num(-link.max_torque_nm),
                num(link.max_torque_nm)
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            x,
            "{indent}  <joint name=\"{name}\" type=\"{}\" axis=\"0 0 {}\"{limits}{torque} armature=\"{}\"/>",
            match joint.kind {
                JointKind::Revolute => "hinge",
                JointKind::Prismatic => "slide",
            },
            num(joint.sign),
            num(link.armature_kg_m2)
        );
        let _ = writeln!(
            x,
            "{indent}  <inertial pos=\"{}\" mass=\"{}\" fullinertia=\"{}\"/>",
            vec3(&link.com_m),
            num(link.mass_kg),
            full_inertia(&link.inertia_kg_m2)
        );
        // The link drawn from this joint's origin to the next one's (or the tool).
        let next = if i + 1 < n {
            let j = &joints[i + 1];
            let along = match j.kind {
                JointKind::Prismatic => {
                    j.previous_from_joint * Pose::translation(0.0, 0.0, j.offset)
                }
                JointKind::Revolute => j.previous_from_joint,
            };
            along.translation.vector
        } else {
            arm.model.last_from_tool().translation.vector
        };
        if next.norm() > 1e-6 {
            let _ = writeln!(
                x,
                "{indent}  <geom type=\"capsule\" fromto=\"0 0 0 {}\" size=\"{}\" contype=\"0\" conaffinity=\"0\" group=\"{}\"/>",
                vec3(&next),
                num(LINK_RADIUS_M),
                (index + 1).min(5)
            );
        } else {
            let _ = writeln!(
                x,
                "{indent}  <geom type=\"sphere\" size=\"{}\" contype=\"0\" conaffinity=\"0\"/>",
                num(LINK_RADIUS_M)
            );
        }
        if i + 1 == n {
            let _ = writeln!(
                x,
                "{indent}  <site name=\"{}\" {}/>",
                names::tool_site(prefix),
                pose_attributes(arm.model.last_from_tool())
            );
        }
    }
    for i in (0..n).rev() {
        let _ = writeln!(x, "{}</body>", "  ".repeat(i + 2));
    }
}

/// The held object: with two grasps a uniform bar between them; with more, a star of equal bars
/// (`mass_kg / N` each) from the grasps' centroid to each grasp, so that its centre of mass is the
/// centroid, where the object's frame is.
fn object_body(x: &mut String, p: &PhysicsResponse, arms: &[String], frames: &ObjectFrames) {
    let points: Vec<Vector3<f64>> = frames
        .object_from_grasp
        .iter()
        .map(|g| g.translation.vector)
        .collect();
    let _ = writeln!(
        x,
        "    <body name=\"{}\" {}>",
        names::OBJECT,
        pose_attributes(&frames.world_from_object)
    );
    let _ = writeln!(x, "      <freejoint name=\"{}\"/>", names::OBJECT);
    let (m, r) = (p.object.mass_kg, p.object.radius_m);
    let inertia = if let [a, b] = points[..] {
        bar_inertia(m, r, &(b - a))
    } else {
        star_inertia(m, r, &points)
    };
    let _ = writeln!(
        x,
        "      <inertial pos=\"0 0 0\" mass=\"{}\" fullinertia=\"{}\"/>",
        num(m),
        full_inertia(&inertia)
    );
    let bars: Vec<(Vector3<f64>, Vector3<f64>)> = if let [a, b] = points[..] {
        vec![(a, b)]
    } else {
        points.iter().map(|&g| (Vector3::zeros(), g)).collect()
    };
    for (from, to) in bars {
        if (to - from).norm() <= 1e-6 {
            continue;
        }
        let _ = writeln!(
            x,
            "      <geom type=\"capsule\" fromto=\"{} {}\" size=\"{}\" contype=\"0\" conaffinity=\"0\" rgba=\"0.9 0.6 0.1 1\"/>",
            vec3(&from),
            vec3(&to),
            num(r)
        );
    }
    for (arm, pose) in arms.iter().zip(&frames.object_from_grasp) {
        let _ = writeln!(
            x,
            "      <site name=\"{}\" {}/>",
            names::grasp_site(arm),
            pose_attributes(pose)
        );
    }
    let _ = writeln!(x, "    </body>");
}

/// The inertia about the origin of N uniform solid cylinders of mass `m/N` and radius `r` from the
/// origin to each of `points`: each bar's own inertia ([`bar_inertia`]) moved by the parallel axis
/// theorem to the origin, `+ (m/N)·(‖d‖²·I − d·dᵀ)`, `d` its centre.
pub fn star_inertia(m: f64, r: f64, points: &[Vector3<f64>]) -> Matrix3<f64> {
    let each = m / points.len() as f64;
    points
        .iter()
        .map(|p| {
            let d = 0.5 * p;
            bar_inertia(each, r, p)
                + each * (d.norm_squared() * Matrix3::identity() - d * d.transpose())
        })
        .sum()
}

/// The inertia about its centre of a uniform solid cylinder of mass `m`, radius `r`, whose axis is
/// `axis` (its length is the bar's length): `m(3r² + L²)/12` across, `m·r²/2` along.
pub fn bar_inertia(m: f64, r: f64, axis: &Vector3<f64>) -> Matrix3<f64> {
    let l = axis.norm();
    let u = if l > 0.0 { axis / l } else { Vector3::z() };
    let across = m * (3.0 * r * r + l * l) / 12.0;
    let along = 0.5 * m * r * r;
    let uu = u * u.transpose();
    across * (Matrix3::identity() - uu) + along * uu
}

fn pose_attributes(p: &Pose) -> String {
    let q = UnitQuaternion::from_rotation_matrix(&p.rotation);
    format!(
        "pos=\"{}\" quat=\"{} {} {} {}\"",
        vec3(&p.translation.vector),
        num(q.w),
        num(q.i),
        num(q.j),
        num(q.k)
    )
}

fn full_inertia(i: &Matrix3<f64>) -> String {
    format!(
        "{} {} {} {} {} {}",
        num(i[(0, 0)]),
        num(i[(1, 1)]),
        num(i[(2, 2)]),
        num(i[(0, 1)]),
        num(i[(0, 2)]),
        num(i[(1, 2)])
    )
}

fn vec3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", num(v.x), num(v.y), num(v.z))
}

/// The shortest decimal that reads back to the same `f64` (MuJoCo parses with `strtod`).
fn num(v: f64) -> String {
    format!("{v:?}")
}
