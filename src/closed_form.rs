//! Closed-form (or one-root) solutions that more than one workbench, and the tests, check
//! numerical results against. Each names the report section or textbook source it comes from.
//!
//! - [`longitudinal_period`]: the longitudinal fundamental of an elastic bar with end masses
//!   (report section B: cases 5a-5c, the beating study and the steady-rotation check).
//!
//! Closed forms that belong to one engine's model stay with it (the Kepler set-up in
//! `tether::kepler`, the pendulum closure time in `quadtrap::closure`); the integrators'
//! closed-form tests live in `tests/`.

/// Why a closed form has no value.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ClosedFormError {
    /// An input outside the closed form's domain.
    #[error("{name} = {value} is outside the closed form's domain: {expected}")]
    Domain {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// The root that defines it was not found.
    #[error("{what}: {cause}")]
    Root {
        what: &'static str,
        cause: crate::signal::RootError,
    },
}

/// Scan steps of [`try_longitudinal_period`] over (0, 1.0001 π/L]: the fundamental lies in
/// (0, π/L] and the next root beyond it, so a step of 5e-6 π/L holds one root at most. The
/// scan starts at k = 1e-7 kmax: a fundamental below that (kL ≈ sqrt(m_tether (1/m0 +
/// 1/m1)), so end masses over ~1e13 times the tether's) is reported as no sign change.
const LONGITUDINAL_SCAN_STEPS: usize = 200_000;

/// Longitudinal fundamental of a uniform bar (mass per length rho_a, stiffness ea, length l)
/// with end masses m0, m1 (0 = free end): the first nonzero root k of
/// mu1 (cos kL - mu0 sin kL) + sin kL + mu0 cos kL = 0, mu_i = m_i k / rho_a (from
/// u = cos kx - mu0 sin kx and the end-mass conditions), omega = k sqrt(ea/rho_a).
/// m0 = m1 = 0 gives k = pi/L (free-free, T = 2L/c); rho_a -> 0 gives the two-mass spring
/// omega^2 = (EA/L)(1/m0 + 1/m1). An infinite mass (`f64::INFINITY`, a Fixed end) is a
/// clamped end.
///
/// NaN for inputs outside the domain (see [`try_longitudinal_period`], which says why); for
/// valid inputs the root always exists (end masses only lower the fundamental below the
/// free-free and clamped-clamped pi/L).
pub fn longitudinal_period(rho_a: f64, ea: f64, l: f64, m0: f64, m1: f64) -> f64 {
    try_longitudinal_period(rho_a, ea, l, m0, m1).unwrap_or(f64::NAN)
}

/// [`longitudinal_period`], with the reason when there is none: rho_a, ea, l positive and
/// finite, m0, m1 >= 0 (or infinite); the first root is scanned for on
/// [`LONGITUDINAL_SCAN_STEPS`] steps of (0, 1.0001 pi/L] and located by
/// [`crate::signal::find_root`] to adjacent floats. No sign change on the scan is an error,
/// never the scan's end taken as a root.
pub fn try_longitudinal_period(
    rho_a: f64,
    ea: f64,
    l: f64,
    m0: f64,
    m1: f64,
) -> Result<f64, ClosedFormError> {
    for (name, value) in [("rho_a", rho_a), ("ea", ea), ("l", l)] {
        if !value.is_finite() || value <= 0.0 {
            return Err(ClosedFormError::Domain {
                name,
                value,
                expected: "positive and finite",
            });
        }
    }
    for (name, value) in [("m0", m0), ("m1", m1)] {
        if value.is_nan() || value < 0.0 {
            return Err(ClosedFormError::Domain {
                name,
                value,
                expected: ">= 0 (0: free end, infinite: clamped)",
            });
        }
    }
    // Divided by (1 + mu0)(1 + mu1) so that an infinite end mass (a Fixed end) is the
    // limit p = mu/(1+mu) -> 1, q = 1/(1+mu) -> 0: fixed-fixed gives sin kL = 0 (T = 2L/c),
    // fixed-free cos kL = 0 (T = 4L/c).
    let pq = |m: f64, k: f64| {
        if m.is_infinite() {
            (1.0, 0.0)
        } else {
            let mu = m * k / rho_a;
            (mu / (1.0 + mu), 1.0 / (1.0 + mu))
        }
    };
    let f = |k: f64| {
        let ((p0, q0), (p1, q1)) = (pq(m0, k), pq(m1, k));
        let (s, c) = (k * l).sin_cos();
        p1 * (c * q0 - p0 * s) + s * q0 * q1 + p0 * c * q1
    };
    // scan upward from a small k for the first sign change, then locate it
    let kmax = std::f64::consts::PI / l * 1.0001;
    let steps = LONGITUDINAL_SCAN_STEPS;
    let root = |cause| ClosedFormError::Root {
        what: "the longitudinal frequency equation has no root on (0, 1.0001 pi/L]",
        cause,
    };
    let (a, fa, b, fb) = first_sign_change(&f, kmax * 1e-7, kmax, steps).map_err(root)?;
    let k = crate::signal::find_root(
        |k| Ok(f(k)),
        a,
        fa,
        b,
        fb,
        crate::signal::RootTol::width(0.0),
    )
    .map_err(root)?
    .x;
    Ok(2.0 * std::f64::consts::PI / (k * (ea / rho_a).sqrt()))
}

/// The scan of [`try_longitudinal_period`]: from `k0` then `kmax i / steps`, i = 1..=steps,
/// the first pair of samples whose signs differ (or that ends on a zero).
fn first_sign_change(
    f: &impl Fn(f64) -> f64,
    k0: f64,
    kmax: f64,
    steps: usize,
) -> Result<(f64, f64, f64, f64), crate::signal::RootError> {
    let (mut x0, mut f0) = (k0, f(k0));
    for i in 1..=steps {
        let x1 = kmax * i as f64 / steps as f64;
        let f1 = f(x1);
        if f0.is_nan() || f1.is_nan() {
            let x = if f0.is_nan() { x0 } else { x1 };
            return Err(crate::signal::RootError::NotANumber { x, a: k0, b: kmax });
        }
        if f0 == 0.0 {
            return Ok((x0, f0, x0, f0));
        }
        if f1 == 0.0 || (f0 > 0.0) != (f1 > 0.0) {
            return Ok((x0, f0, x1, f1));
        }
        x0 = x1;
        f0 = f1;
    }
    Err(crate::signal::RootError::NoSignChange {
        a: k0,
        fa: f(k0),
        b: kmax,
        fb: f0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Free-free and clamped-clamped: k = pi/L, T = 2L/c, to round-off.
    #[test]
    fn longitudinal_limits_to_round_off() {
        let (rho_a, ea, l): (f64, f64, f64) = (0.02, 2.0e6, 1000.0);
        let c = (ea / rho_a).sqrt();
        for (m0, m1) in [(0.0, 0.0), (f64::INFINITY, f64::INFINITY)] {
            let t = try_longitudinal_period(rho_a, ea, l, m0, m1).unwrap();
            assert!((t - 2.0 * l / c).abs() <= 1e-12 * t, "{m0} {m1}: {t}");
        }
        // clamped-free: T = 4L/c
        let t = try_longitudinal_period(rho_a, ea, l, f64::INFINITY, 0.0).unwrap();
        assert!((t - 4.0 * l / c).abs() <= 1e-12 * t, "{t}");
    }

    /// Inputs outside the domain are errors (and NaN from the plain form), never a period.
    #[test]
    fn longitudinal_outside_the_domain_is_an_error() {
        let e = try_longitudinal_period(0.02, 2.0e6, 1000.0, -5.0, 0.0).unwrap_err();
        assert!(
            matches!(e, ClosedFormError::Domain { name: "m0", .. }),
            "{e}"
        );
        assert!(try_longitudinal_period(0.0, 2.0e6, 1000.0, 1.0, 1.0).is_err());
        assert!(try_longitudinal_period(0.02, 2.0e6, f64::NAN, 1.0, 1.0).is_err());
        assert!(longitudinal_period(0.02, 2.0e6, 1000.0, f64::NAN, 1.0).is_nan());
    }

    /// The scan reports no sign change as an error, not its end.
    #[test]
    fn a_scan_without_a_sign_change_is_an_error() {
        let r = first_sign_change(&|k: f64| 1.0 + k, 0.1, 1.0, 10);
        assert!(
            matches!(r, Err(crate::signal::RootError::NoSignChange { .. })),
            "{r:?}"
        );
    }
}
