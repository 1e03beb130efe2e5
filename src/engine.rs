//! The engine seam: what every workbench's engine provides, and nothing an adapter adds.
//!
//! An engine is a type implementing [`Engine`]: its typed scenario, results and live-message
//! types, its run, its failed checks, whether a run was cancelled, and a hook that reads the
//! side files a scenario names. It knows nothing of the terminal, the recorder, the command
//! line or the table: those are adapter traits ([`crate::report::Table`],
//! [`crate::record::Record`], [`crate::cli::Cli`], `crate::tui::tab::TabFor`), each implemented
//! in its adapter's own file. The engine-level list of engines is [`crate::catalogue`]; the
//! composition of engines with their adapters is `crate::app`.

use std::fmt::Debug;
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::monitor::Monitor;
use crate::validate::Validate;

/// A side file a scenario names could not be read or does not hold what the field says
/// (e.g. a quad-trap study's window export). The loader turns it into a located error.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {problem}")]
pub struct ResolveError {
    /// The field path naming the file, e.g. `capture.window.file`.
    pub field: String,
    /// What went wrong (the file and the cause).
    pub problem: String,
    /// How to fix it.
    pub hint: String,
    /// What the field must name.
    pub expected: String,
}

/// One engine: typed scenario in, typed results out, live messages while it runs.
///
/// `run` must be pure (no terminal, no files), honour `monitor` (progress, cancel: return
/// promptly with partial results, [`Engine::cancelled`] then says so) and be deterministic.
pub trait Engine: Sized + 'static {
    /// Tab title and `mxer list` label, e.g. "Tether".
    const TITLE: &'static str;
    /// The report section the workbench implements, e.g. "B".
    const SECTION: &'static str;
    /// One line for the README's workbench table and `mxer --help`.
    const SUMMARY: &'static str;

    /// The scenario file's content after its first word (`Tether(...)`).
    type Scenario: Clone
        + Debug
        + PartialEq
        + Serialize
        + DeserializeOwned
        + Validate
        + Send
        + Sync
        + 'static;
    /// What a run produces (table, JSON, TUI, recording all read it).
    type Results: Clone + Debug + PartialEq + Serialize + Send + 'static;
    /// What a run streams while it goes (a tether sample, a finished campaign sample...);
    /// `std::convert::Infallible` for an engine that streams nothing.
    type Live: Send + 'static;

    fn name(s: &Self::Scenario) -> &str;
    fn description(s: &Self::Scenario) -> &str;

    /// Read the side files the scenario names, relative to `dir` (the scenario file's
    /// folder), into the scenario, so that `run` stays pure. Called by the loader after the
    /// file has parsed and validated; most engines name no side file.
    fn resolve(_s: &mut Self::Scenario, _dir: &Path) -> Result<(), ResolveError> {
        Ok(())
    }

    /// Run the scenario; every live message goes to `live` as it is produced.
    fn run(
        s: &Self::Scenario,
        monitor: &dyn Monitor,
        live: &mut dyn FnMut(&Self::Live),
    ) -> Self::Results;

    /// What did not pass (failed gating checks, engine errors). Empty = all good; the CLI
    /// exits 1 otherwise.
    fn failed_checks(r: &Self::Results) -> Vec<String>;

    /// The run was cancelled and the results are partial.
    fn cancelled(r: &Self::Results) -> bool;
}
