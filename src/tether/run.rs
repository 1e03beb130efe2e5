//! The run API: build a model from a scenario, integrate, stream decimated [`Sample`]s,
//! guard against NaN/inf and runaway strain, and summarise. Memory does not grow with the
//! number of steps: samples go to the caller's sink and are not kept.

use std::ops::ControlFlow;

use serde::{Deserialize, Serialize};

use super::bead::BeadSpring;
use super::continuum::{Continuum, TetherParams};
use super::fast::{fast_force, AosState, NotFast, StepState};
use super::init::{initial_state, InitialLayout};
use super::scenario::{Stencil, TetherModel, TetherScenario};
use super::staggered::Staggered;
pub use super::system::TensionLocation;
use super::system::TetherSystem;
use super::{FastRk4, ForceModel, RigidRelative, TetherError};
use crate::integrate::{integrate, IntegrateError, Method, Stats};
use crate::monitor::Monitor;
use crate::validate::{Checker, Validate};

/// Osculating orbit elements of the CM (two-body, about the central body).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OrbitElements {
    pub semi_major_axis_m: f64,
    pub eccentricity: f64,
    pub periapsis_radius_m: f64,
    pub apoapsis_radius_m: f64,
    pub inclination_rad: f64,
    /// Orbital period, s (NaN when unbound).
    pub period_s: f64,
    /// Distance of the CM from the central body, m.
    pub radius_m: f64,
}

/// Scalar diagnostics of one state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    pub kinetic_j: f64,
    pub elastic_j: f64,
    pub potential_j: f64,
    /// kinetic + elastic + potential, J.
    pub energy_j: f64,
    /// Total angular momentum about the origin (Earth centre), kg m^2/s.
    pub angular_momentum_kg_m2_s: [f64; 3],
    /// Angular momentum about the CM (spin), kg m^2/s.
    pub spin_angular_momentum_kg_m2_s: [f64; 3],
    /// Sum of the chord lengths between consecutive nodes, m (section 2.2.2's metric).
    pub stretched_length_m: f64,
    /// stretched_length / L - 1.
    pub mean_strain: f64,
    pub max_strain: f64,
    pub max_strain_node: usize,
    pub cm_position_m: [f64; 3],
    pub cm_velocity_m_s: [f64; 3],
    /// Node at s = L (the capture tip of the RMA).
    pub tip_position_m: [f64; 3],
    pub tip_velocity_m_s: [f64; 3],
    /// In-plane (about +z) signed distance of the mid node ((n-1)/2) from the end-to-end
    /// chord, m (Figs. 2.3-2 etc.; node 12 of 23 in the report's 1-based count).
    pub transverse_mid_m: f64,
    /// Same for the quarter node ((n-1)/4; node 6 of 23).
    pub transverse_quarter_m: f64,
    /// Inertial in-plane angle of the chord from end 0 to end 1, rad.
    pub chord_angle_rad: f64,
    /// max_i |(r_{i+1} - r_i)/ds - (chi_i + chi_{i+1})/2| (continuum only, else 0): the drift from chi = r', which
    /// the r-v-chi state does not enforce; its growth flags the odd-even (checkerboard)
    /// decoupling of the collocated central differences (see `beating_study`).
    pub compatibility_residual: f64,
    /// CM orbit elements, when the force model is a central field.
    pub orbit: Option<OrbitElements>,
}

/// One decimated output record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub t_s: f64,
    pub positions_eci_m: Vec<[f64; 3]>,
    /// Node positions relative to the CM, m.
    pub positions_cm_m: Vec<[f64; 3]>,
    /// Tension magnitudes, N (see `tension_location`).
    pub tension_n: Vec<f64>,
    pub tension_location: TensionLocation,
    pub diagnostics: Diagnostics,
}

/// The explicit stability estimate computed before a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CflEstimate {
    /// Axial wave speed sqrt(EA / rho A), m/s.
    pub wave_speed_m_s: f64,
    /// Node spacing, m.
    pub ds_m: f64,
    /// Wave transit time of one cell, ds / c, s.
    pub courant_dt_s: f64,
    /// Highest discrete angular frequency (axial, and bending if on), rad/s.
    pub omega_max_rad_s: f64,
    /// Largest stable fixed step of the chosen explicit method, s (None for adaptive / BDF,
    /// which choose their own step).
    pub stable_dt_s: Option<f64>,
    /// The scenario's dt, s.
    pub dt_s: f64,
    /// True when dt exceeds `stable_dt_s`.
    pub exceeds: bool,
    /// Human-readable line for the UI.
    pub note: String,
}

/// What a run did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    pub scenario: String,
    pub formulation: TetherModel,
    pub stencil: Stencil,
    pub nodes: usize,
    pub method: Method,
    pub cfl: CflEstimate,
    /// Warnings raised before or during the run (e.g. dt above the CFL bound).
    pub warnings: Vec<String>,
    /// Work counters, and which path and instruction set ran (`stats.path`, `stats.isa`).
    pub stats: Stats,
    /// Why the fused RK4 path was not taken (`None` when it was): issue 17, no silent
    /// fall-back. Written, not read back (a force part is named by a `&'static str`).
    #[serde(default, skip_deserializing)]
    pub not_fast: Option<NotFast>,
    /// Time reached, s.
    pub t_end_s: f64,
    /// True when the monitor cancelled the run (the summary covers what was done).
    pub cancelled: bool,
    pub samples_emitted: usize,
    pub initial: Diagnostics,
    /// Diagnostics at `t_end_s` (serialised as `final`).
    #[serde(rename = "final")]
    pub final_: Diagnostics,
    /// max |E(t) - E(0)| / scale over the samples, scale = kinetic energy of the motion
    /// relative to the CM plus elastic energy at t = 0 (the orbital energy would hide drift).
    pub energy_drift_rel: f64,
    /// max |H(t) - H(0)| / |H(0)| over the samples.
    pub angular_momentum_drift_rel: f64,
    pub min_length_m: f64,
    pub max_length_m: f64,
}

/// Imaginary-axis stability limit (omega dt) of the fixed-step methods on undamped waves:
/// RK4 2*sqrt(2) (|R(iy)| <= 1 for y <= 2.828); ABM4 in PECE mode is weakly unstable
/// above y = 0.18 (growth per step of its principal root, from its characteristic recursion:
/// 3.5e-6 at 0.2, 9.4e-5 at 0.3, 9e-4 at 0.45 -- the RMA with n = 100 blows up at
/// dt = 0.025 s, y = 0.30, in the work-precision bench), so we quote 0.18; Butcher's RK6 is *weakly unstable* on the whole imaginary axis
/// (|R(i)| = 1.00054, |R(0.5 i)| = 1 + 2.4e-6 per step), so we quote 0.5, where the growth
/// stays below a factor ~1.3 over 1e5 steps.
fn imaginary_axis_limit(m: Method) -> Option<f64> {
    match m {
        Method::Rk4 => Some(2.0 * std::f64::consts::SQRT_2),
        Method::Abm4 => Some(0.18),
        Method::Rk6 => Some(0.5),
        _ => None,
    }
}

/// CFL / stability estimate for a scenario (before the run). The highest axial frequency
/// of the central-difference continuum is c k_max / ds with k_max the stencil's largest
/// modified wavenumber; the bead-spring chain's is 2 c / ds; bending adds
/// sqrt(EI/rho A) (k_max/ds)^2.
pub fn cfl_estimate(s: &TetherScenario) -> CflEstimate {
    let t = &s.tether;
    let ea = t.youngs_modulus_pa * t.area_m2;
    let c = (ea / t.mass_per_length_kg_m).sqrt();
    // while reeling in, the cells shrink: use the shortest length of the run
    let lmin = match &s.reeling {
        Some(r) => t
            .length_m
            .min(t.length_m + (r.rate_0_m_s + r.rate_1_m_s) * s.duration_s),
        None => t.length_m,
    };
    let ds = lmin / (s.model.nodes.max(2) - 1) as f64;
    let k = match s.model.formulation {
        TetherModel::Continuum | TetherModel::ContinuumRigidRelative => {
            s.model.stencil.max_wavenumber()
        }
        TetherModel::BeadSpring | TetherModel::ContinuumStaggered => 2.0,
    };
    let mut w = c * k / ds;
    if t.area_moment_m4 > 0.0 && s.model.formulation == TetherModel::Continuum {
        let cb = (t.youngs_modulus_pa * t.area_moment_m4 / t.mass_per_length_kg_m).sqrt();
        w = w.max(cb * (k / ds) * (k / ds) * 2.0);
    }
    let stable = imaginary_axis_limit(s.integrator.method).map(|y| y / w);
    let dt = s.integrator.dt_s;
    let exceeds = stable.is_some_and(|b| dt > b);
    let note = match stable {
        Some(b) => format!(
            "c = {c:.1} m/s, ds = {ds:.2} m, ds/c = {:.4} s, stable dt <= {b:.4} s for {:?}; dt = {dt} s{}",
            ds / c,
            s.integrator.method,
            if exceeds { " EXCEEDS the bound" } else { "" }
        ),
        None => format!(
            "c = {c:.1} m/s, ds = {ds:.2} m, ds/c = {:.4} s; {:?} chooses its own step",
            ds / c,
            s.integrator.method
        ),
    };
    CflEstimate {
        wave_speed_m_s: c,
        ds_m: ds,
        courant_dt_s: ds / c,
        omega_max_rad_s: w,
        stable_dt_s: stable,
        dt_s: dt,
        exceeds,
        note,
    }
}

/// Shared model parameters from a scenario (also `TetherParams::from_scenario`).
pub(crate) fn params(s: &TetherScenario) -> TetherParams {
    let t = &s.tether;
    TetherParams {
        nodes: s.model.nodes,
        length_m: t.length_m,
        rho_a: t.mass_per_length_kg_m,
        ea: t.youngs_modulus_pa * t.area_m2,
        damping_c: t.strain_rate_damping_s,
        ei: t.youngs_modulus_pa * t.area_moment_m4,
        slack: t.slack,
        end_0: s.end_0.clone(),
        end_1: s.end_1.clone(),
        design_nodes: s.design_nodes.iter().map(|d| (d.node, d.mass_kg)).collect(),
        reel_rates_m_s: s
            .reeling
            .as_ref()
            .map_or([0.0; 2], |r| [r.rate_0_m_s, r.rate_1_m_s]),
    }
}

impl TetherParams {
    /// The model parameters a scenario describes (what [`run`] builds its model from).
    pub fn from_scenario(s: &TetherScenario) -> TetherParams {
        params(s)
    }
}

/// Validate a scenario, returning the typed error on failure.
pub(crate) fn check(s: &TetherScenario) -> Result<(), TetherError> {
    let mut c = Checker::new();
    s.validate(&mut c);
    if c.is_ok() {
        Ok(())
    } else {
        Err(TetherError::Invalid(c.violations))
    }
}

/// Run a scenario: validate, estimate CFL, build the model it names, integrate to
/// `duration_s`, call `sink` with a [`Sample`] every `sample_interval_s` (and at t = 0 and at
/// the end), poll `monitor` for progress and cancel.
pub fn run(
    s: &TetherScenario,
    monitor: &dyn Monitor,
    sink: &mut dyn FnMut(&Sample),
) -> Result<RunSummary, TetherError> {
    check(s)?;
    let p = params(s);
    // The force is built once from the environment; each formulation takes it as it is.
    let force = s.environment.force();
    match s.model.formulation {
        TetherModel::Continuum => {
            let m = Continuum::new(&p, s.model.stencil, force);
            let fast = FastRk4::try_new_three(&m);
            run_fast(s, m, fast, monitor, sink)
        }
        TetherModel::ContinuumStaggered => {
            let m = Staggered::new(&p, force);
            let fast = FastRk4::try_new(&m);
            run_fast(s, m, fast, monitor, sink)
        }
        TetherModel::BeadSpring => {
            run_with_model(s, BeadSpring::new(&p, force), monitor, sink).map(|r| r.why(s))
        }
        TetherModel::ContinuumRigidRelative => {
            let inner = Continuum::new(&p, s.model.stencil, force);
            let lay = initial_state(s, inner.node_masses())?;
            run_with_model(s, RigidRelative::new(inner, &lay), monitor, sink).map(|r| r.why(s))
        }
    }
}

impl RunSummary {
    /// The summary of [`run`]'s generic path with the reason it was taken.
    fn why(mut self, s: &TetherScenario) -> Self {
        self.not_fast = fast_path(s).err();
        self
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Two-body elements of a CM state about a central body with parameter `mu`.
pub(crate) fn orbit_elements(r: [f64; 3], v: [f64; 3], mu: f64) -> OrbitElements {
    let rn = norm(r);
    let h = cross(r, v);
    let en = 0.5 * dot(v, v) - mu / rn;
    let a = -mu / (2.0 * en);
    let vxh = cross(v, h);
    let e = [
        vxh[0] / mu - r[0] / rn,
        vxh[1] / mu - r[1] / rn,
        vxh[2] / mu - r[2] / rn,
    ];
    let ecc = norm(e);
    let hn = norm(h);
    OrbitElements {
        semi_major_axis_m: a,
        eccentricity: ecc,
        periapsis_radius_m: a * (1.0 - ecc),
        apoapsis_radius_m: a * (1.0 + ecc),
        inclination_rad: if hn > 0.0 {
            libm::acos((h[2] / hn).clamp(-1.0, 1.0))
        } else {
            0.0
        },
        period_s: if a > 0.0 {
            2.0 * std::f64::consts::PI * (a * a * a / mu).sqrt()
        } else {
            f64::NAN
        },
        radius_m: rn,
    }
}

/// Diagnostics of state `y` of `m`.
pub fn diagnostics<S: TetherSystem>(m: &S, y: &[f64]) -> Diagnostics {
    let n = m.nodes();
    let w = m.node_masses();
    let mt: f64 = w.iter().sum();
    let mut cm = [0.0; 3];
    let mut vcm = [0.0; 3];
    let mut ke = 0.0;
    let mut pe = 0.0;
    let mut h = [0.0; 3];
    for (i, wi) in w.iter().enumerate() {
        let r = m.pos(y, i);
        let v = m.vel(y, i);
        for k in 0..3 {
            cm[k] += wi * r[k];
            vcm[k] += wi * v[k];
        }
        ke += 0.5 * wi * dot(v, v);
        pe += wi * m.force().potential_per_mass(&r);
        let c = cross(r, v);
        for k in 0..3 {
            h[k] += wi * c[k];
        }
    }
    for k in 0..3 {
        cm[k] /= mt;
        vcm[k] /= mt;
    }
    let mut hs = [0.0; 3];
    for (i, wi) in w.iter().enumerate() {
        let c = cross(sub(m.pos(y, i), cm), sub(m.vel(y, i), vcm));
        for k in 0..3 {
            hs[k] += wi * c[k];
        }
    }
    let el = m.elastic_energy(y);
    let mut len = 0.0;
    for i in 0..n - 1 {
        len += norm(sub(m.pos(y, i + 1), m.pos(y, i)));
    }
    let (mx, mxn) = m.max_strain(y);
    let r0 = m.pos(y, 0);
    let r1 = m.pos(y, n - 1);
    let chord = sub(r1, r0);
    let cl = norm(chord).max(f64::MIN_POSITIVE);
    let u = [chord[0] / cl, chord[1] / cl, chord[2] / cl];
    let transverse = |k: usize| cross(u, sub(m.pos(y, k), r0))[2];
    Diagnostics {
        kinetic_j: ke,
        elastic_j: el,
        potential_j: pe,
        energy_j: ke + el + pe,
        angular_momentum_kg_m2_s: h,
        spin_angular_momentum_kg_m2_s: hs,
        stretched_length_m: len,
        mean_strain: len / m.length_now() - 1.0,
        max_strain: mx,
        max_strain_node: mxn,
        cm_position_m: cm,
        cm_velocity_m_s: vcm,
        tip_position_m: r1,
        tip_velocity_m_s: m.vel(y, n - 1),
        transverse_mid_m: transverse((n - 1) / 2),
        transverse_quarter_m: transverse((n - 1) / 4),
        chord_angle_rad: libm::atan2(chord[1], chord[0]),
        compatibility_residual: m.compatibility_residual(y),
        orbit: m.force().central_mu().map(|mu| orbit_elements(cm, vcm, mu)),
    }
}

fn sample<S: TetherSystem>(
    m: &S,
    y: &[f64],
    t: f64,
    d: Diagnostics,
    tbuf: &mut Vec<f64>,
) -> Sample {
    let n = m.nodes();
    let pos: Vec<[f64; 3]> = (0..n).map(|i| m.pos(y, i)).collect();
    let cm = d.cm_position_m;
    let rel = pos.iter().map(|&p| sub(p, cm)).collect();
    let loc = m.tensions(y, tbuf);
    Sample {
        t_s: t,
        positions_eci_m: pos,
        positions_cm_m: rel,
        tension_n: tbuf.clone(),
        tension_location: loc,
        diagnostics: d,
    }
}

/// Energy normalisation of the drift: kinetic energy relative to the CM plus elastic.
fn energy_scale<S: TetherSystem>(m: &S, y: &[f64], d: &Diagnostics) -> f64 {
    let w = m.node_masses();
    let mut k = 0.0;
    for (i, wi) in w.iter().enumerate() {
        let dv = sub(m.vel(y, i), d.cm_velocity_m_s);
        k += 0.5 * wi * dot(dv, dv);
    }
    (k + d.elastic_j).max(f64::MIN_POSITIVE)
}

/// Run an already-built model (any [`TetherSystem`], e.g. a custom [`ForceModel`]) with the
/// scenario's initial state, integrator and output settings. See [`run`].
pub fn run_with_model<S: TetherSystem>(
    s: &TetherScenario,
    mut model: S,
    monitor: &dyn Monitor,
    sink: &mut dyn FnMut(&Sample),
) -> Result<RunSummary, TetherError> {
    check(s)?;
    let layout = initial_state(s, model.node_masses())?;
    let mut y = model.state_from(&layout);
    run_from_state(s, &mut model, &mut y, monitor, sink, &layout)
}

/// Whether [`run`] integrates the scenario on the fused fixed-step RK4 path
/// ([`FastRk4`]) instead of the generic one, and if not, the first reason why: formulation
/// `ContinuumStaggered`, or `Continuum` with the 3-point stencil; method `Rk4`; a force the
/// kernels carry (the environment's [`ForceModel::parts`]: none or exactly point gravity);
/// no strain-rate damping, no slack, no bending, no reeling. The results are the same bits
/// as the generic path's (`tests/tether_fast.rs`); [`run_with_model`] always takes the
/// generic path.
pub fn fast_path(s: &TetherScenario) -> Result<(), NotFast> {
    match s.model.formulation {
        TetherModel::ContinuumStaggered => {}
        TetherModel::Continuum if s.model.stencil == Stencil::Three => {}
        TetherModel::Continuum => return Err(NotFast::FivePointStencil),
        TetherModel::BeadSpring | TetherModel::ContinuumRigidRelative => {
            return Err(NotFast::Formulation)
        }
    }
    fast_force(&s.environment.force())?;
    let why = [
        (s.integrator.method != Method::Rk4, NotFast::Method),
        (s.tether.strain_rate_damping_s != 0.0, NotFast::Damping),
        (s.tether.slack, NotFast::Slack),
        (s.tether.area_moment_m4 != 0.0, NotFast::Bending),
        (s.reeling.is_some(), NotFast::Reeling),
    ];
    match why.into_iter().find(|(b, _)| *b) {
        Some((_, w)) => Err(w),
        None => Ok(()),
    }
}

/// True when [`run`] takes the fused path ([`fast_path`] says why not).
pub fn uses_fast_path(s: &TetherScenario) -> bool {
    fast_path(s).is_ok()
}

/// The staggered and continuum arms of [`run`]: the fused RK4 path when the scenario
/// qualifies ([`uses_fast_path`]) and the model agrees (`fast`), else the generic one.
fn run_fast<S: TetherSystem>(
    s: &TetherScenario,
    mut model: S,
    fast: Result<FastRk4, NotFast>,
    monitor: &dyn Monitor,
    sink: &mut dyn FnMut(&Sample),
) -> Result<RunSummary, TetherError> {
    let why = fast_path(s).and(fast.as_ref().map(|_| ()).map_err(|w| *w));
    let (Ok(()), Ok(mut fast)) = (why, fast) else {
        return run_with_model(s, model, monitor, sink).map(|mut r| {
            r.not_fast = why.err();
            r
        });
    };
    check(s)?;
    let layout = initial_state(s, model.node_masses())?;
    let mut y = model.state_from(&layout);
    let cfg = &s.integrator;
    let mut r = run_driven(s, &mut model, &mut y, monitor, sink, &mut |_m, y, obs| {
        fast.integrate(cfg, 0.0, y, s.duration_s, obs)
    })?;
    r.not_fast = None;
    Ok(r)
}

/// The generic path: `integrate` with the scenario's integrator.
pub(crate) fn run_from_state<S: TetherSystem>(
    s: &TetherScenario,
    model: &mut S,
    y: &mut [f64],
    monitor: &dyn Monitor,
    sink: &mut dyn FnMut(&Sample),
    _layout: &InitialLayout,
) -> Result<RunSummary, TetherError> {
    run_driven(s, model, y, monitor, sink, &mut |m, y, obs| {
        integrate(m, &s.integrator, 0.0, y, s.duration_s, &mut |t, yy| {
            obs(t, &mut AosState(yy))
        })
    })
}

/// Observer of a driver: time and the state after a step.
type StepObserver<'a, S> = dyn FnMut(f64, &mut dyn StepState<S>) -> ControlFlow<()> + 'a;
/// A driver: integrate `y` of the model to the scenario's end, calling the observer.
type Driver<'a, S> = dyn FnMut(&mut S, &mut [f64], &mut StepObserver<'_, S>) -> Result<(Stats, f64), IntegrateError>
    + 'a;

/// The drifts and length range over the samples of a run.
struct Drifts {
    init_energy_j: f64,
    init_h: [f64; 3],
    e_scale: f64,
    h0: f64,
    energy: f64,
    angular_momentum: f64,
    lmin: f64,
    lmax: f64,
}

impl Drifts {
    fn new(init: &Diagnostics, e_scale: f64) -> Self {
        Self {
            init_energy_j: init.energy_j,
            init_h: init.angular_momentum_kg_m2_s,
            e_scale,
            h0: norm(init.angular_momentum_kg_m2_s).max(f64::MIN_POSITIVE),
            energy: 0.0,
            angular_momentum: 0.0,
            lmin: f64::INFINITY,
            lmax: f64::NEG_INFINITY,
        }
    }
    /// Take one sample's diagnostics into the drifts (and, with `lengths`, the range).
    fn record(&mut self, d: &Diagnostics, lengths: bool) {
        self.energy = self
            .energy
            .max((d.energy_j - self.init_energy_j).abs() / self.e_scale);
        let dh = sub(d.angular_momentum_kg_m2_s, self.init_h);
        self.angular_momentum = self.angular_momentum.max(norm(dh) / self.h0);
        if lengths {
            self.lmin = self.lmin.min(d.stretched_length_m);
            self.lmax = self.lmax.max(d.stretched_length_m);
        }
    }
}

/// The strain guard of the run loop: `Some` error when the largest strain `eps` (at
/// `node`, time `t`) is not finite or above the scenario's limit, with its likely cause.
fn strain_guard(
    t: f64,
    eps: f64,
    node: usize,
    limit: f64,
    cfl: &CflEstimate,
) -> Option<TetherError> {
    if eps.is_finite() && eps.abs() <= limit {
        return None;
    }
    let cause = if !eps.is_finite() {
        "the state became non-finite".to_string()
    } else if cfl.exceeds {
        format!("numerical instability: {}", cfl.note)
    } else {
        "physical runaway or too large a step; check stiffness, masses and the \
         initial state, or reduce dt_s"
            .to_string()
    };
    Some(if eps.is_finite() {
        TetherError::RunawayStrain {
            t_s: t,
            node,
            strain: eps,
            limit,
            cause,
        }
    } else {
        TetherError::NonFinite {
            t_s: t,
            node,
            cause,
        }
    })
}

/// The error of a driver that failed: a non-finite step becomes [`TetherError::NonFinite`]
/// with the largest strain of the last good state `y`, anything else the integrator's.
fn driver_error<S: TetherSystem>(
    e: IntegrateError,
    m: &S,
    y: &[f64],
    cfl: &CflEstimate,
) -> TetherError {
    match e {
        IntegrateError::NonFinite { t } => {
            let (eps, node) = m.max_strain(y);
            let cause = if cfl.exceeds {
                format!("numerical instability: {}", cfl.note)
            } else {
                format!("blow-up (largest strain {eps:e} at node {node} at the last good state)")
            };
            TetherError::NonFinite {
                t_s: t,
                node,
                cause,
            }
        }
        e => TetherError::Integrator(e),
    }
}

/// The run loop around a driver (generic or fused): guards, samples, drifts, summary.
fn run_driven<S: TetherSystem>(
    s: &TetherScenario,
    model: &mut S,
    y: &mut [f64],
    monitor: &dyn Monitor,
    sink: &mut dyn FnMut(&Sample),
    driver: &mut Driver<'_, S>,
) -> Result<RunSummary, TetherError> {
    let cfl = cfl_estimate(s);
    let mut warnings = Vec::new();
    if cfl.exceeds {
        warnings.push(format!(
            "dt_s above the explicit stability estimate: {}",
            cfl.note
        ));
    }
    let mut diag_model = model.clone();
    let init = diagnostics(&diag_model, y);
    let mut drifts = Drifts::new(&init, energy_scale(&diag_model, y, &init));
    let mut tbuf = Vec::with_capacity(model.nodes());
    let mut next_sample = 0.0;
    let mut samples = 0usize;
    let mut steps = 0u64;
    let mut cancelled = false;
    let mut failure: Option<TetherError> = None;
    let mut last_sampled_t = f64::NAN;
    let dur = s.duration_s;
    let mut obs = |t: f64, view: &mut dyn StepState<S>| -> ControlFlow<()> {
        steps += 1;
        let due = t >= next_sample - 1e-9 * s.sample_interval_s;
        if due || steps.is_multiple_of(8) {
            let (eps, node) = view.max_strain(&diag_model);
            if let Some(e) = strain_guard(t, eps, node, s.max_strain, &cfl) {
                failure = Some(e);
                return ControlFlow::Break(());
            }
        }
        if due {
            let yy = view.state();
            diag_model.set_time(t);
            let d = diagnostics(&diag_model, yy);
            drifts.record(&d, true);
            let smp = sample(&diag_model, yy, t, d, &mut tbuf);
            sink(&smp);
            samples += 1;
            last_sampled_t = t;
            // the next multiple of the interval after t, in one step (a loop of `+=` would
            // take t / interval iterations after a long adaptive step)
            let k = ((t + 1e-9 * s.sample_interval_s) / s.sample_interval_s).floor() + 1.0;
            next_sample = next_sample.max(k * s.sample_interval_s);
            monitor.report((t / dur).clamp(0.0, 1.0), "propagating tether");
        }
        if steps.is_multiple_of(256) && monitor.is_cancelled() {
            cancelled = true;
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    };
    let res = driver(model, y, &mut obs);
    if let Some(f) = failure {
        return Err(f);
    }
    let (stats, t_end) = res.map_err(|e| driver_error(e, &diag_model, y, &cfl))?;
    diag_model.set_time(t_end);
    let fin = diagnostics(&diag_model, y);
    if last_sampled_t != t_end {
        let d = fin.clone();
        drifts.record(&d, false);
        let smp = sample(&diag_model, y, t_end, d, &mut tbuf);
        sink(&smp);
        samples += 1;
    }
    monitor.report(
        if cancelled {
            (t_end / dur).clamp(0.0, 1.0)
        } else {
            1.0
        },
        "done",
    );
    let (lo, hi) = (
        drifts.lmin.min(fin.stretched_length_m),
        drifts.lmax.max(fin.stretched_length_m),
    );
    Ok(RunSummary {
        scenario: s.name.clone(),
        formulation: s.model.formulation,
        stencil: s.model.stencil,
        nodes: s.model.nodes,
        method: s.integrator.method,
        cfl,
        warnings,
        stats,
        not_fast: Some(NotFast::Requested),
        t_end_s: t_end,
        cancelled,
        samples_emitted: samples,
        initial: init,
        final_: fin,
        energy_drift_rel: drifts.energy,
        angular_momentum_drift_rel: drifts.angular_momentum,
        min_length_m: lo,
        max_length_m: hi,
    })
}
