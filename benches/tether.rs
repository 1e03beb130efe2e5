//! Tether engine benchmarks (issue 3, "Speed"): `cargo bench --bench tether`.
//! harness = false; std::time::Instant; prints tables. Single-threaded throughout.
//!
//! 1. RMA orbit, RK4, n = 100, dt = 0.1 s: wall time, time per node-RHS, FLOP count.
//! 2. Work-precision: tip-position error after the run against wall time for every
//!    integrator, on the RMA (one orbit) and on a damped, stiffer configuration.
//! 3. Scaling: time per RK4 step for n = 25 ... 800.

#![allow(clippy::needless_range_loop)]

use std::ops::ControlFlow;
use std::time::Instant;

use mxer::integrate::{integrate, IntegratorConfig, Method, OdeSystem};
use mxer::tether::{
    initial_state, Carrier, Continuum, EndBody, FastRk4, ForceModel, ForcePoint, PointGravity,
    Staggered, Stencil, TetherModel, TetherParams, TetherScenario, TetherSystem,
};

/// Load and validate `scenarios/<name>` with the library's loader (as `mxer run` does).
fn load(name: &str) -> TetherScenario {
    let path = format!("{}/scenarios/{name}", env!("CARGO_MANIFEST_DIR"));
    match mxer::scenario::load(std::path::Path::new(&path)) {
        Ok(mxer::scenario::Scenario::Tether(s)) => *s,
        Ok(_) => panic!("{path}: not a tether scenario"),
        Err(e) => panic!("{e}"),
    }
}

fn params(s: &TetherScenario) -> TetherParams {
    TetherParams::from_scenario(s)
}

struct Out {
    wall: f64,
    tip_rel: [f64; 3],
    rhs: u64,
    steps: u64,
    ok: bool,
}

fn run(s: &TetherScenario, cfg: &IntegratorConfig) -> Out {
    let mu = match s.environment {
        mxer::tether::Environment::PointEarth { mu_m3_s2 } => mu_m3_s2,
        _ => 0.0,
    };
    let mut m = Continuum::new(&params(s), s.model.stencil, PointGravity { mu });
    let lay = initial_state(s, m.node_masses()).expect("layout");
    let mut y = m.state_from(&lay);
    let t0 = Instant::now();
    let r = integrate(&mut m, cfg, 0.0, &mut y, s.duration_s, &mut |_, _| {
        ControlFlow::Continue(())
    });
    let wall = t0.elapsed().as_secs_f64();
    let n = m.nodes();
    let w = m.node_masses();
    let mt: f64 = w.iter().sum();
    let mut cm = [0.0; 3];
    for i in 0..n {
        let p = m.pos(&y, i);
        for k in 0..3 {
            cm[k] += w[i] * p[k] / mt;
        }
    }
    let tip = m.pos(&y, n - 1);
    let (stats, ok) = match r {
        Ok((st, _)) => (st, true),
        Err(_) => (Default::default(), false),
    };
    Out {
        wall,
        tip_rel: [tip[0] - cm[0], tip[1] - cm[1], tip[2] - cm[2]],
        rhs: stats.rhs_evals,
        steps: stats.steps,
        ok,
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// FLOPs of one node of the 3-point continuum RHS with point gravity, counting a sqrt or a
/// division as one: D v (3 sub + 3 mul), tension (|chi|: 5, sqrt, div, N: 2, scale: 1,
/// P: 3), D P (6), 1/rho A (3), gravity (|r|^2: 5, sqrt, mul, div, scale: 1, 3 mul, 3 add).
const FLOPS_PER_NODE: f64 = 6.0 + 13.0 + 6.0 + 3.0 + 15.0;

/// The 3-point fast path as it was before the kernel work (issue 9 "Kernel"), kept here
/// verbatim (AoS passes, per-node gravity through `ForceModel`) so one bench run measures
/// before and after side by side and checks that the results are the same bits.
#[derive(Clone)]
struct LegacyThree {
    n: usize,
    ea: f64,
    inv_ds: f64,
    rho_a: f64,
    inv_rho_a: f64,
    masses: Vec<f64>,
    end_mass: [f64; 2],
    g: PointGravity,
    p: Vec<[f64; 3]>,
}

impl LegacyThree {
    fn new(s: &TetherScenario) -> Self {
        let p = params(s);
        let mu = match s.environment {
            mxer::tether::Environment::PointEarth { mu_m3_s2 } => mu_m3_s2,
            _ => 0.0,
        };
        let c = Continuum::new(&p, Stencil::Three, PointGravity { mu });
        let m = |b: &EndBody| match b {
            EndBody::Mass(m) => *m,
            EndBody::Fixed => 0.0,
        };
        Self {
            n: p.nodes,
            ea: p.ea,
            inv_ds: (p.nodes - 1) as f64 / p.length_m,
            rho_a: p.rho_a,
            inv_rho_a: 1.0 / p.rho_a,
            masses: c.node_masses().to_vec(),
            end_mass: [m(&p.end_0), m(&p.end_1)],
            g: PointGravity { mu },
            p: vec![[0.0; 3]; p.nodes],
        }
    }
}

impl OdeSystem for LegacyThree {
    fn dim(&self) -> usize {
        9 * self.n
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.n;
        let ea = self.ea;
        for (p, s) in self.p.iter_mut().zip(y.chunks_exact(9)) {
            let (cx, cy, cz) = (s[6], s[7], s[8]);
            let eta = (cx * cx + cy * cy + cz * cz).sqrt();
            let nn = ea * (eta - 1.0);
            let k = nn / eta;
            *p = [k * cx, k * cy, k * cz];
        }
        let h = 0.5 * self.inv_ds;
        let hr = h * self.inv_rho_a;
        let rho_a = self.rho_a;
        let gm = self.g;
        let grav = |s: &[f64]| -> [f64; 3] {
            gm.acceleration(
                &(),
                &ForcePoint {
                    t_s: t,
                    node: 0,
                    r: [s[0], s[1], s[2]],
                    v: [s[3], s[4], s[5]],
                    chi: [s[6], s[7], s[8]],
                    carrier: Carrier::material(rho_a, 1.0),
                },
            )
        };
        let p = &self.p;
        for i in 1..n - 1 {
            let w = &y[9 * (i - 1)..9 * (i + 2)];
            let d = &mut dy[9 * i..9 * i + 9];
            let (pm, pp) = (p[i - 1], p[i + 1]);
            let g = grav(&w[9..18]);
            d[0] = w[12];
            d[1] = w[13];
            d[2] = w[14];
            d[3] = (pp[0] - pm[0]) * hr + g[0];
            d[4] = (pp[1] - pm[1]) * hr + g[1];
            d[5] = (pp[2] - pm[2]) * hr + g[2];
            d[6] = (w[21] - w[3]) * h;
            d[7] = (w[22] - w[4]) * h;
            d[8] = (w[23] - w[5]) * h;
        }
        for (i, j, sign) in [(0usize, 1usize, 1.0), (n - 1, n - 2, -1.0)] {
            let (k, kj) = (9 * i, 9 * j);
            let g = grav(&y[k..k + 9]);
            let mt = self.masses[i];
            let share = (mt - self.end_mass[usize::from(i != 0)]) * self.inv_rho_a;
            let inv = self.inv_ds * sign;
            for c in 0..3 {
                dy[k + c] = y[k + 3 + c];
                dy[k + 6 + c] = (y[kj + 3 + c] - y[k + 3 + c]) * inv;
                let dp = (p[j][c] - p[i][c]) * inv;
                dy[k + 3 + c] = (share * dp + sign * p[i][c]) / mt + g[c];
            }
        }
    }
}

/// dy = 0: what the RK4 driver itself costs per step (stage updates, copies, the finite
/// check), to separate the kernel from the integrator.
struct ZeroRhs(usize);
impl OdeSystem for ZeroRhs {
    fn dim(&self) -> usize {
        self.0
    }
    fn rhs(&mut self, _t: f64, _y: &[f64], dy: &mut [f64]) {
        dy.fill(0.0);
    }
}

/// CPU time of this thread (unused by the tables: 10 ms ticks are too coarse for the
/// short trials; kept for ad-hoc runs), s (user + system, from /proc/thread-self/stat, 10 ms ticks):
/// on a shared machine the wall clock also counts the time other users' jobs hold the
/// core, the CPU time does not. `None` off Linux.
#[allow(dead_code)]
fn thread_cpu_s() -> Option<f64> {
    let st = std::fs::read_to_string("/proc/thread-self/stat").ok()?;
    let rest = &st[st.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split(' ').collect();
    // fields 14 and 15 of stat(5), counted from the state field (3) here
    let ut: f64 = f.get(11)?.parse().ok()?;
    let stt: f64 = f.get(12)?.parse().ok()?;
    Some((ut + stt) / 100.0)
}

/// Time of an RK4 run of `sys` from `y0` to `t_end`: the minimum wall time over `k`
/// trials (on a shared machine the minimum of short trials is the run other users' jobs
/// did not interrupt). Returns (time, rhs evals, final y).
fn time_rk4(
    sys: &mut dyn OdeSystem,
    y0: &[f64],
    cfg: &IntegratorConfig,
    t_end: f64,
    k: usize,
) -> (f64, u64, Vec<f64>) {
    let mut best = (f64::INFINITY, 0, Vec::new());
    for _ in 0..k {
        let mut y = y0.to_vec();
        let t0 = Instant::now();
        let r = integrate(sys, cfg, 0.0, &mut y, t_end, &mut |_, _| {
            ControlFlow::Continue(())
        });
        let wall = t0.elapsed().as_secs_f64();
        let rhs = r.map(|(st, _)| st.rhs_evals).unwrap_or(0);
        if wall < best.0 {
            best = (wall, rhs, y);
        }
    }
    best
}

/// A fused RK4 driver, for comparison only (the shipped one is `mxer::integrate`, not
/// this crate's tether code): the same arithmetic in the same order per element (stage
/// states y + (h a_i) k_i, then y + (h b_1) k_1 + ... + (h b_4) k_4 left to right, so the
/// same bits), but each stage state built in one pass instead of copy-then-add, the final
/// combination in one pass over the five arrays with the finite check folded in, and the
/// result swapped in rather than copied. Shows how much of the per-node-RHS time is the
/// driver's memory traffic (7 vectors of 9n doubles: 50 kB at n = 100, past L1).
fn lean_rk4(sys: &mut dyn OdeSystem, y: &mut Vec<f64>, dt: f64, t_end: f64) -> u64 {
    let n = y.len();
    let mut k = vec![vec![0.0; n]; 4];
    let mut yt = vec![0.0; n];
    let mut yn = vec![0.0; n];
    let steps = (t_end / dt).round() as u64;
    let mut t = 0.0;
    for s in 0..steps {
        let t1 = if s + 1 == steps {
            t_end
        } else {
            (s + 1) as f64 * dt
        };
        let h = t1 - t;
        sys.rhs(t, y, &mut k[0]);
        for (st, a, c) in [(1usize, 0.5, 0.5), (2, 0.5, 0.5), (3, 1.0, 1.0)] {
            let ha = h * a;
            let prev = &k[st - 1];
            for ((o, yi), ki) in yt.iter_mut().zip(y.iter()).zip(prev) {
                *o = yi + ha * ki;
            }
            let (done, rest) = k.split_at_mut(st);
            let _ = done;
            sys.rhs(t + c * h, &yt, &mut rest[0]);
        }
        let (b1, b2, b3, b4) = (
            h * (1.0 / 6.0),
            h * (1.0 / 3.0),
            h * (1.0 / 3.0),
            h * (1.0 / 6.0),
        );
        let mut bad = 0.0;
        let (k1, k2, k3, k4) = (&k[0][..n], &k[1][..n], &k[2][..n], &k[3][..n]);
        let (yy, yo) = (&y[..n], &mut yn[..n]);
        for i in 0..n {
            let v = yy[i] + b1 * k1[i] + b2 * k2[i] + b3 * k3[i] + b4 * k4[i];
            bad += v * 0.0; // NaN for an infinite or NaN entry
            yo[i] = v;
        }
        if bad.is_nan() {
            break;
        }
        std::mem::swap(y, &mut yn);
        t = t1;
    }
    4 * steps
}

/// Kernel alone: ns per node of one `rhs` call on a fixed state, minimum over 15 trials
/// of 2,000 calls each (short trials, so the minimum escapes other users' jobs on a shared
/// machine).
fn rhs_ns_per_node(sys: &mut dyn OdeSystem, y: &[f64], nodes: usize) -> f64 {
    let mut dy = vec![0.0; y.len()];
    let mut best = f64::INFINITY;
    for _ in 0..15 {
        let t0 = Instant::now();
        for k in 0..2000 {
            sys.rhs(k as f64 * 1e-3, y, &mut dy);
        }
        let w = t0.elapsed().as_secs_f64();
        std::hint::black_box(&dy);
        best = best.min(w / (2000.0 * nodes as f64) * 1e9);
    }
    best
}

/// Load average (1, 5, 15 min) from /proc/loadavg, for the record beside the figures.
fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "n/a".into())
}

/// CPU time this thread has run, s, from /proc/thread-self/schedstat (nanoseconds; its
/// second field is the time spent waiting for a core, which the wall clock also counts
/// on a loaded machine). `None` off Linux.
fn thread_run_s() -> Option<f64> {
    let st = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = st.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Minimum wall and minimum CPU time of `k` calls of `f`.
fn min_times(k: usize, mut f: impl FnMut() -> u64) -> (f64, f64, u64) {
    let (mut w, mut c, mut r) = (f64::INFINITY, f64::INFINITY, 0);
    for _ in 0..k {
        let c0 = thread_run_s();
        let t0 = Instant::now();
        r = f();
        w = w.min(t0.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (c0, thread_run_s()) {
            c = c.min(b - a);
        }
    }
    (w, c, r)
}

/// Generic RK4 (`integrate` on the model) against the fused path (`FastRk4`) on the RMA
/// configuration, for the staggered scheme and the report's 3-point scheme (rma.ron as
/// shipped), side by side in one run: minimum over 15 trials of a tenth of the orbit each,
/// thread CPU time and wall time, scaled to the orbit's RHS count; then one full orbit of
/// each for the bit comparison.
fn fast_table(rma: &TetherScenario) {
    let n = rma.model.nodes;
    let mu = match rma.environment {
        mxer::tether::Environment::PointEarth { mu_m3_s2 } => mu_m3_s2,
        _ => 0.0,
    };
    let g = PointGravity { mu };
    let cfg = rma.integrator.clone();
    let part = rma.duration_s / 10.0;
    let load0 = loadavg();
    let mut rows = Vec::new();
    let mut bits = Vec::new();
    let mut r_orbit = 0;
    for scheme in ["staggered", "3-point"] {
        let mut s = rma.clone();
        if scheme == "staggered" {
            s.model.formulation = TetherModel::ContinuumStaggered;
        }
        let p = params(&s);
        let (mut sys, mut fast, y0): (Box<dyn OdeSystem>, FastRk4, Vec<f64>) =
            if scheme == "staggered" {
                let m = Staggered::new(&p, g);
                let lay = initial_state(&s, m.node_masses()).expect("layout");
                let y0 = m.state_from(&lay);
                let f = FastRk4::new(&m).expect("qualifies");
                (Box::new(m), f, y0)
            } else {
                let m = Continuum::new(&p, Stencil::Three, g);
                let lay = initial_state(&s, m.node_masses()).expect("layout");
                let y0 = m.state_from(&lay);
                let f = FastRk4::new_three(&m).expect("qualifies");
                (Box::new(m), f, y0)
            };
        let generic = min_times(15, || {
            let mut y = y0.clone();
            let r = integrate(sys.as_mut(), &cfg, 0.0, &mut y, part, &mut |_, _| {
                ControlFlow::Continue(())
            });
            std::hint::black_box(&y);
            r.map(|(st, _)| st.rhs_evals).unwrap_or(0)
        });
        let mut fused = (0.0, 0.0, 0);
        for isa in mxer::simd::available() {
            let mut f = fast.clone().with_isa(isa).expect("available");
            let t = min_times(15, || {
                let mut y = y0.clone();
                let r = f.propagate(&mut y, cfg.dt_s, part);
                std::hint::black_box(&y);
                r.map(|(st, _)| st.rhs_evals).unwrap_or(0)
            });
            if isa == mxer::simd::detected() {
                fused = t;
            } else {
                rows.push((format!("{scheme}: fused fast path (FastRk4) on {isa}"), t));
            }
        }
        if scheme == "staggered" {
            rows.push(lanes_row::<4>(&fast, &y0, &cfg, part));
            rows.push(lanes_row::<8>(&fast, &y0, &cfg, part));
        }
        let (_, ro, yg) = time_rk4(sys.as_mut(), &y0, &cfg, s.duration_s, 1);
        r_orbit = ro;
        let mut yf = y0.clone();
        fast.propagate(&mut yf, cfg.dt_s, s.duration_s)
            .expect("fast");
        let dmax = yg
            .iter()
            .zip(&yf)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        rows.push((format!("{scheme}: generic RK4 (integrate + rhs)"), generic));
        rows.push((
            format!(
                "{scheme}: fused fast path (FastRk4) on {} (dispatched)",
                fast.isa()
            ),
            fused,
        ));
        bits.push((scheme, generic, fused, yg == yf, dmax));
    }
    let load1 = loadavg();
    let per = |w: f64, r: u64| w / (r as f64 * n as f64) * 1e9;
    let orbit = |w: f64, r: u64| per(w, r) * 1e-9 * (r_orbit as f64 * n as f64);
    println!(
        "\n## RMA (n = {n}, RK4, dt = {} s, {r_orbit} RHS per orbit): generic vs fused fast path",
        cfg.dt_s
    );
    println!("load average (1, 5, 15 min) before {load0}, after {load1}; 2 cores shared");
    println!("| path | orbit s (CPU) | ns/node-RHS (CPU) | orbit s (wall) | ns/node-RHS (wall) | orbit <= 0.1 s (CPU) | <= 2 ns (CPU) |");
    println!("|---|---|---|---|---|---|---|");
    for (name, (w, c, r)) in &rows {
        let (w, c, r) = (*w, *c, *r);
        println!(
            "| {name} | {:.3} | {:.2} | {:.3} | {:.2} | {} | {} |",
            orbit(c, r),
            per(c, r),
            orbit(w, r),
            per(w, r),
            if orbit(c, r) <= 0.1 { "met" } else { "not met" },
            if per(c, r) <= 2.0 { "met" } else { "not met" }
        );
    }
    for (scheme, generic, fused, same, dmax) in bits {
        println!(
            "{scheme}: ratio generic / fast {:.2}x (CPU), {:.2}x (wall); after one orbit: {} (max |dy| = {dmax:e})",
            per(generic.1, generic.2) / per(fused.1, fused.2),
            per(generic.0, generic.2) / per(fused.0, fused.2),
            if same { "the same bits" } else { "DIFFERENT" },
        );
    }
}

/// Ensemble lanes (issue 17 item 2): W copies of the staggered RMA tether in lockstep on
/// `LanesRk4::<W>`, timed like the fused rows; the times are per sample (divided by W).
fn lanes_row<const W: usize>(
    fast: &FastRk4,
    y0: &[f64],
    cfg: &IntegratorConfig,
    part: f64,
) -> (String, (f64, f64, u64)) {
    let solo = vec![fast.clone(); W];
    let mut lanes = mxer::tether::LanesRk4::<W>::new(&solo).expect("one ensemble");
    let (w, c, r) = min_times(15, || {
        let mut ys = vec![y0.to_vec(); W];
        let mut refs: Vec<&mut [f64]> = ys.iter_mut().map(|y| y.as_mut_slice()).collect();
        let res = lanes.integrate(cfg, &mut refs, part, &mut || ControlFlow::Continue(()));
        std::hint::black_box(&ys);
        res[0].as_ref().map(|(st, _)| st.rhs_evals).unwrap_or(0)
    });
    (
        format!(
            "staggered: ensemble lanes (LanesRk4, W = {W}) on {}, per sample",
            lanes.isa()
        ),
        (w / W as f64, c / W as f64, r),
    )
}

/// The throughput of this core for the fused kernel's costly operations, on the
/// dispatched instruction set (`mxer::simd::run_on`, as the kernel): ns per element of a
/// square root, a division, and a multiply-add pair, each the minimum over 1 ms trials of
/// a loop over 100-element arrays (the kernel's n).
struct Throughput<'a> {
    op: u8,
    a: &'a [f64],
    o: &'a mut [f64],
    reps: usize,
}

impl mxer::simd::Kernel for Throughput<'_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        let n = self.a.len().min(self.o.len());
        let (a, o) = (&self.a[..n], &mut self.o[..n]);
        for _ in 0..self.reps {
            let a = std::hint::black_box(a);
            match self.op {
                0 => (0..n).for_each(|i| o[i] = a[i].sqrt()),
                1 => (0..n).for_each(|i| o[i] = 1.0 / a[i]),
                2 => (0..n).for_each(|i| o[i] = a[i] * 0.999_999 + a[i]),
                _ => (0..n).for_each(|i| {
                    let x = a[i];
                    o[i] = (((x * 0.9 + 0.1) * 0.8 + 0.2) * 0.7 + 0.3) * 0.6 + 0.4
                }),
            }
            std::hint::black_box(&mut *o);
        }
    }
}

fn op_ns(op: u8) -> f64 {
    let a: Vec<f64> = (0..100).map(|i| 1.0 + i as f64 * 1e-3).collect();
    let mut o = vec![1.0; 100];
    let reps = 20_000;
    // wall time: the minimum of 1 ms trials is one no other job interrupted (schedstat's
    // CPU time only advances at scheduler ticks, too coarse here)
    let (c, _, _) = min_times(31, || {
        let k = Throughput {
            op,
            a: &a,
            o: &mut o,
            reps,
        };
        mxer::simd::run_on(mxer::simd::detected(), k).expect("detected");
        0
    });
    c / (reps as f64 * 100.0) * 1e9
}

/// The issue-17 row for the RMA orbit: the fused path on the dispatched ISA, one orbit on
/// 1 thread and two orbits at once on 2 threads (wall per orbit), ns per node-RHS, against
/// the goal and the hardware bound of this formulation.
fn issue_row(rma: &TetherScenario) {
    let mut s = rma.clone();
    s.case = None;
    let n = s.model.nodes as f64;
    let one_orbit = |s: &TetherScenario| -> (f64, f64, u64) {
        let c0 = thread_run_s();
        let t0 = Instant::now();
        let r = mxer::tether::run(s, &mxer::monitor::NoMonitor, &mut |_| {}).expect("rma");
        let wall = t0.elapsed().as_secs_f64();
        let cpu = thread_run_s().zip(c0).map_or(f64::NAN, |(b, a)| b - a);
        assert_eq!(r.stats.path, mxer::integrate::KernelPath::Fused);
        (wall, cpu, r.stats.rhs_evals)
    };
    let (w1, c1, rhs) = one_orbit(&s);
    let t0 = Instant::now();
    std::thread::scope(|sc| {
        let a = sc.spawn(|| one_orbit(&s));
        let b = sc.spawn(|| one_orbit(&s));
        let _ = (a.join(), b.join());
    });
    let w2 = t0.elapsed().as_secs_f64() / 2.0;
    let per = |t: f64| t / (rhs as f64 * n) * 1e9;
    let (sq, dv, st, fl) = (op_ns(0), op_ns(1), op_ns(2), op_ns(3) / 8.0);
    // Per node-RHS of the staggered kernel with point gravity (bit-identical formulation):
    // 2 square roots and 2 divisions (tension N/eta, gravity 1/(r^2 |r|)); about 35 adds
    // and multiplies in the kernel and 36 in the RK4 stage updates and combination; 18
    // stores (kernel: 6 derivatives, 3 segment forces; 9 stage-state or result entries).
    let (flops, stores) = (71.0, 18.0);
    let terms = [2.0 * sq + 2.0 * dv, flops * fl, stores * st];
    let serial: f64 = terms.iter().sum();
    let overlap = terms.iter().cloned().fold(0.0, f64::max);
    println!(
        "\n## Issue 17 row: RMA orbit, n = {}, RK4 dt = {} s, whole `run` (fused path on {})",
        s.model.nodes,
        s.integrator.dt_s,
        mxer::simd::detected()
    );
    println!("load average (1, 5, 15 min) {}; 2 cores shared", loadavg());
    println!("| work | ISA | 1 thread: s (CPU / wall) | 2 threads: s per orbit (wall) | ns/node-RHS (CPU) | goal | met |");
    println!("|---|---|---|---|---|---|---|");
    println!(
        "| RMA orbit | {} | {c1:.3} / {w1:.3} | {w2:.3} | {:.2} | <= 0.09 s, <= 2 ns | {} |",
        mxer::simd::detected(),
        per(c1),
        if c1 <= 0.09 && per(c1) <= 2.0 {
            "met"
        } else {
            "not met"
        }
    );
    let orbit = |ns: f64| ns * 1e-9 * rhs as f64 * n;
    println!(
        "hardware bound (this core, {}, min wall of 1 ms trials): sqrt {sq:.3} ns, div {dv:.3} ns, \
         add/mul {fl:.3} ns, store {st:.3} ns per element; per node-RHS 2 sqrt + 2 div = {:.2} ns, \
         {flops:.0} FLOP = {:.2} ns, {stores:.0} stores = {:.2} ns: bound {overlap:.2} ns if they overlap \
         ({:.3} s per orbit), {serial:.2} ns if not ({:.3} s); measured {:.1}x / {:.1}x of that",
        mxer::simd::detected(),
        terms[0],
        terms[1],
        terms[2],
        orbit(overlap),
        orbit(serial),
        per(c1) / overlap,
        per(c1) / serial
    );
}

fn kernel_table(rma: &TetherScenario) {
    let n = rma.model.nodes;
    let cfg = &rma.integrator;
    let mu = match rma.environment {
        mxer::tether::Environment::PointEarth { mu_m3_s2 } => mu_m3_s2,
        _ => 0.0,
    };
    let g = PointGravity { mu };
    let p = params(rma);
    let mut cont = Continuum::new(&p, Stencil::Three, g);
    let lay = initial_state(rma, cont.node_masses()).expect("layout");
    let y0 = cont.state_from(&lay);
    let mut stag = Staggered::new(&p, g);
    let lay_s = initial_state(rma, stag.node_masses()).expect("layout");
    let y0s = stag.state_from(&lay_s);
    let mut legacy = LegacyThree::new(rma);
    let mut zero = ZeroRhs(9 * n);
    // Timed on a tenth of the orbit, minimum of 15 trials, scaled to the orbit's
    // 447,052 RHS evaluations; the full orbit is run once more for the bit comparison.
    let part = rma.duration_s / 10.0;
    let (wz, rz, _) = time_rk4(&mut zero, &y0, cfg, part, 15);
    let (wl, rl, _) = time_rk4(&mut legacy, &y0, cfg, part, 15);
    let (wc, rc, _) = time_rk4(&mut cont, &y0, cfg, part, 15);
    let _ = rc;
    let (ws, rs, _) = time_rk4(&mut stag, &y0s, cfg, part, 15);
    let (_, r_orbit, yl) = time_rk4(&mut legacy, &y0, cfg, rma.duration_s, 1);
    let (_, _, yc) = time_rk4(&mut cont, &y0, cfg, rma.duration_s, 1);
    let per = |w: f64, r: u64| w / (r as f64 * n as f64) * 1e9;
    let kern = |w: f64, r: u64| per(w, r) - per(wz, rz);
    let orbit = |w: f64, r: u64| per(w, r) * 1e-9 * (r_orbit as f64 * n as f64);
    println!("| kernel | one orbit, s | ns per node-RHS | of which kernel | orbit <= 0.1 s |");
    println!("|---|---|---|---|---|");
    for (name, w, r) in [
        ("RK4 driver alone (dy = 0)", wz, rz),
        ("3-point, before (AoS, per-node gravity)", wl, rl),
        ("3-point, now (Continuum fast path)", wc, rc),
        ("staggered (ContinuumStaggered)", ws, rs),
    ] {
        println!(
            "| {name} | {:.3} | {:.2} | {:.2} | {} |",
            orbit(w, r),
            per(w, r),
            if name.starts_with("RK4 driver") {
                0.0
            } else {
                kern(w, r)
            },
            if orbit(w, r) <= 0.1 { "met" } else { "not met" }
        );
    }
    println!(
        "kernel alone (rhs on a fixed state, min of 15 x 2000 calls): 3-point before {:.2} ns/node, now {:.2} ns/node, staggered {:.2} ns/node",
        rhs_ns_per_node(&mut legacy, &y0, n),
        rhs_ns_per_node(&mut cont, &y0, n),
        rhs_ns_per_node(&mut stag, &y0s, n)
    );
    // the fused driver prototype on the 3-point kernel: same bits as the shipped driver?
    let mut best = f64::INFINITY;
    let mut rl_ = 0;
    for _ in 0..15 {
        let mut y = y0.clone();
        let t0 = Instant::now();
        rl_ = lean_rk4(&mut cont, &mut y, cfg.dt_s, part);
        best = best.min(t0.elapsed().as_secs_f64());
    }
    let mut y = y0.clone();
    lean_rk4(&mut cont, &mut y, cfg.dt_s, rma.duration_s);
    let mut zl = f64::INFINITY;
    for _ in 0..15 {
        let mut y = y0.clone();
        let t0 = Instant::now();
        lean_rk4(&mut zero, &mut y, cfg.dt_s, part);
        zl = zl.min(t0.elapsed().as_secs_f64());
    }
    println!(
        "fused RK4 driver (prototype, benches only): driver alone {:.2} ns per node-RHS; with the 3-point kernel one orbit {:.3} s, {:.2} ns per node-RHS; {} as the shipped driver",
        per(zl, rl_),
        orbit(best, rl_),
        per(best, rl_),
        if y == yc { "the same bits" } else { "NOT the same bits" }
    );
    let same = yl == yc;
    let dmax = yl
        .iter()
        .zip(&yc)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!(
        "3-point before vs now after one orbit: {} (max |dy| = {dmax:e})",
        if same { "the same bits" } else { "DIFFERENT" }
    );
    println!("FLOP per node-RHS (3-point with gravity): {FLOPS_PER_NODE:.0}");
}

fn main() {
    let rma = load("rma.ron");
    println!(
        "# 1. RMA orbit, RK4, n = {}, dt = {} s, {} s, one core (build: {})",
        rma.model.nodes,
        rma.integrator.dt_s,
        rma.duration_s,
        if cfg!(target_feature = "avx512f") {
            "AVX-512"
        } else if cfg!(target_feature = "avx2") {
            "AVX2 (x86-64-v3)"
        } else {
            "portable x86-64 (SSE2)"
        }
    );
    issue_row(&rma);
    fast_table(&rma);
    if std::env::var_os("MXER_BENCH_FAST_ONLY").is_some() {
        return;
    }
    kernel_table(&rma);
    if std::env::var_os("MXER_BENCH_KERNEL_ONLY").is_some() {
        return;
    }

    println!("\n# 2. Work-precision (tip position in the CM frame after the run)");
    for (label, mut s) in [
        ("RMA, one orbit, n = 100", rma.clone()),
        ("damped stiff: RMA n = 200, c = 0.05 s, 2000 s", {
            let mut s = rma.clone();
            s.model.nodes = 200;
            s.tether.strain_rate_damping_s = 0.05;
            s.duration_s = 2000.0;
            s
        }),
        // Overdamped fine grid: strain-rate damping c = 1 s on n = 400 puts the top axial
        // modes at decay rates ~ c (2 c_wave/ds)^2 ~ 9e3 1/s, so every explicit method is
        // held to dt ~ 3e-4 s by stability alone, while the motion worth resolving (spin,
        // orbit, the slow breathing) is smooth: the regime an implicit method is for.
        ("overdamped stiff: RMA n = 400, c = 1 s, 50 s", {
            let mut s = rma.clone();
            s.model.nodes = 400;
            s.tether.strain_rate_damping_s = 1.0;
            s.duration_s = 50.0;
            s
        }),
    ] {
        let overdamped = label.starts_with("overdamped");
        let n = s.model.nodes;
        let ds = s.tether.length_m / (n - 1) as f64;
        let c =
            (s.tether.youngs_modulus_pa * s.tether.area_m2 / s.tether.mass_per_length_kg_m).sqrt();
        // Stable and well converged: a quarter cell transit, or (overdamped) well inside
        // RK4's real-axis limit 2.785 / (c_damp (2 c/ds)^2).
        let dt_ref = if overdamped {
            0.2 * 2.785 / (s.tether.strain_rate_damping_s * (2.0 * c / ds).powi(2))
        } else {
            0.25 * ds / c
        };
        s.integrator = IntegratorConfig::new(Method::Rk4, dt_ref);
        let reference = run(&s, &s.integrator);
        println!(
            "\n## {label} (reference: RK4 dt = {dt_ref:.4} s, {:.2} s wall)",
            reference.wall
        );
        println!("| method | dt / tol | wall s | rhs evals | steps | tip error m |");
        println!("|---|---|---|---|---|---|");
        let fixed: Vec<(Method, Vec<f64>)> = if overdamped {
            // RK4 at 0.8x and 0.4x its stability limit (larger steps blow up).
            vec![(Method::Rk4, vec![4.0 * dt_ref, 2.0 * dt_ref])]
        } else {
            let k = if n == 200 { 0.5 } else { 1.0 };
            vec![
                (Method::Rk4, vec![0.2 * k, 0.1 * k, 0.05 * k]),
                (Method::Rk6, vec![0.05 * k, 0.025 * k, 0.0125 * k]),
                (Method::Abm4, vec![0.05 * k, 0.025 * k, 0.0125 * k]),
            ]
        };
        for (m, dts) in fixed {
            for dt in dts {
                let cfg = IntegratorConfig::new(m, dt);
                let x = run(&s, &cfg);
                println!(
                    "| {m:?} | {:.4} | {:.3} | {} | {} | {} |",
                    cfg.dt_s,
                    x.wall,
                    x.rhs,
                    x.steps,
                    if x.ok {
                        format!("{:.3e}", dist(x.tip_rel, reference.tip_rel))
                    } else {
                        "failed".into()
                    }
                );
            }
        }
        let adaptive: &[Method] = if overdamped {
            &[Method::Rkf45, Method::Bdf]
        } else {
            &[Method::Rkf45, Method::Rk78, Method::Bdf]
        };
        for &m in adaptive {
            for tol in [1e-6, 1e-8, 1e-10] {
                let cfg = IntegratorConfig::new(m, 0.01).with_tolerances(tol, tol);
                let x = run(&s, &cfg);
                println!(
                    "| {m:?} | {tol:.0e} | {:.3} | {} | {} | {} |",
                    x.wall,
                    x.rhs,
                    x.steps,
                    if x.ok {
                        format!("{:.3e}", dist(x.tip_rel, reference.tip_rel))
                    } else {
                        "failed".into()
                    }
                );
            }
        }
    }

    println!("\n# 3. Scaling, RK4 dt = 0.02 s, 1000 steps");
    println!("| n | s per step | ns per node-RHS |");
    println!("|---|---|---|");
    for n in [25usize, 50, 100, 200, 400, 800] {
        let mut s = rma.clone();
        s.model.nodes = n;
        s.duration_s = 20.0;
        let cfg = IntegratorConfig::new(Method::Rk4, 0.02);
        let x = run(&s, &cfg);
        println!(
            "| {n} | {:.3e} | {:.2} |",
            x.wall / x.steps as f64,
            x.wall / (x.rhs as f64 * n as f64) * 1e9
        );
    }
    let _ = OdeSystem::dim(&Continuum::new(
        &params(&rma),
        rma.model.stencil,
        PointGravity { mu: 1.0 },
    ));
}
