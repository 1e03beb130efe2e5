//! Model-level properties: fast and general RHS agree, the bead-spring conserves energy,
//! damping dissipates at the Kelvin-Voigt rate, slack clamps tension, bending gives the
//! pinned-pinned beam-string frequency, CFL warning and typed blow-up errors, cancel,
//! decimation, design nodes.

mod tether_common;

use std::sync::atomic::{AtomicUsize, Ordering};

use mxer::integrate::{IntegratorConfig, Method, OdeSystem};
use mxer::monitor::{Monitor, NoMonitor};
use mxer::tether::*;

fn params(s: &TetherScenario) -> TetherParams {
    TetherParams::from_scenario(s)
}

fn collect(s: &TetherScenario) -> (RunSummary, Vec<Sample>) {
    let mut v = Vec::new();
    let r = run(s, &NoMonitor, &mut |x| v.push(x.clone())).expect("run");
    (r, v)
}

#[test]
fn fused_rhs_equals_general_rhs() {
    for f in ["rma.ron", "case5a.ron", "case1_string.ron"] {
        let s = tether_common::load(f);
        let p = params(&s);
        let mu = match s.environment {
            Environment::PointEarth { mu_m3_s2 } => mu_m3_s2,
            _ => 0.0,
        };
        let mut m = Continuum::new(&p, Stencil::Three, PointGravity { mu });
        let lay = initial_state(&s, m.node_masses()).unwrap();
        let mut y = m.state_from(&lay);
        // perturb so every term is exercised
        for (k, v) in y.iter_mut().enumerate() {
            *v += 1e-3 * ((k * 7919 % 113) as f64 / 113.0 - 0.5) * v.abs().max(1e-3);
        }
        let mut a = vec![0.0; y.len()];
        let mut b = vec![0.0; y.len()];
        m.rhs(0.0, &y, &mut a);
        m.rhs_general(0.0, &y, &mut b);
        for k in 0..a.len() {
            let scale = a[k].abs().max(b[k].abs()).max(1e-300);
            assert!(
                (a[k] - b[k]).abs() <= 1e-12 * scale + 1e-12,
                "{f} entry {k}: {} vs {}",
                a[k],
                b[k]
            );
        }
        // half-bandwidth reported is consistent with the stencil (3-point: reach 1)
        assert_eq!(m.bandwidth(), Some((17, 17)));
    }
}

#[test]
fn bead_spring_conserves_energy_and_momenta_and_carries_design_nodes() {
    let mut s = tether_common::load("case5c.ron");
    s.model.formulation = TetherModel::BeadSpring;
    s.design_nodes.push(DesignNode {
        node: 11,
        mass_kg: 200.0,
    });
    s.duration_s = 300.0;
    let p = params(&s);
    let m = BeadSpring::new(&p, NoForce);
    let total: f64 = m.node_masses().iter().sum();
    assert!((total - (0.0048 * 10_000.0 + 1000.0 + 500.0 + 200.0)).abs() < 1e-9);
    let (sum, samples) = collect(&s);
    // RK4 on the Hamiltonian chain: energy error ~ N y^6/144 with y = W dt (~1e-9 here)
    assert!(sum.energy_drift_rel < 1e-8, "{}", sum.energy_drift_rel);
    assert!(sum.angular_momentum_drift_rel < 1e-10);
    // linear momentum is an exact (linear) invariant of RK4: the CM stays put
    for x in &samples {
        let c = x.diagnostics.cm_position_m;
        assert!(c[0].abs() + c[1].abs() < 1e-6, "{c:?}");
    }
}

#[test]
fn damping_dissipates_at_the_kelvin_voigt_rate() {
    // N = EA (eps + c eps_dot): for the two-mass longitudinal mode the amplitude decays as
    // exp(-c W^2 t / 2) (m x'' + (EA c/L) x' + (EA/L) x = 0).
    let mut s = tether_common::load("case5c.ron");
    s.tether.strain_rate_damping_s = 0.05;
    s.duration_s = 200.0;
    s.sample_interval_s = 0.1;
    let (_, v) = collect(&s);
    for w in v.windows(2) {
        assert!(
            w[1].diagnostics.energy_j
                <= w[0].diagnostics.energy_j + 1e-9 * w[0].diagnostics.energy_j.abs()
        );
    }
    let tp = longitudinal_period(0.0048, 113e9 * 7.788e-6, 10_000.0, 1000.0, 500.0);
    let big_w = 2.0 * std::f64::consts::PI / tp;
    let pp = |a: f64, b: f64| {
        let l: Vec<f64> = v
            .iter()
            .filter(|x| x.t_s >= a && x.t_s <= b)
            .map(|x| x.diagnostics.stretched_length_m)
            .collect();
        l.iter().cloned().fold(f64::MIN, f64::max) - l.iter().cloned().fold(f64::MAX, f64::min)
    };
    // swing over [0, 2T] and over [150, 150 + 2T] (mean time 150 s apart)
    let ratio = pp(150.0, 150.0 + 2.0 * tp) / pp(0.0, 2.0 * tp);
    let want = (-0.05 * big_w * big_w / 2.0 * 150.0).exp();
    assert!((ratio / want - 1.0).abs() < 0.15, "decay {ratio} vs {want}");
}

#[test]
fn slack_clamps_tension_and_is_off_by_default() {
    let mut s = tether_common::load("case5a.ron");
    s.initial.shape = InitialShape::UniformStrain { strain: -0.001 };
    s.duration_s = 5.0;
    let (_, v) = collect(&s);
    assert!(
        v.iter().any(|x| x.tension_n.iter().any(|t| *t < 0.0)),
        "default: tension can go negative"
    );
    s.tether.slack = true;
    let (_, v) = collect(&s);
    assert!(v.iter().all(|x| x.tension_n.iter().all(|t| *t >= 0.0)));
    s.model.formulation = TetherModel::BeadSpring;
    let (_, v) = collect(&s);
    assert!(v.iter().all(|x| x.tension_n.iter().all(|t| *t >= 0.0)));
}

#[test]
fn bending_gives_the_pinned_beam_string_frequency() {
    // rho A y_tt = (T0/eta0) y'' - EI y'''' with pinned ends, y = A sin(pi s/L):
    // w^2 = [(T0/eta0) (pi/L)^2 + EI (pi/L)^4] / rho A. EI chosen so both terms are equal.
    let mut s = tether_common::load("case1_string.ron");
    let (l, eps, ea) = (100.0f64, 0.05, 1600.0);
    let k = std::f64::consts::PI / l;
    let ei = ea * eps / (1.0 + eps) / (k * k);
    s.tether.area_moment_m4 = ei / s.tether.youngs_modulus_pa;
    s.model.nodes = 40;
    s.integrator = IntegratorConfig::new(Method::Rk4, 0.02);
    s.duration_s = 40.0;
    s.sample_interval_s = 0.02;
    let w2 = (ea * eps / (1.0 + eps) * k * k + ei * k.powi(4)) / 1.0;
    let period = 2.0 * std::f64::consts::PI / w2.sqrt();
    let (sum, v) = collect(&s);
    assert!(!sum.cfl.exceeds, "{}", sum.cfl.note);
    let y: Vec<(f64, f64)> = v
        .iter()
        .map(|x| (x.t_s, x.positions_eci_m[19][1]))
        .collect();
    let mut cross = Vec::new();
    for w in y.windows(2) {
        if w[0].1 > 0.0 && w[1].1 <= 0.0 {
            cross.push(w[0].0 + (w[1].0 - w[0].0) * w[0].1 / (w[0].1 - w[1].1));
        }
    }
    assert!(cross.len() >= 2, "{cross:?}");
    let measured = (cross[cross.len() - 1] - cross[0]) / (cross.len() - 1) as f64;
    // n = 40: the collocated stencils' phase error (kh)^2/6 ~ 1e-3 per term, x a few for D^4
    assert!(
        (measured / period - 1.0).abs() < 0.01,
        "{measured} vs {period}"
    );
}

#[test]
fn cfl_warning_and_typed_blow_up() {
    let mut s = tether_common::load("case5c.ron");
    s.integrator.dt_s = 0.2; // RK4 bound 0.095 s
    let c = cfl_estimate(&s);
    assert!(c.exceeds && c.stable_dt_s.unwrap() < 0.1, "{c:?}");
    // c = sqrt(EA/rho A) and ds = L/(n-1)
    assert!((c.wave_speed_m_s - (113e9 * 7.788e-6 / 0.0048f64).sqrt()).abs() < 1e-9);
    assert!((c.ds_m - 10_000.0 / 22.0).abs() < 1e-12);
    match run(&s, &NoMonitor, &mut |_| {}) {
        Err(TetherError::RunawayStrain { t_s, cause, .. })
        | Err(TetherError::NonFinite { t_s, cause, .. }) => {
            assert!(t_s > 0.0 && t_s < s.duration_s);
            assert!(cause.contains("instability"), "{cause}");
        }
        other => panic!("expected a typed blow-up, got {other:?}"),
    }
    let s = tether_common::load("case5c.ron");
    assert!(!cfl_estimate(&s).exceeds);
}

struct CancelAfter(AtomicUsize);
impl Monitor for CancelAfter {
    fn report(&self, _f: f64, _m: &str) {
        self.0.fetch_add(1, Ordering::Relaxed);
    }
    fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed) > 20
    }
}

#[test]
fn cancel_and_decimation() {
    let mut s = tether_common::load("case5c.ron");
    s.duration_s = 100.0;
    s.sample_interval_s = 1.0;
    let mut count = 0;
    let r = run(&s, &NoMonitor, &mut |_| count += 1).unwrap();
    assert_eq!(count, 101); // t = 0, 1, ..., 100
    assert_eq!(r.samples_emitted, 101);
    assert!(!r.cancelled && r.t_end_s == 100.0);
    let m = CancelAfter(AtomicUsize::new(0));
    let r = run(&s, &m, &mut |_| {}).unwrap();
    assert!(r.cancelled && r.t_end_s < 100.0, "{}", r.t_end_s);
    // results serialize (CLI JSON): the summary is plain data
    let txt = ron::to_string(&r).unwrap();
    assert!(txt.contains("cancelled:true"));
}

#[test]
fn rigid_relative_formulation_matches_the_inertial_one() {
    // Section 1.4: same equations in 3n+6 coordinates. Over 2000 s of case 6 the two differ
    // by round-off only: at most 4 N eps |r| (1 + w T / 2) (see the RMA case).
    let mut s = tether_common::load("case6.ron");
    // the collocated continuum is what the rigid-relative form carries (case6.ron itself
    // runs the staggered scheme)
    s.model.formulation = TetherModel::Continuum;
    s.model.stencil = Stencil::Three;
    s.duration_s = 2000.0;
    s.sample_interval_s = 100.0;
    let a = run(&s, &NoMonitor, &mut |_| {}).unwrap();
    s.model.formulation = TetherModel::ContinuumRigidRelative;
    let b = run(&s, &NoMonitor, &mut |_| {}).unwrap();
    let d = {
        let (p, q) = (a.final_.tip_position_m, b.final_.tip_position_m);
        ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
    };
    let steps = 2000.0 / 0.02;
    let bound = 4.0 * steps * f64::EPSILON * 6.723e6 * (1.0 + 0.5 * 0.01 * 2000.0);
    assert!(d <= bound, "tip differs by {d} m (bound {bound} m)");
    assert!((a.final_.stretched_length_m - b.final_.stretched_length_m).abs() < 1e-6);
    assert!(b.energy_drift_rel < 1e-8);
}

/// Issue 8 §3: the last state of a run that does not fall on a sample time must count in
/// both drifts. Sampling only at t = 0 (interval longer than the run) leaves the final state
/// as the only other point: both drifts must equal its drift, computed here from the
/// emitted samples.
#[test]
fn final_unsampled_state_counts_in_both_drifts() {
    let mut s = tether_common::load("case5c.ron");
    // a coarse RK4 step (0.09 s, inside the 0.095 s bound) so the drifts are well above 0
    s.integrator = IntegratorConfig::new(Method::Rk4, 0.09);
    s.duration_s = 200.0;
    s.sample_interval_s = 1000.0;
    let (sum, v) = collect(&s);
    assert_eq!(v.len(), 2, "t = 0 and the final state");
    let (a, b) = (&v[0].diagnostics, &v[1].diagnostics);
    let h0 = a.angular_momentum_kg_m2_s;
    let h1 = b.angular_momentum_kg_m2_s;
    let dh = ((h1[0] - h0[0]).powi(2) + (h1[1] - h0[1]).powi(2) + (h1[2] - h0[2]).powi(2)).sqrt()
        / (h0[0] * h0[0] + h0[1] * h0[1] + h0[2] * h0[2]).sqrt();
    println!(
        "final-state drifts: angular momentum {dh:e}, energy {:e}",
        sum.energy_drift_rel
    );
    assert!(dh > 0.0, "the final state drifts");
    assert_eq!(sum.angular_momentum_drift_rel, dh);
    assert!(sum.energy_drift_rel > 0.0);
}

/// Issue 8 §3: with damping on, the tension shown is the one integrated,
/// N = EA (eps + c deps/dt). deps/dt comes from a central difference of the undamped
/// model's strain along the right-hand side's own direction f(y): independent of the
/// code that computes it inside `tensions()`.
#[test]
fn tensions_include_the_damping_term() {
    for formulation in [TetherModel::Continuum, TetherModel::BeadSpring] {
        let mut s = tether_common::load("case5c.ron");
        s.model.formulation = formulation;
        s.tether.strain_rate_damping_s = 0.05;
        let p = params(&s);
        let mut p0 = p.clone();
        p0.damping_c = 0.0;
        fn check<S: TetherSystem>(damped: &mut S, undamped: &S, s: &TetherScenario, c: f64) {
            let lay = initial_state(s, damped.node_masses()).unwrap();
            let mut y = damped.state_from(&lay);
            // a strain-rate field: perturb the velocities along the tether
            let dof = damped.dof_per_node();
            for i in 0..damped.nodes() {
                y[dof * i + 3] += 0.3 * ((i * 37 % 11) as f64 - 5.0) / 5.0;
                y[dof * i + 4] += 0.2 * ((i * 53 % 7) as f64 - 3.0) / 3.0;
            }
            let mut f = vec![0.0; y.len()];
            damped.rhs(0.0, &y, &mut f);
            let h = 1e-3;
            let shift =
                |k: f64| -> Vec<f64> { y.iter().zip(&f).map(|(a, b)| a + k * h * b).collect() };
            let (mut np, mut nm, mut n0, mut nd) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
            undamped.tensions(&shift(1.0), &mut np);
            undamped.tensions(&shift(-1.0), &mut nm);
            undamped.tensions(&y, &mut n0);
            damped.tensions(&y, &mut nd);
            let mut seen = 0.0f64;
            for j in 0..nd.len() {
                let want = n0[j] + c * (np[j] - nm[j]) / (2.0 * h);
                seen = seen.max((nd[j] - n0[j]).abs());
                // central difference error ~ h^2 N''' : relative 1e-6 of the damping term
                assert!(
                    (nd[j] - want).abs() <= 1e-5 * (nd[j] - n0[j]).abs() + 1e-6,
                    "entry {j}: shown {} vs integrated {want}",
                    nd[j]
                );
            }
            assert!(seen > 1.0, "the damping term is exercised ({seen} N)");
        }
        match formulation {
            TetherModel::Continuum => {
                let mut d = Continuum::new(&p, Stencil::Three, NoForce);
                let u = Continuum::new(&p0, Stencil::Three, NoForce);
                check(&mut d, &u, &s, 0.05);
            }
            _ => {
                let mut d = BeadSpring::new(&p, NoForce);
                let u = BeadSpring::new(&p0, NoForce);
                check(&mut d, &u, &s, 0.05);
            }
        }
    }
}

/// Issue 8 §3: a Fixed end is infinite inertia, in the closed forms and in the models
/// (`EndBody::inertia_kg`). A bar clamped at s = 0 and free at s = L has the quarter-wave
/// fundamental, period 4 L / c: `longitudinal_period` must give that with the helper's
/// infinite mass, and the continuum model, started in that mode, must swing with it.
#[test]
fn a_fixed_end_is_infinite_inertia() {
    let mut s = tether_common::load("case5a.ron");
    s.case = None;
    s.end_0 = EndBody::Fixed;
    s.end_1 = EndBody::Mass(0.0);
    s.initial.rotation_rate_rad_s = 0.0;
    let t = &s.tether;
    let (rho_a, ea, l) = (
        t.mass_per_length_kg_m,
        t.youngs_modulus_pa * t.area_m2,
        t.length_m,
    );
    assert_eq!(EndBody::Fixed.inertia_kg(), f64::INFINITY);
    let c = (ea / rho_a).sqrt();
    let tp = longitudinal_period(rho_a, ea, l, s.end_0.inertia_kg(), s.end_1.inertia_kg());
    assert!(
        (tp - 4.0 * l / c).abs() < 1e-9 * tp,
        "{tp} vs {}",
        4.0 * l / c
    );
    let both = longitudinal_period(rho_a, ea, l, f64::INFINITY, f64::INFINITY);
    assert!((both - 2.0 * l / c).abs() < 1e-9 * both);
    // the fundamental u = A sin(pi s / 2L), at rest
    let p = params(&s);
    let mut m = Continuum::new(&p, Stencil::Three, NoForce);
    let n = p.nodes;
    let ds = l / (n - 1) as f64;
    let k = std::f64::consts::PI / (2.0 * l);
    let a = 1.0;
    let mut y = vec![0.0; 9 * n];
    for i in 0..n {
        let si = i as f64 * ds;
        y[9 * i] = si + a * (k * si).sin();
        y[9 * i + 6] = 1.0 + a * k * (k * si).cos();
    }
    let (mut tt, mut tip) = (Vec::new(), Vec::new());
    mxer::integrate::integrate(
        &mut m,
        &IntegratorConfig::new(Method::Rk4, 0.005),
        0.0,
        &mut y,
        10.0 * tp,
        &mut |t, yy| {
            tt.push(t);
            tip.push(yy[9 * (n - 1)]);
            std::ops::ControlFlow::Continue(())
        },
    )
    .unwrap();
    assert_eq!(y[0], 0.0, "the fixed end stays put");
    let measured = mxer::signal::period(&tt, &tip).expect("oscillates");
    // 23 nodes: 3-point dispersion of the fundamental (k ds)^2/6 = 8.5e-4
    assert!((measured / tp - 1.0).abs() < 2e-3, "{measured} vs {tp}");
}
