//! One shot: launch, flight, trigger, release, closing, impacts and the settled hang, over the
//! DAQ's record (report A 5.8.1), with the accelerometer record, the impact events, the
//! outcome and the five stages.
//!
//! Timeline (t = 0 at the launch command, as the LABVIEW program's delay): the launcher's
//! valves open after `valve_delay_s` (+ the launch timing error), the platform accelerates the
//! payload uniformly over `stroke_m` and the payload separates at the top with its launch
//! errors; it then flies free. The trap hangs open at rest until the payload comes within
//! 10 cm of it or the solenoids release it.
//!
//! Integration: the shared adaptive RKF45 ([`crate::integrate`]) over segments. Segment ends
//! fall on every discontinuity in time (release, the ranger's measurement instants), so the
//! integrator never steps across one; while payload and trap are apart, a segment lasts at
//! most the time the payload needs to close the gap (conservative advancement), and in
//! contact range the largest step is held to a quarter of the thinnest contact over the
//! fastest relative speed, so no contact can be stepped over. In contact range the shared
//! event location (`integrate_events`) finds every pair's contact onset (gap falling through
//! zero) and release (rising), and the plates' interlock (terminal: the latch engages exactly
//! there), as roots on the method's dense output to [`EVENT_T_TOL_S`]; these are the "impact
//! times". In the quiet hang (1 s after release, 0.5 s after the last onset) events are off
//! and an onset is located between accepted steps by the cubic Hermite interpolant of the gap
//! and its rate (O(h⁴); [`Impact::onset_event`] says which).
//!
//! A shot the integrator cannot finish (step size collapsing, or more than `max_steps`
//! accepted steps: chatter) stops with the time and the cause in [`ShotResult::failure`]; it
//! never hangs and never panics a campaign.

use std::ops::ControlFlow;

use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

use super::model::{
    initial_state, payload_capsule, rot, trap_capsule, Mode, Model, Params, PayloadPart, Probe,
    TrapPart, N_PAIRS, N_STATE, N_TRAP_PARTS, PAYLOAD_PARTS, PQ, PR, PV, PW, S, SD, TRAP_PARTS, W,
};
use super::ranger::{range_of, voltage, FiringRule};
use super::scenario::{QuadTrapScenario, SensorLayout, ShotErrors, Trigger};
use super::sensors::{Daq, PeakTracker, Record};
use super::stages::{detect, StageMarks, StageThresholds};
use crate::integrate::{
    integrate, integrate_events, Direction, Event, EventSet, IntegrateError, IntegratorConfig,
    Method, Step,
};
use crate::monitor::Monitor;
use crate::rng::Rng;

use crate::units::STANDARD_GRAVITY_M_S2 as G0;

/// The drawn launch errors and trigger error of one shot.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShotDraw {
    pub offset_x_m: f64,
    pub offset_y_m: f64,
    pub velocity_x_m_s: f64,
    pub velocity_y_m_s: f64,
    pub speed_error_m_s: f64,
    pub tilt_x_deg: f64,
    pub tilt_y_deg: f64,
    pub tilt_rate_x_deg_s: f64,
    pub tilt_rate_y_deg_s: f64,
    pub timing_s: f64,
    /// Fixed/tuned delays: the delay's offset from its mean, s.
    pub trigger_error_s: f64,
    /// Seed of the sensor noise and the ranger phase.
    pub seed: u64,
}

impl ShotDraw {
    /// One shot's errors drawn from the launch distributions (a fixed order of draws).
    pub fn draw(s: &QuadTrapScenario, rng: &mut Rng) -> Self {
        let l = &s.launch;
        let trig = match &s.trigger {
            Trigger::FixedDelay { delay_s } => delay_s.sample(rng) - delay_s.mean(),
            Trigger::TunedDelay { offset_s } => offset_s.sample(rng) - offset_s.mean(),
            Trigger::Ranger(_) => 0.0,
        };
        Self {
            offset_x_m: l.offset_x_m.sample(rng),
            offset_y_m: l.offset_y_m.sample(rng),
            velocity_x_m_s: l.velocity_x_m_s.sample(rng),
            velocity_y_m_s: l.velocity_y_m_s.sample(rng),
            speed_error_m_s: l.speed_error_m_s.sample(rng),
            tilt_x_deg: l.tilt_x_deg.sample(rng),
            tilt_y_deg: l.tilt_y_deg.sample(rng),
            tilt_rate_x_deg_s: l.tilt_rate_x_deg_s.sample(rng),
            tilt_rate_y_deg_s: l.tilt_rate_y_deg_s.sample(rng),
            timing_s: l.timing_s.sample(rng),
            trigger_error_s: trig,
            seed: rng.next_u64(),
        }
    }

    /// The errors given (unset fields at the distributions' means).
    pub fn from_errors(s: &QuadTrapScenario, e: &ShotErrors) -> Self {
        let l = &s.launch;
        Self {
            offset_x_m: e.offset_x_m.unwrap_or(l.offset_x_m.mean()),
            offset_y_m: e.offset_y_m.unwrap_or(l.offset_y_m.mean()),
            velocity_x_m_s: e.velocity_x_m_s.unwrap_or(l.velocity_x_m_s.mean()),
            velocity_y_m_s: e.velocity_y_m_s.unwrap_or(l.velocity_y_m_s.mean()),
            speed_error_m_s: e.speed_error_m_s.unwrap_or(l.speed_error_m_s.mean()),
            tilt_x_deg: e.tilt_x_deg.unwrap_or(l.tilt_x_deg.mean()),
            tilt_y_deg: e.tilt_y_deg.unwrap_or(l.tilt_y_deg.mean()),
            tilt_rate_x_deg_s: e.tilt_rate_x_deg_s.unwrap_or(l.tilt_rate_x_deg_s.mean()),
            tilt_rate_y_deg_s: e.tilt_rate_y_deg_s.unwrap_or(l.tilt_rate_y_deg_s.mean()),
            timing_s: e.timing_s.unwrap_or(l.timing_s.mean()),
            trigger_error_s: e.trigger_error_s.unwrap_or(0.0),
            seed: e.seed,
        }
    }
}

/// What to keep and show of a shot.
#[derive(Clone, Debug)]
pub struct ShotOptions {
    /// Keep the sampled record in the result.
    pub keep_record: bool,
    /// Emit a [`ShotFrame`] every this many seconds of simulated time (None: no frames).
    pub frame_dt_s: Option<f64>,
    /// Multiplies rtol and atol (1 = the scenario's; 0.5 for the convergence check).
    pub tolerance_scale: f64,
    /// End of the simulated time, s (None: the DAQ record).
    pub t_end_s: Option<f64>,
    /// Overrides the trigger: release exactly at this time, s (acceptance maps).
    pub release_at_s: Option<f64>,
    /// Sensor noise off (acceptance maps and convergence checks).
    pub noiseless: bool,
    /// The scenario's ideal release time ([`ideal_release`]), when the caller has it (a
    /// campaign computes it once, not per shot).
    pub ideal_release_s: Option<f64>,
}

impl Default for ShotOptions {
    fn default() -> Self {
        Self {
            keep_record: true,
            frame_dt_s: None,
            tolerance_scale: 1.0,
            t_end_s: None,
            release_at_s: None,
            noiseless: false,
            ideal_release_s: None,
        }
    }
}

/// The launch geometry and timing of a scenario (no errors).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Launch {
    /// Depth of the block plane below the attachment point, hanging open, m.
    pub hang_depth_m: f64,
    /// Wire tension hanging open, N.
    pub hang_tension_n: f64,
    /// Release angle of the wires from the vertical, deg.
    pub release_angle_deg: f64,
    /// Lab z of the upper plate level (open, and closed), and of the launch pad (payload base at
    /// separation), m.
    pub z_plates_m: f64,
    pub z_plates_closed_m: f64,
    pub z_pad_m: f64,
    /// Nominal separation speed, m/s.
    pub speed_m_s: f64,
    /// Launcher acceleration over the stroke, m/s².
    pub stroke_accel_m_s2: f64,
    /// Nominal separation time and time of the knob's apex, s from the launch command.
    pub t_separation_s: f64,
    pub t_apex_s: f64,
    /// Upward speed of the knob at the closed plate level, m/s.
    pub arrival_speed_m_s: f64,
    /// Time the knob spends above the closed plate level, s.
    pub time_above_plates_s: f64,
}

/// Launch set-up for a scenario (closed forms with quadratic drag, vertical motion).
pub fn launch(s: &QuadTrapScenario) -> Launch {
    let p = Params::from_scenario(s);
    let (h, t_hang) = super::model::hanging_equilibrium(&p);
    let r = p.a_open * std::f64::consts::SQRT_2;
    let z_plates = -h + p.z_plate[0];
    let (h_closed, _) = super::model::hanging_equilibrium_at(&p, p.a_min);
    let z_plates_closed = -h_closed + p.z_plate[0];
    let z_pad = z_plates - s.launch.trap_height_m;
    let knob0 = z_pad + s.payload.height_m + s.payload.boom_length_m;
    let rise = (z_plates_closed + s.launch.apex_above_plates_m - knob0).max(0.0);
    let g = p.g;
    let (m, k) = (p.m_pay, p.drag_k);
    let v0 = if k > 0.0 {
        ((m * g / k) * ((2.0 * k * rise / m).exp() - 1.0)).sqrt()
    } else {
        (2.0 * g * rise).sqrt()
    };
    let t_up = if k > 0.0 {
        (m / (g * k)).sqrt() * (v0 * (k / (m * g)).sqrt()).atan()
    } else {
        v0 / g
    };
    let stroke_a = v0 * v0 / (2.0 * s.launch.stroke_m);
    let t_stroke = if v0 > 0.0 {
        2.0 * s.launch.stroke_m / v0
    } else {
        0.0
    };
    let t_sep = s.launch.valve_delay_s + s.launch.timing_s.mean() + t_stroke;
    let apex = s.launch.apex_above_plates_m.max(0.0);
    Launch {
        hang_depth_m: h,
        hang_tension_n: t_hang,
        release_angle_deg: (r / p.wire_len).min(1.0).asin().to_degrees(),
        z_plates_m: z_plates,
        z_plates_closed_m: z_plates_closed,
        z_pad_m: z_pad,
        speed_m_s: v0,
        stroke_accel_m_s2: stroke_a,
        t_separation_s: t_sep,
        t_apex_s: t_sep + t_up,
        arrival_speed_m_s: (2.0 * g * apex).sqrt(),
        time_above_plates_s: 2.0 * (2.0 * apex / g).sqrt(),
    }
}

/// One contact event: a run of contact of the boom, knob or body with one trap part, with
/// gaps of less than 20 ms merged (chatter within one hit).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Impact {
    pub t_s: f64,
    pub t_end_s: f64,
    /// "bar 3", "plate 1", "node 2" (a bearing tube).
    pub trap_part: String,
    pub payload_part: String,
    /// Normal approach speed at first touch, m/s.
    pub speed_m_s: f64,
    pub peak_force_n: f64,
    /// The onset (`t_s`) was located as an event on the integrator's dense output (else on
    /// the cubic Hermite interpolant of the gap between two steps: quiet phases).
    pub onset_event: bool,
    /// The release (`t_end_s`) was located as an event (else: the last step in contact).
    pub release_event: bool,
    /// Pair index (payload part x trap parts + trap part).
    #[serde(skip)]
    pub pair: usize,
}

/// Why a shot ended as it did.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Outcome {
    /// The boom ends in the closed plates with the knob resting on them.
    Captured,
    /// The knob never rose above the plates.
    NotReached,
    /// The trap closed before the knob came up through it (it closed on nothing).
    ClosedEarly,
    /// The knob rose above the plates and fell back through before the trap closed.
    ClosedLate,
    /// The trap closed with the knob above it but the boom outside the closed plates.
    PushedOut,
    /// Held at closure, lost afterwards.
    LostAfterClosure,
    /// The integrator could not finish (see `failure`).
    Unfinished,
}

impl Outcome {
    pub fn label(self) -> &'static str {
        match self {
            Outcome::Captured => "captured",
            Outcome::NotReached => "not reached",
            Outcome::ClosedEarly => "closed early (on nothing)",
            Outcome::ClosedLate => "closed late (fell through)",
            Outcome::PushedOut => "pushed out",
            Outcome::LostAfterClosure => "lost after closure",
            Outcome::Unfinished => "unfinished",
        }
    }
    pub const ALL: [Outcome; 7] = [
        Outcome::Captured,
        Outcome::NotReached,
        Outcome::ClosedEarly,
        Outcome::ClosedLate,
        Outcome::PushedOut,
        Outcome::LostAfterClosure,
        Outcome::Unfinished,
    ];
}

/// A shot the integrator could not finish.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShotFailure {
    pub t_s: f64,
    pub cause: String,
}

/// Peak readings over a set of time windows, g: nodes (the node channels present) and
/// payload (the payload channels present), true (continuous) and as the DAQ sampled them.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PeakSet {
    pub node_true_g: f64,
    pub node_sampled_g: f64,
    pub payload_true_g: f64,
    pub payload_sampled_g: f64,
    /// Time of the true node peak, s (NaN: no window).
    pub t_node_s: f64,
    /// What acts on the trap at the accepted step nearest the true node peak.
    pub cause: Option<PeakCause>,
}

/// The forces acting on the trap at one accepted step: what makes a peak. Each force source
/// with its penetration (m) and penetration rate (m/s, > 0 closing).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct CauseSample {
    /// Largest payload-trap normal force and its pair.
    pub contact_n: f64,
    pub contact_pair: usize,
    pub contact_pen_m: f64,
    pub contact_rate_m_s: f64,
    /// Bending moment of that contact's force about the boom's root, N m (0 for the body).
    pub contact_moment_n_m: f64,
    /// Distance of that contact from the boom's root along the boom, m (0 for the body).
    pub contact_arm_m: f64,
    /// End fittings (sum of forces; the deepest one's penetration and rate).
    pub fitting_n: f64,
    pub fitting_pen_m: f64,
    pub fitting_rate_m_s: f64,
    /// Plate interlock and its latch.
    pub interlock_n: f64,
    pub interlock_pen_m: f64,
    pub interlock_rate_m_s: f64,
    /// Largest wire tension, N.
    pub wire_n: f64,
}

/// The node peak of a window and what made it.
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct PeakCause {
    /// Time of the step used, s, and the largest node reading there, g.
    pub t_s: f64,
    pub node_g: f64,
    /// The largest force source there: "boom contact (<trap part>)", "end fitting",
    /// "interlock", "wire".
    pub source: String,
    pub sample: CauseSample,
}

impl PeakCause {
    fn of(t: f64, node_g: f64, c: &CauseSample) -> Self {
        let cand = [
            (c.contact_n, "boom contact"),
            (c.fitting_n, "end fitting"),
            (c.interlock_n, "interlock"),
            (c.wire_n, "wire"),
        ];
        let (_, name) = cand
            .iter()
            .fold((0.0, "none"), |m, &(f, n)| if f > m.0 { (f, n) } else { m });
        let source = if name == "boom contact" {
            let part = TRAP_PARTS[c.contact_pair % N_TRAP_PARTS].short();
            let ppart = PAYLOAD_PARTS[c.contact_pair / N_TRAP_PARTS].name();
            format!("{ppart} on {part}")
        } else {
            name.to_string()
        };
        Self {
            t_s: t,
            node_g,
            source,
            sample: *c,
        }
    }
}

/// Peak readings, g: per channel (the nine of [`super::sensors::CHANNELS`]), and split by
/// what caused them: the boom's hits on the open or closing trap (`impacts`, the report's
/// "impact events ... up to 6-7 g"), the plates' interlock (`closure`), and the knob landing
/// on the closed plates (`landing`).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Peaks {
    pub impacts: PeakSet,
    pub closure: PeakSet,
    pub landing: PeakSet,
    /// The whole record's node peak (after release) and what made it.
    pub record_cause: Option<PeakCause>,
    /// Of the continuous specific force (true peaks, nodes after release, payload after
    /// separation).
    pub true_g: [f64; 9],
    /// Time of each true peak, s.
    pub true_t_s: [f64; 9],
    /// Of the DAQ record (filtered, sampled, with noise), over the same spans.
    pub sampled_g: [f64; 9],
}

impl Peaks {
    /// Largest true |reading| over the node channels present.
    pub fn node_true(&self, present: &[usize]) -> f64 {
        present
            .iter()
            .filter(|&&c| c < 6)
            .map(|&c| self.true_g[c])
            .fold(0.0, f64::max)
    }
    pub fn node_sampled(&self, present: &[usize]) -> f64 {
        present
            .iter()
            .filter(|&&c| c < 6)
            .map(|&c| self.sampled_g[c])
            .fold(0.0, f64::max)
    }
    pub fn payload_true(&self, present: &[usize]) -> f64 {
        present
            .iter()
            .filter(|&&c| c >= 6)
            .map(|&c| self.true_g[c])
            .fold(0.0, f64::max)
    }
    pub fn payload_sampled(&self, present: &[usize]) -> f64 {
        present
            .iter()
            .filter(|&&c| c >= 6)
            .map(|&c| self.sampled_g[c])
            .fold(0.0, f64::max)
    }
}

/// The model's own event times (truth, for comparison with the trace-detected stages).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Truth {
    pub t_separation_s: f64,
    pub t_trigger_s: Option<f64>,
    pub t_release_s: Option<f64>,
    /// First time the knob rose above the plates, and its apex.
    pub t_knob_up_s: Option<f64>,
    pub knob_apex_above_plates_m: f64,
    /// Interlock reached on both sides (fully closed).
    pub t_closed_s: Option<f64>,
    /// At closure: knob above the plates, boom inside the closed square.
    pub closed_with_knob_above: bool,
    pub closed_with_boom_inside: bool,
    pub t_landed_s: Option<f64>,
    /// The payload body touched the trap.
    pub body_strike: bool,
    /// Boom offset from the trap axis where it crosses the plates at first knob-up, m.
    pub boom_offset_at_plates_m: Option<(f64, f64)>,
    /// Largest bending moment at the boom's root from the contact forces on boom and knob,
    /// N m, its time, and whether it passed the boom's yield moment.
    pub max_boom_moment_n_m: f64,
    pub t_max_boom_moment_s: f64,
    pub boom_yielded: bool,
    /// Largest wire tension and whether a wire went slack after release.
    pub max_wire_tension_n: f64,
    pub wire_slack_after_release: bool,
}

/// Integrator work for one shot.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Work {
    pub steps: u64,
    pub rejected: u64,
    pub rhs_evals: u64,
    pub segments: u64,
    /// Zero crossings located by the shared event location (contact onsets and releases,
    /// the interlock).
    pub events: u64,
    /// Accepted steps in each second of simulated time (where the work goes).
    pub steps_per_second: Vec<u32>,
}

/// The ranger's readings and firing (ACCS shots).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct RangerLog {
    /// (time of the reading, true range, volts read, MCU range).
    pub readings: Vec<(f64, f64, f64, Option<f64>)>,
    pub fired_at_s: Option<f64>,
}

/// Everything about one shot.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShotResult {
    pub draw: ShotDraw,
    pub outcome: Outcome,
    pub truth: Truth,
    pub impacts: Vec<Impact>,
    pub peaks: Peaks,
    /// Stages found on the sampled traces.
    pub stages: StageMarks,
    pub ranger: Option<RangerLog>,
    pub work: Work,
    pub failure: Option<ShotFailure>,
    /// The sampled record (single shots; dropped in campaigns).
    pub record: Option<Record>,
    /// The DAQ channels the layout has.
    pub present: Vec<usize>,
    /// The boom's yield and fully plastic root moments, N m (σ_y π d³/32, σ_y d³/6).
    pub boom_m_yield: f64,
    pub boom_m_plastic: f64,
    pub boom_ei: f64,
    pub cancelled: bool,
    /// The state at the end (model layout, [`super::model::N_STATE`] values) and the mode.
    #[serde(skip)]
    pub final_state: Vec<f64>,
    #[serde(skip)]
    pub final_mode: Option<Mode>,
}

impl ShotResult {
    pub fn captured(&self) -> bool {
        self.outcome == Outcome::Captured
    }
    pub fn first_impact(&self) -> Option<&Impact> {
        self.impacts.first()
    }
    pub fn second_impact(&self) -> Option<&Impact> {
        self.impacts.get(1)
    }
}

/// A snapshot of the mechanism for animation and recording (lab frame, m; z up; the
/// attachment point at the origin).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ShotFrame {
    pub t_s: f64,
    /// Block centres, nodes 1..4.
    pub blocks: [[f64; 3]; 4],
    /// Bar end points, bars 1..4.
    pub bars: [[[f64; 3]; 2]; 4],
    /// Plates: (x-flank point, notch, y-flank point), nodes 1..4.
    pub plates: [[[f64; 3]; 3]; 4],
    /// Payload: base centre, top centre, knob centre.
    pub payload_base: [f64; 3],
    pub payload_top: [f64; 3],
    pub knob: [f64; 3],
    pub payload_radius_m: f64,
    pub knob_radius_m: f64,
    /// Contact points and forces on the payload, N.
    pub contacts: Vec<([f64; 3], [f64; 3])>,
    /// The nine accelerometer channels (true specific force), g.
    pub accel_g: [f64; 9],
    /// Half-sides, m.
    pub a_m: f64,
    pub b_m: f64,
    pub released: bool,
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Build a frame from a state and its probe.
pub fn frame_of(p: &Params, t: f64, y: &[f64], pb: &Probe, released: bool) -> ShotFrame {
    let o = Vector3::new(y[0], y[1], y[2]);
    let r = rot(&y[3..7]);
    let s = &y[S..S + 6];
    let mut blocks = [[0.0; 3]; 4];
    for (k, b) in blocks.iter_mut().enumerate() {
        *b = arr(&(o + r * p.body_offset(k, s)));
    }
    let mut bars = [[[0.0; 3]; 2]; 4];
    for (k, b) in bars.iter_mut().enumerate() {
        let c = trap_capsule(p, TrapPart::Bar(k as u8 + 1), &o, &r, s);
        *b = [arr(&c.p0), arr(&c.p1)];
    }
    let mut plates = [[[0.0; 3]; 3]; 4];
    for (k, pl) in plates.iter_mut().enumerate() {
        let ex = trap_capsule(p, TrapPart::Plate(k as u8 + 1, false), &o, &r, s);
        let ey = trap_capsule(p, TrapPart::Plate(k as u8 + 1, true), &o, &r, s);
        *pl = [arr(&ex.p0), arr(&ex.p1), arr(&ey.p0)];
    }
    let pr = Vector3::new(y[PR], y[PR + 1], y[PR + 2]);
    let pq = rot(&y[PQ..PQ + 4]);
    let base = pr + pq * (-p.cm_pay);
    let boom = payload_capsule(p, PayloadPart::Boom, &pr, &pq);
    let knob = payload_capsule(p, PayloadPart::Knob, &pr, &pq);
    let mut accel = [0.0; 9];
    for k in 0..3 {
        accel[k] = pb.node1[k] / G0;
        accel[3 + k] = pb.node3[k] / G0;
        accel[6 + k] = pb.payload[k] / G0;
    }
    ShotFrame {
        t_s: t,
        blocks,
        bars,
        plates,
        payload_base: arr(&base),
        payload_top: arr(&boom.p0),
        knob: arr(&knob.p0),
        payload_radius_m: p.pay_body.radius,
        knob_radius_m: knob.radius,
        contacts: pb
            .contacts
            .iter()
            .map(|c| (arr(&c.point), arr(&c.force)))
            .collect(),
        accel_g: accel,
        a_m: pb.a,
        b_m: pb.b,
        released,
    }
}

/// Peaks over time windows: true ones from the step history (with the parabola refinement),
/// sampled ones from the DAQ record.
fn peak_set(
    hist: &[(f64, [f64; 9])],
    causes: &[CauseSample],
    rec: &Record,
    present: &[usize],
    windows: &[(f64, f64)],
) -> PeakSet {
    let mut out = PeakSet {
        t_node_s: f64::NAN,
        ..Default::default()
    };
    for &(a, b) in windows {
        for &c in present {
            let mut pt = PeakTracker::default();
            for (t, x) in hist.iter().filter(|(t, _)| *t >= a && *t <= b) {
                pt.feed(*t, x[c]);
            }
            let k0 = ((a * rec.rate_hz).ceil().max(0.0) as usize).min(rec.len());
            let k1 = ((b * rec.rate_hz).floor().max(0.0) as usize + 1).min(rec.len());
            let sampled = rec.values[c][k0..k1.max(k0)]
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()));
            if c < 6 {
                if pt.peak > out.node_true_g {
                    out.node_true_g = pt.peak;
                    out.t_node_s = pt.t_peak;
                }
                out.node_sampled_g = out.node_sampled_g.max(sampled);
            } else {
                out.payload_true_g = out.payload_true_g.max(pt.peak);
                out.payload_sampled_g = out.payload_sampled_g.max(sampled);
            }
        }
    }
    if out.t_node_s.is_finite() {
        out.cause = cause_at(hist, causes, present, out.t_node_s);
    }
    out
}

/// The cause sample of the accepted step nearest `t`.
fn cause_at(
    hist: &[(f64, [f64; 9])],
    causes: &[CauseSample],
    present: &[usize],
    t: f64,
) -> Option<PeakCause> {
    let i = hist.partition_point(|(th, _)| *th < t);
    let cands = [i.checked_sub(1), (i < hist.len()).then_some(i)];
    let k = cands
        .iter()
        .flatten()
        .min_by(|&&a, &&b| (hist[a].0 - t).abs().total_cmp(&(hist[b].0 - t).abs()))?;
    let g = present
        .iter()
        .filter(|&&c| c < 6)
        .map(|&c| hist[*k].1[c].abs())
        .fold(0.0, f64::max);
    causes.get(*k).map(|c| PeakCause::of(hist[*k].0, g, c))
}

/// Cubic Hermite interpolation of a scalar on [t0, t1] with values and slopes at the ends.
fn hermite(t0: f64, x0: f64, d0: f64, t1: f64, x1: f64, d1: f64, t: f64) -> f64 {
    let h = t1 - t0;
    let s = (t - t0) / h;
    let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
    let h10 = s * (1.0 - s) * (1.0 - s);
    let h01 = s * s * (3.0 - 2.0 * s);
    let h11 = s * s * (s - 1.0);
    h00 * x0 + h10 * h * d0 + h01 * x1 + h11 * h * d1
}

/// The first root in [t0, t1] of the Hermite interpolant of a function falling from x0 > 0
/// to x1 <= 0 (bisection to 1e-12 of the step, then one secant polish).
pub fn hermite_root(t0: f64, x0: f64, d0: f64, t1: f64, x1: f64, d1: f64) -> f64 {
    let (mut lo, mut hi) = (t0, t1);
    // The interpolant may dip below zero before the end even if x1 <= 0: scan 8 sub-intervals
    // for the first sign change.
    let n = 8;
    let mut prev = (t0, x0);
    for k in 1..=n {
        let t = t0 + (t1 - t0) * k as f64 / n as f64;
        let x = if k == n {
            x1
        } else {
            hermite(t0, x0, d0, t1, x1, d1, t)
        };
        if x <= 0.0 && prev.1 > 0.0 {
            lo = prev.0;
            hi = t;
            break;
        }
        prev = (t, x);
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if hermite(t0, x0, d0, t1, x1, d1, mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo <= 1e-12 * (t1 - t0).max(1e-300) {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// The previous accepted step: time, state, derivative, probe.
type PrevStep = (f64, [f64; N_STATE], [f64; N_STATE], Box<Probe>);

/// Tracks a shot's events step by step (the integrator's observer).
struct Tracker<'a> {
    sc: &'a QuadTrapScenario,
    probe_model: Model,
    daq: Daq,
    peaks_true: [PeakTracker; 9],
    /// (t, nine channels in g) at every accepted step after separation, for windowed peaks.
    history: Vec<(f64, [f64; 9])>,
    /// The forces on the trap at the same steps (what made a peak).
    causes: Vec<CauseSample>,
    node_from: f64,
    pay_from: f64,
    // Previous accepted step.
    prev: Option<PrevStep>,
    impacts: Vec<Impact>,
    open_event: [Option<usize>; N_PAIRS],
    last_contact_t: [f64; N_PAIRS],
    truth: Truth,
    a_hit: Option<f64>,
    b_hit: Option<f64>,
    knob_above: bool,
    released: bool,
    steps: u64,
    max_steps: u64,
    failure: Option<ShotFailure>,
    frame_dt: Option<f64>,
    next_frame: f64,
    live: &'a mut dyn FnMut(&ShotFrame),
    monitor: &'a dyn Monitor,
    cancelled: bool,
    t_end: f64,
    last_h: f64,
    /// Whether the boom stayed within the closed square at closure (set at closure).
    closure_checked: bool,
    /// A half-side just reached the interlock: the loop must engage its latch.
    latch_request: [bool; 2],
    steps_hist: Vec<u32>,
    /// Last onset of an internal stop contact (a bar reaching its end fitting).
    last_stop_onset: f64,
}

impl Tracker<'_> {
    /// Replace the step-bracketed times of this segment's contact onsets, releases and
    /// interlocks by the located event times. An onset of pair k found by the step-end check
    /// lies in the same step as the event's falling crossing (both test the gap's sign at the
    /// step ends), so the impact of pair k nearest to the hit, since the segment's start, is
    /// the one it locates.
    fn apply_hits(&mut self, hits: &[(f64, usize, Direction)], seg_t0: f64) {
        for &(th, k, dir) in hits {
            if k >= N_PAIRS {
                let c = k - N_PAIRS;
                let hit = if c == 0 {
                    &mut self.a_hit
                } else {
                    &mut self.b_hit
                };
                *hit = Some(th);
                if let (Some(ta), Some(tb)) = (self.a_hit, self.b_hit) {
                    self.truth.t_closed_s = Some(ta.max(tb));
                }
                continue;
            }
            // An onset: the impact of pair k nearest the hit; a release: the latest impact of
            // pair k that began before it.
            let best = match dir {
                Direction::Falling => self
                    .impacts
                    .iter_mut()
                    .filter(|i| i.pair == k && i.t_end_s >= seg_t0 - 0.02)
                    .min_by(|a, b| (a.t_s - th).abs().total_cmp(&(b.t_s - th).abs())),
                _ => self
                    .impacts
                    .iter_mut()
                    .filter(|i| i.pair == k && i.t_s <= th)
                    .max_by(|a, b| a.t_s.total_cmp(&b.t_s)),
            };
            let Some(imp) = best else { continue };
            match dir {
                Direction::Falling if !imp.onset_event && (imp.t_s - th).abs() < 0.02 => {
                    imp.t_s = th;
                    imp.onset_event = true;
                }
                Direction::Rising if th >= imp.t_s => {
                    imp.t_end_s = th;
                    imp.release_event = true;
                }
                _ => {}
            }
        }
    }

    fn channels(pb: &Probe) -> [f64; 9] {
        let mut x = [0.0; 9];
        for k in 0..3 {
            x[k] = pb.node1[k];
            x[3 + k] = pb.node3[k];
            x[6 + k] = pb.payload[k];
        }
        x
    }

    fn on_step(&mut self, t: f64, y: &[f64]) -> ControlFlow<()> {
        let mut yy = [0.0; N_STATE];
        yy.copy_from_slice(y);
        let (pb, dy) = self.probe_model.probe(&yy);
        let x = Self::channels(&pb);
        self.daq.feed(t, &x);
        for (c, (pk, xc)) in self.peaks_true.iter_mut().zip(x).enumerate() {
            let from = if c < 6 { self.node_from } else { self.pay_from };
            if t >= from {
                pk.feed(t, xc / G0);
            }
        }
        if t >= self.pay_from {
            self.history.push((t, x.map(|v| v / G0)));
            let mut c = CauseSample {
                fitting_n: pb.fitting_force,
                fitting_pen_m: pb.fitting_pen.0,
                fitting_rate_m_s: pb.fitting_pen.1,
                interlock_n: pb.interlock_force,
                interlock_pen_m: pb.interlock_pen.0,
                interlock_rate_m_s: pb.interlock_pen.1,
                wire_n: pb.wire_tension.iter().copied().fold(0.0, f64::max),
                ..Default::default()
            };
            let p = &self.probe_model.p;
            let root =
                Vector3::new(y[PR], y[PR + 1], y[PR + 2]) + rot(&y[PQ..PQ + 4]) * p.pay_boom.p0;
            for cp in &pb.contacts {
                let on_boom = PAYLOAD_PARTS[cp.pair / N_TRAP_PARTS] != PayloadPart::Body;
                let axis = rot(&y[PQ..PQ + 4]) * (p.pay_boom.p1 - p.pay_boom.p0).normalize();
                let (moment, arm) = if on_boom {
                    let r = cp.point - root;
                    (r.cross(&cp.force).norm(), r.dot(&axis))
                } else {
                    (0.0, 0.0)
                };
                if moment > self.truth.max_boom_moment_n_m {
                    self.truth.max_boom_moment_n_m = moment;
                    self.truth.t_max_boom_moment_s = t;
                    self.truth.boom_yielded |= moment > p.boom_m_yield;
                }
                if cp.normal_force > c.contact_n {
                    c.contact_n = cp.normal_force;
                    c.contact_pair = cp.pair;
                    c.contact_pen_m = cp.penetration;
                    c.contact_rate_m_s = -pb.gap_rate[cp.pair];
                    c.contact_moment_n_m = moment;
                    c.contact_arm_m = arm;
                }
            }
            self.causes.push(c);
        }
        let p = &self.probe_model.p;
        // Wire tension record.
        for tw in pb.wire_tension {
            self.truth.max_wire_tension_n = self.truth.max_wire_tension_n.max(tw);
        }
        if self.released && pb.wire_tension.iter().any(|&tw| tw <= 0.0) {
            self.truth.wire_slack_after_release = true;
        }
        if let Some((t0, y0, dy0, pb0)) = &self.prev {
            let t0 = *t0;
            // Contact onsets: gap falling through zero between the steps.
            for pair in 0..N_PAIRS {
                let (g0, g1) = (pb0.gap[pair], pb.gap[pair]);
                let in_contact = g1 <= 0.0;
                if in_contact {
                    let onset = if g0.is_finite() && g0 > 0.0 {
                        Some(hermite_root(
                            t0,
                            g0,
                            pb0.gap_rate[pair],
                            t,
                            g1,
                            pb.gap_rate[pair],
                        ))
                    } else if !g0.is_finite() {
                        Some(t)
                    } else {
                        None
                    };
                    if let Some(tc) = onset {
                        let merge =
                            self.open_event[pair].filter(|_| tc - self.last_contact_t[pair] < 0.02);
                        if merge.is_none() {
                            let part = TRAP_PARTS[pair % N_TRAP_PARTS];
                            let ppart = PAYLOAD_PARTS[pair / N_TRAP_PARTS];
                            if ppart == PayloadPart::Body {
                                self.truth.body_strike = true;
                            }
                            let speed = if g0.is_finite() {
                                -pb0.gap_rate[pair]
                            } else {
                                -pb.gap_rate[pair]
                            };
                            self.impacts.push(Impact {
                                t_s: tc,
                                t_end_s: t,
                                trap_part: part.short(),
                                payload_part: ppart.name().into(),
                                speed_m_s: speed,
                                peak_force_n: 0.0,
                                onset_event: false,
                                release_event: false,
                                pair,
                            });
                            self.open_event[pair] = Some(self.impacts.len() - 1);
                        }
                    }
                    self.last_contact_t[pair] = t;
                    if let Some(e) = self.open_event[pair] {
                        self.impacts[e].t_end_s = t;
                    }
                }
            }
            // Interlock reached (a or b down to a_min), located on the Hermite interpolant.
            for (coord, hit) in [(0usize, &mut self.a_hit), (1, &mut self.b_hit)] {
                if hit.is_none() && self.released {
                    let x0 = y0[S + coord] - p.a_min;
                    let x1 = y[S + coord] - p.a_min;
                    if x1 <= 0.0 && x0 > 0.0 {
                        *hit = Some(hermite_root(t0, x0, dy0[S + coord], t, x1, dy[S + coord]));
                        self.latch_request[coord] = true;
                    }
                }
            }
            if pb.fitting_force > 0.0 && pb0.fitting_force <= 0.0 {
                self.last_stop_onset = t;
            }
            // Knob crossing the plates.
            let k0 = pb0.knob_above_plates;
            let k1 = pb.knob_above_plates;
            if k1 > 0.0 && k0 <= 0.0 && self.truth.t_knob_up_s.is_none() {
                self.truth.t_knob_up_s = Some(t0 + (t - t0) * (-k0) / (k1 - k0));
                self.truth.boom_offset_at_plates_m = pb.boom_at_plates;
            }
            // Frames at fixed times, from the Hermite interpolant of the state.
            if let Some(fdt) = self.frame_dt {
                while self.next_frame <= t {
                    let tf = self.next_frame;
                    if tf >= t0 {
                        let mut yf = [0.0; N_STATE];
                        for i in 0..N_STATE {
                            yf[i] = hermite(t0, y0[i], dy0[i], t, y[i], dy[i], tf);
                        }
                        let (pf, _) = self.probe_model.probe(&yf);
                        (self.live)(&frame_of(p, tf, &yf, &pf, self.released));
                    }
                    self.next_frame += fdt;
                }
            }
        } else if let Some(fdt) = self.frame_dt {
            if self.next_frame <= t {
                (self.live)(&frame_of(p, t, &yy, &pb, self.released));
                self.next_frame = t + fdt;
            }
        }
        // Peak contact force per open event.
        for c in &pb.contacts {
            if let Some(e) = self.open_event[c.pair] {
                self.impacts[e].peak_force_n = self.impacts[e].peak_force_n.max(c.normal_force);
            }
        }
        self.knob_above = pb.knob_above_plates > 0.0;
        self.truth.knob_apex_above_plates_m = self
            .truth
            .knob_apex_above_plates_m
            .max(pb.knob_above_plates);
        // Fully closed: both half-sides at the interlock.
        if self.truth.t_closed_s.is_none() {
            if let (Some(ta), Some(tb)) = (self.a_hit, self.b_hit) {
                self.truth.t_closed_s = Some(ta.max(tb));
            }
        }
        if self.truth.t_closed_s.is_some() && !self.closure_checked {
            self.closure_checked = true;
            self.truth.closed_with_knob_above = pb.knob_above_plates > 0.0;
            self.truth.closed_with_boom_inside = pb
                .boom_at_plates
                .is_some_and(|(bx, by)| bx.abs() < pb.a && by.abs() < pb.b);
        }
        if let Some((_, _, _, _)) = &self.prev {
            self.last_h = t - self.prev.as_ref().map_or(t, |p| p.0);
        }
        self.prev = Some((t, yy, dy, Box::new(pb)));
        self.steps += 1;
        let bin = (t.max(0.0) as usize).min(self.steps_hist.len().saturating_sub(1));
        if let Some(b) = self.steps_hist.get_mut(bin) {
            *b += 1;
        }
        if self.steps > self.max_steps {
            self.failure = Some(ShotFailure {
                t_s: t,
                cause: format!(
                    "more than {} accepted steps by t = {t:.4} s: the contacts chatter (the \
                     step size stays tiny); soften or damp the contact law, or raise \
                     integrator.max_steps",
                    self.max_steps
                ),
            });
            return ControlFlow::Break(());
        }
        if self.latch_request.iter().any(|&x| x) {
            return ControlFlow::Break(());
        }
        if self.steps.is_multiple_of(2000) {
            if self.monitor.is_cancelled() {
                self.cancelled = true;
                return ControlFlow::Break(());
            }
            self.monitor
                .report((t / self.t_end).clamp(0.0, 1.0), &format!("t = {t:.2} s"));
        }
        ControlFlow::Continue(())
    }
}

/// Event location in one segment: contact gaps of every pair (onsets falling, releases
/// rising), and, while the half-sides are above it, the interlock (terminal).
struct EventPlan {
    a_min: f64,
    /// Locate the interlock of a (0) and b (1).
    interlock: [bool; 2],
}

/// Gaps are clamped here: a culled pair (bounding spheres farther apart than the probe's 2 cm
/// margin) has a true gap above it, so `min(gap, GAP_CLAMP_M)` is continuous.
const GAP_CLAMP_M: f64 = 0.02;

/// Time tolerance of located events, s (a DAQ sample is 2 ms).
pub const EVENT_T_TOL_S: f64 = 1e-9;

/// The one function that calls the integrator: advance `model` from `t0` to `t1` with
/// steps no longer than `dt_max`, calling `on_step` after every accepted step. With an
/// [`EventPlan`], on the shared event location (`integrate_events`: Anderson-Björck roots on
/// the method's dense output, to [`EVENT_T_TOL_S`]): `hits` receives (time, event index,
/// direction), event `k < N_PAIRS` the gap of pair `k`, `N_PAIRS + c` the interlock of
/// half-side `c`. Returns the time reached (a terminal interlock hit stops there).
#[allow(clippy::too_many_arguments)]
fn advance(
    model: &mut Model,
    method: Method,
    rtol: f64,
    atol: f64,
    dt_min: f64,
    dt0: f64,
    dt_max: f64,
    t0: f64,
    y: &mut [f64; N_STATE],
    t1: f64,
    events: Option<&EventPlan>,
    hits: &mut Vec<(f64, usize, Direction)>,
    on_step: &mut dyn FnMut(f64, &[f64]) -> ControlFlow<()>,
    work: &mut Work,
) -> Result<f64, IntegrateError> {
    let mut cfg = IntegratorConfig::new(method, dt0.clamp(dt_min, dt_max.max(dt_min)))
        .with_tolerances(rtol, atol);
    cfg.dt_min_s = dt_min;
    cfg.dt_max_s = dt_max.max(dt_min);
    let r = match events {
        None => {
            let mut first = true;
            integrate(model, &cfg, t0, y, t1, &mut |t, yy| {
                if first {
                    // The segment's start was the previous segment's end: already observed.
                    first = false;
                    return ControlFlow::Continue(());
                }
                on_step(t, yy)
            })
        }
        Some(plan) => {
            let probe = model.clone();
            let a_min = plan.a_min;
            let mut g = move |_t: f64, yy: &[f64], out: &mut [f64]| {
                let (pb, _) = probe.probe(yy);
                for (o, g) in out.iter_mut().zip(pb.gap.iter()) {
                    *o = g.min(GAP_CLAMP_M);
                }
                out[N_PAIRS] = yy[S] - a_min;
                out[N_PAIRS + 1] = yy[S + 1] - a_min;
            };
            let mut specs = vec![Event::new(Direction::Either, EVENT_T_TOL_S); N_PAIRS];
            for c in 0..2 {
                specs.push(if plan.interlock[c] {
                    Event::terminal(Direction::Falling, EVENT_T_TOL_S)
                } else {
                    // Not wanted: only rising crossings, which a latched half-side never has.
                    Event::new(Direction::Rising, EVENT_T_TOL_S)
                });
            }
            let mut set = EventSet::new(specs, &mut g);
            integrate_events(model, &cfg, t0, y, t1, &mut set, &mut |st: &Step| {
                on_step(st.t, st.y)
            })
            .map(|run| {
                for h in &run.hits {
                    if h.event < N_PAIRS || plan.interlock[h.event - N_PAIRS] {
                        hits.push((h.t, h.event, h.direction));
                    }
                }
                (run.stats, run.t)
            })
        }
    };
    work.segments += 1;
    match r {
        Ok((st, t)) => {
            work.steps += st.steps;
            work.rejected += st.rejected;
            Ok(t)
        }
        Err(e) => Err(e),
    }
}

/// Clearance between payload and trap (smallest gap over bounding spheres, a lower bound of
/// the true gap) and an upper bound on their relative speed.
fn clearance(p: &Params, y: &[f64]) -> (f64, f64) {
    let o = Vector3::new(y[0], y[1], y[2]);
    let r = rot(&y[3..7]);
    let s = &y[S..S + 6];
    let pr = Vector3::new(y[PR], y[PR + 1], y[PR + 2]);
    let pq = rot(&y[PQ..PQ + 4]);
    let mut best = f64::INFINITY;
    for part in TRAP_PARTS {
        if matches!(part, TrapPart::Face(_)) {
            continue;
        }
        let tc = trap_capsule(p, part, &o, &r, s);
        for pp in PAYLOAD_PARTS {
            let pc = payload_capsule(p, pp, &pr, &pq);
            let gx = super::geometry::proximity(&pc, &tc);
            best = best.min(gx.gap);
        }
    }
    // Speeds: payload CM + spin x extent; trap frame + spin x extent + shape rates.
    let pv = Vector3::new(y[PV], y[PV + 1], y[PV + 2]).norm();
    let pw = Vector3::new(y[PW], y[PW + 1], y[PW + 2]).norm();
    let ext_p = p.pay_boom.p1.norm().max(p.pay_body.p0.norm()) + p.pay_body.radius;
    let tv = Vector3::new(y[13], y[14], y[15]).norm();
    let tw = Vector3::new(y[W], y[W + 1], y[W + 2]).norm();
    let ext_t = (p.bar_len * 0.75).hypot(0.1);
    let sd: f64 = y[SD..SD + 6].iter().map(|x| x.abs()).fold(0.0, f64::max);
    (best, pv + pw * ext_p + tv + tw * ext_t + sd)
}

/// The smallest contact thickness (sum of radii) of any pair: the no-tunnelling length.
fn thinnest(p: &Params) -> f64 {
    let pay = p.pay_boom.radius.min(p.pay_knob.radius);
    let trap = p.plate_r.min(p.r_bar).min(p.r_tube);
    pay + trap
}

/// The ideal release time (the empty trap's simulated closure ends as the knob reaches
/// apex), with the closure time it used.
pub fn ideal_release(s: &QuadTrapScenario) -> (f64, f64) {
    let l = launch(s);
    let c = super::closure::simulate(s);
    (
        l.t_apex_s - c.t_closed_s.unwrap_or(0.0),
        c.t_closed_s.unwrap_or(0.0),
    )
}

/// Run one shot.
pub fn run_shot(
    sc: &QuadTrapScenario,
    draw: &ShotDraw,
    opts: &ShotOptions,
    monitor: &dyn Monitor,
    live: &mut dyn FnMut(&ShotFrame),
) -> ShotResult {
    let p = Params::from_scenario(sc);
    let lc = launch(sc);
    let g = p.g;
    // --- Launch timing for this shot.
    let v0 = (lc.speed_m_s + draw.speed_error_m_s).max(0.0);
    let t_move = sc.launch.valve_delay_s + draw.timing_s;
    let t_stroke = if v0 > 0.0 {
        2.0 * sc.launch.stroke_m / v0
    } else {
        0.0
    };
    let t_sep = (t_move + t_stroke).max(0.0);
    let stroke_a = v0 * v0 / (2.0 * sc.launch.stroke_m);
    // --- Initial payload state at separation.
    let tilt = UnitQuaternion::from_euler_angles(
        draw.tilt_x_deg.to_radians(),
        draw.tilt_y_deg.to_radians(),
        0.0,
    );
    let base = Vector3::new(draw.offset_x_m, draw.offset_y_m, lc.z_pad_m);
    let pr = base + tilt * p.cm_pay;
    let pv = Vector3::new(draw.velocity_x_m_s, draw.velocity_y_m_s, v0);
    let pw = tilt.inverse()
        * Vector3::new(
            draw.tilt_rate_x_deg_s.to_radians(),
            draw.tilt_rate_y_deg_s.to_radians(),
            0.0,
        );
    let mut y = initial_state(&p, pr, tilt, pv, pw);
    let record_end = sc.sensors.record_s();
    let t_end = opts.t_end_s.unwrap_or(record_end).min(record_end);
    // --- Trigger plan.
    let (t_trigger_fixed, ranger) = match (&sc.trigger, opts.release_at_s) {
        (_, Some(tr)) => (Some(tr - sc.trap.solenoid_delay_s), None),
        (Trigger::FixedDelay { delay_s }, None) => {
            (Some(delay_s.mean() + draw.trigger_error_s), None)
        }
        (Trigger::TunedDelay { offset_s }, None) => {
            let t_rel = opts.ideal_release_s.unwrap_or_else(|| ideal_release(sc).0);
            (
                Some(t_rel - sc.trap.solenoid_delay_s + offset_s.mean() + draw.trigger_error_s),
                None,
            )
        }
        (Trigger::Ranger(r), None) => (None, Some(r.clone())),
    };
    let mut rng = Rng::seed(draw.seed ^ 0x00C0_FFEE);
    let phase = rng.uniform();
    let mut ranger_log = ranger.as_ref().map(|_| RangerLog::default());
    let mut rule = FiringRule::default();
    let mut ranger_k: u64 = 0;
    let mut t_trigger = t_trigger_fixed;
    let mut t_release = t_trigger.map(|t| t + sc.trap.solenoid_delay_s);
    // --- DAQ and tracker.
    let present = match sc.sensors.layout {
        SensorLayout::Triplets => vec![0, 1, 2, 3, 4, 5, 8],
        SensorLayout::PlanarPairs => vec![0, 1, 3, 4, 8],
    };
    let noise = if opts.noiseless {
        0.0
    } else {
        sc.sensors.noise_g
    };
    let mut daq = Daq::new(
        sc.sensors.sample_rate_hz,
        sc.sensors.samples,
        sc.sensors.bandwidth_hz,
        noise,
        present.clone(),
        draw.seed,
    );
    // Before separation: trap at rest (+1 g z at the nodes), payload on the platform.
    {
        let mut rest = [0.0; 9];
        rest[2] = g;
        rest[5] = g;
        rest[8] = g;
        let mut stroke = rest;
        stroke[8] = g + stroke_a;
        daq.feed(0.0, &rest);
        if t_move > 0.0 {
            daq.feed(t_move, &rest);
        }
        if t_sep > t_move + 2e-6 {
            daq.feed(t_move + 1e-6, &stroke);
            daq.feed(t_sep - 1e-6, &stroke);
        }
    }
    let mut model = Model::new(p.clone());
    model.mode = Mode {
        trap_active: false,
        locked: true,
        payload_active: true,
        contact: false,
        latch: [false; 2],
    };
    let mut tr = Tracker {
        sc,
        probe_model: model.clone(),
        daq,
        peaks_true: Default::default(),
        history: Vec::new(),
        causes: Vec::new(),
        node_from: f64::INFINITY,
        pay_from: t_sep,
        prev: None,
        impacts: Vec::new(),
        open_event: [None; N_PAIRS],
        last_contact_t: [f64::NEG_INFINITY; N_PAIRS],
        truth: Truth {
            t_separation_s: t_sep,
            t_trigger_s: t_trigger,
            t_release_s: t_release,
            knob_apex_above_plates_m: f64::NEG_INFINITY,
            ..Default::default()
        },
        a_hit: None,
        b_hit: None,
        knob_above: false,
        released: false,
        steps: 0,
        max_steps: sc.integrator.max_steps,
        failure: None,
        frame_dt: opts.frame_dt_s,
        next_frame: 0.0,
        live,
        monitor,
        cancelled: false,
        t_end,
        last_h: 1e-4,
        closure_checked: false,
        latch_request: [false; 2],
        steps_hist: vec![0; t_end.ceil().max(1.0) as usize],
        last_stop_onset: f64::NEG_INFINITY,
    };
    let _ = tr.sc;
    // Ranger readings before separation: the payload sits on the sensor (range 0).
    if let Some(rg) = ranger.as_ref() {
        loop {
            let tm = (phase + ranger_k as f64 + 0.5) * rg.period_s;
            if tm >= t_sep {
                break;
            }
            let noise = if opts.noiseless {
                0.0
            } else {
                rg.noise_v * rng.normal()
            };
            let v = rg.quantise(voltage(0.0) + noise);
            let read = range_of(v);
            if let Some(log) = ranger_log.as_mut() {
                log.readings.push((tm + 0.5 * rg.period_s, 0.0, v, read));
            }
            // A covered sensor cannot fire the trap (the rule needs a reading below first).
            let _ = rule.feed(read, rg.threshold_m);
            ranger_k += 1;
        }
    }
    let rtol = sc.integrator.rtol * opts.tolerance_scale;
    let atol = sc.integrator.atol * opts.tolerance_scale;
    let dt_min = sc.integrator.dt_min_s;
    let mut work = Work::default();
    let mut t = t_sep;
    // Observe the separation state.
    let _ = tr.on_step(t, &y);
    let thin = thinnest(&p);
    const MARGIN: f64 = 0.10;
    let mut landed = false;
    let max_segments = 2_000_000u64;
    let (mut cost_rk, mut cost_bdf) = (f64::INFINITY, 0.0f64);
    let mut probe_at = 0.0f64;
    let mut cost_bdf_fresh = false;
    while t < t_end - 1e-12 && tr.failure.is_none() && !tr.cancelled {
        // --- Mode changes at t.
        if let Some(tr_rel) = t_release {
            if !tr.released && t >= tr_rel - 1e-12 {
                tr.released = true;
                model.mode.trap_active = true;
                model.mode.locked = false;
                tr.node_from = tr_rel;
            }
        }
        let (clr, vrel) = clearance(&p, &y);
        if !model.mode.trap_active && clr < MARGIN {
            model.mode.trap_active = true;
            if tr.node_from.is_infinite() {
                tr.node_from = t;
            }
        }
        model.mode.contact = model.mode.trap_active && model.mode.payload_active && clr < MARGIN;
        if model.mode.payload_active && !landed {
            let base_z = y[PR + 2] - p.cm_pay.z;
            if base_z < lc.z_pad_m && y[PV + 2] < 0.0 && clr > MARGIN {
                landed = true;
                model.mode.payload_active = false;
                model.mode.contact = false;
                tr.truth.t_landed_s = Some(t);
                for v in &mut y[PV..PV + 6] {
                    *v = 0.0;
                }
            }
        }
        tr.probe_model.mode = model.mode;
        // --- Next boundary.
        let mut t_next = t_end;
        if let Some(tr_rel) = t_release {
            if tr_rel > t + 1e-12 {
                t_next = t_next.min(tr_rel);
            }
        }
        let ranger_next = ranger.as_ref().filter(|_| t_trigger.is_none()).map(|r| {
            // Measurement instants (mid-period of each reading), k = 1, 2, ...
            let tm = (phase + ranger_k as f64 + 0.5) * r.period_s;
            tm.max(t)
        });
        if let Some(tm) = ranger_next {
            t_next = t_next.min(tm);
        }
        let mut dt_max = 0.05;
        // Quiescent: released more than 1 s ago and no new contact for 0.5 s. Then the stiff
        // modes (wires, resting contacts, friction ramps), not the motion, would bound an
        // explicit step: BDF takes over, with steps up to 50 ms (the DAQ interpolates 25
        // samples per step; for the ~1 Hz swing of the hanging trap and payload the error of
        // that linear interpolation, (ωh)²/8, is ~1 % of a swing amplitude of hundredths of a
        // g: below the sensor noise).
        let last_onset = tr
            .impacts
            .last()
            .map_or(f64::NEG_INFINITY, |i| i.t_s)
            .max(tr.last_stop_onset);
        let quiet = tr.released
            && t_release.is_some_and(|tr_rel| t >= tr_rel + 1.0 - 1e-9)
            && t >= last_onset + 0.5 - 1e-9;
        // In a quiet phase, use whichever method integrates a simulated second more cheaply:
        // BDF wins on a payload resting in the closed plates; stick-slip of the bars in a
        // swinging empty trap can make it lose. Both are measured on one quiet segment each,
        // then the cheaper runs for 5 s before they are measured again.
        let use_bdf = if !quiet {
            false
        } else if t >= probe_at {
            // Measure: BDF first, then RKF45.
            !cost_bdf_fresh
        } else {
            cost_bdf <= cost_rk
        };
        let method = if use_bdf { Method::Bdf } else { Method::Rkf45 };
        if !quiet {
            if let Some(tr_rel) = t_release {
                let t_quiet = (tr_rel + 1.0).max(last_onset + 0.5);
                if t_quiet > t + 1e-9 {
                    t_next = t_next.min(t_quiet);
                }
            }
        }
        if quiet {
            let cap = 0.25 * thin / vrel.max(1e-6);
            dt_max = cap.clamp(1e-6, 0.05);
            t_next = t_next.min(t + 1.0);
        } else if model.mode.contact {
            let cap = 0.25 * thin / vrel.max(1e-6);
            dt_max = cap.clamp(1e-6, 0.01);
            t_next = t_next.min(t + 0.1);
        } else if model.mode.payload_active && clr.is_finite() {
            // Conservative advancement: the payload cannot close the gap to MARGIN/2 before.
            let gap = (clr - MARGIN / 2.0).max(0.0);
            let seg = (gap / vrel.max(1e-6)).max(1e-4);
            t_next = t_next.min(t + seg);
            dt_max = 0.05;
        }
        if t_next <= t {
            t_next = (t + 1e-9).min(t_end);
        }
        let dt0 = tr.last_h.min(dt_max);
        let rhs_before = model.rhs_count;
        // Quiet phase: tolerances x100. No impact is to be resolved there, and the error this
        // allows (1e-5 in m, m/s) is far below what the DAQ can see (its noise is 0.01 g).
        let relax = if quiet { 100.0 } else { 1.0 };
        // In contact range (and not quiet), the contact onsets and releases and the
        // interlock are located as events on the integrator's dense output; the interlock is
        // terminal, so its latch engages exactly there.
        let ev = if model.mode.contact && !quiet {
            Some(EventPlan {
                a_min: p.a_min,
                interlock: [
                    tr.released && tr.a_hit.is_none(),
                    tr.released && tr.b_hit.is_none(),
                ],
            })
        } else {
            None
        };
        let seg_t0 = t;
        let mut hits = Vec::new();
        let r = advance(
            &mut model,
            method,
            rtol * relax,
            atol * relax,
            dt_min,
            dt0,
            dt_max,
            t,
            &mut y,
            t_next,
            ev.as_ref(),
            &mut hits,
            &mut |tt, yy| tr.on_step(tt, yy),
            &mut work,
        );
        tr.apply_hits(&hits, seg_t0);
        work.events += hits.len() as u64;
        if let (Ok(tt), true) = (&r, quiet) {
            let span = tt - t;
            if span > 0.05 {
                let cost = (model.rhs_count - rhs_before) as f64 / span;
                if method == Method::Bdf {
                    cost_bdf = cost;
                    cost_bdf_fresh = true;
                } else {
                    cost_rk = cost;
                    if t >= probe_at && cost_bdf_fresh {
                        probe_at = tt + 5.0;
                        cost_bdf_fresh = false;
                    }
                }
            }
        }
        for c in 0..2 {
            if tr.latch_request[c] {
                tr.latch_request[c] = false;
                model.mode.latch[c] = true;
                tr.probe_model.mode = model.mode;
            }
        }
        match r {
            Ok(tt) => t = tt,
            Err(e) => {
                let t_fail = match &e {
                    IntegrateError::StepTooSmall { t, .. }
                    | IntegrateError::NonFinite { t }
                    | IntegrateError::NewtonFailed { t }
                    | IntegrateError::SingularMatrix { t } => *t,
                    _ => t,
                };
                tr.failure = Some(ShotFailure {
                    t_s: t_fail,
                    cause: e.to_string(),
                });
                break;
            }
        }
        // Ranger reading at a measurement instant.
        if let (Some(rg), Some(tm)) = (ranger.as_ref(), ranger_next) {
            if (t - tm).abs() < 1e-12 && t_trigger.is_none() {
                let base_z = y[PR + 2] - p.cm_pay.z;
                let d = if t < t_sep { 0.0 } else { base_z - lc.z_pad_m };
                let noise = if opts.noiseless {
                    0.0
                } else {
                    rg.noise_v * rng.normal()
                };
                let v = rg.quantise(voltage(d) + noise);
                let read = range_of(v);
                let t_read = t + 0.5 * rg.period_s;
                if let Some(log) = ranger_log.as_mut() {
                    log.readings.push((t_read, d, v, read));
                }
                if rule.feed(read, rg.threshold_m) {
                    t_trigger = Some(t_read);
                    t_release = Some(t_read + sc.trap.solenoid_delay_s);
                    tr.truth.t_trigger_s = t_trigger;
                    tr.truth.t_release_s = t_release;
                    if let Some(log) = ranger_log.as_mut() {
                        log.fired_at_s = Some(t_read);
                    }
                }
                ranger_k += 1;
            }
        }
        if work.segments > max_segments {
            tr.failure = Some(ShotFailure {
                t_s: t,
                cause: "more than 2,000,000 integration segments: the shot is not \
                        progressing (contact chatter at the no-tunnelling step cap)"
                    .into(),
            });
        }
    }
    work.rhs_evals = model.rhs_count;
    work.steps_per_second = std::mem::take(&mut tr.steps_hist);
    let cancelled = tr.cancelled;
    let failure = tr.failure.take();
    if failure.is_none() {
        tr.daq.finish();
    }
    // --- Outcome.
    let truth = tr.truth.clone();
    let final_probe = tr.prev.as_ref().map(|x| x.3.clone());
    // Closed: the half-sides within the latch's play of the interlock (plus 5 mm for the
    // mounts' give): the play scales with the trap, a fixed 1 cm would not.
    let closed_tol = p.latch_play + 0.005;
    let captured_at_end = failure.is_none()
        && !landed
        && final_probe.as_ref().is_some_and(|pb| {
            pb.knob_above_plates > 0.0
                && (pb.a - p.a_min) < closed_tol
                && (pb.b - p.a_min) < closed_tol
                && pb
                    .boom_at_plates
                    .is_some_and(|(bx, by)| bx.abs() < pb.a && by.abs() < pb.b)
        });
    let outcome = if failure.is_some() || cancelled {
        Outcome::Unfinished
    } else if captured_at_end {
        Outcome::Captured
    } else if truth.t_knob_up_s.is_none() {
        Outcome::NotReached
    } else {
        match truth.t_closed_s {
            Some(tc) if truth.t_knob_up_s.is_some_and(|tu| tc < tu) => Outcome::ClosedEarly,
            Some(_) if !truth.closed_with_knob_above => Outcome::ClosedLate,
            Some(_) if !truth.closed_with_boom_inside => Outcome::PushedOut,
            Some(_) => Outcome::LostAfterClosure,
            None => Outcome::ClosedLate,
        }
    };
    // --- Peaks and stages.
    let mut peaks = Peaks::default();
    for c in 0..9 {
        peaks.true_g[c] = tr.peaks_true[c].peak;
        peaks.true_t_s[c] = tr.peaks_true[c].t_peak;
    }
    let rec = std::mem::replace(
        &mut tr.daq.record,
        Record {
            rate_hz: 0.0,
            present: vec![],
            values: vec![],
        },
    );
    let rate = rec.rate_hz;
    for c in 0..9 {
        let from = if c < 6 { tr.node_from } else { t_sep };
        let k0 = if from.is_finite() {
            (from * rate).ceil() as usize
        } else {
            usize::MAX
        };
        peaks.sampled_g[c] = rec.values[c]
            .iter()
            .skip(k0.min(rec.values[c].len()))
            .fold(0.0, |m, v| m.max(v.abs()));
    }
    let stages = detect(&rec, &StageThresholds::default());
    let impacts = std::mem::take(&mut tr.impacts);
    // Windowed peaks.
    let t_closed = truth.t_closed_s.unwrap_or(f64::INFINITY);
    // The first half-side to reach the interlock: its stop is part of the closure, not an
    // impact (the two half-sides interlock a few ms apart; the impact windows used to run
    // on to the later one and so took the first interlock's peak as an impact's).
    let t_interlock = [tr.a_hit, tr.b_hit]
        .into_iter()
        .flatten()
        .fold(f64::INFINITY, f64::min)
        .min(t_closed);
    let win = |w: &[(f64, f64)]| peak_set(&tr.history, &tr.causes, &rec, &present, w);
    // Boom hits before the first interlock, their windows clipped short of it.
    let before: Vec<(f64, f64)> = impacts
        .iter()
        .filter(|i| i.t_s < t_interlock - 0.004)
        .map(|i| (i.t_s - 0.002, (i.t_end_s + 0.01).min(t_interlock - 0.002)))
        .collect();
    let landing: Vec<(f64, f64)> = impacts
        .iter()
        .filter(|i| i.t_s >= t_closed && i.payload_part == "knob")
        .map(|i| (i.t_s - 0.002, i.t_end_s + 0.01))
        .collect();
    let t_rec_peak = present
        .iter()
        .filter(|&&c| c < 6)
        .map(|&c| (peaks.true_g[c], peaks.true_t_s[c]))
        .fold((0.0, f64::NAN), |m, x| if x.0 > m.0 { x } else { m })
        .1;
    if t_rec_peak.is_finite() {
        peaks.record_cause = cause_at(&tr.history, &tr.causes, &present, t_rec_peak);
    }
    peaks.impacts = win(&before);
    peaks.landing = win(&landing);
    peaks.closure = if t_closed.is_finite() {
        win(&[(t_interlock - 0.002, t_closed + 0.03)])
    } else {
        PeakSet::default()
    };
    ShotResult {
        draw: draw.clone(),
        outcome,
        truth,
        impacts,
        peaks,
        stages,
        ranger: ranger_log,
        work,
        failure,
        record: if opts.keep_record { Some(rec) } else { None },
        present,
        boom_m_yield: p.boom_m_yield,
        boom_m_plastic: p.boom_m_plastic,
        boom_ei: p.boom_ei,
        cancelled,
        final_state: y.to_vec(),
        final_mode: Some(model.mode),
    }
}
