//! The AHP study as text: weights and consistency, the printed view, the recomputed ranking,
//! the audit, sensitivity and the genealogy tree.

use std::fmt::Write;

use crate::ahp::audit::{Cell, Finding, PrintedView, Severity};
use crate::ahp::genealogy::NodeKind;
use crate::ahp::{AhpResults, GenealogyResults, MatrixAnalysis, PairwiseSynthesis};

use super::fmt_opt;

fn mark(c: &Cell) -> &'static str {
    match (c.reproduces, c.correct) {
        (_, true) => " ",
        (true, false) => "*",
        (false, false) => "!",
    }
}

fn trunc(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(n.saturating_sub(1)).collect();
        t.push('…');
        t
    }
}

/// Full text report of an AHP run (the `mxer run` table).
pub fn ahp_table(r: &AhpResults) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "AHP trade study: {}", r.name);
    if !r.source.is_empty() {
        let _ = writeln!(o, "source: {}", r.source);
    }
    let _ = writeln!(
        o,
        "totals, ranks and sensitivity use the {} weights",
        r.method.label()
    );
    criteria(&mut o, &r.criteria);
    if let Some(p) = &r.pairwise {
        pairwise(&mut o, r, p);
    }
    if let Some(pv) = &r.printed {
        printed(&mut o, pv, &r.criteria.labels);
    }
    ranking(&mut o, r);
    if !r.audit.is_empty() {
        audit(&mut o, &r.audit);
    }
    sensitivity(&mut o, r);
    if let Some(g) = &r.genealogy {
        genealogy(&mut o, g);
    }
    if !r.catalogue.is_empty() {
        let _ = writeln!(o, "\n== Criteria catalogue (report Tables 1 and 3) ==");
        for (name, used) in &r.catalogue {
            let _ = writeln!(
                o,
                "  {:<32} {}",
                name,
                used.as_deref()
                    .map_or("not used by the study".to_string(), |u| format!("-> {u}"))
            );
        }
    }
    o
}

/// The pairwise alternatives: local priorities and consistency per criterion, then the
/// distributive and ideal syntheses with their ranks.
fn pairwise(o: &mut String, r: &AhpResults, p: &PairwiseSynthesis) {
    let c = &r.criteria;
    let _ = writeln!(o, "\n== Pairwise alternatives ==");
    for (li, la) in p.local.iter().enumerate() {
        let w = la.weights.get(r.method);
        let _ = writeln!(
            o,
            "{:<24} local {}   CR = {}",
            trunc(&c.labels[li], 24),
            w.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(" "),
            fmt_opt(la.consistency.cr, 3)
        );
    }
    let _ = writeln!(
        o,
        "{:<24} {:>12} {:>5} {:>8} {:>5}",
        "alternative", "distributive", "rank", "ideal", "rank"
    );
    for (j, cn) in r.concepts.iter().enumerate() {
        let _ = writeln!(
            o,
            "{:<24} {:>12.4} {:>5} {:>8.4} {:>5}",
            trunc(&cn.name, 24),
            p.distributive[j],
            p.distributive_ranks[j],
            p.ideal[j],
            p.ideal_ranks[j]
        );
    }
}

/// The printed view as the report printed it: which cells reproduce, the weights its
/// weighted-score rows applied, and the printed against the recomputed totals.
fn printed(o: &mut String, pv: &PrintedView, labels: &[String]) {
    let _ = writeln!(o, "\n== Printed view (as the report printed it) ==");
    let _ = writeln!(
            o,
            "mark: ' ' follows from the inputs   '*' reproduced only with the report's faulty weights   '!' not reproduced"
        );
    let _ = writeln!(
        o,
        "{} of {} printed cells reproduced at their printed digits",
        pv.reproduced_cells, pv.total_cells
    );
    let _ = writeln!(
        o,
        "Sum row:   {}",
        pv.column_sums
            .iter()
            .map(|x| format!("{}{}", x.printed, mark(x)))
            .collect::<Vec<_>>()
            .join(" ")
    );
    let _ = writeln!(o, "normalised matrix | Ranking");
    for (i, row) in pv.normalized_matrix.iter().enumerate() {
        let _ = writeln!(
            o,
            "  {} | {}{}",
            row.iter()
                .map(|x| format!("{:>9}{}", x.printed, mark(x)))
                .collect::<Vec<_>>()
                .join(""),
            pv.ranking[i].printed,
            mark(&pv.ranking[i])
        );
    }
    let _ = writeln!(
        o,
        "weight applied per Wtd Score row (inferred from the printed cells):"
    );
    for (i, l) in labels.iter().enumerate() {
        let own = *l == pv.applied_from[i];
        let _ = writeln!(
            o,
            "  {:<40} {:.7}{}",
            trunc(l, 40),
            pv.applied_weights[i],
            if own {
                String::new()
            } else {
                format!("  <- weight of '{}'", pv.applied_from[i])
            }
        );
    }
    let _ = writeln!(
        o,
        "{:<22} printed Wtd Scores  {:>10} {:>10} {:>5} {:>5}",
        "concept", "printed", "recomputed", "p.rk", "r.rk"
    );
    for cv in &pv.concepts {
        let _ = writeln!(
            o,
            "{:<22} {} {:>10}{} {:>10.4} {:>5} {:>5}",
            trunc(&cv.name, 22),
            cv.wtd_scores
                .iter()
                .map(|x| format!("{:>9}{}", x.printed, mark(x)))
                .collect::<Vec<_>>()
                .join(""),
            cv.total.printed,
            mark(&cv.total),
            cv.total.recomputed,
            cv.printed_rank,
            cv.recomputed_rank
        );
    }
}

/// The audit of the printed tables: each finding with its likely cause and first cells.
fn audit(o: &mut String, findings: &[Finding]) {
    let _ = writeln!(o, "\n== Audit of the printed tables ==");
    for f in findings {
        let tag = match f.severity {
            Severity::Error => "ERROR",
            Severity::Warning => "WARN ",
            Severity::Ok => "ok   ",
        };
        let _ = writeln!(o, "[{tag}] {}", f.what);
        if !f.cause.is_empty() {
            let _ = writeln!(o, "        likely cause: {}", f.cause);
        }
        for d in f.cells.iter().take(4) {
            let _ = writeln!(
                o,
                "        {:<60} printed {:>10}  recomputed {:>10.6}  diff {:+.6}",
                trunc(&d.cell, 60),
                d.printed,
                d.recomputed,
                d.difference
            );
        }
        if f.cells.len() > 4 {
            let _ = writeln!(
                o,
                "        … and {} more cells (see --format json)",
                f.cells.len() - 4
            );
        }
    }
}

/// The genealogy tree (CCM naming scheme) and the codes read incompletely.
fn genealogy(o: &mut String, g: &GenealogyResults) {
    let _ = writeln!(o, "\n== Genealogy (CCM naming scheme, report Table 2) ==");
    for row in &g.tree {
        let indent = "  ".repeat(row.depth);
        let head = match row.kind {
            NodeKind::Family => format!("{indent}{} {}", row.code, row.name),
            NodeKind::Subgroup => format!("{indent}.{} {}", row.code, row.name),
            NodeKind::Concept => format!("{indent}- {} [{}]", row.name, row.code),
        };
        let mut tail = String::new();
        if let Some(t) = &row.trade {
            let _ = write!(
                tail,
                "  score {:.4} rank {} ({})",
                t.total, t.rank, t.concept
            );
        }
        if !row.crosses.is_empty() {
            let _ = write!(tail, "  also: {}", row.crosses.join(", "));
        }
        let _ = writeln!(o, "{head}{tail}");
    }
    let incomplete: Vec<_> = g.codes.iter().filter(|c| !c.missing.is_empty()).collect();
    let _ = writeln!(
        o,
        "codes read: {}; incomplete: {}",
        g.codes.len(),
        incomplete.len()
    );
    for c in incomplete {
        let _ = writeln!(
            o,
            "  {:<8} {:<26} {:<20} {}",
            trunc(&c.source, 8),
            trunc(&c.name, 26),
            c.code,
            c.missing.join("; ")
        );
    }
}

/// The criteria weights by the three methods and the matrix's consistency.
fn criteria(o: &mut String, c: &MatrixAnalysis) {
    let _ = writeln!(
        o,
        "\n== Criteria weights ({}×{} pairwise matrix) ==",
        c.labels.len(),
        c.labels.len()
    );
    let _ = writeln!(
        o,
        "{:<40} {:>11} {:>9} {:>9}",
        "criterion", "eigenvector", "geo-mean", "col-avg"
    );
    for (i, l) in c.labels.iter().enumerate() {
        let _ = writeln!(
            o,
            "{:<40} {:>11.4} {:>9.4} {:>9.4}",
            trunc(l, 40),
            c.weights.eigenvector[i],
            c.weights.geometric_mean[i],
            c.weights.column_average[i]
        );
    }
    let k = &c.consistency;
    let _ = writeln!(
        o,
        "λmax = {:.4}   CI = {:.4}   RI = {}   CR = {}   (RI: {})",
        k.lambda_max,
        k.ci,
        fmt_opt(k.ri, 2),
        fmt_opt(k.cr, 4),
        k.ri_source
    );
    if k.exceeds_threshold {
        let _ = writeln!(
            o,
            "WARNING: CR {} exceeds {:.2}: the judgements are not consistent enough; revise the matrix",
            fmt_opt(k.cr, 4),
            k.threshold
        );
    } else {
        let _ = writeln!(
            o,
            "CR within {:.2}: judgements acceptably consistent",
            k.threshold
        );
    }
}

/// The recomputed ranking (each criterion with its own weight), by the three methods.
fn ranking(o: &mut String, r: &AhpResults) {
    let _ = writeln!(
        o,
        "\n== Recomputed ranking (same inputs, each criterion with its own weight) =="
    );
    let order = r.order_by(r.method);
    let _ = writeln!(
        o,
        "{:>4} {:<24} {:<14} {:>9} {:>9} {:>9}",
        "rank", "concept", "code", "eigenvec", "geo-mean", "col-avg"
    );
    for j in order {
        let cn = &r.concepts[j];
        let _ = writeln!(
            o,
            "{:>4} {:<24} {:<14} {:>9.4} {:>9.4} {:>9.4}",
            cn.ranks.get(r.method),
            trunc(&cn.name, 24),
            trunc(&cn.code, 14),
            cn.totals.eigenvector,
            cn.totals.geometric_mean,
            cn.totals.column_average
        );
    }
}

/// Sensitivity: each criterion's weight range that keeps the leader, and the Monte Carlo
/// over the judgements.
fn sensitivity(o: &mut String, r: &AhpResults) {
    let s = &r.sensitivity;
    let _ = writeln!(o, "\n== Sensitivity (leader: {}) ==", s.leader);
    let _ = writeln!(
        o,
        "{:<40} {:>7}  leader stays for  overtaken by (below / above)",
        "criterion", "weight"
    );
    for t in &s.thresholds {
        let _ = writeln!(
            o,
            "{:<40} {:>7.4}  [{:.4}, {:.4}]  {} / {}",
            trunc(&t.criterion, 40),
            t.weight,
            t.low,
            t.high,
            t.below.as_deref().unwrap_or("-"),
            t.above.as_deref().unwrap_or("-")
        );
    }
    let mc = &s.monte_carlo;
    let _ = writeln!(
        o,
        "Monte Carlo: {} samples{}, seed {}, each judgement moved up to ±{} Saaty step(s); {:.1}% of perturbed matrices have CR > {:.2}",
        mc.samples,
        if mc.complete { "" } else { " (cancelled)" },
        mc.seed,
        mc.judgement_steps,
        100.0 * mc.share_cr_exceeded,
        r.criteria.consistency.threshold
    );
    let mut by_p: Vec<usize> = (0..r.concepts.len()).collect();
    by_p.sort_by(|&a, &b| mc.p_first[b].total_cmp(&mc.p_first[a]));
    for j in by_p.into_iter().filter(|&j| mc.p_first[j] > 0.0) {
        let _ = writeln!(
            o,
            "  P(first) {:>6.3}   mean rank {:>5.2}   {}",
            mc.p_first[j], mc.mean_rank[j], r.concepts[j].name
        );
    }
}

impl super::Table for crate::ahp::AhpBench {
    fn table(r: &crate::ahp::AhpResults) -> String {
        ahp_table(r)
    }
}
