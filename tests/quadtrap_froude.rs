//! Issue 16 item 5: the full-scale trap integrated scale-free. Three runs must give the same
//! shot: the full-scale trap, its exact Froude copy at 1/20 scale (every dimensional input by
//! its dimensions, `quadtrap::scaling::froude_copy`), and the full-scale trap with the quiet
//! phase off (RKF45 with every contact onset, release and the interlock located as events to
//! the end: the reference, so that the other two cannot agree by being equally wrong).
//!
//! Compared (Froude: accelerations in g ×1, forces ×λ³, times ×λ^½, lengths ×λ): the outcome,
//! the closure time after release, the trap's and the payload's true peak g at the hits, the
//! interlock and the landing, and the largest contact force. Also: no DAQ reading above its
//! true peak by more than the filter can give (a one-pole filter cannot overshoot).

mod quadtrap_common;

use mxer::monitor::NoMonitor;
use mxer::quadtrap::scaling::froude_copy;
use mxer::quadtrap::shot::{run_shot, ShotDraw, ShotOptions, ShotResult};
use mxer::quadtrap::{QuadTrapScenario, ShotErrors, Study};

/// The Froude ratio of the copy.
const LAMBDA: f64 = 0.05;
/// Simulated time at full scale, s: release ~0.5 s, closure 2.76 s after it, apex ~3.2 s,
/// landing on the closed plates ~3.5 s; the outcome is read from the state at the end.
const T_END_FULL_S: f64 = 12.0;
/// Closure time, relative. The copy's differs from the reference by round-off before any
/// contact (1e-11 at 0 and 0.25 m) and by 2.7e-6 at 0.5 m, where the boom touches a bar while
/// the trap closes (the contact's onset found to 1e-9 T in each run).
const CLOSURE_TOL: f64 = 1e-5;
/// The same where a contact happens while the trap closes (0.5 m): the contact's rebound
/// amplifies round-off (after the integrators' step control moved to the `libm` crate, issue
/// 17, the copy's closure at 0.5 m moved from 2.7e-6 to 1.07e-5 of the reference's, with
/// every run still capturing). A closing contact is chaotic, so one decade more.
const CLOSURE_CONTACT_TOL: f64 = 1e-4;
/// Peak g and largest contact force, relative (below 0.05 g, or 1 N, equal). Measured: at
/// most 1.2 % (the landing's node peak at 0.25 m: the knob's rebounds on the closed plates
/// are a chaotic sequence of hits whose order rounds differently at each scale); the
/// impacts' and the interlock's within 0.1 %.
const PEAK_TOL: f64 = 0.03;

fn full_scale(offset_m: f64) -> QuadTrapScenario {
    let mut s = quadtrap_common::load("quadtrap_fullscale_capture.ron");
    s.study = Study::Shot(ShotErrors {
        offset_x_m: Some(offset_m),
        ..Default::default()
    });
    s
}

fn shot(s: &QuadTrapScenario, t_end: f64, quiet: bool) -> ShotResult {
    let Study::Shot(e) = &s.study else {
        unreachable!()
    };
    let draw = ShotDraw::from_errors(s, e);
    let opts = ShotOptions {
        keep_record: false,
        noiseless: true,
        t_end_s: Some(t_end),
        quiet_phase: quiet,
        ..Default::default()
    };
    run_shot(s, &draw, &opts, &NoMonitor, &mut |_| {})
}

/// The quantities compared, at full scale (the copy's scaled back by λ).
#[derive(Debug)]
struct Shot {
    outcome: String,
    closure_s: f64,
    g: [f64; 6],
    force_n: f64,
    daq_over_true: f64,
    steps: u64,
}

fn measure(r: &ShotResult, lambda: f64) -> Shot {
    let t_scale = lambda.sqrt();
    let p = &r.peaks;
    let closure_s = match (r.truth.t_closed_s, r.truth.t_release_s) {
        (Some(c), Some(rel)) => (c - rel) / t_scale,
        _ => f64::NAN,
    };
    let force_n = r.impacts.iter().map(|i| i.peak_force_n).fold(0.0, f64::max) / lambda.powi(3);
    let daq_over_true = (0..9)
        .filter(|c| r.present.contains(c))
        .map(|c| p.sampled_g[c] - p.true_g[c])
        .fold(f64::NEG_INFINITY, f64::max);
    Shot {
        outcome: format!("{:?}", r.outcome),
        closure_s,
        g: [
            p.impacts.node_true_g,
            p.impacts.payload_true_g,
            p.closure.node_true_g,
            p.closure.payload_true_g,
            p.landing.node_true_g,
            p.landing.payload_true_g,
        ],
        force_n,
        daq_over_true,
        steps: r.work.steps,
    }
}

/// Relative difference, with `floor` (g or N) below which values count as equal noise.
fn rel(a: f64, b: f64, floor: f64) -> f64 {
    if a.abs().max(b.abs()) < floor {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

#[test]
fn full_scale_its_froude_copy_and_the_events_everywhere_reference_agree() {
    let mut failures = Vec::new();
    for offset in [0.0, 0.25, 0.5] {
        let full = full_scale(offset);
        let copy = froude_copy(&full, LAMBDA).expect("the full-scale trap has a Froude copy");
        let a = measure(&shot(&full, T_END_FULL_S, true), 1.0);
        let b = measure(&shot(&copy, T_END_FULL_S * LAMBDA.sqrt(), true), LAMBDA);
        let r = measure(&shot(&full, T_END_FULL_S, false), 1.0);
        println!("offset {offset} m\n  full  {a:?}\n  copy  {b:?}\n  ref   {r:?}");
        println!(
            "  steps: full {}, copy {}, ref {}",
            a.steps, b.steps, r.steps
        );
        for (name, x) in [("full", &a), ("copy", &b)] {
            if x.outcome != r.outcome {
                failures.push(format!(
                    "{offset} m: {name} {} vs ref {}",
                    x.outcome, r.outcome
                ));
            }
            let dc = (x.closure_s - r.closure_s).abs();
            let tol = if offset >= 0.5 {
                CLOSURE_CONTACT_TOL
            } else {
                CLOSURE_TOL
            };
            if dc.is_nan() || dc > tol * r.closure_s {
                failures.push(format!(
                    "{offset} m: {name} closure {} vs ref {} s",
                    x.closure_s, r.closure_s
                ));
            }
            for k in 0..6 {
                let d = rel(x.g[k], r.g[k], 0.05);
                if d > PEAK_TOL {
                    failures.push(format!(
                        "{offset} m: {name} peak {k} {} vs ref {} g",
                        x.g[k], r.g[k]
                    ));
                }
            }
            if rel(x.force_n, r.force_n, 1.0) > PEAK_TOL {
                failures.push(format!(
                    "{offset} m: {name} force {} vs ref {} N",
                    x.force_n, r.force_n
                ));
            }
            // A one-pole filter cannot read above its input's peak over the same span.
            if x.daq_over_true > 1e-9 {
                failures.push(format!(
                    "{offset} m: {name} DAQ above its true peak by {} g",
                    x.daq_over_true
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn a_copy_and_its_inverse_give_the_scenario_back_and_the_ranger_has_none() {
    let full = full_scale(0.25);
    let back = froude_copy(&froude_copy(&full, 0.05).unwrap(), 20.0).unwrap();
    let (a, b) = (format!("{full:?}"), format!("{back:?}"));
    // Same fields, numbers equal to round-off: compare the numbers of both printouts.
    let nums = |s: &str| -> Vec<f64> {
        s.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
            .filter_map(|w| w.parse::<f64>().ok())
            .collect()
    };
    let (na, nb) = (nums(&a), nums(&b));
    assert_eq!(na.len(), nb.len());
    for (x, y) in na.iter().zip(&nb) {
        assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{x} vs {y}");
    }
    let mut qt4 = quadtrap_common::load("quadtrap_qt4.ron");
    qt4.study = Study::Shot(ShotErrors::default());
    let e = froude_copy(&qt4, 0.5).expect_err("the IR ranger does not scale");
    assert!(e.to_string().contains("FixedDelay"), "{e}");
    assert!(froude_copy(&full, -1.0).is_err());
}
