//! The work budget of a capture campaign (issue 18 item 6): estimated up front in work
//! units (integrator steps × tether nodes, summed over the flights), not by a timed trial,
//! so the rule does not move with the machine's load.
//!
//! - A fixed-step flight (RK4, RK6, ABM4) has `ceil((t_c + half window) / dt_s)` steps: one
//!   over [`MAX_UNITS_PER_FLIGHT`] is refused before the run ([`check_flight`]).
//! - An adaptive flight (RKF45, RK78, BDF) cannot be counted up front: it stops with a clear
//!   message once it has taken [`max_adaptive_steps`] steps (`flight.rs`); the nominal run
//!   comes first, so a campaign whose tolerances are out of reach stops there.
//! - A campaign over [`CONFIRM_UNITS`] goes on only when confirmed (`mxer run
//!   --long-run`), or split with `--shard` ([`Estimate`]).
//!
//! The time shown beside an estimate comes from [`CORE_SECONDS_PER_UNIT`], the one place the
//! speed work updates from `benches/capture.rs`.

use super::window::timing;
use super::{CaptureError, CaptureScenario};

/// Seconds of one core per work unit (one node advanced one step). SOURCE: the scenario's
/// own figure for the report's resolution, about 11 h of one core per 100,000 samples at
/// n = 100, dt = 0.1 s over 11,402 s (`scenario::MAX_SAMPLES`): 0.40 s / (114,020 steps ×
/// 100 nodes) = 3.5e-8 s. Update it from `benches/capture.rs`.
pub const CORE_SECONDS_PER_UNIT: f64 = 3.5e-8;

/// Most work units in one flight: 1e10 (about 6 min of one core; the report's resolution is
/// 1.1e7 per flight).
pub const MAX_UNITS_PER_FLIGHT: f64 = 1e10;

/// A campaign (or shard) estimated above this many units goes on only when confirmed:
/// 1e11, about an hour of one core (the report's 750-sample campaign is 8.6e9).
pub const CONFIRM_UNITS: f64 = 1e11;

/// Flights besides the samples, per campaign: the start-phase scan (24 coarse flights) and
/// refinement (about `phase_iterations` + 6), the tip-path survey (12) and the phase
/// portraits (3); the convergence study adds 7 per sample (its validation hint's figure).
fn extra_flights(sc: &CaptureScenario) -> f64 {
    let conv = sc.convergence.as_ref().map_or(0, |k| 7 * k.samples);
    (24 + sc.search.phase_iterations + 6 + 12 + 3 + conv) as f64
}

/// The up-front estimate of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Estimate {
    /// Steps of one flight (fixed step; `None` for an adaptive method).
    pub steps_per_flight: Option<f64>,
    /// Work units of the run (fixed step), or of its flights at the adaptive step cap.
    pub units: f64,
    /// Flights of the run (its samples and the extra flights).
    pub flights: f64,
}

impl Estimate {
    /// Seconds of one core.
    pub fn core_seconds(&self) -> f64 {
        self.units * CORE_SECONDS_PER_UNIT
    }
    /// "2.4e12 work units (steps × nodes × flights), about 23 h of one core".
    pub fn text(&self) -> String {
        let h = self.core_seconds() / 3600.0;
        let time = if h >= 1.0 {
            format!("about {h:.1} h of one core")
        } else {
            format!("about {:.0} min of one core", h * 60.0)
        };
        format!(
            "{:.1e} work units (steps × nodes × flights, {:.0} flights), {time}",
            self.units, self.flights
        )
    }
}

/// The estimate of running `samples` of the campaign's samples with `sc`'s model.
pub fn estimate(sc: &CaptureScenario, samples: usize) -> Result<Estimate, CaptureError> {
    let (tc, w) = timing(sc)?;
    let m = &sc.model.integrator;
    let nodes = sc.model.nodes as f64;
    let flights = samples as f64 + extra_flights(sc);
    let steps = (!m.method.is_adaptive()).then(|| ((tc + w) / m.dt_s).ceil());
    let per_flight = steps.unwrap_or(max_adaptive_steps(sc) as f64) * nodes;
    Ok(Estimate {
        steps_per_flight: steps,
        units: per_flight * flights,
        flights,
    })
}

/// Refuse a fixed-step flight over [`MAX_UNITS_PER_FLIGHT`] (with the estimate in the
/// message), before the run.
pub fn check_flight(sc: &CaptureScenario) -> Result<(), CaptureError> {
    let e = estimate(sc, 0)?;
    if let Some(steps) = e.steps_per_flight {
        let units = steps * sc.model.nodes as f64;
        if units > MAX_UNITS_PER_FLIGHT {
            return Err(CaptureError::Invalid {
                path: "model.integrator.dt_s".into(),
                reason: format!(
                    "is {:e} s: one flight is {steps:.1e} steps × {} nodes = {units:.1e} work \
                     units (limit {MAX_UNITS_PER_FLIGHT:.0e}, about {:.0} h of one core per \
                     flight)",
                    sc.model.integrator.dt_s,
                    sc.model.nodes,
                    units * CORE_SECONDS_PER_UNIT / 3600.0
                ),
                hint: "raise dt_s (the report ran 0.1 s at 100 nodes) or use fewer nodes".into(),
            });
        }
    }
    Ok(())
}

/// The step cap of one adaptive flight: [`ADAPTIVE_MAX_STEPS`], or fewer so that it stays
/// within [`MAX_UNITS_PER_FLIGHT`].
pub fn max_adaptive_steps(sc: &CaptureScenario) -> u64 {
    adaptive_step_cap(sc.model.nodes)
}

/// Most steps of one adaptive flight: 200,000, 1.75 times the report's fixed-step grid
/// (114,020 steps of 0.1 s at n = 100); an explicit method at a stable step needs fewer
/// than that grid, so a flight that needs more is chasing a tolerance out of reach (RKF45 at
/// rtol 1e-13 with dt_min 1e-15 on the quick campaign, issue 18 item 6: about 500,000 steps
/// per flight, 5 min for the start-phase scan alone; now stopped at t = 4548 s in 1.2 s). Every flight of the start-phase scan counts, so a run is
/// bounded by (flights × this cap × nodes) work units, which [`estimate`] counts.
pub const ADAPTIVE_MAX_STEPS: u64 = 200_000;

/// [`max_adaptive_steps`] for `nodes` nodes.
pub fn adaptive_step_cap(nodes: usize) -> u64 {
    let by_units = (MAX_UNITS_PER_FLIGHT / nodes.max(1) as f64) as u64;
    ADAPTIVE_MAX_STEPS.min(by_units)
}
