//! Adams-Bashforth-Moulton 4th order in PECE mode, fixed step, started with RK4.
//!
//! Predictor: 4-step Adams-Bashforth, corrector: 3-step Adams-Moulton (both order 4), with
//! the coefficients of Hairer, Nørsett & Wanner, *Solving ODEs I*, section III.1, Tables 1.1
//! and 1.2:
//!
//! ```text
//! P: y*_{n+1} = y_n + h/24 (55 f_n - 59 f_{n-1} + 37 f_{n-2} - 9 f_{n-3})
//! E: f*_{n+1} = f(t_{n+1}, y*_{n+1})
//! C: y_{n+1}  = y_n + h/24 (9 f*_{n+1} + 19 f_n - 5 f_{n-1} + f_{n-2})
//! E: f_{n+1}  = f(t_{n+1}, y_{n+1})
//! ```
//!
//! Two rhs evaluations per step. The first three steps are classic RK4 steps (global order 4,
//! so the start-up does not spoil the order). When the span is not a whole number of steps,
//! the final shortened step is an RK4 step, since the Adams formulas need equal spacing.
//!
//! Dense output: the cubic Hermite interpolant through `(y_n, f_n)` and `(y_{n+1}, f_{n+1})`
//! (order 3, local error `O(h^4)`, like the method's global error); `f_{n+1}` is the final E
//! of PECE, which the driver needs anyway, so it costs nothing (it is evaluated before the
//! observer instead of after it).

use super::dense::{Sink, StepData};
use super::rk::{RkWork, RK4};
use super::{
    all_finite, fixed_step_count, fixed_step_time, DriverResult, IntegrateError, OdeSystem, Stats,
};

/// AB4 predictor weights for `f_n, f_{n-1}, f_{n-2}, f_{n-3}` (times h/24).
pub const AB4: [f64; 4] = [55.0, -59.0, 37.0, -9.0];
/// AM4 corrector weights for `f_{n+1}, f_n, f_{n-1}, f_{n-2}` (times h/24).
pub const AM4: [f64; 4] = [9.0, 19.0, -5.0, 1.0];

pub(crate) fn integrate<S: Sink>(
    sys: &mut dyn OdeSystem,
    dt: f64,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    sink: &mut S,
    stats: &mut Stats,
) -> DriverResult {
    let n = y.len();
    let mut f1 = vec![0.0; if S::DENSE { n } else { 0 }];
    let nsteps = fixed_step_count(t0, t_end, dt);
    let mut rk = RkWork::new(&RK4, n);
    // f history ring: slot `head` holds f_n, slot (head + 4 - j) % 4 holds f_{n-j}.
    let mut fh = vec![0.0; 4 * n];
    let mut head = 0usize;
    let mut yp = vec![0.0; n];
    let mut fp = vec![0.0; n];
    sys.rhs(t0, y, &mut fh[..n]);
    stats.rhs_evals += 1;
    let mut t = t0;
    for k in 0..nsteps {
        let t1 = fixed_step_time(t0, t_end, dt, k + 1, nsteps);
        let h = t1 - t;
        let equal = ((h - dt) / dt).abs() < 1e-6;
        let next = (head + 1) % 4;
        if k < 3 || !equal {
            rk.step(sys, &RK4, t, y, h, false, stats);
            if !all_finite(&rk.ynew) {
                return Err(IntegrateError::NonFinite { t });
            }
            y.copy_from_slice(&rk.ynew);
        } else {
            let s = |j: usize| ((head + 4 - j) % 4) * n;
            let (f0, f1, f2, f3) = (s(0), s(1), s(2), s(3));
            let c = h / 24.0;
            for i in 0..n {
                yp[i] = y[i]
                    + c * (AB4[0] * fh[f0 + i]
                        + AB4[1] * fh[f1 + i]
                        + AB4[2] * fh[f2 + i]
                        + AB4[3] * fh[f3 + i]);
            }
            sys.rhs(t1, &yp, &mut fp);
            stats.rhs_evals += 1;
            for i in 0..n {
                yp[i] = y[i]
                    + c * (AM4[0] * fp[i]
                        + AM4[1] * fh[f0 + i]
                        + AM4[2] * fh[f1 + i]
                        + AM4[3] * fh[f2 + i]);
            }
            if !all_finite(&yp) {
                return Err(IntegrateError::NonFinite { t });
            }
            y.copy_from_slice(&yp);
        }
        let t_prev = t;
        t = t1;
        stats.steps += 1;
        let flow = if S::DENSE {
            sys.rhs(t, y, &mut f1);
            stats.rhs_evals += 1;
            let data = StepData::Hermite {
                f0: &fh[head * n..(head + 1) * n],
                f1: &f1,
            };
            sink.accept(sys, stats, t_prev, t, h, y, data)
        } else {
            sink.accept(sys, stats, t_prev, t, h, y, StepData::None)
        };
        if flow.is_break() {
            break;
        }
        if k + 1 < nsteps {
            if S::DENSE {
                fh[next * n..(next + 1) * n].copy_from_slice(&f1);
            } else {
                sys.rhs(t, y, &mut fh[next * n..(next + 1) * n]);
                stats.rhs_evals += 1;
            }
            head = next;
        }
    }
    Ok(t)
}
