//! Quad-trap runs as text: the launch set-up, a shot (outcome, impacts, peaks, stages), a
//! series (capture rate with its Wilson and Clopper-Pearson intervals, peaks, impact times,
//! robustness, tolerance convergence), the design checks (printed beside recomputed, with
//! flags; PASS/FAIL lines with measured figure and bound), the acceptance map and P(capture),
//! and the sensitivity table. Numbers are rounded on purpose (times to 1 ms or 0.1 ms, g to
//! 0.01, rates to 0.001) so snapshots are stable; JSON carries full precision.

use std::fmt::Write;

use crate::quadtrap::acceptance::AcceptanceMap;
use crate::quadtrap::capture::{CaptureEstimate, CaptureResults};
use crate::quadtrap::design::DesignReport;
use crate::quadtrap::sensitivity::SensitivityResults;
use crate::quadtrap::series::SeriesResults;
use crate::quadtrap::shot::PeakCause;
use crate::quadtrap::stats::{Proportion, Summary};
use crate::quadtrap::{QuadTrapResults, ShotResult};
use crate::report::{check_line, sig};

/// `x` to `d` decimals, or `-`.
fn opt(x: Option<f64>, d: usize) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{v:.d$}"),
        _ => "-".into(),
    }
}

/// `k of n = rate (95 % Wilson [lo, hi], Clopper-Pearson [lo, hi])`.
pub fn proportion(p: &Proportion) -> String {
    format!(
        "{} of {} = {} ({:.0} % Wilson [{:.3}, {:.3}], Clopper-Pearson [{:.3}, {:.3}])",
        p.successes,
        p.trials,
        if p.rate.is_finite() {
            format!("{:.3}", p.rate)
        } else {
            "-".into()
        },
        100.0 * p.confidence,
        p.wilson.0,
        p.wilson.1,
        p.clopper_pearson.0,
        p.clopper_pearson.1
    )
}

fn summary(s: &Summary, d: usize) -> String {
    if s.n == 0 {
        return "-".into();
    }
    format!(
        "n {:>3}  min {:.d$}  median {:.d$}  mean {:.d$}  p75 {:.d$}  max {:.d$}",
        s.n, s.min, s.median, s.mean, s.p75, s.max
    )
}

/// The whole table of a quad-trap run.
pub fn quadtrap_table(r: &QuadTrapResults) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "== Quad trap: {} ==", r.name);
    let _ = writeln!(o, "{}", r.description);
    let l = &r.launch;
    let _ = writeln!(o, "\n-- Set-up (hanging open, nominal launch) --");
    let _ = writeln!(
        o,
        "release angle {:.2} deg   hang depth {:.4} m   wire tension {:.2} N",
        l.release_angle_deg, l.hang_depth_m, l.hang_tension_n
    );
    let _ = writeln!(
        o,
        "launch speed {:.3} m/s   separation {:.3} s   knob apex {:.3} s   arrival {:.3} m/s   \
         above plates {:.3} s",
        l.speed_m_s, l.t_separation_s, l.t_apex_s, l.arrival_speed_m_s, l.time_above_plates_s
    );
    let _ = writeln!(
        o,
        "empty-trap closure {} s   ideal release {:.4} s",
        opt(r.closure_s, 4),
        r.ideal_release_s
    );
    if let Some(s) = &r.shot {
        shot(&mut o, s);
    }
    if let Some(s) = &r.series {
        series(&mut o, s);
    }
    if let Some(d) = &r.design {
        design(&mut o, d);
    }
    if let Some(m) = &r.acceptance {
        let _ = writeln!(o, "\n-- Acceptance map --");
        acceptance(&mut o, m);
    }
    if let Some(c) = &r.capture {
        capture(&mut o, c);
    }
    if let Some(s) = &r.sensitivity {
        sensitivity(&mut o, s);
    }
    if !r.checks.checks.is_empty() {
        let _ = writeln!(o, "\n-- Checks (gating) --");
        for k in &r.checks.checks {
            let _ = writeln!(o, "{}", check_line(k));
        }
    }
    if !r.checks.claims.is_empty() {
        let _ = writeln!(o, "\n-- The report's claims (checked, not gating) --");
        for k in &r.checks.claims {
            let _ = writeln!(o, "{}", check_line(k));
        }
    }
    if r.cancelled {
        let _ = writeln!(o, "\ncancelled: the results above are partial");
    }
    o
}

pub fn shot(o: &mut String, s: &ShotResult) {
    let _ = writeln!(o, "\n-- Shot --");
    let d = &s.draw;
    let _ = writeln!(
        o,
        "errors: offset ({:.3}, {:.3}) m  velocity ({:.3}, {:.3}) m/s  speed {:+.3} m/s  tilt \
         ({:.1}, {:.1}) deg  timing {:+.4} s  trigger {:+.4} s",
        d.offset_x_m,
        d.offset_y_m,
        d.velocity_x_m_s,
        d.velocity_y_m_s,
        d.speed_error_m_s,
        d.tilt_x_deg,
        d.tilt_y_deg,
        d.timing_s,
        d.trigger_error_s
    );
    let _ = writeln!(o, "outcome: {}", s.outcome.label());
    if let Some(f) = &s.failure {
        let _ = writeln!(o, "unfinished at t = {:.4} s: {}", f.t_s, f.cause);
    }
    let t = &s.truth;
    let _ = writeln!(
        o,
        "separation {:.4} s  trigger {} s  release {} s  knob up {} s  closed {} s  landed {} s",
        t.t_separation_s,
        opt(t.t_trigger_s, 4),
        opt(t.t_release_s, 4),
        opt(t.t_knob_up_s, 4),
        opt(t.t_closed_s, 4),
        opt(t.t_landed_s, 4)
    );
    let _ = writeln!(
        o,
        "knob apex above plates {:.4} m  body strike {}  max wire tension {:.1} N  wire slack \
         after release {}",
        t.knob_apex_above_plates_m, t.body_strike, t.max_wire_tension_n, t.wire_slack_after_release
    );
    let _ = writeln!(o, "impacts ({}):", s.impacts.len());
    let _ = writeln!(
        o,
        "  {:>9} {:>9}  {:<9} {:<6} {:>9} {:>10}",
        "t s", "end s", "trap", "boom", "speed m/s", "peak N"
    );
    for i in s.impacts.iter().take(20) {
        let _ = writeln!(
            o,
            "  {:>9.4} {:>9.4}  {:<9} {:<6} {:>9.3} {:>10.1}",
            i.t_s, i.t_end_s, i.trap_part, i.payload_part, i.speed_m_s, i.peak_force_n
        );
    }
    if s.impacts.len() > 20 {
        let _ = writeln!(o, "  ... {} more", s.impacts.len() - 20);
    }
    let p = &s.peaks;
    let _ = writeln!(
        o,
        "peak g      {:>10} {:>10} {:>10} {:>10}",
        "node true", "node DAQ", "pay true", "pay DAQ"
    );
    for (name, x) in [
        ("impacts", &p.impacts),
        ("closure", &p.closure),
        ("landing", &p.landing),
    ] {
        let _ = writeln!(
            o,
            "  {:<9} {:>10.2} {:>10.2} {:>10.2} {:>10.2}",
            name, x.node_true_g, x.node_sampled_g, x.payload_true_g, x.payload_sampled_g
        );
    }
    let _ = writeln!(
        o,
        "  whole record: node {:.2} g (DAQ {:.2}), payload {:.2} g (DAQ {:.2})",
        p.node_true(&s.present),
        p.node_sampled(&s.present),
        p.payload_true(&s.present),
        p.payload_sampled(&s.present)
    );
    let _ = writeln!(
        o,
        "what makes each node peak (forces at the step nearest it; pen. mm, closing m/s):"
    );
    for (name, c) in [
        ("impacts", p.impacts.cause.as_ref()),
        ("closure", p.closure.cause.as_ref()),
        ("landing", p.landing.cause.as_ref()),
        ("record", p.record_cause.as_ref()),
    ] {
        if let Some(c) = c {
            let _ = writeln!(o, "  {name:<8} {}", cause_line(c));
        }
    }
    let st = &s.stages;
    let _ = writeln!(
        o,
        "stages on the traces: 2 release {} s  3 first impact {} s  4 later impacts {} s  5 \
         settled {} s  ({} impact events)",
        opt(st.release, 3),
        opt(st.first_impact, 3),
        opt(st.second_impact, 3),
        opt(st.settled, 3),
        st.impact_events.len()
    );
    if let Some(rg) = &s.ranger {
        let _ = writeln!(
            o,
            "ranger: {} readings, fired at {} s",
            rg.readings.len(),
            opt(rg.fired_at_s, 4)
        );
    }
    let _ = writeln!(
        o,
        "work: {} steps ({} rejected), {} right-hand sides, {} segments",
        s.work.steps, s.work.rejected, s.work.rhs_evals, s.work.segments
    );
}

/// One line: a peak's time, reading, largest source and every force there.
pub fn cause_line(c: &PeakCause) -> String {
    let k = &c.sample;
    format!(
        "{:.4} s {:6.2} g <- {:<14} contact {:6.1} N ({:.2}, {:+.2})  fitting {:6.1} N \
         ({:.2}, {:+.2})  interlock {:6.1} N ({:.2}, {:+.2})  wire {:6.1} N",
        c.t_s,
        c.node_g,
        c.source,
        k.contact_n,
        k.contact_pen_m * 1e3,
        k.contact_rate_m_s,
        k.fitting_n,
        k.fitting_pen_m * 1e3,
        k.fitting_rate_m_s,
        k.interlock_n,
        k.interlock_pen_m * 1e3,
        k.interlock_rate_m_s,
        k.wire_n
    )
}

pub fn series(o: &mut String, s: &SeriesResults) {
    let _ = writeln!(o, "\n-- Series: {} shots, seed {} --", s.shots, s.seed);
    let _ = writeln!(o, "capture rate: {}", proportion(&s.capture));
    let outs: Vec<String> = s.outcomes.iter().map(|(n, k)| format!("{n} {k}")).collect();
    let _ = writeln!(o, "outcomes: {}", outs.join(", "));
    let hits: Vec<String> = s
        .first_hit
        .iter()
        .map(|(n, k)| format!("{n} {k}"))
        .collect();
    let _ = writeln!(o, "first hit on: {}", hits.join(", "));
    let _ = writeln!(o, "peaks, g:");
    for (name, x) in [
        ("trap at impacts (true)", &s.peak_node_impacts_g),
        ("trap at impacts (DAQ)", &s.peak_node_impacts_sampled_g),
        ("payload at impacts (true)", &s.peak_payload_impacts_g),
        ("trap at interlock (true)", &s.peak_node_closure_g),
        ("payload landing (true)", &s.peak_payload_landing_g),
        ("trap at impacts, plastic", &s.peak_node_impacts_plastic_g),
        ("trap at impacts, flex boom", &s.peak_node_impacts_flex_g),
    ] {
        let _ = writeln!(o, "  {name:<26} {}", summary(x, 2));
    }
    let _ = writeln!(
        o,
        "boom root moment, N m: {}\n  past yield ({:.1} N m) in {}; fully plastic at {:.1} N m \
         (\"plastic\": each impact peak scaled by M_p/M where its contact's M > M_p; \"flex \
         boom\": by √(k_b/(k_b + k_c)), k_b = 3EI/s³ = {:.0} N/m at the tip)",
        summary(&s.boom_moment_n_m, 1),
        s.boom_m_yield_n_m,
        proportion(&s.boom_yielded),
        s.boom_m_plastic_n_m,
        s.boom_tip_stiffness_n_m
    );
    // The shots with the largest trap peaks in each window, and what made them.
    for (what, k) in [("boom impacts", 0usize), ("interlock", 4)] {
        let mut top: Vec<(usize, f64, &PeakCause)> = s
            .campaign
            .ok()
            .filter_map(|(i, x)| {
                let c = if k == 0 {
                    x.impact_cause.as_ref()
                } else {
                    x.closure_cause.as_ref()
                };
                c.map(|c| (i, x.peaks[k], c))
            })
            .collect();
        top.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        if !top.is_empty() {
            let _ = writeln!(
                o,
                "largest trap peaks at the {what} (shot: forces at the step nearest the peak; \
                 pen. mm, closing m/s):"
            );
            for (i, _, c) in top.iter().take(4) {
                let _ = writeln!(o, "  {i:>4}  {}", cause_line(c));
            }
        }
    }
    let _ = writeln!(o, "impact times after release, s:");
    let _ = writeln!(
        o,
        "  {:<26} {}",
        "first",
        summary(&s.first_impact_after_release_s, 3)
    );
    let _ = writeln!(
        o,
        "  {:<26} {}",
        "second",
        summary(&s.second_impact_after_release_s, 3)
    );
    if !s.robustness.is_empty() {
        let _ = writeln!(o, "robustness (capture rate by thirds of the error):");
        for r in &s.robustness {
            let _ = writeln!(
                o,
                "  {:<24} {:>7.3} .. {:>7.3}  {}",
                r.error,
                r.lo,
                r.hi,
                proportion(&r.capture)
            );
        }
    }
    if !s.convergence.is_empty() {
        let _ = writeln!(
            o,
            "tolerance convergence (tolerance x1, x1/2, x1/4; noiseless):"
        );
        for c in &s.convergence {
            let f = |v: &[Option<f64>]| -> String {
                v.iter().map(|x| opt(*x, 5)).collect::<Vec<_>>().join(" / ")
            };
            let g = |v: &[f64]| -> String {
                v.iter()
                    .map(|x| format!("{x:.2}"))
                    .collect::<Vec<_>>()
                    .join(" / ")
            };
            let _ = writeln!(
                o,
                "  shot {:>3}: {}; peak {} g; first {} s; second {} s; closed {} s",
                c.shot,
                c.outcome.join(" / "),
                g(&c.peak_node_true_g),
                f(&c.t_first_impact_s),
                f(&c.t_second_impact_s),
                f(&c.t_closed_s)
            );
        }
    }
    if !s.unfinished.is_empty() {
        let _ = writeln!(o, "unfinished shots ({}):", s.unfinished.len());
        for (i, e) in s.unfinished.iter().take(10) {
            let _ = writeln!(o, "  shot {i}: {e}");
        }
    }
    if let Some(e) = &s.example {
        let _ = writeln!(
            o,
            "example shot 0: {}, first impact {} s on {}, closed {} s",
            e.outcome.label(),
            opt(e.first_impact().map(|i| i.t_s), 4),
            e.first_impact().map_or("-", |i| i.trap_part.as_str()),
            opt(e.truth.t_closed_s, 4)
        );
    }
}

pub fn design(o: &mut String, d: &DesignReport) {
    design_at(o, d, DESIGN_WIDTH);
}

/// Width of the headless design table, characters.
pub const DESIGN_WIDTH: usize = 118;

/// Words of `text` wrapped to lines of at most `width` characters (a longer word gets a
/// line of its own, cut at `width`).
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let width = width.max(8);
    let mut out = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let mut word: String = word.to_string();
        while word.chars().count() > width {
            if !line.is_empty() {
                out.push(std::mem::take(&mut line));
            }
            let head: String = word.chars().take(width).collect();
            word = word.chars().skip(width).collect();
            out.push(head);
        }
        let need = line.chars().count() + usize::from(!line.is_empty()) + word.chars().count();
        if need > width && !line.is_empty() {
            out.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(&word);
    }
    if !line.is_empty() || out.is_empty() {
        out.push(line);
    }
    out
}

/// The design table laid out for `width` characters: wide, the numbers beside the item
/// (wrapped in its column) and the notes wrapped under it; narrow (< 90), each item on its
/// own wrapped lines with the numbers on the line below.
pub fn design_at(o: &mut String, d: &DesignReport, width: usize) {
    let _ = writeln!(
        o,
        "\n-- Design checks (A 4.1.3-4.1.4, 4.6): printed beside recomputed --"
    );
    // section 15, printed 12, recomputed 12, unit 8, flag 11, five spaces between.
    const FIXED: usize = 15 + 12 + 12 + 8 + 11 + 5;
    let wide = width >= 90;
    let iw = width.saturating_sub(FIXED).max(20);
    if wide {
        let _ = writeln!(
            o,
            "{:<15} {:<iw$} {:>12} {:>12} {:<8} {:<11}",
            "section", "item", "printed", "recomputed", "unit", "flag"
        );
    } else {
        let _ = writeln!(o, "section  item\n    printed / recomputed unit  flag");
    }
    for l in &d.lines {
        let printed = l.printed.map_or("-".into(), sig);
        let flag = l.flag.label();
        if wide {
            // A unit wider than its column: its first word there, the whole under the item.
            let (unit, unit_note) = if l.unit.chars().count() <= 8 {
                (l.unit.clone(), None)
            } else {
                let first: String = l
                    .unit
                    .split_whitespace()
                    .next()
                    .unwrap_or("")
                    .chars()
                    .take(8)
                    .collect();
                (first, Some(format!("(unit: {})", l.unit)))
            };
            let mut item = wrap(&l.item, iw);
            if let Some(u) = unit_note {
                item.extend(wrap(&u, iw));
            }
            let sec = wrap(&l.section, 15);
            for k in 0..item.len().max(sec.len()) {
                let sc = sec.get(k).map_or("", String::as_str);
                let it = item.get(k).map_or("", String::as_str);
                if k == 0 {
                    let _ = writeln!(
                        o,
                        "{sc:<15} {it:<iw$} {printed:>12} {:>12} {unit:<8} {flag:<11}",
                        sig(l.recomputed),
                    );
                } else {
                    let _ = writeln!(o, "{sc:<15} {it}");
                }
            }
        } else {
            for (k, line) in wrap(&format!("{} {}", l.section, l.item), width)
                .iter()
                .enumerate()
            {
                let _ = writeln!(o, "{}{line}", if k == 0 { "" } else { "  " });
            }
            let _ = writeln!(
                o,
                "    {printed} / {} {}  {flag}",
                sig(l.recomputed),
                l.unit
            );
        }
        if !l.note.is_empty() && l.flag != crate::quadtrap::design::Flag::Follows {
            let indent = if wide { 16 } else { 4 };
            for line in wrap(&l.note, width.saturating_sub(indent)) {
                let _ = writeln!(o, "{:indent$}{line}", "");
            }
        }
    }
    let _ = writeln!(o, "\nclosure times, s:");
    let _ = writeln!(
        o,
        "{:<28} {:>7} {:>6} {:>7} {:>7} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "case",
        "wire m",
        "a m/s2",
        "rel deg",
        "int deg",
        "T/4 small",
        "T/4 ellip",
        "pendulum",
        "sym mode",
        "model"
    );
    for c in &d.closure {
        let _ = writeln!(
            o,
            "{:<28} {:>7.2} {:>6.2} {:>7.2} {:>7.2} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9}",
            c.case,
            c.wire_length_m,
            c.acceleration_m_s2,
            c.release_angle_deg,
            c.interlock_angle_deg,
            c.quarter_period_small_s,
            c.quarter_period_s,
            c.pendulum_to_interlock_s,
            c.symmetric_mode_s,
            opt(c.simulated_s, 4)
        );
    }
}

/// A 2-D slice of the map as rows of characters (`#` captured, `.` missed, `+` a boundary
/// cell, interpolated): the first axis across, the second up; a third axis at the value
/// nearest 0 within its range. Returns (title, rows top first, x range, y range).
pub fn map_slice(m: &AcceptanceMap, cols: usize, rows: usize) -> Option<(String, Vec<String>)> {
    if m.axes.len() < 2 || m.points.is_empty() {
        return None;
    }
    let ev = m.evaluated();
    let (ax, ay) = (&m.axes[0], &m.axes[1]);
    let third = m.axes.get(2).map(|a| (a, 0.0f64.clamp(a.lo, a.hi)));
    let mut out = Vec::new();
    for j in (0..rows).rev() {
        let y = ay.lo + (ay.hi - ay.lo) * j as f64 / (rows - 1).max(1) as f64;
        let mut line = String::new();
        for i in 0..cols {
            let x = ax.lo + (ax.hi - ax.lo) * i as f64 / (cols - 1).max(1) as f64;
            let mut pt = vec![x, y];
            if let Some((_, z)) = third {
                pt.push(z);
            }
            let l = m.lookup_in(&ev, &pt);
            line.push(if l.outside {
                ' '
            } else if l.mixed {
                '+'
            } else if l.p >= 0.5 {
                '#'
            } else {
                '.'
            });
        }
        out.push(line);
    }
    let title = format!(
        "across: {} [{}, {}]; up: {} [{}, {}]{}",
        ax.axis.label(),
        sig(ax.lo),
        sig(ax.hi),
        ay.axis.label(),
        sig(ay.lo),
        sig(ay.hi),
        third.map_or(String::new(), |(a, z)| format!(
            "; {} = {}",
            a.axis.label(),
            sig(z)
        ))
    );
    Some((title, out))
}

pub fn acceptance(o: &mut String, m: &AcceptanceMap) {
    let axes: Vec<String> = m
        .axes
        .iter()
        .map(|a| {
            format!(
                "{} [{}, {}] x{}",
                a.axis.label(),
                sig(a.lo),
                sig(a.hi),
                a.points
            )
        })
        .collect();
    let _ = writeln!(o, "axes: {}", axes.join("; "));
    let _ = writeln!(
        o,
        "shots per level {:?}, {} points, {} boundary cells left{}; base grid captured {:.3}",
        m.shots_per_level,
        m.points.len(),
        m.boundary_cells,
        if m.truncated {
            " (shot budget reached)"
        } else {
            ""
        },
        m.base_capture_fraction
    );
    if let Some((title, rows)) = map_slice(m, 41, 13) {
        let _ = writeln!(o, "{title}  (# captured, . missed, + boundary)");
        for r in rows {
            let _ = writeln!(o, "  |{r}|");
        }
    }
}

fn estimate(e: &CaptureEstimate) -> String {
    format!(
        "P = {:.4} (Wilson 95 % [{:.4}, {:.4}]; boundary cells as missed/captured [{:.4}, \
         {:.4}]; outside map {:.3}, not reached {:.3}; {} samples)",
        e.p,
        e.wilson.0,
        e.wilson.1,
        e.lower,
        e.upper,
        e.outside_fraction,
        e.not_reached_fraction,
        e.samples
    )
}

pub fn capture(o: &mut String, c: &CaptureResults) {
    let _ = writeln!(o, "\n-- P(capture): {} --", c.window_label);
    let _ = writeln!(
        o,
        "window sigma {:.2} m along the tether, {:.2} m across; tip acceleration {:.2} m/s2; \
         nominal apex {:.3} m; trigger sigma {:.3} s",
        c.sigma_axial_m, c.sigma_transverse_m, c.g_tip_m_s2, c.apex_nominal_m, c.trigger_sigma_s
    );
    let _ = writeln!(o, "nominal: {}", estimate(&c.nominal));
    if let Some((l, e)) = &c.comparison {
        let _ = writeln!(o, "comparison, {l}: {}", estimate(e));
    }
    for (title, rows) in [
        ("by trap size factor", &c.by_size),
        ("by trigger sigma, s", &c.by_trigger_sigma),
        ("by window scale", &c.by_window_scale),
    ] {
        if rows.is_empty() {
            continue;
        }
        let _ = writeln!(o, "{title}:");
        for r in rows {
            let _ = writeln!(o, "  {:>8}  {}", sig(r.value), estimate(&r.estimate));
        }
    }
    let _ = writeln!(
        o,
        "size factor for 99.7 %: {}; window scale for 99.7 %: {}",
        c.size_for_997
            .map_or("not reached in the sweep".into(), sig),
        c.window_scale_for_997
            .map_or("not reached in the sweep".into(), sig)
    );
    for n in &c.notes {
        let _ = writeln!(o, "note: {n}");
    }
    let _ = writeln!(o, "acceptance map:");
    acceptance(o, &c.map);
}

pub fn sensitivity(o: &mut String, s: &SensitivityResults) {
    let _ = writeln!(o, "\n-- Sensitivity (reference first) --");
    let _ = writeln!(
        o,
        "{:<28} {:>6} {:>11} {:<6} {:>9} {:<26} {:>9} {:<8} {:>8} {:>8} {:>8} {:>9} {:>8}",
        "input",
        "factor",
        "value",
        "unit",
        "closure s",
        "outcome",
        "1st hit s",
        "part",
        "hit g",
        "hit DAQ",
        "lock g",
        "lock m/s",
        "capture"
    );
    for r in &s.rows {
        let _ = writeln!(
            o,
            "{:<28} {:>6.2} {:>11} {:<6} {:>9} {:<26} {:>9} {:<8} {:>8.2} {:>8.2} {:>8.2} {:>9} {:>8}",
            r.input,
            r.factor,
            sig(r.value),
            r.unit,
            opt(r.closure_s, 4),
            r.outcome,
            opt(r.first_impact_s, 4),
            r.first_part.as_deref().unwrap_or("-"),
            r.node_impacts_true_g,
            r.node_impacts_sampled_g,
            r.node_closure_true_g,
            opt(r.interlock_closing_m_s, 3),
            r.capture
                .as_ref()
                .map_or("-".into(), |p| format!("{:.3}", p.rate))
        );
    }
}

impl super::Table for crate::quadtrap::QuadTrapBench {
    fn table(r: &crate::quadtrap::QuadTrapResults) -> String {
        quadtrap_table(r)
    }
}
