//! Design checks recomputed from the report's stated inputs (closed forms computed here, not
//! by the engine), binomial intervals against known values, and the report-section claims.

mod quadtrap_common;

use mxer::quadtrap::design::{self, DesignInputs, Flag};
use mxer::quadtrap::stats::{clopper_pearson, wilson, z_two_sided};
use mxer::quadtrap::Study;
use statrs::distribution::{Beta, ContinuousCDF, Normal};

fn report() -> design::DesignReport {
    let s = quadtrap_common::load("quadtrap_design_checks.ron");
    let Study::DesignChecks(d) = &s.study else {
        panic!("design checks scenario");
    };
    design::run(&s, d)
}

fn line<'a>(r: &'a design::DesignReport, item: &str) -> &'a design::DesignLine {
    r.lines
        .iter()
        .find(|l| l.item.contains(item))
        .unwrap_or_else(|| panic!("no line {item}"))
}

#[test]
fn printed_numbers_recomputed_from_stated_inputs() {
    let r = report();
    let pi = std::f64::consts::PI;
    // τ = 2π sqrt(100/19.8) = 14.1204 s; τ/4 = 3.5301 s (A 4.1.4 prints 14.12 and 3.53).
    let tau = 2.0 * pi * (100.0f64 / 19.8).sqrt();
    let l = line(&r, "pendulum period");
    assert!((l.recomputed - tau).abs() < 1e-12 && l.flag == Flag::Follows);
    assert!((tau - 14.1204).abs() < 1e-4);
    // Euler: π² E I / L² = π² 15e6 17 / 394² = 16,213 lb ("approximately 16 kips").
    let fcr = pi * pi * 15e6 * 17.0 / (394.0f64 * 394.0);
    let l = line(&r, "Euler buckling");
    assert!((l.recomputed - fcr / 1000.0).abs() < 1e-9 && l.flag == Flag::Follows);
    assert!((fcr - 16_213.0).abs() < 1.0, "{fcr}");
    // Safety factor with the printed 4.8 lb: 3378 (> 3000 holds).
    assert!((line(&r, "safety factor Fcr/Tbar").recomputed - fcr / 4.8).abs() < 1e-6);
    // Fundamental of a pinned 0.67 slug bar: (π/L)² sqrt(EI/m'), m' = 0.67/12/394 lb s²/in².
    let m067: f64 = 0.67 / 12.0 / 394.0;
    let f067 = (pi / 394.0).powi(2) * (15e6 * 17.0 / m067).sqrt() / (2.0 * pi);
    let l = line(&r, "0.67 slug bar");
    assert!(
        (l.recomputed * 1000.0 - f067).abs() < 0.01 * f067,
        "{} vs {f067}",
        l.recomputed
    );
    assert!((f067 - 13.6).abs() < 0.1, "{f067}");
    assert_eq!(l.flag, Flag::Differs, "662 kHz does not follow");
    // ... and the printed form without 1/L² gives ~671 kHz: the likely slip.
    let printed_form = pi * (15e6 * 17.0 / m067).sqrt() / (2.0 * pi) / 1000.0;
    assert!((printed_form - 670.7).abs() < 1.0, "{printed_form}");
    assert!(l.note.contains("drops the 1/L²"), "{}", l.note);
    // Time in the window, 2 sqrt(2 x 86.9 / 19.8) = 5.93 s vs "about six seconds".
    let tw = 2.0 * (2.0 * 86.9f64 / 19.8).sqrt();
    let l = line(&r, "time in the capture window");
    assert!((l.recomputed - tw).abs() < 1e-12 && l.flag == Flag::Follows);
    // Tbar: 4.8 lb needs tanθ = 0.08 with the 60 lb block (θ = 4.57°); the 10 m square on
    // 100 m wires has θ0 = asin(394 x 0.0254 / √2 / 100) = 4.06°, Tbar = 4.26 lb.
    let th0 = (394.0 * 0.0254 / std::f64::consts::SQRT_2 / 100.0f64).asin();
    let l = line(&r, "block only");
    assert!((l.recomputed - 60.0 * th0.tan()).abs() < 1e-9);
    assert_eq!(l.flag, Flag::Differs);
    assert!(l.note.contains("4.57"), "{}", l.note);
    // The ADAMS block: 24 x 24 x 2 in of steel = 148 kg; 2 g on it is 2907 N, not 5600 N.
    let m = 24.0 * 24.0 * 2.0 * 0.0254f64.powi(3) * 7850.0;
    let l = line(&r, "ADAMS: 5600 N");
    assert!((l.recomputed - 2.0 * 9.80665 * m).abs() < 1e-9 && l.flag == Flag::Differs);
    // Lanyard: ML³/3 = 8.3333 at L = 10 m, not 120 m.
    assert!((0.025 * 1000.0 / 3.0 - 8.3333f64).abs() < 1e-4);
    assert_eq!(line(&r, "lanyard inertia").flag, Flag::Differs);
    // Plate load: 2500 kg at 19.8 m/s² = 11,128 lb ("approximately 10,000 lb").
    let l = line(&r, "2500 kg payload");
    assert!(
        (l.recomputed - 2500.0 * 19.8 / 4.448_221_615_260_5).abs() < 1e-6
            && l.flag == Flag::Follows
    );
    // Contradictions are flagged as such.
    assert_eq!(line(&r, "titanium yield").flag, Flag::Contradiction);
    assert_eq!(line(&r, "spreader bar mass").flag, Flag::Contradiction);
}

#[test]
fn closure_rows_and_their_gating_checks() {
    let r = report();
    // The full model agrees with the symmetric closing mode where the taut-wire model holds
    // (gravity-only prototype, passive full-scale trap): the engine's own gating checks.
    assert!(!r.checks.checks.is_empty());
    for c in &r.checks.checks {
        assert!(
            c.passed,
            "{} : {} vs {:?} ({})",
            c.name, c.measured, c.rule, c.basis
        );
    }
    let fs = r
        .closure
        .iter()
        .find(|c| c.case == "full scale, 80 lb bars")
        .unwrap();
    // Quarter period with the elliptic correction at the full-scale release angle.
    let k = (fs.release_angle_deg.to_radians() / 2.0).sin();
    assert!(k < 0.04);
    assert!(
        (fs.quarter_period_s
            - 3.530_102 * 2.0 * mxer::quadtrap::closure::ellip_k(k) / std::f64::consts::PI)
            .abs()
            < 1e-3
    );
    // The mechanism closes faster than the report's pendulum: the bars' inertia factor
    // sqrt((m_c + m_b)/(m_c + m_b/2)) = sqrt(140/100) for 60 lb blocks and 80 lb bars.
    let sim = fs.simulated_s.unwrap();
    assert!(
        sim < fs.pendulum_to_interlock_s / 1.15,
        "{sim} vs {}",
        fs.pendulum_to_interlock_s
    );
}

#[test]
fn intervals_match_known_values() {
    let conf = 0.95;
    let z = z_two_sided(conf);
    assert!((z - 1.959_963_984_540_054).abs() < 1e-9);
    // 0 of n and n of n: Clopper-Pearson ends are (α/2)^(1/n) in closed form.
    for n in [1usize, 5, 20, 50] {
        let a = (0.025f64).powf(1.0 / n as f64);
        let (lo, hi) = clopper_pearson(0, n, conf);
        assert!(lo == 0.0 && (hi - (1.0 - a)).abs() < 1e-9, "0/{n}: {hi}");
        let (lo, hi) = clopper_pearson(n, n, conf);
        assert!(hi == 1.0 && (lo - a).abs() < 1e-9, "{n}/{n}: {lo}");
        // Wilson at k = 0: [0, z²/(n + z²)].
        let (wl, wh) = wilson(0, n, conf);
        assert!(wl == 0.0 && (wh - z * z / (n as f64 + z * z)).abs() < 1e-12);
    }
    // A tabulated case: 5 of 20 at 95 %, Clopper-Pearson [0.0866, 0.4910].
    let (lo, hi) = clopper_pearson(5, 20, conf);
    assert!(
        (lo - 0.0866).abs() < 1e-4 && (hi - 0.4910).abs() < 1e-4,
        "{lo} {hi}"
    );
    // Wilson 5/20: centre (5 + z²/2)/(20 + z²), half-width z sqrt(5·15/20 + z²/4)/(20 + z²).
    let c = (5.0 + z * z / 2.0) / (20.0 + z * z);
    let h = z * (5.0 * 15.0 / 20.0 + z * z / 4.0).sqrt() / (20.0 + z * z);
    let (wl, wh) = wilson(5, 20, conf);
    assert!((wl - (c - h)).abs() < 1e-12 && (wh - (c + h)).abs() < 1e-12);
    // Quantiles round-trip: cdf(inverse_cdf(p)) = p.
    let b = Beta::new(6.0, 15.0).unwrap();
    let nrm = Normal::new(0.0, 1.0).unwrap();
    for p in [1e-6, 0.025, 0.3, 0.5, 0.975, 1.0 - 1e-6] {
        assert!((b.cdf(b.inverse_cdf(p)) - p).abs() < 1e-9, "beta {p}");
        assert!((nrm.cdf(nrm.inverse_cdf(p)) - p).abs() < 1e-9, "normal {p}");
    }
}

#[test]
fn design_inputs_default_to_the_report() {
    let d = DesignInputs::default();
    assert_eq!(
        (d.pendulum_length_m, d.tip_acceleration_m_s2),
        (100.0, 19.8)
    );
    assert_eq!(
        (d.printed_tbar_lb, d.bar_weight_lb, d.block_weight_lb),
        (4.8, 80.0, 60.0)
    );
    assert_eq!(
        (d.modulus_psi, d.area_moment_in4, d.bar_length_in),
        (15e6, 17.0, 394.0)
    );
}
