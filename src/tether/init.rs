//! Initial states (section 5.0, Fig. 3.1-7; section C eqs. 12-13).
//!
//! Geometry (see the module docs of `tether`): the tether lies along the local radial with
//! s = 0 outermost; axis unit vector e = -x, CM on +x at perigee (or at the origin in free
//! space), rigid rotation at rate w about +z: v = v_cm + w z x (r - r_cm).

use serde::{Deserialize, Serialize};

use super::kepler::KeplerOrbit;
use super::scenario::{EndBody, InitialShape, TetherScenario};
use super::TetherError;

/// Node positions, velocities and tangents chi = dr/ds of an initial state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InitialLayout {
    /// Material coordinate of each node, m.
    pub s: Vec<f64>,
    pub r: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    pub chi: Vec<[f64; 3]>,
    /// CM position and velocity (with the node masses given to [`initial_state`]).
    pub cm: [f64; 3],
    pub v_cm: [f64; 3],
    /// CM orbit, when in orbit.
    pub orbit: Option<KeplerOrbit>,
}

/// Section 5.0 steady rotation: axial position x(s) = C1 cos(beta s) + C2 sin(beta s) of
/// material point s relative to the CM (Fig. 3.1-7: r = C1 cos(beta s) + C2 sin(beta s),
/// beta = sqrt(rho A w^2 / EA)). It solves EA x'' + rho A w^2 x = 0 (tension N = EA(x'-1)
/// balancing the centripetal load; gravity gradient ignored, as the report does) with the
/// end-body equations as boundary conditions:
/// at s = 0: m0 (-w^2 x) = N  -> EA x'(0) + m0 w^2 x(0) = EA,
/// at s = L: m1 (-w^2 x) = -N -> EA x'(L) - m1 w^2 x(L) = EA.
/// Integrating the ODE with these conditions gives sum(m x) = 0: the CM is at x = 0.
/// (Section C eq. 13's offset term (mu/R - a0)/w^2 vanishes for a CM in free fall at R.)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SteadyProfile {
    pub beta_per_m: f64,
    pub c1_m: f64,
    pub c2_m: f64,
    pub length_m: f64,
}

impl SteadyProfile {
    /// Axial position relative to the CM, m.
    pub fn x(&self, s: f64) -> f64 {
        let b = self.beta_per_m;
        self.c1_m * libm::cos(b * s) + self.c2_m * libm::sin(b * s)
    }
    /// Stretch ratio eta = dx/ds.
    pub fn stretch(&self, s: f64) -> f64 {
        let b = self.beta_per_m;
        b * (-self.c1_m * libm::sin(b * s) + self.c2_m * libm::cos(b * s))
    }
}

/// The closed-form steady rotation of section 5.0 (see [`SteadyProfile`]).
pub fn steady_rotation_profile(
    length: f64,
    rho_a: f64,
    ea: f64,
    m0: f64,
    m1: f64,
    w: f64,
) -> Result<SteadyProfile, TetherError> {
    steady_rotation_profile_tidal(length, rho_a, ea, m0, m1, w, 0.0)
}

/// The steady rotation of [`steady_rotation_profile`] with the gravity-gradient term at
/// the start radius (issue 16 item 1): a straight tether at angle phi from the local
/// vertical at orbit radius R feels the tidal axial load rho A (mu / R^3)(3 cos^2 phi - 1) x
/// per length (linearised about the CM; Hill's equations), which adds to the centripetal
/// rho A w^2 x, so the same closed form holds with w^2 -> w^2 + `tidal_rate2_per_s2`
/// (end bodies likewise). `tidal_rate2_per_s2` = 0 is the section 5.0 profile, bit for bit.
/// For Table 2 at perigee along the radial, 2 mu / R^3 = 2.56e-6 s^-2 against w^2 =
/// 1.93e-4 s^-2: the strain grows by 1.3 % (about 4 m of tip position).
pub fn steady_rotation_profile_tidal(
    length: f64,
    rho_a: f64,
    ea: f64,
    m0: f64,
    m1: f64,
    w: f64,
    tidal_rate2_per_s2: f64,
) -> Result<SteadyProfile, TetherError> {
    let w2 = w * w + tidal_rate2_per_s2;
    let beta = (rho_a * w2 / ea).sqrt();
    if beta.is_nan() || beta <= 0.0 || !beta.is_finite() {
        return Err(TetherError::Unsupported {
            what: "steady rotation with zero rotation rate".into(),
            hint: "use UniformStrain(strain: 0.0) for a non-rotating tether".into(),
        });
    }
    let (sl, cl) = libm::sincos(beta * length);
    // [m0 w2, EA b] [C1 C2]^T = EA;  [-EA b sL - m1 w2 cL, EA b cL - m1 w2 sL] = EA
    let a11 = m0 * w2;
    let a12 = ea * beta;
    let a21 = -ea * beta * sl - m1 * w2 * cl;
    let a22 = ea * beta * cl - m1 * w2 * sl;
    let det = a11 * a22 - a12 * a21;
    if det.abs() < f64::MIN_POSITIVE || !det.is_finite() {
        return Err(TetherError::Unsupported {
            what: "steady rotation: singular end conditions (rate at a longitudinal resonance)"
                .into(),
            hint: "the rotation rate makes beta L a resonance; change it".into(),
        });
    }
    let c1 = ea * (a22 - a12) / det;
    let c2 = ea * (a11 - a21) / det;
    Ok(SteadyProfile {
        beta_per_m: beta,
        c1_m: c1,
        c2_m: c2,
        length_m: length,
    })
}

fn end_mass(b: &EndBody) -> Result<f64, TetherError> {
    match b {
        EndBody::Mass(m) => Ok(*m),
        EndBody::Fixed => Err(TetherError::Unsupported {
            what: "a rotating initial state with a Fixed end".into(),
            hint: "Fixed ends are for StringMode; give end masses".into(),
        }),
    }
}

/// Build the initial layout of `sc` for a discretisation whose node masses are `masses`
/// (used to put the discrete CM exactly at the orbit point).
pub fn initial_state(sc: &TetherScenario, masses: &[f64]) -> Result<InitialLayout, TetherError> {
    let n = sc.model.nodes;
    let l = sc.tether.length_m;
    let ds = l / (n - 1) as f64;
    let s: Vec<f64> = (0..n).map(|i| i as f64 * ds).collect();
    let w = sc.initial.rotation_rate_rad_s;
    // Axial position x_i (any origin) and stretch eta_i.
    let (x, eta): (Vec<f64>, Vec<f64>) = match sc.initial.shape {
        InitialShape::StringMode {
            strain,
            amplitude_m,
        } => {
            return Ok(string_mode(s, l, strain, amplitude_m));
        }
        InitialShape::UniformStrain { strain } => s
            .iter()
            .map(|&si| ((1.0 + strain) * si, 1.0 + strain))
            .unzip(),
        InitialShape::SteadyRotation => {
            let p = steady_rotation_profile(
                l,
                sc.tether.mass_per_length_kg_m,
                sc.tether.youngs_modulus_pa * sc.tether.area_m2,
                end_mass(&sc.end_0)?,
                end_mass(&sc.end_1)?,
                w,
            )?;
            s.iter().map(|&si| (p.x(si), p.stretch(si))).unzip()
        }
    };
    let mt: f64 = masses.iter().sum();
    let xc: f64 = x.iter().zip(masses).map(|(a, m)| a * m).sum::<f64>() / mt;
    let (cm, v_cm, orbit) = match (sc.environment.central_mu(), &sc.initial.orbit) {
        (Some(mu), Some(o)) => {
            let k = KeplerOrbit::from_perigee_apogee(o.perigee_radius_m, o.apogee_radius_m, mu)?;
            (
                [k.perigee_radius_m, 0.0, 0.0],
                [0.0, k.perigee_speed_m_s, 0.0],
                Some(k),
            )
        }
        _ => ([0.0; 3], [0.0; 3], None),
    };
    let e = [-1.0, 0.0, 0.0];
    let mut r = Vec::with_capacity(n);
    let mut v = Vec::with_capacity(n);
    let mut chi = Vec::with_capacity(n);
    for i in 0..n {
        let d = x[i] - xc;
        let rho = [d * e[0], d * e[1], d * e[2]];
        r.push([cm[0] + rho[0], cm[1] + rho[1], cm[2] + rho[2]]);
        // w z x rho = w (-rho_y, rho_x, 0)
        v.push([v_cm[0] - w * rho[1], v_cm[1] + w * rho[0], v_cm[2]]);
        chi.push([eta[i] * e[0], eta[i] * e[1], eta[i] * e[2]]);
    }
    Ok(InitialLayout {
        s,
        r,
        v,
        chi,
        cm,
        v_cm,
        orbit,
    })
}

/// Case 1: ends fixed at (0,0,0) and ((1+eps) L, 0, 0); y = A sin(pi s / L), at rest.
fn string_mode(s: Vec<f64>, l: f64, strain: f64, amplitude_m: f64) -> InitialLayout {
    let n = s.len();
    let k = std::f64::consts::PI / l;
    let eta = 1.0 + strain;
    let r = s
        .iter()
        .map(|&si| [eta * si, amplitude_m * libm::sin(k * si), 0.0])
        .collect();
    let chi = s
        .iter()
        .map(|&si| [eta, amplitude_m * k * libm::cos(k * si), 0.0])
        .collect();
    InitialLayout {
        s,
        r,
        v: vec![[0.0; 3]; n],
        chi,
        cm: [0.0; 3],
        v_cm: [0.0; 3],
        orbit: None,
    }
}
