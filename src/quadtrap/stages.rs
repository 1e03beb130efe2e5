//! The five stages of a capture (report A 5.8.3.3.1), found on the sampled accelerometer
//! traces alone, as an analyst would mark them on Figs. 5.8.3.1-2/3:
//!
//! 1. free acceleration: the trap rides the "accelerating path" (gravity in the lab), z ≈ +1 g;
//! 2. release and pendular closing: the z reading drops towards 0 and climbs again with the
//!    centripetal acceleration of the swing (x, y show its ω²r sinθ part);
//! 3. first impact of the boom on the trap: a sharp spike;
//! 4. later impacts and the final closing: further spikes after a quiet spell;
//! 5. settled: transients have died out, steady z.
//!
//! The detector looks at the node channels only (the report marks the stages on the node
//! traces). Release: the first sample from which the node readings leave their starting
//! baseline by more than `release_g` for `hold_s`. Impacts: sample-to-sample jumps above
//! `jump_g` of the readings' part that is asymmetric between the opposite nodes 1 and 3
//! (x1 + x3, y1 + y3, z1 − z3: the trap's own motion, closing swing, wire snaps and
//! interlock, is symmetric and cancels; a hit on one side is not), grouped into events
//! separated by at least `quiet_s` without a jump. Settled: the
//! first time after the last impact from which every node channel stays within `settle_g` of
//! its mean over the record's last second.

use serde::{Deserialize, Serialize};

use super::sensors::Record;

/// Detection thresholds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageThresholds {
    pub release_g: f64,
    pub hold_s: f64,
    pub jump_g: f64,
    pub quiet_s: f64,
    pub settle_g: f64,
    /// The baseline's span at the record's start, s.
    pub baseline_s: f64,
    /// The span at the record's end whose mean is the settled level, s.
    pub final_s: f64,
}

impl StageThresholds {
    /// The same thresholds with every time times `time_unit` (the trap's own time unit,
    /// [`super::scaling::TrapScale`]; the levels in g are Froude-invariant).
    pub fn scaled(mut self, time_unit: f64) -> Self {
        self.hold_s *= time_unit;
        self.quiet_s *= time_unit;
        self.baseline_s *= time_unit;
        self.final_s *= time_unit;
        self
    }
}

impl Default for StageThresholds {
    fn default() -> Self {
        Self {
            release_g: 0.3,
            hold_s: 0.01,
            jump_g: 0.3,
            quiet_s: 0.03,
            settle_g: 0.1,
            baseline_s: 0.05,
            final_s: 1.0,
        }
    }
}

/// Stage boundaries found on the traces, s (None: not seen).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StageMarks {
    /// Start of stage 2 (release).
    pub release: Option<f64>,
    /// Start of stage 3 (first impact).
    pub first_impact: Option<f64>,
    /// Start of stage 4 (second impact event).
    pub second_impact: Option<f64>,
    /// Start of stage 5 (settled).
    pub settled: Option<f64>,
    /// Every impact event found (start times).
    pub impact_events: Vec<f64>,
}

/// Find the stage marks on a record. Only the channels present in the layout are used.
pub fn detect(rec: &Record, th: &StageThresholds) -> StageMarks {
    let node: Vec<usize> = rec.present.iter().copied().filter(|&c| c < 6).collect();
    let n = rec.len();
    let mut m = StageMarks::default();
    if node.is_empty() || n < 10 {
        return m;
    }
    let dt = 1.0 / rec.rate_hz;
    // Baseline: mean of the first 50 ms.
    let nb = ((th.baseline_s / dt) as usize).clamp(1, n);
    let base: Vec<f64> = node
        .iter()
        .map(|&c| rec.values[c][..nb].iter().sum::<f64>() / nb as f64)
        .collect();
    let hold = ((th.hold_s / dt).ceil() as usize).max(1);
    let mut run = 0usize;
    let mut release = None;
    for k in 0..n {
        let dev = node
            .iter()
            .zip(&base)
            .map(|(&c, b)| (rec.values[c][k] - b).abs())
            .fold(0.0, f64::max);
        if dev > th.release_g {
            run += 1;
            if run >= hold {
                release = Some(k + 1 - hold);
                break;
            }
        } else {
            run = 0;
        }
    }
    let Some(k_rel) = release else {
        return m;
    };
    m.release = Some(rec.time(k_rel));
    // Impacts: sample-to-sample jumps after release (skip the release transient itself:
    // start after `hold`).
    let quiet = ((th.quiet_s / dt).ceil() as usize).max(1);
    let mut last_jump: Option<usize> = None;
    // With both opposite corners instrumented, the jumps are those of the asymmetric part of
    // the readings: x1 + x3, y1 + y3, z1 − z3. Everything the trap does on its own after
    // release (the pendular closing, the wires snapping taut again after going slack, the
    // interlock) is symmetric under the half-turn about the trap axis that takes node 1 to
    // node 3 (x, y change sign, z stays), so it cancels there; a boom's hit on one bar or
    // plate does not. (The wires' snap after release jumps 0.3-0.4 g per sample on every
    // channel, as a small hit does: on the raw channels it was taken for the first impact.)
    let pairs: Vec<(usize, usize, f64)> = [(0usize, 3usize, 1.0), (1, 4, 1.0), (2, 5, -1.0)]
        .into_iter()
        .filter(|(a, b, _)| node.contains(a) && node.contains(b))
        .collect();
    let sig = |k: usize| -> Vec<f64> {
        if pairs.is_empty() {
            node.iter().map(|&c| rec.values[c][k]).collect()
        } else {
            pairs
                .iter()
                .map(|&(a, b, sg)| rec.values[a][k] + sg * rec.values[b][k])
                .collect()
        }
    };
    for k in (k_rel + hold + 1)..n {
        let (s1, s0) = (sig(k), sig(k - 1));
        let jump = s1
            .iter()
            .zip(&s0)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if jump > th.jump_g {
            let new_event = last_jump.is_none_or(|j| k - j > quiet);
            if new_event {
                m.impact_events.push(rec.time(k - 1));
            }
            last_jump = Some(k);
        }
    }
    m.first_impact = m.impact_events.first().copied();
    m.second_impact = m.impact_events.get(1).copied();
    // Settled: after the last jump, every node channel within settle_g of its final mean.
    let nf = ((th.final_s / dt) as usize).clamp(1, n);
    let fin: Vec<f64> = node
        .iter()
        .map(|&c| rec.values[c][n - nf..].iter().sum::<f64>() / nf as f64)
        .collect();
    let start = last_jump.unwrap_or(k_rel);
    let mut settled = None;
    for k in (start..n).rev() {
        let out = node
            .iter()
            .zip(&fin)
            .any(|(&c, f)| (rec.values[c][k] - f).abs() > th.settle_g);
        if out {
            settled = Some(k + 1);
            break;
        }
    }
    m.settled = Some(rec.time(settled.unwrap_or(start).min(n - 1)));
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(f: impl Fn(f64) -> [f64; 3]) -> Record {
        let n = 5000;
        let mut values = vec![Vec::new(); 9];
        for k in 0..n {
            let t = k as f64 / 500.0;
            let v = f(t);
            for c in 0..9 {
                values[c].push(if c % 3 == 2 { v[2] } else { v[c % 3] });
            }
        }
        Record {
            rate_hz: 500.0,
            present: vec![0, 1, 2, 3, 4, 5, 8],
            values,
        }
    }

    #[test]
    fn synthetic_capture_is_staged() {
        // z = 1 g until 1.0 s, 0 g then a slow rise, spikes at 1.4 and 1.6 s, settled at 1.0 g
        // after a decaying ringing that ends near 2.0 s.
        let r = rec(|t| {
            let mut z = 1.0;
            let mut x = 0.0;
            if t >= 1.0 {
                z = (t - 1.0).min(1.0);
            }
            if (1.4..1.402).contains(&t) {
                x = 3.0;
            }
            if (1.6..1.602).contains(&t) {
                x = -2.0;
            }
            if t > 1.6 && t < 2.0 {
                x += 0.2 * (-(t - 1.6) * 5.0).exp() * (60.0 * t).sin();
            }
            [x, 0.0, z]
        });
        let m = detect(&r, &StageThresholds::default());
        // z falls by more than 0.3 g at 1.0 s (one sample = 2 ms).
        assert!((m.release.unwrap() - 1.0).abs() <= 0.002, "{m:?}");
        assert!((m.first_impact.unwrap() - 1.398).abs() <= 0.004, "{m:?}");
        assert!((m.second_impact.unwrap() - 1.598).abs() <= 0.004, "{m:?}");
        assert_eq!(m.impact_events.len(), 2);
        let s = m.settled.unwrap();
        assert!(s > 1.6 && s < 2.2, "{s}");
    }

    #[test]
    fn a_symmetric_jolt_is_not_an_impact() {
        // A wire snap at 1.2 s: x1 = −x3, y1 = −y3, z1 = z3 (0.5 g steps, above jump_g on
        // every raw channel), then a one-sided hit at 1.5 s (node 3 only).
        let n = 5000;
        let mut values: Vec<Vec<f64>> = vec![Vec::new(); 9];
        for k in 0..n {
            let t = k as f64 / 500.0;
            let z = if t < 1.0 { 1.0 } else { 0.2 };
            let snap = if (1.2..1.21).contains(&t) { 0.5 } else { 0.0 };
            let hit = if (1.5..1.504).contains(&t) { 2.0 } else { 0.0 };
            // x1, y1, z1, x3, y3, z3, payload x, y, z.
            let row = [
                -snap,
                -snap,
                z + snap,
                snap,
                snap + hit,
                z + snap,
                0.0,
                0.0,
                1.0,
            ];
            for (c, v) in row.into_iter().enumerate() {
                values[c].push(v);
            }
        }
        let r = Record {
            rate_hz: 500.0,
            present: vec![0, 1, 2, 3, 4, 5, 8],
            values,
        };
        let m = detect(&r, &StageThresholds::default());
        assert_eq!(m.impact_events.len(), 1, "{m:?}");
        assert!((m.first_impact.unwrap() - 1.498).abs() <= 0.002, "{m:?}");
    }

    #[test]
    fn a_quiet_record_has_no_stages() {
        let r = rec(|_| [0.0, 0.0, 1.0]);
        let m = detect(&r, &StageThresholds::default());
        assert_eq!(m, StageMarks::default());
    }
}
