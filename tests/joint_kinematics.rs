//! Spatial joint: the kinematics against the design note's test vectors, round trips over
//! thousands of seeded random poses, the Jacobian against finite differences, and the
//! statics by virtual work.

use mxer::joint::kinematics::{self, Geometry, Pose, V3};
use mxer::joint::loads;
use mxer::rng::Rng;

fn geometry(rb: f64, l: f64) -> Geometry {
    Geometry {
        base_radius: rb,
        link_length: l,
        azimuths: [0.0, 120.0_f64.to_radians(), 240.0_f64.to_radians()],
        zero: [0.0; 3],
        theta_min: kinematics::ANGLE_LO,
        theta_max: kinematics::ANGLE_LO + std::f64::consts::TAU,
        plunge_min: 0.0,
        plunge_max: 2.0 * l,
        char_length: rb,
    }
}

/// The design note's forward-kinematics vectors [S] (b = 0.5, l = 1), to their 4 printed
/// decimals.
#[test]
fn forward_kinematics_matches_the_published_vectors() {
    let g = geometry(0.5, 1.0);
    let p = kinematics::forward(&g, &[2.0, 2.0, 2.0]).unwrap();
    assert!((p.plunge() - 1.8186).abs() < 5e-5, "{}", p.plunge());
    for (th, c, tilt) in [
        ([2.1, 1.9, 1.9], [0.1078, 0.0, 1.8380], 0.1172),
        ([3.0, 1.6, 1.6], [0.6870, 0.0, 1.4041], 0.9100),
    ] {
        let p = kinematics::forward(&g, &th).unwrap();
        let cd = p.centre();
        for k in 0..3 {
            assert!((cd[k] - c[k]).abs() < 5e-5, "{th:?}: c = {cd:?}");
        }
        assert!((p.tilt() - tilt).abs() < 5e-5, "{th:?}: tilt {}", p.tilt());
    }
}

/// The note's inverse-kinematics vectors [D] (r_b = 1, l = 3, knee-out), to their 9 and 6
/// printed decimals; and the literal mirror construction agrees with the closed form.
#[test]
fn inverse_kinematics_matches_the_note_and_the_literal_mirror() {
    let g = geometry(1.0, 3.0);
    for (tilt, az, th, c) in [
        (0.0, 0.0, [2.559228416; 3], [0.0, 0.0, 3.3]),
        (
            45.0,
            0.0,
            [3.098157366, 2.229070220, 2.229070220],
            [1.262855, 0.0, 3.048802],
        ),
        (
            90.0,
            60.0,
            [3.026905956, 3.026905956, 1.452363948],
            [1.166726, 2.020829, 2.333452],
        ),
    ] {
        let pose = Pose::from_angles(f64::to_radians(tilt), f64::to_radians(az), 3.3).unwrap();
        let t = kinematics::inverse(&g, &pose, None).unwrap();
        for i in 0..3 {
            assert!((t[i] - th[i]).abs() < 5e-10, "tilt {tilt}: θ = {t:?}");
            assert!(
                (pose.centre()[i] - c[i]).abs() < 5e-7,
                "tilt {tilt}: c = {}",
                pose.centre()
            );
        }
        // Literal form: d_i = b_i + 2(n·(m_i − b_i))n; centroid and plane of the d_i.
        let legs = g.legs();
        let m = g.midpoints(&t);
        let d: Vec<V3> = (0..3)
            .map(|i| legs[i].base + 2.0 * pose.n.dot(&(m[i] - legs[i].base)) * pose.n)
            .collect();
        let cd = (d[0] + d[1] + d[2]) / 3.0;
        assert!((cd - pose.centre()).norm() < 1e-12);
        let zd = (d[1] - d[0]).cross(&(d[2] - d[0])).normalize();
        assert!(
            (zd - pose.pointing()).norm() < 1e-12,
            "z_D = {zd}, p = {}",
            pose.pointing()
        );
        // No torsion: R = Rz(ψ) Ry(τ) Rz(−ψ) with ψ the azimuth.
        let r = pose.rotation();
        let (psi, tau) = (pose.azimuth(), pose.tilt());
        let rz = |a: f64| nalgebra::Rotation3::from_axis_angle(&V3::z_axis(), a).into_inner();
        let ry = nalgebra::Rotation3::from_axis_angle(&V3::y_axis(), tau).into_inner();
        assert!((r - rz(psi) * ry * rz(-psi)).norm() < 1e-12);
        assert!((r.determinant() - 1.0).abs() < 1e-12);
    }
}

/// Dexterity margin of the round trips: every measure ≥ this.
const MARGIN: f64 = 0.02;

/// FK(IK(x)) = x over 5000 seeded random poses (tilt 0-150°, any azimuth, plunge 2-5.5) of
/// the demo design, for every pose that is reachable with all measures ≥ MARGIN: pointing
/// and plunge to 1e-9.
#[test]
fn fk_of_ik_is_the_identity() {
    let g = geometry(1.0, 3.0);
    let mut rng = Rng::seed(47);
    let (mut tested, mut worst) = (0, 0.0_f64);
    for _ in 0..5000 {
        let tilt = rng.uniform() * 150.0_f64.to_radians();
        let az = rng.uniform() * std::f64::consts::TAU;
        let plunge = 2.0 + 3.5 * rng.uniform();
        let pose = Pose::from_angles(tilt, az, plunge).unwrap();
        let Ok(t) = kinematics::inverse(&g, &pose, None) else {
            continue;
        };
        if kinematics::measures(&g, &t, &pose).min() < MARGIN {
            continue;
        }
        let back = kinematics::forward(&g, &t).unwrap();
        let e = (back.pointing() - pose.pointing())
            .norm()
            .max((back.plunge() - plunge).abs());
        worst = worst.max(e);
        tested += 1;
    }
    assert!(tested > 2500, "only {tested} poses tested");
    assert!(worst < 1e-9, "worst FK(IK) error {worst:e}");
}

/// IK(FK(θ)) = θ over 5000 seeded random actuator triples in (π/2, π + 0.3): where forward
/// kinematics gives a distal pose, the knee-out branch holds (n·t_i < 0) and every measure
/// ≥ MARGIN, inverse kinematics returns θ to 1e-9 rad.
#[test]
fn ik_of_fk_is_the_identity() {
    let g = geometry(1.0, 3.0);
    let mut rng = Rng::seed(11);
    let (mut tested, mut worst) = (0, 0.0_f64);
    for _ in 0..5000 {
        let th = [0, 1, 2].map(|_| {
            std::f64::consts::FRAC_PI_2 + (std::f64::consts::FRAC_PI_2 + 0.3) * rng.uniform()
        });
        let Ok(pose) = kinematics::forward(&g, &th) else {
            continue;
        };
        let t = g.tangents(&th);
        if (0..3).any(|i| pose.n.dot(&t[i]) >= 0.0)
            || kinematics::measures(&g, &th, &pose).min() < MARGIN
        {
            continue;
        }
        let back = kinematics::inverse(&g, &pose, None).unwrap();
        for i in 0..3 {
            worst = worst.max(kinematics::wrap_pi(back[i] - th[i]).abs());
        }
        tested += 1;
    }
    assert!(tested > 1000, "only {tested} triples tested");
    assert!(worst < 1e-9, "worst IK(FK) error {worst:e}");
}

/// The continuity branch follows a path through the knee-out roots and agrees with the
/// default branch where both apply.
#[test]
fn branch_by_continuity_follows_the_path() {
    let g = geometry(1.0, 3.0);
    let mut prev: Option<[f64; 3]> = None;
    for k in 0..=360 {
        let pose = Pose::from_angles(90.0_f64.to_radians(), (k as f64).to_radians(), 3.3).unwrap();
        let t = kinematics::inverse(&g, &pose, prev.as_ref()).unwrap();
        let plus = kinematics::inverse(&g, &pose, None).unwrap();
        for i in 0..3 {
            assert!((t[i] - plus[i]).abs() < 1e-12);
            if let Some(p) = prev {
                assert!((t[i] - p[i]).abs() < 0.05, "jump at az {k}");
            }
        }
        prev = Some(t);
    }
}

/// The Jacobian (actuator rates from ω and Ṗ) against central differences of the forward
/// kinematics, over 200 random poses: ω = 2 n × ṅ and Ṗ from finite differences of FK along
/// each actuator, then the analytic map must return that actuator's unit rate. Error
/// O(h²) with h = 1e-5: bound 1e-6.
#[test]
fn jacobian_matches_finite_differences() {
    let g = geometry(1.0, 3.0);
    let mut rng = Rng::seed(3);
    let h = 1e-5;
    let mut tested = 0;
    let mut worst = 0.0_f64;
    while tested < 200 {
        let tilt = rng.uniform() * 100.0_f64.to_radians();
        let az = rng.uniform() * std::f64::consts::TAU;
        let pose = Pose::from_angles(tilt, az, 2.5 + 2.0 * rng.uniform()).unwrap();
        let Ok(th) = kinematics::inverse(&g, &pose, None) else {
            continue;
        };
        if kinematics::measures(&g, &th, &pose).min() < 0.05 {
            continue;
        }
        for j in 0..3 {
            let mut a = th;
            let mut b = th;
            a[j] += h;
            b[j] -= h;
            let (pa, pb) = (
                kinematics::forward(&g, &a).unwrap(),
                kinematics::forward(&g, &b).unwrap(),
            );
            let ndot = (pa.n - pb.n) / (2.0 * h);
            let omega = 2.0 * pose.n.cross(&ndot);
            let pdot = (pa.plunge() - pb.plunge()) / (2.0 * h);
            let rates = kinematics::actuator_rates(&g, &th, &pose, &omega, pdot);
            for (i, r) in rates.iter().enumerate() {
                let want = if i == j { 1.0 } else { 0.0 };
                worst = worst.max((r - want).abs());
            }
            // The same through the pointing rate: ṗ = ω × p, then ω back from ṗ (Ṗ = 0 part).
            let pd = omega.cross(&pose.pointing());
            let w2 = kinematics::omega_from_pointing_rate(&pose, &pd);
            assert!((w2 - omega).norm() < 1e-9 * omega.norm().max(1.0));
        }
        // The task-space inverse Jacobian is the same map.
        let ji = kinematics::inverse_jacobian(&g, &th, &pose);
        let (e1, e2) = kinematics::tangent_basis(&pose.n);
        let om = e1 * 0.3 - e2 * 0.7;
        let r = kinematics::actuator_rates(&g, &th, &pose, &om, 0.2);
        let x = ji * nalgebra::Vector3::new(0.3, -0.7, 0.2 / g.char_length);
        for i in 0..3 {
            assert!((x[i] - r[i]).abs() < 1e-12);
        }
        tested += 1;
    }
    assert!(worst < 1e-6, "worst Jacobian error {worst:e}");
}

/// Statics: the full-chain (5R) torques equal the reduced R-S-R map, virtual work holds
/// (Σ τ_i θ̇_i + M·ω + F·ċ = 0 for finite-difference motions), the plate is in equilibrium,
/// each distal bearing passes no moment about its axis, and a moment about the midplane
/// normal costs the actuators nothing. 200 random poses and wrenches.
#[test]
fn statics_by_virtual_work() {
    let g = geometry(1.75, 5.25);
    let mut rng = Rng::seed(5);
    let h = 1e-6;
    let mut tested = 0;
    while tested < 200 {
        let tilt = rng.uniform() * 100.0_f64.to_radians();
        let az = rng.uniform() * std::f64::consts::TAU;
        let pose = Pose::from_angles(tilt, az, 6.0 + 2.0 * rng.uniform()).unwrap();
        let Ok(th) = kinematics::inverse(&g, &pose, None) else {
            continue;
        };
        if kinematics::measures(&g, &th, &pose).min() < 0.05 {
            continue;
        }
        let m = V3::new(rng.normal(), rng.normal(), rng.normal()) * 1000.0;
        let f = V3::new(rng.normal(), rng.normal(), rng.normal()) * 100.0;
        let s = loads::full_chain(&g, &th, &pose, &m, &f).unwrap();
        let red = loads::reduced_torques(&g, &th, &pose, &m, &f).unwrap();
        let scale = s.torque.iter().fold(1.0_f64, |a, x| a.max(x.abs()));
        for i in 0..3 {
            assert!(
                (s.torque[i] - red[i]).abs() < 1e-9 * scale,
                "{:?} vs {:?}",
                s.torque,
                red
            );
        }
        // Plate equilibrium about the centre.
        let c = pose.centre();
        let mid = g.midpoints(&th);
        let sum_f = s.force.iter().sum::<V3>() + f;
        let sum_m = (0..3).map(|i| (mid[i] - c).cross(&s.force[i])).sum::<V3>() + m;
        assert!(sum_f.norm() < 1e-9 * (f.norm() + m.norm()));
        assert!(sum_m.norm() < 1e-9 * (f.norm() + m.norm()) * g.link_length);
        let dl = kinematics::distal_legs(&g, &th, &pose);
        for (i, d) in dl.iter().enumerate() {
            assert!(d.axis.dot(&s.distal_moment[i]).abs() < 1e-9 * scale);
            assert!(g.legs()[i].axis.dot(&s.base_moment[i]).abs() < 1e-9 * scale);
        }
        // Virtual work along each actuator's finite-difference motion (central, O(h²)).
        for j in 0..3 {
            let mut a = th;
            let mut b = th;
            a[j] += h;
            b[j] -= h;
            let (pa, pb) = (
                kinematics::forward(&g, &a).unwrap(),
                kinematics::forward(&g, &b).unwrap(),
            );
            let ndot = (pa.n - pb.n) / (2.0 * h);
            let omega = 2.0 * pose.n.cross(&ndot);
            let cdot = (pa.centre() - pb.centre()) / (2.0 * h);
            let power = s.torque[j] + m.dot(&omega) + f.dot(&cdot);
            assert!(
                power.abs() < 1e-5 * scale,
                "virtual work residual {power:e} (scale {scale})"
            );
        }
        // A moment about n costs nothing.
        let sn = loads::full_chain(&g, &th, &pose, &(pose.n * 1000.0), &V3::zeros()).unwrap();
        for i in 0..3 {
            assert!(sn.torque[i].abs() < 1e-9 * 1000.0 * g.link_length);
        }
        tested += 1;
    }
}

/// Singularity measures go to zero where they should: the leg measure at the edge of a
/// leg's reach (|C/ρ| → 1), the midplane construction for coincident midpoints.
#[test]
fn singularity_measures_vanish_at_the_singularities() {
    let g = geometry(1.0, 3.0);
    // At tilt 0 the legs reach up to P = 2l = 6 (θ = π/2: link vertical, n·t = 0).
    let pose = Pose::from_angles(0.0, 0.0, 6.0 - 1e-10).unwrap();
    let th = kinematics::inverse(&g, &pose, None).unwrap();
    let m = kinematics::measures(&g, &th, &pose);
    // All three legs singular at once scale every row of the inverse Jacobian alike, so the
    // condition number does not see it: the leg measure does.
    assert!(m.leg < 1e-5, "{m:?}");
    // One leg at the edge of its reach (bisection on the tilt at azimuth 0): the leg
    // measure and the dexterity both vanish.
    let ok = |t: f64| {
        let p = Pose::from_angles(t, 0.0, 3.3).unwrap();
        kinematics::inverse(&g, &p, None).ok().map(|th| (p, th))
    };
    let (mut lo, mut hi) = (0.0, 179.0_f64.to_radians());
    assert!(ok(lo).is_some() && ok(hi).is_none());
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if ok(mid).is_some() {
            lo = mid
        } else {
            hi = mid
        }
    }
    let (p, th) = ok(lo).unwrap();
    let m = kinematics::measures(&g, &th, &p);
    assert!(
        m.leg < 1e-6 && m.dexterity < 1e-5,
        "edge at {}°: {m:?}",
        lo.to_degrees()
    );
    // Coincident midpoints (two legs at one azimuth, same angle): no midplane.
    let g3 = Geometry {
        azimuths: [0.0, std::f64::consts::PI, 0.0],
        ..g.clone()
    };
    assert_eq!(
        kinematics::forward(&g3, &[2.0, 2.0, 2.0]),
        Err(kinematics::FkFailure::DegenerateMidplane)
    );
}
