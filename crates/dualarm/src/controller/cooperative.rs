//! The cooperative controller of eq. (16): one object built from two arms and a configuration, whose
//! [`Controller::step`] maps joint positions and references to joint velocities.

use nalgebra::{Matrix6xX, Vector3, Vector6};

use crate::controller::config::{ConfigError, ControllerConfig};
use crate::controller::limits::JointLimit;
use crate::controller::priority::{
    analyse_redundancy, PriorityMode, Promotion, RedundancyAnalysis,
};
use crate::kinematics::{rotate_jacobian, ArmId, DualArm, DualArmData};
use crate::linalg::{Hierarchy, HierarchyForm, Level, LevelReport, RowInverse};
use crate::spatial::{orientation_error, pose_is_finite, Pose, Twist};

/// The references of one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reference {
    /// Desired relative pose `A_e ← B_e` (P_Rd and R_Rd in A's tool frame).
    pub a_tool_from_b_tool: Pose,
    /// Desired relative twist `[Ṗ_Rd; ω_Rd]` in A's tool frame (feed-forward of eq. 8).
    pub relative_twist_in_a_tool: Twist,
    /// Desired pose of A's tool in the world, `W ← A_e`.
    pub world_from_a_tool: Pose,
    /// Desired twist of A's tool in the world frame, `v` of the tool origin (feed-forward).
    pub a_tool_twist_in_world: Twist,
}

impl Reference {
    /// Hold both poses: zero feed-forward.
    pub fn hold(a_tool_from_b_tool: Pose, world_from_a_tool: Pose) -> Reference {
        Reference {
            a_tool_from_b_tool,
            relative_twist_in_a_tool: Twist::zeros(),
            world_from_a_tool,
            a_tool_twist_in_world: Twist::zeros(),
        }
    }

    fn is_finite(&self) -> bool {
        pose_is_finite(&self.a_tool_from_b_tool)
            && pose_is_finite(&self.world_from_a_tool)
            && self.relative_twist_in_a_tool.iter().all(|v| v.is_finite())
            && self.a_tool_twist_in_world.iter().all(|v| v.is_finite())
    }
}

/// How a step ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum StepOutcome {
    /// A command was computed.
    #[default]
    Ok,
    /// A joint position or a reference was NaN or infinite: the command is zero.
    NonFiniteInput,
    /// A slice had the wrong length: the command (as far as it fits) is zero.
    WrongLength,
    /// The computation produced a non-finite value (it should not): the command is zero.
    NonFiniteOutput,
}

/// What happened in one step. `Copy`, no heap.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct StepStatus {
    /// Whether a command was computed.
    pub outcome: StepOutcome,
    /// Level 1, the relative task: rank, σ_min, damping, residual, whether it was met.
    pub relative: LevelReport,
    /// Level 2, arm A's world task.
    pub arm_a: LevelReport,
    /// The number of critical joints (past a threshold) in both arms.
    pub critical_joints: usize,
    /// Whether any joint is beyond a limit.
    pub limit_violated: bool,
    /// Which arms' repulsion sat at level 2 in this step.
    pub promotion: Promotion,
    /// The factor (≤ 1) by which the command was scaled to respect the speed bound; 1 if not.
    pub velocity_scale: f64,
    /// ‖P_Rd − P_R‖ (m).
    pub relative_position_error: f64,
    /// Angle of `R_Rd·R_Rᵀ` (rad).
    pub relative_orientation_error: f64,
    /// ‖p_Ad − p_A‖ over arm A's task rows (m).
    pub arm_a_position_error: f64,
    /// Orientation error of arm A over its task rows (rad).
    pub arm_a_orientation_error: f64,
}

/// The cooperative controller (eq. 16 with the promotion of eq. 18).
///
/// ```text
/// q̇ = J_R⁺(ẋ_Rd + K_R·e_R) + P_R( [J_A 0]⁺(ẋ_Ad + K·e_A) + P_X·H·W·(q_T − q) )
/// ```
///
/// * Level 1: the relative pose (CLIK, eq. 8), rows in A's tool frame.
/// * Level 2: arm A's tool pose in the world frame, on the rows the configuration selects.
/// * Level 3: joint-limit repulsion (eq. 13-15), each arm's part at level 3 or promoted to level 2
///   ([`Promotion`]).
///
/// In the paper's form the level-3 term is `P_R·P_AB·q̇⁺`, with `P_A`, `P_B` the null-space
/// projectors of the arms' own task rows (paper note 4), exactly as printed. In the exact form it is
/// `Pᴬ₂·q̇⁺`, the projector onto the null space of both higher levels, so that arm A's task is not
/// disturbed by a non-promoted repulsion. In both, a promoted arm's part is `P_R·q̇⁺_X`, which keeps
/// the relative task and competes with A's task.
#[derive(Clone, Debug)]
pub struct Controller {
    config: ControllerConfig,
    arms: DualArm,
    data: DualArmData,
    promotion: Promotion,
    redundancy: RedundancyAnalysis,
    hierarchy: Hierarchy,
    /// `[J_A 0]` in the world frame, 6×n. Its first n_a columns, J_A (world), also serve for P_A in
    /// the paper's form (the zero columns add nothing to the Gram matrix and are never read by the
    /// n_a-long projection).
    arm_a_task_jacobian: Matrix6xX<f64>,
    /// J_B (world), 6×n_b: for P_B in the paper's form.
    arm_b_world_jacobian: Matrix6xX<f64>,
    arm_a_inverse: RowInverse,
    arm_b_inverse: RowInverse,
    limits: Vec<Option<JointLimit>>,
    weights: Vec<f64>,
    repulsive: Vec<f64>,
    promoted_part: Vec<f64>,
    lower_part: Vec<f64>,
    command: Vec<f64>,
    relative_error: Vector6<f64>,
    arm_a_error: Vector6<f64>,
}

impl Controller {
    /// Allocates: validates `config` against `arms` and sizes every buffer.
    pub fn new(config: ControllerConfig, arms: &DualArm) -> Result<Controller, ConfigError> {
        validate(&config, arms)?;
        let n_a = arms.a.model.dof();
        let n_b = arms.b.model.dof();
        let n = n_a + n_b;
        let redundancy =
            analyse_redundancy(arms, config.relative_components, config.arm_a_components);
        let promotion = match config.priority {
            PriorityMode::Auto => redundancy.promotion(),
            PriorityMode::Explicit(p) => p,
        };
        let limits: Vec<Option<JointLimit>> = config
            .joint_limits_a
            .iter()
            .chain(config.joint_limits_b.iter())
            .copied()
            .collect();
        Ok(Controller {
            hierarchy: Hierarchy::new(n, 2, config.hierarchy, config.inverse),
            arm_a_inverse: RowInverse::new(config.inverse),
            arm_b_inverse: RowInverse::new(config.inverse),
            config,
            arms: arms.clone(),
            data: DualArmData::new(arms),
            promotion,
            redundancy,
            arm_a_task_jacobian: Matrix6xX::zeros(n),
            arm_b_world_jacobian: Matrix6xX::zeros(n_b),
            limits,
            weights: vec![0.0; n],
            repulsive: vec![0.0; n],
            promoted_part: vec![0.0; n],
            lower_part: vec![0.0; n],
            command: vec![0.0; n],
            relative_error: Vector6::zeros(),
            arm_a_error: Vector6::zeros(),
        })
    }

    /// One control step. `q_a`, `q_b`: joint positions (rad or m); writes `[q̇_A; q̇_B]` into `out`
    /// (length n_a + n_b). Never allocates, never panics; on non-finite input or a wrong length it
    /// writes zeros and says so in the status.
    pub fn step(
        &mut self,
        q_a: &[f64],
        q_b: &[f64],
        reference: &Reference,
        out: &mut [f64],
    ) -> StepStatus {
        let mut status = StepStatus {
            promotion: self.promotion,
            velocity_scale: 1.0,
            ..StepStatus::default()
        };
        let n_a = self.arms.a.model.dof();
        let n = self.command.len();
        if q_a.len() != n_a || q_b.len() != n - n_a || out.len() != n {
            out.fill(0.0);
            status.outcome = StepOutcome::WrongLength;
            return status;
        }
        if !q_a.iter().chain(q_b).all(|v| v.is_finite()) || !reference.is_finite() {
            out.fill(0.0);
            status.outcome = StepOutcome::NonFiniteInput;
            return status;
        }
        if self.data.update(&self.arms, q_a, q_b).is_err() {
            out.fill(0.0);
            status.outcome = StepOutcome::NonFiniteInput;
            return status;
        }
        let cfg = &self.config;

        // Level 1: e_R = [P_Rd − P_R; log(R_Rd·R_Rᵀ)] in A_e; v₁ = ẋ_Rd + K_R·e_R.
        let actual = self.data.a_tool_from_b_tool();
        let desired = &reference.a_tool_from_b_tool;
        let e_p = desired.translation.vector - actual.translation.vector;
        let e_o = orientation_error(&desired.rotation, &actual.rotation);
        self.relative_error = stack(&e_p, &e_o);
        let mut v1 = reference.relative_twist_in_a_tool;
        for r in 0..6 {
            v1[r] = if cfg.relative_components.contains_row(r) {
                v1[r] + cfg.relative_gain[r] * self.relative_error[r]
            } else {
                0.0
            };
        }
        status.relative_position_error =
            norm_over(&self.relative_error, 0, cfg.relative_components);
        status.relative_orientation_error =
            norm_over(&self.relative_error, 3, cfg.relative_components);

        // Level 2: A's tool in the world; [J_A 0] with J_A rotated into the world frame.
        let world_a_tool = self.data.world_from_a_tool();
        let target = &reference.world_from_a_tool;
        let e_p = target.translation.vector - world_a_tool.translation.vector;
        let e_o = orientation_error(&target.rotation, &world_a_tool.rotation);
        self.arm_a_error = stack(&e_p, &e_o);
        let mut v2 = reference.a_tool_twist_in_world;
        for r in 0..6 {
            v2[r] = if cfg.arm_a_components.contains_row(r) {
                v2[r] + cfg.arm_a_gain[r] * self.arm_a_error[r]
            } else {
                0.0
            };
        }
        status.arm_a_position_error = norm_over(&self.arm_a_error, 0, cfg.arm_a_components);
        status.arm_a_orientation_error = norm_over(&self.arm_a_error, 3, cfg.arm_a_components);
        rotate_jacobian(
            self.arms.a.world_from_base.rotation.matrix(),
            self.data.a.jacobian_in_base(),
            &mut self.arm_a_task_jacobian,
            0,
        );

        // Level 3: q̇⁺ = H·W·(q_T − q) (eq. 13-14).
        for i in 0..n {
            let q = if i < n_a { q_a[i] } else { q_b[i - n_a] };
            match &self.limits[i] {
                Some(limit) => {
                    let rep = limit.repulsion(q, cfg.activation);
                    self.weights[i] = rep.weight;
                    self.repulsive[i] = rep.velocity;
                    status.critical_joints += rep.critical as usize;
                    status.limit_violated |= rep.margin < 0.0;
                }
                None => {
                    self.weights[i] = 0.0;
                    self.repulsive[i] = 0.0;
                }
            }
        }
        let promoted = [self.promotion.a, self.promotion.b];
        for i in 0..n {
            let arm = (i >= n_a) as usize;
            if promoted[arm] {
                self.promoted_part[i] = self.repulsive[i];
                self.lower_part[i] = 0.0;
            } else {
                self.promoted_part[i] = 0.0;
                self.lower_part[i] = self.repulsive[i];
            }
        }
        let bottom = match cfg.hierarchy {
            HierarchyForm::Paper => {
                // P_AB on the non-promoted parts, then added at level 2 (inside P_R), as eq. (16).
                if !promoted[0] {
                    self.arm_a_inverse
                        .factor(&self.arm_a_task_jacobian, cfg.arm_a_components);
                    self.arm_a_inverse
                        .project(&self.arm_a_task_jacobian, &mut self.lower_part[..n_a]);
                }
                if !promoted[1] {
                    rotate_jacobian(
                        self.arms.b.world_from_base.rotation.matrix(),
                        self.data.b.jacobian_in_base(),
                        &mut self.arm_b_world_jacobian,
                        0,
                    );
                    self.arm_b_inverse
                        .factor(&self.arm_b_world_jacobian, cfg.arm_b_components);
                    self.arm_b_inverse
                        .project(&self.arm_b_world_jacobian, &mut self.lower_part[n_a..]);
                }
                for i in 0..n {
                    self.promoted_part[i] += self.lower_part[i];
                }
                None
            }
            HierarchyForm::Exact => Some(&self.lower_part[..]),
        };
        let levels = [
            Level {
                jacobian: self.data.relative_jacobian_in_a_tool(),
                rows: cfg.relative_components,
                desired: &v1,
                joint_velocity: None,
            },
            Level {
                jacobian: &self.arm_a_task_jacobian,
                rows: cfg.arm_a_components,
                desired: &v2,
                joint_velocity: Some(&self.promoted_part),
            },
        ];
        self.hierarchy.solve(&levels, bottom, &mut self.command);
        let reports = self.hierarchy.reports();
        status.relative = reports[0];
        status.arm_a = reports[1];

        if !self.command.iter().all(|v| v.is_finite()) {
            out.fill(0.0);
            status.outcome = StepOutcome::NonFiniteOutput;
            return status;
        }
        if let Some(limit) = cfg.max_joint_speed {
            let largest = self.command.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if largest > limit {
                status.velocity_scale = limit / largest;
            }
        }
        for (o, c) in out.iter_mut().zip(&self.command) {
            *o = c * status.velocity_scale;
        }
        status
    }

    /// The configuration.
    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// The arms.
    pub fn arms(&self) -> &DualArm {
        &self.arms
    }

    /// The promotion in force (resolved from the automatic mode at construction).
    pub fn promotion(&self) -> Promotion {
        self.promotion
    }

    /// The redundancy the higher levels leave to each arm (what the automatic mode decided from).
    pub fn redundancy(&self) -> RedundancyAnalysis {
        self.redundancy
    }

    /// Kinematics of the last step.
    pub fn kinematics(&self) -> &DualArmData {
        &self.data
    }

    /// Activation weights w of the last step, `[A; B]`.
    pub fn activation_weights(&self) -> &[f64] {
        &self.weights
    }

    /// The repulsive velocities q̇⁺ of the last step before projection, `[A; B]` (rad/s).
    pub fn repulsive_velocity(&self) -> &[f64] {
        &self.repulsive
    }

    /// The relative error e_R of the last step, `[position (m); rotation vector (rad)]`, A's tool
    /// frame (all six rows, selected or not).
    pub fn relative_error(&self) -> &Vector6<f64> {
        &self.relative_error
    }

    /// Arm A's world error e_A of the last step, world frame, all six rows.
    pub fn arm_a_error(&self) -> &Vector6<f64> {
        &self.arm_a_error
    }

    /// The number of joints of arm `id`.
    pub fn dof(&self, id: ArmId) -> usize {
        self.arms.arm(id).model.dof()
    }
}

fn stack(p: &Vector3<f64>, o: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(p.x, p.y, p.z, o.x, o.y, o.z)
}

fn norm_over(v: &Vector6<f64>, start: usize, rows: crate::spatial::Components) -> f64 {
    let mut s = 0.0;
    for r in start..start + 3 {
        if rows.contains_row(r) {
            s += v[r] * v[r];
        }
    }
    s.sqrt()
}

fn validate(config: &ControllerConfig, arms: &DualArm) -> Result<(), ConfigError> {
    let n_a = arms.a.model.dof();
    let n_b = arms.b.model.dof();
    if config.relative_components.count() == 0 {
        return Err(ConfigError::new(
            "relative_components",
            "the relative task needs at least one component (x, y, z, rx, ry, rz)",
        ));
    }
    for (name, gains) in [
        ("relative_gain", &config.relative_gain),
        ("arm_a_gain", &config.arm_a_gain),
    ] {
        for (i, g) in gains.iter().enumerate() {
            if !(g.is_finite() && *g >= 0.0) {
                return Err(ConfigError::new(
                    format!("{name}[{i}]"),
                    format!("gains must be finite and >= 0, got {g}"),
                ));
            }
        }
    }
    for (name, limits, n, arm) in [
        ("joint_limits_a", &config.joint_limits_a, n_a, &arms.a),
        ("joint_limits_b", &config.joint_limits_b, n_b, &arms.b),
    ] {
        if limits.len() != n {
            return Err(ConfigError::new(
                name,
                format!(
                    "one entry per joint: the model '{}' has {n} joints, got {}",
                    arm.model.name(),
                    limits.len()
                ),
            ));
        }
        for (i, limit) in limits.iter().enumerate() {
            if let Some(limit) = limit {
                limit
                    .validate()
                    .map_err(|m| ConfigError::new(format!("{name} (joint {})", i + 1), m))?;
            }
        }
    }
    config
        .inverse
        .validate()
        .map_err(|m| ConfigError::new("inverse", m))?;
    if let Some(s) = config.max_joint_speed {
        if !(s.is_finite() && s > 0.0) {
            return Err(ConfigError::new(
                "max_joint_speed",
                format!("must be finite and > 0, got {s}"),
            ));
        }
    }
    Ok(())
}
