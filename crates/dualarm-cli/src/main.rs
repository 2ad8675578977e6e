//! `dualarm`: the command-line tool of the dualarm library.
//!
//! Parse, validate into the library's typed objects, run; errors are printed on stderr with their
//! cause chain and exit with status 1 (usage errors: 2, from clap).

mod kinematics;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "dualarm",
    version,
    about = "Cooperative control of two robot arms holding one object"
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
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Kinematics(args) => kinematics::run_kinematics(&args),
        Command::Relative(args) => kinematics::run_relative(&args),
    };
    if let Err(error) = result {
        eprintln!("error: {error}");
        for cause in error.chain().skip(1) {
            eprintln!("  caused by: {cause}");
        }
        std::process::exit(1);
    }
}
