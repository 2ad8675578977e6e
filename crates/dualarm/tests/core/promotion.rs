//! The automatic priority mode reproduces the paper's choices (Cases I and II, the experiment) and
//! promotes both arms in Case III, where the relative task takes B's spare degree of freedom; with a
//! third arm it decides per arm.

use crate::pair;

use dualarm::controller::{ArmSet, Controller, CooperativeConfig, RedundancyAnalysis};
use dualarm::kinematics::{Arm, Rig};
use dualarm::model::samples;
use dualarm::spatial::{pose_from_xyz_rpy, Components};

fn analysis(rig: &Rig, config: &CooperativeConfig) -> (RedundancyAnalysis, ArmSet) {
    let controller = Controller::new(rig, config.stack(rig).unwrap()).unwrap();
    (
        controller.redundancy().unwrap().clone(),
        controller.promotion(),
    )
}

#[test]
fn case_one_both_non_redundant_promotes_both() {
    let arms = pair::planar();
    let (r, promotion) = analysis(&Rig::from_pair(&arms), &pair::config(&arms, true));
    assert_eq!((r.self_motion_dimension, r.left_to_arm), (0, vec![0, 0]));
    assert_eq!(promotion, ArmSet::of(&[0, 1]));
}

#[test]
fn case_two_both_redundant_keeps_p_ab() {
    let arms = pair::planar();
    let mut config = pair::config(&arms, true);
    config.master_components = Components::PLANAR_POSITION;
    let (r, promotion) = analysis(&Rig::from_pair(&arms), &config);
    assert_eq!((r.self_motion_dimension, r.left_to_arm), (1, vec![1, 1]));
    assert_eq!(promotion, ArmSet::EMPTY);
}

#[test]
fn case_three_promotes_both_because_the_relative_task_takes_b_redundancy() {
    // A: x, y, yaw (no redundancy); B: x, y on paper (one spare DoF), but with the relative task and
    // A's full planar pose, no self-motion is left at all. B's own projector rows do not enter the
    // analysis (only the levels down to the promotion level do): given B's two-row projector, the
    // controller still promotes B.
    let arms = pair::planar();
    let mut config = pair::config(&arms, true);
    config.projector_components[1] = Components::PLANAR_POSITION;
    let (r, promotion) = analysis(&Rig::from_pair(&arms), &config);
    assert_eq!(r.left_to_arm[1], 0);
    assert_eq!(promotion, ArmSet::of(&[0, 1]));
}

#[test]
fn experiment_promotes_the_non_redundant_jaco_only() {
    let arms = pair::experiment();
    let (r, promotion) = analysis(&Rig::from_pair(&arms), &pair::config(&arms, false));
    assert_eq!((r.self_motion_dimension, r.left_to_arm), (1, vec![0, 1]));
    assert_eq!(promotion, ArmSet::of(&[0]));
    assert_eq!(
        promotion.promotion_name(Rig::from_pair(&arms).names(), 0),
        "P_IB"
    );
}

fn three_arms(master: dualarm::model::SerialChain) -> Rig {
    let arm = |model, x: f64, yaw: f64| Arm {
        model,
        world_from_base: pose_from_xyz_rpy([x, 0.0, 0.0], [0.0, 0.0, yaw]),
    };
    Rig::new(vec![
        ("a".into(), arm(master, 0.0, 0.0)),
        (
            "b".into(),
            arm(samples::lwr4plus(), 1.2, std::f64::consts::PI),
        ),
        ("c".into(), arm(samples::lwr4plus(), 0.6, 1.5)),
    ])
    .unwrap()
}

/// The paper's names follow the roles, not the order of the arms: with the LWR as the master
/// (arm 1) the non-redundant Jaco it holds (arm 0) is promoted, which is `P_IA`, and the same set
/// named with arm 0 as the master would be `P_IB`.
#[test]
fn the_paper_names_take_the_master_as_arm_a() {
    let arms = pair::experiment();
    let rig = Rig::from_pair(&arms);
    let controller =
        Controller::new(&rig, CooperativeConfig::new(&rig, 1).stack(&rig).unwrap()).unwrap();
    assert_eq!(controller.promotion(), ArmSet::of(&[0]));
    assert_eq!(controller.promotion_name(), "P_IA");
    assert_eq!(
        controller.promotion().promotion_name(rig.names(), 0),
        "P_IB"
    );
    let by_paper = Controller::new(&rig, pair::config(&arms, false).stack(&rig).unwrap()).unwrap();
    assert_eq!(by_paper.promotion_name(), "P_IB");
}

/// Three 7-DoF arms, one master and two held (21 joints, 18 task rows): each arm keeps one
/// self-motion of its own, so none is promoted.
#[test]
fn three_lwr_arms_keep_one_self_motion_each_and_promote_none() {
    let rig = three_arms(samples::lwr4plus());
    let (r, promotion) = analysis(&rig, &CooperativeConfig::new(&rig, 0));
    assert_eq!((r.self_motion_dimension, r.left_to_arm), (3, vec![1, 1, 1]));
    assert_eq!(promotion, ArmSet::EMPTY);
    assert_eq!(promotion.promotion_name(rig.names(), 0), "none");
}

/// A 6-DoF Jaco as the master of two LWRs: its pose task takes all its freedom, so only the master
/// is promoted, as the paper's experiment with one held arm.
#[test]
fn a_jaco_master_of_two_lwr_arms_is_promoted_alone() {
    let rig = three_arms(samples::jaco2_j2n6s300());
    let (r, promotion) = analysis(&rig, &CooperativeConfig::new(&rig, 0));
    assert_eq!((r.self_motion_dimension, r.left_to_arm), (2, vec![0, 1, 1]));
    assert_eq!(promotion, ArmSet::of(&[0]));
    assert_eq!(promotion.promotion_name(rig.names(), 0), "a");
}

#[test]
fn promoting_an_arm_the_rig_does_not_have_is_refused_by_its_index() {
    use dualarm::controller::{ConfigError, PriorityMode};
    let arms = pair::planar();
    let rig = Rig::from_pair(&arms);
    let mut config = pair::config(&arms, true);
    config.priority = PriorityMode::Explicit(ArmSet::EMPTY.with(0).with(4));
    let error = match config.stack(&rig).map(|stack| Controller::new(&rig, stack)) {
        Ok(Err(e)) | Err(e) => e,
        Ok(Ok(_)) => panic!("accepted"),
    };
    assert!(
        matches!(error, ConfigError::PromotedArm { arms: 2, promoted } if promoted == ArmSet::of(&[0, 4])),
        "{error:?}"
    );
    let text = error.to_string();
    assert!(
        text.contains("{0, 4}") && text.contains("indices 0 to 1"),
        "{text}"
    );
}
