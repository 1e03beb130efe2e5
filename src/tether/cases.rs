//! The validation matrix of section B Table 2 (cases 1-6 and the RMA of Table 3), each
//! returning typed check lines (the beating study of cases 5b/5c is in `beating.rs`).
//!
//! Every bound is derived from the mathematics (closed forms, truncation-error estimates,
//! Richardson estimates of the discretisation error), never from a previous run of this code;
//! the derivation is written beside each check. The report's own claims (read off its
//! figures) are checked too, but as `claims`: they inform, they do not gate `passed`.

use serde::{Deserialize, Serialize};

use super::init::{initial_state, steady_rotation_profile};
use super::kepler::KeplerOrbit;
use super::rigid::{rigid_state, RigidTether};
use super::run::{check, diagnostics, params, run_from_state, Diagnostics, RunSummary, Sample};
use super::scenario::{InitialShape, Stencil, TetherModel, TetherScenario, ValidationCase};
use super::{BeadSpring, Continuum, NoForce, RigidRelative, Staggered, TetherError, TetherSystem};
use crate::check::{CheckLine, Figure, Rule};
use crate::closed_form::longitudinal_period;
use crate::integrate::{integrate, IntegratorConfig, Method};
use crate::monitor::Monitor;
use crate::signal::{max_abs_diff, mean, observed_order, period, period_detrended};

/// Result of one validation case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseReport {
    pub case: ValidationCase,
    pub scenario: String,
    /// Checks that gate `passed`.
    pub checks: Vec<CheckLine>,
    /// The report's own claims, checked but not gating.
    pub claims: Vec<CheckLine>,
    pub figures: Vec<Figure>,
    /// All `checks` passed.
    pub passed: bool,
}

impl CaseReport {
    fn new(case: ValidationCase, s: &TetherScenario) -> Self {
        Self {
            case,
            scenario: s.name.clone(),
            checks: Vec::new(),
            claims: Vec::new(),
            figures: Vec::new(),
            passed: false,
        }
    }
    fn fig(&mut self, name: &str, value: f64, unit: &str) {
        self.figures.push(Figure {
            name: name.into(),
            value,
            unit: unit.into(),
        });
    }
    fn finish(mut self) -> Self {
        self.passed = self.checks.iter().all(|c| c.passed);
        self
    }
}

/// Decimated record kept by the case functions.
#[derive(Clone, Debug)]
pub(super) struct Rec {
    pub(super) t: f64,
    pub(super) d: Diagnostics,
    pos: Vec<[f64; 3]>,
    rel: Vec<[f64; 3]>,
}

pub(super) fn run_collect(
    s: &TetherScenario,
    monitor: &dyn Monitor,
    keep_pos: bool,
) -> Result<(RunSummary, Vec<Rec>), TetherError> {
    let mut recs = Vec::new();
    let mut sink = |x: &Sample| {
        recs.push(Rec {
            t: x.t_s,
            d: x.diagnostics.clone(),
            pos: if keep_pos {
                x.positions_eci_m.clone()
            } else {
                Vec::new()
            },
            rel: if keep_pos {
                x.positions_cm_m.clone()
            } else {
                Vec::new()
            },
        })
    };
    let sum = super::run(s, monitor, &mut sink)?;
    Ok((sum, recs))
}

pub(super) fn variant(s: &TetherScenario, f: impl FnOnce(&mut TetherScenario)) -> TetherScenario {
    let mut v = s.clone();
    f(&mut v);
    v
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

pub(super) fn lengths(r: &[Rec]) -> Vec<f64> {
    r.iter().map(|x| x.d.stretched_length_m).collect()
}
pub(super) fn times(r: &[Rec]) -> Vec<f64> {
    r.iter().map(|x| x.t).collect()
}
/// max over common samples of |tip_a - tip_b| in the CM frame.
fn tip_rel_diff(a: &[Rec], b: &[Rec]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| {
            let tx = *x.rel.last().unwrap_or(&[0.0; 3]);
            let ty = *y.rel.last().unwrap_or(&[0.0; 3]);
            dist(tx, ty)
        })
        .fold(0.0, f64::max)
}

/// End-body inertias (infinite for a Fixed end, [`EndBody::inertia_kg`]).
pub(super) fn end_masses(s: &TetherScenario) -> (f64, f64) {
    (s.end_0.inertia_kg(), s.end_1.inertia_kg())
}

/// Run the validation case named by `s.case` and return its check lines.
pub fn validate_case(s: &TetherScenario, monitor: &dyn Monitor) -> Result<CaseReport, TetherError> {
    check(s)?;
    let case = s.case.ok_or_else(|| TetherError::Unsupported {
        what: format!("scenario `{}` names no validation case", s.name),
        hint: "set `case: Some(Case5b)` etc.".into(),
    })?;
    match case {
        ValidationCase::Case1String => case1(s, monitor),
        ValidationCase::Case2Convergence => case2(s, monitor),
        ValidationCase::Case3RkVsAbm => case3(s, monitor),
        ValidationCase::Case4Stencil => case4(s, monitor),
        ValidationCase::Case5a | ValidationCase::Case5b | ValidationCase::Case5c => {
            case5(s, case, monitor)
        }
        ValidationCase::Case6Orbit => case6(s, monitor),
        ValidationCase::Rma => rma(s, monitor),
        ValidationCase::SteadyRotation => steady(s, monitor),
        ValidationCase::ReelSpinUp => reel_spin_up(s, monitor),
    }
}

// ---------------------------------------------------------------------------------------
// Case 1: string against the wave equation.

fn case1(s: &TetherScenario, monitor: &dyn Monitor) -> Result<CaseReport, TetherError> {
    let InitialShape::StringMode {
        strain,
        amplitude_m,
    } = s.initial.shape
    else {
        return Err(TetherError::Unsupported {
            what: "Case1String needs initial shape StringMode".into(),
            hint: "see scenarios/case1_string.ron".into(),
        });
    };
    let t = &s.tether;
    let l = t.length_m;
    let ea = t.youngs_modulus_pa * t.area_m2;
    let eta0 = 1.0 + strain;
    let t0 = ea * strain;
    let ct = (t0 / (t.mass_per_length_kg_m * eta0)).sqrt();
    let w = std::f64::consts::PI / l * ct;
    let err = |v: &TetherScenario| -> Result<f64, TetherError> {
        let (_, recs) = run_collect(v, monitor, true)?;
        let n = v.model.nodes;
        let ds = l / (n - 1) as f64;
        let mut e: f64 = 0.0;
        for r in &recs {
            for (i, p) in r.pos.iter().enumerate() {
                let sx = i as f64 * ds;
                let exact = amplitude_m * (std::f64::consts::PI * sx / l).sin() * (w * r.t).cos();
                e = e.max((p[1] - exact).abs());
            }
        }
        Ok(e)
    };
    let mk = |n: usize, dt: f64, st: Stencil| {
        variant(s, |v| {
            v.model.nodes = n;
            v.integrator = IntegratorConfig::new(Method::Rk4, dt);
            v.model.stencil = st;
        })
    };
    let e1 = err(&mk(20, 0.1, Stencil::Three))?;
    let e2 = err(&mk(20, 0.05, Stencil::Three))?;
    let e3 = err(&mk(100, 0.05, Stencil::Three))?;
    let f0 = err(&mk(20, 0.05, Stencil::Five))?;
    let f1 = err(&mk(39, 0.025, Stencil::Five))?;
    let f2 = err(&mk(77, 0.025, Stencil::Five))?;
    let mut rep = CaseReport::new(ValidationCase::Case1String, s);
    rep.fig("transverse wave speed", ct, "m/s");
    rep.fig("first-mode period", 2.0 * std::f64::consts::PI / w, "s");
    rep.fig("max error n=20 dt=0.1 (3-pt)", e1, "m");
    rep.fig("max error n=20 dt=0.05 (3-pt)", e2, "m");
    rep.fig("max error n=100 dt=0.05 (3-pt)", e3, "m");
    rep.fig("max error n=20 dt=0.05 (5-pt)", f0, "m");
    rep.fig("max error n=39 dt=0.025 (5-pt)", f1, "m");
    rep.fig("max error n=77 dt=0.025 (5-pt)", f2, "m");
    // Interior 3-point D applied twice (chi_dot = D v, v_dot ~ D chi) gives the modified
    // frequency w_h = c sin(k h)/h, a relative phase error (kh)^2/6, so after time T the
    // mid-span error is A w T (kh)^2/6 (kh = pi/(n-1)).
    let tend = s.duration_s;
    let pred = |n: usize| {
        let kh = std::f64::consts::PI / (n - 1) as f64;
        amplitude_m * w * tend * (1.0 - kh.sin() / kh)
    };
    rep.fig("predicted phase error n=20 (3-pt)", pred(20), "m");
    rep.fig("predicted phase error n=100 (3-pt)", pred(100), "m");
    rep.checks.push(CheckLine::new(
        "n=20 error / interior phase-error estimate",
        e1 / pred(20),
        Rule::Near { target: 1.0 },
        0.5,
        "",
        "A w T (1 - sin(kh)/kh); boundary closure and the 2nd-order SBP end rows may add up to half of it",
    ));
    rep.checks.push(CheckLine::new(
        "halving dt at n=20 changes the error by",
        (e1 - e2).abs() / e1,
        Rule::AtMost,
        0.02,
        "",
        "RK4 phase error (w dt)^4 w T/120 ~ 1e-8 A is negligible against the spatial 3e-2 A",
    ));
    let p3 = (e2 / e3).ln() / (99.0f64 / 19.0).ln();
    rep.checks.push(CheckLine::new(
        "observed order, 3-point (n = 20 -> 100)",
        p3,
        Rule::Near { target: 2.0 },
        0.25,
        "",
        "3-point SBP(2,1): global order 2",
    ));
    let p5 = (f1 / f2).ln() / 2.0f64.ln();
    rep.fig(
        "observed order 5-point n = 20 -> 39",
        (f0 / f1).ln() / (38.0f64 / 19.0).ln(),
        "",
    );
    rep.checks.push(CheckLine::new(
        "observed order, 5-point (n = 39 -> 77)",
        p5,
        Rule::Near { target: 3.0 },
        0.3,
        "",
        "5-point SBP(4,2): interior order 4, boundary order 2, global order 3 (Svard-Nordstrom min(2p, p+1), p = 2)",
    ));
    rep.claims.push(CheckLine::new(
        "report: n=100 'remarkable improvement' over n=20 (error ratio)",
        e1 / e3,
        Rule::AtLeast,
        10.0,
        "",
        "section 2.2.1 (qualitative)",
    ));
    Ok(rep.finish())
}

// ---------------------------------------------------------------------------------------
// Case 2: spatial and temporal convergence on the RMA.

fn case2(s: &TetherScenario, monitor: &dyn Monitor) -> Result<CaseReport, TetherError> {
    let mut rep = CaseReport::new(ValidationCase::Case2Convergence, s);
    let ns = [50usize, 100, 150];
    let mut runs = Vec::new();
    for &n in &ns {
        let v = variant(s, |v| v.model.nodes = n);
        runs.push(run_collect(&v, monitor, false)?.1);
    }
    let l: Vec<Vec<f64>> = runs.iter().map(|r| lengths(r)).collect();
    let d50 = max_abs_diff(&l[0], &l[2]);
    let d100 = max_abs_diff(&l[1], &l[2]);
    rep.fig("max |L50 - L150| over the orbit", d50, "m");
    rep.fig("max |L100 - L150| over the orbit", d100, "m");
    let fin: Vec<f64> = l.iter().map(|x| *x.last().unwrap_or(&f64::NAN)).collect();
    rep.fig("L(end) n=50", fin[0], "m");
    rep.fig("L(end) n=100", fin[1], "m");
    rep.fig("L(end) n=150", fin[2], "m");
    let h = ns.map(|n| s.tether.length_m / (n - 1) as f64);
    let mean_l: Vec<f64> = l.iter().map(|x| mean(x)).collect();
    let p = observed_order(h, [mean_l[0], mean_l[1], mean_l[2]]);
    rep.fig("orbit-mean length n=50", mean_l[0], "m");
    rep.fig("orbit-mean length n=100", mean_l[1], "m");
    rep.fig("orbit-mean length n=150", mean_l[2], "m");
    rep.checks.push(CheckLine::new(
        "observed spatial order (orbit-mean stretched length, n = 50/100/150)",
        p,
        Rule::Near { target: 2.0 },
        0.5,
        "",
        "3-point SBP scheme, global order 2",
    ));
    rep.checks.push(CheckLine::new(
        "refinement shrinks the difference: |L100-L150| / |L50-L150|",
        d100 / d50,
        Rule::AtMost,
        0.75,
        "",
        "order >= 1 convergence: (h100^p - h150^p)/(h50^p - h150^p) = 0.38 for p = 2, 0.58 for p = 1",
    ));
    rep.claims.push(CheckLine::new(
        "report: 100-node length within 0.15 m of the 150-node one",
        d100,
        Rule::AtMost,
        0.15,
        "m",
        "section 2.2.2, Fig. 2.2.2-2",
    ));
    // Temporal convergence, n = 100, first 2000 s.
    // dt = 0.2 / 0.1 / 0.05 s (0.2 s is inside the RK4 bound 0.23 s at n = 100); the tip is
    // compared in the CM frame: ECI coordinates of ~1e7 m carry a round-off floor of ~1e-7 m
    // per step that swamps RK4's error below dt = 0.05 s.
    let dts = [0.2, 0.1, 0.05];
    let mut tips = Vec::new();
    for &dt in &dts {
        let v = variant(s, |v| {
            v.integrator = IntegratorConfig::new(Method::Rk4, dt);
            v.duration_s = 2000.0;
            v.sample_interval_s = 100.0;
        });
        let (sum, _) = run_collect(&v, monitor, false)?;
        let f = &sum.final_;
        tips.push([
            f.tip_position_m[0] - f.cm_position_m[0],
            f.tip_position_m[1] - f.cm_position_m[1],
            f.tip_position_m[2] - f.cm_position_m[2],
        ]);
    }
    let a = dist(tips[0], tips[1]);
    let b = dist(tips[1], tips[2]);
    rep.fig("tip (CM frame) |dt=0.2 - dt=0.1| at 2000 s", a, "m");
    rep.fig("tip (CM frame) |dt=0.1 - dt=0.05| at 2000 s", b, "m");
    rep.checks.push(CheckLine::new(
        "observed temporal order (tip in CM frame, dt = 0.2/0.1/0.05 s)",
        (a / b).log2(),
        Rule::Near { target: 4.0 },
        0.5,
        "",
        "RK4: global order 4",
    ));
    Ok(rep.finish())
}

// ---------------------------------------------------------------------------------------
// Case 3: RK4 vs ABM4.

fn case3(s: &TetherScenario, monitor: &dyn Monitor) -> Result<CaseReport, TetherError> {
    let mut rep = CaseReport::new(ValidationCase::Case3RkVsAbm, s);
    let dt = s.integrator.dt_s;
    let go = |m: Method, dt: f64| {
        let v = variant(s, |v| v.integrator = IntegratorConfig::new(m, dt));
        run_collect(&v, monitor, true).map(|x| x.1)
    };
    let rk = go(Method::Rk4, dt)?;
    let rk2 = go(Method::Rk4, 0.5 * dt)?;
    let ab = go(Method::Abm4, dt)?;
    let ab2 = go(Method::Abm4, 0.5 * dt)?;
    let mid = |r: &[Rec]| r.iter().map(|x| x.d.transverse_mid_m).collect::<Vec<_>>();
    let d = max_abs_diff(&mid(&rk), &mid(&ab));
    // Richardson: error of a 4th-order method at dt ~ |y(dt) - y(dt/2)| * 16/15.
    let erk = max_abs_diff(&mid(&rk), &mid(&rk2)) * 16.0 / 15.0;
    let eab = max_abs_diff(&mid(&ab), &mid(&ab2)) * 16.0 / 15.0;
    rep.fig("max |mid RK4 - mid ABM4|", d, "m");
    rep.fig("RK4 error estimate (Richardson)", erk, "m");
    rep.fig("ABM4 error estimate (Richardson)", eab, "m");
    rep.fig(
        "max |length RK4 - ABM4|",
        max_abs_diff(&lengths(&rk), &lengths(&ab)),
        "m",
    );
    rep.fig(
        "max |tip(CM frame) RK4 - ABM4|",
        tip_rel_diff(&rk, &ab),
        "m",
    );
    rep.checks.push(CheckLine::new(
        "RK4-ABM4 mid-node difference / (e_RK4 + e_ABM4)",
        d / (erk + eab).max(f64::MIN_POSITIVE),
        Rule::AtMost,
        1.5,
        "",
        "triangle inequality on two 4th-order solutions, errors from Richardson (x1.5 for pre-asymptotic)",
    ));
    // (No RK4 order check here: at n = 20, dt = 0.1 s the RK4 error of the mid node,
    // ~1e-5 m, is already at the round-off floor of ECI coordinates; case 2 measures the
    // temporal order in the CM frame.)
    Ok(rep.finish())
}

// ---------------------------------------------------------------------------------------
// Case 4: 3-point vs 5-point.

fn case4(s: &TetherScenario, monitor: &dyn Monitor) -> Result<CaseReport, TetherError> {
    let mut rep = CaseReport::new(ValidationCase::Case4Stencil, s);
    let n = s.model.nodes;
    let go = |st: Stencil, n: usize| {
        let v = variant(s, |v| {
            v.model.stencil = st;
            v.model.nodes = n;
        });
        run_collect(&v, monitor, true).map(|x| x.1)
    };
    let a = go(Stencil::Three, n)?;
    let b = go(Stencil::Five, n)?;
    let a2 = go(Stencil::Three, 2 * n - 1)?;
    let b2 = go(Stencil::Five, 2 * n - 1)?;
    let la = lengths(&a);
    let lb = lengths(&b);
    let d = max_abs_diff(&la, &lb);
    // Richardson with halving h: e ~ |f(h) - f(h/2)| / (1 - 2^-p), p = 2 (3-pt), 3 (5-pt)
    let e3 = max_abs_diff(&la, &lengths(&a2)) / 0.75;
    let e5 = max_abs_diff(&lb, &lengths(&b2)) / 0.875;
    rep.fig("max |length 3pt - 5pt|", d, "m");
    rep.fig("3-pt length error estimate", e3, "m");
    rep.fig("5-pt length error estimate", e5, "m");
    rep.fig(
        "max |mid 3pt - 5pt| (same nodes)",
        max_abs_diff(
            &a.iter().map(|x| x.d.transverse_mid_m).collect::<Vec<_>>(),
            &b.iter().map(|x| x.d.transverse_mid_m).collect::<Vec<_>>(),
        ),
        "m",
    );
    rep.fig("max |tip(CM frame) 3pt - 5pt|", tip_rel_diff(&a, &b), "m");
    rep.checks.push(CheckLine::new(
        "3pt-5pt length difference / (e3 + e5)",
        d / (e3 + e5).max(f64::MIN_POSITIVE),
        Rule::AtMost,
        1.5,
        "",
        "triangle inequality, Richardson error estimates (x1.5 for pre-asymptotic)",
    ));
    rep.checks.push(CheckLine::new(
        "5-pt error estimate / 3-pt error estimate",
        e5 / e3.max(f64::MIN_POSITIVE),
        Rule::AtMost,
        1.0,
        "",
        "higher order at equal n must be more accurate once resolved",
    ));
    Ok(rep.finish())
}

// ---------------------------------------------------------------------------------------
// Cases 5a-c: rotating tethers in free space.

fn drift_checks(rep: &mut CaseReport, sum: &RunSummary, s: &TetherScenario) {
    // RK4 is not symplectic: its energy error after N steps is bounded by N times the local
    // amplitude defect of the fastest *energetic* mode, 1 - |R(i y)| = y^6/144 + O(y^8).
    // We take that mode as the longitudinal fundamental (most of the oscillation energy)
    // and allow the drift of the full run with a factor 10 for the higher modes.
    let t = &s.tether;
    let (m0, m1) = end_masses(s);
    let ea = t.youngs_modulus_pa * t.area_m2;
    let tp = longitudinal_period(t.mass_per_length_kg_m, ea, t.length_m, m0, m1);
    let y = 2.0 * std::f64::consts::PI / tp * s.integrator.dt_s;
    let steps = s.duration_s / s.integrator.dt_s;
    let bound = (10.0 * steps * y.powi(6) / 144.0).max(1e-9);
    rep.checks.push(CheckLine::new(
        "energy drift (relative to oscillation + rotation energy)",
        sum.energy_drift_rel,
        Rule::AtMost,
        bound,
        "",
        "RK4 amplitude defect y^6/144 per step of the longitudinal fundamental, x10, floor 1e-9",
    ));
    rep.checks.push(CheckLine::new(
        "angular momentum drift (relative)",
        sum.angular_momentum_drift_rel,
        Rule::AtMost,
        bound.max(1e-9),
        "",
        "same bound as the energy (quadratic invariant, RK4)",
    ));
}

fn case5(
    s: &TetherScenario,
    case: ValidationCase,
    monitor: &dyn Monitor,
) -> Result<CaseReport, TetherError> {
    let mut rep = CaseReport::new(case, s);
    let (sum, recs) = run_collect(s, monitor, false)?;
    let t = &s.tether;
    let (m0, m1) = end_masses(s);
    let ea = t.youngs_modulus_pa * t.area_m2;
    let rho_a = t.mass_per_length_kg_m;
    let tp = longitudinal_period(rho_a, ea, t.length_m, m0, m1);
    // Period and swing are measured over the first 10 closed-form periods: in case 5b the
    // longitudinal swing later pumps the transverse modes (see `beating_study`) and the
    // length signal stops being a single mode.
    let early: Vec<&Rec> = recs.iter().filter(|r| r.t <= 10.0 * tp).collect();
    let tt: Vec<f64> = early.iter().map(|r| r.t).collect();
    let ll: Vec<f64> = early.iter().map(|r| r.d.stretched_length_m).collect();
    let measured = period(&tt, &ll).unwrap_or(f64::NAN);
    rep.fig("longitudinal period, closed form", tp, "s");
    rep.fig(
        "two-mass spring period (massless tether)",
        if m0 > 0.0 && m1 > 0.0 {
            2.0 * std::f64::consts::PI * (t.length_m / ea * m0 * m1 / (m0 + m1)).sqrt()
        } else {
            f64::NAN
        },
        "s",
    );
    rep.fig(
        "longitudinal period, measured (first 10 periods)",
        measured,
        "s",
    );
    rep.checks.push(CheckLine::new(
        "longitudinal period / closed form",
        measured / tp,
        Rule::Near { target: 1.0 },
        0.01,
        "",
        "distributed-mass bar with end masses; rotation shifts it by O(w^2/W^2) < 1e-3, the 23-node grid by (pi/22)^2/6 < 4e-3",
    ));
    let pp = ll.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - ll.iter().cloned().fold(f64::INFINITY, f64::min);
    let all_l = lengths(&recs);
    rep.fig(
        "length peak-to-peak over the whole run",
        all_l.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - all_l.iter().cloned().fold(f64::INFINITY, f64::min),
        "m",
    );
    let strain0 = match s.initial.shape {
        InitialShape::UniformStrain { strain } => strain,
        _ => 0.0,
    };
    let l0 = (1.0 + strain0) * t.length_m;
    let pp_pred = if m0 > 0.0 && m1 > 0.0 {
        let p =
            steady_rotation_profile(t.length_m, rho_a, ea, m0, m1, s.initial.rotation_rate_rad_s)?;
        2.0 * (p.x(t.length_m) - p.x(0.0) - l0).abs()
    } else {
        // free-free bar released from uniform strain: the length swings between (1+eps) L
        // and (1-eps) L (triangle wave about the unstrained length)
        2.0 * strain0 * t.length_m
    };
    rep.fig("length peak-to-peak, measured (first 10 periods)", pp, "m");
    rep.fig("length peak-to-peak, closed form", pp_pred, "m");
    rep.checks.push(CheckLine::new(
        "length peak-to-peak / closed form",
        pp / pp_pred,
        Rule::Near { target: 1.0 },
        0.1,
        "",
        "2 |L_steady - L_0| (section 5.0 steady state vs the uniform start); free-free: 2 eps L",
    ));
    drift_checks(&mut rep, &sum, s);
    let qmax = recs
        .iter()
        .map(|r| r.d.transverse_quarter_m.abs())
        .fold(0.0, f64::max);
    let mmax = recs
        .iter()
        .map(|r| r.d.transverse_mid_m.abs())
        .fold(0.0, f64::max);
    rep.fig("max |transverse| quarter node", qmax, "m");
    rep.fig("max |transverse| mid node", mmax, "m");
    match case {
        ValidationCase::Case5a => rep.claims.push(CheckLine::new(
            "report: primary longitudinal period ~13 s",
            measured,
            Rule::Near { target: 13.0 },
            1.0,
            "s",
            "section 2.4; irreconcilable with the EA that 5b's figures imply (see case5a.ron)",
        )),
        ValidationCase::Case5b => {
            rep.claims.push(CheckLine::new(
                "report: longitudinal period ~15 s",
                measured,
                Rule::Near { target: 15.0 },
                1.0,
                "s",
                "section 2.4",
            ));
            rep.claims.push(CheckLine::new(
                "report: 8 m peak to peak",
                pp,
                Rule::Near { target: 8.0 },
                1.0,
                "m",
                "section 2.4",
            ));
        }
        _ => {}
    }
    Ok(rep.finish())
}

// ---------------------------------------------------------------------------------------
// Case 6: in orbit.

fn case6(s: &TetherScenario, monitor: &dyn Monitor) -> Result<CaseReport, TetherError> {
    let mut rep = CaseReport::new(ValidationCase::Case6Orbit, s);
    let (sum, recs) = run_collect(s, monitor, false)?;
    let (Some(mu), Some(o)) = (s.environment.central_mu(), &s.initial.orbit) else {
        return Err(TetherError::Unsupported {
            what: "Case6Orbit needs PointEarth and an orbit".into(),
            hint: "see scenarios/case6.ron".into(),
        });
    };
    let k = KeplerOrbit::from_perigee_apogee(o.perigee_radius_m, o.apogee_radius_m, mu)?;
    let mut dmax: f64 = 0.0;
    let mut rmin = f64::INFINITY;
    let mut rmax = f64::NEG_INFINITY;
    for r in &recs {
        let (rk, _) = k.state_at(r.t);
        let c = r.d.cm_position_m;
        dmax = dmax.max(dist(c, rk));
        let dr = dist(c, [0.0; 3]) - dist(rk, [0.0; 3]);
        rmin = rmin.min(dr);
        rmax = rmax.max(dr);
    }
    rep.fig("Kepler period", k.period_s, "s");
    rep.fig("eccentricity", k.eccentricity, "");
    rep.fig("max |r_cm - r_kepler|", dmax, "m");
    rep.fig("max radial excursion above Kepler", rmax, "m");
    rep.fig("max radial excursion below Kepler", rmin, "m");
    // Gravity-gradient (quadrupole) force on an extended body: |delta a| <= 3 mu rho_g^2 / r^4
    // with rho_g^2 = I_cm / M; at perigee it is largest. Double integration over the orbit
    // bounds the CM excursion by |delta a|_max P^2 / 2.
    let lay = initial_state(s, &node_masses_of(s))?;
    let masses = node_masses_of(s);
    let mt: f64 = masses.iter().sum();
    let i_cm: f64 = lay
        .r
        .iter()
        .zip(&masses)
        .map(|(r, m)| m * dist(*r, lay.cm).powi(2))
        .sum();
    let rp = o.perigee_radius_m;
    let da = 3.0 * mu * (i_cm / mt) / rp.powi(4);
    let bound = 0.5 * da * k.period_s * k.period_s;
    rep.checks.push(CheckLine::new(
        "CM departure from the Kepler orbit (gravity gradient)",
        dmax,
        Rule::AtMost,
        bound,
        "m",
        "quadrupole acceleration 3 mu (I/M)/r_p^4 integrated twice over one period",
    ));
    // Scale of the radial excursion: averaged over a fast in-plane spin, the quadrupole term
    // adds a radial acceleration of about (9/4) mu (J/M) / r^4 (MacCullagh, J = I_cm); the
    // orbit answers with a radial offset da / n^2 = (9/4) (J/M) / r at perigee.
    let scale = 2.25 * (i_cm / mt) / rp;
    rep.fig("radial excursion scale (9/4)(J/M)/r_p", scale, "m");
    let excursion = rmax.max(-rmin);
    rep.checks.push(CheckLine::new(
        "largest radial excursion / (9/4)(J/M)/r_p",
        excursion / scale,
        Rule::Near { target: 1.0 },
        2.0,
        "",
        "quadrupole (gravity-gradient) order of magnitude: within a factor 3",
    ));
    rep.claims.push(CheckLine::new(
        "report: CM migrates above AND below the Kepler orbit (smaller of the two excursions)",
        rmax.min(-rmin),
        Rule::AtLeast,
        1e-3,
        "m",
        "section 2.4 (qualitative)",
    ));
    let t = &s.tether;
    let (m0, m1) = end_masses(s);
    let tp = longitudinal_period(
        t.mass_per_length_kg_m,
        t.youngs_modulus_pa * t.area_m2,
        t.length_m,
        m0,
        m1,
    );
    let measured = period_detrended(&times(&recs), &lengths(&recs), tp).unwrap_or(f64::NAN);
    rep.fig("longitudinal period, measured (detrended)", measured, "s");
    rep.fig("longitudinal period, free-space closed form", tp, "s");
    rep.checks.push(CheckLine::new(
        "longitudinal period / free-space closed form",
        measured / tp,
        Rule::Near { target: 1.0 },
        0.02,
        "",
        "gravity gradient shifts it by O(3 mu/r^3 / W^2) < 1e-5; 0.5 s sampling with linear interpolation of the crossings < 1 %",
    ));
    drift_checks(&mut rep, &sum, s);
    Ok(rep.finish())
}

pub(crate) fn node_masses_of(s: &TetherScenario) -> Vec<f64> {
    let p = params(s);
    match s.model.formulation {
        TetherModel::Continuum | TetherModel::ContinuumRigidRelative => {
            Continuum::new(&p, s.model.stencil, NoForce)
                .node_masses()
                .to_vec()
        }
        TetherModel::BeadSpring => BeadSpring::new(&p, NoForce).node_masses().to_vec(),
        TetherModel::ContinuumStaggered => Staggered::new(&p, NoForce).node_masses().to_vec(),
    }
}

// ---------------------------------------------------------------------------------------
// RMA: one orbit, energy, tip against the rigid tether.

fn rma(s: &TetherScenario, monitor: &dyn Monitor) -> Result<CaseReport, TetherError> {
    let mut rep = CaseReport::new(ValidationCase::Rma, s);
    if s.environment.central_mu().is_none() {
        return Err(TetherError::Unsupported {
            what: "Rma needs PointEarth".into(),
            hint: "see scenarios/rma.ron".into(),
        });
    }
    let p = params(s);
    let g = s.environment.force();
    let mut model = Continuum::new(&p, s.model.stencil, g);
    let lay = initial_state(s, model.node_masses())?;
    let mut y = model.state_from(&lay);
    let mut last: Option<Sample> = None;
    let mut sink = |x: &Sample| last = Some(x.clone());
    let sum = run_from_state(s, &mut model, &mut y, monitor, &mut sink, &lay)?;
    let fin = diagnostics(&model, &y);
    // Rigid reference with the same node masses at the same (stretched) stations.
    let xi: Vec<f64> = lay.r.iter().map(|r| -(r[0] - lay.cm[0])).collect();
    let mut rig = RigidTether::new(
        model.node_masses().to_vec(),
        xi,
        model.carriers().to_vec(),
        g,
    );
    let w = s.initial.rotation_rate_rad_s;
    let mut yr = rigid_state(lay.cm, lay.v_cm, std::f64::consts::PI, w).to_vec();
    integrate(
        &mut rig,
        &IntegratorConfig::new(Method::Rk4, 0.1),
        0.0,
        &mut yr,
        s.duration_s,
        &mut |_, _| std::ops::ControlFlow::Continue(()),
    )?;
    let n = model.nodes();
    let (rt, vt) = rig.point(&yr, n - 1);
    let dtip = dist(rt, fin.tip_position_m);
    let dvel = dist(vt, fin.tip_velocity_m_s);
    let r_tip = dist(fin.tip_position_m, [0.0; 3]);
    let r_tip_rigid = dist(rt, [0.0; 3]);
    rep.fig(
        "tip distance below CM at t=0",
        dist(lay.r[n - 1], lay.cm),
        "m",
    );
    rep.fig(
        "rigid-tether tip speed relative to CM",
        w * dist(lay.r[n - 1], lay.cm),
        "m/s",
    );
    rep.fig("tip |elastic - rigid| at t_end", dtip, "m");
    rep.fig("tip velocity |elastic - rigid| at t_end", dvel, "m/s");
    rep.fig("tip radius elastic at t_end", r_tip, "m");
    rep.fig("tip radius rigid at t_end", r_tip_rigid, "m");
    rep.fig("stretched length min", sum.min_length_m, "m");
    rep.fig("stretched length max", sum.max_length_m, "m");
    rep.fig("energy drift", sum.energy_drift_rel, "");
    rep.checks.push(CheckLine::new(
        "energy drift (relative to spin kinetic + elastic)",
        sum.energy_drift_rel,
        Rule::AtMost,
        1e-6,
        "",
        "RK4 defect y^6/144 per step for the orbital/spin motion (y < 2e-3): < 1e-12 per step",
    ));
    // The elastic tether breathes with the gravity-gradient load: its length (and moment of
    // inertia) changes by dL, which changes the spin rate by -2 dL/L (H conserved) and the
    // tip radius by dL. Over one orbit the tip can then lead/lag the rigid tip by at most
    // d (2 dL/L) w T + dL.
    let dl = sum.max_length_m - sum.min_length_m;
    let d = dist(lay.r[n - 1], lay.cm);
    let bound = d * 2.0 * dl / s.tether.length_m * w * s.duration_s + dl;
    rep.checks.push(CheckLine::new(
        "tip position elastic vs rigid tether at the end of the orbit",
        dtip,
        Rule::AtMost,
        bound,
        "m",
        "spin-phase slip from the breathing length: d (2 dL/L) w T + dL",
    ));
    rep.fig("bound inputs: breathing dL", dl, "m");
    // Section 1.4 cross-check: the same discretisation carried relative to the equivalent
    // rigid tether (deflections of metres instead of positions of 1e7 m).
    let inner = Continuum::new(&p, s.model.stencil, g);
    let mut rel = RigidRelative::new(inner, &lay);
    let mut yrel = rel.state_from(&lay);
    let sum_rel = run_from_state(s, &mut rel, &mut yrel, monitor, &mut |_| {}, &lay)?;
    let fin_rel = diagnostics(&rel, &yrel);
    let d_rel = dist(fin_rel.tip_position_m, fin.tip_position_m);
    let dl_rel = (fin_rel.stretched_length_m - fin.stretched_length_m).abs();
    rep.fig("tip |inertial - rigid-relative| at t_end", d_rel, "m");
    rep.fig("length |inertial - rigid-relative| at t_end", dl_rel, "m");
    rep.fig("rigid-relative energy drift", sum_rel.energy_drift_rel, "");
    // Both integrate the same ODE with the same RK4 steps; they differ only by round-off.
    // The inertial state rounds each node position at eps |r| (~1.5e-9 m) at each of the 4
    // stage updates of every step; summed without cancellation over N steps that is
    // 4 N eps |r|, and the tip integrates the spin phase error once more over the orbit
    // (factor w T / 2, the mean lever of a linearly growing error).
    let steps = s.duration_s / s.integrator.dt_s;
    let rp = dist(lay.cm, [0.0; 3]);
    let bound = 4.0 * steps * f64::EPSILON * rp * (1.0 + 0.5 * w * s.duration_s);
    rep.checks.push(CheckLine::new(
        "tip, inertial vs rigid-body-relative formulation (section 1.4)",
        d_rel,
        Rule::AtMost,
        bound,
        "m",
        "round-off only: 4 N eps |r| (1 + w T/2)",
    ));
    let _ = last;
    Ok(rep.finish())
}

// ---------------------------------------------------------------------------------------
// Steady rotation.

fn steady(s: &TetherScenario, monitor: &dyn Monitor) -> Result<CaseReport, TetherError> {
    let mut rep = CaseReport::new(ValidationCase::SteadyRotation, s);
    let (_sum, recs) = run_collect(s, monitor, false)?;
    let ll = lengths(&recs);
    let pp = ll.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - ll.iter().cloned().fold(f64::INFINITY, f64::min);
    let t = &s.tether;
    let (m0, m1) = end_masses(s);
    let ea = t.youngs_modulus_pa * t.area_m2;
    let p = steady_rotation_profile(
        t.length_m,
        t.mass_per_length_kg_m,
        ea,
        m0,
        m1,
        s.initial.rotation_rate_rad_s,
    )?;
    let eps_max = (0..=100)
        .map(|k| p.stretch(t.length_m * k as f64 / 100.0) - 1.0)
        .fold(0.0, f64::max);
    // Reference: the same tether started with uniform (zero-rotation-load) strain would swing
    // by 2 |L_steady - L| ~ 2 eps L. The steady state must be a fixed point of the continuum
    // equations; the discrete one departs from it by the truncation error of D on the smooth
    // profile, O((beta ds)^2) in the interior and O(ds * eps') at the 1st-order boundary rows.
    // The SBP end rows (m + w ds rho A) a_0 = w ds (DP)_0 + P_0 reproduce BC 1b to
    // O(ds^2): on the closed-form state they leave a residual force rho A w^2 ds^2 / 4 at
    // each end (P'' = -rho A w^2 x' ~ -rho A w^2). As a strain disturbance dP/EA over the
    // length, from both ends and peak-to-peak, the swing is at most 4 L dP/EA = L (beta ds)^2.
    let ds = t.length_m / (s.model.nodes - 1) as f64;
    let bound = t.length_m * (p.beta_per_m * ds).powi(2);
    rep.fig("length peak-to-peak", pp, "m");
    rep.fig("max steady strain", eps_max, "");
    rep.fig(
        "uniform-start swing for comparison 2 eps L",
        2.0 * eps_max * t.length_m,
        "m",
    );
    rep.checks.push(CheckLine::new(
        "length oscillation peak-to-peak from the steady state",
        pp,
        Rule::AtMost,
        bound,
        "m",
        "L (beta ds)^2: O(ds^2) residual of the SBP end rows on the closed-form state",
    ));
    Ok(rep.finish())
}

// ---------------------------------------------------------------------------------------
// Reeling: spin-up of a rotating tether being reeled in (section 1.2.6).

/// Moment of inertia about the CM of a straight rod of length l (mass per length rho_a)
/// with point masses m0, m1 at its ends.
fn rod_inertia(l: f64, rho_a: f64, m0: f64, m1: f64) -> f64 {
    let mt = m0 + m1 + rho_a * l;
    let xc = (m1 * l + 0.5 * rho_a * l * l) / mt;
    m0 * xc * xc + m1 * (l - xc).powi(2) + rho_a * ((l - xc).powi(3) + xc.powi(3)) / 3.0
}

/// Least-squares slope of the unwrapped angle over the samples with t >= t_from.
fn spin_rate(recs: &[Rec], t_from: f64) -> f64 {
    let mut pts = Vec::new();
    let mut prev: Option<f64> = None;
    let mut acc = 0.0;
    for r in recs {
        let a = r.d.chord_angle_rad;
        if let Some(p) = prev {
            let mut d = a - p;
            while d > std::f64::consts::PI {
                d -= 2.0 * std::f64::consts::PI;
            }
            while d < -std::f64::consts::PI {
                d += 2.0 * std::f64::consts::PI;
            }
            acc += d;
        }
        prev = Some(a);
        if r.t >= t_from {
            pts.push((r.t, acc));
        }
    }
    let n = pts.len() as f64;
    let mt = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let ma = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mt) * (p.1 - ma)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mt).powi(2)).sum();
    sxy / sxx
}

fn reel_spin_up(s: &TetherScenario, monitor: &dyn Monitor) -> Result<CaseReport, TetherError> {
    let mut rep = CaseReport::new(ValidationCase::ReelSpinUp, s);
    let r = s.reeling.clone().ok_or_else(|| TetherError::Unsupported {
        what: "ReelSpinUp needs `reeling`".into(),
        hint: "see scenarios/reel_in_spin_up.ron".into(),
    })?;
    let (sum, recs) = run_collect(s, monitor, false)?;
    let t = &s.tether;
    let (m0, m1) = end_masses(s);
    let tend = s.duration_s;
    let rho_a = t.mass_per_length_kg_m;
    let l_end = t.length_m + (r.rate_0_m_s + r.rate_1_m_s) * tend;
    let m0e = m0 - rho_a * r.rate_0_m_s * tend;
    let m1e = m1 - rho_a * r.rate_1_m_s * tend;
    let tp = longitudinal_period(rho_a, t.youngs_modulus_pa * t.area_m2, l_end, m0e, m1e);
    // the spin rate is fitted over the last 10 longitudinal periods (to average the
    // oscillation out); the prediction is taken at the middle of that window, where the
    // fitted slope of a slowly ramping rate applies
    let win = 10.0 * tp;
    let tm = tend - 0.5 * win;
    let l_m = t.length_m + (r.rate_0_m_s + r.rate_1_m_s) * tm;
    let m0m = m0 - rho_a * r.rate_0_m_s * tm;
    let m1m = m1 - rho_a * r.rate_1_m_s * tm;
    // Angular momentum conservation of the (quasi-rigid) rotating system: w_T / w_0 =
    // I(l_0) / I(l_T). The elastic stretch changes I by 2 d(eps) (< 4e-4 here) and the
    // longitudinal/transverse oscillation modulates the chord angle; 0.5 % covers both.
    let pred = rod_inertia(t.length_m, rho_a, m0, m1) / rod_inertia(l_m, rho_a, m0m, m1m);
    let w0 = s.initial.rotation_rate_rad_s;
    let w1 = spin_rate(&recs, tend - win);
    rep.fig(
        "spin H_z start",
        sum.initial.spin_angular_momentum_kg_m2_s[2],
        "kg m^2/s",
    );
    rep.fig(
        "spin H_z end",
        sum.final_.spin_angular_momentum_kg_m2_s[2],
        "kg m^2/s",
    );
    rep.fig(
        "rigid I(l0) w0",
        rod_inertia(t.length_m, rho_a, m0, m1) * w0,
        "kg m^2/s",
    );
    let _ = m1e;
    let _ = m0e;
    rep.fig("spin rate at start", w0, "rad/s");
    rep.fig(
        "spin rate over the last 10 longitudinal periods",
        w1,
        "rad/s",
    );
    rep.fig("predicted ratio I(l0)/I(l(t_mid))", pred, "");
    rep.fig("unstretched length at end", l_end, "m");
    rep.fig(
        "stretched length at end",
        sum.final_.stretched_length_m,
        "m",
    );
    rep.fig("angular momentum drift", sum.angular_momentum_drift_rel, "");
    rep.fig(
        "energy change (reeling does work)",
        sum.energy_drift_rel,
        "",
    );
    rep.checks.push(CheckLine::new(
        "spin-up ratio w/w_0 / (I(l_0)/I(l)) at the end",
        w1 / w0 / pred,
        Rule::Near { target: 1.0 },
        0.005,
        "",
        "angular momentum conservation of the rotating tether (rigid I of rod + end masses)",
    ));
    let mtot0: f64 = m0 + m1 + rho_a * t.length_m;
    let mtot1: f64 = m0e + m1e + rho_a * l_end;
    rep.checks.push(CheckLine::new(
        "mass conservation (bodies + tether)",
        (mtot1 - mtot0).abs() / mtot0,
        Rule::AtMost,
        1e-12,
        "",
        "mass flows between tether and body at rho A rate",
    ));
    rep.checks.push(CheckLine::new(
        "stretched length at the end / l_T - 1",
        sum.final_.stretched_length_m / l_end - 1.0,
        Rule::Near { target: 0.0 },
        sum.final_.max_strain.abs() + 1e-4,
        "",
        "the grid follows l(t) = l_0 + (rate_0 + rate_1) t: only elastic stretch (<= max strain) and a bow (< 1e-4) remain",
    ));
    Ok(rep.finish())
}
