//! What the run loop, the diagnostics and the validation cases need from a tether
//! discretisation, beyond `OdeSystem`.

use super::force::Carrier;
use super::init::InitialLayout;
use super::ForceModel;
use crate::integrate::OdeSystem;

/// Where the tension values of a sample live.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum TensionLocation {
    /// One value per node (continuum: N at each collocation node).
    Nodes,
    /// One value per segment between consecutive nodes (bead-spring).
    Segments,
}

/// A tether discretisation: an ODE system whose state holds node positions and velocities.
pub trait TetherSystem: OdeSystem + Clone {
    type Force: ForceModel;
    /// Number of nodes, ends included.
    fn nodes(&self) -> usize;
    /// State entries per node (9 for r, v, chi; 6 for r, v).
    fn dof_per_node(&self) -> usize;
    /// Unstretched length, m.
    fn length(&self) -> f64;
    /// Mass carried by each node for the diagnostics (quadrature weight rho*A*w_i plus end
    /// and design masses), kg.
    fn node_masses(&self) -> &[f64];
    /// What each node carries for the forces (its tether length and rho A, its body):
    /// the [`Carrier`] of every [`super::ForcePoint`] the model builds at that node.
    fn carriers(&self) -> &[Carrier];
    /// External forces.
    fn force(&self) -> &Self::Force;
    /// Axial stiffness EA, N, and mass per length, kg/m.
    fn ea_rho_a(&self) -> (f64, f64);
    /// Build the state vector from an initial layout.
    fn state_from(&self, l: &InitialLayout) -> Vec<f64>;
    /// Elastic (axial + bending) energy, J.
    fn elastic_energy(&self, y: &[f64]) -> f64;
    /// Tension magnitudes (N) into `out`, and where they live.
    fn tensions(&self, y: &[f64], out: &mut Vec<f64>) -> TensionLocation;
    /// Largest strain and its node (segment index for bead-spring).
    fn max_strain(&self, y: &[f64]) -> (f64, usize);
    /// Largest |(r_{i+1} - r_i)/ds - (chi_i + chi_{i+1})/2| (continuum: how far the state has drifted from the
    /// compatibility chi = r' that the r-v-chi partitioning does not enforce); 0 when the
    /// formulation has no separate chi.
    fn compatibility_residual(&self, _y: &[f64]) -> f64 {
        0.0
    }
    /// Bring time-dependent properties (node masses, ds while reeling) to time `t` before
    /// diagnostics are taken. Default: nothing changes with time.
    fn set_time(&mut self, _t: f64) {}
    /// Unstretched length now (differs from [`TetherSystem::length`] while reeling), m.
    fn length_now(&self) -> f64 {
        self.length()
    }
    /// Position of node `i`.
    #[inline]
    fn pos(&self, y: &[f64], i: usize) -> [f64; 3] {
        let k = i * self.dof_per_node();
        [y[k], y[k + 1], y[k + 2]]
    }
    /// Velocity of node `i`.
    #[inline]
    fn vel(&self, y: &[f64], i: usize) -> [f64; 3] {
        let k = i * self.dof_per_node() + 3;
        [y[k], y[k + 1], y[k + 2]]
    }
}
