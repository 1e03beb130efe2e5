//! The DAQ of report A 5.8.1: accelerometer channels sampled at 500 Hz for 15,000 samples.
//!
//! Each channel is the specific force the model computes at every accepted integrator step,
//! passed through the sensor's one-pole low-pass (its bandwidth) and sampled at the DAQ's
//! instants, with white noise added. Between two accepted steps the input is taken as linear
//! in time (the steps are what the integrator resolved), and the one-pole filter is advanced
//! exactly for that ramp ("ramp-invariant" discretisation): for `τ ẏ = x − y` and
//! `x(t) = x0 + s (t − t0)`, `y(t0 + h) = x(t0+h) − s τ + (y0 − x0 + s τ) e^(−h/τ)`. The DAQ
//! samples are the same formula evaluated at each sample instant inside the step, so the
//! sampled record does not depend on where the steps fall (only on the input's resolution).

use serde::Serialize;

/// Channel names, in order: x, y, z at node 1, at node 3, and in the payload.
pub const CHANNELS: [&str; 9] = [
    "node 1 x",
    "node 1 y",
    "node 1 z",
    "node 3 x",
    "node 3 y",
    "node 3 z",
    "payload x",
    "payload y",
    "payload z",
];

/// A sampled record: `values[ch][k]` at `t = k / rate` s, in g.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Record {
    pub rate_hz: f64,
    /// Channels present in the instrumented layout (indices into [`CHANNELS`]).
    pub present: Vec<usize>,
    /// All nine channels (absent ones are still computed, for the views; flagged by `present`).
    pub values: Vec<Vec<f64>>,
}

impl Record {
    pub fn len(&self) -> usize {
        self.values.first().map_or(0, Vec::len)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn time(&self, k: usize) -> f64 {
        k as f64 / self.rate_hz
    }
}

/// The DAQ: filters, sample clock and noise.
#[derive(Clone, Debug)]
pub struct Daq {
    rate: f64,
    n: usize,
    tau: f64,
    noise: f64,
    rng: crate::rng::Rng,
    /// Filter state (output) and input at the last step end.
    y: [f64; 9],
    x: [f64; 9],
    t: f64,
    started: bool,
    next: usize,
    pub record: Record,
}

use crate::units::STANDARD_GRAVITY_M_S2 as G0;

impl Daq {
    /// `bandwidth_hz` 0 = no filter; `noise_g` rms; `seed` for the noise.
    pub fn new(
        rate_hz: f64,
        samples: usize,
        bandwidth_hz: f64,
        noise_g: f64,
        present: Vec<usize>,
        seed: u64,
    ) -> Self {
        let tau = if bandwidth_hz > 0.0 {
            1.0 / (2.0 * std::f64::consts::PI * bandwidth_hz)
        } else {
            0.0
        };
        Self {
            rate: rate_hz,
            n: samples,
            tau,
            noise: noise_g,
            rng: crate::rng::Rng::seed(seed),
            y: [0.0; 9],
            x: [0.0; 9],
            t: 0.0,
            started: false,
            next: 0,
            record: Record {
                rate_hz,
                present,
                values: (0..9).map(|_| Vec::with_capacity(samples)).collect(),
            },
        }
    }

    /// The end of the record, s.
    pub fn end(&self) -> f64 {
        self.n as f64 / self.rate
    }

    /// Feed the channels' specific force (m/s²) at time `t` (increasing). The first call sets
    /// the filters at rest on the input (the trap hangs at rest before the launch).
    pub fn feed(&mut self, t: f64, x: &[f64; 9]) {
        if !self.started {
            self.started = true;
            self.y = *x;
            self.x = *x;
            self.t = t;
            self.emit_until(t, x);
            return;
        }
        let h = t - self.t;
        if h <= 0.0 {
            self.x = *x;
            return;
        }
        let x0 = self.x;
        let y0 = self.y;
        let t0 = self.t;
        // Samples inside (t0, t].
        while self.next < self.n {
            let ts = self.next as f64 / self.rate;
            if ts > t {
                break;
            }
            let tau_s = ts - t0;
            let mut row = [0.0; 9];
            for c in 0..9 {
                let s = (x[c] - x0[c]) / h;
                row[c] = self.filtered(x0[c], y0[c], s, tau_s);
            }
            self.push(&row);
        }
        for c in 0..9 {
            let s = (x[c] - x0[c]) / h;
            self.y[c] = self.filtered(x0[c], y0[c], s, h);
        }
        self.x = *x;
        self.t = t;
    }

    /// Filter output `dt` after a step start with input x0, output y0 and input slope s.
    fn filtered(&self, x0: f64, y0: f64, s: f64, dt: f64) -> f64 {
        if self.tau <= 0.0 {
            return x0 + s * dt;
        }
        let e = (-dt / self.tau).exp();
        let xt = x0 + s * dt;
        xt - s * self.tau + (y0 - x0 + s * self.tau) * e
    }

    fn push(&mut self, row: &[f64; 9]) {
        for (c, v) in row.iter().enumerate() {
            let noise = if self.noise > 0.0 {
                self.noise * self.rng.normal()
            } else {
                0.0
            };
            self.record.values[c].push(v / G0 + noise);
        }
        self.next += 1;
    }

    /// Emit every sample at or before `t` with the constant value `x` (before the first step).
    fn emit_until(&mut self, t: f64, x: &[f64; 9]) {
        while self.next < self.n && self.next as f64 / self.rate <= t {
            self.push(x);
        }
    }

    /// Hold the last input to the end of the record (the state no longer changes).
    pub fn finish(&mut self) {
        let end = self.end();
        if self.t < end {
            let x = self.x;
            self.feed(end, &x);
        }
        let x = self.x;
        while self.next < self.n {
            self.push(&x);
        }
    }
}

/// Largest accepted rise of a parabola vertex over its middle step value (10 %).
pub const PEAK_REFINE_MAX: f64 = 1.10;

/// Peak of |x| over a stepped signal with the vertex of the parabola through the three
/// step values around each local maximum (the true continuous peak to O(h³), not the
/// largest step value). The vertex is taken only where the steps resolve the peak: at most
/// [`PEAK_REFINE_MAX`] above the largest of the three values. A larger rise means the
/// parabola extrapolates across a spike narrower than the steps (QT2 shot 10 had a vertex
/// 46 % above its step value); there the largest step value stands.
#[derive(Clone, Debug, Default)]
pub struct PeakTracker {
    hist: [(f64, f64); 3],
    n: usize,
    pub peak: f64,
    pub t_peak: f64,
}

impl PeakTracker {
    /// Feed |x| at time t, only after time `from` (earlier values reset the history).
    pub fn feed(&mut self, t: f64, x: f64) {
        let x = x.abs();
        if x > self.peak {
            self.peak = x;
            self.t_peak = t;
        }
        self.hist = [self.hist[1], self.hist[2], (t, x)];
        self.n += 1;
        if self.n >= 3 {
            let [(t0, x0), (t1, x1), (t2, x2)] = self.hist;
            if x1 >= x0 && x1 >= x2 && t2 > t1 && t1 > t0 {
                // Vertex of the interpolating parabola.
                let d01 = (x1 - x0) / (t1 - t0);
                let d12 = (x2 - x1) / (t2 - t1);
                let a = (d12 - d01) / (t2 - t0);
                if a < 0.0 {
                    let tv = 0.5 * (t0 + t1) - d01 / (2.0 * a);
                    if tv > t0 && tv < t2 {
                        let xv = x0 + d01 * (tv - t0) + a * (tv - t0) * (tv - t1);
                        if xv > self.peak && xv <= PEAK_REFINE_MAX * x1.max(1e-300) {
                            self.peak = xv;
                            self.t_peak = tv;
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peak_refinement_only_where_the_steps_resolve_it() {
        // A parabola sampled near its vertex: the vertex is exact (1 at t = 0.55).
        let mut p = PeakTracker::default();
        for t in [0.5, 0.6, 0.7] {
            p.feed(t, 1.0 - (t - 0.55) * (t - 0.55));
        }
        assert!((p.peak - 1.0).abs() < 1e-12 && (p.t_peak - 0.55).abs() < 1e-12);
        // A spike narrower than the steps: the parabola through (0, 0), (0.1, 1), (1, 0)
        // peaks at 2.78 (t = 0.5), far beyond what the samples support: the step value
        // stands.
        let mut q = PeakTracker::default();
        for (t, x) in [(0.0, 0.0), (0.1, 1.0), (1.0, 0.0)] {
            q.feed(t, x);
        }
        assert_eq!((q.peak, q.t_peak), (1.0, 0.1));
    }

    #[test]
    fn filter_step_response_is_exact() {
        // A unit step at t = 0 held: y(t) = 1 − e^(−t/τ), sampled at 500 Hz.
        let bw = 50.0;
        let tau = 1.0 / (2.0 * std::f64::consts::PI * bw);
        let mut d = Daq::new(500.0, 100, bw, 0.0, vec![0], 1);
        d.feed(0.0, &[0.0; 9]);
        // Input jumps just after 0 (a very short ramp), then held.
        let mut one = [0.0; 9];
        one[0] = G0;
        d.feed(1e-9, &one);
        // Feed at uneven step ends: the samples must not depend on them.
        let mut t = 1e-9;
        for h in [0.0013, 0.0071, 0.03, 0.0002, 0.09] {
            t += h;
            d.feed(t, &one);
        }
        for k in 1..60 {
            let ts = k as f64 / 500.0;
            let exact = 1.0 - (-(ts - 1e-9) / tau).exp();
            assert!((d.record.values[0][k] - exact).abs() < 1e-7, "{k}");
        }
    }

    #[test]
    fn parabola_finds_the_peak_between_steps() {
        let mut p = PeakTracker::default();
        // x = 1 − (t − 0.37)², sampled at 0.1: the grid max is 0.9991 at 0.4.
        for k in 0..10 {
            let t = k as f64 * 0.1;
            p.feed(t, 1.0 - (t - 0.37).powi(2));
        }
        assert!((p.peak - 1.0).abs() < 1e-12, "{}", p.peak);
        assert!((p.t_peak - 0.37).abs() < 1e-12);
    }
}
