//! `dualarm run SCENARIO --out DIR`: one scenario, with `DIR/log.csv` and `DIR/summary.json`.

use std::io::IsTerminal;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail, Result};
use clap::Args;
use dualarm_sim::scenario::ranges::DEFAULT_MAX_STEPS;
use dualarm_sim::scenario::{LoadOptions, Scenario};
use dualarm_sim::sim::output::{LOG_FILE, SUMMARY_FILE};
use dualarm_sim::sim::{run_into_dir, OutputError, RunOutcome, SimError};
use indicatif::{ProgressBar, ProgressStyle};

#[derive(Args)]
pub struct RunArgs {
    /// The scenario file (TOML, see docs/scenarios.md).
    scenario: PathBuf,
    /// Output directory for log.csv and summary.json (created if missing; replaced as a whole).
    #[arg(long)]
    out: PathBuf,
    /// Overwrite a directory that holds another run (its log, summary and figures; never
    /// other files).
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    limits: RunLimits,
}

/// The longest scenario a command accepts (`run`, `reproduce`, `check`).
#[derive(Args, Clone, Copy, Debug)]
pub struct StepLimit {
    /// Refuse scenarios of more control periods than this (duration_s / period_s).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_STEPS)]
    pub max_steps: usize,
}

impl StepLimit {
    /// The scenario loader's options.
    pub fn load_options(&self) -> LoadOptions {
        LoadOptions {
            max_steps: self.max_steps,
        }
    }
}

/// What a run may cost and still count as a success.
#[derive(Args, Clone, Copy, Debug)]
pub struct RunLimits {
    #[command(flatten)]
    pub steps: StepLimit,
    /// Succeed even if some control steps failed (the controller's outcome was not Ok and the
    /// command was zero); they are counted in summary.json either way.
    #[arg(long)]
    pub allow_failed_steps: bool,
}

impl RunLimits {
    /// The scenario loader's options.
    pub fn load_options(&self) -> LoadOptions {
        self.steps.load_options()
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

/// The CLI's wording of an output error: the library's message (which names the path) and how to
/// get past it with this command's flags.
pub fn output_error(error: OutputError) -> anyhow::Error {
    let hint = match &error {
        OutputError::NoName { .. } => ": e.g. --out out/run",
        OutputError::HoldsARun { .. } => "; choose another --out for reproduce",
        OutputError::HoldsForeignFiles { .. } => {
            ": move them out of it, or choose another --out (an absent or empty directory)"
        }
        OutputError::HoldsAnotherRun { .. } => {
            "; choose another --out or pass --force to overwrite it"
        }
        // The path and the cause (a chain printed by main) say all there is.
        OutputError::NotADirectory { .. } | OutputError::Io { .. } => {
            return anyhow::Error::new(error)
        }
    };
    anyhow!("{error}{hint}")
}

/// Runs `scenario` into the directory `target` with a progress bar labelled `label`: the library's
/// [`run_into_dir`] (written beside `target` and put in its place when complete, each file flushed
/// to disk; a summary with a number that is not finite is an error and nothing is written).
pub fn run_into(
    scenario: &Scenario,
    target: &Path,
    force: bool,
    label: &str,
) -> Result<RunOutcome> {
    let bar = progress_bar(scenario.steps as u64 + 1, label);
    let outcome = run_into_dir(scenario, target, force, &mut |done, total| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        ControlFlow::Continue(())
    });
    bar.finish_and_clear();
    outcome.map_err(|e| match e {
        SimError::Output(e) => output_error(e),
        other => other.into(),
    })
}

/// `None` when every step of the run succeeded, else what to say about the failed ones.
pub fn failed_steps_message(outcome: &RunOutcome) -> Option<String> {
    let f = outcome.first_failed?;
    Some(format!(
        "{} of {} steps failed (the controller returned no command; the first, step {} at \
         t = {} s, with outcome {:?})",
        outcome.summary.failed_steps, outcome.summary.steps, f.index, f.time_s, f.outcome
    ))
}

pub fn run(args: &RunArgs) -> Result<()> {
    let scenario = Scenario::load_with(&args.scenario, &args.limits.load_options())?;
    for note in &scenario.notes {
        eprintln!("note: {note}");
    }
    let outcome = run_into(&scenario, &args.out, args.force, &scenario.name)?;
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
    match failed_steps_message(outcome) {
        None => Ok(None),
        Some(message) if allow_failed_steps => Ok(Some(message)),
        Some(message) => bail!("{message}; pass --allow-failed-steps to accept such a run"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dualarm::controller::StepOutcome;
    use dualarm_sim::sim::{run_summary, FailedStep};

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

    /// A regression: a run whose every step failed reported "path error max 0" and exit 0.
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
