//! `dualarm`: the command-line tool of the dualarm library.
//!
//! Parse, validate into the library's typed objects, run; errors are printed on stderr with their
//! cause chain and exit with status 1 (usage errors: 2, from clap).

mod check;
mod kinematics;
mod model;
mod plot;
mod reproduce;
mod run;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "dualarm",
    version,
    about = "Cooperative control of robot arms holding one object"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Forward kinematics and Jacobian of one arm, as JSON on stdout.
    Kinematics(kinematics::KinematicsArgs),
    /// Relative pose and relative Jacobian (eq. 2-4) of two arms, as JSON on stdout.
    Relative(kinematics::RelativeArgs),
    /// What a model file loads into: its joints base to tool (name, kind, range, speed limit),
    /// the tool at q = 0 and a bound on the reach.
    Model(model::ModelArgs),
    /// Run a scenario file: writes DIR/log.csv and DIR/summary.json (the directory is replaced
    /// as a whole, at the end).
    Run(run::RunArgs),
    /// Load and validate a scenario file as `run` would (models, initial poses, the controller),
    /// write nothing, and print what it would run: arms, stack, joint limits, hard bounds, claims.
    Check(check::CheckArgs),
    /// Run every shipped scenario (scenarios/paper, then scenarios/stack): DIR/results.md (each
    /// claim checked), results.json and the self-contained report.html.
    Reproduce(reproduce::ReproduceArgs),
    /// Figures of a run (SVG and PNG) from DIR/log.csv and DIR/summary.json; or, with --report,
    /// the self-contained report.html of a reproduce directory.
    // The two forms, the same in --help and in the message of a missing argument (clap's own
    // usage showed `[RUN_DIR]` in the one and `<RUN_DIR>` in the other).
    #[command(override_usage = plot::USAGE)]
    Plot(plot::PlotArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Kinematics(args) => kinematics::run_kinematics(&args),
        Command::Relative(args) => kinematics::run_relative(&args),
        Command::Model(args) => model::run_model(&args),
        Command::Run(args) => run::run(&args),
        Command::Check(args) => check::check(&args),
        Command::Reproduce(args) => reproduce::reproduce(&args),
        Command::Plot(args) => plot::run_plot(&args),
    };
    if let Err(error) = result {
        eprintln!("error: {error}");
        // A cause whose text the lines above already hold (our errors name their sources in
        // their own message) is not printed again.
        let mut said = error.to_string();
        for cause in error.chain().skip(1) {
            let text = cause.to_string();
            if !said.contains(&text) {
                eprintln!("  caused by: {text}");
                said.push('\n');
                said.push_str(&text);
            }
        }
        std::process::exit(1);
    }
}
