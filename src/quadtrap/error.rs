//! Typed errors of the quad-trap engine: what went wrong, where (a field path, a varied
//! case, a time in a shot) and how to fix it. The CLI maps them to exit codes with
//! [`ExitCode`].

use crate::validate::{hint_note, ExitCode, Violation};

fn join_violations(v: &[Violation]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join("; ")
}

/// Why a quad-trap study (or a step of it, or a file it reads) failed.
#[derive(Debug, thiserror::Error)]
pub enum QuadTrapError {
    /// A value of the scenario (or of a file it names) is unusable: its field path, what is
    /// wrong, how to fix it.
    #[error("`{path}` {reason}{}", hint_note(.hint))]
    Invalid {
        path: String,
        reason: String,
        hint: String,
    },
    /// A case the study derives from the scenario (a sensitivity factor) fails validation.
    #[error("{case}: the varied scenario is invalid: {}", join_violations(.violations))]
    InvalidCase {
        case: String,
        violations: Vec<Violation>,
    },
    /// The user asked to stop; whatever was finished is kept by the caller.
    #[error("cancelled")]
    Cancelled,
    /// The empty trap of a derived case (a sensitivity factor) did not close, so the case has
    /// no ideal release.
    #[error("{case}: {source}")]
    Closure {
        case: String,
        #[source]
        source: super::closure::ClosureError,
    },
    /// A shot's state stopped being usable at `t_s` in `part` (the trap frame, a bar, the
    /// payload): NaN or infinite, or the integrator gave up.
    #[error("{cause} (near t = {t_s} s, {part})")]
    Diverged {
        t_s: f64,
        part: String,
        cause: String,
    },
}

impl crate::campaign::SampleError for QuadTrapError {
    fn is_cancelled(&self) -> bool {
        matches!(self, QuadTrapError::Cancelled)
    }
}

impl ExitCode for QuadTrapError {
    /// The user can fix it by changing the scenario or a file it names (exit code 2); else
    /// an internal failure (exit code 1).
    fn is_bad_input(&self) -> bool {
        matches!(
            self,
            QuadTrapError::Invalid { .. } | QuadTrapError::InvalidCase { .. }
        )
    }
}

impl QuadTrapError {
    /// As a scenario [`Violation`] (field path, problem, `expected`, hint) for the loader;
    /// an error that names no field has an empty path.
    pub fn to_violation(&self, expected: &str) -> Violation {
        let (path, problem, hint) = match self {
            QuadTrapError::Invalid { path, reason, hint } => {
                (path.clone(), reason.clone(), hint.clone())
            }
            other => (String::new(), other.to_string(), String::new()),
        };
        Violation {
            path,
            problem,
            expected: expected.into(),
            hint,
        }
    }
}
