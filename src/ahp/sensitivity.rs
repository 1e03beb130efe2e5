//! Sensitivity of the ranking to the criteria weights and to the pairwise judgements.
//!
//! Totals are linear in the weights: `T_j(w) = Σ_i w_i S_ij`, with `S` the raw scores
//! (ratings mode) or the local priorities (pairwise, distributive). Changing one weight
//! `w_k → x` and rescaling the others proportionally, `w_i(x) = w_i (1 − x)/(1 − w_k)`,
//! keeps Σw = 1 and makes every total a straight line in x, so the interval over which the
//! leader stays first is found exactly by intersecting lines (no sampling).

use serde::Serialize;

use super::matrix::{priorities, saaty_position, saaty_value, PriorityMethod};
use crate::monitor::Monitor;
use std::convert::Infallible;

/// Totals `T_j = Σ_i w_i S_ij`; `scores[j][i]` is alternative j under criterion i.
pub fn totals(weights: &[f64], scores: &[Vec<f64>]) -> Vec<f64> {
    scores
        .iter()
        .map(|s| s.iter().zip(weights).map(|(a, b)| a * b).sum())
        .collect()
}

/// Index of the largest total (first on exact ties).
pub fn leader(t: &[f64]) -> usize {
    let mut best = 0;
    for (j, v) in t.iter().enumerate() {
        if *v > t[best] {
            best = j;
        }
    }
    best
}

/// Rank-reversal thresholds of one criterion.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Threshold {
    pub criterion: String,
    /// Current weight.
    pub weight: f64,
    /// The leader stays first for weights in [low, high] (others rescaled proportionally).
    pub low: f64,
    pub high: f64,
    /// Who takes the lead just below `low` / just above `high` (None: the bound is 0 or 1).
    pub below: Option<String>,
    pub above: Option<String>,
}

/// One-at-a-time sweep of one criterion's weight over [0, 1].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sweep {
    pub criterion: String,
    pub weight: f64,
    pub x: Vec<f64>,
    /// `totals[j][p]`: total of alternative j at sweep point p.
    pub totals: Vec<Vec<f64>>,
}

/// Monte Carlo perturbation of the criteria judgements.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MonteCarlo {
    pub samples: usize,
    pub seed: u64,
    pub judgement_steps: u32,
    /// P(first place) per alternative, in alternative order.
    pub p_first: Vec<f64>,
    /// Mean rank per alternative (1 = first).
    pub mean_rank: Vec<f64>,
    /// Share of perturbed matrices whose CR exceeds the threshold.
    pub share_cr_exceeded: f64,
    /// False when cancelled part-way; `samples` then counts the completed ones.
    pub complete: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sensitivity {
    pub leader: String,
    pub thresholds: Vec<Threshold>,
    pub sweeps: Vec<Sweep>,
    pub monte_carlo: MonteCarlo,
}

fn rescaled(weights: &[f64], k: usize, x: f64) -> Vec<f64> {
    let rest = 1.0 - weights[k];
    weights
        .iter()
        .enumerate()
        .map(|(i, w)| if i == k { x } else { w * (1.0 - x) / rest })
        .collect()
}

/// Exact stability interval of the leader for criterion k.
pub fn threshold(
    weights: &[f64],
    scores: &[Vec<f64>],
    names: &[String],
    criterion: &str,
    k: usize,
) -> Threshold {
    let t = totals(weights, scores);
    let l = leader(&t);
    let rest = 1.0 - weights[k];
    // R_j: total of j from the other criteria, renormalised to weight 1.
    let r: Vec<f64> = scores
        .iter()
        .map(|s| {
            s.iter()
                .zip(weights)
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, (a, b))| a * b)
                .sum::<f64>()
                / rest
        })
        .collect();
    let (mut low, mut high) = (0.0_f64, 1.0_f64);
    let (mut below, mut above) = (None, None);
    for j in 0..scores.len() {
        if j == l {
            continue;
        }
        // D(x) = T_l(x) − T_j(x) = a + b x
        let a = r[l] - r[j];
        let b = (scores[l][k] - scores[j][k]) - a;
        if b.abs() < 1e-15 {
            continue;
        }
        let x0 = -a / b;
        if b > 0.0 && x0 > low {
            low = x0.min(weights[k]);
            below = Some(names[j].clone());
        } else if b < 0.0 && x0 < high {
            high = x0.max(weights[k]);
            above = Some(names[j].clone());
        }
    }
    Threshold {
        criterion: criterion.to_string(),
        weight: weights[k],
        low,
        high,
        below,
        above,
    }
}

pub fn sweep(
    weights: &[f64],
    scores: &[Vec<f64>],
    criterion: &str,
    k: usize,
    points: usize,
) -> Sweep {
    let x: Vec<f64> = (0..points)
        .map(|p| p as f64 / (points - 1) as f64)
        .collect();
    let mut out = vec![Vec::with_capacity(points); scores.len()];
    for &xp in &x {
        let t = totals(&rescaled(weights, k, xp), scores);
        for (j, v) in t.into_iter().enumerate() {
            out[j].push(v);
        }
    }
    Sweep {
        criterion: criterion.to_string(),
        weight: weights[k],
        x,
        totals: out,
    }
}

/// Perturb each upper-triangle judgement by a uniform whole number of Saaty-scale steps in
/// [−steps, steps] (clamped to 1/9..9, reciprocal kept), re-derive the weights with
/// `method`, and count who ranks first. Runs on the shared campaign runner: sample `s`
/// draws its steps from its own stream `Rng::for_sample(seed, s)`, samples run in parallel
/// and are reduced in index order, so the result is the same on any number of threads.
#[allow(clippy::too_many_arguments)]
pub fn monte_carlo(
    matrix: &[Vec<f64>],
    scores: &[Vec<f64>],
    method: PriorityMethod,
    samples: usize,
    seed: u64,
    steps: u32,
    cr_of: &(dyn Fn(&nalgebra::DMatrix<f64>) -> Option<f64> + Sync),
    cr_threshold: f64,
    monitor: &dyn Monitor,
) -> MonteCarlo {
    let n = matrix.len();
    let pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|i| ((i + 1)..n).map(move |j| (i, j)))
        .collect();
    let span = 2 * steps as u64 + 1;
    let m = scores.len();
    let sub = crate::monitor::Labelled {
        inner: monitor,
        label: "Monte Carlo on the judgements",
    };
    let camp = crate::campaign::run(0, seed, samples, 0..samples, &sub, &|_| {}, |_, rng| {
        let mut a = nalgebra::DMatrix::from_fn(n, n, |i, j| matrix[i][j]);
        for &(i, j) in &pairs {
            let d = rng.below(span) as i32 - steps as i32;
            if d != 0 {
                let v = saaty_value(saaty_position(matrix[i][j]) + d);
                a[(i, j)] = v;
                a[(j, i)] = 1.0 / v;
            }
        }
        let w = priorities(&a, method);
        let t = totals(&w, scores);
        let ranks = super::matrix::ranks_desc(&t);
        let bad = cr_of(&a).is_some_and(|c| c > cr_threshold);
        Ok::<_, Infallible>((leader(&t), ranks, bad))
    });
    let mut first = vec![0usize; m];
    let mut rank_sum = vec![0usize; m];
    let mut cr_bad = 0usize;
    let mut done = 0usize;
    for (_, (l, ranks, bad)) in camp.ok() {
        first[*l] += 1;
        for (j, r) in ranks.iter().enumerate() {
            rank_sum[j] += r;
        }
        cr_bad += *bad as usize;
        done += 1;
    }
    let complete = camp.complete;
    let d = done.max(1) as f64;
    MonteCarlo {
        samples: done,
        seed,
        judgement_steps: steps,
        p_first: first.iter().map(|c| *c as f64 / d).collect(),
        mean_rank: rank_sum.iter().map(|c| *c as f64 / d).collect(),
        share_cr_exceeded: cr_bad as f64 / d,
        complete,
    }
}
