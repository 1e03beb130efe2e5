//! Signal tools for the checks of every workbench: mean, period by mean crossings,
//! detrending, per-cycle peak-to-peak and envelopes, observed order of convergence, and
//! the one bracketing root finder ([`find_root`]) every workbench uses. Pure functions on
//! sampled series `(t, x)`; `t` is increasing.

/// Arithmetic mean (0 for an empty slice).
pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len().max(1) as f64
}

/// Largest |a_i - b_i| over the common length.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Times at which `x` crosses `level` upward (from below to at-or-above), linearly
/// interpolated between samples.
pub fn upward_crossings(t: &[f64], x: &[f64], level: f64) -> Vec<f64> {
    let mut cross = Vec::new();
    for i in 1..x.len().min(t.len()) {
        let (a, b) = (x[i - 1] - level, x[i] - level);
        if a < 0.0 && b >= 0.0 {
            cross.push(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a));
        }
    }
    cross
}

/// Mean period of `x(t)` from its upward crossings of its mean (linear interpolation):
/// (last crossing − first) / (crossings − 1). `None` with fewer than 3 crossings.
pub fn period(t: &[f64], x: &[f64]) -> Option<f64> {
    let cross = upward_crossings(t, x, mean(x));
    if cross.len() < 3 {
        return None;
    }
    Some((cross[cross.len() - 1] - cross[0]) / (cross.len() - 1) as f64)
}

/// `x` minus its centred moving average over `win` (same units as `t`), on the samples
/// at least `win/2` from either end (slow drifts such as the gravity-gradient breathing in
/// orbit would otherwise hide the mean crossings). Returns `(t, x − average)`.
pub fn detrend(t: &[f64], x: &[f64], win: f64) -> (Vec<f64>, Vec<f64>) {
    let n = x.len().min(t.len());
    let mut out = Vec::with_capacity(n);
    let mut tt = Vec::with_capacity(n);
    if n == 0 {
        return (tt, out);
    }
    let (mut lo, mut hi, mut sum) = (0usize, 0usize, 0.0);
    for i in 0..n {
        while hi < n && t[hi] <= t[i] + 0.5 * win {
            sum += x[hi];
            hi += 1;
        }
        while t[lo] < t[i] - 0.5 * win {
            sum -= x[lo];
            lo += 1;
        }
        if t[i] - t[0] >= 0.5 * win && t[n - 1] - t[i] >= 0.5 * win {
            out.push(x[i] - sum / (hi - lo) as f64);
            tt.push(t[i]);
        }
    }
    (tt, out)
}

/// [`period`] after [`detrend`] over `win`.
pub fn period_detrended(t: &[f64], x: &[f64], win: f64) -> Option<f64> {
    let (tt, out) = detrend(t, x, win);
    period(&tt, &out)
}

/// One window of a per-cycle measurement.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Window {
    /// Window start and end.
    pub t0: f64,
    pub t1: f64,
    /// max − min of the samples inside.
    pub peak_to_peak: f64,
    /// max |x| of the samples inside.
    pub peak_abs: f64,
}

/// Peak-to-peak and peak |x| in consecutive windows `[t0 + k w, t0 + (k+1) w)` of length
/// `w` (e.g. one period, for a cycle-by-cycle envelope). Only complete windows are kept.
pub fn per_window(t: &[f64], x: &[f64], w: f64) -> Vec<Window> {
    let n = x.len().min(t.len());
    let mut out = Vec::new();
    if n == 0 || w.is_nan() || w <= 0.0 {
        return out;
    }
    let mut start = t[0];
    let (mut lo, mut hi, mut pk) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for i in 0..n {
        while t[i] >= start + w {
            if hi >= lo {
                out.push(Window {
                    t0: start,
                    t1: start + w,
                    peak_to_peak: hi - lo,
                    peak_abs: pk,
                });
            }
            start += w;
            lo = f64::INFINITY;
            hi = f64::NEG_INFINITY;
            pk = 0.0;
        }
        lo = lo.min(x[i]);
        hi = hi.max(x[i]);
        pk = pk.max(x[i].abs());
    }
    out
}

/// Median (NaN for an empty slice; NaNs sort last).
pub fn median(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    let mut v = x.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// One dip of a per-cycle envelope: a run of consecutive cycles whose value is below a
/// threshold (see [`dips`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Dip {
    /// Start time of the deepest cycle of the dip.
    pub t: f64,
    /// Index of the deepest cycle.
    pub cycle: usize,
    /// Consecutive cycles below the threshold.
    pub cycles: usize,
    /// Value of the deepest cycle.
    pub min: f64,
}

/// Dips of a per-cycle series `x` (cycle start times `t`): maximal runs of consecutive
/// cycles with `x < threshold`, each reported at its deepest cycle. E.g. a cycle's swing
/// below half the run's median swing.
pub fn dips(t: &[f64], x: &[f64], threshold: f64) -> Vec<Dip> {
    let mut out: Vec<Dip> = Vec::new();
    let mut open = false;
    for (k, (&tk, &xk)) in t.iter().zip(x).enumerate() {
        if xk < threshold {
            match (open, out.last_mut()) {
                (true, Some(d)) => {
                    d.cycles += 1;
                    if xk < d.min {
                        d.min = xk;
                        d.t = tk;
                        d.cycle = k;
                    }
                }
                _ => out.push(Dip {
                    t: tk,
                    cycle: k,
                    cycles: 1,
                    min: xk,
                }),
            }
            open = true;
        } else {
            open = false;
        }
    }
    out
}

/// Observed order p from three grid spacings h1 > h2 > h3 and values f1, f2, f3:
/// (f1 − f2)/(f2 − f3) = (h1^p − h2^p)/(h2^p − h3^p), solved by bisection on p in (0.2, 8).
/// NaN when no order in that range fits.
pub fn observed_order(h: [f64; 3], f: [f64; 3]) -> f64 {
    let r = (f[0] - f[1]) / (f[1] - f[2]);
    let g = |p: f64| {
        (libm::pow(h[0], p) - libm::pow(h[1], p)) / (libm::pow(h[1], p) - libm::pow(h[2], p)) - r
    };
    bisect(g, 0.2, 8.0, 1e-13).unwrap_or(f64::NAN)
}

/// Observed order from two errors at spacings h1 > h2: ln(e1/e2)/ln(h1/h2).
pub fn order_from_errors(h1: f64, e1: f64, h2: f64, e2: f64) -> f64 {
    libm::log(e1 / e2) / libm::log(h1 / h2)
}

/// A root of `f` in `[a, b]` (either order) to a bracket width of `tol`, by [`find_root`].
/// `None` when `f(a)` and `f(b)` have the same sign, when `f` is NaN at an end or inside
/// (an end that is exactly a root is returned as is).
pub fn bisect(f: impl Fn(f64) -> f64, a: f64, b: f64, tol: f64) -> Option<f64> {
    find_root_of(f, a, b, RootTol::width(tol)).ok().map(|r| r.x)
}

/// The first root of `f` above `lo` and at most `hi`: scan `steps` equal intervals for a
/// sign change ([`scan_sign_change`]), then [`find_root`] it to a bracket width of `tol`.
/// `None` when no sub-interval changes sign or `f` is NaN on the way.
pub fn first_root(f: impl Fn(f64) -> f64, lo: f64, hi: f64, steps: usize, tol: f64) -> Option<f64> {
    let (a, fa, b, fb) = scan_sign_change(&f, lo, hi, steps).ok()?;
    find_root(
        |x| Ok::<_, std::convert::Infallible>(f(x)),
        a,
        fa,
        b,
        fb,
        RootTol::width(tol),
    )
    .ok()
    .map(|r| r.x)
}

/// Stopping rules of [`find_root`]. It stops at the first of: an exact zero, a point with
/// `|f| <= f_tol` (residual; the given ends included), a bracket at most `x_tol` wide (width), no representable point
/// strictly inside the bracket (round-off), and fails after `max_evals` evaluations of `f`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootTol {
    /// Bracket width that ends the search, in units of x (>= 0). Too large: a root that
    /// coarse; 0 or below round-off of x: the search runs to adjacent floats (about
    /// 3 × 60 evaluations at most, see [`find_root`]).
    pub x_tol: f64,
    /// Residual |f| that ends the search (>= 0; 0: only an exact zero). Use it when each
    /// evaluation is expensive and |f| has a meaning (an angle, a distance).
    pub f_tol: f64,
    /// Most evaluations of `f` inside the bracket (the two ends are given). Default 200:
    /// above the ~3 log2(w / x_tol) the safeguard guarantees for any double-precision
    /// bracket, so only a caller's smaller cap can end in [`RootError::NotConverged`].
    pub max_evals: usize,
}

impl RootTol {
    /// Stop on the bracket width only (and exact zeros), 200 evaluations at most.
    pub fn width(x_tol: f64) -> Self {
        Self {
            x_tol,
            f_tol: 0.0,
            max_evals: 200,
        }
    }
}

/// Why [`find_root`] stopped with a root.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RootStop {
    /// `f(x) == 0` exactly.
    Zero,
    /// `|f(x)| <= f_tol`.
    Residual,
    /// The bracket is at most `x_tol` wide.
    Width,
    /// No representable point strictly inside the bracket (`x_tol` below round-off of x).
    Roundoff,
}

/// A root found by [`find_root`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Root {
    /// The root: the zero or residual point found, else the bracket end `b` (the end on the
    /// side of the given `f(b)`'s sign: past the crossing when a..b runs forward in time).
    /// The true root lies in the bracket, within `x_tol` of `x` on a width stop.
    pub x: f64,
    /// `f(x)`.
    pub fx: f64,
    /// Final bracket: `a` has the sign of the given `f(a)`, `b` the other sign (or 0).
    pub a: f64,
    pub b: f64,
    /// Evaluations of `f` made (the given ends not counted).
    pub evals: usize,
    pub stop: RootStop,
}

/// Why [`find_root`] found no root. `E` is the error type of a fallible `f`.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RootError<E = std::convert::Infallible> {
    /// `f(a)` and `f(b)` have the same sign: no root is bracketed.
    #[error(
        "no sign change on [{a}, {b}] (f = {fa:e} and {fb:e}): no root is bracketed there; \
         widen or move the interval, or check f"
    )]
    NoSignChange { a: f64, fa: f64, b: f64, fb: f64 },
    /// `f` was NaN at `x` (an end, or inside the bracket `[a, b]`).
    #[error(
        "f is NaN at x = {x} (bracket [{a}, {b}]): the function failed there, which is not a \
         root; check its inputs"
    )]
    NotANumber { x: f64, a: f64, b: f64 },
    /// The evaluation cap was reached first; `best` is the point with the smallest |f|.
    #[error(
        "no root within {evals} evaluations: bracket [{a}, {b}], best |f| = {f_best:e} at \
         x = {best}; raise the evaluation cap or loosen x_tol / f_tol"
    )]
    NotConverged {
        a: f64,
        b: f64,
        best: f64,
        f_best: f64,
        evals: usize,
    },
    /// `f` itself failed.
    #[error("{0}")]
    Eval(E),
}

/// The one safeguarded bracketing root finder: a root of `f` between `a` and `b` (either
/// order) given `fa = f(a)`, `fb = f(b)` of opposite signs (or one of them 0).
///
/// Method: the Anderson-Björck variant of regula falsi (N. Anderson & Å. Björck, "A new high
/// order method of regula falsi type for computing a root of an equation", BIT 13 (1973)
/// 253-264): the secant through the bracket ends, and when the same end is kept twice in a
/// row its value is scaled by `1 - f(c)/f(moved end)` (by 1/2, Illinois, when that is not
/// positive), so one-sided convergence is broken. Two safeguards: the iterate is kept at
/// least `x_tol/2` inside the bracket (a one-sided convergence still shrinks the bracket
/// below `x_tol`, as in the root finder of SUNDIALS CVODE), and a bisection follows two
/// iterations that did not halve the bracket, so the bracket halves at least every three
/// evaluations: at most `3 ceil(log2(|b - a| / x_tol)) + 3` evaluations (and at most
/// ~3 × 60 to adjacent floats), superlinear on simple roots.
///
/// NaN-safe: a NaN at an end or inside is [`RootError::NotANumber`], never a root; same
/// signs at the ends are [`RootError::NoSignChange`], never an end returned as a root; an
/// error of `f` is [`RootError::Eval`].
pub fn find_root<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    a: f64,
    fa: f64,
    b: f64,
    fb: f64,
    tol: RootTol,
) -> Result<Root, RootError<E>> {
    if fa.is_nan() || fb.is_nan() {
        let x = if fa.is_nan() { a } else { b };
        return Err(RootError::NotANumber { x, a, b });
    }
    let zero = |x: f64, a: f64, b: f64, evals: usize| Root {
        x,
        fx: 0.0,
        a,
        b,
        evals,
        stop: RootStop::Zero,
    };
    if fb == 0.0 {
        return Ok(zero(b, a, b, 0));
    }
    if fa == 0.0 {
        return Ok(zero(a, a, a, 0));
    }
    if (fa > 0.0) == (fb > 0.0) {
        return Err(RootError::NoSignChange { a, fa, b, fb });
    }
    let mut best = if fa.abs() < fb.abs() {
        (a, fa)
    } else {
        (b, fb)
    };
    if best.1.abs() <= tol.f_tol {
        return Ok(Root {
            x: best.0,
            fx: best.1,
            a,
            b,
            evals: 0,
            stop: RootStop::Residual,
        });
    }
    let lo_positive = fa > 0.0;
    let (mut lo, mut hi) = (a, b);
    // values used by the secant (the retained end's value is scaled by Anderson-Björck)
    let (mut flo, mut fhi) = (fa, fb);
    // the true f at hi, and the best point so far
    let mut fhi_true = fb;
    // which end moved last: -1 lo, +1 hi, 0 none yet
    let mut last = 0i8;
    // safeguard: a bisection after two iterations that did not halve the bracket
    let mut w_ref = (hi - lo).abs();
    let mut slow = 0u8;
    let mut bisect = false;
    let mut evals = 0usize;
    let done = |x: f64, fx: f64, lo: f64, hi: f64, evals: usize, stop: RootStop| Root {
        x,
        fx,
        a: lo,
        b: hi,
        evals,
        stop,
    };
    while evals < tol.max_evals {
        let w = hi - lo;
        if w.abs() <= tol.x_tol {
            return Ok(done(hi, fhi_true, lo, hi, evals, RootStop::Width));
        }
        let mut c = if bisect {
            lo + 0.5 * w
        } else {
            hi - fhi * (w / (fhi - flo))
        };
        if !c.is_finite() {
            c = lo + 0.5 * w;
        }
        let (left, right) = if lo < hi { (lo, hi) } else { (hi, lo) };
        let margin = 0.5 * tol.x_tol;
        // (a clamp that cannot panic when round-off crosses the two bounds)
        if c < left + margin {
            c = left + margin;
        }
        if c > right - margin {
            c = right - margin;
        }
        if c <= left || c >= right {
            // the secant landed on an end (a value at round-off of 0 there): bisect instead
            c = lo + 0.5 * w;
            if c <= left || c >= right {
                // no representable point strictly inside: the bracket is at round-off of x
                return Ok(done(hi, fhi_true, lo, hi, evals, RootStop::Roundoff));
            }
        }
        let fc = f(c).map_err(RootError::Eval)?;
        evals += 1;
        if fc == 0.0 {
            return Ok(zero(c, lo, c, evals));
        }
        if fc.is_nan() {
            return Err(RootError::NotANumber { x: c, a: lo, b: hi });
        }
        if fc.abs() < best.1.abs() {
            best = (c, fc);
        }
        if (fc > 0.0) == lo_positive {
            // root between c and hi: lo moves; a second move in a row scales the retained end
            if last == -1 {
                let s = 1.0 - fc / flo;
                fhi *= if s > 0.0 { s } else { 0.5 };
            }
            lo = c;
            flo = fc;
            last = -1;
        } else {
            if last == 1 {
                let s = 1.0 - fc / fhi;
                flo *= if s > 0.0 { s } else { 0.5 };
            }
            hi = c;
            fhi = fc;
            fhi_true = fc;
            last = 1;
        }
        if fc.abs() <= tol.f_tol {
            return Ok(done(c, fc, lo, hi, evals, RootStop::Residual));
        }
        if (hi - lo).abs() <= 0.5 * w_ref {
            w_ref = (hi - lo).abs();
            slow = 0;
        } else {
            slow += 1;
        }
        bisect = slow >= 2;
    }
    Err(RootError::NotConverged {
        a: lo,
        b: hi,
        best: best.0,
        f_best: best.1,
        evals,
    })
}

/// [`find_root`] of an infallible `f`, evaluating it at both ends first.
pub fn find_root_of(
    mut f: impl FnMut(f64) -> f64,
    a: f64,
    b: f64,
    tol: RootTol,
) -> Result<Root, RootError> {
    let (fa, fb) = (f(a), f(b));
    find_root(|x| Ok(f(x)), a, fa, b, fb, tol)
}

/// The first sub-interval of `[lo, hi]` (cut into `steps` equal parts) over which `f` changes
/// sign: `(a, f(a), b, f(b))` with `f(a) != 0` and `f(b)` of the other sign or 0, or
/// `a = b` when `f(lo) = 0`. A zero at a sample belongs to the sub-interval ending there.
/// Errors: no sub-interval changes sign ([`RootError::NoSignChange`] over `[lo, hi]`), or
/// `f` is NaN at a sample before the first sign change ([`RootError::NotANumber`]).
pub fn scan_sign_change(
    f: impl Fn(f64) -> f64,
    lo: f64,
    hi: f64,
    steps: usize,
) -> Result<(f64, f64, f64, f64), RootError> {
    let n = steps.max(1);
    let mut x0 = lo;
    let mut f0 = f(x0);
    if f0 == 0.0 {
        return Ok((x0, f0, x0, f0));
    }
    for i in 1..=n {
        if f0.is_nan() {
            return Err(RootError::NotANumber {
                x: x0,
                a: lo,
                b: hi,
            });
        }
        let x1 = lo + (hi - lo) * i as f64 / n as f64;
        let f1 = f(x1);
        if f1 == 0.0 || (!f1.is_nan() && (f1 > 0.0) != (f0 > 0.0)) {
            return Ok((x0, f0, x1, f1));
        }
        x0 = x1;
        f0 = f1;
    }
    if f0.is_nan() {
        return Err(RootError::NotANumber {
            x: x0,
            a: lo,
            b: hi,
        });
    }
    Err(RootError::NoSignChange {
        a: lo,
        fa: f(lo),
        b: hi,
        fb: f0,
    })
}

/// Cubic Hermite interpolation of a scalar on `[t0, t1]` from its values `x0, x1` and slopes
/// `d0, d1` at the ends (Hairer, Nørsett & Wanner, *Solving ODEs I*, section II.6).
pub fn hermite(t0: f64, x0: f64, d0: f64, t1: f64, x1: f64, d1: f64, t: f64) -> f64 {
    let h = t1 - t0;
    let s = (t - t0) / h;
    let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
    let h10 = s * (1.0 - s) * (1.0 - s);
    let h01 = s * s * (3.0 - 2.0 * s);
    let h11 = s * s * (s - 1.0);
    h00 * x0 + h10 * h * d0 + h01 * x1 + h11 * h * d1
}

/// The first root in `[t0, t1]` of the cubic Hermite interpolant ([`hermite`]) of a scalar
/// falling from `x0 > 0` to `x1 <= 0` (a half-side reaching its stop, a gap closing): the
/// interpolant may dip below zero before the end, so 8 sub-intervals are scanned for the
/// first sign change, which [`find_root`] locates to a bracket of 1e-12 of the step. The
/// root returned is the bracket end where the interpolant is already `<= 0`.
pub fn hermite_first_root(
    t0: f64,
    x0: f64,
    d0: f64,
    t1: f64,
    x1: f64,
    d1: f64,
) -> Result<f64, RootError> {
    let u = |t: f64| {
        if t == t1 {
            x1
        } else {
            hermite(t0, x0, d0, t1, x1, d1, t)
        }
    };
    let (a, fa, b, fb) = scan_sign_change(u, t0, t1, 8)?;
    let tol = RootTol::width(1e-12 * (t1 - t0).abs().max(1e-300));
    find_root(|t| Ok(u(t)), a, fa, b, fb, tol).map(|r| r.x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sine(period_s: f64, n: usize, dt: f64, amp: f64, off: f64) -> (Vec<f64>, Vec<f64>) {
        let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let x = t
            .iter()
            .map(|&t| off + amp * libm::sin(2.0 * PI * t / period_s))
            .collect();
        (t, x)
    }

    #[test]
    fn period_of_a_sampled_sine() {
        // Linear interpolation of crossings of a sine sampled at 1/100 of its period: the
        // crossing-time error is O(dt^3 ω^2), far below 1e-6 of the period.
        let (t, x) = sine(15.0, 10_000, 0.15, 4.0, 100.0);
        let p = period(&t, &x).unwrap();
        assert!((p - 15.0).abs() < 1e-6 * 15.0, "{p}");
    }

    #[test]
    fn detrended_period_ignores_a_slow_drift() {
        let (t, mut x) = sine(15.0, 40_000, 0.1, 1.0, 0.0);
        for (xi, ti) in x.iter_mut().zip(&t) {
            *xi += 50.0 * libm::sin(2.0 * PI * ti / 3000.0); // a drift 50× larger
        }
        assert!(period(&t, &x).is_none_or(|p| (p - 15.0).abs() > 1.0));
        let p = period_detrended(&t, &x, 15.0).unwrap();
        assert!((p - 15.0).abs() < 1e-3, "{p}");
    }

    #[test]
    fn per_window_peak_to_peak_of_a_beat() {
        // x = sin(2πt/15) · (1 + 0.5 cos(2πt/600)): the per-cycle swing runs from 1 to 3.
        let t: Vec<f64> = (0..=60_000).map(|i| i as f64 * 0.01).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&t| {
                libm::sin(2.0 * PI * t / 15.0) * (1.0 + 0.5 * libm::cos(2.0 * PI * t / 600.0))
            })
            .collect();
        let w = per_window(&t, &x, 15.0);
        assert_eq!(w.len(), 40);
        let pp: Vec<f64> = w.iter().map(|w| w.peak_to_peak).collect();
        let mx = pp.iter().cloned().fold(0.0, f64::max);
        let mn = pp.iter().cloned().fold(f64::INFINITY, f64::min);
        // Within one cycle the amplitude moves by at most 2π·0.5·15/600 ≈ 8 %.
        assert!(
            (mx - 3.0).abs() < 0.1 && (mn - 1.0).abs() < 0.1,
            "{mn} {mx}"
        );
    }

    #[test]
    fn dips_group_consecutive_cycles_at_their_deepest() {
        let t: Vec<f64> = (0..10).map(|k| 15.0 * k as f64).collect();
        let x = [7.4, 7.4, 3.0, 1.9, 3.5, 7.4, 7.4, 2.0, 7.4, 7.4];
        let d = dips(&t, &x, 0.5 * median(&x));
        assert_eq!(d.len(), 2);
        assert_eq!(
            (d[0].cycle, d[0].cycles, d[0].min, d[0].t),
            (3, 3, 1.9, 45.0)
        );
        assert_eq!((d[1].cycle, d[1].cycles), (7, 1));
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(dips(&t, &[1.0; 10], 0.5).is_empty());
    }

    #[test]
    fn observed_order_recovers_a_power_law() {
        for p in [1.0, 2.0, 3.0, 4.5] {
            let h = [0.4, 0.2, 0.1];
            let f = h.map(|h: f64| 7.0 + 3.0 * libm::pow(h, p));
            assert!((observed_order(h, f) - p).abs() < 1e-9, "{p}");
            let e = h.map(|h: f64| 3.0 * libm::pow(h, p));
            assert!((order_from_errors(h[0], e[0], h[1], e[1]) - p).abs() < 1e-12);
        }
    }

    #[test]
    fn bisection_finds_roots_to_tolerance() {
        let r = bisect(|x| x * x - 2.0, 0.0, 2.0, 1e-14).unwrap();
        assert!((r - 2f64.sqrt()).abs() < 1e-14);
        assert!(bisect(|x| x * x + 1.0, -1.0, 1.0, 1e-12).is_none());
        // First root of sin above 0.1: π, not 2π.
        let f = first_root(libm::sin, 0.1, 7.0, 100, 1e-13).unwrap();
        assert!((f - PI).abs() < 1e-12, "{f}");
        // No sign change on the scan: no root, not the scan's end.
        assert!(first_root(|x| x * x + 1.0, 0.0, 3.0, 30, 1e-12).is_none());
    }

    /// The evaluation bound of `find_root`'s docs: the bracket halves at least every three
    /// evaluations, so `3 ceil(log2(w / x_tol)) + 3` evaluations at most.
    fn bound(w: f64, x_tol: f64) -> usize {
        3 * libm::log2(w / x_tol).ceil() as usize + 3
    }

    /// Bracket invariant, width and evaluation bound on roots of known position: simple
    /// roots, a triple root, a convex function (where plain regula falsi never moves one
    /// end), both orders of the ends and both signs of f(a).
    #[test]
    fn find_root_brackets_within_tolerance() {
        let cases: [(&dyn Fn(f64) -> f64, f64); 5] = [
            (&|t: f64| t - 0.3, 0.3),
            (&|t: f64| libm::exp(t) - 2.0, libm::log(2f64)),
            (&|t: f64| (t - 0.999).powi(3), 0.999),
            (&|t: f64| -(t.powi(10)) + 1e-10, 0.1),
            (&|t: f64| 0.7 - t, 0.7),
        ];
        for (f, root) in cases {
            for tol in [1e-3, 1e-8, 1e-13] {
                for (a, b) in [(0.0, 1.0), (1.0, 0.0)] {
                    let r = find_root_of(f, a, b, RootTol::width(tol)).unwrap();
                    // x is the b-side end: past the root seen from a
                    let past = if b > a {
                        r.x >= root - 1e-15
                    } else {
                        r.x <= root + 1e-15
                    };
                    assert!(
                        past && (r.x - root).abs() <= tol + 1e-15,
                        "root {root}, tol {tol}, from {a}: got {r:?}"
                    );
                    assert!((r.a - r.b).abs() <= tol || r.stop == RootStop::Zero);
                    assert!(r.evals <= bound(1.0, tol), "root {root}, tol {tol}: {r:?}");
                }
            }
            // a tolerance below round-off of x stops at adjacent floats, the zero inside
            let r = find_root_of(f, 0.0, 1.0, RootTol::width(1e-300)).unwrap();
            assert!(
                (r.x - root).abs() <= 4.0 * f64::EPSILON,
                "root {root}: {r:?}"
            );
            assert!(matches!(
                r.stop,
                RootStop::Roundoff | RootStop::Zero | RootStop::Width
            ));
            assert!(r.evals <= 200, "{r:?}");
        }
    }

    /// Superlinear on a simple root: far fewer evaluations than bisection (44 here).
    #[test]
    fn find_root_is_fast_on_simple_roots() {
        let r = find_root_of(|x: f64| libm::exp(x) - 2.0, 0.0, 1.0, RootTol::width(1e-13)).unwrap();
        assert!(r.x >= libm::log(2f64) && r.x <= libm::log(2f64) + 1e-13);
        assert!(r.evals <= 12, "{r:?}");
    }

    /// A double root does not change sign: no root is bracketed, and none is reported. The
    /// same root shifted by a hair below zero is found, to tolerance.
    #[test]
    fn find_root_on_double_roots() {
        let f = |x: f64| (x - 0.4) * (x - 0.4);
        assert!(matches!(
            find_root_of(f, 0.0, 1.0, RootTol::width(1e-12)),
            Err(RootError::NoSignChange { .. })
        ));
        // (x - 0.4)^2 - 1e-8: roots 0.4 ± 1e-4, the lower one bracketed by [0, 0.4]
        let g = |x: f64| (x - 0.4) * (x - 0.4) - 1e-8;
        let r = find_root_of(g, 0.0, 0.4, RootTol::width(1e-12)).unwrap();
        assert!((r.x - (0.4 - 1e-4)).abs() <= 1e-12, "{r:?}");
        assert!(r.evals <= bound(0.4, 1e-12));
    }

    /// The pathological cases: flat, discontinuous, NaN inside, NaN at an end, no sign
    /// change, a failing f, and an evaluation cap.
    #[test]
    fn find_root_pathological_cases() {
        // flat at both sides of a jump: the jump is the "root", to width
        let step = |x: f64| if x < 0.25 { -1.0 } else { 1.0 };
        let r = find_root_of(step, 0.0, 1.0, RootTol::width(1e-10)).unwrap();
        assert!(r.x >= 0.25 && r.x - 0.25 <= 1e-10, "{r:?}");
        assert!(r.evals <= bound(1.0, 1e-10), "{r:?}");
        // a pole (1/(x - 0.6)): the sign change is found, as a bracket of width x_tol, and
        // |f| there is huge (the residual shows it is no root)
        let pole = |x: f64| 1.0 / (x - 0.6);
        let r = find_root_of(pole, 0.0, 1.0, RootTol::width(1e-9)).unwrap();
        assert!((r.x - 0.6).abs() <= 1e-9 && r.fx.abs() > 1e8, "{r:?}");
        // NaN inside the bracket: an error, not a root
        let hole = |x: f64| {
            if (0.3..0.7).contains(&x) {
                f64::NAN
            } else {
                x - 0.5
            }
        };
        assert!(matches!(
            find_root_of(hole, 0.0, 1.0, RootTol::width(1e-12)),
            Err(RootError::NotANumber { .. })
        ));
        // NaN at an end
        assert!(matches!(
            find_root_of(|x: f64| (x - 0.5).sqrt() - 0.1, 0.0, 1.0, RootTol::width(1e-12)),
            Err(RootError::NotANumber { x, .. }) if x == 0.0
        ));
        // no sign change: an error naming the interval
        let e = find_root_of(|x: f64| x * x + 1.0, -1.0, 2.0, RootTol::width(1e-12)).unwrap_err();
        assert!(matches!(e, RootError::NoSignChange { a, b, .. } if a == -1.0 && b == 2.0));
        assert!(e.to_string().contains("no sign change"), "{e}");
        // f fails: its error comes back
        let r = find_root(
            |x: f64| {
                if x > 0.5 {
                    Err("model failed")
                } else {
                    Ok(x - 0.8)
                }
            },
            0.0,
            -0.8,
            1.0,
            0.2,
            RootTol::width(1e-12),
        );
        assert_eq!(r, Err(RootError::Eval("model failed")));
        // an evaluation cap below what the width needs: not converged, with the best point
        let tol = RootTol {
            x_tol: 1e-15,
            f_tol: 0.0,
            max_evals: 3,
        };
        match find_root_of(|x: f64| x.powi(3) - 0.1, 0.0, 1.0, tol) {
            Err(RootError::NotConverged { evals, best, .. }) => {
                assert_eq!(evals, 3);
                assert!((0.0..=1.0).contains(&best), "{best}");
            }
            r => panic!("{r:?}"),
        }
        // exact zeros at the ends
        assert_eq!(
            find_root_of(|x| x, 0.0, 1.0, RootTol::width(1e-3))
                .unwrap()
                .x,
            0.0
        );
        assert_eq!(
            find_root_of(|x| x - 1.0, 0.0, 1.0, RootTol::width(1e-3))
                .unwrap()
                .x,
            1.0
        );
    }

    /// The residual stop: the search ends at the first point with |f| <= f_tol, long before
    /// the bracket is narrow.
    #[test]
    fn find_root_stops_on_the_residual() {
        let tol = RootTol {
            x_tol: 0.0,
            f_tol: 1e-6,
            max_evals: 50,
        };
        let r = find_root_of(|x: f64| libm::exp(x) - 2.0, 0.0, 1.0, tol).unwrap();
        assert_eq!(r.stop, RootStop::Residual);
        assert!(
            r.fx.abs() <= 1e-6 && (r.x - libm::log(2f64)).abs() < 1e-5,
            "{r:?}"
        );
        assert!(r.evals <= 6, "{r:?}");
    }

    /// The Hermite root is the interpolant's first zero, also when it dips below zero before
    /// the step's end.
    #[test]
    fn hermite_first_root_finds_the_first_zero() {
        // x(t) = 1 - t^2 on [0, 2]: Hermite is exact for a quadratic; root 1
        let t = hermite_first_root(0.0, 1.0, 0.0, 2.0, -3.0, -4.0).unwrap();
        assert!((t - 1.0).abs() <= 2e-12, "{t}");
        // y(t) = -(t - 0.2)(t - 0.5)(t - 2) on [0, 1] (Hermite is exact for a cubic):
        // positive at both ends, below zero on (0.2, 0.5): the first zero, 0.2, is found
        // by the scan, though the ends do not change sign
        let y = |t: f64| -(t - 0.2) * (t - 0.5) * (t - 2.0);
        let dy = |t: f64| -((t - 0.5) * (t - 2.0) + (t - 0.2) * (t - 2.0) + (t - 0.2) * (t - 0.5));
        assert!(y(0.0) > 0.0 && y(1.0) > 0.0);
        let t = hermite_first_root(0.0, y(0.0), dy(0.0), 1.0, y(1.0), dy(1.0)).unwrap();
        assert!((t - 0.2).abs() <= 1e-12, "{t}");
    }
}
