//! Dense output and event location (`integrate_dense`, `integrate_events`): the continuous
//! extensions' order conditions, their observed orders, bit-identity with `integrate`, and
//! event times against closed forms (free fall with a bounce, straight-line closest approach,
//! oscillator zero crossings, Kepler apsides of the RMA orbit, a stiff transient under BDF).
//!
//! Every expected value is a closed form or an order; every tolerance is derived in the
//! comment next to it (root tolerance, interpolant error bound, integrator tolerance or the
//! global error measured against the closed form), none is taken from a previous run.
// index loops mirror the matrix formulas (a_ij, b_i(theta)) they implement
#![allow(clippy::needless_range_loop)]
use std::collections::BTreeSet;
use std::f64::consts::PI;
use std::ops::ControlFlow;

use mxer::integrate::dense::{DenseRk, RK4_DENSE, RK6_DENSE, RKF45_DENSE, RKF78_DENSE};
use mxer::integrate::{
    integrate, integrate_dense, integrate_events, Direction, Event, EventRun, EventSet,
    IntegrateError, IntegratorConfig, Method, OdeSystem, Stats, Step,
};

// ---------------------------------------------------------------- test problems

/// x'' = -w^2 x as (x, v).
struct Harmonic {
    w: f64,
}
impl OdeSystem for Harmonic {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = -self.w * self.w * y[0];
    }
}

/// Vertical free fall (z, v): z' = v, v' = -g.
struct FreeFall {
    g: f64,
}
impl OdeSystem for FreeFall {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = -self.g;
    }
}

/// Two bodies in force-free straight-line motion: (r1, v1, r2, v2), 12 states.
struct TwoLines;
impl OdeSystem for TwoLines {
    fn dim(&self) -> usize {
        12
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
        for b in 0..2 {
            for i in 0..3 {
                d[6 * b + i] = y[6 * b + 3 + i];
                d[6 * b + 3 + i] = 0.0;
            }
        }
    }
}

/// A clock: y' = 1 (every method integrates it exactly, at any step).
struct Clock;
impl OdeSystem for Clock {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, _y: &[f64], d: &mut [f64]) {
        d[0] = 1.0;
    }
}

/// Two-body problem r'' = -mu r/|r|^3, state (r, v) in SI units.
struct Kepler {
    mu: f64,
}
impl OdeSystem for Kepler {
    fn dim(&self) -> usize {
        6
    }
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
        let r2 = y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
        let k = -self.mu / (r2 * r2.sqrt());
        for i in 0..3 {
            d[i] = y[3 + i];
            d[3 + i] = k * y[i];
        }
    }
}

/// Stiff pair with closed forms: a fast transient z' = -lam (z - 1), z(0) = 0, so
/// z = 1 - exp(-lam t); and Prothero-Robinson y' = -mu (y - cos t) - sin t, y(0) = 1, so
/// y = cos t exactly while the Jacobian has the eigenvalue -mu.
struct StiffPair {
    lam: f64,
    mu: f64,
}
impl OdeSystem for StiffPair {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = -self.lam * (y[0] - 1.0);
        d[1] = -self.mu * (y[1] - t.cos()) - t.sin();
    }
}

/// Counts its own rhs calls.
struct Counting<S> {
    inner: S,
    calls: u64,
}
impl<S: OdeSystem> OdeSystem for Counting<S> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) {
        self.calls += 1;
        self.inner.rhs(t, y, d);
    }
}

// ---------------------------------------------------------------- closed forms

/// The RMA orbit of scenarios/rma.ron (report section B, Table 3): perigee 6,785,136 m,
/// apogee 14,823,136 m, mu = 3.986e14 m^3/s^2, started at perigee on +x, moving +y.
struct Orbit {
    mu: f64,
    a: f64,
    e: f64,
    n: f64,
}
impl Orbit {
    fn rma() -> Self {
        let (rp, ra, mu) = (6_785_136.0, 14_823_136.0, 3.986e14);
        let a: f64 = 0.5 * (rp + ra);
        Orbit {
            mu,
            a,
            e: (ra - rp) / (ra + rp),
            n: (mu / (a * a * a)).sqrt(),
        }
    }
    fn period(&self) -> f64 {
        2.0 * PI / self.n
    }
    /// Kepler's equation E - e sin E = n t by Newton; position and velocity in the plane.
    fn state(&self, t: f64) -> [f64; 6] {
        let m = self.n * t;
        let mut ea = m + self.e * m.sin();
        for _ in 0..50 {
            let f = ea - self.e * ea.sin() - m;
            let d = f / (1.0 - self.e * ea.cos());
            ea -= d;
            if d.abs() < 1e-16 * (1.0 + ea.abs()) {
                break;
            }
        }
        let s = (1.0 - self.e * self.e).sqrt();
        let edot = self.n / (1.0 - self.e * ea.cos());
        [
            self.a * (ea.cos() - self.e),
            self.a * s * ea.sin(),
            0.0,
            -self.a * ea.sin() * edot,
            self.a * s * ea.cos() * edot,
            0.0,
        ]
    }
}

fn norm3(v: &[f64]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}
fn dist3(a: &[f64], b: &[f64]) -> f64 {
    norm3(&[a[0] - b[0], a[1] - b[1], a[2] - b[2]])
}

// ---------------------------------------------------------------- helpers

/// A config that takes exactly `h` per step for every method: the adaptive ones get
/// dt_min = dt_max = h and tolerances so loose that no step is rejected.
fn fixed_cfg(method: Method, h: f64) -> IntegratorConfig {
    let mut c = IntegratorConfig::new(method, h).with_tolerances(1.0, 1e6);
    c.dt_min_s = h;
    c.dt_max_s = h;
    c
}

fn cont_step() -> impl FnMut(&Step) -> ControlFlow<()> {
    |_| ControlFlow::Continue(())
}

/// Observed order between consecutive step halvings.
fn orders(errs: &[f64]) -> Vec<f64> {
    errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

// ---------------------------------------------------------------- order conditions

/// Rooted tree, children kept sorted so equal trees compare equal.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Debug)]
struct Tree(Vec<Tree>);

impl Tree {
    fn canon(mut self) -> Tree {
        self.0 = self.0.into_iter().map(Tree::canon).collect();
        self.0.sort();
        self
    }
    fn order(&self) -> usize {
        1 + self.0.iter().map(Tree::order).sum::<usize>()
    }
    /// gamma(t) = |t| prod gamma(children) (Butcher 2008, section 302).
    fn gamma(&self) -> f64 {
        self.order() as f64 * self.0.iter().map(Tree::gamma).product::<f64>()
    }
    fn grow(&self) -> Vec<Tree> {
        let mut out = Vec::new();
        let mut t = self.clone();
        t.0.push(Tree(Vec::new()));
        out.push(t.canon());
        for i in 0..self.0.len() {
            for g in self.0[i].grow() {
                let mut t = self.clone();
                t.0[i] = g;
                out.push(t.canon());
            }
        }
        out
    }
    /// Stage vector g_i = prod_children (sum_j a_ij g_j(child)) for a full matrix `a`.
    fn stage_weights(&self, a: &[Vec<f64>]) -> Vec<f64> {
        let s = a.len();
        let mut g = vec![1.0; s];
        for ch in &self.0 {
            let gc = ch.stage_weights(a);
            for i in 0..s {
                let ag: f64 = a[i].iter().zip(&gc).map(|(x, y)| x * y).sum();
                g[i] *= ag;
            }
        }
        g
    }
}

fn trees_up_to(p: usize) -> Vec<Vec<Tree>> {
    let mut by_order = vec![vec![Tree(Vec::new())]];
    for _ in 1..p {
        let mut next = BTreeSet::new();
        for t in by_order.last().expect("nonempty") {
            next.extend(t.grow());
        }
        by_order.push(next.into_iter().collect());
    }
    by_order
}

/// The extension's full stage matrix: the method's rows, the FSAL row (= b), the extra rows.
fn extended_a(d: &DenseRk) -> (Vec<Vec<f64>>, Vec<f64>) {
    let s = d.tab.stages();
    let m = d.stages();
    let mut a = vec![vec![0.0; m]; m];
    let mut c = vec![0.0; m];
    for i in 0..s {
        a[i][..i].copy_from_slice(d.tab.a[i]);
        c[i] = d.tab.c[i];
    }
    a[s][..s].copy_from_slice(d.tab.b);
    c[s] = 1.0;
    for (j, row) in d.a_extra.iter().enumerate() {
        let i = s + 1 + j;
        assert_eq!(row.len(), i, "{}: extra row {j} length", d.tab.name);
        a[i][..i].copy_from_slice(row);
        c[i] = d.c_extra[j];
    }
    (a, c)
}

#[test]
fn rooted_tree_counts_are_the_known_sequence() {
    // OEIS A000081
    let counts: Vec<usize> = trees_up_to(8).iter().map(Vec::len).collect();
    assert_eq!(counts, vec![1, 1, 2, 4, 9, 20, 48, 115]);
}

/// Each continuous extension meets every order condition `Σ b_i(θ) Φ_i(t) = θ^ρ/γ(t)` up to
/// its stated order p* (HNW I, Theorem II.6.1) at several θ, and violates one of order
/// p* + 1 (so p* is exact); b(0) = 0, b(1) = the method's weights (continuity), every row of
/// the stage matrix sums to its node. Defects are round-off of the 17-digit coefficients:
/// at most sum|coef| (3.4e3 for RK78) times eps times a few.
#[test]
fn dense_tables_meet_their_order_conditions() {
    let trees = trees_up_to(8);
    for d in [&RK4_DENSE, &RKF45_DENSE, &RK6_DENSE, &RKF78_DENSE] {
        let name = d.tab.name;
        let (a, c) = extended_a(d);
        let m = d.stages();
        for i in 0..m {
            let s: f64 = a[i].iter().sum();
            assert!(
                (s - c[i]).abs() < 1e-12,
                "{name}: row {i} sums to {s}, c = {}",
                c[i]
            );
        }
        let mut w = vec![0.0; m];
        d.weights(0.0, &mut w);
        assert!(w.iter().all(|&x| x == 0.0), "{name}: b(0) != 0");
        d.weights(1.0, &mut w);
        for i in 0..m {
            let want = if i < d.tab.stages() { d.tab.b[i] } else { 0.0 };
            assert!(
                (w[i] - want).abs() < 1e-12,
                "{name}: b_{i}(1) = {} != {want}",
                w[i]
            );
        }
        let tol = 8.0 * coef_sum(d) * f64::EPSILON;
        for theta in [0.1, 0.3, 0.5, 0.7, 0.9] {
            d.weights(theta, &mut w);
            for q in 1..=d.order as usize + 1 {
                let worst = trees[q - 1]
                    .iter()
                    .map(|t| {
                        let g = t.stage_weights(&a);
                        let phi: f64 = w.iter().zip(&g).map(|(b, g)| b * g).sum();
                        (phi - theta.powi(q as i32) / t.gamma()).abs()
                    })
                    .fold(0.0, f64::max);
                if q <= d.order as usize {
                    assert!(worst < tol, "{name} θ={theta}: order-{q} defect {worst:e}");
                } else {
                    assert!(worst > 1e-6, "{name} θ={theta}: of order {q} after all");
                }
            }
        }
    }
}

// ---------------------------------------------------------------- interpolant orders

/// Largest local error of the dense output at step midpoints, relative to |z| with
/// z = x + i v/w, against the exact solution through the step's start (t_prev, y_prev):
/// x(t_prev + τ) = x0 cos wτ + (v0/w) sin wτ. Steps after t_end/4 only (BDF and ABM4 start-ups
/// excluded); for BDF only steps of the full size h at order `want_order`.
fn midpoint_error(cfg: &IntegratorConfig, w: f64, t_end: f64, want_order: Option<u32>) -> f64 {
    let h = cfg.dt_max_s;
    let mut y = [1.0, 0.0];
    let mut worst: f64 = 0.0;
    let mut u = [0.0; 2];
    let mut seen = 0;
    integrate_dense(
        &mut Harmonic { w },
        cfg,
        0.0,
        &mut y,
        t_end,
        &mut |s: &Step| {
            let full = ((s.t - s.t_prev) / h - 1.0).abs() < 1e-9;
            if s.t < 0.25 * t_end || !full || want_order.is_some_and(|q| q != s.order) {
                return ControlFlow::Continue(());
            }
            seen += 1;
            let tm = 0.5 * (s.t_prev + s.t);
            s.interpolate(tm, &mut u);
            let tau = tm - s.t_prev;
            let (x0, v0) = (s.y_prev[0], s.y_prev[1]);
            let (c, sn) = ((w * tau).cos(), (w * tau).sin());
            let xe = x0 * c + v0 / w * sn;
            let ve = -x0 * w * sn + v0 * c;
            let z = (x0 * x0 + (v0 / w) * (v0 / w)).sqrt();
            let e = ((u[0] - xe).powi(2) + ((u[1] - ve) / w).powi(2)).sqrt() / z;
            worst = worst.max(e);
            ControlFlow::Continue(())
        },
    )
    .expect("integration failed");
    assert!(seen > 10, "only {seen} steps measured");
    worst
}

/// Observed order p*+1 of every interpolant's local error, step halved twice.
///
/// The local error of the interpolant at θ = 1/2 is `C h^q (1 + a h + b h^2 + ...)`,
/// q = p* + 1. Two consecutive observed orders then obey `p1 = q + α h + β h^2`,
/// `p2 = q + α h/2 + β h^2/4`, so the Richardson estimate `2 p2 - p1 = q - β h^2/2 + O(h^3)`
/// is off from q by less than `|p1 - p2|` (which is `α h/2 + 3β h^2/4`) in the asymptotic
/// range: that is the tolerance, plus 0.02 for round-off and for the amplitude drift of |z|
/// over the run (errors are relative to |z|, which is phase-independent for a rotation). The
/// finest error must also sit 100x above round-off (see `check_order`). The steps keep
/// w h <= 1.6 (RK78, whose errors reach round-off early) down to 0.00625; the Hermite cubic
/// (RK4, ABM4) must also match
/// its closed-form remainder `(w h)^4/384` (see `rk4_midpoint_error_is_the_hermite_remainder`).
#[test]
fn interpolant_observed_order_on_the_oscillator() {
    let w = 1.0;
    // (method, p*, steps, its table: the Hermite cubic's for ABM4)
    let cases: [(Method, u32, [f64; 3], &DenseRk); 5] = [
        (Method::Rk4, 3, [0.1, 0.05, 0.025], &RK4_DENSE),
        (Method::Abm4, 3, [0.1, 0.05, 0.025], &RK4_DENSE),
        (Method::Rkf45, 4, [0.2, 0.1, 0.05], &RKF45_DENSE),
        (Method::Rk6, 5, [0.4, 0.2, 0.1], &RK6_DENSE),
        (Method::Rk78, 7, [1.6, 0.8, 0.4], &RKF78_DENSE),
    ];
    let mut report = Vec::new();
    for (method, p_star, hs, table) in cases {
        let errs: Vec<f64> = hs
            .iter()
            .map(|&h| midpoint_error(&fixed_cfg(method, h), w, 20f64.max(40.0 * h), None))
            .collect();
        let roundoff = 10.0 * f64::EPSILON * (1.0 + coef_sum(table) * w * hs[2]);
        check_order(&format!("{method:?}"), &errs, p_star + 1, roundoff);
        report.push(format!("{method:?}: {errs:?} orders {:.3?}", orders(&errs)));
    }
    // BDF at fixed order q: bdf_max_order = q, dt_max = h, tolerance 100x the order-q local
    // error at h (so it climbs to order q and stays at the cap h); only steps of size h at
    // order q are measured
    for q in 1..=5u32 {
        let hs = if q == 1 {
            [0.025, 0.0125, 0.00625]
        } else {
            [0.1, 0.05, 0.025]
        };
        let errs: Vec<f64> = hs
            .iter()
            .map(|&h| {
                let tol = 100.0 * (w * h).powi(q as i32 + 1) / (q as f64 + 1.0);
                let mut cfg =
                    IntegratorConfig::new(Method::Bdf, h / 100.0).with_tolerances(tol, tol);
                cfg.dt_max_s = h;
                cfg.bdf_max_order = q as u8;
                midpoint_error(&cfg, w, 20.0, Some(q))
            })
            .collect();
        // the difference form adds D_k times products of |(s + j - 1)/j| <= 1: a few eps
        check_order(&format!("BDF{q}"), &errs, q + 1, 10.0 * 6.0 * f64::EPSILON);
        report.push(format!("BDF{q}: {errs:?} orders {:.3?}", orders(&errs)));
    }
    println!("{}", report.join("\n"));
}

/// Largest row sum of |coefficients| of a table's weights b_i(θ).
fn coef_sum(d: &DenseRk) -> f64 {
    d.b.iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `roundoff`: relative round-off of the interpolated value, ~10 eps (1 + Σ|coef| w h): the
/// weights' Horner sums scale the increment h Σ b_i k_i, |k_i| ~ w |z|.
fn check_order(name: &str, errs: &[f64], q: u32, roundoff: f64) {
    let p = orders(errs);
    let (p1, p2) = (p[0], p[1]);
    let q = q as f64;
    let rich = 2.0 * p2 - p1;
    assert!(
        (rich - q).abs() <= (p1 - p2).abs() + 0.02,
        "{name}: observed orders {p1:.3}, {p2:.3} (Richardson {rich:.3}), expected {q} \
         (errors {errs:?})"
    );
    assert!(
        (p2 - q).abs() < 0.5,
        "{name}: not in the asymptotic range: orders {p1:.3}, {p2:.3}, expected {q}"
    );
    assert!(
        errs[2] > 100.0 * roundoff,
        "{name}: finest error {:e} near round-off {roundoff:e}",
        errs[2]
    );
}

/// RK4's interpolant is the cubic Hermite: with exact data its midpoint error is
/// `h^4/384 |y''''|` = `(wh)^4/384 |z|` for the oscillator (the Peano kernel of the Hermite
/// remainder is one-signed, so `|e| = (wh)^4/384 |z| |mean of e^{-iwτ} over the kernel|`,
/// within `(wh)^2/60` of 1: variance of the 5-knot B-spline density, h^2/30). The data are
/// not exact: y1 carries RK4's local error `(wh)^5/120 |z|` (leading term of
/// `e^{-ix} - R(-ix)`), which reaches the midpoint with weight 1/2 (value) plus wh/8
/// (slope): relative to the remainder, `3.2 wh (1/2 + wh/8)`. So
/// `|E / ((wh)^4/384) - 1| <= (wh)^2/60 + 3.2 wh (1/2 + wh/8)`.
#[test]
fn rk4_midpoint_error_is_the_hermite_remainder() {
    let w = 2.0;
    for h in [0.02, 0.01, 0.005] {
        let x = w * h;
        let e = midpoint_error(&fixed_cfg(Method::Rk4, h), w, 10.0, None);
        let pred = x.powi(4) / 384.0;
        let band = x * x / 60.0 + 3.2 * x * (0.5 + x / 8.0);
        assert!(
            (e / pred - 1.0).abs() <= band,
            "h = {h}: midpoint error {e:e}, Hermite remainder {pred:e}, ratio {} (band {band})",
            e / pred
        );
    }
}

/// RK78 at the large steps of an orbit: its order-7 extension stays at the accuracy of the
/// step ends, where a cubic Hermite through the same step ends does not. Errors at every
/// step midpoint against the closed-form Kepler solution.
///
/// Bound for the extension: the global error at the step's start (measured against the
/// closed form) plus the interpolant's local error. The latter's leading error coefficients
/// are 0.85x those of the step's own error estimate (order-8 tree residuals, computed in
/// dense_coefficients.py), which the controller keeps below 1 in the weighted RMS norm, i.e.
/// each component below sqrt(6) (atol + rtol |y_i|); we allow twice that.
#[test]
fn rk78_extension_keeps_its_accuracy_at_large_steps() {
    let orb = Orbit::rma();
    let (rtol, atol) = (1e-10, 1e-6);
    let cfg = IntegratorConfig::new(Method::Rk78, 60.0).with_tolerances(rtol, atol);
    let mut y = orb.state(0.0);
    let mut sys = Kepler { mu: orb.mu };
    let (mut worst_ext, mut worst_herm, mut worst_bound, mut max_h) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut u = [0.0; 6];
    let mut f0 = [0.0; 6];
    let mut f1 = [0.0; 6];
    let mut kep = Kepler { mu: orb.mu };
    integrate_dense(
        &mut sys,
        &cfg,
        0.0,
        &mut y,
        orb.period(),
        &mut |s: &Step| {
            let h = s.t - s.t_prev;
            max_h = max_h.max(h);
            let tm = s.t_prev + 0.5 * h;
            let exact = orb.state(tm);
            s.interpolate(tm, &mut u);
            let ext = dist3(&u, &exact);
            // cubic Hermite from the same step ends, at the midpoint: (y0+y1)/2 + h (f0-f1)/8
            kep.rhs(s.t_prev, s.y_prev, &mut f0);
            kep.rhs(s.t, s.y, &mut f1);
            let herm: Vec<f64> = (0..3)
                .map(|i| 0.5 * (s.y_prev[i] + s.y[i]) + h * (f0[i] - f1[i]) / 8.0)
                .collect();
            let her = dist3(&herm, &exact);
            let g_err = dist3(s.y_prev, &orb.state(s.t_prev));
            let r = norm3(s.y_prev).max(norm3(s.y));
            let interp = 2.0 * 6f64.sqrt() * 3f64.sqrt() * (atol + rtol * r);
            let bound = g_err + interp;
            assert!(
                ext <= bound,
                "midpoint {tm}: extension error {ext:e} m above bound {bound:e} m"
            );
            worst_ext = worst_ext.max(ext);
            worst_herm = worst_herm.max(her);
            worst_bound = worst_bound.max(bound);
            ControlFlow::Continue(())
        },
    )
    .expect("integration failed");
    println!(
        "RK78 on the RMA orbit, steps up to {max_h:.0} s: midpoint error {worst_ext:.2e} m \
         (bound {worst_bound:.2e} m), cubic Hermite {worst_herm:.2e} m"
    );
    // the point of the test: at these steps the cubic is far off, the extension is not
    assert!(
        worst_herm > 100.0 * worst_ext,
        "steps too small to show the difference"
    );
}

// ---------------------------------------------------------------- same bits, costs

/// `integrate_dense` (and `integrate_events`, whose event location never changes a step)
/// reach the same step ends as `integrate`, bit for bit, for every method; the interpolant
/// returns the step ends exactly and is continuous at them.
#[test]
fn dense_and_event_runs_reach_the_same_bits_as_integrate() {
    let orb = Orbit::rma();
    for method in Method::ALL {
        let cfg = match method {
            Method::Rk4 | Method::Rk6 | Method::Abm4 => IntegratorConfig::new(method, 20.0),
            _ => IntegratorConfig::new(method, 20.0).with_tolerances(1e-9, 1e-3),
        };
        let t_end = 0.6 * orb.period();
        let mut plain: Vec<(f64, Vec<f64>)> = Vec::new();
        let mut y = orb.state(0.0);
        integrate(
            &mut Kepler { mu: orb.mu },
            &cfg,
            0.0,
            &mut y,
            t_end,
            &mut |t, y| {
                plain.push((t, y.to_vec()));
                ControlFlow::Continue(())
            },
        )
        .expect("plain run failed");
        let y_plain = y;

        let mut dense: Vec<(f64, Vec<f64>)> = vec![(0.0, orb.state(0.0).to_vec())];
        let mut y = orb.state(0.0);
        let mut u = [0.0; 6];
        integrate_dense(
            &mut Kepler { mu: orb.mu },
            &cfg,
            0.0,
            &mut y,
            t_end,
            &mut |s| {
                // endpoints exact, and the polynomial continuous at the step end (b(1) = b):
                // within its round-off, sum|coef| eps |increment|
                s.interpolate(s.t_prev, &mut u);
                assert_eq!(&u[..], s.y_prev);
                s.interpolate(s.t, &mut u);
                assert_eq!(&u[..], s.y);
                let h = s.t - s.t_prev;
                s.interpolate(s.t - 1e-9 * h, &mut u);
                let jump = dist3(&u, s.y);
                let incr = dist3(s.y, s.y_prev);
                let v = norm3(&s.y[3..]);
                assert!(
                    jump <= 1e-9 * h * v * 2.0 + 3.4e3 * 4.0 * f64::EPSILON * incr + 1e-9,
                    "{method:?}: interpolant jumps {jump:e} m at the step end"
                );
                dense.push((s.t, s.y.to_vec()));
                ControlFlow::Continue(())
            },
        )
        .expect("dense run failed");
        assert_eq!(plain, dense, "{method:?}: step ends differ");
        assert_eq!(y, y_plain, "{method:?}: final state differs");

        // event location on the same run changes nothing either
        let mut y = orb.state(0.0);
        let mut g = |_t: f64, y: &[f64], out: &mut [f64]| {
            out[0] = y[0] * y[3] + y[1] * y[4] + y[2] * y[5];
            out[1] = y[1];
        };
        let mut ev = EventSet::new(
            vec![
                Event::new(Direction::Either, 1e-6),
                Event::new(Direction::Rising, 1e-6),
            ],
            &mut g,
        )
        .with_samples_per_step(4);
        let mut ends: Vec<(f64, Vec<f64>)> = vec![(0.0, orb.state(0.0).to_vec())];
        let run = integrate_events(
            &mut Kepler { mu: orb.mu },
            &cfg,
            0.0,
            &mut y,
            t_end,
            &mut ev,
            &mut |s| {
                ends.push((s.t, s.y.to_vec()));
                ControlFlow::Continue(())
            },
        )
        .expect("event run failed");
        assert_eq!(plain, ends, "{method:?}: step ends differ with events");
        assert_eq!(y, y_plain, "{method:?}: final state differs with events");
        assert!(!run.hits.is_empty(), "{method:?}: apogee not found");
    }
}

/// rhs calls are counted exactly, the FSAL stage is reused (one call per step less than
/// `integrate` for the explicit Runge-Kutta methods, plus one for the last step's f1), and
/// RK6/RK78's extra stages are evaluated once per interpolated step, only then.
#[test]
fn dense_costs_are_counted() {
    let orb = Orbit::rma();
    for (method, extra) in [
        (Method::Rk4, 0u64),
        (Method::Rk6, 1),
        (Method::Rkf45, 0),
        (Method::Rk78, 5),
    ] {
        let cfg = match method {
            Method::Rk4 | Method::Rk6 => IntegratorConfig::new(method, 20.0),
            _ => IntegratorConfig::new(method, 20.0).with_tolerances(1e-9, 1e-3),
        };
        let t_end = 0.5 * orb.period();
        let mut sys = Counting {
            inner: Kepler { mu: orb.mu },
            calls: 0,
        };
        let mut y = orb.state(0.0);
        let (plain, _) = integrate(&mut sys, &cfg, 0.0, &mut y, t_end, &mut |_, _| {
            ControlFlow::Continue(())
        })
        .expect("plain");
        assert_eq!(plain.rhs_evals, sys.calls);

        // interpolate every other step, twice (the second call must not re-evaluate)
        let mut sys = Counting {
            inner: Kepler { mu: orb.mu },
            calls: 0,
        };
        let mut y = orb.state(0.0);
        let mut u = [0.0; 6];
        let mut k = 0u64;
        let mut interpolated = 0u64;
        let (dense, _) = integrate_dense(&mut sys, &cfg, 0.0, &mut y, t_end, &mut |s| {
            if k.is_multiple_of(2) {
                s.interpolate(s.t_prev + 0.3 * (s.t - s.t_prev), &mut u);
                s.interpolate(s.t_prev + 0.6 * (s.t - s.t_prev), &mut u);
                interpolated += 1;
            }
            k += 1;
            ControlFlow::Continue(())
        })
        .expect("dense");
        assert_eq!(
            dense.rhs_evals, sys.calls,
            "{method:?}: stats vs true calls"
        );
        assert_eq!(dense.steps, plain.steps);
        assert_eq!(dense.rejected, plain.rejected);
        // plain: s per attempt; dense: s - 1 per attempt + 1 (first k1) + 1 per step (FSAL)
        let attempts = plain.steps + plain.rejected;
        let s = plain.rhs_evals / attempts;
        assert_eq!(plain.rhs_evals, s * attempts, "{method:?}");
        assert_eq!(
            dense.rhs_evals,
            (s - 1) * attempts + 1 + plain.steps + extra * interpolated,
            "{method:?}"
        );
    }
}

// ---------------------------------------------------------------- events: closed forms

/// Free fall from height H: impact at t1 = sqrt(2H/g) (terminal, falling gap), then a
/// bounce with restitution e continued from the stop state, and the second impact at its
/// closed form. The solution is a quadratic, integrated and interpolated exactly by every
/// method here (order >= 2, interpolants of order >= 3), so the only errors are the root
/// tolerance and round-off: the hit is in [t_root, t_root + t_tol] plus round-off of the
/// height near 0 (a few eps H) over the impact speed, 1e-12 s allowed.
#[test]
fn free_fall_impact_and_bounce() {
    let (g0, height, e, tol): (f64, f64, f64, f64) = (9.80665, 100.0, 0.8, 1e-10);
    let t1 = (2.0 * height / g0).sqrt();
    let ro = 1e-12;
    for (method, dt) in [
        (Method::Rk4, 0.37),
        (Method::Rk6, 0.37),
        (Method::Rkf45, 0.37),
        (Method::Rk78, 0.37),
        (Method::Abm4, 0.37),
    ] {
        let cfg = IntegratorConfig::new(method, dt).with_tolerances(1e-9, 1e-9);
        let mut sys = FreeFall { g: g0 };
        let mut y = [height, 0.0];
        let mut gfun = |_t: f64, y: &[f64], out: &mut [f64]| out[0] = y[0];
        let mut ev = EventSet::new(vec![Event::terminal(Direction::Falling, tol)], &mut gfun);
        let mut last_t = 0.0;
        let run = integrate_events(&mut sys, &cfg, 0.0, &mut y, 60.0, &mut ev, &mut |s| {
            last_t = s.t;
            ControlFlow::Continue(())
        })
        .expect("first leg");
        assert_eq!(run.stopped_by, Some(0), "{method:?}");
        assert_eq!(run.hits.len(), 1, "{method:?}");
        let th = run.t;
        assert!(
            th >= t1 - ro && th <= t1 + tol + ro,
            "{method:?}: impact at {th}, closed form {t1} (+{tol})"
        );
        assert_eq!(last_t, th, "{method:?}: observer did not see the cut step");
        assert_eq!(run.hits[0].t, th);
        assert_eq!(run.hits[0].y, y.to_vec());
        assert!(
            y[0] <= 0.0,
            "{method:?}: stop state not past the crossing: z = {}",
            y[0]
        );
        assert!(
            (y[1] + g0 * th).abs() < 1e-12 * g0 * th,
            "{method:?}: impact speed"
        );

        // bounce: reverse the velocity with restitution e and continue from (th, y)
        y[1] *= -e;
        let (z0, v0) = (y[0], y[1]);
        // closed form of the continued motion: z0 + v0 τ - g τ^2/2 = 0, the positive root
        let t2 = th + (v0 + (v0 * v0 + 2.0 * g0 * z0).sqrt()) / g0;
        let mut gfun = |_t: f64, y: &[f64], out: &mut [f64]| out[0] = y[0];
        let mut ev = EventSet::new(vec![Event::terminal(Direction::Falling, tol)], &mut gfun);
        let run2: EventRun =
            integrate_events(&mut sys, &cfg, th, &mut y, 60.0, &mut ev, &mut |_| {
                ControlFlow::Continue(())
            })
            .expect("second leg");
        assert_eq!(run2.hits.len(), 1, "{method:?}: {:?}", run2.hits);
        let t2h = run2.t;
        assert!(
            t2h >= t2 - ro && t2h <= t2 + tol + ro,
            "{method:?}: second impact at {t2h}, closed form {t2}"
        );
        // against the idealised bounce t1 (1 + 2e): the first hit's offset δ <= tol enters
        // as δ (1 + 2e - 1/e) to first order, plus the second hit's own tolerance
        let ideal = t1 * (1.0 + 2.0 * e);
        let allow = tol * ((1.0 + 2.0 * e - 1.0 / e).abs() + 1.0) + 2.0 * ro;
        assert!(
            (t2h - ideal).abs() <= allow,
            "{method:?}: second impact {t2h} vs ideal {ideal} (allowed {allow:e})"
        );
    }
}

/// Closest approach of two bodies in straight-line motion: g = d/dt |Δr|^2 = 2 Δr·Δv,
/// rising (a minimum of the distance). Closed form t* = -Δr0·Δv / |Δv|^2, distance
/// |Δr0 + Δv t*|. The motion is linear, so integration and dense output are exact but for
/// round-off: the time is within the root tolerance plus round-off (at most ~1000 roundings
/// of size eps (|r1| + |r2|) in Δr, from the steps and the root finder's evaluations, over
/// |Δv|: a position error δ moves the zero of 2Δr·Δv by δ/|Δv|); the distance within
/// |Δv|^2 tol^2 / (2 d*) (the distance is stationary there) plus the same round-off.
#[test]
fn closest_approach_in_straight_lines() {
    let r1 = [7000.0, -1200.0, 300.0];
    let v1 = [-12.0, 3.0, 0.5];
    let r2 = [6500.0, 400.0, -100.0];
    let v2 = [1.5, -2.0, 4.0];
    let dr: Vec<f64> = (0..3).map(|i| r2[i] - r1[i]).collect();
    let dv: Vec<f64> = (0..3).map(|i| v2[i] - v1[i]).collect();
    let dv2: f64 = dv.iter().map(|x| x * x).sum();
    let t_star = -(0..3).map(|i| dr[i] * dv[i]).sum::<f64>() / dv2;
    let d_star = norm3(&[
        dr[0] + dv[0] * t_star,
        dr[1] + dv[1] * t_star,
        dr[2] + dv[2] * t_star,
    ]);
    assert!(
        t_star > 10.0,
        "set-up: approach should be ahead, t* = {t_star}"
    );
    let tol = 1e-9;
    let ro_x = 1e3 * f64::EPSILON * (norm3(&r1) + norm3(&r2));
    let ro_t = ro_x / dv2.sqrt();
    for method in [Method::Rk4, Method::Rk78, Method::Bdf] {
        let cfg = IntegratorConfig::new(method, 7.0);
        let mut y = [0.0; 12];
        y[..3].copy_from_slice(&r1);
        y[3..6].copy_from_slice(&v1);
        y[6..9].copy_from_slice(&r2);
        y[9..].copy_from_slice(&v2);
        let mut g = |_t: f64, y: &[f64], out: &mut [f64]| {
            out[0] = 2.0
                * (0..3)
                    .map(|i| (y[6 + i] - y[i]) * (y[9 + i] - y[3 + i]))
                    .sum::<f64>();
        };
        let mut ev = EventSet::new(vec![Event::new(Direction::Rising, tol)], &mut g);
        let run = integrate_events(
            &mut TwoLines,
            &cfg,
            0.0,
            &mut y,
            200.0,
            &mut ev,
            &mut cont_step(),
        )
        .expect("run");
        assert_eq!(run.hits.len(), 1, "{method:?}: {:?}", run.hits);
        let hit = &run.hits[0];
        assert_eq!(hit.direction, Direction::Rising);
        assert!(
            hit.t >= t_star - ro_t && hit.t <= t_star + tol + ro_t,
            "{method:?}: closest approach at {}, closed form {t_star}",
            hit.t
        );
        let d = dist3(&hit.y[6..9], &hit.y[..3]);
        let allow = dv2 * tol * tol / (2.0 * d_star) + ro_x;
        assert!(
            (d - d_star).abs() <= allow,
            "{method:?}: distance {d} vs {d_star} (allowed {allow:e})"
        );
    }
}

/// Oscillator x = sin(wt) (x0 = 0, v0 = w) with RK4 at w h = 0.1: zeros at kπ/w, directions
/// alternating (falling at odd k), the one at t0 not reported; a `Rising` filter keeps only
/// the even k. Time bound: t_tol plus the state error over |dx/dt| = w at a zero. The state
/// error in the step is the Hermite interpolation of the step-end errors (at most
/// `E_g (1 + wh/4)`, E_g the largest global error at the step ends, measured against the
/// closed form; the Hermite basis sums |h00|+|h01| = 1 and |h10|+|h11| <= 1/4 with slopes
/// `w E_g`) plus the Hermite remainder for exact data, `(wh)^4/384`.
#[test]
fn oscillator_zero_crossings_and_direction_filter() {
    let (w, h, tol, t_end) = (2.0, 0.05, 1e-10, 20.0);
    let cfg = IntegratorConfig::new(Method::Rk4, h);
    let mut e_g: f64 = 0.0;
    let mut run_with = |dir: Direction| -> EventRun {
        let mut y = [0.0, w];
        let mut g = |_t: f64, y: &[f64], out: &mut [f64]| out[0] = y[0];
        let mut ev = EventSet::new(vec![Event::new(dir, tol)], &mut g);
        integrate_events(
            &mut Harmonic { w },
            &cfg,
            0.0,
            &mut y,
            t_end,
            &mut ev,
            &mut |s| {
                let ex = [(w * s.t).sin(), w * (w * s.t).cos()];
                e_g = e_g.max(((s.y[0] - ex[0]).powi(2) + ((s.y[1] - ex[1]) / w).powi(2)).sqrt());
                ControlFlow::Continue(())
            },
        )
        .expect("run")
    };
    let both = run_with(Direction::Either);
    let rising = run_with(Direction::Rising);
    let x = w * h;
    let bound = tol + (e_g * (1.0 + x / 4.0) + x.powi(4) / 384.0) / w;
    let n_zeros = (t_end * w / PI).floor() as usize;
    assert_eq!(
        both.hits.len(),
        n_zeros,
        "hits {:?}",
        both.hits.iter().map(|h| h.t).collect::<Vec<_>>()
    );
    for (i, hit) in both.hits.iter().enumerate() {
        let k = i + 1;
        let want = k as f64 * PI / w;
        assert!(
            (hit.t - want).abs() <= bound,
            "zero {k}: {} vs {want} (bound {bound:e})",
            hit.t
        );
        let dir = if k % 2 == 1 {
            Direction::Falling
        } else {
            Direction::Rising
        };
        assert_eq!(hit.direction, dir, "zero {k}");
    }
    assert_eq!(rising.hits.len(), n_zeros / 2);
    for (i, hit) in rising.hits.iter().enumerate() {
        let want = 2.0 * (i + 1) as f64 * PI / w;
        assert!(
            (hit.t - want).abs() <= bound,
            "rising zero {i}: {} vs {want}",
            hit.t
        );
        assert_eq!(hit.direction, Direction::Rising);
    }
    println!("oscillator zeros: global error {e_g:.2e}, time bound {bound:.2e} s");
}

/// Several zero crossings per step: g = sin(w y) on a clock y = t, stepped with RK4 at
/// h = 10.3 periods (the clock is integrated and interpolated exactly at any step). With one
/// sign check per step most crossings come in pairs inside a step and are missed (the
/// documented even-root limitation); with 64 checks per step (h/64 = 0.16 periods, below the
/// half period between zeros) every rising zero 2πk/w is found, in order, several per step.
/// Time accuracy: t_tol plus round-off of sin's argument (eps w t over w: eps t).
#[test]
fn several_crossings_per_step_need_sub_sampling() {
    let w = 3.0;
    let period = 2.0 * PI / w;
    let h = 10.3 * period;
    let t_end = 100.0 * period + 0.25 * period;
    let tol = 1e-10;
    let cfg = IntegratorConfig::new(Method::Rk4, h);
    let run_with = |m: u32| -> (EventRun, Vec<(f64, f64)>) {
        let mut y = [0.0];
        let mut g = |_t: f64, y: &[f64], out: &mut [f64]| out[0] = (w * y[0]).sin();
        let mut ev = EventSet::new(vec![Event::new(Direction::Rising, tol)], &mut g)
            .with_samples_per_step(m);
        let mut steps = Vec::new();
        let run = integrate_events(&mut Clock, &cfg, 0.0, &mut y, t_end, &mut ev, &mut |s| {
            steps.push((s.t_prev, s.t));
            ControlFlow::Continue(())
        })
        .expect("run");
        (run, steps)
    };
    let (coarse, steps) = run_with(1);
    assert!(
        coarse.hits.len() <= steps.len(),
        "one check per step finds at most one per step"
    );
    assert!(
        coarse.hits.len() < 100,
        "coarse run found {} zeros",
        coarse.hits.len()
    );
    let (fine, _) = run_with(64);
    assert_eq!(fine.hits.len(), 100, "all 100 rising zeros");
    for (k, hit) in fine.hits.iter().enumerate() {
        let want = (k + 1) as f64 * period;
        assert!(
            hit.t >= want - 1e-13 * want && hit.t <= want + tol + 1e-13 * want,
            "zero {}: {} vs {want}",
            k + 1,
            hit.t
        );
    }
    let most = steps
        .iter()
        .map(|&(a, b)| fine.hits.iter().filter(|x| x.t > a && x.t <= b).count())
        .max()
        .unwrap_or(0);
    assert!(most >= 10, "at most {most} zeros in one step");
}

/// Several crossings per step on a real oscillator: x = cos(wt), v = -w sin(wt), stepped
/// with RK78 at w h = 0.5 (accurate there), and g = sin(N φ) with φ = atan2(-v/w, x) = w t
/// its phase (N = 40: zeros kπ/(N w), 6.4 per step, continuous across the wrap of atan2).
/// Rising zeros are at 2jπ/(N w). With one check per step most are missed; with 32 checks
/// per step (h/32 below the π/(N w) spacing) all are found. Time bound: t_tol plus the phase
/// error over w, the phase error at most |δz|/|z|, δz the state error inside the step: the
/// global error at the step start plus the interpolant's local error, both measured against
/// closed forms in the same run (the exact solution, and the exact solution through each
/// step's start, at θ = 1/4, 1/2, 3/4), plus round-off of N φ (~ N w t eps, over N w).
#[test]
fn oscillator_phase_crossings_several_per_step() {
    let (w, n, h, tol, t_end) = (1.0f64, 40.0f64, 0.5, 1e-10, 10.0);
    let cfg = fixed_cfg(Method::Rk78, h);
    let (mut e_g, mut e_loc) = (0.0f64, 0.0f64);
    let mut run_with = |m: u32| -> EventRun {
        let mut y = [1.0, 0.0];
        let mut g = |_t: f64, y: &[f64], out: &mut [f64]| {
            out[0] = (n * (-y[1] / w).atan2(y[0])).sin();
        };
        let mut ev = EventSet::new(vec![Event::new(Direction::Rising, tol)], &mut g)
            .with_samples_per_step(m);
        let mut u = [0.0; 2];
        integrate_events(
            &mut Harmonic { w },
            &cfg,
            0.0,
            &mut y,
            t_end,
            &mut ev,
            &mut |s| {
                let zerr = |a: &[f64], b: [f64; 2]| {
                    ((a[0] - b[0]).powi(2) + ((a[1] - b[1]) / w).powi(2)).sqrt()
                };
                e_g = e_g.max(zerr(
                    s.y_prev,
                    [(w * s.t_prev).cos(), -w * (w * s.t_prev).sin()],
                ));
                for th in [0.25, 0.5, 0.75] {
                    let tau = th * (s.t - s.t_prev);
                    s.interpolate(s.t_prev + tau, &mut u);
                    let (x0, v0) = (s.y_prev[0], s.y_prev[1]);
                    let (c, sn) = ((w * tau).cos(), (w * tau).sin());
                    e_loc = e_loc.max(zerr(&u, [x0 * c + v0 / w * sn, -x0 * w * sn + v0 * c]));
                }
                ControlFlow::Continue(())
            },
        )
        .expect("run")
    };
    let coarse = run_with(1);
    let fine = run_with(32);
    let want: Vec<f64> = (1..)
        .map(|j| 2.0 * PI * j as f64 / (n * w))
        .take_while(|&t| t <= t_end)
        .collect();
    assert!(
        coarse.hits.len() < want.len() / 2,
        "coarse found {}",
        coarse.hits.len()
    );
    assert_eq!(fine.hits.len(), want.len());
    let bound = tol + (e_g + e_loc) / w + 8.0 * f64::EPSILON * t_end;
    for (hit, &t) in fine.hits.iter().zip(&want) {
        assert!(
            (hit.t - t).abs() <= bound,
            "zero at {} vs {t} (bound {bound:e})",
            hit.t
        );
    }
    let per_step = (0..(t_end / h) as usize)
        .map(|k| {
            let (a, b) = (k as f64 * h, (k + 1) as f64 * h);
            fine.hits.iter().filter(|x| x.t > a && x.t <= b).count()
        })
        .max()
        .unwrap_or(0);
    assert!(per_step >= 3, "at most {per_step} rising zeros in one step");
    println!(
        "phase crossings: {} rising zeros, up to {per_step} per step, bound {bound:.1e} s \
         (global {e_g:.1e}, interpolant {e_loc:.1e})",
        fine.hits.len()
    );
}

/// Simultaneous events in one step: reported in time order; a terminal one stops the run at
/// its time, and a later hit of the same step (never reached) is dropped; the direction
/// filter drops the falling crossing of a rising-only event; an event exactly at t0 is not
/// reported. On the clock y = t, so the dense output is exact.
#[test]
fn simultaneous_events_in_time_order_and_terminal_cut() {
    let tol = 1e-12;
    let cfg = IntegratorConfig::new(Method::Rk4, 1.0);
    let mut g = |_t: f64, y: &[f64], out: &mut [f64]| {
        out[0] = y[0] - 0.7; // rising, after the terminal one: dropped
        out[1] = y[0] - 0.3; // rising: reported first
        out[2] = y[0] - 0.5; // rising, terminal
        out[3] = 0.4 - y[0]; // falling at 0.4, but rising-only: filtered
        out[4] = 0.45 - y[0]; // falling at 0.45, reported
        out[5] = y[0]; // zero at t0: not reported
    };
    let mut ev = EventSet::new(
        vec![
            Event::new(Direction::Rising, tol),
            Event::new(Direction::Rising, tol),
            Event::terminal(Direction::Rising, tol),
            Event::new(Direction::Rising, tol),
            Event::new(Direction::Falling, tol),
            Event::new(Direction::Either, tol),
        ],
        &mut g,
    );
    let mut y = [0.0];
    let mut seen = Vec::new();
    let run = integrate_events(&mut Clock, &cfg, 0.0, &mut y, 5.0, &mut ev, &mut |s| {
        seen.push((s.t_prev, s.t, s.y[0]));
        ControlFlow::Continue(())
    })
    .expect("run");
    let got: Vec<(usize, Direction)> = run.hits.iter().map(|h| (h.event, h.direction)).collect();
    assert_eq!(
        got,
        vec![
            (1, Direction::Rising),
            (4, Direction::Falling),
            (2, Direction::Rising)
        ]
    );
    for (hit, want) in run.hits.iter().zip([0.3, 0.45, 0.5]) {
        assert!(
            hit.t >= want - 1e-15 && hit.t <= want + tol + 1e-15,
            "{hit:?}"
        );
        assert!((hit.y[0] - hit.t).abs() < 1e-15, "{hit:?}");
    }
    assert_eq!(run.stopped_by, Some(2));
    assert_eq!(run.t, run.hits[2].t);
    assert_eq!(y[0], run.hits[2].y[0]);
    assert_eq!(seen.len(), 1, "{seen:?}");
    assert_eq!(
        seen[0].1, run.t,
        "the observer sees the step cut at the event"
    );
}

/// Kepler orbit (RMA, scenarios/rma.ron): apogee and perigee passages where the radial
/// velocity r·v crosses zero, falling at apogee ((k + 1/2) T), rising at perigee (k T),
/// T = 2π sqrt(a^3/mu) = 11,176.4 s (Table 3: 11,176.25 s), with RK78 and with BDF.
///
/// Time bound: t_tol plus the error of g = r·v at the passage over |dg/dt| = v^2 - mu/r
/// (r·v = 0 there), with |δg| <= |δr| v + r |δv|. The state error is the global error at the
/// step ends (measured against the closed form, its maximum over the run) plus the
/// interpolant's local error: RK78 <= 2 sqrt(6) (atol + rtol |y_i|) per component (see
/// `rk78_extension_keeps_its_accuracy_at_large_steps`); BDF of order q: the new polynomial is
/// the predictor's plus d L(t) with |L| <= 1 on the step, the predictor's error inside the
/// step is below its error at the step end (Π (j + 1/2) <= (q+1)! for the node products), and
/// the error test keeps |d|/(q+1) <= sqrt(6) (atol + rtol |y_i|): at most 2 (q+1) <= 12 times
/// that. The apsis radius must match rp/ra within the position error (r is stationary there,
/// so the time offset enters only quadratically: |r''| δt^2/2).
#[test]
fn kepler_apsides_rk78_and_bdf() {
    let orb = Orbit::rma();
    let t_period = orb.period();
    assert!((t_period - 11176.25).abs() < 1.0, "T = {t_period}"); // Table 3, to its rounding
    let (rp, ra) = (orb.a * (1.0 - orb.e), orb.a * (1.0 + orb.e));
    for (method, rtol, atol, c_interp) in [
        (Method::Rk78, 1e-11, 1e-6, 2.0),
        (Method::Bdf, 1e-10, 1e-5, 12.0),
    ] {
        let cfg = IntegratorConfig::new(method, 10.0).with_tolerances(rtol, atol);
        let mut y = orb.state(0.0);
        let mut g = |_t: f64, y: &[f64], out: &mut [f64]| {
            out[0] = y[0] * y[3] + y[1] * y[4] + y[2] * y[5];
        };
        let tol = 1e-6;
        let mut ev = EventSet::new(vec![Event::new(Direction::Either, tol)], &mut g);
        let (mut e_r, mut e_v) = (0.0f64, 0.0f64);
        let t_end = 2.75 * t_period;
        let run = integrate_events(
            &mut Kepler { mu: orb.mu },
            &cfg,
            0.0,
            &mut y,
            t_end,
            &mut ev,
            &mut |s| {
                let ex = orb.state(s.t);
                e_r = e_r.max(dist3(&s.y[..3], &ex[..3]));
                e_v = e_v.max(dist3(&s.y[3..], &ex[3..]));
                ControlFlow::Continue(())
            },
        )
        .expect("run");
        let k3 = 3f64.sqrt() * 6f64.sqrt() * c_interp;
        let d_r = e_r + k3 * (atol + rtol * ra);
        let d_v = e_v + k3 * (atol + rtol * orb.state(0.0)[4]);
        let names: Vec<_> = run
            .hits
            .iter()
            .map(|h| (h.direction, (h.t / t_period * 2.0).round() as i64))
            .collect();
        assert_eq!(
            names,
            vec![
                (Direction::Falling, 1),
                (Direction::Rising, 2),
                (Direction::Falling, 3),
                (Direction::Rising, 4),
                (Direction::Falling, 5),
            ],
            "{method:?}"
        );
        let mut worst = 0.0f64;
        for (i, hit) in run.hits.iter().enumerate() {
            let want = 0.5 * (i + 1) as f64 * t_period;
            let r = norm3(&hit.y[..3]);
            let v = norm3(&hit.y[3..]);
            let gdot = (v * v - orb.mu / r).abs();
            let bound = tol + (d_r * v + r * d_v) / gdot;
            let dt = hit.t - want;
            worst = worst.max(dt.abs());
            println!(
                "{method:?} apsis {}: t = {:.6} s, closed form {want:.6} s, off {dt:+.2e} s \
                 (bound {bound:.2e}), r = {r:.3} m",
                i + 1,
                hit.t
            );
            assert!(
                dt.abs() <= bound,
                "{method:?} apsis {}: {dt:e} s off (bound {bound:e})",
                i + 1
            );
            let r_want = if i % 2 == 0 { ra } else { rp };
            let rdd = orb.mu / (r * r) + v * v / r;
            let r_allow = d_r + rdd * bound * bound / 2.0;
            assert!(
                (r - r_want).abs() <= r_allow,
                "{method:?} apsis radius {r} vs {r_want}"
            );
        }
        println!(
            "{method:?}: {} steps, apsis times within {worst:.2e} s (global error {e_r:.2e} m)",
            run.stats.steps
        );
    }
}

/// A stiff problem under BDF: a transient z = 1 - exp(-lam t) (lam = 1e4) and the
/// Prothero-Robinson component y = cos t with Jacobian eigenvalue -1e6. Events: z = 1/2
/// rising at ln 2 / lam (inside the transient), y = 0 falling at π/2 (terminal). Bounds as in
/// the Kepler test: t_tol plus (global error at the step ends, measured against the closed
/// forms, + 2 (q+1) sqrt(2) (atol + rtol |y_i|) for the BDF interpolant) over |dg/dt|
/// (lam/2 and 1). An explicit method would need h < 2.8e-6 s here (RK4's real stability
/// limit 2.785 over mu = 1e6), i.e. 5.6e5 steps to π/2: BDF must need under 1% of that.
#[test]
fn stiff_transient_event_under_bdf() {
    let (lam, mu) = (1e4, 1e6);
    let (rtol, atol) = (1e-8, 1e-10);
    let cfg = IntegratorConfig::new(Method::Bdf, 1e-7).with_tolerances(rtol, atol);
    let mut y = [0.0, 1.0];
    let mut g = |_t: f64, y: &[f64], out: &mut [f64]| {
        out[0] = y[0] - 0.5;
        out[1] = y[1];
    };
    let tol = 1e-9;
    let mut ev = EventSet::new(
        vec![
            Event::new(Direction::Rising, tol),
            Event::terminal(Direction::Falling, tol),
        ],
        &mut g,
    );
    let (mut ez, mut ey) = (0.0f64, 0.0f64);
    let run = integrate_events(
        &mut StiffPair { lam, mu },
        &cfg,
        0.0,
        &mut y,
        3.0,
        &mut ev,
        &mut |s| {
            ez = ez.max((s.y[0] - (1.0 - (-lam * s.t).exp())).abs());
            ey = ey.max((s.y[1] - s.t.cos()).abs());
            ControlFlow::Continue(())
        },
    )
    .expect("run");
    assert_eq!(run.hits.len(), 2, "{:?}", run.hits);
    let interp = 12.0 * 2f64.sqrt() * (atol + rtol);
    let (t_z, t_y) = (2f64.ln() / lam, PI / 2.0);
    let bz = tol + (ez + interp) / (lam / 2.0);
    let by = tol + (ey + interp) / 1.0;
    assert_eq!((run.hits[0].event, run.hits[1].event), (0, 1));
    assert!(
        (run.hits[0].t - t_z).abs() <= bz,
        "z event {} vs {t_z} (bound {bz:e})",
        run.hits[0].t
    );
    assert!(
        (run.hits[1].t - t_y).abs() <= by,
        "y event {} vs {t_y} (bound {by:e})",
        run.hits[1].t
    );
    assert_eq!(run.stopped_by, Some(1));
    assert_eq!(run.t, run.hits[1].t);
    assert!(y[1] <= 0.0, "stop state not past the crossing: {}", y[1]);
    assert!(run.stats.steps < 5600, "{} steps", run.stats.steps);
    println!(
        "stiff BDF: {} steps, event errors {:.1e} s, {:.1e} s (bounds {bz:.1e}, {by:.1e})",
        run.stats.steps,
        run.hits[0].t - t_z,
        run.hits[1].t - t_y
    );
}

// ---------------------------------------------------------------- errors

#[test]
fn bad_event_settings_are_typed_errors() {
    let cfg = IntegratorConfig::new(Method::Rk4, 0.1);
    let mut g = |_t: f64, y: &[f64], out: &mut [f64]| {
        out[0] = y[0];
        out[1] = y[0];
    };
    let mut ev = EventSet::new(
        vec![
            Event::new(Direction::Rising, 1e-6),
            Event::new(Direction::Rising, f64::NAN),
        ],
        &mut g,
    )
    .with_samples_per_step(0);
    let mut y = [0.0];
    let err = integrate_events(
        &mut Clock,
        &cfg,
        0.0,
        &mut y,
        1.0,
        &mut ev,
        &mut cont_step(),
    )
    .expect_err("accepted bad settings");
    match &err {
        IntegrateError::InvalidConfig(v) => {
            let paths: Vec<&str> = v.iter().map(|x| x.path.as_str()).collect();
            assert_eq!(paths, vec!["events[1].t_tol_s", "samples_per_step"]);
        }
        other => panic!("wrong error {other:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.contains("events[1].t_tol_s") && msg.contains("samples_per_step"),
        "{msg}"
    );
    // the state is untouched, and the usual integrator errors still come first
    assert_eq!(y, [0.0]);
    let mut y2 = [0.0, 1.0];
    let mut g1 = |_t: f64, y: &[f64], out: &mut [f64]| out[0] = y[0];
    let mut ev1 = EventSet::new(vec![Event::new(Direction::Rising, 1e-6)], &mut g1);
    let err = integrate_events(
        &mut Clock,
        &cfg,
        0.0,
        &mut y2,
        1.0,
        &mut ev1,
        &mut cont_step(),
    );
    assert_eq!(
        err,
        Err(IntegrateError::DimensionMismatch {
            expected: 1,
            got: 2
        })
    );
}

/// `Stats` are the usual ones: an event run costs the dense run's steps.
#[test]
fn event_run_stats_match_the_dense_run() {
    let cfg = IntegratorConfig::new(Method::Rkf45, 0.1).with_tolerances(1e-8, 1e-10);
    let mut y = [0.0, 1.0];
    let (dense, _): (Stats, f64) = integrate_dense(
        &mut Harmonic { w: 1.0 },
        &cfg,
        0.0,
        &mut y,
        10.0,
        &mut cont_step(),
    )
    .expect("dense");
    let mut y = [0.0, 1.0];
    let mut g = |_t: f64, y: &[f64], out: &mut [f64]| out[0] = y[0];
    let mut ev = EventSet::new(vec![Event::new(Direction::Either, 1e-9)], &mut g);
    let run = integrate_events(
        &mut Harmonic { w: 1.0 },
        &cfg,
        0.0,
        &mut y,
        10.0,
        &mut ev,
        &mut cont_step(),
    )
    .expect("events");
    assert_eq!(run.stats, dense, "RKF45 has no lazy stages: identical work");
    assert_eq!(run.hits.len(), 3); // π, 2π, 3π
    assert_eq!(run.t, 10.0);
}

/// The one event locator over any dense-output source: a fused kernel that rebuilds the
/// cubic Hermite of each RK4 step from its own stages (`HermiteStep`) finds the same
/// crossings as `integrate_events` on the generic driver (whose RK4 interpolant is that
/// Hermite): same events, same directions, times within round-off of the step's h
/// (`t1 - t0` here against the driver's `dt`), far below `t_tol`.
#[test]
fn the_locator_runs_on_any_dense_source() {
    use mxer::integrate::{HermiteStep, Locator};
    let specs = vec![
        Event::new(Direction::Either, 1e-10),
        Event::new(Direction::Rising, 1e-10),
    ];
    let mut g = |_t: f64, y: &[f64], out: &mut [f64]| {
        out[0] = y[0] - 0.3;
        out[1] = y[1];
    };
    let cfg = fixed_cfg(Method::Rk4, 0.05);
    let mut y = [1.0, 0.0];
    let mut set = EventSet::new(specs.clone(), &mut g);
    let reference = integrate_events(
        &mut Harmonic { w: 2.0 },
        &cfg,
        0.0,
        &mut y,
        10.0,
        &mut set,
        &mut cont_step(),
    )
    .unwrap();
    // x = cos 2t: two crossings of 0.3 and one rising zero of v per period pi
    assert_eq!(reference.hits.len(), 9);

    let mut sys = Harmonic { w: 2.0 };
    let mut loc = Locator::new(specs, 1, 2).with_restart_guard(0.0);
    let mut g2 = |_t: f64, y: &[f64], out: &mut [f64]| {
        out[0] = y[0] - 0.3;
        out[1] = y[1];
    };
    let mut hits = Vec::new();
    let mut y = [1.0, 0.0];
    loc.start(0.0, &y, &mut g2);
    integrate_dense(&mut sys, &cfg, 0.0, &mut y, 10.0, &mut |st: &Step| {
        let (mut f0, mut f1) = ([0.0; 2], [0.0; 2]);
        let mut h = Harmonic { w: 2.0 };
        h.rhs(st.t_prev, st.y_prev, &mut f0);
        h.rhs(st.t, st.y, &mut f1);
        let step = HermiteStep {
            t0: st.t_prev,
            t1: st.t,
            y0: st.y_prev,
            y1: st.y,
            f0: &f0,
            f1: &f1,
        };
        assert!(loc.step(&step, &mut g2, &mut hits).unwrap().is_none());
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!(hits.len(), reference.hits.len());
    for (a, b) in hits.iter().zip(&reference.hits) {
        assert_eq!((a.event, a.direction), (b.event, b.direction));
        assert!((a.t - b.t).abs() <= 1e-12, "{} vs {}", a.t, b.t);
    }
}

/// A NaN of the event function inside a bracketed crossing is an error naming the event
/// and its bracket, not an event at the bracket's end.
#[test]
fn a_nan_event_function_inside_the_bracket_is_an_error() {
    let mut g = |t: f64, y: &[f64], out: &mut [f64]| {
        // x = cos 2t falls through 0.3 at t = acos(0.3)/2 = 0.633, inside the step
        // [0.5, 0.75]; g is NaN inside that step only, not at its ends
        out[0] = if t > 0.55 && t < 0.7 {
            f64::NAN
        } else {
            y[0] - 0.3
        };
    };
    let mut set = EventSet::new(vec![Event::new(Direction::Falling, 1e-10)], &mut g);
    let mut y = [1.0, 0.0];
    let r = integrate_events(
        &mut Harmonic { w: 2.0 },
        &fixed_cfg(Method::Rk4, 0.25),
        0.0,
        &mut y,
        2.0,
        &mut set,
        &mut cont_step(),
    );
    match r {
        Err(IntegrateError::EventNotLocated {
            event, t_lo, t_hi, ..
        }) => {
            assert_eq!(event, 0);
            assert!(t_lo == 0.5 && t_hi == 0.75, "[{t_lo}, {t_hi}]");
        }
        other => panic!("{other:?}"),
    }
}
