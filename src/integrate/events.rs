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
//!    `τ -> g_k(τ, u(τ))` (`u` the interpolant) by the Anderson-Björck variant of regula
//!    falsi (N. Anderson & Å. Björck, "A new high order method of regula falsi type for
//!    computing a root of an equation", BIT 13 (1973) 253-264), bracketing throughout, with
//!    two safeguards: the iterate is kept at least `t_tol/2` inside the bracket (so a
//!    one-sided convergence still shrinks the bracket below `t_tol`, as in the root finder of
//!    SUNDIALS CVODE), and a bisection after two iterations that did not halve the bracket
//!    (so at most 3 log2(h / t_tol) evaluations, superlinear on simple roots). It
//!    stops when the bracket `[lo, hi]` is at most the event's `t_tol_s` wide and reports
//!    `t = hi`, the end *past* the crossing: the true zero of `g_k(τ, u(τ))` lies in
//!    `[t - t_tol_s, t]` and `g_k(t, y(t))` already has the post-crossing sign (or is 0).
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
use crate::validate::{Checker, Validate};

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

/// Most root-finder iterations per crossing (bisection alone needs log2(h / t_tol), ~60 for
/// h = 1e6 s and t_tol = 1e-12 s).
const MAX_ROOT_ITER: usize = 200;

/// [`integrate_dense`] with event location (see the module docs). `observer` is called after
/// every accepted step, after the step's events were located; a step cut by a terminal event
/// is passed cut at the event time. On return `y` holds the state at [`EventRun::t`].
///
/// Errors are those of [`integrate_dense`], plus [`IntegrateError::InvalidConfig`] for an
/// invalid [`EventSet`] (field paths `events[k].t_tol_s`, `samples_per_step`). On an error the
/// hits found before it are lost and `y` holds the last accepted state.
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
    let specs: &[Event] = specs;
    let samples = *samples_per_step;
    let m = specs.len();
    let mut g_left = vec![0.0; m];
    let mut g_right = vec![0.0; m];
    let mut g_tmp = vec![0.0; m];
    let mut ybuf = vec![0.0; n];
    let mut y_stop = vec![0.0; n];
    let mut found: Vec<(f64, usize, Direction)> = Vec::with_capacity(m);
    let mut hits: Vec<EventHit> = Vec::new();
    let mut stop: Option<(f64, usize)> = None;
    g(t0, y, &mut g_left);

    let (stats, t) = integrate_dense(sys, cfg, t0, y, t_end, &mut |step: &Step| {
        let h = step.t - step.t_prev;
        let mut ta = step.t_prev;
        for j in 1..=samples {
            let tb = if j == samples {
                g(step.t, step.y, &mut g_right);
                step.t
            } else {
                let tb = step.t_prev + h * (j as f64 / samples as f64);
                step.interpolate(tb, &mut ybuf);
                g(tb, &ybuf, &mut g_right);
                tb
            };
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
                let th = locate(
                    |tau| {
                        step.interpolate(tau, &mut ybuf);
                        g(tau, &ybuf, &mut g_tmp);
                        g_tmp[k]
                    },
                    ta,
                    gl,
                    tb,
                    gr,
                    tol,
                );
                if th - t0 <= tol {
                    continue; // the event the previous leg stopped at (restart guard)
                }
                found.push((th, k, crossing));
            }
            g_left.copy_from_slice(&g_right);
            // (t, k) is a total order (k unique): the unstable sort is exact and allocation-free
            found.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for &(th, k, crossing) in found.iter() {
                if stop.is_some_and(|(ts, _)| th > ts) {
                    break; // after the terminal event: never reached
                }
                let mut yh = vec![0.0; n];
                step.interpolate(th, &mut yh);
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
            if let Some((ts, _)) = stop {
                step.interpolate(ts, &mut y_stop);
                let _ = observer(&step.cut(ts, &y_stop));
                return ControlFlow::Break(());
            }
            ta = tb;
        }
        observer(step)
    })?;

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

/// A zero of `phi` in `[ta, tb]`, given `phi(ta) = ga != 0` and `phi(tb) = gb` of the other
/// sign or zero: the right end of a bracket at most `tol` wide (Anderson-Björck regula falsi
/// with the safeguards of the module docs). Exact zeros are returned as found.
pub(crate) fn locate(
    mut phi: impl FnMut(f64) -> f64,
    ta: f64,
    ga: f64,
    tb: f64,
    gb: f64,
    tol: f64,
) -> f64 {
    if gb == 0.0 {
        return tb;
    }
    let lo_positive = ga > 0.0;
    let (mut lo, mut hi) = (ta, tb);
    // values used by the secant (the retained end's value is scaled by Anderson-Björck)
    let (mut flo, mut fhi) = (ga, gb);
    // which end moved last: -1 lo, +1 hi, 0 none yet
    let mut last = 0i8;
    // safeguard: a bisection after two iterations that did not halve the bracket, so the
    // bracket at least halves every three iterations
    let mut w_ref = hi - lo;
    let mut slow = 0u8;
    let mut bisect = false;
    for _ in 0..MAX_ROOT_ITER {
        let w = hi - lo;
        if w <= tol {
            break;
        }
        let mut c = if bisect {
            lo + 0.5 * w
        } else {
            hi - fhi * (w / (fhi - flo))
        };
        if !c.is_finite() {
            c = lo + 0.5 * w;
        }
        let margin = 0.5 * tol;
        c = c.clamp(lo + margin, hi - margin);
        if c <= lo || c >= hi {
            break; // no representable time strictly inside: the bracket is at round-off of t
        }
        let gc = phi(c);
        if gc == 0.0 {
            return c;
        }
        if gc.is_nan() {
            // the interpolant or g failed inside the bracket: report the bracket's far end
            return hi;
        }
        if (gc > 0.0) == lo_positive {
            // zero in (c, hi]: lo moves; a second move in a row scales the retained end
            if last == -1 {
                let f = 1.0 - gc / flo;
                fhi *= if f > 0.0 { f } else { 0.5 };
            }
            lo = c;
            flo = gc;
            last = -1;
        } else {
            if last == 1 {
                let f = 1.0 - gc / fhi;
                flo *= if f > 0.0 { f } else { 0.5 };
            }
            hi = c;
            fhi = gc;
            last = 1;
        }
        if hi - lo <= 0.5 * w_ref {
            w_ref = hi - lo;
            slow = 0;
        } else {
            slow += 1;
        }
        bisect = slow >= 2;
    }
    hi
}

#[cfg(test)]
mod tests {
    use super::locate;

    /// Bracket invariant and width on roots of known position, including one-sided
    /// convergence (a convex function, where plain regula falsi never moves one end).
    #[test]
    fn locate_brackets_within_tolerance() {
        let cases: [(&dyn Fn(f64) -> f64, f64); 4] = [
            (&|t: f64| t - 0.3, 0.3),
            (&|t: f64| t.exp() - 2.0, 2f64.ln()),
            (&|t: f64| (t - 0.999).powi(3), 0.999),
            (
                &|t: f64| -(t * t * t * t * t * t * t * t * t * t) + 1e-10,
                0.1,
            ),
        ];
        for (f, root) in cases {
            for tol in [1e-3, 1e-8, 1e-13] {
                let mut calls = 0;
                let t = locate(
                    |x| {
                        calls += 1;
                        f(x)
                    },
                    0.0,
                    f(0.0),
                    1.0,
                    f(1.0),
                    tol,
                );
                assert!(
                    t >= root - 1e-15 && t <= root + tol + 1e-15,
                    "root {root}, tol {tol}: got {t}"
                );
                // the safeguard halves the bracket at least every 3 calls
                let bis = (1.0 / tol).log2().ceil() as i32;
                assert!(
                    calls <= 3 * bis + 3,
                    "root {root}, tol {tol}: {calls} calls"
                );
            }
            // a tolerance below round-off of t stops at adjacent floats, the zero inside
            let t = locate(f, 0.0, f(0.0), 1.0, f(1.0), 1e-300);
            assert!(
                (t - root).abs() <= 4.0 * f64::EPSILON,
                "root {root}: got {t} at tol 1e-300"
            );
        }
    }

    /// Superlinear on a simple root: far fewer calls than bisection.
    #[test]
    fn locate_is_fast_on_simple_roots() {
        let mut calls = 0;
        let t = locate(
            |x: f64| {
                calls += 1;
                x.exp() - 2.0
            },
            0.0,
            -1.0,
            1.0,
            1f64.exp() - 2.0,
            1e-13,
        );
        assert!(t >= 2f64.ln() && t <= 2f64.ln() + 1e-13);
        // bisection: 44 calls
        assert!(calls <= 12, "{calls} calls");
    }
}
