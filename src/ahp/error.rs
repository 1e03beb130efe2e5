//! Typed errors of the AHP engine: what went wrong, where (a field path, a CCM code) and how
//! to fix it. The CLI maps them to exit codes with [`ExitCode`].

use super::genealogy::CodeError;
use crate::validate::{hint_note, ExitCode};

/// Why an AHP study (or a part of it) failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AhpError {
    /// A value of the scenario is unusable: its field path, what is wrong, how to fix it.
    #[error("`{path}` {reason}{}", hint_note(.hint))]
    Invalid {
        path: String,
        reason: String,
        hint: String,
    },
    /// A CCM code (at field `path`) that section E's grammar cannot read.
    #[error("`{path}`: {source}")]
    Code {
        path: String,
        #[source]
        source: CodeError,
    },
    /// The user asked to stop; whatever was finished is kept by the caller.
    #[error("cancelled")]
    Cancelled,
}

impl ExitCode for AhpError {
    /// The user can fix it by changing the scenario (exit code 2); else an internal
    /// failure (exit code 1).
    fn is_bad_input(&self) -> bool {
        matches!(self, AhpError::Invalid { .. } | AhpError::Code { .. })
    }
}
