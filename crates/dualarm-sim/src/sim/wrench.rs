//! The internal wrench of an object held by two grasps: the part of the two grasp wrenches that
//! does not accelerate the object (it squeezes or stretches, shears, twists and bends it).
//!
//! Grasp i (A or B) applies to the object at its grasp point `p_i` the force `f_i` and the moment
//! `n_i` about `p_i` (world frame); `w = [f_A; n_A; f_B; n_B]`. The grasp matrix `G` (6×12) sums
//! them into the net wrench about any reference point `c`:
//!
//! `G·w = [f_A + f_B; n_A + n_B + (p_A − c) × f_A + (p_B − c) × f_B]`,
//!
//! which, with gravity, accelerates the object. The load share is the minimum-norm
//! (Moore-Penrose) distribution of the net wrench over the grasps, `G⁺·G·w`, and the internal
//! wrench is the rest, its projection onto the null space of `G`:
//!
//! `w_I = (I − G⁺G)·w`,  `G⁺G = Gᵀ(GGᵀ)⁻¹G`,
//!
//! (Walker, Freeman and Marcus 1991; Erhart and Hirche 2015). It sums to no net wrench, does not
//! depend on the reference point `c` (changing `c` multiplies `G` by an invertible matrix on the
//! left), and is zero for a weight carried half by each grasp as forces (a simply supported bar).
//! Forces are in N, moments in N·m: the norm takes 1 m as its length scale.
//!
//! In the null space `f_I,B = −f_I,A`; with the grasp line `u = (p_B − p_A)/‖p_B − p_A‖`,
//! `f_I = f_I,B` and `m_I = ½(n_I,B − n_I,A)`:
//!
//! * axial force `f_I·u`: > 0 the grasps stretch the object, < 0 they squeeze it;
//! * shear force `‖f_I − (f_I·u)·u‖`;
//! * twist `m_I·u` (torsion about the grasp line) and bending `‖m_I − (m_I·u)·u‖`.

use nalgebra::{SMatrix, SVector, Vector3};

/// The internal wrench of one instant (N, N·m).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InternalWrench {
    /// `‖f_I‖` (N).
    pub force_n: f64,
    /// `f_I·u` (N): > 0 stretch, < 0 squeeze.
    pub axial_n: f64,
    /// `‖f_I − (f_I·u)·u‖` (N).
    pub shear_n: f64,
    /// `‖m_I‖` (N·m).
    pub torque_nm: f64,
    /// `m_I·u` (N·m), torsion about the grasp line.
    pub twist_nm: f64,
    /// `‖m_I − (m_I·u)·u‖` (N·m).
    pub bending_nm: f64,
}

/// One grasp's wrench on the object: force and moment about its own grasp point (world frame).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GraspWrench {
    /// Grasp point (m).
    pub point: Vector3<f64>,
    /// Force on the object (N).
    pub force: Vector3<f64>,
    /// Moment on the object about `point` (N·m).
    pub moment: Vector3<f64>,
}

impl InternalWrench {
    /// The internal wrench of the grasp wrenches `a` and `b` (see the module docs). Never
    /// allocates; coincident grasp points give the decomposition about their common point.
    pub fn from_grasps(a: &GraspWrench, b: &GraspWrench) -> InternalWrench {
        let w_i = internal_part(a, b);
        let (f_a, n_a) = (w_i.fixed_rows::<3>(0), w_i.fixed_rows::<3>(3));
        let (f_b, n_b) = (w_i.fixed_rows::<3>(6), w_i.fixed_rows::<3>(9));
        debug_assert!(
            (f_a + f_b).norm() <= 1e-9 * (1.0 + f_b.norm()),
            "internal forces cancel"
        );
        let f: Vector3<f64> = f_b.into_owned();
        let m: Vector3<f64> = 0.5 * (n_b - n_a);
        let line = b.point - a.point;
        let norm = line.norm();
        let u = if norm > 0.0 {
            line / norm
        } else {
            Vector3::zeros()
        };
        let axial = f.dot(&u);
        let twist = m.dot(&u);
        InternalWrench {
            force_n: f.norm(),
            axial_n: axial,
            shear_n: (f - axial * u).norm(),
            torque_nm: m.norm(),
            twist_nm: twist,
            bending_nm: (m - twist * u).norm(),
        }
    }
}

/// `(I − G⁺G)·w`, with `G` about the midpoint of the grasp points.
fn internal_part(a: &GraspWrench, b: &GraspWrench) -> SVector<f64, 12> {
    let c = 0.5 * (a.point + b.point);
    let mut g = SMatrix::<f64, 6, 12>::zeros();
    for (k, p) in [a.point, b.point].iter().enumerate() {
        let r = p - c;
        let col = 6 * k;
        g.fixed_view_mut::<3, 3>(0, col).fill_with_identity();
        g.fixed_view_mut::<3, 3>(3, col + 3).fill_with_identity();
        g.fixed_view_mut::<3, 3>(3, col)
            .copy_from(&dualarm::spatial::skew(&r));
    }
    let mut w = SVector::<f64, 12>::zeros();
    w.fixed_rows_mut::<3>(0).copy_from(&a.force);
    w.fixed_rows_mut::<3>(3).copy_from(&a.moment);
    w.fixed_rows_mut::<3>(6).copy_from(&b.force);
    w.fixed_rows_mut::<3>(9).copy_from(&b.moment);
    let ggt = g * g.transpose();
    // G G^T = [[2I, S(r_a)^T + S(r_b)^T], [.., 2I + ...]] is positive definite (G has full row rank).
    let net = g * w;
    let share = match ggt.cholesky() {
        Some(ch) => g.transpose() * ch.solve(&net),
        None => SVector::<f64, 12>::zeros(),
    };
    w - share
}

/// Running maxima and RMS values of the internal force and torque magnitudes over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InternalWrenchStats {
    samples: usize,
    max_force: f64,
    max_torque: f64,
    sum_force2: f64,
    sum_torque2: f64,
}

/// The summary keys of the internal wrench (`summary.json`, physics runs only).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct InternalWrenchSummary {
    /// Largest `‖f_I‖` over every physics step (N).
    pub max_internal_force_n: f64,
    /// RMS of `‖f_I‖` over every physics step (N).
    pub rms_internal_force_n: f64,
    /// Largest `‖m_I‖` (N·m).
    pub max_internal_torque_nm: f64,
    /// RMS of `‖m_I‖` (N·m).
    pub rms_internal_torque_nm: f64,
}

impl InternalWrenchStats {
    /// Adds one sample.
    pub fn add(&mut self, w: &InternalWrench) {
        self.samples += 1;
        self.max_force = self.max_force.max(w.force_n);
        self.max_torque = self.max_torque.max(w.torque_nm);
        self.sum_force2 += w.force_n * w.force_n;
        self.sum_torque2 += w.torque_nm * w.torque_nm;
    }

    /// The maxima and RMS values so far (zeros before the first sample).
    pub fn summary(&self) -> InternalWrenchSummary {
        let n = self.samples.max(1) as f64;
        InternalWrenchSummary {
            max_internal_force_n: self.max_force,
            rms_internal_force_n: (self.sum_force2 / n).sqrt(),
            max_internal_torque_nm: self.max_torque,
            rms_internal_torque_nm: (self.sum_torque2 / n).sqrt(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    fn grasp(point: Vector3<f64>, force: Vector3<f64>, moment: Vector3<f64>) -> GraspWrench {
        GraspWrench {
            point,
            force,
            moment,
        }
    }

    fn near(a: &InternalWrench, b: &InternalWrench) -> bool {
        [
            (a.force_n, b.force_n),
            (a.axial_n, b.axial_n),
            (a.shear_n, b.shear_n),
            (a.torque_nm, b.torque_nm),
            (a.twist_nm, b.twist_nm),
            (a.bending_nm, b.bending_nm),
        ]
        .iter()
        .all(|(x, y)| (x - y).abs() < 1e-12)
    }

    #[test]
    fn a_weight_carried_half_by_each_grasp_is_not_internal() {
        let up = v(0.0, 0.0, 2.45);
        let w = InternalWrench::from_grasps(
            &grasp(v(0.3, -0.25, 0.4), up, Vector3::zeros()),
            &grasp(v(0.3, 0.25, 0.4), up, Vector3::zeros()),
        );
        assert!(near(&w, &InternalWrench::default()), "{w:?}");
    }

    #[test]
    fn a_squeeze_along_the_grasp_line_is_negative_axial_force() {
        // A pushes towards B (+y), B towards A (−y): 3 N of squeeze, nothing else.
        let w = InternalWrench::from_grasps(
            &grasp(v(0.0, 0.0, 0.0), v(0.0, 3.0, 0.0), Vector3::zeros()),
            &grasp(v(0.0, 2.0, 0.0), v(0.0, -3.0, 0.0), Vector3::zeros()),
        );
        let expect = InternalWrench {
            force_n: 3.0,
            axial_n: -3.0,
            ..Default::default()
        };
        assert!(near(&w, &expect), "{w:?}");
    }

    #[test]
    fn opposite_moments_about_the_grasp_line_are_twist() {
        let w = InternalWrench::from_grasps(
            &grasp(v(0.0, 0.0, 0.0), Vector3::zeros(), v(-0.7, 0.0, 0.0)),
            &grasp(v(1.0, 0.0, 0.0), Vector3::zeros(), v(0.7, 0.0, 0.0)),
        );
        let expect = InternalWrench {
            torque_nm: 0.7,
            twist_nm: 0.7,
            ..Default::default()
        };
        assert!(near(&w, &expect), "{w:?}");
    }

    #[test]
    fn the_internal_part_has_no_net_wrench_and_is_a_projection() {
        let a = grasp(v(0.1, -0.2, 0.3), v(1.0, -2.0, 0.3), v(0.2, 0.1, -0.4));
        let b = grasp(v(0.4, 0.3, 0.2), v(-0.5, 1.0, 2.0), v(0.0, 0.3, 0.1));
        let w_i = internal_part(&a, &b);
        let f = |k: usize| Vector3::new(w_i[k], w_i[k + 1], w_i[k + 2]);
        assert!((f(0) + f(6)).norm() < 1e-12);
        let moment = f(3) + f(9) + (a.point - b.point).cross(&f(0));
        assert!(moment.norm() < 1e-12, "net moment {moment}");
        let again = internal_part(&grasp(a.point, f(0), f(3)), &grasp(b.point, f(6), f(9)));
        assert!((again - w_i).norm() < 1e-12);
    }

    #[test]
    fn adding_a_load_share_leaves_the_internal_part() {
        let a = grasp(v(0.1, -0.2, 0.3), v(1.0, -2.0, 0.3), v(0.2, 0.1, -0.4));
        let b = grasp(v(0.4, 0.3, 0.2), v(-0.5, 1.0, 2.0), v(0.0, 0.3, 0.1));
        let load = v(3.0, 1.0, -7.0);
        let w1 = InternalWrench::from_grasps(&a, &b);
        let w2 = InternalWrench::from_grasps(
            &grasp(a.point, a.force + load, a.moment),
            &grasp(b.point, b.force + load, b.moment),
        );
        assert!(near(&w1, &w2), "{w1:?} vs {w2:?}");
    }

    #[test]
    fn stats_give_max_and_rms() {
        let mut s = InternalWrenchStats::default();
        assert_eq!(s.summary(), InternalWrenchSummary::default());
        for f in [3.0, 4.0] {
            s.add(&InternalWrench {
                force_n: f,
                torque_nm: f / 10.0,
                ..Default::default()
            });
        }
        let sum = s.summary();
        assert_eq!(sum.max_internal_force_n, 4.0);
        assert!((sum.rms_internal_force_n - (12.5f64).sqrt()).abs() < 1e-15);
        assert!((sum.max_internal_torque_nm - 0.4).abs() < 1e-15);
    }
}
