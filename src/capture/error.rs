//! Typed errors of the capture engine: what went wrong, where (a field path, a file, a time
//! in the flight, a sample) and how to fix it. The CLI maps them to exit codes with
//! [`ExitCode`]; a cancel is [`CaptureError::Cancelled`], told apart by
//! [`CaptureError::is_cancelled`] (never by comparing messages).

use crate::tether::TetherError;
use crate::validate::ExitCode;

/// `\n  hint: ...`, or nothing for an empty hint (the CLI's layout of a hint under its error).
pub(crate) fn hint_suffix(hint: &str) -> String {
    if hint.is_empty() {
        String::new()
    } else {
        format!("\n  hint: {hint}")
    }
}

fn position(p: &Option<(usize, usize)>) -> String {
    p.map_or(String::new(), |(line, col)| format!(":{line}:{col}"))
}

/// Why a capture campaign (or a step of it, or a file it reads) failed.
#[derive(Debug, thiserror::Error)]
pub enum CaptureError {
    /// A value of the scenario is unusable: its field path, what is wrong, how to fix it.
    #[error("`{path}` {reason}{}", hint_suffix(.hint))]
    Invalid {
        path: String,
        reason: String,
        hint: String,
    },
    /// The user asked to stop; whatever was finished is kept by the caller.
    #[error("cancelled")]
    Cancelled,
    /// The tether state stopped being usable in a flight (NaN or infinite, runaway strain,
    /// the integrator gave up) at `t_s`, in `part` (a node, a body, the whole state).
    #[error("{cause} (near t = {t_s} s, {part})")]
    Diverged {
        t_s: f64,
        part: String,
        cause: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {what} ({source}){}", hint_suffix(.hint))]
    Io {
        path: String,
        /// What was being done, e.g. "cannot read the window export".
        what: String,
        source: std::io::Error,
        hint: String,
    },
    /// A file (shard result, window export) holds something other than it should:
    /// `file:line:col` where known, what is wrong, how to fix it.
    #[error("{file}{}: {reason}{}", position(.at), hint_suffix(.hint))]
    File {
        file: String,
        at: Option<(usize, usize)>,
        reason: String,
        hint: String,
    },
    /// Shard results that do not make one campaign.
    #[error("{reason}{}", hint_suffix(.hint))]
    Merge { reason: String, hint: String },
    /// The campaign's inputs could not be written as JSON, so they have no campaign hash
    /// (shards of such a scenario could not be told apart from another's).
    #[error(
        "cannot hash the campaign's inputs ({0}); a scenario that does not serialise has no \
         campaign hash to tie its shards together"
    )]
    Hash(#[from] crate::campaign::HashError),
    /// No start spin phase puts the nominal tip at its lowest point at the capture time.
    #[error(
        "no start spin phase puts the nominal tip at its lowest point at t_c = {t_capture_s:.1} \
         s (scanned {scanned} phases); check the spin rate and the orbit"
    )]
    NoStartPhase { t_capture_s: f64, scanned: usize },
    /// The orbit or the rigid tether of the set-up (the tether engine's error).
    #[error(transparent)]
    Tether(#[from] TetherError),
    /// A step of the study failed (`step` names it: "nominal run", "sample 7", ...).
    #[error("{step}: {source}")]
    Step {
        step: String,
        #[source]
        source: Box<CaptureError>,
    },
    /// A campaign sample failed; `reason` is the failure kept in the campaign (text, as
    /// shard files carry it).
    #[error("sample {index}: {reason}")]
    Sample { index: usize, reason: String },
    /// A flight on the tether engine failed other than by a cancel or a divergence (its
    /// start state, the integrator, a search that never reached its window).
    #[error(transparent)]
    Flight(super::flight::FlightError),
    /// The capture-event kinematics of the nominal run.
    #[error(transparent)]
    Kinematics(#[from] super::kinematics::KinematicsError),
    /// The start spin phase could not be searched (the root finder's reason).
    #[error("start spin phase: {0}")]
    StartPhase(#[from] crate::signal::RootError),
}

impl CaptureError {
    /// `source` as the failure of `step` ("nominal run", "sample 3", ...).
    pub fn in_step(step: impl Into<String>, source: CaptureError) -> Self {
        CaptureError::Step {
            step: step.into(),
            source: Box::new(source),
        }
    }

    /// The run was cancelled (here or in a step below).
    pub fn is_cancelled(&self) -> bool {
        match self {
            CaptureError::Cancelled => true,
            CaptureError::Step { source, .. } => source.is_cancelled(),
            _ => false,
        }
    }

    /// What is wrong, without the hint (for a loader that shows the hint on its own line).
    pub fn problem(&self) -> String {
        match self {
            CaptureError::Invalid { path, reason, .. } => format!("`{path}` {reason}"),
            CaptureError::Io {
                path, what, source, ..
            } => format!("{path}: {what} ({source})"),
            CaptureError::File {
                file, at, reason, ..
            } => format!("{file}{}: {reason}", position(at)),
            CaptureError::Merge { reason, .. } => reason.clone(),
            other => other.to_string(),
        }
    }

    /// How to fix it, when the error knows ("" otherwise).
    pub fn hint(&self) -> &str {
        match self {
            CaptureError::Invalid { hint, .. }
            | CaptureError::Io { hint, .. }
            | CaptureError::File { hint, .. }
            | CaptureError::Merge { hint, .. } => hint,
            CaptureError::Step { source, .. } => source.hint(),
            _ => "",
        }
    }
}

impl ExitCode for CaptureError {
    /// The user can fix it by changing the scenario, a file or a flag (exit code 2); else
    /// an internal failure (exit code 1).
    fn is_bad_input(&self) -> bool {
        match self {
            CaptureError::Invalid { .. }
            | CaptureError::Io { .. }
            | CaptureError::File { .. }
            | CaptureError::Merge { .. }
            | CaptureError::NoStartPhase { .. } => true,
            CaptureError::Tether(e) => matches!(e, TetherError::Invalid(_)),
            CaptureError::Step { source, .. } => source.is_bad_input(),
            _ => false,
        }
    }
}

/// A flight's failure: a cancel stays a cancel, a divergence keeps its time and part.
impl From<super::flight::FlightError> for CaptureError {
    fn from(e: super::flight::FlightError) -> Self {
        use super::flight::FlightError;
        match e {
            FlightError::Cancelled => CaptureError::Cancelled,
            FlightError::Diverged { t_s, part, cause } => {
                CaptureError::Diverged { t_s, part, cause }
            }
            e => CaptureError::Flight(e),
        }
    }
}

impl crate::campaign::SampleError for CaptureError {
    fn is_cancelled(&self) -> bool {
        CaptureError::is_cancelled(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cancel_is_seen_through_the_steps_and_is_not_bad_input() {
        let e = CaptureError::in_step("nominal run", CaptureError::Cancelled);
        assert!(e.is_cancelled());
        assert_eq!(e.to_string(), "nominal run: cancelled");
        assert_eq!(e.exit_code(), 1);
        assert!(
            !CaptureError::Flight(super::super::flight::FlightError::NotReached { what: "x" })
                .is_cancelled()
        );
    }

    #[test]
    fn hints_are_fields_and_shown_on_their_own_line() {
        let e = CaptureError::File {
            file: "a.ron".into(),
            at: Some((3, 7)),
            reason: "not a capture shard file".into(),
            hint: "pass shard files".into(),
        };
        assert_eq!(e.problem(), "a.ron:3:7: not a capture shard file");
        assert_eq!(e.hint(), "pass shard files");
        assert_eq!(
            e.to_string(),
            "a.ron:3:7: not a capture shard file\n  hint: pass shard files"
        );
        assert_eq!(e.exit_code(), 2);
    }
}
