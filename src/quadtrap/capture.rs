//! P(capture) for the MXER design: a window of tip-vs-payload errors (report C, or the
//! capture-window workbench's export) mapped onto the trap's arrival conditions, integrated
//! over the acceptance map.
//!
//! Mapping (the tip frame of report A 5.1: the tip comes in along the tether, stops, and goes
//! back at a constant acceleration g_tip; in that frame the payload is thrown "up" at the trap):
//! - the error along the tether `e_ax` (positive: the tip stops that much closer to / beyond
//!   the payload, so the payload rises that much further into the trap) shifts the knob's apex
//!   relative to the closed plates: apex = apex_nominal + e_ax; the arrival speed at the closed
//!   plate level becomes `sqrt(2 g_tip (apex_nominal + e_ax))` (no arrival below zero: the knob
//!   never reaches the plates). The closest-approach time is the tip's, so an open-loop trigger
//!   keeps its timing relative to the apex: the axial error is an arrival-speed (and
//!   plate-crossing time) error, not a release-timing error;
//!   Against the capture-window export's frame (x along the tether chord from ballast to
//!   tip, error = tip − payload): the tip accelerates towards the ballast (−x), so in the tip
//!   frame the apparent gravity points along +x and "up" into the trap is −x; e_x > 0 puts
//!   the payload at tip − e_x, i.e. e_x further up than nominal: e_ax = +x, as above;
//! - the error across the tether `e_tr` (in the orbit plane) is an in-plane offset of the boom,
//!   along the trap's x axis (bars 1 and 3 lie across the orbit plane: our orientation choice);
//!   the out-of-plane error is not in a 2-D window and stays at nominal (0);
//! - the trigger's own timing error is drawn independently, N(0, trigger_sigma_s).
//!
//! Trap size: Froude scaling at fixed acceleration (lengths x λ, times and speeds x √λ,
//! masses x λ³, linear stiffness x λ²: the equations of motion are then unchanged in scaled
//! variables) maps the λ-sized trap's acceptance onto the mapped one:
//! `A_λ(e_tr, apex_nominal λ + e_ax, τ) = A_1(e_tr/λ, sqrt(2 g (apex_nominal + e_ax/λ)), τ/√λ)`
//! (the design apex margin scales with the trap). Contact laws with an exponent other than 1
//! do not scale exactly; the table says so.
//!
//! Uncertainty: the Monte Carlo count of window samples captured gives a Wilson interval;
//! samples in unresolved boundary cells of the map give a lower bound (counted as missed) and
//! an upper bound (counted as captured).

use serde::Serialize;

use super::acceptance::{build, AcceptanceMap};
use super::scenario::{Axis, CaptureStudy, QuadTrapScenario, WindowSource};
use super::stats::wilson;
use crate::monitor::Monitor;
use crate::rng::Rng;

/// P(capture) with its bounds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaptureEstimate {
    /// Mean acceptance over the window samples (boundary cells interpolated).
    pub p: f64,
    /// Wilson 95 % interval of the sample count (samples as Bernoulli trials at p).
    pub wilson: (f64, f64),
    /// Boundary cells counted as missed / as captured.
    pub lower: f64,
    pub upper: f64,
    /// Samples whose arrival conditions fell outside the map (counted as missed).
    pub outside_fraction: f64,
    /// Samples that never reach the plates (apex below them).
    pub not_reached_fraction: f64,
    pub samples: usize,
}

/// One row of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepRow {
    pub value: f64,
    pub estimate: CaptureEstimate,
}

/// P(capture) results.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaptureResults {
    pub window_label: String,
    pub map: AcceptanceMap,
    /// Tip acceleration and the nominal apex above the closed plates the mapping used.
    pub g_tip_m_s2: f64,
    pub apex_nominal_m: f64,
    pub trigger_sigma_s: f64,
    /// Window statistics (of the samples used).
    pub sigma_axial_m: f64,
    pub sigma_transverse_m: f64,
    pub nominal: CaptureEstimate,
    /// The comparison window on the same map (label, estimate), if the study names one.
    pub comparison: Option<(String, CaptureEstimate)>,
    pub by_size: Vec<SweepRow>,
    pub by_trigger_sigma: Vec<SweepRow>,
    pub by_window_scale: Vec<SweepRow>,
    /// Smallest size factor / largest window scale in the sweeps reaching 99.7 %, if any
    /// (found by bisection between the sweep rows that bracket it).
    pub size_for_997: Option<f64>,
    pub window_scale_for_997: Option<f64>,
    pub notes: Vec<String>,
}

/// The window's samples (axial, transverse), m.
pub fn window_samples(w: &WindowSource, draws: usize, seed: u64) -> (String, Vec<(f64, f64)>) {
    match w {
        WindowSource::Samples { label, points } => (label.clone(), points.clone()),
        WindowSource::Export {
            file,
            definition,
            variance_scale_pct,
            resolved,
        } => match resolved {
            Some(r) => (
                format!(
                    "{definition} window at {variance_scale_pct} % from {file} ({}, campaign \
                     {}: {} samples, {} failed)",
                    r.scenario_name,
                    r.campaign_hash,
                    r.points.len(),
                    r.failed
                ),
                r.points.clone(),
            ),
            None => (
                format!("{definition} window from {file}: not read (load the scenario file)"),
                Vec::new(),
            ),
        },
        WindowSource::Gaussian {
            label,
            sigma_axial_m,
            sigma_transverse_m,
            centroid_axial_m,
            centroid_transverse_m,
            angle_deg,
        } => {
            let mut rng = Rng::seed(seed);
            let (s, c) = angle_deg.to_radians().sin_cos();
            let pts = (0..draws)
                .map(|_| {
                    let a = sigma_axial_m * rng.normal();
                    let b = sigma_transverse_m * rng.normal();
                    (
                        centroid_axial_m + c * a - s * b,
                        centroid_transverse_m + s * a + c * b,
                    )
                })
                .collect();
            (label.clone(), pts)
        }
    }
}

/// Evaluate P(capture) for samples scaled by `scale`, a trap of size factor `lambda` and a
/// trigger sigma.
#[allow(clippy::too_many_arguments)]
pub fn estimate(
    map: &AcceptanceMap,
    g: f64,
    apex: f64,
    samples: &[(f64, f64)],
    scale: f64,
    lambda: f64,
    trigger_sigma: f64,
    seed: u64,
) -> CaptureEstimate {
    let ev = map.evaluated();
    let mut rng = Rng::seed(seed ^ 0x7217);
    let (mut sum, mut lo, mut hi, mut outside, mut not_reached) = (0.0, 0.0, 0.0, 0usize, 0usize);
    for &(ea, et) in samples {
        let tau = trigger_sigma * rng.normal();
        let (ea, et) = (ea * scale, et * scale);
        let apex_scaled = apex + ea / lambda;
        if apex_scaled <= 0.0 {
            not_reached += 1;
            continue;
        }
        let x: Vec<f64> = map
            .axes
            .iter()
            .map(|a| match a.axis {
                Axis::OffsetX => et / lambda,
                Axis::OffsetY => 0.0,
                Axis::ArrivalSpeed => (2.0 * g * apex_scaled).sqrt(),
                Axis::TriggerTiming => tau / lambda.sqrt(),
            })
            .collect();
        let l = map.lookup_in(&ev, &x);
        if l.outside {
            outside += 1;
            continue;
        }
        sum += l.p;
        if l.mixed {
            hi += 1.0;
        } else {
            lo += l.p;
            hi += l.p;
        }
    }
    let n = samples.len().max(1) as f64;
    let p = sum / n;
    let k = (p * n).round() as usize;
    CaptureEstimate {
        p,
        wilson: wilson(k, samples.len(), 0.95),
        lower: lo / n,
        upper: hi / n,
        outside_fraction: outside as f64 / n,
        not_reached_fraction: not_reached as f64 / n,
        samples: samples.len(),
    }
}

/// Run the P(capture) study.
pub fn run(
    s: &QuadTrapScenario,
    k: &CaptureStudy,
    monitor: &dyn Monitor,
) -> Result<CaptureResults, super::closure::ClosureError> {
    let scaled = crate::monitor::Scaled {
        inner: monitor,
        lo: 0.0,
        span: 0.95,
    };
    let map = build(s, &k.map, &scaled)?;
    let (label, samples) = window_samples(&k.window, k.draws, k.seed);
    let g = s.gravity_m_s2;
    let apex = s.launch.apex_above_plates_m;
    let est = |scale: f64, lambda: f64, sig: f64| {
        estimate(&map, g, apex, &samples, scale, lambda, sig, k.seed)
    };
    let nominal = est(1.0, 1.0, k.trigger_sigma_s);
    let comparison = k.compare_with.as_ref().map(|w| {
        let (l, pts) = window_samples(w, k.draws, k.seed);
        (
            l,
            estimate(&map, g, apex, &pts, 1.0, 1.0, k.trigger_sigma_s, k.seed),
        )
    });
    let by_size: Vec<SweepRow> = k
        .size_factors
        .iter()
        .map(|&l| SweepRow {
            value: l,
            estimate: est(1.0, l, k.trigger_sigma_s),
        })
        .collect();
    let by_trigger_sigma: Vec<SweepRow> = k
        .trigger_sigmas_s
        .iter()
        .map(|&sg| SweepRow {
            value: sg,
            estimate: est(1.0, 1.0, sg),
        })
        .collect();
    let by_window_scale: Vec<SweepRow> = k
        .window_scales
        .iter()
        .map(|&w| SweepRow {
            value: w,
            estimate: est(w, 1.0, k.trigger_sigma_s),
        })
        .collect();
    // 99.7 %: the root of P - 0.997 between bracketing sweep rows (P is monotone in size and
    // window scale over the mapped range, to the map's resolution), by the shared root finder
    // from the row below the target to the row at or above it, to 2^-30 of the rows' spacing;
    // the end returned is the one at or above the target.
    let target = 0.997;
    let bracket = |rows: &[SweepRow], increasing: bool, f: &dyn Fn(f64) -> f64| -> Option<f64> {
        let mut rs: Vec<(f64, f64)> = rows.iter().map(|r| (r.value, r.estimate.p)).collect();
        rs.sort_by(|a, b| a.0.total_cmp(&b.0));
        for w in rs.windows(2) {
            let (a, b) = (w[0], w[1]);
            let ok = |p: f64| p >= target;
            if (increasing && !ok(a.1) && ok(b.1)) || (!increasing && ok(a.1) && !ok(b.1)) {
                let (below, above) = if increasing { (a, b) } else { (b, a) };
                let tol = crate::signal::RootTol::width((b.0 - a.0).abs() * 2f64.powi(-30));
                let r = crate::signal::find_root(
                    |x| Ok::<_, std::convert::Infallible>(f(x) - target),
                    below.0,
                    below.1 - target,
                    above.0,
                    above.1 - target,
                    tol,
                );
                // P is a fraction (finite), the rows bracket the target: a root, always
                return r.ok().map(|r| r.x);
            }
        }
        None
    };
    let size_for_997 = bracket(&by_size, true, &|l| est(1.0, l, k.trigger_sigma_s).p);
    let window_scale_for_997 = bracket(&by_window_scale, false, &|w| {
        est(w, 1.0, k.trigger_sigma_s).p
    });
    let n = samples.len().max(1) as f64;
    let mean_a = samples.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_t = samples.iter().map(|p| p.1).sum::<f64>() / n;
    let sa =
        (samples.iter().map(|p| (p.0 - mean_a).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
    let st =
        (samples.iter().map(|p| (p.1 - mean_t).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
    let (_, e) = s.contact.payload.stiffness_and_exponent();
    let mut notes = vec![format!(
        "arrival speed = sqrt(2 g (apex + e_ax)), g = {g} m/s², apex = {apex} m above the closed plates; \
         transverse error = offset along trap x; out-of-plane offset 0; trigger error N(0, {} s)",
        k.trigger_sigma_s
    )];
    if samples.is_empty() {
        notes.push(
            "the window has no samples: a window export is read by the scenario loader \
             (scenario::load), not by the engine"
                .into(),
        );
    }
    if let WindowSource::Export {
        resolved: Some(r), ..
    } = &k.window
    {
        notes.push(format!(
            "export frame: tip frame at capture, x axial along the tether chord ballast->tip, y \
             transverse in the orbit plane, error = tip - payload: x is e_ax (apex shift), y the \
             in-plane offset; the export's tip acceleration is {:.2} m/s², the map's {g} m/s² \
             (the trap is mapped at the scenario's)",
            r.tip_acceleration_m_s2
        ));
    }
    if (e - 1.0).abs() > 1e-9 {
        notes.push(format!(
            "the payload contact exponent is {e}: Froude scaling of the size sweep is exact only \
             for linear (e = 1) contact, so the size rows are approximate in their impact \
             dynamics (the geometry and timing scale exactly)"
        ));
    }
    Ok(CaptureResults {
        window_label: label,
        map,
        g_tip_m_s2: g,
        apex_nominal_m: apex,
        trigger_sigma_s: k.trigger_sigma_s,
        sigma_axial_m: sa,
        sigma_transverse_m: st,
        nominal,
        comparison,
        by_size,
        by_trigger_sigma,
        by_window_scale,
        size_for_997,
        window_scale_for_997,
        notes,
    })
}
