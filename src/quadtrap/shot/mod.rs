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
    initial_state, payload_capsule, rot, trap_capsule, Mode, Model, Params, Probe, TrapPart,
    N_PAIRS, N_STATE, PAYLOAD_PARTS, PQ, PR, PV, PW, S, SD, TRAP_PARTS, W,
};
use super::ranger::{range_of, voltage, FiringRule, Ranger};
use super::scaling::{from_units, to_units, Scaled};
use super::scenario::{QuadTrapScenario, SensorLayout, Trigger};
use super::sensors::{Daq, Record};
use super::stages::{detect, StageThresholds};
use crate::integrate::{
    integrate, integrate_events, Direction, Event, EventSet, IntegrateError, IntegratorConfig,
    Method, Step,
};
use crate::monitor::Monitor;
use crate::rng::Rng;

use crate::units::STANDARD_GRAVITY_M_S2 as G0;

/// Event location in one segment: contact gaps of every pair (onsets falling, releases
/// rising), and, while the half-sides are above it, the interlock (terminal).
struct EventPlan {
    a_min: f64,
    /// Locate the interlock of a (0) and b (1).
    interlock: [bool; 2],
}

/// Gaps are clamped here (times the trap's length unit): a culled pair (bounding spheres
/// farther apart than the probe's 2 cm margin) has a true gap above it, so
/// `min(gap, GAP_CLAMP_M L)` is continuous.
const GAP_CLAMP_M: f64 = 0.02;

/// Time tolerance of located events, s, times the trap's time unit (a DAQ sample is 2 ms).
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
    // The integrator works in the trap's own units (per-component tolerances, [`Scaled`]).
    let scale = model.p.scale;
    let units = scale.state_units();
    let probe = events.map(|_| model.clone());
    let mut z = [0.0; N_STATE];
    to_units(&y[..], &units, &mut z);
    let mut yy = [0.0; N_STATE];
    let mut sys = Scaled::new(model, units);
    let r = match events {
        None => {
            let mut first = true;
            integrate(&mut sys, &cfg, t0, &mut z, t1, &mut |t, zz| {
                if first {
                    // The segment's start was the previous segment's end: already observed.
                    first = false;
                    return ControlFlow::Continue(());
                }
                from_units(zz, &units, &mut yy);
                on_step(t, &yy)
            })
        }
        Some(plan) => {
            let probe = probe.expect("a probe model for the events");
            let a_min = plan.a_min;
            let clamp = GAP_CLAMP_M * scale.len;
            let mut g = move |_t: f64, zz: &[f64], out: &mut [f64]| {
                let mut yy = [0.0; N_STATE];
                from_units(zz, &units, &mut yy);
                // The gaps alone (no mass matrix, loads or solve): the same values as the
                // probe's, so the same roots.
                probe.gaps(&yy, &mut out[..N_PAIRS]);
                for o in &mut out[..N_PAIRS] {
                    *o = o.min(clamp);
                }
                out[N_PAIRS] = yy[S] - a_min;
                out[N_PAIRS + 1] = yy[S + 1] - a_min;
            };
            let tol = EVENT_T_TOL_S * scale.time;
            let mut specs = vec![Event::new(Direction::Either, tol); N_PAIRS];
            for c in 0..2 {
                specs.push(if plan.interlock[c] {
                    Event::terminal(Direction::Falling, tol)
                } else {
                    // Not wanted: only rising crossings, which a latched half-side never has.
                    Event::new(Direction::Rising, tol)
                });
            }
            let mut set = EventSet::new(specs, &mut g);
            integrate_events(
                &mut sys,
                &cfg,
                t0,
                &mut z,
                t1,
                &mut set,
                &mut |st: &Step| {
                    from_units(st.y, &units, &mut yy);
                    on_step(st.t, &yy)
                },
            )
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
    from_units(&z, &units, &mut y[..]);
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
    let ext_t = (p.bar_len * 0.75).hypot(0.1 * p.scale.len);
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
/// apex), with the closure time it used. A closure that cannot close has no ideal release:
/// its [`ClosureError`](super::closure::ClosureError), never a substitute time.
pub fn ideal_release(s: &QuadTrapScenario) -> Result<(f64, f64), super::closure::ClosureError> {
    let l = launch(s);
    let c = super::closure::simulate(s)?;
    Ok((l.t_apex_s - c.t_closed_s, c.t_closed_s))
}

/// One shot's launch and plan, before the integration: the platform's timing, the payload's
/// state at separation, the end of the run and the trigger plan.
struct ShotStart {
    /// The launcher's valves open (the platform starts), s.
    t_move: f64,
    /// Separation at the top of the stroke, s.
    t_sep: f64,
    /// The platform's acceleration over the stroke, m/s².
    stroke_a: f64,
    /// The state at separation.
    y: [f64; N_STATE],
    /// The end of the simulated time, s.
    t_end: f64,
    /// The trigger time when it is fixed in advance (fixed or tuned delay, or an override).
    t_trigger: Option<f64>,
    /// The ranger, when it fires the trap.
    ranger: Option<Ranger>,
    /// A tuned trigger whose ideal release could not be computed (the closure failed): the
    /// shot fails at its start, never with a substitute release time.
    no_release: Option<super::closure::ClosureError>,
}

/// The shot's launch timing, the payload's state at separation and the trigger plan.
fn shot_start(
    sc: &QuadTrapScenario,
    draw: &ShotDraw,
    opts: &ShotOptions,
    p: &Params,
    lc: &Launch,
) -> ShotStart {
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
    let y = initial_state(p, pr, tilt, pv, pw);
    let record_end = sc.sensors.record_s();
    let t_end = opts.t_end_s.unwrap_or(record_end).min(record_end);
    // --- Trigger plan.
    let mut no_release: Option<super::closure::ClosureError> = None;
    let (t_trigger, ranger) = match (&sc.trigger, opts.release_at_s) {
        (_, Some(tr)) => (Some(tr - sc.trap.solenoid_delay_s), None),
        (Trigger::FixedDelay { delay_s }, None) => {
            (Some(delay_s.mean() + draw.trigger_error_s), None)
        }
        (Trigger::TunedDelay { offset_s }, None) => {
            // no ideal release (the closure failed): NaN, and the shot fails below
            let t_rel = match opts
                .ideal_release_s
                .map_or_else(|| ideal_release(sc).map(|r| r.0), Ok)
            {
                Ok(t) => t,
                Err(e) => {
                    no_release = Some(e);
                    f64::NAN
                }
            };
            (
                Some(t_rel - sc.trap.solenoid_delay_s + offset_s.mean() + draw.trigger_error_s),
                None,
            )
        }
        (Trigger::Ranger(r), None) => (None, Some(r.clone())),
    };
    ShotStart {
        t_move,
        t_sep,
        stroke_a,
        y,
        t_end,
        t_trigger: t_trigger.filter(|_| no_release.is_none()),
        ranger,
        no_release,
    }
}

/// The DAQ (channels present for the sensor layout, noise unless noiseless), fed the trap at
/// rest and the payload on the platform before separation. Returns it with the channels.
fn platform_daq(
    sc: &QuadTrapScenario,
    draw: &ShotDraw,
    opts: &ShotOptions,
    start: &ShotStart,
    g: f64,
) -> (Daq, Vec<usize>) {
    let (t_move, t_sep, stroke_a) = (start.t_move, start.t_sep, start.stroke_a);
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
        let eps = 1e-6 * Params::from_scenario(sc).scale.time;
        if t_sep > t_move + 2.0 * eps {
            daq.feed(t_move + eps, &stroke);
            daq.feed(t_sep - eps, &stroke);
        }
    }
    (daq, present)
}

/// The ranger of an ACCS shot as it runs: its readings' phase, noise and count, the firing
/// rule, and the log.
struct RangerRun {
    ranger: Option<Ranger>,
    log: Option<RangerLog>,
    rule: FiringRule,
    /// Readings taken so far.
    k: u64,
    phase: f64,
    rng: Rng,
}

impl RangerRun {
    fn new(ranger: Option<Ranger>, seed: u64) -> Self {
        let mut rng = Rng::seed(seed ^ 0x00C0_FFEE);
        let phase = rng.uniform();
        Self {
            log: ranger.as_ref().map(|_| RangerLog::default()),
            ranger,
            rule: FiringRule::default(),
            k: 0,
            phase,
            rng,
        }
    }

    /// Ranger readings before separation: the payload sits on the sensor (range 0).
    fn before_separation(&mut self, t_sep: f64, noiseless: bool) {
        if let Some(rg) = self.ranger.as_ref() {
            loop {
                let tm = (self.phase + self.k as f64 + 0.5) * rg.period_s;
                if tm >= t_sep {
                    break;
                }
                let noise = if noiseless {
                    0.0
                } else {
                    rg.noise_v * self.rng.normal()
                };
                let v = rg.quantise(voltage(0.0) + noise);
                let read = range_of(v);
                if let Some(log) = self.log.as_mut() {
                    log.readings.push((tm + 0.5 * rg.period_s, 0.0, v, read));
                }
                // A covered sensor cannot fire the trap (the rule needs a reading below first).
                let _ = self.rule.feed(read, rg.threshold_m);
                self.k += 1;
            }
        }
    }

    /// The next measurement instant at or after `t` (mid-period of each reading), while the
    /// ranger has not fired.
    fn next_instant(&self, t: f64, t_trigger: Option<f64>) -> Option<f64> {
        self.ranger
            .as_ref()
            .filter(|_| t_trigger.is_none())
            .map(|r| {
                // Measurement instants (mid-period of each reading), k = 1, 2, ...
                let tm = (self.phase + self.k as f64 + 0.5) * r.period_s;
                tm.max(t)
            })
    }

    /// A reading at `t` of the payload's distance `d` above the pad. Returns the reading's
    /// time if the rule fires on it.
    fn read(&mut self, t: f64, d: f64, noiseless: bool) -> Option<f64> {
        let rg = self.ranger.as_ref()?;
        let noise = if noiseless {
            0.0
        } else {
            rg.noise_v * self.rng.normal()
        };
        let v = rg.quantise(voltage(d) + noise);
        let read = range_of(v);
        let t_read = t + 0.5 * rg.period_s;
        if let Some(log) = self.log.as_mut() {
            log.readings.push((t_read, d, v, read));
        }
        let fired = self.rule.feed(read, rg.threshold_m);
        if fired {
            if let Some(log) = self.log.as_mut() {
                log.fired_at_s = Some(t_read);
            }
        }
        self.k += 1;
        fired.then_some(t_read)
    }
}

/// In a quiet phase, whichever method integrates a simulated second more cheaply: BDF wins
/// on a payload resting in the closed plates; stick-slip of the bars in a swinging empty trap
/// can make it lose. Both are measured on one quiet segment each, then the cheaper runs for
/// 5 s before they are measured again.
struct MethodChoice {
    /// Right-hand-side evaluations per simulated second, RKF45 and BDF.
    cost_rk: f64,
    cost_bdf: f64,
    /// When to measure both again.
    probe_at: f64,
    cost_bdf_fresh: bool,
}

impl MethodChoice {
    fn new() -> Self {
        Self {
            cost_rk: f64::INFINITY,
            cost_bdf: 0.0,
            probe_at: 0.0,
            cost_bdf_fresh: false,
        }
    }

    fn use_bdf(&self, quiet: bool, t: f64) -> bool {
        if !quiet {
            false
        } else if t >= self.probe_at {
            // Measure: BDF first, then RKF45.
            !self.cost_bdf_fresh
        } else {
            self.cost_bdf <= self.cost_rk
        }
    }

    /// Record the cost of a quiet segment from `t` to `tt` that took `rhs` evaluations.
    fn record(&mut self, method: Method, t: f64, tt: f64, rhs: u64, time_unit: f64) {
        let span = tt - t;
        if span > 0.05 * time_unit {
            let cost = rhs as f64 / span;
            if method == Method::Bdf {
                self.cost_bdf = cost;
                self.cost_bdf_fresh = true;
            } else {
                self.cost_rk = cost;
                if t >= self.probe_at && self.cost_bdf_fresh {
                    self.probe_at = tt + 5.0 * time_unit;
                    self.cost_bdf_fresh = false;
                }
            }
        }
    }
}

/// Payload and trap closer than this (m, times the trap's length unit): the trap moves and
/// contact is evaluated.
const MARGIN: f64 = 0.10;

/// Mode changes at `t`: release, the trap waking as the payload comes within [`MARGIN`],
/// contact on or off, the payload landing on the pad. Returns the clearance and the bound on
/// the relative speed.
fn mode_changes(
    model: &mut Model,
    tr: &mut Tracker,
    lc: &Launch,
    y: &mut [f64; N_STATE],
    t: f64,
    t_release: Option<f64>,
    landed: &mut bool,
) -> (f64, f64) {
    let p = &tr.probe_model.p;
    let margin = MARGIN * p.scale.len;
    if let Some(tr_rel) = t_release {
        if !tr.released && t >= tr_rel - 1e-12 * p.scale.time {
            tr.released = true;
            model.mode.trap_active = true;
            model.mode.locked = false;
            tr.node_from = tr_rel;
        }
    }
    let (clr, vrel) = clearance(p, y);
    if !model.mode.trap_active && clr < margin {
        model.mode.trap_active = true;
        if tr.node_from.is_infinite() {
            tr.node_from = t;
        }
    }
    model.mode.contact = model.mode.trap_active && model.mode.payload_active && clr < margin;
    if model.mode.payload_active && !*landed {
        let base_z = y[PR + 2] - p.cm_pay.z;
        if base_z < lc.z_pad_m && y[PV + 2] < 0.0 && clr > margin {
            *landed = true;
            model.mode.payload_active = false;
            model.mode.contact = false;
            tr.truth.t_landed_s = Some(t);
            for v in &mut y[PV..PV + 6] {
                *v = 0.0;
            }
        }
    }
    tr.probe_model.mode = model.mode;
    (clr, vrel)
}

/// One integration segment: where it ends, its largest step, its method and tolerance
/// factor, and the events it locates.
struct Segment {
    t_next: f64,
    dt_max: f64,
    method: Method,
    quiet: bool,
    relax: f64,
    events: Option<EventPlan>,
}

/// The shot a failed integration ends: the time it failed and why.
fn integration_failure(e: &IntegrateError, t: f64) -> ShotFailure {
    let t_fail = match e {
        IntegrateError::StepTooSmall { t, .. }
        | IntegrateError::NonFinite { t }
        | IntegrateError::NewtonFailed { t }
        | IntegrateError::SingularMatrix { t } => *t,
        _ => t,
    };
    // In the quad trap's own fields (the shared integrator's message names fields of other
    // scenarios: `dt_s`, `method`, `bandwidth()`).
    let cause = match e {
        IntegrateError::StepTooSmall { t, dt } => format!(
            "the shot's step size collapsed to {dt:e} s at t = {t} s (below integrator.dt_min_s \
             or round-off): a contact, the wires or the interlock are stiffer there than \
             integrator.rtol / atol can follow; loosen integrator.rtol or integrator.atol, \
             lower integrator.dt_min_s, or soften the contact law (contact.payload, stop, \
             interlock)"
        ),
        IntegrateError::NonFinite { t } => format!(
            "the shot's state became NaN or infinite in the step from t = {t} s: the model \
             blew up; check the contact laws against the masses (a stiffness far above what \
             the parts can carry), and tighten integrator.rtol / atol"
        ),
        IntegrateError::NewtonFailed { t } | IntegrateError::SingularMatrix { t } => format!(
            "the quiet phase's implicit (BDF) step failed at t = {t} s (Newton did not \
             converge, or its matrix was singular); loosen \
             integrator.rtol / atol or lower integrator.dt_min_s"
        ),
        other => other.to_string(),
    };
    ShotFailure { t_s: t_fail, cause }
}

/// Run one shot: the launch and the DAQ before separation, then segment by segment (mode
/// changes, the segment's plan, the integration with its events, latches, the ranger's
/// readings) to the end of the record, then the outcome, the peaks and the stages.
pub fn run_shot(
    sc: &QuadTrapScenario,
    draw: &ShotDraw,
    opts: &ShotOptions,
    monitor: &dyn Monitor,
    live: &mut dyn FnMut(&ShotFrame),
) -> ShotResult {
    let mut run = ShotRun::start(sc, draw, opts, monitor, live);
    let eps = 1e-12 * run.model.p.scale.time;
    while run.t < run.t_end - eps && run.tr.failure.is_none() && !run.tr.cancelled {
        if !run.segment() {
            break;
        }
    }
    run.finish(draw)
}

/// A shot as it runs: the model and its tracker, the state and time, the trigger and release
/// times, the ranger, the method choice, the integrator's work, and what stays fixed over
/// the run (the scenario, the launch, tolerances, the no-tunnelling length).
struct ShotRun<'a> {
    sc: &'a QuadTrapScenario,
    opts: &'a ShotOptions,
    lc: Launch,
    model: Model,
    tr: Tracker<'a>,
    y: [f64; N_STATE],
    t: f64,
    t_sep: f64,
    t_end: f64,
    t_trigger: Option<f64>,
    t_release: Option<f64>,
    ranger: RangerRun,
    choice: MethodChoice,
    work: Work,
    landed: bool,
    present: Vec<usize>,
    rtol: f64,
    atol: f64,
    dt_min: f64,
    thin: f64,
    /// The quiet phase starts no sooner after release than this, s: the larger of 1 T and
    /// [`QUIET_AFTER_CLOSURES`] pendulum closure times ([`super::closure::pendulum_closure`]).
    t_quiet_after_release: f64,
}

/// The quiet phase waits this many of the trap's pendulum closure times after release (the
/// closure, then as long again for the knob's landing on the closed plates and the last
/// rebounds; the prototype's 0.48 s gives 0.96 s, under its 1 s, so its shots keep their bits).
pub const QUIET_AFTER_CLOSURES: f64 = 2.0;

impl<'a> ShotRun<'a> {
    /// The shot up to separation: launch, trigger plan, the DAQ before separation, the
    /// ranger's readings on the pad, and the separation state observed.
    fn start(
        sc: &'a QuadTrapScenario,
        draw: &ShotDraw,
        opts: &'a ShotOptions,
        monitor: &'a dyn Monitor,
        live: &'a mut dyn FnMut(&ShotFrame),
    ) -> Self {
        let p = Params::from_scenario(sc);
        let lc = launch(sc);
        let g = p.g;
        let start = shot_start(sc, draw, opts, &p, &lc);
        let (t_sep, t_end) = (start.t_sep, start.t_end);
        let y = start.y;
        let t_trigger = start.t_trigger;
        let t_release = t_trigger.map(|t| t + sc.trap.solenoid_delay_s);
        let mut ranger = RangerRun::new(start.ranger.clone(), draw.seed);
        // --- DAQ and tracker.
        let (daq, present) = platform_daq(sc, draw, opts, &start, g);
        let mut model = Model::new(p.clone());
        model.mode = Mode {
            trap_active: false,
            locked: true,
            payload_active: true,
            contact: false,
            latch: [false; 2],
        };
        let mut tr = Tracker::new(sc, &model, daq, &start, opts, live, monitor);
        let _ = tr.sc;
        if let Some(e) = &start.no_release {
            // A tuned trigger with no ideal release: a failed shot, never a substitute time.
            tr.failure = Some(ShotFailure {
                t_s: 0.0,
                cause: format!("the tuned trigger has no release time: {e}"),
            });
        }
        ranger.before_separation(t_sep, opts.noiseless);
        let t = t_sep;
        // Observe the separation state.
        let _ = tr.on_step(t, &y);
        Self {
            sc,
            opts,
            lc,
            model,
            tr,
            y,
            t,
            t_sep,
            t_end,
            t_trigger,
            t_release,
            ranger,
            choice: MethodChoice::new(),
            work: Work::default(),
            landed: false,
            present,
            rtol: sc.integrator.rtol * opts.tolerance_scale,
            atol: sc.integrator.atol * opts.tolerance_scale,
            dt_min: sc.integrator.dt_min_s,
            thin: thinnest(&p),
            t_quiet_after_release: p
                .scale
                .time
                .max(QUIET_AFTER_CLOSURES * super::closure::pendulum_closure(&p)),
        }
    }

    /// One segment: mode changes, its plan, the integration with its events, the latches it
    /// engaged, and a ranger reading at its end. False if the integration failed.
    fn segment(&mut self) -> bool {
        let t = self.t;
        let near = mode_changes(
            &mut self.model,
            &mut self.tr,
            &self.lc,
            &mut self.y,
            t,
            self.t_release,
            &mut self.landed,
        );
        let ranger_next = self.ranger.next_instant(t, self.t_trigger);
        let seg = self.plan_segment(ranger_next, near);
        let dt0 = self.tr.last_h.min(seg.dt_max);
        let rhs_before = self.model.rhs_count;
        let seg_t0 = t;
        let mut hits = Vec::new();
        let tr = &mut self.tr;
        let r = advance(
            &mut self.model,
            seg.method,
            self.rtol * seg.relax,
            self.atol * seg.relax,
            self.dt_min,
            dt0,
            seg.dt_max,
            t,
            &mut self.y,
            seg.t_next,
            seg.events.as_ref(),
            &mut hits,
            &mut |tt, yy| tr.on_step(tt, yy),
            &mut self.work,
        );
        self.tr.apply_hits(&hits, seg_t0);
        self.work.events += hits.len() as u64;
        if let (Ok(tt), true) = (&r, seg.quiet) {
            self.choice.record(
                seg.method,
                t,
                *tt,
                self.model.rhs_count - rhs_before,
                self.model.p.scale.time,
            );
        }
        for c in 0..2 {
            if self.tr.latch_request[c] {
                self.tr.latch_request[c] = false;
                self.model.mode.latch[c] = true;
                self.tr.probe_model.mode = self.model.mode;
            }
        }
        match r {
            Ok(tt) => self.t = tt,
            Err(e) => {
                self.tr.failure = Some(integration_failure(&e, t));
                return false;
            }
        }
        let t = self.t;
        // Ranger reading at a measurement instant.
        if let Some(tm) = ranger_next {
            if (t - tm).abs() < 1e-12 * self.model.p.scale.time && self.t_trigger.is_none() {
                let base_z = self.y[PR + 2] - self.model.p.cm_pay.z;
                let d = if t < self.t_sep {
                    0.0
                } else {
                    base_z - self.lc.z_pad_m
                };
                if let Some(t_read) = self.ranger.read(t, d, self.opts.noiseless) {
                    self.t_trigger = Some(t_read);
                    self.t_release = Some(t_read + self.sc.trap.solenoid_delay_s);
                    self.tr.truth.t_trigger_s = self.t_trigger;
                    self.tr.truth.t_release_s = self.t_release;
                }
            }
        }
        if self.work.segments > MAX_SEGMENTS {
            self.tr.failure = Some(ShotFailure {
                t_s: t,
                cause: "more than 2,000,000 integration segments: the shot is not \
                        progressing (contact chatter at the no-tunnelling step cap)"
                    .into(),
            });
        }
        true
    }

    /// Plan the segment from `t`: its end at the next boundary (release, a ranger instant, the
    /// start of the quiet phase, conservative advancement), its step cap (no tunnelling), its
    /// method and, in contact range, its events.
    fn plan_segment(&self, ranger_next: Option<f64>, (clr, vrel): (f64, f64)) -> Segment {
        let (tr, mode, choice) = (&self.tr, &self.model.mode, &self.choice);
        let (t, t_end, t_release, thin) = (self.t, self.t_end, self.t_release, self.thin);
        let mut t_next = t_end;
        if let Some(tr_rel) = t_release {
            if tr_rel > t + 1e-12 * self.model.p.scale.time {
                t_next = t_next.min(tr_rel);
            }
        }
        if let Some(tm) = ranger_next {
            t_next = t_next.min(tm);
        }
        // Every time, step and length of the rules below is in the trap's own units (L, T:
        // [`super::scaling`]), so a Froude copy runs the same plan scaled; the prototype's
        // units are exactly 1.
        let u = self.model.p.scale;
        let eps = 1e-9 * u.time;
        let mut dt_max = 0.05 * u.time;
        // Quiescent: released more than `t_quiet_after_release` ago (the larger of 1 T and
        // twice the trap's pendulum closure time, so a trap that closes slowly, as the full
        // scale trap does in 2.76 s, closes and lands before it) and no new contact for 0.5 T.
        // Then the stiff modes (wires, resting contacts, friction ramps), not the motion,
        // would bound an explicit step: BDF takes over, with steps up to 50 ms T (the DAQ
        // interpolates 25 samples per step; for the ~1 Hz swing of the hanging trap and
        // payload the error of that linear interpolation, (ωh)²/8, is ~1 % of a swing
        // amplitude of hundredths of a g: below the sensor noise).
        let last_onset = tr
            .impacts
            .last()
            .map_or(f64::NEG_INFINITY, |i| i.t_s)
            .max(tr.last_stop_onset);
        let (after_release, after_onset) = (self.t_quiet_after_release, 0.5 * u.time);
        let quiet = self.opts.quiet_phase
            && tr.released
            && t_release.is_some_and(|tr_rel| t >= tr_rel + after_release - eps)
            && t >= last_onset + after_onset - eps;
        let use_bdf = choice.use_bdf(quiet, t);
        let method = if use_bdf { Method::Bdf } else { Method::Rkf45 };
        if !quiet && self.opts.quiet_phase {
            if let Some(tr_rel) = t_release {
                let t_quiet = (tr_rel + after_release).max(last_onset + after_onset);
                if t_quiet > t + eps {
                    t_next = t_next.min(t_quiet);
                }
            }
        }
        let vmin = 1e-6 * u.speed();
        if quiet {
            let cap = 0.25 * thin / vrel.max(vmin);
            dt_max = cap.clamp(1e-6 * u.time, 0.05 * u.time);
            t_next = t_next.min(t + u.time);
        } else if mode.contact {
            let cap = 0.25 * thin / vrel.max(vmin);
            dt_max = cap.clamp(1e-6 * u.time, 0.01 * u.time);
            t_next = t_next.min(t + 0.1 * u.time);
        } else if mode.payload_active && clr.is_finite() {
            // Conservative advancement: the payload cannot close the gap to MARGIN/2 before.
            let gap = (clr - MARGIN * u.len / 2.0).max(0.0);
            let seg = (gap / vrel.max(vmin)).max(1e-4 * u.time);
            t_next = t_next.min(t + seg);
            dt_max = 0.05 * u.time;
        }
        if t_next <= t {
            t_next = (t + eps).min(t_end);
        }
        // Quiet phase: tolerances x100. No impact is to be resolved there, and the error this
        // allows (1e-5 in L, L/T) is far below what the DAQ can see (its noise is 0.01 g).
        let relax = if quiet { 100.0 } else { 1.0 };
        // In contact range (and not quiet), the contact onsets and releases and the
        // interlock are located as events on the integrator's dense output; the interlock is
        // terminal, so its latch engages exactly there.
        let events = if mode.contact && !quiet {
            Some(EventPlan {
                a_min: tr.probe_model.p.a_min,
                interlock: [
                    tr.released && tr.a_hit.is_none(),
                    tr.released && tr.b_hit.is_none(),
                ],
            })
        } else {
            None
        };
        Segment {
            t_next,
            dt_max,
            method,
            quiet,
            relax,
            events,
        }
    }

    /// The shot's result: the work, the outcome, the record, the stages and the peaks.
    fn finish(mut self, draw: &ShotDraw) -> ShotResult {
        let (tr, mut work) = (&mut self.tr, self.work);
        let p = &self.model.p;
        work.rhs_evals = self.model.rhs_count;
        work.steps_per_second = std::mem::take(&mut tr.steps_hist);
        let cancelled = tr.cancelled;
        let failure = tr.failure.take();
        if failure.is_none() {
            tr.daq.finish();
        }
        // --- Outcome.
        let truth = tr.truth.clone();
        let final_probe = tr.prev.as_ref().map(|x| x.3.clone());
        let outcome = outcome(
            p,
            &truth,
            final_probe.as_deref(),
            failure.is_some(),
            cancelled,
            self.landed,
        );
        // --- Peaks and stages.
        let rec = std::mem::replace(
            &mut tr.daq.record,
            Record {
                rate_hz: 0.0,
                present: vec![],
                values: vec![],
            },
        );
        let stages = detect(&rec, &StageThresholds::default().scaled(p.scale.time));
        let impacts = std::mem::take(&mut tr.impacts);
        let peaks = peaks(tr, &rec, &self.present, &impacts, &truth, self.t_sep);
        ShotResult {
            draw: draw.clone(),
            outcome,
            truth,
            impacts,
            peaks,
            stages,
            ranger: self.ranger.log,
            work,
            failure,
            record: if self.opts.keep_record {
                Some(rec)
            } else {
                None
            },
            present: self.present,
            boom_m_yield: p.boom_m_yield,
            boom_m_plastic: p.boom_m_plastic,
            boom_ei: p.boom_ei,
            cancelled,
            final_state: self.y.to_vec(),
            final_mode: Some(self.model.mode),
        }
    }
}

/// The most integration segments of one shot (a guard against contact chatter at the
/// no-tunnelling step cap).
const MAX_SEGMENTS: u64 = 2_000_000;

/// Why the shot ended as it did, from the model's event times and the final state.
fn outcome(
    p: &Params,
    truth: &Truth,
    final_probe: Option<&Probe>,
    failed: bool,
    cancelled: bool,
    landed: bool,
) -> Outcome {
    // Closed: the half-sides within the latch's play of the interlock (plus 5 mm for the
    // mounts' give): the play scales with the trap, a fixed 1 cm would not.
    let closed_tol = p.latch_play + 0.005 * p.scale.len;
    let captured_at_end = !failed
        && !landed
        && final_probe.is_some_and(|pb| {
            pb.knob_above_plates > 0.0
                && (pb.a - p.a_min) < closed_tol
                && (pb.b - p.a_min) < closed_tol
                && pb
                    .boom_at_plates
                    .is_some_and(|(bx, by)| bx.abs() < pb.a && by.abs() < pb.b)
        });
    if failed || cancelled {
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
    }
}

/// The shot's peak readings: per channel over the record (true, and as sampled from when
/// each channel's source moved), the record's peak's cause, and the windowed peaks of the
/// boom's hits before the first interlock, of the closure and of the knob's landing.
fn peaks(
    tr: &Tracker,
    rec: &Record,
    present: &[usize],
    impacts: &[Impact],
    truth: &Truth,
    t_sep: f64,
) -> Peaks {
    let mut peaks = Peaks::default();
    for c in 0..9 {
        peaks.true_g[c] = tr.peaks_true[c].peak;
        peaks.true_t_s[c] = tr.peaks_true[c].t_peak;
    }
    let rate = rec.rate_hz;
    // The DAQ's span starts where the one-pole filter has forgotten what came before the
    // true peak's span (to 1e-3: ln(1000) time constants), as the true peak's does: the
    // launcher's stroke (about 200 g for 1 s at the full scale's 63 m/s) is not in the true
    // payload peak, and its filtered tail read 70.5 g against a true 9.6 g at full scale.
    let bw = tr.sc.sensors.bandwidth_hz;
    let memory = if bw > 0.0 {
        1000f64.ln() / (std::f64::consts::TAU * bw)
    } else {
        0.0
    };
    for c in 0..9 {
        let from = if c < 6 { tr.node_from } else { t_sep } + memory;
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
    let win = |w: &[(f64, f64)]| peak_set(&tr.history, &tr.causes, rec, present, w);
    // Window margins in the trap's time unit (2, 4, 10 and 30 ms for the prototype).
    let tu = tr.probe_model.p.scale.time;
    let (ms2, ms4, ms10, ms30) = (0.002 * tu, 0.004 * tu, 0.01 * tu, 0.03 * tu);
    // Boom hits before the first interlock, their windows clipped short of it.
    let before: Vec<(f64, f64)> = impacts
        .iter()
        .filter(|i| i.t_s < t_interlock - ms4)
        .map(|i| (i.t_s - ms2, (i.t_end_s + ms10).min(t_interlock - ms2)))
        .collect();
    let landing: Vec<(f64, f64)> = impacts
        .iter()
        .filter(|i| i.t_s >= t_closed && i.payload_part == "knob")
        .map(|i| (i.t_s - ms2, i.t_end_s + ms10))
        .collect();
    let t_rec_peak = present
        .iter()
        .filter(|&&c| c < 6)
        .map(|&c| (peaks.true_g[c], peaks.true_t_s[c]))
        .fold((0.0, f64::NAN), |m, x| if x.0 > m.0 { x } else { m })
        .1;
    if t_rec_peak.is_finite() {
        peaks.record_cause = cause_at(&tr.history, &tr.causes, present, t_rec_peak);
    }
    peaks.impacts = win(&before);
    peaks.landing = win(&landing);
    peaks.closure = if t_closed.is_finite() {
        win(&[(t_interlock - ms2, t_closed + ms30)])
    } else {
        PeakSet::default()
    };
    peaks
}
