//! Hard joint bounds: position, speed and acceleration limits that no command crosses, turned each
//! control period into a box of admissible joint velocities (docs/controller.md, "Hard joint
//! bounds").
//!
//! For joint i with position bounds `[q_min, q_max]`, speed bound `v` (the smaller of its
//! `max_velocity`, which [`JointBounds::from_rig`] takes from the model's speed limit and the
//! given bound, and the stack's `max_joint_speed`), acceleration bound `a` (optional) and the
//! previous command `q̇⁻`, over the control period Δt:
//!
//! * the command's own limits: `−v ≤ q̇ ≤ v` and `q̇⁻ − a·Δt ≤ q̇ ≤ q̇⁻ + a·Δt`;
//! * the position bounds, so that the next position `q + q̇·Δt` stays inside:
//!   `(q_min − q)/Δt ≤ q̇ ≤ (q_max − q)/Δt` (rounded inwards, so that `q + q̇·Δt` computed in floating
//!   point stays inside too);
//! * with an acceleration bound, the braking bound: a joint must still be able to stop before the
//!   bound, slowing by `a·Δt` per period. The largest speed from which the distance covered while
//!   braking, `Δt·Σ_k max(q̇ − k·a·Δt, 0)`, stays within the distance r left is
//!   `q̇_brake(r) = r/(Δt·(m + 1)) + a·Δt·m/2` with `m` the largest integer such that
//!   `a·Δt²·m(m + 1)/2 ≤ r`. (Flacco et al. use the continuous `√(2·a·r)`, which a sampled joint can
//!   overshoot.) A command that respects it leaves a non-empty box at the next period: braking by
//!   `a·Δt` is always admissible.
//!
//! **Latency.** A robot that starts to move by a command `d` periods after it was sent
//! ([`JointBounds::latency_periods`]; `d = 0` for the ideal plant) is still executing the `d`
//! commands sent before it. The position part then keeps the position where this command starts
//! to act inside, `q̂ = q + Δt·(q̇₋₁ + … + q̇₋d)` from the commands sent, instead of the position `q`
//! measured. Without it, the position bound `(q_max − q)/Δt` acts on a delayed joint as a dead-beat
//! controller with a loop gain of one: the joint overshoots its bound and oscillates about it. A
//! first-order servo lag of time constant τ adds about τ/Δt periods to `d`.
//!
//! A joint outside its position bounds (at the start, or pushed out by the robot) is brought back:
//! its bound on the way back is `min((q_min − q)/Δt, v)`, so it returns at no more than its speed
//! bound. When the position part and the command's own limits do not meet (a joint too fast to stop
//! in time, or a joint outside that the acceleration bound keeps from returning at once), the
//! command's own limits win and the box shrinks to their point nearest to the position part; the
//! step reports it ([`crate::controller::BoundsStatus::feasible`]).

use crate::kinematics::Rig;

/// The hard bounds of one joint (in the joint's variable: rad or m, and per second).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointBound {
    /// `q_min`; `-∞` for none.
    pub lower: f64,
    /// `q_max`; `+∞` for none.
    pub upper: f64,
    /// `v`: the largest speed |q̇| (rad/s or m/s), finite and > 0.
    pub max_velocity: f64,
    /// `a`: the largest change of the command per second, |q̈| (rad/s² or m/s²); `+∞` for none.
    pub max_acceleration: f64,
}

impl JointBound {
    /// Position bounds `[lower, upper]` and a speed bound, no acceleration bound.
    pub fn new(lower: f64, upper: f64, max_velocity: f64) -> JointBound {
        JointBound {
            lower,
            upper,
            max_velocity,
            max_acceleration: f64::INFINITY,
        }
    }

    /// The same bounds with an acceleration bound (rad/s² or m/s²).
    pub fn with_acceleration(mut self, max_acceleration: f64) -> JointBound {
        self.max_acceleration = max_acceleration;
        self
    }

    /// Checks `lower ≤ upper` (not NaN; infinite for none; `lower == upper` locks the joint: its
    /// box is `[0, 0]` at that position), `max_velocity` finite and > 0, `max_acceleration` > 0
    /// (infinite for none); the error names the field.
    pub fn validate(&self) -> Result<(), BoundError> {
        if self.lower.is_nan() || self.lower == f64::INFINITY {
            return Err(BoundError {
                field: BoundField::Lower,
                value: self.lower,
                expected: "a number or -inf",
            });
        }
        if self.upper.is_nan() || self.upper == f64::NEG_INFINITY {
            return Err(BoundError {
                field: BoundField::Upper,
                value: self.upper,
                expected: "a number or +inf",
            });
        }
        if self.upper < self.lower {
            return Err(BoundError {
                field: BoundField::Upper,
                value: self.upper,
                expected: "at least lower",
            });
        }
        if !(self.max_velocity.is_finite() && self.max_velocity > 0.0) {
            return Err(BoundError {
                field: BoundField::MaxVelocity,
                value: self.max_velocity,
                expected: "finite and > 0",
            });
        }
        if self.max_acceleration.is_nan() || self.max_acceleration <= 0.0 {
            return Err(BoundError {
                field: BoundField::MaxAcceleration,
                value: self.max_acceleration,
                expected: "> 0 (inf for none)",
            });
        }
        Ok(())
    }
}

/// A field of [`JointBound`], as named in files.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundField {
    /// `lower`.
    Lower,
    /// `upper`.
    Upper,
    /// `max_velocity`.
    MaxVelocity,
    /// `max_acceleration`.
    MaxAcceleration,
}

impl BoundField {
    /// The name in files.
    pub fn name(self) -> &'static str {
        match self {
            BoundField::Lower => "lower",
            BoundField::Upper => "upper",
            BoundField::MaxVelocity => "max_velocity",
            BoundField::MaxAcceleration => "max_acceleration",
        }
    }
}

/// A [`JointBound`] value out of its range.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("{} must be {expected}, got {value}", field.name())]
pub struct BoundError {
    /// Which field.
    pub field: BoundField,
    /// The value given.
    pub value: f64,
    /// The valid range, in words.
    pub expected: &'static str,
}

/// [`JointBounds`] that do not fit a rig or break a range; each variant names what is wrong.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BoundsError {
    /// A period that is not finite and positive.
    #[error("period_s must be finite and > 0, got {0}")]
    Period(f64),
    /// A latency above [`JointBounds::MAX_LATENCY_PERIODS`].
    #[error("latency_periods must be at most {max}, got {0}", max = JointBounds::MAX_LATENCY_PERIODS)]
    Latency(usize),
    /// A rise limit of the levels' scales that is not > 0 (+∞: none).
    #[error("max_scale_rise_per_s must be > 0 (+inf: no limit), got {0}")]
    ScaleRise(f64),
    /// Not one entry per joint.
    #[error("one entry per joint of the rig ({expected}), got {got}")]
    Count {
        /// The rig's joints.
        expected: usize,
        /// Entries given.
        got: usize,
    },
    /// A joint's bound out of range.
    #[error("stacked joint {index} (from 0): {error}")]
    Joint {
        /// The stacked joint index.
        index: usize,
        /// What is wrong, naming the field.
        error: BoundError,
    },
}

/// The hard bounds of every joint of a rig and the control period they are enforced over.
#[derive(Clone, Debug, PartialEq)]
pub struct JointBounds {
    /// Δt: the control period (s), finite and > 0. The box keeps `q + q̇·Δt` inside the position
    /// bounds, so it must be the period at which commands are sent.
    pub period_s: f64,
    /// One entry per joint of the rig, stacked.
    pub joints: Vec<JointBound>,
    /// d: the control periods between sending a command and the joints moving by it (0: at once;
    /// at most [`JointBounds::MAX_LATENCY_PERIODS`]). With d > 0 the position bounds are kept at
    /// the position where the command starts to act, predicted from the d commands sent before it
    /// (module docs).
    pub latency_periods: usize,
    /// r: how fast a level's scale may rise, per second (> 0; `f64::INFINITY`, the default: at
    /// once). Each period a level takes the largest scale that fits in the box and is at most
    /// `s_prev + r·Δt`, `s_prev` its scale in the last good step (1 before the first; a failed
    /// step, and [`crate::controller::Controller::set_previous_command`], leave it); a scale may
    /// fall at once. A level that was scaled down (its joints held at their bounds) comes back
    /// to its full velocity over at least `(1 − s)/r` seconds instead of in one period, taking up
    /// the task error it gathered at the gain of its feedback in one step (docs/controller.md,
    /// "Coming back from a scaling").
    pub max_scale_rise_per_s: f64,
}

impl JointBounds {
    /// The largest [`JointBounds::latency_periods`] accepted (a second at 100 Hz).
    pub const MAX_LATENCY_PERIODS: usize = 100;

    /// The bounds of the rig's models: each joint's range (unbounded for a continuous joint), its
    /// speed bound `min(v_model, max_velocity)` with `v_model` the model's speed limit
    /// ([`crate::model::Joint::max_velocity`], `+∞` where the model gives none), no acceleration
    /// bound, no latency. Narrow them by editing `joints`. A NaN `max_velocity` gives NaN speed
    /// bounds, which [`crate::controller::Controller::new`] refuses.
    pub fn from_rig(rig: &Rig, period_s: f64, max_velocity: f64) -> JointBounds {
        JointBounds {
            period_s,
            latency_periods: 0,
            max_scale_rise_per_s: f64::INFINITY,
            joints: rig
                .arms()
                .iter()
                .flat_map(|arm| arm.model.joints())
                .map(|joint| {
                    // A NaN bound stays NaN (`f64::min` would drop it), for validation to refuse.
                    let speed = match joint.max_velocity {
                        Some(v) if !max_velocity.is_nan() => v.min(max_velocity),
                        _ => max_velocity,
                    };
                    JointBound::new(joint.range.lower, joint.range.upper, speed)
                })
                .collect(),
        }
    }

    /// The same bounds for a robot that moves by a command `periods` periods after it is sent.
    pub fn with_latency(mut self, periods: usize) -> JointBounds {
        self.latency_periods = periods;
        self
    }

    /// The same bounds with a limit on how fast a level's scale rises
    /// ([`JointBounds::max_scale_rise_per_s`], per second).
    pub fn with_max_scale_rise(mut self, per_s: f64) -> JointBounds {
        self.max_scale_rise_per_s = per_s;
        self
    }

    /// Checks the period, the latency, the scale's rise limit and every joint against a rig of
    /// `dof` joints.
    pub fn validate(&self, dof: usize) -> Result<(), BoundsError> {
        if !(self.period_s.is_finite() && self.period_s > 0.0) {
            return Err(BoundsError::Period(self.period_s));
        }
        if self.latency_periods > JointBounds::MAX_LATENCY_PERIODS {
            return Err(BoundsError::Latency(self.latency_periods));
        }
        if self.max_scale_rise_per_s.is_nan() || self.max_scale_rise_per_s <= 0.0 {
            return Err(BoundsError::ScaleRise(self.max_scale_rise_per_s));
        }
        if self.joints.len() != dof {
            return Err(BoundsError::Count {
                expected: dof,
                got: self.joints.len(),
            });
        }
        for (index, joint) in self.joints.iter().enumerate() {
            joint
                .validate()
                .map_err(|error| BoundsError::Joint { index, error })?;
        }
        Ok(())
    }

    /// The box of admissible joint velocities at positions `q` after the command `previous` (module
    /// docs), written into `lower` and `upper` (all slices one entry per joint); `max_speed` caps
    /// every joint's speed bound. Never allocates. The bounds must be valid and the lengths match
    /// (otherwise the box is `[0, 0]` for every joint it cannot compute).
    pub fn velocity_box(
        &self,
        q: &[f64],
        previous: &[f64],
        max_speed: f64,
        lower: &mut [f64],
        upper: &mut [f64],
    ) -> BoxReport {
        let mut report = BoxReport::default();
        let dt = self.period_s;
        for (i, (lo, hi)) in lower.iter_mut().zip(upper.iter_mut()).enumerate() {
            let (Some(bound), Some(&qi), Some(&prev)) =
                (self.joints.get(i), q.get(i), previous.get(i))
            else {
                *lo = 0.0;
                *hi = 0.0;
                continue;
            };
            let joint = joint_box(bound, dt, bound.max_velocity.min(max_speed), qi, prev);
            *lo = joint.lower;
            *hi = joint.upper;
            report.infeasible += !joint.feasible as usize;
            report.outside += joint.outside as usize;
        }
        report
    }
}

/// What [`JointBounds::velocity_box`] found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct BoxReport {
    /// Joints whose box was empty: the position part and the command's own limits did not meet
    /// (the box is then the point of the command's own limits nearest to the position part), or
    /// the own limits themselves did not (a previous command beyond the speed bound by more than
    /// `a·Δt`: the box is the speed bound on its side).
    pub infeasible: usize,
    /// Joints outside their position bounds.
    pub outside: usize,
}

/// The box of one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct JointBox {
    pub lower: f64,
    pub upper: f64,
    pub feasible: bool,
    pub outside: bool,
}

pub(crate) fn joint_box(
    bound: &JointBound,
    dt: f64,
    speed: f64,
    q: f64,
    previous: f64,
) -> JointBox {
    let step = bound.max_acceleration * dt; // a·Δt, +∞ without an acceleration bound
                                            // The command's own limits: speed and acceleration.
    let (mut own_lower, mut own_upper) = (-speed, speed);
    let mut own_empty = false;
    if step.is_finite() {
        own_lower = own_lower.max(previous - step);
        own_upper = own_upper.min(previous + step);
        if own_lower > own_upper {
            // A previous command beyond the speed bound by more than a·Δt (set from outside):
            // the speed bound wins, and the box is empty (the command breaks the acceleration
            // bound).
            let edge = if previous > 0.0 { speed } else { -speed };
            own_lower = edge;
            own_upper = edge;
            own_empty = true;
        }
    }
    // The position part (with braking under an acceleration bound).
    let outside = q < bound.lower || q > bound.upper;
    let mut position_lower = f64::NEG_INFINITY;
    let mut position_upper = f64::INFINITY;
    if bound.lower.is_finite() {
        if q >= bound.lower {
            let mut v = (bound.lower - q) / dt;
            // Rounded inwards: q + v·Δt ≥ q_min in floating point.
            while q + v * dt < bound.lower {
                v = next_up(v);
            }
            if step.is_finite() {
                v = v.max(-braking_speed(q - bound.lower, step, dt));
            }
            position_lower = v;
        } else {
            position_lower = ((bound.lower - q) / dt).min(speed);
        }
    }
    if bound.upper.is_finite() {
        if q <= bound.upper {
            let mut v = (bound.upper - q) / dt;
            while q + v * dt > bound.upper {
                v = next_down(v);
            }
            if step.is_finite() {
                v = v.min(braking_speed(bound.upper - q, step, dt));
            }
            position_upper = v;
        } else {
            position_upper = ((bound.upper - q) / dt).max(-speed);
        }
    }
    let lower = own_lower.max(position_lower);
    let upper = own_upper.min(position_upper);
    if lower <= upper {
        JointBox {
            lower,
            upper,
            feasible: !own_empty,
            outside,
        }
    } else {
        // The command's own limits win: their point nearest to the position part.
        let v = if position_lower > own_upper {
            own_upper
        } else {
            own_lower
        };
        JointBox {
            lower: v,
            upper: v,
            feasible: false,
            outside,
        }
    }
}

/// The largest speed `v ≥ 0` from which a joint slowing by `step = a·Δt` each period of `dt` covers
/// at most `distance` before it stops: `Δt·Σ_{k ≥ 0} max(v − k·step, 0) ≤ distance`.
pub fn braking_speed(distance: f64, step: f64, dt: f64) -> f64 {
    if distance.is_nan() || distance <= 0.0 {
        return 0.0;
    }
    // m(m + 1)/2 ≤ x, x the distance in units of step·Δt.
    let x = distance / (step * dt);
    if !x.is_finite() {
        return f64::INFINITY;
    }
    let mut m = ((-1.0 + (1.0 + 8.0 * x).sqrt()) / 2.0).floor().max(0.0);
    if m * (m + 1.0) / 2.0 > x {
        m -= 1.0;
    }
    if (m + 1.0) * (m + 2.0) / 2.0 <= x {
        m += 1.0;
    }
    // A hair inside, so that the next period's box stays non-empty under rounding.
    (distance / (dt * (m + 1.0)) + step * m / 2.0) * (1.0 - 1e-9)
}

fn next_up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        return x;
    }
    if x == 0.0 {
        return f64::from_bits(1);
    }
    let bits = x.to_bits();
    f64::from_bits(if x > 0.0 { bits + 1 } else { bits - 1 })
}

fn next_down(x: f64) -> f64 {
    -next_up(-x)
}

/// The bounds of a running controller: the box of the current period, the previous command and,
/// with a latency, the commands still on their way to the joints.
#[derive(Clone, Debug)]
pub(crate) struct BoundState {
    pub bounds: JointBounds,
    pub max_speed: f64,
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    pub previous: Vec<f64>,
    /// The last `latency_periods` commands sent (rows of n, a ring; `next` is the oldest row).
    sent: Vec<f64>,
    next: usize,
    /// The predicted positions `q̂` (with a latency).
    ahead: Vec<f64>,
    /// Per level: its scale in the last step (1 at the start), and the limit on its scale in
    /// this one ([`JointBounds::max_scale_rise_per_s`]).
    scales: Vec<f64>,
    scale_limits: Vec<f64>,
}

/// One joint's braking command after `previous` (see [`BoundState::brake`]).
fn braked(previous: f64, bound: &JointBound, dt: f64, max_speed: f64) -> f64 {
    let step = bound.max_acceleration * dt;
    let speed = bound.max_velocity.min(max_speed);
    if step.is_finite() {
        (previous - previous.clamp(-step, step)).clamp(-speed, speed)
    } else {
        0.0
    }
}

impl BoundState {
    /// Buffers for bounds over a stack of `levels` levels.
    pub fn new(bounds: &JointBounds, max_speed: f64, levels: usize) -> BoundState {
        let n = bounds.joints.len();
        BoundState {
            bounds: bounds.clone(),
            max_speed,
            lower: vec![0.0; n],
            upper: vec![0.0; n],
            previous: vec![0.0; n],
            sent: vec![0.0; n * bounds.latency_periods],
            next: 0,
            ahead: vec![0.0; n],
            scales: vec![1.0; levels],
            scale_limits: vec![1.0; levels],
        }
    }

    /// This step's limit on each level's scale, `min(1, s_prev + r·Δt)` (all 1 without a rise
    /// limit), for [`BoundState::scale_limits`].
    pub fn limit_scales(&mut self) {
        let rise = self.bounds.max_scale_rise_per_s * self.bounds.period_s;
        for (limit, previous) in self.scale_limits.iter_mut().zip(&self.scales) {
            *limit = if rise.is_finite() {
                (previous + rise).min(1.0)
            } else {
                1.0
            };
        }
    }

    /// The limits of the last [`BoundState::limit_scales`], one per level.
    pub fn scale_limits(&self) -> &[f64] {
        &self.scale_limits
    }

    /// Records each level's scale in the step just taken (a good one: a failed step leaves the
    /// last good scales): the next step's limits start from them.
    pub fn record_scales(&mut self, scales: impl Iterator<Item = f64>) {
        for (kept, scale) in self.scales.iter_mut().zip(scales) {
            *kept = scale;
        }
    }

    /// The box at the measured positions `q` (with a latency: at the predicted `q̂`; the joints
    /// reported outside are those whose measured position is).
    pub fn update(&mut self, q: &[f64]) -> BoxReport {
        let d = self.bounds.latency_periods;
        if d == 0 || q.len() != self.ahead.len() {
            return self.bounds.velocity_box(
                q,
                &self.previous,
                self.max_speed,
                &mut self.lower,
                &mut self.upper,
            );
        }
        let n = self.ahead.len();
        let dt = self.bounds.period_s;
        // q̂ = q + Δt·Σ of the commands in flight, oldest first.
        self.ahead.copy_from_slice(q);
        for k in 0..d {
            let row = (self.next + k) % d;
            for (a, v) in self
                .ahead
                .iter_mut()
                .zip(&self.sent[row * n..(row + 1) * n])
            {
                *a += v * dt;
            }
        }
        let mut report = self.bounds.velocity_box(
            &self.ahead,
            &self.previous,
            self.max_speed,
            &mut self.lower,
            &mut self.upper,
        );
        report.outside = q
            .iter()
            .zip(&self.bounds.joints)
            .filter(|(q, b)| **q < b.lower || **q > b.upper)
            .count();
        report
    }

    /// Records the command sent this period (a failed step's braking command, [`BoundState::brake`];
    /// a `command` of the wrong length, which a step could not write, counts as the braking
    /// command, so that the next step's acceleration bound starts from it rather than from rest):
    /// the acceleration bound's previous command and, with a latency, the newest command in
    /// flight.
    pub fn record(&mut self, command: &[f64]) {
        if command.len() == self.previous.len() {
            self.previous.copy_from_slice(command);
        } else {
            let dt = self.bounds.period_s;
            for (previous, bound) in self.previous.iter_mut().zip(&self.bounds.joints) {
                *previous = braked(*previous, bound, dt, self.max_speed);
            }
        }
        let d = self.bounds.latency_periods;
        if d > 0 {
            let n = self.previous.len();
            let row = self.next;
            self.sent[row * n..(row + 1) * n].copy_from_slice(&self.previous);
            self.next = (row + 1) % d;
        }
    }

    /// The command of a failed step, into `out` (one entry per joint): each joint's previous
    /// command moved towards zero by `a·Δt` (the hardest braking its acceleration bound allows;
    /// zero without one), within its speed bound. A joint whose previous command came from a
    /// feasible box stops this way before its position bounds (the braking bound); after an
    /// infeasible step, or a previous command set from outside, it may not.
    pub fn brake(&self, out: &mut [f64]) {
        let dt = self.bounds.period_s;
        for ((o, &previous), bound) in out.iter_mut().zip(&self.previous).zip(&self.bounds.joints) {
            *o = braked(previous, bound, dt, self.max_speed);
        }
    }

    /// Takes `qdot` as the command the rig is executing: the previous command, and every command
    /// in flight.
    pub fn assume_executing(&mut self, qdot: &[f64]) {
        self.previous.copy_from_slice(qdot);
        let n = self.previous.len();
        for row in self.sent.chunks_exact_mut(n.max(1)) {
            row.copy_from_slice(qdot);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each joint's speed bound is the smaller of its model's speed limit and the given one; a
    /// joint whose model gives none has the given one.
    #[test]
    fn from_rig_takes_the_smaller_of_the_model_speed_limit_and_the_given_bound() {
        use crate::kinematics::Arm;
        use crate::model::samples;
        use crate::spatial::Pose;
        let arm = |model| Arm {
            model,
            world_from_base: Pose::identity(),
        };
        let rig = Rig::new(vec![
            ("a".into(), arm(samples::jaco2_j2n6s300())),
            ("b".into(), arm(samples::lwr4plus())),
            ("c".into(), arm(samples::planar3r())),
        ])
        .unwrap();
        let deg = |d: f64| d * std::f64::consts::PI / 180.0;
        let models: Vec<f64> = [36.0, 36.0, 36.0, 48.0, 48.0, 48.0]
            .iter()
            .chain(&[110.0, 110.0, 128.0, 128.0, 204.0, 184.0, 184.0])
            .map(|&d| deg(d))
            .chain([f64::INFINITY; 3])
            .collect();
        for given in [0.7, 2.0, 10.0] {
            let bounds = JointBounds::from_rig(&rig, 0.01, given);
            bounds.validate(rig.dof()).unwrap();
            for (i, (b, m)) in bounds.joints.iter().zip(&models).enumerate() {
                assert!(
                    (b.max_velocity - m.min(given)).abs() < 1e-15,
                    "joint {i}, given {given}: {}",
                    b.max_velocity
                );
            }
            // The ranges are still the models'.
            assert_eq!(bounds.joints[2].lower, 0.33161255787892263);
            assert!(bounds.joints[15].lower.is_infinite());
        }
        // 0.7 rad/s lies between the JACO2's 36 and 48 °/s: the wrist keeps 0.7.
        let b = JointBounds::from_rig(&rig, 0.01, 0.7);
        assert_eq!(b.joints[0].max_velocity, 0.6283185307179586);
        assert_eq!(b.joints[3].max_velocity, 0.7);
    }

    /// The braking speed against the sum it bounds, by brute force.
    #[test]
    fn braking_speed_is_the_largest_that_stops_in_time() {
        let covered = |v: f64, step: f64, dt: f64| {
            let mut d = 0.0;
            let mut k = 0.0;
            while v - k * step > 0.0 {
                d += dt * (v - k * step);
                k += 1.0;
            }
            d
        };
        for (distance, step, dt) in [
            (0.3, 0.01, 0.001),
            (1e-5, 0.02, 0.01),
            (0.05, 0.05, 0.01),
            (2.0, 0.001, 0.001),
            (0.0123, 0.3, 0.02),
        ] {
            let v = braking_speed(distance, step, dt);
            assert!(
                covered(v, step, dt) <= distance * (1.0 + 1e-12),
                "{distance}"
            );
            assert!(
                covered(v * (1.0 + 1e-9) + 1e-12, step, dt) > distance,
                "{distance}"
            );
        }
        assert_eq!(braking_speed(0.0, 0.1, 0.01), 0.0);
        assert_eq!(braking_speed(-1.0, 0.1, 0.01), 0.0);
    }

    #[test]
    fn the_box_keeps_the_next_position_inside_and_brings_a_joint_back() {
        let bound = JointBound::new(-1.0, 1.0, 2.0);
        let dt = 0.01;
        // Inside, far: the speed bound.
        let b = joint_box(&bound, dt, 2.0, 0.0, 0.0);
        assert_eq!((b.lower, b.upper), (-2.0, 2.0));
        // Near the upper bound: the next position lands on it at most.
        let b = joint_box(&bound, dt, 2.0, 0.999, 0.0);
        assert!(0.999 + b.upper * dt <= 1.0 && b.upper > 0.099);
        // Outside: back at the speed bound at most, and not at all away.
        let b = joint_box(&bound, dt, 2.0, 1.5, 0.0);
        assert!(b.outside && b.feasible);
        assert_eq!(b.upper, -2.0);
        assert_eq!(b.lower, -2.0);
        let b = joint_box(&bound, dt, 2.0, 1.005, 0.0);
        assert!((b.upper - (1.0 - 1.005) / dt).abs() < 1e-12);
    }

    /// With a latency of d periods the box is the one at `q + Δt·(sum of the last d commands)`;
    /// older commands and a failed step's zero count as they should, and `outside` is measured.
    #[test]
    fn with_a_latency_the_box_is_that_of_the_predicted_position() {
        let dt = 0.01;
        let bounds = JointBounds {
            period_s: dt,
            joints: vec![JointBound::new(-1.0, 1.0, 2.0); 2],
            latency_periods: 2,
            max_scale_rise_per_s: f64::INFINITY,
        };
        let mut state = BoundState::new(&bounds, 10.0, 1);
        let (mut lower, mut upper) = ([0.0; 2], [0.0; 2]);
        let commands = [[1.0, -0.5], [2.0, 0.25], [-1.5, 1.0]];
        for c in &commands {
            state.record(c);
        }
        // In flight: the last two commands sent.
        let q = [0.98, 1.004];
        let ahead = [
            q[0] + commands[1][0] * dt + commands[2][0] * dt,
            q[1] + commands[1][1] * dt + commands[2][1] * dt,
        ];
        let report = state.update(&q);
        let expected = bounds.velocity_box(&ahead, &commands[2], 10.0, &mut lower, &mut upper);
        assert_eq!(
            (state.lower.as_slice(), state.upper.as_slice()),
            (&lower[..], &upper[..])
        );
        assert_eq!(expected.outside, 1, "predicted: q_2 {} is out", ahead[1]);
        assert_eq!(report.outside, 1, "measured: q_2 {} is out", q[1]);
        // A step that could not write its command counts as braking (zero here, without an
        // acceleration bound), and as a command in flight.
        state.record(&[]);
        let ahead = [q[0] + commands[2][0] * dt, q[1] + commands[2][1] * dt];
        state.update(&q);
        bounds.velocity_box(&ahead, &[0.0; 2], 10.0, &mut lower, &mut upper);
        assert_eq!(
            (state.lower.as_slice(), state.upper.as_slice()),
            (&lower[..], &upper[..])
        );
        // Taking over a moving rig: every command in flight is the one it executes.
        state.assume_executing(&[0.5, 0.5]);
        let ahead = [q[0] + 0.5 * dt + 0.5 * dt, q[1] + 0.5 * dt + 0.5 * dt];
        state.update(&q);
        bounds.velocity_box(&ahead, &[0.5; 2], 10.0, &mut lower, &mut upper);
        assert_eq!(
            (state.lower.as_slice(), state.upper.as_slice()),
            (&lower[..], &upper[..])
        );
        // Without a latency, the measured position.
        let mut plain = BoundState::new(
            &JointBounds {
                latency_periods: 0,
                ..bounds.clone()
            },
            10.0,
            1,
        );
        plain.record(&[1.0, 1.0]);
        plain.update(&q);
        bounds.velocity_box(&q, &[1.0; 2], 10.0, &mut lower, &mut upper);
        assert_eq!(
            (plain.lower.as_slice(), plain.upper.as_slice()),
            (&lower[..], &upper[..])
        );
        // A latency above the largest is refused by name.
        let e = JointBounds {
            latency_periods: 101,
            ..bounds
        }
        .validate(2)
        .unwrap_err();
        assert_eq!(e, BoundsError::Latency(101));
        assert!(
            e.to_string()
                .contains("latency_periods must be at most 100"),
            "{e}"
        );
    }

    /// The limit on each level's scale is its last scale plus r·Δt, at most 1 (1 without a rise
    /// limit, whatever the last scales); a rise limit that is not > 0 is refused by name.
    #[test]
    fn a_scale_limit_is_the_last_scale_plus_its_rise_over_a_period() {
        let bounds = JointBounds {
            period_s: 0.01,
            joints: vec![JointBound::new(-1.0, 1.0, 2.0); 2],
            latency_periods: 0,
            max_scale_rise_per_s: 5.0,
        };
        let mut state = BoundState::new(&bounds, 10.0, 3);
        state.limit_scales();
        assert_eq!(state.scale_limits(), &[1.0, 1.0, 1.0]);
        state.record_scales([0.25, 0.0, 0.98].into_iter());
        state.limit_scales();
        assert_eq!(state.scale_limits(), &[0.25 + 0.05, 0.05, 1.0]);
        let mut free = BoundState::new(&bounds.clone().with_max_scale_rise(f64::INFINITY), 10.0, 3);
        free.record_scales([0.25, 0.0, 0.98].into_iter());
        free.limit_scales();
        assert_eq!(free.scale_limits(), &[1.0, 1.0, 1.0]);
        for r in [0.0, -1.0, f64::NAN] {
            let e = bounds
                .clone()
                .with_max_scale_rise(r)
                .validate(2)
                .unwrap_err();
            assert!(matches!(e, BoundsError::ScaleRise(_)), "{e:?}");
            assert!(
                e.to_string().contains("max_scale_rise_per_s must be > 0"),
                "{e}"
            );
        }
        assert!(bounds
            .with_max_scale_rise(f64::INFINITY)
            .validate(2)
            .is_ok());
    }

    #[test]
    fn acceleration_limits_the_change_and_an_empty_box_keeps_it() {
        let bound = JointBound::new(-1.0, 1.0, 2.0).with_acceleration(10.0);
        let dt = 0.01; // a·Δt = 0.1
        let b = joint_box(&bound, dt, 2.0, 0.0, 1.0);
        assert!((b.lower - 0.9).abs() < 1e-15 && (b.upper - 1.1).abs() < 1e-15);
        // Outside below, at rest: the acceleration bound wins, the box is its nearest point.
        let b = joint_box(&bound, dt, 2.0, -1.5, 0.0);
        assert!(!b.feasible && b.outside);
        assert_eq!((b.lower, b.upper), (0.1, 0.1));
        // Rushing at the upper bound too fast to stop: maximal braking.
        let b = joint_box(&bound, dt, 2.0, 0.99, 2.0);
        assert!(!b.feasible);
        assert_eq!((b.lower, b.upper), (1.9, 1.9));
    }
}
