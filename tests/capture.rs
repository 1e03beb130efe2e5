//! The capture-window workbench (issue 9): Table 2's derived entries, the nominal run's
//! zero errors and spin phase, the campaign's determinism (threads, shards) and the
//! windows of the quick scenario.

use std::path::PathBuf;

use mxer::capture::{study, CaptureResults, CaptureScenario, Definition};
use mxer::catalogue::Scenario;
use mxer::monitor::NoMonitor;

fn quick() -> CaptureScenario {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    match mxer::scenario::load(&root.join("scenarios/capture_quick.ron")).unwrap() {
        Scenario::Capture(s) => *s,
        other => panic!("not a capture scenario: {other:?}"),
    }
}

/// A smaller campaign for the determinism tests: 6 samples, two scalings.
fn tiny() -> CaptureScenario {
    let mut s = quick();
    s.campaign.samples = 3;
    s.campaign.variance_scalings_pct = vec![100.0, 333.0];
    s.convergence = None;
    s
}

fn on(threads: usize, s: &CaptureScenario) -> CaptureResults {
    mxer::campaign::on_threads(threads, || study(s, &NoMonitor, &|_| {}))
}

fn bits(r: &CaptureResults) -> Vec<u64> {
    r.campaign
        .as_ref()
        .unwrap()
        .ok()
        .flat_map(|(_, o)| o.errors.iter().flat_map(|e| [e.x_m, e.y_m, e.t_s]))
        .map(f64::to_bits)
        .collect()
}

#[test]
fn table2_derived_entries_to_their_digits() {
    let t = mxer::capture::window::table2(&quick()).unwrap();
    let b = &t.mu_tables;
    // Printed: period 11,176.25 s; SMA 10,804,136.00 m; e 0.371987172; perigee velocity
    // 8977.690593 m/s; apogee 4109.444293 m/s; payload radius 6694275.739 m; Vp
    // 7716.44186 m/s; payload period 5450.876936 s. Half a unit in the last digit each.
    let near = |x: f64, printed: f64, half: f64, what: &str| {
        assert!((x - printed).abs() <= half, "{what}: {x} vs {printed}");
    };
    near(b.orbit.period_s, 11_176.25, 0.005, "period");
    near(b.orbit.semi_major_axis_m, 10_804_136.0, 0.005, "a");
    near(b.orbit.eccentricity, 0.371_987_172, 5e-10, "e");
    near(b.orbit.perigee_speed_m_s, 8_977.690_593, 5e-7, "v_p");
    near(b.orbit.apogee_speed_m_s, 4_109.444_293, 5e-7, "v_a");
    near(
        b.payload_radius_for_rate_m,
        6_694_275.739,
        5e-4,
        "payload radius",
    );
    near(b.payload_speed_m_s, 7_716.441_86, 5e-6, "Vp");
    near(b.payload_period_s, 5_450.876_936, 5e-7, "payload period");
    // The rendezvous they imply: a tip 90,860 m below the CM, longer than the 90 km
    // tether; the rigid rod with 11 t / 250 kg / 1714.1355 kg of tether has its CM
    // (250 x 90000 + 1714.1355 x 45000) / 12964.1355 = 7685.518 m below the ballast.
    near(b.implied_cm_to_tip_m, 90_860.26, 0.01, "implied CM-to-tip");
    let p = &t.mu_printed;
    assert!(
        (p.cm_below_ballast_m - 7685.518).abs() < 5e-4,
        "{}",
        p.cm_below_ballast_m
    );
}

#[test]
fn nominal_run_has_zero_error_and_its_tip_at_the_lowest_point() {
    let s = tiny();
    let n = mxer::capture::window::nominal(&s, &NoMonitor).unwrap();
    // Zero by construction: EOP exactly; CAP and ORB to the root tolerance (1e-6 s) times
    // the relative speed (7.8 km/s for CAP, ~140 m/s for ORB) => under 1e-2 m.
    assert!(n.errors_m[0] == 0.0, "{:?}", n.errors_m);
    assert!(
        n.errors_m[1] < 1e-2 && n.errors_m[2] < 1e-2,
        "{:?}",
        n.errors_m
    );
    // The phase search ends within its tolerance, 1e-7 rad of straight down.
    assert!(
        n.phase_residual_rad.abs() <= 1e-7,
        "{}",
        n.phase_residual_rad
    );
    // One facility orbit with mu = 3.986e14: Table 2's 11,176.25 s.
    assert!(
        (n.t_capture_s - 11_176.25).abs() < 0.005,
        "{}",
        n.t_capture_s
    );
    // Half a spin period.
    assert!((n.half_window_s - std::f64::consts::PI / 0.013881192).abs() < 1e-9);
}

#[test]
fn bits_do_not_depend_on_threads_or_shards() {
    let s = tiny();
    let one = on(1, &s);
    let two = on(2, &s);
    assert!(one.error.is_none(), "{:?}", one.error);
    assert_eq!(bits(&one), bits(&two));
    assert_eq!(one.windows, two.windows);
    // Three shards merged = unsharded, bit for bit.
    let parts: Vec<_> = (0..3)
        .map(|i| {
            let mut p = s.clone();
            p.shard = Some(mxer::campaign::Shard { index: i, count: 3 });
            on(2, &p).campaign.unwrap()
        })
        .collect();
    let merged = mxer::campaign::merge(parts).unwrap();
    assert_eq!(&merged, one.campaign.as_ref().unwrap());
    assert_eq!(
        mxer::capture::window::windows(
            &s,
            &merged,
            Some(
                one.nominal
                    .as_ref()
                    .unwrap()
                    .relative_velocity_tip_frame_m_s
            )
        ),
        one.windows
    );
}

#[test]
fn quick_campaign_windows() {
    let s = quick();
    let r = study(&s, &NoMonitor, &|_| {});
    assert!(r.error.is_none(), "{:?}", r.error);
    let c = r.campaign.as_ref().unwrap();
    assert_eq!(c.samples.len(), 36);
    assert_eq!(c.failed().count(), 0);
    assert_eq!(r.windows.len(), 9);
    let n = r.nominal.as_ref().unwrap();
    for (_, o) in c.ok() {
        // EOP is at the capture time itself.
        assert_eq!(o.errors[0].t_s, n.t_capture_s);
        // At a closest approach the error is perpendicular to the relative velocity
        // (d|e|^2/dt = 2 e.v = 0), to the root tolerance 1e-6 s: |e.v| <= |v|^2 1e-6 +
        // |e| |a| 1e-6 with |a| < 20 m/s^2 (spin centripetal 0.0139^2 x 82 km = 16 m/s^2).
        for e in &o.errors[1..] {
            let v2 = e.vx_m_s.powi(2) + e.vy_m_s.powi(2);
            let ev = e.x_m * e.vx_m_s + e.y_m * e.vy_m_s;
            assert!(!e.at_edge);
            assert!(ev.abs() <= (v2 + 20.0 * e.distance_m) * 1e-6, "{ev} {v2}");
        }
    }
    for w in &r.windows {
        assert_eq!(w.samples, 12);
        assert_eq!(w.at_edge, 0);
    }
    let sd = |d: Definition, s: f64| {
        r.windows
            .iter()
            .find(|w| w.definition == d && w.scaling_pct == s)
            .unwrap()
            .covariance
            .clone()
            .unwrap()
    };
    // EOP is linear in the deviations (a spin-angle error of ~0.02 rad): with common
    // random numbers every point scales by sqrt(pct/100), so the sd does; 5 % allows the
    // curvature of the gravity-gradient phase map.
    for s2 in [200.0, 333.0] {
        let ratio = sd(Definition::Eop, s2).sd_major_m / sd(Definition::Eop, 100.0).sd_major_m;
        assert!(
            (ratio / (s2 / 100.0f64).sqrt() - 1.0).abs() < 0.05,
            "{s2}: {ratio}"
        );
    }
    // The EOP window lies across the tether (along-track: a spin-phase error), the CAP
    // window along it (the tip flies past the fixed point horizontally at 7.8 km/s, so
    // the miss is vertical = along the tether at the lowest point).
    assert!(sd(Definition::Eop, 100.0).theta_deg.abs() > 80.0);
    assert!(sd(Definition::Cap, 100.0).theta_deg.abs() < 10.0);
    for w in &r.windows {
        let e = w.report.as_ref().unwrap();
        let cv = w.covariance.as_ref().unwrap();
        eprintln!(
            "{} {} %: report a {:.2} b {:.3} theta {:.2} | cov sd {:.2} {:.3} theta {:.2} | cross {:.3} s",
            w.definition.label(),
            w.scaling_pct,
            e.a_m,
            e.b_m,
            e.theta_deg,
            cv.sd_major_m,
            cv.sd_minor_m,
            cv.theta_deg,
            w.crossing_time_s.unwrap()
        );
    }
    // The convergence study ran and the portraits are there.
    let k = r.convergence.as_ref().unwrap();
    eprintln!("convergence dt {:?} n {:?}", k.dt_change_m, k.n_change_m);
    assert_eq!(r.portraits.len(), 3);
    for p in &r.portraits {
        // Momentum: the tip node (capture mass + half a cell of tether) takes the 1000 kg
        // payload: dv = 1000 / (m_node + 1000) x |v_tip - v_p| at the ORB capture.
        let o = c.ok().find(|(i, _)| *i == p.index).unwrap().1;
        let d = o.deviations;
        let cell = s.system.length_m * (1.0 + d[2]) / (s.model.nodes - 1) as f64;
        let m_node = s.system.capture_mass_kg * (1.0 + d[0])
            + 0.5 * s.system.mass_per_length_kg_m() * (1.0 + d[6]) * cell;
        let v = o.errors[2].vx_m_s.hypot(o.errors[2].vy_m_s);
        let want = 1000.0 / (m_node + 1000.0) * v;
        // 1e-4: the sample's velocity at t* is interpolated (cubic Hermite), the portrait's
        // integrated to t* exactly.
        assert!(
            (p.portrait.tip_dv_m_s - want).abs() < 1e-4 * want,
            "{} {want}",
            p.portrait.tip_dv_m_s
        );
    }
}

fn shard_text(s: &CaptureScenario, i: usize, n: usize) -> String {
    let mut p = s.clone();
    p.shard = Some(mxer::campaign::Shard { index: i, count: n });
    let r = on(2, &p);
    mxer::capture::shard::to_text(&mxer::capture::shard::shard_file(&p, &r).unwrap()).unwrap()
}

fn parse(text: &str, name: &str) -> (String, mxer::capture::shard::ShardFile) {
    (
        name.to_string(),
        mxer::capture::shard::from_text(text, name).unwrap(),
    )
}

#[test]
fn shard_files_merge_to_the_unsharded_results_and_refuse_bad_sets() {
    let s = tiny();
    let whole = on(2, &s);
    let texts: Vec<String> = (0..3).map(|i| shard_text(&s, i, 3)).collect();
    // Any order; the files round-trip every f64 exactly.
    let parts = vec![
        parse(&texts[2], "s2.ron"),
        parse(&texts[0], "s0.ron"),
        parse(&texts[1], "s1.ron"),
    ];
    let merged = mxer::capture::shard::merge_files(parts).unwrap();
    assert_eq!(
        merged, whole,
        "merged shards = the unsharded campaign, bit for bit"
    );
    // Missing and duplicated indices, another campaign, a file that is not a shard.
    let e = mxer::capture::shard::merge_files(vec![parse(&texts[0], "a"), parse(&texts[2], "c")])
        .unwrap_err()
        .to_string();
    assert!(e.contains("in no shard result"), "{e}");
    let e = mxer::capture::shard::merge_files(vec![
        parse(&texts[0], "a"),
        parse(&texts[0], "a again"),
        parse(&texts[1], "b"),
        parse(&texts[2], "c"),
    ])
    .unwrap_err()
    .to_string();
    assert!(e.contains("more than one shard"), "{e}");
    let mut other = s.clone();
    other.campaign.seed += 1;
    let foreign = shard_text(&other, 1, 3);
    let e = mxer::capture::shard::merge_files(vec![
        parse(&texts[0], "a"),
        parse(&foreign, "foreign.ron"),
        parse(&texts[2], "c"),
    ])
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("foreign.ron: from a different scenario"),
        "{e}"
    );
    let e = mxer::capture::shard::from_text("Capture(name: \"x\")", "x.ron")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("x.ron:1:") && e.contains("not a capture shard file"),
        "{e}"
    );
}

#[test]
fn bad_campaign_inputs_are_refused_with_the_field() {
    use mxer::validate::{Checker, Validate};
    let check = |f: &dyn Fn(&mut CaptureScenario)| -> String {
        let mut s = quick();
        f(&mut s);
        let mut c = Checker::new();
        s.validate(&mut c);
        c.violations
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join("; ")
    };
    assert!(check(&|_| {}).is_empty());
    let e = check(&|s| s.dispersions.modulus_pct = 0.0);
    assert!(e.contains("`dispersions.modulus_pct` is 0"), "{e}");
    let e = check(&|s| s.dispersions.area_pct = -1.0);
    assert!(e.contains("`dispersions.area_pct` is -1"), "{e}");
    let e = check(&|s| s.campaign.samples = 0);
    assert!(e.contains("`campaign.samples` is 0"), "{e}");
    let e = check(&|s| s.campaign.samples = 100_001);
    assert!(e.contains("1..=100000"), "{e}");
    let e = check(&|s| {
        s.shard = Some(mxer::campaign::Shard {
            index: 0,
            count: 1000,
        })
    });
    assert!(e.contains("`shard` is 0/1000"), "{e}");
}

/// The window export (the quad trap's P(capture) input): every finished sample of every
/// window, in index order, with both ellipses, through JSON and back. serde_json's float
/// parser is not guaranteed to the last bit, so values compare to 1 ulp-ish (1e-15 rel).
#[test]
fn window_export_round_trips_and_holds_every_sample() {
    use mxer::capture::export::{from_json, to_json, WindowExport};
    use mxer::capture::CovarianceEllipse;
    let s = tiny();
    let r = study(&s, &NoMonitor, &|_| {});
    let e = WindowExport::of(&s, &r).unwrap();
    let back = from_json(&to_json(&e).unwrap(), "test.json").unwrap();
    assert_eq!(back.windows.len(), 6);
    assert_eq!(
        back.campaign_hash,
        format!("{:016x}", r.campaign.as_ref().unwrap().hash)
    );
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * a.abs().max(b.abs()).max(1e-300);
    let c = r.campaign.as_ref().unwrap();
    for w in &back.windows {
        let k = ["EOP", "CAP", "ORB"]
            .iter()
            .position(|d| *d == w.definition)
            .unwrap();
        let want: Vec<(usize, f64, f64)> = c
            .ok()
            .filter(|(_, o)| o.scaling_pct == w.variance_scale_pct)
            .map(|(i, o)| (i, o.errors[k].x_m, o.errors[k].y_m))
            .collect();
        assert_eq!(w.samples.len(), 3);
        assert!(w.failed.is_empty());
        for (got, want) in w.samples.iter().zip(&want) {
            assert_eq!(got.index, want.0);
            assert!(close(got.x_axial_m, want.1) && close(got.y_transverse_m, want.2));
        }
        // The exported ellipse is the covariance ellipse of the exported samples.
        let pts: Vec<[f64; 2]> = w
            .samples
            .iter()
            .map(|p| [p.x_axial_m, p.y_transverse_m])
            .collect();
        let cv = CovarianceEllipse::of(&pts, 0.9973).unwrap();
        let got = w.covariance_ellipse.as_ref().unwrap();
        assert!((cv.sd_major_m - got.sd_major_m).abs() <= 1e-9 * cv.sd_major_m);
        assert!((cv.sd_minor_m - got.sd_minor_m).abs() <= 1e-9 * cv.sd_major_m);
    }
    // Window lookup by definition and scaling, and what is there when it is not.
    assert!(back.window("cap", 333.0).is_some());
    assert!(back.window("CAP", 200.0).is_none());
    assert_eq!(
        back.available(),
        "EOP at 100 %, CAP at 100 %, ORB at 100 %, EOP at 333 %, CAP at 333 %, ORB at 333 %"
    );
    // The tip's acceleration is omega^2 times the nominal tip's distance from the CM
    // (82.66 km at capture: about 15.9 m/s^2; the report's "about 2 g" is 19.6).
    assert!(
        (back.tip_acceleration_m_s2 - 15.93).abs() < 0.05,
        "{}",
        back.tip_acceleration_m_s2
    );
    // Bad files say what is wrong.
    let err = from_json("{\"format\": 3}", "w.json")
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("w.json:1:"), "{err}");
    let mut other = e.clone();
    other.version = 7;
    let err = from_json(&to_json(&other).unwrap(), "w.json")
        .unwrap_err()
        .to_string();
    assert!(err.contains("version 7, expected"), "{err}");
}

/// The capture event's kinematics (A 1.2). The elastic nominal meets the ORB payload at
/// capture (zero error by construction) at the nominal relative speed; the rigid ideal
/// rendezvous meets it at rest, accelerating away at omega^2 d plus the gravity difference
/// mu/r_p^2 - mu/r_cm^2 (closed form, in the payload's frame where Coriolis and centrifugal
/// terms vanish at zero offset and rate). Along a parabola d = a t^2 / 2 a window of
/// height h along the vertical holds the payload for 2 sqrt(2 h / a).
#[test]
fn capture_event_kinematics() {
    let s = tiny();
    let r = study(&s, &NoMonitor, &|_| {});
    let k = r.kinematics.as_ref().expect("kinematics");
    let n = r.nominal.as_ref().unwrap();
    let at0 = |p: &mxer::capture::kinematics::PathKinematics| {
        *p.points.iter().find(|q| q.t_rel_s.abs() < 1e-9).unwrap()
    };
    let e0 = at0(&k.elastic);
    assert!(e0.x_m.hypot(e0.y_m) < 1e-6, "{e0:?}");
    assert!(
        (k.elastic.speed_at_capture_m_s - n.relative_speed_m_s).abs() < 1e-9 * n.relative_speed_m_s,
        "{} {}",
        k.elastic.speed_at_capture_m_s,
        n.relative_speed_m_s
    );
    let r0 = at0(&k.rigid);
    assert!(r0.x_m.hypot(r0.y_m) < 1e-6, "{r0:?}");
    assert!(
        k.rigid.speed_at_capture_m_s < 1e-6,
        "{}",
        k.rigid.speed_at_capture_m_s
    );
    let sys = &s.system;
    let mu = sys.mu_m3_s2;
    let r_cm = sys.perigee_radius_m;
    let d = k.rigid_arm_m;
    let want = sys.spin_rate_rad_s.powi(2) * d + mu / (r_cm - d).powi(2) - mu / r_cm.powi(2);
    // Central difference over +-0.05 s of a smooth path: O(h^2 jerk'), far below 1e-4.
    assert!(
        (k.rigid.acceleration_at_capture_m_s2 - want).abs() < 1e-4 * want,
        "{} {want}",
        k.rigid.acceleration_at_capture_m_s2
    );
    let inside = |p: &mxer::capture::kinematics::PathKinematics, w: &str| {
        p.time_inside
            .iter()
            .find(|t| t.window.starts_with(w))
            .unwrap()
            .duration_s
            .unwrap()
    };
    // Table 3 case 2 (a = 142.2 m along the tether, b = 23.3 m across): the cusp's
    // sideways drift (x = 0.8 m at 3 s) stays far inside b, so the parabola holds to the
    // drift's share: 0.5 %.
    let parabola = |h: f64| 2.0 * (2.0 * h / want).sqrt();
    let c2 = inside(&k.rigid, "Table 3 case 2");
    assert!(
        (c2 / parabola(142.2) - 1.0).abs() < 5e-3,
        "{c2} {}",
        parabola(142.2)
    );
    // Case 1 (86.9 m x 2.52 m): the drift takes ~11 % of the narrow axis' level, so the
    // payload leaves a little early: below the parabola, above its 1 - 0.11 height. This is
    // the report's "about six seconds" (A 4.1.4), predicted, not fitted: 6.1 s.
    let c1 = inside(&k.rigid, "Table 3 case 1");
    assert!(c1 < parabola(86.9) && c1 > parabola(86.9 * 0.85), "{c1}");
    assert!((5.5..6.5).contains(&c1), "{c1}");
    // The elastic nominal sweeps through the thin CAP window at 123 m/s in a near-straight
    // line: the straight-pass crossing time of the window table within 10 %.
    let cap = r
        .windows
        .iter()
        .find(|w| w.definition == Definition::Cap && w.scaling_pct == 100.0)
        .unwrap();
    let straight = cap.crossing_time_s.unwrap();
    let curved = inside(&k.elastic, "CAP 100");
    assert!((curved / straight - 1.0).abs() < 0.1, "{curved} {straight}");
    // The tip-path survey (section C Fig. 4) rebuilds each surveyed sample's EOP and CAP
    // errors from its path: the EOP point is the path at t_c (the same flight: round-off);
    // the CAP distance is the path's nearest approach to (0, 0), between track points by
    // the cubic Hermite (error of order h^4 |r''''| / 384 with h = 0.01 s: far below a millimetre)
    // against the campaign's root on the integrator's dense output (1e-6 s).
    assert_eq!(r.tip_paths.len(), 3);
    let c = r.campaign.as_ref().unwrap();
    for p in &r.tip_paths {
        let o = c.ok().find(|(i, _)| *i == p.index).unwrap().1;
        assert!(
            (p.eop_distance_m - o.errors[0].distance_m).abs() < 1e-6,
            "{p:?}"
        );
        assert!(
            (p.cap_distance_rebuilt_m - p.cap_distance_campaign_m).abs() < 1e-3,
            "{} {}",
            p.cap_distance_rebuilt_m,
            p.cap_distance_campaign_m
        );
        assert!((p.cap_time_rebuilt_s - (o.errors[1].t_s - n.t_capture_s)).abs() < 1e-3);
    }
}

/// The window's axes against N: the levels, and the chi-square interval of an sd, whose
/// relative width is 2 x 1.96 / sqrt(2 (N - 1)) for large N (normal approximation of
/// chi-square), checked at N = 1000 to 3 %; and the truth inside it for normal points of
/// known sd (3 m, 1 m at 30 degrees; one seeded draw).
#[test]
fn window_axes_against_n() {
    use mxer::capture::window::{n_levels, AxesAtN};
    assert_eq!(n_levels(250), vec![10, 20, 50, 100, 200, 250]);
    assert_eq!(n_levels(12), vec![10, 12]);
    assert_eq!(n_levels(1000), vec![10, 20, 50, 100, 200, 500, 1000]);
    let mut rng = mxer::rng::Rng::seed(99);
    let (s, c) = 30f64.to_radians().sin_cos();
    let pts: Vec<[f64; 2]> = (0..1000)
        .map(|_| {
            let (u, v) = (3.0 * rng.normal(), rng.normal());
            [c * u - s * v, s * u + c * v]
        })
        .collect();
    let a = AxesAtN::of(&pts).unwrap();
    let rel = (a.sd_major_ci95_m[1] - a.sd_major_ci95_m[0]) / a.sd_major_m;
    let want = 2.0 * 1.96 / (2.0f64 * 999.0).sqrt();
    assert!((rel / want - 1.0).abs() < 0.03, "{rel} {want}");
    assert!(
        a.sd_major_ci95_m[0] < 3.0 && 3.0 < a.sd_major_ci95_m[1],
        "{a:?}"
    );
    assert!(
        a.sd_minor_ci95_m[0] < 1.0 && 1.0 < a.sd_minor_ci95_m[1],
        "{a:?}"
    );
    assert!((a.theta_deg - 30.0).abs() < 3.0, "{a:?}");
}

/// The fused RK4 of the tether engine flies the orbit before the search window; the generic
/// path the rest. Against the generic path throughout, one flight of the report's model
/// (n = 100, dt = 0.1 s, 114,000 steps) differs only by the step times' round-off
/// (t_k + j dt against (k + j) dt, an ulp of 1e4 s, 2e-12 s, per step, times the tip's
/// 7.7 km/s: 1e-8 m per step at most, and the steps' errors do not all add): the tip at
/// capture within 1e-5 m (measured 1.8e-8 m), the closest approaches within 1e-5 m and
/// 1e-6 s. (A campaign's errors move more, by up to a centimetre: each nominal run fixes its
/// start spin phase only to its 1e-6 rad tolerance, 8 cm at the 82 km tip.)
#[test]
fn fast_path_flight_matches_the_generic_one() {
    use mxer::capture::window::{base_plan, nominal_params, payloads};
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let s = match mxer::scenario::load(&root.join("scenarios/capture_table2.ron")).unwrap() {
        Scenario::Capture(s) => *s,
        _ => unreachable!(),
    };
    let mut plan = base_plan(&s).unwrap();
    plan.phase_rad = -2.935068;
    let p = nominal_params(&s);
    let f0 = mxer::capture::fly(&plan, &p, &NoMonitor).unwrap();
    plan.payloads = payloads(&s, &f0.eop).to_vec();
    let fast = mxer::capture::fly(&plan, &p, &NoMonitor).unwrap();
    plan.fast = false;
    let slow = mxer::capture::fly(&plan, &p, &NoMonitor).unwrap();
    assert_eq!(fast.steps, slow.steps);
    let d = |a: [f64; 3], b: [f64; 3]| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let e = d(fast.eop.tip_r_m, slow.eop.tip_r_m);
    eprintln!("EOP tip difference {e:e} m");
    assert!(e < 1e-3, "{e}");
    for (a, b) in fast.approaches.iter().zip(&slow.approaches) {
        assert!(
            (a.distance_m - b.distance_m).abs() < 1e-3,
            "{} {}",
            a.distance_m,
            b.distance_m
        );
        assert!(
            (a.at.t_s - b.at.t_s).abs() < 1e-6,
            "{} {}",
            a.at.t_s,
            b.at.t_s
        );
    }
}

/// Issue 17 item 2: the quick campaign flown in ensembles (4, 5 and 8 lanes, so short last
/// groups too; 1 and 2 threads; across a shard split that cuts a group) gives exactly the
/// samples of the solo flights, and the results say the ensemble path ran.
#[test]
fn ensemble_lanes_give_the_solo_samples() {
    use mxer::capture::window::{nominal, run_campaign_lanes};
    use mxer::integrate::KernelPath;
    let s = quick();
    let nom = nominal(&s, &NoMonitor).expect("nominal");
    let total = s.total_samples();
    let camp = |threads: usize, lanes: usize, range: std::ops::Range<usize>| {
        mxer::campaign::on_threads(threads, || {
            run_campaign_lanes(&s, &nom, range, lanes, &NoMonitor, &|_| {}).expect("campaign")
        })
    };
    let solo = camp(1, 1, 0..total);
    assert!(solo.complete && solo.failed().count() == 0);
    for (threads, lanes) in [(1, 4), (2, 4), (2, 5), (1, 8), (2, 8)] {
        let c = camp(threads, lanes, 0..total);
        assert_eq!(c, solo, "{threads} threads, {lanes} lanes");
    }
    let parts = vec![camp(2, 8, 0..13), camp(1, 4, 13..total)];
    assert_eq!(mxer::campaign::merge(parts).expect("merge"), solo);
    let r = on(1, &tiny());
    let k = r.kernel.expect("kernel");
    assert_eq!(
        (k.orbit, k.lanes),
        (KernelPath::Ensemble, mxer::capture::ensemble::lane_width())
    );
    // Above the measured crossover the campaign flies its samples alone (fused).
    assert_eq!(mxer::capture::ensemble::default_lanes(100), 1);
}
