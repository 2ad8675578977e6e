//! What the figures take from a run's `summary.json` (written by `dualarm run`): the joint limits
//! and thresholds, the scenario file (for the arm drawings) and the metrics the report shows.
//!
//! Read as untyped JSON on purpose: the figures need a few keys, and a summary written by an
//! older or newer `dualarm run` with other keys must still plot. A missing threshold key is not an
//! error: the figure is drawn without threshold lines and [`RunSummary::notes`] says so.

use std::path::{Path, PathBuf};

use crate::error::{Context, Result};
use dualarm::model::JointKind;
use dualarm_sim::scenario::Scenario;
use serde_json::Value;

/// One limited joint.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitLines {
    /// The arm's name.
    pub arm: String,
    /// Joint number, from 1.
    pub joint: usize,
    /// `q_Lmin`, `q_Lmax` (rad).
    pub lower_rad: f64,
    /// See `lower_rad`.
    pub upper_rad: f64,
    /// `q_Tmin`, `q_Tmax` (rad), when the summary has them.
    pub lower_threshold_rad: Option<f64>,
    /// See `lower_threshold_rad`.
    pub upper_threshold_rad: Option<f64>,
}

impl LimitLines {
    /// `q_A2`-style name.
    pub fn name(&self) -> String {
        format!("q_{}{}", self.arm.to_uppercase(), self.joint)
    }

    /// The band widths β_min = q_Tmin − q_Lmin and β_max = q_Lmax − q_Tmax (rad), where known.
    pub fn bands(&self) -> Vec<f64> {
        let mut out = Vec::new();
        if let Some(t) = self.lower_threshold_rad {
            out.push(t - self.lower_rad);
        }
        if let Some(t) = self.upper_threshold_rad {
            out.push(self.upper_rad - t);
        }
        out.retain(|b| b.is_finite() && *b > 0.0);
        out
    }
}

/// A bounded joint whose smallest margin is at most this fraction of its range counts as having
/// reached its hard bounds (Fig. 10 draws it).
pub const NEAR_BOUND_FRACTION: f64 = 0.05;

/// The entries of `bounded_joints` near their bounds (see [`RunSummary::near_bounds`]); an entry
/// without both bounds and a margin is skipped (a continuous joint), as is one not readable.
fn near_bounds(json: &Value) -> Vec<LimitLines> {
    let Some(list) = json.get("bounded_joints").and_then(Value::as_array) else {
        return Vec::new();
    };
    list.iter()
        .filter_map(|e| {
            let number = |k: &str| e.get(k).and_then(Value::as_f64);
            let arm = e.get("arm").and_then(Value::as_str)?.to_lowercase();
            let joint = e.get("joint").and_then(Value::as_u64).filter(|&j| j >= 1)? as usize;
            let (lower, upper, margin) =
                (number("lower")?, number("upper")?, number("min_margin")?);
            (margin <= NEAR_BOUND_FRACTION * (upper - lower)).then_some(LimitLines {
                arm,
                joint,
                lower_rad: lower,
                upper_rad: upper,
                lower_threshold_rad: None,
                upper_threshold_rad: None,
            })
        })
        .collect()
}

/// The parts of `summary.json` the figures use.
#[derive(Clone, Debug, Default)]
pub struct RunSummary {
    /// The whole document (the report reads metrics from it).
    pub json: Value,
    /// `joint_limits`.
    pub limits: Vec<LimitLines>,
    /// With hard bounds: the joints of `bounded_joints` with both position bounds that came within
    /// [`NEAR_BOUND_FRACTION`] of their range of one (`min_margin`), as lines without thresholds.
    pub near_bounds: Vec<LimitLines>,
    /// The scenario file, when the summary names an existing one.
    pub scenario_path: Option<PathBuf>,
    /// The joints whose variable is a length (prismatic: m, m/s), by arm and number from 1: from
    /// `bounded_joints[].unit` (hard bounds), else from the scenario file's models; every other
    /// joint is revolute (rad), as is every joint when neither says.
    pub prismatic: Vec<(String, usize)>,
    /// Things the reader of the figures should know (printed on stderr).
    pub notes: Vec<String>,
}

impl RunSummary {
    /// Reads `run_dir/summary.json`; a missing file gives an empty summary and a note.
    pub fn read(run_dir: &Path) -> Result<RunSummary> {
        let path = run_dir.join("summary.json");
        if !path.exists() {
            return Ok(RunSummary {
                notes: vec![format!(
                    "{} is missing: figures drawn without joint limits",
                    path.display()
                )],
                ..RunSummary::default()
            });
        }
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let json: Value = serde_json::from_str(&text)
            .with_context(|| format!("{}: not valid JSON", path.display()))?;
        RunSummary::from_json(json, &path, run_dir)
    }

    fn from_json(json: Value, path: &Path, run_dir: &Path) -> Result<RunSummary> {
        let mut notes = Vec::new();
        let mut limits = Vec::new();
        let mut missing_thresholds = false;
        if let Some(list) = json.get("joint_limits") {
            let list = list
                .as_array()
                .with_context(|| format!("{}: 'joint_limits' must be a list", path.display()))?;
            for (i, entry) in list.iter().enumerate() {
                let key = |k: &str| format!("{}: joint_limits[{i}].{k}", path.display());
                let arm = entry
                    .get("arm")
                    .and_then(Value::as_str)
                    .filter(|s| !s.is_empty())
                    .map(str::to_lowercase)
                    .with_context(|| format!("{} must be an arm's name", key("arm")))?;
                let joint = entry
                    .get("joint")
                    .and_then(Value::as_u64)
                    .filter(|&j| j >= 1)
                    .with_context(|| format!("{} must be a joint number from 1", key("joint")))?
                    as usize;
                let number = |k: &str| -> Result<f64> {
                    entry
                        .get(k)
                        .and_then(Value::as_f64)
                        .with_context(|| format!("{} must be a number", key(k)))
                };
                let optional = |k: &str| entry.get(k).and_then(Value::as_f64);
                let lower_threshold_rad = optional("lower_threshold_rad");
                let upper_threshold_rad = optional("upper_threshold_rad");
                missing_thresholds |=
                    lower_threshold_rad.is_none() || upper_threshold_rad.is_none();
                limits.push(LimitLines {
                    arm,
                    joint,
                    lower_rad: number("lower_rad")?,
                    upper_rad: number("upper_rad")?,
                    lower_threshold_rad,
                    upper_threshold_rad,
                });
            }
        } else {
            notes.push(format!(
                "{} has no 'joint_limits': figures drawn without joint limits",
                path.display()
            ));
        }
        if missing_thresholds {
            notes.push(format!(
                "{} lacks lower_threshold_rad/upper_threshold_rad for some joint limits: \
                 their threshold lines are not drawn",
                path.display()
            ));
        }
        let scenario_path = scenario_file(&json, run_dir);
        Ok(RunSummary {
            near_bounds: near_bounds(&json),
            prismatic: prismatic_joints(&json, scenario_path.as_deref()),
            json,
            limits,
            scenario_path,
            notes,
        })
    }

    /// The unit of a joint's position: `"m"` for a prismatic joint, else `"rad"`.
    pub fn unit(&self, arm: &str, joint: usize) -> &'static str {
        if self.prismatic.iter().any(|(a, j)| a == arm && *j == joint) {
            "m"
        } else {
            "rad"
        }
    }

    /// A number of the summary, by key.
    pub fn number(&self, key: &str) -> Option<f64> {
        self.json.get(key).and_then(Value::as_f64)
    }

    /// A string of the summary, by key.
    pub fn text(&self, key: &str) -> Option<&str> {
        self.json.get(key).and_then(Value::as_str)
    }

    /// The limits of one joint.
    pub fn limit(&self, arm: &str, joint: usize) -> Option<&LimitLines> {
        self.limits
            .iter()
            .find(|l| l.arm == arm && l.joint == joint)
    }
}

/// The prismatic joints of a run (see [`RunSummary::prismatic`]): the `bounded_joints` whose
/// `unit` is `m`; without that list, those of the scenario file's models (none when it does not
/// load).
fn prismatic_joints(json: &Value, scenario: Option<&Path>) -> Vec<(String, usize)> {
    if let Some(list) = json.get("bounded_joints").and_then(Value::as_array) {
        return list
            .iter()
            .filter(|e| e.get("unit").and_then(Value::as_str) == Some("m"))
            .filter_map(|e| {
                let arm = e.get("arm").and_then(Value::as_str)?.to_lowercase();
                let joint = e.get("joint").and_then(Value::as_u64)? as usize;
                Some((arm, joint))
            })
            .collect();
    }
    let Some(scenario) = scenario.and_then(|p| Scenario::load(p).ok()) else {
        return Vec::new();
    };
    let rig = &scenario.rig;
    let mut out = Vec::new();
    for (i, arm) in rig.arms().iter().enumerate() {
        for (j, joint) in arm.model.joints().iter().enumerate() {
            if joint.kind == JointKind::Prismatic {
                out.push((rig.names()[i].clone(), j + 1));
            }
        }
    }
    out
}

/// The scenario file of the run: `scenario_path`, or `scenario` when it names an existing file
/// (today's summaries put the scenario's *name* under `scenario`). A relative path is tried
/// against the run directory, then the working directory.
fn scenario_file(json: &Value, run_dir: &Path) -> Option<PathBuf> {
    ["scenario_path", "scenario_file", "scenario"]
        .iter()
        .filter_map(|k| json.get(*k).and_then(Value::as_str))
        .flat_map(|s| {
            let p = PathBuf::from(s);
            if p.is_absolute() {
                vec![p]
            } else {
                vec![run_dir.join(&p), p]
            }
        })
        .find(|p| p.is_file())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn thresholds_are_optional_and_noted() {
        let s = RunSummary::from_json(
            json!({"joint_limits": [{"arm": "a", "joint": 2, "lower_rad": -1.7, "upper_rad": 3.0}]}),
            Path::new("s.json"),
            Path::new("."),
        )
        .unwrap();
        assert_eq!(s.limits[0].name(), "q_A2");
        assert_eq!(s.limits[0].lower_threshold_rad, None);
        assert!(s.notes.iter().any(|n| n.contains("threshold")));
        assert!(s.limits[0].bands().is_empty());
    }

    #[test]
    fn bands_come_from_thresholds() {
        let s = RunSummary::from_json(
            json!({"joint_limits": [{"arm": "b", "joint": 1, "lower_rad": -0.7, "upper_rad": 3.0,
                    "lower_threshold_rad": -0.5, "upper_threshold_rad": 2.8}]}),
            Path::new("s.json"),
            Path::new("."),
        )
        .unwrap();
        let bands = s.limits[0].bands();
        assert!((bands[0] - 0.2).abs() < 1e-12 && (bands[1] - 0.2).abs() < 1e-12);
        assert!(s.notes.is_empty());
    }

    #[test]
    fn a_bad_entry_names_its_key() {
        let e = RunSummary::from_json(
            json!({"joint_limits": [{"arm": 3, "joint": 1, "lower_rad": 0, "upper_rad": 1}]}),
            Path::new("s.json"),
            Path::new("."),
        )
        .unwrap_err();
        assert!(e.to_string().contains("joint_limits[0].arm"), "{e}");
    }

    #[test]
    fn a_scenario_name_that_is_no_file_is_ignored() {
        let s = RunSummary::from_json(
            json!({"scenario": "case1"}),
            Path::new("s.json"),
            Path::new("."),
        )
        .unwrap();
        assert_eq!(s.scenario_path, None);
    }
}
