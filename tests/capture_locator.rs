//! Issue 15 item 4: capture's closest approaches found by the shared event locator
//! (`integrate::Locator`, roots by `signal::find_root`) and the start phase by the same
//! root finder give the same windows as the hand-rolled Illinois loops did, within each
//! window's own tolerance. The reference is the quick campaign's export as the Illinois
//! build wrote it (`tests/data/capture_quick.before_locator.window.json`, a copy of
//! `scenarios/windows/capture_quick.window.json` before the change).

use std::path::PathBuf;

use mxer::capture::export::read_window_export;
use mxer::capture::{study, CaptureScenario, Definition};
use mxer::catalogue::Scenario;
use mxer::monitor::NoMonitor;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn quick() -> CaptureScenario {
    match mxer::scenario::load(&root().join("scenarios/capture_quick.ron")).unwrap() {
        Scenario::Capture(s) => *s,
        other => panic!("not a capture scenario: {other:?}"),
    }
}

#[test]
fn quick_campaign_points_match_the_illinois_build() {
    let s = quick();
    let before =
        read_window_export(&root().join("tests/data/capture_quick.before_locator.window.json"))
            .unwrap();
    let r = study(&s, &NoMonitor, &|_| {});
    assert!(r.error.is_none(), "{:?}", r.error);
    let c = r.campaign.as_ref().unwrap();
    let t_tol = s.search.t_tol_s;
    // The start phase: both builds stop at a residual <= phase_tol, so the nominal phases
    // differ by <= 2 phase_tol and the nominal tip (radius R about the CM) by 2 phase_tol R.
    let n = r.nominal.as_ref().unwrap();
    let (tip, cm) = (n.at_capture.tip_r_m, n.at_capture.cm_r_m);
    let radius = ((tip[0] - cm[0]).powi(2) + (tip[1] - cm[1]).powi(2)).sqrt();
    let phase_term = 2.0 * s.search.phase_tol_rad * radius;
    // The nominal run's own errors: its payloads pass through its own tip, so each closest
    // approach is zero up to the location tolerance: the locator's root lies within t_tol of
    // the true minimum, where the distance grows as |v_tip - v_payload| |dt|, and |v_tip| plus
    // the payload's speed bounds that relative speed.
    let v_tip = n.at_capture.tip_v_m_s;
    let v_tip = (v_tip[0].powi(2) + v_tip[1].powi(2) + v_tip[2].powi(2)).sqrt();
    let nominal_bound = (v_tip + n.payload_speed_m_s) * t_tol;
    for (k, e) in n.errors_m.iter().enumerate() {
        assert!(
            e.abs() <= nominal_bound,
            "nominal error {k}: {e} m against (|v_tip| + |v_payload|) t_tol = {nominal_bound} m"
        );
    }
    for w in &before.windows {
        let k = match w.definition.as_str() {
            "EOP" => 0,
            "CAP" => 1,
            _ => 2,
        };
        let def = [Definition::Eop, Definition::Cap, Definition::Orb][k];
        let sd = r
            .windows
            .iter()
            .find(|x| x.definition == def && x.scaling_pct == w.variance_scale_pct)
            .and_then(|x| x.covariance.clone())
            .unwrap();
        let (mut worst, mut worst_dt) = (0.0f64, 0.0f64);
        for b in &w.samples {
            let o = &c.ok().find(|(i, _)| *i == b.index).unwrap().1.errors[k];
            let d = (o.x_m - b.x_axial_m).hypot(o.y_m - b.y_transverse_m);
            let dt = (o.t_s - b.time_s).abs();
            // Both roots lie in [t*, t* + t_tol] (Illinois: its f >= 0 end; the locator:
            // the end past the minimum), so they differ by <= t_tol (+ round-off of t), plus
            // the move of t* itself with the start phase (<= phase term / |v|); the point
            // moves by |v| dt with v its rate (the tip's velocity against the payload).
            let v = o.vx_m_s.hypot(o.vy_m_s);
            let dt_bound = t_tol + phase_term / v + 4.0 * f64::EPSILON * o.t_s;
            assert!(
                k == 0 || dt <= dt_bound,
                "{}: dt {dt} > {dt_bound}",
                w.definition
            );
            let bound = v * dt + phase_term;
            assert!(
                d <= bound,
                "{} sample {}: {d} m > {bound} m",
                w.definition,
                b.index
            );
            worst = worst.max(d);
            worst_dt = worst_dt.max(dt);
        }
        eprintln!(
            "{} {} %: max |dx| {:.3e} m (sd minor {:.3} m, phase term {:.3e} m), max |dt| {:.3e} s",
            w.definition, w.variance_scale_pct, worst, sd.sd_minor_m, phase_term, worst_dt
        );
        // and the windows are the same at their own scale: a hundredth of the minor sd
        assert!(worst <= 1e-2 * sd.sd_minor_m, "{}: {worst} m", w.definition);
    }
}
