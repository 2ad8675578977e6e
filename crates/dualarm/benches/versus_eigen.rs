//! Our control step against a careful C++/Eigen 3.4 implementation of the same job, measured the
//! same way (the job: `tests/core/eigen_job.rs`; the C++ side is not part of this repository).
//!
//! Each variant runs batches of `STEPS` calls over the 1024-configuration table (the index changes
//! at every call, so nothing is hoisted and every configuration is new to the warm starts), the
//! results summed into a sink. Per batch it records the thread CPU time (immune to time slicing by
//! other processes) and the wall time; the variants run in `ROUNDS` interleaved rounds so that slow
//! drifts of a shared machine hit all of them alike; one `RESULT` line per variant gives the median
//! and quartiles over the batches, in the format of the C++ harness:
//!
//! ```text
//! RESULT impl=LABEL variant=NAME median_ns=… min_ns=… p25_ns=… p75_ns=… wall_median_ns=… wall_min_ns=… batches=… steps_per_batch=…
//! ```
//!
//! `cargo bench -p dualarm --bench versus_eigen` (environment: `STEPS` [100000], `ROUNDS` [21],
//! `LABEL` [project], `ONLY` [all variants: a comma-separated list of names to run alone, for a
//! profiler]). The C++ harness runs the same table and prints the same lines; a script runs
//! both alternately, pinned to one core, and prints the ratios (README, "Performance").
//!
//! Variants: the control step of eq. (16) with each inverse (`damped`: our default, damping only
//! near singularities; `exact`; `dls`: constant damping λ = 0.01, the C++ DLS) and form (`paper`,
//! `exact_form`), with the paper's formulas (`log(R_d·Rᵀ)`, eq. 15's tanh towards the nearer
//! threshold) and, suffixed `_cpp`, with the C++ job's (`½·Σ rᵢ × r_dᵢ`, the cubic smoothstep
//! towards the range's centre: the same job as the C++ step, whose command it reproduces,
//! `tests/core/versus_eigen.rs`); everything of a step but its linear algebra (`front`, and
//! `front_cpp`); forward kinematics and the tool Jacobian of each arm (`fk_lwr7`, `fk_jaco6`) and of
//! both (`fk_both`).

#[path = "../tests/core/eigen_job.rs"]
mod eigen_job;

use std::hint::black_box;

use dualarm::controller::{Activation, Controller, JointLimit, RepulsionTarget};
use dualarm::kinematics::{KinematicsData, Rig, RigData};
use dualarm::linalg::{HierarchyForm, InverseMethod};
use dualarm::model::SerialChain;
use dualarm::spatial::{OrientationError, Pose};
use nalgebra::Matrix6xX;

use eigen_job::{Formulas, N, NA, TABLE};

/// Thread CPU time (ns).
fn cpu_ns() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec to write into; the clock id is a constant of the platform.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    1e9 * ts.tv_sec as f64 + ts.tv_nsec as f64
}

/// The sum of `values` with four accumulators: a checksum that keeps the results alive at the cost
/// of the C++ side's (Eigen sums fixed-size matrices with vectorised trees, not one serial chain of
/// additions, which for a 6×7 Jacobian would cost more than a joint of forward kinematics).
#[inline(always)]
fn checksum(values: &[f64]) -> f64 {
    let mut lanes = [0.0; 4];
    let mut chunks = values.chunks_exact(4);
    for chunk in &mut chunks {
        for (lane, v) in lanes.iter_mut().zip(chunk) {
            *lane += v;
        }
    }
    for (lane, v) in lanes.iter_mut().zip(chunks.remainder()) {
        *lane += v;
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3])
}

/// Wall time (ns) since the first call.
fn wall_ns(origin: std::time::Instant) -> f64 {
    origin.elapsed().as_secs_f64() * 1e9
}

/// One thing to time: called with one configuration (13 joint values), returns a number to sum.
trait Variant {
    fn name(&self) -> &'static str;
    fn call(&mut self, q: &[f64]) -> f64;
}

/// A full control step.
struct Step {
    name: &'static str,
    controller: Controller,
    out: [f64; N],
}

impl Step {
    fn new(
        name: &'static str,
        form: HierarchyForm,
        inverse: InverseMethod,
        formulas: Formulas,
    ) -> Step {
        Step {
            name,
            controller: eigen_job::controller_with(form, inverse, formulas),
            out: [0.0; N],
        }
    }
}

impl Variant for Step {
    fn name(&self) -> &'static str {
        self.name
    }
    #[inline(never)]
    fn call(&mut self, q: &[f64]) -> f64 {
        let status = self.controller.step(q, &mut self.out);
        let _ = black_box(status);
        checksum(&self.out)
    }
}

/// Forward kinematics and the tool Jacobian of one arm or both (as the C++ side: the sum of the
/// Jacobian's entries plus one position and one rotation entry, so that nothing is dead).
struct Kinematics {
    name: &'static str,
    /// (model, data, first joint in the configuration)
    arms: Vec<(SerialChain, KinematicsData, usize)>,
}

impl Kinematics {
    fn new(name: &'static str, which: &[usize]) -> Kinematics {
        let rig = eigen_job::rig();
        let arms = which
            .iter()
            .map(|&i| {
                let model = rig.arms()[i].model.clone();
                let data = KinematicsData::new(&model);
                (model, data, rig.offset(i))
            })
            .collect();
        Kinematics { name, arms }
    }
}

impl Variant for Kinematics {
    fn name(&self) -> &'static str {
        self.name
    }
    #[inline(never)]
    fn call(&mut self, q: &[f64]) -> f64 {
        let mut acc = 0.0;
        for (model, data, offset) in &mut self.arms {
            let n = model.dof();
            if data.update(model, &q[*offset..*offset + n]).is_err() {
                return f64::NAN;
            }
            let tool = data.base_from_tool();
            acc += checksum(data.jacobian_in_base().as_slice())
                + tool.translation.vector.x
                + tool.rotation.matrix()[(0, 1)];
        }
        acc
    }
}

/// Everything of a step but its linear algebra, as the C++ `front`: both arms' kinematics, the
/// relative pose and Jacobian `J_R`, both task errors and velocities, and the joint-limit term
/// `H·W·(q_T − q)`, through the public API, with the paper's formulas (`log(R_d·Rᵀ)`, eq. 13-15)
/// or the C++ job's.
struct Front {
    name: &'static str,
    orientation: OrientationError,
    activation: Activation,
    target: RepulsionTarget,
    rig: Rig,
    data: RigData,
    relative: Pose,
    master: Pose,
    limits: Vec<JointLimit>,
    relative_jacobian: Matrix6xX<f64>,
}

impl Front {
    fn new(name: &'static str, formulas: Formulas) -> Front {
        let rig = eigen_job::rig();
        let (relative, master) = eigen_job::targets(&rig);
        let (orientation, activation, target) = match formulas {
            Formulas::Paper => (
                OrientationError::Log,
                Activation::Smooth,
                RepulsionTarget::Threshold,
            ),
            Formulas::Cpp => (
                OrientationError::Cross,
                Activation::Cubic,
                RepulsionTarget::Centre,
            ),
        };
        Front {
            name,
            orientation,
            activation,
            target,
            data: RigData::new(&rig),
            relative_jacobian: Matrix6xX::zeros(N),
            limits: (0..N).map(eigen_job::joint_limit).collect(),
            rig,
            relative,
            master,
        }
    }
}

impl Variant for Front {
    fn name(&self) -> &'static str {
        self.name
    }
    #[inline(never)]
    fn call(&mut self, q: &[f64]) -> f64 {
        if self.data.update(&self.rig, q).is_err() {
            return f64::NAN;
        }
        let actual = self.data.relative_pose(0, 1);
        self.data
            .write_relative_jacobian(&self.rig, 0, 1, &actual, &mut self.relative_jacobian);
        let mut acc = checksum(self.relative_jacobian.as_slice());
        for (desired, actual, twist, gain) in [
            (
                &self.relative,
                &actual,
                eigen_job::RELATIVE_TWIST,
                eigen_job::RELATIVE_GAIN,
            ),
            (
                &self.master,
                self.data.world_from_tool(0),
                eigen_job::MASTER_TWIST,
                eigen_job::MASTER_GAIN,
            ),
        ] {
            let e_p = desired.translation.vector - actual.translation.vector;
            let e_o = self.orientation.of(&desired.rotation, &actual.rotation);
            for i in 0..3 {
                acc += (twist[i] + gain * e_p[i]) + (twist[3 + i] + gain * e_o[i]);
            }
        }
        for (limit, &q) in self.limits.iter().zip(q) {
            acc += limit
                .repulsion_towards(q, self.activation, self.target)
                .velocity;
        }
        acc
    }
}

struct Sample {
    cpu: f64,
    wall: f64,
}

fn time_batch(
    v: &mut dyn Variant,
    table: &[f64],
    steps: usize,
    sink: &mut f64,
    origin: std::time::Instant,
) -> Sample {
    let mut acc = 0.0;
    let (c0, w0) = (cpu_ns(), wall_ns(origin));
    for i in 0..steps {
        let k = i & (TABLE - 1);
        acc += v.call(black_box(&table[k * N..(k + 1) * N]));
    }
    let (w1, c1) = (wall_ns(origin), cpu_ns());
    *sink += acc;
    Sample {
        cpu: (c1 - c0) / steps as f64,
        wall: (w1 - w0) / steps as f64,
    }
}

/// The C++ harness's quantile: the sorted sample at `round(f·(len − 1))`.
fn quantile(values: &[f64], f: f64) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let index = ((f * (v.len() - 1) as f64 + 0.5) as usize).min(v.len() - 1);
    v[index]
}

fn env_or<T: std::str::FromStr>(key: &str, default: T) -> T {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let steps: usize = env_or("STEPS", 100_000).max(1);
    let rounds: usize = env_or("ROUNDS", 21).max(1);
    let label: String = env_or("LABEL", "project".to_string());
    let table = eigen_job::table();
    let damped = InverseMethod::DAMPED;
    let exact = InverseMethod::EXACT;
    let dls = InverseMethod::constant_damping(0.01);
    let (paper, exact_form) = (HierarchyForm::Paper, HierarchyForm::Exact);
    let (ours, cpp) = (Formulas::Paper, Formulas::Cpp);
    let mut variants: Vec<Box<dyn Variant>> = vec![
        Box::new(Step::new("damped_paper", paper, damped, ours)),
        Box::new(Step::new("exact_paper", paper, exact, ours)),
        Box::new(Step::new("dls_paper", paper, dls, ours)),
        Box::new(Step::new("damped_exact_form", exact_form, damped, ours)),
        Box::new(Step::new("exact_exact_form", exact_form, exact, ours)),
        Box::new(Step::new("damped_paper_cpp", paper, damped, cpp)),
        Box::new(Step::new("exact_paper_cpp", paper, exact, cpp)),
        Box::new(Step::new("dls_paper_cpp", paper, dls, cpp)),
        Box::new(Step::new("damped_exact_form_cpp", exact_form, damped, cpp)),
        Box::new(Step::new("exact_exact_form_cpp", exact_form, exact, cpp)),
        Box::new(Front::new("front", ours)),
        Box::new(Front::new("front_cpp", cpp)),
        Box::new(Kinematics::new("fk_both", &[0, 1])),
        Box::new(Kinematics::new("fk_lwr7", &[1])),
        Box::new(Kinematics::new("fk_jaco6", &[0])),
    ];
    debug_assert_eq!(NA, 6);
    // ONLY=name[,name…]: time these variants alone (for a profiler).
    if let Ok(only) = std::env::var("ONLY") {
        variants.retain(|v| only.split(',').any(|o| o == v.name()));
    }
    let origin = std::time::Instant::now();
    let mut sink = 0.0;
    for v in variants.iter_mut() {
        time_batch(v.as_mut(), &table, (steps / 10).max(1), &mut sink, origin);
    }
    let mut cpu = vec![Vec::new(); variants.len()];
    let mut wall = vec![Vec::new(); variants.len()];
    for _ in 0..rounds {
        for (i, v) in variants.iter_mut().enumerate() {
            let s = time_batch(v.as_mut(), &table, steps, &mut sink, origin);
            cpu[i].push(s.cpu);
            wall[i].push(s.wall);
        }
    }
    for (i, v) in variants.iter().enumerate() {
        println!(
            "RESULT impl={label} variant={} median_ns={:.1} min_ns={:.1} p25_ns={:.1} p75_ns={:.1} \
             wall_median_ns={:.1} wall_min_ns={:.1} batches={rounds} steps_per_batch={steps}",
            v.name(),
            quantile(&cpu[i], 0.5),
            quantile(&cpu[i], 0.0),
            quantile(&cpu[i], 0.25),
            quantile(&cpu[i], 0.75),
            quantile(&wall[i], 0.5),
            quantile(&wall[i], 0.0),
        );
    }
    println!("SINK {sink}");
}
