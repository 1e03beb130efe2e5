//! The beating study of cases 5b/5c (section 2.3): is the exchange between the
//! longitudinal swing and the transverse modes physical or numerical? Runs the case in
//! every formulation at several resolutions and judges the per-cycle envelope.

use serde::{Deserialize, Serialize};

use super::cases::{end_masses, lengths, run_collect, times, variant};
use super::init::steady_rotation_profile;
use super::run::check;
use super::scenario::{Stencil, TetherModel, TetherScenario};
use super::TetherError;
use crate::closed_form::longitudinal_period;
use crate::integrate::{IntegratorConfig, Method};
use crate::monitor::Monitor;
use crate::signal::{dips, median, per_window};

/// One cycle of the per-cycle envelope (a window of one closed-form longitudinal period).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cycle {
    /// Window start, s.
    pub t_s: f64,
    /// Peak-to-peak stretched length in the window (the longitudinal swing), m.
    pub swing_m: f64,
    /// Largest |transverse displacement| of the quarter node in the window, m.
    pub transverse_m: f64,
}

/// One dip of the longitudinal swing (see [`BeatingVerdict::dip_criterion`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwingDip {
    /// Start of the deepest cycle, s.
    pub t_s: f64,
    /// Consecutive cycles below the threshold.
    pub cycles: usize,
    /// Swing of the deepest cycle, m.
    pub min_swing_m: f64,
    /// 1 - min swing / median swing.
    pub depth: f64,
    /// Quarter-node transverse peak in the deepest cycle, m (the burst the swing went into).
    pub transverse_m: f64,
}

/// One run of the beating study, with its per-cycle evidence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BeatingRun {
    pub label: String,
    pub formulation: TetherModel,
    pub stencil: Stencil,
    pub nodes: usize,
    pub dt_s: f64,
    /// Window length of the per-cycle envelope: the closed-form longitudinal period, s.
    pub cycle_s: f64,
    /// Median per-cycle swing over the run, m.
    pub median_swing_m: f64,
    /// Smallest and largest per-cycle swing, m.
    pub min_swing_m: f64,
    pub max_swing_m: f64,
    /// Peak-to-peak stretched length over the whole run, m.
    pub whole_run_swing_m: f64,
    /// Dip threshold (half the median swing), m.
    pub dip_threshold_m: f64,
    /// Cycles below the threshold.
    pub dip_cycles: usize,
    /// The dips (consecutive cycles below the threshold), each at its deepest cycle.
    pub dips: Vec<SwingDip>,
    /// Mean spacing of consecutive dips, s (None with fewer than 2).
    pub dip_spacing_s: Option<f64>,
    /// Largest |transverse displacement| of the quarter node over the run, m.
    pub transverse_peak_m: f64,
    pub energy_drift_rel: f64,
    /// Largest compatibility residual |(r_{i+1}-r_i)/ds - chi| seen (0 for bead-spring).
    pub compatibility_max: f64,
    /// The per-cycle envelope.
    pub cycles: Vec<Cycle>,
}

/// What the evidence says about the beating.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BeatingClass {
    /// The exchange converges under refinement in the formulations without a null space.
    Physical,
    /// Only the collocated scheme shows it.
    Numerical,
    /// No dip in any run.
    None,
    Inconclusive,
}

/// The verdict on the beating of cases 5b/5c, with its evidence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BeatingVerdict {
    pub scenario: String,
    /// The stated dip criterion.
    pub dip_criterion: String,
    pub runs: Vec<BeatingRun>,
    pub class: BeatingClass,
    /// `class == Physical`.
    pub physical: bool,
    /// One line for a header, agreeing with `verdict` (e.g. "physical exchange, plus a
    /// numerical odd-even effect in the collocated scheme").
    pub header: String,
    pub verdict: String,
    pub evidence: Vec<String>,
}

fn beating_run(
    s: &TetherScenario,
    label: &str,
    tp: f64,
    monitor: &dyn Monitor,
) -> Result<BeatingRun, TetherError> {
    let (sum, recs) = run_collect(s, monitor, false)?;
    let tt = times(&recs);
    let ll = lengths(&recs);
    let qq: Vec<f64> = recs.iter().map(|r| r.d.transverse_quarter_m).collect();
    let w = per_window(&tt, &ll, tp);
    let wq = per_window(&tt, &qq, tp);
    let cycles: Vec<Cycle> = w
        .iter()
        .zip(&wq)
        .map(|(a, b)| Cycle {
            t_s: a.t0,
            swing_m: a.peak_to_peak,
            transverse_m: b.peak_abs,
        })
        .collect();
    let sw: Vec<f64> = cycles.iter().map(|c| c.swing_m).collect();
    let ct: Vec<f64> = cycles.iter().map(|c| c.t_s).collect();
    let med = median(&sw);
    let thr = 0.5 * med;
    let dips: Vec<SwingDip> = dips(&ct, &sw, thr)
        .into_iter()
        .map(|d| SwingDip {
            t_s: d.t,
            cycles: d.cycles,
            min_swing_m: d.min,
            depth: 1.0 - d.min / med,
            transverse_m: cycles[d.cycle].transverse_m,
        })
        .collect();
    let spacing = (dips.len() >= 2)
        .then(|| (dips[dips.len() - 1].t_s - dips[0].t_s) / (dips.len() - 1) as f64);
    let fold = |f: fn(f64, f64) -> f64, init: f64| sw.iter().cloned().fold(init, f);
    Ok(BeatingRun {
        label: label.into(),
        formulation: s.model.formulation,
        stencil: s.model.stencil,
        nodes: s.model.nodes,
        dt_s: s.integrator.dt_s,
        cycle_s: tp,
        median_swing_m: med,
        min_swing_m: fold(f64::min, f64::INFINITY),
        max_swing_m: fold(f64::max, f64::NEG_INFINITY),
        whole_run_swing_m: ll.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - ll.iter().cloned().fold(f64::INFINITY, f64::min),
        dip_threshold_m: thr,
        dip_cycles: sw.iter().filter(|&&x| x < thr).count(),
        dips,
        dip_spacing_s: spacing,
        transverse_peak_m: qq.iter().map(|q| q.abs()).fold(0.0, f64::max),
        energy_drift_rel: sum.energy_drift_rel,
        compatibility_max: recs
            .iter()
            .map(|r| r.d.compatibility_residual)
            .fold(0.0, f64::max),
        cycles,
    })
}

/// Is the "beating" of case 5b/5c physical or numerical? Runs the scenario in the
/// formulations without an odd-even null space (bead-spring at n, 2n-1, 4n-3 nodes;
/// staggered r-v-chi at n, 2n-1) and the report's collocated schemes (3-point at n, n with
/// dt/2, 2n-1, 4n-3; 5-point at n), all for `duration_s` (the report's 5000 s), and measures
/// the longitudinal swing cycle by cycle (windows of one closed-form longitudinal period).
/// Dip criterion: a cycle whose swing is below half the run's median swing; consecutive
/// such cycles are one dip. The verdict follows from the dips (number, times, depth)
/// under refinement, and from the whole-run swing of the collocated scheme.
pub fn beating_study(
    s: &TetherScenario,
    monitor: &dyn Monitor,
) -> Result<BeatingVerdict, TetherError> {
    check(s)?;
    let n = s.model.nodes;
    let dt = s.integrator.dt_s;
    let t = &s.tether;
    let (m0, m1) = end_masses(s);
    let ea = t.youngs_modulus_pa * t.area_m2;
    let tp = longitudinal_period(t.mass_per_length_kg_m, ea, t.length_m, m0, m1);
    let mk = |f: TetherModel, st: Stencil, nn: usize, dtt: f64| {
        variant(s, |v| {
            v.case = None;
            v.model.formulation = f;
            v.model.stencil = st;
            v.model.nodes = nn;
            v.integrator = IntegratorConfig::new(Method::Rk4, dtt);
            v.sample_interval_s = v.sample_interval_s.min(0.25).max(dtt);
        })
    };
    let n2 = 2 * n - 1;
    let n4 = 4 * n - 3;
    use Stencil::{Five, Three};
    use TetherModel::{BeadSpring, Continuum, ContinuumStaggered};
    // indices used below: 0-2 bead, 3-4 staggered, 5-8 3-point, 9 5-point
    let specs = [
        ("bead-spring", BeadSpring, Three, n, dt),
        ("bead-spring", BeadSpring, Three, n2, dt / 2.0),
        ("bead-spring", BeadSpring, Three, n4, dt / 4.0),
        ("staggered r-v-chi", ContinuumStaggered, Three, n, dt),
        ("staggered r-v-chi", ContinuumStaggered, Three, n2, dt / 2.0),
        ("collocated 3-point", Continuum, Three, n, dt),
        ("collocated 3-point", Continuum, Three, n, dt / 2.0),
        ("collocated 3-point", Continuum, Three, n2, dt / 2.0),
        ("collocated 3-point", Continuum, Three, n4, dt / 4.0),
        ("collocated 5-point", Continuum, Five, n, dt),
    ];
    let mut runs = Vec::new();
    for (k, (label, f, st, nn, dtt)) in specs.into_iter().enumerate() {
        if monitor.is_cancelled() {
            break;
        }
        monitor.report(k as f64 / specs.len() as f64, "beating study");
        let v = mk(f, st, nn, dtt);
        runs.push(beating_run(
            &v,
            &format!("{label} n = {nn}, dt = {dtt} s"),
            tp,
            monitor,
        )?);
    }
    if runs.len() < specs.len() {
        return Err(TetherError::Cancelled {
            what: "beating study".into(),
            hint: "run it to the end for a verdict".into(),
        });
    }
    Ok(beating_verdict(s, runs, tp))
}

fn dip_times(r: &BeatingRun, k: usize) -> String {
    let v: Vec<String> = r
        .dips
        .iter()
        .take(k)
        .map(|d| format!("{:.0}", d.t_s))
        .collect();
    if r.dips.len() > k {
        format!("{} ...", v.join(", "))
    } else {
        v.join(", ")
    }
}

/// The envelope lines of the evidence: dips, first dip, median and deepest swing,
/// whole-run swing per formulation and resolution, and the finest bead-spring's dips.
fn envelope_lines(
    bead: &[BeatingRun],
    stag: &[BeatingRun],
    col: &[BeatingRun],
    evidence: &mut Vec<String>,
) {
    for (name, rs) in [
        ("bead-spring", bead),
        ("staggered", stag),
        ("collocated 3-point", col),
    ] {
        evidence.push(format!(
            "{name}: dips {} at n = {}; first dip at t = {} s; median swing {} m; deepest swing {} m; whole-run swing {} m",
            rs.iter().map(|r| r.dips.len().to_string()).collect::<Vec<_>>().join(" / "),
            rs.iter().map(|r| format!("{}{}", r.nodes, if rs.len() == 4 && r.nodes == rs[0].nodes && r.dt_s != rs[0].dt_s { " (dt/2)" } else { "" })).collect::<Vec<_>>().join(" / "),
            rs.iter().map(|r| r.dips.first().map_or("-".into(), |d| format!("{:.0}", d.t_s))).collect::<Vec<_>>().join(" / "),
            rs.iter().map(|r| format!("{:.2}", r.median_swing_m)).collect::<Vec<_>>().join(" / "),
            rs.iter().map(|r| format!("{:.2}", r.min_swing_m)).collect::<Vec<_>>().join(" / "),
            rs.iter().map(|r| format!("{:.1}", r.whole_run_swing_m)).collect::<Vec<_>>().join(" / "),
        ));
    }
    let finest = &bead[2];
    evidence.push(format!(
        "finest bead-spring (n = {}): dips at t = {} s, mean spacing {}; the quarter node's transverse peak in the dip cycles {} m (the swing goes into transverse bursts)",
        finest.nodes,
        dip_times(finest, 12),
        finest.dip_spacing_s.map_or("-".into(), |x| format!("{x:.0} s")),
        finest.dips.iter().map(|d| format!("{:.0}", d.transverse_m)).collect::<Vec<_>>().join(", ")
    ));
}

/// The dip statistics of the bead-spring and staggered runs under refinement.
struct Refinement {
    converged: bool,
    /// Time of the first dip of the coarsest run, s.
    first_dip_s: f64,
    /// Median swing of the coarsest run, m.
    median_swing_m: f64,
    dips_min: usize,
    dips_max: usize,
}

/// Step 1 of the verdict: do the formulations without a null space (bead-spring,
/// staggered) agree under refinement on the first dip (same cycle), its depth, the number
/// of dips and the median swing? Pushes the evidence lines.
fn refinement(
    bead: &[BeatingRun],
    stag: &[BeatingRun],
    tp: f64,
    evidence: &mut Vec<String>,
) -> Refinement {
    let no_null: Vec<&BeatingRun> = bead.iter().chain(stag).collect();
    // Convergence of the exchange: the formulations without a null space agree on the
    // first dip (same cycle), its depth, the number of dips and the median swing.
    let has = |r: &BeatingRun| r.dips.len() >= 3;
    let exchange = no_null.iter().all(|r| has(r));
    let first = |r: &BeatingRun| r.dips.first().map_or(f64::NAN, |d| d.t_s);
    let f0 = first(no_null[0]);
    let same_first = no_null.iter().all(|r| (first(r) - f0).abs() <= 1.5 * tp);
    let d0 = no_null[0].dips.first().map_or(f64::NAN, |d| d.depth);
    let same_depth = no_null
        .iter()
        .all(|r| r.dips.first().is_some_and(|d| (d.depth - d0).abs() <= 0.1));
    let counts: Vec<usize> = no_null.iter().map(|r| r.dips.len()).collect();
    let (cmin, cmax) = (
        counts.iter().copied().min().unwrap_or(0),
        counts.iter().copied().max().unwrap_or(0),
    );
    let same_count = cmax <= cmin + 2.max(cmin / 5);
    let m0 = no_null[0].median_swing_m;
    let same_median = no_null
        .iter()
        .all(|r| (r.median_swing_m - m0).abs() <= 0.02 * m0);
    let converged = exchange && same_first && same_depth && same_count && same_median;
    evidence.push(format!(
        "refinement, bead-spring and staggered: first dip within 1.5 cycles of each other: {same_first}; first-dip depth within 0.1: {same_depth}; dip counts {}..{} within max(2, 20 %): {same_count}; median swing within 2 %: {same_median}",
        cmin, cmax
    ));
    let sb = (stag[0].dips.len() == bead[0].dips.len())
        && (first(&stag[0]) - first(&bead[0])).abs() < 0.5 * tp;
    evidence.push(format!(
        "staggered vs bead-spring at n = {}: {} dips vs {}, first at {:.0} s vs {:.0} s{} (the same semi-discrete system once chi = r'; compatibility residual {:.1e})",
        bead[0].nodes,
        stag[0].dips.len(),
        bead[0].dips.len(),
        first(&stag[0]),
        first(&bead[0]),
        if sb { ": agree" } else { ": DIFFER" },
        stag[0].compatibility_max.max(stag[1].compatibility_max)
    ));
    Refinement {
        converged,
        first_dip_s: f0,
        median_swing_m: m0,
        dips_min: cmin,
        dips_max: cmax,
    }
}

/// Step 2: the collocated scheme's second, numerical effect: does the whole-run swing grow
/// with n (r decoupling from chi through the odd-even null space)? Pushes the evidence.
fn odd_even(
    col: &[BeatingRun],
    five: &BeatingRun,
    finest: &BeatingRun,
    evidence: &mut Vec<String>,
) -> bool {
    let ref_swing = finest.whole_run_swing_m;
    let grows = col[3].whole_run_swing_m > 1.5 * col[0].whole_run_swing_m
        && col[0].whole_run_swing_m > 1.5 * ref_swing;
    let cmax_res = col.iter().map(|r| r.compatibility_max).fold(0.0, f64::max);
    let odd_even = grows && cmax_res > 1e-2;
    evidence.push(format!(
        "collocated 3-point: whole-run swing {} m at n = {} / {} / {} (bead-spring {:.2} m), compatibility residual up to {:.2e}{}; 5-point at n = {}: {:.1} m",
        [&col[0], &col[2], &col[3]].iter().map(|r| format!("{:.1}", r.whole_run_swing_m)).collect::<Vec<_>>().join(" / "),
        col[0].nodes, col[2].nodes, col[3].nodes,
        ref_swing,
        cmax_res,
        if odd_even {
            ": it grows under refinement: r decouples from chi through the checkerboard null space of the collocated central differences (D annihilates (-1)^i), a numerical effect on top of the physical exchange"
        } else {
            ": no odd-even growth"
        },
        five.nodes,
        five.whole_run_swing_m
    ));
    odd_even
}

/// Step 3, physical context: the second transverse string mode against the longitudinal
/// W (a 2:1 ratio is the principal parametric resonance). Pushes the evidence.
fn resonance(s: &TetherScenario, tp: f64, evidence: &mut Vec<String>) {
    let t = &s.tether;
    let (m0e, m1e) = end_masses(s);
    let ea = t.youngs_modulus_pa * t.area_m2;
    if let Ok(p) = steady_rotation_profile(
        t.length_m,
        t.mass_per_length_kg_m,
        ea,
        m0e,
        m1e,
        s.initial.rotation_rate_rad_s,
    ) {
        let tension = ea * (p.stretch(0.0) - 1.0);
        let wt2 =
            2.0 * std::f64::consts::PI / t.length_m * (tension / t.mass_per_length_kg_m).sqrt();
        let ratio = 2.0 * std::f64::consts::PI / tp / wt2;
        evidence.push(format!(
            "longitudinal W = {:.4} rad/s, 2nd transverse string mode w_t2 = {:.4} rad/s (end tension {tension:.0} N): W / w_t2 = {ratio:.3}{}",
            2.0 * std::f64::consts::PI / tp,
            wt2,
            if (ratio - 2.0).abs() < 0.15 { ", near the 2:1 principal parametric resonance: the longitudinal swing pumps the transverse mode and takes its energy back" } else { ", away from the 2:1 parametric resonance" }
        ));
    }
}

fn beating_verdict(s: &TetherScenario, runs: Vec<BeatingRun>, tp: f64) -> BeatingVerdict {
    let dip_criterion = "a cycle (one closed-form longitudinal period) whose length swing is below half the run's median swing; consecutive such cycles are one dip".to_string();
    let (bead, stag, col) = (&runs[0..3], &runs[3..5], &runs[5..9]);
    let five = &runs[9];
    let mut evidence = Vec::new();
    evidence.push(format!(
        "per-cycle windows of {tp:.3} s (closed-form longitudinal period); dip: {dip_criterion}"
    ));
    envelope_lines(bead, stag, col, &mut evidence);
    let finest = &bead[2];
    let rf = refinement(bead, stag, tp, &mut evidence);
    let odd_even = odd_even(col, five, finest, &mut evidence);
    resonance(s, tp, &mut evidence);
    let (class, header, verdict) = classify(s, &runs, &rf, odd_even);
    BeatingVerdict {
        scenario: s.name.clone(),
        dip_criterion,
        runs,
        physical: class == BeatingClass::Physical,
        class,
        header,
        verdict,
        evidence,
    }
}

/// Step 4: the class, header line and verdict from the evidence of steps 1-2.
fn classify(
    s: &TetherScenario,
    runs: &[BeatingRun],
    rf: &Refinement,
    odd_even: bool,
) -> (BeatingClass, String, String) {
    let (bead, stag, col) = (&runs[0..3], &runs[3..5], &runs[5..9]);
    let finest = &bead[2];
    let no_null: Vec<&BeatingRun> = bead.iter().chain(stag).collect();
    let none_anywhere = runs.iter().all(|r| r.dips.is_empty());
    let (converged, f0, m0, cmin, cmax) = (
        rf.converged,
        rf.first_dip_s,
        rf.median_swing_m,
        rf.dips_min,
        rf.dips_max,
    );
    if none_anywhere {
        (
            BeatingClass::None,
            "none: no exchange in any model".to_string(),
            "none: no cycle's swing falls below half the median in any formulation or resolution (the uniform start is close to the steady strain, so the longitudinal swing that would pump the transverse modes is small)".to_string(),
        )
    } else if converged {
        (
            BeatingClass::Physical,
            if odd_even {
                "physical exchange, plus a numerical odd-even effect in the collocated scheme".to_string()
            } else {
                "physical exchange".to_string()
            },
            format!(
                "physical: the longitudinal swing drops from {:.2} m to about {:.1} m in {}-{} dips over {:.0} s, first at t = {:.0} s, in every formulation without an odd-even null space and at every resolution (bead-spring n = {} / {} / {}, staggered n = {} / {}): the longitudinal-transverse energy exchange converges under refinement, so it belongs to the PDE. {}",
                m0,
                finest.dips.iter().map(|d| d.min_swing_m).sum::<f64>() / finest.dips.len().max(1) as f64,
                cmin, cmax,
                s.duration_s,
                f0,
                bead[0].nodes, bead[1].nodes, bead[2].nodes, stag[0].nodes, stag[1].nodes,
                if odd_even {
                    format!("On top of it the report's collocated 3-point scheme adds a second, numerical effect: its whole-run swing grows with refinement ({:.0} m at n = {} to {:.0} m at n = {}), the odd-even decoupling of r from chi.", col[0].whole_run_swing_m, col[0].nodes, col[3].whole_run_swing_m, col[3].nodes)
                } else {
                    String::new()
                }
            ),
        )
    } else if no_null.iter().all(|r| r.dips.is_empty()) && col.iter().any(|r| !r.dips.is_empty()) {
        (
            BeatingClass::Numerical,
            "numerical: only the collocated scheme dips".to_string(),
            "numerical: the dips appear only in the collocated r-v-chi scheme; the bead-spring and staggered solutions keep a constant envelope".to_string(),
        )
    } else {
        (
            BeatingClass::Inconclusive,
            "inconclusive".to_string(),
            "inconclusive: the dips do not converge under refinement in the formulations without a null space; see the evidence".to_string(),
        )
    }
}
