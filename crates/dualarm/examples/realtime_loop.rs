//! A fixed-rate control loop with no file format: the rig and the stack built in code, `step` at
//! 1 kHz against a stand-in for the robots (the command integrated over each period), the status
//! printed once a second.
//!
//! The paper's experiment: the Jaco (arm `a`, the master) moves its tool 2 cm along +x and back
//! while the LWR 4+ (arm `b`) keeps the relative pose; q_A3 and q_B1 have the limits of Table 4.
//! Hard joint bounds (`JointBounds`: the models' ranges and speed limits, 1 rad/s at most, an
//! acceleration bound of 20 rad/s²) guarantee that no command crosses them; the soft repulsion of
//! the paper keeps the joints away from them.
//!
//! `cargo run --release -p dualarm --example realtime_loop`

use std::f64::consts::PI;
use std::time::{Duration, Instant};

use dualarm::controller::{
    Controller, CooperativeConfig, JointBound, JointBounds, JointLimit, StepOutcome,
};
use dualarm::kinematics::{Arm, Rig, RigData};
use dualarm::linalg::HierarchyForm;
use dualarm::model::samples;
use dualarm::spatial::{pose_from_xyz_rpy, Twist};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Built once (allocates): the rig, the stack, the buffers.
    let rig = Rig::new(vec![
        (
            "a".into(),
            Arm {
                model: samples::jaco2_j2n6s300(),
                world_from_base: pose_from_xyz_rpy([0.0; 3], [0.0; 3]),
            },
        ),
        (
            "b".into(),
            Arm {
                model: samples::lwr4plus(),
                world_from_base: pose_from_xyz_rpy([1.48, 0.0, 0.0], [0.0, 0.0, PI]),
            },
        ),
    ])?;
    let mut config = CooperativeConfig::new(&rig, 0);
    config.joint_limits[2] = Some(JointLimit::symmetric_band(0.1, 0.59, 0.05, 20.0));
    config.joint_limits[6] = Some(JointLimit::symmetric_band(0.1, 0.88, 0.05, 20.0));
    config.max_joint_speed = 1.0; // rad/s: this loop's safety bound
                                  // The exact form meets the tool task too; the paper's form (the default) lags behind it.
    config.hierarchy = HierarchyForm::Exact;
    // Hard bounds for a 1 kHz loop: positions from the models' ranges, speeds at most 1 rad/s, and
    // no joint's command changing by more than 20 rad/s² · 1 ms from one period to the next.
    let mut bounds = JointBounds::from_rig(&rig, 0.001, 1.0);
    for joint in &mut bounds.joints {
        *joint = JointBound {
            max_acceleration: 20.0,
            ..*joint
        };
    }
    config.bounds = Some(bounds);
    let mut controller = Controller::new(&rig, config.stack(&rig)?)?;
    let relative = controller.task_id("relative_b").ok_or("no relative task")?;
    let tool = controller.task_id("tool_a").ok_or("no tool task")?;

    // The experiment's start (Kinova angles, KUKA axis angles).
    let mut q = vec![
        -2.8633, 3.4293, 0.4192, 1.4803, 1.8250, -2.0283, // Jaco
        0.49, -0.9738, -0.5587, 1.1097, -0.1147, 0.4614, 0.5572, // LWR 4+
    ];
    let mut data = RigData::new(&rig);
    data.update(&rig, &q)?;
    controller.set_pose_target(relative, &data.relative_pose(0, 1), &Twist::zeros())?;
    let start = *data.world_from_tool(0);

    // The loop: no allocation from here on.
    let period = Duration::from_millis(1);
    let dt = period.as_secs_f64();
    let mut qdot = vec![0.0; rig.dof()];
    let mut next = Instant::now();
    let mut worst = Duration::ZERO;
    for k in 0..=4000 {
        let t = k as f64 * dt;
        // 2 cm along +x in 2 s (a cosine profile), then back in 2 s.
        let s = 0.01 * (1.0 - (PI * t / 2.0).cos());
        let v = 0.01 * PI / 2.0 * (PI * t / 2.0).sin();
        let mut target = start;
        target.translation.vector.x += s;
        controller.set_pose_target(tool, &target, &Twist::new(v, 0.0, 0.0, 0.0, 0.0, 0.0))?;

        let began = Instant::now();
        let status = controller.step(&q, &mut qdot);
        worst = worst.max(began.elapsed());
        if status.outcome != StepOutcome::Ok {
            eprintln!("step {k}: {:?}, the command is zero", status.outcome);
        }
        // The robots: the command held over the period.
        for (qi, vi) in q.iter_mut().zip(&qdot) {
            *qi += vi * dt;
        }
        if k % 1000 == 0 {
            let levels = status.levels();
            println!(
                "t = {t:.0} s: relative task met {} (residual {:.1e}), tool task residual {:.1e}, \
                 {} critical joint(s), hard bounds active {} (smallest level scale {:.2}), \
                 promotion {}",
                levels[0].met,
                levels[0].residual,
                levels[1].residual,
                status.critical_joints,
                status.bounds.active,
                status.bounds.min_scale,
                status.promoted.promotion_name(rig.names(), 0)
            );
        }
        next += period;
        if let Some(wait) = next.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
    }
    println!("longest step: {:.1} µs", worst.as_secs_f64() * 1e6);
    Ok(())
}
