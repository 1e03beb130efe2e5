//! External forces behind one interface (report section 3.1, Fig. 3.1-5: "tether force
//! components ... called upon as independent functions"). Spherical-Earth gravity now; J2,
//! drag and the electrodynamic force are further [`ForceModel`]s (or a [`Sum`] of them),
//! added without touching the integrators or the tether discretisations.
//!
//! The contract every discretisation keeps (`tests/tether_forces.rs` checks it on all of
//! them):
//! - Once per right-hand side, [`ForceModel::prepare`] sees the whole state
//!   ([`StateView`]) and returns the force's [`ForceModel::Pass`] (e.g. the electrodynamic
//!   current under a power budget, from the EMF integrated along the tether).
//! - Then [`ForceModel::acceleration`] is called per node with that pass and a
//!   [`ForcePoint`]: position, velocity, the tangent chi = dr/ds of the tether there and the
//!   node's [`Carrier`] (the length of tether the node stands for, its rho A, and the mass of
//!   a body sitting on it), and returns the node's acceleration.
//! - [`ForceModel::parts`] says what the force is made of, so the fused kernels take a run
//!   only when they can carry every part ([`Parts`]).
//! - [`ForceModel::difference`] gives g(p + d) - g(p) without cancellation (the relative
//!   formulation of a 90 km tether about its CM at 7000 km radius).

/// What carries the force at a node: the tether material the node stands for and the body
/// (end body, design node) sitting on it. Units are in the field names, so a force cannot
/// read kg/m as kg: it returns the node's acceleration through [`ForcePoint::node_accel`],
/// which weighs a per-length force by the node's tether length and a body force by 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Carrier {
    /// Mass per unit (unstretched) length of the tether material here, kg/m.
    pub rho_a_kg_m: f64,
    /// Unstretched length of tether this node stands for (its quadrature weight: ds inside,
    /// the boundary share at an end, ds/2 for a lumped end), m; 0 for a bare body.
    pub length_m: f64,
    /// Mass of a body on this node (end body, design node), kg; 0 for bare tether.
    pub body_kg: f64,
}

impl Carrier {
    /// A node of bare tether: `length_m` of tether at `rho_a_kg_m`.
    pub fn material(rho_a_kg_m: f64, length_m: f64) -> Self {
        Self {
            rho_a_kg_m,
            length_m,
            body_kg: 0.0,
        }
    }
    /// A bare body of `mass_kg` (the rigid reference's point masses are these when they
    /// carry no tether).
    pub fn body(mass_kg: f64) -> Self {
        Self {
            rho_a_kg_m: 0.0,
            length_m: 0.0,
            body_kg: mass_kg,
        }
    }
    /// A body of `body_kg` with `length_m` of tether lumped onto it (an end node).
    pub fn body_on(body_kg: f64, rho_a_kg_m: f64, length_m: f64) -> Self {
        Self {
            rho_a_kg_m,
            length_m,
            body_kg,
        }
    }
    /// Mass of the tether the node stands for, kg.
    pub fn tether_kg(&self) -> f64 {
        self.rho_a_kg_m * self.length_m
    }
    /// Whole mass of the node (tether plus body), kg.
    pub fn mass_kg(&self) -> f64 {
        self.body_kg + self.tether_kg()
    }
}

/// Where a force is evaluated: one node of the tether (which may carry a body) or one
/// point mass of the rigid reference.
#[derive(Clone, Copy, Debug)]
pub struct ForcePoint {
    /// Time, s.
    pub t_s: f64,
    /// Node index (0 = end body 0 at s = 0; n - 1 = end body 1 at s = L).
    pub node: usize,
    /// Position, ECI, m.
    pub r: [f64; 3],
    /// Velocity, ECI, m/s (the material velocity of the tether at the node).
    pub v: [f64; 3],
    /// chi = dr/ds at the node (s the unstretched arc length): NOT a unit vector, |chi| =
    /// 1 + strain, so chi ds is the stretched element (I L x B per unstretched length is
    /// I chi x B). Continuum: the state's chi; staggered: the mean of the two segments'
    /// chi (one segment at an end); bead-spring: the mean chord (r_{i+1} - r_{i-1})/(2 ds)
    /// (one-sided at an end); rigid reference: the unit axis.
    pub chi: [f64; 3],
    /// What the node is made of.
    pub carrier: Carrier,
}

impl ForcePoint {
    /// Unit tangent chi / |chi| (zero when chi is zero).
    pub fn unit_tangent(&self) -> [f64; 3] {
        let c = self.chi;
        let l = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        if l > 0.0 {
            [c[0] / l, c[1] / l, c[2] / l]
        } else {
            [0.0; 3]
        }
    }

    /// The node's acceleration from a force per unit unstretched length on its tether,
    /// `per_length_n_m` (N/m), and a force on its body, `on_body_n` (N, ignored when the
    /// node carries no body): (f length + F) / (rho A length + m_body).
    pub fn node_accel(&self, per_length_n_m: [f64; 3], on_body_n: [f64; 3]) -> [f64; 3] {
        let c = self.carrier;
        let m = c.mass_kg();
        if m <= 0.0 {
            return [0.0; 3];
        }
        let b = if c.body_kg > 0.0 { 1.0 } else { 0.0 };
        std::array::from_fn(|k| (per_length_n_m[k] * c.length_m + b * on_body_n[k]) / m)
    }
}

/// How a state vector stores its nodes, for [`StateView`].
#[derive(Clone, Copy, Debug)]
enum Layout<'a> {
    /// Node-major `[r, v, chi]` with chi at the nodes (collocated continuum).
    Collocated,
    /// Node-major `[r, v, chi_j]` with chi on segment j (staggered; the last slot unused).
    Staggered,
    /// Node-major `[r, v]`; chi from the chords, spacing ds (bead-spring).
    Beads { inv_ds: f64 },
    /// The rigid reference `[r_c, v_c, theta, theta_dot]` with its stations xi and
    /// (sin, cos) theta.
    Rigid { xi: &'a [f64], s: f64, c: f64 },
}

/// The whole state of a tether as a force sees it (read-only), for
/// [`ForceModel::prepare`]; [`StateView::point`] gives the same [`ForcePoint`] the
/// per-node calls get.
#[derive(Clone, Copy, Debug)]
pub struct StateView<'a> {
    /// Time, s.
    pub t_s: f64,
    y: &'a [f64],
    carriers: &'a [Carrier],
    layout: Layout<'a>,
}

impl<'a> StateView<'a> {
    /// Collocated continuum state (`[r, v, chi]` per node).
    pub fn collocated(t_s: f64, y: &'a [f64], carriers: &'a [Carrier]) -> Self {
        Self {
            t_s,
            y,
            carriers,
            layout: Layout::Collocated,
        }
    }
    /// Staggered state (`[r, v, chi_j]` per node, chi on segments).
    pub fn staggered(t_s: f64, y: &'a [f64], carriers: &'a [Carrier]) -> Self {
        Self {
            t_s,
            y,
            carriers,
            layout: Layout::Staggered,
        }
    }
    /// Bead-spring state (`[r, v]` per node, spacing `ds`).
    pub fn beads(t_s: f64, y: &'a [f64], carriers: &'a [Carrier], ds: f64) -> Self {
        Self {
            t_s,
            y,
            carriers,
            layout: Layout::Beads { inv_ds: 1.0 / ds },
        }
    }
    /// Rigid reference state `[r_c, v_c, theta, theta_dot]` with stations `xi`.
    pub fn rigid(t_s: f64, y: &'a [f64], carriers: &'a [Carrier], xi: &'a [f64]) -> Self {
        Self {
            t_s,
            y,
            carriers,
            layout: {
                let (s, c) = libm::sincos(y[6]);
                Layout::Rigid { xi, s, c }
            },
        }
    }
    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.carriers.len()
    }
    /// Position of node `i`, m.
    #[inline(always)]
    pub fn r(&self, i: usize) -> [f64; 3] {
        let y = self.y;
        match self.layout {
            Layout::Collocated | Layout::Staggered => [y[9 * i], y[9 * i + 1], y[9 * i + 2]],
            Layout::Beads { .. } => [y[6 * i], y[6 * i + 1], y[6 * i + 2]],
            Layout::Rigid { xi, s, c } => [y[0] + xi[i] * c, y[1] + xi[i] * s, y[2]],
        }
    }
    /// Velocity of node `i`, m/s.
    #[inline]
    pub fn v(&self, i: usize) -> [f64; 3] {
        let y = self.y;
        match self.layout {
            Layout::Collocated | Layout::Staggered => [y[9 * i + 3], y[9 * i + 4], y[9 * i + 5]],
            Layout::Beads { .. } => [y[6 * i + 3], y[6 * i + 4], y[6 * i + 5]],
            Layout::Rigid { xi, s, c } => {
                let w = y[7];
                [y[3] - w * xi[i] * s, y[4] + w * xi[i] * c, y[5]]
            }
        }
    }
    /// chi = dr/ds at node `i` (see [`ForcePoint::chi`]).
    #[inline]
    pub fn chi(&self, i: usize) -> [f64; 3] {
        let (y, n) = (self.y, self.nodes());
        let seg = |j: usize| [y[9 * j + 6], y[9 * j + 7], y[9 * j + 8]];
        let mean = |a: [f64; 3], b: [f64; 3]| std::array::from_fn(|k| 0.5 * (a[k] + b[k]));
        match self.layout {
            Layout::Collocated => seg(i),
            Layout::Staggered if n < 2 => [0.0; 3],
            Layout::Staggered if i == 0 => seg(0),
            Layout::Staggered if i == n - 1 => seg(n - 2),
            Layout::Staggered => mean(seg(i - 1), seg(i)),
            Layout::Beads { inv_ds } => {
                let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                let (ra, rb) = (self.r(a), self.r(b));
                let k = inv_ds / (b - a).max(1) as f64;
                std::array::from_fn(|q| (rb[q] - ra[q]) * k)
            }
            Layout::Rigid { s, c, .. } => [c, s, 0.0],
        }
    }
    /// The [`ForcePoint`] of node `i`.
    #[inline]
    pub fn point(&self, i: usize) -> ForcePoint {
        ForcePoint {
            t_s: self.t_s,
            node: i,
            r: self.r(i),
            v: self.v(i),
            chi: self.chi(i),
            carrier: self.carriers[i],
        }
    }
}

/// What a force is made of, for the fused kernels: a central point-mass term they can
/// inline, and the first part they cannot (by name). A kernel that cannot carry every part
/// hands the run to the generic path, and [`Parts::other`] says why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Parts {
    /// mu of a term a = -mu r / |r|^3 computed exactly as [`point_gravity`], m^3/s^2.
    pub point_gravity_mu: Option<f64>,
    /// The first part that is not such a term (e.g. "J2", "drag"), by name.
    pub other: Option<&'static str>,
}

impl Parts {
    /// No force at all.
    pub const NONE: Parts = Parts {
        point_gravity_mu: None,
        other: None,
    };
    /// Exactly point gravity of parameter `mu`.
    pub fn point_gravity(mu: f64) -> Self {
        Self {
            point_gravity_mu: Some(mu),
            other: None,
        }
    }
    /// A part the fused kernels cannot carry, named.
    pub fn other(name: &'static str) -> Self {
        Self {
            point_gravity_mu: None,
            other: Some(name),
        }
    }
    /// The parts of a sum: two point-gravity terms are not one (their sum is not the same
    /// bits as one evaluation), so the second becomes an "other" part.
    pub fn plus(self, b: Parts) -> Parts {
        let (point_gravity_mu, extra) = match (self.point_gravity_mu, b.point_gravity_mu) {
            (Some(_), Some(_)) => (None, Some("a sum of two point-gravity terms")),
            (a, b) => (a.or(b), None),
        };
        Parts {
            point_gravity_mu,
            other: extra.or(self.other).or(b.other),
        }
    }
    /// True when there is no part at all.
    pub fn is_zero(&self) -> bool {
        self.point_gravity_mu.is_none() && self.other.is_none()
    }
    /// `Some(mu)` when the force is point gravity and nothing else.
    pub fn only_point_gravity(&self) -> Option<f64> {
        match self.other {
            None => self.point_gravity_mu,
            Some(_) => None,
        }
    }
}

/// An external force field. Per node it returns the node's acceleration (m/s^2): a
/// gravity-like field returns g itself for every carrier; a force (per unit length on the
/// tether, or on a body) returns [`ForcePoint::node_accel`] of it.
pub trait ForceModel: Clone + Send + Sync {
    /// What [`ForceModel::prepare`] computes from the whole state once per right-hand side
    /// and the per-node calls read; `()` for a local force.
    type Pass: Default;
    /// The whole-state pass (default: nothing).
    fn prepare(&self, _state: &StateView<'_>) -> Self::Pass {
        Self::Pass::default()
    }
    /// Acceleration of the node at `p`.
    fn acceleration(&self, pass: &Self::Pass, p: &ForcePoint) -> [f64; 3];
    /// g(p + d) - g(p) for the same carrier at position `p.r + d` (same velocity and chi):
    /// forces whose difference cancels at |d| << |r| (gravity) override this with an exact
    /// difference form.
    fn difference(&self, pass: &Self::Pass, p: &ForcePoint, d: [f64; 3]) -> [f64; 3] {
        let q = ForcePoint {
            r: std::array::from_fn(|k| p.r[k] + d[k]),
            ..*p
        };
        let (a, b) = (self.acceleration(pass, &q), self.acceleration(pass, p));
        std::array::from_fn(|k| a[k] - b[k])
    }
    /// Potential energy per unit mass (J/kg) at `r`, for the energy diagnostic. Non-
    /// conservative models return 0 and the energy drift then includes their work.
    fn potential_per_mass(&self, _r: &[f64; 3]) -> f64 {
        0.0
    }
    /// Gravitational parameter if the force has a central field (for CM orbit elements).
    fn central_mu(&self) -> Option<f64> {
        None
    }
    /// What the force is made of (default: one part the fused kernels cannot carry).
    fn parts(&self) -> Parts {
        Parts::other("a force without a declaration of its parts")
    }
    /// True when the model is identically zero (lets the RHS skip the evaluation).
    fn is_zero(&self) -> bool {
        self.parts().is_zero()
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

/// g(p + d) - g(p) for point gravity without cancellation (Battin's f(q) form of Encke's
/// method, Battin 1999 section 9.4): with r = p + d and q = d . (d + 2 p) / |p|^2,
/// |r|^3 / |p|^3 = (1 + q)^(3/2) and
/// g(r) - g(p) = -mu / |r|^3 (d - f(q) p),  f(q) = (1 + q)^(3/2) - 1
///             = q (3 + 3 q + q^2) / (1 + (1 + q)^(3/2)),
/// where no term is a difference of nearly equal numbers.
pub fn point_gravity_difference(mu: f64, p: [f64; 3], d: [f64; 3]) -> [f64; 3] {
    let p2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
    let q = (0..3).map(|k| d[k] * (d[k] + 2.0 * p[k])).sum::<f64>() / p2;
    let s = (1.0 + q) * (1.0 + q).sqrt();
    let f = q * (3.0 + q * (3.0 + q)) / (1.0 + s);
    let k = -mu / (p2 * p2.sqrt() * s);
    std::array::from_fn(|i| k * (d[i] - f * p[i]))
}

/// Free space: no external force (cases 1, 5a-c).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoForce;

impl ForceModel for NoForce {
    type Pass = ();
    fn acceleration(&self, _: &(), _p: &ForcePoint) -> [f64; 3] {
        [0.0; 3]
    }
    fn difference(&self, _: &(), _p: &ForcePoint, _d: [f64; 3]) -> [f64; 3] {
        [0.0; 3]
    }
    fn parts(&self) -> Parts {
        Parts::NONE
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
        point_gravity(self.mu, *r)
    }
}

impl ForceModel for PointGravity {
    type Pass = ();
    #[inline(always)]
    fn acceleration(&self, _: &(), p: &ForcePoint) -> [f64; 3] {
        self.accel(&p.r)
    }
    fn difference(&self, _: &(), p: &ForcePoint, d: [f64; 3]) -> [f64; 3] {
        point_gravity_difference(self.mu, p.r, d)
    }
    fn potential_per_mass(&self, r: &[f64; 3]) -> f64 {
        -self.mu / (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
    }
    fn central_mu(&self) -> Option<f64> {
        Some(self.mu)
    }
    fn parts(&self) -> Parts {
        Parts::point_gravity(self.mu)
    }
}

/// The sum of two forces: every hook is the sum of the two (passes side by side), and
/// [`ForceModel::parts`] lists both, so a fused kernel that inlines the point gravity of
/// one never drops the other.
#[derive(Clone, Copy, Debug)]
pub struct Sum<A, B>(pub A, pub B);

impl<A: ForceModel, B: ForceModel> ForceModel for Sum<A, B> {
    type Pass = (A::Pass, B::Pass);
    fn prepare(&self, state: &StateView<'_>) -> Self::Pass {
        (self.0.prepare(state), self.1.prepare(state))
    }
    fn acceleration(&self, pass: &Self::Pass, p: &ForcePoint) -> [f64; 3] {
        let (a, b) = (
            self.0.acceleration(&pass.0, p),
            self.1.acceleration(&pass.1, p),
        );
        std::array::from_fn(|k| a[k] + b[k])
    }
    fn difference(&self, pass: &Self::Pass, p: &ForcePoint, d: [f64; 3]) -> [f64; 3] {
        let (a, b) = (
            self.0.difference(&pass.0, p, d),
            self.1.difference(&pass.1, p, d),
        );
        std::array::from_fn(|k| a[k] + b[k])
    }
    fn potential_per_mass(&self, r: &[f64; 3]) -> f64 {
        self.0.potential_per_mass(r) + self.1.potential_per_mass(r)
    }
    fn central_mu(&self) -> Option<f64> {
        match (self.0.central_mu(), self.1.central_mu()) {
            (Some(a), Some(b)) => Some(a + b),
            (a, b) => a.or(b),
        }
    }
    fn parts(&self) -> Parts {
        self.0.parts().plus(self.1.parts())
    }
}

/// The force model a scenario's [`Environment`](super::Environment) builds
/// ([`Environment::force`](super::Environment::force)): one enum, so the right-hand sides
/// dispatch statically (a predictable match per node, no `dyn`). A new environment adds a
/// variant here and its arm in each hook.
#[derive(Clone, Copy, Debug)]
pub enum EnvironmentForce {
    /// Free space.
    None(NoForce),
    /// Spherical Earth.
    Point(PointGravity),
}

impl ForceModel for EnvironmentForce {
    type Pass = ();
    #[inline(always)]
    fn acceleration(&self, pass: &(), p: &ForcePoint) -> [f64; 3] {
        match self {
            Self::None(f) => f.acceleration(pass, p),
            Self::Point(f) => f.acceleration(pass, p),
        }
    }
    fn difference(&self, pass: &(), p: &ForcePoint, d: [f64; 3]) -> [f64; 3] {
        match self {
            Self::None(f) => f.difference(pass, p, d),
            Self::Point(f) => f.difference(pass, p, d),
        }
    }
    fn potential_per_mass(&self, r: &[f64; 3]) -> f64 {
        match self {
            Self::None(f) => f.potential_per_mass(r),
            Self::Point(f) => f.potential_per_mass(r),
        }
    }
    fn central_mu(&self) -> Option<f64> {
        match self {
            Self::None(f) => f.central_mu(),
            Self::Point(f) => f.central_mu(),
        }
    }
    fn parts(&self) -> Parts {
        match self {
            Self::None(f) => f.parts(),
            Self::Point(f) => f.parts(),
        }
    }
}

/// How a kernel evaluates a force per node, chosen once per right-hand side from
/// [`ForceModel::parts`]: skip it, inline point gravity ([`point_gravity`], the same bits as
/// the per-point call), or call the model with its whole-state pass.
pub(crate) enum Eval<'f, F: ForceModel> {
    Zero,
    Point(f64),
    General(&'f F, F::Pass),
}

impl<'f, F: ForceModel> Eval<'f, F> {
    /// Decide for `force` and, for the general case, run its whole-state pass on `view`.
    #[inline]
    pub(crate) fn new(force: &'f F, view: &StateView<'_>) -> Self {
        let parts = force.parts();
        if parts.is_zero() {
            Eval::Zero
        } else if let Some(mu) = parts.only_point_gravity() {
            Eval::Point(mu)
        } else {
            Eval::General(force, force.prepare(view))
        }
    }
    /// True when the force is zero (the kernel may skip the loop).
    #[inline(always)]
    pub(crate) fn is_zero(&self) -> bool {
        matches!(self, Eval::Zero)
    }
    /// The acceleration of node `i` of `view`.
    #[inline(always)]
    pub(crate) fn at(&self, view: &StateView<'_>, i: usize) -> [f64; 3] {
        match self {
            Eval::Zero => [0.0; 3],
            Eval::Point(mu) => point_gravity(*mu, view.r(i)),
            Eval::General(f, pass) => f.acceleration(pass, &view.point(i)),
        }
    }
}

/// Mean equatorial radius of the Earth, m (WGS-84), for drawing the Earth in views.
pub const EARTH_RADIUS_M: f64 = 6_378_137.0;
