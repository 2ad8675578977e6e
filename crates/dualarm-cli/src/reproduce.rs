//! `dualarm reproduce [--out DIR] [--scenarios DIR…]`: runs every scenario file of the folders
//! (default: the shipped ones, the paper's, then those of the stack of tasks), checks the claims
//! written in each file's `[[expect]]` table and writes `DIR/results.md`, `DIR/results.json` and
//! the self-contained `DIR/report.html`.
//!
//! The whole directory is written beside `DIR` and put in its place at the end
//! ([`dualarm_sim::sim::output`]): the results and the report always describe the runs beside
//! them, even after an interrupted rerun.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use dualarm_report::report::ResultRow;
use dualarm_sim::scenario::Scenario;
use dualarm_sim::sim::output::{sync_file, write_file, Kind, Staging};
use dualarm_sim::sim::{evaluate_all, ClaimResult, RunKey, Summary};

use crate::run::{failed_steps_message, output_error, run_into, RunLimits};

#[derive(Args)]
pub struct ReproduceArgs {
    /// Output directory: results.md and one run directory per case (replaced on each call).
    #[arg(long, default_value = "out/reproduce")]
    out: PathBuf,
    /// The folders of scenario files, run in this order (default: the paper's cases, then the
    /// stack of tasks' scenarios).
    #[arg(long, num_args = 1.., default_values = ["scenarios/paper", "scenarios/stack"])]
    scenarios: Vec<PathBuf>,
    #[command(flatten)]
    limits: RunLimits,
}

struct Case {
    scenario: Scenario,
    summary: Summary,
    claims: Vec<ClaimResult>,
}

fn key_of(path: &Path) -> PathBuf {
    path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
}

pub fn reproduce(args: &ReproduceArgs) -> Result<()> {
    let mut files: Vec<PathBuf> = Vec::new();
    for folder in &args.scenarios {
        if !folder.is_dir() {
            bail!(
                "no scenario folder {} (run from the repository's root, or pass --scenarios DIR)",
                folder.display()
            );
        }
        let mut in_folder: Vec<PathBuf> = std::fs::read_dir(folder)
            .with_context(|| format!("cannot list {}", folder.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "toml") && p.is_file())
            .collect();
        if in_folder.is_empty() {
            bail!("no scenario (*.toml) in {}", folder.display());
        }
        in_folder.sort();
        files.extend(in_folder);
    }
    let mut stems: Vec<String> = files
        .iter()
        .filter_map(|f| f.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    stems.sort();
    if let Some(w) = stems.windows(2).find(|w| w[0] == w[1]) {
        bail!(
            "two scenario files are named {}.toml: their run directories would clash",
            w[0]
        );
    }
    let scenarios = files
        .iter()
        .map(|f| Scenario::load_with(f, &args.limits.load_options()))
        .collect::<Result<Vec<Scenario>, _>>()?;
    for note in scenarios.iter().flat_map(|s| &s.notes) {
        eprintln!("note: {note}");
    }
    let staging = Staging::new(&args.out, Kind::Reproduce, true).map_err(output_error)?;
    let out = staging.path();
    let mut cache: HashMap<RunKey, Summary> = HashMap::new();
    let mut runs = Vec::with_capacity(scenarios.len());
    for scenario in scenarios {
        let stem = scenario
            .path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| scenario.name.clone());
        // Each case is itself written beside its directory and renamed into the staged one.
        let outcome = run_into(&scenario, &out.join(&stem), false, &stem)
            .with_context(|| format!("running {}", scenario.path.display()))?;
        let failed_steps = failed_steps_message(&outcome);
        let summary = outcome.summary;
        cache.insert(
            RunKey {
                path: key_of(&scenario.path),
                without_avoidance: false,
            },
            summary.clone(),
        );
        runs.push((scenario, summary, failed_steps));
    }

    let mut lookup = |key: &RunKey| -> Result<Summary, String> {
        let key = RunKey {
            path: key_of(&key.path),
            without_avoidance: key.without_avoidance,
        };
        if let Some(s) = cache.get(&key) {
            return Ok(s.clone());
        }
        let s = key.run().map_err(|e| e.to_string())?;
        cache.insert(key, s.clone());
        Ok(s)
    };
    let allow_failed_steps = args.limits.allow_failed_steps;
    let cases: Vec<Case> = runs
        .into_iter()
        .map(|(scenario, summary, failed_steps)| {
            let mut claims = evaluate_all(&scenario, &summary, &mut lookup);
            if let Some(message) = failed_steps {
                claims.insert(0, failed_steps_claim(message, allow_failed_steps));
            }
            Case {
                scenario,
                summary,
                claims,
            }
        })
        .collect();

    let report = results_markdown(&cases, &args.out, &args.scenarios);
    write_file(&out.join("results.md"), report.as_bytes())?;
    let rows: Vec<ResultRow> = cases
        .iter()
        .flat_map(|c| {
            c.claims
                .iter()
                .map(|r| ResultRow::new(&c.summary.scenario, r))
        })
        .collect();
    write_file(
        &out.join("results.json"),
        serde_json::to_string_pretty(&rows)?.as_bytes(),
    )?;
    // The report comes before the verdict, so that a failing reproduction can be looked at too.
    dualarm_report::report::write_report_as(out, &args.out)
        .with_context(|| format!("writing {}", args.out.join("report.html").display()))?;
    sync_file(&out.join("report.html"))?;
    staging.commit()?;
    let failed: Vec<String> = cases
        .iter()
        .flat_map(|c| {
            c.claims
                .iter()
                .filter(|r| !r.passed)
                .map(move |r| format!("{}: {} ({})", c.summary.scenario, r.id, r.measured))
        })
        .collect();
    let checked = cases
        .iter()
        .flat_map(|c| &c.claims)
        .filter(|r| r.checked)
        .count();
    let plural = |n: usize, word: &str| format!("{n} {word}{}", if n == 1 { "" } else { "s" });
    eprintln!(
        "{}, {} checked, {} failed; wrote {}",
        plural(cases.len(), "case"),
        plural(checked, "claim"),
        failed.len(),
        args.out.join("results.md").display()
    );
    if !failed.is_empty() {
        bail!("claims that do not hold:\n  {}", failed.join("\n  "));
    }
    Ok(())
}

/// A run with failed steps is a failed case, whatever its claims say (unless they are allowed).
fn failed_steps_claim(message: String, allowed: bool) -> ClaimResult {
    ClaimResult {
        id: "no_failed_steps".into(),
        paper: "Every control step computes a command.".into(),
        measured: message,
        expected: "failed_steps = 0".into(),
        passed: allowed,
        checked: true,
    }
}

fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

fn results_markdown(cases: &[Case], out: &Path, folders: &[PathBuf]) -> String {
    let mut s = String::new();
    // The same words for any folder: the claims are the files' own (the paper's in the shipped
    // scenarios, anything in a folder of the user's).
    let _ = writeln!(s, "# Claims of the scenario files, checked on their runs\n");
    let folders: Vec<String> = folders
        .iter()
        .map(|f| format!("`{}`", f.display()))
        .collect();
    let _ = writeln!(
        s,
        "Generated by `dualarm reproduce`: every scenario file of {} was run ({} case{}); each \
         claim comes from its scenario file's `[[expect]]` table, with the file's words for it \
         (`paper`). Run directories (log.csv, summary.json) are beside this file, under {}.\n",
        folders.join(", "),
        cases.len(),
        if cases.len() == 1 { "" } else { "s" },
        out.display()
    );
    let _ = writeln!(s, "## Claims\n");
    let _ = writeln!(
        s,
        "| case | claim | in words (`paper`) | measured | bound | result |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|");
    for c in cases {
        for r in &c.claims {
            let result = if !r.checked {
                "reported"
            } else if r.passed {
                "pass"
            } else {
                "**FAIL**"
            };
            let _ = writeln!(
                s,
                "| {} | `{}` | {} | {} | {} | {} |",
                cell(&c.summary.scenario),
                r.id,
                cell(&r.paper),
                cell(&r.measured),
                cell(&r.expected),
                result
            );
        }
    }
    let _ = writeln!(s, "\n## Figures per case\n");
    let _ = writeln!(
        s,
        "| case | robot | hierarchy | activation | priority | max rel. pos. error (m) | max rel. ori. error (rad) | max path error (m) | final path error (m) | max accel. jump (rad/s²) | joint margins (rad) |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
    for c in cases {
        let m = &c.summary;
        let margins: Vec<String> = m
            .joint_limits
            .iter()
            .map(|j| {
                format!(
                    "q_{}{}: {:.4}{}",
                    j.arm.to_uppercase(),
                    j.joint,
                    j.min_margin_rad,
                    if j.violated { " (crossed)" } else { "" }
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {:.3e} | {} |",
            cell(&m.scenario),
            m.robot,
            m.hierarchy,
            m.activation,
            m.priority,
            m.max_relative_position_error_m,
            m.max_relative_orientation_error_rad,
            m.max_path_error_m,
            m.final_path_error_m,
            m.max_joint_acceleration_jump_rad_s2,
            margins.join(", ")
        );
    }
    let _ = writeln!(s, "\n## Scenarios\n");
    for c in cases {
        let _ = writeln!(
            s,
            "- **{}** (`{}`): {}",
            c.summary.scenario,
            c.scenario.path.display(),
            cell(c.scenario.description.trim())
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A regression: `reproduce` did not mark a case whose steps failed.
    #[test]
    fn a_case_with_failed_steps_fails() {
        let claim = failed_steps_claim("3 of 11 steps failed".into(), false);
        assert!(claim.checked && !claim.passed);
        assert_eq!(claim.id, "no_failed_steps");
        assert!(failed_steps_claim(String::new(), true).passed);
    }
}
