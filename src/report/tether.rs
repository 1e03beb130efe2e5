//! Tether runs as text: the parameters that matter, the run summary, and the validation
//! case's pass/fail lines with measured figure and bound.

use std::fmt::Write;

use crate::tether::TetherResults;
use crate::tether::{CheckLine, Rule};

/// Significant-figure formatting for engineering numbers (6 significant digits).
pub fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if (1e-3..1e6).contains(&a) {
        let decimals = (5 - a.log10().floor() as i32).clamp(0, 9) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.5e}")
    }
}

/// One check as a line: `PASS  name: measured 12.9 s (|x − 13| ≤ 1.5 s) — basis`.
pub fn check_line(k: &CheckLine) -> String {
    let tag = if k.passed { "PASS" } else { "FAIL" };
    let u = if k.unit.is_empty() {
        String::new()
    } else {
        format!(" {}", k.unit)
    };
    let bound = match &k.rule {
        Rule::AtMost => format!("≤ {}{u}", sig(k.bound)),
        Rule::AtLeast => format!("≥ {}{u}", sig(k.bound)),
        Rule::Near { target } => format!("|x − {}| ≤ {}{u}", sig(*target), sig(k.bound)),
    };
    let basis = if k.basis.is_empty() {
        String::new()
    } else {
        format!(" — {}", k.basis)
    };
    format!("{tag}  {}: {}{u} ({bound}){basis}", k.name, sig(k.measured))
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
        let _ = writeln!(
            o,
            "\n== Beating (cases 5b/5c): {} ==",
            if b.physical {
                "physical"
            } else {
                "not physical"
            }
        );
        let _ = writeln!(o, "verdict: {}", b.verdict);
        for e in &b.evidence {
            let _ = writeln!(o, "  - {e}");
        }
    }
    if let Some(e) = &r.error {
        let _ = writeln!(o, "\nERROR: {e}");
    }
    o
}
