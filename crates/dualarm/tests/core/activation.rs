//! The activation w(α) of eq. (15): 0 outside the band, 1 at and beyond the limit, monotone, and
//! continuous with continuous derivatives at both ends of the band (checked numerically); the
//! cubic smoothstep (closed form, monotone, C¹ at both ends); the repulsion's targets.

use dualarm::controller::{
    cubic_activation, smooth_activation, Activation, JointLimit, RepulsionTarget,
};

const BETAS: [f64; 3] = [0.05, 0.2, 1.0];

#[test]
fn zero_outside_the_band_and_one_at_and_beyond_the_limit() {
    for beta in BETAS {
        for alpha in [beta, 1.0001 * beta, 2.0 * beta, 1e6] {
            assert_eq!(smooth_activation(alpha, beta), 0.0);
        }
        for alpha in [0.0, -1e-12, -beta, -1e6] {
            assert_eq!(smooth_activation(alpha, beta), 1.0);
        }
        assert_eq!(smooth_activation(0.5 * beta, beta), 0.5);
    }
}

#[test]
fn monotone_across_the_band() {
    for beta in BETAS {
        let mut last = 1.0;
        for k in 0..=10_000 {
            let alpha = beta * (k as f64 / 10_000.0);
            let w = smooth_activation(alpha, beta);
            assert!(
                w.is_finite() && w <= last + 1e-15,
                "α = {alpha}: {w} > {last}"
            );
            last = w;
        }
    }
}

/// n-th derivative by finite differences of step h at `alpha`, one-sided towards the band interior.
fn derivative(beta: f64, alpha: f64, order: u32, h: f64) -> f64 {
    // Central differences; the function is defined (and constant) outside the band, so they are
    // valid straddling the ends too.
    let f = |a: f64| smooth_activation(a, beta);
    match order {
        1 => (f(alpha + h) - f(alpha - h)) / (2.0 * h),
        2 => (f(alpha + h) - 2.0 * f(alpha) + f(alpha - h)) / (h * h),
        _ => unreachable!(),
    }
}

#[test]
fn value_and_first_two_derivatives_are_continuous_at_both_ends() {
    for beta in BETAS {
        for end in [0.0, beta] {
            // Approaching the end from inside the band, value and derivatives tend to those
            // outside (constant: derivatives 0).
            let outside = if end == 0.0 { 1.0 } else { 0.0 };
            let inward = if end == 0.0 { 1.0 } else { -1.0 };
            let mut last_gap = f64::INFINITY;
            for k in [0.2, 0.1, 0.05, 0.02] {
                let alpha = end + inward * k * beta;
                let value_gap = (smooth_activation(alpha, beta) - outside).abs();
                let h = 1e-4 * beta;
                let d1 = derivative(beta, alpha, 1, h).abs() * beta;
                let d2 = derivative(beta, alpha, 2, h).abs() * beta * beta;
                let gap = value_gap.max(d1).max(d2);
                assert!(
                    gap <= last_gap,
                    "β={beta} end={end} k={k}: {gap} > {last_gap}"
                );
                last_gap = gap;
            }
            assert!(
                last_gap < 1e-12,
                "β={beta} end={end}: not flat at the end ({last_gap})"
            );
            // At the end itself, straddling differences see a flat function.
            let h = 1e-3 * beta;
            assert!(derivative(beta, end, 1, h).abs() * beta < 1e-100);
        }
    }
}

#[test]
fn binary_activation_jumps_at_the_threshold() {
    let beta = 0.2;
    assert_eq!(Activation::Binary.weight(beta - 1e-12, beta), 1.0);
    assert_eq!(Activation::Binary.weight(beta, beta), 0.0);
    assert_eq!(Activation::Smooth.weight(beta - 1e-12, beta), 0.0);
}

/// The cubic smoothstep's closed form: `w = t²(3 − 2t)`, `t = 1 − α/β`.
#[test]
fn cubic_activation_has_its_closed_form_values() {
    for beta in BETAS {
        assert_eq!(cubic_activation(0.5 * beta, beta), 0.5);
        // t = 3/4: w = 9/16·(3 − 3/2) = 27/32; t = 1/4: w = 1/16·(5/2) = 5/32.
        assert!((cubic_activation(0.25 * beta, beta) - 27.0 / 32.0).abs() < 1e-15);
        assert!((cubic_activation(0.75 * beta, beta) - 5.0 / 32.0).abs() < 1e-15);
        // w(α) + w(β − α) = 1 (odd symmetry about the band's middle).
        for k in 0..=100 {
            let alpha = beta * k as f64 / 100.0;
            let sum = cubic_activation(alpha, beta) + cubic_activation(beta - alpha, beta);
            assert!((sum - 1.0).abs() < 1e-15, "β={beta} α={alpha}: {sum}");
        }
        for alpha in [beta, 1.0001 * beta, 2.0 * beta, 1e6] {
            assert_eq!(cubic_activation(alpha, beta), 0.0);
            assert_eq!(Activation::Cubic.weight(alpha, beta), 0.0);
        }
        for alpha in [0.0, -1e-12, -beta, -1e6] {
            assert_eq!(cubic_activation(alpha, beta), 1.0);
            assert_eq!(Activation::Cubic.weight(alpha, beta), 1.0);
        }
    }
}

#[test]
fn cubic_activation_is_monotone_and_c1_at_both_ends() {
    for beta in BETAS {
        let f = |a: f64| cubic_activation(a, beta);
        let mut last = 1.0;
        for k in 0..=10_000 {
            let w = f(beta * (k as f64 / 10_000.0));
            assert!(w.is_finite() && w <= last, "{w} > {last}");
            last = w;
        }
        for end in [0.0, beta] {
            let outside = if end == 0.0 { 1.0 } else { 0.0 };
            // Continuous: the value tends to the outside's as α tends to the end.
            let h = 1e-7 * beta;
            assert!((f(end) - outside).abs() < 1e-300);
            assert!((f(end + h) - outside).abs() < 1e-12);
            assert!((f(end - h) - outside).abs() < 1e-12);
            // Slope 0 at the end, from both sides (the slope inside is −6t(1−t)/β: O(h) there).
            for side in [1.0, -1.0] {
                let slope = (f(end + side * h) - f(end)) / (side * h) * beta;
                assert!(slope.abs() < 1e-5, "β={beta} end={end}: slope {slope}");
            }
            // Against the analytic slope inside the band, by central differences.
            for k in 1..10 {
                let alpha = beta * k as f64 / 10.0;
                let t = 1.0 - alpha / beta;
                let analytic = -6.0 * t * (1.0 - t) / beta;
                let d = 1e-6 * beta;
                let numeric = (f(alpha + d) - f(alpha - d)) / (2.0 * d);
                assert!(
                    (numeric - analytic).abs() * beta < 1e-8,
                    "{numeric} vs {analytic}"
                );
            }
        }
    }
}

#[test]
fn activations_are_named_as_in_files() {
    for a in Activation::ALL {
        assert_eq!(Activation::from_name(a.name()), Some(a));
    }
    assert_eq!(Activation::from_name("cubic"), Some(Activation::Cubic));
    assert_eq!(Activation::from_name("tanh"), None);
    for t in RepulsionTarget::ALL {
        assert_eq!(RepulsionTarget::from_name(t.name()), Some(t));
    }
}

/// The centre target pulls towards the middle of the range with the same weight as eq. (13)'s;
/// the default is eq. (13)'s threshold, unchanged.
#[test]
fn the_repulsion_target_is_the_threshold_or_the_centre() {
    let limit = JointLimit::symmetric_band(-1.0, 3.0, 0.5, 4.0);
    for q in [-0.9, -0.6, 2.7, 2.95] {
        for activation in Activation::ALL {
            let threshold = limit.repulsion(q, activation);
            assert_eq!(
                threshold,
                limit.repulsion_towards(q, activation, RepulsionTarget::Threshold)
            );
            let centre = limit.repulsion_towards(q, activation, RepulsionTarget::Centre);
            assert_eq!(centre.target, 1.0);
            assert_eq!(centre.weight, threshold.weight);
            assert_eq!(centre.velocity, 4.0 * centre.weight * (1.0 - q));
            assert_eq!(
                (centre.critical, centre.margin),
                (threshold.critical, threshold.margin)
            );
        }
    }
}
