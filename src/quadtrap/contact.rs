//! Compliant contact: the normal-force laws the report's ADAMS model used (section A 5.8.3:
//! "the ADAMS model ... validated against the tests"), and ADAMS's regularised Coulomb
//! friction.
//!
//! - ADAMS `IMPACT` (MSC ADAMS/Solver function reference): `F = k δ^e + STEP(δ, 0, 0, d, c) δ̇`,
//!   with `STEP` the cubic ramp below: the damping grows from 0 at first touch to its full
//!   value `c` at penetration `d`, so the force starts at zero (no jump at contact onset).
//! - Hunt & Crossley (1975): `F = k δ^n (1 + α δ̇)`; with `α = 3(1 − e)/(2 v_in)` it gives
//!   a coefficient of restitution `e` at impact speed `v_in` (their eq. 20's approximation).
//! - Both are clamped at `F >= 0` (a contact cannot pull; on fast separation the damping term
//!   would otherwise make it "sticky").
//! - Friction (ADAMS contact friction): `μ(v)` rises along a STEP from 0 at rest to `μ_s` at
//!   the stiction transition speed `v_s`, then falls along a STEP to `μ_d` at the friction
//!   transition speed `v_d`; the force is `−μ(|v_t|) F_n v_t/|v_t|`. The ramp through zero
//!   keeps the right-hand side continuous for the adaptive integrator (a true Coulomb jump would
//!   chatter the step size down).

use serde::{Deserialize, Serialize};

use crate::validate::{Checker, Validate};

/// The normal-force law of a compliant contact. Penetration δ in m, its rate δ̇ in m/s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum ContactLaw {
    /// ADAMS IMPACT: `F = k δ^e + STEP(δ, 0, 0, penetration_m, max_damping_n_s_m) δ̇`.
    AdamsImpact {
        /// k, N/m^e.
        stiffness_n_m_e: f64,
        /// e (> 0; 1 = linear spring, 1.5 = Hertz).
        exponent: f64,
        /// Full damping c, N s/m, reached at `penetration_m`.
        max_damping_n_s_m: f64,
        /// Penetration d at which the damping is full, m.
        penetration_m: f64,
    },
    /// Hunt-Crossley: `F = k δ^n (1 + α δ̇)`.
    HuntCrossley {
        /// k, N/m^n.
        stiffness_n_m_e: f64,
        /// n (> 0).
        exponent: f64,
        /// α, s/m (= 3(1 − e)/(2 v_in) for restitution e at impact speed v_in).
        damping_s_m: f64,
    },
}

impl ContactLaw {
    /// Normal force (>= 0) at penetration `delta` (> 0 in contact) and its rate `rate`
    /// (> 0 approaching). Zero for `delta <= 0`.
    pub fn force(&self, delta: f64, rate: f64) -> f64 {
        if delta <= 0.0 {
            return 0.0;
        }
        let f = match *self {
            ContactLaw::AdamsImpact {
                stiffness_n_m_e,
                exponent,
                max_damping_n_s_m,
                penetration_m,
            } => {
                stiffness_n_m_e * delta.powf(exponent)
                    + step(delta, 0.0, 0.0, penetration_m, max_damping_n_s_m) * rate
            }
            ContactLaw::HuntCrossley {
                stiffness_n_m_e,
                exponent,
                damping_s_m,
            } => stiffness_n_m_e * delta.powf(exponent) * (1.0 + damping_s_m * rate),
        };
        f.max(0.0)
    }

    /// The stiffness and exponent (for scaling and for the sensitivity tables).
    pub fn stiffness_and_exponent(&self) -> (f64, f64) {
        match *self {
            ContactLaw::AdamsImpact {
                stiffness_n_m_e,
                exponent,
                ..
            }
            | ContactLaw::HuntCrossley {
                stiffness_n_m_e,
                exponent,
                ..
            } => (stiffness_n_m_e, exponent),
        }
    }

    /// The same law with its stiffness multiplied by `f`.
    pub fn with_stiffness_scaled(&self, f: f64) -> Self {
        let mut c = self.clone();
        match &mut c {
            ContactLaw::AdamsImpact {
                stiffness_n_m_e, ..
            }
            | ContactLaw::HuntCrossley {
                stiffness_n_m_e, ..
            } => *stiffness_n_m_e *= f,
        }
        c
    }

    /// The same law with its damping multiplied by `f`.
    pub fn with_damping_scaled(&self, f: f64) -> Self {
        let mut c = self.clone();
        match &mut c {
            ContactLaw::AdamsImpact {
                max_damping_n_s_m, ..
            } => *max_damping_n_s_m *= f,
            ContactLaw::HuntCrossley { damping_s_m, .. } => *damping_s_m *= f,
        }
        c
    }

    /// The same law with exponent `e`, the stiffness re-based so that the force at
    /// penetration `delta_ref` is unchanged (k' = k δ_ref^(e0 − e)).
    pub fn with_exponent(&self, e: f64, delta_ref: f64) -> Self {
        let mut c = self.clone();
        match &mut c {
            ContactLaw::AdamsImpact {
                stiffness_n_m_e,
                exponent,
                ..
            }
            | ContactLaw::HuntCrossley {
                stiffness_n_m_e,
                exponent,
                ..
            } => {
                *stiffness_n_m_e *= delta_ref.powf(*exponent - e);
                *exponent = e;
            }
        }
        c
    }
}

impl Validate for ContactLaw {
    fn validate(&self, c: &mut Checker) {
        match self {
            ContactLaw::AdamsImpact {
                stiffness_n_m_e,
                exponent,
                max_damping_n_s_m,
                penetration_m,
            } => {
                c.positive("stiffness_n_m_e", *stiffness_n_m_e, "N/m^e");
                exponent_check(c, *exponent);
                nonneg(c, "max_damping_n_s_m", *max_damping_n_s_m, "N s/m");
                c.positive("penetration_m", *penetration_m, "m");
            }
            ContactLaw::HuntCrossley {
                stiffness_n_m_e,
                exponent,
                damping_s_m,
            } => {
                c.positive("stiffness_n_m_e", *stiffness_n_m_e, "N/m^n");
                exponent_check(c, *exponent);
                nonneg(c, "damping_s_m", *damping_s_m, "s/m");
            }
        }
    }
}

fn exponent_check(c: &mut Checker, e: f64) {
    if !(e.is_finite() && e > 0.0 && e <= 4.0) {
        c.fail(
            "exponent",
            format!("is {e}"),
            "a finite number in (0, 4]",
            "1 is a linear spring, 1.5 Hertzian contact, ADAMS's default is 2.2; a contact \
             exponent <= 0 would make the force grow as the bodies separate",
        );
    }
}

pub(crate) fn nonneg(c: &mut Checker, field: &str, x: f64, unit: &str) -> bool {
    if !x.is_finite() || x < 0.0 {
        c.fail(
            field,
            if x.is_nan() {
                "is NaN".to_string()
            } else {
                format!("is {x}")
            },
            format!("a finite number >= 0 {unit}"),
            "",
        );
        false
    } else {
        true
    }
}

/// ADAMS `STEP(x, x0, h0, x1, h1)`: `h0` below `x0`, `h1` above `x1`, and the cubic
/// `h0 + (h1 − h0) Δ²(3 − 2Δ)`, `Δ = (x − x0)/(x1 − x0)`, between (C¹ at both ends).
pub fn step(x: f64, x0: f64, h0: f64, x1: f64, h1: f64) -> f64 {
    if x <= x0 {
        h0
    } else if x >= x1 {
        h1
    } else {
        let d = (x - x0) / (x1 - x0);
        h0 + (h1 - h0) * d * d * (3.0 - 2.0 * d)
    }
}

/// Coulomb friction with ADAMS's stiction/transition ramps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Friction {
    /// μ_s, reached at the stiction transition speed.
    pub static_coefficient: f64,
    /// μ_d, above the friction transition speed.
    pub dynamic_coefficient: f64,
    /// v_s, m/s.
    pub stiction_velocity_m_s: f64,
    /// v_d (> v_s), m/s.
    pub transition_velocity_m_s: f64,
}

impl Friction {
    /// μ at slip speed `v` (>= 0).
    pub fn coefficient(&self, v: f64) -> f64 {
        let v = v.abs();
        if v < self.stiction_velocity_m_s {
            step(
                v,
                0.0,
                0.0,
                self.stiction_velocity_m_s,
                self.static_coefficient,
            )
        } else {
            step(
                v,
                self.stiction_velocity_m_s,
                self.static_coefficient,
                self.transition_velocity_m_s,
                self.dynamic_coefficient,
            )
        }
    }
}

impl Validate for Friction {
    fn validate(&self, c: &mut Checker) {
        let s_ok = nonneg(c, "static_coefficient", self.static_coefficient, "");
        let d_ok = nonneg(c, "dynamic_coefficient", self.dynamic_coefficient, "");
        if s_ok && d_ok && self.static_coefficient < self.dynamic_coefficient {
            c.fail(
                "static_coefficient",
                format!(
                    "is {}, below dynamic_coefficient = {}: static friction is at least the \
                     dynamic (the ADAMS friction curve rises to μ_s, then falls to μ_d)",
                    self.static_coefficient, self.dynamic_coefficient
                ),
                "static_coefficient >= dynamic_coefficient",
                "swap them, or set both equal for a flat Coulomb curve (dry aluminium: 0.35 \
                 and 0.3)",
            );
        }
        let a = c.positive("stiction_velocity_m_s", self.stiction_velocity_m_s, "m/s");
        let b = c.positive(
            "transition_velocity_m_s",
            self.transition_velocity_m_s,
            "m/s",
        );
        if a && b && self.transition_velocity_m_s <= self.stiction_velocity_m_s {
            c.fail(
                "transition_velocity_m_s",
                format!(
                    "is {} m/s, not above stiction_velocity_m_s = {} m/s",
                    self.transition_velocity_m_s, self.stiction_velocity_m_s
                ),
                "transition_velocity_m_s > stiction_velocity_m_s",
                "slip speeds far below the impact speeds, e.g. 0.01 and 0.02 m/s",
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_is_c1_and_hits_its_ends() {
        assert_eq!(step(-1.0, 0.0, 2.0, 1.0, 5.0), 2.0);
        assert_eq!(step(2.0, 0.0, 2.0, 1.0, 5.0), 5.0);
        assert!((step(0.5, 0.0, 2.0, 1.0, 5.0) - 3.5).abs() < 1e-15);
        // Slope 0 at both ends: finite difference of size h gives O(h) slopes.
        let h = 1e-6;
        assert!((step(h, 0.0, 0.0, 1.0, 1.0) / h).abs() < 1e-5);
        assert!(((1.0 - step(1.0 - h, 0.0, 0.0, 1.0, 1.0)) / h).abs() < 1e-5);
    }

    #[test]
    fn laws_are_zero_outside_and_never_pull() {
        let a = ContactLaw::AdamsImpact {
            stiffness_n_m_e: 1e6,
            exponent: 1.5,
            max_damping_n_s_m: 100.0,
            penetration_m: 1e-3,
        };
        assert_eq!(a.force(-1e-3, 5.0), 0.0);
        // Elastic part k δ^e at zero rate.
        assert!((a.force(1e-4, 0.0) - 1e6 * 1e-6).abs() < 1e-9);
        // Full damping past the penetration depth.
        assert!((a.force(4e-3, 1.0) - (1e6 * 4e-3f64.powf(1.5) + 100.0)).abs() < 1e-9);
        // Fast separation is clamped at zero.
        assert_eq!(a.force(2e-3, -1e3), 0.0);
        let h = ContactLaw::HuntCrossley {
            stiffness_n_m_e: 1e6,
            exponent: 1.5,
            damping_s_m: 0.5,
        };
        assert!((h.force(1e-4, 2.0) - 1.0 * (1.0 + 1.0)).abs() < 1e-12);
        assert_eq!(h.force(1e-4, -10.0), 0.0);
        // Re-basing the exponent keeps the force at the reference penetration.
        let h2 = h.with_exponent(1.0, 2e-3);
        assert!((h2.force(2e-3, 0.0) - h.force(2e-3, 0.0)).abs() < 1e-9);
    }

    #[test]
    fn friction_ramps_through_zero() {
        let f = Friction {
            static_coefficient: 0.4,
            dynamic_coefficient: 0.3,
            stiction_velocity_m_s: 0.01,
            transition_velocity_m_s: 0.02,
        };
        assert_eq!(f.coefficient(0.0), 0.0);
        assert!((f.coefficient(0.01) - 0.4).abs() < 1e-15);
        assert!((f.coefficient(0.5) - 0.3).abs() < 1e-15);
        assert!(f.coefficient(0.005) > 0.0 && f.coefficient(0.005) < 0.4);
    }
}
