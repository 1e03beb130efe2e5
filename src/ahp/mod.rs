//! AHP capture-concept trade study (report section A 2-3): the engine.
//!
//! [`run`] takes a validated [`AhpStudy`] and returns [`AhpResults`]: criteria weights by
//! three methods with Saaty consistency, synthesis (ratings, or pairwise with distributive
//! and ideal modes), the printed-table view and audit, sensitivity, and the genealogy tree.
//! Pure: no terminal, no files, no recorder.
//!
//! Where to find things: `matrix` (priorities, λmax, CI/CR, RI tables, Saaty scale),
//! `study` (the scenario schema and its validation), `audit` (printed view, audit),
//! `sensitivity` (thresholds, sweeps, Monte Carlo), `genealogy` (CCM codes, family tree).

pub mod audit;
mod bench;
pub mod error;
pub mod genealogy;
pub mod matrix;
pub mod sensitivity;
pub mod study;

use serde::Serialize;

pub use bench::AhpBench;
pub use error::AhpError;
pub use study::AhpStudy;

use crate::monitor::Monitor;
use matrix::{
    consistency, from_rows, normalize_columns, priorities, ranks_desc, Consistency, PriorityMethod,
};
use study::Alternatives;

/// One value per priority method.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ByMethod<T> {
    pub eigenvector: T,
    pub geometric_mean: T,
    pub column_average: T,
}

impl<T> ByMethod<T> {
    pub fn build(mut f: impl FnMut(PriorityMethod) -> T) -> Self {
        ByMethod {
            eigenvector: f(PriorityMethod::Eigenvector),
            geometric_mean: f(PriorityMethod::GeometricMean),
            column_average: f(PriorityMethod::ColumnAverage),
        }
    }
    pub fn get(&self, m: PriorityMethod) -> &T {
        match m {
            PriorityMethod::Eigenvector => &self.eigenvector,
            PriorityMethod::GeometricMean => &self.geometric_mean,
            PriorityMethod::ColumnAverage => &self.column_average,
        }
    }
}

/// Analysis of one pairwise matrix.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MatrixAnalysis {
    pub labels: Vec<String>,
    pub matrix: Vec<Vec<f64>>,
    pub column_sums: Vec<f64>,
    pub normalized: Vec<Vec<f64>>,
    pub weights: ByMethod<Vec<f64>>,
    pub consistency: Consistency,
}

pub fn analyse(labels: &[String], rows: &[Vec<f64>], study: &AhpStudy) -> MatrixAnalysis {
    let a = from_rows(rows);
    let (column_sums, norm) = normalize_columns(&a);
    MatrixAnalysis {
        labels: labels.to_vec(),
        matrix: rows.to_vec(),
        column_sums,
        normalized: (0..a.nrows())
            .map(|i| norm.row(i).iter().copied().collect())
            .collect(),
        weights: ByMethod::build(|m| priorities(&a, m)),
        consistency: consistency(&a, &study.random_index, study.cr_threshold),
    }
}

/// One alternative's outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConceptResult {
    pub name: String,
    pub code: String,
    pub table: String,
    /// Raw scores (ratings) or local priorities by the study method (pairwise), per criterion.
    pub scores: Vec<f64>,
    /// Totals with the weights of each method (ratings: out of `score_max`; pairwise:
    /// distributive synthesis, Σ = 1).
    pub totals: ByMethod<f64>,
    pub ranks: ByMethod<usize>,
}

/// Pairwise-alternatives synthesis (only in `Pairwise` studies).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PairwiseSynthesis {
    /// One analysis per criterion.
    pub local: Vec<MatrixAnalysis>,
    /// Distributive mode: Σ_i w_i p_ij with local priorities summing to 1.
    pub distributive: Vec<f64>,
    /// Ideal mode: local priorities divided by their maximum, then Σ_i w_i p_ij / max_i,
    /// renormalised to Σ = 1 (Belton & Gear 1983; Saaty 1994).
    pub ideal: Vec<f64>,
    pub distributive_ranks: Vec<usize>,
    pub ideal_ranks: Vec<usize>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GenealogyResults {
    /// Parse of every code in the chart and the trade tables: (name, code, what it lacks or
    /// why it cannot be read).
    pub codes: Vec<CodeReport>,
    pub tree: Vec<genealogy::TreeRow>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CodeReport {
    pub source: String,
    pub name: String,
    pub code: String,
    pub missing: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AhpResults {
    pub name: String,
    pub description: String,
    pub source: String,
    pub method: PriorityMethod,
    pub criteria: MatrixAnalysis,
    /// Weights used for totals and sensitivity (the study method's).
    pub weights: Vec<f64>,
    pub concepts: Vec<ConceptResult>,
    pub pairwise: Option<PairwiseSynthesis>,
    pub printed: Option<audit::PrintedView>,
    pub audit: Vec<audit::Finding>,
    pub sensitivity: sensitivity::Sensitivity,
    pub genealogy: Option<GenealogyResults>,
    /// Criteria of the catalogue (Tables 1/3) and which study criterion covers each.
    pub catalogue: Vec<(String, Option<String>)>,
}

impl AhpResults {
    /// Concept indices sorted by the total of `m` (best first; ties in input order).
    pub fn order_by(&self, m: PriorityMethod) -> Vec<usize> {
        let mut idx: Vec<usize> = (0..self.concepts.len()).collect();
        idx.sort_by(|&a, &b| {
            self.concepts[b]
                .totals
                .get(m)
                .total_cmp(self.concepts[a].totals.get(m))
        });
        idx
    }
}

/// Names, codes, tables, the score matrix `S[j][i]` and the pairwise synthesis (if any).
type AltData = (
    Vec<String>,
    Vec<String>,
    Vec<String>,
    Vec<Vec<f64>>,
    Option<PairwiseSynthesis>,
);

/// The alternatives' score matrix `S[j][i]` (rated concepts: their scores; pairwise
/// alternatives: their local priorities under each criterion) and, for pairwise ones, the
/// distributive and ideal synthesis with the criteria `weights`.
fn alternatives(study: &AhpStudy, method: PriorityMethod, weights: &[f64]) -> AltData {
    match &study.alternatives {
        Alternatives::Ratings { concepts, .. } => (
            concepts.iter().map(|c| c.name.clone()).collect(),
            concepts.iter().map(|c| c.code.clone()).collect(),
            concepts.iter().map(|c| c.table.clone()).collect(),
            concepts.iter().map(|c| c.scores.clone()).collect(),
            None,
        ),
        Alternatives::Pairwise { names, matrices } => {
            let local: Vec<MatrixAnalysis> =
                matrices.iter().map(|m| analyse(names, m, study)).collect();
            let s: Vec<Vec<f64>> = (0..names.len())
                .map(|j| local.iter().map(|la| la.weights.get(method)[j]).collect())
                .collect();
            let distributive = sensitivity::totals(weights, &s);
            let ideal_s: Vec<Vec<f64>> = (0..names.len())
                .map(|j| {
                    local
                        .iter()
                        .map(|la| {
                            let w = la.weights.get(method);
                            w[j] / w.iter().copied().fold(f64::MIN, f64::max)
                        })
                        .collect()
                })
                .collect();
            let raw_ideal = sensitivity::totals(weights, &ideal_s);
            let sum: f64 = raw_ideal.iter().sum();
            let ideal: Vec<f64> = raw_ideal.iter().map(|v| v / sum).collect();
            let syn = PairwiseSynthesis {
                distributive_ranks: ranks_desc(&distributive),
                ideal_ranks: ranks_desc(&ideal),
                local,
                distributive,
                ideal,
            };
            (
                names.clone(),
                vec![String::new(); names.len()],
                vec![String::new(); names.len()],
                s,
                Some(syn),
            )
        }
    }
}

/// The genealogy part (section E): every code's gaps against the full form, and the chart's
/// tree with the rated concepts' totals and ranks by `method` where they link into it.
fn genealogy_results(
    study: &AhpStudy,
    g: &genealogy::GenealogyChart,
    concepts: &[ConceptResult],
    method: PriorityMethod,
) -> GenealogyResults {
    let mut codes = Vec::new();
    let mut push = |source: &str, name: &str, code: &str| {
        let missing = match genealogy::CcmCode::parse(code) {
            Ok(c) => c.missing(),
            Err(e) => vec![format!("unreadable: {e}")],
        };
        codes.push(CodeReport {
            source: source.into(),
            name: name.into(),
            code: code.into(),
            missing,
        });
    };
    for c in &g.concepts {
        push("chart", &c.name, &c.code);
    }
    if let Alternatives::Ratings {
        concepts: rated, ..
    } = &study.alternatives
    {
        for c in rated {
            if !c.code.is_empty() {
                push(&c.table, &c.name, &c.code);
            }
        }
    }
    let links: Vec<(String, genealogy::TradeLink)> = match &study.alternatives {
        Alternatives::Ratings {
            concepts: rated, ..
        } => rated
            .iter()
            .enumerate()
            .filter_map(|(j, c)| {
                c.genealogy.clone().map(|l| {
                    (
                        l,
                        genealogy::TradeLink {
                            concept: c.name.clone(),
                            total: concepts[j].totals.get(method).to_owned(),
                            rank: *concepts[j].ranks.get(method),
                        },
                    )
                })
            })
            .collect(),
        Alternatives::Pairwise { .. } => Vec::new(),
    };
    GenealogyResults {
        codes,
        tree: genealogy::build_tree(g, &links),
    }
}

/// Run the study. Cancelling (through `monitor`) cuts the Monte Carlo short; the results
/// then say so (`sensitivity.monte_carlo.complete == false`).
pub fn run(study: &AhpStudy, monitor: &dyn Monitor) -> AhpResults {
    let labels: Vec<String> = study.criteria.iter().map(|c| c.name.clone()).collect();
    monitor.report(0.0, "criteria weights");
    let crit = analyse(&labels, &study.criteria_matrix, study);
    let method = study.priority_method;
    let weights = crit.weights.get(method).clone();

    let (names, codes, tables, scores, pairwise) = alternatives(study, method, &weights);
    let totals_by: ByMethod<Vec<f64>> =
        ByMethod::build(|m| sensitivity::totals(crit.weights.get(m), &scores));
    let ranks_by: ByMethod<Vec<usize>> = ByMethod::build(|m| ranks_desc(totals_by.get(m)));
    let concepts: Vec<ConceptResult> = (0..names.len())
        .map(|j| ConceptResult {
            name: names[j].clone(),
            code: codes[j].clone(),
            table: tables[j].clone(),
            scores: scores[j].clone(),
            totals: ByMethod::build(|m| totals_by.get(m)[j]),
            ranks: ByMethod::build(|m| ranks_by.get(m)[j]),
        })
        .collect();

    monitor.report(0.05, "audit of the printed tables");
    let (printed, audit) = match &study.printed {
        Some(p) => {
            let w = crit.weights.get(p.method).clone();
            let (view, findings) = audit::audit(&audit::AuditInputs {
                study,
                printed: p,
                column_sums: &crit.column_sums,
                normalized: &crit.normalized,
                weights: &w,
                scores: &scores,
                concept_names: &names,
                consistency: &crit.consistency,
            });
            (Some(view), findings)
        }
        None => (None, Vec::new()),
    };

    monitor.report(0.1, "rank-reversal thresholds and sweeps");
    let thresholds = (0..labels.len())
        .map(|k| sensitivity::threshold(&weights, &scores, &names, &labels[k], k))
        .collect();
    let sweeps = (0..labels.len())
        .map(|k| {
            sensitivity::sweep(
                &weights,
                &scores,
                &labels[k],
                k,
                study.sensitivity.sweep_points,
            )
        })
        .collect();
    let ri = study.random_index.clone();
    let cr_of = move |a: &nalgebra::DMatrix<f64>| consistency(a, &ri, 1.0).cr;
    let mc = sensitivity::monte_carlo(
        &study.criteria_matrix,
        &scores,
        method,
        study.sensitivity.monte_carlo_samples,
        study.sensitivity.seed,
        study.sensitivity.judgement_steps,
        &cr_of,
        study.cr_threshold,
        monitor,
    );
    let lead = sensitivity::leader(&sensitivity::totals(&weights, &scores));

    let genealogy = study
        .genealogy
        .as_ref()
        .map(|g| genealogy_results(study, g, &concepts, method));
    let catalogue = study
        .criteria_catalogue
        .iter()
        .map(|e| {
            (
                e.name.clone(),
                study
                    .criteria
                    .iter()
                    .find(|c| c.covers.contains(&e.name))
                    .map(|c| c.name.clone()),
            )
        })
        .collect();
    monitor.report(1.0, "done");
    AhpResults {
        name: study.name.clone(),
        description: study.description.clone(),
        source: study.source.clone(),
        method,
        criteria: crit,
        weights,
        concepts,
        pairwise,
        printed,
        audit,
        sensitivity: sensitivity::Sensitivity {
            leader: names[lead].clone(),
            thresholds,
            sweeps,
            monte_carlo: mc,
        },
        genealogy,
        catalogue,
    }
}
