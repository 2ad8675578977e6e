//! The internal wrench of an object held by N ≥ 2 grasps: the part of the grasp wrenches that does
//! not accelerate the object (it squeezes or stretches, shears, twists and bends it).
//!
//! Grasp i applies to the object at its grasp point `p_i` the force `f_i` and the moment `n_i`
//! about `p_i` (world frame); `w = [f_1; n_1; …; f_N; n_N]` (6N). The grasp matrix
//! `G = [G_1 … G_N]` (6 × 6N) sums them into the net wrench about a reference point `c`:
//!
//! `G·w = Σ_i G_i·w_i = [Σ f_i; Σ n_i + (p_i − c) × f_i]`,  `G_i = [I 0; S(p_i − c) I]`,
//!
//! which, with gravity, accelerates the object. The load share is the minimum-norm
//! (Moore-Penrose) distribution of the net wrench over the grasps, `G⁺·G·w`, and the internal
//! wrench is the rest, its projection onto the null space of `G`:
//!
//! `w_I = (I − G⁺G)·w`,  `G⁺G = Gᵀ(GGᵀ)⁻¹G`,
//!
//! (Walker, Freeman and Marcus 1991; Erhart and Hirche 2015). It sums to no net wrench, does not
//! depend on the reference point `c` (changing `c` multiplies `G` by an invertible matrix on the
//! left), and is zero for a weight carried in equal shares by the grasps as forces (a bar held at
//! both ends, a tray at three corners, the weight at the grasps' centroid). Forces are in N,
//! moments in N·m: the norm takes 1 m as its length scale. The 6N × 6N projector is never formed:
//! `GGᵀ = Σ_i G_i·G_iᵀ` is 6 × 6 (one Cholesky solve `y = (GGᵀ)⁻¹·G·w`), and grasp i's share is
//! `G_iᵀ·y`.
//!
//! **Per grasp.** With `c` the centroid of the grasp points, `r_i = p_i − c` and the grasp's
//! direction `u_i = r_i/‖r_i‖` (outwards from the centroid; zero for a grasp at the centroid),
//! grasp i's internal force is `f_I,i` and its internal moment is taken about the centroid,
//! `m_I,i = n_I,i + r_i × f_I,i` (these sum to zero over the grasps):
//!
//! * axial force `f_I,i·u_i`: > 0 the grasp pulls the object outwards (stretch), < 0 it pushes it
//!   inwards (squeeze);
//! * shear force `‖f_I,i − (f_I,i·u_i)·u_i‖`;
//! * twist `m_I,i·u_i` (torsion about the grasp's direction) and bending
//!   `‖m_I,i − (m_I,i·u_i)·u_i‖`.
//!
//! With two grasps A and B, `c` is their midpoint, `u_B = −u_A = u` is the grasp line from A to B,
//! `f_I,B = −f_I,A` and `m_I,B = −m_I,A = ½(n_I,B − n_I,A)`: both grasps give the same six numbers,
//! the two-grasp decomposition (internal force `f_I = f_I,B`, moment `m_I = ½(n_I,B − n_I,A)`, the
//! grasp line `u`).
//!
//! **The object.** One set of six numbers for the object, [`InternalWrenches::object`]: the largest
//! magnitude over the grasps of each (`force_n`, `shear_n`, `torque_nm`, `bending_nm`), and the
//! signed value of largest magnitude of `axial_n` and `twist_nm`. With two grasps it is the
//! two-grasp decomposition above.

use nalgebra::{Cholesky, Matrix3, SMatrix, SVector, Vector3};

/// The internal wrench of one grasp, or of the object (N, N·m): see the module docs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InternalWrench {
    /// `‖f_I‖` (N).
    pub force_n: f64,
    /// `f_I·u` (N): > 0 stretch, < 0 squeeze.
    pub axial_n: f64,
    /// `‖f_I − (f_I·u)·u‖` (N).
    pub shear_n: f64,
    /// `‖m_I‖` (N·m), about the grasps' centroid.
    pub torque_nm: f64,
    /// `m_I·u` (N·m), torsion about the grasp's direction.
    pub twist_nm: f64,
    /// `‖m_I − (m_I·u)·u‖` (N·m).
    pub bending_nm: f64,
}

impl InternalWrench {
    /// The six numbers in the order of the log's columns
    /// ([`INTERNAL_COLUMNS`](crate::sim::log::INTERNAL_COLUMNS)): force, axial, shear, torque,
    /// twist, bending.
    pub fn values(&self) -> [f64; 6] {
        [
            self.force_n,
            self.axial_n,
            self.shear_n,
            self.torque_nm,
            self.twist_nm,
            self.bending_nm,
        ]
    }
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

/// The internal wrench of N grasps, computed in place: sized once for N, never allocates after.
#[derive(Clone, Debug, PartialEq)]
pub struct InternalWrenches {
    /// `w_I` per grasp: force and moment about the grasp point (world frame).
    internal: Vec<GraspWrench>,
    /// The six numbers per grasp.
    grasps: Vec<InternalWrench>,
    /// The object's six numbers.
    object: InternalWrench,
}

impl InternalWrenches {
    /// Zero internal wrench for `n` grasps.
    pub fn new(n: usize) -> InternalWrenches {
        InternalWrenches {
            internal: vec![GraspWrench::default(); n],
            grasps: vec![InternalWrench::default(); n],
            object: InternalWrench::default(),
        }
    }

    /// The number of grasps.
    pub fn len(&self) -> usize {
        self.grasps.len()
    }

    /// Whether there is no grasp.
    pub fn is_empty(&self) -> bool {
        self.grasps.is_empty()
    }

    /// Copies `other`'s figures (the same number of grasps) without allocating.
    pub fn copy_from(&mut self, other: &InternalWrenches) {
        debug_assert_eq!(self.len(), other.len());
        self.internal.copy_from_slice(&other.internal);
        self.grasps.copy_from_slice(&other.grasps);
        self.object = other.object;
    }

    /// Recomputes everything for the grasp wrenches `w` (one per grasp, in the order of
    /// [`InternalWrenches::new`]'s grasps; `w.len()` must be that number). Never allocates.
    pub fn update(&mut self, w: &[GraspWrench]) {
        debug_assert_eq!(w.len(), self.internal.len());
        let c = centroid(w);
        project(w, &c, &mut self.internal);
        let mut object = InternalWrench::default();
        for (k, (wi, out)) in self.internal.iter().zip(self.grasps.iter_mut()).enumerate() {
            let r = wi.point - c;
            let norm = r.norm();
            let u = if norm > 0.0 {
                r / norm
            } else {
                Vector3::zeros()
            };
            let f = wi.force;
            let m = wi.moment + r.cross(&f);
            let axial = f.dot(&u);
            let twist = m.dot(&u);
            *out = InternalWrench {
                force_n: f.norm(),
                axial_n: axial,
                shear_n: (f - axial * u).norm(),
                torque_nm: m.norm(),
                twist_nm: twist,
                bending_nm: (m - twist * u).norm(),
            };
            if k == 0 {
                object = *out;
            } else {
                object.force_n = object.force_n.max(out.force_n);
                object.shear_n = object.shear_n.max(out.shear_n);
                object.torque_nm = object.torque_nm.max(out.torque_nm);
                object.bending_nm = object.bending_nm.max(out.bending_nm);
                if out.axial_n.abs() > object.axial_n.abs() {
                    object.axial_n = out.axial_n;
                }
                if out.twist_nm.abs() > object.twist_nm.abs() {
                    object.twist_nm = out.twist_nm;
                }
            }
        }
        self.object = object;
    }

    /// The six numbers of each grasp (module docs), in the grasps' order.
    pub fn grasps(&self) -> &[InternalWrench] {
        &self.grasps
    }

    /// The object's six numbers: the largest over the grasps (module docs).
    pub fn object(&self) -> &InternalWrench {
        &self.object
    }

    /// `w_I` per grasp: the internal force and moment about the grasp point (world frame).
    pub fn internal_part(&self) -> &[GraspWrench] {
        &self.internal
    }
}

/// The centroid of the grasp points (not finite for none: there is nothing to compute then).
fn centroid(w: &[GraspWrench]) -> Vector3<f64> {
    let mut sum = Vector3::zeros();
    for g in w {
        sum += g.point;
    }
    sum / w.len() as f64
}

/// `out = (I − G⁺G)·w` with `G` about `c`: grasp i's share of the net wrench is `G_iᵀ·y`,
/// `y = (GGᵀ)⁻¹·G·w`, `G_i·G_iᵀ = [I S_iᵀ; S_i S_i·S_iᵀ + I]`, `G_iᵀ·y = [y_f − r_i × y_n; y_n]`.
fn project(w: &[GraspWrench], c: &Vector3<f64>, out: &mut [GraspWrench]) {
    let mut ggt = SMatrix::<f64, 6, 6>::zeros();
    let mut net = SVector::<f64, 6>::zeros();
    let (mut net_f, mut net_n) = (Vector3::zeros(), Vector3::zeros());
    for g in w {
        let r = g.point - c;
        let s = dualarm::spatial::skew(&r);
        let mut block = SMatrix::<f64, 6, 6>::identity();
        block.fixed_view_mut::<3, 3>(0, 3).copy_from(&s.transpose());
        block.fixed_view_mut::<3, 3>(3, 0).copy_from(&s);
        let ss: Matrix3<f64> = s * s.transpose();
        block
            .fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() + ss));
        ggt += block;
        net_f += g.force;
        net_n += g.moment + r.cross(&g.force);
    }
    net.fixed_rows_mut::<3>(0).copy_from(&net_f);
    net.fixed_rows_mut::<3>(3).copy_from(&net_n);
    // GGᵀ = Σ G_i·G_iᵀ is positive definite for one grasp or more (every G_i is invertible), so
    // the factorisation has no failure to handle: the unchecked one is the checked one's
    // arithmetic without its test, and gives NaN (never a panic, nor a wrench reported as all
    // internal) only for grasp data that are not finite or overflow, whose internal part is not
    // finite anyway.
    let y = Cholesky::new_unchecked(ggt).solve(&net);
    let (y_f, y_n): (Vector3<f64>, Vector3<f64>) = (
        y.fixed_rows::<3>(0).into_owned(),
        y.fixed_rows::<3>(3).into_owned(),
    );
    for (g, o) in w.iter().zip(out.iter_mut()) {
        let r = g.point - c;
        *o = GraspWrench {
            point: g.point,
            force: g.force - (y_f - r.cross(&y_n)),
            moment: g.moment - y_n,
        };
    }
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
        a.values()
            .iter()
            .zip(b.values())
            .all(|(x, y)| (x - y).abs() < 1e-12)
    }

    fn internal(w: &[GraspWrench]) -> InternalWrenches {
        let mut out = InternalWrenches::new(w.len());
        out.update(w);
        out
    }

    /// The object's internal wrench of two grasps.
    fn two(a: &GraspWrench, b: &GraspWrench) -> InternalWrench {
        *internal(&[*a, *b]).object()
    }

    /// The two-grasp decomposition as it was computed before N grasps (the 6×12 grasp matrix
    /// formed about the midpoint, `f_I = f_I,B`, `m_I = ½(n_I,B − n_I,A)`), kept as the reference
    /// the N-grasp code must reproduce.
    fn two_grasp_reference(a: &GraspWrench, b: &GraspWrench) -> InternalWrench {
        let c = 0.5 * (a.point + b.point);
        let mut g = SMatrix::<f64, 6, 12>::zeros();
        for (k, p) in [a.point, b.point].iter().enumerate() {
            let col = 6 * k;
            g.fixed_view_mut::<3, 3>(0, col).fill_with_identity();
            g.fixed_view_mut::<3, 3>(3, col + 3).fill_with_identity();
            g.fixed_view_mut::<3, 3>(3, col)
                .copy_from(&dualarm::spatial::skew(&(p - c)));
        }
        let mut w = SVector::<f64, 12>::zeros();
        w.fixed_rows_mut::<3>(0).copy_from(&a.force);
        w.fixed_rows_mut::<3>(3).copy_from(&a.moment);
        w.fixed_rows_mut::<3>(6).copy_from(&b.force);
        w.fixed_rows_mut::<3>(9).copy_from(&b.moment);
        let ch = (g * g.transpose()).cholesky().unwrap();
        let w_i = w - g.transpose() * ch.solve(&(g * w));
        let (n_a, f_b, n_b) = (
            w_i.fixed_rows::<3>(3).into_owned(),
            w_i.fixed_rows::<3>(6).into_owned(),
            w_i.fixed_rows::<3>(9).into_owned(),
        );
        let m: Vector3<f64> = 0.5 * (n_b - n_a);
        let line = b.point - a.point;
        let u = line / line.norm();
        let (axial, twist) = (f_b.dot(&u), m.dot(&u));
        InternalWrench {
            force_n: f_b.norm(),
            axial_n: axial,
            shear_n: (f_b - axial * u).norm(),
            torque_nm: m.norm(),
            twist_nm: twist,
            bending_nm: (m - twist * u).norm(),
        }
    }

    /// A small deterministic generator (SplitMix64) in [−1, 1).
    struct Draw(u64);

    impl Draw {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            2.0 * (((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64) - 1.0
        }

        fn vector(&mut self, scale: f64) -> Vector3<f64> {
            scale * v(self.next(), self.next(), self.next())
        }

        fn grasps(&mut self, n: usize) -> Vec<GraspWrench> {
            (0..n)
                .map(|_| grasp(self.vector(0.8), self.vector(5.0), self.vector(0.5)))
                .collect()
        }
    }

    /// `Σ f_i` and `Σ n_i + (p_i − c) × f_i`.
    fn net(w: &[GraspWrench], c: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
        w.iter()
            .fold((Vector3::zeros(), Vector3::zeros()), |(f, n), g| {
                (f + g.force, n + g.moment + (g.point - c).cross(&g.force))
            })
    }

    #[test]
    fn a_weight_carried_half_by_each_grasp_is_not_internal() {
        let up = v(0.0, 0.0, 2.45);
        let w = two(
            &grasp(v(0.3, -0.25, 0.4), up, Vector3::zeros()),
            &grasp(v(0.3, 0.25, 0.4), up, Vector3::zeros()),
        );
        assert!(near(&w, &InternalWrench::default()), "{w:?}");
    }

    #[test]
    fn a_weight_shared_by_three_grasps_is_not_internal() {
        // A tray at three corners, its weight (4.9 N) at their centroid, a third at each.
        let up = v(0.0, 0.0, 4.9 / 3.0);
        let w = internal(&[
            grasp(v(0.4, 0.0, 0.6), up, Vector3::zeros()),
            grasp(v(0.7, 0.0, 0.6), up, Vector3::zeros()),
            grasp(v(0.55, 0.15, 0.6), up, Vector3::zeros()),
        ]);
        for g in w.grasps().iter().chain([w.object()]) {
            assert!(near(g, &InternalWrench::default()), "{g:?}");
        }
    }

    #[test]
    fn a_squeeze_along_the_grasp_line_is_negative_axial_force() {
        // A pushes towards B (+y), B towards A (−y): 3 N of squeeze, nothing else.
        let w = two(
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
    fn a_squeeze_between_two_of_three_grasps_is_internal_and_the_third_feels_none() {
        // Grasps 1 and 2 push towards each other with 3 N along their line; grasp 3 does nothing.
        // The centroid is (1, 1, 0): grasp 1's direction is (−1, −1, 0)/√2, so its push along +x
        // is −3/√2 N of axial force (a squeeze) and 3/√2 N of shear, and about the centroid its
        // force has the moment (−1, −1, 0) × (3, 0, 0) = (0, 0, 3) N·m, about grasp 1's direction
        // no twist. Grasp 2 mirrors it.
        let w = [
            grasp(v(0.0, 0.0, 0.0), v(3.0, 0.0, 0.0), Vector3::zeros()),
            grasp(v(2.0, 0.0, 0.0), v(-3.0, 0.0, 0.0), Vector3::zeros()),
            grasp(v(1.0, 3.0, 0.0), Vector3::zeros(), Vector3::zeros()),
        ];
        let out = internal(&w);
        for (got, given) in out.internal_part().iter().zip(&w) {
            assert!((got.force - given.force).norm() < 1e-12, "{got:?}");
            assert!((got.moment - given.moment).norm() < 1e-12, "{got:?}");
        }
        let h = 3.0 / 2f64.sqrt();
        let squeezed = InternalWrench {
            force_n: 3.0,
            axial_n: -h,
            shear_n: h,
            torque_nm: 3.0,
            twist_nm: 0.0,
            bending_nm: 3.0,
        };
        assert!(near(&out.grasps()[0], &squeezed), "{:?}", out.grasps()[0]);
        assert!(near(&out.grasps()[1], &squeezed), "{:?}", out.grasps()[1]);
        assert!(near(&out.grasps()[2], &InternalWrench::default()));
        assert!(near(out.object(), &squeezed), "{:?}", out.object());
    }

    #[test]
    fn opposite_moments_about_the_grasp_line_are_twist() {
        let w = two(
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
    fn the_internal_part_has_no_net_wrench_is_a_projection_and_ignores_the_reference_point() {
        let mut draw = Draw(7);
        for n in 2..=5 {
            for _ in 0..20 {
                let w = draw.grasps(n);
                let out = internal(&w);
                let w_i = out.internal_part();
                let (f, m) = net(w_i, &draw.vector(1.0));
                assert!(f.norm() < 1e-12 && m.norm() < 1e-12, "net {f} {m}");
                // Projecting again changes nothing.
                let again = internal(w_i);
                for (x, y) in again.internal_part().iter().zip(w_i) {
                    assert!((x.force - y.force).norm() < 1e-12);
                    assert!((x.moment - y.moment).norm() < 1e-12);
                }
                // The rest, w − w_I, is in the row space of G: orthogonal to its null space (the
                // internal part of other wrenches at the same grasp points).
                let other: Vec<GraspWrench> = w
                    .iter()
                    .map(|g| grasp(g.point, draw.vector(5.0), draw.vector(0.5)))
                    .collect();
                let other = internal(&other);
                let dot: f64 = w
                    .iter()
                    .zip(w_i)
                    .zip(other.internal_part())
                    .map(|((g, gi), o)| {
                        (g.force - gi.force).dot(&o.force) + (g.moment - gi.moment).dot(&o.moment)
                    })
                    .sum();
                assert!(dot.abs() < 1e-10, "{dot}");
                // About another reference point: the same projection.
                let mut about = vec![GraspWrench::default(); n];
                project(&w, &draw.vector(2.0), &mut about);
                for (x, y) in about.iter().zip(w_i) {
                    assert!((x.force - y.force).norm() < 1e-11);
                    assert!((x.moment - y.moment).norm() < 1e-11);
                }
            }
        }
    }

    #[test]
    fn with_two_grasps_both_give_the_two_grasp_decomposition() {
        let mut draw = Draw(3);
        for _ in 0..200 {
            let w = draw.grasps(2);
            let expect = two_grasp_reference(&w[0], &w[1]);
            let out = internal(&w);
            for got in out.grasps().iter().chain([out.object()]) {
                for (x, y) in got.values().iter().zip(expect.values()) {
                    assert!(
                        (x - y).abs() <= 1e-12 * (1.0 + y.abs()),
                        "{got:?} vs {expect:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn adding_equal_load_shares_leaves_the_internal_part() {
        let mut draw = Draw(11);
        for n in 2..=4 {
            let w = draw.grasps(n);
            let load = v(3.0, 1.0, -7.0);
            let loaded: Vec<GraspWrench> = w
                .iter()
                .map(|g| grasp(g.point, g.force + load, g.moment))
                .collect();
            let (a, b) = (internal(&w), internal(&loaded));
            for (x, y) in a.grasps().iter().zip(b.grasps()) {
                assert!(near(x, y), "{x:?} vs {y:?}");
            }
        }
    }

    #[test]
    fn the_object_takes_the_largest_of_each_over_the_grasps() {
        let w = [
            grasp(v(0.0, 0.0, 0.0), v(3.0, 0.0, 0.0), Vector3::zeros()),
            grasp(v(2.0, 0.0, 0.0), v(-3.0, 0.0, 0.0), Vector3::zeros()),
            grasp(v(1.0, 3.0, 0.0), v(0.0, 1.0, 0.0), Vector3::zeros()),
            grasp(v(1.0, -3.0, 0.0), v(0.0, -1.0, 0.0), Vector3::zeros()),
        ];
        let out = internal(&w);
        let g = out.grasps();
        let largest = |f: fn(&InternalWrench) -> f64| g.iter().map(f).fold(0.0, f64::max);
        let o = out.object();
        assert_eq!(o.force_n, largest(|w| w.force_n));
        assert_eq!(o.shear_n, largest(|w| w.shear_n));
        assert_eq!(o.torque_nm, largest(|w| w.torque_nm));
        assert_eq!(o.axial_n.abs(), largest(|w| w.axial_n.abs()));
        assert!(g.iter().any(|w| w.axial_n == o.axial_n));
    }

    /// Grasp data that are not finite (a diverged physics step) give figures that are not finite,
    /// and nothing panics: the factorisation has no failure branch.
    #[test]
    fn a_grasp_that_is_not_finite_gives_figures_that_are_not() {
        let mut w = Draw(5).grasps(3);
        w[1].force.x = f64::NAN;
        let out = internal(&w);
        assert!(out.object().values().iter().any(|v| !v.is_finite()));
        w[1].force.x = 0.0;
        w[2].point.y = f64::INFINITY;
        let out = internal(&w);
        assert!(out.object().values().iter().any(|v| !v.is_finite()));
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
