//! Impacts, contact releases and the interlock located by the shared event location
//! (`integrate_events`: roots on the adaptive integrator's dense output), and what halving the
//! tolerance does to them and to the peak g.

mod quadtrap_common;

use mxer::monitor::NoMonitor;
use mxer::quadtrap::shot::{ideal_release, run_shot, ShotDraw, ShotOptions, EVENT_T_TOL_S};
use mxer::quadtrap::{QuadTrapScenario, ShotErrors, ShotResult};

fn case1() -> (QuadTrapScenario, ShotErrors) {
    let s = quadtrap_common::load("quadtrap_case1.ron");
    let e = ShotErrors {
        offset_x_m: Some(-0.05),
        offset_y_m: Some(-0.16),
        ..Default::default()
    };
    (s, e)
}

fn shot(s: &QuadTrapScenario, e: &ShotErrors, scale: f64) -> ShotResult {
    let d = ShotDraw::from_errors(s, e);
    let o = ShotOptions {
        tolerance_scale: scale,
        noiseless: true,
        t_end_s: Some(3.0),
        ideal_release_s: Some(ideal_release(s).0),
        ..Default::default()
    };
    run_shot(s, &d, &o, &NoMonitor, &mut |_| {})
}

#[test]
fn impacts_and_releases_are_located_as_events() {
    let (s, e) = case1();
    let r = shot(&s, &e, 1.0);
    assert!(r.failure.is_none(), "{:?}", r.failure);
    assert!(r.work.events > 0);
    // Every contact before the quiet phase (release + 1 s) starts and ends at a located event.
    let t_quiet = r.truth.t_release_s.unwrap() + 1.0;
    let early: Vec<_> = r.impacts.iter().filter(|i| i.t_end_s < t_quiet).collect();
    assert!(early.len() >= 2);
    for i in &early {
        assert!(
            i.onset_event && i.release_event,
            "{} / {} at {}: onset {} release {}",
            i.trap_part,
            i.payload_part,
            i.t_s,
            i.onset_event,
            i.release_event
        );
        assert!(i.t_end_s > i.t_s);
    }
    // Case 1 of A 5.8.3.3.1: bar 3 first, then bar 2 (the knob; the boom meets plate 3 between).
    let bars: Vec<&str> = r
        .impacts
        .iter()
        .filter(|i| i.trap_part.starts_with("bar"))
        .map(|i| i.trap_part.as_str())
        .collect();
    assert_eq!(&bars[..2], &["bar 3", "bar 2"]);
}

#[test]
fn peak_g_and_impact_times_hold_when_the_tolerance_halves() {
    let (s, e) = case1();
    let r: Vec<ShotResult> = [1.0, 0.5, 0.25].iter().map(|&k| shot(&s, &e, k)).collect();
    for x in &r {
        assert!(x.failure.is_none(), "{:?}", x.failure);
        assert_eq!(x.outcome, r[0].outcome);
        assert_eq!(x.impacts[0].trap_part, "bar 3");
    }
    let bar2 = |x: &ShotResult| {
        x.impacts
            .iter()
            .find(|i| i.trap_part == "bar 2")
            .map(|i| i.t_s)
            .unwrap()
    };
    let series: Vec<(&str, Vec<f64>)> = vec![
        (
            "first impact (bar 3) s",
            r.iter().map(|x| x.impacts[0].t_s).collect(),
        ),
        (
            "release of bar 3 s",
            r.iter().map(|x| x.impacts[0].t_end_s).collect(),
        ),
        ("bar 2 impact s", r.iter().map(bar2).collect()),
        (
            "closure s",
            r.iter().map(|x| x.truth.t_closed_s.unwrap()).collect(),
        ),
        (
            "impact peak g",
            r.iter().map(|x| x.peaks.impacts.node_true_g).collect(),
        ),
        (
            "interlock peak g",
            r.iter().map(|x| x.peaks.closure.node_true_g).collect(),
        ),
        (
            "payload impact peak g",
            r.iter().map(|x| x.peaks.impacts.payload_true_g).collect(),
        ),
    ];
    for (name, v) in &series {
        println!(
            "{name:<24} tol x1 {:.9}  x1/2 {:.9}  x1/4 {:.9}   |Δ| {:.3e} then {:.3e}",
            v[0],
            v[1],
            v[2],
            (v[0] - v[1]).abs(),
            (v[1] - v[2]).abs()
        );
    }
    // Times: a hit is located to EVENT_T_TOL_S on the interpolant, plus the state error over
    // the approach speed (rtol 1e-7 on ~1 m at ~1-2 m/s: ~1e-7 s), amplified through the
    // wires' slack-and-snap after release: bounded by 1e-5 s, far below a DAQ sample (2 ms).
    for (name, v) in series.iter().filter(|(n, _)| n.ends_with(" s")) {
        let (d1, d2) = ((v[0] - v[1]).abs(), (v[1] - v[2]).abs());
        assert!(
            d1 < 1e-5 && d2 < 1e-5,
            "{name}: {v:?} (event tolerance {EVENT_T_TOL_S} s)"
        );
    }
    // Peaks: the true peaks are parabola-refined maxima over the accepted steps, whose
    // spacing the tolerance sets (O(h^3) refinement error): the trap's within 1 % of the
    // finest. The payload's is a sub-g reading of the hit passed through the boom's joint,
    // resolved on the same steps but 90 times smaller than the trap's: within 2 %.
    for (name, v) in series.iter().filter(|(n, _)| n.ends_with(" g")) {
        let rel = if name.starts_with("payload") {
            0.02
        } else {
            0.01
        };
        let (d1, d2) = ((v[0] - v[1]).abs(), (v[1] - v[2]).abs());
        assert!(d1 < rel * v[2] && d2 < rel * v[2], "{name}: {v:?}");
    }
}

/// QT2 (A 5.8.2 Table 11: 10+ instrumented shots) on the model, against what the report
/// states. The seed fixes the draws, so the counts are exact; the intervals are the closed
/// forms of `stats`. Agreement and disagreement are both asserted, so a change of the model
/// that moves either shows up here.
#[test]
fn qt2_series_against_the_report() {
    let s = mxer::scenario::load(
        &std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenarios/quadtrap_qt2.ron"),
    )
    .unwrap();
    let r = mxer::registry::run(&s, &NoMonitor);
    let mxer::registry::Results::QuadTrap(r) = r else {
        panic!("a quad-trap result")
    };
    let se = r.series.as_ref().expect("a series");
    assert!(se.unfinished.is_empty(), "{:?}", se.unfinished);
    assert_eq!((se.capture.successes, se.capture.trials), (7, 12));
    // Wilson at 95 %: centre (k + z²/2)/(n + z²), z = 1.959964.
    let z2 = 1.959964f64.powi(2);
    let c = (7.0 + z2 / 2.0) / (12.0 + z2);
    let h = 1.959964 * (7.0 * 5.0 / 12.0 + z2 / 4.0).sqrt() / (12.0 + z2);
    assert!((se.capture.wilson.0 - (c - h)).abs() < 1e-6);
    assert!((se.capture.wilson.1 - (c + h)).abs() < 1e-6);
    // The report's "> 75 %" (QT1) lies inside the 12-shot interval: the series cannot tell.
    assert!(se.capture.wilson.0 < 0.75 && 0.75 < se.capture.wilson.1);
    // Agreement: the payload feels the hits much less than the trap (median ratio < 1/2).
    let ratio = se.peak_payload_impacts_g.median / se.peak_node_impacts_sampled_g.median;
    assert!(ratio < 0.5, "payload/trap {ratio}");
    // The median DAQ trap peak at impacts is of the report's 6-7 g order...
    let med = se.peak_node_impacts_sampled_g.median;
    assert!((3.0..15.0).contains(&med), "median {med} g");
    // ...but the largest is several times it: disagreement (the contact laws are estimates).
    assert!(se.peak_node_impacts_sampled_g.max > 20.0);
    // First impact 0.26-0.31 s after release, second within 50 ms of it (the closing swing).
    let f = &se.first_impact_after_release_s;
    assert!(f.min > 0.2 && f.max < 0.35, "{f:?}");
}
