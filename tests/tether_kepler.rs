//! Closed forms: the Kepler set-up against section B Table 3 and section C Table 2 (to their
//! printed digits), the section 5.0 steady rotation, the SBP operators, the longitudinal
//! period formula's limits.

#![allow(clippy::needless_range_loop)] // dense matrix checks read clearer with indices

mod tether_common;

use mxer::tether::{
    circular_speed_and_period, longitudinal_period, payload_radius_for_rate,
    steady_rotation_profile, KeplerOrbit, Stencil, MU_EARTH_REPORT, MU_EARTH_TABLES,
};

/// |x - printed| within half a unit of the printed last digit.
fn printed(x: f64, printed: f64, last_digit: f64) {
    assert!(
        (x - printed).abs() <= 0.5 * last_digit,
        "{x} vs printed {printed} (+-{})",
        0.5 * last_digit
    );
}

#[test]
fn table3_and_section_c_table2_orbit_entries() {
    // Both tables share the facility orbit: perigee 6,785,136 m, apogee 14,823,136 m.
    let k = KeplerOrbit::from_perigee_apogee(6_785_136.0, 14_823_136.0, MU_EARTH_TABLES).unwrap();
    printed(k.semi_major_axis_m, 10_804_136.00, 0.01);
    printed(k.eccentricity, 0.371987172, 1e-9);
    printed(k.period_s, 11_176.25, 0.01);
    printed(k.perigee_speed_m_s, 8977.690593, 1e-6);
    printed(k.apogee_speed_m_s, 4109.444293, 1e-6);
    // Section C Table 2, payload orbit at 6,694,275.739 m (circular).
    let (v, p) = circular_speed_and_period(6_694_275.739, MU_EARTH_TABLES);
    printed(v, 7716.44186, 1e-5);
    printed(p, 5450.876936, 1e-6);
    // The printed omega (-0.013881192 rad/s) and the payload radius are linked by the
    // rigid-tip rendezvous condition sqrt(mu/r) = v_p - |w| (r_p - r). Half a unit in the
    // last printed digit of omega (5e-10 rad/s) moves r by 90,860 m * 5e-10 / 0.01446 = 3.1 mm.
    let r = payload_radius_for_rate(
        k.perigee_radius_m,
        k.perigee_speed_m_s,
        0.013881192,
        MU_EARTH_TABLES,
    );
    assert!(
        (r - 6_694_275.739).abs() < 3.2e-3 + 0.5e-3,
        "payload radius {r}"
    );
}

#[test]
fn printed_mu_does_not_reproduce_the_speeds() {
    // Documented finding: with the printed 3.986e14 the perigee speed misses the printed
    // 8977.690593 by ~5e-3 m/s (mu ratio 1.1e-6 -> speed ratio 5.5e-7).
    let k = KeplerOrbit::from_perigee_apogee(6_785_136.0, 14_823_136.0, MU_EARTH_REPORT).unwrap();
    let miss = (k.perigee_speed_m_s - 8977.690593).abs();
    assert!(miss > 4e-3 && miss < 6e-3, "{miss}");
    printed(k.period_s, 11_176.25, 0.01); // the period cannot tell them apart
}

#[test]
fn case6_orbit() {
    // Section 2.3: rp = 6723 km, ra = 16373 km, e = .4178
    let k = KeplerOrbit::from_perigee_apogee(6_723e3, 16_373e3, MU_EARTH_REPORT).unwrap();
    printed(k.eccentricity, 0.4178, 1e-4);
    // vis-viva at perigee: v^2 = mu (2/r - 1/a)
    let v2 = MU_EARTH_REPORT * (2.0 / 6_723e3 - 1.0 / k.semi_major_axis_m);
    assert!((k.perigee_speed_m_s.powi(2) - v2).abs() / v2 < 1e-14);
    // Kepler propagation: back at perigee after one period, energy and h constant
    let (r, v) = k.state_at(k.period_s);
    assert!((r[0] - 6_723e3).abs() < 1e-3 && r[1].abs() < 1e-2, "{r:?}");
    let (r2, v2) = k.state_at(0.37 * k.period_s);
    let e = |r: [f64; 3], v: [f64; 3]| {
        0.5 * (v[0] * v[0] + v[1] * v[1]) - MU_EARTH_REPORT / (r[0].hypot(r[1]))
    };
    assert!((e(r, v) - e(r2, v2)).abs() / e(r, v).abs() < 1e-12);
    let h = |r: [f64; 3], v: [f64; 3]| r[0] * v[1] - r[1] * v[0];
    assert!((h(r, v) - h(r2, v2)).abs() / h(r, v) < 1e-12);
}

#[test]
fn steady_rotation_satisfies_its_ode_and_end_conditions() {
    // Case 5c tether: EA x'' + rho A w^2 x = 0, EA x'(0) + m0 w^2 x(0) = EA,
    // EA x'(L) - m1 w^2 x(L) = EA, and the CM (continuous) at x = 0.
    let (l, rho_a, ea, m0, m1, w) = (10_000.0, 0.0048, 8.8e5, 1000.0, 500.0, 0.01);
    let p = steady_rotation_profile(l, rho_a, ea, m0, m1, w).unwrap();
    let tol = 1e-10;
    assert!((ea * p.stretch(0.0) + m0 * w * w * p.x(0.0) - ea).abs() / ea < tol);
    assert!((ea * p.stretch(l) - m1 * w * w * p.x(l) - ea).abs() / ea < tol);
    let n = 20_000;
    let ds = l / n as f64;
    let mut mom = m0 * p.x(0.0) + m1 * p.x(l);
    for k in 0..n {
        mom += rho_a * ds * p.x((k as f64 + 0.5) * ds);
    }
    assert!(mom.abs() / ((m0 + m1) * l) < 1e-9, "CM offset {mom}");
    // Tension balances the centripetal load: for a massless tether, T = m0 w^2 d0, d0 the
    // ballast distance from the CM, d0 = m1 L eta / (m0 + m1).
    let pm = steady_rotation_profile(l, 1e-12, ea, m0, m1, w).unwrap();
    let eta = pm.stretch(0.0);
    let d0 = -pm.x(0.0);
    assert!((ea * (eta - 1.0) - m0 * w * w * d0).abs() < 1e-6 * ea * (eta - 1.0));
    assert!((d0 - m1 * l * eta / (m0 + m1)).abs() < 1e-6 * d0);
}

#[test]
fn sbp_operators_have_the_summation_by_parts_property_and_their_orders() {
    for (st, n) in [(Stencil::Three, 12usize), (Stencil::Five, 16)] {
        // dense D (times ds) and H (over ds)
        let mut d = vec![vec![0.0; n]; n];
        for (i, row) in d.iter_mut().enumerate() {
            let (c0, c) = st.row(i, n);
            for (k, v) in c.iter().enumerate() {
                row[c0 + k] = *v;
            }
        }
        // H D + (H D)^T = diag(-1, 0, ..., 0, 1)
        for i in 0..n {
            for j in 0..n {
                let q = st.weight(i, n) * d[i][j] + st.weight(j, n) * d[j][i];
                let want = if i == j && i == 0 {
                    -1.0
                } else if i == j && i == n - 1 {
                    1.0
                } else {
                    0.0
                };
                assert!((q - want).abs() < 1e-13, "{st:?} ({i},{j}) = {q}");
            }
        }
        // exactness on polynomials: interior up to the interior order, boundary rows up
        // to order/2 (SBP(2,1), SBP(4,2))
        let order = st.order() as i32;
        for deg in 0..=order {
            for i in 0..n {
                let interior = i >= 4 && i + 4 < n;
                if !interior && deg > order / 2 {
                    continue;
                }
                let x = |k: usize| k as f64 - i as f64;
                let got: f64 = (0..n).map(|k| d[i][k] * x(k).powi(deg)).sum();
                let want = if deg == 1 { 1.0 } else { 0.0 };
                assert!(
                    (got - want).abs() < 1e-10,
                    "{st:?} row {i} deg {deg}: {got}"
                );
            }
        }
    }
}

#[test]
fn longitudinal_period_limits() {
    // free-free bar: T = 2 L / c
    let (rho_a, ea, l): (f64, f64, f64) = (0.0048, 8.8e5, 10_000.0);
    let c = (ea / rho_a).sqrt();
    let t = longitudinal_period(rho_a, ea, l, 0.0, 0.0);
    assert!((t - 2.0 * l / c).abs() / t < 1e-9);
    // light tether, heavy ends -> two-mass spring 2 pi sqrt(L m0 m1 / (EA (m0 + m1)))
    let t = longitudinal_period(1e-9, ea, l, 1000.0, 500.0);
    let two = 2.0 * std::f64::consts::PI * (l / ea * 1000.0 * 500.0 / 1500.0).sqrt();
    assert!((t - two).abs() / two < 1e-6);
    // symmetric heavy ends: beta tan beta = rho A (L/2)/m, T = 2 pi (L/2) / (beta c)
    let t = longitudinal_period(rho_a, ea, l, 1000.0, 1000.0);
    let g = rho_a * 0.5 * l / 1000.0;
    let (mut a, mut b) = (1e-6, 1.5);
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if m * f64::tan(m) < g {
            a = m
        } else {
            b = m
        }
    }
    let want = 2.0 * std::f64::consts::PI * 0.5 * l / (0.5 * (a + b) * c);
    assert!((t - want).abs() / want < 1e-9, "{t} vs {want}");
}

/// The orbit helper shared with the capture workbench: Table 3's derived entries through
/// `rendezvous`, to their printed digits with the tables' mu, and the rigid rendezvous
/// computed independently here (rod CM by moments, tip speed by v_p - w d).
#[test]
fn rendezvous_reproduces_table3_and_the_rigid_tip() {
    use mxer::tether::{rendezvous, RigidTetherSpec, PRINTED_TABLE};
    let p = PRINTED_TABLE;
    let rho_a = 970.0 * 1.9635e-5;
    for (ballast, tip) in [(10_000.0, 500.0), (11_000.0, 250.0)] {
        let spec = RigidTetherSpec {
            length_m: 90_000.0,
            mass_per_length_kg_m: rho_a,
            ballast_mass_kg: ballast,
            tip_mass_kg: tip,
            spin_rate_rad_s: -p.omega_rad_s,
        };
        let r = rendezvous(
            p.perigee_radius_m,
            p.apogee_radius_m,
            MU_EARTH_TABLES,
            &spec,
        )
        .unwrap();
        printed(r.orbit.period_s, p.period_s, 0.01);
        printed(r.orbit.semi_major_axis_m, p.semi_major_axis_m, 0.01);
        printed(r.orbit.eccentricity, p.eccentricity, 1e-9);
        printed(r.orbit.perigee_speed_m_s, p.perigee_speed_m_s, 1e-6);
        printed(r.orbit.apogee_speed_m_s, p.apogee_speed_m_s, 1e-6);
        // omega's last printed digit moves the payload radius by 3.1 mm (see above)
        assert!((r.payload_radius_for_rate_m - p.payload_radius_m).abs() < 3.7e-3);
        printed(r.payload_speed_m_s, p.payload_speed_m_s, 2e-5);
        printed(r.payload_period_s, p.payload_period_s, 2e-5);
        // rigid rod: CM by moments about the ballast
        let mt = ballast + tip + rho_a * 90_000.0;
        let xc = (tip * 90_000.0 + rho_a * 90_000.0 * 45_000.0) / mt;
        assert!((r.cm_below_ballast_m - xc).abs() < 1e-9 * xc);
        let d = 90_000.0 - xc;
        assert!((r.cm_to_tip_m - d).abs() < 1e-9 * d);
        let vt = p.perigee_speed_m_s - (-p.omega_rad_s) * d;
        assert!((r.tip_speed_m_s - vt).abs() < 1e-6);
        // the rate for an exact rigid rendezvous makes the mismatch vanish
        let vc = (MU_EARTH_TABLES / (p.perigee_radius_m - d)).sqrt();
        assert!((r.orbit.perigee_speed_m_s - r.rate_for_rendezvous_rad_s * d - vc).abs() < 1e-9);
        // the finding: the tables' omega implies a tip 90,860 m below the CM, beyond the
        // 90 km tether, so the rigid tip cannot be on the payload orbit with these masses
        assert!(
            (r.implied_cm_to_tip_m - 90_860.26).abs() < 0.01,
            "{}",
            r.implied_cm_to_tip_m
        );
        assert!(r.tip_radius_m - r.payload_radius_for_rate_m > 8_000.0);
    }
    // bad input names the field
    let bad = RigidTetherSpec {
        length_m: 90_000.0,
        mass_per_length_kg_m: rho_a,
        ballast_mass_kg: 1e4,
        tip_mass_kg: 500.0,
        spin_rate_rad_s: 0.0,
    };
    let e = rendezvous(p.perigee_radius_m, p.apogee_radius_m, MU_EARTH_TABLES, &bad).unwrap_err();
    assert!(e.to_string().contains("spin_rate_rad_s"), "{e}");
}

/// The RMA scenario's orbit set-up: the elastic tip starts below the rigid one by the
/// steady-rotation stretch below the CM, which the closed form of section 5.0 predicts.
#[test]
fn rma_orbit_setup_elastic_tip_is_stretched_by_the_steady_profile() {
    let s = tether_common::load("rma.ron");
    let g = mxer::tether::orbit_setup(&s)
        .expect("in orbit")
        .expect("set-up");
    let t = &s.tether;
    let prof = steady_rotation_profile(
        t.length_m,
        t.mass_per_length_kg_m,
        t.youngs_modulus_pa * t.area_m2,
        10_000.0,
        500.0,
        s.initial.rotation_rate_rad_s,
    )
    .unwrap();
    // continuous profile: CM at x = 0, the tip at x(L) (s = L is down: x grows downward)
    let d = prof.x(t.length_m).abs();
    // the discrete CM (trapezoid node masses on 100 nodes) differs by O(ds^2 x''): < 1 m
    assert!(
        (g.elastic_cm_to_tip_m - d).abs() < 1.0,
        "{} vs {d}",
        g.elastic_cm_to_tip_m
    );
    assert!((g.elastic_stretch_below_cm_m - (d - g.mu_printed.cm_to_tip_m)).abs() < 1.0);
    // the report's rendezvous claims are checked and fail, by kilometres
    assert_eq!(g.claims.len(), 3);
    assert!(g.claims.iter().all(|c| !c.passed));
    assert!(g.claims[1].measured > 10_000.0);
}
