//! Sample arms built in code, with no file: the planar 3R arms of the paper's simulations, the KUKA
//! LWR 4+ and the Kinova JACO2 (j2n6s300) of its experiment. Each equals the shipped model file of
//! the same name (`models/*.toml`, whose notes give the sources and frames), which a test checks.

use std::f64::consts::{FRAC_PI_2, PI};

/// 60°, as the model file writes it (one ulp below `FRAC_PI_3`).
const WRIST: f64 = 1.0471975511965976;
use std::path::Path;

use crate::model::dh::{DhConvention, DhRow, DhTable};
use crate::model::SerialChain;

fn row(name: &str, a: f64, alpha: f64, d: f64, theta: f64) -> DhRow {
    DhRow::revolute(a, alpha, d, theta).named(name)
}

fn bounded(mut r: DhRow, lower: f64, upper: f64) -> DhRow {
    r.lower = Some(lower);
    r.upper = Some(upper);
    r
}

/// The same row with a speed limit (rad/s).
fn fast(mut r: DhRow, max_velocity: f64) -> DhRow {
    r.max_velocity = Some(max_velocity);
    r
}

fn chain(name: &str, joints: Vec<DhRow>) -> SerialChain {
    DhTable {
        name: name.to_string(),
        convention: DhConvention::Standard,
        notes: None,
        base: None,
        tool: None,
        joints,
    }
    .to_chain(Path::new(name))
    .expect("a sample table is valid")
}

/// A planar chain of revolute joints about parallel z axes (standard DH, `a_i` = the given link
/// lengths in m, joints `q1, q2, …`, unbounded), moving in the x-y plane of its base frame; the
/// tool frame sits at the end of the last link with x along it. Panics on an empty or non-finite
/// list (a programming error in a fixture).
pub fn planar(lengths: &[f64]) -> SerialChain {
    let joints = lengths
        .iter()
        .enumerate()
        .map(|(i, &a)| row(&format!("q{}", i + 1), a, 0.0, 0.0, 0.0))
        .collect();
    chain("planar", joints)
}

/// The planar 3R arm of `models/planar3r.toml`: links 1.0, 1.0 and 0.5 m.
pub fn planar3r() -> SerialChain {
    let mut arm = planar(&[1.0, 1.0, 0.5]);
    arm.rename("planar3r");
    arm
}

/// The KUKA LWR 4+ of `models/lwr4plus.toml` (standard DH, tool = the mounting flange, q = KUKA's
/// axis angles A1-A7 in rad, ranges ±170° and ±120°, speed limits 110, 110, 128, 128, 204, 184 and
/// 184 °/s).
pub fn lwr4plus() -> SerialChain {
    let big = 2.9670597283903604; // 170°
    let small = 2.0943951023931953; // 120°
    let (v12, v34, v5, v67) = (
        1.9198621771937625, // 110 °/s
        2.234021442552742,  // 128 °/s
        3.560471674068432,  // 204 °/s
        3.211405823669566,  // 184 °/s
    );
    chain(
        "lwr4plus",
        vec![
            fast(
                bounded(row("a1", 0.0, FRAC_PI_2, 0.3105, 0.0), -big, big),
                v12,
            ),
            fast(
                bounded(row("a2", 0.0, -FRAC_PI_2, 0.0, 0.0), -small, small),
                v12,
            ),
            fast(
                bounded(row("a3", 0.0, -FRAC_PI_2, 0.4, 0.0), -big, big),
                v34,
            ),
            fast(
                bounded(row("a4", 0.0, FRAC_PI_2, 0.0, 0.0), -small, small),
                v34,
            ),
            fast(bounded(row("a5", 0.0, FRAC_PI_2, 0.39, 0.0), -big, big), v5),
            fast(
                bounded(row("a6", 0.0, -FRAC_PI_2, 0.0, 0.0), -small, small),
                v67,
            ),
            fast(bounded(row("a7", 0.0, 0.0, 0.078, 0.0), -big, big), v67),
        ],
    )
}

/// The Kinova JACO2 j2n6s300 of `models/jaco2_j2n6s300.toml` (Kinova's classic DH table with
/// D1 = 0.2755, D2 = 0.41, D3 = 0.2073, D4 = D5 = 0.0741, D6 = 0.16, e2 = 0.0098 m and the 60° wrist;
/// tool = the centre of the hand; q = the Kinova actuator angles in rad; Q2 ∈ [47°, 313°],
/// Q3 ∈ [19°, 341°], joints 1, 4, 5, 6 unbounded; speed limits 36 °/s for joints 1-3 and 48 °/s
/// for joints 4-6).
pub fn jaco2_j2n6s300() -> SerialChain {
    let name = |i: usize| format!("j2n6s300_joint_{i}");
    let (slow, wrist) = (0.6283185307179586, 0.8377580409572781); // 36 °/s, 48 °/s
    let mut first = row(&name(1), 0.0, FRAC_PI_2, 0.2755, 0.0);
    first.sign = -1.0;
    chain(
        "jaco2_j2n6s300",
        vec![
            fast(first, slow),
            fast(
                bounded(
                    row(&name(2), 0.41, PI, 0.0, -FRAC_PI_2),
                    0.8203047484373349,
                    5.462880558742252,
                ),
                slow,
            ),
            fast(
                bounded(
                    row(&name(3), 0.0, FRAC_PI_2, -0.0098, FRAC_PI_2),
                    0.33161255787892263,
                    5.951572749300664,
                ),
                slow,
            ),
            // d4 = -(D3 + D4/√3), d5 = -(D4 + D5)/√3, d6 = -(D5/√3 + D6)
            fast(row(&name(4), 0.0, WRIST, -0.2500816549469513, 0.0), wrist),
            fast(row(&name(5), 0.0, WRIST, -0.08556330989390255, -PI), wrist),
            fast(
                row(&name(6), 0.0, PI, -0.20278165494695127, FRAC_PI_2),
                wrist,
            ),
        ],
    )
}
