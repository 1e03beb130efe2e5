//! The elastic continuum tether in state-space form (section 1.2.5.1.2, eqs. 17-18), with
//! strain-rate damping (section 1.5, eq. 5-1), optional slack, bending in the orbital plane
//! (section 1.2.5.2, eqs. 19-25, pinned ends) and end bodies as boundary conditions
//! (BC 1a-c). Spatial derivatives by the 3- or 5-point stencils of [`super::stencil`].
//!
//! State (node-major, so the Jacobian is banded): node i holds `[r(3), v(3), chi(3)]` at
//! `9i..9i+9`, with chi = dr/ds (s the material coordinate), and
//! - dr/dt = v,
//! - dchi/dt = D v                      (separability d2r/dsdt = d2r/dtds, eq. 17),
//! - rho A dv/dt = D P + rho A g(r)     (eq. 8b, P the internal force),
//!
//! where P = N chi/eta (eq. 11: P = N u, u = chi/eta), N = EA (eta - 1 + c d(eta)/dt)
//! (eqs. 12, 5-1, 5-2: d(eta)/dt = chi . chi_dot / eta), eta = |chi| (eq. 18b). Expanding
//! D(N chi/eta) by the product rule gives the report's eq. 18; we difference the flux P
//! itself (conservation form), which is the same PDE and keeps D's boundary rows simple.
//!
//! Bending (eqs. 19-25): we use the Euler-Bernoulli form M = EI r'' (eq. 21 with the
//! curvature vector chi' in place of kappa), shear Q = -M' (eq. 20b), so P = N u - (EI chi')'
//! and the bending load is -(EI r'')''. The report's eq. 24 carries extra factors of eta and
//! kappa' that differ from this by O(eps) (tether strains are <1 %); we take the simpler,
//! energy-consistent form and say so. Pinned ends (section 1.2.5.2.1): M = 0 at s = 0, L.
//! Applied to all three components (a round tether bends isotropically), so planar motion
//! stays planar and bending acts "in the orbital plane" there.
//!
//! End bodies: node 0 / n-1 *are* the end bodies. With mass m > 0, BC 1b/1c:
//! m a_0 = m g + P(0), m a_L = m g - P(L), where P at the end comes straight from the end
//! node's chi (no stencil needed: that is the merit of the r-v-chi partitioning). A zero
//! mass is a free end, N = 0: P at that node is set to 0 and the node obeys the PDE with the
//! one-sided D. `Fixed` ends have v = 0 and dv/dt = 0.

use super::fast::{fast_force, NotFast};
use super::force::{Carrier, Eval, StateView};
use super::init::InitialLayout;
use super::scenario::{EndBody, Stencil};
use super::stencil::apply;
use super::system::{TensionLocation, TetherSystem};
use super::ForceModel;
use crate::integrate::OdeSystem;

#[derive(Clone, Copy, Debug, PartialEq)]
enum End {
    Fixed,
    Free,
    Mass(f64),
}

impl From<&EndBody> for End {
    fn from(b: &EndBody) -> Self {
        match b {
            EndBody::Fixed => End::Fixed,
            EndBody::Mass(m) if *m == 0.0 => End::Free,
            EndBody::Mass(m) => End::Mass(*m),
        }
    }
}

/// P = N chi / eta with N = EA (eta - 1) (clamped at 0 with slack), in the operation
/// order of the general path (so the same bits).
#[inline(always)]
pub(crate) fn flux(ea: f64, slack: bool, c: [f64; 3]) -> [f64; 3] {
    let eta = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
    let nn = ea * (eta - 1.0);
    let nn = if slack && nn < 0.0 { 0.0 } else { nn };
    let k = nn / eta;
    [k * c[0], k * c[1], k * c[2]]
}

/// Continuum r-v-chi tether (see the module docs).
#[derive(Clone, Debug)]
pub struct Continuum<F: ForceModel> {
    n: usize,
    length: f64,
    ds: f64,
    inv_ds: f64,
    rho_a: f64,
    inv_rho_a: f64,
    ea: f64,
    ea_c: f64,
    ei: f64,
    slack: bool,
    stencil: Stencil,
    ends: [End; 2],
    force: F,
    masses: Vec<f64>,
    /// What each node carries (tether length w ds at rho A, the end body), for the forces.
    carriers: Vec<Carrier>,
    /// The same at the time of the last reeling right-hand side (ds changes with t).
    reel_carriers: Vec<Carrier>,
    /// The tether's SBP boundary share w ds of each end node, m (times rho A: its mass).
    share: [f64; 2],
    p: Vec<[f64; 3]>,
    m: Vec<[f64; 3]>,
    // Reeling (section 1.2.6): unstretched pay-out rates at end 0 / end 1, m/s.
    reel: [f64; 2],
    reeling: bool,
    end_mass0: [f64; 2],
    tmp_a: Vec<[f64; 3]>,
    tmp_b: Vec<[f64; 3]>,
}

/// Parameters shared by the discretisations.
#[derive(Clone, Debug)]
pub struct TetherParams {
    pub nodes: usize,
    pub length_m: f64,
    pub rho_a: f64,
    pub ea: f64,
    pub damping_c: f64,
    pub ei: f64,
    pub slack: bool,
    pub end_0: EndBody,
    pub end_1: EndBody,
    pub design_nodes: Vec<(usize, f64)>,
    /// Reel-out rates (unstretched m/s, negative = reel-in) at end 0 and end 1 (section
    /// 1.2.6); continuum only.
    pub reel_rates_m_s: [f64; 2],
}

impl<F: ForceModel> Continuum<F> {
    /// Build the model. `p.nodes >= 3` (3-point) or `>= 7` (5-point); validated upstream.
    pub fn new(p: &TetherParams, stencil: Stencil, force: F) -> Self {
        let n = p.nodes;
        let ds = p.length_m / (n - 1) as f64;
        let ends = [End::from(&p.end_0), End::from(&p.end_1)];
        let mut masses: Vec<f64> = (0..n)
            .map(|i| p.rho_a * ds * stencil.weight(i, n))
            .collect();
        for (k, e) in [(0, ends[0]), (n - 1, ends[1])] {
            if let End::Mass(m) = e {
                masses[k] += m;
            }
        }
        // (m_node - m_body) / rho A, as the boundary rows always computed it (w ds up to
        // round-off; kept in this form so results stay bit for bit)
        let share = [(0, ends[0]), (n - 1, ends[1])].map(|(i, e)| match e {
            End::Mass(m) => (masses[i] - m) * (1.0 / p.rho_a),
            _ => masses[i] * (1.0 / p.rho_a),
        });
        let mut carriers: Vec<Carrier> = (0..n)
            .map(|i| Carrier::material(p.rho_a, ds * stencil.weight(i, n)))
            .collect();
        for (k, i) in [(0, 0), (1, n - 1)] {
            carriers[i] = match ends[k] {
                End::Mass(m) => Carrier::body_on(m, p.rho_a, share[k]),
                _ => Carrier::material(p.rho_a, share[k]),
            };
        }
        Self {
            n,
            length: p.length_m,
            ds,
            inv_ds: 1.0 / ds,
            rho_a: p.rho_a,
            inv_rho_a: 1.0 / p.rho_a,
            ea: p.ea,
            ea_c: p.ea * p.damping_c,
            ei: p.ei,
            slack: p.slack,
            stencil,
            ends,
            force,
            masses,
            reel_carriers: carriers.clone(),
            carriers,
            share,
            p: vec![[0.0; 3]; n],
            m: vec![[0.0; 3]; n],
            reel: p.reel_rates_m_s,
            reeling: p.reel_rates_m_s != [0.0; 2],
            end_mass0: [p.end_0.inertia_kg(), p.end_1.inertia_kg()],
            tmp_a: vec![[0.0; 3]; n],
            tmp_b: vec![[0.0; 3]; n],
        }
    }

    /// Unstretched length at time t (constant reel rates): l = L0 + (rate_0 + rate_1) t.
    pub fn length_at(&self, t: f64) -> f64 {
        self.length + (self.reel[0] + self.reel[1]) * t
    }

    /// Mass of end body k at time t (it gains what it reels in): m_k - rho A rate_k t
    /// (infinite for a Fixed end, [`EndBody::inertia_kg`]).
    pub fn end_mass_at(&self, k: usize, t: f64) -> f64 {
        self.end_mass0[k] - self.rho_a * self.reel[k] * t
    }

    /// Reeling, section 1.2.6. The grid is fixed in xi = sigma / l(t) (sigma the unstretched
    /// arc length from end 0; Kohler's fixed-domain coordinate), and material moves through
    /// it: a material point has d(sigma)/dt = rate_0 (pay-out at end 0 pushes all material
    /// along), the grid point xi_i has d(sigma)/dt = xi_i l', so material passes the grid at
    /// c_i = rate_0 - xi_i (rate_0 + rate_1). With D/Dt the material derivative, the state
    /// (r, v = Dr/Dt, chi = dr/dsigma) on the grid obeys d/dt|_xi = D/Dt - c d/dsigma:
    ///   r' = v - c chi,   v' = D P / rho A + g - c D v,   chi' = D v - c D chi,
    /// with D built on ds(t) = l(t)/(n-1). Strain rate for damping: chi . D v / eta.
    ///
    /// End bodies with mass flow (the reeling BCs of Fig. 1.2.5.1.3-2): the end node carries
    /// the *material* at the exit point, which moves relative to its body at rate_0 chi_0
    /// (end 0) or -rate_1 chi_L (end 1); so v_body = v_0 - rate_0 chi_0. The body ejects
    /// (or swallows) tether mass rho A |rate| per second at that relative velocity, so besides
    /// tension and gravity it feels the recoil -rho A rate_0^2 chi_0 (end 0), +rho A rate_1^2
    /// chi_L (end 1): a deployer "sees" N - rho A rate^2, the classical dynamic tension.
    /// Its mass changes by -rho A rate. As in the fixed-length rows, the SBP boundary share
    /// w ds rho A is lumped with the body (O(ds)):
    ///   (m_b + w ds rho A) a_b = w ds (D P)_0 + P_0 - rho A rate_0^2 chi_0 + (..) g,
    ///   v_0' = a_b + rate_0 chi_0'  (constant rates).
    /// Reeling ends must be massive bodies (validated); the other end may be anything.
    fn rhs_reel(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.n;
        let st = self.stencil;
        let l = self.length_at(t);
        let ds = l / (n - 1) as f64;
        let inv_ds = 1.0 / ds;
        let (r0, r1) = (self.reel[0], self.reel[1]);
        let lr = r0 + r1;
        {
            let a = &mut self.tmp_a;
            apply(
                st,
                n,
                inv_ds,
                |i| [y[9 * i + 3], y[9 * i + 4], y[9 * i + 5]],
                |i, d| a[i] = d,
            );
            let b = &mut self.tmp_b;
            apply(
                st,
                n,
                inv_ds,
                |i| [y[9 * i + 6], y[9 * i + 7], y[9 * i + 8]],
                |i, d| b[i] = d,
            );
        }
        let (ea, ea_c, slack) = (self.ea, self.ea_c, self.slack);
        for (i, p) in self.p.iter_mut().enumerate() {
            let c = &y[9 * i + 6..9 * i + 9];
            let eta = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            let mut nn = ea * (eta - 1.0);
            if ea_c != 0.0 {
                let a = self.tmp_a[i];
                nn += ea_c * (c[0] * a[0] + c[1] * a[1] + c[2] * a[2]) / eta;
            }
            if slack && nn < 0.0 {
                nn = 0.0;
            }
            *p = [nn / eta * c[0], nn / eta * c[1], nn / eta * c[2]];
        }
        {
            let p = &self.p;
            let m = &mut self.m;
            apply(st, n, inv_ds, |i| p[i], |i, d| m[i] = d);
        }
        let mut carriers = std::mem::take(&mut self.reel_carriers);
        self.reel_carriers_at(t, &mut carriers);
        let view = StateView::collocated(t, y, &carriers);
        let ev = Eval::new(&self.force, &view);
        for i in 0..n {
            let xi = i as f64 / (n - 1) as f64;
            let c = r0 - xi * lr;
            let k = 9 * i;
            let s = &y[k..k + 9];
            let g = ev.at(&view, i);
            for q in 0..3 {
                dy[k + q] = s[3 + q] - c * s[6 + q];
                dy[k + 3 + q] = self.m[i][q] * self.inv_rho_a + g[q] - c * self.tmp_a[i][q];
                dy[k + 6 + q] = self.tmp_a[i][q] - c * self.tmp_b[i][q];
            }
        }
        for (e, i, sign, rate, kb) in [
            (self.ends[0], 0usize, 1.0, r0, 0usize),
            (self.ends[1], n - 1, -1.0, -r1, 1usize),
        ] {
            let k = 9 * i;
            match e {
                End::Fixed => {
                    for d in &mut dy[k..k + 6] {
                        *d = 0.0;
                    }
                }
                End::Free | End::Mass(_) => {
                    let share = self.stencil.weight(i, n) * ds * self.rho_a;
                    let mt = self.end_mass_at(kb, t) + share;
                    let s = &y[k..k + 9];
                    let g = ev.at(&view, i);
                    let p = self.p[i];
                    for q in 0..3 {
                        let recoil = -sign * self.rho_a * rate * rate * s[6 + q];
                        let ab =
                            (share * self.m[i][q] / self.rho_a + sign * p[q] + recoil) / mt + g[q];
                        // material at the exit moves with the body plus rate chi
                        dy[k + 3 + q] = ab + rate * dy[k + 6 + q];
                    }
                }
            }
        }
        self.reel_carriers = carriers;
    }

    /// The nodes' carriers at time `t` while reeling: w ds(t) of tether each, the end
    /// bodies with the mass they have at t.
    fn reel_carriers_at(&self, t: f64, out: &mut [Carrier]) {
        let n = self.n;
        let ds = self.length_at(t) / (n - 1) as f64;
        for (i, cr) in out.iter_mut().enumerate() {
            *cr = Carrier::material(self.rho_a, self.stencil.weight(i, n) * ds);
        }
        for (kb, i) in [(0usize, 0usize), (1, n - 1)] {
            if let End::Free | End::Mass(_) = self.ends[kb] {
                let share = out[i].length_m;
                out[i] = Carrier::body_on(self.end_mass_at(kb, t), self.rho_a, share);
            }
        }
    }

    /// Body velocity of end k (differs from the node's material velocity while reeling).
    fn body_velocity(&self, y: &[f64], k: usize) -> [f64; 3] {
        let (i, rate) = if k == 0 {
            (0, self.reel[0])
        } else {
            (self.n - 1, -self.reel[1])
        };
        let b = 9 * i;
        [
            y[b + 3] - rate * y[b + 6],
            y[b + 4] - rate * y[b + 7],
            y[b + 5] - rate * y[b + 8],
        ]
    }

    /// Node spacing ds, m.
    pub fn ds(&self) -> f64 {
        self.ds
    }

    /// The stencil in use.
    pub fn stencil(&self) -> Stencil {
        self.stencil
    }

    /// What the fused fixed-step RK4 path ([`super::fast`]) needs: `None` unless the
    /// model takes [`Continuum::rhs_three`]'s route without damping, slack or bending (and
    /// no reeling), with a force that is zero or exactly point gravity; the error names
    /// the first thing it cannot carry.
    pub(crate) fn fast_params(&self) -> Result<super::fast::FastParams, NotFast> {
        let mu = fast_force(&self.force)?;
        let why = [
            (self.reeling, NotFast::Reeling),
            (self.stencil != Stencil::Three, NotFast::FivePointStencil),
            (self.ei != 0.0, NotFast::Bending),
            (self.ea_c != 0.0, NotFast::Damping),
            (self.slack, NotFast::Slack),
            (self.n < 3, NotFast::FewNodes),
        ];
        if let Some((_, w)) = why.into_iter().find(|(b, _)| *b) {
            return Err(w);
        }
        let h = 0.5 * self.inv_ds;
        Ok(super::fast::FastParams {
            n: self.n,
            inv_ds: self.inv_ds,
            ea: self.ea,
            inv_m: Vec::new(),
            mu,
            fixed: [self.ends[0] == End::Fixed, self.ends[1] == End::Fixed],
            three: Some(super::fast::ThreeParams {
                h,
                hr: h * self.inv_rho_a,
                mt: [self.masses[0], self.masses[self.n - 1]],
                share: self.share,
            }),
        })
    }
}

impl<F: ForceModel> Continuum<F> {
    /// Fast path of [`OdeSystem::rhs`] for the 3-point stencil without damping or bending
    /// (the RMA / Monte Carlo configuration): the same equations and the same floating-point
    /// operations as [`Continuum::rhs_general`] (`tests/tether_model.rs` checks them to the
    /// bit), in two fused passes. Pass 1 (P = N chi/eta, eqs. 11-12) reads the nodes as one
    /// 9-strided interleave group, which LLVM vectorises (sqrtpd/divpd); pass 2 writes the
    /// rows with point gravity inlined (no `ForcePoint` built when the force is exactly
    /// [`PointGravity`](super::PointGravity)). Measured alternatives (benches/tether.rs,
    /// issue 9 "Kernel"): a structure-of-arrays scratch with gravity in a vectorised pass of
    /// its own was 18 % slower on this machine (the deinterleave and six output streams
    /// cost more than the packed square roots save).
    fn rhs_three(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.n;
        let y = &y[..9 * n];
        let dy = &mut dy[..9 * n];
        let (ea, slack) = (self.ea, self.slack);
        for (p, s) in self.p.iter_mut().zip(y.chunks_exact(9)) {
            *p = flux(ea, slack, [s[6], s[7], s[8]]);
        }
        let h = 0.5 * self.inv_ds;
        let hr = h * self.inv_rho_a;
        let view = StateView::collocated(t, y, &self.carriers);
        let ev = Eval::new(&self.force, &view);
        let p = &self.p[..n];
        for i in 1..n - 1 {
            let w = &y[9 * (i - 1)..9 * (i + 2)];
            let d = &mut dy[9 * i..9 * i + 9];
            let (pm, pp) = (p[i - 1], p[i + 1]);
            let g = ev.at(&view, i);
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
        // Boundary rows: D = one-sided (SBP), end bodies as SAT rows (see `rhs_general`).
        for (e, i, j, sign) in [
            (self.ends[0], 0usize, 1usize, 1.0),
            (self.ends[1], n - 1, n - 2, -1.0),
        ] {
            let (k, kj) = (9 * i, 9 * j);
            let g = ev.at(&view, i);
            let mt = self.masses[i];
            let share = self.share[usize::from(i != 0)];
            let inv = self.inv_ds * sign;
            for c in 0..3 {
                dy[k + c] = y[k + 3 + c];
                dy[k + 6 + c] = (y[kj + 3 + c] - y[k + 3 + c]) * inv;
                let dp = (p[j][c] - p[i][c]) * inv;
                dy[k + 3 + c] = match e {
                    End::Fixed => 0.0,
                    _ => (share * dp + sign * p[i][c]) / mt + g[c],
                };
                if e == End::Fixed {
                    dy[k + c] = 0.0;
                }
            }
        }
    }

    /// The general right-hand side (any stencil, damping, bending). [`OdeSystem::rhs`] uses a
    /// fused fast path for the plain 3-point case; this is public so tests can check the two
    /// agree.
    pub fn rhs_general(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.n;
        let st = self.stencil;
        let inv_ds = self.inv_ds;
        // dr/dt = v
        for (d, s) in dy.chunks_exact_mut(9).zip(y.chunks_exact(9)) {
            d[0] = s[3];
            d[1] = s[4];
            d[2] = s[5];
        }
        // dchi/dt = D v  (eq. 17, third row)
        {
            let dyc = &mut *dy;
            apply(
                st,
                n,
                inv_ds,
                |i| [y[9 * i + 3], y[9 * i + 4], y[9 * i + 5]],
                |i, d| {
                    dyc[9 * i + 6] = d[0];
                    dyc[9 * i + 7] = d[1];
                    dyc[9 * i + 8] = d[2];
                },
            );
        }
        // P = N chi / eta  (eqs. 11, 12, 5-1, 5-2)
        let (ea, ea_c, slack) = (self.ea, self.ea_c, self.slack);
        for ((p, s), d) in self
            .p
            .iter_mut()
            .zip(y.chunks_exact(9))
            .zip(dy.chunks_exact(9))
        {
            let (cx, cy, cz) = (s[6], s[7], s[8]);
            let eta = (cx * cx + cy * cy + cz * cz).sqrt();
            let inv_eta = 1.0 / eta;
            let mut nn = ea * (eta - 1.0);
            if ea_c != 0.0 {
                nn += ea_c * (cx * d[6] + cy * d[7] + cz * d[8]) * inv_eta;
            }
            if slack && nn < 0.0 {
                nn = 0.0;
            }
            let k = nn * inv_eta;
            *p = [k * cx, k * cy, k * cz];
        }
        // Bending: P -= D(EI D chi), pinned ends M = 0 (eqs. 20-22, 24).
        if self.ei > 0.0 {
            let ei = self.ei;
            let m = &mut self.m;
            apply(
                st,
                n,
                inv_ds,
                |i| [y[9 * i + 6], y[9 * i + 7], y[9 * i + 8]],
                |i, d| {
                    m[i] = [ei * d[0], ei * d[1], ei * d[2]];
                },
            );
            m[0] = [0.0; 3];
            m[n - 1] = [0.0; 3];
            let m = &self.m;
            let p = &mut self.p;
            // Shear -(EI r'')' added to the flux: P = N u + Q v (eq. 19a, 20b).
            apply(
                st,
                n,
                inv_ds,
                |i| m[i],
                |i, d| {
                    p[i][0] -= d[0];
                    p[i][1] -= d[1];
                    p[i][2] -= d[2];
                },
            );
        }
        // rho A dv/dt = D P + rho A g
        {
            let p = &self.p;
            let inv_rho_a = self.inv_rho_a;
            let dyc = &mut *dy;
            apply(
                st,
                n,
                inv_ds,
                |i| p[i],
                |i, d| {
                    dyc[9 * i + 3] = d[0] * inv_rho_a;
                    dyc[9 * i + 4] = d[1] * inv_rho_a;
                    dyc[9 * i + 5] = d[2] * inv_rho_a;
                },
            );
        }
        // End bodies (BC 1a-c) as SBP-SAT boundary rows: the end node carries the body mass
        // m plus the tether's boundary share w ds rho A (w the SBP norm weight), and
        //   (m + w ds rho A) a_0 = w ds (D P)_0 + P_0 + (m + w ds rho A) g,
        //   (m + w ds rho A) a_L = w ds (D P)_L - P_L + (m + w ds rho A) g.
        // With m = 0 this is the weak (SAT) form of the free-end condition N = 0.
        for (e, i, sign) in [(self.ends[0], 0usize, 1.0), (self.ends[1], n - 1, -1.0)] {
            if let End::Free | End::Mass(_) = e {
                let k = 9 * i;
                let mt = self.masses[i];
                let share = self.share[usize::from(i != 0)];
                // dy holds (D P)/(rho A); share * rho A * that = w ds (D P)
                let p = self.p[i];
                for c in 0..3 {
                    dy[k + 3 + c] = (share * self.rho_a * dy[k + 3 + c] + sign * p[c]) / mt;
                }
            }
        }
        let view = StateView::collocated(t, y, &self.carriers);
        let ev = Eval::new(&self.force, &view);
        if !ev.is_zero() {
            for (i, d) in dy.chunks_exact_mut(9).enumerate() {
                let g = ev.at(&view, i);
                d[3] += g[0];
                d[4] += g[1];
                d[5] += g[2];
            }
        }
        for (e, i) in [(self.ends[0], 0usize), (self.ends[1], n - 1)] {
            if e == End::Fixed {
                for d in &mut dy[9 * i..9 * i + 6] {
                    *d = 0.0;
                }
            }
        }
    }
}

impl<F: ForceModel> OdeSystem for Continuum<F> {
    fn dim(&self) -> usize {
        9 * self.n
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        if self.reeling {
            self.rhs_reel(t, y, dy);
            return;
        }
        if self.stencil == Stencil::Three && self.ei == 0.0 && self.ea_c == 0.0 {
            self.rhs_three(t, y, dy);
            return;
        }
        self.rhs_general(t, y, dy);
    }

    fn bandwidth(&self) -> Option<(usize, usize)> {
        // dv_i/dt uses P at nodes within `reach`; P_j uses chi_j and (damping) D v at j;
        // bending adds two more applications of D.
        let r = self.stencil.reach();
        let mut hops = 1;
        // chi_dot = D v and v_dot = D P(chi): one application of D between any two entries.
        if self.ea_c != 0.0 {
            hops += 1;
        }
        if self.ei > 0.0 {
            hops += 2;
        }
        let b = 9 * r * hops + 8;
        Some((b, b))
    }
}

impl<F: ForceModel> TetherSystem for Continuum<F> {
    type Force = F;
    fn set_time(&mut self, t: f64) {
        if !self.reeling {
            return;
        }
        let n = self.n;
        let l = self.length_at(t);
        self.ds = l / (n - 1) as f64;
        self.inv_ds = 1.0 / self.ds;
        for i in 0..n {
            self.masses[i] = self.rho_a * self.ds * self.stencil.weight(i, n);
        }
        for (k, i) in [(0usize, 0usize), (1, n - 1)] {
            if let End::Mass(_) | End::Free = self.ends[k] {
                self.masses[i] += self.end_mass_at(k, t);
            }
        }
        let mut carriers = std::mem::take(&mut self.carriers);
        self.reel_carriers_at(t, &mut carriers);
        self.carriers = carriers;
    }
    fn length_now(&self) -> f64 {
        self.ds * (self.n - 1) as f64
    }
    fn vel(&self, y: &[f64], i: usize) -> [f64; 3] {
        if self.reeling && (i == 0 || i == self.n - 1) {
            return self.body_velocity(y, usize::from(i != 0));
        }
        let k = 9 * i + 3;
        [y[k], y[k + 1], y[k + 2]]
    }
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
    fn state_from(&self, l: &InitialLayout) -> Vec<f64> {
        let mut y = vec![0.0; 9 * self.n];
        for i in 0..self.n {
            y[9 * i..9 * i + 3].copy_from_slice(&l.r[i]);
            y[9 * i + 3..9 * i + 6].copy_from_slice(&l.v[i]);
            y[9 * i + 6..9 * i + 9].copy_from_slice(&l.chi[i]);
        }
        y
    }
    fn elastic_energy(&self, y: &[f64]) -> f64 {
        let mut e = 0.0;
        let w = |i: usize| self.stencil.weight(i, self.n) * self.ds;
        for i in 0..self.n {
            let c = &y[9 * i + 6..9 * i + 9];
            let mut eps = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() - 1.0;
            if self.slack && eps < 0.0 {
                eps = 0.0;
            }
            e += w(i) * 0.5 * self.ea * eps * eps;
        }
        if self.ei > 0.0 {
            let mut k = vec![[0.0; 3]; self.n];
            apply(
                self.stencil,
                self.n,
                self.inv_ds,
                |i| [y[9 * i + 6], y[9 * i + 7], y[9 * i + 8]],
                |i, d| {
                    k[i] = d;
                },
            );
            for (i, d) in k.iter().enumerate() {
                e += w(i) * 0.5 * self.ei * (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            }
        }
        e
    }
    /// N = EA (eta - 1 + c d(eta)/dt), d(eta)/dt = chi . (D v) / eta: the tension the
    /// right-hand side integrates, damping included (`rhs_general`'s P = N chi / eta).
    fn tensions(&self, y: &[f64], out: &mut Vec<f64>) -> TensionLocation {
        out.clear();
        let mut dv = Vec::new();
        if self.ea_c != 0.0 {
            dv = vec![[0.0; 3]; self.n];
            apply(
                self.stencil,
                self.n,
                self.inv_ds,
                |i| [y[9 * i + 3], y[9 * i + 4], y[9 * i + 5]],
                |i, d| dv[i] = d,
            );
        }
        for i in 0..self.n {
            let c = &y[9 * i + 6..9 * i + 9];
            let eta = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            let mut nn = self.ea * (eta - 1.0);
            if let Some(d) = dv.get(i) {
                nn += self.ea_c * (c[0] * d[0] + c[1] * d[1] + c[2] * d[2]) / eta;
            }
            if self.slack && nn < 0.0 {
                nn = 0.0;
            }
            out.push(nn);
        }
        TensionLocation::Nodes
    }
    fn compatibility_residual(&self, y: &[f64]) -> f64 {
        // Compact (two-node) check: (r_{i+1} - r_i)/ds against (chi_i + chi_{i+1})/2. A
        // wide-stencil check (D r - chi) would be blind to the odd-even mode it must detect.
        let mut worst: f64 = 0.0;
        for i in 0..self.n - 1 {
            let (a, b) = (&y[9 * i..9 * i + 9], &y[9 * i + 9..9 * i + 18]);
            let mut e2 = 0.0;
            for k in 0..3 {
                let d = (b[k] - a[k]) * self.inv_ds - 0.5 * (a[6 + k] + b[6 + k]);
                e2 += d * d;
            }
            worst = worst.max(e2.sqrt());
        }
        worst
    }
    fn max_strain(&self, y: &[f64]) -> (f64, usize) {
        let mut best = (f64::NEG_INFINITY, 0);
        for i in 0..self.n {
            let c = &y[9 * i + 6..9 * i + 9];
            let eps = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() - 1.0;
            if eps.is_nan() {
                return (f64::NAN, i);
            }
            if eps > best.0 {
                best = (eps, i);
            }
        }
        best
    }
}

impl super::FastRk4 {
    /// The fused integrator for a collocated continuum `model` with the 3-point stencil
    /// (the report's scheme, `scenarios/rma.ron`), or `None` outside its scope (5-point
    /// stencil, damping, bending, slack, reeling, or a force other than none / exact point
    /// gravity); [`super::FastRk4::try_new_three`] says which.
    pub fn new_three<F: ForceModel>(model: &Continuum<F>) -> Option<Self> {
        Self::try_new_three(model).ok()
    }

    /// As [`super::FastRk4::new_three`], with the reason when the model is outside the
    /// fused path.
    pub fn try_new_three<F: ForceModel>(model: &Continuum<F>) -> Result<Self, NotFast> {
        Ok(Self::with(model.fast_params()?))
    }
}
