//! The figures of one run, built from its log and summary: the kinds of the paper's Fig. 2a, 4, 5/8,
//! 6, 9 and 10 (Fig. 3, the arm drawings, is in `arms.rs`: it needs the scenario's geometry).
//!
//! Every builder reads columns by name and returns an error naming the missing column when the log
//! lacks one; the caller then leaves that figure out with a note, and draws the others.

use crate::error::{bail, Result};

use dualarm::controller::{smooth_activation, MAX_LEVELS};

use super::csv::RunLog;
use super::figure::{
    joint_color, Figure, Marker, Panel, RefKind, RefLine, Series, Shape, ARM_A_COLOR, ARM_B_COLOR,
    PALETTE,
};
use super::summary::{LimitLines, RunSummary};

/// Points per drawn series at most: a figure panel is well under 1000 px wide, and the SVG stays
/// small however long the run.
const MAX_POINTS: usize = 2400;

/// A limited joint: from the log's `w_<arm><joint>` column or the summary's `joint_limits`.
#[derive(Clone, Debug)]
pub struct Limited {
    /// The arm's name.
    pub arm: String,
    /// From 1.
    pub joint: usize,
    /// Limits and thresholds, when the summary has them.
    pub lines: Option<LimitLines>,
    /// The unit of its position: `rad`, or `m` for a prismatic joint.
    pub unit: &'static str,
}

impl Limited {
    fn name(&self) -> String {
        joint_name(&self.arm, self.joint)
    }
}

/// `q_A2`.
pub fn joint_name(arm: &str, joint: usize) -> String {
    format!("q_{}{}", arm.to_uppercase(), joint)
}

/// The colour of arm `arm` of `log`, by its place in the log (the master first): the paper's two,
/// then the palette.
fn arm_color(log: &RunLog, arm: &str) -> plotters::style::RGBColor {
    match log.arms().iter().position(|a| a == arm).unwrap_or(0) {
        0 => ARM_A_COLOR,
        1 => ARM_B_COLOR,
        index => PALETTE[(index + 1) % PALETTE.len()],
    }
}

/// The limited joints, arm A first, in joint order.
pub fn limited_joints(log: &RunLog, summary: &RunSummary) -> Vec<Limited> {
    let mut out: Vec<Limited> = Vec::new();
    for arm in log.arms() {
        for joint in 1..=log.joints(&arm).max(1) {
            let in_log = log.has(&format!("w_{arm}{joint}"));
            let lines = summary.limit(&arm, joint).cloned();
            if in_log || lines.is_some() {
                out.push(Limited {
                    unit: summary.unit(&arm, joint),
                    arm: arm.clone(),
                    joint,
                    lines,
                });
            }
        }
    }
    out
}

/// The limited joints, then the joints that reached their hard bounds without being limited
/// ([`RunSummary::near_bounds`]).
fn with_near_bounds(limited: &[Limited], summary: &RunSummary) -> Vec<Limited> {
    let mut out = limited.to_vec();
    for lines in &summary.near_bounds {
        if !limited
            .iter()
            .any(|l| l.arm == lines.arm && l.joint == lines.joint)
        {
            out.push(Limited {
                arm: lines.arm.clone(),
                joint: lines.joint,
                lines: Some(lines.clone()),
                unit: summary.unit(&lines.arm, lines.joint),
            });
        }
    }
    out
}

/// The unit of a panel of these joints' values (`per`: `""` for positions, `"/s"` for
/// velocities): rad when none is prismatic, m when all are, else both, the prismatic ones named
/// (`rad/s; m/s: q_C1`).
fn unit_label<'a>(
    joints: impl Iterator<Item = (&'a str, usize, &'static str)>,
    per: &str,
) -> String {
    let (mut revolute, mut prismatic) = (false, Vec::new());
    for (arm, joint, unit) in joints {
        if unit == "m" {
            prismatic.push(joint_name(arm, joint));
        } else {
            revolute = true;
        }
    }
    match (revolute, prismatic.is_empty()) {
        (_, true) => format!("rad{per}"),
        (false, false) => format!("m{per}"),
        (true, false) => format!("rad{per}; m{per}: {}", prismatic.join(", ")),
    }
}

/// Every figure of the run but Fig. 3, and the notes on what was left out.
pub fn run_figures(log: &RunLog, summary: &RunSummary) -> (Vec<Figure>, Vec<String>) {
    let limited = limited_joints(log, summary);
    let mut figures = Vec::new();
    let mut notes = Vec::new();
    let builders: [(&str, &dyn Fn() -> Result<Figure>); 6] = [
        ("fig2a_activation", &|| activation(&limited)),
        ("fig4_joint_space", &|| joint_space(log, &limited, summary)),
        ("fig5_cartesian_paths", &|| cartesian_paths(log)),
        ("fig6_joint_velocities", &|| {
            joint_velocities(log, &limited, summary)
        }),
        ("fig9_errors", &|| errors(log)),
        ("fig10_joint_limits", &|| {
            joint_limits(log, &with_near_bounds(&limited, summary))
        }),
    ];
    for (stem, build) in builders {
        match build() {
            Ok(f) => figures.push(f),
            Err(e) => notes.push(format!("{stem} not drawn: {e}")),
        }
    }
    // Physics runs only: their logs carry the internal wrench on the held object.
    if log.has("int_force_n") {
        match internal_wrench(log) {
            Ok(f) => figures.push(f),
            Err(e) => notes.push(format!("internal_wrench not drawn: {e}")),
        }
    }
    (figures, notes)
}

/// Physics runs: the internal wrench on the held object over time (squeeze/stretch, shear, twist,
/// bending; `dualarm_sim::sim::wrench`).
fn internal_wrench(log: &RunLog) -> Result<Figure> {
    let t = log.time();
    let spans = critical_spans(log);
    let specs = [
        (
            "int_axial_n",
            "N",
            "Axial force on the object (> 0 stretch, < 0 squeeze)",
            "f_I·u",
        ),
        (
            "int_shear_n",
            "N",
            "Shear force on the object",
            "‖f_I − (f_I·u)u‖",
        ),
        ("int_twist_nm", "N·m", "Twist about the grasp line", "m_I·u"),
        (
            "int_bending_nm",
            "N·m",
            "Bending moment",
            "‖m_I − (m_I·u)u‖",
        ),
    ];
    let mut panels = Vec::new();
    for (k, (column, unit, title, what)) in specs.into_iter().enumerate() {
        let v = log.require(column)?;
        let mut panel = Panel {
            title: title.into(),
            x_label: "time (s)".into(),
            y_label: unit.to_string(),
            x_tight: true,
            y_from_zero: k % 2 == 1,
            spans: spans.clone(),
            span_label: SPAN_LABEL.into(),
            ..Panel::default()
        };
        panel.series.push(Series::line(
            column,
            what,
            thin_series(t, v, MAX_POINTS),
            joint_color(if k < 2 { 0 } else { 2 }),
        ));
        panels.push(panel);
    }
    Ok(Figure {
        stem: "internal_wrench".into(),
        title: "Internal wrench on the held object (physics)".into(),
        columns: 2,
        panel_size: (800, 520),
        panels,
    })
}

/// At most `max` points of a path, evenly spaced in index, the last one kept.
fn thin_path(x: &[f64], y: &[f64], max: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if n <= max {
        return (0..n).map(|i| (x[i], y[i])).collect();
    }
    let stride = n.div_ceil(max);
    let mut out: Vec<(f64, f64)> = (0..n).step_by(stride).map(|i| (x[i], y[i])).collect();
    if (n - 1) % stride != 0 {
        out.push((x[n - 1], y[n - 1]));
    }
    out
}

/// At most about `max` points of a time series: per bucket of consecutive samples its minimum and
/// maximum, in time order, so that spikes (a velocity jump) survive the thinning.
fn thin_series(t: &[f64], v: &[f64], max: usize) -> Vec<(f64, f64)> {
    let n = t.len().min(v.len());
    if n <= max {
        return (0..n).map(|i| (t[i], v[i])).collect();
    }
    let bucket = n.div_ceil(max / 2);
    let mut out = Vec::with_capacity(max + 2);
    for start in (0..n).step_by(bucket) {
        let end = (start + bucket).min(n);
        let (mut lo, mut hi) = (start, start);
        for i in start..end {
            if v[i] < v[lo] {
                lo = i;
            }
            if v[i] > v[hi] {
                hi = i;
            }
        }
        let (a, b) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        // The first and last samples always, so that every series spans the run's time.
        if start == 0 && a != 0 {
            out.push((t[0], v[0]));
        }
        out.push((t[a], v[a]));
        if b != a {
            out.push((t[b], v[b]));
        }
    }
    if out.last().map(|p| p.0) != Some(t[n - 1]) {
        out.push((t[n - 1], v[n - 1]));
    }
    out
}

/// The time spans with some limited joint past its threshold (the log's `critical` column).
pub fn critical_spans(log: &RunLog) -> Vec<(f64, f64)> {
    match log.column("critical") {
        Some(flag) => spans_where(log.time(), flag.iter().map(|&c| c >= 0.5)),
        None => Vec::new(),
    }
}

/// The time spans `[first time on, first time off]` where `on` holds (the last one closes at the
/// last time).
fn spans_where(t: &[f64], on: impl Iterator<Item = bool>) -> Vec<(f64, f64)> {
    let mut spans = Vec::new();
    let mut start: Option<f64> = None;
    for (&ti, on) in t.iter().zip(on) {
        match (on, start) {
            (true, None) => start = Some(ti),
            (false, Some(s)) => {
                spans.push((s, ti));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(&last)) = (start, t.last()) {
        spans.push((s, last));
    }
    spans
}

const SPAN_LABEL: &str = "a limited joint past its threshold";

/// A unit for values up to `max_abs`: (factor, name) with `name` the unit of `value · factor`.
fn scaled_unit(max_abs: f64, base: &'static str) -> (f64, String) {
    let (factor, prefix) = if max_abs >= 1.0 || max_abs == 0.0 || !max_abs.is_finite() {
        (1.0, "")
    } else if max_abs >= 1e-3 {
        (1e3, "m")
    } else if max_abs >= 1e-6 {
        (1e6, "µ")
    } else if max_abs >= 1e-9 {
        (1e9, "n")
    } else {
        // Numerically zero: say so in the base unit (ticks in scientific notation).
        (1.0, "")
    };
    (factor, format!("{prefix}{base}"))
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter()
        .filter(|x| x.is_finite())
        .fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Limit and threshold lines of one joint on one axis; a side is fitted into the axis range when
/// the data come within reach of its threshold (`data` is the range of the joint's values).
fn limit_lines(lines: &LimitLines, vertical: bool, data: (f64, f64)) -> Vec<RefLine> {
    let span = (data.1 - data.0).abs();
    let mut out = Vec::new();
    let name = lines.name();
    let sides = [
        (lines.lower_rad, lines.lower_threshold_rad, true),
        (lines.upper_rad, lines.upper_threshold_rad, false),
    ];
    for (limit, threshold, lower) in sides {
        let band = threshold.map_or(0.0, |t| (t - limit).abs());
        let reach = (0.5 * span).max(2.0 * band).max(0.05);
        let nearest = threshold.unwrap_or(limit);
        let fit = if lower {
            nearest >= data.0 - reach
        } else {
            nearest <= data.1 + reach
        };
        out.push(RefLine {
            kind: RefKind::Limit,
            vertical,
            value: limit,
            label: format!("limit of {name}"),
            fit,
        });
        if let Some(t) = threshold {
            out.push(RefLine {
                kind: RefKind::Threshold,
                vertical,
                value: t,
                label: format!("threshold of {name}"),
                fit,
            });
        }
    }
    out
}

/// `v` to 6 significant digits, for labels (a band computed as q_T − q_L is 0.15000000000000002).
fn round_sig(v: f64) -> f64 {
    dualarm::range::round_significant(v, 6)
}

fn range_of(v: &[f64]) -> (f64, f64) {
    v.iter()
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        })
}

/// Fig. 2a: w(α) over the band, smooth (eq. 15) and binary, for each band width β of the run.
fn activation(limited: &[Limited]) -> Result<Figure> {
    if limited.is_empty() {
        bail!("the run has no limited joint");
    }
    let mut bands: Vec<f64> = Vec::new();
    for l in limited {
        for b in l.lines.as_ref().map(LimitLines::bands).unwrap_or_default() {
            if !bands.iter().any(|x| (x - b).abs() <= 1e-9 * b.max(1.0)) {
                bands.push(b);
            }
        }
    }
    bands.sort_by(f64::total_cmp);
    let normalised = bands.is_empty();
    if normalised {
        bands.push(1.0);
    }
    let widest = bands.iter().copied().fold(0.0, f64::max);
    // Room right of the threshold for the legend.
    let (lo, hi) = (-0.25 * widest, 2.0 * widest);
    let mut panel = Panel {
        title: if normalised {
            "no band in the summary: α in units of β".into()
        } else {
            "w = 1 at and past the limit (α ≤ 0), 0 from the threshold on (α ≥ β)".into()
        },
        x_label: if normalised {
            "α / β, distance to the limit over the band".into()
        } else {
            format!(
                "α, distance to the limit ({})",
                unit_label(
                    limited.iter().map(|l| (l.arm.as_str(), l.joint, l.unit)),
                    ""
                )
            )
        },
        y_label: "activation w".into(),
        x_range: Some((lo, hi)),
        ..Panel::default()
    };
    let samples = 600;
    for (k, &beta) in bands.iter().enumerate() {
        let suffix = if normalised {
            String::new()
        } else {
            format!(", β = {} rad", round_sig(beta))
        };
        let smooth: Vec<(f64, f64)> = (0..=samples)
            .map(|i| {
                let alpha = lo + (hi - lo) * i as f64 / samples as f64;
                (alpha, smooth_activation(alpha, beta))
            })
            .collect();
        let binary = vec![(lo, 1.0), (beta, 1.0), (beta, 0.0), (hi, 0.0)];
        // The binary step first, so that the smooth curve is drawn over it where they meet.
        panel.series.push(Series::line(
            format!("binary_{}", round_sig(beta)),
            format!("binary{suffix}"),
            binary,
            joint_color(2 * k + 1),
        ));
        panel.series.push(Series::line(
            format!("smooth_{}", round_sig(beta)),
            format!("smooth, eq. (15){suffix}"),
            smooth,
            joint_color(2 * k),
        ));
        panel.lines.push(RefLine {
            kind: RefKind::Threshold,
            vertical: true,
            value: beta,
            label: "threshold (α = β)".into(),
            fit: true,
        });
    }
    panel.lines.push(RefLine {
        kind: RefKind::Limit,
        vertical: true,
        value: 0.0,
        label: "limit (α = 0)".into(),
        fit: true,
    });
    Ok(Figure {
        stem: "fig2a_activation".into(),
        title: "Fig. 2a: activation function w(α) over the band".into(),
        columns: 1,
        panel_size: (1000, 620),
        panels: vec![panel],
    })
}

/// Fig. 4: for each limited joint, the path in the plane of it and its neighbour of the same arm
/// (joints 1-2, 3-4, ... as in the paper's q_A1-q_A2 plane), with limits and thresholds.
fn joint_space(log: &RunLog, limited: &[Limited], summary: &RunSummary) -> Result<Figure> {
    if limited.is_empty() {
        bail!("the run has no limited joint");
    }
    let mut planes: Vec<(String, usize, usize)> = Vec::new();
    for l in limited {
        let n = log.joints(&l.arm);
        if n < 2 {
            continue;
        }
        let partner = if l.joint % 2 == 1 && l.joint < n {
            l.joint + 1
        } else {
            l.joint - 1
        };
        let plane = (l.arm.clone(), l.joint.min(partner), l.joint.max(partner));
        if !planes.contains(&plane) {
            planes.push(plane);
        }
    }
    if planes.is_empty() {
        bail!("no arm with a limited joint has two joints");
    }
    let mut panels = Vec::new();
    for (arm, i, k) in &planes {
        let (arm, i, k) = (arm.as_str(), *i, *k);
        let xi = log.require(&format!("q{arm}{i}"))?;
        let yk = log.require(&format!("q{arm}{k}"))?;
        let (xn, yn) = (joint_name(arm, i), joint_name(arm, k));
        let mut panel = Panel {
            title: format!("Arm {}: plane {xn}–{yn}", arm.to_uppercase()),
            x_label: format!("{xn} ({})", summary.unit(arm, i)),
            y_label: format!("{yn} ({})", summary.unit(arm, k)),
            ..Panel::default()
        };
        panel.series.push(Series::line(
            format!("q{arm}{i}_q{arm}{k}"),
            "joint path",
            thin_path(xi, yk, MAX_POINTS),
            arm_color(log, arm),
        ));
        panel.markers.push(Marker {
            at: (xi[0], yk[0]),
            shape: Shape::Circle,
            color: arm_color(log, arm),
            size: 6,
            text: Some("start".into()),
        });
        let last = xi.len().min(yk.len()) - 1;
        panel.markers.push(Marker {
            at: (xi[last], yk[last]),
            shape: Shape::Square,
            color: arm_color(log, arm),
            size: 6,
            text: Some("end".into()),
        });
        for l in limited.iter().filter(|l| l.arm == arm) {
            let Some(lines) = &l.lines else { continue };
            if l.joint == i {
                panel.lines.extend(limit_lines(lines, true, range_of(xi)));
            } else if l.joint == k {
                panel.lines.extend(limit_lines(lines, false, range_of(yk)));
            }
        }
        panels.push(panel);
    }
    Ok(Figure {
        stem: "fig4_joint_space".into(),
        title: "Fig. 4: joint-space paths with limits (solid) and thresholds (dashed)".into(),
        columns: panels.len().min(2),
        panel_size: (760, 620),
        panels,
    })
}

/// Whether every tool position stays in one plane z = const (a planar run).
pub fn is_planar(log: &RunLog) -> bool {
    let columns: Vec<String> = log
        .arms()
        .iter()
        .flat_map(|a| [format!("{a}_z"), format!("{a}_des_z")])
        .collect();
    !columns.is_empty()
        && columns.iter().all(|c| {
            log.column(c).is_none_or(|z| {
                let (lo, hi) = range_of(z);
                hi - lo <= 1e-9 * (1.0 + hi.abs().max(lo.abs()))
            })
        })
}

/// Fig. 5 / Fig. 8: each tool's desired and actual path, in the x-y plane for planar runs, else in
/// the plane of the two axes along which that tool moves most.
fn cartesian_paths(log: &RunLog) -> Result<Figure> {
    let planar = is_planar(log);
    let mut panels = Vec::new();
    for arm in log.arms() {
        let axis = |prefix: &str, c: char| log.require(&format!("{arm}_{prefix}{c}"));
        let desired = [axis("des_", 'x')?, axis("des_", 'y')?, axis("des_", 'z')?];
        let actual = [axis("", 'x')?, axis("", 'y')?, axis("", 'z')?];
        let spread: Vec<f64> = (0..3)
            .map(|c| {
                let (a0, a1) = range_of(actual[c]);
                let (d0, d1) = range_of(desired[c]);
                a1.max(d1) - a0.min(d0)
            })
            .collect();
        let (h, v, note) = if planar {
            (0, 1, String::new())
        } else {
            let mut order = [0usize, 1, 2];
            order.sort_by(|&p, &q| spread[q].total_cmp(&spread[p]));
            let (h, v) = (order[0].min(order[1]), order[0].max(order[1]));
            let dropped = order[2];
            let note = if spread[dropped] > 0.1 * spread[order[1]].max(1e-12) {
                format!(
                    ", projected (spread along {}: {:.3} m)",
                    axis_name(dropped),
                    spread[dropped]
                )
            } else {
                String::new()
            };
            (h, v, note)
        };
        let upper = arm.to_ascii_uppercase();
        let (hs, vs) = (spread[h], spread[v]);
        let mut panel = Panel {
            title: format!(
                "Tool {upper}, {}-{} plane{note}",
                axis_name(h),
                axis_name(v)
            ),
            x_label: format!("{} (m)", axis_name(h)),
            y_label: format!("{} (m)", axis_name(v)),
            // True shape when both directions matter (a circle stays round); stretched when the
            // path is nearly straight, so that the deviation from it can be seen.
            equal_aspect: hs.min(vs) > 0.25 * hs.max(vs),
            ..Panel::default()
        };
        panel.series.push(Series::desired(
            format!("{arm}_des"),
            format!("{upper} desired"),
            thin_path(desired[h], desired[v], MAX_POINTS),
        ));
        panel.series.push(Series::line(
            arm.to_string(),
            format!("{upper} actual"),
            thin_path(actual[h], actual[v], MAX_POINTS),
            arm_color(log, &arm),
        ));
        panel.markers.push(Marker {
            at: (actual[h][0], actual[v][0]),
            shape: Shape::Circle,
            color: arm_color(log, &arm),
            size: 6,
            text: Some("start".into()),
        });
        panels.push(panel);
    }
    Ok(Figure {
        stem: "fig5_cartesian_paths".into(),
        title: "Fig. 5/8: Cartesian paths of the tools, desired (grey band) and actual".into(),
        columns: 2,
        panel_size: (760, 640),
        panels,
    })
}

fn axis_name(i: usize) -> &'static str {
    ["x", "y", "z"][i]
}

/// Fig. 6: the commanded joint velocities of each arm, and the repulsive velocities q̇⁺ of its
/// limited joints (eq. 13-14, before projection).
fn joint_velocities(log: &RunLog, limited: &[Limited], summary: &RunSummary) -> Result<Figure> {
    let t = log.time();
    let spans = critical_spans(log);
    let mut totals = Vec::new();
    let mut repulsive = Vec::new();
    for arm in log.arms() {
        let upper = arm.to_uppercase();
        let mut total = Panel {
            title: format!("Arm {upper}: commanded joint velocities"),
            x_label: "time (s)".into(),
            y_label: format!(
                "joint velocity ({})",
                unit_label(
                    (1..=log.joints(&arm)).map(|j| (arm.as_str(), j, summary.unit(&arm, j))),
                    "/s"
                )
            ),
            x_tight: true,
            spans: spans.clone(),
            span_label: SPAN_LABEL.into(),
            ..Panel::default()
        };
        for j in 1..=log.joints(&arm) {
            let v = log.require(&format!("dq{arm}{j}"))?;
            total.series.push(Series::line(
                format!("dq{arm}{j}"),
                joint_name(&arm, j),
                thin_series(t, v, MAX_POINTS),
                joint_color(j - 1),
            ));
        }
        let mut rep = Panel {
            title: format!("Arm {upper}: repulsive velocities (eq. 13-14, before projection)"),
            x_label: "time (s)".into(),
            y_label: format!(
                "repulsive velocity ({})",
                unit_label(
                    limited.iter().filter(|l| l.arm == arm).map(|l| (
                        l.arm.as_str(),
                        l.joint,
                        l.unit
                    )),
                    "/s"
                )
            ),
            x_tight: true,
            spans: spans.clone(),
            span_label: SPAN_LABEL.into(),
            ..Panel::default()
        };
        for l in limited.iter().filter(|l| l.arm == arm) {
            let Some(v) = log.column(&format!("dqplus_{arm}{}", l.joint)) else {
                continue;
            };
            rep.series.push(Series::line(
                format!("dqplus_{arm}{}", l.joint),
                l.name(),
                thin_series(t, v, MAX_POINTS),
                joint_color(l.joint - 1),
            ));
        }
        if rep.series.is_empty() {
            rep.note = Some(format!("no limited joint on arm {upper}"));
            rep.x_range = Some(range_of(t));
            rep.y_range = Some((-1.0, 1.0));
        }
        totals.push(total);
        repulsive.push(rep);
    }
    let mut panels = totals;
    panels.extend(repulsive);
    Ok(Figure {
        stem: "fig6_joint_velocities".into(),
        title: "Fig. 6: joint velocities, commanded total (top) and repulsive part (bottom)".into(),
        columns: 2,
        panel_size: (800, 560),
        panels,
    })
}

/// Smooth against binary activation: the commanded joint velocities of each arm in the two runs,
/// side by side on the same scales (the report's comparison; the paper's argument of Fig. 6).
pub fn velocity_comparison(smooth: (&str, &RunLog), binary: (&str, &RunLog)) -> Result<Figure> {
    let mut panels = Vec::new();
    for arm in smooth.1.arms() {
        let upper = arm.to_uppercase();
        let mut row = Vec::new();
        let mut y = (f64::INFINITY, f64::NEG_INFINITY);
        for (case, log) in [smooth, binary] {
            let t = log.time();
            let mut panel = Panel {
                title: format!("{case}: arm {upper}"),
                x_label: "time (s)".into(),
                y_label: "joint velocity (rad/s)".into(),
                x_tight: true,
                spans: critical_spans(log),
                span_label: SPAN_LABEL.into(),
                ..Panel::default()
            };
            for j in 1..=log.joints(&arm) {
                let v = log.require(&format!("dq{arm}{j}"))?;
                let (lo, hi) = range_of(v);
                y = (y.0.min(lo), y.1.max(hi));
                panel.series.push(Series::line(
                    format!("dq{arm}{j}"),
                    joint_name(&arm, j),
                    thin_series(t, v, MAX_POINTS),
                    joint_color(j - 1),
                ));
            }
            row.push(panel);
        }
        if y.0 <= y.1 {
            // One y range for the pair, so that they compare; headroom on top for the legend
            // (the automatic headroom of `figure.rs` is per panel, and would differ).
            let pad = 0.06 * (y.1 - y.0).max(1e-9);
            let entries = row
                .iter()
                .map(|p| p.series.len() + usize::from(!p.spans.is_empty()))
                .max()
                .unwrap_or(0);
            let legend = ((entries * 23 + 40) as f64 / COMPARISON_PLOT_HEIGHT).min(0.6);
            let (lo, hi) = (y.0 - pad, y.1 + pad);
            for p in &mut row {
                p.y_range = Some((lo, lo + (hi - lo) / (1.0 - legend)));
            }
        }
        panels.extend(row);
    }
    Ok(Figure {
        stem: "smooth_binary_velocities".into(),
        title: "Commanded joint velocities: smooth (left) against binary (right) activation".into(),
        columns: 2,
        panel_size: (780, COMPARISON_PANEL_HEIGHT),
        panels,
    })
}

/// Soft against hard joint bounds: for each limited joint its margin to the nearer limit over time,
/// `min(q − q_Lmin, q_Lmax − q)` (negative past a limit), in both runs on one panel, then arm A's
/// path error in both runs, then (when the hard run's log has them) each level's scale factor of
/// the hard run over time (the report's comparison; issue: hard joint bounds). The limits are the
/// hard run's summary's `joint_limits` (the soft run has the same entries).
pub fn soft_hard_comparison(
    soft: (&str, &RunLog),
    hard: (&str, &RunLog, &RunSummary),
) -> Result<Figure> {
    let (hard_name, hard_log, hard_summary) = hard;
    if hard_summary.limits.is_empty() {
        bail!("the hard run's summary lists no limited joint");
    }
    // The soft run drawn wider, under the hard one: where they coincide both still show.
    let runs = [
        (soft.0, soft.1, "soft", ARM_A_COLOR, 5),
        (hard_name, hard_log, "hard", ARM_B_COLOR, 2),
    ];
    let mut panels = Vec::new();
    for l in &hard_summary.limits {
        let name = l.name();
        let unit = hard_summary.unit(&l.arm, l.joint);
        let column = format!("q{}{}", l.arm, l.joint);
        let mut panel = Panel {
            title: format!(
                "{name}: margin to its limits [{}, {}] {unit}",
                l.lower_rad, l.upper_rad
            ),
            x_label: "time (s)".into(),
            y_label: format!("margin of {name} ({unit})"),
            x_tight: true,
            ..Panel::default()
        };
        for (case, log, kind, color, width) in runs {
            let q = log.require(&column)?;
            let margin: Vec<f64> = q
                .iter()
                .map(|&qi| (qi - l.lower_rad).min(l.upper_rad - qi))
                .collect();
            panel.series.push(Series {
                width,
                ..Series::line(
                    format!("margin_{kind}_{column}"),
                    format!("{kind}: {case}"),
                    thin_series(log.time(), &margin, MAX_POINTS),
                    color,
                )
            });
        }
        panel.lines.push(RefLine {
            kind: RefKind::Limit,
            vertical: false,
            value: 0.0,
            label: "the limit (margin 0)".into(),
            fit: true,
        });
        panels.push(panel);
    }
    let mut errors = Vec::new();
    for (_, log, ..) in runs {
        errors.push(log.require("path_err_m")?);
    }
    let (factor, unit) = scaled_unit(errors.iter().map(|v| max_abs(v)).fold(0.0, f64::max), "m");
    let mut panel = Panel {
        title: "Arm A: path error".into(),
        x_label: "time (s)".into(),
        y_label: format!("path error ({unit})"),
        x_tight: true,
        y_from_zero: true,
        ..Panel::default()
    };
    for ((case, log, kind, color, width), v) in runs.into_iter().zip(errors) {
        let scaled: Vec<f64> = v.iter().map(|x| x * factor).collect();
        panel.series.push(Series {
            width,
            ..Series::line(
                format!("path_err_{kind}"),
                format!("{kind}: {case}"),
                thin_series(log.time(), &scaled, MAX_POINTS),
                color,
            )
        });
    }
    panels.push(panel);
    // The hard run's scale factors over time, from its log's `level<i>_scale` columns (from
    // `level2_scale` in a run without relative tasks: it has no level 1).
    let scales: Vec<(usize, &[f64])> = (1..=MAX_LEVELS)
        .skip_while(|i| hard_log.column(&format!("level{i}_scale")).is_none())
        .map_while(|i| hard_log.column(&format!("level{i}_scale")).map(|c| (i, c)))
        .collect();
    let with_scales = !scales.is_empty();
    if with_scales {
        let mut panel = Panel {
            title: format!("{hard_name}: each level's scale factor (1: met inside the box)"),
            x_label: "time (s)".into(),
            y_label: "scale factor".into(),
            x_tight: true,
            y_range: Some((0.0, 1.05)),
            ..Panel::default()
        };
        for (i, column) in scales {
            panel.series.push(Series::line(
                format!("level{i}_scale"),
                format!("level {i}"),
                thin_series(hard_log.time(), column, MAX_POINTS),
                PALETTE[(i - 1) % PALETTE.len()],
            ));
        }
        panels.push(panel);
    }
    Ok(Figure {
        stem: format!("soft_hard_{hard_name}"),
        title: format!(
            "Soft ({}) against hard ({hard_name}) joint bounds: joint margins, path error{}",
            soft.0,
            if with_scales {
                " and scale factors"
            } else {
                ""
            }
        ),
        columns: panels.len().min(2),
        panel_size: (800, 520),
        panels,
    })
}

const COMPARISON_PANEL_HEIGHT: u32 = 540;
/// The plotting area's height in a comparison panel (px), about: the panel less the caption, the
/// x labels and the margins.
const COMPARISON_PLOT_HEIGHT: f64 = COMPARISON_PANEL_HEIGHT as f64 - 120.0;

/// Fig. 9: arm A's tracking errors and the relative pose errors over time.
fn errors(log: &RunLog) -> Result<Figure> {
    let t = log.time();
    let spans = critical_spans(log);
    let specs = [
        (
            "path_err_m",
            "m",
            "Arm A: path error",
            "distance to the desired position",
        ),
        (
            "a_ori_err_rad",
            "rad",
            "Arm A: orientation error",
            "orientation error",
        ),
        (
            "rel_pos_err_m",
            "m",
            "Relative position error (task 1)",
            "‖P_Rd − P_R‖",
        ),
        (
            "rel_ori_err_rad",
            "rad",
            "Relative orientation error (task 1)",
            "relative orientation error",
        ),
    ];
    let mut panels = Vec::new();
    for (k, (column, base, title, what)) in specs.into_iter().enumerate() {
        let v = log.require(column)?;
        let (factor, unit) = scaled_unit(max_abs(v), base);
        let scaled: Vec<f64> = v.iter().map(|x| x * factor).collect();
        let mut panel = Panel {
            title: title.into(),
            x_label: "time (s)".into(),
            y_label: format!("error ({unit})"),
            x_tight: true,
            y_from_zero: true,
            spans: spans.clone(),
            span_label: SPAN_LABEL.into(),
            ..Panel::default()
        };
        panel.series.push(Series::line(
            column,
            what,
            thin_series(t, &scaled, MAX_POINTS),
            joint_color(if k < 2 { 0 } else { 2 }),
        ));
        panels.push(panel);
    }
    Ok(Figure {
        stem: "fig9_errors".into(),
        title: "Fig. 9: tracking error of arm A and relative pose error".into(),
        columns: 2,
        panel_size: (800, 520),
        panels,
    })
}

/// Fig. 10: each constrained joint's position over time against its limits and thresholds (a
/// joint that reached its hard bounds without a `joint_limits` entry: against those bounds).
fn joint_limits(log: &RunLog, limited: &[Limited]) -> Result<Figure> {
    if limited.is_empty() {
        bail!("the run has no limited joint");
    }
    let t = log.time();
    let mut panels = Vec::new();
    for l in limited {
        let q = log.require(&format!("q{}{}", l.arm, l.joint))?;
        let name = l.name();
        // This joint's own spans past a threshold, when the summary gives the thresholds.
        let spans = l
            .lines
            .as_ref()
            .map(|lines| {
                let lo = lines.lower_threshold_rad.unwrap_or(f64::NEG_INFINITY);
                let hi = lines.upper_threshold_rad.unwrap_or(f64::INFINITY);
                spans_where(t, q.iter().map(|&qi| qi < lo || qi > hi))
            })
            .unwrap_or_default();
        let mut panel = Panel {
            title: format!("{name}: arm {}, joint {}", l.arm.to_uppercase(), l.joint),
            x_label: "time (s)".into(),
            y_label: format!("{name} ({})", l.unit),
            x_tight: true,
            spans,
            span_label: format!("{name} past its threshold"),
            ..Panel::default()
        };
        panel.series.push(Series::line(
            format!("q{}{}", l.arm, l.joint),
            name.clone(),
            thin_series(t, q, MAX_POINTS),
            arm_color(log, &l.arm),
        ));
        if let Some(lines) = &l.lines {
            panel.lines.extend(limit_lines(lines, false, range_of(q)));
        }
        panels.push(panel);
    }
    Ok(Figure {
        stem: "fig10_joint_limits".into(),
        title: "Fig. 10: constrained joints against their limits (solid) and thresholds (dashed)"
            .into(),
        columns: panels.len().min(2),
        panel_size: (800, 520),
        panels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_spikes_and_ends() {
        let t: Vec<f64> = (0..10_000).map(|i| i as f64).collect();
        let mut v = vec![0.0; 10_000];
        v[5_001] = 7.0;
        let out = thin_series(&t, &v, 100);
        assert!(out.len() <= 104);
        assert!(out.iter().any(|p| p.1 == 7.0));
        assert_eq!(out.first(), Some(&(0.0, 0.0)));
        assert_eq!(out.last(), Some(&(9_999.0, 0.0)));
        let path = thin_path(&t, &v, 100);
        assert_eq!(path.last(), Some(&(9_999.0, 0.0)));
        assert!(path.len() <= 101);
    }

    #[test]
    fn critical_spans_close_at_the_first_calm_row() {
        let log = RunLog::parse(
            "time_s,critical\n0,0\n1,1\n2,1\n3,0\n4,1\n",
            std::path::Path::new("l.csv"),
        )
        .unwrap();
        assert_eq!(critical_spans(&log), vec![(1.0, 3.0), (4.0, 4.0)]);
    }

    /// `dualarm run --force` replaces the figure files `dualarm plot DIR --out DIR` writes beside
    /// a run's log because they are named in `FIGURE_STEMS`: every figure of a run must be there
    /// (the report's comparisons are drawn inline only, never as files).
    #[test]
    fn every_figure_of_a_run_is_a_figure_file_of_the_output_directories() {
        use dualarm_sim::sim::output::FIGURE_STEMS;
        let mut stems: Vec<&str> = [include_str!("figures.rs"), include_str!("arms.rs")]
            .iter()
            .flat_map(|source| source.split("stem: \"").skip(1))
            .filter_map(|rest| rest.split_once("\".into()").map(|(stem, _)| stem))
            .filter(|stem| *stem != "smooth_binary_velocities")
            .collect();
        stems.sort_unstable();
        let mut known = FIGURE_STEMS.to_vec();
        known.sort_unstable();
        assert_eq!(stems, known);
    }

    #[test]
    fn units_scale_to_the_values() {
        assert_eq!(scaled_unit(0.015, "m"), (1e3, "mm".into()));
        assert_eq!(scaled_unit(2e-5, "rad"), (1e6, "µrad".into()));
        assert_eq!(scaled_unit(0.0, "m"), (1.0, "m".into()));
        assert_eq!(scaled_unit(4e-15, "rad"), (1.0, "rad".into()));
    }
}
