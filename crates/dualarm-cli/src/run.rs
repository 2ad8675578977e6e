//! `dualarm run SCENARIO --out DIR`: one scenario, with `DIR/log.csv` and `DIR/summary.json`.

use std::fs::File;
use std::io::{BufWriter, IsTerminal};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;
use dualarm_sim::scenario::ranges::DEFAULT_MAX_STEPS;
use dualarm_sim::scenario::{LoadOptions, Scenario};
use dualarm_sim::sim::{CsvLog, FailedStep, Simulation, Summary};
use indicatif::{ProgressBar, ProgressStyle};

use crate::output::{write_file, Kind, Staging, LOG_FILE, SUMMARY_FILE};

#[derive(Args)]
pub struct RunArgs {
    /// The scenario file (TOML, see docs/scenarios.md).
    scenario: PathBuf,
    /// Output directory for log.csv and summary.json (created if missing; replaced as a whole).
    #[arg(long)]
    out: PathBuf,
    /// Overwrite a directory that holds another run.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    limits: RunLimits,
}

/// What a run may cost and still count as a success.
#[derive(Args, Clone, Copy, Debug)]
pub struct RunLimits {
    /// Refuse scenarios of more control periods than this (duration_s / period_s).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_STEPS)]
    pub max_steps: usize,
    /// Succeed even if some control steps failed (the controller's outcome was not Ok and the
    /// command was zero); they are counted in summary.json either way.
    #[arg(long)]
    pub allow_failed_steps: bool,
}

impl RunLimits {
    /// The scenario loader's options.
    pub fn load_options(&self) -> LoadOptions {
        LoadOptions {
            max_steps: self.max_steps,
        }
    }
}

/// A progress bar on stderr when it is a terminal, hidden otherwise.
pub fn progress_bar(total: u64, label: &str) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} steps, {eta} left")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(label.to_string());
    bar
}

/// What one run produced.
pub struct RunOutcome {
    /// Its summary (every number finite).
    pub summary: Summary,
    /// The first failed step, if any failed.
    pub first_failed: Option<FailedStep>,
}

impl RunOutcome {
    /// `None` when every step succeeded, else what to say about the failed ones.
    pub fn failed_steps_message(&self) -> Option<String> {
        let f = self.first_failed?;
        Some(format!(
            "{} of {} steps failed (the controller returned no command; the first, step {} at \
             t = {} s, with outcome {:?})",
            self.summary.failed_steps, self.summary.steps, f.index, f.time_s, f.outcome
        ))
    }
}

/// Runs `scenario`, writing `log.csv` and `summary.json` into the fresh directory `dir` (each
/// flushed to disk). A summary with a number that is not finite is an error naming it, and no
/// `summary.json` is written.
pub fn run_into(scenario: &Scenario, dir: &Path, bar: &ProgressBar) -> Result<RunOutcome> {
    let mut sim = Simulation::new(scenario)?;
    bar.set_length(sim.total_steps() as u64);
    let log_path = dir.join(LOG_FILE);
    let file =
        File::create(&log_path).with_context(|| format!("cannot create {}", log_path.display()))?;
    let mut log = CsvLog::new(BufWriter::with_capacity(1 << 20, file), scenario)
        .with_context(|| format!("cannot write {}", log_path.display()))?;
    let summary = sim.run(Some(&mut log), &mut |done, _| bar.set_position(done as u64))?;
    let file = log
        .into_inner()
        .into_inner()
        .map_err(|e| e.into_error())
        .and_then(|f| f.sync_all().map(|_| f))
        .with_context(|| format!("cannot write {}", log_path.display()))?;
    drop(file);
    if let Some((key, value)) = summary.first_non_finite() {
        bail!(
            "scenario {}: the run's {key} is {value}, not a finite number; no summary is written",
            scenario.name
        );
    }
    let json = serde_json::to_string_pretty(&summary)?;
    write_file(&dir.join(SUMMARY_FILE), format!("{json}\n").as_bytes())?;
    Ok(RunOutcome {
        first_failed: sim.first_failed_step(),
        summary,
    })
}

pub fn run(args: &RunArgs) -> Result<()> {
    let scenario = Scenario::load_with(&args.scenario, &args.limits.load_options())?;
    let staging = Staging::new(&args.out, Kind::Run, args.force)?;
    let bar = progress_bar(scenario.steps as u64 + 1, &scenario.name);
    let outcome = run_into(&scenario, staging.path(), &bar);
    bar.finish_and_clear();
    let outcome = outcome?;
    staging.commit()?;
    let summary = &outcome.summary;
    eprintln!(
        "{}: {} steps; relative error max {:.3e} m / {:.3e} rad, path error max {:.3e} m (final {:.3e} m); wrote {} and {}",
        summary.scenario,
        summary.steps,
        summary.max_relative_position_error_m,
        summary.max_relative_orientation_error_rad,
        summary.max_path_error_m,
        summary.final_path_error_m,
        args.out.join(LOG_FILE).display(),
        args.out.join(SUMMARY_FILE).display()
    );
    if let Some(warning) = verdict(&outcome, args.limits.allow_failed_steps)? {
        eprintln!("warning: {warning}");
    }
    Ok(())
}

/// A run with failed steps is an error, unless allowed: then it is a warning.
pub fn verdict(outcome: &RunOutcome, allow_failed_steps: bool) -> Result<Option<String>> {
    match outcome.failed_steps_message() {
        None => Ok(None),
        Some(message) if allow_failed_steps => Ok(Some(message)),
        Some(message) => bail!("{message}; pass --allow-failed-steps to accept such a run"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualarm::controller::StepOutcome;
    use dualarm_sim::sim::run_summary;

    fn outcome(failed: usize) -> RunOutcome {
        let model = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/planar3r.toml");
        let text = format!(
            "duration_s = 0.1\nperiod_s = 0.01\n[arms.a]\nmodel = \"{m}\"\n\
             initial_joints = [0.3, 1.2, -0.6]\n[arms.b]\nmodel = \"{m}\"\n\
             base = {{ xyz = [3.0, 0.0, 0.0], rpy = [0.0, 0.0, 3.141592653589793] }}\n\
             initial_joints = [0.4, -1.0, 0.3]\n[relative]\ncomponents = [\"x\", \"y\", \"rz\"]\n\
             [task]\ncomponents = [\"x\", \"y\", \"rz\"]\n",
            m = model.display()
        );
        let scenario = Scenario::parse(&text, Path::new("s.toml")).unwrap();
        let mut summary = run_summary(&scenario).unwrap();
        summary.failed_steps = failed;
        RunOutcome {
            first_failed: (failed > 0).then_some(FailedStep {
                index: 4,
                time_s: 0.04,
                outcome: StepOutcome::NonFiniteInput,
            }),
            summary,
        }
    }

    /// Issue 11, defect 3: a run whose every step failed reported "path error max 0" and exit 0.
    #[test]
    fn a_run_with_failed_steps_is_a_failure_unless_allowed() {
        assert_eq!(verdict(&outcome(0), false).unwrap(), None);
        let e = verdict(&outcome(3), false).unwrap_err().to_string();
        assert!(
            e.contains("3 of 11 steps failed")
                && e.contains("step 4 at t = 0.04 s")
                && e.contains("NonFiniteInput")
                && e.contains("--allow-failed-steps"),
            "{e}"
        );
        let warning = verdict(&outcome(3), true).unwrap().unwrap();
        assert!(warning.contains("3 of 11 steps failed"), "{warning}");
    }
}
