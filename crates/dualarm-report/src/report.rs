//! `report.html`: one self-contained page for a `dualarm reproduce` directory, so that a reader
//! sees what the paper claims and what we measured: the results table, the comparison of smooth
//! against binary activation, the comparison of soft joint-limit avoidance against hard joint bounds
//! (each case `X` beside its twin `X_hard`: the joint margins, the path error and the hard run's
//! scale factors), and every case's figures.
//!
//! Self-contained: figures are inline SVG, styles an inline `<style>`; no script, no font, no
//! image is loaded from anywhere, so the page opens offline (text uses the browser's DejaVu Sans
//! or its sans-serif fallback).
//!
//! Inputs, in `out_dir`:
//! * `results.json` when present: the claims, a list of [`ResultRow`]s as `dualarm reproduce`
//!   writes them (any other shape is an error naming the file, the row's key path and the line);
//! * else `results.md`, embedded as preformatted text;
//! * every sub-directory holding a `log.csv`: a case, named by the directory, with its
//!   `summary.json`.
//!
//! A directory with neither results file, or without a case, is not a reproduce output (a plain
//! run directory, say): an error, and no report is written.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::error::{bail, report_error, Context, Result};
use dualarm_sim::sim::ClaimResult;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::figure::escape_xml as esc;
use super::figures::{joint_name, soft_hard_comparison, velocity_comparison};
use crate::Run;

/// One row of `results.json`: a claim of one case and what was measured. `dualarm reproduce`
/// writes a list of them; the report reads exactly this shape back.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResultRow {
    /// The case (the scenario's name).
    pub case: String,
    /// The claim's identifier.
    pub claim: String,
    /// The paper's claim, in words.
    pub paper: String,
    /// What was measured, e.g. `max_relative_position_error_m = 3.1e-9`.
    pub measured: String,
    /// The bound, e.g. `≤ 1e-6`; `reported` for a value only shown.
    pub bound: String,
    /// Whether the claim holds, or that it is only reported (not checked).
    pub pass: Verdict,
}

/// A claim's verdict in `results.json`: `true` or `false` when checked, `"reported"` for a value
/// only shown (never `null`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(untagged)]
pub enum Verdict {
    /// Checked: whether it holds.
    Checked(bool),
    /// Only reported.
    Reported(ReportedTag),
}

/// The string `"reported"` of [`Verdict::Reported`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ReportedTag {
    /// `"reported"`.
    #[serde(rename = "reported")]
    Reported,
}

impl Verdict {
    /// Whether the claim was checked and holds (`None` when only reported).
    pub fn passed(self) -> Option<bool> {
        match self {
            Verdict::Checked(b) => Some(b),
            Verdict::Reported(_) => None,
        }
    }
}

impl ResultRow {
    /// The row of claim `result` of case `case`.
    pub fn new(case: &str, result: &ClaimResult) -> ResultRow {
        ResultRow {
            case: case.to_string(),
            claim: result.id.clone(),
            paper: result.paper.clone(),
            measured: result.measured.clone(),
            bound: result.expected.clone(),
            pass: if result.checked {
                Verdict::Checked(result.passed)
            } else {
                Verdict::Reported(ReportedTag::Reported)
            },
        }
    }
}

enum Results {
    Table(Vec<ResultRow>),
    Markdown(String),
}

/// `results.json` as `dualarm reproduce` writes it; the error names `path`, the key path of the
/// offending value (e.g. `[3].measured`) and its line.
fn parse_results_json(text: &str, path: &Path) -> Result<Vec<ResultRow>> {
    let mut deserializer = serde_json::Deserializer::from_str(text);
    serde_path_to_error::deserialize(&mut deserializer).map_err(|e| {
        let at = e.path().to_string();
        let inner = e.into_inner();
        report_error!(
            "{}:{}: {}{inner} (expected a list of rows {{\"case\", \"claim\", \"paper\", \"measured\", \"bound\", \"pass\"}} as dualarm reproduce writes)",
            path.display(),
            inner.line(),
            if at == "." { String::new() } else { format!("{at}: ") },
        )
    })
}

impl Results {
    fn read(out_dir: &Path) -> Result<Results> {
        let json = out_dir.join("results.json");
        if json.is_file() {
            let text = std::fs::read_to_string(&json)
                .with_context(|| format!("cannot read {}", json.display()))?;
            return Ok(Results::Table(parse_results_json(&text, &json)?));
        }
        let md = out_dir.join("results.md");
        if md.is_file() {
            let text = std::fs::read_to_string(&md)
                .with_context(|| format!("cannot read {}", md.display()))?;
            return Ok(Results::Markdown(text));
        }
        let hint = if out_dir.join("log.csv").is_file() {
            format!(
                "; it is a run directory, whose figures `dualarm plot {}` draws",
                out_dir.display()
            )
        } else {
            String::new()
        };
        bail!(
            "{}: not a `dualarm reproduce` output: it has no results.json or results.md (the \
             report is drawn from a `dualarm reproduce --out DIR` directory){hint}",
            out_dir.display()
        )
    }
}

/// A number with four significant digits, in plain or scientific notation.
fn format_number(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if !v.is_finite() {
        v.to_string()
    } else if (1e-3..1e5).contains(&v.abs()) {
        let digits = (3 - v.abs().log10().floor() as i64).clamp(0, 8) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.3e}")
    }
}

/// Case directories: sub-directories of `out_dir` holding a `log.csv`, by name.
fn case_dirs(out_dir: &Path) -> Result<Vec<(String, PathBuf)>> {
    let mut cases: Vec<(String, PathBuf)> = std::fs::read_dir(out_dir)
        .with_context(|| format!("cannot list {}", out_dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir() && p.join("log.csv").is_file())
        .map(|p| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            (name, p)
        })
        .collect();
    cases.sort();
    Ok(cases)
}

/// Pairs (smooth, binary) of case names that differ by a `binary` prefix or suffix (or by
/// `binary` for `smooth`).
fn binary_pairs(names: &[String]) -> Vec<(String, String)> {
    twin_pairs(names, "binary", "smooth")
}

/// Pairs (soft, hard) of case names: a case whose name has a `hard` prefix or suffix (`X_hard`,
/// `hard-X`) or `hard` for `soft` (`X_hard` and `X_soft`), with its soft twin when that case is
/// there. A hard case without its twin is left out.
fn hard_pairs(names: &[String]) -> Vec<(String, String)> {
    twin_pairs(names, "hard", "soft")
}

/// Pairs (twin, case) of case names: a case whose name holds `word` as a part of its own (at an end
/// or between `_`/`-`: `X_word`, `word-X`, `X_word_Y`), and its twin, the name with `word` left out
/// or replaced by `other`, when that case is there.
fn twin_pairs(names: &[String], word: &str, other: &str) -> Vec<(String, String)> {
    let mut pairs = Vec::new();
    for case in names {
        let lower = case.to_lowercase();
        let Some(at) = lower.rfind(word) else {
            continue;
        };
        let (before, after) = (&case[..at], &case[at + word.len()..]);
        let separated = |s: &str, first: bool| {
            let c = if first {
                s.chars().next()
            } else {
                s.chars().last()
            };
            c.is_none_or(|c| c == '_' || c == '-')
        };
        if !(separated(before, false) && separated(after, true)) {
            continue;
        }
        let candidates = [
            format!("{before}{other}{after}"),
            format!("{}{after}", before.trim_end_matches(['_', '-'])),
            format!("{before}{}", after.trim_start_matches(['_', '-'])),
        ];
        if let Some(twin) = candidates
            .iter()
            .find(|c| !c.is_empty() && *c != case && names.contains(c))
        {
            pairs.push((twin.clone(), case.clone()));
        }
    }
    pairs
}

/// One case, read and drawn.
struct Case {
    name: String,
    run: Run,
    /// (stem, title, svg).
    figures: Vec<(String, String, String)>,
    notes: Vec<String>,
}

const STYLE: &str = r#"
body { font-family: "DejaVu Sans", Verdana, Arial, sans-serif; margin: 0 auto; max-width: 1640px;
       padding: 16px 28px 48px; color: #1b1b1b; background: #fff; line-height: 1.45; }
h1 { font-size: 1.7em; margin-bottom: 0.2em; }
h2 { font-size: 1.35em; border-bottom: 2px solid #ddd; padding-bottom: 4px; margin-top: 2.2em; }
h3 { font-size: 1.1em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 10px 0 18px; font-size: 0.92em; }
th, td { border: 1px solid #cfcfcf; padding: 4px 9px; text-align: left; vertical-align: top; }
th { background: #f1f3f5; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.pass { color: #116b1f; font-weight: bold; }
.fail { color: #b00020; font-weight: bold; }
.reported { color: #555; }
.figures { display: flex; flex-direction: column; gap: 18px; }
figure { margin: 0 0 18px; border: 1px solid #e2e2e2; padding: 6px; background: #fff; width: fit-content; max-width: calc(100% - 14px); }
figure svg { max-width: 100%; height: auto; display: block; }
figure svg polyline.series { vector-effect: non-scaling-stroke; }
figcaption { font-size: 0.88em; color: #444; padding: 4px 2px 0; }
pre { background: #f6f8fa; border: 1px solid #ddd; padding: 12px; overflow-x: auto; font-size: 0.85em; }
.note { color: #6b4e00; background: #fff8e1; border-left: 4px solid #f0b400; padding: 4px 10px; margin: 4px 0; font-size: 0.9em; }
nav ul { columns: 3; }
"#;

/// The summary keys compared between smooth and binary activation, with their titles.
const CONTINUITY_KEYS: [(&str, &str); 4] = [
    (
        "max_joint_velocity_jump_rad_s",
        "largest joint velocity jump between steps (rad/s)",
    ),
    (
        "max_joint_acceleration_jump_rad_s2",
        "largest joint acceleration jump (rad/s²)",
    ),
    ("max_joint_velocity_rad_s", "largest joint speed (rad/s)"),
    ("max_path_error_m", "largest path error of arm A (m)"),
];

/// Writes `out_dir/report.html` from a `dualarm reproduce` directory (see the module doc). A
/// directory without `results.json` or `results.md`, or without a run directory, is not one: an
/// error, and nothing is written.
pub fn write_report(out_dir: &Path) -> Result<()> {
    write_report_as(out_dir, out_dir)
}

/// [`write_report`] for a directory written under another name than the one it will have:
/// the report names `shown` as the directory of its runs (`dualarm reproduce` writes its output
/// beside its target and renames it at the end).
pub fn write_report_as(out_dir: &Path, shown: &Path) -> Result<()> {
    if !out_dir.is_dir() {
        bail!("{}: no such directory", out_dir.display());
    }
    let results = Results::read(out_dir)?;
    let dirs = case_dirs(out_dir)?;
    if dirs.is_empty() {
        bail!(
            "{}: not a `dualarm reproduce` output: it has no run directory (a sub-directory with \
             log.csv; reproduce writes one per case)",
            out_dir.display()
        );
    }
    let mut cases = Vec::new();
    for (name, dir) in dirs {
        let run = Run::read(&dir).with_context(|| format!("case {name}"))?;
        let (figures, notes) = run.figures();
        let figures = figures
            .iter()
            .map(|f| Ok((f.stem.clone(), f.title.clone(), f.to_svg()?)))
            .collect::<Result<Vec<_>>>()
            .with_context(|| format!("case {name}"))?;
        cases.push(Case {
            name,
            run,
            figures,
            notes,
        });
    }
    let html = render(shown, &results, &cases);
    let path = out_dir.join("report.html");
    let tmp = out_dir.join(format!(".report.html.{}.tmp", std::process::id()));
    std::fs::write(&tmp, html).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, &path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

fn anchor(name: &str) -> String {
    let slug: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect();
    format!("case-{slug}")
}

fn render(out_dir: &Path, results: &Results, cases: &[Case]) -> String {
    let mut h = String::with_capacity(1 << 20);
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>dualarm: reproduction report</title>\n<style>{STYLE}</style>\n</head>\n<body>\n\
         <h1>Cooperative dual-arm control under joint limits: reproduction report</h1>\n\
         <p>Generated by <code>dualarm</code> from the runs in <code>{}</code>: the claims of \
         each scenario file (its <code>[[expect]]</code> table) checked on its run, the smooth activation against the binary one, the \
         soft joint-limit avoidance against hard joint bounds, and every case's figures (the kinds of the paper's Fig. 2a, 3, 4, 5/8, 6, 9 and 10), drawn \
         from each run's <code>log.csv</code> and <code>summary.json</code>.</p>\n",
        esc(&out_dir.display().to_string())
    );
    h.push_str("<nav><ul>\n<li><a href=\"#results\">Results</a></li>\n<li><a href=\"#cases\">Cases at a glance</a></li>\n<li><a href=\"#smooth-binary\">Smooth against binary activation</a></li>\n<li><a href=\"#soft-hard\">Soft against hard joint bounds</a></li>\n");
    for c in cases {
        let _ = writeln!(
            h,
            "<li><a href=\"#{}\">Case {}</a></li>",
            anchor(&c.name),
            esc(&c.name)
        );
    }
    h.push_str("</ul></nav>\n");

    // Results.
    h.push_str("<h2 id=\"results\">Results: the claims and what the runs measured</h2>\n");
    match results {
        Results::Table(rows) => results_table(&mut h, rows),
        Results::Markdown(text) => {
            h.push_str("<p>From <code>results.md</code>:</p>\n<pre>");
            h.push_str(&esc(text));
            h.push_str("</pre>\n");
        }
    }

    overview(&mut h, cases);
    smooth_binary(&mut h, cases);
    soft_hard(&mut h, cases);

    for c in cases {
        let _ = writeln!(
            h,
            "<h2 id=\"{}\">Case {}</h2>",
            anchor(&c.name),
            esc(&c.name)
        );
        case_facts(&mut h, c);
        for note in &c.notes {
            let _ = writeln!(h, "<p class=\"note\">{}</p>", esc(note));
        }
        h.push_str("<div class=\"figures\">\n");
        for (stem, title, svg) in &c.figures {
            let _ = writeln!(
                h,
                "<figure id=\"{}-{}\">\n{}\n<figcaption>{} ({})</figcaption>\n</figure>",
                anchor(&c.name),
                esc(stem),
                svg,
                esc(title),
                esc(stem)
            );
        }
        h.push_str("</div>\n");
    }
    h.push_str("</body>\n</html>\n");
    h
}

fn results_table(h: &mut String, rows: &[ResultRow]) {
    if rows.is_empty() {
        h.push_str("<p class=\"note\">results.json lists no claims.</p>\n");
        return;
    }
    let paper = rows.iter().any(|r| !r.paper.is_empty());
    let bound = rows.iter().any(|r| !r.bound.is_empty());
    let (passed, failed) = rows.iter().fold((0, 0), |(p, f), r| match r.pass.passed() {
        Some(true) => (p + 1, f),
        Some(false) => (p, f + 1),
        None => (p, f),
    });
    let _ = writeln!(
        h,
        "<p>{} claims: <span class=\"pass\">{passed} pass</span>, <span class=\"{}\">{failed} fail</span>, {} reported only.</p>",
        rows.len(),
        if failed > 0 { "fail" } else { "reported" },
        rows.len() - passed - failed
    );
    h.push_str("<table class=\"results\">\n<thead><tr><th>case</th><th>claim</th>");
    if paper {
        h.push_str("<th>in words (<code>paper</code>)</th>");
    }
    h.push_str("<th>measured</th>");
    if bound {
        h.push_str("<th>bound</th>");
    }
    h.push_str("<th>result</th></tr></thead>\n<tbody>\n");
    for r in rows {
        let _ = write!(
            h,
            "<tr><td>{}</td><td><code>{}</code></td>",
            esc(&r.case),
            esc(&r.claim)
        );
        if paper {
            let _ = write!(h, "<td>{}</td>", esc(&r.paper));
        }
        let _ = write!(h, "<td>{}</td>", esc(&r.measured));
        if bound {
            let _ = write!(h, "<td>{}</td>", esc(&r.bound));
        }
        let (class, text) = match r.pass.passed() {
            Some(true) => ("pass", "pass"),
            Some(false) => ("fail", "FAIL"),
            None => ("reported", "reported"),
        };
        let _ = writeln!(h, "<td class=\"{class}\">{text}</td></tr>");
    }
    h.push_str("</tbody>\n</table>\n");
}

fn number_cell(run: &Run, key: &str) -> String {
    match run.summary.number(key) {
        Some(v) => format!("<td class=\"num\">{}</td>", format_number(v)),
        None => "<td class=\"num\">–</td>".into(),
    }
}

fn overview(h: &mut String, cases: &[Case]) {
    h.push_str("<h2 id=\"cases\">Cases at a glance</h2>\n");
    h.push_str(
        "<table>\n<thead><tr><th>case</th><th>robot</th><th>activation</th><th>priority</th>\
         <th>max relative position error (m)</th><th>max relative orientation error (rad)</th>\
         <th>max path error (m)</th><th>max joint acceleration jump (rad/s²)</th>\
         <th>joint limits kept</th></tr></thead>\n<tbody>\n",
    );
    for c in cases {
        let s = &c.run.summary;
        let kept = match s.json.get("joint_limits").and_then(Value::as_array) {
            Some(list) if !list.is_empty() => {
                let crossed: Vec<String> = list
                    .iter()
                    .filter(|j| j.get("violated").and_then(Value::as_bool) == Some(true))
                    .map(|j| {
                        format!(
                            "q_{}{}",
                            j.get("arm")
                                .and_then(Value::as_str)
                                .unwrap_or("?")
                                .to_uppercase(),
                            j.get("joint").and_then(Value::as_u64).unwrap_or(0)
                        )
                    })
                    .collect();
                if crossed.is_empty() {
                    "<span class=\"pass\">all</span>".to_string()
                } else {
                    format!(
                        "<span class=\"fail\">crossed: {}</span>",
                        esc(&crossed.join(", "))
                    )
                }
            }
            _ => "no limited joint".into(),
        };
        let _ = writeln!(
            h,
            "<tr><td><a href=\"#{}\">{}</a></td><td>{}</td><td>{}</td><td>{}</td>{}{}{}{}<td>{kept}</td></tr>",
            anchor(&c.name),
            esc(&c.name),
            esc(s.text("robot").unwrap_or("–")),
            esc(s.text("activation").unwrap_or("–")),
            esc(s.text("priority").unwrap_or("–")),
            number_cell(&c.run, "max_relative_position_error_m"),
            number_cell(&c.run, "max_relative_orientation_error_rad"),
            number_cell(&c.run, "max_path_error_m"),
            number_cell(&c.run, "max_joint_acceleration_jump_rad_s2"),
        );
    }
    h.push_str("</tbody>\n</table>\n");
}

fn smooth_binary(h: &mut String, cases: &[Case]) {
    h.push_str("<h2 id=\"smooth-binary\">Smooth against binary activation</h2>\n");
    h.push_str(
        "<p>The paper (Section 4.2, Fig. 6) argues that the smooth activation of eq. (15) removes \
         the discontinuities a binary switch puts into the joint velocity commands. Each pair below \
         is one case run with both activations (case directories whose names differ by \
         <code>binary</code>).</p>\n",
    );
    let names: Vec<String> = cases.iter().map(|c| c.name.clone()).collect();
    let pairs = binary_pairs(&names);
    if pairs.is_empty() {
        h.push_str("<p class=\"note\">No pair of cases differing by <code>binary</code> in this directory.</p>\n");
        return;
    }
    let find = |n: &str| cases.iter().find(|c| c.name == n);
    for (smooth, binary) in &pairs {
        let (Some(s), Some(b)) = (find(smooth), find(binary)) else {
            continue;
        };
        let _ = writeln!(
            h,
            "<h3>{} (smooth) against {} (binary)</h3>",
            esc(smooth),
            esc(binary)
        );
        h.push_str(
            "<table>\n<thead><tr><th>summary value</th><th>smooth</th><th>binary</th>\
             <th>binary / smooth</th></tr></thead>\n<tbody>\n",
        );
        for (key, title) in CONTINUITY_KEYS {
            let (vs, vb) = (s.run.summary.number(key), b.run.summary.number(key));
            let ratio = match (vs, vb) {
                (Some(x), Some(y)) if x != 0.0 => format_number(y / x),
                _ => "–".into(),
            };
            let _ = writeln!(
                h,
                "<tr><td>{} <code>{key}</code></td>{}{}<td class=\"num\">{ratio}</td></tr>",
                esc(title),
                number_cell(&s.run, key),
                number_cell(&b.run, key),
            );
        }
        h.push_str("</tbody>\n</table>\n");
        let figure = velocity_comparison((smooth, &s.run.log), (binary, &b.run.log))
            .and_then(|f| Ok((f.title.clone(), f.to_svg()?)));
        match figure {
            Ok((title, svg)) => {
                let _ = writeln!(
                    h,
                    "<figure>\n{svg}\n<figcaption>{}: the same scales left and right; shaded: a \
                     limited joint past its threshold.</figcaption>\n</figure>",
                    esc(&title)
                );
            }
            Err(e) => {
                let _ = writeln!(
                    h,
                    "<p class=\"note\">No velocity comparison: {}</p>",
                    esc(&format!("{e:#}"))
                );
            }
        }
    }
}

/// The summary keys compared between soft and hard joint bounds, with their titles (then the
/// per-level scale factors and the limited joints' margins, which `soft_hard` adds).
const BOUNDS_KEYS: [(&str, &str); 6] = [
    ("max_path_error_m", "largest path error of arm A (m)"),
    ("final_path_error_m", "final path error of arm A (m)"),
    (
        "max_relative_position_error_m",
        "largest relative position error (m)",
    ),
    (
        "max_bound_violation_rad",
        "deepest crossing of a bound (rad; 0 when kept)",
    ),
    (
        "time_saturated_s",
        "time the hard bounds changed the command (s)",
    ),
    ("max_joint_velocity_rad_s", "largest joint speed (rad/s)"),
];

/// A value of a summary's `levels` list (`min_scale`, `steps_scaled`) of level `level` (from 1).
fn level_value(run: &Run, level: usize, key: &str) -> Option<f64> {
    run.summary
        .json
        .get("levels")?
        .as_array()?
        .iter()
        .find(|l| l.get("level").and_then(Value::as_u64) == Some(level as u64))?
        .get(key)?
        .as_f64()
}

/// A limited joint's entry of a summary's `joint_limits` list.
fn joint_limit_entry<'a>(run: &'a Run, arm: &str, joint: usize) -> Option<&'a Value> {
    run.summary
        .json
        .get("joint_limits")?
        .as_array()?
        .iter()
        .find(|j| {
            j.get("arm").and_then(Value::as_str) == Some(arm)
                && j.get("joint").and_then(Value::as_u64) == Some(joint as u64)
        })
}

fn optional_cell(v: Option<f64>) -> String {
    match v {
        Some(v) => format!("<td class=\"num\">{}</td>", format_number(v)),
        None => "<td class=\"num\">–</td>".into(),
    }
}

/// Soft against hard joint bounds (issue: hard joint bounds, item 5): each case beside its twin
/// with `hard_bounds = true`, the joints' margins, the path error and the hard run's scale
/// factors.
fn soft_hard(h: &mut String, cases: &[Case]) {
    h.push_str("<h2 id=\"soft-hard\">Soft against hard joint bounds</h2>\n");
    h.push_str(
        "<p>The paper's joint-limit avoidance is soft: the repulsion of eq. (13)-(15) is a wish \
         of low priority that the tasks above it can overrule. With hard joint bounds \
         (<code>[controller] hard_bounds = true</code>, <code>docs/controller.md</code>, \
         \"Hard joint bounds\") the command is kept in a box of admissible joint velocities by \
         saturation in the null space, level by level; a level that cannot be met inside the box \
         is scaled (its scale factor below 1). Each pair below is one case run both ways (case \
         directories <code>X</code> and <code>X_hard</code>): the margin of each limited joint to \
         its limits (negative past a limit), arm A's path error, and what the bounds cost.</p>\n",
    );
    let names: Vec<String> = cases.iter().map(|c| c.name.clone()).collect();
    let pairs = hard_pairs(&names);
    if pairs.is_empty() {
        h.push_str(
            "<p class=\"note\">No pair of cases <code>X</code> and <code>X_hard</code> in this \
             directory.</p>\n",
        );
        return;
    }
    let find = |n: &str| cases.iter().find(|c| c.name == n);
    for (soft, hard) in &pairs {
        let (Some(s), Some(b)) = (find(soft), find(hard)) else {
            continue;
        };
        let _ = writeln!(
            h,
            "<h3 id=\"soft-hard-{}\">{} (soft) against {} (hard bounds)</h3>",
            anchor(hard).trim_start_matches("case-"),
            esc(soft),
            esc(hard)
        );
        h.push_str(
            "<table class=\"soft-hard\">\n<thead><tr><th>summary value</th><th>soft</th>\
             <th>hard</th></tr></thead>\n<tbody>\n",
        );
        let flag = |c: &Case| match c
            .run
            .summary
            .json
            .get("hard_bounds")
            .and_then(Value::as_bool)
        {
            Some(true) => "on",
            Some(false) => "off",
            None => "–",
        };
        let _ = writeln!(
            h,
            "<tr><td>hard joint bounds <code>hard_bounds</code></td><td>{}</td><td>{}</td></tr>",
            flag(s),
            flag(b)
        );
        for (key, title) in BOUNDS_KEYS {
            let _ = writeln!(
                h,
                "<tr><td>{} <code>{key}</code></td>{}{}</tr>",
                esc(title),
                number_cell(&s.run, key),
                number_cell(&b.run, key),
            );
        }
        let levels = b
            .run
            .summary
            .json
            .get("levels")
            .and_then(Value::as_array)
            .map_or(0, Vec::len);
        for level in 1..=levels {
            for (key, title) in [
                ("min_scale", "smallest scale factor (1 = met)"),
                ("steps_scaled", "steps scaled"),
            ] {
                let name = if key == "min_scale" {
                    format!("level_{level}_min_scale")
                } else {
                    format!("levels[{}].{key}", level - 1)
                };
                // A count as a whole number.
                let cell = |c: &Case| match level_value(&c.run, level, key) {
                    Some(v) if key == "steps_scaled" => format!("<td class=\"num\">{v}</td>"),
                    v => optional_cell(v),
                };
                let _ = writeln!(
                    h,
                    "<tr><td>level {level}: {title} <code>{name}</code></td>{}{}</tr>",
                    cell(s),
                    cell(b),
                );
            }
        }
        for l in &b.run.summary.limits {
            let margin = |c: &Case| {
                joint_limit_entry(&c.run, &l.arm, l.joint)
                    .and_then(|e| e.get("min_margin_rad"))
                    .and_then(Value::as_f64)
            };
            let _ = writeln!(
                h,
                "<tr><td>smallest margin of {} to [{}, {}] ({}; negative: crossed)</td>{}{}</tr>",
                esc(&l.name()),
                format_number(l.lower_rad),
                format_number(l.upper_rad),
                b.run.summary.unit(&l.arm, l.joint),
                optional_cell(margin(s)),
                optional_cell(margin(b)),
            );
        }
        h.push_str("</tbody>\n</table>\n");
        let figure = soft_hard_comparison((soft, &s.run.log), (hard, &b.run.log, &b.run.summary))
            .and_then(|f| Ok((f.title.clone(), f.to_svg()?)));
        match figure {
            Ok((title, svg)) => {
                let _ = writeln!(
                    h,
                    "<figure class=\"soft-hard\">\n{svg}\n<figcaption>{}: blue (wide) the soft run, \
                     orange the hard one on top (where they coincide, orange inside blue); the red \
                     line is the limit.</figcaption>\n</figure>",
                    esc(&title)
                );
            }
            Err(e) => {
                let _ = writeln!(
                    h,
                    "<p class=\"note\">No soft/hard figure: {}</p>",
                    esc(&format!("{e:#}"))
                );
            }
        }
    }
}

/// With hard bounds: the summary's `bounded_joints`, one row per joint (its bounds in its unit,
/// the smallest margin, the largest speed, whether both were kept). Nothing without the key.
fn bounded_joints(h: &mut String, summary: &Value) {
    let Some(list) = summary.get("bounded_joints").and_then(Value::as_array) else {
        return;
    };
    if list.is_empty() {
        return;
    }
    h.push_str(
        "<table class=\"bounded\">\n<thead><tr><th>joint (hard bounds)</th>\
         <th>position bounds</th><th>speed bound</th><th>smallest margin</th>\
         <th>largest speed</th><th>bounds kept</th></tr></thead>\n<tbody>\n",
    );
    for e in list {
        let number = |key: &str| e.get(key).and_then(Value::as_f64);
        let flag = |key: &str| e.get(key).and_then(Value::as_bool);
        let arm = e.get("arm").and_then(Value::as_str).unwrap_or("?");
        let joint = e.get("joint").and_then(Value::as_u64).unwrap_or(0) as usize;
        let unit = esc(e.get("unit").and_then(Value::as_str).unwrap_or(""));
        let with_unit = |v: Option<f64>, per: &str| {
            v.map_or("–".into(), |v| {
                format!("{} {unit}{per}", format_number(v))
            })
        };
        let kept = match (flag("violated"), flag("speed_exceeded")) {
            (Some(false), Some(false)) => "<span class=\"pass\">yes</span>",
            (Some(_), Some(_)) => "<span class=\"fail\">no</span>",
            _ => "–",
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>[{}, {}] {unit}</td><td class=\"num\">{}</td>\
             <td class=\"num\">{}</td><td class=\"num\">{}</td><td>{kept}</td></tr>",
            esc(&joint_name(arm, joint)),
            number("lower").map_or("−∞".into(), format_number),
            number("upper").map_or("∞".into(), format_number),
            with_unit(number("max_velocity"), "/s"),
            with_unit(number("min_margin"), ""),
            with_unit(number("max_speed"), "/s"),
        );
    }
    h.push_str("</tbody>\n</table>\n");
}

fn case_facts(h: &mut String, c: &Case) {
    let s = &c.run.summary;
    let mut facts = Vec::new();
    for (key, title) in [
        ("scenario", "scenario"),
        ("robot", "robot model"),
        ("hierarchy", "hierarchy"),
        ("activation", "activation"),
        ("repulsion_target", "repulsion target"),
        ("orientation_error", "orientation error"),
        ("priority", "priority of the joint-limit term"),
    ] {
        if let Some(v) = s.text(key) {
            facts.push(format!("{title}: <b>{}</b>", esc(v)));
        }
    }
    if let Some(d) = s.number("duration_s") {
        facts.push(format!("duration: <b>{} s</b>", format_number(d)));
    }
    facts.push(format!("log rows: <b>{}</b>", c.run.log.rows()));
    let _ = writeln!(h, "<p>{}</p>", facts.join(" · "));

    if !s.limits.is_empty() {
        // rad, or m for a prismatic joint (named in the header when the case has one).
        let prismatic: Vec<String> = s
            .limits
            .iter()
            .filter(|l| s.unit(&l.arm, l.joint) == "m")
            .map(|l| l.name())
            .collect();
        let unit = if prismatic.is_empty() {
            "rad".to_string()
        } else {
            format!("rad; m: {}", esc(&prismatic.join(", ")))
        };
        let _ = write!(
            h,
            "<table>\n<thead><tr><th>joint</th><th>limits ({unit})</th><th>thresholds ({unit})</th>\
             <th>smallest margin ({unit})</th><th>limit kept</th></tr></thead>\n<tbody>\n",
        );
        let list = s.json.get("joint_limits").and_then(Value::as_array);
        for (i, l) in s.limits.iter().enumerate() {
            let entry = list.and_then(|v| v.get(i));
            let margin = entry
                .and_then(|e| e.get("min_margin_rad"))
                .and_then(Value::as_f64);
            let violated = entry
                .and_then(|e| e.get("violated"))
                .and_then(Value::as_bool);
            let thresholds = match (l.lower_threshold_rad, l.upper_threshold_rad) {
                (Some(a), Some(b)) => format!("[{}, {}]", format_number(a), format_number(b)),
                _ => "–".into(),
            };
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>[{}, {}]</td><td>{thresholds}</td><td class=\"num\">{}</td><td>{}</td></tr>",
                esc(&l.name()),
                format_number(l.lower_rad),
                format_number(l.upper_rad),
                margin.map_or("–".into(), format_number),
                match violated {
                    Some(false) => "<span class=\"pass\">yes</span>",
                    Some(true) => "<span class=\"fail\">no</span>",
                    None => "–",
                }
            );
        }
        h.push_str("</tbody>\n</table>\n");
    }
    bounded_joints(h, &s.json);

    // Every scalar of the summary, folded away.
    if let Some(map) = s.json.as_object() {
        let scalars: Vec<(&String, String)> = map
            .iter()
            .filter_map(|(k, v)| match v {
                Value::Number(n) => n.as_f64().map(|x| (k, format_number(x))),
                Value::Bool(b) => Some((k, b.to_string())),
                Value::String(s) => Some((k, s.clone())),
                _ => None,
            })
            .collect();
        if !scalars.is_empty() {
            h.push_str("<details><summary>All summary values</summary>\n<table>\n<tbody>\n");
            for (k, v) in scalars {
                let _ = writeln!(
                    h,
                    "<tr><td><code>{}</code></td><td class=\"num\">{}</td></tr>",
                    esc(k),
                    esc(&v)
                );
            }
            h.push_str("</tbody>\n</table>\n</details>\n");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_cases_pair_with_their_smooth_twin() {
        let names: Vec<String> = [
            "case1",
            "case1_binary",
            "binary-case2",
            "case2",
            "case3_smooth",
            "case3_binary",
            "lone_binary_x",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let pairs = binary_pairs(&names);
        assert!(pairs.contains(&("case1".into(), "case1_binary".into())));
        assert!(pairs.contains(&("case2".into(), "binary-case2".into())));
        assert!(pairs.contains(&("case3_smooth".into(), "case3_binary".into())));
        assert_eq!(pairs.len(), 3);
    }

    #[test]
    fn hard_cases_pair_with_their_soft_twin() {
        let names: Vec<String> = [
            "caseB_ideal",
            "caseB_ideal_hard",
            "case3_pib_exact",
            "case3_pib_exact_hard",
            "hard-case2",
            "case2",
            "x_soft",
            "x_hard",
            "lone_hard",
            "caseC_ideal_exact",
            // "hard" inside a word is no hard twin.
            "caseB_hardware",
            "caseB_ware",
            "caseBware",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let pairs = hard_pairs(&names);
        assert!(pairs.contains(&("caseB_ideal".into(), "caseB_ideal_hard".into())));
        assert!(pairs.contains(&("case3_pib_exact".into(), "case3_pib_exact_hard".into())));
        assert!(pairs.contains(&("case2".into(), "hard-case2".into())));
        assert!(pairs.contains(&("x_soft".into(), "x_hard".into())));
        assert_eq!(pairs.len(), 4, "{pairs:?}");
    }

    #[test]
    fn results_json_rows_are_read_back_as_written() {
        let rows = vec![
            ResultRow {
                case: "c1".into(),
                claim: "limit_kept".into(),
                paper: "q_A2 stays inside its limit.".into(),
                measured: "q_A2 margin = 0.0130 rad".into(),
                bound: "≥ 0e0".into(),
                pass: Verdict::Checked(true),
            },
            ResultRow {
                case: "c1".into(),
                claim: "path_errors".into(),
                paper: "Reported.".into(),
                measured: "max_path_error_m = 0.0112".into(),
                bound: "reported".into(),
                pass: Verdict::Reported(ReportedTag::Reported),
            },
        ];
        let text = serde_json::to_string_pretty(&rows).unwrap();
        // Never null: a reported value says so.
        assert!(text.contains("\"pass\": \"reported\""), "{text}");
        assert!(!text.contains("null"), "{text}");
        assert_eq!(
            parse_results_json(&text, Path::new("results.json")).unwrap(),
            rows
        );
        assert!(parse_results_json("[]", Path::new("r.json"))
            .unwrap()
            .is_empty());
    }

    #[test]
    fn results_json_in_another_shape_is_an_error_naming_file_key_and_line() {
        let row = r#"{"case": "c", "claim": "x", "paper": "p", "measured": "m", "bound": "b", "pass": true}"#;
        for (text, names) in [
            // Shapes no writer produces: rows under a key, other field names, a number measured,
            // a missing field, a pass given as a word.
            (format!(r#"{{"rows": [{row}]}}"#), vec!["r.json:1:"]),
            (
                format!("[\n{row},\n{}]", row.replace("\"pass\"", "\"passed\"")),
                vec!["r.json:3:", "[1]", "passed"],
            ),
            (
                format!("[{}]", row.replace(r#""m""#, "0.02")),
                vec!["[0].measured", "string"],
            ),
            (
                format!("[{}]", row.replace(r#""bound": "b", "#, "")),
                vec!["bound"],
            ),
            (
                format!("[{}]", row.replace("true", r#""pass""#)),
                vec!["[0].pass"],
            ),
            (
                format!("[{}]", row.replace("true", "null")),
                vec!["[0].pass"],
            ),
        ] {
            let err = parse_results_json(&text, Path::new("r.json"))
                .unwrap_err()
                .to_string();
            for name in names {
                assert!(err.contains(name), "{name} missing from: {err}");
            }
        }
    }

    #[test]
    fn numbers_have_four_significant_digits() {
        assert_eq!(format_number(0.0123456), "0.01235");
        assert_eq!(format_number(1234.6), "1235");
        assert_eq!(format_number(2.5e-7), "2.500e-7");
        assert_eq!(format_number(0.5), "0.5");
    }
}
