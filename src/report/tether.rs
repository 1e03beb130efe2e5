//! Tether runs as text: the parameters that matter, the run summary, and the validation
//! case's pass/fail lines with measured figure and bound.

use std::fmt::Write;

use super::{check_line, sig};
use crate::tether::TetherResults;

/// The orbit set-up block: Table 3's derived entries (printed, with the printed mu, with
/// the mu that reproduces them), the rigid rendezvous, the elastic tip, the claims.
fn orbit_setup(o: &mut String, g: &crate::tether::OrbitSetup) {
    let p = &g.printed;
    let (a, b) = (&g.mu_printed, &g.mu_tables);
    let _ = writeln!(
        o,
        "\n== Orbit set-up (section B Table 3 = section C Table 2), run with mu {:e} ==",
        g.scenario_mu_m3_s2
    );
    let _ = writeln!(
        o,
        "{:<36} {:>18} {:>18} {:>18}",
        "", "printed", "mu 3.986e14", "mu 3.9860044e14"
    );
    let row = |o: &mut String, name: &str, pr: f64, x: f64, y: f64, dec: usize| {
        let _ = writeln!(o, "{name:<36} {pr:>18.dec$} {x:>18.dec$} {y:>18.dec$}");
    };
    row(
        o,
        "time for one orbit, s",
        p.period_s,
        a.orbit.period_s,
        b.orbit.period_s,
        2,
    );
    row(
        o,
        "semi-major axis, m",
        p.semi_major_axis_m,
        a.orbit.semi_major_axis_m,
        b.orbit.semi_major_axis_m,
        2,
    );
    row(
        o,
        "eccentricity",
        p.eccentricity,
        a.orbit.eccentricity,
        b.orbit.eccentricity,
        9,
    );
    row(
        o,
        "perigee speed, m/s",
        p.perigee_speed_m_s,
        a.orbit.perigee_speed_m_s,
        b.orbit.perigee_speed_m_s,
        6,
    );
    row(
        o,
        "apogee speed, m/s",
        p.apogee_speed_m_s,
        a.orbit.apogee_speed_m_s,
        b.orbit.apogee_speed_m_s,
        6,
    );
    row(
        o,
        "payload orbit radius for omega, m",
        p.payload_radius_m,
        a.payload_radius_for_rate_m,
        b.payload_radius_for_rate_m,
        3,
    );
    row(
        o,
        "payload speed, m/s",
        p.payload_speed_m_s,
        a.payload_speed_m_s,
        b.payload_speed_m_s,
        5,
    );
    row(
        o,
        "payload orbit period, s",
        p.payload_period_s,
        a.payload_period_s,
        b.payload_period_s,
        6,
    );
    let _ = writeln!(o, "rigid-tether rendezvous at perigee (mu 3.9860044e14):");
    let _ = writeln!(
        o,
        "  tip below the CM implied by omega and the payload orbit {} m",
        sig(b.implied_cm_to_tip_m)
    );
    let _ = writeln!(
        o,
        "  rigid rod: CM {} m below the ballast, tip {} m below the CM",
        sig(b.cm_below_ballast_m),
        sig(b.cm_to_tip_m)
    );
    let _ = writeln!(o, "  rigid tip radius {:.3} m, speed {:.6} m/s; circular speed there {:.6} m/s (mismatch {} m/s)", b.tip_radius_m, b.tip_speed_m_s, b.circular_speed_at_tip_m_s, sig(b.speed_mismatch_m_s));
    let _ = writeln!(
        o,
        "  spin rate for an exact rigid rendezvous at that radius {:.9} rad/s",
        b.rate_for_rendezvous_rad_s
    );
    let _ = writeln!(
        o,
        "elastic initial state (the run's, mu {:e}):",
        g.scenario_mu_m3_s2
    );
    let _ = writeln!(
        o,
        "  tip {} m below the CM ({} m of stretch), radius {:.3} m, speed {:.6} m/s",
        sig(g.elastic_cm_to_tip_m),
        sig(g.elastic_stretch_below_cm_m),
        g.elastic_tip_radius_m,
        g.elastic_tip_speed_m_s
    );
    let _ = writeln!(
        o,
        "  payload orbit for the run's rate: radius {:.3} m, speed {:.6} m/s",
        g.payload_radius_m, g.payload_speed_m_s
    );
    // The claims are the report's MXER facility's (Table 3 / section C Table 2: its orbit
    // and payload); a tether on another orbit has no payload to meet (issue 18 item 8: case
    // 6 printed "tip radius − payload radius 132,168 m").
    let k = &g.mu_printed.orbit;
    if k.perigee_radius_m != p.perigee_radius_m || k.apogee_radius_m != p.apogee_radius_m {
        let _ = writeln!(
            o,
            "report's rendezvous claims: not shown (they are about the report's facility orbit, \
             perigee {:.0} m, apogee {:.0} m, and its payload; this scenario's orbit is another)",
            p.perigee_radius_m, p.apogee_radius_m
        );
        return;
    }
    let _ = writeln!(o, "report's claims (checked, not gating):");
    for ch in &g.claims {
        let _ = writeln!(
            o,
            "  {}",
            check_line(ch)
                .replacen("PASS", "holds", 1)
                .replacen("FAIL", "fails", 1)
        );
    }
    let _ = writeln!(o, "why: {}", g.explanation);
}

/// The beating study: header and verdict (agreeing), the refinement table, the dips of
/// every run, the raw per-cycle swing of the coarsest runs, the evidence.
fn beating(o: &mut String, b: &crate::tether::BeatingVerdict) {
    let _ = writeln!(o, "\n== Beating (cases 5b/5c): {} ==", b.header);
    let _ = writeln!(o, "verdict: {}", b.verdict);
    let _ = writeln!(o, "dip: {}", b.dip_criterion);
    let _ = writeln!(
        o,
        "{:<44} {:>7} {:>7} {:>7} {:>8} {:>5} {:>6} {:>7} {:>8} {:>8}",
        "run", "median", "min", "max", "whole", "dips", "cycles", "1st dip", "transv.", "compat."
    );
    let _ = writeln!(
        o,
        "{:<44} {:>7} {:>7} {:>7} {:>8} {:>5} {:>6} {:>7} {:>8} {:>8}",
        "", "swing m", "m", "m", "run m", "", "below", "t s", "peak m", "resid."
    );
    for r in &b.runs {
        let _ = writeln!(
            o,
            "{:<44} {:>7.3} {:>7.3} {:>7.2} {:>8.2} {:>5} {:>6} {:>7} {:>8.2} {:>8.1e}",
            r.label,
            r.median_swing_m,
            r.min_swing_m,
            r.max_swing_m,
            r.whole_run_swing_m,
            r.dips.len(),
            r.dip_cycles,
            r.dips
                .first()
                .map_or("-".to_string(), |d| format!("{:.0}", d.t_s)),
            r.transverse_peak_m,
            r.compatibility_max
        );
    }
    let _ = writeln!(o, "dips per run (t s: deepest swing m / cycles below):");
    for r in &b.runs {
        let v: Vec<String> = r
            .dips
            .iter()
            .map(|d| format!("{:.0}: {:.2}/{}", d.t_s, d.min_swing_m, d.cycles))
            .collect();
        let _ = writeln!(
            o,
            "  {}: {}",
            r.label,
            if v.is_empty() {
                "none".to_string()
            } else {
                v.join(", ")
            }
        );
    }
    for k in [0usize, 5] {
        if let Some(r) = b.runs.get(k) {
            let v: Vec<String> = r
                .cycles
                .iter()
                .take(60)
                .map(|c| format!("{:.2}", c.swing_m))
                .collect();
            let _ = writeln!(
                o,
                "per-cycle swing, first 60 cycles, {} (m): {}",
                r.label,
                v.join(" ")
            );
        }
    }
    let _ = writeln!(o, "evidence:");
    for e in &b.evidence {
        let _ = writeln!(o, "  - {e}");
    }
}

pub fn tether_table(r: &TetherResults) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "Tether: {}", r.name);
    let c = &r.cfl;
    let _ = writeln!(
        o,
        "wave speed {} m/s, Δs {} m, Δs/c {} s, dt {} s, stable explicit dt {}{}",
        sig(c.wave_speed_m_s),
        sig(c.ds_m),
        sig(c.courant_dt_s),
        sig(c.dt_s),
        c.stable_dt_s
            .map_or("n/a (adaptive/implicit)".into(), |d| format!(
                "{} s",
                sig(d)
            )),
        if c.exceeds {
            "  WARNING: dt exceeds the explicit stability bound"
        } else {
            ""
        }
    );
    if let Some(g) = &r.orbit_setup {
        orbit_setup(&mut o, g);
    }
    if let Some(s) = &r.summary {
        let _ = writeln!(o, "\n== Run ==");
        let _ = writeln!(
            o,
            "{:?} {:?}-point, {} nodes, {:?}: reached t = {} s{}",
            s.formulation,
            s.stencil,
            s.nodes,
            s.method,
            sig(s.t_end_s),
            if s.cancelled { " (cancelled)" } else { "" }
        );
        let st = &s.stats;
        let _ = writeln!(
            o,
            "steps {} (rejected {}), rhs evaluations {}, Jacobians {}, LU {}",
            st.steps, st.rejected, st.rhs_evals, st.jacobian_evals, st.lu_factorizations
        );
        let _ = writeln!(
            o,
            "path {} on {}{}",
            st.path,
            st.isa,
            match &s.not_fast {
                Some(w) => format!(" (fused RK4 not taken: {w})"),
                None => String::new(),
            }
        );
        let _ = writeln!(o, "energy drift (relative) {}", sig(s.energy_drift_rel));
        let _ = writeln!(
            o,
            "angular momentum drift (relative) {}",
            sig(s.angular_momentum_drift_rel)
        );
        let _ = writeln!(
            o,
            "stretched length {} .. {} m",
            sig(s.min_length_m),
            sig(s.max_length_m)
        );
        let f = &s.final_;
        let _ = writeln!(
            o,
            "tip at end: r = ({}, {}, {}) m, v = ({}, {}, {}) m/s",
            sig(f.tip_position_m[0]),
            sig(f.tip_position_m[1]),
            sig(f.tip_position_m[2]),
            sig(f.tip_velocity_m_s[0]),
            sig(f.tip_velocity_m_s[1]),
            sig(f.tip_velocity_m_s[2])
        );
        if let Some(orb) = &f.orbit {
            let _ = writeln!(
                o,
                "CM orbit at end: a {} m, e {}, rp {} m, ra {} m, period {} s",
                sig(orb.semi_major_axis_m),
                sig(orb.eccentricity),
                sig(orb.periapsis_radius_m),
                sig(orb.apoapsis_radius_m),
                sig(orb.period_s)
            );
        }
        for w in &s.warnings {
            let _ = writeln!(o, "WARNING: {w}");
        }
    }
    if let Some(k) = &r.case {
        let _ = writeln!(
            o,
            "\n== Validation {:?}: {} ==",
            k.case,
            if k.passed { "PASS" } else { "FAIL" }
        );
        for ch in &k.checks {
            let _ = writeln!(o, "{}", check_line(ch));
        }
        if !k.claims.is_empty() {
            let _ = writeln!(o, "report's claims (checked, not gating):");
            for ch in &k.claims {
                let _ = writeln!(
                    o,
                    "  {}",
                    check_line(ch)
                        .replacen("PASS", "holds", 1)
                        .replacen("FAIL", "fails", 1)
                );
            }
        }
        if !k.figures.is_empty() {
            let _ = writeln!(o, "figures:");
            for fg in &k.figures {
                let _ = writeln!(o, "  {:<48} {} {}", fg.name, sig(fg.value), fg.unit);
            }
        }
    }
    if let Some(b) = &r.beating {
        beating(&mut o, b);
    }
    if let Some(e) = &r.error {
        let _ = writeln!(o, "\nERROR: {e}");
    }
    o
}

impl super::Table for crate::tether::TetherBench {
    fn table(r: &crate::tether::TetherResults) -> String {
        tether_table(r)
    }
}
