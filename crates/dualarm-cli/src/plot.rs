//! `dualarm plot RUN_DIR [--out FIGDIR]` and `dualarm plot --report OUT_DIR`: arguments, over
//! the `dualarm-report` crate.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use dualarm_report::{plot_run, report};
use dualarm_sim::sim::output::FIGURES_DIR;

/// `dualarm plot`'s two forms, as its help and its usage errors show them.
pub const USAGE: &str =
    "dualarm plot [--out <FIGDIR>] <RUN_DIR>\n       dualarm plot --report <OUT_DIR>";

#[derive(Args)]
pub struct PlotArgs {
    /// A run directory, as `dualarm run --out DIR` writes it (log.csv, summary.json).
    #[arg(required_unless_present = "report", conflicts_with = "report")]
    run_dir: Option<PathBuf>,
    /// Where the figures go; default RUN_DIR/figures.
    #[arg(long, value_name = "FIGDIR")]
    out: Option<PathBuf>,
    /// Instead of one run: write OUT_DIR/report.html from a `dualarm reproduce --out OUT_DIR`
    /// directory (results, and every case's figures inline).
    #[arg(long, value_name = "OUT_DIR", conflicts_with = "out")]
    report: Option<PathBuf>,
}

/// `dualarm plot`.
pub fn run_plot(args: &PlotArgs) -> Result<()> {
    if let Some(dir) = &args.report {
        report::write_report(dir)?;
        eprintln!("wrote {}", dir.join("report.html").display());
        return Ok(());
    }
    let Some(run_dir) = &args.run_dir else {
        anyhow::bail!("give a run directory, or --report OUT_DIR");
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| run_dir.join(FIGURES_DIR));
    let (written, notes) = plot_run(run_dir, &out)?;
    for note in &notes {
        eprintln!("note: {note}");
    }
    eprintln!(
        "wrote {} figures ({} files) to {}",
        written.len() / 2,
        written.len(),
        out.display()
    );
    Ok(())
}
