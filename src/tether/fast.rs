//! Fused fixed-step RK4 for the staggered r-v-chi tether and the report's 3-point
//! collocated continuum (issue 9 "Speed", the kernel bullet): the RMA / Monte Carlo
//! configuration, at campaign speed.
//!
//! Same method, same model, same floating-point operations as the generic path
//! (`integrate` with [`Method::Rk4`](crate::integrate::Method) on a [`Staggered`](super::Staggered) or a
//! 3-point [`Continuum`](super::Continuum)); only the memory layout and the order of the loops change:
//! - structure of arrays: one vector of 9 n in blocks `rx, ry, rz, vx, vy, vz, cx, cy, cz`
//!   (n each), so every hot loop is a plain index loop over slices of one length (no bounds
//!   checks, no strided interleave, no per-node branch; the two end nodes are handled
//!   outside the loops);
//! - RK4 stages fused with the right-hand side: each stage runs the kernel's two passes
//!   (segments or nodes: P = N chi / eta; then dv and chi_dot into that stage's 6 n block
//!   of stage derivatives), then one update loop writes the next stage state `y + (h a)
//!   k`; k for r is the stage state's v block itself. The step's combination `y + (h b_1)
//!   k_1 + ... + (h b_4) k_4` is formed once at the end from the four stored derivatives, in
//!   the generic core's left-to-right order (issue 17: a running sum updated at every stage
//!   cost 9 more stores per node and stage, and the profile had the stage updates at about
//!   45 % of the kernel's time; the change is 12 % faster, the same bits). A first version
//!   fused the updates into the kernel loops themselves: 31 streams per loop spilled the
//!   address registers;
//! - runtime SIMD dispatch ([`crate::simd`]): each step is compiled for the baseline, AVX2
//!   and AVX-512F, and runs on the widest the CPU has (the same bits on each);
//! - the finite check of the generic driver is folded into the step's combination (an
//!   integer OR of `x * 0`, which is NaN exactly when x is not finite).
//!
//! Bit identity with the generic path: per element the generic core computes the stage
//! state as `y + (h a_i) k` and the step as `(((y + (h b_1) k_1) + (h b_2) k_2) + (h b_3)
//! k_3) + (h b_4) k_4`, and the kernel computes `P`, `chi_dot`, `dv` and point gravity in a
//! fixed order ([`Staggered`](super::Staggered)'s `rhs`, [`Continuum`](super::Continuum)'s `rhs_three`, [`point_gravity`]).
//! This path performs exactly those operations in that order on the same operands (Rust
//! does not reassociate or contract floating point; packed `sqrtpd`/`divpd` are correctly
//! rounded like the scalar ones), so the results are the same bits on one build;
//! `tests/tether_fast.rs` checks it on the RMA orbit and case 5b on both schemes. The same
//! holds across the instruction sets of the runtime dispatch (and, with the pure-Rust libm
//! on the set-up paths, across machines): `tests/tether_fast.rs` checks every variant this
//! machine has against the baseline.
//!
//! Selection rule ([`super::fast_path`], applied by [`super::run`]): a scenario runs
//! here when its formulation is `ContinuumStaggered`, or `Continuum` with the 3-point
//! stencil; its method `Rk4`; its force one the kernels carry (its
//! [`ForceModel::parts`](super::ForceModel::parts): none, or exactly point gravity); and it
//! has no strain-rate damping, slack, bending or reeling. Everything else, and
//! `run_with_model`, uses the generic path, which stays the reference; [`NotFast`] names
//! the reason.

// Index loops over slices of one length are the point here (they vectorise).
#![allow(clippy::needless_range_loop)]

use std::ops::ControlFlow;

mod lanes;
pub use lanes::{LanesError, LanesRk4};

use super::force::{point_gravity, ForceModel};
use crate::integrate::{
    check_inputs, fixed_step_count, fixed_step_time, IntegrateError, IntegratorConfig, KernelPath,
    Method, Stats,
};
use crate::simd::{self, Isa, Unsupported};

/// Why a run does not take the fused path: the first thing the kernels cannot carry
/// ([`super::fast_path`], [`FastRk4::try_new`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum NotFast {
    /// The formulation has no fused kernel (bead-spring, rigid-relative).
    Formulation,
    /// The collocated continuum with the 5-point stencil.
    FivePointStencil,
    /// The integrator is not fixed-step RK4.
    Method,
    /// Strain-rate damping.
    Damping,
    /// Slack (N >= 0).
    Slack,
    /// Bending.
    Bending,
    /// Reeling.
    Reeling,
    /// Fewer than 3 nodes.
    FewNodes,
    /// A part of the force other than point gravity (its name, from
    /// [`ForceModel::parts`]).
    Force(&'static str),
    /// The caller asked for the generic path ([`super::run_with_model`]).
    Requested,
    /// The run needs dense output outside the fused part (a series or a track).
    DenseOutput,
}

impl std::fmt::Display for NotFast {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            NotFast::Formulation => write!(f, "the formulation has no fused kernel"),
            NotFast::FivePointStencil => write!(f, "the 5-point stencil"),
            NotFast::Method => write!(f, "the method is not fixed-step RK4"),
            NotFast::Damping => write!(f, "strain-rate damping"),
            NotFast::Slack => write!(f, "slack"),
            NotFast::Bending => write!(f, "bending"),
            NotFast::Reeling => write!(f, "reeling"),
            NotFast::FewNodes => write!(f, "fewer than 3 nodes"),
            NotFast::DenseOutput => write!(f, "dense output is asked for (series)"),
            NotFast::Requested => write!(f, "the generic path was asked for (run_with_model)"),
            NotFast::Force(part) => {
                write!(f, "the force has a part the kernels cannot carry: {part}")
            }
        }
    }
}

/// What the fused kernels carry of `force`: `Ok(None)` no force, `Ok(Some(mu))` exactly
/// point gravity, else the part they cannot carry.
pub(crate) fn fast_force<F: ForceModel>(force: &F) -> Result<Option<f64>, NotFast> {
    let parts = force.parts();
    match parts.other {
        Some(name) => Err(NotFast::Force(name)),
        None => Ok(parts.point_gravity_mu),
    }
}

/// Model data the fused path needs (from `Staggered::fast_params` or
/// `Continuum::fast_params`).
#[derive(Clone, Debug)]
pub(crate) struct FastParams {
    pub n: usize,
    pub inv_ds: f64,
    pub ea: f64,
    pub inv_m: Vec<f64>,
    /// `Some(mu)` for point gravity, `None` for no force.
    pub mu: Option<f64>,
    pub fixed: [bool; 2],
    /// `Some` for the collocated 3-point continuum ([`Continuum`](super::Continuum)), `None` for the
    /// staggered scheme.
    pub three: Option<ThreeParams>,
}

/// The 3-point collocated continuum's constants (see [`Continuum`](super::Continuum)'s `rhs_three`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ThreeParams {
    /// 1 / (2 ds).
    pub h: f64,
    /// h / (rho A).
    pub hr: f64,
    /// Node masses of the two end rows (body + boundary share), kg.
    pub mt: [f64; 2],
    /// The boundary shares w ds of the end rows, m.
    pub share: [f64; 2],
}

impl FastParams {
    /// Number of chi entries that carry a strain: n - 1 segments (staggered) or n nodes.
    fn strains(&self) -> usize {
        if self.three.is_some() {
            self.n
        } else {
            self.n - 1
        }
    }
}

/// Block offsets of the structure-of-arrays state (one vector of 9 n): `[rx | ry | rz |
/// vx | vy | vz | cx | cy | cz]`, each block n long (a chi block's last entry, node n - 1,
/// is unused and stays 0, as in the node-major layout).
const R: usize = 0;
const V: usize = 3;
const C: usize = 6;

/// From the node-major layout of [`Staggered`](super::Staggered) (`[r, v, chi]` per node, stride 9).
fn load(n: usize, y: &[f64], x: &mut [f64]) {
    for (i, s) in y.chunks_exact(9).take(n).enumerate() {
        for (q, v) in s.iter().enumerate() {
            x[q * n + i] = *v;
        }
    }
}

/// Back to the node-major layout.
fn store(n: usize, x: &[f64], y: &mut [f64]) {
    for (i, s) in y.chunks_exact_mut(9).take(n).enumerate() {
        for (q, v) in s.iter_mut().enumerate() {
            *v = x[q * n + i];
        }
    }
}

/// [`Staggered`](super::Staggered)'s `max_strain` on this layout (same values, same tie and NaN rules).
fn max_strain(n: usize, strains: usize, x: &[f64]) -> (f64, usize) {
    let mut best = (f64::NEG_INFINITY, 0);
    for j in 0..strains {
        let (a, b, c) = (x[C * n + j], x[(C + 1) * n + j], x[(C + 2) * n + j]);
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
    n: usize,
    strains: usize,
    s: &'a [f64],
    buf: &'a mut [f64],
    fresh: bool,
}

impl<S> StepState<S> for SoaState<'_> {
    fn max_strain(&mut self, _m: &S) -> (f64, usize) {
        max_strain(self.n, self.strains, self.s)
    }
    fn state(&mut self) -> &[f64] {
        if !self.fresh {
            store(self.n, self.s, self.buf);
            self.fresh = true;
        }
        self.buf
    }
}

const MAG: u64 = !(1u64 << 63);

/// Fused fixed-step RK4 integrator of a [`Staggered`](super::Staggered) tether (see the module docs).
#[derive(Clone, Debug)]
pub struct FastRk4 {
    p: FastParams,
    /// State and the three later stage states, each 9 n (block layout); the step's result
    /// goes to the first stage buffer, which then swaps with `y`.
    y: Vec<f64>,
    st: [Vec<f64>; 3],
    /// Stage derivatives of v and chi, 6 n each (blocks dvx, dvy, dvz, dcx, dcy, dcz), one
    /// per stage; the derivative of r is the stage state's v block itself.
    kd: [Vec<f64>; 4],
    /// Segment forces P_j: blocks px, py, pz of n - 1.
    pf: Vec<f64>,
    buf: Vec<f64>,
    /// The instruction set the steps run on ([`simd::detected`] unless [`FastRk4::with_isa`]).
    isa: Isa,
}

/// RK4 coefficients, as [`crate::integrate::rk::RK4`] holds them.
const RK4_A: [f64; 3] = [0.5, 0.5, 1.0];
const RK4_B: [f64; 4] = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];

impl FastRk4 {
    // The constructors from a model (`new`, `try_new` for the staggered scheme,
    // `new_three`, `try_new_three` for the collocated one) sit beside the models'
    // `fast_params` in `staggered.rs` and `continuum.rs`, so this file depends on neither.

    pub(crate) fn with(p: FastParams) -> Self {
        let n = p.n;
        Self {
            p,
            y: vec![0.0; 9 * n],
            st: std::array::from_fn(|_| vec![0.0; 9 * n]),
            kd: std::array::from_fn(|_| vec![0.0; 6 * n]),
            pf: vec![0.0; 3 * n],
            buf: vec![0.0; 9 * n],
            isa: simd::detected(),
        }
    }

    /// The same integrator on instruction set `isa` (the bits do not change; see
    /// [`crate::simd`]), or why not.
    pub fn with_isa(mut self, isa: Isa) -> Result<Self, Unsupported> {
        if !isa.is_supported() {
            return Err(Unsupported(isa));
        }
        self.isa = isa;
        Ok(self)
    }

    /// The instruction set the steps run on.
    pub fn isa(&self) -> Isa {
        self.isa
    }

    /// Integrate `y` (node-major, as [`Staggered`](super::Staggered)) from 0 to `t_end` with RK4 steps of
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
        let n = self.p.n;
        check_inputs(&Dim(9 * n), cfg, t0, y, t_end)?;
        let mut stats = Stats {
            path: KernelPath::Fused,
            isa: self.isa,
            ..Stats::default()
        };
        if observer(t0, &mut AosStateAny(y, self.p.strains())).is_break() || t_end == t0 {
            return Ok((stats, t0));
        }
        let dt = cfg.dt_s;
        load(n, y, &mut self.y);
        let nsteps = fixed_step_count(t0, t_end, dt);
        let mut t = t0;
        for k in 0..nsteps {
            let t1 = fixed_step_time(t0, t_end, dt, k + 1, nsteps);
            let h = t1 - t;
            let isa = self.isa;
            let finite = match (self.p.mu, self.p.three.is_some()) {
                (Some(mu), false) => StepOp::<true, false>(self, h, mu).on(isa),
                (None, false) => StepOp::<false, false>(self, h, 0.0).on(isa),
                (Some(mu), true) => StepOp::<true, true>(self, h, mu).on(isa),
                (None, true) => StepOp::<false, true>(self, h, 0.0).on(isa),
            };
            stats.rhs_evals += 4;
            if !finite {
                store(n, &self.y, y);
                return Err(IntegrateError::NonFinite { t });
            }
            std::mem::swap(&mut self.y, &mut self.st[0]);
            t = t1;
            stats.steps += 1;
            let mut view = SoaState {
                n,
                strains: self.p.strains(),
                s: &self.y,
                buf: &mut self.buf,
                fresh: false,
            };
            if observer(t, &mut view).is_break() {
                break;
            }
        }
        store(n, &self.y, y);
        Ok((stats, t))
    }

    /// One RK4 step of size h from `self.y` into `self.st[0]`; false when the result is not
    /// finite.
    #[inline(always)]
    fn step<const GRAV: bool, const THREE: bool>(&mut self, h: f64, mu: f64) -> bool {
        let ha = RK4_A.map(|a| h * a);
        let hb = RK4_B.map(|b| h * b);
        let Self {
            p, y, st, kd, pf, ..
        } = self;
        let [s2, s3, s4] = st;
        let [k1, k2, k3, k4] = kd;
        // k_i at stage state x_i into kd[i]; the next stage state y + (h a_i) k_i. The
        // combination y + (h b_1) k_1 + ... + (h b_4) k_4 is formed once at the end, left
        // to right (the generic core's order), from the stored stage derivatives: 18 stores
        // per node and stage fewer than a running sum updated at every stage.
        rhs::<GRAV, THREE>(p, mu, y, k1, pf);
        next_stage(p, y, y, k1, s2, ha[0]);
        rhs::<GRAV, THREE>(p, mu, s2, k2, pf);
        next_stage(p, s2, y, k2, s3, ha[1]);
        rhs::<GRAV, THREE>(p, mu, s3, k3, pf);
        next_stage(p, s3, y, k3, s4, ha[2]);
        rhs::<GRAV, THREE>(p, mu, s4, k4, pf);
        combine(p, y, s2, s3, s4, [k1, k2, k3, k4], hb) == 0
    }
}

/// One step as a [`simd::Kernel`], so it is compiled for the chosen instruction set.
struct StepOp<'a, const GRAV: bool, const THREE: bool>(&'a mut FastRk4, f64, f64);

impl<const GRAV: bool, const THREE: bool> simd::Kernel for StepOp<'_, GRAV, THREE> {
    type Output = bool;
    #[inline(always)]
    fn run(self) -> bool {
        self.0.step::<GRAV, THREE>(self.1, self.2)
    }
}

impl<const GRAV: bool, const THREE: bool> StepOp<'_, GRAV, THREE> {
    #[inline(always)]
    fn on(self, isa: Isa) -> bool {
        match simd::run_on(isa, self) {
            Ok(ok) => ok,
            Err(_) => unreachable!("FastRk4's instruction set is checked when it is set"),
        }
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
struct AosStateAny<'a>(&'a [f64], usize);
impl<S> StepState<S> for AosStateAny<'_> {
    fn max_strain(&mut self, _m: &S) -> (f64, usize) {
        let n = self.0.len() / 9;
        let mut x = vec![0.0; 9 * n];
        load(n, self.0, &mut x);
        max_strain(n, self.1, &x)
    }
    fn state(&mut self) -> &[f64] {
        self.0
    }
}

/// f at the stage state `x` into `kd` (segment forces into `pf`).
///
/// **Where a whole-tether pre-pass goes** (issue 17 item 4, the electrodynamic force): its
/// current follows the EMF integrated along the whole tether, `(v x B) . chi ds` summed over
/// the nodes, and switches sign with the spin phase, so it cannot be a per-node closed form.
/// The plan: [`FastParams`] gains the force's pre-pass (as [`ForceModel::prepare`] for the
/// generic path) and this function runs it first, as a reduction over the stage state `x`
/// in a fixed node order (the same order on every instruction set and lane count, so the
/// bits stay those of the baseline), into a few scalars per stage (the current I); pass 2
/// then adds the per-node force `I chi x B / M_i` beside point gravity, one more stream of
/// node data (B at r_i) and no extra pass over the state. J2 and a dipole field are closed
/// forms of r and belong in pass 2 itself (issue 19).
#[inline(always)]
fn rhs<const GRAV: bool, const THREE: bool>(
    p: &FastParams,
    mu: f64,
    x: &[f64],
    kd: &mut [f64],
    pf: &mut [f64],
) {
    match (THREE, p.three) {
        (true, Some(q)) => kernel_three::<GRAV>(p, &q, mu, x, kd, pf),
        _ => kernel::<GRAV>(p, mu, x, kd, pf),
    }
}

/// `out = y + ha k` over one block of entries.
#[inline(always)]
fn axpy(k: &[f64], y: &[f64], out: &mut [f64], ha: f64) {
    let len = k.len();
    let (y, out) = (&y[..len], &mut out[..len]);
    for i in 0..len {
        out[i] = y[i] + ha * k[i];
    }
}

/// The next stage state `out = y + ha k` of the stage at `x` with derivatives `kd` (the r
/// blocks' k is `x`'s v blocks; a fixed end has r' = 0).
#[inline(always)]
fn next_stage(p: &FastParams, x: &[f64], y: &[f64], kd: &[f64], out: &mut [f64], ha: f64) {
    let n = p.n;
    axpy(
        &x[V * n..(V + 3) * n],
        &y[R * n..(R + 3) * n],
        &mut out[R * n..(R + 3) * n],
        ha,
    );
    axpy(&kd[..6 * n], &y[V * n..9 * n], &mut out[V * n..9 * n], ha);
    for (e, i) in [(0usize, 0usize), (1, n - 1)] {
        if p.fixed[e] {
            for q in 0..3 {
                let j = (R + q) * n + i;
                out[j] = y[j] + ha * 0.0;
            }
        }
    }
}

/// `acc = (((y + hb1 k1) + hb2 k2) + hb3 k3) + hb4 k4` over one block; returns the OR of
/// `(acc * 0).to_bits()` without its sign bit: 0 iff every entry is finite.
#[inline(always)]
fn combine4(k: [&[f64]; 4], y: &[f64], acc: &mut [f64], hb: [f64; 4]) -> u64 {
    let len = acc.len();
    let (k1, k2, k3, k4) = (&k[0][..len], &k[1][..len], &k[2][..len], &k[3][..len]);
    let y = &y[..len];
    let mut bad = 0u64;
    for i in 0..len {
        let v = (((y[i] + hb[0] * k1[i]) + hb[1] * k2[i]) + hb[2] * k3[i]) + hb[3] * k4[i];
        acc[i] = v;
        bad |= (v * 0.0).to_bits() & MAG;
    }
    bad
}

/// The step's result into the stage-2 buffer `s2` (its r block from the v blocks of the
/// stage states `y`, `s2`, `s3`, `s4` first, then its v and chi blocks from `kd`), so no
/// separate result vector is kept (7 kB less working set at n = 100); `y` stays the last
/// good state. 0 unless an entry is not finite.
#[inline(always)]
fn combine(
    p: &FastParams,
    y: &[f64],
    s2: &mut [f64],
    s3: &[f64],
    s4: &[f64],
    kd: [&[f64]; 4],
    hb: [f64; 4],
) -> u64 {
    let n = p.n;
    let vb = V * n..(V + 3) * n;
    let (s2r, s2vc) = s2[..9 * n].split_at_mut(V * n);
    let mut bad = combine4(
        [&y[vb.clone()], &s2vc[..3 * n], &s3[vb.clone()], &s4[vb]],
        &y[R * n..(R + 3) * n],
        s2r,
        hb,
    );
    for (e, i) in [(0usize, 0usize), (1, n - 1)] {
        if p.fixed[e] {
            for q in 0..3 {
                let j = (R + q) * n + i;
                let v = (((y[j] + hb[0] * 0.0) + hb[1] * 0.0) + hb[2] * 0.0) + hb[3] * 0.0;
                s2r[j] = v;
                bad |= (v * 0.0).to_bits() & MAG;
            }
        }
    }
    bad | combine4(kd.map(|s| &s[..6 * n]), &y[V * n..9 * n], s2vc, hb)
}

/// The right-hand side of [`Staggered`](super::Staggered) at `x` (block layout): dv into `kd[..3n]`,
/// chi_dot into `kd[3n..6n]` (its entry n - 1 stays 0), the segment forces into `pf`.
#[inline(always)]
fn kernel<const GRAV: bool>(p: &FastParams, mu: f64, x: &[f64], kd: &mut [f64], pf: &mut [f64]) {
    let n = p.n;
    let m = n - 1;
    let (inv_ds, ea) = (p.inv_ds, p.ea);
    let blk = |q: usize| &x[q * n..(q + 1) * n];
    let (dv, dc) = kd[..6 * n].split_at_mut(3 * n);
    let (px, rest) = pf[..3 * m].split_at_mut(m);
    let (py, pz) = rest.split_at_mut(m);
    // Pass 1, segments j (nodes j, j+1): chi_dot_j = (v_{j+1} - v_j)/ds, P_j = N_j chi_j/eta_j.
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
            dcx[j] = (vx1[j] - vx0[j]) * inv_ds;
            dcy[j] = (vy1[j] - vy0[j]) * inv_ds;
            dcz[j] = (vz1[j] - vz0[j]) * inv_ds;
            let (c0, c1, c2) = (cx[j], cy[j], cz[j]);
            let eta = (c0 * c0 + c1 * c1 + c2 * c2).sqrt();
            let nn = ea * (eta - 1.0);
            let k = nn / eta;
            px[j] = k * c0;
            py[j] = k * c1;
            pz[j] = k * c2;
        }
    }
    // Pass 2, nodes: dv = (P_i - P_{i-1}) / M_i + g(r_i).
    let grav = |rx: f64, ry: f64, rz: f64| -> [f64; 3] {
        if GRAV {
            point_gravity(mu, [rx, ry, rz])
        } else {
            [0.0; 3]
        }
    };
    let (rx, ry, rz) = (blk(R), blk(R + 1), blk(R + 2));
    let (dvx, rest) = dv.split_at_mut(n);
    let (dvy, dvz) = rest.split_at_mut(n);
    {
        // interior nodes 1..m: plain loop over slices of length m - 1
        let len = m - 1;
        let (plx, phx) = (&px[..len], &px[1..m]);
        let (ply, phy) = (&py[..len], &py[1..m]);
        let (plz, phz) = (&pz[..len], &pz[1..m]);
        let im = &p.inv_m[1..m];
        let (rx, ry, rz) = (&rx[1..m], &ry[1..m], &rz[1..m]);
        let (ox, oy, oz) = (&mut dvx[1..m], &mut dvy[1..m], &mut dvz[1..m]);
        for i in 0..len {
            let g = grav(rx[i], ry[i], rz[i]);
            let w = im[i];
            ox[i] = (phx[i] - plx[i]) * w + g[0];
            oy[i] = (phy[i] - ply[i]) * w + g[1];
            oz[i] = (phz[i] - plz[i]) * w + g[2];
        }
    }
    // End nodes: node 0 feels P_0, node m feels -P_{m-1}; a fixed end has dv = 0 (and
    // dr = 0, which `stage` applies).
    for (e, i, f) in [
        (0usize, 0usize, [px[0], py[0], pz[0]]),
        (1, m, [-px[m - 1], -py[m - 1], -pz[m - 1]]),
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

/// The right-hand side of [`Continuum`](super::Continuum)'s 3-point fast path (`rhs_three`) at `x` (block
/// layout), the same operations in the same order: P = N chi / eta at every node, then
/// the interior rows (central differences) and the two SBP-SAT boundary rows.
#[inline(always)]
fn kernel_three<const GRAV: bool>(
    p: &FastParams,
    q: &ThreeParams,
    mu: f64,
    x: &[f64],
    kd: &mut [f64],
    pf: &mut [f64],
) {
    let n = p.n;
    let ea = p.ea;
    let (h, hr) = (q.h, q.hr);
    let blk = |b: usize| &x[b * n..(b + 1) * n];
    let (dv, dc) = kd[..6 * n].split_at_mut(3 * n);
    let (px, rest) = pf[..3 * n].split_at_mut(n);
    let (py, pz) = rest.split_at_mut(n);
    {
        let (cx, cy, cz) = (blk(C), &blk(C + 1)[..n], &blk(C + 2)[..n]);
        let (px, py, pz) = (&mut px[..n], &mut py[..n], &mut pz[..n]);
        for i in 0..n {
            let (c0, c1, c2) = (cx[i], cy[i], cz[i]);
            let eta = (c0 * c0 + c1 * c1 + c2 * c2).sqrt();
            let nn = ea * (eta - 1.0);
            let k = nn / eta;
            px[i] = k * c0;
            py[i] = k * c1;
            pz[i] = k * c2;
        }
    }
    let grav = |rx: f64, ry: f64, rz: f64| -> [f64; 3] {
        if GRAV {
            point_gravity(mu, [rx, ry, rz])
        } else {
            [0.0; 3]
        }
    };
    let (rx, ry, rz) = (blk(R), blk(R + 1), blk(R + 2));
    let (vx, vy, vz) = (blk(V), blk(V + 1), blk(V + 2));
    let (dvx, rest) = dv.split_at_mut(n);
    let (dvy, dvz) = rest.split_at_mut(n);
    let (dcx, rest) = dc.split_at_mut(n);
    let (dcy, dcz) = rest.split_at_mut(n);
    {
        // interior nodes 1..n-1: slices of length n - 2 (lo = i - 1, mid = i, hi = i + 1)
        let len = n - 2;
        let lo = 0..len;
        let mid = 1..n - 1;
        let hi = 2..n;
        let (plx, phx) = (&px[lo.clone()], &px[hi.clone()]);
        let (ply, phy) = (&py[lo.clone()], &py[hi.clone()]);
        let (plz, phz) = (&pz[lo.clone()], &pz[hi.clone()]);
        let (vlx, vhx) = (&vx[lo.clone()], &vx[hi.clone()]);
        let (vly, vhy) = (&vy[lo.clone()], &vy[hi.clone()]);
        let (vlz, vhz) = (&vz[lo], &vz[hi]);
        let (rx, ry, rz) = (&rx[mid.clone()], &ry[mid.clone()], &rz[mid.clone()]);
        let (ox, oy, oz) = (
            &mut dvx[mid.clone()],
            &mut dvy[mid.clone()],
            &mut dvz[mid.clone()],
        );
        let (cx, cy, cz) = (&mut dcx[mid.clone()], &mut dcy[mid.clone()], &mut dcz[mid]);
        for i in 0..len {
            let g = grav(rx[i], ry[i], rz[i]);
            ox[i] = (phx[i] - plx[i]) * hr + g[0];
            oy[i] = (phy[i] - ply[i]) * hr + g[1];
            oz[i] = (phz[i] - plz[i]) * hr + g[2];
            cx[i] = (vhx[i] - vlx[i]) * h;
            cy[i] = (vhy[i] - vly[i]) * h;
            cz[i] = (vhz[i] - vlz[i]) * h;
        }
    }
    // Boundary rows: one-sided D (SBP), the end bodies as SAT rows.
    for (e, i, j, sign) in [(0usize, 0usize, 1usize, 1.0), (1, n - 1, n - 2, -1.0)] {
        let g = grav(rx[i], ry[i], rz[i]);
        let (mt, share) = (q.mt[e], q.share[e]);
        let inv = p.inv_ds * sign;
        let pi = [px[i], py[i], pz[i]];
        let pj = [px[j], py[j], pz[j]];
        let vi = [vx[i], vy[i], vz[i]];
        let vj = [vx[j], vy[j], vz[j]];
        let mut d = [0.0; 3];
        let mut c = [0.0; 3];
        for k in 0..3 {
            c[k] = (vj[k] - vi[k]) * inv;
            let dp = (pj[k] - pi[k]) * inv;
            d[k] = if p.fixed[e] {
                0.0
            } else {
                (share * dp + sign * pi[k]) / mt + g[k]
            };
        }
        dvx[i] = d[0];
        dvy[i] = d[1];
        dvz[i] = d[2];
        dcx[i] = c[0];
        dcy[i] = c[1];
        dcz[i] = c[2];
    }
}
