//! One shot: launch, flight, trigger, release, closing, impacts and the settled hang, over the
//! DAQ's record (report A 5.8.1), with the accelerometer record, the impact events, the
//! outcome and the five stages.
//!
//! Timeline (t = 0 at the launch command, as the LABVIEW program's delay): the launcher's
//! valves open after `valve_delay_s` (+ the launch timing error), the platform accelerates the
//! payload uniformly over `stroke_m` and the payload separates at the top with its launch
//! errors; it then flies free. The trap hangs open at rest until the payload comes within
//! 10 cm of it or the solenoids release it.
//!
//! Integration: the shared adaptive RKF45 ([`crate::integrate`]) over segments. Segment ends
//! fall on every discontinuity in time (release, the ranger's measurement instants), so the
//! integrator never steps across one; while payload and trap are apart, a segment lasts at
//! most the time the payload needs to close the gap (conservative advancement), and in
//! contact range the largest step is held to a quarter of the thinnest contact over the
//! fastest relative speed, so no contact can be stepped over. In contact range the shared
//! event location (`integrate_events`) finds every pair's contact onset (gap falling through
//! zero) and release (rising), and the plates' interlock (terminal: the latch engages exactly
//! there), as roots on the method's dense output to [`EVENT_T_TOL_S`]; these are the "impact
//! times". In the quiet hang (1 s after release, 0.5 s after the last onset) events are off
//! and an onset is located between accepted steps by the cubic Hermite interpolant of the gap
//! and its rate (O(h⁴); [`Impact::onset_event`] says which).
//!
//! A shot the integrator cannot finish (step size collapsing, or more than `max_steps`
//! accepted steps: chatter) stops with the time and the cause in [`ShotResult::failure`]; it
//! never hangs and never panics a campaign.

mod frames;
mod launch;
mod observer;
mod result;

pub use frames::{frame_of, ShotFrame};
pub use launch::{launch, Launch, ShotDraw, ShotOptions};
use observer::Tracker;
use result::{cause_at, peak_set};
pub use result::{
    CauseSample, Impact, Outcome, PeakCause, PeakSet, Peaks, RangerLog, ShotFailure, ShotResult,
    Truth, Work,
};

use std::ops::ControlFlow;

use nalgebra::{UnitQuaternion, Vector3};

use super::model::{
    initial_state, payload_capsule, rot, trap_capsule, Mode, Model, Params, TrapPart, N_PAIRS,
    N_STATE, PAYLOAD_PARTS, PQ, PR, PV, PW, S, SD, TRAP_PARTS, W,
};
use super::ranger::{range_of, voltage, FiringRule};
use super::scenario::{QuadTrapScenario, SensorLayout, Trigger};
use super::sensors::{Daq, Record};
use super::stages::{detect, StageThresholds};
use crate::integrate::{
    integrate, integrate_events, Direction, Event, EventSet, IntegrateError, IntegratorConfig,
    Method, Step,
};
use crate::monitor::Monitor;
use crate::rng::Rng;

const G0: f64 = 9.80665;

/// Cubic Hermite interpolation of a scalar on [t0, t1] with values and slopes at the ends.
fn hermite(t0: f64, x0: f64, d0: f64, t1: f64, x1: f64, d1: f64, t: f64) -> f64 {
    let h = t1 - t0;
    let s = (t - t0) / h;
    let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
    let h10 = s * (1.0 - s) * (1.0 - s);
    let h01 = s * s * (3.0 - 2.0 * s);
    let h11 = s * s * (s - 1.0);
    h00 * x0 + h10 * h * d0 + h01 * x1 + h11 * h * d1
}

/// The first root in [t0, t1] of the Hermite interpolant of a function falling from x0 > 0
/// to x1 <= 0 (bisection to 1e-12 of the step, then one secant polish).
pub fn hermite_root(t0: f64, x0: f64, d0: f64, t1: f64, x1: f64, d1: f64) -> f64 {
    let (mut lo, mut hi) = (t0, t1);
    // The interpolant may dip below zero before the end even if x1 <= 0: scan 8 sub-intervals
    // for the first sign change.
    let n = 8;
    let mut prev = (t0, x0);
    for k in 1..=n {
        let t = t0 + (t1 - t0) * k as f64 / n as f64;
        let x = if k == n {
            x1
        } else {
            hermite(t0, x0, d0, t1, x1, d1, t)
        };
        if x <= 0.0 && prev.1 > 0.0 {
            lo = prev.0;
            hi = t;
            break;
        }
        prev = (t, x);
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if hermite(t0, x0, d0, t1, x1, d1, mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * (t1 - t0).max(1e-300) {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Event location in one segment: contact gaps of every pair (onsets falling, releases
/// rising), and, while the half-sides are above it, the interlock (terminal).
struct EventPlan {
    a_min: f64,
    /// Locate the interlock of a (0) and b (1).
    interlock: [bool; 2],
}

/// Gaps are clamped here: a culled pair (bounding spheres farther apart than the probe's 2 cm
/// margin) has a true gap above it, so `min(gap, GAP_CLAMP_M)` is continuous.
const GAP_CLAMP_M: f64 = 0.02;

/// Time tolerance of located events, s (a DAQ sample is 2 ms).
pub const EVENT_T_TOL_S: f64 = 1e-9;

/// The one function that calls the integrator: advance `model` from `t0` to `t1` with
/// steps no longer than `dt_max`, calling `on_step` after every accepted step. With an
/// [`EventPlan`], on the shared event location (`integrate_events`: Anderson-Björck roots on
/// the method's dense output, to [`EVENT_T_TOL_S`]): `hits` receives (time, event index,
/// direction), event `k < N_PAIRS` the gap of pair `k`, `N_PAIRS + c` the interlock of
/// half-side `c`. Returns the time reached (a terminal interlock hit stops there).
#[allow(clippy::too_many_arguments)]
fn advance(
    model: &mut Model,
    method: Method,
    rtol: f64,
    atol: f64,
    dt_min: f64,
    dt0: f64,
    dt_max: f64,
    t0: f64,
    y: &mut [f64; N_STATE],
    t1: f64,
    events: Option<&EventPlan>,
    hits: &mut Vec<(f64, usize, Direction)>,
    on_step: &mut dyn FnMut(f64, &[f64]) -> ControlFlow<()>,
    work: &mut Work,
) -> Result<f64, IntegrateError> {
    let mut cfg = IntegratorConfig::new(method, dt0.clamp(dt_min, dt_max.max(dt_min)))
        .with_tolerances(rtol, atol);
    cfg.dt_min_s = dt_min;
    cfg.dt_max_s = dt_max.max(dt_min);
    let r = match events {
        None => {
            let mut first = true;
            integrate(model, &cfg, t0, y, t1, &mut |t, yy| {
                if first {
                    // The segment's start was the previous segment's end: already observed.
                    first = false;
                    return ControlFlow::Continue(());
                }
                on_step(t, yy)
            })
        }
        Some(plan) => {
            let probe = model.clone();
            let a_min = plan.a_min;
            let mut g = move |_t: f64, yy: &[f64], out: &mut [f64]| {
                let (pb, _) = probe.probe(yy);
                for (o, g) in out.iter_mut().zip(pb.gap.iter()) {
                    *o = g.min(GAP_CLAMP_M);
                }
                out[N_PAIRS] = yy[S] - a_min;
                out[N_PAIRS + 1] = yy[S + 1] - a_min;
            };
            let mut specs = vec![Event::new(Direction::Either, EVENT_T_TOL_S); N_PAIRS];
            for c in 0..2 {
                specs.push(if plan.interlock[c] {
                    Event::terminal(Direction::Falling, EVENT_T_TOL_S)
                } else {
                    // Not wanted: only rising crossings, which a latched half-side never has.
                    Event::new(Direction::Rising, EVENT_T_TOL_S)
                });
            }
            let mut set = EventSet::new(specs, &mut g);
            integrate_events(model, &cfg, t0, y, t1, &mut set, &mut |st: &Step| {
                on_step(st.t, st.y)
            })
            .map(|run| {
                for h in &run.hits {
                    if h.event < N_PAIRS || plan.interlock[h.event - N_PAIRS] {
                        hits.push((h.t, h.event, h.direction));
                    }
                }
                (run.stats, run.t)
            })
        }
    };
    work.segments += 1;
    match r {
        Ok((st, t)) => {
            work.steps += st.steps;
            work.rejected += st.rejected;
            Ok(t)
        }
        Err(e) => Err(e),
    }
}

/// Clearance between payload and trap (smallest gap over bounding spheres, a lower bound of
/// the true gap) and an upper bound on their relative speed.
fn clearance(p: &Params, y: &[f64]) -> (f64, f64) {
    let o = Vector3::new(y[0], y[1], y[2]);
    let r = rot(&y[3..7]);
    let s = &y[S..S + 6];
    let pr = Vector3::new(y[PR], y[PR + 1], y[PR + 2]);
    let pq = rot(&y[PQ..PQ + 4]);
    let mut best = f64::INFINITY;
    for part in TRAP_PARTS {
        if matches!(part, TrapPart::Face(_)) {
            continue;
        }
        let tc = trap_capsule(p, part, &o, &r, s);
        for pp in PAYLOAD_PARTS {
            let pc = payload_capsule(p, pp, &pr, &pq);
            let gx = super::geometry::proximity(&pc, &tc);
            best = best.min(gx.gap);
        }
    }
    // Speeds: payload CM + spin x extent; trap frame + spin x extent + shape rates.
    let pv = Vector3::new(y[PV], y[PV + 1], y[PV + 2]).norm();
    let pw = Vector3::new(y[PW], y[PW + 1], y[PW + 2]).norm();
    let ext_p = p.pay_boom.p1.norm().max(p.pay_body.p0.norm()) + p.pay_body.radius;
    let tv = Vector3::new(y[13], y[14], y[15]).norm();
    let tw = Vector3::new(y[W], y[W + 1], y[W + 2]).norm();
    let ext_t = (p.bar_len * 0.75).hypot(0.1);
    let sd: f64 = y[SD..SD + 6].iter().map(|x| x.abs()).fold(0.0, f64::max);
    (best, pv + pw * ext_p + tv + tw * ext_t + sd)
}

/// The smallest contact thickness (sum of radii) of any pair: the no-tunnelling length.
fn thinnest(p: &Params) -> f64 {
    let pay = p.pay_boom.radius.min(p.pay_knob.radius);
    let trap = p.plate_r.min(p.r_bar).min(p.r_tube);
    pay + trap
}

/// The ideal release time (the empty trap's simulated closure ends as the knob reaches
/// apex), with the closure time it used.
pub fn ideal_release(s: &QuadTrapScenario) -> (f64, f64) {
    let l = launch(s);
    let c = super::closure::simulate(s);
    (
        l.t_apex_s - c.t_closed_s.unwrap_or(0.0),
        c.t_closed_s.unwrap_or(0.0),
    )
}

/// Run one shot.
pub fn run_shot(
    sc: &QuadTrapScenario,
    draw: &ShotDraw,
    opts: &ShotOptions,
    monitor: &dyn Monitor,
    live: &mut dyn FnMut(&ShotFrame),
) -> ShotResult {
    let p = Params::from_scenario(sc);
    let lc = launch(sc);
    let g = p.g;
    // --- Launch timing for this shot.
    let v0 = (lc.speed_m_s + draw.speed_error_m_s).max(0.0);
    let t_move = sc.launch.valve_delay_s + draw.timing_s;
    let t_stroke = if v0 > 0.0 {
        2.0 * sc.launch.stroke_m / v0
    } else {
        0.0
    };
    let t_sep = (t_move + t_stroke).max(0.0);
    let stroke_a = v0 * v0 / (2.0 * sc.launch.stroke_m);
    // --- Initial payload state at separation.
    let tilt = UnitQuaternion::from_euler_angles(
        draw.tilt_x_deg.to_radians(),
        draw.tilt_y_deg.to_radians(),
        0.0,
    );
    let base = Vector3::new(draw.offset_x_m, draw.offset_y_m, lc.z_pad_m);
    let pr = base + tilt * p.cm_pay;
    let pv = Vector3::new(draw.velocity_x_m_s, draw.velocity_y_m_s, v0);
    let pw = tilt.inverse()
        * Vector3::new(
            draw.tilt_rate_x_deg_s.to_radians(),
            draw.tilt_rate_y_deg_s.to_radians(),
            0.0,
        );
    let mut y = initial_state(&p, pr, tilt, pv, pw);
    let record_end = sc.sensors.record_s();
    let t_end = opts.t_end_s.unwrap_or(record_end).min(record_end);
    // --- Trigger plan.
    let (t_trigger_fixed, ranger) = match (&sc.trigger, opts.release_at_s) {
        (_, Some(tr)) => (Some(tr - sc.trap.solenoid_delay_s), None),
        (Trigger::FixedDelay { delay_s }, None) => {
            (Some(delay_s.mean() + draw.trigger_error_s), None)
        }
        (Trigger::TunedDelay { offset_s }, None) => {
            let t_rel = opts.ideal_release_s.unwrap_or_else(|| ideal_release(sc).0);
            (
                Some(t_rel - sc.trap.solenoid_delay_s + offset_s.mean() + draw.trigger_error_s),
                None,
            )
        }
        (Trigger::Ranger(r), None) => (None, Some(r.clone())),
    };
    let mut rng = Rng::seed(draw.seed ^ 0x00C0_FFEE);
    let phase = rng.uniform();
    let mut ranger_log = ranger.as_ref().map(|_| RangerLog::default());
    let mut rule = FiringRule::default();
    let mut ranger_k: u64 = 0;
    let mut t_trigger = t_trigger_fixed;
    let mut t_release = t_trigger.map(|t| t + sc.trap.solenoid_delay_s);
    // --- DAQ and tracker.
    let present = match sc.sensors.layout {
        SensorLayout::Triplets => vec![0, 1, 2, 3, 4, 5, 8],
        SensorLayout::PlanarPairs => vec![0, 1, 3, 4, 8],
    };
    let noise = if opts.noiseless {
        0.0
    } else {
        sc.sensors.noise_g
    };
    let mut daq = Daq::new(
        sc.sensors.sample_rate_hz,
        sc.sensors.samples,
        sc.sensors.bandwidth_hz,
        noise,
        present.clone(),
        draw.seed,
    );
    // Before separation: trap at rest (+1 g z at the nodes), payload on the platform.
    {
        let mut rest = [0.0; 9];
        rest[2] = g;
        rest[5] = g;
        rest[8] = g;
        let mut stroke = rest;
        stroke[8] = g + stroke_a;
        daq.feed(0.0, &rest);
        if t_move > 0.0 {
            daq.feed(t_move, &rest);
        }
        if t_sep > t_move + 2e-6 {
            daq.feed(t_move + 1e-6, &stroke);
            daq.feed(t_sep - 1e-6, &stroke);
        }
    }
    let mut model = Model::new(p.clone());
    model.mode = Mode {
        trap_active: false,
        locked: true,
        payload_active: true,
        contact: false,
        latch: [false; 2],
    };
    let mut tr = Tracker {
        sc,
        probe_model: model.clone(),
        daq,
        peaks_true: Default::default(),
        history: Vec::new(),
        causes: Vec::new(),
        node_from: f64::INFINITY,
        pay_from: t_sep,
        prev: None,
        impacts: Vec::new(),
        open_event: [None; N_PAIRS],
        last_contact_t: [f64::NEG_INFINITY; N_PAIRS],
        truth: Truth {
            t_separation_s: t_sep,
            t_trigger_s: t_trigger,
            t_release_s: t_release,
            knob_apex_above_plates_m: f64::NEG_INFINITY,
            ..Default::default()
        },
        a_hit: None,
        b_hit: None,
        knob_above: false,
        released: false,
        steps: 0,
        max_steps: sc.integrator.max_steps,
        failure: None,
        frame_dt: opts.frame_dt_s,
        next_frame: 0.0,
        live,
        monitor,
        cancelled: false,
        t_end,
        last_h: 1e-4,
        closure_checked: false,
        latch_request: [false; 2],
        steps_hist: vec![0; t_end.ceil().max(1.0) as usize],
        last_stop_onset: f64::NEG_INFINITY,
    };
    let _ = tr.sc;
    // Ranger readings before separation: the payload sits on the sensor (range 0).
    if let Some(rg) = ranger.as_ref() {
        loop {
            let tm = (phase + ranger_k as f64 + 0.5) * rg.period_s;
            if tm >= t_sep {
                break;
            }
            let noise = if opts.noiseless {
                0.0
            } else {
                rg.noise_v * rng.normal()
            };
            let v = rg.quantise(voltage(0.0) + noise);
            let read = range_of(v);
            if let Some(log) = ranger_log.as_mut() {
                log.readings.push((tm + 0.5 * rg.period_s, 0.0, v, read));
            }
            // A covered sensor cannot fire the trap (the rule needs a reading below first).
            let _ = rule.feed(read, rg.threshold_m);
            ranger_k += 1;
        }
    }
    let rtol = sc.integrator.rtol * opts.tolerance_scale;
    let atol = sc.integrator.atol * opts.tolerance_scale;
    let dt_min = sc.integrator.dt_min_s;
    let mut work = Work::default();
    let mut t = t_sep;
    // Observe the separation state.
    let _ = tr.on_step(t, &y);
    let thin = thinnest(&p);
    const MARGIN: f64 = 0.10;
    let mut landed = false;
    let max_segments = 2_000_000u64;
    let (mut cost_rk, mut cost_bdf) = (f64::INFINITY, 0.0f64);
    let mut probe_at = 0.0f64;
    let mut cost_bdf_fresh = false;
    while t < t_end - 1e-12 && tr.failure.is_none() && !tr.cancelled {
        // --- Mode changes at t.
        if let Some(tr_rel) = t_release {
            if !tr.released && t >= tr_rel - 1e-12 {
                tr.released = true;
                model.mode.trap_active = true;
                model.mode.locked = false;
                tr.node_from = tr_rel;
            }
        }
        let (clr, vrel) = clearance(&p, &y);
        if !model.mode.trap_active && clr < MARGIN {
            model.mode.trap_active = true;
            if tr.node_from.is_infinite() {
                tr.node_from = t;
            }
        }
        model.mode.contact = model.mode.trap_active && model.mode.payload_active && clr < MARGIN;
        if model.mode.payload_active && !landed {
            let base_z = y[PR + 2] - p.cm_pay.z;
            if base_z < lc.z_pad_m && y[PV + 2] < 0.0 && clr > MARGIN {
                landed = true;
                model.mode.payload_active = false;
                model.mode.contact = false;
                tr.truth.t_landed_s = Some(t);
                for v in &mut y[PV..PV + 6] {
                    *v = 0.0;
                }
            }
        }
        tr.probe_model.mode = model.mode;
        // --- Next boundary.
        let mut t_next = t_end;
        if let Some(tr_rel) = t_release {
            if tr_rel > t + 1e-12 {
                t_next = t_next.min(tr_rel);
            }
        }
        let ranger_next = ranger.as_ref().filter(|_| t_trigger.is_none()).map(|r| {
            // Measurement instants (mid-period of each reading), k = 1, 2, ...
            let tm = (phase + ranger_k as f64 + 0.5) * r.period_s;
            tm.max(t)
        });
        if let Some(tm) = ranger_next {
            t_next = t_next.min(tm);
        }
        let mut dt_max = 0.05;
        // Quiescent: released more than 1 s ago and no new contact for 0.5 s. Then the stiff
        // modes (wires, resting contacts, friction ramps), not the motion, would bound an
        // explicit step: BDF takes over, with steps up to 50 ms (the DAQ interpolates 25
        // samples per step; for the ~1 Hz swing of the hanging trap and payload the error of
        // that linear interpolation, (ωh)²/8, is ~1 % of a swing amplitude of hundredths of a
        // g: below the sensor noise).
        let last_onset = tr
            .impacts
            .last()
            .map_or(f64::NEG_INFINITY, |i| i.t_s)
            .max(tr.last_stop_onset);
        let quiet = tr.released
            && t_release.is_some_and(|tr_rel| t >= tr_rel + 1.0 - 1e-9)
            && t >= last_onset + 0.5 - 1e-9;
        // In a quiet phase, use whichever method integrates a simulated second more cheaply:
        // BDF wins on a payload resting in the closed plates; stick-slip of the bars in a
        // swinging empty trap can make it lose. Both are measured on one quiet segment each,
        // then the cheaper runs for 5 s before they are measured again.
        let use_bdf = if !quiet {
            false
        } else if t >= probe_at {
            // Measure: BDF first, then RKF45.
            !cost_bdf_fresh
        } else {
            cost_bdf <= cost_rk
        };
        let method = if use_bdf { Method::Bdf } else { Method::Rkf45 };
        if !quiet {
            if let Some(tr_rel) = t_release {
                let t_quiet = (tr_rel + 1.0).max(last_onset + 0.5);
                if t_quiet > t + 1e-9 {
                    t_next = t_next.min(t_quiet);
                }
            }
        }
        if quiet {
            let cap = 0.25 * thin / vrel.max(1e-6);
            dt_max = cap.clamp(1e-6, 0.05);
            t_next = t_next.min(t + 1.0);
        } else if model.mode.contact {
            let cap = 0.25 * thin / vrel.max(1e-6);
            dt_max = cap.clamp(1e-6, 0.01);
            t_next = t_next.min(t + 0.1);
        } else if model.mode.payload_active && clr.is_finite() {
            // Conservative advancement: the payload cannot close the gap to MARGIN/2 before.
            let gap = (clr - MARGIN / 2.0).max(0.0);
            let seg = (gap / vrel.max(1e-6)).max(1e-4);
            t_next = t_next.min(t + seg);
            dt_max = 0.05;
        }
        if t_next <= t {
            t_next = (t + 1e-9).min(t_end);
        }
        let dt0 = tr.last_h.min(dt_max);
        let rhs_before = model.rhs_count;
        // Quiet phase: tolerances x100. No impact is to be resolved there, and the error this
        // allows (1e-5 in m, m/s) is far below what the DAQ can see (its noise is 0.01 g).
        let relax = if quiet { 100.0 } else { 1.0 };
        // In contact range (and not quiet), the contact onsets and releases and the
        // interlock are located as events on the integrator's dense output; the interlock is
        // terminal, so its latch engages exactly there.
        let ev = if model.mode.contact && !quiet {
            Some(EventPlan {
                a_min: p.a_min,
                interlock: [
                    tr.released && tr.a_hit.is_none(),
                    tr.released && tr.b_hit.is_none(),
                ],
            })
        } else {
            None
        };
        let seg_t0 = t;
        let mut hits = Vec::new();
        let r = advance(
            &mut model,
            method,
            rtol * relax,
            atol * relax,
            dt_min,
            dt0,
            dt_max,
            t,
            &mut y,
            t_next,
            ev.as_ref(),
            &mut hits,
            &mut |tt, yy| tr.on_step(tt, yy),
            &mut work,
        );
        tr.apply_hits(&hits, seg_t0);
        work.events += hits.len() as u64;
        if let (Ok(tt), true) = (&r, quiet) {
            let span = tt - t;
            if span > 0.05 {
                let cost = (model.rhs_count - rhs_before) as f64 / span;
                if method == Method::Bdf {
                    cost_bdf = cost;
                    cost_bdf_fresh = true;
                } else {
                    cost_rk = cost;
                    if t >= probe_at && cost_bdf_fresh {
                        probe_at = tt + 5.0;
                        cost_bdf_fresh = false;
                    }
                }
            }
        }
        for c in 0..2 {
            if tr.latch_request[c] {
                tr.latch_request[c] = false;
                model.mode.latch[c] = true;
                tr.probe_model.mode = model.mode;
            }
        }
        match r {
            Ok(tt) => t = tt,
            Err(e) => {
                let t_fail = match &e {
                    IntegrateError::StepTooSmall { t, .. }
                    | IntegrateError::NonFinite { t }
                    | IntegrateError::NewtonFailed { t }
                    | IntegrateError::SingularMatrix { t } => *t,
                    _ => t,
                };
                tr.failure = Some(ShotFailure {
                    t_s: t_fail,
                    cause: e.to_string(),
                });
                break;
            }
        }
        // Ranger reading at a measurement instant.
        if let (Some(rg), Some(tm)) = (ranger.as_ref(), ranger_next) {
            if (t - tm).abs() < 1e-12 && t_trigger.is_none() {
                let base_z = y[PR + 2] - p.cm_pay.z;
                let d = if t < t_sep { 0.0 } else { base_z - lc.z_pad_m };
                let noise = if opts.noiseless {
                    0.0
                } else {
                    rg.noise_v * rng.normal()
                };
                let v = rg.quantise(voltage(d) + noise);
                let read = range_of(v);
                let t_read = t + 0.5 * rg.period_s;
                if let Some(log) = ranger_log.as_mut() {
                    log.readings.push((t_read, d, v, read));
                }
                if rule.feed(read, rg.threshold_m) {
                    t_trigger = Some(t_read);
                    t_release = Some(t_read + sc.trap.solenoid_delay_s);
                    tr.truth.t_trigger_s = t_trigger;
                    tr.truth.t_release_s = t_release;
                    if let Some(log) = ranger_log.as_mut() {
                        log.fired_at_s = Some(t_read);
                    }
                }
                ranger_k += 1;
            }
        }
        if work.segments > max_segments {
            tr.failure = Some(ShotFailure {
                t_s: t,
                cause: "more than 2,000,000 integration segments: the shot is not \
                        progressing (contact chatter at the no-tunnelling step cap)"
                    .into(),
            });
        }
    }
    work.rhs_evals = model.rhs_count;
    work.steps_per_second = std::mem::take(&mut tr.steps_hist);
    let cancelled = tr.cancelled;
    let failure = tr.failure.take();
    if failure.is_none() {
        tr.daq.finish();
    }
    // --- Outcome.
    let truth = tr.truth.clone();
    let final_probe = tr.prev.as_ref().map(|x| x.3.clone());
    // Closed: the half-sides within the latch's play of the interlock (plus 5 mm for the
    // mounts' give): the play scales with the trap, a fixed 1 cm would not.
    let closed_tol = p.latch_play + 0.005;
    let captured_at_end = failure.is_none()
        && !landed
        && final_probe.as_ref().is_some_and(|pb| {
            pb.knob_above_plates > 0.0
                && (pb.a - p.a_min) < closed_tol
                && (pb.b - p.a_min) < closed_tol
                && pb
                    .boom_at_plates
                    .is_some_and(|(bx, by)| bx.abs() < pb.a && by.abs() < pb.b)
        });
    let outcome = if failure.is_some() || cancelled {
        Outcome::Unfinished
    } else if captured_at_end {
        Outcome::Captured
    } else if truth.t_knob_up_s.is_none() {
        Outcome::NotReached
    } else {
        match truth.t_closed_s {
            Some(tc) if truth.t_knob_up_s.is_some_and(|tu| tc < tu) => Outcome::ClosedEarly,
            Some(_) if !truth.closed_with_knob_above => Outcome::ClosedLate,
            Some(_) if !truth.closed_with_boom_inside => Outcome::PushedOut,
            Some(_) => Outcome::LostAfterClosure,
            None => Outcome::ClosedLate,
        }
    };
    // --- Peaks and stages.
    let mut peaks = Peaks::default();
    for c in 0..9 {
        peaks.true_g[c] = tr.peaks_true[c].peak;
        peaks.true_t_s[c] = tr.peaks_true[c].t_peak;
    }
    let rec = std::mem::replace(
        &mut tr.daq.record,
        Record {
            rate_hz: 0.0,
            present: vec![],
            values: vec![],
        },
    );
    let rate = rec.rate_hz;
    for c in 0..9 {
        let from = if c < 6 { tr.node_from } else { t_sep };
        let k0 = if from.is_finite() {
            (from * rate).ceil() as usize
        } else {
            usize::MAX
        };
        peaks.sampled_g[c] = rec.values[c]
            .iter()
            .skip(k0.min(rec.values[c].len()))
            .fold(0.0, |m, v| m.max(v.abs()));
    }
    let stages = detect(&rec, &StageThresholds::default());
    let impacts = std::mem::take(&mut tr.impacts);
    // Windowed peaks.
    let t_closed = truth.t_closed_s.unwrap_or(f64::INFINITY);
    // The first half-side to reach the interlock: its stop is part of the closure, not an
    // impact (the two half-sides interlock a few ms apart; the impact windows used to run
    // on to the later one and so took the first interlock's peak as an impact's).
    let t_interlock = [tr.a_hit, tr.b_hit]
        .into_iter()
        .flatten()
        .fold(f64::INFINITY, f64::min)
        .min(t_closed);
    let win = |w: &[(f64, f64)]| peak_set(&tr.history, &tr.causes, &rec, &present, w);
    // Boom hits before the first interlock, their windows clipped short of it.
    let before: Vec<(f64, f64)> = impacts
        .iter()
        .filter(|i| i.t_s < t_interlock - 0.004)
        .map(|i| (i.t_s - 0.002, (i.t_end_s + 0.01).min(t_interlock - 0.002)))
        .collect();
    let landing: Vec<(f64, f64)> = impacts
        .iter()
        .filter(|i| i.t_s >= t_closed && i.payload_part == "knob")
        .map(|i| (i.t_s - 0.002, i.t_end_s + 0.01))
        .collect();
    let t_rec_peak = present
        .iter()
        .filter(|&&c| c < 6)
        .map(|&c| (peaks.true_g[c], peaks.true_t_s[c]))
        .fold((0.0, f64::NAN), |m, x| if x.0 > m.0 { x } else { m })
        .1;
    if t_rec_peak.is_finite() {
        peaks.record_cause = cause_at(&tr.history, &tr.causes, &present, t_rec_peak);
    }
    peaks.impacts = win(&before);
    peaks.landing = win(&landing);
    peaks.closure = if t_closed.is_finite() {
        win(&[(t_interlock - 0.002, t_closed + 0.03)])
    } else {
        PeakSet::default()
    };
    ShotResult {
        draw: draw.clone(),
        outcome,
        truth,
        impacts,
        peaks,
        stages,
        ranger: ranger_log,
        work,
        failure,
        record: if opts.keep_record { Some(rec) } else { None },
        present,
        boom_m_yield: p.boom_m_yield,
        boom_m_plastic: p.boom_m_plastic,
        boom_ei: p.boom_ei,
        cancelled,
        final_state: y.to_vec(),
        final_mode: Some(model.mode),
    }
}
