//! The capture-window campaign: the nominal run (start spin phase, zero-error points,
//! tip frame), the samples through the shared campaign runner, and the windows (both
//! ellipses per capture definition and variance scaling).

use serde::{Deserialize, Serialize};

use super::ellipse::{CovarianceEllipse, EllipseFit, ReportEllipse};
use super::error::CaptureError;
use super::flight::{
    fly, portrait, Approach, FlightPlan, Payload, Portrait, SampleParams, SeriesPoint, Snapshot,
};
use super::kinematics::{
    kinematics, shape_in_payload_frame, Kinematics, KinematicsInput, WindowShape,
};
use super::scenario::{AreaMassCoupling, CaptureScenario, PARAMETERS};
use crate::campaign::{self, Campaign, Sample};
use crate::monitor::Monitor;
use crate::rng::Rng;
use crate::tether::{
    rendezvous, KeplerOrbit, Rendezvous, RigidTetherSpec, MU_EARTH_REPORT, MU_EARTH_TABLES,
};

/// The three capture definitions of section C.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Definition {
    /// End of period: the tip at the fixed nominal capture time.
    Eop,
    /// Closest approach to a fixed point (the nominal tip at the capture time).
    Cap,
    /// Closest approach to a payload on a circular Kepler orbit through that point.
    Orb,
}

impl Definition {
    pub const ALL: [Definition; 3] = [Definition::Eop, Definition::Cap, Definition::Orb];
    pub fn label(self) -> &'static str {
        match self {
            Definition::Eop => "EOP",
            Definition::Cap => "CAP",
            Definition::Orb => "ORB",
        }
    }
}

/// A capture error (miss) in the tip frame: x along the sample's own tether chord (ballast to
/// tip) at its capture instant, y = z x x in the orbit plane; the vector from the payload
/// to the tip.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TipError {
    /// Capture instant, s.
    pub t_s: f64,
    pub x_m: f64,
    pub y_m: f64,
    pub distance_m: f64,
    /// Tip velocity relative to the payload, in the same frame, m/s.
    pub vx_m_s: f64,
    pub vy_m_s: f64,
    /// Closest approach at the search window's end (no interior minimum).
    pub at_edge: bool,
}

/// One sample's outcome.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampleOutcome {
    /// Variance scaling, % of the Table 1 variance.
    pub scaling_pct: f64,
    /// Relative deviation of each Table 1 parameter (PARAMETERS order), dimensionless.
    pub deviations: [f64; 7],
    /// EOP, CAP, ORB.
    pub errors: [TipError; 3],
    /// Integrator steps.
    pub steps: u64,
}

/// The nominal run and what it fixes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Nominal {
    /// Capture time = one facility orbit, s.
    pub t_capture_s: f64,
    /// Closest-approach search half-width, s.
    pub half_window_s: f64,
    /// Start spin phase (rotation of the engine's radial layout about +z), rad.
    pub phase_rad: f64,
    /// Angle of the nominal tip from the CM's local down at the capture time after the
    /// phase iterations, rad (0 = lowest point).
    pub phase_residual_rad: f64,
    /// The nominal tether at capture (zero-error point = its tip).
    pub at_capture: Snapshot,
    /// ORB payload orbit: radius, speed (circular), m and m/s.
    pub payload_radius_m: f64,
    pub payload_speed_m_s: f64,
    /// Tip speed relative to the payload at capture, m/s (the rendezvous mismatch).
    pub relative_speed_m_s: f64,
    /// Tip velocity relative to the ORB payload at capture in the tip frame (x along the
    /// tether, y normal), m/s: the direction the payload crosses the window in.
    pub relative_velocity_tip_frame_m_s: [f64; 2],
    /// Nominal errors, m: EOP, CAP, ORB. Zero by construction up to the closest approach's
    /// location: within `search.t_tol_s` of the minimum, so at most the relative speed times
    /// `t_tol_s` (7.6 mm for Table 2 at 1e-6 s; `tests/capture_locator.rs`).
    pub errors_m: [f64; 3],
}

/// One definition's window at one variance scaling.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Window {
    pub definition: Definition,
    pub scaling_pct: f64,
    pub samples: usize,
    /// Samples whose closest approach lies at the search window's end.
    pub at_edge: usize,
    pub report: Option<ReportEllipse>,
    /// 99.73 % covariance ellipse.
    pub covariance: Option<CovarianceEllipse>,
    /// Time the payload spends inside the covariance ellipse on a straight pass through
    /// its centre at the nominal relative velocity, s (section A 1.2's "about six seconds").
    pub crossing_time_s: Option<f64>,
    /// The covariance axes of the first N samples, for growing N (their convergence).
    pub by_n: Vec<AxesAtN>,
    /// How well an ellipse describes the window.
    pub fit: Option<EllipseFit>,
}

/// The covariance ellipse's standard deviations from the first `n` samples, with 95 %
/// intervals (chi-square, n − 1 degrees of freedom).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxesAtN {
    pub n: usize,
    pub sd_major_m: f64,
    pub sd_major_ci95_m: [f64; 2],
    pub sd_minor_m: f64,
    pub sd_minor_ci95_m: [f64; 2],
    pub theta_deg: f64,
}

impl AxesAtN {
    pub fn of(points: &[[f64; 2]]) -> Option<AxesAtN> {
        let e = CovarianceEllipse::of(points, 0.9973)?;
        Some(AxesAtN {
            n: points.len(),
            sd_major_m: e.sd_major_m,
            sd_major_ci95_m: e.a_ci95_m.map(|v| v / e.k),
            sd_minor_m: e.sd_minor_m,
            sd_minor_ci95_m: e.b_ci95_m.map(|v| v / e.k),
            theta_deg: e.theta_deg,
        })
    }
}

/// The sample counts of the N-convergence rows: 10, 20, 50, 100, 200, 500, ... up to and
/// including `total`.
pub fn n_levels(total: usize) -> Vec<usize> {
    let mut v: Vec<usize> = [10usize, 20, 50]
        .into_iter()
        .chain(
            (2..)
                .flat_map(|e| [1usize, 2, 5].map(|m| m * 10usize.pow(e)))
                .take(12),
        )
        .filter(|&n| n < total)
        .collect();
    if total >= 3 {
        v.push(total);
    }
    v
}

/// Table 2's derived entries and the rendezvous they imply.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Table2 {
    /// With the printed mu (3.986e14) and with the tables' 3.9860044e14.
    pub mu_printed: Rendezvous,
    pub mu_tables: Rendezvous,
}

/// The convergence study: the first samples re-run at finer resolutions, each against its
/// own resolution's nominal run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Convergence {
    /// (nodes, dt_s) of each run: the campaign's, dt/2, and (2n - 1, dt/2) (the CFL bound
    /// halves with the cell, so n cannot double at the same dt).
    pub resolutions: Vec<(usize, f64)>,
    /// Per resolution, per sample: EOP, CAP, ORB errors.
    pub errors: Vec<Vec<[TipError; 3]>>,
    /// Per definition: max over the samples of |e(dt/2) - e(dt)|, m (time error).
    pub dt_change_m: [f64; 3],
    /// Per definition: max over the samples of |e(2n-1, dt/2) - e(n, dt/2)|, m (space error).
    pub n_change_m: [f64; 3],
    /// Per definition: the larger of the two: one sample's numerical error, m.
    pub numerical_error_m: [f64; 3],
    /// Per resolution, per definition: the window's covariance axes from these samples
    /// (None below 3 samples).
    pub axes: Vec<[Option<AxesAtN>; 3]>,
    /// Per definition: both axes at every resolution lie inside each other's 95 %
    /// intervals (the window as a distribution is resolved, whatever one sample does).
    pub axes_agree: [bool; 3],
}

/// A phase-portrait case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PortraitCase {
    /// "minimum", "median", "maximum" (ORB error, first scaling).
    pub label: String,
    pub index: usize,
    pub error_m: f64,
    pub portrait: Portrait,
}

/// Everything a campaign produces.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaptureResults {
    pub scenario: String,
    pub table2: Option<Table2>,
    pub nominal: Option<Nominal>,
    pub campaign: Option<Campaign<SampleOutcome>>,
    /// Per scaling (scenario order), per definition (EOP, CAP, ORB).
    pub windows: Vec<Window>,
    /// With `convergence` in the scenario (whole campaigns and merges only).
    pub convergence: Option<Convergence>,
    /// With `phase_portraits` (whole campaigns and merges only).
    pub portraits: Vec<PortraitCase>,
    /// The capture event's kinematics (A 1.2; whole campaigns only).
    pub kinematics: Option<Kinematics>,
    /// The tip-path survey (section C Fig. 4; whole campaigns only).
    pub tip_paths: Vec<TipPath>,
    pub warnings: Vec<String>,
    /// Which code paths and instruction set the flights take (issue 17 item 5).
    pub kernel: Option<crate::capture::flight::FlightKernel>,
    /// An error that stopped the campaign (invalid set-up, failed nominal run).
    pub error: Option<String>,
}

/// The nominal parameters of the scenario.
pub fn nominal_params(sc: &CaptureScenario) -> SampleParams {
    let s = &sc.system;
    SampleParams {
        ballast_mass_kg: s.ballast_mass_kg,
        capture_mass_kg: s.capture_mass_kg,
        length_m: s.length_m,
        area_m2: s.area_m2,
        youngs_modulus_pa: s.youngs_modulus_pa,
        mass_per_length_kg_m: s.mass_per_length_kg_m(),
    }
}

/// Relative deviations of sample `i` at `scaling_pct`: z_k sigma_fraction pct_k / 100
/// sqrt(scaling / 100), z_k ~ N(0, 1) from stream i (the same z for every scaling).
pub fn deviations(sc: &CaptureScenario, i: usize, scaling_pct: f64) -> [f64; 7] {
    let mut rng = Rng::for_sample(sc.campaign.seed, i as u64);
    let d = &sc.dispersions;
    let f = d.sigma_fraction * (scaling_pct / 100.0).sqrt();
    let max = d.max_pct();
    let mut out = [0.0; 7];
    for k in 0..PARAMETERS.len() {
        out[k] = rng.normal() * f * max[k] / 100.0;
    }
    out
}

/// The parameters a set of deviations gives (moment of inertia: no effect, see
/// `Dispersions::moment_of_inertia_pct`).
pub fn perturbed(sc: &CaptureScenario, dev: &[f64; 7]) -> SampleParams {
    let n = nominal_params(sc);
    let area = n.area_m2 * (1.0 + dev[3]);
    let mut rho_a = n.mass_per_length_kg_m * (1.0 + dev[6]);
    if sc.dispersions.area_mass == AreaMassCoupling::DensityFixed {
        rho_a *= 1.0 + dev[3];
    }
    SampleParams {
        capture_mass_kg: n.capture_mass_kg * (1.0 + dev[0]),
        ballast_mass_kg: n.ballast_mass_kg * (1.0 + dev[1]),
        length_m: n.length_m * (1.0 + dev[2]),
        area_m2: area,
        youngs_modulus_pa: n.youngs_modulus_pa * (1.0 + dev[4]),
        mass_per_length_kg_m: rho_a,
    }
}

/// Capture time (one facility orbit with the scenario's mu) and the search half-width.
pub fn timing(sc: &CaptureScenario) -> Result<(f64, f64), CaptureError> {
    let s = &sc.system;
    let k = KeplerOrbit::from_perigee_apogee(s.perigee_radius_m, s.apogee_radius_m, s.mu_m3_s2)?;
    let w = sc
        .search
        .half_window_s
        .unwrap_or(std::f64::consts::PI / s.spin_rate_rad_s);
    Ok((k.period_s, w))
}

/// The flight plan of the scenario (phase and payloads filled in by the caller).
pub fn base_plan(sc: &CaptureScenario) -> Result<FlightPlan, CaptureError> {
    let (tc, w) = timing(sc)?;
    let s = &sc.system;
    Ok(FlightPlan {
        formulation: sc.model.formulation,
        nodes: sc.model.nodes,
        integrator: sc.model.integrator.clone(),
        mu_m3_s2: s.mu_m3_s2,
        perigee_radius_m: s.perigee_radius_m,
        apogee_radius_m: s.apogee_radius_m,
        spin_rate_rad_s: s.spin_rate_rad_s,
        initial_strain: s.initial_strain,
        phase_rad: 0.0,
        t_capture_s: tc,
        half_window_s: w,
        t_tol_s: sc.search.t_tol_s,
        payloads: Vec::new(),
        series_every_s: 0.0,
        track: None,
        fast: true,
        start: super::start::StartSpec {
            config: sc.start.clone(),
            reference: Some(nominal_params(sc)),
            ..Default::default()
        },
    })
}

fn wrap(a: f64) -> f64 {
    let tau = 2.0 * std::f64::consts::PI;
    let mut x = a.rem_euclid(tau);
    if x > std::f64::consts::PI {
        x -= tau;
    }
    x
}

/// Signed angle of the tip from the CM's local down (about +z), rad.
fn tip_from_down(s: &Snapshot) -> f64 {
    let d = [s.tip_r_m[0] - s.cm_r_m[0], s.tip_r_m[1] - s.cm_r_m[1]];
    let down = [-s.cm_r_m[0], -s.cm_r_m[1]];
    wrap(libm::atan2(d[1], d[0]) - libm::atan2(down[1], down[0]))
}

/// The payloads (CAP fixed point, ORB circular orbit) through the nominal tip at capture.
pub fn payloads(sc: &CaptureScenario, at: &Snapshot) -> [Payload; 2] {
    let r = at.tip_r_m;
    let radius = (r[0] * r[0] + r[1] * r[1]).sqrt();
    let n = (sc.system.mu_m3_s2 / radius.powi(3)).sqrt();
    [
        Payload::Fixed { r },
        Payload::Circular {
            radius_m: radius,
            angle_at_ref_rad: libm::atan2(r[1], r[0]),
            t_ref_s: at.t_s,
            mean_motion_rad_s: n,
        },
    ]
}

/// The start spin phase that puts the nominal tip at its lowest point at t_c, and the
/// residual angle there.
///
/// The tip's angle at t_c is not phi + omega t_c: the gravity-gradient torque of the
/// eccentric orbit (3 mu / r^3 sin 2 theta, strongest at perigee) adds a phase-dependent
/// turn of up to a radian, and the map phi -> angle folds (its slope is about -0.2 in
/// places), so a fixed-point update diverges. We scan phi on 24 points of the circle with a
/// coarse model (9 nodes, dt 0.5 s), take the sign change of the wrapped residual nearest
/// the rigid guess -omega t_c, check the bracket with the campaign's model (widening it
/// when needed) and refine it by `signal::find_root` to a residual of `phase_tol_rad` (at
/// most `phase_iterations` runs; the best phase found when that cap ends the search).
pub fn start_phase(
    sc: &CaptureScenario,
    plan: &FlightPlan,
    p: &SampleParams,
    monitor: &dyn Monitor,
) -> Result<(f64, f64), CaptureError> {
    let tau = 2.0 * std::f64::consts::PI;
    let guess = wrap(-sc.system.spin_rate_rad_s * plan.t_capture_s);
    let mut coarse = plan.clone();
    coarse.nodes = plan.nodes.min(9);
    coarse.integrator.dt_s = plan.integrator.dt_s.max(0.5);
    coarse.half_window_s = 0.0;
    coarse.payloads.clear();
    let res = |pl: &FlightPlan, phi: f64| -> Result<f64, CaptureError> {
        let mut q = pl.clone();
        q.phase_rad = phi;
        let f = fly(&q, p, monitor).map_err(|e| nominal_run(e.into()))?;
        Ok(tip_from_down(&f.eop))
    };
    let m = 24;
    let grid: Vec<f64> = (0..m).map(|k| guess + tau * k as f64 / m as f64).collect();
    let mut r = Vec::with_capacity(m);
    for &phi in &grid {
        r.push(res(&coarse, phi)?);
    }
    // Sign changes that are not the +-pi wrap, ordered by distance from the guess.
    let mut brackets: Vec<(f64, f64, f64)> = Vec::new();
    for k in 0..m {
        let (a, b) = (r[k], r[(k + 1) % m]);
        if a.signum() != b.signum() && a.abs() + b.abs() < std::f64::consts::PI {
            let lo = grid[k];
            let hi = lo + tau / m as f64;
            let d = wrap(0.5 * (lo + hi) - guess).abs();
            brackets.push((d, lo, hi));
        }
    }
    brackets.sort_by(|x, y| x.0.total_cmp(&y.0));
    let step = tau / m as f64;
    for &(_, lo0, hi0) in &brackets {
        // The campaign's model: widen the coarse bracket until its ends differ in sign.
        let (mut lo, mut hi) = (lo0, hi0);
        let (mut rl, mut rh) = (res(plan, lo)?, res(plan, hi)?);
        let mut widened = 0;
        while rl.signum() == rh.signum() && widened < 2 {
            lo -= 0.5 * step;
            hi += 0.5 * step;
            rl = res(plan, lo)?;
            rh = res(plan, hi)?;
            widened += 1;
        }
        if rl.signum() == rh.signum() || rl.abs() + rh.abs() >= std::f64::consts::PI {
            continue;
        }
        // The shared root finder on r(phi) = 0, stopping on the residual (each evaluation
        // is a flight); at the cap, the best phase found so far, its residual reported.
        let tol = crate::signal::RootTol {
            x_tol: 0.0,
            f_tol: sc.search.phase_tol_rad,
            max_evals: sc.search.phase_iterations,
        };
        let best = match crate::signal::find_root(|c| res(plan, c), lo, rl, hi, rh, tol) {
            Ok(r) => (r.x, r.fx),
            Err(crate::signal::RootError::NotConverged { best, f_best, .. }) => (best, f_best),
            Err(crate::signal::RootError::Eval(e)) => return Err(e),
            Err(crate::signal::RootError::NoSignChange { a, fa, b, fb }) => {
                return Err(crate::signal::RootError::NoSignChange { a, fa, b, fb }.into())
            }
            Err(crate::signal::RootError::NotANumber { x, a, b }) => {
                return Err(crate::signal::RootError::NotANumber { x, a, b }.into())
            }
        };
        return Ok((wrap(best.0), best.1));
    }
    Err(CaptureError::NoStartPhase {
        t_capture_s: plan.t_capture_s,
        scanned: m,
    })
}

/// A failure of the nominal run.
fn nominal_run(e: CaptureError) -> CaptureError {
    CaptureError::in_step("nominal run", e)
}

/// The nominal run: iterate the start spin phase so the nominal tip is at its lowest point
/// at the capture time (phi <- phi - residual), then fly it with the payloads through its
/// tip to check that every definition gives zero error.
pub fn nominal(sc: &CaptureScenario, monitor: &dyn Monitor) -> Result<Nominal, CaptureError> {
    let mut plan = base_plan(sc)?;
    let p = nominal_params(sc);
    let tc = plan.t_capture_s;
    let w = plan.half_window_s;
    let (phase, residual) = start_phase(sc, &plan, &p, monitor)?;
    let mut cal = plan.clone();
    cal.phase_rad = phase;
    plan.phase_rad = cal.phase_rad;
    let f0 = fly(&cal, &p, monitor).map_err(|e| nominal_run(e.into()))?;
    let pay = payloads(sc, &f0.eop);
    plan.payloads = pay.to_vec();
    let f = fly(&plan, &p, monitor).map_err(|e| nominal_run(e.into()))?;
    let errs = errors(&f.eop, &f.approaches, &pay, &f0.eop);
    let (_, pv) = pay[1].state(tc);
    let dv = [
        f0.eop.tip_v_m_s[0] - pv[0],
        f0.eop.tip_v_m_s[1] - pv[1],
        f0.eop.tip_v_m_s[2] - pv[2],
    ];
    let (radius, speed) = match pay[1] {
        Payload::Circular {
            radius_m,
            mean_motion_rad_s,
            ..
        } => (radius_m, radius_m * mean_motion_rad_s),
        _ => (f64::NAN, f64::NAN),
    };
    let rel = tip_error(&f0.eop, f0.eop.tip_r_m, pv, false);
    Ok(Nominal {
        relative_velocity_tip_frame_m_s: [rel.vx_m_s, rel.vy_m_s],
        t_capture_s: tc,
        half_window_s: w,
        phase_rad: plan.phase_rad,
        phase_residual_rad: residual,
        at_capture: f0.eop,
        payload_radius_m: radius,
        payload_speed_m_s: speed,
        relative_speed_m_s: (dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]).sqrt(),
        errors_m: [errs[0].distance_m, errs[1].distance_m, errs[2].distance_m],
    })
}

/// The error of a tip state against a payload position and velocity, in the tip frame.
fn tip_error(at: &Snapshot, pr: [f64; 3], pv: [f64; 3], at_edge: bool) -> TipError {
    let c = [
        at.tip_r_m[0] - at.ballast_r_m[0],
        at.tip_r_m[1] - at.ballast_r_m[1],
    ];
    let l = (c[0] * c[0] + c[1] * c[1]).sqrt();
    let (ux, uy) = (c[0] / l, c[1] / l);
    let d = [
        at.tip_r_m[0] - pr[0],
        at.tip_r_m[1] - pr[1],
        at.tip_r_m[2] - pr[2],
    ];
    let dv = [at.tip_v_m_s[0] - pv[0], at.tip_v_m_s[1] - pv[1]];
    TipError {
        t_s: at.t_s,
        x_m: ux * d[0] + uy * d[1],
        y_m: -uy * d[0] + ux * d[1],
        distance_m: (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt(),
        vx_m_s: ux * dv[0] + uy * dv[1],
        vy_m_s: -uy * dv[0] + ux * dv[1],
        at_edge,
    }
}

/// EOP, CAP and ORB errors of one flight (`zero`: the nominal tether at capture).
fn errors(
    eop: &Snapshot,
    approaches: &[Approach],
    pay: &[Payload; 2],
    zero: &Snapshot,
) -> [TipError; 3] {
    let (_, pv) = pay[1].state(eop.t_s);
    let e0 = tip_error(eop, zero.tip_r_m, pv, false);
    let ap = |a: &Approach| tip_error(&a.at, a.payload_r_m, a.payload_v_m_s, a.at_edge);
    [e0, ap(&approaches[0]), ap(&approaches[1])]
}

/// Sample `index` of the campaign: scaling `index / samples`, draws of stream
/// `index % samples`.
pub fn run_sample(
    sc: &CaptureScenario,
    plan: &FlightPlan,
    zero: &Snapshot,
    index: usize,
    monitor: &dyn Monitor,
) -> Result<SampleOutcome, CaptureError> {
    let n = sc.campaign.samples;
    let scaling = sc.campaign.variance_scalings_pct[index / n];
    let dev = deviations(sc, index % n, scaling);
    // Error sources (`sources`): their own streams, the same draws at every scaling.
    let draws = sc.errors.draw(sc.campaign.seed, index % n);
    outcome_of(sc, plan, zero, scaling, dev, &draws, monitor)
}

/// The outcome of one set of Table 1 deviations and source draws (a campaign sample, or a
/// row of the variance decomposition's designs).
pub fn outcome_of(
    sc: &CaptureScenario,
    plan: &FlightPlan,
    zero: &Snapshot,
    scaling: f64,
    dev: [f64; 7],
    draws: &super::sources::Draws,
    monitor: &dyn Monitor,
) -> Result<SampleOutcome, CaptureError> {
    let p = perturbed(sc, &dev);
    let pay = draws.payloads(payloads(sc, zero));
    let f = fly(&draws.plan(plan, &pay), &p, monitor)?;
    let zero_moved = match (draws.payload_on, pay[1]) {
        (true, pp) => {
            let (shifted, _) = pp.state(zero.t_s);
            let (base, _) = payloads(sc, zero)[1].state(zero.t_s);
            let mut z = zero.clone();
            for k in 0..3 {
                z.tip_r_m[k] += shifted[k] - base[k];
            }
            z
        }
        (false, _) => zero.clone(),
    };
    let errs = errors(&f.eop, &f.approaches, &pay, &zero_moved);
    Ok(SampleOutcome {
        scaling_pct: scaling,
        deviations: dev,
        errors: errs.map(|e| draws.timed(e)),
        steps: f.steps,
    })
}

/// Samples `range` of the campaign in ensembles of `lanes` (see [`run_sample`]; the same
/// bits whatever `lanes`, `capture::ensemble`).
pub fn run_group(
    sc: &CaptureScenario,
    plan: &FlightPlan,
    zero: &Snapshot,
    range: std::ops::Range<usize>,
    lanes: usize,
    monitor: &dyn Monitor,
) -> Vec<Result<SampleOutcome, CaptureError>> {
    let n = sc.campaign.samples;
    let draws: Vec<(f64, [f64; 7])> = range
        .map(|index| {
            let scaling = sc.campaign.variance_scalings_pct[index / n];
            (scaling, deviations(sc, index % n, scaling))
        })
        .collect();
    let ps: Vec<SampleParams> = draws.iter().map(|(_, d)| perturbed(sc, d)).collect();
    let pay = payloads(sc, zero);
    crate::capture::ensemble::fly_ensemble(plan, &ps, lanes, monitor)
        .into_iter()
        .zip(draws)
        .map(|(f, (scaling, dev))| {
            let f = f?;
            Ok(SampleOutcome {
                scaling_pct: scaling,
                deviations: dev,
                errors: errors(&f.eop, &f.approaches, &pay, zero),
                steps: f.steps,
            })
        })
        .collect()
}

/// Run samples `range` of the campaign (all scalings: `samples x scalings` indices), in
/// ensembles of [`default_lanes`](crate::capture::ensemble::default_lanes) (each sample
/// alone above its node count).
pub fn run_campaign(
    sc: &CaptureScenario,
    nom: &Nominal,
    range: std::ops::Range<usize>,
    monitor: &dyn Monitor,
    on_done: &(dyn Fn(&Sample<SampleOutcome>) + Sync),
) -> Result<Campaign<SampleOutcome>, CaptureError> {
    run_campaign_lanes(sc, nom, range, lanes_for(sc), monitor, on_done)
}

/// The ensemble width a campaign runs at: [`default_lanes`](crate::capture::ensemble::default_lanes)
/// for its node count, or 1 (each sample alone on [`fly`]) when a sample's plan is its own:
/// error sources on (each sample's draws move its plan and payloads), a residual ring (its
/// phase is drawn per sample), or a resumed run (finished indices are skipped one by one).
/// The ensemble kernel flies one shared plan.
pub fn lanes_for(sc: &CaptureScenario) -> usize {
    let own_plan = !sc.errors.all_off()
        || matches!(
            sc.start.state,
            super::start::StartState::ResidualRing { .. }
        )
        || !sc.done.is_empty();
    if own_plan {
        1
    } else {
        crate::capture::ensemble::default_lanes(sc.model.nodes)
    }
}

/// [`run_campaign`] in ensembles of `lanes` samples (1: each sample alone on [`fly`]).
pub fn run_campaign_lanes(
    sc: &CaptureScenario,
    nom: &Nominal,
    range: std::ops::Range<usize>,
    lanes: usize,
    monitor: &dyn Monitor,
    on_done: &(dyn Fn(&Sample<SampleOutcome>) + Sync),
) -> Result<Campaign<SampleOutcome>, CaptureError> {
    let mut plan = base_plan(sc)?;
    plan.phase_rad = nom.phase_rad;
    plan.payloads = payloads(sc, &nom.at_capture).to_vec();
    let total = sc.total_samples();
    let zero = nom.at_capture.clone();
    // Samples stopped mid-flight by a cancel are unfinished, not failed: the runner drops
    // them (`CaptureError::Cancelled`) and the campaign is not complete.
    let hash = campaign::hash_of(&sc.unsharded())?;
    if lanes <= 1 {
        return Ok(campaign::run(
            hash,
            sc.campaign.seed,
            total,
            range,
            monitor,
            on_done,
            |i, _rng| {
                // already finished (a resumed run): left out like a cancelled sample
                if sc.done.binary_search(&i).is_ok() {
                    return Err(CaptureError::Cancelled);
                }
                run_sample(sc, &plan, &zero, i, monitor)
            },
        ));
    }
    Ok(campaign::run_grouped(
        hash,
        sc.campaign.seed,
        total,
        range,
        lanes,
        monitor,
        on_done,
        |block| run_group(sc, &plan, &zero, block, lanes, monitor),
    ))
}

/// Time a straight pass at relative velocity `v` (tip frame) through the centre of `e`
/// spends inside it: the chord 2 r(u) over |v|, with 1/r^2 = (u.e1)^2/a^2 + (u.e2)^2/b^2.
pub fn crossing_time(e: &CovarianceEllipse, v: [f64; 2]) -> f64 {
    let speed = libm::hypot(v[0], v[1]);
    let (s, c) = libm::sincos(e.theta_deg.to_radians());
    let (u1, u2) = (
        (c * v[0] + s * v[1]) / speed,
        (-s * v[0] + c * v[1]) / speed,
    );
    let r = 1.0 / ((u1 / e.a_m).powi(2) + (u2 / e.b_m).powi(2)).sqrt();
    2.0 * r / speed
}

/// The windows of a (complete or partial) campaign: per scaling, per definition, with the
/// nominal relative velocity `rel_v` for the crossing time.
pub fn windows(
    sc: &CaptureScenario,
    c: &Campaign<SampleOutcome>,
    rel_v: Option<[f64; 2]>,
) -> Vec<Window> {
    let mut out = Vec::new();
    for &s in &sc.campaign.variance_scalings_pct {
        for (k, &d) in Definition::ALL.iter().enumerate() {
            let errs: Vec<&TipError> = c
                .ok()
                .filter(|(_, o)| o.scaling_pct == s)
                .map(|(_, o)| &o.errors[k])
                .collect();
            let pts: Vec<[f64; 2]> = errs.iter().map(|e| [e.x_m, e.y_m]).collect();
            let covariance = CovarianceEllipse::of(&pts, 0.9973);
            let crossing_time_s = match (&covariance, rel_v) {
                (Some(e), Some(v)) => Some(crossing_time(e, v)),
                _ => None,
            };
            out.push(Window {
                definition: d,
                scaling_pct: s,
                samples: pts.len(),
                at_edge: errs.iter().filter(|e| e.at_edge).count(),
                report: ReportEllipse::of(&pts),
                fit: covariance.as_ref().and_then(|e| EllipseFit::of(&pts, e)),
                covariance,
                crossing_time_s,
                by_n: n_levels(pts.len())
                    .into_iter()
                    .filter_map(|n| AxesAtN::of(&pts[..n]))
                    .collect(),
            });
        }
    }
    out
}

/// Table 2's derived entries for the scenario's system (rigid rod, both mu).
pub fn table2(sc: &CaptureScenario) -> Result<Table2, CaptureError> {
    let s = &sc.system;
    let spec = RigidTetherSpec {
        length_m: s.length_m,
        mass_per_length_kg_m: s.mass_per_length_kg_m(),
        ballast_mass_kg: s.ballast_mass_kg,
        tip_mass_kg: s.capture_mass_kg,
        spin_rate_rad_s: s.spin_rate_rad_s,
    };
    let f = |mu| rendezvous(s.perigee_radius_m, s.apogee_radius_m, mu, &spec);
    Ok(Table2 {
        mu_printed: f(MU_EARTH_REPORT)?,
        mu_tables: f(MU_EARTH_TABLES)?,
    })
}

/// A series of one flight (for phase portraits).
pub type Series = Vec<SeriesPoint>;

/// Run the whole study (or its `shard`): Table 2, the nominal run, the samples, the
/// windows. Pure; `on_done` sees every finished sample.
pub fn study(
    sc: &CaptureScenario,
    monitor: &dyn Monitor,
    on_done: &(dyn Fn(&Sample<SampleOutcome>) + Sync),
) -> CaptureResults {
    let mut r = CaptureResults {
        scenario: sc.name.clone(),
        table2: None,
        nominal: None,
        campaign: None,
        windows: Vec::new(),
        convergence: None,
        portraits: Vec::new(),
        kinematics: None,
        tip_paths: Vec::new(),
        warnings: Vec::new(),
        kernel: None,
        error: None,
    };
    let mut c = crate::validate::Checker::new();
    crate::validate::Validate::validate(sc, &mut c);
    if !c.is_ok() {
        r.error = Some(
            c.violations
                .iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join("; "),
        );
        return r;
    }
    if let Err(e) = super::budget::check_flight(sc) {
        r.error = Some(e.to_string());
        return r;
    }
    r.kernel = base_plan(sc).ok().map(|p| {
        crate::capture::flight::kernel_of(&p, &nominal_params(sc)).in_ensembles(lanes_for(sc))
    });
    match table2(sc) {
        Ok(t) => r.table2 = Some(t),
        Err(e) => r.warnings.push(format!("Table 2: {e}")),
    }
    monitor.report(0.0, "nominal run (start spin phase)");
    let nom = match nominal(sc, monitor) {
        Ok(n) => n,
        Err(e) => {
            r.error = Some(e.to_string());
            return r;
        }
    };
    let total = sc.total_samples();
    let range = sc.shard.map_or(0..total, |s| s.range(total));
    let camp = match run_campaign(sc, &nom, range, monitor, on_done) {
        Ok(c) => c,
        Err(e) => {
            r.error = Some(e.to_string());
            r.nominal = Some(nom);
            return r;
        }
    };
    let whole = sc.shard.is_none_or(|s| s.count == 1);
    finish(sc, nom, camp, whole, monitor, &mut r);
    r
}

/// Windows, warnings and (for a whole campaign: unsharded, or merged) the convergence
/// study and the phase portraits, into `r`.
pub fn finish(
    sc: &CaptureScenario,
    nom: Nominal,
    camp: Campaign<SampleOutcome>,
    whole: bool,
    monitor: &dyn Monitor,
    r: &mut CaptureResults,
) {
    r.windows = windows(sc, &camp, Some(nom.relative_velocity_tip_frame_m_s));
    r.warnings.extend(warnings(&r.windows, &camp));
    if whole && camp.complete {
        if let Some(k) = &sc.convergence {
            monitor.report(1.0, "convergence study");
            match convergence(sc, k.samples, monitor) {
                Ok(c) => {
                    r.warnings.extend(resolution_warnings(&r.windows, &c));
                    r.convergence = Some(c);
                }
                Err(e) => r.warnings.push(format!("convergence study: {e}")),
            }
        }
        monitor.report(1.0, "capture-event kinematics");
        match event_kinematics(sc, &nom, &r.windows, monitor) {
            Ok(k) => r.kinematics = Some(k),
            Err(e) => r.warnings.push(format!("capture-event kinematics: {e}")),
        }
        monitor.report(1.0, "tip-path survey");
        match tip_path_survey(sc, &nom, &camp, SURVEY_SAMPLES, monitor) {
            Ok(p) => r.tip_paths = p,
            Err(e) => r.warnings.push(format!("tip-path survey: {e}")),
        }
        if sc.phase_portraits {
            monitor.report(1.0, "phase portraits");
            match portraits(sc, &nom, &camp, monitor) {
                Ok(p) => r.portraits = p,
                Err(e) => r.warnings.push(format!("phase portraits: {e}")),
            }
        }
    }
    r.nominal = Some(nom);
    r.campaign = Some(camp);
}

/// Samples in the tip-path survey, its half-span and spacing, s.
pub const SURVEY_SAMPLES: usize = 12;
pub const SURVEY_HALF_S: f64 = 1.0;
pub const SURVEY_EVERY_S: f64 = 0.01;

/// One sample's tip path around capture (section C Fig. 4: "a survey of tether tip motion
/// ... for a variety of inputs"), in the nominal tip frame at capture (x along the nominal
/// chord, y = z x x), relative to the zero-error point; and the EOP and CAP errors rebuilt
/// from it (the tip at t_c; the path's point nearest (0, 0)) beside the campaign's.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TipPath {
    pub index: usize,
    /// Time from t_c, s, and the point, m.
    pub points: Vec<(f64, [f64; 2])>,
    pub eop_distance_m: f64,
    /// Minimum of |tip(t) - zero| on the path (cubic Hermite between the points).
    pub cap_distance_rebuilt_m: f64,
    pub cap_time_rebuilt_s: f64,
    /// The campaign's CAP distance of this sample (root-found on dense output).
    pub cap_distance_campaign_m: f64,
}

/// The survey: the first `k` samples of the first scaling flown again with a track.
pub fn tip_path_survey(
    sc: &CaptureScenario,
    nom: &Nominal,
    camp: &Campaign<SampleOutcome>,
    k: usize,
    monitor: &dyn Monitor,
) -> Result<Vec<TipPath>, CaptureError> {
    let mut plan = base_plan(sc)?;
    plan.phase_rad = nom.phase_rad;
    let zero = &nom.at_capture;
    plan.payloads = payloads(sc, zero).to_vec();
    let tc = plan.t_capture_s;
    let half = SURVEY_HALF_S.min(plan.half_window_s);
    plan.track = Some(super::flight::TrackSpec {
        from_s: tc - half,
        every_s: SURVEY_EVERY_S,
        count: (2.0 * half / SURVEY_EVERY_S).round() as usize + 1,
    });
    let s0 = sc.campaign.variance_scalings_pct[0];
    let chosen: Vec<(usize, &SampleOutcome)> = camp
        .ok()
        .filter(|(_, o)| o.scaling_pct == s0)
        .take(k)
        .collect();
    let c = [
        zero.tip_r_m[0] - zero.ballast_r_m[0],
        zero.tip_r_m[1] - zero.ballast_r_m[1],
    ];
    let l = libm::hypot(c[0], c[1]);
    let (ux, uy) = (c[0] / l, c[1] / l);
    let frame = |v: [f64; 3]| [ux * v[0] + uy * v[1], -uy * v[0] + ux * v[1]];
    let paths: Vec<Result<TipPath, CaptureError>> = {
        use rayon::prelude::*;
        chosen
            .par_iter()
            .map(|&(i, o)| {
                let p = perturbed(sc, &o.deviations);
                let f = fly(&plan, &p, monitor)
                    .map_err(|e| CaptureError::in_step(format!("sample {i}"), e.into()))?;
                let rel = |s: &Snapshot| {
                    let d = [
                        s.tip_r_m[0] - zero.tip_r_m[0],
                        s.tip_r_m[1] - zero.tip_r_m[1],
                        s.tip_r_m[2] - zero.tip_r_m[2],
                    ];
                    (frame(d), frame(s.tip_v_m_s))
                };
                let pts: Vec<(f64, [f64; 2], [f64; 2])> = f
                    .track
                    .iter()
                    .map(|s| {
                        let (r, v) = rel(s);
                        (s.t_s - tc, r, v)
                    })
                    .collect();
                // Nearest point: the smallest track distance, then a golden-section search on
                // the Hermite cubic of the two segments around it. The fixed point's velocity
                // is zero, so the tip's own velocity is the relative one.
                let kmin = pts
                    .iter()
                    .enumerate()
                    .min_by(|a, b| norm(a.1 .1).total_cmp(&norm(b.1 .1)))
                    .map_or(0, |(j, _)| j);
                let (lo, hi) = (kmin.saturating_sub(1), (kmin + 1).min(pts.len() - 1));
                let at = |t: f64| -> f64 {
                    let j = (lo..hi)
                        .find(|&j| pts[j].0 <= t && t <= pts[j + 1].0)
                        .unwrap_or(lo);
                    norm(super::kinematics::hermite_point(
                        pts[j],
                        pts[(j + 1).min(pts.len() - 1)],
                        t,
                    ))
                };
                let (mut a, mut b) = (pts[lo].0, pts[hi].0);
                let g = 0.5 * (5f64.sqrt() - 1.0);
                for _ in 0..80 {
                    let (m1, m2) = (b - g * (b - a), a + g * (b - a));
                    if at(m1) < at(m2) {
                        b = m2;
                    } else {
                        a = m1;
                    }
                }
                let t_min = 0.5 * (a + b);
                let eop = rel(&f.eop).0;
                Ok(TipPath {
                    index: i,
                    points: pts.iter().map(|q| (q.0, q.1)).collect(),
                    eop_distance_m: norm(eop),
                    cap_distance_rebuilt_m: at(t_min),
                    cap_time_rebuilt_s: t_min,
                    cap_distance_campaign_m: o.errors[1].distance_m,
                })
            })
            .collect()
    };
    paths.into_iter().collect()
}

fn norm(v: [f64; 2]) -> f64 {
    libm::hypot(v[0], v[1])
}

/// Half-span of the capture-event track, s, its spacing, and the half-span of its tables.
pub const TRACK_HALF_S: f64 = 60.0;
pub const TRACK_EVERY_S: f64 = 0.05;
pub const TABLE_HALF_S: f64 = 5.0;

/// Table 3's ellipses as printed (case 1, case 2): a, b (semi-axes, m), theta (deg).
pub const TABLE3_PRINTED: [(&str, f64, f64, f64); 2] = [
    ("Table 3 case 1 (printed)", 86.9, 2.52, 8.6e-3),
    ("Table 3 case 2 (printed)", 142.2, 23.3, -2.1e-3),
];

/// The capture event's kinematics (A 1.2): the nominal flown again with a track around
/// capture, against the ORB payload, and the rigid ideal rendezvous; time inside the
/// 99.73 % covariance window of each definition (first scaling) and Table 3's printed ones.
pub fn event_kinematics(
    sc: &CaptureScenario,
    nom: &Nominal,
    windows: &[Window],
    monitor: &dyn Monitor,
) -> Result<Kinematics, CaptureError> {
    let mut plan = base_plan(sc)?;
    plan.phase_rad = nom.phase_rad;
    let tc = plan.t_capture_s;
    let half = TRACK_HALF_S.min(plan.half_window_s);
    plan.track = Some(super::flight::TrackSpec {
        from_s: tc - half,
        every_s: TRACK_EVERY_S,
        count: (2.0 * half / TRACK_EVERY_S).round() as usize + 1,
    });
    let f = fly(&plan, &nominal_params(sc), monitor)?;
    let pay = payloads(sc, &nom.at_capture);
    let at = &nom.at_capture;
    let (pr, _) = pay[1].state(tc);
    let first = sc.campaign.variance_scalings_pct.first().copied();
    let mut shapes: Vec<WindowShape> = windows
        .iter()
        .filter(|w| Some(w.scaling_pct) == first)
        .filter_map(|w| {
            let e = w.covariance.as_ref()?;
            Some(shape_in_payload_frame(
                &format!(
                    "{} {} % (99.73 % covariance)",
                    w.definition.label(),
                    w.scaling_pct
                ),
                at,
                pr,
                e.mean_m,
                e.a_m,
                e.b_m,
                e.theta_deg,
            ))
        })
        .collect();
    for (label, a, b, th) in TABLE3_PRINTED {
        shapes.push(shape_in_payload_frame(label, at, pr, [0.0, 0.0], a, b, th));
    }
    let t2 = table2(sc)?;
    let orbit = KeplerOrbit::from_perigee_apogee(
        sc.system.perigee_radius_m,
        sc.system.apogee_radius_m,
        sc.system.mu_m3_s2,
    )?;
    let rigid_arm_m = if sc.system.mu_m3_s2 == MU_EARTH_TABLES {
        t2.mu_tables.implied_cm_to_tip_m
    } else {
        t2.mu_printed.implied_cm_to_tip_m
    };
    Ok(kinematics(&KinematicsInput {
        track: &f.track,
        t_capture_s: tc,
        payload: &pay[1],
        orbit,
        spin_rate_rad_s: sc.system.spin_rate_rad_s,
        rigid_arm_m,
        table_half_s: TABLE_HALF_S,
        windows: shapes,
        at_capture: at,
    })?)
}

fn dist(a: &TipError, b: &TipError) -> f64 {
    libm::hypot(a.x_m - b.x_m, a.y_m - b.y_m)
}

/// The convergence study of the first `k` samples of the first scaling.
pub fn convergence(
    sc: &CaptureScenario,
    k: usize,
    monitor: &dyn Monitor,
) -> Result<Convergence, CaptureError> {
    let n = sc.model.nodes;
    let dt = sc.model.integrator.dt_s;
    let resolutions = vec![(n, dt), (n, 0.5 * dt), (2 * n - 1, 0.5 * dt)];
    let k = k.min(sc.campaign.samples);
    let mut errors = Vec::new();
    for &(nodes, dt_s) in &resolutions {
        let mut s = sc.unsharded();
        s.model.nodes = nodes;
        s.model.integrator.dt_s = dt_s;
        s.campaign.variance_scalings_pct.truncate(1);
        let nom = nominal(&s, monitor)?;
        let mut plan = base_plan(&s)?;
        plan.phase_rad = nom.phase_rad;
        plan.payloads = payloads(&s, &nom.at_capture).to_vec();
        let c = campaign::run(
            campaign::hash_of(&s)?,
            s.campaign.seed,
            s.campaign.samples,
            0..k,
            &crate::monitor::NoMonitor,
            &|_| {},
            |i, _| run_sample(&s, &plan, &nom.at_capture, i, monitor),
        );
        let mut e = Vec::new();
        for smp in c.samples {
            e.push(
                smp.outcome
                    .map_err(|why| CaptureError::Sample {
                        index: smp.index,
                        reason: why.message,
                    })?
                    .errors,
            );
        }
        errors.push(e);
    }
    let change = |a: usize, b: usize| -> [f64; 3] {
        let mut out = [0.0; 3];
        for (ea, eb) in errors[a].iter().zip(&errors[b]) {
            for d in 0..3 {
                out[d] = f64::max(out[d], dist(&ea[d], &eb[d]));
            }
        }
        out
    };
    let dt_change_m = change(0, 1);
    let n_change_m = change(1, 2);
    let numerical_error_m = [0, 1, 2].map(|d| dt_change_m[d].max(n_change_m[d]));
    let axes: Vec<[Option<AxesAtN>; 3]> = errors
        .iter()
        .map(|e| {
            [0, 1, 2].map(|d| {
                let pts: Vec<[f64; 2]> = e.iter().map(|x| [x[d].x_m, x[d].y_m]).collect();
                AxesAtN::of(&pts)
            })
        })
        .collect();
    let within = |v: f64, ci: [f64; 2]| ci[0] <= v && v <= ci[1];
    let axes_agree = [0, 1, 2].map(|d| {
        let rows: Vec<&AxesAtN> = axes.iter().filter_map(|a| a[d].as_ref()).collect();
        rows.len() == axes.len()
            && rows.iter().all(|a| {
                rows.iter().all(|b| {
                    within(a.sd_major_m, b.sd_major_ci95_m)
                        && within(a.sd_minor_m, b.sd_minor_ci95_m)
                })
            })
    });
    Ok(Convergence {
        resolutions,
        errors,
        dt_change_m,
        n_change_m,
        numerical_error_m,
        axes,
        axes_agree,
    })
}

/// "The window is smaller than one sample's numerical error" warnings.
pub fn resolution_warnings(w: &[Window], c: &Convergence) -> Vec<String> {
    let mut out = Vec::new();
    let samples = c.errors.first().map_or(0, Vec::len);
    for x in w {
        let k = Definition::ALL
            .iter()
            .position(|d| *d == x.definition)
            .unwrap_or(0);
        let e = c.numerical_error_m[k];
        if let Some(cv) = &x.covariance {
            if cv.sd_minor_m < e {
                if c.axes_agree[k] {
                    out.push(format!(
                        "{} at {} %: one sample's numerical error ({:.3} m) exceeds the window's minor-axis sd ({:.3} m), but the window's axes agree across the resolutions within their 95 % intervals ({samples} samples): the window is resolved as a distribution, not sample by sample",
                        x.definition.label(),
                        x.scaling_pct,
                        e,
                        cv.sd_minor_m
                    ));
                } else {
                    out.push(format!(
                        "{} at {} %: the window's minor-axis sd ({:.3} m) is smaller than one sample's numerical error ({:.3} m); refine the model (nodes, dt_s)",
                        x.definition.label(),
                        x.scaling_pct,
                        cv.sd_minor_m,
                        e
                    ));
                }
            }
        }
    }
    out
}

/// Phase portraits of the minimum-, median- and maximum-error samples (ORB, first
/// scaling), captured at their ORB instant with the first payload mass, flown one spin
/// period before and two after.
pub fn portraits(
    sc: &CaptureScenario,
    nom: &Nominal,
    camp: &Campaign<SampleOutcome>,
    monitor: &dyn Monitor,
) -> Result<Vec<PortraitCase>, CaptureError> {
    let s0 = sc.campaign.variance_scalings_pct[0];
    let mut ranked: Vec<(usize, &SampleOutcome)> =
        camp.ok().filter(|(_, o)| o.scaling_pct == s0).collect();
    if ranked.is_empty() {
        return Ok(Vec::new());
    }
    ranked.sort_by(|a, b| {
        a.1.errors[2]
            .distance_m
            .total_cmp(&b.1.errors[2].distance_m)
            .then(a.0.cmp(&b.0))
    });
    let picks = [
        ("minimum", 0),
        ("median", ranked.len() / 2),
        ("maximum", ranked.len() - 1),
    ];
    let mut plan = base_plan(sc)?;
    plan.phase_rad = nom.phase_rad;
    let pay = payloads(sc, &nom.at_capture);
    let spin = 2.0 * std::f64::consts::PI / sc.system.spin_rate_rad_s;
    let mp = sc.system.payload_masses_kg[0];
    let mut out = Vec::new();
    for (label, k) in picks {
        if monitor.is_cancelled() {
            return Err(CaptureError::Cancelled);
        }
        let (i, o) = ranked[k];
        let t = o.errors[2].t_s;
        let (_, pv) = pay[1].state(t);
        let p = perturbed(sc, &o.deviations);
        let pt = portrait(&plan, &p, t, pv, mp, spin, 2.0 * spin, 1.0)?;
        out.push(PortraitCase {
            label: label.into(),
            index: i,
            error_m: o.errors[2].distance_m,
            portrait: pt,
        });
    }
    Ok(out)
}

/// Warnings about a finished campaign.
pub fn warnings(w: &[Window], c: &Campaign<SampleOutcome>) -> Vec<String> {
    let mut out = Vec::new();
    let failed = c.failed().count();
    if failed > 0 {
        out.push(format!(
            "{failed} sample(s) failed and are left out of the windows (reasons in the JSON)"
        ));
    }
    for x in w {
        if x.at_edge > 0 {
            out.push(format!(
                "{} at {} %: {} sample(s) have their closest approach at the search window's end; \
                 widen search.half_window_s",
                x.definition.label(),
                x.scaling_pct,
                x.at_edge
            ));
        }
    }
    if !c.complete {
        out.push("cancelled: the windows hold the finished samples only".into());
    }
    out
}
