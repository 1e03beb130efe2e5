//! Kinematics of the 3-5R spatial joint (Carpal Wrist family) by the midplane construction.
//!
//! Frames and conventions (see README "Spatial joint" and `design/spatial-joint.md`):
//! - the base plate lies in z = 0, centred at the origin; leg i has azimuth γ_i, unit radial
//!   b̂_i = (cos γ_i, sin γ_i, 0), base joint b_i = r_b·b̂_i and actuated axis u_i = ẑ × b̂_i;
//! - the model angle θ_i is 0 when the proximal link points at the plate centre and π/2
//!   when it is vertical; the leg midpoint is m_i = b_i + l·(−cos θ_i·b̂_i + sin θ_i·ẑ);
//! - the midplane through m_1, m_2, m_3 has unit normal n (n_z > 0) and offset h = n·m_i;
//!   the distal plate is the base mirrored in it: centre c = 2h·n, pointing
//!   p = 2 n_z·n − ẑ, plunge P = 2h, orientation R = (I − 2nnᵀ)·diag(1, 1, −1)
//!   (a rotation by the tilt 2·acos n_z about ẑ × n: no torsion about the pointing axis).
//!
//! Inverse kinematics: n = (ẑ + p)/|ẑ + p|, h = P/2, and per leg
//! A cos θ + B sin θ = C with A = −l·(n·b̂), B = l·n_z, C = h − r_b·(n·b̂), so
//! θ = atan2(B, A) ± acos(C/ρ), ρ = √(A² + B²). The "+" root is the knee-out assembly
//! (θ > π/2 at tilt 0); it is the one where n·t_i < 0, t_i = ∂m_i/∂θ_i.
//!
//! Rates: the distal angular velocity is ω = 2 n × ṅ (⊥ n), and differentiating
//! n·m_i = h gives θ̇_i = (Ṗ − (n × m_i)·ω) / (2 n·t_i).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

pub type V3 = Vector3<f64>;

/// Angles are wrapped into [ANGLE_LO, ANGLE_LO + 2π): the knee-out branch spans
/// (π/2 − acos, π/2 + ...) and runs past π at large tilt, so the cut sits at −π/2, where no
/// useful assembly goes.
pub const ANGLE_LO: f64 = -std::f64::consts::FRAC_PI_2;

/// Wrap an angle into [ANGLE_LO, ANGLE_LO + 2π).
pub fn wrap(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let mut x = (a - ANGLE_LO).rem_euclid(tau) + ANGLE_LO;
    if x >= ANGLE_LO + tau {
        x -= tau;
    }
    x
}

/// Wrap an angle difference into (−π, π].
pub fn wrap_pi(a: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let x = (a + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI;
    if x <= -std::f64::consts::PI {
        x + tau
    } else {
        x
    }
}

/// The joint's geometry in one consistent length unit (radians for angles).
#[derive(Clone, Debug, PartialEq)]
pub struct Geometry {
    pub base_radius: f64,
    pub link_length: f64,
    /// Leg azimuths γ_i (rad).
    pub azimuths: [f64; 3],
    /// Actuator zero offsets: actuator reading = θ_i − zero_i (rad).
    pub zero: [f64; 3],
    /// Model-angle limits θ ∈ [theta_min, theta_max] (rad), every leg.
    pub theta_min: f64,
    pub theta_max: f64,
    /// Plunge range.
    pub plunge_min: f64,
    pub plunge_max: f64,
    /// Length that makes the plunge rate commensurable with angular rates in the Jacobian's
    /// condition number (task vector [ω_1, ω_2, Ṗ/L]).
    pub char_length: f64,
}

/// Per-leg constants.
#[derive(Clone, Copy, Debug)]
pub struct Leg {
    /// Unit radial b̂_i.
    pub radial: V3,
    /// Base joint b_i.
    pub base: V3,
    /// Actuated axis u_i = ẑ × b̂_i.
    pub axis: V3,
}

impl Geometry {
    pub fn legs(&self) -> [Leg; 3] {
        self.azimuths.map(|g| {
            let radial = V3::new(g.cos(), g.sin(), 0.0);
            Leg {
                radial,
                base: radial * self.base_radius,
                axis: V3::z().cross(&radial),
            }
        })
    }

    /// Leg midpoints m_i(θ_i).
    pub fn midpoints(&self, theta: &[f64; 3]) -> [V3; 3] {
        let legs = self.legs();
        let l = self.link_length;
        [0, 1, 2].map(|i| {
            let (s, c) = theta[i].sin_cos();
            legs[i].base + (-c * legs[i].radial + s * V3::z()) * l
        })
    }

    /// ∂m_i/∂θ_i = l·(sin θ_i·b̂_i + cos θ_i·ẑ).
    pub fn tangents(&self, theta: &[f64; 3]) -> [V3; 3] {
        let legs = self.legs();
        let l = self.link_length;
        [0, 1, 2].map(|i| {
            let (s, c) = theta[i].sin_cos();
            (s * legs[i].radial + c * V3::z()) * l
        })
    }

    /// Actuator readings from model angles: θ_i − zero_i, not wrapped again (θ is already
    /// in [−90°, 270°), where the working range lies, so readings stay continuous).
    pub fn readings(&self, theta: &[f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|i| theta[i] - self.zero[i])
    }

    /// Model angles from actuator readings.
    pub fn from_readings(&self, reading: &[f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|i| wrap(reading[i] + self.zero[i]))
    }

    /// Area of the base triangle b_1 b_2 b_3 (the scale of the midplane measure).
    pub fn base_triangle_area(&self) -> f64 {
        let legs = self.legs();
        0.5 * (legs[1].base - legs[0].base)
            .cross(&(legs[2].base - legs[0].base))
            .norm()
    }
}

/// A distal pose from the midplane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Midplane unit normal (n_z > 0).
    pub n: V3,
    /// Midplane offset h = n·m_i (half the plunge).
    pub h: f64,
}

impl Pose {
    /// From a pointing (unit vector, not −ẑ) and a plunge.
    pub fn from_pointing(p: &V3, plunge: f64) -> Option<Pose> {
        let s = V3::z() + p;
        let norm = s.norm();
        if norm < 1e-12 || !norm.is_finite() {
            return None;
        }
        Some(Pose {
            n: s / norm,
            h: 0.5 * plunge,
        })
    }
    /// From tilt (angle of the pointing from ẑ) and azimuth, both in radians.
    pub fn from_angles(tilt: f64, azimuth: f64, plunge: f64) -> Option<Pose> {
        Pose::from_pointing(&pointing_from_angles(tilt, azimuth), plunge)
    }
    /// Pointing p = 2 n_z n − ẑ.
    pub fn pointing(&self) -> V3 {
        2.0 * self.n.z * self.n - V3::z()
    }
    pub fn plunge(&self) -> f64 {
        2.0 * self.h
    }
    /// Distal centre c = 2h·n.
    pub fn centre(&self) -> V3 {
        2.0 * self.h * self.n
    }
    /// Tilt of the pointing from the base normal (rad), 2·acos n_z.
    pub fn tilt(&self) -> f64 {
        2.0 * self.n.z.clamp(-1.0, 1.0).acos()
    }
    /// Azimuth of the pointing (rad, [0, 2π)); 0 at zero tilt.
    pub fn azimuth(&self) -> f64 {
        if self.n.x.hypot(self.n.y) < 1e-15 {
            0.0
        } else {
            self.n.y.atan2(self.n.x).rem_euclid(std::f64::consts::TAU)
        }
    }
    /// Mirror in the midplane: x ↦ H x + 2h n with H = I − 2nnᵀ.
    pub fn mirror(&self, x: &V3) -> V3 {
        x - 2.0 * (self.n.dot(x) - self.h) * self.n
    }
    /// Mirror of a direction: H v.
    pub fn mirror_dir(&self, v: &V3) -> V3 {
        v - 2.0 * self.n.dot(v) * self.n
    }
    /// Distal plate orientation R = H·diag(1, 1, −1).
    pub fn rotation(&self) -> Matrix3<f64> {
        let h = Matrix3::identity() - 2.0 * self.n * self.n.transpose();
        h * Matrix3::from_diagonal(&V3::new(1.0, 1.0, -1.0))
    }
}

/// Unit pointing from tilt and azimuth (rad).
pub fn pointing_from_angles(tilt: f64, azimuth: f64) -> V3 {
    let (st, ct) = tilt.sin_cos();
    let (sa, ca) = azimuth.sin_cos();
    V3::new(st * ca, st * sa, ct)
}

/// Why forward kinematics has no distal pose.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum FkFailure {
    /// The three midpoints are (nearly) collinear: no unique midplane.
    #[error("the midpoints are collinear: no midplane")]
    DegenerateMidplane,
    /// The midplane is vertical (tilt 180°) or the distal plate would sit at or below the
    /// base (h ≤ 0).
    #[error("the midplane leaves no distal plate above the base")]
    NoDistalPlate,
}

/// Forward kinematics: model angles → distal pose, by the midplane construction.
pub fn forward(g: &Geometry, theta: &[f64; 3]) -> Result<Pose, FkFailure> {
    let m = g.midpoints(theta);
    let normal = (m[1] - m[0]).cross(&(m[2] - m[1]));
    let scale = g.base_triangle_area().max(1e-300);
    if normal.norm() < 1e-12 * scale {
        return Err(FkFailure::DegenerateMidplane);
    }
    let mut n = normal.normalize();
    if n.z < 0.0 {
        n = -n;
    }
    let h = n.dot(&(m[0] + m[1] + m[2])) / 3.0;
    if n.z <= 1e-12 || h <= 0.0 {
        return Err(FkFailure::NoDistalPlate);
    }
    Ok(Pose { n, h })
}

/// Why a pose is out of reach (Display: one line for people, legs numbered from 1).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize, thiserror::Error)]
pub enum Unreachable {
    /// Leg `leg` (0-based) cannot reach the midplane: |C/ρ| = `ratio` > 1.
    #[error("leg {} cannot reach the midplane (|C/ρ| = {ratio:.4} > 1)", leg + 1)]
    LegTooShort { leg: usize, ratio: f64 },
    /// Leg `leg` would need θ = `theta_deg`, outside the actuator limits.
    #[error("leg {} needs θ = {theta_deg:.2}°, beyond the actuator limits", leg + 1)]
    ActuatorLimit { leg: usize, theta_deg: f64 },
    /// The plunge lies outside the design's range.
    #[error("plunge {plunge:.4} outside the design's range")]
    PlungeRange { plunge: f64 },
    /// Tilt 180° (pointing along −ẑ): the midplane is undefined.
    #[error("tilt 180°: the midplane is undefined")]
    Undefined,
}

/// The two roots of leg i for pose `pose`: (knee-out "+", "−"), or the |C/ρ| ratio when
/// the leg cannot reach.
pub fn leg_roots(g: &Geometry, leg: &Leg, pose: &Pose) -> Result<(f64, f64), f64> {
    let l = g.link_length;
    let nb = pose.n.dot(&leg.radial);
    let a = -l * nb;
    let b = l * pose.n.z;
    let c = pose.h - g.base_radius * nb;
    let rho = a.hypot(b);
    let ratio = c / rho;
    if ratio.is_nan() || ratio.abs() > 1.0 {
        return Err(ratio.abs());
    }
    let alpha = b.atan2(a);
    let d = ratio.acos();
    Ok((wrap(alpha + d), wrap(alpha - d)))
}

/// Inverse kinematics: pose → model angles, knee-out branch, or (with `prev`) the root of
/// each leg nearest the previous solution (continuity). Checks reach and actuator limits
/// (not the plunge range: see [`reach`]).
pub fn inverse(
    g: &Geometry,
    pose: &Pose,
    prev: Option<&[f64; 3]>,
) -> Result<[f64; 3], Unreachable> {
    let legs = g.legs();
    let mut theta = [0.0; 3];
    for i in 0..3 {
        let (plus, minus) = leg_roots(g, &legs[i], pose)
            .map_err(|ratio| Unreachable::LegTooShort { leg: i, ratio })?;
        let t = match prev {
            Some(p) => {
                if wrap_pi(plus - p[i]).abs() <= wrap_pi(minus - p[i]).abs() {
                    plus
                } else {
                    minus
                }
            }
            None => plus,
        };
        if t < g.theta_min || t > g.theta_max {
            return Err(Unreachable::ActuatorLimit {
                leg: i,
                theta_deg: t.to_degrees(),
            });
        }
        theta[i] = t;
    }
    Ok(theta)
}

/// The reachability test of a commanded pose: plunge range, then [`inverse`].
pub fn reach(g: &Geometry, pose: &Pose, prev: Option<&[f64; 3]>) -> Result<[f64; 3], Unreachable> {
    let p = pose.plunge();
    let tol = 1e-9 * g.plunge_max.abs().max(1.0);
    if p < g.plunge_min - tol || p > g.plunge_max + tol {
        return Err(Unreachable::PlungeRange { plunge: p });
    }
    inverse(g, pose, prev)
}

/// An orthonormal basis (e1, e2) of the plane ⊥ n: e1 along ẑ × n (the tilt axis), or x̂
/// at zero tilt.
pub fn tangent_basis(n: &V3) -> (V3, V3) {
    let a = V3::z().cross(n);
    let e1 = if a.norm() < 1e-12 {
        V3::x()
    } else {
        a.normalize()
    };
    let e1 = (e1 - n * n.dot(&e1)).normalize();
    (e1, n.cross(&e1))
}

/// Actuator rates from the distal angular velocity ω (⊥ n) and the plunge rate:
/// θ̇_i = (Ṗ − (n × m_i)·ω) / (2 n·t_i).
pub fn actuator_rates(
    g: &Geometry,
    theta: &[f64; 3],
    pose: &Pose,
    omega: &V3,
    plunge_rate: f64,
) -> [f64; 3] {
    let m = g.midpoints(theta);
    let t = g.tangents(theta);
    [0, 1, 2].map(|i| (plunge_rate - pose.n.cross(&m[i]).dot(omega)) / (2.0 * pose.n.dot(&t[i])))
}

/// Distal angular velocity (⊥ n) that turns the pointing p at rate ṗ (⊥ p):
/// ω = p × ṗ − [((p × ṗ)·n)/(p·n)]·p.
pub fn omega_from_pointing_rate(pose: &Pose, pdot: &V3) -> V3 {
    let p = pose.pointing();
    let w = p.cross(pdot);
    w - p * (w.dot(&pose.n) / p.dot(&pose.n))
}

/// The inverse Jacobian in task coordinates [ω·e1, ω·e2, Ṗ/L] → θ̇ (basis from
/// [`tangent_basis`], L = `char_length`).
pub fn inverse_jacobian(g: &Geometry, theta: &[f64; 3], pose: &Pose) -> Matrix3<f64> {
    let m = g.midpoints(theta);
    let t = g.tangents(theta);
    let (e1, e2) = tangent_basis(&pose.n);
    let mut j = Matrix3::zeros();
    for i in 0..3 {
        let a = pose.n.cross(&m[i]);
        let d = 2.0 * pose.n.dot(&t[i]);
        j[(i, 0)] = -a.dot(&e1) / d;
        j[(i, 1)] = -a.dot(&e2) / d;
        j[(i, 2)] = g.char_length / d;
    }
    j
}

/// Inverse condition number σ_min/σ_max of a matrix (0 when singular or not finite).
pub fn inverse_condition3(a: &Matrix3<f64>) -> f64 {
    if !a.iter().all(|x| x.is_finite()) {
        return 0.0;
    }
    min_over_max(a.singular_values().as_slice())
}

fn inverse_condition6(a: &Matrix6<f64>) -> f64 {
    if !a.iter().all(|x| x.is_finite()) {
        return 0.0;
    }
    min_over_max(a.singular_values().as_slice())
}

/// σ_min/σ_max of a set of singular values, 0 when all are 0.
fn min_over_max(s: &[f64]) -> f64 {
    let lo = s.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = s.iter().copied().fold(0.0, f64::max);
    if hi > 0.0 {
        lo / hi
    } else {
        0.0
    }
}

/// Distal-side geometry of every leg: distal joint d_i, distal link r_i = m_i − d_i and the
/// mirrored axis v_i.
#[derive(Clone, Copy, Debug)]
pub struct DistalLeg {
    pub joint: V3,
    pub link: V3,
    pub axis: V3,
}

pub fn distal_legs(g: &Geometry, theta: &[f64; 3], pose: &Pose) -> [DistalLeg; 3] {
    let legs = g.legs();
    let m = g.midpoints(theta);
    [0, 1, 2].map(|i| {
        let d = pose.mirror(&legs[i].base);
        DistalLeg {
            joint: d,
            link: m[i] - d,
            axis: pose.mirror_dir(&legs[i].axis),
        }
    })
}

/// The 6×6 constraint-wrench matrix of the equivalent 3-RSR with the actuators locked:
/// column 2i is the unit force along the distal link r̂_i applied at m_i, column 2i+1 the
/// unit force along the distal axis v_i at m_i, each as [force; (m_i − c) × force / L].
/// These span the forces a distal link (spherical at m_i, revolute about v_i at d_i) can
/// carry; they are the gradients of the constraints |d_i − m_i| = l, (d_i − m_i)·v_i = 0.
/// It loses rank at the constraint (assembly-mode) singularity.
pub fn constraint_matrix(
    g: &Geometry,
    theta: &[f64; 3],
    pose: &Pose,
    scaled: bool,
) -> Matrix6<f64> {
    let m = g.midpoints(theta);
    let dl = distal_legs(g, theta, pose);
    let c = pose.centre();
    let s = if scaled { 1.0 / g.char_length } else { 1.0 };
    let mut a = Matrix6::zeros();
    for i in 0..3 {
        for (k, f) in [dl[i].link.normalize(), dl[i].axis.normalize()]
            .iter()
            .enumerate()
        {
            let mo = (m[i] - c).cross(f) * s;
            let col = Vector6::new(f.x, f.y, f.z, mo.x, mo.y, mo.z);
            a.set_column(2 * i + k, &col);
        }
    }
    a
}

/// Singularity measures of one pose (all in [0, 1], 0 at the singularity).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Measures {
    /// Inverse condition number of the Jacobian (task [ω_1, ω_2, Ṗ/L]).
    pub dexterity: f64,
    /// Leg measure: min_i |n·t_i| / l (0 at a leg singularity, the workspace boundary).
    pub leg: f64,
    /// Midplane measure: 4√3·area / (sum of the squared sides) of the midpoint triangle:
    /// 1 for an equilateral triangle, 0 when the midpoints are collinear.
    pub midplane: f64,
    /// Inverse condition number of the 6×6 constraint matrix (0 at the constraint,
    /// assembly-mode, singularity of the equivalent 3-RSR).
    pub constraint: f64,
}

impl Measures {
    /// The smallest of the four.
    pub fn min(&self) -> f64 {
        self.dexterity
            .min(self.leg)
            .min(self.midplane)
            .min(self.constraint)
    }
}

pub fn measures(g: &Geometry, theta: &[f64; 3], pose: &Pose) -> Measures {
    let m = g.midpoints(theta);
    let t = g.tangents(theta);
    let leg = (0..3)
        .map(|i| pose.n.dot(&t[i]).abs() / g.link_length)
        .fold(f64::INFINITY, f64::min);
    let area = 0.5 * (m[1] - m[0]).cross(&(m[2] - m[0])).norm();
    let sides =
        (m[1] - m[0]).norm_squared() + (m[2] - m[1]).norm_squared() + (m[0] - m[2]).norm_squared();
    Measures {
        dexterity: inverse_condition3(&inverse_jacobian(g, theta, pose)),
        leg,
        midplane: if sides > 0.0 {
            4.0 * 3f64.sqrt() * area / sides
        } else {
            0.0
        },
        constraint: inverse_condition6(&constraint_matrix(g, theta, pose, true)),
    }
}
