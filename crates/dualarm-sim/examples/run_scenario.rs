//! Runs one scenario through the library and prints its summary as JSON; with a second argument,
//! writes the CSV log there. The library-level twin of `dualarm run`.
//!
//! `cargo run --release -p dualarm-sim --example run_scenario -- scenarios/paper/caseB_ideal.toml [log.csv]`

use std::io::BufWriter;

use dualarm_sim::scenario::Scenario;
use dualarm_sim::sim::{no_progress, CsvLog, Simulation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .ok_or("usage: run_scenario SCENARIO [LOG.csv]")?;
    let scenario = Scenario::load(path.as_ref())?;
    let mut sim = Simulation::new(&scenario)?;
    let summary = match args.next() {
        Some(log_path) => {
            let file = BufWriter::new(std::fs::File::create(log_path)?);
            let mut log = CsvLog::new(file, &scenario)?;
            sim.run(Some(&mut log), &mut no_progress)?
        }
        None => sim.run::<std::io::Sink>(None, &mut no_progress)?,
    };
    println!("{}", serde_json::to_string_pretty(&summary)?);
    Ok(())
}
