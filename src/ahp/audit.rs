//! The "printed" view and the audit of the report's printed tables (report section A 3.3,
//! Fig. 3.3-1, Tables 4-5) against their own inputs.
//!
//! A printed number *follows* from the inputs when recomputing it with the report's method
//! and rounding to the printed number of decimals gives the printed text. The inputs are
//! themselves printed to 7 digits (`0.3333333`), so a recomputed cell may sit up to about
//! 1e-7 (relative) away from what the report's spreadsheet held; the match tolerance is
//! half a unit of the last printed decimal plus that input-rounding allowance.
//!
//! Where a row of weighted scores does not follow, the audit divides each printed weighted
//! score by its raw score to get the weight the table actually applied, and looks for the
//! criterion whose weight that is: a row multiplied by another row's weight is the mark of a
//! spreadsheet reference copied down without re-anchoring.

use serde::Serialize;

use super::genealogy::CcmCode;
use super::study::{printed_decimals, printed_value, AhpStudy, Alternatives, PrintedTables};

/// One printed cell beside its recomputation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cell {
    pub printed: String,
    /// What the report's own (faulty, where found) computation gives, to compare with `printed`.
    pub reproduced: f64,
    /// The correct value from the same inputs.
    pub recomputed: f64,
    /// `printed` equals `reproduced` at the printed digits.
    pub reproduces: bool,
    /// `printed` equals `recomputed` at the printed digits.
    pub correct: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PrintedConceptView {
    pub name: String,
    pub wtd_scores: Vec<Cell>,
    pub total: Cell,
    pub printed_rank: usize,
    pub recomputed_rank: usize,
}

/// Everything the report printed, each cell with its reproduction and recomputation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PrintedView {
    pub column_sums: Vec<Cell>,
    pub normalized_matrix: Vec<Vec<Cell>>,
    pub ranking: Vec<Cell>,
    /// The weight each criterion row of the weighted scores actually used (inferred).
    pub applied_weights: Vec<f64>,
    /// For each criterion row, the criterion whose weight was applied (itself when right).
    pub applied_from: Vec<String>,
    pub concepts: Vec<PrintedConceptView>,
    /// Printed cells that the reproduction matches at the printed digits, of all cells.
    pub reproduced_cells: usize,
    pub total_cells: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Severity {
    /// A printed number that does not follow from the inputs.
    Error,
    /// An inconsistency in naming or presentation.
    Warning,
    /// A check that passed, stated so the reader knows it was made.
    Ok,
}

/// A difference between a printed cell and its recomputation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CellDiff {
    pub cell: String,
    pub printed: String,
    pub recomputed: f64,
    pub difference: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Finding {
    pub severity: Severity,
    pub what: String,
    pub cells: Vec<CellDiff>,
    pub cause: String,
}

fn matches(printed: &str, value: f64) -> bool {
    let Some(p) = printed_value(printed) else {
        return false;
    };
    let d = printed_decimals(printed) as i32;
    let tol = 0.5 * 10f64.powi(-d) * (1.0 + 1e-9) + 2e-7 * value.abs().max(1e-3);
    (p - value).abs() <= tol
}

fn cell(printed: &str, reproduced: f64, recomputed: f64) -> Cell {
    Cell {
        printed: printed.to_string(),
        reproduced,
        recomputed,
        reproduces: matches(printed, reproduced),
        correct: matches(printed, recomputed),
    }
}

fn diff(cell_name: String, c: &Cell) -> CellDiff {
    CellDiff {
        cell: cell_name,
        printed: c.printed.clone(),
        recomputed: c.recomputed,
        difference: printed_value(&c.printed).unwrap_or(f64::NAN) - c.recomputed,
    }
}

/// Inputs the audit needs from the engine.
pub struct AuditInputs<'a> {
    pub study: &'a AhpStudy,
    pub printed: &'a PrintedTables,
    pub column_sums: &'a [f64],
    pub normalized: &'a [Vec<f64>],
    /// Weights by the printed tables' method.
    pub weights: &'a [f64],
    /// `scores[j][i]` raw score of concept j (in study order) under criterion i.
    pub scores: &'a [Vec<f64>],
    pub concept_names: &'a [String],
    /// Consistency of the criteria matrix (the report prints none).
    pub consistency: &'a super::matrix::Consistency,
}

/// Fig. 3.3-1's findings: per part (column sums, normalised matrix, ranking column) whether
/// every printed cell follows from the criteria matrix.
fn figure_findings(
    crit: &[&str],
    column_sums: &[Cell],
    normalized_matrix: &[Vec<Cell>],
    ranking: &[Cell],
) -> Vec<Finding> {
    let mut findings = Vec::new();
    let fig_checks: [(&str, Vec<(String, &Cell)>); 3] = [
        (
            "column sums",
            column_sums
                .iter()
                .enumerate()
                .map(|(j, c)| (format!("Sum / {}", crit[j]), c))
                .collect(),
        ),
        (
            "normalised matrix",
            normalized_matrix
                .iter()
                .enumerate()
                .flat_map(|(i, r)| {
                    r.iter()
                        .enumerate()
                        .map(move |(j, c)| (format!("normalised [{}][{}]", i, j), c))
                })
                .collect(),
        ),
        (
            "Ranking column (weights)",
            ranking
                .iter()
                .enumerate()
                .map(|(i, c)| (format!("Ranking / {}", crit[i]), c))
                .collect(),
        ),
    ];
    for (label, cells) in fig_checks {
        let bad: Vec<CellDiff> = cells
            .iter()
            .filter(|(_, c)| !c.correct)
            .map(|(name, c)| diff(name.clone(), c))
            .collect();
        if bad.is_empty() {
            findings.push(Finding {
                severity: Severity::Ok,
                what: format!(
                    "{}: all {} printed cells follow from the criteria matrix",
                    label,
                    cells.len()
                ),
                cells: vec![],
                cause: String::new(),
            });
        } else {
            findings.push(Finding {
                severity: Severity::Error,
                what: format!(
                    "{}: {} of {} printed cells do not follow",
                    label,
                    bad.len(),
                    cells.len()
                ),
                cells: bad,
                cause: "transcription or arithmetic error".into(),
            });
        }
    }

    findings
}

/// The criteria matrix's consistency (the report states none): λmax, CI and CR against the
/// threshold.
fn consistency_finding(inp: &AuditInputs) -> Option<Finding> {
    let cr = inp.consistency.cr?;
    Some(Finding {
        severity: if inp.consistency.exceeds_threshold { Severity::Warning } else { Severity::Ok },
        what: format!(
            "the report states no consistency figure; recomputed λmax = {:.4}, CI = {:.4}, CR = {:.4} ({} {:.2}, RI {})",
            inp.consistency.lambda_max,
            inp.consistency.ci,
            cr,
            if inp.consistency.exceeds_threshold { "above" } else { "within" },
            inp.consistency.threshold,
            inp.consistency.ri_source
        ),
        cells: vec![],
        cause: if inp.consistency.exceeds_threshold {
            "the criteria judgements are more inconsistent than Saaty's 10% rule allows".into()
        } else {
            String::new()
        },
    })
}

/// Tables 4-5: the weight each criterion row of the printed weighted scores applied,
/// inferred from the median ratio printed / raw score and snapped to the criterion weight it
/// matches; with the name of that criterion (or the implied value when none matches).
fn applied_weights(
    inp: &AuditInputs,
    crit: &[&str],
    idx: &[Option<usize>],
) -> (Vec<f64>, Vec<String>) {
    let p = inp.printed;
    let n = crit.len();
    let mut applied = inp.weights.to_vec();
    let mut applied_from: Vec<String> = crit.iter().map(|s| s.to_string()).collect();
    for i in 0..n {
        let mut ratios: Vec<f64> = p
            .concepts
            .iter()
            .zip(idx)
            .filter_map(|(pc, j)| {
                let s = inp.scores[(*j)?][i];
                let v = printed_value(pc.wtd_scores.get(i)?)?;
                (s != 0.0).then_some(v / s)
            })
            .collect();
        if ratios.is_empty() {
            continue;
        }
        ratios.sort_by(f64::total_cmp);
        let implied = ratios[ratios.len() / 2];
        if (implied - inp.weights[i]).abs() <= 2e-6 * inp.weights[i].max(1e-3) {
            continue;
        }
        // Snap to the criterion weight it matches, so the reproduction uses that exact value.
        match (0..n).find(|&k| (implied - inp.weights[k]).abs() <= 2e-6 * inp.weights[k].max(1e-3))
        {
            Some(k) => {
                applied[i] = inp.weights[k];
                applied_from[i] = crit[k].to_string();
            }
            None => {
                applied[i] = implied;
                applied_from[i] = format!("(no criterion: {implied:.7})");
            }
        }
    }

    (applied, applied_from)
}

/// The printed concepts reproduced: each weighted score with the applied weights and with
/// the own weights, the totals, and the printed and recomputed ranks.
fn printed_concepts(
    inp: &AuditInputs,
    idx: &[Option<usize>],
    applied: &[f64],
) -> Vec<PrintedConceptView> {
    let p = inp.printed;
    let n = inp.study.criteria.len();
    let recomputed_totals: Vec<f64> = inp
        .scores
        .iter()
        .map(|s| s.iter().zip(inp.weights).map(|(a, b)| a * b).sum())
        .collect();
    let reproduced_totals: Vec<f64> = inp
        .scores
        .iter()
        .map(|s| s.iter().zip(applied).map(|(a, b)| a * b).sum())
        .collect();
    let printed_totals: Vec<f64> = p
        .concepts
        .iter()
        .map(|pc| printed_value(&pc.total).unwrap_or(f64::NAN))
        .collect();
    let printed_ranks = super::matrix::ranks_desc(&printed_totals);
    let recomputed_subset: Vec<f64> = idx
        .iter()
        .map(|j| j.map_or(f64::NAN, |j| recomputed_totals[j]))
        .collect();
    let recomputed_ranks = super::matrix::ranks_desc(&recomputed_subset);

    let mut concepts = Vec::new();
    for (k, (pc, j)) in p.concepts.iter().zip(idx).enumerate() {
        let Some(j) = *j else { continue };
        let wtd = (0..n)
            .map(|i| {
                let s = inp.scores[j][i];
                cell(
                    pc.wtd_scores.get(i).map_or("", String::as_str),
                    s * applied[i],
                    s * inp.weights[i],
                )
            })
            .collect();
        // A printed total is the sum of the unrounded weighted scores: reproduce it with the
        // applied weights.
        let total = cell(&pc.total, reproduced_totals[j], recomputed_totals[j]);
        concepts.push(PrintedConceptView {
            name: pc.name.clone(),
            wtd_scores: wtd,
            total,
            printed_rank: printed_ranks[k],
            recomputed_rank: recomputed_ranks[k],
        });
    }

    concepts
}

/// Per weighted-score row: whether its cells follow, and when not, the cause (another
/// criterion's weight applied, or a weight that matches none).
fn row_findings(
    inp: &AuditInputs,
    crit: &[&str],
    concepts: &[PrintedConceptView],
    applied: &[f64],
    applied_from: &[String],
) -> Vec<Finding> {
    let n = crit.len();
    let mut findings = Vec::new();
    for i in 0..n {
        let bad: Vec<CellDiff> = concepts
            .iter()
            .filter(|c| !c.wtd_scores[i].correct)
            .map(|c| {
                diff(
                    format!("{} / {} / Wtd Score", c.name, crit[i]),
                    &c.wtd_scores[i],
                )
            })
            .collect();
        if bad.is_empty() {
            findings.push(Finding {
                severity: Severity::Ok,
                what: format!(
                    "Wtd Score row '{}': all {} cells follow (weight {:.7})",
                    crit[i],
                    concepts.len(),
                    inp.weights[i]
                ),
                cells: vec![],
                cause: String::new(),
            });
            continue;
        }
        let cause = if applied_from[i] != crit[i] && !applied_from[i].starts_with('(') {
            format!(
                "every cell of the row is raw score × {:.7}, the weight of '{}', instead of its own weight {:.7}: \
                 a spreadsheet reference to the weight cell copied down the rows without re-anchoring",
                applied[i], applied_from[i], inp.weights[i]
            )
        } else {
            format!(
                "the cells imply a weight of {:.7} that matches no criterion; own weight {:.7}",
                applied[i], inp.weights[i]
            )
        };
        findings.push(Finding {
            severity: Severity::Error,
            what: format!(
                "Wtd Score row '{}': {} of {} cells do not follow",
                crit[i],
                bad.len(),
                concepts.len()
            ),
            cells: bad,
            cause,
        });
    }

    findings
}

/// The totals: the printed ones against the sum of their printed weighted scores, against
/// the recomputed ones, the best possible total the applied weights allow, and the ranks
/// that move.
fn total_findings(
    inp: &AuditInputs,
    concepts: &[PrintedConceptView],
    applied: &[f64],
) -> Vec<Finding> {
    let p = inp.printed;
    let mut findings = Vec::new();
    // Totals: internal consistency (sum of printed wtd scores) and correctness.
    let internal_bad: Vec<CellDiff> = p
        .concepts
        .iter()
        .filter_map(|pc| {
            let sum: f64 = pc.wtd_scores.iter().filter_map(|s| printed_value(s)).sum();
            let d = printed_decimals(&pc.total).max(1) as i32;
            let tol = 0.5 * 10f64.powi(-d)
                + pc.wtd_scores
                    .iter()
                    .map(|s| 0.5 * 10f64.powi(-(printed_decimals(s) as i32)))
                    .sum::<f64>();
            let pt = printed_value(&pc.total)?;
            ((pt - sum).abs() > tol).then(|| CellDiff {
                cell: format!("{} / Total", pc.name),
                printed: pc.total.clone(),
                recomputed: sum,
                difference: pt - sum,
            })
        })
        .collect();
    if internal_bad.is_empty() {
        findings.push(Finding {
            severity: Severity::Ok,
            what:
                "every printed Total equals the sum of its printed Wtd Scores (to their rounding)"
                    .into(),
            cells: vec![],
            cause: String::new(),
        });
    } else {
        findings.push(Finding {
            severity: Severity::Error,
            what: format!(
                "{} printed Totals are not the sum of their printed Wtd Scores",
                internal_bad.len()
            ),
            cells: internal_bad,
            cause: "arithmetic or transcription error in the total".into(),
        });
    }
    let total_bad: Vec<CellDiff> = concepts
        .iter()
        .filter(|c| !c.total.correct)
        .map(|c| diff(format!("{} / Total score", c.name), &c.total))
        .collect();
    if !total_bad.is_empty() {
        let max = total_bad
            .iter()
            .map(|d| d.difference.abs())
            .fold(0.0, f64::max);
        findings.push(Finding {
            severity: Severity::Error,
            what: format!(
                "Total score: {} of {} totals do not follow (largest difference {:.4})",
                total_bad.len(),
                concepts.len(),
                max
            ),
            cells: total_bad,
            cause: "the totals add the faulty weighted-score rows above".into(),
        });
    }
    let applied_sum: f64 = applied.iter().sum();
    if let Alternatives::Ratings { score_max, .. } = &inp.study.alternatives {
        if (applied_sum - 1.0).abs() > 1e-3 {
            findings.push(Finding {
                severity: Severity::Error,
                what: format!(
                    "\"Total score (out of {score_max})\": the weights as applied sum to {applied_sum:.4}, \
                     so the best possible total is {:.3}, not {score_max}",
                    score_max * applied_sum
                ),
                cells: vec![],
                cause: "a consequence of the weight-reference error; with the correct weights (Σ = 1) totals are out of 10".into(),
            });
        }
    }
    // Rank changes.
    let moved: Vec<CellDiff> = concepts
        .iter()
        .filter(|c| c.printed_rank != c.recomputed_rank)
        .map(|c| CellDiff {
            cell: format!("{} / rank", c.name),
            printed: c.printed_rank.to_string(),
            recomputed: c.recomputed_rank as f64,
            difference: c.printed_rank as f64 - c.recomputed_rank as f64,
        })
        .collect();
    if !moved.is_empty() {
        let lead = |f: &dyn Fn(&PrintedConceptView) -> usize| {
            concepts
                .iter()
                .filter(|c| f(c) == 1)
                .map(|c| c.name.clone())
                .collect::<Vec<_>>()
                .join(", ")
        };
        findings.push(Finding {
            severity: Severity::Error,
            what: format!(
                "ranking: {} of {} concepts change rank; printed leader {}, recomputed leader {}",
                moved.len(),
                concepts.len(),
                lead(&|c| c.printed_rank),
                lead(&|c| c.recomputed_rank)
            ),
            cells: moved,
            cause: "follows from the faulty weighted scores".into(),
        });
    }

    findings
}

/// Naming: the trade study's codes against the genealogy chart (conflicts, swapped codes),
/// and codes the chart uses twice.
fn naming_findings(study: &AhpStudy) -> Vec<Finding> {
    let mut findings = Vec::new();
    if let (
        Some(g),
        Alternatives::Ratings {
            concepts: rated, ..
        },
    ) = (&study.genealogy, &study.alternatives)
    {
        let chart_code = |name: &str| {
            g.concepts
                .iter()
                .find(|c| c.name == name)
                .map(|c| c.code.clone())
        };
        let mut conflicts: Vec<(String, String, String, String, Vec<String>)> = Vec::new();
        for rc in rated {
            let (Some(link), Ok(tc)) = (&rc.genealogy, CcmCode::parse(&rc.code)) else {
                continue;
            };
            let Some(cc_raw) = chart_code(link) else {
                continue;
            };
            let Ok(cc) = CcmCode::parse(&cc_raw) else {
                continue;
            };
            let c = tc.conflicts_with(&cc);
            if !c.is_empty() {
                conflicts.push((rc.name.clone(), rc.code.clone(), link.clone(), cc_raw, c));
            }
        }
        for (k, (name, tcode, link, ccode, what)) in conflicts.iter().enumerate() {
            // Swapped with another conflicting concept?
            let swapped = conflicts.iter().enumerate().find(|(m, o)| {
                *m != k
                    && CcmCode::parse(&o.3)
                        .ok()
                        .zip(CcmCode::parse(tcode).ok())
                        .is_some_and(|(oc, tc)| tc.conflicts_with(&oc).is_empty())
                    && CcmCode::parse(&o.1)
                        .ok()
                        .zip(CcmCode::parse(ccode).ok())
                        .is_some_and(|(ot, cc)| ot.conflicts_with(&cc).is_empty())
            });
            let cause = match swapped {
                Some((_, o)) => format!(
                    "codes of '{}' and '{}' swapped between the table and the chart",
                    name, o.0
                ),
                None => {
                    "the table and the chart disagree; the chart is the later, 'living' document"
                        .into()
                }
            };
            findings.push(Finding {
                severity: Severity::Warning,
                what: format!("code of '{name}': table prints {tcode}, chart prints {ccode} for '{link}' ({})", what.join(", ")),
                cells: vec![],
                cause,
            });
        }
        // Codes used twice on the chart.
        for (i, a) in g.concepts.iter().enumerate() {
            for b in &g.concepts[i + 1..] {
                if a.code == b.code {
                    findings.push(Finding {
                        severity: Severity::Warning,
                        what: format!("chart gives '{}' and '{}' the same code {}", a.name, b.name, a.code),
                        cells: vec![],
                        cause: "the naming scheme (Table 2) is meant to identify each concept; one needs a sub-group digit".into(),
                    });
                }
            }
        }
        for (i, a) in g.subgroups.iter().enumerate() {
            for b in &g.subgroups[i + 1..] {
                if a.code == b.code {
                    findings.push(Finding {
                        severity: Severity::Warning,
                        what: format!(
                            "chart labels two sub-groups {}: '{}' and '{}'",
                            a.code, a.name, b.name
                        ),
                        cells: vec![],
                        cause: "duplicate sub-group code on the chart".into(),
                    });
                }
            }
        }
    }

    findings
}

/// Audit the report's printed tables (Fig. 3.3-1, Tables 4-5, the genealogy codes) against
/// their recomputation: the printed view cell by cell, and the findings in the order of the
/// steps (figure, consistency, weighted-score rows, totals and ranks, naming).
pub fn audit(inp: &AuditInputs) -> (PrintedView, Vec<Finding>) {
    let crit: Vec<&str> = inp.study.criteria.iter().map(|c| c.name.as_str()).collect();
    let p = inp.printed;

    // Fig. 3.3-1: column sums, normalised matrix, ranking column.
    let column_sums: Vec<Cell> = p
        .column_sums
        .iter()
        .zip(inp.column_sums)
        .map(|(s, v)| cell(s, *v, *v))
        .collect();
    let normalized_matrix: Vec<Vec<Cell>> = p
        .normalized_matrix
        .iter()
        .zip(inp.normalized)
        .map(|(pr, cr)| pr.iter().zip(cr).map(|(s, v)| cell(s, *v, *v)).collect())
        .collect();
    let ranking: Vec<Cell> = p
        .ranking
        .iter()
        .zip(inp.weights)
        .map(|(s, v)| cell(s, *v, *v))
        .collect();
    let mut findings = figure_findings(&crit, &column_sums, &normalized_matrix, &ranking);
    findings.extend(consistency_finding(inp));

    // Tables 4-5: weighted scores. Infer the weight each criterion row applied.
    let idx: Vec<Option<usize>> = p
        .concepts
        .iter()
        .map(|pc| inp.concept_names.iter().position(|nm| nm == &pc.name))
        .collect();
    let (applied, applied_from) = applied_weights(inp, &crit, &idx);
    let concepts = printed_concepts(inp, &idx, &applied);
    findings.extend(row_findings(inp, &crit, &concepts, &applied, &applied_from));
    findings.extend(total_findings(inp, &concepts, &applied));
    findings.extend(naming_findings(inp.study));

    let mut total_cells = 0;
    let mut reproduced_cells = 0;
    let mut count = |c: &Cell| {
        total_cells += 1;
        reproduced_cells += c.reproduces as usize;
    };
    column_sums
        .iter()
        .chain(ranking.iter())
        .chain(normalized_matrix.iter().flatten())
        .for_each(&mut count);
    for c in &concepts {
        c.wtd_scores.iter().for_each(&mut count);
        count(&c.total);
    }
    let view = PrintedView {
        column_sums,
        normalized_matrix,
        ranking,
        applied_weights: applied,
        applied_from,
        concepts,
        reproduced_cells,
        total_cells,
    };
    (view, findings)
}
