//! Every arm and the held object in MuJoCo, driven by the controller's joint velocities through
//! each joint's servo (`docs/physics.md`).
//!
//! One control period of `advance`: the command goes through the delay and the saturation of each
//! arm's low-level controller (as in the hardware model); then, for each of the `period_s / h`
//! physics steps, every joint's servo integrates it into a reference `q_ref += u·h` and applies
//! `τ = kp·(q_ref − q) + kd·(u − q̇)` (MuJoCo position and velocity actuators; the damping is
//! integrated implicitly), on top of the gravity compensation of the arm's own links (`gravcomp`)
//! and, optionally, of its share of the object's weight (`τ = Jᵀ·w` at the tool, `1/N` of the
//! weight with N arms). After each physics step the weld forces on the object give its internal
//! wrench.

use std::sync::{Arc, Once};

use mujoco_rs::mujoco_c::{mjVERSION_HEADER, mj_jacSite, mj_version, mjtConstraint};
use mujoco_rs::prelude::*;
use nalgebra::{Matrix3, Vector3};

use super::mjcf::{self, names, MjcfInput, ServoGains};
use crate::scenario::physics::PhysicsResponse;
use crate::scenario::Scenario;
use crate::sim::wrench::{GraspWrench, InternalWrench, InternalWrenchStats, InternalWrenches};
use dualarm::random::Rng;

/// A physics model that MuJoCo could not build from the generated MJCF (a bug, or parameters
/// MuJoCo rejects).
#[derive(Debug, thiserror::Error)]
#[error("MuJoCo rejected the generated model: {0}")]
pub struct PhysicsError(pub String);

/// Every arm and the object in MuJoCo; sized once, never allocates per step.
#[derive(Clone)]
pub struct PhysicsPlant {
    data: MjData<Arc<MjModel>>,
    n: usize,
    substeps: usize,
    h: f64,
    /// Per joint (stacked in the rig's order): qpos and dof addresses, actuator indices.
    qpos_adr: Vec<usize>,
    dof_adr: Vec<usize>,
    position_actuator: Vec<usize>,
    velocity_actuator: Vec<usize>,
    object_body: usize,
    object_dof: usize,
    /// Per arm (rig order): its tool site, the object's grasp site and the weld between them.
    tool_site: Vec<usize>,
    grasp_site: Vec<usize>,
    weld: Vec<usize>,
    /// Per arm: its joints in the stacked vector.
    joints: Vec<std::ops::Range<usize>>,
    q_ref: Vec<f64>,
    velocity: Vec<f64>,
    delay: Vec<usize>,
    history: Vec<f64>,
    rows: usize,
    max_velocity: Vec<f64>,
    applied: Vec<f64>,
    noise_std: Vec<f64>,
    noisy: bool,
    rng: Rng,
    /// Per arm: whether its servo carries its share of the object's weight.
    payload: Vec<bool>,
    /// Each arm's share of the object's weight, `m·g/N` (N).
    weight_share_n: f64,
    /// MuJoCo's velocity dimension (every arm and the object's 6).
    nv: usize,
    /// `mj_jacSite`'s translational Jacobian, 3×nv.
    jacp: Vec<f64>,
    /// Per weld: the generalised force on the object's free joint.
    generalised: Vec<[f64; 6]>,
    /// Per arm: its grasp's wrench on the object.
    grasps: Vec<GraspWrench>,
    wrenches: InternalWrenches,
    /// The object's internal wrench over every physics step, then each grasp's.
    stats: InternalWrenchStats,
    grasp_stats: Vec<InternalWrenchStats>,
    step: usize,
}

impl std::fmt::Debug for PhysicsPlant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PhysicsPlant")
            .field("joints", &self.n)
            .field("substeps", &self.substeps)
            .field("physics_period_s", &self.h)
            .field("step", &self.step)
            .finish_non_exhaustive()
    }
}

/// MuJoCo's messages go to the `log` crate (dropped unless a logger is installed) instead of
/// `MUJOCO_LOG.TXT` in the working directory.
fn quiet_mujoco() {
    static ONCE: Once = Once::new();
    // SAFETY: the hook is installed before this process builds its first MuJoCo model (every
    // model is built after this call, and `Once` makes other threads wait for it).
    ONCE.call_once(|| unsafe { install_logging_hook() });
}

fn model(xml: &str) -> Result<Arc<MjModel>, PhysicsError> {
    MjModel::from_xml_string(xml)
        .map(Arc::new)
        .map_err(|e| PhysicsError(e.to_string()))
}

impl PhysicsPlant {
    /// Builds the MuJoCo model of `scenario` (whose response is `physics`) at its initial state.
    ///
    /// The servo gains come from the joint-space mass matrix `M(q₀)` at the start:
    /// `kp_i = M_ii·ω_n²`, `kd_i = 2ζ·M_ii·ω_n`, so that each joint alone would follow its
    /// reference as a critically damped (ζ = 1) second-order system of natural frequency ω_n.
    pub fn new(
        scenario: &Scenario,
        physics: &PhysicsResponse,
    ) -> Result<PhysicsPlant, PhysicsError> {
        // mujoco-rs panics on a library of another version: say so instead.
        // SAFETY: mj_version only reads a constant of the loaded library.
        let linked = unsafe { mj_version() } as u32;
        if linked != mjVERSION_HEADER {
            return Err(PhysicsError(format!(
                "the MuJoCo library found at run time is version {linked}, the bindings need \
                 {mjVERSION_HEADER} (3.17.0): run through scripts/mujoco.sh, which sets \
                 LD_LIBRARY_PATH to the pinned library"
            )));
        }
        quiet_mujoco();
        // Two or more arms, each with its physics table (checked when the scenario was built).
        let rig = &scenario.rig;
        let n = rig.dof();
        let arms = rig.arm_count();
        let joints: Vec<std::ops::Range<usize>> = (0..arms).map(|i| rig.joints(i)).collect();
        // The arm of each stacked joint (every j < n has one) and its index there.
        let arm_of = |j: usize| rig.arm_of_joint(j).unwrap_or((0, j));
        let joint_names = joint_names(rig);
        let mut input = MjcfInput {
            rig,
            master: scenario.master,
            physics,
            initial: &scenario.initial_joints,
            gains: &vec![ServoGains { kp: 0.0, kd: 0.0 }; n],
        };
        // A first model for the mass matrix at the start.
        let first = model(&mjcf::generate(&input))?;
        let mut data = MjData::new(first.clone());
        let (qpos_adr, dof_adr) = joint_addresses(&first, &joint_names)?;
        set_arm_qpos(&mut data, &qpos_adr, scenario);
        data.forward();
        let nv = first.ffi().nv as usize;
        let mut m = vec![0.0; nv * nv];
        data.full_m(&mut m)
            .map_err(|e| PhysicsError(format!("mass matrix: {e:?}")))?;
        let gains: Vec<ServoGains> = (0..n)
            .map(|i| {
                let arm = &physics.arms[arm_of(i).0];
                let (w, zeta) = (arm.servo_frequency_rad_s, arm.servo_damping_ratio);
                let mii = m[dof_adr[i] * nv + dof_adr[i]];
                ServoGains {
                    kp: mii * w * w,
                    kd: 2.0 * zeta * mii * w,
                }
            })
            .collect();
        input.gains = &gains;
        let model = model(&mjcf::generate(&input))?;
        let mut data = MjData::new(model.clone());
        set_arm_qpos(&mut data, &qpos_adr, scenario);
        data.forward();

        let id = |kind: MjtObjBase, name: &str| {
            model
                .name_to_id(kind, name)
                .ok_or_else(|| PhysicsError(format!("no {kind:?} named {name}")))
        };
        let mut position_actuator = Vec::with_capacity(n);
        let mut velocity_actuator = Vec::with_capacity(n);
        for j in 0..n {
            let (arm, local) = arm_of(j);
            let arm = &rig.names()[arm];
            let actuator = |name: String| id(MjtObjBase::mjOBJ_ACTUATOR, &name);
            position_actuator.push(actuator(names::position_actuator(arm, local + 1))?);
            velocity_actuator.push(actuator(names::velocity_actuator(arm, local + 1))?);
        }
        let object_joint = id(MjtObjBase::mjOBJ_JOINT, names::OBJECT)?;
        let object_dof = model.jnt_dofadr()[object_joint] as usize;
        let per_joint = |f: &dyn Fn(&crate::scenario::physics::ArmPhysics, usize) -> f64| {
            (0..n)
                .map(|j| {
                    let (arm, local) = arm_of(j);
                    f(&physics.arms[arm], local)
                })
                .collect::<Vec<f64>>()
        };
        let delay: Vec<usize> = (0..n)
            .map(|j| physics.arms[arm_of(j).0].delay_periods)
            .collect();
        let rows = delay.iter().copied().max().unwrap_or(0) + 1;
        let noise_std = per_joint(&|a, _| a.noise_std);
        let q_ref: Vec<f64> = qpos_adr.iter().map(|&a| data.qpos()[a]).collect();
        let substeps = (scenario.period_s / physics.physics_period_s).round() as usize;
        let max_velocity = per_joint(&|a, i| a.max_joint_velocity[i]);
        let per_arm = |kind: MjtObjBase, name: fn(&str) -> String| {
            rig.names()
                .iter()
                .map(|a| id(kind, &name(a)))
                .collect::<Result<Vec<usize>, PhysicsError>>()
        };
        Ok(PhysicsPlant {
            n,
            substeps,
            h: physics.physics_period_s,
            position_actuator,
            velocity_actuator,
            object_body: id(MjtObjBase::mjOBJ_BODY, names::OBJECT)?,
            object_dof,
            tool_site: per_arm(MjtObjBase::mjOBJ_SITE, names::tool_site)?,
            grasp_site: per_arm(MjtObjBase::mjOBJ_SITE, names::grasp_site)?,
            weld: per_arm(MjtObjBase::mjOBJ_EQUALITY, names::weld)?,
            joints,
            q_ref,
            velocity: vec![0.0; n],
            history: vec![0.0; rows * n],
            rows,
            delay,
            max_velocity,
            applied: vec![0.0; n],
            noisy: noise_std.iter().any(|s| *s > 0.0),
            noise_std,
            rng: Rng::new(physics.seed),
            payload: physics
                .arms
                .iter()
                .map(|a| a.payload_compensation)
                .collect(),
            weight_share_n: physics.object.mass_kg * physics.gravity_m_s2 / arms as f64,
            jacp: vec![0.0; 3 * nv],
            nv,
            generalised: vec![[0.0; 6]; arms],
            grasps: vec![GraspWrench::default(); arms],
            wrenches: InternalWrenches::new(arms),
            stats: InternalWrenchStats::default(),
            grasp_stats: vec![InternalWrenchStats::default(); arms],
            step: 0,
            qpos_adr,
            dof_adr,
            data,
        })
    }

    /// Whether the controller sees the exact joint positions.
    pub fn exact_sensing(&self) -> bool {
        !self.noisy
    }

    /// The joint velocities at the end of the last period (rad/s), stacked in the rig's order.
    pub fn velocity(&self) -> &[f64] {
        &self.velocity
    }

    /// Each grasp's wrench on the object at the last physics step, one per arm in the rig's
    /// order (world frame; moments about each grasp point).
    pub fn grasp_wrenches_on_object(&self) -> &[GraspWrench] {
        &self.grasps
    }

    /// The object's internal wrench at the last physics step ([`InternalWrenches::object`]).
    pub fn internal_wrench(&self) -> &InternalWrench {
        self.wrenches.object()
    }

    /// The internal wrench at the last physics step, per grasp and for the object.
    pub fn internal_wrenches(&self) -> &InternalWrenches {
        &self.wrenches
    }

    /// The object's internal wrench: maxima and RMS over every physics step so far.
    pub fn internal_stats(&self) -> &InternalWrenchStats {
        &self.stats
    }

    /// Each grasp's internal wrench: maxima and RMS over every physics step so far (rig order).
    pub fn grasp_stats(&self) -> &[InternalWrenchStats] {
        &self.grasp_stats
    }

    /// MuJoCo's warnings so far (instabilities, bad accelerations): 0 in a sound run.
    pub fn warnings(&self) -> usize {
        self.data
            .warning()
            .iter()
            .map(|w| w.number.max(0) as usize)
            .sum()
    }

    /// The MuJoCo model (for tests and tools).
    pub fn model(&self) -> &MjModel {
        self.data.model()
    }

    /// What the joint sensors report for the true positions `q`.
    pub fn measure(&mut self, q: &[f64], out: &mut [f64]) {
        out.copy_from_slice(q);
        if self.noisy {
            for (o, s) in out.iter_mut().zip(&self.noise_std) {
                if *s > 0.0 {
                    *o += s * self.rng.normal();
                }
            }
        }
    }

    /// Applies `command` (rad/s) over one control period, writing the new joint positions to `q`.
    pub fn advance(&mut self, command: &[f64], q: &mut [f64]) {
        let n = self.n;
        let row = self.step % self.rows;
        self.history[row * n..(row + 1) * n].copy_from_slice(command);
        for i in 0..n {
            let d = self.delay[i];
            let u = if self.step >= d {
                self.history[((self.step - d) % self.rows) * n + i]
            } else {
                0.0
            };
            self.applied[i] = u.clamp(-self.max_velocity[i], self.max_velocity[i]);
        }
        for _ in 0..self.substeps {
            self.data.step1();
            let ctrl = self.data.ctrl_mut();
            for i in 0..n {
                self.q_ref[i] += self.applied[i] * self.h;
                ctrl[self.position_actuator[i]] = self.q_ref[i];
                ctrl[self.velocity_actuator[i]] = self.applied[i];
            }
            self.payload_torques();
            self.data.step2();
            self.grasp_wrenches();
            self.wrenches.update(&self.grasps);
            self.stats.add(self.wrenches.object());
            for (s, w) in self.grasp_stats.iter_mut().zip(self.wrenches.grasps()) {
                s.add(w);
            }
        }
        let (qpos, qvel) = (self.data.qpos(), self.data.qvel());
        for i in 0..n {
            let (qi, vi) = (qpos[self.qpos_adr[i]], qvel[self.dof_adr[i]]);
            // A diverged physics step is not passed on (MuJoCo also counts it as a warning).
            if qi.is_finite() && vi.is_finite() {
                q[i] = qi;
                self.velocity[i] = vi;
            }
        }
        self.step += 1;
    }

    /// `qfrc_applied` on each arm: `Jᵀ·F` at its tool, `F` the force that holds its share `1/N` of
    /// the object's weight (the object's centre of mass is the grasps' centroid: equal forces at
    /// the grasps carry it with no moment from any, and these shares have no internal wrench).
    fn payload_torques(&mut self) {
        let nv = self.nv;
        let force = Vector3::new(0.0, 0.0, self.weight_share_n);
        for (arm, &site) in self.tool_site.iter().enumerate() {
            if !self.payload[arm] {
                continue;
            }
            // SAFETY: jacp holds 3·nv numbers, the rotational part is not asked for (null), the site
            // id is valid, and step1 has
            // computed the kinematics mj_jacSite reads.
            unsafe {
                mj_jacSite(
                    self.data.model().ffi(),
                    self.data.ffi(),
                    self.jacp.as_mut_ptr(),
                    std::ptr::null_mut(),
                    site as i32,
                );
            }
            let qfrc = self.data.qfrc_applied_mut();
            for i in self.joints[arm].clone() {
                let d = self.dof_adr[i];
                qfrc[d] = (0..3).map(|r| self.jacp[r * nv + d] * force[r]).sum();
            }
        }
    }

    /// Each weld's wrench on the object, into `grasps`: for weld k the generalised force
    /// `Σ_r J[r, object dofs]·f[r]` over its constraint rows, i.e. the force (world) and the moment
    /// about the object's origin (in its frame: MuJoCo's free joint) on the object, moved to the
    /// grasp point.
    fn grasp_wrenches(&mut self) {
        let data = self.data.ffi();
        let nefc = data.nefc as usize;
        let nv = self.nv;
        // SAFETY: after mj_step2 the first nefc entries of efc_type, efc_id, efc_force and the
        // dense nefc×nv efc_J (the model asks for jacobian="dense") are initialised.
        let (types, ids, forces, jac) = unsafe {
            (
                std::slice::from_raw_parts(data.efc_type, nefc),
                std::slice::from_raw_parts(data.efc_id, nefc),
                std::slice::from_raw_parts(data.efc_force, nefc),
                std::slice::from_raw_parts(data.efc_J, nefc * nv),
            )
        };
        for g in self.generalised.iter_mut() {
            *g = [0.0; 6];
        }
        for r in 0..nefc {
            if types[r] != mjtConstraint::mjCNSTR_EQUALITY as i32 {
                continue;
            }
            for (k, &weld) in self.weld.iter().enumerate() {
                if ids[r] as usize == weld {
                    for (j, g) in self.generalised[k].iter_mut().enumerate() {
                        *g += jac[r * nv + self.object_dof + j] * forces[r];
                    }
                }
            }
        }
        let xmat = self.data.xmat()[self.object_body];
        let world_from_object = Matrix3::from_row_slice(&xmat);
        let origin = Vector3::from(self.data.xpos()[self.object_body]);
        let sites = self.data.site_xpos();
        // The free joint's generalised force: the force (world) and, in the object's frame, the
        // moment about its origin; moved to the grasp point: n_p = n_o + (o − p) × f.
        for ((out, g), &site) in self
            .grasps
            .iter_mut()
            .zip(&self.generalised)
            .zip(&self.grasp_site)
        {
            let point = Vector3::from(sites[site]);
            let force = Vector3::new(g[0], g[1], g[2]);
            let moment = world_from_object * Vector3::new(g[3], g[4], g[5]);
            *out = GraspWrench {
                point,
                force,
                moment: moment + (origin - point).cross(&force),
            };
        }
    }
}

/// The MuJoCo joint of every joint of the rig, stacked ([`names::joint`]).
pub fn joint_names(rig: &dualarm::kinematics::Rig) -> Vec<String> {
    rig.names()
        .iter()
        .enumerate()
        .flat_map(|(k, name)| (1..=rig.joints(k).len()).map(move |i| names::joint(name, i)))
        .collect()
}

fn joint_addresses(
    model: &MjModel,
    names: &[String],
) -> Result<(Vec<usize>, Vec<usize>), PhysicsError> {
    let mut qpos = Vec::with_capacity(names.len());
    let mut dof = Vec::with_capacity(names.len());
    for name in names {
        let j = model
            .name_to_id(MjtObjBase::mjOBJ_JOINT, name)
            .ok_or_else(|| PhysicsError(format!("no joint named {name}")))?;
        qpos.push(model.jnt_qposadr()[j] as usize);
        dof.push(model.jnt_dofadr()[j] as usize);
    }
    Ok((qpos, dof))
}
fn set_arm_qpos(data: &mut MjData<Arc<MjModel>>, qpos_adr: &[usize], scenario: &Scenario) {
    let qpos = data.qpos_mut();
    for (&a, &v) in qpos_adr.iter().zip(&scenario.initial_joints) {
        qpos[a] = v;
    }
}
