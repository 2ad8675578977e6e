//! Forward kinematics of every joint frame and the tool, and the tool's geometric Jacobian.

use nalgebra::{Matrix3, Matrix6xX, Vector3};

use crate::model::{JointKind, SerialChain};
use crate::spatial::Pose;

/// A joint vector that does not fit the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum KinematicsError {
    /// `q` has the wrong length.
    #[error("expected {expected} joint values, got {got}")]
    WrongLength {
        /// The model's number of joints.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A joint value is NaN or infinite.
    #[error("joint {joint} (from 1) is not finite")]
    NonFinite {
        /// Joint number, from 1.
        joint: usize,
    },
}

/// Buffers for one configuration of one [`SerialChain`] (Pinocchio's `Data`): the base-frame pose
/// of every joint frame and of the tool, and the tool Jacobian. Sized once by [`KinematicsData::new`];
/// [`KinematicsData::update`] never allocates.
#[derive(Clone, Debug)]
pub struct KinematicsData {
    base_from_joint: Vec<Pose>,
    base_from_tool: Pose,
    jacobian_in_base: Matrix6xX<f64>,
}

impl KinematicsData {
    /// Allocates: buffers for `model`.
    pub fn new(model: &SerialChain) -> KinematicsData {
        KinematicsData {
            base_from_joint: vec![Pose::identity(); model.dof()],
            base_from_tool: Pose::identity(),
            jacobian_in_base: Matrix6xX::zeros(model.dof()),
        }
    }

    /// Computes, for joint positions `q` (rad or m, the model's joint variables):
    /// * the pose of each joint's moved frame in the base frame (its z axis is the joint axis);
    /// * the tool pose `base_from_tool`;
    /// * the geometric Jacobian of the tool, 6×n, rows `[v; ω]` expressed in the base frame, `v`
    ///   the velocity of the tool frame's origin, columns in joint order:
    ///   `J_i = sign_i·[z_i × (p_tool − p_i); z_i]` (revolute), `sign_i·[z_i; 0]` (prismatic).
    ///
    /// Never allocates. `data` must come from [`KinematicsData::new`] for the same model.
    pub fn update(&mut self, model: &SerialChain, q: &[f64]) -> Result<(), KinematicsError> {
        let n = model.dof();
        if q.len() != n || self.base_from_joint.len() != n {
            return Err(KinematicsError::WrongLength {
                expected: n,
                got: q.len(),
            });
        }
        if let Some(i) = q.iter().position(|v| !v.is_finite()) {
            return Err(KinematicsError::NonFinite { joint: i + 1 });
        }
        let mut r: Matrix3<f64> = Matrix3::identity();
        let mut t: Vector3<f64> = Vector3::zeros();
        for (i, joint) in model.joints().iter().enumerate() {
            let x = &joint.previous_from_joint;
            t += r * x.translation.vector;
            r *= x.rotation.matrix();
            let theta = joint.sign * q[i] + joint.offset;
            match joint.kind {
                JointKind::Revolute => {
                    let (s, c) = theta.sin_cos();
                    let c0 = r.column(0).into_owned();
                    let c1 = r.column(1).into_owned();
                    r.set_column(0, &(c0 * c + c1 * s));
                    r.set_column(1, &(c1 * c - c0 * s));
                }
                JointKind::Prismatic => {
                    t += r.column(2) * theta;
                }
            }
            let frame = &mut self.base_from_joint[i];
            *frame.rotation.matrix_mut_unchecked() = r;
            frame.translation.vector = t;
        }
        let x = model.last_from_tool();
        t += r * x.translation.vector;
        r *= x.rotation.matrix();
        *self.base_from_tool.rotation.matrix_mut_unchecked() = r;
        self.base_from_tool.translation.vector = t;

        for (i, joint) in model.joints().iter().enumerate() {
            let frame = &self.base_from_joint[i];
            let z = frame.rotation.matrix().column(2);
            let mut col = self.jacobian_in_base.column_mut(i);
            match joint.kind {
                JointKind::Revolute => {
                    let lever = t - frame.translation.vector;
                    let v = z.cross(&lever);
                    col[0] = joint.sign * v[0];
                    col[1] = joint.sign * v[1];
                    col[2] = joint.sign * v[2];
                    col[3] = joint.sign * z[0];
                    col[4] = joint.sign * z[1];
                    col[5] = joint.sign * z[2];
                }
                JointKind::Prismatic => {
                    col[0] = joint.sign * z[0];
                    col[1] = joint.sign * z[1];
                    col[2] = joint.sign * z[2];
                    col[3] = 0.0;
                    col[4] = 0.0;
                    col[5] = 0.0;
                }
            }
        }
        Ok(())
    }

    /// The tool pose in the base frame, from the last [`KinematicsData::update`].
    pub fn base_from_tool(&self) -> &Pose {
        &self.base_from_tool
    }

    /// The pose of joint `i`'s (from 0) moved frame in the base frame; its z axis is the joint axis.
    pub fn base_from_joint(&self, i: usize) -> Option<&Pose> {
        self.base_from_joint.get(i)
    }

    /// All joint frames, base to tool.
    pub fn joint_frames(&self) -> &[Pose] {
        &self.base_from_joint
    }

    /// The tool's geometric Jacobian, 6×n, rows `[v; ω]` in the base frame, `v` of the tool origin.
    pub fn jacobian_in_base(&self) -> &Matrix6xX<f64> {
        &self.jacobian_in_base
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dh::parse_dh_toml;
    use std::path::Path;

    const PLANAR: &str = r#"
name = "planar"
convention = "standard"
[[joints]]
a = 1.0
alpha = 0.0
d = 0.0
theta = 0.0
[[joints]]
a = 0.8
alpha = 0.0
d = 0.0
theta = 0.0
[[joints]]
a = 0.5
alpha = 0.0
d = 0.0
theta = 0.0
"#;

    #[test]
    fn planar_three_link_closed_form() {
        let model = parse_dh_toml(PLANAR, Path::new("planar.toml")).unwrap();
        let mut data = KinematicsData::new(&model);
        let q = [0.3, -0.7, 1.1];
        data.update(&model, &q).unwrap();
        let (c1, s1) = (q[0].cos(), q[0].sin());
        let (c12, s12) = ((q[0] + q[1]).cos(), (q[0] + q[1]).sin());
        let (c123, s123) = ((q[0] + q[1] + q[2]).cos(), (q[0] + q[1] + q[2]).sin());
        let x = c1 + 0.8 * c12 + 0.5 * c123;
        let y = s1 + 0.8 * s12 + 0.5 * s123;
        let p = data.base_from_tool().translation.vector;
        assert!((p - Vector3::new(x, y, 0.0)).norm() < 1e-14);
        let yaw = data.base_from_tool().rotation.matrix()[(1, 0)]
            .atan2(data.base_from_tool().rotation.matrix()[(0, 0)]);
        assert!((yaw - (q[0] + q[1] + q[2])).abs() < 1e-14);
        let j = data.jacobian_in_base();
        // dx/dq1 = -y, dy/dq1 = x; dx/dq3 = -0.5 s123.
        assert!((j[(0, 0)] + y).abs() < 1e-14);
        assert!((j[(1, 0)] - x).abs() < 1e-14);
        assert!((j[(0, 2)] + 0.5 * s123).abs() < 1e-14);
        assert!((j[(5, 1)] - 1.0).abs() < 1e-14);
    }

    #[test]
    fn wrong_length_and_non_finite_are_errors() {
        let model = parse_dh_toml(PLANAR, Path::new("planar.toml")).unwrap();
        let mut data = KinematicsData::new(&model);
        assert_eq!(
            data.update(&model, &[0.0, 0.0]),
            Err(KinematicsError::WrongLength {
                expected: 3,
                got: 2
            })
        );
        assert_eq!(
            data.update(&model, &[0.0, f64::NAN, 0.0]),
            Err(KinematicsError::NonFinite { joint: 2 })
        );
    }
}
