//! The AHP trade study on the seam (glue only: the engine is `ahp::run`).

use super::{AhpResults, AhpStudy};
use crate::engine::Engine;
use crate::monitor::Monitor;

/// The AHP trade-study workbench (report section A 2-3).
pub struct AhpBench;

impl Engine for AhpBench {
    const TITLE: &'static str = "AHP trade study";
    const SECTION: &'static str = "A 2-3";
    const SUMMARY: &'static str = "AHP trade study of capture concepts";
    type Scenario = AhpStudy;
    type Results = AhpResults;
    /// The study streams nothing: its results arrive at once.
    type Live = std::convert::Infallible;

    fn name(s: &AhpStudy) -> &str {
        &s.name
    }
    fn description(s: &AhpStudy) -> &str {
        &s.description
    }
    fn run(
        s: &AhpStudy,
        monitor: &dyn Monitor,
        _live: &mut dyn FnMut(&std::convert::Infallible),
    ) -> AhpResults {
        super::run(s, monitor)
    }
    /// The audit findings describe the report, not this run, so they are not failures.
    fn failed_checks(_r: &AhpResults) -> Vec<String> {
        Vec::new()
    }
    fn cancelled(r: &AhpResults) -> bool {
        !r.sensitivity.monte_carlo.complete
    }
}
