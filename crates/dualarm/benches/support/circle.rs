//! A closed loop for the benchmarks: each call moves the master's target one control period along
//! a circle, steps the controller and integrates the command, so that every step sees a new
//! configuration near the last one (as a real loop does: warm starts track, nothing repeats), and
//! the state stays bounded however many steps a benchmark runs.

use std::f64::consts::TAU;

use dualarm::controller::{Controller, StepStatus, TaskId};
use dualarm::spatial::{Pose, Twist};

/// The control period (s).
pub const PERIOD_S: f64 = 1e-3;

/// The master's target circles its start in the world's x-y plane.
#[derive(Clone)]
pub struct CircleLoop {
    pub controller: Controller,
    pub master: TaskId,
    pub q: Vec<f64>,
    qdot: Vec<f64>,
    centre: Pose,
    radius_m: f64,
    /// Steps per revolution.
    steps: usize,
    step: usize,
}

impl CircleLoop {
    /// A loop from `q` with the master's target starting at `start` (its pose at `q`), on a circle
    /// of `radius_m` run once every `steps` periods.
    pub fn new(
        controller: Controller,
        master: TaskId,
        q: Vec<f64>,
        start: Pose,
        radius_m: f64,
        steps: usize,
    ) -> CircleLoop {
        let mut centre = start;
        centre.translation.vector.x -= radius_m;
        CircleLoop {
            qdot: vec![0.0; q.len()],
            controller,
            master,
            q,
            centre,
            radius_m,
            steps,
            step: 0,
        }
    }

    /// One control period: the new target and feed-forward, the step, the integration.
    #[inline(always)]
    pub fn tick(&mut self) -> StepStatus {
        let omega = TAU / (self.steps as f64 * PERIOD_S);
        let phase = TAU * (self.step % self.steps) as f64 / self.steps as f64;
        let (s, c) = phase.sin_cos();
        let mut target = self.centre;
        target.translation.vector.x += self.radius_m * c;
        target.translation.vector.y += self.radius_m * s;
        let v = self.radius_m * omega;
        let twist = Twist::new(-v * s, v * c, 0.0, 0.0, 0.0, 0.0);
        let _ = self
            .controller
            .set_pose_target(self.master, &target, &twist);
        let status = self.controller.step(&self.q, &mut self.qdot);
        for (q, v) in self.q.iter_mut().zip(&self.qdot) {
            *q += v * PERIOD_S;
        }
        self.step += 1;
        status
    }
}
