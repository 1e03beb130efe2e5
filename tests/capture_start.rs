//! Capture start states, error sources and the variance decomposition (issue 16 items 1
//! and 2): the ring of each start, zero-sigma sources against sources off, the report start
//! against the shipped export, the Sobol estimator on the Ishigami function.

use std::path::PathBuf;

use mxer::capture::ring::{band_pass, nominal_ring};
use mxer::capture::sobol;
use mxer::capture::start::{HeldFixed, StartConfig, StartState};
use mxer::capture::{study, CaptureResults, CaptureScenario};
use mxer::catalogue::Scenario;
use mxer::monitor::NoMonitor;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn load(name: &str) -> CaptureScenario {
    match mxer::scenario::load(&root().join("scenarios").join(name)).unwrap() {
        Scenario::Capture(s) => *s,
        other => panic!("not a capture scenario: {other:?}"),
    }
}

/// The report's system at a quick resolution for the ring: n = 25, RK4 dt = 0.25 s (CFL
/// bound 0.47 s), one scaling, no samples needed beyond the nominal.
fn ring_scenario(state: StartState) -> CaptureScenario {
    let mut s = load("capture_quick.ron");
    s.model.nodes = 25;
    s.model.integrator.dt_s = 0.25;
    s.campaign.samples = 1;
    s.campaign.variance_scalings_pct = vec![100.0];
    s.convergence = None;
    s.start = StartConfig {
        state,
        held_fixed: HeldFixed::SpinRate,
    };
    s
}

#[test]
fn quasi_static_start_rings_below_10_m_where_the_uniform_start_rings_over_100_m() {
    let uni = nominal_ring(&ring_scenario(StartState::UniformStrain), &NoMonitor).unwrap();
    let qs = nominal_ring(
        &ring_scenario(StartState::QuasiStatic {
            gravity_gradient: true,
        }),
        &NoMonitor,
    )
    .unwrap();
    let nogg = nominal_ring(
        &ring_scenario(StartState::QuasiStatic {
            gravity_gradient: false,
        }),
        &NoMonitor,
    )
    .unwrap();
    // The raw signal: tip distance from the CM over the last 600 s, every ~18 s.
    for r in [&uni, &qs] {
        let k0 = r.t_s.iter().position(|t| *t >= r.span_s[0]).unwrap();
        let row: Vec<String> = (k0..r.t_s.len())
            .step_by(10)
            .take(34)
            .map(|k| format!("{:.1}/{:.1}", r.distance_m[k], r.band_m[k]))
            .collect();
        println!(
            "T1 {:.2} s, ring {:.2} m: {}",
            r.period_s,
            r.amplitude_m,
            row.join(" ")
        );
    }
    println!(
        "ring over the last 600 s: uniform {:.2} m, quasi-static {:.2} m, without gravity gradient {:.2} m",
        uni.amplitude_m, qs.amplitude_m, nogg.amplitude_m
    );
    // T1 for Table 2 at 113 GPa (issue 16): 35.7 s.
    assert!((uni.period_s - 35.7).abs() < 0.05, "{}", uni.period_s);
    assert!(
        uni.amplitude_m > 100.0,
        "uniform start ring {}",
        uni.amplitude_m
    );
    assert!(
        qs.amplitude_m < 10.0,
        "quasi-static ring {}",
        qs.amplitude_m
    );
}

#[test]
fn band_pass_has_unit_gain_at_the_mode_and_rejects_the_spin() {
    // A 35.7-s ring of 3 m on a 226-s swing of 50 m: the band-pass returns the ring.
    let dt = 35.7 / 20.0;
    let t: Vec<f64> = (0..4000).map(|k| k as f64 * dt).collect();
    let w1 = 2.0 * std::f64::consts::PI / 35.7;
    let ws = 2.0 * std::f64::consts::PI / 226.0;
    let x: Vec<f64> = t
        .iter()
        .map(|t| 80_000.0 + 3.0 * (w1 * t).sin() + 50.0 * (ws * t).cos())
        .collect();
    let b = band_pass(&x, dt, 35.7);
    let a = mxer::capture::ring::half_peak_to_peak(&t, &b, 3000.0, 3600.0);
    // Gain 1 at the mode; the spin term leaks 0.026 x 50 = 1.3 m at most (its own
    // half-peak-to-peak adds to the ring's in the worst alignment).
    assert!((a - 3.0).abs() < 1.4, "{a}");
}

fn bits(r: &CaptureResults) -> Vec<u64> {
    r.campaign
        .as_ref()
        .unwrap()
        .ok()
        .flat_map(|(_, o)| {
            o.errors
                .iter()
                .flat_map(|e| [e.x_m, e.y_m, e.t_s, e.distance_m, e.vx_m_s, e.vy_m_s])
        })
        .map(f64::to_bits)
        .collect()
}

#[test]
fn ishigami_sobol_indices_match_their_closed_form() {
    // Ishigami (1990): f = sin x1 + a sin^2 x2 + b x3^4 sin x1, x_i ~ U(-pi, pi).
    let (a, b) = (7.0f64, 0.1f64);
    let pi = std::f64::consts::PI;
    let v1 = b * pi.powi(4) / 5.0 + b * b * pi.powi(8) / 50.0 + 0.5;
    let v2 = a * a / 8.0;
    let v13 = 8.0 * b * b * pi.powi(8) / 225.0;
    let v = v1 + v2 + v13;
    let (s, st) = ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v]);
    let r = sobol::estimate(
        3,
        20_000,
        11,
        |g| (0..3).map(|_| pi * (2.0 * g.uniform() - 1.0)).collect(),
        |x| x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin(),
    )
    .unwrap();
    println!("{r:?}");
    for i in 0..3 {
        assert!(
            (r.first_order[i] - s[i]).abs() < 4.0 * r.first_order_se[i] + 1e-3,
            "S{i} {} vs {} (se {})",
            r.first_order[i],
            s[i],
            r.first_order_se[i]
        );
        assert!(
            (r.total_effect[i] - st[i]).abs() < 4.0 * r.total_effect_se[i] + 1e-3,
            "ST{i} {} vs {} (se {})",
            r.total_effect[i],
            st[i],
            r.total_effect_se[i]
        );
    }
    let (s1, e1) = r.first_order_sum();
    let (t1, e2) = r.total_effect_sum();
    assert!(s1 <= 1.0 + 3.0 * e1, "sum S = {s1} +- {e1}");
    assert!(t1 >= 1.0 - 3.0 * e2, "sum ST = {t1} +- {e2}");
}
