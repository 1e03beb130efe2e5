//! The step observer: after every accepted step it feeds the DAQ and the true peaks, keeps
//! the step history and the causes of peaks, finds contact onsets, the interlock and the
//! knob's crossing of the plates, emits display frames, and stops the integrator on a
//! failure, a latch to engage or a cancellation.

use std::ops::ControlFlow;

use nalgebra::Vector3;

use crate::integrate::Direction;
use crate::monitor::Monitor;
use crate::quadtrap::model::{
    rot, Model, PayloadPart, Probe, N_PAIRS, N_STATE, N_TRAP_PARTS, PAYLOAD_PARTS, PQ, PR, S,
    TRAP_PARTS,
};
use crate::quadtrap::scenario::QuadTrapScenario;
use crate::quadtrap::sensors::{Daq, PeakTracker};

use crate::signal::{hermite, hermite_first_root, RootError};

use super::{
    frame_of, CauseSample, Impact, ShotFailure, ShotFrame, ShotOptions, ShotStart, Truth, G0,
};

/// The previous accepted step: time, state, derivative, probe.
type PrevStep = (f64, [f64; N_STATE], [f64; N_STATE], Box<Probe>);

/// Tracks a shot's events step by step (the integrator's observer).
pub(super) struct Tracker<'a> {
    pub(super) sc: &'a QuadTrapScenario,
    pub(super) probe_model: Model,
    pub(super) daq: Daq,
    pub(super) peaks_true: [PeakTracker; 9],
    /// (t, nine channels in g) at every accepted step after separation, for windowed peaks.
    pub(super) history: Vec<(f64, [f64; 9])>,
    /// The forces on the trap at the same steps (what made a peak).
    pub(super) causes: Vec<CauseSample>,
    pub(super) node_from: f64,
    pub(super) pay_from: f64,
    // Previous accepted step.
    pub(super) prev: Option<PrevStep>,
    pub(super) impacts: Vec<Impact>,
    pub(super) open_event: [Option<usize>; N_PAIRS],
    pub(super) last_contact_t: [f64; N_PAIRS],
    pub(super) truth: Truth,
    pub(super) a_hit: Option<f64>,
    pub(super) b_hit: Option<f64>,
    pub(super) knob_above: bool,
    pub(super) released: bool,
    pub(super) steps: u64,
    pub(super) max_steps: u64,
    pub(super) failure: Option<ShotFailure>,
    pub(super) frame_dt: Option<f64>,
    pub(super) next_frame: f64,
    pub(super) live: &'a mut dyn FnMut(&ShotFrame),
    pub(super) monitor: &'a dyn Monitor,
    pub(super) cancelled: bool,
    pub(super) t_end: f64,
    pub(super) last_h: f64,
    /// Whether the boom stayed within the closed square at closure (set at closure).
    pub(super) closure_checked: bool,
    /// A half-side just reached the interlock: the loop must engage its latch.
    pub(super) latch_request: [bool; 2],
    pub(super) steps_hist: Vec<u32>,
    /// Last onset of an internal stop contact (a bar reaching its end fitting).
    pub(super) last_stop_onset: f64,
}

impl<'a> Tracker<'a> {
    /// The tracker of a shot from separation on (the trap hangs at rest until its release
    /// or the payload's approach).
    pub(super) fn new(
        sc: &'a QuadTrapScenario,
        model: &Model,
        daq: Daq,
        start: &ShotStart,
        opts: &ShotOptions,
        live: &'a mut dyn FnMut(&ShotFrame),
        monitor: &'a dyn Monitor,
    ) -> Self {
        let (t_sep, t_end, t_trigger) = (start.t_sep, start.t_end, start.t_trigger);
        let t_release = t_trigger.map(|t| t + sc.trap.solenoid_delay_s);
        Self {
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
            last_h: 1e-4 * model.p.scale.time,
            closure_checked: false,
            latch_request: [false; 2],
            steps_hist: vec![0; t_end.ceil().max(1.0) as usize],
            last_stop_onset: f64::NEG_INFINITY,
        }
    }
}

impl Tracker<'_> {
    /// Replace the step-bracketed times of this segment's contact onsets, releases and
    /// interlocks by the located event times. An onset of pair k found by the step-end check
    /// lies in the same step as the event's falling crossing (both test the gap's sign at the
    /// step ends), so the impact of pair k nearest to the hit, since the segment's start, is
    /// the one it locates.
    pub(super) fn apply_hits(&mut self, hits: &[(f64, usize, Direction)], seg_t0: f64) {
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
                    .filter(|i| {
                        i.pair == k && i.t_end_s >= seg_t0 - 0.02 * self.probe_model.p.scale.time
                    })
                    .min_by(|a, b| (a.t_s - th).abs().total_cmp(&(b.t_s - th).abs())),
                _ => self
                    .impacts
                    .iter_mut()
                    .filter(|i| i.pair == k && i.t_s <= th)
                    .max_by(|a, b| a.t_s.total_cmp(&b.t_s)),
            };
            let Some(imp) = best else { continue };
            match dir {
                Direction::Falling
                    if !imp.onset_event
                        && (imp.t_s - th).abs() < 0.02 * self.probe_model.p.scale.time =>
                {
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

    /// After every accepted step: the sensors, the step history and causes, the wire record,
    /// what happened since the previous step (onsets, interlock, knob crossing, frames), the
    /// open impacts' peaks and the closure, then the step count and the reasons to stop.
    pub(super) fn on_step(&mut self, t: f64, y: &[f64]) -> ControlFlow<()> {
        let mut yy = [0.0; N_STATE];
        yy.copy_from_slice(y);
        let (pb, dy) = self.probe_model.probe(&yy);
        let x = Self::channels(&pb);
        self.feed_sensors(t, &x);
        if t >= self.pay_from {
            self.record_causes(t, y, &x, &pb);
        }
        // Wire tension record.
        for tw in pb.wire_tension {
            self.truth.max_wire_tension_n = self.truth.max_wire_tension_n.max(tw);
        }
        if self.released && pb.wire_tension.iter().any(|&tw| tw <= 0.0) {
            self.truth.wire_slack_after_release = true;
        }
        let prev = self.prev.take();
        if let Some(prev) = &prev {
            // A crossing between the steps that cannot be located fails the shot.
            if let Some(e) = self.since_previous(prev, t, y, &dy, &pb) {
                self.failure = Some(ShotFailure {
                    t_s: t,
                    cause: format!("a crossing inside the step ending at t = {t} s: {e}"),
                });
                return ControlFlow::Break(());
            }
        } else if let Some(fdt) = self.frame_dt {
            if self.next_frame <= t {
                let p = &self.probe_model.p;
                (self.live)(&frame_of(p, t, &yy, &pb, self.released));
                self.next_frame = t + fdt;
            }
        }
        self.track_state(&pb);
        if let Some(p) = &prev {
            self.last_h = t - p.0;
        }
        self.prev = Some((t, yy, dy, Box::new(pb)));
        self.count_step(t)
    }

    /// The DAQ's input and the true peaks (nodes from `node_from`, payload from `pay_from`).
    fn feed_sensors(&mut self, t: f64, x: &[f64; 9]) {
        self.daq.feed(t, x);
        for (c, (pk, xc)) in self.peaks_true.iter_mut().zip(*x).enumerate() {
            let from = if c < 6 { self.node_from } else { self.pay_from };
            if t >= from {
                pk.feed(t, xc / G0);
            }
        }
    }

    /// The step history (channels in g) and what acts on the trap (the cause of a peak), and
    /// the largest bending moment at the boom's root.
    fn record_causes(&mut self, t: f64, y: &[f64], x: &[f64; 9], pb: &Probe) {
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
        let root = Vector3::new(y[PR], y[PR + 1], y[PR + 2]) + rot(&y[PQ..PQ + 4]) * p.pay_boom.p0;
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

    /// Between the previous accepted step and this one: contact onsets, the interlock
    /// (located on the Hermite interpolant), end-fitting onsets, the knob crossing the plates,
    /// and the display frames that fall in the step. Returns the first crossing that could
    /// not be located (the shot then fails), after finishing the step's other work.
    fn since_previous(
        &mut self,
        prev: &PrevStep,
        t: f64,
        y: &[f64],
        dy: &[f64],
        pb: &Probe,
    ) -> Option<RootError> {
        let (t0, y0, dy0, pb0) = prev;
        let t0 = *t0;
        let mut root_failure = self.contact_onsets(t0, pb0, t, pb);
        let p = &self.probe_model.p;
        // Interlock reached (a or b down to a_min), located on the Hermite interpolant.
        for (coord, hit) in [(0usize, &mut self.a_hit), (1, &mut self.b_hit)] {
            if hit.is_none() && self.released {
                let x0 = y0[S + coord] - p.a_min;
                let x1 = y[S + coord] - p.a_min;
                if x1 <= 0.0 && x0 > 0.0 {
                    match hermite_first_root(t0, x0, dy0[S + coord], t, x1, dy[S + coord]) {
                        Ok(tc) => *hit = Some(tc),
                        Err(e) => {
                            root_failure.get_or_insert(e);
                        }
                    }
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
        root_failure
    }

    /// Contact onsets: each pair's gap falling through zero between the steps, a new impact
    /// unless within 20 ms of the pair's last contact (chatter within one hit). Returns the
    /// first onset that could not be located.
    fn contact_onsets(&mut self, t0: f64, pb0: &Probe, t: f64, pb: &Probe) -> Option<RootError> {
        let tu = self.probe_model.p.scale.time;
        let mut root_failure: Option<RootError> = None;
        for pair in 0..N_PAIRS {
            let (g0, g1) = (pb0.gap[pair], pb.gap[pair]);
            let in_contact = g1 <= 0.0;
            if in_contact {
                let onset = if g0.is_finite() && g0 > 0.0 {
                    let (d0, d1) = (pb0.gap_rate[pair], pb.gap_rate[pair]);
                    match hermite_first_root(t0, g0, d0, t, g1, d1) {
                        Ok(tc) => Some(tc),
                        Err(e) => {
                            root_failure.get_or_insert(e);
                            None
                        }
                    }
                } else if !g0.is_finite() {
                    Some(t)
                } else {
                    None
                };
                if let Some(tc) = onset {
                    let merge = self.open_event[pair]
                        .filter(|_| tc - self.last_contact_t[pair] < 0.02 * tu);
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
        root_failure
    }

    /// The open impacts' peak forces, the knob's apex, and the closure: both half-sides at
    /// the interlock, with where the knob and the boom were then.
    fn track_state(&mut self, pb: &Probe) {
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
    }

    /// Count the step (and its second of simulated time), and stop on too many steps
    /// (chatter), a latch to engage, or a cancellation; report progress every 2000 steps.
    fn count_step(&mut self, t: f64) -> ControlFlow<()> {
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
