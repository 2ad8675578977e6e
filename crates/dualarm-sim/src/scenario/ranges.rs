//! The documented range of every numeric key of a scenario file, one constant (or function, for
//! ranges that depend on the control period) per kind of value, and [`documented`], the table
//! `docs/scenarios.md` prints (a test compares the two).
//!
//! Together they bound every run: a duration of at most 10⁶ s at a period of at least 1 µs is at
//! most 10¹² steps, and the step limit ([`DEFAULT_MAX_STEPS`], raised with `--max-steps`) is
//! checked before the first one; gains of at most 1/Δt keep the discrete loops of eq. (8) and
//! (13)-(14) from overshooting (`K·Δt ≤ 1`); lengths, speeds and joint positions of at most 10³
//! (SI) keep every product finite. Beyond these, the simulator stops a run whose joint positions
//! or commands leave ±[`DIVERGENCE_BOUND`] ([`crate::sim::SimError::Diverged`]).

pub use dualarm::range::{ValueRange, ANGLE_RAD, JOINT_POSITION, LENGTH_M, MAX_JOINTS};

/// `duration_s`, the simulated time: `(0, 10⁶] s` (11.6 days).
pub const DURATION_S: ValueRange = ValueRange::above(0.0, 1e6, "s");

/// `period_s`, the control period: `[1 µs, 1 s]`.
pub const PERIOD_S: ValueRange = ValueRange::closed(1e-6, 1.0, "s");

/// Velocities of trajectory segments (`velocity`, per component): `|v| ≤ 1000 m/s`.
pub const SPEED_M_S: ValueRange = ValueRange::symmetric(1e3, "m/s");

/// Speed bounds (`max_joint_speed`, `max_joint_velocity`, `max_velocity`): `(0, 1000]` rad/s or
/// m/s, the range of the models' speed limits too.
pub const MAX_SPEED: ValueRange = dualarm::range::JOINT_VELOCITY;

/// Acceleration bounds (`max_acceleration`): `(0, 10⁶]` rad/s² or m/s².
pub const MAX_ACCELERATION: ValueRange = ValueRange::above(0.0, 1e6, "rad/s² or m/s²");

/// `radius_m` of a circle: `(0, 1000] m`.
pub const RADIUS_M: ValueRange = ValueRange::above(0.0, 1e3, "m");

/// `turns` of a circle: `(0, 10⁶]`.
pub const TURNS: ValueRange = ValueRange::above(0.0, 1e6, "");

/// `time_constant_s` of the hardware lag: `[0, 1000] s`.
pub const TIME_CONSTANT_S: ValueRange = ValueRange::closed(0.0, 1e3, "s");

/// `noise_std` of the joint sensors: `[0, 1]` rad or m.
pub const NOISE_STD: ValueRange = ValueRange::closed(0.0, 1.0, "rad or m");

/// `relative_tolerance` of the exact inverse: `[10⁻¹⁵, 1]`.
pub const RELATIVE_TOLERANCE: ValueRange = ValueRange::closed(1e-15, 1.0, "");

/// `threshold` ε of the damped inverse, a singular value: `[10⁻⁹, 10]`.
pub const DAMPING_THRESHOLD: ValueRange = ValueRange::closed(1e-9, 10.0, "");

/// `max_damping` λ_max of the damped inverse: `[0, 10]`.
pub const MAX_DAMPING: ValueRange = ValueRange::closed(0.0, 10.0, "");

/// `delay_periods` of the hardware model: `0..=10000` whole periods.
pub const DELAY_PERIODS: (i64, i64) = (0, 10_000);

/// `controller.max_scale_rise_per_s` of hard bounds: `(0, 10⁶]` per second.
pub const SCALE_RISE_PER_S: ValueRange = ValueRange::above(0.0, 1e6, "1/s");

/// `controller.latency_periods` of hard bounds: `0..=100` whole periods
/// ([`dualarm::controller::JointBounds::MAX_LATENCY_PERIODS`]).
pub const LATENCY_PERIODS: (i64, i64) = (
    0,
    dualarm::controller::JointBounds::MAX_LATENCY_PERIODS as i64,
);

/// `log.every_steps`: `1..=10⁹`.
pub const EVERY_STEPS: (i64, i64) = (1, 1_000_000_000);

/// Runs above this many control periods are refused unless asked for (`--max-steps`, or
/// [`crate::scenario::LoadOptions::max_steps`]): 10⁶ steps, 1000 s at 1 kHz, a few seconds of
/// computing and up to a gigabyte of log.
pub const DEFAULT_MAX_STEPS: usize = 1_000_000;

/// A run stops with an error when a true joint position (rad or m) or a commanded joint velocity
/// (rad/s or m/s) leaves `±10⁶`, or is not finite: it has diverged, and nothing it would still
/// compute means anything.
pub const DIVERGENCE_BOUND: f64 = 1e6;

/// `robot.gravity_m_s2` (physics): `[0, 100] m/s²`.
pub const GRAVITY_M_S2: ValueRange = ValueRange::closed(0.0, 100.0, "m/s²");

/// `robot.object.mass_kg` (physics): `(0, 1000] kg`.
pub const MASS_KG: ValueRange = ValueRange::above(0.0, 1e3, "kg");

/// `robot.object.radius_m` (physics): `(0, 10] m`.
pub const OBJECT_RADIUS_M: ValueRange = ValueRange::above(0.0, 10.0, "m");

/// Damping ratios of the physics model (`robot.weld.damping_ratio`, `robot.X.servo_damping_ratio`):
/// `(0, 100]`.
pub const DAMPING_RATIO: ValueRange = ValueRange::above(0.0, 100.0, "");

/// `robot.physics_period_s`: `[1e-6, period_s] s` (it must also divide the control period).
pub fn physics_period(period_s: f64) -> ValueRange {
    ValueRange::closed(1e-6, period_s, "s")
}

/// `robot.weld.time_constant_s`: `[2·physics_period_s, 10] s` (MuJoCo's soft constraints need at
/// least two physics steps).
pub fn weld_time_constant(physics_period_s: f64) -> ValueRange {
    ValueRange::closed(2.0 * physics_period_s, 10.0, "s")
}

/// `robot.X.servo_frequency_rad_s`: `(0, 0.5/physics_period_s] rad/s` (the explicit stiffness of the
/// servo is stable for `ω_n·h` well below 2).
pub fn servo_frequency(physics_period_s: f64) -> ValueRange {
    ValueRange::above(0.0, 0.5 / physics_period_s, "rad/s")
}

/// Gains (`relative.gain`, `task.gain`, `joint_limits[].gain`): `[0, 1/period_s]` 1/s. With
/// `K·Δt > 1` the discrete correction `K·e·Δt` of one period overshoots the error it corrects.
pub fn gain(period_s: f64) -> ValueRange {
    ValueRange::closed(0.0, 1.0 / period_s, "1/s")
}

/// Durations of trajectory segments (a line's or a hold's `duration_s`, a circle's `period_s`):
/// `[period_s, 10⁶] s`. A segment shorter than one control period would never be followed, and
/// its velocity (distance over duration) is unbounded.
pub fn segment_duration(period_s: f64) -> ValueRange {
    ValueRange::closed(period_s, 1e6, "s")
}

/// The table of `docs/scenarios.md`: every numeric key (`X` stands for an arm's name, `a` or `b` in
/// the keys marked (mujoco); `[]` for any entry of a list) and its range, as printed there.
pub fn documented() -> Vec<(&'static str, String)> {
    let whole = |(min, max): (i64, i64)| format!("whole number in {min}..={max}");
    vec![
        ("duration_s", DURATION_S.to_string()),
        ("period_s", PERIOD_S.to_string()),
        (
            "duration_s / period_s",
            format!(
                "a whole number of steps (to 1e-14 relative), at most {DEFAULT_MAX_STEPS} \
                 unless `--max-steps` allows more"
            ),
        ),
        (
            "arms.X.base.xyz, arms.X.initial_tool.xyz, relative.pose.xyz",
            LENGTH_M.to_string(),
        ),
        (
            "arms.X.base.rpy, arms.X.initial_tool.rpy, relative.pose.rpy",
            ANGLE_RAD.to_string(),
        ),
        (
            "arms.X.initial_joints[], arms.X.ik_seed[]",
            format!("{JOINT_POSITION}, one per joint"),
        ),
        (
            "arms.X.joint_limits[].joint",
            "whole number in 1..=n (the model's joints)".into(),
        ),
        (
            "arms.X.joint_limits[].lower, .upper",
            format!("{JOINT_POSITION}, lower < upper"),
        ),
        (
            "arms.X.joint_limits[].band",
            "(0, (upper − lower)/2)".into(),
        ),
        (
            "arms.X.joint_limits[].lower_threshold, .upper_threshold",
            "lower < lower_threshold < upper_threshold < upper".into(),
        ),
        (
            "arms.X.joint_limits[].gain, relative.gain, task.gain, tasks[].gain",
            "[0, 1/period_s] 1/s".into(),
        ),
        ("arms.X.joint_limits[].max_velocity", MAX_SPEED.to_string()),
        (
            "arms.X.joint_limits[].max_acceleration, arms.X.max_joint_acceleration",
            MAX_ACCELERATION.to_string(),
        ),
        (
            "arms.X.relative_pose.xyz, tasks[].pose.xyz",
            LENGTH_M.to_string(),
        ),
        (
            "arms.X.relative_pose.rpy, tasks[].pose.rpy",
            ANGLE_RAD.to_string(),
        ),
        (
            "tasks[].level",
            "whole number from 3; over all tasks, in any order, no level skipped".into(),
        ),
        (
            "tasks[].joints[]",
            "whole number in 1..=n (the arm's joints), each once".into(),
        ),
        (
            "tasks[].positions[]",
            format!("{JOINT_POSITION}, one per joint"),
        ),
        ("task.segments[].velocity", SPEED_M_S.to_string()),
        (
            "task.segments[].to, task.segments[].centre",
            LENGTH_M.to_string(),
        ),
        (
            "task.segments[].duration_s, task.segments[].period_s",
            "[period_s, 1e6] s".into(),
        ),
        ("task.segments[].radius_m", RADIUS_M.to_string()),
        (
            "task.segments[].normal, task.segments[].centre_direction",
            "any non-zero finite vector (only its direction is used)".into(),
        ),
        ("task.segments[].turns", TURNS.to_string()),
        (
            "the end of every segment",
            format!("{LENGTH_M} in each coordinate"),
        ),
        (
            "controller.inverse.relative_tolerance",
            RELATIVE_TOLERANCE.to_string(),
        ),
        (
            "controller.inverse.threshold",
            DAMPING_THRESHOLD.to_string(),
        ),
        ("controller.inverse.max_damping", MAX_DAMPING.to_string()),
        ("controller.max_joint_speed", MAX_SPEED.to_string()),
        ("controller.latency_periods", whole(LATENCY_PERIODS)),
        (
            "controller.max_scale_rise_per_s",
            SCALE_RISE_PER_S.to_string(),
        ),
        (
            "robot.seed",
            "whole number in 0..=9223372036854775807".into(),
        ),
        ("robot.X.time_constant_s", TIME_CONSTANT_S.to_string()),
        ("robot.X.delay_periods", whole(DELAY_PERIODS)),
        ("robot.X.max_joint_velocity", MAX_SPEED.to_string()),
        ("robot.X.noise_std", NOISE_STD.to_string()),
        (
            "robot.physics_period_s (mujoco)",
            "[1e-6, period_s] s, dividing period_s".into(),
        ),
        ("robot.gravity_m_s2 (mujoco)", GRAVITY_M_S2.to_string()),
        ("robot.object.mass_kg (mujoco)", MASS_KG.to_string()),
        (
            "robot.object.radius_m (mujoco)",
            OBJECT_RADIUS_M.to_string(),
        ),
        (
            "robot.weld.time_constant_s (mujoco)",
            "[2·physics_period_s, 10] s".into(),
        ),
        (
            "robot.weld.damping_ratio, robot.X.servo_damping_ratio (mujoco)",
            DAMPING_RATIO.to_string(),
        ),
        (
            "robot.X.servo_frequency_rad_s (mujoco)",
            "(0, 0.5/physics_period_s] rad/s".into(),
        ),
        ("log.every_steps", whole(EVERY_STEPS)),
        (
            "expect[].min, .max, .min_rad, .max_rad, .min_ratio, .max_ratio",
            "any finite number, min ≤ max".into(),
        ),
        (
            "expect[].joint",
            "whole number: a limited joint of the arm".into(),
        ),
    ]
}
