//! Closed-form (or one-root) solutions that more than one workbench, and the tests, check
//! numerical results against. Each names the report section or textbook source it comes from.
//!
//! - [`longitudinal_period`]: the longitudinal fundamental of an elastic bar with end masses
//!   (report section B: cases 5a-5c, the beating study and the steady-rotation check).
//!
//! Closed forms that belong to one engine's model stay with it (the Kepler set-up in
//! `tether::kepler`, the pendulum closure time in `quadtrap::closure`); the integrators'
//! closed-form tests live in `tests/`.

/// Longitudinal fundamental of a uniform bar (mass per length rho_a, stiffness ea, length l)
/// with end masses m0, m1 (0 = free end): the first nonzero root k of
/// mu1 (cos kL - mu0 sin kL) + sin kL + mu0 cos kL = 0, mu_i = m_i k / rho_a (from
/// u = cos kx - mu0 sin kx and the end-mass conditions), omega = k sqrt(ea/rho_a).
/// m0 = m1 = 0 gives k = pi/L (free-free, T = 2L/c); rho_a -> 0 gives the two-mass spring
/// omega^2 = (EA/L)(1/m0 + 1/m1). An infinite mass (`f64::INFINITY`, a Fixed end) is a
/// clamped end.
pub fn longitudinal_period(rho_a: f64, ea: f64, l: f64, m0: f64, m1: f64) -> f64 {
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
    // scan upward from a small k for the first sign change, then bisect
    let kmax = std::f64::consts::PI / l * 1.0001;
    let steps = 200_000;
    let mut k0 = kmax * 1e-7;
    let mut f0 = f(k0);
    let mut root = kmax;
    for i in 1..=steps {
        let k1 = kmax * i as f64 / steps as f64;
        let f1 = f(k1);
        if f0 == 0.0 || f0.signum() != f1.signum() {
            let (mut a, mut b) = (k0, k1);
            for _ in 0..200 {
                let m = 0.5 * (a + b);
                if f(a).signum() == f(m).signum() {
                    a = m;
                } else {
                    b = m;
                }
            }
            root = 0.5 * (a + b);
            break;
        }
        k0 = k1;
        f0 = f1;
    }
    2.0 * std::f64::consts::PI / (root * (ea / rho_a).sqrt())
}
