//! The quad-trap engine on the seam (glue only: the engine is [`super::run`]).

use super::{QuadTrapResults, QuadTrapScenario, ShotFrame};
use crate::engine::{Engine, ResolveError};
use crate::monitor::Monitor;

/// The quad-trap workbench (report section A 4-5): the prototype capture mechanism, its lab
/// test series, the design checks and P(capture).
pub struct QuadTrapBench;

impl Engine for QuadTrapBench {
    const TITLE: &'static str = "Quad trap";
    const SECTION: &'static str = "A 4-5";
    const SUMMARY: &'static str = "quad-trap capture mechanism (multibody with compliant \
        contact, lab series QT1-QT4 with capture-rate intervals, design checks, P(capture))";
    type Scenario = QuadTrapScenario;
    type Results = QuadTrapResults;
    /// Frames (every 10 ms of simulated time) of the shot being shown: the single shot, or a
    /// series' example shot.
    type Live = ShotFrame;

    fn name(s: &QuadTrapScenario) -> &str {
        &s.name
    }
    fn description(s: &QuadTrapScenario) -> &str {
        &s.description
    }
    /// A capture study's window export(s), read relative to the scenario's folder.
    fn resolve(s: &mut QuadTrapScenario, dir: &std::path::Path) -> Result<(), ResolveError> {
        super::scenario::resolve_window_export(s, dir).map_err(|e| {
            let v = e.to_violation("a window export file holding the named window");
            ResolveError {
                field: v.path,
                problem: v.problem,
                hint: v.hint,
                expected: v.expected,
            }
        })
    }
    fn run(
        s: &QuadTrapScenario,
        monitor: &dyn Monitor,
        live: &mut dyn FnMut(&ShotFrame),
    ) -> QuadTrapResults {
        super::run(s, monitor, live)
    }
    /// The gating checks that failed (the model's closure against the pendulum where the
    /// formula is exact), and a single shot the integrator could not finish. The report's
    /// claims are checked, not gating; a series' unfinished shots are listed in its table and
    /// do not fail the series.
    fn failed_checks(r: &QuadTrapResults) -> Vec<String> {
        let mut v = r.checks.failed();
        if let Some(f) = r.shot.as_ref().and_then(|s| s.failure.as_ref()) {
            v.push(format!(
                "shot unfinished at t = {:.4} s: {}",
                f.t_s, f.cause
            ));
        }
        v
    }
    fn cancelled(r: &QuadTrapResults) -> bool {
        r.cancelled
    }
}
