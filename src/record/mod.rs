//! The recorder adapter: one flow for every workbench ([`run_recorded`], behind `mxer record`
//! and the TUI's record toggle), the adapter trait [`Record`] that each workbench implements
//! in its own file here (`record/<workbench>.rs`), and the rerun file itself (`rrd.rs`).
//!
//! The rerun parts are behind the `rerun` cargo feature (on by default). Without it this
//! module still compiles: [`Record`] is then implemented for every engine and a requested
//! recording fails with a message that says how to get one.

use std::path::Path;

use crate::engine::Engine;
use crate::monitor::Monitor;

#[cfg(feature = "rerun")]
mod ahp;
#[cfg(feature = "rerun")]
mod capture;
#[cfg(feature = "rerun")]
pub mod joint;
#[cfg(feature = "rerun")]
pub mod layout;
#[cfg(feature = "rerun")]
pub mod quadtrap;
#[cfg(feature = "rerun")]
mod rrd;
#[cfg(feature = "rerun")]
mod tether;

#[cfg(feature = "rerun")]
pub use rrd::*;

/// A workbench's recorder: opens a recording of a run of `s` at `out` (written to a
/// temporary file, renamed when complete). It is fed the live messages while the run goes
/// and the results at the end. Implemented in `record/<workbench>.rs`.
#[cfg(feature = "rerun")]
pub trait Record: Engine {
    fn recording(s: &Self::Scenario, out: &Path) -> Result<Box<dyn Recording<Self>>, RecordError>;
}

/// Without the `rerun` feature no workbench records (see the module docs).
#[cfg(not(feature = "rerun"))]
pub trait Record: Engine {}
#[cfg(not(feature = "rerun"))]
impl<T: Engine> Record for T {}

/// An open recording of one run of engine `W`.
#[cfg(feature = "rerun")]
pub trait Recording<W: Engine>: Send {
    /// A live message of the run (log it now, so a cut-short run still leaves a file).
    fn live(&mut self, msg: &W::Live);
    /// The run's results: log what remains, flush, and move the file into place.
    fn finish(self: Box<Self>, r: &W::Results) -> Result<RecordSummary, RecordError>;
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
pub fn run_recorded<W: Record>(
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
