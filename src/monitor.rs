//! How a pure engine reports progress and learns it should stop, without knowing who is
//! watching (the TUI's worker thread, the CLI, a test). Engines call [`Monitor::report`] now
//! and then and poll [`Monitor::is_cancelled`] between units of work.

/// Progress sink and cancel flag for long engine work. Must be cheap to call.
pub trait Monitor: Sync {
    /// `fraction` of the work done, in `[0, 1]`; `message` is a short human status line.
    fn report(&self, fraction: f64, message: &str);
    /// True once the user asked to stop; the engine should return promptly with what it has.
    fn is_cancelled(&self) -> bool;
}

/// A monitor that ignores progress and never cancels (tests, batch runs).
pub struct NoMonitor;

impl Monitor for NoMonitor {
    fn report(&self, _fraction: f64, _message: &str) {}
    fn is_cancelled(&self) -> bool {
        false
    }
}

/// A monitor that passes progress on under a fixed message (for sub-tasks whose own notes
/// mean nothing to the user, e.g. "37 of 2000 samples" inside a larger study).
pub struct Labelled<'a> {
    pub inner: &'a dyn Monitor,
    pub label: &'a str,
}

impl Monitor for Labelled<'_> {
    fn report(&self, fraction: f64, _message: &str) {
        self.inner.report(fraction, self.label);
    }
    fn is_cancelled(&self) -> bool {
        self.inner.is_cancelled()
    }
}

/// A monitor that maps a sub-task's [0, 1] onto [lo, lo + span] of the whole.
pub struct Scaled<'a> {
    pub inner: &'a dyn Monitor,
    pub lo: f64,
    pub span: f64,
}

impl Monitor for Scaled<'_> {
    fn report(&self, fraction: f64, message: &str) {
        self.inner
            .report(self.lo + self.span * fraction.clamp(0.0, 1.0), message);
    }
    fn is_cancelled(&self) -> bool {
        self.inner.is_cancelled()
    }
}
