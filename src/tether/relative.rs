//! Rigid-body-relative formulation (report section 1.4): the tether state is carried as
//! the state of an "equivalent rigid tether" (same node masses at the same stations, 6 dof in
//! the plane: CM position/velocity, angle and rate; stored as 8 numbers with z) plus the
//! deflection of every node from its point on the rigid tether, d_i = r_i - p_i(t) with
//! p_i = r_c + xi_i u(theta), and its rate. That is the report's 3n+6 coordinates (eqs.
//! 4-1..4-16), with the deflections kept in base-frame axes (the report rotates them into
//! the tether frame for display; the dynamics are the same).
//!
//! Purpose, as in the report: the inertial state holds positions of ~1e7 m, so every step
//! rounds the elastic motion at ~1e-9 m; here the integrator accumulates deflections of
//! metres, so comparing the two measures the inertial formulation's round-off error.
//!
//! The dynamics of the deflections are those of the wrapped inertial model: d'' = a_i - p_i''
//! with a_i from the wrapped model's RHS (the same discretisation), and the reference obeys
//! [`RigidTether`]'s equations. Extra per-node state (chi of the continuum) is passed
//! through unchanged. The rigid states couple to every node, so the Jacobian is not banded.

use super::force::Carrier;
use super::init::InitialLayout;
use super::rigid::{rigid_state, RigidTether};
use super::system::{TensionLocation, TetherSystem};
use crate::integrate::OdeSystem;

/// A tether model `S` carried relative to an equivalent rigid tether (see module docs).
#[derive(Clone, Debug)]
pub struct RigidRelative<S: TetherSystem> {
    inner: S,
    rigid: RigidTether<S::Force>,
    dof: usize,
    buf_y: Vec<f64>,
    buf_dy: Vec<f64>,
    buf_r: Vec<f64>,
}

const R: usize = 8;

impl<S: TetherSystem> RigidRelative<S> {
    /// Wrap `inner`; the rigid reference uses `inner`'s node masses at the axial stations of
    /// `layout` (measured along the initial axis from the CM), the same carriers and the
    /// same force (`inner`'s).
    pub fn new(inner: S, layout: &InitialLayout) -> Self {
        let n = inner.nodes();
        let axis = unit(sub(layout.r[n - 1], layout.r[0]));
        let xi = layout
            .r
            .iter()
            .map(|r| dot(sub(*r, layout.cm), axis))
            .collect();
        let rigid = RigidTether::new(
            inner.node_masses().to_vec(),
            xi,
            inner.carriers().to_vec(),
            inner.force().clone(),
        );
        let dof = inner.dof_per_node();
        let dim = inner.dim();
        Self {
            inner,
            rigid,
            dof,
            buf_y: vec![0.0; dim],
            buf_dy: vec![0.0; dim],
            buf_r: vec![0.0; R],
        }
    }

    /// The wrapped inertial model.
    pub fn inner(&self) -> &S {
        &self.inner
    }

    /// Write the inertial state of `y` into `out`.
    pub fn to_inertial(&self, y: &[f64], out: &mut [f64]) {
        let n = self.inner.nodes();
        out.copy_from_slice(&y[R..]);
        for i in 0..n {
            let (p, pv) = self.rigid.point(&y[..R], i);
            let k = i * self.dof;
            for c in 0..3 {
                out[k + c] += p[c];
                out[k + 3 + c] += pv[c];
            }
        }
    }

    fn inertial(&self, y: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.inner.dim()];
        self.to_inertial(y, &mut out);
        out
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn unit(a: [f64; 3]) -> [f64; 3] {
    let l = dot(a, a).sqrt();
    [a[0] / l, a[1] / l, a[2] / l]
}

impl<S: TetherSystem> OdeSystem for RigidRelative<S> {
    fn dim(&self) -> usize {
        R + self.inner.dim()
    }

    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.inner.nodes();
        let mut yi = std::mem::take(&mut self.buf_y);
        let mut dyi = std::mem::take(&mut self.buf_dy);
        self.to_inertial(y, &mut yi);
        self.inner.rhs(t, &yi, &mut dyi);
        // reference body
        let mut dr = std::mem::take(&mut self.buf_r);
        self.rigid.rhs(t, &y[..R], &mut dr);
        dy[..R].copy_from_slice(&dr);
        // p_i'' = a_c + xi (theta'' u_perp - theta'^2 u)
        let (s, c) = libm::sincos(y[6]);
        let (w, al) = (y[7], dr[7]);
        for i in 0..n {
            let k = i * self.dof;
            let x = self.rigid.station(i);
            let pa = [
                dr[3] + x * (-al * s - w * w * c),
                dr[4] + x * (al * c - w * w * s),
                dr[5],
            ];
            for cc in 0..3 {
                dy[R + k + cc] = y[R + k + 3 + cc];
                dy[R + k + 3 + cc] = dyi[k + 3 + cc] - pa[cc];
            }
            for cc in 6..self.dof {
                dy[R + k + cc] = dyi[k + cc];
            }
        }
        self.buf_y = yi;
        self.buf_dy = dyi;
        self.buf_r = dr;
    }
}

impl<S: TetherSystem> TetherSystem for RigidRelative<S> {
    type Force = S::Force;
    fn set_time(&mut self, t: f64) {
        self.inner.set_time(t);
    }
    fn length_now(&self) -> f64 {
        self.inner.length_now()
    }
    fn nodes(&self) -> usize {
        self.inner.nodes()
    }
    fn dof_per_node(&self) -> usize {
        self.dof
    }
    fn length(&self) -> f64 {
        self.inner.length()
    }
    fn node_masses(&self) -> &[f64] {
        self.inner.node_masses()
    }
    fn carriers(&self) -> &[Carrier] {
        self.inner.carriers()
    }
    fn force(&self) -> &S::Force {
        self.inner.force()
    }
    fn ea_rho_a(&self) -> (f64, f64) {
        self.inner.ea_rho_a()
    }
    fn state_from(&self, l: &InitialLayout) -> Vec<f64> {
        let n = self.inner.nodes();
        // the reference starts on the initial axis with the layout's CM motion and the
        // rotation rate that makes p_i' match the rigid part of the layout's velocities
        let axis = unit(sub(l.r[n - 1], l.r[0]));
        let theta = libm::atan2(axis[1], axis[0]);
        let perp = [-axis[1], axis[0], 0.0];
        let masses = self.inner.node_masses();
        let (mut hz, mut iz) = (0.0, 0.0);
        for (i, (m, v)) in masses.iter().zip(&l.v).enumerate() {
            let x = self.rigid.station(i);
            hz += m * x * dot(sub(*v, l.v_cm), perp);
            iz += m * x * x;
        }
        let yr = rigid_state(l.cm, l.v_cm, theta, hz / iz);
        let inertial = self.inner.state_from(l);
        let mut y = vec![0.0; R + inertial.len()];
        y[..R].copy_from_slice(&yr);
        y[R..].copy_from_slice(&inertial);
        for i in 0..n {
            let (p, pv) = self.rigid.point(&yr, i);
            let k = R + i * self.dof;
            for c in 0..3 {
                y[k + c] -= p[c];
                y[k + 3 + c] -= pv[c];
            }
        }
        y
    }
    fn elastic_energy(&self, y: &[f64]) -> f64 {
        self.inner.elastic_energy(&self.inertial(y))
    }
    fn tensions(&self, y: &[f64], out: &mut Vec<f64>) -> TensionLocation {
        self.inner.tensions(&self.inertial(y), out)
    }
    fn max_strain(&self, y: &[f64]) -> (f64, usize) {
        self.inner.max_strain(&self.inertial(y))
    }
    fn compatibility_residual(&self, y: &[f64]) -> f64 {
        self.inner.compatibility_residual(&self.inertial(y))
    }
    fn pos(&self, y: &[f64], i: usize) -> [f64; 3] {
        let (p, _) = self.rigid.point(&y[..R], i);
        let k = R + i * self.dof;
        [p[0] + y[k], p[1] + y[k + 1], p[2] + y[k + 2]]
    }
    fn vel(&self, y: &[f64], i: usize) -> [f64; 3] {
        let (_, pv) = self.rigid.point(&y[..R], i);
        let k = R + i * self.dof + 3;
        [pv[0] + y[k], pv[1] + y[k + 1], pv[2] + y[k + 2]]
    }
}
