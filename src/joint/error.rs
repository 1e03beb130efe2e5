//! Typed errors of the joint engine: what went wrong, where (a field path, a pose, a leg)
//! and how to fix it. The CLI maps them to exit codes with [`ExitCode`].

use super::kinematics::{FkFailure, Unreachable};
use crate::validate::{hint_note, ExitCode};

/// Why a joint pose or study failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum JointError {
    /// A value of the scenario is unusable: its field path, what is wrong, how to fix it.
    #[error("`{path}` {reason}{}", hint_note(.hint))]
    Invalid {
        path: String,
        reason: String,
        hint: String,
    },
    /// The user asked to stop; whatever was finished is kept by the caller.
    #[error("cancelled")]
    Cancelled,
    /// A pose out of reach (which leg, by how much).
    #[error(transparent)]
    Unreachable(#[from] Unreachable),
    /// Actuator angles that assemble no distal plate (forward kinematics).
    #[error(transparent)]
    Assembly(#[from] FkFailure),
}

impl ExitCode for JointError {
    /// The user can fix it by changing the scenario (exit code 2); else an internal
    /// failure (exit code 1). An unreachable pose is a result, not bad input, when a study
    /// meets it; a scenario that asks for one is refused by validation as `Invalid`.
    fn is_bad_input(&self) -> bool {
        matches!(self, JointError::Invalid { .. })
    }
}
