//! The validation matrix of section B Table 2: one test per scenario file, asserting the
//! case's check lines (bounds derived in `src/tether/cases.rs`), and the beating verdict of
//! cases 5b/5c (per-cycle dips, refinement table). Run with `--nocapture` to see the
//! measured figures.
//!
//! Cost (release, one core): case 1 0.05 s, case 2 ~3 s, case 3 ~1.2 s, case 4 ~0.9 s,
//! cases 5a-c ~0.3 s each, case 6 ~1 s, RMA ~1 s, beating studies ~20 s each (ten runs of
//! 5000 s of simulated time at n up to 89).

mod tether_common;

use mxer::monitor::NoMonitor;
use mxer::tether::{beating_study, validate_case, BeatingClass, CaseReport, CheckLine, Rule};

fn show(r: &CaseReport) {
    println!("== {:?} ({})", r.case, r.scenario);
    for f in &r.figures {
        println!("   {:58} {:>14.6e} {}", f.name, f.value, f.unit);
    }
    let line = |c: &CheckLine, tag: &str| {
        let rule = match &c.rule {
            Rule::AtMost => "<=".to_string(),
            Rule::AtLeast => ">=".to_string(),
            Rule::Near { target } => format!("within +-bound of {target}:"),
        };
        println!(
            "   {tag} {} {} = {:.5e} {rule} {:.5e} {} [{}]",
            if c.passed { "PASS" } else { "FAIL" },
            c.name,
            c.measured,
            c.bound,
            c.unit,
            c.basis
        );
    };
    for c in &r.checks {
        line(c, "check");
    }
    for c in &r.claims {
        line(c, "claim");
    }
}

fn case(file: &str) -> CaseReport {
    let s = tether_common::load(file);
    let r = validate_case(&s, &NoMonitor).unwrap_or_else(|e| panic!("{file}: {e}"));
    show(&r);
    assert!(!r.checks.is_empty());
    for c in &r.checks {
        assert!(
            c.passed,
            "{file}: {} = {} (bound {}, {:?})",
            c.name, c.measured, c.bound, c.rule
        );
    }
    assert!(r.passed);
    r
}

/// The measured value of the check whose name starts with `starts`, asserted to lie in
/// [lo, hi]. The bounds here are pinned by the test (from the same maths the engine's check
/// lines cite), so loosening a bound in `cases.rs` cannot make these tests pass silently.
fn pinned(r: &CaseReport, starts: &str, lo: f64, hi: f64) -> f64 {
    let c = r
        .checks
        .iter()
        .chain(&r.claims)
        .find(|c| c.name.starts_with(starts))
        .unwrap_or_else(|| panic!("no check {starts}"));
    assert!(
        (lo..=hi).contains(&c.measured),
        "{starts}: {} outside the pinned [{lo}, {hi}]",
        c.measured
    );
    c.measured
}

/// A named figure of the report.
fn figure(r: &CaseReport, starts: &str) -> f64 {
    r.figures
        .iter()
        .find(|f| f.name.starts_with(starts))
        .unwrap_or_else(|| panic!("no figure {starts}"))
        .value
}

fn claim(r: &CaseReport, starts: &str) -> bool {
    r.claims
        .iter()
        .find(|c| c.name.starts_with(starts))
        .map(|c| c.passed)
        .unwrap_or_else(|| panic!("no claim {starts}"))
}

#[test]
fn case1_string_against_the_wave_equation() {
    let r = case("case1_string.ron");
    assert!(claim(&r, "report: n=100"));
    // SBP(2,1) 3-point: global order 2; SBP(4,2) 5-point: global order 3 (Svard-Nordstrom).
    pinned(&r, "observed order, 3-point", 1.75, 2.25);
    pinned(&r, "observed order, 5-point", 2.7, 3.3);
}

#[test]
fn case2_rma_convergence() {
    let r = case("case2_rma_convergence.ron");
    // The report's "within 0.15 m" is checked, not assumed: our 3-point/113 GPa model gives
    // max |L100 - L150| of about 0.19 m, so the claim does not hold here (see the report).
    // Asserted both ways: the claim fails, and by the margin the refinement order implies
    // (|L100-L150| is 0.38 of |L50-L150| for order 2, checked above, so it cannot be tiny).
    assert!(!claim(&r, "report: 100-node"));
    let d100 = figure(&r, "max |L100 - L150|");
    assert!((0.15..0.3).contains(&d100), "{d100}");
    pinned(&r, "observed spatial order", 1.5, 2.5); // 3-point: 2
    pinned(&r, "observed temporal order", 3.5, 4.5); // RK4: 4
}

#[test]
fn case3_rk4_against_abm4() {
    let r = case("case3_rk4_vs_abm4.ron");
    // Two 4th-order solutions differ by at most the sum of their errors (x1.5 margin).
    pinned(&r, "RK4-ABM4 mid-node difference", 0.0, 1.5);
}

#[test]
fn case4_three_against_five_point() {
    let r = case("case4_3pt_vs_5pt.ron");
    pinned(&r, "3pt-5pt length difference", 0.0, 1.5);
    pinned(&r, "5-pt error estimate / 3-pt", 0.0, 1.0);
}

#[test]
fn case5a_free_free_rotating() {
    let r = case("case5a.ron");
    // Distributed-mass free-free bar: the closed form to 1 % (grid + rotation < 0.5 %).
    pinned(&r, "longitudinal period / closed form", 0.99, 1.01);
    // the report's 13 s cannot be met with the stiffness its 5b figures imply
    assert!(!claim(&r, "report: primary longitudinal period"));
}

/// CALIBRATION, not a prediction: EA = 8.8e5 N was inferred from exactly these two
/// figures of the report (case 5b: 15 s, 8 m peak to peak; see the modulus_source of
/// scenarios/case5b.ron). This test only shows the calibration took; the prediction made
/// with the same EA is `case5c_predicted_from_the_5b_calibration`.
#[test]
fn case5b_symmetric_rotating_reproduces_its_calibration() {
    let r = case("case5b.ron");
    assert!(claim(&r, "report: longitudinal period ~15 s"));
    assert!(claim(&r, "report: 8 m peak to peak"));
    let period = figure(&r, "longitudinal period, measured");
    assert!((14.5..=15.5).contains(&period), "{period}");
    let pp = figure(&r, "length peak-to-peak, measured");
    assert!((7.0..=9.0).contains(&pp), "{pp}");
}

/// PREDICTION from the 5b calibration: case 5c (1000 kg / 500 kg, 0.0004 start strain) with
/// the same EA. Its period and swing were not used to fit anything. Closed forms, computed
/// here: the two-mass spring with the tether's mass lumped by Rayleigh (m_t/3 added to the
/// reduced mass) and the swing 2 |L_steady - L_0| of the section 5.0 steady state against
/// the uniform start.
#[test]
fn case5c_predicted_from_the_5b_calibration() {
    let r = case("case5c.ron");
    let s = tether_common::load("case5c.ron");
    let t = &s.tether;
    let ea = t.youngs_modulus_pa * t.area_m2;
    assert!((ea - 8.8e5).abs() < 1e3, "the EA calibrated on 5b: {ea}");
    // two-mass spring without the tether's mass: 2 pi sqrt(L mu / EA)
    let m_red = 1000.0 * 500.0 / 1500.0;
    let two_mass = 2.0 * std::f64::consts::PI * (t.length_m * m_red / ea).sqrt();
    // the tether (48 kg against a 333 kg reduced mass) lengthens it by ~ sqrt(1 + 48/3/333)
    let predicted = two_mass * (1.0 + t.mass_per_length_kg_m * t.length_m / 3.0 / m_red).sqrt();
    let measured = figure(&r, "longitudinal period, measured");
    // Rayleigh's lumping is good to O((m_t/m)^2) ~ 2e-2 here
    assert!(
        (measured / predicted - 1.0).abs() < 0.02,
        "{measured} vs {predicted}"
    );
    // swing: 2 |L_steady - L_0|, the section 5.0 steady state (closed form, whose ODE and
    // end conditions tests/tether_kepler.rs checks) against the uniform 0.0004 start. The
    // start is within 3 % of the steady mean strain, so the tether's own centripetal load
    // (48 kg) must be in the prediction: the massless two-mass estimate says 0.42 m.
    let w = s.initial.rotation_rate_rad_s;
    let prof = mxer::tether::steady_rotation_profile(
        t.length_m,
        t.mass_per_length_kg_m,
        ea,
        1000.0,
        500.0,
        w,
    )
    .unwrap();
    let pp_pred = 2.0 * (prof.x(t.length_m) - prof.x(0.0) - 1.0004 * t.length_m).abs();
    let pp = figure(&r, "length peak-to-peak, measured");
    // 23 nodes, the swing of a discrete bar: O((pi/22)^2) ~ 2 %
    assert!((pp / pp_pred - 1.0).abs() < 0.03, "{pp} vs {pp_pred}");
    println!("5c predicted: period {predicted:.3} s (measured {measured:.3}), swing {pp_pred:.3} m (measured {pp:.3})");
}

#[test]
fn case6_in_orbit() {
    let r = case("case6.ron");
    // Gravity-gradient excursion of the CM: quadrupole acceleration integrated over an
    // orbit, ~1 km at most for this tether (3 mu (I/M)/r_p^4 T^2).
    pinned(&r, "CM departure from the Kepler orbit", 0.0, 1000.0);
}

#[test]
fn rma_one_orbit() {
    let r = case("rma.ron");
    pinned(&r, "energy drift", 0.0, 1e-6);
    // Inertial and rigid-body-relative formulations agree to round-off (section 1.4's point).
    pinned(&r, "tip, inertial vs rigid-body-relative", 0.0, 0.06);
}

#[test]
fn steady_rotation_has_near_zero_length_oscillation() {
    let r = case("steady_rotation.ron");
    // Against the 7.8 m swing of a uniform start: O(ds^2) residual, L (beta ds)^2 = 1.1 mm.
    pinned(&r, "length oscillation peak-to-peak", 0.0, 1.2e-3);
}

#[test]
fn reeling_spins_up_by_angular_momentum_conservation() {
    let r = case("reel_in_spin_up.ron");
    // Angular momentum conservation: w/w0 = I(l0)/I(l) to 0.5 %.
    pinned(&r, "spin-up ratio", 0.995, 1.005);
}

/// Issue 8 §1: the verdict re-derived from the per-cycle evidence. In the formulations
/// without an odd-even null space (bead-spring, staggered) the swing (7.44 m) dips to about
/// 2 m some 11-12 times in 5000 s, first near t = 376 s, at every resolution: physical. The
/// collocated 3-point scheme adds a numerical effect: its whole-run swing grows with n.
#[test]
fn beating_of_case5b_is_physical_with_a_numerical_odd_even_effect() {
    let s = tether_common::load("case5b.ron");
    let v = beating_study(&s, &NoMonitor).expect("study");
    println!("{}\n{}", v.header, v.verdict);
    for e in &v.evidence {
        println!(" - {e}");
    }
    assert_eq!(v.runs.len(), 10);
    for r in &v.runs {
        println!(
            "   {:45} median {:.3} min {:.3} whole {:.2} dips {:2} first {:?} q {:.1} compat {:.1e}",
            r.label,
            r.median_swing_m,
            r.min_swing_m,
            r.whole_run_swing_m,
            r.dips.len(),
            r.dips.first().map(|d| d.t_s),
            r.transverse_peak_m,
            r.compatibility_max
        );
    }
    assert_eq!(v.class, BeatingClass::Physical, "{}", v.verdict);
    assert!(v.physical && v.verdict.starts_with("physical"));
    assert!(v.header.contains("numerical odd-even"), "{}", v.header);
    // every bead-spring and staggered run: ~7.4 m median swing, dips to ~2 m, first within
    // one cycle of t = 376 s (the independent measurement: ~360 s), 8-16 dips
    for r in &v.runs[0..5] {
        assert!(
            (r.median_swing_m - 7.42).abs() < 0.05,
            "{}: {}",
            r.label,
            r.median_swing_m
        );
        let d = r.dips.first().expect("dips");
        assert!(
            (d.t_s - 376.0).abs() < 16.0,
            "{}: first dip {}",
            r.label,
            d.t_s
        );
        assert!(
            (1.5..3.0).contains(&d.min_swing_m),
            "{}: {}",
            r.label,
            d.min_swing_m
        );
        assert!(
            (8..=16).contains(&r.dips.len()),
            "{}: {}",
            r.label,
            r.dips.len()
        );
        // the swing goes into the transverse bursts (34 m at the quarter node)
        assert!(
            (25.0..45.0).contains(&d.transverse_m),
            "{}: {}",
            r.label,
            d.transverse_m
        );
        assert!(r.max_swing_m < 7.5);
    }
    // collocated 3-point: the whole-run swing grows under refinement (odd-even decoupling)
    let col: Vec<f64> = v.runs[5..9].iter().map(|r| r.whole_run_swing_m).collect();
    assert!(col[0] > 20.0 && col[3] > 2.0 * col[0], "{col:?}");
    for r in &v.runs {
        // undamped: every run conserves its discrete energy (RK4 defect only)
        assert!(
            r.energy_drift_rel < 1e-8,
            "{}: {}",
            r.label,
            r.energy_drift_rel
        );
    }
}

/// Case 5c: the swing (0.30 m) never dips in any model: verdict and header both "none".
#[test]
fn beating_of_case5c_is_none_and_the_header_agrees() {
    let s = tether_common::load("case5c.ron");
    let v = beating_study(&s, &NoMonitor).expect("study");
    println!("{}\n{}", v.header, v.verdict);
    for e in &v.evidence {
        println!(" - {e}");
    }
    assert_eq!(v.class, BeatingClass::None, "{}", v.verdict);
    assert!(!v.physical);
    assert!(v.verdict.starts_with("none") && v.header.starts_with("none"));
    for r in &v.runs {
        assert!(r.dips.is_empty(), "{}", r.label);
        assert!(
            (r.median_swing_m - 0.30).abs() < 0.01,
            "{}: {}",
            r.label,
            r.median_swing_m
        );
    }
}
