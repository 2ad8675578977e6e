//! Lower levels below a damped one: in the exact form a level under a rank-deficient, damped level
//! keeps to its share of the motion instead of fighting the level above along the self-motion
//! they share (found by a user's four-level stack on the three planar arms).

use dualarm_sim::scenario::Scenario;
use dualarm_sim::sim::run_summary;

use crate::scenario_files::root;

/// `scenarios/stack/three_planar_line.toml` shortened to one second (the line in the first half,
/// a hold in the second), without its claims, with two more levels: A's yaw and B's second joint
/// at level 3 (two rows on the one self-motion levels 1-2 leave: rank one, so the default damped
/// inverse damps it) and C's third joint at level 4.
fn four_levels(hierarchy: &str) -> Scenario {
    let path = root().join("scenarios/stack/three_planar_line.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text[..text.find("[[expect]]").unwrap_or(text.len())]
        .replacen("duration_s = 40.0", "duration_s = 1.0", 1)
        .replacen(
            "velocity = [0.0, 0.01]\nduration_s = 30.0",
            "velocity = [0.0, 0.01]\nduration_s = 0.5",
            1,
        )
        .replacen(
            "type = \"hold\"\nduration_s = 10.0",
            "type = \"hold\"\nduration_s = 0.5",
            1,
        )
        .replacen(
            "hierarchy = \"exact\"",
            &format!("hierarchy = \"{hierarchy}\""),
            1,
        );
    assert!(text.contains("duration_s = 1.0") && text.contains("duration_s = 0.5\nprofile"));
    let tasks = r#"
[[tasks]]
type = "tool_pose"
name = "a_yaw"
level = 3
arm = "a"
components = ["rz"]

[[tasks]]
type = "posture"
name = "b2"
level = 3
arm = "b"
joints = [2]

[[tasks]]
type = "posture"
name = "c3"
level = 4
arm = "c"
joints = [3]
"#;
    Scenario::parse(&format!("{text}\n{tasks}"), &path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_level_below_a_damped_one_does_not_run_the_rig_away_in_the_exact_form() {
    let summary = run_summary(&four_levels("exact")).unwrap();
    // Levels 3 and 4 compete for one self-motion and cannot both be met; the command stays small
    // (it reached the 10 rad/s speed bound, and the relative error 1e-3 m, when level 4 cancelled
    // up to 1/ρ times level 3's motion, ρ = λ²/(σ² + λ²) its share left below).
    assert!(
        summary.max_joint_velocity_rad_s < 0.1,
        "max joint speed {} rad/s",
        summary.max_joint_velocity_rad_s
    );
    assert!(
        summary.max_relative_position_error_m < 1e-6,
        "relative error {} m",
        summary.max_relative_position_error_m
    );
    assert!(
        summary.max_path_error_m < 1e-5,
        "path error {} m",
        summary.max_path_error_m
    );
    let damped = summary.levels.iter().find(|l| l.level == 3).unwrap();
    assert!(damped.max_damping > 0.0, "level 3 is damped: {damped:?}");
}
