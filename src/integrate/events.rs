//! Event location: the times where user functions `g_k(t, y)` cross zero, found on the dense
//! output of each accepted step (see [`dense`](super::dense)), with a direction filter and an
//! optional stop ("terminal" event) exactly at the event.
//!
//! Typical uses: closest approach of two bodies (`g = d/dt |Δr|² = 2 Δr·Δv`,
//! [`Direction::Rising`]: a minimum of the distance), impact (`g` = gap,
//! [`Direction::Falling`], terminal), release of a contact (`g` = contact force,
//! [`Direction::Falling`], terminal).
//!
//! Per accepted step `[t_prev, t]`:
//! 1. **Detection.** `g` is evaluated at the step end (exact state) and, with
//!    [`EventSet::samples_per_step`] = m > 1, on the interpolant at the `m - 1` interior
//!    points `t_prev + j h/m`. A crossing of event k in a sub-interval `[a, b]` is
//!    `g(a) < 0 <= g(b)` (rising) or `g(a) > 0 >= g(b)` (falling); a zero exactly at a sample
//!    belongs to the sub-interval that ends there, so it is reported once.
//!    *Guard against an even number of roots*: two crossings inside one sub-interval leave
//!    the sign unchanged and are **not seen**. Choose m so that `h/m` is shorter than the
//!    shortest time between two zeros of any `g_k` (for closest approach: between two
//!    extrema of the distance). m = 1 (the default) checks the step ends only.
//! 2. **Root.** Each crossing that passes the direction filter is located on
//!    `τ -> g_k(τ, u(τ))` (`u` the interpolant) by the one bracketing root finder,
//!    [`crate::signal::find_root`] (Anderson-Björck regula falsi, bracketing throughout,
//!    with the safeguards of its docs: at most 3 log2(h / t_tol) evaluations, superlinear on
//!    simple roots), stopping on the bracket width only. It stops when the bracket
//!    `[lo, hi]` is at most the event's `t_tol_s` wide and reports `t = hi`, the end *past*
//!    the crossing: the true zero of `g_k(τ, u(τ))` lies in `[t - t_tol_s, t]` and
//!    `g_k(t, y(t))` already has the post-crossing sign (or is 0). A NaN of `g` inside the
//!    bracket is an error ([`IntegrateError::EventNotLocated`]), not an event.
//! 3. **Order.** Hits of one sub-interval are sorted by time (ties by event index) and
//!    reported in that order; a terminal hit ends the run: later hits are dropped (they are
//!    not reached), the observer sees the step cut at the event, and `y` holds the
//!    interpolated state there, so the caller can change the model and continue from
//!    `(t, y)`.
//!
//! **Restart.** Because a terminal hit is reported on the post-crossing side, a run continued
//! from it starts with `g_k` already past the zero: the same crossing is not found again. As
//! a second guard, a crossing located within `t_tol_s` of `t0` is not reported (it is the
//! event the previous run stopped at, or the initial state sits on the event surface), and a
//! `g_k(t0) = 0` exactly starts no crossing. The restart state is the interpolated one: its
//! error is the interpolant's local error `O(h^{p*+1})` (module table of `dense`), which for
//! every method is of the size of the method's global error.
//!
//! **Any dense-output source.** Steps 1-3 are the [`Locator`], which searches any
//! [`DenseStep`] ("the state at t within the last step"): the generic drivers' [`Step`], a
//! part of one ([`Within`], e.g. a search window), or a fused kernel's own interpolant.
//! [`integrate_events`] adds the terminal cut and the observer on top of it.
//!
//! Accuracy of a hit time: `t_tol_s` on the interpolant's `g`, plus the state error there
//! (global error + interpolant error) divided by `|dg/dt|` at the crossing.
//!
//! Closest approach of a tether tip to a payload (state: tip `r, v`, then payload `r, v`):
//!
//! ```
//! # use std::ops::ControlFlow;
//! # use mxer::integrate::{integrate_events, Direction, Event, EventSet, IntegratorConfig, Method, OdeSystem};
//! # struct Free; // two force-free bodies, for the example
//! # impl OdeSystem for Free {
//! #     fn dim(&self) -> usize { 12 }
//! #     fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
//! #         for b in [0, 6] { for i in 0..3 { d[b + i] = y[b + 3 + i]; d[b + 3 + i] = 0.0; } }
//! #     }
//! # }
//! # let mut sys = Free;
//! # let mut y = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 50.0, 10.0, 0.0, -1.0, 0.0, 0.0];
//! // g = d/dt |Δr|^2 = 2 Δr·Δv; a rising zero is a minimum of the distance
//! let mut g = |_t: f64, y: &[f64], out: &mut [f64]| {
//!     out[0] = 2.0 * (0..3).map(|i| (y[6 + i] - y[i]) * (y[9 + i] - y[3 + i])).sum::<f64>();
//! };
//! let mut events = EventSet::new(vec![Event::new(Direction::Rising, 1e-6)], &mut g);
//! let cfg = IntegratorConfig::new(Method::Rk78, 1.0).with_tolerances(1e-10, 1e-6);
//! let run = integrate_events(&mut sys, &cfg, 0.0, &mut y, 600.0, &mut events,
//!                            &mut |_| ControlFlow::Continue(()))?;
//! for hit in &run.hits {
//!     let d = (0..3).map(|i| (hit.y[6 + i] - hit.y[i]).powi(2)).sum::<f64>().sqrt();
//!     println!("closest approach {d:.3} m at t = {:.6} s", hit.t);
//! }
//! # assert_eq!(run.hits.len(), 1);
//! # assert!((run.hits[0].t - 25.0).abs() < 2e-6);
//! # Ok::<(), mxer::integrate::IntegrateError>(())
//! ```

use std::ops::ControlFlow;

use serde::{Deserialize, Serialize};

use super::dense::Step;
use super::{check_inputs, integrate_dense, IntegrateError, IntegratorConfig, OdeSystem, Stats};
use crate::signal::{find_root, RootError, RootTol};
use crate::validate::{Checker, Validate};

/// "The state at `t` within the last step": any dense-output source the event locator
/// ([`Locator`]) can search, so the generic drivers ([`Step`]), a fused kernel or an
/// ensemble lane (a cubic Hermite from its stages) share one event location.
///
/// Contract: `eval(t0())` and `eval(t1())` are the step's end states (exactly, as
/// [`Step::interpolate`] gives them); inside, the interpolant of the source, of order
/// [`Step::order`] for the generic drivers.
pub trait DenseStep {
    /// Start of the step, s.
    fn t0(&self) -> f64;
    /// End of the step, s.
    fn t1(&self) -> f64;
    /// The state at `t` in `[t0, t1]` into `out` (length = state dimension).
    fn eval(&self, t: f64, out: &mut [f64]);
}

impl DenseStep for Step<'_> {
    fn t0(&self) -> f64 {
        self.t_prev
    }
    fn t1(&self) -> f64 {
        self.t
    }
    fn eval(&self, t: f64, out: &mut [f64]) {
        self.interpolate(t, out);
    }
}

/// A part `[t0, t1]` of a dense step (e.g. the part of a step inside a search window).
#[derive(Clone, Copy)]
pub struct Within<'s, D: ?Sized> {
    pub step: &'s D,
    pub t0: f64,
    pub t1: f64,
}

impl<D: DenseStep + ?Sized> DenseStep for Within<'_, D> {
    fn t0(&self) -> f64 {
        self.t0
    }
    fn t1(&self) -> f64 {
        self.t1
    }
    fn eval(&self, t: f64, out: &mut [f64]) {
        self.step.eval(t, out);
    }
}

/// Which zero crossings of `g` count. A hit's own direction is `Rising` or `Falling`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Direction {
    /// `g` goes from negative to zero or positive.
    Rising,
    /// `g` goes from positive to zero or negative.
    Falling,
    /// Both.
    Either,
}

impl Direction {
    fn accepts(self, crossing: Direction) -> bool {
        self == Direction::Either || self == crossing
    }
}

/// One event function's settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Event {
    /// Crossings to report.
    pub direction: Direction,
    /// Stop the integration at the first reported crossing. Default false.
    #[serde(default)]
    pub terminal: bool,
    /// Time tolerance of the root, s: the reported time is at most this much after the zero
    /// of `g` on the interpolant (and never before it). Too large: event times that coarse;
    /// too small (below round-off of `t`, ~1e-16 |t|): more iterations, no more accuracy.
    pub t_tol_s: f64,
}

impl Event {
    /// A non-terminal event.
    pub fn new(direction: Direction, t_tol_s: f64) -> Self {
        Self {
            direction,
            terminal: false,
            t_tol_s,
        }
    }

    /// A terminal event: the run stops at its first reported crossing.
    pub fn terminal(direction: Direction, t_tol_s: f64) -> Self {
        Self {
            direction,
            terminal: true,
            t_tol_s,
        }
    }
}

impl Validate for Event {
    fn validate(&self, c: &mut Checker) {
        c.positive("t_tol_s", self.t_tol_s, "s");
    }
}

/// An event function set `g(t, y, out)`: writes `g_k(t, y)` into `out[k]`.
pub type EventFn<'g> = dyn FnMut(f64, &[f64], &mut [f64]) + 'g;

/// The event functions of a run: `g(t, y, out)` writes `g_k(t, y)` into `out[k]` for every
/// `k < events.len()`. `g` must be a function of `(t, y)` only (it is evaluated on
/// interpolated states, in no particular order); if it needs model parameters, let it own a
/// copy of them.
pub struct EventSet<'g> {
    /// One entry per event function, in the order of `g`'s output.
    pub events: Vec<Event>,
    /// Sign checks per step (>= 1): the step end, plus `samples_per_step - 1` interior points
    /// on the interpolant. Default 1. More catches pairs of roots within one step (see the
    /// module docs) at the cost of one interpolation and one `g` call per extra point.
    pub samples_per_step: u32,
    /// The event functions.
    pub g: &'g mut EventFn<'g>,
}

impl<'g> EventSet<'g> {
    /// Events checked at the step ends only.
    pub fn new(events: Vec<Event>, g: &'g mut EventFn<'g>) -> Self {
        Self {
            events,
            samples_per_step: 1,
            g,
        }
    }

    /// Same set with `m` sign checks per step.
    pub fn with_samples_per_step(mut self, m: u32) -> Self {
        self.samples_per_step = m;
        self
    }
}

impl Validate for EventSet<'_> {
    fn validate(&self, c: &mut Checker) {
        for (i, e) in self.events.iter().enumerate() {
            c.at(&format!("events[{i}]"), |c| e.validate(c));
        }
        if self.samples_per_step == 0 {
            c.fail(
                "samples_per_step",
                "is 0",
                "an integer >= 1",
                "1 checks the step ends only; more also catches two roots within one step",
            );
        }
    }
}

/// One located zero crossing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EventHit {
    /// Index of the event in [`EventSet::events`].
    pub event: usize,
    /// Time of the crossing, s (within `t_tol_s` after the zero of `g` on the interpolant).
    pub t: f64,
    /// `Rising` or `Falling`.
    pub direction: Direction,
    /// Interpolated state at `t`.
    pub y: Vec<f64>,
}

/// Outcome of [`integrate_events`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EventRun {
    /// Work counters (including the interpolants' extra stages).
    pub stats: Stats,
    /// Time reached: `t_end`, the time of the terminal hit, or the step end where the
    /// observer stopped the run.
    pub t: f64,
    /// Every reported crossing, in time order.
    pub hits: Vec<EventHit>,
    /// The terminal event that stopped the run, if one did (its hit is the last of `hits`).
    pub stopped_by: Option<usize>,
}

/// Most root-finder evaluations per crossing: above the `3 log2(h / t_tol) + 3` that
/// [`find_root`]'s safeguard guarantees (bisection alone needs log2(h / t_tol), ~60 for
/// h = 1e6 s and t_tol = 1e-12 s), so only a bracket at round-off of `t` ends the search.
const MAX_ROOT_ITER: usize = 200;

/// The event locator over any dense-output source (steps 1-3 of the module docs, the
/// terminal cut excepted, which belongs to the driver): the event functions' values at the
/// last sample, so consecutive [`Locator::step`] calls see every sign change once.
pub struct Locator {
    specs: Vec<Event>,
    samples: u32,
    /// A crossing located within `t_tol_s` of this time is not reported (restart guard).
    guard_t: f64,
    g_left: Vec<f64>,
    g_right: Vec<f64>,
    g_tmp: Vec<f64>,
    ybuf: Vec<f64>,
    found: Vec<(f64, usize, Direction)>,
}

impl Locator {
    /// A locator for `specs` with `samples_per_step` sign checks per step (>= 1), on states
    /// of length `dim`. Call [`Locator::start`] before the first step.
    pub fn new(specs: Vec<Event>, samples_per_step: u32, dim: usize) -> Self {
        let m = specs.len();
        Self {
            specs,
            samples: samples_per_step.max(1),
            guard_t: f64::NEG_INFINITY,
            g_left: vec![0.0; m],
            g_right: vec![0.0; m],
            g_tmp: vec![0.0; m],
            ybuf: vec![0.0; dim],
            found: Vec::with_capacity(m),
        }
    }

    /// Same locator, not reporting crossings within `t_tol_s` after `t` (the restart guard
    /// of the module docs: a run continued from a terminal event).
    pub fn with_restart_guard(mut self, t: f64) -> Self {
        self.guard_t = t;
        self
    }

    /// The event functions' values at the search's start `(t, y)`.
    pub fn start<G>(&mut self, t: f64, y: &[f64], g: &mut G)
    where
        G: FnMut(f64, &[f64], &mut [f64]) + ?Sized,
    {
        g(t, y, &mut self.g_left);
    }

    /// Locate the crossings inside `step` (which starts where the previous one ended, or at
    /// [`Locator::start`]) and push them onto `hits` in time order. Returns the first
    /// terminal hit `(t, event)`, after which nothing is pushed (the step's later crossings
    /// are not reached). Errors: [`IntegrateError::EventNotLocated`] when a bracketed
    /// crossing cannot be located (NaN of `g` or of the interpolant inside the bracket).
    pub fn step<D, G>(
        &mut self,
        step: &D,
        g: &mut G,
        hits: &mut Vec<EventHit>,
    ) -> Result<Option<(f64, usize)>, IntegrateError>
    where
        D: DenseStep + ?Sized,
        G: FnMut(f64, &[f64], &mut [f64]) + ?Sized,
    {
        let Locator {
            specs,
            samples,
            guard_t,
            g_left,
            g_right,
            g_tmp,
            ybuf,
            found,
        } = self;
        let samples = *samples;
        let (t_prev, t_end) = (step.t0(), step.t1());
        let h = t_end - t_prev;
        let mut ta = t_prev;
        let mut stop: Option<(f64, usize)> = None;
        for j in 1..=samples {
            let tb = if j == samples {
                t_end
            } else {
                t_prev + h * (j as f64 / samples as f64)
            };
            step.eval(tb, ybuf);
            g(tb, ybuf, g_right);
            found.clear();
            for (k, spec) in specs.iter().enumerate() {
                let (gl, gr) = (g_left[k], g_right[k]);
                let crossing = if gl < 0.0 && gr >= 0.0 {
                    Direction::Rising
                } else if gl > 0.0 && gr <= 0.0 {
                    Direction::Falling
                } else {
                    continue;
                };
                if !spec.direction.accepts(crossing) {
                    continue;
                }
                let tol = spec.t_tol_s;
                let root = find_root(
                    |tau| {
                        step.eval(tau, ybuf);
                        g(tau, ybuf, g_tmp);
                        Ok(g_tmp[k])
                    },
                    ta,
                    gl,
                    tb,
                    gr,
                    RootTol {
                        x_tol: tol,
                        f_tol: 0.0,
                        max_evals: MAX_ROOT_ITER,
                    },
                )
                .map_err(|cause: RootError| IntegrateError::EventNotLocated {
                    event: k,
                    t_lo: ta,
                    t_hi: tb,
                    cause,
                })?;
                let th = root.x;
                if th - *guard_t <= tol {
                    continue; // the event the previous leg stopped at (restart guard)
                }
                found.push((th, k, crossing));
            }
            g_left.copy_from_slice(g_right);
            // (t, k) is a total order (k unique): the unstable sort is exact and allocation-free
            found.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(th, k, crossing) in found.iter() {
                if stop.is_some_and(|(ts, _)| th > ts) {
                    break; // after the terminal event: never reached
                }
                let mut yh = vec![0.0; ybuf.len()];
                step.eval(th, &mut yh);
                hits.push(EventHit {
                    event: k,
                    t: th,
                    direction: crossing,
                    y: yh,
                });
                if specs[k].terminal && stop.is_none() {
                    stop = Some((th, k));
                }
            }
            if stop.is_some() {
                return Ok(stop);
            }
            ta = tb;
        }
        Ok(None)
    }
}

/// [`integrate_dense`] with event location (see the module docs). `observer` is called after
/// every accepted step, after the step's events were located; a step cut by a terminal event
/// is passed cut at the event time. On return `y` holds the state at [`EventRun::t`].
///
/// Errors are those of [`integrate_dense`], plus [`IntegrateError::InvalidConfig`] for an
/// invalid [`EventSet`] (field paths `events[k].t_tol_s`, `samples_per_step`) and
/// [`IntegrateError::EventNotLocated`] for a crossing whose `g` is NaN inside its bracket.
/// On an error the hits found before it are lost and `y` holds the last accepted state.
pub fn integrate_events(
    sys: &mut dyn OdeSystem,
    cfg: &IntegratorConfig,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    events: &mut EventSet<'_>,
    observer: &mut dyn FnMut(&Step) -> ControlFlow<()>,
) -> Result<EventRun, IntegrateError> {
    check_inputs(sys, cfg, t0, y, t_end)?;
    let mut c = Checker::new();
    events.validate(&mut c);
    if !c.is_ok() {
        return Err(IntegrateError::InvalidConfig(c.violations));
    }
    let n = y.len();
    let EventSet {
        events: specs,
        samples_per_step,
        g,
    } = events;
    let mut loc = Locator::new(specs.clone(), *samples_per_step, n).with_restart_guard(t0);
    let mut y_stop = vec![0.0; n];
    let mut hits: Vec<EventHit> = Vec::new();
    let mut stop: Option<(f64, usize)> = None;
    let mut failed: Option<IntegrateError> = None;
    loc.start(t0, y, &mut **g);

    let (stats, t) = integrate_dense(sys, cfg, t0, y, t_end, &mut |step: &Step| match loc
        .step(step, &mut **g, &mut hits)
    {
        Err(e) => {
            failed = Some(e);
            ControlFlow::Break(())
        }
        Ok(Some((ts, k))) => {
            stop = Some((ts, k));
            step.interpolate(ts, &mut y_stop);
            let _ = observer(&step.cut(ts, &y_stop));
            ControlFlow::Break(())
        }
        Ok(None) => observer(step),
    })?;
    if let Some(e) = failed {
        return Err(e);
    }

    if let Some((ts, k)) = stop {
        y.copy_from_slice(&y_stop);
        return Ok(EventRun {
            stats,
            t: ts,
            hits,
            stopped_by: Some(k),
        });
    }
    Ok(EventRun {
        stats,
        t,
        hits,
        stopped_by: None,
    })
}
