//! The integration tests of the `dualarm` binary, in one test binary: each module runs the
//! command line as a user would (exit codes, messages, outputs); `architecture` checks that every
//! path the docs name exists and `stands_alone` that no file points outside the repository;
//! `report_browser` opens the report in headless Chromium.

mod architecture;
mod check_cli;
mod interrupted_runs;
mod kinematics_cli;
mod models_doc;
mod plot_cli;
mod report_browser;
mod run_cli;
mod stands_alone;
