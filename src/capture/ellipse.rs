//! Error ellipses of a capture window: the report's (section C eqs. 14-18, reconstructed)
//! and the statistically proper covariance ellipse.
//!
//! **The report's ellipse** (the equations are images missing from the text; rebuilt from
//! its description): the error points are unit-mass particles; eq. 14 their centroid
//! (x_c, y_c) = (1/N) sum (x_i, y_i); eq. 15 the inertia tensor about the centroid,
//! I_xx = sum (y_i - y_c)^2, I_yy = sum (x_i - x_c)^2, I_xy = -sum (x_i - x_c)(y_i - y_c);
//! eq. 16 its principal inertias I_max >= I_min and the principal angle theta of the
//! major axis (the axis about which the inertia is I_min); eq. 17 the axes from a uniform
//! ellipse with the same principal inertias; eq. 18 sigma_a, sigma_b from "the 3 sigma
//! ellipse".
//!
//! Which normalisation Table 3 used, found from its own columns (test
//! `table3_columns_fix_the_normalisation`): a uniform elliptic lamina of *unit areal
//! density* and *semi*-axes a, b has I_max = pi a^3 b / 4 and I_min = pi a b^3 / 4, so
//! a = (4/pi)^(1/4) (I_max^3 / I_min)^(1/8) and b = (4/pi)^(1/4) (I_min^3 / I_max)^(1/8).
//! From Table 3's I_max, I_min these give a = 86.94, b = 2.521 m (case 1; printed 86.9,
//! 2.52) and 142.2, 23.34 m (case 2; printed 142.2, 23.3). The other candidate, an
//! ellipse whose mass is the point count N (a = 2 sqrt(I_max / N)), gives 144.3 m for
//! case 1 with N = 250, and full axes would halve everything: neither matches. And
//! sigma = 0.33 a to every printed digit (28.7, 0.83, 46.9, 7.69), i.e. a/3 rounded to
//! two digits first. Consequence: with unit density the "mass" of the ellipse is its area
//! pi a b, not N, so a and b grow like N^(1/4) with the sample count at a fixed spread
//! (the points' inertia grows like N): they are not properties of the window alone.
//! [`ReportEllipse::a_mass_n_m`] gives the self-consistent version (ellipse mass = N).

use serde::{Deserialize, Serialize};

/// The report's error ellipse of a set of points (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReportEllipse {
    pub points: usize,
    /// Eq. 14, m.
    pub centroid_m: [f64; 2],
    /// Eq. 15 (unit-mass points about the centroid), m^2 per unit mass (Table 3 prints m^4).
    pub i_xx: f64,
    pub i_yy: f64,
    pub i_xy: f64,
    /// Eq. 16.
    pub i_max: f64,
    pub i_min: f64,
    /// Angle of the major axis from the tip frame's x axis (the tether), deg, in (-90, 90].
    pub theta_deg: f64,
    /// Eq. 17: semi-axes of the unit-density uniform ellipse with these inertias, m.
    pub a_m: f64,
    pub b_m: f64,
    /// Eq. 18 as printed: 0.33 a, 0.33 b, m.
    pub sigma_a_m: f64,
    pub sigma_b_m: f64,
    /// Self-consistent alternative: uniform ellipse of mass N, a = 2 sqrt(I_max / N), m.
    pub a_mass_n_m: f64,
    pub b_mass_n_m: f64,
}

/// (4/pi)^(1/4).
fn shape_factor() -> f64 {
    libm::pow(4.0 / std::f64::consts::PI, 0.25)
}

/// Eq. 17: semi-axes (a, b) of a unit-density uniform ellipse with principal inertias
/// `i_max`, `i_min`.
pub fn axes_unit_density(i_max: f64, i_min: f64) -> (f64, f64) {
    let k = shape_factor();
    (
        k * libm::pow(i_max.powi(3) / i_min, 0.125),
        k * libm::pow(i_min.powi(3) / i_max, 0.125),
    )
}

/// The report's sigma: 0.33 of an axis (Table 3's columns; "a/3" rounded to 0.33).
pub const REPORT_SIGMA_FRACTION: f64 = 0.33;

/// Centroid and central second moments sum dx^2, sum dy^2, sum dx dy.
fn moments(p: &[[f64; 2]]) -> ([f64; 2], f64, f64, f64) {
    let n = p.len().max(1) as f64;
    let xc = p.iter().map(|q| q[0]).sum::<f64>() / n;
    let yc = p.iter().map(|q| q[1]).sum::<f64>() / n;
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for q in p {
        let (dx, dy) = (q[0] - xc, q[1] - yc);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    ([xc, yc], sxx, syy, sxy)
}

/// Eigenvalues (larger first) and the angle of the larger one's eigenvector of the
/// symmetric matrix [[sxx, sxy], [sxy, syy]], deg in (-90, 90].
fn principal(sxx: f64, syy: f64, sxy: f64) -> (f64, f64, f64) {
    let m = 0.5 * (sxx + syy);
    let r = (0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy).sqrt();
    let mut th = 0.5 * libm::atan2(2.0 * sxy, sxx - syy);
    if th <= -std::f64::consts::FRAC_PI_2 {
        th += std::f64::consts::PI;
    }
    (m + r, (m - r).max(0.0), th.to_degrees())
}

impl ReportEllipse {
    /// The report's ellipse of `points` (tip-frame x, y, m). `None` for fewer than 3 points.
    pub fn of(points: &[[f64; 2]]) -> Option<ReportEllipse> {
        if points.len() < 3 {
            return None;
        }
        let (c, sxx, syy, sxy) = moments(points);
        let (i_max, i_min, theta) = principal(sxx, syy, sxy);
        let (a, b) = if i_min > 0.0 {
            axes_unit_density(i_max, i_min)
        } else {
            (f64::NAN, 0.0)
        };
        let n = points.len() as f64;
        Some(ReportEllipse {
            points: points.len(),
            centroid_m: c,
            i_xx: syy,
            i_yy: sxx,
            i_xy: -sxy,
            i_max,
            i_min,
            theta_deg: theta,
            a_m: a,
            b_m: b,
            sigma_a_m: REPORT_SIGMA_FRACTION * a,
            sigma_b_m: REPORT_SIGMA_FRACTION * b,
            a_mass_n_m: 2.0 * (i_max / n).sqrt(),
            b_mass_n_m: 2.0 * (i_min / n).sqrt(),
        })
    }
}

/// The covariance ellipse: sample covariance (N - 1), semi-axes k sqrt(lambda) with
/// k^2 = -2 ln(1 - p) (the 2-D normal's containment), and confidence intervals on the
/// axes' standard deviations from the chi-square law of (N-1) s^2 / sigma^2 (each axis on
/// its own, as if its direction were known).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CovarianceEllipse {
    pub points: usize,
    pub mean_m: [f64; 2],
    /// [[xx, xy], [xy, yy]], m^2.
    pub covariance_m2: [[f64; 2]; 2],
    /// Standard deviations along the principal axes (major first), m.
    pub sd_major_m: f64,
    pub sd_minor_m: f64,
    /// Major axis angle from x (the tether), deg.
    pub theta_deg: f64,
    /// Containment probability and its k.
    pub probability: f64,
    pub k: f64,
    /// Semi-axes k sd, m.
    pub a_m: f64,
    pub b_m: f64,
    /// 95 % confidence interval of each semi-axis, m.
    pub a_ci95_m: [f64; 2],
    pub b_ci95_m: [f64; 2],
}

/// k for containment probability `p` of a 2-D normal: sqrt(-2 ln(1 - p)).
pub fn k_for_probability(p: f64) -> f64 {
    (-2.0 * libm::log(1.0 - p)).sqrt()
}

/// Chi-square quantile with `nu` degrees of freedom (statrs 0.19's inverse CDF).
pub fn chi2_quantile(p: f64, nu: f64) -> f64 {
    use statrs::distribution::{ChiSquared, ContinuousCDF};
    ChiSquared::new(nu).map_or(f64::NAN, |d| d.inverse_cdf(p))
}

impl CovarianceEllipse {
    /// The covariance ellipse of `points` holding probability `p`. `None` below 3 points.
    pub fn of(points: &[[f64; 2]], p: f64) -> Option<CovarianceEllipse> {
        if points.len() < 3 {
            return None;
        }
        let (c, sxx, syy, sxy) = moments(points);
        let m = (points.len() - 1) as f64;
        let (l1, l2, th) = principal(sxx / m, syy / m, sxy / m);
        let k = k_for_probability(p);
        let (s1, s2) = (l1.sqrt(), l2.sqrt());
        // sigma in [s sqrt(m / chi2(0.975)), s sqrt(m / chi2(0.025))]
        let lo = (m / chi2_quantile(0.975, m)).sqrt();
        let hi = (m / chi2_quantile(0.025, m)).sqrt();
        Some(CovarianceEllipse {
            points: points.len(),
            mean_m: c,
            covariance_m2: [[sxx / m, sxy / m], [sxy / m, syy / m]],
            sd_major_m: s1,
            sd_minor_m: s2,
            theta_deg: th,
            probability: p,
            k,
            a_m: k * s1,
            b_m: k * s2,
            a_ci95_m: [k * s1 * lo, k * s1 * hi],
            b_ci95_m: [k * s2 * lo, k * s2 * hi],
        })
    }
}

/// How well an ellipse describes a window (issue 9: "the report says case 1 lies on a
/// sinusoid and case 3 on the ellipse's boundary").
///
/// - `inside_fraction`: share of the points inside the covariance ellipse of probability
///   `expected` (for normal points it is `expected` within a binomial error).
/// - `ks_d`: Kolmogorov-Smirnov distance of the squared Mahalanobis radii r² from the
///   chi-square law of 2 degrees of freedom, F(r²) = 1 − exp(−r²/2), the law of a 2-D
///   normal; `ks_crit_5pct` = 1.358/√N (asymptotic 5 % level; the parameters are estimated
///   from the same points, which makes the test conservative). D above it: the points are
///   not a 2-D normal cloud, so an ellipse is a poor summary.
/// - `curve_ratio`: the rms residual of the minor-axis coordinate about a polynomial in the
///   major-axis coordinate (a quintic), over the minor-axis sd. Near 0: the points lie on a curve (a
///   sinusoid or an arc: one parameter drives the window); near 1: a 2-D cloud.
/// - `radius_cv`: coefficient of variation of the Mahalanobis radius r; a 2-D normal gives
///   √(4/π − 1) = 0.523; points near one ellipse's boundary give much less.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EllipseFit {
    pub points: usize,
    pub expected: f64,
    pub inside_fraction: f64,
    pub ks_d: f64,
    pub ks_crit_5pct: f64,
    pub curve_ratio: f64,
    pub radius_cv: f64,
}

/// The CV of the radius of a 2-D standard normal (Rayleigh): √(4/π − 1).
pub const RAYLEIGH_CV: f64 = 0.522_723_200_877_401_6;

impl EllipseFit {
    /// The fit of `points` to their covariance ellipse `e`. `None` below 8 points or for a
    /// degenerate (zero-width) window.
    pub fn of(points: &[[f64; 2]], e: &CovarianceEllipse) -> Option<EllipseFit> {
        let n = points.len();
        if n < 8 || e.sd_minor_m.is_nan() || e.sd_minor_m <= 0.0 {
            return None;
        }
        let (s, c) = libm::sincos(e.theta_deg.to_radians());
        let uv: Vec<(f64, f64)> = points
            .iter()
            .map(|p| {
                let (dx, dy) = (p[0] - e.mean_m[0], p[1] - e.mean_m[1]);
                (c * dx + s * dy, -s * dx + c * dy)
            })
            .collect();
        let mut r2: Vec<f64> = uv
            .iter()
            .map(|(u, v)| (u / e.sd_major_m).powi(2) + (v / e.sd_minor_m).powi(2))
            .collect();
        r2.sort_by(f64::total_cmp);
        let k2 = e.k * e.k;
        let inside = r2.iter().filter(|&&x| x <= k2).count() as f64 / n as f64;
        let nf = n as f64;
        let ks_d = r2
            .iter()
            .enumerate()
            .map(|(i, &x)| {
                let f = 1.0 - libm::exp(-0.5 * x);
                f64::max(f - i as f64 / nf, (i + 1) as f64 / nf - f)
            })
            .fold(0.0, f64::max);
        let r: Vec<f64> = r2.iter().map(|x| x.sqrt()).collect();
        let rm = r.iter().sum::<f64>() / nf;
        let rsd = (r.iter().map(|x| (x - rm).powi(2)).sum::<f64>() / (nf - 1.0)).sqrt();
        // Least squares v ~ sum c_j t^j, j = 0..=5, t = u / sd_major (normal equations of a
        // 6x6 system, solved by nalgebra's LU); a quintic follows a sinusoid over about a
        // period and an arc's half.
        let powers = |t: f64| nalgebra::SVector::<f64, 6>::from_fn(|j, _| t.powi(j as i32));
        let mut ata = nalgebra::SMatrix::<f64, 6, 6>::zeros();
        let mut atb = nalgebra::SVector::<f64, 6>::zeros();
        for &(u, v) in &uv {
            let row = powers(u / e.sd_major_m);
            ata += row * row.transpose();
            atb += row * v;
        }
        let coef = ata.lu().solve(&atb)?;
        let rss: f64 = uv
            .iter()
            .map(|&(u, v)| (v - coef.dot(&powers(u / e.sd_major_m))).powi(2))
            .sum();
        let dof = (nf - 6.0).max(1.0);
        Some(EllipseFit {
            points: n,
            expected: e.probability,
            inside_fraction: inside,
            ks_d,
            ks_crit_5pct: 1.358 / nf.sqrt(),
            curve_ratio: (rss / dof).sqrt() / e.sd_minor_m,
            radius_cv: rsd / rm,
        })
    }

    /// A one-line verdict.
    pub fn verdict(&self) -> &'static str {
        if self.curve_ratio < 0.3 {
            "on a curve (one parameter drives it)"
        } else if self.radius_cv < 0.6 * RAYLEIGH_CV {
            "near one ellipse's boundary"
        } else if self.ks_d > self.ks_crit_5pct {
            "not a normal cloud (KS at 5 %)"
        } else {
            "a normal cloud: the ellipse describes it"
        }
    }
}

/// Points of an ellipse outline (centre, semi-axes, angle deg), `n` segments, closed.
pub fn outline(centre: [f64; 2], a: f64, b: f64, theta_deg: f64, n: usize) -> Vec<[f64; 2]> {
    let (s, c) = libm::sincos(theta_deg.to_radians());
    (0..=n)
        .map(|k| {
            let u = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let (x, y) = (a * libm::cos(u), b * libm::sin(u));
            [centre[0] + c * x - s * y, centre[1] + s * x + c * y]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// The fit measures on three synthetic windows of 400 points: a normal cloud (3:1 at
    /// 20 degrees), points on a sinusoid v = 0.3 sin(u) (plus 1 % noise), and points near
    /// an ellipse's boundary (radius 1 +- 2 %). Bounds: the normal cloud's inside fraction
    /// within 3 binomial sd of 0.9973 and KS below its 5 % critical value (one seeded draw),
    /// its radius CV within 10 % of Rayleigh's sqrt(4/pi - 1); the sinusoid's curve ratio
    /// near its noise share; the ring's radius CV near 0.02 / 1.
    #[test]
    fn ellipse_fit_tells_cloud_curve_and_ring_apart() {
        let mut rng = Rng::seed(5);
        let (s, c) = libm::sincos(20f64.to_radians());
        let cloud: Vec<[f64; 2]> = (0..400)
            .map(|_| {
                let (u, v) = (3.0 * rng.normal(), rng.normal());
                [c * u - s * v, s * u + c * v]
            })
            .collect();
        let e = CovarianceEllipse::of(&cloud, 0.9973).unwrap();
        let f = EllipseFit::of(&cloud, &e).unwrap();
        let binom = (0.9973f64 * 0.0027 / 400.0).sqrt();
        assert!((f.inside_fraction - 0.9973).abs() < 3.0 * binom, "{f:?}");
        assert!(f.ks_d < f.ks_crit_5pct, "{f:?}");
        assert!((f.radius_cv / RAYLEIGH_CV - 1.0).abs() < 0.1, "{f:?}");
        assert!(f.curve_ratio > 0.9, "{f:?}");
        assert_eq!(f.verdict(), "a normal cloud: the ellipse describes it");

        let sine: Vec<[f64; 2]> = (0..400)
            .map(|i| {
                let u = -3.0 + 6.0 * i as f64 / 399.0;
                [u, 0.3 * libm::sin(u) + 0.003 * rng.normal()]
            })
            .collect();
        let e = CovarianceEllipse::of(&sine, 0.9973).unwrap();
        let f = EllipseFit::of(&sine, &e).unwrap();
        assert!(f.curve_ratio < 0.1, "{f:?}");
        assert_eq!(f.verdict(), "on a curve (one parameter drives it)");

        let ring: Vec<[f64; 2]> = (0..400)
            .map(|i| {
                let a = 2.0 * std::f64::consts::PI * (i as f64 + 0.5 * rng.normal()) / 400.0;
                let r = 1.0 + 0.02 * rng.normal();
                [4.0 * r * libm::cos(a), r * libm::sin(a)]
            })
            .collect();
        let e = CovarianceEllipse::of(&ring, 0.9973).unwrap();
        let f = EllipseFit::of(&ring, &e).unwrap();
        assert!(f.radius_cv < 0.05, "{f:?}");
        assert!(f.ks_d > f.ks_crit_5pct, "{f:?}");
        assert_eq!(f.verdict(), "near one ellipse's boundary");
    }

    /// Table 3 as printed: (I_max, I_min, theta, a, b, sigma_a, sigma_b).
    const TABLE3: [(f64, f64, f64, f64, f64, f64, f64); 2] = [
        (1.3007e6, 1.0941e3, 8.6e-3, 86.9, 2.52, 28.7, 0.83),
        (5.2739e7, 1.4194e6, -2.1e-3, 142.2, 23.3, 46.9, 7.69),
    ];

    /// Half a unit in the last printed digit.
    fn half_ulp(printed: f64, decimals: i32) -> f64 {
        let _ = printed;
        0.5 * 10f64.powi(-decimals)
    }

    #[test]
    fn table3_columns_fix_the_normalisation() {
        let decimals = [(1, 2, 1, 2), (1, 1, 1, 2)];
        for (k, &(imax, imin, _th, a, b, sa, sb)) in TABLE3.iter().enumerate() {
            let (da, db, dsa, dsb) = decimals[k];
            // Unit density, semi-axes: the printed a, b to their digits. I_max, I_min are
            // printed to 5 significant digits (relative 5e-5); a ~ I^(3/8 - 1/8) moves by
            // under 3e-5 relative, far inside half a printed unit.
            let (ca, cb) = axes_unit_density(imax, imin);
            assert!((ca - a).abs() <= half_ulp(a, da), "case {}: a {ca}", k + 1);
            assert!((cb - b).abs() <= half_ulp(b, db), "case {}: b {cb}", k + 1);
            // sigma = 0.33 x the printed axis, to the printed digits.
            assert!((0.33 * a - sa).abs() <= half_ulp(sa, dsa), "case {}", k + 1);
            assert!((0.33 * b - sb).abs() <= half_ulp(sb, dsb), "case {}", k + 1);
            // a/3 does not: 86.9/3 = 28.97 vs 28.7.
            assert!((a / 3.0 - sa).abs() > half_ulp(sa, dsa));
            // The ellipse of mass N = 250 does not reproduce a.
            let a_n = 2.0 * (imax / 250.0).sqrt();
            assert!((a_n - a).abs() > 10.0, "case {}: {a_n}", k + 1);
            // Nor do full axes (a/2 from the unit-density formula).
            assert!((0.5 * ca - a).abs() > 10.0);
        }
    }

    #[test]
    fn uniform_ellipse_inertias_invert() {
        // A unit-density lamina with a = 80, b = 3 has I = pi a^3 b / 4, pi a b^3 / 4.
        let (a, b) = (80.0f64, 3.0f64);
        let pi = std::f64::consts::PI;
        let (ca, cb) = axes_unit_density(pi * a.powi(3) * b / 4.0, pi * a * b.powi(3) / 4.0);
        assert!((ca - a).abs() < 1e-12 * a && (cb - b).abs() < 1e-12 * b);
    }

    #[test]
    fn principal_angle_and_inertias_of_a_rotated_cloud() {
        // Points on a line at 30 deg with a small perpendicular spread.
        let th = 30f64.to_radians();
        let pts: Vec<[f64; 2]> = (0..101)
            .map(|i| {
                let u = i as f64 - 50.0;
                let v = if i % 2 == 0 { 0.5 } else { -0.5 };
                [
                    5.0 + u * libm::cos(th) - v * libm::sin(th),
                    -2.0 + u * libm::sin(th) + v * libm::cos(th),
                ]
            })
            .collect();
        let e = ReportEllipse::of(&pts).unwrap();
        assert!((e.theta_deg - 30.0).abs() < 1e-9, "{}", e.theta_deg);
        // I_max = sum u^2 = 2 * sum_{1..50} k^2 = 85850; I_min = sum v^2 (centroid moves
        // by 0.5/101 along v).
        assert!((e.i_max - 85_850.0).abs() < 1e-6, "{}", e.i_max);
        let vbar: f64 = 0.5 / 101.0;
        let imin = 51.0 * (0.5 - vbar).powi(2) + 50.0 * (0.5 + vbar).powi(2);
        assert!((e.i_min - imin).abs() < 1e-9, "{}", e.i_min);
        assert!((e.i_xx + e.i_yy - e.i_max - e.i_min).abs() < 1e-6);
    }

    #[test]
    fn containment_k_and_quantiles() {
        // 3 sigma holds 1 - exp(-4.5) = 98.89 % in 2-D; 99.73 % needs k = 3.4393.
        assert!((k_for_probability(1.0 - libm::exp(-4.5f64)) - 3.0).abs() < 1e-12);
        assert!((k_for_probability(0.9973) - 3.4393).abs() < 1e-4);
        // Tables: chi2(0.025; 9) = 2.700, chi2(0.975; 9) = 19.023.
        assert!((chi2_quantile(0.025, 9.0) - 2.700).abs() < 5e-4);
        assert!((chi2_quantile(0.975, 9.0) - 19.023).abs() < 5e-4);
    }

    #[test]
    fn covariance_ellipse_of_normal_points() {
        // 20,000 points, sd 40 m along 10 deg and 4 m across: the sample sd within 2 %
        // (sampling sd of s is s / sqrt(2N) = 0.5 %), the angle within 0.2 deg.
        let mut r = Rng::seed(11);
        let th = 10f64.to_radians();
        let pts: Vec<[f64; 2]> = (0..20_000)
            .map(|_| {
                let (u, v) = (40.0 * r.normal(), 4.0 * r.normal());
                [
                    u * libm::cos(th) - v * libm::sin(th),
                    u * libm::sin(th) + v * libm::cos(th),
                ]
            })
            .collect();
        let e = CovarianceEllipse::of(&pts, 0.9973).unwrap();
        assert!((e.sd_major_m - 40.0).abs() < 0.8, "{}", e.sd_major_m);
        assert!((e.sd_minor_m - 4.0).abs() < 0.08, "{}", e.sd_minor_m);
        assert!((e.theta_deg - 10.0).abs() < 0.2, "{}", e.theta_deg);
        assert!(e.a_ci95_m[0] < e.a_m && e.a_m < e.a_ci95_m[1]);
        // Containment: the fraction inside the 99.73 % ellipse, within 4 binomial sd.
        let inside = pts
            .iter()
            .filter(|q| {
                let (s, c) = libm::sincos(e.theta_deg.to_radians());
                let (dx, dy) = (q[0] - e.mean_m[0], q[1] - e.mean_m[1]);
                let (u, v) = (c * dx + s * dy, -s * dx + c * dy);
                (u / e.a_m).powi(2) + (v / e.b_m).powi(2) <= 1.0
            })
            .count() as f64
            / 20_000.0;
        assert!((inside - 0.9973).abs() < 4.0 * (0.9973 * 0.0027 / 20_000f64).sqrt());
    }
}
