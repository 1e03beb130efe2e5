//! Staggered r-v-chi continuum tether (issue 8 §2): the report's state (eqs. 17-18: r, v
//! and chi = dr/ds) on a staggered grid, which has no odd-even null space.
//!
//! Grid: positions r_i and velocities v_i on the n nodes s_i = i ds; the stretch vector
//! chi_j, the strain eta_j - 1 = |chi_j| - 1 and the tension N_j on the n - 1 segment
//! midpoints s_{j+1/2}. The equations are the report's, differenced on that grid:
//! - dr_i/dt = v_i,
//! - dchi_j/dt = (v_{j+1} - v_j) / ds                  (eq. 17: d chi/dt = dv/ds),
//! - M_i dv_i/dt = P_i - P_{i-1} + M_i g(r_i),          (eq. 8b, integrated over a cell)
//!
//! with P_j = N_j chi_j / eta_j (eq. 11), N_j = EA (eta_j - 1 + c d(eta_j)/dt) (eqs. 12,
//! 5-1), M_i = rho A ds (interior), rho A ds / 2 + m_body at an end (+ design-node masses).
//! At the ends P_{-1} = P_{n-1} = 0: the end body carries half a cell of tether and feels
//! only the tension of its segment (BC 1b/1c). That closure conserves the discrete energy
//! E = sum_i M_i |v_i|^2 / 2 + sum_j ds EA (eta_j - 1)^2 / 2 exactly in continuous time:
//! dE/dt = sum_i v_i . (P_i - P_{i-1}) + sum_j P_j . (v_{j+1} - v_j) = 0 (summation by parts,
//! the telescoping sum leaves P_{n-1} . v_{n-1} - P_{-1} . v_0 = 0). `Fixed` ends have
//! v = 0, dv/dt = 0.
//!
//! Why no odd-even mode: the collocated scheme's central D annihilates (-1)^i, so r can
//! zig-zag against chi at no energy cost; here the one-cell difference (v_{j+1} - v_j)/ds
//! sees every mode, and chi_j - (r_{j+1} - r_j)/ds is an exact invariant of the semi-discrete
//! system (both have the same time derivative) and, the maps being linear in v, of every
//! Runge-Kutta method: started compatible, it stays compatible to round-off
//! ([`TetherSystem::compatibility_residual`] measures it).
//!
//! Relation to the bead-spring model of section 1.3: with a compatible start this is the
//! same semi-discrete system as the lumped-mass chain with these node masses (the chain's
//! tension EA(l_j/ds - 1) is N_j with eta_j = l_j/ds); it differs in carrying chi as the
//! report does, which keeps the report's strain state, and in round-off. The cross-check
//! against [`super::BeadSpring`] is therefore a test of the implementation (agreement to
//! round-off), and its convergence under refinement is that of the chain.
//!
//! State layout (node-major, so the Jacobian is banded for BDF): node i holds
//! `[r(3), v(3), chi_i(3)]` at `9i..9i+9`, chi_i being segment i's (i < n - 1); the last
//! node's chi slot is unused and stays 0.
//!
//! Not here (validated): bending (needs curvature at nodes: use `Continuum`), reeling.

use super::bead::{lumped_carriers, lumped_masses};
use super::continuum::TetherParams;
use super::fast::{fast_force, FastParams, FastRk4, NotFast};
use super::force::{point_gravity, Carrier, Eval, StateView};
use super::init::InitialLayout;
use super::system::{TensionLocation, TetherSystem};
use super::ForceModel;
use crate::integrate::OdeSystem;

/// Staggered r-v-chi continuum tether (see the module docs).
#[derive(Clone, Debug)]
pub struct Staggered<F: ForceModel> {
    n: usize,
    length: f64,
    ds: f64,
    inv_ds: f64,
    ea: f64,
    ea_c: f64,
    rho_a: f64,
    slack: bool,
    fixed: [bool; 2],
    force: F,
    masses: Vec<f64>,
    inv_m: Vec<f64>,
    carriers: Vec<Carrier>,
    /// Segment force vectors P_j, n - 1.
    p: Vec<[f64; 3]>,
}

impl<F: ForceModel> Staggered<F> {
    /// Build the model (`p.ei` must be 0 and `p.reel_rates_m_s` zero: validated upstream).
    pub fn new(p: &TetherParams, force: F) -> Self {
        let n = p.nodes;
        let ds = p.length_m / (n - 1) as f64;
        let (masses, inv_m, fixed) = lumped_masses(p);
        Self {
            n,
            length: p.length_m,
            ds,
            inv_ds: 1.0 / ds,
            ea: p.ea,
            ea_c: p.ea * p.damping_c,
            rho_a: p.rho_a,
            slack: p.slack,
            fixed,
            force,
            masses,
            inv_m,
            carriers: lumped_carriers(p),
            p: vec![[0.0; 3]; n - 1],
        }
    }

    /// Node spacing ds, m.
    pub fn ds(&self) -> f64 {
        self.ds
    }

    /// What the fused fixed-step RK4 path ([`super::fast`]) needs: `None` unless the
    /// model is one it integrates with the same operations as [`OdeSystem::rhs`] (no
    /// damping, no slack, and a force that is zero or exactly point gravity); the error
    /// names the first thing it cannot carry.
    pub(crate) fn fast_params(&self) -> Result<FastParams, NotFast> {
        let grav = fast_force(&self.force)?;
        let why = [
            (self.ea_c != 0.0, NotFast::Damping),
            (self.slack, NotFast::Slack),
            (self.n < 3, NotFast::FewNodes),
        ];
        if let Some((_, w)) = why.into_iter().find(|(b, _)| *b) {
            return Err(w);
        }
        Ok(FastParams {
            n: self.n,
            inv_ds: self.inv_ds,
            ea: self.ea,
            inv_m: self.inv_m.clone(),
            mu: grav,
            fixed: self.fixed,
            three: None,
        })
    }

    /// Tension N_j of segment j from its chi (and, with damping, chi_dot).
    #[inline(always)]
    fn tension(&self, c: [f64; 3], cdot: [f64; 3]) -> (f64, f64) {
        let eta = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        let mut nn = self.ea * (eta - 1.0);
        if self.ea_c != 0.0 {
            nn += self.ea_c * (c[0] * cdot[0] + c[1] * cdot[1] + c[2] * cdot[2]) / eta;
        }
        if self.slack && nn < 0.0 {
            nn = 0.0;
        }
        (nn, eta)
    }
}

impl<F: ForceModel> OdeSystem for Staggered<F> {
    fn dim(&self) -> usize {
        9 * self.n
    }

    /// Two passes (issue 9 "Kernel"): segments (chi_dot and P, the sqrt/div of each
    /// segment in one loop over node pairs), then nodes (dr, dv with point gravity inlined
    /// when the force is exactly [`PointGravity`](super::PointGravity)). Slices sized up
    /// front so the loops carry no bounds checks.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.n;
        let m = n - 1;
        let inv_ds = self.inv_ds;
        let (ea, ea_c, slack) = (self.ea, self.ea_c, self.slack);
        let y = &y[..9 * n];
        let dy = &mut dy[..9 * n];
        let p = &mut self.p[..m];
        // Pass 1, segments j (nodes j, j+1): chi_dot_j = (v_{j+1} - v_j)/ds into dy's chi
        // slot of node j, P_j = N_j chi_j / eta_j.
        for j in 0..m {
            let a = &y[9 * j..9 * j + 15];
            let (cx, cy, cz) = (a[6], a[7], a[8]);
            let dc = [
                (a[12] - a[3]) * inv_ds,
                (a[13] - a[4]) * inv_ds,
                (a[14] - a[5]) * inv_ds,
            ];
            let d = &mut dy[9 * j + 6..9 * j + 9];
            d[0] = dc[0];
            d[1] = dc[1];
            d[2] = dc[2];
            let eta = (cx * cx + cy * cy + cz * cz).sqrt();
            let mut nn = ea * (eta - 1.0);
            if ea_c != 0.0 {
                nn += ea_c * (cx * dc[0] + cy * dc[1] + cz * dc[2]) / eta;
            }
            if slack && nn < 0.0 {
                nn = 0.0;
            }
            let k = nn / eta;
            p[j] = [k * cx, k * cy, k * cz];
        }
        dy[9 * m + 6..9 * m + 9].fill(0.0);
        // Pass 2, nodes: dr = v, dv = (P_i - P_{i-1}) / M_i + g(r_i).
        let view = StateView::staggered(t, y, &self.carriers);
        let ev = Eval::new(&self.force, &view);
        let point_mu = match ev {
            Eval::Point(mu) => Some(mu),
            _ => None,
        };
        let p = &self.p[..m];
        let inv_m = &self.inv_m[..n];
        let mut node = |i: usize, f: [f64; 3]| {
            let s = &y[9 * i..9 * i + 9];
            let g = ev.at(&view, i);
            let d = &mut dy[9 * i..9 * i + 6];
            let im = inv_m[i];
            d[0] = s[3];
            d[1] = s[4];
            d[2] = s[5];
            d[3] = f[0] * im + g[0];
            d[4] = f[1] * im + g[1];
            d[5] = f[2] * im + g[2];
        };
        node(0, p[0]);
        let l = p[m - 1];
        node(m, [-l[0], -l[1], -l[2]]);
        if let Some(mu) = point_mu {
            // interior nodes, point gravity: the common case, without per-node branches
            for i in 1..m {
                let (a, b) = (p[i - 1], p[i]);
                let s = &y[9 * i..9 * i + 9];
                let g = point_gravity(mu, [s[0], s[1], s[2]]);
                let d = &mut dy[9 * i..9 * i + 6];
                let im = inv_m[i];
                d[0] = s[3];
                d[1] = s[4];
                d[2] = s[5];
                d[3] = (b[0] - a[0]) * im + g[0];
                d[4] = (b[1] - a[1]) * im + g[1];
                d[5] = (b[2] - a[2]) * im + g[2];
            }
        } else {
            for i in 1..m {
                let (a, b) = (p[i - 1], p[i]);
                node(i, [b[0] - a[0], b[1] - a[1], b[2] - a[2]]);
            }
        }
        for (k, i) in [(0usize, 0usize), (1, m)] {
            if self.fixed[k] {
                dy[9 * i..9 * i + 6].fill(0.0);
            }
        }
    }

    fn bandwidth(&self) -> Option<(usize, usize)> {
        // dv_i couples chi_{i-1}, chi_i (and with damping v_{i-1}, v_{i+1}); chi_j couples
        // v_j, v_{j+1}: within one node of each other.
        let hops = if self.ea_c != 0.0 { 2 } else { 1 };
        let b = 9 * hops + 8;
        Some((b, b))
    }
}

impl<F: ForceModel> TetherSystem for Staggered<F> {
    type Force = F;
    fn nodes(&self) -> usize {
        self.n
    }
    fn dof_per_node(&self) -> usize {
        9
    }
    fn length(&self) -> f64 {
        self.length
    }
    fn node_masses(&self) -> &[f64] {
        &self.masses
    }
    fn carriers(&self) -> &[Carrier] {
        &self.carriers
    }
    fn force(&self) -> &F {
        &self.force
    }
    fn ea_rho_a(&self) -> (f64, f64) {
        (self.ea, self.rho_a)
    }
    /// Node r, v from the layout; chi_j = (r_{j+1} - r_j)/ds, the compatible stretch of
    /// each segment (so chi - r' = 0 holds from the start).
    fn state_from(&self, l: &InitialLayout) -> Vec<f64> {
        let n = self.n;
        let mut y = vec![0.0; 9 * n];
        for i in 0..n {
            y[9 * i..9 * i + 3].copy_from_slice(&l.r[i]);
            y[9 * i + 3..9 * i + 6].copy_from_slice(&l.v[i]);
            if i + 1 < n {
                for k in 0..3 {
                    y[9 * i + 6 + k] = (l.r[i + 1][k] - l.r[i][k]) * self.inv_ds;
                }
            }
        }
        y
    }
    fn elastic_energy(&self, y: &[f64]) -> f64 {
        let mut e = 0.0;
        for j in 0..self.n - 1 {
            let c = &y[9 * j + 6..9 * j + 9];
            let mut eps = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() - 1.0;
            if self.slack && eps < 0.0 {
                eps = 0.0;
            }
            e += self.ds * 0.5 * self.ea * eps * eps;
        }
        e
    }
    /// N_j on the segments, damping included (the tension the right-hand side integrates).
    fn tensions(&self, y: &[f64], out: &mut Vec<f64>) -> TensionLocation {
        out.clear();
        for j in 0..self.n - 1 {
            let c = [y[9 * j + 6], y[9 * j + 7], y[9 * j + 8]];
            let mut cd = [0.0; 3];
            for k in 0..3 {
                cd[k] = (y[9 * j + 12 + k] - y[9 * j + 3 + k]) * self.inv_ds;
            }
            out.push(self.tension(c, cd).0);
        }
        TensionLocation::Segments
    }
    /// max_j |(r_{j+1} - r_j)/ds - chi_j|: an invariant here, so round-off only.
    fn compatibility_residual(&self, y: &[f64]) -> f64 {
        let mut worst: f64 = 0.0;
        for j in 0..self.n - 1 {
            let mut e2 = 0.0;
            for k in 0..3 {
                let d = (y[9 * j + 9 + k] - y[9 * j + k]) * self.inv_ds - y[9 * j + 6 + k];
                e2 += d * d;
            }
            worst = worst.max(e2.sqrt());
        }
        worst
    }
    fn max_strain(&self, y: &[f64]) -> (f64, usize) {
        let mut best = (f64::NEG_INFINITY, 0);
        for j in 0..self.n - 1 {
            let c = &y[9 * j + 6..9 * j + 9];
            let eps = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() - 1.0;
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

impl FastRk4 {
    /// The fused integrator for a staggered `model`, or `None` when the model is outside
    /// its scope (strain-rate damping, slack, or a force other than none / exact point
    /// gravity); [`FastRk4::try_new`] says which.
    pub fn new<F: ForceModel>(model: &Staggered<F>) -> Option<Self> {
        Self::try_new(model).ok()
    }

    /// As [`FastRk4::new`], with the reason when the model is outside the fused path.
    pub fn try_new<F: ForceModel>(model: &Staggered<F>) -> Result<Self, NotFast> {
        Ok(Self::with(model.fast_params()?))
    }
}
