//! The spatial-joint results as text: the design, the pose table, the workspace figures,
//! the tracking summary, the worst-case loads and the report's claims. Rounded on purpose
//! (angles 0.01°, lengths 4 decimals, measures 3, loads to 1 lbf·in) for stable snapshots.

use std::fmt::Write;

use crate::joint::loads::{ActuatorCheck, LoadMap, LoadsResult};
use crate::joint::thrust::ThrustResult;
use crate::joint::tracking::TrackingResult;
use crate::joint::workspace::WorkspaceResult;
use crate::joint::{JointResults, PoseResult};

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

/// Full text report of a joint run (the `mxer run` table): the design, then each part of the
/// study that ran, then the claims.
pub fn joint_table(r: &JointResults) -> String {
    let mut o = String::new();
    design(&mut o, r);
    if !r.poses.is_empty() {
        poses(&mut o, &r.poses);
    }
    if let Some(w) = &r.workspace {
        workspace(&mut o, w);
    }
    if let Some(t) = &r.tracking {
        tracking(&mut o, t);
    }
    if let Some(l) = &r.loads {
        loads(&mut o, l);
    }
    if let Some(t) = &r.thrust {
        thrust(&mut o, t);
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

/// The pose table: actuators, distal centre, pointing and measures, or why out of reach.
fn poses(o: &mut String, poses: &[PoseResult]) {
    let _ = writeln!(o, "\n== Poses ==");
    for (k, p) in poses.iter().enumerate() {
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

/// The workspace figures per plunge level: reach and singularity-free cones, what limits
/// them, the hemisphere's smallest measures and the reachable sphere.
fn workspace(o: &mut String, w: &WorkspaceResult) {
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
    for (what, c) in [
        ("nominal plunge", &w.nominal_cone),
        (
            "best plunge (1-D search over the range, not the grid)",
            &w.best_cone,
        ),
    ] {
        if let Some(c) = c {
            let _ = writeln!(
                o,
                "off the grid (tilt and azimuth to {}°), {what} {:.4}: free cone {:.3}° ({:+.3}° beyond a hemisphere), limited by {} at az {:.1}°",
                crate::joint::workspace::CONE_TOL_DEG,
                c.plunge,
                c.cone_deg,
                c.cone_deg - 90.0,
                c.limited_by,
                c.azimuth_deg
            );
        }
    }
}

/// The Sun-tracking summary: orbit, eclipses, reach, actuator ranges and rates, and the
/// rate-limited follower's pointing error.
fn tracking(o: &mut String, t: &TrackingResult) {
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
        if t.all_reachable {
            "yes".to_string()
        } else {
            format!(
                "NO ({} of {} samples out of reach)",
                t.unreachable_samples,
                t.samples.len()
            )
        },
        t.min_dexterity
    );
    let closed = t.motion != crate::joint::tracking::Motion::Interrupted;
    let _ = writeln!(
        o,
        "{:>9} {:>20} {:>14} {:>12}",
        "actuator",
        "range (deg)",
        "max rate (°/s)",
        if closed {
            "net turn"
        } else {
            "reachable arcs' net turn"
        }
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
    let _ = writeln!(o, "{}", t.motion.describe());
    let e = &t.envelope;
    if e.max_radius > 0.0 {
        let _ = writeln!(
            o,
            "envelope over the orbit: lowest knee z {:.2} (leg {}, u {:.1}°){}",
            z(e.knee_lowest_z, 2),
            e.knee_lowest_leg + 1,
            e.knee_lowest_u_deg,
            if e.below_base() {
                format!(
                    "  ← BELOW THE BASE PLANE by {:.2}: clearance needed under the base",
                    -e.knee_lowest_z
                )
            } else {
                String::new()
            }
        );
        let _ = writeln!(
            o,
            "farthest from the axis {:.2} ({}, u {:.1}°){}; lateral reach of the distal centre {:.2}",
            e.max_radius,
            e.max_radius_part,
            e.max_radius_u_deg,
            match e.working_radius {
                Some(w) if e.outside_working_radius() => format!(
                    " against the working radius {w}  ← OUTSIDE by {:.2}",
                    e.max_radius - w
                ),
                Some(w) => format!(" within the working radius {w}"),
                None => " (no working radius given)".to_string(),
            },
            e.centre_lateral_reach
        );
    }

    let _ = writeln!(
        o,
        "follower (rate limit {}°/s, one sample late): max pointing error in sunlight {:.4}°",
        t.rate_limit_deg_s, t.max_pointing_error_deg
    );
}

/// The worst-case loads over the moment direction ⊥ pointing, then the same load over the
/// workspace and the actuator check, where they ran.
fn loads(o: &mut String, l: &LoadsResult) {
    let _ = writeln!(
        o,
        "\n== Loads (the moment worst over its direction: the report does not state it) =="
    );
    let _ = writeln!(
        o,
        "moment {:.0} lbf·in ({:.0} lbf·ft), force [{}, {}, {}] lbf; tilt {}°, plunge {:.4}, azimuth 0-360°",
        l.moment_lbf_in,
        l.moment_lbf_in / 12.0,
        l.force_lbf[0],
        l.force_lbf[1],
        l.force_lbf[2],
        l.tilt_deg,
        l.plunge
    );
    let a = &l.any_direction;
    let _ = writeln!(
        o,
        "  {:<40} {:<34} peak joint force",
        "moment direction", "peak actuator torque"
    );
    let _ = writeln!(
        o,
        "  {:<40} {:>6.0} lbf·in (leg {}, az {:>3.0}°)      {:>6.0} lbf (leg {}, az {:>3.0}°)",
        "⊥ pointing (bending of the mast)",
        l.peak_torque_lbf_in,
        l.peak_torque_leg + 1,
        l.peak_torque_azimuth_deg,
        l.peak_force_lbf,
        l.peak_force_leg + 1,
        l.peak_force_azimuth_deg
    );
    let _ = writeln!(
        o,
        "  {:<40} {:>6.0} lbf·in (leg {}, az {:>3.0}°)      {:>6.0} lbf (leg {}, az {:>3.0}°)",
        "any (a component about p included)",
        a.peak_torque_lbf_in,
        a.peak_torque_leg + 1,
        a.peak_torque_azimuth_deg,
        a.peak_force_lbf,
        a.peak_force_leg + 1,
        a.peak_force_azimuth_deg
    );
    let _ = writeln!(
        o,
        "  any direction: torque {:.2}× the ⊥-pointing case, its worst moment {:.1}° from p; about p alone (roll) {:.0} lbf·in: a roll moment is not carried by the constraints (only one about the midplane normal is)",
        a.peak_torque_lbf_in / l.peak_torque_lbf_in,
        a.peak_torque_from_p_deg,
        a.peak_roll_torque_lbf_in
    );
    let _ = writeln!(
            o,
            "peak bearing bending moments: base {:.0} lbf·in, distal {:.0} lbf·in; reduced vs full-chain torques agree to {:.1e}; out of reach: {}",
            l.peak_base_moment_lbf_in, l.peak_distal_moment_lbf_in, l.reduced_vs_full, l.unreachable
        );
    if let Some(m) = &l.map {
        load_map(o, m, l.peak_torque_lbf_in);
    }
    if let Some(a) = &l.actuator {
        actuator(o, a);
    }
}

/// The worst-case load over the workspace grid per plunge level, and the worst overall
/// (`sweep_peak_lbf_in`: the 90° sweep's peak torque, for the ratio).
fn load_map(o: &mut String, m: &LoadMap, sweep_peak_lbf_in: f64) {
    let _ = writeln!(
                o,
                "\n-- The same load over the workspace ({}° tilt × {}° azimuth grid, singularity-free poses: every measure ≥ {}) --",
                m.tilt_step_deg, m.azimuth_step_deg, m.margin
            );
    let _ = writeln!(
        o,
        "{:>9} {:>6}  {:<34} {:<34} worst joint force, all (lbf)",
        "plunge", "poses", "worst torque, tilt ≤ 90° (lbf·in)", "worst torque, all (lbf·in)"
    );
    let at = |p: &crate::joint::loads::Peak| {
        format!(
            "{:>6.0} leg {} t {:>3.0}° az {:>3.0}°",
            p.value,
            p.leg + 1,
            p.tilt_deg,
            p.azimuth_deg
        )
    };
    for (k, v) in m.levels.iter().enumerate() {
        let _ = writeln!(
            o,
            "{:>9.4} {:>6}  {:<34} {:<34} {}{}",
            v.plunge,
            v.poses,
            at(&v.hemisphere_torque),
            at(&v.torque),
            at(&v.force),
            if k == m.sweep_level {
                " ← sweep's plunge"
            } else {
                ""
            }
        );
    }
    let _ = writeln!(
                o,
                "worst over the workspace: torque {:.0} lbf·in within tilt ≤ 90° (plunge {:.4}, tilt {:.0}°, az {:.0}°, leg {}; {:.2}× the 90° sweep's peak), {:.0} lbf·in anywhere singularity-free (plunge {:.4}, tilt {:.0}°, az {:.0}°, leg {}); joint force {:.0} lbf (plunge {:.4}, tilt {:.0}°, az {:.0}°, leg {})",
                m.hemisphere_torque.value,
                m.hemisphere_torque.plunge,
                m.hemisphere_torque.tilt_deg,
                m.hemisphere_torque.azimuth_deg,
                m.hemisphere_torque.leg + 1,
                m.hemisphere_torque.value / sweep_peak_lbf_in,
                m.torque.value,
                m.torque.plunge,
                m.torque.tilt_deg,
                m.torque.azimuth_deg,
                m.torque.leg + 1,
                m.force.value,
                m.force.plunge,
                m.force.tilt_deg,
                m.force.azimuth_deg,
                m.force.leg + 1
            );
}

/// The actuator's capacities against each demand.
fn actuator(o: &mut String, a: &ActuatorCheck) {
    let _ = writeln!(o, "\n-- Actuator: {} --", a.name);
    if !a.source.is_empty() {
        let _ = writeln!(o, "source: {}", a.source);
    }
    let _ = writeln!(
                o,
                "gear-head output: motor continuous {:.0} lbf·in, motor stall {:.0} lbf·in (ratio {}, efficiency {}); gear rated {:.0}, repeated peak {:.0}, momentary peak {:.0} lbf·in",
                a.motor_continuous_output_lbf_in,
                a.motor_stall_output_lbf_in,
                a.gear_ratio,
                a.gear_efficiency,
                a.gear_rated_lbf_in,
                a.gear_repeated_peak_lbf_in,
                a.gear_momentary_peak_lbf_in
            );
    for d in &a.demands {
        let _ = writeln!(
            o,
            "{}: demand {:.0} lbf·in → {} (ratio needed at stall {:.0})",
            d.case,
            d.demand_lbf_in,
            if d.carries {
                "CARRIES it"
            } else {
                "CANNOT carry it"
            },
            d.ratio_needed_at_stall
        );
        for r in &d.lines {
            let _ = writeln!(
                o,
                "    {:<15} capacity {:>6.0} lbf·in ({:<19}) margin {:>+7.1} %",
                r.what,
                r.capacity_lbf_in,
                r.limited_by,
                100.0 * r.margin
            );
        }
    }
}

/// Thrust from torques: the amplification and inverse-condition maps over tilt × azimuth and
/// their worst cells.
fn thrust(o: &mut String, t: &ThrustResult) {
    let _ = writeln!(
            o,
            "\n== Thrust from torques (the thruster gimbal, 4.7.2): plunge {:.4}, thrust {} lbf, torque error {} % ==",
            t.plunge, t.thrust_lbf, t.torque_error_pct
        );
    let _ = writeln!(
            o,
            "worst-case thrust error per unit torque error (amplification k; {} % torque error → k·{} % thrust error); '!' near a singularity (a measure < {}), '-' out of reach",
            t.torque_error_pct, t.torque_error_pct, t.margin
        );
    let cell = |c: &crate::joint::thrust::ThrustCell,
                f: &dyn Fn(&crate::joint::thrust::Conditioning) -> f64| {
        match c.conditioning {
            None => format!("{:>6}", "-"),
            Some(k) => format!(
                "{:>5.2}{}",
                f(&k),
                if c.singularity_free { " " } else { "!" }
            ),
        }
    };
    for (name, f) in [
        (
            "amplification k",
            &(|k: &crate::joint::thrust::Conditioning| k.amplification)
                as &dyn Fn(&crate::joint::thrust::Conditioning) -> f64,
        ),
        (
            "inverse condition number",
            &|k: &crate::joint::thrust::Conditioning| k.inverse_condition,
        ),
    ] {
        let _ = writeln!(o, "{name}: tilt ↓ × azimuth →");
        let mut head = format!("{:>6}", "");
        if let Some(row) = t.cells.first() {
            for c in row {
                head.push_str(&format!("{:>5.0}° ", c.azimuth_deg));
            }
        }
        let _ = writeln!(o, "{}", head.trim_end());
        for row in &t.cells {
            let mut line = format!("{:>5.0}°", row.first().map_or(0.0, |c| c.tilt_deg));
            for c in row {
                line.push_str(&cell(c, f));
                line.push(' ');
            }
            let _ = writeln!(o, "{}", line.trim_end());
        }
    }
    let _ = writeln!(
            o,
            "singularity-free cells: worst k {:.3} (tilt {:.0}°, az {:.0}°) → thrust error {:.2} lbf and spurious moment {:.1} lbf·in for {} %; within tilt ≤ 90°: worst k {:.3} (tilt {:.0}°, az {:.0}°); smallest inverse condition {:.3} (tilt {:.0}°, az {:.0}°), {:.3} within tilt ≤ 90°",
            t.worst_amplification.value,
            t.worst_amplification.tilt_deg,
            t.worst_amplification.azimuth_deg,
            t.worst_thrust_error_lbf,
            t.worst_spurious_moment_lbf_in,
            t.torque_error_pct,
            t.hemisphere_worst_amplification.value,
            t.hemisphere_worst_amplification.tilt_deg,
            t.hemisphere_worst_amplification.azimuth_deg,
            t.worst_inverse_condition.value,
            t.worst_inverse_condition.tilt_deg,
            t.worst_inverse_condition.azimuth_deg,
            t.hemisphere_worst_inverse_condition.value
        );
    let _ = writeln!(
            o,
            "largest actuator torque for the nominal thrust {:.0} lbf·in (tilt {:.0}°, az {:.0}°); round trip torques → wrench agrees to {:.1e}",
            t.max_torque_lbf_in.value,
            t.max_torque_lbf_in.tilt_deg,
            t.max_torque_lbf_in.azimuth_deg,
            t.round_trip
        );
}

/// The title, the source and the design block.
fn design(o: &mut String, r: &JointResults) {
    let d = &r.design;
    let u = &d.length_unit;
    let _ = writeln!(o, "{}", r.title());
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
}

impl super::Table for crate::joint::JointBench {
    fn table(r: &crate::joint::JointResults) -> String {
        joint_table(r)
    }
}
