//! `dualarm plot`: figures from run directories built here (a planar run and a Jaco + LWR-like
//! 13-joint run, with synthetic logs in the columns of `dualarm::sim::CsvLog`), checked as a reader
//! would: every figure kind present, SVGs that parse with the expected series, PNGs that decode with
//! the expected size and with text on them; bad run directories refused with the file and line; the
//! report of a reproduce-like directory self-contained, with the table and the figures.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_dualarm");

/// A limited joint of a fixture: arm, joint (from 1), lower and upper limits, band β.
type Limit = (char, usize, f64, f64, f64);

/// What a synthetic run looks like.
struct Fixture {
    n_a: usize,
    n_b: usize,
    limits: Vec<Limit>,
    planar: bool,
    rows: usize,
    /// Multiplies the commanded velocities (a "binary" twin has jumps).
    jumpy: bool,
}

// 3.14 is the paper's q_Lmax of Table 1, not π.
#[allow(clippy::approx_constant)]
fn planar() -> Fixture {
    Fixture {
        n_a: 3,
        n_b: 3,
        // Table 1 of the paper: q_A2 and q_B1.
        limits: vec![('a', 2, -1.7, 3.14, 0.2), ('b', 1, -0.7, 3.14, 0.2)],
        planar: true,
        rows: 501,
        jumpy: false,
    }
}

fn jaco_lwr() -> Fixture {
    Fixture {
        n_a: 6,
        n_b: 7,
        // Table 4 of the paper: q_A3 (Jaco) and q_B1 (LWR).
        limits: vec![('a', 3, 0.1, 0.59, 0.05), ('b', 1, 0.1, 0.88, 0.05)],
        planar: false,
        rows: 801,
        jumpy: false,
    }
}

/// The header of `dualarm::sim::log::header` for this fixture.
fn header(f: &Fixture) -> Vec<String> {
    let mut cols = vec!["time_s".to_string()];
    cols.extend((1..=f.n_a).map(|i| format!("qa{i}")));
    cols.extend((1..=f.n_b).map(|i| format!("qb{i}")));
    cols.extend((1..=f.n_a).map(|i| format!("dqa{i}")));
    cols.extend((1..=f.n_b).map(|i| format!("dqb{i}")));
    for (arm, j, ..) in &f.limits {
        cols.push(format!("w_{arm}{j}"));
        cols.push(format!("dqplus_{arm}{j}"));
    }
    // The log's own trailing columns: the fixture follows the writer.
    cols.extend(
        dualarm_sim::sim::log::TRAILING_COLUMNS
            .iter()
            .map(|c| c.to_string()),
    );
    cols
}

/// The log text: limited joints dip into their band (past the threshold) in the middle of the run.
fn log_text(f: &Fixture) -> String {
    let dt = 0.01;
    let duration = (f.rows - 1) as f64 * dt;
    let mut s = header(f).join(",");
    s.push('\n');
    for k in 0..f.rows {
        let t = k as f64 * dt;
        let phase = (std::f64::consts::PI * t / duration).sin();
        let q = |arm: char, j: usize| -> f64 {
            match f.limits.iter().find(|l| l.0 == arm && l.1 == j) {
                Some(&(_, _, lower, _, band)) => lower + band * (2.0 - 1.6 * phase),
                None => 0.3 * j as f64 + 0.4 * (0.5 * t + j as f64).sin(),
            }
        };
        let dq = |i: usize| -> f64 {
            let v = 0.05 * (0.7 * t + i as f64).cos();
            if f.jumpy && (t * 4.0).fract() < 0.5 {
                v + 0.02
            } else {
                v
            }
        };
        let mut row: Vec<f64> = vec![t];
        row.extend((1..=f.n_a).map(|j| q('a', j)));
        row.extend((1..=f.n_b).map(|j| q('b', j)));
        row.extend((1..=f.n_a + f.n_b).map(dq));
        let mut critical = false;
        for &(arm, j, lower, _, band) in &f.limits {
            let qi = q(arm, j);
            let past = qi < lower + band;
            critical |= past;
            let w = if past { 0.5 } else { 0.0 };
            row.push(w);
            row.push(20.0 * w * (lower + band - qi));
        }
        row.extend([1e-6 * phase, 2e-6 * phase, 0.015 * phase, 0.01 * phase]);
        let (a_des, a) = if f.planar {
            let x = 1.0 + t / duration;
            ([x, 1.5, 0.0], [x, 1.5 + 0.01 * phase, 0.0])
        } else {
            let angle = 2.0 * std::f64::consts::PI * t / duration;
            let d = [
                0.262,
                -0.258 + 0.04 * (1.0 - angle.cos()),
                0.388 + 0.04 * angle.sin(),
            ];
            (d, [d[0] + 0.002 * phase, d[1] + 0.01 * phase, d[2]])
        };
        let offset = if f.planar {
            [0.5, 0.0, 0.0]
        } else {
            [0.0, 0.5, 0.0]
        };
        row.extend(a_des);
        row.extend(a);
        row.extend((0..3).map(|i| a_des[i] + offset[i]));
        row.extend((0..3).map(|i| a[i] + offset[i]));
        row.push(if critical { 1.0 } else { 0.0 });
        let fields: Vec<String> = row.iter().map(|v| v.to_string()).collect();
        s.push_str(&fields.join(","));
        s.push('\n');
    }
    s
}

fn summary_json(
    f: &Fixture,
    activation: &str,
    scenario: Option<&Path>,
    thresholds: bool,
) -> String {
    let limits: Vec<serde_json::Value> = f
        .limits
        .iter()
        .map(|&(arm, joint, lower, upper, band)| {
            let mut v = serde_json::json!({
                "arm": arm.to_string(), "joint": joint, "lower_rad": lower, "upper_rad": upper,
                "min_margin_rad": 0.4 * band, "violated": false,
            });
            if thresholds {
                v["lower_threshold_rad"] = (lower + band).into();
                v["upper_threshold_rad"] = (upper - band).into();
            }
            v
        })
        .collect();
    let jump = if activation == "binary" { 0.02 } else { 0.001 };
    let mut s = serde_json::json!({
        "scenario": "fixture",
        "robot": "ideal",
        "hierarchy": "paper",
        "activation": activation,
        "repulsion_target": "centre",
        "orientation_error": "cross",
        "priority": "I",
        "duration_s": (f.rows - 1) as f64 * 0.01,
        "max_relative_position_error_m": 1e-6,
        "max_path_error_m": 0.015,
        "max_joint_velocity_rad_s": 0.07,
        "max_joint_velocity_jump_rad_s": jump,
        "max_joint_acceleration_jump_rad_s2": jump * 100.0,
        "joint_limits": limits,
    });
    if let Some(p) = scenario {
        s["scenario_path"] = p.display().to_string().into();
    }
    serde_json::to_string_pretty(&s).unwrap()
}

fn write_run(dir: &Path, f: &Fixture, activation: &str, scenario: Option<&Path>, thresholds: bool) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("log.csv"), log_text(f)).unwrap();
    std::fs::write(
        dir.join("summary.json"),
        summary_json(f, activation, scenario, thresholds),
    )
    .unwrap();
}

/// A planar scenario on the shipped planar 3R model, so that Fig. 3 has link geometry.
fn planar_scenario(dir: &Path) -> PathBuf {
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/planar3r.toml");
    let path = dir.join("planar.toml");
    let text = format!(
        r#"name = "planar_fixture"
duration_s = 1.0
period_s = 0.01

[arms.a]
model = "{}"
initial_joints = [0.5, -1.0, 0.3]

[arms.b]
model = "{}"
base = {{ xyz = [2.5, 0.0, 0.0] }}
initial_joints = [1.0, 1.0, -0.5]

[relative]
components = ["x", "y", "rz"]

[task]
components = ["x", "y", "rz"]

[[arms.a.joint_limits]]
joint = 2
lower = -1.7
upper = 3.14
band = 0.2
gain = 20.0
"#,
        model.display(),
        model.display()
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn dualarm(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("run dualarm")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The figure kinds, and how many data series each draws, for a fixture.
fn expected_series(f: &Fixture, with_arms: bool) -> BTreeMap<&'static str, usize> {
    let mut m = BTreeMap::from([
        ("fig2a_activation", 2), // one band width: smooth and binary
        ("fig4_joint_space", 2), // one plane per limited joint here
        ("fig5_cartesian_paths", 4),
        ("fig6_joint_velocities", f.n_a + f.n_b + f.limits.len()),
        ("fig9_errors", 4),
        ("fig10_joint_limits", f.limits.len()),
    ]);
    if with_arms {
        m.insert("fig3_arms", 6); // two configurations × (arm A, arm B, object)
    }
    m
}

/// Parses an SVG and returns (width, height, data-series ids, limit polylines, threshold ones).
fn svg_facts(path: &Path) -> (u32, u32, Vec<String>, usize, usize) {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text)
        .unwrap_or_else(|e| panic!("{} is not XML: {e}", path.display()));
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    let w = root.attribute("width").unwrap().parse().unwrap();
    let h = root.attribute("height").unwrap().parse().unwrap();
    let polylines = || {
        doc.descendants()
            .filter(|n| n.is_element() && n.tag_name().name() == "polyline")
    };
    let series = polylines()
        .filter(|n| n.attribute("class") == Some("series"))
        .map(|n| n.attribute("data-series").unwrap_or("").to_string())
        .collect();
    let count = |class: &str| {
        polylines()
            .filter(|n| n.attribute("class") == Some(class))
            .count()
    };
    let texts = doc
        .descendants()
        .filter(|n| n.is_element() && n.tag_name().name() == "text")
        .count();
    assert!(
        texts > 5,
        "{}: axis labels and legends are text",
        path.display()
    );
    (w, h, series, count("limit"), count("threshold"))
}

/// Decodes a PNG; returns its size and the number of dark pixels in its title band.
fn png_facts(path: &Path) -> (u32, u32, usize) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder
        .read_info()
        .unwrap_or_else(|e| panic!("{} does not decode: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let stride = info.width as usize * 3;
    // The title is drawn in the top 52 px: text from the bundled font, whatever the machine has.
    let dark = buf[..stride * 52]
        .chunks(3)
        .filter(|p| p.iter().all(|&c| c < 100))
        .count();
    (info.width, info.height, dark)
}

fn check_figures(dir: &Path, f: &Fixture, with_arms: bool) {
    let expected = expected_series(f, with_arms);
    let mut stems: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    stems.sort();
    let mut want: Vec<String> = expected
        .keys()
        .flat_map(|k| [format!("{k}.png"), format!("{k}.svg")])
        .collect();
    want.sort();
    assert_eq!(stems, want, "figure files in {}", dir.display());
    for (stem, n) in &expected {
        let (w, h, series, limits, thresholds) = svg_facts(&dir.join(format!("{stem}.svg")));
        assert_eq!(series.len(), *n, "{stem}.svg data series: {series:?}");
        assert!(
            series.iter().all(|s| !s.is_empty()),
            "{stem}: unnamed series"
        );
        if matches!(
            *stem,
            "fig4_joint_space" | "fig10_joint_limits" | "fig2a_activation"
        ) {
            assert!(limits >= 1, "{stem}: limit lines");
            assert!(thresholds >= 1, "{stem}: threshold lines");
        }
        let (pw, ph, dark) = png_facts(&dir.join(format!("{stem}.png")));
        assert_eq!((pw, ph), (w, h), "{stem}.png has the SVG's size");
        assert!(dark > 200, "{stem}.png: no title text ({dark} dark pixels)");
    }
}

/// A run without any limited joint (no `joint_limits`, no repulsion columns): the figures of the
/// limits (Fig. 2a, 4, 10) are left out with a note each, the others drawn.
#[test]
fn a_run_without_limited_joints_leaves_out_the_figures_of_the_limits() {
    let tmp = tempfile::tempdir().unwrap();
    let f = Fixture {
        limits: Vec::new(),
        ..planar()
    };
    let run = tmp.path().join("run");
    write_run(&run, &f, "smooth", None, true);
    let out = dualarm(&["plot", run.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    for stem in ["fig2a_activation", "fig4_joint_space", "fig10_joint_limits"] {
        assert!(
            err.contains(&format!("{stem} not drawn: the run has no limited joint")),
            "{err}"
        );
        assert!(!run.join(format!("figures/{stem}.svg")).exists(), "{stem}");
    }
    for stem in [
        "fig5_cartesian_paths",
        "fig6_joint_velocities",
        "fig9_errors",
    ] {
        assert!(run.join(format!("figures/{stem}.svg")).exists(), "{stem}");
    }
}

#[test]
fn every_figure_kind_is_drawn_for_a_planar_run() {
    let tmp = tempfile::tempdir().unwrap();
    let f = planar();
    let scenario = planar_scenario(tmp.path());
    let run = tmp.path().join("run");
    write_run(&run, &f, "smooth", Some(&scenario), true);
    let out = dualarm(&["plot", run.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    check_figures(&run.join("figures"), &f, true);

    // The series are the log's columns, in drawing order.
    let (_, _, series, _, _) = svg_facts(&run.join("figures/fig6_joint_velocities.svg"));
    assert_eq!(
        series,
        [
            "dqa1",
            "dqa2",
            "dqa3",
            "dqb1",
            "dqb2",
            "dqb3",
            "dqplus_a2",
            "dqplus_b1"
        ]
    );
    let (_, _, series, _, _) = svg_facts(&run.join("figures/fig4_joint_space.svg"));
    assert_eq!(series, ["qa1_qa2", "qb1_qb2"], "the paper's q1-q2 planes");
}

#[test]
fn every_figure_kind_is_drawn_for_a_jaco_lwr_run_and_fig3_is_skipped_without_geometry() {
    let tmp = tempfile::tempdir().unwrap();
    let f = jaco_lwr();
    let run = tmp.path().join("run");
    write_run(&run, &f, "smooth", None, true);
    let figs = tmp.path().join("figs");
    let out = dualarm(&[
        "plot",
        run.to_str().unwrap(),
        "--out",
        figs.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("fig3_arms not drawn") && stderr(&out).contains("scenario_path"),
        "{}",
        stderr(&out)
    );
    check_figures(&figs, &f, false);
    let (_, _, series, _, _) = svg_facts(&figs.join("fig4_joint_space.svg"));
    assert_eq!(series, ["qa3_qa4", "qb1_qb2"]);
    // A 3-D run: each tool in the plane of its largest spread (here y-z), not x-y.
    let svg = std::fs::read_to_string(figs.join("fig5_cartesian_paths.svg")).unwrap();
    assert!(svg.contains("y-z plane"), "the circle's plane");
}

#[test]
fn missing_thresholds_are_noted_and_not_drawn() {
    let tmp = tempfile::tempdir().unwrap();
    let f = planar();
    let run = tmp.path().join("run");
    write_run(&run, &f, "smooth", None, false);
    let out = dualarm(&["plot", run.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("lower_threshold_rad"),
        "{}",
        stderr(&out)
    );
    let (_, _, series, limits, thresholds) = svg_facts(&run.join("figures/fig10_joint_limits.svg"));
    assert_eq!(series.len(), 2);
    assert!(limits >= 1);
    assert_eq!(thresholds, 0);
}

#[test]
fn a_run_directory_without_a_log_is_refused_naming_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let out = dualarm(&["plot", tmp.path().to_str().unwrap()]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains("log.csv") && err.contains("no such file"),
        "{err}"
    );

    let out = dualarm(&["plot", tmp.path().join("nowhere").to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("no such run directory"),
        "{}",
        stderr(&out)
    );
}

/// Writes a log whose line `bad_line` (from 1, header = 1) is replaced by `bad`, and returns
/// `dualarm plot`'s stderr after checking that it failed.
fn plot_malformed(bad_line: usize, bad: &str) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let f = planar();
    let run = tmp.path().join("run");
    write_run(&run, &f, "smooth", None, true);
    let text = log_text(&f);
    let mut lines: Vec<&str> = text.lines().collect();
    lines[bad_line - 1] = bad;
    std::fs::write(run.join("log.csv"), lines.join("\n")).unwrap();
    let out = dualarm(&["plot", run.to_str().unwrap()]);
    assert!(!out.status.success(), "a malformed log must fail");
    assert!(
        !run.join("figures").exists(),
        "nothing drawn from a bad log"
    );
    stderr(&out)
}

#[test]
fn a_malformed_log_is_refused_naming_the_file_and_line() {
    let err = plot_malformed(7, "0.05,1,2");
    assert!(err.contains("log.csv:7:"), "{err}");
    assert!(err.contains("row has 3 fields"), "{err}");

    let f = planar();
    let width = header(&f).len();
    let mut fields = vec!["0.1"; width];
    fields[2] = "abc";
    let err = plot_malformed(4, &fields.join(","));
    assert!(err.contains("log.csv:4:"), "{err}");
    assert!(
        err.contains("column 'qa2' (field 3): 'abc' is not a number"),
        "{err}"
    );

    let err = plot_malformed(1, &vec!["1"; width].join(","));
    assert!(
        err.contains("log.csv:1:") && err.contains("bad header"),
        "{err}"
    );
}

/// A regression: a NaN, a time of 1e300 s, times that stop increasing and a renamed column
/// were drawn (the last with a note); each is refused naming the file, the line and the column.
#[test]
fn a_corrupt_log_is_refused_naming_the_file_line_and_column() {
    let f = planar();
    let text = log_text(&f);
    let lines: Vec<&str> = text.lines().collect();
    // Line `n` (from 1) with field `i` (from 0) replaced.
    let with = |n: usize, i: usize, value: &str| {
        let mut fields: Vec<&str> = lines[n - 1].split(',').collect();
        fields[i] = value;
        fields.join(",")
    };
    let err = plot_malformed(5, &with(5, 1, "nan"));
    assert!(
        err.contains("log.csv:5: column 'qa1' (field 2): nan is not a finite number"),
        "{err}"
    );
    let err = plot_malformed(9, &with(9, 0, "1e300"));
    assert!(
        err.contains("log.csv:9: column 'time_s' (field 1): 1e300 is not a time of a run"),
        "{err}"
    );
    // From line 3 on every time is 0: line 4 is the first that does not increase.
    let err = plot_malformed(4, &with(4, 0, "0"));
    assert!(
        err.contains(
            "log.csv:4: column 'time_s' (field 1): 0 does not come after the previous row's 0.01 s"
        ),
        "{err}"
    );
    let err = plot_malformed(1, &lines[0].replacen("qa1,", "qz1,", 1));
    assert!(
        err.contains("log.csv:1: bad header: no column 'qa1'"),
        "{err}"
    );
    assert!(!err.contains("not drawn"), "{err}");
}

/// A regression: `dualarm plot --report` on a plain run directory wrote an empty report and
/// exited 0 (and the report then kept `dualarm run --force` from replacing the run).
#[test]
fn report_of_a_directory_that_reproduce_did_not_write_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    write_run(&run, &planar(), "smooth", None, true);
    let out = dualarm(&["plot", "--report", run.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains(&format!(
            "{}: not a `dualarm reproduce` output: it has no results.json or results.md",
            run.display()
        )) && err.contains("it is a run directory, whose figures `dualarm plot"),
        "{err}"
    );
    let mut names: Vec<String> = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["log.csv", "summary.json"], "nothing written");

    // Results without a single case: no reproduce output either.
    let empty = tmp.path().join("results_only");
    std::fs::create_dir(&empty).unwrap();
    std::fs::write(empty.join("results.md"), "# Reproduction\n").unwrap();
    let out = dualarm(&["plot", "--report", empty.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("it has no run directory (a sub-directory with log.csv"),
        "{}",
        stderr(&out)
    );
    assert!(!empty.join("report.html").exists());
}

/// A `dualarm reproduce`-like directory: a case, its binary twin, a results file.
fn reproduce_dir(root: &Path, results_json: bool) {
    let f = planar();
    let scenario = planar_scenario(root);
    write_run(&root.join("case1"), &f, "smooth", Some(&scenario), true);
    let jumpy = Fixture {
        jumpy: true,
        ..planar()
    };
    write_run(
        &root.join("case1_binary"),
        &jumpy,
        "binary",
        Some(&scenario),
        true,
    );
    std::fs::write(
        root.join("results.md"),
        "# Reproduction\n\n| case | claim |\n|---|---|\n| case1 | limit_kept_md |\n",
    )
    .unwrap();
    if results_json {
        // The shape `dualarm reproduce` writes (the report reads nothing else).
        let rows = serde_json::json!([
            {"case": "case1", "claim": "limit_kept", "paper": "q_A2 stays within its limit",
             "measured": "margin 0.08 rad", "bound": "≥ 0e0", "pass": true},
            {"case": "case1_binary", "claim": "velocity_jumps", "paper": "no jumps",
             "measured": "max_joint_velocity_jump_rad_s = 0.0200", "bound": "≤ 1e-3", "pass": false},
            {"case": "case1", "claim": "path_error_reported", "paper": "reported",
             "measured": "max_path_error_m = 0.0150", "bound": "reported", "pass": "reported"},
        ]);
        std::fs::write(root.join("results.json"), rows.to_string()).unwrap();
    }
}

fn assert_self_contained(html: &str) {
    let lower = html.to_lowercase();
    for bad in [
        "src=\"http",
        "src='http",
        "href=\"http",
        "href='http",
        "url(http",
        "url(\"http",
        "@import",
        "<link",
        "<script src",
        "src=\"//",
        "href=\"//",
    ] {
        assert!(
            !lower.contains(bad),
            "report.html refers outside itself: {bad}"
        );
    }
}

#[test]
fn the_report_is_one_self_contained_page_with_the_table_and_the_figures() {
    let tmp = tempfile::tempdir().unwrap();
    reproduce_dir(tmp.path(), true);
    let out = dualarm(&["plot", "--report", tmp.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let html = std::fs::read_to_string(tmp.path().join("report.html")).unwrap();
    assert_self_contained(&html);

    // The results table from results.json.
    assert!(html.contains("<table class=\"results\">"));
    for claim in ["limit_kept", "velocity_jumps", "path_error_reported"] {
        assert!(html.contains(&format!("<code>{claim}</code>")), "{claim}");
    }
    assert!(html.contains("class=\"fail\">FAIL</td>") && html.contains("class=\"pass\">pass</td>"));
    assert!(
        !html.contains("limit_kept_md"),
        "results.md is not used when results.json is there"
    );

    // Every case's figures inline: 7 figures per case, plus the smooth/binary comparison.
    assert_eq!(html.matches("<svg ").count(), 2 * 7 + 1);
    for case in ["case1", "case1_binary"] {
        for stem in ["fig2a_activation", "fig3_arms", "fig10_joint_limits"] {
            assert!(
                html.contains(&format!("id=\"case-{}-{stem}\"", case.replace('_', "-"))),
                "{case} {stem}"
            );
        }
    }
    // The comparison of smooth against binary activation, with the continuity metrics.
    assert!(html.contains("case1 (smooth) against case1_binary (binary)"));
    assert!(html.contains("max_joint_acceleration_jump_rad_s2"));
    assert!(html.contains("max_joint_velocity_jump_rad_s"));
    assert!(html.contains("data-series=\"dqa1\""));
    // Each case's facts name the controller's choices its summary records.
    for fact in [
        "activation: <b>smooth</b>",
        "repulsion target: <b>centre</b>",
        "orientation error: <b>cross</b>",
    ] {
        assert!(html.contains(fact), "{fact}");
    }
}

/// `dir/summary.json` of a run with hard joint bounds: the keys `dualarm run` adds to it.
fn make_hard(dir: &Path) {
    let path = dir.join("summary.json");
    let mut s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    s["hard_bounds"] = true.into();
    s["max_bound_violation_rad"] = 0.0.into();
    s["time_saturated_s"] = 1.25.into();
    s["max_path_error_m"] = 0.0375.into();
    s["levels"] = serde_json::json!([
        {"level": 1, "rows": 3, "min_scale": 1.0, "steps_scaled": 0},
        {"level": 2, "rows": 3, "min_scale": 0.625, "steps_scaled": 42},
    ]);
    s["joint_limits"][0]["min_margin_rad"] = 0.0125.into();
    // Some of the joints `dualarm run` lists with hard bounds: q_A1 far from its bounds, q_A2
    // (limited) held at 0.0125 rad from its bound, q_B2 (not limited) within 5 % of its range of
    // one (the log's q_B2 spans 0.21-0.96 rad), q_B3 continuous (no position bound) above its speed bound.
    s["bounded_joints"] = serde_json::json!([
        {"arm": "a", "joint": 1, "unit": "rad", "lower": -2.0, "upper": 2.0,
         "max_velocity": 0.75, "min_margin": 0.5, "violated": false,
         "max_speed": 0.5, "speed_exceeded": false},
        {"arm": "a", "joint": 2, "unit": "rad", "lower": -1.5, "upper": 1.25,
         "max_velocity": 0.75, "min_margin": 0.0125, "violated": false,
         "max_speed": 0.5, "speed_exceeded": false},
        {"arm": "b", "joint": 2, "unit": "rad", "lower": 0.0, "upper": 1.0,
         "max_velocity": 0.75, "min_margin": 0.036, "violated": false,
         "max_speed": 0.5, "speed_exceeded": false},
        {"arm": "b", "joint": 3, "unit": "rad", "max_velocity": 0.75, "violated": false,
         "max_speed": 0.875, "speed_exceeded": true},
    ]);
    std::fs::write(&path, serde_json::to_string_pretty(&s).unwrap()).unwrap();
    // The log's columns of a hard-bounds run: SNS active in the second half, level 2 scaled there.
    let log = dir.join("log.csv");
    let text = std::fs::read_to_string(&log).unwrap();
    let rows = text.lines().count() - 1;
    let mut out = String::new();
    for (i, line) in text.lines().enumerate() {
        out.push_str(line);
        out.push_str(match i {
            0 => ",bounds_active,at_edge,level1_scale,level2_scale",
            i if i > rows / 2 => ",1,1,1,0.625",
            _ => ",0,0,1,1",
        });
        out.push('\n');
    }
    std::fs::write(&log, out).unwrap();
}

/// Fig. 10 of a hard-bounds run adds the joints that reached their hard bounds without a
/// `joint_limits` entry (within 5 % of their range), against those bounds; not the others.
#[test]
fn fig10_of_a_hard_run_adds_the_joints_at_their_hard_bounds() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let f = planar();
    write_run(&run, &f, "smooth", None, true);
    let figure = |run: &Path| {
        let out = dualarm(&["plot", run.to_str().unwrap()]);
        assert!(out.status.success(), "{}", stderr(&out));
        svg_facts(&run.join("figures/fig10_joint_limits.svg"))
    };
    let (_, _, soft_series, soft_limits, _) = figure(&run);
    assert_eq!(soft_series, ["qa2", "qb1"]);
    make_hard(&run);
    let (_, _, series, limits, _) = figure(&run);
    // q_B2 (the log's 0.21-0.96 rad: margin 0.036 of a 1 rad range) is drawn with its two
    // bounds; q_A1 (margin 0.5 of 4 rad) and the
    // continuous q_B3 are not.
    assert_eq!(series, ["qa2", "qb1", "qb2"]);
    assert_eq!(limits, soft_limits + 2);
}

#[test]
fn the_report_compares_each_case_with_its_hard_bounds_twin_and_skips_a_lone_one() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    reproduce_dir(root, true);
    // Without a hard case: the section says so, and the report is drawn.
    let out = dualarm(&["plot", "--report", root.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let html = std::fs::read_to_string(root.join("report.html")).unwrap();
    assert!(html.contains("<h2 id=\"soft-hard\">Soft against hard joint bounds</h2>"));
    assert!(html.contains("No pair of cases <code>X</code> and <code>X_hard</code>"));
    assert!(!html.contains("class=\"soft-hard\""));

    // case1_hard beside case1; case9_hard has no soft twin and is left out of the comparison.
    let f = planar();
    let scenario = root.join("planar.toml");
    for name in ["case1_hard", "case9_hard"] {
        write_run(&root.join(name), &f, "smooth", Some(&scenario), true);
        make_hard(&root.join(name));
    }
    let out = dualarm(&["plot", "--report", root.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let html = std::fs::read_to_string(root.join("report.html")).unwrap();
    assert_self_contained(&html);
    assert!(html.contains("case1 (soft) against case1_hard (hard bounds)"));
    assert!(!html.contains("against case9_hard"));
    assert!(!html.contains("No pair of cases"));
    // The table: the bounds' keys, the hard run's scale factors and steps scaled per level, each
    // limited joint's margin, soft beside hard.
    let at = html
        .find("<table class=\"soft-hard\">")
        .expect("the comparison table");
    let table = &html[at..at + html[at..].find("</table>").unwrap()];
    for key in [
        "max_path_error_m",
        "final_path_error_m",
        "max_bound_violation_rad",
        "time_saturated_s",
        "level_1_min_scale",
        "level_2_min_scale",
        "levels[1].steps_scaled",
    ] {
        assert!(table.contains(&format!("<code>{key}</code>")), "{key}");
    }
    let row = |needle: &str| {
        let start = table.find(needle).unwrap_or_else(|| panic!("{needle}"));
        &table[start..start + table[start..].find("</tr>").unwrap()]
    };
    // soft: no keys of the bounds (–), hard: the values.
    assert!(row("<code>time_saturated_s</code>")
        .ends_with("<td class=\"num\">–</td><td class=\"num\">1.25</td>"));
    assert!(row("<code>level_2_min_scale</code>")
        .ends_with("<td class=\"num\">–</td><td class=\"num\">0.625</td>"));
    assert!(row("<code>levels[1].steps_scaled</code>").ends_with("<td class=\"num\">42</td>"));
    assert!(row("<code>max_path_error_m</code>")
        .ends_with("<td class=\"num\">0.015</td><td class=\"num\">0.0375</td>"));
    // The fixture's q_A2 margin: 0.4·β = 0.08 rad soft, 0.0125 rad hard.
    assert!(row("smallest margin of q_A2")
        .ends_with("<td class=\"num\">0.08</td><td class=\"num\">0.0125</td>"));
    assert!(row("smallest margin of q_B1").contains("<td class=\"num\">0.08</td>"));
    // The figure: both runs' margins of each limited joint and both path errors.
    let at = html
        .find("<figure class=\"soft-hard\">")
        .expect("the comparison figure");
    let figure = &html[at..at + html[at..].find("</figure>").unwrap()];
    for series in [
        "margin_soft_qa2",
        "margin_hard_qa2",
        "margin_soft_qb1",
        "margin_hard_qb1",
        "path_err_soft",
        "path_err_hard",
        "level1_scale",
        "level2_scale",
    ] {
        assert!(
            figure.contains(&format!("data-series=\"{series}\"")),
            "{series}"
        );
    }
    assert!(html.contains("<a href=\"#soft-hard\">"));
    // The hard case's own section lists its bounded joints; the soft case has no such table.
    let hard_section = &html[html.find("id=\"case-case1-hard\"").expect("the hard case")..];
    let at = hard_section
        .find("<table class=\"bounded\">")
        .expect("the bounded joints");
    let bounded = &hard_section[at..at + hard_section[at..].find("</table>").unwrap()];
    assert!(bounded.contains(
        "<tr><td>q_A2</td><td>[-1.5, 1.25] rad</td><td class=\"num\">0.75 rad/s</td>\
         <td class=\"num\">0.0125 rad</td><td class=\"num\">0.5 rad/s</td>\
         <td><span class=\"pass\">yes</span></td></tr>"
    ));
    assert!(bounded.contains(
        "<tr><td>q_B3</td><td>[−∞, ∞] rad</td><td class=\"num\">0.75 rad/s</td>\
         <td class=\"num\">–</td><td class=\"num\">0.875 rad/s</td>\
         <td><span class=\"fail\">no</span></td></tr>"
    ));
    let soft_section = &html[html.find("id=\"case-case1\"").unwrap()..];
    let soft_section = &soft_section[..soft_section
        .find("id=\"case-case1-hard\"")
        .unwrap_or(soft_section.len())];
    assert!(!soft_section.contains("class=\"bounded\""));
}

#[test]
fn without_results_json_the_report_embeds_results_md() {
    let tmp = tempfile::tempdir().unwrap();
    reproduce_dir(tmp.path(), false);
    let out = dualarm(&["plot", "--report", tmp.path().to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let html = std::fs::read_to_string(tmp.path().join("report.html")).unwrap();
    assert_self_contained(&html);
    let pre = html.split("<pre>").nth(1).expect("results.md as <pre>");
    assert!(pre.contains("| case1 | limit_kept_md |"));
}

#[test]
fn results_json_in_a_shape_reproduce_does_not_write_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    reproduce_dir(tmp.path(), false);
    std::fs::write(
        tmp.path().join("results.json"),
        r#"{"rows": [{"case": "case1", "id": "limit_kept", "passed": "pass"}]}"#,
    )
    .unwrap();
    let out = dualarm(&["plot", "--report", tmp.path().to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let msg = stderr(&out);
    assert!(msg.contains("results.json:1:"), "{msg}");
    assert!(
        !tmp.path().join("report.html").exists(),
        "no report from a bad results.json"
    );
}

#[test]
fn plot_needs_a_run_directory_or_report() {
    let out = dualarm(&["plot"]);
    assert_eq!(out.status.code(), Some(2), "a usage error");
    let msg = stderr(&out);
    assert!(msg.contains("RUN_DIR"), "{msg}");
    // The usage it prints is the one --help shows (it was `<RUN_DIR>` here, `[RUN_DIR]` there).
    let usage = |text: &str| {
        let at = text
            .find("Usage: ")
            .unwrap_or_else(|| panic!("no usage in {text}"));
        text[at..]
            .split("\n\n")
            .next()
            .unwrap_or_default()
            .to_string()
    };
    let help = dualarm(&["plot", "--help"]);
    assert!(help.status.success());
    let help_usage = usage(&String::from_utf8_lossy(&help.stdout));
    assert_eq!(usage(&msg), help_usage);
    assert_eq!(
        help_usage,
        "Usage: dualarm plot [--out <FIGDIR>] <RUN_DIR>\n       dualarm plot --report <OUT_DIR>"
    );
}

/// Regression: a prismatic joint (a linear rail, its variable in m) was labelled in rad in every
/// figure, the claims' rows and the report's tables. The user's own cell of
/// `crates/dualarm-sim/tests/sim/fixtures/own_arms/` (arm C on a rail, its joint 1 limited) under
/// `dualarm reproduce`, with hard bounds (the units from `bounded_joints`) and without (from the
/// scenario's models), the soft run beside its hard twin.
#[test]
fn a_prismatic_joint_is_drawn_in_metres() {
    let fixtures =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../dualarm-sim/tests/sim/fixtures/own_arms");
    let tmp = tempfile::tempdir().unwrap();
    // The models beside the cases: `dualarm reproduce` runs every .toml of its directory.
    let (cases, models) = (tmp.path().join("cases"), tmp.path().join("models"));
    std::fs::create_dir(&cases).unwrap();
    std::fs::create_dir(&models).unwrap();
    for file in ["ur5.urdf", "panda.urdf", "rail_irb120.toml"] {
        std::fs::copy(fixtures.join(file), models.join(file)).unwrap();
    }
    let claim = "\n[[expect]]\nid = \"rail_kept\"\npaper = \"x\"\ncheck = \"joint_margin\"\narm = \"c\"\njoint = 1\nmin_rad = 0.0\n";
    let mut hard = std::fs::read_to_string(fixtures.join("three_arms.toml")).unwrap() + claim;
    for file in ["ur5.urdf", "panda.urdf", "rail_irb120.toml"] {
        let model = format!("model = \"{file}\"");
        assert!(hard.contains(&model));
        hard = hard.replacen(&model, &format!("model = \"../models/{file}\""), 1);
    }
    let soft = hard
        .replacen("hard_bounds = true", "hard_bounds = false", 1)
        .replacen("max_joint_acceleration = 20.0\n", "", 1)
        .replacen("max_velocity = 0.1\n", "", 1);
    assert_ne!(soft, hard);
    let name = "name = \"three_arms\"";
    std::fs::write(
        cases.join("cell.toml"),
        soft.replacen(name, "name = \"cell\"", 1),
    )
    .unwrap();
    std::fs::write(
        cases.join("cell_hard.toml"),
        hard.replacen(name, "name = \"cell_hard\"", 1),
    )
    .unwrap();
    let out_dir = tmp.path().join("out");
    let out = dualarm(&[
        "reproduce",
        "--scenarios",
        cases.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let results = std::fs::read_to_string(out_dir.join("results.md")).unwrap();
    let rows: Vec<&str> = results
        .lines()
        .filter(|l| l.contains("`rail_kept`"))
        .collect();
    assert_eq!(rows.len(), 2, "{results}");
    for row in rows {
        assert!(
            row.contains("q_C1 margin = ") && row.contains(" m | ≥"),
            "{row}"
        );
    }
    let report = std::fs::read_to_string(out_dir.join("report.html")).unwrap();
    assert!(report.contains("<th>limits (rad; m: q_C1)</th>"));
    assert!(report.contains("smallest margin of q_C1 to [0, 0.8] (m; negative: crossed)"));
    assert!(!report.contains("q_C1 (rad)"));
    for name in ["cell", "cell_hard"] {
        let run = out_dir.join(name);
        let figures = tmp.path().join(format!("{name}_figures"));
        let out = dualarm(&[
            "plot",
            run.to_str().unwrap(),
            "--out",
            figures.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{name}: {}", stderr(&out));
        let svg =
            |stem: &str| std::fs::read_to_string(figures.join(format!("{stem}.svg"))).unwrap();
        let limits = svg("fig10_joint_limits");
        assert!(
            limits.contains("q_C1 (m)") && limits.contains("q_A3 (rad)"),
            "{name}"
        );
        assert!(!limits.contains("q_C1 (rad)"), "{name}");
        let velocities = svg("fig6_joint_velocities");
        assert!(
            velocities.contains("joint velocity (rad/s; m/s: q_C1)"),
            "{name}"
        );
        assert!(velocities.contains("repulsive velocity (m/s)"), "{name}");
        let space = svg("fig4_joint_space");
        assert!(
            space.contains("q_C1 (m)") && space.contains("q_C2 (rad)"),
            "{name}"
        );
        let activation = svg("fig2a_activation");
        assert!(
            activation.contains("distance to the limit (rad; m: q_C1)"),
            "{name}"
        );
    }
}
