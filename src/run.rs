//! One results model for every workbench: run any scenario, get [`Results`]. The CLI, the
//! TUI and the recorder all go through here, so they show the same numbers. This is glue:
//! it picks the engine entry point and keeps what the adapters display; no physics.

use serde::Serialize;

use crate::ahp::{self, AhpResults};
use crate::monitor::Monitor;
use crate::scenario::Scenario;
pub use crate::tether::{base_run, run_tether, validate_into, SeriesRow, TetherResults};

/// The typed outcome of a scenario run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum Results {
    Ahp(Box<AhpResults>),
    Tether(Box<TetherResults>),
}

/// Run a validated scenario on its engine.
pub fn run(s: &Scenario, monitor: &dyn Monitor) -> Results {
    match s {
        Scenario::Ahp(study) => Results::Ahp(Box::new(ahp::run(study, monitor))),
        Scenario::Tether(t) => Results::Tether(Box::new(crate::tether::run_scenario(
            t,
            monitor,
            &mut |_| {},
        ))),
    }
}

impl Results {
    /// What did not pass: failed validation checks, or an engine error. Empty = all good.
    /// (The AHP audit findings describe the report, not this run, so they are not here.)
    pub fn failed_checks(&self) -> Vec<String> {
        match self {
            Results::Ahp(_) => Vec::new(),
            Results::Tether(t) => {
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
        }
    }
}
