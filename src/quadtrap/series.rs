//! A test series: N shots with dispersed launch errors and trigger delays (report A 5.8.2
//! Table 11: QT1-QT4), run on the shared campaign runner (one random stream per shot index:
//! bit-identical on any thread count), summarised serially in index order.

use serde::Serialize;

use super::scenario::QuadTrapScenario;
use super::shot::{
    ideal_release, run_shot, Outcome, PeakCause, Peaks, ShotDraw, ShotFailure, ShotOptions,
    ShotResult,
};
use super::stats::{Proportion, Summary};
use crate::campaign::{self, Campaign};
use crate::check::{CheckLine, Checks};
use crate::monitor::Monitor;
use std::convert::Infallible;

/// One shot of a series, without its traces.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct ShotSummary {
    pub draw: Vec<f64>,
    pub outcome: String,
    pub captured: bool,
    pub t_release_s: Option<f64>,
    pub t_closed_s: Option<f64>,
    pub t_first_impact_s: Option<f64>,
    pub t_second_impact_s: Option<f64>,
    pub first_part: Option<String>,
    pub second_part: Option<String>,
    pub first_speed_m_s: Option<f64>,
    /// Peaks, g: [node impacts true, node impacts sampled, payload impacts true, payload
    /// impacts sampled, closure node true, closure node sampled, landing payload true,
    /// landing payload sampled].
    pub peaks: [f64; 8],
    /// What made the impact-window and closure-window node peaks.
    pub impact_cause: Option<PeakCause>,
    pub closure_cause: Option<PeakCause>,
    /// Largest bending moment at the boom's root, N m, and whether it passed yield.
    pub boom_moment_n_m: f64,
    pub boom_yielded: bool,
    /// The impact-window trap peak scaled down where its contact's root moment exceeds the
    /// boom's fully plastic moment (a yielding boom cannot carry more), g: a first-order
    /// estimate of what a real boom would let through, not a simulation of the bent boom.
    pub impact_peak_plastic_g: Option<f64>,
    /// The impact-window trap peak rescaled for the boom's bending compliance, g: a
    /// spring-mass hit peaks at v √(k/m), so with the boom's 3EI/s³ at the contact in series
    /// with the contact's secant stiffness k_c = F/δ at the peak, the peak scales by
    /// √(k_b/(k_b + k_c)) (closing speed and masses unchanged). A first-order estimate, not
    /// a simulation of a flexible boom.
    pub impact_peak_flex_g: Option<f64>,
    pub body_strike: bool,
    pub stages_found: [Option<f64>; 4],
    pub failure: Option<String>,
    pub steps: u64,
    pub rhs_evals: u64,
}

impl ShotSummary {
    pub fn of(r: &ShotResult) -> Self {
        let d = &r.draw;
        let p: &Peaks = &r.peaks;
        Self {
            draw: vec![
                d.offset_x_m,
                d.offset_y_m,
                d.velocity_x_m_s,
                d.velocity_y_m_s,
                d.speed_error_m_s,
                d.tilt_x_deg,
                d.tilt_y_deg,
                d.timing_s,
                d.trigger_error_s,
            ],
            outcome: r.outcome.label().into(),
            captured: r.captured(),
            t_release_s: r.truth.t_release_s,
            t_closed_s: r.truth.t_closed_s,
            t_first_impact_s: r.first_impact().map(|i| i.t_s),
            t_second_impact_s: r.second_impact().map(|i| i.t_s),
            first_part: r.first_impact().map(|i| i.trap_part.clone()),
            second_part: r.second_impact().map(|i| i.trap_part.clone()),
            first_speed_m_s: r.first_impact().map(|i| i.speed_m_s),
            peaks: [
                p.impacts.node_true_g,
                p.impacts.node_sampled_g,
                p.impacts.payload_true_g,
                p.impacts.payload_sampled_g,
                p.closure.node_true_g,
                p.closure.node_sampled_g,
                p.landing.payload_true_g,
                p.landing.payload_sampled_g,
            ],
            boom_moment_n_m: r.truth.max_boom_moment_n_m,
            boom_yielded: r.truth.boom_yielded,
            impact_peak_plastic_g: p.impacts.cause.as_ref().map(|c| {
                let m = c.sample.contact_moment_n_m;
                let mp = r.boom_m_plastic;
                p.impacts.node_true_g * if m > mp { mp / m } else { 1.0 }
            }),
            impact_peak_flex_g: p
                .impacts
                .cause
                .as_ref()
                .map(|c| p.impacts.node_true_g * flex_factor(&c.sample, r.boom_ei)),
            impact_cause: p.impacts.cause.clone(),
            closure_cause: p.closure.cause.clone(),
            body_strike: r.truth.body_strike,
            stages_found: [
                r.stages.release,
                r.stages.first_impact,
                r.stages.second_impact,
                r.stages.settled,
            ],
            failure: r
                .failure
                .as_ref()
                .map(|f: &ShotFailure| format!("t = {:.4} s: {}", f.t_s, f.cause)),
            steps: r.work.steps,
            rhs_evals: r.work.rhs_evals,
        }
    }
}

/// √(k_b/(k_b + k_c)): the factor by which the boom's bending compliance at the contact
/// (k_b = 3EI/s³, s >= 5 cm from the root) in series with the contact's secant stiffness
/// k_c = F/δ lowers a spring-mass hit's peak (∝ √k). 1 for body contacts.
pub fn flex_factor(c: &super::shot::CauseSample, ei: f64) -> f64 {
    if c.contact_arm_m <= 0.0 || c.contact_pen_m <= 0.0 || c.contact_n <= 0.0 {
        return 1.0;
    }
    let kb = 3.0 * ei / c.contact_arm_m.max(0.05).powi(3);
    let kc = c.contact_n / c.contact_pen_m;
    (kb / (kb + kc)).sqrt()
}

/// Names of the entries of [`ShotSummary::draw`].
pub const DRAW_NAMES: [&str; 9] = [
    "offset x m",
    "offset y m",
    "velocity x m/s",
    "velocity y m/s",
    "speed error m/s",
    "tilt x deg",
    "tilt y deg",
    "launch timing s",
    "trigger error s",
];

/// Capture rate in bins of one error magnitude.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobustnessRow {
    pub error: String,
    pub lo: f64,
    pub hi: f64,
    pub shots: usize,
    pub capture: Proportion,
}

/// Peak g and impact times at tolerance x1, x1/2, x1/4 for one shot.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConvergenceRow {
    pub shot: usize,
    pub tolerance_scale: Vec<f64>,
    pub outcome: Vec<String>,
    pub peak_node_true_g: Vec<f64>,
    pub peak_node_sampled_g: Vec<f64>,
    pub t_first_impact_s: Vec<Option<f64>>,
    pub t_second_impact_s: Vec<Option<f64>>,
    pub t_closed_s: Vec<Option<f64>>,
}

/// A series' results.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeriesResults {
    pub shots: usize,
    pub seed: u64,
    pub campaign: Campaign<ShotSummary>,
    pub capture: Proportion,
    pub outcomes: Vec<(String, usize)>,
    /// Which part took the first impact, over the shots that had one.
    pub first_hit: Vec<(String, usize)>,
    pub peak_node_impacts_g: Summary,
    pub peak_node_impacts_sampled_g: Summary,
    pub peak_payload_impacts_g: Summary,
    pub peak_node_closure_g: Summary,
    pub peak_payload_landing_g: Summary,
    /// The impact-window trap peaks with each contact's force capped at what the boom's
    /// fully plastic moment lets through ([`ShotSummary::impact_peak_plastic_g`]), g.
    pub peak_node_impacts_plastic_g: Summary,
    /// The same rescaled for the boom's bending compliance ([`ShotSummary::impact_peak_flex_g`]).
    pub peak_node_impacts_flex_g: Summary,
    /// Largest root bending moment of the boom per shot, N m; shots past the yield moment.
    pub boom_moment_n_m: Summary,
    pub boom_yielded: Proportion,
    pub boom_m_yield_n_m: f64,
    pub boom_m_plastic_n_m: f64,
    /// The boom's bending stiffness at its tip, 3EI/L³, N/m.
    pub boom_tip_stiffness_n_m: f64,
    /// First and second impact, s after release.
    pub first_impact_after_release_s: Summary,
    pub second_impact_after_release_s: Summary,
    pub robustness: Vec<RobustnessRow>,
    pub convergence: Vec<ConvergenceRow>,
    /// Shots the integrator could not finish, with their reasons.
    pub unfinished: Vec<(usize, String)>,
    /// The report's statements about the series (A 5.8.2-5.8.3), checked (not gating).
    pub claims: Checks,
    /// The ideal release time and closure time the tuned delay used, s.
    pub ideal_release_s: f64,
    pub closure_s: f64,
    /// Shot 0 again, with its traces (the series' example shot).
    pub example: Option<ShotResult>,
}

/// Run a series of `shots` shots.
pub fn run(
    s: &QuadTrapScenario,
    shots: usize,
    seed: u64,
    convergence_shots: usize,
    monitor: &dyn Monitor,
    live: &mut dyn FnMut(&super::shot::ShotFrame),
) -> SeriesResults {
    // A failed closure: NaN here, and each tuned-trigger shot fails with its error.
    let release = ideal_release(s).ok();
    let (ideal, closure) = release.unwrap_or((f64::NAN, f64::NAN));
    let opts = ShotOptions {
        keep_record: false,
        ideal_release_s: release.map(|r| r.0),
        ..Default::default()
    };
    // Never sharded: no campaign hash.
    let hash = campaign::UNSHARDED;
    let scaled = crate::monitor::Scaled {
        inner: monitor,
        lo: 0.0,
        span: 0.9,
    };
    let c = campaign::run(hash, seed, shots, 0..shots, &scaled, &|_| {}, |_, rng| {
        let draw = ShotDraw::draw(s, rng);
        let r = run_shot(s, &draw, &opts, &crate::monitor::NoMonitor, &mut |_| {});
        Ok::<_, Infallible>(ShotSummary::of(&r))
    });
    // Convergence: the first shots again at half and a quarter of the tolerances.
    let mut convergence = Vec::new();
    for i in 0..convergence_shots.min(shots) {
        if monitor.is_cancelled() {
            break;
        }
        let mut rng = crate::rng::Rng::for_sample(seed, i as u64);
        let draw = ShotDraw::draw(s, &mut rng);
        let mut row = ConvergenceRow {
            shot: i,
            tolerance_scale: vec![],
            outcome: vec![],
            peak_node_true_g: vec![],
            peak_node_sampled_g: vec![],
            t_first_impact_s: vec![],
            t_second_impact_s: vec![],
            t_closed_s: vec![],
        };
        for scale in [1.0, 0.5, 0.25] {
            let o = ShotOptions {
                tolerance_scale: scale,
                noiseless: true,
                ..opts.clone()
            };
            let r = run_shot(s, &draw, &o, &crate::monitor::NoMonitor, &mut |_| {});
            row.tolerance_scale.push(scale);
            row.outcome.push(r.outcome.label().into());
            row.peak_node_true_g.push(r.peaks.node_true(&r.present));
            row.peak_node_sampled_g
                .push(r.peaks.node_sampled(&r.present));
            row.t_first_impact_s.push(r.first_impact().map(|x| x.t_s));
            row.t_second_impact_s.push(r.second_impact().map(|x| x.t_s));
            row.t_closed_s.push(r.truth.t_closed_s);
        }
        convergence.push(row);
        monitor.report(
            0.9 + 0.05 * (i + 1) as f64 / convergence_shots.max(1) as f64,
            "convergence check",
        );
    }
    let example = if monitor.is_cancelled() {
        None
    } else {
        let mut rng = crate::rng::Rng::for_sample(seed, 0);
        let draw = ShotDraw::draw(s, &mut rng);
        let o = ShotOptions {
            keep_record: true,
            frame_dt_s: Some(0.01),
            ..opts.clone()
        };
        Some(run_shot(s, &draw, &o, monitor, live))
    };
    summarise(s, c, seed, convergence, ideal, closure, example)
}

fn summarise(
    s: &QuadTrapScenario,
    c: Campaign<ShotSummary>,
    seed: u64,
    convergence: Vec<ConvergenceRow>,
    ideal: f64,
    closure: f64,
    example: Option<ShotResult>,
) -> SeriesResults {
    let ok: Vec<(usize, &ShotSummary)> = c.ok().collect();
    let finished: Vec<&ShotSummary> = ok
        .iter()
        .map(|(_, x)| *x)
        .filter(|x| x.failure.is_none())
        .collect();
    let n = finished.len();
    let k = finished.iter().filter(|x| x.captured).count();
    let unfinished = unfinished_shots(&c, &ok);
    let outcomes = outcome_counts(&ok);
    let first_hit = first_hits(&finished);
    let col = |i: usize| -> Vec<f64> {
        finished
            .iter()
            .map(|x| x.peaks[i])
            .filter(|v| *v > 0.0)
            .collect()
    };
    let after = |f: fn(&ShotSummary) -> Option<f64>| -> Vec<f64> {
        finished
            .iter()
            .filter_map(|x| Some(f(x)? - x.t_release_s?))
            .collect()
    };
    let robustness = robustness(&finished);
    let capture = Proportion::new(k, n, 0.95);
    let bp = super::model::Params::from_scenario(s);
    let plastic: Vec<f64> = finished
        .iter()
        .filter_map(|x| x.impact_peak_plastic_g)
        .filter(|v| *v > 0.0)
        .collect();
    let flex: Vec<f64> = finished
        .iter()
        .filter_map(|x| x.impact_peak_flex_g)
        .filter(|v| *v > 0.0)
        .collect();
    let moments: Vec<f64> = finished
        .iter()
        .map(|x| x.boom_moment_n_m)
        .filter(|v| *v > 0.0)
        .collect();
    let boom_yielded = Proportion::new(
        finished.iter().filter(|x| x.boom_yielded).count(),
        finished.len(),
        0.95,
    );
    let pk = Summary::of(&col(1));
    let pp = Summary::of(&col(3));
    let claims = series_claims(&capture, k, n, &pk, &pp);
    SeriesResults {
        shots: c.total,
        seed,
        capture,
        outcomes,
        first_hit,
        peak_node_impacts_g: Summary::of(&col(0)),
        peak_node_impacts_sampled_g: pk,
        peak_payload_impacts_g: Summary::of(&col(2)),
        peak_node_closure_g: Summary::of(&col(4)),
        peak_payload_landing_g: Summary::of(&col(6)),
        peak_node_impacts_plastic_g: Summary::of(&plastic),
        peak_node_impacts_flex_g: Summary::of(&flex),
        boom_moment_n_m: Summary::of(&moments),
        boom_yielded,
        boom_m_yield_n_m: bp.boom_m_yield,
        boom_m_plastic_n_m: bp.boom_m_plastic,
        boom_tip_stiffness_n_m: 3.0 * bp.boom_ei / s.payload.boom_length_m.powi(3),
        first_impact_after_release_s: Summary::of(&after(|x| x.t_first_impact_s)),
        second_impact_after_release_s: Summary::of(&after(|x| x.t_second_impact_s)),
        robustness,
        convergence,
        unfinished,
        claims,
        ideal_release_s: ideal,
        closure_s: closure,
        example,
        campaign: c,
    }
}

/// The shots that did not finish, by index: failed samples and shots the integrator could
/// not finish.
fn unfinished_shots(
    c: &Campaign<ShotSummary>,
    ok: &[(usize, &ShotSummary)],
) -> Vec<(usize, String)> {
    let mut unfinished: Vec<(usize, String)> =
        c.failed().map(|(i, e)| (i, e.to_string())).collect();
    for (i, x) in ok {
        if let Some(f) = &x.failure {
            unfinished.push((*i, f.clone()));
        }
    }
    unfinished.sort_by_key(|x| x.0);
    unfinished
}

/// How many shots ended in each outcome, most frequent first (outcomes that occurred).
fn outcome_counts(ok: &[(usize, &ShotSummary)]) -> Vec<(String, usize)> {
    let mut outcomes: Vec<(String, usize)> = Outcome::ALL
        .iter()
        .map(|o| {
            (
                o.label().to_string(),
                ok.iter().filter(|(_, x)| x.outcome == o.label()).count(),
            )
        })
        .filter(|(_, n)| *n > 0)
        .collect();
    outcomes.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    outcomes
}

/// Which part the boom hit first, per part, most frequent first.
fn first_hits(finished: &[&ShotSummary]) -> Vec<(String, usize)> {
    let mut first_hit: Vec<(String, usize)> = Vec::new();
    for x in finished {
        if let Some(p) = &x.first_part {
            match first_hit.iter_mut().find(|(n, _)| n == p) {
                Some(e) => e.1 += 1,
                None => first_hit.push((p.clone(), 1)),
            }
        }
    }
    first_hit.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    first_hit
}

/// Robustness: the capture rate by thirds of |offset|, |trigger error| and |launch timing
/// error|.
fn robustness(finished: &[&ShotSummary]) -> Vec<RobustnessRow> {
    let mut robustness = Vec::new();
    for (label, get) in [
        (
            "|offset| m",
            (|x: &ShotSummary| x.draw[0].hypot(x.draw[1])) as fn(&ShotSummary) -> f64,
        ),
        ("|trigger error| s", |x: &ShotSummary| x.draw[8].abs()),
        ("|launch timing error| s", |x: &ShotSummary| x.draw[7].abs()),
    ] {
        let mut v: Vec<(f64, bool)> = finished.iter().map(|x| (get(x), x.captured)).collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        if v.len() < 3 || v.last().is_some_and(|x| x.0 == 0.0) {
            continue;
        }
        for t in 0..3 {
            let a = t * v.len() / 3;
            let b = (t + 1) * v.len() / 3;
            let part = &v[a..b];
            if part.is_empty() {
                continue;
            }
            let kk = part.iter().filter(|x| x.1).count();
            robustness.push(RobustnessRow {
                error: label.into(),
                lo: part[0].0,
                hi: part[part.len() - 1].0,
                shots: part.len(),
                capture: Proportion::new(kk, part.len(), 0.95),
            });
        }
    }
    robustness
}

/// The report's claims on the series: the capture rate (A 5.8.2 Table 11), the trap's
/// sampled impact peaks (A 5.8.3.3.3) and the payload/trap peak ratio.
fn series_claims(capture: &Proportion, k: usize, n: usize, pk: &Summary, pp: &Summary) -> Checks {
    let mut claims = Checks::default();
    claims.claims.push(CheckLine::at_least(
        "capture rate > 75 % (A 5.8.2 Table 11, QT1)",
        capture.rate,
        0.75,
        "",
        &format!(
            "{k} of {n}; 95 % Wilson [{:.2}, {:.2}], Clopper-Pearson [{:.2}, {:.2}]: the rate's \
             interval, not its point value, says whether the series can tell",
            capture.wilson.0,
            capture.wilson.1,
            capture.clopper_pearson.0,
            capture.clopper_pearson.1
        ),
    ));
    claims.claims.push(CheckLine::at_most(
        "trap peaks at impacts up to 6-7 g (A 5.8.3.3.3), sampled, largest of the series",
        pk.max,
        7.0,
        "g",
        "DAQ-sampled node readings in the windows of the boom's hits before closure",
    ));
    claims.claims.push(CheckLine::at_most(
        "impacts felt \"to a much lesser degree on the payload\": payload/trap peak ratio",
        if pk.median > 0.0 {
            pp.median / pk.median
        } else {
            f64::NAN
        },
        0.5,
        "",
        "medians of the sampled peaks in the same impact windows; 'much lesser' read as < 1/2",
    ));
    claims
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::quadtrap::shot::CauseSample;

    /// Two linear springs in series, k = k_b k_c/(k_b + k_c); an undamped spring-mass hit at
    /// speed v peaks at v √(k/m), so the peak scales by √(k/k_c) = √(k_b/(k_b + k_c)).
    #[test]
    fn flex_factor_is_the_series_spring_ratio() {
        let ei = 68.9e9 * std::f64::consts::PI * 0.0127f64.powi(4) / 64.0; // 1/2 in 6061
        let c = CauseSample {
            contact_n: 250.0,
            contact_pen_m: 0.01,
            contact_arm_m: 0.6,
            ..Default::default()
        };
        let kb = 3.0 * ei / 0.216;
        let kc = 25_000.0;
        let series = kb * kc / (kb + kc);
        assert!((flex_factor(&c, ei) - (series / kc).sqrt()).abs() < 1e-12);
        // 1/2 in x 0.6 m: 3EI/L³ = 1.22 kN/m at the tip.
        assert!((kb - 1222.0).abs() < 5.0, "{kb}");
        // A body contact (no arm) and a contact at the root (clamped to 5 cm) are stiff.
        assert_eq!(
            flex_factor(
                &CauseSample {
                    contact_arm_m: 0.0,
                    ..c
                },
                ei
            ),
            1.0
        );
        let near = flex_factor(
            &CauseSample {
                contact_arm_m: 0.01,
                ..c
            },
            ei,
        );
        let kb5 = 3.0 * ei / 0.05f64.powi(3);
        assert!((near - (kb5 / (kb5 + kc)).sqrt()).abs() < 1e-12);
    }
}
