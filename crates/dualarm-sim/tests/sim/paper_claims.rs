//! The claims of the shipped scenarios as assertions on simulated runs: one test per checked claim,
//! named after it: the paper's (`scenarios/paper/`) and those of the stack of tasks
//! (`scenarios/stack/`: more than two arms, tasks below level 2).
//!
//! The claims live in the shipped scenario files (`[[expect]]` tables), the same ones
//! `dualarm reproduce` checks; each test loads its scenario, runs it through the library
//! (runs are shared between tests through a cache) and evaluates its claim. A test fails if its
//! claim is missing from the file or is only reported, and
//! `every_checked_claim_has_a_test_and_no_report_has_one` fails if a file holds a checked claim that
//! no test names. A `check = "report"` entry passes on any value, so it is not a test: it is a row
//! of `results.md` (what `dualarm reproduce` writes).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, LazyLock, Mutex, OnceLock};

use dualarm_sim::scenario::Scenario;
use dualarm_sim::sim::claims::{evaluate, RunKey};
use dualarm_sim::sim::Summary;

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// The folders of `scenarios/` whose files carry claims.
const FOLDERS: [&str; 2] = ["paper", "stack"];

type Slot = Arc<OnceLock<Result<Summary, String>>>;

static RUNS: LazyLock<Mutex<HashMap<RunKey, Slot>>> = LazyLock::new(|| Mutex::new(HashMap::new()));

/// The summary of a run, computed once per process (concurrent callers wait for the first).
pub(crate) fn cached_summary(key: &RunKey) -> Result<Summary, String> {
    let key = RunKey {
        path: key.path.canonicalize().unwrap_or_else(|_| key.path.clone()),
        without_avoidance: key.without_avoidance,
    };
    let slot = RUNS.lock().unwrap().entry(key.clone()).or_default().clone();
    slot.get_or_init(|| key.run().map_err(|e| e.to_string()))
        .clone()
}

fn check(file: &str, id: &str) {
    check_claim(&scenarios_dir().join(file), id);
}

/// Loads the scenario at `path`, runs it (cached) and asserts its checked claim `id`: the claim
/// must exist, be checked (not a `report` row) and hold. Shared with the MuJoCo claims.
pub(crate) fn check_claim(path: &Path, id: &str) {
    let file = path.display();
    let scenario = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
    let expectation = scenario
        .expectations
        .iter()
        .find(|e| e.id == id)
        .unwrap_or_else(|| panic!("{file} has no claim with id {id}"));
    assert!(
        expectation.check.is_checked(),
        "{file}: {id} is only reported (check = \"report\"): it passes on any value, so it is a row \
         of results.md, not a test"
    );
    let own = cached_summary(&RunKey {
        path: path.to_path_buf(),
        without_avoidance: false,
    })
    .unwrap_or_else(|e| panic!("{file}: {e}"));
    let result = evaluate(expectation, &scenario.path, &own, &mut |key| {
        cached_summary(key)
    });
    eprintln!("{file}: {id}: {} ({})", result.measured, result.expected);
    assert!(
        result.passed,
        "{file}: claim {id} does not hold: {} — bound {}\n  the claim: {}",
        result.measured, result.expected, result.paper
    );
}

macro_rules! claims {
    ($($name:ident => $file:literal,)*) => {
        $(
            #[test]
            fn $name() {
                check($file, stringify!($name));
            }
        )*
        const TESTED: &[(&str, &str)] = &[$(($file, stringify!($name)),)*];
    };
}

claims! {
    three_lwr_relative_poses_kept => "stack/three_lwr_circle.toml",
    three_lwr_relative_orientations_kept => "stack/three_lwr_circle.toml",
    three_lwr_arm_c_held => "stack/three_lwr_circle.toml",
    three_lwr_circle_followed => "stack/three_lwr_circle.toml",
    three_lwr_levels_met_every_step => "stack/three_lwr_circle.toml",
    three_lwr_no_singularity => "stack/three_lwr_circle.toml",
    three_planar_relative_poses_kept => "stack/three_planar_line.toml",
    three_planar_relative_orientations_kept => "stack/three_planar_line.toml",
    three_planar_arm_c_held => "stack/three_planar_line.toml",
    three_planar_path_followed => "stack/three_planar_line.toml",
    three_planar_levels_met_every_step => "stack/three_planar_line.toml",
    three_planar_level_two_met_every_step => "stack/three_planar_line.toml",
    three_planar_q_b1_kept => "stack/three_planar_line.toml",
    three_planar_q_b1_crossed_without_avoidance => "stack/three_planar_line.toml",
    b_orientation_met => "stack/two_lwr_b_orientation.toml",
    b_orientation_met_every_step => "stack/two_lwr_b_orientation.toml",
    b_orientation_level_one_undisturbed => "stack/two_lwr_b_orientation.toml",
    b_orientation_level_two_undisturbed => "stack/two_lwr_b_orientation.toml",
    b_orientation_relative_pose_kept => "stack/two_lwr_b_orientation.toml",
    b_orientation_path_followed => "stack/two_lwr_b_orientation.toml",
    b_pose_conflict_never_met => "stack/two_lwr_b_pose_conflict.toml",
    b_pose_conflict_level_one_undisturbed => "stack/two_lwr_b_pose_conflict.toml",
    b_pose_conflict_level_two_undisturbed => "stack/two_lwr_b_pose_conflict.toml",
    b_pose_conflict_relative_pose_kept => "stack/two_lwr_b_pose_conflict.toml",
    b_pose_conflict_path_followed => "stack/two_lwr_b_pose_conflict.toml",
    case1_binary_q_a2_kept => "paper/case1_binary.toml",
    case1_binary_q_b1_kept => "paper/case1_binary.toml",
    case1_binary_relative_pose_kept => "paper/case1_binary.toml",
    case1_binary_relative_orientation_kept => "paper/case1_binary.toml",
    case1_smooth_q_a2_kept => "paper/case1_smooth.toml",
    case1_smooth_q_b1_kept => "paper/case1_smooth.toml",
    case1_smooth_relative_pose_kept => "paper/case1_smooth.toml",
    case1_smooth_relative_orientation_kept => "paper/case1_smooth.toml",
    case1_limits_crossed_without_avoidance_q_a2 => "paper/case1_smooth.toml",
    case1_limits_crossed_without_avoidance_q_b1 => "paper/case1_smooth.toml",
    case1_path_error_rises_while_limit_binds => "paper/case1_smooth.toml",
    case1_path_error_is_temporary => "paper/case1_smooth.toml",
    case1_smooth_acceleration_jump_10x_smaller_than_binary => "paper/case1_smooth.toml",
    case2_binary_q_a2_kept => "paper/case2_binary.toml",
    case2_binary_q_b1_kept => "paper/case2_binary.toml",
    case2_binary_relative_pose_kept => "paper/case2_binary.toml",
    case2_binary_relative_orientation_kept => "paper/case2_binary.toml",
    case2_exact_q_a2_kept => "paper/case2_exact.toml",
    case2_exact_q_b1_kept => "paper/case2_exact.toml",
    case2_exact_relative_pose_kept => "paper/case2_exact.toml",
    case2_exact_relative_orientation_kept => "paper/case2_exact.toml",
    case2_exact_form_path_error_negligible => "paper/case2_exact.toml",
    case2_smooth_q_a2_kept => "paper/case2_smooth.toml",
    case2_smooth_q_b1_kept => "paper/case2_smooth.toml",
    case2_smooth_relative_pose_kept => "paper/case2_smooth.toml",
    case2_smooth_relative_orientation_kept => "paper/case2_smooth.toml",
    case2_smooth_acceleration_jump_10x_smaller_than_binary => "paper/case2_smooth.toml",
    case3_auto_binary_q_a2_kept => "paper/case3_auto_binary.toml",
    case3_auto_binary_q_b1_kept => "paper/case3_auto_binary.toml",
    case3_auto_binary_relative_pose_kept => "paper/case3_auto_binary.toml",
    case3_auto_binary_relative_orientation_kept => "paper/case3_auto_binary.toml",
    case3_auto_smooth_q_a2_kept => "paper/case3_auto_smooth.toml",
    case3_auto_smooth_q_b1_kept => "paper/case3_auto_smooth.toml",
    case3_auto_smooth_relative_pose_kept => "paper/case3_auto_smooth.toml",
    case3_auto_smooth_relative_orientation_kept => "paper/case3_auto_smooth.toml",
    case3_auto_smooth_acceleration_jump_10x_smaller_than_binary => "paper/case3_auto_smooth.toml",
    case3_pib_binary_q_a2_kept => "paper/case3_pib_binary.toml",
    case3_pib_binary_relative_pose_kept => "paper/case3_pib_binary.toml",
    case3_pib_binary_relative_orientation_kept => "paper/case3_pib_binary.toml",
    case3_pib_exact_q_a2_kept => "paper/case3_pib_exact.toml",
    case3_pib_exact_relative_pose_kept => "paper/case3_pib_exact.toml",
    case3_pib_exact_relative_orientation_kept => "paper/case3_pib_exact.toml",
    case3_pib_q_b1_crosses_its_limit => "paper/case3_pib_exact.toml",
    case3_pib_smooth_q_a2_kept => "paper/case3_pib_smooth.toml",
    case3_pib_smooth_relative_pose_kept => "paper/case3_pib_smooth.toml",
    case3_pib_smooth_relative_orientation_kept => "paper/case3_pib_smooth.toml",
    case_a_hardware_relative_error_within_measured_range => "paper/caseA_hardware.toml",
    case_a_ideal_relative_error_below_1e_6 => "paper/caseA_ideal.toml",
    case_a_ideal_relative_orientation_below_1e_6 => "paper/caseA_ideal.toml",
    case_b_hardware_relative_error_within_measured_range => "paper/caseB_hardware.toml",
    case_b_hardware_q_a3_kept => "paper/caseB_hardware.toml",
    case_b_hardware_path_error_rises_while_q_a3_held => "paper/caseB_hardware.toml",
    case_b_hardware_path_error_recovers => "paper/caseB_hardware.toml",
    case_b_hardware_relative_error_not_above_case_a => "paper/caseB_hardware.toml",
    case_b_ideal_relative_error_below_1e_6 => "paper/caseB_ideal.toml",
    case_b_ideal_relative_orientation_below_1e_6 => "paper/caseB_ideal.toml",
    case_b_ideal_q_a3_kept => "paper/caseB_ideal.toml",
    case_b_ideal_q_a3_crosses_without_avoidance => "paper/caseB_ideal.toml",
    case_b_ideal_path_error_rises_while_q_a3_held => "paper/caseB_ideal.toml",
    case_b_ideal_path_error_recovers => "paper/caseB_ideal.toml",
    case_c_hardware_relative_error_within_measured_range => "paper/caseC_hardware.toml",
    case_c_hardware_q_b1_kept => "paper/caseC_hardware.toml",
    case_c_hardware_path_error_not_above_case_a => "paper/caseC_hardware.toml",
    case_c_hardware_relative_error_not_above_case_a => "paper/caseC_hardware.toml",
    case_c_ideal_relative_error_below_1e_6 => "paper/caseC_ideal.toml",
    case_c_ideal_relative_orientation_below_1e_6 => "paper/caseC_ideal.toml",
    case_c_ideal_q_b1_kept => "paper/caseC_ideal.toml",
    case_c_ideal_q_b1_crosses_without_avoidance => "paper/caseC_ideal.toml",
    case_c_ideal_path_error_not_above_case_a => "paper/caseC_ideal.toml",
    case_c_ideal_exact_relative_error_below_1e_6 => "paper/caseC_ideal_exact.toml",
    case_c_ideal_exact_relative_orientation_below_1e_6 => "paper/caseC_ideal_exact.toml",
    case_c_ideal_exact_q_b1_kept => "paper/caseC_ideal_exact.toml",
    case_c_ideal_exact_q_b1_crosses_without_avoidance => "paper/caseC_ideal_exact.toml",
    case_c_ideal_exact_path_error_below_1e_4 => "paper/caseC_ideal_exact.toml",
    case_d_hardware_relative_error_within_measured_range => "paper/caseD_hardware.toml",
    case_d_hardware_q_a3_kept => "paper/caseD_hardware.toml",
    case_d_hardware_q_b1_kept => "paper/caseD_hardware.toml",
    case_d_hardware_behaves_like_case_b => "paper/caseD_hardware.toml",
    case_d_ideal_relative_error_below_1e_6 => "paper/caseD_ideal.toml",
    case_d_ideal_relative_orientation_below_1e_6 => "paper/caseD_ideal.toml",
    case_d_ideal_q_a3_kept => "paper/caseD_ideal.toml",
    case_d_ideal_q_a3_crosses_without_avoidance => "paper/caseD_ideal.toml",
    case_d_ideal_q_b1_kept => "paper/caseD_ideal.toml",
    case_d_ideal_q_b1_crosses_without_avoidance => "paper/caseD_ideal.toml",
    case_d_ideal_path_error_rises_while_q_a3_held => "paper/caseD_ideal.toml",
    case_d_ideal_path_error_recovers => "paper/caseD_ideal.toml",
    case_d_behaves_like_case_b => "paper/caseD_ideal.toml",
    case3_pib_exact_hard_q_a2_kept => "paper/case3_pib_exact_hard.toml",
    case3_pib_exact_hard_relative_pose_kept => "paper/case3_pib_exact_hard.toml",
    case3_pib_exact_hard_relative_orientation_kept => "paper/case3_pib_exact_hard.toml",
    case3_pib_exact_hard_no_bound_crossed => "paper/case3_pib_exact_hard.toml",
    case3_pib_exact_hard_q_b1_kept => "paper/case3_pib_exact_hard.toml",
    case_b_ideal_hard_relative_error_below_1e_6 => "paper/caseB_ideal_hard.toml",
    case_b_ideal_hard_relative_orientation_below_1e_6 => "paper/caseB_ideal_hard.toml",
    case_b_ideal_hard_q_a3_kept => "paper/caseB_ideal_hard.toml",
    case_b_ideal_hard_path_error_recovers => "paper/caseB_ideal_hard.toml",
    case_b_ideal_hard_no_bound_crossed => "paper/caseB_ideal_hard.toml",
    case_c_ideal_hard_relative_error_below_1e_6 => "paper/caseC_ideal_hard.toml",
    case_c_ideal_hard_relative_orientation_below_1e_6 => "paper/caseC_ideal_hard.toml",
    case_c_ideal_hard_q_b1_kept => "paper/caseC_ideal_hard.toml",
    case_c_ideal_hard_no_bound_crossed => "paper/caseC_ideal_hard.toml",
    case_d_ideal_hard_relative_error_below_1e_6 => "paper/caseD_ideal_hard.toml",
    case_d_ideal_hard_relative_orientation_below_1e_6 => "paper/caseD_ideal_hard.toml",
    case_d_ideal_hard_q_a3_kept => "paper/caseD_ideal_hard.toml",
    case_d_ideal_hard_q_b1_kept => "paper/caseD_ideal_hard.toml",
    case_d_ideal_hard_path_error_recovers => "paper/caseD_ideal_hard.toml",
    case_d_ideal_hard_no_bound_crossed => "paper/caseD_ideal_hard.toml",
}

#[test]
fn every_checked_claim_has_a_test_and_no_report_has_one() {
    let mut missing = Vec::new();
    let mut files: Vec<PathBuf> = FOLDERS
        .iter()
        .flat_map(|folder| std::fs::read_dir(scenarios_dir().join(folder)).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    for f in files {
        let scenario = Scenario::load(&f).unwrap_or_else(|e| panic!("{e}"));
        let folder = f.parent().unwrap().file_name().unwrap().to_string_lossy();
        let name = format!("{folder}/{}", f.file_name().unwrap().to_string_lossy());
        for e in &scenario.expectations {
            let tested = TESTED.contains(&(name.as_str(), e.id.as_str()));
            if e.check.is_checked() && !tested {
                missing.push(format!("{name}: {}", e.id));
            }
            if !e.check.is_checked() {
                assert!(!tested, "{name}: {} is a report, not a test", e.id);
            }
        }
    }
    assert!(
        missing.is_empty(),
        "checked claims without a test: {missing:?}"
    );
}
