//! `dualarm check SCENARIO`: loads and validates a scenario file as `dualarm run` would (models,
//! initial poses, the controller built), writes nothing, prints the scenario's notes on stderr as
//! `run` does, and on stdout what it would run: the arms and their joints in stacked order, the
//! run, the stack level by level, the joint limits, the hard bounds and the claims.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use dualarm_sim::scenario::Scenario;
use dualarm_sim::sim::Simulation;

use crate::run::StepLimit;

#[derive(Args)]
pub struct CheckArgs {
    /// The scenario file (TOML, see docs/scenarios.md).
    scenario: PathBuf,
    #[command(flatten)]
    limits: StepLimit,
}

pub fn check(args: &CheckArgs) -> Result<()> {
    let scenario = Scenario::load_with(&args.scenario, &args.limits.load_options())?;
    // The notes as `run` prints them (stderr: stdout is the description).
    for note in &scenario.notes {
        eprintln!("note: {note}");
    }
    // The simulation builds the controller (and, with physics, the model), as `run` does first.
    let sim = Simulation::new(&scenario)?;
    print!("{}", sim.describe());
    Ok(())
}
