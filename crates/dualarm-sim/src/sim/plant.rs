//! The simulated robots: the joint state and how it responds to a commanded joint velocity over
//! one control period ([`crate::scenario::RobotResponse`]). Sized once; never allocates per step.

use crate::scenario::{ArmHardware, RobotResponse};
use dualarm::random::Rng;

/// Per-joint parameters of the hardware model, `[A; B]`.
#[derive(Clone, Debug)]
struct Hardware {
    time_constant: Vec<f64>,
    /// `e^{−Δt/τ}` per joint (0 when τ = 0).
    decay: Vec<f64>,
    delay: Vec<usize>,
    max_velocity: Vec<f64>,
    noise_std: Vec<f64>,
    /// Ring of the last `max_delay + 1` commands, row-major (rows of n).
    history: Vec<f64>,
    rows: usize,
    rng: Rng,
    noisy: bool,
}

/// Both arms' joint state and response model.
#[derive(Clone, Debug)]
pub struct Plant {
    n: usize,
    period_s: f64,
    /// Actual joint velocities (rad/s), `[A; B]`.
    velocity: Vec<f64>,
    hardware: Option<Hardware>,
    step: usize,
}

impl Plant {
    /// A plant for arms of `joints[i]` joints each (stacked in that order), control period
    /// `period_s`.
    pub fn new(response: &RobotResponse, joints: &[usize], period_s: f64) -> Plant {
        let n = joints.iter().sum();
        let hardware = match response {
            // The physics response has its own plant (`crate::sim::mujoco`).
            RobotResponse::Ideal | RobotResponse::Mujoco(_) => None,
            RobotResponse::Hardware(h) => {
                let per_joint = |f: &dyn Fn(&ArmHardware, usize) -> f64| -> Vec<f64> {
                    h.arms
                        .iter()
                        .zip(joints)
                        .flat_map(|(arm, &n)| (0..n).map(move |i| f(arm, i)))
                        .collect()
                };
                let time_constant = per_joint(&|a, _| a.time_constant_s);
                let decay = time_constant
                    .iter()
                    .map(|&tau| {
                        if tau > 0.0 {
                            (-period_s / tau).exp()
                        } else {
                            0.0
                        }
                    })
                    .collect();
                let delay: Vec<usize> = h
                    .arms
                    .iter()
                    .zip(joints)
                    .flat_map(|(arm, &n)| std::iter::repeat_n(arm.delay_periods, n))
                    .collect();
                let rows = delay.iter().copied().max().unwrap_or(0) + 1;
                let noise_std = per_joint(&|a, _| a.noise_std);
                Some(Hardware {
                    time_constant,
                    decay,
                    delay,
                    max_velocity: per_joint(&|a, i| a.max_joint_velocity[i]),
                    noisy: noise_std.iter().any(|s| *s > 0.0),
                    noise_std,
                    history: vec![0.0; rows * n],
                    rows,
                    rng: Rng::new(h.seed),
                })
            }
        };
        Plant {
            n,
            period_s,
            velocity: vec![0.0; n],
            hardware,
            step: 0,
        }
    }

    /// Whether the controller sees the exact joint positions.
    pub fn exact_sensing(&self) -> bool {
        self.hardware.as_ref().is_none_or(|h| !h.noisy)
    }

    /// The actual joint velocities of the last period (rad/s).
    pub fn velocity(&self) -> &[f64] {
        &self.velocity
    }

    /// What the joint sensors report for the true positions `q`.
    pub fn measure(&mut self, q: &[f64], out: &mut [f64]) {
        out.copy_from_slice(q);
        if let Some(h) = &mut self.hardware {
            if h.noisy {
                for (o, s) in out.iter_mut().zip(&h.noise_std) {
                    if *s > 0.0 {
                        *o += s * h.rng.normal();
                    }
                }
            }
        }
    }

    /// Applies `command` (rad/s) over one period, updating the true positions `q`.
    pub fn advance(&mut self, command: &[f64], q: &mut [f64]) {
        let dt = self.period_s;
        match &mut self.hardware {
            None => {
                for ((qi, vi), &u) in q.iter_mut().zip(self.velocity.iter_mut()).zip(command) {
                    *qi += u * dt;
                    *vi = u;
                }
            }
            Some(h) => {
                let n = self.n;
                let row = self.step % h.rows;
                h.history[row * n..(row + 1) * n].copy_from_slice(command);
                for (i, qi) in q.iter_mut().enumerate().take(n) {
                    let d = h.delay[i];
                    let applied = if self.step >= d {
                        h.history[((self.step - d) % h.rows) * n + i]
                    } else {
                        0.0
                    };
                    let u = applied.clamp(-h.max_velocity[i], h.max_velocity[i]);
                    let v = self.velocity[i];
                    let tau = h.time_constant[i];
                    if tau > 0.0 {
                        let e = h.decay[i];
                        *qi += u * dt + (v - u) * tau * (1.0 - e);
                        self.velocity[i] = u + (v - u) * e;
                    } else {
                        *qi += u * dt;
                        self.velocity[i] = u;
                    }
                }
            }
        }
        self.step += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::HardwareResponse;

    fn hardware(tau: f64, delay: usize, vmax: f64) -> RobotResponse {
        let arm = |n| ArmHardware {
            time_constant_s: tau,
            delay_periods: delay,
            max_joint_velocity: vec![vmax; n],
            noise_std: 0.0,
        };
        RobotResponse::Hardware(HardwareResponse {
            seed: 1,
            arms: vec![arm(1), arm(1)],
        })
    }

    #[test]
    fn ideal_integrates_exactly() {
        let mut p = Plant::new(&RobotResponse::Ideal, &[1, 1], 0.01);
        let mut q = [0.0, 1.0];
        p.advance(&[1.0, -2.0], &mut q);
        assert_eq!(q, [0.01, 0.98]);
    }

    #[test]
    fn lag_matches_the_exponential_solution() {
        let (tau, dt) = (0.1, 0.01);
        let mut p = Plant::new(&hardware(tau, 0, f64::INFINITY), &[1, 1], dt);
        let mut q = [0.0, 0.0];
        for _ in 0..100 {
            p.advance(&[1.0, 1.0], &mut q);
        }
        let t: f64 = 1.0;
        let expect = t - tau * (1.0 - (-t / tau).exp());
        assert!((q[0] - expect).abs() < 1e-12, "{} vs {expect}", q[0]);
        assert!((p.velocity()[0] - (1.0 - (-t / tau).exp())).abs() < 1e-12);
    }

    #[test]
    fn delay_and_saturation() {
        let mut p = Plant::new(&hardware(0.0, 2, 0.5), &[1, 1], 1.0);
        let mut q = [0.0, 0.0];
        p.advance(&[1.0, 0.2], &mut q);
        p.advance(&[1.0, 0.2], &mut q);
        assert_eq!(q, [0.0, 0.0]);
        p.advance(&[1.0, 0.2], &mut q);
        assert_eq!(q, [0.5, 0.2]);
    }
}
