//! Dense output: a continuous extension of every accepted step, so a caller can evaluate the
//! solution anywhere inside the step (for plotting, for event location, for closest
//! approach) without shortening the steps.
//!
//! | method | interpolant on `[t_prev, t]`                                   | order p* | extra rhs |
//! |--------|----------------------------------------------------------------|----------|-----------|
//! | RK4    | cubic Hermite through `y0, f0, y1, f1` (stage form)            | 3        | 0         |
//! | RK6    | continuous extension, 1 bootstrapped stage at `θ = 1/2`        | 5        | 1, lazy   |
//! | RKF45  | free continuous extension from the 6 stages + FSAL             | 4        | 0         |
//! | RK78   | continuous extension, 5 bootstrapped stages                    | 7        | 5, lazy   |
//! | ABM4   | cubic Hermite through `y0, f0, y1, f1`                         | 3        | 0         |
//! | BDF    | the method's own backward-difference polynomial of order q     | q (1..5) | 0         |
//!
//! "Order p*" means a local error `O(h^{p*+1})` at every point of the step, against the exact
//! solution through `(t_prev, y_prev)`. A method of global order p needs `p* >= p - 1` to keep
//! its accuracy between the step ends (the interpolation error is then `O(h^p)`, like the
//! global error); every row has exactly `p* = p - 1` (RKF45 propagates its 5th-order
//! solution). A cubic Hermite would meet that for RK4 and ABM4 only: for RK6 and RK78 it
//! gives `O(h^4)` where the steps are accurate to `O(h^6)`, `O(h^8)`.
//!
//! * **Hermite cubic** (RK4, ABM4): `u(θ) = y0 + θ Δ + θ(1-θ)[(1-θ)(h f0 - Δ) - θ(h f1 - Δ)]`,
//!   `Δ = y1 - y0`; error `h^4 θ²(1-θ)²/4! y''''` for exact data (Hairer, Nørsett & Wanner,
//!   *Solving ODEs I*, section II.6). `f1 = f(t1, y1)` is the next step's first stage, so it
//!   is free (RK4: FSAL reuse; ABM4: the E of PECE).
//! * **Runge-Kutta continuous extensions** (RK6, RKF45, RK78): `u(θ) = y0 + h Σ b_i(θ) k_i`
//!   with polynomial weights `b_i(θ)` meeting Butcher's order conditions
//!   `Σ b_i(θ) Φ_i(t) = θ^ρ(t)/γ(t)` for every tree of order `<= p*` (HNW I, Theorem II.6.1).
//!   The stages are the method's own, the FSAL stage `f(t1, y1)`, and for RK6/RK78 extra
//!   stages evaluated on a lower-order extension ("bootstrapping": W. H. Enright, K. R.
//!   Jackson, S. P. Nørsett, P. G. Thomsen, "Interpolants for Runge-Kutta formulas", ACM TOMS
//!   12 (1986) 193-218). The free extensions of these stages stop at order 4 (RK6) and 5
//!   (RK78), one and two orders short, which is why the extra stages are worth their cost
//!   (RK6's is the "midpoint stage" of a quintic, in Runge-Kutta form). For RKF45 every free
//!   order-4 extension of its 6 + FSAL stages lies in a one-parameter family (the conditions
//!   have rank 6 in 7 weights at every θ), so any published free order-4 RKF45 interpolant
//!   on these stages is a member of it; order 5 is impossible without extra stages. Free
//!   parameters are fixed by least squares on the next order's error coefficients. The
//!   tables are derived by `tools/dense_coefficients.py` (exact rational arithmetic) into
//!   `dense_tables.rs`; the test suite re-checks every order condition. The extra stages are
//!   evaluated **lazily**, on the first [`Step::interpolate`] of a step, so steps nobody
//!   interpolates cost nothing (counted in [`Stats::rhs_evals`] when they happen).
//! * **BDF**: the interpolating polynomial the method itself carries, in backward-difference
//!   form `P(t1 + s h) = Σ_{k<=q} D_k Π_{j=1}^{k} (s + j - 1)/j`, `s ∈ [-1, 0]` (Shampine &
//!   Reichelt 1997, section 2.2; as SciPy's `BdfDenseOutput`). It interpolates `y_{n+1},
//!   y_n, ..., y_{n+1-q}` (at the current step size), error `O(h^{q+1})`.
//!
//! Size of the interpolation error: the leading (order p* + 1) error coefficients of the
//! RKF45 and RK78 extensions, maximised over θ, are 1.03 and 0.85 times those of the step's
//! own error estimate (the embedded difference the controller keeps below the tolerance;
//! 1/σ(t)-weighted tree residuals, computed with `dense_coefficients.py`'s machinery), so
//! their interior error is of the size of the accepted local error. The cubic Hermite's
//! midpoint error is `h^4/384 |y''''|` (tested against this closed form on RK4).
//!
//! Endpoints are exact: `interpolate(t_prev)` returns `y_prev` and `interpolate(t)` returns `y`
//! bit for bit. The FSAL reuse assumes what every integrator assumes: `rhs` is a function of
//! `(t, y)` only, so `integrate_dense` reaches the same step ends as `integrate`, bit for bit.
//!
//! Round-off: the weights are stored as monomial coefficients in θ; the largest coefficient
//! sum is 3.4e3 (RK78), so evaluation adds at most ~1e-12 relative error to the increment
//! `u(θ) - y0` (max over θ of `Σ_i |b_i(θ)|` is 1.5, 2.1, 1.4 for RK78, RK6, RKF45).

use std::cell::RefCell;
use std::fmt;
use std::ops::ControlFlow;

use super::rk::Tableau;
use super::{OdeSystem, Stats};

pub use super::dense_tables::{RK4_DENSE, RK6_DENSE, RKF45_DENSE, RKF78_DENSE};

/// Most stages of any table in `dense_tables.rs` (RK78: 13 + FSAL + 5 extra).
pub const MAX_DENSE_STAGES: usize = 19;

/// A continuous extension of an explicit Runge-Kutta method:
/// `u(θ) = y0 + h Σ_i b_i(θ) k_i`, `θ = (t - t_prev)/h ∈ [0, 1]`.
///
/// Stage order: the method's `s` stages `k_0..k_{s-1}`, then the FSAL stage
/// `k_s = f(t_prev + h, y1)`, then the extra stages
/// `k_{s+1+j} = f(t_prev + c_extra[j] h, y0 + h Σ_i a_extra[j][i] k_i)`.
#[derive(Debug)]
pub struct DenseRk {
    /// The method this extends.
    pub tab: &'static Tableau,
    /// Order p* of the extension: local error `O(h^{p*+1})` for every θ in `[0, 1]`.
    pub order: u32,
    /// Nodes of the extra stages (fractions of the step).
    pub c_extra: &'static [f64],
    /// Row `j`: coefficients of extra stage `j` over stages `0 .. s + 1 + j`.
    pub a_extra: &'static [&'static [f64]],
    /// Row `i`: `b_i(θ) = Σ_{k=1}^{deg} b[i][k-1] θ^k` (so `b_i(0) = 0`, `b_i(1)` = the method's
    /// weight, 0 for the FSAL and extra stages).
    pub b: &'static [&'static [f64]],
}

impl DenseRk {
    /// All stages the extension uses: method, FSAL, extra.
    pub fn stages(&self) -> usize {
        self.b.len()
    }

    /// Extra rhs evaluations per interpolated step (beyond the free FSAL stage).
    pub fn extra_stages(&self) -> usize {
        self.c_extra.len()
    }

    /// The weights `b_i(θ)` into `out[..self.stages()]` (Horner).
    pub fn weights(&self, theta: f64, out: &mut [f64]) {
        for (o, row) in out.iter_mut().zip(self.b) {
            let mut v = 0.0;
            for &c in row.iter().rev() {
                v = (v + c) * theta;
            }
            *o = v;
        }
    }
}

/// One accepted step, handed to the observer of [`integrate_dense`](super::integrate_dense).
///
/// [`Step::interpolate`] evaluates the method's continuous extension (see the module table),
/// valid on `[t_prev, t]`. A `Step` lives only for the observer call.
#[derive(Clone, Copy)]
pub struct Step<'a> {
    /// Start of the step, s.
    pub t_prev: f64,
    /// End of the step, s (for a step cut by a terminal event: the event time).
    pub t: f64,
    /// State at `t_prev`.
    pub y_prev: &'a [f64],
    /// State at `t`.
    pub y: &'a [f64],
    /// Order p* of the interpolant: local error `O(h^{p*+1})`.
    pub order: u32,
    interp: &'a dyn Interp,
}

impl fmt::Debug for Step<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Step")
            .field("t_prev", &self.t_prev)
            .field("t", &self.t)
            .field("y_prev", &self.y_prev)
            .field("y", &self.y)
            .field("order", &self.order)
            .finish()
    }
}

impl<'a> Step<'a> {
    /// The interpolated state at `t` into `out` (length = state dimension). Meant for `t` in
    /// `[t_prev, t]`; outside it the polynomial extrapolates, with no accuracy promise. The
    /// endpoints return `y_prev` and `y` exactly. For RK6 and RK78 the first call of a step
    /// evaluates the extension's extra stages (1 and 5 rhs calls).
    pub fn interpolate(&self, t: f64, out: &mut [f64]) {
        if t == self.t {
            out.copy_from_slice(self.y);
        } else if t == self.t_prev {
            out.copy_from_slice(self.y_prev);
        } else {
            self.interp.eval(t, out);
        }
    }

    /// The same step, ending at `t` (inside it) with state `y` (the interpolated state there):
    /// what an observer sees of a step cut short by a terminal event.
    pub(crate) fn cut<'b>(&'b self, t: f64, y: &'b [f64]) -> Step<'b>
    where
        'a: 'b,
    {
        Step { t, y, ..*self }
    }
}

/// An interpolant of one step.
pub(crate) trait Interp {
    fn eval(&self, t: f64, out: &mut [f64]);
}

/// Cubic Hermite interpolant through `(t0, y0, f0)` and `(t0 + h, y1, f1)`.
struct Hermite<'a> {
    t0: f64,
    h: f64,
    y0: &'a [f64],
    y1: &'a [f64],
    f0: &'a [f64],
    f1: &'a [f64],
}

impl Interp for Hermite<'_> {
    fn eval(&self, t: f64, out: &mut [f64]) {
        let th = (t - self.t0) / self.h;
        let (a, b) = (th * (1.0 - th) * (1.0 - th), th * th * (1.0 - th));
        let h = self.h;
        for (i, o) in out.iter_mut().enumerate() {
            let (y0, y1) = (self.y0[i], self.y1[i]);
            let d = y1 - y0;
            *o = y0 + th * d + a * (h * self.f0[i] - d) - b * (h * self.f1[i] - d);
        }
    }
}

/// A cubic Hermite step `(t0, y0, f0) -> (t1, y1, f1)` as a
/// [`DenseStep`](super::DenseStep): the interpolant of RK4 and ABM4 (module table), which a
/// fused kernel or an ensemble lane rebuilds from its own stages (`f1` is the next step's
/// first stage) to use the shared event locator ([`Locator`](super::Locator)). The ends are
/// exact: `eval(t0)` is `y0` and `eval(t1)` is `y1`, bit for bit.
#[derive(Clone, Copy, Debug)]
pub struct HermiteStep<'a> {
    pub t0: f64,
    pub t1: f64,
    pub y0: &'a [f64],
    pub y1: &'a [f64],
    pub f0: &'a [f64],
    pub f1: &'a [f64],
}

impl super::DenseStep for HermiteStep<'_> {
    fn t0(&self) -> f64 {
        self.t0
    }
    fn t1(&self) -> f64 {
        self.t1
    }
    fn eval(&self, t: f64, out: &mut [f64]) {
        if t == self.t1 {
            out.copy_from_slice(self.y1);
        } else if t == self.t0 {
            out.copy_from_slice(self.y0);
        } else {
            let it = Hermite {
                t0: self.t0,
                h: self.t1 - self.t0,
                y0: self.y0,
                y1: self.y1,
                f0: self.f0,
                f1: self.f1,
            };
            it.eval(t, out);
        }
    }
}

/// The lazily evaluated extra stages of a Runge-Kutta continuous extension.
struct Extra<'a> {
    sys: &'a mut dyn OdeSystem,
    stats: &'a mut Stats,
    /// Extra stage derivatives, stage-major.
    k: &'a mut [f64],
    ytmp: &'a mut [f64],
    ready: bool,
}

/// Runge-Kutta continuous extension of one step.
struct RkInterp<'a> {
    t0: f64,
    h: f64,
    y0: &'a [f64],
    tab: &'static DenseRk,
    /// The method's stage derivatives, stage-major (`s * n`).
    k: &'a [f64],
    /// FSAL stage `f(t0 + h, y1)`.
    f1: &'a [f64],
    extra: RefCell<Extra<'a>>,
}

impl RkInterp<'_> {
    /// Stage `i` in the extension's order (method, FSAL, extra).
    fn stage<'s>(&'s self, i: usize, extra: &'s [f64]) -> &'s [f64] {
        let n = self.y0.len();
        let s = self.tab.tab.stages();
        if i < s {
            &self.k[i * n..(i + 1) * n]
        } else if i == s {
            self.f1
        } else {
            &extra[(i - s - 1) * n..(i - s) * n]
        }
    }
}

impl Interp for RkInterp<'_> {
    fn eval(&self, t: f64, out: &mut [f64]) {
        let n = self.y0.len();
        let mut ex = self.extra.borrow_mut();
        let Extra {
            sys,
            stats,
            k: kx,
            ytmp,
            ready,
        } = &mut *ex;
        if !*ready {
            for (j, (&cj, row)) in self.tab.c_extra.iter().zip(self.tab.a_extra).enumerate() {
                let (done, rest) = kx.split_at_mut(j * n);
                ytmp.copy_from_slice(self.y0);
                for (i, &a) in row.iter().enumerate() {
                    if a != 0.0 {
                        let ha = self.h * a;
                        for (yt, kv) in ytmp.iter_mut().zip(self.stage(i, done)) {
                            *yt += ha * kv;
                        }
                    }
                }
                sys.rhs(self.t0 + cj * self.h, ytmp, &mut rest[..n]);
                stats.rhs_evals += 1;
            }
            *ready = true;
        }
        let th = (t - self.t0) / self.h;
        let mut w = [0.0; MAX_DENSE_STAGES];
        let m = self.tab.stages();
        self.tab.weights(th, &mut w[..m]);
        out.copy_from_slice(self.y0);
        for (i, &wi) in w[..m].iter().enumerate() {
            if wi != 0.0 {
                let hw = self.h * wi;
                for (o, kv) in out.iter_mut().zip(self.stage(i, kx)) {
                    *o += hw * kv;
                }
            }
        }
    }
}

/// BDF's interpolating polynomial in backward-difference form around `t1`.
struct BdfInterp<'a> {
    t1: f64,
    h: f64,
    order: usize,
    /// Rows `0..=order` of the difference array, row-major `n` each.
    d: &'a [f64],
}

impl Interp for BdfInterp<'_> {
    fn eval(&self, t: f64, out: &mut [f64]) {
        let n = out.len();
        let s = (t - self.t1) / self.h;
        out.copy_from_slice(&self.d[..n]);
        let mut p = 1.0;
        for k in 1..=self.order {
            p *= (s + (k - 1) as f64) / k as f64;
            for (o, dv) in out.iter_mut().zip(&self.d[k * n..(k + 1) * n]) {
                *o += p * dv;
            }
        }
    }
}

/// Linear interpolant (only if a driver ever passes no dense data; none does).
struct Linear<'a> {
    t0: f64,
    h: f64,
    y0: &'a [f64],
    y1: &'a [f64],
}

impl Interp for Linear<'_> {
    fn eval(&self, t: f64, out: &mut [f64]) {
        let th = (t - self.t0) / self.h;
        for ((o, y0), y1) in out.iter_mut().zip(self.y0).zip(self.y1) {
            *o = y0 + th * (y1 - y0);
        }
    }
}

/// What a driver hands over after an accepted step, for the interpolant.
pub(crate) enum StepData<'a> {
    /// Plain mode ([`Plain`]): nothing.
    None,
    /// Derivatives at both ends (Hermite cubic).
    Hermite { f0: &'a [f64], f1: &'a [f64] },
    /// Runge-Kutta stages (`s * n`, stage-major) and the FSAL stage.
    Rk {
        tab: &'static DenseRk,
        k: &'a [f64],
        f1: &'a [f64],
    },
    /// BDF difference array (rows `0..=order`) after the step's update.
    Bdf { d: &'a [f64], order: usize },
}

/// The drivers' view of their observer: plain (`integrate`) or dense (`integrate_dense`).
/// Drivers are generic over it, so the plain path compiles to exactly the code it had
/// before dense output existed.
pub(crate) trait Sink {
    /// Whether the driver must provide [`StepData`] (and the FSAL stage it needs).
    const DENSE: bool;
    /// One accepted step from `t_prev` to `t` of size `h` (the `h` the method used; `t -
    /// t_prev` may differ from it in the last bit); `y` is the new state.
    #[allow(clippy::too_many_arguments)]
    fn accept(
        &mut self,
        sys: &mut dyn OdeSystem,
        stats: &mut Stats,
        t_prev: f64,
        t: f64,
        h: f64,
        y: &[f64],
        data: StepData<'_>,
    ) -> ControlFlow<()>;
}

/// `integrate`'s observer `(t, y)`.
pub(crate) struct Plain<'o>(pub &'o mut dyn FnMut(f64, &[f64]) -> ControlFlow<()>);

impl Sink for Plain<'_> {
    const DENSE: bool = false;
    fn accept(
        &mut self,
        _sys: &mut dyn OdeSystem,
        _stats: &mut Stats,
        _t_prev: f64,
        t: f64,
        _h: f64,
        y: &[f64],
        _data: StepData<'_>,
    ) -> ControlFlow<()> {
        (self.0)(t, y)
    }
}

/// `integrate_dense`'s observer, with the buffers the interpolants need (allocated once).
pub(crate) struct Dense<'o> {
    observer: &'o mut dyn FnMut(&Step) -> ControlFlow<()>,
    y_prev: Vec<f64>,
    extra: Vec<f64>,
    ytmp: Vec<f64>,
}

impl<'o> Dense<'o> {
    /// `extra_stages`: the most extra stages the method's extension needs.
    pub(crate) fn new(
        observer: &'o mut dyn FnMut(&Step) -> ControlFlow<()>,
        y0: &[f64],
        extra_stages: usize,
    ) -> Self {
        let n = y0.len();
        Self {
            observer,
            y_prev: y0.to_vec(),
            extra: vec![0.0; extra_stages * n],
            ytmp: vec![0.0; n],
        }
    }
}

impl Sink for Dense<'_> {
    const DENSE: bool = true;
    fn accept(
        &mut self,
        sys: &mut dyn OdeSystem,
        stats: &mut Stats,
        t_prev: f64,
        t: f64,
        h: f64,
        y: &[f64],
        data: StepData<'_>,
    ) -> ControlFlow<()> {
        let Dense {
            observer,
            y_prev,
            extra,
            ytmp,
        } = self;
        let y0: &[f64] = y_prev;
        let flow = match data {
            StepData::Hermite { f0, f1 } => {
                let it = Hermite {
                    t0: t_prev,
                    h,
                    y0,
                    y1: y,
                    f0,
                    f1,
                };
                observer(&step(t_prev, t, y0, y, 3, &it))
            }
            StepData::Rk { tab, k, f1 } => {
                let n = y0.len();
                let it = RkInterp {
                    t0: t_prev,
                    h,
                    y0,
                    tab,
                    k,
                    f1,
                    extra: RefCell::new(Extra {
                        sys,
                        stats,
                        k: &mut extra[..tab.extra_stages() * n],
                        ytmp,
                        ready: false,
                    }),
                };
                observer(&step(t_prev, t, y0, y, tab.order, &it))
            }
            StepData::Bdf { d, order } => {
                let it = BdfInterp { t1: t, h, order, d };
                observer(&step(t_prev, t, y0, y, order as u32, &it))
            }
            StepData::None => {
                let it = Linear {
                    t0: t_prev,
                    h,
                    y0,
                    y1: y,
                };
                observer(&step(t_prev, t, y0, y, 1, &it))
            }
        };
        y_prev.copy_from_slice(y);
        flow
    }
}

fn step<'a>(
    t_prev: f64,
    t: f64,
    y_prev: &'a [f64],
    y: &'a [f64],
    order: u32,
    interp: &'a dyn Interp,
) -> Step<'a> {
    Step {
        t_prev,
        t,
        y_prev,
        y,
        order,
        interp,
    }
}
