//! Kinetostatics: actuator torques and joint (bearing) forces for an external wrench on the
//! distal plate, massless links, ideal joints.
//!
//! Full chain (every joint of the 5R legs): the middle three revolutes of a leg meet at its
//! midpoint m_i and act there as a spherical group, so the distal link i carries a force
//! f_i (on the plate) through m_i; its distal revolute (axis v_i at d_i) passes no moment
//! about v_i, so f_i ∈ span(r̂_i, v_i), r_i = m_i − d_i. Plate equilibrium
//! Σ f_i + F = 0, Σ (m_i − c) × f_i + M = 0 (M about the distal centre c, F at c) gives the
//! six coefficients (the constraint matrix of `kinematics::constraint_matrix`). Then, per
//! leg:
//! - joints 2-4 (midpoint) and joint 5 (distal) carry f_i; joint 5 also a bending moment
//!   r_i × f_i (⊥ v_i);
//! - joint 1 (base) carries f_i and the bending moment ((m_i − b_i) × f_i)⊥u_i, and the
//!   actuator torque is τ_i = u_i·((m_i − b_i) × f_i).
//!
//! Reduced map (the equivalent R-S-R, design note): Σσ_i = −F·n,
//! Σσ_i (n × m_i) = (I − nnᵀ)(M + h n × F), τ_i = 2 (n·t_i) σ_i. Both must agree (a
//! test), and satisfy virtual work Σ τ_i θ̇_i + M·ω + F·ċ = 0 (a test).
//!
//! The load case: a moment of fixed magnitude perpendicular to the pointing axis, in the
//! worst direction χ (for torques the worst is exact: |τ_i|max = |τ_F,i| + |T_i|; for
//! forces sampled at 1° in χ), along the tilt sweep with the azimuth turning fully.

use nalgebra::{Matrix3, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::kinematics::{self, Geometry, Pose, V3};
use super::scenario::{LengthUnit, LoadSpec};

/// Loads of one pose for one wrench.
#[derive(Clone, Debug, PartialEq)]
pub struct Statics {
    /// Actuator torques τ_i (torque unit = force × length of the geometry).
    pub torque: [f64; 3],
    /// Force through the joints of leg i (on the plate).
    pub force: [V3; 3],
    /// Bending moment in the base bearing (⊥ u_i).
    pub base_moment: [V3; 3],
    /// Bending moment in the distal bearing (⊥ v_i).
    pub distal_moment: [V3; 3],
}

/// Full-chain statics; None at the constraint singularity.
pub fn full_chain(
    g: &Geometry,
    theta: &[f64; 3],
    pose: &Pose,
    moment: &V3,
    force: &V3,
) -> Option<Statics> {
    let a = kinematics::constraint_matrix(g, theta, pose, false);
    let rhs = -Vector6::new(force.x, force.y, force.z, moment.x, moment.y, moment.z);
    let x = a.lu().solve(&rhs)?;
    if !x.iter().all(|v| v.is_finite()) {
        return None;
    }
    let legs = g.legs();
    let m = g.midpoints(theta);
    let dl = kinematics::distal_legs(g, theta, pose);
    let mut s = Statics {
        torque: [0.0; 3],
        force: [V3::zeros(); 3],
        base_moment: [V3::zeros(); 3],
        distal_moment: [V3::zeros(); 3],
    };
    for i in 0..3 {
        let f = dl[i].link.normalize() * x[2 * i] + dl[i].axis.normalize() * x[2 * i + 1];
        let mb = (m[i] - legs[i].base).cross(&f);
        let tau = legs[i].axis.dot(&mb);
        s.torque[i] = tau;
        s.force[i] = f;
        s.base_moment[i] = mb - legs[i].axis * tau;
        s.distal_moment[i] = dl[i].link.cross(&f);
    }
    Some(s)
}

/// Reduced (R-S-R) actuator torques; None at a singular pose.
pub fn reduced_torques(
    g: &Geometry,
    theta: &[f64; 3],
    pose: &Pose,
    moment: &V3,
    force: &V3,
) -> Option<[f64; 3]> {
    let n = pose.n;
    let m = g.midpoints(theta);
    let t = g.tangents(theta);
    let (e1, e2) = kinematics::tangent_basis(&n);
    let mp = moment + n.cross(force) * pose.h;
    let mut a = Matrix3::zeros();
    for i in 0..3 {
        let ai = n.cross(&m[i]);
        a[(0, i)] = 1.0;
        a[(1, i)] = ai.dot(&e1);
        a[(2, i)] = ai.dot(&e2);
    }
    let sigma = a
        .lu()
        .solve(&Vector3::new(-force.dot(&n), mp.dot(&e1), mp.dot(&e2)))?;
    Some([0, 1, 2].map(|i| 2.0 * n.dot(&t[i]) * sigma[i]))
}

/// One azimuth of the sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadSample {
    pub azimuth_deg: f64,
    pub reachable: bool,
    /// Worst |τ_i| over the moment direction (lbf·in).
    pub torque_lbf_in: [f64; 3],
    /// Signed τ_i at the direction that maximises the largest of the three (lbf·in).
    pub torque_at_worst_lbf_in: [f64; 3],
    /// Moment direction of that worst case, from e1 = the tilt axis toward p × e1 (deg).
    pub worst_direction_deg: f64,
    /// Worst |f_i| over the moment direction: the force through every joint of leg i (lbf).
    pub joint_force_lbf: [f64; 3],
    /// Worst base and distal bearing bending moments (lbf·in).
    pub base_moment_lbf_in: [f64; 3],
    pub distal_moment_lbf_in: [f64; 3],
    /// The actuator angles of the pose (rad; scale-free, so the same in any length unit).
    pub actuator_rad: [f64; 3],
    /// Unit vector of the worst moment direction in the base frame (⊥ the pointing).
    pub worst_moment_dir: [f64; 3],
}

/// The sweep and its worst cases.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadsResult {
    pub moment_lbf_in: f64,
    pub force_lbf: [f64; 3],
    pub tilt_deg: f64,
    pub plunge: f64,
    pub samples: Vec<LoadSample>,
    pub peak_torque_lbf_in: f64,
    pub peak_torque_leg: usize,
    pub peak_torque_azimuth_deg: f64,
    pub peak_force_lbf: f64,
    pub peak_force_leg: usize,
    pub peak_force_azimuth_deg: f64,
    pub peak_base_moment_lbf_in: f64,
    pub peak_distal_moment_lbf_in: f64,
    /// Largest |τ_full − τ_reduced| / max|τ| over the sweep (the two statics maps agree).
    pub reduced_vs_full: f64,
    /// Poses of the sweep out of reach.
    pub unreachable: usize,
}

/// The geometry in inches.
pub fn in_inches(g: &Geometry, unit: LengthUnit) -> Geometry {
    let k = unit.inches();
    Geometry {
        base_radius: g.base_radius * k,
        link_length: g.link_length * k,
        plunge_min: g.plunge_min * k,
        plunge_max: g.plunge_max * k,
        char_length: g.char_length * k,
        ..g.clone()
    }
}

/// The worst-case loads of one pose for a moment of magnitude `moment` ⊥ p plus `force`.
pub fn worst_case(
    g: &Geometry,
    theta: &[f64; 3],
    pose: &Pose,
    moment: f64,
    force: &V3,
) -> Option<(LoadSample, f64)> {
    let p = pose.pointing();
    let a = V3::z().cross(&p);
    let e1 = if a.norm() < 1e-12 {
        V3::x()
    } else {
        a.normalize()
    };
    let e2 = p.cross(&e1);
    let s1 = full_chain(g, theta, pose, &(e1 * moment), &V3::zeros())?;
    let s2 = full_chain(g, theta, pose, &(e2 * moment), &V3::zeros())?;
    let s0 = full_chain(g, theta, pose, &V3::zeros(), force)?;
    let red = reduced_torques(g, theta, pose, &(e1 * moment), force)?;
    let torque = [0, 1, 2].map(|i| s0.torque[i].abs() + s1.torque[i].hypot(s2.torque[i]));
    let mut sample = LoadSample {
        azimuth_deg: pose.azimuth().to_degrees(),
        reachable: true,
        torque_lbf_in: torque,
        torque_at_worst_lbf_in: [0.0; 3],
        worst_direction_deg: 0.0,
        joint_force_lbf: [0.0; 3],
        base_moment_lbf_in: [0.0; 3],
        distal_moment_lbf_in: [0.0; 3],
        actuator_rad: *theta,
        worst_moment_dir: [0.0; 3],
    };
    let mut worst = -1.0;
    for k in 0..360 {
        let chi = (k as f64).to_radians();
        let (sc, cc) = chi.sin_cos();
        let at =
            |x: &[V3; 3], y: &[V3; 3], z: &[V3; 3], i: usize| (x[i] + y[i] * cc + z[i] * sc).norm();
        for i in 0..3 {
            sample.joint_force_lbf[i] =
                sample.joint_force_lbf[i].max(at(&s0.force, &s1.force, &s2.force, i));
            sample.base_moment_lbf_in[i] = sample.base_moment_lbf_in[i].max(at(
                &s0.base_moment,
                &s1.base_moment,
                &s2.base_moment,
                i,
            ));
            sample.distal_moment_lbf_in[i] = sample.distal_moment_lbf_in[i].max(at(
                &s0.distal_moment,
                &s1.distal_moment,
                &s2.distal_moment,
                i,
            ));
        }
        let tq = [0, 1, 2].map(|i| s0.torque[i] + s1.torque[i] * cc + s2.torque[i] * sc);
        let big = tq.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
        if big > worst {
            worst = big;
            sample.torque_at_worst_lbf_in = tq;
            sample.worst_direction_deg = k as f64;
            let d = e1 * cc + e2 * sc;
            sample.worst_moment_dir = [d.x, d.y, d.z];
        }
    }
    // Reduced map against the full chain at χ = 0.
    let full0 = [0, 1, 2].map(|i| s0.torque[i] + s1.torque[i]);
    let scale = full0.iter().fold(1e-300_f64, |a, x| a.max(x.abs()));
    let diff = (0..3).fold(0.0_f64, |a, i| a.max((full0[i] - red[i]).abs())) / scale;
    Some((sample, diff))
}

/// The load sweep: tilt fixed, azimuth over a full turn.
pub fn sweep(g: &Geometry, l: &LoadSpec, plunge_nominal: f64, unit: LengthUnit) -> LoadsResult {
    let gi = in_inches(g, unit);
    let plunge = l.plunge.unwrap_or(plunge_nominal);
    let moment = l.moment_lbf_ft * 12.0;
    let fl = super::scenario::arr3(&l.force_lbf);
    let force = V3::new(fl[0], fl[1], fl[2]);
    let mut samples = Vec::with_capacity(l.azimuth_samples);
    let mut prev: Option<[f64; 3]> = None;
    let mut reduced_vs_full = 0.0_f64;
    let mut unreachable = 0;
    for k in 0..l.azimuth_samples {
        let az = 360.0 * k as f64 / (l.azimuth_samples - 1) as f64;
        let pose = Pose::from_angles(
            l.tilt_deg.to_radians(),
            az.to_radians(),
            plunge * unit.inches(),
        );
        let solved = pose.and_then(|p| {
            kinematics::reach(&gi, &p, prev.as_ref())
                .ok()
                .map(|t| (p, t))
        });
        let ws = solved.and_then(|(p, t)| {
            prev = Some(t);
            worst_case(&gi, &t, &p, moment, &force)
        });
        match ws {
            Some((mut s, d)) => {
                s.azimuth_deg = az;
                reduced_vs_full = reduced_vs_full.max(d);
                samples.push(s);
            }
            None => {
                unreachable += 1;
                samples.push(LoadSample {
                    azimuth_deg: az,
                    reachable: false,
                    torque_lbf_in: [f64::NAN; 3],
                    torque_at_worst_lbf_in: [f64::NAN; 3],
                    worst_direction_deg: f64::NAN,
                    joint_force_lbf: [f64::NAN; 3],
                    base_moment_lbf_in: [f64::NAN; 3],
                    distal_moment_lbf_in: [f64::NAN; 3],
                    actuator_rad: [f64::NAN; 3],
                    worst_moment_dir: [f64::NAN; 3],
                });
            }
        }
    }
    let peak = |f: &dyn Fn(&LoadSample) -> [f64; 3]| -> (f64, usize, f64) {
        let mut best = (0.0, 0, 0.0);
        for s in samples.iter().filter(|s| s.reachable) {
            for (i, v) in f(s).iter().enumerate() {
                if *v > best.0 {
                    best = (*v, i, s.azimuth_deg);
                }
            }
        }
        best
    };
    let (pt, ptl, pta) = peak(&|s| s.torque_lbf_in);
    let (pf, pfl, pfa) = peak(&|s| s.joint_force_lbf);
    let (pb, _, _) = peak(&|s| s.base_moment_lbf_in);
    let (pd, _, _) = peak(&|s| s.distal_moment_lbf_in);
    LoadsResult {
        moment_lbf_in: moment,
        force_lbf: fl,
        tilt_deg: l.tilt_deg,
        plunge,
        samples,
        peak_torque_lbf_in: pt,
        peak_torque_leg: ptl,
        peak_torque_azimuth_deg: pta,
        peak_force_lbf: pf,
        peak_force_leg: pfl,
        peak_force_azimuth_deg: pfa,
        peak_base_moment_lbf_in: pb,
        peak_distal_moment_lbf_in: pd,
        reduced_vs_full,
        unreachable,
    }
}
