//! Variable-order (1..=5), variable-step backward differentiation formulas (Gear's method),
//! implicit, with a modified Newton iteration on `I - h*gamma*J`.
//!
//! Formulation: the quasi-constant step size, backward-difference form of L. F. Shampine and
//! M. W. Reichelt, "The MATLAB ODE Suite", SIAM J. Sci. Comput. 18 (1997) 1-22, section 2
//! (the code `ode15s`), with its NDF parameter kappa = 0, i.e. the classic BDFs, in the
//! arrangement of SciPy's `scipy.integrate.BDF` (which follows the same paper):
//!
//! * `D[0] = y_n`, `D[k] = ∇^k y_n` (backward differences at step h); predictor
//!   `y⁰ = Σ_{k<=q} D[k]`.
//! * corrector of order q: `Σ_{j=1}^q (1/j) ∇^j y_{n+1} = h f(t_{n+1}, y_{n+1})`, written as
//!   `d = y_{n+1} - y⁰`, `γ_q = Σ_{j=1}^q 1/j`, `c = h/γ_q`, `ψ = (Σ_{k=1}^q γ_k D[k]) / γ_q`,
//!   `d - c f(y⁰ + d) + ψ = 0` (Shampine & Reichelt eq. 2.3 with kappa = 0).
//! * modified Newton: `(I - c J) Δ = c f(y⁰ + d) - ψ - d`, with the convergence-rate test of
//!   Shampine & Reichelt section 2.3 (at most 4 iterations, stop when
//!   `rate/(1-rate) ||Δ|| < newton_tol`, give up when the rate is >= 1 or the predicted
//!   remaining error is too large). As in `ode15s`, the rate measured with the current LU is
//!   remembered across steps of the same `c`, so one iteration suffices when it is small; it
//!   is forgotten on every refactorisation or change of `c`.
//! * local error estimate `||d|| / (q + 1)`; step accepted when its weighted RMS norm is <= 1.
//! * a step-size change by `factor` interpolates the differences, `D ← (R U)^T D`
//!   (Shampine & Reichelt section 2.2); order and step are reconsidered after `q + 1` steps
//!   of equal size, choosing among orders `q-1, q, q+1` the one allowing the largest step.
//!
//! Jacobian and LU policy (counted in [`Stats`]): the finite-difference Jacobian (banded and
//! coloured when the system declares a bandwidth, see `jacobian.rs`) is reused across
//! steps and only rebuilt when Newton fails to converge with a stale one; the LU of
//! `I - cJ` is reused while `c = h/γ_q` stays within 30% of the value it was formed with
//! (LSODE's CCMAX = 0.3, Hindmarsh 1983, "ODEPACK, a systematized collection of ODE
//! solvers"), otherwise refactored. A stale `c` only slows Newton; the converged solution
//! solves the exact corrector equation.

use super::dense::{Sink, StepData};
use super::jacobian::NewtonMatrix;
use super::{all_finite, DriverResult, IntegrateError, IntegratorConfig, OdeSystem, Stats};

/// Highest order supported.
pub const MAX_ORDER: usize = 5;
/// Newton iterations per attempt.
pub const NEWTON_MAXITER: usize = 4;
/// Smallest step-size reduction after an error-test failure.
pub const MIN_FACTOR: f64 = 0.2;
/// Largest step-size increase.
pub const MAX_FACTOR: f64 = 10.0;
/// A proposed step change within [1, HOLD_FACTOR) at unchanged order is skipped (it would
/// cost an LU and a difference-array rescale for little gain).
pub const HOLD_FACTOR: f64 = 1.2;
/// Refactor `I - cJ` when `c` moved by more than this fraction (LSODE's CCMAX).
pub const CC_MAX: f64 = 0.3;

/// `R(order, factor)` of Shampine & Reichelt section 2.2: `R[i][j] = Π_{r=1}^{i} (r - 1 -
/// factor*j) / r`, `R[0][j] = 1`. Row-major `(order+1)^2` into `out`.
fn compute_r(order: usize, factor: f64, out: &mut [f64]) {
    let m = order + 1;
    out[..m].fill(1.0);
    for i in 1..m {
        for j in 0..m {
            let v = if j == 0 {
                0.0
            } else {
                (i as f64 - 1.0 - factor * j as f64) / i as f64
            };
            out[i * m + j] = out[(i - 1) * m + j] * v;
        }
    }
}

/// The method's state between steps: the difference array at the current step size and
/// order, the Newton matrix and its reuse policy, and the work buffers (allocated once).
struct Bdf {
    n: usize,
    /// Backward differences, `(MAX_ORDER + 3) * n`, row k at `k*n`.
    d: Vec<f64>,
    /// Scratch for rescaling D, `(MAX_ORDER + 1) * n`.
    dtmp: Vec<f64>,
    r: [f64; 36],
    u: [f64; 36],
    ru: [f64; 36],
    gamma: [f64; MAX_ORDER + 2],
    error_const: [f64; MAX_ORDER + 2],
    /// Current step size and order, and the steps taken at both unchanged.
    h: f64,
    order: usize,
    n_equal: usize,
    max_order: usize,
    rtol: f64,
    atol: f64,
    dt_min: f64,
    dt_max: f64,
    newton_tol: f64,
    /// `atol / rtol`: the Jacobian's finite-difference floor.
    floor: f64,
    nm: NewtonMatrix,
    jac_valid: bool,
    /// The `c` the current LU was formed with.
    lu_c: Option<f64>,
    /// Newton contraction rate measured with the current LU and the current c (ode15s keeps
    /// it across steps so that a single iteration can be accepted; Shampine & Reichelt 2.3).
    lu_rate: Option<(f64, f64)>,
    y_pred: Vec<f64>,
    y_new: Vec<f64>,
    /// Corrector increment `d = y_{n+1} - y⁰`.
    dvec: Vec<f64>,
    psi: Vec<f64>,
    scale: Vec<f64>,
    f: Vec<f64>,
    f0: Vec<f64>,
    dy: Vec<f64>,
}

/// Outcome of one Newton solve of the corrector.
struct Newton {
    converged: bool,
    failure: Failure,
    iterations: usize,
}

fn rms_scaled(x: &[f64], scale: &[f64], mult: f64) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    let s: f64 = x
        .iter()
        .zip(scale)
        .map(|(v, s)| (mult * v / s).powi(2))
        .sum();
    (s / x.len() as f64).sqrt()
}

/// Why the last Newton attempt failed (for the error returned when the step collapses).
#[derive(Clone, Copy, PartialEq)]
enum Failure {
    Diverged,
    NonFinite,
    Singular,
}

pub(crate) fn integrate<S: Sink>(
    sys: &mut dyn OdeSystem,
    cfg: &IntegratorConfig,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    sink: &mut S,
    stats: &mut Stats,
) -> DriverResult {
    let mut b = Bdf::start(sys, cfg, t0, y, stats)?;
    let n = b.n;
    let mut t = t0;
    while t < t_end {
        let t_new = b.fit_step(t, t_end)?;
        let c = b.predict();
        let newton = b.solve_corrector(sys, t_new, c, stats);
        if !newton.converged {
            b.reject_newton(t, newton.failure, stats)?;
            continue;
        }
        let safety =
            0.9 * (2 * NEWTON_MAXITER + 1) as f64 / (2 * NEWTON_MAXITER + newton.iterations) as f64;
        let Some(error_norm) = b.error_test(t, safety, stats)? else {
            continue;
        };

        // --- accept
        stats.steps += 1;
        b.n_equal += 1;
        let t_prev = t;
        t = t_new;
        y.copy_from_slice(&b.y_new);
        b.update_differences();
        // dense output: D[0..=order] now holds the differences of the interpolating polynomial
        // through y_{n+1}, y_n, ... at step h (Shampine & Reichelt 1997, section 2.2)
        let order = b.order;
        let data = if S::DENSE {
            StepData::Bdf {
                d: &b.d[..(order + 1) * n],
                order,
            }
        } else {
            StepData::None
        };
        if sink.accept(sys, stats, t_prev, t, b.h, y, data).is_break() {
            break;
        }
        if b.n_equal < order + 1 {
            continue;
        }
        b.select_order_and_step(error_norm, safety);
    }
    Ok(t)
}

impl Bdf {
    /// The method at order 1 from `(t0, y)`: `D[0] = y`, `D[1] = h f(t0, y)` at the initial
    /// step `dt_s` (clamped to `[dt_min_s, dt_max_s]`).
    fn start(
        sys: &mut dyn OdeSystem,
        cfg: &IntegratorConfig,
        t0: f64,
        y: &[f64],
        stats: &mut Stats,
    ) -> Result<Self, IntegrateError> {
        let n = y.len();
        let (rtol, atol) = (cfg.rtol, cfg.atol);
        let mut gamma = [0.0; MAX_ORDER + 2];
        let mut error_const = [0.0; MAX_ORDER + 2];
        for k in 0..MAX_ORDER + 2 {
            gamma[k] = (1..=k).map(|j| 1.0 / j as f64).sum();
            error_const[k] = 1.0 / (k as f64 + 1.0);
        }
        let h = cfg.dt_s.clamp(cfg.dt_min_s, cfg.dt_max_s);
        let mut b = Bdf {
            n,
            d: vec![0.0; (MAX_ORDER + 3) * n],
            dtmp: vec![0.0; (MAX_ORDER + 1) * n],
            r: [0.0; 36],
            u: [0.0; 36],
            ru: [0.0; 36],
            gamma,
            error_const,
            h,
            order: 1,
            n_equal: 0,
            max_order: (cfg.bdf_max_order as usize).clamp(1, MAX_ORDER),
            rtol,
            atol,
            dt_min: cfg.dt_min_s,
            dt_max: cfg.dt_max_s,
            newton_tol: (10.0 * f64::EPSILON / rtol).max(0.03f64.min(rtol.sqrt())),
            floor: atol / rtol,
            nm: NewtonMatrix::new(n, sys.bandwidth()),
            jac_valid: false,
            lu_c: None,
            lu_rate: None,
            y_pred: vec![0.0; n],
            y_new: vec![0.0; n],
            dvec: vec![0.0; n],
            psi: vec![0.0; n],
            scale: vec![0.0; n],
            f: vec![0.0; n],
            f0: vec![0.0; n],
            dy: vec![0.0; n],
        };
        b.d[..n].copy_from_slice(y);
        let (_, rest) = b.d.split_at_mut(n);
        sys.rhs(t0, y, &mut rest[..n]);
        stats.rhs_evals += 1;
        if !all_finite(&rest[..n]) {
            return Err(IntegrateError::NonFinite { t: t0 });
        }
        for v in &mut rest[..n] {
            *v *= h;
        }
        Ok(b)
    }

    /// The step size for this attempt: at most `dt_max`, then landing on `t_end` (a last
    /// step within 1 % of the remainder is stretched to it). Returns the step's end time.
    fn fit_step(&mut self, t: f64, t_end: f64) -> Result<f64, IntegrateError> {
        if self.h > self.dt_max {
            self.change_d(self.order, self.dt_max / self.h);
            self.h = self.dt_max;
            self.n_equal = 0;
        }
        let remaining = t_end - t;
        let last = self.h * 1.01 >= remaining;
        if last && self.h != remaining {
            self.change_d(self.order, remaining / self.h);
            self.h = remaining;
            self.n_equal = 0;
        }
        let t_new = if last { t_end } else { t + self.h };
        if t_new == t {
            return Err(IntegrateError::StepTooSmall { t, dt: self.h });
        }
        Ok(t_new)
    }

    /// Predictor `y⁰ = Σ_{k<=q} D[k]`, the corrector's `ψ = Σ_{k=1}^q γ_k D[k] / γ_q` and the
    /// error weights at `y⁰`. Returns `c = h / γ_q`.
    fn predict(&mut self) -> f64 {
        let (n, order) = (self.n, self.order);
        self.y_pred.fill(0.0);
        for k in 0..=order {
            for (p, v) in self.y_pred.iter_mut().zip(&self.d[k * n..(k + 1) * n]) {
                *p += v;
            }
        }
        self.psi.fill(0.0);
        for k in 1..=order {
            let g = self.gamma[k] / self.gamma[order];
            for (p, v) in self.psi.iter_mut().zip(&self.d[k * n..(k + 1) * n]) {
                *p += g * v;
            }
        }
        for (s, p) in self.scale.iter_mut().zip(&self.y_pred) {
            *s = self.atol + self.rtol * p.abs();
        }
        self.h / self.gamma[order]
    }

    /// Solve the corrector `d - c f(y⁰ + d) + ψ = 0` by modified Newton, with the Jacobian
    /// and LU policy of the module docs: J rebuilt (once per step attempt) only when Newton
    /// fails with a stale one, `I - cJ` refactored when `c` moved by more than [`CC_MAX`],
    /// one more try with the exact matrix when the LU's `c` was stale.
    fn solve_corrector(
        &mut self,
        sys: &mut dyn OdeSystem,
        t_new: f64,
        c: f64,
        stats: &mut Stats,
    ) -> Newton {
        let mut jac_current = false;
        let mut have_f0 = false;
        loop {
            if !self.jac_valid {
                sys.rhs(t_new, &self.y_pred, &mut self.f0);
                stats.rhs_evals += 1;
                if !all_finite(&self.f0) {
                    // the Newton iteration's first evaluation, and it failed
                    stats.newton_iterations += 1;
                    return Newton {
                        converged: false,
                        failure: Failure::NonFinite,
                        iterations: 0,
                    };
                }
                self.nm
                    .compute_jacobian(sys, t_new, &self.y_pred, &self.f0, self.floor, stats);
                self.jac_valid = true;
                jac_current = true;
                have_f0 = true;
                self.lu_c = None;
            }
            let need_lu = match self.lu_c {
                None => true,
                Some(c_old) => (c / c_old - 1.0).abs() > CC_MAX,
            };
            if need_lu {
                self.lu_rate = None;
                if self.nm.factor(c, stats) {
                    self.lu_c = Some(c);
                } else {
                    self.lu_c = None;
                    if jac_current {
                        return Newton {
                            converged: false,
                            failure: Failure::Singular,
                            iterations: 0,
                        };
                    }
                    self.jac_valid = false;
                    continue;
                }
            }
            let c_lu = self.lu_c.unwrap_or(c);
            let newton = self.iterate(sys, t_new, c, have_f0, stats);
            have_f0 = false;
            if newton.converged {
                return newton;
            }
            if !jac_current {
                self.jac_valid = false;
                continue;
            }
            if c_lu != c {
                // current J, stale LU: one more try with the exact matrix
                self.lu_c = None;
                continue;
            }
            return newton;
        }
    }

    /// The modified Newton iteration (Shampine & Reichelt section 2.3) from `y⁰` with the
    /// current LU: `(I - cJ) Δ = c f(y⁰ + d) - ψ - d`, at most [`NEWTON_MAXITER`] iterations,
    /// stopping on the convergence-rate test. `have_f0`: `f(y⁰)` is already in `f0`.
    fn iterate(
        &mut self,
        sys: &mut dyn OdeSystem,
        t_new: f64,
        c: f64,
        mut have_f0: bool,
        stats: &mut Stats,
    ) -> Newton {
        let n = self.n;
        self.y_new.copy_from_slice(&self.y_pred);
        self.dvec.fill(0.0);
        let mut dy_norm_old: Option<f64> = None;
        let mut out = Newton {
            converged: false,
            failure: Failure::Diverged,
            iterations: 0,
        };
        for k in 0..NEWTON_MAXITER {
            out.iterations = k + 1;
            stats.newton_iterations += 1;
            if k == 0 && have_f0 {
                self.f.copy_from_slice(&self.f0);
                have_f0 = false;
            } else {
                sys.rhs(t_new, &self.y_new, &mut self.f);
                stats.rhs_evals += 1;
            }
            if !all_finite(&self.f) {
                out.failure = Failure::NonFinite;
                break;
            }
            for i in 0..n {
                self.dy[i] = c * self.f[i] - self.psi[i] - self.dvec[i];
            }
            if !self.nm.solve(&mut self.dy) {
                out.failure = Failure::Singular;
                break;
            }
            let dy_norm = rms_scaled(&self.dy, &self.scale, 1.0);
            // first iteration: the rate remembered from earlier steps with this LU
            let rate = match dy_norm_old {
                Some(o) => Some(dy_norm / o),
                None => self
                    .lu_rate
                    .filter(|&(cr, r)| cr == c && r < 1.0)
                    .map(|(_, r)| r),
            };
            if let (Some(r), Some(_)) = (rate, dy_norm_old) {
                if r >= 1.0
                    || r.powi((NEWTON_MAXITER - k) as i32) / (1.0 - r) * dy_norm > self.newton_tol
                {
                    break;
                }
            }
            for i in 0..n {
                self.y_new[i] += self.dy[i];
                self.dvec[i] += self.dy[i];
            }
            if dy_norm == 0.0 || rate.is_some_and(|r| r / (1.0 - r) * dy_norm < self.newton_tol) {
                if dy_norm_old.is_some() {
                    self.lu_rate = rate.map(|r| (c, r));
                }
                out.converged = true;
                break;
            }
            if !dy_norm.is_finite() {
                out.failure = Failure::NonFinite;
                break;
            }
            if dy_norm_old.is_some() {
                self.lu_rate = rate.map(|r| (c, r));
            }
            dy_norm_old = Some(dy_norm);
        }
        out
    }

    /// Newton did not converge: halve the step, or fail once it is below `dt_min` with the
    /// reason of the last attempt.
    fn reject_newton(
        &mut self,
        t: f64,
        failure: Failure,
        stats: &mut Stats,
    ) -> Result<(), IntegrateError> {
        stats.rejected += 1;
        self.change_d(self.order, 0.5);
        self.h *= 0.5;
        self.n_equal = 0;
        if self.h < self.dt_min {
            return Err(match failure {
                Failure::NonFinite => IntegrateError::NonFinite { t },
                Failure::Singular => IntegrateError::SingularMatrix { t },
                Failure::Diverged => IntegrateError::NewtonFailed { t },
            });
        }
        Ok(())
    }

    /// The error test: local error `||d|| / (q + 1)` in the weights at `y_{n+1}`. Returns
    /// its norm when the step is accepted (<= 1); else shrinks the step (by at least
    /// [`MIN_FACTOR`]) and returns `None`, or fails once the step is below `dt_min`.
    fn error_test(
        &mut self,
        t: f64,
        safety: f64,
        stats: &mut Stats,
    ) -> Result<Option<f64>, IntegrateError> {
        let order = self.order;
        for (s, v) in self.scale.iter_mut().zip(&self.y_new) {
            *s = self.atol + self.rtol * v.abs();
        }
        let error_norm = rms_scaled(&self.dvec, &self.scale, self.error_const[order]);
        // (NaN fails the test like a norm above 1)
        if error_norm <= 1.0 {
            return Ok(Some(error_norm));
        }
        stats.rejected += 1;
        let factor = if error_norm.is_finite() {
            MIN_FACTOR.max(safety * libm::pow(error_norm, -1.0 / (order as f64 + 1.0)))
        } else {
            MIN_FACTOR
        };
        self.change_d(order, factor);
        self.h *= factor;
        self.n_equal = 0;
        if self.h < self.dt_min {
            return Err(if error_norm.is_finite() {
                IntegrateError::StepTooSmall { t, dt: self.h }
            } else {
                IntegrateError::NonFinite { t }
            });
        }
        Ok(None)
    }

    /// The accepted step's differences: `D[q+2] = d - D[q+1]; D[q+1] = d;
    /// D[i] += D[i+1]` for i = q..0.
    fn update_differences(&mut self) {
        let (n, q) = (self.n, self.order);
        let (lo, hi) = self.d.split_at_mut((q + 2) * n);
        let dq1 = &mut lo[(q + 1) * n..];
        for ((dq2, dq1), dv) in hi[..n].iter_mut().zip(dq1.iter_mut()).zip(&self.dvec) {
            *dq2 = dv - *dq1;
            *dq1 = *dv;
        }
        for k in (0..=q).rev() {
            let (lo, hi) = self.d.split_at_mut((k + 1) * n);
            for (a, v) in lo[k * n..].iter_mut().zip(&hi[..n]) {
                *a += v;
            }
        }
    }

    /// Order and step selection among `q-1, q, q+1` after `q + 1` steps of equal size: the
    /// order allowing the largest step (its error estimate from `D[q]`, `d`, `D[q+2]`), the
    /// change skipped when it is within [1, [`HOLD_FACTOR`]) at unchanged order.
    fn select_order_and_step(&mut self, error_norm: f64, safety: f64) {
        let (n, order) = (self.n, self.order);
        let err_m = if order > 1 {
            rms_scaled(
                &self.d[order * n..(order + 1) * n],
                &self.scale,
                self.error_const[order - 1],
            )
        } else {
            f64::INFINITY
        };
        let err_p = if order < self.max_order {
            rms_scaled(
                &self.d[(order + 2) * n..(order + 3) * n],
                &self.scale,
                self.error_const[order + 1],
            )
        } else {
            f64::INFINITY
        };
        let fac = |e: f64, k: usize| -> f64 {
            if e.is_infinite() || e.is_nan() {
                0.0
            } else if e == 0.0 {
                f64::INFINITY
            } else {
                libm::pow(e, -1.0 / k as f64)
            }
        };
        let factors = [
            fac(err_m, order),
            fac(error_norm, order + 1),
            fac(err_p, order + 2),
        ];
        let mut best = 1usize;
        for (i, &v) in factors.iter().enumerate() {
            if v > factors[best] {
                best = i;
            }
        }
        let new_order = order + best - 1;
        let factor = MAX_FACTOR.min(safety * factors[best]);
        if new_order == order && (1.0..HOLD_FACTOR).contains(&factor) {
            return;
        }
        self.order = new_order;
        let factor = factor.max(self.dt_min / self.h);
        self.change_d(self.order, factor);
        self.h *= factor;
        self.n_equal = 0;
    }

    /// Rescale the differences for a step change by `factor` at order `order`.
    fn change_d(&mut self, order: usize, factor: f64) {
        let m = order + 1;
        let n = self.n;
        compute_r(order, factor, &mut self.r);
        compute_r(order, 1.0, &mut self.u);
        for i in 0..m {
            for j in 0..m {
                let mut s = 0.0;
                for k in 0..m {
                    s += self.r[i * m + k] * self.u[k * m + j];
                }
                self.ru[i * m + j] = s;
            }
        }
        // D_new[k] = Σ_i RU[i][k] D[i]
        self.dtmp[..m * n].fill(0.0);
        for k in 0..m {
            let out = &mut self.dtmp[k * n..(k + 1) * n];
            for i in 0..m {
                let w = self.ru[i * m + k];
                if w != 0.0 {
                    let src = &self.d[i * n..(i + 1) * n];
                    for (o, s) in out.iter_mut().zip(src) {
                        *o += w * s;
                    }
                }
            }
        }
        self.d[..m * n].copy_from_slice(&self.dtmp[..m * n]);
    }
}
