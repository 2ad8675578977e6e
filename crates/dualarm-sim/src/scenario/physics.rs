//! The physics robot response (`[robot] model = "mujoco"`): what the file says, the typed
//! configuration, and the arms' dynamic parameters (link masses and inertias, `models/dynamics/*.toml`).
//!
//! The simulation itself lives in `crate::sim::mujoco` (cargo feature `mujoco`); this module is
//! compiled always, so that a scenario parses the same way with or without the feature; without it,
//! a physics scenario is refused at `robot.model` before its table is validated.
//! `docs/physics.md` explains the model: servo, weld, held object, internal wrench.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;

pub mod names;

use crate::scenario::schema::{ArmTables, Gain};
use dualarm::kinematics::KinematicsData;
use dualarm::model::dh::XyzRpy;
use dualarm::model::{load_model, ChainSelection, SerialChain};
use dualarm::spatial::Pose;

/// `[robot]` with `model = "mujoco"`, as written: its own keys, then one table per arm,
/// `[robot.NAME]` (any key not of the physics model's own names an arm).
pub type PhysicsFile = ArmTables<PhysicsKeys, ArmPhysicsFile>;

/// The physics model's own keys of `[robot]` (besides its tag, `model`).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(default)]
pub struct PhysicsKeys {
    /// Seed of the measurement noise.
    pub seed: Option<u64>,
    /// Physics time step (s); a whole fraction of `period_s`. Default 0.001 (1 kHz).
    pub physics_period_s: Option<f64>,
    /// Standard gravity (m/s², along −z of the world); default 9.81.
    pub gravity_m_s2: Option<f64>,
    /// The held object.
    pub object: Option<ObjectFile>,
    /// The grasps.
    pub weld: Option<WeldFile>,
}

/// `[robot.NAME]` of the physics model: one arm.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArmPhysicsFile {
    /// The arm's dynamic parameters (a file of `models/dynamics/`), relative to the scenario file.
    pub dynamics: Option<String>,
    /// Natural frequency ω_n of each joint's servo (rad/s).
    pub servo_frequency_rad_s: Option<f64>,
    /// Damping ratio ζ of each joint's servo; default 1.
    pub servo_damping_ratio: Option<f64>,
    /// Whole control periods between a command and its application.
    pub delay_periods: Option<i64>,
    /// Joint velocity limits (rad/s): one number, or one per joint.
    pub max_joint_velocity: Option<Gain>,
    /// Standard deviation of the Gaussian noise on measured joint positions (rad).
    pub noise_std: Option<f64>,
    /// Whether the servo also compensates its share of the object's weight (a payload set in the
    /// arm's controller); default true.
    pub payload_compensation: Option<bool>,
}

/// `[robot.object]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectFile {
    /// Mass (kg); default 0.5.
    pub mass_kg: Option<f64>,
    /// Radius of the bar (m); default 0.02.
    pub radius_m: Option<f64>,
}

/// `[robot.weld]`.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeldFile {
    /// Time constant of the weld constraint (MuJoCo's `solref[0]`, s); default 0.005.
    pub time_constant_s: Option<f64>,
    /// Damping ratio of the weld constraint (`solref[1]`); default 1.
    pub damping_ratio: Option<f64>,
}

/// The physics robot response, validated: every arm (two or more) and the held object as rigid
/// bodies in MuJoCo, each joint driven by a servo, the object welded to every tool
/// (`docs/physics.md`).
#[derive(Clone, Debug, PartialEq)]
pub struct PhysicsResponse {
    /// Seed of the measurement noise.
    pub seed: u64,
    /// Physics time step h (s); `period_s / h` physics steps per control period.
    pub physics_period_s: f64,
    /// Standard gravity (m/s²), along −z of the world frame.
    pub gravity_m_s2: f64,
    /// Per arm, in the rig's order (`[robot.NAME]`).
    pub arms: Vec<ArmPhysics>,
    /// The held object.
    pub object: HeldObject,
    /// The grasps.
    pub weld: Weld,
}

/// One arm in the physics model.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmPhysics {
    /// Its links' masses and inertias, in the joint frames of the scenario's arm model.
    pub dynamics: ArmDynamics,
    /// ω_n of every joint's servo (rad/s).
    pub servo_frequency_rad_s: f64,
    /// ζ of every joint's servo.
    pub servo_damping_ratio: f64,
    /// Control periods of delay before a command is applied.
    pub delay_periods: usize,
    /// The applied command is clamped to ± this, per joint (rad/s).
    pub max_joint_velocity: Vec<f64>,
    /// Standard deviation of the measured joint positions' noise (rad).
    pub noise_std: f64,
    /// Whether the servo adds the torques that hold its share of the object's weight (`1/N` of it
    /// with N arms).
    pub payload_compensation: bool,
}

/// The held object: with two arms a uniform bar between the two grasp points; with N > 2, N equal
/// bars from the grasps' centroid to each grasp (`docs/physics.md`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeldObject {
    /// Mass (kg).
    pub mass_kg: f64,
    /// Radius (m).
    pub radius_m: f64,
}

/// The weld constraints between each tool and the object (MuJoCo's soft constraint reference
/// `solref = [time_constant_s, damping_ratio]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weld {
    /// Time constant (s).
    pub time_constant_s: f64,
    /// Damping ratio.
    pub damping_ratio: f64,
}

/// One link's inertial parameters: the body moved by joint i, in that joint's moved frame
/// (`KinematicsData::base_from_joint(i)`) of the arm model it is attached to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkInertia {
    /// Mass (kg), > 0.
    pub mass_kg: f64,
    /// Centre of mass in the joint frame (m).
    pub com_m: Vector3<f64>,
    /// Inertia tensor about the centre of mass, axes of the joint frame (kg·m²); symmetric, positive
    /// definite, obeying the triangle inequalities of its principal moments.
    pub inertia_kg_m2: Matrix3<f64>,
    /// Reflected rotor inertia added to the joint (kg·m², MuJoCo's `armature`).
    pub armature_kg_m2: f64,
    /// The joint's actuator torque limit (N·m; `+∞`: none): the servo's total torque is clamped to
    /// it (MuJoCo's `actuatorfrcrange`).
    pub max_torque_nm: f64,
}

/// An arm's dynamic parameters, one [`LinkInertia`] per joint.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmDynamics {
    /// The file's `name`.
    pub name: String,
    /// The dynamics file.
    pub path: PathBuf,
    /// Per link, base to tool, in the joint frames of the scenario's arm model.
    pub links: Vec<LinkInertia>,
}

/// A dynamics file (`models/dynamics/*.toml`), as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DynamicsFile {
    /// Name.
    pub name: String,
    /// Sources and conventions.
    pub notes: Option<String>,
    /// The arm model (DH `.toml` or `.urdf`, relative to this file) whose joint frames the links
    /// are written in.
    pub model: String,
    /// URDF only: the chain's base link.
    pub base_link: Option<String>,
    /// URDF only: the chain's tip link.
    pub tip_link: Option<String>,
    /// One per joint, base to tool: the body that joint moves.
    pub links: Vec<LinkFile>,
}

/// `[[links]]` of a dynamics file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkFile {
    /// Name, for messages.
    pub name: Option<String>,
    /// Mass (kg).
    pub mass_kg: f64,
    /// The source's link frame in the joint frame of `model` (default identity): `com_m` and
    /// `inertia` are written in it.
    pub origin: Option<XyzRpy>,
    /// Centre of mass (m), in `origin`'s frame.
    pub com_m: [f64; 3],
    /// Inertia about the centre of mass, axes of `origin`'s frame (kg·m²).
    pub inertia: InertiaFile,
    /// Reflected rotor inertia (kg·m²); default 0.
    pub armature_kg_m2: Option<f64>,
    /// The joint's actuator torque limit (N·m); default none.
    pub max_torque_nm: Option<f64>,
}

/// An inertia tensor's six numbers (kg·m²).
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InertiaFile {
    /// I_xx.
    pub ixx: f64,
    /// I_yy.
    pub iyy: f64,
    /// I_zz.
    pub izz: f64,
    /// I_xy; default 0.
    #[serde(default)]
    pub ixy: f64,
    /// I_xz; default 0.
    #[serde(default)]
    pub ixz: f64,
    /// I_yz; default 0.
    #[serde(default)]
    pub iyz: f64,
}

/// A dynamics file that cannot be used for an arm: the message names the file and the key.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DynamicsError {
    /// The key path inside the dynamics file (`links[2].inertia`), or `(file)`.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

impl std::fmt::Display for DynamicsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

fn dynamics_error(key: impl Into<String>, message: impl Into<String>) -> DynamicsError {
    DynamicsError {
        key: key.into(),
        message: message.into(),
    }
}

/// Loads a dynamics file for an arm whose kinematic model is `arm`.
///
/// The file's links are written in the joint frames of its own `model`; both chains must be the
/// same arm (same joints, same base frame, each link frame of one rigidly attached to the same link
/// of the other, which is checked at two configurations to 1e-9). Each link's parameters are then
/// moved into `arm`'s joint frames: with `T_i = F^arm_i(q)⁻¹·F^file_i(q)` (constant for a rigid
/// link) and `P = T_i·origin_i`, `c ← P·c` and `I ← R_P·I·R_Pᵀ`.
pub fn load_dynamics(path: &Path, arm: &SerialChain) -> Result<ArmDynamics, DynamicsError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| dynamics_error("(file)", format!("cannot read it: {e}")))?;
    let file: DynamicsFile =
        dualarm::files::from_toml_str(&text).map_err(|e| dynamics_error(e.key, e.message))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let own = load_model(
        &dir.join(&file.model),
        &ChainSelection {
            base_link: file.base_link.clone(),
            tip_link: file.tip_link.clone(),
        },
    )
    .map_err(|e| dynamics_error("model", e.to_string()))?;
    let n = arm.dof();
    if own.dof() != n || file.links.len() != n {
        return Err(dynamics_error(
            "links",
            format!(
                "the arm has {n} joints; the file's model '{}' has {} and the file {} links",
                own.name(),
                own.dof(),
                file.links.len()
            ),
        ));
    }
    let arm_from_own = link_frame_map(arm, &own).map_err(|(i, gap)| {
        dynamics_error(
            "model",
            format!(
                "'{}' is not the same arm as the scenario's model '{}': link {}'s frames move \
                 apart by {gap:.3e} between two configurations",
                own.name(),
                arm.name(),
                i + 1
            ),
        )
    })?;
    let mut links = Vec::with_capacity(n);
    for (i, (l, map)) in file.links.iter().zip(&arm_from_own).enumerate() {
        let key = |f: &str| format!("links[{i}].{f}");
        if !(l.mass_kg.is_finite() && l.mass_kg > 0.0) {
            return Err(dynamics_error(
                key("mass_kg"),
                format!("must be finite and > 0, got {}", l.mass_kg),
            ));
        }
        if l.com_m.iter().any(|v| !v.is_finite()) {
            return Err(dynamics_error(key("com_m"), "must be finite"));
        }
        let origin = match &l.origin {
            Some(o) => {
                if o.xyz.iter().chain(&o.rpy).any(|v| !v.is_finite()) {
                    return Err(dynamics_error(key("origin"), "must be finite"));
                }
                o.pose()
            }
            None => Pose::identity(),
        };
        let i_ = l.inertia;
        let inertia = Matrix3::new(
            i_.ixx, i_.ixy, i_.ixz, i_.ixy, i_.iyy, i_.iyz, i_.ixz, i_.iyz, i_.izz,
        );
        check_inertia(&inertia).map_err(|m| dynamics_error(key("inertia"), m))?;
        let armature = l.armature_kg_m2.unwrap_or(0.0);
        if !(armature.is_finite() && armature >= 0.0) {
            return Err(dynamics_error(
                key("armature_kg_m2"),
                format!("must be finite and ≥ 0, got {armature}"),
            ));
        }
        let max_torque = l.max_torque_nm.unwrap_or(f64::INFINITY);
        if max_torque.is_nan() || max_torque <= 0.0 {
            return Err(dynamics_error(
                key("max_torque_nm"),
                format!("must be > 0, got {max_torque}"),
            ));
        }
        let p = map * origin;
        let r = p.rotation.matrix();
        links.push(LinkInertia {
            mass_kg: l.mass_kg,
            com_m: p.transform_point(&nalgebra::Point3::from(l.com_m)).coords,
            inertia_kg_m2: r * inertia * r.transpose(),
            armature_kg_m2: armature,
            max_torque_nm: max_torque,
        });
    }
    Ok(ArmDynamics {
        name: file.name,
        path: path.to_path_buf(),
        links,
    })
}

/// `arm_joint_i ← own_joint_i` for each link, or the link whose frames are not rigidly related
/// and by how much they moved.
fn link_frame_map(arm: &SerialChain, own: &SerialChain) -> Result<Vec<Pose>, (usize, f64)> {
    let n = arm.dof();
    // Two configurations inside every range (ranges may be unbounded).
    let q_at = |t: f64| -> Vec<f64> {
        arm.ranges()
            .enumerate()
            .map(|(i, r)| {
                let x = 0.3 + 0.1 * i as f64 + t;
                match (r.lower.is_finite(), r.upper.is_finite()) {
                    (true, true) => r.lower + (r.upper - r.lower) * (0.25 + 0.5 * (x % 1.0)),
                    _ => x,
                }
            })
            .collect()
    };
    let frames = |chain: &SerialChain, q: &[f64]| -> Vec<Pose> {
        let mut data = KinematicsData::new(chain);
        // Finite q of the right length: the update cannot fail.
        let _ = data.update(chain, q);
        data.joint_frames().to_vec()
    };
    let (q1, q2) = (q_at(0.0), q_at(0.37));
    let (a1, o1, a2, o2) = (
        frames(arm, &q1),
        frames(own, &q1),
        frames(arm, &q2),
        frames(own, &q2),
    );
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let m1 = a1[i].inverse() * o1[i];
        let m2 = a2[i].inverse() * o2[i];
        let gap = (m1.translation.vector - m2.translation.vector)
            .norm()
            .max((m1.rotation.matrix() - m2.rotation.matrix()).abs().max());
        if gap > 1e-9 {
            return Err((i, gap));
        }
        out.push(m1);
    }
    Ok(out)
}

/// A physical inertia tensor: symmetric (by construction), finite, positive principal moments
/// obeying `A + B ≥ C` (MuJoCo rejects others).
fn check_inertia(i: &Matrix3<f64>) -> Result<(), String> {
    if i.iter().any(|v| !v.is_finite()) {
        return Err("must be finite".into());
    }
    let e = i.symmetric_eigen().eigenvalues;
    let (a, b, c) = (e[0], e[1], e[2]);
    if a <= 0.0 || b <= 0.0 || c <= 0.0 {
        return Err(format!(
            "principal moments must be > 0, got {a:.3e}, {b:.3e}, {c:.3e}"
        ));
    }
    let tol = 1e-12 * (a + b + c);
    if a + b < c - tol || a + c < b - tol || b + c < a - tol {
        return Err(format!(
            "principal moments {a:.3e}, {b:.3e}, {c:.3e} violate the triangle inequality"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_own_keys_are_the_fields_of_their_struct() {
        assert_eq!(
            PhysicsFile::own_keys(),
            ["seed", "physics_period_s", "gravity_m_s2", "object", "weld"]
        );
        assert_eq!(crate::scenario::schema::HardwareFile::own_keys(), ["seed"]);
    }

    #[test]
    fn a_rod_inertia_passes_and_a_flat_one_fails() {
        assert!(check_inertia(&Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.01))).is_ok());
        assert!(check_inertia(&Matrix3::from_diagonal(&Vector3::new(1.0, 0.1, 2.0))).is_err());
        assert!(check_inertia(&Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.0))).is_err());
    }
}
