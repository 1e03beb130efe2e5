//! The tether scenario file (`scenarios/*.ron`, top-level `Tether(...)`), SI units in field
//! names, documented defaults, and post-parse validation.

use serde::{Deserialize, Serialize};

use super::force::{EnvironmentForce, ForceModel, NoForce, PointGravity};
use crate::integrate::IntegratorConfig;
use crate::validate::{Checker, Validate};

/// One tether run: tether, end bodies, discretisation, environment, initial state,
/// integrator and run length.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TetherScenario {
    /// Short identifier shown in lists.
    pub name: String,
    /// One line: what this scenario is for.
    pub description: String,
    /// Which validation case of section B Table 2 this scenario drives (`validate_case`).
    /// Default: none (a plain run).
    #[serde(default)]
    pub case: Option<ValidationCase>,
    /// Tether material and geometry.
    pub tether: TetherProperties,
    /// Body at s = 0 (the facility / ballast end of the RMA).
    pub end_0: EndBody,
    /// Body at s = L (the capture end of the RMA).
    pub end_1: EndBody,
    /// Concentrated masses at interior nodes ("design nodes"). Default: none.
    #[serde(default)]
    pub design_nodes: Vec<DesignNode>,
    /// Formulation, node count and stencil.
    pub model: ModelConfig,
    /// Reel-in/out at the ends (section 1.2.6). Default: none (fixed length).
    #[serde(default)]
    pub reeling: Option<Reeling>,
    /// External forces. Default: `FreeSpace`.
    #[serde(default)]
    pub environment: Environment,
    /// Initial state.
    pub initial: InitialState,
    /// Time integrator (owned by `crate::integrate`).
    pub integrator: IntegratorConfig,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Interval between emitted [`super::Sample`]s, s. Default 1 s. (Adaptive methods emit
    /// at the first accepted step at or after each multiple; no interpolation.)
    #[serde(default = "default_sample_interval_s")]
    pub sample_interval_s: f64,
    /// Strain above which the run stops with `RunawayStrain`. Default 0.05 (5 %, well past
    /// the ~3.5 % break strain of HMPE fibre).
    #[serde(default = "default_max_strain")]
    pub max_strain: f64,
    /// Cap on the number of integrator steps a run may need, the guard against runs that
    /// would never end in practice. Default [`DEFAULT_MAX_STEPS`] = 10,000,000 (about 15 s
    /// of RK4 at the RMA's n = 100 on one core, and 10x the longest run of the validation
    /// matrix). Fixed-step methods need `duration_s / dt_s` steps; adaptive methods may
    /// need up to `duration_s / integrator.dt_min_s`. Raise it explicitly (up to 1e12) to
    /// run longer. The memory of a run is capped separately ([`MEMORY_LIMIT_BYTES`]).
    #[serde(default = "default_max_steps")]
    pub max_steps: u64,
}

/// Default [`TetherScenario::max_steps`].
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;
/// Largest [`TetherScenario::max_steps`] accepted.
pub const MAX_STEPS_LIMIT: u64 = 1_000_000_000_000;
/// Memory a run may plan for (integrator workspace plus the samples an adapter keeps):
/// 4 GiB, a sixth of this project's 24 GiB machines, which several people share.
pub const MEMORY_LIMIT_BYTES: f64 = 4.0 * 1024.0 * 1024.0 * 1024.0;

/// A number for a message: plain when moderate, else in e-notation (1e300, 1e-9).
fn num(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && !(1e-3..1e7).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Default [`TetherScenario::max_steps`]: [`DEFAULT_MAX_STEPS`].
pub fn default_max_steps() -> u64 {
    DEFAULT_MAX_STEPS
}

impl TetherScenario {
    /// Steps the run needs (fixed step) or may need at most (adaptive: at `dt_min_s`).
    pub fn step_bound(&self) -> f64 {
        let dt = if self.integrator.method.is_adaptive() {
            self.integrator.dt_min_s
        } else {
            self.integrator.dt_s
        };
        (self.duration_s / dt).ceil()
    }

    /// Planned memory of a run, bytes: the integrator's workspace (state vectors, and for
    /// BDF its history and the banded Jacobian's LU, LAPACK band storage 2 kl + ku + 1 rows)
    /// plus one kept record per sample (a series row and the diagnostics, ~0.5 kB; a
    /// validation case keeps node positions too, 48 B per node).
    pub fn memory_estimate_bytes(&self) -> f64 {
        let n = self.model.nodes as f64;
        let dof = match self.model.formulation {
            TetherModel::BeadSpring => 6.0,
            _ => 9.0,
        };
        let dim = dof * n;
        // RK78: 13 stages + y, y_new, error, scratch; BDF: 8 + 6 history + 6 corrections + 8
        let mut vectors = 20.0;
        if self.integrator.method == crate::integrate::Method::Bdf {
            let reach = match self.model.formulation {
                TetherModel::BeadSpring | TetherModel::ContinuumStaggered => 1.0,
                _ => self.model.stencil.reach() as f64,
            };
            let mut hops = 1.0;
            if self.tether.strain_rate_damping_s != 0.0 {
                hops += 1.0;
            }
            if self.tether.area_moment_m4 > 0.0 {
                hops += 2.0;
            }
            let b = (dof * reach * hops + dof - 1.0).min(dim);
            vectors = 28.0 + 2.0 * (3.0 * b + 1.0);
        }
        let samples = (self.duration_s / self.sample_interval_s).ceil() + 2.0;
        8.0 * dim * vectors + samples * (512.0 + 48.0 * n)
    }
}

/// Default [`TetherScenario::sample_interval_s`]: 1 s.
pub fn default_sample_interval_s() -> f64 {
    1.0
}
/// Default [`TetherScenario::max_strain`]: 0.05.
pub fn default_max_strain() -> f64 {
    0.05
}

/// Tether material and geometry. The report states no Young's modulus: every scenario must
/// name the one it uses and its source in `modulus_source`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TetherProperties {
    /// Unstretched length L, m.
    pub length_m: f64,
    /// rho*A, kg/m (Table 3: 970 kg/m^3 x 1.9635e-5 m^2 = 0.01904595 kg/m).
    pub mass_per_length_kg_m: f64,
    /// E, Pa.
    pub youngs_modulus_pa: f64,
    /// Load-bearing cross-section A, m^2 (EA is the axial stiffness).
    pub area_m2: f64,
    /// Where E (and A, if inferred) came from.
    pub modulus_source: String,
    /// Strain-rate damping coefficient c, s, in N = EA (eps + c deps/dt) (section 1.5).
    /// Default 0 (undamped, as every validation case of the report). The report prints
    /// N = EA(eps - c eps_dot); with c > 0 that would *feed* energy, so we use the
    /// dissipative sign (Kelvin-Voigt).
    #[serde(default)]
    pub strain_rate_damping_s: f64,
    /// Slack option: clamp N >= 0 (a tether cannot push). Default false, as the report,
    /// whose eq. 12 lets N go negative (a compressed tether then behaves like a rod).
    #[serde(default)]
    pub slack: bool,
    /// Second moment of area I, m^4, for bending stiffness EI (eqs. 19-25, pinned ends).
    /// Default 0 (no bending, as cases 1 and 3-6).
    #[serde(default)]
    pub area_moment_m4: f64,
}

/// An end body (the boundary conditions BC 1a-c).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum EndBody {
    /// A point mass, kg (0 = a free tether end: N = 0 there).
    Mass(f64),
    /// Held fixed in inertial space (case 1's string).
    Fixed,
}

impl EndBody {
    /// Inertia of the end body, kg: its mass, or infinity for a `Fixed` end (held in
    /// inertial space = infinite inertia). The one place this is decided: the closed forms
    /// (`longitudinal_period`), the cases and the models all read it from here.
    pub fn inertia_kg(&self) -> f64 {
        match self {
            EndBody::Mass(m) => *m,
            EndBody::Fixed => f64::INFINITY,
        }
    }
}

/// A concentrated mass at an interior node (a "design node", Table 3 / Fig. 3.1-7 idx_dn).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignNode {
    /// Node index, 1..nodes-1 (0 and nodes-1 are the end bodies).
    pub node: usize,
    /// Mass, kg.
    pub mass_kg: f64,
}

/// Constant reel-out rates (unstretched tether length per second leaving the end body;
/// negative = reel-in). Continuum formulation only; a reeling end must be a massive body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reeling {
    #[serde(default)]
    pub rate_0_m_s: f64,
    #[serde(default)]
    pub rate_1_m_s: f64,
}

/// Which spatial model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum TetherModel {
    /// Continuum, state r, v, chi = r' per node (eqs. 17-18, 24), finite differences.
    Continuum,
    /// Lumped masses joined by springs (section 1.3).
    BeadSpring,
    /// The report's r-v-chi continuum on a staggered grid (issue 8 §2): r, v on nodes,
    /// chi, strain and tension on segment midpoints; no odd-even null space, exact discrete
    /// energy with the end bodies (`staggered.rs`). Ignores `stencil`. No bending or
    /// reeling; interior design nodes allowed.
    ContinuumStaggered,
    /// The continuum model carried relative to the equivalent rigid tether (section 1.4,
    /// 3n+6 coordinates): same equations, deflections of metres instead of ECI positions,
    /// so less round-off. Not with reeling or Fixed ends.
    ContinuumRigidRelative,
}

/// Finite-difference stencil of the continuum model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Stencil {
    /// 3-point central, 2nd order, 2nd-order one-sided at the ends.
    Three,
    /// 5-point central, 4th order, 4th-order one-sided at the two nodes next to each end.
    Five,
}

fn default_stencil() -> Stencil {
    Stencil::Three
}

/// Formulation, node count and stencil.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelConfig {
    pub formulation: TetherModel,
    /// Number of nodes n including both ends (Delta s = L/(n-1)).
    pub nodes: usize,
    /// Default `Three`. Ignored by `BeadSpring`.
    #[serde(default = "default_stencil")]
    pub stencil: Stencil,
}

/// External forces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
pub enum Environment {
    /// No external force.
    #[default]
    FreeSpace,
    /// Spherical Earth, mu in m^3/s^2 (report: 3.986e14).
    PointEarth { mu_m3_s2: f64 },
}

impl Environment {
    /// The force model of this environment (built once; every formulation takes it).
    pub fn force(&self) -> EnvironmentForce {
        match *self {
            Environment::FreeSpace => EnvironmentForce::None(NoForce),
            Environment::PointEarth { mu_m3_s2 } => {
                EnvironmentForce::Point(PointGravity { mu: mu_m3_s2 })
            }
        }
    }

    /// Short human name ("free space", "point Earth") for views.
    pub fn name(&self) -> &'static str {
        match self {
            Environment::FreeSpace => "free space",
            Environment::PointEarth { .. } => "point Earth",
        }
    }

    /// Gravitational parameter of the central body, m^3/s^2, when there is one (the CM
    /// orbit, the Kepler set-up and the orbit cases need it).
    pub fn central_mu(&self) -> Option<f64> {
        self.force().central_mu()
    }
}

/// CM orbit given by perigee and apogee radius (from the Earth's centre); the CM starts at
/// perigee.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitSpec {
    pub perigee_radius_m: f64,
    pub apogee_radius_m: f64,
}

/// Initial shape of the tether.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum InitialShape {
    /// Straight, uniform strain (cases 5-6, section C: "uniform strain 0.4 %").
    UniformStrain { strain: f64 },
    /// Section 5.0 closed form: the strain that balances the centripetal load of a steady
    /// rotation about the CM at `rotation_rate_rad_s` (gravity gradient ignored).
    SteadyRotation,
    /// Case 1: string between two fixed ends, uniform pre-strain, in its first transverse
    /// mode y = amplitude sin(pi s/L), at rest.
    StringMode { strain: f64, amplitude_m: f64 },
}

/// Initial state: shape, rigid rotation rate about the CM (about the orbit normal +z,
/// prograde positive) and, in orbit, the CM orbit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialState {
    pub shape: InitialShape,
    /// Rigid rotation rate about the CM, rad/s. Default 0.
    #[serde(default)]
    pub rotation_rate_rad_s: f64,
    /// CM orbit (required with `PointEarth`; must be absent in free space, where the CM starts
    /// at the origin at rest).
    #[serde(default)]
    pub orbit: Option<OrbitSpec>,
}

/// Validation cases of section B Table 2 (plus the steady-rotation check of issue 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ValidationCase {
    Case1String,
    Case2Convergence,
    Case3RkVsAbm,
    Case4Stencil,
    Case5a,
    Case5b,
    Case5c,
    Case6Orbit,
    Rma,
    SteadyRotation,
    /// Reel-in of a rotating tether: spin-up by angular-momentum conservation.
    ReelSpinUp,
}

impl ValidationCase {
    /// Why the case needs a rotating tether (`None`: it does not).
    pub fn rotation_requirement(self) -> Option<&'static str> {
        match self {
            ValidationCase::Case5b | ValidationCase::Case5c => Some(
                "is a tether rotating in free space (section 2.3: 0.01 rad/s); its swing is checked against the section 5.0 steady rotation and its beating study needs the spin",
            ),
            ValidationCase::Rma | ValidationCase::SteadyRotation => Some(
                "starts from the section 5.0 steady rotation, which needs a rate",
            ),
            ValidationCase::ReelSpinUp => {
                Some("measures the spin-up ratio w/w_0, which needs w_0 != 0")
            }
            _ => None,
        }
    }
}

impl Validate for TetherScenario {
    fn validate(&self, c: &mut Checker) {
        self.validate_model(c);
        self.validate_initial(c);
        self.validate_reeling(c);
        let integ_ok = c.at("integrator", |c| {
            let before = c.violations.len();
            self.integrator.validate(c);
            c.violations.len() == before
        });
        let dur_ok = c.positive("duration_s", self.duration_s, "s");
        let smp_ok = c.positive("sample_interval_s", self.sample_interval_s, "s");
        c.finite_in("max_strain", self.max_strain, 1e-6, 10.0, "");
        if !(1..=MAX_STEPS_LIMIT).contains(&self.max_steps) {
            c.fail(
                "max_steps",
                format!("is {}", self.max_steps),
                format!("an integer in [1, {MAX_STEPS_LIMIT:e}]"),
                "the step-count cap; default 10000000",
            );
        } else if integ_ok && dur_ok && smp_ok {
            self.validate_run_length(c);
        }
    }
}

impl TetherScenario {
    /// Name, tether, end bodies, discretisation and the formulation's restrictions.
    fn validate_model(&self, c: &mut Checker) {
        if self.name.trim().is_empty() {
            c.fail(
                "name",
                "is empty",
                "a short identifier",
                "name the scenario",
            );
        }
        c.at("tether", |c| self.tether.validate(c));
        for (f, b) in [("end_0", &self.end_0), ("end_1", &self.end_1)] {
            if let EndBody::Mass(m) = b {
                c.finite_in(f, *m, 0.0, 1e9, "kg");
            }
        }
        let n = self.model.nodes;
        c.at("model", |c| {
            let min = match self.model.formulation {
                TetherModel::Continuum | TetherModel::ContinuumRigidRelative => {
                    self.model.stencil.min_nodes()
                }
                TetherModel::BeadSpring | TetherModel::ContinuumStaggered => 3,
            };
            if n < min || n > 100_000 {
                c.fail(
                    "nodes",
                    format!("is {n}"),
                    format!("an integer in [{min}, 100000]"),
                    "the 5-point SBP stencil needs at least 9 nodes",
                );
            }
        });
        for (k, d) in self.design_nodes.iter().enumerate() {
            c.at(&format!("design_nodes[{k}]"), |c| {
                if d.node == 0 || d.node + 1 >= n {
                    c.fail(
                        "node",
                        format!("is {}", d.node),
                        format!("an interior node index in [1, {}]", n.saturating_sub(2)),
                        "masses at the ends belong in end_0 / end_1",
                    );
                }
                c.finite_in("mass_kg", d.mass_kg, 0.0, 1e9, "kg");
            });
        }
        if self.model.formulation == TetherModel::ContinuumRigidRelative
            && (self.reeling.is_some()
                || self.end_0 == EndBody::Fixed
                || self.end_1 == EndBody::Fixed)
        {
            c.fail(
                "model.formulation",
                "is ContinuumRigidRelative with reeling or a Fixed end",
                "Continuum for those",
                "the rigid reference assumes a free, fixed-length tether",
            );
        }
        if self.model.formulation == TetherModel::ContinuumStaggered
            && self.tether.area_moment_m4 > 0.0
        {
            c.fail(
                "tether.area_moment_m4",
                "is set with formulation ContinuumStaggered",
                "area_moment_m4 = 0, or formulation Continuum",
                "the staggered scheme has no bending term (curvature lives on the collocated grid)",
            );
        }
        if !self.design_nodes.is_empty()
            && !matches!(
                self.model.formulation,
                TetherModel::BeadSpring | TetherModel::ContinuumStaggered
            )
        {
            c.fail(
                "design_nodes",
                format!("are set with formulation {:?}", self.model.formulation),
                "no interior design nodes, or formulation BeadSpring or ContinuumStaggered",
                "a point mass makes chi = r' jump at the node, which the collocated r-v-chi \
                 stencils cannot represent; use BeadSpring, or put the masses at the ends",
            );
        }
        let both_zero = matches!(self.end_0, EndBody::Mass(m) if m == 0.0)
            && matches!(self.end_1, EndBody::Mass(m) if m == 0.0);
        if both_zero && self.tether.mass_per_length_kg_m <= 0.0 {
            c.fail(
                "end_0",
                "and end_1 are massless with a massless tether",
                "some mass",
                "",
            );
        }
    }

    /// Environment, initial shape, rotation rate and orbit.
    fn validate_initial(&self, c: &mut Checker) {
        if let Environment::PointEarth { mu_m3_s2 } = self.environment {
            c.at("environment", |c| {
                c.finite_in("mu_m3_s2", mu_m3_s2, 1e5, 1e20, "m^3/s^2")
            });
        }
        c.at("initial", |c| {
            match &self.initial.shape {
                InitialShape::UniformStrain { strain } => {
                    c.finite_in("shape.strain", *strain, -0.5, 0.5, "");
                }
                InitialShape::SteadyRotation => {}
                InitialShape::StringMode {
                    strain,
                    amplitude_m,
                } => {
                    c.finite_in("shape.strain", *strain, 1e-9, 0.5, "");
                    c.finite_in("shape.amplitude_m", *amplitude_m, -1e6, 1e6, "m");
                    if self.end_0 != EndBody::Fixed || self.end_1 != EndBody::Fixed {
                        c.fail(
                            "shape",
                            "is StringMode but an end is not Fixed",
                            "end_0: Fixed, end_1: Fixed",
                            "case 1 is a string fixed at both ends",
                        );
                    }
                }
            }
            let rate_ok = c.finite_in(
                "rotation_rate_rad_s",
                self.initial.rotation_rate_rad_s,
                -10.0,
                10.0,
                "rad/s",
            );
            if rate_ok && self.initial.rotation_rate_rad_s == 0.0 {
                if let Some((case, need)) = self.case.and_then(|k| k.rotation_requirement().map(|r| (k, r))) {
                    c.fail(
                        "rotation_rate_rad_s",
                        format!("is 0 with case {case:?}"),
                        "a non-zero rotation rate, e.g. 0.01 rad/s (section 2.3)",
                        format!("{case:?} {need}; set rotation_rate_rad_s, or remove `case` for a plain run"),
                    );
                } else if self.initial.shape == InitialShape::SteadyRotation {
                    c.fail(
                        "rotation_rate_rad_s",
                        "is 0 with shape SteadyRotation",
                        "a non-zero rotation rate",
                        "a steady rotation needs a rate (section 5.0); for a tether at rest use UniformStrain(strain: 0.0)",
                    );
                }
            }
            match (&self.environment, &self.initial.orbit) {
                (Environment::PointEarth { .. }, None) => c.fail(
                    "orbit",
                    "is missing with environment PointEarth",
                    "orbit: Some((perigee_radius_m: .., apogee_radius_m: ..))",
                    "the CM starts at perigee of this orbit",
                ),
                (Environment::FreeSpace, Some(_)) => c.fail(
                    "orbit",
                    "is given in FreeSpace",
                    "no orbit in free space",
                    "set environment: PointEarth(mu_m3_s2: 3.986e14)",
                ),
                (_, Some(o)) => c.at("orbit", |c| {
                    let a = c.finite_in("perigee_radius_m", o.perigee_radius_m, 6.0e6, 1e10, "m");
                    let b = c.finite_in("apogee_radius_m", o.apogee_radius_m, 6.0e6, 1e10, "m");
                    if a && b && o.apogee_radius_m < o.perigee_radius_m {
                        c.fail(
                            "apogee_radius_m",
                            "is below perigee",
                            ">= perigee_radius_m",
                            "swap them",
                        );
                    }
                }),
                _ => {}
            }
        });
    }

    /// Reeling rates, formulation, remaining length and deployer masses.
    fn validate_reeling(&self, c: &mut Checker) {
        if let Some(r) = &self.reeling {
            c.at("reeling", |c| {
                let a = c.finite_in("rate_0_m_s", r.rate_0_m_s, -1e4, 1e4, "m/s");
                let b = c.finite_in("rate_1_m_s", r.rate_1_m_s, -1e4, 1e4, "m/s");
                if !(a && b) {
                    return;
                }
                if self.model.formulation != TetherModel::Continuum {
                    c.fail(
                        "",
                        format!("is set with {:?}", self.model.formulation),
                        "formulation Continuum",
                        "reeling uses the xi = s/l(t) continuum form",
                    );
                }
                if self.tether.area_moment_m4 > 0.0 {
                    c.fail(
                        "",
                        "is combined with bending",
                        "area_moment_m4 = 0",
                        "not implemented together",
                    );
                }
                let t = self.duration_s.max(0.0);
                let l_end = self.tether.length_m + (r.rate_0_m_s + r.rate_1_m_s) * t;
                if l_end < 0.2 * self.tether.length_m {
                    c.fail(
                        "",
                        format!("shortens the tether to {l_end} m by the end"),
                        "at least 20 % of length_m left",
                        "shorten duration_s or the rates",
                    );
                }
                for (f, rate, b) in [
                    ("rate_0_m_s", r.rate_0_m_s, &self.end_0),
                    ("rate_1_m_s", r.rate_1_m_s, &self.end_1),
                ] {
                    if rate == 0.0 {
                        continue;
                    }
                    match b {
                        EndBody::Mass(m)
                            if *m - self.tether.mass_per_length_kg_m * rate * t > 0.0
                                && *m > 0.0 => {}
                        _ => c.fail(
                            f,
                            "reels at a Fixed, massless or exhausted end body",
                            "a Mass(m) end with m > rho A rate duration",
                            "the deployer must be a body with tether to pay out",
                        ),
                    }
                }
            });
        }
    }
}

impl TetherScenario {
    /// The guards against runs that would never end in practice (issue 8 §4): step count,
    /// adaptive minimum step, sample interval against the step, memory.
    fn validate_run_length(&self, c: &mut Checker) {
        let before = c.violations.len();
        let cap = self.max_steps as f64;
        let steps = self.step_bound();
        let m = self.integrator.method;
        if m.is_adaptive() {
            if steps > cap {
                c.fail(
                    "integrator.dt_min_s",
                    format!(
                        "is {} s: an adaptive {m:?} run of {} s may take up to {steps:e} steps at that step",
                        num(self.integrator.dt_min_s),
                        num(self.duration_s)
                    ),
                    format!(
                        "dt_min_s >= duration_s / max_steps = {:e} s (at most max_steps = {} steps)",
                        self.duration_s / cap,
                        self.max_steps
                    ),
                    "raise integrator.dt_min_s (the minimum-step guard of adaptive methods), shorten duration_s, or raise max_steps",
                );
            }
        } else if steps > cap {
            c.fail(
                "duration_s",
                format!(
                    "is {} s: {steps:e} fixed steps of dt_s = {} s",
                    num(self.duration_s),
                    num(self.integrator.dt_s)
                ),
                format!(
                    "at most max_steps = {} steps, i.e. duration_s <= {:e} s at this dt_s",
                    self.max_steps,
                    cap * self.integrator.dt_s
                ),
                "shorten duration_s, raise integrator.dt_s (within the stability bound), or raise max_steps (the override, up to 1e12)",
            );
        }
        let step = if m.is_adaptive() {
            self.integrator.dt_min_s
        } else {
            self.integrator.dt_s
        };
        let step_name = if m.is_adaptive() {
            "integrator.dt_min_s"
        } else {
            "integrator.dt_s"
        };
        if self.sample_interval_s < step {
            c.fail(
                "sample_interval_s",
                format!(
                    "is {} s, below the step ({step_name} = {} s)",
                    num(self.sample_interval_s),
                    num(step)
                ),
                format!("sample_interval_s >= {} s", num(step)),
                "a sample can be emitted at most once per step; use the step or a multiple of it",
            );
        }
        let mem = self.memory_estimate_bytes();
        if c.violations.len() == before && mem > MEMORY_LIMIT_BYTES {
            let samples = (self.duration_s / self.sample_interval_s).ceil();
            let field = if samples * (512.0 + 48.0 * self.model.nodes as f64) > 0.5 * mem {
                "sample_interval_s"
            } else {
                "model.nodes"
            };
            c.fail(
                field,
                format!(
                    "plans {:.1} GiB of memory ({} nodes, {m:?}, {samples} samples)",
                    mem / 1024f64.powi(3),
                    self.model.nodes
                ),
                format!(
                    "at most {:.0} GiB (MEMORY_LIMIT_BYTES)",
                    MEMORY_LIMIT_BYTES / 1024f64.powi(3)
                ),
                if field == "model.nodes" {
                    "use fewer nodes (or an explicit method instead of BDF)"
                } else {
                    "raise sample_interval_s (fewer kept samples) or shorten duration_s"
                },
            );
        }
    }
}

impl Validate for TetherProperties {
    fn validate(&self, c: &mut Checker) {
        c.finite_in("length_m", self.length_m, 1e-3, 1e8, "m");
        c.finite_in(
            "mass_per_length_kg_m",
            self.mass_per_length_kg_m,
            1e-9,
            1e6,
            "kg/m",
        );
        c.finite_in("youngs_modulus_pa", self.youngs_modulus_pa, 1.0, 1e13, "Pa");
        c.finite_in("area_m2", self.area_m2, 1e-12, 10.0, "m^2");
        if self.modulus_source.trim().is_empty() {
            c.fail(
                "modulus_source",
                "is empty",
                "the source of youngs_modulus_pa",
                "the report gives no modulus; cite a datasheet",
            );
        }
        c.finite_in(
            "strain_rate_damping_s",
            self.strain_rate_damping_s,
            0.0,
            1e3,
            "s",
        );
        c.finite_in("area_moment_m4", self.area_moment_m4, 0.0, 1.0, "m^4");
    }
}
