//! Typed errors of the tether engine.

use std::fmt;

use crate::integrate::IntegrateError;
use crate::validate::Violation;

/// Why a tether run or set-up failed. Every message says what happened, when/where, and a
/// likely fix.
#[derive(Clone, Debug, PartialEq)]
pub enum TetherError {
    /// The scenario failed validation; the violations name the fields.
    Invalid(Vec<Violation>),
    /// A combination the engine does not support (e.g. interior design nodes in the
    /// continuum formulation).
    Unsupported { what: String, hint: String },
    /// A state or derivative became NaN/inf.
    NonFinite {
        t_s: f64,
        node: usize,
        cause: String,
    },
    /// The strain somewhere exceeded the runaway limit (`max_strain` of the scenario).
    RunawayStrain {
        t_s: f64,
        node: usize,
        strain: f64,
        limit: f64,
        cause: String,
    },
    /// The integrator gave up for another reason.
    Integrator(IntegrateError),
}

impl fmt::Display for TetherError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TetherError::Invalid(v) => {
                write!(f, "invalid tether scenario:")?;
                for x in v {
                    write!(f, " {x};")?;
                }
                Ok(())
            }
            TetherError::Unsupported { what, hint } => write!(f, "unsupported: {what} ({hint})"),
            TetherError::NonFinite { t_s, node, cause } => write!(
                f,
                "the tether state became NaN/infinite near t = {t_s} s at node {node}; \
                 likely cause: {cause}"
            ),
            TetherError::RunawayStrain {
                t_s,
                node,
                strain,
                limit,
                cause,
            } => write!(
                f,
                "runaway strain {strain:e} (limit {limit:e}) at t = {t_s} s, node {node}; \
                 likely cause: {cause}"
            ),
            TetherError::Integrator(e) => write!(f, "integrator: {e}"),
        }
    }
}

impl std::error::Error for TetherError {}

impl From<IntegrateError> for TetherError {
    fn from(e: IntegrateError) -> Self {
        TetherError::Integrator(e)
    }
}
