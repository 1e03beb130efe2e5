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

/// The quick campaign cut to 3 samples at one scaling, without the optional studies.
fn tiny() -> CaptureScenario {
    let mut s = load("capture_quick.ron");
    s.campaign.samples = 3;
    s.campaign.variance_scalings_pct = vec![100.0];
    s.convergence = None;
    s.phase_portraits = false;
    s
}

#[test]
fn each_source_at_zero_sigma_gives_the_samples_of_that_source_off() {
    use mxer::capture::sources::{
        CaptureTiming, ErrorSources, OrbitKnowledge, PayloadDelivery, SpinKnowledge,
    };
    let base = tiny();
    let off = bits(&study(&base, &NoMonitor, &|_| {}));
    let orbit = OrbitKnowledge {
        position_sigma_m: 0.0,
        velocity_sigma_m_s: 0.0,
    };
    let spin = SpinKnowledge {
        phase_sigma_rad: 0.0,
        rate_sigma_rad_s: 0.0,
    };
    let pay = PayloadDelivery {
        position_sigma_m: 0.0,
        velocity_sigma_m_s: 0.0,
        timing_sigma_s: 0.0,
    };
    let cap = CaptureTiming { sigma_s: 0.0 };
    let variants = [
        ErrorSources {
            facility_orbit: Some(orbit.clone()),
            ..Default::default()
        },
        ErrorSources {
            spin_knowledge: Some(spin.clone()),
            ..Default::default()
        },
        ErrorSources {
            payload_delivery: Some(pay.clone()),
            ..Default::default()
        },
        ErrorSources {
            capture_timing: Some(cap.clone()),
            ..Default::default()
        },
        ErrorSources {
            facility_orbit: Some(orbit),
            spin_knowledge: Some(spin),
            payload_delivery: Some(pay),
            capture_timing: Some(cap),
        },
    ];
    for v in variants {
        let mut s = base.clone();
        s.errors = v.clone();
        assert_eq!(bits(&study(&s, &NoMonitor, &|_| {})), off, "{v:?}");
    }
    // Each source draws on its own stream: switching the others on leaves its draws.
    let alone = ErrorSources {
        payload_delivery: Some(PayloadDelivery {
            position_sigma_m: 5.0,
            velocity_sigma_m_s: 0.05,
            timing_sigma_s: 0.05,
        }),
        ..Default::default()
    };
    let mut with_all = alone.clone();
    with_all.spin_knowledge = Some(SpinKnowledge {
        phase_sigma_rad: 5e-5,
        rate_sigma_rad_s: 1.6e-7,
    });
    with_all.capture_timing = Some(CaptureTiming { sigma_s: 1e-3 });
    for i in 0..5 {
        let (a, b) = (alone.draw(2007, i), with_all.draw(2007, i));
        assert_eq!(a.payload_dr_m, b.payload_dr_m);
        assert_eq!(a.payload_delay_s, b.payload_delay_s);
        assert!(b.phase_error_rad != 0.0);
    }
    // A source at its default sigma moves the samples (it is not a no-op): capture timing
    // of 1 ms moves CAP by the relative speed (~120 m/s) x delay.
    let mut s = base.clone();
    s.errors.capture_timing = Some(CaptureTiming { sigma_s: 1e-3 });
    let r = study(&s, &NoMonitor, &|_| {});
    let r0 = study(&base, &NoMonitor, &|_| {});
    let (c, c0) = (r.campaign.unwrap(), r0.campaign.unwrap());
    for ((_, o), (_, o0)) in c.ok().zip(c0.ok()) {
        let (e, e0) = (o.errors[1], o0.errors[1]);
        let moved = ((e.x_m - e0.x_m).powi(2) + (e.y_m - e0.y_m).powi(2)).sqrt();
        let v = (e0.vx_m_s.powi(2) + e0.vy_m_s.powi(2)).sqrt();
        let dt = e.t_s - e0.t_s;
        assert!(
            dt != 0.0 && (moved - v * dt.abs()).abs() < 1e-9 * v,
            "{moved} {v} {dt}"
        );
    }
}

#[test]
fn angular_momentum_convention_keeps_h_and_moves_the_spin_rate() {
    use mxer::capture::start::{angular_momentum, spin_rate};
    for state in [
        StartState::UniformStrain,
        StartState::QuasiStatic {
            gravity_gradient: true,
        },
    ] {
        let mut s = tiny();
        s.start = StartConfig {
            state,
            held_fixed: HeldFixed::AngularMomentum,
        };
        let plan = mxer::capture::window::base_plan(&s).unwrap();
        let p0 = mxer::capture::window::nominal_params(&s);
        let w0 = s.system.spin_rate_rad_s;
        assert_eq!(spin_rate(&plan, &p0).unwrap(), w0);
        let mut p = p0.clone();
        p.length_m *= 1.001;
        p.youngs_modulus_pa *= 0.98;
        let w = spin_rate(&plan, &p).unwrap();
        let (h0, h) = (
            angular_momentum(&plan, &p0, w0).unwrap(),
            angular_momentum(&plan, &p, w).unwrap(),
        );
        println!(
            "{state:?}: w/w0 - 1 = {:e}, H/H0 - 1 = {:e}",
            w / w0 - 1.0,
            h / h0 - 1.0
        );
        assert!((h / h0 - 1.0).abs() < 1e-12, "{h} {h0}");
        // A longer tether has more inertia: it spins slower (I ~ L^2: about -2e-3).
        assert!(w < w0 && w / w0 - 1.0 > -4e-3, "{w} {w0}");
    }
}

#[test]
fn shipped_exports_are_reproduced_bit_for_bit_on_a_shard() {
    use mxer::capture::export::read_window_export;
    let dir = root().join("scenarios/windows");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    assert!(!files.is_empty());
    for f in files {
        let e = read_window_export(&f).unwrap();
        let mut s = load(&format!("{}.ron", e.scenario_name));
        let hash = mxer::campaign::hash_of(&s.unsharded()).unwrap();
        assert_eq!(
            e.campaign_hash,
            format!("{hash:016x}"),
            "{} is stale",
            f.display()
        );
        // About 12 samples: the middle shard of total/12.
        let total = s.total_samples();
        let count = (total / 12).max(1);
        s.shard = Some(mxer::campaign::Shard {
            index: count / 2,
            count,
        });
        let r = study(&s, &NoMonitor, &|_| {});
        let c = r.campaign.as_ref().unwrap();
        let mut compared = 0;
        let mut mismatches = Vec::new();
        for (i, o) in c.ok() {
            for (k, d) in ["EOP", "CAP", "ORB"].iter().enumerate() {
                let w = e.window(d, o.scaling_pct).unwrap();
                let got = w.samples.iter().find(|p| p.index == i).unwrap();
                let want = o.errors[k];
                let (g, w) = (
                    [got.x_axial_m, got.y_transverse_m, got.time_s],
                    [want.x_m, want.y_m, want.t_s],
                );
                if g.map(f64::to_bits) != w.map(f64::to_bits) {
                    mismatches.push(format!("sample {i} {d}: file {g:?}, run {w:?}"));
                }
                if let (Some(vx), Some(vy)) = (got.vx_axial_m_s, got.vy_transverse_m_s) {
                    assert_eq!(
                        [vx, vy].map(f64::to_bits),
                        [want.vx_m_s, want.vy_m_s].map(f64::to_bits)
                    );
                }
                compared += 1;
            }
        }
        println!("{}: {compared} sample windows compared", f.display());
        assert!(
            mismatches.is_empty(),
            "{}: {} of {compared} differ: {}",
            f.display(),
            mismatches.len(),
            mismatches.join("; ")
        );
        assert!(compared >= 3 * (total / count).min(total), "{compared}");
    }
}

/// The windows of the report's system from each start at a quick resolution (n = 25, dt =
/// 0.25 s, 40 samples at 100 %): the README's comparison. Run with `--ignored --nocapture`.
#[test]
#[ignore = "a study of minutes (the README's start comparison): cargo test --release --test capture_start -- --ignored --nocapture"]
fn windows_from_each_start_quick() {
    let starts = [
        (StartState::UniformStrain, HeldFixed::SpinRate),
        (
            StartState::QuasiStatic {
                gravity_gradient: true,
            },
            HeldFixed::SpinRate,
        ),
        (
            StartState::QuasiStatic {
                gravity_gradient: true,
            },
            HeldFixed::AngularMomentum,
        ),
        (
            StartState::QuasiStatic {
                gravity_gradient: false,
            },
            HeldFixed::SpinRate,
        ),
        (
            StartState::Settled {
                damping_time_s: 0.05,
                settle_s: 8000.0,
            },
            HeldFixed::SpinRate,
        ),
        (
            StartState::ResidualRing { amplitude_m: 20.0 },
            HeldFixed::SpinRate,
        ),
    ];
    let n: usize = std::env::var("MXER_QUICK_SAMPLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(40);
    let only = std::env::var("MXER_QUICK_ONLY").unwrap_or_default();
    for (state, held) in starts {
        if !format!("{state:?}").contains(&only) {
            continue;
        }
        let mut s = ring_scenario(state);
        s.start.held_fixed = held;
        s.campaign.samples = n;
        s.phase_portraits = false;
        let ring = nominal_ring(&s, &NoMonitor).unwrap();
        let r = mxer::campaign::on_threads(2, || study(&s, &NoMonitor, &|_| {}));
        let row: Vec<String> = r
            .windows
            .iter()
            .map(|w| {
                let c = w.covariance.as_ref().unwrap();
                format!(
                    "{} sd {:.2}/{:.3} m mean ({:.1}, {:.1})",
                    w.definition.label(),
                    c.sd_major_m,
                    c.sd_minor_m,
                    c.mean_m[0],
                    c.mean_m[1]
                )
            })
            .collect();
        println!(
            "{}: ring {:.2} m; {}",
            s.start.label(),
            ring.amplitude_m,
            row.join("; ")
        );
    }
}

#[test]
fn campaign_sobol_indices_are_consistent() {
    let mut s = tiny();
    s.errors.capture_timing = Some(mxer::capture::sources::CaptureTiming { sigma_s: 1e-3 });
    let rows: usize = std::env::var("MXER_SOBOL_ROWS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(8);
    let d = mxer::capture::decomposition::decompose(&s, rows, &NoMonitor).unwrap();
    println!("{}", mxer::report::capture::decomposition_table(&d));
    assert_eq!(d.rows, rows);
    assert_eq!(d.groups.len(), 8);
    for o in &d.outputs {
        let Some(x) = &o.sobol else { continue };
        // The moment of inertia is not felt: exactly no effect, first order or total.
        assert_eq!(x.total_effect[5], 0.0, "{:?} {}", o.definition, o.axis);
        assert_eq!(x.first_order[5], 0.0);
        let ((s1, e1), (t1, e2)) = (x.first_order_sum(), x.total_effect_sum());
        assert!(
            s1 <= 1.0 + 3.0 * e1,
            "{:?} {}: sum S {s1} +- {e1}",
            o.definition,
            o.axis
        );
        assert!(
            t1 >= 1.0 - 3.0 * e2,
            "{:?} {}: sum ST {t1} +- {e2}",
            o.definition,
            o.axis
        );
    }
}
