//! One sample's flight: the tether engine run from one orbit before capture to the end of
//! the closest-approach search, with the three capture definitions located on the
//! integrator's dense output.
//!
//! - The tether is built by the tether engine (`tether::Staggered` / `Continuum` /
//!   `BeadSpring` from a `TetherScenario`); its initial state is the engine's uniform-strain
//!   layout (CM at perigee, rigid spin), turned about the CM by the start spin phase.
//! - EOP: the tip at the fixed time `t_c` (interpolated inside the step holding it).
//! - CAP, ORB: local minima of the tip-payload distance d(t) inside `[t_c - w, t_c + w]`,
//!   as roots of g(t) = (r_tip - r_p) . (v_tip - v_p) rising through zero, found by the
//!   shared event locator (`integrate::Locator`: sign checks at the step ends, the root by
//!   `signal::find_root` on the step's interpolant, to `t_tol_s`, the end past the minimum)
//!   on the part of each step inside the window. Of all local minima in the window the
//!   smallest distance wins; when d has no interior minimum the smaller window end is taken
//!   and flagged `at_edge`.

use std::ops::ControlFlow;

use serde::{Deserialize, Serialize};

use crate::integrate::{
    integrate_dense, Direction, Event, EventHit, IntegrateError, IntegratorConfig, KernelPath,
    Locator, Method, Step, Within,
};
use crate::monitor::Monitor;
use crate::simd::Isa;
use crate::tether::{
    BeadSpring, Continuum, EndBody, Environment, FastRk4, ForceModel, InitialShape, InitialState,
    ModelConfig, NotFast, OrbitSpec, Staggered, Stencil, TetherModel, TetherParams,
    TetherProperties, TetherScenario, TetherSystem, DEFAULT_MAX_STEPS,
};

/// Physical parameters of one sample (after the dispersions).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleParams {
    pub ballast_mass_kg: f64,
    pub capture_mass_kg: f64,
    pub length_m: f64,
    pub area_m2: f64,
    pub youngs_modulus_pa: f64,
    pub mass_per_length_kg_m: f64,
}

/// A payload for the closest-approach search.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Payload {
    /// A point fixed in inertial space (CAP).
    Fixed { r: [f64; 3] },
    /// A point mass on a circular orbit in the plane z = 0, prograde: radius, angle at
    /// `t_ref`, mean motion (ORB).
    Circular {
        radius_m: f64,
        angle_at_ref_rad: f64,
        t_ref_s: f64,
        mean_motion_rad_s: f64,
    },
    /// The circular payload delivered off its nominal state (`capture::sources`): the
    /// circular orbit's state at `t - delay_s`, plus `dr_m + dv_m_s (t - t_ref_s)` (the
    /// offset's straight-line drift over the +-226 s search; the gravity gradient bends it
    /// by about n^2 |dr| t^2, under a millimetre for metre offsets).
    CircularShifted {
        radius_m: f64,
        angle_at_ref_rad: f64,
        t_ref_s: f64,
        mean_motion_rad_s: f64,
        dr_m: [f64; 3],
        dv_m_s: [f64; 3],
        delay_s: f64,
    },
}

impl Payload {
    /// Position and velocity at `t`.
    pub fn state(&self, t: f64) -> ([f64; 3], [f64; 3]) {
        match *self {
            Payload::Fixed { r } => (r, [0.0; 3]),
            Payload::Circular {
                radius_m,
                angle_at_ref_rad,
                t_ref_s,
                mean_motion_rad_s,
            } => {
                let a = angle_at_ref_rad + mean_motion_rad_s * (t - t_ref_s);
                let (s, c) = libm::sincos(a);
                let v = radius_m * mean_motion_rad_s;
                ([radius_m * c, radius_m * s, 0.0], [-v * s, v * c, 0.0])
            }
            Payload::CircularShifted {
                radius_m,
                angle_at_ref_rad,
                t_ref_s,
                mean_motion_rad_s,
                dr_m,
                dv_m_s,
                delay_s,
            } => {
                let base = Payload::Circular {
                    radius_m,
                    angle_at_ref_rad,
                    t_ref_s,
                    mean_motion_rad_s,
                };
                let (r, v) = base.state(t - delay_s);
                let dt = t - t_ref_s;
                let mut out = (r, v);
                for k in 0..3 {
                    out.0[k] = r[k] + (dr_m[k] + dv_m_s[k] * dt);
                    out.1[k] = v[k] + dv_m_s[k];
                }
                out
            }
        }
    }
}

/// What one flight needs besides the sample's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct FlightPlan {
    pub formulation: TetherModel,
    pub nodes: usize,
    pub integrator: IntegratorConfig,
    pub mu_m3_s2: f64,
    pub perigee_radius_m: f64,
    pub apogee_radius_m: f64,
    pub spin_rate_rad_s: f64,
    pub initial_strain: f64,
    /// Start spin phase: the layout is turned by this angle about +z about the CM, rad.
    pub phase_rad: f64,
    /// Nominal capture time (EOP), s.
    pub t_capture_s: f64,
    /// Closest-approach search half-width, s (0: EOP only, the run stops at `t_capture_s`).
    pub half_window_s: f64,
    pub t_tol_s: f64,
    /// Payloads searched for (CAP, ORB); empty for a calibration run.
    pub payloads: Vec<Payload>,
    /// Record a coarse series (every `series_every_s`) for phase portraits; 0 = none.
    pub series_every_s: f64,
    /// Record the tether's ends at evenly spaced instants (capture-event kinematics, A 1.2).
    pub track: Option<TrackSpec>,
    /// Fly the orbit before the search window on the tether engine's fused RK4 when the
    /// model allows it (staggered, RK4, no damping); false: the generic path throughout.
    pub fast: bool,
    /// The start state (`capture::start`): which start, what is held fixed, the sample's
    /// ring phase and spin knowledge errors. Default: the report's uniform strain.
    pub start: super::start::StartSpec,
}

/// Instants `from_s + k every_s`, k = 0..count, at which a flight records a [`Snapshot`]
/// (interpolated on the integrator's dense output).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackSpec {
    pub from_s: f64,
    pub every_s: f64,
    pub count: usize,
}

/// The tether at one instant: tip and ballast (end 0) position and velocity, and the CM.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Snapshot {
    pub t_s: f64,
    pub tip_r_m: [f64; 3],
    pub tip_v_m_s: [f64; 3],
    pub ballast_r_m: [f64; 3],
    pub cm_r_m: [f64; 3],
}

/// A closest approach to a payload.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Approach {
    pub at: Snapshot,
    pub payload_r_m: [f64; 3],
    pub payload_v_m_s: [f64; 3],
    pub distance_m: f64,
    /// Local minima of the distance found inside the window.
    pub minima: usize,
    /// No interior minimum: the window end nearer the payload was taken.
    pub at_edge: bool,
}

/// One series point (phase portraits): mean axial strain, its rate, chord angle and its
/// rate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeriesPoint {
    pub t_s: f64,
    pub mean_strain: f64,
    pub mean_strain_rate_per_s: f64,
    pub chord_angle_rad: f64,
    pub chord_rate_rad_s: f64,
}

/// What a flight produces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Flight {
    /// EOP: the tether at `t_capture_s`.
    pub eop: Snapshot,
    /// One closest approach per payload of the plan.
    pub approaches: Vec<Approach>,
    pub steps: u64,
    pub series: Vec<SeriesPoint>,
    /// The plan's track (empty without one).
    pub track: Vec<Snapshot>,
}

/// The tether-engine scenario of one sample (the engine validates it).
pub fn tether_scenario(plan: &FlightPlan, p: &SampleParams) -> TetherScenario {
    TetherScenario {
        name: "capture sample".into(),
        description: "one Monte Carlo sample of a capture-window campaign".into(),
        case: None,
        tether: TetherProperties {
            length_m: p.length_m,
            mass_per_length_kg_m: p.mass_per_length_kg_m,
            youngs_modulus_pa: p.youngs_modulus_pa,
            area_m2: p.area_m2,
            modulus_source: "capture scenario".into(),
            strain_rate_damping_s: 0.0,
            slack: false,
            area_moment_m4: 0.0,
        },
        end_0: EndBody::Mass(p.ballast_mass_kg),
        end_1: EndBody::Mass(p.capture_mass_kg),
        design_nodes: Vec::new(),
        model: ModelConfig {
            formulation: plan.formulation,
            nodes: plan.nodes,
            stencil: Stencil::Three,
        },
        reeling: None,
        environment: Environment::PointEarth {
            mu_m3_s2: plan.mu_m3_s2,
        },
        initial: InitialState {
            shape: InitialShape::UniformStrain {
                strain: plan.initial_strain,
            },
            rotation_rate_rad_s: plan.spin_rate_rad_s,
            orbit: Some(OrbitSpec {
                perigee_radius_m: plan.perigee_radius_m,
                apogee_radius_m: plan.apogee_radius_m,
            }),
        },
        integrator: plan.integrator.clone(),
        duration_s: plan.t_capture_s + plan.half_window_s,
        sample_interval_s: plan.t_capture_s + plan.half_window_s,
        max_strain: 0.05,
        max_steps: DEFAULT_MAX_STEPS,
    }
}

/// Why a flight failed.
#[derive(Debug, thiserror::Error)]
pub enum FlightError {
    /// The monitor asked to stop.
    #[error("cancelled")]
    Cancelled,
    /// The tether state stopped being usable at `t_s`, in `part` (the whole state, the mean
    /// strain): `cause` says what and how to fix it.
    #[error("{cause} at t = {t_s:.1} s ({part})")]
    Diverged {
        t_s: f64,
        part: String,
        cause: String,
    },
    /// The tether engine refused the sample's start state.
    #[error("the sample's start state: {0}")]
    Start(#[from] crate::tether::TetherError),
    /// The integrator failed (other than by a non-finite state, which is `Diverged`).
    #[error("{0}")]
    Integrate(IntegrateError),
    /// The run never reached `what` (the capture time, the search window).
    #[error("the run ended before {what}")]
    NotReached { what: &'static str },
}

impl FlightError {
    pub(super) fn of(e: IntegrateError) -> Self {
        match e {
            IntegrateError::NonFinite { t } => FlightError::Diverged {
                t_s: t,
                part: "the tether state".into(),
                cause: "the state became non-finite (numerical instability: reduce dt_s)".into(),
            },
            e => FlightError::Integrate(e),
        }
    }
}

/// Fly one sample; `monitor` is polled for cancel (the flight then fails with
/// [`FlightError::Cancelled`]).
pub fn fly(
    plan: &FlightPlan,
    p: &SampleParams,
    monitor: &dyn Monitor,
) -> Result<Flight, FlightError> {
    let plan = &super::start::sample_plan(plan, p)?;
    let ts = tether_scenario(plan, p);
    let tp = TetherParams::from_scenario(&ts);
    let g = ts.environment.force();
    match plan.formulation {
        TetherModel::ContinuumStaggered => {
            let m = Staggered::new(&tp, g);
            // The fused RK4 of the tether engine (`tether::FastRk4`) flies the orbit up to
            // the search window; the window itself is on the generic dense output.
            let fast = fused(plan, &m).ok();
            fly_model(plan, &ts, m, fast, monitor)
        }
        TetherModel::BeadSpring => fly_model(plan, &ts, BeadSpring::new(&tp, g), None, monitor),
        _ => fly_model(
            plan,
            &ts,
            Continuum::new(&tp, Stencil::Three, g),
            None,
            monitor,
        ),
    }
}

/// The fused RK4 for the orbit of a plan on `m`, or why not (the one rule [`fly`] and
/// [`kernel_of`] share).
pub(super) fn fused<F: ForceModel>(
    plan: &FlightPlan,
    m: &Staggered<F>,
) -> Result<FastRk4, NotFast> {
    if !plan.fast {
        return Err(NotFast::Requested);
    }
    if plan.integrator.method != Method::Rk4 {
        return Err(NotFast::Method);
    }
    if plan.series_every_s != 0.0 {
        return Err(NotFast::DenseOutput);
    }
    FastRk4::try_new(m)
}

/// Which code paths the flights of a plan take (issue 17 item 5: shown in the run's
/// summary): the orbit up to the search window, on which instruction set, why not fused,
/// and the window's closest-approach search.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FlightKernel {
    /// The orbit from t = 0 to the last grid point before the window.
    pub orbit: KernelPath,
    /// The instruction set of the orbit's kernel.
    pub isa: Isa,
    /// Why the orbit is not on the fused path (`None` when it is).
    pub not_fast: Option<NotFast>,
    /// The search window (dense output and the event locator).
    pub window: KernelPath,
    /// Samples per ensemble on the orbit (1: solo; see `capture::ensemble`).
    pub lanes: usize,
}

/// [`FlightKernel`] of `plan` flying sample `p` (the rule [`fly`] applies).
pub fn kernel_of(plan: &FlightPlan, p: &SampleParams) -> FlightKernel {
    let ts = tether_scenario(plan, p);
    let tp = TetherParams::from_scenario(&ts);
    let fast = match plan.formulation {
        TetherModel::ContinuumStaggered => {
            fused(plan, &Staggered::new(&tp, ts.environment.force()))
        }
        _ => Err(NotFast::Formulation),
    };
    match fast {
        Ok(f) => FlightKernel {
            orbit: KernelPath::Fused,
            isa: f.isa(),
            not_fast: None,
            window: KernelPath::Generic,
            lanes: 1,
        },
        Err(w) => FlightKernel {
            orbit: KernelPath::Generic,
            isa: Isa::baseline(),
            not_fast: Some(w),
            window: KernelPath::Generic,
            lanes: 1,
        },
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// State indices and masses the observer needs (the model itself is borrowed by the
/// integrator).
struct Layout {
    dof: usize,
    n: usize,
    masses: Vec<f64>,
    mass: f64,
    length: f64,
}

impl Layout {
    fn r(&self, y: &[f64], i: usize) -> [f64; 3] {
        let k = i * self.dof;
        [y[k], y[k + 1], y[k + 2]]
    }
    fn v(&self, y: &[f64], i: usize) -> [f64; 3] {
        let k = i * self.dof + 3;
        [y[k], y[k + 1], y[k + 2]]
    }
    fn snapshot(&self, t: f64, y: &[f64]) -> Snapshot {
        let mut cm = [0.0; 3];
        for (i, m) in self.masses.iter().enumerate() {
            let r = self.r(y, i);
            for k in 0..3 {
                cm[k] += m * r[k];
            }
        }
        for c in &mut cm {
            *c /= self.mass;
        }
        Snapshot {
            t_s: t,
            tip_r_m: self.r(y, self.n - 1),
            tip_v_m_s: self.v(y, self.n - 1),
            ballast_r_m: self.r(y, 0),
            cm_r_m: cm,
        }
    }
    /// Mean strain (chord-sum length / L - 1) and its rate; chord angle and its rate.
    fn series(&self, t: f64, y: &[f64]) -> SeriesPoint {
        let mut len = 0.0;
        let mut dlen = 0.0;
        for i in 0..self.n - 1 {
            let d = sub(self.r(y, i + 1), self.r(y, i));
            let dv = sub(self.v(y, i + 1), self.v(y, i));
            let l = dot(d, d).sqrt();
            len += l;
            dlen += dot(d, dv) / l;
        }
        let c = sub(self.r(y, self.n - 1), self.r(y, 0));
        let cv = sub(self.v(y, self.n - 1), self.v(y, 0));
        let c2 = c[0] * c[0] + c[1] * c[1];
        SeriesPoint {
            t_s: t,
            mean_strain: len / self.length - 1.0,
            mean_strain_rate_per_s: dlen / self.length,
            chord_angle_rad: libm::atan2(c[1], c[0]),
            chord_rate_rad_s: (c[0] * cv[1] - c[1] * cv[0]) / c2,
        }
    }
}

/// Per-payload search state.
struct Search {
    payload: Payload,
    best: Option<Approach>,
    minima: usize,
    edge: Option<Approach>,
}

fn approach(lay: &Layout, payload: &Payload, t: f64, y: &[f64], at_edge: bool) -> Approach {
    let at = lay.snapshot(t, y);
    let (pr, pv) = payload.state(t);
    let d = sub(at.tip_r_m, pr);
    Approach {
        distance_m: dot(d, d).sqrt(),
        at,
        payload_r_m: pr,
        payload_v_m_s: pv,
        minima: 0,
        at_edge,
    }
}

fn g_of(lay: &Layout, payload: &Payload, t: f64, y: &[f64]) -> f64 {
    let (pr, pv) = payload.state(t);
    let dr = sub(lay.r(y, lay.n - 1), pr);
    let dv = sub(lay.v(y, lay.n - 1), pv);
    dot(dr, dv)
}

/// The start state of `model` (`capture::start::start_state`: the plan's start, turned by
/// the plan's phase about the CM).
pub(super) fn start_state<S: TetherSystem>(
    plan: &FlightPlan,
    ts: &TetherScenario,
    model: &S,
) -> Result<Vec<f64>, FlightError> {
    super::start::start_state(plan, ts, model)
}

fn layout_of<S: TetherSystem>(model: &S) -> Layout {
    let masses = model.node_masses().to_vec();
    Layout {
        dof: model.dof_per_node(),
        n: model.nodes(),
        mass: masses.iter().sum(),
        masses,
        length: model.length(),
    }
}

/// The flight. With `fast`, the orbit up to the last grid point a step before the search
/// window runs on the fused RK4 (same operations per step as the generic RK4; the generic
/// path then continues from that grid point, so step times agree with a single generic run
/// to round-off, t_k + j dt against (k + j) dt); its divergence check is the fused path's
/// non-finite check, the mean-strain check starts with the generic part.
impl Search {
    /// One empty search per payload of the plan.
    fn per_payload(plan: &FlightPlan) -> Vec<Search> {
        plan.payloads
            .iter()
            .map(|p| Search {
                payload: *p,
                best: None,
                minima: 0,
                edge: None,
            })
            .collect()
    }
}

fn fly_model<S: TetherSystem>(
    plan: &FlightPlan,
    ts: &TetherScenario,
    model: S,
    fast: Option<FastRk4>,
    monitor: &dyn Monitor,
) -> Result<Flight, FlightError> {
    let mut y = start_state(plan, ts, &model)?;
    let (fast_steps, t_start) = match fast {
        Some(f) => fly_fast(plan, f, &mut y, monitor)?,
        None => (0, 0.0),
    };
    fly_window(plan, ts, model, y, fast_steps, t_start, monitor)
}

/// The flight on from state `y` at `t_start` (after `fast_steps` fused steps) on the
/// generic path, through the search window: what [`fly_model`] does after [`fly_fast`]
/// (the ensemble lanes continue here too, `capture::ensemble`).
pub(super) fn fly_window<S: TetherSystem>(
    plan: &FlightPlan,
    ts: &TetherScenario,
    mut model: S,
    mut y: Vec<f64>,
    fast_steps: u64,
    t_start: f64,
    monitor: &dyn Monitor,
) -> Result<Flight, FlightError> {
    let lay = layout_of(&model);
    let tc = plan.t_capture_s;
    let w = plan.half_window_s;
    let (lo, hi) = (tc - w, tc + w);
    let t_end = tc + w;
    let mut eop: Option<Snapshot> = None;
    let mut searches = Search::per_payload(plan);
    let mut buf = vec![0.0; y.len()];
    let mut steps = fast_steps;
    let mut series = Vec::new();
    let mut next_series = 0.0;
    let mut track = Vec::new();
    let max_strain = ts.max_strain;
    let mut failure: Option<FlightError> = None;
    // Closest approaches: g_k = (r_tip - r_p,k) . (v_tip - v_p,k) rising through zero (a
    // local minimum of the distance to payload k), on the part of each step in [lo, hi].
    let minima = plan
        .payloads
        .iter()
        .map(|_| Event::new(Direction::Rising, plan.t_tol_s))
        .collect();
    let mut locator = Locator::new(minima, 1, y.len());
    let mut g_all = |t: f64, y: &[f64], out: &mut [f64]| {
        for (o, sr) in out.iter_mut().zip(&plan.payloads) {
            *o = g_of(&lay, sr, t, y);
        }
    };
    let mut in_window = false;
    let mut hits: Vec<EventHit> = Vec::new();
    // The adaptive methods' step budget (`budget.rs`): a clear stop, not a run without end.
    let step_cap = plan
        .integrator
        .method
        .is_adaptive()
        .then(|| super::budget::adaptive_step_cap(plan.nodes));
    let mut obs = |st: &Step| -> ControlFlow<()> {
        steps += 1;
        if step_cap.is_some_and(|cap| steps > cap) {
            failure = Some(FlightError::Diverged {
                t_s: st.t,
                part: "step budget".into(),
                cause: format!(
                    "the adaptive integrator reached its budget of {} steps per flight \
                     ({} nodes); loosen rtol/atol or raise dt_min_s",
                    steps - 1,
                    plan.nodes
                ),
            });
            return ControlFlow::Break(());
        }
        if steps.is_multiple_of(512) && monitor.is_cancelled() {
            failure = Some(FlightError::Cancelled);
            return ControlFlow::Break(());
        }
        if steps.is_multiple_of(64) || st.t >= lo {
            let p = lay.series(st.t, st.y);
            if !p.mean_strain.is_finite() || p.mean_strain.abs() > max_strain {
                failure = Some(FlightError::Diverged {
                    t_s: st.t,
                    part: "mean strain".into(),
                    cause: format!(
                        "mean strain {:e} (limit {max_strain}): the run diverged; reduce dt_s \
                         or check the stability estimate",
                        p.mean_strain
                    ),
                });
                return ControlFlow::Break(());
            }
        }
        if plan.series_every_s > 0.0 {
            while next_series <= st.t {
                st.interpolate(next_series.max(st.t_prev), &mut buf);
                series.push(lay.series(next_series, &buf));
                next_series += plan.series_every_s;
            }
        }
        if let Some(tr) = plan.track {
            while track.len() < tr.count {
                let t = tr.from_s + track.len() as f64 * tr.every_s;
                if t > st.t {
                    break;
                }
                st.interpolate(t.max(st.t_prev), &mut buf);
                track.push(lay.snapshot(t, &buf));
            }
        }
        if st.t_prev < tc && st.t >= tc {
            st.interpolate(tc, &mut buf);
            eop = Some(lay.snapshot(tc, &buf));
        }
        if st.t < lo || st.t_prev > hi || searches.is_empty() {
            return ControlFlow::Continue(());
        }
        let (t0, t1) = (lo.max(st.t_prev), hi.min(st.t));
        if !in_window {
            // First step reaching the window: start at the window's start.
            in_window = true;
            st.interpolate(t0, &mut buf);
            locator.start(t0, &buf, &mut g_all);
            for sr in searches.iter_mut() {
                sr.edge = Some(approach(&lay, &sr.payload, t0, &buf, true));
            }
        }
        let part = Within { step: st, t0, t1 };
        hits.clear();
        if let Err(e) = locator.step(&part, &mut g_all, &mut hits) {
            failure = Some(FlightError::Integrate(e));
            return ControlFlow::Break(());
        }
        for h in &hits {
            let sr = &mut searches[h.event];
            let a = approach(&lay, &sr.payload, h.t, &h.y, false);
            sr.minima += 1;
            if sr.best.as_ref().is_none_or(|b| a.distance_m < b.distance_m) {
                sr.best = Some(a);
            }
        }
        if t1 == hi {
            st.interpolate(t1, &mut buf);
            for sr in searches.iter_mut() {
                let e = approach(&lay, &sr.payload, t1, &buf, true);
                if sr.edge.as_ref().is_none_or(|b| e.distance_m < b.distance_m) {
                    sr.edge = Some(e);
                }
            }
        }
        ControlFlow::Continue(())
    };
    let res = integrate_dense(
        &mut model,
        &plan.integrator,
        t_start,
        &mut y,
        t_end,
        &mut obs,
    );
    if let Some(f) = failure {
        return Err(f);
    }
    res.map_err(FlightError::of)?;
    let eop = eop.ok_or(FlightError::NotReached {
        what: "the capture time",
    })?;
    Ok(Flight {
        eop,
        approaches: closest_approaches(searches)?,
        steps,
        series,
        track,
    })
}

/// The orbit up to the last grid point a step before the search window (`lo`) on the fused
/// RK4, from t = 0; returns its steps and the time reached (0 steps at t = 0 when the window
/// starts within two steps).
fn fly_fast(
    plan: &FlightPlan,
    mut f: FastRk4,
    y: &mut [f64],
    monitor: &dyn Monitor,
) -> Result<(u64, f64), FlightError> {
    let Some(t_switch) = switch_time(plan) else {
        return Ok((0, 0.0));
    };
    let mut polls = 0u64;
    let mut cancelled = false;
    let r = f.integrate::<()>(&plan.integrator, 0.0, y, t_switch, &mut |_, _| {
        polls += 1;
        if polls.is_multiple_of(512) && monitor.is_cancelled() {
            cancelled = true;
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    });
    if cancelled {
        return Err(FlightError::Cancelled);
    }
    let (st, t) = r.map_err(FlightError::of)?;
    Ok((st.steps, t))
}

/// The last grid point a step before the search window, where the fused orbit hands over
/// to the window's generic path; `None` when the window starts within two steps.
pub(super) fn switch_time(plan: &FlightPlan) -> Option<f64> {
    let dt = plan.integrator.dt_s;
    let lo = plan.t_capture_s - plan.half_window_s;
    let k_switch = ((lo - dt) / dt).floor();
    (k_switch >= 1.0).then_some(k_switch * dt)
}

/// Per payload, the smallest distance among the interior minima and the window's ends (an
/// end flagged `at_edge`), with the count of minima.
fn closest_approaches(searches: Vec<Search>) -> Result<Vec<Approach>, FlightError> {
    let mut approaches = Vec::new();
    for sr in searches {
        let a = match (sr.best, sr.edge) {
            (Some(mut b), Some(e)) => {
                b.minima = sr.minima;
                if e.distance_m < b.distance_m {
                    Approach {
                        minima: sr.minima,
                        ..e
                    }
                } else {
                    b
                }
            }
            (Some(mut b), None) => {
                b.minima = sr.minima;
                b
            }
            (None, Some(e)) => e,
            (None, None) => {
                return Err(FlightError::NotReached {
                    what: "the closest-approach window",
                })
            }
        };
        approaches.push(a);
    }
    Ok(approaches)
}

/// Phase portraits around a capture (Figs. 4-6): the flight to `t_capture_s`, where the
/// payload (`payload_mass_kg`, velocity `payload_v_m_s`) is attached to the tip with
/// momentum conserved (the tip node's mass grows by the payload's), then `after_s` more.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Portrait {
    pub t_capture_s: f64,
    pub payload_mass_kg: f64,
    /// Tip velocity change at the attachment, m/s.
    pub tip_dv_m_s: f64,
    /// Series from `t_capture_s - before_s` to the capture, and after it.
    pub before: Vec<SeriesPoint>,
    pub after: Vec<SeriesPoint>,
}

/// Fly a sample to `t_capture_s`, attach the payload, fly on (see [`Portrait`]).
#[allow(clippy::too_many_arguments)]
pub fn portrait(
    plan: &FlightPlan,
    p: &SampleParams,
    t_capture_s: f64,
    payload_v_m_s: [f64; 3],
    payload_mass_kg: f64,
    before_s: f64,
    after_s: f64,
    every_s: f64,
) -> Result<Portrait, FlightError> {
    let plan = &super::start::sample_plan(plan, p)?;
    let ts = tether_scenario(plan, p);
    let mut heavy = ts.clone();
    heavy.end_1 = EndBody::Mass(p.capture_mass_kg + payload_mass_kg);
    let (tp, tq) = (
        TetherParams::from_scenario(&ts),
        TetherParams::from_scenario(&heavy),
    );
    let g = ts.environment.force();
    let args = (
        t_capture_s,
        payload_v_m_s,
        payload_mass_kg,
        before_s,
        after_s,
        every_s,
    );
    match plan.formulation {
        TetherModel::ContinuumStaggered => portrait_model(
            plan,
            &ts,
            Staggered::new(&tp, g),
            Staggered::new(&tq, g),
            args,
        ),
        TetherModel::BeadSpring => portrait_model(
            plan,
            &ts,
            BeadSpring::new(&tp, g),
            BeadSpring::new(&tq, g),
            args,
        ),
        _ => portrait_model(
            plan,
            &ts,
            Continuum::new(&tp, Stencil::Three, g),
            Continuum::new(&tq, Stencil::Three, g),
            args,
        ),
    }
}

fn portrait_model<S: TetherSystem>(
    plan: &FlightPlan,
    ts: &TetherScenario,
    mut light: S,
    mut heavy: S,
    (tc, pv, mp, before_s, after_s, every_s): (f64, [f64; 3], f64, f64, f64, f64),
) -> Result<Portrait, FlightError> {
    let mut y = start_state(plan, ts, &light)?;
    let lay = layout_of(&light);
    let mut buf = vec![0.0; y.len()];
    let record = |from: f64,
                  to: f64,
                  out: &mut Vec<SeriesPoint>,
                  next: &mut f64,
                  st: &Step,
                  buf: &mut [f64],
                  lay: &Layout| {
        while *next <= st.t && *next <= to {
            if *next >= from {
                st.interpolate(next.max(st.t_prev), buf);
                out.push(lay.series(*next, buf));
            }
            *next += every_s;
        }
    };
    let mut before = Vec::new();
    let start = (tc - before_s).max(0.0);
    let mut next = start;
    let fail = FlightError::of;
    integrate_dense(
        &mut light,
        &plan.integrator,
        0.0,
        &mut y,
        tc,
        &mut |st: &Step| {
            record(start, tc, &mut before, &mut next, st, &mut buf, &lay);
            ControlFlow::Continue(())
        },
    )
    .map_err(fail)?;
    // Attach: m_tip v_tip + m_p v_p = (m_tip + m_p) v'.
    let heavy_lay = layout_of(&heavy);
    let k = (lay.n - 1) * lay.dof + 3;
    let (m0, m1) = (lay.masses[lay.n - 1], heavy_lay.masses[lay.n - 1]);
    let mut dv2 = 0.0;
    for j in 0..3 {
        let v = (m0 * y[k + j] + (m1 - m0) * pv[j]) / m1;
        dv2 += (v - y[k + j]) * (v - y[k + j]);
        y[k + j] = v;
    }
    let mut after = Vec::new();
    let mut next = tc;
    integrate_dense(
        &mut heavy,
        &plan.integrator,
        tc,
        &mut y,
        tc + after_s,
        &mut |st: &Step| {
            record(
                tc,
                tc + after_s,
                &mut after,
                &mut next,
                st,
                &mut buf,
                &heavy_lay,
            );
            ControlFlow::Continue(())
        },
    )
    .map_err(fail)?;
    Ok(Portrait {
        t_capture_s: tc,
        payload_mass_kg: mp,
        tip_dv_m_s: dv2.sqrt(),
        before,
        after,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circular_payload_moves_at_circular_speed() {
        let mu: f64 = 3.986e14;
        let r: f64 = 6_694_275.739;
        let n = (mu / (r * r * r)).sqrt();
        let p = Payload::Circular {
            radius_m: r,
            angle_at_ref_rad: 0.3,
            t_ref_s: 100.0,
            mean_motion_rad_s: n,
        };
        let (x, v) = p.state(100.0);
        assert!((x[0] - r * libm::cos(0.3f64)).abs() < 1e-6);
        // Table 2's Vp = 7716.44186 m/s needs mu = 3.9860044e14; with 3.986e14 it is
        // 7716.4393 (the relative difference sqrt(1.1e-6) = 5.5e-7 of the tether's kepler docs).
        let speed = dot(v, v).sqrt();
        assert!((speed - (mu / r).sqrt()).abs() < 1e-9, "{speed}");
    }
}
