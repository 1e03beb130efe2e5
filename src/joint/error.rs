//! Typed errors of the joint engine: what went wrong, where (a field path, a pose, a leg)
//! and how to fix it. The CLI maps them to exit codes with [`JointError::exit_code`].

use super::kinematics::{FkFailure, Unreachable};

fn hint_suffix(hint: &str) -> String {
    if hint.is_empty() {
        String::new()
    } else {
        format!(" (hint: {hint})")
    }
}

/// Why a joint pose or study failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum JointError {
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
    /// A pose out of reach (which leg, by how much).
    #[error(transparent)]
    Unreachable(#[from] Unreachable),
    /// Actuator angles that assemble no distal plate (forward kinematics).
    #[error(transparent)]
    Assembly(#[from] FkFailure),
}

impl JointError {
    /// The user can fix it by changing the scenario (exit code 2); else an internal
    /// failure (exit code 1). An unreachable pose is a result, not bad input, when a study
    /// meets it; a scenario that asks for one is refused by validation as `Invalid`.
    pub fn is_bad_input(&self) -> bool {
        matches!(self, JointError::Invalid { .. })
    }

    /// The CLI's exit code: 2 for bad input, 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        if self.is_bad_input() {
            2
        } else {
            1
        }
    }
}
