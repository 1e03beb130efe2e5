//! Binomial confidence intervals for capture rates, and order statistics.
//!
//! - Wilson (1927) score interval: centre `(k + z²/2)/(n + z²)`, half-width
//!   `z sqrt(k(n−k)/n + z²/4)/(n + z²)`, z = Φ⁻¹(1 − α/2).
//! - Clopper-Pearson (1934) "exact" interval: `[B(α/2; k, n−k+1), B(1−α/2; k+1, n−k)]` with B
//!   the Beta quantile, and the ends `0` for k = 0 and `1` for k = n.
//!
//! Quantiles from statrs 0.19 (its Beta and Normal inverse CDFs; 0.18's were inaccurate).

use serde::Serialize;
use statrs::distribution::{Beta, ContinuousCDF, Normal};

/// A proportion with its two intervals.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Proportion {
    pub successes: usize,
    pub trials: usize,
    pub rate: f64,
    pub confidence: f64,
    pub wilson: (f64, f64),
    pub clopper_pearson: (f64, f64),
}

impl Proportion {
    pub fn new(successes: usize, trials: usize, confidence: f64) -> Self {
        Self {
            successes,
            trials,
            rate: if trials > 0 {
                successes as f64 / trials as f64
            } else {
                f64::NAN
            },
            confidence,
            wilson: wilson(successes, trials, confidence),
            clopper_pearson: clopper_pearson(successes, trials, confidence),
        }
    }
}

/// z = Φ⁻¹(1 − α/2) for a two-sided `confidence`.
pub fn z_two_sided(confidence: f64) -> f64 {
    match Normal::new(0.0, 1.0) {
        Ok(n) => n.inverse_cdf(0.5 + confidence / 2.0),
        Err(_) => f64::NAN,
    }
}

/// Wilson score interval.
pub fn wilson(k: usize, n: usize, confidence: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = z_two_sided(confidence);
    let (k, n) = (k as f64, n as f64);
    let z2 = z * z;
    let c = (k + z2 / 2.0) / (n + z2);
    let h = z * (k * (n - k) / n + z2 / 4.0).sqrt() / (n + z2);
    ((c - h).max(0.0), (c + h).min(1.0))
}

/// Clopper-Pearson interval.
pub fn clopper_pearson(k: usize, n: usize, confidence: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let alpha = 1.0 - confidence;
    let lo = if k == 0 {
        0.0
    } else {
        Beta::new(k as f64, (n - k + 1) as f64)
            .map(|b| b.inverse_cdf(alpha / 2.0))
            .unwrap_or(f64::NAN)
    };
    let hi = if k == n {
        1.0
    } else {
        Beta::new((k + 1) as f64, (n - k) as f64)
            .map(|b| b.inverse_cdf(1.0 - alpha / 2.0))
            .unwrap_or(f64::NAN)
    };
    (lo, hi)
}

/// Summary of a sample: count, mean, sd, min, quartiles, max (NaN-free input).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Summary {
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    pub min: f64,
    pub p25: f64,
    pub median: f64,
    pub p75: f64,
    pub max: f64,
}

impl Summary {
    pub fn of(xs: &[f64]) -> Self {
        let mut v: Vec<f64> = xs.iter().copied().filter(|x| x.is_finite()).collect();
        let n = v.len();
        if n == 0 {
            return Summary::default();
        }
        v.sort_by(f64::total_cmp);
        let mean = v.iter().sum::<f64>() / n as f64;
        let sd = if n > 1 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        let q = |p: f64| {
            let x = p * (n - 1) as f64;
            let i = x.floor() as usize;
            let f = x - i as f64;
            if i + 1 < n {
                v[i] * (1.0 - f) + v[i + 1] * f
            } else {
                v[n - 1]
            }
        };
        Summary {
            n,
            mean,
            sd,
            min: v[0],
            p25: q(0.25),
            median: q(0.5),
            p75: q(0.75),
            max: v[n - 1],
        }
    }
}
