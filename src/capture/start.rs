//! Start states of a capture campaign (issue 16 item 1; README "Capture windows").
//!
//! Every sample starts one facility orbit before capture with its CM at perigee. What the
//! tether looks like there is a choice the report makes once ("uniform strain (0.4 %
//! strain) one orbit prior to capture", section C) and which sets most of its window: a
//! uniform strain is far from the strain of a spinning tether (about 0.18 % at the tip to
//! 0.7 % near the CM for Table 2), so the tether rings axially at its first longitudinal
//! mode (35.7 s, `closed_form::longitudinal_period`) all orbit. On the eccentric orbit no
//! exact relative equilibrium exists (the gravity gradient changes around it), so each start
//! below names what it is:
//!
//! - [`StartState::UniformStrain`]: the report's start (section C), the default; it
//!   reproduces section C's campaigns bit for bit.
//! - [`StartState::QuasiStatic`]: the steady-rotation strain and velocity field at the start
//!   point, solved for each sample's own parameters: every node's axial acceleration
//!   relative to the CM equals the rigid rotation's −ω² ρ, with the gravity gradient at
//!   the start radius and orientation included. Seeded by the section 5.0 closed form with
//!   the linearised tidal term (`tether::init::steady_rotation_profile_tidal`), then, for the
//!   staggered and bead-spring models, Newton-polished on the model's own right-hand side
//!   (exact for the discretisation and for the full inverse-square gravity).
//! - [`StartState::Settled`]: the uniform start placed `settle_s` before the start point on
//!   the facility's Kepler orbit and flown with added axial (strain-rate) damping until
//!   the start point, where the damping is removed: a facility that damped its ring.
//! - [`StartState::ResidualRing`]: the quasi-static start with the first axial mode added
//!   at a stated amplitude and a random phase (its own stream, `sources::SourceId::RingPhase`):
//!   "how well damped must the tether be".
//!
//! What is held fixed across samples when a parameter is dispersed ([`HeldFixed`]): the
//! spin rate ω (what a facility measures directly: star trackers and gyros give the spin
//! phase and rate; the default) or the angular momentum H = Σ m ρ² ω of the start layout
//! (what a spin-up by reel or thrust leaves when the tether's properties differ from their
//! nominal; the facility infers it from ω and its estimated inertia).

use serde::{Deserialize, Serialize};

use super::flight::{FlightError, FlightPlan, SampleParams};
use crate::integrate::{integrate, OdeSystem};
use crate::tether::{
    initial_state, steady_rotation_profile_tidal, BeadSpring, Continuum, EndBody, InitialLayout,
    Staggered, Stencil, TetherModel, TetherParams, TetherScenario, TetherSystem,
};
use crate::validate::{Checker, Validate};

/// The start state of every sample (scenario field `start`). Default: the report's.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartConfig {
    /// Which start (see the module docs). Default `UniformStrain` (section C's start, with
    /// `system.initial_strain`).
    #[serde(default)]
    pub state: StartState,
    /// What is the same for every sample when the Table 1 parameters are dispersed.
    /// Default `SpinRate` (section C holds the spin rate of Table 2).
    #[serde(default)]
    pub held_fixed: HeldFixed,
}

/// The start states (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum StartState {
    /// Section C: straight, uniform strain `system.initial_strain`, rigid spin.
    #[default]
    UniformStrain,
    /// Steady-rotation strain and velocity at the start point for the sample's own
    /// parameters. `gravity_gradient`: include the tidal term at the start radius
    /// (true, the quasi-static start proper) or leave it out as the tether workbench's
    /// `SteadyRotation` does (false; for comparison).
    QuasiStatic { gravity_gradient: bool },
    /// The uniform start flown `settle_s` (s, 100..=100,000) before the start point with
    /// axial strain-rate damping `damping_time_s` (s, Kelvin-Voigt time, stress = E (ε + τ
    /// ε̇); 1e-4..=1; explicit RK4 needs τ ≲ 5.6 / (ω_max² dt) with ω_max ≈ 2 c / ds, about
    /// 0.1 s for n = 100, dt = 0.1 s), damping removed at the start point.
    Settled { damping_time_s: f64, settle_s: f64 },
    /// Quasi-static (with gravity gradient) plus the first axial mode at `amplitude_m`
    /// (m, 0..=1,000: the tip's distance from the CM, the ring's definition in
    /// `ring::ring_amplitude`) with a random phase per sample.
    ResidualRing { amplitude_m: f64 },
}

/// What is held fixed across samples (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum HeldFixed {
    /// Every sample spins at `system.spin_rate_rad_s`.
    #[default]
    SpinRate,
    /// Every sample has the nominal sample's angular momentum about its CM (start layout,
    /// at `system.spin_rate_rad_s`); its own spin rate follows.
    AngularMomentum,
}

/// The default start (serde's `skip_serializing_if`).
pub fn is_default(c: &StartConfig) -> bool {
    *c == StartConfig::default()
}

impl StartConfig {
    /// Short label for tables and exports.
    pub fn label(&self) -> String {
        let s = match self.state {
            StartState::UniformStrain => "uniform strain (report, section C)".to_string(),
            StartState::QuasiStatic {
                gravity_gradient: true,
            } => "quasi-static (steady rotation with gravity gradient)".into(),
            StartState::QuasiStatic {
                gravity_gradient: false,
            } => "quasi-static without gravity gradient".into(),
            StartState::Settled {
                damping_time_s,
                settle_s,
            } => format!("settled ({settle_s} s with damping {damping_time_s} s)"),
            StartState::ResidualRing { amplitude_m } => {
                format!("quasi-static + residual ring {amplitude_m} m")
            }
        };
        let h = match self.held_fixed {
            HeldFixed::SpinRate => "spin rate held fixed",
            HeldFixed::AngularMomentum => "angular momentum held fixed",
        };
        format!("{s}; {h}")
    }
}

impl Validate for StartConfig {
    fn validate(&self, c: &mut Checker) {
        c.at("state", |c| match self.state {
            StartState::UniformStrain | StartState::QuasiStatic { .. } => {}
            StartState::Settled {
                damping_time_s,
                settle_s,
            } => {
                c.finite_in("damping_time_s", damping_time_s, 1e-4, 1.0, "s");
                c.finite_in("settle_s", settle_s, 100.0, 100_000.0, "s");
            }
            StartState::ResidualRing { amplitude_m } => {
                c.finite_in("amplitude_m", amplitude_m, 0.0, 1000.0, "m");
            }
        });
    }
}

/// What one flight's start needs beyond the plan's uniform-strain fields.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StartSpec {
    pub config: StartConfig,
    /// The nominal parameters, whose angular momentum every sample keeps
    /// (`HeldFixed::AngularMomentum`); set by the campaign.
    pub reference: Option<SampleParams>,
    /// Phase of the residual ring's mode, rad (`StartState::ResidualRing`).
    pub ring_phase_rad: f64,
    /// Spin-phase knowledge error: the true start phase is the plan's plus this, rad.
    pub phase_error_rad: f64,
    /// Spin-rate knowledge error: the true spin rate is the sample's plus this, rad/s.
    pub rate_error_rad_s: f64,
}

fn rot(a: [f64; 3], c: f64, s: f64) -> [f64; 3] {
    [c * a[0] - s * a[1], s * a[0] + c * a[1], a[2]]
}

/// The start state of `model` (the flight's `start_state`): the plan's start, turned by the
/// plan's phase (plus the phase error) about the CM.
pub fn start_state<S: TetherSystem>(
    plan: &FlightPlan,
    ts: &TetherScenario,
    model: &S,
) -> Result<Vec<f64>, FlightError> {
    let phase = plan.phase_rad + plan.start.phase_error_rad;
    match plan.start.config.state {
        StartState::UniformStrain => {
            let lay = initial_state(ts, model.node_masses())?;
            Ok(model.state_from(&turned(lay, phase)))
        }
        StartState::QuasiStatic { gravity_gradient } => {
            let (lay, _) = quasi_static(plan, ts, model, phase, gravity_gradient)?;
            Ok(model.state_from(&lay))
        }
        StartState::ResidualRing { amplitude_m } => {
            let (mut lay, _) = quasi_static(plan, ts, model, phase, true)?;
            add_ring(ts, model, &mut lay, amplitude_m, plan.start.ring_phase_rad);
            Ok(model.state_from(&lay))
        }
        StartState::Settled {
            damping_time_s,
            settle_s,
        } => settled(plan, ts, model, phase, damping_time_s, settle_s),
    }
}

/// `lay` turned by `phase` about its CM (+z).
fn turned(mut lay: InitialLayout, phase: f64) -> InitialLayout {
    let (s, c) = libm::sincos(phase);
    let (cm, vcm) = (lay.cm, lay.v_cm);
    for i in 0..lay.r.len() {
        let dr = rot(sub(lay.r[i], cm), c, s);
        let dv = rot(sub(lay.v[i], vcm), c, s);
        lay.r[i] = [cm[0] + dr[0], cm[1] + dr[1], cm[2] + dr[2]];
        lay.v[i] = [vcm[0] + dv[0], vcm[1] + dv[1], vcm[2] + dv[2]];
        lay.chi[i] = rot(lay.chi[i], c, s);
    }
    lay
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// A straight radial layout turned by `phase`: node i at `d[i]` along e (from the CM at
/// `base.cm`), stretch `eta[i]`, rigid rotation at `w`.
fn straight(base: &InitialLayout, d: &[f64], eta: &[f64], w: f64, phase: f64) -> InitialLayout {
    let (s, c) = libm::sincos(phase);
    let e = rot([-1.0, 0.0, 0.0], c, s);
    let (cm, vcm) = (base.cm, base.v_cm);
    let mut lay = base.clone();
    for i in 0..d.len() {
        let rho = [d[i] * e[0], d[i] * e[1], 0.0];
        lay.r[i] = [cm[0] + rho[0], cm[1] + rho[1], cm[2]];
        lay.v[i] = [vcm[0] - w * rho[1], vcm[1] + w * rho[0], vcm[2]];
        lay.chi[i] = [eta[i] * e[0], eta[i] * e[1], 0.0];
    }
    lay
}

/// Tidal axial acceleration per metre along a tether at angle `phase` from the local
/// vertical at radius r: μ/r³ (3 cos² φ − 1) (the gravity-gradient term, linearised; 2 μ/r³
/// along the radial, 1.3 % of ω² for Table 2 at perigee).
pub fn tidal_rate2(mu: f64, r: f64, phase: f64) -> f64 {
    let c = libm::cos(phase);
    mu / (r * r * r) * (3.0 * c * c - 1.0)
}

/// The quasi-static layout (module docs) and the spin rate it spins at.
pub fn quasi_static<S: TetherSystem>(
    plan: &FlightPlan,
    ts: &TetherScenario,
    model: &S,
    phase: f64,
    gravity_gradient: bool,
) -> Result<(InitialLayout, f64), FlightError> {
    let masses = model.node_masses();
    let base = initial_state(ts, masses)?;
    let w = ts.initial.rotation_rate_rad_s;
    let n = masses.len();
    let tidal = if gravity_gradient {
        tidal_rate2(plan.mu_m3_s2, plan.perigee_radius_m, phase)
    } else {
        0.0
    };
    let (ea, rho_a) = model.ea_rho_a();
    let p = steady_rotation_profile_tidal(
        model.length(),
        rho_a,
        ea,
        end_mass(&ts.end_0),
        end_mass(&ts.end_1),
        w,
        tidal,
    )?;
    let x: Vec<f64> = base.s.iter().map(|&s| p.x(s)).collect();
    let eta: Vec<f64> = base.s.iter().map(|&s| p.stretch(s)).collect();
    let mt: f64 = masses.iter().sum();
    let xc = x.iter().zip(masses).map(|(a, m)| a * m).sum::<f64>() / mt;
    let mut d: Vec<f64> = x.iter().map(|a| a - xc).collect();
    let polish = gravity_gradient
        && matches!(
            plan.formulation,
            TetherModel::ContinuumStaggered | TetherModel::BeadSpring
        );
    if polish {
        newton_polish(model, &base, &mut d, &eta, w, phase, n)?;
    }
    Ok((straight(&base, &d, &eta, w, phase), w))
}

fn end_mass(b: &EndBody) -> f64 {
    match b {
        EndBody::Mass(m) => *m,
        EndBody::Fixed => f64::INFINITY,
    }
}

/// Axial residuals of the rigid-rotation balance: R_i = e·(a_i − a_c) + ω² d_i for the
/// nodes, and the CM condition Σ m_i d_i / M; unknowns d_0..d_{n−1} and a_c (the CM's
/// axial acceleration).
fn residual<S: TetherSystem>(
    model: &mut S,
    base: &InitialLayout,
    u: &[f64],
    eta: &[f64],
    w: f64,
    phase: f64,
    out: &mut [f64],
) {
    let n = u.len() - 1;
    let lay = straight(base, &u[..n], eta, w, phase);
    let y = model.state_from(&lay);
    let mut dy = vec![0.0; y.len()];
    model.rhs(0.0, &y, &mut dy);
    let (s, c) = libm::sincos(phase);
    let e = rot([-1.0, 0.0, 0.0], c, s);
    let dof = model.dof_per_node();
    let masses = model.node_masses();
    let mt: f64 = masses.iter().sum();
    for i in 0..n {
        let k = i * dof + 3;
        let a = dy[k] * e[0] + dy[k + 1] * e[1];
        out[i] = a - u[n] + w * w * u[i];
    }
    out[n] = masses.iter().zip(u).map(|(m, d)| m * d).sum::<f64>() / mt * w * w;
}

/// Newton on [`residual`] with a forward-difference Jacobian (n + 1 right-hand sides) and
/// a dense solve: 2-3 iterations (the balance is nearly linear), to 1e-12 of ω² L.
fn newton_polish<S: TetherSystem>(
    model: &S,
    base: &InitialLayout,
    d: &mut [f64],
    eta: &[f64],
    w: f64,
    phase: f64,
    n: usize,
) -> Result<(), FlightError> {
    let mut m = model.clone();
    let mut u: Vec<f64> = d.to_vec();
    u.push(0.0);
    let mut r = vec![0.0; n + 1];
    let mut r2 = vec![0.0; n + 1];
    residual(&mut m, base, &u, eta, w, phase, &mut r);
    // The CM's axial acceleration: the mass-weighted mean of the node accelerations.
    u[n] = {
        let masses = model.node_masses();
        let mt: f64 = masses.iter().sum();
        masses
            .iter()
            .enumerate()
            .map(|(i, mi)| mi * (r[i] - w * w * u[i]))
            .sum::<f64>()
            / mt
    };
    let scale = w * w * model.length();
    for _ in 0..8 {
        residual(&mut m, base, &u, eta, w, phase, &mut r);
        let worst = r.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        if worst < 1e-12 * scale {
            break;
        }
        let mut jac = vec![0.0; (n + 1) * (n + 1)];
        for j in 0..=n {
            let h = 1e-7 * (u[j].abs() + model.length() / n as f64);
            let keep = u[j];
            u[j] = keep + h;
            residual(&mut m, base, &u, eta, w, phase, &mut r2);
            u[j] = keep;
            for i in 0..=n {
                jac[i * (n + 1) + j] = (r2[i] - r[i]) / h;
            }
        }
        let step = solve_dense(&mut jac, &mut r, n + 1).ok_or(FlightError::Diverged {
            t_s: 0.0,
            part: "the quasi-static start".into(),
            cause: "singular balance Jacobian (use StartState::UniformStrain or another n)".into(),
        })?;
        for (a, s) in u.iter_mut().zip(&step) {
            *a -= s;
        }
    }
    d.copy_from_slice(&u[..n]);
    Ok(())
}

/// Gaussian elimination with partial pivoting: solves A x = b (A row-major k x k).
fn solve_dense(a: &mut [f64], b: &mut [f64], k: usize) -> Option<Vec<f64>> {
    for col in 0..k {
        let p = (col..k).max_by(|&i, &j| a[i * k + col].abs().total_cmp(&a[j * k + col].abs()))?;
        if a[p * k + col] == 0.0 || !a[p * k + col].is_finite() {
            return None;
        }
        if p != col {
            for j in 0..k {
                a.swap(p * k + j, col * k + j);
            }
            b.swap(p, col);
        }
        let piv = a[col * k + col];
        for i in col + 1..k {
            let f = a[i * k + col] / piv;
            if f != 0.0 {
                for j in col..k {
                    a[i * k + j] -= f * a[col * k + j];
                }
                b[i] -= f * b[col];
            }
        }
    }
    let mut x = vec![0.0; k];
    for i in (0..k).rev() {
        let s: f64 = (i + 1..k).map(|j| a[i * k + j] * x[j]).sum();
        x[i] = (b[i] - s) / a[i * k + i];
    }
    Some(x)
}

/// The first axial mode of a bar with end masses (`closed_form::longitudinal_period`'s
/// u = cos ks − μ0 sin ks, μ0 = m0 k / ρA), its mass-weighted mean removed (the CM stays),
/// scaled so the tip moves `amplitude_m` from the CM, at phase `psi`: δd = A cos ψ u,
/// δv = −A ω1 sin ψ u along the tether; the rigid rotation then re-set to the rate that
/// keeps the quasi-static layout's angular momentum.
fn add_ring<S: TetherSystem>(
    ts: &TetherScenario,
    model: &S,
    lay: &mut InitialLayout,
    amplitude_m: f64,
    psi: f64,
) {
    let (ea, rho_a) = model.ea_rho_a();
    let (m0, m1) = (end_mass(&ts.end_0), end_mass(&ts.end_1));
    let t1 = crate::closed_form::longitudinal_period(rho_a, ea, model.length(), m0, m1);
    let w1 = 2.0 * std::f64::consts::PI / t1;
    let k = w1 / (ea / rho_a).sqrt();
    let mu0 = m0 * k / rho_a;
    let masses = model.node_masses();
    let mt: f64 = masses.iter().sum();
    let u: Vec<f64> = lay
        .s
        .iter()
        .map(|&s| libm::cos(k * s) - mu0 * libm::sin(k * s))
        .collect();
    let uc = u.iter().zip(masses).map(|(a, m)| a * m).sum::<f64>() / mt;
    let n = u.len();
    let tip = u[n - 1] - uc;
    let e = {
        let c = sub(lay.r[n - 1], lay.cm);
        let l = (c[0] * c[0] + c[1] * c[1]).sqrt();
        [c[0] / l, c[1] / l]
    };
    let (cp, sp) = (libm::cos(psi), libm::sin(psi));
    // The angular momentum about the CM before the ring: the ring keeps it (a stretched
    // tether spins slower), so the mean spin rate over a ring cycle stays the quasi-static
    // one to first order in the amplitude, whatever the phase.
    let (cm, vcm) = (lay.cm, lay.v_cm);
    let h = |lay: &InitialLayout| -> f64 {
        masses
            .iter()
            .zip(lay.r.iter().zip(&lay.v))
            .map(|(m, (r, v))| {
                let (p, q) = (sub(*r, cm), sub(*v, vcm));
                m * (p[0] * q[1] - p[1] * q[0])
            })
            .sum()
    };
    let h0 = h(lay);
    for (ui, r) in u.iter().zip(lay.r.iter_mut()) {
        let q = (ui - uc) / tip * amplitude_m;
        r[0] += q * cp * e[0];
        r[1] += q * cp * e[1];
    }
    let inertia: f64 = masses
        .iter()
        .zip(&lay.r)
        .map(|(m, r)| {
            let p = sub(*r, cm);
            m * (p[0] * p[0] + p[1] * p[1])
        })
        .sum();
    let w = h0 / inertia;
    for ((ui, r), v) in u.iter().zip(&lay.r).zip(lay.v.iter_mut()) {
        let q = (ui - uc) / tip * amplitude_m;
        let p = sub(*r, cm);
        v[0] = vcm[0] - w * p[1] - q * w1 * sp * e[0];
        v[1] = vcm[1] + w * p[0] - q * w1 * sp * e[1];
    }
    debug_assert!((h(lay) - h0).abs() <= 1e-9 * h0.abs());
}

/// The settled start (module docs): the uniform layout at −`settle_s` on the CM's Kepler
/// orbit, turned by `phase − ω settle_s`, flown with damping to t = 0.
fn settled<S: TetherSystem>(
    plan: &FlightPlan,
    ts: &TetherScenario,
    model: &S,
    phase: f64,
    damping_time_s: f64,
    settle_s: f64,
) -> Result<Vec<f64>, FlightError> {
    let lay = initial_state(ts, model.node_masses())?;
    let w = ts.initial.rotation_rate_rad_s;
    let mut lay = turned(lay, phase - w * settle_s);
    if let Some(k) = &lay.orbit {
        let (r, v) = k.state_at(k.period_s - settle_s);
        let (dr, dv) = (sub(r, lay.cm), sub(v, lay.v_cm));
        for i in 0..lay.r.len() {
            for c in 0..3 {
                lay.r[i][c] += dr[c];
                lay.v[i][c] += dv[c];
            }
        }
        lay.cm = r;
        lay.v_cm = v;
    }
    let mut damped = ts.clone();
    damped.tether.strain_rate_damping_s = damping_time_s;
    let mut y = model.state_from(&lay);
    with_model(plan.formulation, &damped, |m| {
        integrate(m, &plan.integrator, -settle_s, &mut y, 0.0, &mut |_, _| {
            std::ops::ControlFlow::<()>::Continue(())
        })
        .map(|_| ())
    })
    .map_err(|e| FlightError::Diverged {
        t_s: 0.0,
        part: "the settled start".into(),
        cause: format!("{e} (reduce damping_time_s: explicit RK4 needs it small)"),
    })?;
    Ok(y)
}

/// Build the model of `ts` for `formulation` and hand it to `f`.
fn with_model<R>(
    formulation: TetherModel,
    ts: &TetherScenario,
    f: impl FnOnce(&mut dyn OdeSystem) -> R,
) -> R {
    let tp = TetherParams::from_scenario(ts);
    let g = ts.environment.force();
    match formulation {
        TetherModel::ContinuumStaggered => f(&mut Staggered::new(&tp, g)),
        TetherModel::BeadSpring => f(&mut BeadSpring::new(&tp, g)),
        _ => f(&mut Continuum::new(&tp, Stencil::Three, g)),
    }
}

/// Angular momentum about the CM (z) of the start layout of `p` at spin rate `w`, N m s
/// (phase and knowledge errors left out: H is what the campaign holds fixed).
pub fn angular_momentum(plan: &FlightPlan, p: &SampleParams, w: f64) -> Result<f64, FlightError> {
    let mut q = plan.clone();
    q.spin_rate_rad_s = w;
    q.start.phase_error_rad = 0.0;
    q.start.rate_error_rad_s = 0.0;
    q.phase_rad = 0.0;
    let ts = super::flight::tether_scenario(&q, p);
    let tp = TetherParams::from_scenario(&ts);
    let g = ts.environment.force();
    let h = |y: Vec<f64>, dof: usize, masses: &[f64]| -> f64 {
        let mt: f64 = masses.iter().sum();
        let mut cm = [0.0; 4];
        for (i, m) in masses.iter().enumerate() {
            for c in 0..2 {
                cm[c] += m * y[i * dof + c] / mt;
                cm[2 + c] += m * y[i * dof + 3 + c] / mt;
            }
        }
        masses
            .iter()
            .enumerate()
            .map(|(i, m)| {
                let (x, yy) = (y[i * dof] - cm[0], y[i * dof + 1] - cm[1]);
                let (vx, vy) = (y[i * dof + 3] - cm[2], y[i * dof + 4] - cm[3]);
                m * (x * vy - yy * vx)
            })
            .sum()
    };
    Ok(match plan.formulation {
        TetherModel::ContinuumStaggered => {
            let m = Staggered::new(&tp, g);
            h(start_state(&q, &ts, &m)?, m.dof_per_node(), m.node_masses())
        }
        TetherModel::BeadSpring => {
            let m = BeadSpring::new(&tp, g);
            h(start_state(&q, &ts, &m)?, m.dof_per_node(), m.node_masses())
        }
        _ => {
            let m = Continuum::new(&tp, Stencil::Three, g);
            h(start_state(&q, &ts, &m)?, m.dof_per_node(), m.node_masses())
        }
    })
}

/// The spin rate sample `p` starts at: the plan's (`SpinRate`), or the rate whose start
/// layout has the reference's angular momentum (`AngularMomentum`: fixed point
/// ω ← ω H_ref / H(ω) until H is within 1e-14 of H_ref, at most twelve rounds; the
/// strain's dependence on ω is weak, so each round gains about two digits), plus the rate knowledge error.
pub fn spin_rate(plan: &FlightPlan, p: &SampleParams) -> Result<f64, FlightError> {
    let w0 = plan.spin_rate_rad_s;
    let w = match (&plan.start.config.held_fixed, &plan.start.reference) {
        (HeldFixed::AngularMomentum, Some(reference)) if reference != p => {
            let h_ref = angular_momentum(plan, reference, w0)?;
            let mut w = w0;
            for _ in 0..12 {
                let ratio = h_ref / angular_momentum(plan, p, w)?;
                w *= ratio;
                if (ratio - 1.0).abs() < 1e-14 {
                    break;
                }
            }
            w
        }
        _ => w0,
    };
    Ok(w + plan.start.rate_error_rad_s)
}

/// The plan a sample flies: its own spin rate ([`spin_rate`], with the rate knowledge
/// error applied and then zeroed so it is not applied twice).
pub fn sample_plan(plan: &FlightPlan, p: &SampleParams) -> Result<FlightPlan, FlightError> {
    let mut q = plan.clone();
    q.spin_rate_rad_s = spin_rate(plan, p)?;
    q.start.rate_error_rad_s = 0.0;
    Ok(q)
}
