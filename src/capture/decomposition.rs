//! The variance decomposition of a capture window (issue 16 item 2): first-order and
//! total-effect Sobol indices (`sobol`: Saltelli 2010, Jansen 1999) of each definition's
//! axial and transverse error over the inputs' groups (the seven Table 1 parameters, then
//! each error source switched on), with a one-at-a-time table beside them.
//!
//! Design: N rows of A (streams 0..N of the campaign seed) and of B (streams N..2N); each
//! input group g's matrix A_B^(g) takes group g from B and the rest from A; the
//! one-at-a-time runs take group g from A and every other group at its nominal (zero
//! deviation, source draws zero). Scaling 100 %. N (2k + 2) flights for k groups. Rows with
//! a failed flight are left out of every matrix.
//!
//! A residual-ring start's ring phase is not a group: it follows the first group's row.
//!
//! The moment of inertia is drawn but not felt (point-mass end bodies): its total-effect
//! index is exactly zero (f(A_B^(5)) = f(A) bit for bit), a check that needs no sampling.

use serde::{Deserialize, Serialize};

use super::error::CaptureError;
use super::scenario::{CaptureScenario, PARAMETERS};
use super::sobol::{indices, SobolIndices};
use super::sources::{Draws, SourceId};
use super::window::{base_plan, deviations, nominal, outcome_of, payloads, Definition};
use crate::campaign;
use crate::monitor::Monitor;

/// One output's indices and its one-at-a-time shares.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OutputDecomposition {
    pub definition: Definition,
    /// "x (axial)" or "y (transverse)".
    pub axis: String,
    pub sobol: Option<SobolIndices>,
    /// Var(f | only group g varied) / Var(f), per group.
    pub one_at_a_time: Option<Vec<f64>>,
}

/// The decomposition of a campaign's windows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Decomposition {
    /// Input group names (Table 1 parameters, then the sources on).
    pub groups: Vec<String>,
    /// Rows used (complete in every matrix) of the N asked for.
    pub rows: usize,
    pub rows_asked: usize,
    pub outputs: Vec<OutputDecomposition>,
}

/// Which row each group takes its inputs from (`None`: nominal).
type Pick = Vec<Option<usize>>;

fn row_inputs(sc: &CaptureScenario, sources: &[SourceId], pick: &Pick) -> ([f64; 7], Draws) {
    let mut dev = [0.0; 7];
    for (k, p) in pick.iter().take(7).enumerate() {
        if let Some(j) = p {
            dev[k] = deviations(sc, *j, 100.0)[k];
        }
    }
    let mut on = sc.errors.clone();
    // Sources at nominal are switched off for this row (zero draws).
    for (g, id) in sources.iter().enumerate() {
        if pick[7 + g].is_none() {
            match id {
                SourceId::FacilityOrbit => on.facility_orbit = None,
                SourceId::SpinKnowledge => on.spin_knowledge = None,
                SourceId::PayloadDelivery => on.payload_delivery = None,
                SourceId::CaptureTiming => on.capture_timing = None,
                SourceId::RingPhase => {}
            }
        }
    }
    let index_of = |id: SourceId| {
        sources
            .iter()
            .position(|s| *s == id)
            .and_then(|g| pick[7 + g])
            .or(pick[0])
            .unwrap_or(0)
    };
    (dev, on.draw_with(sc.campaign.seed, index_of))
}

/// The decomposition with `rows` rows (module docs).
pub fn decompose(
    sc: &CaptureScenario,
    rows: usize,
    monitor: &dyn Monitor,
) -> Result<Decomposition, CaptureError> {
    let sources = sc.errors.enabled();
    let k = 7 + sources.len();
    let mut groups: Vec<String> = PARAMETERS.iter().map(|s| s.to_string()).collect();
    groups.extend(sources.iter().map(|s| format!("{s:?}")));
    let nom = nominal(sc, monitor)?;
    let mut plan = base_plan(sc)?;
    plan.phase_rad = nom.phase_rad;
    plan.payloads = payloads(sc, &nom.at_capture).to_vec();
    let zero = nom.at_capture.clone();
    let n = rows;
    // Matrix m: 0 = A, 1 = B, 2..2+k = A_B^(g), 2+k..2+2k = one at a time.
    let pick_of = |m: usize, j: usize| -> Pick {
        let (a, b) = (Some(j), Some(n + j));
        (0..k)
            .map(|g| match m {
                0 => a,
                1 => b,
                m if m < 2 + k => {
                    if g == m - 2 {
                        b
                    } else {
                        a
                    }
                }
                m => {
                    if g == m - 2 - k {
                        a
                    } else {
                        None
                    }
                }
            })
            .collect()
    };
    let total = n * (2 + 2 * k);
    let camp = campaign::run(
        campaign::UNSHARDED,
        sc.campaign.seed,
        total,
        0..total,
        monitor,
        &|_| {},
        |i, _| {
            let (m, j) = (i / n, i % n);
            let (dev, draws) = row_inputs(sc, &sources, &pick_of(m, j));
            outcome_of(sc, &plan, &zero, 100.0, dev, &draws, monitor)
        },
    );
    let mut out: Vec<Option<&super::window::SampleOutcome>> = vec![None; total];
    for (i, o) in camp.ok() {
        out[i] = Some(o);
    }
    let good: Vec<usize> = (0..n)
        .filter(|&j| (0..2 + 2 * k).all(|m| out[m * n + j].is_some()))
        .collect();
    let mut outputs = Vec::new();
    for (d, def) in Definition::ALL.iter().enumerate() {
        for axis in 0..2 {
            let val = |m: usize, j: usize| {
                let e = out[m * n + j].map(|o| o.errors[d]).expect("complete row");
                if axis == 0 {
                    e.x_m
                } else {
                    e.y_m
                }
            };
            let col = |m: usize| good.iter().map(|&j| val(m, j)).collect::<Vec<f64>>();
            let (fa, fb) = (col(0), col(1));
            let fab: Vec<Vec<f64>> = (0..k).map(|g| col(2 + g)).collect();
            let sobol = indices(&fa, &fb, &fab);
            let oat = sobol.as_ref().map(|s| {
                (0..k)
                    .map(|g| {
                        let y = col(2 + k + g);
                        let m = y.iter().sum::<f64>() / y.len() as f64;
                        y.iter().map(|v| (v - m).powi(2)).sum::<f64>()
                            / (y.len() as f64 - 1.0)
                            / s.variance
                    })
                    .collect()
            });
            outputs.push(OutputDecomposition {
                definition: *def,
                axis: if axis == 0 {
                    "x (axial)".into()
                } else {
                    "y (transverse)".into()
                },
                sobol,
                one_at_a_time: oat,
            });
        }
    }
    Ok(Decomposition {
        groups,
        rows: good.len(),
        rows_asked: n,
        outputs,
    })
}
