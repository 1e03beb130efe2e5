//! Ensemble lanes (issue 17 item 2): the fused RK4 of [`FastRk4`] on W samples in
//! lockstep, one sample per SIMD lane.
//!
//! - Layout: samples innermost. Every entry of the single-sample block layout (`rx | ry |
//!   rz | vx | vy | vz | cx | cy | cz`, n each) becomes a `[f64; W]`, lane l holding sample
//!   l's value; the per-sample constants (1/ds, EA, the node masses' inverses) are `[f64;
//!   W]` too. n, dt, the step grid, the force (point gravity or none) and which ends are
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

use super::{load, store, FastParams, FastRk4, C, MAG, R, RK4_A, RK4_B, V};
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

type L<const W: usize> = [f64; W];

/// The fused RK4 on W lanes (see the module docs).
#[derive(Clone, Debug)]
pub struct LanesRk4<const W: usize> {
    n: usize,
    /// Samples in use (the rest of the W lanes copy lane 0).
    used: usize,
    mu: Option<f64>,
    fixed: [bool; 2],
    inv_ds: L<W>,
    ea: L<W>,
    /// Per node, per lane.
    inv_m: Vec<L<W>>,
    y: Vec<L<W>>,
    st: [Vec<L<W>>; 3],
    kd: [Vec<L<W>>; 4],
    pf: Vec<L<W>>,
    isa: Isa,
}

fn lanes<const W: usize>(f: impl Fn(usize) -> f64) -> L<W> {
    std::array::from_fn(f)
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
        let z = [0.0; W];
        Ok(Self {
            n,
            used: solo.len(),
            mu: p0.mu,
            fixed: p0.fixed,
            inv_ds: lanes(|l| ps[l].inv_ds),
            ea: lanes(|l| ps[l].ea),
            inv_m: (0..n).map(|i| lanes(|l| ps[l].inv_m[i])).collect(),
            y: vec![z; 9 * n],
            st: std::array::from_fn(|_| vec![z; 9 * n]),
            kd: std::array::from_fn(|_| vec![z; 6 * n]),
            pf: vec![z; 3 * n],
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
            for l in 0..self.used {
                if bad[l] != 0 && out[l].is_none() {
                    // The solo run stops here with its last good state.
                    self.store_lane(l, &self.y, ys[l]);
                    out[l] = Some(Err(IntegrateError::NonFinite { t }));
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
            for (d, s) in self.y.iter_mut().zip(&x) {
                d[l] = *s;
            }
        }
    }

    fn store_lane(&self, l: usize, src: &[L<W>], y: &mut [f64]) {
        let x: Vec<f64> = src.iter().map(|v| v[l]).collect();
        store(self.n, &x, y);
    }

    /// One RK4 step of size h from `self.y` into `self.st[0]`; per lane, 0 unless the
    /// result is not finite.
    #[inline(always)]
    fn step<const GRAV: bool>(&mut self, h: f64, mu: f64) -> [u64; W] {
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
        next_stage(n, fixed, y, y, k1, s2, ha[0]);
        kernel::<W, GRAV>(&k, mu, s2, k2, pf);
        next_stage(n, fixed, s2, y, k2, s3, ha[1]);
        kernel::<W, GRAV>(&k, mu, s3, k3, pf);
        next_stage(n, fixed, s3, y, k3, s4, ha[2]);
        kernel::<W, GRAV>(&k, mu, s4, k4, pf);
        combine(n, fixed, y, s2, s3, s4, [k1, k2, k3, k4], hb)
    }
}

/// Per-lane constants of the kernel.
struct Konst<'a, const W: usize> {
    n: usize,
    fixed: [bool; 2],
    inv_ds: &'a L<W>,
    ea: &'a L<W>,
    inv_m: &'a [L<W>],
}

struct LaneStep<'a, const W: usize, const GRAV: bool>(&'a mut LanesRk4<W>, f64, f64);

impl<const W: usize, const GRAV: bool> simd::Kernel for LaneStep<'_, W, GRAV> {
    type Output = [u64; W];
    #[inline(always)]
    fn run(self) -> [u64; W] {
        self.0.step::<GRAV>(self.1, self.2)
    }
}

impl<const W: usize, const GRAV: bool> LaneStep<'_, W, GRAV> {
    #[inline(always)]
    fn on(self, isa: Isa) -> [u64; W] {
        match simd::run_on(isa, self) {
            Ok(b) => b,
            Err(_) => unreachable!("the lanes' instruction set is the solo integrator's"),
        }
    }
}

/// `out = y + ha k`, lane by lane.
#[inline(always)]
fn axpy<const W: usize>(k: &[L<W>], y: &[L<W>], out: &mut [L<W>], ha: f64) {
    let len = k.len();
    let (y, out) = (&y[..len], &mut out[..len]);
    for i in 0..len {
        for l in 0..W {
            out[i][l] = y[i][l] + ha * k[i][l];
        }
    }
}

/// As the solo `next_stage`.
#[inline(always)]
fn next_stage<const W: usize>(
    n: usize,
    fixed: [bool; 2],
    x: &[L<W>],
    y: &[L<W>],
    kd: &[L<W>],
    out: &mut [L<W>],
    ha: f64,
) {
    axpy(
        &x[V * n..(V + 3) * n],
        &y[R * n..(R + 3) * n],
        &mut out[R * n..(R + 3) * n],
        ha,
    );
    axpy(&kd[..6 * n], &y[V * n..9 * n], &mut out[V * n..9 * n], ha);
    for (e, i) in [(0usize, 0usize), (1, n - 1)] {
        if fixed[e] {
            for q in 0..3 {
                let j = (R + q) * n + i;
                for l in 0..W {
                    out[j][l] = y[j][l] + ha * 0.0;
                }
            }
        }
    }
}

/// As the solo `combine4`, lane by lane, with a finite flag per lane.
#[inline(always)]
fn combine4<const W: usize>(
    k: [&[L<W>]; 4],
    y: &[L<W>],
    acc: &mut [L<W>],
    hb: [f64; 4],
    bad: &mut [u64; W],
) {
    let len = acc.len();
    let (k1, k2, k3, k4) = (&k[0][..len], &k[1][..len], &k[2][..len], &k[3][..len]);
    let y = &y[..len];
    for i in 0..len {
        for l in 0..W {
            let v = (((y[i][l] + hb[0] * k1[i][l]) + hb[1] * k2[i][l]) + hb[2] * k3[i][l])
                + hb[3] * k4[i][l];
            acc[i][l] = v;
            bad[l] |= (v * 0.0).to_bits() & MAG;
        }
    }
}

/// As the solo `combine`: the step's result into `s2`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn combine<const W: usize>(
    n: usize,
    fixed: [bool; 2],
    y: &[L<W>],
    s2: &mut [L<W>],
    s3: &[L<W>],
    s4: &[L<W>],
    kd: [&[L<W>]; 4],
    hb: [f64; 4],
) -> [u64; W] {
    let mut bad = [0u64; W];
    let vb = V * n..(V + 3) * n;
    let (s2r, s2vc) = s2[..9 * n].split_at_mut(V * n);
    combine4(
        [&y[vb.clone()], &s2vc[..3 * n], &s3[vb.clone()], &s4[vb]],
        &y[R * n..(R + 3) * n],
        s2r,
        hb,
        &mut bad,
    );
    for (e, i) in [(0usize, 0usize), (1, n - 1)] {
        if fixed[e] {
            for q in 0..3 {
                let j = (R + q) * n + i;
                for l in 0..W {
                    let v = (((y[j][l] + hb[0] * 0.0) + hb[1] * 0.0) + hb[2] * 0.0) + hb[3] * 0.0;
                    s2r[j][l] = v;
                    bad[l] |= (v * 0.0).to_bits() & MAG;
                }
            }
        }
    }
    combine4(
        kd.map(|s| &s[..6 * n]),
        &y[V * n..9 * n],
        s2vc,
        hb,
        &mut bad,
    );
    bad
}

/// [`point_gravity`](super::point_gravity)'s operations on one lane.
#[inline(always)]
fn grav1(mu: f64, rx: f64, ry: f64, rz: f64) -> [f64; 3] {
    let r2 = rx * rx + ry * ry + rz * rz;
    let inv = 1.0 / (r2 * r2.sqrt());
    let k = -mu * inv;
    [k * rx, k * ry, k * rz]
}

/// The solo staggered `kernel`, lane by lane.
#[inline(always)]
fn kernel<const W: usize, const GRAV: bool>(
    p: &Konst<'_, W>,
    mu: f64,
    x: &[L<W>],
    kd: &mut [L<W>],
    pf: &mut [L<W>],
) {
    let n = p.n;
    let m = n - 1;
    let (inv_ds, ea) = (p.inv_ds, p.ea);
    let blk = |q: usize| &x[q * n..(q + 1) * n];
    let (dv, dc) = kd[..6 * n].split_at_mut(3 * n);
    let (px, rest) = pf[..3 * m].split_at_mut(m);
    let (py, pz) = rest.split_at_mut(m);
    {
        let (vx, vy, vz) = (blk(V), blk(V + 1), blk(V + 2));
        let (vx0, vx1) = (&vx[..m], &vx[1..n]);
        let (vy0, vy1) = (&vy[..m], &vy[1..n]);
        let (vz0, vz1) = (&vz[..m], &vz[1..n]);
        let (cx, cy, cz) = (&blk(C)[..m], &blk(C + 1)[..m], &blk(C + 2)[..m]);
        let (dcx, rest) = dc.split_at_mut(n);
        let (dcy, dcz) = rest.split_at_mut(n);
        let (dcx, dcy, dcz) = (&mut dcx[..m], &mut dcy[..m], &mut dcz[..m]);
        let (px, py, pz) = (&mut px[..m], &mut py[..m], &mut pz[..m]);
        for j in 0..m {
            for l in 0..W {
                dcx[j][l] = (vx1[j][l] - vx0[j][l]) * inv_ds[l];
                dcy[j][l] = (vy1[j][l] - vy0[j][l]) * inv_ds[l];
                dcz[j][l] = (vz1[j][l] - vz0[j][l]) * inv_ds[l];
                let (c0, c1, c2) = (cx[j][l], cy[j][l], cz[j][l]);
                let eta = (c0 * c0 + c1 * c1 + c2 * c2).sqrt();
                let nn = ea[l] * (eta - 1.0);
                let k = nn / eta;
                px[j][l] = k * c0;
                py[j][l] = k * c1;
                pz[j][l] = k * c2;
            }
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
    let (dvx, rest) = dv.split_at_mut(n);
    let (dvy, dvz) = rest.split_at_mut(n);
    {
        let len = m - 1;
        let (plx, phx) = (&px[..len], &px[1..m]);
        let (ply, phy) = (&py[..len], &py[1..m]);
        let (plz, phz) = (&pz[..len], &pz[1..m]);
        let im = &p.inv_m[1..m];
        let (rx, ry, rz) = (&rx[1..m], &ry[1..m], &rz[1..m]);
        let (ox, oy, oz) = (&mut dvx[1..m], &mut dvy[1..m], &mut dvz[1..m]);
        for i in 0..len {
            for l in 0..W {
                let g = grav(rx[i][l], ry[i][l], rz[i][l]);
                let w = im[i][l];
                ox[i][l] = (phx[i][l] - plx[i][l]) * w + g[0];
                oy[i][l] = (phy[i][l] - ply[i][l]) * w + g[1];
                oz[i][l] = (phz[i][l] - plz[i][l]) * w + g[2];
            }
        }
    }
    for (e, i, j, s) in [(0usize, 0usize, 0usize, false), (1, m, m - 1, true)] {
        for l in 0..W {
            let f = if s {
                [-px[j][l], -py[j][l], -pz[j][l]]
            } else {
                [px[j][l], py[j][l], pz[j][l]]
            };
            let w = p.inv_m[i][l];
            let g = grav(rx[i][l], ry[i][l], rz[i][l]);
            let mut d = [f[0] * w + g[0], f[1] * w + g[1], f[2] * w + g[2]];
            if p.fixed[e] {
                d = [0.0; 3];
            }
            dvx[i][l] = d[0];
            dvy[i][l] = d[1];
            dvz[i][l] = d[2];
        }
    }
}
