//! How the cost of a control step grows with the number of arms and joints: the cooperative
//! stack (a master's tool pose at level 2, every other arm held at its relative pose at level 1,
//! all six rows) over 2×3 (planar, three rows each), 2×7, 3×7 and 4×7 joints, damped inverse, both
//! forms. Each call is one period of a closed 1 kHz loop (`support/circle.rs`): the master's target
//! moves along a circle of 2 cm (4 s a revolution) and the command is integrated, so the
//! configuration changes from one step to the next and stays bounded however long the run.
//!
//! `cargo bench -p dualarm --bench growth`

#[path = "support/circle.rs"]
mod circle;

use std::f64::consts::PI;

use circle::CircleLoop;

use dualarm::controller::{Controller, CooperativeConfig};
use dualarm::kinematics::{Arm, Rig, RigData};
use dualarm::linalg::HierarchyForm;
use dualarm::model::{samples, SerialChain};
use dualarm::spatial::{pose_from_xyz_rpy, Twist};

fn main() {
    divan::main();
}

/// `arms` copies of `model` on a circle of radius 0.55 m, each facing the centre; a start where
/// the tools are apart; the targets held there.
fn setup(model: SerialChain, arms: usize, planar: bool, form: HierarchyForm) -> CircleLoop {
    let placed = (0..arms)
        .map(|i| {
            let angle = 2.0 * PI * i as f64 / arms as f64;
            let world_from_base = pose_from_xyz_rpy(
                [0.55 * angle.cos(), 0.55 * angle.sin(), 0.0],
                [0.0, 0.0, angle + PI],
            );
            (
                ((b'a' + i as u8) as char).to_string(),
                Arm {
                    model: model.clone(),
                    world_from_base,
                },
            )
        })
        .collect();
    let rig = Rig::new(placed).unwrap();
    let mut config = if planar {
        CooperativeConfig::planar(&rig, 0)
    } else {
        CooperativeConfig::new(&rig, 0)
    };
    config.hierarchy = form;
    let start: Vec<f64> = (0..rig.dof())
        .map(|i| 0.3 + 0.2 * ((i % 7) as f64 * 0.9).sin())
        .collect();
    let mut data = RigData::new(&rig);
    data.update(&rig, &start).unwrap();
    for arm in 1..arms {
        config.relative[arm].pose = Some(data.relative_pose(0, arm));
    }
    let mut controller = Controller::new(&rig, config.stack(&rig).unwrap()).unwrap();
    let master = controller.task_id("tool_a").unwrap();
    let target = *data.world_from_tool(0);
    controller
        .set_pose_target(master, &target, &Twist::zeros())
        .unwrap();
    CircleLoop::new(controller, master, start, target, 0.02, 4000)
}

/// One period of the loop.
fn run(bencher: divan::Bencher, mut s: CircleLoop) {
    bencher.bench_local(move || {
        let _ = divan::black_box(s.tick());
    });
}

const FORMS: [HierarchyForm; 2] = [HierarchyForm::Paper, HierarchyForm::Exact];

#[divan::bench(args = FORMS)]
fn planar_2x3(bencher: divan::Bencher, form: HierarchyForm) {
    run(
        bencher,
        setup(samples::planar(&[0.5, 0.5, 0.5]), 2, true, form),
    );
}

#[divan::bench(args = FORMS)]
fn lwr_2x7(bencher: divan::Bencher, form: HierarchyForm) {
    run(bencher, setup(samples::lwr4plus(), 2, false, form));
}

#[divan::bench(args = FORMS)]
fn lwr_3x7(bencher: divan::Bencher, form: HierarchyForm) {
    run(bencher, setup(samples::lwr4plus(), 3, false, form));
}

#[divan::bench(args = FORMS)]
fn lwr_4x7(bencher: divan::Bencher, form: HierarchyForm) {
    run(bencher, setup(samples::lwr4plus(), 4, false, form));
}
