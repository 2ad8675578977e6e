//! The documented ranges of input values: every number read from a file has one, checked when the
//! file is loaded, so that nothing downstream overflows, divides by a denormal or runs forever.
//!
//! The ranges are generous guards against nonsense (a typo, an overflow, a unit mix-up), not
//! judgements of what a robot can do: a kilometre is far beyond any robot cell, yet leaves the
//! micrometre tolerances of the loaders a thousand times above the rounding of `f64`
//! (`1e3 · 2⁻⁵² ≈ 2e-13`). `docs/scenarios.md` and `models/SOURCES.md` list them.

/// A closed or half-open interval of admissible values, with its unit for messages.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ValueRange {
    /// Lower end.
    pub min: f64,
    /// Upper end.
    pub max: f64,
    /// Whether `min` itself is excluded (`(0, 1]`).
    pub min_open: bool,
    /// Whether `max` itself is excluded.
    pub max_open: bool,
    /// The unit, e.g. `m`, `rad`, `1/s`; empty for a pure number.
    pub unit: &'static str,
}

impl ValueRange {
    /// `[min, max]`.
    pub const fn closed(min: f64, max: f64, unit: &'static str) -> ValueRange {
        ValueRange {
            min,
            max,
            min_open: false,
            max_open: false,
            unit,
        }
    }

    /// `(min, max]`: for values that must be positive.
    pub const fn above(min: f64, max: f64, unit: &'static str) -> ValueRange {
        ValueRange {
            min_open: true,
            ..ValueRange::closed(min, max, unit)
        }
    }

    /// `[-bound, bound]`.
    pub const fn symmetric(bound: f64, unit: &'static str) -> ValueRange {
        ValueRange::closed(-bound, bound, unit)
    }

    /// Whether `v` lies in the range (NaN never does).
    pub fn contains(&self, v: f64) -> bool {
        let above_min = if self.min_open {
            v > self.min
        } else {
            v >= self.min
        };
        let below_max = if self.max_open {
            v < self.max
        } else {
            v <= self.max
        };
        above_min && below_max
    }

    /// `Ok(v)` inside the range, else a message `must be in [a, b] unit, got v`.
    pub fn check(&self, v: f64) -> Result<f64, String> {
        if self.contains(v) {
            Ok(v)
        } else {
            Err(format!("must be in {self}, got {}", short(v)))
        }
    }
}

impl std::fmt::Display for ValueRange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}{}, {}{}",
            if self.min_open { '(' } else { '[' },
            short(self.min),
            short(self.max),
            if self.max_open { ')' } else { ']' },
        )?;
        if !self.unit.is_empty() {
            write!(f, " {}", self.unit)?;
        }
        Ok(())
    }
}

/// `v` rounded to `digits` significant digits (at least 1), as the nearest `f64` to that decimal,
/// so that it prints in its shortest form: `0.15` for `0.15000000000000002` (a threshold computed
/// as a limit plus a band), `6.28319` for 2π at six digits. Not finite: `v` itself.
pub fn round_significant(v: f64, digits: usize) -> f64 {
    if !v.is_finite() {
        return v;
    }
    format!("{v:.*e}", digits.max(1) - 1).parse().unwrap_or(v)
}

/// A number as a reader writes it: `1000`, `0.04`, `1e6`, `1e-6`, `5e-324`.
pub fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-3..1e4).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Lengths and positions (m): translations of poses, DH `a` and `d`, URDF `<origin xyz>`, points
/// and radii of trajectories: `|v| ≤ 1000 m`.
pub const LENGTH_M: ValueRange = ValueRange::symmetric(1e3, "m");

/// Angles of fixed transforms (rad): roll, pitch, yaw, DH `alpha` and `theta`: `|v| ≤ 1000 rad`.
pub const ANGLE_RAD: ValueRange = ValueRange::symmetric(1e3, "rad");

/// Joint positions and their bounds (rad, or m for a prismatic joint): initial joints, seeds,
/// joint ranges and limits, `|q| ≤ 1000`. An unbounded joint omits its bound rather than writing a
/// huge one.
pub const JOINT_POSITION: ValueRange = ValueRange::symmetric(1e3, "rad or m");

/// Joint speed limits (rad/s, or m/s for a prismatic joint): a model's `max_velocity` (URDF
/// `<limit velocity>`, DH `max_velocity`), a scenario's speed bounds: `0 < v ≤ 1000`. A joint without
/// a limit omits it.
pub const JOINT_VELOCITY: ValueRange = ValueRange::above(0.0, 1e3, "rad/s or m/s");

/// The most joints a chain may have. No arm has more than a dozen; the bound keeps a malformed
/// file from sizing buffers by an absurd count.
pub const MAX_JOINTS: usize = 64;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_to_significant_digits_gives_the_shortest_decimal() {
        assert_eq!(round_significant(0.1 + 0.05, 6).to_string(), "0.15");
        assert_eq!(
            round_significant(std::f64::consts::TAU, 6).to_string(),
            "6.28319"
        );
        assert_eq!(round_significant(-2.0944e-5, 3), -2.09e-5);
        assert_eq!(round_significant(123456789.0, 2), 1.2e8);
        assert_eq!(round_significant(0.0, 4), 0.0);
        assert!(round_significant(f64::NAN, 4).is_nan());
        assert_eq!(round_significant(f64::INFINITY, 4), f64::INFINITY);
        assert_eq!(round_significant(0.123, 0), 0.1);
    }

    #[test]
    fn ends_and_messages() {
        let r = ValueRange::above(0.0, 1e6, "s");
        assert!(!r.contains(0.0) && r.contains(5e-324) && r.contains(1e6));
        assert!(!r.contains(f64::NAN) && !r.contains(f64::INFINITY));
        assert_eq!(r.to_string(), "(0, 1e6] s");
        assert_eq!(
            LENGTH_M.check(1e308).unwrap_err(),
            "must be in [-1000, 1000] m, got 1e308"
        );
        assert_eq!(ValueRange::closed(1e-6, 1.0, "").to_string(), "[1e-6, 1]");
    }
}
