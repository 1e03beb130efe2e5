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
