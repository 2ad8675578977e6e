//! How the simulated robots respond to commanded joint velocities.

/// The robot response model of a scenario.
#[derive(Clone, Debug, PartialEq)]
pub enum RobotResponse {
    /// The commanded velocity is held over the period and integrated exactly:
    /// `q_{k+1} = q_k + q̇_k·Δt`. Joint sensors are exact.
    Ideal,
    /// Each arm's native low-level controller, as a model: see [`ArmHardware`].
    Hardware(HardwareResponse),
    /// Rigid-body physics in MuJoCo: see [`crate::scenario::physics::PhysicsResponse`].
    Mujoco(Box<crate::scenario::physics::PhysicsResponse>),
}

impl RobotResponse {
    /// `ideal`, `hardware` or `mujoco`.
    pub fn name(&self) -> &'static str {
        match self {
            RobotResponse::Ideal => "ideal",
            RobotResponse::Hardware(_) => "hardware",
            RobotResponse::Mujoco(_) => "mujoco",
        }
    }
}

/// The hardware model of every arm. The control period is the scenario's `period_s` (the paper's
/// hardware loop ran at 100 Hz: `period_s = 0.01`).
#[derive(Clone, Debug, PartialEq)]
pub struct HardwareResponse {
    /// Seed of the measurement noise (the run is deterministic for a seed).
    pub seed: u64,
    /// Each arm's low-level controller, in rig order.
    pub arms: Vec<ArmHardware>,
}

/// One arm's low-level controller, applied per joint, in this order:
///
/// 1. **delay**: the command computed at step k is applied from step `k + delay_periods` on (zero
///    before the first one arrives);
/// 2. **saturation**: clamped to `±max_joint_velocity[i]`;
/// 3. **lag**: the actual velocity follows the applied command `u` as `τ·v̇ = u − v`, integrated
///    exactly over the period (`v ← u + (v − u)·e^{−Δt/τ}`, and the position by the integral of
///    `v`); `τ = 0` means `v = u`;
/// 4. **sensing**: the controller sees `q + n`, `n ~ N(0, noise_std²)` drawn per joint and step.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmHardware {
    /// τ (s), ≥ 0.
    pub time_constant_s: f64,
    /// Whole control periods of delay, ≥ 0.
    pub delay_periods: usize,
    /// Per joint (rad/s or m/s), `+∞` for none.
    pub max_joint_velocity: Vec<f64>,
    /// Standard deviation of the position noise (rad or m), ≥ 0.
    pub noise_std: f64,
}

impl ArmHardware {
    /// A perfect low-level controller for `n` joints.
    pub fn perfect(n: usize) -> ArmHardware {
        ArmHardware {
            time_constant_s: 0.0,
            delay_periods: 0,
            max_joint_velocity: vec![f64::INFINITY; n],
            noise_std: 0.0,
        }
    }
}
