//! Checks the paper's claims attached to a scenario ([`crate::scenario::Expectation`]) against a
//! run's [`Summary`]. Claims that need another run (another scenario, or the same one without
//! joint-limit avoidance) get it from a lookup (which reports a failed run as a message), so that
//! callers can cache runs.

use std::path::{Path, PathBuf};

use crate::scenario::{Bounds, Check, Expectation, Metric, Scenario};
use crate::sim::{run_summary, SimError, Summary};

/// A run a claim needs besides its own.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct RunKey {
    /// The scenario file.
    pub path: PathBuf,
    /// With every repulsion gain h set to 0.
    pub without_avoidance: bool,
}

impl RunKey {
    /// Loads the scenario and runs it (no log).
    pub fn run(&self) -> Result<Summary, SimError> {
        let scenario = Scenario::load(&self.path).map_err(SimError::Scenario)?;
        let scenario = if self.without_avoidance {
            scenario.without_avoidance()
        } else {
            scenario
        };
        run_summary(&scenario)
    }
}

/// The outcome of one claim.
#[derive(Clone, Debug, PartialEq)]
pub struct ClaimResult {
    /// The claim's identifier.
    pub id: String,
    /// The paper's claim, in words.
    pub paper: String,
    /// What was measured, e.g. `max_relative_position_error_m = 3.1e-9`.
    pub measured: String,
    /// The bound, e.g. `≤ 1e-6`; `reported` for claims that are not checked.
    pub expected: String,
    /// Whether the claim holds (always true for reports).
    pub passed: bool,
    /// Whether it was checked (false for reports).
    pub checked: bool,
}

/// The value of `metric`; NaN, which no bound contains, for a value the run does not have (the
/// margin of a joint without a limit, a physics figure of a run without physics, an arm or task
/// another scenario of a `compare` lacks).
fn value(summary: &Summary, metric: &Metric) -> f64 {
    summary.value(metric).unwrap_or(f64::NAN)
}

/// `a / b`, or why the quotient shows nothing: a claim on a ratio passes only on a finite ratio of
/// two finite values over a non-zero denominator (`x / 0` would be `inf` and pass any lower bound;
/// `0 / 0` is NaN), so that no claim holds without being shown.
fn quotient(a: f64, b: f64) -> Result<f64, &'static str> {
    if !a.is_finite() || !b.is_finite() {
        Err("a value is missing, so there is no ratio to check")
    } else if b == 0.0 {
        Err("the denominator is 0, so there is no ratio to check")
    } else {
        let r = a / b;
        if r.is_finite() {
            Ok(r)
        } else {
            Err("the ratio overflows, so there is no ratio to check")
        }
    }
}

/// The row of a ratio `a / b` whose values `values` describes: `values` and the ratio as
/// `with_ratio` writes it, checked against `bounds`, or, when the ratio shows nothing, failed as
/// `values` and the reason (no `inf` or `NaN` is written).
fn ratio_row(
    expectation: &Expectation,
    values: String,
    with_ratio: fn(&str) -> String,
    (a, b): (f64, f64),
    bounds: &Bounds,
) -> ClaimResult {
    match quotient(a, b) {
        Ok(r) => bounded(
            expectation,
            format!("{values}{}", with_ratio(&short(r))),
            r,
            bounds,
        ),
        Err(why) => ClaimResult {
            expected: bounds.to_string(),
            ..failed(expectation, format!("{values}: {why}"))
        },
    }
}

/// A value as a row shows it. Every number of a summary is finite, so a non-finite `v` is a value
/// the run does not have (see [`value`]): it reads `no value`, never `NaN` or `inf`.
fn short(v: f64) -> String {
    if !v.is_finite() {
        "no value".into()
    } else if v == 0.0 {
        format!("{v}")
    } else if (1e-3..1e4).contains(&v.abs()) {
        format!("{v:.4}")
    } else {
        format!("{v:.3e}")
    }
}

fn bounded(expectation: &Expectation, measured: String, v: f64, bounds: &Bounds) -> ClaimResult {
    ClaimResult {
        id: expectation.id.clone(),
        paper: expectation.paper.clone(),
        measured,
        expected: bounds.to_string(),
        passed: bounds.contains(v),
        checked: true,
    }
}

fn failed(expectation: &Expectation, why: String) -> ClaimResult {
    ClaimResult {
        id: expectation.id.clone(),
        paper: expectation.paper.clone(),
        measured: why,
        expected: String::new(),
        passed: false,
        checked: true,
    }
}

/// Checks one claim of the scenario at `scenario_path` against its run's `summary`.
pub fn evaluate(
    expectation: &Expectation,
    scenario_path: &Path,
    summary: &Summary,
    lookup: &mut dyn FnMut(&RunKey) -> Result<Summary, String>,
) -> ClaimResult {
    match &expectation.check {
        Check::Metric { metric, bounds } => {
            let v = value(summary, metric);
            bounded(expectation, format!("{metric} = {}", short(v)), v, bounds)
        }
        Check::JointMargin {
            arm,
            joint,
            unit,
            bounds,
            without_avoidance,
        } => {
            let other;
            let source = if *without_avoidance {
                match lookup(&RunKey {
                    path: scenario_path.to_path_buf(),
                    without_avoidance: true,
                }) {
                    Ok(s) => {
                        other = s;
                        &other
                    }
                    Err(e) => {
                        return failed(
                            expectation,
                            format!("the run without avoidance failed: {e}"),
                        )
                    }
                }
            } else {
                summary
            };
            let Some(j) = source.joint_limit(arm, *joint) else {
                return failed(expectation, format!("no limit on q_{arm}{joint}"));
            };
            let label = format!(
                "q_{}{} margin{} = {} {unit}",
                arm.to_uppercase(),
                joint,
                if *without_avoidance {
                    " without avoidance"
                } else {
                    ""
                },
                short(j.min_margin_rad)
            );
            bounded(expectation, label, j.min_margin_rad, bounds)
        }
        Check::Ratio {
            numerator,
            denominator,
            bounds,
        } => {
            let (a, b) = (value(summary, numerator), value(summary, denominator));
            ratio_row(
                expectation,
                format!("{numerator} / {denominator} = {} / {}", short(a), short(b)),
                |r| format!(" = {r}"),
                (a, b),
                bounds,
            )
        }
        Check::Compare {
            metric,
            other,
            bounds,
        } => {
            let other_summary = match lookup(&RunKey {
                path: other.clone(),
                without_avoidance: false,
            }) {
                Ok(s) => s,
                Err(e) => {
                    return failed(
                        expectation,
                        format!("the run of {} failed: {e}", other.display()),
                    )
                }
            };
            let (a, b) = (value(summary, metric), value(&other_summary, metric));
            ratio_row(
                expectation,
                format!(
                    "{metric}: {} here, {} in {}",
                    short(a),
                    short(b),
                    other_summary.scenario
                ),
                |r| format!(" (ratio {r})"),
                (a, b),
                bounds,
            )
        }
        Check::Report { metrics } => ClaimResult {
            id: expectation.id.clone(),
            paper: expectation.paper.clone(),
            measured: metrics
                .iter()
                .map(|m| format!("{m} = {}", short(value(summary, m))))
                .collect::<Vec<_>>()
                .join("; "),
            expected: "reported".into(),
            passed: true,
            checked: false,
        },
    }
}

/// Checks every claim of `scenario` against its run's `summary`.
pub fn evaluate_all(
    scenario: &Scenario,
    summary: &Summary,
    lookup: &mut dyn FnMut(&RunKey) -> Result<Summary, String>,
) -> Vec<ClaimResult> {
    scenario
        .expectations
        .iter()
        .map(|e| evaluate(e, &scenario.path, summary, lookup))
        .collect()
}
