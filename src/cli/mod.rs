//! The command-line adapter: what each workbench adds to `mxer run` (flags applied before
//! and acted on after the run) and the subcommands it owns (`mxer merge`). The trait
//! [`Cli`] is implemented in each workbench's own file here (`cli/<workbench>.rs`); the
//! binary (`src/main.rs`) reaches them through `crate::app`, and names no workbench.

pub mod ahp;
pub mod capture;
pub mod joint;
pub mod quadtrap;
pub mod tether;

use crate::engine::Engine;

/// A failure of a command-line addition (bad flag value, unreadable shard file...), with
/// the exit code it maps to.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct CliError {
    /// What went wrong, where, and how to fix it.
    pub message: String,
    /// True when the user can fix it (exit 2), false for an internal failure (exit 1).
    pub bad_input: bool,
}

impl CliError {
    pub fn bad_input(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            bad_input: true,
        }
    }
    pub fn internal(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            bad_input: false,
        }
    }
}

/// The one exit-code mapping the engines' errors use too (2 for input the user can fix, 1
/// for an internal failure).
impl crate::validate::ExitCode for CliError {
    fn is_bad_input(&self) -> bool {
        self.bad_input
    }
}

/// A workbench's command-line additions. Every method has a default: a workbench with no
/// flags of its own writes `impl Cli for MyBench {}`.
pub trait Cli: Engine {
    /// Extra flags this workbench adds to `mxer run` (e.g. `--csv`, `--shard`). Two
    /// workbenches may declare the same flag id; the help then shows both meanings.
    fn run_args() -> Vec<clap::Arg> {
        Vec::new()
    }
    /// Apply this workbench's `run` flags to the scenario before the run.
    fn before_run(_s: &mut Self::Scenario, _args: &clap::ArgMatches) -> Result<(), CliError> {
        Ok(())
    }
    /// True when a cancelled run of this workbench keeps what it finished (the first Ctrl-C
    /// of a headless run then cancels instead of exiting, and `after_run` writes it).
    fn keeps_partial() -> bool {
        false
    }
    /// Act on this workbench's `run` flags after the run (write a CSV, a shard file...).
    /// Returns lines for stderr (e.g. "wrote 120 rows to x.csv").
    fn after_run(
        _s: &Self::Scenario,
        _r: &Self::Results,
        _args: &clap::ArgMatches,
    ) -> Result<Vec<String>, CliError> {
        Ok(Vec::new())
    }
    /// Extra subcommands (e.g. `merge` for campaign shards).
    fn commands() -> Vec<clap::Command> {
        Vec::new()
    }
    /// Run the extra subcommand `name` (one of [`Cli::commands`]); its output goes to
    /// stdout as returned.
    fn command(_name: &str, _args: &clap::ArgMatches) -> Result<String, CliError> {
        Err(CliError::internal("this workbench has no subcommands"))
    }
}
