//! A user's own cell (`tests/sim/fixtures/own_arms/`): arms not shipped with the project, a
//! UR5-like 6R and a Franka-Panda-like 7R from hand-written URDFs and an IRB 120-like 6R on a
//! linear rail from a DH table, holding one object with hard bounds, a posture and a tool level.

use std::path::PathBuf;

use dualarm::kinematics::KinematicsData;
use dualarm::model::{load_model, ChainSelection};
use dualarm_sim::scenario::Scenario;
use dualarm_sim::sim::{evaluate_all, run_summary, CsvLog, Simulation};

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

/// The tool poses of the fixtures' arms at random configurations, computed from the files by an
/// independent forward kinematics (a short Python script: URDF origins times
/// `Rot(axis, q)`, the DH rows as printed; it and this loader agreed to 6e-16 m and 6e-16 in the
/// rotation over 200 random configurations, and the hand-written URDFs with the arms' published
/// DH tables to 4e-16).
#[test]
fn the_fixtures_forward_kinematics_match_an_independent_computation() {
    type Reference = (&'static str, &'static [f64], [f64; 3], [[f64; 3]; 3]);
    const POSES: [Reference; 6] = [
        (
            "ur5.urdf",
            &[-2.2853, 0.0151, 0.0709, 2.16, -2.3842, -1.6603],
            [
                -0.4719838983270445,
                -0.6194557279120749,
                0.15234731901543236,
            ],
            [
                [-0.8302917171628899, -0.529210809666272, 0.1747901122577259],
                [0.151717918540105, -0.516398218087136, -0.8428016098408264],
                [0.5362810248410415, -0.6732524038492543, 0.5090519257469152],
            ],
        ),
        (
            "ur5.urdf",
            &[0.6062, 0.3394, 1.7002, 0.2869, 1.3832, 1.6087],
            [
                0.01058579295267971,
                0.15883062190073297,
                -0.3961976307332266,
            ],
            [
                [
                    -0.6599729685596895,
                    -0.6149098022863205,
                    -0.43164987643078156,
                ],
                [-0.2306113488274986, -0.3810015274254852, 0.895352579653071],
                [-0.7150203399641669, 0.6904518601261387, 0.10964553016827448],
            ],
        ),
        (
            "panda.urdf",
            &[1.4546, 0.305, -1.507, -1.2003, -2.2556, 2.4471, -0.2917],
            [0.6175910995627003, 0.11142336873552261, 0.9574804980932089],
            [
                [0.5732857668758728, 0.5903324622895396, 0.5681998006552903],
                [
                    -0.5168166026693003,
                    0.7986498498373966,
                    -0.30831642278682875,
                ],
                [
                    -0.6358018784990377,
                    -0.11690167373426791,
                    0.7629482092352153,
                ],
            ],
        ),
        (
            "panda.urdf",
            &[1.8239, 0.6529, 1.0395, -2.384, -1.4399, 2.9394, 2.4877],
            [
                -0.5318682451786568,
                0.025427513583953613,
                0.13058765395975808,
            ],
            [
                [-0.6616439903580387, 0.6090269450542166, -0.4373938845263157],
                [0.7233105263981443, 0.6721432567037121, -0.15825714792503706],
                [
                    0.19760848267402664,
                    -0.42108149171586257,
                    -0.8852351466755107,
                ],
            ],
        ),
        (
            "rail_irb120.toml",
            &[1.1103, 2.8778, 0.0522, -0.982, -0.8914, 0.2406, -1.2473],
            [
                -0.3827453497224147,
                -1.7554089343733714,
                -0.22864979598618898,
            ],
            [
                [-0.5281085823083544, 0.4697260086739131, -0.7074311288510952],
                [0.8126395933664969, 0.5212958146662309, -0.2605140397456632],
                [
                    0.24641066654143562,
                    -0.7124662450858605,
                    -0.6570187463290983,
                ],
            ],
        ),
        (
            "rail_irb120.toml",
            &[0.4149, 2.1683, 0.7832, 0.5923, -2.6544, 0.8833, -0.8187],
            [0.236103918280418, -1.1292651431057052, -0.27636188492592995],
            [
                [-0.40694866817566633, -0.623730549138855, 0.6673477231106685],
                [-0.9131554739776961, 0.2592030031615296, -0.3145804881053703],
                [
                    0.023234926611037487,
                    -0.7374103370735905,
                    -0.6750452821569775,
                ],
            ],
        ),
    ];
    for (file, q, position, rotation) in POSES {
        let selection = ChainSelection {
            base_link: None,
            tip_link: (file == "panda.urdf").then(|| "panda_hand_tcp".to_string()),
        };
        let model = load_model(&fixture(file), &selection).unwrap();
        let mut data = KinematicsData::new(&model);
        data.update(&model, q).unwrap();
        let pose = data.base_from_tool();
        let rot = pose.rotation.matrix();
        for i in 0..3 {
            let dp = (pose.translation.vector[i] - position[i]).abs();
            assert!(dp < 1e-12, "{file} at {q:?}: position[{i}] off by {dp:e} m");
            for j in 0..3 {
                let dr = (rot[(i, j)] - rotation[i][j]).abs();
                assert!(
                    dr < 1e-12,
                    "{file} at {q:?}: rotation[{i}][{j}] off by {dr:e}"
                );
            }
        }
    }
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

/// Regression: the margin of a prismatic joint (C's rail, in m) read `q_C1 margin = … rad` in the
/// claims' rows (`results.md`, the report).
#[test]
fn a_prismatic_joints_margin_is_in_metres() {
    let claims = "\n[[expect]]\nid = \"rail_kept\"\npaper = \"x\"\ncheck = \"joint_margin\"\narm = \"c\"\njoint = 1\nmin_rad = 0.0\n\n[[expect]]\nid = \"elbow_kept\"\npaper = \"x\"\ncheck = \"joint_margin\"\narm = \"a\"\njoint = 3\nmin_rad = 0.0\n";
    let scenario = three_arms(|t| t + claims).unwrap();
    let summary = run_summary(&scenario).unwrap();
    let rows = evaluate_all(&scenario, &summary, &mut |_| Err("no other run".into()));
    assert!(
        rows[0].measured.starts_with("q_C1 margin = ") && rows[0].measured.ends_with(" m"),
        "{rows:?}"
    );
    assert!(
        rows[1].measured.starts_with("q_A3 margin = ") && rows[1].measured.ends_with(" rad"),
        "{rows:?}"
    );
    assert!(rows.iter().all(|r| r.passed), "{rows:?}");
}

/// Open (docs/controller.md, "Known limitations under acceleration bounds"): with hard
/// bounds in the exact form and an acceleration bound, a held arm stretched out by an unreachable
/// master target swings at its speed bound instead of settling (`repro_unreachable_chatter.toml`:
/// the Panda's q_B4 at up to 2 rad/s, changing sign 14 times from 6 s to 9 s; without the
/// acceleration bound, without hard bounds or in the paper's form it stays below 7e-3 rad/s).
/// The status is true meanwhile (level 1 met, level 2 damped and not met).
#[test]
#[ignore = "defect not fixed: a limit cycle under acceleration bounds near a singularity"]
fn an_arm_stretched_by_an_unreachable_target_settles_under_acceleration_bounds() {
    let path = fixture("repro_unreachable_chatter.toml");
    let scenario = Scenario::load(&path).unwrap();
    let mut sim = Simulation::new(&scenario).unwrap();
    let b4 = scenario.rig.offset(1) + 3;
    let mut fastest = 0.0f64;
    while let Some(record) = sim.step() {
        let t = record.time_s;
        assert!(record.status.levels[0].met, "level 1 at {t} s");
        if (6.0..=9.0).contains(&t) {
            fastest = fastest.max(sim.command()[b4].abs());
        }
    }
    assert!(
        fastest < 0.01,
        "q_B4 at up to {fastest} rad/s from 6 s to 9 s"
    );
}

/// Open (docs/controller.md, "Known limitations under acceleration bounds"): the cell
/// of `three_arms.toml` in the paper's form of the hierarchy. From rest, with B's acceleration
/// bound (20 rad/s²), level 1 is met with B's joints 2-6 saturated at the acceleration edges and
/// level 2 (the master's pose) gets scale 0 from the second step on, at every step of the run
/// (2000 of 2001): the master leaves its path by 0.29 m in 2 s and B's joints 2 and 5 are driven
/// to their model bounds (1.7628, 2.8973). The same file without `max_joint_acceleration` scales
/// no level, keeps the paper form's own path error (1.8e-2 m) and B's joints 2 and 5 below 0.23
/// rad; in the exact form the path error is 3.4e-6 m. The status is true meanwhile (level 2 not
/// met, scale 0).
#[test]
#[ignore = "defect not fixed: the paper form under acceleration bounds drops level 2 for the whole run"]
fn the_paper_form_keeps_the_master_on_its_path_under_acceleration_bounds() {
    let scenario = three_arms(|t| {
        let exact = "hierarchy = \"exact\"";
        assert!(t.contains(exact));
        t.replacen(exact, "hierarchy = \"paper\"", 1)
    })
    .unwrap();
    let summary = run_summary(&scenario).unwrap();
    let master = &summary.levels[1];
    assert!(
        master.min_scale > 0.5,
        "level 2 scaled to {} in {} steps",
        master.min_scale,
        master.steps_scaled
    );
    assert!(
        summary.max_path_error_m < 0.05,
        "{}",
        summary.max_path_error_m
    );
}

/// The Panda URDF has branches below its base (the hand's fingers): without `tip_link` the error
/// is the missing key's, `arms.b.tip_link` at its table's line, and lists the leaves to choose from
/// (it named `arms.b.model`).
#[test]
fn a_urdf_of_several_leaves_without_a_tip_link_names_the_tip_link_key() {
    let tip = "tip_link = \"panda_hand_tcp\"\n";
    let e = three_arms(|t| {
        assert!(t.contains(tip));
        t.replacen(tip, "", 1)
    })
    .unwrap_err();
    assert!(e.contains("arms.b.tip_link"), "{e}");
    assert!(e.contains("panda_hand_tcp") && e.contains("(line "), "{e}");
}
