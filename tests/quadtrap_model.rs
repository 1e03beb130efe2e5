//! The quad-trap mechanism model against closed forms: energy balance without contact or
//! damping, closure time against the pendulum (small angle and a large release angle), the
//! accelerometer's specific force, and convergence of peak g and impact times in tolerance.

mod quadtrap_common;

use std::ops::ControlFlow;

use mxer::integrate::{integrate, IntegratorConfig, Method};
use mxer::monitor::NoMonitor;
use mxer::quadtrap::closure::{pendulum_time_to, simulate_params, symmetric_mode_closure};
use mxer::quadtrap::contact::ContactLaw;
use mxer::quadtrap::model::{initial_state, Mode, Model, Params, N_STATE};
use mxer::quadtrap::shot::{ideal_release, run_shot, ShotDraw, ShotOptions};
use mxer::quadtrap::{QuadTrapScenario, ShotErrors};
use nalgebra::{UnitQuaternion, Vector3};

fn qt1() -> QuadTrapScenario {
    quadtrap_common::load("quadtrap_qt1.ron")
}

/// No dissipation anywhere: wires, bearings, stops without damping or friction.
fn conservative(mut s: QuadTrapScenario) -> QuadTrapScenario {
    s.trap.wire_damping_n_s_m = 0.0;
    s.trap.slide_damping_n_s_m = 0.0;
    s.trap.slide_friction_n = 0.0;
    for law in [
        &mut s.contact.stop,
        &mut s.contact.interlock,
        &mut s.contact.payload,
    ] {
        if let ContactLaw::AdamsImpact {
            max_damping_n_s_m, ..
        } = law
        {
            *max_damping_n_s_m = 0.0;
        }
    }
    s.contact.friction.static_coefficient = 0.0;
    s.contact.friction.dynamic_coefficient = 0.0;
    s.payload.drag_area_m2 = 0.0;
    s
}

/// Energy drift of the released, empty trap over `t_end` s at tolerance `tol`.
fn energy_drift(s: &QuadTrapScenario, tol: f64, t_end: f64) -> (f64, f64) {
    let p = Params::from_scenario(s);
    let mut y = initial_state(
        &p,
        Vector3::new(0.3, -0.2, -3.0),
        UnitQuaternion::from_euler_angles(0.05, -0.03, 0.0),
        Vector3::new(0.1, 0.0, 1.0),
        Vector3::new(0.2, -0.1, 0.3),
    );
    let mut m = Model::new(p);
    m.mode = Mode {
        trap_active: true,
        locked: false,
        payload_active: true,
        contact: false,
        latch: [false; 2],
    };
    let probe = m.clone();
    let e0 = probe.probe(&y).0.energy;
    let mut worst = 0.0f64;
    let mut cfg = IntegratorConfig::new(Method::Rkf45, 1e-4).with_tolerances(tol, tol);
    cfg.dt_max_s = 0.002;
    integrate(&mut m, &cfg, 0.0, &mut y, t_end, &mut |_, yy| {
        let mut a = [0.0; N_STATE];
        a.copy_from_slice(yy);
        worst = worst.max((probe.probe(&a).0.energy - e0).abs());
        ControlFlow::Continue(())
    })
    .expect("integrates");
    (worst, e0.abs())
}

#[test]
fn energy_is_conserved_without_contact_or_damping() {
    // Trap closing on springs and gravity, slamming into its (undamped, elastic) interlock,
    // bars sliding to their fittings, wires stretching; the payload in free flight with spin.
    // Every force is conservative, so the mechanical energy is constant and its drift is the
    // integrator's: it must fall with the tolerance (RKF45's global error is O(tol)).
    let s = conservative(qt1());
    let (d1, scale) = energy_drift(&s, 1e-8, 0.6);
    let (d2, _) = energy_drift(&s, 1e-10, 0.6);
    // The kinetic energy exchanged is ~10 J (springs, 0.22 m drop of 5.4 kg).
    assert!(
        d2 < 1e-5 * scale.max(10.0),
        "drift {d2} J at tol 1e-10 (energy scale {scale} J)"
    );
    assert!(
        d2 < d1 || d1 < 1e-9 * scale.max(10.0),
        "no convergence: {d1} -> {d2}"
    );
}

/// A trap that is a simple pendulum to good accuracy: light bars, no springs, no bearings,
/// stiff wires, wires of length `l`.
fn pendulum_trap(l: f64) -> Params {
    let mut s = qt1();
    s.trap.wire_length_m = l;
    s.trap.spring_rate_n_m = 0.0;
    s.trap.slide_damping_n_s_m = 0.0;
    s.trap.slide_friction_n = 0.0;
    s.trap.bar_mass_kg = 0.005;
    s.trap.wire_stiffness_n_m = 2e7;
    s.trap.wire_damping_n_s_m = 0.0;
    Params::from_scenario(&s)
}

fn closure_against_pendulum(l: f64) -> (f64, f64, f64, f64) {
    let p = pendulum_trap(l);
    let th0 = (p.a_open * std::f64::consts::SQRT_2 / p.wire_len).asin();
    let th1 = (p.a_min * std::f64::consts::SQRT_2 / p.wire_len).asin();
    let sim = simulate_params(&p, 1e-10, 1e-10)
        .expect("closes")
        .t_closed_s;
    let (sym, _) = symmetric_mode_closure(p.m_block, p.m_bar, p.wire_len, p.g, &|_| 0.0, th0, th1);
    let exact = pendulum_time_to(p.wire_len, p.g, th0, th1);
    (sim, sym, exact, th0.to_degrees())
}

#[test]
fn closure_time_matches_the_pendulum_at_small_and_large_release_angles() {
    for (l, expect_angle) in [(30.0, 1.2), (0.7, 65.3)] {
        let (sim, sym, exact, th0) = closure_against_pendulum(l);
        assert!((th0 - expect_angle).abs() < 0.1, "release angle {th0}");
        // Full 3-D model against the symmetric mode of the same mechanism: they differ only by
        // the wires' static stretch (m g / k / l ~ 1e-6) and the root finding: 2e-5.
        assert!(
            (sim - sym).abs() < 2e-5 * sym,
            "l = {l}: model {sim} vs symmetric mode {sym}"
        );
        // The symmetric mode against the exact simple pendulum (elliptic integrals): the bars'
        // inertia (5 g on 0.9 kg blocks, at most half of it missing horizontally) changes the
        // period by at most m_b / (4 m_c) ~ 1.4e-3.
        let bound = 0.005 / (4.0 * 0.9);
        assert!(
            (sym - exact).abs() < bound * exact,
            "l = {l}: {sym} vs {exact}"
        );
    }
    // The large-angle correction is real: at 65° the exact closure to the interlock is well
    // above the small-angle estimate acos(θ1/θ0)/ω.
    let p = pendulum_trap(0.7);
    let th0 = (p.a_open * std::f64::consts::SQRT_2 / p.wire_len).asin();
    let th1 = (p.a_min * std::f64::consts::SQRT_2 / p.wire_len).asin();
    let small = (th1 / th0).acos() / (p.g / p.wire_len).sqrt();
    let exact = pendulum_time_to(p.wire_len, p.g, th0, th1);
    assert!(exact > 1.05 * small, "{exact} vs {small}");
}

#[test]
fn accelerometers_read_specific_force() {
    let s = qt1();
    let p = Params::from_scenario(&s);
    let mut s0 = s.clone();
    s0.payload.drag_area_m2 = 0.0;
    let pq = Params::from_scenario(&s0);
    let y = initial_state(
        &pq,
        Vector3::new(0.0, 0.0, -3.0),
        UnitQuaternion::identity(),
        Vector3::new(0.0, 0.0, 5.0),
        Vector3::zeros(),
    );
    let mut m = Model::new(pq);
    m.mode = Mode {
        trap_active: true,
        locked: true,
        payload_active: true,
        contact: false,
        latch: [false; 2],
    };
    let (pb, _) = m.probe(&y);
    // Hanging at rest in static equilibrium: +1 g up, nothing sideways.
    assert!((pb.node1.z - p.g).abs() < 1e-6 * p.g, "{}", pb.node1.z);
    assert!(pb.node1.x.abs() < 1e-6 && pb.node3.y.abs() < 1e-6);
    // The payload in free flight (no drag): 0 g, although it decelerates at g.
    assert!(pb.payload.norm() < 1e-12, "{}", pb.payload);
}

fn shot_at(s: &QuadTrapScenario, e: &ShotErrors, scale: f64) -> mxer::quadtrap::ShotResult {
    let d = ShotDraw::from_errors(s, e);
    let o = ShotOptions {
        tolerance_scale: scale,
        noiseless: true,
        t_end_s: Some(3.0),
        ideal_release_s: Some(ideal_release(s).expect("the empty trap closes").0),
        ..Default::default()
    };
    run_shot(s, &d, &o, &NoMonitor, &mut |_| {})
}

#[test]
fn peak_g_and_impact_times_hold_when_the_tolerance_halves() {
    let s = quadtrap_common::load("quadtrap_case1.ron");
    let e = ShotErrors {
        offset_x_m: Some(-0.05),
        offset_y_m: Some(-0.16),
        ..Default::default()
    };
    let r: Vec<_> = [1.0, 0.5, 0.25]
        .iter()
        .map(|&k| shot_at(&s, &e, k))
        .collect();
    for x in &r {
        assert!(x.failure.is_none(), "{:?}", x.failure);
        assert_eq!(x.outcome, r[0].outcome);
    }
    let t1: Vec<f64> = r.iter().map(|x| x.impacts[0].t_s).collect();
    let t2: Vec<f64> = r.iter().map(|x| x.impacts[1].t_s).collect();
    let tc: Vec<f64> = r.iter().map(|x| x.truth.t_closed_s.unwrap()).collect();
    let pk: Vec<f64> = r.iter().map(|x| x.peaks.impacts.node_true_g).collect();
    let pc: Vec<f64> = r.iter().map(|x| x.peaks.closure.node_true_g).collect();
    println!(
        "first {t1:?}\nsecond {t2:?}\nclosure {tc:?}\nimpact peak {pk:?}\nclosure peak {pc:?}"
    );
    // Event times: the state error is O(tol) (1e-7 relative on ~1 m, ~1 m/s), so the times
    // must agree to far better than a DAQ sample (2 ms): 1e-5 s. Below ~1e-6 s the differences
    // no longer shrink with the tolerance (they are set by the sensitivity of the wires'
    // slack-and-snap after release, amplified through the closing), so the convergence
    // requirement is: the difference shrinks, or it is already below 1e-6 s.
    for (name, v) in [
        ("first impact", &t1),
        ("second impact", &t2),
        ("closure", &tc),
    ] {
        let (d1, d2) = ((v[0] - v[1]).abs(), (v[1] - v[2]).abs());
        assert!(d1 < 1e-5 && d2 < 1e-5, "{name}: {v:?}");
        assert!(
            d2 <= d1 || d1.max(d2) < 1e-6,
            "{name} does not converge: {v:?}"
        );
    }
    // Peaks: to 1 % (the parabola refinement is O(h³) at steps the tolerance sets).
    for (name, v) in [("impact peak", &pk), ("closure peak", &pc)] {
        let (d1, d2) = ((v[0] - v[1]).abs(), (v[1] - v[2]).abs());
        assert!(d1 < 0.01 * v[2] && d2 < 0.01 * v[2], "{name}: {v:?}");
    }
    assert_eq!(
        r[0].impacts[0].trap_part, "bar 3",
        "case 1 hits bar 3 first"
    );
}
