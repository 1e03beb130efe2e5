//! The force contract of `src/tether/force.rs`, run through every formulation.
//!
//! Test force ([`Swirl`]): per unit unstretched length f(s) = f0 (L_pass / L) e^(kappa x)
//! along t x z (t the unit tangent chi / |chi|), plus a constant force F_b on each node
//! that carries a body (the two end bodies). L_pass is the total tether length the
//! whole-state pass ([`ForceModel::prepare`]) sums over the nodes' carriers, so a kernel
//! that skips the pass, a zero tangent (the bead model's old one), a node mass in kg read
//! as kg/m or an end node without its share of tether all change the totals.
//!
//! What is checked, from the equations of motion: the tether's internal forces cancel in
//! the total force and, for a straight tether (the initial layout lies along -x), in the
//! torque about the CM, so d(sum m v)/dt = F and dH_cm/dt = tau of the external force
//! alone, where for the continuous tether
//! F = int_0^L f(s) ds (t x z) + 2 F_b and
//! tau = int_0^L (r(s) - c) x f(s) (t x z) ds + sum_b (r_b - c) x F_b.
//! A discretisation replaces the integrals by its node quadrature: the 3-point SBP norm,
//! the lumped (staggered, bead-spring) masses and the rigid reference built on either are
//! the trapezoidal rule, |E| <= L h^2 max|g''| / 12 (h = ds, g the integrand); the 5-point
//! SBP norm is exact to cubics, so its error falls as h^4. The rates are measured from
//! the right-hand side (momentum and spin angular momentum differenced along dy, which
//! is exact for the inertial states, whose momenta are linear / quadratic in y, and
//! second order in the step for the rigid-relative one); the test asserts each
//! formulation's error is within its quadrature bound, falls at its order as n doubles,
//! and that the formulations agree with each other within the sum of their bounds.

mod tether_common;

use mxer::integrate::OdeSystem;
use mxer::tether::*;

const F0: f64 = 2.0;
const F_BODY: [f64; 3] = [3.0, -5.0, 0.0];

#[derive(Clone, Debug)]
struct Swirl {
    /// Unstretched tether length, m (the pass's sum divided by this is 1).
    length_m: f64,
    /// 1/m.
    kappa: f64,
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

impl ForceModel for Swirl {
    type Pass = f64;
    fn prepare(&self, s: &StateView<'_>) -> f64 {
        (0..s.nodes()).map(|i| s.point(i).carrier.length_m).sum()
    }
    fn acceleration(&self, pass: &f64, p: &ForcePoint) -> [f64; 3] {
        let dir = cross(p.unit_tangent(), [0.0, 0.0, 1.0]);
        let mag = F0 * (pass / self.length_m) * (self.kappa * p.r[0]).exp();
        p.node_accel(dir.map(|d| d * mag), F_BODY)
    }
    fn parts(&self) -> Parts {
        Parts::other("the contract test force")
    }
}

/// Case 5b's tether, rotating, with unequal end bodies and a heavier tether (so the
/// per-length and the body forces are of one size), n nodes.
fn scenario(n: usize) -> TetherScenario {
    let mut s = tether_common::load("case5b.ron");
    s.case = None;
    s.model.nodes = n;
    s.tether.mass_per_length_kg_m = 0.2;
    s.end_0 = EndBody::Mass(500.0);
    s.end_1 = EndBody::Mass(2000.0);
    s
}

/// Total force (x, y) and torque about the CM (z) of the external force, as the model's
/// right-hand side applies it at state `y`: momentum and spin angular momentum
/// differenced along dy with step `h`.
fn rates<S: TetherSystem>(m: &mut S, y: &[f64], h: f64) -> ([f64; 3], f64) {
    let mut dy = vec![0.0; y.len()];
    m.rhs(0.0, y, &mut dy);
    let at = |sign: f64| -> ([f64; 3], f64) {
        let yy: Vec<f64> = y.iter().zip(&dy).map(|(a, d)| a + sign * h * d).collect();
        let w = m.node_masses();
        let mt: f64 = w.iter().sum();
        let (mut p, mut c) = ([0.0; 3], [0.0; 3]);
        for (i, wi) in w.iter().enumerate() {
            let (r, v) = (m.pos(&yy, i), m.vel(&yy, i));
            for k in 0..3 {
                p[k] += wi * v[k];
                c[k] += wi * r[k] / mt;
            }
        }
        let vc = p.map(|x| x / mt);
        let mut hz = 0.0;
        for (i, wi) in w.iter().enumerate() {
            let (r, v) = (m.pos(&yy, i), m.vel(&yy, i));
            hz += wi
                * cross(
                    [r[0] - c[0], r[1] - c[1], r[2] - c[2]],
                    [v[0] - vc[0], v[1] - vc[1], v[2] - vc[2]],
                )[2];
        }
        (p, hz)
    };
    let ((pp, hp), (pm, hm)) = (at(1.0), at(-1.0));
    (
        std::array::from_fn(|k| (pp[k] - pm[k]) / (2.0 * h)),
        (hp - hm) / (2.0 * h),
    )
}

/// The continuous tether's F and tau (composite Simpson, 4000 intervals: error
/// ~ L h^4 max|g''''| / 180 < 1e-13 relative here), for the straight layout of `m`
/// (end nodes at `ra`, `rb`, CM `c`), and the trapezoidal bound on a node quadrature of
/// spacing `ds` (L ds^2 max|g''| / 12 for each integrand).
struct Exact {
    force: [f64; 3],
    torque: f64,
    bound_force: f64,
    bound_torque: f64,
}

fn exact(f: &Swirl, ra: [f64; 3], rb: [f64; 3], c: [f64; 3], ds: f64) -> Exact {
    let l = f.length_m;
    let x = |s: f64| ra[0] + (rb[0] - ra[0]) * s / l;
    let y = |s: f64| ra[1] + (rb[1] - ra[1]) * s / l;
    let t = {
        let d = [rb[0] - ra[0], rb[1] - ra[1], 0.0];
        let n = (d[0] * d[0] + d[1] * d[1]).sqrt();
        [d[0] / n, d[1] / n, 0.0]
    };
    let dir = cross(t, [0.0, 0.0, 1.0]);
    let g = |s: f64| F0 * (f.kappa * x(s)).exp();
    let lever = |s: f64| cross([x(s) - c[0], y(s) - c[1], 0.0], dir)[2];
    let k = 4000;
    let h = l / k as f64;
    let (mut fi, mut ti) = (0.0, 0.0);
    for j in 0..=k {
        let s = j as f64 * h;
        let w = if j == 0 || j == k {
            1.0
        } else if j % 2 == 1 {
            4.0
        } else {
            2.0
        };
        fi += w * g(s) * h / 3.0;
        ti += w * g(s) * lever(s) * h / 3.0;
    }
    let mut force = dir.map(|d| d * fi);
    let mut torque = ti;
    for rbody in [ra, rb] {
        for k in 0..3 {
            force[k] += F_BODY[k];
        }
        torque += cross(
            [rbody[0] - c[0], rbody[1] - c[1], 0.0],
            [F_BODY[0], F_BODY[1], 0.0],
        )[2];
    }
    // g = F0 e^(kappa x(s)): g'' = (kappa x')^2 g; lever = a + b s (linear in s), so
    // (g lever)'' = g'' lever + 2 g' b, |.| <= g (kappa x')^2 |lever| + 2 g |kappa x'| |b|.
    let xp = (rb[0] - ra[0]) / l;
    let gmax = g(0.0).max(g(l));
    let lmax = lever(0.0).abs().max(lever(l).abs());
    let b = (lever(l) - lever(0.0)) / l;
    let g2 = (f.kappa * xp).powi(2) * gmax;
    let gl2 = g2 * lmax + 2.0 * gmax * (f.kappa * xp).abs() * b.abs();
    Exact {
        force,
        torque,
        bound_force: l * ds * ds * g2 / 12.0,
        bound_torque: l * ds * ds * gl2 / 12.0,
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Form {
    Three,
    Five,
    Staggered,
    Bead,
    Rigid,
    Relative,
}

struct Measured {
    err_force: f64,
    err_torque: f64,
    bound_force: f64,
    bound_torque: f64,
    force: [f64; 3],
    torque: f64,
}

fn measure<S: TetherSystem>(s: &TetherScenario, f: &Swirl, mut m: S, h: f64) -> Measured {
    let lay = initial_state(s, m.node_masses()).expect("layout");
    let y = m.state_from(&lay);
    let (force, torque) = rates(&mut m, &y, h);
    judge(force, torque, f, &lay)
}

/// The measured totals against the continuous tether's for the straight layout `lay`.
fn judge(force: [f64; 3], torque: f64, f: &Swirl, lay: &InitialLayout) -> Measured {
    let n = lay.r.len();
    let e = &exact(
        f,
        lay.r[0],
        lay.r[n - 1],
        lay.cm,
        f.length_m / (n - 1) as f64,
    );
    let fe = (e.force[0].powi(2) + e.force[1].powi(2)).sqrt();
    Measured {
        err_force: ((force[0] - e.force[0]).powi(2) + (force[1] - e.force[1]).powi(2)).sqrt(),
        err_torque: (torque - e.torque).abs(),
        // round-off of the sums and of the differencing: 1e-10 of the totals
        bound_force: e.bound_force + 1e-10 * fe,
        bound_torque: e.bound_torque + 1e-10 * e.torque.abs(),
        force,
        torque,
    }
}

/// The rigid reference built on the 3-point continuum's masses and carriers.
fn measure_rigid(s: &TetherScenario, f: &Swirl) -> Measured {
    let p = TetherParams::from_scenario(s);
    let m = Continuum::new(&p, Stencil::Three, f.clone());
    let lay = initial_state(s, m.node_masses()).expect("layout");
    let n = m.nodes();
    let axis = {
        let d = [lay.r[n - 1][0] - lay.r[0][0], lay.r[n - 1][1] - lay.r[0][1]];
        let l = (d[0] * d[0] + d[1] * d[1]).sqrt();
        [d[0] / l, d[1] / l]
    };
    let xi: Vec<f64> = lay
        .r
        .iter()
        .map(|r| (r[0] - lay.cm[0]) * axis[0] + (r[1] - lay.cm[1]) * axis[1])
        .collect();
    let total: f64 = m.node_masses().iter().sum();
    let mut rig = RigidTether::new(
        m.node_masses().to_vec(),
        xi,
        m.carriers().to_vec(),
        f.clone(),
    );
    let y = rigid_state(
        lay.cm,
        lay.v_cm,
        axis[1].atan2(axis[0]),
        s.initial.rotation_rate_rad_s,
    );
    let mut dy = [0.0; 8];
    rig.rhs(0.0, &y, &mut dy);
    let force = [total * dy[3], total * dy[4], total * dy[5]];
    let torque = rig.inertia() * dy[7];
    judge(force, torque, f, &lay)
}

fn run_form(form: Form, n: usize) -> Measured {
    let s = scenario(n);
    let f = Swirl {
        length_m: s.tether.length_m,
        kappa: 1.5 / s.tether.length_m,
    };
    let p = TetherParams::from_scenario(&s);
    // differencing step: exact for the inertial states at any h; the rigid-relative
    // positions turn with theta, so its error is ~ (w h)^2 = 1e-8 at h = 0.01 s
    let h = 0.01;
    match form {
        Form::Three => measure(&s, &f, Continuum::new(&p, Stencil::Three, f.clone()), h),
        Form::Five => measure(&s, &f, Continuum::new(&p, Stencil::Five, f.clone()), h),
        Form::Staggered => measure(&s, &f, Staggered::new(&p, f.clone()), h),
        Form::Bead => measure(&s, &f, BeadSpring::new(&p, f.clone()), h),
        Form::Rigid => measure_rigid(&s, &f),
        Form::Relative => {
            let inner = Continuum::new(&p, Stencil::Three, f.clone());
            let lay = initial_state(&s, inner.node_masses()).expect("layout");
            let mut m = measure(&s, &f, RigidRelative::new(inner, &lay), h);
            // the (w h)^2 differencing error of the rotating reference, on top
            m.bound_force += 1e-7 * m.force[1].abs();
            m.bound_torque += 1e-7 * m.torque.abs();
            m
        }
    }
}

const NS: [usize; 4] = [11, 21, 41, 81];
const ALL: [Form; 6] = [
    Form::Three,
    Form::Five,
    Form::Staggered,
    Form::Bead,
    Form::Rigid,
    Form::Relative,
];

#[test]
fn every_formulation_applies_the_total_force_and_torque_within_its_quadrature_bound() {
    for form in ALL {
        for n in NS {
            let m = run_form(form, n);
            eprintln!(
                "{form:?} n = {n}: |dF| = {:.3e} (bound {:.3e}), |dtau| = {:.3e} (bound {:.3e})",
                m.err_force, m.bound_force, m.err_torque, m.bound_torque
            );
            assert!(m.err_force <= m.bound_force, "{form:?} n = {n}: force");
            assert!(m.err_torque <= m.bound_torque, "{form:?} n = {n}: torque");
        }
    }
}

#[test]
fn the_error_falls_at_each_schemes_quadrature_order() {
    // trapezoid: e(n) / e(2n - 1) -> 4 as h halves; the 5-point SBP norm: -> 16
    for (form, lo) in [
        (Form::Three, 3.5),
        (Form::Staggered, 3.5),
        (Form::Bead, 3.5),
        (Form::Rigid, 3.5),
        (Form::Relative, 3.5),
        (Form::Five, 12.0),
    ] {
        let e: Vec<Measured> = NS[1..].iter().map(|&n| run_form(form, n)).collect();
        for w in e.windows(2) {
            let (rf, rt) = (
                w[0].err_force / w[1].err_force,
                w[0].err_torque / w[1].err_torque,
            );
            eprintln!("{form:?}: force error ratio {rf:.2}, torque error ratio {rt:.2}");
            assert!(
                rf > lo && rt > lo,
                "{form:?}: ratios {rf}, {rt} (want > {lo})"
            );
        }
    }
}

#[test]
fn the_formulations_agree_with_each_other_within_their_bounds() {
    let n = 41;
    let all: Vec<(Form, Measured)> = ALL.into_iter().map(|f| (f, run_form(f, n))).collect();
    for (fa, a) in &all {
        for (fb, b) in &all {
            let df = ((a.force[0] - b.force[0]).powi(2) + (a.force[1] - b.force[1]).powi(2)).sqrt();
            assert!(
                df <= a.bound_force + b.bound_force,
                "{fa:?} vs {fb:?}: force {df:e}"
            );
            let dt = (a.torque - b.torque).abs();
            assert!(
                dt <= a.bound_torque + b.bound_torque,
                "{fa:?} vs {fb:?}: torque {dt:e}"
            );
        }
    }
}

#[test]
fn a_sum_keeps_every_part_and_the_fast_path_says_why_not() {
    let g = PointGravity { mu: 3.986e14 };
    let f = Swirl {
        length_m: 1.0,
        kappa: 0.0,
    };
    let sum = Sum(g, f.clone());
    let parts = sum.parts();
    assert_eq!(parts.point_gravity_mu, Some(3.986e14));
    assert_eq!(parts.other, Some("the contract test force"));
    assert_eq!(parts.only_point_gravity(), None);
    assert_eq!(Sum(g, g).parts().only_point_gravity(), None);
    assert_eq!(Sum(g, NoForce).parts().only_point_gravity(), Some(3.986e14));
    // the fused kernels refuse the sum, naming the part they cannot carry
    let s = tether_common::load("rma.ron");
    let p = TetherParams::from_scenario(&s);
    assert_eq!(
        FastRk4::try_new_three(&Continuum::new(&p, Stencil::Three, sum.clone())).err(),
        Some(NotFast::Force("the contract test force"))
    );
    assert!(FastRk4::try_new_three(&Continuum::new(&p, Stencil::Three, g)).is_ok());
    assert_eq!(fast_path(&s), Ok(()));
    // and the generic kernels evaluate both parts: the sum's acceleration at the tip is
    // the sum of the two models' own
    let m = Continuum::new(&p, Stencil::Three, sum);
    let lay = initial_state(&s, m.node_masses()).expect("layout");
    let y = m.state_from(&lay);
    let mut dy_sum = vec![0.0; y.len()];
    let mut dy_g = vec![0.0; y.len()];
    let mut dy_f = vec![0.0; y.len()];
    let mut ms = m;
    ms.rhs(0.0, &y, &mut dy_sum);
    Continuum::new(&p, Stencil::Three, g).rhs(0.0, &y, &mut dy_g);
    let mut mf = Continuum::new(&p, Stencil::Three, f);
    mf.rhs(0.0, &y, &mut dy_f);
    let mut m0 = Continuum::new(&p, Stencil::Three, NoForce);
    let mut dy_0 = vec![0.0; y.len()];
    m0.rhs(0.0, &y, &mut dy_0);
    let k = 9 * (ms.nodes() - 1) + 3;
    for c in 0..3 {
        let want = (dy_g[k + c] - dy_0[k + c]) + (dy_f[k + c] - dy_0[k + c]);
        let got = dy_sum[k + c] - dy_0[k + c];
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1e-12),
            "{got} vs {want}"
        );
    }
}

// ---------------------------------------------------------------------------------------
// The differential form of point gravity against a double-double evaluation.

/// A double-double number hi + lo (|lo| <= ulp(hi)/2), ~32 significant digits.
#[derive(Clone, Copy, Debug)]
struct Dd(f64, f64);

fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    Dd(s, (a - (s - bb)) + (b - bb))
}

impl Dd {
    fn from(x: f64) -> Dd {
        Dd(x, 0.0)
    }
    fn add(self, o: Dd) -> Dd {
        let s = two_sum(self.0, o.0);
        let t = two_sum(self.1, o.1);
        let v = two_sum(s.0, s.1 + t.0);
        two_sum(v.0, v.1 + t.1)
    }
    fn neg(self) -> Dd {
        Dd(-self.0, -self.1)
    }
    fn mul(self, o: Dd) -> Dd {
        let p = self.0 * o.0;
        let e = self.0.mul_add(o.0, -p);
        two_sum(p, e + self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: Dd) -> Dd {
        let q1 = self.0 / o.0;
        let r = self.add(o.mul(Dd::from(q1)).neg());
        let q2 = r.0 / o.0;
        let r = r.add(o.mul(Dd::from(q2)).neg());
        let q3 = r.0 / o.0;
        Dd::from(q1).add(Dd::from(q2)).add(Dd::from(q3))
    }
    fn sqrt(self) -> Dd {
        let s = Dd::from(self.0.sqrt());
        // one Newton step doubles the digits: s + (x - s^2) / (2 s)
        s.add(self.add(s.mul(s).neg()).div(s.add(s)))
    }
}

/// -mu r / |r|^3 in double-double.
fn gravity_dd(mu: f64, r: [Dd; 3]) -> [Dd; 3] {
    let r2 = r[0].mul(r[0]).add(r[1].mul(r[1])).add(r[2].mul(r[2]));
    let r3 = r2.mul(r2.sqrt());
    r.map(|x| Dd::from(-mu).mul(x).div(r3))
}

#[test]
fn the_point_gravity_difference_does_not_cancel() {
    let mu = 3.986e14;
    let p: [f64; 3] = [6.9e6, 1.3e6, -2.1e5];
    let dirs: [[f64; 3]; 5] = [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.3, -0.7, 0.648],
        [-0.96, -0.2, 0.1],
        // perpendicular to p: q = |d|^2 / |p|^2, the smallest
        [-1.3e6, 6.9e6, 0.0],
    ];
    let pn = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    let mut worst_naive: f64 = 0.0;
    for e in -9..=-2 {
        let ratio = 10f64.powi(e);
        for u in dirs {
            let un = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
            let d: [f64; 3] = std::array::from_fn(|k| u[k] / un * ratio * pn);
            let pd: [Dd; 3] = std::array::from_fn(|k| Dd::from(p[k]).add(Dd::from(d[k])));
            let (a, b) = (gravity_dd(mu, pd), gravity_dd(mu, p.map(Dd::from)));
            let exact: [f64; 3] = std::array::from_fn(|k| a[k].add(b[k].neg()).0);
            let norm = (exact[0].powi(2) + exact[1].powi(2) + exact[2].powi(2)).sqrt();
            let got = point_gravity_difference(mu, p, d);
            let rel = (0..3)
                .map(|k| (got[k] - exact[k]).powi(2))
                .sum::<f64>()
                .sqrt()
                / norm;
            // each of the ~25 operations rounds once, none cancels: 32 eps covers their
            // sum with the conditioning of d - f p (|f p| <= 1.5 |d| (2 + ratio))
            assert!(
                rel <= 32.0 * f64::EPSILON,
                "|d|/|p| = {ratio:e}: relative error {rel:e}"
            );
            let gd = point_gravity(mu, std::array::from_fn(|k| p[k] + d[k]));
            let gp = point_gravity(mu, p);
            let naive = (0..3)
                .map(|k| ((gd[k] - gp[k]) - exact[k]).powi(2))
                .sum::<f64>()
                .sqrt()
                / norm;
            worst_naive = worst_naive.max(naive);
        }
    }
    // the check can fail: the plain difference loses ~eps |p| / |d| = 1e-7 at 1e-9
    assert!(worst_naive > 1e-9, "{worst_naive:e}");
    // and the model's hook is this form
    let g = PointGravity { mu };
    let fp = ForcePoint {
        t_s: 0.0,
        node: 0,
        r: p,
        v: [0.0; 3],
        chi: [1.0, 0.0, 0.0],
        carrier: Carrier::body(1.0),
    };
    let d = [3.0, -4.0, 12.0];
    assert_eq!(
        g.difference(&(), &fp, d),
        point_gravity_difference(mu, p, d)
    );
}

#[test]
fn the_readme_section_on_adding_a_force_names_what_exists() {
    let root = env!("CARGO_MANIFEST_DIR");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).expect("README");
    let start = readme.find("## Adding a force").expect("the section");
    let section = &readme[start..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |k| k + 3)];
    let mut src = String::new();
    // src/tether and its folders (fast/)
    let mut dirs = vec![std::path::PathBuf::from(format!("{root}/src/tether"))];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).expect("src/tether") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                dirs.push(p);
            } else {
                src += &std::fs::read_to_string(&p).expect("source");
            }
        }
    }
    // every code name in the section (identifiers in backticks, before any `(`) exists
    let mut names = 0;
    for quoted in section.split('`').skip(1).step_by(2) {
        let name = quoted.split(['(', ' ', ':']).next().unwrap_or("");
        let name = name.rsplit('.').next().unwrap_or(name);
        if name.len() < 3 || !name.chars().all(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        if name.chars().all(|c| c.is_lowercase()) && !name.contains('_') {
            continue; // a word such as `chi`, not a code name
        }
        names += 1;
        assert!(
            src.contains(name),
            "README names `{name}`, which src/tether does not"
        );
    }
    assert!(names >= 10, "only {names} names checked");
    for path in [
        "tests/tether_forces.rs",
        "src/tether/force.rs",
        "src/tether/scenario.rs",
    ] {
        assert!(
            std::path::Path::new(&format!("{root}/{path}")).exists(),
            "{path}"
        );
    }
}
