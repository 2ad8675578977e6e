//! # dualarm-report
//!
//! Figures and the report of simulated runs: the figures of one run, as SVG and PNG, from the run's
//! `log.csv` and `summary.json` ([`plot_run`]), and the self-contained HTML report of a
//! `dualarm reproduce` directory ([`report::write_report`]). The `dualarm plot` command is a thin
//! layer over this crate.
//!
//! Plotting reads what a run left and nothing else: it never runs a simulation, so it can neither
//! slow nor change one.
//!
//! * `error.rs`: [`error::ReportError`], which names the file;
//! * `csv.rs`: the log reader (header-driven; finite values, increasing times, the columns of
//!   every run; errors with file, line and column);
//! * `summary.rs`: what the figures take from `summary.json`;
//! * `figure.rs`: a figure as data, and its rendering with plotters (SVG, PNG);
//! * `figures.rs`, `arms.rs`: the figures of the paper's kinds, built from a run;
//! * `font.rs`: the bundled font, and how text gets into PNGs and SVGs;
//! * `report.rs`: `report.html`.

mod arms;
pub mod csv;
pub mod error;
pub mod figure;
mod figures;
mod font;
pub mod report;
pub mod summary;

use std::path::{Path, PathBuf};

use crate::error::{Context, Result};

use self::csv::RunLog;
use self::figure::Figure;
use self::summary::RunSummary;

/// A run directory, read.
pub struct Run {
    /// Its log.
    pub log: RunLog,
    /// Its summary (empty, with a note, when the directory has none).
    pub summary: RunSummary,
}

impl Run {
    /// Reads `dir/log.csv` (with the columns of every run's log, [`RunLog::check_columns`]) and
    /// `dir/summary.json`.
    pub fn read(dir: &Path) -> Result<Run> {
        if !dir.is_dir() {
            crate::error::bail!("{}: no such run directory", dir.display());
        }
        let log = RunLog::read(&dir.join("log.csv"))?;
        log.check_columns()?;
        let summary = RunSummary::read(dir)?;
        Ok(Run { log, summary })
    }

    /// Every figure that can be drawn for this run, in the paper's order, and notes on what was
    /// left out and why.
    pub fn figures(&self) -> (Vec<Figure>, Vec<String>) {
        let (mut figures, mut notes) = figures::run_figures(&self.log, &self.summary);
        notes.splice(0..0, self.summary.notes.iter().cloned());
        match arms::arms_figure(&self.log, &self.summary) {
            Ok(f) => figures.insert(1.min(figures.len()), f),
            Err(why) => notes.push(format!("fig3_arms not drawn: {why}")),
        }
        (figures, notes)
    }
}

/// Writes every figure of the run in `run_dir` into `out_dir` as `<stem>.svg` and `<stem>.png`;
/// returns the files written and the notes.
pub fn plot_run(run_dir: &Path, out_dir: &Path) -> Result<(Vec<PathBuf>, Vec<String>)> {
    let run = Run::read(run_dir)?;
    let (figures, notes) = run.figures();
    std::fs::create_dir_all(out_dir)
        .with_context(|| format!("cannot create {}", out_dir.display()))?;
    let mut written = Vec::new();
    for fig in &figures {
        let svg_path = out_dir.join(format!("{}.svg", fig.stem));
        std::fs::write(&svg_path, fig.to_svg()?)
            .with_context(|| format!("cannot write {}", svg_path.display()))?;
        let png_path = out_dir.join(format!("{}.png", fig.stem));
        std::fs::write(&png_path, fig.to_png()?)
            .with_context(|| format!("cannot write {}", png_path.display()))?;
        written.push(svg_path);
        written.push(png_path);
    }
    Ok((written, notes))
}
