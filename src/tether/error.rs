//! Typed errors of the tether engine.

use crate::integrate::IntegrateError;
use crate::validate::Violation;

fn join_violations(v: &[Violation]) -> String {
    v.iter().map(|x| format!(" {x};")).collect()
}

/// Why a tether run or set-up failed. Every message says what happened, when/where, and a
/// likely fix.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TetherError {
    /// The scenario failed validation; the violations name the fields.
    #[error("invalid tether scenario:{}", join_violations(.0))]
    Invalid(Vec<Violation>),
    /// A combination the engine does not support (e.g. interior design nodes in the
    /// continuum formulation).
    #[error("unsupported: {what} ({hint})")]
    Unsupported { what: String, hint: String },
    /// The monitor cancelled a study before it had what its result needs (a run that is
    /// cancelled returns its summary instead, with `cancelled: true`).
    #[error("{what} cancelled ({hint})")]
    Cancelled { what: String, hint: String },
    /// A state or derivative became NaN/inf.
    #[error(
        "the tether state became NaN/infinite near t = {t_s} s at node {node}; likely \
         cause: {cause}"
    )]
    NonFinite {
        t_s: f64,
        node: usize,
        cause: String,
    },
    /// The strain somewhere exceeded the runaway limit (`max_strain` of the scenario).
    #[error(
        "runaway strain {strain:e} (limit {limit:e}) at t = {t_s} s, node {node}; likely \
         cause: {cause}"
    )]
    RunawayStrain {
        t_s: f64,
        node: usize,
        strain: f64,
        limit: f64,
        cause: String,
    },
    /// The integrator gave up for another reason (kept as the error's source).
    #[error("integrator: {0}")]
    Integrator(#[from] IntegrateError),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_integrator_error_is_the_source() {
        let e = TetherError::from(IntegrateError::NonFinite { t: 12.5 });
        let src = std::error::Error::source(&e).expect("a source");
        assert!(src.to_string().contains("t = 12.5 s"), "{src}");
        assert!(e.to_string().starts_with("integrator: state or derivative"));
    }
}
