//! What a shot produced: impacts, outcome, failure, peaks and their causes, the model's own
//! event times, the integrator's work and the ranger's log, and the windowed peaks computed
//! from the step history.

use serde::Serialize;

use crate::quadtrap::model::{Mode, N_TRAP_PARTS, PAYLOAD_PARTS, TRAP_PARTS};
use crate::quadtrap::sensors::{PeakTracker, Record};
use crate::quadtrap::stages::StageMarks;

use super::ShotDraw;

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

/// Peak readings, g: per channel (the nine of [`crate::quadtrap::sensors::CHANNELS`]), and split by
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
    /// The state at the end (model layout, [`crate::quadtrap::model::N_STATE`] values) and the mode.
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

/// Peaks over time windows: true ones from the step history (with the parabola refinement),
/// sampled ones from the DAQ record.
pub(super) fn peak_set(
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
pub(super) fn cause_at(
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
