//! Ensemble lanes for capture campaigns (issue 17 item 2): a group of samples flies its
//! orbit up to the search window in lockstep on [`LanesRk4`] (one sample per SIMD lane),
//! then each sample continues alone on the window's generic path from its own state,
//! exactly as [`fly`] continues after its solo fused orbit. Every lane performs the solo
//! fused operations, so each flight is the same bits as [`fly`]'s, whatever the group size,
//! the thread count or the sharding (`tests/capture.rs`).
//!
//! The lanes share n, dt, the force and the switch time to the window (one plan); each has
//! its own parameters (the dispersed [`SampleParams`]) and start state ([`start_state`]).
//! A sample whose start state fails keeps its error and leaves the group; a plan outside
//! the fused path flies its samples one by one with [`fly`]. Campaigns use ensembles up to
//! [`MAX_ENSEMBLE_NODES`] nodes, where they were measured to pay ([`default_lanes`]).

use std::ops::ControlFlow;

use super::flight::{
    fly, fly_window, fused, start_state, switch_time, tether_scenario, Flight, FlightError,
    FlightKernel, FlightPlan, SampleParams,
};
use crate::integrate::KernelPath;
use crate::monitor::Monitor;
use crate::simd::{self, Isa};
use crate::tether::{
    EnvironmentForce, FastRk4, LanesRk4, Staggered, TetherModel, TetherParams, TetherScenario,
};

/// Samples per ensemble on this CPU: two registers' worth of doubles on the dispatched
/// instruction set (SSE2 and NEON: 4, AVX2: 8; AVX-512: 16 would be more working set than
/// L2 holds at n = 100, so 8).
pub fn lane_width() -> usize {
    match simd::detected() {
        Isa::Avx2 | Isa::Avx512 => 8,
        _ => 4,
    }
}

/// The largest node count at which a campaign flies in ensembles by default. Measured
/// (`MXER_BENCH_LANES_NODES=13,25,50,100 cargo bench --bench capture`, AVX2, 8 lanes, CPU
/// per sample, one run at load 5): 2.18x at n = 13, 1.57x at 25, 0.92x at 50, 0.94x at 100.
/// The solo kernel's node loops fill the vector registers once n is a few dozen, and the
/// lanes' W-fold working set then costs more than they save.
pub const MAX_ENSEMBLE_NODES: usize = 32;

/// Samples per ensemble for a campaign of `nodes` nodes: [`lane_width`] up to
/// [`MAX_ENSEMBLE_NODES`], else 1 (each sample alone on the fused path).
pub fn default_lanes(nodes: usize) -> usize {
    if nodes <= MAX_ENSEMBLE_NODES {
        lane_width()
    } else {
        1
    }
}

impl FlightKernel {
    /// The paths a campaign's flights take in groups of `lanes`: a fused orbit becomes
    /// the ensemble path.
    pub fn in_ensembles(self, lanes: usize) -> Self {
        if self.orbit == KernelPath::Fused && lanes > 1 {
            FlightKernel {
                orbit: KernelPath::Ensemble,
                lanes,
                ..self
            }
        } else {
            self
        }
    }
}

/// One sample ready for the lanes.
struct Lane {
    ts: TetherScenario,
    model: Staggered<EnvironmentForce>,
    fast: FastRk4,
    y: Vec<f64>,
}

/// Fly samples `ps` of `plan` in ensembles of up to `lanes` (index order), each result
/// the same bits as [`fly`]`(plan, p, monitor)`.
pub fn fly_ensemble(
    plan: &FlightPlan,
    ps: &[SampleParams],
    lanes: usize,
    monitor: &dyn Monitor,
) -> Vec<Result<Flight, FlightError>> {
    let solo = || ps.iter().map(|p| fly(plan, p, monitor)).collect();
    if lanes <= 1 || plan.formulation != TetherModel::ContinuumStaggered {
        return solo();
    }
    let Some(t_switch) = switch_time(plan) else {
        return solo();
    };
    let mut out: Vec<Option<Result<Flight, FlightError>>> = Vec::with_capacity(ps.len());
    let mut ready: Vec<(usize, Lane)> = Vec::new();
    for (k, p) in ps.iter().enumerate() {
        let ts = tether_scenario(plan, p);
        let model = Staggered::new(&TetherParams::from_scenario(&ts), ts.environment.force());
        match fused(plan, &model) {
            Err(_) => out.push(Some(fly(plan, p, monitor))),
            Ok(fast) => match start_state(plan, &ts, &model) {
                Err(e) => out.push(Some(Err(e))),
                Ok(y) => {
                    out.push(None);
                    ready.push((k, Lane { ts, model, fast, y }));
                }
            },
        }
    }
    for chunk in ready.chunks_mut(lanes) {
        for (k, r) in fly_group(plan, chunk, t_switch, monitor) {
            out[k] = Some(r);
        }
    }
    out.into_iter()
        .map(|r| r.unwrap_or(Err(FlightError::Cancelled)))
        .collect()
}

/// One group: the lanes to `t_switch`, then each sample on through its window.
fn fly_group(
    plan: &FlightPlan,
    group: &mut [(usize, Lane)],
    t_switch: f64,
    monitor: &dyn Monitor,
) -> Vec<(usize, Result<Flight, FlightError>)> {
    let orbit = match group.len() {
        1 => run_lanes::<1>(plan, group, t_switch, monitor),
        2 => run_lanes::<2>(plan, group, t_switch, monitor),
        3 | 4 => run_lanes::<4>(plan, group, t_switch, monitor),
        _ => run_lanes::<8>(plan, group, t_switch, monitor),
    };
    group
        .iter_mut()
        .zip(orbit)
        .map(|((k, lane), r)| {
            let res = r.and_then(|(steps, t)| {
                let y = std::mem::take(&mut lane.y);
                let model = lane.model.clone();
                fly_window(plan, &lane.ts, model, y, steps, t, monitor)
            });
            (*k, res)
        })
        .collect()
}

/// The orbits of `group` (at most W) on `LanesRk4::<W>`, as [`fly`]'s solo fused orbit
/// (its cancel poll every 512 steps, its errors): per lane, the steps and time reached.
fn run_lanes<const W: usize>(
    plan: &FlightPlan,
    group: &mut [(usize, Lane)],
    t_switch: f64,
    monitor: &dyn Monitor,
) -> Vec<Result<(u64, f64), FlightError>> {
    let solo: Vec<FastRk4> = group.iter().map(|(_, l)| l.fast.clone()).collect();
    let mut lanes = match LanesRk4::<W>::new(&solo) {
        Ok(l) => l,
        Err(e) => unreachable!("one plan's samples share an ensemble: {e}"),
    };
    let mut ys: Vec<&mut [f64]> = group.iter_mut().map(|(_, l)| l.y.as_mut_slice()).collect();
    let mut polls = 0u64;
    let mut cancelled = false;
    let res = lanes.integrate(&plan.integrator, &mut ys, t_switch, &mut || {
        polls += 1;
        if polls.is_multiple_of(512) && monitor.is_cancelled() {
            cancelled = true;
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    });
    res.into_iter()
        .map(|r| {
            if cancelled {
                return Err(FlightError::Cancelled);
            }
            let (st, t) = r.map_err(FlightError::of)?;
            Ok((st.steps, t))
        })
        .collect()
}
