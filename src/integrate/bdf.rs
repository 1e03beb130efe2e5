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
}

impl Bdf {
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
    let n = y.len();
    let max_order = (cfg.bdf_max_order as usize).clamp(1, MAX_ORDER);
    let (rtol, atol) = (cfg.rtol, cfg.atol);
    let (dt_min, dt_max) = (cfg.dt_min_s, cfg.dt_max_s);
    let newton_tol = (10.0 * f64::EPSILON / rtol).max(0.03f64.min(rtol.sqrt()));
    let mut nm = NewtonMatrix::new(n, sys.bandwidth());

    let mut gamma = [0.0; MAX_ORDER + 2];
    let mut error_const = [0.0; MAX_ORDER + 2];
    for k in 0..MAX_ORDER + 2 {
        gamma[k] = (1..=k).map(|j| 1.0 / j as f64).sum();
        error_const[k] = 1.0 / (k as f64 + 1.0);
    }
    let mut b = Bdf {
        n,
        d: vec![0.0; (MAX_ORDER + 3) * n],
        dtmp: vec![0.0; (MAX_ORDER + 1) * n],
        r: [0.0; 36],
        u: [0.0; 36],
        ru: [0.0; 36],
        gamma,
        error_const,
    };

    let mut h = cfg.dt_s.clamp(dt_min, dt_max);
    let mut t = t0;
    let mut order = 1usize;
    let mut n_equal = 0usize;
    b.d[..n].copy_from_slice(y);
    {
        let (_, rest) = b.d.split_at_mut(n);
        sys.rhs(t0, y, &mut rest[..n]);
        stats.rhs_evals += 1;
        if !all_finite(&rest[..n]) {
            return Err(IntegrateError::NonFinite { t: t0 });
        }
        for v in &mut rest[..n] {
            *v *= h;
        }
    }

    let mut y_pred = vec![0.0; n];
    let mut y_new = vec![0.0; n];
    let mut dvec = vec![0.0; n];
    let mut psi = vec![0.0; n];
    let mut scale = vec![0.0; n];
    let mut f = vec![0.0; n];
    let mut f0 = vec![0.0; n];
    let mut dy = vec![0.0; n];
    let mut jac_valid = false;
    let mut lu_c: Option<f64> = None;
    // Newton contraction rate measured with the current LU and the current c (ode15s keeps it
    // across steps so that a single iteration can be accepted; Shampine & Reichelt 2.3)
    let mut lu_rate: Option<(f64, f64)> = None;
    let floor = atol / rtol;

    while t < t_end {
        // --- the step size for this attempt: dt_max, then landing on t_end
        if h > dt_max {
            b.change_d(order, dt_max / h);
            h = dt_max;
            n_equal = 0;
        }
        let remaining = t_end - t;
        let last = h * 1.01 >= remaining;
        if last && h != remaining {
            b.change_d(order, remaining / h);
            h = remaining;
            n_equal = 0;
        }
        let t_new = if last { t_end } else { t + h };
        if t_new == t {
            return Err(IntegrateError::StepTooSmall { t, dt: h });
        }

        // --- predictor and corrector constants
        y_pred.fill(0.0);
        for k in 0..=order {
            for (p, v) in y_pred.iter_mut().zip(&b.d[k * n..(k + 1) * n]) {
                *p += v;
            }
        }
        psi.fill(0.0);
        for k in 1..=order {
            let g = b.gamma[k] / b.gamma[order];
            for (p, v) in psi.iter_mut().zip(&b.d[k * n..(k + 1) * n]) {
                *p += g * v;
            }
        }
        for (s, p) in scale.iter_mut().zip(&y_pred) {
            *s = atol + rtol * p.abs();
        }
        let c = h / b.gamma[order];

        // --- Newton, rebuilding J (once per step attempt) / refactoring as needed
        let mut jac_current = false;
        let mut failure: Failure;
        let mut converged = false;
        let mut n_iter = 0usize;
        let mut have_f0 = false;
        loop {
            if !jac_valid {
                sys.rhs(t_new, &y_pred, &mut f0);
                stats.rhs_evals += 1;
                if !all_finite(&f0) {
                    // the Newton iteration's first evaluation, and it failed
                    stats.newton_iterations += 1;
                    failure = Failure::NonFinite;
                    break;
                }
                nm.compute_jacobian(sys, t_new, &y_pred, &f0, floor, stats);
                jac_valid = true;
                jac_current = true;
                have_f0 = true;
                lu_c = None;
            }
            let need_lu = match lu_c {
                None => true,
                Some(c_old) => (c / c_old - 1.0).abs() > CC_MAX,
            };
            if need_lu {
                lu_rate = None;
                if nm.factor(c, stats) {
                    lu_c = Some(c);
                } else {
                    lu_c = None;
                    failure = Failure::Singular;
                    if jac_current {
                        break;
                    }
                    jac_valid = false;
                    continue;
                }
            }
            let c_lu = lu_c.unwrap_or(c);

            // modified Newton iteration (Shampine & Reichelt section 2.3)
            y_new.copy_from_slice(&y_pred);
            dvec.fill(0.0);
            let mut dy_norm_old: Option<f64> = None;
            converged = false;
            failure = Failure::Diverged;
            for k in 0..NEWTON_MAXITER {
                n_iter = k + 1;
                stats.newton_iterations += 1;
                if k == 0 && have_f0 {
                    f.copy_from_slice(&f0);
                    have_f0 = false;
                } else {
                    sys.rhs(t_new, &y_new, &mut f);
                    stats.rhs_evals += 1;
                }
                if !all_finite(&f) {
                    failure = Failure::NonFinite;
                    break;
                }
                for i in 0..n {
                    dy[i] = c * f[i] - psi[i] - dvec[i];
                }
                if !nm.solve(&mut dy) {
                    failure = Failure::Singular;
                    break;
                }
                let dy_norm = rms_scaled(&dy, &scale, 1.0);
                // first iteration: the rate remembered from earlier steps with this LU
                let rate = match dy_norm_old {
                    Some(o) => Some(dy_norm / o),
                    None => lu_rate
                        .filter(|&(cr, r)| cr == c && r < 1.0)
                        .map(|(_, r)| r),
                };
                if let (Some(r), Some(_)) = (rate, dy_norm_old) {
                    if r >= 1.0
                        || r.powi((NEWTON_MAXITER - k) as i32) / (1.0 - r) * dy_norm > newton_tol
                    {
                        break;
                    }
                }
                for i in 0..n {
                    y_new[i] += dy[i];
                    dvec[i] += dy[i];
                }
                if dy_norm == 0.0 || rate.is_some_and(|r| r / (1.0 - r) * dy_norm < newton_tol) {
                    if dy_norm_old.is_some() {
                        lu_rate = rate.map(|r| (c, r));
                    }
                    converged = true;
                    break;
                }
                if !dy_norm.is_finite() {
                    failure = Failure::NonFinite;
                    break;
                }
                if dy_norm_old.is_some() {
                    lu_rate = rate.map(|r| (c, r));
                }
                dy_norm_old = Some(dy_norm);
            }
            have_f0 = false;
            if converged {
                break;
            }
            if !jac_current {
                jac_valid = false;
                continue;
            }
            if c_lu != c {
                // current J, stale LU: one more try with the exact matrix
                lu_c = None;
                continue;
            }
            break;
        }

        if !converged {
            stats.rejected += 1;
            b.change_d(order, 0.5);
            h *= 0.5;
            n_equal = 0;
            if h < dt_min {
                return Err(match failure {
                    Failure::NonFinite => IntegrateError::NonFinite { t },
                    Failure::Singular => IntegrateError::SingularMatrix { t },
                    Failure::Diverged => IntegrateError::NewtonFailed { t },
                });
            }
            continue;
        }

        // --- error test
        let safety = 0.9 * (2 * NEWTON_MAXITER + 1) as f64 / (2 * NEWTON_MAXITER + n_iter) as f64;
        for (s, v) in scale.iter_mut().zip(&y_new) {
            *s = atol + rtol * v.abs();
        }
        let error_norm = rms_scaled(&dvec, &scale, b.error_const[order]);
        if error_norm.is_nan() || error_norm > 1.0 {
            stats.rejected += 1;
            let factor = if error_norm.is_finite() {
                MIN_FACTOR.max(safety * error_norm.powf(-1.0 / (order as f64 + 1.0)))
            } else {
                MIN_FACTOR
            };
            b.change_d(order, factor);
            h *= factor;
            n_equal = 0;
            if h < dt_min {
                return Err(if error_norm.is_finite() {
                    IntegrateError::StepTooSmall { t, dt: h }
                } else {
                    IntegrateError::NonFinite { t }
                });
            }
            continue;
        }

        // --- accept
        stats.steps += 1;
        n_equal += 1;
        let t_prev = t;
        t = t_new;
        y.copy_from_slice(&y_new);
        {
            // D[q+2] = d - D[q+1]; D[q+1] = d; D[i] += D[i+1] for i = q..0
            let q = order;
            let (lo, hi) = b.d.split_at_mut((q + 2) * n);
            let dq1 = &mut lo[(q + 1) * n..];
            for ((dq2, dq1), dv) in hi[..n].iter_mut().zip(dq1.iter_mut()).zip(&dvec) {
                *dq2 = dv - *dq1;
                *dq1 = *dv;
            }
            for k in (0..=q).rev() {
                let (lo, hi) = b.d.split_at_mut((k + 1) * n);
                for (a, v) in lo[k * n..].iter_mut().zip(&hi[..n]) {
                    *a += v;
                }
            }
        }
        // dense output: D[0..=order] now holds the differences of the interpolating polynomial
        // through y_{n+1}, y_n, ... at step h (Shampine & Reichelt 1997, section 2.2)
        let data = if S::DENSE {
            StepData::Bdf {
                d: &b.d[..(order + 1) * n],
                order,
            }
        } else {
            StepData::None
        };
        if sink.accept(sys, stats, t_prev, t, h, y, data).is_break() {
            break;
        }
        if n_equal < order + 1 {
            continue;
        }

        // --- order and step selection among q-1, q, q+1
        let err_m = if order > 1 {
            rms_scaled(
                &b.d[order * n..(order + 1) * n],
                &scale,
                b.error_const[order - 1],
            )
        } else {
            f64::INFINITY
        };
        let err_p = if order < max_order {
            rms_scaled(
                &b.d[(order + 2) * n..(order + 3) * n],
                &scale,
                b.error_const[order + 1],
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
                e.powf(-1.0 / k as f64)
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
            continue;
        }
        order = new_order;
        let factor = factor.max(dt_min / h);
        b.change_d(order, factor);
        h *= factor;
        n_equal = 0;
    }
    Ok(t)
}
