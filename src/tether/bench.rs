//! The tether engine on the seam (glue only: the engine is [`super::run_scenario`]).

use super::{Sample, TetherResults, TetherScenario};
use crate::engine::Engine;
use crate::monitor::Monitor;

/// The tether-propagation workbench (report section B).
pub struct TetherBench;

impl Engine for TetherBench {
    const TITLE: &'static str = "Tether";
    const SECTION: &'static str = "B";
    const SUMMARY: &'static str = "tether propagation (continuum and bead-spring tethers, \
        RK4/RK6/RKF45/RK78/ABM4/BDF, validation matrix)";
    type Scenario = TetherScenario;
    type Results = TetherResults;
    /// Every sample of the (base) run, as it is produced.
    type Live = Sample;

    fn name(s: &TetherScenario) -> &str {
        &s.name
    }
    fn description(s: &TetherScenario) -> &str {
        &s.description
    }
    fn run(
        s: &TetherScenario,
        monitor: &dyn Monitor,
        live: &mut dyn FnMut(&Sample),
    ) -> TetherResults {
        super::run_scenario(s, monitor, live)
    }
    /// The engine's error, then the names of the failed gating checks of a case.
    fn failed_checks(t: &TetherResults) -> Vec<String> {
        let mut v: Vec<String> = t.error.iter().cloned().collect();
        if let Some(c) = &t.case {
            v.extend(
                c.checks
                    .iter()
                    .filter(|k| !k.passed)
                    .map(|k| k.name.clone()),
            );
        }
        v
    }
    fn cancelled(t: &TetherResults) -> bool {
        t.summary.as_ref().is_some_and(|s| s.cancelled)
    }
}
