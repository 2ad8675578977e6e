//! Joint-limit repulsion, eq. (13)-(15) of the paper.
//!
//! For joint i with limits `q_L = [q_Lmin, q_Lmax]` and activation thresholds
//! `q_T = [q_Tmin, q_Tmax]` (`q_Lmin < q_Tmin < q_Tmax < q_Lmax`):
//!
//! * the smooth bands `β = [q_Tmin − q_Lmin, q_Lmax − q_Tmax]`;
//! * the distances to the limits `α = [q − q_Lmin, q_Lmax − q]`;
//! * only the side of the nearer limit counts: `(α, β, q_T) = (α_min, β_min, q_Tmin)` when
//!   `α_min < α_max`, else `(α_max, β_max, q_Tmax)` (docs/paper-notes.md §8);
//! * the joint is *critical* when `α < β` on that side (it crossed that side's threshold; with
//!   unequal bands, a joint past the far side's threshold but nearer this limit is not);
//! * the repulsive velocity is `q̇⁺ = h·w(α)·(q_T − q)` (eq. 13-14), with the activation of eq. (15)
//!   evaluated on the nearer side:
//!
//!   `w(α) = 1` for `α ≤ 0`, `w(α) = ½·[1 − tanh(1/(1 − α/β) − β/α)]` for `0 < α < β`, `w = 0` for
//!   `α ≥ β`.
//!
//!   It rises monotonically from 0 at α = β to 1 at α = 0, `w(β/2) = ½`, and every derivative
//!   vanishes at both ends of the band (it is C∞). The ends are tested before the formula is
//!   evaluated, so it never divides by zero; inside the band the tanh argument is finite and tanh
//!   saturates without overflow.
//!
//! Two other activations are offered for comparison runs, never the default: the cubic smoothstep
//! `w = t²·(3 − 2t)`, `t = 1 − α/β` clamped to `[0, 1]` (C¹: its slope vanishes at both ends of the
//! band; the activation of the C++/Eigen step we time ourselves against, docs/controller.md), and
//! the binary activation of earlier methods (`w = 1` when critical, else 0). With the factor `(q_T − q)` of eq. (13) a binary `w` still gives a *continuous*
//! velocity (the term is zero at the threshold) but a *jump in acceleration* when the threshold is
//! crossed (docs/paper-notes.md §13).

/// The activation function w(α).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Activation {
    /// Eq. (15): the tanh transition, C∞ at both ends of the band.
    #[default]
    Smooth,
    /// 1 inside the band or beyond the limit, 0 outside: the earlier methods' switch.
    Binary,
    /// The cubic smoothstep [`cubic_activation`]: `t²·(3 − 2t)` with `t = 1 − α/β` clamped to
    /// `[0, 1]`; C¹ (value and slope continuous) at both ends of the band, not C². Not the paper's:
    /// a cheaper transition, as in the C++/Eigen step of the side-by-side benchmark.
    Cubic,
}

impl Activation {
    /// `smooth`, `binary` or `cubic`, as in files and summaries.
    pub fn name(self) -> &'static str {
        match self {
            Activation::Smooth => "smooth",
            Activation::Binary => "binary",
            Activation::Cubic => "cubic",
        }
    }

    /// Every activation, the default first.
    pub const ALL: [Activation; 3] = [Activation::Smooth, Activation::Binary, Activation::Cubic];

    /// The activation named `name` in files ([`Activation::name`]), or `None`.
    pub fn from_name(name: &str) -> Option<Activation> {
        Activation::ALL.into_iter().find(|a| a.name() == name)
    }

    /// `w(α)` for a distance `alpha` to a limit and a band `beta > 0` (both in rad or m).
    #[inline]
    pub fn weight(self, alpha: f64, beta: f64) -> f64 {
        match self {
            Activation::Smooth => smooth_activation(alpha, beta),
            Activation::Binary => {
                if alpha < beta {
                    1.0
                } else {
                    0.0
                }
            }
            Activation::Cubic => cubic_activation(alpha, beta),
        }
    }
}

/// Eq. (15): `½·[1 − tanh(1/(1 − α/β) − β/α)]` inside `0 < α < β`; 1 at and beyond the limit, 0 at
/// and beyond the threshold.
#[inline]
pub fn smooth_activation(alpha: f64, beta: f64) -> f64 {
    if alpha <= 0.0 {
        return 1.0;
    }
    if alpha >= beta {
        return 0.0;
    }
    let x = alpha / beta;
    let argument = 1.0 / (1.0 - x) - 1.0 / x;
    0.5 * (1.0 - argument.tanh())
}

/// The cubic smoothstep `w = t²·(3 − 2t)` with `t = 1 − α/β` clamped to `[0, 1]`, for a distance
/// `alpha` to a limit and a band `beta > 0` (rad or m): 1 at and beyond the limit (`α ≤ 0`), 0 at and
/// beyond the threshold (`α ≥ β`), `½` at `α = β/2`, monotone in between. Its slope
/// `dw/dα = −6·t·(1 − t)/β` vanishes at both ends, so `w` is C¹ there (its second derivative jumps
/// by `±6/β²`). No division by `α`, no transcendental function.
#[inline]
pub fn cubic_activation(alpha: f64, beta: f64) -> f64 {
    let t = (1.0 - alpha / beta).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// What the repulsion `q̇⁺ = h·w·(q_T − q)` of eq. (13) pulls a joint towards.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum RepulsionTarget {
    /// Eq. (13): `q_T` is the threshold of the nearer limit's side (`q_Tmin` or `q_Tmax`).
    #[default]
    Threshold,
    /// The middle of the joint's range, `q_T = (q_Lmin + q_Lmax)/2` (a posture target, as the
    /// C++/Eigen step of the side-by-side benchmark): the joint is pushed back further than its
    /// threshold, with the same activation `w`. Not the paper's.
    Centre,
}

impl RepulsionTarget {
    /// `threshold` or `centre`, as in files.
    pub fn name(self) -> &'static str {
        match self {
            RepulsionTarget::Threshold => "threshold",
            RepulsionTarget::Centre => "centre",
        }
    }

    /// Every target, the default first.
    pub const ALL: [RepulsionTarget; 2] = [RepulsionTarget::Threshold, RepulsionTarget::Centre];

    /// The target named `name` in files ([`RepulsionTarget::name`]), or `None`.
    pub fn from_name(name: &str) -> Option<RepulsionTarget> {
        RepulsionTarget::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// The limits of one joint (Table 1/4 of the paper), in the joint's variable (rad or m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimit {
    /// `q_Lmin`: the lower limit.
    pub lower: f64,
    /// `q_Lmax`: the upper limit.
    pub upper: f64,
    /// `q_Tmin`: the lower activation threshold (`> lower`).
    pub lower_threshold: f64,
    /// `q_Tmax`: the upper activation threshold (`< upper`).
    pub upper_threshold: f64,
    /// `h`: the repulsion gain (1/s).
    pub gain: f64,
}

/// What the repulsion of one joint is at one configuration.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Repulsion {
    /// w ∈ [0, 1].
    pub weight: f64,
    /// The target q_T: the nearest threshold (eq. 13), or the range's centre
    /// ([`RepulsionTarget::Centre`]).
    pub target: f64,
    /// `q̇⁺ = h·w·(q_T − q)` (rad/s or m/s).
    pub velocity: f64,
    /// Whether the joint is critical: `α < β` on the side of the nearer limit (it crossed that
    /// side's threshold, or the limit).
    pub critical: bool,
    /// The signed distance to the nearer limit, `min(α_min, α_max)` (negative beyond it).
    pub margin: f64,
}

impl JointLimit {
    /// Builds a limit with the same band `beta` on both sides (`q_T = q_L ± β`), as Tables 1 and 4.
    pub fn symmetric_band(lower: f64, upper: f64, beta: f64, gain: f64) -> JointLimit {
        JointLimit {
            lower,
            upper,
            lower_threshold: lower + beta,
            upper_threshold: upper - beta,
            gain,
        }
    }

    /// The bands `[β_min, β_max]`.
    pub fn bands(&self) -> [f64; 2] {
        [
            self.lower_threshold - self.lower,
            self.upper - self.upper_threshold,
        ]
    }

    /// Checks `lower < lower_threshold < upper_threshold < upper` (β > 0 on both sides), all finite,
    /// and `gain ≥ 0`; the error names the field and the violated relation.
    pub fn validate(&self) -> Result<(), LimitError> {
        let values = [
            (LimitField::Lower, self.lower),
            (LimitField::Upper, self.upper),
            (LimitField::LowerThreshold, self.lower_threshold),
            (LimitField::UpperThreshold, self.upper_threshold),
            (LimitField::Gain, self.gain),
        ];
        for (field, value) in values {
            if !value.is_finite() {
                return Err(LimitError::NonFinite { field, value });
            }
        }
        if self.upper <= self.lower {
            return Err(LimitError::Range {
                lower: self.lower,
                upper: self.upper,
            });
        }
        if self.lower_threshold <= self.lower {
            return Err(LimitError::LowerBand {
                lower: self.lower,
                lower_threshold: self.lower_threshold,
            });
        }
        if self.upper_threshold >= self.upper {
            return Err(LimitError::UpperBand {
                upper: self.upper,
                upper_threshold: self.upper_threshold,
            });
        }
        if self.lower_threshold >= self.upper_threshold {
            return Err(LimitError::Thresholds {
                lower_threshold: self.lower_threshold,
                upper_threshold: self.upper_threshold,
            });
        }
        if self.gain < 0.0 {
            return Err(LimitError::NegativeGain(self.gain));
        }
        Ok(())
    }

    /// The repulsion at joint position `q` (eq. 13-15), towards the nearer threshold.
    #[inline]
    pub fn repulsion(&self, q: f64, activation: Activation) -> Repulsion {
        self.repulsion_towards(q, activation, RepulsionTarget::Threshold)
    }

    /// The repulsion at joint position `q` with `activation`, towards `target` (eq. 13 with
    /// [`RepulsionTarget::Threshold`]); the activation is evaluated on the nearer limit's side
    /// either way.
    #[inline]
    pub fn repulsion_towards(
        &self,
        q: f64,
        activation: Activation,
        target: RepulsionTarget,
    ) -> Repulsion {
        let alpha_min = q - self.lower;
        let alpha_max = self.upper - q;
        let [beta_min, beta_max] = self.bands();
        let (alpha, beta, threshold) = if alpha_min < alpha_max {
            (alpha_min, beta_min, self.lower_threshold)
        } else {
            (alpha_max, beta_max, self.upper_threshold)
        };
        let weight = activation.weight(alpha, beta);
        let target = match target {
            RepulsionTarget::Threshold => threshold,
            RepulsionTarget::Centre => 0.5 * (self.lower + self.upper),
        };
        Repulsion {
            weight,
            target,
            velocity: self.gain * weight * (target - q),
            critical: alpha < beta,
            margin: alpha_min.min(alpha_max),
        }
    }
}

/// A field of [`JointLimit`], as named in files (`lower`, `upper`, `lower_threshold`,
/// `upper_threshold`, `gain`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitField {
    /// `q_Lmin`.
    Lower,
    /// `q_Lmax`.
    Upper,
    /// `q_Tmin`.
    LowerThreshold,
    /// `q_Tmax`.
    UpperThreshold,
    /// `h`.
    Gain,
}

impl LimitField {
    /// The name in files.
    pub fn name(self) -> &'static str {
        match self {
            LimitField::Lower => "lower",
            LimitField::Upper => "upper",
            LimitField::LowerThreshold => "lower_threshold",
            LimitField::UpperThreshold => "upper_threshold",
            LimitField::Gain => "gain",
        }
    }
}

/// A [`JointLimit`] that breaks `lower < lower_threshold < upper_threshold < upper`, `gain ≥ 0`.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LimitError {
    /// A value is NaN or infinite.
    #[error("{} must be finite, got {value}", field.name())]
    NonFinite {
        /// Which value.
        field: LimitField,
        /// The value.
        value: f64,
    },
    /// `upper ≤ lower`.
    #[error("upper ({upper}) must be above lower ({lower})")]
    Range {
        /// `q_Lmin`.
        lower: f64,
        /// `q_Lmax`.
        upper: f64,
    },
    /// `lower_threshold ≤ lower`.
    #[error("lower_threshold ({lower_threshold}) must be above lower ({lower}): the band β = q_Tmin − q_Lmin must be > 0")]
    LowerBand {
        /// `q_Lmin`.
        lower: f64,
        /// `q_Tmin`.
        lower_threshold: f64,
    },
    /// `upper_threshold ≥ upper`.
    #[error("upper_threshold ({upper_threshold}) must be below upper ({upper}): the band β = q_Lmax − q_Tmax must be > 0")]
    UpperBand {
        /// `q_Lmax`.
        upper: f64,
        /// `q_Tmax`.
        upper_threshold: f64,
    },
    /// `lower_threshold ≥ upper_threshold`.
    #[error(
        "lower_threshold ({lower_threshold}) must be below upper_threshold ({upper_threshold})"
    )]
    Thresholds {
        /// `q_Tmin`.
        lower_threshold: f64,
        /// `q_Tmax`.
        upper_threshold: f64,
    },
    /// `gain < 0`.
    #[error("gain must be >= 0, got {0}")]
    NegativeGain(f64),
}

impl LimitError {
    /// The field the error is about (for the key of a file).
    pub fn field(&self) -> LimitField {
        match self {
            LimitError::NonFinite { field, .. } => *field,
            LimitError::LowerBand { .. } | LimitError::Thresholds { .. } => {
                LimitField::LowerThreshold
            }
            LimitError::UpperBand { .. } => LimitField::UpperThreshold,
            LimitError::Range { .. } => LimitField::Upper,
            LimitError::NegativeGain(_) => LimitField::Gain,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_note_values() {
        // docs/paper-notes.md §1: the activation's values for β = 0.2.
        assert!((smooth_activation(0.05, 0.2) - 0.995195).abs() < 1e-6);
        assert!((smooth_activation(0.1, 0.2) - 0.5).abs() < 1e-15);
        assert!((smooth_activation(0.15, 0.2) - 0.004805).abs() < 1e-6);
    }

    #[test]
    fn ends_of_the_band_are_exact_and_finite() {
        let beta = 0.05;
        assert_eq!(smooth_activation(0.0, beta), 1.0);
        assert_eq!(smooth_activation(-1.0, beta), 1.0);
        assert_eq!(smooth_activation(beta, beta), 0.0);
        assert_eq!(smooth_activation(1.0, beta), 0.0);
        for alpha in [
            f64::MIN_POSITIVE,
            1e-300,
            1e-20,
            beta * (1.0 - 1e-16),
            beta - 1e-17,
        ] {
            let w = smooth_activation(alpha, beta);
            assert!(w.is_finite() && (0.0..=1.0).contains(&w), "{alpha}: {w}");
        }
    }

    #[test]
    #[allow(clippy::approx_constant)] // 3.14 is Table 1's limit, not π
    fn nearest_threshold_is_the_target() {
        let limit = JointLimit::symmetric_band(-1.7, 3.14, 0.2, 20.0);
        let low = limit.repulsion(-1.6, Activation::Smooth);
        assert_eq!(low.target, -1.5);
        assert!(low.critical && low.velocity > 0.0);
        let high = limit.repulsion(3.0, Activation::Smooth);
        assert_eq!(high.target, 2.94);
        assert!(high.critical && high.velocity < 0.0);
        let free = limit.repulsion(0.5, Activation::Smooth);
        assert!(!free.critical);
        assert_eq!(free.velocity, 0.0);
    }

    #[test]
    fn binary_velocity_is_continuous_at_the_threshold() {
        let limit = JointLimit::symmetric_band(0.1, 0.59, 0.05, 20.0);
        let just_inside = limit.repulsion(0.15 - 1e-9, Activation::Binary);
        assert!(just_inside.weight == 1.0 && just_inside.velocity.abs() < 1e-7);
    }

    #[test]
    fn validation_names_the_relation() {
        let mut limit = JointLimit::symmetric_band(0.1, 0.88, 0.05, 20.0);
        assert!(limit.validate().is_ok());
        limit.lower_threshold = 0.1;
        let e = limit.validate().unwrap_err();
        assert_eq!(e.field(), LimitField::LowerThreshold);
        assert!(e.to_string().contains("lower_threshold"));
        let limit = JointLimit::symmetric_band(0.1, 0.88, 0.05, -1.0);
        assert_eq!(
            limit.validate().unwrap_err(),
            LimitError::NegativeGain(-1.0)
        );
    }
}
