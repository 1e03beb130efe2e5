//! The staggered r-v-chi continuum scheme (issue 8 §2, `src/tether/staggered.rs`): its
//! order on case 1's closed form, exact semi-discrete energy conservation with the end
//! bodies, the chi = r' invariant, and agreement with the bead-spring chain on case 5b
//! (period, swing and per-cycle envelope).

mod tether_common;

use mxer::integrate::{IntegratorConfig, Method, OdeSystem};
use mxer::monitor::NoMonitor;
use mxer::signal::{per_window, period};
use mxer::tether::*;

fn collect(s: &TetherScenario) -> (RunSummary, Vec<Sample>) {
    let mut v = Vec::new();
    let r = run(s, &NoMonitor, &mut |x| v.push(x.clone())).expect("run");
    (r, v)
}

/// Case 1 (string between fixed ends, first mode): the staggered scheme's modified
/// frequency is w_h = (2 c / ds) sin(k ds / 2), a phase error (k ds)^2 / 24: order 2, and
/// the error at n = 20 within a factor 1.5 of A w T (1 - sin(k ds/2)/(k ds/2)).
#[test]
fn order_two_on_the_string_closed_form() {
    let s0 = tether_common::load("case1_string.ron");
    let InitialShape::StringMode {
        strain,
        amplitude_m,
    } = s0.initial.shape
    else {
        panic!("case 1 shape")
    };
    let t = &s0.tether;
    let l = t.length_m;
    let ea = t.youngs_modulus_pa * t.area_m2;
    let ct = (ea * strain / (t.mass_per_length_kg_m * (1.0 + strain))).sqrt();
    let w = std::f64::consts::PI / l * ct;
    let err = |n: usize| {
        let mut s = s0.clone();
        s.case = None;
        s.model.formulation = TetherModel::ContinuumStaggered;
        s.model.nodes = n;
        s.integrator = IntegratorConfig::new(Method::Rk4, 0.025);
        let (_, v) = collect(&s);
        let ds = l / (n - 1) as f64;
        let mut e: f64 = 0.0;
        for x in &v {
            for (i, p) in x.positions_eci_m.iter().enumerate() {
                let ex = amplitude_m
                    * (std::f64::consts::PI * i as f64 * ds / l).sin()
                    * (w * x.t_s).cos();
                e = e.max((p[1] - ex).abs());
            }
        }
        e
    };
    let (e1, e2, e3) = (err(20), err(39), err(77));
    let p1 = (e1 / e2).ln() / 2f64.ln();
    let p2 = (e2 / e3).ln() / 2f64.ln();
    println!("staggered case 1: errors {e1:.3e} {e2:.3e} {e3:.3e} m, orders {p1:.3} {p2:.3}");
    assert!(
        (p1 - 2.0).abs() < 0.15 && (p2 - 2.0).abs() < 0.15,
        "{p1} {p2}"
    );
    let kh = std::f64::consts::PI / 19.0;
    let pred = amplitude_m * w * s0.duration_s * (1.0 - (0.5 * kh).sin() / (0.5 * kh));
    assert!((e1 / pred - 1.0).abs() < 0.5, "{e1} vs predicted {pred}");
}

/// The end-body closure conserves the semi-discrete energy exactly: dE/dt computed from
/// the right-hand side, sum_i M_i v_i . a_i + sum_j ds N_j d(eta_j)/dt, vanishes to
/// round-off (relative to the power flowing through one segment, |P| |v_rel|), on a
/// perturbed case-5c state (unequal end masses, every term exercised); and a 5000 s run
/// drifts only by RK4's amplitude defect.
#[test]
fn energy_is_conserved_with_the_end_bodies() {
    let mut s = tether_common::load("case5c.ron");
    s.case = None;
    s.model.formulation = TetherModel::ContinuumStaggered;
    let p = TetherParams::from_scenario(&s);
    let mut m = Staggered::new(&p, NoForce);
    let lay = initial_state(&s, m.node_masses()).unwrap();
    let mut y = m.state_from(&lay);
    let n = m.nodes();
    for i in 0..n {
        y[9 * i + 3] += 0.3 * ((i * 37 % 11) as f64 - 5.0) / 5.0;
        y[9 * i + 4] += 0.2 * ((i * 53 % 7) as f64 - 3.0) / 3.0;
        if i + 1 < n {
            y[9 * i + 7] += 1e-4 * ((i * 29 % 13) as f64 - 6.0) / 6.0;
        }
    }
    let mut f = vec![0.0; y.len()];
    m.rhs(0.0, &y, &mut f);
    let (ea, _) = m.ea_rho_a();
    let ds = p.length_m / (n - 1) as f64;
    let (mut de, mut scale) = (0.0, 0.0);
    for i in 0..n {
        for k in 0..3 {
            let term = m.node_masses()[i] * y[9 * i + 3 + k] * f[9 * i + 3 + k];
            de += term;
            scale += term.abs();
        }
        if i + 1 < n {
            let c = &y[9 * i + 6..9 * i + 9];
            let eta = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
            let etadot = (c[0] * f[9 * i + 6] + c[1] * f[9 * i + 7] + c[2] * f[9 * i + 8]) / eta;
            let term = ds * ea * (eta - 1.0) * etadot;
            de += term;
            scale += term.abs();
        }
    }
    assert!(de.abs() < 1e-13 * scale, "dE/dt = {de} against {scale}");
    // the run: RK4 energy defect N y^6/144 of the longitudinal fundamental (x10), as cases.rs
    s.duration_s = 5000.0;
    let (sum, v) = collect(&s);
    let tp = longitudinal_period(0.0048, ea, 10_000.0, 1000.0, 500.0);
    let yy = 2.0 * std::f64::consts::PI / tp * s.integrator.dt_s;
    let bound = 10.0 * (5000.0 / s.integrator.dt_s) * yy.powi(6) / 144.0;
    println!(
        "staggered 5c energy drift {:.3e} (bound {bound:.3e})",
        sum.energy_drift_rel
    );
    assert!(sum.energy_drift_rel < bound.max(1e-9));
    // chi = r' is an invariant of the scheme and of RK4: round-off only over 250,000 steps
    let worst = v
        .iter()
        .map(|x| x.diagnostics.compatibility_residual)
        .fold(0.0, f64::max);
    println!("staggered 5c compatibility residual {worst:.3e}");
    assert!(worst < 1e-9, "{worst}");
}

/// Case 5b: the staggered scheme and the bead-spring chain are the same semi-discrete
/// system once chi is compatible (module docs), so they must agree to round-off: the same
/// period and swing, and the same per-cycle envelope (windows of one closed-form period)
/// until the transverse bursts amplify the round-off difference.
#[test]
fn agrees_with_bead_spring_on_case5b() {
    let base = tether_common::load("case5b.ron");
    let t = &base.tether;
    let ea = t.youngs_modulus_pa * t.area_m2;
    let tp = longitudinal_period(t.mass_per_length_kg_m, ea, t.length_m, 1000.0, 1000.0);
    let go = |f: TetherModel| {
        let mut s = base.clone();
        s.case = None;
        s.model.formulation = f;
        let (_, v) = collect(&s);
        let tt: Vec<f64> = v.iter().map(|x| x.t_s).collect();
        let ll: Vec<f64> = v.iter().map(|x| x.diagnostics.stretched_length_m).collect();
        (tt, ll)
    };
    let (ta, la) = go(TetherModel::ContinuumStaggered);
    let (tb, lb) = go(TetherModel::BeadSpring);
    let wa = per_window(&ta, &la, tp);
    let wb = per_window(&tb, &lb, tp);
    assert_eq!(wa.len(), wb.len());
    let pa = period(&ta[..ta.len() / 10], &la[..la.len() / 10]).unwrap();
    let pb = period(&tb[..tb.len() / 10], &lb[..lb.len() / 10]).unwrap();
    let mut first_diff = None;
    for (k, (a, b)) in wa.iter().zip(&wb).enumerate() {
        let d = (a.peak_to_peak - b.peak_to_peak).abs();
        if d > 1e-6 && first_diff.is_none() {
            first_diff = Some(k);
        }
    }
    let maxd = wa
        .iter()
        .zip(&wb)
        .map(|(a, b)| (a.peak_to_peak - b.peak_to_peak).abs())
        .fold(0.0, f64::max);
    println!("5b staggered vs bead: period {pa:.6} / {pb:.6} s; per-cycle swing max diff {maxd:.3e} m; first cycle differing by > 1 um: {first_diff:?} of {}", wa.len());
    for k in (0..wa.len()).step_by(25) {
        println!(
            "  cycle {k:4} t {:7.1}  staggered {:.4}  bead {:.4}",
            wa[k].t0, wa[k].peak_to_peak, wb[k].peak_to_peak
        );
    }
    // same semi-discrete system: the period to round-off
    assert!((pa - pb).abs() < 1e-9 * pa, "{pa} vs {pb}");
    // the per-cycle swing to 1 um for the first 50 cycles (740 s, past the first dip at
    // ~360 s), and to 1 % of the 7.4 m swing over the whole run, where the transverse
    // bursts have amplified the round-off difference
    assert!(first_diff.is_none_or(|k| k >= 50), "{first_diff:?}");
    assert!(maxd < 0.074, "{maxd}");
    // and the dips (issue 8 §1 criterion: a cycle's swing below half the median): the same
    // number, the first at the same cycle (t = 376 s)
    let dips_of = |w: &[mxer::signal::Window]| {
        let sw: Vec<f64> = w.iter().map(|x| x.peak_to_peak).collect();
        let t: Vec<f64> = w.iter().map(|x| x.t0).collect();
        mxer::signal::dips(&t, &sw, 0.5 * mxer::signal::median(&sw))
    };
    let (da, db) = (dips_of(&wa), dips_of(&wb));
    println!(
        "dips staggered {} bead {}, first at {} / {} s",
        da.len(),
        db.len(),
        da[0].t,
        db[0].t
    );
    assert_eq!(da.len(), db.len());
    assert_eq!(da[0].cycle, db[0].cycle);
    assert!((da[0].t - 376.0).abs() < 16.0);
}
