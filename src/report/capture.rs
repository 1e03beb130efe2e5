//! Capture-window campaigns as text: Table 2's derived entries, the nominal run, the
//! windows (the report's ellipse beside the covariance ellipse) per definition and
//! variance scaling, the convergence study and the warnings. Rounded on purpose.

use std::fmt::Write;

use crate::capture::window::{Convergence, Nominal, PortraitCase, Table2, TipPath, Window};
use crate::capture::{CaptureResults, Definition};
use crate::tether::PRINTED_TABLE;

/// The table of `mxer run` for a capture campaign.
pub fn capture_table(r: &CaptureResults) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "Capture windows: {}", r.scenario);
    if let Some(e) = &r.error {
        let _ = writeln!(o, "ERROR: {e}");
    }
    if let Some(t) = &r.table2 {
        table2(&mut o, t);
    }
    if let Some(n) = &r.nominal {
        nominal(&mut o, n);
    }
    if let Some(c) = &r.campaign {
        let failed = c.failed().count();
        let _ = writeln!(
            o,
            "\n== Campaign: {} of {} samples (indices {}..{}), {} failed, hash {:016x}, seed {} ==",
            c.samples.len(),
            c.total,
            c.range.start,
            c.range.end,
            failed,
            c.hash,
            c.seed
        );
    }
    if let Some(k) = &r.kernel {
        let _ = writeln!(
            o,
            "flights: orbit on the {} path on {}{}{}, search window on the {} path",
            k.orbit,
            k.isa,
            if k.lanes > 1 {
                format!(" ({} samples per ensemble)", k.lanes)
            } else {
                String::new()
            },
            match &k.not_fast {
                Some(w) => format!(" (fused RK4 not taken: {w})"),
                None => String::new(),
            },
            k.window
        );
    }
    if !r.windows.is_empty() {
        windows(&mut o, &r.windows);
    }
    if r.windows.iter().any(|w| w.fit.is_some()) {
        fits(&mut o, &r.windows);
    }
    if let Some(c) = &r.convergence {
        convergence(&mut o, c);
    }
    let first = r.windows.first().map(|w| w.scaling_pct);
    if r.windows.iter().any(|w| w.by_n.len() > 1) {
        axes_by_n(&mut o, &r.windows, first);
    }
    if !r.portraits.is_empty() {
        portraits(&mut o, &r.portraits);
    }
    if let Some(k) = &r.kinematics {
        kinematics_table(&mut o, k);
    }
    if !r.tip_paths.is_empty() {
        tip_paths(&mut o, &r.tip_paths);
    }
    for w in &r.warnings {
        let _ = writeln!(o, "WARNING: {w}");
    }
    o
}

/// Section A 1.2: the tip relative to the payload around capture, both paths, and the
/// time inside each window.
fn kinematics_table(o: &mut String, k: &crate::capture::kinematics::Kinematics) {
    let _ = writeln!(
        o,
        "\nCapture event (A 1.2): tip relative to the payload, payload frame (x local horizontal, y local vertical up), m and m/s"
    );
    let _ = writeln!(
        o,
        "rigid ideal rendezvous: arm {:.1} m, payload radius {:.1} m",
        k.rigid_arm_m, k.rigid_payload_radius_m
    );
    for p in [&k.elastic, &k.rigid] {
        let _ = writeln!(
            o,
            "{}: at capture speed {:.3} m/s, acceleration {:.3} m/s^2; over +-{:.0} s x {:.2}..{:.2} m, y {:.2}..{:.2} m",
            p.label,
            p.speed_at_capture_m_s,
            p.acceleration_at_capture_m_s2,
            k.table_half_s,
            p.x_range_m[0],
            p.x_range_m[1],
            p.y_range_m[0],
            p.y_range_m[1]
        );
        let _ = writeln!(
            o,
            "  {:>6} {:>11} {:>11} {:>10} {:>10}",
            "t (s)", "x (m)", "y (m)", "vx (m/s)", "vy (m/s)"
        );
        for q in p
            .points
            .iter()
            .filter(|q| (q.t_rel_s - q.t_rel_s.round()).abs() < 1e-6)
        {
            let _ = writeln!(
                o,
                "  {:>6.1} {:>11.3} {:>11.3} {:>10.3} {:>10.3}",
                q.t_rel_s, q.x_m, q.y_m, q.vx_m_s, q.vy_m_s
            );
        }
    }
    let _ = writeln!(
        o,
        "Time inside the window (payload relative to the nominal tip inside the ellipse; track +-{:.0} s):",
        k.track_half_s
    );
    let _ = writeln!(
        o,
        "  {:<38} {:>9} {:>9} {:>26} {:>26}",
        "window", "a (m)", "b (m)", "elastic nominal (s)", "rigid ideal rendezvous (s)"
    );
    let show = |t: &crate::capture::kinematics::TimeInside| match (t.entry_s, t.exit_s) {
        (Some(a), Some(b)) => format!("{:.3} ({:+.2}..{:+.2})", b - a, a, b),
        (None, None) => "not inside at capture".to_string(),
        (a, b) => format!(
            "> track ({}..{})",
            a.map_or("?".into(), |v| format!("{v:+.2}")),
            b.map_or("?".into(), |v| format!("{v:+.2}"))
        ),
    };
    for (i, w) in k.windows.iter().enumerate() {
        let _ = writeln!(
            o,
            "  {:<38} {:>9.2} {:>9.3} {:>26} {:>26}",
            w.label,
            w.a_m,
            w.b_m,
            show(&k.elastic.time_inside[i]),
            show(&k.rigid.time_inside[i])
        );
    }
}

fn axes_cell(a: &crate::capture::window::AxesAtN) -> String {
    format!(
        "{:.1} [{:.1}, {:.1}] / {:.2} [{:.2}, {:.2}]",
        a.sd_major_m,
        a.sd_major_ci95_m[0],
        a.sd_major_ci95_m[1],
        a.sd_minor_m,
        a.sd_minor_ci95_m[0],
        a.sd_minor_ci95_m[1]
    )
}

/// Table 2's derived entries (printed, with the printed μ and with the tables' μ) and the
/// rigid rod's set-up.
fn table2(o: &mut String, t: &Table2) {
    let p = &PRINTED_TABLE;
    let (a, b) = (&t.mu_printed, &t.mu_tables);
    let _ = writeln!(o, "\n== Table 2 (derived entries) ==");
    let _ = writeln!(
        o,
        "{:<32} {:>16} {:>16} {:>16}",
        "", "printed", "mu 3.986e14", "mu 3.9860044e14"
    );
    let rows: [(&str, f64, f64, f64, usize); 9] = [
        (
            "time for one orbit, s",
            p.period_s,
            a.orbit.period_s,
            b.orbit.period_s,
            2,
        ),
        (
            "semi-major axis, m",
            p.semi_major_axis_m,
            a.orbit.semi_major_axis_m,
            b.orbit.semi_major_axis_m,
            2,
        ),
        (
            "eccentricity",
            p.eccentricity,
            a.orbit.eccentricity,
            b.orbit.eccentricity,
            9,
        ),
        (
            "perigee velocity, m/s",
            p.perigee_speed_m_s,
            a.orbit.perigee_speed_m_s,
            b.orbit.perigee_speed_m_s,
            6,
        ),
        (
            "apogee velocity, m/s",
            p.apogee_speed_m_s,
            a.orbit.apogee_speed_m_s,
            b.orbit.apogee_speed_m_s,
            6,
        ),
        (
            "payload orbit radius, m",
            p.payload_radius_m,
            a.payload_radius_for_rate_m,
            b.payload_radius_for_rate_m,
            3,
        ),
        (
            "payload Vp, m/s",
            p.payload_speed_m_s,
            a.payload_speed_m_s,
            b.payload_speed_m_s,
            5,
        ),
        (
            "payload orbit period, s",
            p.payload_period_s,
            a.payload_period_s,
            b.payload_period_s,
            6,
        ),
        (
            "CM-to-tip distance implied, m",
            f64::NAN,
            a.implied_cm_to_tip_m,
            b.implied_cm_to_tip_m,
            2,
        ),
    ];
    for (name, pr, x, y, d) in rows {
        let prs = if pr.is_nan() {
            "-".to_string()
        } else {
            format!("{pr:.d$}")
        };
        let _ = writeln!(o, "{name:<32} {prs:>16} {x:>16.d$} {y:>16.d$}");
    }
    let _ = writeln!(
            o,
            "rigid rod: CM {:.1} m below the ballast, tip {:.1} m below the CM, {:.1} m above the payload orbit, {:+.3} m/s against a circular payload at its radius",
            a.cm_below_ballast_m,
            a.cm_to_tip_m,
            a.tip_radius_m - a.payload_radius_for_rate_m,
            a.speed_mismatch_m_s
        );
}

/// The nominal run: capture time, start phase, the elastic tip at capture and the nominal
/// errors.
fn nominal(o: &mut String, n: &Nominal) {
    let _ = writeln!(o, "\n== Nominal run ==");
    let _ = writeln!(
            o,
            "capture at t_c = {:.2} s (one orbit); search t_c ± {:.1} s; start spin phase {:.6} rad (tip {:.2e} rad from its lowest point at t_c)",
            n.t_capture_s, n.half_window_s, n.phase_rad, n.phase_residual_rad
        );
    let c = &n.at_capture;
    let rt = (c.tip_r_m[0].powi(2) + c.tip_r_m[1].powi(2)).sqrt();
    let rc = (c.cm_r_m[0].powi(2) + c.cm_r_m[1].powi(2)).sqrt();
    let _ = writeln!(
            o,
            "elastic tip at capture: radius {:.1} m, {:.1} m below the CM; ORB payload circular at {:.1} m, {:.3} m/s; tip moves {:.2} m/s relative to it",
            rt,
            rc - rt,
            n.payload_radius_m,
            n.payload_speed_m_s,
            n.relative_speed_m_s
        );
    let _ = writeln!(
        o,
        "nominal errors (zero by construction, up to the closest-approach time tolerance × speed): EOP {:.1e} m, CAP {:.1e} m, ORB {:.1e} m",
        n.errors_m[0], n.errors_m[1], n.errors_m[2]
    );
}

/// A window row without an ellipse, with the reason (issue 18 item 8: `samples: 1` printed
/// empty tables).
fn no_ellipse(o: &mut String, w: &Window) {
    let _ = writeln!(
        o,
        "{:<4} {:>6.0} {:>4}  no ellipse: {} sample(s) in this window; an ellipse needs at least 3 (raise campaign.samples)",
        w.definition.label(),
        w.scaling_pct,
        w.samples,
        w.samples
    );
}

/// Each window as the report's ellipse and as the covariance ellipse.
fn windows(o: &mut String, windows: &[Window]) {
    report_ellipses(o, windows);
    covariance_ellipses(o, windows);
}

/// The report's ellipse (eqs. 14-18) of each window.
fn report_ellipses(o: &mut String, windows: &[Window]) {
    let _ = writeln!(
            o,
            "\nReport's ellipse (eqs. 14-18: unit-mass points, unit-density uniform ellipse, sigma = 0.33 a), tip frame (x along the tether):"
        );
    let _ = writeln!(
        o,
        "{:<4} {:>6} {:>4} {:>18} {:>11} {:>11} {:>8} {:>9} {:>8} {:>8} {:>8}",
        "def", "var %", "N", "centroid (m)", "Imax", "Imin", "θ deg", "a m", "b m", "σa m", "σb m"
    );
    for w in windows {
        if let Some(e) = &w.report {
            let _ = writeln!(
                    o,
                    "{:<4} {:>6.0} {:>4} {:>18} {:>11.4e} {:>11.4e} {:>8.2} {:>9.2} {:>8.3} {:>8.2} {:>8.3}",
                    w.definition.label(),
                    w.scaling_pct,
                    w.samples,
                    format!("({:.2}, {:.2})", e.centroid_m[0], e.centroid_m[1]),
                    e.i_max,
                    e.i_min,
                    e.theta_deg,
                    e.a_m,
                    e.b_m,
                    e.sigma_a_m,
                    e.sigma_b_m
                );
        } else {
            no_ellipse(o, w);
        }
    }
}

/// The covariance ellipse of each window, with 95 % intervals and the crossing time.
fn covariance_ellipses(o: &mut String, windows: &[Window]) {
    let _ = writeln!(
            o,
            "\nCovariance ellipse (sample covariance, 99.73 %: k = 3.44), semi-axes with 95 % intervals; cross s: time a payload at the nominal relative velocity spends inside it:"
        );
    let _ = writeln!(
        o,
        "{:<4} {:>6} {:>9} {:>9} {:>8} {:>24} {:>24} {:>5} {:>8}",
        "def",
        "var %",
        "sd maj m",
        "sd min m",
        "θ deg",
        "a m [95 %]",
        "b m [95 %]",
        "edge",
        "cross s"
    );
    for w in windows {
        if let Some(e) = &w.covariance {
            let _ = writeln!(
                o,
                "{:<4} {:>6.0} {:>9.3} {:>9.3} {:>8.2} {:>24} {:>24} {:>5} {:>8.3}",
                w.definition.label(),
                w.scaling_pct,
                e.sd_major_m,
                e.sd_minor_m,
                e.theta_deg,
                format!("{:.2} [{:.2}, {:.2}]", e.a_m, e.a_ci95_m[0], e.a_ci95_m[1]),
                format!("{:.3} [{:.3}, {:.3}]", e.b_m, e.b_ci95_m[0], e.b_ci95_m[1]),
                w.at_edge,
                w.crossing_time_s.unwrap_or(f64::NAN)
            );
        } else {
            no_ellipse(o, w);
        }
    }
}

/// How well an ellipse describes each window.
fn fits(o: &mut String, windows: &[Window]) {
    let _ = writeln!(
            o,
            "\nHow well an ellipse describes each window (inside: share inside the 99.73 % ellipse; KS: distance of the Mahalanobis r^2 from chi-square(2), 5 % critical value; curve: rms about a quintic v(u) / minor sd; radius CV: 0.523 for a normal cloud):"
        );
    let _ = writeln!(
        o,
        "{:<4} {:>6} {:>7} {:>7} {:>7} {:>7} {:>7}  verdict",
        "def", "var %", "inside", "KS D", "KS 5%", "curve", "r CV"
    );
    for w in windows {
        if let Some(f) = &w.fit {
            let _ = writeln!(
                o,
                "{:<4} {:>6.0} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3}  {}",
                w.definition.label(),
                w.scaling_pct,
                f.inside_fraction,
                f.ks_d,
                f.ks_crit_5pct,
                f.curve_ratio,
                f.radius_cv,
                f.verdict()
            );
        } else {
            no_ellipse(o, w);
        }
    }
}

/// The convergence study: each definition's change with dt halved and n doubled, and the
/// window axes at each resolution.
fn convergence(o: &mut String, c: &Convergence) {
    let _ = writeln!(
            o,
            "\nConvergence ({} samples, each against its own resolution's nominal): max change of a sample's error, m",
            c.errors.first().map_or(0, |e| e.len())
        );
    let res: Vec<String> = c
        .resolutions
        .iter()
        .map(|(n, dt)| format!("n = {n}, dt = {dt} s"))
        .collect();
    let _ = writeln!(o, "resolutions: {}", res.join("; "));
    let _ = writeln!(
        o,
        "{:<4} {:>14} {:>16} {:>16}",
        "def", "dt halved", "n doubled (dt/2)", "numerical error"
    );
    for (k, d) in Definition::ALL.iter().enumerate() {
        let _ = writeln!(
            o,
            "{:<4} {:>14.4} {:>16.4} {:>16.4}",
            d.label(),
            c.dt_change_m[k],
            c.n_change_m[k],
            c.numerical_error_m[k]
        );
    }
    if c.axes.iter().any(|a| a.iter().any(Option::is_some)) {
        let _ = writeln!(
            o,
            "window axes at each resolution (sd major / sd minor with 95 % intervals, m):"
        );
        for (k, d) in Definition::ALL.iter().enumerate() {
            let cells: Vec<String> = c
                .axes
                .iter()
                .map(|a| a[k].as_ref().map_or("-".into(), axes_cell))
                .collect();
            let _ = writeln!(
                o,
                "{:<4} {}  {}",
                d.label(),
                cells.join(" | "),
                if c.axes_agree[k] { "agree" } else { "DIFFER" }
            );
        }
    }
}

/// Window axes against the number of samples N, for the windows at the first scaling.
fn axes_by_n(o: &mut String, windows: &[Window], first: Option<f64>) {
    let _ = writeln!(
            o,
            "\nWindow axes against the number of samples N (first N, {} % scaling; sd major / sd minor, m, 95 % intervals):",
            first.unwrap_or(f64::NAN)
        );
    for w in windows.iter().filter(|w| Some(w.scaling_pct) == first) {
        for a in &w.by_n {
            let _ = writeln!(
                o,
                "{:<4} N {:>6}: {}  θ {:>7.2}",
                w.definition.label(),
                a.n,
                axes_cell(a),
                a.theta_deg
            );
        }
    }
}

/// The phase portraits: strain and rotation-rate ranges before and after capture.
fn portraits(o: &mut String, portraits: &[PortraitCase]) {
    let _ = writeln!(
        o,
        "\nPhase portraits (ORB capture, payload attached with momentum conserved):"
    );
    for p in portraits {
        let range = |v: &[crate::capture::flight::SeriesPoint],
                     f: &dyn Fn(&crate::capture::flight::SeriesPoint) -> f64| {
            let lo = v.iter().map(f).fold(f64::INFINITY, f64::min);
            let hi = v.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
            (lo, hi)
        };
        let (b0, b1) = range(&p.portrait.before, &|q| q.mean_strain);
        let (a0, a1) = range(&p.portrait.after, &|q| q.mean_strain);
        let (wb0, wb1) = range(&p.portrait.before, &|q| q.chord_rate_rad_s);
        let (wa0, wa1) = range(&p.portrait.after, &|q| q.chord_rate_rad_s);
        let _ = writeln!(
                o,
                "{:<8} sample {:>4}, error {:.2} m, t {:.2} s, tip Δv {:.2} m/s: mean strain {:.5}..{:.5} before, {:.5}..{:.5} after; rotation rate {:.6}..{:.6} before, {:.6}..{:.6} rad/s after",
                p.label,
                p.index,
                p.error_m,
                p.portrait.t_capture_s,
                p.portrait.tip_dv_m_s,
                b0,
                b1,
                a0,
                a1,
                wb0,
                wb1,
                wa0,
                wa1
            );
    }
}

/// The tip-path survey: EOP distance and CAP rebuilt from each path against the campaign.
fn tip_paths(o: &mut String, paths: &[TipPath]) {
    let _ = writeln!(
            o,
            "\nTip-path survey (section C Fig. 4; nominal tip frame at t_c; EOP and CAP rebuilt from each path):"
        );
    let _ = writeln!(
        o,
        "{:>6} {:>14} {:>18} {:>18} {:>12}",
        "sample", "EOP dist (m)", "CAP rebuilt (m)", "CAP campaign (m)", "t CAP (s)"
    );
    for p in paths {
        let _ = writeln!(
            o,
            "{:>6} {:>14.3} {:>18.4} {:>18.4} {:>12.3}",
            p.index,
            p.eop_distance_m,
            p.cap_distance_rebuilt_m,
            p.cap_distance_campaign_m,
            p.cap_time_rebuilt_s
        );
    }
}

/// The variance decomposition (`capture::decomposition`) as text: per definition and axis,
/// first-order and total-effect Sobol indices (with standard errors) and the
/// one-at-a-time share of each input group, and the sums (the remainder 1 - sum S is the
/// interaction share).
pub fn decomposition_table(d: &crate::capture::decomposition::Decomposition) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "== Variance decomposition: {} of {} rows ({} flights per row) ==",
        d.rows,
        d.rows_asked,
        2 + 2 * d.groups.len()
    );
    for out in &d.outputs {
        let _ = writeln!(o, "\n{} {}", out.definition.label(), out.axis);
        let Some(s) = &out.sobol else {
            let _ = writeln!(o, "  (no variance)");
            continue;
        };
        let _ = writeln!(
            o,
            "  {:<22} {:>16} {:>16} {:>8}",
            "input", "S_i (se)", "S_Ti (se)", "OAT"
        );
        for (g, name) in d.groups.iter().enumerate() {
            let oat = out
                .one_at_a_time
                .as_ref()
                .map_or("-".to_string(), |v| format!("{:.3}", v[g]));
            let _ = writeln!(
                o,
                "  {:<22} {:>7.3} ({:.3}) {:>7.3} ({:.3}) {:>8}",
                name,
                s.first_order[g],
                s.first_order_se[g],
                s.total_effect[g],
                s.total_effect_se[g],
                oat
            );
        }
        let ((s1, e1), (t1, e2)) = (s.first_order_sum(), s.total_effect_sum());
        let _ = writeln!(
            o,
            "  sum S = {s1:.3} +- {e1:.3}, sum S_T = {t1:.3} +- {e2:.3}, interaction 1 - sum S = {:.3}, sd {:.3} m",
            1.0 - s1,
            s.variance.sqrt()
        );
    }
    o
}

impl super::Table for crate::capture::CaptureBench {
    fn table(r: &crate::capture::CaptureResults) -> String {
        capture_table(r)
    }
}
