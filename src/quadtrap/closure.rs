//! Closure time: the report's pendulum model (A 4.1.4), its exact large-angle form, the
//! symmetric closing mode of the actual mechanism, and the full model's simulated closure.
//!
//! - Report A 4.1.4: τ = 2π sqrt(L/g) · 2K/π with K the complete elliptic integral of the
//!   first kind at modulus k = sin(θ0/2), and "2K/π ≤ 1.002 for θ ≤ 10°"; closure = τ/4.
//! - Release from rest at θ0 to an angle θ1 > 0 (the plates interlock before the corners
//!   meet): t = sqrt(L/g) [K(k) − F(φ1, k)], sin φ1 = sin(θ1/2)/k (F: incomplete integral),
//!   by Carlson's symmetric R_F (Carlson 1995, "Numerical computation of real or complex
//!   elliptic integrals", Numer. Algorithms 10): F(φ, k) = sin φ R_F(cos²φ, 1 − k² sin²φ, 1).
//! - The mechanism is not a simple pendulum: in its symmetric closing mode (a = b, no bar
//!   slide, wires taut at angle θ) each corner carries a block (moving with the wire end) and
//!   one bar, which moves with the corner vertically but only at 1/√2 of its horizontal speed
//!   (the bar's centre sits on the side's middle). Lagrange, per corner:
//!   `m(θ) l² θ̈ + ½ m'(θ) l² θ̇² = −(m_c + m_b) g l sinθ − √2 T_s l cosθ`,
//!   `m(θ) = m_c + m_b (1 − cos²θ / 2)`, T_s the closing spring's tension. For small angles
//!   and no spring: ω² = (m_c + m_b) g / ((m_c + m_b/2) l), faster than the simple pendulum
//!   by sqrt((m_c + m_b)/(m_c + m_b/2)) (1.18 with the report's 60 lb plates and 80 lb bars).

use std::ops::ControlFlow;

use serde::Serialize;

use super::model::{Mode, Model, Params, N_STATE, S};
use super::scenario::QuadTrapScenario;
use crate::integrate::IntegrateError;
use crate::signal::{hermite_first_root, RootError};

/// Carlson's R_F(x, y, z) by duplication (relative error < 1e-15 after the loop).
pub fn carlson_rf(x: f64, y: f64, z: f64) -> f64 {
    let (mut x, mut y, mut z) = (x, y, z);
    for _ in 0..100 {
        let (sx, sy, sz) = (x.sqrt(), y.sqrt(), z.sqrt());
        let lam = sx * sy + sy * sz + sz * sx;
        x = 0.25 * (x + lam);
        y = 0.25 * (y + lam);
        z = 0.25 * (z + lam);
        let mu = (x + y + z) / 3.0;
        let dx = 1.0 - x / mu;
        let dy = 1.0 - y / mu;
        let dz = 1.0 - z / mu;
        if dx.abs().max(dy.abs()).max(dz.abs()) < 1e-4 {
            let e2 = dx * dy - dz * dz;
            let e3 = dx * dy * dz;
            return (1.0 - e2 / 10.0 + e3 / 14.0 + e2 * e2 / 24.0 - 3.0 * e2 * e3 / 44.0)
                / mu.sqrt();
        }
    }
    f64::NAN
}

/// Complete elliptic integral of the first kind, K(k) (modulus k, 0 <= k < 1).
pub fn ellip_k(k: f64) -> f64 {
    carlson_rf(0.0, 1.0 - k * k, 1.0)
}

/// Incomplete elliptic integral of the first kind F(φ, k).
pub fn ellip_f(phi: f64, k: f64) -> f64 {
    let (s, c) = phi.sin_cos();
    s * carlson_rf(c * c, 1.0 - k * k * s * s, 1.0)
}

/// Period of a simple pendulum of length `l` in `g` released at `theta0` (rad).
pub fn pendulum_period(l: f64, g: f64, theta0: f64) -> f64 {
    4.0 * (l / g).sqrt() * ellip_k((theta0 / 2.0).sin())
}

/// The factor 2K/π by which the large-angle period exceeds 2π sqrt(L/g).
pub fn large_angle_factor(theta0: f64) -> f64 {
    2.0 * ellip_k((theta0 / 2.0).sin()) / std::f64::consts::PI
}

/// Time for a simple pendulum released from rest at `theta0` to reach `theta1` (0 <= θ1 <= θ0).
pub fn pendulum_time_to(l: f64, g: f64, theta0: f64, theta1: f64) -> f64 {
    let k = (theta0 / 2.0).sin();
    let s = ((theta1 / 2.0).sin() / k).clamp(0.0, 1.0);
    (l / g).sqrt() * (ellip_k(k) - ellip_f(s.asin(), k))
}

/// The trap's pendulum closure time, s: a simple pendulum of the wire length released from
/// the open corners' angle (asin(√2 a_open / l)) to the interlock's (asin(√2 a_min / l)), in
/// the trap's g (elliptic integrals, no springs, bars' inertia or slack). A time scale of the
/// closure that needs no simulation (the quiet-phase rule of the shot); the simulated
/// closure ([`simulate`]) is the trap's actual one.
pub fn pendulum_closure(p: &Params) -> f64 {
    let s2 = std::f64::consts::SQRT_2;
    let th0 = (s2 * p.a_open / p.wire_len).min(1.0).asin();
    let th1 = (s2 * p.a_min / p.wire_len).min(1.0).asin().min(th0);
    pendulum_time_to(p.wire_len, p.g, th0, th1)
}

/// The symmetric closing mode of the mechanism (taut wires): θ(t) from release at θ0 (from
/// rest) to the interlock angle θ1, by RK4 at 1e-4 sqrt(l/g). Returns (closure time, wire
/// tension at release: negative = the spring pulls the wires slack and the taut-wire model no
/// longer holds). The closure time is NaN when θ never reaches θ1 (10^7 steps, 1000
/// sqrt(l/g)) or θ is not finite: a mode that does not close has no closure time.
pub fn symmetric_mode_closure(
    m_block: f64,
    m_bar: f64,
    l: f64,
    g: f64,
    spring: &dyn Fn(f64) -> f64,
    theta0: f64,
    theta1: f64,
) -> (f64, f64) {
    symmetric_mode_closure_with_bearings(
        m_block, m_bar, l, g, spring, 0.0, 0.0, 0.01, theta0, theta1,
    )
}

/// [`symmetric_mode_closure`] with the bearings' viscous damping `c` (N s/m per block-on-bar
/// bearing) and rolling friction `f` (N, regularised over `v0`): per corner the generalised
/// forces `−c l² cos²θ θ̇` and `−√2 f sgn(ȧ) l cosθ` (virtual work of the model's Q_s).
#[allow(clippy::too_many_arguments)]
pub fn symmetric_mode_closure_with_bearings(
    m_block: f64,
    m_bar: f64,
    l: f64,
    g: f64,
    spring: &dyn Fn(f64) -> f64,
    c: f64,
    f: f64,
    v0: f64,
    theta0: f64,
    theta1: f64,
) -> (f64, f64) {
    let mc = m_block;
    let mb = m_bar;
    let c_b = c;
    let acc = |th: f64, om: f64| -> f64 {
        let (s, c) = th.sin_cos();
        let m = mc + mb * (1.0 - c * c / 2.0);
        let dm = mb * c * s;
        // a = l sinθ / √2: spring tension as a function of the side 2a.
        let side = std::f64::consts::SQRT_2 * l * s;
        let ts = spring(side);
        let adot = l * c * om / std::f64::consts::SQRT_2;
        let bearings = -c_b * l * l * c * c * om
            - std::f64::consts::SQRT_2 * f * super::contact::step(adot, -v0, -1.0, v0, 1.0) * l * c;
        (-(mc + mb) * g * l * s
            - std::f64::consts::SQRT_2 * ts * l * c
            - 0.5 * dm * l * l * om * om
            + bearings)
            / (m * l * l)
    };
    // Wire tension at release (rest): from the per-corner force balance along the wire with
    // the radial inertia m_c + m_b/2 and the vertical m_c + m_b.
    let (s0, c0) = theta0.sin_cos();
    let mr = mc + mb / 2.0;
    let mz = mc + mb;
    let ts0 = spring(std::f64::consts::SQRT_2 * l * s0);
    let t_release =
        (g * c0 - std::f64::consts::SQRT_2 * ts0 * s0 / mr) / (s0 * s0 / mr + c0 * c0 / mz);
    let tscale = (l / g).sqrt();
    let h = tscale * 1e-4;
    let (mut th, mut om, mut t) = (theta0, 0.0f64, 0.0f64);
    for _ in 0..10_000_000 {
        let f = |th: f64, om: f64| (om, acc(th, om));
        let (k1a, k1b) = f(th, om);
        let (k2a, k2b) = f(th + 0.5 * h * k1a, om + 0.5 * h * k1b);
        let (k3a, k3b) = f(th + 0.5 * h * k2a, om + 0.5 * h * k2b);
        let (k4a, k4b) = f(th + h * k3a, om + h * k3b);
        let th_n = th + h / 6.0 * (k1a + 2.0 * k2a + 2.0 * k3a + k4a);
        let om_n = om + h / 6.0 * (k1b + 2.0 * k2b + 2.0 * k3b + k4b);
        if th_n <= theta1 {
            // Cubic Hermite root between the two steps (NaN only for non-finite θ, ω).
            let tc = hermite_first_root(t, th - theta1, om, t + h, th_n - theta1, om_n)
                .unwrap_or(f64::NAN);
            return (tc, t_release);
        }
        if !th_n.is_finite() || !om_n.is_finite() {
            break;
        }
        th = th_n;
        om = om_n;
        t += h;
    }
    (f64::NAN, t_release)
}

/// Why the empty trap's simulated closure has no closure time.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ClosureError {
    /// The integrator stopped before both half-sides reached the interlock.
    #[error(
        "the empty trap's closure could not be simulated: {0} (the closure integrates with \
         RKF45 at the scenario's integrator.rtol / atol: loosen them)"
    )]
    Integrate(IntegrateError),
    /// The run reached its end with a half-side still open.
    #[error(
        "the empty trap did not close within {t_end_s} s of release (half-sides {a_m:?} m, \
         interlock at {a_min_m} m): check the closing spring and the wire geometry"
    )]
    NotClosed {
        t_end_s: f64,
        a_m: [f64; 2],
        a_min_m: f64,
    },
    /// A half-side's crossing of the interlock could not be located between two steps.
    #[error("the empty trap's interlock crossing could not be located: {0}")]
    Root(RootError),
}

/// The simulated closure of the empty trap (payload far away), released at t = 0.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ClosureRun {
    /// Both half-sides at the interlock, s after release.
    pub t_closed_s: f64,
    /// Half-side a and node-1 z reading (g) over time: (t, a, z_g).
    pub history: Vec<(f64, f64, f64)>,
    /// Smallest wire tension in the first 20 ms after release, N (0: slack).
    pub min_tension_after_release_n: f64,
    /// Node-1 z reading just after release, g.
    pub z_reading_after_release_g: f64,
    /// Release angle, deg.
    pub release_angle_deg: f64,
}

impl ClosureError {
    /// A failed gating check that shows this error in a run's checks (the study that needs
    /// the closure was not run).
    pub fn failed_check(&self) -> crate::check::CheckLine {
        crate::check::CheckLine::at_most(
            &format!("empty-trap closure simulated ({self})"),
            f64::NAN,
            CLOSURE_T_END_S,
            "s",
            "closure::simulate: the tuned trigger, the acceptance map and P(capture) need it",
        )
    }
}

/// The simulated closure's time limit after release, s, times the trap's time unit.
pub const CLOSURE_T_END_S: f64 = 20.0;

/// Release the empty trap from rest at t = 0 and integrate until it is closed (at most
/// [`CLOSURE_T_END_S`]). A closure that cannot close (the integrator fails, or a half-side
/// is still open at the end) is a [`ClosureError`], never a closure time.
pub fn simulate(s: &QuadTrapScenario) -> Result<ClosureRun, ClosureError> {
    simulate_params(
        &Params::from_scenario(s),
        s.integrator.rtol,
        s.integrator.atol,
    )
}

/// [`simulate`] on explicit parameters and tolerances.
pub fn simulate_params(p: &Params, rtol: f64, atol: f64) -> Result<ClosureRun, ClosureError> {
    let y = super::model::initial_state(
        p,
        nalgebra::Vector3::new(0.0, 0.0, -1e4),
        nalgebra::UnitQuaternion::identity(),
        nalgebra::Vector3::zeros(),
        nalgebra::Vector3::zeros(),
    );
    let mut model = Model::new(p.clone());
    model.mode = Mode {
        trap_active: true,
        locked: false,
        payload_active: false,
        contact: false,
        latch: [false; 2],
    };
    let probe_model = model.clone();
    let mut out = ClosureRun {
        release_angle_deg: (p.a_open * std::f64::consts::SQRT_2 / p.wire_len)
            .min(1.0)
            .asin()
            .to_degrees(),
        min_tension_after_release_n: f64::INFINITY,
        ..Default::default()
    };
    let mut prev: Option<(f64, [f64; N_STATE], [f64; N_STATE])> = None;
    let mut hit = [None::<f64>; 2];
    let mut t_closed: Option<f64> = None;
    let mut root_failure: Option<RootError> = None;
    let mut a_last = [p.a_open; 2];
    let mut first = true;
    // In the trap's own units (per-component tolerances; times below are 20 ms, 0.1 ms and
    // 2 ms T, the time limit CLOSURE_T_END_S T), as the shot integrates.
    let u = p.scale;
    let units = u.state_units();
    let t_end = CLOSURE_T_END_S * u.time;
    let mut observe = |t: f64, zz: &[f64]| -> ControlFlow<()> {
        let mut y1 = [0.0; N_STATE];
        super::scaling::from_units(zz, &units, &mut y1);
        let (pb, dy) = probe_model.probe(&y1);
        if first {
            out.z_reading_after_release_g = pb.node1.z / crate::units::STANDARD_GRAVITY_M_S2;
            first = false;
        }
        if t <= 0.02 * u.time {
            for tw in pb.wire_tension {
                out.min_tension_after_release_n = out.min_tension_after_release_n.min(tw);
            }
        }
        out.history
            .push((t, y1[S], pb.node1.z / crate::units::STANDARD_GRAVITY_M_S2));
        a_last = [y1[S], y1[S + 1]];
        if let Some((t0, y0, dy0)) = &prev {
            for (c, h) in hit.iter_mut().enumerate() {
                let x0 = y0[S + c] - p.a_min;
                let x1 = y1[S + c] - p.a_min;
                if h.is_none() && x0 > 0.0 && x1 <= 0.0 {
                    match hermite_first_root(*t0, x0, dy0[S + c], t, x1, dy[S + c]) {
                        Ok(tc) => *h = Some(tc),
                        Err(e) => {
                            root_failure = Some(e);
                            return ControlFlow::Break(());
                        }
                    }
                }
            }
        }
        prev = Some((t, y1, dy));
        if let [Some(a), Some(b)] = hit {
            t_closed = Some(a.max(b));
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    };
    let mut cfg =
        crate::integrate::IntegratorConfig::new(crate::integrate::Method::Rkf45, 1e-4 * u.time)
            .with_tolerances(rtol, atol);
    cfg.dt_max_s = 0.002 * u.time;
    let mut z = [0.0; N_STATE];
    super::scaling::to_units(&y, &units, &mut z);
    let mut sys = super::scaling::Scaled::new(&mut model, units);
    let run = crate::integrate::integrate(&mut sys, &cfg, 0.0, &mut z, t_end, &mut observe);
    if let Some(e) = root_failure {
        return Err(ClosureError::Root(e));
    }
    run.map_err(ClosureError::Integrate)?;
    out.t_closed_s = t_closed.ok_or(ClosureError::NotClosed {
        t_end_s: t_end,
        a_m: a_last,
        a_min_m: p.a_min,
    })?;
    if !out.min_tension_after_release_n.is_finite() {
        out.min_tension_after_release_n = 0.0;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elliptic_integrals_match_tables() {
        // K(0) = π/2; K(sin 45°) = 1.8540746773013719 (A&S Table 17.1, m = 0.5).
        assert!((ellip_k(0.0) - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((ellip_k(0.5f64.sqrt()) - 1.854_074_677_301_372).abs() < 1e-14);
        // F(π/2, k) = K(k); F(φ, 0) = φ.
        assert!((ellip_f(std::f64::consts::FRAC_PI_2, 0.3) - ellip_k(0.3)).abs() < 1e-15);
        assert!((ellip_f(0.7, 0.0) - 0.7).abs() < 1e-15);
        // The report's bound: 2K/π <= 1.002 for θ0 <= 10°. Series (A&S 17.3.11):
        // 2K/π = 1 + k²/4 + 9k⁴/64 + 25k⁶/256 + 1225k⁸/16384 + ...; the remainder after
        // the k⁶ term is below twice the k⁸ term for k this small.
        let f10 = large_angle_factor(10f64.to_radians());
        let k: f64 = 5f64.to_radians().sin();
        assert!(f10 <= 1.002);
        let series = 1.0 + k * k / 4.0 + 9.0 * k.powi(4) / 64.0 + 25.0 * k.powi(6) / 256.0;
        assert!((f10 - series).abs() < 2.0 * 1225.0 / 16384.0 * k.powi(8));
    }

    #[test]
    fn time_to_angle_closes_at_a_quarter_period() {
        let (l, g) = (100.0, 19.8);
        for th0 in [0.05f64, 0.5, 1.2] {
            let q = pendulum_time_to(l, g, th0, 0.0);
            assert!((q - pendulum_period(l, g, th0) / 4.0).abs() < 1e-12);
        }
        // Small angles: θ = θ0 cos(ωt), so t(θ1) = acos(θ1/θ0)/ω to O(θ0²).
        let th0 = 1e-3;
        let t = pendulum_time_to(l, g, th0, 0.4 * th0);
        let w = (g / l).sqrt();
        assert!((t - (0.4f64).acos() / w).abs() < 1e-6 * t);
    }

    #[test]
    fn symmetric_mode_reduces_to_the_pendulum_without_bars() {
        let (l, g) = (1.3, 9.81);
        let th0 = 0.9;
        let (t, _) = symmetric_mode_closure(1.0, 0.0, l, g, &|_| 0.0, th0, 0.1);
        let exact = pendulum_time_to(l, g, th0, 0.1);
        // RK4 at h = 1e-4 sqrt(l/g): global error ~ (h ω)^4 ~ 1e-16; the root is O(h^4).
        assert!((t - exact).abs() < 1e-9, "{t} vs {exact}");
        // Heavy bars close faster: small-angle ratio sqrt((mc + mb)/(mc + mb/2)).
        let th0 = 1e-3;
        let (tb, _) = symmetric_mode_closure(1.0, 1.0, l, g, &|_| 0.0, th0, 0.5 * th0);
        let (tp, _) = symmetric_mode_closure(1.0, 0.0, l, g, &|_| 0.0, th0, 0.5 * th0);
        assert!(
            (tp / tb - (2.0f64 / 1.5).sqrt()).abs() < 1e-5,
            "{}",
            tp / tb
        );
    }
}
