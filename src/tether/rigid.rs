//! Rigid-tether reference: the "equivalent rigid tether" of section 1.4 (same end masses and
//! tether mass, here the same node masses at the same axial stations), planar, under
//! any [`ForceModel`] (the tether's own: each point mass gets its node's [`Carrier`], the
//! unit axis as chi and the rigid velocity). State `[r_c(3), v_c(3), theta, theta_dot]`: CM and the inertial angle
//! of the axis u = (cos theta, sin theta, 0). Eqs. 4-16's rigid-body part:
//! M a_c = sum m_k g(r_c + xi_k u),  I theta'' = sum xi_k (u x m_k g_k) . z,  I = sum m_k xi_k^2.
//! Used for the RMA's "tip kinematics against the rigid tether" check.

use super::force::{Carrier, Eval, StateView};
use super::ForceModel;
use crate::integrate::OdeSystem;

/// The rigid tether's state `[r_c, v_c, theta, theta_dot]` from the CM position and
/// velocity, the axis angle and the rotation rate.
pub fn rigid_state(cm: [f64; 3], v_cm: [f64; 3], theta: f64, rate: f64) -> [f64; 8] {
    [cm[0], cm[1], cm[2], v_cm[0], v_cm[1], v_cm[2], theta, rate]
}

/// Planar rigid tether (see the module docs).
#[derive(Clone, Debug)]
pub struct RigidTether<F: ForceModel> {
    masses: Vec<f64>,
    xi: Vec<f64>,
    total: f64,
    inertia: f64,
    carriers: Vec<Carrier>,
    force: F,
}

impl<F: ForceModel> RigidTether<F> {
    /// Point masses `masses` at axial stations `xi` (any origin: shifted to the CM here),
    /// each made of `carriers[k]` (what the force sees; a tether model's
    /// [`super::TetherSystem::carriers`]), under `force`.
    pub fn new(masses: Vec<f64>, xi: Vec<f64>, carriers: Vec<Carrier>, force: F) -> Self {
        let total: f64 = masses.iter().sum();
        let xc = xi.iter().zip(&masses).map(|(x, m)| x * m).sum::<f64>() / total;
        let xi: Vec<f64> = xi.iter().map(|x| x - xc).collect();
        let inertia = xi.iter().zip(&masses).map(|(x, m)| m * x * x).sum();
        Self {
            masses,
            xi,
            total,
            inertia,
            carriers,
            force,
        }
    }

    /// Moment of inertia about the CM, kg m^2.
    pub fn inertia(&self) -> f64 {
        self.inertia
    }

    /// Station of point k relative to the CM, m.
    pub fn station(&self, k: usize) -> f64 {
        self.xi[k]
    }

    /// Position and velocity of point k at state `y`.
    pub fn point(&self, y: &[f64], k: usize) -> ([f64; 3], [f64; 3]) {
        let (s, c) = libm::sincos(y[6]);
        let x = self.xi[k];
        let w = y[7];
        (
            [y[0] + x * c, y[1] + x * s, y[2]],
            [y[3] - w * x * s, y[4] + w * x * c, y[5]],
        )
    }
}

impl<F: ForceModel> OdeSystem for RigidTether<F> {
    fn dim(&self) -> usize {
        8
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[3];
        dy[1] = y[4];
        dy[2] = y[5];
        dy[6] = y[7];
        let (s, c) = libm::sincos(y[6]);
        let mut f = [0.0; 3];
        let mut tau = 0.0;
        let view = StateView::rigid(t, y, &self.carriers, &self.xi);
        let ev = Eval::new(&self.force, &view);
        if !ev.is_zero() {
            for (k, (m, x)) in self.masses.iter().zip(&self.xi).enumerate() {
                let a = ev.at(&view, k);
                f[0] += m * a[0];
                f[1] += m * a[1];
                f[2] += m * a[2];
                tau += x * m * (c * a[1] - s * a[0]);
            }
        }
        dy[3] = f[0] / self.total;
        dy[4] = f[1] / self.total;
        dy[5] = f[2] / self.total;
        dy[7] = tau / self.inertia;
    }
}
