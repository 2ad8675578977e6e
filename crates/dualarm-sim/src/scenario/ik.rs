//! Inverse kinematics of one arm for the initial configuration: damped least squares iterated on
//! the arm's own geometric Jacobian, every iterate kept inside the joints' ranges. Allocates; runs
//! once, when a scenario is loaded.
//!
//! The error `e = [p_d − p; log(R_d·Rᵀ)]` (world frame) and the Jacobian are expressed in a frame F
//! (the world for arm A; A's tool frame for arm B, whose start follows from the relative pose) and
//! restricted to the rows of the task that will control the arm. Each iteration takes
//! `Δq = Jᵀ(JJᵀ + λ²I)⁻¹e` with `λ² = 10⁻⁴ + ‖e‖²·10⁻²` (Levenberg-Marquardt-like: strong damping
//! far away, quadratic convergence near the solution), scaled so that no joint moves more than
//! 0.2 rad per iteration. For a redundant arm the seed is also the preferred posture: each step adds
//! `N·(q_seed − q)/2`, with N the exact projector onto the Jacobian's null space (from its SVD), so
//! that the solve ends at the solution nearest to the seed rather than wherever the pose was first
//! met; the solve stops when both the pose error and that null-space step are negligible.
//!
//! The ranges (the model's, narrowed by a scenario's joint limits) are kept by projection: each
//! iterate is clamped into them, and a joint on an edge whose step would push it out is left out
//! of that iteration's Jacobian (its column zeroed, until no free joint pushes out), so that the
//! other joints do the work. A solve that ends on an edge with an error left (the solution from
//! that seed lies outside the ranges) is started again from [`RESTARTS`] other points of the
//! ranges, drawn by a fixed-seed generator (deterministic), still pulled towards the seed; of the
//! solutions they reach, the one nearest to the seed is the solution. A solve that never touches an edge takes exactly the
//! steps it took before the ranges were kept.

use nalgebra::{DMatrix, DVector, Matrix3};

use dualarm::kinematics::KinematicsData;
use dualarm::model::{JointRange, SerialChain};
use dualarm::random::Rng;
use dualarm::spatial::{orientation_error, Components, Pose};

/// The other starts tried when the solve from the seed ends on a range's edge.
pub const RESTARTS: usize = 16;

/// The seed of the generator of the other starts.
const RESTART_SEED: u64 = 0x1c0f_fee5;

/// The outcome of a failed solve.
#[derive(Clone, Debug, PartialEq)]
pub struct IkFailure {
    /// Iterations done (from the seed).
    pub iterations: usize,
    /// Remaining position error over the rows (m), from the seed.
    pub position_error: f64,
    /// Remaining orientation error over the rows (rad), from the seed.
    pub orientation_error: f64,
    /// The joints (from 0) on an edge of their range where the solve from the seed ended, with
    /// their values: empty when it ended inside the ranges (the pose is likely out of reach).
    pub at_edges: Vec<(usize, f64)>,
    /// The starts tried: 1 (the seed), or 1 + [`RESTARTS`] when the seed's ended on an edge.
    pub starts: usize,
}

/// Solves `world_from_base · base_from_tool(q) = target` over `rows` of the error expressed in the
/// frame with rotation `frame` (`R_{W←F}`), starting from `seed` (clamped into `ranges`), every
/// iterate inside `ranges` (one per joint, `lower ≤ upper`; infinite ends allowed). Converged when
/// the error over the rows is below 1e-11 (m and rad).
pub fn solve(
    model: &SerialChain,
    world_from_base: &Pose,
    target: &Pose,
    frame: &Matrix3<f64>,
    rows: Components,
    seed: &[f64],
    ranges: &[JointRange],
) -> Result<Vec<f64>, IkFailure> {
    debug_assert_eq!(ranges.len(), model.dof(), "one range per joint");
    debug_assert!(
        ranges.iter().all(|r| r.lower <= r.upper),
        "ranges are validated before the solve"
    );
    let problem = Problem {
        model,
        world_from_base,
        target,
        frame,
        rows,
        ranges,
    };
    let preferred: Vec<f64> = seed
        .iter()
        .zip(ranges)
        .map(|(s, r)| s.clamp(r.lower, r.upper))
        .collect();
    let mut failure = match problem.descend(&preferred, &preferred) {
        Ok(q) => return Ok(q),
        Err(f) => f,
    };
    if failure.at_edges.is_empty() {
        return Err(failure);
    }
    // Of the restarts' solutions, the one nearest to the seed (the first of equals): the seed
    // picks the branch and, for a redundant arm, the posture, as it does when its own solve ends.
    let nearest = restart_solutions(&problem, &preferred)
        .into_iter()
        .map(|q| (distance(&q, &preferred), q))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    match nearest {
        Some((_, q)) => Ok(q),
        None => {
            failure.starts = 1 + RESTARTS;
            Err(failure)
        }
    }
}

/// The solutions the [`RESTARTS`] starts (drawn by a fixed-seed generator inside the ranges)
/// converge to, pulled towards `preferred`, in the order of the starts.
fn restart_solutions(problem: &Problem<'_>, preferred: &[f64]) -> Vec<Vec<f64>> {
    let mut rng = Rng::new(RESTART_SEED);
    (0..RESTARTS)
        .map(|_| {
            problem
                .ranges
                .iter()
                .map(|r| restart(r, &mut rng))
                .collect::<Vec<f64>>()
        })
        .filter_map(|start| problem.descend(&start, preferred).ok())
        .collect()
}

/// The Euclidean distance of two joint vectors (rad or m).
fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// A start drawn in `range` (an infinite end: a turn beyond the other end, or [−π, π]).
fn restart(range: &JointRange, rng: &mut Rng) -> f64 {
    use std::f64::consts::{PI, TAU};
    let (lo, hi) = match (range.lower.is_finite(), range.upper.is_finite()) {
        (true, true) => (range.lower, range.upper),
        (true, false) => (range.lower, range.lower + TAU),
        (false, true) => (range.upper - TAU, range.upper),
        (false, false) => (-PI, PI),
    };
    rng.range(lo, hi).clamp(lo, hi)
}

/// One inverse-kinematics problem: the arm, the target, the rows and the ranges.
struct Problem<'a> {
    model: &'a SerialChain,
    world_from_base: &'a Pose,
    target: &'a Pose,
    frame: &'a Matrix3<f64>,
    rows: Components,
    ranges: &'a [JointRange],
}

impl Problem<'_> {
    /// The solve from `start`, pulled towards `preferred` in the null space.
    fn descend(&self, start: &[f64], preferred: &[f64]) -> Result<Vec<f64>, IkFailure> {
        const MAX_ITERATIONS: usize = 2000;
        let (model, rows, frame, ranges) = (self.model, self.rows, self.frame, self.ranges);
        let n = model.dof();
        let selected: Vec<usize> = (0..6).filter(|r| rows.contains_row(*r)).collect();
        let mut q = start.to_vec();
        let mut data = KinematicsData::new(model);
        let world_rot = self.world_from_base.rotation.matrix();
        // A solve held at an edge that no longer lowers its error is given up after STALL
        // iterations (it would not leave the edge).
        const STALL: usize = 100;
        let (mut best, mut since_best) = (f64::INFINITY, 0usize);
        let mut last = IkFailure {
            iterations: 0,
            position_error: f64::INFINITY,
            orientation_error: f64::INFINITY,
            at_edges: Vec::new(),
            starts: 1,
        };
        for iteration in 0..=MAX_ITERATIONS {
            if data.update(model, &q).is_err() {
                break;
            }
            let world_from_tool = self.world_from_base * data.base_from_tool();
            let e_p = frame
                .tr_mul(&(self.target.translation.vector - world_from_tool.translation.vector));
            let e_o = frame.tr_mul(&orientation_error(
                &self.target.rotation,
                &world_from_tool.rotation,
            ));
            let full = [e_p.x, e_p.y, e_p.z, e_o.x, e_o.y, e_o.z];
            let e = DVector::from_iterator(selected.len(), selected.iter().map(|&r| full[r]));
            last.iterations = iteration;
            last.position_error = rows.linear_norm(&e_p);
            last.orientation_error = rows.angular_norm(&e_o);
            let jb = data.jacobian_in_base();
            let mut j = DMatrix::<f64>::zeros(selected.len(), n);
            for c in 0..n {
                let col = jb.column(c);
                let v = frame.tr_mul(&(world_rot * nalgebra::Vector3::new(col[0], col[1], col[2])));
                let w = frame.tr_mul(&(world_rot * nalgebra::Vector3::new(col[3], col[4], col[5])));
                let full_col = [v.x, v.y, v.z, w.x, w.y, w.z];
                for (i, &r) in selected.iter().enumerate() {
                    j[(i, c)] = full_col[r];
                }
            }
            // The step with every joint free, then without those on an edge it pushes beyond,
            // until none does.
            let mut free = vec![true; n];
            let damping = 1e-4 + 1e-2 * e.norm_squared();
            let (dq, null_step) = loop {
                let Some((dq, null_step)) = step(&j, &e, &q, preferred, &free, damping) else {
                    return Err(self.failed(last, &q));
                };
                let mut blocked = false;
                for (c, (r, d)) in ranges.iter().zip(dq.iter()).enumerate() {
                    if free[c] && ((q[c] <= r.lower && *d < 0.0) || (q[c] >= r.upper && *d > 0.0)) {
                        free[c] = false;
                        blocked = true;
                    }
                }
                if !blocked {
                    break (dq, null_step);
                }
            };
            let converged = last.position_error < 1e-11 && last.orientation_error < 1e-11;
            if converged && null_step.amax() < 1e-10 {
                return Ok(q);
            }
            let error = e.norm();
            if error < best * (1.0 - 1e-9) {
                (best, since_best) = (error, 0);
            } else {
                since_best += 1;
                if since_best >= STALL && free.iter().any(|f| !f) && !converged {
                    break;
                }
            }
            if iteration == MAX_ITERATIONS {
                if converged {
                    return Ok(q);
                }
                break;
            }
            let mut dq = dq;
            let largest = dq.amax();
            if largest > 0.2 {
                dq *= 0.2 / largest;
            }
            for ((qi, d), r) in q.iter_mut().zip(dq.iter()).zip(ranges) {
                *qi = (*qi + d).clamp(r.lower, r.upper);
            }
        }
        Err(self.failed(last, &q))
    }

    /// `last` with the joints of `q` on an edge of their ranges.
    fn failed(&self, mut last: IkFailure, q: &[f64]) -> IkFailure {
        last.at_edges = q
            .iter()
            .zip(self.ranges)
            .enumerate()
            .filter(|(_, (v, r))| **v <= r.lower || **v >= r.upper)
            .map(|(c, (v, _))| (c, *v))
            .collect();
        last
    }
}

/// One damped least-squares step over the `free` joints (the others' columns and pulls zeroed):
/// the step and its part in the null space (the pull towards `preferred`), or `None` if the
/// damped Gram matrix does not factor.
fn step(
    j: &DMatrix<f64>,
    e: &DVector<f64>,
    q: &[f64],
    preferred: &[f64],
    free: &[bool],
    damping: f64,
) -> Option<(DVector<f64>, DVector<f64>)> {
    let n = q.len();
    let mut j = j.clone();
    for (c, _) in free.iter().enumerate().filter(|(_, f)| !**f) {
        j.column_mut(c).fill(0.0);
    }
    // The pull towards the preferred posture inside the null space (empty for a non-redundant
    // arm).
    let pull = DVector::from_iterator(
        n,
        preferred
            .iter()
            .zip(q)
            .zip(free)
            .map(|((s, qi), f)| if *f { 0.5 * (s - qi) } else { 0.0 }),
    );
    let svd = j.clone().svd(false, true);
    let mut null_step = pull.clone();
    if let Some(v_t) = &svd.v_t {
        let largest = svd.singular_values.max();
        for (k, sigma) in svd.singular_values.iter().enumerate() {
            if *sigma > 1e-6 * largest.max(1e-300) {
                let row = v_t.row(k).transpose();
                let along = row.dot(&pull);
                null_step -= row * along;
            }
        }
    }
    let rows = j.nrows();
    let gram = &j * j.transpose() + DMatrix::identity(rows, rows) * damping;
    let chol = gram.cholesky()?;
    let dq = j.transpose() * chol.solve(e) + &null_step;
    Some((dq, null_step))
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualarm::model::samples::planar as planar_chain;
    use dualarm::spatial::pose_from_xyz_rpy;

    #[test]
    fn planar_pose_is_reached_on_the_seeded_branch() {
        let model = planar_chain(&[1.0, 1.0, 0.5]);
        let base = pose_from_xyz_rpy([0.5, -0.2, 0.0], [0.0, 0.0, 0.3]);
        let target = pose_from_xyz_rpy([1.0, 1.5, 0.0], [0.0, 0.0, 0.7]);
        for seed in [[0.5, 1.0, -0.5], [1.5, -1.0, 0.5]] {
            let q = solve(
                &model,
                &base,
                &target,
                &Matrix3::identity(),
                Components::PLANAR,
                &seed,
                &[JointRange::UNBOUNDED; 3],
            )
            .unwrap();
            let mut data = KinematicsData::new(&model);
            data.update(&model, &q).unwrap();
            let reached = base * data.base_from_tool();
            assert!((reached.translation.vector - target.translation.vector).norm() < 1e-10);
            assert!(q[1].signum() == seed[1].signum(), "{q:?} from {seed:?}");
        }
    }

    #[test]
    fn out_of_reach_fails_with_the_remaining_error() {
        let model = planar_chain(&[1.0, 1.0, 0.5]);
        let target = pose_from_xyz_rpy([4.0, 0.0, 0.0], [0.0; 3]);
        let failure = solve(
            &model,
            &Pose::identity(),
            &target,
            &Matrix3::identity(),
            Components::PLANAR,
            &[0.1, 0.1, 0.1],
            &[JointRange::UNBOUNDED; 3],
        )
        .unwrap_err();
        assert!(failure.position_error > 1.0, "{failure:?}");
        assert!(
            failure.at_edges.is_empty() && failure.starts == 1,
            "{failure:?}"
        );
    }

    fn reached(model: &SerialChain, q: &[f64]) -> Pose {
        let mut data = KinematicsData::new(model);
        data.update(model, q).unwrap();
        *data.base_from_tool()
    }

    // Defect: the solve ignored the joint ranges, so a seed on the elbow-down side gave an
    // elbow-down start even where the ranges allow only elbow up (the scenario was then refused,
    // or with narrowed limits the arm started beyond them).
    #[test]
    fn the_solution_keeps_to_the_ranges_when_the_seed_branch_lies_outside() {
        let model = planar_chain(&[1.0, 1.0, 0.5]);
        let target = pose_from_xyz_rpy([1.2, 1.0, 0.0], [0.0, 0.0, 0.4]);
        let seed = [0.9, -1.2, 0.6];
        let unbounded = [JointRange::UNBOUNDED; 3];
        let free = solve(
            &model,
            &Pose::identity(),
            &target,
            &Matrix3::identity(),
            Components::PLANAR,
            &seed,
            &unbounded,
        )
        .unwrap();
        assert!(free[1] < 0.0, "the seed's branch is elbow down: {free:?}");
        let elbow_up = JointRange {
            lower: 0.05,
            upper: 3.0,
        };
        let ranges = [JointRange::UNBOUNDED, elbow_up, JointRange::UNBOUNDED];
        let q = solve(
            &model,
            &Pose::identity(),
            &target,
            &Matrix3::identity(),
            Components::PLANAR,
            &seed,
            &ranges,
        )
        .unwrap();
        assert!(elbow_up.contains(q[1]), "{q:?}");
        let tool = reached(&model, &q);
        assert!((tool.translation.vector - target.translation.vector).norm() < 1e-10);
        // Deterministic: the same solution again.
        let again = solve(
            &model,
            &Pose::identity(),
            &target,
            &Matrix3::identity(),
            Components::PLANAR,
            &seed,
            &ranges,
        )
        .unwrap();
        assert_eq!(q, again);
    }

    #[test]
    fn a_pose_out_of_the_ranges_fails_on_their_edge_after_the_restarts() {
        let model = planar_chain(&[1.0, 1.0, 0.5]);
        // Both branches of this pose need q1 far from 0.
        let target = pose_from_xyz_rpy([0.0, 2.0, 0.0], [0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let narrow = JointRange {
            lower: -0.1,
            upper: 0.1,
        };
        let ranges = [narrow, JointRange::UNBOUNDED, JointRange::UNBOUNDED];
        let failure = solve(
            &model,
            &Pose::identity(),
            &target,
            &Matrix3::identity(),
            Components::PLANAR,
            &[0.0, 0.5, 0.5],
            &ranges,
        )
        .unwrap_err();
        assert_eq!(failure.starts, 1 + RESTARTS, "{failure:?}");
        assert_eq!(failure.at_edges.len(), 1, "{failure:?}");
        assert_eq!(failure.at_edges[0].0, 0, "{failure:?}");
        assert_eq!(failure.at_edges[0].1, 0.1, "{failure:?}");
        assert!(failure.position_error > 1e-3, "{failure:?}");
    }

    // The restarts reach several solutions of a redundant arm (a 3R on a position; its continuous
    // joints may also end a turn apart): the one nearest to the seed is taken, not the first
    // found (here 3.9 rad from the seed instead of 6.1).
    #[test]
    fn of_the_restarts_solutions_the_nearest_to_the_seed_is_taken() {
        use dualarm::spatial::Component;
        let model = planar_chain(&[1.0, 1.0, 0.5]);
        let target = pose_from_xyz_rpy([-0.49124429076473675, -1.5920442731371316, 0.0], [0.0; 3]);
        let rows = Components::from_list(&[Component::X, Component::Y]);
        let seed = [-0.21227801642891775, 0.2764982209706828, 1.7764955778672373];
        let ranges = [
            JointRange::UNBOUNDED,
            JointRange {
                lower: 0.2643779027149773,
                upper: 1.0201456996215534,
            },
            JointRange::UNBOUNDED,
        ];
        let problem = Problem {
            model: &model,
            world_from_base: &Pose::identity(),
            target: &target,
            frame: &Matrix3::identity(),
            rows,
            ranges: &ranges,
        };
        // The seed's own solve ends on an edge: the restarts run.
        let failure = problem.descend(&seed, &seed).unwrap_err();
        assert!(!failure.at_edges.is_empty(), "{failure:?}");
        let all = restart_solutions(&problem, &seed);
        let distances: Vec<f64> = all.iter().map(|s| distance(s, &seed)).collect();
        let nearest = distances.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(distances[0] > nearest + 1.0, "{distances:?}");
        let q = solve(
            &model,
            &Pose::identity(),
            &target,
            &Matrix3::identity(),
            rows,
            &seed,
            &ranges,
        )
        .unwrap();
        assert_eq!(distance(&q, &seed), nearest, "{q:?} among {all:?}");
        assert!(ranges[1].contains(q[1]));
        let tool = reached(&model, &q);
        assert!((tool.translation.vector - target.translation.vector).norm() < 1e-10);
    }
}
