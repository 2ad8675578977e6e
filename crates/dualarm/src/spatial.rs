//! Conventions, written once.
//!
//! * **Units**: SI throughout: metres, radians, seconds. Names carry a unit suffix where it is not
//!   obvious (`margin_rad`, `period_s`).
//! * **Poses**: a [`Pose`] is a rigid transform named `parent_from_child` (Drake's `X_PC`): it maps
//!   coordinates in the child frame to coordinates in the parent frame,
//!   `p_parent = parent_from_child * p_child`. Composition reads left to right:
//!   `world_from_tool = world_from_base * base_from_tool`.
//! * **Twists and Jacobians**: a twist is `[v; ω]` (linear velocity first, then angular velocity), a
//!   [`Twist`]. A geometric Jacobian has 6 rows in that order and one column per joint, in joint order;
//!   its doc comment says the frame its rows are expressed in and the point whose velocity `v` is.
//! * **Orientation error**: between a desired rotation `R_d` and an actual rotation `R`, both
//!   expressed in the same frame F, the error is the rotation vector (axis × angle) of `R_d · Rᵀ`,
//!   expressed in F ([`orientation_error`]). With `Ṙ = [ω]× R`, driving `ω = K·e` makes the error decay;
//!   the log map used here is well conditioned near 0 and near π. A stack may choose instead the
//!   classic first-order error `½·Σ rᵢ × r_dᵢ` ([`OrientationError::Cross`]), equal to it to second
//!   order for small errors.
//! * **Roll-pitch-yaw**: `R = Rz(yaw) · Ry(pitch) · Rx(roll)`, URDF's convention ([`rotation_from_rpy`]).
//! * **Task components**: the six rows `[x, y, z, rx, ry, rz]` of a twist; a task that controls only
//!   some of them names them by a [`Components`] mask. For planar arms (motion in the x-y plane of
//!   their base) the components are `x, y, rz` (rz = yaw).
//! * **Joints**: numbered from 1 in files and messages, as in the paper (`q_A2` = arm A, joint 2);
//!   indices in code start at 0.

use nalgebra::{IsometryMatrix3, Matrix3, Rotation3, Translation3, Vector3, Vector6};

/// A rigid transform `parent_from_child` (rotation matrix and translation, metres).
pub type Pose = IsometryMatrix3<f64>;

/// A twist `[v; ω]`: linear velocity (m/s) of a point, then angular velocity (rad/s).
pub type Twist = Vector6<f64>;

/// Whether every entry of the pose (rotation and translation) is finite.
pub fn pose_is_finite(p: &Pose) -> bool {
    p.rotation.matrix().iter().all(|v| v.is_finite())
        && p.translation.vector.iter().all(|v| v.is_finite())
}

/// The skew-symmetric matrix `S(v)` with `S(v)·u = v × u`.
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// `vee(M) = [m21 - m12, m02 - m20, m10 - m01] / 2`, the inverse of [`skew`] on the skew part of `M`.
#[inline]
fn vee_of_skew_part(m: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        0.5 * (m[(2, 1)] - m[(1, 2)]),
        0.5 * (m[(0, 2)] - m[(2, 0)]),
        0.5 * (m[(1, 0)] - m[(0, 1)]),
    )
}

/// The rotation vector (axis × angle, angle in `[0, π]`) of a rotation matrix: the log map of SO(3).
///
/// Accurate at every angle: near 0 by the skew part, near π from the symmetric part (where the skew
/// part vanishes and gives no axis). The input should be a rotation matrix; a slightly
/// non-orthogonal one (rounding) is tolerated. Never returns NaN for finite input.
pub fn rotation_log(r: &Matrix3<f64>) -> Vector3<f64> {
    let skew_part = vee_of_skew_part(r); // = sin(θ)·axis
    let sin_angle = skew_part.norm();
    let cos_angle = (0.5 * (r.trace() - 1.0)).clamp(-1.0, 1.0);
    if sin_angle < 1e-4 && cos_angle > 0.0 {
        // Small angles (a controller's steady state): θ/sin θ = 1 + sin²θ/6 + O(sin⁴θ), with no
        // arctangent; the neglected term is below 1e-16 relative.
        return skew_part * (1.0 + sin_angle * sin_angle / 6.0);
    }
    let angle = sin_angle.atan2(cos_angle);
    if cos_angle > -0.5 {
        // Away from π the skew part is well conditioned.
        return skew_part * (angle / sin_angle);
    }
    // Near π: (R + Rᵀ)/2 = cos θ·I + (1 − cos θ)·a·aᵀ. Take the best-conditioned column.
    let sym = (r + r.transpose()) * 0.5;
    let mut k = 0;
    for i in 1..3 {
        if sym[(i, i)] > sym[(k, k)] {
            k = i;
        }
    }
    let mut axis = Vector3::new(sym[(0, k)], sym[(1, k)], sym[(2, k)]);
    axis[k] -= cos_angle;
    // axis = (1 − cos θ)·a_k·a; normalise and fix the sign with the skew part (sin θ·a).
    let norm = axis.norm();
    if norm <= f64::MIN_POSITIVE || !norm.is_finite() {
        return Vector3::zeros();
    }
    axis /= norm;
    if axis.dot(&skew_part) < 0.0 {
        axis = -axis;
    }
    axis * angle
}

/// The rotation matrix `exp([v]×)` of a rotation vector `v` (Rodrigues' formula).
pub fn rotation_exp(v: &Vector3<f64>) -> Matrix3<f64> {
    let angle = v.norm();
    let k = skew(v);
    if angle < 1e-8 {
        return Matrix3::identity() + k + k * k * 0.5;
    }
    let a = angle.sin() / angle;
    let b = (1.0 - angle.cos()) / (angle * angle);
    Matrix3::identity() + k * a + k * k * b
}

/// The orientation error `log(R_d · Rᵀ)` between a desired and an actual rotation expressed in the
/// same frame F; the result (rad) is expressed in F. Zero when they agree; its norm is the angle
/// between them, in `[0, π]`.
pub fn orientation_error(desired: &Rotation3<f64>, actual: &Rotation3<f64>) -> Vector3<f64> {
    rotation_log(&(desired.matrix() * actual.matrix().transpose()))
}

/// The orientation error a pose task drives to zero, between a desired rotation `R_d` and an actual
/// rotation `R` expressed in the same frame F; the result (rad) is expressed in F.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum OrientationError {
    /// `log(R_d·Rᵀ)`, the rotation vector `θ·a` of the rotation that takes `R` to `R_d`
    /// ([`orientation_error`]): its norm is the angle `θ ∈ [0, π]`. The paper's, the default.
    #[default]
    Log,
    /// `½·Σᵢ rᵢ × r_dᵢ` over the columns `rᵢ` of `R` and `r_dᵢ` of `R_d`
    /// ([`cross_orientation_error`]): the classic first-order error of closed-loop inverse
    /// kinematics (Chiaverini, Siciliano; Siciliano et al., *Robotics: Modelling, Planning and
    /// Control*, 2009, §3.7.3), `= sin θ·a`, the axial vector of the skew part of `R_d·Rᵀ`. It equals
    /// `Log` to second order (`θ − sin θ = O(θ³)`), costs no transcendental function, and shrinks
    /// as `θ` passes π/2 (zero again at `θ = π`): a drive that stalls far from the target.
    Cross,
}

impl OrientationError {
    /// `log` or `cross`, as in files.
    pub fn name(self) -> &'static str {
        match self {
            OrientationError::Log => "log",
            OrientationError::Cross => "cross",
        }
    }

    /// Every choice, the default first.
    pub const ALL: [OrientationError; 2] = [OrientationError::Log, OrientationError::Cross];

    /// The choice named `name` in files ([`OrientationError::name`]), or `None`.
    pub fn from_name(name: &str) -> Option<OrientationError> {
        OrientationError::ALL.into_iter().find(|e| e.name() == name)
    }

    /// The error of `actual` towards `desired` (both in the same frame F; rad, in F).
    #[inline(always)]
    pub fn of(self, desired: &Rotation3<f64>, actual: &Rotation3<f64>) -> Vector3<f64> {
        match self {
            OrientationError::Log => orientation_error(desired, actual),
            OrientationError::Cross => cross_orientation_error(desired, actual),
        }
    }
}

/// The first-order orientation error `½·Σᵢ rᵢ × r_dᵢ` ([`OrientationError::Cross`]) between a
/// desired rotation `R_d` (columns `r_dᵢ`) and an actual rotation `R` (columns `rᵢ`), both expressed
/// in the same frame F; the result is expressed in F. For `R_d = exp([θ·a]×)·R` it is `sin θ·a`.
#[inline(never)]
pub fn cross_orientation_error(desired: &Rotation3<f64>, actual: &Rotation3<f64>) -> Vector3<f64> {
    let (r, d) = (actual.matrix(), desired.matrix());
    (r.column(0).cross(&d.column(0))
        + r.column(1).cross(&d.column(1))
        + r.column(2).cross(&d.column(2)))
        * 0.5
}

/// `R = Rz(yaw) · Ry(pitch) · Rx(roll)` (URDF's fixed-axis roll-pitch-yaw), angles in rad.
pub fn rotation_from_rpy(roll: f64, pitch: f64, yaw: f64) -> Rotation3<f64> {
    Rotation3::from_euler_angles(roll, pitch, yaw)
}

/// A pose from a translation (m) and roll-pitch-yaw angles (rad), as URDF's `<origin xyz rpy>`.
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    Pose::from_parts(
        Translation3::new(xyz[0], xyz[1], xyz[2]),
        rotation_from_rpy(rpy[0], rpy[1], rpy[2]),
    )
}

/// The unit vector along `v`, or `None` when `v` is zero or not finite.
///
/// Scaled, so that it works at every magnitude: `‖v‖` itself overflows for components above
/// ~1e154 (`[0, 0, 1e300]` would become the zero vector) and underflows below ~1e-162 (a
/// direction `[5e-324, 0, 0]` would be refused as zero), but `v / max|vᵢ|` has its largest
/// component ±1. Within those magnitudes the result is `v / ‖v‖`, bit for bit.
pub fn unit_vector(v: &Vector3<f64>) -> Option<Vector3<f64>> {
    if !v.iter().all(|x| x.is_finite()) {
        return None;
    }
    let norm = v.norm();
    if norm.is_finite() && norm > 1e-150 {
        return Some(v / norm);
    }
    let largest = v.amax();
    if largest == 0.0 {
        return None;
    }
    let scaled = v / largest;
    Some(scaled / scaled.norm())
}

/// A rotation that maps the z axis onto the direction of `axis`: `R · e_z = axis / ‖axis‖`
/// (the identity for a zero or non-finite `axis`, which callers refuse beforehand).
///
/// Used to give every joint the local z axis as its motion axis, so that forward kinematics needs
/// only one sine/cosine and no Rodrigues formula per joint.
pub fn rotation_z_to(axis: &Vector3<f64>) -> Rotation3<f64> {
    let z = Vector3::z();
    let Some(a) = unit_vector(axis) else {
        return Rotation3::identity();
    };
    let c = z.dot(&a);
    if c > 1.0 - 1e-15 {
        return Rotation3::identity();
    }
    if c < -1.0 + 1e-15 {
        return Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    }
    let cross = z.cross(&a);
    let angle = cross.norm().atan2(c);
    Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(cross), angle)
}

/// One of the six components of a twist, in the order `[x, y, z, rx, ry, rz]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Component {
    /// Linear velocity along x (m/s).
    X = 0,
    /// Linear velocity along y (m/s).
    Y = 1,
    /// Linear velocity along z (m/s).
    Z = 2,
    /// Angular velocity about x (rad/s).
    Rx = 3,
    /// Angular velocity about y (rad/s).
    Ry = 4,
    /// Angular velocity about z (rad/s), the yaw rate of a planar arm.
    Rz = 5,
}

impl Component {
    /// All six, in twist order.
    pub const ALL: [Component; 6] = [
        Component::X,
        Component::Y,
        Component::Z,
        Component::Rx,
        Component::Ry,
        Component::Rz,
    ];

    /// The name used in files: `x`, `y`, `z`, `rx`, `ry`, `rz`.
    pub fn name(self) -> &'static str {
        ["x", "y", "z", "rx", "ry", "rz"][self as usize]
    }

    /// Parses a name as written by [`Component::name`]; `yaw` is accepted for `rz`.
    pub fn parse(name: &str) -> Option<Component> {
        match name {
            "x" => Some(Component::X),
            "y" => Some(Component::Y),
            "z" => Some(Component::Z),
            "rx" => Some(Component::Rx),
            "ry" => Some(Component::Ry),
            "rz" | "yaw" => Some(Component::Rz),
            _ => None,
        }
    }
}

/// A set of twist components that a task controls (a row selection of a 6-row Jacobian).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Components(u8);

impl Components {
    /// All six components: a full pose task.
    pub const ALL: Components = Components(0b11_1111);
    /// No component: an empty task.
    pub const NONE: Components = Components(0);
    /// The three linear components.
    pub const POSITION: Components = Components(0b00_0111);
    /// `x, y, rz`: the pose of a planar arm in its plane.
    pub const PLANAR: Components = Components(0b10_0011);
    /// `x, y`: the position of a planar arm's tool.
    pub const PLANAR_POSITION: Components = Components(0b00_0011);

    /// The first `r` rows (`r ≤ 6`, larger values clamp): the mask of a level whose task rows are
    /// packed from row 0.
    pub fn first(r: usize) -> Components {
        Components(((1u16 << r.min(6)) - 1) as u8)
    }

    /// The set of the given components.
    pub fn from_list(list: &[Component]) -> Components {
        Components(list.iter().fold(0u8, |m, c| m | (1 << *c as u8)))
    }

    /// Whether row `row` (0..6, twist order) is selected.
    #[inline]
    pub fn contains_row(self, row: usize) -> bool {
        row < 6 && self.0 & (1 << row) != 0
    }

    /// The number of selected rows (the task dimension r).
    #[inline]
    pub fn count(self) -> usize {
        self.0.count_ones() as usize
    }

    /// The selected components, in twist order.
    pub fn iter(self) -> impl Iterator<Item = Component> {
        Component::ALL
            .into_iter()
            .filter(move |c| self.contains_row(*c as usize))
    }

    /// Whether any angular component is selected.
    pub fn has_angular(self) -> bool {
        self.0 & 0b11_1000 != 0
    }

    /// The Euclidean norm of the selected linear rows (`x, y, z`) of a twist-ordered error, given
    /// its linear half `v` (units of `v`, e.g. m): `sqrt(Σ v_r²)` over the selected rows, in row
    /// order. 0 when no linear row is selected.
    #[inline]
    pub fn linear_norm(self, v: &Vector3<f64>) -> f64 {
        self.half_norm(v, 0)
    }

    /// As [`Components::linear_norm`] for the angular rows (`rx, ry, rz`), given the angular half
    /// `w` (e.g. an orientation error in rad).
    #[inline]
    pub fn angular_norm(self, w: &Vector3<f64>) -> f64 {
        self.half_norm(w, 3)
    }

    #[inline]
    fn half_norm(self, v: &Vector3<f64>, first_row: usize) -> f64 {
        let mut s = 0.0;
        for r in 0..3 {
            if self.contains_row(first_row + r) {
                s += v[r] * v[r];
            }
        }
        s.sqrt()
    }
}

impl std::fmt::Display for Components {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<&str> = self.iter().map(Component::name).collect();
        write!(f, "[{}]", names.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn half_norms_count_only_the_selected_rows() {
        let v = Vector3::new(3.0, 4.0, 12.0);
        assert_eq!(Components::ALL.linear_norm(&v), 13.0);
        assert_eq!(Components::PLANAR.linear_norm(&v), 5.0);
        assert_eq!(Components::PLANAR.angular_norm(&v), 12.0); // rz only
        assert_eq!(Components::POSITION.angular_norm(&v), 0.0);
        assert_eq!(Components::NONE.linear_norm(&v), 0.0);
    }

    #[test]
    fn log_inverts_exp_at_all_angles() {
        let axes = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.3, -0.5, 0.81).normalize(),
            Vector3::new(-0.7, 0.1, -0.2).normalize(),
        ];
        for axis in axes {
            for angle in [0.0, 1e-9, 1e-4, 0.3, 1.5, 2.5, 3.0, PI - 1e-6, PI - 1e-9] {
                let v = axis * angle;
                let back = rotation_log(&rotation_exp(&v));
                assert!((back - v).norm() < 1e-8, "angle {angle}: {back:?} vs {v:?}");
            }
        }
    }

    #[test]
    fn log_at_exactly_pi_gives_the_axis_up_to_sign() {
        let axis = Vector3::new(0.0, 0.6, 0.8);
        let r = rotation_exp(&(axis * PI));
        let v = rotation_log(&r);
        assert!((v.norm() - PI).abs() < 1e-9);
        assert!((v.normalize().dot(&axis)).abs() > 1.0 - 1e-9);
    }

    #[test]
    fn orientation_error_drives_towards_desired() {
        let desired = Rotation3::from_euler_angles(0.1, 0.2, 0.3);
        let actual = Rotation3::from_euler_angles(0.0, 0.25, 0.2);
        let e = orientation_error(&desired, &actual);
        // Rotating the actual by exp(e) (left, frame F) gives the desired.
        let corrected = rotation_exp(&e) * actual.matrix();
        assert!((corrected - desired.matrix()).norm() < 1e-12);
    }

    fn random_rotations() -> Vec<Rotation3<f64>> {
        (0..8)
            .map(|k| {
                let k = k as f64;
                Rotation3::from_euler_angles(0.7 * k - 2.0, 0.3 * k - 1.2, 1.1 * k + 0.4)
            })
            .collect()
    }

    #[test]
    fn cross_error_is_sin_theta_times_the_axis() {
        let axes = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.3, -0.5, 0.81).normalize(),
            Vector3::new(-0.7, 0.1, -0.2).normalize(),
        ];
        for actual in random_rotations() {
            for axis in axes {
                for angle in [0.0, 1e-6, 0.1, 0.8, PI / 2.0, 2.5, PI] {
                    // R_d = exp([θ·a]×)·R: the rotation by θ about a (in F) that takes R to R_d.
                    let desired = Rotation3::from_matrix_unchecked(
                        rotation_exp(&(axis * angle)) * actual.matrix(),
                    );
                    let e = OrientationError::Cross.of(&desired, &actual);
                    assert!(
                        (e - axis * angle.sin()).norm() < 1e-14,
                        "θ = {angle}: {e:?} vs {:?}",
                        axis * angle.sin()
                    );
                    let log = OrientationError::Log.of(&desired, &actual);
                    if angle < PI {
                        assert!((log - axis * angle).norm() < 1e-9, "θ = {angle}");
                    }
                }
            }
        }
    }

    #[test]
    fn cross_error_is_zero_at_agreement_and_expressed_in_the_common_frame() {
        for r in random_rotations() {
            assert!(cross_orientation_error(&r, &r).norm() < 1e-15);
            assert_eq!(OrientationError::Log.of(&r, &r), orientation_error(&r, &r));
        }
        // Both rotations re-expressed in another frame G (Q = G ← F): the error turns with them.
        let rotations = random_rotations();
        let q = Rotation3::from_euler_angles(0.4, -1.0, 2.2);
        for pair in rotations.windows(2) {
            let (desired, actual) = (pair[0], pair[1]);
            let in_f = cross_orientation_error(&desired, &actual);
            let in_g = cross_orientation_error(&(q * desired), &(q * actual));
            assert!((in_g - q * in_f).norm() < 1e-14);
        }
    }

    /// `Cross` = `Log` to second order: the gap is `θ − sin θ ≈ θ³/6`, shrinking 1000× when θ
    /// shrinks 10×.
    #[test]
    fn cross_error_equals_the_log_to_second_order() {
        let axis = Vector3::new(0.3, -0.5, 0.81).normalize();
        for actual in random_rotations() {
            let mut last = f64::INFINITY;
            for angle in [1e-1, 1e-2, 1e-3] {
                let desired = Rotation3::from_matrix_unchecked(
                    rotation_exp(&(axis * angle)) * actual.matrix(),
                );
                let gap = (OrientationError::Cross.of(&desired, &actual)
                    - OrientationError::Log.of(&desired, &actual))
                .norm();
                assert!(gap <= angle.powi(3) / 6.0 + 1e-15, "θ = {angle}: {gap:e}");
                assert!(gap < 2e-3 * last, "θ = {angle}: {gap:e} after {last:e}");
                last = gap;
            }
        }
    }

    #[test]
    fn orientation_errors_are_named_as_in_files() {
        for e in OrientationError::ALL {
            assert_eq!(OrientationError::from_name(e.name()), Some(e));
        }
        assert_eq!(OrientationError::default(), OrientationError::Log);
        assert_eq!(OrientationError::from_name("quaternion"), None);
    }

    #[test]
    fn rpy_is_z_then_y_then_x_fixed_axes() {
        let (r, p, y) = (0.3, -0.4, 1.1);
        let expect = Rotation3::from_axis_angle(&Vector3::z_axis(), y)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), p)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), r);
        assert!((rotation_from_rpy(r, p, y).matrix() - expect.matrix()).norm() < 1e-14);
    }

    #[test]
    fn rotation_z_to_maps_z_onto_axis() {
        for axis in [
            Vector3::z(),
            -Vector3::z(),
            Vector3::x(),
            -Vector3::y(),
            Vector3::new(0.2, -0.3, 0.9),
        ] {
            let r = rotation_z_to(&axis);
            assert!((r * Vector3::z() - axis.normalize()).norm() < 1e-12);
        }
    }

    /// A regression: `[0, 0, 1e300]` was normalised to the zero vector (its norm overflows).
    #[test]
    fn normalising_overflowing_and_denormal_vectors_keeps_the_direction() {
        let cases = [
            (Vector3::new(0.0, 0.0, 1e300), Vector3::z()),
            (
                Vector3::new(0.6e200, 0.0, 0.8e200),
                Vector3::new(0.6, 0.0, 0.8),
            ),
            (Vector3::new(-f64::MAX, 0.0, 0.0), -Vector3::x()),
            (Vector3::new(5e-324, 0.0, 0.0), Vector3::x()),
            (
                Vector3::new(3e-170, 4e-170, 0.0),
                Vector3::new(0.6, 0.8, 0.0),
            ),
        ];
        for (v, expected) in cases {
            let u = unit_vector(&v).unwrap();
            assert!((u - expected).norm() < 1e-15, "{v:?} gave {u:?}");
            assert!((rotation_z_to(&v) * Vector3::z() - expected).norm() < 1e-12);
        }
        assert_eq!(unit_vector(&Vector3::zeros()), None);
        assert_eq!(unit_vector(&Vector3::new(f64::NAN, 1.0, 0.0)), None);
        assert_eq!(unit_vector(&Vector3::new(f64::INFINITY, 1.0, 0.0)), None);
        // Ordinary vectors: exactly v / ‖v‖.
        let v = Vector3::new(0.2, -0.3, 0.9);
        assert_eq!(unit_vector(&v), Some(v.normalize()));
    }

    #[test]
    fn components_masks() {
        assert_eq!(Components::PLANAR.count(), 3);
        assert!(Components::PLANAR.contains_row(5));
        assert!(!Components::PLANAR.contains_row(2));
        assert_eq!(
            Components::from_list(&[Component::X, Component::Y, Component::Rz]),
            Components::PLANAR
        );
        assert_eq!(Components::PLANAR.to_string(), "[x, y, rz]");
        assert_eq!(Component::parse("yaw"), Some(Component::Rz));
        assert_eq!(Components::first(6), Components::ALL);
        assert_eq!(Components::first(3), Components::POSITION);
        assert_eq!(Components::first(0), Components::NONE);
    }
}
