//! The engine-side seam: what every workbench provides, so that the CLI, the TUI and the
//! recorder handle any of them without naming it.
//!
//! A workbench is a type implementing [`Workbench`] (its scenario, results and live-message
//! types; its run; its failed checks; its table; its recording; its command-line
//! additions), registered by one line in [`crate::registry`]. The physics stays in the
//! engine's own module tree and knows nothing of this trait; the `impl Workbench` is a short
//! glue block beside the engine (e.g. `tether/bench.rs`) that points at the engine's entry
//! point, the report file (`report/<bench>.rs`) and the recorder file (`record/<bench>.rs`).

use std::fmt::Debug;
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::monitor::Monitor;
use crate::validate::Validate;

/// A failure of a command-line addition (bad flag value, unreadable shard file...), with
/// the exit code it maps to.
#[derive(Clone, Debug, PartialEq)]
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

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// One workbench: typed scenario in, typed results out, live messages while it runs.
///
/// Everything here is called by adapters; `run` must be pure (no terminal, no files), honour
/// `monitor` (progress, cancel: return promptly with partial results, [`Workbench::cancelled`]
/// then says so) and be deterministic.
pub trait Workbench: Sized + 'static {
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
    /// `std::convert::Infallible` for a workbench that streams nothing.
    type Live: Send + 'static;

    fn name(s: &Self::Scenario) -> &str;
    fn description(s: &Self::Scenario) -> &str;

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

    /// The human table of `mxer run --format table` (rounded deliberately, for snapshots).
    fn table(r: &Self::Results) -> String;

    /// Open a recording of a run of `s` at `out` (written to `out.partial`, renamed when
    /// complete). It is fed the live messages while the run goes and the results at the end.
    #[cfg(feature = "rerun")]
    fn recording(
        s: &Self::Scenario,
        out: &Path,
    ) -> Result<Box<dyn Recording<Self>>, crate::record::RecordError>;

    /// Extra flags this workbench adds to `mxer run` (e.g. `--csv`, `--shard`). Two
    /// workbenches may declare the same flag id; the first declaration is shown in `--help`,
    /// so they must agree on its meaning.
    fn run_args() -> Vec<clap::Arg> {
        Vec::new()
    }
    /// Apply this workbench's `run` flags to the scenario before the run.
    fn before_run(_s: &mut Self::Scenario, _args: &clap::ArgMatches) -> Result<(), CliError> {
        Ok(())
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
    /// Run the extra subcommand `name` (one of [`Workbench::commands`]); its output goes to
    /// stdout as returned.
    fn command(_name: &str, _args: &clap::ArgMatches) -> Result<String, CliError> {
        Err(CliError::internal("this workbench has no subcommands"))
    }
}

/// An open recording of one run of workbench `W`.
#[cfg(feature = "rerun")]
pub trait Recording<W: Workbench>: Send {
    /// A live message of the run (log it now, so a cut-short run still leaves a file).
    fn live(&mut self, msg: &W::Live);
    /// The run's results: log what remains, flush, and move the file into place.
    fn finish(
        self: Box<Self>,
        r: &W::Results,
    ) -> Result<crate::record::RecordSummary, crate::record::RecordError>;
}

/// What became of a requested recording.
#[derive(Clone, Debug, PartialEq)]
pub enum RecordOutcome {
    Written {
        path: String,
        /// Entity paths logged.
        entities: usize,
    },
    Failed {
        message: String,
        /// The output path is unusable (a directory, a missing folder): exit 2.
        bad_input: bool,
    },
}

impl std::fmt::Display for RecordOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RecordOutcome::Written { path, .. } => write!(f, "recorded {path}"),
            RecordOutcome::Failed { message, .. } => write!(f, "recording failed: {message}"),
        }
    }
}

/// Run `s` on `W`, recording it to `out` when given: live messages go both to the recording
/// and to `live`. The one flow behind `mxer record` and the TUI's record toggle. When the
/// recording cannot be opened, `strict` refuses to run (`Err`, for the CLI: nothing to
/// show without the file); otherwise the run goes on and the outcome says why there is no
/// file (the TUI).
pub fn run_recorded<W: Workbench>(
    s: &W::Scenario,
    monitor: &dyn Monitor,
    out: Option<&Path>,
    strict: bool,
    live: &mut dyn FnMut(&W::Live),
) -> Result<(W::Results, Option<RecordOutcome>), RecordOutcome> {
    #[cfg(feature = "rerun")]
    {
        let mut rec = None;
        let mut outcome = None;
        if let Some(out) = out {
            match W::recording(s, out) {
                Ok(r) => rec = Some(r),
                Err(e) => {
                    let failed = RecordOutcome::Failed {
                        message: e.to_string(),
                        bad_input: e.bad_input,
                    };
                    if strict {
                        return Err(failed);
                    }
                    outcome = Some(failed);
                }
            }
        }
        let results = W::run(s, monitor, &mut |m: &W::Live| {
            if let Some(r) = rec.as_mut() {
                r.live(m);
            }
            live(m);
        });
        if let Some(r) = rec {
            outcome = Some(match r.finish(&results) {
                Ok(sum) => RecordOutcome::Written {
                    path: sum.path.display().to_string(),
                    entities: sum.entities.len(),
                },
                Err(e) => RecordOutcome::Failed {
                    message: e.to_string(),
                    bad_input: e.bad_input,
                },
            });
        }
        Ok((results, outcome))
    }
    #[cfg(not(feature = "rerun"))]
    {
        let failed = out.map(|_| RecordOutcome::Failed {
            message: "this mxer was built without the `rerun` feature; rebuild with default \
                      features"
                .into(),
            bad_input: true,
        });
        if strict {
            if let Some(f) = failed {
                return Err(f);
            }
        }
        Ok((W::run(s, monitor, live), failed))
    }
}
