//! MJCF (MuJoCo's XML) generated from our own arm models: one body per link, in the joint frames
//! of the [`dualarm::model::SerialChain`], with the link masses and inertias of the arm's dynamics file, capsule
//! geometry (no collisions), the joint ranges as limits, a position and a velocity actuator per
//! joint (the servo), and the held object as a free body welded to both tools.
//!
//! Frames: body `a_link{i}` is joint i's moved frame, so that MuJoCo's hinge angle is our `q_i`:
//! the body sits at `previous_from_joint·Rz(offset)` in its parent and turns about `(0, 0, sign)`;
//! a prismatic joint sits at `previous_from_joint·Tz(offset)` and slides along `(0, 0, sign)`. The
//! site `a_tool` is the tool frame (`last_from_tool` in the last body). The object's frame has the
//! orientation of A's tool at the start and its origin midway between the two grasp points; its
//! sites `object_grasp_a`, `object_grasp_b` coincide with the tools at the start and are welded to
//! them.

use std::fmt::Write;

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use crate::scenario::physics::{ArmPhysics, PhysicsResponse};
use dualarm::kinematics::{Arm, KinematicsData};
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
    /// Arm A, placed in the world.
    pub arm_a: &'a Arm,
    /// Arm B.
    pub arm_b: &'a Arm,
    /// The physics response (dynamics, object, weld, time step, gravity).
    pub physics: &'a PhysicsResponse,
    /// The initial joint positions of A and B: where the object is created.
    pub initial_a: &'a [f64],
    /// See `initial_a`.
    pub initial_b: &'a [f64],
    /// Servo gains `[A; B]`, one per joint.
    pub gains: &'a [ServoGains],
}

/// The object's pose in the world and its two grasp frames, from the tools' initial poses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectFrames {
    /// `world ← object`.
    pub world_from_object: Pose,
    /// `object ← grasp A` (= A's tool at the start).
    pub object_from_grasp_a: Pose,
    /// `object ← grasp B`.
    pub object_from_grasp_b: Pose,
}

impl ObjectFrames {
    /// The frames for tools at `world_from_a_tool`, `world_from_b_tool`.
    pub fn new(world_from_a_tool: &Pose, world_from_b_tool: &Pose) -> ObjectFrames {
        let mid =
            0.5 * (world_from_a_tool.translation.vector + world_from_b_tool.translation.vector);
        let world_from_object = Pose::from_parts(
            nalgebra::Translation3::from(mid),
            world_from_a_tool.rotation,
        );
        let inv = world_from_object.inverse();
        ObjectFrames {
            world_from_object,
            object_from_grasp_a: inv * world_from_a_tool,
            object_from_grasp_b: inv * world_from_b_tool,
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
    let n_a = input.arm_a.model.dof();
    arm_bodies(&mut x, "a", input.arm_a, &p.a);
    arm_bodies(&mut x, "b", input.arm_b, &p.b);
    let frames = ObjectFrames::new(
        &world_from_tool(input.arm_a, input.initial_a),
        &world_from_tool(input.arm_b, input.initial_b),
    );
    object_body(&mut x, p, &frames);
    let _ = writeln!(x, "  </worldbody>");
    let solref = format!(
        "{} {}",
        num(p.weld.time_constant_s),
        num(p.weld.damping_ratio)
    );
    let _ = writeln!(x, "  <equality>");
    for arm in ["a", "b"] {
        let _ = writeln!(
            x,
            "    <weld name=\"grasp_{arm}\" site1=\"{arm}_tool\" site2=\"object_grasp_{arm}\" solref=\"{solref}\"/>"
        );
    }
    let _ = writeln!(x, "  </equality>");
    let _ = writeln!(x, "  <actuator>");
    for (prefix, arm, gains) in [
        ("a", input.arm_a, &input.gains[..n_a]),
        ("b", input.arm_b, &input.gains[n_a..]),
    ] {
        for (i, g) in gains.iter().enumerate().take(arm.model.dof()) {
            let name = format!("{prefix}_q{}", i + 1);
            let _ = writeln!(
                x,
                "    <position name=\"{name}_position\" joint=\"{name}\" kp=\"{}\"/>",
                num(g.kp)
            );
            let _ = writeln!(
                x,
                "    <velocity name=\"{name}_velocity\" joint=\"{name}\" kv=\"{}\"/>",
                num(g.kd)
            );
        }
    }
    let _ = writeln!(x, "  </actuator>");
    let _ = writeln!(x, "</mujoco>");
    x
}

fn arm_bodies(x: &mut String, prefix: &str, arm: &Arm, physics: &ArmPhysics) {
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
        let name = format!("{prefix}_q{}", i + 1);
        let _ = writeln!(
            x,
            "{indent}<body name=\"{prefix}_link{}\" {} gravcomp=\"1\">",
            i + 1,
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
                if prefix == "a" { 1 } else { 2 }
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
                "{indent}  <site name=\"{prefix}_tool\" {}/>",
                pose_attributes(arm.model.last_from_tool())
            );
        }
    }
    for i in (0..n).rev() {
        let _ = writeln!(x, "{}</body>", "  ".repeat(i + 2));
    }
}

fn object_body(x: &mut String, p: &PhysicsResponse, frames: &ObjectFrames) {
    let a = frames.object_from_grasp_a.translation.vector;
    let b = frames.object_from_grasp_b.translation.vector;
    let _ = writeln!(
        x,
        "    <body name=\"object\" {}>",
        pose_attributes(&frames.world_from_object)
    );
    let _ = writeln!(x, "      <freejoint name=\"object\"/>");
    let inertia = bar_inertia(p.object.mass_kg, p.object.radius_m, &(b - a));
    let _ = writeln!(
        x,
        "      <inertial pos=\"0 0 0\" mass=\"{}\" fullinertia=\"{}\"/>",
        num(p.object.mass_kg),
        full_inertia(&inertia)
    );
    let _ = writeln!(
        x,
        "      <geom type=\"capsule\" fromto=\"{} {}\" size=\"{}\" contype=\"0\" conaffinity=\"0\" rgba=\"0.9 0.6 0.1 1\"/>",
        vec3(&a),
        vec3(&b),
        num(p.object.radius_m)
    );
    for (arm, pose) in [
        ("a", &frames.object_from_grasp_a),
        ("b", &frames.object_from_grasp_b),
    ] {
        let _ = writeln!(
            x,
            "      <site name=\"object_grasp_{arm}\" {}/>",
            pose_attributes(pose)
        );
    }
    let _ = writeln!(x, "    </body>");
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
