//! A scenario in words: what `dualarm check` and Python's `Scenario.describe()` print.

use std::fmt::Write as _;

use dualarm::controller::{Controller, PriorityMode, Task, TaskKind};
use dualarm::kinematics::Rig;
use dualarm::range::round_significant;

use crate::scenario::Scenario;
#[cfg(doc)]
use crate::sim::Simulation;

/// What `dualarm check` prints for `scenario` run by `controller`: the file, the run, the arms in
/// stacked order, the stack level by level, the joint limits, the hard bounds and the claims, one
/// item per line ([`Simulation::describe`]).
pub fn describe(scenario: &Scenario, controller: &Controller) -> String {
    let rig = controller.rig();
    let mut out = String::new();
    let _ = writeln!(out, "{}: valid", scenario.path.display());
    let _ = writeln!(
        out,
        "run {}: {} s at Δt = {} s ({} periods), {} robots, a log row every {} steps",
        scenario.name,
        scenario.duration_s,
        scenario.period_s,
        scenario.steps,
        scenario.response.name(),
        scenario.log_every_steps
    );
    let _ = writeln!(out, "arms ({} joints, stacked in this order):", rig.dof());
    for (i, arm) in rig.arms().iter().enumerate() {
        let joints = rig.joints(i);
        // The start as the run takes it (given, or solved by inverse kinematics), rounded.
        let start: Vec<String> = scenario.initial_joints[joints.clone()]
            .iter()
            .map(|q| format!("{}", (q * 1e4).round() / 1e4 + 0.0))
            .collect();
        let _ = writeln!(
            out,
            "  {}: {}, {} joints, q[{}..{}]{}, starts at [{}]",
            rig.name(i).unwrap_or("?"),
            arm.model.name(),
            arm.model.dof(),
            joints.start,
            joints.end,
            if i == scenario.master { ", master" } else { "" },
            start.join(", ")
        );
    }
    let config = controller.config();
    let _ = writeln!(
        out,
        "stack: {} form, {} inverse, speed bound {} rad/s",
        config.form.name(),
        config.inverse.name(),
        config.max_joint_speed
    );
    // Levels numbered as the file numbers them (from 2 without relative tasks).
    let first = *scenario.levels().start();
    for (level, tasks) in config.levels.iter().enumerate() {
        for task in tasks {
            let _ = writeln!(
                out,
                "  level {}: {} ({}), {}",
                first + level,
                task.name,
                what(rig, &task.kind),
                rows(task)
            );
        }
    }
    match &config.joint_limits {
        Some(term) if term.limits.iter().any(Option::is_some) => {
            let priority = match &term.priority {
                PriorityMode::Auto => {
                    format!("automatic (at the start: {})", controller.promotion_name())
                }
                _ => controller.promotion_name(),
            };
            let _ = writeln!(
                out,
                "joint limits: {} activation, promotion {}",
                term.activation.name(),
                priority
            );
            for (index, limit) in term.limits.iter().enumerate() {
                if let Some(limit) = limit {
                    let _ = writeln!(
                        out,
                        "  {}: [{}, {}], thresholds [{}, {}], gain {}",
                        joint_name(rig, index),
                        num(limit.lower),
                        num(limit.upper),
                        num(limit.lower_threshold),
                        num(limit.upper_threshold),
                        num(limit.gain)
                    );
                }
            }
        }
        _ => {
            let _ = writeln!(out, "joint limits: none");
        }
    }
    match &config.bounds {
        None => {
            let _ = writeln!(out, "hard bounds: off");
        }
        Some(bounds) => {
            let accelerated = bounds
                .joints
                .iter()
                .filter(|j| j.max_acceleration.is_finite())
                .count();
            let speeds = bounds.joints.iter().map(|j| j.max_velocity);
            let slowest = speeds.clone().fold(f64::INFINITY, f64::min);
            let fastest = speeds.fold(0.0, f64::max);
            let speeds = if slowest == fastest {
                format!("speed bound {} rad/s", num(slowest))
            } else {
                format!("speed bounds {} to {} rad/s", num(slowest), num(fastest))
            };
            let _ =
                writeln!(
                out,
                "hard bounds: on, {} joints, {speeds}, {} with an acceleration bound, latency {} \
                 periods{}",
                bounds.joints.len(),
                accelerated,
                bounds.latency_periods,
                if bounds.max_scale_rise_per_s.is_finite() {
                    format!(", scales rise at most {}/s", num(bounds.max_scale_rise_per_s))
                } else {
                    String::new()
                }
            );
        }
    }
    if scenario.expectations.is_empty() {
        let _ = writeln!(out, "claims: none");
    } else {
        let ids: Vec<&str> = scenario
            .expectations
            .iter()
            .map(|e| e.id.as_str())
            .collect();
        let _ = writeln!(
            out,
            "claims ({}, checked by `dualarm reproduce`): {}",
            ids.len(),
            ids.join(", ")
        );
    }
    out
}

/// `x` to nine significant digits, in its shortest form (`0.15`, not `0.15000000000000002`).
fn num(x: f64) -> f64 {
    round_significant(x, 9)
}

/// A task's kind in words, with its arms' names.
fn what(rig: &Rig, kind: &TaskKind) -> String {
    let name = |i: usize| rig.name(i).unwrap_or("?").to_string();
    match kind {
        TaskKind::RelativePose { arm, reference } => {
            format!("{}'s tool in {}'s tool frame", name(*arm), name(*reference))
        }
        TaskKind::ToolPose { arm } => format!("{}'s tool in the world", name(*arm)),
        TaskKind::Posture { joints } => {
            let names: Vec<String> = joints.iter().map(|&j| joint_name(rig, j)).collect();
            format!("posture of {}", names.join(", "))
        }
        _ => "a task of another kind".to_string(),
    }
}

/// A task's rows: how many, and the components of a pose task.
fn rows(task: &Task) -> String {
    let count = match &task.kind {
        TaskKind::Posture { joints } => joints.len(),
        _ => task.components.count(),
    };
    let plural = if count == 1 { "row" } else { "rows" };
    match &task.kind {
        TaskKind::Posture { .. } => format!("{count} {plural}"),
        _ => format!("{count} {plural} {}", task.components),
    }
}

/// `arm.joint` (joints counted from 1, as in scenario files) of stacked joint `index`.
fn joint_name(rig: &Rig, index: usize) -> String {
    match rig.arm_of_joint(index) {
        Some((arm, joint)) => format!("{}.{}", rig.name(arm).unwrap_or("?"), joint + 1),
        None => format!("q[{index}]"),
    }
}
