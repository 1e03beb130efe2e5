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
        ideal_release_s: Some(ideal_release(s).expect("the empty trap closes").0),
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
    let r = mxer::catalogue::run(&s, &NoMonitor);
    let mxer::catalogue::Results::QuadTrap(r) = r else {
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
    // ...and what makes the peaks: every impact-window peak is a boom (or knob) contact,
    // every closure-window peak the interlock (the windows used to run on to the second
    // half-side's interlock and took the first one's ~60 g as an impact's).
    for (i, x) in se.campaign.ok() {
        if let Some(c) = &x.impact_cause {
            assert!(
                c.source.contains(" on "),
                "shot {i}: impact peak from {}",
                c.source
            );
        }
        if let Some(c) = &x.closure_cause {
            assert!(
                c.source == "interlock",
                "shot {i}: closure peak from {}",
                c.source
            );
        }
    }
    // Disagreement: the largest DAQ impact peak is about twice the report's 6-7 g, and the
    // interlock's (~60 g, a dashpot-like stop of ~4.5 kg from ~1.7 m/s) ten times it, where
    // the report sees the final closing as "not as distinct" (5.8.3.3.1).
    let mx = se.peak_node_impacts_sampled_g.max;
    assert!((7.0..25.0).contains(&mx), "largest {mx} g");
    assert!(se.peak_node_closure_g.median > 5.0 * med);
    // A prediction not calibrated on the peaks: rescaled for the boom's bending compliance
    // (3EI/s³ from 6061-T6's modulus and the boom's estimated 1/2 in x 0.6 m, chosen for the
    // geometry before the peaks were looked at), the largest impact peak is of the report's
    // "up to 6-7 g": within a factor 2 of 6.5 g (a first-order spring-mass estimate).
    let fx = se.peak_node_impacts_flex_g.max;
    assert!((3.25..13.0).contains(&fx), "flex-boom estimate {fx} g");
    // The rigid boom's contact forces bend it past yield in most shots (the report saw "some
    // degree of plastic deformation"): the rigid boom is the model's stiffest assumption.
    assert!(se.boom_yielded.rate > 0.5, "{:?}", se.boom_yielded);
    // The detector's first impact on the DAQ traces is each shot's true first impact, within
    // one DAQ sample (see stages_on_the_traces_match_the_true_events).
    for (i, x) in se.campaign.ok() {
        if let Some(t) = x.t_first_impact_s {
            let f = x.stages_found[1].unwrap_or(f64::NAN);
            assert!((f - t).abs() <= 0.002 + 1e-9, "shot {i}: {f} vs {t}");
        }
    }
    // First impact 0.26-0.31 s after release, second within 50 ms of it (the closing swing).
    let f = &se.first_impact_after_release_s;
    assert!(f.min > 0.2 && f.max < 0.35, "{f:?}");
}

/// The stages found on the DAQ traces alone (A 5.8.3.3.1) against the model's own event
/// times. The detector marks the sample before the first jump of the asymmetric readings,
/// so a hit at t_true is marked in (t_true − 1 sample, t_true]: within one DAQ sample (2 ms at
/// 500 Hz) either way. The release shows after the solenoid's release once the
/// 200 Hz sensor has passed a 0.3 g drop: within 3 samples after. Before the fix the wires'
/// snap after release (symmetric, 0.3-0.4 g per sample) was taken for case 1's first impact
/// (0.780 s against 0.971 s).
#[test]
fn stages_on_the_traces_match_the_true_events() {
    let dt = 1.0 / 500.0;
    let mut cases = vec![case1()];
    let s2 = quadtrap_common::load("quadtrap_case2.ron");
    let e2 = match &s2.study {
        mxer::quadtrap::Study::Shot(e) => e.clone(),
        _ => panic!("case 2 is a shot"),
    };
    cases.push((s2, e2));
    for (s, e) in &cases {
        let d = ShotDraw::from_errors(s, e);
        let o = ShotOptions {
            t_end_s: Some(3.0),
            ideal_release_s: Some(ideal_release(s).expect("the empty trap closes").0),
            ..Default::default()
        };
        let r = run_shot(s, &d, &o, &NoMonitor, &mut |_| {});
        let t_hit = r.impacts[0].t_s;
        let t_rel = r.truth.t_release_s.unwrap();
        let st = &r.stages;
        let f = st.first_impact.expect("a first impact on the traces");
        assert!(
            (f - t_hit).abs() <= dt + 1e-9,
            "{}: first impact {f} vs {t_hit}",
            s.name
        );
        let rl = st.release.expect("a release on the traces");
        assert!(
            rl >= t_rel && rl <= t_rel + 3.0 * dt,
            "{}: release {rl} vs {t_rel}",
            s.name
        );
        // The second event is a later boom hit, after the first and before closure.
        let sec = st.second_impact.expect("a later impact");
        assert!(
            sec > f + 0.01 && sec < r.truth.t_closed_s.unwrap(),
            "{st:?}"
        );
        assert!(
            r.impacts
                .iter()
                .any(|i| (i.t_s - sec).abs() <= dt + 1e-9 && i.t_s > t_hit),
            "second mark {sec} matches no true impact: {:?}",
            r.impacts.iter().map(|i| i.t_s).collect::<Vec<_>>()
        );
    }
}
