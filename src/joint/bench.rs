//! The spatial joint on the seam (glue only: the engine is `joint::run`).

use super::{JointResults, JointScenario};
use crate::engine::Engine;
use crate::monitor::Monitor;

/// The spatial-joint workbench (report section A 4.7).
pub struct JointBench;

impl Engine for JointBench {
    const TITLE: &'static str = "Spatial joint";
    const SECTION: &'static str = "A 4.7";
    const SUMMARY: &'static str = "3-DOF parallel pointing joint (Carpal Wrist): kinematics, workspace, sun tracking, loads, operator tracking";
    type Scenario = JointScenario;
    type Results = JointResults;
    /// Results arrive at once; nothing streams.
    type Live = std::convert::Infallible;

    fn name(s: &JointScenario) -> &str {
        &s.name
    }
    fn description(s: &JointScenario) -> &str {
        &s.description
    }
    fn run(
        s: &JointScenario,
        monitor: &dyn Monitor,
        _live: &mut dyn FnMut(&std::convert::Infallible),
    ) -> JointResults {
        super::run(s, monitor)
    }
    /// Out-of-reach poses and the report's claims are results, not failures; only an
    /// internal inconsistency of the two statics maps fails a run.
    fn failed_checks(r: &JointResults) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(l) = &r.loads {
            if l.reduced_vs_full > 1e-6 {
                out.push(format!(
                    "loads: the reduced and full-chain statics disagree by {:.3e} (relative)",
                    l.reduced_vs_full
                ));
            }
        }
        if let Some(t) = &r.thrust {
            if t.round_trip > 1e-9 {
                out.push(format!(
                    "thrust: the torques → wrench round trip is off by {:.3e} (relative)",
                    t.round_trip
                ));
            }
        }
        out
    }
    fn cancelled(r: &JointResults) -> bool {
        r.cancelled
    }
}
