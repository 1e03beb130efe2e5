//! The AHP trade-study scenario (report section A 2-3): what a RON file of the `Ahp`
//! workbench holds, with its post-parse validation.

use serde::{Deserialize, Serialize};

use super::genealogy::{CcmCode, GenealogyChart};
use super::matrix::{PriorityMethod, RandomIndex};
use crate::validate::{Checker, Validate};

fn default_priority_method() -> PriorityMethod {
    PriorityMethod::Eigenvector
}
fn default_random_index() -> RandomIndex {
    RandomIndex::Saaty1980
}
fn default_cr_threshold() -> f64 {
    0.10
}

/// One AHP study: criteria, their pairwise matrix, the alternatives and how to synthesise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AhpStudy {
    pub name: String,
    pub description: String,
    /// Where the inputs come from (report, table, figure).
    #[serde(default)]
    pub source: String,
    /// Method that drives totals, ranks and sensitivity (default `Eigenvector`). All three
    /// methods are always computed and shown side by side.
    #[serde(default = "default_priority_method")]
    pub priority_method: PriorityMethod,
    /// RI table used for CR (default `Saaty1980`).
    #[serde(default = "default_random_index")]
    pub random_index: RandomIndex,
    /// CR above this is flagged (default 0.10, Saaty's rule), dimensionless, in (0, 1].
    #[serde(default = "default_cr_threshold")]
    pub cr_threshold: f64,
    /// The criteria compared in `criteria_matrix`, in matrix order.
    pub criteria: Vec<Criterion>,
    /// `criteria_matrix[i][j]`: importance of criterion i over j, Saaty scale 1/9..9,
    /// reciprocal (`a_ji = 1/a_ij`, checked to 1e-4 relative), unit diagonal.
    pub criteria_matrix: Vec<Vec<f64>>,
    /// How alternatives are scored against the criteria.
    pub alternatives: Alternatives,
    /// Criteria definitions the study draws on (report Tables 1 and 3), used or not.
    #[serde(default)]
    pub criteria_catalogue: Vec<CatalogueEntry>,
    /// What the report printed, transcribed as text so the printed digits are kept; the
    /// audit compares it against a recomputation from the inputs.
    #[serde(default)]
    pub printed: Option<PrintedTables>,
    #[serde(default)]
    pub sensitivity: SensitivityConfig,
    /// The concept genealogy chart (report section A 2.0, Table 2 naming scheme).
    #[serde(default)]
    pub genealogy: Option<GenealogyChart>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Criterion {
    pub name: String,
    #[serde(default)]
    pub definition: String,
    /// Names of catalogue criteria (Tables 1/3) this study criterion stands for.
    #[serde(default)]
    pub covers: Vec<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CatalogueEntry {
    pub name: String,
    pub definition: String,
    /// Report tables that list it, e.g. `["Table 1", "Table 3"]`.
    pub tables: Vec<String>,
}

/// Ratings mode (absolute scores) or pairwise comparison of alternatives.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Alternatives {
    /// Each concept gets a raw score per criterion; total = Σ weight × score (report Tables 4-5).
    Ratings {
        /// Scores must lie in this range (the report: 1-10), inclusive.
        score_min: f64,
        score_max: f64,
        concepts: Vec<RatedConcept>,
    },
    /// One pairwise matrix of the alternatives per criterion (classic AHP).
    Pairwise {
        names: Vec<String>,
        /// `matrices[k]` compares the alternatives under criterion k.
        matrices: Vec<Vec<Vec<f64>>>,
    },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RatedConcept {
    pub name: String,
    /// CCM code as the trade-study table prints it (may be incomplete, e.g. `T073`).
    #[serde(default)]
    pub code: String,
    /// Which report table lists it (e.g. "Table 4").
    #[serde(default)]
    pub table: String,
    /// Name of the matching entry in the genealogy chart, if any.
    #[serde(default)]
    pub genealogy: Option<String>,
    /// Raw score per criterion, in criteria order.
    pub scores: Vec<f64>,
}

/// The report's printed numbers, as printed (strings keep the printed digits).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrintedTables {
    /// Where they were printed (e.g. "Fig. 3.3-1, Tables 4-5").
    #[serde(default)]
    pub source: String,
    /// Priority method the printed tables used (the report: `ColumnAverage`, its "Ranking"
    /// column is the row mean of the normalised matrix).
    pub method: PriorityMethod,
    /// The "Sum" row under the criteria matrix.
    pub column_sums: Vec<String>,
    /// The column-normalised matrix.
    pub normalized_matrix: Vec<Vec<String>>,
    /// The "Ranking" column (criteria weights), also the tables' "Weighting Score" column.
    pub ranking: Vec<String>,
    /// Per concept: its printed "Wtd Score" per criterion and "Total score (out of 10)".
    pub concepts: Vec<PrintedConcept>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrintedConcept {
    pub name: String,
    pub wtd_scores: Vec<String>,
    pub total: String,
}

fn default_sweep_points() -> usize {
    41
}
fn default_mc_samples() -> usize {
    2000
}
fn default_seed() -> u64 {
    2007
}
fn default_steps() -> u32 {
    1
}

/// Sensitivity settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensitivityConfig {
    /// Points in each one-at-a-time weight sweep over [0, 1] (default 41), 2..=1001.
    #[serde(default = "default_sweep_points")]
    pub sweep_points: usize,
    /// Monte Carlo samples of perturbed judgements (default 2000), 0..=1 000 000.
    #[serde(default = "default_mc_samples")]
    pub monte_carlo_samples: usize,
    /// Seed of the Monte Carlo generator (default 2007). Same seed, same result.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Each judgement moves by up to this many Saaty-scale steps, uniformly (default 1), 1..=8.
    #[serde(default = "default_steps")]
    pub judgement_steps: u32,
}

impl Default for SensitivityConfig {
    fn default() -> Self {
        Self {
            sweep_points: default_sweep_points(),
            monte_carlo_samples: default_mc_samples(),
            seed: default_seed(),
            judgement_steps: default_steps(),
        }
    }
}

/// Parse a printed number ("0.3992444"); None if it is not one.
pub fn printed_value(s: &str) -> Option<f64> {
    s.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Decimals shown in a printed number ("0.3992444" → 7, "2.21389" → 5, "7" → 0).
pub fn printed_decimals(s: &str) -> usize {
    s.trim().split_once('.').map_or(0, |(_, frac)| frac.len())
}

/// Validate a square reciprocal pairwise matrix of order `n` at `field`.
pub fn check_pairwise(c: &mut Checker, field: &str, m: &[Vec<f64>], n: usize, what: &str) {
    if m.len() != n {
        c.fail(
            field,
            format!("has {} rows", m.len()),
            format!("{n} rows, one per {what}"),
            format!("the matrix must be {n}×{n}"),
        );
        return;
    }
    let mut shape_ok = true;
    for (i, row) in m.iter().enumerate() {
        if row.len() != n {
            c.fail(
                &format!("{field}[{i}]"),
                format!("has {} entries", row.len()),
                format!("{n} entries (the matrix must be square, {n}×{n})"),
                "",
            );
            shape_ok = false;
        }
    }
    if !shape_ok {
        return;
    }
    let mut values_ok = true;
    for (i, row) in m.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            // Saaty's scale 1/9..9, with room for printed reciprocals such as 0.1111111.
            if !v.is_finite() || !(1.0 / 9.0 - 1e-6..=9.0 + 1e-6).contains(&v) {
                let problem = if v.is_nan() {
                    "is NaN".to_string()
                } else {
                    format!("is {v}")
                };
                c.fail(
                    &format!("{field}[{i}][{j}]"),
                    problem,
                    "a judgement on Saaty's scale, a finite number in [1/9, 9]",
                    "1 = equal importance, 9 = extreme; the mirror entry holds the reciprocal",
                );
                values_ok = false;
            }
        }
    }
    if !values_ok {
        return;
    }
    #[allow(clippy::needless_range_loop)] // a_ij against a_ji: both indices are needed
    for i in 0..n {
        if (m[i][i] - 1.0).abs() > 1e-9 {
            c.fail(
                &format!("{field}[{i}][{i}]"),
                format!("is {}", m[i][i]),
                "1 on the diagonal",
                "an element is equal to itself",
            );
        }
        for j in (i + 1)..n {
            let prod = m[i][j] * m[j][i];
            if (prod - 1.0).abs() > 1e-4 {
                c.fail(
                    &format!("{field}[{j}][{i}]"),
                    format!(
                        "is {} but [{i}][{j}] is {} (product {prod:.6})",
                        m[j][i], m[i][j]
                    ),
                    format!("the reciprocal 1/{} = {:.7}", m[i][j], 1.0 / m[i][j]),
                    "a pairwise matrix is reciprocal: a_ji = 1/a_ij",
                );
            }
        }
    }
}

impl Validate for AhpStudy {
    fn validate(&self, c: &mut Checker) {
        if self.name.trim().is_empty() {
            c.fail("name", "is empty", "a short name", "");
        }
        c.finite_in("cr_threshold", self.cr_threshold, 1e-6, 1.0, "");
        let n = self.criteria.len();
        if n < 2 {
            c.fail(
                "criteria",
                format!("has {n} entries"),
                "at least 2 criteria",
                "AHP compares criteria in pairs",
            );
            return;
        }
        if let RandomIndex::Custom(t) = &self.random_index {
            for (k, v) in t.iter().enumerate() {
                c.at("random_index", |c| {
                    c.finite_in(&format!("Custom[{k}]"), *v, 0.0, 10.0, "")
                });
            }
        }
        if self.random_index.max_n() < n {
            c.fail(
                "random_index",
                format!(
                    "covers n ≤ {} but there are {n} criteria",
                    self.random_index.max_n()
                ),
                "a table covering the matrix order",
                "use AlonsoLamata2006 (n ≤ 15) or a Custom table",
            );
        }
        for (i, cr) in self.criteria.iter().enumerate() {
            if cr.name.trim().is_empty() {
                c.fail(
                    &format!("criteria[{i}].name"),
                    "is empty",
                    "a criterion name",
                    "",
                );
            }
            if self.criteria[..i].iter().any(|o| o.name == cr.name) {
                c.fail(
                    &format!("criteria[{i}].name"),
                    format!("repeats {:?}", cr.name),
                    "unique names",
                    "",
                );
            }
            for (k, cov) in cr.covers.iter().enumerate() {
                if !self.criteria_catalogue.is_empty()
                    && !self.criteria_catalogue.iter().any(|e| &e.name == cov)
                {
                    c.fail(
                        &format!("criteria[{i}].covers[{k}]"),
                        format!("names {cov:?}, which is not in criteria_catalogue"),
                        "the name of a catalogue entry",
                        "check the spelling against criteria_catalogue",
                    );
                }
            }
        }
        check_pairwise(c, "criteria_matrix", &self.criteria_matrix, n, "criterion");
        c.at("alternatives", |c| self.alternatives.check(c, n));
        c.at("sensitivity", |c| {
            let s = &self.sensitivity;
            if !(2..=1001).contains(&s.sweep_points) {
                c.fail(
                    "sweep_points",
                    format!("is {}", s.sweep_points),
                    "2..=1001",
                    "",
                );
            }
            if s.monte_carlo_samples > 1_000_000 {
                c.fail(
                    "monte_carlo_samples",
                    format!("is {}", s.monte_carlo_samples),
                    "0..=1000000",
                    "",
                );
            }
            if !(1..=8).contains(&s.judgement_steps) {
                c.fail(
                    "judgement_steps",
                    format!("is {}", s.judgement_steps),
                    "1..=8 Saaty-scale steps",
                    "",
                );
            }
        });
        if let Some(p) = &self.printed {
            c.at("printed", |c| p.check(c, self));
        }
        if let Some(g) = &self.genealogy {
            c.at("genealogy", |c| g.validate(c));
            if let Alternatives::Ratings { concepts, .. } = &self.alternatives {
                for (j, con) in concepts.iter().enumerate() {
                    if let Some(link) = &con.genealogy {
                        if !g.concepts.iter().any(|gc| &gc.name == link)
                            && !g.subgroups.iter().any(|sg| &sg.name == link)
                        {
                            c.fail(
                                &format!("alternatives.concepts[{j}].genealogy"),
                                format!("names {link:?}, which is not in the genealogy chart"),
                                "the name of a genealogy concept or sub-group",
                                "",
                            );
                        }
                    }
                }
            }
        }
        if let Alternatives::Ratings { concepts, .. } = &self.alternatives {
            for (j, con) in concepts.iter().enumerate() {
                if !con.code.is_empty() {
                    if let Err(e) = CcmCode::parse(&con.code) {
                        c.fail(
                            &format!("alternatives.concepts[{j}].code"),
                            e.to_string(),
                            "a CCM code such as CCM.T074b.P03x.P",
                            "",
                        );
                    }
                }
            }
        }
    }
}

impl Alternatives {
    fn check(&self, c: &mut Checker, n: usize) {
        match self {
            Alternatives::Ratings {
                score_min,
                score_max,
                concepts,
            } => {
                let lo_ok = c.at("", |c| c.finite_in("score_min", *score_min, -1e6, 1e6, ""));
                let hi_ok = c.at("", |c| c.finite_in("score_max", *score_max, -1e6, 1e6, ""));
                if lo_ok && hi_ok && score_min >= score_max {
                    c.fail(
                        "score_max",
                        format!("is {score_max}, not above score_min {score_min}"),
                        "score_max > score_min",
                        "",
                    );
                }
                if concepts.is_empty() {
                    c.fail("concepts", "is empty", "at least one concept", "");
                }
                for (j, con) in concepts.iter().enumerate() {
                    let f = format!("concepts[{j}]");
                    if concepts[..j].iter().any(|o| o.name == con.name) {
                        c.fail(
                            &format!("{f}.name"),
                            format!("repeats {:?}", con.name),
                            "unique names",
                            "",
                        );
                    }
                    if con.scores.len() != n {
                        c.fail(
                            &format!("{f}.scores"),
                            format!("has {} scores ({})", con.scores.len(), con.name),
                            format!("{n} scores, one per criterion"),
                            "",
                        );
                        continue;
                    }
                    for (i, s) in con.scores.iter().enumerate() {
                        c.finite_in(&format!("{f}.scores[{i}]"), *s, *score_min, *score_max, "");
                    }
                }
            }
            Alternatives::Pairwise { names, matrices } => {
                if names.len() < 2 {
                    c.fail(
                        "names",
                        format!("has {} entries", names.len()),
                        "at least 2 alternatives",
                        "",
                    );
                    return;
                }
                if matrices.len() != n {
                    c.fail(
                        "matrices",
                        format!("has {} matrices", matrices.len()),
                        format!("{n} matrices, one per criterion"),
                        "",
                    );
                    return;
                }
                for (k, m) in matrices.iter().enumerate() {
                    check_pairwise(c, &format!("matrices[{k}]"), m, names.len(), "alternative");
                }
            }
        }
    }
}

impl PrintedTables {
    fn check(&self, c: &mut Checker, study: &AhpStudy) {
        let n = study.criteria.len();
        let num = |c: &mut Checker, field: &str, s: &str| {
            if printed_value(s).is_none() {
                c.fail(
                    field,
                    format!("is {s:?}"),
                    "a number as printed, e.g. \"0.3992444\"",
                    "",
                );
            }
        };
        let len = |c: &mut Checker, field: &str, got: usize| {
            if got != n {
                c.fail(
                    field,
                    format!("has {got} entries"),
                    format!("{n}, one per criterion"),
                    "",
                );
            }
        };
        len(c, "column_sums", self.column_sums.len());
        len(c, "ranking", self.ranking.len());
        len(c, "normalized_matrix", self.normalized_matrix.len());
        for (k, s) in self.column_sums.iter().enumerate() {
            num(c, &format!("column_sums[{k}]"), s);
        }
        for (k, s) in self.ranking.iter().enumerate() {
            num(c, &format!("ranking[{k}]"), s);
        }
        for (i, row) in self.normalized_matrix.iter().enumerate() {
            len(c, &format!("normalized_matrix[{i}]"), row.len());
            for (j, s) in row.iter().enumerate() {
                num(c, &format!("normalized_matrix[{i}][{j}]"), s);
            }
        }
        let names: Vec<&str> = match &study.alternatives {
            Alternatives::Ratings { concepts, .. } => {
                concepts.iter().map(|x| x.name.as_str()).collect()
            }
            Alternatives::Pairwise { names, .. } => names.iter().map(String::as_str).collect(),
        };
        for (j, pc) in self.concepts.iter().enumerate() {
            let f = format!("concepts[{j}]");
            if !names.contains(&pc.name.as_str()) {
                c.fail(
                    &format!("{f}.name"),
                    format!("is {:?}, not a concept of the study", pc.name),
                    "the name of a concept in alternatives",
                    "",
                );
            }
            len(c, &format!("{f}.wtd_scores"), pc.wtd_scores.len());
            for (i, s) in pc.wtd_scores.iter().enumerate() {
                num(c, &format!("{f}.wtd_scores[{i}]"), s);
            }
            num(c, &format!("{f}.total"), &pc.total);
        }
    }
}
