//! Fused fixed-step RK4 for the staggered r-v-chi tether (issue 9 "Speed", the kernel
//! bullet): the Monte Carlo configuration, at campaign speed.
//!
//! Same method, same model, same floating-point operations as the generic path
//! (`integrate` with [`Method::Rk4`](crate::integrate::Method) on a [`Staggered`]); only the
//! memory layout and the order of the loops change:
//! - structure of arrays: `rx, ry, rz, vx, vy, vz` (n nodes) and `cx, cy, cz` (n - 1
//!   segments) as separate contiguous vectors, so every hot loop is a plain index loop over
//!   slices of one length (no bounds checks, no strided interleave, no per-node branch; the
//!   two end nodes are handled outside the loops);
//! - RK4 stages fused with the right-hand side: each stage evaluates f at the stage state
//!   and, in the same loop, writes the next stage state `y + (h a) k` and adds `(h b) k` to
//!   the running combination; the stage derivatives `k` are never stored (the generic core
//!   makes 4 copies and 7 axpy passes over 9n per step besides the 4 rhs calls);
//! - the finite check of the generic driver is folded into the last stage (an integer OR of
//!   `x * 0`, which is NaN exactly when x is not finite).
//!
//! Bit identity with the generic path: per element the generic core computes the stage
//! state as `y + (h a_i) k` and the step as `(((y + (h b_1) k_1) + (h b_2) k_2) + (h b_3)
//! k_3) + (h b_4) k_4`, and the kernel computes `P_j`, `chi_dot_j`, `dv_i` and point gravity
//! in a fixed order ([`Staggered`]'s `rhs`, [`point_gravity`]). This path performs exactly
//! those operations in that order on the same operands (Rust does not reassociate or
//! contract floating point; packed `sqrtpd`/`divpd` are correctly rounded like the scalar
//! ones), so the results are the same bits on one build; `tests/tether_fast.rs` checks it
//! on the RMA-like staggered orbit and on case 5b. Bit identity is per build: a build with
//! another `target-cpu` may differ in round-off (e.g. if FMA contraction were enabled, which
//! rustc does not do).
//!
//! Selection rule ([`super::run`]): a scenario runs here when its formulation is
//! `ContinuumStaggered`, its method `Rk4`, its environment `FreeSpace` or `PointEarth`, and
//! it has no strain-rate damping and no slack (bending and reeling are refused for the
//! staggered model anyway). Everything else, and `run_with_model`, uses the generic path,
//! which stays the reference.

use std::ops::ControlFlow;

use super::point_gravity;
use super::staggered::Staggered;
use super::ForceModel;
use crate::integrate::{
    check_inputs, fixed_step_count, fixed_step_time, IntegrateError, IntegratorConfig, Method,
    Stats,
};

/// Model data the fused path needs (from [`Staggered::fast_params`]).
#[derive(Clone, Debug)]
pub(crate) struct FastParams {
    pub n: usize,
    pub inv_ds: f64,
    pub ea: f64,
    pub inv_m: Vec<f64>,
    /// `Some(mu)` for point gravity, `None` for no force.
    pub mu: Option<f64>,
    pub fixed: [bool; 2],
}

/// One state in structure-of-arrays form.
#[derive(Clone, Debug, Default)]
struct Soa {
    rx: Vec<f64>,
    ry: Vec<f64>,
    rz: Vec<f64>,
    vx: Vec<f64>,
    vy: Vec<f64>,
    vz: Vec<f64>,
    cx: Vec<f64>,
    cy: Vec<f64>,
    cz: Vec<f64>,
}

impl Soa {
    fn new(n: usize) -> Self {
        let z = |k| vec![0.0; k];
        Self {
            rx: z(n),
            ry: z(n),
            rz: z(n),
            vx: z(n),
            vy: z(n),
            vz: z(n),
            cx: z(n - 1),
            cy: z(n - 1),
            cz: z(n - 1),
        }
    }

    /// From the node-major layout of [`Staggered`] (`[r, v, chi]` per node, stride 9).
    fn load(&mut self, y: &[f64]) {
        let n = self.rx.len();
        for (i, s) in y.chunks_exact(9).take(n).enumerate() {
            self.rx[i] = s[0];
            self.ry[i] = s[1];
            self.rz[i] = s[2];
            self.vx[i] = s[3];
            self.vy[i] = s[4];
            self.vz[i] = s[5];
            if i + 1 < n {
                self.cx[i] = s[6];
                self.cy[i] = s[7];
                self.cz[i] = s[8];
            }
        }
    }

    /// Back to the node-major layout (the last node's unused chi slot is 0, as in the
    /// generic path).
    fn store(&self, y: &mut [f64]) {
        let n = self.rx.len();
        for (i, s) in y.chunks_exact_mut(9).take(n).enumerate() {
            s[0] = self.rx[i];
            s[1] = self.ry[i];
            s[2] = self.rz[i];
            s[3] = self.vx[i];
            s[4] = self.vy[i];
            s[5] = self.vz[i];
            if i + 1 < n {
                s[6] = self.cx[i];
                s[7] = self.cy[i];
                s[8] = self.cz[i];
            } else {
                s[6] = 0.0;
                s[7] = 0.0;
                s[8] = 0.0;
            }
        }
    }

    /// [`Staggered`]'s `max_strain` on this layout (same values, same tie and NaN rules).
    fn max_strain(&self) -> (f64, usize) {
        let mut best = (f64::NEG_INFINITY, 0);
        for j in 0..self.cx.len() {
            let (a, b, c) = (self.cx[j], self.cy[j], self.cz[j]);
            let eps = (a * a + b * b + c * c).sqrt() - 1.0;
            if eps.is_nan() {
                return (f64::NAN, j);
            }
            if eps > best.0 {
                best = (eps, j);
            }
        }
        best
    }
}

/// What the run loop's observer sees after each step: the largest strain (cheap, on the
/// fast layout) and, only when it asks, the node-major state (converted at sample times).
pub(crate) trait StepState<S> {
    /// Largest strain and its segment (as [`super::TetherSystem::max_strain`] of `m`).
    fn max_strain(&mut self, m: &S) -> (f64, usize);
    /// The state in the model's node-major layout.
    fn state(&mut self) -> &[f64];
}

/// The generic path's view: the node-major state itself.
pub(crate) struct AosState<'a>(pub &'a [f64]);

impl<S: super::TetherSystem> StepState<S> for AosState<'_> {
    fn max_strain(&mut self, m: &S) -> (f64, usize) {
        m.max_strain(self.0)
    }
    fn state(&mut self) -> &[f64] {
        self.0
    }
}

struct SoaState<'a> {
    s: &'a Soa,
    buf: &'a mut [f64],
    fresh: bool,
}

impl<S> StepState<S> for SoaState<'_> {
    fn max_strain(&mut self, _m: &S) -> (f64, usize) {
        self.s.max_strain()
    }
    fn state(&mut self) -> &[f64] {
        if !self.fresh {
            self.s.store(self.buf);
            self.fresh = true;
        }
        self.buf
    }
}

/// Element update of a fused stage: the next stage state `y + ha k` (when `OUT`) and the
/// running RK4 combination (`y + hb k` at the first stage, `acc + hb k` after).
#[inline(always)]
fn upd<const FIRST: bool, const OUT: bool>(
    k: f64,
    y: f64,
    ha: f64,
    hb: f64,
    out: &mut f64,
    acc: &mut f64,
) {
    if OUT {
        *out = y + ha * k;
    }
    *acc = if FIRST { y + hb * k } else { *acc + hb * k };
}

/// Fused fixed-step RK4 integrator of a [`Staggered`] tether (see the module docs).
#[derive(Clone, Debug)]
pub struct FastRk4 {
    p: FastParams,
    y: Soa,
    a: Soa,
    b: Soa,
    acc: Soa,
    px: Vec<f64>,
    py: Vec<f64>,
    pz: Vec<f64>,
    buf: Vec<f64>,
}

/// RK4 coefficients, as [`crate::integrate::rk::RK4`] holds them.
const RK4_A: [f64; 3] = [0.5, 0.5, 1.0];
const RK4_B: [f64; 4] = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];

impl FastRk4 {
    /// The fused integrator for `model`, or `None` when the model is outside its scope
    /// (strain-rate damping, slack, or a force other than none / exact point gravity).
    pub fn new<F: ForceModel>(model: &Staggered<F>) -> Option<Self> {
        let p = model.fast_params()?;
        let n = p.n;
        let m = n - 1;
        Some(Self {
            p,
            y: Soa::new(n),
            a: Soa::new(n),
            b: Soa::new(n),
            acc: Soa::new(n),
            px: vec![0.0; m],
            py: vec![0.0; m],
            pz: vec![0.0; m],
            buf: vec![0.0; 9 * n],
        })
    }

    /// Integrate `y` (node-major, as [`Staggered`]) from 0 to `t_end` with RK4 steps of
    /// `dt` on the generic driver's grid, no observer. Returns the work counters and the
    /// time reached; the same bits as `integrate(model, Rk4, ...)`.
    pub fn propagate(
        &mut self,
        y: &mut [f64],
        dt: f64,
        t_end: f64,
    ) -> Result<(Stats, f64), IntegrateError> {
        let cfg = IntegratorConfig::new(Method::Rk4, dt);
        self.integrate::<()>(&cfg, 0.0, y, t_end, &mut |_, _| ControlFlow::Continue(()))
    }

    /// As [`crate::integrate::integrate`] with RK4: `observer` at `t0` and after every
    /// step; on a non-finite step `y` keeps the last good state and the error names its
    /// time.
    pub(crate) fn integrate<S>(
        &mut self,
        cfg: &IntegratorConfig,
        t0: f64,
        y: &mut [f64],
        t_end: f64,
        observer: &mut dyn FnMut(f64, &mut dyn StepState<S>) -> ControlFlow<()>,
    ) -> Result<(Stats, f64), IntegrateError> {
        check_inputs(&Dim(9 * self.p.n), cfg, t0, y, t_end)?;
        let mut stats = Stats::default();
        if observer(t0, &mut AosStateAny(y)).is_break() || t_end == t0 {
            return Ok((stats, t0));
        }
        let dt = cfg.dt_s;
        self.y.load(y);
        let nsteps = fixed_step_count(t0, t_end, dt);
        let mut t = t0;
        for k in 0..nsteps {
            let t1 = fixed_step_time(t0, t_end, dt, k + 1, nsteps);
            let h = t1 - t;
            let finite = match self.p.mu {
                Some(mu) => self.step::<true>(h, mu),
                None => self.step::<false>(h, 0.0),
            };
            stats.rhs_evals += 4;
            if !finite {
                self.y.store(y);
                return Err(IntegrateError::NonFinite { t });
            }
            std::mem::swap(&mut self.y, &mut self.acc);
            t = t1;
            stats.steps += 1;
            let mut view = SoaState {
                s: &self.y,
                buf: &mut self.buf,
                fresh: false,
            };
            if observer(t, &mut view).is_break() {
                break;
            }
        }
        self.y.store(y);
        Ok((stats, t))
    }

    /// One RK4 step of size h from `self.y` into `self.acc`; false when the result is not
    /// finite.
    fn step<const GRAV: bool>(&mut self, h: f64, mu: f64) -> bool {
        let ha = RK4_A.map(|a| h * a);
        let hb = RK4_B.map(|b| h * b);
        let Self {
            p,
            y,
            a,
            b,
            acc,
            px,
            py,
            pz,
            ..
        } = self;
        let pp = (&mut px[..], &mut py[..], &mut pz[..]);
        // k1 at y -> a; k2 at a -> b; k3 at b -> a; k4 at a
        stage::<GRAV, true, true>(p, mu, y, y, a, acc, ha[0], hb[0], pp);
        let pp = (&mut px[..], &mut py[..], &mut pz[..]);
        stage::<GRAV, false, true>(p, mu, a, y, b, acc, ha[1], hb[1], pp);
        let pp = (&mut px[..], &mut py[..], &mut pz[..]);
        stage::<GRAV, false, true>(p, mu, b, y, a, acc, ha[2], hb[2], pp);
        let pp = (&mut px[..], &mut py[..], &mut pz[..]);
        // the last stage writes no next state: `out` is not touched (OUT = false)
        let (a_ref, dummy) = (&*a, &mut *b);
        stage::<GRAV, false, false>(p, mu, a_ref, y, dummy, acc, 0.0, hb[3], pp) == 0
    }
}

/// `check_inputs` wants an `OdeSystem` for the dimension only.
struct Dim(usize);
impl crate::integrate::OdeSystem for Dim {
    fn dim(&self) -> usize {
        self.0
    }
    fn rhs(&mut self, _t: f64, _y: &[f64], _dy: &mut [f64]) {
        unreachable!("dimension holder")
    }
}

/// The t0 view (node-major already).
struct AosStateAny<'a>(&'a [f64]);
impl<S> StepState<S> for AosStateAny<'_> {
    fn max_strain(&mut self, _m: &S) -> (f64, usize) {
        let mut s = Soa::new(self.0.len() / 9);
        s.load(self.0);
        s.max_strain()
    }
    fn state(&mut self) -> &[f64] {
        self.0
    }
}

/// One fused stage: f at the stage state `x`, next stage state into `out` (when `OUT`),
/// the RK4 combination into `acc`. Returns the OR of `(acc * 0).to_bits()` without the
/// sign bit over all entries when `!OUT` (the last stage): 0 iff the step is finite.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn stage<const GRAV: bool, const FIRST: bool, const OUT: bool>(
    p: &FastParams,
    mu: f64,
    x: &Soa,
    y: &Soa,
    out: &mut Soa,
    acc: &mut Soa,
    ha: f64,
    hb: f64,
    (px, py, pz): (&mut [f64], &mut [f64], &mut [f64]),
) -> u64 {
    const MAG: u64 = !(1u64 << 63);
    let n = p.n;
    let m = n - 1;
    let (inv_ds, ea) = (p.inv_ds, p.ea);
    let mut bad = 0u64;
    // Pass 1, segments j (nodes j, j+1): chi_dot_j = (v_{j+1} - v_j)/ds, P_j = N_j chi_j/eta_j.
    {
        let (vx0, vx1) = (&x.vx[..m], &x.vx[1..n]);
        let (vy0, vy1) = (&x.vy[..m], &x.vy[1..n]);
        let (vz0, vz1) = (&x.vz[..m], &x.vz[1..n]);
        let (cx, cy, cz) = (&x.cx[..m], &x.cy[..m], &x.cz[..m]);
        let (ycx, ycy, ycz) = (&y.cx[..m], &y.cy[..m], &y.cz[..m]);
        let (ocx, ocy, ocz) = (&mut out.cx[..m], &mut out.cy[..m], &mut out.cz[..m]);
        let (acx, acy, acz) = (&mut acc.cx[..m], &mut acc.cy[..m], &mut acc.cz[..m]);
        let (px, py, pz) = (&mut px[..m], &mut py[..m], &mut pz[..m]);
        for j in 0..m {
            let dcx = (vx1[j] - vx0[j]) * inv_ds;
            let dcy = (vy1[j] - vy0[j]) * inv_ds;
            let dcz = (vz1[j] - vz0[j]) * inv_ds;
            let (c0, c1, c2) = (cx[j], cy[j], cz[j]);
            let eta = (c0 * c0 + c1 * c1 + c2 * c2).sqrt();
            let nn = ea * (eta - 1.0);
            let k = nn / eta;
            px[j] = k * c0;
            py[j] = k * c1;
            pz[j] = k * c2;
            upd::<FIRST, OUT>(dcx, ycx[j], ha, hb, &mut ocx[j], &mut acx[j]);
            upd::<FIRST, OUT>(dcy, ycy[j], ha, hb, &mut ocy[j], &mut acy[j]);
            upd::<FIRST, OUT>(dcz, ycz[j], ha, hb, &mut ocz[j], &mut acz[j]);
            if !OUT {
                bad |= (acx[j] * 0.0).to_bits() & MAG;
                bad |= (acy[j] * 0.0).to_bits() & MAG;
                bad |= (acz[j] * 0.0).to_bits() & MAG;
            }
        }
    }
    // Pass 2, nodes: dr = v, dv = (P_i - P_{i-1}) / M_i + g(r_i).
    let grav = |rx: f64, ry: f64, rz: f64| -> [f64; 3] {
        if GRAV {
            point_gravity(mu, [rx, ry, rz])
        } else {
            [0.0; 3]
        }
    };
    // Interior nodes 1..m: plain loop over slices of length m - 1.
    {
        let len = m - 1;
        let (plx, phx) = (&px[..len], &px[1..m]);
        let (ply, phy) = (&py[..len], &py[1..m]);
        let (plz, phz) = (&pz[..len], &pz[1..m]);
        let im = &p.inv_m[1..m];
        let (rx, ry, rz) = (&x.rx[1..m], &x.ry[1..m], &x.rz[1..m]);
        let (vx, vy, vz) = (&x.vx[1..m], &x.vy[1..m], &x.vz[1..m]);
        let (yrx, yry, yrz) = (&y.rx[1..m], &y.ry[1..m], &y.rz[1..m]);
        let (yvx, yvy, yvz) = (&y.vx[1..m], &y.vy[1..m], &y.vz[1..m]);
        let (orx, ory, orz) = (&mut out.rx[1..m], &mut out.ry[1..m], &mut out.rz[1..m]);
        let (ovx, ovy, ovz) = (&mut out.vx[1..m], &mut out.vy[1..m], &mut out.vz[1..m]);
        let (arx, ary, arz) = (&mut acc.rx[1..m], &mut acc.ry[1..m], &mut acc.rz[1..m]);
        let (avx, avy, avz) = (&mut acc.vx[1..m], &mut acc.vy[1..m], &mut acc.vz[1..m]);
        for i in 0..len {
            let g = grav(rx[i], ry[i], rz[i]);
            let w = im[i];
            let dvx = (phx[i] - plx[i]) * w + g[0];
            let dvy = (phy[i] - ply[i]) * w + g[1];
            let dvz = (phz[i] - plz[i]) * w + g[2];
            upd::<FIRST, OUT>(vx[i], yrx[i], ha, hb, &mut orx[i], &mut arx[i]);
            upd::<FIRST, OUT>(vy[i], yry[i], ha, hb, &mut ory[i], &mut ary[i]);
            upd::<FIRST, OUT>(vz[i], yrz[i], ha, hb, &mut orz[i], &mut arz[i]);
            upd::<FIRST, OUT>(dvx, yvx[i], ha, hb, &mut ovx[i], &mut avx[i]);
            upd::<FIRST, OUT>(dvy, yvy[i], ha, hb, &mut ovy[i], &mut avy[i]);
            upd::<FIRST, OUT>(dvz, yvz[i], ha, hb, &mut ovz[i], &mut avz[i]);
            if !OUT {
                bad |= (arx[i] * 0.0).to_bits() & MAG;
                bad |= (ary[i] * 0.0).to_bits() & MAG;
                bad |= (arz[i] * 0.0).to_bits() & MAG;
                bad |= (avx[i] * 0.0).to_bits() & MAG;
                bad |= (avy[i] * 0.0).to_bits() & MAG;
                bad |= (avz[i] * 0.0).to_bits() & MAG;
            }
        }
    }
    // End nodes: node 0 feels P_0, node m feels -P_{m-1}; a fixed end has dr = dv = 0.
    for (e, i, f) in [
        (0usize, 0usize, [px[0], py[0], pz[0]]),
        (1, m, [-px[m - 1], -py[m - 1], -pz[m - 1]]),
    ] {
        let w = p.inv_m[i];
        let g = grav(x.rx[i], x.ry[i], x.rz[i]);
        let mut dr = [x.vx[i], x.vy[i], x.vz[i]];
        let mut dv = [f[0] * w + g[0], f[1] * w + g[1], f[2] * w + g[2]];
        if p.fixed[e] {
            dr = [0.0; 3];
            dv = [0.0; 3];
        }
        upd::<FIRST, OUT>(dr[0], y.rx[i], ha, hb, &mut out.rx[i], &mut acc.rx[i]);
        upd::<FIRST, OUT>(dr[1], y.ry[i], ha, hb, &mut out.ry[i], &mut acc.ry[i]);
        upd::<FIRST, OUT>(dr[2], y.rz[i], ha, hb, &mut out.rz[i], &mut acc.rz[i]);
        upd::<FIRST, OUT>(dv[0], y.vx[i], ha, hb, &mut out.vx[i], &mut acc.vx[i]);
        upd::<FIRST, OUT>(dv[1], y.vy[i], ha, hb, &mut out.vy[i], &mut acc.vy[i]);
        upd::<FIRST, OUT>(dv[2], y.vz[i], ha, hb, &mut out.vz[i], &mut acc.vz[i]);
        if !OUT {
            for v in [
                acc.rx[i], acc.ry[i], acc.rz[i], acc.vx[i], acc.vy[i], acc.vz[i],
            ] {
                bad |= (v * 0.0).to_bits() & MAG;
            }
        }
    }
    bad
}
