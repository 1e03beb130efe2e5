//! External forces behind one interface (report section 3.1, Fig. 3.1-5: "tether force
//! components ... called upon as independent functions"). Spherical-Earth gravity now; J2,
//! drag and the electrodynamic force can be added as further [`ForceModel`]s (or a sum of
//! them) without touching the integrators or the tether discretisations.

/// Where a force is evaluated: one tether node or one end body.
#[derive(Clone, Copy, Debug)]
pub struct ForcePoint {
    /// Time, s.
    pub t_s: f64,
    /// Position, ECI, m.
    pub r: [f64; 3],
    /// Velocity, ECI, m/s.
    pub v: [f64; 3],
    /// Unit tangent of the tether at this point (zero for an isolated body). An
    /// electrodynamic model needs it (F = I L x B).
    pub tangent: [f64; 3],
    /// Mass per unit length at this point (kg/m) for tether material, or the body mass (kg)
    /// for an end body; lets forces that are not proportional to mass (drag, I L x B)
    /// return an acceleration.
    pub mass_scale: f64,
}

/// An external force field, returned as acceleration (m/s^2) so one call serves tether
/// material (per unit length) and end bodies alike.
pub trait ForceModel: Clone + Send + Sync {
    /// Acceleration at `p`.
    fn acceleration(&self, p: &ForcePoint) -> [f64; 3];
    /// Potential energy per unit mass (J/kg) at `r`, for the energy diagnostic. Non-
    /// conservative models return 0 and the energy drift then includes their work.
    fn potential_per_mass(&self, _r: &[f64; 3]) -> f64 {
        0.0
    }
    /// True when the model is identically zero (lets the RHS skip the evaluation).
    fn is_zero(&self) -> bool {
        false
    }
    /// Gravitational parameter if this is a central field (for CM orbit elements).
    fn central_mu(&self) -> Option<f64> {
        None
    }
    /// `Some(mu)` when the model is exactly [`PointGravity`] (a depending only on r, as
    /// [`point_gravity`]): lets the tether kernels evaluate it in a vectorised pass. A model
    /// that adds anything to the central field must return `None` (the default).
    fn point_mass_mu(&self) -> Option<f64> {
        None
    }
}

/// a = -mu r / |r|^3, with exactly the operations of [`PointGravity::accel`] (so the
/// kernels' vectorised passes give the same bits as the per-point call).
#[inline(always)]
pub fn point_gravity(mu: f64, r: [f64; 3]) -> [f64; 3] {
    let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
    let inv = 1.0 / (r2 * r2.sqrt());
    let k = -mu * inv;
    [k * r[0], k * r[1], k * r[2]]
}

/// Free space: no external force (cases 1, 5a-c).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoForce;

impl ForceModel for NoForce {
    fn acceleration(&self, _p: &ForcePoint) -> [f64; 3] {
        [0.0; 3]
    }
    fn is_zero(&self) -> bool {
        true
    }
}

/// Spherical-Earth (point-mass) gravity, a = -mu r / |r|^3 (Table 3: mu = 3.986e14).
#[derive(Clone, Copy, Debug)]
pub struct PointGravity {
    /// Gravitational parameter, m^3/s^2.
    pub mu: f64,
}

impl PointGravity {
    /// The acceleration at `r` (hot path; no context needed).
    #[inline(always)]
    pub fn accel(&self, r: &[f64; 3]) -> [f64; 3] {
        let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
        let inv = 1.0 / (r2 * r2.sqrt());
        let k = -self.mu * inv;
        [k * r[0], k * r[1], k * r[2]]
    }
}

impl ForceModel for PointGravity {
    #[inline(always)]
    fn acceleration(&self, p: &ForcePoint) -> [f64; 3] {
        self.accel(&p.r)
    }
    fn potential_per_mass(&self, r: &[f64; 3]) -> f64 {
        -self.mu / (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
    }
    fn central_mu(&self) -> Option<f64> {
        Some(self.mu)
    }
    fn point_mass_mu(&self) -> Option<f64> {
        Some(self.mu)
    }
}

/// Mean equatorial radius of the Earth, m (WGS-84), for drawing the Earth in views.
pub const EARTH_RADIUS_M: f64 = 6_378_137.0;
