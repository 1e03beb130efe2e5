//! Ensemble lanes (issue 17 item 2): the fused RK4 of [`FastRk4`] on W samples in
//! lockstep, one sample per SIMD lane.
//!
//! - Layout: samples innermost. Each block of the single-sample layout (`rx | ry | rz | vx
//!   | vy | vz | cx | cy | cz`, n each) holds n W entries, node i of lane l at i W + l; the
//!   per-sample constants (1/ds, EA, the node masses' inverses) are stored per entry too.
//!   So the kernel is the solo kernel's loops over n W entries with the neighbour W
//!   entries away instead of 1: plain loops over contiguous slices that LLVM vectorises
//!   as it does the solo ones (a first version with `[f64; W]` entries and inner lane
//!   loops was left scalar by LLVM, 2.6 times slower per sample than the solo path). n, dt, the step grid, the force (point gravity or none) and which ends are
//!   fixed are shared by the lanes; lengths, masses, modulus, area, mass per length and the
//!   start states are each lane's own.
//! - Same bits as the solo fused run of each lane, whatever W: every lane performs exactly
//!   the operations of [`FastRk4`]'s step (the staggered kernel's two passes, the stage
//!   updates `y + (h a_i) k`, the left-to-right combination, point gravity as
//!   [`point_gravity`](super::point_gravity)) in the same order on the same operands; the loops over lanes have
//!   no cross-lane operation, so vectorising them across lanes (AVX2: one register per 4
//!   lanes) changes nothing (IEEE add, sub, mul, div and sqrt are correctly rounded packed
//!   or scalar; no FMA, see [`crate::simd`]). `tests/tether_lanes.rs` checks it at W = 1,
//!   2, 4, 8 and with a remainder (max |Δ| = 0).
//! - A lane whose step turns non-finite stops there with its last good state and the
//!   solo run's error; the other lanes go on (no lane reads another).
//! - A group smaller than W fills the missing lanes with copies of its first sample;
//!   their results are dropped.

use std::ops::ControlFlow;

use super::{axpy, combine4, load, store, FastParams, FastRk4, C, R, RK4_A, RK4_B, V};
use crate::integrate::{
    check_inputs, fixed_step_count, fixed_step_time, IntegrateError, IntegratorConfig, KernelPath,
    Stats,
};
use crate::simd::{self, Isa};

/// Why samples cannot share an ensemble: the shared part of their models differs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LanesError {
    /// No samples given, or more than W.
    #[error("an ensemble takes 1 to {w} samples, {got} given")]
    Count { w: usize, got: usize },
    /// A sample's node count, force, fixed ends or scheme differ from the first sample's.
    #[error("sample {lane} differs from sample 0 in {what} (an ensemble shares them)")]
    Shared { lane: usize, what: &'static str },
}

/// The fused RK4 on W lanes (see the module docs).
#[derive(Clone, Debug)]
pub struct LanesRk4<const W: usize> {
    n: usize,
    /// Samples in use (the rest of the W lanes copy lane 0).
    used: usize,
    mu: Option<f64>,
    fixed: [bool; 2],
    /// Per segment and lane: 1/ds and EA ((n - 1) W each).
    inv_ds: Vec<f64>,
    ea: Vec<f64>,
    /// Per node and lane (n W).
    inv_m: Vec<f64>,
    y: Vec<f64>,
    st: [Vec<f64>; 3],
    kd: [Vec<f64>; 4],
    pf: Vec<f64>,
    isa: Isa,
}

impl<const W: usize> LanesRk4<W> {
    /// An ensemble of the solo integrators `solo` (1 to W of them, staggered scheme, one n,
    /// force and set of fixed ends), on the instruction set of the first.
    pub fn new(solo: &[FastRk4]) -> Result<Self, LanesError> {
        if solo.is_empty() || solo.len() > W {
            return Err(LanesError::Count {
                w: W,
                got: solo.len(),
            });
        }
        let p0 = &solo[0].p;
        for (lane, s) in solo.iter().enumerate() {
            let p = &s.p;
            let what = if p.n != p0.n {
                Some("the node count")
            } else if p.mu.map(f64::to_bits) != p0.mu.map(f64::to_bits) {
                Some("the force")
            } else if p.fixed != p0.fixed {
                Some("which ends are fixed")
            } else if p.three.is_some() {
                Some("the scheme (only the staggered one has lanes)")
            } else {
                None
            };
            if let Some(what) = what {
                return Err(LanesError::Shared { lane, what });
            }
        }
        let n = p0.n;
        let ps: Vec<&FastParams> = (0..W)
            .map(|l| &solo[if l < solo.len() { l } else { 0 }].p)
            .collect();
        let per = |count: usize, f: &dyn Fn(&FastParams, usize) -> f64| -> Vec<f64> {
            (0..count * W).map(|k| f(ps[k % W], k / W)).collect()
        };
        let nw = n * W;
        Ok(Self {
            n,
            used: solo.len(),
            mu: p0.mu,
            fixed: p0.fixed,
            inv_ds: per(n - 1, &|p, _| p.inv_ds),
            ea: per(n - 1, &|p, _| p.ea),
            inv_m: per(n, &|p, i| p.inv_m[i]),
            y: vec![0.0; 9 * nw],
            st: std::array::from_fn(|_| vec![0.0; 9 * nw]),
            kd: std::array::from_fn(|_| vec![0.0; 6 * nw]),
            pf: vec![0.0; 3 * nw],
            isa: solo[0].isa(),
        })
    }

    /// The instruction set the steps run on.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// As [`FastRk4::integrate`] from t = 0 to `t_end` for every lane in use, `ys[l]` being
    /// lane l's node-major state: each lane's result is its solo run's (the same bits, the
    /// same error on a non-finite step). `poll` is called at t = 0 and after every step, as
    /// the solo run's observer; `Break` stops every lane there.
    pub fn integrate(
        &mut self,
        cfg: &IntegratorConfig,
        ys: &mut [&mut [f64]],
        t_end: f64,
        poll: &mut dyn FnMut() -> ControlFlow<()>,
    ) -> Vec<Result<(Stats, f64), IntegrateError>> {
        let n = self.n;
        let t0 = 0.0;
        assert_eq!(ys.len(), self.used, "one state per lane in use");
        let mut out: Vec<Option<Result<(Stats, f64), IntegrateError>>> = ys
            .iter()
            .map(|y| {
                check_inputs(&super::Dim(9 * n), cfg, t0, y, t_end)
                    .err()
                    .map(Err)
            })
            .collect();
        let mut stats = Stats {
            path: KernelPath::Ensemble,
            isa: self.isa,
            ..Stats::default()
        };
        let done = |out: Vec<Option<_>>, stats: &Stats, t: f64| {
            out.into_iter()
                .map(|o: Option<Result<_, _>>| o.unwrap_or_else(|| Ok((stats.clone(), t))))
                .collect()
        };
        if poll().is_break() || t_end == t0 {
            return done(out, &stats, t0);
        }
        self.load_lanes(ys);
        let dt = cfg.dt_s;
        let nsteps = fixed_step_count(t0, t_end, dt);
        let mut t = t0;
        for k in 0..nsteps {
            let t1 = fixed_step_time(t0, t_end, dt, k + 1, nsteps);
            let h = t1 - t;
            let isa = self.isa;
            let bad = match self.mu {
                Some(mu) => LaneStep::<W, true>(self, h, mu).on(isa),
                None => LaneStep::<W, false>(self, h, 0.0).on(isa),
            };
            stats.rhs_evals += 4;
            if bad {
                for l in 0..self.used {
                    if out[l].is_none() && !self.lane_finite(l, &self.st[0]) {
                        // The solo run stops here with its last good state.
                        self.store_lane(l, &self.y, ys[l]);
                        out[l] = Some(Err(IntegrateError::NonFinite { t }));
                    }
                }
            }
            std::mem::swap(&mut self.y, &mut self.st[0]);
            t = t1;
            stats.steps += 1;
            if out.iter().all(Option::is_some) || poll().is_break() {
                break;
            }
        }
        for l in 0..self.used {
            if out[l].is_none() {
                self.store_lane(l, &self.y, ys[l]);
            }
        }
        done(out, &stats, t)
    }

    fn load_lanes(&mut self, ys: &[&mut [f64]]) {
        let n = self.n;
        let mut x = vec![0.0; 9 * n];
        for l in 0..W {
            load(n, ys[if l < self.used { l } else { 0 }], &mut x);
            for (e, v) in x.iter().enumerate() {
                self.y[e * W + l] = *v;
            }
        }
    }

    fn lane(&self, l: usize, src: &[f64]) -> Vec<f64> {
        (0..9 * self.n).map(|e| src[e * W + l]).collect()
    }

    /// Every entry of lane l of the step result `src` finite (the solo check: `x * 0` is
    /// not NaN).
    fn lane_finite(&self, l: usize, src: &[f64]) -> bool {
        self.lane(l, src).iter().all(|v| !(v * 0.0).is_nan())
    }

    fn store_lane(&self, l: usize, src: &[f64], y: &mut [f64]) {
        store(self.n, &self.lane(l, src), y);
    }

    /// One RK4 step of size h from `self.y` into `self.st[0]`; false when every entry is
    /// finite.
    #[inline(always)]
    fn step<const GRAV: bool>(&mut self, h: f64, mu: f64) -> bool {
        let ha = RK4_A.map(|a| h * a);
        let hb = RK4_B.map(|b| h * b);
        let Self {
            n,
            fixed,
            inv_ds,
            ea,
            inv_m,
            y,
            st,
            kd,
            pf,
            ..
        } = self;
        let (n, fixed) = (*n, *fixed);
        let [s2, s3, s4] = st;
        let [k1, k2, k3, k4] = kd;
        let k = Konst {
            n,
            fixed,
            inv_ds,
            ea,
            inv_m,
        };
        kernel::<W, GRAV>(&k, mu, y, k1, pf);
        next_stage::<W>(n, fixed, y, y, k1, s2, ha[0]);
        kernel::<W, GRAV>(&k, mu, s2, k2, pf);
        next_stage::<W>(n, fixed, s2, y, k2, s3, ha[1]);
        kernel::<W, GRAV>(&k, mu, s3, k3, pf);
        next_stage::<W>(n, fixed, s3, y, k3, s4, ha[2]);
        kernel::<W, GRAV>(&k, mu, s4, k4, pf);
        combine::<W>(n, fixed, y, s2, s3, s4, [k1, k2, k3, k4], hb) != 0
    }
}

/// Per-entry constants of the kernel.
struct Konst<'a> {
    n: usize,
    fixed: [bool; 2],
    inv_ds: &'a [f64],
    ea: &'a [f64],
    inv_m: &'a [f64],
}

struct LaneStep<'a, const W: usize, const GRAV: bool>(&'a mut LanesRk4<W>, f64, f64);

impl<const W: usize, const GRAV: bool> simd::Kernel for LaneStep<'_, W, GRAV> {
    type Output = bool;
    #[inline(always)]
    fn run(self) -> bool {
        self.0.step::<GRAV>(self.1, self.2)
    }
}

impl<const W: usize, const GRAV: bool> LaneStep<'_, W, GRAV> {
    #[inline(always)]
    fn on(self, isa: Isa) -> bool {
        match simd::run_on(isa, self) {
            Ok(b) => b,
            Err(_) => unreachable!("the lanes' instruction set is the solo integrator's"),
        }
    }
}

/// As the solo `next_stage`, on n W entries per block.
#[inline(always)]
fn next_stage<const W: usize>(
    n: usize,
    fixed: [bool; 2],
    x: &[f64],
    y: &[f64],
    kd: &[f64],
    out: &mut [f64],
    ha: f64,
) {
    let nw = n * W;
    axpy(
        &x[V * nw..(V + 3) * nw],
        &y[R * nw..(R + 3) * nw],
        &mut out[R * nw..(R + 3) * nw],
        ha,
    );
    axpy(
        &kd[..6 * nw],
        &y[V * nw..9 * nw],
        &mut out[V * nw..9 * nw],
        ha,
    );
    for (e, i) in [(0usize, 0usize), (1, n - 1)] {
        if fixed[e] {
            for q in 0..3 {
                for l in 0..W {
                    let j = (R + q) * nw + i * W + l;
                    out[j] = y[j] + ha * 0.0;
                }
            }
        }
    }
}

/// As the solo `combine`: the step's result into `s2`; 0 unless an entry is not finite.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn combine<const W: usize>(
    n: usize,
    fixed: [bool; 2],
    y: &[f64],
    s2: &mut [f64],
    s3: &[f64],
    s4: &[f64],
    kd: [&[f64]; 4],
    hb: [f64; 4],
) -> u64 {
    let nw = n * W;
    let vb = V * nw..(V + 3) * nw;
    let (s2r, s2vc) = s2[..9 * nw].split_at_mut(V * nw);
    let mut bad = combine4(
        [&y[vb.clone()], &s2vc[..3 * nw], &s3[vb.clone()], &s4[vb]],
        &y[R * nw..(R + 3) * nw],
        s2r,
        hb,
    );
    for (e, i) in [(0usize, 0usize), (1, n - 1)] {
        if fixed[e] {
            for q in 0..3 {
                for l in 0..W {
                    let j = (R + q) * nw + i * W + l;
                    let v = (((y[j] + hb[0] * 0.0) + hb[1] * 0.0) + hb[2] * 0.0) + hb[3] * 0.0;
                    s2r[j] = v;
                    bad |= (v * 0.0).to_bits() & super::MAG;
                }
            }
        }
    }
    bad | combine4(kd.map(|s| &s[..6 * nw]), &y[V * nw..9 * nw], s2vc, hb)
}

/// [`point_gravity`](super::point_gravity)'s operations on one entry.
#[inline(always)]
fn grav1(mu: f64, rx: f64, ry: f64, rz: f64) -> [f64; 3] {
    let r2 = rx * rx + ry * ry + rz * rz;
    let inv = 1.0 / (r2 * r2.sqrt());
    let k = -mu * inv;
    [k * rx, k * ry, k * rz]
}

/// The solo staggered `kernel` on n W entries per block (the neighbour node W entries on).
#[inline(always)]
fn kernel<const W: usize, const GRAV: bool>(
    p: &Konst<'_>,
    mu: f64,
    x: &[f64],
    kd: &mut [f64],
    pf: &mut [f64],
) {
    let n = p.n;
    let nw = n * W;
    let mw = (n - 1) * W;
    let blk = |q: usize| &x[q * nw..(q + 1) * nw];
    let (dv, dc) = kd[..6 * nw].split_at_mut(3 * nw);
    let (px, rest) = pf[..3 * mw].split_at_mut(mw);
    let (py, pz) = rest.split_at_mut(mw);
    {
        let (vx, vy, vz) = (blk(V), blk(V + 1), blk(V + 2));
        let (vx0, vx1) = (&vx[..mw], &vx[W..nw]);
        let (vy0, vy1) = (&vy[..mw], &vy[W..nw]);
        let (vz0, vz1) = (&vz[..mw], &vz[W..nw]);
        let (cx, cy, cz) = (&blk(C)[..mw], &blk(C + 1)[..mw], &blk(C + 2)[..mw]);
        let (dcx, rest) = dc.split_at_mut(nw);
        let (dcy, dcz) = rest.split_at_mut(nw);
        let (dcx, dcy, dcz) = (&mut dcx[..mw], &mut dcy[..mw], &mut dcz[..mw]);
        let (px, py, pz) = (&mut px[..mw], &mut py[..mw], &mut pz[..mw]);
        let (inv_ds, ea) = (&p.inv_ds[..mw], &p.ea[..mw]);
        for j in 0..mw {
            dcx[j] = (vx1[j] - vx0[j]) * inv_ds[j];
            dcy[j] = (vy1[j] - vy0[j]) * inv_ds[j];
            dcz[j] = (vz1[j] - vz0[j]) * inv_ds[j];
            let (c0, c1, c2) = (cx[j], cy[j], cz[j]);
            let eta = (c0 * c0 + c1 * c1 + c2 * c2).sqrt();
            let nn = ea[j] * (eta - 1.0);
            let k = nn / eta;
            px[j] = k * c0;
            py[j] = k * c1;
            pz[j] = k * c2;
        }
    }
    let grav = |rx: f64, ry: f64, rz: f64| -> [f64; 3] {
        if GRAV {
            grav1(mu, rx, ry, rz)
        } else {
            [0.0; 3]
        }
    };
    let (rx, ry, rz) = (blk(R), blk(R + 1), blk(R + 2));
    let (dvx, rest) = dv.split_at_mut(nw);
    let (dvy, dvz) = rest.split_at_mut(nw);
    {
        // interior nodes 1..n-1: entries W..(n - 1) W
        let len = mw - W;
        let (plx, phx) = (&px[..len], &px[W..mw]);
        let (ply, phy) = (&py[..len], &py[W..mw]);
        let (plz, phz) = (&pz[..len], &pz[W..mw]);
        let im = &p.inv_m[W..mw];
        let (rx, ry, rz) = (&rx[W..mw], &ry[W..mw], &rz[W..mw]);
        let (ox, oy, oz) = (&mut dvx[W..mw], &mut dvy[W..mw], &mut dvz[W..mw]);
        for i in 0..len {
            let g = grav(rx[i], ry[i], rz[i]);
            let w = im[i];
            ox[i] = (phx[i] - plx[i]) * w + g[0];
            oy[i] = (phy[i] - ply[i]) * w + g[1];
            oz[i] = (phz[i] - plz[i]) * w + g[2];
        }
    }
    let m = n - 1;
    for l in 0..W {
        for (e, i, f) in [
            (0usize, l, [px[l], py[l], pz[l]]),
            (
                1,
                m * W + l,
                [
                    -px[(m - 1) * W + l],
                    -py[(m - 1) * W + l],
                    -pz[(m - 1) * W + l],
                ],
            ),
        ] {
            let w = p.inv_m[i];
            let g = grav(rx[i], ry[i], rz[i]);
            let mut d = [f[0] * w + g[0], f[1] * w + g[1], f[2] * w + g[2]];
            if p.fixed[e] {
                d = [0.0; 3];
            }
            dvx[i] = d[0];
            dvy[i] = d[1];
            dvz[i] = d[2];
        }
    }
}
