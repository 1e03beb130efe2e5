//! Variance decomposition (issue 16 item 2): first-order and total-effect Sobol indices by
//! the Saltelli (2010) first-order and Jansen (1999) total-effect estimators, with their
//! bootstrap-free standard errors from the estimators' own sample variances.
//!
//! Saltelli, A. et al. (2010), "Variance based sensitivity analysis of model output. Design
//! and estimator for the total sensitivity index", Comput. Phys. Commun. 181, 259-270,
//! Table 2: with two independent sample matrices A, B (N rows, k inputs) and A_B^(i) (A with
//! column i from B),
//!   V S_i  ≈ (1/N) Σ_j f(B)_j (f(A_B^(i))_j − f(A)_j)           (Saltelli 2010, (b)),
//!   V S_Ti ≈ (1/2N) Σ_j (f(A)_j − f(A_B^(i))_j)²                 (Jansen 1999, (f)),
//! V the variance of f over A and B together. Cost N (k + 2) evaluations.
//!
//! The indices are pure functions of the evaluations, so the estimator is checked on a
//! closed form (the Ishigami function, `tests/capture_start.rs`) apart from any campaign.

use serde::{Deserialize, Serialize};

/// First-order and total-effect indices of one output, with standard errors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SobolIndices {
    pub first_order: Vec<f64>,
    pub first_order_se: Vec<f64>,
    pub total_effect: Vec<f64>,
    pub total_effect_se: Vec<f64>,
    /// The output variance V, and N.
    pub variance: f64,
    pub n: usize,
}

impl SobolIndices {
    /// Σ S_i and its standard error (the terms' errors added in quadrature: an
    /// approximation, the terms share f(A) and f(B)).
    pub fn first_order_sum(&self) -> (f64, f64) {
        sum_se(&self.first_order, &self.first_order_se)
    }
    /// Σ S_Ti and its standard error (as for the first-order sum).
    pub fn total_effect_sum(&self) -> (f64, f64) {
        sum_se(&self.total_effect, &self.total_effect_se)
    }
}

fn sum_se(v: &[f64], se: &[f64]) -> (f64, f64) {
    (v.iter().sum(), se.iter().map(|s| s * s).sum::<f64>().sqrt())
}

fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (
        m,
        x.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / (n - 1.0),
    )
}

/// The indices from the evaluations `fa` = f(A), `fb` = f(B) and `fab[i]` = f(A_B^(i)).
/// `None` with fewer than 2 rows, mismatched lengths or zero output variance.
pub fn indices(fa: &[f64], fb: &[f64], fab: &[Vec<f64>]) -> Option<SobolIndices> {
    let n = fa.len();
    if n < 2 || fb.len() != n || fab.iter().any(|c| c.len() != n) {
        return None;
    }
    let all: Vec<f64> = fa.iter().chain(fb).copied().collect();
    let (_, v) = mean_var(&all);
    if v <= 0.0 || !v.is_finite() {
        return None;
    }
    let (mut s, mut sse, mut t, mut tse) = (vec![], vec![], vec![], vec![]);
    for c in fab {
        let first: Vec<f64> = (0..n).map(|j| fb[j] * (c[j] - fa[j])).collect();
        let total: Vec<f64> = (0..n).map(|j| 0.5 * (fa[j] - c[j]).powi(2)).collect();
        let (m1, v1) = mean_var(&first);
        let (m2, v2) = mean_var(&total);
        s.push(m1 / v);
        sse.push((v1 / n as f64).sqrt() / v);
        t.push(m2 / v);
        tse.push((v2 / n as f64).sqrt() / v);
    }
    Some(SobolIndices {
        first_order: s,
        first_order_se: sse,
        total_effect: t,
        total_effect_se: tse,
        variance: v,
        n,
    })
}

/// The sample matrices' rows for a campaign: row j of A, of B, and of A_B^(i) for each
/// input i, from two independent draws `a`, `b` of the k inputs (each a row).
pub fn design(a: &[Vec<f64>], b: &[Vec<f64>]) -> Vec<Vec<Vec<f64>>> {
    let k = a.first().map_or(0, |r| r.len());
    (0..k)
        .map(|i| {
            a.iter()
                .zip(b)
                .map(|(ra, rb)| {
                    let mut r = ra.clone();
                    r[i] = rb[i];
                    r
                })
                .collect()
        })
        .collect()
}

/// Indices of `f` over inputs drawn by `draw` (one row of k inputs from a stream), with N
/// rows: A and B from streams 2j and 2j + 1 of `seed` (`Rng::for_sample`).
pub fn estimate(
    k: usize,
    n: usize,
    seed: u64,
    draw: impl Fn(&mut crate::rng::Rng) -> Vec<f64>,
    f: impl Fn(&[f64]) -> f64,
) -> Option<SobolIndices> {
    let a: Vec<Vec<f64>> = (0..n)
        .map(|j| draw(&mut crate::rng::Rng::for_sample(seed, 2 * j as u64)))
        .collect();
    let b: Vec<Vec<f64>> = (0..n)
        .map(|j| draw(&mut crate::rng::Rng::for_sample(seed, 2 * j as u64 + 1)))
        .collect();
    if a.iter().chain(&b).any(|r| r.len() != k) {
        return None;
    }
    let fa: Vec<f64> = a.iter().map(|r| f(r)).collect();
    let fb: Vec<f64> = b.iter().map(|r| f(r)).collect();
    let fab: Vec<Vec<f64>> = design(&a, &b)
        .iter()
        .map(|m| m.iter().map(|r| f(r)).collect())
        .collect();
    indices(&fa, &fb, &fab)
}

/// One-at-a-time variances: the variance of f with only input i varied (the others at
/// their nominal `x0`), over the N rows of `a`, divided by V of the all-varied output:
/// the first-order index when the model is additive, and the remainder 1 − Σ is the
/// interaction share (issue 16's "one-at-a-time table may stand beside them").
pub fn one_at_a_time(x0: &[f64], a: &[Vec<f64>], f: impl Fn(&[f64]) -> f64) -> Option<Vec<f64>> {
    let all: Vec<f64> = a.iter().map(|r| f(r)).collect();
    let (_, v) = mean_var(&all);
    if v <= 0.0 || !v.is_finite() || a.len() < 2 {
        return None;
    }
    Some(
        (0..x0.len())
            .map(|i| {
                let y: Vec<f64> = a
                    .iter()
                    .map(|r| {
                        let mut x = x0.to_vec();
                        x[i] = r[i];
                        f(&x)
                    })
                    .collect();
                mean_var(&y).1 / v
            })
            .collect(),
    )
}
