//! Worker threads for long engine work, gitui-style: the UI starts a job, the worker sends
//! small progress notes and finally its result over a channel, and the UI polls (or blocks
//! on) the channel. Cancelling sets a flag that the engine sees through [`Monitor`].

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::Arc;
use std::thread::JoinHandle;

use crate::monitor::Monitor;

/// What a worker reports.
#[derive(Debug)]
pub enum JobEvent<T> {
    Progress {
        fraction: f64,
        message: String,
    },
    Done(T),
    /// The worker panicked, or could not start.
    Failed(JobError),
}

/// Why a job gave no result.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum JobError {
    /// The worker panicked; `message` is what it said.
    #[error("{message}")]
    Panicked { message: String },
    /// No worker thread could be started (the system's reason).
    #[error("cannot start a worker thread: {reason}")]
    NoThread { reason: String },
    /// The worker's channel closed without a result.
    #[error("worker ended without a result")]
    NoResult,
}

struct ChannelMonitor<T> {
    tx: std::sync::Mutex<Sender<JobEvent<T>>>,
    cancel: Arc<AtomicBool>,
    /// Last reported fraction in 1/1000 steps and message, to drop redundant notes.
    last: std::sync::Mutex<(u64, String)>,
    wake: Arc<dyn Fn() + Send + Sync>,
}

impl<T: Send> Monitor for ChannelMonitor<T> {
    fn report(&self, fraction: f64, message: &str) {
        let step = (fraction.clamp(0.0, 1.0) * 1000.0) as u64;
        if let Ok(mut last) = self.last.lock() {
            if last.0 == step && last.1 == message && step != 0 && step != 1000 {
                return;
            }
            *last = (step, message.to_string());
        }
        if let Ok(tx) = self.tx.lock() {
            let _ = tx.send(JobEvent::Progress {
                fraction,
                message: message.to_string(),
            });
        }
        (self.wake)();
    }
    fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// A running job.
pub struct Job<T> {
    pub events: Receiver<JobEvent<T>>,
    cancel: Arc<AtomicBool>,
    handle: Option<JoinHandle<()>>,
}

impl<T: Send + 'static> Job<T> {
    /// Run `work` on a new thread. `wake` is called after every event (the TUI uses it to
    /// interrupt its event wait; pass `|| {}` when polling).
    pub fn spawn(
        work: impl FnOnce(&dyn Monitor) -> T + Send + 'static,
        wake: Arc<dyn Fn() + Send + Sync>,
    ) -> Job<T> {
        let (tx, rx) = channel();
        let cancel = Arc::new(AtomicBool::new(false));
        let monitor = ChannelMonitor {
            tx: std::sync::Mutex::new(tx.clone()),
            cancel: cancel.clone(),
            last: std::sync::Mutex::new((u64::MAX, String::new())),
            wake: wake.clone(),
        };
        let fail_tx = tx.clone();
        let handle = std::thread::Builder::new()
            .name("mxer-job".into())
            .spawn(move || {
                let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(&monitor)));
                let ev = match out {
                    Ok(v) => JobEvent::Done(v),
                    Err(p) => JobEvent::Failed(JobError::Panicked {
                        message: p
                            .downcast_ref::<String>()
                            .cloned()
                            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                            .unwrap_or_else(|| "worker panicked".into()),
                    }),
                };
                let _ = tx.send(ev);
                wake();
            })
            .map_err(|e| {
                // No thread: say so, so the UI does not wait for ever.
                let _ = fail_tx.send(JobEvent::Failed(JobError::NoThread {
                    reason: e.to_string(),
                }));
            })
            .ok();
        Job {
            events: rx,
            cancel,
            handle,
        }
    }

    /// Ask the worker to stop; it returns what it has at its next check.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Cancel, then wait up to `timeout` for the worker to finish (so it can close files).
    /// Returns whether it finished in time.
    pub fn cancel_and_join(mut self, timeout: std::time::Duration) -> bool {
        self.cancel();
        let deadline = std::time::Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            match self.events.recv_timeout(left) {
                Ok(JobEvent::Done(_)) | Ok(JobEvent::Failed(_)) => break,
                Ok(JobEvent::Progress { .. }) => continue,
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => return false,
            }
        }
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
        true
    }

    /// Block until the job ends; returns its result (or the panic message).
    pub fn wait(mut self) -> Result<T, JobError> {
        let mut result = Err(JobError::NoResult);
        for ev in self.events.iter() {
            match ev {
                JobEvent::Done(v) => {
                    result = Ok(v);
                    break;
                }
                JobEvent::Failed(m) => {
                    result = Err(m);
                    break;
                }
                JobEvent::Progress { .. } => {}
            }
        }
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
        result
    }
}

impl<T> Drop for Job<T> {
    fn drop(&mut self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

/// The one progress model of a job with phases, for every place that shows progress (the
/// TUI's status line; a headless printer may use it too). An engine reports a fraction per
/// phase: a run, then the checks that rerun it, each from 0 to 1. A fraction that falls back
/// starts a new phase, so the display names the phase and its own fraction instead of
/// jumping back (46 % → 100 % → 7 %). The ETA is the phase's: its active time (paused time
/// excluded, so the ETA does not grow while paused) times the fraction left over the
/// fraction done.
#[derive(Clone, Debug)]
pub struct Progress {
    /// The engine's last message (what the phase is doing).
    pub message: String,
    /// 1 for the first phase.
    pub phase: usize,
    /// The phase's fraction, in [0, 1].
    pub fraction: f64,
    /// The user asked to cancel: whatever comes back is partial.
    pub cancelled: bool,
    started: std::time::Instant,
    /// Active (unpaused) time before `last`, and when it was last brought up to date.
    active: std::time::Duration,
    last: std::time::Instant,
    paused: bool,
    /// Active time when the phase began.
    phase_start: std::time::Duration,
}

impl Progress {
    pub fn new(message: &str) -> Progress {
        let now = std::time::Instant::now();
        Progress {
            message: message.to_string(),
            phase: 1,
            fraction: 0.0,
            cancelled: false,
            started: now,
            active: std::time::Duration::ZERO,
            last: now,
            paused: false,
            phase_start: std::time::Duration::ZERO,
        }
    }

    /// Bring the active time up to `now`, then note whether the job is paused from here on.
    pub fn set_paused(&mut self, paused: bool, now: std::time::Instant) {
        if !self.paused {
            self.active += now.saturating_duration_since(self.last);
        }
        self.last = now;
        self.paused = paused;
    }

    /// A progress note from the worker.
    pub fn update(&mut self, fraction: f64, message: &str, now: std::time::Instant) {
        let paused = self.paused;
        self.set_paused(paused, now);
        let fraction = if fraction.is_finite() {
            fraction.clamp(0.0, 1.0)
        } else {
            self.fraction
        };
        // A fall of more than a rounding step is a new phase.
        if fraction + 1e-6 < self.fraction {
            self.phase += 1;
            self.phase_start = self.active;
        }
        self.fraction = fraction;
        self.message = message.to_string();
    }

    /// Wall time since the job started.
    pub fn wall(&self, now: std::time::Instant) -> std::time::Duration {
        now.saturating_duration_since(self.started)
    }

    /// Active time in the current phase up to `now`.
    fn phase_active(&self, now: std::time::Instant) -> std::time::Duration {
        let mut a = self.active;
        if !self.paused {
            a += now.saturating_duration_since(self.last);
        }
        a.saturating_sub(self.phase_start)
    }

    /// Seconds left in the current phase, when they can be told (some of it done, not all).
    pub fn eta_s(&self, now: std::time::Instant) -> Option<f64> {
        if self.cancelled || self.fraction < 1e-3 || self.fraction >= 1.0 {
            return None;
        }
        let t = self.phase_active(now).as_secs_f64();
        Some(t * (1.0 - self.fraction) / self.fraction)
    }

    /// The status line's text: "PAUSED · phase 2: propagating tether 7 % · wall 12.0 s ·
    /// ETA 30 s" (phase only from the second on; "cancelling" once cancelled, with no
    /// ETA). `extra` goes after the percentage (a tab's simulated time, its sample count).
    /// With `wall` false, the wall time is left out (for a narrow line).
    pub fn label(&self, extra: &str, wall: bool, now: std::time::Instant) -> String {
        let mut s = String::new();
        if self.cancelled {
            s.push_str("cancelling: results will be partial · ");
        } else if self.paused {
            s.push_str("PAUSED · ");
        }
        if self.phase > 1 {
            s.push_str(&format!("phase {}: ", self.phase));
        }
        s.push_str(&format!(
            "{} {:.0} %{extra}",
            self.message,
            100.0 * self.fraction
        ));
        if wall {
            s.push_str(&format!(" · wall {:.1} s", self.wall(now).as_secs_f64()));
        }
        match self.eta_s(now) {
            Some(e) => s.push_str(&format!(" · ETA {e:.0} s")),
            None if self.cancelled => {}
            None => s.push_str(" · ETA -"),
        }
        s
    }
}

/// The final status of a job the user cancelled, from the tab's own (which may say "done"
/// when the engine does not flag partial results): always "cancelled: results are partial",
/// then what the tab said beyond "done".
pub fn cancelled_status(tab_status: &str) -> String {
    const PARTIAL: &str = "cancelled: results are partial";
    if tab_status.starts_with(PARTIAL) {
        return tab_status.to_string();
    }
    let rest = tab_status
        .strip_prefix("done")
        .unwrap_or(tab_status)
        .trim_start_matches([';', ' '])
        .trim();
    if rest.is_empty() {
        PARTIAL.to_string()
    } else {
        format!("{PARTIAL}; {rest}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_progress_and_result() {
        let job = Job::spawn(
            |m| {
                for k in 0..=10 {
                    m.report(k as f64 / 10.0, "step");
                }
                42
            },
            Arc::new(|| {}),
        );
        assert_eq!(job.wait(), Ok(42));
    }

    #[test]
    fn cancel_reaches_the_worker() {
        let (go_tx, go_rx) = channel::<()>();
        let job = Job::spawn(
            move |m| {
                go_rx.recv().ok();
                m.is_cancelled()
            },
            Arc::new(|| {}),
        );
        job.cancel();
        go_tx.send(()).ok();
        assert_eq!(job.wait(), Ok(true));
    }

    #[test]
    fn a_fall_back_is_a_new_phase_not_a_jump_back() {
        let t0 = std::time::Instant::now();
        let mut p = Progress::new("starting");
        p.update(0.46, "propagating tether", t0);
        p.update(1.0, "done", t0);
        p.update(0.07, "propagating tether", t0);
        assert_eq!((p.phase, p.fraction), (2, 0.07));
        assert!(p
            .label("", true, t0)
            .starts_with("phase 2: propagating tether 7 %"));
    }

    #[test]
    fn the_eta_does_not_grow_while_paused() {
        let t0 = std::time::Instant::now();
        let s = std::time::Duration::from_secs;
        let mut p = Progress::new("run");
        p.update(0.5, "run", t0 + s(10));
        let before = p.eta_s(t0 + s(10)).unwrap();
        p.set_paused(true, t0 + s(10));
        let during = p.eta_s(t0 + s(70)).unwrap();
        assert_eq!(before, during);
        assert!((before - 10.0).abs() < 1e-6, "{before}");
        p.set_paused(false, t0 + s(70));
        // Active again: 5 more seconds with no progress, and the ETA follows active time.
        let after = p.eta_s(t0 + s(75)).unwrap();
        assert!((after - 15.0).abs() < 1e-6, "{after}");
        assert!(p.label("", true, t0 + s(75)).contains("wall 75.0 s"));
    }

    #[test]
    fn cancelled_never_says_done() {
        assert_eq!(cancelled_status("done"), "cancelled: results are partial");
        assert_eq!(
            cancelled_status("done; recorded x.rrd"),
            "cancelled: results are partial; recorded x.rrd"
        );
        assert_eq!(
            cancelled_status("cancelled: results are partial"),
            "cancelled: results are partial"
        );
    }

    #[test]
    fn panic_becomes_failed() {
        let job: Job<()> = Job::spawn(|_| panic!("boom"), Arc::new(|| {}));
        assert_eq!(
            job.wait(),
            Err(JobError::Panicked {
                message: "boom".to_string()
            })
        );
    }
}
