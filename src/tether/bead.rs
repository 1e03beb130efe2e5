//! Bead-and-spring (lumped-mass) tether, section 1.3: n point masses joined by n-1 axial
//! springs of rest length ds, tension N_j = (EA/ds)(l_j - ds) + damping, i.e. Hooke's law on
//! the engineering strain of each segment (the report's k = EA/l). Used to cross-check the
//! continuum r-v-chi model; it also carries interior design nodes naturally.
//!
//! State (node-major): node i holds `[r(3), v(3)]` at `6i..6i+6`.
//! Masses: rho A ds per interior node, rho A ds/2 at each end, plus end-body and design-node
//! masses. Strain-rate damping (section 1.5): N = EA (eps + c deps/dt), deps/dt =
//! (dr . dv)/(l ds). Slack: N >= 0 if enabled. No bending (section 1.3 is axial-only).
//! Being a Hamiltonian N-body spring system when undamped, it conserves its discrete energy
//! exactly in continuous time, so its energy drift measures the integrator alone.

use super::continuum::TetherParams;
use super::force::{Carrier, Eval, StateView};
use super::init::InitialLayout;
use super::scenario::EndBody;
use super::system::{TensionLocation, TetherSystem};
use super::ForceModel;
use crate::integrate::OdeSystem;

/// Lumped node masses of a tether of `p.nodes` nodes: half a segment at each end, a whole
/// one inside, plus the end bodies and the design nodes' masses; also 1/m, and which ends
/// are fixed. Shared by the bead-spring and the staggered models.
pub(crate) fn lumped_masses(p: &TetherParams) -> (Vec<f64>, Vec<f64>, [bool; 2]) {
    let n = p.nodes;
    let ds = p.length_m / (n - 1) as f64;
    let mut masses = vec![p.rho_a * ds; n];
    masses[0] = 0.5 * p.rho_a * ds;
    masses[n - 1] = 0.5 * p.rho_a * ds;
    let mut fixed = [false; 2];
    for (k, (i, e)) in [(0, &p.end_0), (n - 1, &p.end_1)].into_iter().enumerate() {
        match e {
            EndBody::Mass(m) => masses[i] += m,
            EndBody::Fixed => fixed[k] = true,
        }
    }
    for &(i, m) in &p.design_nodes {
        masses[i] += m;
    }
    let inv_m = masses.iter().map(|m| 1.0 / m).collect();
    (masses, inv_m, fixed)
}

/// What each lumped node carries ([`lumped_masses`]'s split): half a segment of tether at
/// each end with the end body, a whole one inside with any design-node mass as its body.
pub(crate) fn lumped_carriers(p: &TetherParams) -> Vec<Carrier> {
    let n = p.nodes;
    let ds = p.length_m / (n - 1) as f64;
    let mut c = vec![Carrier::material(p.rho_a, ds); n];
    for (i, e) in [(0, &p.end_0), (n - 1, &p.end_1)] {
        let body = match e {
            EndBody::Mass(m) => *m,
            EndBody::Fixed => 0.0,
        };
        c[i] = Carrier::body_on(body, p.rho_a, 0.5 * ds);
    }
    for &(i, m) in &p.design_nodes {
        c[i].body_kg += m;
    }
    c
}

/// Bead-and-spring tether (see the module docs).
#[derive(Clone, Debug)]
pub struct BeadSpring<F: ForceModel> {
    n: usize,
    length: f64,
    ds: f64,
    ea: f64,
    ea_c: f64,
    rho_a: f64,
    slack: bool,
    fixed: [bool; 2],
    force: F,
    masses: Vec<f64>,
    inv_m: Vec<f64>,
    carriers: Vec<Carrier>,
    seg: Vec<[f64; 3]>,
}

impl<F: ForceModel> BeadSpring<F> {
    /// Build the model from shared parameters (`p.ei` is ignored: no bending here).
    pub fn new(p: &TetherParams, force: F) -> Self {
        let n = p.nodes;
        let ds = p.length_m / (n - 1) as f64;
        let (masses, inv_m, fixed) = lumped_masses(p);
        Self {
            n,
            length: p.length_m,
            ds,
            ea: p.ea,
            ea_c: p.ea * p.damping_c,
            rho_a: p.rho_a,
            slack: p.slack,
            fixed,
            force,
            masses,
            inv_m,
            carriers: lumped_carriers(p),
            seg: vec![[0.0; 3]; n - 1],
        }
    }
}

impl<F: ForceModel> OdeSystem for BeadSpring<F> {
    fn dim(&self) -> usize {
        6 * self.n
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.n;
        let inv_ds = 1.0 / self.ds;
        // Segment force vectors N_j e_j.
        for j in 0..n - 1 {
            let a = &y[6 * j..6 * j + 6];
            let b = &y[6 * j + 6..6 * j + 12];
            let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let inv_l = 1.0 / l;
            let mut nn = self.ea * (l * inv_ds - 1.0);
            if self.ea_c != 0.0 {
                let dv = [b[3] - a[3], b[4] - a[4], b[5] - a[5]];
                nn += self.ea_c * (d[0] * dv[0] + d[1] * dv[1] + d[2] * dv[2]) * inv_l * inv_ds;
            }
            if self.slack && nn < 0.0 {
                nn = 0.0;
            }
            let k = nn * inv_l;
            self.seg[j] = [k * d[0], k * d[1], k * d[2]];
        }
        let view = StateView::beads(t, y, &self.carriers, self.ds);
        let ev = Eval::new(&self.force, &view);
        let zero = ev.is_zero();
        for i in 0..n {
            let s = &y[6 * i..6 * i + 6];
            let mut f = [0.0; 3];
            if i + 1 < n {
                let g = self.seg[i];
                f = [g[0], g[1], g[2]];
            }
            if i > 0 {
                let g = self.seg[i - 1];
                f = [f[0] - g[0], f[1] - g[1], f[2] - g[2]];
            }
            let im = self.inv_m[i];
            let mut a = [f[0] * im, f[1] * im, f[2] * im];
            if !zero {
                let g = ev.at(&view, i);
                a = [a[0] + g[0], a[1] + g[1], a[2] + g[2]];
            }
            let d = &mut dy[6 * i..6 * i + 6];
            d[0] = s[3];
            d[1] = s[4];
            d[2] = s[5];
            d[3] = a[0];
            d[4] = a[1];
            d[5] = a[2];
        }
        for (k, i) in [(0, 0), (1, n - 1)] {
            if self.fixed[k] {
                dy[6 * i..6 * i + 6].fill(0.0);
            }
        }
    }

    fn bandwidth(&self) -> Option<(usize, usize)> {
        Some((11, 11))
    }
}

impl<F: ForceModel> TetherSystem for BeadSpring<F> {
    type Force = F;
    fn nodes(&self) -> usize {
        self.n
    }
    fn dof_per_node(&self) -> usize {
        6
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
        let mut y = vec![0.0; 6 * self.n];
        for i in 0..self.n {
            y[6 * i..6 * i + 3].copy_from_slice(&l.r[i]);
            y[6 * i + 3..6 * i + 6].copy_from_slice(&l.v[i]);
        }
        y
    }
    fn elastic_energy(&self, y: &[f64]) -> f64 {
        let mut e = 0.0;
        for j in 0..self.n - 1 {
            let eps = seg_len(y, j) / self.ds - 1.0;
            if !(self.slack && eps < 0.0) {
                e += 0.5 * self.ea * eps * eps * self.ds;
            }
        }
        e
    }
    /// N_j = EA (eps_j + c d(eps_j)/dt): the tension the right-hand side integrates,
    /// damping included.
    fn tensions(&self, y: &[f64], out: &mut Vec<f64>) -> TensionLocation {
        out.clear();
        for j in 0..self.n - 1 {
            let l = seg_len(y, j);
            let mut nn = self.ea * (l / self.ds - 1.0);
            if self.ea_c != 0.0 {
                let (a, b) = (&y[6 * j..6 * j + 6], &y[6 * j + 6..6 * j + 12]);
                let mut ddv = 0.0;
                for k in 0..3 {
                    ddv += (b[k] - a[k]) * (b[3 + k] - a[3 + k]);
                }
                nn += self.ea_c * ddv / (l * self.ds);
            }
            if self.slack && nn < 0.0 {
                nn = 0.0;
            }
            out.push(nn);
        }
        TensionLocation::Segments
    }
    fn max_strain(&self, y: &[f64]) -> (f64, usize) {
        let mut best = (f64::NEG_INFINITY, 0);
        for j in 0..self.n - 1 {
            let eps = seg_len(y, j) / self.ds - 1.0;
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

fn seg_len(y: &[f64], j: usize) -> f64 {
    let d = [
        y[6 * j + 6] - y[6 * j],
        y[6 * j + 7] - y[6 * j + 1],
        y[6 * j + 8] - y[6 * j + 2],
    ];
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}
