//! The DH and URDF versions of each shipped arm describe the same kinematics: at random
//! configurations they give the same tool pose and the same tool Jacobian (to 1e-9), and the same
//! joint ranges and speed limits. The LWR 4+ in modified (Craig) DH agrees with the standard table likewise.

use crate::common;

use common::{configuration, kinematics, load, MAX_DOF};
use dualarm::model::SerialChain;
use proptest::prelude::*;

const TOLERANCE: f64 = 1e-9;

const PAIRS: [(&str, &str); 4] = [
    ("planar3r.toml", "planar3r.urdf"),
    ("lwr4plus.toml", "lwr4plus.urdf"),
    ("lwr4plus.toml", "lwr4plus_modified.toml"),
    ("jaco2_j2n6s300.toml", "jaco2_j2n6s300.urdf"),
];

fn same_ranges(a: &SerialChain, b: &SerialChain) -> bool {
    a.ranges().zip(b.ranges()).all(|(ra, rb)| {
        let close = |x: f64, y: f64| x == y || (x - y).abs() < 1e-12;
        close(ra.lower, rb.lower) && close(ra.upper, rb.upper)
    })
}

#[test]
fn pairs_have_the_same_joints_and_ranges() {
    for (a_file, b_file) in PAIRS {
        let (a, b) = (load(a_file), load(b_file));
        assert_eq!(a.dof(), b.dof(), "{a_file} vs {b_file}");
        assert!(same_ranges(&a, &b), "{a_file} vs {b_file}");
        for (ja, jb) in a.joints().iter().zip(b.joints()) {
            assert_eq!(ja.kind, jb.kind, "{a_file} vs {b_file}");
            assert_eq!(ja.max_velocity, jb.max_velocity, "{a_file} vs {b_file}");
        }
    }
}

fn check(pair: usize, fractions: &[f64]) -> Result<(), TestCaseError> {
    let (a_file, b_file) = PAIRS[pair];
    let (a, b) = (load(a_file), load(b_file));
    let q = configuration(&a, fractions);
    let (da, db) = (kinematics(&a, &q), kinematics(&b, &q));
    let (ta, tb) = (da.base_from_tool(), db.base_from_tool());
    let rotation = (ta.rotation.matrix() - tb.rotation.matrix()).amax();
    let translation = (ta.translation.vector - tb.translation.vector).amax();
    prop_assert!(
        rotation < TOLERANCE && translation < TOLERANCE,
        "{a_file} vs {b_file} at q = {q:?}: tool poses differ by {rotation:e} (rotation), \
         {translation:e} m\n{ta:?}\n{tb:?}"
    );
    let jacobian = (da.jacobian_in_base() - db.jacobian_in_base()).amax();
    prop_assert!(
        jacobian < TOLERANCE,
        "{a_file} vs {b_file} at q = {q:?}: Jacobians differ by {jacobian:e}"
    );
    Ok(())
}

fn fractions() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(0.0..=1.0f64, MAX_DOF)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn planar3r_dh_equals_urdf(f in fractions()) { check(0, &f)?; }

    #[test]
    fn lwr4plus_dh_equals_urdf(f in fractions()) { check(1, &f)?; }

    #[test]
    fn lwr4plus_modified_dh_equals_standard(f in fractions()) { check(2, &f)?; }

    #[test]
    fn jaco2_dh_equals_urdf(f in fractions()) { check(3, &f)?; }
}
