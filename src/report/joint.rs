//! The spatial-joint results as text: the design, the pose table, the workspace figures,
//! the tracking summary, the worst-case loads and the report's claims. Rounded on purpose
//! (angles 0.01°, lengths 4 decimals, measures 3, loads to 1 lbf·in) for stable snapshots.

use std::fmt::Write;

use crate::joint::JointResults;

/// `x`, with values that round to zero at `d` decimals written as 0 (no "-0.0000").
fn z(x: f64, d: usize) -> f64 {
    if x.abs() < 0.5 * 10f64.powi(-(d as i32)) {
        0.0
    } else {
        x
    }
}

fn f3(x: &[f64; 3], d: usize) -> String {
    format!(
        "{:>9.d$} {:>9.d$} {:>9.d$}",
        z(x[0], d),
        z(x[1], d),
        z(x[2], d)
    )
}

/// Full text report of a joint run (the `mxer run` table).
pub fn joint_table(r: &JointResults) -> String {
    let mut o = String::new();
    let d = &r.design;
    let u = &d.length_unit;
    let _ = writeln!(o, "Spatial joint: {}", r.name);
    if !r.source.is_empty() {
        let _ = writeln!(o, "source: {}", r.source);
    }
    let _ = writeln!(o, "\n== Design ({u}) ==");
    let _ = writeln!(
        o,
        "base radius {:.4}  link length {:.4}  legs at [{}, {}, {}]°  actuator zeros [{}, {}, {}]°",
        d.base_radius,
        d.link_length,
        d.leg_azimuths_deg[0],
        d.leg_azimuths_deg[1],
        d.leg_azimuths_deg[2],
        d.actuator_zero_deg[0],
        d.actuator_zero_deg[1],
        d.actuator_zero_deg[2]
    );
    let _ = writeln!(
        o,
        "θ limits [{}, {}]°  plunge [{:.4}, {:.4}] nominal {:.4}  L (Jacobian) {:.4}",
        d.theta_range_deg[0],
        d.theta_range_deg[1],
        d.plunge_range[0],
        d.plunge_range[1],
        d.plunge_nominal,
        d.characteristic_length
    );
    let _ = writeln!(
        o,
        "home pose: θ = {:.4}° every leg, knee radius {:.4}; singularity margin {}",
        d.home_theta_deg, d.home_knee_radius, d.singularity_margin
    );

    if !r.poses.is_empty() {
        let _ = writeln!(o, "\n== Poses ==");
        for (k, p) in r.poses.iter().enumerate() {
            let _ = writeln!(o, "{:>2}. {}", k + 1, p.input);
            match (&p.actuator_deg, &p.centre, &p.pointing, &p.measures) {
                (Some(a), Some(c), Some(q), Some(m)) => {
                    let _ = writeln!(o, "    actuators (deg)  {}", f3(a, 4));
                    let _ = writeln!(o, "    distal centre    {}", f3(c, 4));
                    let _ = writeln!(
                        o,
                        "    pointing         {}   tilt {:.2}° az {:.2}° plunge {:.4}",
                        f3(q, 4),
                        p.tilt_deg.unwrap_or(f64::NAN),
                        p.azimuth_deg.unwrap_or(f64::NAN),
                        p.plunge.unwrap_or(f64::NAN)
                    );
                    let _ = writeln!(
                        o,
                        "    reachable; dexterity {:.3} leg {:.3} midplane {:.3} constraint {:.3} → {}",
                        m.dexterity,
                        m.leg,
                        m.midplane,
                        m.constraint,
                        if p.singularity_free {
                            "singularity-free"
                        } else {
                            "NEAR A SINGULARITY"
                        }
                    );
                }
                _ => {
                    let _ = writeln!(o, "    OUT OF REACH: {}", p.why.as_deref().unwrap_or("?"));
                }
            }
        }
    }

    if let Some(w) = &r.workspace {
        let _ = writeln!(
            o,
            "\n== Workspace ({} tilts × {} azimuths at {}°×{}°, margin {}) ==",
            w.tilts, w.azimuths, w.tilt_step_deg, w.azimuth_step_deg, w.margin
        );
        if w.cancelled {
            let _ = writeln!(o, "cancelled: the map is incomplete");
        }
        let _ = writeln!(
            o,
            "{:>9} {:>10} {:>9} {:>11} {:>7}  {:<32} sphere",
            "plunge",
            "reach cone",
            "free cone",
            "limited by",
            "at az",
            "hemisphere min (dex/leg/mid/con)",
        );
        for (k, l) in w.levels.iter().enumerate() {
            let hemi = l
                .hemisphere_min
                .map_or("not all reachable".to_string(), |m| {
                    format!(
                        "{:.3}/{:.3}/{:.3}/{:.3}",
                        m.dexterity, m.leg, m.midplane, m.constraint
                    )
                });
            let _ = writeln!(
                o,
                "{:>9.4} {:>9.1}° {:>8.1}° {:>11} {:>6.0}°  {:<32} {:.3}{}",
                l.plunge,
                l.reachable_cone_deg,
                l.free_cone_deg,
                l.limited_by,
                l.limiting_azimuth_deg,
                hemi,
                l.reachable_sphere_fraction,
                if k == w.best { "  ← best" } else { "" }
            );
        }
    }

    if let Some(t) = &r.tracking {
        let _ = writeln!(o, "\n== Sun tracking ==");
        let _ = writeln!(
            o,
            "orbit {:.0} km, i {:.2}°, RAAN {:.2}°; β {:.3}° ({}); period {:.2} min",
            t.altitude_km,
            t.inclination_deg,
            t.raan_deg,
            t.beta_deg,
            t.beta_source,
            t.period_s / 60.0
        );
        let _ = writeln!(
            o,
            "eclipse fraction {:.4} (closed form), {:.4} (samples); tilt {:.2}°, plunge {:.4}",
            t.eclipse_fraction, t.eclipse_fraction_sampled, t.tilt_deg, t.plunge
        );
        let _ = writeln!(
            o,
            "reachable over the whole orbit: {}; smallest dexterity {:.3}",
            if t.all_reachable { "yes" } else { "NO" },
            t.min_dexterity
        );
        let _ = writeln!(
            o,
            "{:>9} {:>20} {:>14} {:>12}",
            "actuator", "range (deg)", "max rate (°/s)", "net turn"
        );
        for i in 0..3 {
            let _ = writeln!(
                o,
                "{:>9} {:>9.2} .. {:>7.2} {:>14.4} {:>11.2}°",
                i + 1,
                t.actuator_range_deg[i][0],
                t.actuator_range_deg[i][1],
                t.max_rate_deg_s[i],
                z(t.net_turn_deg[i], 2)
            );
        }
        let _ = writeln!(
            o,
            "any actuator wraps: {}; follower (rate limit {}°/s, one sample late): max pointing error in sunlight {:.4}°",
            if t.wraps { "YES" } else { "no (each oscillates and returns)" },
            t.rate_limit_deg_s,
            t.max_pointing_error_deg
        );
    }

    if let Some(l) = &r.loads {
        let _ = writeln!(
            o,
            "\n== Loads (worst over the moment direction ⊥ pointing) =="
        );
        let _ = writeln!(
            o,
            "moment {:.0} lbf·in ({:.0} lbf·ft) ⊥ pointing, force [{}, {}, {}] lbf; tilt {}°, plunge {:.4}, azimuth 0-360°",
            l.moment_lbf_in,
            l.moment_lbf_in / 12.0,
            l.force_lbf[0],
            l.force_lbf[1],
            l.force_lbf[2],
            l.tilt_deg,
            l.plunge
        );
        let _ = writeln!(
            o,
            "peak actuator torque {:.0} lbf·in (leg {}, az {:.0}°); peak joint force {:.0} lbf (leg {}, az {:.0}°)",
            l.peak_torque_lbf_in,
            l.peak_torque_leg + 1,
            l.peak_torque_azimuth_deg,
            l.peak_force_lbf,
            l.peak_force_leg + 1,
            l.peak_force_azimuth_deg
        );
        let _ = writeln!(
            o,
            "peak bearing bending moments: base {:.0} lbf·in, distal {:.0} lbf·in; reduced vs full-chain torques agree to {:.1e}; out of reach: {}",
            l.peak_base_moment_lbf_in, l.peak_distal_moment_lbf_in, l.reduced_vs_full, l.unreachable
        );
    }

    if !r.claims.is_empty() {
        let _ = writeln!(o, "\n== The report's claims (checked, not gating) ==");
        for c in &r.claims {
            let _ = writeln!(o, "{}", crate::report::check_line(c));
        }
    }
    if r.cancelled {
        let _ = writeln!(o, "\ncancelled: results are partial");
    }
    o
}
