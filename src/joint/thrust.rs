//! Thrust from torques (report A 4.7.2: the joint as the gimbal of a thruster). The
//! thruster's wrench on the distal plate is a force F along the pointing p at the distal
//! centre and a moment M ⊥ p. The recovery ASSUMES no roll moment about p: such a moment is
//! not carried by the constraints (only a moment about the midplane normal n is, and
//! p ∦ n at any tilt ≠ 0; its part ⊥ n, M_p (p − (p·n) n), costs actuator torque: at tilt
//! 90°, azimuth 0 a unit moment about p costs (0, 0.80, −0.80) on the demo's legs, see
//! `loads` and tests/joint_loads.rs), so a roll torque of the thruster would be read as
//! thrust and moment. In the basis e1 = ẑ × p / |ẑ × p| (the tilt axis; x̂ at zero tilt),
//! e2 = p × e1, the statics map is linear,
//!
//!   τ = A w,  w = [F, M·e1, M·e2],
//!
//! with the columns of A the full-chain torques of a unit force along p and unit moments
//! along e1 and e2. Measured torques give w = A⁻¹ τ.
//!
//! Conditioning: the inverse condition number of A·diag(1/L, 1, 1) (L the Jacobian's
//! characteristic length: the map from [F·L, M1, M2], all torques, so it is scale-free), and the worst-case error of the
//! recovered thrust when each measured torque is off by up to ε of the largest one:
//! |δF| ≤ ε ‖τ₀‖∞ ‖r_F‖₁ (r_F the thrust row of A⁻¹, τ₀ the torques of the nominal thrust
//! alone; attained at δτ_i = ε ‖τ₀‖∞ sign r_F,i). The amplification
//! k = ‖τ₀‖∞ ‖r_F‖₁ / F₀ ≥ 1 (since F₀ = r_F·τ₀) is scale- and thrust-free: a 1 % torque
//! error gives at most k % thrust error. The spurious moment is the largest |δM| over the
//! same box (at one of its corners, |δM| being convex).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::kinematics::{self, Geometry, Pose, V3};
use super::loads;
use super::scenario::{LengthUnit, ThrustSpec};

/// The thruster's basis at a pose: (p, e1, e2), the load cases' ([`loads::pointing_basis`]).
pub use super::loads::pointing_basis as basis;

/// The statics map τ = A [F, M1, M2]; None at a constraint singularity.
pub fn gimbal_map(g: &Geometry, theta: &[f64; 3], pose: &Pose) -> Option<Matrix3<f64>> {
    let (p, e1, e2) = basis(pose);
    let z = V3::zeros();
    let f = loads::full_chain(g, theta, pose, &z, &p)?;
    let m1 = loads::full_chain(g, theta, pose, &e1, &z)?;
    let m2 = loads::full_chain(g, theta, pose, &e2, &z)?;
    Some(Matrix3::from_columns(&[
        Vector3::from(f.torque),
        Vector3::from(m1.torque),
        Vector3::from(m2.torque),
    ]))
}

/// The thruster's wrench recovered from measured torques: [F, M1, M2]; None when the map is
/// singular.
pub fn thrust_from_torques(
    g: &Geometry,
    theta: &[f64; 3],
    pose: &Pose,
    torque: &[f64; 3],
) -> Option<[f64; 3]> {
    let a = gimbal_map(g, theta, pose)?;
    let w = a.lu().solve(&Vector3::from(*torque))?;
    w.iter().all(|x| x.is_finite()).then(|| [w[0], w[1], w[2]])
}

/// Conditioning of the recovery at one pose.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Conditioning {
    /// σ_min/σ_max of A·diag(1/L, 1, 1) (scale-free).
    pub inverse_condition: f64,
    /// Worst-case relative thrust error per unit relative torque error (k ≥ 1).
    pub amplification: f64,
    /// Worst-case spurious moment per unit thrust for a torque error of ε = 1 (a length:
    /// multiply by ε and the thrust for the moment).
    pub moment_arm: f64,
    /// Torques of the nominal thrust alone, per unit thrust (a length).
    pub torque_per_thrust: [f64; 3],
}

/// The conditioning at one pose; None at a singular map.
pub fn conditioning(g: &Geometry, theta: &[f64; 3], pose: &Pose) -> Option<Conditioning> {
    let a = gimbal_map(g, theta, pose)?;
    let inv = a.try_inverse()?;
    if !inv.iter().all(|x| x.is_finite()) {
        return None;
    }
    let scaled = a * Matrix3::from_diagonal(&V3::new(1.0 / g.char_length, 1.0, 1.0));
    let t0 = a.column(0);
    let tmax = t0.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let r_f = inv.row(0);
    let l1: f64 = r_f.iter().map(|x| x.abs()).sum();
    let mut arm = 0.0_f64;
    for corner in 0..8 {
        let d = Vector3::from([0, 1, 2].map(|i| if corner >> i & 1 == 1 { 1.0 } else { -1.0 }));
        let w = inv * d;
        arm = arm.max(w[1].hypot(w[2]));
    }
    Some(Conditioning {
        inverse_condition: kinematics::inverse_condition3(&scaled),
        amplification: tmax * l1,
        moment_arm: tmax * arm,
        torque_per_thrust: [t0[0], t0[1], t0[2]],
    })
}

/// One cell of the map.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThrustCell {
    pub tilt_deg: f64,
    pub azimuth_deg: f64,
    /// None when out of reach or the map is singular.
    pub conditioning: Option<Conditioning>,
    /// All four singularity measures ≥ the margin.
    pub singularity_free: bool,
}

/// A worst or best case and where.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Extreme {
    pub value: f64,
    pub tilt_deg: f64,
    pub azimuth_deg: f64,
}

/// The thrust-from-torques study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ThrustResult {
    pub thrust_lbf: f64,
    pub torque_error_pct: f64,
    pub plunge: f64,
    pub tilt_step_deg: f64,
    pub azimuth_step_deg: f64,
    pub margin: f64,
    /// Rows by tilt, columns by azimuth.
    pub cells: Vec<Vec<ThrustCell>>,
    /// Over the singularity-free cells: the worst (largest) amplification, the worst
    /// (smallest) inverse condition number, the largest torque for the nominal thrust.
    pub worst_amplification: Extreme,
    pub worst_inverse_condition: Extreme,
    pub max_torque_lbf_in: Extreme,
    /// The same over the singularity-free cells at tilt ≤ 90°.
    pub hemisphere_worst_amplification: Extreme,
    pub hemisphere_worst_inverse_condition: Extreme,
    /// The thrust error (lbf) and spurious moment (lbf·in) at the worst singularity-free
    /// cell for the scenario's torque error.
    pub worst_thrust_error_lbf: f64,
    pub worst_spurious_moment_lbf_in: f64,
    /// Round trip at every evaluated cell: the largest relative error of the recovered
    /// wrench for the nominal thrust plus moments of 0.5·thrust·L on each axis.
    pub round_trip: f64,
}

/// Map the conditioning over tilt × azimuth at one plunge.
pub fn map(
    g: &Geometry,
    t: &ThrustSpec,
    margin: f64,
    plunge_nominal: f64,
    unit: LengthUnit,
) -> ThrustResult {
    let gi = loads::in_inches(g, unit);
    let plunge = t.plunge.unwrap_or(plunge_nominal);
    let nt = ((t.max_tilt_deg / t.tilt_step_deg) + 1e-9).floor() as usize + 1;
    let na = ((360.0 / t.azimuth_step_deg) - 1e-9).floor() as usize + 1;
    let mut cells = Vec::with_capacity(nt);
    let mut round_trip = 0.0_f64;
    let mut wa = Extreme::default();
    let mut wi = Extreme {
        value: f64::INFINITY,
        ..Extreme::default()
    };
    let mut mt = Extreme::default();
    let mut ha = Extreme::default();
    let mut hi = Extreme {
        value: f64::INFINITY,
        ..Extreme::default()
    };
    let mut worst_arm = 0.0;
    for j in 0..nt {
        let tilt = j as f64 * t.tilt_step_deg;
        let mut row = Vec::with_capacity(na);
        for a in 0..na {
            let az = a as f64 * t.azimuth_step_deg;
            let solved =
                Pose::from_angles(tilt.to_radians(), az.to_radians(), plunge * unit.inches())
                    .and_then(|pose| {
                        kinematics::reach(&gi, &pose, None)
                            .ok()
                            .map(|th| (pose, th))
                    });
            let mut cell = ThrustCell {
                tilt_deg: tilt,
                azimuth_deg: az,
                conditioning: None,
                singularity_free: false,
            };
            if let Some((pose, th)) = solved {
                cell.singularity_free = kinematics::measures(&gi, &th, &pose).min() >= margin;
                cell.conditioning = conditioning(&gi, &th, &pose);
                // Round trip of a known wrench through the full chain and back.
                let (p, e1, e2) = basis(&pose);
                let w = [
                    t.thrust_lbf,
                    0.5 * t.thrust_lbf * gi.char_length,
                    -0.5 * t.thrust_lbf * gi.char_length,
                ];
                if let Some(s) =
                    loads::full_chain(&gi, &th, &pose, &(e1 * w[1] + e2 * w[2]), &(p * w[0]))
                {
                    if let Some(back) = thrust_from_torques(&gi, &th, &pose, &s.torque) {
                        let scale = w[0].abs() + (w[1].abs() + w[2].abs()) / gi.char_length;
                        let err = (back[0] - w[0]).abs()
                            + ((back[1] - w[1]).abs() + (back[2] - w[2]).abs()) / gi.char_length;
                        round_trip = round_trip.max(err / scale);
                    }
                }
            }
            if let (Some(c), true) = (cell.conditioning, cell.singularity_free) {
                let at = |v| Extreme {
                    value: v,
                    tilt_deg: tilt,
                    azimuth_deg: az,
                };
                if c.amplification > wa.value {
                    wa = at(c.amplification);
                    worst_arm = c.moment_arm;
                }
                if c.inverse_condition < wi.value {
                    wi = at(c.inverse_condition);
                }
                let tq = c
                    .torque_per_thrust
                    .iter()
                    .fold(0.0_f64, |m, x| m.max(x.abs()))
                    * t.thrust_lbf;
                if tq > mt.value {
                    mt = at(tq);
                }
                if tilt <= 90.0 + 1e-9 {
                    if c.amplification > ha.value {
                        ha = at(c.amplification);
                    }
                    if c.inverse_condition < hi.value {
                        hi = at(c.inverse_condition);
                    }
                }
            }
            row.push(cell);
        }
        cells.push(row);
    }
    let eps = t.torque_error_pct / 100.0;
    ThrustResult {
        thrust_lbf: t.thrust_lbf,
        torque_error_pct: t.torque_error_pct,
        plunge,
        tilt_step_deg: t.tilt_step_deg,
        azimuth_step_deg: t.azimuth_step_deg,
        margin,
        cells,
        worst_amplification: wa,
        worst_inverse_condition: wi,
        max_torque_lbf_in: mt,
        hemisphere_worst_amplification: ha,
        hemisphere_worst_inverse_condition: hi,
        worst_thrust_error_lbf: eps * wa.value * t.thrust_lbf,
        worst_spurious_moment_lbf_in: eps * worst_arm * t.thrust_lbf,
        round_trip,
    }
}
