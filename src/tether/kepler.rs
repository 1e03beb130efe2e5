//! Kepler set-up of the tether's CM orbit (report section B Table 3, section C Table 2,
//! Fig. 3.1-7 "Calculate tether CM orbit").
//!
//! Finding (documented here because the report is silent about it): the *derived* entries of
//! both tables (perigee/apogee speed, payload circular speed and period) are reproduced to
//! every printed digit only with mu = 3.9860044e14 m^3/s^2 (398,600.44 km^3/s^2, the usual
//! rounding of the WGS-84/EGM-96 value 398,600.4418), although the tables print
//! "mu 3.986E+14". Solving each printed entry for mu gives 3.98600440e14 to 9 digits for all
//! four (v_p, v_a, payload speed, payload period); WGS-84's 3.986004418e14 already misses
//! v_p by 2e-5 m/s. With 3.986e14 exactly, the speeds differ by 5.5e-7 relative
//! (8977.6856 vs the printed 8977.690593 m/s). The period 11,176.25 s is printed to too few
//! digits to tell them apart. Scenarios use the printed 3.986e14 ([`MU_EARTH_REPORT`]);
//! the table tests use [`MU_EARTH_TABLES`].

use serde::{Deserialize, Serialize};

use super::TetherError;
use crate::validate::Violation;

/// mu as printed in Table 3, m^3/s^2.
pub const MU_EARTH_REPORT: f64 = 3.986e14;
/// 398,600.44 km^3/s^2: the mu the report's derived table entries were computed with.
pub const MU_EARTH_TABLES: f64 = 3.986_004_4e14;

/// A Kepler orbit fixed by perigee and apogee radius.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct KeplerOrbit {
    pub mu_m3_s2: f64,
    pub perigee_radius_m: f64,
    pub apogee_radius_m: f64,
    /// a = (r_p + r_a)/2.
    pub semi_major_axis_m: f64,
    /// e = (r_a - r_p)/(r_a + r_p) (Fig. 3.1-7 writes a = r_p/(1-e), the same thing).
    pub eccentricity: f64,
    /// P = 2 pi sqrt(a^3/mu).
    pub period_s: f64,
    /// v_p = sqrt(mu (1+e)/(a (1-e))) (vis-viva; Fig. 3.1-7's Vc sqrt(r/a)(1+e)/sqrt(1-e^2)).
    pub perigee_speed_m_s: f64,
    /// v_a = sqrt(mu (1-e)/(a (1+e))).
    pub apogee_speed_m_s: f64,
}

impl KeplerOrbit {
    /// Orbit from perigee and apogee radius (m) and mu (m^3/s^2).
    pub fn from_perigee_apogee(rp: f64, ra: f64, mu: f64) -> Result<Self, TetherError> {
        if !(rp.is_finite() && ra.is_finite() && mu.is_finite() && rp > 0.0 && ra >= rp && mu > 0.0)
        {
            return Err(TetherError::Invalid(vec![Violation {
                path: "orbit".into(),
                problem: format!("perigee {rp} m, apogee {ra} m, mu {mu}"),
                expected: "0 < perigee_radius_m <= apogee_radius_m, mu > 0".into(),
                hint: "give radii from the Earth's centre, not altitudes".into(),
            }]));
        }
        let a = 0.5 * (rp + ra);
        let e = (ra - rp) / (ra + rp);
        Ok(Self {
            mu_m3_s2: mu,
            perigee_radius_m: rp,
            apogee_radius_m: ra,
            semi_major_axis_m: a,
            eccentricity: e,
            period_s: 2.0 * std::f64::consts::PI * (a * a * a / mu).sqrt(),
            perigee_speed_m_s: (mu * (1.0 + e) / (a * (1.0 - e))).sqrt(),
            apogee_speed_m_s: (mu * (1.0 - e) / (a * (1.0 + e))).sqrt(),
        })
    }

    /// Position and velocity at time `t` after perigee passage, in the plane z = 0 with
    /// perigee on +x and motion towards +y. Kepler's equation by Newton iteration.
    pub fn state_at(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        let (a, e, mu) = (self.semi_major_axis_m, self.eccentricity, self.mu_m3_s2);
        let n = (mu / (a * a * a)).sqrt();
        let m = (n * t).rem_euclid(2.0 * std::f64::consts::PI);
        let mut ea = if e < 0.8 { m } else { std::f64::consts::PI };
        for _ in 0..50 {
            let f = ea - e * libm::sin(ea) - m;
            let d = f / (1.0 - e * libm::cos(ea));
            ea -= d;
            if d.abs() < 1e-15 {
                break;
            }
        }
        let (s, c) = libm::sincos(ea);
        let b = a * (1.0 - e * e).sqrt();
        let r = [a * (c - e), b * s, 0.0];
        let rdot = n * a / (1.0 - e * c);
        let v = [-rdot * s, rdot * (1.0 - e * e).sqrt() * c, 0.0];
        (r, v)
    }
}

/// Circular orbit speed and period at radius `r` (section C Table 2, payload orbit).
pub fn circular_speed_and_period(r: f64, mu: f64) -> (f64, f64) {
    (
        (mu / r).sqrt(),
        2.0 * std::f64::consts::PI * (r * r * r / mu).sqrt(),
    )
}

/// The payload orbit radius (circular) at which a rigid tether rotating at `rate` (rad/s,
/// magnitude) about a CM at perigee radius `rp` with speed `vp` delivers its lower tip at
/// the payload's circular speed: sqrt(mu/r) = vp - rate (rp - r). This is how section C
/// Table 2's "Orbit radius 6694275.739 m" follows from its "omega of tether fac.
/// -0.013881192 rad/s" (tip 90,860.26 m below the CM). Newton iteration from r = rp - vp/rate/10.
pub fn payload_radius_for_rate(rp: f64, vp: f64, rate: f64, mu: f64) -> f64 {
    let mut r = rp - 0.1 * vp / rate;
    for _ in 0..100 {
        let g = (mu / r).sqrt() - vp + rate * (rp - r);
        let dg = -0.5 * (mu / r).sqrt() / r - rate;
        let d = g / dg;
        r -= d;
        if d.abs() < 1e-9 {
            break;
        }
    }
    r
}
