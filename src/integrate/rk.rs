//! Explicit Runge-Kutta methods: one core (`RkWork::step`) driven by Butcher tableaus
//! held as `const` data, a fixed-step driver (RK4, RK6) and an adaptive driver with embedded
//! error estimation (RKF45, RKF78).
//!
//! Adaptive step control follows Hairer, Nørsett & Wanner, *Solving Ordinary Differential
//! Equations I* (2nd ed., 1993), section II.4: weighted RMS error norm (eq. 4.11), a step is
//! accepted when `err <= 1`. After an accepted step the new step is the PI controller of
//! Gustafsson (1991), Hairer & Wanner, *Solving ODEs II*, eq. IV.2.43c:
//! `h * SAFETY * err_n^(-0.7/k) * err_{n-1}^(0.4/k)`, `k = q + 1`, `q` the lower embedded
//! order, clamped to `[FAC_MIN, FAC_MAX]`, no growth right after a rejection. After a rejection
//! it is the I controller `h * max(FAC_MIN, SAFETY * err^(-1/k))` (HNW I, eq. II.4.13). Both
//! embedded pairs are used with local extrapolation (the higher-order solution is propagated).

use super::dense::{DenseRk, Sink, StepData};
use super::{
    all_finite, fixed_step_count, fixed_step_time, wrms_norm2, DriverResult, IntegrateError,
    IntegratorConfig, OdeSystem, Stats,
};

/// An explicit Runge-Kutta method: `k_i = f(t + c_i h, y + h Σ_{j<i} a_ij k_j)`,
/// `y_new = y + h Σ b_i k_i`; optionally an embedded `ŷ = y + h Σ b̂_i k_i` for error control.
#[derive(Debug)]
pub struct Tableau {
    /// Short name.
    pub name: &'static str,
    /// Where the coefficients come from.
    pub source: &'static str,
    /// Order of the propagated solution `b`.
    pub order: u32,
    /// Order of the embedded solution `b_hat` (0 when there is none).
    pub embedded_order: u32,
    /// Nodes `c_i`.
    pub c: &'static [f64],
    /// Strictly lower-triangular coefficients: row `i` has `i` entries `a_i0 .. a_i(i-1)`.
    pub a: &'static [&'static [f64]],
    /// Weights of the propagated solution.
    pub b: &'static [f64],
    /// Weights of the embedded solution (empty when the method is fixed-step only).
    pub b_hat: &'static [f64],
}

impl Tableau {
    /// Number of stages.
    pub fn stages(&self) -> usize {
        self.b.len()
    }
}

/// Classic 4th-order Runge-Kutta (Kutta 1901); Hairer, Nørsett & Wanner I, Table II.1.2 (left).
pub const RK4: Tableau = Tableau {
    name: "RK4",
    source: "Kutta (1901); Hairer-Norsett-Wanner, Solving ODEs I, Table II.1.2",
    order: 4,
    embedded_order: 0,
    c: &[0.0, 0.5, 0.5, 1.0],
    a: &[&[], &[0.5], &[0.0, 0.5], &[0.0, 0.0, 1.0]],
    b: &[1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
    b_hat: &[],
};

/// Butcher's 7-stage 6th-order method with rational coefficients: J. C. Butcher, "On
/// Runge-Kutta processes of high order", J. Austral. Math. Soc. 4 (1964) 179-194; also
/// Butcher, *Numerical Methods for Ordinary Differential Equations* (2008), section 324.
/// Seven stages is the minimum for order 6 (Butcher 1964).
///
/// Stability: R(z) = Σ_{k<=6} z^k/k! + γ z^7 with γ = b7 a76 a65 a54 a43 a32 a21 = -1/2160
/// (the same value for Butcher's other 7-stage tableau with c = (0, 1/3, 2/3, 1/3, 5/6, 1/6, 1)
/// and for Luther's 1968 method: it appears forced for 7 stages). Since γ < 1/7!, on the imaginary axis
/// |R(iy)|^2 = 1 + y^8/756 + O(y^9) > 1: the method is *weakly unstable* for undamped
/// oscillations, growth ~ (ωh)^8/1512 per step (4e-8 at ωh = 0.3, 2.6e-6 at ωh = 0.5).
/// Prefer RK4 (stable up to ωh = 2√2) or a small ωh for long undamped runs.
pub const RK6_BUTCHER: Tableau = Tableau {
    name: "Butcher RK6",
    source: "Butcher, J. Austral. Math. Soc. 4 (1964) 179-194, 7-stage order 6",
    order: 6,
    embedded_order: 0,
    c: &[0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0 / 3.0, 0.5, 0.5, 1.0],
    a: &[
        &[],
        &[1.0 / 3.0],
        &[0.0, 2.0 / 3.0],
        &[1.0 / 12.0, 1.0 / 3.0, -1.0 / 12.0],
        &[-1.0 / 16.0, 9.0 / 8.0, -3.0 / 16.0, -3.0 / 8.0],
        &[0.0, 9.0 / 8.0, -3.0 / 8.0, -3.0 / 4.0, 1.0 / 2.0],
        &[
            9.0 / 44.0,
            -9.0 / 11.0,
            63.0 / 44.0,
            18.0 / 11.0,
            0.0,
            -16.0 / 11.0,
        ],
    ],
    b: &[
        11.0 / 120.0,
        0.0,
        27.0 / 40.0,
        27.0 / 40.0,
        -4.0 / 15.0,
        -4.0 / 15.0,
        11.0 / 120.0,
    ],
    b_hat: &[],
};

/// Runge-Kutta-Fehlberg 4(5): E. Fehlberg, "Low-order classical Runge-Kutta formulas with
/// stepsize control and their application to some heat transfer problems", NASA TR R-315
/// (1969), Table III; Hairer-Nørsett-Wanner I, Table II.5.1. Propagates the 5th-order
/// solution (local extrapolation, as in Shampine & Watts' RKF45 code).
pub const RKF45: Tableau = Tableau {
    name: "RKF45",
    source: "Fehlberg, NASA TR R-315 (1969); Hairer-Norsett-Wanner I, Table II.5.1",
    order: 5,
    embedded_order: 4,
    c: &[0.0, 1.0 / 4.0, 3.0 / 8.0, 12.0 / 13.0, 1.0, 1.0 / 2.0],
    a: &[
        &[],
        &[1.0 / 4.0],
        &[3.0 / 32.0, 9.0 / 32.0],
        &[1932.0 / 2197.0, -7200.0 / 2197.0, 7296.0 / 2197.0],
        &[439.0 / 216.0, -8.0, 3680.0 / 513.0, -845.0 / 4104.0],
        &[
            -8.0 / 27.0,
            2.0,
            -3544.0 / 2565.0,
            1859.0 / 4104.0,
            -11.0 / 40.0,
        ],
    ],
    b: &[
        16.0 / 135.0,
        0.0,
        6656.0 / 12825.0,
        28561.0 / 56430.0,
        -9.0 / 50.0,
        2.0 / 55.0,
    ],
    b_hat: &[
        25.0 / 216.0,
        0.0,
        1408.0 / 2565.0,
        2197.0 / 4104.0,
        -1.0 / 5.0,
        0.0,
    ],
};

/// Runge-Kutta-Fehlberg 7(8), 13 stages: E. Fehlberg, "Classical fifth-, sixth-, seventh-,
/// and eighth-order Runge-Kutta formulas with stepsize control", NASA TR R-287 (1968),
/// Table X; Hairer-Nørsett-Wanner I, Table II.5.4 (the error estimate is
/// `41/840 (k1 + k11 - k12 - k13) h`). Propagates the 8th-order solution.
pub const RKF78: Tableau = Tableau {
    name: "RKF78",
    source: "Fehlberg, NASA TR R-287 (1968), Table X; Hairer-Norsett-Wanner I, Table II.5.4",
    order: 8,
    embedded_order: 7,
    c: &[
        0.0,
        2.0 / 27.0,
        1.0 / 9.0,
        1.0 / 6.0,
        5.0 / 12.0,
        1.0 / 2.0,
        5.0 / 6.0,
        1.0 / 6.0,
        2.0 / 3.0,
        1.0 / 3.0,
        1.0,
        0.0,
        1.0,
    ],
    a: &[
        &[],
        &[2.0 / 27.0],
        &[1.0 / 36.0, 1.0 / 12.0],
        &[1.0 / 24.0, 0.0, 1.0 / 8.0],
        &[5.0 / 12.0, 0.0, -25.0 / 16.0, 25.0 / 16.0],
        &[1.0 / 20.0, 0.0, 0.0, 1.0 / 4.0, 1.0 / 5.0],
        &[
            -25.0 / 108.0,
            0.0,
            0.0,
            125.0 / 108.0,
            -65.0 / 27.0,
            125.0 / 54.0,
        ],
        &[
            31.0 / 300.0,
            0.0,
            0.0,
            0.0,
            61.0 / 225.0,
            -2.0 / 9.0,
            13.0 / 900.0,
        ],
        &[
            2.0,
            0.0,
            0.0,
            -53.0 / 6.0,
            704.0 / 45.0,
            -107.0 / 9.0,
            67.0 / 90.0,
            3.0,
        ],
        &[
            -91.0 / 108.0,
            0.0,
            0.0,
            23.0 / 108.0,
            -976.0 / 135.0,
            311.0 / 54.0,
            -19.0 / 60.0,
            17.0 / 6.0,
            -1.0 / 12.0,
        ],
        &[
            2383.0 / 4100.0,
            0.0,
            0.0,
            -341.0 / 164.0,
            4496.0 / 1025.0,
            -301.0 / 82.0,
            2133.0 / 4100.0,
            45.0 / 82.0,
            45.0 / 164.0,
            18.0 / 41.0,
        ],
        &[
            3.0 / 205.0,
            0.0,
            0.0,
            0.0,
            0.0,
            -6.0 / 41.0,
            -3.0 / 205.0,
            -3.0 / 41.0,
            3.0 / 41.0,
            6.0 / 41.0,
            0.0,
        ],
        &[
            -1777.0 / 4100.0,
            0.0,
            0.0,
            -341.0 / 164.0,
            4496.0 / 1025.0,
            -289.0 / 82.0,
            2193.0 / 4100.0,
            51.0 / 82.0,
            33.0 / 164.0,
            12.0 / 41.0,
            0.0,
            1.0,
        ],
    ],
    b: &[
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        34.0 / 105.0,
        9.0 / 35.0,
        9.0 / 35.0,
        9.0 / 280.0,
        9.0 / 280.0,
        0.0,
        41.0 / 840.0,
        41.0 / 840.0,
    ],
    b_hat: &[
        41.0 / 840.0,
        0.0,
        0.0,
        0.0,
        0.0,
        34.0 / 105.0,
        9.0 / 35.0,
        9.0 / 35.0,
        9.0 / 280.0,
        9.0 / 280.0,
        41.0 / 840.0,
        0.0,
        0.0,
    ],
};

/// Safety factor of the step-size controller (HNW I, eq. II.4.13).
pub const SAFETY: f64 = 0.9;
/// Smallest step-size ratio per step.
pub const FAC_MIN: f64 = 0.2;
/// Largest step-size ratio per step.
pub const FAC_MAX: f64 = 5.0;

/// Preallocated stage buffers for one tableau and one state dimension.
pub(crate) struct RkWork {
    n: usize,
    /// Stage derivatives, stage-major: `k[i*n .. (i+1)*n]`.
    pub k: Vec<f64>,
    ytmp: Vec<f64>,
    /// Result of the last [`RkWork::step`].
    pub ynew: Vec<f64>,
    /// Error estimate `h Σ (b_i - b̂_i) k_i` of the last step (adaptive tableaus only).
    pub err: Vec<f64>,
    /// `b - b_hat`.
    d: Vec<f64>,
}

impl RkWork {
    pub(crate) fn new(tab: &Tableau, n: usize) -> Self {
        let s = tab.stages();
        let d = if tab.b_hat.is_empty() {
            Vec::new()
        } else {
            tab.b.iter().zip(tab.b_hat).map(|(b, bh)| b - bh).collect()
        };
        Self {
            n,
            k: vec![0.0; s * n],
            ytmp: vec![0.0; n],
            ynew: vec![0.0; n],
            err: vec![0.0; if d.is_empty() { 0 } else { n }],
            d,
        }
    }

    /// One step of size `h` from `(t, y)`; result in `self.ynew` (and `self.err`).
    /// Exactly `tab.stages()` rhs evaluations, one fewer when `k1_ready` (the first stage
    /// `f(t, y)` is already in `self.k[..n]`: FSAL reuse by the dense drivers).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn step(
        &mut self,
        sys: &mut dyn OdeSystem,
        tab: &Tableau,
        t: f64,
        y: &[f64],
        h: f64,
        k1_ready: bool,
        stats: &mut Stats,
    ) {
        let n = self.n;
        let s = tab.stages();
        for i in 0..s {
            let (done, rest) = self.k.split_at_mut(i * n);
            let ki = &mut rest[..n];
            if i == 0 {
                if !k1_ready {
                    sys.rhs(t, y, ki);
                }
            } else {
                self.ytmp.copy_from_slice(y);
                for (j, &aij) in tab.a[i].iter().enumerate() {
                    if aij != 0.0 {
                        let ha = h * aij;
                        let kj = &done[j * n..(j + 1) * n];
                        for (yt, kv) in self.ytmp.iter_mut().zip(kj) {
                            *yt += ha * kv;
                        }
                    }
                }
                sys.rhs(t + tab.c[i] * h, &self.ytmp, ki);
            }
        }
        stats.rhs_evals += if k1_ready { s as u64 - 1 } else { s as u64 };
        self.ynew.copy_from_slice(y);
        for (i, &bi) in tab.b.iter().enumerate() {
            if bi != 0.0 {
                let hb = h * bi;
                let ki = &self.k[i * n..(i + 1) * n];
                for (yn, kv) in self.ynew.iter_mut().zip(ki) {
                    *yn += hb * kv;
                }
            }
        }
        if !self.d.is_empty() {
            self.err.fill(0.0);
            for (i, &di) in self.d.iter().enumerate() {
                if di != 0.0 {
                    let hd = h * di;
                    let ki = &self.k[i * n..(i + 1) * n];
                    for (e, kv) in self.err.iter_mut().zip(ki) {
                        *e += hd * kv;
                    }
                }
            }
        }
    }
}

/// Fixed-step driver: steps of exactly `dt` on the grid `t0 + k dt`, the last one shortened
/// to land on `t_end`. `dense.tab` is the method; its continuous extension is used only when
/// the sink is dense (then the FSAL stage `f(t1, y1)` is evaluated after each step and reused
/// as the next step's first stage).
#[allow(clippy::too_many_arguments)]
pub(crate) fn fixed<S: Sink>(
    sys: &mut dyn OdeSystem,
    dense: &'static DenseRk,
    dt: f64,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    sink: &mut S,
    stats: &mut Stats,
) -> DriverResult {
    let tab = dense.tab;
    let n = y.len();
    let mut w = RkWork::new(tab, n);
    let mut f1 = vec![0.0; if S::DENSE { n } else { 0 }];
    let mut k1_ready = false;
    let nsteps = fixed_step_count(t0, t_end, dt);
    let mut t = t0;
    for k in 0..nsteps {
        let t1 = fixed_step_time(t0, t_end, dt, k + 1, nsteps);
        let h = t1 - t;
        w.step(sys, tab, t, y, h, k1_ready, stats);
        if !all_finite(&w.ynew) {
            return Err(IntegrateError::NonFinite { t });
        }
        y.copy_from_slice(&w.ynew);
        let t_prev = t;
        t = t1;
        stats.steps += 1;
        let flow = if S::DENSE {
            sys.rhs(t, y, &mut f1);
            stats.rhs_evals += 1;
            let data = StepData::Rk {
                tab: dense,
                k: &w.k,
                f1: &f1,
            };
            let flow = sink.accept(sys, stats, t_prev, t, h, y, data);
            w.k[..n].copy_from_slice(&f1);
            k1_ready = true;
            flow
        } else {
            sink.accept(sys, stats, t_prev, t, h, y, StepData::None)
        };
        if flow.is_break() {
            break;
        }
    }
    Ok(t)
}

/// Adaptive driver for embedded pairs (HNW I, section II.4). Dense sinks as in [`fixed`]; a
/// rejected attempt keeps its first stage (same `t`, `y`) when the sink is dense.
#[allow(clippy::too_many_arguments)]
pub(crate) fn adaptive<S: Sink>(
    sys: &mut dyn OdeSystem,
    dense: &'static DenseRk,
    cfg: &IntegratorConfig,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    sink: &mut S,
    stats: &mut Stats,
) -> DriverResult {
    let tab = dense.tab;
    let n = y.len();
    let mut w = RkWork::new(tab, n);
    let mut f1 = vec![0.0; if S::DENSE { n } else { 0 }];
    let mut k1_ready = false;
    let k = tab.order.min(tab.embedded_order) as f64 + 1.0;
    let expo = 1.0 / k;
    let (alpha, beta) = (0.7 / k, 0.4 / k);
    // previous accepted error norm for the PI controller (DOPRI5's floor of 1e-4)
    let mut err_old: f64 = 1.0;
    let (dt_min, dt_max) = (cfg.dt_min_s, cfg.dt_max_s);
    let mut h = cfg.dt_s.clamp(dt_min, dt_max);
    let mut t = t0;
    let mut last_rejected = false;
    while t < t_end {
        let remaining = t_end - t;
        let last = h * 1.01 >= remaining;
        if last {
            h = remaining;
        }
        if t + h == t {
            return Err(IntegrateError::StepTooSmall { t, dt: h });
        }
        w.step(sys, tab, t, y, h, k1_ready, stats);
        // k[..n] now holds f(t, y) whatever happens next (reused by a dense retry)
        k1_ready = S::DENSE;
        let errn = wrms_norm2(&w.err, y, &w.ynew, cfg.rtol, cfg.atol);
        if errn.is_finite() && errn <= 1.0 && all_finite(&w.ynew) {
            y.copy_from_slice(&w.ynew);
            let t_prev = t;
            t = if last { t_end } else { t + h };
            stats.steps += 1;
            let flow = if S::DENSE {
                sys.rhs(t, y, &mut f1);
                stats.rhs_evals += 1;
                let data = StepData::Rk {
                    tab: dense,
                    k: &w.k,
                    f1: &f1,
                };
                let flow = sink.accept(sys, stats, t_prev, t, h, y, data);
                w.k[..n].copy_from_slice(&f1);
                flow
            } else {
                sink.accept(sys, stats, t_prev, t, h, y, StepData::None)
            };
            if flow.is_break() {
                break;
            }
            let fac_max = if last_rejected { 1.0 } else { FAC_MAX };
            let e = errn.max(1e-10);
            let fac =
                (SAFETY * libm::pow(e, -alpha) * libm::pow(err_old, beta)).clamp(FAC_MIN, fac_max);
            err_old = errn.max(1e-4);
            h = (h * fac).clamp(dt_min, dt_max);
            last_rejected = false;
        } else {
            stats.rejected += 1;
            let finite = errn.is_finite();
            let fac = if finite {
                (SAFETY * libm::pow(errn, -expo)).clamp(FAC_MIN, 1.0)
            } else {
                0.25
            };
            h *= fac;
            last_rejected = true;
            if h < dt_min {
                return Err(if finite {
                    IntegrateError::StepTooSmall { t, dt: h }
                } else {
                    IntegrateError::NonFinite { t }
                });
            }
        }
    }
    Ok(t)
}
