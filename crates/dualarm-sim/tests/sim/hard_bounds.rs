//! The scenario contract of hard joint bounds: `[controller] hard_bounds`, `latency_periods` and
//! `max_scale_rise_per_s`, `max_velocity` and `max_acceleration` on `joint_limits` entries, the
//! bounds built from the models' ranges narrowed by the entries, the summary's keys; the hard
//! versions of the paper's cases keep every bound where the soft ones do not.

use std::path::Path;

use dualarm_sim::scenario::Scenario;
use dualarm_sim::sim::{no_progress, run_summary};

use crate::paper_claims::cached_summary;
use crate::scenario_files::{assert_names, base, root};
use dualarm_sim::sim::claims::RunKey;

fn parse(text: &str) -> Scenario {
    Scenario::parse(text, Path::new("ok.toml")).unwrap_or_else(|e| panic!("{e}"))
}

/// The test base with more `[controller]` keys.
fn with_controller(text: &str, lines: &str) -> String {
    text.replacen(
        "[controller]\nactivation = \"smooth\"",
        &format!("[controller]\nactivation = \"smooth\"\n{lines}"),
        1,
    )
}

#[test]
#[allow(clippy::approx_constant)] // 3.14 is Table 1's limit, not π
fn hard_bounds_default_to_on_where_a_position_bound_is_given_and_narrow_the_model_range() {
    // The test base's planar arms have no model range but two joint_limits entries: on.
    let s = parse(&base());
    let bounds = s
        .controller
        .bounds
        .as_ref()
        .expect("hard bounds by default");
    assert_eq!(bounds.period_s, 0.01);
    assert_eq!(
        (bounds.joints[1].lower, bounds.joints[1].upper),
        (-1.7, 3.14)
    );
    assert_eq!(
        (bounds.joints[3].lower, bounds.joints[3].upper),
        (-0.7, 3.14)
    );
    assert!(bounds.joints[0].lower == f64::NEG_INFINITY && bounds.joints[0].max_velocity == 10.0);
    // Said off: none.
    let off = parse(&with_controller(&base(), "hard_bounds = false"));
    assert!(off.controller.bounds.is_none());
    // Entries' speed and acceleration bounds; the speed capped by max_joint_speed.
    let text = base().replacen(
        "gain = 20.0",
        "gain = 20.0\nmax_velocity = 0.5\nmax_acceleration = 4.0",
        1,
    );
    let s = parse(&with_controller(&text, "max_joint_speed = 2.0"));
    let bounds = s.controller.bounds.as_ref().unwrap();
    assert_eq!(bounds.joints[1].max_velocity, 0.5);
    assert_eq!(bounds.joints[1].max_acceleration, 4.0);
    assert_eq!(bounds.joints[0].max_velocity, 2.0);
    assert!(bounds.joints[0].max_acceleration.is_infinite());
    // A model's range, narrowed by an entry: the Jaco's q_A3 (Kinova Q3 in [0.33, 5.95] rad) and
    // Table 4's [0.1, 0.59] give [0.33, 0.59].
    let case_b = Scenario::load(&root().join("scenarios/paper/caseB_ideal_hard.toml")).unwrap();
    let b = &case_b.controller.bounds.as_ref().unwrap().joints[2];
    assert!(
        (b.lower - 0.3316125578789226).abs() < 1e-12 && b.upper == 0.59,
        "{b:?}"
    );
}

/// `arms.X.max_joint_acceleration` bounds every joint of that arm whose entry gives no
/// `max_acceleration` (an entry's own wins), no joint of another arm; refused without hard bounds
/// and out of range, by name and line.
#[test]
fn an_arms_acceleration_bound_fills_its_joints_without_one() {
    let text = base()
        .replacen("gain = 20.0", "gain = 20.0\nmax_acceleration = 4.0", 1)
        .replacen(
            "initial_joints = [0.3, 1.2, -0.6]",
            "initial_joints = [0.3, 1.2, -0.6]\nmax_joint_acceleration = 7.5",
            1,
        );
    let s = parse(&text);
    let bounds = s.controller.bounds.as_ref().unwrap();
    let accelerations: Vec<f64> = bounds.joints.iter().map(|j| j.max_acceleration).collect();
    assert_eq!(&accelerations[..3], &[7.5, 4.0, 7.5]);
    assert!(accelerations[3..].iter().all(|a| a.is_infinite()));
    let key = "arms.a.max_joint_acceleration";
    let off = with_controller(
        &base().replacen(
            "initial_joints = [0.3, 1.2, -0.6]",
            "initial_joints = [0.3, 1.2, -0.6]\nmax_joint_acceleration = 7.5",
            1,
        ),
        "hard_bounds = false",
    );
    assert_names(&off, key, &["hard_bounds = true", "(line "]);
    // Off for want of any position bound (planar arms without entries): refused too, not ignored.
    let start = base().find("[[arms.a.joint_limits]]").unwrap();
    let end = base().find("[relative]").unwrap();
    let unbounded = format!(
        "{}[arms.b]\nmodel = \"{}\"\nbase = {{ xyz = [3.0, 0.0, 0.0], rpy = [0.0, 0.0, 3.141592653589793] }}\ninitial_joints = [0.4, -1.0, 0.3]\nmax_joint_acceleration = 7.5\n{}",
        &base()[..start],
        root().join("models/planar3r.toml").display(),
        &base()[end..]
    );
    assert!(
        parse(&unbounded.replace("max_joint_acceleration = 7.5\n", ""))
            .controller
            .bounds
            .is_none()
    );
    assert_names(
        &unbounded,
        "arms.b.max_joint_acceleration",
        &["only with hard bounds"],
    );
    for bad in ["0.0", "-2.0", "2e6"] {
        let text = base().replacen(
            "initial_joints = [0.3, 1.2, -0.6]",
            &format!("initial_joints = [0.3, 1.2, -0.6]\nmax_joint_acceleration = {bad}"),
            1,
        );
        assert_names(&text, key, &["(0, 1e6] rad/s² or m/s²"]);
    }
}

#[test]
fn speed_and_acceleration_bounds_without_hard_bounds_are_refused_by_name() {
    let text = with_controller(
        &base().replacen("gain = 20.0", "gain = 20.0\nmax_velocity = 0.5", 1),
        "hard_bounds = false",
    );
    assert_names(
        &text,
        "arms.a.joint_limits[0].max_velocity",
        &["hard_bounds = true"],
    );
    let text = base().replacen("gain = 20.0", "gain = 20.0\nmax_acceleration = 0.0", 1);
    assert_names(
        &text,
        "arms.a.joint_limits[0].max_acceleration",
        &["(0, 1e6]"],
    );
    let text = base().replacen("gain = 20.0", "gain = 20.0\nmax_velocity = -1.0", 1);
    assert_names(&text, "arms.a.joint_limits[0].max_velocity", &["(0, 1000]"]);
    let text = with_controller(&base(), "hard_bound = true");
    let e = Scenario::parse(&text, Path::new("bad.toml")).unwrap_err();
    assert!(e.to_string().contains("hard_bound"), "{e}");
}

/// `latency_periods` reaches the bounds; it is refused without hard bounds, and out of range, by
/// name and line.
#[test]
fn the_latency_reaches_the_bounds_and_is_refused_without_them_by_name() {
    let s = parse(&with_controller(&base(), "latency_periods = 3"));
    assert_eq!(s.controller.bounds.as_ref().unwrap().latency_periods, 3);
    assert_eq!(parse(&base()).controller.bounds.unwrap().latency_periods, 0);
    let text = with_controller(&base(), "hard_bounds = false\nlatency_periods = 1");
    assert_names(
        &text,
        "controller.latency_periods",
        &["only with hard bounds", "(line "],
    );
    for bad in ["-1", "101"] {
        let text = with_controller(&base(), &format!("latency_periods = {bad}"));
        assert_names(&text, "controller.latency_periods", &["0..=100"]);
    }
}

/// `max_scale_rise_per_s` reaches the bounds (default: none, +∞); it is refused without hard
/// bounds, and out of range, by name and line.
#[test]
fn the_scale_rise_limit_reaches_the_bounds_and_is_refused_without_them_by_name() {
    let s = parse(&with_controller(&base(), "max_scale_rise_per_s = 2.5"));
    assert_eq!(
        s.controller.bounds.as_ref().unwrap().max_scale_rise_per_s,
        2.5
    );
    let default = parse(&base())
        .controller
        .bounds
        .unwrap()
        .max_scale_rise_per_s;
    assert_eq!(default, f64::INFINITY);
    let text = with_controller(&base(), "hard_bounds = false\nmax_scale_rise_per_s = 2.0");
    assert_names(
        &text,
        "controller.max_scale_rise_per_s",
        &["only with hard bounds", "(line "],
    );
    for bad in ["0.0", "-1.0", "2e6", "nan", "inf"] {
        let text = with_controller(&base(), &format!("max_scale_rise_per_s = {bad}"));
        assert_names(&text, "controller.max_scale_rise_per_s", &["(0, 1e6] 1/s"]);
    }
}

/// The test base with a faster line and a tight limit around q_A2's start (1.2 rad), without
/// repulsion: a soft run crosses it, a hard one is held at it.
fn crossing() -> String {
    base()
        .replace("velocity = [0.01, 0.0]", "velocity = [0.3, 0.0]")
        .replacen(
            "lower = -1.7\nupper = 3.14\nband = 0.2\ngain = 20.0",
            "lower = 1.15\nupper = 1.25\nband = 0.01\ngain = 0.0",
            1,
        )
}

#[test]
fn the_summary_says_how_far_a_bound_was_crossed_and_how_long_the_bounds_acted() {
    let text = crossing();
    let soft = run_summary(&parse(&with_controller(&text, "hard_bounds = false"))).unwrap();
    let hard = run_summary(&parse(&text)).unwrap();
    assert!(!soft.hard_bounds && hard.hard_bounds);
    assert!(
        soft.max_bound_violation_rad > 1e-3,
        "{}",
        soft.max_bound_violation_rad
    );
    assert_eq!(hard.max_bound_violation_rad, 0.0);
    assert!(hard.time_saturated_s > 0.0 && soft.time_saturated_s == 0.0);
    assert!(hard.levels.iter().all(|l| l.min_scale <= 1.0));
    assert!(soft
        .levels
        .iter()
        .all(|l| l.min_scale == 1.0 && l.steps_scaled == 0));
    let json = serde_json::to_value(&hard).unwrap();
    for key in ["hard_bounds", "max_bound_violation_rad", "time_saturated_s"] {
        assert!(json.get(key).is_some(), "{key}");
    }
    assert!(json["levels"][0].get("min_scale").is_some());
    // The bounds' settings: the latency (0 by default) with hard bounds, the rise limit only when
    // set; neither without hard bounds.
    assert_eq!(json["latency_periods"], 0);
    assert!(json.get("max_scale_rise_per_s").is_none());
    let soft_json = serde_json::to_value(&soft).unwrap();
    assert!(soft_json.get("latency_periods").is_none());
    assert!(soft_json.get("max_scale_rise_per_s").is_none());
    let set = with_controller(&text, "latency_periods = 1\nmax_scale_rise_per_s = 3.0");
    let settings = run_summary(&parse(&set)).unwrap();
    assert_eq!(
        (settings.latency_periods, settings.max_scale_rise_per_s),
        (Some(1), Some(3.0))
    );
    // The per-level scale as a claim's metric.
    let metric = dualarm_sim::scenario::Metric::parse("level_2_min_scale").unwrap();
    assert_eq!(metric.to_string(), "level_2_min_scale");
    assert_eq!(hard.value(&metric), Some(hard.levels[1].min_scale));
    assert!(dualarm_sim::scenario::Metric::parse("level_0_min_scale").is_none());
}

/// A run's log and summary.
fn logged_run(scenario: &Scenario) -> (Vec<String>, Vec<Vec<f64>>, dualarm_sim::sim::Summary) {
    let mut bytes = Vec::new();
    let summary = {
        let mut log = dualarm_sim::sim::CsvLog::new(&mut bytes, scenario).unwrap();
        let mut sim = dualarm_sim::sim::Simulation::new(scenario).unwrap();
        sim.run(Some(&mut log), &mut no_progress).unwrap();
        sim.summary()
    };
    let text = String::from_utf8(bytes).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows, summary)
}

/// With hard bounds the log says, step by step, whether SNS ran, how many joints sat at an edge and
/// each level's scale; the summary's time saturated and per-level minimum scales are those of the
/// log's columns. Without hard bounds the columns are absent.
#[test]
fn the_log_has_the_bounds_columns_of_every_step_and_they_agree_with_the_summary() {
    let text = crossing();
    let hard = parse(&text);
    let soft = parse(&with_controller(&text, "hard_bounds = false"));
    let (soft_header, ..) = logged_run(&soft);
    for column in ["bounds_active", "at_edge", "level1_scale"] {
        assert!(!soft_header.iter().any(|c| c == column), "{column}");
    }
    let (header, rows, summary) = logged_run(&hard);
    let index = |name: &str| {
        header
            .iter()
            .position(|c| c == name)
            .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
    };
    let levels = summary.levels.len();
    assert_eq!(header.last().unwrap(), &format!("level{levels}_scale"));
    let (active, at_edge) = (index("bounds_active"), index("at_edge"));
    assert!(rows.iter().all(|r| r.len() == header.len()));
    // The log has every step (the test base logs each one), the first being the initial state.
    let dt = hard.period_s;
    let active_steps = rows.iter().filter(|r| r[active] == 1.0).count();
    assert!(rows.iter().all(|r| r[active] == 0.0 || r[active] == 1.0));
    assert!(active_steps > 0);
    assert!(
        (active_steps as f64 * dt - summary.time_saturated_s).abs() < 1e-9,
        "{active_steps} steps of {dt} s against {} s",
        summary.time_saturated_s
    );
    assert!(rows.iter().any(|r| r[at_edge] >= 1.0));
    for level in 1..=levels {
        let column = index(&format!("level{level}_scale"));
        assert!(rows.iter().all(|r| (0.0..=1.0).contains(&r[column])));
        let min = rows.iter().map(|r| r[column]).fold(1.0, f64::min);
        assert_eq!(min, summary.levels[level - 1].min_scale, "level {level}");
    }
}

#[test]
fn case_three_with_hard_bounds_keeps_q_b1_where_the_soft_case_crosses_it() {
    let run = |file: &str| {
        cached_summary(&RunKey {
            path: root().join("scenarios/paper").join(file),
            without_avoidance: false,
        })
        .unwrap()
    };
    let soft = run("case3_pib_exact.toml");
    let hard = run("case3_pib_exact_hard.toml");
    assert!(soft.max_bound_violation_rad > 0.1);
    assert_eq!(hard.max_bound_violation_rad, 0.0);
    // The price: q_B1 held at its limit leaves A's task no joint to move with (Case III has no
    // redundancy for it), so level 2 is scaled towards zero and the path is not followed.
    assert!(hard.levels[1].min_scale < 1e-6, "{:?}", hard.levels[1]);
    assert!(hard.max_path_error_m > 10.0 * soft.max_path_error_m);
    assert!(hard.max_relative_position_error_m < 1e-6);
}

/// `models/planar3r.toml` with a speed limit (`max_velocity`, rad/s) on each joint, written into
/// `dir`; returns its path.
fn planar_with_speed_limits(dir: &Path, speeds: [f64; 3]) -> std::path::PathBuf {
    let text = std::fs::read_to_string(root().join("models/planar3r.toml")).unwrap();
    let mut blocks = text.split("[[joints]]");
    let mut out = blocks.next().unwrap().to_string();
    for (block, v) in blocks.zip(speeds) {
        out.push_str(&format!(
            "[[joints]]{}\nmax_velocity = {v}\n\n",
            block.trim_end()
        ));
    }
    let path = dir.join("planar3r_slow.toml");
    std::fs::write(&path, out).unwrap();
    path
}

#[test]
fn the_speed_bound_is_the_smallest_of_the_model_limit_max_joint_speed_and_the_entry() {
    let dir = tempfile::tempdir().unwrap();
    let model = planar_with_speed_limits(dir.path(), [0.05, 3.0, 0.1]);
    let text = base().replace(
        root().join("models/planar3r.toml").to_str().unwrap(),
        model.to_str().unwrap(),
    );
    // a's joint 2 has an entry: 0.5 (below the model's 3.0) narrows it; b's joint 1 an entry of
    // 5.0 (above the model's 0.05) leaves the model's limit.
    let text = text
        .replacen("gain = 20.0", "gain = 20.0\nmax_velocity = 0.5", 1)
        .replacen(
            "upper_threshold = 2.94\ngain = 20.0",
            "upper_threshold = 2.94\ngain = 20.0\nmax_velocity = 5.0",
            1,
        );
    let s = parse(&with_controller(&text, "max_joint_speed = 2.0"));
    let speeds: Vec<f64> = s
        .controller
        .bounds
        .as_ref()
        .unwrap()
        .joints
        .iter()
        .map(|j| j.max_velocity)
        .collect();
    // a: min(0.05, 2) | min(3, 2, 0.5) | min(0.1, 2); b: min(0.05, 2, 5) | min(3, 2) | 0.1.
    assert_eq!(speeds, [0.05, 0.5, 0.1, 0.05, 2.0, 0.1]);
    // Without hard bounds the model's limits are not used (the paper's controller).
    let soft = parse(&with_controller(
        &text
            .replace("max_velocity = 0.5\n", "")
            .replace("max_velocity = 5.0\n", ""),
        "hard_bounds = false",
    ));
    assert!(soft.controller.bounds.is_none());
}

#[test]
fn a_run_never_commands_a_joint_faster_than_its_model_limit_below_the_scenario_speed() {
    // A fast line (0.3 m/s): without the model's limits the joints move faster than they allow.
    let fast = base().replace("velocity = [0.01, 0.0]", "velocity = [0.3, 0.0]");
    let limits = [0.05, 0.2, 0.1];
    let largest = |scenario: &Scenario| {
        let mut sim = dualarm_sim::sim::Simulation::new(scenario).unwrap();
        let mut largest = [0.0f64; 6];
        while sim.step().is_some() {
            for (m, v) in largest.iter_mut().zip(sim.command()) {
                *m = m.max(v.abs());
            }
        }
        largest
    };
    let unlimited = largest(&parse(&fast));
    assert!(
        (0..6).any(|i| unlimited[i] > 1.5 * limits[i % 3]),
        "the test must drive a joint past its model limit: {unlimited:?}"
    );
    let dir = tempfile::tempdir().unwrap();
    let model = planar_with_speed_limits(dir.path(), limits);
    let text = fast.replace(
        root().join("models/planar3r.toml").to_str().unwrap(),
        model.to_str().unwrap(),
    );
    let s = parse(&text);
    assert_eq!(s.controller.max_joint_speed, 10.0, "the scenario's speed");
    let limited = largest(&s);
    for (i, v) in limited.iter().enumerate() {
        assert!(
            *v <= limits[i % 3],
            "stacked joint {i}: |q̇| = {v} above the model's {}",
            limits[i % 3]
        );
    }
    let summary = run_summary(&s).unwrap();
    assert!(summary.max_joint_velocity_rad_s <= 0.2);
    assert_eq!(summary.max_bound_violation_rad, 0.0);
}

/// With hard bounds `summary.json` lists every joint of the rig with the bounds the controller
/// kept and how the run kept them: the margins, speeds and command changes are those of the log's
/// columns; without hard bounds the list is absent.
#[test]
fn the_summary_lists_every_bounded_joint_with_the_margins_and_speeds_of_its_log() {
    let text = crossing().replacen("gain = 0.0", "gain = 0.0\nmax_acceleration = 40.0", 1);
    let scenario = parse(&text);
    let bounds = scenario.controller.bounds.clone().unwrap();
    let (header, rows, summary) = logged_run(&scenario);
    let column = |name: String| {
        let i = header.iter().position(|c| *c == name).unwrap();
        rows.iter().map(move |r| r[i])
    };
    assert_eq!(summary.bounded_joints.len(), bounds.joints.len());
    let dt = scenario.period_s;
    let mut violation = 0.0f64;
    for (entry, bound) in summary.bounded_joints.iter().zip(&bounds.joints) {
        let name = format!("{}{}", entry.arm, entry.joint);
        assert_eq!(entry.unit, "rad");
        assert_eq!(entry.lower, bound.lower.is_finite().then_some(bound.lower));
        assert_eq!(entry.upper, bound.upper.is_finite().then_some(bound.upper));
        assert_eq!(entry.max_velocity, bound.max_velocity);
        let margin = column(format!("q{name}"))
            .map(|q| (q - bound.lower).min(bound.upper - q))
            .fold(f64::INFINITY, f64::min);
        assert_eq!(
            entry.min_margin,
            margin.is_finite().then_some(margin),
            "{name}"
        );
        assert_eq!(entry.violated, margin < 0.0);
        violation = violation.max(-margin);
        let dq: Vec<f64> = column(format!("dq{name}")).collect();
        let speed = dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert_eq!(entry.max_speed, speed, "{name}");
        assert!(!entry.speed_exceeded && speed <= bound.max_velocity);
        match entry.max_acceleration {
            Some(a) => {
                assert_eq!(a, bound.max_acceleration);
                // The first command's change from rest included.
                let change = std::iter::once(0.0)
                    .chain(dq.iter().copied())
                    .collect::<Vec<_>>()
                    .windows(2)
                    .map(|w| (w[1] - w[0]).abs() / dt)
                    .fold(0.0f64, f64::max);
                assert_eq!(entry.max_command_change_per_s, Some(change), "{name}");
                assert!(change <= a * (1.0 + 1e-9), "{name}: {change} > {a}");
            }
            None => assert!(bound.max_acceleration.is_infinite()),
        }
    }
    // The entry narrowed q_A2 to [1.15, 1.25] and gave it an acceleration bound; the run held it
    // at its bound.
    let a2 = &summary.bounded_joints[1];
    assert_eq!((a2.lower, a2.upper), (Some(1.15), Some(1.25)));
    assert_eq!(a2.max_acceleration, Some(40.0));
    assert!(a2.min_margin.unwrap() < 1e-3, "{a2:?}");
    assert_eq!(summary.max_bound_violation_rad, violation.max(0.0));
    let json = serde_json::to_value(&summary).unwrap();
    assert_eq!(json["bounded_joints"][1]["upper"], 1.25);
    let soft = run_summary(&parse(&with_controller(&crossing(), "hard_bounds = false"))).unwrap();
    assert!(serde_json::to_value(&soft)
        .unwrap()
        .get("bounded_joints")
        .is_none());
}
