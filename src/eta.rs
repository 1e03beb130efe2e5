//! A running estimate of the time left in a job phase, with its spread (issue 18 item 9):
//! the headless progress line and the TUI both use it.
//!
//! Each progress report gives the fraction done at a wall time. Between two reports the
//! phase spent `dt` on `df` of its work: a cost `dt/df` per unit of work. The estimate is
//! the remaining work times the mean cost over the phase so far, weighted by `df` (every
//! finished sample counts once, however the reports bunch); its spread is the remaining
//! work times the standard error of that mean. A report whose fraction goes back starts a
//! new phase (the nominal run, the campaign and the checks after it are phases).

/// The estimator of one phase.
#[derive(Clone, Debug, Default)]
pub struct Eta {
    last: Option<(f64, f64)>,
    /// Sum of the weights `df`, of `df·c` and of `df·c²` for the costs `c = dt/df`.
    w: f64,
    wc: f64,
    wc2: f64,
    n: usize,
}

impl Eta {
    pub fn new() -> Self {
        Self::default()
    }

    /// A report: `fraction` of the phase done at `t_s` seconds.
    pub fn push(&mut self, t_s: f64, fraction: f64) {
        match self.last {
            Some((_, f0)) if fraction < f0 => {
                *self = Eta::new();
                self.last = Some((t_s, fraction));
            }
            Some((t0, f0)) if fraction > f0 => {
                let (dt, df) = (t_s - t0, fraction - f0);
                let c = dt / df;
                self.w += df;
                self.wc += df * c;
                self.wc2 += df * c * c;
                self.n += 1;
                self.last = Some((t_s, fraction));
            }
            Some(_) => {}
            None => self.last = Some((t_s, fraction)),
        }
    }

    /// Seconds left and their spread (one standard error), once two reports have come in.
    pub fn estimate(&self) -> Option<(f64, f64)> {
        let (_, f) = self.last?;
        if self.n == 0 || self.w <= 0.0 {
            return None;
        }
        let mean = self.wc / self.w;
        let var = (self.wc2 / self.w - mean * mean).max(0.0);
        let left = (1.0 - f).max(0.0);
        let spread = if self.n > 1 {
            left * (var / self.n as f64).sqrt()
        } else {
            left * mean
        };
        Some((left * mean, spread))
    }

    /// "ETA 120 s ± 15 s", or "ETA -" before the first estimate.
    pub fn text(&self) -> String {
        match self.estimate() {
            Some((t, s)) => format!("ETA {} ± {}", seconds(t), seconds(s)),
            None => "ETA -".into(),
        }
    }
}

/// A duration for a progress line: seconds, minutes or hours.
pub fn seconds(t: f64) -> String {
    if t < 120.0 {
        format!("{t:.0} s")
    } else if t < 7200.0 {
        format!("{:.0} min", t / 60.0)
    } else {
        format!("{:.1} h", t / 3600.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_work_gives_the_exact_time_left_and_no_spread() {
        // 1 s per 1 % of the work: at 40 %, 60 s are left.
        let mut e = Eta::new();
        for k in 0..=40 {
            e.push(k as f64, k as f64 / 100.0);
        }
        let (t, s) = e.estimate().unwrap();
        assert!((t - 60.0).abs() < 1e-9, "{t}");
        assert!(s < 1e-6, "{s}");
    }

    #[test]
    fn uneven_work_has_a_spread_that_shrinks_with_the_samples() {
        // Costs alternate 0.5 s and 1.5 s per 1 %: mean 1 s, sd 0.5 s.
        let run = |k_max: usize| {
            let mut e = Eta::new();
            let mut t = 0.0;
            e.push(0.0, 0.0);
            for k in 1..=k_max {
                t += if k % 2 == 0 { 0.5 } else { 1.5 };
                e.push(t, k as f64 / 100.0);
            }
            e.estimate().unwrap()
        };
        let (t10, s10) = run(10);
        let (t40, s40) = run(40);
        assert!((t10 - 90.0).abs() < 1e-9 && (t40 - 60.0).abs() < 1e-9);
        // standard error of the mean: 0.5/sqrt(n), times the work left
        assert!((s10 - 90.0 * 0.5 / 10f64.sqrt()).abs() < 1e-9, "{s10}");
        assert!((s40 - 60.0 * 0.5 / 40f64.sqrt()).abs() < 1e-9, "{s40}");
    }

    #[test]
    fn a_fraction_going_back_starts_a_new_phase() {
        let mut e = Eta::new();
        e.push(0.0, 0.0);
        e.push(100.0, 1.0);
        e.push(101.0, 0.0);
        assert!(e.estimate().is_none());
        e.push(102.0, 0.5);
        let (t, _) = e.estimate().unwrap();
        assert!((t - 1.0).abs() < 1e-9, "{t}");
    }
}
