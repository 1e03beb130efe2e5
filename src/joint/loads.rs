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
//! The load case (report A 4.7.1: "820 ft-lb torque load", direction not stated): a moment of
//! fixed magnitude, in the worst direction, two readings of the wording:
//! - ⊥ the pointing axis p (a bending moment on the array's mast), worst over the angle χ
//!   in that plane (exact: for torques |τ_i|max = |τ_F,i| + |T_i|; for the force and
//!   bending-moment magnitudes by [`max_on_circle`]);
//! - any direction, a roll component about p included (worst over the unit sphere: exact,
//!   |τ_i|max = |τ_F,i| + |(T_e1, T_e2, T_p)_i|; forces by [`max_on_sphere`]). A moment
//!   about p is NOT carried by the constraints: only a moment about the midplane normal n
//!   is free (every actuator torque is ⊥ n in moment space), and p ∦ n at any tilt ≠ 0.
//!
//! Both along the tilt sweep with the azimuth turning fully, the first also over the whole
//! workspace ([`workspace_map`]); the peaks against an actuator's ratings ([`rate`]).

use nalgebra::{Matrix3, Vector3, Vector6};
use serde::{Deserialize, Serialize};

use super::kinematics::{self, Geometry, Pose, V3};
use super::scenario::{ActuatorSpec, LengthUnit, LoadSpec};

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
    /// The moment in any direction (about p included): worst |τ_i| over the unit sphere
    /// of directions (lbf·in).
    pub torque_any_lbf_in: [f64; 3],
    /// Worst |f_i| over the sphere of moment directions (lbf).
    pub joint_force_any_lbf: [f64; 3],
    /// Signed τ_i of a moment of the case's magnitude about p alone (a roll moment, lbf·in).
    pub torque_roll_lbf_in: [f64; 3],
    /// The direction of the sphere's worst torque (base frame) and its angle from the p
    /// axis (deg, 0-90; 90 = ⊥ p).
    pub worst_any_dir: [f64; 3],
    pub worst_any_from_p_deg: f64,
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
    /// The same moment in any direction (a roll component about p included).
    pub any_direction: AnyDirection,
    /// The same load case over the whole workspace (when asked for).
    pub map: Option<LoadMap>,
    /// The actuator against the peaks (when given).
    pub actuator: Option<ActuatorCheck>,
}

/// The sweep's peaks for the moment in any direction (the sphere of directions), and for a
/// roll moment about p alone.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AnyDirection {
    pub peak_torque_lbf_in: f64,
    pub peak_torque_leg: usize,
    pub peak_torque_azimuth_deg: f64,
    /// Angle of that worst moment from the pointing axis (deg, 0-90; 90 = ⊥ p).
    pub peak_torque_from_p_deg: f64,
    pub peak_force_lbf: f64,
    pub peak_force_leg: usize,
    pub peak_force_azimuth_deg: f64,
    /// Largest |τ_i| of the moment about p alone (lbf·in).
    pub peak_roll_torque_lbf_in: f64,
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

/// The largest |a + b cos χ + c sin χ| over χ, and its χ (rad): 36 samples, then Newton on
/// the derivative of the squared norm from the best one (a trigonometric polynomial of
/// degree 2 has at most two maxima, so the best sample lies in the global maximum's basin
/// or ties it); converges to round-off.
pub fn max_on_circle(a: &V3, b: &V3, c: &V3) -> (f64, f64) {
    let at = |chi: f64| {
        let (s, co) = chi.sin_cos();
        a + b * co + c * s
    };
    let mut best = (at(0.0).norm_squared(), 0.0);
    for k in 1..36 {
        let chi = (10.0 * k as f64).to_radians();
        let f = at(chi).norm_squared();
        if f > best.0 {
            best = (f, chi);
        }
    }
    let mut chi = best.1;
    for _ in 0..12 {
        let (s, co) = chi.sin_cos();
        let v = a + b * co + c * s;
        let dv = c * co - b * s;
        let d1 = 2.0 * v.dot(&dv);
        let d2 = 2.0 * (dv.norm_squared() - v.dot(&(v - a)));
        if d2 >= 0.0 {
            break;
        }
        let step = -d1 / d2;
        let next = chi + step.clamp(-0.2, 0.2);
        let f = at(next).norm_squared();
        if f < best.0 {
            break;
        }
        best = (f, next);
        chi = next;
        if step.abs() < 1e-14 {
            break;
        }
    }
    (best.0.sqrt(), best.1)
}

/// The largest |a + B m| over unit vectors m (B = [b1 b2 b3] as columns), and the m that
/// gives it: maximise mᵀGm + 2gᵀm (G = BᵀB, g = Bᵀa) on the sphere. Stationary points
/// solve (λI − G) m = g; the global maximum has λ ≥ λ_1 (G's largest eigenvalue), where
/// |m(λ)| = |Σ g_k v_k/(λ − λ_k)| falls monotonically from ∞ to 0, so one bisection on
/// λ > λ_1 finds it (the trust-region secular equation, Moré & Sorensen 1983). In the hard
/// case (g ⊥ v_1, |m(λ_1)| ≤ 1) m = m(λ_1) + t v_1 with t making it unit. Exact to round-off
/// (a test against dense sampling).
pub fn max_on_sphere(a: &V3, b: &[V3; 3]) -> (f64, V3) {
    let bm = Matrix3::from_columns(b);
    let gm = bm.transpose() * bm;
    let g = bm.transpose() * a;
    let eig = gm.symmetric_eigen();
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
    let lam = order.map(|k| eig.eigenvalues[k]);
    let vec = order.map(|k| eig.eigenvectors.column(k).into_owned());
    let gk = vec.map(|v| v.dot(&g));
    let scale = lam[0].abs().max(g.norm()).max(1e-300);
    let tol = 1e-12 * scale;
    // The eigenspace of λ_1 (eigenvalues within round-off of it).
    let top = |k: usize| lam[0] - lam[k] <= tol;
    let m_of = |l: f64, skip_top: bool| -> V3 {
        (0..3)
            .filter(|&k| !(skip_top && top(k)))
            .map(|k| vec[k] * (gk[k] / (l - lam[k])))
            .sum()
    };
    let g_top = (0..3)
        .filter(|&k| top(k))
        .map(|k| gk[k] * gk[k])
        .sum::<f64>();
    let m0 = m_of(lam[0], true);
    let m = if g_top.sqrt() <= 1e-13 * scale && m0.norm() <= 1.0 {
        // Hard case: either sign of t gives a maximum; take the larger (ties: +).
        let t = (1.0 - m0.norm_squared()).max(0.0).sqrt();
        let (c1, c2) = (m0 + vec[0] * t, m0 - vec[0] * t);
        if (a + bm * c1).norm() >= (a + bm * c2).norm() {
            c1
        } else {
            c2
        }
    } else {
        // |m(λ)| = 1 on (λ_1, λ_1 + |g|]: |m| > 1 just above λ_1 (|g_1|/(λ − λ_1) → ∞, or
        // |m0| > 1) and |m| ≤ |g|/(λ − λ_1) ≤ 1 at λ_1 + |g|.
        let (mut lo, mut hi) = (lam[0], lam[0] + g.norm());
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if m_of(mid, false).norm() > 1.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        m_of(hi, false).normalize()
    };
    ((a + bm * m).norm(), m)
}

/// The basis of the moments ⊥ the pointing p at a pose: (p, e1, e2), e1 along ẑ × p (x̂ at
/// zero tilt), e2 = p × e1.
pub fn pointing_basis(pose: &Pose) -> (V3, V3, V3) {
    let p = pose.pointing();
    let a = V3::z().cross(&p);
    let e1 = if a.norm() < 1e-12 {
        V3::x()
    } else {
        a.normalize()
    };
    (p, e1, p.cross(&e1))
}

/// The worst-case loads of one pose for a moment of magnitude `moment` ⊥ p plus `force`.
pub fn worst_case(
    g: &Geometry,
    theta: &[f64; 3],
    pose: &Pose,
    moment: f64,
    force: &V3,
) -> Option<(LoadSample, f64)> {
    let (p, e1, e2) = pointing_basis(pose);
    let s1 = full_chain(g, theta, pose, &(e1 * moment), &V3::zeros())?;
    let s2 = full_chain(g, theta, pose, &(e2 * moment), &V3::zeros())?;
    let s3 = full_chain(g, theta, pose, &(p * moment), &V3::zeros())?;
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
        torque_any_lbf_in: [0, 1, 2]
            .map(|i| s0.torque[i].abs() + V3::new(s1.torque[i], s2.torque[i], s3.torque[i]).norm()),
        joint_force_any_lbf: [0, 1, 2]
            .map(|i| max_on_sphere(&s0.force[i], &[s1.force[i], s2.force[i], s3.force[i]]).0),
        torque_roll_lbf_in: s3.torque,
        worst_any_dir: [0.0; 3],
        worst_any_from_p_deg: 0.0,
    };
    // The sphere's worst torque: τ_F + T·m peaks at m ∥ ±T (the sign of τ_F), exact.
    let (_, wl) = arg_max(&sample.torque_any_lbf_in);
    let tv = V3::new(s1.torque[wl], s2.torque[wl], s3.torque[wl]);
    if tv.norm() > 0.0 {
        let sg = if s0.torque[wl] < 0.0 { -1.0 } else { 1.0 };
        let m = tv.normalize() * sg;
        let d = e1 * m.x + e2 * m.y + p * m.z;
        sample.worst_any_dir = [d.x, d.y, d.z];
        sample.worst_any_from_p_deg = m.z.abs().min(1.0).acos().to_degrees();
    }
    for i in 0..3 {
        sample.joint_force_lbf[i] = max_on_circle(&s0.force[i], &s1.force[i], &s2.force[i]).0;
        sample.base_moment_lbf_in[i] =
            max_on_circle(&s0.base_moment[i], &s1.base_moment[i], &s2.base_moment[i]).0;
        sample.distal_moment_lbf_in[i] = max_on_circle(
            &s0.distal_moment[i],
            &s1.distal_moment[i],
            &s2.distal_moment[i],
        )
        .0;
    }
    // The torque of leg i, τ_F + T1 cos χ + T2 sin χ, peaks in magnitude at
    // |τ_F| + hypot(T1, T2), where (cos χ, sin χ) ∥ ±(T1, T2) (sign of τ_F): exact.
    let mut worst_leg = 0;
    for i in 1..3 {
        if torque[i] > torque[worst_leg] {
            worst_leg = i;
        }
    }
    let (t1, t2) = (s1.torque[worst_leg], s2.torque[worst_leg]);
    let sign = if s0.torque[worst_leg] < 0.0 {
        -1.0
    } else {
        1.0
    };
    let chi = if t1 == 0.0 && t2 == 0.0 {
        0.0
    } else {
        (sign * t2).atan2(sign * t1)
    };
    let (sc, cc) = chi.sin_cos();
    sample.torque_at_worst_lbf_in =
        [0, 1, 2].map(|i| s0.torque[i] + s1.torque[i] * cc + s2.torque[i] * sc);
    sample.worst_direction_deg = chi.to_degrees().rem_euclid(360.0);
    let d = e1 * cc + e2 * sc;
    sample.worst_moment_dir = [d.x, d.y, d.z];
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
                    torque_any_lbf_in: [f64::NAN; 3],
                    joint_force_any_lbf: [f64::NAN; 3],
                    torque_roll_lbf_in: [f64::NAN; 3],
                    worst_any_dir: [f64::NAN; 3],
                    worst_any_from_p_deg: f64::NAN,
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
    let (pta_v, pta_l, pta_a) = peak(&|s| s.torque_any_lbf_in);
    let (pfa_v, pfa_l, pfa_a) = peak(&|s| s.joint_force_any_lbf);
    let (prl, _, _) = peak(&|s| s.torque_roll_lbf_in.map(f64::abs));
    let any_from_p = samples
        .iter()
        .find(|s| s.reachable && s.azimuth_deg == pta_a)
        .map_or(f64::NAN, |s| s.worst_any_from_p_deg);
    LoadsResult {
        any_direction: AnyDirection {
            peak_torque_lbf_in: pta_v,
            peak_torque_leg: pta_l,
            peak_torque_azimuth_deg: pta_a,
            peak_torque_from_p_deg: any_from_p,
            peak_force_lbf: pfa_v,
            peak_force_leg: pfa_l,
            peak_force_azimuth_deg: pfa_a,
            peak_roll_torque_lbf_in: prl,
        },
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
        map: None,
        actuator: None,
    }
}

/// Where a peak load sits.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Peak {
    pub value: f64,
    /// 0-based leg.
    pub leg: usize,
    pub tilt_deg: f64,
    pub azimuth_deg: f64,
    pub plunge: f64,
}

impl Peak {
    fn offer(&mut self, value: f64, leg: usize, tilt: f64, az: f64, plunge: f64) {
        if value > self.value {
            *self = Peak {
                value,
                leg,
                tilt_deg: tilt,
                azimuth_deg: az,
                plunge,
            };
        }
    }
}

/// One plunge level of the load map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadLevel {
    pub plunge: f64,
    /// Singularity-free poses of the grid at this level (loads evaluated).
    pub poses: usize,
    /// Worst actuator torque (lbf·in) and joint force (lbf) over the hemisphere of
    /// pointings (tilt ≤ 90°, the report's tracking range), singularity-free poses.
    pub hemisphere_torque: Peak,
    pub hemisphere_force: Peak,
    /// The same over every singularity-free pose of the level.
    pub torque: Peak,
    pub force: Peak,
}

/// The load case over the whole workspace.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadMap {
    pub tilt_step_deg: f64,
    pub azimuth_step_deg: f64,
    pub margin: f64,
    pub levels: Vec<LoadLevel>,
    /// Worst over all levels: hemisphere and all singularity-free poses.
    pub hemisphere_torque: Peak,
    pub hemisphere_force: Peak,
    pub torque: Peak,
    pub force: Peak,
    /// Index of the level at the sweep's plunge.
    pub sweep_level: usize,
    /// At the sweep's plunge: worst torque over azimuth for each tilt of the grid (lbf·in;
    /// None where some azimuth is out of reach or near a singularity).
    pub torque_by_tilt: Vec<(f64, Option<f64>)>,
}

struct Cell {
    tilt: f64,
    /// (worst torque, its leg), (worst force, its leg); None when not evaluated.
    loads: Option<((f64, usize), (f64, usize))>,
}

fn arg_max(x: &[f64; 3]) -> (f64, usize) {
    let mut k = 0;
    for i in 1..3 {
        if x[i] > x[k] {
            k = i;
        }
    }
    (x[k], k)
}

/// The load case over tilt × azimuth × plunge levels, singularity-free poses only (every
/// measure ≥ `margin`; near a singularity the loads grow without bound). Columns of
/// (level, azimuth) run on rayon and are reduced in index order: the same bits on any
/// thread count.
pub fn workspace_map(
    g: &Geometry,
    l: &LoadSpec,
    spec: &super::scenario::LoadMapSpec,
    margin: f64,
    plunge_nominal: f64,
    unit: LengthUnit,
) -> LoadMap {
    use rayon::prelude::*;
    let gi = in_inches(g, unit);
    let k = unit.inches();
    let sweep_plunge = l.plunge.unwrap_or(plunge_nominal);
    let moment = l.moment_lbf_ft * 12.0;
    let fl = super::scenario::arr3(&l.force_lbf);
    let force = V3::new(fl[0], fl[1], fl[2]);
    let (plunges, sweep_level) =
        super::workspace::plunge_levels(g, spec.plunge_levels, sweep_plunge);
    let nt = ((179.0 / spec.tilt_step_deg) + 1e-9).floor() as usize + 1;
    let na = ((360.0 / spec.azimuth_step_deg) - 1e-9).floor() as usize + 1;
    let tilts: Vec<f64> = (0..nt).map(|j| j as f64 * spec.tilt_step_deg).collect();
    let azs: Vec<f64> = (0..na).map(|j| j as f64 * spec.azimuth_step_deg).collect();
    let jobs: Vec<(usize, usize)> = (0..plunges.len())
        .flat_map(|lv| (0..na).map(move |a| (lv, a)))
        .collect();
    let columns: Vec<Vec<Cell>> = jobs
        .par_iter()
        .map(|&(lv, a)| {
            tilts
                .iter()
                .map(|&t| {
                    let loads =
                        Pose::from_angles(t.to_radians(), azs[a].to_radians(), plunges[lv] * k)
                            .and_then(|pose| {
                                let th = kinematics::reach(&gi, &pose, None).ok()?;
                                if kinematics::measures(&gi, &th, &pose).min() < margin {
                                    return None;
                                }
                                let (s, _) = worst_case(&gi, &th, &pose, moment, &force)?;
                                Some((arg_max(&s.torque_lbf_in), arg_max(&s.joint_force_lbf)))
                            });
                    Cell { tilt: t, loads }
                })
                .collect()
        })
        .collect();
    let mut levels = Vec::new();
    let (mut ht, mut hf, mut at, mut af) = (
        Peak::default(),
        Peak::default(),
        Peak::default(),
        Peak::default(),
    );
    for (lv, p) in plunges.iter().enumerate() {
        let mut lvl = LoadLevel {
            plunge: *p,
            poses: 0,
            hemisphere_torque: Peak::default(),
            hemisphere_force: Peak::default(),
            torque: Peak::default(),
            force: Peak::default(),
        };
        for (a, az) in azs.iter().enumerate() {
            for c in &columns[lv * na + a] {
                let Some(((tq, tl), (fo, fl))) = c.loads else {
                    continue;
                };
                lvl.poses += 1;
                lvl.torque.offer(tq, tl, c.tilt, *az, *p);
                lvl.force.offer(fo, fl, c.tilt, *az, *p);
                if c.tilt <= 90.0 + 1e-9 {
                    lvl.hemisphere_torque.offer(tq, tl, c.tilt, *az, *p);
                    lvl.hemisphere_force.offer(fo, fl, c.tilt, *az, *p);
                }
            }
        }
        for (dst, src) in [
            (&mut ht, &lvl.hemisphere_torque),
            (&mut hf, &lvl.hemisphere_force),
            (&mut at, &lvl.torque),
            (&mut af, &lvl.force),
        ] {
            if src.value > dst.value {
                *dst = src.clone();
            }
        }
        levels.push(lvl);
    }
    let torque_by_tilt = (0..nt)
        .map(|j| {
            let worst = (0..na).try_fold(0.0_f64, |w, a| {
                columns[sweep_level * na + a][j]
                    .loads
                    .map(|((tq, _), _)| w.max(tq))
            });
            (tilts[j], worst)
        })
        .collect();
    LoadMap {
        tilt_step_deg: spec.tilt_step_deg,
        azimuth_step_deg: spec.azimuth_step_deg,
        margin,
        levels,
        hemisphere_torque: ht,
        hemisphere_force: hf,
        torque: at,
        force: af,
        sweep_level,
        torque_by_tilt,
    }
}

/// N·m in lbf·in: 1 lbf·in = 4.4482216152605 N × 0.0254 m.
pub const NM_PER_LBF_IN: f64 = 4.448_221_615_260_5 * 0.0254;

/// One rating against one demand.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RatingLine {
    /// What the capacity is ("continuous", "repeated peak", "momentary peak").
    pub what: String,
    /// Output torque the actuator can give (lbf·in), and what limits it.
    pub capacity_lbf_in: f64,
    pub limited_by: String,
    /// capacity / demand − 1 (negative: short of the demand).
    pub margin: f64,
}

/// An actuator's ratings against one peak demand.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActuatorDemand {
    /// Where the demand comes from ("90° pitch, full azimuth turn", "hemisphere", ...).
    pub case: String,
    pub demand_lbf_in: f64,
    pub lines: Vec<RatingLine>,
    /// The demand within the repeated-peak capacity (motor stall through the gear, and the
    /// gear's repeated-peak limit).
    pub carries: bool,
    /// Gear ratio that would let the motor's stall torque carry the demand (same η).
    pub ratio_needed_at_stall: f64,
}

/// The actuator check.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActuatorCheck {
    pub name: String,
    pub source: String,
    /// Gear-head output the motor can drive: continuous and stall torque × ratio × η (lbf·in).
    pub motor_continuous_output_lbf_in: f64,
    pub motor_stall_output_lbf_in: f64,
    pub gear_rated_lbf_in: f64,
    pub gear_repeated_peak_lbf_in: f64,
    pub gear_momentary_peak_lbf_in: f64,
    pub gear_ratio: f64,
    pub gear_efficiency: f64,
    pub demands: Vec<ActuatorDemand>,
}

/// Rate the actuator against the demands (lbf·in). The motor drives the load through the
/// gear: output = motor torque × ratio × efficiency.
pub fn rate(a: &ActuatorSpec, demands: &[(String, f64)]) -> ActuatorCheck {
    let k = 1.0 / NM_PER_LBF_IN;
    let mc = a.motor_continuous_torque_nm * a.gear_ratio * a.gear_efficiency * k;
    let ms = a.motor_stall_torque_nm * a.gear_ratio * a.gear_efficiency * k;
    let (gr, gp, gm) = (
        a.gear_rated_torque_nm * k,
        a.gear_repeated_peak_torque_nm * k,
        a.gear_momentary_peak_torque_nm * k,
    );
    let lesser = |m: f64, mname: &str, gv: f64, gname: &str| -> (f64, String) {
        if m <= gv {
            (m, mname.to_string())
        } else {
            (gv, gname.to_string())
        }
    };
    let caps = [
        (
            "continuous",
            lesser(mc, "motor continuous", gr, "gear rated"),
        ),
        (
            "repeated peak",
            lesser(ms, "motor stall", gp, "gear repeated peak"),
        ),
        (
            "momentary peak",
            lesser(ms, "motor stall", gm, "gear momentary peak"),
        ),
    ];
    ActuatorCheck {
        name: a.name.clone(),
        source: a.source.clone(),
        motor_continuous_output_lbf_in: mc,
        motor_stall_output_lbf_in: ms,
        gear_rated_lbf_in: gr,
        gear_repeated_peak_lbf_in: gp,
        gear_momentary_peak_lbf_in: gm,
        gear_ratio: a.gear_ratio,
        gear_efficiency: a.gear_efficiency,
        demands: demands
            .iter()
            .map(|(case, d)| ActuatorDemand {
                case: case.clone(),
                demand_lbf_in: *d,
                lines: caps
                    .iter()
                    .map(|(what, (cap, by))| RatingLine {
                        what: what.to_string(),
                        capacity_lbf_in: *cap,
                        limited_by: by.clone(),
                        margin: cap / d - 1.0,
                    })
                    .collect(),
                carries: *d <= caps[1].1 .0,
                ratio_needed_at_stall: d * NM_PER_LBF_IN
                    / (a.motor_stall_torque_nm * a.gear_efficiency),
            })
            .collect(),
    }
}
