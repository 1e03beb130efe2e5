//! Time integrators for first-order ODE systems `y' = f(t, y)`.
//!
//! Integrators know nothing about tethers: any system behind [`OdeSystem`] can be stepped.
//! Issue 3, section "Integrators"; the interface is fixed by `CONTRACT.md`.
//!
//! | [`Method`] | scheme                                              | dense output (interpolant, order p*)              | file     |
//! |------------|-----------------------------------------------------|---------------------------------------------------|----------|
//! | `Rk4`      | classic 4-stage Runge-Kutta, fixed step             | cubic Hermite `y0, f0, y1, f1`, 3                 | `rk.rs`  |
//! | `Rk6`      | Butcher's 7-stage 6th-order Runge-Kutta, fixed step | continuous extension + 1 bootstrapped stage, 5    | `rk.rs`  |
//! | `Rkf45`    | Fehlberg 4(5), adaptive                             | free continuous extension (6 stages + FSAL), 4    | `rk.rs`  |
//! | `Rk78`     | Fehlberg 7(8), 13 stages, adaptive                  | continuous extension + 5 bootstrapped stages, 7   | `rk.rs`  |
//! | `Abm4`     | Adams-Bashforth-Moulton 4 (PECE), RK4 start-up      | cubic Hermite `y0, f0, y1, f1`, 3                 | `abm.rs` |
//! | `Bdf`      | variable-order (1..=5) variable-step BDF, Newton    | its backward-difference polynomial, q (1..=5)     | `bdf.rs` |
//!
//! Order p* of an interpolant: local error `O(h^{p*+1})` anywhere in the step; every method's
//! p* is at least its global order minus one, so the dense output is as accurate as the step
//! ends. Sources, derivations and costs: [`dense`] (tables in `dense_tables.rs`, generated
//! by `tools/dense_coefficients.py`). Entry points: [`integrate`] (step ends only),
//! [`integrate_dense`] (a [`Step`] with `interpolate` per accepted step), [`integrate_events`]
//! (zero crossings of user functions located on the dense output, with direction and
//! terminal stop; see [`events`]).
//!
//! The implicit BDF method solves its Newton systems with the banded LU of `banded.rs` when
//! [`OdeSystem::bandwidth`] is `Some`, and with a dense nalgebra LU only when it is `None`;
//! `jacobian.rs` builds the finite-difference Jacobian (coloured, `lower+upper+1` rhs calls,
//! when banded) and the Newton matrix `I - h*gamma*J`.
//!
//! For the tether models: the bandwidth is in the *state ordering*, so interleave the state
//! node by node (`[r_i, v_i, chi_i]` per node, end bodies next to their end nodes) to keep
//! it O(stencil reach * dof per node) rather than O(n).
//!
//! All methods are deterministic (no threads, no hashing) and allocate their work buffers
//! once per call of [`integrate`], never per step (the only exception: the dense fallback's
//! nalgebra LU allocates per factorisation, not per step).

use std::ops::ControlFlow;

use serde::{Deserialize, Serialize};

use crate::validate::{Checker, Validate, Violation};

use dense::{Dense, Plain, Sink, RK4_DENSE, RK6_DENSE, RKF45_DENSE, RKF78_DENSE};

pub mod abm;
pub mod banded;
pub mod bdf;
pub mod dense;
mod dense_tables;
pub mod events;
mod jacobian;
pub mod rk;

pub use dense::{HermiteStep, Step};
pub use events::{
    integrate_events, DenseStep, Direction, Event, EventFn, EventHit, EventRun, EventSet, Locator,
    Within,
};

/// A first-order ODE system y' = f(t, y). Integrators know nothing else about it.
pub trait OdeSystem {
    /// Length of the state vector.
    fn dim(&self) -> usize;
    /// dydt = f(t, y). `&mut self` so the system may keep scratch buffers.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]);
    /// (lower, upper) half-bandwidths of the Jacobian df/dy in the state ordering, if it is
    /// banded. Implicit methods use it (banded LU + coloured finite-difference Jacobian:
    /// lower+upper+1 rhs evaluations per Jacobian). None = dense (small systems only).
    fn bandwidth(&self) -> Option<(usize, usize)> {
        None
    }
}

/// Which integration scheme to use. See the module table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// Classic 4th-order Runge-Kutta, fixed step `dt_s`.
    Rk4,
    /// Butcher's 7-stage 6th-order Runge-Kutta, fixed step `dt_s`.
    Rk6,
    /// Runge-Kutta-Fehlberg 4(5), adaptive; `dt_s` is the initial step.
    Rkf45,
    /// Runge-Kutta-Fehlberg 7(8), 13 stages, adaptive; `dt_s` is the initial step.
    Rk78,
    /// Adams-Bashforth-Moulton 4th order predictor-corrector (PECE), fixed step `dt_s`.
    Abm4,
    /// Variable-order, variable-step backward differentiation formulas (Gear), implicit;
    /// `dt_s` is the initial step.
    Bdf,
}

impl Method {
    /// Every method, explicit fixed-step first, in the order the module table lists them.
    pub const ALL: [Method; 6] = [
        Method::Rk4,
        Method::Rk6,
        Method::Rkf45,
        Method::Rk78,
        Method::Abm4,
        Method::Bdf,
    ];

    /// True for the methods that choose their own step from `rtol`/`atol`.
    pub fn is_adaptive(self) -> bool {
        matches!(self, Method::Rkf45 | Method::Rk78 | Method::Bdf)
    }
}

/// Default relative tolerance (adaptive methods and BDF): `1e-6`.
pub fn default_rtol() -> f64 {
    1e-6
}
/// Default absolute tolerance, in state units (adaptive methods and BDF): `1e-6`.
pub fn default_atol() -> f64 {
    1e-6
}
/// Default smallest step an adaptive method may take before giving up: `1e-9` s.
pub fn default_dt_min_s() -> f64 {
    1e-9
}
/// Default largest step an adaptive method may take: `1e6` s (about 11.6 days, i.e. no cap
/// for an orbit of a few hours).
pub fn default_dt_max_s() -> f64 {
    1e6
}
/// Default highest BDF order: 5.
pub fn default_bdf_max_order() -> u8 {
    5
}

/// How to step. `dt_s` is the fixed step (RK4, RK6, ABM4) or the initial step (adaptive, BDF).
///
/// The tolerances act through the weighted RMS norm
/// `||e|| = sqrt(mean_i (e_i / (atol + rtol * |y_i|))^2)`; a step is accepted when the
/// estimated local error has `||e|| <= 1`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorConfig {
    /// The scheme.
    pub method: Method,
    /// Fixed step (RK4, RK6, ABM4) or initial step (RKF45, RK78, BDF), seconds.
    pub dt_s: f64,
    /// Relative tolerance, adaptive & BDF only. Default [`default_rtol`] = 1e-6.
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Absolute tolerance in state units, adaptive & BDF only. Default [`default_atol`] = 1e-6.
    #[serde(default = "default_atol")]
    pub atol: f64,
    /// Smallest step before an adaptive method reports [`IntegrateError::StepTooSmall`].
    /// Default [`default_dt_min_s`] = 1e-9 s. (The last step may be shorter, to land on t_end.)
    #[serde(default = "default_dt_min_s")]
    pub dt_min_s: f64,
    /// Largest step of an adaptive method. Default [`default_dt_max_s`] = 1e6 s.
    #[serde(default = "default_dt_max_s")]
    pub dt_max_s: f64,
    /// Highest BDF order, 1..=5. Default [`default_bdf_max_order`] = 5.
    #[serde(default = "default_bdf_max_order")]
    pub bdf_max_order: u8,
}

impl IntegratorConfig {
    /// A config with the given method and step and every other field at its default.
    pub fn new(method: Method, dt_s: f64) -> Self {
        Self {
            method,
            dt_s,
            rtol: default_rtol(),
            atol: default_atol(),
            dt_min_s: default_dt_min_s(),
            dt_max_s: default_dt_max_s(),
            bdf_max_order: default_bdf_max_order(),
        }
    }

    /// Same config with tolerances `rtol`, `atol`.
    pub fn with_tolerances(mut self, rtol: f64, atol: f64) -> Self {
        self.rtol = rtol;
        self.atol = atol;
        self
    }
}

impl Validate for IntegratorConfig {
    fn validate(&self, c: &mut Checker) {
        c.positive("dt_s", self.dt_s, "s");
        c.finite_in("rtol", self.rtol, 1e-14, 1.0, "");
        c.positive("atol", self.atol, "");
        let lo_ok = c.positive("dt_min_s", self.dt_min_s, "s");
        let hi_ok = c.positive("dt_max_s", self.dt_max_s, "s");
        if lo_ok && hi_ok && self.dt_min_s > self.dt_max_s {
            c.fail(
                "dt_max_s",
                format!(
                    "is {} s, below dt_min_s = {} s",
                    self.dt_max_s, self.dt_min_s
                ),
                "dt_max_s >= dt_min_s",
                "raise dt_max_s or lower dt_min_s",
            );
        }
        if !(1..=5).contains(&self.bdf_max_order) {
            c.fail(
                "bdf_max_order",
                format!("is {}", self.bdf_max_order),
                "an integer in 1..=5",
                "BDF formulas above order 5 are not stable; 5 is the usual choice",
            );
        }
    }
}

/// Work counters (diffsol-style), so cost regressions show in tests.
///
/// `rhs_evals` counts every call of [`OdeSystem::rhs`], including those made to build
/// finite-difference Jacobians (`lower+upper+1` per banded Jacobian, `dim` per dense one).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected step attempts (error test failed, or Newton did not converge).
    pub rejected: u64,
    /// Calls of `OdeSystem::rhs`.
    pub rhs_evals: u64,
    /// Finite-difference Jacobians built (BDF only).
    pub jacobian_evals: u64,
    /// LU factorisations of the Newton matrix `I - h*gamma*J` (BDF only).
    pub lu_factorizations: u64,
    /// Newton iterations, each costing one rhs evaluation (BDF only).
    pub newton_iterations: u64,
    /// Which code path integrated (issue 17: visible, never a silent fall-back).
    #[serde(default)]
    pub path: KernelPath,
    /// The instruction set the integration's kernel ran on (the build's baseline for the
    /// generic path, which is not dispatched).
    #[serde(default)]
    pub isa: crate::simd::Isa,
}

/// The code path of an integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum KernelPath {
    /// [`integrate`] and friends on an [`OdeSystem`] (any model, any method): the reference.
    #[default]
    Generic,
    /// A fused fixed-step kernel of one model (`tether::FastRk4`).
    Fused,
    /// The fused kernel on several samples in lockstep, one per SIMD lane.
    Ensemble,
}

impl std::fmt::Display for KernelPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            KernelPath::Generic => "generic",
            KernelPath::Fused => "fused",
            KernelPath::Ensemble => "ensemble",
        })
    }
}

/// Why an integration stopped without reaching `t_end`. When it is returned, the `y` passed
/// to [`integrate`] holds the state at the last accepted time.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IntegrateError {
    /// An adaptive method wanted a step below `dt_min_s` (or below round-off of `t`).
    #[error(
        "step size collapsed to {dt:e} s at t = {t} s (below dt_min_s or round-off): the \
         solution is probably singular or very stiff there; try method Bdf, looser \
         rtol/atol, or a smaller dt_min_s"
    )]
    StepTooSmall { t: f64, dt: f64 },
    /// BDF's Newton iteration kept failing while the step shrank below `dt_min_s`.
    #[error(
        "BDF Newton iteration failed to converge at t = {t} s even at the smallest allowed \
         step: the system may be discontinuous or its Jacobian wrong (check bandwidth()); \
         try looser tolerances or a smaller dt_min_s"
    )]
    NewtonFailed { t: f64 },
    /// The state or its derivative became NaN or infinite in the step starting at `t`.
    #[error(
        "state or derivative became NaN/infinite in the step from t = {t} s: the model \
         blew up (step above the stability limit, or a runaway); reduce dt_s, use an \
         adaptive method, or check the model's inputs"
    )]
    NonFinite { t: f64 },
    /// The Newton matrix `I - h*gamma*J` was exactly singular at `t`.
    #[error(
        "Newton matrix I - h*gamma*J is singular at t = {t} s: the Jacobian has an \
         eigenvalue 1/(h*gamma); try a different initial dt_s"
    )]
    SingularMatrix { t: f64 },
    /// `y.len()` differs from `OdeSystem::dim()`.
    #[error(
        "state vector has length {got} but the system's dim() is {expected}: build the \
         initial state from the same model instance"
    )]
    DimensionMismatch { expected: usize, got: usize },
    /// `t0`/`t_end` not finite, or `t_end < t0` (integration runs forward only).
    #[error(
        "cannot integrate from t0 = {t0} s to t_end = {t_end} s: both must be finite and \
         t_end >= t0 (integration runs forward only)"
    )]
    InvalidSpan { t0: f64, t_end: f64 },
    /// A crossing of event `event` bracketed in `[t_lo, t_hi]` could not be located: the
    /// event function (or the interpolant) was NaN inside the bracket.
    #[error(
        "event {event}: the crossing bracketed in [{t_lo}, {t_hi}] s could not be located \
         ({cause}); the event function must be finite on the interpolated states"
    )]
    EventNotLocated {
        event: usize,
        t_lo: f64,
        t_hi: f64,
        cause: crate::signal::RootError,
    },
    /// The configuration failed [`Validate`]; the violations name the fields.
    #[error("invalid integrator configuration:{}", join_violations(.0))]
    InvalidConfig(Vec<Violation>),
}

fn join_violations(v: &[Violation]) -> String {
    v.iter().map(|x| format!(" {x};")).collect()
}

/// Integrate from t0 to t_end (exactly: the last step is shortened to land on t_end).
/// `observer(t, y)` is called once at t0 and after every accepted step; returning
/// ControlFlow::Break(()) stops the run early (cancel, or the caller found NaN / runaway).
/// Returns the work counters; `y` holds the state at the last accepted time.
pub fn integrate(
    sys: &mut dyn OdeSystem,
    cfg: &IntegratorConfig,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    observer: &mut dyn FnMut(f64, &[f64]) -> ControlFlow<()>,
) -> Result<(Stats, f64), IntegrateError> {
    check_inputs(sys, cfg, t0, y, t_end)?;
    let mut stats = Stats::default();
    if observer(t0, y).is_break() || t_end == t0 {
        return Ok((stats, t0));
    }
    let t = drive(sys, cfg, t0, y, t_end, &mut Plain(observer), &mut stats)?;
    Ok((stats, t))
}

/// [`integrate`] with dense output: `observer(step)` is called after every accepted step with
/// a [`Step`] whose [`Step::interpolate`] evaluates the method's continuous extension on
/// `[step.t_prev, step.t]` (see [`dense`] for each method's interpolant and its order).
/// Not called at `t0` (a step has two ends). Returning `Break` stops the run at the step end.
///
/// Same steps and, bit for bit, the same states at the step ends as [`integrate`]. Cost: the
/// same rhs calls as `integrate` give or take one (the explicit Runge-Kutta methods evaluate
/// `f(t1, y1)` for the interpolant and reuse it as the next step's first stage, also across
/// a rejected attempt; ABM4 evaluates its final E before the observer instead of after),
/// plus the extra stages of RK6 (1) and RK78 (5), evaluated only in steps that are
/// interpolated.
/// Returns the work counters and the time reached; `y` holds the state there.
pub fn integrate_dense(
    sys: &mut dyn OdeSystem,
    cfg: &IntegratorConfig,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    observer: &mut dyn FnMut(&Step) -> ControlFlow<()>,
) -> Result<(Stats, f64), IntegrateError> {
    check_inputs(sys, cfg, t0, y, t_end)?;
    let mut stats = Stats::default();
    if t_end == t0 {
        return Ok((stats, t0));
    }
    let extra = match cfg.method {
        Method::Rk6 => RK6_DENSE.extra_stages(),
        Method::Rk78 => RKF78_DENSE.extra_stages(),
        _ => 0,
    };
    let mut sink = Dense::new(observer, y, extra);
    let t = drive(sys, cfg, t0, y, t_end, &mut sink, &mut stats)?;
    Ok((stats, t))
}

/// The checks every entry point makes before stepping.
pub(crate) fn check_inputs(
    sys: &dyn OdeSystem,
    cfg: &IntegratorConfig,
    t0: f64,
    y: &[f64],
    t_end: f64,
) -> Result<(), IntegrateError> {
    let mut c = Checker::new();
    cfg.validate(&mut c);
    if !c.is_ok() {
        return Err(IntegrateError::InvalidConfig(c.violations));
    }
    let n = sys.dim();
    if y.len() != n {
        return Err(IntegrateError::DimensionMismatch {
            expected: n,
            got: y.len(),
        });
    }
    if !t0.is_finite() || !t_end.is_finite() || t_end < t0 {
        return Err(IntegrateError::InvalidSpan { t0, t_end });
    }
    if !all_finite(y) {
        return Err(IntegrateError::NonFinite { t: t0 });
    }
    Ok(())
}

/// Dispatch to the method's driver.
fn drive<S: Sink>(
    sys: &mut dyn OdeSystem,
    cfg: &IntegratorConfig,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    sink: &mut S,
    stats: &mut Stats,
) -> DriverResult {
    match cfg.method {
        Method::Rk4 => rk::fixed(sys, &RK4_DENSE, cfg.dt_s, t0, y, t_end, sink, stats),
        Method::Rk6 => rk::fixed(sys, &RK6_DENSE, cfg.dt_s, t0, y, t_end, sink, stats),
        Method::Rkf45 => rk::adaptive(sys, &RKF45_DENSE, cfg, t0, y, t_end, sink, stats),
        Method::Rk78 => rk::adaptive(sys, &RKF78_DENSE, cfg, t0, y, t_end, sink, stats),
        Method::Abm4 => abm::integrate(sys, cfg.dt_s, t0, y, t_end, sink, stats),
        Method::Bdf => bdf::integrate(sys, cfg, t0, y, t_end, sink, stats),
    }
}

/// Outcome of a driver: `Ok(t_reached)`; on `Err` the driver has already written the last
/// accepted state into `y`.
pub(crate) type DriverResult = Result<f64, IntegrateError>;

pub(crate) fn all_finite(x: &[f64]) -> bool {
    x.iter().all(|v| v.is_finite())
}

/// Weighted RMS norm `sqrt(mean((e_i / (atol + rtol*max(|a_i|, |b_i|)))^2))` (Hairer,
/// Nørsett & Wanner, Solving ODEs I, eq. II.4.11).
pub(crate) fn wrms_norm2(e: &[f64], a: &[f64], b: &[f64], rtol: f64, atol: f64) -> f64 {
    if e.is_empty() {
        return 0.0;
    }
    let mut s = 0.0;
    for i in 0..e.len() {
        let sc = atol + rtol * a[i].abs().max(b[i].abs());
        let r = e[i] / sc;
        s += r * r;
    }
    (s / e.len() as f64).sqrt()
}

/// Fixed-step grid: `n` steps with `t_k = t0 + k*dt` for `k < n` and `t_n = t_end` exactly.
/// A remainder below 1e-9 of a step is absorbed into the last step rather than taken alone.
pub(crate) fn fixed_step_count(t0: f64, t_end: f64, dt: f64) -> u64 {
    let r = (t_end - t0) / dt;
    (r - 1e-9).ceil().max(1.0) as u64
}

/// Time of grid point `k` of [`fixed_step_count`]'s grid.
pub(crate) fn fixed_step_time(t0: f64, t_end: f64, dt: f64, k: u64, n: u64) -> f64 {
    if k >= n {
        t_end
    } else {
        t0 + k as f64 * dt
    }
}
