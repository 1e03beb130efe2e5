//! The tether workbench's results model and run orchestration: a plain run's summary and
//! decimated series, or a validation case (its base run streamed for the charts, then its
//! checks), with the beating study of cases 5b/5c. [`run_scenario`] is the one flow that
//! the CLI, the TUI and the recorder all call.

use serde::Serialize;

use super::{self as tether, CaseReport, RunSummary, Sample, TetherScenario};
use crate::monitor::Monitor;

/// One row of the decimated diagnostics time series (charts, `--csv`, recordings).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeriesRow {
    pub t_s: f64,
    pub stretched_length_m: f64,
    pub mean_strain: f64,
    pub max_strain: f64,
    pub transverse_mid_m: f64,
    pub transverse_quarter_m: f64,
    /// E(t) − E(0), J.
    pub energy_change_j: f64,
    /// |H(t) − H(0)| / |H(0)| (total angular momentum about the origin).
    pub angular_momentum_drift_rel: f64,
    pub cm_radius_m: f64,
    /// CM position in the orbital plane (x, y), m.
    pub cm_x_m: f64,
    pub cm_y_m: f64,
}

impl SeriesRow {
    pub fn from_sample(s: &Sample, first: &Sample) -> SeriesRow {
        let d = &s.diagnostics;
        let h0 = first.diagnostics.angular_momentum_kg_m2_s;
        let h = d.angular_momentum_kg_m2_s;
        let n0 = (h0[0] * h0[0] + h0[1] * h0[1] + h0[2] * h0[2]).sqrt();
        let dh = ((h[0] - h0[0]).powi(2) + (h[1] - h0[1]).powi(2) + (h[2] - h0[2]).powi(2)).sqrt();
        let c = d.cm_position_m;
        SeriesRow {
            t_s: s.t_s,
            stretched_length_m: d.stretched_length_m,
            mean_strain: d.mean_strain,
            max_strain: d.max_strain,
            transverse_mid_m: d.transverse_mid_m,
            transverse_quarter_m: d.transverse_quarter_m,
            energy_change_j: d.energy_j - first.diagnostics.energy_j,
            angular_momentum_drift_rel: if n0 > 0.0 { dh / n0 } else { dh },
            cm_radius_m: (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt(),
            cm_x_m: c[0],
            cm_y_m: c[1],
        }
    }
}

/// A tether run: a plain run's summary, or a validation case's report, plus the series.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TetherResults {
    pub name: String,
    pub cfl: tether::CflEstimate,
    /// Present for a plain run (no `case` in the scenario).
    pub summary: Option<RunSummary>,
    /// Present for a validation case.
    pub case: Option<CaseReport>,
    /// Cases 5b/5c: is the "beating" physical or numerical? (refinement and formulations)
    pub beating: Option<tether::BeatingVerdict>,
    /// In orbit: the Table 3 figures (printed mu and the tables' mu) and the rigid-tether
    /// rendezvous they imply, against the scenario's elastic tip (`tether::orbit_setup`).
    pub orbit_setup: Option<tether::OrbitSetup>,
    /// The engine's error, when the run stopped (NaN, runaway strain, ...).
    pub error: Option<String>,
    /// Decimated diagnostics of the plain run (for a case: of its base run).
    pub series: Vec<SeriesRow>,
    /// The last sample (tether shape, tension profile).
    #[serde(skip)]
    pub last: Option<Sample>,
}

/// A plain run of `s`, ignoring its `case` (adapters call [`run_scenario`]). Every sample
/// goes to `on_sample` as it is produced (the TUI's live view, the recorder).
pub fn run_tether(
    s: &TetherScenario,
    monitor: &dyn Monitor,
    on_sample: &mut dyn FnMut(&Sample),
) -> TetherResults {
    let cfl = tether::cfl_estimate(s);
    let mut out = TetherResults {
        name: s.name.clone(),
        cfl,
        summary: None,
        case: None,
        beating: None,
        orbit_setup: None,
        error: None,
        series: Vec::new(),
        last: None,
    };
    match tether::orbit_setup(s) {
        Some(Ok(o)) => out.orbit_setup = Some(o),
        Some(Err(e)) => {
            out.error = Some(format!("orbit set-up: {e}"));
            return out;
        }
        None => {}
    }
    let mut first: Option<Sample> = None;
    let mut series = Vec::new();
    let mut last = None;
    let r = tether::run(&base_run(s), monitor, &mut |smp: &Sample| {
        let f = first.get_or_insert_with(|| smp.clone());
        series.push(SeriesRow::from_sample(smp, f));
        on_sample(smp);
        last = Some(smp.clone());
    });
    match r {
        Ok(sum) => out.summary = Some(sum),
        Err(e) => out.error = Some(e.to_string()),
    }
    out.series = series;
    out.last = last;
    out
}

/// The plain run behind a validation case: the same scenario without `case` (what the
/// charts, the CSV and the recordings of a case show).
pub fn base_run(s: &TetherScenario) -> TetherScenario {
    let mut b = s.clone();
    b.case = None;
    b
}

/// Run the scenario's validation case into `out`; for cases 5b/5c also the beating study.
pub fn validate_into(s: &TetherScenario, monitor: &dyn Monitor, out: &mut TetherResults) {
    match tether::validate_case(s, monitor) {
        Ok(c) => out.case = Some(c),
        Err(e) => out.error = Some(e.to_string()),
    }
    if matches!(
        s.case,
        Some(tether::ValidationCase::Case5b | tether::ValidationCase::Case5c)
    ) && !monitor.is_cancelled()
    {
        match tether::beating_study(s, monitor) {
            Ok(b) => out.beating = Some(b),
            Err(e) => out.error = Some(format!("beating study: {e}")),
        }
    }
}

/// The one flow for every adapter: a plain scenario is run; a validation case first runs
/// its base run (streamed to `on_sample`, filling the series the charts, the CSV and the
/// recording show), then its checks (and for 5b/5c the beating study). A case's `summary`
/// stays `None`: its verdict is the case report.
pub fn run_scenario(
    s: &TetherScenario,
    monitor: &dyn Monitor,
    on_sample: &mut dyn FnMut(&Sample),
) -> TetherResults {
    let mut r = run_tether(s, monitor, on_sample);
    if s.case.is_some() {
        r.summary = None;
        if !monitor.is_cancelled() && r.error.is_none() {
            validate_into(s, monitor, &mut r);
        }
    }
    r
}
