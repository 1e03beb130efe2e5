//! The axial ring, defined once (issue 16 item 1; README "Capture windows").
//!
//! **Definition.** The ring is the tip's distance from the CM, |r_tip − r_cm|, sampled
//! every T1/20 (T1 = the first longitudinal period of the sample's bar with its end masses,
//! `closed_form::longitudinal_period`: 35.7 s for Table 2 at 113 GPa), band-passed around
//! the first axial mode (an RBJ-cookbook constant-peak band-pass at 1/T1 with Q = 1, run
//! forward and backward, so zero phase and unit gain at 1/T1; at the spin's 226-s
//! half-period, where the gravity gradient stretches the tether twice per spin, its gain is
//! 0.026, at the second mode's ~2/T1 it is 0.31); its amplitude is half the band-passed
//! signal's peak-to-peak over a stated span. The capture checks use the last 600 s of the
//! orbit ([t_c − 600 s, t_c]; the flight runs on to t_c + 226 s, so the backward pass's
//! start-up has decayed, its time constant Q T1 / π = 11 s).
//!
//! Everything that speaks of a ring amplitude (the start checks, the residual-ring start's
//! `amplitude_m`, the README) means this.

use serde::{Deserialize, Serialize};

use super::error::CaptureError;
use super::flight::{fly, FlightPlan, SampleParams, TrackSpec};
use super::scenario::CaptureScenario;
use super::window::{base_plan, nominal, nominal_params};
use crate::monitor::Monitor;

/// Span over which the capture checks read the ring: the last 600 s of the orbit.
pub const RING_SPAN_S: f64 = 600.0;
/// Samples per first-mode period.
pub const SAMPLES_PER_PERIOD: f64 = 20.0;
/// Quality factor of the band-pass.
pub const RING_Q: f64 = 1.0;

/// Zero-phase band-pass of `x` (sampled every `dt_s`) around `period_s` (module docs).
pub fn band_pass(x: &[f64], dt_s: f64, period_s: f64) -> Vec<f64> {
    let w0 = 2.0 * std::f64::consts::PI * dt_s / period_s;
    let alpha = libm::sin(w0) / (2.0 * RING_Q);
    let a0 = 1.0 + alpha;
    let (b0, b2) = (alpha / a0, -alpha / a0);
    let (a1, a2) = (-2.0 * libm::cos(w0) / a0, (1.0 - alpha) / a0);
    let pass = |v: &[f64]| -> Vec<f64> {
        let (mut x1, mut x2, mut y1, mut y2) = (0.0, 0.0, 0.0, 0.0);
        v.iter()
            .map(|&x0| {
                let y0 = b0 * x0 + b2 * x2 - a1 * y1 - a2 * y2;
                x2 = x1;
                x1 = x0;
                y2 = y1;
                y1 = y0;
                y0
            })
            .collect()
    };
    let m = if x.is_empty() {
        0.0
    } else {
        x.iter().sum::<f64>() / x.len() as f64
    };
    let centred: Vec<f64> = x.iter().map(|v| v - m).collect();
    let mut f = pass(&centred);
    f.reverse();
    let mut b = pass(&f);
    b.reverse();
    b
}

/// Half the peak-to-peak of `y` over the samples whose time lies in [from_s, to_s].
pub fn half_peak_to_peak(t: &[f64], y: &[f64], from_s: f64, to_s: f64) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (ti, yi) in t.iter().zip(y) {
        if *ti >= from_s && *ti <= to_s {
            lo = lo.min(*yi);
            hi = hi.max(*yi);
        }
    }
    0.5 * (hi - lo)
}

/// The ring of one flight: the raw signal, its band-passed part, the amplitude.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Ring {
    /// First longitudinal period used, s.
    pub period_s: f64,
    pub t_s: Vec<f64>,
    /// |r_tip − r_cm|, m.
    pub distance_m: Vec<f64>,
    /// Its band-passed part, m.
    pub band_m: Vec<f64>,
    /// The span the amplitude is read over, s.
    pub span_s: [f64; 2],
    /// Half the band-passed peak-to-peak over the span, m.
    pub amplitude_m: f64,
}

/// The first longitudinal period of a sample's tether, s.
pub fn first_period(p: &SampleParams) -> f64 {
    crate::closed_form::longitudinal_period(
        p.mass_per_length_kg_m,
        p.youngs_modulus_pa * p.area_m2,
        p.length_m,
        p.ballast_mass_kg,
        p.capture_mass_kg,
    )
}

/// Fly `plan` (generic path, tip and CM tracked every T1/20 from t = 0 to its end) and
/// measure the ring over [t_capture − [`RING_SPAN_S`], t_capture].
pub fn ring_of(
    plan: &FlightPlan,
    p: &SampleParams,
    monitor: &dyn Monitor,
) -> Result<Ring, CaptureError> {
    let period = first_period(p);
    let dt = period / SAMPLES_PER_PERIOD;
    let end = plan.t_capture_s + plan.half_window_s;
    let mut q = plan.clone();
    q.fast = false;
    q.payloads.clear();
    q.track = Some(TrackSpec {
        from_s: 0.0,
        every_s: dt,
        count: (end / dt).floor() as usize,
    });
    let f = fly(&q, p, monitor)?;
    let t: Vec<f64> = f.track.iter().map(|s| s.t_s).collect();
    let d: Vec<f64> = f
        .track
        .iter()
        .map(|s| {
            (0..3)
                .map(|k| (s.tip_r_m[k] - s.cm_r_m[k]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    let band = band_pass(&d, dt, period);
    let span = [plan.t_capture_s - RING_SPAN_S, plan.t_capture_s];
    Ok(Ring {
        period_s: period,
        amplitude_m: half_peak_to_peak(&t, &band, span[0], span[1]),
        t_s: t,
        distance_m: d,
        band_m: band,
        span_s: span,
    })
}

/// The nominal tip's ring from the scenario's start (its start spin phase solved first,
/// as a campaign does).
pub fn nominal_ring(sc: &CaptureScenario, monitor: &dyn Monitor) -> Result<Ring, CaptureError> {
    let nom = nominal(sc, monitor)?;
    let mut plan = base_plan(sc)?;
    plan.phase_rad = nom.phase_rad;
    ring_of(&plan, &nominal_params(sc), monitor)
}
