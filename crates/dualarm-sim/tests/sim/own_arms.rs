//! A user's own cell (`tests/sim/fixtures/own_arms/`): arms not shipped with the project, a
//! UR5-like 6R and a Franka-Panda-like 7R from hand-written URDFs and an IRB 120-like 6R on a
//! linear rail from a DH table, holding one object with hard bounds, a posture and a tool level.

use std::path::PathBuf;

use dualarm_sim::scenario::Scenario;
use dualarm_sim::sim::{run_summary, CsvLog, Simulation};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/sim/fixtures/own_arms")
        .join(name)
}

fn three_arms(edit: impl Fn(String) -> String) -> Result<Scenario, String> {
    let path = fixture("three_arms.toml");
    let text = edit(std::fs::read_to_string(&path).unwrap());
    Scenario::parse(&text, &path).map_err(|e| e.to_string())
}

fn independent(text: String) -> String {
    let relative = "hierarchy = \"exact\"\n";
    assert!(text.contains(relative));
    text.replacen(
        relative,
        "hierarchy = \"exact\"\ncoordination = \"independent\"\n",
        1,
    )
}

/// The log's header and its last row, by column.
fn last_row(scenario: &Scenario) -> Vec<(String, f64)> {
    let mut sim = Simulation::new(scenario).unwrap();
    let mut log = CsvLog::new(Vec::new(), scenario).unwrap();
    while sim.step().is_some() {
        log.write_row(&sim).unwrap();
    }
    log.flush().unwrap();
    let text = String::from_utf8(log.into_inner()).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let last = lines.last().unwrap().split(',').map(|v| v.parse().unwrap());
    header.into_iter().zip(last).collect()
}

#[test]
fn the_cell_holds_the_object_within_its_bounds() {
    let summary = run_summary(&three_arms(|t| t).unwrap()).unwrap();
    assert_eq!(summary.failed_steps, 0);
    assert!(summary.max_relative_position_error_m < 1e-5, "{summary:?}");
    assert!(summary.max_path_error_m < 1e-5, "{summary:?}");
    assert_eq!(summary.max_bound_violation_rad, 0.0);
    let levels: Vec<(usize, usize)> = summary.levels.iter().map(|l| (l.level, l.rows)).collect();
    assert_eq!(levels, [(1, 12), (2, 6), (3, 1), (4, 1)]);
}

/// Regression: with `coordination = "independent"` the stack has no relative level, so it has one
/// level fewer than the file numbers. The summary listed the file's count of levels from 1 (a last
/// level of 0 rows that never ran, and every level below the arms' one under the number of the
/// level above it: `[[tasks]]` at `level = 3` reported as level 2), the log's last `level<i>_scale`
/// was 0 at every step, and `max_damping` took the damping of the first `[[tasks]]` level.
#[test]
fn independent_coordination_numbers_its_levels_as_the_file_does() {
    let scenario = three_arms(independent).unwrap();
    let summary = run_summary(&scenario).unwrap();
    let levels: Vec<(usize, usize)> = summary.levels.iter().map(|l| (l.level, l.rows)).collect();
    // Level 2: the three arms' world poses (the master's and the held arms' beside it).
    assert_eq!(levels, [(2, 18), (3, 1), (4, 1)]);
    for task in &summary.tasks {
        let level = summary
            .levels
            .iter()
            .find(|l| l.level == task.level)
            .unwrap();
        assert_eq!(level.rows, 1, "{task:?} at {level:?}");
    }
    // B's tool height (level 4) is damped; the arms' level is not.
    assert!(summary.levels[2].max_damping > 0.0, "{:?}", summary.levels);
    assert_eq!(summary.levels[0].max_damping, 0.0, "{:?}", summary.levels);
    assert_eq!(summary.max_damping, 0.0);
    let row = last_row(&scenario);
    let scales: Vec<(&str, f64)> = row
        .iter()
        .filter(|(c, _)| c.ends_with("_scale"))
        .map(|(c, v)| (c.as_str(), *v))
        .collect();
    assert_eq!(
        scales.iter().map(|(c, _)| *c).collect::<Vec<_>>(),
        ["level2_scale", "level3_scale", "level4_scale"]
    );
    // Every level ran (the rail's posture still scaled down by its speed bound at the end).
    assert!(scales.iter().all(|(_, s)| *s > 0.0), "{scales:?}");
    // A claim on level 1 names a level the run does not have.
    let claim = "\n[[expect]]\nid = \"level_one\"\npaper = \"x\"\ncheck = \"metric\"\nmetric = \"level_1_steps_not_met\"\nmax = 0.0\n";
    let e = three_arms(|t| independent(t) + claim).unwrap_err();
    assert!(
        e.contains("expect[0].metric") && e.contains("no level 1"),
        "{e}"
    );
    assert!(three_arms(|t| t + claim).is_ok());
}
