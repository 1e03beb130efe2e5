//! AHP results as rerun entities, laid out to read at a glance:
//! - labelled bar tables (markdown, since rerun's `BarChart` has no category names):
//!   criteria weights by the three methods side by side, totals per concept (recomputed
//!   beside printed), and P(first) from the Monte Carlo;
//! - one sensitivity view per criterion (the leading concepts' totals against that
//!   criterion's weight on the `weight_step` timeline, weight = step/(points−1));
//! - the genealogy as a graph, and the text report.

use super::layout::{Node, View};
use super::Recorder;
use super::{Record, RecordError, RecordSummary, Recording, RecordingFile};
use crate::ahp::genealogy::NodeKind;
use crate::ahp::{AhpBench, AhpResults, AhpStudy, GenealogyResults, MatrixAnalysis};
use std::path::{Path, PathBuf};

/// Entity-path-safe form of a name.
pub fn slug(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        if c.is_ascii_alphanumeric() {
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    out.trim_matches('_').to_string()
}

/// How many concepts each sensitivity view shows: the leaders at the study's weights.
pub const SWEEP_LEADERS: usize = 6;

/// The layout: bar charts on the left, the per-criterion sweeps, the genealogy and the
/// report in tabs on the right.
pub fn layout(a: &AhpResults) -> Node {
    let mut right = vec![View::text(
        "P(first place), Monte Carlo on the judgements",
        "/ahp/monte_carlo",
    )
    .into()];
    let leaders: Vec<String> = a
        .order_by(a.method)
        .into_iter()
        .take(SWEEP_LEADERS)
        .map(|j| slug(&a.concepts[j].name))
        .collect();
    let points = a.sensitivity.sweeps.first().map_or(2, |s| s.x.len());
    for s in &a.sensitivity.sweeps {
        let crit = slug(&s.criterion);
        let contents: Vec<String> = leaders
            .iter()
            .map(|c| format!("+ /ahp/sensitivity/{crit}/{c}"))
            .collect();
        right.push(
            View::time_series(
                &format!(
                    "total score vs weight of {} (weight = step/{}; now {:.3})",
                    s.criterion,
                    points.saturating_sub(1),
                    s.weight
                ),
                &format!("/ahp/sensitivity/{crit}"),
            )
            .with_contents(contents)
            .into(),
        );
    }
    right.push(View::graph("concept genealogy (CCM codes)", "/ahp/genealogy").into());
    right.push(View::text("report", "/ahp/report").into());
    Node::horizontal([
        Node::vertical([
            View::text("criteria weights", "/ahp/weights").into(),
            View::text("total score per concept", "/ahp/totals").into(),
        ])
        .with_shares([2.0, 3.0]),
        Node::tabs(right),
    ])
    .with_shares([1.0, 1.0])
}

/// A bar of `width` characters for `v` out of `vmax`, in eighths of a block.
fn bar_text(v: f64, vmax: f64, width: usize) -> String {
    const EIGHTHS: [&str; 8] = ["", "▏", "▎", "▍", "▌", "▋", "▊", "▉"];
    let f = if vmax > 0.0 && v.is_finite() {
        (v / vmax).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let e = (f * (width * 8) as f64).round() as usize;
    format!("{}{}", "█".repeat(e / 8), EIGHTHS[e % 8])
}

/// A labelled bar table as markdown: one row per category, for each series its value and
/// a bar scaled to the largest value of all series (rerun's `BarChart` has no category
/// names, and box labels in a 2D view wrap inside short bars; a table reads at a glance).
fn bar_table(
    title: &str,
    head: &str,
    categories: &[String],
    series: &[(&str, Vec<f64>)],
    decimals: usize,
) -> String {
    let vmax = series
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .filter(|v| v.is_finite())
        .fold(0.0_f64, f64::max);
    // Narrower bars when several series share a row.
    let bar_width = (24 / series.len().max(1)).max(6);
    let mut t = format!("### {title}\n\n| {head} |");
    for (name, _) in series {
        t.push_str(&format!(" {name} | |"));
    }
    t.push_str("\n|---|");
    for _ in series {
        t.push_str("---:|:---|");
    }
    t.push('\n');
    for (k, c) in categories.iter().enumerate() {
        t.push_str(&format!("| {c} |"));
        for (_, v) in series {
            let x = v.get(k).copied().unwrap_or(f64::NAN);
            t.push_str(&format!(
                " {x:.decimals$} | `{}` |",
                bar_text(x, vmax, bar_width)
            ));
        }
        t.push('\n');
    }
    t
}

fn markdown(r: &mut Recorder, path: &str, text: String) -> Result<(), super::LogError> {
    r.log_static(
        path,
        &rerun::TextDocument::new(text).with_media_type(rerun::MediaType::markdown()),
    )
}

/// Log an AHP run: the bar tables, the sensitivity sweeps, the genealogy and the report.
pub fn log(r: &mut Recorder, a: &AhpResults) -> Result<(), super::LogError> {
    log_weights(r, &a.criteria)?;
    log_totals(r, a)?;
    log_monte_carlo(r, a)?;
    log_sweeps(r, a)?;
    if let Some(g) = &a.genealogy {
        log_genealogy(r, g)?;
    }
    r.log_static(
        "ahp/report",
        &rerun::TextDocument::new(format!("```\n{}```\n", crate::report::ahp_table(a)))
            .with_media_type(rerun::MediaType::markdown()),
    )?;
    Ok(())
}

/// The criteria weights by the three methods, as a bar table.
fn log_weights(r: &mut Recorder, c: &MatrixAnalysis) -> Result<(), super::LogError> {
    markdown(
        r,
        "ahp/weights",
        bar_table(
            &format!(
                "Criteria weights (sum 1) by three methods; CR = {:.3}",
                c.consistency.cr.unwrap_or(f64::NAN)
            ),
            "criterion",
            &c.labels,
            &[
                ("eigenvector", c.weights.eigenvector.clone()),
                ("geometric mean", c.weights.geometric_mean.clone()),
                ("column average (report)", c.weights.column_average.clone()),
            ],
            3,
        ),
    )?;
    Ok(())
}

/// The total score per concept in rank order (recomputed, and as printed), as a bar table.
fn log_totals(r: &mut Recorder, a: &AhpResults) -> Result<(), super::LogError> {
    // Concepts in rank order (the study method's), best at the top.
    let order = a.order_by(a.method);
    let names: Vec<String> = order
        .iter()
        .map(|&j| {
            format!(
                "{}. {}",
                a.concepts[j].ranks.get(a.method),
                a.concepts[j].name
            )
        })
        .collect();
    let mut series = vec![(
        "recomputed",
        order
            .iter()
            .map(|&j| *a.concepts[j].totals.get(a.method))
            .collect::<Vec<f64>>(),
    )];
    if let Some(p) = &a.printed {
        series.push((
            "as printed",
            order
                .iter()
                .map(|&j| {
                    p.concepts
                        .iter()
                        .find(|x| x.name == a.concepts[j].name)
                        .and_then(|x| crate::ahp::study::printed_value(&x.total.printed))
                        .unwrap_or(f64::NAN)
                })
                .collect(),
        ));
    }
    markdown(
        r,
        "ahp/totals",
        bar_table(
            &format!("Total score per concept ({}), best first", a.method.label()),
            "rank. concept",
            &names,
            &series,
            2,
        ),
    )?;
    Ok(())
}

/// P(first place) from the Monte Carlo over perturbed judgements, as a bar table.
fn log_monte_carlo(r: &mut Recorder, a: &AhpResults) -> Result<(), super::LogError> {
    let mc = &a.sensitivity.monte_carlo;
    // The concepts that ever rank first, most often first at the top.
    let mut by_p: Vec<usize> = (0..a.concepts.len()).collect();
    by_p.sort_by(|&x, &y| mc.p_first[y].total_cmp(&mc.p_first[x]));
    let shown = by_p.iter().filter(|&&j| mc.p_first[j] > 0.0).count().max(1);
    by_p.truncate(shown);
    markdown(
        r,
        "ahp/monte_carlo",
        bar_table(
            &format!(
                "P(first place) over {} perturbed judgement matrices (±{} Saaty step); the other {} concepts never rank first",
                mc.samples,
                mc.judgement_steps,
                a.concepts.len() - shown
            ),
            "concept",
            &by_p
                .iter()
                .map(|&j| a.concepts[j].name.clone())
                .collect::<Vec<_>>(),
            &[("P(first)", by_p.iter().map(|&j| mc.p_first[j]).collect())],
            3,
        ),
    )?;
    Ok(())
}

/// The sensitivity sweeps: one series per (criterion, concept) on the `weight_step` timeline.
fn log_sweeps(r: &mut Recorder, a: &AhpResults) -> Result<(), super::LogError> {
    // Sweeps: one series per (criterion, concept); the timeline step p is weight x = p/(N-1).
    // Names first, then a flush, then the values (see `Recorder::flush`).
    for s in &a.sensitivity.sweeps {
        let crit = slug(&s.criterion);
        for cn in &a.concepts {
            let path = format!("ahp/sensitivity/{crit}/{}", slug(&cn.name));
            r.log_static(
                &path,
                &rerun::SeriesLines::new().with_names([format!("{} (score)", cn.name)]),
            )?;
        }
    }
    r.flush();
    for s in &a.sensitivity.sweeps {
        let crit = slug(&s.criterion);
        for (j, cn) in a.concepts.iter().enumerate() {
            let path = format!("ahp/sensitivity/{crit}/{}", slug(&cn.name));
            for (p, v) in s.totals[j].iter().enumerate() {
                r.rec.set_time_sequence("weight_step", p as i64);
                r.log(&path, &rerun::Scalars::single(*v))?;
            }
        }
    }
    r.rec.reset_time();
    Ok(())
}

/// The genealogy as a graph: nodes labelled with their scores, edges from the tree's depth.
fn log_genealogy(r: &mut Recorder, g: &GenealogyResults) -> Result<(), super::LogError> {
    let ids: Vec<String> = g
        .tree
        .iter()
        .enumerate()
        .map(|(k, row)| format!("{k}:{}", slug(&row.name)))
        .collect();
    let labels: Vec<String> = g
        .tree
        .iter()
        .map(|row| match (&row.kind, &row.trade) {
            (_, Some(t)) => format!("{} ({:.2}, #{})", row.name, t.total, t.rank),
            (NodeKind::Concept, None) => row.name.clone(),
            _ => format!("{} {}", row.code, row.name),
        })
        .collect();
    let mut edges = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    for (k, row) in g.tree.iter().enumerate() {
        stack.truncate(row.depth);
        if let Some(&parent) = stack.last() {
            edges.push((ids[parent].clone(), ids[k].clone()));
        }
        stack.push(k);
    }
    r.log_static(
        "ahp/genealogy",
        &rerun::GraphNodes::new(ids.iter().map(String::as_str)).with_labels(labels),
    )?;
    // Two archetypes on one entity: one flush each (see `Recorder::flush`).
    r.flush();
    r.log_static(
        "ahp/genealogy",
        &rerun::GraphEdges::new(edges.iter().map(|(a, b)| (a.as_str(), b.as_str())))
            .with_directed_edges(),
    )?;
    Ok(())
}

/// An AHP recording: the output path is checked at the start (so a bad one is reported
/// before the run); the file is written at the end, when the results (and so the layout:
/// the leaders, the criteria) are known. The study streams nothing.
pub struct AhpRecording {
    out: PathBuf,
    name: String,
}

impl AhpRecording {
    pub fn create(
        out: &Path,
        scenario_name: &str,
    ) -> Result<Box<dyn Recording<AhpBench>>, RecordError> {
        RecordingFile::check_path(out)?;
        Ok(Box::new(AhpRecording {
            out: out.to_path_buf(),
            name: scenario_name.to_string(),
        }))
    }
}

impl Recording<AhpBench> for AhpRecording {
    fn live(&mut self, msg: &std::convert::Infallible) {
        match *msg {}
    }
    fn finish(self: Box<Self>, r: &AhpResults) -> Result<RecordSummary, RecordError> {
        let mut f = RecordingFile::create(&self.out, &self.name, layout(r))?;
        match log(&mut f.recorder, r) {
            Ok(()) => f.finish(),
            Err(e) => Err(f.abandon(format!("logging failed: {e}"))),
        }
    }
}

impl Record for AhpBench {
    fn recording(s: &AhpStudy, out: &Path) -> Result<Box<dyn Recording<Self>>, RecordError> {
        AhpRecording::create(out, &s.name)
    }
}
