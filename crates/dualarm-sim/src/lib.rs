//! # dualarm-sim
//!
//! Scenario files and the simulator of the [`dualarm`] controller: a closed TOML schema validated into
//! a typed [`scenario::Scenario`] before the first step, a simulation loop with ideal robots or a
//! model of real low-level controllers ([`sim::Simulation`]), the run's log (CSV) and summary
//! (JSON), and the paper's claims checked on a run ([`sim::claims`]). With the cargo feature
//! `mujoco`, `[robot] model = "mujoco"` runs both arms and the held object as rigid bodies in
//! MuJoCo and measures the internal wrench on the object ([`sim::wrench`], `docs/physics.md`).
//!
//! ```no_run
//! use dualarm_sim::scenario::Scenario;
//! use dualarm_sim::sim::run_summary;
//!
//! let scenario = Scenario::load("scenarios/paper/caseB_ideal.toml".as_ref())?;
//! let summary = run_summary(&scenario)?;
//! println!("{}: max relative error {:.3e} m", summary.scenario, summary.max_relative_position_error_m);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod scenario;
pub mod sim;
