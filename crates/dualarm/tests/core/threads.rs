//! An embedder builds the controller on one thread and steps it on its control thread: the types it
//! moves or shares there are `Send` and `Sync`, the errors go into `Box<dyn Error + Send + Sync>`,
//! and a controller moved to another thread gives the same commands, bit for bit.

use crate::pair;

use dualarm::controller::{
    BoundsError, ConfigError, Controller, JointBounds, LimitError, StackConfig, StepOutcome,
    StepStatus, TargetError,
};
use dualarm::kinematics::{Rig, RigData, RigError, RigKinematicsError};
use dualarm::model::{ModelError, SerialChain};

fn send_sync<T: Send + Sync>() {}

fn error<E: std::error::Error + Send + Sync + 'static>() {}

#[test]
fn what_an_embedder_moves_to_its_control_thread_is_send_and_sync() {
    send_sync::<Controller>();
    send_sync::<StackConfig>();
    send_sync::<JointBounds>();
    send_sync::<StepStatus>();
    send_sync::<Rig>();
    send_sync::<RigData>();
    send_sync::<SerialChain>();
    error::<ConfigError>();
    error::<TargetError>();
    error::<BoundsError>();
    error::<LimitError>();
    error::<RigError>();
    error::<RigKinematicsError>();
    error::<ModelError>();
}

/// 200 periods of the Jaco + LWR 4+ stack with hard bounds from a start off both targets (so that
/// the command is not zero), on the thread it is called on: the commands, stacked.
fn commands(mut c: pair::Cooperative) -> Vec<f64> {
    let mut q = pair::stacked(&pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
    for (i, p) in q.iter_mut().enumerate() {
        *p += 0.02 * ((i % 3) as f64 - 1.0);
    }
    let mut qdot = vec![0.0; q.len()];
    let mut out = Vec::new();
    for _ in 0..200 {
        let status = c.controller.step(&q, &mut qdot);
        assert_eq!(status.outcome, StepOutcome::Ok);
        for (p, v) in q.iter_mut().zip(&qdot) {
            *p += v * 1e-3;
        }
        out.extend_from_slice(&qdot);
    }
    out
}

#[test]
fn a_controller_stepped_on_another_thread_gives_the_same_commands() {
    let arms = pair::experiment();
    let rig = Rig::from_pair(&arms);
    let mut config = pair::config(&arms, false);
    config.bounds = Some(JointBounds::from_rig(&rig, 1e-3, 0.3));
    let build = || pair::cooperative(&arms, &config, &pair::EXPERIMENT_Q_A, &pair::EXPERIMENT_Q_B);
    let here = commands(build());
    let moved = build();
    let there = std::thread::spawn(move || commands(moved))
        .join()
        .expect("the control thread ran");
    assert_eq!(here.len(), there.len());
    assert!(here
        .iter()
        .zip(&there)
        .all(|(a, b)| a.to_bits() == b.to_bits()));
    assert!(here.iter().any(|v| *v != 0.0));
}
